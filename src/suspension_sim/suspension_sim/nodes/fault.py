"""``suspension_sim fault_injector``: a faulty link between the rig and the controller under test.

It relays, as raw CDR bytes,

* ``/vehicle/state`` -> ``/controller/vehicle/state`` (and ``/vehicle/sensors`` ->
  ``/controller/vehicle/sensors``),
* ``/controller/damper/command`` -> ``/damper/command``,

holding each message for ``latency + U(0, jitter)`` wall-clock seconds and losing it with
probability ``drop_probability``, drawn by :class:`suspension_sim.control.faults.FaultSchedule`
(seeded: the same seed draws the same delays and losses for the same message sequence; the
lockstep command gate draws its losses with the same class). The controller under test is
remapped to the ``/controller/...`` topics (``ridelab run --fault-latency-ms ...`` in realtime
mode does that).

The parameters and the realised faults (messages relayed and dropped per direction, delay
mean and max) are published on ``/diagnostics`` every ``status_period_s`` (recorded in the
bag). This is the realtime fault path; in lockstep the sim node's command gate applies latency
and drops itself, in steps, so the result stays deterministic (docs/hil.md).
"""

from __future__ import annotations

import heapq
import sys
import threading
import time

from ridelab_ros.params import Param, declare_parameters
from ridelab_ros.ranges import lo_hi

from suspension_sim.control.faults import FaultSchedule

#: (input topic, output topic, message type name, direction) of each relayed direction.
LINKS = (
    ("/vehicle/state", "/controller/vehicle/state", "VehicleState", "state"),
    ("/vehicle/sensors", "/controller/vehicle/sensors", "VehicleSensors", "state"),
    ("/controller/damper/command", "/damper/command", "DamperCommand", "command"),
)

#: The fault injector's parameters (docs/hil.md); shared bounds from ``ridelab_ros.ranges``.
PARAMETERS = (
    Param("command_latency_s", 0.0, "delay of commands, s", **lo_hi("command_latency_s")),
    Param("state_latency_s", 0.0, "delay of states and sensor samples, s",
          **lo_hi("command_latency_s")),
    Param("jitter_s", 0.0, "uniform jitter added to each delay, s", **lo_hi("command_jitter_s")),
    Param("drop_probability", 0.0, "probability a message is lost", **lo_hi("drop_probability")),
    Param("status_period_s", 0.5, "period of the /diagnostics report, s", 0.0, 60.0),
    Param("seed", 0, "fault seed (commands draw with seed + 1)", **lo_hi("fault_seed")),
)  # fmt: skip


class FaultInjector:
    """The relays of :data:`LINKS`, their fault schedules and the ``/diagnostics`` report."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from ridelab_ros.spin import RawSpinner
        from ridelab_ros.topics import DIAGNOSTICS, Qos, qos_profile

        import suspension_interfaces.msg as msgs

        self.node = node
        p = self.p = declare_parameters(node, PARAMETERS)
        self.schedules = {
            "state": FaultSchedule(p["state_latency_s"], p["jitter_s"], p["drop_probability"],
                                   p["seed"]),
            "command": FaultSchedule(p["command_latency_s"], p["jitter_s"],
                                     p["drop_probability"], p["seed"] + 1),
        }  # fmt: skip
        self.pending: list = []  # heap of (due wall time, sequence, publisher, bytes)
        self._seq = 0
        qos = qos_profile(Qos(depth=100))
        for src, dst, type_name, kind in LINKS:
            msg_type = getattr(msgs, type_name, None)
            if msg_type is not None:
                pub = node.create_publisher(msg_type, dst, qos)
                relay = self._relay(pub, self.schedules[kind])
                node.create_subscription(msg_type, src, relay, qos, raw=True)
        self.pub_diag = node.create_publisher(
            DiagnosticArray, DIAGNOSTICS.name, qos_profile(DIAGNOSTICS.publisher)
        )
        self.executor = SingleThreadedExecutor()  # parameter services, every 0.1 s
        self.executor.add_node(node)
        self.spinner = RawSpinner(node, self.executor)
        node.get_logger().info(
            f"fault_injector: command latency {p['command_latency_s']:g} s, state latency "
            f"{p['state_latency_s']:g} s, jitter {p['jitter_s']:g} s, drop "
            f"{p['drop_probability']:g}, seed {p['seed']}"
        )

    def _relay(self, pub, sched: FaultSchedule):
        """The subscription callback of one link: drop, publish now, or hold until due."""

        def relay(data: bytes) -> None:
            delay = sched.draw()
            if delay is None:
                return
            if delay <= 0.0:
                pub.publish(data)
                return
            self._seq += 1
            heapq.heappush(self.pending, (time.perf_counter() + delay, self._seq, pub, data))

        return relay

    def run(self, stop: threading.Event) -> None:
        """Relay until ``stop``: publish what is due, report every ``status_period_s``."""
        period = self.p["status_period_s"]
        pending = self.pending
        next_report = time.perf_counter() + period
        while self.node.context.ok() and not stop.is_set():
            now = time.perf_counter()
            while pending and pending[0][0] <= now:
                _, _, pub, data = heapq.heappop(pending)
                pub.publish(data)
            if now >= next_report:
                self.report()
                next_report = now + period
            wait = min(next_report, pending[0][0] if pending else next_report) - now
            self.spinner.spin_once(max(0.0, min(wait, 0.01)))

    def report(self, final: bool = False) -> None:
        """``/diagnostics``: the parameters and the faults realised so far."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        p = self.p
        values = {
            "command_latency_s": f"{p['command_latency_s']:g}",
            "state_latency_s": f"{p['state_latency_s']:g}",
            "jitter_s": f"{p['jitter_s']:g}",
            "drop_probability": f"{p['drop_probability']:g}",
            "seed": str(p["seed"]),
        }
        for kind, sched in self.schedules.items():
            for key, value in sched.summary().items():
                values[f"{kind}_{key}"] = f"{value:g}"
        st = DiagnosticStatus(name="fault_injector: link faults", hardware_id="rig")
        st.level = DiagnosticStatus.OK
        c = self.schedules["command"].summary()
        st.message = (
            f"commands relayed {c['relayed']}, dropped {c['dropped']}, mean delay "
            f"{1e3 * c['delay_mean_s']:.2f} ms" + (" (final)" if final else "")
        )
        st.values = [KeyValue(key=key, value=value) for key, value in values.items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.node.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def close(self) -> None:
        """The final report (best effort: the context may be gone on shutdown)."""
        try:
            self.report(final=True)
            time.sleep(0.05)
        except Exception:  # noqa: BLE001 - the context may be gone on shutdown
            pass
        self.executor.shutdown()

    def destroy_node(self) -> None:
        self.node.destroy_node()


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run suspension_sim fault_injector``; returns the exit status."""
    from ridelab_ros.lifecycle import run_node

    def build() -> FaultInjector:
        import rclpy

        return FaultInjector(rclpy.create_node("fault_injector"))

    return run_node(
        "fault_injector", build, FaultInjector.run, argv=argv, close=FaultInjector.close
    )


if __name__ == "__main__":
    sys.exit(main())
