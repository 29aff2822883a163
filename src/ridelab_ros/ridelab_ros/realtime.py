"""Realtime loops of a node: absolute sleeps to a deadline and realtime scheduling of the
loop thread (Linux; both fall back to what any POSIX system has)."""

from __future__ import annotations

import os
import time


def abs_sleeper():
    """``sleep_until(t)``: sleep to ``time.perf_counter() == t`` with ``clock_nanosleep``
    on an absolute ``CLOCK_MONOTONIC`` deadline (POSIX.1-2001), timer slack set to 1 us
    (``prctl(PR_SET_TIMERSLACK)``, Linux; the default slack of 50 us would show in the loop
    period). Falls back to a relative ``time.sleep`` where libc lacks them."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        nanosleep = libc.clock_nanosleep
    except (OSError, AttributeError):
        return lambda t: time.sleep(max(0.0, t - time.perf_counter()))
    libc.prctl(29, 1000, 0, 0, 0)  # PR_SET_TIMERSLACK = 29, in ns

    class Timespec(ctypes.Structure):
        _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]

    ts = Timespec()
    ref = ctypes.byref(ts)
    nanosleep.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]
    clock_monotonic, timer_abstime = 1, 1

    def sleep_until(t: float) -> None:
        ns = int(t * 1e9)
        ts.tv_sec, ts.tv_nsec = divmod(ns, 1_000_000_000)
        nanosleep(clock_monotonic, timer_abstime, ref, None)  # EINTR: the spin finishes

    return sleep_until


def set_rt_priority(priority: int, logger) -> None:
    """SCHED_FIFO at ``priority`` for this thread (POSIX realtime scheduling): no
    normal process on the CPU delays the loop; the loop sleeps most of each period,
    and the kernel's realtime throttling keeps 5 % of every second for the others."""
    if priority <= 0:
        return
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as exc:
        logger.warning(
            f"parameter rt_priority: SCHED_FIFO {priority} not allowed ({exc}); "
            "the loop runs with normal scheduling"
        )


#: The CPUs a node pins itself to once it is built (``"0"``, ``"0,1"``; set by ``ridelab
#: run``, which places the nodes: ``suspension_sim.rig.launcher.split_cpus``).
CPUS_VAR = "RIDELAB_CPUS"


def pin_to_cpus(cpus: str | None = None) -> frozenset[int]:
    """Every thread of this process (the DDS threads included) on ``cpus`` (default: the
    :data:`CPUS_VAR` of the environment; empty or unset: left alone); returns the set.

    A node pins itself once it is built rather than from its start: its start-up (imports,
    numba's cache) then runs on any free CPU, while its loop keeps the placement that
    docs/rig.md measures (``sched_setaffinity(2)``; threads started later inherit it).
    """
    text = os.environ.get(CPUS_VAR, "") if cpus is None else cpus
    chosen = frozenset(int(c) for c in text.split(",") if c.strip())
    if not chosen:
        return chosen
    done: set[str] = set()
    while todo := set(os.listdir("/proc/self/task")) - done:  # until no thread is new
        for tid in todo:
            try:
                os.sched_setaffinity(int(tid), chosen)
            except ProcessLookupError:  # the thread has ended meanwhile
                pass
        done |= todo
    return chosen
