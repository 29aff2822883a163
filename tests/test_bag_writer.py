"""BagWriter round trip: every rig message type decodes in rosbags and mcap_ros2, unchanged."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from suspension_sim.model.channels import BODY_CHANNELS, CORNER_CHANNELS

TYPES = {
    "/vehicle/state": "suspension_interfaces/msg/VehicleState",
    "/damper/command": "suspension_interfaces/msg/DamperCommand",
    "/road/segments": "suspension_interfaces/msg/RoadSegment",
    "/road/info": "suspension_interfaces/msg/RoadInfo",
    "/rig/status": "suspension_interfaces/msg/RigStatus",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def sample_messages() -> list[tuple[str, object]]:
    """(topic, rclpy message) of every type, with awkward values (empty sequences, NaN-free)."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rosgraph_msgs.msg import Clock

    from suspension_interfaces.msg import (
        DamperCommand,
        RigStatus,
        RoadInfo,
        RoadSegment,
        VehicleState,
    )

    rng = np.random.default_rng(5)
    out: list[tuple[str, object]] = []
    for k in range(3):
        s = VehicleState(step=k, sim_time_s=k * 1e-3, distance_m=0.02 * k, corner_count=4)
        s.header.frame_id = "base_link"[: k + 1]
        s.body_z_m = rng.normal(size=4)
        s.tyre_force_n = rng.uniform(3000, 4000, 4)
        s.contact = [True, k != 1, True, False]
        s.pitch_rad = 0.01 * k
        out.append(("/vehicle/state", s))
        c = DamperCommand(state_step=k, mode=1, corner_count=4, controller="skyhook c=2500")
        c.coefficient_nspm = rng.uniform(500, 5000, 4)
        out.append(("/damper/command", c))
    for k, (nl, nr) in enumerate([(0, 0), (7, 0), (5, 5), (3, 2), (1, 0)]):
        g = RoadSegment(sequence=k, start_index=10 * k, dx_m=0.05, track_count=2 if nr else 1)
        g.header.frame_id = "x" * k
        g.heights_left_m = rng.normal(size=nl).tolist()
        g.heights_right_m = rng.normal(size=nr).tolist()
        out.append(("/road/segments", g))
    out.append(("/road/info", RoadInfo(road_type="iso8608", spec="iso:C", iso_class="C", seed=3)))
    out.append(("/rig/status", RigStatus(mode="lockstep", step=9, message="ok")))
    out.append(("/clock", Clock()))
    st = DiagnosticStatus(level=b"\x01", name="rig", message="warn")
    st.values = [KeyValue(key="a", value="1"), KeyValue(key="b", value="")]
    out.append(("/diagnostics", DiagnosticArray(status=[st, DiagnosticStatus(name="x")])))
    return out


def assert_same(expected, actual, path: str = "") -> None:
    """Field-by-field equality of an rclpy message and a decoded one (any library)."""
    for name in expected.get_fields_and_field_types():
        e, a = getattr(expected, name), getattr(actual, name)
        where = f"{path}.{name}"
        if hasattr(e, "get_fields_and_field_types"):
            assert_same(e, a, where)
        elif isinstance(e, (bytes, bytearray)):
            assert int.from_bytes(bytes(e), "little") == int(
                a if not isinstance(a, bytes) else a[0]
            ), where
        elif isinstance(e, str):
            assert e == a, where
        elif isinstance(e, (list, tuple)) and e and hasattr(e[0], "get_fields_and_field_types"):
            assert len(e) == len(a), where
            for i, (x, y) in enumerate(zip(e, a, strict=True)):
                assert_same(x, y, f"{where}[{i}]")
        elif isinstance(e, (list, tuple, np.ndarray)) or type(e).__name__ == "array":
            assert np.array_equal(np.asarray(e), np.asarray(a)), where
        else:
            assert e == a or (isinstance(e, float) and math.isclose(e, a)), where


def write_sample_bag(path: Path, raw: bool):
    from rclpy.serialization import serialize_message
    from suspension_sim.bag import BagWriter

    msgs = sample_messages()
    config = {"vehicle": {"mass_kg": 1450.0, "corners": 4}, "seed": 11, "road": "iso:C"}
    with BagWriter(path, config, chunk_size=4096) as bag:
        for topic, type_name in TYPES.items():
            bag.add_topic(topic, type_name)
        for i, (topic, msg) in enumerate(msgs):
            bag.write(topic, serialize_message(msg) if raw else msg, 1_000_000_000 + i * 1000)
    return msgs, config


