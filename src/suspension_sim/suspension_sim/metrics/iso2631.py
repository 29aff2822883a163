"""Whole-body vibration evaluation after ISO 2631-1:1997.

Frequency weightings (ISO 2631-1:1997, 6.4 and Annex A; parameters as tabulated in
ISO 8041-1:2017, Table B.1), the basic evaluation method (weighted r.m.s., 6.1), the
additional methods (running r.m.s. and MTVV, 6.3.1; VDV, 6.3.2), the crest factor and the
test of 6.2.1, and the vibration total value (6.5).

The weightings are realised digitally as a cascade of second-order sections obtained by the
bilinear transform of the analogue definition.  Because the bilinear transform compresses
the frequency axis (``Omega = 2 fs tan(omega / 2 fs)``), a filter designed at 500 Hz would
be about 9 % off at 80 Hz.  The signal is therefore band-limited-interpolated to an internal
rate of at least :data:`INTERNAL_RATE_HZ` before filtering and decimated back (the weighted
signal is band-limited to the input Nyquist frequency, so plain decimation is exact).  The
gain then stays within 1 % of the analogue definition from 0.5 Hz to 80 Hz for every input
rate of 500 Hz and above (``tests/test_metrics_iso2631.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from suspension_sim.metrics.record import MIN_DURATION_S as MIN_DURATION_S
from suspension_sim.metrics.record import check_weighting_duration
from suspension_sim.metrics.record import sampling_rate as sampling_rate

#: Internal filtering rate, Hz.  At 8 kHz the bilinear warping at 80 Hz is 0.03 %.
INTERNAL_RATE_HZ = 8000.0
#: High-rate samples filtered per block in :func:`apply_weighting`.
_BLOCK_SAMPLES = 1 << 20

#: Frequency range of ISO 2631-1:1997 for health, comfort and perception (clause 1), Hz.
FREQUENCY_RANGE_HZ = (0.5, 80.0)

#: Integration time of the running r.m.s. for the MTVV (ISO 2631-1:1997, 6.3.1.1), s.
RUNNING_RMS_TAU_S = 1.0

#: Crest factor up to which the basic method is normally sufficient (ISO 2631-1:1997, 6.2.1).
CREST_FACTOR_LIMIT = 9.0
#: MTVV / a_w ratio above which the additional methods are used (ISO 2631-1:1997, 6.3.3).
MTVV_RATIO_LIMIT = 1.5
#: VDV / (a_w T^(1/4)) ratio above which the additional methods are used (6.3.3).
VDV_RATIO_LIMIT = 1.75

#: Recommended minimum measurement durations (ISO 2631-1:1997, 5.5, note): 108 s for a lower
#: limiting frequency of 1 Hz and 227 s for 0.5 Hz (3 dB error at 90 % confidence, 1/3-octave
#: analysis).
RECOMMENDED_DURATION_1HZ_S = 108.0
RECOMMENDED_DURATION_05HZ_S = 227.0


#: Axis multiplying factors (ISO 2631-1:1997, 7.2.3 health and 8.2.2 comfort, seated person,
#: seat surface; rotational factors for comfort in m/rad).
AXIS_FACTORS = {
    "health": {"x": 1.4, "y": 1.4, "z": 1.0},
    "comfort": {"x": 1.0, "y": 1.0, "z": 1.0, "rx": 0.63, "ry": 0.4, "rz": 0.2},
}


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of one ISO 2631-1 frequency weighting (ISO 8041-1:2017, Table B.1).

    Frequencies in Hz; ``None`` where the weighting has no such stage.  ``k`` is the overall
    gain factor (1 for all weightings here).
    """

    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float | None
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    q1: float = 1.0 / math.sqrt(2.0)
    q2: float = 1.0 / math.sqrt(2.0)
    k: float = 1.0


