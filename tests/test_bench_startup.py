"""``benchmarks/bench_startup.py`` keeps working: its parsers and arithmetic
(``startup_analysis.py``) on captured output, its start-up probe (``startup_probe.py``) in
a bare Python process, and the functions the probe hooks still exist.

No ROS graph is started and no wall time is asserted.
"""

from __future__ import annotations

import ast
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_startup as bs  # noqa: E402
import startup_analysis as sa  # noqa: E402
import startup_probe  # noqa: E402  (inert without RIDELAB_STARTUP_PROBE_DIR)

# captured from a node log of a run with PYTHONPROFILEIMPORTTIME=1 (shortened)
IMPORTTIME_LOG = """\
import time: self [us] | cumulative | imported package
import time:       412 |        412 |   _io
import time:     15151 |      32142 |           enum
import time:      2310 |     731554 | numpy
import time:       120 |        120 |     numpy._utils
import time:     68790 |     101250 |   rclpy.node
[INFO] [1797573871.264687625] [recorder]: recording 8 topics to /tmp/r1
import time:      5000 |     180000 | rclpy
import time:      1700 |       1700 |       scipy.linalg._flapack
"""

ROS_LOG = """\
[INFO] [1797573871.264687625] [recorder]: recording 8 topics to /tmp/r1
some stray stdout line
[WARN] [1797573981.499610545] [recorder]: never appeared in the graph: /vehicle/sensors
"""


def _probe(name, events, cpu=None, imports=None, endpoints=(), numba_s=0.0, slow=()):
    return {
        "pid": 1,
        "name": name,
        "cmd": [],
        "events": events,
        "cpu": cpu or {},
        "import_s": imports or {},
        "endpoints": [list(e) for e in endpoints],
        "slow_imports": [list(s) for s in slow],
        "numba": {"s": numba_s, "calls": 1, "misses": 0, "in_import_s": 0.0, "imports_s": 0.0},
        "missing": [],
    }


@pytest.fixture
def run_probes(tmp_path):
    """A synthetic run: ridelab, sim node, controller, recorder (times in s from 100)."""
    probes = [
        _probe(
            "ridelab",
            {
                "site": 100.2,
                "plan_start": 101.0,
                "spawn_start": 102.0,
                "wait_end": 112.0,
                "stop_start": 112.5,
                "stop_end": 113.5,
                "summary_start": 113.5,
                "summary_end": 115.0,
                "exit": 115.1,
            },
            cpu={"site": 0.05, "plan_start": 0.5, "spawn_start": 1.0},
            imports={"site": 0.0, "plan_start": 0.7, "spawn_start": 1.5},
            slow=[("suspension_sim.control.gate", 101.1, 0.8, ["scipy", "suspension_sim"])],
        ),  # fmt: skip
        _probe(
            "sim_node",
            {
                "site": 102.5,
                "init_start": 104.0,
                "node_end": 104.5,
                "setup_end": 106.9,
                "wait_start": 107.0,
                "wait_end": 108.0,
                "ack_end": 110.5,
                "exit": 110.6,
            },
            cpu={"site": 0.05, "init_start": 0.6, "node_end": 0.7, "wait_start": 1.6},
            imports={"site": 0.0, "init_start": 1.4, "node_end": 1.6, "wait_start": 3.0},
            endpoints=[("/vehicle/state", 104.6), ("/damper/command", 104.7)],
            numba_s=1.1,
        ),  # fmt: skip
        _probe(
            "controller",
            {
                "site": 102.4,
                "message_start": 103.0,  # loaded, then waited for its start message
                "message_end": 104.1,
                "init_start": 104.2,
                "node_end": 104.6,
                "wait_start": 108.05,
                "exit": 112.6,
            },
            endpoints=[("/vehicle/state", 107.2), ("/damper/command", 107.3)],
        ),
        _probe(
            "recorder",
            {"site": 102.3, "init_start": 103.0, "node_end": 103.4, "exit": 113.4},
            endpoints=[("/vehicle/state", 107.1), ("/rig/status", 108.5)],
        ),
    ]
    d = tmp_path / "probe"
    d.mkdir()
    for p in probes:
        (d / f"{p['name']}-1.json").write_text(json.dumps(p))
    spawns = {"recorder": 102.05, "controller": 102.1, "sim_node": 102.3}
    extra = {"bench.start": 100.0, "bench.end": 115.3}
    extra.update({"bag.first_state": 108.1, "bag.last_state": 109.4})
    return sa.load_probes(d), spawns, extra


