"""What a controller or a ROS stack needs from a Result: q̇, q̈, speed-limit checks, CSV with
units, ROS 2 JointTrajectory as a dict and as YAML; round trips from a CSV path."""

import csv
import os

import numpy as np
import pytest

import taylorik as tk
from taylorik import paths
from taylorik.export import yaml_text

try:
    import yaml  # PyYAML: the reader `ros2 topic pub` uses (dask, a CI extra, brings it)
except ImportError:
    yaml = None
needs_yaml = pytest.mark.skipif(yaml is None, reason="PyYAML is not installed")


@pytest.fixture(scope="module")
def run(puma560):
    return tk.plan(puma560, paths.astroid(0.15), np.zeros(6), sigma=0.01, h=0.2)


def test_results_carry_speed_limits_and_units(run, puma560, features_urdf):
    np.testing.assert_array_equal(run.max_velocity, puma560.max_velocity)
    assert run.joint_units == ("rad",) * 6
    robot = tk.Robot.from_urdf_file(features_urdf, "base_link", "tool0")  # j3 is prismatic
    res = tk.plan(robot, paths.circle(0.01), np.array([0.1, 0.2, 0.1, 0.3]), sigma=0.01, h=0.2, duration=0.2)
    assert res.joint_units == ("rad", "rad", "m", "rad")
    assert res.csv_header()[1:5] == ["q_j1 [rad]", "q_j2 [rad]", "q_j3 [m]", "q_j4 [rad]"]
    assert res.csv_header()[7] == "qdot_j3 [m/s]"


