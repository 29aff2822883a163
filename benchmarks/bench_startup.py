"""Start-up cost of a short rig run (issue 14): where the seconds of ``ridelab run`` go.

Prints, from one process (the arithmetic is in ``startup_analysis.py``, the probe in
``startup_probe.py``):

* baselines measured here, first: a bare ``python -c pass``, a bare rclpy node's
  import + init + create + destroy, and two bare rclpy processes' discovery (time until
  each has matched the other's publisher), all in the rig's environment; and the costs
  of single candidates: the entry scripts' entry-point lookup, importing the rig's modules
  with and without cached bytecode, the numba cache's source key, and how long
  ``wait_for_all_acked`` waits with Fast DDS's heartbeat period and with a short one;
* for ``ridelab run`` lockstep of ``--duration`` s (default 1), the critical path from
  the ``ridelab`` process start to its exit, part by part, as seconds, share of the total
  and multiple of ``python -c pass``: process start, CLI imports and plan, starting the
  nodes, the sim node's process start, imports, ``rclpy.init`` + DDS participant, set-up
  (numba cache load), the matching wait (the other nodes coming up, discovery, the fixed
  settle time), first step, stepping, shutdown and bag close, the run summary. The events
  come from :mod:`startup_probe`, installed as ``sitecustomize`` in every process of the
  run (no node is changed), and from the bag's log times;
* per node: process start, imports, rclpy + participant, set-up, numba, CPU seconds;
* the import time of each process of the run by top package (``PYTHONPROFILEIMPORTTIME``
  in a separate run, parsed from the node logs; importtime's own overhead inflates it);
* with ``--cold``: one more run on an empty numba cache (compilation instead of loading);
* ``ridelab hil-test --quick``: the battery's wall time and its runs.

Run inside a private network namespace:
``/work/wt-tools/netns-run tools/run python benchmarks/bench_startup.py [--repeat N]
[--cold] [--no-hil] [--baselines-only] [--json FILE] [--report JSON]``. Numbers depend
on what else the machine does (the load average is printed with each); nothing is
asserted. docs/startup.md has the breakdown and what each candidate fix can save.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

from bench_rig import loadavg
from startup_analysis import (
    IMPORT_PHASES,
    Part,
    critical_path,
    format_parts,
    group_imports,
    load_probes,
    matching_split,
    median_parts,
    node_phases,
    node_ready,
    parse_importtime,
    read_settle_s,
    run_events,
    slow_imports,
    stop_order,
    top_package,
)

HERE = Path(__file__).resolve().parent
RUN_ARGS = [
    "--vehicle", "verros2005", "--road", "iso8608:C", "--controller", "skyhook-onoff",
    "--speed", "20", "--mode", "lockstep", "--quiet",
]  # fmt: skip

BARE_NODE = textwrap.dedent(
    """
    import json, time
    t0 = time.perf_counter()
    import rclpy
    t1 = time.perf_counter()
    rclpy.init()
    t2 = time.perf_counter()
    node = rclpy.create_node("bench_bare")
    t3 = time.perf_counter()
    node.destroy_node()
    rclpy.shutdown()
    t4 = time.perf_counter()
    print(json.dumps({"import": t1 - t0, "init": t2 - t1, "create_node": t3 - t2,
                      "destroy": t4 - t3}))
    """
)
DISCOVERY = textwrap.dedent(
    """
    import json, sys, time, rclpy
    from std_msgs.msg import Empty
    rclpy.init()
    me, other = sys.argv[1], sys.argv[2]
    node = rclpy.create_node("bench_" + me)
    t0 = time.time()
    pub = node.create_publisher(Empty, "/bench/" + me, 10)
    sub = node.create_subscription(Empty, "/bench/" + other, lambda m: None, 10)
    while pub.get_subscription_count() < 1 or sub.get_publisher_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.005)
    t1 = time.time()
    time.sleep(0.5)  # let the other side match too before this participant leaves
    print(json.dumps({"node_ready": t0, "matched": t1}))
    node.destroy_node()
    rclpy.shutdown()
    """
)

ACK = textwrap.dedent(
    """
    import json, random, sys, time, rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Empty
    rclpy.init()
    node = rclpy.create_node("bench_ack_" + sys.argv[1])
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    if sys.argv[1] == "sub":
        node.create_subscription(Empty, "/bench/ack", lambda m: None, qos)
        try:
            rclpy.spin(node)
        except BaseException:
            pass
        raise SystemExit(0)
    pub = node.create_publisher(Empty, "/bench/ack", qos)
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.01)
    time.sleep(0.5)
    waits = []
    for _ in range(int(sys.argv[2])):
        for _ in range(100):
            pub.publish(Empty())
        t0 = time.perf_counter()
        pub.wait_for_all_acked(Duration(seconds=10))
        waits.append(time.perf_counter() - t0)
        time.sleep(random.uniform(0.0, 0.3))
    print(json.dumps(waits))
    """
)
#: The rig profile's heartbeat period element (removed for the Fast DDS default, 3 s).
HEARTBEAT_RE = re.compile(r"\s*<heartbeat_period>.*?</heartbeat_period>", re.S)

# -- measuring ---------------------------------------------------------------------------


def rig_env(domain: int) -> dict[str, str]:
    """The environment ``ridelab run`` gives its nodes (domain, discovery, Fast DDS profile)."""
    from suspension_sim.rig.launcher import fastdds_profile, node_environment

    return node_environment(domain, fastdds_profile_file=fastdds_profile())


def python_pass_s(n: int = 5) -> float:
    """Median wall seconds of ``python -c pass`` (the process start baseline)."""
    walls = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


def bare_node(domain: int) -> dict[str, float]:
    """A bare rclpy node: import, init, create (the DDS participant), destroy; and the
    process's whole wall time."""
    t0 = time.perf_counter()
    r = subprocess.run(
        [sys.executable, "-c", BARE_NODE], env=rig_env(domain), capture_output=True, text=True,
        check=True, timeout=120,
    )  # fmt: skip
    out = json.loads(r.stdout.strip().splitlines()[-1])
    out["wall"] = time.perf_counter() - t0
    return out


