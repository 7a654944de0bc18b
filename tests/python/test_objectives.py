"""Eq. 3's null-space objectives (taylorik.objectives) through plan() and Stepper.

q_{k+1} = Σ c_j q_{k−j} + J⁺(bσṗ_k − h e_k) + bσ(I − J⁺J)u_k: the objectives choose u, the
projector keeps it off the task, so each must do its job (less drift, limits held, obstacles
cleared, manipulability raised) while the tracking error keeps the formula's O(σ⁴).

Every number quoted in a comment was measured with this build (GCC, Release, x86-64); the
assertions leave the room each comment says. All runs are σ ≥ 0.005 and take a few ms.

Orders are the least-squares slope of log(max error) against log σ over σ = 0.02, 0.01, 0.005.
"""

import math
import re

import numpy as np
import pytest

import taylorik as tk
from taylorik.paper.experiments import PANDA_Q0, five_link, puma560
from taylorik.objectives import Custom, JointLimits, Manipulability, Obstacles, RepetitiveMotion

SIGMAS = (0.02, 0.01, 0.005)
CIRCLE = tk.paths.circle(0.1)


def slope(errors, sigmas=SIGMAS):
    return float(np.polyfit(np.log(sigmas), np.log(errors), 1)[0])


def drift(res):
    """‖q_N − q_0‖ (rad): how far a closed path leaves the joints from where they started."""
    return float(np.linalg.norm(res.q[-1] - res.q[0]))


@pytest.fixture(scope="module")
def panda():
    return tk.load_robot("panda")


def circle(robot, sigma=0.01, q0=PANDA_Q0, **options):
    """The Panda circle (r = 0.1 m, T = 10 s) with an rk4 start-up (the circle starts with a
    non-zero acceleration: Eq. 9's start-up would cap the order at 2)."""
    return tk.plan(robot, CIRCLE, q0, sigma=sigma, h=0.2, startup="rk4", **options)


@pytest.fixture(scope="module")
def panda_free(panda):
    """The u = 0 Panda circle at σ = 0.01."""
    return circle(panda)


def with_limits(robot, limits):
    """``robot`` rebuilt from its bundled URDF text with the limits of the joints in
    ``limits`` ({joint: (lower or None, upper or None)}) replaced."""
    with open(robot.source) as fh:
        xml = fh.read()
    for joint, (lower, upper) in limits.items():
        block = re.compile(r'(<joint name="%s".*?<limit )([^>]*?)(/?>)' % re.escape(joint), re.S)

        def edit(m):
            attrs = m.group(2)
            for key, value in (("lower", lower), ("upper", upper)):
                if value is not None:
                    attrs, n = re.subn(r'%s="[^"]*"' % key, '%s="%s"' % (key, repr(float(value))), attrs)
                    assert n == 1
            return m.group(1) + attrs + m.group(3)

        xml, n = block.subn(edit, xml, count=1)
        assert n == 1, joint
    return tk.Robot.from_urdf_string(xml, robot.base, robot.tip)


# ---- 1. RepetitiveMotion ---------------------------------------------------------------------


def test_repetitive_motion_five_link_tricuspid():
    setup = five_link(sigma=0.01, h=0.15)
    free = setup.run()
    held = setup.run(objectives=[RepetitiveMotion(gain=5.0)])
    # measured: drift 4.24e-3 -> 1.25e-5 rad (339x); max error 4.955e-7 -> 5.013e-7 m (+1.2%)
    assert drift(free) > 1e-3
    assert drift(held) <= drift(free) / 100
    assert abs(held.max_error - free.max_error) <= 0.10 * free.max_error
    assert held.objectives == ("RepetitiveMotion(gain=5)",)


