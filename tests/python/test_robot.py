import pickle
import threading

import numpy as np
import pytest

import taylorik as tk


def fd_jacobian(robot, q, eps=1e-6):
    """Central differences of pose(q): dp/dq_i and vee(dR/dq_i Rᵀ)."""
    J = np.empty((6, robot.dof))
    R = robot.pose(q)[:3, :3]
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = eps
        Tp, Tm = robot.pose(q + dq), robot.pose(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ R.T
        J[3:, i] = W[2, 1], W[0, 2], W[1, 0]
    return J


def dh(a, d, alpha, theta):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
    )


@pytest.mark.parametrize("name", ["planar5", "puma560", "ur5"])
def test_bundled_jacobian_matches_central_differences(name, rng):
    robot = tk.load_robot(name)
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, robot.dof)
        # ε = 1e-6: truncation ≈ ε² ≈ 1e-12, rounding ≈ 1e-16·reach/ε ≤ 1e-9.
        np.testing.assert_allclose(robot.jacobian(q), fd_jacobian(robot, q), atol=1e-8, rtol=0)


def test_features_urdf_loads_with_fixed_continuous_prismatic_and_absent_meshes(features_urdf, rng):
    robot = tk.Robot.from_urdf(features_urdf, base="world", tip="tool0")
    assert robot.joint_names == ("j1", "j2", "j3", "j4")
    assert robot.source == str(features_urdf)
    assert np.isneginf(robot.lower[1]) and np.isposinf(robot.upper[1])
    for _ in range(10):
        q = rng.uniform(-1, 1, robot.dof)
        np.testing.assert_allclose(robot.jacobian(q), fd_jacobian(robot, q), atol=1e-8, rtol=0)


def test_robot_from_xml_string(features_urdf):
    robot = tk.Robot.from_urdf(features_urdf.read_text(), base="world", tip="tool0")
    assert robot.source is None and robot.dof == 4


@pytest.mark.parametrize(
    "name, a, d, alpha",
    [
        (
            "puma560",
            [0, 0.4318, 0.0203, 0, 0, 0],
            [0, 0, 0.15005, 0.4318, 0, 0],
            [np.pi / 2, 0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0],
        ),
        (
            "ur5",
            [0, -0.425, -0.39225, 0, 0, 0],
            [0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
            [np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0],
        ),
    ],
)
def test_pose_is_the_standard_dh_product(name, a, d, alpha, rng):
    robot = tk.load_robot(name)
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = np.eye(4)
        for i in range(6):
            T = T @ dh(a[i], d[i], alpha[i], q[i])
        np.testing.assert_allclose(robot.pose(q), T, atol=1e-12, rtol=0)  # rounding only
        np.testing.assert_allclose(robot.position(q), T[:3, 3], atol=1e-12, rtol=0)


def test_shapes_dtypes_and_metadata(planar5):
    q = np.zeros(5)
    assert planar5.pose(q).shape == (4, 4) and planar5.pose(q).dtype == np.float64
    assert planar5.position(q).shape == (3,)
    assert planar5.jacobian(q).shape == (6, 5)
    np.testing.assert_allclose(planar5.position(q), [5, 0, 0], atol=1e-15)
    assert planar5.base == "base_link" and planar5.tip == "tool0"
    assert planar5.source.endswith("planar5.urdf")
    assert planar5.is_planar(np.full(5, 0.3))
    assert not tk.load_robot("puma560").is_planar(np.zeros(6))
    assert planar5.pose([0, 0, 0, 0, 0]).shape == (4, 4)  # lists of ints are fine


@pytest.mark.parametrize(
    "urdf, base, tip",
    [
        ("planar5", None, None),
        ("puma560", None, None),
        ("ur5", None, None),
        ("features", "world", "tool0"),
        ("features", "l1", "tool0"),
    ],
)
def test_one_pass_backend_equals_kdl(urdf, base, tip, features_urdf, rng):
    robot = tk.load_robot(urdf) if base is None else tk.Robot.from_urdf(features_urdf, base, tip)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, robot.dof)
        # the same products in another order: rounding only
        np.testing.assert_allclose(robot.pose(q), robot.pose(q, backend="kdl"), atol=1e-12, rtol=0)
        np.testing.assert_allclose(robot.jacobian(q), robot.jacobian(q, backend="kdl"), atol=1e-12, rtol=0)
    with pytest.raises(tk.InvalidInputError, match="backend = 'pinocchio'"):
        robot.pose(np.zeros(robot.dof), backend="pinocchio")


# ---- bad configurations, immutability, threads ---------------------------------------


