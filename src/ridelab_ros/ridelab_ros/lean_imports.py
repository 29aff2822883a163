"""A node process's imports, without what third-party packages import that a node never uses.

* ``rosidl_generator_py``, which every message type imports for its type support, imports
  its own code generator (``rosidl_parser``, ``lark``, ``em``: 0.04 s) unless that fails, a
  case it handles; :func:`import_rosidl_runtime` makes it fail.
* ``import numba`` imports ``coverage`` when it is installed (``numba.misc.coverage_support``
  reports jitted lines to a running coverage measurement): 0.05 s. It is kept out when no
  measurement runs in the process (``coverage`` not imported yet, as a
  ``COVERAGE_PROCESS_START`` start-up would have done).
* numba's first dispatch loads its typing registries: ``numba.core.typing.cffi_utils`` builds
  a ``cffi.FFI()``, whose C parser (``pycparser``) takes 0.11 s, for jitted code that calls
  cffi functions; it is kept out.
* The same dispatch imports ``numba.np.arraymath``, whose import-time probe
  ``numba.np.linalg.ensure_blas()`` imports ``scipy.linalg`` (0.24 s) only to learn whether
  BLAS is there. The probe is replaced by one that asks whether scipy is installed, which is
  the same answer: every scipy numba accepts (1.0 or later) has ``scipy.linalg.cython_blas``,
  and numba's compiled BLAS calls import it themselves when they first run. numba's check of
  the LAPACK integer width is kept.

* rclpy's logger finds the file of each log call's caller with ``inspect.getframeinfo``,
  which also reads the source lines around the call; to find the source, the first call
  maps every loaded module to its file (0.04 s in the sim node, at its first log line).
  :func:`log_callers_without_source` gives rclpy's logger the same function without the
  source lines, which it does not use: the same file, line and function.

What is kept out is blocked only while these imports run: a later ``import coverage`` or
``import cffi`` works. :func:`ridelab_ros.early_exit.node_main` calls
:func:`import_rosidl_runtime` and :func:`log_callers_without_source` for every node and
:func:`import_numba` for the nodes that run compiled kernels (the sim node and the
controller), before their modules are imported.
"""

from __future__ import annotations

import contextlib
import functools
import inspect
import sys
import types
from collections.abc import Iterator
from importlib.util import find_spec


@contextlib.contextmanager
def _kept_out(*names: str) -> Iterator[None]:
    """``import name`` raises ImportError inside the block, for each of ``names`` not imported
    yet."""
    blocked = [n for n in names if n not in sys.modules]
    for n in blocked:
        sys.modules[n] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        for n in blocked:
            if sys.modules.get(n, False) is None:
                del sys.modules[n]


def import_rosidl_runtime() -> None:
    """Import ``rosidl_generator_py`` (``import_type_support``) without its generator."""
    if "rosidl_generator_py" in sys.modules:
        return
    with _kept_out("rosidl_generator_py.generate_py_impl"):
        import rosidl_generator_py  # noqa: F401


def log_callers_without_source() -> None:
    """rclpy's logger module sees an ``inspect`` whose ``getframeinfo`` has ``context=0``."""
    from rclpy.impl import rcutils_logger

    if getattr(rcutils_logger, "inspect", None) is not inspect:
        return  # another rclpy, or done already
    shim = types.ModuleType("inspect")
    shim.__dict__.update(inspect.__dict__)
    shim.getframeinfo = functools.partial(inspect.getframeinfo, context=0)
    rcutils_logger.inspect = shim


def import_numba() -> None:
    """Import numba and its typing registries as the module says; nothing if numba is
    imported already."""
    if "numba" in sys.modules:
        return
    with _kept_out("coverage", "cffi"):
        from numba.core.typing import cffi_utils  # noqa: F401
        from numba.np import linalg

    def ensure_blas() -> None:
        if find_spec("scipy") is None:
            raise ImportError("scipy 0.16+ is required for linear algebra")  # numba's words
        check_width = getattr(linalg, "_check_lapack_int_width", None)  # as in numba 0.68
        if check_width is not None:
            check_width()

    linalg.ensure_blas = ensure_blas
