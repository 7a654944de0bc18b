"""Real public arm URDFs (tests/data/public, see SOURCES.md) and synthetic one-joint
models with the axis anywhere on the sphere: each loads, the one-pass kinematics
equal KDL's to rounding, and KDL agrees with an independent forward kinematics
written here from the XML.

Tolerances. Both backends evaluate the same product of rigid transforms in
different orders, so they differ only by rounding: a few units in the last
place of each entry, i.e. ~1e-16 relative to the entry's scale. Rotation
entries and the angular Jacobian rows are of size ≤ 1; positions and the linear
Jacobian rows are of size ≤ the arm's size L (the sum of the joint offsets on the
chain, in m). So 1e-15 · (1 + L), absolute and per entry, is about 4.5 ulps of
a unit entry plus 4.5 ulps of L: a few ulps of the positions, and two orders
of magnitude below the 1e-13..1e-10 m seen when an axis near ±z is
constructed badly. It is tight, not loose: over 3000 random q the arms that
load correctly today reach 0.24 to 1.1 of it (1.1: the xArm 6, six joints, in
rotation entries), and on the 28 fixed q used here at most 0.76 (so100-arm);
the synthetic one-joint models reach about 0.5 for axes within 105° of +z
(KDL against the numpy reference: about 0.5 for every axis), and more only as
the axis nears −z, which is the bug. The independent numpy implementation rounds
differently again (its own rpy → matrix and Rodrigues formulae), and is held
to 1e-14 · (1 + L).
"""

import math
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import taylorik as tk

PUBLIC = pathlib.Path(__file__).resolve().parent.parent / "data" / "public"

ROUNDING = 1e-15  # × (1 + L): onepass against KDL
INDEPENDENT = 1e-14  # × (1 + L): numpy forward kinematics against KDL

# id -> (file, base link, tip link): the arm's base to its flange or tool link.
ARMS = {
    "so100": ("so100.urdf", "base", "jaw"),  # includes the gripper joint, rpy="0 3.14158 0"
    "so100-arm": ("so100.urdf", "base", "gripper"),  # the 5-DOF arm alone
    "panda": ("panda.urdf", "panda_link0", "panda_link8"),
    "iiwa14": ("iiwa14.urdf", "base", "iiwa_link_ee"),
    "ur3e": ("ur3e.urdf", "ur_base_link", "ur_tool0"),
    "ur10": ("ur10.urdf", "world", "tool0"),
    "gen3": ("gen3.urdf", "base_link", "end_effector_link"),  # continuous; joint_1 rpy="3.1416 …"
    "j2n6s300": ("j2n6s300.urdf", "base", "j2n6s300_end_effector"),  # continuous; rpy="0 π 0"
    "xarm6": ("xarm6.urdf", "world", "link_tcp"),
}
ARM_IDS = list(ARMS)


# ---------------------------------------------------------------------------
# Independent forward kinematics from an ElementTree parse of the URDF
# ---------------------------------------------------------------------------


