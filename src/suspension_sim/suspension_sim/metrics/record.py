"""What a record must be for the metrics: uniformly sampled, and long enough for the ISO
2631-1 weighting. numpy only, so that a caller can check a record without importing scipy."""

from __future__ import annotations

import math

import numpy as np

#: Shortest record the weighting accepts, s: one period of the lowest frequency of the
#: standard's range (0.5 Hz); below it the 0.4 Hz band-limiting high pass has not settled
#: and no r.m.s. over the range is defined.
MIN_DURATION_S = 2.0


def sampling_rate(t_s) -> float:
    """Sampling rate of a uniformly sampled time vector, Hz (raises ``ValueError`` if not)."""
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t: needs at least 2 samples, got shape {t.shape}")
    dt = np.diff(t)
    if not np.all(np.isfinite(t)):
        raise ValueError("t: contains NaN or inf")
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise ValueError(
            f"t: must increase strictly; t[{i + 1}] = {t[i + 1]!r} follows t[{i}] = {t[i]!r}"
        )
    mean_dt = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(dt - mean_dt)) > 1e-3 * mean_dt:
        raise ValueError(
            f"t: sampling is not uniform (dt from {dt.min()!r} to {dt.max()!r} s); "
            "resample to a constant step first"
        )
    return 1.0 / mean_dt


def check_weighting_duration(n_samples: int, fs_hz: float) -> None:
    """Raise ``ValueError`` when ``n_samples`` at ``fs_hz`` are shorter than
    :data:`MIN_DURATION_S` (ISO 2631-1:1997 weighting, :mod:`.iso2631`)."""
    duration = n_samples / fs_hz
    if duration < MIN_DURATION_S:
        raise ValueError(
            f"record of {n_samples} samples ({duration:.3g} s at {fs_hz:.6g} Hz) is too short for "
            f"the frequency weighting: at least {MIN_DURATION_S:g} s "
            f"({math.ceil(MIN_DURATION_S * fs_hz)} samples) are needed"
        )