def bare_discovery(domain: int) -> float:
    """Seconds from the later of two bare rclpy processes having its endpoints to both
    having matched the other's publisher (discovery of two participants, nothing else)."""
    env = rig_env(domain)
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", DISCOVERY, me, other],
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for me, other in (("a", "b"), ("b", "a"))
    ]
    res = [json.loads(p.communicate(timeout=120)[0].strip().splitlines()[-1]) for p in procs]
    return max(r["matched"] for r in res) - max(r["node_ready"] for r in res)


def ack_waits(work: Path, domain: int, heartbeat: bool, n: int = 5) -> list[float]:
    """Seconds ``wait_for_all_acked`` takes after a burst of 100 samples to one reliable
    reader, ``n`` times, with the rig's Fast DDS profile (its writers' heartbeat period
    0.1 s) when ``heartbeat``, else with that period removed from it (Fast DDS's default,
    3 s; the reader acknowledges what it has when a heartbeat asks)."""
    env = rig_env(domain)
    if not heartbeat:
        from suspension_sim.rig.launcher import FASTDDS_PROFILES_VAR

        xml = HEARTBEAT_RE.sub("", Path(env[FASTDDS_PROFILES_VAR]).read_text())
        profile = work / "fastdds_default_heartbeat.xml"
        profile.write_text(xml)
        env[FASTDDS_PROFILES_VAR] = str(profile)
    sub = subprocess.Popen([sys.executable, "-c", ACK, "sub"], env=env)
    try:
        r = subprocess.run(
            [sys.executable, "-c", ACK, "pub", str(n)], env=env, capture_output=True,
            text=True, check=True, timeout=300,
        )  # fmt: skip
    finally:
        sub.terminate()
        sub.wait(10)
    return json.loads(r.stdout.strip().splitlines()[-1])


