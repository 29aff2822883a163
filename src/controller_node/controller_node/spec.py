"""Controller spec strings: ``NAME[,key=value...]`` -> a law id and its gains array.

A spec names a control law and optionally some of its gains, e.g.
``skyhook-onoff,c_min=300,c_max=4000``. Gains not given come from ``defaults``, a plain mapping
the caller derives from the vehicle (keys in :data:`DEFAULT_KEYS`). :meth:`Controller.spec`
writes every gain out, so that string reproduces the law anywhere, without defaults.

Every default is documented with the law (``docs/control.md``, ``LAWS[name].gains[i].derivation``).
A vehicle may store a law's own defaults (the tuned ones of ``ridelab tune``) under
``<law>.<gain>`` keys (:func:`stored_key`), e.g. ``skyhook-onoff.c_max``; they take precedence
over every formula default.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from . import law_layout as L

#: Keys of the ``defaults`` mapping that laws read, with meaning and unit. All are per corner
#: (for a half or full car: the sprung mass carried by one corner, that corner's spring, ...).
DEFAULT_KEYS: dict[str, str] = {
    "body_mass_kg": "sprung mass carried by one corner, kg",
    "unsprung_mass_kg": "unsprung (wheel) mass of one corner, kg",
    "k_spring_npm": "suspension spring stiffness, N/m",
    "k_tyre_npm": "tyre vertical stiffness, N/m",
    "c_passive_nspm": "passive damper coefficient, N s/m",
    "c_min_nspm": "lowest coefficient of the controllable damper, N s/m",
    "c_max_nspm": "highest coefficient of the controllable damper, N s/m",
    "csky_nspm": "optional preset sky-hook coefficient, N s/m",
    "c2_nspm": "optional preset passive coefficient of the ideal sky-hook model, N s/m",
    "cg_nspm": "optional preset ground-hook coefficient, N s/m",
    "c21_nspm": "optional preset lower coefficient of the dual-switch damper, N s/m",
    "c22_nspm": "optional preset upper coefficient of the dual-switch damper, N s/m",
}

#: The node's fallback vehicle: Verros et al. 2005's quarter car (Verros et al. 2005, Section 5.1:
#: m2 = 375 kg, m1 = 60 kg, k2 = 15 kN/m, k1 = 200 kN/m, c2 = 1425 N s/m) with a controllable
#: damper range of 300 .. 4000 N s/m (our choice; the paper gives c21, c22 only as curves).
FALLBACK_DEFAULTS: dict[str, float] = {
    "body_mass_kg": 375.0,
    "unsprung_mass_kg": 60.0,
    "k_spring_npm": 15000.0,
    "k_tyre_npm": 200000.0,
    "c_passive_nspm": 1425.0,
    "c_min_nspm": 300.0,
    "c_max_nspm": 4000.0,
}

#: Damping ratio of the body mode that the default sky-hook coefficient gives.
ZETA_SKY = 1.0
#: Damping ratio of the wheel-on-tyre mode that the default ground-hook coefficient gives.
ZETA_GROUND = 0.25
#: Default passive damper of the sky-hook laws, as a share of the vehicle's passive coefficient:
#: the sky-hook force takes over the body-mode damping, so the damper can be softer.
C2_SHARE = 0.5
#: Default sky-hook share of the hybrid law (comfort first).
HYBRID_ALPHA = 0.8
#: Default damper range of ADD and SH-ADD, as shares of the passive coefficient (inside the
#: damper's range): the full range makes the two-state laws chatter on an instant damper.
ADD_RANGE = (0.5, 2.0)
#: Damping ratio of the wheel mode (wheel between spring and tyre) at the ground-hook's
#: default ``c_max``: stiffer than that a two-state ground-hook raises the tyre load variation.
ZETA_WHEEL_MAX = 0.5

_SIGNALS = {"displacement": L.PID_SIGNAL_DISPLACEMENT, "velocity": L.PID_SIGNAL_VELOCITY}


def _get(defaults: Mapping[str, float], key: str) -> float:
    """Defaults value ``key`` as a float (KeyError when absent)."""
    raw = defaults[key]
    try:
        value = float(raw)
    except (TypeError, ValueError):
        raise ValueError(f"controller defaults '{key}': {raw!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"controller defaults '{key}': {raw!r} is not allowed (must be finite)")
    return value


def _preset(key: str) -> Callable[[Mapping[str, float]], float]:
    return lambda d: _get(d, key)


def _preset_or(key: str, fallback: Callable[[Mapping[str, float]], float]):
    return lambda d: _get(d, key) if key in d else fallback(d)


def _csky(d: Mapping[str, float]) -> float:
    return 2.0 * ZETA_SKY * math.sqrt(_get(d, "k_spring_npm") * _get(d, "body_mass_kg"))


def _cg(d: Mapping[str, float]) -> float:
    return 2.0 * ZETA_GROUND * math.sqrt(_get(d, "k_tyre_npm") * _get(d, "unsprung_mass_kg"))


def _omega_body(d: Mapping[str, float]) -> float:
    return math.sqrt(_get(d, "k_spring_npm") / _get(d, "body_mass_kg"))


@dataclass(frozen=True)
class GainSpec:
    """One gain of a law: spec key, position, unit, range and how its default is derived."""

    key: str
    index: int
    unit: str
    doc: str
    derivation: str
    default: Callable[[Mapping[str, float]], float] = field(repr=False)
    lo: float = 0.0
    hi: float = math.inf
    lo_open: bool = False
    choices: Mapping[str, int] | None = None

    def check(self, law: str, value: float, raw: object) -> None:
        """Raise ValueError unless ``value`` is allowed."""
        where = f"controller '{law}' gain '{self.key}'"
        if self.choices is not None:
            if value not in self.choices.values():
                allowed = ", ".join(f"{k} ({v})" for k, v in self.choices.items())
                raise ValueError(f"{where}: {raw!r} is not allowed (must be one of {allowed})")
            return
        unit = f" {self.unit}" if self.unit else ""
        ok = math.isfinite(value) and value <= self.hi
        ok = ok and (value > self.lo if self.lo_open else value >= self.lo)
        if not ok:
            low = f"> {self.lo:g}" if self.lo_open else f">= {self.lo:g}"
            rng = f"finite and {low}" if self.hi == math.inf else f"{low} and <= {self.hi:g}"
            raise ValueError(f"{where}: {raw!r} is not allowed (must be {rng}{unit})")

    def format(self, value: float) -> str:
        """Value as written in a canonical spec (shortest exact round trip)."""
        if self.choices is not None:
            return next(k for k, v in self.choices.items() if v == value)
        text = repr(float(value))
        return text[:-2] if text.endswith(".0") else text


@dataclass(frozen=True)
class LawSpec:
    """A control law as the spec parser knows it."""

    name: str
    law_id: int
    mode: int
    source: str
    summary: str
    gains: tuple[GainSpec, ...]


def _damper_limit(name: str, index: int, summary: str, **kwargs) -> GainSpec:
    """``c_min`` or ``c_max``, by default the vehicle's ``<name>_nspm``."""
    key = f"{name}_nspm"
    return GainSpec(name, index, "N s/m", summary, f"vehicle '{key}'", _preset(key), **kwargs)


