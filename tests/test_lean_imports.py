"""What the rig's start-up leaves out gives the same results: numba without coverage and its
BLAS probe (ridelab_ros.lean_imports), libyaml for ridelab's own YAML (suspension_sim.yaml_text)
and the platform string without ``uname -p`` (suspension_sim.bag.writer.platform_name)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import yaml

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
    if processor and platform.system() == "Linux":  # the field platform_name leaves out
        expected = expected.replace(f"-{processor}-", "-", 1)
    assert platform_name() == expected


LOG_CALLER = """
import inspect, sys
from ridelab_ros.lean_imports import log_callers_without_source
log_callers_without_source()
from rclpy.impl import rcutils_logger
def where():
    return rcutils_logger.CallerId()  # line 7
caller = where()
frame = inspect.getframeinfo(inspect.currentframe(), context=0)
print(caller.function_name, caller.line_number, caller.file_path == frame.filename,
      rcutils_logger.inspect.getframeinfo(inspect.currentframe()).code_context)
"""


def test_rclpy_log_callers_are_found_without_reading_source(tmp_path):
    script = tmp_path / "log_caller.py"
    script.write_text(LOG_CALLER)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["where", "7", "True", "None"]
