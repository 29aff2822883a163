"""Start ROS 2 nodes as OS processes the way ``ros2 run`` does, and stop them cleanly.

PyPI has no ``ros2`` CLI and no ``launch_ros``, so ``ridelab run`` resolves each
executable itself: ``<prefix>/lib/<package>/<executable>`` where ``<prefix>`` is
the package's entry in the ament index (``AMENT_PREFIX_PATH``). Every child

* gets the run's ``ROS_DOMAIN_ID`` and localhost-only discovery,
* runs in its own session (a Ctrl-C reaches ``ridelab run`` only, which then
  stops the children in order),
* is sent SIGTERM by the kernel if ``ridelab run`` dies, even by SIGKILL
  (``PR_SET_PDEATHSIG``), so no child outlives the run and the recorder still
  gets to finish its bag,
* logs stdout and stderr to ``<log_dir>/<name>.log`` (its pid in ``<name>.pid``),
* may run at a lower CPU priority (``NodeSpec.nice``, ``setpriority(2)``) so that the
  nodes on the control loop's critical path (sim node, controller) preempt it whenever
  they wake up; lowering a priority needs no privilege.

Stopping is SIGINT, then SIGTERM, then SIGKILL, each after a timeout.
"""

from __future__ import annotations

import contextlib
import fcntl
import importlib.util
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from ridelab_ros.early_exit import NODES
from ridelab_ros.realtime import CPUS_VAR

# LaunchError and resolve_executable are part of the launcher's API
from suspension_sim.rig.spawn import LaunchError, _child_setup, resolve_executable

if TYPE_CHECKING:
    from suspension_sim.rig.warm_pool import WarmPool, WarmProcess


def split_cpus(available: Sequence[int] | None = None) -> tuple[frozenset[int], frozenset[int]]:
    """CPUs of the control loop's critical path and of the background nodes.

    The sim node and the controller take turns (one waits while the other works), so they
    share one CPU, the last available; the recorder, the road node and a viewer get the
    others. Measured on 2 cores (docs/rig.md): lockstep runs 10-30 % faster and every node
    needs less CPU per step than unpinned, while the sim node and the controller on two
    different CPUs were slower. Fewer than two CPUs: no pinning (two empty sets).
    """
    cpus = sorted(os.sched_getaffinity(0) if available is None else available)
    if len(cpus) < 2:
        return frozenset(), frozenset()
    return frozenset(cpus[-1:]), frozenset(cpus[:-1])


@dataclass
class NodeSpec:
    """One node of a run: ``ros2 run <package> <executable> --ros-args ...``."""

    package: str
    executable: str
    name: str
    parameters: dict[str, Any] = field(default_factory=dict)
    arguments: list[str] = field(default_factory=list)
    #: A critical node's death aborts the run; a non-critical one (the controller under
    #: test) is reported and the run goes on (the sim node applies its fail-safe).
    critical: bool = True
    #: What the node is to the run ("controller", "viewer", ...), for messages.
    role: str = ""
    #: Niceness added to the child's (0-19; ``nice(2)``). The recorder and the road node
    #: run niced so that they never delay the sim node and the controller (docs/rig.md).
    nice: int = 0
    #: CPUs the node may run on (empty: any; :func:`split_cpus`).
    cpus: frozenset[int] = frozenset()

    def __post_init__(self) -> None:
        if not 0 <= int(self.nice) <= 19:
            raise ValueError(
                f"NodeSpec {self.name!r}: nice {self.nice} is not allowed (must be in 0..19)"
            )

    def command(self, params_file: Path | None) -> list[str]:
        cmd = [str(resolve_executable(self.package, self.executable)), *self.arguments]
        cmd += ["--ros-args", "-r", f"__node:={self.name}"]
        if params_file is not None:
            cmd += ["--params-file", str(params_file)]
        return cmd


