"""Seeded message faults of a link: delay, jitter and loss (ROS-free).

The realtime ``fault_injector`` node draws every relayed message's delay and loss from a
:class:`FaultSchedule`; the lockstep command gate (:mod:`suspension_sim.control.gate`) draws
its command losses from one with the same seed, so both lose the same commands.
"""

from __future__ import annotations

import math

import numpy as np


class FaultSchedule:
    """Seeded delay and loss draws of a link (ROS-free), one draw per message.

    Per message: a loss draw ``U(0, 1) < drop_probability`` (only when it is > 0), then for a
    kept message a jitter draw ``latency + jitter U(0, 1)`` (only when ``jitter_s > 0``). The
    same seed gives the same delays and losses for the same message sequence; the lockstep
    gate (no jitter) draws only the losses.

    Parameters
    ----------
    latency_s, jitter_s : float
        Fixed delay and the width of the uniform jitter added to it, s (>= 0).
    drop_probability : float
        Probability in [0, 1] that a message is lost.
    seed : int
    """

    def __init__(self, latency_s: float, jitter_s: float, drop_probability: float, seed: int):
        for name, v in (("latency_s", latency_s), ("jitter_s", jitter_s)):
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"fault schedule: {name}={v!r} is not allowed (must be >= 0)")
        if not (0.0 <= drop_probability <= 1.0):
            raise ValueError(
                f"fault schedule: drop_probability={drop_probability!r} is not allowed "
                "(must be in [0, 1])"
            )
        self.latency_s = float(latency_s)
        self.jitter_s = float(jitter_s)
        self.drop_probability = float(drop_probability)
        self.rng = np.random.default_rng(int(seed))
        self.relayed = 0
        self.dropped = 0
        self.delay_sum_s = 0.0
        self.delay_max_s = 0.0

    def draw(self) -> float | None:
        """Delay of the next message, s, or None when it is lost."""
        if self.drop_probability > 0.0 and self.rng.random() < self.drop_probability:
            self.dropped += 1
            return None
        delay = self.latency_s
        if self.jitter_s > 0.0:
            delay += self.jitter_s * self.rng.random()
        self.relayed += 1
        self.delay_sum_s += delay
        self.delay_max_s = max(self.delay_max_s, delay)
        return delay

    def summary(self) -> dict[str, float]:
        """Messages relayed and dropped, mean and largest delay (s)."""
        return {
            "relayed": self.relayed,
            "dropped": self.dropped,
            "delay_mean_s": self.delay_sum_s / self.relayed if self.relayed else 0.0,
            "delay_max_s": self.delay_max_s,
        }
