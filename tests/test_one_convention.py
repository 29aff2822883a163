"""One sampling convention: a ``ridelab simulate`` CSV, its offline bag and the lockstep rig's
bag hold the same states and score the same.

State ``k``'s accelerations and forces are those of the damper output held over step
``k - 1`` (passive at state 0), as the rig's ``VehicleState`` ``k`` (``kernels`` module
docstring). The rig part starts ``ridelab run`` on ROS_DOMAIN_ID 110-117 (run it in a
private network namespace).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from suspension_sim.bag.history import read_columns
from suspension_sim.cli.main import main
from suspension_sim.model import kernels as K

LAWS = ("passive", "skyhook-onoff", "add", "pid")
VEHICLES = ("verros2005", "semar-t")
CASES = [(v, law) for v in VEHICLES for law in LAWS]
RUN = ["--road", "iso8608:C", "--seed", "3", "--speed", "20", "--duration", "2"]


def _score(capsys, path, vehicle) -> dict:
    capsys.readouterr()
    assert main(["score", str(path), "--json", "--vehicle", vehicle]) == 0
    return json.loads(capsys.readouterr().out)


def _offline(tmp_path, vehicle, law, suffix):
    out = tmp_path / f"{vehicle}-{law}.{suffix}"
    args = ["simulate", "--vehicle", vehicle, "--controller", law, *RUN, "--out", str(out)]
    assert main(args) == 0
    return out


def _assert_same_columns(a: dict, b: dict, rtol: float) -> None:
    assert list(a) == list(b)
    for key in a:
        x, y = np.asarray(a[key], dtype=float), np.asarray(b[key], dtype=float)
        assert x.shape == y.shape, key
        bad = np.abs(x - y) > rtol * np.maximum(np.abs(x), np.abs(y))
        assert not bad.any(), f"{key}: first difference at row {int(np.argmax(bad))}"


@pytest.mark.parametrize(("vehicle", "law"), CASES)
def test_csv_and_offline_bag_hold_and_score_the_same(tmp_path, capsys, vehicle, law):
    csv = _offline(tmp_path, vehicle, law, "csv")
    bag = _offline(tmp_path, vehicle, law, "mcap")
    a, _ = read_columns(csv)
    b, _ = read_columns(bag)
    assert a["sim_time_s"].size == 2001  # states 0 .. N
    _assert_same_columns(a, b, rtol=0.0)
    assert _score(capsys, csv, vehicle) == _score(capsys, bag, vehicle)


def _records_with_lag(res, rz, rv, modes, coef, force, lag):
    """Per-corner records of every state by the sim node's measurement, with the damper
    output of step ``k - lag`` (the convention: ``lag = 1``, passive before step 0)."""
    from suspension_sim.model.kernel_params import pack_vehicle

    p = pack_vehicle(res.vehicle)
    nc = res.vehicle.n_corners
    aux = np.zeros((res.state.shape[0], nc, K.N_AUX))
    meas, body, work = np.zeros((nc, K.N_MEAS)), np.zeros(9), K.new_work()
    for k in range(res.state.shape[0]):
        j = min(k - lag, modes.size - 1)
        m, c, f = (0, coef[0] * 0, force[0] * 0) if j < 0 else (int(modes[j]), coef[j], force[j])
        K.corner_measurements(p, res.state[k], rz[k, 0], rv[k, 0], m, c, f, meas, body, aux[k],
                              work)  # fmt: skip
    return aux


def test_open_loop_records_use_the_command_of_the_step_before():
    from road_publisher.spec import parse_road_spec
    from suspension_sim.model.actuator import apply_actuator_history
    from suspension_sim.model.kernel_params import pack_vehicle
    from suspension_sim.model.simulate import road_inputs, simulate
    from suspension_sim.model.vehicle_file import load_vehicle

    v = load_vehicle("semar-t")
    n, nc = 400, v.n_corners
    rz, rv = road_inputs(v, parse_road_spec("iso8608:C,seed=3,tracks=2"), 20.0, 1e-3, n + 1)
    rng = np.random.default_rng(1)
    modes = np.repeat(rng.permutation([0, 1, 2] * 7)[: n // 20], 20)  # commands held 20 steps
    coef = np.repeat(rng.uniform(500.0, 3000.0, (n // 20, nc)), 20, axis=0)
    force = np.repeat(rng.uniform(-500.0, 500.0, (n // 20, nc)), 20, axis=0)
    res = simulate(v, None, speed_mps=20.0, duration_s=n * 1e-3, road_arrays=(rz, rv),
                   commands=(modes, coef, force))  # fmt: skip
    out_c, out_f = np.empty_like(coef), np.empty_like(force)
    apply_actuator_history(pack_vehicle(v), nc, modes, coef, force, 1e-3, out_c, out_f)
    np.testing.assert_array_equal(res.aux, _records_with_lag(res, rz, rv, modes, out_c, out_f, 1))
    # with the step's own command instead, the records differ where the command changes
    own = _records_with_lag(res, rz, rv, modes, out_c, out_f, 0)
    differ = np.flatnonzero(np.any(res.aux != own, axis=(1, 2)))
    assert differ.size > 5 and set(differ) <= set(range(0, n, 20))  # first states of blocks


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "law"), CASES)
def test_lockstep_rig_holds_and_scores_as_the_csv(tmp_path, capsys, vehicle, law):
    domain = 110 + CASES.index((vehicle, law))
    out = tmp_path / "rig"
    r = subprocess.run(
        [sys.executable, "-m", "suspension_sim.cli", "run", "--mode", "lockstep", "--vehicle",
         vehicle, "--controller", law, *RUN, "--out", str(out), "--domain-id", str(domain),
         "--quiet"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    csv = _offline(tmp_path, vehicle, law, "csv")
    rig, _ = read_columns(out)
    offline, _ = read_columns(csv)
    _assert_same_columns(rig, offline, rtol=1e-12)
    assert _score(capsys, out, vehicle) == _score(capsys, csv, vehicle)
