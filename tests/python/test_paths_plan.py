"""plan() on general paths: anchoring, orientation from the path, axes and reach checks,
divergence hints."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import taylorik as tk
from taylorik import paths
from taylorik.paper.experiments import PANDA_Q0


@pytest.fixture(scope="module")
def panda():
    return tk.load_robot("panda")


def turning(t):
    return Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 0.05])).as_matrix()


def turning_rate(t):
    return np.tile([0.0, 0.0, 0.05], (np.size(t), 1))


def small_line(t):
    return np.outer(t, [0.005, 0.0, -0.003]) + [0.3, 0.0, 0.5]


def small_line_velocity(t):
    return np.tile([0.005, 0.0, -0.003], (np.size(t), 1))


@pytest.mark.parametrize(
    "path",
    [
        paths.line((1, 2, 3), (1.1, 2.05, 3.0), duration=2),
        paths.circle(0.05, center=(5, 5, 5), normal=(0, 1, 0), period=2),
        paths.waypoints([0, 1, 2], [[3, 0, 0], [3.05, 0.02, 0.01], [3.08, 0.0, 0.02]]),
    ],
    ids=["line", "circle", "waypoints"],
)
def test_anchoring_starts_any_path_at_the_tip(puma560, path):
    res = tk.plan(puma560, path, np.zeros(6), sigma=0.01, h=0.2, startup="rk4")
    # p(t) + (tip − p(0)), as taylorik 0.1 anchored: the start is the tip to rounding of p(0) (≤ 5 m)
    np.testing.assert_allclose(res.desired[0], puma560.position(np.zeros(6)), atol=4e-15, rtol=0)
    shift = puma560.position(np.zeros(6)) - path.start
    np.testing.assert_array_equal(res.desired, path.position(res.t) + shift)
    assert res.max_error < 1e-5  # tracked (σ = 10 ms on these 2 s paths: 1e-7 to 5e-6 m)


def test_pose_task_follows_the_paths_orientation(panda):
    path = paths.from_functions(small_line, small_line_velocity, 4.0, turning, turning_rate)
    res = tk.plan(panda, path, PANDA_Q0, sigma=0.01, h=0.2, task=tk.PoseTask(), startup="rk4")
    # anchored: R_d(t) = R(t) R(0)ᵀ R_tool, ω unchanged; the same samples through plan_samples
    tool = panda.pose(PANDA_Q0)[:3, :3]
    R = turning(res.t) @ tool
    p = small_line(res.t) + panda.position(PANDA_Q0) - small_line(np.zeros(1))[0]
    ref = tk.plan_samples(
        panda,
        p,
        small_line_velocity(res.t),
        PANDA_Q0,
        0.01,
        0.2,
        task=tk.PoseTask(),
        orientation=R,
        angular_velocity=turning_rate(res.t),
        startup="rk4",
    )
    np.testing.assert_allclose(res.q, ref.q, atol=1e-14, rtol=0)  # R(t) R(0)ᵀ R_tool vs R(t) R_tool
    final = panda.pose(res.q[-1])[:3, :3]
    turned = Rotation.from_matrix(final @ tool.T).as_rotvec()
    np.testing.assert_allclose(turned, [0, 0, 0.2], atol=1e-8)  # 4 s at 0.05 rad/s about z
    assert res.max_orientation_error < 1e-8


def test_without_anchoring_the_orientation_is_the_paths_own(panda):
    down = panda.pose(PANDA_Q0)[:3, :3]
    start = panda.position(PANDA_Q0)
    path = paths.line(start, start + [0.05, 0, 0], duration=2).oriented(down)
    res = tk.plan(panda, path, PANDA_Q0, sigma=0.01, h=0.2, task=tk.PoseTask(), anchor=False, startup="rk4")
    assert res.max_orientation_error < 1e-9 and res.max_error < 1e-6


def test_a_path_without_orientation_holds_the_tools(panda):
    a = tk.plan(panda, paths.astroid(0.1), PANDA_Q0, sigma=0.01, h=0.2, task=tk.PoseTask())
    b = tk.plan(
        panda, paths.astroid(0.1).oriented(np.eye(3)), PANDA_Q0, sigma=0.01, h=0.2, task=tk.PoseTask()
    )  # anchored: turned to the tool's, constant: the same samples
    np.testing.assert_array_equal(a.q, b.q)


def test_axes_that_drop_a_moving_coordinate_are_refused(puma560):
    with pytest.raises(
        tk.InvalidInputError,
        match=r"axes = 'xz' leaves out y, in which path 'astroid\(a=0.15\)' moves by 0.3 m",
    ):
        tk.plan(puma560, paths.astroid(0.15), np.zeros(6), axes="xz")
    with pytest.raises(tk.InvalidInputError, match="leaves out z"):
        tk.plan(
            puma560, paths.astroid(0.15).placed(normal=(1, 0, 0)), np.zeros(6), task=tk.PositionTask("xy")
        )
    # held on purpose: runs, and gives what the silent drop gave
    held = tk.plan(puma560, paths.astroid(0.15).projected("xz"), np.zeros(6), axes="xz")
    t = held.t
    p = paths.astroid(0.15).position(t) + (puma560.position(np.zeros(6)) - [0.15, 0, 0])
    ref = tk.plan_samples(
        puma560, p[:, [0, 2]], paths.astroid(0.15).velocity(t)[:, [0, 2]], np.zeros(6), 0.01, 0.2, axes="xz"
    )
    np.testing.assert_array_equal(held.q, ref.q)


def test_a_path_out_of_reach_is_refused_before_planning(panda):
    with pytest.raises(tk.InvalidInputError) as info:
        tk.plan(panda, paths.tricuspid(0.5), PANDA_Q0)
    text = str(info.value)
    assert "out of reach: its point at t = 6.08 s" in text
    assert "is 2.411 m from the base origin, beyond the arm's reach of 1.319 m" in text
    # the bound: the sum of the link lengths at q = 0 (Panda: 0.333 + 0.316 + 0.0825 + ... m)
    lp = panda.link_positions(np.zeros(7))
    assert np.linalg.norm(np.diff(lp, axis=0), axis=1).sum() == pytest.approx(1.3193, abs=1e-4)


def test_divergence_says_what_may_have_caused_it(puma560):
    with pytest.raises(tk.DivergenceError) as info:  # 90% of the reach: the arm stretches
        tk.plan(puma560, paths.tricuspid(0.2), np.zeros(6), sigma=0.01, h=0.2)
    text = str(info.value)
    assert text.startswith("the run diverged at step")
    assert "Likely causes:" in text and "90% of the arm's reach bound 1.015 m" in text
    assert "smallest singular value at q0 is 0.255 m/rad" in text
    assert "degrees" not in text
    assert isinstance(info.value.partial, tk.Result)


def test_q0_in_degrees_is_refused_before_it_can_diverge(planar5):
    # 10° for every joint, given as 10 rad: 6.9 rad outside planar5's ±π, refused up front (the
    # divergence hint "given in degrees?" stays for joints without limits, which are not checked)
    with pytest.raises(tk.InvalidInputError, match=r"q0\[0\] = 10 is outside (.|\n)*given in degrees"):
        tk.plan(
            planar5,
            paths.tricuspid(0.5),
            np.full(5, 10.0),
            sigma=0.01,
            h=0.15,
            duration=2,
            max_joint_step=1e-9,
        )
