"""The ``taylorik`` command."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import experiments, paths, plots
from .errors import TaylorIKError
from .planner import plan
from .result import atomic_write
from .robot import BUNDLED_ROBOTS, Robot, load_robot

PATHS = {"tricuspid": paths.tricuspid, "astroid": paths.astroid, "circle": paths.circle}
#: Default q0 (rad) of the bundled arms: the experiments' set-ups.
DEFAULT_Q0 = {"planar5": np.full(5, np.pi / 18), "puma560": np.zeros(6), "ur5": experiments.UR5_Q0,
              "panda": experiments.PANDA_Q0, "iiwa14": experiments.IIWA14_Q0}


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="taylorik",
        description="High-precision motion planning for redundant robot arms: the pseudo-inverse "
                    "scheme discretised by Euler (O(sigma^2)) or the Taylor-type formula (O(sigma^4)).")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("reproduce", help="reproduce the paper: figures, Table 1, convergence, report.md",
                       description="Run the paper's simulations with the defaults of "
                                   "docs/experiments.md and write PNG figures, table1.csv, "
                                   "convergence.csv and report.md.")
    r.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    r.add_argument("--quick", action="store_true",
                   help="a shorter sigma grid for the convergence study (for tests)")

    b = sub.add_parser("bench", help="speed and accuracy-against-cost benchmarks (prints tables)",
                       description="Time the one-pass and KDL backends, a hand-written C++ loop and a "
                                   "numpy implementation on the PUMA560 task, then compare accuracy "
                                   "against CPU time with solve_ivp and Newton IK.")
    b.add_argument("--out", default="bench", metavar="DIR", help="folder for the plot (default: bench)")
    b.add_argument("--quick", action="store_true", help="fewer steps and settings")

    q = sub.add_parser("plan", help="plan one joint trajectory and write CSV, .npz and figures",
                       description="Plan a joint trajectory for a bundled or URDF arm along a built-in "
                                   "path, write trajectory.csv, result.npz, motion.png and error.png, "
                                   "and print the maximum tip error.")
    arm = q.add_mutually_exclusive_group()
    arm.add_argument("--robot", choices=sorted(BUNDLED_ROBOTS), default=None,
                     help="a bundled arm (default: planar5 unless --urdf is given)")
    arm.add_argument("--urdf", metavar="FILE", help="a URDF file (with --base and --tip)")
    q.add_argument("--base", metavar="LINK", help="base link of the chain (with --urdf)")
    q.add_argument("--tip", metavar="LINK", help="tip link of the chain (with --urdf)")
    q.add_argument("--path", choices=sorted(PATHS), default="tricuspid", help="path shape (default: tricuspid)")
    q.add_argument("--size", type=float, default=None, metavar="M",
                   help="path size in metres: a of tricuspid/astroid, radius of circle "
                        "(default: 0.5, 0.15, 0.1)")
    q.add_argument("--period", type=float, default=10.0, metavar="S",
                   help="period T of the path in seconds (default: 10)")
    q.add_argument("--scheme", choices=["taylor", "euler"], default="taylor",
                   help="taylor: Eq. 8, O(sigma^4); euler: Eq. 6, O(sigma^2) (default: taylor)")
    q.add_argument("--sigma", type=float, default=0.01, metavar="S", help="sampling time in seconds (default: 0.01)")
    q.add_argument("--h", type=float, default=0.2,
                   help="step length, 0 < h < 2/3 for taylor, 0 < h < 2 for euler (default: 0.2)")
    q.add_argument("--duration", type=float, default=None, metavar="S",
                   help="time span in seconds (default: the path's period)")
    q.add_argument("--q0", type=_floats, default=None, metavar="Q1,Q2,...",
                   help="initial joint values in radians (metres for prismatic joints); default: "
                        "the paper's for bundled arms, zeros otherwise")
    q.add_argument("--axes", default=None, help="task axes, e.g. xy or xyz (default: xy for a planar arm, else xyz)")
    q.add_argument("--no-anchor", action="store_true",
                   help="use the path's own coordinates instead of starting it at the tip")
    q.add_argument("--damping", type=float, default=0.0, metavar="M",
                   help="damped least squares factor lambda in metres; > 0 carries on through singularities")
    q.add_argument("--startup", choices=["euler", "rk4"], default="euler",
                   help="first steps by euler (the paper's Eq. 9) or rk4 (keeps O(sigma^4) when the path "
                        "starts with a non-zero acceleration)")
    q.add_argument("--out", default="plan-output", metavar="DIR", help="output folder (default: plan-output)")
    return p


def _robot(args) -> tuple[Robot, np.ndarray]:
    if args.urdf:
        if not (args.base and args.tip):
            raise SystemExit("taylorik plan: --urdf needs --base LINK and --tip LINK")
        robot = Robot.from_urdf_file(args.urdf, args.base, args.tip)  # a path, even one starting with "<"
        q0 = np.zeros(robot.dof)
    else:
        name = args.robot or "planar5"
        robot = load_robot(name)
        q0 = DEFAULT_Q0[name]
    return robot, (np.array(args.q0) if args.q0 is not None else q0)


def cmd_plan(args) -> int:
    robot, q0 = _robot(args)
    make = PATHS[args.path]
    path = make(args.size, args.period) if args.size is not None else make(period=args.period)
    res = plan(robot, path, q0, sigma=args.sigma, h=args.h, scheme=args.scheme,
               axes=args.axes, duration=args.duration, anchor=not args.no_anchor,
               damping=args.damping, startup=args.startup)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res.to_csv(out / "trajectory.csv")
    res.save(out / "result.npz")
    for name, fig in (("motion.png", plots.motion(res, robot)), ("error.png", plots.error(res))):
        with atomic_write(out / name) as fh:
            fig.savefig(fh, format="png", dpi=110)
    for joint, (first, last, excess) in res.limit_violations.items():
        print(f"warning: joint {joint} leaves its URDF limits from t = {first:g} s to t = {last:g} s "
              f"(by up to {excess:.4g} rad or m)", file=sys.stderr)
    print(f"{res!r}")
    print(f"max error {res.max_error:.4e} m over {len(res.t) - 1} steps; wrote {out}/trajectory.csv, "
          f"result.npz, motion.png, error.png")
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "reproduce":
            from .reproduce import reproduce
            reproduce(args.out, quick=args.quick)
            return 0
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
