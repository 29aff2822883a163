"""Read ridelab bags (directory or bare ``.mcap``) into per-topic lists and numpy columns.

Messages are decoded with the ``rosbags`` CDR deserialiser from the schemas stored in the
file, so a bag needs nothing installed to be read. ``Bag.columns`` holds ``/vehicle/state``
as the ``ridelab simulate`` CSV columns (``sim_time_s, distance_m, road_z_m_fl, ...``: the
message's field names, :mod:`suspension_sim.model.channels`), which the scorer
(:func:`suspension_sim.metrics.score.score_time_history`) takes as it takes a CSV.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from suspension_sim.bag.records import MCAP_MAGIC, Damage, read_records
from suspension_sim.bag.writer import CONFIG_METADATA, SOFTWARE_METADATA, config_from_metadata
from suspension_sim.model.channels import (
    BODY_CHANNELS,
    CORNER_CHANNELS,
    CORNERS,
    DISTANCE,
    TIME,
    corner_channel,
)

STATE_TOPIC = "/vehicle/state"
SEGMENT_TOPIC = "/road/segments"


class BagError(ValueError):
    """A path is not a readable bag; the message names the path and what is wrong."""


def resolve_mcap(path: str | os.PathLike[str]) -> Path:
    """The MCAP file of a bag directory (via ``metadata.yaml``) or of a bare ``.mcap``.

    Raises
    ------
    BagError
        Missing path, a directory without an MCAP file, or a file that is not MCAP.
    """
    p = Path(path)
    if not p.exists():
        raise BagError(f"bag {str(p)!r} does not exist")
    if p.is_dir():
        candidates: list[Path] = []
        meta = p / "metadata.yaml"
        if meta.is_file():
            import yaml

            from suspension_sim import yaml_text

            try:
                info = yaml_text.load(meta.read_text())["rosbag2_bagfile_information"]
                candidates = [p / rel for rel in info.get("relative_file_paths", [])]
            except (yaml.YAMLError, KeyError, TypeError) as exc:
                raise BagError(f"bag {str(meta)!r}: not a rosbag2 metadata.yaml ({exc})") from exc
        candidates = [c for c in candidates if c.is_file()] or sorted(p.glob("*.mcap"))
        if not candidates:
            raise BagError(f"bag {str(p)!r}: directory holds no .mcap file (not a bag)")
        p = candidates[0]
    with open(p, "rb") as f:
        head = f.read(8)
    if head != MCAP_MAGIC:
        raise BagError(f"bag {str(p)!r} is not an MCAP file (bad magic {head[:8]!r})")
    return p


def is_finished(mcap_path: str | os.PathLike[str]) -> bool:
    """Whether the MCAP file ends with its footer magic (the writer closed it)."""
    p = Path(mcap_path)
    size = p.stat().st_size
    if size < 16:
        return False
    with open(p, "rb") as f:
        f.seek(size - 8)
        return f.read(8) == MCAP_MAGIC


def check_finished(mcap_path: Path) -> None:
    if not is_finished(mcap_path):
        raise BagError(
            f"bag {str(mcap_path)!r} is truncated (not closed: the recorder was killed or "
            f"the disk filled); run 'ridelab bag recover {mcap_path}' to rescue it"
        )


def parse_channel_qos(channel: Any) -> list[dict[str, Any]]:
    """The ``offered_qos_profiles`` of an MCAP channel as a list of dicts."""
    from suspension_sim import yaml_text

    text = channel.metadata.get("offered_qos_profiles", "")
    if not text:
        return []
    data = yaml_text.load(text)
    return list(data) if isinstance(data, list) else []


def check_damage(mcap_path: Path, damaged: list[Damage]) -> None:
    """Raise :class:`BagError` naming the first damaged range and how to salvage the rest."""
    more = f" and {len(damaged) - 1} more" if len(damaged) > 1 else ""
    raise BagError(
        f"bag {str(mcap_path)!r} is damaged at {damaged[0].describe()}{more}; run "
        f"'ridelab bag recover {mcap_path}' to salvage every intact chunk into a new bag"
    )


@dataclass
class TopicData:
    """Messages of one topic in arrival order; decoded on first access of ``messages``."""

    name: str
    type_name: str
    qos: list[dict[str, Any]]
    log_time_ns: np.ndarray
    raw: list[bytes]
    schema_text: str = ""
    store: Any = field(default=None, repr=False)

    @property
    def count(self) -> int:
        return len(self.raw)

    @functools.cached_property
    def messages(self) -> list[Any]:
        """Decoded messages (``rosbags`` dataclasses).

        Raises
        ------
        BagError
            If a message does not decode with the stored schema.
        """
        try:
            return [self.store.deserialize_cdr(d, self.type_name) for d in self.raw]
        except Exception as exc:
            raise BagError(
                f"topic {self.name!r} ({self.type_name}) does not decode: {exc}"
            ) from exc

    def fields(self, names: list[str]) -> dict[str, np.ndarray]:
        """Numeric fields of every message, each shape ``(n,)`` or ``(n, count)`` (arrays).

        Read straight from the CDR bytes at their fixed offsets when every message has the
        same layout up to the field (same ``frame_id`` length, ...); decoded otherwise.
        """
        if "messages" not in self.__dict__:
            fast = fixed_field_columns(self.raw, self.schema_text, self.type_name, names)
            if fast is not None:
                return fast
        return {n: np.array([np.asarray(_attr(m, n)) for m in self.messages]) for n in names}


def _attr(message: Any, dotted: str) -> Any:
    """``message.header.stamp.sec`` for ``"header.stamp.sec"``."""
    return functools.reduce(getattr, dotted.split("."), message)


@dataclass
class RoadProfile:
    """Road heights reassembled from ``RoadSegment`` messages on the grid ``x_i = i dx_m``.

    Samples not covered by any segment are NaN.
    """

    dx_m: float
    start_index: int
    left_m: np.ndarray
    right_m: np.ndarray | None
    segments: int

    @property
    def x_m(self) -> np.ndarray:
        """Distance of each sample, m."""
        return (self.start_index + np.arange(self.left_m.size)) * self.dx_m


@dataclass
class Bag:
    """A bag read into memory. See :func:`read_bag`."""

    path: Path
    mcap_path: Path
    topics: dict[str, TopicData]
    config: dict[str, Any]
    software: dict[str, str]
    metadata: dict[str, dict[str, str]]
    complete: bool
    damaged: list[Damage] = field(default_factory=list)

    def messages(self, topic: str) -> list[Any]:
        """Decoded messages of ``topic`` (``rosbags`` dataclasses), arrival order."""
        if topic not in self.topics:
            raise KeyError(f"bag {str(self.path)!r} has no topic {topic!r}: {sorted(self.topics)}")
        return self.topics[topic].messages

    @functools.cached_property
    def columns(self) -> dict[str, np.ndarray]:
        """``/vehicle/state`` as ``ridelab simulate`` CSV columns (shape ``(n,)`` each)."""
        if STATE_TOPIC not in self.topics or not self.topics[STATE_TOPIC].count:
            return {}
        return topic_state_columns(self.topics[STATE_TOPIC])

    @functools.cached_property
    def road(self) -> RoadProfile | None:
        """Road profile reassembled from ``/road/segments``, or None without segments."""
        if SEGMENT_TOPIC not in self.topics or not self.topics[SEGMENT_TOPIC].messages:
            return None
        return assemble_road(self.topics[SEGMENT_TOPIC].messages)


def _state_field_names() -> list[str]:
    return ["corner_count", TIME, DISTANCE, *CORNER_CHANNELS, *BODY_CHANNELS]


def columns_from_fields(f: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``ridelab simulate`` CSV columns from VehicleState fields ``{field: (n,) or (n, 4)}``.

    ``sim_time_s, distance_m``, then per corner ``road_z_m, body_z_m, wheel_z_m,
    body_az_mps2, travel_m, tyre_force_n, static_tyre_force_n, damper_force_n, contact``
    (:data:`~suspension_sim.model.channels.CORNER_CHANNELS`) with the corner suffixes
    ``_fl _fr _rl _rr`` (4 corners), ``_f _r`` (2) or none (quarter car), then ``heave_m,
    heave_acc_mps2, pitch_rad, pitch_acc_radps2`` (half and full car) and ``roll_rad,
    roll_acc_radps2`` (full car). All float64 in SI units; ``contact`` is 0/1.

    Raises
    ------
    ValueError
        If ``corner_count`` changes within the record or is not 1, 2 or 4.
    """
    counts = sorted({int(c) for c in np.unique(f["corner_count"])})
    if len(counts) != 1 or (n := counts[0]) not in CORNERS:
        raise ValueError(
            f"VehicleState 'corner_count': {counts} is not allowed "
            "(one of 1, 2, 4, constant over the bag)"
        )
    out: dict[str, np.ndarray] = {
        TIME: np.asarray(f[TIME], dtype=np.float64).reshape(-1),
        DISTANCE: np.asarray(f[DISTANCE], dtype=np.float64).reshape(-1),
    }
    for name in CORNER_CHANNELS:
        block = np.asarray(f[name], dtype=np.float64)
        for i, corner in enumerate(CORNERS[n]):
            out[corner_channel(name, corner)] = np.ascontiguousarray(block[:, i])
    if n > 1:
        for name in BODY_CHANNELS:
            if n == 4 or not name.startswith("roll"):
                out[name] = np.asarray(f[name], dtype=np.float64).reshape(-1)
    return out


