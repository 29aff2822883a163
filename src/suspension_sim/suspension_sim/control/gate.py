"""The damper command gate: what stands between a controller's command and the damper.

One implementation, used by the sim node (lockstep and realtime), the offline closed loop
with faults (:mod:`suspension_sim.control.fault_loop`) and the latency study. Per command it does,
in this order (docs/hil.md):

1. **drop** — a seeded draw loses it (:class:`suspension_sim.control.faults.FaultSchedule`,
   the same draws as the realtime
   ``fault_injector`` relay); the damper holds its last command;
2. **latency** — in lockstep the command answering state ``k`` is due at step ``k + d``,
   ``d = ceil(latency / dt)`` whole steps (before step ``d`` the damper holds its passive
   law);
3. **validation** — mode among the accepted ones, coefficients finite, in ``[0, c_max]``,
   forces finite (:func:`validate_code`); a rejected command puts the damper on the
   fail-safe;
4. **watchdog** — a command that never came (lockstep: not within ``command_timeout_s`` wall
   time), or no valid command for ``watchdog_timeout_s`` (lockstep: simulated time;
   realtime: wall time), puts the damper on the fail-safe: ``failsafe_coef_nspm``, or the
   passive law when it is negative;
5. **hand-off** — the held command ``(mode, coef, force)`` goes to
   :meth:`suspension_sim.model.sim_core.SimCore.step`, whose compiled step runs the damper actuator
   (:func:`suspension_sim.model.actuator.apply_actuator`) before the RK4 step; the compiled loop of
   the latency study calls :func:`apply_actuator` itself (:func:`gated_actuator`).

The per-step part is compiled (numba) on a few named arrays: ``cfg`` (:data:`CF_*`), the gate
state ``gs`` (:data:`G_*`: held mode, fail-safe flag, counts), ``held`` (shape (2, nc): held
coefficients, N s/m, and forces, N) and the delay line ``line`` (shape (d + 1, 3 + 2 nc):
due step, status :data:`L_*`, mode, coefficients, forces). :class:`CommandGate` wraps them
for Python callers and keeps what the record needs: the reason of the fail-safe, the
fail-safe intervals, the steps of the watchdog trips and the counts of rejected, missing,
late and dropped commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from suspension_sim.control.faults import FaultSchedule
from suspension_sim.control.modes import COMMAND_MODES, parse_accepted_modes  # noqa: F401
from suspension_sim.model.actuator import apply_actuator

# validation results (validate_code)
V_OK = 0
V_BAD_MODE = 1
V_COEF_NOT_FINITE = 2
V_COEF_NEGATIVE = 3
V_COEF_ABOVE_MAX = 4
V_FORCE_NOT_FINITE = 5

# slots of the configuration array cfg
CF_FAILSAFE_COEF = 0  # N s/m, < 0: the passive law
CF_DELAY_STEPS = 1
CF_WATCHDOG_STEPS = 2  # lockstep simulated-time watchdog, steps (0: off)
CF_ACCEPTED = 3  # bit m set: mode m accepted
CF_SIZE = 4

# slots of the gate state gs
G_MODE = 0  # held mode
G_FAILSAFE = 1  # 1 while on the fail-safe
G_LAST_VALID = 2  # step of the last valid command applied
G_REJECTED = 3
G_MISSING = 4
G_DROPPED = 5
G_LATE = 6
G_TRIPS = 7  # watchdog trips (missing command or no valid command for the timeout)
G_CODE = 8  # validation result of the last rejected command
G_CORNER = 9  # its corner
G_SIZE = 10

# status of a delay-line entry
L_EMPTY = 0
L_COMMAND = 1
L_MISSING = 2
L_DROPPED = 3

# events of one gate call
EV_NONE = 0
EV_APPLIED = 1
EV_RECOVERED = 2  # applied, and the fail-safe released
EV_REJECTED = 3
EV_MISSING = 4
EV_WATCHDOG = 5


def accepted_mask(accepted: frozenset) -> int:
    """Bit mask of accepted modes (bit ``m`` for mode ``m``), the compiled gate's form."""
    return sum(1 << int(m) for m in accepted if 0 <= int(m) < 62)


