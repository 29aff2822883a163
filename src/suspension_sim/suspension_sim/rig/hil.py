"""Hardware-in-the-loop test battery: scenarios, rig options, scoring and the scorecard.

``ridelab hil-test`` (:mod:`suspension_sim.cli.hil`) runs every scenario of a battery on
the rig (each one ``ridelab run`` in lockstep) against the controller under test, scores the
bag, and compares it with the passive car on the same road (the offline closed loop, which a
lockstep rig run equals bit for bit: ``tests/test_rig.py``).

Batteries
---------
``default``
    ISO 8608 classes A-D at the three speeds of Klockiewicz et al. 2019 (Table 3: A 40/30/20, B
    30/22/15, C 20/12/5, D 5/3/1 m/s), the bump set of the quarter-car rig paper
    (``event:bump_set``) at 40 km/h, and a latency sweep on class C at 20 m/s (0, 10, 20, 30,
    50 ms). Then the fault scenarios (``faults``).
``quick``
    Class C at 20 m/s, a shortened bump set at 40 km/h and a 20 ms latency point: a smoke
    test of the whole pipeline.
``faults``
    Class C at 20 m/s with the controller under test killed (SIGKILL) once half the states are
    recorded (``fault-killed``), with every command lost on its way to the plant
    (``fault-silent``, lockstep ``--fault-drop 1``), and with its commands replaced by NaN
    for ``NAN_BURST_S`` from half-way (``fault-nan-burst``, ``--fault-nan-ms``): the rig's
    fail-safe at work with the user's controller. All run with a watchdog
    (``FAULT_WATCHDOG_S`` unless ``--watchdog-timeout`` is given).

Scorecard
---------
Per scenario: ISO 2631-1 ``a_w`` (W_k weighted r.m.s. body acceleration, m/s^2; the largest
over the corners), ``dlc`` (dynamic load coefficient, largest over the corners), suspension
travel r.m.s. and max (m), settling time of the largest corner ``|body_az_mps2|`` after the
last bump (s, bump scenarios; :func:`suspension_sim.metrics.vehicle_metrics.settling_time`,
2 % band), and the change of each against passive in % (negative: better); the plant's
limits and the verdict: :mod:`suspension_sim.rig.hil_gate`. For one of our laws, also its aim
(:data:`LAW_AIMS`: comfort a_w, road-holding DLC, or bump settling time) against passive per
scenario, and whether it beats passive there (shown, not part of the verdict). See
docs/hil.md.
"""

from __future__ import annotations

import json
import math
import shlex
import shutil
import subprocess
import sys
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from suspension_sim.rig.hil_gate import (
    EXIT_FAILSAFE,
    FAULT_WATCHDOG_S,
    FAULTS,
    MAX_LIFT_OFF_SHARE,
    NAN_BURST_S,
    corner_travel_max,
    failsafe_intervals,
    nan_burst_start_s,
    plant_limits,
    verdict,  # noqa: F401 - the gate's verdict, here too
)
from suspension_sim.rig.hil_scorecard import (  # noqa: F401 - the scorecard's API, here too
    LAW_AIMS,
    build_scorecard,
    change_pct,
    format_scorecard,
    law_aim,
    score_aims,
    write_scorecard,
)

#: Klockiewicz et al. 2019, Table 3: speeds (m/s) per ISO 8608 class, v_max, v_2, v_min.
SEED004_SPEEDS_MPS = {"A": (40.0, 30.0, 20.0), "B": (30.0, 22.0, 15.0), "C": (20.0, 12.0, 5.0),
                      "D": (5.0, 3.0, 1.0)}  # fmt: skip
#: Latency sweep of the default battery, ms.
LATENCY_SWEEP_MS = (0.0, 10.0, 20.0, 30.0, 50.0)
BUMP_SPEED_MPS = 40.0 / 3.6
METRICS = ("aw_mps2", "dlc", "travel_rms_m", "travel_max_m", "settling_time_s")
EXIT_FAILED = 1


