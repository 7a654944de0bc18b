"""The formula family: built-ins, exact coefficients, the designer, the table."""

import pickle
from fractions import Fraction

import numpy as np
import pytest

import taylorik as tk
from taylorik import formulas


def conditions_met(c, b) -> int:
    """How many Taylor conditions Σ c_j (−j)^r + b[r = 1] = 1 hold exactly, from r = 0."""
    r = 0
    while sum(cj * Fraction(-j) ** r for j, cj in enumerate(c)) + (b if r == 1 else 0) == 1:
        r += 1
    return r


def spurious_root_modulus(c) -> float:
    """Largest |root| of ρ(z) = z^s − Σ c_j z^{s−1−j} other than the root z = 1 (numpy's roots,
    independent of the package's companion matrices): < 1 means zero-stable."""
    roots = np.roots([1.0] + [-float(v) for v in c])
    i = np.argmin(np.abs(roots - 1.0))
    return float(np.abs(np.delete(roots, i)).max()) if roots.size > 1 else 0.0


def test_builtins_by_order():
    assert formulas.names() == ["euler", "taylor", "taylor5", "taylor6", "taylor7"]
    assert [formulas.get(n).order for n in formulas.names()] == [2, 4, 5, 6, 7]


@pytest.mark.parametrize("name", formulas.names())
def test_builtin_is_exact_meets_its_order_and_is_zero_stable(name):
    f = formulas.get(name)
    c, b = ([Fraction(n, d) for n, d in f.exact[0]], Fraction(*f.exact[1]))
    # exact arithmetic: the order is the number of conditions met, no tolerance involved
    assert conditions_met(c, b) == f.order
    assert f.c == [float(v) for v in c] and f.b == float(b)  # num/den rounded once
    assert spurious_root_modulus(c) < 1.0
    lo, hi = f.convergent_h
    assert lo == 0 and hi > 0
    # at the edge of the interval a root reaches the unit circle: 1e-6 in h either side
    assert f.spectral_radius(hi - 1e-6) < 1.0 < f.spectral_radius(hi + 1e-6)


def test_table_rows_agree_with_the_formulas():
    rows = formulas.table()
    assert [r.name for r in rows] == formulas.names()
    for r in rows:
        f = formulas.get(r.name)
        assert r.instants == f.steps + 1 and r.order == f.order and r.h_max == f.convergent_h[1]
        assert 0 < r.h < r.h_max
        # the recommended h has the smallest radius: no point of a fine grid beats it by
        # more than the golden-section search's resolution
        grid = np.linspace(0, r.h_max, 2001)[1:-1]
        assert r.radius <= min(f.spectral_radius(h) for h in grid) + 1e-6
        assert r.radius == pytest.approx(f.spectral_radius(r.h), abs=1e-12)
    assert "taylor5" in formulas.format_table()


def test_papers_formula_and_interval():
    f = formulas.get("taylor")
    assert f.exact == ([(5, 24), (1, 2), (1, 4), (1, 6), (-1, 8)], (2, 1))
    assert f.convergent_h[1] == pytest.approx(2 / 3, abs=1e-12)


def test_formula_from_fractions_is_exact_and_pickles_exactly():
    c = [Fraction(-7, 12), Fraction(103, 96), Fraction(47, 48), Fraction(-17, 48), Fraction(-11, 48)]
    f = tk.Formula("mine", c + [Fraction(11, 96)], Fraction(21, 8))
    assert f.order == 5 and f.exact[1] == (21, 8)
    g = pickle.loads(pickle.dumps(f))
    assert g.exact == f.exact and g.c == f.c and g.name == "mine"


def test_float_coefficients_are_checked_to_rounding_relative_to_their_size():
    assert tk.Formula("ulp", [1 - 1e-16], 1.0).order == 2
    typed = [round(float(v), 12) for v in formulas.get("taylor5").c]  # six conditions to ~1e-12
    assert tk.Formula("typed", typed, 21 / 8).order == 5
    with pytest.raises(tk.InvalidInputError, match=r"sum to 1\.0000010"):
        tk.Formula("off", [0.5, 0.500001], 1.0)


