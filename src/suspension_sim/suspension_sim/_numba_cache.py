"""numba's on-disk cache, keyed by the sources the kernels compile in.

numba keys a cached function by the content of the file that defines it only. The kernels
in ``kernels.py``, ``kernel_batch.py``, ``simulate.py`` and ``sim_core.py`` inline element
laws, the parameter layout, the actuator and the control laws from other files, so after an
edit of, say, ``kernel_params.py`` they would run stale machine code (seen in this project:
half and full cars diverged after the corner block grew). :func:`use_source_keyed_cache`
points numba at a cache directory named by a hash of every numba source of ridelab, so any
change to any of them starts from an empty cache and recompiles. It must run before the
kernels are decorated, which is why ``suspension_sim/__init__.py`` calls it.

Set ``RIDELAB_NUMBA_CACHE_DIR`` to choose the parent directory (default: ``__pycache__``
next to this file, or ``~/.cache/ridelab/numba`` if that is not writable); a
``NUMBA_CACHE_DIR`` set by the user is replaced.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import shutil
import sys
from importlib.util import find_spec
from pathlib import Path

#: Packages whose modules can be compiled into ridelab's kernels.
OWN_PACKAGES = ("suspension_sim", "controller_node", "road_publisher")

#: Cache directories kept besides the current one (the newest by modification time).
KEEP_OLD = 3


def _imports(path: Path, package: str) -> list[str]:
    """Absolute names of the modules ``path`` imports (``import``/``from`` at any depth)."""
    tree = ast.parse(path.read_bytes())
    base = package.split(".")
    if path.name != "__init__.py":
        base = base + [path.stem]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                head = base[: len(base) - node.level]
                mod = ".".join(head + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append(mod)
            out += [f"{mod}.{a.name}" for a in node.names]  # ``from suspension_sim import kernels``
    return out


def numba_sources() -> list[Path]:
    """ridelab files that define numba functions and every ridelab module they import.

    The imported modules matter because numba compiles their constants and functions in
    (e.g. the parameter layout of ``kernel_params.py``). Sorted by path.
    """
    here = Path(__file__).resolve().parent
    dirs = _package_dirs(here)
    todo = [(f, _module_name(f, here)) for f in _candidates(here) if b"njit" in f.read_bytes()]
    seen: dict[Path, str] = {}
    while todo:
        f, mod = todo.pop()
        if f in seen:
            continue
        seen[f] = mod
        for name in _imports(f, mod.rpartition(".")[0] if f.name != "__init__.py" else mod):
            dep = _module_file(name, dirs)
            if dep is not None:
                todo.append((dep, name))
    return sorted(seen)


def _package_dirs(here: Path) -> dict[str, Path]:
    """Source directory of each of :data:`OWN_PACKAGES` (located, not imported)."""
    dirs = {"suspension_sim": here}
    for pkg in OWN_PACKAGES[1:]:
        spec = find_spec(pkg)
        if spec is not None and spec.submodule_search_locations:
            dirs[pkg] = Path(next(iter(spec.submodule_search_locations))).resolve()
    return dirs


def _module_file(name: str, dirs: dict[str, Path]) -> Path | None:
    """File of module ``name`` (or of the module an imported attribute ``name`` is in)."""
    parts = name.split(".")
    if parts[0] not in dirs:
        return None
    while len(parts) > 1:
        base = dirs[parts[0]].joinpath(*parts[1:])
        for f in (base.with_suffix(".py"), base / "__init__.py"):
            if f.is_file():
                return f.resolve()
        parts.pop()
    return None


def _module_name(f: Path, here: Path) -> str:
    rel = f.relative_to(here).with_suffix("")
    parts = ["suspension_sim", *rel.parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def source_key(files: list[Path]) -> str:
    """First 16 hex digits of the SHA-256 over the files' names and contents."""
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _writable_parent() -> Path:
    env = os.environ.get("RIDELAB_NUMBA_CACHE_DIR")
    candidates = [Path(env)] if env else []
    candidates += [
        Path(__file__).resolve().parent / "__pycache__",
        Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "ridelab" / "numba",
    ]
    for c in candidates:
        try:
            c.mkdir(parents=True, exist_ok=True)
            if os.access(c, os.W_OK):
                return c
        except OSError:
            continue
    raise OSError("no writable directory for numba's cache (set RIDELAB_NUMBA_CACHE_DIR)")


def _prune(parent: Path, current: Path) -> None:
    old = [d for d in parent.glob("numba-*") if d.is_dir() and d != current]
    old.sort(key=lambda d: d.stat().st_mtime, reverse=True)
    for d in old[KEEP_OLD:]:
        shutil.rmtree(d, ignore_errors=True)


def _stamp(paths: list[Path]) -> dict[str, list[int]]:
    """Modification time (ns) and size of each of ``paths``."""
    out = {}
    for p in paths:
        st = p.stat()
        out[str(p)] = [st.st_mtime_ns, st.st_size]
    return out


def _candidates(here: Path) -> list[Path]:
    """The files :func:`numba_sources` starts from (every module of the package and of its
    subpackages, njit or not yet)."""
    return sorted(here.glob("*.py")) + sorted(here.glob("*/*.py"))


def cached_source_key(parent: Path, root: Path | None = None, sources=None) -> str:
    """:func:`source_key` of :func:`numba_sources`, remembered in ``parent/source-key.json``
    with the modification time and size of every source and of every module the search
    starts from: while none has changed and none has come or gone, a process reads the key
    back (some 200 ``stat`` calls) instead of parsing and hashing the sources (0.2 s of CPU
    in every process). ``root`` and ``sources`` (default: this package and
    :func:`numba_sources`) are for tests."""
    here = Path(__file__).resolve().parent if root is None else root
    memo = parent / "source-key.json"
    try:
        data = json.loads(memo.read_text())
        files = [Path(f) for f in data["files"]]
        if data["candidates"] == _stamp(_candidates(here)) and data["files"] == _stamp(files):
            return str(data["key"])
    except (OSError, ValueError, KeyError, TypeError):
        pass  # none yet, unreadable, or a source has changed: compute it
    files = (sources or numba_sources)()
    # stamped before hashing: an edit meanwhile shows as a change
    data = {"candidates": _stamp(_candidates(here)), "files": _stamp(files)}
    data["key"] = source_key(files)
    tmp = memo.with_name(f"{memo.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(data))
        os.replace(tmp, memo)  # whole or not at all, for a process reading it meanwhile
    except OSError:
        tmp.unlink(missing_ok=True)
    return str(data["key"])


def use_source_keyed_cache() -> Path | None:
    """Point ``numba.config.CACHE_DIR`` at ``<parent>/numba-<source key>``; return it.

    Leaves numba alone (returns None) when no writable directory exists; numba then uses
    its own locations.
    """
    try:
        parent = _writable_parent()
        target = parent / f"numba-{cached_source_key(parent)}"
        target.mkdir(exist_ok=True)
        os.utime(target)
        _prune(parent, target)
    except OSError:
        return None
    # numba re-reads NUMBA_* variables when they change (config.reload_config), so the
    # variable is set too; child processes (the rig's nodes) inherit the same directory.
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    if "numba" in sys.modules:
        from numba.core import config

        config.CACHE_DIR = str(target)
    return target
