"""Starting one child process the way the rig does: resolve its executable as ``ros2 run``
does, and set it up between fork and exec (parent-death signal, niceness, CPUs).

:mod:`suspension_sim.rig.launcher` and :mod:`suspension_sim.rig.warm_pool` both start nodes
with these.
"""

from __future__ import annotations

import ctypes
import os
import signal
from pathlib import Path
from typing import Any

_PR_SET_PDEATHSIG = 1


class LaunchError(RuntimeError):
    """A node could not be resolved, started, or died: the message names it and shows its log."""


def resolve_executable(package: str, executable: str) -> Path:
    """Path of ``executable`` of ``package`` as ``ros2 run package executable`` finds it.

    Raises
    ------
    LaunchError
        When the package is not in the ament index or has no such executable.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise LaunchError(
            f"package '{package}' is not in the ament index "
            f"(AMENT_PREFIX_PATH={os.environ.get('AMENT_PREFIX_PATH', '')!r}); "
            "run 'make setup' and '. tools/env.sh'"
        ) from None
    path = prefix / "lib" / package / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        available = sorted(p.name for p in (prefix / "lib" / package).glob("*") if p.is_file())
        raise LaunchError(
            f"package '{package}' has no executable '{executable}' in {path.parent} "
            f"(found: {', '.join(available) or 'none'})"
        )
    return path


def _set_parent_death_signal() -> None:  # runs in the child between fork and exec
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def _child_setup(nice: int, cpus: frozenset[int] | None = None) -> Any:
    """The ``preexec_fn`` of a child: parent-death signal, ``nice`` more niceness, and the
    CPUs it may run on (``sched_setaffinity(2)``; its threads inherit both)."""

    def setup() -> None:
        _set_parent_death_signal()
        if nice:
            os.nice(nice)  # relative: a run started under nice 19 stays at 19
        if cpus:
            os.sched_setaffinity(0, cpus)

    return setup
