"""Warm start: a node process imports while its launcher is still planning the run.

``ridelab run`` starts each node's process before it has made the run's plan, with
:data:`WARM_VAR` set and a pipe on standard input. The node imports its modules (and, where
it has one, runs its ``preload``: numba's cached kernels), then :func:`await_start` blocks
until the launcher writes one line of JSON, the start message::

    {"argv": [...], "env": {...}, "log": "PATH"}

``argv`` is the node's command line (``--ros-args ...``), ``env`` its whole environment
(the run's domain, DDS profile and log directory) and ``log`` the file its standard output
and error go to from then on. End of file instead of a message (the run was refused, or
needs no such node) ends the process with code 0 once it has loaded; SIGINT and SIGTERM
while it loads or waits end it at once with ``128 + signal``. Without :data:`WARM_VAR`
(``ros2 run``, launch files, a node started by hand) nothing changes.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from collections.abc import Callable
from typing import Any

#: Set to 1 in a node's environment by the launcher: wait for the start message on stdin.
WARM_VAR = "RIDELAB_WARM_START"


def _exit_quietly(signum: int, _frame) -> None:
    """A signal before the start message: nothing is open yet, nothing to clean up."""
    os._exit(128 + signum)


def _redirect_output(path: str) -> None:
    """Standard output and error appended to ``path`` from now on, after what this process
    printed before (its standard output is then the launcher's anonymous file, open for
    reading too: :class:`suspension_sim.rig.warm_pool.WarmProcess`)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        size = os.fstat(1).st_size
        if size:
            os.write(fd, os.pread(1, size, 0))
    except OSError:  # not a readable file (a pipe, a terminal): nothing to carry over
        pass
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


def read_start_message() -> bytes:
    """The start message's line from stdin (empty at end of file)."""
    return sys.stdin.buffer.readline()


def await_start(
    argv: list[str] | None, preload: Callable[[], None] | None = None, stop: Any = None
) -> list[str] | None:
    """The node's command line.

    Parameters
    ----------
    argv : list of str or None
        The command line as given; returned as it is outside a warm start.
    preload : callable, optional
        In a warm start (:data:`WARM_VAR`), what to load before the start message.
    stop : threading.Event, optional
        The node's stop event (:func:`ridelab_ros.lifecycle.stop_on_signals`): set by a
        signal before this call, it ends a warm start at once, as a signal while it waits.

    Returns
    -------
    list of str or None
        ``argv``, or the start message's command line once its environment and log file are
        in place.
    """
    if os.environ.get(WARM_VAR) != "1":
        return argv
    previous = {s: signal.signal(s, _exit_quietly) for s in (signal.SIGINT, signal.SIGTERM)}
    if stop is not None and stop.is_set():  # stopped while it imported
        os._exit(128 + int(getattr(stop, "signum", signal.SIGTERM)))
    if preload is not None:
        preload()
    line = read_start_message()
    if not line.strip():
        os._exit(0)  # not needed: nothing was opened
    message = json.loads(line)
    os.environ.clear()
    os.environ.update(message["env"])
    _redirect_output(message["log"])
    for s, handler in previous.items():
        signal.signal(s, handler)
    sys.argv = list(message["argv"])
    return sys.argv
