"""taylorik plan as a new user runs it: defaults that work on real arms, path files, lines,
pose tasks, q0 with a minus sign or in degrees, outputs that cannot be written, animations."""

import os
import sys

import numpy as np
import pytest

import taylorik as tk
from taylorik import cli
from taylorik.cli import main
from taylorik.paper import experiments

OUTPUTS = sorted(cli.OUTPUTS)


def run(capsys, *args):
    code = main(["plan", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def no_planning(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("plan() was called")

    monkeypatch.setattr(cli, "plan", refuse)


@pytest.mark.parametrize("robot", ["panda", "puma560"])
def test_the_defaults_work_on_real_arms(capsys, tmp_path, robot):
    code, out, err = run(capsys, "--robot", robot, "--out", tmp_path)
    assert code == 0, err
    assert sorted(os.listdir(tmp_path)) == OUTPUTS
    res = tk.Result.load(tmp_path / "result.npz")
    assert res.max_error < 1e-6 and res.limit_violations == {} and res.velocity_violations == {}
    # the default tricuspid is a twentieth of the reach bound: 0.066 m (Panda), 0.051 m (PUMA560)
    x = res.desired[:, 0]  # the tricuspid spans 4.5 a in x (from −1.5 a to 3 a); sampled at 10 ms
    assert x.max() - x.min() == pytest.approx(4.5 * cli._reach(tk.load_robot(robot)) / 20, rel=1e-3)


def test_urdf_arm_gets_a_start_inside_its_limits(capsys, tmp_path):
    # the UR5 at q = 0 is stretched out flat; the default start is a bent pose inside the limits
    robot = tk.load_robot("ur5")
    q0 = cli.default_q0(robot)
    assert np.all((q0 > robot.lower) & (q0 < robot.upper))
    assert np.linalg.norm(robot.position(q0)) <= 0.6 * cli._reach(robot)
    np.testing.assert_array_equal(q0, cli.default_q0(robot))  # seeded: the same every time
    code, out, err = run(
        capsys, "--urdf", robot.source, "--base", "base_link", "--tip", "tool0", "--out", tmp_path
    )
    assert code == 0, err


def test_q0_with_a_leading_minus(capsys, tmp_path):
    args = cli.build_parser().parse_args(
        cli._numbers_after_options(["plan", "--q0", "-0.1,0.2,-0.3", "--start", "-1,0,0", "--end=-2,0,0"])
    )
    assert args.q0 == [-0.1, 0.2, -0.3] and args.start == [-1, 0, 0] and args.end == [-2, 0, 0]
    code, out, err = run(
        capsys,
        "--robot",
        "puma560",
        "--q0",
        "-0.1,0.1,0.1,0,-0.2,0",
        "--path",
        "astroid",
        "--duration",
        "2",
        "--out",
        tmp_path,
    )
    assert code == 0, err
    np.testing.assert_array_equal(tk.Result.load(tmp_path / "result.npz").q[0], [-0.1, 0.1, 0.1, 0, -0.2, 0])


def test_q0_in_degrees_is_refused_before_planning(capsys, tmp_path, monkeypatch):
    no_planning(monkeypatch)
    code, out, err = run(capsys, "--robot", "puma560", "--q0", "0,45,-90,0,30,0", "--out", tmp_path / "o")
    assert code == 2
    assert "q0[1] = 45 is outside joint joint2's limits" in err and "given in degrees" in err
    assert not (tmp_path / "o").exists()


def test_unwritable_out_fails_before_planning(capsys, tmp_path, monkeypatch):
    no_planning(monkeypatch)
    a_file = tmp_path / "taken"
    a_file.write_text("keep me")
    code, out, err = run(capsys, "--robot", "puma560", "--out", a_file)
    assert code == 1 and "exists and is not a folder" in err and "Traceback" not in err
    assert a_file.read_text() == "keep me"
    code, out, err = run(capsys, "--robot", "puma560", "--out", a_file / "below")  # under a file
    assert code == 1 and "Not a directory" in err and f"--out '{a_file / 'below'}' cannot be written" in err


def test_a_failed_plan_leaves_no_empty_output_folder(capsys, tmp_path):
    code, out, err = run(
        capsys, "--robot", "puma560", "--path", "tricuspid", "--size", "0.2", "--out", tmp_path / "o"
    )
    assert code == 2 and "diverged" in err and "Likely causes:" in err and "reach bound" in err
    assert not (tmp_path / "o").exists()


def test_a_path_file_with_orientations_and_a_pose_task(capsys, tmp_path):
    panda = tk.load_robot("panda")
    tip = panda.position(experiments.PANDA_Q0)
    t = np.linspace(0, 4, 9)
    quat = np.column_stack([np.zeros((9, 2)), np.sin(0.05 * t), np.cos(0.05 * t)])  # about z
    pts = tip + np.outer(np.sin(np.pi * t / 8), [0.05, 0.02, -0.03])
    np.savetxt(
        tmp_path / "wp.csv",
        np.column_stack([t, pts, quat]),
        delimiter=",",
        fmt="%.17g",
        header="t,x,y,z,qx,qy,qz,qw",
        comments="",
    )
    code, out, err = run(
        capsys,
        "--robot",
        "panda",
        "--path-file",
        tmp_path / "wp.csv",
        "--task",
        "pose",
        "--startup",
        "rk4",
        "--out",
        tmp_path / "o",
    )
    assert code == 0, err
    res = tk.Result.load(tmp_path / "o" / "result.npz")
    assert res.task == "PoseTask()" and res.max_orientation_error < 1e-8 and res.max_error < 1e-6
    assert res.t[-1] == pytest.approx(4.0)


def test_a_bad_path_file_names_the_line(capsys, tmp_path, monkeypatch):
    no_planning(monkeypatch)
    (tmp_path / "bad.csv").write_text("t,x,y,z\n0,0,0,0\n1,0,0\n")
    code, out, err = run(capsys, "--path-file", tmp_path / "bad.csv", "--out", tmp_path / "o")
    assert code == 2 and "bad.csv, line 3: 3 columns; expected 4" in err


def test_a_line_between_two_points(capsys, tmp_path):
    panda = tk.load_robot("panda")
    start = panda.position(experiments.PANDA_Q0)
    end = start + [0.1, -0.05, -0.1]
    code, out, err = run(
        capsys,
        "--robot",
        "panda",
        "--path",
        "line",
        "--end",
        ",".join(repr(float(v)) for v in end),
        "--no-anchor",
        "--out",
        tmp_path,
    )
    assert code == 0, err
    res = tk.Result.load(tmp_path / "result.npz")
    np.testing.assert_allclose(res.desired[-1], end, atol=1e-15)
    code, out, err = run(capsys, "--robot", "panda", "--path", "line", "--out", tmp_path)
    assert code == 2 and "--path line needs --end" in err


def test_axes_that_drop_the_paths_motion_are_refused(capsys, tmp_path):
    code, out, err = run(capsys, "--robot", "puma560", "--axes", "xz", "--out", tmp_path)
    assert code == 2 and "axes = 'xz' leaves out y" in err


def test_animate_writes_a_gif(capsys, tmp_path):
    code, out, err = run(
        capsys, "--robot", "planar5", "--duration", "2", "--animate", "--frames", "8", "--out", tmp_path
    )
    assert code == 0, err
    assert (tmp_path / "motion.gif").read_bytes()[:6] == b"GIF89a"
    assert sorted(os.listdir(tmp_path)) == sorted(OUTPUTS + ["motion.gif"])


def test_html_writes_the_interactive_page_next_to_the_figures(capsys, tmp_path):
    code, out, err = run(capsys, "--robot", "planar5", "--duration", "1", "--html", "--out", tmp_path)
    assert code == 0, err
    assert sorted(os.listdir(tmp_path)) == sorted(OUTPUTS + ["motion.html"])
    assert "motion.html" in out and "<title>planar5</title>" in (tmp_path / "motion.html").read_text()


def test_html_of_a_failed_plan_shows_the_run_up_to_the_failure(capsys, tmp_path):
    code, out, err = run(capsys, "--robot", "puma560", "--size", "0.2", "--html", "--out", tmp_path / "o")
    assert code == 2 and "diverged" in err and "motion.html up to the failure" in err
    assert os.listdir(tmp_path / "o") == ["motion.html"]
    assert "run stopped" in (tmp_path / "o" / "motion.html").read_text()


def test_animate_without_pillow_says_so_before_planning(capsys, tmp_path, monkeypatch):
    no_planning(monkeypatch)
    monkeypatch.setitem(sys.modules, "PIL", None)  # import PIL raises ImportError
    code, out, err = run(capsys, "--robot", "planar5", "--animate", "--out", tmp_path / "o")
    assert code == 2 and "--animate needs Pillow" in err


def test_a_run_that_loses_its_path_writes_its_files_and_exits_2(capsys, tmp_path):
    # A line to (0.9, 0, 0.3) m leaves the Panda's workspace (its tip reaches about 0.86 m
    # from the base there), though within the reach check's bound (the sum of the link
    # lengths, 1.32 m): the arm stretches and the error grows to 0.86 m (measured 0.8552 m)
    args = ("--robot", "panda", "--path", "line", "--end", "0.9,0,0.3", "--out", tmp_path)
    code, out, err = run(capsys, *args)
    assert code == 2
    assert "lost its path" in err and "Likely causes" in err and "hold the run as it is" in err
    assert sorted(os.listdir(tmp_path)) == OUTPUTS  # the run is kept, for a look at what went wrong
    assert tk.Result.load(tmp_path / "result.npz").max_error > 0.5


def test_a_line_start_off_the_tip_is_refused_not_moved(capsys, tmp_path, monkeypatch):
    no_planning(monkeypatch)
    args = ("--robot", "panda", "--path", "line", "--start", "0.3,0,0.5", "--end", "0.4,0.1,0.4")
    code, out, err = run(capsys, *args, "--out", tmp_path / "o")
    # the Panda's tip at its default q0 is (0.307, 0, 0.590) m: 0.0905 m from that start
    assert code == 2 and "--start (0.3, 0, 0.5) m is 0.09054 m from the tip" in err and "--no-anchor" in err
    assert not (tmp_path / "o").exists()


def test_the_default_start_of_a_urdf_arm_suits_a_pose_task(capsys, tmp_path):
    # xArm 6 (public URDF): the start chosen for its position rows was a poor one for all six
    # rows (smallest singular value 0.031) and the pose run diverged at 4.22 s; scored on the
    # pose task's rows (position over the reach) the start plans the default path
    urdf = os.path.join(os.path.dirname(__file__), "..", "data", "public", "xarm6.urdf")
    args = ("--urdf", urdf, "--base", "world", "--tip", "link_tcp", "--task", "pose")
    code, out, err = run(capsys, *args, "--out", tmp_path)
    assert code == 0, err
    res = tk.Result.load(tmp_path / "result.npz")
    assert res.max_error < 1e-6 and res.max_orientation_error < 1e-6  # measured 1.4e-7 m, 2.8e-7 rad


@pytest.mark.parametrize(
    "args, message",
    [
        (("--robot", "panda", "--base", "panda_link0"), "--base and --tip are for --urdf"),
        (("--robot", "panda", "--frames", "0"), "--frames = 0: an animation needs at least 2 frames"),
        (("--robot", "panda", "--h", "0.7"), "converges only for 0 < h < 0.666667"),
    ],
)
def test_options_that_cannot_apply_are_refused_before_planning(capsys, tmp_path, monkeypatch, args, message):
    if "--h" not in args:
        no_planning(monkeypatch)
    code, out, err = run(capsys, *args, "--out", tmp_path / "o")
    assert code == 2 and message in err and "Traceback" not in err


def test_no_check_h_runs_an_h_outside_the_interval_and_version_prints(capsys, tmp_path):
    code, out, err = run(capsys, "--robot", "panda", "--h", "0.7", "--no-check-h", "--out", tmp_path)
    # h = 0.7 > 2/3: run as asked; outside the interval the error grows (measured 3.4e-3 m over
    # 10 s, against 8.1e-8 m at h = 0.2), short of the divergence guard
    assert code == 0, err
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"taylorik {tk.__version__}"
