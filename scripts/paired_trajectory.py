"""One 1000-period trajectory, numba's against ridechaos's, timed in pairs one right after the
other, so that each ratio is taken within about a second: on a shared machine whose speed
drifts from minute to minute, the median of the pairs' ratios is steadier than a ratio of
figures taken minutes apart. Run by scripts/bench.sh with the yardsticks' Python.

Usage: python paired_trajectory.py PEER RIDECHAOS LANES_SPEED OUT_DIR PAIRS
  PEER: the yardsticks' folder (its numba/ is imported, not copied); RIDECHAOS: the binary;
  LANES_SPEED: the `lanes_speed` example (its `trajectory` mode); OUT_DIR: scratch folder.
Each member of a pair is the best of 3 runs: numba's `integrate_fast` in this process (after
compilation), the `simulate` command as bench.sh runs it, and the library's trajectory in
one process (what `lanes_speed trajectory` prints for the tabulated road).
"""
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

peer, ridechaos, lanes_speed, out, pairs = sys.argv[1:6]
sys.path.insert(0, os.path.join(peer, "numba"))
import numpy as np  # noqa: E402
import vehicle  # noqa: E402
import fast  # noqa: E402

params = fast.extend(vehicle.make_params(11, P1=9.0, P2=35.0))
fast.integrate_fast(np.zeros(vehicle.NX), params, 1, 200)  # compiles (or loads the cache)
folder = os.path.join(out, "paired-trajectory")
command = [ridechaos, "simulate", "--transient", "0", "--periods", "1000",
           "--samples-per-period", "1", "--no-figure", "--out", folder, "--json"]


def best_of_3(run):
    """The least of three runs of `run`, which returns the time it measured (s)."""
    return min(run() for _ in range(3))


def timed(work):
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def numba_trajectory():
    return timed(lambda: fast.integrate_fast(np.zeros(vehicle.NX), params, 1000, 200))


def command_trajectory():
    # The previous run's folder goes before the clock starts, as in bench.sh's `best`
    # (removing its files took 0.5-0.6 ms, 1.5 % of the command).
    shutil.rmtree(folder, ignore_errors=True)
    return timed(lambda: subprocess.run(command, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, check=True))


def library_trajectory():
    text = subprocess.run([lanes_speed, "trajectory"], capture_output=True, text=True,
                          check=True).stdout
    return float(re.search(r"table true: ([0-9.]+) s", text).group(1))


rows = []
for _ in range(int(pairs)):
    numba = best_of_3(numba_trajectory)
    cmd = best_of_3(command_trajectory)
    library = library_trajectory()
    rows.append((numba, cmd, library))
    print(f"pair: numba {numba:.4f} s, command {cmd:.4f} s ({numba / cmd:.2f}x), "
          f"library {library:.4f} s ({numba / library:.2f}x)")
for name, k in [("command", 1), ("library", 2)]:
    ratios = sorted(r[0] / r[k] for r in rows)
    print(f"{name}: median ratio {statistics.median(ratios):.2f} x numba over {len(rows)} pairs "
          f"(lowest {ratios[0]:.2f}, highest {ratios[-1]:.2f})")