def vehicle_state_columns(states: list[Any]) -> dict[str, np.ndarray]:
    """CSV columns of a list of VehicleState messages (see :func:`columns_from_fields`)."""
    if not states:
        return {}
    return columns_from_fields(
        {n: np.array([np.asarray(getattr(s, n)) for s in states]) for n in _state_field_names()}
    )


def topic_state_columns(topic: TopicData) -> dict[str, np.ndarray]:
    """CSV columns of a ``/vehicle/state`` topic, read from the CDR bytes when possible."""
    return columns_from_fields(topic.fields(_state_field_names()))


#: CDR size and numpy dtype of the fixed-size ROS primitive types (little endian).
_CDR_PRIMITIVES = {
    name: (np.dtype(dtype).itemsize, dtype)
    for names, dtype in (("bool byte char uint8", "u1"), ("int8", "i1"), ("int16", "<i2"),
                         ("uint16", "<u2"), ("int32", "<i4"), ("uint32", "<u4"),
                         ("float32", "<f4"), ("int64", "<i8"), ("uint64", "<u8"),
                         ("float64", "<f8"))
    for name in names.split()
}  # fmt: skip


def cdr_fixed_layout(
    sample: bytes, schema_text: str, type_name: str
) -> tuple[dict[str, tuple[int, str, int]], list[int], int]:
    """Byte offsets of the leading fixed-size fields of a CDR message (OMG CDR, XCDR1).

    Walks the definition over ``sample`` (lengths of leading strings are read from it) and
    stops at the first field whose size depends on content beyond a string (a sequence, a
    wstring, an array of strings or messages).

    Returns
    -------
    fields : dict
        ``{name: (offset, dtype, count)}`` of primitive fields and fixed arrays (those of
        nested messages by dotted name, ``header.stamp.sec``).
    string_length_offsets : list of int
        Where the length of each string before them sits (must match for the layout to apply).
    end : int
        Offset just after the last field in ``fields``.
    """
    from suspension_sim.bag.schema import _FIELD_RE, normalize_type_name, split_definition

    defs = split_definition(type_name, schema_text)
    fields: dict[str, tuple[int, str, int]] = {}
    lengths: list[int] = []

    def align(pos: int, size: int) -> int:
        return pos + (-(pos - 4)) % size  # alignment is counted after the 4-byte header

    def walk(full: str, pos: int, prefix: str) -> int | None:
        pkg = full.split("/")[0]
        for raw_line in defs[full].splitlines():
            line = raw_line.split("#", 1)[0].strip()
            m = _FIELD_RE.match(line) if line else None
            if m is None:
                continue
            base, bound, array, _le, size, name, rest = m.groups()
            if rest.strip().startswith("="):
                continue  # constant
            if base in _CDR_PRIMITIVES:
                if array is not None and (size == "" or _le):
                    return None  # a sequence: content-dependent from here on
                nbytes, dtype = _CDR_PRIMITIVES[base]
                count = int(size) if array is not None else 1
                pos = align(pos, nbytes)
                fields[prefix + name] = (pos, dtype, count)
                pos += nbytes * count
            elif base == "string" and array is None:
                pos = align(pos, 4)
                if pos + 4 > len(sample):
                    return None
                lengths.append(pos)
                pos += 4 + int.from_bytes(sample[pos : pos + 4], "little")
            elif array is None and base not in ("string", "wstring"):
                nested = (
                    "std_msgs/msg/Header"
                    if base == "Header"
                    else normalize_type_name(base if "/" in base else f"{pkg}/{base}")
                )
                if nested not in defs:
                    return None
                end = walk(nested, pos, f"{prefix}{name}.")
                if end is None:
                    return None
                pos = end
            else:
                return None
        return pos

    walk(normalize_type_name(type_name), 4, "")
    end = max((off + _CDR_PRIMITIVES_SIZE[dt] * n for off, dt, n in fields.values()), default=4)
    return fields, lengths, end