@dataclass(frozen=True)
class Scenario:
    """One rig run of the battery."""

    name: str
    kind: str  # "iso", "bump" or "latency"
    road: str
    speed_mps: float
    duration_s: float
    latency_ms: float = 0.0
    seed: int = 4
    #: distance of the last event (bump scenarios), m: settling is measured after it
    event_at_m: float | None = None
    #: fault of a fault scenario (:data:`FAULTS`; "" for a fault-free one)
    fault: str = ""

    @property
    def title(self) -> str:
        """What the scenario is ("bumps of Table VI at 40 km/h"; report.titles)."""
        from suspension_sim.report.titles import scenario_title

        return scenario_title(self)


#: Names of the batteries (module docstring).
BATTERIES = ("default", "quick", "faults")


def battery(name: str = "default", duration_s: float | None = None) -> list[Scenario]:
    """Scenarios of a named battery (:data:`BATTERIES`; see module docstring).

    ``duration_s`` overrides the simulated duration of the ISO, latency and fault scenarios
    (default 10 s, quick and faults 2 s); bump scenarios last until 2 s after the step.
    """
    if name not in BATTERIES:
        raise ValueError(
            f"--battery: {name!r} is not allowed (must be one of {', '.join(BATTERIES)})"
        )
    quick = name == "quick"
    from ridelab_ros.ranges import check

    default = 2.0 if name in ("quick", "faults") else 10.0
    dur = check("duration_s", default if duration_s is None else duration_s, "--duration",
                special=False)  # fmt: skip
    faults = [Scenario(f"fault-{f}", "fault", "iso8608:C", 20.0, dur, fault=f) for f in FAULTS]
    if name == "faults":
        return faults
    out: list[Scenario] = []
    classes = {"C": (20.0,)} if quick else SEED004_SPEEDS_MPS
    for cls, speeds in classes.items():
        for v in speeds:
            out.append(Scenario(f"iso-{cls}-{v:g}mps", "iso", f"iso8608:{cls}", v, dur))
    if quick:
        at, spacing = 2.0, 4.0
        road = f"event:bump_set,at={at:g},spacing={spacing:g}"
    else:
        at, spacing = 10.0, 20.0
        road = "event:bump_set"
    step_at = at + 4 * spacing
    out.append(
        Scenario(
            "bumps-40kmh", "bump", road, BUMP_SPEED_MPS,
            round(step_at / BUMP_SPEED_MPS + 2.0, 3), event_at_m=step_at,
        )
    )  # fmt: skip
    for lat in (20.0,) if quick else LATENCY_SWEEP_MS[1:]:
        out.append(Scenario(f"latency-{lat:g}ms", "latency", "iso8608:C", 20.0, dur, lat))
    return out if quick else out + faults


def select(scenarios: list[Scenario], names: str | None) -> list[Scenario]:
    """Scenarios whose name starts with one of the comma-separated ``names`` (all if None)."""
    if not names:
        return scenarios
    wanted = [n.strip() for n in names.split(",") if n.strip()]
    chosen = [s for s in scenarios if any(s.name.startswith(w) for w in wanted)]
    if not chosen:
        raise ValueError(
            f"--scenarios: {names!r} matches none of {', '.join(s.name for s in scenarios)}"
        )
    return chosen


