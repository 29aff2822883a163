"""Read a run's time history from a ``ridelab simulate`` CSV or a bag, by the same columns.

A bag's ``/vehicle/state`` becomes the CSV columns of ``ridelab simulate``
(:attr:`suspension_sim.bag.reader.Bag.columns`), so every scorer and plot takes
either input. The vehicle a run embeds is a vehicle file
(:func:`suspension_sim.model.vehicle_file.vehicle_to_dict`); :func:`embedded_vehicle` also
reads the dataclass form of older bags.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from suspension_sim.model.vehicle import Vehicle


def is_bag(path: str | Path) -> bool:
    """True for a bag directory (``metadata.yaml`` or an ``.mcap`` inside) or an ``.mcap`` file."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file() or any(p.glob("*.mcap"))
    return p.suffix == ".mcap"


def read_columns(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Columns and embedded configuration (empty for a CSV) of a run.

    Raises
    ------
    ValueError
        When the path is missing, not a CSV or bag, or a bag without ``/vehicle/state``.
    """
    p = Path(path)
    if not p.exists():
        raise ValueError(f"INPUT: {str(p)!r} does not exist (a ridelab CSV or bag is needed)")
    if is_bag(p):
        from suspension_sim.bag.reader import read_bag

        bag = read_bag(p, topics=["/vehicle/state"])
        cols = bag.columns
        if not cols:
            raise ValueError(f"bag {str(p)!r}: no /vehicle/state messages")
        return cols, dict(bag.config)
    from suspension_sim.metrics.score import read_csv_columns

    return read_csv_columns(p), {}


#: Element class names of the embedded vehicle of older bags -> the vehicle-file ``type``.
_LEGACY_TYPES = {
    "LinearSpring": "linear",
    "PiecewiseSpring": "piecewise",
    "TableSpring": "table",
    "LinearDamper": "linear",
    "DualRateDamper": "dual_rate",
    "TableDamper": "table",
}


def _from_legacy(obj: Any) -> Any:
    """An element of the older embedded form (dataclass dicts) in the vehicle-file form."""
    if isinstance(obj, dict):
        out = {k: _from_legacy(v) for k, v in obj.items() if k != "type" and v != "inf"}
        if obj.get("type") in _LEGACY_TYPES:
            out["type"] = _LEGACY_TYPES[obj["type"]]
        return out
    if isinstance(obj, list):
        return [_from_legacy(v) for v in obj]
    return obj


def legacy_vehicle_to_file(data: dict) -> dict:
    """The vehicle file of a vehicle embedded by older bags (``{"type": "Vehicle", "corners":
    [{"type": "Corner", "spring": {"type": "LinearSpring", ...}}, ...]}``)."""
    out = _from_legacy(data)
    out["corners"] = {c.pop("name"): c for c in out["corners"]}
    for c in out["corners"].values():
        spring = c["spring"]
        for side in ("bump", "rebound"):
            if f"{side}_clearance_m" not in spring:
                spring.pop(f"{side}_k_npm", None)
    for key in ("variant", "variants"):
        out.pop(key, None)
    body = out["body"]
    if out.get("model") != "full":
        for key in ("roll_inertia_kgm2", "track_front_m", "track_rear_m"):
            body.pop(key, None)
    if out.get("model") == "quarter":
        out["body"] = {"mass_kg": body["mass_kg"]}
    return out


def embedded_vehicle(config: dict) -> Vehicle | None:
    """The vehicle a run's configuration embeds (the vehicle-file form, or the dataclass form
    of older bags), or None when there is none or it does not read as a vehicle."""
    from suspension_sim.model.vehicle_file import vehicle_from_dict

    data = config.get("vehicle")
    if not isinstance(data, dict):
        return None
    try:
        if isinstance(data.get("corners"), list):
            data = legacy_vehicle_to_file(data)
        return vehicle_from_dict(data)
    except (ValueError, KeyError, TypeError, AttributeError):
        return None


def masses_from_config(config: dict) -> dict[str, float]:
    """``m2_kg`` (sprung mass of a quarter car) from a bag's embedded vehicle, if there."""
    vehicle = embedded_vehicle(config)
    if vehicle is not None and vehicle.model == "quarter":
        return {"m2_kg": float(vehicle.body.mass_kg)}
    return {}