#: ISO 2631-1:1997 Tables 3 and 4 / Annex A; ISO 8041-1:2017 Table B.1.
#: ``k``: vertical (z) seated, standing, recumbent; ``d``: horizontal (x, y);
#: ``c``: seat back (x); ``e``: rotational (roll, pitch, yaw) for comfort.
WEIGHTINGS: dict[str, WeightingParameters] = {
    "k": WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "d": WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
    "c": WeightingParameters(0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None),
    "e": WeightingParameters(0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None),
}


def _params(name: str) -> WeightingParameters:
    key = str(name).lower().removeprefix("w")
    if key not in WEIGHTINGS:
        raise ValueError(
            f"weighting {name!r} is not known (allowed: {', '.join('W' + k for k in WEIGHTINGS)})"
        )
    return WEIGHTINGS[key]


def weighting_sections(name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """Analogue second-order sections of a weighting, ``(b, a)`` in descending powers of s.

    ISO 2631-1:1997, Annex A, eqs. A.1 to A.4: band-limiting high pass ``Hh``, low pass
    ``Hl``, acceleration-velocity transition ``Ht`` and upward step ``Hs``; ``Hs`` carries the
    gain ``(w5 / w6)^2`` so that it tends to 1 at high frequency.
    """
    p = _params(name)
    w1, w2 = 2 * math.pi * p.f1, 2 * math.pi * p.f2
    sections = [
        # Hh = 1 / (1 + w1/(Q1 s) + (w1/s)^2) = s^2 / (s^2 + w1/Q1 s + w1^2)
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / p.q1, w1**2])),
        # Hl = 1 / (1 + s/(Q2 w2) + (s/w2)^2) = w2^2 / (s^2 + w2/Q2 s + w2^2)
        (np.array([0.0, 0.0, w2**2]), np.array([1.0, w2 / p.q2, w2**2])),
    ]
    if p.f3 is not None:
        w3, w4 = 2 * math.pi * p.f3, 2 * math.pi * p.f4
        # Ht = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)
        sections.append((np.array([0.0, w4**2 / w3, w4**2]), np.array([1.0, w4 / p.q4, w4**2])))
    if p.f5 is not None:
        w5, w6 = 2 * math.pi * p.f5, 2 * math.pi * p.f6
        # Hs = (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) * (w5/w6)^2
        num = np.array([1.0, w5 / p.q5, w5**2]) * (w6**2 / w5**2) * (w5**2 / w6**2)
        sections.append((num, np.array([1.0, w6 / p.q6, w6**2])))
    if p.k != 1.0:
        b, a = sections[0]
        sections[0] = (b * p.k, a)
    return sections


def weighting_response(name: str, f_hz) -> np.ndarray:
    """Complex analogue response ``H(j 2 pi f)`` of weighting ``name`` (ISO 2631-1, Annex A).

    Parameters
    ----------
    name : str
        ``"k"``, ``"d"``, ``"c"`` or ``"e"`` (``"Wk"`` etc. also accepted).
    f_hz : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray of complex, same shape as ``f_hz``.  ``abs()`` of it is the weighting factor
    tabulated in ISO 2631-1:1997, Table 3 (Wk at 1 Hz: 0.482).
    """
    f = np.asarray(f_hz, dtype=float)
    s = 2j * math.pi * f
    h = np.ones_like(s)
    for b, a in weighting_sections(name):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h


def weighting_gain(name: str, f_hz) -> np.ndarray:
    """Magnitude ``|W(f)|`` of the analogue weighting (dimensionless; ``rad^-1`` for ``We``)."""
    return np.abs(weighting_response(name, f_hz))


def _oversampling_factor(fs_hz: float) -> int:
    return max(1, math.ceil(INTERNAL_RATE_HZ / fs_hz))


