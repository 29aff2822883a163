"""``ridelab run``: the ROS 2 rig — road node, sim node, controller and recorder as processes.

Each node is started as its own OS process, resolved from the ament index the
way ``ros2 run`` resolves it (:mod:`suspension_sim.rig.launcher`), on a fresh
``ROS_DOMAIN_ID`` with localhost-only discovery, with one generated
``--params-file`` for all of them (merged with ``--params FILE``). The sim node
waits until the graph is connected, runs the simulated duration and exits; then
the others are stopped (SIGINT, SIGTERM, SIGKILL) and the bag is scored.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

from suspension_sim.cli import options as opt
from suspension_sim.cli.run_args import add_run_arguments, add_viewer_ports
from suspension_sim.cli.run_start import BACKGROUND_NICE

MODES = ("lockstep", "realtime", "free")


def add_parser(sub):
    p = sub.add_parser(
        "run",
        help="run the ROS 2 rig (road, sim, controller, recorder nodes) and record a bag",
        description="Start the road node, the sim node, the controller node and the recorder as "
        "separate processes on a fresh ROS_DOMAIN_ID, run for the simulated duration, record "
        "every topic to an MCAP bag and print the run's headline metrics.",
    )
    add_run_arguments(
        p, out_help="bag directory to write (NAME/ with NAME_0.mcap and metadata.yaml)"
    )
    opt.add_json(p, "print the run's summary as one JSON object (bag, metrics, rig status)")
    _add_rig_arguments(p.add_argument_group("rig"))
    _add_viewer_arguments(p.add_argument_group("live view"))
    _add_hil_arguments(p.add_argument_group("hardware in the loop (docs/hil.md)"))
    p.set_defaults(func=run)
    return p


def _add_rig_arguments(g) -> None:
    """Mode, processes, discovery and timeouts of the rig."""
    g.add_argument("--mode", choices=MODES, default="lockstep", help="rig mode (default lockstep)")
    params_help = (
        "ROS 2 parameter YAML (node_name: ros__parameters: ...) merged over the generated one"
    )
    opt.option(g, "--params", None, None, "FILE", params_help)
    command_help = (
        "run this executable as the controller instead of controller_node/controller "
        "(any program that subscribes /vehicle/state and publishes /damper/command)"
    )
    opt.option(g, "--controller-command", None, None, "CMD", command_help)
    restart_help = (
        "restart the controller under test up to N times when it exits before the run's end "
        "(each restart recorded; default 0: the run goes on on the fail-safe)"
    )
    opt.option(g, "--controller-restart", int, 0, "N", restart_help)
    opt.add_domain_id(g)
    open_help = (
        "open the rig to the network: discover and bind on every interface (default: "
        "loopback and shared memory only, nothing reachable from other hosts)"
    )
    opt.switch(g, "--no-localhost-only", open_help)
    opt.add_command_timeout(g)
    opt.add_startup_timeout(g)
    opt.add_quiet(g, "print only the summary")
    rt_help = (
        "realtime mode: run the sim node's loop at SCHED_FIFO priority N (1-99; needs "
        "CAP_SYS_NICE; default 0, normal scheduling)"
    )
    opt.option(g, "--rt-priority", int, 0, "N", rt_help)
    pin_help = (
        "do not pin the nodes to CPUs (default with 2+ CPUs: sim node and controller "
        "share the last CPU, the recorder, road node and viewer run on the others)"
    )
    opt.switch(g, "--no-pin", pin_help)


def _add_viewer_arguments(g) -> None:
    """The live Rerun view and the .rrd recording."""
    rerun_help = "watch the run live: start a Rerun viewer server on 127.0.0.1 and stream to it"
    opt.switch(g, "--rerun", rerun_help)
    add_viewer_ports(g)
    keep_help = (
        "after the run, keep the viewer up until Ctrl-C or SIGTERM, also without a terminal "
        "(default: kept only while stdin is a terminal)"
    )
    opt.switch(g, "--keep-viewer", keep_help)
    opt.option(g, "--rrd", None, None, "FILE", "also save the run as a Rerun recording (.rrd)")
    opt.add_force(g, "the --rrd recording (the bag is never overwritten)")


def _add_hil_arguments(g) -> None:
    """Watchdog, fail-safe, accepted modes, sensors and injected faults."""
    opt.add_gate_arguments(g)
    opt.add_fault_arguments(g, offline=False)


def _software_versions() -> dict[str, str]:
    """Versions of the software that computes a run, from the installed distributions'
    metadata (importing numba and scipy to ask them would cost the CLI 0.3 s of CPU)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    import suspension_sim

    versions = {"ridelab": suspension_sim.__version__, "python": platform.python_version()}
    for key, dist in (
        ("numpy", "numpy"),
        ("numba", "numba"),
        ("scipy", "scipy"),
        ("rclpy", "ros-rclpy"),
    ):
        try:
            versions[key] = version(dist)
        except PackageNotFoundError:  # a version string is nice to have, not required
            continue
    return versions