@pytest.mark.parametrize("raw", [True, False], ids=["raw-bytes", "message-objects"])
def test_every_type_decodes_in_rosbags_and_mcap_ros2(tmp_path: Path, raw: bool) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    bag_dir = tmp_path / "run"
    msgs, _ = write_sample_bag(bag_dir, raw)
    mcap_file = bag_dir / "run_0.mcap"
    assert sorted(p.name for p in bag_dir.iterdir()) == ["metadata.yaml", "run_0.mcap"]
    for source in (bag_dir, mcap_file):  # rosbag2 directory reader, then bare MCAP
        with AnyReader([source], default_typestore=get_typestore(Stores.EMPTY)) as reader:
            got = [(c.topic, reader.deserialize(d, c.msgtype)) for c, _t, d in reader.messages()]
        assert [t for t, _ in got] == [t for t, _ in msgs]
        for (_, e), (_, a) in zip(msgs, got, strict=True):
            assert_same(e, a)
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        got2 = [(c.topic, m) for _s, c, _r, m in reader.iter_decoded_messages()]
    assert len(got2) == len(msgs)
    for (te, e), (ta, a) in zip(msgs, got2, strict=True):
        assert te == ta
        assert_same(e, a)


def test_metadata_yaml_is_what_rosbag2_expects(tmp_path: Path) -> None:
    from rosbags.rosbag2 import Reader

    bag_dir = tmp_path / "run"
    msgs, _ = write_sample_bag(bag_dir, raw=True)
    info = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run_0.mcap"]
    assert info["message_count"] == len(msgs)
    assert info["starting_time"]["nanoseconds_since_epoch"] == 1_000_000_000
    assert info["duration"]["nanoseconds"] == (len(msgs) - 1) * 1000
    assert info["files"][0]["path"] == "run_0.mcap"
    assert info["files"][0]["message_count"] == len(msgs)
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == set(TYPES)
    assert topics["/road/segments"]["message_count"] == 5
    meta = topics["/vehicle/state"]["topic_metadata"]
    assert meta["type"] == TYPES["/vehicle/state"] and meta["serialization_format"] == "cdr"
    assert meta["type_description_hash"].startswith("RIHS01_")
    qos = meta["offered_qos_profiles"][0]
    assert qos["reliability"] == "reliable" and qos["history"] == "keep_last"
    assert set(qos) >= {"depth", "durability", "deadline", "lifespan", "liveliness"}
    with Reader(bag_dir) as reader:  # rosbags' rosbag2 reader parses all of it
        assert reader.message_count == len(msgs)
        conn = {c.topic: c for c in reader.connections}["/vehicle/state"]
        assert conn.ext.offered_qos_profiles[0].depth == qos["depth"]