def weighting_sos(name: str, fs_hz: float) -> np.ndarray:
    """Digital second-order sections of a weighting at sampling rate ``fs_hz``.

    Bilinear transform of each analogue section of :func:`weighting_sections` (no
    prewarping), ``scipy.signal.bilinear``.  Accurate to 1 % up to 80 Hz only where
    ``fs_hz`` is at least about 4 kHz; :func:`apply_weighting` takes care of that by
    oversampling.  Returns an ``(n_sections, 6)`` array for ``scipy.signal.sosfilt``.
    """
    if not fs_hz > 0:
        raise ValueError(f"fs_hz: {fs_hz!r} is not allowed (must be > 0)")
    rows = []
    for b, a in weighting_sections(name):
        bz, az = signal.bilinear(b, a, fs=fs_hz)
        bz = np.pad(bz, (3 - len(bz), 0)) if len(bz) < 3 else bz
        rows.append(np.concatenate([bz / az[0], az / az[0]]))
    return np.array(rows)


def _interpolation_fir(factor: int) -> np.ndarray:
    # Kaiser-window low pass at the input Nyquist frequency; passband ripple well below
    # 0.1 % up to 0.7 of the input Nyquist frequency (80 Hz at 500 Hz is 0.32).
    numtaps = 40 * factor + 1
    return factor * signal.firwin(numtaps, 1.0 / factor, window=("kaiser", 10.0))