def build_plan(args: argparse.Namespace) -> dict[str, Any]:
    """Resolve the run's arguments into node parameters and the run configuration.

    Everything is validated here, before any process starts, so a bad vehicle,
    road or controller is reported at once with the library's own message.
    """
    from suspension_sim.cli.run_args import resolve_road_spec, vehicle_config
    from suspension_sim.control.defaults import resolve_controller
    from suspension_sim.model.vehicle_file import load_vehicle
    from suspension_sim.road.recorded import BagRoad, load_road

    vehicle = load_vehicle(args.vehicle)
    road_spec = resolve_road_spec(args.road, vehicle)
    road = load_road(road_spec, seed=args.seed)
    seed = int(road.info().get("seed", 0))  # --seed, else the spec's, else 0
    controller = resolve_controller(args.controller, vehicle)
    _check_before_start(args, vehicle, road)
    if args.mode == "free" and args.controller_command:
        raise ValueError(
            "--controller-command: not allowed with --mode free (free runs no controller)"
        )
    from suspension_sim.rig.supervisor import MAX_RESTARTS

    restarts = int(getattr(args, "controller_restart", 0))
    if not 0 <= restarts <= MAX_RESTARTS:
        raise ValueError(
            f"--controller-restart: {restarts} is not allowed (must be in 0..{MAX_RESTARTS})"
        )
    out = Path(args.out)
    sim = {
        "vehicle": args.vehicle,
        "road": road_spec,
        "speed_mps": float(args.speed),
        "duration_s": float(args.duration),
        "dt_s": float(args.dt),
        "mode": args.mode,
        "controller": controller.spec(),
        "command_timeout_s": float(args.command_timeout),
        "startup_timeout_s": float(args.startup_timeout),
        "seed": seed,
    }
    from suspension_sim.rig.hil import hil_node_parameters

    hil = hil_node_parameters(args, float(args.dt))
    sim.update(hil["sim"])
    road_params = {"road": road_spec, "seed": seed, "dx_m": float(road.dx_m)}
    config = {
        "command": "ridelab run " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["run"] else "",
        "vehicle": vehicle_config(vehicle),
        "vehicle_spec": args.vehicle,
        "road": road.info(),
        "controller": controller.spec(),
        "controller_command": args.controller_command or "",
        "speed_mps": float(args.speed),
        "duration_s": float(args.duration),
        "dt_s": float(args.dt),
        "mode": args.mode,
        "seed": seed,
        "software": _software_versions(),
        "hil": hil["config"],
    }
    recorded = road.path if isinstance(road, BagRoad) else None
    return {
        "out": out, "sim": sim, "road": road_params, "config": config, "vehicle": vehicle,
        "hil": hil,
        "recorded_road": recorded,
    }  # fmt: skip


def _check_before_start(args: argparse.Namespace, vehicle, road) -> None:
    """The step's accuracy limit (the sim node's dt_s follows the same rule) and the .rrd
    output, before any node starts."""
    from ridelab_ros.inputs import check_output

    from suspension_sim.model.accuracy import check_dt

    check_dt(vehicle, road, args.speed, args.dt, allow_coarse=getattr(args, "allow_coarse_dt", 0))
    if getattr(args, "rrd", None):
        check_output(args.rrd, getattr(args, "force", False), "--rrd")