def write_params_file(path: Path, nodes: Sequence[NodeSpec], extra: Mapping | None = None) -> Path:
    """Write a standard ROS 2 parameter YAML (``--params-file``) for ``nodes``.

    ``extra`` is a parsed user parameter file (``ridelab run --params FILE``);
    its entries override the generated ones, node by node.
    """
    data: dict[str, Any] = {}
    for node in nodes:
        data[node.name] = {"ros__parameters": dict(node.parameters)}
    for key, value in (extra or {}).items():
        params = (value or {}).get("ros__parameters", {})
        data.setdefault(key, {"ros__parameters": {}})["ros__parameters"].update(params)
    from suspension_sim import yaml_text  # not before the nodes start (cli.run_start)

    path.write_text(yaml_text.dump(data, block=False))
    return path


class ManagedProcess:
    """A child process with a log file, started in its own session."""

    def __init__(
        self, spec: NodeSpec, cmd: list[str], env: Mapping[str, str], log_dir: Path,
        attempt: int = 0, warm: WarmProcess | None = None,
    ):  # fmt: skip
        self.spec = spec
        self.name = spec.name
        self.cmd = list(cmd)
        # a restarted node (``attempt`` > 0) logs to a file of its own
        stem = spec.name if attempt == 0 else f"{spec.name}.restart{attempt}"
        self.log_path = log_dir / f"{stem}.log"
        env = dict(env)
        # our nodes pin themselves once built (ridelab_ros.realtime.pin_to_cpus), others here
        self_pinned = (spec.package, spec.executable) in NODES
        if self_pinned:
            env[CPUS_VAR] = ",".join(str(c) for c in sorted(spec.cpus))
        self._warm = warm
        if warm is not None:
            self._log: IO[bytes] = open(self.log_path, "wb")  # noqa: SIM115 - in close()
            self.proc = warm.proc
            start = {"argv": list(cmd), "env": env, "log": str(self.log_path)}
            try:
                self.proc.stdin.write(json.dumps(start).encode() + b"\n")
                self.proc.stdin.close()
            except BaseException:  # it died, or a stop signal came: nobody else stops it
                self._log.close()
                warm.discard()
                raise
        else:
            self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in close()
            self.proc = subprocess.Popen(
                cmd,
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=self._log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=_child_setup(
                    int(spec.nice), frozenset() if self_pinned else frozenset(spec.cpus)
                ),
            )
        (log_dir / f"{stem}.pid").write_text(f"{self.proc.pid}\n")

    @property
    def pid(self) -> int:
        return self.proc.pid

    def poll(self) -> int | None:
        return self.proc.poll()

    def tail(self, lines: int = 20) -> str:
        """The last ``lines`` lines of the node's log (of a warm-started node that died
        before it took its start message: what it printed while it loaded)."""
        self._log.flush()
        try:
            text = self.log_path.read_text(errors="replace")
        except OSError:
            text = ""
        if not text and self._warm is not None:
            with contextlib.suppress(OSError, ValueError):
                text = self._warm.early_output().decode(errors="replace")
        return "\n".join(text.splitlines()[-lines:])

    def stop(self, timeouts_s: tuple[float, float, float] = (5.0, 3.0, 2.0)) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL; returns the exit code."""
        for sig, timeout in zip(
            (signal.SIGINT, signal.SIGTERM, signal.SIGKILL), timeouts_s, strict=True
        ):
            if self.proc.poll() is not None:
                break
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout)
        self.close()
        return self.proc.poll()

    def close(self) -> None:
        if not self._log.closed:
            self._log.close()
        if self._warm is not None and self.proc.poll() is not None:
            self._warm.log.close()


#: Environment variable naming the directory of the domain lock files (default: the
#: temporary directory's ``ridelab-locks``).
LOCK_DIR_VAR = "RIDELAB_LOCK_DIR"


def lock_dir() -> Path:
    """The directory of the domain lock files, created world-writable and sticky (like
    ``/tmp``) so that every user's runs share it and nobody removes another's files."""
    path = Path(os.environ.get(LOCK_DIR_VAR) or Path(tempfile.gettempdir()) / "ridelab-locks")
    if not path.is_dir():
        path.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(PermissionError):  # made by another user meanwhile
            path.chmod(0o1777)
    return path


def _try_lock(path: Path) -> int | None:
    """An fd holding ``flock`` on ``path`` (created if missing), or None if another run holds it.

    The file is opened read-only (``flock`` needs no write access), so another user's lock
    file works too. A holder removes its file at exit while still holding the lock; whoever
    opened the removed file meanwhile sees a different inode at ``path`` and tries again.
    """
    while True:
        try:  # an existing file without O_CREAT: fs.protected_regular refuses O_CREAT on
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)  # another user's in a sticky dir
        except FileNotFoundError:
            try:
                fd = os.open(path, os.O_RDONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o644)
            except FileExistsError:
                continue  # another run created it meanwhile
            except PermissionError:
                return None  # a directory we may not write to: no lock to be had here
        except PermissionError:
            return None  # another user's file we may not read: treat it as held
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            with contextlib.suppress(PermissionError):
                os.fchmod(fd, 0o644)  # readable by every user whatever our umask
            return fd
        os.close(fd)


def _release_lock(path: Path, fd: int) -> None:
    """Remove the lock file (while still holding it), then release it."""
    with contextlib.suppress(OSError):  # another user's file in a sticky directory stays
        os.unlink(path)
    os.close(fd)


def reclaim_stale_locks(directory: Path) -> list[Path]:
    """Remove the lock files no run holds (left by killed runs); returns those removed."""
    removed = []
    for path in sorted(directory.glob("domain-*.lock")):
        fd = _try_lock(path)
        if fd is not None:
            _release_lock(path, fd)
            if not path.exists():
                removed.append(path)
    return removed


@contextlib.contextmanager
def reserve_domain_id(
    preferred: int | None = None, low: int = 100, high: int = 200
) -> Iterator[int]:
    """Hold a ROS domain id no other ridelab run on this machine is using.

    A lock file ``<lock_dir()>/domain-<id>.lock`` is held (``flock``) for the run's
    lifetime and removed at its end; the lock goes with the process, even on SIGKILL, and
    the file a killed run leaves is taken over (and removed) by the next run of that id.
    """
    candidates = (
        [preferred] if preferred is not None else random.sample(range(low, high), high - low)
    )
    directory = lock_dir()
    reclaim_stale_locks(directory)
    for domain in candidates:
        path = directory / f"domain-{domain}.lock"
        fd = _try_lock(path)
        if fd is None:
            if preferred is not None:
                raise LaunchError(f"ROS_DOMAIN_ID {domain} is in use by another ridelab run")
            continue
        try:
            yield domain
        finally:
            _release_lock(path, fd)
        return
    raise LaunchError(f"no free ROS_DOMAIN_ID in [{low}, {high})")


#: Environment variable naming Fast DDS's XML profile file (Fast DDS 3).
FASTDDS_PROFILES_VAR = "FASTDDS_DEFAULT_PROFILES_FILE"


#: The rig's Fast DDS profiles: localhost only (shared memory and UDP on 127.0.0.1), and
#: for ``--no-localhost-only`` the same writer timers over Fast DDS's built-in transports.
PROFILE_FILES = {True: "fastdds_rig.xml", False: "fastdds_rig_network.xml"}


def fastdds_profile(localhost_only: bool = True) -> Path:
    """The rig's Fast DDS profile, ``share/suspension_sim/config/fastdds_rig.xml`` (or
    ``fastdds_rig_network.xml`` when not ``localhost_only``).

    It sets the reliable writers' NACK suppression to 5 ms and their heartbeat period to
    0.1 s (the file says why, docs/rig.md what it measured) and, localhost only, the
    transports: shared memory and UDPv4 bound to 127.0.0.1, nothing on other interfaces.

    Raises
    ------
    LaunchError
        When ``suspension_sim`` is not in the ament index or its share has no profile.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    name = PROFILE_FILES[bool(localhost_only)]
    try:
        path = Path(get_package_share_directory("suspension_sim")) / "config" / name
    except PackageNotFoundError:
        raise LaunchError(
            "package 'suspension_sim' is not in the ament index; run 'make setup'"
        ) from None
    if not path.is_file():
        raise LaunchError(f"Fast DDS profile {path} is missing; run 'make setup' to install it")
    return path


