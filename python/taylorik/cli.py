"""The ``taylorik`` command."""

from __future__ import annotations

import argparse
import contextlib
import re
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from . import _core, paths, plots
from .errors import InvalidInputError, TaylorIKError, TrackingWarning
from .paper import experiments
from .planner import PoseTask, _reach, plan
from .result import atomic_write
from .robot import BUNDLED_ROBOTS, Robot, as_vector, check_radians, load_robot

PATHS = {"tricuspid": paths.tricuspid, "astroid": paths.astroid, "circle": paths.circle}
#: Default path size as a fraction of the arm's reach bound (the sum of its link lengths):
#: the tricuspid spans 4.5 a, the astroid 2 a, the circle 2 r, so each spans about a fifth of
#: the reach (planar5, reach 5 m: a = 0.25 m, 0.5 m, r = 0.5 m; PUMA560, 1.015 m: 0.051, 0.10, 0.10).
SIZE_OF_REACH = {"tricuspid": 1 / 20, "astroid": 1 / 10, "circle": 1 / 10}
#: Options whose value is a list of numbers that may start with a minus sign.
NUMBER_LISTS = ("--q0", "--start", "--end")
_NUMBERS = re.compile(r"^\s*[-+]?(\d|\.\d)[\d.eE+\-,\s]*$")
#: Default q0 (rad) of the bundled arms: the experiments' set-ups.
DEFAULT_Q0 = {
    "planar5": np.full(5, np.pi / 18),
    "puma560": np.zeros(6),
    "ur5": experiments.UR5_Q0,
    "panda": experiments.PANDA_Q0,
    "iiwa14": experiments.IIWA14_Q0,
}


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``taylorik``: the reproduce, plan, formulas and bench commands.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(
        prog="taylorik",
        description="High-precision motion planning for redundant robot arms: the pseudo-inverse "
        "scheme discretised by Euler (O(sigma^2)) or the Taylor-type formula (O(sigma^4)).",
    )
    from . import __version__

    p.add_argument("--version", action="version", version=f"taylorik {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser(
        "reproduce",
        help="reproduce the paper: figures, Table 1, convergence, report.md",
        description="Run the paper's simulations with the defaults of "
        "docs/experiments.md and write PNG figures, table1.csv, "
        "convergence.csv and report.md.",
    )
    r.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    r.add_argument(
        "--quick", action="store_true", help="a shorter sigma grid for the convergence study (for tests)"
    )

    b = sub.add_parser(
        "bench",
        help="speed and accuracy-against-cost benchmarks (prints tables)",
        description="Time the one-pass and KDL backends, a hand-written C++ loop and a "
        "numpy implementation on the PUMA560 task, then compare accuracy "
        "against CPU time with solve_ivp and Newton IK.",
    )
    b.add_argument("--out", default="bench", metavar="DIR", help="folder for the plot (default: bench)")
    b.add_argument("--quick", action="store_true", help="fewer steps and settings")

    f = sub.add_parser(
        "formulas",
        help="the built-in formulas: instants, order, h interval, recommended h",
        description="Print the table of built-in formulas (taylorik.formulas), or design one "
        "with --design PAST ORDER.",
    )
    f.add_argument(
        "--design",
        nargs=2,
        type=int,
        metavar=("PAST", "ORDER"),
        help="design a zero-stable formula with PAST past values and order ORDER, and print it",
    )
    f.add_argument(
        "--objective",
        choices=["h_range", "radius"],
        default="h_range",
        help="with --design: maximise the h interval (default) or minimise the spectral radius",
    )

    q = sub.add_parser(
        "plan",
        help="plan one joint trajectory and write CSV, .npz and figures",
        description="Plan a joint trajectory for a bundled or URDF arm along a built-in "
        "path, write trajectory.csv, result.npz, motion.png and error.png, "
        "and print the maximum tip error.",
    )
    arm = q.add_mutually_exclusive_group()
    arm.add_argument(
        "--robot",
        choices=sorted(BUNDLED_ROBOTS),
        default=None,
        help="a bundled arm (default: planar5 unless --urdf is given)",
    )
    arm.add_argument("--urdf", metavar="FILE", help="a URDF file (with --base and --tip)")
    q.add_argument("--base", metavar="LINK", help="base link of the chain (with --urdf)")
    q.add_argument("--tip", metavar="LINK", help="tip link of the chain (with --urdf)")
    q.add_argument(
        "--path",
        choices=sorted(PATHS) + ["line"],
        default=None,
        help="path shape (default: tricuspid); line needs --end (and --start)",
    )
    q.add_argument(
        "--path-file",
        metavar="CSV",
        help="waypoints t,x,y,z[,qx,qy,qz,qw] (s, m, unit quaternion) instead of a shape: "
        "a quintic spline through the points, at rest at both ends (the orientations: "
        "scipy's RotationSpline, not at rest)",
    )
    q.add_argument(
        "--start",
        type=_floats,
        default=None,
        metavar="X,Y,Z",
        help="line start in metres (default: the tip at q0; elsewhere needs --no-anchor)",
    )
    q.add_argument("--end", type=_floats, default=None, metavar="X,Y,Z", help="line end in metres")
    q.add_argument(
        "--size",
        type=float,
        default=None,
        metavar="M",
        help="path size in metres: a of tricuspid/astroid, radius of circle "
        "(default: the arm's reach bound / 20 for the tricuspid, / 10 otherwise)",
    )
    q.add_argument(
        "--period",
        type=float,
        default=10.0,
        metavar="S",
        help="period T of the path in seconds, the duration of a line (default: 10)",
    )
    q.add_argument(
        "--scheme",
        choices=list(_core.Formula.names()),
        default=None,
        help="taylor: Eq. 8, O(sigma^4); euler: Eq. 6, O(sigma^2); taylor5/6/7: orders 5 to 7 "
        "(taylorik formulas lists them; default: taylor)",
    )
    q.add_argument(
        "--sigma",
        type=float,
        default=None,
        metavar="S",
        help="sampling time in seconds (default: 0.01, or chosen with --tol)",
    )
    q.add_argument(
        "--tol",
        type=float,
        default=None,
        metavar="M",
        help="tolerance mode: the largest tip error in metres; chooses the formula, h and (unless "
        "given) sigma at the least cost",
    )
    q.add_argument(
        "--h",
        type=float,
        default=None,
        help="step length, 0 < h < 2/3 for taylor, 0 < h < 2 for euler (default: 0.2)",
    )
    q.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="S",
        help="time span in seconds (default: the path's period)",
    )
    q.add_argument(
        "--q0",
        type=_floats,
        default=None,
        metavar="Q1,Q2,...",
        help="initial joint values in radians (metres for prismatic joints), e.g. "
        "--q0 -0.1,0.2,... or --q0=-0.1,0.2,...; default: the paper's for bundled arms, "
        "otherwise zeros moved 10%% inside the joint limits, or, when that is "
        "near-singular or stretched out, the best-conditioned of 256 seeded poses "
        "inside them",
    )
    q.add_argument(
        "--axes", default=None, help="task axes, e.g. xy or xyz (default: xy for a planar arm, else xyz)"
    )
    q.add_argument(
        "--task",
        choices=["position", "pose"],
        default="position",
        help="position: the tip position on --axes; pose: position and tool orientation "
        "(the path file's quaternions, else the orientation at q0, held)",
    )
    q.add_argument(
        "--free-axis",
        choices=["x", "y", "z"],
        default=None,
        help="with --task pose: hold only this tool axis's direction (rotation about it free)",
    )
    q.add_argument(
        "--no-anchor",
        action="store_true",
        help="use the path's own coordinates instead of starting it at the tip",
    )
    q.add_argument(
        "--no-check-h",
        action="store_true",
        help="allow an h outside the formula's convergent interval (plan()'s check_h=False)",
    )
    q.add_argument(
        "--damping",
        type=float,
        default=0.0,
        metavar="M",
        help="damped least squares factor lambda in metres; > 0 carries on through singularities",
    )
    q.add_argument(
        "--startup",
        choices=["euler", "rk4", "refined"],
        default=None,
        help="first steps by rk4 (keeps orders up to 4 when the path starts with a non-zero "
        "acceleration), refined (a 16 times finer run, for higher orders) or euler (the paper's "
        "Eq. 9); default: rk4 up to order 4, refined above",
    )
    q.add_argument("--out", default="plan-output", metavar="DIR", help="output folder (default: plan-output)")
    q.add_argument("--animate", action="store_true", help="also write motion.gif (needs Pillow)")
    q.add_argument(
        "--html",
        action="store_true",
        help="also write motion.html, an interactive page that opens offline (written for a "
        "failed run too, up to the failure)",
    )
    q.add_argument(
        "--frames",
        type=int,
        default=60,
        metavar="N",
        help="frames of the animation (default: 60, shown at 15 per second)",
    )
    return p


