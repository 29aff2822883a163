"""Channel names of a time history: the ``VehicleState`` field names, used everywhere.

The CSV of ``ridelab simulate``, the columns a bag reads as
(:func:`suspension_sim.bag.reader.columns_from_fields`), the scorer, the report and the view
all name a channel as the message field that holds it (docs/vocabulary.md lists them).

Corner rule: a per-corner channel of a half or full car is the field name, ``_`` and the
corner (``travel_m_fl``, ``tyre_force_n_r``); a quarter car's corner channels have no suffix.

Files written before these names (``t, x, road, zs, zu, az, travel, ...``) still read:
:func:`canonical_columns` renames their columns through :data:`OLD_NAMES`.
"""

from __future__ import annotations

from collections.abc import Mapping

#: Time and distance of every state.
TIME = "sim_time_s"
DISTANCE = "distance_m"

#: Per-corner channels, in the order the CSV writes them.
CORNER_CHANNELS = (
    "road_z_m",
    "body_z_m",
    "wheel_z_m",
    "body_az_mps2",
    "travel_m",
    "tyre_force_n",
    "static_tyre_force_n",
    "damper_force_n",
    "contact",
)
#: Body channels of half and full cars (``roll_*`` only for full cars), in CSV order.
BODY_CHANNELS = (
    "heave_m",
    "heave_acc_mps2",
    "pitch_rad",
    "pitch_acc_radps2",
    "roll_rad",
    "roll_acc_radps2",
)
#: Body channels the scorer also takes (longitudinal and lateral body acceleration, m/s^2).
EXTRA_BODY_CHANNELS = ("body_ax_mps2", "body_ay_mps2")

#: Corner names by ``corner_count`` (quarter car: one unnamed corner).
CORNERS = {1: ("",), 2: ("f", "r"), 4: ("fl", "fr", "rl", "rr")}

#: Channel names before they carried units -> the channel name.
OLD_NAMES = {
    "t": TIME,
    "x": DISTANCE,
    "road": "road_z_m",
    "zs": "body_z_m",
    "zu": "wheel_z_m",
    "az": "body_az_mps2",
    "ax": "body_ax_mps2",
    "ay": "body_ay_mps2",
    "travel": "travel_m",
    "tyre_force": "tyre_force_n",
    "static_tyre_force": "static_tyre_force_n",
    "damper_force": "damper_force_n",
    "heave": "heave_m",
    "heave_acc": "heave_acc_mps2",
    "pitch": "pitch_rad",
    "pitch_acc": "pitch_acc_radps2",
    "roll": "roll_rad",
    "roll_acc": "roll_acc_radps2",
}
_OLD_CORNER_STEMS = ("road", "zs", "zu", "az", "travel", "tyre_force", "static_tyre_force",
                     "damper_force", "contact")  # fmt: skip


def corner_channel(name: str, corner: str) -> str:
    """The channel ``name`` of ``corner`` (``''`` for a quarter car): ``travel_m_fl``."""
    return f"{name}_{corner}" if corner else name


def corner_suffix(corner: str) -> str:
    """What :func:`corner_channel` appends for ``corner``: ``'_fl'``, or ``''``."""
    return f"_{corner}" if corner else ""


def _new_name(old: str) -> str | None:
    if old in OLD_NAMES:
        return OLD_NAMES[old]
    stem, sep, corner = old.rpartition("_")
    if sep and stem in _OLD_CORNER_STEMS and corner in ("fl", "fr", "rl", "rr", "f", "r"):
        return corner_channel(OLD_NAMES.get(stem, stem), corner)
    return None


def canonical_columns(columns: Mapping[str, object]) -> dict:
    """``columns`` with every old channel name (:data:`OLD_NAMES`, per corner too) renamed.

    A record that already uses the channel names is returned as it is; a name that is
    neither old nor a channel is kept (the scorer lists it as ignored).

    Raises
    ------
    ValueError
        If an old name and its new name are both present.
    """
    out: dict = {}
    for name, values in columns.items():
        new = _new_name(name)
        if new is not None and new != name and new in columns:
            raise ValueError(
                f"column {name!r}: is the old name of {new!r}, which is also present "
                "(give each channel once)"
            )
        out[new or name] = values
    return out


#: Unit suffixes of channel and metric names -> the unit as printed.
UNIT_SUFFIXES = {
    "_s": "s",
    "_h": "h",
    "_hz": "Hz",
    "_m": "m",
    "_mps": "m/s",
    "_mps2": "m/s^2",
    "_mps175": "m/s^1.75",
    "_rad": "rad",
    "_radps": "rad/s",
    "_radps2": "rad/s^2",
    "_n": "N",
    "_npm": "N/m",
    "_nspm": "N s/m",
    "_kg": "kg",
}


def unit_of(name: str) -> str:
    """The unit a channel or metric name carries (``'aw_mps2'`` -> ``'m/s^2'``; ``''`` if none)."""
    _, sep, suffix = name.rpartition("_")
    return UNIT_SUFFIXES.get(sep + suffix, "") if sep else ""


def body_acc_channel(columns: Mapping[str, object]) -> str:
    """The body acceleration comfort is scored on: ``body_az_mps2`` (quarter car) or, for a
    half or full car, ``heave_acc_mps2`` at the centre of mass (Klockiewicz et al. 2019)."""
    return "body_az_mps2" if "body_az_mps2" in columns else "heave_acc_mps2"
