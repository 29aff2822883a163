"""Warm start: ``ridelab run`` starts its nodes' processes before it plans the run.

A node process started with ``RIDELAB_WARM_START=1`` loads its modules, waits for one start
message on stdin (its command line, environment and log file) and then runs as if started
with them; end of file or a stop signal while it waits ends it quietly
(:mod:`ridelab_ros.warm`). :class:`suspension_sim.rig.warm_pool.WarmPool` holds such
processes and kills those no run takes. Nodes pin themselves to their CPUs once built
(:func:`ridelab_ros.realtime.pin_to_cpus`). The ``ros`` tests run inside
``/work/wt-tools/netns-run``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

#: A stand-in node: it loads (prints "loaded" to the original stdout), waits for its start
#: message, then reports what it got to its new stdout (the message's log file).
NODE = textwrap.dedent(
    """
    import os, sys
    from ridelab_ros.warm import await_start
    argv = await_start(None, preload=lambda: print("loaded", flush=True))
    print(json.dumps({"argv": argv, "sys_argv": sys.argv, "x": os.environ.get("X"),
                      "warm": os.environ.get("RIDELAB_WARM_START")}), flush=True)
    """
).replace("import os, sys", "import json, os, sys")


def _start(env_extra: dict[str, str]) -> subprocess.Popen:
    env = dict(os.environ, **env_extra)
    proc = subprocess.Popen(
        [sys.executable, "-c", NODE], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )  # fmt: skip
    assert proc.stdout.readline() == b"loaded\n"  # the condition: it has loaded and waits
    return proc


def test_a_warm_node_runs_with_the_start_message(tmp_path):
    proc = _start({"RIDELAB_WARM_START": "1"})
    log = tmp_path / "node.log"
    env = {k: v for k, v in os.environ.items() if k != "RIDELAB_WARM_START"}
    message = {"argv": ["node", "--ros-args", "-p", "a:=1"], "env": dict(env, X="7"),
               "log": str(log)}  # fmt: skip
    out, err = proc.communicate(json.dumps(message).encode() + b"\n", timeout=60)
    assert proc.returncode == 0, err
    assert out == b""  # from the message on, its output goes to the log
    got = json.loads(log.read_text())
    assert got["argv"] == got["sys_argv"] == message["argv"]
    assert got["x"] == "7" and got["warm"] is None  # the message's environment, whole


def test_what_a_warm_node_printed_while_loading_comes_first_in_its_log(tmp_path):
    import tempfile
    import time

    early = tempfile.TemporaryFile()  # as the pool gives it: anonymous, read and write
    env = dict(os.environ, RIDELAB_WARM_START="1")
    proc = subprocess.Popen(
        [sys.executable, "-c", NODE], env=env, stdin=subprocess.PIPE, stdout=early,
        stderr=subprocess.STDOUT,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while os.fstat(early.fileno()).st_size == 0:  # the condition: it has loaded
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    log = tmp_path / "node.log"
    message = {"argv": ["node"], "env": dict(os.environ), "log": str(log)}
    proc.communicate(json.dumps(message).encode() + b"\n", timeout=60)
    assert proc.returncode == 0
    first, second = log.read_text().splitlines()
    assert first == "loaded" and json.loads(second)["argv"] == ["node"]


@pytest.mark.parametrize("how", ["eof", "SIGTERM", "SIGINT"])
def test_a_warm_node_no_run_needs_ends_quietly(how):
    proc = _start({"RIDELAB_WARM_START": "1"})
    if how != "eof":
        proc.send_signal(getattr(signal, how))
    out, err = proc.communicate(b"", timeout=60)  # closes stdin: end of file
    expected = 0 if how == "eof" else 128 + getattr(signal, how)
    assert (proc.returncode, out, err) == (expected, b"", b"")


def test_without_the_variable_a_node_starts_as_always():
    proc = subprocess.run(
        [sys.executable, "-c", NODE], env={k: v for k, v in os.environ.items()
                                          if k != "RIDELAB_WARM_START"},
        stdin=subprocess.DEVNULL, capture_output=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0
    got = json.loads(proc.stdout.decode().splitlines()[-1])
    assert got["argv"] is None and "loaded" not in proc.stdout.decode()


def test_pin_to_cpus_pins_every_thread_of_the_process():
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("needs 2 CPUs: pinning to one of them must be visible")
    cpu = min(os.sched_getaffinity(0))
    code = textwrap.dedent(
        f"""
        import os, threading
        from ridelab_ros.realtime import pin_to_cpus
        done = threading.Event()
        t = threading.Thread(target=done.wait); t.start()
        assert pin_to_cpus("{cpu}") == frozenset({{{cpu}}})
        masks = {{tid: os.sched_getaffinity(int(tid)) for tid in os.listdir("/proc/self/task")}}
        done.set(); t.join()
        assert len(masks) >= 2 and all(m == {{{cpu}}} for m in masks.values()), masks
        assert pin_to_cpus("") == frozenset()
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


@pytest.mark.ros
def test_the_pool_kills_what_no_run_takes(tmp_path, monkeypatch):
    from suspension_sim.rig.warm_pool import WarmPool

    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # TMPDIR is read again
    pool = WarmPool([("road_publisher", "road_node", 5), ("suspension_sim", "no_such_node", 0)])
    assert list(tmp_path.iterdir()) == []  # its logs are anonymous: a killed run leaves none
    assert pool.take("road_publisher", "road_node", 0) is None  # another niceness
    assert pool.take("suspension_sim", "no_such_node", 0) is None  # not started: cold start
    held = list(pool._waiting.values())
    assert len(held) == 1
    pool.close()
    assert held[0].proc.returncode == -signal.SIGKILL
    assert held[0].log.closed and held[0].proc.stdin.closed


@pytest.mark.ros
@pytest.mark.parametrize("refused", ["vehicle", "parser"])
def test_a_refused_run_leaves_no_warm_process_behind(tmp_path, refused):
    """The nodes' processes start before the options are parsed (cli/run_start.py): a bad
    value (refused by the plan) or a missing option (refused by the parser) kills them."""
    env = dict(os.environ, TMPDIR=str(tmp_path))
    args = ["--vehicle", "no-such-car", "--road", "iso8608:C", "--speed", "20"]
    if refused == "parser":
        args = ["--vehicle", "verros2005"]  # no --road, --speed
    proc = subprocess.run(
        [sys.executable, "-m", "suspension_sim.cli", "run", *args, "--duration", "1",
         "--out", str(tmp_path / "run")],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []  # no warm directory, no bag
    assert not _processes_with(f"TMPDIR={tmp_path}")


def _processes_with(entry: str) -> list[int]:
    """Pids of the processes whose environment has ``entry``."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            env = (d / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if entry.encode() in env:
            found.append(int(d.name))
    return found
