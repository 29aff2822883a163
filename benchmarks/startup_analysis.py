"""The analysis of ``bench_startup.py``: parsing and arithmetic on what a run left behind.

Pure functions over text and the probe's records (:mod:`startup_probe`): ``-X importtime``
lines, ROS log lines, the probe's JSON files, the critical path of ``ridelab run`` part by
part, the sim node's matching wait split, each process's phases, tables. No ROS, no
subprocess; ``tests/test_bench_startup.py`` runs them on captured output.
"""

from __future__ import annotations

import json
import re
import statistics
from dataclasses import dataclass
from pathlib import Path

#: The sim node's default ``settle_s`` (``suspension_sim.nodes.sim``), used when the run's
#: parameter file does not set it.
DEFAULT_SETTLE_S = 0.5

IMPORTTIME_RE = re.compile(r"^import time:\s+(\d+)\s+\|\s+(\d+)\s+\|(\s*)(\S+)\s*$")
ROS_LOG_RE = re.compile(r"^\[(\w+)\] \[(\d+(?:\.\d+)?)\] \[([^\]]+)\]: (.*)$")


@dataclass(frozen=True)
class ImportEntry:
    """One line of ``python -X importtime``: self and cumulative seconds, nesting depth."""

    self_s: float
    cumulative_s: float
    depth: int
    module: str


def parse_importtime(text: str) -> list[ImportEntry]:
    """The ``import time:`` lines of ``text`` (other lines, e.g. a node's log, are skipped)."""
    out = []
    for line in text.splitlines():
        m = IMPORTTIME_RE.match(line.rstrip("\n"))
        if m:
            depth = (len(m.group(3)) - 1) // 2
            out.append(
                ImportEntry(int(m.group(1)) * 1e-6, int(m.group(2)) * 1e-6, depth, m.group(4))
            )
    return out


def top_package(module: str) -> str:
    """``rclpy.node`` -> ``rclpy``; private C parts (``_ctypes``) stay as they are."""
    return module.split(".", 1)[0]


def group_imports(entries: list[ImportEntry]) -> dict[str, float]:
    """Import seconds by top package (sums of self times), largest first.

    Self times add up to the whole import time without double counting; a package's
    figure is the time spent executing its own modules, not the packages it pulls in.
    """
    sums: dict[str, float] = {}
    for e in entries:
        key = top_package(e.module)
        sums[key] = sums.get(key, 0.0) + e.self_s
    return dict(sorted(sums.items(), key=lambda kv: -kv[1]))


def parse_ros_log(text: str) -> list[tuple[str, float, str, str]]:
    """``(level, time, logger, message)`` of each ROS log line of a node's log."""
    out = []
    for line in text.splitlines():
        m = ROS_LOG_RE.match(line)
        if m:
            out.append((m.group(1), float(m.group(2)), m.group(3), m.group(4)))
    return out


def load_probes(probe_dir: Path) -> dict[str, dict]:
    """The probe records of a run by process name (``sim_node``, ``ridelab``, ...)."""
    out = {}
    for path in sorted(probe_dir.glob("*.json")):
        data = json.loads(path.read_text())
        out[data["name"]] = data
    return out


def run_events(
    probes: dict[str, dict], spawns: dict[str, float], extra: dict[str, float]
) -> dict[str, float]:
    """One flat ``process.event -> time`` map of a run: the probes' events, each node's
    spawn time (``<node>.spawn``) and ``extra`` (``bench.*``, ``bag.*``)."""
    ev = dict(extra)
    for name, data in probes.items():
        for key, t in data["events"].items():
            ev[f"{name}.{key}"] = t
    for name, t in spawns.items():
        ev[f"{name}.spawn"] = t
    return ev


