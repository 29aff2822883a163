"""The rig's start-up wait: step 0 only once the recorder has matched every publisher it records.

An external controller's writer does not wait for the recorder (ours does, ``wait_subscribers``),
so before the recorder's report (``/recorder/matched``) was part of the sim node's start-up
wait, a 1 s lockstep run (0.3 s of stepping) could end before the recorder had discovered the
controller: 1 run in 5 had no command in its bag. Run inside ``/work/wt-tools/netns-run``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

CONTROLLER = Path(__file__).parent / "fixtures" / "external_controller.py"
RUNS = 3


def test_recorder_ready_compares_its_matches_with_the_graph():
    from suspension_sim.nodes.sim_startup import recorder_matched, recorder_ready

    graph = {"/vehicle/state": 1, "/damper/command": 1, "/road/segments": 1}
    node = SimpleNamespace(count_publishers=lambda topic: graph.get(topic, 0))
    assert not recorder_ready(node, None, frozenset())  # no report yet
    late = {"/vehicle/state": 1, "/damper/command": 0, "/road/segments": 1, "/clock": 0}
    assert not recorder_ready(node, late, frozenset())
    assert recorder_ready(node, late, frozenset({"/damper/command"}))  # the controller has gone
    assert recorder_ready(node, dict(late, **{"/damper/command": 1}), frozenset())
    msg = SimpleNamespace(values=[SimpleNamespace(key="/clock", value="2")])
    assert recorder_matched(msg) == {"/clock": 2}


class _FakeSim:
    """What the start-up wait reads of a sim node: a graph where every reader has matched and
    the controller's command writer exists, and a recorder whose report counts that writer
    only after ``late`` polls (a recorder slow to discover the controller)."""

    def __init__(self, late: int) -> None:
        counts = {"/vehicle/state": 3, "/clock": 1, "/rig/status": 1, "/diagnostics": 1}
        writer = lambda topic: SimpleNamespace(  # noqa: E731 - a matched writer of the sim node
            topic_name=topic, get_subscription_count=lambda: counts.get(topic, 0)
        )
        self.p = {"mode": "lockstep", "startup_timeout_s": 30.0, "wait_subscribers": 3,
                  "sensors": False, "settle_s": 0.0, "wait_recorder": True}  # fmt: skip
        self.pub_state, self.pub_clock = writer("/vehicle/state"), writer("/clock")
        self.pub_status, self.pub_diag = writer("/rig/status"), writer("/diagnostics")
        self.pub_failsafe = writer("/rig/failsafe")
        self.sub_cmd = SimpleNamespace(get_publisher_count=lambda: 1)
        publishers = {"/vehicle/state": 1, "/damper/command": 1}
        self.node = SimpleNamespace(
            count_subscribers=lambda topic: counts.get(topic, 0),
            count_publishers=lambda topic: publishers.get(topic, 0),
            create_subscription=lambda *a, **k: "recorder-report",
            destroy_subscription=lambda sub: None,
        )
        self.spinner = SimpleNamespace(take=self._take)
        self.controller_gone = False
        self.polls, self.late, self.reported = 0, late, None

    def _report(self, command_publishers: int):
        values = {"/vehicle/state": 1, "/damper/command": command_publishers}
        return SimpleNamespace(
            values=[SimpleNamespace(key=k, value=str(v)) for k, v in values.items()]
        )

    def _take(self, sub):
        """The recorder's report, once each time what it has matched changes."""
        level = int(self.polls >= self.late)
        if level == self.reported:
            return None
        self.reported = level
        return self._report(level)

    def _wait(self, timeout_s: float) -> None:
        self.polls += 1

    def _take_segments(self) -> None:
        pass


def test_step_0_waits_until_the_recorder_has_matched_the_command_writer():
    """The sim node's graph is connected (every reader matched, the controller's writer
    there), but the recorder has not matched that writer for 5 polls: step 0 waits for its
    report. Before, the wait returned at once, and an external controller's commands of a
    short run could all be published before the recorder had discovered it."""
    pytest.importorskip("rclpy", reason="needs the ROS 2 environment (run via tools/run)")
    from suspension_sim.nodes.sim import SimNode

    sim = _FakeSim(late=5)
    SimNode._wait_for_graph(sim)
    assert sim.polls >= 5


