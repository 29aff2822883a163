"""The scorecard of ``ridelab hil-test``: the rows of a battery (:mod:`suspension_sim.rig.hil`)
with the travel rule and the NaN burst check of the safety gate
(:mod:`suspension_sim.rig.hil_gate`), the law's aim against passive, the verdict, and the
scorecard as JSON and as a table. See docs/hil.md, "Scorecard".
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from suspension_sim.rig.hil_gate import (
    FAULT_WATCHDOG_S,
    apply_travel_rule,
    corner_note,
    nan_burst_check,
    verdict,
)

#: What each law aims to beat passive in (the objective it is tuned for, issue 15 and
#: docs/control.md): ``law -> (metric, aim)``; every other law but passive aims at comfort.
LAW_AIMS = {"groundhook": ("dlc", "road holding"), "pid": ("settling_time_s", "bump settling")}
COMFORT_AIM = ("aw_mps2", "comfort")


def change_pct(value, baseline):
    if value is None or baseline is None or baseline == 0:
        return None
    return 100.0 * (value - baseline) / abs(baseline)


def _fmt(v, scale=1.0, digits=4):
    return "-" if v is None else f"{v * scale:.{digits}g}"


def _pct(v):
    return "" if v is None else f" ({v:+.1f}%)"


def format_scorecard(card: dict) -> str:
    """Readable table of a scorecard (:func:`build_scorecard`), each scenario named by its id
    and, last, by what it is (:attr:`suspension_sim.rig.hil.Scenario.title`)."""
    from suspension_sim.report.titles import scenario_title, vehicle_title

    cut = card["controller"]
    gains = f", gains {cut['gains']}" if cut.get("gains") else ""
    lines = [
        f"ridelab hil-test: controller {cut['text']!r} ({cut['kind']}{gains}), vehicle "
        f"{vehicle_title(card['settings']['vehicle'])}",
        f"{'scenario':<16} {'a_w m/s^2':>20} {'DLC':>18} {'travel rms mm':>20} "
        f"{'travel max mm':>20} {'settle s':>16} {'wd':>3} {'rej':>4}  what",
    ]
    for row in card["scenarios"]:
        name, what = row["scenario"]["name"], scenario_title(row["scenario"])
        if "controller" not in row:
            lines.append(f"{name:<16} run failed (exit {row.get('exit_code')})  {what}")
            continue
        c, ch, rig = row["controller"], row["change_pct"], row["rig"]
        lines.append(
            f"{name:<16} {_fmt(c['aw_mps2']) + _pct(ch['aw_mps2']):>20} "
            f"{_fmt(c['dlc']) + _pct(ch['dlc']):>18} "
            f"{_fmt(c['travel_rms_m'], 1e3) + _pct(ch['travel_rms_m']):>20} "
            f"{_fmt(c['travel_max_m'], 1e3) + _pct(ch['travel_max_m']):>20} "
            f"{_fmt(c['settling_time_s']) + _pct(ch['settling_time_s']):>16} "
            f"{rig['watchdog_trips']:>3} {rig['rejected_commands']:>4}  {what}"
        )
    lines.append("(change against passive in %; negative is better; wd = watchdog trips)")
    lines += _limit_lines(card) + _fault_lines(card) + _aim_lines(card)
    v = card["verdict"]
    lines.append("PASSED" if v["passed"] else "FAILED: " + "; ".join(v["reasons"]))
    return "\n".join(lines)


def _limit_lines(card: dict) -> list[str]:
    """A line per travel limit that is not the vehicle's (the passive rule)."""
    out = []
    for row in card["scenarios"]:
        for lim in row.get("limits", []):
            if lim.get("rule") == "passive":
                out.append(
                    f"{row['scenario']['name']}: travel limit {lim['limit'] * 1e3:.1f} mm"
                    f"{corner_note(lim, row['limits'])}: {lim['why']}"
                )
    return out


def _fault_lines(card: dict) -> list[str]:
    """A line per fault scenario: the fail-safe intervals; after a NaN burst, when the
    fail-safe engaged and released against the burst."""
    out = []
    for row in card["scenarios"]:
        fault = row["scenario"].get("fault")
        if not fault or "rig" not in row:
            continue
        ivs = ", ".join(f"[{a}, {'end' if b is None else b})"
                        for a, b in row["rig"].get("failsafe_intervals", []))  # fmt: skip
        line = f"{row['scenario']['name']}: fail-safe intervals (steps) {ivs or 'none'}"
        burst = row.get("nan_burst")
        if burst is not None:
            first, end = burst["burst_steps"]
            eng, rel = burst["engaged_after_s"], burst["released_after_s"]
            line += (
                f"; NaN burst [{first}, {end}): engaged "
                + ("never" if eng is None else f"{eng * 1e3:g} ms after it began")
                + ", control back "
                + ("never" if rel is None else f"{rel * 1e3:g} ms after it ended")
                + f" (allowed {burst['watchdog_steps']} steps)"
            )
        out.append(line)
    return out


