"""``ridelab score`` and ``score_time_history`` (suspension_sim.metrics.score, cli_score)."""

import json
import math

import numpy as np
import pytest
from suspension_sim.cli.main import main
from suspension_sim.metrics.score import RecordWarning, score_time_history

REQUIRED_KEYS = {
    "body_acc_rms_mps2", "aw_mps2", "vdv_mps175", "mtvv_mps2", "crest_factor",
    "rms_method_sufficient", "comfort", "a8_time_to_action_h", "a8_time_to_limit_h", "third_octave",
}  # fmt: skip
QUARTER_KEYS = {
    "travel_rms_m", "travel_max_m", "dyn_tyre_force_rms_n", "dlc",
    "wheel_hop_share", "rainflow_cycles", "J", "J1", "J2", "J3",
}  # fmt: skip


def _write_csv(path, columns):
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return str(path)


def _sine_columns(duration_s=4.0, fs=500.0, amp=1.0, f=5.0):
    t = np.arange(int(duration_s * fs)) / fs
    return {"sim_time_s": t, "body_az_mps2": amp * np.sin(2 * math.pi * f * t)}


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------------------------------------
# error paths
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("missing", ["sim_time_s", "body_az_mps2"])
def test_missing_required_column(tmp_path, capsys, missing):
    cols = _sine_columns()
    del cols[missing]
    cols["distance_m"] = np.zeros(2000)
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2
    assert f"column '{missing}' is missing" in err
    assert err.startswith("ridelab score: error:")


def test_time_that_does_not_increase(tmp_path, capsys):
    cols = _sine_columns()
    cols["sim_time_s"][100] = cols["sim_time_s"][99]
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2 and "t: must increase strictly" in err


def test_non_uniform_time(tmp_path, capsys):
    cols = _sine_columns()
    cols["sim_time_s"][100:] += 0.5
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2 and "not uniform" in err


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nan_or_inf_value(tmp_path, capsys, bad):
    cols = _sine_columns()
    cols["travel_m"] = np.zeros(2000)
    cols["travel_m"][7] = bad
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2
    assert "column 'travel_m'" in err and "at row 7" in err and "must be finite" in err


def test_record_too_short_for_the_weighting(tmp_path, capsys):
    cols = _sine_columns(duration_s=1.0)
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2
    assert "too short for the frequency weighting" in err
    assert "at least 2 s (1000 samples)" in err


@pytest.mark.parametrize("name", ["travel_m_xx", "tyre_force_n_front"])
def test_unknown_corner_suffix(tmp_path, capsys, name):
    cols = _sine_columns()
    cols[name] = np.zeros(2000)
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2 and "is not known" in err and "_fl _fr _rl _rr" in err


def test_mixed_half_and_full_car_suffixes(tmp_path, capsys):
    cols = _sine_columns()
    cols["travel_m_f"] = np.zeros(2000)
    cols["travel_m_fl"] = np.zeros(2000)
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2 and "mix a half car" in err


def test_missing_file_and_non_numeric_cell(tmp_path, capsys):
    code, _, err = _run(capsys, ["score", str(tmp_path / "nope.csv")])
    assert code == 2 and "nope.csv" in err
    p = tmp_path / "b.csv"
    p.write_text("sim_time_s,body_az_mps2\n0,1\n0.1,abc\n")
    code, _, err = _run(capsys, ["score", str(p)])
    assert code == 2 and "'abc' is not a number" in err
    p.write_text("")
    code, _, err = _run(capsys, ["score", str(p)])
    assert code == 2 and "is empty" in err


def test_bad_options(tmp_path, capsys):
    path = _write_csv(tmp_path / "a.csv", _sine_columns())
    with pytest.raises(SystemExit) as exc:
        main(["score", path, "--weights", "1,2"])
    assert exc.value.code == 2
    assert "--weights" in capsys.readouterr().err
    code, _, err = _run(capsys, ["score", path, "--exposure-hours", "0"])
    assert code == 2 and "exposure_hours" in err
    code, _, err = _run(capsys, ["score", path, "--m2-kg", "-3"])
    assert code == 2 and "--m2-kg" in err
    code, _, err = _run(capsys, ["score", path, "--vehicle", "no-such-preset"])
    assert code == 2 and "no-such-preset" in err


def test_short_record_warns_with_the_standard_duration(tmp_path, capsys):
    path = _write_csv(tmp_path / "a.csv", _sine_columns())
    code, out, err = _run(capsys, ["score", path, "--json"])
    assert code == 0
    assert "warning: record of 4 s is shorter than" in err and "108 s" in err
    res = json.loads(out)
    assert res["warnings"]
    with pytest.warns(RecordWarning, match="shorter than"):
        score_time_history(_sine_columns())


# ---------------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------------


