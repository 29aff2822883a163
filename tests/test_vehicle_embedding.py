"""The vehicle a run embeds is its vehicle file (model.vehicle_file.vehicle_to_dict).

The file form goes into the offline bag and, through the same configuration
(``cli.run_args.vehicle_config``), the rig bag; older bags with the dataclass form
(``"type": "LinearSpring"``) still give their vehicle (bag.history.embedded_vehicle).
"""

import dataclasses
import json
import math

import pytest
from suspension_sim.bag.history import embedded_vehicle, masses_from_config
from suspension_sim.model.vehicle_file import (
    list_presets,
    load_vehicle,
    vehicle_from_dict,
    vehicle_to_dict,
)


def _every_preset_and_variant():
    out = []
    for name in list_presets():
        out.append(name)
        out += [f"{name}:{v}" for v in load_vehicle(name).variants]
    return out


SPECS = _every_preset_and_variant()


def _without_variants(v):
    return dataclasses.replace(v, variant=None, variants=())


def _dataclass_form(vehicle) -> dict:
    """The embedded vehicle as older bags hold it: every dataclass with its class name."""

    def conv(obj):
        if dataclasses.is_dataclass(obj):
            out = {"type": type(obj).__name__}
            out.update({f.name: conv(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
            return out
        if isinstance(obj, list | tuple):
            return [conv(x) for x in obj]
        if hasattr(obj, "items"):
            return {str(k): conv(v) for k, v in obj.items()}
        if isinstance(obj, float) and not math.isfinite(obj):
            return str(obj)
        return obj

    return json.loads(json.dumps(conv(vehicle)))


def test_every_preset_has_variants_in_the_list():
    assert len(SPECS) > len(list_presets())  # variants are covered too


@pytest.mark.parametrize("spec", SPECS)
def test_vehicle_file_round_trip_is_exact(spec):
    v = load_vehicle(spec)
    data = vehicle_to_dict(v)
    text = json.dumps(data, allow_nan=False)  # as the bag metadata stores it
    back = vehicle_from_dict(json.loads(text))
    assert back == _without_variants(v)
    assert vehicle_to_dict(back) == data
    for corner in data["corners"].values():
        assert corner["spring"]["type"] in ("linear", "piecewise", "table")
        assert corner["damper"]["type"] in ("linear", "dual_rate", "table")


@pytest.mark.parametrize("spec", SPECS)
def test_older_bags_with_the_dataclass_form_still_load(spec):
    v = load_vehicle(spec)
    old = {"vehicle": _dataclass_form(v)}
    assert old["vehicle"]["corners"][0]["spring"]["type"].endswith("Spring")
    assert embedded_vehicle(old) == _without_variants(v)
    assert embedded_vehicle({"vehicle": vehicle_to_dict(v)}) == _without_variants(v)


def test_embedded_vehicle_without_a_vehicle():
    assert embedded_vehicle({}) is None
    assert embedded_vehicle({"vehicle": "verros2005"}) is None
    assert embedded_vehicle({"vehicle": {"model": "boat"}}) is None
    assert masses_from_config({"vehicle": vehicle_to_dict(load_vehicle("semar-t"))}) == {}
    q = load_vehicle("verros2005")
    assert masses_from_config({"vehicle": vehicle_to_dict(q)}) == {"m2_kg": q.body.mass_kg}


def test_offline_bag_embeds_the_vehicle_file(tmp_path):
    from road_publisher.spec import parse_road_spec
    from suspension_sim.bag.offline import write_offline_bag
    from suspension_sim.bag.reader import read_bag
    from suspension_sim.cli.run_args import vehicle_config
    from suspension_sim.model.simulate import simulate

    v = load_vehicle("verros2005-trilinear")
    road = parse_road_spec("iso8608:C", seed=1)
    res = simulate(v, road, speed_mps=10.0, duration_s=0.2)
    write_offline_bag(tmp_path / "bag", res, road, {"vehicle": vehicle_config(v)})
    config = read_bag(tmp_path / "bag", topics=[]).config
    assert config["vehicle"] == vehicle_to_dict(v)
    assert config["vehicle"]["corners"]["corner"]["spring"]["type"] == "piecewise"
    assert embedded_vehicle(config) == v


@pytest.mark.parametrize("spec", ["verros2005", "semar-t"])
def test_view_reads_the_vehicle_of_older_bags(spec):
    """``ridelab view`` of an older bag finds its vehicle, not a fallback preset."""
    from types import SimpleNamespace

    from suspension_sim.cli.view import resolve_vehicle

    v = load_vehicle(spec)
    for form in (_dataclass_form(v), vehicle_to_dict(v)):
        bag = SimpleNamespace(config={"vehicle": form}, topics={})
        assert resolve_vehicle(bag, None) == _without_variants(v)