@pytest.mark.ros
@pytest.mark.slow
def test_every_step_of_short_external_controller_runs_has_its_command_in_the_bag(tmp_path):
    """Three 1 s lockstep runs with an external controller (0.3 s of stepping each): every
    bag has a command for every state that was answered (0 to 999 of 1001)."""
    pytest.importorskip("rclpy", reason="needs the ROS 2 environment (run via tools/run)")
    from node_process import run_with_external_controller
    from suspension_sim.bag import read_bag

    for i in range(RUNS):
        out = tmp_path / f"ext{i}"
        done = run_with_external_controller(out, CONTROLLER)
        assert done.returncode == 0, done.stderr
        bag = read_bag(out)
        assert len(bag.topics["/vehicle/state"].messages) == 1001
        steps = bag.topics["/damper/command"].fields(["state_step"])["state_step"]
        missing = sorted(set(range(1000)) - set(np.asarray(steps).tolist()))
        assert not missing, f"run {i}: no command recorded for {len(missing)} steps: {missing[:5]}"


def _duration_s(element) -> float:
    return (
        float(element.findtext("{*}sec", "0")) + float(element.findtext("{*}nanosec", "0")) * 1e-9
    )


@pytest.mark.parametrize("name", ["fastdds_rig.xml", "fastdds_rig_network.xml"])
def test_the_rig_profiles_shorten_the_participant_lease(name):
    """A killed node's readers hold the sim node's writes until its lease expires: the rig's
    participants announce every 0.1 s (10 times every 20 ms when they start, for a quick
    discovery) and are dropped 3 s after their last sign of life (Fast DDS's defaults: 3 s,
    5 times every 0.1 s and 20 s)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(Path(__file__).parents[1] / "src" / "suspension_sim" / "config" / name)
    (participant,) = root.iterfind(".//{*}participant[@is_default_profile='true']")
    discovery = participant.find("{*}rtps/{*}builtin/{*}discovery_config")
    lease = _duration_s(discovery.find("{*}leaseDuration"))
    announcement = _duration_s(discovery.find("{*}leaseAnnouncement"))
    initial = discovery.find("{*}initialAnnouncements")
    first = (int(initial.findtext("{*}count")), _duration_s(initial.find("{*}period")))
    assert (lease, announcement, first) == (3.0, 0.1, (10, 0.02))


NODE_SCRIPT = """
import atexit, sys
from ridelab_ros.lifecycle import run_node
atexit.register(lambda: print("interpreter teardown", flush=True))
code = run_node("probe", lambda: __import__("rclpy").create_node("probe"), lambda n, s: 4,
                fast_exit=True)
print("returned", code, flush=True)
sys.exit(code)
"""


@pytest.mark.ros
@pytest.mark.parametrize("fast", [True, False])
def test_a_rig_node_ends_without_the_interpreter_teardown(fast):
    """With ``RIDELAB_FAST_EXIT=1`` (``ridelab run``'s nodes) a node process ends at once
    after rclpy's shutdown, with its exit code; without it (``ros2 run``), as before."""
    pytest.importorskip("rclpy", reason="needs the ROS 2 environment (run via tools/run)")
    import os

    from ridelab_ros.lifecycle import FAST_EXIT_VAR

    env = dict(os.environ, **{FAST_EXIT_VAR: "1" if fast else ""})
    env.pop("COVERAGE_PROCESS_START", None)
    done = subprocess.run(
        [sys.executable, "-c", NODE_SCRIPT], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 4, done.stderr
    lines = done.stdout.split()
    assert ("teardown" in lines) is not fast and ("returned" in lines) is not fast


def test_only_the_ridelab_run_command_line_skips_the_teardown(monkeypatch):
    from suspension_sim.cli.run import _is_the_command

    monkeypatch.delenv("COVERAGE_PROCESS_START", raising=False)
    for argv, want in (
        (["/usr/bin/ridelab", "run", "--out", "x"], True),
        (["/x/suspension_sim/cli/__main__.py", "run"], True),
        (["/x/suspension_sim/cli/__main__.py", "hil-test"], False),
        (["/usr/bin/pytest", "run"], False),
    ):
        monkeypatch.setattr(sys, "argv", argv)
        assert _is_the_command() is want, argv
    monkeypatch.setattr(sys, "argv", ["/usr/bin/ridelab", "run"])
    monkeypatch.setenv("COVERAGE_PROCESS_START", "setup.cfg")
    assert not _is_the_command()
