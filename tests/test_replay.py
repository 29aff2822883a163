"""``ridelab replay`` republishes a bag on a ROS graph: a subscriber gets what was recorded.

ROS_DOMAIN_ID 88 for this file.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from suspension_sim.cli.main import main

pytestmark = [pytest.mark.ros]


def test_replay_publishes_every_recorded_state(tmp_path):
    import rclpy
    from rclpy.context import Context
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from suspension_sim.bag.reader import read_bag

    from suspension_interfaces.msg import VehicleState

    bag_path = tmp_path / "run.mcap"
    args = ["--vehicle", "verros2005", "--road", "iso8608:C", "--controller", "skyhook-onoff"]
    assert (
        main(["simulate", *args, "--speed", "20", "--duration", "0.5", "--out", str(bag_path)]) == 0
    )
    recorded = read_bag(bag_path).columns

    env = dict(os.environ, ROS_DOMAIN_ID="88", ROS_LOCALHOST_ONLY="1")
    ctx = Context()
    rclpy.init(context=ctx, domain_id=88)
    node = rclpy.create_node("replay_listener", context=ctx)
    got: list[VehicleState] = []
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(VehicleState, "/vehicle/state", got.append, qos)
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    proc = None
    try:
        # start the player once our subscription exists; --rate 0.5 paces it at half speed
        proc = subprocess.Popen(
            [sys.executable, "-m", "suspension_sim.cli", "replay", str(bag_path), "--rate", "0.5",
             "--topics", "/vehicle/state", "--domain-id", "88", "--wait-subscribers", "1"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            ex.spin_once(timeout_sec=0.05)
        for _ in range(40):
            ex.spin_once(timeout_sec=0.05)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 0, err
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    steps = [m.step for m in got]
    # the player waits for our subscription to match: every state arrives, in order
    assert steps == list(range(recorded["sim_time_s"].size))
    k = steps[-1]
    assert got[-1].body_z_m[0] == recorded["body_z_m"][k]