# -- rig options -------------------------------------------------------------------------------
def hil_node_parameters(args, dt_s: float) -> dict[str, Any]:
    """Node parameters of ``ridelab run``'s hardware-in-the-loop options.

    Returns ``{"sim": {...}, "controller": {...}, "fault_node": {...} or None,
    "remap": [...], "config": {...}}``: sim node and controller node parameters, the
    fault_injector's parameters (realtime with faults), the ROS arguments that remap the
    controller to the fault injector's topics, and the record for ``config.json``.

    Raises
    ------
    ValueError
        Naming the option, the value and what is allowed.
    """
    g = lambda name, default: getattr(args, name, default)  # noqa: E731
    mode = g("mode", "lockstep")
    watchdog = float(g("watchdog_timeout", 0.0))
    failsafe = float(g("failsafe_coef", -1.0))
    latency_ms = float(g("fault_latency_ms", 0.0))
    jitter_ms = float(g("fault_jitter_ms", 0.0))
    drop = float(g("fault_drop", 0.0))
    fseed = int(g("fault_seed", 0))
    sensors = g("sensors", None)
    use_sensors = bool(g("use_sensors", False))
    from ridelab_ros.ranges import check

    check("watchdog_timeout_s", watchdog, "--watchdog-timeout")
    check("failsafe_coef_nspm", failsafe, "--failsafe-coef")
    check("command_latency_s", latency_ms, "--fault-latency-ms", scale=1e-3, unit="ms")
    check("command_jitter_s", jitter_ms, "--fault-jitter-ms", scale=1e-3, unit="ms")
    check("drop_probability", drop, "--fault-drop")
    check("fault_seed", fseed, "--fault-seed")
    from suspension_sim.control.modes import parse_accepted_modes

    accepted = str(g("accepted_modes", "passive,coefficient,force"))
    parse_accepted_modes(accepted)
    faults = latency_ms > 0 or jitter_ms > 0 or drop > 0
    if mode == "free" and (faults or use_sensors):
        raise ValueError("--fault-*/--use-sensors: not allowed with --mode free (no controller)")
    if mode == "lockstep" and jitter_ms > 0:
        raise ValueError(
            "--fault-jitter-ms: not allowed in lockstep (a lockstep delay is a whole number of "
            "steps; use --mode realtime for wall-clock jitter)"
        )
    if use_sensors and sensors is None:
        sensors = "default"
    burst = nan_burst_parameters(g("fault_nan_ms", 0.0), g("fault_nan_at_s", 0.0), mode)
    sim: dict[str, Any] = {
        "watchdog_timeout_s": watchdog,
        "failsafe_coef_nspm": failsafe,
        "accepted_modes": accepted,
    }
    config: dict[str, Any] = dict(sim)
    controller: dict[str, Any] = {}
    if sensors is not None:
        from suspension_sim.model.sensors import SensorModel, parse_sensor_spec  # numba

        spec = "" if sensors == "default" else sensors
        cfg = parse_sensor_spec(spec)
        model = SensorModel(cfg, 1, dt_s)  # validates the rate against dt
        sim.update(sensors=True, sensor_spec=cfg.spec())
        config["sensors"] = cfg.spec()
        if use_sensors:
            controller["use_sensors"] = True
            sim["control_period_steps"] = model.steps_per_sample
            config["use_sensors"] = True
    fault_node = None
    remap: list[str] = []
    if faults and mode == "lockstep":
        sim.update(
            command_delay_s=latency_ms * 1e-3, command_drop_probability=drop, fault_seed=fseed
        )
        config["faults"] = {"where": "sim_node (lockstep, in steps)", "latency_ms": latency_ms,
                            "delay_steps": math.ceil(latency_ms * 1e-3 / dt_s - 1e-9),
                            "drop_probability": drop, "seed": fseed}  # fmt: skip
    elif faults:
        fault_node = {
            "command_latency_s": latency_ms * 1e-3,
            "jitter_s": jitter_ms * 1e-3,
            "drop_probability": drop,
            "seed": fseed,
        }
        remap = ["--ros-args"]
        for topic in ("/vehicle/state", "/vehicle/sensors", "/damper/command"):
            remap += ["-r", f"{topic}:=/controller{topic}"]
        config["faults"] = {"where": "fault_injector (realtime, wall clock)", **fault_node}
    if burst:
        sim.update(burst)
        config["nan_burst"] = {"where": "sim_node command gate", "start_s": burst[
            "command_nan_burst_start_s"], "length_s": burst["command_nan_burst_s"]}  # fmt: skip
    return {"sim": sim, "controller": controller, "fault_node": fault_node, "remap": remap,
            "config": config}  # fmt: skip