def _numbers_after_options(argv: list[str]) -> list[str]:
    """``--q0 -0.1,0.2`` as ``--q0=-0.1,0.2``.

    Argparse takes a value starting with "-" for an option unless it is a single
    negative number.
    """
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if (
            a in NUMBER_LISTS
            and i + 1 < len(argv)
            and argv[i + 1].startswith("-")
            and _NUMBERS.match(argv[i + 1])
        ):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def default_q0(robot: Robot, pose: bool = False) -> np.ndarray:
    """A start pose for an arm without one.

    Zeros, moved 10% of the range inside the joint limits where 0 is not; if the
    task Jacobian is near-singular there (smallest singular value below a tenth
    of the reach bound, m/rad, with the position rows divided by the reach so
    that a pose task's angular rows count alike) or the tip is farther than 60%
    of the reach from the base, the best-conditioned of 256 poses drawn with a
    fixed seed 10% inside the limits (within ±π for unlimited joints) among
    those with the tip within 60% of the reach.

    Parameters
    ----------
    robot : Robot
        The arm.
    pose : bool
        Score the pose task's six rows, not the position rows alone.

    Returns
    -------
    numpy.ndarray, shape (dof,)
        Joints (rad or m).
    """
    lo, hi = robot.lower, robot.upper
    with np.errstate(invalid="ignore"):
        span = np.where(np.isfinite(hi - lo), hi - lo, 0.0)
    inner_lo = np.where(np.isfinite(lo), lo + 0.1 * span, -np.inf)
    inner_hi = np.where(np.isfinite(hi), hi - 0.1 * span, np.inf)
    q = np.clip(np.zeros(robot.dof), inner_lo, inner_hi)
    position = [0, 1] if robot.is_planar(q) and not pose else [0, 1, 2]
    rows = position + ([3, 4, 5] if pose else [])
    reach = _reach(robot)
    scale = np.where(np.isin(rows, [0, 1, 2]), 1.0 / reach, 1.0)[:, None]  # position rows: per reach

    def score(x):
        # the smallest singular value of the task Jacobian (position rows over the reach), for a
        # tip within 60% of the reach (room for a path around it); 0 for a pose stretched further
        if np.linalg.norm(robot.position(x)) > 0.6 * reach:
            return 0.0
        return np.linalg.svd(scale * robot.jacobian(x)[rows], compute_uv=False).min()

    if score(q) >= 0.1:
        return q
    rng = np.random.default_rng(0)
    a, b = np.maximum(inner_lo, -np.pi), np.minimum(inner_hi, np.pi)
    candidates = a + (b - a) * rng.random((256, robot.dof))
    return max(candidates, key=score)