def entry_point_lookup_s() -> float:
    """Seconds the ``ros2 run``-style entry scripts spend finding their entry point
    (``importlib.metadata`` over every installed distribution), beyond importing it."""
    code = (
        "import time, importlib.metadata as md; t = time.perf_counter(); "
        "[e for e in md.distribution('suspension-sim').entry_points if e.name == 'sim_node']; "
        "print(time.perf_counter() - t)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(r.stdout.strip())


#: The modules the rig's processes import (entry points and their set-up's lazy imports).
RIG_MODULES = (
    "suspension_sim.cli.main", "suspension_sim.cli.run", "suspension_sim.nodes.sim",
    "suspension_sim.model.sim_core", "suspension_sim.nodes.recorder",
    "controller_node.controller", "road_publisher.road_node", "suspension_sim.metrics.score",
)  # fmt: skip


def _import_s(env: dict[str, str], n: int = 3) -> tuple[float, float]:
    """Median wall and CPU seconds of importing :data:`RIG_MODULES` in a fresh process."""
    code = (
        f"import time; t, c = time.perf_counter(), time.process_time(); "
        f"import {', '.join(RIG_MODULES)}; "
        "print(time.perf_counter() - t, time.process_time() - c)"
    )
    walls, cpus = [], []
    for _ in range(n):
        r = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        wall, cpu = r.stdout.split()[-2:]
        walls.append(float(wall))
        cpus.append(float(cpu))
    return statistics.median(walls), statistics.median(cpus)


def bytecode_cost(work: Path) -> dict[str, float]:
    """Wall and CPU seconds to import :data:`RIG_MODULES` as this environment does (with
    ``PYTHONDONTWRITEBYTECODE`` set, ridelab's own modules are compiled from source in every
    process) and with their bytecode cached (``PYTHONPYCACHEPREFIX``, the worktree untouched)."""
    env = dict(os.environ)
    as_is = _import_s(env)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(work / "pycache")
    _import_s(env, 1)  # writes the bytecode
    cached = _import_s(env)
    return {
        "as_is": as_is[0], "as_is_cpu": as_is[1], "cached": cached[0], "cached_cpu": cached[1],
        "dont_write": "PYTHONDONTWRITEBYTECODE" in os.environ,
    }  # fmt: skip


def source_key_s() -> tuple[float, float]:
    """Wall and CPU seconds ``suspension_sim/__init__`` spends on the numba cache's source
    key (parse every numba source with ``ast``, hash them), timed on a second call."""
    code = (
        "import time, suspension_sim._numba_cache as c; "
        "t, p = time.perf_counter(), time.process_time(); c.source_key(c.numba_sources()); "
        "print(time.perf_counter() - t, time.process_time() - p)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    wall, cpu = r.stdout.split()[-2:]
    return float(wall), float(cpu)


def ridelab_cmd(out: Path, duration: float, domain: int, *extra: str) -> list[str]:
    exe = shutil.which("ridelab") or "ridelab"
    return [
        exe, "run", *RUN_ARGS, "--duration", str(duration), "--out", str(out),
        "--domain-id", str(domain), *extra,
    ]  # fmt: skip


def probe_env(probe_dir: Path, **extra: str) -> dict[str, str]:
    """This environment with :mod:`startup_probe` as every child's ``sitecustomize``."""
    site = probe_dir / "site"
    site.mkdir(parents=True, exist_ok=True)
    shutil.copy(HERE / "startup_probe.py", site / "sitecustomize.py")
    env = dict(os.environ, RIDELAB_STARTUP_PROBE_DIR=str(probe_dir), **extra)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(site), env.get("PYTHONPATH")) if p)
    return env