def _c_min(index: int = L.G_C_MIN) -> GainSpec:
    return _damper_limit("c_min", index, "lowest coefficient commanded")


def _c_max(index: int = L.G_C_MAX) -> GainSpec:
    return _damper_limit("c_max", index, "highest coefficient commanded", lo_open=True)


def _csky_gain(index: int) -> GainSpec:
    return GainSpec(
        "csky",
        index,
        "N s/m",
        "sky-hook coefficient",
        f"'csky_nspm' if given, else 2 zeta sqrt(k_spring m_body) with zeta = {ZETA_SKY:g}",
        _preset_or("csky_nspm", _csky),
    )


def _cg_gain(index: int, doc: str) -> GainSpec:
    return GainSpec(
        "cg",
        index,
        "N s/m",
        doc,
        f"'cg_nspm' if given, else 2 zeta sqrt(k_tyre m_unsprung) with zeta = {ZETA_GROUND:g}",
        _preset_or("cg_nspm", _cg),
    )


def _ideal_cg_gain(index: int) -> GainSpec:
    """The ground-hook term of the sky-hook laws: none unless the spec gives one."""
    return GainSpec(
        "cg", index, "N s/m", "ground-hook coefficient, wheel relative to road", "0", lambda d: 0.0
    )


def _c2_gain(index: int) -> GainSpec:
    return GainSpec(
        "c2",
        index,
        "N s/m",
        "passive damper beside the sky-hook force",
        f"'c2_nspm' if given, else {C2_SHARE:g} 'c_passive_nspm'",
        _preset_or("c2_nspm", lambda d: C2_SHARE * _get(d, "c_passive_nspm")),
    )


