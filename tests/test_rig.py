"""The ROS 2 rig end to end: ``ridelab run`` with every node as its own process.

Each test runs ``ridelab run`` as a subprocess on its own ROS_DOMAIN_ID
(``--domain-id``, range 80-89 for this file) with localhost-only discovery.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def ridelab(*args: str, timeout: float = 180.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "suspension_sim.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def run_rig(
    tmp_path: Path, name: str, domain: int, *extra: str, road: str = "iso8608:C", **kw
) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path / name
    args = [
        "run", "--vehicle", "verros2005", "--road", road, "--seed", "3",
        "--controller", "skyhook-onoff", "--speed", "20", "--duration", "2",
        "--out", str(out), "--domain-id", str(domain), *extra,
    ]  # fmt: skip
    return out, ridelab(*args, **kw)


def offline_states(
    vehicle: str, road_spec: str, seed: int, controller: str, speed: float, duration: float
):
    """``/vehicle/state`` columns of the offline closed loop (``ridelab simulate`` code path)."""
    import tempfile

    from road_publisher.spec import parse_road_spec
    from suspension_sim.bag.offline import write_offline_bag
    from suspension_sim.bag.reader import read_bag
    from suspension_sim.cli.run_args import resolve_road_spec
    from suspension_sim.control.defaults import resolve_controller
    from suspension_sim.model.simulate import simulate
    from suspension_sim.model.vehicle_file import load_vehicle

    veh = load_vehicle(vehicle)
    road = parse_road_spec(resolve_road_spec(road_spec, veh), seed=seed)
    res = simulate(
        veh, road, speed_mps=speed, duration_s=duration,
        controller=resolve_controller(controller, veh),
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as d:
        write_offline_bag(Path(d) / "off", res, road, {})
        return read_bag(Path(d) / "off").columns


def assert_same_states(a: dict, b: dict, rtol: float = 1e-12) -> None:
    assert sorted(a) == sorted(b)
    for key in a:
        x = np.asarray(a[key], dtype=float)
        y = np.asarray(b[key], dtype=float)
        assert x.shape == y.shape, key
        scale = np.maximum(np.abs(x), np.abs(y))
        bad = np.abs(x - y) > rtol * scale
        assert not bad.any(), f"{key}: first difference at row {int(np.argmax(bad))}"


def test_lockstep_equals_offline_and_repeats_on_the_recorded_road(tmp_path):
    from suspension_sim.bag.reader import read_bag

    out1, r1 = run_rig(tmp_path, "a", 80)
    assert r1.returncode == 0, r1.stderr
    # the second run drives over the road recorded by the first (ridelab replay --road-only)
    out2, r2 = run_rig(tmp_path, "b", 81, road=f"bag:{out1}")
    assert r2.returncode == 0, r2.stderr
    live1 = read_bag(out1).columns
    live2 = read_bag(out2).columns
    assert live1["sim_time_s"].size == 2001
    assert_same_states(live1, live2, rtol=0.0)
    offline = offline_states("verros2005", "iso8608:C", 3, "skyhook-onoff", 20.0, 2.0)
    assert_same_states(live1, offline)
    # the summary names the headline metrics
    assert "a_w" in r1.stdout and "DLC" in r1.stdout
    # the nodes ran with the rig's Fast DDS profile, which the run's configuration records
    # and Fast DDS parsed (it logs an XMLPARSER error for a file it cannot read)
    import json

    from suspension_sim.rig.launcher import fastdds_profile

    logs = out1.parent / (out1.name + ".logs")
    middleware = json.loads((logs / "config.json").read_text())["middleware"]
    assert middleware["fastdds_profiles_file"] == str(fastdds_profile())
    assert "nack_supression_duration" in middleware["fastdds_profiles_xml"]
    for log in logs.glob("*.log"):
        assert "XMLPARSER" not in log.read_text(), log.name


def test_bad_parameter_fails_fast_with_the_nodes_message(tmp_path):
    params = tmp_path / "bad.yaml"
    params.write_text(
        textwrap.dedent(
            """
            sim_node:
              ros__parameters:
                dt_s: 5.0
            """
        )
    )
    out, r = run_rig(tmp_path, "bad", 82, "--params", str(params), timeout=90)
    assert r.returncode != 0
    assert "sim_node" in r.stderr
    assert "dt_s" in r.stderr  # the node's own message about the parameter


def test_controller_killed_mid_run_does_not_hang(tmp_path):
    """An external controller that answers 300 states and then dies by SIGKILL."""
    from suspension_sim.bag.reader import read_bag

    script = tmp_path / "dying_controller.py"
    script.write_text(
        textwrap.dedent(
            """
            import os, signal, rclpy
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from suspension_interfaces.msg import DamperCommand, VehicleState
            rclpy.init()
            node = rclpy.create_node("dying_controller")
            qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
            pub = node.create_publisher(DamperCommand, "/damper/command", qos)
            def on_state(msg):
                cmd = DamperCommand(state_step=msg.step, mode=1, corner_count=msg.corner_count)
                cmd.coefficient_nspm = [1000.0] * 4
                pub.publish(cmd)
                if msg.step >= 300:
                    os.kill(os.getpid(), signal.SIGKILL)
            node.create_subscription(VehicleState, "/vehicle/state", on_state, qos)
            rclpy.spin(node)
            """
        )
    )
    rrd = tmp_path / "killed.rrd"
    out, r = run_rig(
        tmp_path, "killed", 83, "--controller-command", f"{sys.executable} {script}",
        "--command-timeout", "0.05", "--rrd", str(rrd), timeout=180,
    )  # fmt: skip
    assert r.returncode == 3, r.stderr  # the run completes, and says the controller died
    assert "external_controller" in r.stderr
    # step 0 waits for every /vehicle/state subscriber: recorder, external controller, road
    # node and viewer (with one left out the sim node once started before the recorder had
    # matched, and the bag lost its first 315 states)
    import yaml

    params = yaml.safe_load((out.parent / (out.name + ".logs") / "params.yaml").read_text())
    assert params["sim_node"]["ros__parameters"]["wait_subscribers"] == 4
    bag = read_bag(out)
    assert bag.columns["sim_time_s"].size == 2001
    status = bag.messages("/rig/status")[-1]
    assert status.missed_commands >= 1600
    assert status.failsafe_active
    # the run's Rerun recording (--rrd, through the rerun_bridge node) holds the states
    from test_rerun_view import read_rrd, series

    steps, az = series(read_rrd(rrd), "plots/body_acc/az")
    assert steps[0] == 0 and steps[-1] == 2000
    k = int(np.searchsorted(steps, 1500))
    assert az[k] == pytest.approx(bag.columns["body_az_mps2"][steps[k]], rel=1e-12)


def test_realtime_run_records_its_timing(tmp_path):
    """10 s in realtime mode: loop period and command round trip are measured into the bag.

    Nothing here asserts on wall time (the numbers depend on the machine); the test
    checks that the timing is measured, recorded and consistent.
    """
    from suspension_sim.bag.reader import read_bag

    # a 0.5 s watchdog: this test is about the timing record, and on a loaded machine the
    # default 20 ms one can trip (a real fail-safe, exit 3; docs/hil.md, fault contract)
    out, r = run_rig(
        tmp_path, "rt", 84, "--mode", "realtime", "--duration", "10", "--watchdog-timeout", "0.5",
        timeout=240,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    bag = read_bag(out)
    assert bag.columns["sim_time_s"].size == 10001
    statuses = bag.messages("/rig/status")
    assert len(statuses) >= 10
    last = statuses[-1]
    assert last.mode == "realtime" and last.step == 10000
    assert 0.0 < last.period_p50_s <= last.period_p99_s
    assert 0.0 < last.latency_p50_s <= last.latency_p99_s
    assert 0.0 <= last.overrun_fraction <= 1.0
    assert "period p50" in r.stdout
