"""What plan() costs beyond its core loop: path sampling, checks, arrays.

``plan_overhead()`` times, side by side in one run and interleaved (best of
``repeats``), on the PUMA560 Table-1 task (astroid a = 0.15 m, T = 10 s, Taylor,
h = 0.2) at σ = 1 ms:

- the core loop alone (``_core.plan`` on precomputed, anchored samples);
- ``plan_samples()`` on the same samples (Python's checks, copies, the Result);
- ``plan()`` end to end (sampling the path, anchoring, the checks, plan_samples);
- sampling the path alone (``path.sample`` on the plan's grid);

and the same for a waypoint path through the astroid (201 points, 50 ms apart).
bench.py can call it; ``python -m taylorik.bench_paths`` prints the table.
"""

from __future__ import annotations

import time

import numpy as np

from . import _core, paths
from .planner import make_options, plan, plan_samples
from .robot import load_robot

__all__ = ["plan_overhead", "main"]


def plan_overhead(sigma: float = 0.001, repeats: int = 30, progress=print) -> dict:
    """Seconds per run of each stage, for the astroid and a waypoint path through it.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    repeats : int
        Rounds of timing (the best is kept).
    progress : callable
        Called with a line of text per stage (``print`` by default).

    Returns
    -------
    dict
        Per path, the best time (s) of "core", "plan_samples", "plan" and "sampling",
        and plan()'s time as a multiple of the core loop's ("ratio", "samples_ratio");
        "steps", the steps of a run.
    """
    robot = load_robot("puma560")
    q0 = np.zeros(6)
    astroid = paths.astroid(0.15)
    knots = np.arange(0, 10 + 1e-9, 0.05)
    cases = {"astroid": astroid, "waypoints": paths.waypoints(knots, astroid.position(knots))}
    options = make_options(robot, sigma, 0.2)
    t = np.arange(int(round(10 / sigma)) + 1) * sigma
    out = {}
    for name, path in cases.items():
        s = path.sample(t, orientation=False)
        p = s.position + (robot.position(q0) - s.position[0])
        v = s.velocity
        stages = {
            "core": lambda: _core.plan(robot._core, p, v, None, None, q0, options),
            "plan_samples": lambda: plan_samples(robot, p, v, q0, sigma, 0.2),
            "plan": lambda path=path: plan(robot, path, q0, sigma=sigma, h=0.2),
            "sampling": lambda path=path: path.sample(t, orientation=False),
        }
        best = dict.fromkeys(stages, float("inf"))
        for _ in range(repeats):  # interleaved: a slow spell of the machine hits all
            for stage, f in stages.items():
                start = time.perf_counter()
                f()
                best[stage] = min(best[stage], time.perf_counter() - start)
        best["ratio"] = best["plan"] / best["core"]
        best["samples_ratio"] = best["plan_samples"] / best["core"]
        out[name] = best
        progress(
            f"[plan overhead] {name}: core {best['core'] * 1e3:.3f} ms, plan_samples "
            f"{best['plan_samples'] * 1e3:.3f} ms ({best['samples_ratio']:.2f}x), plan "
            f"{best['plan'] * 1e3:.3f} ms ({best['ratio']:.2f}x), sampling alone "
            f"{best['sampling'] * 1e3:.3f} ms"
        )
    out["steps"] = t.size - 1
    return out


def main() -> None:
    """Print :func:`plan_overhead`'s table (ms) as Markdown."""
    r = plan_overhead(progress=lambda _: None)
    print(f"PUMA560 Table-1 task, sigma = 1 ms, {r['steps']} steps, best of 30 (ms):")
    print("| path | core loop | plan_samples | plan() | plan()/core | sampling |")
    print("|---|---|---|---|---|---|")
    for name in ("astroid", "waypoints"):
        b = r[name]
        print(
            f"| {name} | {b['core'] * 1e3:.3f} | {b['plan_samples'] * 1e3:.3f} | "
            f"{b['plan'] * 1e3:.3f} | {b['ratio']:.2f}x | {b['sampling'] * 1e3:.3f} |"
        )


if __name__ == "__main__":
    main()
