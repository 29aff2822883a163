"""Warm start: a node process imports while its launcher is still planning the run.

``ridelab run`` starts each node's process before it has made the run's plan, with
:data:`WARM_VAR` set and a pipe on standard input. The node imports its modules (and, where
it has one, runs its ``preload``: numba's cached kernels), then :func:`await_start` blocks
until the launcher writes one line of JSON, the start message::

    {"argv": [...], "env": {...}, "log": "PATH"}

``argv`` is the node's command line (``--ros-args ...``), ``env`` its whole environment
(the run's domain, DDS profile and log directory) and ``log`` the file its standard output
and error go to from then on. End of file instead of a message (the run was refused, or
needs no such node) ends the process at once with code 0; so do SIGINT and SIGTERM while it
waits, with ``128 + signal``. Without :data:`WARM_VAR` (``ros2 run``, launch files, a node
started by hand) nothing changes.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from collections.abc import Callable

#: Set to 1 in a node's environment by the launcher: wait for the start message on stdin.
WARM_VAR = "RIDELAB_WARM_START"


def _exit_quietly(signum: int, _frame) -> None:
    os._exit(128 + signum)


def _redirect_output(path: str) -> None:
    """Standard output and error appended to ``path`` from now on."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


def read_start_message() -> bytes:
    """The start message's line from stdin (empty at end of file)."""
    return sys.stdin.buffer.readline()


def await_start(argv: list[str] | None, preload: Callable[[], None] | None = None):
    """The node's command line: ``argv`` as given, or, in a warm start (:data:`WARM_VAR`),
    the one of the start message, after ``preload()`` has run and the message's environment
    and log file are in place."""
    if os.environ.get(WARM_VAR) != "1":
        return argv
    previous = {s: signal.signal(s, _exit_quietly) for s in (signal.SIGINT, signal.SIGTERM)}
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
