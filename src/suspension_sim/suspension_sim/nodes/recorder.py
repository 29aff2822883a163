"""``recorder`` node: record the rig's topics into a rosbag2-compatible MCAP bag.

Thin adapter over :class:`suspension_sim.bag.BagWriter`: raw (serialised) subscriptions, one
per topic, write the CDR bytes as they arrive with the DDS receive time as log time and the
source time as publish time. QoS follows what rosbag2 does: reliable, deep keep-last,
transient local for the latched road topics, adapted to the publishers' offered QoS when one
offers less (best effort or volatile). The bag is finished on SIGINT and SIGTERM.

Parameters
----------
output : str
    Bag directory to create (or a path ending in ``.mcap``).
topics : str[]
    Topics to record; types of topics outside the rig's table are taken from the graph.
config_json, config_file : str
    The run configuration (JSON text, or a JSON/YAML file), stored as bag metadata.
chunk_size_bytes, chunk_period_s, compression : chunking and compression of the MCAP file.
executor : str
    ``waitset`` (default): the subscriptions are taken from one wait set in a plain loop
    (no executor bookkeeping per message; log time is the DDS receive time); ``events``:
    rclpy's C++ EventsExecutor (log time is the time of the callback); ``single``: the
    SingleThreadedExecutor.
"""

from __future__ import annotations

import importlib
import json
import sys
import threading
from pathlib import Path
from time import time_ns
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile
from ridelab_ros.params import Param, declare_parameters
from ridelab_ros.topics import RECORDER_MATCHED, Qos, qos_profile

from suspension_sim.bag.qos import qos_from_rclpy
from suspension_sim.bag.topics import (
    DEFAULT_RECORD_TOPICS,
    LATCHED_TOPICS,
    RECORD_DEPTH,
    RIG_TOPICS,
)
from suspension_sim.bag.writer import BagWriteError, BagWriter

#: Values of the ``executor`` parameter.
EXECUTORS = ("waitset", "events", "single")


def load_config(config_json: str, config_file: str) -> dict[str, Any]:
    """The run configuration from the ``config_json`` / ``config_file`` parameters.

    Raises
    ------
    ValueError
        Unparsable JSON/YAML or a file that does not exist; names the parameter.
    """
    config: dict[str, Any] = {}
    if config_file:
        path = Path(config_file)
        if not path.is_file():
            raise ValueError(f"parameter 'config_file': {config_file!r} does not exist")
        import yaml

        from suspension_sim import yaml_text

        text = path.read_text()
        try:  # YAML is a superset of JSON; ridelab run writes JSON, which json reads 10x faster
            data = json.loads(text) if path.suffix == ".json" else yaml_text.load(text)
        except (json.JSONDecodeError, yaml.YAMLError) as exc:
            raise ValueError(f"parameter 'config_file': {config_file!r} is not YAML/JSON") from exc
        if not isinstance(data, dict):
            raise ValueError(f"parameter 'config_file': {config_file!r} must hold a mapping")
        config.update(data)
    if config_json:
        try:
            data = json.loads(config_json)
        except json.JSONDecodeError as exc:
            raise ValueError(f"parameter 'config_json': not valid JSON ({exc})") from exc
        if not isinstance(data, dict):
            raise ValueError("parameter 'config_json': must be a JSON object")
        config.update(data)
    return config


def _message_class(type_name: str) -> Any:
    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class _Sink:
    """Subscription callback writing one topic's raw messages (bytes, MessageInfo).

    Log time is the DDS receive time and publish time the source time, as in rosbag2.
    """

    __slots__ = ("write", "topic", "node")

    def __init__(self, node: Any, topic: str) -> None:
        self.write = node.writer.write
        self.topic = topic
        self.node = node

    def __call__(self, data: bytes, info: Any) -> None:
        try:
            self.write(self.topic, data, info["received_timestamp"], info["source_timestamp"])
        except BagWriteError as exc:
            self.node.fail(exc)


class _SinkNow(_Sink):
    """The same for rclpy's EventsExecutor, which cannot pass MessageInfo (rclpy 9.1:
    ``SystemError: null argument``): log time is the system time at the callback."""

    __slots__ = ()

    def __call__(self, data: bytes) -> None:  # type: ignore[override]
        try:
            self.write(self.topic, data, time_ns())
        except BagWriteError as exc:
            self.node.fail(exc)


