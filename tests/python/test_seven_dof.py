"""The bundled 7-DOF arms (urdf/panda.urdf, urdf/iiwa14.urdf) against their published parameters.

The DH products are written out here from the published tables, not read from the URDFs. The
arms are loaded by file path (tests/python/../../urdf), so the tests run against this checkout's
files even where the installed taylorik predates them.
"""

import ast
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import taylorik as tk

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
URDF = ROOT / "urdf"


def dh(a, d, alpha, theta):
    """Standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
    )


def mdh(a, d, alpha, theta):
    """Modified (Craig) DH: Rx(alpha) Tx(a) Tz(d) Rz(theta)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -d * sa], [st * sa, ct * sa, ca, d * ca], [0, 0, 0, 1]]
    )


P = np.pi
ARMS = {
    # Franka's modified DH table (frankaemika.github.io/docs/control_parameters.html), flange
    # 0.107 m beyond joint 7; limits, velocities and torques from Franka's datasheet.
    "panda": dict(
        file="panda.urdf",
        base="panda_link0",
        tip="panda_link8",
        dh=mdh,
        a=[0, 0, 0, 0.0825, -0.0825, 0, 0.088],
        d=[0.333, 0, 0.316, 0, 0.384, 0, 0],
        alpha=[0, -P / 2, P / 2, P / 2, -P / 2, P / 2, P / 2],
        flange=0.107,
        lower=[-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
        upper=[2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
        velocity=[2.1750] * 4 + [2.6100] * 3,
        effort=[87] * 4 + [12] * 3,
        joints=[f"panda_joint{i}" for i in range(1, 8)],
        # Franka's "ready" pose: elbow and wrist bent, flange pointing down at (0.307, 0, 0.590) m;
        # every joint >= 0.34 rad inside its limits along the plan below, smallest singular
        # value of the position Jacobian 0.24 m/rad.
        q0=[0, -P / 4, 0, -3 * P / 4, 0, P / 2, P / 4],
    ),
    # KUKA LBR iiwa 14 R820, standard DH (d7 = 0.126 m: the media flange); datasheet limits in
    # degrees and degrees per second, torques in N m.
    "iiwa14": dict(
        file="iiwa14.urdf",
        base="iiwa_link_0",
        tip="iiwa_link_ee",
        dh=dh,
        a=[0] * 7,
        d=[0.36, 0, 0.42, 0, 0.40, 0, 0.126],
        alpha=[-P / 2, P / 2, P / 2, -P / 2, -P / 2, P / 2, 0],
        flange=0.0,
        lower=np.radians([-170, -120, -170, -120, -170, -120, -175]),
        upper=np.radians([170, 120, 170, 120, 170, 120, 175]),
        velocity=np.radians([85, 85, 100, 75, 130, 135, 135]),
        effort=[320, 320, 176, 176, 110, 40, 40],
        joints=[f"iiwa_joint_{i}" for i in range(1, 8)],
        # Shoulder forward 45°, elbow bent 60°, wrist 45°: tip at (0.746, 0, 0.444) m, away from
        # the stretched (q4 = 0) and aligned-axes (q2 = 0, q6 = 0) singularities; every joint
        # >= 0.5 rad inside its limits along the plan below, smallest singular value 0.25 m/rad.
        # (The straight-up q = 0 is singular: the tip cannot move along z.)
        q0=[0, P / 4, 0, -P / 3, 0, P / 4, 0],
    ),
}
NAMES = list(ARMS)


@pytest.fixture(scope="module", params=NAMES)
def arm(request):
    spec = ARMS[request.param]
    return request.param, spec, tk.Robot.from_urdf(URDF / spec["file"], spec["base"], spec["tip"])


def dh_pose(spec, q):
    T = np.eye(4)
    for i in range(7):
        T = T @ spec["dh"](spec["a"][i], spec["d"][i], spec["alpha"][i], q[i])
    F = np.eye(4)
    F[2, 3] = spec["flange"]
    return T @ F


def test_pose_is_the_published_dh_product(arm, rng):
    name, spec, robot = arm
    assert robot.dof == 7
    for _ in range(50):
        q = rng.uniform(spec["lower"], spec["upper"])  # the datasheet's limits, not the URDF's
        T, D = robot.pose(q), dh_pose(spec, q)
        # Same rotations and translations in another grouping: rounding only (~1e-15 for a
        # ~1 m reach); 1e-12 leaves margin and a wrong parameter (>= 1e-4) shows.
        np.testing.assert_allclose(T[:3, 3], D[:3, 3], atol=1e-12, rtol=0, err_msg=f"{name} position")
        np.testing.assert_allclose(T[:3, :3], D[:3, :3], atol=1e-12, rtol=0, err_msg=f"{name} rotation")


def test_zero_poses():
    panda = tk.Robot.from_urdf(URDF / "panda.urdf", "panda_link0", "panda_link8")
    iiwa = tk.Robot.from_urdf(URDF / "iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee")
    # Franka's zero pose: flange at (a4 + a5 + a7, 0, d1 + d3 + d5 - dF), pointing down.
    T = panda.pose(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.088, 0, 0.926], atol=1e-15, rtol=0)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1, -1]), atol=1e-15, rtol=0)
    # iiwa straight up: 0.36 + 0.42 + 0.40 + 0.126 m, the base's orientation (rounding only).
    T = iiwa.pose(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0, 0, 1.306], atol=1e-15, rtol=0)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-15, rtol=0)


