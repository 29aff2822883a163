"""``ridelab simulate --out BAG`` writes the rig's topics; its states match the CSV path."""

from __future__ import annotations

import numpy as np
import pytest
from suspension_sim.bag.reader import read_bag
from suspension_sim.cli.main import main
from suspension_sim.metrics.score import read_csv_columns


@pytest.mark.parametrize("vehicle", ["verros2005", "astra-half", "semar-t"])
def test_bag_and_csv_of_a_passive_run_agree(tmp_path, vehicle):
    args = ["--vehicle", vehicle, "--road", "iso8608:B", "--seed", "2", "--speed", "15",
            "--duration", "2.5"]  # fmt: skip
    assert main(["simulate", *args, "--out", str(tmp_path / "run.csv")]) == 0
    assert main(["simulate", *args, "--out", str(tmp_path / "run.mcap")]) == 0
    csv = read_csv_columns(tmp_path / "run.csv")
    bag = read_bag(tmp_path / "run.mcap")
    cols = bag.columns
    n = csv["sim_time_s"].size
    assert n == 2501  # states 0 .. N, in both
    assert list(cols) == list(csv)
    assert {
        "sim_time_s",
        "distance_m",
        "travel_m"
        if vehicle == "verros2005"
        else "travel_m_fl"
        if vehicle == "semar-t"
        else "travel_m_f",
    } <= set(csv)
    for key in csv:
        np.testing.assert_array_equal(cols[key], csv[key], err_msg=key)
    assert bag.config["vehicle_spec"] == vehicle
    assert bag.topics["/damper/command"].count == n - 1
    assert bag.road is not None and bag.road.dx_m > 0


def test_existing_bag_is_not_overwritten(tmp_path, capsys):
    out = tmp_path / "b"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    code = main(["simulate", "--vehicle", "verros2005", "--road", "iso8608:C", "--speed", "10",
                 "--duration", "1", "--out", str(out)])  # fmt: skip
    assert code == 2
    assert "exists already" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "x"
