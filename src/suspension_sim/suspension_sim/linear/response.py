"""Frequency responses and modes of the linear vehicle models.

All functions take a :class:`~suspension_sim.linear.systems.StateSpace`
(optionally batched over designs: leading dimensions on ``A``, ``B``, ``C``,
``D``) and frequencies in Hz.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from suspension_sim.linear.models import LinearModel
from suspension_sim.linear.systems import StateSpace

#: frequencies per block when evaluating responses (bounds memory for batches)
_CHUNK = 512
#: largest eigenvector condition number for which the modal form of the FRF is used
_MAX_EIGVEC_COND = 1e6


def _as_freq(f_hz) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ValueError(
            f"frequency 'f_hz': {f_hz!r} is not allowed (must be finite frequencies >= 0 Hz)"
        )
    return f


def frequency_response(ss: StateSpace, f_hz) -> np.ndarray:
    """Transfer matrix ``H(j w) = C (j w I - A)^-1 B + D`` with ``w = 2 pi f``.

    Parameters
    ----------
    ss : StateSpace
        System, shapes ``A`` (..., n, n), ``B`` (..., n, m), ``C`` (..., p, n).
    f_hz : array_like, shape (nf,)
        Frequencies, Hz.

    Returns
    -------
    ndarray, complex, shape (..., nf, p, m)
        Response of each output to each input (``ss.input_names``), e.g. m/s^2
        per m for body acceleration per road height.
    """
    f = _as_freq(f_hz)
    lam, CV, VB, good = _modal_form(ss)
    jw = 2j * np.pi * f
    batch = ss.A.shape[:-2]
    p, m = ss.C.shape[-2], ss.B.shape[-1]
    out = np.empty(batch + (f.size, p, m), dtype=complex)
    for s0 in range(0, f.size, _CHUNK):
        sl = slice(s0, s0 + _CHUNK)
        g = 1.0 / (jw[sl, None] - lam[..., None, :])  # (..., nf, n)
        q = g[..., :, :, None] * VB[..., None, :, :]  # (..., nf, n, m)
        out[..., sl, :, :] = CV[..., None, :, :] @ q + ss.D[..., None, :, :]
    _fallback(ss, good, out, lambda A, B, C, D: _frequency_response_solve(A, B, C, D, f))
    return out


def _modal_form(ss: StateSpace):
    """Eigenvalues ``lambda``, ``C V`` and ``V^-1 B`` of every design.

    The FRF is then ``H = (C V) diag(1 / (j w - lambda)) (V^-1 B) + D``: one
    eigendecomposition per design instead of one solve per frequency. ``good`` is
    False where ``V`` is ill-conditioned (nearly defective ``A``, e.g. critical
    damping); those designs are recomputed by direct solves.
    """
    lam, V = np.linalg.eig(ss.A)
    cond = np.linalg.cond(V)
    good = np.isfinite(cond) & (cond < _MAX_EIGVEC_COND)
    Vs = np.where(good[..., None, None], V, np.eye(V.shape[-1]))
    return lam, ss.C @ V, np.linalg.solve(Vs, ss.B), good


def _fallback(ss: StateSpace, good, out, direct) -> None:
    """Overwrite ``out`` for the designs whose modal form is not trusted."""
    if np.all(good):
        return
    bad = ~np.asarray(good)
    if ss.A.ndim == 2:
        out[...] = direct(ss.A, ss.B, ss.C, ss.D)
    else:
        out[bad] = direct(ss.A[bad], ss.B[bad], ss.C[bad], ss.D[bad])


def _frequency_response_solve(A, B, C, D, f):
    """``C (j w I - A)^-1 B + D`` by one linear solve per frequency (any A)."""
    n = A.shape[-1]
    out = np.empty(A.shape[:-2] + (f.size, C.shape[-2], B.shape[-1]), dtype=complex)
    eye = np.eye(n)
    for s0 in range(0, f.size, _CHUNK):
        fs = f[s0 : s0 + _CHUNK]
        jw = (2j * np.pi * fs)[:, None, None]
        lhs = jw * eye - A[..., None, :, :]
        rhs = np.broadcast_to(B[..., None, :, :], lhs.shape[:-1] + B.shape[-1:])
        out[..., s0 : s0 + fs.size, :, :] = (
            C[..., None, :, :] @ np.linalg.solve(lhs, rhs) + D[..., None, :, :]
        )
    return out


def road_frequency_response(ss: StateSpace, f_hz) -> np.ndarray:
    """Response to the road height under each wheel, the rate input folded in.

    ``H_z(j w) = H[:, z_road] + j w H[:, zdot_road]``: the road rate under a wheel
    is the time derivative of its road height.

    Returns
    -------
    ndarray, complex, shape (..., nf, p, nw)
    """
    f = _as_freq(f_hz)
    H = frequency_response(ss, f)
    nw = ss.n_wheels
    jw = (2j * np.pi * f)[:, None, None]
    return H[..., :nw] + jw * H[..., nw : 2 * nw]


def wheel_delays_s(ss: StateSpace, speed_mps: float) -> np.ndarray:
    """Time by which each wheel sees its track's road after the leading axle, s.

    ``tau_i = (x_lead - x_i) / v`` with ``x_lead`` the foremost wheel position;
    the rear wheels of a half or full car see the front road ``wheelbase / v`` later.
    """
    v = float(speed_mps)
    if not (v > 0.0 and np.isfinite(v)):
        raise ValueError(f"'speed_mps': {speed_mps!r} is not allowed (must be a finite speed > 0)")
    x = np.asarray(ss.wheel_x_m, dtype=float)
    return (x.max() - x) / v


def track_frequency_response(ss: StateSpace, f_hz, speed_mps: float) -> np.ndarray:
    """Response to the road height of each track at the leading axle.

    For each track ``t``, ``H_t(j w) = sum_{i on t} H_z,i(j w) exp(-j w tau_i)``
    with the wheel delays of :func:`wheel_delays_s` (the rear axle sees the
    front road ``wheelbase / v`` later).

    Returns
    -------
    ndarray, complex, shape (..., nf, p, ntracks)
        Tracks in the order of ``ss.tracks``.
    """
    f = _as_freq(f_hz)
    tau = wheel_delays_s(ss, speed_mps)
    groups = [[i for i, tw in enumerate(ss.wheel_tracks) if tw == t] for t in ss.tracks]
    lam, CV, VB, good = _modal_form(ss)
    nw = ss.n_wheels
    batch = ss.A.shape[:-2]
    p, n, nt = ss.C.shape[-2], ss.A.shape[-1], len(groups)
    CVt = np.swapaxes(CV, -1, -2)  # (..., n, p)
    out = np.empty(batch + (f.size, p, nt), dtype=complex)
    for s0 in range(0, f.size, _CHUNK):
        sl = slice(s0, s0 + _CHUNK)
        jw = 2j * np.pi * f[sl]
        ph = np.exp(-jw[:, None] * tau[None, :])  # (nf, nw)
        # road height input of each wheel in modal coordinates: z and j w z, delayed
        bw = (VB[..., None, :, :nw] + jw[:, None, None] * VB[..., None, :, nw:]) * ph[:, None, :]
        dw = (ss.D[..., None, :, :nw] + jw[:, None, None] * ss.D[..., None, :, nw:]) * ph[
            :, None, :
        ]
        bt = np.stack([bw[..., g].sum(axis=-1) for g in groups], axis=-2)  # (..., nf, nt, n)
        dt = np.stack([dw[..., g].sum(axis=-1) for g in groups], axis=-1)  # (..., nf, p, nt)
        q = (1.0 / (jw[:, None] - lam[..., None, :]))[..., None, :] * bt  # (..., nf, nt, n)
        k = q.shape[-3]
        H = q.reshape(batch + (k * nt, n)) @ CVt  # (..., nf*nt, p)
        out[..., sl, :, :] = np.swapaxes(H.reshape(batch + (k, nt, p)), -1, -2) + dt
    _fallback(ss, good, out, lambda A, B, C, D: _track_frf_direct(ss, A, B, C, D, f, speed_mps))
    return out


def _track_frf_direct(ss, A, B, C, D, f, speed_mps):
    """Track FRF from direct solves (the reference form of :func:`track_frequency_response`)."""
    nw = ss.n_wheels
    H = _frequency_response_solve(A, B, C, D, f)
    jw = (2j * np.pi * f)[:, None, None]
    Hz = H[..., :nw] + jw * H[..., nw : 2 * nw]
    tau = wheel_delays_s(ss, speed_mps)
    Hd = Hz * np.exp(-2j * np.pi * f[:, None] * tau[None, :])[:, None, :]
    out = np.zeros(Hz.shape[:-1] + (len(ss.tracks),), dtype=complex)
    for k, t in enumerate(ss.tracks):
        sel = [i for i, tw in enumerate(ss.wheel_tracks) if tw == t]
        out[..., k] = Hd[..., sel].sum(axis=-1)
    return out


def sine_response(ss: StateSpace, f_hz, output: str, speed_mps: float | None = None):
    """Steady-state amplitude ratio and phase of one output for a road sine.

    The road height of every track at the leading axle is ``sin(2 pi f t)``;
    the output is ``|H| sin(2 pi f t + angle(H))``.

    Returns
    -------
    amplitude : ndarray, shape (..., nf)
        Output amplitude per metre of road amplitude (output unit per m).
    phase_rad : ndarray, shape (..., nf)
        Phase lead of the output over the road height, rad.
    """
    j = ss.output_index(output)
    if ss.n_wheels == 1:
        H = road_frequency_response(ss, f_hz)[..., j, 0]
    else:
        if speed_mps is None:
            raise ValueError("sine_response 'speed_mps': None is not allowed for several wheels")
        H = track_frequency_response(ss, f_hz, speed_mps)[..., j, :].sum(axis=-1)
    return np.abs(H), np.angle(H)


# ---------------------------------------------------------------------------
# modes


@dataclass(frozen=True)
class Mode:
    """One mode of a linear vehicle.

    Attributes
    ----------
    label : str
        ``body bounce``, ``pitch``, ``roll``, ``wheel hop <corners>`` (e.g.
        ``wheel hop fl+rr`` in phase, ``wheel hop fl-rr`` in anti-phase) or
        ``mixed`` (no dof group holds more than half the modal kinetic energy).
    natural_frequency_hz : float
        Undamped natural frequency ``|lambda| / 2 pi``.
    damped_frequency_hz : float
        ``|Im lambda| / 2 pi`` (0 for an overdamped real mode).
    damping_ratio : float
        ``-Re lambda / |lambda|``.
    energy_fraction : dict
        Share of the modal kinetic energy in each dof (``M``-weighted).
    eigenvalue : complex
    """

    label: str
    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    energy_fraction: dict
    eigenvalue: complex


def modal_analysis(model: LinearModel) -> list[Mode]:
    """Eigenvalues of the linear model, as labelled modes sorted by frequency.

    Each complex pair (one entry, ``Im lambda > 0``) or real eigenvalue gives
    a :class:`Mode`. The label comes from the modal kinetic energy
    ``|phi_k|^2 M_kk`` of the velocity eigenvector: body heave → ``body bounce``,
    pitch → ``pitch``, roll → ``roll``, wheels → ``wheel hop`` with the corners
    that move (more than 10 % of the wheel energy each), joined by ``+`` (in
    phase with the first) or ``-`` (anti-phase); ``mixed`` if no group holds
    half the energy.
    """
    ss = model.state_space(outputs=["body_acc"])
    lam, vec = np.linalg.eig(ss.A)
    nd = model.n_dof
    nb = len(model.body_dofs)
    mdiag = np.diag(model.M)
    modes: list[Mode] = []
    for k in range(lam.size):
        lk = lam[k]
        if lk.imag < -1e-9 * max(1.0, abs(lk)):
            continue
        phi = vec[nd:, k]  # velocity part
        e = np.abs(phi) ** 2 * mdiag
        total = e.sum()
        frac = e / total if total > 0 else e
        energy = {name: float(v) for name, v in zip(model.dof_names, frac, strict=True)}
        groups = {d: frac[i] for i, d in enumerate(model.body_dofs)}
        wheel_share = frac[nb:].sum()
        best = max(groups, key=groups.get)
        if wheel_share >= max(groups.values()) and wheel_share > 0.5:
            wf = frac[nb:] / wheel_share
            label = (
                "wheel hop"
                if model.n_wheels == 1
                else "wheel hop " + _wheel_pattern(model, phi[nb:], wf)
            )
        elif groups[best] > 0.5:
            label = {"heave": "body bounce", "pitch": "pitch", "roll": "roll"}[best]
        else:
            label = "mixed"
        wn = abs(lk)
        modes.append(
            Mode(
                label=label,
                natural_frequency_hz=float(wn / (2 * np.pi)),
                damped_frequency_hz=float(abs(lk.imag) / (2 * np.pi)),
                damping_ratio=float(-lk.real / wn) if wn > 0 else 1.0,
                energy_fraction=energy,
                eigenvalue=complex(lk),
            )
        )
    modes.sort(key=lambda m: m.natural_frequency_hz)
    return modes


def _wheel_pattern(model: LinearModel, phi_w: np.ndarray, share: np.ndarray) -> str:
    """``fl+rr`` (in phase) or ``fl-rr`` (anti-phase): the corners holding more than 10 %
    of the wheel energy, signed relative to the first of them."""
    idx = [i for i in range(model.n_wheels) if share[i] > 0.1]
    ref = phi_w[idx[0]]
    rel = phi_w * np.conj(ref) / abs(ref)
    out = model.corners[idx[0]].name
    for i in idx[1:]:
        out += ("+" if rel[i].real >= 0 else "-") + model.corners[i].name
    return out


def undamped_natural_frequencies_hz(model: LinearModel) -> np.ndarray:
    """Undamped natural frequencies ``sqrt(eig(M^-1 K)) / 2 pi``, Hz, ascending.

    The quantities Eltaeb and Esmaio constrains (sprung mode above 0.5 Hz, unsprung mode
    below 20 Hz) when damping is ignored.
    """
    from scipy.linalg import eigh

    w2 = eigh(model.K, model.M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


def coherence_in_phase(n_cpm):
    """Fully coherent left and right tracks: ``gamma(n) = 1``."""
    return np.ones_like(np.asarray(n_cpm, dtype=float))


CoherenceFn = Callable[[np.ndarray], np.ndarray]
