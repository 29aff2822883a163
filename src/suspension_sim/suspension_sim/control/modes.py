"""The command modes of ``DamperCommand`` by name, and the sim node's ``accepted_modes``
(no numba: the CLI checks its options with them before a node starts)."""

from __future__ import annotations

from controller_node.law_layout import MODE_COEFFICIENT, MODE_FORCE, MODE_PASSIVE

#: Command modes of ``DamperCommand`` by name (``accepted_modes`` of the sim node).
COMMAND_MODES = {"passive": MODE_PASSIVE, "coefficient": MODE_COEFFICIENT, "force": MODE_FORCE}


def parse_accepted_modes(text: str) -> frozenset[int]:
    """Mode numbers of a comma-separated list of mode names (``passive,coefficient``).

    Raises
    ------
    ValueError
        Naming an unknown mode and the allowed ones.
    """
    modes = set()
    for name in (t.strip() for t in text.split(",")):
        if not name:
            continue
        if name not in COMMAND_MODES:
            raise ValueError(
                f"accepted_modes: {name!r} is not allowed (must be among "
                f"{', '.join(COMMAND_MODES)})"
            )
        modes.add(COMMAND_MODES[name])
    if not modes:
        raise ValueError("accepted_modes: empty (name at least one of passive,coefficient,force)")
    return frozenset(modes)
