"""ROS 2 message definitions for MCAP ``ros2msg`` schemas, found through the ament index.

An MCAP schema of encoding ``ros2msg`` (MCAP well-known schema encodings; rosbag2's
``LocalMessageDefinitionSource``) is the ``.msg`` text of the type followed by the text of
every type it uses, each introduced by a line of 80 ``=`` and ``MSG: pkg/Type``.
"""

from __future__ import annotations

import array
import functools
import json
import re
from pathlib import Path
from typing import Any

import numpy as np

#: ROS 2 primitive type names of ``.msg`` files (ROS 2 design, "Interface definition").
PRIMITIVE_TYPES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)

#: Primitive types whose CDR alignment is 8 bytes.
EIGHT_BYTE_TYPES = frozenset({"float64", "int64", "uint64"})

SEPARATOR = "=" * 80

_FIELD_RE = re.compile(r"^\s*([A-Za-z0-9_/]+)(<=\d+)?(\[(<=)?(\d*)\])?\s+([A-Za-z0-9_]+)(.*)$")


def normalize_type_name(type_name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``.

    Raises
    ------
    ValueError
        If ``type_name`` has neither form.
    """
    parts = type_name.strip().split("/")
    if len(parts) == 2 and all(parts):
        return f"{parts[0]}/msg/{parts[1]}"
    if len(parts) == 3 and parts[1] == "msg" and parts[0] and parts[2]:
        return type_name.strip()
    raise ValueError(
        f"message type {type_name!r} is not allowed (must be 'pkg/msg/Type' or 'pkg/Type')"
    )


def short_type_name(type_name: str) -> str:
    """``pkg/msg/Type`` -> ``pkg/Type`` (the form of the ``MSG:`` lines)."""
    pkg, _, name = normalize_type_name(type_name).split("/")
    return f"{pkg}/{name}"


@functools.cache
def msg_file(type_name: str) -> Path:
    """Path of the installed ``.msg`` file of ``type_name`` (ament index lookup).

    Raises
    ------
    ValueError
        If the package is not in the ament index or has no such message.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    pkg, _, name = normalize_type_name(type_name).split("/")
    try:
        share = Path(get_package_share_directory(pkg))
    except (PackageNotFoundError, LookupError, ValueError) as exc:
        raise ValueError(
            f"message type {type_name!r}: package {pkg!r} is not in the ament index "
            "(AMENT_PREFIX_PATH); source tools/env.sh"
        ) from exc
    path = share / "msg" / f"{name}.msg"
    if not path.is_file():
        raise ValueError(f"message type {type_name!r}: {path} does not exist")
    return path


def _fields(text: str, pkg: str) -> list[tuple[str, bool, bool, str]]:
    """(base type, is_array, is_dynamic, name) of every field of a ``.msg`` text.

    Constants (``TYPE NAME=VALUE``) are skipped. A base type without a package is
    resolved in ``pkg`` (``Header`` is ``std_msgs/Header`` as in rosidl).
    """
    out = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = _FIELD_RE.match(line)
        if m is None:
            continue
        base, _bound, array, _le, size, name, rest = m.groups()
        if rest.strip().startswith("="):
            continue  # a constant
        if base not in PRIMITIVE_TYPES:
            if "/" not in base:
                base = "std_msgs/Header" if base == "Header" else f"{pkg}/{base}"
            base = short_type_name(base)
        out.append((base, array is not None, array is not None and size == "", name))
    return out


@functools.cache
def _definition_and_deps(type_name: str) -> tuple[str, tuple[str, ...]]:
    """(own ``.msg`` text, nested types in first-use depth-first order)."""
    full = normalize_type_name(type_name)
    text = msg_file(full).read_text()
    pkg = full.split("/")[0]
    order: list[str] = []
    for base, _arr, _dyn, _name in _fields(text, pkg):
        if base in PRIMITIVE_TYPES:
            continue
        for dep in (base, *_definition_and_deps(base)[1]):
            if dep not in order:
                order.append(dep)
    return text, tuple(order)


def dependencies(type_name: str) -> list[str]:
    """Every message type ``type_name`` uses, recursively, as ``pkg/Type``."""
    return list(_definition_and_deps(type_name)[1])


def full_definition(type_name: str) -> str:
    """The ``ros2msg`` schema text of ``type_name``: its ``.msg`` and all it uses.

    Examples
    --------
    >>> print(full_definition("rosgraph_msgs/msg/Clock"))  # doctest: +SKIP
    builtin_interfaces/Time clock
    ================================================================================
    MSG: builtin_interfaces/Time
    ...
    """
    text, deps = _definition_and_deps(type_name)
    parts = [text.rstrip("\n")]
    for dep in deps:
        parts.append(f"{SEPARATOR}\nMSG: {dep}\n{_definition_and_deps(dep)[0].rstrip(chr(10))}")
    return "\n".join(parts) + "\n"


def split_definition(type_name: str, schema_text: str) -> dict[str, str]:
    """Split a ``ros2msg`` schema into ``{pkg/msg/Type: msg text}`` (inverse of the above)."""
    out: dict[str, str] = {}
    current = normalize_type_name(type_name)
    lines: list[str] = []
    for line in schema_text.splitlines():
        if line.strip() == SEPARATOR:
            out[current] = "\n".join(lines)
            current, lines = "", []
        elif not current and line.startswith("MSG:"):
            current = normalize_type_name(line[4:].strip())
        else:
            lines.append(line)
    if current:
        out[current] = "\n".join(lines)
    return out


def has_dynamic_eight_byte_sequence(type_name: str, schema_text: str | None = None) -> bool:
    """Whether the type holds, at any depth, a ``float64[]``/``int64[]``/``uint64[]`` sequence.

    rclpy over Fast DDS (Fast-CDR 2.x) pads to 8 bytes after the length of such a
    sequence even when it is empty; standard CDR (OMG CDR 9.3.2, and the ``rosbags`` and
    ``mcap_ros2`` decoders) does not. Raw bytes of these types need normalising before they
    go into a bag (see docs/bags.md, "The CDR finding").
    """
    defs = (
        split_definition(type_name, schema_text)
        if schema_text is not None
        else {
            normalize_type_name(t): _definition_and_deps(t)[0]
            for t in (type_name, *dependencies(type_name))
        }
    )
    for full, text in defs.items():
        for base, _arr, dyn, _name in _fields(text, full.split("/")[0]):
            if dyn and base in EIGHT_BYTE_TYPES:
                return True
    return False


@functools.cache
def type_hash(type_name: str) -> str:
    """REP-2011 type hash (``RIHS01_...``) from the installed ``.json``, or ``""``."""
    try:
        path = msg_file(type_name).with_suffix(".json")
        data = json.loads(path.read_text())
    except (ValueError, OSError):
        return ""
    full = normalize_type_name(type_name)
    for item in data.get("type_hashes", []):
        if item.get("type_name") == full:
            return str(item.get("hash_string", ""))
    return ""


def typestore_for(schemas: dict[str, str], typestore: Any = None) -> Any:
    """A ``rosbags`` typestore knowing every type of ``{type_name: ros2msg schema text}``.

    Parameters
    ----------
    schemas : dict
        Schema texts as stored in MCAP (concatenated definitions).
    typestore : rosbags Typestore, optional
        Register into this one instead of a new empty store.
    """
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.EMPTY) if typestore is None else typestore
    for type_name, text in schemas.items():
        if normalize_type_name(type_name) in store.fielddefs:
            continue
        types: dict[str, Any] = {}
        for name, msg_text in split_definition(type_name, text).items():
            if name not in store.fielddefs:
                types.update(_types_from_msg(msg_text, name))
        store.register(types)
    return store


