"""ISO 8608:2016 road classes, displacement PSD forms and harmonic superposition.

The vertical displacement PSD of a road (one-sided, per cycle/m) is (ISO 8608, 5.3)

    Gd(n) = Gd(n0) (n / n0)^(-w),    n0 = 0.1 cycles/m, waviness w = 2,

with the class table of ISO 8608 (Gd(n0) in 1e-6 m^3; lower bound / geometric
mean / upper bound): A -/16/32, B 32/64/128, C 128/256/512, D 512/1024/2048,
E 2048/4096/8192, F 8192/16384/32768, G 32768/65536/131072, H 131072/262144/-.
The angular form Gd(Omega) = Gd(n) / (2 pi) at Omega = 2 pi n is tabulated at
Omega0 = 1 rad/m: A 1, B 4, C 16, ... (1e-6 m^3); the exact conversion gives
1.005e-6 m^3 for class A with w = 2 (ISO rounds it).

Generated profiles use the geometric mean of a class, never its upper bound (a
known slip of some published generators).

References
----------
ISO 8608:2016, Mechanical vibration - Road surface profiles - Reporting of measured data.
Verros, Natsiavas and Papadimitriou 2005 (Verros et al. 2005), section 3, eqs. 5-7: power-law
and two-slope spectra, spectral representation with random phases (Shinozuka 1972).
Dodds and Robson 1973, J. Sound Vib. 31(2), 175-183: the two-slope form (n1 = 2, n2 = 1.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

#: Reference spatial frequency of ISO 8608, cycles/m.
N0_CPM = 0.1
#: Reference angular spatial frequency of ISO 8608, rad/m.
OMEGA0_RADPM = 1.0
#: Default band of generated roads: shortest and longest wavelength, m (Klockiewicz et al. 2019,
#: 2.3).
WAVELENGTH_MIN_M = 0.2
WAVELENGTH_MAX_M = 90.0

CLASS_LETTERS = "ABCDEFGH"


@dataclass(frozen=True)
class RoadClass:
    """One ISO 8608 class: Gd(n0) bounds and geometric mean, m^3 (n0 = 0.1 cycles/m)."""

    letter: str
    gd_n0_lower_m3: float  # 0 for class A
    gd_n0_mean_m3: float
    gd_n0_upper_m3: float  # inf for class H

    @property
    def gd_omega0_mean_m3(self) -> float:
        """Geometric mean in the angular form at Omega0 = 1 rad/m (w = 2), m^3."""
        return gd_n0_to_gd_omega0(self.gd_n0_mean_m3, 2.0)


#: ISO 8608 class table (Gd(n0), m^3).
ISO8608_CLASSES: dict[str, RoadClass] = {
    letter: RoadClass(
        letter,
        0.0 if i == 0 else 16e-6 * 4.0**i / 2.0,
        16e-6 * 4.0**i,
        math.inf if i == 7 else 16e-6 * 4.0**i * 2.0,
    )
    for i, letter in enumerate(CLASS_LETTERS)
}


def road_class(letter: str) -> RoadClass:
    """The :class:`RoadClass` of ``letter`` ("A" .. "H", any case)."""
    key = str(letter).strip().upper()
    if key not in ISO8608_CLASSES:
        raise ValueError(
            f"road 'class': {letter!r} is not allowed (must be an ISO 8608 class A to H)"
        )
    return ISO8608_CLASSES[key]


def classify_gd_n0(gd_n0_m3: float) -> str:
    """ISO 8608 class whose Gd(n0) range ``[lower, upper)`` holds ``gd_n0_m3``."""
    if not (math.isfinite(gd_n0_m3) and gd_n0_m3 > 0):
        raise ValueError(f"road 'gd': {gd_n0_m3!r} is not allowed (must be a number > 0 m^3)")
    for rc in ISO8608_CLASSES.values():
        if gd_n0_m3 < rc.gd_n0_upper_m3:
            return rc.letter
    return "H"


def gd_n0_to_gd_omega0(gd_n0_m3: float, waviness: float = 2.0) -> float:
    """Gd(Omega0) at Omega0 = 1 rad/m from Gd(n0) at n0 = 0.1 cycles/m (ISO 8608, 5.3).

    ``Gd(Omega) = Gd(n) / (2 pi)`` at ``Omega = 2 pi n`` (equal variance per band).
    """
    n = OMEGA0_RADPM / (2.0 * math.pi)
    return gd_n0_m3 * (n / N0_CPM) ** (-waviness) / (2.0 * math.pi)


def psd_displacement_iso(n_cpm, gd_n0_m3: float, waviness: float = 2.0) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n) = Gd(n0) (n/n0)^-w`` in m^3 (per cycle/m).

    ``n_cpm`` in cycles/m (> 0); Verros et al. 2005 eq. 5 in spatial frequency.
    """
    n = np.asarray(n_cpm, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return gd_n0_m3 * (n / N0_CPM) ** (-waviness)


def psd_displacement_two_slope(
    n_cpm,
    gd_n0_m3: float,
    n1: float = 2.0,
    n2: float = 1.5,
    n_break_cpm: float = N0_CPM,
) -> np.ndarray:
    """Two-slope displacement PSD (Verros et al. 2005 eq. 6, Dodds and Robson 1973), m^3.

    ``Gd(n) = Gd(n0) (n/nb)^-n1`` for ``n <= nb`` and ``Gd(n0) (n/nb)^-n2`` above,
    with the break ``nb`` at n0 = 0.1 cycles/m by default (the reference frequency of
    ISO 8608; Verros et al. 2005 writes its reference frequency as 1/(2 pi), see docs/roads.md).
    """
    n = np.asarray(n_cpm, dtype=np.float64)
    with np.errstate(divide="ignore"):
        r = n / n_break_cpm
        return gd_n0_m3 * np.where(r <= 1.0, r ** (-n1), r ** (-n2))


@dataclass(frozen=True)
class RoadSpectrum:
    """A road displacement PSD: ISO 8608 power law or the two-slope form.

    Attributes
    ----------
    gd_n0_m3 : float
        Gd(n0) at n0 = 0.1 cycles/m (at the break for ``form="two_slope"``), m^3.
    waviness : float
        w of the ISO form, or n1 (below the break) of the two-slope form.
    form : str
        ``"iso"`` or ``"two_slope"``.
    waviness_high : float
        n2 of the two-slope form (above the break).
    """

    gd_n0_m3: float
    waviness: float = 2.0
    form: str = "iso"
    waviness_high: float = 1.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.gd_n0_m3) and self.gd_n0_m3 > 0):
            raise ValueError(
                f"road 'gd': {self.gd_n0_m3!r} is not allowed (must be a number > 0 m^3)"
            )
        for name, w in (("w", self.waviness), ("n2", self.waviness_high)):
            if not (math.isfinite(w) and 0.5 <= w <= 4.0):
                raise ValueError(
                    f"road '{name}': {w!r} is not allowed (waviness must be between 0.5 and 4)"
                )
        if self.form not in ("iso", "two_slope"):
            raise ValueError(
                f"road 'psd': {self.form!r} is not allowed (must be 'iso' or 'two_slope')"
            )

    def psd(self, n_cpm) -> np.ndarray:
        """Gd(n) in m^3 at spatial frequencies ``n_cpm`` (cycles/m)."""
        if self.form == "iso":
            return psd_displacement_iso(n_cpm, self.gd_n0_m3, self.waviness)
        return psd_displacement_two_slope(n_cpm, self.gd_n0_m3, self.waviness, self.waviness_high)

    def waviness_at(self, n_cpm) -> np.ndarray:
        """Local log-log slope magnitude w(n) (constant for the ISO form)."""
        n = np.asarray(n_cpm, dtype=np.float64)
        if self.form == "iso":
            return np.full_like(n, self.waviness)
        return np.where(n <= N0_CPM, self.waviness, self.waviness_high)

    def variance(self, n_min_cpm: float, n_max_cpm: float) -> float:
        """Height variance in the band, ``integral of Gd(n) dn`` from n_min to n_max, m^2."""

        def power_integral(g0, nb, w, a, b):
            if b <= a:
                return 0.0
            if abs(w - 1.0) < 1e-12:
                return g0 * nb * math.log(b / a)
            return g0 * nb / (1.0 - w) * ((b / nb) ** (1.0 - w) - (a / nb) ** (1.0 - w))

        if self.form == "iso":
            return power_integral(self.gd_n0_m3, N0_CPM, self.waviness, n_min_cpm, n_max_cpm)
        low = power_integral(
            self.gd_n0_m3, N0_CPM, self.waviness, n_min_cpm, min(n_max_cpm, N0_CPM)
        )
        high = power_integral(
            self.gd_n0_m3, N0_CPM, self.waviness_high, max(n_min_cpm, N0_CPM), n_max_cpm
        )
        return low + high

    def bin_power(self, n_lo_cpm, n_hi_cpm) -> np.ndarray:
        """``integral of Gd(n) dn`` over each bin ``[n_lo, n_hi]`` (arrays), m^2.

        The power that the harmonic (or DFT bin) of that bin carries; summed over the
        bins of a band it equals :meth:`variance` exactly.
        """
        lo = np.asarray(n_lo_cpm, dtype=np.float64)
        hi = np.asarray(n_hi_cpm, dtype=np.float64)
        lo, hi = np.broadcast_arrays(lo, hi)

        def power(w, a, b):
            a = np.maximum(a, 1e-300)
            b = np.maximum(b, a)
            if abs(w - 1.0) < 1e-12:
                return self.gd_n0_m3 * N0_CPM * np.log(b / a)
            e = 1.0 - w
            return self.gd_n0_m3 * N0_CPM / e * ((b / N0_CPM) ** e - (a / N0_CPM) ** e)

        if self.form == "iso":
            return power(self.waviness, lo, hi)
        below = power(self.waviness, lo, np.minimum(hi, N0_CPM))
        above = power(self.waviness_high, np.maximum(lo, N0_CPM), hi)
        return below + above

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def class_spectrum(letter: str, waviness: float = 2.0) -> RoadSpectrum:
    """ISO form at the geometric mean Gd(n0) of class ``letter``."""
    return RoadSpectrum(road_class(letter).gd_n0_mean_m3, waviness)