_CDR_PRIMITIVES_SIZE = {dt: size for size, dt in _CDR_PRIMITIVES.values()}


def fixed_field_columns(
    raw: list[bytes], schema_text: str, type_name: str, names: list[str]
) -> dict[str, np.ndarray] | None:
    """Numeric fields of many CDR messages as numpy arrays, without decoding them.

    Returns None when the fast path does not apply (big-endian data, a field past a
    sequence, or messages whose leading strings differ in length); the caller decodes.
    """
    if not raw or not schema_text:
        return None
    try:
        fields, lengths, _end = cdr_fixed_layout(raw[0], schema_text, type_name)
    except (KeyError, ValueError):
        return None
    if any(n not in fields for n in names):
        return None
    end = max(fields[n][0] + _CDR_PRIMITIVES_SIZE[fields[n][1]] * fields[n][2] for n in names)
    end = max([end, *(p + 4 for p in lengths)])
    if min(len(r) for r in raw) < end:
        return None
    buf = np.frombuffer(b"".join([r[:end] for r in raw]), dtype=np.uint8).reshape(len(raw), end)
    if not ((buf[:, 0] == 0) & (buf[:, 1] == 1)).all():  # encapsulation CDR_LE everywhere
        return None
    for p in lengths:
        if not (buf[:, p : p + 4] == buf[0, p : p + 4]).all():
            return None
    out = {}
    for n in names:
        off, dtype, count = fields[n]
        size = _CDR_PRIMITIVES_SIZE[dtype]
        col = np.ascontiguousarray(buf[:, off : off + size * count]).view(dtype)
        out[n] = col.reshape(len(raw)) if count == 1 else col.reshape(len(raw), count)
    return out