def children_cpu_s() -> tuple[float, float]:
    """User and system CPU seconds of every reaped descendant so far (``RUSAGE_CHILDREN``:
    a run's nodes are reaped by ``ridelab run``, which is reaped here)."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime, ru.ru_stime


def plain_run(work: Path, tag: str, duration: float, domain: int) -> dict:
    """One ``ridelab run`` without the probe: its wall seconds and the CPU seconds of all its
    processes (the CLI and every node; user, system)."""
    out = work / tag
    la = loadavg()
    u0, s0 = children_cpu_s()
    t0 = time.perf_counter()
    r = subprocess.run(ridelab_cmd(out, duration, domain), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    u1, s1 = children_cpu_s()
    if r.returncode != 0:
        raise SystemExit(f"ridelab run failed ({r.returncode}):\n{r.stderr[-3000:]}")
    return {"wall": wall, "cpu_user": u1 - u0, "cpu_sys": s1 - s0, "load": la}


def probed_run(work: Path, tag: str, duration: float, domain: int, **env_extra: str) -> dict:
    """One ``ridelab run`` with the probe; returns its events, spawns, probes and bag times."""
    from suspension_sim.bag.reader import read_bag

    out, probe_dir = work / tag, work / f"{tag}.probe"
    env = probe_env(probe_dir, **env_extra)
    cmd = ridelab_cmd(out, duration, domain, "--startup-timeout", "900")
    la = loadavg()
    t0 = time.time()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=3600)
    t1 = time.time()
    if r.returncode != 0:
        raise SystemExit(f"ridelab run failed ({r.returncode}):\n{r.stderr}")
    log_dir = out.parent / (out.name + ".logs")
    spawns = {p.stem: p.stat().st_mtime for p in log_dir.glob("*.pid")}
    t_state = read_bag(out, topics=["/vehicle/state"]).topics["/vehicle/state"].log_time_ns
    probes = load_probes(probe_dir)
    extra = {"bench.start": t0, "bench.end": t1}
    extra.update({"bag.first_state": t_state[0] * 1e-9, "bag.last_state": t_state[-1] * 1e-9})
    return {
        "load": la,
        "events": run_events(probes, spawns, extra),
        "spawns": spawns,
        "probes": probes,
        "settle_s": read_settle_s((log_dir / "params.yaml").read_text()),
        "wall": t1 - t0,
        "steps": int(t_state.size),
    }


def importtime_run(work: Path, tag: str, duration: float, domain: int) -> dict[str, dict]:
    """Import seconds by top package of each process of one run (``PYTHONPROFILEIMPORTTIME``;
    the nodes print to their logs, ``ridelab run`` to its stderr)."""
    out = work / tag
    env = dict(os.environ, PYTHONPROFILEIMPORTTIME="1")
    r = subprocess.run(
        ridelab_cmd(out, duration, domain), env=env, capture_output=True, text=True, timeout=3600
    )
    if r.returncode != 0:
        raise SystemExit(f"ridelab run (importtime) failed ({r.returncode}):\n{r.stderr[-3000:]}")
    texts = {"ridelab": r.stderr}
    for log in (out.parent / (out.name + ".logs")).glob("*.log"):
        texts[log.stem] = log.read_text(errors="replace")
    result = {}
    for name, text in texts.items():
        entries = parse_importtime(text)
        result[name] = {
            "total": sum(e.self_s for e in entries),
            "by_package": group_imports(entries),
        }
    return result


def hil_quick(work: Path) -> dict:
    """Wall seconds of ``ridelab hil-test --quick`` and the rig runs it made."""
    out = work / "hil"
    exe = shutil.which("ridelab") or "ridelab"
    la = loadavg()
    u0, s0 = children_cpu_s()
    t0 = time.perf_counter()
    r = subprocess.run(
        [exe, "hil-test", "--controller", "skyhook-onoff", "--quick", "--out", str(out)],
        capture_output=True, text=True, timeout=3600,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    u1, s1 = children_cpu_s()
    runs = sum(1 for _ in out.rglob("metadata.yaml"))
    cpu = (u1 - u0) + (s1 - s0)
    return {"wall": wall, "runs": runs, "code": r.returncode, "load": la, "cpu": cpu}


# -- reporting ---------------------------------------------------------------------------


def report_run(run: dict, base_s: float) -> tuple[list[Part], dict[str, float]]:
    """Print one probed run's critical path, matching split and per-process phases."""
    ev, probes = run["events"], run["probes"]
    parts = critical_path(ev, probes)
    total = ev["bench.end"] - ev["bench.start"]
    print(f"ridelab run lockstep, {run['steps']} states [load {run['load']}]")
    print(format_parts(parts, total, base_s))
    endpoints = {name: p["endpoints"] for name, p in probes.items()}
    split = matching_split(ev, endpoints, run["settle_s"])
    print("  matching wait, of which: " + ", ".join(f"{k} {v:.2f} s" for k, v in split.items()))
    print("  stop_all to each exit: " + ", ".join(f"{n} {t:.2f} s" for n, t in stop_order(ev)))
    cutoff = ev.get("bag.first_state", float("inf"))
    t_spawn = ev.get("ridelab.spawn_start", float("nan"))
    print("  per process, s (ready: its last endpoint or its matching wait before the first "
          "step; at: from the first spawn):")  # fmt: skip
    cols = ("loading", "waited", "rclpy", "set-up", "numba", "compiled", "imp@rdy", "CPU@rdy")
    print(f"    {'process':<11} " + " ".join(f"{c:>8}" for c in cols) + "   ready at")
    for name, data in sorted(probes.items()):
        if name == "ridelab":
            continue
        ph = list(node_phases(data, cutoff).values())
        ready = node_ready(data, cutoff)
        print(f"    {name:<11} " + " ".join(f"{v:8.2f}" for v in ph) + f"   {ready - t_spawn:8.2f}")
    for label, proc, a, b in IMPORT_PHASES:
        data = probes.get(proc)
        if data is None or a not in data["events"] or b not in data["events"]:
            continue
        rows = slow_imports(data, data["events"][a], data["events"][b])
        print(f"  slowest imports in {label}: " + "; ".join(
            f"{m} {dt:.2f} s ({', '.join(_packages(new, m))})" for m, dt, new in rows))  # fmt: skip
    sim = probes.get("sim_node", {}).get("numba")
    if sim:
        print(f"  sim node numba: {sim['s']:.2f} s in {sim['calls']} dispatches, of which "
              f"{sim['imports_s']:.2f} s importing numba's own modules")  # fmt: skip
    missing = sorted({m for p in probes.values() for m in p["missing"]})
    if missing:
        print(f"  probe hooks not found (their parts are NaN): {', '.join(missing)}")
    return parts, split


