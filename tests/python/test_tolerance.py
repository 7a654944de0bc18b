"""Tolerance mode: plan(..., tol=) meets tol at close to the least cost."""

import numpy as np
import pytest

import taylorik as tk
from taylorik import formulas
from taylorik.paper import experiments
from taylorik.tolerance import ToleranceError, grid_costs

SETUPS = {
    "puma560": experiments.puma560,
    "ur5": experiments.ur5,
    "planar5": experiments.five_link,
}
TOLS = (1e-6, 1e-8, 1e-10, 1e-12, 1e-14)
_grid_cache: dict = {}


def grid(arm: str):
    """(cost, max error) of every built-in formula at its recommended h over GRID_SIGMAS."""
    if arm not in _grid_cache:
        s = SETUPS[arm]()
        _grid_cache[arm] = [(c, e) for _, _, c, e in grid_costs(tk.plan, s.robot, s.path, s.q0)]
    return _grid_cache[arm]


@pytest.mark.parametrize("arm", SETUPS)
@pytest.mark.parametrize("tol", TOLS)
def test_tolerance_is_met_at_no_more_than_twice_the_grid_searchs_cost(arm, tol):
    s = SETUPS[arm]()
    res = tk.plan(s.robot, s.path, s.q0, tol=tol)
    assert res.max_error <= tol
    chosen = next(r for r in reversed(res.tolerance_runs) if r.sigma == res.sigma and r.scheme == res.scheme)
    cheapest = min(cost for cost, err in grid(arm) if err <= tol)
    assert chosen.cost <= 2 * cheapest, (res.tolerance_runs, cheapest)
    assert res.scheme in formulas.names() and res.sigma > 0 and 0 < res.h


def test_fixed_sigma_chooses_formula_and_h():
    s = experiments.puma560()
    res = tk.plan(s.robot, s.path, s.q0, sigma=0.01, tol=1e-9)
    assert res.sigma == 0.01 and res.max_error <= 1e-9
    # Taylor (order 4) reaches 1.0e-7 m here at its recommended h: a higher order was needed
    assert formulas.get(res.scheme).order > 4


def test_fixed_sigma_out_of_reach_says_the_best_error():
    s = experiments.puma560()
    with pytest.raises(ToleranceError, match=r"not reachable at sigma = 0.1 s: the best built-in") as info:
        tk.plan(s.robot, s.path, s.q0, sigma=0.1, tol=1e-14)
    assert info.value.best is not None and info.value.best.max_error > 1e-14
    assert info.value.best.max_error == min(r.max_error for r in info.value.runs)


@pytest.mark.parametrize(
    "tol, match",
    [
        (0.0, "tol = 0.0 m: must be finite and > 0"),
        (-1e-9, "must be finite and > 0"),
        (float("nan"), "must be finite"),
        ("1e-9", "tol must be a real number"),
        (1e-17, "below the rounding floor of this task, 2.2e-15 m"),
    ],
)
def test_bad_tolerances_are_refused(tol, match):
    s = experiments.puma560()
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.plan(s.robot, s.path, s.q0, tol=tol)


def test_given_scheme_is_kept():
    s = experiments.puma560()
    res = tk.plan(s.robot, s.path, s.q0, tol=1e-8, scheme="taylor")
    assert res.scheme == "taylor" and res.max_error <= 1e-8
    assert {r.scheme for r in res.tolerance_runs} == {"taylor"}
    assert np.isfinite(res.q).all()


def test_a_path_at_rest_is_met_by_the_first_pilot(puma560):
    still = tk.paths.from_functions(
        lambda t: np.zeros((np.size(t), 3)), lambda t: np.zeros((np.size(t), 3)), 10.0
    )
    res = tk.plan(puma560, still, np.zeros(6), tol=1e-9)
    assert res.max_error <= 1e-9  # no error at all: the cheapest run, a pilot, is the answer
    assert res.tolerance_runs and min(r.cost for r in res.tolerance_runs) == next(
        r.cost for r in res.tolerance_runs if (r.scheme, r.sigma) == (res.scheme, res.sigma)
    )


def test_a_given_h_rules_out_the_formulas_it_does_not_fit():
    s = experiments.puma560()
    res = tk.plan(s.robot, s.path, s.q0, tol=1e-8, h=0.6)  # taylor5/6/7 converge only below 0.54
    assert res.scheme in ("euler", "taylor") and res.max_error <= 1e-8
    with pytest.raises(tk.InvalidInputError, match="h = 2.5: outside the convergent interval"):
        tk.plan(s.robot, s.path, s.q0, tol=1e-8, h=2.5)


def test_a_sigma_too_coarse_for_the_longer_formulas_skips_them():
    s = experiments.puma560()
    # 10 steps: taylor7 needs 12 and is skipped, the others run; none reaches 1e-3 m there
    with pytest.raises(ToleranceError, match="not reachable at sigma = 1 s") as info:
        tk.plan(s.robot, s.path, s.q0, tol=1e-3, sigma=1.0)
    assert [r.max_error for r in info.value.runs if r.scheme == "taylor7"][0] == float("inf")
    assert info.value.best is not None and np.isfinite(info.value.best.max_error)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(duration=0), "duration = 0 s: must be > 0"),
        (dict(duration=-1), "duration = -1 s: must be > 0"),
        (dict(q0=np.zeros(3)), "q0"),
        (dict(path="circle"), "path must be a taylorik.paths.Path"),
    ],
)
def test_tolerance_mode_checks_its_inputs_first(kwargs, match):
    s = experiments.puma560()
    args = dict(path=s.path, q0=s.q0) | kwargs
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.plan(s.robot, args.pop("path"), args.pop("q0"), tol=1e-8, **args)