@pytest.mark.parametrize(
    "q, match",
    [
        (np.zeros(4), r"q has shape \(4,\); expected \(5,\).*dof = 5"),
        (np.zeros((5, 1)), r"q has shape \(5, 1\)"),
        ([0, 0, np.nan, 0, 0], r"q\[2\] is nan"),
        ([0, 0, 0, np.inf, 0], r"q\[3\] is inf"),
        (["a", 0, 0, 0, 0], "q must be a sequence of 5 numbers"),
        (np.zeros(5, dtype=complex), "not complex"),
        (None, r"q has shape \(\)"),
    ],
)
def test_bad_configurations_name_q_and_what_was_expected(planar5, q, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        planar5.pose(q)


def test_configurations_may_be_lists_of_ints(planar5):
    np.testing.assert_allclose(planar5.position([0, 0, 0, 0, 0]), [5, 0, 0], atol=1e-15)


def test_backend_of_another_type_is_invalid_input(planar5):
    with pytest.raises(tk.InvalidInputError, match="backend = None"):
        planar5.pose(np.zeros(5), backend=None)


def test_robot_is_immutable(planar5):
    with pytest.raises(AttributeError):
        planar5.dof = 3
    with pytest.raises(ValueError):
        planar5.lower[0] = 0.0  # a read-only view


@pytest.mark.parametrize("backend", ["onepass", "kdl"])  # KDL joints cache poses: the kdl one races if shared
def test_one_robot_shared_by_threads_gives_identical_results(puma560, backend):
    ref = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), sigma=0.001, h=0.2, backend=backend).q
    out = [None] * 4

    def work(i):
        out[i] = tk.plan(puma560, tk.paths.astroid(0.15), np.zeros(6), sigma=0.001, h=0.2, backend=backend).q

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for q in out:
        np.testing.assert_array_equal(q, ref)


def test_robot_outlives_its_loader():
    robot = tk.Robot.from_urdf(tk.load_robot("ur5").source, "base_link", "tool0")
    import gc

    gc.collect()
    assert robot.jacobian(np.zeros(6)).shape == (6, 6)


@pytest.mark.parametrize("name", ["puma560", "panda", "ur5"])
def test_with_tool_is_the_tip_frame_times_the_tool_offset(name, rng):
    from scipy.spatial.transform import Rotation

    robot = tk.load_robot(name)
    xyz, rpy = np.array([0.01, -0.02, 0.1]), np.array([0.3, -0.2, 1.1])
    tool = robot.with_tool(xyz, rpy, name="torch")
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # URDF rpy: fixed axes x, y, z
    T[:3, 3] = xyz
    for q in rng.uniform(-1.5, 1.5, (5, robot.dof)):
        # one extra fixed frame: products of a few rotations of unit entries and lengths
        # below 2 m, a few ulps each, hence 1e-14 (m; rotation entries are unitless)
        np.testing.assert_allclose(tool.pose(q), robot.pose(q) @ T, rtol=0, atol=1e-14)
        np.testing.assert_allclose(tool.pose(q, "kdl"), tool.pose(q), rtol=0, atol=1e-14)
    assert tool.tip == "torch" and tool.dof == robot.dof and tool.joint_names == robot.joint_names
    again = pickle.loads(pickle.dumps(tool))
    assert again.tip == "torch" and np.array_equal(again.pose(q), tool.pose(q))


def test_with_tool_puts_the_pumas_wrist_joints_into_the_position_task():
    puma = tk.load_robot("puma560")
    q = np.array([0.0, 0.5, -0.5, 0.3, 0.4, 0.2])
    # the bundled PUMA's tip is the wrist centre: the wrist joints do not move it
    assert np.abs(puma.jacobian(q)[:3, 3:]).max() < 1e-15
    assert np.abs(puma.with_tool([0, 0, 0.1]).jacobian(q)[:3, 3:]).max() > 0.01


@pytest.mark.parametrize(
    "args, match",
    [
        (([0, 0],), r"xyz has shape \(2,\); expected \(3,\): x, y, z in m"),
        (([0, 0, np.inf],), r"xyz = \[0.0, 0.0, inf\]: values must be finite"),
        (([0, 0, 0.1], [0, np.nan, 0]), r"rpy = \[0.0, nan, 0.0\]: values must be finite"),
        (([0, 0, 0.1], (0, 0, 0), "tool0"), r"already has a link or joint named 'tool0'"),
        (([0, 0, 0.1], (0, 0, 0), "joint1"), r"already has a link or joint named 'joint1'"),
        (([0, 0, 0.1], (0, 0, 0), ""), r"name must be a non-empty link name"),
    ],
)
def test_with_tool_bad_input_names_the_parameter(puma560, args, match):
    with pytest.raises(tk.InvalidInputError, match=match):
        puma560.with_tool(*args)


@pytest.mark.parametrize(
    "change",
    [
        lambda x: x + "\n<!-- </robot> -->\n",  # an end tag in a comment after the root
        lambda x: x.replace("</robot>", "</robot >"),  # valid XML, not the literal "</robot>"
        lambda x: x.replace("</robot>", "<xacro:property name='x' value='1'/></robot>"),  # no xmlns
        lambda x: x.replace("<robot ", '<robot xmlns="http://example.org/urdf" ', 1),
    ],
    ids=["comment after the root", "end tag with a space", "undeclared prefix", "default namespace"],
)
def test_with_tool_finds_the_root_end_as_a_parser_does(puma560, change):
    with open(puma560.source, encoding="utf-8") as fh:
        robot = tk.Robot.from_urdf_string(change(fh.read()), "base_link", "tool0")
    tool = robot.with_tool([0, 0, 0.1])
    q = np.array([0.0, 0.5, -0.5, 0.3, 0.4, 0.2])
    T = np.eye(4)
    T[2, 3] = 0.1
    np.testing.assert_allclose(tool.pose(q), robot.pose(q) @ T, rtol=0, atol=1e-15)
    with pytest.raises(tk.InvalidInputError, match="already has a link or joint named 'link1'"):
        robot.with_tool([0, 0, 0.1], name="link1")
    assert tool.source is None  # its text is no longer the file's