def check_band(
    wavelength_min_m: float, wavelength_max_m: float, dx_m: float
) -> tuple[float, float]:
    """Validate a wavelength band against a sample spacing; returns ``(n_min, n_max)`` cycles/m.

    The shortest wavelength must be at least two samples long (Nyquist: ``lmin >= 2 dx``).
    """
    lmin, lmax = float(wavelength_min_m), float(wavelength_max_m)
    if not (math.isfinite(lmin) and lmin > 0):
        raise ValueError(f"road 'lmin': {wavelength_min_m!r} is not allowed (must be > 0 m)")
    if not (math.isfinite(lmax) and lmax > lmin):
        raise ValueError(
            f"road 'lmax': {wavelength_max_m!r} is not allowed (must be > lmin = {lmin:g} m)"
        )
    if lmin < 2.0 * dx_m * (1.0 - 1e-12):
        raise ValueError(
            f"road 'lmin': {lmin:g} m is not allowed with dx = {dx_m:g} m (the grid carries "
            f"wavelengths down to 2 dx = {2 * dx_m:g} m only: raise lmin or lower dx)"
        )
    return 1.0 / lmax, 1.0 / lmin


def bin_powers(spectrum: RoadSpectrum, nk_cpm: np.ndarray, n_min: float, n_max: float):
    """Power of each DFT bin ``k`` (centre ``n_k = k dn``, width ``dn``) inside the band, m^2.

    ``P_k = integral of Gd(n) dn`` over ``[n_k - dn/2, n_k + dn/2]`` clipped to
    ``[n_min, n_max]`` and to the last bin's centre (Nyquist); ``P_0 = 0``. With these
    powers the variance of a generated road is the integral of its PSD over the band
    exactly; point values ``Gd(n_k) dn`` (Verros et al. 2005 eq. 7 taken literally)
    fall a few % short for ``w = 2`` because the PSD is steepest at the long-wavelength
    edge, where the bins are coarsest.
    """
    nk = np.asarray(nk_cpm, dtype=np.float64)
    dn = nk[1] - nk[0]
    lo = np.clip(nk - dn / 2.0, n_min, n_max)
    hi = np.clip(np.minimum(nk + dn / 2.0, nk[-1]), n_min, n_max)
    power = np.where(hi > lo, spectrum.bin_power(lo, np.maximum(hi, lo)), 0.0)
    power[0] = 0.0
    return power