def test_qdot_is_the_velocity_the_step_takes_with_the_papers_mu(run, puma560):
    # q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k (Eq. 8, b = 2): q̇_k is the step's increment over bσ.
    # The two sides differ by the rounding of a sum of five terms of size |q| ≤ 3 rad, a
    # subtraction and a division: some 8 ulps of 3 rad (3.6e-15) over bσ = 0.02 s, hence
    # 2e-13 rad/s (measured 8e-15).
    f = tk.formula("taylor")
    s, k = f.steps, np.arange(f.steps - 1, len(run.q) - 1)
    base = sum(c * run.q[k - j] for j, c in enumerate(f.c))
    np.testing.assert_allclose(run.qdot[k], (run.q[k + 1] - base) / (f.b * 0.01), rtol=0, atol=2e-13)

    # and it is Eq. 4 at q_k with μ = h/(bσ) (the paper's h = 2μσ), J⁺ from numpy's pinv;
    # pinv and the core's Cholesky solve of J Jᵀ agree to about κ(J)² ε relative: κ < 5 on
    # these rows (asserted), 25 ε = 5.6e-15, hence 1e-13 of the largest entry (measured 3e-18)
    def check(i, mu):
        J = puma560.jacobian(run.q[i])[:3]
        assert np.linalg.cond(J) < 5
        want = np.linalg.pinv(J) @ (run.velocity[i] - mu * run.error[i])
        np.testing.assert_allclose(run.qdot[i], want, rtol=0, atol=1e-13 * max(np.abs(want).max(), 1e-3))

    for i in (s, len(run.q) // 2, len(run.q) - 1):
        check(i, 0.2 / (f.b * 0.01))
    assert s == 5
    # In the (rk4) start-up, b = 1: Eq. 4 at q_k with μ = h/σ (an rk4 step is not q_k + σ q̇_k)
    for i in range(s - 1):
        check(i, 0.2 / 0.01)
    # and an Euler start-up step (Eq. 9) is q_k + σ q̇_k, to the rounding of one addition
    euler = tk.plan(puma560, paths.astroid(0.15), np.zeros(6), sigma=0.01, h=0.2, startup="euler")
    np.testing.assert_allclose(
        euler.q[1:s], euler.q[: s - 1] + 0.01 * euler.qdot[: s - 1], rtol=0, atol=4 * np.finfo(float).eps
    )


def test_qddot_is_the_central_difference_of_qdot(run):
    np.testing.assert_array_equal(run.qddot, np.gradient(run.qdot, 0.01, axis=0, edge_order=2))
    # second-order differences are exact on a quadratic
    t = np.arange(6) * 0.1
    res = tk.Result(
        t=t,
        q=np.zeros((6, 1)),
        desired=np.zeros((6, 1)),
        velocity=np.zeros((6, 1)),
        actual=np.zeros((6, 1)),
        error=np.zeros((6, 1)),
        axes=(0,),
        scheme="taylor",
        sigma=0.1,
        h=0.2,
        qdot=(3 * t**2 - t)[:, None],
    )
    np.testing.assert_allclose(res.qddot[:, 0], 6 * t - 1, atol=1e-13)


def test_velocity_violations_name_joint_times_and_excess(run):
    assert run.velocity_violations == {}  # PUMA560 at 3 rad/s: far inside on this path
    slow = tk.Result(
        **{
            **{
                f: getattr(run, f)
                for f in (
                    "t",
                    "q",
                    "desired",
                    "velocity",
                    "actual",
                    "error",
                    "axes",
                    "scheme",
                    "sigma",
                    "h",
                    "joint_names",
                    "qdot",
                )
            },
            "max_velocity": np.array([np.inf, 0.01, np.inf, np.inf, np.inf, np.inf]),
        }
    )
    v = slow.velocity_violations
    assert list(v) == [run.joint_names[1]]
    fast = np.flatnonzero(np.abs(run.qdot[:, 1]) > 0.01)
    first, last, excess = v[run.joint_names[1]]
    assert (first, last) == (run.t[fast[0]], run.t[fast[-1]])
    assert excess == pytest.approx(np.abs(run.qdot[:, 1]).max() - 0.01)


def test_save_and_load_keep_the_new_fields(run, tmp_path):
    run.save(tmp_path / "r.npz")
    back = tk.Result.load(tmp_path / "r.npz")
    np.testing.assert_array_equal(back.max_velocity, run.max_velocity)
    assert back.joint_units == run.joint_units


def test_joint_trajectory_has_the_ros2_message_shape(run):
    msg = run.to_joint_trajectory()
    assert set(msg) == {"header", "joint_names", "points"}
    assert msg["joint_names"] == list(run.joint_names)
    assert len(msg["points"]) == len(run.t)
    p = msg["points"][123]
    assert set(p) == {"positions", "velocities", "time_from_start"}
    assert p["positions"] == run.q[123].tolist() and p["velocities"] == run.qdot[123].tolist()
    assert p["time_from_start"] == {"sec": 1, "nanosec": 230_000_000}
    assert msg["points"][-1]["time_from_start"] == {"sec": 10, "nanosec": 0}
    thin = run.to_joint_trajectory(stride=300, accelerations=True)
    times = [q["time_from_start"]["sec"] + q["time_from_start"]["nanosec"] * 1e-9 for q in thin["points"]]
    assert times == pytest.approx([0, 3, 6, 9, 10])  # every 300th sample and the last one
    assert thin["points"][1]["accelerations"] == run.qddot[300].tolist()


@needs_yaml
def test_ros_yaml_reads_back_exactly(run, tmp_path):
    target = tmp_path / "trajectory.yaml"
    run.to_ros_yaml(target, stride=7)
    loaded = yaml.safe_load(target.read_text())
    assert loaded == run.to_joint_trajectory(stride=7)  # floats by repr: exact
    assert target.read_text().startswith("# trajectory_msgs/msg/JointTrajectory")


@needs_yaml
def test_yaml_floats_are_floats_for_yaml_1_1_readers():
    text = yaml_text(
        {
            "points": [{"positions": [1e-05, -2e20, 0.5, 3.0, -0.0, 5e-324]}],
            "joint_names": ['a "quoted", name', "ü"],
        }
    )
    back = yaml.safe_load(text)
    assert back["points"][0]["positions"] == [1e-05, -2e20, 0.5, 3.0, -0.0, 5e-324]
    assert all(isinstance(v, float) for v in back["points"][0]["positions"])
    assert back["joint_names"] == ['a "quoted", name', "ü"]


def test_a_failed_row_cannot_be_sent(run):
    qdot = run.qdot.copy()
    qdot[57, 2] = np.nan  # as a diverged run's last row
    fields = ("t", "q", "desired", "velocity", "actual", "error", "axes", "scheme", "sigma", "h")
    broken = tk.Result(**{f: getattr(run, f) for f in fields}, qdot=qdot)
    with pytest.raises(tk.InvalidInputError, match=r"velocities are not finite at row 57 \(t = 0.57 s\)"):
        broken.to_joint_trajectory()
    broken.to_joint_trajectory(stride=100)  # row 57 not sent: fine
    with pytest.raises(tk.InvalidInputError, match="stride = 0"):
        run.to_joint_trajectory(stride=0)


@needs_yaml
def test_csv_path_to_plan_to_csv_and_yaml_round_trip(tmp_path, puma560):
    # a path written as CSV (17 digits: exact), planned, written out, read back
    t = np.arange(0, 4.0001, 0.25)
    p = np.stack([0.05 * np.sin(t), 0.03 * t, 0.02 * np.cos(t) - 0.02], axis=1)
    with open(tmp_path / "path.csv", "w") as fh:
        fh.write("t,x,y,z\n")
        np.savetxt(fh, np.column_stack([t, p]), delimiter=",", fmt="%.17g")
    path = paths.from_csv(tmp_path / "path.csv")
    direct = paths.waypoints(t, p)
    res = tk.plan(puma560, path, np.zeros(6), sigma=0.01, h=0.2, startup="rk4")
    np.testing.assert_array_equal(
        res.desired, tk.plan(puma560, direct, np.zeros(6), sigma=0.01, h=0.2, startup="rk4").desired
    )
    assert res.max_error < 1e-5  # σ = 10 ms; the spline stops at rest at both ends
    res.to_csv(tmp_path / "out.csv")
    res.to_ros_yaml(tmp_path / "out.yaml")
    with open(tmp_path / "out.csv", newline="") as fh:
        header = next(csv.reader(fh))
    table = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)
    assert header[0] == "t [s]" and header[7] == f"qdot_{res.joint_names[0]} [rad/s]"
    assert header[-1] == "error_norm [m]" and len(header) == table.shape[1]
    np.testing.assert_array_equal(table[:, 0], res.t)
    np.testing.assert_array_equal(table[:, 1:7], res.q)
    np.testing.assert_array_equal(table[:, 7:13], res.qdot)
    np.testing.assert_array_equal(table[:, 13:16], res.desired)
    np.testing.assert_array_equal(table[:, -1], res.error_norm)
    msg = yaml.safe_load((tmp_path / "out.yaml").read_text())
    np.testing.assert_array_equal([pt["positions"] for pt in msg["points"]], res.q)
    np.testing.assert_array_equal([pt["velocities"] for pt in msg["points"]], res.qdot)
    assert sorted(os.listdir(tmp_path)) == ["out.csv", "out.yaml", "path.csv"]  # no temporaries


def test_yaml_onto_a_missing_folder_fails_cleanly(run, tmp_path):
    with pytest.raises(OSError):
        run.to_ros_yaml(tmp_path / "missing" / "t.yaml")
    assert os.listdir(tmp_path) == []