def _passive_share(key: str, share: float) -> GainSpec:
    """``c_min``/``c_max`` as ``share`` times the passive coefficient, inside the damper range."""

    def in_range(d: Mapping[str, float]) -> float:
        lo, hi = _get(d, "c_min_nspm"), _get(d, "c_max_nspm")
        return min(max(share * _get(d, "c_passive_nspm"), lo), hi)

    factor = "" if share == 1.0 else f"{share:g} "
    derivation = f"{factor}'c_passive_nspm' clipped to ['c_min_nspm', 'c_max_nspm']"
    index, doc = {
        "c_min": (L.G_C_MIN, "lowest coefficient commanded"),
        "c_max": (L.G_C_MAX, "highest coefficient commanded"),
    }[key]
    return GainSpec(key, index, "N s/m", doc, derivation, in_range, lo_open=key == "c_max")


def _c_max_passive() -> GainSpec:
    """``c_max`` of the two-state sky-hook: the passive coefficient, inside the damper range."""
    return _passive_share("c_max", 1.0)


def _add_range() -> tuple[GainSpec, GainSpec]:
    """``c_min``, ``c_max`` of ADD and SH-ADD: :data:`ADD_RANGE` times the passive coefficient."""
    return _passive_share("c_min", ADD_RANGE[0]), _passive_share("c_max", ADD_RANGE[1])


def _c_max_groundhook() -> GainSpec:
    """``c_max`` of the two-state ground-hook: the wheel mode's damping at
    :data:`ZETA_WHEEL_MAX`, at least the passive coefficient, inside the damper range."""

    def wheel_damping(d: Mapping[str, float]) -> float:
        k = _get(d, "k_spring_npm") + _get(d, "k_tyre_npm")
        c = 2.0 * ZETA_WHEEL_MAX * math.sqrt(k * _get(d, "unsprung_mass_kg"))
        lo, hi = _get(d, "c_min_nspm"), _get(d, "c_max_nspm")
        return min(max(c, _get(d, "c_passive_nspm"), lo), hi)

    derivation = (
        f"2 zeta sqrt((k_spring + k_tyre) m_unsprung), zeta {ZETA_WHEEL_MAX:g}, at least "
        "'c_passive_nspm', clipped to ['c_min_nspm', 'c_max_nspm']"
    )
    doc = "highest coefficient commanded"
    return GainSpec("c_max", L.G_C_MAX, "N s/m", doc, derivation, wheel_damping, lo_open=True)


_KARNOPP = "Karnopp, Crosby and Harwood 1974"
_SAMMIER = "Sammier, Sename and Dugard 2003"
_SAVARESI = "Savaresi and Spelta 2007"
_VERROS = "Verros, Natsiavas and Papadimitriou 2005 (Verros et al. 2005)"

