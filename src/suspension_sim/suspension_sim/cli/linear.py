"""``ridelab linear``: modes, exact stationary response and FRFs of a linear vehicle.

Examples::

    ridelab linear verros2005 --road C --speed 20
    ridelab linear semar-t --road C --speed 15 --coherence isotropic --json
    ridelab linear astra-half --linearise --frf frf.csv --fmin 0.1 --fmax 50

The numbers are those of :mod:`suspension_sim.linear` (docs/linear-analysis.md).
"""

from __future__ import annotations

import argparse
import math

from suspension_sim.cli import options as opt


def _band(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--band: {text!r} is not allowed (must be LMIN,LMAX in m, e.g. 0.2,90)"
        ) from None
    if not (0 < lo < hi and math.isfinite(hi)):
        raise argparse.ArgumentTypeError(
            f"--band: {text!r} is not allowed (need 0 < LMIN < LMAX, in m)"
        )
    return lo, hi


def _weights(text: str) -> tuple[float, float, float]:
    try:
        w = tuple(float(v) for v in text.split(","))
    except ValueError:
        w = ()
    if len(w) != 3 or any(not math.isfinite(v) or v < 0 for v in w):
        raise argparse.ArgumentTypeError(
            f"--weights: {text!r} is not allowed (must be three numbers >= 0, a1,a2,a3)"
        )
    return w  # type: ignore[return-value]


def add_parser(sub):
    p = sub.add_parser(
        "linear",
        help="modes, exact stationary RMS on an ISO 8608 road, J and FRFs of a linear vehicle",
        description=(
            "Linear analysis of a vehicle: natural frequencies and damping ratios, the exact "
            "stationary RMS of body acceleration, travel and dynamic tyre force on an ISO 8608 "
            "road, Verros et al. 2005 J (quarter car) and optionally the FRFs as CSV. "
            "See docs/linear-analysis.md."
        ),
    )
    p.add_argument("vehicle", metavar="VEHICLE", help="preset name or vehicle YAML (:variant)")
    linearise_help = "replace nonlinear springs/dampers by tangent rate / mean coefficient"
    opt.switch(p, "--linearise", linearise_help)
    opt.option(p, "--road", None, "C", "CLASS", "ISO 8608 class A-H (default C)")
    opt.option(p, "--gd-n0", float, None, "M3", "Gd(n0) in m^3 (overrides --road)")
    opt.option(p, "--waviness", float, 2.0, "W", "w (default 2)")
    opt.add_speed(p, float, 20.0, "m/s (default 20)")
    band_help = "wavelength band, m (default 0.2,90: the road generator's)"
    opt.option(p, "--band", _band, (0.2, 90.0), "LMIN,LMAX", band_help)
    method_help = "frequency-domain integration over the band, or Lyapunov (w = 2, unbounded band)"
    methods = ("frequency", "lyapunov")
    opt.option(p, "--method", None, "frequency", None, method_help, choices=methods)
    coherence_help = "left/right tracks of a full car (default in-phase)"
    coherences = ("in-phase", "isotropic", "independent")
    opt.option(p, "--coherence", None, "in-phase", None, coherence_help, choices=coherences)
    weights_help = "weights of J (default 1/3 each)"
    opt.option(p, "--weights", _weights, (1 / 3, 1 / 3, 1 / 3), "A1,A2,A3", weights_help)
    opt.option(p, "--frf", None, None, "CSV", "write |H| and phase to CSV")
    opt.option(p, "--fmin", float, 0.1, None, "FRF lowest frequency, Hz")
    opt.option(p, "--fmax", float, 50.0, None, "FRF highest frequency, Hz")
    opt.option(p, "--n", int, 400, None, "FRF number of frequencies (log-spaced)")
    opt.add_json(p)
    p.set_defaults(func=run)
    return p


def _road(args) -> tuple[float, str]:
    """Gd(n0) in m^3 of the road options and how to name the road."""
    if args.gd_n0 is not None:
        gd = float(args.gd_n0)
        return gd, f"Gd(n0) = {gd:g} m^3"
    from road_publisher.iso8608 import road_class

    gd = road_class(args.road).gd_n0_mean_m3
    return gd, f"ISO 8608 class {args.road.upper()} (Gd(n0) = {gd:g} m^3)"


def _coherence(car, args):
    """The left/right coherence of ``--coherence`` (None: in phase, or not a full car)."""
    if car.model != "full" or args.coherence == "in-phase":
        return None
    if args.coherence == "independent":
        return 0.0
    from road_publisher.tracks import isotropic_coherence

    width = 0.5 * (car.body.track_front_m + car.body.track_rear_m)
    return lambda n: isotropic_coherence(n, width, args.waviness)


def _rms(ss, gd: float, args, coherence):
    """The exact stationary RMS of every output of ``ss`` by ``--method``."""
    from suspension_sim import linear

    if args.method == "frequency":
        return linear.stationary_rms(
            ss, gd, args.waviness, args.speed, band_m=args.band, coherence=coherence
        )
    if args.waviness != 2.0:
        raise ValueError(f"--waviness: {args.waviness!r} is not allowed with --method lyapunov")
    if coherence is not None and callable(coherence):
        raise ValueError("--coherence isotropic is not allowed with --method lyapunov")
    lyapunov_coherence = 1.0 if coherence is None else coherence
    return linear.stationary_rms_lyapunov(
        ss, gd, args.speed, coherence=lyapunov_coherence, f_max_hz=args.speed / args.band[0]
    )


