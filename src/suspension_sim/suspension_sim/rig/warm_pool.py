"""Node processes started before the run is planned, taken over when it is.

``ridelab run`` starts the processes of the nodes it will most likely need as soon as it
starts, before it reads the vehicle, the road and the controller: each imports its modules
and loads numba's cached kernels (:mod:`ridelab_ros.warm`) while the plan is made, and waits
for its start message. :meth:`WarmPool.take` hands a waiting process to
:class:`suspension_sim.rig.launcher.ManagedProcess`, which sends the message; the processes
no run takes are killed (they have opened nothing yet). docs/startup.md has the time this
saves.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import IO

from ridelab_ros.warm import WARM_VAR

from suspension_sim import NUMBA_CACHE_KEYED_VAR
from suspension_sim.rig.spawn import LaunchError, _child_setup, resolve_executable


@dataclass
class WarmProcess:
    """A node process waiting for its start message."""

    proc: subprocess.Popen
    #: Its standard output and error until the message: an anonymous file (read and write),
    #: which the node copies into its run log when it takes the message (ridelab_ros.warm).
    log: IO[bytes]
    nice: int

    def early_output(self) -> bytes:
        """What the process has printed so far to its anonymous log."""
        return os.pread(self.log.fileno(), os.fstat(self.log.fileno()).st_size, 0)

    def discard(self) -> None:
        """Kill the process (it has opened nothing) and close its pipe and log."""
        if self.proc.returncode is None:  # not reaped: its pid is still its own
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGKILL)
        for f in (self.proc.stdin, self.log):
            if f is not None:
                with contextlib.suppress(OSError):
                    f.close()
        self.proc.wait()


def warm_environment(env: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment a node process starts in, before the run's own is known: this one,
    unbuffered, with :data:`ridelab_ros.warm.WARM_VAR` and numba's cache directory as
    computed by this process (:data:`suspension_sim.NUMBA_CACHE_KEYED_VAR`)."""
    out = dict(os.environ if env is None else env)
    out[WARM_VAR] = "1"
    out["PYTHONUNBUFFERED"] = "1"
    return keyed_numba_cache(out)


def keyed_numba_cache(env: dict[str, str]) -> dict[str, str]:
    """``env`` telling a child that its ``NUMBA_CACHE_DIR`` is the source-keyed one."""
    if env.get("NUMBA_CACHE_DIR"):
        env[NUMBA_CACHE_KEYED_VAR] = env["NUMBA_CACHE_DIR"]
    return env


class WarmPool:
    """Waiting node processes, one per ``(package, executable, nice)`` of ``nodes``.

    An executable that cannot be resolved or started is left out: its cold start later
    reports the error.
    """

    def __init__(self, nodes: Iterable[tuple[str, str, int]] = ()):
        self._waiting: dict[tuple[str, str], WarmProcess] = {}
        self.start(nodes)

    def start(self, nodes: Iterable[tuple[str, str, int]]) -> None:
        """Start a waiting process for each ``(package, executable, nice)`` of ``nodes``;
        each is held as soon as it is started, so that :meth:`close` finds it."""
        env = warm_environment()
        for package, executable, nice in nodes:
            try:
                cmd = [str(resolve_executable(package, executable))]
                log = tempfile.TemporaryFile()  # noqa: SIM115 - closed by discard() or the node
                proc = subprocess.Popen(
                    cmd, env=env, stdin=subprocess.PIPE, stdout=log, stderr=subprocess.STDOUT,
                    start_new_session=True, preexec_fn=_child_setup(int(nice)),
                )  # fmt: skip
            except (LaunchError, OSError):
                continue
            self._waiting[(package, executable)] = WarmProcess(proc, log, int(nice))

    def take(self, package: str, executable: str, nice: int) -> WarmProcess | None:
        """The waiting process of ``package``/``executable`` started with ``nice``, or None
        (none, another niceness, or it has exited)."""
        warm = self._waiting.get((package, executable))
        if warm is None or warm.nice != int(nice):
            return None
        del self._waiting[(package, executable)]
        if warm.proc.poll() is not None:  # it died loading: a cold start says why
            warm.discard()
            return None
        return warm

    def close(self) -> None:
        """Kill the processes no run took."""
        while self._waiting:
            self._waiting.popitem()[1].discard()

    def __enter__(self) -> WarmPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
