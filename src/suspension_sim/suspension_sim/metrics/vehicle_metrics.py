"""Ride, road-holding and working-space metrics of the source papers.

* Dynamic load coefficient: Klockiewicz et al. 2019 (Opel Astra), section 3.1, eq. 3.
* Performance index J = a1 J1 + a2 J2 + a3 J3: Verros et al. 2005 (Verros et al. 2005), section 4,
eq. 8.
* Objectives f1, f2, f3: Eltaeb and Esmaio, eqs. 3 to 5.
* Settling time, overshoot and peak-to-peak for event inputs: the quarter-car rig paper, section V,
Table VII;
  the Semar-T paper, Figure 4.

Sign conventions (docs/architecture.md): displacements positive up from static equilibrium,
travel = z_body - z_wheel (negative in compression), forces on the body positive up.
"""

from __future__ import annotations

import math

import numpy as np

from suspension_sim.metrics.iso2631 import rms as _rms

#: Gravitational acceleration, m/s^2: the project default
#: (``suspension_sim.model.vehicle.GRAVITY_MPS2``) so that J normalises by the same
#: ``(m2 g)^2`` as the simulator and ``suspension_sim.linear``.
G_MPS2 = 9.81

#: DLC at the EUSAMA 20 % borderline of sufficient damping (Klockiewicz et al. 2019, section 3.1,
#: Fig. 4).
DLC_SUFFICIENT_DAMPING = 0.15
#: DLC above which a ride is considered very unsafe (Klockiewicz et al. 2019, section 3.1, after its
#: [21]).
DLC_UNSAFE = 0.30

#: Default weights of the performance index (Verros et al. 2005, section 5.1: a1 = a2 = a3 = 1/3).
DEFAULT_J_WEIGHTS = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)

#: Tolerance band of the settling time, fraction of the largest deviation from the final value:
#: the 2 % criterion of control engineering (Ogata, Modern Control Engineering, 5th ed. 2010,
#: section 5-3); the PID bump paper does not state its band.
SETTLING_BAND = 0.02


def _arr(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name}: must be a non-empty 1-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or inf")
    return a


def rms_from_sum_of_squares(sum_of_squares, n_samples: int):
    """R.m.s. ``sqrt(S / n)`` from a sum of squares over ``n`` samples (arrays element-wise).

    The batch kernel accumulates ``S`` in its compiled loop; this is the root it takes after.
    """
    return np.sqrt(np.asarray(sum_of_squares, dtype=float) / n_samples)


def pooled_rms(mean_squares, axis=None):
    """R.m.s. over several runs: the root of the mean of their mean squares.

    ``sqrt(mean_r s_r)`` with ``s_r`` the mean square of run ``r`` (equal-length runs), the
    estimate of an ensemble r.m.s. from R road samples (Verros et al. 2005, section 3: the
    expectation of eq. 8 as the mean over samples); averaging r.m.s. values instead would be
    biased low. ``axis`` as :func:`numpy.mean`.
    """
    return np.sqrt(np.mean(mean_squares, axis=axis))


def dlc_from_rms(dynamic_tyre_force_rms_n, static_tyre_force_n):
    """Dynamic load coefficient ``RMS(F_dyn) / F_stat`` (Opel Astra paper, eq. 3), from the r.m.s.

    Arrays broadcast; every DLC of ridelab (``score``, the batch kernel, the optimiser's
    time and stationary paths) is this quotient.
    """
    return np.asarray(dynamic_tyre_force_rms_n) / np.asarray(static_tyre_force_n)


def worst(values):
    """Largest of the values that are not None (e.g. over the corners); None if there are none."""
    vals = [float(v) for v in values if v is not None]
    return max(vals) if vals else None


def dynamic_tyre_force(tyre_force_n, static_tyre_force_n=None) -> np.ndarray:
    """Dynamic tyre force ``F_dyn = F - F_stat``, N (Klockiewicz et al. 2019, section 3.1).

    ``static_tyre_force_n`` may be a scalar or an array like ``tyre_force_n``; without it
    the record mean is used (equal to the static load for a run that starts and ends in
    equilibrium or is stationary, since the body does not drift).
    """
    f = _arr(tyre_force_n, "tyre_force")
    fs = float(np.mean(f)) if static_tyre_force_n is None else np.asarray(static_tyre_force_n)
    return f - fs