def node_environment(
    domain_id: int, localhost_only: bool = True, fastdds_profile_file: Path | None = None,
    log_dir: Path | None = None,
) -> dict[str, str]:  # fmt: skip
    """The environment of a child node: this one, with the run's domain and discovery.

    ``fastdds_profile_file`` (the rig's :func:`fastdds_profile`) becomes
    ``FASTDDS_DEFAULT_PROFILES_FILE`` unless that is set already: a profile of the user's
    own wins (docs/rig.md says what to copy into it). Localhost only with the rig's profile,
    the profile confines the transports to loopback and shared memory, and ROS's discovery
    range is left to it (``SYSTEM_DEFAULT``: rmw_fastrtps's ``LOCALHOST`` adds a UDP
    transport of its own that binds 0.0.0.0); with a profile of the user's, localhost-only
    discovery is asked of ROS (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``). ``log_dir``
    (created) becomes ``ROS_LOG_DIR``, so the nodes' ROS log files stay with the run's
    other logs instead of collecting in ``~/.ros/log``.
    """
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    rig_profile = fastdds_profile_file is not None and not env.get(FASTDDS_PROFILES_VAR)
    if rig_profile:
        env[FASTDDS_PROFILES_VAR] = str(fastdds_profile_file)
    if localhost_only and rig_profile:
        env.pop("ROS_LOCALHOST_ONLY", None)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
    elif localhost_only:
        env["ROS_LOCALHOST_ONLY"] = "1"
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if log_dir is not None:
        log_dir.mkdir(parents=True, exist_ok=True)
        env["ROS_LOG_DIR"] = str(log_dir)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    from suspension_sim.rig.warm_pool import keyed_numba_cache

    keyed_numba_cache(env)
    # the nodes end without the interpreter's teardown once their files are closed
    from ridelab_ros.lifecycle import FAST_EXIT_VAR

    env[FAST_EXIT_VAR] = "1"
    return env


