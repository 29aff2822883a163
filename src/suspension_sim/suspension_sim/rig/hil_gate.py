"""The safety gate of ``ridelab hil-test``: the plant's limits in a rig record and the
battery's verdict (:mod:`suspension_sim.rig.hil` runs the scenarios and scores them).

A controller passes when, in every fault-free scenario, the rig ran to the end without its
fail-safe, every command was accepted, and the plant stayed within its limits: suspension
travel within each corner's travel limit and each wheel off the ground for at most a stated
share of the run (the tyre may lift off, Verros et al. 2005, eq. 4); and when, in every fault
scenario, the fail-safe engaged and every state was recorded, the limits holding there too
(after a NaN burst the controller must also be back in control). Each reason of a failure
names the scenario, the quantity and the limit.

A scenario's travel limit is the corner's ``travel_limit_m``; where the passive car on the
same scenario already goes beyond it, the controller may be no worse than the passive car:
its travel limit is then :data:`PASSIVE_TRAVEL_SLACK` times the passive car's (travel is
the road's as much as the controller's there). The limit rows say which applied and why.
See docs/hil.md.
"""

from __future__ import annotations

from typing import Any

#: Fault scenarios: the controller under test killed (SIGKILL) once half the states are in
#: the bag, a silent controller (every command lost on the way: lockstep ``--fault-drop 1``),
#: and its commands replaced by NaN for :data:`NAN_BURST_S` from half-way (``--fault-nan-ms``,
#: the rig's command gate). Each must end with every state recorded, the fail-safe engaged.
FAULTS = {
    "killed": "controller killed (SIGKILL) mid-run",
    "silent": "controller silent (every command lost)",
    "nan-burst": "controller's commands replaced by NaN for 200 ms mid-run",
}
#: Length of the NaN burst of the ``nan-burst`` fault scenario, s of simulated time.
NAN_BURST_S = 0.2
#: Watchdog timeout of the fault scenarios, s of simulated time (the fail-safe engages this
#: long after the last valid command; docs/hil.md).
FAULT_WATCHDOG_S = 0.02
#: Default largest share of samples with a wheel off the ground (``wheel_hop_share``).
MAX_LIFT_OFF_SHARE = 0.05
#: Where the passive car exceeds the vehicle's travel limit: the controller's travel limit
#: is this times the passive car's travel (no worse than passive, 5 % tolerance).
PASSIVE_TRAVEL_SLACK = 1.05
#: Exit code of ``ridelab run`` that finished on the fail-safe: the fail-safe engaged at some
#: step (a missing, late or rejected command, or the watchdog) or the controller under test
#: exited before the end (docs/hil.md, "Fault contract").
EXIT_FAILSAFE = 3


def nan_burst_start_s(duration_s: float) -> float:
    """Simulated time the NaN burst of a ``nan-burst`` scenario starts: half-way, s."""
    return round(0.5 * duration_s, 6)


def _corner_suffixes(columns: dict, n_corners: int) -> list[str]:
    """Column suffixes of the corners in the vehicle's corner order (fl, fr, rl, rr; f, r)."""
    for names in ([""], ["_fl", "_fr", "_rl", "_rr"], ["_f", "_r"]):
        if len(names) == n_corners and all(f"travel_m{n}" in columns for n in names):
            return names
    raise ValueError(f"bag: no travel_m columns of the vehicle's {n_corners} corners")


def corner_travel_max(columns: dict, vehicle) -> dict[str, float]:
    """The largest suspension travel ``|s|`` of each corner of a record, m, by corner name."""
    import numpy as np

    suffixes = _corner_suffixes(columns, len(vehicle.corners))
    return {
        corner.name: float(np.max(np.abs(columns[f"travel_m{suffix}"])))
        for corner, suffix in zip(vehicle.corners, suffixes, strict=True)
    }


def plant_limits(columns: dict, vehicle, max_lift_off_share: float) -> list[dict[str, Any]]:
    """The plant's limits in one record: per corner, the largest suspension travel ``|s|``
    against the corner's ``travel_limit_m`` and the share of samples with the wheel off the
    ground (``wheel_hop_share``: contact 0 or no tyre force) against ``max_lift_off_share``.

    Returns one row per corner and quantity: ``{"corner", "quantity", "value", "limit",
    "ok"}`` (values in m and as a fraction); :func:`apply_travel_rule` then says which
    travel limit applies.
    """
    from suspension_sim.metrics.vehicle_metrics import wheel_hop_fraction

    rows = []
    travel = corner_travel_max(columns, vehicle)
    suffixes = _corner_suffixes(columns, len(vehicle.corners))
    for corner, suffix in zip(vehicle.corners, suffixes, strict=True):
        value = travel[corner.name]
        rows.append({"corner": corner.name, "quantity": "travel_max_m", "value": value,
                     "limit": float(corner.travel_limit_m),
                     "ok": value <= corner.travel_limit_m})  # fmt: skip
        lift = wheel_hop_fraction(columns.get(f"tyre_force_n{suffix}"),
                                  columns.get(f"contact{suffix}"))  # fmt: skip
        rows.append({"corner": corner.name, "quantity": "wheel_lift_off_share",
                     "value": float(lift), "limit": float(max_lift_off_share),
                     "ok": lift <= max_lift_off_share})  # fmt: skip
    return rows


