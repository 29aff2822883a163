"""Vehicle models, simulation, metrics and tools of ridelab."""

# first of all: a node stopped while it imports ends quietly (ridelab_ros.early_exit)
import os as _os

import ridelab_ros.early_exit  # noqa: F401

__version__ = "0.1.0"

#: Set by ``ridelab run`` in its nodes' environment to the ``NUMBA_CACHE_DIR`` it computed:
#: a node whose ``NUMBA_CACHE_DIR`` equals it skips hashing the sources (0.2 s of CPU).
NUMBA_CACHE_KEYED_VAR = "RIDELAB_NUMBA_CACHE_KEYED"

# Before any kernel is decorated: numba's cache keyed by every numba source (see the module).
_keyed = _os.environ.get(NUMBA_CACHE_KEYED_VAR)
if not _keyed or _keyed != _os.environ.get("NUMBA_CACHE_DIR"):
    from suspension_sim._numba_cache import use_source_keyed_cache as _use_source_keyed_cache

    _use_source_keyed_cache()
