"""rosbag2-compatible MCAP writer: small flushed chunks, QoS and run configuration metadata.

A bag is a directory ``NAME/`` holding ``NAME_0.mcap`` and a rosbag2 ``metadata.yaml``
(rosbag2 bag format version 9), so ``ros2 bag info``/``ros2 bag play``, Foxglove and
``rosbags`` open it. A path ending in ``.mcap`` writes the bare file instead (the
``metadata.yaml`` text is embedded as the MCAP metadata record ``rosbag2``, as rosbag2's
MCAP storage plugin does).

Crash safety: chunks close after ``chunk_size`` bytes or ``chunk_period_s`` seconds, whichever
comes first, and every closed chunk goes straight to the operating system (no user-space
buffer), so a SIGKILL loses at most the open chunk. The run configuration is written as MCAP
metadata right after the header, so even a truncated file keeps it.
"""

from __future__ import annotations

import importlib
import json
import os
import platform
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from suspension_sim import yaml_text
from suspension_sim.bag.qos import qos_dict, qos_from_rclpy
from suspension_sim.bag.schema import (
    full_definition,
    has_dynamic_eight_byte_sequence,
    normalize_type_name,
)
from suspension_sim.bag.schema import type_hash as _type_hash

#: MCAP metadata record holding the run configuration (one key per top-level section,
#: each value a JSON document).
CONFIG_METADATA = "ridelab.config"
#: MCAP metadata record with software versions of the recording process.
SOFTWARE_METADATA = "ridelab.software"
#: rosbag2's MCAP metadata record (key ``serialized_metadata``: metadata.yaml text).
ROSBAG2_METADATA = "rosbag2"
#: rosbag2 bag format version written to metadata.yaml.
ROSBAG2_VERSION = 9

_COMPRESSIONS = ("zstd", "lz4", "none")


class BagWriteError(OSError):
    """Writing a bag failed (disk full, permission, ...). The file stays recoverable."""


def _qos_list(qos: Any) -> list[dict[str, Any]]:
    if qos is None:
        return [qos_dict()]
    if isinstance(qos, Mapping):
        base = qos_dict()
        base.update(qos)
        return [base]
    if isinstance(qos, (list, tuple)):
        return [p for q in qos for p in _qos_list(q)]
    if hasattr(qos, "reliability") and hasattr(qos, "depth"):
        return [qos_from_rclpy(qos)]
    raise ValueError(f"qos: {qos!r} is not allowed (a dict, an rclpy QoSProfile or a list of them)")


def platform_name() -> str:
    """The platform of the bag's software record: on Linux, ``platform.platform()``'s system,
    release, machine and libc, without its processor field (which Python reads from a
    ``uname -p`` subprocess: 40 ms of the recorder's start-up) and without its clean-up of
    characters such as spaces, which Linux's fields do not hold. Elsewhere,
    ``platform.platform()``."""
    if platform.system() != "Linux":
        return platform.platform()
    u = os.uname()
    libc = "".join(platform.libc_ver())  # from confstr: no file read
    return "-".join([u.sysname, u.release, u.machine] + (["with", libc] if libc else []))


def software_versions() -> dict[str, str]:
    """Versions of the software that matters for reproducing a run."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version(), "platform": platform_name()}
    for dist in ("numpy", "scipy", "numba", "mcap", "rosbags", "ros-rclpy"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            continue
    try:
        out["suspension_sim"] = version("suspension_sim")
    except PackageNotFoundError:
        pass
    out["ros_distro"] = os.environ.get("ROS_DISTRO", "kilted")
    out["rmw_implementation"] = os.environ.get("RMW_IMPLEMENTATION", "")
    return out


def config_to_metadata(config: Mapping[str, Any]) -> dict[str, str]:
    """``{section: JSON}`` of a configuration dict (MCAP metadata values are strings)."""
    if not isinstance(config, Mapping):
        raise ValueError(f"config: {type(config).__name__} is not allowed (must be a dict)")
    out = {}
    for key, value in config.items():
        try:
            out[str(key)] = json.dumps(value, sort_keys=True, default=_json_default)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"config {key!r}: not JSON serialisable ({exc})") from exc
    return out


def config_from_metadata(data: Mapping[str, str]) -> dict[str, Any]:
    """Inverse of :func:`config_to_metadata`."""
    return {key: json.loads(value) for key, value in data.items()}


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


class _UnbufferedFile:
    """A file whose every ``write`` reaches the OS at once.

    ``mcap.writer.Writer`` batches each record group (a whole chunk, its message indexes)
    into one ``write``; with no user-space buffer behind it, a chunk is in the page cache
    the moment it is closed, and survives the death of the process.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0
        self.closed = False

    def write(self, data: Any) -> int:
        view = memoryview(data).cast("B")
        total = len(view)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
        self._pos += total
        return total

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        return None

    def fsync(self) -> None:
        """Force the data to the disk (power-loss safety; not needed against a crash)."""
        os.fsync(self._fd)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            os.close(self._fd)


