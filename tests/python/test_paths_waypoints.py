"""Waypoint paths: splines with exact derivatives, SO(3) interpolation, CSV files, and the
scheme's order on them."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import taylorik as tk
from taylorik import paths

CURVE = paths.astroid(0.15)  # the PUMA560 Table-1 path: starts and ends at rest, ä = 0
KNOTS = np.arange(0, 10 + 1e-9, 0.05)  # 201 waypoints, 50 ms apart


@pytest.fixture(scope="module")
def through_curve():
    return paths.waypoints(KNOTS, CURVE.position(KNOTS))


def test_the_spline_passes_through_the_points_and_its_velocity_is_exact(through_curve):
    np.testing.assert_allclose(through_curve.position(KNOTS), CURVE.position(KNOTS), atol=1e-15)
    t = np.linspace(0.01, 9.99, 77)
    d = 1e-5  # central differences: d²|p'''|/6 ≈ 1e-10, rounding ≈ 1e-11
    fd = (through_curve.position(t + d) - through_curve.position(t - d)) / (2 * d)
    np.testing.assert_allclose(through_curve.velocity(t), fd, atol=1e-9)
    # ends="rest": zero to the rounding of the spline's collocation solve (2.8e-15 measured)
    np.testing.assert_allclose(through_curve.velocity([0.0, 10.0]), 0, atol=1e-13)
    assert through_curve.duration == 10.0 and not through_curve.has_orientation


def test_a_waypoint_path_reproduces_the_curves_plan_to_the_interpolation_error(puma560, through_curve):
    grid = np.arange(10001) * 1e-3
    interpolation = np.abs(through_curve.position(grid) - CURVE.position(grid)).max()
    assert interpolation < 1e-10  # quintic: O(Δ⁶ |p⁽⁶⁾|) with Δ = 50 ms
    a = tk.plan(puma560, through_curve, np.zeros(6), sigma=0.01, h=0.2)
    b = tk.plan(puma560, CURVE, np.zeros(6), sigma=0.01, h=0.2)
    # the tracking errors of two paths this close are equal to first order (the error is a smooth
    # function of the path), so the tips differ by the paths' difference; measured 1.2x of it
    assert np.abs(a.actual - b.actual).max() < 2 * interpolation
    assert a.max_error == pytest.approx(b.max_error, rel=1e-3)


def test_the_error_keeps_order_four_on_a_waypoint_path(puma560, through_curve):
    # Taylor, h = 0.2, rk4 start-up, σ = 10, 5, 2.5, 1.25 ms. The spline is C⁴, so the formula's
    # residual stays O(σ⁴) across its knots (a cubic spline, C², would leave O(σ³) there).
    # Over these σ the astroid itself fits 3.92: its own slope reaches 4 only as σ → 0
    # (3.83 from 10 to 5 ms, 3.94 from 5 to 2.5 ms); the tolerance is the issue's ±0.2.
    sigmas = np.array([0.01, 0.005, 0.0025, 0.00125])
    errors = [
        tk.plan(puma560, through_curve, np.zeros(6), sigma=s, h=0.2, startup="rk4").max_error for s in sigmas
    ]
    slope = np.polyfit(np.log(sigmas), np.log(errors), 1)[0]
    assert slope == pytest.approx(4, abs=0.2)


def test_orientations_are_interpolated_with_their_exact_angular_velocity():
    t = np.array([0.0, 1.0, 2.5, 4.0])
    R = Rotation.from_rotvec([[0, 0, 0], [0.3, 0, 0.2], [0.3, 0.5, 0.2], [0, 0.2, 1.0]])
    path = paths.waypoints(t, np.zeros((4, 3)) + [[0], [0.1], [0.2], [0.3]], R)
    assert path.has_orientation
    np.testing.assert_allclose(path.orientation(t), R.as_matrix(), atol=1e-14)
    tt = np.linspace(0.05, 3.95, 40)
    d = 1e-6
    W = np.einsum(
        "kij,klj->kil", (path.orientation(tt + d) - path.orientation(tt - d)) / (2 * d), path.orientation(tt)
    )
    w_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    np.testing.assert_allclose(path.angular_velocity(tt), w_fd, atol=1e-8)  # d²|ω''| + ε/d
    # quaternions (x, y, z, w) and matrices give the same path
    q = paths.waypoints(t, np.zeros((4, 3)) + [[0], [0.1], [0.2], [0.3]], R.as_quat())
    np.testing.assert_allclose(q.orientation(tt), path.orientation(tt), atol=1e-15)


def write(tmp_path, text, name="path.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_csv_with_header_comments_and_quaternions(tmp_path):
    rows = "\n".join(
        f"{t},{0.1 * t},{0.05 * t * t},0.3,0,0,{np.sin(t / 10):.17g},{np.cos(t / 10):.17g}" for t in range(6)
    )
    path = paths.from_csv(write(tmp_path, "# a comment\nt,x,y,z,qx,qy,qz,qw\n\n" + rows + "\n"))
    assert path.duration == 5 and path.has_orientation and path.name == "path.csv"
    np.testing.assert_allclose(
        path.position([0, 2, 5]), [[0, 0, 0.3], [0.2, 0.2, 0.3], [0.5, 1.25, 0.3]], atol=1e-15
    )
    np.testing.assert_allclose(
        Rotation.from_matrix(path.orientation([3.0])).as_rotvec(), [[0, 0, 0.6]], atol=1e-15
    )


def test_csv_times_are_shifted_to_start_at_zero(tmp_path):
    path = paths.from_csv(write(tmp_path, "2,0,0,0\n3,1,0,0\n4,1,1,0\n"))
    assert path.duration == 2.0
    np.testing.assert_allclose(path.position([0.0, 1.0]), [[0, 0, 0], [1, 0, 0]], atol=1e-15)


@pytest.mark.parametrize(
    "text, match",
    [
        ("0,0,0,0\n1,0,0\n", r"line 2: 3 columns; expected 4"),
        ("0,0,0\n1,0,0\n", r"line 1: 3 columns; expected 4 \(t, x, y, z\) or 8"),
        ("0,0,0,0\n1,nan,0,0\n", "line 2, column x: nan is not finite"),
        ("0,0,0,0\n1,0,abc,0\n", "line 2, column y: 'abc' is not a number"),
        ("0,0,0,0\n2,0,0,0\n1,0,0,0\n", r"line 3: t = 1 s does not come after t = 2 s \(line 2\)"),
        ("0,0,0,0\n0,1,0,0\n", "line 2: t = 0 s does not come after"),
        ("0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,2\n", r"line 2: quaternion .* has norm 2, not 1"),
        ("time,x,y,z\n0,0,0,0\n", "header .* is not 't,x,y,z'"),
        ("0,0,0,0\n", "1 data lines; a path needs at least 2"),
    ],
)
def test_bad_csv_files_say_where(tmp_path, text, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        paths.from_csv(write(tmp_path, text))


def test_missing_csv_file(tmp_path):
    with pytest.raises(tk.InvalidInputError, match="cannot be read"):
        paths.from_csv(tmp_path / "nope.csv")


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(t=[0, 1, 1], points=np.zeros((3, 3))), r"t must increase strictly: t\[2\] = 1 s"),
        (dict(t=[0, 1], points=np.zeros((3, 3))), r"points has shape \(3, 3\); expected \(2, 3\)"),
        (dict(t=[0], points=np.zeros((1, 3))), "K >= 2"),
        (dict(t=[0, np.nan], points=np.zeros((2, 3))), "t row 1 is not finite"),
        (dict(t=[0, 1], points=[[0, 0, 0], [0, np.inf, 0]]), "points row 1 is not finite"),
        (dict(t=[0, 1], points=np.zeros((2, 3)), orientations=np.zeros((2, 4))), "row 0: quaternion"),
        (
            dict(t=[0, 1], points=np.zeros((2, 3)), orientations=np.ones((2, 3, 3))),
            r"orientations\[0\] is not a rotation",
        ),
        (
            dict(t=[0, 1], points=np.zeros((2, 3)), orientations=np.ones((3, 4))),
            r"orientations has shape \(3, 4\)",
        ),
        (dict(t=[0, 1], points=np.zeros((2, 3)), ends="clamped"), "ends = 'clamped'"),
    ],
)
def test_bad_waypoints_name_the_parameter(kw, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        paths.waypoints(**kw)


def test_two_waypoints_make_a_minimum_jerk_line():
    path = paths.waypoints([0, 2], [[0, 0, 0], [1, 2, 3]])
    ref = paths.line((0, 0, 0), (1, 2, 3), duration=2)
    t = np.linspace(0, 2, 33)
    np.testing.assert_allclose(path.position(t), ref.position(t), atol=1e-14)
    np.testing.assert_allclose(path.velocity(t), ref.velocity(t), atol=1e-13)
