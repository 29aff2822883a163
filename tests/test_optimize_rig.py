"""A chosen design re-run through the ROS rig in lockstep scores as predicted (issue 8).

``ridelab verify`` replays the problem's road samples through ``ridelab run --mode
lockstep`` (every node its own process) and scores the bags with the optimiser's metric
code. The rig test uses ROS domain 100 (this file owns 100-104) with localhost-only
discovery.

k = 3: a check passes when ``|rig - predicted| <= 3`` Monte Carlo standard errors of the
prediction (the standard error of the mean objective over the road samples), the usual
3-sigma band: were the rig an independent draw of R roads it would fail a correct design
in well under 1 % of cases per metric (normal approximation). But the rig replays the
very same roads (common random numbers), so the difference is rounding only; the test
asserts that too: the rig's per-run statistics equal the scalar simulator's bit for bit,
and the batch kernel's prediction to 1e-9 relative.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from suspension_sim.cli.main import main
from suspension_sim.optimize import problem_from_dict, run_optimization, write_outputs
from suspension_sim.optimize.verify import MetricCheck, design_problem, monte_carlo_se

K = 3.0

PROBLEM = {
    "name": "verify-small",
    "vehicle": "qcm-inerter",
    "variables": [
        {"path": "corners.*.damper.c_nspm", "min": 1000, "max": 5000},
        {"path": "corners.*.spring.k_npm", "min": 20000, "max": 50000},
        {"path": "corners.*.inerter_kg", "min": 0, "max": 200},
    ],
    "objectives": [
        {"metric": "body_acc_rms_mps2"},
        {"metric": "dlc"},
        {"metric": "travel_rms_m"},
    ],
    "constraints": [
        {"metric": "travel_max_m", "max": 0.2},
        {"metric": "damper_force_max_n", "max": 10000},
        {"metric": "f_wheel_hz", "max": 20},
    ],
    "excitation": {
        "roads": {
            "classes": ["C"],
            "speeds_kmh": [72],
            "samples": 3,
            "duration_s": 1.5,
            "dt_s": 0.001,
            "transient_s": 0.5,
            "seed": 3,
        }
    },
    "evaluation": "time",
    "algorithm": {"name": "nsga2", "pop_size": 6, "n_gen": 2, "seed": 1},
}


@pytest.mark.ros
@pytest.mark.slow
def test_knee_design_through_the_lockstep_rig_scores_as_predicted(tmp_path: Path, capsys) -> None:
    pfile = tmp_path / "problem.yaml"
    pfile.write_text(yaml.safe_dump(PROBLEM, sort_keys=False))
    res = run_optimization(problem_from_dict(PROBLEM), progress=False)
    write_outputs(res, tmp_path / "opt")
    knee = tmp_path / "opt" / "designs" / "knee.yaml"
    out = tmp_path / "verify"
    code = main(
        ["verify", str(knee), "--problem", str(pfile), "--out", str(out), "--domain-id", "100"]
        + ["--k", str(K), "--quiet"]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "PASS" in printed and "body_acc_rms_mps2" in printed
    rep = json.loads((out / "verify.json").read_text())
    assert len(rep["runs"]) == 3 and rep["roads_identical"]
    # the prediction is the optimiser's own value of the knee design
    knee_metrics = res.metrics[res.chosen["knee"]]
    checks = {c["metric"]: c for c in rep["checks"]}
    for metric, c in checks.items():
        np.testing.assert_allclose(c["predicted"], knee_metrics[metric], rtol=1e-12)
    measured = [c for c in rep["checks"] if c["rig"] is not None]
    assert {c["metric"] for c in measured} == {
        "body_acc_rms_mps2", "dlc", "travel_rms_m", "travel_max_m", "damper_force_max_n",
    }  # fmt: skip
    for c in measured:
        assert c["se"] > 0, c
        assert abs(c["rig"] - c["predicted"]) <= K * c["se"], c  # within the Monte Carlo error
        assert c["rel_diff"] < 1e-9, c  # ... and in fact the same number (same roads)
        assert c["offline"] == c["rig"], c  # rig = scalar simulator on the same road, exactly
    assert rep["rig_vs_offline_max_rel"] == 0.0
    assert rep["rig_vs_prediction_max_rel"] < 1e-9
    # every bag is a real rig run: lockstep, the design's vehicle, the replayed road file
    from suspension_sim.bag.reader import read_bag

    bag = read_bag(rep["runs"][0]["bag"])
    assert bag.config["mode"] == "lockstep"
    assert bag.config["road"]["road_type"] == "csv"
    assert bag.config["vehicle"]["corners"]["corner"]["damper"]["c_nspm"] == pytest.approx(
        float(res.X[res.chosen["knee"], 0])
    )
    per_run = rep["per_run"]["body_acc_rms_mps2"]
    np.testing.assert_allclose(per_run["rig"], per_run["predicted"], rtol=1e-9)
    assert np.ptp(per_run["rig"]) > 0  # three different roads


@pytest.mark.ros
@pytest.mark.slow
def test_controller_design_through_the_rig_equals_its_closed_loop_prediction(
    tmp_path: Path, capsys
) -> None:
    """A sky-hook gain design: the controller node runs the law the prediction compiled in.

    Controller problems are predicted by the scalar closed loop (one ``simulate`` per road).
    The rig's states equal it bit for bit (travel peaks identical); its published
    accelerations hold the command of the previous step (``VehicleState`` convention) where
    ``simulate`` columns use the command of the step, so J differs slightly: within k = 3
    standard errors, and exactly what the offline closed loop gives in the rig's convention.
    """
    problem = {
        "name": "verify-skyhook",
        "vehicle": "verros2005",
        "controller": "skyhook-dual",
        "variables": [{"path": "controller.csky", "min": 500, "max": 60000}],
        "objectives": [{"metric": "J"}],
        "constraints": [{"metric": "travel_max_m", "max": 0.2}],
        "excitation": PROBLEM["excitation"] | {
            "roads": PROBLEM["excitation"]["roads"] | {"samples": 2, "classes": ["B"]}
        },
        "algorithm": {"name": "ga", "pop_size": 4, "n_gen": 1, "seed": 1},
    }  # fmt: skip
    pfile = tmp_path / "problem.yaml"
    pfile.write_text(yaml.safe_dump(problem, sort_keys=False))
    out = tmp_path / "verify"
    code = main(
        ["verify", "verros2005", "--problem", str(pfile), "--out", str(out)]
        + ["--controller", "skyhook-dual,csky=20000", "--domain-id", "101", "--quiet"]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    rep = json.loads((out / "verify.json").read_text())
    checks = {c["metric"]: c for c in rep["checks"]}
    for c in checks.values():
        assert c["rig"] == c["offline"], c  # the rig publishes what the offline loop gives
        assert abs(c["rig"] - c["predicted"]) <= K * c["se"] and c["se"] > 0, c
    assert checks["travel_max_m"]["rig"] == checks["travel_max_m"]["predicted"]  # same states
    assert checks["J"]["rel_diff"] < 0.02  # acceleration sampled before/after the command
    assert rep["rig_vs_offline_max_rel"] == 0.0
    from suspension_sim.bag.reader import read_bag

    bag = read_bag(rep["runs"][0]["bag"])
    assert bag.config["controller"].startswith("skyhook-dual")
    assert "csky=20000" in bag.config["controller"]


def test_monte_carlo_standard_error_of_rms_and_peak_metrics() -> None:
    rng = np.random.default_rng(0)
    r = np.sqrt(rng.uniform(1.0, 4.0, 400))  # per-run RMS values
    value = float(np.sqrt(np.mean(r**2)))
    se = monte_carlo_se("body_acc_rms_mps2", value, r)
    # delta method against the spread of the RMS over many independent sets of 20 runs
    sets = np.sqrt(np.mean(rng.uniform(1.0, 4.0, (4000, 20)), axis=1))
    assert se * np.sqrt(400 / 20) == pytest.approx(np.std(sets), rel=0.1)
    peaks = np.array([1.0, 2.0, 3.0])
    assert monte_carlo_se("damper_force_max_n", 3.0, peaks) == pytest.approx(1.0 / np.sqrt(3))
    assert np.isnan(monte_carlo_se("dlc", 0.2, np.array([0.2])))


def test_checks_fail_outside_k_standard_errors() -> None:
    ok = MetricCheck("dlc", "objective", 0.20, 0.2029, 0.2029, 0.001, 3.0)
    bad = MetricCheck("dlc", "objective", 0.20, 0.2031, 0.2031, 0.001, 3.0)
    model = MetricCheck("f_wheel_hz", "constraint", 11.9, None, None, None, 3.0)
    assert ok.passed and not bad.passed and model.passed is None
    assert bad.z == pytest.approx(3.1)


def test_design_file_is_read_back_and_bad_designs_are_refused(tmp_path: Path) -> None:
    p = problem_from_dict(PROBLEM)
    x = np.array([2345.0, 31000.0, 12.5])
    from suspension_sim.optimize.problem import design_data

    f = tmp_path / "d.yaml"
    f.write_text(yaml.safe_dump(design_data(p, x)))
    p2, x2, spec = design_problem(p, str(f))
    np.testing.assert_array_equal(x2, x)
    assert spec == "passive"
    with pytest.raises(ValueError, match="is a half car"):
        design_problem(p, "astra-half")
    from suspension_sim.optimize.verify import verify_design

    one = problem_from_dict(
        PROBLEM | {"excitation": {"roads": {"classes": ["C"], "speeds_kmh": [72], "samples": 1}}}
    )
    with pytest.raises(ValueError, match="samples.*at least two road samples"):
        verify_design(one, str(f), tmp_path / "v")
    with pytest.raises(ValueError, match="'--k'"):
        verify_design(p, str(f), tmp_path / "v", k=0.0)
    ctrl = problem_from_dict(
        PROBLEM
        | {
            "vehicle": "verros2005",
            "controller": "skyhook-dual",
            "variables": [{"path": "controller.csky", "min": 500, "max": 4000}],
            "objectives": [{"metric": "J"}],
            "constraints": [],
            "algorithm": {"name": "ga", "pop_size": 4, "n_gen": 1, "seed": 1},
        }
    )
    with pytest.raises(ValueError, match="names no controller"):
        design_problem(ctrl, "verros2005")
    _, xc, specc = design_problem(ctrl, "verros2005", "skyhook-dual,csky=1500.0")
    assert xc.tolist() == [1500.0] and specc == "skyhook-dual,csky=1500.0"
