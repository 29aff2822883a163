"""``suspension_sim sim_node``: the simulated car of the rig, as a ROS 2 node.

The node is a thin adapter around :class:`suspension_sim.model.sim_core.SimCore`
(the same numba kernels as ``ridelab simulate``). Per step ``k`` it

1. makes sure ``/road/segments`` cover the distance the wheels need,
2. publishes ``/vehicle/state`` for state ``k`` (and ``/clock`` at ``t_k``),
3. gets the damper command (mode-dependent, below) and validates it,
4. integrates one fixed step ``dt`` with that command held over the step.

Modes
-----
``lockstep`` (default)
    Step ``k+1`` is taken only when the command answering state ``k``
    (``state_step == k``) has arrived, or after ``command_timeout_s`` with the
    fail-safe coefficient; results do not depend on machine load. After a timeout the
    node no longer waits until the controller sends again (docs/hil.md, "Fault
    contract"); ``ridelab run`` signals a controller's exit (SIGUSR1) and restart
    (SIGUSR2).
``realtime``
    A wall-clock loop at ``1/dt``; the latest valid command is applied when it
    arrives and held. Loop period p50/p99, overruns (periods > 1.5 dt) and the
    command round trip are measured and published on ``/rig/status``.
``free``
    No controller node; the law given by ``controller`` runs in-process
    (compiled, the offline simulator's code) as fast as possible.

Hardware-in-the-loop (docs/hil.md)
----------------------------------
Every command goes through the command gate (:mod:`suspension_sim.control.gate`, the same as
the offline closed loop with faults: validation, watchdog, fail-safe, lockstep latency and
drop); its changes are reported on ``/diagnostics``. With ``sensors`` the node publishes
``/vehicle/sensors`` (:mod:`suspension_sim.model.sensors`).

Topics and QoS come from :mod:`ridelab_ros.topics`, the life cycle from
:func:`ridelab_ros.lifecycle.run_node` (SIGINT/SIGTERM end the loop: exit 130 before the
last step, after the bag has every message), the waits from :class:`ridelab_ros.spin.RawSpinner`.
Messages of the per-step topics are published as raw CDR through
:class:`ridelab_ros.codec.FixedLayoutCodec` (same bytes as rclpy's), stamped by
:func:`ridelab_ros.clock.sim_stamp`; ``/rig/status`` and ``/diagnostics`` are made by
:mod:`suspension_sim.nodes.sim_report`.
"""

from __future__ import annotations

import gc
import math
import signal
import sys
import time

import numpy as np
from ridelab_ros.clock import sim_stamp
from ridelab_ros.params import Param, declare_parameters
from ridelab_ros.ranges import descriptor_bounds
from ridelab_ros.realtime import abs_sleeper, set_rt_priority

MODES = ("lockstep", "realtime", "free")
#: Wall time the sim node waits, at the end, for every subscriber (the recorder) to
#: acknowledge every message before it leaves the graph, s.
ACK_TIMEOUT_S = 10.0
#: Lockstep and free modes take queued ``/road/segments`` every this many steps (and
#: whenever the buffer does not reach the next step, ``_ensure_road``): an empty take costs
#: a few microseconds, and segments arrive metres ahead of the wheels.
SEGMENT_POLL_STEPS = 32
#: Realtime mode: the last part of a period spent spinning instead of sleeping, s
#: (absorbs the kernel's wake-up latency; at most a quarter of the period).
SPIN_S = 100e-6
#: Signals from ``ridelab run`` (docs/hil.md, "Fault contract"): the controller under test
#: has exited (stop waiting for it), and it has been restarted.
SIGNAL_CONTROLLER_EXITED = signal.SIGUSR1
SIGNAL_CONTROLLER_RESTARTED = signal.SIGUSR2
#: Longest wall time a per-step write may stay blocked by a reader that acknowledges
#: nothing (a dead participant is dropped when its lease expires: 3 s with the rig's profile), s.
BLOCKED_PUBLISH_S = 60.0
EXIT_BLOCKED = 6
EXIT_INTERRUPTED = 130
EXIT_NO_ROAD = 3
EXIT_DIVERGED = 4
EXIT_NO_GRAPH = 5


def _b(name: str) -> tuple:
    """The descriptor bounds of a shared run parameter (``ridelab_ros.ranges``)."""
    return descriptor_bounds(name)