def _keep_viewer(server, keep: bool) -> None:
    """After the run and its summary: keep the live viewer up with ``--keep-viewer`` or while
    someone is looking (a terminal on stdin) until SIGINT or SIGTERM, then stop it."""
    from suspension_sim.view.server import serve_until_signal

    sys.stdout.flush()  # the summary, before any wait
    try:
        if keep or (sys.stdin is not None and sys.stdin.isatty()):
            print(
                f"ridelab run: the viewer stays at {server.web_url}; Ctrl-C stops it",
                file=sys.stderr,
                flush=True,
            )
            serve_until_signal(server)
    finally:
        server.stop()


def rig_nodes(args: argparse.Namespace, plan: dict[str, Any], config_file: Path):
    """The nodes of a ``ridelab run`` in start order (the sim node last, it waits for the
    others) with their parameters; returns ``(nodes, sim_node, viewer_server_or_None)``.

    The viewer server is only constructed here, not started.
    """
    from suspension_sim.rig.launcher import NodeSpec

    out: Path = plan["out"]
    recorder = NodeSpec(
        "suspension_sim",
        "recorder",
        "recorder",
        {"output": str(out), "config_file": str(config_file)},
        nice=BACKGROUND_NICE,
    )
    if plan["recorded_road"] is not None:  # the recorded road, latched by ridelab replay
        road_node = NodeSpec(
            "suspension_sim", "ridelab", "road_replay",
            arguments=["replay", str(plan["recorded_road"]), "--road-only"],
            nice=BACKGROUND_NICE,
        )  # fmt: skip
    else:
        road_node = NodeSpec(
            "road_publisher", "road_node", "road_node", plan["road"], nice=BACKGROUND_NICE
        )
    nodes = [recorder, road_node]
    viewer = bool(args.rerun or args.rrd)  # a rerun_bridge reads /vehicle/state and commands
    if args.mode != "free" and not args.controller_command:
        nodes.append(_controller_node(plan, viewer, lockstep=args.mode == "lockstep"))
    if plan["hil"]["fault_node"] is not None:
        nodes.append(
            NodeSpec(
                "suspension_sim", "fault_injector", "fault_injector", plan["hil"]["fault_node"]
            )
        )
    if getattr(args, "keep_viewer", False) and not args.rerun:
        raise ValueError("--keep-viewer: not allowed without --rerun (there is no viewer to keep)")
    server = None
    if viewer:
        bridge, server = _viewer_node(args)
        nodes.append(bridge)
    sim_params = dict(
        plan["sim"], wait_subscribers=_wait_subscribers(args, plan, viewer), wait_recorder=True
    )
    if not args.controller_command and plan["hil"]["fault_node"] is None:
        # every writer the sim node's readers need waits for its own matches (the controller
        # for the sim node's and the recorder's) or is transient local (the road): no settling
        sim_params["settle_s"] = 0.0
    rt_priority = int(getattr(args, "rt_priority", 0))
    if not 0 <= rt_priority <= 99:
        raise ValueError(f"--rt-priority: {rt_priority} is not allowed (must be in 0..99)")
    if rt_priority:
        sim_params["rt_priority"] = rt_priority
    sim_node = NodeSpec("suspension_sim", "sim_node", "sim_node", sim_params)
    nodes.append(sim_node)

    return nodes, sim_node, server


def _wait_subscribers(args: argparse.Namespace, plan: dict[str, Any], viewer: bool) -> int:
    """The /vehicle/state subscribers the sim node waits for before step 0.

    The recorder, the controller (unless it answers /vehicle/sensors) or the fault injector
    relaying to it, the road node, which follows the vehicle's distance (the replayed road
    does not), and the viewer's bridge. The match count does not say who matched: leaving out
    one that subscribes lets the sim node start as soon as the others have, before the
    recorder (a fresh clone's first run lost its first 315 states so).
    """
    count = 1
    if plan["hil"]["fault_node"] is not None:
        count += 1
    elif args.mode != "free" and not plan["hil"]["controller"].get("use_sensors", False):
        count += 1
    if plan["recorded_road"] is None:
        count += 1
    return count + int(viewer)