def dynamic_load_coefficient(tyre_force_n, static_tyre_force_n=None) -> float:
    """Dynamic load coefficient ``DLC = RMS(F_dyn) / F_stat`` (Klockiewicz et al. 2019, eq. 3).

    Parameters
    ----------
    tyre_force_n : array_like, shape (n,)
        Tyre-road contact force, N (positive in compression, total, not dynamic).
    static_tyre_force_n : float or array_like, optional
        Static tyre force, N; default: mean of ``tyre_force_n``.

    Returns
    -------
    float, dimensionless.  0.15 marks the EUSAMA 20 % borderline of sufficient damping and
    0.3 a very unsafe ride (:data:`DLC_SUFFICIENT_DAMPING`, :data:`DLC_UNSAFE`).
    """
    f = _arr(tyre_force_n, "tyre_force")
    f_stat = (
        float(np.mean(f)) if static_tyre_force_n is None else float(np.mean(static_tyre_force_n))
    )
    if not f_stat > 0:
        raise ValueError(f"static_tyre_force: {f_stat:g} is not allowed (must be > 0 N)")
    fd = dynamic_tyre_force(f, static_tyre_force_n if static_tyre_force_n is not None else f_stat)
    return float(dlc_from_rms(_rms(fd), f_stat))


def dlc_class(dlc: float) -> str:
    """Band of a DLC after the Opel Astra paper: ``"< 0.15"``, ``"0.15 to 0.3"`` or ``"> 0.3"``."""
    if dlc < DLC_SUFFICIENT_DAMPING:
        return "< 0.15"
    if dlc <= DLC_UNSAFE:
        return "0.15 to 0.3"
    return "> 0.3"


def dlc_rating(dlc: float) -> str:
    """Verbal class of a DLC (:func:`dlc_class` in words)."""
    return {
        "< 0.15": "below 0.15 (better than the EUSAMA 20 % borderline)",
        "0.15 to 0.3": "0.15 to 0.3 (between the EUSAMA borderline and the unsafe mark)",
        "> 0.3": "above 0.3 (very high, unsafe)",
    }[dlc_class(dlc)]


def suspension_travel_stats(travel_m, limit_m: float | None = None) -> dict:
    """R.m.s. and extreme suspension travel, and the share of time beyond a limit.

    Parameters
    ----------
    travel_m : array_like, shape (n,)
        Suspension travel ``z_body - z_wheel``, m (negative in compression).
    limit_m : float, optional
        Allowed travel magnitude, m (e.g. 0.2 m in Eltaeb and Esmaio's constraint ``|x_s - x_u|``).

    Returns
    -------
    dict: ``rms_m``, ``max_abs_m``, ``max_compression_m`` (most negative, as a positive
    number), ``max_extension_m``, and with ``limit_m`` also ``fraction_beyond_limit``
    (share of samples with ``|travel| > limit_m``).
    """
    x = _arr(travel_m, "travel")
    out = {
        "rms_m": _rms(x),
        "max_abs_m": float(np.max(np.abs(x))),
        "max_compression_m": float(max(0.0, -np.min(x))),
        "max_extension_m": float(max(0.0, np.max(x))),
    }
    if limit_m is not None:
        if not limit_m > 0:
            raise ValueError(f"travel_limit_m: {limit_m!r} is not allowed (must be > 0)")
        out["fraction_beyond_limit"] = float(np.mean(np.abs(x) > limit_m))
    return out


def wheel_hop_fraction(tyre_force_n=None, contact=None) -> float:
    """Share of time with the wheel off the ground (zero contact force; Verros et al. 2005, eq. 4).

    Uses ``contact`` (1 in contact, 0 airborne) when given, else ``tyre_force_n <= 0``.
    """
    if contact is not None:
        c = _arr(contact, "contact")
        return float(np.mean(c < 0.5))
    if tyre_force_n is None:
        raise ValueError("wheel_hop_fraction needs tyre_force_n or contact")
    return float(np.mean(_arr(tyre_force_n, "tyre_force") <= 0.0))


