"""Issues 3 and 4 acceptance: Monte Carlo on ISO 8608 class-C roads = exact stationary theory.

One set of runs serves both checks: Verros et al. 2005's nominal linear quarter car
(``verros2005``, tyre kept in contact so that the model is the linear one) over
``N_ROADS`` streamed class-C roads (``iso8608:C,seed=k``: geometric mean
Gd(n0) = 256e-6 m^3, w = 2, wavelengths 0.2-90 m, dx = 0.01 m) at 20 m/s, 1 ms RK4.
The first ``TRANSIENT_S`` of each run are discarded (the body mode decays as exp(-1.7 t)).

- issue 3: pooled RMS of body acceleration, suspension travel and dynamic tyre force
  within 2 % of :func:`suspension_sim.linear.stationary_rms` over the generator's band;
- issue 4: J of Verros et al. 2005 eq. 8 from the scorer behind ``ridelab score``
  (:func:`suspension_sim.metrics.score.score_time_history`), averaged over the runs,
  within 2 % of :func:`suspension_sim.linear.stationary_performance_index`.

Statistical error (docs/linear-analysis.md): the relative standard error of a mean
square estimated from a total record ``T`` is ``sqrt(int G^2 df / T) / int G df``; with
the equivalent bandwidths of this car (body acc. 10 Hz, travel 2.0 Hz, tyre force
12 Hz) and 100 x 60 s it is 0.4 % / 0.9 % / 0.4 % on the mean squares, i.e. 2 % is more
than 4 standard errors of the RMS of the worst output (travel).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from suspension_sim.model.simulate import simulate
from suspension_sim.model.vehicle_file import load_vehicle

from suspension_sim import linear

N_ROADS = 100
SPEED_MPS = 20.0
RECORD_S = 60.0
TRANSIENT_S = 5.0
GD_CLASS_C = 256e-6
BAND_M = (0.2, 90.0)  # road_publisher.iso8608.WAVELENGTH_MIN_M / _MAX_M
OUTPUTS = ("body_acc", "travel", "tyre_force")
WEIGHTS = (1 / 3, 1 / 3, 1 / 3)


def linear_verros_car():
    """``verros2005`` with the tyre always in contact (the linear model of eq. 1)."""
    car = load_vehicle("verros2005")
    corner = car.corners[0]
    corner = dataclasses.replace(corner, tyre=dataclasses.replace(corner.tyre, lift_off=False))
    return dataclasses.replace(car, corners=(corner,))


@pytest.fixture(scope="module")
def runs():
    """Columns (as ``ridelab simulate`` writes them) of every run after the transient."""
    car = linear_verros_car()
    out = []
    for seed in range(N_ROADS):
        res = simulate(
            car,
            f"iso8608:C,seed={seed}",
            speed_mps=SPEED_MPS,
            duration_s=TRANSIENT_S + RECORD_S,
        )
        keep = res.t >= TRANSIENT_S - 1e-9
        out.append({k: np.asarray(v)[keep] for k, v in res.columns().items()})
    return car, out


@pytest.mark.slow
def test_monte_carlo_rms_matches_stationary_theory(runs):
    car, cols = runs
    mean_square = np.array(
        [
            [
                np.mean(c["body_az_mps2"] ** 2),
                np.mean(c["travel_m"] ** 2),
                np.mean((c["tyre_force_n"] - c["static_tyre_force_n"]) ** 2),
            ]
            for c in cols
        ]
    )
    mc = np.sqrt(mean_square.mean(axis=0))
    ss = linear.state_space(car, OUTPUTS)
    exact = linear.stationary_rms(ss, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M)
    rel = mc / exact - 1.0
    for name, r, m, e in zip(OUTPUTS, rel, mc, exact, strict=True):
        assert abs(r) < 0.02, f"{name}: Monte Carlo RMS {m:.6g} vs exact {e:.6g} ({r:+.2%})"


@pytest.mark.slow
def test_scored_performance_index_matches_stationary_theory(runs):
    from suspension_sim.metrics.score import score_time_history

    car, cols = runs
    masses = {
        "m2_kg": car.body.mass_kg,
        "k2_npm": car.linear_corners()[0].k_npm,
        "g_mps2": car.gravity_mps2,
    }
    scored = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # records shorter than ISO 2631-1 recommends
        for c in cols:
            res = score_time_history(c, weights=WEIGHTS, masses=masses)
            scored.append([res["J1"], res["J2"], res["J3"], res["J"]])
    J_mc = np.mean(scored, axis=0)
    J = linear.stationary_performance_index(
        car, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M, weights=WEIGHTS
    )
    exact = np.array([J.J1, J.J2, J.J3, J.J])
    rel = J_mc / exact - 1.0
    assert abs(rel[3]) < 0.02, f"J: scored {J_mc[3]:.6g} vs exact {exact[3]:.6g} ({rel[3]:+.2%})"
    # each term is a mean square: twice the RMS tolerance of issue 3
    for name, r in zip(("J1", "J2", "J3"), rel[:3], strict=True):
        assert abs(r) < 0.04, f"{name}: {r:+.2%}"


@pytest.mark.slow
def test_two_track_monte_carlo_uses_the_generator_coherence():
    """Semar-T on two-track class-C roads (isotropic coherence of road_publisher.tracks):
    the exact RMS with ``coherence=gamma(n)`` matches; the in-phase assumption would not
    (roll acceleration is 7 times smaller with identical tracks)."""
    from road_publisher.tracks import isotropic_coherence

    car = load_vehicle("semar-t")
    width = car.body.track_front_m
    names = ("body_acc", "roll_acc", "tyre_force_rr")
    ss = linear.state_space(car, names)
    gamma = lambda n: isotropic_coherence(n, width)  # noqa: E731
    exact = linear.stationary_rms(ss, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M, coherence=gamma)
    in_phase = linear.stationary_rms(ss, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M)
    ms = []
    for seed in range(40):
        res = simulate(
            car,
            f"iso8608:C,seed={seed},tracks=2,track_width={width}",
            speed_mps=SPEED_MPS,
            duration_s=TRANSIENT_S + RECORD_S,
        )
        c = res.columns()
        keep = res.t >= TRANSIENT_S - 1e-9
        y = np.column_stack(
            [
                c["heave_acc_mps2"],
                c["roll_acc_radps2"],
                c["tyre_force_n_rr"] - c["static_tyre_force_n_rr"],
            ]
        )
        ms.append(np.mean(y[keep] ** 2, axis=0))
    mc = np.sqrt(np.mean(ms, axis=0))
    rel = mc / exact - 1.0
    for name, r in zip(names, rel, strict=True):
        assert abs(r) < 0.03, f"{name}: {r:+.2%}"
    assert mc[1] > 5 * in_phase[1]


if __name__ == "__main__":  # tools/run python tests/test_crosscheck_random.py: print the numbers
    from suspension_sim.metrics.score import score_time_history

    car, cols = runs.__wrapped__()
    ms = np.array(
        [
            [
                np.mean(c["body_az_mps2"] ** 2),
                np.mean(c["travel_m"] ** 2),
                np.mean((c["tyre_force_n"] - c["static_tyre_force_n"]) ** 2),
            ]
            for c in cols
        ]
    )
    mc = np.sqrt(ms.mean(axis=0))
    se = 0.5 * ms.std(axis=0, ddof=1) / ms.mean(axis=0) / np.sqrt(len(cols))
    ss = linear.state_space(car, OUTPUTS)
    exact = linear.stationary_rms(ss, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M)
    lyap = linear.stationary_rms_lyapunov(ss, GD_CLASS_C, SPEED_MPS, f_max_hz=SPEED_MPS / 0.2)
    print(
        f"{N_ROADS} class-C roads x {RECORD_S:g} s at {SPEED_MPS:g} m/s (verros2005, no lift-off)"
    )
    print(f"{'output':12s} {'Monte Carlo':>12s} {'exact band':>12s} {'MC/exact-1':>11s} "
          f"{'std err':>8s} {'Lyapunov':>12s}")  # fmt: skip
    for i, name in enumerate(OUTPUTS):
        print(f"{name:12s} {mc[i]:12.6g} {exact[i]:12.6g} {mc[i] / exact[i] - 1:+11.3%} "
              f"{se[i]:8.2%} {lyap[i]:12.6g}")  # fmt: skip
    masses = {"m2_kg": car.body.mass_kg, "k2_npm": 15e3, "g_mps2": car.gravity_mps2}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        keys = ("J1", "J2", "J3", "J")
        scored = np.array(
            [[score_time_history(c, weights=WEIGHTS, masses=masses)[k] for k in keys] for c in cols]
        )
    J = linear.stationary_performance_index(
        car, GD_CLASS_C, 2.0, SPEED_MPS, band_m=BAND_M, weights=WEIGHTS
    )
    for k, e in zip(("J1", "J2", "J3", "J"), (J.J1, J.J2, J.J3, J.J), strict=True):
        m = scored[:, ("J1", "J2", "J3", "J").index(k)].mean()
        print(f"{k:3s} scored {m:.6g}  exact {e:.6g}  {m / e - 1:+.3%}")


def test_ridelab_score_cli_gives_the_library_J(tmp_path, capsys):
    """``ridelab score run.csv --vehicle verros2005 --json`` reports the J that
    ``score_time_history`` computes from the same run (CSV keeps 10 digits)."""
    import json

    from suspension_sim.cli.main import main
    from suspension_sim.metrics.score import score_time_history
    from suspension_sim.model.simulate import write_csv

    car = linear_verros_car()
    res = simulate(car, "iso8608:C,seed=3", speed_mps=SPEED_MPS, duration_s=20.0)
    path = write_csv(res, tmp_path / "run.csv")
    assert main(["score", str(path), "--vehicle", "verros2005", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    masses = {"m2_kg": 375.0, "k2_npm": 15e3, "g_mps2": car.gravity_mps2}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lib = score_time_history(res.columns(), weights=WEIGHTS, masses=masses)
    for key in ("J1", "J2", "J3", "J"):
        np.testing.assert_allclose(cli[key], lib[key], rtol=1e-6, err_msg=key)