def test_repetitive_motion_panda_circle(panda, panda_free):
    held5 = circle(panda, objectives=[RepetitiveMotion(gain=5.0)])
    held1 = circle(panda, objectives=[RepetitiveMotion(gain=1.0)])
    # measured: drift 0.356 rad with u = 0 -> 1.04e-6 rad at gain 5 (3e5x), 3.0e-3 at gain 1
    assert drift(panda_free) > 0.3
    assert drift(held5) <= drift(panda_free) / 100
    # The error does grow: measured max error 1.113e-8 -> 1.600e-8 m (+44%) at gain 5 and
    # 1.404e-8 m (+26%) at gain 1 (1.436 at gain 20: it saturates, the trajectory tends to the
    # one with (I − J⁺J)(q − q0) = 0). It is the exact Eq. 3 trajectory's own O(σ⁴) constant,
    # not the step's (next test). Asserted: it grows less than 2x, and less at the lower gain.
    grow5 = held5.max_error / panda_free.max_error
    grow1 = held1.max_error / panda_free.max_error
    print(f"\nPanda circle: max error x{grow5:.3f} at gain 5, x{grow1:.3f} at gain 1")
    assert 1.0 < grow1 < grow5 < 2.0


def eq3_trajectory(robot, path, q0, objectives, sigma, h, formula):
    """The continuous Eq. 3, q̇ = J⁺(ṗ − μe) + (I − J⁺J)u with the scheme's μ = h/(bσ), by DOP853
    (rtol 1e-12) on the anchored path: (t_k, q(t_k), q̇(t_k))."""
    from scipy.integrate import solve_ivp

    mu = h / (formula.b * sigma)
    shift = robot.position(q0) - path.sample(np.zeros(1), orientation=False).position[0]

    def rate(t, q):
        s = path.sample(np.atleast_1d(t), orientation=False)
        J = robot.jacobian(q)[:3]
        pinv = J.T @ np.linalg.inv(J @ J.T)
        u = sum((-obj.gain * (q - q0) for obj in objectives), np.zeros_like(q))
        return pinv @ (s.velocity[0] - mu * (robot.position(q) - s.position[0] - shift)) + u - pinv @ (J @ u)

    sol = solve_ivp(rate, (0, path.duration), q0, method="DOP853", rtol=1e-12, atol=1e-13, dense_output=True)
    t = np.arange(round(path.duration / sigma) + 1) * sigma
    q = sol.sol(t).T
    return t, q, np.array([rate(tk_, qk) for tk_, qk in zip(t, q)])


def task_residual(robot, q, qdot, sigma, formula):
    """max_k ‖J(q_k) τ_k‖ for the formula's residual on the exact trajectory,
    τ_k = q(t_{k+1}) − Σ c_j q(t_{k−j}) − bσ q̇(t_k) (= 0.625 σ⁴ q⁽⁴⁾ + … for "taylor")."""
    c, s = np.asarray(formula.c), len(formula.c)
    worst = 0.0
    for k in range(s - 1, len(q) - 1):
        tau = q[k + 1] - sum(c[j] * q[k - j] for j in range(s)) - formula.b * sigma * qdot[k]
        worst = max(worst, float(np.linalg.norm(robot.jacobian(q[k])[:3] @ tau)))
    return worst