def test_joint_names_and_limits_are_the_datasheets(arm):
    name, spec, robot = arm
    assert robot.base == spec["base"] and robot.tip == spec["tip"]
    assert robot.joint_names == tuple(spec["joints"])
    # The URDF holds the datasheet values as decimals that round-trip to the nearest double
    # (Panda as printed, iiwa deg·π/180), so they read back to the last bit or two.
    np.testing.assert_array_max_ulp(robot.lower, np.asarray(spec["lower"], float), maxulp=4)
    np.testing.assert_array_max_ulp(robot.upper, np.asarray(spec["upper"], float), maxulp=4)


def test_urdf_velocity_and_effort_limits_are_the_datasheets(arm):
    """Read from the file itself: the Robot does not expose them (see the next test)."""
    name, spec, _ = arm
    root = ET.parse(URDF / spec["file"]).getroot()
    limits = {j.get("name"): j.find("limit") for j in root.iter("joint") if j.get("type") == "revolute"}
    assert list(limits) == spec["joints"]
    velocity = [float(limits[j].get("velocity")) for j in spec["joints"]]
    effort = [float(limits[j].get("effort")) for j in spec["joints"]]
    np.testing.assert_array_max_ulp(np.array(velocity), np.asarray(spec["velocity"], float), maxulp=4)
    np.testing.assert_array_equal(effort, spec["effort"])


def test_robot_velocity_limits_are_the_datasheets(arm):
    name, spec, robot = arm
    np.testing.assert_array_max_ulp(
        np.asarray(robot.max_velocity, float), np.asarray(spec["velocity"], float), maxulp=4
    )


def test_registered_in_bundled_robots():
    """BUNDLED_ROBOTS of this checkout's robot.py (read from the source: the installed package
    may be older) names these files, bases and tips."""
    tree = ast.parse((ROOT / "python" / "taylorik" / "robot.py").read_text())
    node = next(
        n
        for n in tree.body
        if isinstance(n, ast.Assign) and any(getattr(t, "id", None) == "BUNDLED_ROBOTS" for t in n.targets)
    )
    bundled = ast.literal_eval(node.value)
    for name, spec in ARMS.items():
        assert bundled[name] == (spec["file"], spec["base"], spec["tip"])


@pytest.mark.parametrize("name", NAMES)
def test_load_robot_by_name(name):
    if name not in tk.BUNDLED_ROBOTS:
        pytest.skip(f"the installed taylorik predates the bundled {name!r}")
    spec = ARMS[name]
    robot = tk.load_robot(name)
    assert (robot.base, robot.tip, robot.dof) == (spec["base"], spec["tip"], 7)


def test_plan_an_astroid(arm):
    name, spec, robot = arm
    res = tk.plan(robot, tk.paths.astroid(a=0.1), spec["q0"], sigma=0.01, h=0.2)
    # Taylor's error is O(σ⁴): at σ = 0.01 s on a 0.1 m astroid it is O(1e-7) m (about 7e-8 m
    # on both arms). 1e-5 m is far above that: this only shows the arm is usable by the
    # planner from q0 (no singularity, no divergence, limits respected), not the accuracy.
    assert res.max_error < 1e-5, f"{name}: {res.max_error}"
    assert res.limit_violations == {}, f"{name}: {res.limit_violations}"
