"""One wait-set spinner for the raw (CDR bytes) subscriptions of a node.

The lockstep rig does one state -> command round trip per step; the executor's
per-callback bookkeeping costs more than a control law (rclpy's ``spin`` measured about
250 us of CPU per 1 kHz state in the road node, a persistent wait set about 10 us, and
1.5x the round trips of ``executor.spin``), so raw subscriptions are taken from one wait
set and the executor only services timers and parameter services every
``service_period_s``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any


class RawSpinner:
    """Take a node's raw subscriptions from one persistent wait set.

    Parameters
    ----------
    node : rclpy.node.Node
    executor : rclpy.executors.Executor or None
        Holds ``node``; serviced (timers, parameter services) every ``service_period_s``.
        None for a node that takes every message itself (:meth:`wait`, :meth:`take`): an
        executor would take them first.
    service_period_s : float
        Longest wait per round and period of the executor's service, s.
    subscriptions : callable, optional
        Returns the subscriptions to take, read every round (a node that subscribes
        topics as they appear); default: the node's raw subscriptions at construction.
    with_info : bool
        Call the callbacks with ``(bytes, message_info)`` instead of ``bytes``.
    service_callbacks : int
        Executor callbacks run per service (one per ``spin_once``).
    """

    def __init__(
        self,
        node: Any,
        executor: Any,
        service_period_s: float = 0.1,
        *,
        subscriptions: Callable[[], Iterable[Any]] | None = None,
        with_info: bool = False,
        service_callbacks: int = 1,
    ) -> None:
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

        if subscriptions is None:
            fixed = [s for s in node.subscriptions if s.raw]
            subscriptions = lambda: fixed  # noqa: E731 - the fixed list, read per round
        self.node = node
        self.executor = executor
        self.period_s = float(service_period_s)
        self._subscriptions = subscriptions
        self._with_info = with_info
        self._service_callbacks = int(service_callbacks)
        n_max = max(len(list(subscriptions())), len(getattr(node, "topic_names", ())) + 4)
        self.ws = _rclpy.WaitSet(n_max, 0, 0, 0, 0, 0, node.context.handle)
        self._last_service = 0.0

    def spin_once(self, timeout_sec: float) -> int:
        """Wait up to ``min(timeout_sec, service_period_s)``, take every queued message;
        returns how many were taken."""
        subs = [s for s in self._subscriptions() if s is not None]
        ws = self.ws
        ws.clear_entities()
        for sub in subs:
            ws.add_subscription(sub.handle)
        ws.wait(int(min(timeout_sec, self.period_s) * 1e9))
        taken = 0
        for sub in subs:
            handle, msg_type, callback = sub.handle, sub.msg_type, sub.callback
            while True:
                with handle:
                    r = handle.take_message(msg_type, True)
                if r is None:
                    break
                if self._with_info:
                    callback(r[0], r[1])
                else:
                    callback(r[0])
                taken += 1
        self.service()
        return taken

    def service(self) -> None:
        """Run the executor's ready callbacks when ``service_period_s`` has passed."""
        now = time.monotonic()
        if self.executor is not None and now - self._last_service >= self.period_s:
            self._last_service = now
            for _ in range(self._service_callbacks):
                self.executor.spin_once(timeout_sec=0.0)

    def wait(self, timeout_s: float, subscriptions: Iterable[Any]) -> None:
        """Wait until one of ``subscriptions`` holds a message, at most ``timeout_s``, without
        taking it (a node whose loop takes its own messages, :meth:`take`)."""
        ws = self.ws
        ws.clear_entities()
        for sub in subscriptions:
            ws.add_subscription(sub.handle)
        ws.wait(max(0, int(timeout_s * 1e9)))

    @staticmethod
    def take(sub: Any) -> Any:
        """The oldest queued message of ``sub`` (``bytes`` of a raw subscription), or None."""
        handle = sub.handle
        with handle:
            r = handle.take_message(sub.msg_type, sub.raw)
        return None if r is None else r[0]

    def spin(self, stop: Any = None) -> None:
        """Spin until the node's context is shut down or ``stop`` (an Event) is set."""
        while self.node.context.ok() and not (stop is not None and stop.is_set()):
            self.spin_once(self.period_s)
