"""The C++ passes behind Path.sample and plan(): the same bits as the numpy and SciPy they replace."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import taylorik as tk
from taylorik import _core, paths

#: times on the plan grid, before and after the path, on its ends, unsorted, and NaN
TIMES = np.concatenate([np.arange(10001) * 1e-3, [-1.0, 10.5, 0.0, 10.0, 5.0, 3.3, np.nan, 0.05, 9.95]])

BUILT_IN = {
    "tricuspid": (paths.tricuspid(0.3), [0.3]),
    "astroid": (paths.astroid(0.15), [0.15]),
    "circle": (paths.circle(0.1), [0.1]),
    "arc": (paths.arc(0.2, -2.5, 0.4), [0.2, 0.4, -2.5]),
    "line": (paths.line([0.3, -0.1, 0.45], [0.52, 0.13, 0.3]), [0.3, -0.1, 0.45, 0.22, 0.23, -0.15]),
}


@pytest.mark.parametrize("timing", ["warp", "min_jerk"])
@pytest.mark.parametrize("kind", sorted(BUILT_IN))
def test_built_in_shapes_in_one_pass_give_numpys_bits(kind, timing):
    # sample_shape does numpy's operations in numpy's order, and its sines are glibc's, as
    # numpy's are: the same bits as the shape's own numpy functions on Path.phase's phases
    # (the paper reproduction must not move)
    # (the paper reproduction must not move); a planar shape's z is 0, also at a NaN time
    # (numpy: 0 · NaN)
    path = BUILT_IN[kind][0]._copy(timing=timing)
    phi, dphi = path.phase(TIMES)
    want_p, want_v = path.shape(phi), path.dshape(phi) * dphi[:, None]
    if kind != "line":
        want_v[:, 2] = 0.0
    got = path.sample(TIMES)
    params = np.concatenate([[0.3, -0.1, 0.45], np.subtract([0.52, 0.13, 0.3], [0.3, -0.1, 0.45])])
    p, v = _core.sample_shape(
        kind, params if kind == "line" else BUILT_IN[kind][1], timing, path.period, TIMES
    )
    for a, b in ((got.position, want_p), (got.velocity, want_v), (p, want_p), (v, want_v)):
        np.testing.assert_array_equal(a, b)


def test_times_must_be_a_sequence():
    with pytest.raises(tk.InvalidInputError, match=r"t has shape \(4, 5\)"):
        paths.astroid(0.15).position(TIMES[:20].reshape(4, 5))
    with pytest.raises(tk.InvalidInputError, match="sequence of times"):
        paths.astroid(0.15).sample("soon")


def test_shape_kernel_refuses_what_it_does_not_know():
    t = np.arange(3.0)
    with pytest.raises(tk.InvalidInputError, match="kind = 'spiral'"):
        _core.sample_shape("spiral", [0.1], "warp", 10.0, t)
    with pytest.raises(tk.InvalidInputError, match="arc takes 3 parameters, not 1"):
        _core.sample_shape("arc", [0.1], "warp", 10.0, t)
    with pytest.raises(tk.InvalidInputError, match="timing = 'linear'"):
        _core.sample_shape("circle", [0.1], "linear", 10.0, t)
    with pytest.raises(tk.InvalidInputError, match=r"t must have shape \(rows,\)"):
        _core.sample_shape("circle", [0.1], "warp", 10.0, t.reshape(3, 1))


def _waypoints():
    knots = np.arange(0, 10 + 1e-9, 0.05)
    return paths.waypoints(knots, paths.astroid(0.15).position(knots))


def test_waypoint_spline_and_its_derivative_in_one_pass_give_scipys_bits():
    # piecewise_rows sums Σ c_j s^j as scipy's evaluate_poly1 does, on the interval scipy's
    # search finds (the last, empty one at t = T too)
    w = _waypoints()
    clipped = np.clip(TIMES, 0.0, w.duration)
    want_v = w._dspline(clipped)
    want_v[(TIMES < 0) | (TIMES > w.duration)] = 0.0
    got = w.sample(TIMES)
    np.testing.assert_array_equal(got.position, w._spline(clipped))
    np.testing.assert_array_equal(got.velocity, want_v)


def test_piecewise_rows_on_any_degree_and_columns():
    # a cubic in two columns (the generic loops, not the quintic in x, y, z)
    x = np.array([0.0, 0.7, 1.1, 2.5, 4.0])
    s = CubicSpline(x, np.stack([np.sin(x), x**2], axis=1))
    t = np.array([-0.5, 0.0, 0.7, 0.9, 1.1, 3.9, 4.0, 4.5, 2.0, np.nan])
    p, v = _core.piecewise_rows(s.x, s.c, s.derivative().c, t, 4.0)
    clipped = np.clip(t, 0.0, 4.0)
    want_v = s.derivative()(clipped)
    want_v[(t < 0) | (t > 4.0)] = 0.0
    np.testing.assert_array_equal(p, s(clipped))
    np.testing.assert_array_equal(v, want_v)


def test_piecewise_rows_checks_its_shapes():
    s = CubicSpline([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    c, dc = s.c[:, :, None], s.derivative().c[:, :, None]
    with pytest.raises(tk.InvalidInputError, match="x must have shape"):
        _core.piecewise_rows(s.x[:1], c, dc, np.zeros(2), 2.0)
    with pytest.raises(tk.InvalidInputError, match="c must have shape"):
        _core.piecewise_rows(s.x, c[:, :1], dc, np.zeros(2), 2.0)
    with pytest.raises(tk.InvalidInputError, match="dc must have shape"):
        _core.piecewise_rows(s.x, c, c, np.zeros(2), 2.0)


def _reference_bounds(p, tip, cols):
    p = p.copy()
    if tip is not None:
        with np.errstate(all="ignore"):
            offset = tip - p[0]
            for c in range(3):
                p[:, c] += offset[c]
    lo, hi = [], []
    for c in range(3):
        finite = p[np.isfinite(p[:, c]), c]
        lo.append(finite.min() if finite.size else 0.0)
        hi.append(finite.max() if finite.size else 0.0)
    with np.errstate(all="ignore"):
        d2 = (p[:, cols] ** 2).sum(axis=1)
    d2 = d2[np.isfinite(d2)]
    return p, lo, hi, np.sqrt(d2.max()) if d2.size else np.nan


@pytest.mark.parametrize("cols", [[0, 1, 2], [0, 1], [2]])
@pytest.mark.parametrize("bad", [None, np.nan, np.inf])
def test_shift_and_bound_is_numpys_shift_and_the_finite_ranges(cols, bad):
    rng = np.random.default_rng(4)
    p = rng.normal(size=(1001, 3))
    p[5, 2] = -0.0
    if bad is not None:
        p[17, 1] = bad
        p[400] = bad
    for tip in (None, np.array([0.3, -0.2, 0.9])):
        want, lo, hi, far = _reference_bounds(p, tip, cols)
        got = p.copy()
        glo, ghi, gfar = _core.shift_and_bound(got, tip, cols)
        np.testing.assert_array_equal(got, want)  # −0.0 stays −0.0 without a tip, too
        assert np.signbit(got[5, 2]) == np.signbit(want[5, 2])
        assert glo == tuple(lo) and ghi == tuple(hi)
        # the same squares summed left to right as numpy sums a row of three: the same bits
        assert gfar == far or (np.isnan(gfar) and np.isnan(far))


def test_shift_and_bound_writes_into_the_callers_array_or_refuses():
    p = np.zeros((4, 3))
    tk._core.shift_and_bound(p, np.array([1.0, 2.0, 3.0]), [0, 1, 2])
    np.testing.assert_array_equal(p, np.tile([1.0, 2.0, 3.0], (4, 1)))
    assert math.isnan(tk._core.shift_and_bound(np.zeros((0, 3)), None, [0])[2])  # no row
    for bad in (np.zeros((4, 3), dtype=np.float32), np.zeros((3, 4)).T, np.zeros((4, 2))):
        with pytest.raises(tk.InvalidInputError, match="writeable C-ordered"):
            tk._core.shift_and_bound(bad, None, [0, 1, 2])
    frozen = np.zeros((4, 3))
    frozen.flags.writeable = False
    with pytest.raises(tk.InvalidInputError, match="writeable C-ordered"):
        tk._core.shift_and_bound(frozen, None, [0, 1, 2])


def test_shift_and_bound_leaves_out_the_columns_it_is_not_given_and_overflowing_rows():
    # an axis the task leaves out adds nothing, however large (0 · v² would be NaN at 1e200);
    # a row whose distance overflows is left out, as plan()'s numpy check had it (the core
    # then stops the run on it)
    assert _core.shift_and_bound(np.array([[3.0, 0.0, 1e200], [3.0, 0.0, 1e200]]), None, [0, 1])[2] == 3.0
    assert _core.shift_and_bound(np.array([[3.0, 0.0, 1.0], [1e200, 0.0, 1.0]]), None, [0, 1])[2] == 3.0


def test_plan_takes_a_callers_path_in_any_memory_order(planar5):
    # a user's position function stacking x, y, z and transposing gives Fortran order: plan()
    # copies it into C order for its one pass, with the same numbers
    def p(t):
        return np.array([0.1 * np.cos(t), 0.1 * np.sin(t), 0 * t]).T

    def v(t):
        return np.array([-0.1 * np.sin(t), 0.1 * np.cos(t), 0 * t]).T

    def p_c(t):
        return np.ascontiguousarray(p(t))

    def v_c(t):
        return np.ascontiguousarray(v(t))

    q0 = np.full(5, np.pi / 18)
    assert not p(np.arange(3.0)).flags.c_contiguous
    for anchor in (True, False):
        fortran = tk.plan(planar5, paths.from_functions(p, v, 2.0), q0, sigma=0.01, anchor=anchor)
        ordered = tk.plan(planar5, paths.from_functions(p_c, v_c, 2.0), q0, sigma=0.01, anchor=anchor)
        np.testing.assert_array_equal(fortran.q, ordered.q)


def test_objectives_in_any_sequence_or_a_clear_error(planar5):
    q0 = np.full(5, np.pi / 18)
    path = paths.tricuspid(0.5)
    listed = tk.plan(planar5, path, q0, duration=1.0, objectives=[tk.objectives.JointLimits()])
    as_array = tk.plan(planar5, path, q0, duration=1.0, objectives=np.array([tk.objectives.JointLimits()]))
    np.testing.assert_array_equal(listed.q, as_array.q)
    none = tk.plan(planar5, path, q0, duration=1.0, objectives=np.array([], dtype=object))
    np.testing.assert_array_equal(none.q, tk.plan(planar5, path, q0, duration=1.0).q)
    with pytest.raises(tk.InvalidInputError, match="objectives = 5: give a taylorik.objectives objective"):
        tk.plan(planar5, path, q0, duration=1.0, objectives=5)


def test_piecewise_rows_refuses_pieces_of_more_than_sixteen_coefficients():
    x = np.array([0.0, 1.0])
    with pytest.raises(tk.InvalidInputError, match="2 <= k <= 16"):
        _core.piecewise_rows(x, np.ones((17, 1, 1)), np.ones((16, 1, 1)), np.zeros(2), 1.0)