def performance_index_terms(
    body_acc_mps2,
    dynamic_tyre_force_n,
    m2_kg: float,
    *,
    travel_m=None,
    k2_npm: float | None = None,
    spring_force_n=None,
    g_mps2: float = G_MPS2,
) -> dict:
    """The three terms of Verros et al. (2005), eq. 8, from one record (time averages).

    ``J1 = mean((m2 x2'')^2) / (m2 g)^2`` (ride comfort),
    ``J2 = mean((k2 (x2 - x1))^2) / (m2 g)^2`` (working space),
    ``J3 = mean(F_lambda^2) / (m2 g)^2`` (road holding; ``F_lambda`` the dynamic contact
    force of eq. 4).  The expectation of eq. 8 is replaced by the time average of the record.

    J2 takes ``k2_npm * travel_m`` when ``k2_npm`` is given, else ``spring_force_n`` (the
    dynamic suspension spring force, N), which equals ``-k2 (x2 - x1)`` for a linear spring.

    Returns ``{"J1", "J2", "J3"}`` (dimensionless; ``J2`` is ``None`` without k2 or spring
    force).
    """
    if not (m2_kg > 0 and math.isfinite(m2_kg)):
        raise ValueError(f"m2_kg: {m2_kg:g} is not allowed (must be > 0)")
    a = _arr(body_acc_mps2, "body_acc")
    f = _arr(dynamic_tyre_force_n, "dynamic_tyre_force")
    spring2 = None
    if k2_npm is not None and travel_m is not None:
        if not k2_npm > 0:
            raise ValueError(f"k2_npm: {k2_npm:g} is not allowed (must be > 0)")
        x = _arr(travel_m, "travel")
        spring2 = k2_npm**2 * np.mean(x * x)
    elif spring_force_n is not None:
        fs = _arr(spring_force_n, "spring_force")
        spring2 = np.mean(fs * fs)
    terms = performance_index_terms_from_mean_squares(
        np.mean(a * a), spring2, np.mean(f * f), m2_kg, g_mps2
    )
    return {k: None if v is None else float(v) for k, v in terms.items()}


def performance_index_terms_from_mean_squares(
    body_acc2, spring_force2, dynamic_tyre_force2, m2_kg, g_mps2: float = G_MPS2
) -> dict:
    """J1, J2, J3 of Verros et al. (2005), eq. 8, from mean squares (arrays broadcast).

    ``J1 = m2^2 E[x2''^2] / (m2 g)^2``, ``J2 = E[(k2 (x2 - x1))^2] / (m2 g)^2``,
    ``J3 = E[F_lambda^2] / (m2 g)^2``, with ``body_acc2`` in (m/s^2)^2 and the force mean squares
    in N^2 (``spring_force2`` may be None: ``J2`` is then None). The time series
    (:func:`performance_index_terms`), the batch kernel's sums and the exact stationary
    variances (the optimiser) all end here.
    """
    norm = (m2_kg * g_mps2) ** 2
    return {
        "J1": m2_kg**2 * body_acc2 / norm,
        "J2": None if spring_force2 is None else spring_force2 / norm,
        "J3": dynamic_tyre_force2 / norm,
    }


def performance_index(j1: float, j2: float, j3: float, weights=DEFAULT_J_WEIGHTS) -> float:
    """Composite index ``J = a1 J1 + a2 J2 + a3 J3`` (Verros et al. 2005, eq. 8)."""
    w = tuple(float(v) for v in weights)
    if len(w) != 3 or any((not math.isfinite(v)) or v < 0 for v in w):
        raise ValueError(f"weights: {weights!r} is not allowed (must be three numbers >= 0)")
    return w[0] * j1 + w[1] * j2 + w[2] * j3


def objectives_f1_f3(body_acc_mps2, tyre_force_n, travel_m) -> dict:
    """Eltaeb and Esmaio's objectives, eqs. 3 to 5.

    ``f1_mps2 = rms(x_s'')`` (minimise), ``f2_n = mean(k_t (x_u - x_r))`` (the mean tyre
    force, "maximise"), ``f3_m = rms(x_s - x_u)`` (minimise).  Note that for any record
    that starts and ends at rest, or is stationary, ``f2`` equals the static wheel load
    whatever the suspension: it cannot rank designs; DLC or J3 measure road holding.
    """
    return {
        "f1_mps2": _rms(_arr(body_acc_mps2, "body_acc")),
        "f2_n": float(np.mean(_arr(tyre_force_n, "tyre_force"))),
        "f3_m": _rms(_arr(travel_m, "travel")),
    }