def test_parse_importtime_skips_other_lines_and_reads_depth():
    entries = sa.parse_importtime(IMPORTTIME_LOG)
    assert [e.module for e in entries] == [
        "_io", "enum", "numpy", "numpy._utils", "rclpy.node", "rclpy", "scipy.linalg._flapack",
    ]  # fmt: skip
    numpy = entries[2]
    assert numpy.depth == 0 and numpy.self_s == pytest.approx(2.31e-3)
    assert numpy.cumulative_s == pytest.approx(0.731554)
    assert entries[1].depth == 5 and entries[4].depth == 1


def test_group_imports_sums_self_times_by_top_package_largest_first():
    groups = sa.group_imports(sa.parse_importtime(IMPORTTIME_LOG))
    assert list(groups)[0] == "rclpy"
    assert groups["rclpy"] == pytest.approx(0.06879 + 0.005)
    assert groups["numpy"] == pytest.approx(0.00231 + 0.00012)
    assert groups["scipy"] == pytest.approx(0.0017)
    assert sum(groups.values()) == pytest.approx(
        sum(e.self_s for e in sa.parse_importtime(IMPORTTIME_LOG))
    )


def test_parse_ros_log():
    lines = sa.parse_ros_log(ROS_LOG)
    assert [(lv, node) for lv, _, node, _ in lines] == [("INFO", "recorder"), ("WARN", "recorder")]
    assert lines[0][1] == pytest.approx(1797573871.264687625)
    assert lines[1][3] == "never appeared in the graph: /vehicle/sensors"


def test_critical_path_adds_up_to_the_wall_time(run_probes):
    probes, spawns, extra = run_probes
    ev = sa.run_events(probes, spawns, extra)
    parts = sa.critical_path(ev, probes)
    assert [p.label for p in parts] == [label for label, _, _ in sa.CRITICAL_PATH]
    walls = {p.label: p.wall_s for p in parts}
    assert sum(walls.values()) == pytest.approx(extra["bench.end"] - extra["bench.start"])
    assert walls["sim node: loading left at its start message"] == pytest.approx(1.7)
    assert walls["stepping"] == pytest.approx(1.3)
    assert walls["sim node: interpreter teardown"] == pytest.approx(1.4)
    by_label = {p.label: p for p in parts}
    # CPU and import seconds only where both ends are events of one process
    assert by_label["sim node: set-up (numba cache load)"].cpu_s == pytest.approx(0.9)
    assert by_label["sim node: set-up (numba cache load)"].import_s == pytest.approx(1.4)
    assert math.isnan(by_label["stepping"].cpu_s)
    assert math.isnan(by_label["start messages to the nodes (the sim node's last)"].import_s)


def test_a_missing_event_makes_its_parts_nan(run_probes):
    probes, spawns, extra = run_probes
    del probes["sim_node"]["events"]["ack_end"]
    parts = {p.label: p.wall_s for p in sa.critical_path(sa.run_events(probes, spawns, extra))}
    assert math.isnan(parts["sim node: acks"]) and math.isnan(
        parts["sim node: destroy, rclpy shutdown"]
    )
    assert parts["stepping"] == pytest.approx(1.3)


def test_matching_split_and_stop_order(run_probes):
    probes, spawns, extra = run_probes
    ev = sa.run_events(probes, spawns, extra)
    endpoints = {n: p["endpoints"] for n, p in probes.items()}
    split = sa.matching_split(ev, endpoints, 0.5)
    # the controller's /damper/command publisher came last, 0.3 s into the 1 s wait
    assert split["waiting for the other nodes' endpoints"] == pytest.approx(0.3)
    assert split["settle_s (fixed)"] == pytest.approx(0.5)
    assert split["discovery after they exist"] == pytest.approx(0.2)
    assert sa.stop_order(ev) == [
        ("controller", pytest.approx(0.1)), ("recorder", pytest.approx(0.9)),
    ]  # fmt: skip