#: Every law the spec parser accepts, by canonical name.
LAWS: dict[str, LawSpec] = {
    law.name: law
    for law in (
        LawSpec("passive", L.PASSIVE, L.MODE_PASSIVE, "-", "the vehicle's passive damper", ()),
        LawSpec(
            "skyhook-ideal",
            L.SKYHOOK_IDEAL,
            L.MODE_FORCE,
            _KARNOPP,
            "ideal sky-hook: active force -csky v_body beside the passive damper c2",
            (_csky_gain(L.IDEAL_CSKY), _c2_gain(L.IDEAL_C2), _ideal_cg_gain(L.IDEAL_CG)),
        ),
        LawSpec(
            "skyhook-dual",
            L.SKYHOOK_DUAL,
            L.MODE_COEFFICIENT,
            f"{_VERROS}, eq. 3",
            "dual-switch semi-active sky-hook: ideal coefficient clipped to [c21, c22]",
            (
                GainSpec(
                    "c21",
                    L.DUAL_C21,
                    "N s/m",
                    "lower coefficient",
                    "'c21_nspm' if given, else 'c_min_nspm'",
                    _preset_or("c21_nspm", _preset("c_min_nspm")),
                ),
                GainSpec(
                    "c22",
                    L.DUAL_C22,
                    "N s/m",
                    "upper coefficient",
                    "'c22_nspm' if given, else 'c_max_nspm'",
                    _preset_or("c22_nspm", _preset("c_max_nspm")),
                    lo_open=True,
                ),
                _csky_gain(L.DUAL_CSKY),
                _c2_gain(L.DUAL_C2),
                _ideal_cg_gain(L.DUAL_CG),
            ),
        ),
        LawSpec(
            "skyhook-onoff",
            L.SKYHOOK_ONOFF,
            L.MODE_COEFFICIENT,
            _KARNOPP,
            "two-state sky-hook",
            (_c_min(), _c_max_passive()),
        ),
        LawSpec(
            "skyhook-continuous",
            L.SKYHOOK_CONTINUOUS,
            L.MODE_COEFFICIENT,
            _KARNOPP,
            "clipped continuous sky-hook",
            (_c_min(), _c_max(), _csky_gain(L.SKY_CSKY)),
        ),
        LawSpec(
            "groundhook",
            L.GROUNDHOOK,
            L.MODE_COEFFICIENT,
            _SAMMIER,
            "two-state ground-hook",
            (_c_min(), _c_max_groundhook()),
        ),
        LawSpec(
            "hybrid",
            L.HYBRID,
            L.MODE_COEFFICIENT,
            f"{_SAMMIER}; blend as Goncalves and Ahmadian 2003",
            "clipped blend of sky-hook and ground-hook",
            (
                _c_min(),
                _c_max(),
                GainSpec(
                    "alpha",
                    L.HYBRID_ALPHA,
                    "",
                    "sky-hook share (1 sky-hook, 0 ground-hook)",
                    f"{HYBRID_ALPHA:g}",
                    lambda d: HYBRID_ALPHA,
                    hi=1.0,
                ),
                _csky_gain(L.HYBRID_CSKY),
                _cg_gain(L.HYBRID_CG, "ground-hook coefficient, absolute wheel velocity"),
            ),
        ),
        LawSpec(
            "add",
            L.ADD,
            L.MODE_COEFFICIENT,
            _SAVARESI,
            "acceleration-driven damper",
            _add_range(),
        ),
        LawSpec(
            "sh-add",
            L.SH_ADD,
            L.MODE_COEFFICIENT,
            _SAVARESI,
            "mixed sky-hook / ADD",
            (
                *_add_range(),
                GainSpec(
                    "alpha_radps",
                    L.SHADD_ALPHA_RADPS,
                    "rad/s",
                    "SH / ADD cross-over frequency",
                    "sqrt(2) sqrt(k_spring / m_body) (the invariant point of the body mode)",
                    lambda d: math.sqrt(2.0) * _omega_body(d),
                    lo_open=True,
                ),
            ),
        ),
        LawSpec(
            "pid",
            L.PID,
            L.MODE_COEFFICIENT,
            "the quarter-car rig paper (PID semi-active quarter car, Fig. 13)",
            "PID on body displacement or velocity, set-point 0, anti-windup",
            (
                _c_min(),
                _c_max(),
                GainSpec(
                    "kp",
                    L.PID_KP,
                    "N/m (displacement) or N s/m (velocity)",
                    "proportional gain",
                    "k_spring (displacement); 2 sqrt(k_spring m_body) (velocity)",
                    lambda d: _get(d, "k_spring_npm"),
                ),
                GainSpec(
                    "ki",
                    L.PID_KI,
                    "N/(m s) (displacement) or N/m (velocity)",
                    "integral gain",
                    "0.1 k_spring sqrt(k_spring / m_body) (displacement); k_spring (velocity)",
                    lambda d: 0.1 * _get(d, "k_spring_npm") * _omega_body(d),
                ),
                GainSpec(
                    "kd",
                    L.PID_KD,
                    "N s/m (displacement) or kg (velocity)",
                    "derivative gain (on the measured rate)",
                    f"2 zeta sqrt(k_spring m_body), zeta {ZETA_SKY:g} (displacement); 0 (velocity)",
                    _csky,
                ),
                GainSpec(
                    "signal",
                    L.PID_SIGNAL,
                    "",
                    "controlled quantity",
                    "displacement",
                    lambda d: float(L.PID_SIGNAL_DISPLACEMENT),
                    choices=_SIGNALS,
                ),
            ),
        ),
    )
}

