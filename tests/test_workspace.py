"""The colcon workspace installs what ``ros2 run`` needs.

``ros2 run PKG EXE`` finds ``<prefix>/lib/PKG/EXE`` where ``<prefix>`` is the
package's entry in the ament index (``share/ament_index/resource_index/packages``).
Every console script declared in a package's ``setup.cfg`` (or ``setup.py``) must resolve
that way.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix

ROOT = Path(__file__).resolve().parents[1]
PYTHON_PACKAGES = ["ridelab_ros", "road_publisher", "controller_node", "suspension_sim"]


def declared_executables(pkg: str) -> list[str]:
    """Console scripts and scripts named in ``src/<pkg>/setup.cfg`` (or console scripts in
    ``setup.py``), read without running."""
    import configparser

    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "src" / pkg / "setup.cfg")
    lines = cfg.get("options.entry_points", "console_scripts", fallback="").splitlines()
    names = [line.split("=")[0].strip() for line in lines if line.strip()]
    scripts = cfg.get("options", "scripts", fallback="").split()
    names += [os.path.basename(s) for s in scripts]
    tree = ast.parse((ROOT / "src" / pkg / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    for elt in value.elts:
                        names.append(elt.value.split("=")[0].strip())
    return names


CASES = [(pkg, exe) for pkg in PYTHON_PACKAGES for exe in declared_executables(pkg)]


@pytest.mark.parametrize(("pkg", "exe"), CASES, ids=[f"{p}/{e}" for p, e in CASES])
def test_executable_resolves_like_ros2_run(pkg: str, exe: str) -> None:
    prefix = Path(get_package_prefix(pkg))
    path = prefix / "lib" / pkg / exe
    assert path.is_file(), f"{path} missing: run 'make setup'"
    assert os.access(path, os.X_OK), f"{path} is not executable"


def test_every_package_is_in_the_ament_index() -> None:
    for pkg in [*PYTHON_PACKAGES, "suspension_interfaces"]:
        prefix = Path(get_package_prefix(pkg))
        marker = prefix / "share" / "ament_index" / "resource_index" / "packages" / pkg
        assert marker.is_file(), marker


#: Files each package installs under ``share/<pkg>`` besides ``package.xml`` (``ros2 launch``,
#: the road node's default parameters, the DDS profiles).
SHARED_FILES = {
    "road_publisher": ["params/road_node.yaml"],
    "suspension_sim": ["launch/rig.launch.py", "config/fastdds_rig.xml"],
}


def test_data_files_are_installed() -> None:
    for pkg in PYTHON_PACKAGES:
        share = Path(get_package_prefix(pkg)) / "share" / pkg
        for name in ["package.xml", *SHARED_FILES.get(pkg, [])]:
            assert (share / name).is_file(), f"{share / name} missing: run 'make setup'"


def test_package_xml_declares_what_setup_needs() -> None:
    for pkg in PYTHON_PACKAGES:
        xml = (ROOT / "src" / pkg / "package.xml").read_text()
        assert "<build_type>ament_python</build_type>" in xml
        assert (ROOT / "src" / pkg / "resource" / pkg).is_file()
        assert "rclpy" in xml


def test_interface_messages_import() -> None:
    from suspension_interfaces.msg import DamperCommand, RoadSegment, VehicleState

    state = VehicleState()
    assert len(state.tyre_force_n) == 4
    assert DamperCommand.MODE_COEFFICIENT == 1
    assert RoadSegment().dx_m == 0.0


# -- import graph ------------------------------------------------------------------------------
#: package.xml key of every third-party import name (rosdep keys; ``-pip`` where rosdep has none).
ROSDEP_KEYS = {
    "numpy": "python3-numpy",
    "setuptools": "python3-setuptools",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "mcap": "python3-mcap-ros2-support-pip",
    "rosbags": "python3-rosbags-pip",
    "rainflow": "python3-rainflow-pip",
    "pymoo": "python3-pymoo-pip",
    "rerun": "python3-rerun-sdk-pip",
    "dask": "python3-dask-pip",
    "tqdm": "python3-tqdm",
    "zstandard": "python3-zstandard",
    "lz4": "python3-lz4",
    "pandas": "python3-pandas",
}


#: Top-level Python packages a ROS package installs besides the one of its own name.
EXTRA_TOP_LEVEL = {"suspension_sim": ("ridelab",)}


def _modules() -> dict[str, Path]:
    """Every module of the Python packages: dotted name -> file."""
    out = {}
    for pkg in PYTHON_PACKAGES:
        base = ROOT / "src" / pkg
        tops = (pkg, *EXTRA_TOP_LEVEL.get(pkg, ()))
        for f in sorted(f for top in tops for f in (base / top).rglob("*.py")):
            parts = f.relative_to(base).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def _imports(name: str, path: Path) -> list[str]:
    """Absolute names of everything ``path`` imports, at module level or inside functions.

    ``from P import x`` counts as an import of ``P.x`` when that is a module, else of ``P``.
    """
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out += [f"{mod}.{a.name}" for a in node.names] + [mod]
    return out


def import_graph() -> dict[str, set[str]]:
    """Module -> modules of our packages it imports (see :func:`_imports`)."""
    mods = _modules()
    graph = {}
    for name, path in mods.items():
        names = _imports(name, path)
        edges = set()
        for n in names:
            if n in mods:
                edges.add(n)
        for n in names:  # ``from P import x`` with x not a module: P itself
            parent = n.rpartition(".")[0]
            if n not in mods and parent in mods and not any(e.startswith(n) for e in edges):
                edges.add(parent)
        edges.discard(name)
        graph[name] = {e for e in edges if not name.startswith(e + ".")}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_cycle_finder_finds_a_two_module_cycle() -> None:
    graph = {"p.a": {"p.b"}, "p.b": {"p.a", "p.c"}, "p.c": set()}
    assert _cycles(graph) == [["p.a", "p.b"]]


def test_no_import_cycles_in_src() -> None:
    cycles = _cycles(import_graph())
    assert not cycles, f"import cycles: {cycles}"


def _declared(pkg: str) -> set[str]:
    import xml.etree.ElementTree as ET

    root = ET.parse(ROOT / "src" / pkg / "package.xml").getroot()
    tags = ("depend", "exec_depend", "build_depend", "build_export_depend")
    return {e.text.strip() for t in tags for e in root.iter(t) if e.text}


def test_package_xml_declares_every_import() -> None:
    import sys

    missing = []
    for pkg in PYTHON_PACKAGES:
        declared = _declared(pkg)
        own = (pkg, *EXTRA_TOP_LEVEL.get(pkg, ()))
        for name, path in _modules().items():
            if name.split(".")[0] not in own:
                continue
            for imp in _imports(name, path):
                top = imp.split(".")[0]
                if top in sys.stdlib_module_names or top in own:
                    continue
                key = ROSDEP_KEYS.get(top, top)
                if key not in declared:
                    missing.append(f"{pkg}: {path.relative_to(ROOT)} imports {top} ({key})")
    assert not sorted(set(missing)), "\n".join(sorted(set(missing)))


def test_ridelab_sits_on_top() -> None:
    """The Python API imports the library and the CLI; nothing of theirs imports it."""
    graph = import_graph()
    assert any(n.startswith("ridelab.") for n in graph), "ridelab is not scanned"
    below = [
        f"{name} imports {dep}"
        for name, deps in graph.items()
        if not (name == "ridelab" or name.startswith("ridelab."))
        for dep in deps
        if dep == "ridelab" or dep.startswith("ridelab.")
    ]
    assert not below, "\n".join(below)