def clean_shared_memory() -> bool:
    """Remove the shared-memory segments and ports in ``/dev/shm`` of Fast DDS participants
    that are gone (a killed node leaves them; live ones hold a lock on theirs and are kept).
    Call it before the nodes start. Best effort: returns whether a clean ran.

    The ``Clean`` command of the ``fastdds shm clean`` tool runs in this process: it takes
    milliseconds, where a process of its own costs 0.28 CPU s while the nodes load. A tool
    without that module runs as its own process."""
    tool = shutil.which("fastdds") or str(Path(sys.executable).parent / "fastdds")
    script = Path(tool).resolve().parent.parent / "tools" / "fastdds" / "shm" / "clean.py"
    try:
        if script.is_file():
            spec = importlib.util.spec_from_file_location("_fastdds_shm_clean", script)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            with contextlib.redirect_stdout(io.StringIO()):  # its counts
                module.Clean().run(False)
            return True
        if os.access(tool, os.X_OK):
            cmd = [tool, "shm", "clean"]
            return subprocess.run(cmd, capture_output=True, timeout=10).returncode == 0
    except Exception:  # another Fast DDS's tool, an unreadable /dev/shm: run without it
        return False
    return False


#: Nodes whose last messages (the controller's commands, relayed by the fault injector)
#: the recorder must have before it is stopped: they wait, when stopped, until their
#: messages are acknowledged.
RECORDED_TO_THE_END = ("controller", "external_controller", "fault_injector")