def _vector(element, attribute, default):
    if element is None or element.get(attribute) is None:
        return np.array(default, dtype=float)
    return np.array([float(v) for v in element.get(attribute).split()], dtype=float)


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _transform(R=np.eye(3), p=np.zeros(3)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _rodrigues(axis, angle):
    """Rotation by ``angle`` about the unit vector ``axis``."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


class Chain:
    """The joints from ``base`` to ``tip`` read with ElementTree, nothing from taylorik."""

    def __init__(self, xml_text, base, tip):
        root = ET.fromstring(xml_text)
        by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
        joints, link = [], tip
        while link != base:
            joint = by_child[link]  # KeyError: base is not an ancestor of tip
            joints.append(joint)
            link = joint.find("parent").get("link")
        self.joints = []  # (type, origin 4×4, unit axis) base → tip
        self.size = 0.0  # sum of the joint offsets on the chain (m)
        for joint in reversed(joints):
            origin = joint.find("origin")
            xyz = _vector(origin, "xyz", [0, 0, 0])
            roll, pitch, yaw = _vector(origin, "rpy", [0, 0, 0])
            T = _transform(_rot_z(yaw) @ _rot_y(pitch) @ _rot_x(roll), xyz)
            axis = _vector(joint.find("axis"), "xyz", [1, 0, 0])  # the URDF default
            kind = joint.get("type")
            if kind in ("revolute", "continuous", "prismatic"):
                axis = axis / np.linalg.norm(axis)
            self.joints.append((kind, T, axis))
            self.size += float(np.linalg.norm(xyz))

    @property
    def dof(self):
        return sum(kind != "fixed" for kind, _, _ in self.joints)

    def evaluate(self, q):
        """Tip pose (4×4) and the 6×dof geometric Jacobian at the tip origin, base frame."""
        T = np.eye(4)
        frames = []  # (kind, joint origin, joint axis) in the base frame
        i = 0
        for kind, origin, axis in self.joints:
            T = T @ origin
            if kind == "fixed":
                continue
            frames.append((kind, T[:3, 3].copy(), T[:3, :3] @ axis))
            if kind == "prismatic":
                T = T @ _transform(p=q[i] * axis)
            else:
                T = T @ _transform(R=_rodrigues(axis, q[i]))
            i += 1
        J = np.zeros((6, len(frames)))
        for k, (kind, p, z) in enumerate(frames):
            if kind == "prismatic":
                J[:3, k] = z
            else:
                J[:3, k] = np.cross(z, T[:3, 3] - p)
                J[3:, k] = z
        return T, J


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------


def _arm(arm_id):
    file, base, tip = ARMS[arm_id]
    path = PUBLIC / file
    return path, base, tip, Chain(path.read_text(), base, tip)


def _sample_q(robot, count=20, seed=2026):
    """``count`` random q within the limits (continuous joints over ±2π), then rows
    with every joint near ±π (clipped to its limits)."""
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(robot.lower), robot.lower, -2 * np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, 2 * np.pi)
    rows = [rng.uniform(lower, upper) for _ in range(count)]
    for sign in (1.0, -1.0):
        for eps in (0.0, 1e-9, -1e-9, 1e-6):
            rows.append(np.clip(np.full(robot.dof, sign * (np.pi - eps)), lower, upper))
    return rows


def _assert_close(actual, expected, tol, what, q):
    actual, expected = np.asarray(actual), np.asarray(expected)
    err = float(np.max(np.abs(actual - expected)))
    assert err <= tol, (
        f"{what}: max |difference| = {err:.3g} > tolerance {tol:.3g} "
        f"({err / tol:.3g}× the bound) at q = {np.array2string(np.asarray(q), precision=17)}"
    )


# ---------------------------------------------------------------------------
# Real arms
# ---------------------------------------------------------------------------


def test_every_public_file_is_used_and_listed_in_sources():
    files = {p.name for p in PUBLIC.glob("*.urdf")}
    assert files == {file for file, _, _ in ARMS.values()}
    sources = (PUBLIC / "SOURCES.md").read_text()
    for name in files:
        assert f"| {name} |" in sources, name


@pytest.mark.parametrize("arm_id", ARM_IDS)
def test_public_arm_loads(arm_id):
    path, base, tip, chain = _arm(arm_id)
    robot = tk.Robot.from_urdf(path, base, tip)
    assert robot.base == base and robot.tip == tip
    assert robot.dof == chain.dof
    kinds = {j.get("name"): j.get("type") for j in ET.parse(path).getroot().findall("joint")}
    for name, lo, hi in zip(robot.joint_names, robot.lower, robot.upper):
        if kinds[name] == "continuous":
            assert np.isneginf(lo) and np.isposinf(hi), name
        else:
            assert np.isfinite(lo) and np.isfinite(hi) and lo <= hi, name


@pytest.mark.parametrize("arm_id", ARM_IDS)
def test_public_arm_onepass_equals_kdl(arm_id):
    path, base, tip, chain = _arm(arm_id)
    robot = tk.Robot.from_urdf(path, base, tip)
    tol = ROUNDING * (1 + chain.size)
    for q in _sample_q(robot):
        _assert_close(robot.pose(q), robot.pose(q, backend="kdl"), tol, f"{arm_id} pose onepass vs kdl", q)
        _assert_close(
            robot.jacobian(q), robot.jacobian(q, backend="kdl"), tol, f"{arm_id} jacobian onepass vs kdl", q
        )


@pytest.mark.parametrize("arm_id", ARM_IDS)
def test_public_arm_kdl_equals_independent_numpy_kinematics(arm_id):
    path, base, tip, chain = _arm(arm_id)
    robot = tk.Robot.from_urdf(path, base, tip)
    tol = INDEPENDENT * (1 + chain.size)
    for q in _sample_q(robot):
        T, J = chain.evaluate(q)
        _assert_close(robot.pose(q, backend="kdl"), T, tol, f"{arm_id} pose kdl vs numpy", q)
        _assert_close(robot.jacobian(q, backend="kdl"), J, tol, f"{arm_id} jacobian kdl vs numpy", q)


@pytest.mark.parametrize("arm_id", ARM_IDS)
def test_public_arm_onepass_equals_independent_numpy_kinematics(arm_id):
    # The comparison the issue reports (3.2e-13 m on a public 6-DOF arm with
    # continuous joints); it follows from the two tests above, and says so
    # directly in the terms of the issue.
    path, base, tip, chain = _arm(arm_id)
    robot = tk.Robot.from_urdf(path, base, tip)
    tol = INDEPENDENT * (1 + chain.size)
    for q in _sample_q(robot):
        T, J = chain.evaluate(q)
        _assert_close(robot.pose(q), T, tol, f"{arm_id} pose onepass vs numpy", q)
        _assert_close(robot.jacobian(q), J, tol, f"{arm_id} jacobian onepass vs numpy", q)


def test_independent_kinematics_is_itself_right():
    """The numpy reference against a hand-computed two-joint pose and central differences."""
    xml = """<robot name="t"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="r" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="p" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="1 0 0"/><axis xyz="2 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
      <joint name="f" type="fixed"><parent link="c"/><child link="d"/><origin xyz="0 0 0.5"/></joint>
    </robot>"""
    chain = Chain(xml, "a", "d")
    T, J = chain.evaluate(np.array([0.0, 0.25]))
    # yaw 90°: the x offset of 1 + 0.25 m along the (normalised) x axis lands on +y.
    np.testing.assert_allclose(T[:3, 3], [0, 1.25, 1.5], atol=1e-15)
    q = np.array([0.3, 0.2])
    T, J = chain.evaluate(q)
    for i in range(2):
        dq = np.zeros(2)
        dq[i] = 1e-6
        Tp, Tm = chain.evaluate(q + dq)[0], chain.evaluate(q - dq)[0]
        np.testing.assert_allclose(J[:3, i], (Tp[:3, 3] - Tm[:3, 3]) / 2e-6, atol=1e-9)
    np.testing.assert_allclose(J[3:, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(J[3:, 1], [0, 0, 0], atol=0)


# ---------------------------------------------------------------------------
# Synthetic: one joint, axis over the whole sphere, and at and near ±z
# ---------------------------------------------------------------------------

PI = math.pi
DELTAS = (1e-3, 1e-5, 1e-7, 1e-9)
CHILD_XYZ, CHILD_RPY = (0.3, 0.2, -0.1), (0.4, -0.5, 0.6)
JOINT_XYZ = (0.1, -0.2, 0.3)


def _fibonacci_rpy(count=26):
    """rpy = (0, θ, φ) turning z to ``count`` directions spread over the sphere."""
    out = []
    for k in range(count):
        z = 1 - 2 * (k + 0.5) / count
        out.append((0.0, math.acos(z), (k * PI * (3 - math.sqrt(5))) % (2 * PI) - PI))
    return out


RPY_CASES = [
    (0.0, 0.0, 0.0),
    (PI, 0.0, 0.0),
    (0.0, PI, 0.0),
    (-PI, 0.0, 0.0),
    (0.0, -PI, 0.0),
    (PI / 2, 0.0, 0.0),
    (0.0, PI / 2, 0.0),
    (PI, 0.0, 0.7),
    (0.0, PI, -1.1),
    (PI, PI, PI),
    # literals as CAD exporters write them
    (0.0, 3.14158, 0.0),
    (3.14159, 0.0, 0.0),
    (3.14, 0.0, 0.0),
    (3.141, 0.0, 0.0),
    (0.0, 3.1416, 0.0),
    (3.1416, 0.0, 0.0),
    (-1.5708, 3.1415, 3.14159265359),
]
for d in DELTAS:
    RPY_CASES += [
        (0.0, PI - d, 0.0),
        (PI - d, 0.0, 0.0),
        (d, 0.0, 0.0),
        (0.0, d, 0.0),
        (-(PI - d), 0.0, 0.0),
        (0.0, -d, 0.0),
        (PI + d, 0.0, 0.0),
        (PI - d, d, 0.7),
    ]
RPY_CASES += _fibonacci_rpy()

AXIS_CASES = [
    "0 0 1",
    "0 0 -1",
    "1e-9 0 -1",
    "0 1e-9 1",
    "1e-9 1e-9 -1",
    "-1e-9 0 1",
    "1e-7 0 -1",
    "1e-5 0 -1",
    "1e-3 0 -1",
    "0 -1e-12 -1",
    "0 0 -2",
    "1 1 0",
    "1 0 0",
]

Q_VALUES = (0.0, 0.3, -1.2, 2.5, PI, -PI, PI - 1e-9)


def _one_joint_urdf(kind, rpy, axis):
    f = "{:.17g}".format
    return f"""<robot name="one_joint">
  <link name="base"/><link name="l1"/><link name="tip"/>
  <joint name="j" type="{kind}">
    <parent link="base"/><child link="l1"/>
    <origin xyz="{" ".join(map(f, JOINT_XYZ))}" rpy="{" ".join(map(f, rpy))}"/>
    <axis xyz="{axis}"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
  <joint name="child" type="fixed">
    <parent link="l1"/><child link="tip"/>
    <origin xyz="{" ".join(map(f, CHILD_XYZ))}" rpy="{" ".join(map(f, CHILD_RPY))}"/>
  </joint>
</robot>"""


SYNTHETIC = (
    [(kind, rpy, "0 0 1") for kind in ("revolute", "prismatic") for rpy in RPY_CASES]
    + [(kind, (0.0, 0.0, 0.0), axis) for kind in ("revolute", "prismatic") for axis in AXIS_CASES]
    + [
        (kind, rpy, axis)
        for kind in ("revolute", "prismatic")
        for rpy in ((0.0, PI - 1e-7, 0.0), (PI, 0.0, 0.0))
        for axis in ("1e-9 0 -1", "0 0 -1")
    ]
)


def _synthetic_id(case):
    kind, rpy, axis = case
    return f"{kind}-rpy=({','.join(f'{v:.10g}' for v in rpy)})-axis=({axis.replace(' ', ',')})"


@pytest.mark.parametrize("case", SYNTHETIC, ids=[_synthetic_id(c) for c in SYNTHETIC])
def test_one_joint_axis_anywhere_onepass_equals_kdl(case):
    """base -(joint: origin rpy, axis)-> l1 -(fixed, rotated and offset)-> tip. The
    origin's rpy turns the joint axis to the case's direction (exactly ±z, ±z
    perturbed by 1e-3..1e-9 rad, CAD literals near π, 26 directions over the
    sphere), or the axis element itself points there."""
    kind, rpy, axis = case
    xml = _one_joint_urdf(kind, rpy, axis)
    robot = tk.Robot.from_urdf(xml, "base", "tip")
    chain = Chain(xml, "base", "tip")
    size = chain.size + (max(abs(v) for v in Q_VALUES) if kind == "prismatic" else 0.0)
    tol = ROUNDING * (1 + size)
    for value in Q_VALUES:
        q = [value]
        _assert_close(robot.pose(q), robot.pose(q, backend="kdl"), tol, "pose onepass vs kdl", q)
        _assert_close(robot.jacobian(q), robot.jacobian(q, backend="kdl"), tol, "jacobian onepass vs kdl", q)
        # KDL itself against the numpy reference: shows which side is off when the first two fail.
        T, J = chain.evaluate(np.array(q))
        _assert_close(robot.pose(q, backend="kdl"), T, INDEPENDENT * (1 + size), "pose kdl vs numpy", q)
        _assert_close(
            robot.jacobian(q, backend="kdl"), J, INDEPENDENT * (1 + size), "jacobian kdl vs numpy", q
        )
