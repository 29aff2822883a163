"""Hardware-in-the-loop building blocks without a ROS graph: command validation, the sensor
model, the velocity estimator, fault draws, the battery and the scorecard helpers."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest
from suspension_sim.control.gate import parse_accepted_modes, validate_command
from suspension_sim.rig import hil

C_MAX = np.array([4275.0])
ALL = frozenset({0, 1, 2})


@pytest.mark.parametrize(
    "mode, coef, force, accepted, words",
    [
        (1, [math.nan], [0.0], ALL, "not finite"),
        (1, [math.inf], [0.0], ALL, "not finite"),
        (1, [-1.0], [0.0], ALL, "negative"),
        (1, [4276.0], [0.0], ALL, "above c_max 4275"),
        (2, [0.0], [math.nan], ALL, "force nan"),
        (2, [0.0], [100.0], frozenset({0, 1}), "mode 2 (force) is not accepted"),
        (7, [0.0], [0.0], ALL, "mode 7 (unknown)"),
    ],
)
def test_invalid_commands_are_rejected_with_the_reason(mode, coef, force, accepted, words):
    why = validate_command(mode, np.array(coef), np.array(force), C_MAX, accepted)
    assert words in why


def test_valid_commands_pass():
    assert validate_command(1, np.array([4275.0]), np.zeros(1), C_MAX, ALL) == ""
    assert validate_command(1, np.array([0.0]), np.zeros(1), C_MAX, ALL) == ""
    # a passive command carries no coefficient: NaN in the unused fields does not matter
    assert validate_command(0, np.array([math.nan]), np.array([math.nan]), C_MAX, ALL) == ""
    # only the vehicle's corners are looked at
    coef = np.array([1000.0, math.nan, math.nan, math.nan])
    assert validate_command(1, coef, np.zeros(4), C_MAX, ALL) == ""


def test_accepted_modes_parse_and_refuse_unknown_names():
    assert parse_accepted_modes("passive, coefficient") == frozenset({0, 1})
    with pytest.raises(ValueError, match="'torque' is not allowed"):
        parse_accepted_modes("passive,torque")
    with pytest.raises(ValueError, match="empty"):
        parse_accepted_modes(" , ")


def test_sensor_model_is_seeded_noisy_biased_and_quantised():
    from suspension_sim.model.sensors import SensorModel, parse_sensor_spec

    cfg = parse_sensor_spec("travel_noise=1e-3,travel_bias=2e-3,travel_res=1e-4,seed=7")
    truth = np.zeros((15, 4))
    truth[3, 0] = 0.01  # travel_m
    truth[2, 0] = 1.0  # body_az_mps2

    def samples(config):
        m = SensorModel(config, 1, 1e-3)
        return np.array([m.sample(truth, k)[:, 0].copy() for k in range(5000)])

    a, b = samples(cfg), samples(cfg)
    np.testing.assert_array_equal(a, b)  # deterministic for a seed
    travel = a[:, 1]
    assert abs(travel.mean() - 0.012) < 1e-4  # truth + bias
    assert abs(travel.std() - 1e-3) < 1e-4  # noise
    np.testing.assert_allclose(travel / 1e-4, np.round(travel / 1e-4), atol=1e-6)  # quantised
    other = samples(parse_sensor_spec("travel_noise=1e-3,seed=8"))
    assert not np.array_equal(other[:, 1], travel)
    ideal = samples(parse_sensor_spec("ideal"))
    np.testing.assert_array_equal(ideal[:, 0], 1.0)


def test_sensor_spec_refuses_bad_keys_and_rates():
    from suspension_sim.model.sensors import SensorModel, parse_sensor_spec

    with pytest.raises(ValueError, match="'gyro_noise=1' is not allowed"):
        parse_sensor_spec("gyro_noise=1")
    with pytest.raises(ValueError, match="must be >= 0"):
        parse_sensor_spec("travel_noise=-1")
    with pytest.raises(ValueError, match="above the integration rate"):
        SensorModel(parse_sensor_spec("rate_hz=5000"), 1, 1e-3)
    assert SensorModel(parse_sensor_spec("rate_hz=250"), 1, 1e-3).steps_per_sample == 4


def test_estimator_recovers_velocities_of_a_body_and_wheel_motion():
    """Body 1.2 Hz and wheel 10 Hz sine motions with a biased accelerometer."""
    from controller_node.estimator import VelocityEstimator

    dt = 1e-3
    t = np.arange(0.0, 10.0, dt)
    wb, ww = 2 * np.pi * 1.2, 2 * np.pi * 10.0
    zb, zw = 0.02 * np.sin(wb * t), 0.005 * np.sin(ww * t)
    vb, vw = 0.02 * wb * np.cos(wb * t), 0.005 * ww * np.cos(ww * t)
    ab, aw = -(wb**2) * zb + 0.05, -(ww**2) * zw  # 0.05 m/s^2 bias on the body sensor
    est = VelocityEstimator(1, dt)
    out = np.array([est.update([ab[k]], [zb[k] - zw[k]], [aw[k]])[0].copy() for k in range(t.size)])
    late = t > 8.0
    rel = lambda e, x: np.sqrt(np.mean((e - x) ** 2)) / np.sqrt(np.mean(x**2))  # noqa: E731
    assert rel(out[late, 1], vb[late]) < 0.25  # body velocity (two 0.1 Hz high-pass stages)
    assert rel(out[late, 6], (vb - vw)[late]) < 0.05  # travel rate
    assert rel(out[late, 4], vw[late]) < 0.2


def test_fault_schedule_is_seeded_and_counts():
    from suspension_sim.control.gate import FaultSchedule

    a = FaultSchedule(0.01, 0.002, 0.1, seed=3)
    b = FaultSchedule(0.01, 0.002, 0.1, seed=3)
    da = [a.draw() for _ in range(2000)]
    assert da == [b.draw() for _ in range(2000)]
    kept = [d for d in da if d is not None]
    assert 0.07 < a.dropped / 2000 < 0.13
    assert min(kept) >= 0.01 and max(kept) <= 0.012
    assert a.summary()["relayed"] == len(kept)
    with pytest.raises(ValueError, match="drop_probability"):
        FaultSchedule(0.0, 0.0, 1.5, 0)


def test_default_battery_has_seed004_speeds_bumps_and_latency_sweep():
    scenarios = hil.battery("default")
    iso = [s for s in scenarios if s.kind == "iso"]
    assert [(s.road[-1], s.speed_mps) for s in iso] == [
        (c, v) for c, vs in hil.SEED004_SPEEDS_MPS.items() for v in vs
    ]
    bump = [s for s in scenarios if s.kind == "bump"]
    assert len(bump) == 1 and bump[0].road == "event:bump_set"
    assert bump[0].speed_mps == pytest.approx(40 / 3.6)
    assert bump[0].duration_s * bump[0].speed_mps > bump[0].event_at_m  # passes the step
    lat = sorted(s.latency_ms for s in scenarios if s.kind == "latency")
    assert lat == [10.0, 20.0, 30.0, 50.0]  # 0 ms is iso-C-20mps
    assert [s.name for s in hil.select(scenarios, "latency-5")] == ["latency-50ms"]
    with pytest.raises(ValueError, match="matches none"):
        hil.select(scenarios, "nothing")


def test_rig_options_lockstep_delay_and_realtime_fault_node():
    ns = argparse.Namespace(mode="lockstep", fault_latency_ms=2.5, fault_drop=0.1)
    p = hil.hil_node_parameters(ns, 1e-3)
    assert p["sim"]["command_delay_s"] == pytest.approx(2.5e-3)
    assert p["config"]["faults"]["delay_steps"] == 3  # ceil(2.5 ms / 1 ms)
    assert p["fault_node"] is None and p["remap"] == []
    rt = hil.hil_node_parameters(
        argparse.Namespace(mode="realtime", fault_latency_ms=5.0, fault_jitter_ms=1.0), 1e-3
    )
    assert rt["fault_node"]["command_latency_s"] == pytest.approx(5e-3)
    assert "/damper/command:=/controller/damper/command" in rt["remap"]
    with pytest.raises(ValueError, match="--fault-jitter-ms: not allowed in lockstep"):
        hil.hil_node_parameters(argparse.Namespace(fault_jitter_ms=1.0), 1e-3)
    with pytest.raises(ValueError, match="--fault-drop"):
        hil.hil_node_parameters(argparse.Namespace(fault_drop=2.0), 1e-3)
    sens = hil.hil_node_parameters(
        argparse.Namespace(use_sensors=True, sensors="rate_hz=500"), 1e-3
    )
    assert sens["controller"] == {"use_sensors": True}
    assert sens["sim"]["control_period_steps"] == 2 and sens["sim"]["sensors"] is True


def test_scorecard_settling_time_is_the_metrics_definition():
    t = np.arange(0.0, 10.0, 1e-3)
    az = np.where(t >= 1.0, np.exp(-(t - 1.0)) * np.sin(2 * np.pi * (t - 1.0)), 0.0)
    scenario = hil.Scenario("bump", "bump", "flat", 10.0, 10.0, event_at_m=10.0)
    ts = hil.scenario_metrics({"sim_time_s": t, "body_az_mps2": az}, scenario)["settling_time_s"]
    # 2 % band of the peak (~0.86 at t ~ 1.23 s): exp(-x) = 0.0172 -> x ~ 4.06 s, the last
    # exit within half a period before
    assert 3.5 < ts < 4.1
    never = hil.scenario_metrics({"sim_time_s": t, "body_az_mps2": np.sin(t)}, scenario)[
        "settling_time_s"
    ]
    assert never is None


def test_controller_under_test_is_a_spec_or_an_executable(tmp_path):
    from suspension_sim.model.vehicle_file import load_vehicle

    veh = load_vehicle("verros2005")
    assert hil.classify_controller("skyhook-onoff", veh).kind == "law"
    exe = tmp_path / "ctl"
    exe.write_text("#!/bin/sh\n")
    assert hil.classify_controller(f"{exe} --gain 3", veh).kind == "command"
    with pytest.raises(ValueError, match="neither a controller spec"):
        hil.classify_controller("skyhok-onof", veh)


def test_verdict_fails_on_failsafe_exit_watchdog_and_rejections():
    ok = {"scenario": {"name": "a"}, "exit_code": 0, "rig": {"watchdog_trips": 0}}
    assert hil.verdict([ok], 0) == (True, [])
    on_failsafe = {"scenario": {"name": "b"}, "exit_code": 3, "rig": {}}
    tripped = {"scenario": {"name": "c"}, "exit_code": 0, "rig": {"watchdog_trips": 2}}
    rejected = {"scenario": {"name": "d"}, "exit_code": 0, "rig": {"rejected_commands": 1}}
    exited = {"scenario": {"name": "e"}, "exit_code": 3, "rig": {"controller_exits": 1}}
    passed, reasons = hil.verdict([on_failsafe, tripped, rejected, exited], 1)
    assert not passed and len(reasons) == 4
    assert reasons[0] == "b: the run finished on the fail-safe (ridelab run exit 3)"
    assert "tripped 2 times" in reasons[1] and "rejected" in reasons[2]
    assert reasons[3].startswith("e: the controller under test exited during the run")
    assert hil.verdict([tripped], 2)[0]
    # exit 3 for watchdog trips that are allowed passes; the rejections behind an exit 3
    # are named, not the exit code
    allowed = {"scenario": {"name": "f"}, "exit_code": 3,
               "rig": {"watchdog_trips": 1, "failsafe_engaged": True}}  # fmt: skip
    assert hil.verdict([allowed], 1) == (True, [])
    bad = {"scenario": {"name": "g"}, "exit_code": 3,
           "rig": {"rejected_commands": 5, "failsafe_engaged": True}}  # fmt: skip
    assert hil.verdict([bad], 0)[1] == [
        "g: the fail-safe engaged in a fault-free scenario (allowed: never)",
        "g: 5 commands rejected by the rig",
    ]


def _columns(travel_m, contact):
    n = len(travel_m)
    return {"sim_time_s": np.arange(n) * 1e-3, "travel_m": np.asarray(travel_m, float),
            "contact": np.asarray(contact, float), "tyre_force_n": np.ones(n)}  # fmt: skip


def test_plant_limits_are_the_vehicles_travel_and_the_lift_off_share():
    from suspension_sim.model.vehicle_file import load_vehicle

    veh = load_vehicle("verros2005")  # travel limit 0.1 m
    within = hil.plant_limits(_columns([0.0, -0.099, 0.05, 0.0], [1, 1, 1, 0]), veh, 0.25)
    assert [(r["quantity"], r["ok"]) for r in within] == [
        ("travel_max_m", True), ("wheel_lift_off_share", True),
    ]  # fmt: skip
    assert within[0]["value"] == pytest.approx(0.099) and within[0]["limit"] == 0.1
    beyond = hil.plant_limits(_columns([0.0, -0.1885, 0.05, 0.0], [1, 0, 0, 1]), veh, 0.25)
    assert [r["ok"] for r in beyond] == [False, False]
    assert beyond[1]["value"] == pytest.approx(0.5)


def _row(name, limits=(), fault="", **rig):
    row = {"scenario": {"name": name, "fault": fault}, "exit_code": rig.pop("exit_code", 0),
           "rig": {"watchdog_trips": 0, **rig}, "limits": list(limits)}  # fmt: skip
    return row


def test_verdict_names_scenario_quantity_and_limit_of_a_broken_plant_limit():
    travel = {"corner": "corner", "quantity": "travel_max_m", "value": 0.1885, "limit": 0.1,
              "ok": False}  # fmt: skip
    lift = {"corner": "corner", "quantity": "wheel_lift_off_share", "value": 0.12, "limit": 0.05,
            "ok": False}  # fmt: skip
    passed, reasons = hil.verdict([_row("bumps-40kmh", [travel, lift])], 0)
    assert not passed
    assert reasons == [
        "bumps-40kmh: travel max 188.5 mm over the vehicle's limit +-100.0 mm",
        "bumps-40kmh: wheel lift-off share 12.00 % over the limit 5.00 %",
    ]
    ok = dict(travel, value=0.05, ok=True)
    assert hil.verdict([_row("iso-C-20mps", [ok])], 0) == (True, [])


def test_a_broken_limit_names_its_corner_only_on_a_car_with_several():
    from suspension_sim.rig.hil_gate import apply_travel_rule
    from suspension_sim.rig.hil_scorecard import _limit_lines

    def card_of(limits):
        return {"scenarios": [_row("bumps-40kmh", limits)]}

    full = [dict(_travel_row(0.15), corner="FL"), dict(_travel_row(0.05), corner="FR")]
    apply_travel_rule(full, {"FL": 0.12, "FR": 0.04})
    (reason,) = hil.verdict(card_of(full)["scenarios"], 0)[1]
    assert reason.endswith("vehicle's limit +-100.0 mm here) (corner FL)")
    (line,) = _limit_lines(card_of(full))
    assert line.startswith("bumps-40kmh: travel limit 126.0 mm (corner FL): the passive car")
    quarter = [_travel_row(0.15)]
    apply_travel_rule(quarter, {"corner": 0.12})
    (reason,) = hil.verdict(card_of(quarter)["scenarios"], 0)[1]
    assert reason.endswith("vehicle's limit +-100.0 mm here)")
    (line,) = _limit_lines(card_of(quarter))
    assert line.startswith("bumps-40kmh: travel limit 126.0 mm: the passive car")


def test_verdict_fails_a_fail_safe_in_a_fault_free_scenario_and_needs_it_in_a_fault_one():
    engaged = _row("iso-C-20mps", failsafe_engaged=True)
    passed, reasons = hil.verdict([engaged], 0)
    assert not passed and "fail-safe engaged in a fault-free scenario" in reasons[0]
    killed = _row("fault-killed", fault="killed", exit_code=3, failsafe_engaged=True,
                  states=2001, expected_states=2001)  # fmt: skip
    assert hil.verdict([killed], 0) == (True, [])
    never = _row("fault-silent", fault="silent", failsafe_engaged=False, states=2001,
                 expected_states=2001)  # fmt: skip
    lost = _row("fault-killed", fault="killed", exit_code=3, failsafe_engaged=True, states=1200,
                expected_states=2001)  # fmt: skip
    passed, reasons = hil.verdict([never, lost], 0)
    assert not passed
    assert reasons == [
        "fault-silent: the fail-safe never engaged (controller silent (every command lost))",
        "fault-killed: 1200 of 2001 states recorded",
    ]
    aborted = _row("fault-killed", fault="killed", exit_code=1)
    assert "rig run failed (exit 1)" in hil.verdict([aborted], 0)[1][0]


def test_fault_battery_and_its_run_options(tmp_path):
    faults = hil.battery("faults")
    names = ["fault-killed", "fault-silent", "fault-nan-burst"]
    assert [s.name for s in faults] == names
    assert [s.name for s in hil.battery("default")][-3:] == names
    assert not any(s.fault for s in hil.battery("quick"))
    cut = hil.ControllerUnderTest("skyhook-onoff", "law", "skyhook-onoff")
    silent = hil.rig_command(cut, faults[1], hil.RigOptions(), tmp_path / "b", None)
    assert silent[silent.index("--watchdog-timeout") + 1] == f"{hil.FAULT_WATCHDOG_S:g}"
    assert silent[silent.index("--fault-drop") + 1] == "1"
    given = hil.rig_command(cut, faults[0], hil.RigOptions(watchdog_timeout_s=0.1),
                            tmp_path / "b", None)  # fmt: skip
    assert given[given.index("--watchdog-timeout") + 1] == "0.1" and "--fault-drop" not in given
    assert hil.expected_states(faults[0], 1e-3) == 2001
    burst = hil.rig_command(cut, faults[2], hil.RigOptions(), tmp_path / "b", None)
    assert burst[burst.index("--fault-nan-ms") + 1] == "200"
    assert burst[burst.index("--fault-nan-at-s") + 1] == "1"  # half-way through the 2 s


def _travel_row(value_m, limit_m=0.1):
    return {"corner": "corner", "quantity": "travel_max_m", "value": value_m, "limit": limit_m,
            "ok": value_m <= limit_m}  # fmt: skip


def test_travel_limit_is_the_vehicles_unless_the_passive_car_exceeds_it():
    from suspension_sim.rig.hil_gate import PASSIVE_TRAVEL_SLACK, apply_travel_rule

    # the example: 188.5 mm on the bump set, the passive car 133 mm, limit +-100 mm
    over = [_travel_row(0.1885)]
    apply_travel_rule(over, {"corner": 0.133})
    assert over[0]["rule"] == "passive" and not over[0]["ok"]
    assert over[0]["limit"] == pytest.approx(PASSIVE_TRAVEL_SLACK * 0.133)
    assert "the passive car reaches 133.0 mm here" in over[0]["why"]
    passed, reasons = hil.verdict([_row("bumps-40kmh", over)], 0)
    assert not passed
    assert reasons == [
        "bumps-40kmh: travel max 188.5 mm over 1.05 x the passive car's 133.0 mm = 139.7 mm "
        "(the passive car itself exceeds the vehicle's limit +-100.0 mm here)"
    ]
    # no worse than passive (within 5 %) passes there
    near = [_travel_row(0.138)]
    apply_travel_rule(near, {"corner": 0.133})
    assert near[0]["ok"] and hil.verdict([_row("bumps-40kmh", near)], 0) == (True, [])
    # where the passive car stays within the limit, the limit is the vehicle's
    iso = [_travel_row(0.101)]
    apply_travel_rule(iso, {"corner": 0.05})
    assert iso[0]["rule"] == "vehicle" and iso[0]["limit"] == 0.1 and not iso[0]["ok"]
    assert iso[0]["why"] == "the vehicle's travel_limit_m (passive 50.0 mm)"
    unknown = [_travel_row(0.05)]
    apply_travel_rule(unknown, None)  # the passive baseline failed: the vehicle's limit
    assert unknown[0]["rule"] == "vehicle" and unknown[0]["ok"]


def _burst_row(intervals, duration_s=2.0):
    return {"scenario": {"name": "fault-nan-burst", "fault": "nan-burst",
                         "duration_s": duration_s},
            "exit_code": 3, "rig": {"failsafe_intervals": intervals, "failsafe_engaged": True,
                                    "states": 2001, "expected_states": 2001}}  # fmt: skip


def test_nan_burst_check_needs_the_failsafe_in_and_out_within_the_watchdog_timeout():
    from suspension_sim.rig.hil_gate import nan_burst_check

    good = _burst_row([[1000, 1200]])
    good["nan_burst"] = check = nan_burst_check(good, 1e-3, 0.02)
    assert check["burst_steps"] == [1000, 1200] and check["watchdog_steps"] == 20
    assert check["ok"] and check["engaged_after_s"] == 0 and check["released_after_s"] == 0
    assert hil.verdict([good], 0) == (True, [])
    never_back = _burst_row([[1000, None]])
    never_back["nan_burst"] = nan_burst_check(never_back, 1e-3, 0.02)
    assert not never_back["nan_burst"]["ok"]
    (reason,) = hil.verdict([never_back], 0)[1]
    assert reason == (
        "fault-nan-burst: NaN burst over states [1000, 1200): the fail-safe must engage by step "
        "1020 and be released by step 1220 (watchdog timeout); it engaged at 1000, released at "
        "None"
    )
    late = _burst_row([[1030, 1200]])
    assert not nan_burst_check(late, 1e-3, 0.02)["ok"]
    assert nan_burst_check(_burst_row([[1000, 1215]]), 1e-3, 0.02)["ok"]


def test_gate_replaces_the_answers_of_the_nan_burst_and_takes_control_back():
    from suspension_sim.control.gate import CommandGate, GateConfig

    gate = CommandGate(GateConfig(dt_s=1e-3, c_max_nspm=(4000.0,), failsafe_coef_nspm=1500.0,
                                  nan_burst_start_s=0.01, nan_burst_s=0.005))  # fmt: skip
    held = []
    for k in range(30):
        gate.offer(k, (k, 0, (1000.0,), (0.0,)))  # passive answers: NaN still rejected
        gate.step(k)
        held.append((gate.mode, gate.coef[0]))
    assert gate.failsafe_intervals == [[10, 15]]
    assert gate.rejected == 5 and not gate.failsafe
    assert held[9][0] == 0 and held[10] == (1, 1500.0) and held[14] == (1, 1500.0)
    assert held[15][0] == 0  # the controller's passive answer again
    assert "coefficient nan is not finite (the rig's NaN burst fault)" in gate.last_rejection
    with pytest.raises(ValueError, match="nan_burst_s"):
        GateConfig(dt_s=1e-3, c_max_nspm=(4000.0,), nan_burst_s=-1.0)


def test_nan_burst_options_are_checked():
    p = hil.hil_node_parameters(argparse.Namespace(fault_nan_ms=200.0, fault_nan_at_s=1.0), 1e-3)
    assert p["sim"]["command_nan_burst_s"] == pytest.approx(0.2)
    assert p["sim"]["command_nan_burst_start_s"] == 1.0
    assert p["config"]["nan_burst"]["length_s"] == pytest.approx(0.2)
    assert "command_nan_burst_s" not in hil.hil_node_parameters(argparse.Namespace(), 1e-3)["sim"]
    with pytest.raises(ValueError, match=r"--fault-nan-ms: -5 is not allowed"):
        hil.hil_node_parameters(argparse.Namespace(fault_nan_ms=-5.0), 1e-3)
    with pytest.raises(ValueError, match="--fault-nan-ms: not allowed with --mode free"):
        hil.hil_node_parameters(argparse.Namespace(mode="free", fault_nan_ms=5.0), 1e-3)


def test_a_law_without_gains_takes_the_presets_tuned_defaults():
    from suspension_sim.model.vehicle_file import load_vehicle

    tuned = hil.classify_controller("skyhook-onoff", load_vehicle("verros2005-skyhook"))
    assert tuned.gains == "tuned" and "c_min=680" in tuned.spec
    assert hil.classify_controller("skyhook-onoff", load_vehicle("verros2005")).gains == "formula"
    given = hil.classify_controller("skyhook-onoff,c_min=300", load_vehicle("verros2005-skyhook"))
    assert given.gains == "spec"


def test_the_scorecard_shows_the_laws_aim_against_passive():
    comfort = hil.ControllerUnderTest("skyhook-onoff", "law", "skyhook-onoff,c_min=1", "tuned")
    assert hil.law_aim(comfort) == ("aw_mps2", "comfort")
    assert hil.law_aim(hil.ControllerUnderTest("groundhook", "law", "groundhook"))[0] == "dlc"
    assert hil.law_aim(hil.ControllerUnderTest("pid", "law", "pid,kp=1"))[0] == "settling_time_s"
    assert hil.law_aim(hil.ControllerUnderTest("passive", "law", "passive")) is None
    assert hil.law_aim(hil.ControllerUnderTest("./ctl", "command")) is None
    metrics = dict.fromkeys(hil.METRICS, 1.0)
    rows = [
        {"scenario": {"name": "iso-C-20mps", "fault": ""}, "exit_code": 0,
         "rig": {"watchdog_trips": 0, "rejected_commands": 0},
         "controller": {**metrics, "aw_mps2": 0.6}, "passive": {**metrics, "aw_mps2": 1.0},
         "change_pct": dict.fromkeys(hil.METRICS)},
        {"scenario": {"name": "latency-50ms", "fault": ""}, "exit_code": 0,
         "rig": {"watchdog_trips": 0, "rejected_commands": 0},
         "controller": {**metrics, "aw_mps2": 1.2}, "passive": {**metrics, "aw_mps2": 1.0},
         "change_pct": dict.fromkeys(hil.METRICS)},
    ]  # fmt: skip
    card = hil.build_scorecard(comfort, rows, hil.RigOptions(), "quick", 0)
    assert card["aim"] == {"metric": "aw_mps2", "aim": "comfort", "beats": 1, "scored": 2}
    assert rows[0]["aim"]["beats_passive"] and rows[0]["aim"]["change_pct"] == pytest.approx(-40)
    assert rows[1]["aim"]["beats_passive"] is False
    text = hil.format_scorecard(card)
    assert "aim of skyhook-onoff: comfort (aw_mps2; gains tuned)" in text
    assert "beats passive in 1 of 2 scenarios with aw_mps2" in text
    assert card["verdict"]["passed"]  # the aim is shown, not part of the verdict