#: Packages listed first among those an import loaded (the slow ones of the rig).
HEAVY = ("scipy", "numba", "llvmlite", "numpy", "rclpy", "mcap", "rosbags", "lark", "yaml")


def _packages(new: list[str], module: str, top: int = 6) -> list[str]:
    """The public top packages an import loaded (:data:`HEAVY` ones first), without the
    imported one's own."""
    names = [n for n in new if not n.startswith("_") and n != top_package(module)]
    return sorted(names, key=lambda n: (HEAVY.index(n) if n in HEAVY else len(HEAVY), n))[:top]


def report_imports(imports: dict[str, dict], top: int = 8) -> None:
    print("import time by process and top package (-X importtime self times, s):")
    for name, data in sorted(imports.items(), key=lambda kv: -kv[1]["total"]):
        pkgs = ", ".join(f"{k} {v:.2f}" for k, v in list(data["by_package"].items())[:top])
        print(f"  {name:<12} {data['total']:5.2f}: {pkgs}")


def measure_baselines(work: Path) -> dict:
    """The baselines and single-candidate costs; prints them, returns the raw numbers."""
    res: dict = {"load_start": loadavg()}
    base = python_pass_s()
    bare = [bare_node(91) for _ in range(3)]
    disc = [bare_discovery(92 + i) for i in range(3)]
    ep = entry_point_lookup_s()
    bc, sk = bytecode_cost(work), source_key_s()
    acks = {"heartbeat 3 s (Fast DDS default)": ack_waits(work, 97, False),
            "rig profile (heartbeat 0.1 s)": ack_waits(work, 98, True)}  # fmt: skip
    res["ack_waits"] = acks
    res.update(python_pass_s=base, bare_node=bare, bare_discovery_s=disc, entry_point_s=ep)
    res.update(bytecode=bc, source_key_s=sk)
    bn = {k: statistics.median(b[k] for b in bare) for k in bare[0]}
    print(f"baseline python -c pass: {base:.3f} s [load {res['load_start']}]")
    print(
        "baseline bare rclpy node (median of 3), s: "
        + ", ".join(f"{k} {v:.3f}" for k, v in bn.items())
        + f" ({bn['wall'] / base:.1f}x python -c pass)"
    )
    print(
        f"baseline discovery of two bare rclpy processes: {', '.join(f'{d:.3f}' for d in disc)} s"
    )
    print(f"entry-point lookup of a node script (importlib.metadata): {ep:.3f} s")
    print(
        f"importing the rig's modules in one process: {bc['as_is']:.2f} s wall "
        f"({bc['as_is_cpu']:.2f} s CPU) as this environment does (PYTHONDONTWRITEBYTECODE "
        f"{'set' if bc['dont_write'] else 'unset'}), {bc['cached']:.2f} s "
        f"({bc['cached_cpu']:.2f} s CPU) with their bytecode cached"
    )
    for label, waits in acks.items():
        print(
            f"wait_for_all_acked after 100 samples, {label}: median {statistics.median(waits):.3f} "
            f"s, max {max(waits):.3f} s"
        )
    print(
        f"numba cache source key (ast + sha256 of the numba sources), per process: "
        f"{sk[0]:.3f} s wall, {sk[1]:.3f} s CPU"
    )
    return res


