"""Batch kernel: many designs over many road samples in parallel (for the optimiser).

Runs are (design, road) pairs. Designs are rows of a packed parameter array
(:func:`kernel_params.pack_vehicles`, one row per design, all the same model and
geometry); road samples are precomputed road inputs of shape
``(n_roads, N, 3, nc)`` (:func:`simulate.road_inputs_from_heights`, one per road).

Layout: the designs are cut into chunks of ``W`` lanes; each (road, chunk) is one
``prange`` task that keeps its states in structure-of-arrays form ``X[state, lane]``
(its intermediate forces in one work array ``Wk[row, lane]``, rows ``R_*``) and
evaluates every element law for all lanes in branch-free inner loops over the lanes
(``max`` selects), so LLVM vectorises across runs. The element laws and the RK4 scheme
are the same as :mod:`suspension_sim.model.kernels` (tested to agree to 1e-9).

Per run the kernel accumulates, from step ``k_start`` on (columns ``S_*``):
sums of squared heave, pitch and roll acceleration, and per corner the sum of
squared travel, the largest |travel|, the sum of squared dynamic tyre force, the
number of steps without contact and the largest |damper force| (the passive
damper law at the state of each step, as ``kernels.A_DAMPER_FORCE`` of the scalar
simulator; Eltaeb and Esmaio's "maximum damper force" constraint). :class:`BatchResult`
turns them into RMS values, the dynamic load coefficient (Opel Astra paper, eq. 3),
wheel-hop shares and peaks with the formulas of :mod:`suspension_sim.metrics`.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit, prange

from suspension_sim.metrics.vehicle_metrics import dlc_from_rms, rms_from_sum_of_squares
from suspension_sim.model import elements as _elements  # noqa: E402
from suspension_sim.model import kernel_params as _kp  # noqa: E402
from suspension_sim.model import kernels as _kernels  # noqa: E402
from suspension_sim.model.elements import (
    damper_base,
    damper_force_limit,
    damper_term,
    skyhook_force,
    spring_base,
    spring_term,
    tyre_contact_force,
)
from suspension_sim.model.kernel_params import (
    C_B,
    C_CSKY,
    C_DELAY,
    C_DN,
    C_FMAX,
    C_FT,
    C_SN,
    C_TRACK,
    C_X,
    C_Y,
    CB,
    P_CORNER,
    P_NC,
)
from suspension_sim.model.kernels import MAX_DISPLACEMENT, MAX_RATE


def _source_crc(files) -> int:
    crc = 0
    for f in files:
        crc = zlib.crc32(Path(f).read_bytes(), crc)
    return crc


#: CRC-32 of the sources whose constants the batch kernels compile in (the parameter block
#: layout of kernel_params.py, the bounds of kernels.py). numba 0.68 keys its on-disk cache
#: by the *content* of the defining file only (a SHA-256 of it), so a changed block layout
#: would run stale machine code. Every cached kernel below holds this CRC as a closure
#: cell, which numba hashes into the cache key: a change of either file recompiles them.
_DEPS_CRC = _source_crc([_kp.__file__, _kernels.__file__, _elements.__file__])

S_HEAVE_ACC2 = 0
S_PITCH_ACC2 = 1
S_ROLL_ACC2 = 2
S_CORNER = 3  # + N_CORNER_STATS * corner + one of the following
SC_TRAVEL2 = 0
SC_MAX_TRAVEL = 1
SC_DYN_TYRE2 = 2
SC_AIR_STEPS = 3
SC_MAX_DAMPER = 4
N_CORNER_STATS = 5
N_STATS = S_CORNER + N_CORNER_STATS * 4

# Rows of a chunk's work array ``Wk[row, lane]``.
R_S = 0  # travel of the corner being evaluated, m
R_SD = 1  # its travel rate, m/s
R_FS = 2  # its spring force (base term, then the breakpoint terms), N
R_FD = 3  # its passive damper force, N
R_Q = 4  # + degree of freedom: generalized forces
R_CORNER = R_Q + _kp.N_DOF_MAX  # + N_CORNER_ROWS * corner + one of the following
RC_TRAVEL = 0  # travel, m
RC_DYN_TYRE = 1  # dynamic tyre force, N
RC_DAMPER = 2  # damper force on the body, N
N_CORNER_ROWS = 3
N_WORK_ROWS = R_CORNER + N_CORNER_ROWS * 4


@njit(cache=True, inline="always")
def _body_point(Pc, X, o, j, nb, n):
    """Displacement and rate of the body above the corner at offset ``o`` in lane ``j``
    (``z_b = heave - X pitch + Y roll``, as ``kernels.rhs_*``)."""
    zb = X[0, j]
    vb = X[n, j]
    if nb >= 2:
        zb -= Pc[o + C_X, j] * X[1, j]
        vb -= Pc[o + C_X, j] * X[n + 1, j]
    if nb >= 3:
        zb += Pc[o + C_Y, j] * X[2, j]
        vb += Pc[o + C_Y, j] * X[n + 2, j]
    return zb, vb


@njit(cache=True, inline="always")
def _add_body_force(Pc, Wk, o, j, f, nb):
    """Generalized forces on heave, pitch and roll of a force ``f`` on the body above the
    corner at offset ``o`` (positive up)."""
    Wk[R_Q, j] += f
    if nb >= 2:
        Wk[R_Q + 1, j] -= Pc[o + C_X, j] * f
    if nb >= 3:
        Wk[R_Q + 2, j] += Pc[o + C_Y, j] * f


@njit(cache=True, inline="always")
def _corner_lanes(Pc, X, Wk, o, i, rz, rv, ns, nd, limited, dims):
    """Element forces of corner ``i`` (offset ``o``) in every lane, into ``Wk``.

    Every loop over the lanes calls one element function per lane; the breakpoint sums run
    over the largest breakpoint count of the chunk (``ns`` spring, ``nd`` damper; padded
    breakpoints add exactly zero), so each innermost loop is a branch-free loop over the
    lanes that LLVM vectorises. The forces go through ``Wk`` between the loops.
    """
    W, nb, n = dims
    for j in range(W):
        zb, vb = _body_point(Pc, X, o, j, nb, n)
        s = zb - X[nb + i, j]
        sd = vb - X[n + nb + i, j]
        Wk[R_S, j] = s
        Wk[R_SD, j] = sd
        Wk[R_FS, j] = spring_base(Pc, o, s, j)
        Wk[R_FD, j] = damper_base(Pc, o, sd, j)
    for b in range(ns):
        for j in range(W):
            Wk[R_FS, j] += spring_term(Pc, o, b, Wk[R_S, j], j)
    for b in range(nd):
        for j in range(W):
            Wk[R_FD, j] += damper_term(Pc, o, b, Wk[R_SD, j], j)
    c = R_CORNER + N_CORNER_ROWS * i
    for j in range(W):
        ft = tyre_contact_force(Pc, o, rz, rv, X[nb + i, j], X[n + nb + i, j], j)
        fd = -Wk[R_FD, j]
        if limited:  # unswitched: no cost when no chunk lane has a force limit
            fd = damper_force_limit(Pc, o, fd, j)
        f = Wk[R_FS, j] + fd
        Wk[c + RC_TRAVEL, j] = Wk[R_S, j]
        Wk[c + RC_DAMPER, j] = fd
        _add_body_force(Pc, Wk, o, j, f, nb)
        ftd = ft - Pc[o + C_FT, j]
        Wk[c + RC_DYN_TYRE, j] = ftd
        Wk[R_Q + nb + i, j] = ftd - f


@njit(cache=True, inline="always")
def _skyhook_lanes(Pc, X, Wk, o, dims):
    """Sky-hook force of the corner at offset ``o`` on the body (no reaction on the wheel)."""
    W, nb, n = dims
    for j in range(W):
        _, vb = _body_point(Pc, X, o, j, nb, n)
        _add_body_force(Pc, Wk, o, j, skyhook_force(Pc, o, vb, j), nb)


@njit(cache=True, inline="always")
def _mass_rows(Pc, Wk, D, nr, dims):
    """``D[n + r] = sum_c M^-1[r, c] Q[c]`` over the first ``nr`` rows and columns."""
    W, nb, n = dims
    for rr in range(nr):
        for j in range(W):
            a = 0.0
            for c in range(nr):
                a += Pc[_kp.P_MINV + rr * _kp.N_DOF_MAX + c, j] * Wk[R_Q + c, j]
            D[n + rr, j] = a


@njit(cache=True, inline="always")
def _accelerations(Pc, Wk, D, dense, dims):
    """Accelerations ``D[n:2n] = M^-1 Q`` in every lane; without inerters (``dense`` False)
    only the body block and the diagonal wheel masses of ``M^-1`` are nonzero."""
    W, nb, n = dims
    if dense:
        _mass_rows(Pc, Wk, D, n, dims)
    else:
        _mass_rows(Pc, Wk, D, nb, dims)
        for rr in range(nb, n):
            m = _kp.P_MINV + rr * (_kp.N_DOF_MAX + 1)
            for j in range(W):
                D[n + rr, j] = Pc[m, j] * Wk[R_Q + rr, j]


@njit(cache=True, inline="always")
def _batch_rhs(Pc, X, RZ, RV, at, nbp, flags, Wk, D, dims):
    """Accelerations ``D[n:2n]`` at the lane states ``X`` (``kernels.rhs_*`` for all lanes).

    Road inputs ``RZ[at]``, ``RV[at]`` with ``at = (road, step, stage)``; ``nbp`` the
    breakpoint counts per corner (spring row 0, damper row 1); ``flags = (dense, limited,
    hooked)``. The rates ``dx/dt[0:n]`` are the velocities ``X[n:2n]`` and not copied.
    """
    W, nb, n = dims
    r, k, st = at
    dense, limited, hooked = flags
    for c in range(nb):  # the wheel rows are assigned by their corner
        for j in range(W):
            Wk[R_Q + c, j] = 0.0
    for i in range(n - nb):
        o = P_CORNER + i * CB
        rz = RZ[r, k, st, i]
        rv = RV[r, k, st, i]
        _corner_lanes(Pc, X, Wk, o, i, rz, rv, nbp[0, i], nbp[1, i], limited, dims)
        if hooked:  # a lane loop of its own: the loops above stay free of branches
            _skyhook_lanes(Pc, X, Wk, o, dims)
    _accelerations(Pc, Wk, D, dense, dims)


@njit(cache=True, inline="always")
def _chunk_flags(Pc, nc, W):
    """Whether any lane of the chunk has a finite damper force limit, a sky-hook damper."""
    limited = False
    hooked = False
    for i in range(nc):
        for j in range(W):
            limited |= Pc[P_CORNER + i * CB + C_FMAX, j] < np.inf
            hooked |= Pc[P_CORNER + i * CB + C_CSKY, j] != 0.0
    return limited, hooked


@njit(cache=True, inline="always")
def _accumulate(Pc, Wk, D, st, dims):
    """Add the state of this step (the ``k1`` stage) to the lane statistics ``st[S_*]``."""
    W, nb, n = dims
    for q in range(nb):
        for j in range(W):
            st[q, j] += D[n + q, j] * D[n + q, j]
    for i in range(n - nb):
        b = S_CORNER + N_CORNER_STATS * i
        c = R_CORNER + N_CORNER_ROWS * i
        o = P_CORNER + i * CB + C_FT
        for j in range(W):
            t = Wk[c + RC_TRAVEL, j]
            f = Wk[c + RC_DYN_TYRE, j]
            st[b + SC_TRAVEL2, j] += t * t
            st[b + SC_MAX_TRAVEL, j] = max(st[b + SC_MAX_TRAVEL, j], abs(t))
            st[b + SC_DYN_TYRE2, j] += f * f
            st[b + SC_AIR_STEPS, j] += 1.0 if f + Pc[o, j] <= 0.0 else 0.0
            st[b + SC_MAX_DAMPER, j] = max(st[b + SC_MAX_DAMPER, j], abs(Wk[c + RC_DAMPER, j]))


@njit(cache=True, inline="always")
def _rk4_stage(X, XA, XN, XT, Xs, D, wn, ws, to_stage, dims):
    """One RK4 stage in every lane with the stage derivative ``(Xs[n:2n], D[n:2n])`` (the
    rates of the stage state ``Xs`` and its accelerations): ``XN = XA + wn k`` accumulates
    the new state (``XA`` is ``X`` at the first stage, then ``XN``) and, with ``to_stage``,
    ``XT = X + ws k`` is the next stage state. ``XT`` may be ``Xs``: row ``q < n`` is
    written after reading row ``n + q``, the rows ``n + q`` after all of them."""
    W, nb, n = dims
    for q in range(n):
        for j in range(W):
            XN[q, j] = XA[q, j] + wn * Xs[n + q, j]
            if to_stage:
                XT[q, j] = X[q, j] + ws * Xs[n + q, j]
    for q in range(n, 2 * n):
        for j in range(W):
            XN[q, j] = XA[q, j] + wn * D[q, j]
            if to_stage:
                XT[q, j] = X[q, j] + ws * D[q, j]


@njit(cache=True, inline="always")
def _check_lanes(X, stat, k, dims):
    """Mark lanes whose state is non-finite or out of bounds (first check after divergence)."""
    W, nb, n = dims
    for j in range(W):
        ok = True
        for q in range(n):
            ok &= abs(X[q, j]) <= MAX_DISPLACEMENT
            ok &= abs(X[n + q, j]) <= MAX_RATE
        if not ok and stat[j] < 0:
            stat[j] = k


@njit(cache=True, inline="always")
def _store_chunk(out, st, stat, r, cd, W):
    """Lane statistics and status of chunk ``cd`` on road ``r`` into ``out`` (pad lanes dropped)."""
    stats, status, _ = out
    for j in range(W):
        d = cd * W + j
        if d < stats.shape[0]:
            for c in range(N_STATS):
                stats[d, r, c] = st[c, j]
            status[d, r] = stat[j]


def _make_batch_kernel(nb, nc, W, deps):
    """Chunk integrator of one model and lane count ``W``.

    The closure holds only integers (numba hashes closure cells into its cache key, so the
    key is the same in every process; ``deps`` is :data:`_DEPS_CRC`); ``W`` constant lets
    LLVM vectorise without remainders.
    """
    n = nb + nc
    n2 = 2 * n

    def run_chunk(Pc, road, nbp, run, out, r, cd):
        """Integrate the ``W`` designs of the parameter block ``Pc`` (chunk ``cd``) over road
        sample ``r``: ``road = (RZ, RV)``, ``nbp`` as :func:`_batch_rhs`, ``run = (dt,
        n_steps, k_start, dense)``, ``out = (stats, status, az)`` (:func:`batch_simulate`)."""
        _ = deps  # in the cache key (see _DEPS_CRC)
        dt, n_steps, k_start, dense = run
        RZ, RV = road
        az = out[2]
        dims = (W, nb, n)
        X = np.zeros((n2, W))
        XT = np.zeros((n2, W))
        XN = np.zeros((n2, W))
        D = np.zeros((n2, W))
        Wk = np.zeros((N_WORK_ROWS, W))
        st = np.zeros((N_STATS, W))
        stat = np.full(W, -1, dtype=np.int64)
        limited, hooked = _chunk_flags(Pc, nc, W)
        flags = (dense, limited, hooked)
        # RK4 as one loop over the stages (one inlined right-hand side keeps compile time low)
        w_new = np.array([dt / 6.0, dt / 3.0, dt / 3.0, dt / 6.0])
        w_stage = np.array([0.5 * dt, 0.5 * dt, dt, 0.0])
        t_stage = np.array([0, 1, 1, 2])
        for k in range(n_steps):
            for sg in range(4):
                Xs = X if sg == 0 else XT
                _batch_rhs(Pc, Xs, RZ, RV, (r, k, t_stage[sg]), nbp, flags, Wk, D, dims)
                if sg == 0 and k >= k_start:
                    _accumulate(Pc, Wk, D, st, dims)
                    if az.shape[2] > 0:
                        for j in range(min(W, az.shape[0] - cd * W)):
                            az[cd * W + j, r, k - k_start] = D[n, j]
                if sg == 0:
                    _rk4_stage(X, X, XN, XT, Xs, D, w_new[0], w_stage[0], True, dims)
                elif sg < 3:
                    _rk4_stage(X, XN, XN, XT, Xs, D, w_new[sg], w_stage[sg], True, dims)
                else:
                    _rk4_stage(X, XN, XN, XT, Xs, D, w_new[3], 0.0, False, dims)
            X, XN = XN, X
            if (k & 63) == 63 or k == n_steps - 1:
                _check_lanes(X, stat, k, dims)
        _store_chunk(out, st, stat, r, cd, W)

    # One name per model: numba names a function's machine code (and its cache file) after
    # the qualified name plus a per-process counter, so closures of one name compiled in
    # different processes can share a symbol; loaded together from the cache, a driver
    # would then call another model's kernel (seen: a half car integrated as a quarter car).
    run_chunk.__name__ = run_chunk.__qualname__ = f"run_chunk_nb{nb}_nc{nc}_w{W}"
    # contraction into FMA only (no reassociation, NaN/inf semantics kept for divergence checks)
    return njit(cache=True, fastmath={"contract"})(run_chunk)


#: Lanes per task (designs integrated together in structure-of-arrays form). Time per lane
#: step is the same for 64 and 128 quarter-car lanes, but a population of 50 (Eltaeb and Esmaio)
#: pads to 128 lanes and costs twice as much; 16 or 32 lanes vectorise worse (benchmarks/
#: bench_lanes.py, 2 cores: a generation of 50 designs x 10 roads x 10 000 steps 0.046 s
#: with 64 lanes, 0.095 s with 128, 0.062 s with 32, 0.099 s with 16).
LANES = {1: 64, 2: 64, 4: 32}
_chunk_quarter = _make_batch_kernel(1, 1, LANES[1], _DEPS_CRC)
_chunk_half = _make_batch_kernel(2, 2, LANES[2], _DEPS_CRC)
_chunk_full = _make_batch_kernel(3, 4, LANES[4], _DEPS_CRC)


def _make_driver(nc, deps):
    """``prange`` over the (road, chunk) tasks of one model; each task integrates ``W``
    designs together.

    One driver per model, so that a run compiles only the model it uses: numba prunes the
    branches on the closure constant ``nc`` before typing. The chunk kernels are module
    globals, not closure cells (a dispatcher in a cell would change the cache key in every
    process); a cached caller embeds the machine code of the kernels it calls, so the
    drivers carry the CRC too.
    """

    def driver(PC, road, nbp, run, out):
        _ = deps
        n_chunks = PC.shape[0]
        for task in prange(road[0].shape[0] * n_chunks):
            r = task // n_chunks
            cd = task % n_chunks
            if nc == 1:
                _chunk_quarter(PC[cd], road, nbp, run, out, r, cd)
            elif nc == 2:
                _chunk_half(PC[cd], road, nbp, run, out, r, cd)
            else:
                _chunk_full(PC[cd], road, nbp, run, out, r, cd)

    driver.__name__ = driver.__qualname__ = f"batch_driver_nc{nc}"
    return njit(parallel=True, cache=True)(driver)


_DRIVERS = {nc: _make_driver(nc, _DEPS_CRC) for nc in (1, 2, 4)}


def chunk_parameters(P: np.ndarray, lanes: int) -> np.ndarray:
    """Rearrange packed designs (n_designs, N_PARAMS) into lane chunks (n_chunks, N_PARAMS, W).

    The last chunk is padded with copies of the last design (results discarded).
    """
    nd = P.shape[0]
    n_chunks = -(-nd // lanes)
    pad = n_chunks * lanes - nd
    Pp = np.vstack([P, np.repeat(P[-1:], pad, axis=0)]) if pad else P
    return np.ascontiguousarray(Pp.reshape(n_chunks, lanes, -1).transpose(0, 2, 1))


@dataclass
class BatchResult:
    """Per-run statistics of :func:`batch_simulate` and the metrics they give.

    ``stats`` holds the kernel's sums (columns ``S_*``) over ``n_steps`` steps; the mean
    squares and maxima below are arrays of shape (n_designs, n_roads[, nc]), turned into
    r.m.s. values and the dynamic load coefficient by the formulas of
    :mod:`suspension_sim.metrics.vehicle_metrics`.
    """

    stats: np.ndarray
    status: np.ndarray
    n_steps: int
    static_tyre_force_n: np.ndarray
    az: np.ndarray | None = None

    @property
    def n_used(self) -> int:
        return self.n_steps

    def _corner(self, field: int) -> np.ndarray:
        nc = self.static_tyre_force_n.shape[1]
        idx = [S_CORNER + N_CORNER_STATS * i + field for i in range(nc)]
        return self.stats[:, :, idx]

    def mean_squares(self) -> dict[str, np.ndarray]:
        """Mean squares per run: ``heave_acc``, ``pitch_acc``, ``roll_acc`` (n_designs, n_roads)
        and per corner ``travel``, ``dyn_tyre_force`` (n_designs, n_roads, nc)."""
        n = self.n_steps
        return {
            "heave_acc": self.stats[:, :, S_HEAVE_ACC2] / n,
            "pitch_acc": self.stats[:, :, S_PITCH_ACC2] / n,
            "roll_acc": self.stats[:, :, S_ROLL_ACC2] / n,
            "travel": self._corner(SC_TRAVEL2) / n,
            "dyn_tyre_force": self._corner(SC_DYN_TYRE2) / n,
        }

    @property
    def rms_heave_acc_mps2(self) -> np.ndarray:
        return rms_from_sum_of_squares(self.stats[:, :, S_HEAVE_ACC2], self.n_steps)

    @property
    def rms_pitch_acc_radps2(self) -> np.ndarray:
        return rms_from_sum_of_squares(self.stats[:, :, S_PITCH_ACC2], self.n_steps)

    @property
    def rms_roll_acc_radps2(self) -> np.ndarray:
        return rms_from_sum_of_squares(self.stats[:, :, S_ROLL_ACC2], self.n_steps)

    @property
    def rms_travel_m(self) -> np.ndarray:
        return rms_from_sum_of_squares(self._corner(SC_TRAVEL2), self.n_steps)

    @property
    def max_abs_travel_m(self) -> np.ndarray:
        return self._corner(SC_MAX_TRAVEL)

    @property
    def dynamic_load_coefficient(self) -> np.ndarray:
        """DLC per run and corner (Opel Astra paper, eq. 3)."""
        rms = rms_from_sum_of_squares(self._corner(SC_DYN_TYRE2), self.n_steps)
        return dlc_from_rms(rms, self.static_tyre_force_n[:, None, :])

    @property
    def wheel_hop_share(self) -> np.ndarray:
        return self._corner(SC_AIR_STEPS) / self.n_steps

    @property
    def max_abs_damper_force_n(self) -> np.ndarray:
        """Largest |damper force| per run and corner, N (passive law, from ``k_start`` on)."""
        return self._corner(SC_MAX_DAMPER)


def _checked_inputs(P, road_z, road_v, k_start):
    """``P``, ``road_z``, ``road_v`` as contiguous float64 arrays; ValueError for a batch the
    kernel cannot run (mixed models or geometries, shapes, ``k_start``)."""
    P = np.ascontiguousarray(P, dtype=np.float64)
    if P.ndim != 2:
        raise ValueError(
            f"batch 'P': shape {P.shape} is not allowed (must be (n_designs, N_PARAMS))"
        )
    nc = int(P[0, P_NC])
    if np.any(P[:, P_NC] != nc):
        raise ValueError("batch 'P': mixed models are not allowed (one model per batch)")
    road_z = np.ascontiguousarray(road_z, dtype=np.float64)
    road_v = np.ascontiguousarray(road_v, dtype=np.float64)
    if road_z.ndim != 4 or road_z.shape[2:] != (3, nc) or road_v.shape != road_z.shape:
        raise ValueError(
            f"batch 'road_z': shape {road_z.shape} is not allowed (must be (n_roads, N, 3, {nc}))"
        )
    for col, what in ((C_DELAY, "axle positions"), (C_TRACK, "wheel tracks")):
        cols = [P_CORNER + i * CB + col for i in range(nc)]
        if np.any(P[:, cols] != P[:1, cols]):
            raise ValueError(
                f"batch 'P': designs with different {what} are not allowed (the road inputs "
                "depend on them; run one batch per geometry)"
            )
    n_steps = road_z.shape[1]
    if not 0 <= k_start < n_steps:
        raise ValueError(
            f"batch 'k_start': {k_start!r} is not allowed (must be 0 .. {n_steps - 1})"
        )
    return P, road_z, road_v


def _corner_columns(P, col):
    """Column ``col`` of every corner block of ``P``, shape (n_designs, nc)."""
    nc = int(P[0, P_NC])
    return P[:, [P_CORNER + i * CB + col for i in range(nc)]]


def batch_simulate(
    P: np.ndarray,
    road_z: np.ndarray,
    road_v: np.ndarray,
    dt_s: float,
    *,
    k_start: int = 0,
    record_az: bool = False,
    on_diverge: str = "raise",
) -> BatchResult:
    """Simulate every design of ``P`` over every road sample, passive dampers.

    Parameters
    ----------
    P : ndarray, shape (n_designs, N_PARAMS)
        Packed designs (:func:`kernel_params.pack_vehicles`); same model and axle positions.
    road_z, road_v : ndarray, shape (n_roads, N, 3, nc)
        Road inputs per road sample (:func:`simulate.road_inputs_from_heights`).
    dt_s : float
        Fixed step, s (the road inputs must be built with it).
    k_start : int
        First step that counts in the statistics (skip a transient).
    record_az : bool
        Also return the heave acceleration history, shape (n_designs, n_roads, N - k_start).
    on_diverge : {'raise', 'nan'}
        A diverging run raises ``ValueError`` naming design, road, step and time, or
        gets NaN metrics.
    """
    P, road_z, road_v = _checked_inputs(P, road_z, road_v, k_start)
    nc = int(P[0, P_NC])
    nd, nr, n_steps = P.shape[0], road_z.shape[0], road_z.shape[1]
    # breakpoint counts per corner: the largest of the batch (spring row 0, damper row 1)
    nbp = np.array([_corner_columns(P, col).max(axis=0) for col in (C_SN, C_DN)], dtype=np.int64)
    stats = np.zeros((nd, nr, N_STATS))
    status = np.full((nd, nr), -1, dtype=np.int64)
    az = np.zeros((nd, nr, n_steps - k_start) if record_az else (0, 0, 0))
    dense = bool(np.any(_corner_columns(P, C_B) != 0.0))
    run = (float(dt_s), n_steps, int(k_start), dense)
    _DRIVERS[nc](chunk_parameters(P, LANES[nc]), (road_z, road_v), nbp, run, (stats, status, az))
    bad = status >= 0
    if bad.any():
        if on_diverge == "raise":
            d, r = np.argwhere(bad)[0]
            k = int(status[d, r])
            raise ValueError(
                f"batch run of design {d} on road {r} diverged by step {k} (t = {k * dt_s:.6g} s): "
                f"non-finite or beyond |z| <= {MAX_DISPLACEMENT:g} m, |v| <= {MAX_RATE:g} m/s; "
                f"try a smaller dt (now {dt_s:g} s)"
            )
        stats[bad] = np.nan
    ft = _corner_columns(P, C_FT)
    return BatchResult(stats, status, n_steps - k_start, ft, az if record_az else None)