def _controller_node(plan: dict[str, Any], viewer: bool, *, lockstep: bool):
    """The built-in controller node of a run."""
    from suspension_sim.rig.launcher import NodeSpec

    return NodeSpec(
        "controller_node",
        "controller",
        "controller",
        {
            "controller": plan["sim"]["controller"],
            # the sim node, the recorder and a viewer: a count does not say who matched, so
            # with the viewer left out the recorder could miss the first commands (a fault
            # injector relays to them: no wait)
            "wait_subscribers": 0 if plan["hil"]["remap"] else 2 + viewer,
            # lockstep answers every state: the law's period is the step, as offline
            **({"dt_s": plan["sim"]["dt_s"]} if lockstep else {}),
            **plan["hil"]["controller"],
        },
        arguments=list(plan["hil"]["remap"]),
        critical=False,  # the controller under test: its death is a fault of the run
        role="controller",
    )


def _viewer_node(args: argparse.Namespace):
    """The Rerun bridge node and, with ``--rerun``, the (not yet started) viewer server."""
    from suspension_sim.rig.launcher import NodeSpec
    from suspension_sim.view.server import ViewerServer

    server = None
    bridge_params = {"vehicle": args.vehicle, "log_every_n": 10, "window_s": 10.0}
    if args.rrd:
        bridge_params["rrd_path"] = str(Path(args.rrd).resolve())
    if args.rerun:
        server = ViewerServer(args.rerun_port, args.rerun_web_port)
        bridge_params["connect"] = server.grpc_url
    bridge = NodeSpec(
        "suspension_sim", "rerun_bridge", "rerun_bridge", bridge_params,
        critical=False, role="viewer", nice=BACKGROUND_NICE,
    )  # fmt: skip
    return bridge, server


def _middleware_config(localhost_only: bool = True) -> tuple[Path, dict[str, str]]:
    """The Fast DDS profile file of the nodes and the middleware part of the run's config."""
    from suspension_sim.rig.launcher import FASTDDS_PROFILES_VAR, fastdds_profile

    profile = Path(os.environ.get(FASTDDS_PROFILES_VAR) or fastdds_profile(localhost_only))
    try:
        profile_xml = profile.read_text()
    except OSError as exc:
        raise ValueError(f"{FASTDDS_PROFILES_VAR}: cannot read {str(profile)!r}: {exc}") from exc
    return profile, {
        "rmw_implementation": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"),
        "fastdds_profiles_file": str(profile),
        "fastdds_profiles_xml": profile_xml,
    }


def _extra_params(path: str | None) -> dict | None:
    """The ``--params`` YAML mapping, or None."""
    if not path:
        return None
    import yaml
    from ridelab_ros.inputs import read_text

    try:
        extra = yaml.safe_load(read_text(path, "--params")) or {}
    except yaml.YAMLError as exc:
        raise ValueError(f"--params: cannot read {path!r}: {exc}") from exc
    if not isinstance(extra, dict):
        raise ValueError(f"--params: {path!r} is not a ROS 2 parameter YAML mapping")
    return extra


def _run_nodes(group, nodes, sim_node, args, plan, critical_cpus, stopped=lambda: None):
    """Start the nodes (the sim node last), wait for the sim node; returns the controller's
    supervisor (:mod:`suspension_sim.rig.supervisor`; None in free mode). ``stopped()`` runs
    after each start (it raises KeyboardInterrupt once a stop signal has come)."""
    from suspension_sim.rig.launcher import LaunchError, ManagedProcess, NodeSpec
    from suspension_sim.rig.supervisor import ControllerSupervisor

    controller = None
    for spec in nodes[:-1]:
        proc = group.start(spec)
        controller = proc if spec.role == "controller" else controller
        stopped()
    if args.controller_command:
        import shlex

        external = NodeSpec(
            "external", "controller", "external_controller", critical=False, cpus=critical_cpus,
            role="controller",
        )  # fmt: skip
        cmd = shlex.split(args.controller_command) + list(plan["hil"]["remap"])
        controller = ManagedProcess(external, cmd, group.env, group.log_dir)
        group.procs.append(controller)
        stopped()
    sim = group.start(sim_node)
    if group.warm is not None:
        group.warm.close()  # what it still holds, no node of this run needs
    stopped()
    supervisor = None
    if controller is not None:
        restarts = int(getattr(args, "controller_restart", 0))
        supervisor = ControllerSupervisor(group, controller, sim, restarts)
    budget = args.startup_timeout + 60.0 + 20.0 * float(args.duration)
    code = group.wait_for(sim, budget, supervise=supervisor and supervisor.poll)
    if code is None:
        raise LaunchError(
            f"node 'sim_node' did not finish within {budget:.0f} s wall time; "
            f"its last log lines:\n{sim.tail()}"
        )
    if code != 0:
        raise LaunchError(
            f"node 'sim_node' exited with code {code}; its last log lines "
            f"({sim.log_path}):\n{sim.tail()}"
        )
    if supervisor is not None:
        supervisor.finish()
    for p in group.failed():
        if p.spec.role == "viewer":
            print(
                f"ridelab run: warning: the Rerun bridge exited with code {p.poll()}; the "
                f"bag is complete. Last lines:\n{p.tail(5)}",
                file=sys.stderr,
            )
    return supervisor


