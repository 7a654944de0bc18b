"""plan() and plan_samples(): what they accept and what they keep, the InvalidInputError
naming the parameter for what they refuse, and how a run that fails stops."""

import pickle

import numpy as np
import pytest

import taylorik as tk
from taylorik.paper import experiments


def test_duration_not_a_whole_number_of_sigma_is_covered():
    setup = experiments.puma560(sigma=0.01, h=0.2)
    res = setup.run(duration=1.005)
    assert res.t[-1] >= 1.005 - 1e-12 and res.t[-1] < 1.005 + 0.01
    assert len(setup.run(duration=1.0).t) == 101  # a whole number: no extra sample


def test_zero_dimensional_arrays_are_numbers():
    setup = experiments.puma560(sigma=0.01, h=0.2)
    res = tk.plan(
        setup.robot, setup.path, setup.q0, sigma=np.array(0.01), h=np.array(0.2), duration=np.array(1.0)
    )
    assert res.sigma == 0.01 and res.h == 0.2 and len(res.t) == 101
    with pytest.raises(tk.InvalidInputError, match="sigma must be a real number"):
        tk.plan(setup.robot, setup.path, setup.q0, sigma=np.array([0.01, 0.02]))


def test_result_does_not_alias_the_callers_samples(puma560):
    ref = experiments.puma560(sigma=0.01, h=0.2).run(duration=1.0)
    desired, velocity = ref.desired.copy(), ref.velocity.copy()
    res = tk.plan_samples(puma560, desired, velocity, np.zeros(6), 0.01, 0.2)
    desired[:] = 0.0
    velocity[:] = 0.0
    np.testing.assert_array_equal(res.desired, ref.desired)
    np.testing.assert_array_equal(res.velocity, ref.velocity)


def test_singularity_error_carries_the_partial_result(planar5):
    # stretched out: the x row of the Jacobian vanishes at q0
    with pytest.raises(tk.SingularityError) as info:
        tk.plan(planar5, tk.paths.tricuspid(0.1), np.zeros(5), sigma=0.01, h=0.15)
    partial = info.value.partial
    assert isinstance(partial, tk.Result)
    assert len(partial.t) == info.value.step + 1
    np.testing.assert_array_equal(partial.q[0], np.zeros(5))


def test_custom_formula_pickles():
    f = tk.Formula("mine", [1.5, -0.5], 2.0)
    g = pickle.loads(pickle.dumps(f))
    assert (g.name, list(g.c), g.b, g.order) == ("mine", [1.5, -0.5], 2.0, f.order)
    t = pickle.loads(pickle.dumps(tk.formula("taylor")))
    assert t.order == 4 and t.convergent_h == tk.formula("taylor").convergent_h


def test_last_sample_is_watched_for_singularity(planar5):
    # joints q(t) = q0 (1 - s(t)) into the stretched-out pose at t = T: the
    # last sample is the most singular, and the result must report it
    q0, sigma, T = np.full(5, 0.3), 0.01, 2.0
    t = np.arange(int(round(T / sigma)) + 1) * sigma
    u = t / T
    s, ds = u * u * (3 - 2 * u), 6 * u * (1 - u) / T
    qs = q0[None, :] * (1 - s[:, None])
    p = np.array([planar5.position(q)[:2] for q in qs])
    v = np.array([planar5.jacobian(q)[:2] @ (-q0 * d) for q, d in zip(qs, ds)])
    res = tk.plan_samples(planar5, p, v, q0, sigma, 0.15, axes="xy", damping=1e-3)
    last = np.linalg.svd(planar5.jacobian(res.q[-1])[:2], compute_uv=False).min()
    assert res.min_singular_time == pytest.approx(t[-1])
    assert res.min_singular_value == pytest.approx(last, abs=1e-12)


