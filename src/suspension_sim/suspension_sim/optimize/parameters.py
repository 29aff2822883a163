"""The addressable parameters of a problem's vehicle: flat vehicle data, dotted paths.

:func:`vehicle_data` flattens a vehicle file (variant applied, ``corner_defaults`` merged
into every corner) so that every parameter has exactly one dotted path such as
``corners.front_left.damper.c_nspm``; a problem file names them, with ``corners.*.`` for
the same parameter at every corner.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from suspension_sim.model.vehicle import CORNER_NAMES
from suspension_sim.model.vehicle_file import (
    PRESET_DIR,
    deep_merge,
    list_presets,
    split_variant,
    vehicle_from_dict,
)
from suspension_sim.optimize.problem_reader import fail


def vehicle_data(spec: str) -> tuple[dict, str]:
    """Flat vehicle data of ``spec`` (preset or file, optional ``:variant``).

    The variant is applied and ``corner_defaults`` merged into every corner, so that
    every parameter has exactly one path (``corners.<name>.<key>...``). The result is
    a valid vehicle file; returns it and the model name.
    """
    import yaml

    text, variant = split_variant(spec)
    path = Path(text)
    if not (path.suffix in (".yaml", ".yml") or path.exists()):
        if text not in list_presets():
            raise fail(
                "vehicle",
                spec,
                "must be a vehicle file or one of the presets " + ", ".join(list_presets()),
            )
        path = PRESET_DIR / f"{text}.yaml"
    if not path.is_file():
        raise fail("vehicle", spec, "file not found")
    data = yaml.safe_load(path.read_text())
    v = vehicle_from_dict(data, name=path.stem, variant=variant)  # validates
    variants = data.get("variants", {}) or {}
    if v.variant is not None:
        data = deep_merge({k: x for k, x in data.items() if k != "variants"}, variants[v.variant])
    data = {k: x for k, x in data.items() if k not in ("variants", "default_variant")}
    defaults = data.pop("corner_defaults", {}) or {}
    corners = data.get("corners", {}) or {}
    data["corners"] = {
        n: deep_merge(dict(defaults), corners.get(n, {}) or {}) for n in CORNER_NAMES[v.model]
    }
    data["name"] = v.name.replace(":", "-")
    return data, v.model


def numeric_paths(data: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Every numeric leaf of ``data`` as a dotted path (the addressable parameters)."""
    out = []
    for k, x in data.items():
        p = f"{prefix}{k}"
        if isinstance(x, Mapping):
            if k in ("controller_defaults",):
                continue
            out += numeric_paths(x, p + ".")
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            out.append(p)
    return out


def pattern_paths(leaves: list[str]) -> list[str]:
    """``leaves`` with a ``corners.*.`` form before each corner parameter (for messages)."""
    out = []
    for p in leaves:
        parts = p.split(".")
        if parts[0] == "corners" and len(parts) > 2:
            out.append("corners.*." + ".".join(parts[2:]))
        out.append(p)
    return list(dict.fromkeys(out))


def corner_targets(path: str, model: str) -> tuple[str, ...]:
    """The concrete paths ``path`` names: one per corner of ``model`` for ``corners.*.``."""
    if path.startswith("corners.*."):
        rest = path[len("corners.*.") :]
        return tuple(f"corners.{n}.{rest}" for n in CORNER_NAMES[model])
    return (path,)


def get_path(data: Mapping[str, Any], path: str) -> Any:
    node: Any = data
    for key in path.split("."):
        node = node[key]
    return node


def set_path(data: dict, path: str, value: float, copied: set[int] | None = None) -> None:
    """Set the number at ``path`` (``a.b.c``) of nested mappings.

    With ``copied`` (the ids of the mappings that are ``data``'s own), each other mapping on
    the path is replaced by a shallow copy before it is written through, so mappings that
    ``data`` shares with another document are never modified (copy on write).
    """
    keys = path.split(".")
    node = data
    for key in keys[:-1]:
        child = node[key]
        if copied is not None and id(child) not in copied:
            child = node[key] = dict(child)
            copied.add(id(child))
        node = child
    node[keys[-1]] = float(value)


def is_linear_passive(vdata: Mapping) -> bool:
    """Whether every corner of flat vehicle data has a linear spring and a linear damper."""
    for c in vdata["corners"].values():
        if c["spring"].get("type") != "linear" or c["damper"].get("type") != "linear":
            return False
    return True
