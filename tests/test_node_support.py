"""ridelab_ros, what every node shares: the topic table, QoS, parameter tables."""

from __future__ import annotations

import importlib

import pytest
from ridelab_ros.params import Param, declare_parameters, descriptor
from ridelab_ros.topics import COMMAND, SEGMENTS, STATE, TOPICS, Qos, qos_profile

rclpy = pytest.importorskip("rclpy", reason="needs the ROS 2 environment (run via tools/run)")


def test_every_topic_type_is_a_message_class():
    for topic in TOPICS.values():
        pkg, kind, name = topic.type.split("/")
        assert kind == "msg"
        cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
        assert cls.__name__ == name, topic.name


def test_qos_profiles():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    keep_all = qos_profile(STATE.publisher)
    assert keep_all.history == HistoryPolicy.KEEP_ALL
    assert keep_all.reliability == ReliabilityPolicy.RELIABLE
    sub = qos_profile(COMMAND.subscriber)
    assert sub.history == HistoryPolicy.KEEP_LAST and sub.depth == 10
    latched = qos_profile(SEGMENTS.publisher.with_(depth=17))
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL and latched.depth == 17
    assert SEGMENTS.latched and not STATE.latched
    assert qos_profile(Qos(reliable=False)).reliability == ReliabilityPolicy.BEST_EFFORT


def test_param_rows_check_their_ranges():
    with pytest.raises(ValueError, match="'dt_s': default 5.0 outside"):
        Param("dt_s", 5.0, "step, s", 1e-5, 0.01)
    with pytest.raises(ValueError, match="both lo and hi"):
        Param("dt_s", 1e-3, "step, s", 1e-5)
    d = descriptor(Param("n", 3, "count", 1, 10))
    assert d.integer_range[0].from_value == 1 and d.integer_range[0].to_value == 10
    d = descriptor(Param("dt_s", 1e-3, "step, s", 1e-5, 0.01))
    assert d.floating_point_range[0].to_value == 0.01 and d.read_only
    assert not descriptor(Param("spec", "a", "text")).floating_point_range


def test_declared_parameters_refuse_values_out_of_range():
    from rclpy.context import Context
    from rclpy.exceptions import ParameterException
    from rclpy.parameter import Parameter

    ctx = Context()
    rclpy.init(context=ctx, domain_id=29)
    try:
        rows = (
            Param("dt_s", 1e-3, "step, s", 1e-5, 0.01),
            Param("name", "x", "a name"),
            Param("mode", "a", "a mode", choices=("a", "b")),
        )
        node = rclpy.create_node(
            "params_test",
            context=ctx,
            parameter_overrides=[Parameter("dt_s", value=0.5)],
        )
        with pytest.raises(ParameterException):
            declare_parameters(node, rows)
        node.destroy_node()
        node = rclpy.create_node("params_test_ok", context=ctx)
        assert declare_parameters(node, rows) == {"dt_s": 1e-3, "name": "x", "mode": "a"}
        node.destroy_node()
        node = rclpy.create_node(
            "params_test_choice", context=ctx, parameter_overrides=[Parameter("mode", value="c")]
        )
        with pytest.raises(ValueError, match=r"'mode': 'c' is not allowed \(must be one of a, b\)"):
            declare_parameters(node, rows)
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_sim_stamp_rounds_to_the_nanosecond_and_carries():
    from ridelab_ros.clock import sim_stamp

    assert sim_stamp(0.0) == (0, 0)
    assert sim_stamp(1234 * 1e-3) == (1, 234_000_000)
    assert sim_stamp(2.5e-10) == (0, 0)
    # a rest that rounds to a whole second carries into sec (never nanosec == 1e9)
    assert sim_stamp(1.0 - 1e-12) == (1, 0)
    for k in range(0, 20001, 7):
        sec, nsec = sim_stamp(k * 1e-3)
        assert 0 <= nsec < 1_000_000_000
        assert abs(sec + nsec * 1e-9 - k * 1e-3) <= 1e-9


def test_unpacker_reads_the_fields_rclpy_serialised():
    from rclpy.serialization import serialize_message
    from ridelab_ros.codec import FixedLayoutCodec

    from suspension_interfaces.msg import DamperCommand

    codec = FixedLayoutCodec(DamperCommand)
    msg = DamperCommand(state_step=2**40 + 3, mode=2, corner_count=3)
    msg.coefficient_nspm = [1.5, 2.5, 3.5, 4.5]
    msg.force_n = [-1.0, 0.0, 1e3, 7.0]
    data = serialize_message(msg)
    assert codec.unpacker("state_step")(data) == (2**40 + 3,)
    assert codec.unpacker("mode")(data) == (2,)
    assert codec.unpacker("coefficient_nspm", 3)(data) == (1.5, 2.5, 3.5)
    assert codec.unpacker("force_n")(data) == (-1.0, 0.0, 1e3, 7.0)