@njit(cache=True)
def validate_code(mode, coef, force, c_max, accepted):
    """``(V_* code, corner)`` of a damper command; ``(V_OK, -1)`` when the rig accepts it.

    Parameters
    ----------
    mode : int
        ``DamperCommand.mode``.
    coef, force : float64[:]
        Commanded coefficients (N s/m) and forces (N), at least one per corner.
    c_max : float64[:]
        Largest coefficient of each corner, N s/m; only these corners are looked at.
    accepted : int
        Accepted modes as a bit mask (:func:`accepted_mask`).
    """
    if mode < 0 or mode > 61 or (accepted >> mode) & 1 == 0:
        return V_BAD_MODE, -1
    if mode == 1:
        for i in range(c_max.shape[0]):
            c = coef[i]
            if not math.isfinite(c):
                return V_COEF_NOT_FINITE, i
            if c < 0.0:
                return V_COEF_NEGATIVE, i
            if c > c_max[i] * (1.0 + 1e-12):
                return V_COEF_ABOVE_MAX, i
    if mode == 2:
        for i in range(c_max.shape[0]):
            if not math.isfinite(force[i]):
                return V_FORCE_NOT_FINITE, i
    return V_OK, -1


def rejection_reason(code: int, corner: int, mode: int, coef, force, c_max, accepted) -> str:
    """The one-line reason of a :func:`validate_code` result (``""`` for ``V_OK``)."""
    if code == V_BAD_MODE:
        names = {v: k for k, v in COMMAND_MODES.items()}
        return (
            f"mode {mode} ({names.get(mode, 'unknown')}) is not accepted by the rig "
            f"(accepted: {', '.join(names[m] for m in sorted(accepted))})"
        )
    i = corner
    if code == V_COEF_NOT_FINITE:
        return f"corner {i}: coefficient {float(coef[i])} is not finite"
    if code == V_COEF_NEGATIVE:
        return f"corner {i}: coefficient {float(coef[i]):g} N s/m is negative"
    if code == V_COEF_ABOVE_MAX:
        return (
            f"corner {i}: coefficient {float(coef[i]):g} N s/m is above c_max {float(c_max[i]):g}"
        )
    if code == V_FORCE_NOT_FINITE:
        return f"corner {i}: force {float(force[i])} is not finite"
    return ""


def validate_command(mode: int, coef, force, c_max_nspm, accepted: frozenset) -> str:
    """Why a damper command is rejected, or ``""`` when the rig accepts it.

    A command is rejected when its mode is not one the rig accepts, or (coefficient mode) a
    coefficient is NaN, infinite, negative or above the corner's ``c_max``, or (force mode) a
    force is not finite. Only the first ``len(c_max_nspm)`` corners are looked at.

    Parameters
    ----------
    mode : int
    coef, force : sequence of float
        Coefficients (N s/m) and forces (N), at least one per corner (arrays or tuples).
    c_max_nspm : sequence of float
        Largest coefficient of each corner, N s/m.
    accepted : frozenset of int
        Accepted modes (:func:`parse_accepted_modes`).
    """
    c_max = np.asarray(c_max_nspm, dtype=np.float64)
    c = np.asarray(coef, dtype=np.float64)
    f = np.asarray(force, dtype=np.float64)
    code, corner = validate_code(int(mode), c, f, c_max, accepted_mask(accepted))
    return rejection_reason(code, corner, int(mode), c, f, c_max, accepted)


@njit(cache=True)
def gate_failsafe(cfg, gs, held, watchdog):
    """Put the held command on the fail-safe; a ``watchdog`` cause that engages it counts
    as a trip."""
    c = cfg[CF_FAILSAFE_COEF]
    if c < 0.0:
        gs[G_MODE] = 0
    else:
        gs[G_MODE] = 1
        for i in range(held.shape[1]):
            held[0, i] = c
    if watchdog and gs[G_FAILSAFE] == 0.0:
        gs[G_TRIPS] += 1
    gs[G_FAILSAFE] = 1.0


