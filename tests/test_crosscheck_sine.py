"""Issue 2 acceptance: simulated steady-state sine response = analytic frequency response.

The linear quarter car is driven through :func:`suspension_sim.model.simulate.simulate` over a
``sine:`` road; amplitude and phase of body acceleration, suspension travel and dynamic
tyre force are fitted by least squares over the last whole periods and compared with
:func:`suspension_sim.linear.road_frequency_response` at ten frequencies from 0.5 to 20 Hz.

Choices (docs/linear-analysis.md, "Cross-checks"):

- wavelength 5 m at every frequency (speed = 5 m * f, 2.5 to 100 m/s): with the default
  road spacing dx = 0.01 m the linear interpolation of the road between samples scales the
  sine by sinc^2(dx / lambda), i.e. by 1 - (pi dx / lambda)^2 / 3 = 1 - 1.3e-5;
- 10 s of settling (the slowest mode, body bounce, decays as exp(-1.7 t): 7e-8 left), then
  at least 2 s of whole periods for the fit;
- amplitude 1 mm: the tyre never lifts off (the preset allows lift-off).
"""

from __future__ import annotations

import numpy as np
import pytest
from suspension_sim.model import kernels as K
from suspension_sim.model.simulate import simulate
from suspension_sim.model.vehicle_file import load_vehicle

from suspension_sim import linear

AMPLITUDE_M = 1e-3
WAVELENGTH_M = 5.0
DT_S = 1e-3
SETTLE_S = 10.0
FREQS_HZ = np.geomspace(0.5, 20.0, 10)
OUTPUTS = ("body_acc", "travel", "tyre_force")


def fitted_sine_response(car, f_hz):
    """Complex amplitude ratio (output per road amplitude) of each output at ``f_hz``."""
    period = 1.0 / f_hz
    n_periods = int(np.ceil(2.0 / period))
    duration = round((SETTLE_S + n_periods * period) / DT_S) * DT_S
    res = simulate(
        car,
        f"sine:amplitude={AMPLITUDE_M},wavelength={WAVELENGTH_M}",
        speed_mps=f_hz * WAVELENGTH_M,
        duration_s=duration,
        dt_s=DT_S,
    )
    t = res.t
    keep = t > t[-1] + DT_S - n_periods * period - 0.5 * DT_S  # last whole periods
    w = 2 * np.pi * f_hz
    X = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep]), np.ones(keep.sum())])
    assert np.all(res.corner(K.A_CONTACT) == 1.0)
    signals = {
        "body_acc": res.body("heave_acc"),
        "travel": res.corner(K.A_TRAVEL)[:, 0],
        "tyre_force": res.corner(K.A_TYRE_FORCE)[:, 0] - car.static.tyre_force_n[0],
    }
    out = {}
    for name, y in signals.items():
        (a, b, _), *_ = np.linalg.lstsq(X, y[keep], rcond=None)
        # a sin(wt) + b cos(wt) = Im((a + j b) e^{jwt}); the road is A sin(wt) = Im(A e^{jwt})
        out[name] = (a + 1j * b) / AMPLITUDE_M
    return out


@pytest.mark.parametrize("preset", ["verros2005", "qcm-inerter"])
def test_steady_state_sine_matches_frequency_response(preset):
    car = load_vehicle(preset)
    ss = linear.state_space(car, OUTPUTS)
    H = linear.road_frequency_response(ss, FREQS_HZ)[:, :, 0]
    worst = 0.0
    for i, f in enumerate(FREQS_HZ):
        fit = fitted_sine_response(car, f)
        for j, name in enumerate(OUTPUTS):
            ratio = fit[name] / H[i, j]
            amp_err = abs(abs(ratio) - 1.0)
            phase_err = abs(np.angle(ratio))
            assert amp_err < 1e-3, f"{name} at {f:.3f} Hz: amplitude off by {amp_err:.2e}"
            assert phase_err < 1e-3, f"{name} at {f:.3f} Hz: phase off by {phase_err:.2e} rad"
            worst = max(worst, amp_err, phase_err)
    # the errors are the road sampling error (1.3e-5), far below the 0.1 % allowed
    assert worst < 1e-4


FULL_OUTPUTS = {  # linear output -> ridelab simulate column (minus its static value)
    "body_acc": ("heave_acc_mps2", None),
    "pitch_acc": ("pitch_acc_radps2", None),
    "roll_acc": ("roll_acc_radps2", None),
    "travel_fl": ("travel_m_fl", None),
    "travel_rr": ("travel_m_rr", None),
    "tyre_force_rl": ("tyre_force_n_rl", "static_tyre_force_n_rl"),
}


def test_full_car_sine_response_includes_the_rear_axle_delay():
    """Semar-T 7-DOF car on a one-track sine: the track FRF (front + delayed rear road)
    matches the simulation in heave, pitch, roll (asymmetric unsprung masses), travel and
    tyre force: corner order, pitch/roll signs and the delay convention agree."""
    car = load_vehicle("semar-t")
    names = list(FULL_OUTPUTS)
    ss = linear.state_space(car, names)
    for f in np.geomspace(0.5, 20.0, 4):
        period = 1.0 / f
        n_periods = int(np.ceil(2.0 / period))
        duration = round((12.0 + n_periods * period) / DT_S) * DT_S
        speed = f * WAVELENGTH_M
        res = simulate(
            car,
            f"sine:amplitude={AMPLITUDE_M},wavelength={WAVELENGTH_M}",
            speed_mps=speed,
            duration_s=duration,
            dt_s=DT_S,
        )
        cols = res.columns()
        t = res.t
        keep = t > t[-1] + DT_S - n_periods * period - 0.5 * DT_S
        w = 2 * np.pi * f
        X = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep]), np.ones(keep.sum())])
        # a one-track road drives both tracks of the full car: sum the two track FRFs
        H = linear.track_frequency_response(ss, [f], speed)[0].sum(axis=-1)
        for j, name in enumerate(names):
            col, static = FULL_OUTPUTS[name]
            y = cols[col] - (cols[static] if static else 0.0)
            (a, b, _), *_ = np.linalg.lstsq(X, y[keep], rcond=None)
            ratio = (a + 1j * b) / AMPLITUDE_M / H[j]
            assert abs(abs(ratio) - 1.0) < 1e-3, f"{name} at {f:.3f} Hz: |ratio| {abs(ratio)}"
            assert abs(np.angle(ratio)) < 1e-3, f"{name} at {f:.3f} Hz: phase {np.angle(ratio)}"


if __name__ == "__main__":  # tools/run python tests/test_crosscheck_sine.py: print the errors
    for preset in ("verros2005", "qcm-inerter"):
        car = load_vehicle(preset)
        H = linear.road_frequency_response(linear.state_space(car, OUTPUTS), FREQS_HZ)[:, :, 0]
        print(f"{preset}: fitted / analytic - 1 (amplitude) and phase error (rad)")
        for i, f in enumerate(FREQS_HZ):
            fit = fitted_sine_response(car, f)
            cells = []
            for j, name in enumerate(OUTPUTS):
                r = fit[name] / H[i, j]
                cells.append(f"{name} {abs(r) - 1:+.1e} {np.angle(r):+.1e}")
            print(f"  {f:6.3f} Hz  " + "  ".join(cells))