def test_refined_start_up_is_the_finer_runs_values_at_the_coarse_instants(puma560):
    path, q0, sigma = tk.paths.circle(0.1), np.zeros(6), 0.01
    res = tk.plan(puma560, path, q0, sigma=sigma, h=0.2, scheme="taylor7", duration=1.0)
    assert res.scheme == "taylor7"  # order 7: plan()'s default start-up is the refined one
    fine = tk.plan(puma560, path, q0, sigma=sigma / 16, h=0.2, scheme="taylor7", duration=0.11, startup="rk4")
    # rows 1 … s−1 are the finer run's rows 16, 32, …, bit for bit (plan_samples copies them)
    np.testing.assert_array_equal(res.q[1:11], fine.q[16:176:16])
    rk4 = tk.plan(puma560, path, q0, sigma=sigma, h=0.2, scheme="taylor7", duration=1.0, startup="rk4")
    assert res.max_error < rk4.max_error / 10  # the circle starts accelerating: rk4's O(σ⁴) start shows


@pytest.mark.parametrize(
    "start_up, match",
    [
        (np.zeros((3, 6)), r"start_up has shape \(3, 6\); expected \(4, 6\)"),
        (np.full((4, 6), np.nan), "start_up row 0"),
        ("rows", "start_up must be an array of numbers"),
    ],
)
def test_bad_start_up_rows_are_refused(puma560, start_up, match):
    s = experiments.puma560()
    res = s.run(duration=0.1)
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.plan_samples(puma560, res.desired, res.velocity, np.zeros(6), 0.01, 0.2, start_up=start_up)


def test_unknown_startup_lists_the_accepted(puma560):
    with pytest.raises(tk.InvalidInputError, match="accepted are 'euler' .*, 'rk4' and 'refined'"):
        tk.plan(puma560, tk.paths.circle(0.1), np.zeros(6), startup="rk2")


# ---- bad arguments: an InvalidInputError naming the parameter ------------------------


Q0 = np.full(5, np.pi / 18)