def nan_burst_parameters(length_ms: float, start_s: float, mode: str) -> dict[str, float]:
    """Sim node parameters of ``--fault-nan-ms`` and ``--fault-nan-at-s`` (empty: no burst).

    Raises
    ------
    ValueError
        A value out of range, or a burst with ``--mode free`` (no controller).
    """
    length_ms, start_s = float(length_ms), float(start_s)
    if not (math.isfinite(length_ms) and 0.0 <= length_ms <= 3.6e6):
        raise ValueError(
            f"--fault-nan-ms: {length_ms:g} is not allowed (must be in [0, 3.6e+06] ms)"
        )
    if not (math.isfinite(start_s) and 0.0 <= start_s <= 1e6):
        raise ValueError(f"--fault-nan-at-s: {start_s:g} is not allowed (must be in [0, 1e+06] s)")
    if length_ms == 0.0:
        return {}
    if mode == "free":
        raise ValueError("--fault-nan-ms: not allowed with --mode free (no controller)")
    return {"command_nan_burst_start_s": start_s, "command_nan_burst_s": length_ms * 1e-3}


# -- controller under test ---------------------------------------------------------------------
@dataclass
class ControllerUnderTest:
    """A law spec of ours (``kind == "law"``) or an executable (``kind == "command"``)."""

    text: str
    kind: str
    spec: str = ""
    #: where a law's gains came from: "spec" (given), "tuned" (the vehicle file's
    #: ``controller_defaults``, ``<law>.<gain>``), "formula" (derived from the vehicle)
    gains: str = ""


def classify_controller(text: str, vehicle) -> ControllerUnderTest:
    """A controller spec when it parses as one, else an executable command line.

    Raises
    ------
    ValueError
        When it is neither (the law parser's message and the executable not found).
    """
    from suspension_sim.control.defaults import resolve_controller

    try:
        law = resolve_controller(text, vehicle)
    except ValueError as exc:
        law_error = exc
    else:
        stored = any(k.startswith(f"{law.name}.") for k in vehicle.controller_defaults)
        given = "=" in text
        gains = "spec" if given else "tuned" if stored else "formula"
        return ControllerUnderTest(text, "law", law.spec(), gains)
    try:
        argv = shlex.split(text)
    except ValueError:
        argv = []
    if argv and (shutil.which(argv[0]) or Path(argv[0]).is_file()):
        return ControllerUnderTest(text, "command")
    raise ValueError(
        f"--controller: {text!r} is neither a controller spec ({law_error}) nor an executable "
        "command line"
    )


# -- scoring -----------------------------------------------------------------------------------
def scenario_metrics(columns: dict, scenario: Scenario) -> dict[str, float | None]:
    """The scorecard metrics of one time history (columns as ``ridelab simulate`` writes)."""
    import numpy as np

    from suspension_sim.metrics.score import score_time_history
    from suspension_sim.metrics.vehicle_metrics import settling_time, worst
    from suspension_sim.model.channels import TIME

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = score_time_history(columns)
    corners = list((s.get("corners") or {"": s}).values())
    out = {m: worst(c.get(m) for c in corners) for m in METRICS if m != "settling_time_s"}
    out["settling_time_s"] = None
    if scenario.event_at_m is not None:
        az = [columns[k] for k in sorted(columns) if k.startswith("body_az_mps2")]
        a = np.abs(np.column_stack(az)).max(axis=1)
        out["settling_time_s"] = settling_time(
            columns[TIME], a, t_start_s=scenario.event_at_m / scenario.speed_mps, final_value=0.0
        )
    return out


def passive_metrics(vehicle_spec: str, scenario: Scenario, dt_s: float) -> dict:
    """Metrics of the passive car on the scenario's road (the offline simulator), and its
    largest travel per corner (``travel_max_m_corners``, m by corner name: the travel rule of
    :func:`suspension_sim.rig.hil_gate.apply_travel_rule`).

    The open loop with the vehicle's passive damper: the same physics as a rig run whose
    controller answers ``MODE_PASSIVE`` (the kernels' passive branch).
    """
    from road_publisher.spec import parse_road_spec

    from suspension_sim.cli.run_args import resolve_road_spec
    from suspension_sim.model.simulate import simulate
    from suspension_sim.model.vehicle_file import load_vehicle

    veh = load_vehicle(vehicle_spec)
    road = parse_road_spec(resolve_road_spec(scenario.road, veh), seed=scenario.seed)
    res = simulate(
        veh, road, speed_mps=scenario.speed_mps, duration_s=scenario.duration_s, dt_s=dt_s
    )
    columns = res.columns()
    return scenario_metrics(columns, scenario) | {
        "travel_max_m_corners": corner_travel_max(columns, veh)
    }