def _robot(args) -> tuple[Robot, np.ndarray]:
    if args.urdf:
        if not (args.base and args.tip):
            raise SystemExit("taylorik plan: --urdf needs --base LINK and --tip LINK")
        robot = Robot.from_urdf_file(args.urdf, args.base, args.tip)  # a path, even one starting with "<"
        q0 = default_q0(robot, pose=args.task == "pose")
    else:
        if args.base or args.tip:
            raise InvalidInputError("--base and --tip are for --urdf (a bundled --robot has its own chain)")
        name = args.robot or "planar5"
        robot = load_robot(name)
        q0 = DEFAULT_Q0[name]
    return robot, (np.array(args.q0) if args.q0 is not None else q0)


def _check_q0(robot: Robot, q0: np.ndarray) -> None:
    """Refuse a q0 more than 2π outside the joint limits (degrees, most likely); warn when outside."""
    if q0.shape != (robot.dof,):
        return  # plan() names the shape
    excess = check_radians(robot, q0, "q0")
    names = robot.joint_names
    for j in np.flatnonzero(excess > 0):
        print(
            f"warning: q0[{j}] = {q0[j]:g} is outside joint {names[j]}'s limits "
            f"[{robot.lower[j]:g}, {robot.upper[j]:g}]",
            file=sys.stderr,
        )