#: The recorder's parameters (docs/bags.md).
PARAMETERS = (
    Param("output", "", "bag directory (or .mcap file) to create"),
    Param("topics", list(DEFAULT_RECORD_TOPICS), "topics to record"),
    Param("config_json", "", "run configuration as JSON"),
    Param("config_file", "", "run configuration file, JSON/YAML"),
    Param(
        "chunk_size_bytes", 64 * 1024, "close an MCAP chunk after this many bytes", 1024, 64 << 20
    ),
    Param(
        "chunk_period_s",
        0.25,
        "close an MCAP chunk after this long, s (bounds the loss on a crash)",
        0.01,
        1.0,
    ),  # fmt: skip
    Param("compression", "zstd", "zstd, lz4 or none"),
    Param(
        "executor",
        "waitset",
        "'waitset' (a wait-set loop), 'events' (rclpy's C++ EventsExecutor) or "
        "'single' (SingleThreadedExecutor)",
    ),  # fmt: skip
)


def _check_parameters(p: dict[str, Any]) -> None:
    if p["executor"] not in EXECUTORS:
        raise ValueError(
            f"parameter 'executor': {p['executor']!r} is not allowed "
            f"(one of {', '.join(repr(e) for e in EXECUTORS)})"
        )
    if not p["output"]:
        raise ValueError("parameter 'output': empty (give the bag directory to create)")
    for t in p["topics"]:
        if not str(t).startswith("/"):
            raise ValueError(
                f"parameter 'topics': {t!r} is not allowed (absolute names, e.g. '/vehicle/state')"
            )