def peak_to_peak(x) -> float:
    """Peak-to-peak value ``max(x) - min(x)`` (the Semar-T paper, Figure 4)."""
    a = _arr(x, "x")
    return float(np.max(a) - np.min(a))


def settling_time(
    t_s,
    x,
    *,
    t_start_s: float | None = None,
    final_value: float | None = None,
    band: float = SETTLING_BAND,
) -> float | None:
    """Time after ``t_start_s`` until ``x`` stays within ``band`` of its final value, s.

    The band is ``band * max|x - final|`` over ``t >= t_start_s``: the 2 % criterion
    (:data:`SETTLING_BAND`; Ogata, Modern Control Engineering, 2010, section 5-3) taken
    relative to the largest deviation, since a bump response returns to a final value of 0.
    ``final_value`` defaults to the last sample, ``t_start_s`` to the first sample.

    Returns
    -------
    float or None
        0 when ``x`` never leaves the band; None when the record ends outside it (not
        settled) or has no sample from ``t_start_s`` on (JSON ``null`` in ``score --json`` and
        the HIL scorecard).
    """
    t = _arr(t_s, "t")
    a = _arr(x, "x")
    if t.size != a.size:
        raise ValueError(f"t and x must have the same length ({t.size} != {a.size})")
    if not 0 < band < 1:
        raise ValueError(f"band: {band:g} is not allowed (must be in (0, 1))")
    t0 = t[0] if t_start_s is None else float(t_start_s)
    sel = t >= t0
    if not sel.any():
        return None
    t, a = t[sel], a[sel]
    final = a[-1] if final_value is None else float(final_value)
    dev = np.abs(a - final)
    peak = float(dev.max())
    if peak == 0.0:
        return 0.0
    outside = np.nonzero(dev > band * peak)[0]
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == a.size - 1:
        return None
    return float(t[last + 1] - t0)


def overshoot(x, *, initial_value: float | None = None, final_value: float | None = None):
    """Overshoot of a step-like response, ``(max excursion beyond final) / |final - initial|``.

    Dimensionless (0.25 = 25 %).  Defaults: first and last samples.  For responses that
    return to their initial value (a bump), the step is zero and NaN is returned; use
    :func:`peak_to_peak` there.
    """
    a = _arr(x, "x")
    x0 = a[0] if initial_value is None else float(initial_value)
    xf = a[-1] if final_value is None else float(final_value)
    step = xf - x0
    if step == 0:
        return math.nan
    beyond = (a - xf) * np.sign(step)
    return float(max(0.0, beyond.max()) / abs(step))


def sprung_mass_from_record(
    zs_m,
    zu_m,
    fs_hz: float,
    tyre_force_dynamic_n,
    static_tyre_force_n: float,
    g_mps2: float = G_MPS2,
) -> tuple[float, float]:
    """Estimate the sprung mass m2 of a quarter car from its record.

    The tyre force carries the momentum rate of both masses,
    ``F_dyn = m1 zu'' + m2 zs''`` with ``m1 + m2 = M = F_stat / g``.  Integrated twice
    (trapezoid rule) this reads ``II F_dyn - M zu = m2 (zs - zu) + c0 + c1 t``, which is
    solved for ``m2, c0, c1`` by least squares; no numerical differentiation is involved.
    Returns ``(m2_kg, r2)``, ``r2`` the coefficient of determination of the fit; trust the
    estimate only for ``r2`` close to 1 (it drops when other forces act on the wheel,
    e.g. a wheel-fixed actuator, or when a column is filtered or resampled).
    """
    from scipy.integrate import cumulative_trapezoid

    zs = _arr(zs_m, "zs")
    zu = _arr(zu_m, "zu")
    fd = _arr(tyre_force_dynamic_n, "dynamic_tyre_force")
    if not (zs.size == zu.size == fd.size):
        raise ValueError("zs, zu and the tyre force must have the same length")
    total_mass = float(static_tyre_force_n) / g_mps2
    dt = 1.0 / fs_hz
    ii = cumulative_trapezoid(cumulative_trapezoid(fd, dx=dt, initial=0.0), dx=dt, initial=0.0)
    y = ii - total_mass * zu
    t = np.arange(zs.size) * dt
    design = np.column_stack([zs - zu, np.ones_like(t), t])
    sol, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ sol
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else 0.0
    return float(sol[0]), r2
