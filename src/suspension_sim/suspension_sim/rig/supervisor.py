"""The controller under test during a ``ridelab run``: supervision, and the run's outcome.

:class:`ControllerSupervisor` watches the controller process (ours or
``--controller-command``): when it exits before the run's end it tells the sim node
(``SIGUSR1``: stop waiting for its commands), restarts it up to ``--controller-restart N``
times (``SIGUSR2`` to the sim node at each restart) and keeps each exit's code, time and last
output lines. :func:`run_outcome` reads the bag afterwards: the states recorded, the fail-safe
intervals (``/rig/failsafe``), the command counts (the last ``/rig/status``), and gives the
run's exit code and summary lines (docs/hil.md, "Fault contract").
"""

from __future__ import annotations

import json
import signal
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from suspension_sim.rig.launcher import ManagedProcess, ProcessGroup

#: ``ridelab run`` exit code: the run finished, but on the fail-safe for part of it or with
#: the controller under test exited before the end.
EXIT_FINISHED_ON_FAILSAFE = 3
#: What the sim node is sent when the controller exits and when it is restarted
#: (``suspension_sim.nodes.sim``).
SIGNAL_EXITED = signal.SIGUSR1
SIGNAL_RESTARTED = signal.SIGUSR2
#: Longest allowed ``--controller-restart``.
MAX_RESTARTS = 100
#: Output lines of an exited controller shown in the summary.
TAIL_LINES = 5


def catches_signal(pid: int, sig: int) -> bool:
    """True when process ``pid`` has a handler for ``sig`` (``SigCgt`` of /proc/PID/status):
    a signal sent before the sim node installed its handler would kill it."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    for line in text.splitlines():
        if line.startswith("SigCgt:"):
            return bool((int(line.split()[1], 16) >> (int(sig) - 1)) & 1)
    return False


def describe_exit(code: int) -> str:
    """``code 1`` or ``signal 9 (SIGKILL)`` of a ``Popen.returncode``."""
    if code < 0:
        try:
            return f"signal {-code} ({signal.Signals(-code).name})"
        except ValueError:
            return f"signal {-code}"
    return f"code {code}"


@dataclass
class ControllerExit:
    """One exit of the controller under test before the run's end."""

    attempt: int  # 0: the first process, n: the n-th restart
    code: int
    wall_s: float  # since the run's processes started
    log: str
    tail: str


@dataclass
class ControllerSupervisor:
    """Watch the controller process of a run (see the module docstring).

    Parameters
    ----------
    group : ProcessGroup
        The run's processes; a restart is started into it.
    controller : ManagedProcess
        The controller under test.
    sim : ManagedProcess
        The sim node, told of exits and restarts by signal once it catches them.
    restarts : int
        Restarts allowed (``--controller-restart``, 0..:data:`MAX_RESTARTS`).
    """

    group: ProcessGroup
    controller: ManagedProcess
    sim: ManagedProcess
    restarts: int = 0
    exits: list[ControllerExit] = field(default_factory=list)
    restarted: int = 0
    controller_name: str = ""
    _signals: list[int] = field(default_factory=list)
    _t0: float = field(default_factory=time.monotonic)
    _last_signal: float = 0.0
    _last_sig: int = 0

    def __post_init__(self) -> None:
        if not 0 <= int(self.restarts) <= MAX_RESTARTS:
            raise ValueError(
                f"--controller-restart: {self.restarts} is not allowed "
                f"(must be in 0..{MAX_RESTARTS})"
            )
        self.controller_name = self.controller.name

    def poll(self, restart: bool = True) -> None:
        """Record an exit of the controller, restart it when allowed, signal the sim node."""
        code = self.controller.poll()
        if code is not None:
            proc = self.controller
            self.exits.append(
                ControllerExit(
                    len(self.exits),
                    int(code),
                    time.monotonic() - self._t0,
                    str(proc.log_path),
                    proc.tail(TAIL_LINES),
                )  # fmt: skip
            )
            proc.close()
            self._signals.append(SIGNAL_EXITED)
            if restart and self.restarted < self.restarts:
                self.restarted += 1
                self.controller = ManagedProcess(
                    proc.spec, proc.cmd, self.group.env, self.group.log_dir, self.restarted
                )
                self.group.procs.append(self.controller)
                self._signals.append(SIGNAL_RESTARTED)
            else:
                self.controller = _Exited(proc)
        self._send()

    def finish(self) -> None:
        """After the sim node's last step: an exit since the last poll still counts."""
        self.poll(restart=False)

    def _send(self) -> None:
        """Send the queued signals once the sim node has its handlers; the same signal at
        most every 0.2 s (sent again before the first was handled, it would be lost)."""
        while self._signals and self.sim.poll() is None:
            sig = self._signals[0]
            if sig == self._last_sig and time.monotonic() - self._last_signal < 0.2:
                return
            if not catches_signal(self.sim.pid, sig):
                return
            self.sim.proc.send_signal(self._signals.pop(0))
            self._last_sig, self._last_signal = sig, time.monotonic()


