import dataclasses

import numpy as np
import pytest

import taylorik as tk

Q0_PLANAR = np.full(5, np.pi / 18)


def run_planar(planar5, sigma, scheme, h=0.15):
    return tk.plan(planar5, tk.paths.tricuspid(a=0.5), Q0_PLANAR, sigma=sigma, h=h, scheme=scheme)


def test_result_shapes_and_dtypes(planar5):
    res = run_planar(planar5, 0.01, "taylor")
    n = 1001
    assert res.t.shape == (n,) and res.q.shape == (n, 5)
    for a in (res.desired, res.velocity, res.actual, res.error):
        assert a.shape == (n, 2) and a.dtype == np.float64
    assert res.error_norm.shape == (n,)
    assert all(a.dtype == np.float64 for a in (res.t, res.q, res.error_norm))
    assert isinstance(res.max_error, float)
    assert res.axes == (0, 1) and res.axis_names == "xy"
    np.testing.assert_array_equal(res.error, res.actual - res.desired)
    assert res.max_error == pytest.approx(np.linalg.norm(res.error, axis=1).max(), rel=0)
    assert res.t[-1] == pytest.approx(10.0)
    # anchored: the path starts at the tip's start position
    np.testing.assert_allclose(res.desired[0], planar5.position(Q0_PLANAR)[:2], atol=1e-15)
    np.testing.assert_allclose(res.actual, [planar5.position(q)[:2] for q in res.q], atol=1e-12)


def test_actual_is_the_tip_made_from_desired_and_error(puma560):
    """The core stores e_k only; plan() gives res.actual as desired + e_k's position rows."""
    res = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), sigma=0.01, h=0.2)
    tips = np.array([puma560.position(q) for q in res.q])
    # e_k = f(q_k) − p_k in the core; p_k + e_k is f(q_k) exactly where f − p is exact (f and p
    # within a factor 2, Sterbenz's lemma), else within half an ulp of e_k plus half an ulp
    # of f: below eps·max|f| over the run
    assert np.abs(res.actual - tips).max() <= np.finfo(float).eps * np.abs(tips).max()
    np.testing.assert_array_equal(res.error, res.actual - res.desired)
    # its own array: moving the desired path in place leaves it alone (a review's case)
    before = res.actual.copy()
    res.desired[:] += [1.0, 2.0, 0.5]
    np.testing.assert_array_equal(res.actual, before)


def test_a_run_that_loses_its_path_warns_and_returns_it():
    from taylorik.paper.experiments import PANDA_Q0

    panda = tk.load_robot("panda")
    # out of the Panda's workspace, inside the reach bound: the error grows to 0.86 m, far
    # past a tenth of the line's 0.59 m extent (the warning's threshold); the scheme's own
    # error on a reachable line is below 1e-8 m
    line = tk.paths.line(panda.position(PANDA_Q0), (0.9, 0.0, 0.3))
    with pytest.warns(tk.TrackingWarning, match=r"lost its path(.|\n)*Likely causes") as info:
        res = tk.plan(panda, line, PANDA_Q0, sigma=0.01, h=0.2)
    assert len(info) == 1 and res.max_error > 0.5
    assert "at t = 9.16 s" in str(info[0].message)  # where it is largest, measured 0.8552 m
    # tolerance mode's trial runs do not warn (ToleranceError reports on them)
    from taylorik.tolerance import ToleranceError

    with pytest.raises(ToleranceError):
        tk.plan(panda, line, PANDA_Q0, tol=1e-9, sigma=0.01)


def test_planar_magnitudes_of_the_paper(planar5):
    assert run_planar(planar5, 0.01, "taylor").max_error < 1e-6  # paper Fig. 2: 4.85e-7 m
    assert run_planar(planar5, 0.001, "taylor").max_error < 1e-9  # paper Fig. 3: order 1e-11
    assert run_planar(planar5, 0.01, "euler").max_error > 1e-4  # paper Fig. 1: 8.33e-4 m
    # and within a small factor of the paper's figures (the paper leaves path sizes open)
    assert 0.5 < run_planar(planar5, 0.01, "euler").max_error / 8.32672e-4 < 2
    assert 0.5 < run_planar(planar5, 0.01, "taylor").max_error / 4.85427e-7 < 2


@pytest.mark.parametrize("scheme, order", [("taylor", 4), ("euler", 2)])
def test_error_falls_as_sigma_to_the_order(planar5, scheme, order):
    ratio = run_planar(planar5, 0.005, scheme).max_error / run_planar(planar5, 0.0025, scheme).max_error
    # 2^order when sigma halves; the next term of the expansion shifts the
    # measured slope a little: accept order ± 0.3.
    assert 2 ** (order - 0.3) < ratio < 2 ** (order + 0.3)