def test_repetitive_motion_panda_circle_error_is_the_exact_trajectorys(panda, panda_free):
    # Why the x-y circle's error grows: with the error feedback the task error settles at
    # ≈ ‖J τ‖/h, τ the formula's residual on the exact Eq. 3 joint trajectory. That bound,
    # computed from DOP853 alone (no step of the scheme), predicts both runs' error and the
    # growth: the trajectory that comes back has a larger task-projected q⁽⁴⁾ (measured
    # max ‖J q⁽⁴⁾‖ 0.367 -> 0.531, ×1.446; for Euler ‖J q̈‖ ×1.157 against an error ×1.158,
    # for taylor5 ‖J q⁽⁵⁾‖ ×1.63 against ×1.60). So no other way of putting the same u into
    # the step changes the leading error; only the gain (or the objective) does.
    sigma, h, formula = 0.01, 0.2, tk.formulas.get("taylor")
    held = circle(panda, objectives=[RepetitiveMotion(gain=5.0)])
    bound = {}
    for name, objectives in (("free", []), ("held", [RepetitiveMotion(gain=5.0)])):
        t, q, qdot = eq3_trajectory(panda, CIRCLE, np.asarray(PANDA_Q0), objectives, sigma, h, formula)
        bound[name] = task_residual(panda, q, qdot, sigma, formula) / h
    # measured ‖Jτ‖/h 1.146e-8 and 1.661e-8 m against the runs' 1.113e-8 and 1.600e-8 m
    assert panda_free.max_error == pytest.approx(bound["free"], rel=0.05)
    assert held.max_error == pytest.approx(bound["held"], rel=0.05)
    # measured ×1.450 predicted, ×1.437 run
    assert bound["held"] / bound["free"] > 1.3
    assert held.max_error / panda_free.max_error == pytest.approx(bound["held"] / bound["free"], rel=0.03)


def test_rk4_start_up_integrates_eq3_with_the_objective(panda):
    # The rk4 start-up's stages carry (I − J⁺J)u too: its rows are the classical RK4 of Eq. 3
    # (Eq. 9's gain μ = h/σ, the desired motion between samples by the cubic Hermite
    # interpolant). A home off q0 (0.1 rad along the null space) makes u O(1) from the start.
    sigma, h, gain = 0.01, 0.2, 5.0
    q0 = np.asarray(PANDA_Q0)
    J = panda.jacobian(q0)[:3]
    home = q0 + 0.1 * np.linalg.svd(J)[2][-1]
    res = circle(panda, objectives=[RepetitiveMotion(q_home=home, gain=gain)])
    free = circle(panda)
    s = CIRCLE.sample(np.arange(5) * sigma, orientation=False)
    p, v = s.position + panda.position(q0) - s.position[0], s.velocity

    def rate(q, p, v):
        J = panda.jacobian(q)[:3]
        pinv = J.T @ np.linalg.inv(J @ J.T)
        u = -gain * (q - home)
        return pinv @ (v - h / sigma * (panda.position(q) - p)) + u - pinv @ (J @ u)

    q = q0.copy()
    for k in range(4):  # "taylor" has 5 past values: 4 start-up steps
        pm = (p[k] + p[k + 1]) / 2 + sigma / 8 * (v[k] - v[k + 1])
        vm = 1.5 / sigma * (p[k + 1] - p[k]) - (v[k] + v[k + 1]) / 4
        k1 = rate(q, p[k], v[k])
        k2 = rate(q + sigma / 2 * k1, pm, vm)
        k3 = rate(q + sigma / 2 * k2, pm, vm)
        k4 = rate(q + sigma * k3, p[k + 1], v[k + 1])
        q = q + sigma / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        # measured: agreement ≤ 2.3e-16 rad, while u moves row k from the u = 0 run's by 4.9e-3·k rad
        assert np.abs(res.q[k + 1] - q).max() < 1e-13
        assert np.abs(res.q[k + 1] - free.q[k + 1]).max() > 3e-3 * (k + 1)


@pytest.mark.parametrize(
    "path",
    [tk.paths.astroid(0.1), tk.paths.circle(0.1, normal=(0, 1, 0))],
    ids=["astroid a=0.1 m", "circle in x-z"],
)
def test_repetitive_motion_panda_other_closed_paths_keep_the_error(panda, path):
    # The x-y circle's +44% is that joint motion's O(σ⁴) constant (the ratio stays 1.42-1.45
    # from σ = 0.02 to 0.005 s), not the objective's rule: on these closed paths the same
    # gain leaves the error where it was. measured: astroid drift 0.129 -> 1.2e-6 rad, error
    # 7.003e-8 -> 7.009e-8 m; x-z circle 0.118 -> 1.7e-6 rad, 1.223e-8 -> 1.237e-8 m.
    run = dict(sigma=0.01, h=0.2, startup="rk4")
    free = tk.plan(panda, path, PANDA_Q0, **run)
    held = tk.plan(panda, path, PANDA_Q0, objectives=[RepetitiveMotion(gain=5.0)], **run)
    assert drift(free) > 0.05
    assert drift(held) <= drift(free) / 100
    assert abs(held.max_error - free.max_error) <= 0.10 * free.max_error


