"""What the rig's start-up leaves out gives the same results: numba without coverage and its
BLAS probe (ridelab_ros.lean_imports), libyaml for ridelab's own YAML (suspension_sim.yaml_text)
and the platform string without ``uname -p`` (suspension_sim.bag.writer.platform_name)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest
import yaml
from ridelab_ros.early_exit import NUMBA_NODES

NUMBA_IMPORT = """
import json, sys
from ridelab_ros.lean_imports import import_numba
import_numba()
import numba
import numpy as np
from numba.np import linalg

@numba.njit(cache=False)
def dot(a, b):
    return a @ b

left = {m: m in sys.modules for m in ("coverage", "cffi", "scipy.linalg")}
a = np.arange(4.0).reshape(2, 2)
product = dot(a, a).tolist()  # numba's BLAS call imports scipy's cython_blas itself
import coverage  # a later import works
print(json.dumps({**left, "product": product, "blas": linalg.ensure_blas() is None,
                  "coverage_after": hasattr(coverage, "Coverage")}))
"""


def test_numba_for_a_node_leaves_out_coverage_and_the_blas_probe_and_still_calls_blas():
    env = {k: v for k, v in os.environ.items() if not k.startswith("COVERAGE_")}
    r = subprocess.run(
        [sys.executable, "-c", NUMBA_IMPORT], env=env, capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.splitlines()[-1])
    assert out == {
        "coverage": False, "cffi": False, "scipy.linalg": False,
        "product": [[2.0, 3.0], [6.0, 11.0]], "blas": True, "coverage_after": True,
    }  # fmt: skip


ROSIDL_RUNTIME = """
import json, sys
from ridelab_ros.lean_imports import import_rosidl_runtime
import_rosidl_runtime()
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64
left = [m for m in ("rosidl_generator_py.generate_py_impl", "lark", "em") if m in sys.modules]
value = deserialize_message(serialize_message(Float64(data=2.5)), Float64).data
from rosidl_generator_py import generate_py_impl  # a later import works
generator = hasattr(generate_py_impl, "generate_py")
print(json.dumps({"left": left, "value": value, "generator": generator}))
"""


def test_message_type_support_without_the_python_code_generator():
    r = subprocess.run(
        [sys.executable, "-c", ROSIDL_RUNTIME], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[-1]) == {"left": [], "value": 2.5, "generator": True}


def test_numba_import_keeps_a_running_coverage():
    """A process measured by coverage has it imported before numba: numba still sees it."""
    code = (
        "import sys, coverage\nfrom ridelab_ros.lean_imports import import_numba\n"
        "import_numba()\nfrom numba.misc import coverage_support\n"
        "print(coverage_support.coverage_available)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split()[-1] == "True"


def test_yaml_text_reads_and_writes_as_pyyaml():
    from suspension_sim import yaml_text

    data = {
        "rosbag2_bagfile_information": {
            "version": 9, "storage_identifier": "mcap", "duration": {"nanoseconds": 1000000000},
            "topics_with_message_count": [
                {"topic_metadata": {"name": "/vehicle/state", "offered_qos_profiles": ""},
                 "message_count": 1001},
            ],
            "relative_file_paths": ["run_0.mcap"], "note": "a: b # c", "empty": None,
            "floats": [0.1, 1e-300, -2.5], "flag": True,
        },
        "node": {"ros__parameters": {"gains": [1.0, 2.0], "name": "x"}},
    }  # fmt: skip
    block = yaml_text.dump(data)
    assert block == yaml.safe_dump(data, sort_keys=False, default_flow_style=False)
    assert yaml_text.dump(data, block=False) == yaml.safe_dump(data, sort_keys=False)
    assert yaml_text.load(block) == yaml.safe_load(block) == data


def test_platform_name_is_platform_platform_without_the_processor():
    from suspension_sim.bag.writer import platform_name

    expected = platform.platform()
    processor = platform.processor()
    if processor and processor != platform.machine() and platform.system() == "Linux":
        expected = expected.replace(f"-{processor}-", "-", 1)  # the field left out
    assert platform_name() == expected


LOG_CALLER = """
import inspect, json, sys
from ridelab_ros.lean_imports import log_callers_without_source
log_callers_without_source()
from rclpy.impl import rcutils_logger
def where():
    full = inspect.getframeinfo(inspect.currentframe())  # with the source lines
    return rcutils_logger.CallerId(), full
caller, full = where()
print(json.dumps({
    "caller": [caller.file_path, caller.line_number, caller.function_name],
    "full": [full.filename, full.lineno + 1, full.function],
    "source_read_by_rclpy": rcutils_logger.inspect.getframeinfo(inspect.currentframe())[3],
    "source_read_here": full.code_context is not None,
}))
"""


def test_rclpy_log_callers_are_found_without_reading_source(tmp_path):
    """rclpy's CallerId names the same file, line and function as ``inspect.getframeinfo``
    with its source lines (one line apart: the call below it)."""
    script = tmp_path / "log_caller.py"
    script.write_text(LOG_CALLER)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["caller"] == out["full"] and out["caller"][1:] == [8, "where"]
    assert out["source_read_by_rclpy"] is None and out["source_read_here"]


NODE_MAIN = """
import importlib, json, sys, types
from ridelab_ros import early_exit
key = (sys.argv[1], sys.argv[2])
node_module = early_exit.NODES[key]
def main():
    importlib.import_module(node_module).preload()  # imports and numba's cached kernels
    left = ("coverage", "cffi", "scipy.linalg", "lark", "rosidl_generator_py.generate_py_impl")
    print(json.dumps({m: m in sys.modules for m in left}))
    return 0
probe = types.ModuleType("lean_probe")
probe.main = main
sys.modules["lean_probe"] = probe
early_exit.NODES[key] = "lean_probe"  # node_main imports and runs it as the node's module
early_exit.node_main(*key)
"""


@pytest.mark.parametrize("node", sorted(NUMBA_NODES), ids=lambda n: n[1])
def test_a_numba_nodes_entry_leaves_out_what_it_does_not_use(node):
    env = {k: v for k, v in os.environ.items() if not k.startswith("COVERAGE_")}
    r = subprocess.run(
        [sys.executable, "-c", NODE_MAIN, *node], env=env, capture_output=True, text=True,
        timeout=900,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert not any(json.loads(r.stdout.splitlines()[-1]).values()), r.stdout
