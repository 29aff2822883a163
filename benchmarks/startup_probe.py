"""Start-up probe of ``bench_startup.py``: installed as ``sitecustomize`` in every process.

``bench_startup.py`` copies this file as ``sitecustomize.py`` into a directory it puts first
on ``PYTHONPATH`` and sets ``RIDELAB_STARTUP_PROBE_DIR``; every Python process of the run
(``ridelab run`` and each node) then records, without any change to the nodes:

* ``site``: when the interpreter reached ``site`` (process start done);
* ``init_start``/``init_end``: ``rclpy.init`` (its imports are done by then);
* ``node_start``/``node_end``: the first ``rclpy.node.Node`` (its DDS participant);
* ``endpoints``: each publisher and subscription created, ``[topic, time]``;
* numba: seconds inside ``Dispatcher.compile`` (cache load or compilation), outermost
  calls only, of them the seconds inside an import, and the cache misses (compilations);
* beside each event, the process's CPU seconds and the wall seconds spent in imports so
  far (outermost ``import`` statements; numba's own imports while it loads a kernel are
  also summed apart); each outermost import slower than :data:`SLOW_IMPORT_S` with the
  top packages it loaded;
* sim node: ``setup``, ``wait`` (``_wait_for_graph``), ``run``, ``ack``; controller:
  ``wait`` (``_await_subscribers``); ``ridelab run``: ``plan``, ``spawn`` (the first and
  the last ``ProcessGroup.start``), ``wait`` (``wait_for``: the sim node's exit reaped),
  ``stop`` (``stop_all``), ``summary``;
* ``exit`` (``atexit``, or ``ridelab_ros.lifecycle.exit_now`` for a process that skips it).

Times are ``time.time()`` (comparable across processes and with the bag's log times). A
hook that no longer finds its target is listed under ``missing`` instead of failing the
node. The JSON is rewritten after each event (a node killed by a signal keeps what it had).
"""

from __future__ import annotations

import atexit
import json
import os
import sys
import time

_DIR = os.environ.get("RIDELAB_STARTUP_PROBE_DIR")
_EVENTS: dict[str, float] = {}
_CPU: dict[str, float] = {}
_ENDPOINTS: list[list] = []
_IMPORTS: dict[str, float] = {}
_NUMBA = {"s": 0.0, "calls": 0, "misses": 0, "in_import_s": 0.0, "imports_s": 0.0, "depth": 0}
_IMP = {"s": 0.0, "depth": 0}
#: Outermost imports slower than this are logged with the top packages they loaded, s.
SLOW_IMPORT_S = 0.02
_SLOW: list[list] = []
_MISSING: list[str] = []


def _cmdline() -> list[str]:
    with open("/proc/self/cmdline", "rb") as f:
        return [a.decode(errors="replace") for a in f.read().split(b"\0") if a]


def _name(cmd: list[str]) -> str:
    for arg in cmd:
        if arg.startswith("__node:="):
            return arg.split(":=", 1)[1]
    script = next((a for a in cmd[1:] if not a.startswith("-")), cmd[0] if cmd else "python")
    if "-c" in cmd[1:2]:
        script = "python-c"
    base = os.path.basename(script)[:40]
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in base)