def test_repetitive_motion_keeps_the_order(panda):
    errors = [circle(panda, s, objectives=[RepetitiveMotion(gain=5.0)]).max_error for s in SIGMAS]
    # measured 3.918 (pairwise 3.87, 3.96; u = 0: 3.93): O(σ⁴) kept
    assert slope(errors) == pytest.approx(4.0, abs=0.2), errors


def test_repetitive_motion_on_the_puma_changes_nothing_that_matters():
    setup = puma560(sigma=0.01)
    free = setup.run()
    held = setup.run(objectives=[RepetitiveMotion(gain=5.0)])
    # The PUMA's u = 0 run already comes back: drift 9.65e-9 rad. The three wrist joints do
    # not move the wrist centre, and they never move, so q − q0 has no null-space part to
    # remove: measured drift and max error equal to 10 digits.
    assert drift(free) < 1e-7
    assert drift(held) <= drift(free) * (1 + 1e-6)
    assert held.max_error == pytest.approx(free.max_error, rel=0.01)


def test_repetitive_motion_on_the_puma_with_a_tool():
    # A 0.1 m tool moves the tip off the wrist centre: the wrist joints now move the tip,
    # the position task has a null space that J⁺'s motion leaves uncorrected, and u = 0 drifts.
    setup = puma560(sigma=0.01)
    setup = setup.replace(robot=setup.robot.with_tool([0, 0, 0.1]))
    free = setup.run()
    held = setup.run(objectives=[RepetitiveMotion(gain=5.0)])
    # measured: drift 1.37e-2 -> 7.6e-8 rad (1.8e5x); max error 1.406e-7 -> 1.405e-7 m
    assert drift(free) > 1e-3
    assert drift(held) <= drift(free) / 100
    assert abs(held.max_error - free.max_error) <= 0.10 * free.max_error


# ---- 2. JointLimits --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tight_panda(panda, panda_free):
    """The Panda with panda_joint2's lower limit at q0 − half of its u = 0 excursion below q0
    (measured excursion 0.638 rad: the limit sits at −1.1044 rad, the u = 0 run reaches −1.423)."""
    excursion = PANDA_Q0[1] - panda_free.q[:, 1].min()
    assert excursion > 0.3
    return with_limits(panda, {"panda_joint2": (PANDA_Q0[1] - excursion / 2, None)})


def test_tightened_limit_is_crossed_without_the_objective(tight_panda):
    free = circle(tight_panda)
    # measured: panda_joint2 outside from 3.57 s to 6.62 s, by up to 0.319 rad
    assert set(free.limit_violations) == {"panda_joint2"}


def test_joint_limits_hold_and_keep_the_order(tight_panda):
    errors = []
    for s in SIGMAS:
        res = circle(tight_panda, s, objectives=[JointLimits()])
        assert res.limit_violations == {}, s
        # the smooth push alone keeps it off the limit: measured closest 0.0625 rad above it
        assert res.q[:, 1].min() > tight_panda.lower[1]
        errors.append(res.max_error)
    # measured 3.857 (pairwise 3.79, 3.92, and 3.98 on to σ = 0.0025): the cubic ramp of the
    # push (C² at the margin) keeps q(t) smooth enough for O(σ⁴)
    assert slope(errors) == pytest.approx(4.0, abs=0.2), errors