def reference_eq8(robot, desired, velocity, q0, sigma, h, axes):
    """Paper Eqs. 9 and 8 in plain numpy with numpy's SVD pseudo-inverse."""
    c = [5 / 24, 1 / 2, 1 / 4, 1 / 6, -1 / 8]
    q = [np.asarray(q0, float)]
    for k in range(len(desired) - 1):
        Jp = np.linalg.pinv(robot.jacobian(q[k])[list(axes)])
        e = robot.position(q[k])[list(axes)] - desired[k]
        if k < 4:
            q.append(q[k] + Jp @ (sigma * velocity[k] - h * e))
        else:
            q.append(sum(c[j] * q[k - j] for j in range(5)) + Jp @ (2 * sigma * velocity[k] - h * e))
    return np.array(q)


@pytest.mark.parametrize(
    "name, path, q0, h",
    [
        ("planar5", tk.paths.tricuspid(0.5), Q0_PLANAR, 0.15),
        ("puma560", tk.paths.astroid(0.15), np.zeros(6), 0.2),
    ],
)
def test_matches_a_plain_numpy_eq8(name, path, q0, h):
    robot = tk.load_robot(name)
    res = tk.plan(robot, path, q0, sigma=0.01, h=h, duration=2.0, startup="euler")  # the reference's
    ref = reference_eq8(robot, res.desired, res.velocity, q0, 0.01, h, res.axes)
    # Two least-norm solvers on a well-conditioned system agree to rounding; 200 stable steps.
    np.testing.assert_allclose(res.q, ref, atol=1e-11, rtol=0)


def test_puma_table1_cell_within_a_small_factor(puma560):
    res = tk.plan(puma560, tk.paths.astroid(a=0.15), np.zeros(6), sigma=0.01, h=0.1)
    assert res.axes == (0, 1, 2)
    assert 0.5 < res.max_error / 2.0870e-7 < 2  # paper Table 1, sigma = 0.01, h = 0.1


def test_duration_axes_and_unanchored(planar5):
    res = tk.plan(
        planar5, tk.paths.circle(0.5), Q0_PLANAR, sigma=0.01, h=0.1, duration=1.0, axes="xy", anchor=False
    )
    assert res.t.shape == (101,)
    np.testing.assert_allclose(res.desired[0], [0.5, 0.0])
    # the tip starts off the path: the feedback h pulls the error down
    assert res.error_norm[-1] < res.error_norm[0]


@pytest.mark.parametrize(
    "name, path, q0",
    [("planar5", tk.paths.tricuspid(0.5), Q0_PLANAR), ("puma560", tk.paths.astroid(0.15), np.zeros(6))],
)
def test_backends_give_the_same_run(name, path, q0):
    robot = tk.load_robot(name)
    a = tk.plan(robot, path, q0, sigma=0.001, h=0.2)
    b = tk.plan(robot, path, q0, sigma=0.001, h=0.2, backend="kdl")
    # kinematics agree to rounding and the recurrence is stable: rounding-level differences only
    np.testing.assert_allclose(a.q, b.q, atol=1e-12, rtol=0)
    assert a.max_error == pytest.approx(b.max_error, rel=1e-6, abs=1e-15)


@pytest.mark.parametrize("startup, order", [("euler", 2), ("rk4", 4)])
def test_startup_decides_the_order_when_the_path_starts_accelerating(puma560, startup, order):
    # A circle leaves φ = 0 with non-zero speed along its tangent, so p̈(0) ≠ 0:
    # Eq. 9's O(σ²) start-up error then dominates the maximum (near t = 0),
    # while the Runge-Kutta start-up keeps Taylor's O(σ⁴).
    def run(sigma):
        return tk.plan(puma560, tk.paths.circle(0.1), np.zeros(6), sigma=sigma, h=0.2, startup=startup)

    ratio = run(0.005).max_error / run(0.0025).max_error
    assert 2 ** (order - 0.3) < ratio < 2 ** (order + 0.3)


def test_rk4_startup_leaves_the_papers_cusped_paths_alone(planar5):
    # tricuspid and astroid start at a cusp (zero velocity and acceleration): Eq. 9 is already O(σ⁴) there
    a = run_planar(planar5, 0.01, "taylor")
    b = tk.plan(planar5, tk.paths.tricuspid(a=0.5), Q0_PLANAR, sigma=0.01, h=0.15, startup="rk4")
    assert b.max_error == pytest.approx(a.max_error, rel=1e-6)
    with pytest.raises(tk.InvalidInputError, match="startup = 'rk2'"):
        tk.plan(planar5, tk.paths.tricuspid(a=0.5), Q0_PLANAR, startup="rk2")