def harmonic_profiles(
    spectrum: RoadSpectrum,
    length_m: float,
    dx_m: float,
    seed: int = 0,
    n_profiles: int = 1,
    wavelength_min_m: float = WAVELENGTH_MIN_M,
    wavelength_max_m: float = WAVELENGTH_MAX_M,
    n_tracks: int = 1,
    track_width_m: float = 1.5,
) -> tuple[np.ndarray, np.ndarray]:
    """Random profiles by harmonic superposition (Verros et al. 2005 eq. 7), via inverse FFT.

    ``z(x) = sum_k A_k cos(2 pi n_k x + phi_k)`` with ``n_k = k / L``,
    ``A_k = sqrt(2 P_k)``, ``P_k ~ Gd(n_k) dn`` the power of the harmonic's bin
    (:func:`bin_powers`), ``dn = 1/L`` and ``phi_k`` uniform on [0, 2 pi), over the
    harmonics inside the band; evaluated at ``x_i = i dx`` for
    ``i = 0 .. N-1`` with ``N = round(L / dx)`` by one real inverse FFT per profile
    (the profile is periodic with period ``L``). Same arguments, same heights, bit
    for bit. A second track takes the coherence of :func:`road_publisher.tracks.
    isotropic_coherence`: ``A_k (gamma e^{i phi_k} + sqrt(1 - gamma^2) e^{i psi_k})``.

    Returns
    -------
    x : ndarray, shape (N,)
        Distances, m.
    z : ndarray, shape (n_profiles, n_tracks, N)
        Heights, m.
    """
    from .road import check_dx, check_tracks
    from .tracks import isotropic_coherence

    dx_m = check_dx(dx_m)
    n_tracks = check_tracks(n_tracks)
    if not (math.isfinite(length_m) and length_m > 0):
        raise ValueError(f"road 'length': {length_m!r} is not allowed (must be > 0 m)")
    n_min, n_max = check_band(wavelength_min_m, wavelength_max_m, dx_m)
    n = _n_points(length_m, dx_m, wavelength_max_m, n_profiles)
    period = n * dx_m
    k = np.arange(n // 2 + 1)
    nk = k / period
    power = bin_powers(spectrum, nk, n_min, n_max)
    inband = power > 0
    amp = np.sqrt(2.0 * power)
    # irfft weights: x_i = (1/N) [X_0 + 2 sum Re(X_k e^{..}) + X_{N/2} (-1)^i]
    weight = np.full(k.size, n / 2.0)
    if n % 2 == 0:
        weight[-1] = n  # Nyquist harmonic: A cos(pi i + phi) = A cos(phi) (-1)^i
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=(n_profiles, n_tracks, k.size))
    coeff = amp * weight * np.exp(1j * phases[:, 0])
    out = np.empty((n_profiles, n_tracks, n))
    out[:, 0] = _irfft_real_nyquist(coeff, n)
    if n_tracks == 2:
        gamma = np.zeros(k.size)
        gamma[inband] = isotropic_coherence(
            nk[inband], track_width_m, spectrum.waviness_at(nk[inband])
        )
        out[:, 1] = _irfft_real_nyquist(amp * weight * _coherent_mix(gamma, phases), n)
    return np.arange(n) * dx_m, out