@functools.cache
def _types_from_msg(msg_text: str, name: str) -> dict[str, Any]:
    """``rosbags``' parse of one message definition (4 ms each), once per process: a run's
    summary reads the types that :func:`warm_rig_types` parsed while the run went on. Every
    caller gets the same dict: read it, do not change it."""
    from rosbags.typesys import get_types_from_msg

    return get_types_from_msg(msg_text, name)


def warm_rig_types(type_names: list[str]) -> None:
    """Parse the definitions of ``type_names`` as the recorder writes them into a bag
    (:func:`full_definition`), so that :func:`typestore_for` of a rig bag finds them."""
    typestore_for({t: full_definition(normalize_type_name(t)) for t in type_names})


_NUMPY_DTYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "uint8": np.uint8,
    "int8": np.int8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


def _convert(value: Any, node: tuple[Any, Any], store: Any) -> Any:
    kind, detail = int(node[0]), node[1]
    if kind == 1:  # BASE
        base = detail[0]
        if base in ("string", "wstring"):
            return str(value)
        if isinstance(value, (bytes, bytearray)):
            return value[0] if value else 0
        return value
    if kind == 2:  # NAME: nested message
        return rclpy_to_rosbags(value, detail, store)
    sub, _size = detail  # ARRAY (3) or SEQUENCE (4)
    if int(sub[0]) == 1 and sub[1][0] in _NUMPY_DTYPES:
        if isinstance(value, (bytes, bytearray)):
            return np.frombuffer(bytes(value), dtype=np.uint8).copy()
        if isinstance(value, list) and value and isinstance(value[0], (bytes, bytearray)):
            return np.frombuffer(b"".join(value), dtype=np.uint8).copy()
        dtype = _NUMPY_DTYPES[sub[1][0]]
        if isinstance(value, array.array):  # rclpy sequences: no per-element conversion
            return np.frombuffer(value, dtype=np.dtype(value.typecode)).astype(dtype, copy=False)
        return np.asarray(value, dtype=dtype)
    return [_convert(item, sub, store) for item in value]


def rclpy_to_rosbags(msg: Any, type_name: str, store: Any) -> Any:
    """The ``rosbags`` dataclass instance equal to an rclpy message (recursively)."""
    full = normalize_type_name(type_name)
    cls = store.types[full]
    _consts, fields = store.fielddefs[full]
    return cls(**{name: _convert(getattr(msg, name), node, store) for name, node in fields})