def _path(args, robot: Robot, q0: np.ndarray) -> paths.Path:
    if args.path_file and args.path:
        raise InvalidInputError("give --path or --path-file, not both")
    if (args.start or args.end) and args.path != "line":
        raise InvalidInputError("--start and --end are for --path line")
    if args.path_file:
        return paths.from_csv(args.path_file)
    if args.path == "line":
        if args.end is None:
            raise InvalidInputError(
                "--path line needs --end X,Y,Z (and optionally --start X,Y,Z; default: the tip at q0)"
            )
        tip = robot.position(as_vector(q0, robot.dof, "q0"))
        start = tip if args.start is None else np.asarray(args.start, dtype=float)
        off = float(np.linalg.norm(start - tip)) if start.shape == (3,) else 0.0  # (paths names a bad shape)
        if off > 1e-3 and not args.no_anchor:  # coordinates the user gave, not to be moved silently
            raise InvalidInputError(
                f"--start ({', '.join(f'{v:.4g}' for v in start)}) m is {off:.4g} m from the tip at q0 "
                f"({', '.join(f'{v:.4g}' for v in tip)}) m: the line would be shifted to start at the "
                f"tip. Give a --q0 that puts the tip at --start, leave --start out (the line then "
                f"starts at the tip), or pass --no-anchor (the run then starts {off:.4g} m off its path)"
            )
        return paths.line(start, args.end, args.period)
    shape = args.path or "tricuspid"
    size = args.size if args.size is not None else SIZE_OF_REACH[shape] * _reach(robot)
    return PATHS[shape](size, args.period)


def _task(args):
    if args.task == "pose":
        if args.axes:
            raise InvalidInputError("--axes is for --task position (a pose task has x, y, z)")
        return PoseTask(free_axis=args.free_axis) if args.free_axis else PoseTask()
    if args.free_axis:
        raise InvalidInputError("--free-axis is for --task pose")
    return None


OUTPUTS = ("trajectory.csv", "result.npz", "trajectory.yaml", "motion.png", "error.png", "joints.png")


def _prepare_out(folder: Path) -> bool:
    """Make sure the output folder can be written before any planning; True if it was made."""
    if folder.exists() and not folder.is_dir():
        raise OSError(f"--out {str(folder)!r} exists and is not a folder")
    made = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):  # can we write there at all?
            pass
    except OSError as exc:
        raise OSError(f"--out {str(folder)!r} cannot be written: {exc.strerror or exc}") from None
    return made


