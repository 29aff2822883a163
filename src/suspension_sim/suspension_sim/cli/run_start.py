"""What ``ridelab run`` starts before it has parsed its options: the nodes' processes
(:mod:`suspension_sim.rig.warm_pool`), after the shared-memory clean, so that they load
while the command line is parsed and the run is planned (docs/startup.md)."""

from __future__ import annotations

import argparse

#: Niceness of the nodes off the control loop's critical path (recorder, road node, viewer):
#: the sim node and the controller preempt them whenever they wake up, and they still get
#: about a third of a core against a busy nice-0 process, enough to keep up (docs/rig.md).
BACKGROUND_NICE = 5

#: What :func:`start_early` started for this process's ``ridelab run``, if anything.
_EARLY: list = []


def _warm_nodes(args: argparse.Namespace) -> list[tuple[str, str, int]]:
    """The ``(package, executable, nice)`` of the nodes a run of ``args`` most likely has,
    the sim node first: started before the plan (:mod:`suspension_sim.rig.warm_pool`)."""
    nodes = [("suspension_sim", "sim_node", 0), ("suspension_sim", "recorder", BACKGROUND_NICE)]
    if not str(getattr(args, "road", "")).startswith("bag:"):  # a recorded road is replayed
        nodes.append(("road_publisher", "road_node", BACKGROUND_NICE))
    if args.mode != "free" and not args.controller_command:
        nodes.append(("controller_node", "controller", 0))
    return nodes


def start_early(argv: list[str]) -> None:
    """Clean the shared memory and start the run's node processes (:func:`_warm_nodes`)
    before the command line is parsed: ``main`` calls it for ``ridelab run`` with its raw
    arguments, which name the same nodes (``--controller-command``, ``--mode free``). A
    guess that is wrong costs nothing but the processes: the run starts what is missing
    and kills what no node takes."""
    from suspension_sim.rig.launcher import clean_shared_memory
    from suspension_sim.rig.warm_pool import WarmPool

    if any(a in ("-h", "--help") for a in argv):
        return
    value = {a: b for a, b in zip(argv, argv[1:], strict=False) if a.startswith("--")}
    value.update(a.split("=", 1) for a in argv if a.startswith("--") and "=" in a)
    guess = argparse.Namespace(
        mode=value.get("--mode", ""),
        controller_command=any(a.startswith("--controller-command") for a in argv),
        road=value.get("--road", ""),
    )
    clean_shared_memory()
    warm = WarmPool()
    _EARLY.append(warm)  # before any node starts: close_early finds them all
    warm.start(_warm_nodes(guess))


def close_early() -> None:
    """Kill what :func:`start_early` started and the run did not take (a refused command
    line)."""
    while _EARLY:
        _EARLY.pop().close()


def take_early(args: argparse.Namespace):
    """The warm pool of the run of ``args``: the one :func:`start_early` started, or a new
    one after a shared-memory clean (``run`` called from Python)."""
    from suspension_sim.rig.launcher import clean_shared_memory
    from suspension_sim.rig.warm_pool import WarmPool

    if _EARLY:
        return _EARLY.pop()
    clean_shared_memory()
    return WarmPool(_warm_nodes(args))
