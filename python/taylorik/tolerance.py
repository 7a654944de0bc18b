"""Tolerance mode: plan(..., tol=) chooses the cheapest formula, h and σ that reach tol.

The run's maximum tip error must be at most tol (m). Cost is counted in
kinematics evaluations (pose and Jacobian at one q): one per step, four per
rk4 start-up step. The error of a formula of order p at step length h behaves
as C σ^p above the rounding floor, so two short pilot runs per formula measure
C (and check the slope), the formula with the least predicted cost is run at
its predicted σ, and σ is refined until the error is within tol
(docs/formulas.md, "Tolerance mode", gives the run counts).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import formulas
from .errors import DivergenceError, InvalidInputError, JointLimitError, SingularityError, TaylorIKError

__all__ = [
    "ToleranceRun",
    "ToleranceError",
    "plan_to_tolerance",
    "rounding_floor",
    "GRID_SIGMAS",
    "grid_costs",
]

#: Steps of the coarser pilot run per formula (the finer one has twice as many).
PILOT_STEPS = 128
#: Aim this far below tol when predicting σ, so that the first verified run usually meets it.
SAFETY = 0.7
#: Refinements of σ after the first predicted run, per formula.
MAX_REFINEMENTS = 4
#: Larger σ tried after a run that meets tol with room to spare.
GROWTH_STEPS = 2


def rounding_floor(scale: float) -> float:
    """Smallest error a double-precision run resolves when positions are ≈ ``scale``.

    Rounding q_k each step moves the tip by ≈ ε·scale, and the error cannot settle
    below a few of those: runs at σ → 0 level off at 4-5 ε·scale (planar arm 5e-15
    m, PUMA560 6e-16 m), so 10 ε·scale is the floor.

    Parameters
    ----------
    scale : float
        Size of the positions (m), e.g. the largest |coordinate| of the path; at least 1 m is used.

    Returns
    -------
    float
        The floor (m).
    """
    return 10 * np.finfo(float).eps * max(scale, 1.0)


class ToleranceRun(NamedTuple):
    """One run the tolerance mode made.

    Attributes
    ----------
    scheme : str
        The formula's name.
    h : float
        Step length h.
    sigma : float
        Sampling time σ (s).
    max_error : float
        Its maximum tip error (m); inf for a run that failed.
    cost : int
        Kinematics evaluations.
    """

    scheme: str
    h: float
    sigma: float
    max_error: float
    cost: int


class ToleranceError(InvalidInputError):
    """No built-in formula reaches tol.

    Attributes
    ----------
    best : Result or None
        The best Result found.
    runs : tuple of ToleranceRun
        The runs tried.
    """


def _cost(f, steps: int, startup: str | None = None) -> int:
    """Kinematics evaluations of a run of ``steps`` steps with formula f."""
    from .planner import REFINE

    startup = startup or ("refined" if f.order > 4 else "rk4")  # plan()'s default
    rk4 = 3 * (f.steps - 1)  # an rk4 start-up step evaluates 4 times, a step once
    if startup == "euler":
        return steps
    if startup == "rk4":
        return steps + rk4
    return steps + REFINE * (f.steps - 1) + rk4  # refined: the finer run, itself started by rk4


def plan_to_tolerance(
    plan, robot, path, q0, tol, *, sigma=None, scheme=None, h=None, duration=None, **options
):
    """The Result of the cheapest (formula, h, σ) found with max_error ≤ tol.

    With ``sigma`` given (a fixed control rate) only the formula and h are chosen;
    with ``scheme`` or ``h`` given, only those are tried.

    Parameters
    ----------
    plan : callable
        taylorik.plan (passed in to keep the import one-way).
    robot, path, q0
        As for :func:`taylorik.plan`.
    tol : float
        Largest maximum tip error accepted (m).
    sigma : float, optional
        Sampling time σ (s), fixed.
    scheme : str or Formula, optional
        The formula, fixed.
    h : float, optional
        Step length h, fixed.
    duration : float, optional
        Time span (s); default the path's duration.
    **options
        Further keyword arguments of :func:`taylorik.plan`.

    Returns
    -------
    Result
        With ``tolerance_runs`` the runs made.

    Raises
    ------
    ToleranceError
        When no built-in formula reaches tol.
    """
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"tol must be a real number (m), not {tol!r}")
    tol = float(tol)
    if not (np.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"tol = {tol} m: must be finite and > 0")
    duration = path.duration if duration is None else float(duration)
    # the positions' size, anchored as plan() anchors them
    t = np.linspace(0.0, duration, 257)
    p = path.sample(t).position
    scale = float(np.abs(p - p[0] + robot.position(q0)).max())
    floor = rounding_floor(scale)
    if tol < floor:
        raise InvalidInputError(
            f"tol = {tol:.3g} m is below the rounding floor of this task, {floor:.2g} m "
            f"(10 × machine epsilon × max(1 m, the path's scale {scale:.3g} m)): no run resolves it"
        )
    startup = options.get("startup")
    candidates = [formulas.get(n) for n in formulas.names()] if scheme is None else [scheme]
    from .planner import formula

    candidates = [formula(f) for f in candidates]
    if h is not None and options.get("check_h", True):  # a given h rules out formulas it does not fit
        candidates = [f for f in candidates if h < f.convergent_h[1]]
        if not candidates:
            raise InvalidInputError(
                f"h = {h}: outside the convergent interval of every formula tried (taylorik formulas "
                f"lists them): give a smaller h, or leave h out for the tolerance mode to choose it"
            )
    runs: list[ToleranceRun] = []
    results = {}

    def run(f, hh, s):
        steps = math.ceil(duration / s - 1e-9)
        res, err = None, math.inf
        if steps >= f.steps:  # fewer steps than the formula's start-up: not a candidate
            try:
                res = plan(robot, path, q0, sigma=s, h=hh, scheme=f, duration=duration, **options)
                err = res.max_error
            except (DivergenceError, SingularityError, JointLimitError):
                pass
        runs.append(ToleranceRun(f.name, hh, s, err, _cost(f, steps, startup)))
        if res is not None:
            results[len(runs) - 1] = res
        return res, err

    def cheapest_met():
        """The cheapest run so far within tol (a pilot may be one: a path at rest has no error)."""
        met = [i for i in results if runs[i].max_error <= tol]
        return _with_runs(results[min(met, key=lambda i: runs[i].cost)], runs) if met else None

    def step_of(f):
        return formulas.optimal_h(f)[0] if h is None else h

    if sigma is not None:
        return _fixed_sigma(run, candidates, step_of, tol, float(sigma), h is None, runs, results)

    # Pilots: two coarse runs per formula give C in err ≈ C σ^p and the slope.
    predictions = []
    for f in candidates:
        hh = step_of(f)
        s1 = duration / max(PILOT_STEPS, 4 * f.steps)
        _, e1 = run(f, hh, s1)
        _, e2 = run(f, hh, s1 / 2)
        if not (np.isfinite(e1) and np.isfinite(e2) and e2 > 0):
            continue
        slope = math.log2(e1 / e2) if e1 > 0 else f.order
        p = min(f.order, max(slope, 1.0))  # a smaller measured slope predicts a smaller σ: safe
        s = (s1 / 2) * (SAFETY * tol / e2) ** (1.0 / p)
        predictions.append((_cost(f, math.ceil(duration / s), startup), f, hh, s, p))
    predictions.sort(key=lambda x: x[0])
    for _, f, hh, s, p in predictions:
        for _ in range(1 + MAX_REFINEMENTS):
            res, err = run(f, hh, s)
            if err <= tol:
                _grown(run, f, hh, s, res, err, tol)
                return cheapest_met()
            if not np.isfinite(err):
                s /= 2
                continue
            s *= (SAFETY * tol / err) ** (1.0 / p)
    found = cheapest_met()
    if found is not None:
        return found
    raise _unreached(tol, None, runs, results)


def _grown(run, f, h, s, res, err, tol):
    """Grow σ after a run far below tol, keeping each larger σ that still meets tol.

    Such a run came from a pessimistic pilot slope (the pilots are coarse): near
    the asymptote the error follows σ^order, so σ grows by that order, at most
    twice.
    """
    for _ in range(GROWTH_STEPS):
        if err <= 0 or err > SAFETY * tol:
            break
        bigger = s * (SAFETY * tol / err) ** (1.0 / f.order)
        if bigger <= s * 1.05:
            break
        r, e = run(f, h, bigger)
        if not e <= tol:
            break
        s, res, err = bigger, r, e
    return res


def _fixed_sigma(run, candidates, step_of, tol, sigma, vary_h, runs, results):
    # At a fixed σ every formula costs the same steps; the lower orders have the
    # shorter start-up, so they are tried first.
    ordered = sorted(candidates, key=lambda f: (f.steps, f.order))
    for f in ordered:
        res, err = run(f, step_of(f), sigma)
        if err <= tol:
            return _with_runs(res, runs)
    if vary_h:  # the most accurate formula at other h in its interval
        best = min(range(len(runs)), key=lambda i: runs[i].max_error)
        f = next(f for f in ordered if f.name == runs[best].scheme)
        for frac in (0.3, 0.5, 0.7, 0.9):
            res, err = run(f, frac * f.convergent_h[1], sigma)
            if err <= tol:
                return _with_runs(res, runs)
    raise _unreached(tol, sigma, runs, results)


def _with_runs(res, runs):
    object.__setattr__(res, "tolerance_runs", tuple(runs))
    return res


def _unreached(tol, sigma, runs, results) -> TaylorIKError:
    finite = [i for i, r in enumerate(runs) if np.isfinite(r.max_error)]
    where = f"at sigma = {sigma:g} s" if sigma is not None else "with sigma free"
    if not finite:
        return ToleranceError(
            f"tol = {tol:.3g} m: every run {where} failed (diverged, met a singularity or a joint "
            f"limit, or had fewer steps than the formula's start-up: lengthen the duration or shorten sigma)"
        )
    i = min(finite, key=lambda i: runs[i].max_error)
    r = runs[i]
    exc = ToleranceError(
        f"tol = {tol:.3g} m is not reachable {where}: the best built-in formula, {r.scheme} with "
        f"h = {r.h:.4g} at sigma = {r.sigma:.4g} s, reaches {r.max_error:.3g} m"
        + (" (a smaller sigma, or sigma left free, may reach it)" if sigma is not None else "")
    )
    exc.best = _with_runs(results[i], runs) if i in results else None
    exc.runs = tuple(runs)
    return exc


#: σ (s) of the grid search the tolerance mode is measured against: steps of √2
#: from 0.1 s to 2.4e-4 s, so that the cheapest grid point lies within √2 of the
#: cheapest σ of each formula.
GRID_SIGMAS = tuple(0.1 / 2 ** (i / 2) for i in range(18))


def grid_costs(plan, robot, path, q0, sigmas=GRID_SIGMAS) -> list[tuple[str, float, int, float]]:
    """(formula, σ, cost, max error) of every built-in formula over a grid of σ.

    Each at its recommended h and plan()'s default start-up: the grid search for
    the tolerance mode's benchmark.

    Parameters
    ----------
    plan : callable
        taylorik.plan.
    robot, path, q0
        As for :func:`taylorik.plan`.
    sigmas : sequence of float
        Sampling times σ (s).

    Returns
    -------
    list of (str, float, int, float)
        Formula name, σ (s), cost (kinematics evaluations), maximum error (m).
    """
    out = []
    for name in formulas.names():
        f = formulas.get(name)
        h = formulas.optimal_h(f)[0]
        for s in sigmas:
            try:
                err = plan(robot, path, q0, sigma=s, h=h, scheme=f).max_error
            except (DivergenceError, SingularityError):
                continue
            out.append((name, s, _cost(f, math.ceil(path.duration / s - 1e-9)), err))
    return out