@dataclass
class _Topic:
    name: str
    type_name: str
    qos: list[dict[str, Any]]
    schema_text: str
    normalise: bool
    channel_id: int | None = None
    count: int = 0
    sequence: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    rclpy_class: Any = None
    encoder: Any = None


@dataclass
class _Stats:
    start_ns: int | None = None
    end_ns: int | None = None
    messages: int = 0
    normalised: int = 0
    chunks_flushed: int = 0


def bag_paths(path: str | os.PathLike[str]) -> tuple[Path | None, Path]:
    """(bag directory or None, MCAP file) a writer writes for ``path``."""
    p = Path(path)
    if p.suffix == ".mcap":
        return None, p
    return p, p / f"{p.name}_0.mcap"


class BagWriter:
    """Write a rosbag2-compatible MCAP bag.

    Parameters
    ----------
    path : path-like
        Bag directory to create (``NAME/NAME_0.mcap`` + ``metadata.yaml``), or a path ending
        in ``.mcap`` for a bare file. Must not exist (an empty directory is accepted).
    config : dict, optional
        The run's whole configuration; stored as MCAP metadata ``ridelab.config`` (one key per
        top-level section, JSON values) and in ``metadata.yaml`` ``custom_data``.
    chunk_size : int
        Close a chunk once it holds this many bytes (uncompressed).
    chunk_period_s : float
        Close a chunk at the first write after it has been open this long, s; call
        :meth:`flush_if_due` from a timer to bound it when messages stop.
    compression : {"zstd", "lz4", "none"}
    normalise_cdr : bool
        Re-serialise raw CDR of types with ``float64[]``-like sequences into standard CDR
        (see :func:`~suspension_sim.bag.schema.has_dynamic_eight_byte_sequence`).
    metadata : dict, optional
        Further MCAP metadata records ``{name: {key: value}}`` written after the header
        (a ``ridelab.software`` record here replaces the one written by default).

    Examples
    --------
    >>> with BagWriter("run1", {"seed": 3}) as bag:                      # doctest: +SKIP
    ...     bag.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    ...     bag.write("/clock", Clock(), log_time_ns=0)
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        config: Mapping[str, Any] | None = None,
        *,
        chunk_size: int = 64 * 1024,
        chunk_period_s: float = 0.25,
        compression: str = "zstd",
        normalise_cdr: bool = True,
        metadata: Mapping[str, Mapping[str, str]] | None = None,
    ) -> None:
        if compression not in _COMPRESSIONS:
            raise ValueError(
                f"compression: {compression!r} is not allowed (one of {_COMPRESSIONS})"
            )
        if not int(chunk_size) >= 1024:
            raise ValueError(f"chunk_size: {chunk_size!r} is not allowed (must be >= 1024 bytes)")
        if not float(chunk_period_s) > 0:
            raise ValueError(f"chunk_period_s: {chunk_period_s!r} is not allowed (must be > 0)")
        self.directory, self.mcap_path = bag_paths(path)
        self._config_meta = config_to_metadata({} if config is None else config)
        self.config = dict(config or {})
        self.chunk_size = int(chunk_size)
        self.chunk_period_s = float(chunk_period_s)
        self.compression = compression
        self.normalise_cdr = normalise_cdr
        self._extra_metadata = {str(k): dict(v) for k, v in (metadata or {}).items()}
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, Any] = {}
        self._stats = _Stats()
        self._typestore: Any = None
        self._chunk_opened: float | None = None
        self._closed = False
        self._failed: BaseException | None = None
        self._open_mcap()

    # -- file handling -------------------------------------------------------------------
    def _open_mcap(self) -> None:
        from mcap.writer import CompressionType
        from mcap.writer import Writer as McapWriter

        try:
            if self.directory is not None:
                if self.directory.exists() and (
                    not self.directory.is_dir() or any(self.directory.iterdir())
                ):
                    raise FileExistsError(
                        f"bag {str(self.directory)!r} exists already (not overwriting)"
                    )
                self.directory.mkdir(parents=True, exist_ok=True)
            elif self.mcap_path.exists():
                raise FileExistsError(f"bag {str(self.mcap_path)!r} exists already")
            else:
                self.mcap_path.parent.mkdir(parents=True, exist_ok=True)
            self._file = _UnbufferedFile(self.mcap_path)
        except FileExistsError:
            raise
        except OSError as exc:
            raise BagWriteError(f"cannot create bag {str(self.mcap_path)!r}: {exc}") from exc
        comp = {
            "zstd": CompressionType.ZSTD,
            "lz4": CompressionType.LZ4,
            "none": CompressionType.NONE,
        }[self.compression]
        self._mcap = McapWriter(
            self._file,
            chunk_size=self.chunk_size,
            compression=comp,
            enable_data_crcs=True,
        )
        self._guard(lambda: self._mcap.start(profile="ros2", library=self._library()))
        if self._config_meta:
            self._guard(lambda: self._mcap.add_metadata(CONFIG_METADATA, self._config_meta))
        records = dict(self._extra_metadata)
        records.setdefault(SOFTWARE_METADATA, software_versions())
        for name, data in records.items():
            self._guard(lambda name=name, data=data: self._mcap.add_metadata(name, data))

    @staticmethod
    def _library() -> str:
        from importlib.metadata import version

        return f"ridelab suspension_sim.bag; mcap-python/{version('mcap')}"

    def _guard(self, fn: Any) -> Any:
        """Run a write step; an ``OSError`` becomes a :class:`BagWriteError` naming the file."""
        if self._failed is not None:
            self._raise_failed()
        try:
            return fn()
        except OSError as exc:
            self._write_error(exc)

    def _raise_failed(self) -> None:
        raise BagWriteError(
            f"bag {str(self.mcap_path)!r} had a write error before ({self._failed}); "
            "recover it with 'ridelab bag recover'"
        )

    def _write_error(self, exc: OSError) -> None:
        self._failed = exc
        raise BagWriteError(
            f"writing bag {str(self.mcap_path)!r} failed: {exc}; the data written so far "
            "can be rescued with 'ridelab bag recover'"
        ) from exc

    # -- topics ----------------------------------------------------------------------------
    def add_topic(
        self, name: str, type_name: str, qos: Any = None, *, schema_text: str | None = None
    ) -> None:
        """Declare a topic (its channel is written at its first message, or at close).

        Parameters
        ----------
        name : str
            Topic name, e.g. ``/vehicle/state``.
        type_name : str
            ``pkg/msg/Type`` (or ``pkg/Type``), found through the ament index.
        qos : dict, rclpy QoSProfile or list of them, optional
            The publishers' offered QoS (``offered_qos_profiles``); default reliable,
            volatile, keep last 1000.
        schema_text : str, optional
            The ``ros2msg`` definition to store, instead of looking it up (``bag recover``
            keeps the original's).
        """
        if not isinstance(name, str) or not name.startswith("/"):
            raise ValueError(f"topic name {name!r} is not allowed (must start with '/')")
        full = normalize_type_name(type_name)
        if name in self._topics:
            if self._topics[name].type_name != full:
                raise ValueError(
                    f"topic {name!r}: type {full!r} differs from {self._topics[name].type_name!r}"
                )
            return
        text = full_definition(full) if schema_text is None else schema_text
        self._topics[name] = _Topic(
            name=name,
            type_name=full,
            qos=_qos_list(qos),
            schema_text=text,
            normalise=self.normalise_cdr and has_dynamic_eight_byte_sequence(full, text),
        )

    def set_topic_qos(self, name: str, qos: Any) -> bool:
        """Replace a topic's offered QoS before its channel is written; False after."""
        topic = self._topic(name)
        if topic.channel_id is not None:
            return False
        topic.qos = _qos_list(qos)
        return True

    @property
    def topics(self) -> dict[str, str]:
        """``{topic: type}`` of the declared topics."""
        return {t.name: t.type_name for t in self._topics.values()}

    def _topic(self, name: str) -> _Topic:
        try:
            return self._topics[name]
        except KeyError:
            raise ValueError(
                f"topic {name!r} is not declared (call add_topic first; declared: "
                f"{sorted(self._topics)})"
            ) from None

    def _register_channel(self, topic: _Topic) -> None:
        schema_id = self._schemas.get(topic.type_name)
        if schema_id is None:
            schema_id = self._guard(
                lambda: self._mcap.register_schema(
                    topic.type_name, "ros2msg", topic.schema_text.encode()
                )
            )
            self._schemas[topic.type_name] = schema_id
        metadata = {"offered_qos_profiles": yaml_text.dump(topic.qos)}
        digest = _type_hash(topic.type_name)
        if digest:
            metadata["topic_type_hash"] = digest
        topic.channel_id = self._guard(
            lambda: self._mcap.register_channel(topic.name, "cdr", schema_id, metadata)
        )

    # -- serialisation ---------------------------------------------------------------------
    def _rclpy_class(self, topic: _Topic) -> Any:
        if topic.rclpy_class is None:
            pkg, _, name = topic.type_name.split("/")
            topic.rclpy_class = getattr(importlib.import_module(f"{pkg}.msg"), name)
        return topic.rclpy_class

    def _standard_cdr(self, topic: _Topic, msg: Any) -> bytes:
        """Standard (OMG CDR) bytes of an rclpy message via the ``rosbags`` serialiser."""
        from suspension_sim.bag.schema import rclpy_to_rosbags, typestore_for

        if self._typestore is None:
            self._typestore = typestore_for({})
        typestore_for({topic.type_name: topic.schema_text}, self._typestore)
        obj = rclpy_to_rosbags(msg, topic.type_name, self._typestore)
        return bytes(self._typestore.serialize_cdr(obj, topic.type_name))

    def serialize(self, topic_name: str, message: Any) -> bytes:
        """CDR bytes of ``message`` (bytes pass through, normalised when the type needs it)."""
        topic = self._topic(topic_name)
        if isinstance(message, (bytes, bytearray, memoryview)):
            if not topic.normalise:
                return message if isinstance(message, bytes) else bytes(message)
            from rclpy.serialization import deserialize_message

            message = deserialize_message(bytes(message), self._rclpy_class(topic))
            self._stats.normalised += 1
            return self._standard_cdr(topic, message)
        if not hasattr(message, "get_fields_and_field_types"):
            raise ValueError(
                f"topic {topic_name!r}: {type(message).__name__} is not allowed "
                "(CDR bytes or an rclpy message)"
            )
        if topic.normalise:
            return self._standard_cdr(topic, message)
        from rclpy.serialization import serialize_message

        return serialize_message(message)

    # -- writing ---------------------------------------------------------------------------
    def write(
        self,
        topic: str,
        message: Any,
        log_time_ns: int,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append one message.

        Parameters
        ----------
        topic : str
            A declared topic.
        message : bytes or rclpy message
            Serialised CDR (as a raw subscription delivers it) or a message object.
        log_time_ns : int
            Receive time, ns since the Unix epoch (or sim time, consistently), ns.
        publish_time_ns : int, optional
            Publish time, ns; defaults to ``log_time_ns``.
        """
        if self._closed:
            raise ValueError(f"bag {str(self.mcap_path)!r} is closed")
        t = self._topic(topic)
        data = self.serialize(topic, message)
        if t.channel_id is None:
            self._register_channel(t)
        log_time_ns = int(log_time_ns)
        if not 0 <= log_time_ns < 1 << 64:
            raise ValueError(
                f"log_time_ns: {log_time_ns} is not allowed (must be in [0, 2**64) ns)"
            )
        if self._failed is not None:
            self._raise_failed()
        try:
            self._mcap.add_message(
                t.channel_id,
                log_time_ns,
                data,
                log_time_ns if publish_time_ns is None else int(publish_time_ns),
                t.sequence,
            )
        except OSError as exc:
            self._write_error(exc)
        t.sequence += 1
        t.count += 1
        t.first_ns = log_time_ns if t.first_ns is None else min(t.first_ns, log_time_ns)
        t.last_ns = log_time_ns if t.last_ns is None else max(t.last_ns, log_time_ns)
        st = self._stats
        st.messages += 1
        st.start_ns = log_time_ns if st.start_ns is None else min(st.start_ns, log_time_ns)
        st.end_ns = log_time_ns if st.end_ns is None else max(st.end_ns, log_time_ns)
        now = time.monotonic()
        if self._chunk_opened is None:
            self._chunk_opened = now
        elif now - self._chunk_opened >= self.chunk_period_s:
            self.flush()

    def flush(self) -> None:
        """Close the open chunk and hand everything to the OS."""
        if self._closed:
            return
        self._guard(self._mcap.flush)
        self._chunk_opened = None
        self._stats.chunks_flushed += 1

    def flush_if_due(self) -> None:
        """:meth:`flush` when the open chunk is older than ``chunk_period_s``."""
        if self._chunk_opened is not None and (
            time.monotonic() - self._chunk_opened >= self.chunk_period_s
        ):
            self.flush()

    @property
    def message_count(self) -> int:
        return self._stats.messages

    @property
    def normalised_count(self) -> int:
        """Raw messages re-serialised into standard CDR so far."""
        return self._stats.normalised

    def counts(self) -> dict[str, int]:
        return {t.name: t.count for t in self._topics.values()}

    # -- closing ---------------------------------------------------------------------------
    def rosbag2_metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` dict of metadata.yaml (format version 9)."""
        st = self._stats
        start = st.start_ns or 0
        duration = max(0, (st.end_ns or 0) - start) if st.messages else 0
        rel = self.mcap_path.name
        return {
            "version": ROSBAG2_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": st.messages,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type_name,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.qos,
                        "type_description_hash": _type_hash(t.type_name),
                    },
                    "message_count": t.count,
                }
                for t in self._topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [rel],
            "files": [
                {
                    "path": rel,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": st.messages,
                }
            ],
            "custom_data": {
                CONFIG_METADATA: json.dumps(self.config, sort_keys=True, default=_json_default)
            },
            "ros_distro": os.environ.get("ROS_DISTRO", "kilted"),
        }

    def close(self) -> None:
        """Finish the MCAP file (summary, indexes) and write ``metadata.yaml``."""
        if self._closed:
            return
        self._closed = True
        try:
            for t in self._topics.values():
                if t.channel_id is None:
                    self._register_channel(t)
            info = self.rosbag2_metadata()
            self._guard(
                lambda: self._mcap.add_metadata(
                    ROSBAG2_METADATA, {"serialized_metadata": yaml_text.dump(info)}
                )
            )
            self._guard(self._mcap.finish)
            if self.directory is not None:
                target = self.directory / "metadata.yaml"
                tmp = target.with_suffix(".yaml.tmp")
                try:
                    tmp.write_text(yaml_text.dump({"rosbag2_bagfile_information": info}))
                    tmp.replace(target)
                except OSError as exc:
                    raise BagWriteError(f"cannot write {str(target)!r}: {exc}") from exc
        finally:
            self._file.close()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_bag_from_messages(
    path: str | os.PathLike[str],
    config: Mapping[str, Any] | None,
    messages: Iterable[tuple[str, str, Any, int]],
    *,
    qos: Mapping[str, Any] | None = None,
    **writer_options: Any,
) -> dict[str, int]:
    """Write a bag from ``(topic, type_name, msg_or_bytes, log_time_ns)`` tuples.

    For the offline simulator: it writes the same topics with the same types as the rig.
    Topics are declared at their first message; ``qos`` maps topic -> offered QoS (default
    :func:`rig_topic_qos`). Returns the per-topic message counts.
    """
    from suspension_sim.bag.topics import rig_topic_qos

    qos = dict(qos or {})
    with BagWriter(path, config, **writer_options) as bag:
        declared: dict[str, str] = {}
        for topic, type_name, msg, log_time_ns in messages:
            if topic not in declared:
                bag.add_topic(topic, type_name, qos.get(topic, rig_topic_qos(topic)))
                declared[topic] = type_name
            bag.write(topic, msg, log_time_ns)
        return bag.counts()