def stop_together(
    procs: Sequence[ManagedProcess], awaited: Sequence[ManagedProcess] = (),
    later: Sequence[ManagedProcess] = (),
) -> None:  # fmt: skip
    """Stop ``procs`` in parallel, each with :meth:`ManagedProcess.stop` (SIGINT, SIGTERM,
    SIGKILL after its timeouts) in a thread of its own; ``later`` the same way once those of
    ``awaited`` (some of ``procs``) have exited. Returns when all have exited."""

    def stop_each(group: Sequence[ManagedProcess]) -> dict[int, threading.Thread]:
        threads = {}
        for proc in group:
            threads[id(proc)] = threading.Thread(target=proc.stop, name=f"stop-{proc.name}")
            threads[id(proc)].start()
        return threads

    threads = stop_each(procs)
    for proc in awaited:
        threads[id(proc)].join()
    threads.update(stop_each(later))
    for thread in threads.values():
        thread.join()


class ProcessGroup:
    """The nodes of one run; stops all of them (in reverse start order) on exit."""

    def __init__(
        self, env: Mapping[str, str], log_dir: Path, params_file: Path | None,
        warm: WarmPool | None = None,
    ):  # fmt: skip
        self.env = env
        self.log_dir = log_dir
        self.params_file = params_file
        self.warm = warm
        self.procs: list[ManagedProcess] = []

    def start(self, spec: NodeSpec) -> ManagedProcess:
        """Start ``spec``'s node: the waiting process of :attr:`warm` if it has one, else a
        new one."""
        cmd = spec.command(self.params_file)
        warm = self.warm.take(spec.package, spec.executable, spec.nice) if self.warm else None
        try:
            try:
                proc = ManagedProcess(spec, cmd, self.env, self.log_dir, warm=warm)
            except OSError:
                if warm is None:
                    raise
                # it died while loading (discarded): start it the ordinary way
                proc = ManagedProcess(spec, cmd, self.env, self.log_dir)
        except OSError as exc:
            raise LaunchError(f"node '{spec.name}' failed to start: {exc}") from exc
        self.procs.append(proc)
        return proc

    def check(self) -> None:
        """Raise :class:`LaunchError` naming the first critical node that has died."""
        for proc in self.procs:
            code = proc.poll()
            if code is not None and code != 0 and proc.spec.critical:
                raise LaunchError(
                    f"node '{proc.name}' ({proc.spec.package}/{proc.spec.executable}) exited with "
                    f"code {code}; its last log lines ({proc.log_path}):\n{proc.tail()}"
                )

    def wait_for(
        self, proc: ManagedProcess, timeout_s: float, poll_s: float = 0.02, supervise=None
    ) -> int | None:
        """Wait for ``proc`` to exit while watching the others (and calling ``supervise()``,
        e.g. :meth:`ControllerSupervisor.poll`, every ``poll_s``); ``None`` on timeout."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            code = proc.poll()
            if code is not None:
                return code
            self.check()
            if supervise is not None:
                supervise()
            time.sleep(poll_s)
        return None

    def failed(self) -> list[ManagedProcess]:
        """Non-critical nodes that have exited with an error."""
        return [p for p in self.procs if not p.spec.critical and p.poll() not in (None, 0)]

    def stop_all(self) -> None:
        """Stop every node, all at once but the recorder, which is stopped when the nodes it
        must hear the last of (:data:`RECORDED_TO_THE_END`) have exited."""
        procs = list(reversed(self.procs))
        last = [p for p in procs if p.spec.executable == "recorder"]
        first = [p for p in procs if p not in last]
        before_last = [p for p in first if p.name in RECORDED_TO_THE_END]
        stop_together(first, before_last, last)

    def __enter__(self) -> ProcessGroup:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