def test_hard_saturation_alone_never_crosses(tight_panda):
    lower = tight_panda.lower[1]
    errors = []
    for s in SIGMAS:
        res = circle(tight_panda, s, objectives=[JointLimits(margin=0.0)])
        assert res.limit_violations == {}, s
        assert res.q[:, 1].min() >= lower
        # the joint sits exactly on the limit while saturated (measured 79, 157, 313 rows)
        assert np.count_nonzero(res.q[:, 1] == lower) > 0.5 / s
        errors.append(res.max_error)
    # Not asserted: with no push the saturation puts a kink in q(t) (q̇ of joint 2 jumps to 0
    # where it reaches the limit), and the order drops: measured max errors 9.33e-6, 1.72e-6,
    # 7.40e-7 m, pairwise slopes 2.44, 1.22 (2.12 on to σ = 0.0025; fit 1.83), about O(σ²).
    print(f"\nJointLimits(margin=0): max errors {errors}, slope {slope(errors):.2f}")
    assert max(errors) < 1e-4  # the task is still held (u = 0: 1.1e-8)


@pytest.fixture(scope="module")
def caged_planar5():
    """planar5 with every joint limited to q0 ± 0.05 rad: the tricuspid (a = 0.5 m) needs far
    more, so saturation runs out of joints and the 2-row task cannot be held."""
    setup = five_link(sigma=0.01, h=0.15)
    robot = setup.robot
    caged = with_limits(robot, {name: (q - 0.05, q + 0.05) for name, q in zip(robot.joint_names, setup.q0)})
    np.testing.assert_allclose(caged.upper - caged.lower, 0.1, rtol=1e-12)
    return setup.replace(robot=caged)


def test_infeasible_limits_stop_naming_joint_and_time(caged_planar5):
    with pytest.raises(tk.JointLimitError) as info:
        caged_planar5.run(objectives=[JointLimits()])
    exc = info.value
    # measured: joint 'joint4' at step 88 (t = 0.88 s)
    message = str(exc)
    named = re.search(r"joint '([^']+)' reaches its limit", message)
    assert named and named.group(1) in caged_planar5.robot.joint_names, message
    assert f"step {exc.step} (t = {exc.step * 0.01:g} s)" in message
    assert isinstance(exc.partial, tk.Result)
    assert exc.partial.q.shape == (exc.step + 1, 5)
    assert exc.partial.limit_violations == {}


def test_infeasible_limits_relaxed_complete_inside(caged_planar5):
    # "relax" gives up the task, so the error grows far past the default divergence guard
    # (measured 1.004 m at 2.39 s with max_error_growth = 1): raise it to let the run finish.
    # The run completes, and plan() says the path was lost (TrackingWarning).
    with pytest.warns(tk.TrackingWarning, match="lost its path"):
        res = caged_planar5.run(objectives=[JointLimits(infeasible="relax")], max_error_growth=10.0)
    assert res.q.shape[0] == 1001
    assert res.limit_violations == {}
    assert res.max_error > 0.1  # measured 2.51 m: the task was indeed given up


@pytest.mark.parametrize("damping", [1e-3, 1e-2])
def test_infeasible_limits_stop_also_when_damped(caged_planar5, damping):
    """LIBRARY BUG (fails): with damping λ > 0, infeasible="stop" never stops. saturate()
    (cpp/src/stepper.cpp) tests the rank of J W through det(J W Jᵀ + λ² I) > 1e-12·scale^M,
    after λ² I is added: λ² I alone passes it, so a task that cannot be held is given up
    silently, as with "relax" (measured: the run completes with max error 2.51 m, the error
    passing 1 mm at 0.84 s, where the undamped run stops at 0.88 s)."""
    with pytest.raises(tk.JointLimitError, match="reaches its limit"):
        caged_planar5.run(objectives=[JointLimits()], damping=damping, max_error_growth=10.0)


# ---- 3. Obstacles ----------------------------------------------------------------------------

RADIUS = 0.05