@pytest.mark.parametrize(
    "c, b, match",
    [
        ([1.0, float("nan")], 1.0, r"c\[1\] = nan must be finite"),
        ([1.0], float("inf"), "b = inf must be finite"),
        ([Fraction(1, 2), Fraction(1, 2**60)], 1, "below 2\\*\\*53"),
        ([1.0] * 17, 1.0, "accepted are 1 to 16"),
    ],
)
def test_bad_coefficients_are_refused(c, b, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.Formula("bad", c, b)


def test_design_finds_the_papers_order_with_a_wider_interval():
    f = formulas.design(5, 4)
    c, b = ([Fraction(n, d) for n, d in f.exact[0]], Fraction(*f.exact[1]))
    assert conditions_met(c, b) == 4
    assert spurious_root_modulus(c) <= 1 - formulas.ZERO_STABILITY_MARGIN / 2
    # the paper's formula is one member of this family: the widest interval is at least its 2/3
    assert f.convergent_h[1] > 2 / 3


def test_design_minimising_the_radius_beats_the_papers_radius():
    f = formulas.design(5, 4, "radius")
    assert formulas.optimal_h(f)[1] < formulas.optimal_h(formulas.get("taylor"))[1]


def test_design_says_why_when_there_is_no_zero_stable_formula():
    # five past values leave one free coefficient for order 5, and no value of it
    # puts the spurious roots inside the unit circle
    with pytest.raises(tk.InvalidInputError, match="no zero-stable formula with past = 5 and order = 5"):
        formulas.design(5, 5)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(past=17, order=4), "past = 17: accepted are whole numbers 1 to 16"),
        (dict(past=0, order=1), "past = 0"),
        (dict(past=5, order=0), "order = 0: must be a whole number >= 1"),
        (dict(past=3, order=5), "meets at most 4 conditions"),
        (dict(past=5, order=4, objective="speed"), "objective = 'speed'"),
        (dict(past=5.0, order=4), "past = 5.0"),
    ],
)
def test_design_bad_input(kwargs, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        formulas.design(**kwargs)


def test_get_unknown_names_the_built_ins():
    with pytest.raises(tk.InvalidInputError, match="'euler', 'taylor', 'taylor5', 'taylor6', 'taylor7'"):
        formulas.get("rk4")


def test_cli_prints_the_table_and_a_design(capsys):
    from taylorik.cli import main

    assert main(["formulas"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in formulas.names())
    assert main(["formulas", "--design", "5", "4"]) == 0
    out = capsys.readouterr().out
    assert "designed_s5_p4" in out and "c = (" in out


@pytest.mark.parametrize("arm", ["planar5", "puma560", "ur5", "panda", "iiwa14"])
def test_every_formula_reaches_its_order_before_the_rounding_floor(arm):
    from taylorik.paper import experiments, studies

    for c in studies.family_convergence(experiments.FAMILY_ARMS[arm]()):
        # The slopes rise towards the order as σ shrinks (coarse σ are pre-asymptotic) and
        # fall at the floor; the fit over the finest three σ above 10x the floor is within
        # 0.2 of the order (measured on these five arms: 2.000, 3.999, 4.979-4.993,
        # 5.916-5.961, 6.877-6.926). The 11-value order-7 design gave 6.755 on UR5, and with
        # the rk4 start-up instead of the refined one taylor7 falls to slope 4.
        assert abs(c.slope - c.order) <= 0.2, (c.scheme, c.slope, c.approach)
        assert c.approach.max() <= c.order + 0.5, (c.scheme, c.approach)


def test_user_formulas_check_their_coefficients_and_report_order_and_interval():
    with pytest.raises(tk.InvalidInputError, match="c has 101 entries; accepted are 1 to 16"):
        tk.Formula("long", [1.0] + [0.0] * 100, 1.0)
    with pytest.raises(tk.InvalidInputError, match="c must be a sequence of real numbers"):
        tk.Formula("x", "abc", 1.0)
    # z² − 2z + 1: a double root on the unit circle, not zero-stable: no convergent h
    assert tk.Formula("x", [2.0, -1.0], 2.0).convergent_h[1] == 0.0
    with pytest.raises(tk.InvalidInputError, match="must be finite"):
        tk.formula("taylor").spectral_radius(float("nan"))
    ab2 = tk.Formula("ab2-like", [1.0], 1.0)
    assert ab2.order == 2 and isinstance(ab2, tk.Formula)


def test_euler_and_taylor_float_coefficients_meet_their_conditions_to_rounding():
    for name, order in [("euler", 2), ("taylor", 4)]:
        f = tk.formula(name)
        j = np.arange(f.steps)
        c = np.array(f.c)
        conditions = [np.sum(c * (-j) ** r) + (f.b if r == 1 else 0) for r in range(order + 1)]
        np.testing.assert_allclose(conditions[:order], 1.0, atol=1e-14)  # exact rationals, rounding
        assert abs(conditions[order] - 1.0) > 0.5
        assert f.order == order
    assert tk.formula("taylor").convergent_h[1] == pytest.approx(2 / 3, abs=1e-12)
    assert tk.formula("euler").convergent_h[1] == pytest.approx(2, abs=1e-12)