def _matching_qos(current: Any, offered: list[Any]) -> Any:
    """The subscription QoS that matches every offered QoS, or None if ``current`` does:
    best effort if any publisher is, volatile if any publisher is."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    reliability, durability = current.reliability, current.durability
    if any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered):
        reliability = ReliabilityPolicy.BEST_EFFORT
    if any(p.durability == DurabilityPolicy.VOLATILE for p in offered):
        durability = DurabilityPolicy.VOLATILE
    if reliability == current.reliability and durability == current.durability:
        return None
    return QoSProfile(
        history=current.history, depth=current.depth, reliability=reliability,
        durability=durability,
    )  # fmt: skip


class RecorderNode(Node):
    """Records the rig's topics to an MCAP bag (``suspension_sim.bag.BagWriter``)."""

    def __init__(self) -> None:
        super().__init__("recorder")
        p = declare_parameters(self, PARAMETERS)
        _check_parameters(p)
        self.topic_names = [str(t) for t in p["topics"]]
        params = {k: v for k, v in p.items() if k != "config_json"}
        params["topics"] = list(params["topics"])
        config = load_config(p["config_json"], p["config_file"])
        config.setdefault("recorder", params)
        self.writer = BagWriter(
            p["output"],
            config,
            chunk_size=int(p["chunk_size_bytes"]),
            chunk_period_s=float(p["chunk_period_s"]),
            compression=str(p["compression"]),
        )
        self.error: BaseException | None = None
        self.stop = threading.Event()
        # the EventsExecutor cannot pass MessageInfo; the others pass the receive time
        self._sink = _SinkNow if p["executor"] == "events" else _Sink
        self._subs: dict[str, Any] = {}
        self._qos: dict[str, QoSProfile] = {}
        for topic in self.topic_names:
            if topic in RIG_TOPICS:
                self._subscribe(topic, RIG_TOPICS[topic], self._default_qos(topic))
        self.create_timer(float(p["chunk_period_s"]) / 2.0, self.writer.flush_if_due)
        self.create_timer(0.25, self._discover)
        self._create_matched_report()
        self.get_logger().info(f"recording {len(self.topic_names)} topics to {p['output']}")

    def _create_matched_report(self) -> None:
        """``/recorder/matched``: the publishers matched per topic, published on each change
        (checked at the spinner's service rate), for the sim node's start-up wait."""
        from diagnostic_msgs.msg import DiagnosticStatus

        self._matched_msg = DiagnosticStatus
        self._matched: dict[str, int] | None = None
        self._pub_matched = self.create_publisher(
            DiagnosticStatus, RECORDER_MATCHED.name, qos_profile(RECORDER_MATCHED.publisher)
        )
        self.create_timer(0.02, self._report_matched)

    def _report_matched(self) -> None:
        from diagnostic_msgs.msg import KeyValue

        matched = {
            t: (0 if self._subs.get(t) is None else self._subs[t].get_publisher_count())
            for t in self.topic_names
        }
        if matched == self._matched:
            return
        self._matched = matched
        msg = self._matched_msg(name="recorder", message="publishers matched per topic")
        msg.values = [KeyValue(key=t, value=str(n)) for t, n in matched.items()]
        self._pub_matched.publish(msg)

    @staticmethod
    def _default_qos(topic: str) -> QoSProfile:
        """Reliable, deep keep-last; transient local on the latched topics (as rosbag2)."""
        return qos_profile(Qos(depth=RECORD_DEPTH, transient_local=topic in LATCHED_TOPICS))

    def _subscribe(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        try:
            cls = _message_class(type_name)
        except (ImportError, AttributeError, ValueError) as exc:
            self.get_logger().error(f"{topic}: cannot import {type_name} ({exc}); skipped")
            self._subs[topic] = None
            return
        if topic not in self.writer.topics:
            self.writer.add_topic(topic, type_name, qos_from_rclpy(qos))
        self._subs[topic] = self.create_subscription(
            cls, topic, self._sink(self, topic), qos, raw=True
        )
        self._qos[topic] = qos

    def _discover(self) -> None:
        """Subscribe topics that appeared; adapt QoS to what publishers offer."""
        graph = None
        for topic in self.topic_names:
            if topic not in self._subs:
                if graph is None:
                    graph = dict(self.get_topic_names_and_types())
                types = graph.get(topic)
                if types:
                    self._subscribe(topic, types[0], self._default_qos(topic))
                continue
            if self._subs[topic] is None:
                continue
            pubs = self.get_publishers_info_by_topic(topic)
            if not pubs:
                continue
            offered = [p.qos_profile for p in pubs]
            self.writer.set_topic_qos(topic, offered)  # until the first message
            self._adapt(topic, offered)

    def _adapt(self, topic: str, offered: list[Any]) -> None:
        qos = _matching_qos(self._qos[topic], offered)
        if qos is None:
            return
        self.get_logger().warning(
            f"{topic}: a publisher offers {qos.reliability.name.lower()}/"
            f"{qos.durability.name.lower()}; resubscribing to match"
        )
        self.destroy_subscription(self._subs[topic])
        type_name = self.writer.topics[topic]
        self._subs[topic] = self.create_subscription(
            _message_class(type_name), topic, self._sink(self, topic), qos, raw=True
        )
        self._qos[topic] = qos

    def fail(self, exc: BaseException) -> None:
        if self.error is None:
            self.error = exc
            self.get_logger().fatal(str(exc))
        self.stop.set()

    def close(self) -> None:
        missing = [t for t in self.topic_names if self._subs.get(t) is None]
        if missing:
            self.get_logger().info(f"never appeared in the graph: {', '.join(missing)}")
        try:
            self.writer.close()
        except BagWriteError as exc:
            self.fail(exc)
            return
        counts = self.writer.counts()
        self.get_logger().info(
            f"finished {self.writer.mcap_path}: {sum(counts.values())} messages "
            f"({', '.join(f'{t} {n}' for t, n in counts.items())})"
        )


def _drain(spin_once: Any, writer: Any, quiet_s: float = 0.03, limit_s: float = 4.0) -> None:
    """Take what is still queued after the stop signal, until quiet for ``quiet_s``.

    ``ridelab run`` stops the recorder once the sim node and the controller have exited,
    each after its messages were acknowledged, so those are already in the subscriptions'
    queues (on a loaded machine the recorder may lag behind by a second or more); the quiet
    time only covers what the other nodes sent last, in flight on loopback or shared memory.
    """
    import time

    deadline = time.monotonic() + limit_s
    last_count, last_change = writer.message_count, time.monotonic()
    while time.monotonic() < deadline:
        spin_once(timeout_sec=0.01)
        count = writer.message_count
        if count != last_count:
            last_count, last_change = count, time.monotonic()
        elif time.monotonic() - last_change >= quiet_s:
            return


def _make_executor(kind: str):
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor()


def _record(node: Any, stop: threading.Event) -> int:
    """Take messages until ``stop``, then what is still queued; 1 if the bag failed."""
    import gc

    from ridelab_ros.spin import RawSpinner

    kind = node.get_parameter("executor").value
    executor = _make_executor(kind)
    executor.add_node(node)
    if kind == "waitset":  # the subscriptions change as topics appear (discovery, QoS)
        spinner = RawSpinner(
            node, executor, 0.05, subscriptions=node._subs.values, with_info=True,
            service_callbacks=3,
        )  # fmt: skip
        spin_once = spinner.spin_once
    else:
        spin_once = executor.spin_once
    gc.collect()
    gc.freeze()  # modules and rclpy: out of the collector's sight for the run
    try:
        while not stop.is_set():  # a signal is seen when a wait ends: at most 0.02 s late
            spin_once(timeout_sec=0.02)
        _drain(spin_once, node.writer)
    finally:
        node.close()
        executor.remove_node(node)
    return 1 if node.error is not None else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run suspension_sim recorder --ros-args -p output:=run1``."""
    from ridelab_ros.lifecycle import run_node, stop_on_signals

    # first of all, so that a signal during start-up still ends in a finished bag
    stop = stop_on_signals()

    def build():
        node = RecorderNode()
        node.stop = stop
        return node

    return run_node(
        "recorder", build, _record, argv=argv, bad_input=(ValueError, OSError), stop=stop,
        fast_exit=True,
    )  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
