"""Pose tasks (PoseTask(), PoseTask(free_axis=...)) on the Panda: order of the scheme, what the
orientation rows of the error are, and that the orientation is held (or left free) as asked.

Set-up throughout: Panda at PANDA_Q0 (Franka's ready pose, flange down), astroid a = 0.1 m over
T = 10 s, Taylor; plan() holds the tool orientation at R(q0) = R_d.
Orientations are recomputed here from robot.pose(q) with scipy, independently of the core's
so3 code.
"""

import functools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import taylorik as tk
from taylorik.paper.experiments import PANDA_Q0

PATH = tk.paths.astroid(a=0.1)
SIGMAS = (0.02, 0.01, 0.005)
TASKS = {
    "pose": lambda: tk.PoseTask(),
    "free-z": lambda: tk.PoseTask(free_axis="z"),
    "position": lambda: tk.PositionTask("xyz"),
}


@functools.lru_cache(maxsize=None)
def panda():
    return tk.load_robot("panda")


@functools.lru_cache(maxsize=None)
def run(task: str, sigma: float, h: float = 0.3) -> tk.Result:
    return tk.plan(panda(), PATH, PANDA_Q0, sigma=sigma, h=h, scheme="taylor", task=TASKS[task]())


def held():
    """R_d: the tool orientation at q0, which plan() holds."""
    return panda().pose(PANDA_Q0)[:3, :3]


def rotations(q):
    """Tool rotations R(q_k), (N+1, 3, 3), from robot.pose."""
    return np.array([panda().pose(qk)[:3, :3] for qk in q])


def angle_to(Rs, Rd):
    """Angle (rad) of R_k R_dᵀ for each k: how far the tool is turned from R_d."""
    return Rotation.from_matrix(Rs @ np.swapaxes(Rd, -1, -2)).magnitude()


def tilt_of_z(Rs, Rd):
    """Angle (rad) between the tool z axis and R_d's; atan2 keeps it accurate near 0."""
    u, a = Rs[:, :, 2], Rd[..., 2]
    return np.arctan2(np.linalg.norm(np.cross(u, a), axis=-1), np.sum(u * a, axis=-1))


def turn_about_z(Rs, Rd):
    """Rotation (rad) about the tool z axis relative to R_d: the angle of R_dᵀ R_k, which is
    Rz(θ) while the z axis is held (tilt ~1e-9 rad here)."""
    rel = np.swapaxes(Rd, -1, -2) @ Rs
    return np.arctan2(rel[:, 1, 0], rel[:, 0, 0])


def slope(errors):
    return float(np.polyfit(np.log(SIGMAS), np.log(errors), 1)[0])


# ---------------------------------------------------------------------------------------------
# order


@pytest.mark.parametrize("task", ["pose", "free-z"])
def test_pose_tasks_keep_fourth_order(task):
    results = [run(task, s) for s in SIGMAS]
    position = [r.max_error for r in results]
    turn = [r.max_orientation_error for r in results]
    slopes = slope(position), slope(turn)
    report = (
        f"{task}: slopes position {slopes[0]:.3f}, orientation {slopes[1]:.3f}; "
        f"max_error {position} m, max_orientation_error {turn} rad at sigma {SIGMAS}"
    )
    print(report)
    # Eq. 8 is O(σ⁴); over σ = 0.02 … 0.005 the next term of the error's expansion still shifts
    # the fitted slope by a few hundredths to a tenth (measured 3.90-3.94): 4 ± 0.2 tells fourth
    # order from third or fifth with room for that.
    for s in slopes:
        assert abs(s - 4) < 0.2, report