def _aim_lines(card: dict) -> list[str]:
    """The law's aim against passive per scenario, and how often it beats passive."""
    aim = card.get("aim")
    if not aim:
        return []
    rows = [(r["scenario"]["name"], r["aim"]) for r in card["scenarios"] if r.get("aim")]
    law = card["controller"]["spec"].split(",")[0]
    out = [
        f"aim of {law}: {aim['aim']} ({aim['metric']}; gains {card['controller'].get('gains')})",
        f"{'scenario':<16} {'law':>10} {'passive':>10} {'change':>9}  beats passive",
    ]
    for name, a in rows:
        verdict_text = {True: "yes", False: "no", None: "-"}[a["beats_passive"]]
        change = "" if a["change_pct"] is None else f"{a['change_pct']:+.1f}%"
        out.append(f"{name:<16} {_fmt(a['controller']):>10} {_fmt(a['passive']):>10} "
                   f"{change:>9}  {verdict_text}")  # fmt: skip
    out.append(f"beats passive in {aim['beats']} of {aim['scored']} scenarios with {aim['metric']}")
    return out


def law_aim(cut) -> tuple[str, str] | None:
    """``(metric, aim)`` a law of ours aims to beat passive in (:data:`LAW_AIMS`); None for
    passive and for an external command. ``cut`` is a :class:`.hil.ControllerUnderTest`."""
    if cut.kind != "law":
        return None
    name = cut.spec.split(",")[0]
    return None if name == "passive" else LAW_AIMS.get(name, COMFORT_AIM)


def score_aims(cut, rows: list[dict]) -> dict | None:
    """Per fault-free scenario, the law's aim metric against passive (``row["aim"]``:
    ``{metric, controller, passive, change_pct, beats_passive}``, beats: lower than
    passive, None where the metric is not defined); returns the battery's count."""
    aim = law_aim(cut)
    if aim is None:
        return None
    metric, what = aim
    beats = scored = 0
    for row in rows:
        if row["scenario"].get("fault") or "controller" not in row:
            continue
        c, p = row["controller"].get(metric), row.get("passive", {}).get(metric)
        better = None if c is None or p is None else c < p
        row["aim"] = {"metric": metric, "controller": c, "passive": p,
                      "change_pct": change_pct(c, p), "beats_passive": better}  # fmt: skip
        scored += better is not None
        beats += better is True
    return {"metric": metric, "aim": what, "beats": beats, "scored": scored}


def build_scorecard(cut, rows, opts, battery_name: str, max_trips: int) -> dict:
    """The scorecard of a battery's rows: the travel rule applied to each row's limits, the
    NaN burst checked, the law's aim scored, and the verdict (:mod:`.hil_gate`); ``cut`` and
    ``opts`` are :class:`.hil.ControllerUnderTest` and :class:`.hil.RigOptions`."""
    watchdog_s = opts.watchdog_timeout_s if opts.watchdog_timeout_s > 0 else FAULT_WATCHDOG_S
    for row in rows:
        if "limits" in row:
            apply_travel_rule(row["limits"], row.get("passive", {}).get("travel_max_m_corners"))
        if row["scenario"].get("fault") == "nan-burst" and "rig" in row:
            row["nan_burst"] = nan_burst_check(row, opts.dt_s, watchdog_s)
    aim = score_aims(cut, rows)
    passed, reasons = verdict(rows, max_trips)
    return {
        "controller": asdict(cut),
        "battery": battery_name,
        "settings": {**asdict(opts), "max_watchdog_trips": max_trips},
        "aim": aim,
        "scenarios": rows,
        "verdict": {"passed": passed, "reasons": reasons},
    }


def write_scorecard(card: dict, out_dir: Path) -> tuple[Path, Path]:
    """``scorecard.json`` and ``scorecard.txt`` in ``out_dir``."""
    j = out_dir / "scorecard.json"
    t = out_dir / "scorecard.txt"
    j.write_text(json.dumps(card, indent=2, default=str))
    t.write_text(format_scorecard(card) + "\n")
    return j, t
