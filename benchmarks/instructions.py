"""Instructions a step: plan()'s core against taylorik 0.1's loop, counted by callgrind.

    python benchmarks/instructions.py          # needs valgrind and the benchmark module

Wall time on a shared machine drifts by tens of percent; an instruction count
does not. Each side runs under ``valgrind --tool=callgrind`` once with one and
once with three runs of the PUMA560 Table-1 task (astroid a = 0.15 m, Taylor,
h = 0.2, Eq. 9's start-up) at σ = 0.1 ms, 100,000 steps; the difference of the
two totals over 200,000 steps is the cost of a step, the process's start and
the path's sampling cancelling out. numpy's BLAS threads are pinned to one
(``OPENBLAS_NUM_THREADS=1``) and hashing is fixed (``PYTHONHASHSEED=0``):
without them idle threads spin into the count. ``_core.plan`` includes what it
makes after the loop (the tip and ‖e_k‖); the 0.1 loop stores its tip in the
loop.

``python benchmarks/instructions.py run plan|legacy K`` is the measured part.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

SIGMA, STEPS = 1e-4, 100_000


def run(which: str, k: int) -> None:
    """K runs of one side (what callgrind counts)."""
    import numpy as np

    import taylorik as tk
    from taylorik import _bench, _core, paths
    from taylorik.planner import make_options

    robot, q0 = tk.load_robot("puma560"), np.zeros(6)
    t = np.arange(STEPS + 1) * SIGMA
    s = paths.astroid(0.15).sample(t, orientation=False)
    p = np.ascontiguousarray(s.position + (robot.position(q0) - s.position[0]))
    v = np.ascontiguousarray(s.velocity)
    o = make_options(robot, SIGMA, 0.2, startup="euler")
    for _ in range(k):
        if which == "plan":
            _core.plan(robot._core, p, v, None, None, q0, o)
        else:
            _bench.legacy_plan(robot, p, v, q0, SIGMA, 0.2)


def count(which: str, k: int) -> int:
    """Instructions callgrind counts for the whole process of K runs."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", PYTHONHASHSEED="0")
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cg.out", sys.executable, __file__]
            + ["run", which, str(k)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        ).stderr
    return int(re.search(r"Collected : (\d+)", out).group(1))


def main() -> None:
    """Print instructions a step for both sides and their ratio."""
    if not shutil.which("valgrind"):
        sys.exit("valgrind is not installed (Debian: apt-get install valgrind)")
    per_step = {}
    for which in ("plan", "legacy"):
        per_step[which] = (count(which, 3) - count(which, 1)) / (2 * STEPS)
        print(f"{which}: {per_step[which]:.1f} instructions a step", flush=True)
    print(f"plan() core / taylorik 0.1 loop: {per_step['plan'] / per_step['legacy']:.3f}")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "run":
        run(sys.argv[2], int(sys.argv[3]))
    else:
        main()