def rig_health(bag) -> dict[str, Any]:
    """Watchdog trips, missed and rejected commands, exits of the controller under test,
    whether the fail-safe was engaged at any status (``failsafe_engaged``) and at the end,
    its intervals (``[step engaged, step released or None]``, from ``/rig/failsafe``) and the
    states recorded, from a rig bag."""
    out: dict[str, Any] = {"watchdog_trips": 0, "missed_commands": 0, "rejected_commands": 0,
                           "controller_exits": 0, "failsafe_at_end": False,
                           "failsafe_engaged": False, "failsafe_intervals": [],
                           "states": 0}  # fmt: skip
    if "/vehicle/state" in bag.topics:
        out["states"] = len(bag.topics["/vehicle/state"].messages)
    if "/rig/status" in bag.topics and bag.topics["/rig/status"].messages:
        statuses = bag.topics["/rig/status"].messages
        st = statuses[-1]
        out["missed_commands"] = int(st.missed_commands)
        out["rejected_commands"] = int(st.rejected_commands)
        out["controller_exits"] = int(getattr(st, "controller_exits", 0))
        out["failsafe_at_end"] = bool(st.failsafe_active)
        out["failsafe_engaged"] = any(bool(m.failsafe_active) for m in statuses)
    for arr in bag.topics["/diagnostics"].messages if "/diagnostics" in bag.topics else []:
        for status in arr.status:
            if status.name == "sim_node: damper command watchdog":
                values = {kv.key: kv.value for kv in status.values}
                out["watchdog_trips"] = max(out["watchdog_trips"], int(values["watchdog_trips"]))
    if "/rig/failsafe" in bag.topics:
        out["failsafe_intervals"] = failsafe_intervals(bag.topics["/rig/failsafe"].messages)
    out["failsafe_engaged"] = (
        out["failsafe_engaged"] or out["watchdog_trips"] > 0 or bool(out["failsafe_intervals"])
    )
    return out


# -- running -----------------------------------------------------------------------------------
@dataclass
class RigOptions:
    vehicle: str = "verros2005"
    dt_s: float = 1e-3
    command_timeout_s: float = 0.5
    watchdog_timeout_s: float = 0.0
    failsafe_coef_nspm: float = -1.0
    accepted_modes: str = "passive,coefficient"
    sensors: str | None = None
    use_sensors: bool = False
    #: largest share of samples a wheel may be off the ground (the safety gate)
    max_lift_off_share: float = MAX_LIFT_OFF_SHARE
    extra: list[str] = field(default_factory=list)
    #: score a scenario's existing bag in the output directory instead of running it again
    resume: bool = False


