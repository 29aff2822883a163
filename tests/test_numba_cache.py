"""numba's cache directory is keyed by every numba source (suspension_sim._numba_cache)."""

import os
import subprocess
import sys

from numba.core import config

import suspension_sim  # noqa: F401  (sets the cache directory)
from suspension_sim import _numba_cache as nc


def test_every_file_the_kernels_compile_in_is_part_of_the_key():
    names = {f.name for f in nc.numba_sources()}
    # the defining files and the files whose constants and laws they inline
    for name in ("kernels.py", "kernel_batch.py", "kernel_params.py", "elements.py",
                 "actuator.py", "simulate.py", "laws.py", "sampling.py"):  # fmt: skip
        assert name in names, name


def test_a_changed_dependency_changes_the_directory(tmp_path):
    a = tmp_path / "kernel_params.py"
    a.write_text("N = 1  # njit\n")
    k1 = nc.source_key([a])
    a.write_text("N = 2  # njit\n")
    assert nc.source_key([a]) != k1


def test_numba_uses_it_in_this_process_and_in_child_processes():
    want = f"numba-{nc.source_key(nc.numba_sources())}"
    assert os.path.basename(config.CACHE_DIR) == want
    assert os.environ["NUMBA_CACHE_DIR"] == config.CACHE_DIR
    code = "import suspension_sim, numba.core.config as c; print(c.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert os.path.basename(out.stdout.strip()) == want


def test_the_key_is_remembered_until_a_source_changes_or_a_module_comes(tmp_path):
    root = tmp_path / "pkg"
    parent = root / "__pycache__"  # as in use: the memo is written inside the package
    (root / "model").mkdir(parents=True)
    parent.mkdir()
    a = root / "model" / "kernels.py"
    a.write_text("N = 1  # njit\n")
    calls = []

    def sources():
        calls.append(1)
        return sorted(root.rglob("*.py"))

    k1 = nc.cached_source_key(parent, root, sources)
    assert k1 == nc.source_key([a]) and len(calls) == 1
    assert nc.cached_source_key(parent, root, sources) == k1 and len(calls) == 1  # read back
    assert nc.cached_source_key(parent, root, sources) == k1 and len(calls) == 1  # and again
    a.write_text("N = 22  # njit\n")  # another size: seen however coarse the clock
    k2 = nc.cached_source_key(parent, root, sources)
    assert k2 == nc.source_key([a]) != k1 and len(calls) == 2
    b = root / "model" / "new.py"  # a new module: one more to start from
    b.write_text("M = 1\n")
    assert nc.cached_source_key(parent, root, sources) == nc.source_key([a, b])
    assert len(calls) == 3
    (parent / "source-key.json").write_text("{not json")
    assert nc.cached_source_key(parent, root, sources) == nc.source_key([a, b])


def test_a_node_of_ridelab_run_takes_the_directory_it_is_given():
    env = dict(os.environ, NUMBA_CACHE_DIR="/nonexistent/numba-x",
               RIDELAB_NUMBA_CACHE_KEYED="/nonexistent/numba-x")  # fmt: skip
    code = "import suspension_sim, os; print(os.environ['NUMBA_CACHE_DIR'])"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    assert out.stdout.strip() == "/nonexistent/numba-x"  # not recomputed
    env["RIDELAB_NUMBA_CACHE_KEYED"] = "/elsewhere"  # not the one it was given: recomputed
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    assert os.path.basename(out.stdout.strip()) == os.path.basename(config.CACHE_DIR)
