"""``taylorik bench``: speed and accuracy-against-cost, measured side by side in one run.

Speed: the PUMA560 position task (astroid a = 0.15 m, Taylor, h = 0.2) with
the one-pass backend, the KDL backend, a hand-written fixed-size C++ loop for
that one arm (benchmarks/handwritten_puma.hpp) and a plain numpy
implementation of the same recurrence (below). Accuracy against cost: every
built-in formula (taylorik.formulas) at several σ, the tolerance mode, SciPy's
solve_ivp (BDF, LSODA, Radau, DOP853) on the continuous scheme (Eq. 4), and
Newton position IK at every sample (KDL's ChainIkSolverPos_NR, warm started),
with CPU time and kinematics evaluations.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core, formulas
from .errors import TaylorIKError
from .paper import experiments

try:
    from . import _bench
except ImportError:  # wheels are built without the yardsticks (TAYLORIK_BUILD_BENCH_MODULE)
    _bench = None
from .planner import Stepper, make_options, plan

__all__ = ["speed", "accuracy", "sweep_scaling", "main"]

# PUMA560 standard DH (docs/experiments.md), for the numpy implementation.
DH_A = np.array([0, 0.4318, 0.0203, 0, 0, 0])
DH_D = np.array([0, 0, 0.15005, 0.4318, 0, 0])
DH_ALPHA = np.array([np.pi / 2, 0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0])


def numpy_puma560_kinematics(q):
    """Tip position and 3×6 position Jacobian of the PUMA560 in numpy.

    Parameters
    ----------
    q : numpy.ndarray, shape (6,)
        Joint angles (rad).

    Returns
    -------
    p : numpy.ndarray, shape (3,)
        Tip position (m).
    J : numpy.ndarray, shape (3, 6)
        Position Jacobian (m/rad).
    """
    R, o = np.eye(3), np.zeros(3)
    z, origins = [], []
    for i in range(6):
        z.append(R[:, 2].copy())
        origins.append(o.copy())
        ct, st = np.cos(q[i]), np.sin(q[i])
        ca, sa = np.cos(DH_ALPHA[i]), np.sin(DH_ALPHA[i])
        A = np.array([[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0, sa, ca]])
        o = o + R @ np.array([DH_A[i] * ct, DH_A[i] * st, DH_D[i]])
        R = R @ A
    J = np.column_stack([np.cross(z[i], o - origins[i]) for i in range(6)])
    return o, J


def numpy_taylor_plan(desired, velocity, q0, sigma, h):
    """Eqs. 9 and 8 stepped in plain numpy (the usual way to prototype it).

    Parameters
    ----------
    desired : numpy.ndarray, shape (N+1, 3)
        Desired positions p_k (m), anchored.
    velocity : numpy.ndarray, shape (N+1, 3)
        Desired velocities ṗ_k (m/s).
    q0 : numpy.ndarray, shape (6,)
        Initial joint angles (rad).
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.

    Returns
    -------
    q : numpy.ndarray, shape (N+1, 6)
        Joint angles (rad).
    err : numpy.ndarray, shape (N+1, 3)
        Tracking errors e_k (m).
    """
    c = np.array([5 / 24, 1 / 2, 1 / 4, 1 / 6, -1 / 8])
    q = np.empty((len(desired), 6))
    err = np.empty((len(desired), 3))
    q[0] = q0
    for k in range(len(desired)):
        p, J = numpy_puma560_kinematics(q[k])
        err[k] = p - desired[k]
        if k == len(desired) - 1:
            break
        if k < 4:
            q[k + 1] = q[k] + J.T @ np.linalg.solve(J @ J.T, sigma * velocity[k] - h * err[k])
        else:
            q[k + 1] = c @ q[k - 4 : k + 1][::-1] + J.T @ np.linalg.solve(
                J @ J.T, 2 * sigma * velocity[k] - h * err[k]
            )
    return q, err


def _best(fn, repeats: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


@dataclass
class SpeedRow:
    """One implementation's time on the speed task.

    Attributes
    ----------
    name : str
        The implementation.
    steps : int
        Steps of the run.
    seconds : float
        Best wall time of a run (s).
    """

    name: str
    steps: int
    seconds: float

    @property
    def ns_per_step(self) -> float:
        """Nanoseconds per step."""
        return 1e9 * self.seconds / self.steps

    @property
    def steps_per_second(self) -> float:
        """Steps per second."""
        return self.steps / self.seconds


def speed(sigma: float = 1e-4, numpy_sigma: float = 0.01, repeats: int = 5, progress=print) -> dict:
    """Time the implementations on the PUMA560 task; best of ``repeats``, interleaved.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s) of the C++ runs.
    numpy_sigma : float
        Sampling time σ (s) of the (slow) numpy run.
    repeats : int
        Rounds of timing.
    progress : callable
        Called with a line of text per stage (``print`` by default).

    Returns
    -------
    dict
        ``rows`` (SpeedRow), ``agreement``
        (largest joint differences between implementations, rad) and ``python_step``
        (see :func:`python_step`).
    """
    setup = experiments.puma560(sigma=sigma, h=0.2)
    ref = setup.run()
    P, V, q0 = ref.desired, ref.velocity, setup.q0
    steps = len(P) - 1
    # Eq. 9's start-up, as the set-up and taylorik 0.1's loop have it: the outputs agree bit for bit
    options = {
        b: make_options(setup.robot, sigma, 0.2, backend=b, startup="euler") for b in ("onepass", "kdl")
    }

    def core(backend, interruptible=False):
        return _core.plan(
            setup.robot._core, P, V, None, None, q0, options[backend], interruptible=interruptible
        )

    runs = {
        "one-pass backend": lambda: core("onepass"),
        "KDL backend": lambda: core("kdl"),
        "hand-written C++ loop": lambda: _bench.handwritten_puma560_plan(P, V, q0, sigma, 0.2),
        "taylorik 0.1 loop": lambda: _bench.legacy_plan(setup.robot, P, V, q0, sigma, 0.2),
        "C++ Stepper loop": lambda: _bench.stepper_loop(setup.robot, P, V, q0, options["onepass"]),
        "polled for Ctrl-C": lambda: core("onepass", interruptible=True),
    }
    best = {name: float("inf") for name in runs}
    outputs = {}
    for _ in range(repeats):  # interleaved, so that load on the machine hits all alike
        for name, fn in runs.items():
            t, outputs[name] = _best(fn, 1)
            best[name] = min(best[name], t)
    progress(f"[bench] C++ loops timed ({repeats} rounds of {steps} steps)")
    np_setup = setup.replace(sigma=numpy_sigma).run()
    np_steps = len(np_setup.desired) - 1
    t_np, (q_np, _) = _best(
        lambda: numpy_taylor_plan(np_setup.desired, np_setup.velocity, q0, numpy_sigma, 0.2), 1
    )
    progress(f"[bench] numpy loop timed ({np_steps} steps)")
    rows = [SpeedRow(name, steps, best[name]) for name in runs]
    rows.append(SpeedRow("numpy implementation", np_steps, t_np))

    agree = {
        "one-pass vs KDL backend, max |dq|": float(
            np.abs(outputs["one-pass backend"]["q"] - outputs["KDL backend"]["q"]).max()
        ),
        "one-pass vs hand-written, max |dq|": float(
            np.abs(outputs["one-pass backend"]["q"] - outputs["hand-written C++ loop"][0]).max()
        ),
        "one-pass vs numpy (sigma = %g), max |dq|" % numpy_sigma: float(np.abs(np_setup.q - q_np).max()),
        "one-pass vs taylorik 0.1 loop, max |dq|": float(
            np.abs(outputs["one-pass backend"]["q"] - outputs["taylorik 0.1 loop"][0]).max()
        ),
        "plan() vs C++ Stepper loop, max |dq| (bit for bit: 0)": float(
            np.abs(outputs["one-pass backend"]["q"] - outputs["C++ Stepper loop"]).max()
        ),
    }
    return {
        "rows": rows,
        "agreement": agree,
        "python_step": python_step(setup, P, V, repeats),
    }


def against_legacy(sigmas=(0.01, 0.001, 1e-4), repeats: int = 5) -> dict[float, tuple[float, float, float]]:
    """Time plan()'s core against taylorik 0.1's loop on the PUMA560 Table-1 task.

    ``repeats`` rounds (more for short runs), each timing the two back to back: the best
    of the rounds for each (noise only adds time), and the median of the rounds' ratios
    (a pair timed together sees the same speed of a shared machine). plan()'s results hold q̇
    and ‖e_k‖ besides q, the tip and the error (152 B a step, against 0.1's 96 B); plan()
    from Python reuses the memory of freed results (its benefit depends on the pattern:
    benchmarks/page_faults.py).

    Parameters
    ----------
    sigmas : tuple of float
        Sampling times σ (s).
    repeats : int
        Rounds of timing per σ.

    Returns
    -------
    dict of float to (float, float, float)
        {σ: (median ratio plan() / 0.1 loop, best plan() ns/step, best 0.1 loop ns/step)}.
    """
    out = {}
    for sigma in sigmas:
        setup = experiments.puma560(sigma=sigma, h=0.2)
        ref = setup.run()
        P, V, q0 = ref.desired, ref.velocity, setup.q0
        o = make_options(setup.robot, sigma, 0.2, startup="euler")
        runs = (
            lambda: _core.plan(setup.robot._core, P, V, None, None, q0, o),
            lambda: _bench.legacy_plan(setup.robot, P, V, q0, sigma, 0.2),
        )
        times = []
        rounds = repeats * (20 if sigma >= 0.01 else 5 if sigma >= 0.001 else 1)  # short runs: more
        for _ in range(rounds):
            times.append([_best(fn, 1)[0] for fn in runs])
        t = np.array(times)
        steps = len(P) - 1
        out[sigma] = (
            float(np.median(t[:, 0] / t[:, 1])),
            1e9 * t[:, 0].min() / steps,
            1e9 * t[:, 1].min() / steps,
        )
    return out


def objective_cost(repeats: int = 3, sigma: float = 0.005) -> dict[str, float]:
    """Time Eq. 3's objectives per step: none, RepetitiveMotion in C++, the same u from Python.

    The Panda on a 0.1 m circle (rk4 start-up), best of ``repeats``. A Custom objective
    calls its Python function every step with the GIL held (a numpy array in and out).

    Parameters
    ----------
    repeats : int
        Rounds of timing.
    sigma : float
        Sampling time σ (s).

    Returns
    -------
    dict of str to float
        µs per step of plan() end to end, by objective.
    """
    from . import paths
    from .objectives import Custom, RepetitiveMotion
    from .planner import plan
    from .robot import load_robot

    panda = load_robot("panda")
    q0 = experiments.PANDA_Q0.copy()
    circle = paths.circle(0.1)
    steps = int(round(circle.duration / sigma))
    cases = {
        "u = 0": (),
        "RepetitiveMotion (C++)": (RepetitiveMotion(gain=5.0),),
        "Custom (Python), the same u": (Custom(lambda q, t: -5.0 * (q - q0)),),
    }
    out = {}
    for name, objs in cases.items():
        t, _ = _best(
            lambda: plan(panda, circle, q0, sigma=sigma, h=0.2, startup="rk4", objectives=objs), repeats
        )
        out[name] = 1e6 * t / steps
    return out


def python_step(setup, P, V, repeats: int = 5, steps: int = 20_000) -> dict:
    """Microseconds per ``Stepper.step`` call from Python on the PUMA560 task.

    Numpy rows as inputs, ``out=`` reusing one array, and a fresh array per call.

    Parameters
    ----------
    setup : taylorik.paper.experiments.Setup
        The task.
    P, V : numpy.ndarray, shape (N+1, 3)
        Desired positions (m) and velocities (m/s).
    repeats : int
        Rounds of timing.
    steps : int
        Steps timed per round.

    Returns
    -------
    dict
        µs per call for "out=" and "new array".
    """
    n = min(steps, len(P) - 1)
    rows_p, rows_v = list(P[:n]), list(V[:n])  # row views made before timing
    out = np.empty(6)
    best = {"out=": float("inf"), "new array": float("inf")}
    for _ in range(repeats):
        for mode in best:
            st = Stepper(setup.robot, setup.q0, setup.sigma, 0.2, startup="euler")  # no next sample
            step = st.step
            t0 = time.perf_counter()
            if mode == "out=":
                for p, v in zip(rows_p, rows_v):
                    step(p, v, out=out)
            else:
                for p, v in zip(rows_p, rows_v):
                    step(p, v)
            best[mode] = min(best[mode], (time.perf_counter() - t0) / n * 1e6)
    return best


def sweep_scaling(repeats: int = 3, cases: int = 16) -> dict:
    """Wall time of a sweep of PUMA560 Table 1-like runs on 1 and 2 worker threads.

    Parameters
    ----------
    repeats : int
        Rounds of timing.
    cases : int
        Runs in the sweep.

    Returns
    -------
    dict
        ``cases``, ``steps``, ``seconds`` {workers: s} and ``speedup``.
    """
    from .sweeps import Case, sweep

    base = experiments.puma560(sigma=0.001, h=0.2)
    batch = [
        Case(base.robot, base.path, base.q0, "taylor", 0.001, 0.1 + 0.2 * i / cases) for i in range(cases)
    ]
    times = {1: float("inf"), 2: float("inf")}
    for _ in range(repeats):
        for w in (1, 2):
            t, _ = _best(lambda: sweep(batch, workers=w, summary=True, progress=False), 1)
            times[w] = min(times[w], t)
    return {"cases": cases, "steps": 10_000, "seconds": times, "speedup": times[1] / times[2]}


def _continuous_rhs(robot, path, q0, mu):
    """q̇ = J⁺(q)(ṗ − μ(f(q) − p)), Eq. 4, with the anchored path."""
    offset = robot.position(q0) - path.shape(np.zeros(1))[0]

    def rhs(t, q):
        p = path.position(np.array([t]))[0] + offset
        v = path.velocity(np.array([t]))[0]
        J = robot.jacobian(q)[:3]
        e = robot.position(q) - p
        return J.T @ np.linalg.solve(J @ J.T, v - mu * e)

    return rhs, offset


def accuracy(progress=print, quick: bool = False) -> list[dict]:
    """Maximum error and CPU time of each method on the PUMA560 task, sampled every 1 ms.

    Parameters
    ----------
    progress : callable
        Called with a line of text per stage (``print`` by default).
    quick : bool
        Fewer σ and tolerances.

    Returns
    -------
    list of dict
        Per method and setting: ``method``, ``setting``, ``max_error`` (m), ``cpu`` (s)
        and ``evaluations`` (kinematics evaluations) or ``failures``.
    """
    from scipy.integrate import solve_ivp

    base = experiments.puma560(h=0.2)
    robot, path, q0 = base.robot, base.path, base.q0
    rows = []
    sigmas = (0.01, 0.001) if quick else (0.01, 0.001, 1e-4)
    from .tolerance import _cost

    labels = {"euler": "euler (Eq. 6)", "taylor": "taylor (Eq. 8)"}
    for scheme in formulas.names():
        f = formulas.get(scheme)
        for sigma in sigmas:
            c0 = time.process_time()
            # plan()'s default start-up (the paper's set-up pins Eq. 9; not here)
            res = plan(robot, path, q0, sigma=sigma, h=0.2, scheme=f)
            rows.append(
                dict(
                    method=labels.get(scheme, f"{scheme} (order {f.order})"),
                    setting=f"sigma = {sigma:g} s, h = 0.2",
                    max_error=res.max_error,
                    cpu=time.process_time() - c0,
                    evaluations=_cost(f, len(res.t) - 1),
                )
            )
            progress(f"[accuracy] {rows[-1]['method']} {rows[-1]['setting']}: {res.max_error:.3e} m")
    for tol in (1e-8,) if quick else (1e-8, 1e-12, 1e-14):
        c0 = time.process_time()
        res = plan(robot, path, q0, tol=tol)
        rows.append(
            dict(
                method="tolerance mode plan(tol=)",
                setting=f"tol = {tol:g}: {res.scheme}, sigma = {res.sigma:.3g}",
                max_error=res.max_error,
                cpu=time.process_time() - c0,
                evaluations=sum(r.cost for r in res.tolerance_runs),
            )
        )
        progress(f"[accuracy] {rows[-1]['method']} {rows[-1]['setting']}: {res.max_error:.3e} m")
    # Eq. 4 integrated with an adaptive stiff / switching solver; μ = h/σ at the
    # paper's σ = 0.01 s, h = 0.2: 20 1/s. Error on a 1 ms grid.
    t_eval = np.arange(0, 10.0 + 1e-12, 1e-3)
    rhs, offset = _continuous_rhs(robot, path, q0, mu=20.0)
    desired = path.position(t_eval) + offset
    tolerances = (1e-4, 1e-7) if quick else (1e-4, 1e-6, 1e-8, 1e-10)
    for method in ("BDF", "LSODA", "Radau", "DOP853"):
        for rtol in tolerances:
            c0 = time.process_time()
            sol = solve_ivp(rhs, (0, 10.0), q0, method=method, t_eval=t_eval, rtol=rtol, atol=rtol * 1e-3)
            cpu = time.process_time() - c0
            if sol.status == 0:
                tips = np.array([robot.position(q) for q in sol.y.T])
                err = float(np.linalg.norm(tips - desired, axis=1).max())
            else:
                err = float("nan")
            rows.append(
                dict(
                    method=f"solve_ivp {method} (Eq. 4)",
                    setting=f"rtol = {rtol:g}, atol = {rtol * 1e-3:g}",
                    max_error=err,
                    cpu=cpu,
                    evaluations=int(sol.nfev),
                )
            )
            progress(f"[accuracy] {rows[-1]['method']} {rows[-1]['setting']}: {err:.3e} m, {cpu:.2f} s")
    # Newton position IK at every 1 ms sample
    c0 = time.process_time()
    q, status = _bench.newton_ik(robot, np.ascontiguousarray(desired), q0, 1e-12, 100)
    cpu = time.process_time() - c0
    tips = np.array([robot.position(qk) for qk in q])
    rows.append(
        dict(
            method="Newton IK per sample (KDL NR)",
            setting="sigma = 0.001 s, eps = 1e-12",
            max_error=float(np.linalg.norm(tips - desired, axis=1).max()),
            cpu=cpu,
            failures=int(np.count_nonzero(status < 0)),
        )
    )
    progress(f"[accuracy] Newton IK: {rows[-1]['max_error']:.3e} m, {cpu:.2f} s")
    return rows


def tolerance_against_grid(progress=print, quick: bool = False) -> list[dict]:
    """The tolerance mode's chosen run against the cheapest point of a grid search.

    The grid is tolerance.grid_costs; costs in kinematics evaluations.

    Parameters
    ----------
    progress : callable
        Called with a line of text per stage (``print`` by default).
    quick : bool
        One arm and fewer tolerances.

    Returns
    -------
    list of dict
        Per arm and tol (m): the chosen ``scheme``, ``sigma`` (s), ``max_error`` (m),
        ``cost``, ``runs``, ``total`` and the ``grid``'s best point.
    """
    from .tolerance import grid_costs

    arms = (
        {"puma560": experiments.puma560}
        if quick
        else {
            "puma560": experiments.puma560,
            "ur5": experiments.ur5,
            "planar5": experiments.five_link,
        }
    )
    rows = []
    for arm, make in arms.items():
        s = make()
        points = grid_costs(plan, s.robot, s.path, s.q0)
        for tol in (1e-6, 1e-10, 1e-14) if quick else (1e-6, 1e-8, 1e-10, 1e-12, 1e-14):
            res = plan(s.robot, s.path, s.q0, tol=tol)
            key = (res.scheme, res.sigma)
            chosen = next(r for r in reversed(res.tolerance_runs) if (r.scheme, r.sigma) == key)
            best = min((p for p in points if p[3] <= tol), key=lambda p: p[2])
            rows.append(
                dict(
                    arm=arm,
                    tol=tol,
                    scheme=res.scheme,
                    sigma=res.sigma,
                    max_error=res.max_error,
                    cost=chosen.cost,
                    runs=len(res.tolerance_runs),
                    total=sum(r.cost for r in res.tolerance_runs),
                    grid=best,
                )
            )
            r = rows[-1]
            progress(
                f"{arm:<8} tol {tol:.0e}: {r['scheme']:<8} sigma {r['sigma']:.3e} s, "
                f"error {r['max_error']:.2e} m, "
                f"cost {r['cost']} ({r['runs']} runs, {r['total']} in all); grid best {best[2]} "
                f"({best[0]}, sigma {best[1]:.3g} s): ratio {r['cost'] / best[2]:.2f}"
            )
    return rows


def main(out: str | Path = "bench", quick: bool = False, progress=print) -> dict:
    """Run every benchmark, print the tables and write ``accuracy_vs_cost.png`` into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder.
    quick : bool
        Shorter runs (for tests).
    progress : callable
        Called with a line of text per stage (``print`` by default).

    Returns
    -------
    dict
        The numbers: ``speed``, ``sweep``, ``overhead``, ``accuracy``, ``tolerance``.
    """
    if _bench is None:
        raise TaylorIKError(
            "taylorik bench needs the yardsticks module taylorik._bench: build with "
            "pip install --config-settings=cmake.define.TAYLORIK_BUILD_BENCH_MODULE=ON . "
            "(scripts/setup.sh does)"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sp = speed(repeats=3 if quick else 5, sigma=1e-3 if quick else 1e-4, progress=progress)
    rows = sp["rows"]
    by = {r.name: r for r in rows}
    lines = [
        "",
        "Speed: PUMA560 position task, Taylor (Eq. 8), h = 0.2, one core, best of the rounds",
        f"{'implementation':<26} {'steps':>8} {'steps/s':>12} {'ns/step':>10}",
    ]
    for r in rows:
        lines.append(f"{r.name:<26} {r.steps:>8} {r.steps_per_second:>12.4g} {r.ns_per_step:>10.1f}")
    one = by["one-pass backend"]
    lines += [
        "",
        f"plan() / taylorik 0.1's loop time per step: "
        f"{one.ns_per_step / by['taylorik 0.1 loop'].ns_per_step:.3f}",
        f"C++ Stepper::step loop / plan() time per step: "
        f"{by['C++ Stepper loop'].ns_per_step / one.ns_per_step:.3f}",
        f"Ctrl-C polling (every 4096 steps) / unpolled: "
        f"{by['polled for Ctrl-C'].ns_per_step / one.ns_per_step:.3f}",
        "Python Stepper.step, PUMA560: "
        + ", ".join(f"{v:.2f} us/call ({k})" for k, v in sp["python_step"].items()),
        "one-pass / hand-written time per step: "
        f"{one.ns_per_step / by['hand-written C++ loop'].ns_per_step:.2f}",
        f"KDL backend / one-pass:                {by['KDL backend'].ns_per_step / one.ns_per_step:.2f}",
        "numpy / one-pass:                      "
        f"{by['numpy implementation'].ns_per_step / one.ns_per_step:.0f}",
    ]
    for sigma, (ratio, a, b) in against_legacy(repeats=3 if quick else 10).items():
        lines.append(
            f"plan() / taylorik 0.1's loop, Table-1 task at sigma = {sigma:g} s ({round(10 / sigma)} steps): "
            f"{a / b:.3f} best of the rounds ({a:.1f} vs {b:.1f} ns/step), {ratio:.3f} median of pairs"
        )
    lines.append(
        "Eq. 3 objectives, Panda circle, plan() per step: "
        + ", ".join(f"{k} {v:.2f} us" for k, v in objective_cost(repeats=2 if quick else 3).items())
    )
    for k, v in sp["agreement"].items():
        lines.append(f"{k}: {v:.2e}")
    sc = sweep_scaling(repeats=2 if quick else 3)
    lines.append(
        f"sweep of {sc['cases']} runs x {sc['steps']} steps (threads): 1 worker "
        f"{sc['seconds'][1]:.3f} s, 2 workers {sc['seconds'][2]:.3f} s, speed-up {sc['speedup']:.2f}"
    )
    for line in lines:
        progress(line)
    from .bench_paths import plan_overhead

    # plan() from Python against its core loop (Table 1's astroid at sigma = 1 ms, and a
    # waypoint path through it): interleaved with the core, plan_samples and the sampling
    overhead = plan_overhead(repeats=10 if quick else 30, progress=progress)
    acc = accuracy(progress=progress, quick=quick)
    progress("")
    progress("Accuracy against cost: PUMA560 task, maximum tip error and CPU time")
    progress(f"{'method':<32} {'setting':<40} {'max error (m)':>14} {'CPU (s)':>9} {'kin. evals':>11}")
    for r in acc:
        ev = f"{r['evaluations']:>11d}" if "evaluations" in r else f"{'—':>11}"
        progress(f"{r['method']:<32} {r['setting']:<40} {r['max_error']:>14.3e} {r['cpu']:>9.3f} {ev}")
    _plot_accuracy(acc, out / "accuracy_vs_cost.png")
    progress(f"wrote {out}/accuracy_vs_cost.png")
    progress("")
    progress(
        "Tolerance mode against a grid search (every formula, sigma in steps of 2^(1/2)), "
        "cost in kinematics evaluations"
    )
    tolerance = tolerance_against_grid(progress=progress, quick=quick)
    return {"speed": sp, "sweep": sc, "overhead": overhead, "accuracy": acc, "tolerance": tolerance}


def _plot_accuracy(rows, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 5), layout="constrained")
    ax = fig.add_subplot()
    groups = {}
    for r in rows:
        groups.setdefault(r["method"], []).append(r)
    for (name, rs), marker in zip(groups.items(), "osD^vP<>*hX"):
        cpu = [max(r["cpu"], 1e-4) for r in rs]
        ax.loglog(cpu, [r["max_error"] for r in rs], marker=marker, label=name)
    ax.set_xlabel("CPU time (s)")
    ax.set_ylabel("maximum tip error (m)")
    ax.set_title("PUMA560 astroid task: accuracy against cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=110)