def test_json_of_a_sine_record(tmp_path, capsys):
    # 1 m/s^2 r.m.s. at 6.3 Hz: a_w = Wk(6.3) = 1.054
    cols = _sine_columns(duration_s=20.0, fs=1000.0, amp=math.sqrt(2), f=10**0.8)
    code, out, _ = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols), "--json"])
    assert code == 0
    res = json.loads(out)
    assert REQUIRED_KEYS <= set(res)
    assert res["body_acc_rms_mps2"] == pytest.approx(1.0, rel=1e-3)
    assert res["aw_mps2"] == pytest.approx(1.054, rel=0.01)
    assert res["comfort"] == ["uncomfortable"]  # 0.8 to 1.6 only (above 1.0)
    assert res["a8_time_to_action_h"] == pytest.approx(8 * (0.5 / res["aw_mps2"]) ** 2)
    assert res["a8_time_to_limit_h"] == pytest.approx(8 * (1.15 / res["aw_mps2"]) ** 2)
    band = {b["fc_hz"]: b for b in res["third_octave"]}
    assert band[6.3]["rms_mps2"] == pytest.approx(1.0, rel=0.01)  # not whole periods: leakage
    assert band[6.3]["fatigue_decreased_proficiency_mps2"] == pytest.approx(0.315)
    assert band[0.5]["exposure_limit_mps2"] is None
    assert res["rms_method_sufficient"] is True
    # sqrt(2) for a steady sine; the abrupt start of the record rings the weighting filter
    assert res["crest_factor"] == pytest.approx(math.sqrt(2), rel=0.05)


def test_table_output(tmp_path, capsys):
    cols = _sine_columns(duration_s=10.0)
    code, out, _ = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 0
    assert "aw_mps2 " in out and "m/s^2" in out and "1/3-octave" in out and "FDP" in out


def test_half_car_puts_tyre_and_travel_keys_under_corners():
    fs = 500.0
    t = np.arange(int(10 * fs)) / fs
    # the columns of a ridelab simulate half-car record: no plain body_az_mps2, heave at the CG
    cols = {
        "sim_time_s": t,
        "heave_acc_mps2": np.sin(2 * math.pi * 2 * t),
        "pitch_rad": 0.01 * np.sin(t),
    }
    for s, f_stat in (("f", 4000.0), ("r", 3500.0)):
        cols[f"body_az_mps2_{s}"] = 2.0 * np.sin(2 * math.pi * 2 * t)
        cols[f"body_z_m_{s}"] = 0.02 * np.sin(2 * math.pi * 2 * t)
        cols[f"travel_m_{s}"] = 0.01 * np.sin(2 * math.pi * 1.5 * t)
        cols[f"tyre_force_n_{s}"] = f_stat + 300 * np.sin(2 * math.pi * 9 * t)
        cols[f"static_tyre_force_n_{s}"] = np.full(t.size, f_stat)
        cols[f"damper_force_n_{s}"] = 200 * np.sin(2 * math.pi * 3 * t)
    with pytest.warns(RecordWarning):
        res = score_time_history(cols, travel_limit_m=0.005)
    assert set(res["corners"]) == {"f", "r"}
    front = res["corners"]["f"]
    assert front["dlc"] == pytest.approx(300 / math.sqrt(2) / 4000, rel=1e-3)
    assert front["travel_max_m"] == pytest.approx(0.01, rel=1e-3)
    assert 0.0 < front["travel_beyond_limit_share"] < 1.0
    assert front["wheel_hop_share"] == 0.0
    assert front["rainflow_cycles"] > 0
    assert "dlc" not in res and "J" not in res
    assert res["body_acc_rms_mps2"] == pytest.approx(1 / math.sqrt(2), rel=1e-3)  # heave_acc
    assert front["body_acc_rms_mps2"] == pytest.approx(math.sqrt(2), rel=1e-3)  # az_f
    assert front["aw_mps2"] == pytest.approx(math.sqrt(2) * 0.5314, rel=0.03)  # Wk(2 Hz), start
    assert front["body_z_peak_to_peak_m"] == pytest.approx(0.04, rel=1e-3)
    assert "ignored_columns" not in res
    assert res["pitch_rms_rad"] == pytest.approx(0.01 / math.sqrt(2), rel=0.05)


def test_event_input_gets_settling_time():
    # body follows a step in the road with a damped response: settling time after the step
    fs = 500.0
    t = np.arange(int(12 * fs)) / fs
    road = np.where(t >= 1.0, 0.05, 0.0)
    tau = np.maximum(t - 1.0, 0.0)
    zeta, wn = 0.3, 2 * math.pi * 1.2
    wd = wn * math.sqrt(1 - zeta**2)
    zs = np.where(t >= 1.0, 0.05 * (1 - np.exp(-zeta * wn * tau) * np.cos(wd * tau)), 0.0)
    az = np.gradient(np.gradient(zs, 1 / fs), 1 / fs)
    with pytest.warns(RecordWarning):
        res = score_time_history(
            {"sim_time_s": t, "body_az_mps2": az, "body_z_m": zs, "road_z_m": road}
        )
    assert res["event_start_time_s"] == pytest.approx(1.0, abs=1 / fs)
    bound = math.log(50) / (zeta * wn)
    assert bound - math.pi / wd - 0.01 <= res["settling_time_s"] <= bound + 0.01
    assert res["body_z_peak_to_peak_m"] == pytest.approx(zs.max() - zs.min())


