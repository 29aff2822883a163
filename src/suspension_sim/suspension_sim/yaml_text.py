"""YAML of ridelab's own records (``metadata.yaml``, QoS profiles, the run's parameters):
read and written with libyaml's parser and emitter when PyYAML has them.

They give the same documents as PyYAML's pure-Python ``safe_load``/``safe_dump`` and take a
fifth to a tenth of the time: a 1 s run's 14 kB ``metadata.yaml`` is written in 4 ms instead
of 20 ms and read in 7 ms instead of 36 ms, twice per run (the recorder's close, the summary).
The files users write for the CLI (vehicles, problems, ``--params``) keep ``yaml.safe_load``
and its messages. The recorder reads its ``config_file`` with :func:`load`, or as JSON when
its name ends in ``.json`` (what ``ridelab run`` writes; JSON numbers such as ``1e-05`` are
then floats, where YAML 1.1 read them as strings).
"""

from __future__ import annotations

from typing import Any

import yaml

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def load(text: str) -> Any:
    """``yaml.safe_load(text)``; raises :class:`yaml.YAMLError` as it does."""
    return yaml.load(text, Loader=_LOADER)  # noqa: S506 (a safe loader)


def dump(data: Any, *, block: bool = True) -> str:
    """``yaml.safe_dump(data, sort_keys=False)``, in block style unless ``block`` is False
    (then PyYAML's default: flow style for collections of scalars)."""
    style = {"default_flow_style": False} if block else {}
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False, **style)
