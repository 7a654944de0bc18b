"""plan() and plan_samples(): what they accept and what they keep."""

import pickle

import numpy as np
import pytest

import taylorik as tk
from taylorik import experiments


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