def _dump() -> None:
    numba = {k: v for k, v in _NUMBA.items() if k != "depth"}
    data = {
        "pid": os.getpid(),
        "name": _NAME,
        "cmd": _CMD,
        "events": _EVENTS,
        "cpu": _CPU,
        "import_s": _IMPORTS,
        "endpoints": _ENDPOINTS,
        "slow_imports": _SLOW,
        "numba": numba,
        "missing": _MISSING,
    }
    tmp = os.path.join(_DIR, f".{_NAME}-{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        json.dump(data, f)
    os.replace(tmp, os.path.join(_DIR, f"{_NAME}-{os.getpid()}.json"))


def _event(name: str, keep_first: bool = True) -> None:
    if keep_first and name in _EVENTS:
        return
    _EVENTS[name] = time.time()
    _CPU[name] = time.process_time()
    _IMPORTS[name] = _IMP["s"]
    _dump()


def _wrap(owner, attr: str, start: str | None, end: str | None, keep_first_end: bool = True):
    func = getattr(owner, attr, None)
    if func is None:
        _MISSING.append(f"{getattr(owner, '__name__', owner)}.{attr}")
        return

    def wrapper(*args, **kwargs):
        if start:
            _event(start)
        try:
            return func(*args, **kwargs)
        finally:
            if end:
                _event(end, keep_first_end)

    wrapper.__wrapped__ = func
    setattr(owner, attr, wrapper)


def _endpoint(owner, attr: str) -> None:
    func = getattr(owner, attr, None)
    if func is None:
        _MISSING.append(f"Node.{attr}")
        return

    def wrapper(self, *args, **kwargs):
        out = func(self, *args, **kwargs)
        topic = kwargs.get("topic", args[1] if len(args) > 1 else "?")
        _ENDPOINTS.append([str(topic), time.time()])
        _dump()
        return out

    setattr(owner, attr, wrapper)


def _patch_numba(mod) -> None:
    cls = getattr(mod, "Dispatcher", None)
    func = getattr(cls, "compile", None)
    if func is None:
        _MISSING.append("numba Dispatcher.compile")
        return

    def compile(self, sig):
        misses = getattr(self, "_cache_misses", None)
        before = sum(misses.values()) if misses is not None else 0
        _NUMBA["depth"] += 1
        t0 = time.perf_counter()
        try:
            return func(self, sig)
        finally:
            _NUMBA["depth"] -= 1
            if misses is not None:
                _NUMBA["misses"] += sum(misses.values()) - before
            if _NUMBA["depth"] == 0:
                _NUMBA["s"] += time.perf_counter() - t0
                _NUMBA["calls"] += 1
                if _IMP["depth"]:
                    _NUMBA["in_import_s"] += time.perf_counter() - t0

    cls.compile = compile


#: Methods of the rig's classes the probe times: module -> (class, hooks), each hook
#: ``(method, start event, end event, keep the first end)``.
_CLASS_HOOKS = {
    "suspension_sim.nodes.sim": ("SimNode", (
        ("__init__", "setup_start", "setup_end", True),
        ("_wait_for_graph", "wait_start", "wait_end", True),
        ("run", "run_start", "run_end", True),
        ("wait_acknowledged", "ack_start", "ack_end", True),
    )),
    "controller_node.controller": ("ControllerNode", (
        ("_await_subscribers", "wait_start", "wait_end", True),
    )),
    "suspension_sim.rig.launcher": ("ProcessGroup", (
        ("start", "spawn_start", "spawn_end", False),
        ("wait_for", "wait_start", "wait_end", True),
        ("stop_all", "stop_start", "stop_end", True),
    )),
}  # fmt: skip


def _patch_class(module: str):
    def patch(mod) -> None:
        name, hooks = _CLASS_HOOKS[module]
        cls = getattr(mod, name, None)
        if cls is None:
            _MISSING.append(name)
            return
        for attr, start, end, keep_first_end in hooks:
            _wrap(cls, attr, start, end, keep_first_end)

    return patch


def _patch_node(mod) -> None:
    _wrap(mod.Node, "__init__", "node_start", "node_end")
    _endpoint(mod.Node, "create_publisher")
    _endpoint(mod.Node, "create_subscription")


_PATCHES = {
    "rclpy": lambda m: _wrap(m, "init", "init_start", "init_end"),
    "rclpy.node": _patch_node,
    "numba.core.dispatcher": _patch_numba,
    **{module: _patch_class(module) for module in _CLASS_HOOKS},
    "suspension_sim.cli.run": lambda m: _wrap(m, "build_plan", "plan_start", "plan_end"),
    # a warm-started node (ridelab_ros.warm): loaded, then waiting for its start message
    "ridelab_ros.warm": lambda m: _wrap(m, "read_start_message", "message_start", "message_end"),
    "suspension_sim.report.summary": lambda m: _wrap(
        m, "print_bag_summary", "summary_start", "summary_end"
    ),
    # a process that ends by os._exit runs no atexit handler: its "exit" is taken here
    "ridelab_ros.lifecycle": lambda m: _wrap(m, "exit_now", "exit", None),
}


def _time_imports() -> None:
    """Sum the wall time of outermost imports: the import system looks
    ``importlib._bootstrap._find_and_load`` up on every import statement."""
    import importlib._bootstrap as bootstrap

    find_and_load = bootstrap._find_and_load

    def timed(name, import_):
        if _IMP["depth"]:
            return find_and_load(name, import_)
        _IMP["depth"] = 1
        n_before = len(sys.modules)
        t_wall = time.time()
        t0 = time.perf_counter()
        try:
            return find_and_load(name, import_)
        finally:
            _IMP["depth"] = 0
            dt = time.perf_counter() - t0
            _IMP["s"] += dt
            if _NUMBA["depth"]:
                _NUMBA["imports_s"] += dt
            if dt >= SLOW_IMPORT_S:
                new = {m.split(".", 1)[0] for m in list(sys.modules)[n_before:]}
                _SLOW.append([name, t_wall, dt, sorted(new)])

    bootstrap._find_and_load = timed


class _PostImportHook:
    """A meta path finder that patches a module of :data:`_PATCHES` once it has executed."""

    def find_spec(self, name, path, target=None):
        if name not in _PATCHES:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(name, path, target)
            if spec is not None:
                break
        else:
            return None
        loader = spec.loader
        exec_module = getattr(loader, "exec_module", None)
        if exec_module is None:
            return spec

        def exec_and_patch(module):
            exec_module(module)
            try:
                _PATCHES[name](module)
            except Exception as exc:  # a probe must never break the node
                _MISSING.append(f"{name}: {exc!r}")

        loader.exec_module = exec_and_patch
        return spec


if _DIR:
    _CMD = _cmdline()
    _NAME = _name(_CMD)
    _event("site")
    _time_imports()
    sys.meta_path.insert(0, _PostImportHook())
    atexit.register(_event, "exit")