def _prepare(args: argparse.Namespace, plan: dict[str, Any], log_dir: Path):
    """Write the run's configuration and parameter files into ``log_dir`` and place the nodes
    on CPUs; returns ``(nodes, sim_node, viewer_server, critical_cpus, params_file)``."""
    from suspension_sim.rig.launcher import split_cpus, write_params_file
    from suspension_sim.rig.param_check import check_params_file

    config_file = log_dir / "config.json"
    extra = _extra_params(args.params)
    nodes, sim_node, server = rig_nodes(args, plan, config_file)
    check_params_file(extra, nodes)  # before any file of the run is written
    log_dir.mkdir(parents=True, exist_ok=True)
    config_file.write_text(json.dumps(plan["config"], indent=2, default=str))
    critical_cpus, background_cpus = (frozenset(), frozenset())
    if not getattr(args, "no_pin", False):
        critical_cpus, background_cpus = split_cpus()
    for spec in nodes:
        spec.cpus = background_cpus if spec.nice else critical_cpus
    params_file = write_params_file(log_dir / "params.yaml", nodes, extra)
    return nodes, sim_node, server, critical_cpus, params_file


def _preload_summary(started: Path, iso_window: bool) -> None:
    """Load what the run summary needs in a background thread at the lowest CPU priority,
    once ``started`` (the sim node's pid file) exists: the process waits for the nodes
    anyway, and the summary no longer pays it after the run. That is its modules (with
    ``iso_window``, scipy's signal processing for the ISO 2631 metrics) and the parsed
    definitions of the rig's message types (0.05 s of the bag's reading). Best effort: the
    summary does what failed here again, and says what is wrong."""
    import threading

    def load() -> None:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)  # this thread only
        deadline = time.monotonic() + 60.0
        while not started.exists() and time.monotonic() < deadline:
            time.sleep(0.02)  # the nodes are being started: leave the interpreter to that
        from ridelab_ros.topics import TOPICS

        import suspension_sim.bag.reader  # noqa: F401
        import suspension_sim.report.summary  # noqa: F401
        from suspension_sim.bag.schema import warm_rig_types

        warm_rig_types(sorted({t.type for t in TOPICS.values()}))
        if iso_window:
            import suspension_sim.metrics.score  # noqa: F401

    def load_quietly() -> None:
        with contextlib.suppress(Exception):
            load()

    threading.Thread(target=load_quietly, name="preload-summary", daemon=True).start()


def run(args: argparse.Namespace) -> int:
    from suspension_sim.cli.run_start import take_early

    warm = take_early(args)
    with warm:  # the nodes load while the plan is made
        return _run(args, warm)