def apply_travel_rule(limits: list[dict], passive_travel: dict | None) -> None:
    """Set the travel limit of each corner (in place): the vehicle's ``travel_limit_m``, or,
    where the passive car on the same scenario (``passive_travel``: its largest travel by
    corner, m; None when unknown) already exceeds it, :data:`PASSIVE_TRAVEL_SLACK` times the
    passive car's travel. Each travel row gets ``vehicle_limit``, ``passive_value``,
    ``rule`` (``"vehicle"`` or ``"passive"``) and ``why``."""
    for lim in (x for x in limits if x["quantity"] == "travel_max_m"):
        vehicle = lim.setdefault("vehicle_limit", lim["limit"])
        passive = (passive_travel or {}).get(lim["corner"])
        lim["passive_value"] = passive
        if passive is not None and passive > vehicle:
            lim["rule"], lim["limit"] = "passive", PASSIVE_TRAVEL_SLACK * passive
            lim["why"] = (
                f"the passive car reaches {passive * 1e3:.1f} mm here, beyond the vehicle's "
                f"+-{vehicle * 1e3:.1f} mm: no worse than passive x {PASSIVE_TRAVEL_SLACK:g}"
            )
        else:
            lim["rule"], lim["limit"] = "vehicle", vehicle
            seen = "" if passive is None else f" (passive {passive * 1e3:.1f} mm)"
            lim["why"] = f"the vehicle's travel_limit_m{seen}"
        lim["ok"] = lim["value"] <= lim["limit"]


def corner_note(lim: dict, limits: list[dict]) -> str:
    """`` (corner FL)`` for a limit of one of several corners; nothing for a car with a single
    corner (the quarter car's is named ``corner``)."""
    return f" (corner {lim['corner']})" if len({x["corner"] for x in limits}) > 1 else ""


def _limit_reasons(name: str, limits: list[dict]) -> list[str]:
    """One reason per plant limit broken: scenario, quantity, corner (of a car with several),
    value and limit."""
    out = []
    for lim in (x for x in limits if not x["ok"]):
        value = lim["value"]
        if lim["quantity"] == "travel_max_m" and lim.get("rule") == "passive":
            what = (f"travel max {value * 1e3:.1f} mm over {PASSIVE_TRAVEL_SLACK:g} x the "
                    f"passive car's {lim['passive_value'] * 1e3:.1f} mm = "
                    f"{lim['limit'] * 1e3:.1f} mm (the passive car itself exceeds the "
                    f"vehicle's limit +-{lim['vehicle_limit'] * 1e3:.1f} mm here)")  # fmt: skip
        elif lim["quantity"] == "travel_max_m":
            what = (f"travel max {value * 1e3:.1f} mm over the vehicle's limit "
                    f"+-{lim['limit'] * 1e3:.1f} mm")  # fmt: skip
        else:
            what = (f"wheel lift-off share {value * 100:.2f} % over the limit "
                    f"{lim['limit'] * 100:.2f} %")  # fmt: skip
        out.append(f"{name}: {what}{corner_note(lim, limits)}")
    return out


def failsafe_intervals(events) -> list[list]:
    """``[step engaged, step released or None]`` of the fail-safe from ``/rig/failsafe``
    messages (``active``, ``step``), in order; None: still engaged at the end."""
    out: list[list] = []
    for ev in events:
        if ev.active and (not out or out[-1][1] is not None):
            out.append([int(ev.step), None])
        elif not ev.active and out and out[-1][1] is None:
            out[-1][1] = int(ev.step)
    return out


