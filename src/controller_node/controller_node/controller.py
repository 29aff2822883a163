"""The ``controller`` node: ``/vehicle/state`` in, ``/damper/command`` out, one command per state.

A thin adapter around :func:`controller_node.laws.compute_command`: it copies the first
``corner_count`` entries of the state's corner arrays into a preallocated measurement array,
runs the law and publishes a :class:`DamperCommand` (``state_step`` = the state's ``step``,
``header.stamp`` copied, ``controller`` = the canonical spec string). Both messages travel as
raw CDR through :class:`ridelab_ros.codec.FixedLayoutCodec` (the bytes rclpy would
produce); a state whose bytes have another layout (a non-empty ``frame_id``) is deserialised
the ordinary way.

Parameters (all read-only after start)
--------------------------------------
``controller`` (string, default ``passive``)
    Controller spec ``NAME[,key=value...]`` (see :mod:`controller_node.spec`). ``ridelab run``
    passes a fully resolved spec; a bare name takes its missing gains from the sim node's
    ``/vehicle/info`` (:mod:`controller_node.vehicle_info`), waiting for it at most
    ``vehicle_info_timeout_s`` (default 5 s), else, with a warning, from the ``vehicle.*``
    parameters below, whose defaults are Verros et al. 2005's quarter car
    (:data:`controller_node.spec.FALLBACK_DEFAULTS`).
``dt_s`` (double, default 0)
    Control period for the PID integrator, s. 0: the difference of consecutive states'
    ``sim_time_s`` (0 for the first state and whenever time does not advance).
``use_sensors`` (bool, default false)
    Answer ``/vehicle/sensors`` (the rig's sensor model) instead of ``/vehicle/state``: the
    velocities the law needs come from :class:`controller_node.estimator.VelocityEstimator`;
    ``estimator.f_body_hz`` and ``estimator.f_travel_hz`` set its corner frequencies.
``wait_subscribers`` (int, default 0)
    Subscribers of ``/damper/command`` to wait for (at most ``wait_timeout_s``, default 10 s)
    before the first command is published: ``ridelab run`` sets 2 (the sim node and the
    recorder), so that no command is published before the recorder has matched (under load
    discovery between two nodes can lag the sim node's own matching by seconds).
``vehicle.<key>`` (double)
    The fallback vehicle defaults when no ``/vehicle/info`` arrives (``body_mass_kg``,
    ``unsprung_mass_kg``, ``k_spring_npm``, ``k_tyre_npm``, ``c_passive_nspm``, ``c_min_nspm``,
    ``c_max_nspm``).

QoS: reliable, volatile, keep-last depth 10 on the subscription and keep-all on the publisher
(a lagging recorder misses no command). An invalid parameter makes the
node print ``controller: error: <message>`` on stderr and exit with status 2.
"""

from __future__ import annotations

import struct
import sys

import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from ridelab_ros.codec import FixedLayoutCodec
from ridelab_ros.params import Param, declare_parameters
from ridelab_ros.ranges import lo_hi
from ridelab_ros.topics import COMMAND, SENSORS, STATE, qos_profile

from suspension_interfaces.msg import DamperCommand, VehicleState

from . import laws
from .spec import FALLBACK_DEFAULTS
from .vehicle_info import resolve_law

STATE_TOPIC = STATE.name
COMMAND_TOPIC = COMMAND.name
SENSORS_TOPIC = SENSORS.name
MAX_CORNERS = 4
_STAMP = struct.Struct("<iI")
_U64 = struct.Struct("<Q")
_F64 = struct.Struct("<d")

#: QoS of the state (or sensors) subscription and of the command publisher
#: (``ridelab_ros.topics``: keep-last 10 in, keep-all out).
QOS = qos_profile(STATE.subscriber)
PUBLISH_QOS = qos_profile(COMMAND.publisher)


#: The controller node's parameters (docs/rig.md); ``vehicle.<key>`` rows follow from
#: :data:`controller_node.spec.FALLBACK_DEFAULTS`.
PARAMETERS = (
    Param("controller", "passive",
          "controller spec NAME[,key=value...], e.g. skyhook-onoff,c_max=4000"),
    Param("dt_s", 0.0, "control period for the PID integrator, s (0: from state times)",
          0.0, 10.0),
    Param("use_sensors", False, "answer /vehicle/sensors through the velocity estimator"),
    Param("estimator.f_body_hz", 0.1, "body velocity high-pass, Hz", 1e-3, 100.0),
    Param("estimator.f_travel_hz", 5.0, "travel-rate complementary filter crossover, Hz",
          1e-3, 1000.0),
    Param("wait_subscribers", 0,
          "subscribers of /damper/command to wait for before the first command "
          "(sim node, recorder)", **lo_hi("wait_subscribers")),
    Param("wait_timeout_s", 10.0, "longest wait for wait_subscribers, s",
          **lo_hi("wait_timeout_s")),
    Param("vehicle_info_timeout_s", 5.0, "longest wait for /vehicle/info when the spec leaves "
          "gains out, s (0: use the vehicle.* fallback at once)", 0.0, 3600.0),
) + tuple(
    Param(f"vehicle.{key}", value, f"fallback vehicle default '{key}' for gains the spec omits "
          "when no /vehicle/info arrives", 0.0, 1e12)
    for key, value in FALLBACK_DEFAULTS.items()
)  # fmt: skip