@njit(cache=True)
def gate_apply(cfg, gs, held, c_max, k, mode, coef, force):
    """Validate a command at step ``k`` and hold it (``EV_APPLIED``/``EV_RECOVERED``), or
    count it, record why (``gs[G_CODE]``, ``gs[G_CORNER]``) and go to the fail-safe
    (``EV_REJECTED``)."""
    code, corner = validate_code(mode, coef, force, c_max, int(cfg[CF_ACCEPTED]))
    if code != V_OK:
        gs[G_REJECTED] += 1
        gs[G_CODE] = code
        gs[G_CORNER] = corner
        gate_failsafe(cfg, gs, held, False)
        return EV_REJECTED
    gs[G_MODE] = mode
    for i in range(held.shape[1]):
        held[0, i] = coef[i]
        held[1, i] = force[i]
    gs[G_LAST_VALID] = k
    if gs[G_FAILSAFE] != 0.0:
        gs[G_FAILSAFE] = 0.0
        return EV_RECOVERED
    return EV_APPLIED


@njit(cache=True)
def gate_offer(cfg, gs, line, k, status, mode, coef, force):
    """Lockstep: put what control step ``k`` brought (``L_COMMAND``, ``L_MISSING`` or
    ``L_DROPPED``) on the delay line, due at step ``k + d``; counts missing and dropped."""
    due = k + int(cfg[CF_DELAY_STEPS])
    row = due % line.shape[0]
    nc = held_corners(line)
    line[row, 0] = due
    line[row, 1] = status
    line[row, 2] = mode
    for i in range(nc):
        line[row, 3 + i] = coef[i]
        line[row, 3 + nc + i] = force[i]
    if status == L_MISSING:
        gs[G_MISSING] += 1
    elif status == L_DROPPED:
        gs[G_DROPPED] += 1


@njit(cache=True, inline="always")
def held_corners(line):
    return (line.shape[1] - 3) // 2


@njit(cache=True)
def gate_lockstep(cfg, gs, line, held, c_max, k, status, mode, coef, force):
    """Lockstep, step ``k``: offer what the step brought (``status`` ``L_COMMAND``,
    ``L_MISSING``, ``L_DROPPED``, or ``L_EMPTY`` at a step without control; :func:`gate_offer`),
    apply what is due now, then the simulated-time watchdog. One compiled call per step.

    Returns the ``EV_*`` event; afterwards ``gs[G_MODE]`` and ``held`` are the command held
    over step ``k``.
    """
    if status != L_EMPTY:
        gate_offer(cfg, gs, line, k, status, mode, coef, force)
    row = k % line.shape[0]
    nc = held.shape[1]
    ev = EV_NONE
    if line[row, 1] != L_EMPTY and int(line[row, 0]) == k:
        status = int(line[row, 1])
        line[row, 1] = L_EMPTY
        if status == L_MISSING:
            gate_failsafe(cfg, gs, held, True)
            ev = EV_MISSING
        elif status == L_COMMAND:
            ev = gate_apply(
                cfg, gs, held, c_max, k, int(line[row, 2]), line[row, 3 : 3 + nc],
                line[row, 3 + nc : 3 + 2 * nc],
            )  # fmt: skip
    wd = cfg[CF_WATCHDOG_STEPS]
    if wd > 0 and gs[G_FAILSAFE] == 0.0 and k - gs[G_LAST_VALID] >= wd:
        gate_failsafe(cfg, gs, held, True)
        ev = EV_WATCHDOG
    return ev


@njit(cache=True)
def gated_actuator(p, cfg, gs, line, held, c_max, k, mode, coef, force, act, dt, out_c, out_f):
    """One lockstep step of a compiled loop whose law answers every state: offer the law's
    command of state ``k`` (``mode``, ``coef``, ``force``), :func:`gate_lockstep`, then the
    damper actuator (:func:`actuator.apply_actuator`) into ``out_c``, ``out_f``.

    Returns the held mode (the mode of the step's damper output).
    """
    gate_lockstep(cfg, gs, line, held, c_max, k, L_COMMAND, mode, coef, force)
    m = int(gs[G_MODE])
    apply_actuator(p, held.shape[1], m, held[0], held[1], act, dt, out_c, out_f)
    return m