#: The sim node's parameters (docs/rig.md); shared bounds come from ``ridelab_ros.ranges``.
PARAMETERS = (
    Param("vehicle", "verros2005", "vehicle preset name or YAML path"),
    Param("road", "", "road spec (for the record; heights come from /road/segments)"),
    Param("speed_mps", 20.0, "forward speed, m/s", *_b("speed_mps")),
    Param("duration_s", 10.0, "simulated duration, s (0: until stopped)", *_b("duration_s")),
    Param("dt_s", 1e-3, "integration step, s", *_b("dt_s")),
    Param("mode", "lockstep", "rig mode", choices=MODES),
    Param("controller", "passive", "control law spec run in-process in free mode"),
    Param("command_timeout_s", 1.0, "lockstep: wall time to wait for the command answering a "
          "state before the fail-safe; realtime: an answer to a state older than this is late",
          *_b("command_timeout_s")),
    Param("road_timeout_s", 10.0, "wall time to wait for missing road before failing",
          0.01, 3600.0),
    Param("startup_timeout_s", 30.0, "wall time to wait for the graph to connect",
          *_b("startup_timeout_s")),
    Param("wait_subscribers", 1, "subscribers of /vehicle/state to wait for before step 0 "
          "(controller, recorder)", *_b("wait_subscribers")),
    Param("failsafe_coef_nspm", -1.0, "fail-safe damper coefficient, N s/m (< 0: the passive "
          "damper law)", *_b("failsafe_coef_nspm")),
    Param("status_period_s", 0.1, "wall-clock period of /rig/status", 0.001, 60.0),
    Param("seed", -1, "road seed (for the record)", *_b("seed")),
    Param("clock_every_n", 1, "publish /clock every n-th step (1: every step; 10 at 1 kHz: a "
          "100 Hz sim clock)", 1, 100000),
    Param("rt_priority", 0, "realtime mode: SCHED_FIFO priority of the loop thread (0: normal "
          "scheduling; needs CAP_SYS_NICE, else a warning and normal scheduling)", 0, 99),
    Param("wait_recorder", False, "before step 0, wait until the recorder has matched every "
          "publisher it records (its /recorder/matched)"),
    Param("settle_s", 0.5, "wall time to let discovery settle after the graph is connected, s",
          0.0, 60.0),
    Param("watchdog_timeout_s", 0.0, "time without a valid command before the fail-safe, s "
          "(lockstep: simulated time, 0: command_timeout_s only; realtime: wall time, 0: 20 dt)",
          *_b("watchdog_timeout_s")),
    Param("accepted_modes", "passive,coefficient,force",
          "command modes the damper accepts (comma separated); others are rejected"),
    Param("control_period_steps", 1, "lockstep: a command answers every n-th state (a "
          "controller or sensor at 1/(n dt))", 1, 100000),
    Param("command_delay_s", 0.0, "lockstep fault: the command answering state k is applied "
          "from step k + ceil(delay / dt), s", *_b("command_latency_s")),
    Param("command_drop_probability", 0.0, "lockstep fault: probability that a command is lost "
          "(the damper holds its last one)", *_b("drop_probability")),
    Param("fault_seed", 0, "seed of the lockstep fault draws", *_b("fault_seed")),
    Param("command_nan_burst_start_s", 0.0, "NaN burst fault: simulated time of its first "
          "state, s", 0.0, 1e6),
    Param("command_nan_burst_s", 0.0, "NaN burst fault: the answers to the states of this "
          "long (s; 0: none) are replaced by NaN coefficients", 0.0, 3600.0),
    Param("sensors", False, "publish /vehicle/sensors (the sensor model, sensors.py)"),
    Param("sensor_spec", "", "sensor model key=value,... (see "
          "suspension_sim.model.sensors.parse_sensor_spec)"),
)  # fmt: skip


class SimNodeError(RuntimeError):
    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


class Stopped(Exception):
    """SIGINT or SIGTERM arrived (the stop event of :func:`ridelab_ros.lifecycle.run_node`)."""


def command_unpacker(codec, n_corners: int):
    """A function ``bytes -> (state_step, mode, coefficients, forces)`` for ``DamperCommand``
    CDR bytes of the codec's layout (tuples of ``n_corners`` floats)."""
    step = codec.unpacker("state_step")
    coef = codec.unpacker("coefficient_nspm", n_corners)
    force = codec.unpacker("force_n", n_corners)
    mode_off = codec.fields["mode"][0]
    return lambda data: (step(data)[0], data[mode_off], coef(data), force(data))


