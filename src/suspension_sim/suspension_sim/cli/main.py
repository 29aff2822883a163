"""The ``ridelab`` command line.

Each subcommand lives in its own module that exposes ``add_parser(subparsers)``;
that function builds the subcommand's parser and sets ``func`` (called with the
parsed arguments, returning the exit code).  Modules are imported here, but
their heavy dependencies (numba kernels, ROS) are imported inside ``func`` so
that ``ridelab --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: (module, description) of every subcommand, in the order ``--help`` lists them.
SUBCOMMANDS: list[str] = [
    "suspension_sim.cli.run",
    "suspension_sim.cli.simulate",
    "suspension_sim.cli.score",
    "suspension_sim.cli.bag",
    "suspension_sim.cli.view",
    "suspension_sim.cli.optimize",
    "suspension_sim.cli.tune",
    "suspension_sim.cli.report",
    "suspension_sim.cli.compare",
    "road_publisher.cli",
    "suspension_sim.cli.linear",
    "suspension_sim.cli.hil",
    "suspension_sim.cli.replay",
    "suspension_sim.cli.list",
]


class CliError(Exception):
    """A user error: printed as ``ridelab: error: ...`` with exit code 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ridelab",
        description="ridelab: a ROS 2 virtual test rig for vehicle suspensions.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in SUBCOMMANDS:
        importlib.import_module(name).add_parser(sub)
    return parser


def strip_ros_args(argv: list[str]) -> list[str]:
    """Drop ``--ros-args ... [--]`` (ridelab started as a node, e.g. ``ridelab replay``)."""
    if "--ros-args" not in argv:
        return argv
    i = argv.index("--ros-args")
    rest = argv[i + 1 :]
    tail = rest[rest.index("--") + 1 :] if "--" in rest else []
    return argv[:i] + tail


def main(argv: list[str] | None = None) -> int:
    argv = strip_ros_args(sys.argv[1:] if argv is None else list(argv))
    if argv[:1] == ["run"]:  # its nodes load while the rest of the CLI does
        from suspension_sim.cli.run_start import close_early, start_early

        start_early(argv[1:])
        try:
            return _main(argv)
        finally:
            close_early()
    return _main(argv)


def _main(argv: list[str]) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # a reader that closed the pipe (| head): end quietly, as bag info
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (CliError, ValueError, OSError) as exc:
        print(f"ridelab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    # under ``python -m`` this file is ``__main__``; run the package's own module so the
    # subcommands' ``suspension_sim.cli.main.CliError`` is the class ``main`` catches
    from suspension_sim.cli.main import main as _package_main

    sys.exit(_package_main())