# ---------------------------------------------------------------------------------------------
# cross-check against the exact stationary values of linear.py
# ---------------------------------------------------------------------------------------------


def _linear_quarter_run(speed_mps, gd_n0_m3=256e-6, period_s=60.0, fs=500.0, seed=3):
    """Simulate the linear verros2005 car on a periodic ISO 8608 road (two periods).

    The road is a harmonic superposition on the grid n_k = k / L (band 0.2-90 m, the road
    generator's default), so over one period the mean squares of the steady response equal
    the stationary values on that grid.  Integration: exact first-order-hold discretisation
    of linear.state_space (scipy.signal.dlsim).  Returns the ``ridelab simulate`` columns of
    the second period.
    """
    from scipy import signal
    from suspension_sim.linear import state_space
    from suspension_sim.model.vehicle import static_equilibrium
    from suspension_sim.model.vehicle_file import load_vehicle

    v = load_vehicle("verros2005")
    ss = state_space(v)
    n = int(period_s * fs)
    length_m = speed_mps * period_s
    k = np.arange(n // 2 + 1)
    nk = k / length_m
    inband = (nk >= 1 / 90.0) & (nk <= 1 / 0.2)
    gd = np.where(inband, gd_n0_m3 * (np.maximum(nk, 1e-12) / 0.1) ** -2.0, 0.0)
    amp = np.sqrt(2.0 * gd / length_m)
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, k.size)
    coef = amp * np.exp(1j * phase) * n / 2
    z = np.fft.irfft(coef, n)
    zdot = np.fft.irfft(coef * 2j * np.pi * nk * speed_mps, n)
    dsys = ss.to_scipy().to_discrete(1 / fs, method="foh")
    _, y, _ = signal.dlsim(dsys, np.column_stack([np.tile(z, 2), np.tile(zdot, 2)]))
    o = {name: y[n:, i] for i, name in enumerate(ss.output_names)}
    f_stat = float(static_equilibrium(v).tyre_force_n[0])
    c2 = v.linear_corners()[0].c_nspm
    return v, {
        "sim_time_s": np.arange(n) / fs,
        "road_z_m": z,
        "body_z_m": o["body_z"],
        "wheel_z_m": o["wheel_z"],
        "body_az_mps2": o["body_acc"],
        "travel_m": o["travel"],
        "tyre_force_n": f_stat + o["tyre_force"],
        "static_tyre_force_n": np.full(n, f_stat),
        "damper_force_n": -c2 * o["travel_rate"],
        "contact": np.ones(n),
    }


@pytest.mark.parametrize("speed_mps", [10.0, 30.0])
def test_j_from_score_matches_exact_stationary_j(tmp_path, capsys, speed_mps):
    from suspension_sim.linear import stationary_performance_index

    vehicle, cols = _linear_quarter_run(speed_mps)
    exact = stationary_performance_index(vehicle, 256e-6, 2.0, speed_mps)
    path = _write_csv(tmp_path / "run.csv", cols)
    # m2, k2 from the vehicle file, and m2 derived from the record (no vehicle given)
    for extra in (["--vehicle", "verros2005"], []):
        code, out, _ = _run(capsys, ["score", path, "--json", *extra])
        assert code == 0
        res = json.loads(out)
        assert REQUIRED_KEYS | QUARTER_KEYS <= set(res)
        for key in ("J1", "J2", "J3", "J"):
            assert res[key] == pytest.approx(float(getattr(exact, key)), rel=0.02), (extra, key)
    assert res["vehicle_parameters"]["m2_kg"] == pytest.approx(375.0, rel=1e-3)


def test_rainflow_matrix_option_and_fast_csv_reader(tmp_path, capsys):
    fs = 500.0
    t = np.arange(int(10 * fs)) / fs
    cols = {
        "sim_time_s": t,
        "body_az_mps2": np.sin(2 * math.pi * 2 * t),
        "damper_force_n": 100 * np.sin(2 * math.pi * 3 * t) + 30 * np.sin(2 * math.pi * 11 * t),
    }
    path = tmp_path / "a.csv"
    _write_csv(path, cols)
    text = path.read_text()
    path.write_text("# written by a test\n" + text)
    code, out, _ = _run(capsys, ["score", str(path), "--json", "--rainflow-bins", "8"])
    assert code == 0
    res = json.loads(out)
    rm = res["rainflow_range_mean"]
    assert np.array(rm["counts"]).shape == (8, 8)
    assert np.sum(rm["counts"]) == pytest.approx(res["rainflow_cycles"])
    assert res["rainflow_load"] == "damper_force_n"
    # the table output leaves the matrix out
    code, out, _ = _run(capsys, ["score", str(path), "--rainflow-bins", "8"])
    assert code == 0 and "rainflow_range_mean" not in out and "rainflow_cycles" in out


