"""Open-loop time loops of the kernels: a given damper output per step (``simulate(commands=...)``).

The records follow the sampling convention of :mod:`suspension_sim.model.kernels` (state ``k``
with the command of step ``k - 1``); when a step holds the previous step's command, as in
every passive run, the record of its start state is its RK4 ``k1`` stage, so a passive run
costs no extra right-hand side per step.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.numpy_support import carray

from suspension_sim.model.kernel_params import P_NB, P_NC
from suspension_sim.model.kernels import (
    MODE_COEFFICIENT,
    MODE_FORCE,
    MODE_PASSIVE,
    _fill_aux,
    _fill_aux_inline,
    _last_state_road,
    _rhs,
    _rk4_full_inline,
    _rk4_half_inline,
    _rk4_quarter_inline,
    _state_ok_inline,
)


@intrinsic
def _stack_floats(typingctx, size):
    """Pointer to ``size`` float64 on the stack frame of the calling kernel (``size`` a literal).

    The storage is one ``alloca`` in the entry block (once per call of the kernel, not per
    loop iteration); its contents are undefined until written.
    """
    if not isinstance(size, types.IntegerLiteral):
        return None
    n = size.literal_value

    def codegen(context, builder, sig, args):
        return cgutils.alloca_once(builder, context.get_value_type(types.float64), size=n)

    return types.CPointer(types.float64)(size), codegen


@njit(cache=True, inline="always")
def _local(n):
    """Zeroed float64 work array of literal length ``n`` that lives on the kernel's stack.

    Unlike ``np.zeros`` (heap memory that may alias every other array argument) LLVM can
    keep such an array in registers when the code indexing it is inlined and its indices are
    compile-time constants: the state and stage vectors of an RK4 step then never make a
    round trip through memory. The arithmetic is unchanged (no fastmath), so results are
    bit-identical to heap work arrays.
    """
    a = carray(_stack_floats(n), (n,))
    for j in range(n):
        a[j] = 0.0
    return a


@njit(cache=True, inline="always")
def _same_command(m, modes, CC, CF, k, nc):
    """True when step ``k`` applies the command of step ``k - 1`` (the passive law before
    step 0); coefficients count in mode 1 only, forces in mode 2 only."""
    if m != (modes[k - 1] if k > 0 else MODE_PASSIVE):
        return False
    if m == MODE_COEFFICIENT:
        for i in range(nc):
            if CC[k, i] != CC[k - 1, i]:
                return False
    elif m == MODE_FORCE:
        for i in range(nc):
            if CF[k, i] != CF[k - 1, i]:
                return False
    return True


@njit(cache=True)
def _record_from_state(p, rec_x, k, RZ, RV, kr, st, mode, CC, CF, kc, xd, rec_acc, rec_aux):
    """Row ``k`` of the records from the recorded state ``rec_x[k]`` with the command
    ``(mode, CC[kc], CF[kc])`` and the road ``RZ[kr, st]``. Called, not inlined, from the
    time loops (only where the command changes), so their state stays in registers."""
    nc = int(p[P_NC])
    n = int(p[P_NB]) + nc
    x = rec_x[k]
    _rhs(p, nc, x, RZ, RV, kr, st, mode, CC, CF, kc, xd)
    _fill_aux(p, x, xd, RZ, RV, kr, st, mode, CC, CF, kc, rec_aux, k)
    for j in range(n):
        rec_acc[k, j] = xd[n + j]


def _records_convention(p, rec_x, n_steps, RZ, RV, modes, CC, CF, rec_acc, rec_aux):
    """Turn the ``k1``-stage records of a time loop into the sampling convention of
    :mod:`kernels`: rows whose step changed the command are measured again with the command
    of the step before (the passive law at state 0), and row ``n_steps`` (the last state,
    road: :func:`kernels._last_state_road`) is added. A passive run only compares modes.

    A pass after the loop rather than a branch inside it: the loop keeps its state in
    registers and shares the corner forces of its records with the ``k1`` stage.
    """
    xd = np.zeros(rec_x.shape[1])
    nc = CC.shape[1]
    prev = MODE_PASSIVE
    for k in range(n_steps):
        m = modes[k]
        if m == MODE_PASSIVE and prev == MODE_PASSIVE:  # passive over both steps
            continue
        prev = m
        if not _same_command(m, modes, CC, CF, k, nc):
            if k == 0:
                _record_from_state(p, rec_x, 0, RZ, RV, 0, 0, MODE_PASSIVE, CC, CF, 0, xd,
                                   rec_acc, rec_aux)  # fmt: skip
            else:
                _record_from_state(p, rec_x, k, RZ, RV, k, 0, modes[k - 1], CC, CF, k - 1, xd,
                                   rec_acc, rec_aux)  # fmt: skip
    kr, st = _last_state_road(RZ, n_steps)
    _record_from_state(p, rec_x, n_steps, RZ, RV, kr, st, modes[n_steps - 1], CC, CF,
                       n_steps - 1, xd, rec_acc, rec_aux)  # fmt: skip


_records_convention = njit(cache=True)(_records_convention)


# One time loop per model, each calling only its own RK4: a loop that references all three
# model steppers (even behind a constant branch) measured 3-4x slower per step. The work
# arrays are stack arrays (_local) and the step, the records and the divergence check
# are inlined, so LLVM keeps the state in registers and can share the corner forces of the
# records with the k1 stage: the quarter-car loop went from 77 to 42 ns per step
# (bit-identical records, tests/test_open_loop_identity.py; docs/models.md "Performance").


def _make_open_loop(nc, n2):
    """Open-loop time loop of the model with ``nc`` corners and state length ``n2``, both
    compile-time constants (closure integers: the same cache key in every process)."""

    def open_loop(p, x0, road_z, road_v, dt, n_steps, modes, cmd_c, cmd_f, rec_x, rec_acc, rec_aux):
        n = n2 // 2
        k1 = _local(n2)
        k2 = _local(n2)
        k3 = _local(n2)
        k4 = _local(n2)
        xt = _local(n2)
        x = _local(n2)
        xn = _local(n2)
        for j in range(n2):
            x[j] = x0[j]
            rec_x[0, j] = x[j]
        for k in range(n_steps):
            mode = modes[k]
            if nc == 1:
                _rk4_quarter_inline(
                    p, x, road_z, road_v, k, mode, cmd_c, cmd_f, k, dt, xn, k1, k2, k3, k4, xt
                )
            elif nc == 2:
                _rk4_half_inline(
                    p, x, road_z, road_v, k, mode, cmd_c, cmd_f, k, dt, xn, k1, k2, k3, k4, xt
                )
            else:
                _rk4_full_inline(
                    p, x, road_z, road_v, k, mode, cmd_c, cmd_f, k, dt, xn, k1, k2, k3, k4, xt
                )
            _fill_aux_inline(p, x, k1, road_z, road_v, k, 0, mode, cmd_c, cmd_f, k, rec_aux, k)
            for j in range(n):
                rec_acc[k, j] = k1[n + j]
            if not _state_ok_inline(p, xn):
                return k
            for j in range(n2):
                x[j] = xn[j]
                rec_x[k + 1, j] = xn[j]
        _records_convention(
            p, rec_x, n_steps, road_z, road_v, modes, cmd_c, cmd_f, rec_acc, rec_aux
        )
        return -1

    # one name per model, as kernel_batch.run_chunk: same-named closures compiled in
    # different processes can share a machine-code symbol once loaded from the cache
    open_loop.__name__ = open_loop.__qualname__ = f"open_loop_nc{nc}"
    return njit(cache=True)(open_loop)


_open_loop_quarter = _make_open_loop(1, 4)
_open_loop_half = _make_open_loop(2, 8)
_open_loop_full = _make_open_loop(4, 14)


@njit(cache=True)
def simulate_open_loop(
    p, x0, road_z, road_v, dt, n_steps, modes, cmd_c, cmd_f, rec_x, rec_acc, rec_aux
):
    """Run ``n_steps`` RK4 steps with a given command per step.

    Records follow the sampling convention of the module docstring: row ``k`` of
    ``rec_acc``/``rec_aux`` is state ``k`` with the command of step ``k - 1`` (passive at
    state 0).

    Parameters
    ----------
    road_z, road_v : float64[:, :, :]
        Road height and rate under each wheel at the three stage times of every step,
        shape (N + 1, 3, nc) (``simulate.road_inputs`` of ``N + 1`` steps; row ``N`` gives
        the road of the last state), or (N, 3, nc) (the last state then reads the end stage
        of step ``N - 1``).
    modes : int64[:]
        Damper mode per step, length N.
    cmd_c, cmd_f : float64[:, :]
        Damper output (coefficient, force) per step and corner, shape (N, nc).
    rec_x : float64[:, :]
        Output states 0 .. N, shape (N + 1, 2 n).
    rec_acc : float64[:, :]
        Output accelerations of states 0 .. N, shape (N + 1, n).
    rec_aux : float64[:, :, :]
        Output per-corner quantities of states 0 .. N, shape (N + 1, nc, N_AUX).

    Returns
    -------
    int
        -1 on success, else the step index at which the state diverged.
    """
    nc = int(p[P_NC])
    if nc == 1:
        return _open_loop_quarter(
            p, x0, road_z, road_v, dt, n_steps, modes, cmd_c, cmd_f, rec_x, rec_acc, rec_aux
        )
    if nc == 2:
        return _open_loop_half(
            p, x0, road_z, road_v, dt, n_steps, modes, cmd_c, cmd_f, rec_x, rec_acc, rec_aux
        )
    return _open_loop_full(
        p, x0, road_z, road_v, dt, n_steps, modes, cmd_c, cmd_f, rec_x, rec_acc, rec_aux
    )
