"""``ridelab hil-test`` as a safety gate, on the rig (issue 14): a controller that drives the
suspension beyond the vehicle's travel limit fails and one within it passes, and the fault
scenarios end on the fail-safe with every state recorded.

Each test runs ``ridelab hil-test`` as a subprocess on its own ROS domain ids (55-56 for this
file); assertions are on recorded steps and scorecards, never on wall time.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FIXTURE = Path(__file__).parent / "fixtures" / "external_controller.py"
PRESET = (
    Path(__file__).parents[1] / "src" / "suspension_sim" / "suspension_sim" / "model"
    / "presets" / "verros2005.yaml"
)  # fmt: skip
#: Offline, class C at 20 m/s (seed 4) for 2 s: travel max 60.3 mm with the damper held at
#: c_min (285 N s/m), 32.0 mm with on-off sky-hook; a limit between them.
TRAVEL_LIMIT_M = 0.045


def hil_test(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "suspension_sim.cli", "hil-test", *args],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def test_a_controller_beyond_the_travel_limit_fails_and_one_within_passes(tmp_path):
    car = tmp_path / "car.yaml"
    car.write_text(
        PRESET.read_text().replace("name: verros2005", "name: verros2005-travel45")
        + f"    travel_limit_m: {TRAVEL_LIMIT_M}\n"
    )
    common = ["--quick", "--scenarios", "iso-C", "--vehicle", str(car), "--domain-base", "55"]
    soft = hil_test(*common, "--controller", "skyhook-onoff,c_min=285,c_max=285",
                    "--out", str(tmp_path / "soft"))  # fmt: skip
    assert soft.returncode == 1, soft.stderr + soft.stdout
    card = json.loads((tmp_path / "soft" / "scorecard.json").read_text())
    (reason,) = card["verdict"]["reasons"]
    assert reason.startswith("iso-C-20mps: travel max 60.")
    assert reason.endswith("mm over the vehicle's limit +-45.0 mm")
    assert "FAILED: iso-C-20mps: travel max" in soft.stdout
    within = hil_test(*common, "--controller", "skyhook-onoff", "--out", str(tmp_path / "sky"))
    assert within.returncode == 0, within.stderr + within.stdout
    card = json.loads((tmp_path / "sky" / "scorecard.json").read_text())
    (row,) = card["scenarios"]
    travel = [x for x in row["limits"] if x["quantity"] == "travel_max_m"]
    assert travel[0]["ok"] and travel[0]["value"] < TRAVEL_LIMIT_M
    assert not row["rig"]["failsafe_engaged"] and card["verdict"]["passed"]


def test_fault_scenarios_end_on_the_fail_safe_with_every_state(tmp_path):
    out = tmp_path / "faults"
    r = hil_test(
        "--battery", "faults", "--controller", f"{sys.executable} {FIXTURE}",
        "--out", str(out), "--domain-base", "56",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr + r.stdout
    card = json.loads((out / "scorecard.json").read_text())
    rows = {row["scenario"]["name"]: row for row in card["scenarios"]}
    assert set(rows) == {"fault-killed", "fault-silent", "fault-nan-burst"}
    killed = json.loads((out / "fault-killed.run.json").read_text())
    assert killed["killed_at_state"] >= 1000  # SIGKILL once half of the 2001 states were in
    for row in rows.values():
        assert row["exit_code"] == 3  # finished on the fail-safe
        assert row["rig"]["failsafe_engaged"]
        assert row["rig"]["states"] == row["rig"]["expected_states"] == 2001
    assert rows["fault-killed"]["rig"]["controller_exits"] == 1
    # the NaN burst over states 1000-1199: on the fail-safe at once, control back at once
    burst = rows["fault-nan-burst"]
    assert burst["nan_burst"]["burst_steps"] == [1000, 1200] and burst["nan_burst"]["ok"]
    assert burst["nan_burst"]["engaged_after_s"] == 0 == burst["nan_burst"]["released_after_s"]
    assert burst["rig"]["failsafe_intervals"] == [[1000, 1200]]
    assert burst["rig"]["rejected_commands"] == 200 and not burst["rig"]["failsafe_at_end"]
    assert (
        "fault-nan-burst: fail-safe intervals (steps) [1000, 1200); NaN burst [1000, 1200): "
        "engaged 0 ms after it began, control back 0 ms after it ended (allowed 20 steps)"
    ) in r.stdout
