"""The general Path: built-in shapes, placement, time scaling, user functions, pickling."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import taylorik as tk
from taylorik import paths
from taylorik.paper import experiments

T_IN = np.linspace(0.05, 9.95, 37)


def central_difference(f, t, d=1e-5):
    # error ≈ d²|f'''|/6 ≈ 1e-10 for these paths (|f'''| ≲ 10 m/s³), rounding ≈ 1e-16/d = 1e-11
    return (f(t + d) - f(t - d)) / (2 * d)


def rate_from_rotations(path, t, d=1e-5):
    """ω from Ṙ Rᵀ by central differences (base frame)."""
    W = np.einsum(
        "kij,klj->kil", (path.orientation(t + d) - path.orientation(t - d)) / (2 * d), path.orientation(t)
    )
    return np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)


ALL = {
    "tricuspid": paths.tricuspid(0.5),
    "astroid-min-jerk": paths.astroid(0.15, timing="min_jerk"),
    "circle-tilted": paths.circle(0.1, center=(0.3, 0.1, 0.5), normal=(1, 1, 1)),
    "arc": paths.arc(0.2, np.pi / 2, start_angle=0.3, center=(0.1, 0, 0.2), normal=(0, 1, 0)),
    "line": paths.line((0.1, 0.2, 0.3), (0.4, -0.1, 0.5)),
    "line-warp": paths.line((0, 0, 0), (0.2, 0, 0), timing="warp"),
    "placed-astroid": paths.astroid(0.1).placed(
        origin=(0.4, 0, 0.3), rotation=Rotation.from_rotvec([0.3, -0.2, 1.0])
    ),
}


@pytest.mark.parametrize("name", ALL)
def test_velocity_is_the_derivative_of_position(name):
    path = ALL[name]
    np.testing.assert_allclose(
        path.velocity(T_IN), central_difference(path.position, T_IN), atol=1e-8, rtol=0
    )


@pytest.mark.parametrize("name", ["astroid-min-jerk", "arc", "line"])
def test_min_jerk_starts_and_ends_at_rest_with_zero_acceleration(name):
    path = ALL[name]
    ends = np.array([0.0, path.duration])
    np.testing.assert_array_equal(path.velocity(ends), 0)
    acc = central_difference(path.velocity, ends + np.array([1e-4, -1e-4]))
    # ü = 60 τ (1 − τ)(1 − 2τ)/T² ≈ 6e-6 /s² at τ = 1e-5, times a length below 0.5 m: < 3e-6 m/s²
    # (the paper's warp starts at π²/(2T²)·length, about 1e-2 m/s² here)
    assert np.abs(acc).max() < 3e-6


def test_line_goes_from_start_to_end_in_a_straight_line():
    path = ALL["line"]
    t = np.linspace(0, 10, 11)
    p = path.position(t)
    np.testing.assert_allclose(p[0], [0.1, 0.2, 0.3], atol=1e-15)
    np.testing.assert_allclose(p[-1], [0.4, -0.1, 0.5], atol=1e-15)
    u = (p - p[0]) @ (p[-1] - p[0]) / np.sum((p[-1] - p[0]) ** 2)
    np.testing.assert_allclose(p, p[0] + u[:, None] * (p[-1] - p[0]), atol=1e-15)
    assert np.all(np.diff(u) > 0)


def test_circle_in_a_plane_keeps_its_radius_and_normal():
    path = ALL["circle-tilted"]
    p = path.position(np.linspace(0, 10, 50))
    n = np.array([1, 1, 1]) / np.sqrt(3)
    np.testing.assert_allclose(np.linalg.norm(p - [0.3, 0.1, 0.5], axis=1), 0.1, atol=1e-15)
    np.testing.assert_allclose((p - [0.3, 0.1, 0.5]) @ n, 0, atol=1e-15)


def test_arc_sweeps_its_angle():
    path = ALL["arc"]
    p0, p1 = path.position([0.0, 10.0]) - [0.1, 0, 0.2]
    np.testing.assert_allclose(np.linalg.norm([p0, p1], axis=1), 0.2, atol=1e-15)
    assert np.degrees(np.arccos(p0 @ p1 / 0.04)) == pytest.approx(90, abs=1e-9)


def test_paper_curves_keep_their_numbers():
    # the same bits as taylorik 0.1's formulas (the paper reproduction must not change), but
    # for the astroid's cubes: c·c·c instead of pow(c, 3), 60 times faster in numpy
    t = np.arange(10001) * 0.001
    phi = 2 * np.pi * np.sin(np.pi * t / 20) ** 2
    dphi = (np.pi**2 / 10) * np.sin(np.pi * t / 10)
    a = 0.15
    c, s = np.cos(phi), np.sin(phi)
    want = np.stack([a * (c * c * c), a * (s * s * s), 0 * phi], axis=1)
    # two roundings against pow's one (within an ulp): 2.5 ulps of 1 relative at most
    old = np.stack([a * np.cos(phi) ** 3, a * np.sin(phi) ** 3, 0 * phi], axis=1)
    np.testing.assert_allclose(want, old, rtol=2.5 * np.finfo(float).eps, atol=0)
    dwant = (
        np.stack(
            [-3 * a * np.cos(phi) ** 2 * np.sin(phi), 3 * a * np.sin(phi) ** 2 * np.cos(phi), 0 * phi], axis=1
        )
        * dphi[:, None]
    )
    s = paths.astroid(0.15).sample(t)
    np.testing.assert_array_equal(s.position, want)
    np.testing.assert_array_equal(s.velocity, dwant)
    assert s.orientation is None and s.angular_velocity is None
    a = 0.5
    tri = np.stack(
        [a * (2 * np.cos(phi) + np.cos(2 * phi)), a * (2 * np.sin(phi) - np.sin(2 * phi)), 0 * phi], axis=1
    )
    dtri = (
        np.stack(
            [
                a * (-2 * np.sin(phi) - 2 * np.sin(2 * phi)),
                a * (2 * np.cos(phi) - 2 * np.cos(2 * phi)),
                0 * phi,
            ],
            axis=1,
        )
        * dphi[:, None]
    )
    np.testing.assert_array_equal(paths.tricuspid(0.5).position(t), tri)
    np.testing.assert_array_equal(paths.tricuspid(0.5).velocity(t), dtri)
    r = 0.1
    np.testing.assert_array_equal(
        paths.circle(0.1).velocity(t),
        np.stack([-r * np.sin(phi), r * np.cos(phi), 0 * phi], axis=1) * dphi[:, None],
    )
    assert paths.circle(0.1).period == 10.0 and paths.tricuspid().name == "tricuspid(a=0.5)"
    res = experiments.puma560(sigma=0.01, h=0.2).run()
    assert f"{res.max_error:.6e}" == "1.465498e-07"  # table1.csv's digits, as before


def test_placement_composes_and_moves_orientation_too():
    R1 = Rotation.from_rotvec([0, 0, 0.5]).as_matrix()
    R2 = Rotation.from_rotvec([0.4, 0, 0]).as_matrix()
    base = paths.circle(0.1).oriented(np.eye(3))
    twice = base.placed(origin=(1, 0, 0), rotation=R1).placed(origin=(0, 2, 0), rotation=R2)
    t = np.linspace(0, 10, 9)
    np.testing.assert_allclose(
        twice.position(t), base.position(t) @ (R2 @ R1).T + R2 @ [1, 0, 0] + [0, 2, 0], atol=1e-15
    )
    np.testing.assert_allclose(twice.velocity(t), base.velocity(t) @ (R2 @ R1).T, atol=1e-15)
    np.testing.assert_allclose(twice.orientation(t)[3], R2 @ R1, atol=1e-15)
    np.testing.assert_array_equal(twice.angular_velocity(t), 0)


def test_phase_takes_numbers_and_arrays():
    # φ(t) is computed in place on arrays; a number (or 0-d array) is given back as a number
    path, T = tk.paths.circle(0.05), 10.0
    for t in (1.0, np.float64(2.0), np.array(3.0)):
        phi, dphi = path.phase(t)
        assert np.ndim(phi) == 0 and np.ndim(dphi) == 0
        assert phi == 2 * np.pi * np.sin(np.pi * float(t) / (2 * T)) ** 2
        assert dphi == (np.pi**2 / T) * np.sin(np.pi * float(t) / T)
    phi, dphi = path.phase([1.0, 2.0, 3.0])
    assert phi.shape == dphi.shape == (3,) and phi[0] == path.phase(1.0)[0]


def test_placing_a_path_leaves_the_arrays_of_a_callers_shapes_alone():
    # sample() adds a placement's origin in place, into arrays of its own only: a caller's
    # shapes= callable may hand back its own (or read-only) arrays
    zeros = lambda phi: np.zeros((len(phi), 3))  # noqa: E731
    store_p, store_v = np.zeros((11, 3)), np.zeros((11, 3))
    path = tk.paths.Path("user", zeros, zeros, 10.0, shapes=lambda phi, dphi: (store_p, store_v))
    s = path.placed(origin=[1, 2, 3]).sample(np.linspace(0, 10, 11))
    assert not np.shares_memory(s.position, store_p) and not store_p.any()
    np.testing.assert_array_equal(s.position, np.tile([1.0, 2.0, 3.0], (11, 1)))
    point = np.array([0.1, 0.2, 0.3])
    held = tk.paths.Path(
        "held",
        zeros,
        zeros,
        10.0,
        shapes=lambda phi, dphi: (np.broadcast_to(point, (len(phi), 3)), zeros(phi)),
    )
    np.testing.assert_array_equal(
        held.placed(origin=[1, 0, 0]).sample(np.zeros(2)).position, [[1.1, 0.2, 0.3]] * 2
    )


def test_normal_places_a_planar_shape_in_that_plane():
    for normal in [(1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 2, 3)]:
        p = paths.tricuspid(0.2).placed(normal=normal).position(np.linspace(0, 10, 40))
        n = np.asarray(normal, float) / np.linalg.norm(normal)
        np.testing.assert_allclose(p @ n, 0, atol=1e-15)


def test_projected_holds_the_other_coordinates_at_their_start():
    path = paths.astroid(0.15).projected("y")
    t = np.linspace(0, 10, 21)
    p, v = path.position(t), path.velocity(t)
    np.testing.assert_array_equal(p[:, 0], 0.15)
    np.testing.assert_array_equal(v[:, [0, 2]], 0)
    np.testing.assert_array_equal(p[:, 1], paths.astroid(0.15).position(t)[:, 1])


def function_p(t):
    return np.stack([0.1 * np.sin(t), 0.05 * t, np.zeros_like(t)], axis=1)


def function_v(t):
    return np.stack([0.1 * np.cos(t), np.full_like(t, 0.05), np.zeros_like(t)], axis=1)


def function_R(t):
    return Rotation.from_rotvec(np.outer(0.2 * t, [0, 0, 1])).as_matrix()


def function_w(t):
    return np.tile([0, 0, 0.2], (t.size, 1))


def test_functions_of_the_caller_with_orientation():
    path = paths.from_functions(function_p, function_v, 5.0, function_R, function_w, name="mine")
    assert path.has_orientation and path.duration == 5.0
    t = np.linspace(0.1, 4.9, 11)
    np.testing.assert_array_equal(path.position(t), function_p(t))
    np.testing.assert_allclose(path.angular_velocity(t), rate_from_rotations(path, t), atol=1e-9)


def test_functions_whose_velocity_is_not_the_derivative_are_refused():
    with pytest.raises(tk.InvalidInputError, match="velocity does not match the derivative of position"):
        paths.from_functions(function_p, lambda t: np.zeros((t.size, 3)), 5.0)
    with pytest.raises(tk.InvalidInputError, match="angular_velocity does not match"):
        paths.from_functions(function_p, function_v, 5.0, function_R, lambda t: np.zeros((t.size, 3)))
    # opted out: the caller's responsibility
    paths.from_functions(function_p, lambda t: np.zeros((t.size, 3)), 5.0, check=False)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: paths.line((0, 0, 0), (0, 0, 0)), "start = end"),
        (lambda: paths.line((0, 0), (1, 0, 0)), r"start has shape \(2,\)"),
        (lambda: paths.line((0, 0, np.nan), (1, 0, 0)), "start = .*must be finite"),
        (lambda: paths.line((0, 0, 0), (1, 0, 0), duration=0), "duration = 0 s"),
        (lambda: paths.circle(0.1, timing="fast"), "timing = 'fast'"),
        (lambda: paths.circle(-0.1), "radius = -0.1 m"),
        (lambda: paths.arc(0.1, 0.0), "angle = 0.0 rad"),
        (lambda: paths.astroid(0.1).placed(normal=(0, 0, 0)), "normal = \\[0, 0, 0\\]"),
        (lambda: paths.astroid(0.1).placed(rotation=np.ones((3, 3))), "rotation is not a rotation"),
        (lambda: paths.astroid(0.1).placed(rotation=np.eye(3), normal=(0, 0, 1)), "rotation or normal"),
        (lambda: paths.astroid(0.1).oriented(np.eye(2)), r"rotation has shape \(2, 2\)"),
        (lambda: paths.astroid(0.1).projected("xq"), "axes entry 'q'"),
        (lambda: paths.from_functions(function_p, 3, 1.0), "velocity must be a function"),
        (lambda: paths.from_functions(function_p, function_v, 1.0, function_R), "together"),
        (
            lambda: paths.from_functions(lambda t: np.zeros((t.size, 2)), function_v, 1.0),
            r"position gave shape \(41, 2\)",
        ),
    ],
)
def test_bad_inputs_name_the_parameter(call, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        call()


def test_paths_are_immutable():
    with pytest.raises(AttributeError, match="immutable"):
        paths.astroid(0.1).period = 3


@pytest.mark.parametrize(
    "path",
    [
        paths.astroid(0.15).placed(normal=(1, 0, 0)).oriented(np.eye(3)),
        paths.line((0, 0, 0), (0.1, 0, 0)),
        paths.arc(0.1, 1.0),
        paths.waypoints(
            [0, 1, 2, 3],
            [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0.05]],
            Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.3], [0.2, 0, 0.3], [0, 0.1, 0]]),
        ),
        paths.from_functions(function_p, function_v, 2.0, function_R, function_w),
    ],
    ids=["placed", "line", "arc", "waypoints", "functions"],
)
def test_paths_pickle_for_process_pools(path):
    back = pickle.loads(pickle.dumps(path))
    t = np.linspace(0, path.duration, 7)
    a, b = path.sample(t), back.sample(t)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