def assemble_road(segments: list[Any]) -> RoadProfile:
    """One height array per track from RoadSegment messages (later segments win overlaps)."""
    dx = {float(s.dx_m) for s in segments}
    if len(dx) != 1:
        raise ValueError(f"RoadSegment 'dx_m': {sorted(dx)} is not allowed (must be constant)")
    tracks = max(int(s.track_count) for s in segments)
    lo = min(int(s.start_index) for s in segments)
    hi = max(int(s.start_index) + len(s.heights_left_m) for s in segments)
    left = np.full(hi - lo, np.nan)
    right = np.full(hi - lo, np.nan) if tracks == 2 else None
    for s in sorted(segments, key=lambda s: int(s.sequence)):
        i = int(s.start_index) - lo
        hl = np.asarray(s.heights_left_m, dtype=np.float64)
        left[i : i + hl.size] = hl
        if right is not None and len(s.heights_right_m):
            hr = np.asarray(s.heights_right_m, dtype=np.float64)
            right[i : i + hr.size] = hr
    return RoadProfile(dx.pop(), lo, left, right, len(segments))


def read_bag(
    path: str | os.PathLike[str],
    *,
    topics: list[str] | None = None,
    allow_truncated: bool = False,
    allow_damaged: bool = False,
) -> Bag:
    """Read a bag (directory or bare ``.mcap``).

    Parameters
    ----------
    path : path-like
        Bag directory or MCAP file.
    topics : list of str, optional
        Decode only these topics.
    allow_truncated : bool
        Read what is intact of an unfinished file instead of raising.
    allow_damaged : bool
        Read the intact chunks of a damaged file (``Bag.damaged`` lists the damage) instead
        of raising.

    Raises
    ------
    BagError
        The path is missing, not a bag, truncated (unless ``allow_truncated``) or damaged: a
        chunk CRC, a message index, the data or summary CRC or the message count does not
        match (unless ``allow_damaged``).
    """
    from suspension_sim.bag.schema import typestore_for

    mcap_path = resolve_mcap(path)
    if not allow_truncated:
        check_finished(mcap_path)
    raw = read_records(mcap_path)
    if raw.damaged and not allow_damaged:
        check_damage(mcap_path, raw.damaged)
    store = typestore_for(
        {s.name: s.data.decode() for s in raw.schemas.values() if s.encoding == "ros2msg"}
    )
    by_channel: dict[int, list[Any]] = {cid: [] for cid in raw.channels}
    for m in raw.messages:
        by_channel.setdefault(m.channel_id, []).append(m)
    out: dict[str, TopicData] = {}
    for cid, channel in raw.channels.items():
        if topics is not None and channel.topic not in topics:
            continue
        schema = raw.schemas.get(channel.schema_id)
        if schema is None or channel.message_encoding != "cdr":
            continue
        msgs = by_channel.get(cid, [])
        out[channel.topic] = TopicData(
            name=channel.topic,
            type_name=schema.name,
            qos=parse_channel_qos(channel),
            log_time_ns=np.array([m.log_time for m in msgs], dtype=np.int64),
            raw=[m.data for m in msgs],
            schema_text=schema.data.decode(),
            store=store,
        )
    config = config_from_metadata(raw.metadata.get(CONFIG_METADATA, {}))
    return Bag(
        path=Path(path),
        mcap_path=mcap_path,
        topics=out,
        config=config,
        software=raw.metadata.get(SOFTWARE_METADATA, {}),
        metadata=raw.metadata,
        complete=raw.complete,
        damaged=list(raw.damaged),
    )