#: The critical path of ``ridelab run``: consecutive intervals from its start to its exit.
#: The nodes' processes start when the plan begins (warm start, ``ridelab_ros.warm``): a
#: node's ``spawn`` is when it is sent its start message, and what it had still to load
#: then is on the path.
CRITICAL_PATH = (
    ("ridelab: process start", "bench.start", "ridelab.site"),
    ("ridelab: imports", "ridelab.site", "ridelab.plan_start"),
    (
        "ridelab: plan, config (the nodes load meanwhile)",
        "ridelab.plan_start",
        "ridelab.spawn_start",
    ),
    ("start messages to the nodes (the sim node's last)", "ridelab.spawn_start", "sim_node.spawn"),
    ("sim node: loading left at its start message", "sim_node.spawn", "sim_node.init_start"),
    ("sim node: rclpy.init + DDS participant", "sim_node.init_start", "sim_node.node_end"),
    ("sim node: set-up (numba cache load)", "sim_node.node_end", "sim_node.wait_start"),
    ("sim node: matching wait", "sim_node.wait_start", "sim_node.wait_end"),
    ("first step", "sim_node.wait_end", "bag.first_state"),
    ("stepping", "bag.first_state", "bag.last_state"),
    ("sim node: acks", "bag.last_state", "sim_node.ack_end"),
    ("sim node: destroy, rclpy shutdown", "sim_node.ack_end", "sim_node.exit"),
    ("sim node: interpreter teardown", "sim_node.exit", "ridelab.wait_end"),
    ("launcher: fixed 0.5 s sleep", "ridelab.wait_end", "ridelab.stop_start"),
    ("stopping the nodes, bag close", "ridelab.stop_start", "ridelab.stop_end"),
    ("run summary (reads the bag)", "ridelab.stop_end", "ridelab.summary_end"),
    ("ridelab: exit", "ridelab.summary_end", "bench.end"),
)


@dataclass(frozen=True)
class Part:
    """One part of a run: wall seconds and, when both ends are events of the same process,
    that process's CPU seconds and wall seconds in imports over it (NaN otherwise)."""

    label: str
    wall_s: float
    cpu_s: float = float("nan")
    import_s: float = float("nan")


def _same_process(probes: dict[str, dict], a: str, b: str, key: str) -> float:
    pa, _, ea = a.partition(".")
    pb, _, eb = b.partition(".")
    data = probes.get(pa)
    if pa != pb or data is None or ea not in data[key] or eb not in data[key]:
        return float("nan")
    return data[key][eb] - data[key][ea]


def critical_path(ev: dict[str, float], probes: dict[str, dict] | None = None) -> list[Part]:
    """Each :data:`CRITICAL_PATH` part of a run (NaN where an event is missing)."""
    probes = probes or {}
    nan = float("nan")
    return [
        Part(
            label,
            ev.get(b, nan) - ev.get(a, nan),
            _same_process(probes, a, b, "cpu"),
            _same_process(probes, a, b, "import_s"),
        )
        for label, a, b in CRITICAL_PATH
    ]


def stop_order(ev: dict[str, float]) -> list[tuple[str, float]]:
    """Seconds from ``stop_all`` to each node's exit (``atexit``), in exit order."""
    t0 = ev.get("ridelab.stop_start")
    if t0 is None:
        return []
    exits = [(k[: -len(".exit")], t - t0) for k, t in ev.items() if k.endswith(".exit")]
    return sorted((x for x in exits if x[1] >= 0 and x[0] != "ridelab"), key=lambda x: x[1])


def slow_imports(data: dict, t_from: float, t_to: float, top: int = 3) -> list[tuple]:
    """The slowest outermost imports a process started in ``[t_from, t_to)``:
    ``(module, seconds, top packages it loaded)``, slowest first."""
    rows = [
        (name, dt, new) for name, t, dt, new in data.get("slow_imports", []) if t_from <= t < t_to
    ]
    return sorted(rows, key=lambda r: -r[1])[:top]


#: Parts whose imports ``bench_startup.py`` lists: (label, process, start event, end event).
IMPORT_PHASES = (
    ("ridelab imports", "ridelab", "site", "plan_start"),
    ("ridelab plan", "ridelab", "plan_start", "spawn_start"),
    ("ridelab summary", "ridelab", "summary_start", "summary_end"),
    ("sim node imports", "sim_node", "site", "init_start"),
    ("sim node set-up", "sim_node", "node_end", "wait_start"),
)


