"""Sim-time stamps: the ``builtin_interfaces/Time`` of a simulated time, one rule for every
node and bag writer."""

from __future__ import annotations

import math


def sim_stamp(t_s: float) -> tuple[int, int]:
    """``(sec, nanosec)`` of simulated time ``t_s`` (s, >= 0): whole seconds and the rest
    rounded to the nearest nanosecond (a rest that rounds up to 1 s carries into ``sec``)."""
    sec = int(math.floor(t_s))
    nsec = int(round((t_s - sec) * 1e9))
    if nsec >= 1_000_000_000:
        sec, nsec = sec + 1, nsec - 1_000_000_000
    return sec, nsec