def test_node_phases_and_slow_imports(run_probes):
    probes, _, _ = run_probes
    sim = sa.node_phases(probes["sim_node"], cutoff=108.1)
    assert sim["loading"] == pytest.approx(1.5)  # started cold: no start message
    assert sim["waiting for its start message"] == 0.0
    assert sim["rclpy.init + participant"] == pytest.approx(0.5)
    assert sim["set-up to ready"] == pytest.approx(2.5)  # its matching wait from 107.0
    assert sim["numba"] == pytest.approx(1.1)
    assert sim["CPU at ready"] == pytest.approx(1.6)
    assert sim["imports at ready"] == pytest.approx(3.0)
    rec = sa.node_phases(probes["recorder"], cutoff=108.1)
    assert rec["set-up to ready"] == pytest.approx(107.1 - 103.4)  # /rig/status came later
    ctl = sa.node_phases(probes["controller"], cutoff=108.1)
    assert ctl["set-up to ready"] == pytest.approx(107.3 - 104.6)  # not its first command
    assert ctl["loading"] == pytest.approx(0.6)  # warm: loaded by 103.0
    assert ctl["waiting for its start message"] == pytest.approx(1.1)
    rows = sa.slow_imports(probes["ridelab"], 101.0, 102.0)
    assert rows == [("suspension_sim.control.gate", 0.8, ["scipy", "suspension_sim"])]
    assert sa.slow_imports(probes["ridelab"], 102.0, 103.0) == []


def test_format_and_median_parts():
    runs = [
        [sa.Part("a", 1.0, 0.5, 0.2), sa.Part("b", 3.0)],
        [sa.Part("a", 2.0, 0.7, 0.4), sa.Part("b", 1.0)],
        [sa.Part("a", 4.0, 0.6, 0.3), sa.Part("b", 2.0)],
    ]
    med = sa.median_parts(runs)
    assert (med[0].label, med[0].wall_s, med[0].cpu_s, med[0].import_s) == ("a", 2.0, 0.6, 0.3)
    assert med[1].wall_s == 2.0 and math.isnan(med[1].cpu_s)
    table = sa.format_parts([sa.Part("slow", 3.0), sa.Part("fast", 1.0)], 4.0, 0.5).splitlines()
    assert table[1].split()[:3] == ["slow", "3.00", "75.0%"]  # ranked by wall time
    assert table[-1].split()[:4] == ["total", "(wall)", "4.00", "100.0%"]


def test_read_settle_s():
    params = "sim_node:\n  ros__parameters:\n    mode: lockstep\n    settle_s: 0.25\n"
    assert sa.read_settle_s(params) == 0.25
    assert sa.read_settle_s("sim_node:\n  ros__parameters:\n    mode: lockstep\n") == 0.5


def test_probe_records_a_bare_process_and_patches_the_launcher(tmp_path):
    """The probe as ``sitecustomize``: events, import seconds, slow imports, and the
    post-import hook wrapping ``ProcessGroup`` (no ROS needed to import the launcher)."""
    env = bs.probe_env(tmp_path)
    code = (
        "from suspension_sim.rig.launcher import ProcessGroup as G; "
        "print(all(hasattr(getattr(G, m), '__wrapped__') "
        "for m in ('start', 'wait_for', 'stop_all')))"
    )
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "True"
    probes = sa.load_probes(tmp_path)
    data = probes["python-c"]
    assert {"site", "exit"} <= set(data["events"])
    assert data["events"]["exit"] >= data["events"]["site"]
    assert data["import_s"]["exit"] > 0.0
    assert any(name.startswith("suspension_sim") for name, *_ in data["slow_imports"])
    assert data["missing"] == []
    assert os.environ.get("RIDELAB_STARTUP_PROBE_DIR") is None


def _source(module: str) -> Path:
    """``suspension_sim.nodes.sim`` -> ``src/suspension_sim/suspension_sim/nodes/sim.py``."""
    return ROOT / "src" / module.split(".")[0] / (module.replace(".", "/") + ".py")


def _methods(path: Path, cls: str | None) -> set[str]:
    tree = ast.parse(path.read_text())
    if cls is None:
        return {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name == cls:
            return {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return set()


HOOKED = [
    (module, cls, {hook[0] for hook in hooks})
    for module, (cls, hooks) in startup_probe._CLASS_HOOKS.items()
] + [
    ("suspension_sim.cli.run", None, {"build_plan"}),
    ("suspension_sim.report.summary", None, {"print_bag_summary"}),
]


@pytest.mark.parametrize("module, cls, names", HOOKED)
def test_the_functions_the_probe_hooks_exist(module, cls, names):
    """A rename would leave the benchmark's parts NaN: update ``startup_probe.py`` with it."""
    missing = names - _methods(_source(module), cls)
    assert not missing, f"{module}: {cls or 'module'} has no {sorted(missing)}"