@pytest.fixture(scope="module")
def sphere(panda, panda_free):
    """A sphere of radius 0.05 m centred on the middle of the elbow segment (link3 -> link4
    origins, the segment the Obstacles model takes between those joints) at mid-run of the u = 0
    circle: measured clearance 0.108 m at q0, −0.05 m (the sphere swallows the link) at 5 s."""
    mid = len(panda_free.t) // 2
    links = panda.link_positions(panda_free.q[mid])
    return 0.5 * (links[3] + links[4])


def test_sphere_is_hit_without_the_objective(panda, panda_free, sphere):
    probe = Obstacles([(sphere, RADIUS)])
    assert probe.clearance(panda, PANDA_Q0) > 0.1
    assert np.min(probe.clearances(panda, panda_free.q)) < 0
    assert np.min(probe.clearances(panda, panda_free.q)) == pytest.approx(-RADIUS, abs=1e-9)


def test_obstacle_is_cleared_and_the_order_kept(panda, sphere):
    errors = []
    for s in SIGMAS:
        # gain 0.5: gain 1 pushes panda_joint6 0.065 rad past its limit (measured)
        res = circle(panda, s, objectives=[Obstacles([(sphere, RADIUS)], margin=0.05, gain=0.5)])
        # the criterion: distance ≥ radius + margin at every sample. The push rises
        # from 0 at margin + influence and grows without bound at the margin (a barrier)
        assert res.min_clearance >= 0.05, (s, res.min_clearance)
        assert res.min_clearance == pytest.approx(
            np.min(Obstacles([(sphere, RADIUS)]).clearances(panda, res.q)), abs=1e-15
        )
        assert res.limit_violations == {}
        errors.append(res.max_error)
    # measured 3.94; min clearance 0.083 m >= the 0.05 m margin
    assert slope(errors) == pytest.approx(4.0, abs=0.3), errors


@pytest.mark.parametrize(
    "spheres, match",
    [
        ([((0.5, 0.5, 0.5), 0.0)], r"spheres\[0\] has radius 0"),
        ([((0.5, 0.5, 0.5), 0.1), ((0.5, 0.5, 0.5), -0.1)], r"spheres\[1\] has radius -0.1"),
        ([((0.5, np.nan, 0.5), 0.1)], r"spheres\[0\] has a non-finite centre"),
        ([((0.5, 0.5, np.inf), 0.1)], r"spheres\[0\] has a non-finite centre"),
        ([((0.5, 0.5), 0.1)], r"spheres\[0\] has a centre of shape \(2,\)"),
        ([(0.5, 0.5, 0.5)], r"spheres\[0\] must be \(center, radius\)"),
    ],
)
def test_obstacles_bad_spheres(spheres, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        Obstacles(spheres)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"margin": -0.01}, "margin = -0.01"),
        ({"gain": -1.0}, "gain = -1"),
        ({"link_radius": -0.01}, "link_radius = -0.01"),
        ({"influence": 0.0}, "influence = 0"),
    ],
)
def test_obstacles_bad_parameters(kwargs, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        Obstacles([((0.5, 0.5, 0.5), 0.1)], **kwargs)


def test_arm_inside_an_obstacle_at_q0(panda):
    elbow = panda.link_positions(PANDA_Q0)[4]
    with pytest.raises(tk.InvalidInputError, match="the arm at q0 is inside an obstacle"):
        circle(panda, objectives=[Obstacles([(elbow, 0.05)])])


# ---- 4. Manipulability -----------------------------------------------------------------------


def test_manipulability_raises_the_smallest_singular_value(panda, panda_free):
    res = circle(panda, objectives=[Manipulability(gain=1.0)])
    # measured 0.23577 (u = 0) -> 0.23679 at gain 1 (0.23963 at gain 5); max error unchanged
    # to 4 digits (1.1131e-8 vs 1.1130e-8 m)
    assert res.min_singular_value > panda_free.min_singular_value + 5e-4
    assert res.max_error < 1.1 * panda_free.max_error


@pytest.mark.parametrize("name", ["panda", "puma560", "ur5"])
def test_manipulability_value_is_sqrt_det_j_jt(name, rng):
    robot = tk.load_robot(name)
    checked = 0
    while checked < 10:
        q = rng.uniform(np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi))
        J = robot.jacobian(q)
        for orientation, rows in ((False, 3), (True, 6)):
            s = np.linalg.svd(J[:rows], compute_uv=False)
            # Away from singular configurations only: both sides are determinants of the same
            # Gram matrix, with an absolute rounding error ~ε·σ_max^(2·rows), which relative to
            # a small w = Πσ_i is large (measured up to 3e-7 on the UR5's 6 rows near a
            # singularity). With σ_min/σ_max > 0.05 the worst over 2000 draws per arm: 2.4e-14.
            if s[-1] < 0.05 * s[0]:
                continue
            want = math.sqrt(np.linalg.det(J[:rows] @ J[:rows].T))
            got = Manipulability(orientation=orientation).value(robot, q)
            assert got == pytest.approx(want, rel=1e-12), (name, orientation, q)
            checked += 1