def new_gate_arrays(n_corners: int, delay_steps: int, last_valid_k: int = 0):
    """``(gs, line, held)`` of a gate with nothing applied yet: passive, not on fail-safe."""
    gs = np.zeros(G_SIZE)
    gs[G_LAST_VALID] = last_valid_k
    line = np.zeros((delay_steps + 1, 3 + 2 * n_corners))
    held = np.zeros((2, n_corners))
    return gs, line, held


def delay_steps_of(latency_s: float, dt_s: float) -> int:
    """Whole steps a lockstep command waits: ``ceil(latency / dt)`` (a latency a float's
    rounding above a whole number of steps is that number)."""
    return int(math.ceil(latency_s / dt_s - 1e-9))


def nan_burst_steps(start_s: float, length_s: float, dt_s: float) -> tuple[int, int]:
    """States ``[first, end)`` of a NaN burst from ``start_s`` for ``length_s`` (simulated
    time; ``(0, 0)`` when ``length_s`` is 0): ``first = round(start / dt)``, then
    ``ceil(length / dt)`` states."""
    if length_s <= 0:
        return (0, 0)
    first = int(round(start_s / dt_s))
    return first, first + delay_steps_of(length_s, dt_s)


def _check_range(name: str, value, lo: float, hi: float, unit: str = "") -> float:
    v = float(value)
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{name}: {value!r} is not allowed (must be in [{lo:g}, {hi:g}]{unit})")
    return v


@dataclass(frozen=True)
class GateConfig:
    """What the gate is told once (docs/hil.md).

    Attributes
    ----------
    dt_s : float
        Integration step, s.
    c_max_nspm : tuple of float
        Largest coefficient of each corner, N s/m.
    accepted : frozenset of int
        Accepted command modes (:func:`parse_accepted_modes`).
    failsafe_coef_nspm : float
        Fail-safe coefficient, N s/m (>= 0), or -1: the passive law.
    watchdog_timeout_s : float
        Time without a valid command before the fail-safe, s (lockstep: simulated time,
        0: off; realtime: wall time, 0: 20 dt).
    command_timeout_s : float
        Lockstep: wall time a control step waits for its answer before it counts as missing.
    latency_s : float
        Lockstep: command latency, s (whole steps, rounded up).
    drop_probability : float
        Probability that a command is lost.
    fault_seed : int
        Seed of the loss draws.
    realtime : bool
        Wall-time watchdog (realtime mode) instead of the lockstep one.
    nan_burst_start_s, nan_burst_s : float
        NaN burst fault: every command answering a state from ``nan_burst_start_s`` (simulated
        time, s) for ``nan_burst_s`` (s; 0: none) is replaced by a coefficient command whose
        every coefficient is NaN, which the validation rejects.
    """

    dt_s: float
    c_max_nspm: tuple
    accepted: frozenset = frozenset(COMMAND_MODES.values())
    failsafe_coef_nspm: float = -1.0
    watchdog_timeout_s: float = 0.0
    command_timeout_s: float = 1.0
    latency_s: float = 0.0
    drop_probability: float = 0.0
    fault_seed: int = 0
    realtime: bool = False
    nan_burst_start_s: float = 0.0
    nan_burst_s: float = 0.0

    def __post_init__(self) -> None:
        _check_range("dt_s", self.dt_s, 1e-9, 1.0, " s")
        fs = float(self.failsafe_coef_nspm)
        if not (math.isfinite(fs) and (fs >= 0.0 or fs == -1.0)):
            raise ValueError(
                f"failsafe_coef_nspm: {self.failsafe_coef_nspm!r} is not allowed "
                "(must be >= 0 N s/m, or -1 for the passive law)"
            )
        _check_range("watchdog_timeout_s", self.watchdog_timeout_s, 0.0, 3600.0, " s")
        _check_range("command_timeout_s", self.command_timeout_s, 0.0, 3600.0, " s")
        _check_range("latency_s", self.latency_s, 0.0, 10.0, " s")
        _check_range("drop_probability", self.drop_probability, 0.0, 1.0)
        _check_range("nan_burst_start_s", self.nan_burst_start_s, 0.0, 1e6, " s")
        _check_range("nan_burst_s", self.nan_burst_s, 0.0, 3600.0, " s")
        if not self.accepted:
            raise ValueError("accepted: empty (name at least one of passive,coefficient,force)")

    @property
    def delay_steps(self) -> int:
        """Lockstep latency in whole steps."""
        return delay_steps_of(self.latency_s, self.dt_s)

    @property
    def nan_burst_steps(self) -> tuple[int, int]:
        """States ``[first, end)`` whose answers the NaN burst replaces ((0, 0): none)."""
        return nan_burst_steps(self.nan_burst_start_s, self.nan_burst_s, self.dt_s)

    @property
    def watchdog_s(self) -> float:
        """The watchdog timeout in effect, s (realtime default 20 dt; lockstep 0: off)."""
        if self.watchdog_timeout_s > 0:
            return float(self.watchdog_timeout_s)
        return 20.0 * self.dt_s if self.realtime else 0.0

    def cfg_array(self) -> np.ndarray:
        """The ``cfg`` array of the compiled gate functions."""
        cfg = np.zeros(CF_SIZE)
        cfg[CF_FAILSAFE_COEF] = self.failsafe_coef_nspm
        cfg[CF_DELAY_STEPS] = self.delay_steps
        wd = self.watchdog_timeout_s
        cfg[CF_WATCHDOG_STEPS] = 0 if self.realtime or wd <= 0 else delay_steps_of(wd, self.dt_s)
        cfg[CF_ACCEPTED] = accepted_mask(self.accepted)
        return cfg