_PID_VELOCITY_DEFAULTS = {
    "kp": _csky,
    "ki": lambda d: _get(d, "k_spring_npm"),
    "kd": lambda d: 0.0,
}


@dataclass(frozen=True, eq=False)
class Controller:
    """A parsed controller: canonical law name, law id, gains array and named parameters.

    ``gains`` is the array :func:`controller_node.laws.compute_command` takes (do not mutate
    it); ``params`` maps every gain key to its value, in gains order.
    """

    name: str
    law_id: int
    gains: np.ndarray
    params: dict[str, float]

    @property
    def mode(self) -> int:
        """Command mode the law produces (``laws.MODE_*``)."""
        return LAWS[self.name].mode

    def spec(self) -> str:
        """Canonical spec string with every gain written out."""
        law = LAWS[self.name]
        parts = [self.name] + [f"{g.key}={g.format(self.params[g.key])}" for g in law.gains]
        return ",".join(parts)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Controller):
            return NotImplemented
        return (
            self.name == other.name
            and self.law_id == other.law_id
            and self.params == other.params
            and np.array_equal(self.gains, other.gains)
        )

    def __hash__(self) -> int:
        return hash(self.spec())

    def __str__(self) -> str:
        return self.spec()


def _parse_value(law: str, gain: GainSpec, raw: str) -> float:
    where = f"controller '{law}' gain '{gain.key}'"
    if gain.choices is not None and raw.strip().lower() in gain.choices:
        return float(gain.choices[raw.strip().lower()])
    try:
        value = float(raw)
    except ValueError:
        if gain.choices is not None:
            allowed = ", ".join(gain.choices)
            raise ValueError(
                f"{where}: {raw!r} is not allowed (must be one of {allowed})"
            ) from None
        raise ValueError(f"{where}: {raw!r} is not a number") from None
    gain.check(law, value, raw)
    return value


def _given_gains(spec: str, name: str, law: LawSpec, items: list[str]) -> dict[str, float]:
    """The ``key=value`` items of a spec, checked against the law's gains."""
    by_key = {g.key: g for g in law.gains}
    allowed_keys = ", ".join(by_key) if by_key else "none"
    given: dict[str, float] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip().lower()
        if not sep or not key:
            raise ValueError(
                f"controller '{name}': item {item!r} is not key=value (gains: {allowed_keys})"
            )
        if key not in by_key:
            raise ValueError(f"controller '{name}': unknown gain {key!r} (allowed: {allowed_keys})")
        if key in given:
            raise ValueError(f"controller '{name}' gain '{key}': given twice in {spec!r}")
        given[key] = _parse_value(name, by_key[key], raw.strip())
    return given


def stored_key(law: str, gain: str) -> str:
    """Key of a law's stored (tuned) default gain in the vehicle defaults: ``<law>.<gain>``."""
    return f"{law}.{gain}"


