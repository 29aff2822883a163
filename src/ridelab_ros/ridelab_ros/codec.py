"""Fast CDR encoding and decoding of fixed-layout ROS 2 messages.

A lockstep rig does one ``VehicleState`` -> ``DamperCommand`` round trip per
integration step, thousands per second. Converting rclpy message objects costs
about 20 us to serialise and 50 us to deserialise a ``VehicleState``; with raw
(``bytes``) publishing and subscribing and the views below the same work takes
a few microseconds, and the bytes on the wire are the ones rclpy would produce.

:class:`FixedLayoutCodec` learns where each numeric field sits in the CDR
buffer by serialising probe messages with rclpy itself (so alignment and
encapsulation are rclpy's, not a re-implementation), then reads and writes the
fields as numpy views over one buffer. It only applies to messages whose
strings and sequences have a fixed content for the codec's lifetime (they are
taken from the template); that is what the rig's per-step messages are.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

import numpy as np

#: numpy dtype of each ROS primitive type name as rclpy reports it.
_PRIMITIVES = {
    "double": "<f8",
    "float": "<f4",
    "int64": "<i8",
    "uint64": "<u8",
    "int32": "<i4",
    "uint32": "<u4",
    "int16": "<i2",
    "uint16": "<u2",
    "int8": "<i1",
    "uint8": "<u1",
    "octet": "<u1",
    "boolean": "<u1",
    "char": "<u1",
}

#: ``struct`` format character of each numpy (kind, itemsize) the codec reads.
_STRUCT_CODES = {
    ("f", 8): "d", ("f", 4): "f", ("i", 8): "q", ("u", 8): "Q", ("i", 4): "i", ("u", 4): "I",
    ("i", 2): "h", ("u", 2): "H", ("i", 1): "b", ("u", 1): "B", ("b", 1): "?",
}  # fmt: skip


def _probe_values(dtype: np.dtype) -> tuple[Any, Any]:
    """Two different values of ``dtype`` none of whose bytes is zero (a one-byte field may be
    a bool, which holds 2 as 1: :meth:`FixedLayoutCodec._probe_offset` then keeps the first)."""
    first = _probe_value(dtype)
    if dtype.kind == "f":
        return first, -first
    if dtype.itemsize == 1:
        return first, 2
    return first, first ^ int.from_bytes(b"\x11" * dtype.itemsize, "little") & (
        (1 << (8 * dtype.itemsize - 1)) - 1
    )


def _probe_value(dtype: np.dtype) -> Any:
    """A value of ``dtype`` none of whose bytes is zero (so a diff finds all of them)."""
    if dtype.kind == "f":
        for v in (1.2345678901234567e-123, 3.3333333333333e77, 7.1234567):
            if all(np.array(v, dtype=dtype).tobytes()):
                return v
    if dtype.kind == "b" or dtype.itemsize == 1:
        return 1
    return int.from_bytes(bytes(range(1, dtype.itemsize + 1)), "little") & (
        (1 << (8 * dtype.itemsize - 1)) - 1
    )


class FixedLayoutCodec:
    """Numpy views over the CDR bytes of one ROS 2 message type.

    Parameters
    ----------
    msg_type : type
        The rclpy message class, e.g. ``VehicleState``.
    template : msg_type instance, optional
        Values of the fields that stay fixed (strings, sequences); numeric
        fields of it are the initial values of the buffer.

    Examples
    --------
    >>> codec = FixedLayoutCodec(VehicleState)            # doctest: +SKIP
    >>> codec["body_z_m"][:] = z; codec["step"][0] = k    # doctest: +SKIP
    >>> publisher.publish(codec.to_bytes())               # doctest: +SKIP
    >>> fields = codec.decode(raw_bytes)                  # doctest: +SKIP
    """

    def __init__(self, msg_type: type, template: Any | None = None) -> None:
        from rclpy.serialization import serialize_message

        self.msg_type = msg_type
        template = msg_type() if template is None else template
        base = serialize_message(template)
        self._buffer = bytearray(base)
        self.size = len(base)
        self.fields: dict[str, tuple[int, np.dtype, int]] = {}
        for path, dtype, count in self._numeric_fields(template):
            offset = self._probe_offset(template, base, path, dtype, count)
            self.fields[path] = (offset, dtype, count)
        self._views = {
            path: np.frombuffer(self._buffer, dtype=dt, count=n, offset=off)
            for path, (off, dt, n) in self.fields.items()
        }
        self.trailing_variable = self._numerics_precede_variable_parts(template)

    def _probe_offset(self, template: Any, base: bytes, path: str, dtype, count: int) -> int:
        """Byte offset of field ``path``: where two different probe values both appear.

        Fast-CDR leaves alignment padding uninitialised, so padding bytes may differ between
        serialisations and may even equal one probe's bytes by chance (a one-byte field
        probed with 1 was once found in the padding before it); a place that holds both
        probes, each in its own serialisation, is the field.
        """
        from rclpy.serialization import serialize_message

        candidates = None
        for value in _probe_values(dtype):
            probe = _copy_message(template)
            try:
                _set_path(probe, path, [value] * count if count > 1 else value)
            except (AssertionError, TypeError, ValueError):  # a bool field refuses 2
                continue
            data = serialize_message(probe)
            if len(data) != len(base):
                raise ValueError(f"{self.msg_type.__name__}.{path}: layout is not fixed")
            expected = np.full(count, value, dtype=dtype).tobytes()
            found = {
                i
                for i in range(len(base) - len(expected) + 1)
                if data[i : i + len(expected)] == expected and data[i] != base[i]
            }
            if candidates is None:
                candidates = found
            elif candidates & found:  # a bool holds 2 as 1: then the first probe decides
                candidates &= found
        if not candidates:
            raise ValueError(f"{self.msg_type.__name__}.{path}: probe not found in CDR bytes")
        return min(candidates)

    def _numerics_precede_variable_parts(self, template: Any) -> bool:
        """True when the message ends in one string field after all numeric fields.

        Then a buffer whose trailing string differs from the template's (e.g. a
        ``DamperCommand`` with another ``controller`` string) still has the numeric
        fields at the learned offsets, and :meth:`decode` accepts it after checking
        the string's CDR length prefix against the buffer length.
        """
        from rclpy.serialization import serialize_message

        fields = list(template.get_fields_and_field_types().items())
        name, type_name = fields[-1]
        if type_name != "string":
            return False
        # other strings (header.frame_id) must keep the template's length: their CDR
        # length prefixes are checked on decode
        self._fixed_strings = []
        for path in _string_paths(template):
            if path == name:
                continue
            off = _length_prefix_offset(template, path)
            if off is None:
                return False
            self._fixed_strings.append((off, len(_get_path(template, path).encode()) + 1))
        base_len = len(getattr(template, name).encode()) + 1  # CDR counts the NUL
        stretched = _copy_message(template)
        setattr(stretched, name, getattr(template, name) + "~" * 13)
        base = serialize_message(template)
        data = serialize_message(stretched)
        for i in range(0, min(len(base), len(data)) - 3, 4):
            if (
                int.from_bytes(base[i : i + 4], "little") == base_len
                and int.from_bytes(data[i : i + 4], "little") == base_len + 13
                and i >= max(off + dt.itemsize * n for off, dt, n in self.fields.values())
            ):
                self._tail_offset = i
                return True
        return False

    @staticmethod
    def _numeric_fields(msg: Any, prefix: str = ""):
        for name, type_name in msg.get_fields_and_field_types().items():
            value = getattr(msg, name)
            path = prefix + name
            base_type, _, rest = type_name.partition("[")
            if base_type in _PRIMITIVES:
                if not rest:
                    yield path, np.dtype(_PRIMITIVES[base_type]), 1
                elif rest[:-1].isdigit():  # fixed array "double[4]"
                    yield path, np.dtype(_PRIMITIVES[base_type]), int(rest[:-1])
                # sequences (``double[]``, ``double[<=N]``) keep the template's content
            elif "/" in base_type and not rest:
                yield from FixedLayoutCodec._numeric_fields(value, path + ".")

    def __getitem__(self, path: str) -> np.ndarray:
        """Writable view of a field in the encode buffer (shape ``(count,)``)."""
        return self._views[path]

    def block(self, paths: list[str]) -> np.ndarray:
        """One writable view of several fields that lie back to back in the buffer.

        Returns shape ``(len(paths), count)`` for fields of one dtype and count that are
        contiguous (e.g. the ``float64[4]`` corner arrays of ``VehicleState``), so that a
        whole group is written with one assignment.

        Raises
        ------
        ValueError
            If the fields differ in dtype or count, or are not contiguous.
        """
        off0, dt, n = self.fields[paths[0]]
        for i, path in enumerate(paths):
            off, dti, ni = self.fields[path]
            if dti != dt or ni != n or off != off0 + i * n * dt.itemsize:
                raise ValueError(f"{self.msg_type.__name__}: {paths} are not one block")
        view = np.frombuffer(self._buffer, dtype=dt, count=len(paths) * n, offset=off0)
        return view.reshape(len(paths), n)

    def to_bytes(self) -> bytes:
        """The CDR bytes of the current buffer (a copy, safe to hand to ``publish``)."""
        return bytes(self._buffer)

    def matches(self, data: bytes) -> bool:
        """True when ``data`` has the codec's layout (its numeric fields at the offsets of
        :attr:`fields`): the template's size, or a trailing string of another length."""
        return len(data) == self.size or self._tail_consistent(data)

    def decode(self, data: bytes) -> dict[str, np.ndarray]:
        """Read-only views of every numeric field of a received CDR buffer."""
        if not self.matches(data):
            raise ValueError(
                f"{self.msg_type.__name__}: {len(data)} CDR bytes, expected {self.size} "
                "(a string or sequence differs from the codec's template)"
            )
        return {
            path: np.frombuffer(data, dtype=dt, count=n, offset=off)
            for path, (off, dt, n) in self.fields.items()
        }

    def _tail_consistent(self, data: bytes) -> bool:
        """A buffer that differs only in its trailing string (length prefix matches)."""
        if not self.trailing_variable or len(data) < self._tail_offset + 4:
            return False
        for off, length in self._fixed_strings:
            if int.from_bytes(data[off : off + 4], "little") != length:
                return False
        n = int.from_bytes(data[self._tail_offset : self._tail_offset + 4], "little")
        return self._tail_offset + 4 + n <= len(data) <= self._tail_offset + 4 + n + 8

    def unpacker(self, path: str, count: int | None = None) -> Callable[[bytes], tuple]:
        """``data -> tuple`` of the first ``count`` values (default: all) of field ``path`` in
        CDR bytes of this layout: one ``struct.unpack_from`` at the field's offset, no numpy
        objects (the per-step reads of a node)."""
        off, dt, n = self.fields[path]
        n = n if count is None else int(count)
        unpack = struct.Struct(f"<{n}{_STRUCT_CODES[dt.kind, dt.itemsize]}").unpack_from
        return lambda data: unpack(data, off)

    def view(self, data: bytes, path: str) -> np.ndarray:
        """Read-only view of one field of a received CDR buffer."""
        off, dt, n = self.fields[path]
        return np.frombuffer(data, dtype=dt, count=n, offset=off)