class SimNode:
    """Parameters, topics and the loop of the sim node (see module docstring).

    Raises
    ------
    ValueError
        A parameter is refused (``run_node`` turns it into exit code 2).
    """

    def __init__(self, node) -> None:
        self.node = node
        self.stop = None  # the stop event, set by run()
        #: What ``ridelab run`` signalled: controller exits and restarts (handlers below).
        self.controller_exits = 0
        self.controller_restarts = 0
        self._told = (0, 0)  # the counts last reported on /rig/status
        self._taken = 0  # commands taken so far (any state)
        self._rt_applied = -1  # realtime: the state of the last command applied
        signal.signal(SIGNAL_CONTROLLER_EXITED, self._on_controller_exited)
        signal.signal(SIGNAL_CONTROLLER_RESTARTED, self._on_controller_restarted)
        p = self.p = declare_parameters(node, PARAMETERS)
        self.core = self._make_core(p)
        self.gate = self._make_gate(p)
        self.n_steps = (
            int(round(p["duration_s"] / p["dt_s"])) if p["duration_s"] > 0 else sys.maxsize
        )
        self._create_topics(p)
        if p["mode"] != "free":
            self.gate.warm_up()
        # free mode: the in-process law's command, held over the step
        nc = self.core.n_corners
        self.free_coef = np.zeros(nc)
        self.free_force = np.zeros(nc)

    def destroy_node(self) -> None:
        self.node.destroy_node()

    def _on_controller_exited(self, signum, frame) -> None:
        self.controller_exits += 1

    def _on_controller_restarted(self, signum, frame) -> None:
        self.controller_restarts += 1

    @property
    def controller_gone(self) -> bool:
        """True while the controller under test has exited and not been restarted."""
        return self.controller_exits > self.controller_restarts

    def _report_controller(self, k: int) -> None:
        """A forced ``/rig/status`` when ``ridelab run`` signalled an exit or a restart."""
        told = (self.controller_exits, self.controller_restarts)
        if told != self._told:
            self._told = told
            what = "exited" if self.controller_gone else "restarted"
            self.report.status(k, f"the controller under test {what}", force=True)

    def _make_core(self, p: dict):
        from suspension_sim.model.sim_core import SimCore

        try:
            return SimCore.from_spec(
                p["vehicle"],
                speed_mps=p["speed_mps"],
                dt_s=p["dt_s"],
                controller=p["controller"] if p["mode"] == "free" else None,
            )
        except ValueError as exc:
            raise ValueError(f"parameter error: {exc}") from exc

    def _make_gate(self, p: dict):
        """The command gate (:mod:`suspension_sim.control.gate`) of the node's parameters."""
        from suspension_sim.control.gate import CommandGate, GateConfig, parse_accepted_modes

        try:
            config = GateConfig(
                dt_s=p["dt_s"],
                c_max_nspm=tuple(float(c) for c in self.core.corner_c_max_nspm()),
                accepted=parse_accepted_modes(p["accepted_modes"]),
                failsafe_coef_nspm=p["failsafe_coef_nspm"],
                watchdog_timeout_s=p["watchdog_timeout_s"],
                command_timeout_s=p["command_timeout_s"],
                latency_s=p["command_delay_s"],
                drop_probability=p["command_drop_probability"],
                fault_seed=p["fault_seed"],
                realtime=p["mode"] == "realtime",
                nan_burst_start_s=p["command_nan_burst_start_s"],
                nan_burst_s=p["command_nan_burst_s"],
            )
        except ValueError as exc:
            raise ValueError(f"parameter error: {exc}") from exc
        return CommandGate(config, on_change=lambda k: self.report.failsafe_changed(k))

    def _create_topics(self, p: dict) -> None:
        """Publishers, subscriptions, codecs and the spinner of the node's topics
        (:mod:`ridelab_ros.topics`)."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy._rclpy_pybind11 import RCLError
        from ridelab_ros.codec import FixedLayoutCodec
        from ridelab_ros.spin import RawSpinner
        from ridelab_ros.topics import (
            CLOCK,
            COMMAND,
            DIAGNOSTICS,
            FAILSAFE,
            SEGMENTS,
            STATE,
            STATUS,
        )
        from ridelab_ros.topics import qos_profile as qos
        from rosgraph_msgs.msg import Clock

        from suspension_interfaces.msg import (
            DamperCommand,
            FailsafeEvent,
            RigStatus,
            RoadSegment,
            VehicleState,
        )
        from suspension_sim.nodes.sim_report import SimReport
        from suspension_sim.road.buffer import RoadBuffer

        self._rcl_error = RCLError
        node = self.node
        self.pub_state = node.create_publisher(VehicleState, STATE.name, qos(STATE.publisher))
        self.pub_clock = node.create_publisher(Clock, CLOCK.name, qos(CLOCK.publisher))
        self.pub_status = node.create_publisher(RigStatus, STATUS.name, qos(STATUS.publisher))
        self.pub_diag = node.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, qos(DIAGNOSTICS.publisher)
        )
        self.pub_failsafe = node.create_publisher(
            FailsafeEvent, FAILSAFE.name, qos(FAILSAFE.publisher)
        )
        self.report = SimReport(p, self.gate, self.pub_status, self.pub_diag, self.pub_failsafe)
        self.report.controller = self
        from suspension_sim.nodes.vehicle_info import publish_vehicle_info

        self.pub_info = publish_vehicle_info(node, self.core.vehicle)  # once, transient local
        self.sensor_model = None
        if p["sensors"]:
            self._create_sensors(p)
        self.sub_cmd = node.create_subscription(
            DamperCommand, COMMAND.name, lambda m: None, qos(COMMAND.subscriber), raw=True
        )
        self.sub_seg = node.create_subscription(
            RoadSegment, SEGMENTS.name, lambda m: None, qos(SEGMENTS.subscriber)
        )
        self.state_codec = FixedLayoutCodec(VehicleState)
        self.core.warm_up(self.state_codec)
        self.clock_codec = FixedLayoutCodec(Clock)
        self.cmd_codec = FixedLayoutCodec(DamperCommand, DamperCommand())
        self._cmd_unpack = command_unpacker(self.cmd_codec, self.core.n_corners)
        self.road = RoadBuffer(n_tracks=2)
        # no executor: the loops take every message themselves
        self.spinner = RawSpinner(node, None)
        self._inputs = (self.sub_cmd, self.sub_seg)
        self._commands = (self.sub_cmd,)

    def _create_sensors(self, p: dict) -> None:
        """The sensor model and ``/vehicle/sensors`` (:mod:`suspension_sim.model.sensors`)."""
        from ridelab_ros.codec import FixedLayoutCodec
        from ridelab_ros.topics import SENSORS, qos_profile

        from suspension_interfaces.msg import VehicleSensors
        from suspension_sim.model.sensors import SensorModel, parse_sensor_spec

        try:
            cfg = parse_sensor_spec(p["sensor_spec"])
            self.sensor_model = SensorModel(cfg, self.core.n_corners, p["dt_s"])
        except ValueError as exc:
            raise ValueError(f"parameter error: {exc}") from exc
        self.pub_sensors = self.node.create_publisher(
            VehicleSensors, SENSORS.name, qos_profile(SENSORS.publisher)
        )
        self.sensor_codec = FixedLayoutCodec(VehicleSensors)

    # -- inputs ------------------------------------------------------------------------
    def _take_segments(self) -> None:
        """Add the queued road segments to the buffer; raises :class:`Stopped` once the stop
        event is set (every loop takes segments at least every ``SEGMENT_POLL_STEPS``)."""
        if self.stop is not None and self.stop.is_set():
            raise Stopped
        take, sub = self.spinner.take, self.sub_seg
        while (m := take(sub)) is not None:
            self.road.add(int(m.start_index), float(m.dx_m), m.heights_left_m, m.heights_right_m)

    def _decode_command(self, data: bytes) -> tuple:
        """``(state_step, mode, coefficients, forces)`` of a command's CDR bytes (tuples of
        ``n_corners`` floats): struct offsets learned by the codec, no objects per field."""
        if self.cmd_codec.matches(data):
            return self._cmd_unpack(data)
        from rclpy.serialization import deserialize_message  # another layout: the slow way

        m = deserialize_message(data, self.sub_cmd.msg_type)
        n = self.core.n_corners
        coef = tuple(float(v) for v in m.coefficient_nspm[:n])
        return int(m.state_step), int(m.mode), coef, tuple(float(v) for v in m.force_n[:n])

    def _take_command(self, want_step: int | None):
        """Take queued commands; return the decoded command answering ``want_step`` (or the
        newest one when ``want_step`` is None), or None (see :meth:`_decode_command`)."""
        take, sub = self.spinner.take, self.sub_cmd
        found = None
        while True:
            data = take(sub)
            if data is None:
                return found
            self._taken += 1
            cmd = self._decode_command(data)
            if want_step is None:
                found = cmd
            elif cmd[0] == want_step:
                return cmd
            else:  # after its state's timeout, or a state not published yet
                self.gate.count_late()

    def _wait(self, timeout_s: float, segments: bool = True) -> None:
        """Wait until a command (or, with ``segments``, a road segment) arrives, at most
        ``timeout_s``; raises :class:`Stopped` once the stop event is set."""
        if self.stop is not None and self.stop.is_set():
            raise Stopped
        self.spinner.wait(timeout_s, self._inputs if segments else self._commands)

    # -- road ----------------------------------------------------------------------------
    def _ensure_road(self, k: int) -> None:
        # forget the road behind the rear wheels at every step, also when the road ahead is
        # there already (the road node publishes ahead: nearly always)
        self.road.trim(self.core.rear_distance_m(k) - 1.0)
        x_needed = self.core.front_distance_m(k + 1)
        if self.road.covers(x_needed):
            return
        deadline = time.monotonic() + self.p["road_timeout_s"]
        while not self.road.covers(x_needed):
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                end = self.road.end_distance_m()
                have = "no road at all" if not math.isfinite(end) else f"road up to {end:.3f} m"
                raise SimNodeError(
                    f"step {k} (t = {k * self.p['dt_s']:.3f} s): no road for distance "
                    f"{x_needed:.3f} m after waiting {self.p['road_timeout_s']:g} s ({have}); "
                    "is road_node running and publishing /road/segments?",
                    EXIT_NO_ROAD,
                )
            self._wait(min(remaining, 0.05))
            self._take_segments()

    # -- outputs -------------------------------------------------------------------------
    def _publish(self, pub, data: bytes) -> None:
        """Publish, waiting while the keep-all history is full: a reliable reader that died
        without leaving the graph (a killed controller) acknowledges nothing until its
        participant's lease expires, and until then the write fails after its blocking time."""
        deadline = time.monotonic() + BLOCKED_PUBLISH_S
        while True:
            try:
                pub.publish(data)
                return
            except self._rcl_error as exc:
                if time.monotonic() > deadline:
                    raise SimNodeError(
                        f"{pub.topic_name}: a subscriber has acknowledged nothing for "
                        f"{BLOCKED_PUBLISH_S:g} s ({exc})",
                        EXIT_BLOCKED,
                    ) from exc
                self._take_segments()  # raises Stopped once stopped

    def _publish_state(self, k: int) -> None:
        c = self.state_codec
        self.core.write_state(c, self.road)
        t = k * self.p["dt_s"]
        sec, nsec = sim_stamp(t)
        c["header.stamp.sec"][0] = sec
        c["header.stamp.nanosec"][0] = nsec
        self._publish(self.pub_state, c.to_bytes())
        if k % self.p["clock_every_n"] == 0:
            cc = self.clock_codec
            cc["clock.sec"][0] = sec
            cc["clock.nanosec"][0] = nsec
            self._publish(self.pub_clock, cc.to_bytes())
        sm = self.sensor_model
        if sm is not None and sm.is_sample_step(k):
            sc = self.sensor_codec
            sm.sample(self.core.fields, k)
            sc["header.stamp.sec"][0] = sec
            sc["header.stamp.nanosec"][0] = nsec
            sc["step"][0] = k
            sc["sim_time_s"][0] = t
            sc["corner_count"][0] = self.core.n_corners
            sc["sample_period_s"][0] = sm.sample_period_s
            sc["body_acc_mps2"][:] = sm.out[0]
            sc["travel_m"][:] = sm.out[1]
            sc["wheel_acc_mps2"][:] = sm.out[2]
            self._publish(self.pub_sensors, sc.to_bytes())

    # -- graph ---------------------------------------------------------------------------
    def _wait_for_graph(self) -> None:
        from suspension_sim.nodes.sim_startup import GraphNotConnected, GraphWait

        try:
            GraphWait(self).run()
        except GraphNotConnected as exc:
            raise SimNodeError(str(exc), EXIT_NO_GRAPH) from None

    # -- loops ---------------------------------------------------------------------------
    def run(self, stop) -> bool:
        """Wait for the graph, then run the mode's loop; False when ``stop`` (an Event) was
        set before the last step (the last ``/rig/status`` then says "stopped")."""
        self.stop = stop
        loop = {"lockstep": self._run_lockstep, "realtime": self._run_realtime}
        try:
            self._wait_for_graph()
            # everything alive now (modules, numba dispatchers, rclpy) lives for the whole
            # run: out of the collector's sight, and no automatic collection in the loop (a
            # full collection over them takes tens of ms); SimReport.status collects the
            # young generation at its rate
            gc.collect()
            gc.freeze()
            gc.disable()
            try:
                loop.get(self.p["mode"], self._run_free)()
            finally:
                gc.enable()
                gc.unfreeze()
        except Stopped:
            self.report.status(self.core.k, "stopped", force=True)
            return False
        return True

    def wait_acknowledged(self, timeout_s: float = ACK_TIMEOUT_S) -> bool:
        """Wait, at most ``timeout_s``, until every reliable subscriber (the recorder) has
        acknowledged every message: the node leaves the graph right after its last step."""
        from ridelab_ros.graph import wait_acknowledged

        pubs = [self.pub_state, self.pub_clock, self.pub_status, self.pub_diag, self.pub_failsafe]
        if self.sensor_model is not None:
            pubs.append(self.pub_sensors)
        return wait_acknowledged(pubs, timeout_s)

    def _step(self, mode: int, coef: np.ndarray, force: np.ndarray) -> None:
        from suspension_sim.model.stepper import SimulationDiverged

        try:
            self.core.step(self.road, mode, coef, force)
        except SimulationDiverged as exc:
            raise SimNodeError(str(exc), EXIT_DIVERGED) from exc

    def _await_command(self, k: int, timeout_s: float, until_any: bool = False):
        """Wait up to ``timeout_s`` for the command answering state ``k`` (None on timeout,
        once the controller is known to have exited, or, with ``until_any``, once a command
        answering another state was taken)."""
        deadline = time.monotonic() + timeout_s
        taken = self._taken
        while True:
            fields = self._take_command(k)
            if fields is not None:
                return fields
            remaining = deadline - time.monotonic()
            if remaining <= 0 or self.controller_gone or (until_any and self._taken > taken):
                return None
            self._wait(min(remaining, 0.1), segments=False)  # a stop ends the wait in 0.1 s

    def _await_controller(self) -> bool:
        """Wait, at most ``startup_timeout_s``, until a restarted controller has matched
        ``/vehicle/state`` and ``/damper/command`` again; True when it has."""
        deadline = time.monotonic() + self.p["startup_timeout_s"]
        while time.monotonic() < deadline and not self.controller_gone:
            subs = self.pub_state.get_subscription_count()
            if subs >= self.p["wait_subscribers"] and self.sub_cmd.get_publisher_count() >= 1:
                return True
            self._wait(0.02, segments=False)
        return False

    def _lockstep_command(self, k: int, wait_s: float, absent: bool):
        """The command answering state ``k`` and the note of a missing one.

        While the controller is ``absent`` (its last control step timed out) the step does
        not wait the timeout again: it takes what has arrived, and waits (until the answer,
        any other command, or the timeout) only when a command arrived since the last
        control step, that is when the controller is talking again.
        """
        if not absent:
            t0 = time.monotonic()
            fields = self._await_command(k, wait_s)
            waited = f"within {time.monotonic() - t0:.3g} s (wall time)"
            gone = " (the controller under test exited)" if self.controller_gone else ""
            return fields, waited + gone
        fields = self._take_command(k)
        if fields is None and self._taken > self._taken_before:
            fields = self._await_command(k, wait_s, until_any=True)
        if self.controller_gone:
            return fields, "(the controller under test exited: not waited for)"
        return fields, "(the controller is silent: not waited for)"

    def _run_lockstep(self) -> None:
        """Lockstep with the deterministic faults (see docs/hil.md, "Faults in lockstep").

        At a control step ``k`` (``k % control_period_steps == 0``) the node waits up to
        ``command_timeout_s`` wall time (none while the controller is absent,
        :meth:`_lockstep_command`) for the command answering state ``k`` and offers it
        (or its absence) to the command gate, which applies it over step
        ``k + ceil(command_delay_s / dt)`` unless its seeded draw loses it, validates it and
        runs the watchdogs (:class:`suspension_sim.control.gate.CommandGate`).
        """
        timeout = self.p["command_timeout_s"]
        period = self.p["control_period_steps"]
        gate = self.gate
        coef, force = gate.coef, gate.force  # the held command's arrays, updated in place
        answered = absent = False
        self._taken_before = 0
        restarts = 0
        for k in range(self.n_steps + 1):
            self._ensure_road(k)
            if self.controller_restarts > restarts and k % period == 0:
                # a restarted controller: the next state once it has matched, and the
                # start-up time for its first answer
                restarts = self.controller_restarts
                matched = self._await_controller()
                answered = absent = not matched
            self._publish_state(k)
            if k == self.n_steps:
                break
            if k % period == 0:
                # the first answer may take the controller's start-up (JIT cache load) time
                wait = timeout if answered else max(timeout, self.p["startup_timeout_s"])
                fields, note = self._lockstep_command(k, wait, absent or self.controller_gone)
                self._taken_before = self._taken
                answered = answered or fields is not None
                absent = fields is None
                gate.offer(k, fields, note)
                self._report_controller(k)
            gate.step(k)
            if k % SEGMENT_POLL_STEPS == 0:
                self._take_segments()
            self._step(gate.mode, coef, force)
            self.report.status(k)
        self.report.status(self.n_steps, "finished", force=True)

    def _run_free(self) -> None:
        for k in range(self.n_steps + 1):
            self._ensure_road(k)
            self._publish_state(k)
            if k == self.n_steps:
                break
            mode = self.core.command_in_process(self.free_coef, self.free_force)
            if k % SEGMENT_POLL_STEPS == 0:
                self._take_segments()
            self._step(mode, self.free_coef, self.free_force)
            self.report.status(k)
        self.report.status(self.n_steps, "finished", force=True)

    def _run_realtime(self) -> None:
        """Wall-clock loop; the watchdog trips after ``watchdog_timeout_s`` without a valid
        command (wall time, default 20 dt); faults come from the ``fault_injector`` node.

        Between steps the node waits on its wait set until the command answering the state
        just published has arrived (so the round trip is measured when it happens), then
        sleeps to an absolute deadline ``SPIN_S`` before the next period
        (``clock_nanosleep(TIMER_ABSTIME)``, timer slack 1 us) and spins the rest: a
        relative sleep or a wait-set timeout oversleeps by the kernel's timer slack and
        wake-up latency, a whole-period spin would take a core from the other nodes.
        """
        dt = self.p["dt_s"]
        gate, report = self.gate, self.report
        spin = min(SPIN_S, 0.25 * dt)
        set_rt_priority(self.p["rt_priority"], self.node.get_logger())
        sleep_until = abs_sleeper()
        sent = np.zeros(4096)  # wall time each state was published, by step mod 4096
        clock = time.perf_counter  # CLOCK_MONOTONIC on Linux, as clock_nanosleep's
        last = target = clock()
        for k in range(self.n_steps + 1):
            self._ensure_road(k)
            now = clock()
            if k > 0:
                period = now - last
                report.periods.append(period)
                if period > 1.5 * dt:
                    report.overruns += 1
            last = now
            sent[k % 4096] = now
            self._publish_state(k)
            if k == self.n_steps:
                break
            if k == 0:
                last = target = self._realtime_handshake(sent)
            # take every command that arrived; hold the newest valid one
            answered = self._take_commands_realtime(k, sent)
            gate.check_wall(k, clock())
            self._report_controller(k)
            self._take_segments()
            self._step(gate.mode, gate.coef, gate.force)
            report.status(k)
            target += dt
            if clock() > target + dt:
                # more than a whole period late: start a new schedule from now instead
                # of bursting steps to catch up (the overrun is already counted)
                target = clock()
            self._realtime_idle(k, target, spin, answered, sent, sleep_until)
        report.status(self.n_steps, "finished", force=True)

    def _realtime_handshake(self, sent: np.ndarray) -> float:
        """Step 0 of realtime mode: wait for the controller's first answer (its start-up is
        not a real-time fault), a lockstep handshake; returns the wall time the clock starts."""
        clock = time.perf_counter
        cmd = self._await_command(0, self.p["startup_timeout_s"])
        if cmd is not None:
            self.report.latencies.append(clock() - sent[0])
            self.gate.apply_now(0, cmd, clock())
        start = clock()
        self.gate.last_valid_wall_s = start
        return start

    def _realtime_idle(self, k, target, spin, answered, sent, sleep_until) -> None:
        """The rest of the period ending at ``target``: wait for the answer to state ``k``
        until the spin phase, sleep to ``target - spin``, spin to ``target``."""
        clock = time.perf_counter
        while not answered:
            remaining = target - spin - clock()
            if remaining <= 0:
                break
            self._wait(remaining)
            answered = self._take_commands_realtime(k + 1, sent, want=k)
        if target - spin - clock() > 0:
            sleep_until(target - spin)
        while clock() < target:
            pass

    def _take_commands_realtime(self, k: int, sent: np.ndarray, want: int | None = None) -> bool:
        """Take every queued command, record its round trip, hold the newest valid one from
        step ``k``; True when one answered state ``want`` (default ``k``) or a later one."""
        cmd = self._take_command(None)
        if cmd is None:
            return False
        step, now = cmd[0], time.perf_counter()
        # late, counted and not applied (a stale command would keep the watchdog quiet): an
        # answer to a state not published yet, to a state older than the last one applied,
        # or to one published more than command_timeout_s ago
        age = now - sent[step % 4096] if 0 <= k - step < 4096 else math.inf
        if step > k or step < self._rt_applied or age > self.p["command_timeout_s"]:
            self.gate.count_late()
            return False
        self._rt_applied = step
        self.report.latencies.append(age)
        self.gate.apply_now(k, cmd, now)
        return step >= (k if want is None else want)


