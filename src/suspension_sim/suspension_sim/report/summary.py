"""One-screen summary of a run: the headline metrics of a bag, as ``ridelab run`` prints them."""

from __future__ import annotations

import math
import warnings
from pathlib import Path


def _fmt(value, unit: str = "", digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}g}{(' ' + unit) if unit else ''}"


def short_gains(spec: str) -> str:
    """A controller spec for reading: every numeric gain printed with ``%.6g``
    (``skyhook-onoff,csky=4743.416490252569`` -> ``skyhook-onoff,csky=4743.42``). The exact
    spec, every digit, is what a run records and passes on."""
    parts = str(spec).split(",")
    out = parts[:1]
    for item in parts[1:]:
        key, eq, value = item.partition("=")
        try:
            out.append(f"{key}={float(value):.6g}" if eq else item)
        except ValueError:
            out.append(item)
    return ",".join(out)


def bag_scores(path: str | Path, bag=None) -> tuple[dict, dict]:
    """Score ``/vehicle/state`` of a bag; returns (scores, rig status summary). ``bag``: the
    bag already read, with at least ``/vehicle/state`` and ``/rig/status``."""
    from suspension_sim.bag.reader import read_bag
    from suspension_sim.metrics.record import check_weighting_duration, sampling_rate

    if bag is None:
        bag = read_bag(path, topics=["/vehicle/state", "/rig/status"])
    cols = bag.columns
    if not cols:
        raise ValueError(f"bag {str(path)!r}: no /vehicle/state messages to score")
    t = cols["sim_time_s"]
    check_weighting_duration(t.size, sampling_rate(t))  # before scipy is imported for nothing
    from suspension_sim.metrics.score import score_time_history

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scores = score_time_history(cols)
    status = {}
    if "/rig/status" in bag.topics and bag.topics["/rig/status"].messages:
        last = bag.topics["/rig/status"].messages[-1]
        status = {
            "mode": last.mode,
            "steps": int(last.step),
            "missed_commands": int(last.missed_commands),
            "rejected_commands": int(last.rejected_commands),
            "period_p50_s": float(last.period_p50_s),
            "period_p99_s": float(last.period_p99_s),
            "overrun_fraction": float(last.overrun_fraction),
            "latency_p50_s": float(last.latency_p50_s),
            "latency_p99_s": float(last.latency_p99_s),
        }
    status["states"] = int(t.size)
    status["duration_s"] = float(t[-1] - t[0]) if t.size else 0.0
    return scores, status


def format_summary(scores: dict, status: dict) -> str:
    """Readable headline metrics (ISO 2631-1 comfort, road holding, travel, rig health)."""
    lines = []
    lines.append(
        f"states {status.get('states', 0)} over {_fmt(status.get('duration_s'), 's')}"
        + (f", mode {status['mode']}" if "mode" in status else "")
    )
    lines.append(
        f"body acceleration: rms {_fmt(scores.get('body_acc_rms_mps2'), 'm/s^2')}, "
        f"a_w {_fmt(scores.get('aw_mps2'), 'm/s^2')}, "
        f"VDV {_fmt(scores.get('vdv_mps175'), 'm/s^1.75')}, "
        f"MTVV {_fmt(scores.get('mtvv_mps2'), 'm/s^2')}"
    )
    comfort = scores.get("comfort")
    if comfort:
        words = ", ".join(comfort) if isinstance(comfort, list) else str(comfort)
        lines.append(f"comfort (ISO 2631-1 Annex C): {words}")
    corners = scores.get("corners") or {"": scores}
    for name, c in corners.items():
        label = f"[{name}] " if name else ""
        lines.append(
            f"{label}travel rms {_fmt(c.get('travel_rms_m'), 'm')}, "
            f"max {_fmt(c.get('travel_max_m'), 'm')}; "
            f"DLC {_fmt(c.get('dlc'))}; wheel hop {_fmt(c.get('wheel_hop_share'))}"
        )
    if "missed_commands" in status:
        lines.append(
            f"rig: missed commands {status['missed_commands']}, rejected "
            f"{status['rejected_commands']}"
            + (
                f", period p50 {status['period_p50_s'] * 1e3:.3f} ms p99 "
                f"{status['period_p99_s'] * 1e3:.3f} ms, overruns "
                f"{100 * status['overrun_fraction']:.2f} %"
                if status.get("period_p50_s")
                else ""
            )
        )
    return "\n".join(lines)


def print_bag_summary(path: str | Path, *, as_json: bool = False, bag=None) -> None:
    """Print the headline metrics; a record the scorer cannot take is said, not raised.

    ``as_json`` prints one JSON object instead: ``{"bag": path, "metrics": the score (as
    ``ridelab score --json``), "status": the rig status}``, with ``"error"`` and no metrics
    for a record the scorer cannot take. ``bag``: as :func:`bag_scores`.
    """
    import json

    from suspension_sim.report.scores import jsonable

    try:
        scores, status = bag_scores(path, bag)
    except ValueError as exc:
        if as_json:
            print(json.dumps({"bag": str(path), "metrics": None, "error": str(exc)}))
        else:
            print(f"no ISO 2631 summary for {path}: {exc}")
        return
    if as_json:
        print(json.dumps(jsonable({"bag": str(path), "metrics": scores, "status": status})))
    else:
        print(format_summary(scores, status))