def _show_other_warnings(caught: list) -> None:
    """The warnings recorded around plan() other than TrackingWarning, shown as they would have been."""
    for w in caught:
        if not issubclass(w.category, TrackingWarning):
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def cmd_plan(args) -> int:
    """``taylorik plan``: plan one run and write its files into the output folder.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status: 0, or 2 when the run lost its path (TrackingWarning; the files
        are written).
    """
    if args.frames < 2:
        raise InvalidInputError(f"--frames = {args.frames}: an animation needs at least 2 frames")
    if args.animate:
        try:
            import PIL  # noqa: F401
        except ImportError:
            raise TaylorIKError(
                "--animate needs Pillow, which is not installed: pip install pillow"
            ) from None
    robot, q0 = _robot(args)
    _check_q0(robot, q0)
    path = _path(args, robot, q0)
    task = _task(args)
    out = Path(args.out)
    made = _prepare_out(out)
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", TrackingWarning)
            res = plan(
                robot,
                path,
                q0,
                sigma=args.sigma,
                h=args.h,
                scheme=args.scheme,
                task=task,
                axes=None if task is not None else args.axes,
                duration=args.duration,
                anchor=not args.no_anchor,
                damping=args.damping,
                check_h=not args.no_check_h,
                startup=args.startup,
                tol=args.tol,
            )
    except BaseException as exc:
        _show_other_warnings(caught)
        if args.html and getattr(exc, "partial", None) is not None:  # show where it failed
            exc.partial.to_html(out / "motion.html", robot, failure=exc)
            print(f"wrote {out}/motion.html up to the failure", file=sys.stderr)
        elif made:
            with contextlib.suppress(OSError):
                out.rmdir()  # only if still empty
        raise
    if args.path_file and not args.no_anchor:  # coordinates the user gave
        shift = robot.position(q0) - path.start
        if np.linalg.norm(shift) > 1e-3:
            print(
                f"note: the path was shifted by ({', '.join(f'{v:.4g}' for v in shift)}) m to start "
                f"at the tip; --no-anchor keeps its own coordinates",
                file=sys.stderr,
            )
    res.to_csv(out / "trajectory.csv")
    res.save(out / "result.npz")
    res.to_ros_yaml(out / "trajectory.yaml")
    for name, fig in (
        ("motion.png", plots.motion(res, robot)),
        ("error.png", plots.error(res)),
        ("joints.png", plots.joints(res)),
    ):
        with atomic_write(out / name) as fh:
            fig.savefig(fh, format="png", dpi=110)
    written = list(OUTPUTS)
    if args.animate:
        plots.animate(res, robot, out / "motion.gif", frames=args.frames)
        written.append("motion.gif")
    if args.html:
        res.to_html(out / "motion.html", robot)
        written.append("motion.html")
    unit = dict(zip(res._names(), res._units()))
    for joint, (first, last, excess) in res.limit_violations.items():
        print(
            f"warning: joint {joint} leaves its URDF limits from t = {first:g} s to t = {last:g} s "
            f"(by up to {excess:.4g} {unit[joint]})",
            file=sys.stderr,
        )
    for joint, (first, last, excess) in res.velocity_violations.items():
        print(
            f"warning: joint {joint} moves faster than its URDF velocity limit from t = {first:g} s "
            f"to t = {last:g} s (by up to {excess:.4g} {unit[joint]}/s)",
            file=sys.stderr,
        )
    print(f"{res!r}")
    print(f"max error {res.max_error:.4e} m over {len(res.t) - 1} steps; wrote {out}/" + ", ".join(written))
    lost = [w.message for w in caught if issubclass(w.category, TrackingWarning)]
    _show_other_warnings(caught)
    if lost:  # the files are written, but the run is not a plan to use: say so in the status
        print(f"taylorik plan: error: {lost[0]}\n(the files in {out} hold the run as it is)", file=sys.stderr)
        return 2
    return 0


def cmd_formulas(args) -> int:
    """``taylorik formulas``: print the table of built-in formulas, or design one.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (:func:`build_parser`).

    Returns
    -------
    int
        The exit status, 0.
    """
    from . import formulas

    if args.design is None:
        print(formulas.format_table())
        return 0
    past, order = args.design
    f = formulas.design(past, order, args.objective)
    print(formulas.format_table([formulas.row(f)]))
    c, b = f.exact
    print("c = (" + ", ".join(f"{n}/{d}" for n, d in c) + f"), b = {b[0]}/{b[1]}")
    return 0


def main(argv=None) -> int:
    """Run the ``taylorik`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, 2 for a TaylorIKError (bad input, a failed run) and for a
        run that lost its path (TrackingWarning; its files are written), 1 for an output
        that cannot be written.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_numbers_after_options(argv))
    try:
        if args.command == "reproduce":
            from .paper.reproduce import reproduce

            reproduce(args.out, quick=args.quick)
            return 0
        if args.command == "formulas":
            return cmd_formulas(args)
        if args.command == "bench":
            from .bench import main as bench_main

            bench_main(args.out, quick=args.quick)
            return 0
        return cmd_plan(args)
    except TaylorIKError as exc:
        print(f"taylorik {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # an output that cannot be written (full disk, no permission, ...)
        print(f"taylorik {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