def _derived_gain(name: str, gain: GainSpec, signal: float, defaults: Mapping[str, float]):
    """A gain the spec leaves out: the vehicle's stored ``<law>.<gain>`` if it has one (the
    tuned defaults, docs/control.md), else derived from the vehicle ``defaults``; checked."""
    derive = gain.default
    if name == "pid" and signal == L.PID_SIGNAL_VELOCITY and gain.key in _PID_VELOCITY_DEFAULTS:
        derive = _PID_VELOCITY_DEFAULTS[gain.key]
    stored = stored_key(name, gain.key)
    if stored in defaults and not (name == "pid" and signal != _stored_signal(defaults)):
        derive = _preset(stored)
    try:
        value = float(derive(defaults))
    except KeyError as exc:
        raise ValueError(
            f"controller '{name}' gain '{gain.key}': no value (give {gain.key}=... in the "
            f"spec, or the vehicle default {exc.args[0]!r}; default is {gain.derivation})"
        ) from None
    try:
        gain.check(name, value, value)
    except ValueError as exc:
        raise ValueError(f"{exc} [derived from the vehicle defaults: {gain.derivation}]") from None
    return value


def _stored_signal(defaults: Mapping[str, float]) -> float:
    """The PID signal the stored PID gains were tuned for (displacement if not stored)."""
    return float(defaults.get(stored_key("pid", "signal"), L.PID_SIGNAL_DISPLACEMENT))


def parse_controller_spec(spec: str, defaults: Mapping[str, float]) -> Controller:
    """Parse ``NAME[,key=value...]`` into a :class:`Controller`.

    Parameters
    ----------
    spec : str
        Law name (one of :data:`LAWS`) and optional gains, e.g.
        ``"skyhook-onoff,c_min=300,c_max=4000"``. Names and keys are case-insensitive;
        spaces around items are ignored.
    defaults : Mapping[str, float]
        Vehicle-derived values (keys in :data:`DEFAULT_KEYS`) that fill every gain the spec
        leaves out. Keys a law does not use are ignored; ``{}`` works when the spec is complete.

    Returns
    -------
    Controller

    Raises
    ------
    ValueError
        Unknown law or gain, a repeated gain, a non-numeric or out-of-range value, a gain with
        neither a value nor a default, or ``c_max < c_min`` (``c22 < c21``); the message names
        the field, the value and what is allowed.
    """
    if not isinstance(spec, str):
        raise ValueError(f"controller spec: {spec!r} is not a string")
    items = [part.strip() for part in spec.split(",")]
    name = items[0].lower()
    if not name:
        raise ValueError(f"controller spec: {spec!r} has no law name (allowed: {', '.join(LAWS)})")
    if name not in LAWS:
        raise ValueError(f"controller {name!r}: unknown law (allowed: {', '.join(LAWS)})")
    law = LAWS[name]
    given = _given_gains(spec, name, law, items[1:])
    signal = given.get("signal", _stored_signal(defaults) if name == "pid" else 0.0)
    params = {
        g.key: given[g.key] if g.key in given else _derived_gain(name, g, signal, defaults)
        for g in law.gains
    }

    if law.mode == L.MODE_COEFFICIENT:
        lo_key, hi_key = law.gains[0].key, law.gains[1].key
        if params[hi_key] < params[lo_key]:
            raise ValueError(
                f"controller '{name}' gain '{hi_key}': {params[hi_key]!r} is not allowed "
                f"(must be >= {lo_key} = {params[lo_key]!r})"
            )

    gains = np.zeros(L.N_GAINS[law.law_id], dtype=np.float64)
    for gain in law.gains:
        gains[gain.index] = params[gain.key]
    return Controller(name=name, law_id=law.law_id, gains=gains, params=params)


def describe_laws() -> str:
    """A plain-text table of every law, its gains and their default derivations."""
    lines = []
    for law in LAWS.values():
        lines.append(f"{law.name}: {law.summary} [{law.source}]")
        for g in law.gains:
            unit = f" [{g.unit}]" if g.unit else ""
            lines.append(f"    {g.key}{unit}: {g.doc}; default {g.derivation}")
    return "\n".join(lines)