def test_mcap_schema_profile_and_channel_metadata(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from suspension_sim.bag.schema import SEPARATOR

    write_sample_bag(tmp_path / "run", raw=True)
    with open(tmp_path / "run" / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        schemas = {s.name: s for s in summary.schemas.values()}
        vs = schemas["suspension_interfaces/msg/VehicleState"]
        assert vs.encoding == "ros2msg"
        text = vs.data.decode()
        assert f"{SEPARATOR}\nMSG: std_msgs/Header\n" in text
        assert f"{SEPARATOR}\nMSG: builtin_interfaces/Time\n" in text
        for ch in summary.channels.values():
            assert ch.message_encoding == "cdr"
            profiles = yaml.safe_load(ch.metadata["offered_qos_profiles"])
            assert profiles[0]["reliability"] == "reliable"
        durability = {
            ch.topic: yaml.safe_load(ch.metadata["offered_qos_profiles"])[0]["durability"]
            for ch in summary.channels.values()
        }
        assert durability == {t: "volatile" for t in TYPES}  # add_topic default
        assert summary.statistics.chunk_count > 1  # 4 KB chunks


def test_config_round_trip_and_software_versions(tmp_path: Path) -> None:
    from suspension_sim.bag import read_bag

    _, config = write_sample_bag(tmp_path / "run", raw=True)
    bag = read_bag(tmp_path / "run")
    assert bag.config == config
    assert bag.software["mcap"] and bag.software["python"]
    assert read_bag(tmp_path / "run" / "run_0.mcap").config == config


def test_raw_fast_cdr_padding_is_normalised(tmp_path: Path) -> None:
    """rclpy (Fast-CDR 2.x) pads after an empty trailing float64[]; rosbags rejects that."""
    from rclpy.serialization import serialize_message
    from rosbags.serde import SerdeError
    from suspension_sim.bag import BagWriter, read_bag
    from suspension_sim.bag.schema import full_definition, typestore_for

    from suspension_interfaces.msg import RoadSegment

    seg = RoadSegment(sequence=1, track_count=1, dx_m=0.1, heights_left_m=[0.1, 0.2])
    raw = serialize_message(seg)
    name = "suspension_interfaces/msg/RoadSegment"
    store = typestore_for({name: full_definition(name)})
    with pytest.raises(SerdeError, match="size mismatch"):
        store.deserialize_cdr(raw, name)
    with BagWriter(tmp_path / "b", {}) as bag:
        bag.add_topic("/road/segments", name)
        bag.write("/road/segments", raw, 1)
        assert bag.normalised_count == 1
    stored = read_bag(tmp_path / "b").topics["/road/segments"]
    assert len(stored.raw[0]) == len(raw) - 4  # the four padding bytes are gone
    assert list(stored.messages[0].heights_left_m) == [0.1, 0.2]


def test_write_bag_from_messages_uses_rig_qos_and_bare_mcap(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from suspension_sim.bag import read_bag, write_bag_from_messages

    msgs = sample_messages()
    out = tmp_path / "sim.mcap"
    counts = write_bag_from_messages(
        out, {"seed": 1}, ((t, TYPES[t], m, i) for i, (t, m) in enumerate(msgs))
    )
    assert counts["/vehicle/state"] == 3 and out.is_file()
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
        dur = {
            ch.topic: yaml.safe_load(ch.metadata["offered_qos_profiles"])[0]["durability"]
            for ch in summary.channels.values()
        }
    assert dur["/road/info"] == "transient_local" and dur["/vehicle/state"] == "volatile"
    bag = read_bag(out)
    assert bag.config == {"seed": 1}
    assert "rosbag2" in bag.metadata  # metadata.yaml text embedded for bare files
    cols = bag.columns
    assert cols["body_z_m_fl"].shape == (3,) and cols["contact_fr"].tolist() == [True, False, True]
    assert np.allclose(cols["distance_m"], [0.0, 0.02, 0.04])


def test_columns_two_corners_and_road_assembly() -> None:
    from types import SimpleNamespace

    from suspension_sim.bag.reader import assemble_road, vehicle_state_columns

    fields = [f for f in CORNER_CHANNELS if f != "contact"]
    states = [
        SimpleNamespace(
            corner_count=2,
            sim_time_s=k * 0.001,
            distance_m=0.0,
            heave_m=0.0,
            heave_acc_mps2=0.1 * k,
            pitch_rad=0.0,
            roll_rad=0.0,
            pitch_acc_radps2=0.0,
            roll_acc_radps2=0.0,
            contact=[True, True, False, False],
            **{f: np.array([k, -k, 99.0, 99.0]) for f in fields},
        )
        for k in range(4)
    ]
    cols = vehicle_state_columns(states)
    assert "body_z_m_f" in cols and "body_z_m_r" in cols and "body_z_m_fl" not in cols
    assert "heave_acc_mps2" in cols and "pitch_rad" in cols and "roll_rad" not in cols  # as the CSV
    assert cols["travel_m_r"].tolist() == [0, -1, -2, -3]
    segs = [
        SimpleNamespace(
            sequence=k,
            start_index=s,
            dx_m=0.5,
            track_count=2,
            heights_left_m=np.full(n, float(k)),
            heights_right_m=np.full(n, -float(k)),
        )
        for k, (s, n) in enumerate([(10, 4), (14, 4), (20, 2)])
    ]
    road = assemble_road(segs)
    assert road.start_index == 10 and road.left_m.size == 12
    assert np.isnan(road.left_m[8:10]).all()  # samples 18, 19 not covered
    assert road.right_m[-1] == -2.0 and road.x_m[0] == 5.0


def test_bag_columns_match_the_simulate_csv_and_score(tmp_path: Path) -> None:
    """A full-car bag gives the CSV's columns in its order, and the scorer takes them."""
    from rclpy.serialization import serialize_message
    from suspension_sim.bag import BagWriter, read_bag
    from suspension_sim.metrics.score import RecordWarning, score_time_history

    from suspension_interfaces.msg import VehicleState

    rng = np.random.default_rng(2)
    with BagWriter(tmp_path / "full", {}) as bag:
        bag.add_topic("/vehicle/state", "suspension_interfaces/msg/VehicleState")
        s = VehicleState(corner_count=4, speed_mps=20.0)
        for k in range(4000):
            s.step, s.sim_time_s, s.distance_m = k, k * 1e-3, 0.02 * k
            s.heave_acc_mps2 = float(rng.normal())
            s.body_az_mps2 = rng.normal(size=4)
            s.travel_m = 0.01 * rng.normal(size=4)
            s.tyre_force_n = 3500 + 100 * rng.normal(size=4)
            s.static_tyre_force_n = np.full(4, 3500.0)
            s.damper_force_n = 50 * rng.normal(size=4)
            s.contact = [True] * 4
            bag.write("/vehicle/state", serialize_message(s), k * 1_000_000)
    cols = read_bag(tmp_path / "full").columns
    corner = [f"{st}_{c}" for st in CORNER_CHANNELS for c in ("fl", "fr", "rl", "rr")]
    assert list(cols) == ["sim_time_s", "distance_m", *corner, *BODY_CHANNELS]
    assert all(c.dtype == np.float64 and c.shape == (4000,) for c in cols.values())
    with pytest.warns(RecordWarning, match="shorter"):  # 4 s is a short record
        result = score_time_history(cols)
    assert isinstance(result, dict) and result


@pytest.mark.parametrize("frame_ids", [["base"] * 3, ["a", "bb", "ccc"]], ids=["same", "varying"])
def test_fields_read_from_cdr_bytes_equal_decoded(tmp_path: Path, frame_ids) -> None:
    """The fixed-offset fast path (equal frame_id lengths) and decoding agree exactly."""
    from rclpy.serialization import serialize_message
    from suspension_sim.bag import BagWriter, read_bag
    from suspension_sim.bag.reader import (
        fixed_field_columns,
        topic_state_columns,
        vehicle_state_columns,
    )

    from suspension_interfaces.msg import DamperCommand, RoadSegment, VehicleState

    rng = np.random.default_rng(3)
    with BagWriter(tmp_path / "b", {}) as bag:
        for t, ty in (("/s", "VehicleState"), ("/c", "DamperCommand"), ("/g", "RoadSegment")):
            bag.add_topic(t, f"suspension_interfaces/msg/{ty}")
        for k, fid in enumerate(frame_ids):
            s = VehicleState(step=k, corner_count=4, sim_time_s=0.1 * k, roll_rad=-0.2 * k)
            s.header.frame_id = fid
            for name in ("body_z_m", "wheel_z_m", "travel_m", "damper_force_n", "road_z_m"):
                setattr(s, name, rng.normal(size=4))
            s.contact = [bool(b) for b in rng.integers(0, 2, 4)]
            bag.write("/s", serialize_message(s), k)
            c = DamperCommand(state_step=10 + k, corner_count=4)
            c.header.frame_id = fid
            bag.write("/c", serialize_message(c), k)
            g = RoadSegment(sequence=5 + k, track_count=1, heights_left_m=[0.0] * k)
            g.header.frame_id = fid
            bag.write("/g", serialize_message(g), k)
    b = read_bag(tmp_path / "b")
    state = b.topics["/s"]
    fast = fixed_field_columns(state.raw, state.schema_text, state.type_name, ["step"])
    assert (fast is not None) == (len({len(f) for f in frame_ids}) == 1)
    cols = topic_state_columns(state)
    ref = vehicle_state_columns(state.messages)
    assert list(cols) == list(ref)
    for name in ref:
        assert np.array_equal(cols[name], ref[name]), name
    assert b.topics["/c"].fields(["state_step"])["state_step"].tolist() == [10, 11, 12]
    assert b.topics["/g"].fields(["sequence"])["sequence"].tolist() == [5, 6, 7]


def test_the_rig_types_parsed_ahead_are_those_a_rig_bag_holds(tmp_path: Path) -> None:
    """``ridelab run`` parses the rig's message definitions while the run goes on
    (``warm_rig_types``); reading a bag the recorder's way then parses none again."""
    from ridelab_ros.topics import TOPICS
    from suspension_sim.bag import schema
    from suspension_sim.bag.reader import read_bag
    from suspension_sim.bag.writer import BagWriter

    schema._types_from_msg.cache_clear()
    schema.warm_rig_types(sorted({t.type for t in TOPICS.values()}))
    parsed = schema._types_from_msg.cache_info().misses
    assert parsed >= len({t.type for t in TOPICS.values()})
    out = tmp_path / "bag"
    with BagWriter(out, {}) as bag:
        for name, topic in TOPICS.items():
            bag.add_topic(name, topic.type)  # as the recorder does
        for name, msg in sample_messages():
            bag.write(name, msg, log_time_ns=1)
    assert read_bag(out).messages("/vehicle/state")
    info = schema._types_from_msg.cache_info()
    assert info.misses == parsed and info.hits > 0