def apply_weighting(a, fs_hz: float, name: str = "k") -> np.ndarray:
    """Frequency-weighted acceleration ``a_w(t)`` (ISO 2631-1:1997, 6.4).

    Parameters
    ----------
    a : array_like, shape (n,)
        Unweighted acceleration, m/s^2 (rad/s^2 for ``We``), sampled at ``fs_hz``.
    fs_hz : float
        Sampling rate, Hz.  The gain is within 1 % of the analogue weighting from 0.5 Hz to
        80 Hz for ``fs_hz >= 500``.
    name : str
        Weighting, ``"k"``, ``"d"``, ``"c"`` or ``"e"``.

    Returns
    -------
    ndarray, shape (n,)
        Weighted acceleration at ``fs_hz``, m/s^2 (rad/s^2 for ``We``; multiply by the axis
        factor in m/rad to get m/s^2).

    Notes
    -----
    The record is interpolated to ``L fs_hz >= INTERNAL_RATE_HZ`` with a zero-phase
    Kaiser-window FIR (``scipy.signal.upfirdn``), filtered with :func:`weighting_sos` at
    that rate (``scipy.signal.sosfilt``, zero initial state, i.e. the record starts from
    rest), and every ``L``-th sample is kept.
    """
    x = np.asarray(a, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"a: must be 1-D, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("a: contains NaN or inf")
    check_weighting_duration(x.size, fs_hz)
    factor = _oversampling_factor(fs_hz)
    sos = weighting_sos(name, fs_hz * factor)
    if factor == 1:
        return signal.sosfilt(sos, x)
    h = _interpolation_fir(factor)
    delay = (h.size - 1) // 2
    # Blocks of input samples, each interpolated with enough neighbours that the block's
    # high-rate samples are exactly those of interpolating the whole record; the filter state
    # is carried over, so the result does not depend on the block size (memory stays bounded
    # for hour-long records).
    margin = h.size // factor + 2
    block = max(_BLOCK_SAMPLES // factor, 4 * margin)
    zi = np.zeros((sos.shape[0], 2))
    out = np.empty_like(x)
    for i0 in range(0, x.size, block):
        i1 = min(i0 + block, x.size)
        j0 = max(i0 - margin, 0)
        j1 = min(i1 + margin, x.size)
        up = signal.upfirdn(h, x[j0:j1], up=factor)
        start = (i0 - j0) * factor + delay
        seg = up[start : start + (i1 - i0) * factor]
        y, zi = signal.sosfilt(sos, seg, zi=zi)
        out[i0:i1] = y[::factor]
    return out


#: Whole-body signal-burst test of ISO 8041-1:2017, Table 6: angular frequency (rad/s), time
#: of the first burst (s), repeat time (s) and record length (s).
BURST_TEST_WBV = {"omega_rad_s": 100.0, "start_s": 1.0, "repeat_s": 10.0, "duration_s": 60.0}


def iso8041_sawtooth_burst(
    cycles: int | None,
    fs_hz: float,
    amplitude: float = 1.0,
    omega_rad_s: float = BURST_TEST_WBV["omega_rad_s"],
    start_s: float = BURST_TEST_WBV["start_s"],
    repeat_s: float = BURST_TEST_WBV["repeat_s"],
    duration_s: float = BURST_TEST_WBV["duration_s"],
) -> np.ndarray:
    """Saw-tooth signal bursts of the ISO 8041-1:2017 MTVV/VDV test (Table 6), m/s^2.

    Each cycle of period ``T = 2 pi / omega`` starts at zero, rises linearly to
    ``+amplitude`` at ``T/2``, drops to ``-amplitude`` and rises back to zero at ``T``
    (zero mean, no step at the burst's ends).  A burst of ``cycles`` whole cycles starts at
    ``start_s`` and repeats every ``repeat_s`` over ``duration_s``; ``cycles=None`` gives
    the continuous saw-tooth over the whole record.  Through ``Wk`` at 1 kHz this
    reproduces the indications of ISO 8041-1:2017 Table 8 (r.m.s., VDV, linear and
    exponential MTVV) within 0.7 % (``tests/test_metrics_iso2631.py``).

    Returns
    -------
    ndarray of shape ``(round(duration_s * fs_hz),)``, sampled at ``t = i / fs_hz``.
    """
    if fs_hz <= 0:
        raise ValueError(f"fs_hz: {fs_hz!r} is not allowed (must be > 0)")
    if cycles is not None and (int(cycles) != cycles or cycles < 1):
        raise ValueError(f"cycles: {cycles!r} is not allowed (a whole number >= 1, or None)")
    t = np.arange(int(round(duration_s * fs_hz))) / fs_hz
    period = 2.0 * math.pi / omega_rad_s
    if cycles is None:
        since = t
        on = np.ones(t.shape, dtype=bool)
    else:
        since = np.where(t >= start_s, (t - start_s) % repeat_s, -1.0)
        on = (since >= 0.0) & (since < cycles * period)
    phase = (since / period) % 1.0
    wave = np.where(phase < 0.5, 2.0 * phase, 2.0 * phase - 2.0)
    return np.where(on, amplitude * wave, 0.0)


def rms(x) -> float:
    """Root mean square of a sampled signal, ``sqrt(mean(x^2))`` (ISO 2631-1:1997, eq. 1)."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def running_rms(aw, fs_hz: float, tau_s: float = RUNNING_RMS_TAU_S, method: str = "linear"):
    """Running r.m.s. of a weighted acceleration (ISO 2631-1:1997, 6.3.1, eqs. 2 and 3).

    ``linear``: ``sqrt(1/tau int_{t-tau}^{t} aw^2 dt)`` (eq. 2; over the first ``tau`` the
    window holds the record from its start, the signal taken as zero before it).
    ``exponential``: ``sqrt(1/tau int_{-inf}^{t} aw^2 exp((s - t)/tau) ds)`` (eq. 3),
    evaluated exactly for a piecewise-constant ``aw^2``.

    Returns an array of the same length as ``aw`` (m/s^2).
    """
    x2 = np.asarray(aw, dtype=float) ** 2
    dt = 1.0 / fs_hz
    if tau_s <= 0:
        raise ValueError(f"tau_s: {tau_s!r} is not allowed (must be > 0)")
    if method == "linear":
        n = max(1, int(round(tau_s * fs_hz)))
        c = np.concatenate([[0.0], np.cumsum(x2)])
        idx = np.arange(1, x2.size + 1)
        s = c[idx] - c[np.maximum(idx - n, 0)]
        return np.sqrt(np.maximum(s, 0.0) * dt / tau_s)
    if method == "exponential":
        decay = math.exp(-dt / tau_s)
        y = signal.lfilter([1.0 - decay], [1.0, -decay], x2)
        return np.sqrt(np.maximum(y, 0.0))
    raise ValueError(f"method: {method!r} is not allowed (must be 'linear' or 'exponential')")


def mtvv(aw, fs_hz: float, tau_s: float = RUNNING_RMS_TAU_S, method: str = "linear") -> float:
    """Maximum transient vibration value, max of :func:`running_rms` (ISO 2631-1, eq. 4), m/s^2."""
    return float(np.max(running_rms(aw, fs_hz, tau_s, method)))


def vibration_dose_value(aw, fs_hz: float) -> float:
    """Fourth-power vibration dose value ``(int aw^4 dt)^(1/4)`` (ISO 2631-1:1997, eq. 5).

    Units m/s^1.75.  For a sine of amplitude ``A`` over a whole number of periods lasting
    ``T``: ``A (3 T / 8)^(1/4)``.
    """
    x = np.asarray(aw, dtype=float)
    return float((np.sum(x**4) / fs_hz) ** 0.25)


def crest_factor(aw) -> float:
    """Crest factor, ``max|aw| / rms(aw)`` of the weighted signal (ISO 2631-1:1997, 6.2.1)."""
    x = np.asarray(aw, dtype=float)
    r = rms(x)
    return float(np.max(np.abs(x)) / r) if r > 0 else float("nan")


def basic_method_check(aw, fs_hz: float) -> dict:
    """Whether the basic r.m.s. method suffices (ISO 2631-1:1997, 6.2.1 and 6.3.3).

    Returns a dict with ``crest_factor``, ``mtvv_ratio`` (MTVV / a_w, linear 1 s),
    ``vdv_ratio`` (VDV / (a_w T^(1/4))), and ``sufficient``: ``True`` unless the crest factor
    exceeds 9, or MTVV / a_w exceeds 1.5, or VDV / (a_w T^(1/4)) exceeds 1.75.
    """
    x = np.asarray(aw, dtype=float)
    a = rms(x)
    duration = x.size / fs_hz
    cf = crest_factor(x)
    if a > 0:
        mr = mtvv(x, fs_hz) / a
        vr = vibration_dose_value(x, fs_hz) / (a * duration**0.25)
    else:
        mr = vr = float("nan")
    sufficient = not (cf > CREST_FACTOR_LIMIT or mr > MTVV_RATIO_LIMIT or vr > VDV_RATIO_LIMIT)
    return {
        "crest_factor": cf,
        "mtvv_ratio": mr,
        "vdv_ratio": vr,
        "sufficient": bool(sufficient),
    }


def vibration_total_value(aw_by_axis: dict, purpose: str = "comfort") -> float:
    """Vibration total value ``sqrt(sum (k_i a_wi)^2)`` (ISO 2631-1:1997, 6.5).

    Parameters
    ----------
    aw_by_axis : dict
        Weighted r.m.s. values by axis, m/s^2: any of ``"x"``, ``"y"``, ``"z"`` (Wd, Wd, Wk)
        and, for comfort, ``"rx"``, ``"ry"``, ``"rz"`` (roll, pitch, yaw, We, rad/s^2).
    purpose : str
        ``"health"`` (seated: k = 1.4, 1.4, 1; ISO 2631-1:1997, 7.2.3) or ``"comfort"``
        (seat surface: k = 1, 1, 1; rotational 0.63, 0.4, 0.2 m/rad; 8.2.2).
    """
    if purpose not in AXIS_FACTORS:
        raise ValueError(f"purpose: {purpose!r} is not allowed (must be 'health' or 'comfort')")
    factors = AXIS_FACTORS[purpose]
    total = 0.0
    for axis, value in aw_by_axis.items():
        if axis not in factors:
            raise ValueError(
                f"axis {axis!r} is not allowed for {purpose} (allowed: {', '.join(factors)})"
            )
        total += (factors[axis] * float(value)) ** 2
    return math.sqrt(total)
