"""``taylorik reproduce``: the paper's simulations, figures, Table 1 and the convergence study.

And a report that sets every number beside the paper's.
"""

from __future__ import annotations

import csv
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__, html, paths, plots
from ..planner import PoseTask
from ..robot import load_robot
from . import experiments, studies

__all__ = ["reproduce", "FULL_SIGMAS", "QUICK_SIGMAS"]

#: σ grids (s) of the convergence study: halvings from 0.02 s. The full grid
#: reaches the rounding floor on purpose, to show where O(σ⁴) ends.
FULL_SIGMAS = tuple(0.02 / 2**i for i in range(10))
QUICK_SIGMAS = tuple(0.02 / 2**i for i in range(6))

FIGURE_TITLES = {
    "fig1": "Fig. 1: planar five-link arm, Euler (Eq. 6), σ = 0.01 s, h = 0.15",
    "fig2": "Fig. 2: planar five-link arm, Taylor (Eq. 8), σ = 0.01 s, h = 0.15",
    "fig3": "Fig. 3: planar five-link arm, Taylor (Eq. 8), σ = 0.001 s, h = 0.15",
    "fig4": "Fig. 4: PUMA560, Taylor (Eq. 8), σ = 0.01 s, h = 0.2",
    "fig5": "Fig. 5: PUMA560, Taylor (Eq. 8), σ = 0.001 s, h = 0.2",
    "ur5": "UR5, Taylor (Eq. 8), σ = 0.01 s, h = 0.2 (set-up of taylorik's choosing)",
}


OBSTACLE_TITLE = "Eq. 3: the Panda's elbow clears a sphere with Obstacles(margin=0.02, gain=0.05)"


@dataclass
class Row:
    """One line of the figures' table.

    Attributes
    ----------
    case : str
        The figure, e.g. "Fig. 1".
    scheme : str
        The formula.
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    max_error : float
        taylorik's maximum tip error (m).
    paper : float or None
        The paper's (m); None where it gives no number.
    """

    case: str
    scheme: str
    sigma: float
    h: float
    max_error: float
    paper: float | None

    @property
    def ratio(self) -> float | None:
        """The ratio of taylorik's maximum error to the paper's, or None."""
        return None if self.paper is None else self.max_error / self.paper


def _fmt(v: float | None, spec: str = ".4e") -> str:
    return "—" if v is None or not np.isfinite(v) else format(v, spec)


def _save(fig, path: Path) -> None:
    fig.savefig(path, dpi=110)


