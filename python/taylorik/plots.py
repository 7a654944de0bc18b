"""Figures in the paper's style, built on matplotlib's object API (no pyplot,
so they render headless with Agg). Every function returns a Figure."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .result import Result
from .robot import Robot

__all__ = ["motion", "error", "figure", "convergence", "pose_convergence", "eq3"]

DESIRED = dict(color="tab:red", lw=1.6, ls="--", label="desired path")
ACTUAL = dict(color="tab:blue", lw=1.0, label="actual path")


def _instants(result: Result, count: int) -> np.ndarray:
    return np.unique(np.linspace(0, len(result.t) - 1, count).round().astype(int))


def _draw_motion(ax, result: Result, robot: Robot, count: int) -> None:
    ax_ids = list(result.axes)
    three_d = len(ax_ids) == 3
    for j, k in enumerate(_instants(result, count)):
        pts = robot.link_positions(result.q[k])
        keep = np.r_[True, np.any(np.abs(np.diff(pts, axis=0)) > 1e-12, axis=1)]
        pts = pts[keep]
        shade = 0.75 - 0.5 * j / max(count - 1, 1)
        style = dict(color=str(shade), lw=1.2, marker="o", ms=2.5)
        if three_d:
            ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], **style)
        else:
            ax.plot(pts[:, ax_ids[0]], pts[:, ax_ids[-1]] if len(ax_ids) > 1 else pts[:, 1], **style)
    cols = [result.desired[:, i] for i in range(len(ax_ids))]
    acts = [result.actual[:, i] for i in range(len(ax_ids))]
    if len(ax_ids) == 1:  # a one-axis task: show the other base axis at the start value
        return
    ax.plot(*cols, **DESIRED)
    ax.plot(*acts, **ACTUAL)
    names = result.axis_names
    ax.set_xlabel(f"{names[0]} (m)")
    ax.set_ylabel(f"{names[1]} (m)")
    if three_d:
        ax.set_zlabel("z (m)")
        lo = np.minimum(ax.get_xlim3d()[0], 0), ax.get_ylim3d()[0], ax.get_zlim3d()[0]
        hi = ax.get_xlim3d()[1], ax.get_ylim3d()[1], ax.get_zlim3d()[1]
        ax.set_box_aspect(np.subtract(hi, lo))
    else:
        ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")


def _draw_error(ax_components, ax_norm, result: Result) -> None:
    for i, name in enumerate(result.axis_names):
        ax_components.plot(result.t, result.error[:, i], lw=1.0, label=f"$e_{name}$")
    ax_components.set_ylabel("error (m)")
    ax_components.legend(loc="best", fontsize="small", ncol=3)
    ax_components.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    norm = np.where(result.error_norm > 0, result.error_norm, np.nan)
    ax_norm.semilogy(result.t, norm, color="k", lw=1.0, label=r"$\|e\|_2$")
    ax_norm.axhline(result.max_error, color="tab:red", lw=0.8, ls=":",
                    label=f"max {result.max_error:.3e} m")
    ax_norm.set_xlabel("t (s)")
    ax_norm.set_ylabel(r"$\|e\|_2$ (m)")
    ax_norm.legend(loc="best", fontsize="small")
    for ax in (ax_components, ax_norm):
        ax.grid(True, alpha=0.3)


def motion(result: Result, robot: Robot, count: int = 16) -> Figure:
    """(a) The arm as a stick figure at ``count`` regular instants, with the desired and actual tip paths."""
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.add_subplot(projection="3d" if len(result.axes) == 3 else None)
    _draw_motion(ax, result, robot, count)
    return fig


def error(result: Result) -> Figure:
    """(b) The tip error over time: its components, and its norm on a log scale."""
    fig = Figure(figsize=(6, 5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    _draw_error(top, bottom, result)
    return fig


def figure(result: Result, robot: Robot, title: str = "", count: int = 16) -> Figure:
    """Both panels side by side, as the paper shows each simulation."""
    fig = Figure(figsize=(12, 5), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1, 1])
    ax = left.add_subplot(projection="3d" if len(result.axes) == 3 else None)
    _draw_motion(ax, result, robot, count if len(result.axes) < 3 else min(count, 10))
    left.suptitle("(a) arm motion", fontsize="medium")
    top, bottom = right.subplots(2, 1, sharex=True)
    _draw_error(top, bottom, result)
    right.suptitle("(b) end-effector error", fontsize="medium")
    if title:
        fig.suptitle(title)
    return fig


def convergence(studies, title: str = "") -> Figure:
    """Maximum error against σ on log-log axes, with σ² and σ⁴ reference lines.
    ``studies``: one :class:`taylorik.studies.Convergence` or a list of them."""
    studies = [studies] if hasattr(studies, "sigmas") else list(studies)
    fig = Figure(figsize=(6.5, 5), layout="constrained")
    ax = fig.add_subplot()
    markers = "osD^v<>"
    for i, st in enumerate(studies):
        line, = ax.loglog(st.sigmas, st.max_errors, marker=markers[i % 7], lw=1.2,
                          label=f"{st.label} (slope {st.slope:.2f})")
        if (~st.used).any():
            ax.loglog(st.sigmas[~st.used], st.max_errors[~st.used], marker=markers[i % 7], ls="none",
                      mfc="white", color=line.get_color())
    s = np.array([min(st.sigmas.min() for st in studies), max(st.sigmas.max() for st in studies)])
    for order, ls in ((2, ":"), (4, "--")):
        # through a point 4x above the largest-σ point of a study of that order
        match = [st for st in studies if st.order == order] or studies
        anchor = 4 * max(st.max_errors[np.argmax(st.sigmas)] for st in match)
        ax.loglog(s, anchor * (s / s[-1]) ** order, color="grey", ls=ls, lw=1,
                  label=rf"$\propto\sigma^{order}$")
    if any((~st.used).any() for st in studies):
        ax.plot([], [], marker="o", ls="none", mfc="white", color="grey",
                label="open: left out of the fit (rounding floor)")
    ax.set_xlabel(r"$\sigma$ (s)")
    ax.set_ylabel("maximum error (m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    if title:
        ax.set_title(title)
    return fig


def pose_convergence(studies, title: str = "") -> Figure:
    """Position (m) and orientation (rad) maximum errors of pose tasks against
    σ, log-log, with a σ⁴ reference line. ``studies``: PoseConvergence objects."""
    fig = Figure(figsize=(6.5, 5), layout="constrained")
    ax = fig.add_subplot()
    for st, marker in zip(studies, "osD^"):
        ax.loglog(st.sigmas, st.position_errors, marker=marker, lw=1.2,
                  label=f"{st.label}: position, m (slope {st.position_slope:.2f})")
        ax.loglog(st.sigmas, st.orientation_errors, marker=marker, lw=1.2, ls="-.",
                  label=f"{st.label}: orientation, rad (slope {st.orientation_slope:.2f})")
    s = np.array([min(st.sigmas.min() for st in studies), max(st.sigmas.max() for st in studies)])
    anchor = 4 * max(st.position_errors.max() for st in studies)
    ax.loglog(s, anchor * (s / s[-1]) ** 4, color="grey", ls="--", lw=1, label=r"$\propto\sigma^4$")
    ax.set_xlabel(r"$\sigma$ (s)")
    ax.set_ylabel("maximum error (m or rad)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    if title:
        ax.set_title(title)
    return fig


def eq3(drift, limits, obstacle) -> Figure:
    """The Eq. 3 runs: joint drift ‖q_k − q_0‖ with and without
    RepetitiveMotion, the limited joint against its limit, and the clearance
    to the sphere with and without Obstacles."""
    fig = Figure(figsize=(13, 4), layout="constrained")
    a, b, c = fig.subplots(1, 3)
    for (key, (free, rep)), color in zip(drift.items(), ("tab:blue", "tab:orange", "tab:green")):
        a.semilogy(free.t, np.linalg.norm(free.q - free.q[0], axis=1) + 1e-16, color=color, lw=1,
                   label=f"{key}, u = 0")
        a.semilogy(rep.t, np.linalg.norm(rep.q - rep.q[0], axis=1) + 1e-16, color=color, lw=1, ls="--",
                   label=f"{key}, RepetitiveMotion")
    a.set_xlabel("t (s)")
    a.set_ylabel(r"$\|q_k - q_0\|$ (rad)")
    a.set_title("joint drift")
    a.legend(fontsize="x-small")
    j = limits.joint
    b.plot(limits.free.t, limits.free.q[:, j], lw=1, label="u = 0")
    b.plot(limits.limited.t, limits.limited.q[:, j], lw=1, label="JointLimits()")
    b.axhline(limits.robot.lower[j], color="k", ls=":", lw=1, label="limit")
    b.set_xlabel("t (s)")
    b.set_ylabel(f"{limits.robot.joint_names[j]} (rad)")
    b.set_title("a tightened joint limit")
    b.legend(fontsize="x-small")
    c.plot(obstacle.free.t, obstacle.free_clearance, lw=1, label="u = 0")
    c.plot(obstacle.avoided.t, obstacle.avoided_clearance, lw=1, label="Obstacles()")
    c.axhline(0.0, color="k", ls=":", lw=1, label="contact")
    c.set_xlabel("t (s)")
    c.set_ylabel("clearance to the sphere (m)")
    c.set_title("an obstacle in the elbow's path")
    c.legend(fontsize="x-small")
    return fig
