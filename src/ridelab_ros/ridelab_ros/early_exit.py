"""A node stopped while it is still starting ends at once and quietly.

A node's imports (rclpy, numpy, numba, the package's own start-up) take a second or more.
Python's default SIGINT handler raises ``KeyboardInterrupt`` wherever the import happens to
be, which prints a traceback into the node's log; :func:`ridelab_ros.lifecycle.stop_on_signals`
takes over only once the imports are done. This module installs SIGINT and SIGTERM handlers
that exit at once with ``128 + signal`` (130, 143: the shell's code for death by that signal,
and what ``ridelab run`` returns when interrupted), writing nothing. It does so on import,
only in a node process (the executable ``lib/<package>/<name>`` of :data:`NODES`, or
``python -m`` of a node module), never in ``ridelab`` or a test that imports the same
packages; the package ``__init__`` of every node package imports it first.

The executables are lean scripts (``scripts/<name>`` of each node package, see
:mod:`ridelab_ros.entry_scripts`), not console-script wrappers: their first statement
imports this module (``ridelab_ros``'s ``__init__`` imports nothing; this module only
``gc``, ``os``, ``signal``, ``sys``), then :func:`node_main` runs the node. Measured at a load
average of 1.2-1.4 on 2 cores (30 starts each, medians), the handlers were in place, from
``Popen``, after 101-103 ms wall and 95 ms CPU with the wrapper (``re``, ``importlib.metadata``
and the entry-point look-up: about 35 ms) and after 66-68 ms wall and 62 ms CPU with the
script; a bare ``python x.py`` whose first line installs a handler took 62-63 ms. At a load
average of 26 the wrapper's window had been 2.3 to 3.3 s.

What comes before the script's first line cannot be covered from Python: a SIGINT sent to
``python x.py`` in the first 8-11 ms after ``Popen`` (before the interpreter installs its
own SIGINT handler) kills it silently (exit -2); from then until the first line (``site``
and the venv's ``.pth`` files, up to 45-53 ms at a load average of 0.4) Python prints
``Fatal Python error: init_import_site: Failed to import the site module``, a traceback
ending in ``KeyboardInterrupt`` and exits 1. A SIGTERM there dies silently (exit -15).
``ridelab run`` stops its nodes with SIGTERM only, so this window concerns hand-started
nodes (``ros2 run``) only.
"""

import gc
import os
import signal
import sys

#: The node executables, ``(package, executable)``, and their modules.
NODES = {
    ("suspension_sim", "sim_node"): "suspension_sim.nodes.sim",
    ("suspension_sim", "recorder"): "suspension_sim.nodes.recorder",
    ("suspension_sim", "rerun_bridge"): "suspension_sim.nodes.rerun_bridge",
    ("suspension_sim", "fault_injector"): "suspension_sim.nodes.fault",
    ("controller_node", "controller"): "controller_node.controller",
    ("road_publisher", "road_node"): "road_publisher.road_node",
}

#: The node executables that run numba kernels (see :mod:`ridelab_ros.lean_imports`).
NUMBA_NODES = frozenset({("suspension_sim", "sim_node"), ("controller_node", "controller")})


def is_node_process(argv: list[str] | None = None) -> bool:
    """Whether this process runs a ridelab node: ``argv`` (default ``sys.orig_argv``) names
    ``.../lib/<package>/<executable>`` of :data:`NODES` or ``-m <node module>``."""
    argv = list(sys.orig_argv if argv is None else argv)
    if "-m" in argv[:-1] and argv[argv.index("-m") + 1] in NODES.values():
        return True
    scripts = [a for a in argv[:3] if not a.startswith("-")]
    for a in scripts:
        head, name = os.path.split(a)
        if (os.path.basename(head), name) in NODES:
            return True
    return False


def _exit_now(signum: int, _frame) -> None:
    os._exit(128 + signum)


def _handle() -> None:
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, _exit_now)


def install() -> bool:
    """In a node process (:func:`is_node_process`), SIGINT and SIGTERM exit at once with
    ``128 + signal``, and the cyclic garbage collector is off until the node is built
    (:func:`ridelab_ros.lifecycle.run_node` turns it on again); returns whether it did so.
    ``stop_on_signals`` replaces the handlers when the node starts.

    The collector's passes over the growing heap of imported modules and numba's compiler
    objects cost 20 % of a node's start-up: the sim node's imports and kernel warm-up took
    1.13 to 1.23 CPU s without it, 1.42 to 1.43 s with it (three runs each)."""
    if not is_node_process():
        return False
    _handle()
    gc.disable()
    return True


def node_main(package: str, executable: str) -> None:
    """The body of a node's entry script ``lib/<package>/<executable>``: the handlers (again,
    whatever the script was called as) and the collector off, as :func:`install`, the lean
    imports of :mod:`ridelab_ros.lean_imports`, then the node module of :data:`NODES` and its
    ``main()``, whose return value is the exit code."""
    _handle()
    gc.disable()
    module = NODES[(package, executable)]
    from ridelab_ros import lean_imports

    lean_imports.import_rosidl_runtime()
    lean_imports.log_callers_without_source()
    if (package, executable) in NUMBA_NODES:
        lean_imports.import_numba()
    __import__(module)
    sys.exit(sys.modules[module].main())


install()