class ControllerNode(Node):
    """Runs one control law on every ``VehicleState`` and answers with a ``DamperCommand``.

    Raises
    ------
    ValueError
        At construction, when the ``controller`` spec or a ``vehicle.*`` value is invalid.
    """

    def __init__(self, *, stop=None, **kwargs) -> None:
        super().__init__("controller", **kwargs)
        p = declare_parameters(self, PARAMETERS)
        # rclpy returns each parameter with its table default's type (float, bool, int)
        self._dt_fixed_s, self._use_sensors = p["dt_s"], p["use_sensors"]
        self._f_body_hz, self._f_travel_hz = p["estimator.f_body_hz"], p["estimator.f_travel_hz"]
        self._wait_subscribers, self._wait_timeout_s = p["wait_subscribers"], p["wait_timeout_s"]
        fallback = {key: p[f"vehicle.{key}"] for key in FALLBACK_DEFAULTS}
        self._take_law(
            resolve_law(self, p["controller"], fallback, p["vehicle_info_timeout_s"], stop)
        )
        self._n = -1  # no state seen yet
        self._meas_n = self._meas[:0]
        self._memory_n = self._memory[:0]
        self._prev_time_s: float | None = None
        self._init_wire()
        self._warm_up()

        self._pub = self.create_publisher(DamperCommand, COMMAND_TOPIC, PUBLISH_QOS)
        if self._use_sensors:
            from suspension_interfaces.msg import VehicleSensors

            self._sensor_codec = FixedLayoutCodec(VehicleSensors)
            self._estimator = None
            self._sub = self.create_subscription(
                VehicleSensors, SENSORS_TOPIC, self._on_sensors_bytes, QOS, raw=True
            )
        else:
            self._sub = self.create_subscription(
                VehicleState, STATE_TOPIC, self._on_state_bytes, QOS, raw=True
            )
        self.get_logger().info(
            f"controller {self._spec} (mode {self.law.mode})"
            + (" on /vehicle/sensors with the velocity estimator" if self._use_sensors else "")
        )

    def _on_sensors_bytes(self, data: bytes) -> None:
        """Sensor path: estimate the measurement columns, then run the law."""
        from rclpy.serialization import deserialize_message as _des

        from suspension_interfaces.msg import VehicleSensors

        try:
            f = self._sensor_codec.decode(data)
            n = int(f["corner_count"][0])
            sec, nsec = int(f["header.stamp.sec"][0]), int(f["header.stamp.nanosec"][0])
            step, t = int(f["step"][0]), float(f["sim_time_s"][0])
            period = float(f["sample_period_s"][0])
            acc_b, trav, acc_w = f["body_acc_mps2"], f["travel_m"], f["wheel_acc_mps2"]
        except ValueError:
            m = _des(data, VehicleSensors)
            n, step, t, period = m.corner_count, m.step, m.sim_time_s, m.sample_period_s
            sec, nsec = m.header.stamp.sec, m.header.stamp.nanosec
            acc_b, trav, acc_w = m.body_acc_mps2, m.travel_m, m.wheel_acc_mps2
        if n != self._n:
            if not self._accept_corner_count(n, step, sec, nsec):
                return
            self._estimator = None
        if self._estimator is None:
            from .estimator import VelocityEstimator

            self._estimator = VelocityEstimator(
                n, period if period > 0 else 1e-3, self._f_body_hz, self._f_travel_hz
            )
        est = self._estimator.update(acc_b[:n], trav[:n], acc_w[:n])
        self._meas[:n] = est
        self._answer(step, t, n, sec, nsec)

    def _take_law(self, law) -> None:
        """The law, its compiled call's id and gains, and the scratch arrays of that call."""
        self.law = law
        self._law_id = int(law.law_id)
        self._gains = np.ascontiguousarray(law.gains, dtype=np.float64)
        self._spec = law.spec()
        self._coef = np.zeros(MAX_CORNERS)
        self._force = np.zeros(MAX_CORNERS)
        self._meas = np.zeros((MAX_CORNERS, laws.N_MEAS))
        self._memory = np.zeros((MAX_CORNERS, laws.N_MEMORY))

    def _init_wire(self) -> None:
        """Offsets of the fields read from states' CDR bytes, and the command's encoder.

        States and commands travel as raw CDR: decoding a VehicleState into an rclpy object
        costs about 60 us, reading the fields below from the bytes a few. A state whose bytes
        do not have the default layout (another ``frame_id`` length, big-endian CDR) is
        deserialised the ordinary way.
        """
        sc = FixedLayoutCodec(VehicleState)
        self._state_size = sc.size
        self._encapsulation = serialize_message(VehicleState())[:2]
        off = {name: sc.fields[name][0] for name in sc.fields}
        self._off_stamp = off["header.stamp.sec"]
        assert off["header.stamp.nanosec"] == self._off_stamp + 4
        self._off_step = off["step"]
        self._off_time = off["sim_time_s"]
        self._off_count = off["corner_count"]
        first = min(off[f] for f in laws.MEAS_FIELDS)
        rows = []
        for f in laws.MEAS_FIELDS:
            delta = off[f] - first
            assert delta % (8 * MAX_CORNERS) == 0 and sc.fields[f][2] == MAX_CORNERS, f
            rows.append(delta // (8 * MAX_CORNERS))
        self._off_block = first
        self._block_rows = max(rows) + 1
        self._rows = np.array(rows, dtype=np.int64)

        cc = FixedLayoutCodec(DamperCommand, DamperCommand(controller=self._spec))
        self._cmd_codec = cc
        self._v_sec = cc["header.stamp.sec"]
        self._v_nsec = cc["header.stamp.nanosec"]
        self._v_step = cc["state_step"]
        self._v_mode = cc["mode"]
        self._v_count = cc["corner_count"]
        self._v_coef = cc["coefficient_nspm"]
        self._v_force = cc["force_n"]

    def _warm_up(self) -> None:
        """Run the per-state compiled call once, on the command's own views and scratch
        arrays, so that numba loads it from its cache now and not when the first state is
        waiting for its answer (that took a few hundred ms, the whole first lockstep step).
        Every answer rewrites all of the command's coefficients and forces, so the values
        written here are never published."""
        state = bytes(self._state_size)  # read-only bytes, as a received state
        block = np.frombuffer(
            state, dtype="<f8", count=self._block_rows * MAX_CORNERS, offset=self._off_block
        )
        laws.compute_command_from_block(
            self._law_id, self._gains, block, self._rows, 1, 0.0, np.zeros_like(self._meas),
            np.zeros_like(self._memory), np.zeros_like(self._coef), np.zeros_like(self._force),
            self._v_coef, self._v_force,
        )  # fmt: skip
        if self._use_sensors:  # the estimator and the law on its (n, 9) estimate
            from .estimator import VelocityEstimator

            zero = np.zeros(MAX_CORNERS)
            zero.flags.writeable = False  # as the views of a received sample's bytes
            est = VelocityEstimator(MAX_CORNERS, 1e-3, self._f_body_hz, self._f_travel_hz)
            meas = np.zeros_like(self._meas)
            meas[:] = est.update(zero, zero, zero)
            laws.compute_command(
                self._law_id, self._gains, meas, 1e-3, np.zeros_like(self._memory),
                np.zeros_like(self._coef), np.zeros_like(self._force),
            )  # fmt: skip

    def _set_corner_count(self, n: int) -> None:
        """Switch to ``n`` corners: new views, cleared law memory and outputs."""
        self._n = n
        self._meas_n = self._meas[:n]
        self._memory_n = self._memory[:n]
        self._memory[:] = 0.0
        self._coef[:] = 0.0
        self._force[:] = 0.0
        self._prev_time_s = None

    def _on_state_bytes(self, data: bytes) -> None:
        """Fast path: read the state's fields straight from its CDR bytes."""
        if len(data) != self._state_size or data[:2] != self._encapsulation:
            self.on_state(deserialize_message(data, VehicleState))
            return
        sec, nsec = _STAMP.unpack_from(data, self._off_stamp)
        (step,) = _U64.unpack_from(data, self._off_step)
        (t,) = _F64.unpack_from(data, self._off_time)
        n = data[self._off_count]
        if n != self._n and not self._accept_corner_count(n, step, sec, nsec):
            return
        block = np.frombuffer(
            data, dtype="<f8", count=self._block_rows * MAX_CORNERS, offset=self._off_block
        )
        mode = laws.compute_command_from_block(
            self._law_id, self._gains, block, self._rows, n, self._law_dt_s(t), self._meas,
            self._memory, self._coef, self._force, self._v_coef, self._v_force,
        )  # fmt: skip
        self._publish(step, mode, n, sec, nsec)

    def on_state(self, msg: VehicleState) -> None:
        """Answer one state given as an rclpy message."""
        n = msg.corner_count
        stamp = msg.header.stamp
        if n != self._n and not self._accept_corner_count(n, msg.step, stamp.sec, stamp.nanosec):
            return
        m = self._meas
        for col, field in enumerate(laws.MEAS_FIELDS):
            m[:, col] = getattr(msg, field)
        self._answer(msg.step, msg.sim_time_s, n, stamp.sec, stamp.nanosec)

    def _accept_corner_count(self, n: int, step: int, sec: int, nsec: int) -> bool:
        """Switch to a new corner count; answer an impossible one passive and return False."""
        if 1 <= n <= MAX_CORNERS:
            self._set_corner_count(n)
            return True
        self.get_logger().warning(
            f"VehicleState corner_count {n} is not allowed (1..{MAX_CORNERS}); answering passive",
            throttle_duration_sec=5.0,
        )
        self._v_coef[:] = 0.0
        self._v_force[:] = 0.0
        self._publish(step, laws.MODE_PASSIVE, n, sec, nsec)
        return False

    def _law_dt_s(self, t: float) -> float:
        """The law's period for a state at ``t``: ``dt_s``, or the time since the last state
        (0 for the first one or when time does not advance)."""
        dt = self._dt_fixed_s
        if dt <= 0.0:
            prev = self._prev_time_s
            dt = t - prev if prev is not None and t > prev else 0.0
        self._prev_time_s = t
        return dt

    def _answer(self, step: int, t: float, n: int, sec: int, nsec: int) -> None:
        dt = self._law_dt_s(t)
        mode = laws.compute_command(
            self._law_id, self._gains, self._meas_n, dt, self._memory_n, self._coef, self._force
        )
        self._v_coef[:] = self._coef
        self._v_force[:] = self._force
        self._publish(step, mode, n, sec, nsec)

    def _await_subscribers(self) -> None:
        """Before the first command: wait until ``wait_subscribers`` subscribers, and every
        one the graph knows of, have matched the command publisher (bounded wait)."""
        import time

        from ridelab_ros.graph import all_matched

        deadline = time.monotonic() + self._wait_timeout_s
        while time.monotonic() < deadline:
            matched = self._pub.get_subscription_count()
            if matched >= self._wait_subscribers and all_matched(self, [self._pub]):
                return
            time.sleep(0.005)
        self.get_logger().warning(
            f"{COMMAND_TOPIC}: {self._pub.get_subscription_count()} of "
            f"{self._wait_subscribers} subscribers after {self._wait_timeout_s:g} s; "
            "publishing anyway"
        )

    def _publish(self, step: int, mode: int, n: int, sec: int, nsec: int) -> None:
        if self._wait_subscribers:
            self._await_subscribers()
            self._wait_subscribers = 0
        self._v_sec[0] = sec
        self._v_nsec[0] = nsec
        self._v_step[0] = step
        self._v_mode[0] = mode
        self._v_count[0] = n
        self._pub.publish(self._cmd_codec.to_bytes())


#: Wall time the controller waits on SIGINT/SIGTERM for the subscribers (the recorder) to
#: acknowledge every command before it leaves the graph, s.
ACK_TIMEOUT_S = 3.0


def _spin(node: ControllerNode, stop) -> None:
    """Answer states until ``stop``; then wait for every command to be acknowledged."""
    import gc

    from ridelab_ros.graph import wait_acknowledged
    from ridelab_ros.spin import RawSpinner

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        gc.collect()
        gc.freeze()  # the modules and compiled laws: out of the collector's sight
        RawSpinner(node, executor).spin(stop)
        if node.context.ok():
            wait_acknowledged([node._pub], ACK_TIMEOUT_S)
    finally:
        executor.shutdown()


def preload() -> None:
    """A warm start's work before the parameters come (:mod:`ridelab_ros.warm`): numba's
    cached per-state function, loaded by the node's own warm-up run on a spare wire (the
    compiled code is one for every law: the law is a run-time argument)."""
    from types import SimpleNamespace

    from .spec import parse_controller_spec

    spare = SimpleNamespace(_use_sensors=False)
    ControllerNode._take_law(spare, parse_controller_spec("passive", FALLBACK_DEFAULTS))
    ControllerNode._init_wire(spare)
    ControllerNode._warm_up(spare)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``controller_node controller``; returns the exit status.

    SIGINT and SIGTERM end the loop; the node then waits up to :data:`ACK_TIMEOUT_S` until
    every command is acknowledged (a recorder that lags behind still gets the last ones:
    a keep-all history only delivers while its writer exists), then leaves.
    """
    from ridelab_ros.lifecycle import run_node, stop_on_signals

    stop = stop_on_signals()  # also ends the wait for /vehicle/info
    return run_node(
        "controller", lambda: ControllerNode(stop=stop), _spin, argv=argv, stop=stop,
        fast_exit=True, preload=preload,
    )  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