def _copy_message(msg: Any) -> Any:
    from rclpy.serialization import deserialize_message, serialize_message

    return deserialize_message(serialize_message(msg), type(msg))


def _set_path(msg: Any, path: str, value: Any) -> None:
    *parents, leaf = path.split(".")
    for name in parents:
        msg = getattr(msg, name)
    current = getattr(msg, leaf)
    if isinstance(current, bool):
        value = bool(value)
    elif isinstance(current, float):
        value = float(value)
    elif isinstance(current, np.ndarray):
        value = np.asarray(value, dtype=current.dtype)
    elif isinstance(current, list) and current and isinstance(current[0], bool):
        value = [bool(v) for v in value]
    setattr(msg, leaf, value)


def _get_path(msg: Any, path: str) -> Any:
    for name in path.split("."):
        msg = getattr(msg, name)
    return msg


def _string_paths(msg: Any, prefix: str = ""):
    """Paths of every string field, nested messages included."""
    for name, type_name in msg.get_fields_and_field_types().items():
        if type_name == "string":
            yield prefix + name
        elif "/" in type_name and "[" not in type_name:
            yield from _string_paths(getattr(msg, name), prefix + name + ".")


def _length_prefix_offset(template: Any, path: str) -> int | None:
    """Offset of the CDR length prefix of string field ``path`` in ``template``'s bytes."""
    from rclpy.serialization import serialize_message

    value = _get_path(template, path)
    stretched = _copy_message(template)
    *parents, leaf = path.split(".")
    target = stretched
    for p in parents:
        target = getattr(target, p)
    setattr(target, leaf, value + "~" * 13)
    base, data = serialize_message(template), serialize_message(stretched)
    n = len(value.encode()) + 1
    for i in range(0, min(len(base), len(data)) - 3, 4):
        if (
            int.from_bytes(base[i : i + 4], "little") == n
            and int.from_bytes(data[i : i + 4], "little") == n + 13
        ):
            return i
    return None