def rig_command(
    cut: ControllerUnderTest, scenario: Scenario, opts: RigOptions, out: Path,
    domain_id: int | None,
) -> list[str]:  # fmt: skip
    """The ``ridelab run`` command line of one scenario."""
    cmd = [
        sys.executable, "-m", "suspension_sim.cli", "run", "--vehicle", opts.vehicle,
        "--road", scenario.road, "--seed", str(scenario.seed),
        "--speed", f"{scenario.speed_mps:.17g}", "--duration", f"{scenario.duration_s:.17g}",
        "--dt", f"{opts.dt_s:.17g}", "--out", str(out), "--quiet",
        "--command-timeout", f"{opts.command_timeout_s:g}",
        "--watchdog-timeout", f"{opts.watchdog_timeout_s:g}",
        "--failsafe-coef", f"{opts.failsafe_coef_nspm:g}",
        "--accepted-modes", opts.accepted_modes,
    ]  # fmt: skip
    if cut.kind == "law":
        cmd += ["--controller", cut.spec]
    else:
        cmd += ["--controller", "passive", "--controller-command", cut.text]
    if scenario.latency_ms > 0:
        cmd += ["--fault-latency-ms", f"{scenario.latency_ms:g}"]
    if scenario.fault:  # the fail-safe must engage, by the watchdog if nothing else trips it
        if opts.watchdog_timeout_s <= 0:
            cmd[cmd.index("--watchdog-timeout") + 1] = f"{FAULT_WATCHDOG_S:g}"
        if scenario.fault == "silent":
            cmd += ["--fault-drop", "1"]
        if scenario.fault == "nan-burst":
            cmd += ["--fault-nan-ms", f"{NAN_BURST_S * 1e3:g}",
                    "--fault-nan-at-s", f"{nan_burst_start_s(scenario.duration_s):g}"]  # fmt: skip
    if opts.sensors is not None:
        cmd += ["--sensors", opts.sensors]
    if opts.use_sensors and cut.kind == "law":
        cmd += ["--use-sensors"]
    if domain_id is not None:
        cmd += ["--domain-id", str(domain_id)]
    return cmd + list(opts.extra)


def run_scenario(
    cut: ControllerUnderTest, scenario: Scenario, opts: RigOptions, out_dir: Path,
    domain_id: int | None, timeout_s: float, vehicle=None,
) -> dict[str, Any]:  # fmt: skip
    """Run one scenario on the rig and score it (with ``vehicle``, the loaded
    ``opts.vehicle``, also against the plant's limits); a failed run is reported, not
    raised."""
    from suspension_sim.bag.reader import read_bag

    bag_path = out_dir / scenario.name
    cmd = rig_command(cut, scenario, opts, bag_path, domain_id)
    row: dict[str, Any] = {"scenario": asdict(scenario), "bag": str(bag_path),
                           "command": shlex.join(cmd[2:])}  # fmt: skip
    meta = out_dir / f"{scenario.name}.run.json"
    if opts.resume and meta.is_file() and bag_path.exists():
        done = json.loads(meta.read_text())
        code, stderr = done["exit_code"], done["stderr"]
    else:
        code, stderr, killed = _run_rig(cmd, bag_path, scenario, opts.dt_s, timeout_s)
        meta.write_text(json.dumps({"exit_code": code, "stderr": stderr, "command": cmd,
                                    "killed_at_state": killed}))  # fmt: skip
    row["exit_code"] = code
    row["finished_on_failsafe"] = code == EXIT_FAILSAFE
    if code not in (0, EXIT_FAILSAFE):
        row["error"] = stderr.strip().splitlines()[-5:] if stderr else []
        return row
    bag = read_bag(bag_path)
    row["rig"] = rig_health(bag)
    row["rig"]["expected_states"] = expected_states(scenario, opts.dt_s)
    row["controller"] = scenario_metrics(bag.columns, scenario)
    if vehicle is not None:
        row["limits"] = plant_limits(bag.columns, vehicle, opts.max_lift_off_share)
    return row


def expected_states(scenario: Scenario, dt_s: float) -> int:
    """States of a complete run: steps 0 .. duration / dt."""
    return int(round(scenario.duration_s / dt_s)) + 1


def _states_in_bag(bag_path: Path) -> int:
    """``/vehicle/state`` messages in the (growing) MCAP files of a bag being recorded."""
    from mcap.records import Channel, Message
    from mcap.stream_reader import StreamReader

    count = 0
    for path in bag_path.glob("*.mcap"):
        state_ids = set()
        try:
            with open(path, "rb") as f:
                for record in StreamReader(f).records:
                    if isinstance(record, Channel) and record.topic == "/vehicle/state":
                        state_ids.add(record.id)
                    elif isinstance(record, Message) and record.channel_id in state_ids:
                        count += 1
        except Exception:  # noqa: BLE001 - the file ends in the record being written
            pass
    return count