def test_free_axis_leaves_the_rotation_about_it_free():
    r = run("free-z", 0.005)
    Rs = rotations(r.q)
    tilt, turn = tilt_of_z(Rs, held()), turn_about_z(Rs, held())
    print(
        f"free-z, sigma 0.005: max tilt {tilt.max():.3e} rad, max turn about z {np.abs(turn).max():.3e} rad"
    )
    # the tilt is the O(σ⁴) tracking error (measured 1.8e-9 rad): 1e-6 is far above it, far
    # below any real tilt
    assert tilt.max() < 1e-6
    # the turn about z is not a task row: it drifts with the redundancy (measured 0.25 rad),
    # 1e-3 rad is ~1e6 times the tilt and far more than a held orientation could show
    assert np.abs(turn).max() > 1e-3
    assert np.abs(turn).max() > 1e5 * tilt.max()
    # and the full pose task at the same σ holds it too (both below its orientation error)
    rp = run("pose", 0.005)
    assert np.abs(turn_about_z(rotations(rp.q), held())).max() <= rp.max_orientation_error + 1e-15


def test_position_task_lets_the_orientation_drift_and_pose_task_holds_it():
    drift = angle_to(rotations(run("position", 0.01).q), held()).max()
    rp = run("pose", 0.01)
    kept = angle_to(rotations(rp.q), held()).max()
    print(
        f"sigma 0.01: orientation drift {np.degrees(drift):.2f} deg with PositionTask, "
        f"{kept:.3e} rad with PoseTask (reported {rp.max_orientation_error:.3e} rad)"
    )
    # nothing in a position task holds the orientation: measured 15°, 1° is a safe floor
    assert drift > np.radians(1)
    # with the pose task it stays at the reported error (1e-12: rounding of R_k R_dᵀ and its
    # log, ~1e-16, in numpy against Eigen; see below), itself O(σ⁴) small (4.1e-8 rad)
    assert kept == pytest.approx(rp.max_orientation_error, abs=1e-12)
    assert kept < 1e-6


# ---------------------------------------------------------------------------------------------
# what the error rows are


def test_error_columns_of_a_full_pose_task():
    r = run("pose", 0.01)
    assert r.task == "PoseTask()" and r.orientation_rows == 3
    assert r.error.shape == (len(r.t), 6) and r.axes == (0, 1, 2)
    # columns 0-2: position error in m, exactly actual − desired (the same subtraction)
    np.testing.assert_array_equal(r.error[:, :3], r.actual - r.desired)
    np.testing.assert_array_equal(r.error_norm, np.linalg.norm(r.error[:, :3], axis=1))
    # columns 3-5: the rotation vector log(R_k R_dᵀ) in rad. 1e-12 absolute: both sides round
    # products of unit-size entries (~1e-16 each) and the log of a rotation of ~1e-8 rad is
    # well conditioned, so 1e-12 is ~1e4 times the rounding and 1e-4 of the values themselves
    Rs = rotations(r.q)
    rotvec = Rotation.from_matrix(Rs @ held().T).as_rotvec()
    np.testing.assert_allclose(r.error[:, 3:], rotvec, rtol=0, atol=1e-12)
    independent = angle_to(Rs, held()).max()
    assert r.max_orientation_error == pytest.approx(independent, abs=1e-12)
    assert 0 < r.max_orientation_error < 1e-6  # not vacuous: 4.1e-8 rad measured


def test_error_columns_of_a_free_axis_task():
    r = run("free-z", 0.01)
    assert r.task == "PoseTask(free_axis='z')" and r.orientation_rows == 2
    assert r.error.shape == (len(r.t), 5)
    np.testing.assert_array_equal(r.error[:, :3], r.actual - r.desired)
    # columns 3-4: (b1·u, b2·u), u the tool z axis, b1, b2 the held frame's x and y axes: the
    # sine of the tilt split on two axes (1e-12 as above)
    Rs = rotations(r.q)
    u = Rs[:, :, 2]
    np.testing.assert_allclose(r.error[:, 3:], u @ held()[:, :2], rtol=0, atol=1e-12)
    independent = tilt_of_z(Rs, held()).max()
    assert r.max_orientation_error == pytest.approx(independent, abs=1e-12)
    assert 0 < r.max_orientation_error < 1e-6


def test_position_task_has_no_orientation_error():
    r = run("position", 0.01)
    assert r.orientation_rows == 0 and r.error.shape == (len(r.t), 3)
    assert r.max_orientation_error is None
    assert r.task == "PositionTask('xyz')"


