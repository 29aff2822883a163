"""Every ``ridelab`` subcommand keeps its options: names, defaults, help, types and ranges.

The snapshot ``fixtures/cli_options.json`` was taken from the parser before the option
declarations were shared between the subcommands; the shared builders must give back exactly
the same parsers. A deliberate change of an option regenerates it::

    tools/run python tests/test_cli_options.py --write
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pytest

SNAPSHOT = Path(__file__).resolve().parent / "fixtures" / "cli_options.json"
#: Strings every option's type is tried on: its range and its error are part of the option.
PROBES = ("-1", "0", "1e-6", "0.001", "0.5", "1", "3", "99", "233", "1e9", "abc", "1,2,3")
#: Subcommands declared outside ``suspension_sim.cli`` (their own package's).
FOREIGN = ("road",)


def _probe(kind) -> dict[str, str]:
    out = {}
    for text in PROBES:
        try:
            out[text] = repr(kind(text))
        except (argparse.ArgumentTypeError, ValueError, TypeError) as exc:
            out[text] = f"error: {exc}"
    return out


def _action(action: argparse.Action, group: str) -> dict:
    return {
        "options": list(action.option_strings),
        "dest": action.dest,
        "action": type(action).__name__,
        "default": repr(action.default),
        "required": action.required,
        "choices": None if action.choices is None else list(action.choices),
        "nargs": action.nargs,
        "const": repr(action.const),
        "metavar": action.metavar,
        "help": action.help,
        "group": group,
        "type": None if action.type is None else _probe(action.type),
    }


def describe(parser: argparse.ArgumentParser) -> dict:
    """Every option of ``parser`` in declaration order, and its subcommands by name."""
    groups = {id(a): g.title for g in parser._action_groups for a in g._group_actions}
    out: dict = {"prog": parser.prog, "description": parser.description, "options": []}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            out["subcommands"] = {
                name: describe(sub)
                for name, sub in action.choices.items()
                if parser.prog != "ridelab" or name not in FOREIGN
            }
            out["subcommand_help"] = {
                a.dest: a.help for a in action._choices_actions if a.dest in out["subcommands"]
            }
        elif not isinstance(action, argparse._HelpAction):
            out["options"].append(_action(action, groups.get(id(action), "")))
    return out


def current() -> dict:
    from suspension_sim.cli.main import build_parser

    return json.loads(json.dumps(describe(build_parser())))


@pytest.mark.parametrize("command", sorted(current()["subcommands"]))
def test_options_are_unchanged(command):
    want = json.loads(SNAPSHOT.read_text())["subcommands"][command]
    got = current()["subcommands"][command]
    assert got == want


def test_every_subcommand_is_in_the_snapshot():
    got = current()
    want = json.loads(SNAPSHOT.read_text())
    assert sorted(got["subcommands"]) == sorted(want["subcommands"])
    assert got["subcommand_help"] == want["subcommand_help"]


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    SNAPSHOT.write_text(json.dumps(current(), indent=1, sort_keys=True) + "\n")
