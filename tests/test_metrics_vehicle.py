"""Vehicle metrics and rainflow (suspension_sim.metrics.vehicle_metrics, .fatigue)."""

import math

import numpy as np
import pytest
from suspension_sim.metrics import fatigue
from suspension_sim.metrics import vehicle_metrics as vm


def test_dlc_is_rms_dynamic_over_static():
    t = np.linspace(0, 10, 10001)
    f = 4000.0 + 600.0 * math.sqrt(2) * np.sin(2 * math.pi * 3 * t)
    assert vm.dynamic_load_coefficient(f, 4000.0) == pytest.approx(0.15, rel=1e-3)
    assert vm.dlc_rating(0.1).startswith("below 0.15")
    assert vm.dlc_rating(0.2).startswith("0.15 to 0.3")
    assert vm.dlc_rating(0.31).startswith("above 0.3")
    with pytest.raises(ValueError, match="static_tyre_force"):
        vm.dynamic_load_coefficient(f, -1.0)


def test_travel_stats_and_wheel_hop():
    x = np.array([0.0, -0.05, 0.02, -0.12, 0.08])
    st = vm.suspension_travel_stats(x, limit_m=0.07)
    assert st["max_abs_m"] == pytest.approx(0.12)
    assert st["max_compression_m"] == pytest.approx(0.12)
    assert st["max_extension_m"] == pytest.approx(0.08)
    assert st["fraction_beyond_limit"] == pytest.approx(0.4)
    assert st["rms_m"] == pytest.approx(math.sqrt(np.mean(x**2)))
    assert vm.wheel_hop_fraction(np.array([10.0, 0.0, 0.0, 5.0])) == 0.5
    assert vm.wheel_hop_fraction(None, contact=np.array([1, 1, 0, 1])) == 0.25


def test_performance_index_terms_eq8():
    m2, k2, g = 375.0, 15000.0, 9.81
    a = np.array([1.0, -1.0])
    travel = np.array([0.01, -0.01])
    f = np.array([300.0, -300.0])
    terms = vm.performance_index_terms(a, f, m2, travel_m=travel, k2_npm=k2, g_mps2=g)
    assert terms["J1"] == pytest.approx(1.0 / g**2)
    assert terms["J2"] == pytest.approx((k2 * 0.01) ** 2 / (m2 * g) ** 2)
    assert terms["J3"] == pytest.approx(300.0**2 / (m2 * g) ** 2)
    j = vm.performance_index(terms["J1"], terms["J2"], terms["J3"], (0.5, 0.3, 0.2))
    assert j == pytest.approx(0.5 * terms["J1"] + 0.3 * terms["J2"] + 0.2 * terms["J3"])
    # J2 through the spring force equals k2 * travel for a linear spring
    alt = vm.performance_index_terms(a, f, m2, spring_force_n=-k2 * travel, g_mps2=g)
    assert alt["J2"] == pytest.approx(terms["J2"])
    with pytest.raises(ValueError, match="weights"):
        vm.performance_index(1, 1, 1, (1, 1))


def test_objectives_f1_f3():
    res = vm.objectives_f1_f3(np.array([3.0, -3.0]), np.array([4000.0, 4200.0]), [0.1, -0.1])
    assert res == {
        "f1_mps2": pytest.approx(3.0),
        "f2_n": pytest.approx(4100.0),
        "f3_m": pytest.approx(0.1),
    }


def test_settling_time_of_damped_oscillation():
    # x = exp(-zeta wn t) cos(wd t): envelope drops below 2 % of the peak (1 at t=0) at
    # t = ln(50) / (zeta wn); the last exit is within one half period before that
    zeta, wn = 0.2, 2 * math.pi * 1.5
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0, 20, 1e-4)
    x = np.exp(-zeta * wn * t) * np.cos(wd * t)
    ts = vm.settling_time(t, x, final_value=0.0)
    bound = math.log(50) / (zeta * wn)
    assert bound - math.pi / wd <= ts <= bound
    assert vm.settling_time(t[: len(t) // 20], x[: len(t) // 20], final_value=0.0) is None
    assert vm.settling_time(t, x, t_start_s=30.0) is None  # no sample after the start
    assert vm.peak_to_peak(x) == pytest.approx(1.0 - x.min())


def test_overshoot_of_step_response():
    zeta, wn = 0.3, 10.0
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0, 10, 1e-4)
    y = 1 - np.exp(-zeta * wn * t) * (
        np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)
    )
    assert vm.overshoot(y, final_value=1.0) == pytest.approx(
        math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-3
    )
    assert math.isnan(vm.overshoot(np.array([0.0, 1.0, 0.0])))


def test_sprung_mass_from_record_recovers_m2():
    fs = 1000.0
    t = np.arange(int(5 * fs)) / fs
    m1, m2, g = 60.0, 375.0, 9.81
    zs = 0.01 * np.sin(2 * math.pi * 1.2 * t)
    zu = 0.004 * np.sin(2 * math.pi * 9.0 * t + 0.3)
    az = -((2 * math.pi * 1.2) ** 2) * zs
    zu_dd = -((2 * math.pi * 9.0) ** 2) * zu
    fd = m1 * zu_dd + m2 * az
    est, r2 = vm.sprung_mass_from_record(zs, zu, fs, fd, (m1 + m2) * g, g_mps2=g)
    assert est == pytest.approx(m2, rel=2e-3)
    assert r2 > 0.999


def test_rainflow_astm_example():
    cycles = fatigue.rainflow_cycles([-2, 1, -3, 5, -1, 3, -4, 4, -2])
    by_range: dict[float, float] = {}
    for rng, _mean, count in cycles:
        by_range[rng] = by_range.get(rng, 0.0) + count
    assert by_range == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    assert fatigue.cycle_count([-2, 1, -3, 5, -1, 3, -4, 4, -2]) == 4.0


def test_range_mean_matrix_and_miner():
    load = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
    counts, r_edges, m_edges = fatigue.range_mean_matrix(load, 9, 4)
    assert counts.sum() == pytest.approx(4.0)
    assert r_edges[0] == 0.0 and r_edges[-1] == 9.0
    m = 3.0
    expected = 0.5 * 3**m + 1.5 * 4**m + 0.5 * 6**m + 1.0 * 8**m + 0.5 * 9**m
    assert fatigue.miner_damage(load, m) == pytest.approx(expected)
    assert fatigue.miner_damage(load, m, reference_range=2.0, reference_cycles=10.0) == (
        pytest.approx(expected / 2**m / 10)
    )
    s_eq = fatigue.damage_equivalent_range(load, m)
    assert 4.0 * s_eq**m == pytest.approx(expected)
    with pytest.raises(ValueError, match="sn_exponent"):
        fatigue.miner_damage(load, 0.0)