def _n_points(length_m: float, dx_m: float, wavelength_max_m: float, n_profiles) -> int:
    """Points of a profile of ``length_m`` (at least the longest wavelength), checked."""
    n = int(round(length_m / dx_m))
    if n * dx_m < wavelength_max_m:
        raise ValueError(
            f"road 'length': {length_m!r} m is not allowed (must be at least the longest "
            f"wavelength lmax = {wavelength_max_m:g} m)"
        )
    if not (isinstance(n_profiles, int) and n_profiles >= 1):
        raise ValueError(f"road 'n_profiles': {n_profiles!r} is not allowed (must be >= 1)")
    return n


def _coherent_mix(gamma: np.ndarray, phases: np.ndarray) -> np.ndarray:
    """``gamma e^{i phi} + sqrt(1 - gamma^2) e^{i psi}``: the second track's harmonics with
    coherence ``gamma`` to the first (phases ``phi = phases[:, 0]``, ``psi = phases[:, 1]``)."""
    return gamma * np.exp(1j * phases[:, 0]) + np.sqrt(1.0 - gamma**2) * np.exp(1j * phases[:, 1])


def _irfft_real_nyquist(coeff: np.ndarray, n: int) -> np.ndarray:
    c = coeff.copy()
    if n % 2 == 0:
        c[..., -1] = c[..., -1].real  # irfft ignores the imaginary part there
    return np.fft.irfft(c, n, axis=-1)


def class_profiles(
    letter: str,
    n_profiles: int,
    length_m: float = 1000.0,
    dx_m: float = 0.05,
    seed: int = 0,
    wavelength_min_m: float = WAVELENGTH_MIN_M,
    wavelength_max_m: float = WAVELENGTH_MAX_M,
) -> tuple[np.ndarray, np.ndarray]:
    """``n_profiles`` independent one-track profiles of an ISO 8608 class (Monte Carlo input).

    Harmonic superposition at the class's geometric mean, w = 2. Returns ``x`` (N,)
    and ``z`` (n_profiles, N) in m. 100 profiles of 1 km at dx = 0.05 m take about
    0.4 s on 2 cores.
    """
    x, z = harmonic_profiles(
        class_spectrum(letter),
        length_m,
        dx_m,
        seed,
        n_profiles,
        wavelength_min_m,
        wavelength_max_m,
    )
    return x, z[:, 0]