def measure(args: argparse.Namespace, work: Path) -> dict:
    """Every measurement of one invocation; prints as it goes, returns the raw numbers."""
    res = measure_baselines(work) | {"runs": [], "imports": []}
    base = res["python_pass_s"]
    if args.baselines_only:
        return res
    probed_run(work, "warmup", 0.1, 93)  # numba compiles into its cache if a kernel changed
    all_parts = []
    for i in range(args.repeat):
        run = probed_run(work, f"run{i}", args.duration, 94)
        parts, split = report_run(run, base)
        all_parts.append(parts)
        res["runs"].append(run | {"parts": [p.__dict__ for p in parts], "matching": split})
        imports = importtime_run(work, f"imp{i}", args.duration, 95)
        res["imports"].append(imports)
        report_imports(imports)
    res["plain"] = [plain_run(work, f"plain{i}", args.duration, 94) for i in range(args.repeat)]
    for r in res["plain"]:
        print(
            f"ridelab run without the probe: {r['wall']:.2f} s wall, CPU of all its processes "
            f"{r['cpu_user'] + r['cpu_sys']:.2f} s (user {r['cpu_user']:.2f}, system "
            f"{r['cpu_sys']:.2f}) [load {r['load']}]"
        )
    if args.repeat > 1:
        total = statistics.median(r["wall"] for r in res["runs"])
        print(f"median of {args.repeat} runs:")
        print(format_parts(median_parts(all_parts), total, base))
    if args.cold:
        cold_dir = work / "numba-cold"
        cold_dir.mkdir()
        run = probed_run(work, "cold", args.duration, 96, RIDELAB_NUMBA_CACHE_DIR=str(cold_dir))
        res["cold"] = {n: p["numba"] for n, p in run["probes"].items()} | {"wall": run["wall"]}
        print(f"cold numba cache [load {run['load']}]: run {run['wall']:.1f} s; " + ", ".join(
            f"{n} {p['numba']['s']:.1f} s ({p['numba']['misses']} compiled)"
            for n, p in sorted(run["probes"].items())))  # fmt: skip
    if not args.no_hil:
        res["hil"] = [hil_quick(work / f"hil{i}") for i in range(args.repeat)]
        for h in res["hil"]:
            print(
                f"hil-test --quick: {h['wall']:.1f} s for {h['runs']} rig runs "
                f"({h['wall'] / max(h['runs'], 1):.1f} s a run; exit {h['code']}; CPU of all "
                f"processes {h['cpu']:.1f} s) "
                f"[load {h['load']}]"
            )
    return res


def reprint(res: dict) -> None:
    """Print the probed runs of an earlier ``--json`` again (with this version's analysis)."""
    base = res["python_pass_s"]
    print(f"baseline python -c pass: {base:.3f} s [load {res['load_start']}]")
    all_parts = []
    for run, imports in zip(res["runs"], res["imports"], strict=True):
        all_parts.append(report_run(run, base)[0])
        report_imports(imports)
    if len(all_parts) > 1:
        total = statistics.median(r["wall"] for r in res["runs"])
        print(f"median of {len(all_parts)} runs:")
        print(format_parts(median_parts(all_parts), total, base))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated seconds per run")
    ap.add_argument("--repeat", type=int, default=3, help="probed runs (and hil batteries)")
    ap.add_argument("--cold", action="store_true", help="one more run on an empty numba cache")
    ap.add_argument("--no-hil", action="store_true", help="skip the hil-test --quick battery")
    ap.add_argument("--baselines-only", action="store_true", help="only the baselines")
    ap.add_argument("--json", help="also write the raw numbers to this file")
    ap.add_argument("--report", metavar="JSON", help="print the runs of an earlier --json")
    args = ap.parse_args()
    if args.report:
        reprint(json.loads(Path(args.report).read_text()))
        return 0
    print(f"machine: {os.cpu_count()} CPUs, {sys.executable}, python {sys.version.split()[0]}")
    with tempfile.TemporaryDirectory(prefix="bench-startup-") as d:
        res = measure(args, Path(d))
    res["load_end"] = loadavg()
    print(f"load at the end: {res['load_end']}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
