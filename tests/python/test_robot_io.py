"""Where a Robot's URDF comes from: explicit file and string loaders, paths that
look like XML, byte-order marks, NUL bytes, and pickles that never re-read the file;
and the URDFError, naming the reason, for a file or chain that cannot be used."""

import pathlib
import pickle

import numpy as np
import pytest

import taylorik as tk

URDF_DIR = pathlib.Path(tk.load_robot("planar5").source).parent
Q5 = np.linspace(0.1, 0.5, 5)


# ---- item 7: a pickle carries the URDF text, not the file name ------------------------


def test_pickle_keeps_the_arm_loaded_even_after_the_file_changes(tmp_path):
    arm = tmp_path / "arm.urdf"
    arm.write_bytes((URDF_DIR / "planar5.urdf").read_bytes())
    robot = tk.Robot.from_urdf(arm, "base_link", "tool0")
    arm.write_bytes((URDF_DIR / "puma560.urdf").read_bytes())  # same link names, another arm
    clone = pickle.loads(pickle.dumps(robot))
    assert clone.dof == 5 and clone.joint_names == robot.joint_names
    np.testing.assert_array_equal(clone.pose(Q5), robot.pose(Q5))
    assert clone.source == str(arm)  # kept as information only
    arm.unlink()
    assert pickle.loads(pickle.dumps(robot)).dof == 5


# ---- item 9: explicit loaders, no guessing --------------------------------------------


