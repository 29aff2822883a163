"""A node stopped while it is still importing exits at once, quietly, with 128 + the signal.

Each node executable runs alone as a subprocess (ROS_DOMAIN_ID 63, localhost only). The test
waits until the node's process has installed the early handlers (its ``SigCgt`` mask in
``/proc/PID/status`` shows SIGTERM caught: nothing else catches it before the node's own
``stop_on_signals``, which comes after the imports), then signals it at once, while the
imports of rclpy, numpy and the node module still run. Without ``ridelab_ros.early_exit``
a SIGINT there ends in a ``KeyboardInterrupt`` traceback and a SIGTERM goes on to start the
node and exit 0. The executables are lean scripts that install the handlers before they
import anything the interpreter's own start-up has not.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
from node_process import start_node
from ridelab_ros.early_exit import NODES, is_node_process
from suspension_sim.rig.launcher import resolve_executable

DOMAIN = 63


def _caught(pid: int) -> int | None:
    """The process's mask of caught signals (``SigCgt``), None once it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            return next(int(ln.split()[1], 16) for ln in f if ln.startswith("SigCgt:"))
    except (FileNotFoundError, ProcessLookupError, StopIteration):
        return None


def _wait_handlers(proc, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        mask = _caught(proc.pid)
        assert mask is not None and proc.poll() is None, proc.communicate()
        if mask & (1 << (signal.SIGTERM - 1)):
            return
        time.sleep(0.001)
    raise AssertionError("the node never installed its signal handlers")


@pytest.mark.ros
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("package,executable", sorted(NODES), ids=lambda v: str(v))
def test_a_signal_while_importing_exits_quietly(package, executable, sig):
    proc = start_node(package, executable, DOMAIN)
    try:
        _wait_handlers(proc)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    assert out == "" and err == ""


def _imported(importtime_err: str) -> list[str]:
    """Module names in the order their imports finished, from ``-X importtime``'s lines."""
    lines = [ln for ln in importtime_err.splitlines() if ln.startswith("import time:")]
    return [ln.rsplit("|", 1)[1].strip() for ln in lines[1:]]  # the first is the header


@pytest.mark.parametrize("package,executable", sorted(NODES), ids=lambda v: str(v))
def test_the_executable_is_the_lean_script(package, executable):
    text = resolve_executable(package, executable).read_text()
    assert f'node_main("{package}", "{executable}")' in text
    assert "importlib" not in text and "import re" not in text, text


@pytest.mark.ros
@pytest.mark.parametrize("package,executable", sorted(NODES), ids=lambda v: str(v))
def test_the_handlers_come_right_after_the_interpreter_start_up(package, executable, monkeypatch):
    """What the process imports before ``ridelab_ros`` (whose ``early_exit`` installs the
    handlers, importing nothing new) ``python -c pass`` imports too; a console-script wrapper
    adds ``importlib.metadata``."""
    monkeypatch.setenv("PYTHONPROFILEIMPORTTIME", "1")
    bare = subprocess.run([sys.executable, "-c", "pass"], capture_output=True, text=True)
    proc = start_node(package, executable, DOMAIN)
    try:
        _wait_handlers(proc)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, err
    imported = _imported(err)
    # the package's line comes before early_exit runs (whose own line may never come)
    before = set(imported[: imported.index("ridelab_ros")])
    assert before <= set(_imported(bare.stderr)), before - set(_imported(bare.stderr))


@pytest.mark.ros
@pytest.mark.parametrize("package,executable", [("road_publisher", "road_node"),
                                                ("suspension_sim", "sim_node")])  # fmt: skip
def test_sigterm_as_soon_as_the_pid_exists_is_quiet(package, executable):
    proc = start_node(package, executable, DOMAIN)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    # before the early handlers, SIGTERM's default action ends the process (-15); after, 143
    assert proc.returncode in (-signal.SIGTERM, 128 + signal.SIGTERM)
    assert out == "" and err == ""


def test_only_a_node_process_installs_the_early_handlers():
    lib = "/ws/install/road_publisher/lib"
    assert is_node_process(["/venv/bin/python", f"{lib}/road_publisher/road_node", "--ros-args"])
    assert is_node_process(["python", "-u", "/i/lib/suspension_sim/sim_node"])
    assert is_node_process(["python", "-m", "controller_node.controller"])
    assert not is_node_process(["/venv/bin/python", "/ws/lib/suspension_sim/ridelab", "run"])
    assert not is_node_process(["python", "-m", "pytest", "tests/test_rig.py"])
    assert not is_node_process(["python", "/home/me/lib/mine/controller"])  # someone else's
    # this test process imported the node packages and kept its own handlers
    from ridelab_ros import early_exit

    assert early_exit._exit_now not in map(signal.getsignal, (signal.SIGINT, signal.SIGTERM))