def _kill_controller_midway(proc, bag_path: Path, half: int, deadline: float) -> int | None:
    """SIGKILL the run's controller (ours or ``--controller-command``) once ``half`` states
    are in the bag; returns the states recorded then (None if the run ended first)."""
    import os
    import signal
    import time

    logs = bag_path.parent / (bag_path.name + ".logs")
    while proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
        pids = [logs / f"{n}.pid" for n in ("controller", "external_controller")]
        pid_file = next((f for f in pids if f.is_file()), None)
        if pid_file is None:
            continue
        states = _states_in_bag(bag_path)
        if states >= half:
            try:
                os.killpg(int(pid_file.read_text().split()[0]), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                return None
            return states
    return None


def _run_rig(cmd, bag_path: Path, scenario: Scenario, dt_s: float, timeout_s: float):
    """Run one ``ridelab run``; kills the controller half-way in a ``killed`` fault scenario.
    Returns ``(exit code or None on timeout, stderr, states at the kill or None)``."""
    import tempfile
    import time

    deadline = time.monotonic() + timeout_s
    with tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, text=True)
        killed = None
        if scenario.fault == "killed":
            half = expected_states(scenario, dt_s) // 2
            killed = _kill_controller_midway(proc, bag_path, half, deadline)
        try:
            code = proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            code = None
        err.seek(0)
        stderr = err.read()
    if code is None:
        stderr += f"\nridelab run did not finish within {timeout_s:.0f} s"
    return code, stderr, killed


def _baseline_key(s: Scenario) -> tuple:
    return (s.road, s.speed_mps, s.duration_s, s.seed)


def _passive_baselines(vehicle_spec: str, scenarios: list[Scenario], dt_s: float) -> dict:
    """The passive metrics of each distinct road of ``scenarios``: ``key -> metrics`` or
    ``key -> (None-metrics, error text)`` when the offline run failed."""
    import os
    import threading

    os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 10)  # behind the rig's nodes
    out: dict[tuple, Any] = {}
    for s in scenarios:
        key = _baseline_key(s)
        if key in out:
            continue
        try:
            out[key] = passive_metrics(vehicle_spec, s, dt_s)
        except Exception as exc:  # noqa: BLE001 - the scorecard says so, the bags stay
            out[key] = ({m: None for m in METRICS}, f"{type(exc).__name__}: {exc}")
    return out


def run_battery(
    cut: ControllerUnderTest, scenarios: list[Scenario], opts: RigOptions, out_dir: Path, *,
    jobs: int = 1, domain_base: int | None = None, say=print,
) -> list[dict[str, Any]]:  # fmt: skip
    """Every scenario on the rig (``jobs`` at a time, distinct domain ids) plus passive.

    The passive baselines (offline runs) are computed in a thread of their own, at a lower
    CPU priority, while the rig runs: this process only waits for its ``ridelab run``s.
    """
    from concurrent.futures import ThreadPoolExecutor

    from suspension_sim.model.vehicle_file import load_vehicle

    out_dir.mkdir(parents=True, exist_ok=True)
    vehicle = load_vehicle(opts.vehicle)

    def one(i_s):
        i, s = i_s
        dom = None if domain_base is None else domain_base + (i % max(jobs, 1))
        timeout = 120.0 + 60.0 * s.duration_s
        row = run_scenario(cut, s, opts, out_dir, dom, timeout, vehicle)
        say(f"hil-test: {s.name}: exit {row['exit_code']}")
        return row

    with ThreadPoolExecutor(max_workers=1) as passive_pool:
        passive = passive_pool.submit(_passive_baselines, opts.vehicle, scenarios, opts.dt_s)
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            rows = list(pool.map(one, enumerate(scenarios)))
        baselines = passive.result()
    for s, row in zip(scenarios, rows, strict=True):
        base = baselines[_baseline_key(s)]
        if isinstance(base, tuple):
            base, row["passive_error"] = base
            say(f"hil-test: {s.name}: passive baseline failed: {row['passive_error']}")
        row["passive"] = base
        if "controller" in row:
            row["change_pct"] = {
                m: change_pct(row["controller"][m], row["passive"][m]) for m in METRICS
            }
    return rows
