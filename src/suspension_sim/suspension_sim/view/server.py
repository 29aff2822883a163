"""A loopback-only Rerun web viewer server (``rerun --serve-web --bind 127.0.0.1``).

The SDK's ``serve_grpc`` / ``serve_web_viewer`` bind to all interfaces and are never used.
The server never outlives the process that started it: the viewer binary itself is the
child (not the ``rerun`` entry point, a Python wrapper that would leave the binary behind),
and it gets SIGTERM from the kernel when its parent dies, even by SIGKILL
(``PR_SET_PDEATHSIG``, as every node of a run: :mod:`suspension_sim.rig.launcher`).
"""

from __future__ import annotations

from collections.abc import Mapping


def rerun_executable() -> str:
    """Path of the ``rerun`` viewer binary: the one the ``rerun-sdk`` wheel ships
    (``rerun_cli/rerun``, what the ``rerun`` entry point runs as its child), else the
    ``rerun`` of this Python environment or on ``PATH``."""
    import importlib.util
    import os
    import shutil
    import sys
    from pathlib import Path

    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin and "RERUN_CLI_PATH" not in os.environ:
        binary = Path(spec.origin).parent / "rerun"
        if binary.is_file() and os.access(binary, os.X_OK):
            return str(binary)
    local = Path(sys.executable).parent / "rerun"
    if local.is_file() and os.access(local, os.X_OK):
        return str(local)
    found = shutil.which("rerun")
    if not found:
        raise FileNotFoundError("the 'rerun' viewer binary is not installed (pip: rerun-sdk)")
    return found


def port_taken(host: str, port: int) -> bool:
    """Whether a socket already listens on TCP ``host:port`` (``bind`` fails with EADDRINUSE).

    Binds with ``SO_REUSEADDR``, as the viewer binary does, so a port that only has
    connections in TIME_WAIT counts as free. A ``connect`` probe is not used: to a closed
    port in the ephemeral range it can connect to itself (TCP simultaneous open) and report
    the port as taken.
    """
    import errno
    import socket

    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return True
            raise
    return False


def _accepts(host: str, port: int) -> bool:
    """Whether something listening on ``host:port`` accepts a connection (not a self-connect)."""
    import socket

    with socket.socket() as s:
        if s.connect_ex((host, port)) != 0:
            return False
        return s.getsockname() != s.getpeername()


def _group_alive(pgid: int) -> bool:
    """Whether a process group still has a live (non-zombie) member."""
    import os
    from pathlib import Path

    proc = Path("/proc")
    if not proc.is_dir():
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return False
        return True
    for stat in proc.glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":  # fields: state, ppid, pgrp, ...
            return True
    return False


class ViewerServer:
    """A ``rerun --serve-web`` process listening on 127.0.0.1 only (context manager).

    Starts ``rerun --serve-web --bind 127.0.0.1 --port PORT --web-viewer-port WEB_PORT``
    and waits until both ports accept connections. :attr:`grpc_url` is what the SDK
    connects to, :attr:`web_url` what a browser opens. The SDK's own ``serve_grpc`` /
    ``serve_web_viewer`` are never used: they bind to all interfaces.
    """

    HOST = "127.0.0.1"

    def __init__(
        self,
        port: int = 9876,
        web_port: int = 9090,
        *,
        memory_limit: str = "25%",
        log_path: str | None = None,
        env: Mapping[str, str] | None = None,
    ) -> None:
        for name, value in (("port", port), ("web_port", web_port)):
            if not 1 <= int(value) <= 65535:
                raise ValueError(f"{name}: {value!r} is not allowed (must be 1..65535)")
        if int(port) == int(web_port):
            raise ValueError(f"web_port: {web_port!r} is not allowed (must differ from port)")
        self.port, self.web_port = int(port), int(web_port)
        self.memory_limit = memory_limit
        self.log_path = log_path
        self.env = dict(env) if env is not None else None
        self.proc = None
        self._log = None

    @property
    def grpc_url(self) -> str:
        return f"rerun+http://{self.HOST}:{self.port}/proxy"

    @property
    def web_url(self) -> str:
        from urllib.parse import quote

        return f"http://{self.HOST}:{self.web_port}/?url={quote(self.grpc_url, safe='')}"

    def command(self) -> list[str]:
        return [
            rerun_executable(),
            "--serve-web",
            "--bind",
            self.HOST,
            "--port",
            str(self.port),
            "--web-viewer-port",
            str(self.web_port),
            "--server-memory-limit",
            self.memory_limit,
        ]

    def start(self, timeout_s: float = 20.0) -> ViewerServer:
        import subprocess
        import tempfile
        import time

        from suspension_sim.rig.spawn import _set_parent_death_signal

        for port in (self.port, self.web_port):
            if port_taken(self.HOST, port):
                raise OSError(f"port {port} on {self.HOST} is taken; choose another")
        # the viewer's output goes to log_path, or to a scratch file quoted if it fails
        self._log = open(self.log_path, "w+b") if self.log_path else tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            self.command(),
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            env=self.env,
            start_new_session=True,
            preexec_fn=_set_parent_death_signal,
        )
        deadline = time.monotonic() + timeout_s
        pending = {self.port, self.web_port}
        while pending:
            if self.proc.poll() is not None:
                code, tail = self.proc.returncode, self._log_tail()
                self.stop()
                raise OSError(f"rerun viewer server exited with code {code}{tail}")
            if time.monotonic() > deadline:
                tail = self._log_tail()
                self.stop()
                raise TimeoutError(f"rerun viewer server: ports {sorted(pending)} not open{tail}")
            for port in list(pending):
                if _accepts(self.HOST, port):
                    pending.discard(port)
            time.sleep(0.1)
        return self

    def _log_tail(self, n_lines: int = 8) -> str:
        """The last lines the viewer printed, as ``": ..."`` for an error message."""
        try:
            self._log.flush()
            self._log.seek(0)
            lines = self._log.read().decode(errors="replace").strip().splitlines()
        except (OSError, ValueError):
            return ""
        return (": " + " | ".join(lines[-n_lines:])) if lines else ""

    def stop(self, timeout_s: float = 5.0) -> None:
        import os
        import signal
        import subprocess
        import time

        if self.proc is not None:
            # the 'rerun' entry point is a wrapper around the viewer binary: stop the group
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(self.proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(timeout_s)
                except subprocess.TimeoutExpired:
                    continue
                if not _group_alive(self.proc.pid):
                    break
                time.sleep(0.2)
            deadline = time.monotonic() + timeout_s  # until the binary has closed its ports
            while _group_alive(self.proc.pid) and time.monotonic() < deadline:
                time.sleep(0.05)
            self.proc = None
        if self._log is not None:
            self._log.close()
        self._log = None

    def __enter__(self) -> ViewerServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def serve_until_signal(server: ViewerServer) -> None:
    """Block until SIGINT or SIGTERM arrives or ``server`` exits (own handlers, restored on
    return: the Rerun SDK installs a SIGINT handler of its own that does not interrupt a
    wait)."""
    import signal
    import threading

    stop = threading.Event()
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not stop.wait(0.2) and server.proc is not None and server.proc.poll() is None:
            pass
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