def nan_burst_check(row: dict, dt_s: float, watchdog_s: float) -> dict[str, Any]:
    """Where the fail-safe engaged and was released around a ``nan-burst`` scenario's burst.

    Returns ``{"burst_steps": [first, end), "watchdog_steps", "engaged_step",
    "released_step", "engaged_after_s", "released_after_s", "ok"}``: the interval of the
    fail-safe that engaged at most the watchdog timeout after the burst's first state, and its
    release (the controller taken back) at most the watchdog timeout after the burst's end.
    """
    from suspension_sim.control.gate import delay_steps_of, nan_burst_steps

    sc = row["scenario"]
    first, end = nan_burst_steps(nan_burst_start_s(sc["duration_s"]), NAN_BURST_S, dt_s)
    wd = delay_steps_of(watchdog_s, dt_s)
    hit = next(
        (iv for iv in row.get("rig", {}).get("failsafe_intervals", [])
         if iv[0] <= first + wd and (iv[1] is None or iv[1] > first)),
        None,
    )  # fmt: skip
    engaged, released = (None, None) if hit is None else hit
    out = {"burst_steps": [first, end], "watchdog_steps": wd, "engaged_step": engaged,
           "released_step": released, "engaged_after_s": None,
           "released_after_s": None}  # fmt: skip
    if engaged is not None:
        out["engaged_after_s"] = round((engaged - first) * dt_s, 9)
    if released is not None:
        out["released_after_s"] = round((released - end) * dt_s, 9)
    out["ok"] = (
        engaged is not None and released is not None and first <= engaged <= first + wd
        and released <= end + wd
    )  # fmt: skip
    return out


def _fault_reasons(name: str, row: dict) -> list[str]:
    """A fault scenario passes when the rig finished on the fail-safe with every state (and,
    after a NaN burst, the fail-safe engaged and was released within the watchdog timeout)."""
    rig, out = row.get("rig", {}), []
    fault = row["scenario"]["fault"]
    if not rig.get("failsafe_engaged"):
        out.append(f"{name}: the fail-safe never engaged ({FAULTS[fault]})")
    if rig.get("states", 0) < rig.get("expected_states", 0):
        out.append(f"{name}: {rig['states']} of {rig['expected_states']} states recorded")
    burst = row.get("nan_burst")
    if fault == "nan-burst" and burst is not None and not burst["ok"]:
        first, end = burst["burst_steps"]
        wd = burst["watchdog_steps"]
        out.append(
            f"{name}: NaN burst over states [{first}, {end}): the fail-safe must engage by "
            f"step {first + wd} and be released by step {end + wd} (watchdog timeout); it "
            f"engaged at {burst['engaged_step']}, released at {burst['released_step']}"
        )
    return out


def _fault_free_reasons(name: str, row: dict, max_watchdog_trips: int) -> list[str]:
    """Why a fault-free scenario fails: the controller under test exited, stalled, put the
    damper on the fail-safe or had commands rejected (``ridelab run`` exit 3, finished on
    the fail-safe, names no cause of its own: the rig's counts do)."""
    rig, out = row.get("rig", {}), []
    if rig.get("controller_exits", 0) > 0:
        out.append(f"{name}: the controller under test exited during the run (ridelab run "
                   f"exit {EXIT_FAILSAFE}, finished on the fail-safe)")  # fmt: skip
    trips = rig.get("watchdog_trips", 0)
    if trips > max_watchdog_trips:
        out.append(
            f"{name}: watchdog tripped {trips} times (allowed {max_watchdog_trips}); "
            f"{rig.get('missed_commands', 0)} commands missed (controller stalled)"
        )
    elif max_watchdog_trips == 0 and rig.get("failsafe_engaged"):
        out.append(f"{name}: the fail-safe engaged in a fault-free scenario (allowed: never)")
    if rig.get("rejected_commands", 0) > 0:
        out.append(f"{name}: {rig['rejected_commands']} commands rejected by the rig")
    if row.get("exit_code") == EXIT_FAILSAFE and not out and not 0 < trips <= max_watchdog_trips:
        out.append(f"{name}: the run finished on the fail-safe (ridelab run exit "
                   f"{EXIT_FAILSAFE})")  # fmt: skip
    return out


def verdict(rows: list[dict], max_watchdog_trips: int) -> tuple[bool, list[str]]:
    """Pass/fail of a battery and the reasons it failed.

    A fault-free scenario fails when the controller under test exited, the watchdog tripped
    more than ``max_watchdog_trips`` times, the fail-safe engaged at all (with the default of
    no trips allowed), a command was rejected, the run finished on the fail-safe otherwise,
    or a plant limit was broken (travel beyond the scenario's travel limit,
    :func:`apply_travel_rule`; a wheel off the ground for more than the stated share of the
    run). A fault scenario fails unless the fail-safe engaged and every state was recorded
    (after a NaN burst: engaged and released within the watchdog timeout,
    :func:`nan_burst_check`), and the plant's limits hold there too. Each reason names the
    scenario, the quantity and the limit.
    """
    reasons = []
    for row in rows:
        name = row["scenario"]["name"]
        if row.get("exit_code") not in (0, EXIT_FAILSAFE):
            reasons.append(f"{name}: the rig run failed (exit {row.get('exit_code')})")
            continue
        if row["scenario"].get("fault"):
            reasons += _fault_reasons(name, row)
        else:
            reasons += _fault_free_reasons(name, row, max_watchdog_trips)
        reasons += _limit_reasons(name, row.get("limits", []))
    return not reasons, reasons
