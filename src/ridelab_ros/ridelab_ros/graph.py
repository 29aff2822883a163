"""The graph as a publishing node sees it: which subscribers have matched its writers, and
whether they have acknowledged every message (so the node may leave without losing any)."""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any


def all_matched(node: Any, publishers: Iterable[Any]) -> bool:
    """True when every subscriber the graph knows of, of each publisher's topic, has matched
    that publisher (under load discovery of one topic can lag another's by seconds, and a
    volatile message published before the match is lost for that subscriber)."""
    return all(
        pub.get_subscription_count() >= node.count_subscribers(pub.topic_name) for pub in publishers
    )


def wait_acknowledged(publishers: Iterable[Any], timeout_s: float) -> bool:
    """Wait until every reliable subscriber has acknowledged every message of each publisher,
    at most ``timeout_s`` wall time in all; True when all were acknowledged (a keep-all history
    only delivers while its writer exists)."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + timeout_s
    ok = True
    for pub in publishers:
        left = max(0.0, deadline - time.monotonic())
        ok = pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and ok
    return ok