def _run(args: argparse.Namespace, warm) -> int:
    from suspension_sim.rig.launcher import (
        LaunchError,
        ProcessGroup,
        node_environment,
        reserve_domain_id,
    )

    plan = build_plan(args)
    out: Path = plan["out"]
    if out.exists():
        raise ValueError(f"--out: {str(out)!r} exists already (choose a new bag path)")
    # the DDS settings are part of the run (they change its timing, not its states)
    try:
        profile, plan["config"]["middleware"] = _middleware_config(not args.no_localhost_only)
    except LaunchError as exc:
        print(f"ridelab run: error: {exc}", file=sys.stderr)
        return 1
    log_dir = out.parent / (out.name + ".logs")
    nodes, sim_node, server, critical_cpus, params_file = _prepare(args, plan, log_dir)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=sys.stderr))

    received: list[int] = []

    def _terminate(signum, frame):  # SIGINT, SIGTERM to ridelab run: stop the nodes in order
        received.append(signum)
        raise KeyboardInterrupt

    def _stopped() -> None:
        # an exception raised while a child is forked is swallowed (the logging module's
        # at-fork handler: "Exception ignored in _releaseLock"), so the signal is also kept
        if received:
            raise KeyboardInterrupt

    previous = {s: signal.signal(s, _terminate) for s in (signal.SIGINT, signal.SIGTERM)}
    unraisable = sys.unraisablehook  # and it is not printed as an ignored exception
    sys.unraisablehook = lambda u: None if u.exc_type is KeyboardInterrupt else unraisable(u)
    t0 = time.monotonic()
    finished = False  # the viewer outlives a finished run's summary, nothing else
    try:
        if server is not None:
            server.start()
            print(f"ridelab run: Rerun web viewer at {server.web_url}", file=sys.stderr)
            _stopped()
        with reserve_domain_id(args.domain_id) as domain_id:
            env = node_environment(
                domain_id, localhost_only=not args.no_localhost_only, fastdds_profile_file=profile,
                log_dir=log_dir / "ros",
            )  # fmt: skip
            say(f"ridelab run: ROS_DOMAIN_ID={domain_id}, logs in {log_dir}")
            from suspension_sim.metrics.record import MIN_DURATION_S

            iso_window = not 0 < float(args.duration) < MIN_DURATION_S  # ISO 2631 summary
            _preload_summary(log_dir / f"{sim_node.name}.pid", iso_window)
            with ProcessGroup(env, log_dir, params_file, warm) as group:
                supervisor = _run_nodes(group, nodes, sim_node, args, plan, critical_cpus, _stopped)
        finished = True
    except LaunchError as exc:
        print(f"ridelab run: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ridelab run: interrupted; nodes stopped, bag closed", file=sys.stderr)
        return 130
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        sys.unraisablehook = unraisable
        if server is not None and not finished:
            server.stop()
    wall = time.monotonic() - t0
    say(f"ridelab run: {args.duration:g} s simulated in {wall:.1f} s wall; bag {out}")
    code = _summarise(out, args, supervisor)
    if server is not None:
        _keep_viewer(server, args.keep_viewer)
    if _is_the_command():
        from ridelab_ros.lifecycle import exit_now

        exit_now(code)  # the bag is closed, the nodes have exited: no interpreter teardown
    return code


def _summarise(out: Path, args: argparse.Namespace, supervisor) -> int:
    """Print the run's summary and fault lines; returns its exit code."""
    from suspension_sim.bag.reader import read_bag
    from suspension_sim.report.summary import print_bag_summary
    from suspension_sim.rig.supervisor import OUTCOME_TOPICS, run_outcome

    try:  # once, for the summary and the outcome
        bag = read_bag(out, topics=list(OUTCOME_TOPICS))
    except (ValueError, OSError):
        bag = None  # each reads it again and says what is wrong with it
    print_bag_summary(out, as_json=args.json, bag=bag)
    code, lines = run_outcome(out, supervisor, bag)
    for line in lines:
        print(line, file=sys.stderr)
    return code


def _is_the_command() -> bool:
    """True in the process of a ``ridelab run`` command line (the ``ridelab`` script or
    ``python -m suspension_sim.cli``), not when ``run`` is called from Python (tests, the
    Python API); False while coverage is measured (its data is written at exit)."""
    script = Path(sys.argv[0]).name if sys.argv else ""
    via_cli = script == "ridelab" or sys.argv[0].endswith(os.path.join("cli", "__main__.py"))
    return via_cli and sys.argv[1:2] == ["run"] and not os.environ.get("COVERAGE_PROCESS_START")
