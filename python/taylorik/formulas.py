"""The formula family: the built-in formulas, their table, and a designer.

A formula with s past values, q_{k+1} = Σ_j c_j q_{k−j} + b σ q̇_k (+ the
error feedback −h J⁺e_k), has order p when it meets the Taylor conditions
Σ_j c_j (−j)^r + b [r = 1] = 1 for r = 0 … p−1: its local error is then
O(σ^p), and so is the tracking error, if the formula is zero-stable (the roots
of ρ(z) = z^s − Σ_j c_j z^{s−1−j} other than z = 1 lie inside the unit circle)
and h lies in its convergent interval (0, h_max), where every root of
z^s − Σ_j (c_j − h[j = 0]) z^{s−1−j} does. docs/formulas.md has the derivation.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from . import _core
from .errors import InvalidInputError

__all__ = ["get", "names", "table", "format_table", "row", "design", "optimal_h", "Row"]

#: Most past values a formula may use (the core's Formula::kMaxSteps).
MAX_PAST = _core.Formula.max_steps


def names() -> list[str]:
    """Names of the built-in formulas, by order."""
    return list(_core.Formula.names())


def get(name: str) -> _core.Formula:
    """The built-in formula ``name``.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    Formula
    """
    if not isinstance(name, str):
        raise InvalidInputError(f"formula name must be a str, not {name!r}")
    return _core.Formula.by_name(name)


def _radii(c, b, hs) -> np.ndarray:
    """Largest root modulus of the error polynomial at each step length in ``hs``.

    The roots are the eigenvalues of companion matrices, batched (numpy) so
    that a scan of hundreds of h costs one call.
    """
    c = np.asarray(c, dtype=float)
    hs = np.atleast_1d(np.asarray(hs, dtype=float))
    s = c.size
    if s == 1:
        return np.abs(c[0] - hs)
    C = np.zeros((hs.size, s, s))
    C[:, 0, :] = c
    C[:, 0, 0] -= hs
    C[:, np.arange(1, s), np.arange(s - 1)] = 1.0
    return np.abs(np.linalg.eigvals(C)).max(axis=1)


def _zero_stability(c) -> float:
    """Largest modulus among the roots of ρ(z)/(z − 1): < 1 for a zero-stable formula."""
    rho = np.concatenate(([1.0], -np.asarray(c, dtype=float)))
    # Synthetic division by (z − 1): exact enough, ρ(1) = 1 − Σc = 0 by the first condition.
    quotient = np.cumsum(rho)[:-1]
    if quotient.size <= 1:
        return 0.0
    return float(np.abs(np.roots(quotient)).max())


def _h_max(c, b) -> float:
    """Right end of the convergent interval (0, h_max) (0 when there is none), to about 1e-6.

    Formula.convergent_h finds it exactly, but with some 700 eigenproblems one by one;
    the designer needs it for thousands of candidates, so this version scans batched
    grids (_radii) to the precision a search needs.

    The sum of the roots is c_0 − h, so beyond h = c_0 + s one root lies
    outside the unit circle: the scan stops there.
    """
    if b <= 0 or _zero_stability(c) >= 1.0:
        return 0.0
    lo, hi = 0.0, float(c[0]) + len(c)
    for _ in range(3):  # three nested grids of 64: (c_0 + s)/64³ < 1e-4 … 1e-6
        hs = np.linspace(lo, hi, 65)[1:]
        bad = np.nonzero(_radii(c, b, hs) >= 1.0)[0]
        if bad.size == 0:
            return float(hi)
        lo, hi = (lo if bad[0] == 0 else hs[bad[0] - 1]), hs[bad[0]]
    return float(lo)


def optimal_h(f) -> tuple[float, float]:
    """The h in the convergent interval with the smallest spectral radius, and that radius.

    A smaller radius makes the error forget its start faster; the steady-state
    tracking error, truncation/h, also prefers a large h, and the two agree for
    the built-in formulas to within a few per cent of h_max.

    Parameters
    ----------
    f : Formula
        A formula (:func:`get`, :func:`design` or taylorik.Formula).

    Returns
    -------
    h : float
        The step length h (dimensionless, as in plan()).
    radius : float
        The spectral radius of the error recurrence there.
    """
    c, b = np.asarray(f.c), f.b
    h_max = f.convergent_h[1]
    if h_max <= 0:
        raise InvalidInputError(f"formula '{f.name}' has no convergent h (it is not zero-stable)")
    hs = np.linspace(0.0, h_max, 401)[1:-1]
    r = _radii(c, b, hs)
    i = int(np.argmin(r))
    lo, hi = hs[max(i - 1, 0)], hs[min(i + 1, hs.size - 1)]
    for _ in range(60):  # golden-section search in the bracket round the grid's best
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        if _radii(c, b, m1)[0] < _radii(c, b, m2)[0]:
            hi = m2
        else:
            lo = m1
    h = 0.5 * (lo + hi)
    return float(h), float(_radii(c, b, h)[0])


@dataclass(frozen=True)
class Row:
    """One formula's line of the table.

    Attributes
    ----------
    name : str
        The formula's name.
    instants : int
        Values the formula ties together: q_{k+1} and s past ones.
    order : int
        p: tracking error O(σ^p).
    h_max : float
        Right end of the convergent interval (0, h_max).
    h : float
        Recommended h (smallest spectral radius).
    radius : float
        Spectral radius at that h.
    """

    name: str
    instants: int
    order: int
    h_max: float
    h: float
    radius: float


def row(f) -> Row:
    """The table's line of formula ``f``.

    Parameters
    ----------
    f : Formula
        A formula (:func:`get`, :func:`design` or taylorik.Formula).

    Returns
    -------
    Row
    """
    h, radius = optimal_h(f)
    return Row(f.name, f.steps + 1, f.order, f.convergent_h[1], h, radius)


def table() -> list[Row]:
    """A row per built-in formula."""
    return [row(get(n)) for n in names()]


def format_table(rows: list[Row] | None = None) -> str:
    """The table as text, a line per formula (what ``taylorik formulas`` prints).

    Parameters
    ----------
    rows : list of Row, optional
        Default :func:`table`.

    Returns
    -------
    str
    """
    rows = table() if rows is None else rows
    lines = [f"{'name':<10} {'instants':>8} {'order':>5} {'h interval':>16} {'h':>8} {'radius':>8}"]
    for r in rows:
        interval = f"(0, {r.h_max:.6g})"
        lines.append(f"{r.name:<10} {r.instants:>8} {r.order:>5} {interval:>16} {r.h:>8.4f} {r.radius:>8.4f}")
    return "\n".join(lines)


# ---------------------------------------------------------------- design


def _conditions(past: int, order: int) -> tuple[list[list[Fraction]], list[Fraction]]:
    """The Taylor conditions as A x = 1 on x = (c_0 … c_{s−1}, b), exactly."""
    A = []
    for r in range(order):
        A.append([Fraction((-j) ** r) for j in range(past)] + [Fraction(1 if r == 1 else 0)])
    return A, [Fraction(1)] * order


def _rref(A, y):
    """Reduced row echelon form of [A | y] in exact rationals (Gauss-Jordan).

    Written here (not sympy) because the systems are at most 16 × 17 and
    fractions.Fraction is all it needs. Returns (pivot columns, rows).
    """
    M = [row[:] + [yi] for row, yi in zip(A, y)]
    pivots, r = [], 0
    cols = len(A[0])
    for col in range(cols):
        p = next((i for i in range(r, len(M)) if M[i][col] != 0), None)
        if p is None:
            continue
        M[r], M[p] = M[p], M[r]
        M[r] = [v / M[r][col] for v in M[r]]
        for i in range(len(M)):
            if i != r and M[i][col] != 0:
                M[i] = [a - M[i][col] * bb for a, bb in zip(M[i], M[r])]
        pivots.append(col)
        r += 1
        if r == len(M):
            break
    return pivots, M[:r]


class _Family:
    """The formulas of ``past`` values meeting ``order`` conditions: x = x0 + F t."""

    def __init__(self, past: int, order: int):
        A, y = _conditions(past, order)
        pivots, M = _rref(A, y)
        if len(pivots) < order:  # the conditions are independent: never for order ≤ past + 1
            raise InvalidInputError(f"order = {order} with past = {past}: the conditions are inconsistent")
        self.n = past + 1
        self.pivots = pivots
        self.free = [j for j in range(self.n) if j not in pivots]
        self.M = M
        # x is affine in t: its float form x0 + B t serves the search, which evaluates it
        # thousands of times; the exact form is for the formula finally returned
        d = len(self.free)
        x0 = self.exact([Fraction(0)] * d)
        self._x0 = np.array([float(v) for v in x0])
        units = [self.exact([Fraction(int(i == k)) for i in range(d)]) for k in range(d)]
        self._B = np.array([[float(u[j] - x0[j]) for u in units] for j in range(self.n)]).reshape(self.n, d)

    def exact(self, t: list[Fraction]) -> list[Fraction]:
        x = [Fraction(0)] * self.n
        for j, v in zip(self.free, t):
            x[j] = v
        for row, p in zip(self.M, self.pivots):
            x[p] = row[-1] - sum(row[j] * x[j] for j in self.free)
        return x

    def floats(self, t) -> np.ndarray:
        return self._x0 + self._B @ np.asarray(t, dtype=float)


#: Largest modulus the designer lets a root of ρ(z)/(z − 1) have. Formulas
#: that maximise the h interval otherwise end with a root at 0.99998, which
#: forgets a disturbance only over some 10⁵ steps.
ZERO_STABILITY_MARGIN = 0.01


def _unstable(x: np.ndarray) -> float:
    """How far x is from zero-stable with margin (0 when it is)."""
    b = x[-1]
    # b → 0 makes z = 1 a double root: a local minimum of the root modulus that traps the search.
    return max(0.0, _zero_stability(x[:-1]) - (1.0 - ZERO_STABILITY_MARGIN)) + max(0.0, 0.05 - b)


def _score(x: np.ndarray, objective: str) -> float:
    bad = _unstable(x)
    return 10.0 + bad if bad > 0 else _score_unchecked(x, objective)


def _score_unchecked(x: np.ndarray, objective: str) -> float:
    c, b = x[:-1], x[-1]
    h_max = _h_max(c, b)
    if objective == "h_range":
        return -h_max
    hs = np.linspace(0.0, h_max, 101)[1:-1]
    return float(_radii(c, b, hs).min()) - 1.0  # in (−1, 0) for any convergent formula


def design(
    past: int, order: int, objective: str = "h_range", *, starts: int = 16, seed: int = 0, name=None
) -> _core.Formula:
    """A zero-stable formula with ``past`` past values and order ``order``.

    The Taylor conditions are solved exactly; the past + 1 − order free
    coefficients are found by Nelder-Mead from ``starts`` random points, first to
    make the formula zero-stable (every root of ρ(z)/(z − 1) of modulus at most
    1 − ZERO_STABILITY_MARGIN), then to optimise ``objective``, and rounded to
    rationals with small denominators (the conditions stay exact).

    Parameters
    ----------
    past : int
        s, the past values q_k … q_{k−s+1}, 1 to :data:`MAX_PAST`.
    order : int
        p, the order of the tracking error O(σ^p), at most past + 1.
    objective : {"h_range", "radius"}
        Maximise the convergent h interval, or minimise the spectral radius at the best h.
    starts : int
        Random starting points of the search.
    seed : int
        Seed of the random starting points.
    name : str, optional
        The formula's name; default ``designed_s{past}_p{order}``.

    Returns
    -------
    Formula

    Raises
    ------
    InvalidInputError
        When no start reaches zero-stability, with the best root modulus found.
    """
    from scipy.optimize import minimize

    if isinstance(past, bool) or not isinstance(past, (int, np.integer)) or not 1 <= past <= MAX_PAST:
        raise InvalidInputError(f"past = {past!r}: accepted are whole numbers 1 to {MAX_PAST}")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise InvalidInputError(f"order = {order!r}: must be a whole number >= 1")
    if order > past + 1:
        raise InvalidInputError(
            f"order = {order} with past = {past}: a formula has past + 1 = {past + 1} coefficients, "
            f"so it meets at most {past + 1} conditions"
        )
    if objective not in ("h_range", "radius"):
        raise InvalidInputError(f"objective = {objective!r}: accepted are 'h_range' and 'radius'")
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise InvalidInputError(f"starts = {starts!r}: must be a whole number >= 1")
    fam = _Family(int(past), int(order))
    name = f"designed_s{past}_p{order}" if name is None else name
    if not fam.free:  # no freedom: the conditions fix the formula
        return _checked(fam, [], name, past, order)
    rng = np.random.default_rng(seed)
    d = len(fam.free)
    # 300 iterations per free coefficient, at most 1500: a search with 16 past values and
    # order 1 (16 free coefficients) then ends in about a minute instead of over ten.
    iterations = min(300 * d, 1500)
    nm = dict(method="Nelder-Mead", options=dict(xatol=1e-8, fatol=1e-10, maxiter=iterations, adaptive=True))
    best_t, best, closest = None, np.inf, np.inf
    for _ in range(starts):
        t0 = rng.normal(0.0, 0.5, d)
        if fam.free[-1] == fam.n - 1:  # b is free: start it where formulas of the family have it
            t0[-1] = rng.uniform(1.0, 4.0)
        stable = minimize(lambda t: _unstable(fam.floats(t)), t0, **nm)
        closest = min(closest, stable.fun)
        if stable.fun > 0:
            continue
        res = minimize(lambda t: _score(fam.floats(t), objective), stable.x, **nm)
        if res.fun < best:
            best, best_t = res.fun, res.x
    if best_t is None:
        modulus = closest + 1.0 - ZERO_STABILITY_MARGIN
        raise InvalidInputError(
            f"no zero-stable formula with past = {past} and order = {order} found in {starts} starts: "
            f"the best has a root of ρ(z)/(z − 1) of modulus {modulus:.4g} (at most "
            f"{1 - ZERO_STABILITY_MARGIN} wanted); give more past values"
        )
    # Round the free coefficients to multiples of 1/D, D growing, so that the
    # exact formula has short common denominators. The optimum sits on the
    # margin: the rounded formula may use half of it, and must keep the score within 1 %.
    for den in [24 * 2**i for i in range(12)] + [2**i for i in range(16, 41, 4)]:
        t = [Fraction(round(float(v) * den), den) for v in best_t]
        x = np.array([float(v) for v in fam.exact(t)])
        zs_ok = _zero_stability(x[:-1]) <= 1.0 - ZERO_STABILITY_MARGIN / 2 and x[-1] > 0
        if zs_ok and _score_unchecked(x, objective) <= best + 0.01 * abs(best):
            break
    return _checked(fam, t, name, past, order)


def _checked(fam: _Family, t, name: str, past: int, order: int) -> _core.Formula:
    x = fam.exact(t)
    from .planner import Formula

    f = Formula(name, x[:-1], x[-1])
    if f.convergent_h[1] <= 0:
        raise InvalidInputError(f"the formula found for order {order} is not zero-stable")
    return f