# ---- 5. Custom -------------------------------------------------------------------------------


def test_custom_matches_repetitive_motion(panda):
    q0 = PANDA_Q0.copy()
    built_in = circle(panda, objectives=[RepetitiveMotion(gain=5.0)])
    custom = circle(panda, objectives=[Custom(lambda q, t: -5 * (q - q0))])
    # the same arithmetic in the same order: measured identical bit for bit
    np.testing.assert_allclose(custom.q, built_in.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(custom.error, built_in.error, rtol=0, atol=1e-12)
    assert custom.objectives == ("Custom(<lambda>)",)


@pytest.mark.parametrize(
    "fn, problem",
    [
        (lambda q, t: np.zeros(3), r"it returned shape \(3,\), expected \(7,\)"),
        (lambda q, t: np.zeros((7, 1)), r"it returned shape \(7, 1\), expected \(7,\)"),
        (lambda q, t: np.full(7, np.nan) if t > 2.0 else np.zeros(7), "it returned a non-finite value"),
        (lambda q, t: 1 / 0, "it raised ZeroDivisionError"),
    ],
)
def test_custom_gone_wrong_is_a_divergence_naming_it(panda, fn, problem):
    obj = Custom(fn, name="my_objective")
    with pytest.raises(tk.DivergenceError) as info:
        circle(panda, objectives=[obj])
    exc = info.value
    assert "my_objective" in str(exc)
    assert re.search(problem, str(exc)), str(exc)  # in the message itself, not in a note
    assert "Likely causes" not in str(exc)  # the path's hints are not about an objective's failure
    assert isinstance(exc.partial, tk.Result)
    assert exc.partial.q.shape[0] == exc.step + 1
    assert np.all(np.isfinite(exc.partial.q))


def test_custom_problem_is_not_carried_into_a_later_run(caged_planar5):
    """A Custom that misbehaved in one run leaves no note on the next run's failure.

    Each run records what fn did wrong afresh (Custom._bind), so a later run
    with the same Custom that fails for another reason does not get the old note
    ": it raised RuntimeError: boom" (planner.plan_samples adds it to the message)."""
    bad = {"now": True}

    def fn(q, t):
        if bad["now"]:
            raise RuntimeError("boom")
        return np.zeros(5)

    probe = Custom(fn, name="probe")
    with pytest.raises(tk.DivergenceError):
        caged_planar5.run(objectives=[probe])
    bad["now"] = False
    with pytest.raises(tk.JointLimitError) as info:
        caged_planar5.run(objectives=[probe, JointLimits()])
    assert "probe" not in str(info.value)
    assert not any("probe" in note for note in getattr(info.value, "__notes__", [])), info.value.__notes__


# ---- 6. Bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: RepetitiveMotion(gain=-1.0), "RepetitiveMotion: gain = -1"),
        (lambda: RepetitiveMotion(gain=np.inf), "RepetitiveMotion: gain = inf"),
        (lambda: RepetitiveMotion(q_home=np.full(7, np.nan)), "q_home must be finite"),
        (lambda: RepetitiveMotion(q_home=np.zeros((7, 1))), "q_home must be a vector"),
        (lambda: JointLimits(gain=-1.0), "JointLimits: gain = -1"),
        (lambda: JointLimits(margin=-0.1), "JointLimits: margin = -0.1"),
        (lambda: JointLimits(infeasible="x"), "infeasible = 'x'"),
        (lambda: Manipulability(gain=-1.0), "Manipulability: gain = -1"),
        (lambda: Custom(3), "Custom needs a callable"),
    ],
)
def test_bad_objective_parameters(make, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        make()


@pytest.mark.parametrize(
    "objectives, match",
    [
        ([RepetitiveMotion(q_home=np.zeros(3))], "q_home has 3 entries; this robot has dof = 7"),
        (
            [RepetitiveMotion(q_home=np.r_[PANDA_Q0[:3], -3.5, PANDA_Q0[4:]])],
            r"q_home\[3\] = -3.5 is outside joint 'panda_joint4'",
        ),
        ([3], r"objectives\[0\] is 3"),
        ([RepetitiveMotion(), "JointLimits"], r"objectives\[1\] is 'JointLimits'"),
    ],
)
def test_bad_objectives_for_the_run(panda, objectives, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        circle(panda, objectives=objectives)
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.Stepper(panda, PANDA_Q0, 0.01, 0.2, objectives=objectives)


def test_q0_outside_the_limits_with_joint_limits(tight_panda):
    # a q0 inside the URDF's range but outside tight_panda's tightened joint 2
    q0 = PANDA_Q0.copy()
    q0[1] = tight_panda.lower[1] - 0.1
    with pytest.raises(tk.InvalidInputError, match="panda_joint2"):
        circle(tight_panda, q0=q0, objectives=[JointLimits()])


# ---- 7. Stepper ------------------------------------------------------------------------------


@pytest.mark.parametrize("label", ["repetitive", "limits", "obstacle", "manipulability", "all", "custom"])
def test_stepper_gives_plans_rows_bit_for_bit(label, tight_panda, sphere):
    q0 = PANDA_Q0.copy()
    objectives = {
        "repetitive": [RepetitiveMotion(gain=5.0)],
        "limits": [JointLimits(margin=0.0)],  # saturated steps: the SNS path
        "obstacle": [Obstacles([(sphere, RADIUS)], margin=0.1, gain=5.0)],
        "manipulability": [Manipulability(gain=1.0)],
        "all": [
            RepetitiveMotion(gain=1.0),
            JointLimits(),
            Obstacles([(sphere, RADIUS)], margin=0.1, gain=5.0),
            Manipulability(gain=1.0),
        ],
        "custom": [Custom(lambda q, t: -5 * (q - q0))],
    }[label]
    res = tk.plan(
        tight_panda,
        CIRCLE,
        q0,
        sigma=0.02,
        h=0.2,
        task=tk.PositionTask("xyz"),
        startup="euler",
        objectives=objectives,
    )
    st = tk.Stepper(
        tight_panda, q0, 0.02, 0.2, task=tk.PositionTask("xyz"), startup="euler", objectives=objectives
    )
    N = len(res.t) - 1
    q = np.empty((N + 1, 7))
    e = np.empty((N, 3))
    q[0] = q0
    for k in range(N):
        q[k + 1] = st.step(res.desired[k], res.velocity[k])
        e[k] = st.error
    np.testing.assert_array_equal(q, res.q)
    np.testing.assert_array_equal(e, res.error[:N])
    if label == "limits":
        assert np.count_nonzero(res.q[:, 1] == tight_panda.lower[1]) > 10


def test_one_objective_need_not_be_in_a_list(panda):
    res = circle(panda, objectives=RepetitiveMotion(gain=5.0))
    assert res.objectives == ("RepetitiveMotion(gain=5)",)