def matching_split(
    ev: dict[str, float], endpoints: dict[str, list], settle_s: float
) -> dict[str, float]:
    """The sim node's matching wait, split: waiting for the other nodes to create the
    endpoints it waits for (``/vehicle/state`` subscriptions, the ``/damper/command``
    publisher), discovery once they exist, and the fixed settle time."""
    start, end = ev.get("sim_node.wait_start"), ev.get("sim_node.wait_end")
    if start is None or end is None:
        return {}
    needed = [
        t
        for name, eps in endpoints.items()
        if name != "sim_node"
        for topic, t in eps
        if topic in ("/vehicle/state", "/damper/command") and t <= end
    ]
    others_ready = max(needed, default=start)
    waiting = max(0.0, others_ready - start)
    settle = min(settle_s, end - start)
    return {
        "waiting for the other nodes' endpoints": waiting,
        "discovery after they exist": max(0.0, end - start - waiting - settle),
        "settle_s (fixed)": settle,
    }


def node_phases(data: dict, cutoff: float) -> dict[str, float]:
    """Per process: loading (imports and a warm start's preload), waiting for the start
    message (:mod:`ridelab_ros.warm`), rclpy + participant, set-up until
    :func:`node_ready` before ``cutoff`` (the sim node's first step), numba seconds, import
    and CPU seconds at that point (NaN where unknown)."""
    e, nan = data["events"], float("nan")
    ready = node_ready(data, cutoff)
    loaded = e.get("message_start", e.get("init_start", nan))  # a warm start waits there
    return {
        "loading": loaded - e.get("site", nan),
        "waiting for its start message": e.get("message_end", loaded) - loaded,
        "rclpy.init + participant": e.get("node_end", nan) - e.get("init_start", nan),
        "set-up to ready": ready - e.get("node_end", nan),
        "numba": data["numba"]["s"],
        "numba compilations": float(data["numba"]["misses"]),
        "imports at ready": _value_at(data, "import_s", ready),
        "CPU at ready": _value_at(data, "cpu", ready),
    }


def node_ready(data: dict, cutoff: float) -> float:
    """When a process was ready: its last endpoint created before ``cutoff``, or for the
    sim node the start of its matching wait (``_wait_for_graph``, after its set-up; the
    controller's wait comes with its first command); NaN if neither."""
    times = [t for _, t in data["endpoints"] if t <= cutoff]
    wait = data["events"].get("wait_start")
    if "setup_end" in data["events"] and wait is not None and wait <= cutoff:
        times.append(wait)
    return max(times, default=float("nan"))


def _value_at(data: dict, key: str, t: float) -> float:
    """``data[key]`` (CPU or import seconds) at the process's last event no later than ``t``."""
    best = float("nan")
    times = sorted((te, data[key][k]) for k, te in data["events"].items() if k in data[key])
    for te, cpu in times:
        if te <= t:
            best = cpu
    return best


def _nan_last(x: float) -> float:
    return -x if x == x else float("inf")


def format_parts(parts: list[Part], total: float, baseline_s: float) -> str:
    """A table ranked by wall seconds: share of ``total``, multiple of ``baseline_s``, and
    the CPU and import seconds of the process the part lies in."""
    width = max(len(p.label) for p in parts)
    cols = ("wall s", "share", "x pass", "CPU s", "imp s")
    lines = [f"  {'part':<{width}}  " + "  ".join(f"{c:>6}" for c in cols)]
    for p in sorted(parts, key=lambda p: _nan_last(p.wall_s)):
        lines.append(
            f"  {p.label:<{width}}  {p.wall_s:6.2f}  {100 * p.wall_s / total:5.1f}%  "
            f"{p.wall_s / baseline_s:6.1f}  {p.cpu_s:6.2f}  {p.import_s:6.2f}"
        )
    lines.append(f"  {'total (wall)':<{width}}  {total:6.2f}  100.0%  {total / baseline_s:6.1f}")
    return "\n".join(lines)


def median_parts(runs: list[list[Part]]) -> list[Part]:
    """Part-by-part medians over repeated runs (labels from the first run)."""
    return [
        Part(
            p.label,
            *(
                statistics.median(getattr(run[i], f) for run in runs)
                for f in ("wall_s", "cpu_s", "import_s")
            ),
        )  # fmt: skip
        for i, p in enumerate(runs[0])
    ]


def read_settle_s(params_yaml: str) -> float:
    """The sim node's ``settle_s`` in a run's parameter file, else the node's default."""
    m = re.search(r"^\s+settle_s:\s*([0-9.eE+-]+)\s*$", params_yaml, re.M)
    return float(m.group(1)) if m else DEFAULT_SETTLE_S