@pytest.mark.parametrize("task", ["pose", "free-z"])
def test_pose_result_saves_and_loads(task, tmp_path):
    r = run(task, 0.01)
    r.save(tmp_path / "run.npz")
    back = tk.Result.load(tmp_path / "run.npz")
    assert back.task == r.task and back.orientation_rows == r.orientation_rows
    assert back.max_orientation_error == r.max_orientation_error  # same arrays, same reduction
    assert back.max_error == r.max_error
    for name in ("t", "q", "desired", "velocity", "actual", "error"):
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))


# ---------------------------------------------------------------------------------------------
# a desired orientation that moves


OMEGA = np.array([0.0, 0.0, 0.05])  # rad/s, base frame


def rotating(sigma):
    """plan()'s anchored samples with R_d(t) = exp(t ω) R(q0): Ṙ_d = [ω]× R_d, ω in the base frame."""
    robot = panda()
    t = np.arange(int(round(PATH.period / sigma)) + 1) * sigma
    p = PATH.position(t) + (robot.position(PANDA_Q0) - PATH.shape(np.zeros(1))[0])
    R = Rotation.from_rotvec(t[:, None] * OMEGA).as_matrix() @ held()
    return p, PATH.velocity(t), R, np.tile(OMEGA, (t.size, 1))


def test_tool_follows_a_rotating_orientation():
    sigma, h = 0.01, 0.3
    p, v, R, W = rotating(sigma)
    r = tk.plan_samples(
        panda(), p, v, PANDA_Q0, sigma, h, "taylor", task=tk.PoseTask(), orientation=R, angular_velocity=W
    )
    Rs = rotations(r.q)
    to_desired = angle_to(Rs, R)
    turned = angle_to(Rs[-1:], held()[None])[0]
    # the same run with the desired angular velocity left out (set to 0)
    lagging = tk.plan_samples(
        panda(),
        p,
        v,
        PANDA_Q0,
        sigma,
        h,
        "taylor",
        task=tk.PoseTask(),
        orientation=R,
        angular_velocity=np.zeros_like(W),
    )
    print(
        f"rotating R_d, sigma {sigma}: max_orientation_error {r.max_orientation_error:.3e} rad "
        f"(independent {to_desired.max():.3e}), max_error {r.max_error:.3e} m, tool turned "
        f"{turned:.12f} rad (T|ω| = 0.5); with angular_velocity = 0: "
        f"{lagging.max_orientation_error:.3e} rad"
    )
    # O(σ⁴)-small as with a held orientation (measured 4.4e-8 rad, against 4.1e-8 held)
    assert r.max_orientation_error < 1e-6
    assert r.max_error < 1e-6  # the position keeps its accuracy too (4.7e-8 m measured)
    assert r.max_orientation_error == pytest.approx(to_desired.max(), abs=1e-12)  # as above
    # the tool did turn: by T|ω| = 0.5 rad about z, to within its tracking error
    assert turned == pytest.approx(0.5, abs=1e-6)
    # ω enters where ṗ does: leaving it out costs the feed-forward, and in steady state the
    # feedback h e must make up b σ |ω| (b = 2): an O(σ) lag ~1e4 times larger (measured
    # 3.33335e-3 rad, 6e-6 off the formula; 5% leaves room for the start of the run)
    assert lagging.max_orientation_error == pytest.approx(2 * sigma * 0.05 / h, rel=0.05)
    assert lagging.max_orientation_error > 1e3 * r.max_orientation_error


def test_rotating_orientation_keeps_fourth_order():
    errors = []
    for sigma in SIGMAS:
        p, v, R, W = rotating(sigma)
        errors.append(
            tk.plan_samples(
                panda(),
                p,
                v,
                PANDA_Q0,
                sigma,
                0.3,
                "taylor",
                task=tk.PoseTask(),
                orientation=R,
                angular_velocity=W,
            ).max_orientation_error
        )
    s = slope(errors)
    print(f"rotating R_d: orientation slope {s:.3f}, errors {errors} rad at sigma {SIGMAS}")
    assert abs(s - 4) < 0.2, (s, errors)  # as in test_pose_tasks_keep_fourth_order