class _Exited:
    """The controller once it has exited for good: polls as still running (nothing new)."""

    def __init__(self, proc: ManagedProcess) -> None:
        self.proc = proc

    def poll(self) -> None:
        return None


def _intervals(events, last_step: int) -> list[list[int]]:
    """Half-open fail-safe intervals ``[engaged, released)`` of ``/rig/failsafe`` events; one
    still open ends at ``last_step``."""
    out: list[list[int]] = []
    for ev in events:
        if ev.active and (not out or out[-1][1] is not None):
            out.append([int(ev.step), None])
        elif not ev.active and out and out[-1][1] is None:
            out[-1][1] = int(ev.step)
    if out and out[-1][1] is None:
        out[-1][1] = last_step
    return out


#: The topics :func:`read_outcome` reads.
OUTCOME_TOPICS = ("/vehicle/state", "/rig/status", "/rig/failsafe")


def read_outcome(bag_path: Path, bag=None) -> dict:
    """States recorded, fail-safe intervals and command counts of a rig bag (``bag``: the
    bag already read, with at least :data:`OUTCOME_TOPICS`)."""
    from suspension_sim.bag.reader import read_bag

    if bag is None:
        bag = read_bag(bag_path, topics=list(OUTCOME_TOPICS))
    states = bag.topics["/vehicle/state"].count if "/vehicle/state" in bag.topics else 0
    out = {"states_recorded": int(states)}
    statuses = bag.messages("/rig/status") if "/rig/status" in bag.topics else []
    last = statuses[-1] if statuses else None
    out["steps"] = int(last.step) if last is not None else max(states - 1, 0)
    events = bag.messages("/rig/failsafe") if "/rig/failsafe" in bag.topics else []
    out["failsafe_intervals"] = _intervals(events, out["steps"])
    for name in ("rejected", "late", "missed"):
        out[f"{name}_commands"] = int(getattr(last, f"{name}_commands", 0)) if last else 0
    out["watchdog_trips"] = int(getattr(last, "watchdog_trips", 0)) if last else 0
    return out


def run_outcome(
    bag_path: Path, supervisor: ControllerSupervisor | None, bag=None
) -> tuple[int, list[str]]:
    """The run's exit code (0, or :data:`EXIT_FINISHED_ON_FAILSAFE`) and its summary lines
    (none for a run without fault); writes ``<bag>.logs/faults.json``. ``bag``: as
    :func:`read_outcome`."""
    try:
        outcome = read_outcome(bag_path, bag)
    except (ValueError, OSError) as exc:
        outcome = {"bag_error": str(exc), "failsafe_intervals": []}
    exits = supervisor.exits if supervisor is not None else []
    outcome["controller_exits"] = [asdict(e) for e in exits]
    outcome["controller_restarts"] = supervisor.restarted if supervisor is not None else 0
    faulty = bool(outcome["failsafe_intervals"] or exits)
    outcome["exit_code"] = EXIT_FINISHED_ON_FAILSAFE if faulty else 0
    log_dir = bag_path.parent / (bag_path.name + ".logs")
    if log_dir.is_dir():
        (log_dir / "faults.json").write_text(json.dumps(outcome, indent=2))
    if not faulty:
        return 0, []
    return outcome["exit_code"], summary_lines(outcome, supervisor)


def summary_lines(outcome: dict, supervisor: ControllerSupervisor | None) -> list[str]:
    """``ridelab run: finished on the fail-safe ...``, then each controller exit with its last
    output lines."""
    steps = outcome.get("steps", 0)
    intervals = ", ".join(f"[{a}, {b})" for a, b in outcome["failsafe_intervals"][:10])
    more = len(outcome["failsafe_intervals"]) - 10
    intervals += f" and {more} more" if more > 0 else ""
    head = (
        f"ridelab run: finished on the fail-safe (exit {EXIT_FINISHED_ON_FAILSAFE}): "
        f"{outcome.get('states_recorded', 0)} of {steps + 1} states recorded; "
        f"fail-safe intervals (steps) {intervals or 'none'}; commands rejected "
        f"{outcome.get('rejected_commands', 0)}, late {outcome.get('late_commands', 0)}, "
        f"missing {outcome.get('missed_commands', 0)}"
    )
    lines = [head]
    if supervisor is None:
        return lines
    if not supervisor.exits:
        lines.append("ridelab run: the controller under test ran to the end")
    for e in supervisor.exits:
        again = "; restarted" if e.attempt < supervisor.restarted else ""
        lines.append(
            f"ridelab run: controller '{supervisor.controller_name}' exited with "
            f"{describe_exit(e.code)} {e.wall_s:.1f} s into the run{again}; "
            f"its last output lines ({e.log}):"
        )
        lines += ["    " + t for t in (e.tail.splitlines() or ["(no output)"])]
    if supervisor.restarts:
        lines.append(
            f"ridelab run: controller restarted {supervisor.restarted} of "
            f"{supervisor.restarts} times allowed"
        )
    return lines