#: The cause of a fail-safe by gate event (:attr:`CommandGate.cause`).
CAUSES = {EV_MISSING: "missing", EV_WATCHDOG: "watchdog", EV_REJECTED: "rejected"}


def _count(slot: int, doc: str) -> property:
    return property(lambda self: int(self.gs[slot]), doc=doc)


class CommandGate:
    """The gate of one run, for Python callers (the sim node, the offline fault loop).

    Lockstep, per step ``k``: :meth:`offer` at a control step (the command answering state
    ``k``, or None when none came), then :meth:`step`; realtime: :meth:`apply_now` for each
    command and :meth:`check_wall` once per period. The command to hold over the step is then
    :attr:`mode`, :attr:`coef` (N s/m) and :attr:`force` (N).

    Parameters
    ----------
    config : GateConfig
    on_change : callable, optional
        ``on_change(k)`` whenever the fail-safe engages, is released, or changes its reason
        (the sim node publishes ``/diagnostics`` then).
    """

    def __init__(self, config: GateConfig, on_change=None) -> None:
        self.config = config
        self.on_change = on_change or (lambda k: None)
        nc = len(config.c_max_nspm)
        self.n_corners = nc
        self.c_max = np.array(config.c_max_nspm, dtype=np.float64)
        self.cfg = config.cfg_array()
        d = config.delay_steps
        # the passive start before the first delayed command is no fault
        self.gs, self.line, self.held = new_gate_arrays(nc, d, last_valid_k=d)
        self.schedule = FaultSchedule(0.0, 0.0, config.drop_probability, config.fault_seed)
        self._nan_burst = config.nan_burst_steps
        self._c = np.zeros(nc)
        self._f = np.zeros(nc)
        self._offered = (L_EMPTY, 0)  # (status, mode) offered at step _offered_k
        self._offered_k = -1
        self.reason = ""  # why the fail-safe is on ("" while commands are valid)
        #: What put the damper on the fail-safe: one of :data:`CAUSES`' values, "" while off.
        self.cause = ""
        self._cause_key = (EV_NONE, 0)
        self._missing_note = ""
        self.last_rejection = ""
        self.trip_steps: list[int] = []
        #: ``[first step, step released or None]`` of every fail-safe interval.
        self.failsafe_intervals: list[list] = []
        self.last_valid_wall_s = 0.0

    # -- the held command --------------------------------------------------------------
    @property
    def mode(self) -> int:
        return int(self.gs[G_MODE])

    @property
    def coef(self) -> np.ndarray:
        return self.held[0]

    @property
    def force(self) -> np.ndarray:
        return self.held[1]

    @property
    def failsafe(self) -> bool:
        return bool(self.gs[G_FAILSAFE])

    # -- counts (of the gate state array) --------------------------------------------
    rejected = _count(G_REJECTED, "Commands rejected by the validation.")
    missing = _count(
        G_MISSING,
        "Control steps without an answer in time (lockstep); steps taken on the "
        "watchdog's fail-safe (realtime).",
    )
    dropped = _count(G_DROPPED, "Commands lost by the seeded draw.")
    late = _count(G_LATE, "Answers to another state than the one awaited.")
    watchdog_trips = _count(G_TRIPS, "Transitions to the fail-safe by a watchdog.")
    #: The command counts of :meth:`summary` (``<name>_commands``), in its order.
    COMMAND_COUNTS = ("rejected", "missing", "late", "dropped")

    def count_late(self) -> None:
        """Count a command that answered another state than the one awaited (late, or a
        step that was not published yet)."""
        self.gs[G_LATE] += 1

    def failsafe_steps(self, k: int) -> int:
        """Steps taken on the fail-safe before step ``k`` (an open interval counts to ``k``)."""
        return sum((k if end is None else end) - start for start, end in self.failsafe_intervals)

    def summary(self) -> dict:
        """Counts and fail-safe intervals of the run so far (JSON-able)."""
        counts = {f"{name}_commands": getattr(self, name) for name in self.COMMAND_COUNTS}
        return counts | {
            "watchdog_trips": self.watchdog_trips,
            "failsafe_active": self.failsafe,
            "failsafe_intervals": [list(iv) for iv in self.failsafe_intervals],
        }

    def warm_up(self) -> None:
        """Run every compiled gate function once on a spare gate, so that numba loads them
        from its cache before step 0 (the first step would otherwise wait for it)."""
        spare = CommandGate(self.config)
        nc = self.n_corners
        cmd = (0, 1, (0.0,) * nc, (0.0,) * nc)
        spare.offer(0, cmd)
        spare.step(0)
        spare.apply_now(1, cmd, 0.0)
        spare.check_wall(2, math.inf)

    # -- lockstep ----------------------------------------------------------------------
    def offer(self, k: int, cmd, missing_note: str = "") -> None:
        """What control step ``k`` brought: ``(state_step, mode, coef, force)`` or None
        (no answer within ``command_timeout_s``), taken by the :meth:`step` of the same ``k``.
        A command goes through the seeded loss draw first. ``missing_note`` says how long
        the step waited for a missing one (default: ``within command_timeout_s``)."""
        self._offered_k = k
        if cmd is None:
            self._offered = (L_MISSING, 0)
            self._missing_note = missing_note
            return
        status = L_COMMAND
        if self.config.drop_probability > 0.0 and self.schedule.draw() is None:
            status = L_DROPPED
        _, mode, coef, force = self._burst(k, cmd)
        self._c[:] = coef[: self.n_corners]
        self._f[:] = force[: self.n_corners]
        self._offered = (status, int(mode))

    def step(self, k: int) -> int:
        """Lockstep step ``k``: apply what is due, run the simulated-time watchdog; returns
        the ``EV_*`` event."""
        status, mode = self._offered if self._offered_k == k else (L_EMPTY, 0)
        self._offered_k = -1
        was = self.gs[G_FAILSAFE] != 0.0
        ev = gate_lockstep(
            self.cfg, self.gs, self.line, self.held, self.c_max, k, status, mode, self._c, self._f
        )
        if ev == EV_NONE or ev == EV_APPLIED:
            return ev
        d = self.config.delay_steps
        if ev == EV_MISSING:
            note = self._missing_note or (
                f"within command_timeout_s = {self.config.command_timeout_s:g} s (wall time)"
            )
            reason = f"watchdog: no command answering state {k - d} {note}"
        elif ev == EV_WATCHDOG:
            quiet = (k - int(self.gs[G_LAST_VALID])) * self.config.dt_s
            reason = (
                f"watchdog: no valid command for {quiet:g} s simulated "
                f"(watchdog_timeout_s = {self.config.watchdog_timeout_s:g} s)"
            )
        elif ev == EV_REJECTED:
            reason = self._rejected_reason(k - d, self.line[k % self.line.shape[0]])
        else:  # EV_RECOVERED: no reason, and the last rejection stays what it was
            reason = ""
        self._after(ev, k, reason, was)
        return ev

    # -- realtime ----------------------------------------------------------------------
    def apply_now(self, k: int, cmd, now_s: float) -> int:
        """Realtime: validate ``(state_step, mode, coef, force)`` and hold it from step
        ``k``; ``now_s`` is the wall time (s) the watchdog counts from."""
        step, mode, coef, force = self._burst(cmd[0], cmd)
        self._c[:] = coef[: self.n_corners]
        self._f[:] = force[: self.n_corners]
        was = self.failsafe
        ev = gate_apply(self.cfg, self.gs, self.held, self.c_max, k, int(mode), self._c, self._f)
        if ev != EV_REJECTED:
            self.last_valid_wall_s = now_s
        row = np.concatenate(([0.0, 0.0, mode], self._c, self._f))
        reason = self._rejected_reason(step, row) if ev == EV_REJECTED else ""
        self._after(ev, k, reason, was)
        return ev

    def check_wall(self, k: int, now_s: float) -> bool:
        """Realtime watchdog at step ``k``: fail-safe after ``watchdog_s`` of wall time
        without a valid command; True when it fired now."""
        quiet = now_s - self.last_valid_wall_s
        wd = self.config.watchdog_s
        if self.failsafe or quiet <= wd:
            if self.cause == "watchdog":
                self.gs[G_MISSING] += 1  # another period on the watchdog's fail-safe
            return False
        self.gs[G_MISSING] += 1
        gate_failsafe(self.cfg, self.gs, self.held, True)
        reason = (
            f"watchdog: no valid command for {quiet * 1e3:.1f} ms wall time "
            f"(watchdog_timeout_s = {wd:g} s)"
        )
        self._after(EV_WATCHDOG, k, reason, False)
        return True

    def _in_burst(self, state_step: int) -> bool:
        first, end = self._nan_burst
        return first <= state_step < end

    def _burst(self, state_step: int, cmd):
        """``cmd``, or in the NaN burst the same answer with NaN coefficients and forces in
        coefficient mode (which the validation rejects whatever the controller's mode)."""
        if not self._in_burst(state_step):
            return cmd
        nan = (math.nan,) * self.n_corners
        return (cmd[0], COMMAND_MODES["coefficient"], nan, nan)

    # -- record ------------------------------------------------------------------------
    def _rejected_reason(self, state_step: int, row: np.ndarray) -> str:
        nc = self.n_corners
        why = rejection_reason(
            int(self.gs[G_CODE]), int(self.gs[G_CORNER]), int(row[2]), row[3 : 3 + nc],
            row[3 + nc : 3 + 2 * nc], self.c_max, self.config.accepted,
        )  # fmt: skip
        burst = " (the rig's NaN burst fault)" if self._in_burst(state_step) else ""
        self.last_rejection = f"command for state {state_step} rejected: {why}{burst}"
        return self.last_rejection

    def _after(self, ev: int, k: int, reason: str, was: bool) -> None:
        """Record an event; ``on_change`` only when the fail-safe engages, is released or
        changes its cause (a reason naming each rejected state is no change: a controller
        rejected at every step would otherwise be reported at every step)."""
        if ev == EV_NONE or ev == EV_APPLIED:
            return
        if ev == EV_RECOVERED:
            self.failsafe_intervals[-1][1] = k
            self.reason = ""
            self.cause, self._cause_key = "", (EV_NONE, 0)
            self.on_change(k)
            return
        self.reason = reason
        if not was:
            self.failsafe_intervals.append([k, None])
            if ev != EV_REJECTED:
                self.trip_steps.append(k)
        # a rejection of another kind (NaN, then above c_max) is a change of cause
        key = (ev, int(self.gs[G_CODE]) if ev == EV_REJECTED else 0)
        if not was or key != self._cause_key:
            self.cause, self._cause_key = CAUSES[ev], key
            self.on_change(k)