def _run(sim: SimNode, stop) -> int:
    """The sim node under :func:`ridelab_ros.lifecycle.run_node`: the loop, then every message
    acknowledged by the subscribers; returns the exit code."""
    try:
        finished = sim.run(stop)
    except SimNodeError as exc:
        print(f"sim_node: error: {exc}", file=sys.stderr)
        return exc.code
    # the recorder may lag behind: it must have every message before the node goes away
    if not sim.wait_acknowledged():
        sim.node.get_logger().warning(
            f"not every message was acknowledged by the subscribers within "
            f"{ACK_TIMEOUT_S:g} s (a subscriber lags or has gone)"
        )
    return 0 if finished else EXIT_INTERRUPTED


def preload() -> None:
    """A warm start's work before the parameters come (:mod:`ridelab_ros.warm`): the set-up's
    imports, and numba's cached per-step and gate functions, loaded by a warm-up of the
    default vehicle; they are the same compiled code for every vehicle, so the node's own
    warm-up then costs 0.02 s instead of 0.75 s of CPU (measured with semar-t)."""
    from ridelab_ros.codec import FixedLayoutCodec

    from suspension_interfaces.msg import VehicleState
    from suspension_sim.control.gate import CommandGate, GateConfig
    from suspension_sim.model.sim_core import SimCore

    vehicle = next(p.default for p in PARAMETERS if p.name == "vehicle")
    core = SimCore.from_spec(vehicle, speed_mps=20.0, dt_s=0.001)
    core.warm_up(FixedLayoutCodec(VehicleState))
    c_max = tuple(float(c) for c in core.corner_c_max_nspm())
    CommandGate(GateConfig(dt_s=0.001, c_max_nspm=c_max)).warm_up()
    # and what the node's set-up imports besides
    import diagnostic_msgs.msg  # noqa: F401
    import ridelab_ros.spin  # noqa: F401
    import rosgraph_msgs.msg  # noqa: F401

    import suspension_sim.nodes.sim_report  # noqa: F401
    import suspension_sim.nodes.sim_startup  # noqa: F401
    import suspension_sim.nodes.vehicle_info  # noqa: F401
    import suspension_sim.road.buffer  # noqa: F401


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run suspension_sim sim_node``; returns the exit status."""
    from ridelab_ros.lifecycle import run_node

    def build() -> SimNode:
        import rclpy

        return SimNode(rclpy.create_node("sim_node"))

    return run_node("sim_node", build, _run, argv=argv, fast_exit=True, preload=preload)


if __name__ == "__main__":
    sys.exit(main())