def test_from_urdf_file_and_path_objects_never_take_a_name_for_xml(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    weird = pathlib.Path("<arm>.urdf")
    weird.write_bytes((URDF_DIR / "planar5.urdf").read_bytes())
    for robot in (
        tk.Robot.from_urdf_file("<arm>.urdf", "base_link", "tool0"),
        tk.Robot.from_urdf_file(weird, "base_link", "tool0"),
        tk.Robot.from_urdf(weird, "base_link", "tool0"),
    ):
        assert robot.dof == 5 and robot.source == "<arm>.urdf"
    with pytest.raises(tk.URDFNotFoundError, match="does not exist"):  # explicit: no XML guess
        tk.Robot.from_urdf_file((URDF_DIR / "planar5.urdf").read_text(), "base_link", "tool0")


@pytest.mark.parametrize("prefix", ["\ufeff", "  \n\ufeff", "\ufeff\n  ", " \t\ufeff "])
def test_xml_strings_with_a_byte_order_mark_are_xml(features_urdf, prefix):
    text = prefix + features_urdf.read_text()
    for robot in (
        tk.Robot.from_urdf(text, "world", "tool0"),
        tk.Robot.from_urdf_string(text, "world", "tool0"),
    ):
        assert robot.dof == 4 and robot.source is None
        clone = pickle.loads(pickle.dumps(robot))
        np.testing.assert_array_equal(clone.pose(np.zeros(4)), robot.pose(np.zeros(4)))


def test_a_file_with_whitespace_and_a_byte_order_mark_loads(tmp_path, features_urdf):
    f = tmp_path / "bom.urdf"
    f.write_bytes(b"\n  \xef\xbb\xbf" + features_urdf.read_bytes())
    assert tk.Robot.from_urdf_file(f, "world", "tool0").dof == 4


@pytest.mark.parametrize(
    "load",
    [
        lambda p: tk.Robot.from_urdf(p, "world", "tool0"),
        lambda p: tk.Robot.from_urdf(pathlib.Path(p), "world", "tool0"),
        lambda p: tk.Robot.from_urdf_file(p, "world", "tool0"),
        lambda p: tk.Robot.from_urdf_file(p.encode(), "world", "tool0"),
    ],
)
def test_a_nul_byte_in_a_path_is_refused_not_cut_short(features_urdf, load):
    with pytest.raises(tk.InvalidInputError, match="path contains a NUL byte"):
        load(str(features_urdf) + "\0.bak")


def test_explicit_loaders_check_their_argument_types(features_urdf):
    with pytest.raises(tk.InvalidInputError, match="xml must be URDF XML text"):
        tk.Robot.from_urdf_string(features_urdf, "world", "tool0")
    with pytest.raises(tk.InvalidInputError, match="path must be a file path"):
        tk.Robot.from_urdf_file(42, "world", "tool0")
    with pytest.raises(tk.InvalidInputError, match="tip must be a link name"):
        tk.Robot.from_urdf_file(features_urdf, "world", None)
    with pytest.raises(tk.InvalidInputError, match="xml is not valid text"):
        tk.Robot.from_urdf_string("<robot name='\ud800'/>", "a", "b")


def test_load_robot_reads_its_file_explicitly(monkeypatch):
    def guess(*_args):
        raise AssertionError("load_robot must not guess between a path and XML")

    monkeypatch.setattr(tk.Robot, "from_urdf", guess)
    assert tk.load_robot("ur5").dof == 6


def test_plan_command_takes_urdf_as_a_file_name(tmp_path, monkeypatch, capsys):
    from taylorik.cli import main

    monkeypatch.chdir(tmp_path)
    pathlib.Path("<arm>.urdf").write_bytes((URDF_DIR / "planar5.urdf").read_bytes())
    assert (
        main(
            [
                "plan",
                "--urdf",
                "<arm>.urdf",
                "--base",
                "base_link",
                "--tip",
                "tool0",
                "--q0",
                "0.2,0.2,0.2,0.2,0.2",
                "--out",
                "out",
            ]
        )
        == 0
    ), capsys.readouterr().err


# ---- what from_urdf refuses, and how it says so --------------------------------------


def urdf(body: str) -> str:
    return f'<?xml version="1.0"?><robot name="t">{body}</robot>'


ONE_JOINT = (
    '<link name="a"/><link name="b"/><joint name="j" type="{type}"><parent link="a"/>'
    '<child link="b"/><axis xyz="0 0 1"/>{extra}</joint>'
)


def test_missing_file_is_file_not_found_with_the_path(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(FileNotFoundError, match="nope.urdf") as info:
        tk.Robot.from_urdf(missing, "a", "b")
    assert isinstance(info.value, tk.URDFNotFoundError) and isinstance(info.value, ValueError)
    with pytest.raises(tk.URDFNotFoundError, match="not a regular file"):
        tk.Robot.from_urdf(tmp_path, "a", "b")


def test_undecodable_file_name_is_urdf_not_found(tmp_path):
    with pytest.raises(tk.URDFNotFoundError):
        tk.Robot.from_urdf(str(tmp_path / "\udcff.urdf"), "a", "b")


@pytest.mark.parametrize(
    "text, match",
    [
        ("<robot", "urdfdom rejected"),  # not XML
        ("<html><body/></html>", "urdfdom rejected"),  # XML, not a URDF
        (urdf('<link name="a"/><link name="a"/>'), "urdfdom rejected"),  # duplicate link
        (urdf(ONE_JOINT.format(type="revolute", extra="")), "limits"),  # urdfdom's own reason
    ],
)
def test_unreadable_urdf_passes_urdfdoms_message_on(text, match):
    with pytest.raises(tk.URDFError, match=match):
        tk.Robot.from_urdf(text, "a", "b")


def test_a_binary_file_is_refused_naming_the_file(tmp_path):
    f = tmp_path / "arm.urdf"
    f.write_bytes(b"\x00\xff binary junk")
    with pytest.raises(tk.URDFError, match="arm.urdf"):
        tk.Robot.from_urdf(f, "a", "b")


def test_unknown_base_or_tip_link_lists_the_links_that_exist(features_urdf):
    with pytest.raises(
        tk.URDFError, match=r"base link 'bse' is not in the URDF; its links are: base_link, camera"
    ):
        tk.Robot.from_urdf(features_urdf, "bse", "tool0")
    with pytest.raises(tk.URDFError, match="tip link 'tool9'"):
        tk.Robot.from_urdf(features_urdf, "world", "tool9")


@pytest.mark.parametrize(
    "base, tip, match",
    [
        ("tool0", "world", "not below base"),
        ("l2", "l1", "not below base"),
        ("base_link", "camera", "no movable joint"),
        ("l4", "l4", "no movable joint"),
        ("world", "finger", "mimic"),
        ("world", "free_body", "floating joints are not supported"),
    ],
)
def test_unusable_chains_say_why(features_urdf, base, tip, match):
    with pytest.raises(tk.URDFError, match=match):
        tk.Robot.from_urdf(features_urdf, base, tip)


def test_planar_joint_is_rejected():
    text = urdf(ONE_JOINT.format(type="planar", extra=""))
    with pytest.raises(tk.URDFError, match="planar joints are not supported"):
        tk.Robot.from_urdf(text, "a", "b")


def test_zero_joint_axis_and_swapped_limits_are_refused():
    zero_axis = urdf(ONE_JOINT.format(type="continuous", extra="").replace('xyz="0 0 1"', 'xyz="0 0 0"'))
    with pytest.raises(tk.URDFError, match="axis must be a finite, non-zero vector"):
        tk.Robot.from_urdf(zero_axis, "a", "b")
    swapped = urdf(
        ONE_JOINT.format(type="revolute", extra='<limit lower="1" upper="-1" effort="1" velocity="1"/>')
    )
    with pytest.raises(tk.URDFError, match="lower = 1.* > upper = -1"):
        tk.Robot.from_urdf(swapped, "a", "b")


def test_root_inertia_and_urdfdom_warnings_load_quietly(features_urdf, capfd):
    robot = tk.Robot.from_urdf(features_urdf, "world", "tool0")
    with pytest.raises(tk.URDFError):
        tk.Robot.from_urdf("<robot", "a", "b")
    out, err = capfd.readouterr()  # file-descriptor level: C++ output would show here
    assert robot.dof == 4 and out == "" and err == ""


def test_from_urdf_and_load_robot_check_their_argument_types():
    with pytest.raises(tk.InvalidInputError, match="urdf must be"):
        tk.Robot.from_urdf(42, "a", "b")
    with pytest.raises(tk.InvalidInputError, match="base must be a link name"):
        tk.Robot.from_urdf("<robot/>", None, "b")
    with pytest.raises(tk.InvalidInputError, match="'kuka' is not bundled"):
        tk.load_robot("kuka")


def test_a_file_name_given_as_urdf_text_says_which_loader_to_use():
    path = tk.load_robot("panda").source
    message = r"a file's name, not URDF XML text: use Robot.from_urdf_file"
    with pytest.raises(tk.InvalidInputError, match=message):
        tk.Robot.from_urdf_string(path, "panda_link0", "panda_link8")