def reproduce(out: str | Path = "results", quick: bool = False, progress=print) -> dict:
    """Run everything and write the results into ``out``.

    Figures, ``table1.csv``, ``convergence.csv``, ``report.md``, a web page per run
    and ``index.html`` linking them.

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder (made if missing).
    quick : bool
        Shorter σ grids (for tests).
    progress : callable or None
        Called with a line of text per stage (``print`` by default; None: quiet).

    Returns
    -------
    dict
        The numbers: ``figures`` (Row), ``table1`` {(σ, h): max error (m)},
        ``convergence`` {(arm, scheme): Convergence}, ``formulas``, ``elapsed`` (s).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    say = progress or (lambda _text: None)

    # Fig. 1-5 and the UR5 run
    rows: list[Row] = []
    setups = dict(experiments.figures(), ur5=experiments.ur5())
    for i, (key, setup) in enumerate(setups.items(), 1):
        t0 = time.perf_counter()
        res = setup.run()
        res.save(out / f"{key}.npz")
        _save(plots.figure(res, setup.robot, FIGURE_TITLES[key]), out / f"{key}.png")
        res.to_html(out / f"{key}.html", setup.robot, title=FIGURE_TITLES[key], shared_script=True)
        paper = experiments.PAPER_FIGURE_ERRORS.get(key)
        rows.append(
            Row(
                FIGURE_TITLES[key].split(":")[0] if key != "ur5" else "UR5",
                setup.scheme,
                setup.sigma,
                setup.h,
                res.max_error,
                paper,
            )
        )
        say(
            f"[figures {i}/{len(setups)}] {key}: {setup.name}, {setup.scheme}, sigma = {setup.sigma:g} s, "
            f"h = {setup.h:g}: max error {res.max_error:.4e} m ({time.perf_counter() - t0:.1f} s)"
        )

    # Table 1
    table = {}
    for sigma in experiments.TABLE1_SIGMAS:
        for h in experiments.TABLE1_HS:
            table[(sigma, h)] = experiments.puma560(sigma, h).run().max_error
    say(f"[table 1] {len(table)} PUMA560 runs done")
    with open(out / "table1.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sigma_s", "h", "max_error_m", "paper_m", "ratio"])
        for (sigma, h), err in table.items():
            paper = experiments.PAPER_TABLE1[(sigma, h)]
            w.writerow([sigma, h, f"{err:.6e}", f"{paper:.4e}", f"{err / paper:.4f}"])

    # Convergence: both schemes on each arm
    sigmas = QUICK_SIGMAS if quick else FULL_SIGMAS
    arms = {"planar5": experiments.five_link, "puma560": experiments.puma560, "ur5": experiments.ur5}
    conv: dict[tuple[str, str], studies.Convergence] = {}
    for arm, make in arms.items():
        for scheme in ("euler", "taylor"):
            setup = make(scheme=scheme)
            conv[(arm, scheme)] = studies.convergence(
                setup.robot,
                setup.path,
                setup.q0,
                sigmas,
                h=setup.h,
                scheme=scheme,
                label=f"{setup.name}, {scheme}",
                startup=setup.startup,
            )
            c = conv[(arm, scheme)]
            say(
                f"[convergence] {arm}, {scheme}: slope {c.slope:.3f} over {c.used.sum()} of "
                f"{len(c.sigmas)} points" + ("" if c.follows_order else f"  WARNING: expected {c.order}")
            )
        pair = [conv[(arm, "euler")], conv[(arm, "taylor")]]
        _save(
            studies.plot_convergence(pair, f"Convergence, {make().name}, h = {make().h:g}"),
            out / f"convergence_{arm}.png",
        )
    with open(out / "convergence.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["arm", "scheme", "h", "sigma_s", "max_error_m", "in_fit"])
        for (arm, scheme), c in conv.items():
            for s, e, u in zip(c.sigmas, c.max_errors, c.used):
                w.writerow([arm, scheme, c.h, f"{s:.8g}", f"{e:.6e}", int(u)])

    # The formula family (beyond the paper): every built-in formula on each arm
    family = {}
    for arm, make in experiments.FAMILY_ARMS.items():
        grid = studies.FAMILY_SIGMAS[:5] if quick else studies.FAMILY_SIGMAS
        family[arm] = studies.family_convergence(make(), grid, progress=say)
    _save(
        studies.plot_convergence(
            family["puma560"], "Formula family, PUMA560, Table-1 astroid, recommended h"
        ),
        out / "formulas_puma560.png",
    )
    with open(out / "formulas.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["arm", "scheme", "order", "h", "sigma_s", "max_error_m", "in_fit"])
        for arm, studies_ in family.items():
            for c in studies_:
                for s_, e, u in zip(c.sigmas, c.max_errors, c.used):
                    w.writerow([arm, c.scheme, c.order, f"{c.h:.6g}", f"{s_:.8g}", f"{e:.6e}", int(u)])

    # Pose tasks (beyond the paper): the Panda holds the tool's orientation
    pose = {}
    panda = load_robot("panda")
    for key, task in (("pose", PoseTask()), ("free_z", PoseTask(free_axis="z"))):
        pose[key] = studies.pose_convergence(
            panda, paths.astroid(a=0.1), experiments.PANDA_Q0, task, h=0.3, label=f"Panda, {task.name}"
        )
        c = pose[key]
        say(
            f"[pose] {c.label}: position slope {c.position_slope:.3f}, orientation slope "
            f"{c.orientation_slope:.3f}"
        )
    _save(
        studies.plot_pose_convergence(
            list(pose.values()), "Pose tasks, Panda, astroid a = 0.1 m, Taylor, h = 0.3"
        ),
        out / "pose_panda.png",
    )

    # Eq. 3: null-space objectives
    from . import eq3

    drift = eq3.drift_runs()
    limits = eq3.joint_limit_runs()
    obstacle = eq3.obstacle_runs()
    _save(eq3.plot(drift, limits, obstacle), out / "eq3.png")
    obstacle.avoided.to_html(
        out / "eq3_obstacle.html",
        obstacle.robot,
        title=OBSTACLE_TITLE,
        obstacles=[obstacle.sphere],
        shared_script=True,
    )
    say("[eq. 3] drift, joint limits and obstacle runs done")

    elapsed = time.perf_counter() - started
    _write_report(
        out / "report.md", rows, table, conv, quick, elapsed, pose, (drift, limits, obstacle), family
    )
    html.write_index(
        out / "index.html",
        [
            (
                f"{k}.html",
                r.case,
                r.scheme,
                r.sigma,
                r.h,
                r.max_error,
                "order 1e-11" if k == "fig3" else r.paper,
            )
            for k, r in zip(setups, rows)
        ],
        table,
        experiments.PAPER_TABLE1,
        conv,
        pages=[
            ("eq3_obstacle.html", OBSTACLE_TITLE),
            ("report.md", "report.md: every number beside the paper's"),
        ],
        notes=f"taylorik {__version__}, {'quick' if quick else 'full'} run, {elapsed:.1f} s.",
    )
    _print_summary(rows, table, conv, say)
    say(f"wrote {out}/report.md, {out}/index.html, figures and tables in {elapsed:.1f} s")
    return {"figures": rows, "table1": table, "convergence": conv, "formulas": family, "elapsed": elapsed}


def _write_report(
    path: Path, rows, table, conv, quick: bool, elapsed: float, pose=None, eq3=None, family=None
) -> None:
    L = []
    L.append("# taylorik: reproduction of the paper\n")
    L.append(
        "*Design of High-Precision Motion Planning and Optimization Strategies Based on "
        "Redundant Robot Arms*: the pseudo-inverse scheme (Eq. 4) discretised by Euler "
        "(Eq. 6, error O(σ²)) and by the 5-step Taylor-type formula (Eq. 8, started by "
        "Eq. 9, error O(σ⁴)).\n"
    )
    L.append(
        f"taylorik {__version__}, Python {platform.python_version()}, "
        f"{platform.machine()}; {'quick' if quick else 'full'} run, {elapsed:.1f} s. "
        "Set-ups as in docs/experiments.md: time warp φ(t) = 2π sin²(πt/2T), T = 10 s; paths anchored "
        "at the tip's start, in the base x-y plane.\n"
    )
    L.append("## Figures 1-5 (and the UR5)\n")
    L.append("| case | scheme | σ (s) | h | max error (m) | paper (m) | ratio | figure |")
    L.append("|---|---|---|---|---|---|---|---|")
    for key, r in zip(["fig1", "fig2", "fig3", "fig4", "fig5", "ur5"], rows):
        paper = "order 1e-11" if key == "fig3" else _fmt(r.paper)
        ratio = "—" if key == "fig3" else _fmt(r.ratio, ".3f")
        L.append(
            f"| {r.case} | {r.scheme} | {r.sigma:g} | {r.h:g} | {r.max_error:.4e} | {paper} | "
            f"{ratio} | [{key}.png]({key}.png) |"
        )
    L.append(
        "\nEach figure: (a) the arm as a stick figure at regular instants (light early, dark "
        "late), the desired path dashed red, the actual path blue; (b) the error components "
        "and, below, its norm on a log scale. The paper gives no set-up for the UR5 its "
        "abstract names; taylorik's: tricuspid a = 0.1 m, q0 = (π, −π/3, π/2, −2π/3, −π/2, 0).\n"
    )
    L.append("## Table 1: PUMA560, Taylor, maximum error (m)\n")
    L.append("Each cell: taylorik / paper (ratio).\n")
    L.append("| | " + " | ".join(f"σ = {s:g}" for s in experiments.TABLE1_SIGMAS) + " |")
    L.append("|---|" + "---|" * len(experiments.TABLE1_SIGMAS))
    for h in experiments.TABLE1_HS:
        cells = []
        for s in experiments.TABLE1_SIGMAS:
            ours, paper = table[(s, h)], experiments.PAPER_TABLE1[(s, h)]
            cells.append(f"{ours:.4e} / {paper:.4e} ({ours / paper:.2f})")
        L.append(f"| h = {h:g} | " + " | ".join(cells) + " |")
    ratios = np.array([table[k] / experiments.PAPER_TABLE1[k] for k in table])
    L.append(
        f"\nRatios range from {ratios.min():.2f} to {ratios.max():.2f}. As in the paper, "
        "each tenfold cut of σ cuts the error by about 10⁴, and a larger h lowers it.\n"
    )
    L.append("## Convergence\n")
    L.append(
        "Least-squares slope of log10(max error) against log10(σ). Expected: 2 for Euler, "
        "4 for Taylor. Points at the double-precision rounding floor (10 ε times the path's "
        "size) or where the error stops following σ^order are left out of the fit.\n"
    )
    L.append("| arm | scheme | h | σ grid (s) | slope | expected | left out of the fit | figure |")
    L.append("|---|---|---|---|---|---|---|---|")
    for (arm, scheme), c in conv.items():
        left = ", ".join(f"σ = {s:.3g} ({e:.1e} m)" for s, e in zip(c.sigmas[~c.used], c.max_errors[~c.used]))
        L.append(
            f"| {arm} | {scheme} | {c.h:g} | {c.sigmas.max():g} … {c.sigmas.min():.3g} | "
            f"{c.slope:.3f} | {c.order} | {left or 'none'} | "
            f"[convergence_{arm}.png](convergence_{arm}.png) |"
        )
    if family:
        L.append("\n## The formula family (beyond the paper)\n")
        L.append(
            "Every built-in formula (`taylorik formulas`) on each arm's task, at its recommended h, "
            "with plan()'s default start-up (rk4 up to order 4, refined above), σ in steps of √2. "
            "Each cell: the slope fitted over the σ range named, the finest three σ whose errors "
            "stay above 10 times the arm's measured floor (the smallest error any formula reaches "
            "there, named in the last column), and the local slopes from the coarsest σ to the end "
            "of that range, coarse to fine: a high-order formula's coarse σ are not yet asymptotic, "
            "and its slope rises to its order only a factor 2-3 in σ above the floor. Figure for PUMA560: "
            "[formulas_puma560.png](formulas_puma560.png); numbers in `formulas.csv`.\n"
        )
        first = next(iter(family.values()))
        L.append("| arm | " + " | ".join(f"{c.scheme} (order {c.order})" for c in first) + " | floor (m) |")
        L.append("|---|" + "---|" * (len(first) + 1))
        for arm, studies_ in family.items():
            cells = [
                f"{c.slope:.2f} (σ {c.sigmas[c.used].max():.3g} … {c.sigmas[c.used].min():.3g}; local "
                + " ".join(f"{v:.2f}" for v in c.approach)
                + ")"
                if c.used.sum() >= 2
                else "—"
                for c in studies_
            ]
            L.append(f"| {arm} | " + " | ".join(cells) + f" | {studies_[0].floor:.1e} |")
        best = min(family["puma560"], key=lambda c: c.max_errors.min())
        L.append(
            f"\nSmallest PUMA560 error: {best.max_errors.min():.2e} m ({best.scheme}, σ = "
            f"{best.sigmas[np.argmin(best.max_errors)]:.3g} s); the paper's formula reaches "
            f"{family['puma560'][1].max_errors.min():.2e} m on the same grid.\n"
        )
    if pose:
        L.append("\n## Pose tasks (beyond the paper)\n")
        L.append(
            "Panda from q0 = Franka's ready pose, astroid a = 0.1 m in the base x-y plane, "
            "the tool's orientation at q0 held (`PoseTask()`, 6 rows) or only its z axis's "
            "direction (`PoseTask(free_axis='z')`, 5 rows), Taylor, h = 0.3. Both errors "
            "should fall as σ⁴.\n"
        )
        L.append(
            "| task | σ (s) | position error (m) | orientation error (rad) | slopes (position, "
            "orientation) | figure |"
        )
        L.append("|---|---|---|---|---|---|")
        for c in pose.values():
            sig = " / ".join(f"{s:g}" for s in c.sigmas)
            pe = " / ".join(f"{e:.3e}" for e in c.position_errors)
            oe = " / ".join(f"{e:.3e}" for e in c.orientation_errors)
            L.append(
                f"| {c.label} | {sig} | {pe} | {oe} | {c.position_slope:.3f}, "
                f"{c.orientation_slope:.3f} | [pose_panda.png](pose_panda.png) |"
            )
    if eq3:
        drift, limits, obstacle = eq3
        L.append("\n## Eq. 3: objectives in the null space (figure [eq3.png](eq3.png))\n")
        L.append("| run | u = 0 | with the objective |")
        L.append("|---|---|---|")
        for key, (free, rep) in drift.items():
            d0, d1 = (float(np.linalg.norm(r.q[-1] - r.q[0])) for r in (free, rep))
            L.append(
                f"| {key}: final drift ‖q_N − q_0‖ (rad), RepetitiveMotion(gain=5) | {d0:.3e} | {d1:.3e} |"
            )
            L.append(f"| {key}: max tracking error (m) | {free.max_error:.3e} | {rep.max_error:.3e} |")
        j = limits.robot.joint_names[limits.joint]
        L.append(
            f"| Panda circle, {j} lower limit raised to {limits.robot.lower[limits.joint]:.4f} rad: "
            "joints leaving their limits, JointLimits() | "
            f"{', '.join(limits.free.limit_violations) or 'none'} "
            f"| {', '.join(limits.limited.limit_violations) or 'none'} |"
        )
        L.append(
            f"| the same: max tracking error (m) | {limits.free.max_error:.3e} | "
            f"{limits.limited.max_error:.3e} |"
        )
        L.append(
            f"| Panda circle, sphere r = {obstacle.sphere[1]:.3f} m at the elbow's mid-run position: "
            "smallest clearance (m), Obstacles(margin=0.02, gain=0.05) | "
            f"{np.nanmin(obstacle.free_clearance):.4f} | "
            f"{obstacle.avoided.min_clearance:.4f} at t = {obstacle.avoided.min_clearance_time:.2f} s |"
        )
        L.append(
            f"| the same: max tracking error (m) | {obstacle.free.max_error:.3e} | "
            f"{obstacle.avoided.max_error:.3e} |"
        )
    L.append(
        "\nRaw numbers: `table1.csv`, `convergence.csv`; every run of the figures as "
        "`<case>.npz` (load with `taylorik.Result.load`).\n"
    )
    path.write_text("\n".join(L) + "\n")


def _print_summary(rows, table, conv, say) -> None:
    say("")
    say(f"{'case':<12} {'scheme':<7} {'sigma':>7} {'h':>5} {'max error (m)':>14} {'paper (m)':>12}")
    for r in rows:
        paper = "order 1e-11" if r.case == "Fig. 3" else _fmt(r.paper)
        say(f"{r.case:<12} {r.scheme:<7} {r.sigma:>7g} {r.h:>5g} {r.max_error:>14.4e} {paper:>12}")
    for (s, h), err in table.items():
        say(
            f"{'Table 1':<12} {'taylor':<7} {s:>7g} {h:>5g} {err:>14.4e} "
            f"{experiments.PAPER_TABLE1[(s, h)]:>12.4e}"
        )
    for (arm, scheme), c in conv.items():
        say(f"slope {arm:<8} {scheme:<7} {c.slope:6.3f} (expected {c.order})")
