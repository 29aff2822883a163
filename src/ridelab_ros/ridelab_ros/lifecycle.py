"""The life cycle every ridelab node shares: init, build, spin, stop on a signal, clean up.

:func:`run_node` installs SIGINT and SIGTERM handlers that set a stop event (rclpy's own
handlers are off, so a signal never surfaces as a traceback in the middle of a callback),
builds the node, reports a bad parameter as one line with exit code 2, runs the node's
loop until the event is set or the context is shut down, then closes the node, destroys
it and shuts rclpy down.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any

#: Exit code of a node whose parameters are refused.
EXIT_BAD_PARAMETER = 2
#: Set to 1 in a node's environment (``ridelab run`` does): the node process ends with
#: :func:`exit_now` once its work is done and rclpy is shut down, without the interpreter's
#: teardown (module and numba/LLVM finalisation: 1.3 to 1.6 s of a sim node under load).
FAST_EXIT_VAR = "RIDELAB_FAST_EXIT"


def exit_now(code: int) -> None:
    """End the process with ``code`` at once, after flushing stdout and stderr (no atexit
    handlers, no interpreter teardown): for a process whose files are closed and flushed."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed or broken stream: nothing left to flush
            pass
    os._exit(code)


def fast_exit_wanted() -> bool:
    """True when the environment asks for :func:`exit_now` (:data:`FAST_EXIT_VAR`), and no
    coverage measurement would lose its data (``COVERAGE_PROCESS_START``)."""
    return os.environ.get(FAST_EXIT_VAR) == "1" and not os.environ.get("COVERAGE_PROCESS_START")


def stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM (installed at once, before any slow import)."""
    stop = threading.Event()

    def on_signal(signum: int, _frame: Any) -> None:
        stop.signum = signum  # which one: a warm start exits with it (ridelab_ros.warm)
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    return stop


def run_node(
    name: str,
    build: Callable[[], Any],
    loop: Callable[[Any, threading.Event], int | None],
    *,
    argv: list[str] | None = None,
    close: Callable[[Any], None] | None = None,
    bad_input: tuple[type[BaseException], ...] = (ValueError,),
    stop: threading.Event | None = None,
    fast_exit: bool = False,
    preload: Callable[[], None] | None = None,
) -> int:
    """Run one node process; returns its exit code.

    Parameters
    ----------
    name : str
        Prefix of the error line (``name: error: ...``).
    build : callable
        Makes the node (after ``rclpy.init``); raising one of ``bad_input`` (plus rclpy's
        ``ParameterException``) ends the process with :data:`EXIT_BAD_PARAMETER`.
    loop : callable
        ``loop(node, stop)`` runs until ``stop`` is set or the context ends; may return an
        exit code (default 0).
    close : callable, optional
        ``close(node)`` before the node is destroyed (flush, last messages), also after an
        error in ``loop``.
    stop : threading.Event, optional
        From :func:`stop_on_signals`, when the caller installed it earlier.
    fast_exit : bool
        End the process with :func:`exit_now` once rclpy is shut down, when the environment
        asks for it (:func:`fast_exit_wanted`): for a node whose files are closed by then.
    preload : callable, optional
        In a warm start (:mod:`ridelab_ros.warm`), what to load before the start message
        comes (imports, numba's cached kernels).

    The node pins itself to the CPUs of :data:`ridelab_ros.realtime.CPUS_VAR` once built.
    """
    stop = stop if stop is not None else stop_on_signals()
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions

    from ridelab_ros.realtime import pin_to_cpus
    from ridelab_ros.warm import await_start

    argv = await_start(argv, preload, stop)
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = build()
    except (*bad_input, ParameterException) as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return EXIT_BAD_PARAMETER
    # off through the start-up (ridelab_ros.early_exit); what the start-up made (modules,
    # compiled code) stays, so it is frozen rather than traversed by a first collection
    gc.freeze()
    gc.enable()
    pin_to_cpus()
    code: int | None = 0
    try:
        code = loop(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:
            if close is not None:
                close(node)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
    if fast_exit and fast_exit_wanted():
        exit_now(int(code or 0))
    return int(code or 0)