def bad_plan(planar5, **kw):
    args = dict(robot=planar5, path=tk.paths.tricuspid(0.5), q0=Q0, sigma=0.01, h=0.15)
    args.update(kw)
    return tk.plan(**args)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(sigma=0), "sigma = 0 s: must be > 0"),
        (dict(sigma=-0.1), "sigma = -0.1 s: must be > 0"),
        (dict(sigma=np.nan), "sigma = nan s: must be finite"),
        (dict(sigma=np.inf), "sigma = inf s: must be finite"),
        (dict(sigma="0.01"), "sigma must be a real number"),
        (dict(sigma=1.0, duration=3.0), "gives 3 steps; formula 'taylor' needs at least 5"),
        (dict(sigma=1e-15), r"would need about .* GiB, more than this machine's"),
        (dict(h=0.7), r"h = 0.7: formula 'taylor' converges only for 0 < h < 0.666667"),
        (dict(h=0.0), "converges only for 0 < h"),
        (dict(h=2.5, scheme="euler"), "formula 'euler' converges only for 0 < h < 2"),
        (dict(h=np.nan), "h = nan : must be finite"),
        (dict(scheme="rk4"), "formula 'rk4' is unknown; the built-in ones are 'euler', 'taylor'"),
        (dict(scheme=3), "scheme must be"),
        (dict(q0=np.zeros(6)), r"q0 has shape \(6,\); expected \(5,\)"),
        (dict(axes="xq"), "axes entry 'q' is not one of"),
        (dict(axes="xx"), "distinct"),
        (dict(axes=""), "distinct"),
        (dict(duration=-1.0), "duration = -1.0 s: must be > 0"),
        (dict(damping=-0.1), "damping = -0.1 m: must be finite and >= 0"),
        (dict(singular_threshold=np.nan), "singular_threshold = nan"),
        (dict(robot="planar5"), "robot must be a taylorik.Robot"),
        (dict(path=lambda t: t), "path must be a taylorik.paths.Path"),
    ],
)
def test_bad_plan_arguments_name_the_parameter(planar5, kw, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        bad_plan(planar5, **kw)


def test_startup_of_another_type_is_invalid_input(planar5):
    with pytest.raises(tk.InvalidInputError, match="startup = 3"):
        bad_plan(planar5, startup=3)


def test_h_outside_the_interval_runs_when_opted_out(planar5):
    with pytest.raises(tk.DivergenceError):
        bad_plan(planar5, h=0.9, check_h=False)


def test_bad_path_values_and_path_parameters_are_refused(planar5):
    nan_path = tk.paths.Path("nan", lambda p: np.full((p.size, 3), np.nan), lambda p: np.zeros((p.size, 3)))
    with pytest.raises(tk.InvalidInputError, match="desired row 0 .* non-finite"):
        bad_plan(planar5, path=nan_path)
    flat = tk.paths.Path("flat", lambda p: np.zeros((p.size, 2)), lambda p: np.zeros((p.size, 2)))
    with pytest.raises(tk.InvalidInputError, match=r"path 'flat': its position gave shape \(1001, 2\)"):
        bad_plan(planar5, path=flat)
    with pytest.raises(tk.InvalidInputError, match="period = 0 s"):
        tk.paths.circle(0.1, period=0)
    with pytest.raises(tk.InvalidInputError, match="a = -1 m"):
        tk.paths.astroid(-1)


@pytest.mark.parametrize(
    "desired, velocity, axes, match",
    [
        (np.zeros((100, 2)), np.zeros((99, 2)), "xy", r"velocity has shape \(99, 2\); expected \(100, 2\)"),
        (np.zeros((100, 3)), np.zeros((100, 3)), "xy", r"desired has shape \(100, 3\); expected \(N\+1, 2\)"),
        (np.zeros(100), np.zeros(100), "x", r"desired has shape \(100,\)"),
        (np.zeros((3, 2)), np.zeros((3, 2)), "xy", "needs at least 6"),
        (np.full((10, 2), np.inf), np.zeros((10, 2)), "xy", "desired row 0"),
        (np.zeros((10, 2)), [[0, 0]] * 9 + [[0, np.nan]], "xy", "velocity row 9"),
        ([["a", "b"]] * 10, np.zeros((10, 2)), "xy", "desired must be an array of numbers"),
    ],
)
def test_plan_samples_refuses_bad_sample_arrays(planar5, desired, velocity, axes, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        tk.plan_samples(planar5, desired, velocity, Q0, sigma=0.01, h=0.15, axes=axes)


@pytest.mark.parametrize("startup", ["euler", "rk4"])
@pytest.mark.parametrize(
    "name, row", [("desired", 1), ("desired", 5000), ("velocity", 4097), ("desired", 10000)]
)
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_sample_anywhere_is_named_by_its_row(planar5, startup, name, row, bad):
    # The run checks the samples where its guards stop it (a non-finite p_k or ṗ_k makes e_k or
    # q_{k+1} non-finite): in the start-up, inside and after the first 4096-step block, and at the
    # last sample, whose ṗ only q̇_N reads. No DivergenceError, no NaN passed on.
    t = np.arange(10001) * 1e-3
    path = tk.paths.tricuspid(0.1)
    s = path.sample(t, orientation=False)
    desired = s.position[:, :2] + (planar5.position(Q0)[:2] - s.position[0, :2])
    velocity = s.velocity[:, :2].copy()
    (desired if name == "desired" else velocity)[row, 1] = bad
    with pytest.raises(tk.InvalidInputError, match=f"^{name} row {row} has a non-finite entry$"):
        tk.plan_samples(planar5, desired, velocity, Q0, sigma=1e-3, h=0.15, axes="xy", startup=startup)


PRISMATIC = (
    '<robot name="one"><link name="base"/><link name="l1"/><link name="tip"/>'
    '<joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/><axis xyz="1 0 0"/>'
    '<limit lower="-1" upper="1" effort="1" velocity="3"/></joint>'
    '<joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>'
    "</robot>"
)


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
@pytest.mark.parametrize("infeasible", ["relax", "stop"])
def test_a_non_finite_velocity_is_named_when_the_limits_saturate(bad, infeasible):
    # One prismatic joint on an x task: an infinite ṗ_k oversteps the limit, and the task cannot
    # be held without the joint; a relaxed clamp made that step finite, out of the guards' sight.
    robot = tk.Robot.from_urdf_string(PRISMATIC, "base", "tip")
    t = np.arange(1001) * 1e-2
    desired, velocity = (0.5 + 0.3 * np.sin(t))[:, None], (0.3 * np.cos(t))[:, None]
    velocity[300, 0] = bad
    with pytest.raises(tk.InvalidInputError, match="^velocity row 300 has a non-finite entry$"):
        tk.plan_samples(
            robot,
            desired,
            velocity,
            [0.0],
            1e-2,
            0.2,
            axes="x",
            objectives=[tk.objectives.JointLimits(infeasible=infeasible)],
        )


def test_the_native_plan_checks_the_samples_itself(planar5):
    # the native layer checks the samples itself, for C++ users and direct calls
    from taylorik import _core

    o = _core.PlanOptions()
    o.sigma, o.h, o.task = 0.01, 0.15, tk.PositionTask("xy")
    with pytest.raises(
        tk.InvalidInputError, match=r"desired has 3 columns but task PositionTask\('xy'\) has 2"
    ):
        _core.plan(planar5._core, np.zeros((10, 3)), np.zeros((10, 3)), None, None, Q0, o)
    with pytest.raises(tk.InvalidInputError, match="velocity row 2 has a non-finite"):
        v = np.zeros((10, 2))
        v[2, 1] = np.nan
        _core.plan(planar5._core, np.zeros((10, 2)), v, None, None, Q0, o)
    o.h = 0.9
    with pytest.raises(tk.InvalidInputError, match="converges only for"):
        _core.plan(planar5._core, np.zeros((10, 2)), np.zeros((10, 2)), None, None, Q0, o)


# ---- during a run: singularities, divergence, joint limits ---------------------------


def test_stretched_planar_arm_stops_with_a_singularity_error(planar5):
    with pytest.raises(tk.SingularityError, match="singular at step 0") as info:
        bad_plan(planar5, q0=np.zeros(5))
    e = info.value
    assert e.step == 0 and e.time == 0.0 and e.value < 1e-12
    np.testing.assert_array_equal(e.q, np.zeros(5))
    assert not isinstance(e, ValueError)


def test_damping_carries_on_through_the_singularity(planar5):
    res = bad_plan(planar5, q0=np.zeros(5), damping=0.05)
    assert np.all(np.isfinite(res.q))
    assert res.min_singular_value < 1e-12 and res.min_singular_time == 0.0
    # leaving the stretched pose, it tracks: damping 0.05 biases J⁺ by ≈ λ²/s_min² once s_min grows
    assert res.error_norm[-100:].max() < 1e-3


@pytest.mark.parametrize(
    "arm, axes, path",
    [
        ("puma560", "xyz", tk.paths.astroid(0.15)),
        ("ur5", "xyz", tk.paths.astroid(0.15)),
        ("puma560", "xy", tk.paths.astroid(0.15)),
        ("planar5", "xy", tk.paths.circle(0.3)),
        # a one-axis task on a path that moves in x too: held in x on purpose (plan() refuses to drop it)
        ("puma560", "y", tk.paths.astroid(0.15).projected("y")),
        ("planar5", "y", tk.paths.astroid(0.15).projected("y")),
    ],
)
def test_min_singular_value_is_the_one_an_svd_at_every_step_finds(arm, axes, path):
    # every task size (1 to 3 rows), each with its minimum inside the run
    # (steps 194 to 768 of 1000): the loop's division-free gate and its λ_min
    # must find the step that an SVD at every step finds
    robot = tk.load_robot(arm)
    q0 = {"puma560": np.zeros(6), "ur5": experiments.UR5_Q0, "planar5": Q0}[arm]
    res = tk.plan(robot, path, q0, sigma=0.01, h=0.2, axes=axes)
    rows = ["xyz".index(a) for a in axes]
    svals = [np.linalg.svd(robot.jacobian(q)[rows], compute_uv=False).min() for q in res.q[:-1]]
    k = int(np.argmin(svals))
    assert 0 < k < len(svals) - 1
    assert res.min_singular_value == pytest.approx(svals[k], rel=1e-9)  # SVD against SVD: rounding
    assert res.min_singular_time == pytest.approx(res.t[k])


def test_min_singular_value_matches_svd_near_a_singularity(planar5):
    # nearly stretched: σ_min ≈ 1e-5, where the eigenvalue of JJᵀ alone is good to only ~1e-6
    q0 = np.full(5, 2e-6)
    res = tk.plan(
        planar5, tk.paths.circle(0.01), q0, sigma=0.01, h=0.15, duration=0.1, damping=1e-3, startup="rk4"
    )
    svals = [np.linalg.svd(planar5.jacobian(q)[:2], compute_uv=False).min() for q in res.q[:-1]]
    k = int(np.argmin(svals))
    assert res.min_singular_value == pytest.approx(svals[k], rel=1e-9)  # SVD against SVD: rounding
    with pytest.raises(tk.SingularityError) as info:
        tk.plan(planar5, tk.paths.circle(0.1), np.zeros(5), axes="xyz")  # z row of J is exactly 0
    assert info.value.value < 1e-15


def test_divergence_keeps_the_partial_result(planar5):
    with pytest.raises(tk.DivergenceError, match="diverged at step") as info:
        bad_plan(planar5, h=1.2, check_h=False)
    e = info.value
    assert isinstance(e.partial, tk.Result) and e.partial.q.shape == (e.step + 1, 5)
    assert e.partial.t[-1] == pytest.approx(e.step * 0.01)


def test_every_row_of_a_diverged_partial_result_is_computed(planar5):
    with pytest.raises(tk.DivergenceError) as info:
        bad_plan(planar5, max_joint_step=1e-12)
    p = info.value.partial
    np.testing.assert_array_equal(p.error, p.actual - p.desired)
    np.testing.assert_allclose(p.actual[-1], planar5.position(p.q[-1])[:2], atol=1e-12)


def test_joint_limits_are_reported(planar5):
    # an anchored circle of radius 2.5 m that sweeps round the base: the arm folds past ±π
    res = tk.plan(planar5, tk.paths.circle(2.5), [0, 0.5, -0.5, 0.5, -0.5], sigma=0.01, h=0.15)
    assert res.limit_violations
    for j, name in enumerate(planar5.joint_names):
        outside = (res.q[:, j] < planar5.lower[j]) | (res.q[:, j] > planar5.upper[j])
        assert (name in res.limit_violations) == outside.any()
        if outside.any():
            first, last, excess = res.limit_violations[name]
            assert first == res.t[outside][0] and last == res.t[outside][-1]
            assert excess == pytest.approx(np.max(np.abs(res.q[outside, j])) - np.pi)
    inside = tk.plan(planar5, tk.paths.tricuspid(0.5), Q0, sigma=0.01, h=0.15)
    assert inside.limit_violations == {}


@pytest.mark.parametrize("entry", ["plan", "plan_samples", "Stepper", "Stepper.reset"])
def test_q0_in_degrees_is_refused_by_every_entry(entry):
    """45° given as 45 is 43 rad outside the Panda's joint 2 range: refused, never planned."""
    from taylorik.paper.experiments import PANDA_Q0

    panda = tk.load_robot("panda")
    degrees = np.degrees(PANDA_Q0)
    calls = {
        "plan": lambda: tk.plan(panda, tk.paths.circle(0.05), degrees),
        "plan_samples": lambda: tk.plan_samples(panda, np.zeros((5, 3)), np.zeros((5, 3)), degrees, 0.01),
        "Stepper": lambda: tk.Stepper(panda, degrees),
        "Stepper.reset": lambda: tk.Stepper(panda, PANDA_Q0).reset(degrees),
    }
    with pytest.raises(tk.InvalidInputError, match=r"q0\[1\] = -45 is outside joint panda_joint2's"):
        calls[entry]()
    # within 2π of the limits is a start a run may still have (JointLimits pushes it back in)
    outside = PANDA_Q0.copy()
    outside[1] = panda.lower[1] - 0.1
    tk.Stepper(panda, outside)