def test_results_share_no_memory_while_any_array_of_theirs_lives(puma560):
    # plan() takes its four arrays from one block the next run may reuse once they are all
    # gone (cpp/bindings/result_pool.hpp): an array kept alone must keep its values.
    run = dict(sigma=0.01, h=0.2)
    first = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), **run)
    q, qdot = first.q, first.qdot.copy()
    del first  # q still holds the block
    other = tk.plan(puma560, tk.paths.circle(0.05), np.full(6, 0.1), **run)
    again = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), **run)
    np.testing.assert_array_equal(q, again.q)
    assert not np.shares_memory(q, other.q) and not np.shares_memory(q, again.q)
    np.testing.assert_array_equal(again.qdot, qdot)
    for a in (again.q, again.actual, again.error, again.qdot):
        assert a.flags.c_contiguous and a.flags.writeable and a.dtype == np.float64
    # a reused block carries the old run's values beyond the new run's rows: none shows
    short = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), duration=6.0, **run)
    assert short.q.shape == (601, 6) and np.isfinite(short.q).all()
    np.testing.assert_array_equal(short.q, again.q[:601])


def test_error_norm_from_the_core_is_the_norm_of_the_position_rows(puma560, planar5):
    # The core makes ‖e_k‖ and the tip in its result's block; Result computes them itself for a
    # result made another way (e.g. Result.load, a partial result): the same bits either way.
    for res in (
        tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), sigma=0.001, h=0.2),
        tk.plan(
            tk.load_robot("panda"),
            tk.paths.astroid(0.1),
            [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
            sigma=0.01,
            h=0.2,
            task=tk.PoseTask(),
        ),
        (planar := tk.plan(planar5, tk.paths.tricuspid(0.5), Q0_PLANAR, sigma=0.01, h=0.15)),
        tk.plan_samples(
            planar5, planar.desired[:, :1], planar.velocity[:, :1], Q0_PLANAR, 0.01, 0.15, axes="x"
        ),
    ):
        p = res.error.shape[1] - res.orientation_rows
        np.testing.assert_array_equal(res.error_norm, np.linalg.norm(res.error[:, :p], axis=1))
        np.testing.assert_array_equal(res.actual, res.desired + res.error[:, :p])
        assert res.max_error == res.error_norm.max()
        again = dataclasses.replace(res)  # no norm given: Result computes it
        np.testing.assert_array_equal(again.error_norm, res.error_norm)


def test_path_samples_on_kept_memory_are_each_their_own(puma560):
    # Path.sample writes into arrays on memory kept from freed ones (taylorik._core.empty_rows):
    # samples alive at once never share it, and a freed one's memory carries nothing over.
    path, t = tk.paths.astroid(0.15), np.arange(10001) * 1e-3
    first = path.sample(t)
    expected = first.position.copy()
    second = path.sample(t)
    assert not np.shares_memory(first.position, second.position)
    assert not np.shares_memory(first.position, first.velocity)
    first.position[:] = np.nan
    np.testing.assert_array_equal(second.position, expected)
    del first
    third = tk.paths.circle(0.05).sample(t)  # may reuse first's memory
    np.testing.assert_array_equal(second.position, expected)
    assert np.isfinite(third.position).all() and (third.position[:, 2] == 0).all()
    with pytest.raises(tk.InvalidInputError, match="rows must be >= 0 and cols >= 1"):
        tk._core.empty_rows(10, 0)


def test_a_result_never_shares_the_callers_samples(puma560):
    # plan_samples copies what it is given (plan()'s own fresh samples it keeps as they are)
    ref = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), sigma=0.01, h=0.2)
    desired, velocity = ref.desired.copy(), ref.velocity.copy()
    res = tk.plan_samples(puma560, desired, velocity, np.zeros(6), 0.01, 0.2)
    assert not np.shares_memory(res.desired, desired) and not np.shares_memory(res.velocity, velocity)
    desired[:] = 0.0
    np.testing.assert_array_equal(res.desired, ref.desired)
    assert type(ref.desired) is np.ndarray and type(ref.velocity) is np.ndarray


def test_a_run_pulled_onto_its_path_that_loses_it_later_warns():
    # a review's case: anchor=False, 0.224 m off at t = 0, on the path (below 1e-6 m) by
    # 1.2 s, then out of the workspace: 0.253 m at 9.51 s. Below e_0 + a tenth of the extent
    # (0.224 + 0.045 m), so a test against the start's error missed it; the rise above the
    # lowest error so far does not
    from taylorik.paper.experiments import PANDA_Q0

    panda = tk.load_robot("panda")
    line = tk.paths.line(panda.position(PANDA_Q0) + [0.1, 0, -0.2], (0.86, 0, 0.35))
    with pytest.warns(tk.TrackingWarning, match="rose .* m above its lowest so far"):
        res = tk.plan(panda, line, PANDA_Q0, anchor=False)
    assert res.error_norm[0] > 0.2 and res.error_norm.min() < 1e-6 and res.error_norm[500:].max() > 0.2
