"""numba imported for a node process, without two import-time costs a node never uses.

* ``import numba`` imports ``coverage`` when it is installed (``numba.misc.coverage_support``
  reports jitted lines to a running coverage measurement): 0.05 s of CPU. It is kept out
  when no measurement runs in the process (``coverage`` not imported yet, as a
  ``COVERAGE_PROCESS_START`` start-up would have done); a later ``import coverage`` works.
* numba's first dispatch imports ``numba.np.arraymath``, whose import-time probe
  ``numba.np.linalg.ensure_blas()`` imports ``scipy.linalg`` (0.24 s of CPU) only to learn
  whether BLAS is there. The probe is replaced by one that asks whether scipy is installed,
  which is the same answer: every scipy numba accepts (1.0 or later) has
  ``scipy.linalg.cython_blas``, and numba's compiled BLAS calls import it themselves when
  they first run. numba's check of the LAPACK integer width is kept.

:func:`ridelab_ros.early_exit.node_main` calls :func:`import_numba` for the nodes that run
compiled kernels (the sim node and the controller), before their modules are imported.
"""

from __future__ import annotations

import sys
from importlib.util import find_spec


def import_numba() -> None:
    """Import numba as the module says; nothing if numba is imported already."""
    if "numba" in sys.modules:
        return
    keep_out = "coverage" not in sys.modules
    if keep_out:
        sys.modules["coverage"] = None  # makes numba's ``import coverage`` an ImportError
    try:
        from numba.np import linalg
    finally:
        if keep_out and sys.modules.get("coverage", False) is None:
            del sys.modules["coverage"]

    def ensure_blas() -> None:
        if find_spec("scipy") is None:
            raise ImportError("scipy 0.16+ is required for linear algebra")  # numba's words
        check_width = getattr(linalg, "_check_lapack_int_width", None)  # as in numba 0.68
        if check_width is not None:
            check_width()

    linalg.ensure_blas = ensure_blas
