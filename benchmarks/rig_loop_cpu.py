"""CPU time of each rig node per lockstep step, start-up excluded (issue 5).

Runs ``ridelab run`` in lockstep for 1 s and for 11 s of simulated time (verros2005, ISO
8608 C, sky-hook on-off, 20 m/s), samples every node's CPU time from ``/proc`` (as
``bench_rig.py`` does) and prints the difference over the 10 000 extra steps: the CPU each
node spends in the loop, and the rest of the short run's CPU (start-up and shutdown: the
1 s run less its 1000 steps at the loop's cost). Also prints lockstep steps/s of each run
from the recorder's receive times. Extra arguments go to ``ridelab run`` (e.g.
``--params clock10.yaml``).

Run: ``tools/run python benchmarks/rig_loop_cpu.py [ridelab run arguments ...]``. Numbers
depend on the machine's load; nothing is asserted.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_rig import NodeCpu, loadavg  # noqa: E402


def main(extra: list[str]) -> int:
    from mcap.reader import make_reader

    cpu: dict[int, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for duration in (1, 11):
            out = Path(tmp) / f"run{duration}"
            log_dir = Path(tmp) / f"run{duration}.logs"
            log_dir.mkdir()
            with NodeCpu(log_dir) as node_cpu:
                r = subprocess.run(
                    [
                        sys.executable, "-m", "suspension_sim.cli", "run", "--vehicle",
                        "verros2005", "--road", "iso8608:C", "--controller", "skyhook-onoff",
                        "--speed", "20", "--duration", str(duration), "--mode", "lockstep",
                        "--out", str(out), "--domain-id", "152", "--quiet", *extra,
                    ],
                    capture_output=True, text=True, timeout=600,
                )  # fmt: skip
            if r.returncode != 0:
                raise SystemExit(f"ridelab run failed:\n{r.stderr}")
            cpu[duration] = dict(node_cpu.cpu)
            bag = next(out.glob("*.mcap"), out) if out.is_dir() else out
            with open(bag, "rb") as f:
                t = [m.log_time for _, _, m in make_reader(f).iter_messages(["/vehicle/state"])]
            rate = (len(t) - 1) / ((t[-1] - t[0]) * 1e-9)
            print(f"{duration:2d} s run: {rate:.0f} steps/s [load {loadavg()}]")
            shutil.rmtree(log_dir)
    for name in sorted(cpu[11]):
        loop_s = (cpu[11][name] - cpu[1].get(name, 0.0)) / 10_000
        start_s = cpu[1].get(name, 0.0) - 1000 * loop_s
        print(
            f"{name}: {loop_s * 1e6:.0f} us of CPU per step in the loop, "
            f"{start_s:.2f} s of start-up and shutdown"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
