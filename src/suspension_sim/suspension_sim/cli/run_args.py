"""Arguments shared by ``ridelab run`` and ``ridelab simulate``.

Both commands describe a run the same way (vehicle, road, controller, speed,
duration, seed, dt), so a live run and an offline run of the same arguments
are the same experiment and are scored by the same code.
"""

from __future__ import annotations

import argparse


def ranged(name: str, option: str, *, scale: float = 1.0, unit: str | None = None):
    """An argparse type: a number in the range ``ridelab_ros.ranges.RANGES[name]``.

    The error names the option (``'--speed': 200 is not allowed (must be ...)``); ``scale``
    and ``unit`` as :meth:`Range.check` (an option in ms against a range in s).
    """
    from ridelab_ros.ranges import RANGES

    rng = RANGES[name]

    def parse(text: str):
        try:
            value = int(text) if rng.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"'{option}': {text!r} is not allowed (must be {rng.allowed(scale, unit)})"
            ) from None
        try:
            return rng.check(value, option, scale=scale, unit=unit, special=False)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return parse


def add_run_arguments(parser: argparse.ArgumentParser, *, out_help: str) -> None:
    """Add the run-describing options to ``parser``."""
    parser.add_argument(
        "--vehicle",
        required=True,
        metavar="PRESET_OR_FILE",
        help="vehicle preset name (e.g. verros2005, semar-t, semar-t:2A) or a vehicle YAML file",
    )
    parser.add_argument(
        "--road",
        required=True,
        metavar="SPEC",
        help="road spec: iso8608:C[,seed=N], "
        "event:half_sine,height=0.1,length=2,at=20[+iso8608:B], "
        "sine:amplitude=M,wavelength=M, step:height=M,at=M, csv:PATH, bag:PATH (a recorded road)",
    )
    parser.add_argument(
        "--controller",
        default="passive",
        metavar="SPEC",
        help="control law and optional gains, e.g. skyhook-onoff,c_min=300,c_max=4000 "
        "(default: passive)",
    )
    parser.add_argument(
        "--speed",
        required=True,
        type=ranged("speed_mps", "--speed"),
        metavar="MPS",
        help="forward speed, m/s",
    )
    parser.add_argument(
        "--duration",
        required=True,
        type=ranged("duration_s", "--duration"),
        metavar="S",
        help="simulated duration, s",
    )
    parser.add_argument(
        "--seed", type=ranged("seed", "--seed"), default=None, metavar="N", help="random road seed"
    )
    parser.add_argument(
        "--dt",
        type=ranged("dt_s", "--dt"),
        default=1e-3,
        metavar="S",
        help="integration step, s (default 0.001)",
    )
    parser.add_argument("--out", required=True, metavar="FILE", help=out_help)


def resolve_road_spec(spec: str, vehicle) -> str:
    """The road spec a run of ``vehicle`` uses: a full car gets two tracks by default.

    A full car on a one-track road would see identical left and right profiles
    and never roll; unless the spec names ``tracks=`` (or is a CSV, whose columns
    decide), its random and event parts get ``tracks=2`` with the vehicle's front
    track width. Quarter and half cars keep the spec as given.
    """
    from road_publisher.spec import with_tracks

    if vehicle.model != "full" or "tracks=" in spec or spec.strip().startswith(("csv", "bag:")):
        return spec
    return with_tracks(spec, 2, float(vehicle.body.track_front_m))


def vehicle_config(vehicle) -> dict:
    """The vehicle as a run's embedded configuration: its vehicle file
    (:func:`suspension_sim.model.vehicle_file.vehicle_to_dict`)."""
    from suspension_sim.model.vehicle_file import vehicle_to_dict

    return vehicle_to_dict(vehicle)


def add_fault_arguments(parser: argparse.ArgumentParser, *, offline: bool) -> None:
    """Add the command fault options (``--fault-latency-ms``, ``--fault-drop``,
    ``--fault-seed``; ``ridelab run`` also ``--fault-jitter-ms``) to ``parser``."""
    latency_help = (
        "command latency, ms, applied ceil(L/dt) steps late through the rig's command gate "
        "(as 'ridelab run --fault-latency-ms' in lockstep; CSV output only)"
        if offline
        else "command latency (lockstep: applied ceil(L/dt) steps late; realtime: wall clock "
        "via the fault_injector node)"
    )
    parser.add_argument(
        "--fault-latency-ms", type=float, default=0.0, metavar="MS", help=latency_help
    )
    if not offline:
        parser.add_argument(
            "--fault-jitter-ms",
            type=float,
            default=0.0,
            metavar="MS",
            help="realtime: uniform jitter added to the latency",
        )
    parser.add_argument(
        "--fault-drop",
        type=float,
        default=0.0,
        metavar="P",
        help="probability that a command is lost",
    )
    parser.add_argument(
        "--fault-seed",
        type=ranged("fault_seed", "--fault-seed"),
        default=0,
        metavar="N",
        help="seed of the fault draws",
    )