def _performance_index(vehicle, gd: float, args) -> dict:
    """Verros et al. (2005) J of a quarter car as a JSON-ready dict."""
    from suspension_sim import linear

    road = (gd, args.waviness, args.speed)
    opts = {"band_m": args.band, "weights": args.weights, "method": args.method}
    J = linear.stationary_performance_index(vehicle, *road, **opts)
    parts = {"J1": float(J.J1), "J2": float(J.J2), "J3": float(J.J3), "J": float(J.J)}
    return {**parts, "weights": list(J.weights)}


def _write_frf(ss, names: list[str], args) -> None:
    """``--frf``: |H| and phase of every output on a one-track road, as CSV."""
    import numpy as np

    from suspension_sim import linear

    if not (0 < args.fmin < args.fmax and args.n >= 2):
        raise ValueError(
            f"--fmin/--fmax/--n: {args.fmin!r}, {args.fmax!r}, {args.n!r} are not allowed "
            "(need 0 < fmin < fmax and n >= 2)"
        )
    f = np.geomspace(args.fmin, args.fmax, args.n)
    H = linear.track_frequency_response(ss, f, args.speed).sum(axis=-1)  # one-track road
    cols = {"f_hz": f}
    for j, n in enumerate(names):
        cols[f"abs_{n}"] = np.abs(H[:, j])
        cols[f"phase_{n}_rad"] = np.angle(H[:, j])
    header = ",".join(cols)
    np.savetxt(args.frf, np.column_stack(list(cols.values())), delimiter=",", header=header,
               comments="", fmt="%.10g")  # fmt: skip


def analyse(args) -> dict:
    """The result of ``ridelab linear`` as a JSON-ready dict."""
    from suspension_sim import linear
    from suspension_sim.model.vehicle_file import load_vehicle

    car = load_vehicle(args.vehicle)
    gd, road = _road(args)
    model = linear.linear_model(car, linearise=args.linearise)
    ss = linear.state_space(model)
    names = [
        n
        for n in ss.output_names
        if n.startswith(("body_acc", "pitch_acc", "roll_acc", "travel", "tyre_force"))
        and not n.startswith("travel_rate")
    ]
    ss = ss.select_outputs(names)
    rms = _rms(ss, gd, args, _coherence(car, args))
    out = {
        "vehicle": car.name,
        "model": car.model,
        "road": road,
        "speed_mps": args.speed,
        "band_m": list(args.band),
        "method": args.method,
        "modes": [
            {
                "label": m.label,
                "natural_frequency_hz": m.natural_frequency_hz,
                "damped_frequency_hz": m.damped_frequency_hz,
                "damping_ratio": m.damping_ratio,
            }
            for m in linear.modal_analysis(model)
        ],
        "rms": {n: float(v) for n, v in zip(names, rms, strict=True)},
    }
    if car.model == "quarter":
        out["J"] = _performance_index(model if args.linearise else car, gd, args)
    if args.frf:
        _write_frf(ss, names, args)
        out["frf_csv"] = str(args.frf)
    return out


def format_table(res: dict) -> str:
    lines = [
        f"vehicle {res['vehicle']} ({res['model']} car); {res['road']}; "
        f"{res['speed_mps']:g} m/s; band {res['band_m'][0]:g}-{res['band_m'][1]:g} m; "
        f"method {res['method']}",
        "modes:",
    ]
    for m in res["modes"]:
        lines.append(
            f"  {m['label']:28s} {m['natural_frequency_hz']:8.3f} Hz  "
            f"damping ratio {m['damping_ratio']:.3f}"
        )
    lines.append("stationary RMS:")
    units = {"body_acc": "m/s^2", "pitch_acc": "rad/s^2", "roll_acc": "rad/s^2"}
    for n, v in res["rms"].items():
        unit = next((u for k, u in units.items() if n.startswith(k)), None)
        unit = unit or ("m" if n.startswith("travel") else "N")
        lines.append(f"  {n:16s} {v:12.6g} {unit}")
    if "J" in res:
        J = res["J"]
        lines.append(
            f"J (Verros et al. 2005 eq. 8, weights {', '.join(f'{w:.3g}' for w in J['weights'])}): "
            f"J1 {J['J1']:.6g}  J2 {J['J2']:.6g}  J3 {J['J3']:.6g}  J {J['J']:.6g}"
        )
    if "frf_csv" in res:
        lines.append(f"FRFs written to {res['frf_csv']}")
    return "\n".join(lines)


def run(args) -> int:
    import json

    from suspension_sim.cli.main import CliError

    try:
        res = analyse(args)
    except (ValueError, OSError) as exc:
        raise CliError(str(exc)) from None
    print(json.dumps(res) if args.json else format_table(res))
    return 0