def test_horizontal_and_rotational_axes_enter_comfort_and_health():
    fs = 500.0
    t = np.arange(int(10 * fs)) / fs
    f = 1.0  # Wd(1 Hz) = 1.011, We(1 Hz) = |We(1)|
    s = math.sqrt(2) * np.sin(2 * math.pi * f * t)
    cols = {
        "sim_time_s": t,
        "body_az_mps2": 0.2 * s,
        "body_ax_mps2": 0.5 * s,
        "pitch_acc_radps2": 1.0 * s,
    }
    with pytest.warns(RecordWarning):
        res = score_time_history(cols)
    from suspension_sim.metrics import iso2631

    assert res["aw_x_mps2"] == pytest.approx(0.5 * 1.011, rel=0.03)
    we = float(iso2631.weighting_gain("e", f))
    assert res["aw_pitch_radps2"] == pytest.approx(we, rel=0.03)
    # comfort: k = 1 for x and z, 0.4 m/rad for pitch; health: 1.4 a_wx is the highest
    assert res["vibration_total_value_mps2"] == pytest.approx(
        math.sqrt(res["aw_x_mps2"] ** 2 + res["aw_mps2"] ** 2 + (0.4 * res["aw_pitch_radps2"]) ** 2)
    )
    assert res["aw_health_mps2"] == pytest.approx(1.4 * res["aw_x_mps2"])
    assert res["a8_mps2"] == pytest.approx(res["aw_health_mps2"])


# ---------------------------------------------------------------------------------------------
# channel names: old CSVs still read
# ---------------------------------------------------------------------------------------------

#: Header of a ``ridelab simulate`` half-car CSV before the channels carried units.
OLD_HALF_CAR_HEADER = (
    "t,x,road_f,road_r,zs_f,zs_r,zu_f,zu_r,az_f,az_r,travel_f,travel_r,tyre_force_f,"
    "tyre_force_r,static_tyre_force_f,static_tyre_force_r,damper_force_f,damper_force_r,"
    "contact_f,contact_r,heave,heave_acc,pitch,pitch_acc"
)


@pytest.mark.parametrize("preset", ["verros2005", "astra-half", "semar-t"])
def test_old_format_csv_scores_as_the_new_one(tmp_path, capsys, preset):
    from road_publisher.spec import parse_road_spec
    from suspension_sim.model.channels import OLD_NAMES
    from suspension_sim.model.simulate import simulate, write_csv
    from suspension_sim.model.vehicle_file import load_vehicle

    v = load_vehicle(preset)
    res = simulate(v, parse_road_spec("iso8608:C", seed=3), speed_mps=15.0, duration_s=3.0)
    new = write_csv(res, tmp_path / "new.csv")
    header, body = new.read_text().split("\n", 1)
    names = header.split(",")
    assert names[:2] == ["sim_time_s", "distance_m"] and "body_az_mps2" in header
    assert not set(names) & (set(OLD_NAMES) - set(OLD_NAMES.values()))  # no old name written
    to_old = {n: o for o, n in OLD_NAMES.items()}
    old_names = []
    for n in names:
        stem, _, corner = n.rpartition("_")
        if n in to_old:
            old_names.append(to_old[n])
        elif corner in ("fl", "fr", "rl", "rr", "f", "r") and stem in to_old:
            old_names.append(f"{to_old[stem]}_{corner}")
        else:
            old_names.append(n)  # contact, contact_f: unchanged
    old = tmp_path / "old.csv"
    old.write_text(",".join(old_names) + "\n" + body)
    if v.model == "half":
        assert ",".join(old_names) == OLD_HALF_CAR_HEADER
    scores = []
    for path in (new, old):
        code, out, _ = _run(capsys, ["score", str(path), "--json", "--vehicle", preset])
        assert code == 0
        scores.append(json.loads(out))
    assert scores[0] == scores[1]
    assert "ignored_columns" not in scores[1]


def test_old_and_new_name_of_one_channel_is_an_error(tmp_path, capsys):
    cols = _sine_columns()
    cols["az"] = cols["body_az_mps2"]
    code, _, err = _run(capsys, ["score", _write_csv(tmp_path / "a.csv", cols)])
    assert code == 2 and "'az': is the old name of 'body_az_mps2'" in err
