"""Figures in the paper's style, built on matplotlib's object API.

No pyplot, so they render headless with Agg. Every function returns a Figure.
"""

from __future__ import annotations

import contextlib
import os
import secrets

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .errors import TaylorIKError

from .result import Result
from .robot import Robot

__all__ = ["motion", "error", "figure", "joints", "animate"]

DESIRED = dict(color="tab:red", lw=1.6, ls="--", label="desired path")
ACTUAL = dict(color="tab:blue", lw=1.0, label="actual path")


def _instants(result: Result, count: int) -> np.ndarray:
    return np.unique(np.linspace(0, len(result.t) - 1, count).round().astype(int))


def _draw_motion(ax, result: Result, robot: Robot, count: int, host=None) -> None:
    """The stick figures and tip paths on ``ax``.

    The legend goes on ``host`` (a figure or subfigure), above the axes, so that
    it covers nothing.
    """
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
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # at most 4 ticks: no overlapping labels
            axis.set_major_locator(MaxNLocator(4))
        ax.set_xlabel(f"{names[0]} (m)", labelpad=10)  # clear of the tick labels
        ax.set_ylabel(f"{names[1]} (m)", labelpad=12)
        ax.set_zlabel("z (m)", labelpad=8)
        lo = np.minimum(ax.get_xlim3d()[0], 0), ax.get_ylim3d()[0], ax.get_zlim3d()[0]
        hi = ax.get_xlim3d()[1], ax.get_ylim3d()[1], ax.get_zlim3d()[1]
        # zoom < 1 leaves room inside the axes for the z label, which 3D axes draw outside
        # the area the layout engine knows about
        ax.set_box_aspect(np.subtract(hi, lo), zoom=0.88)
    else:
        ax.set_aspect("equal", adjustable="datalim")
    (host or ax.figure).legend(
        handles=ax.get_lines()[-2:], loc="outside lower center", ncol=2, fontsize="small", frameon=False
    )


def _draw_error(ax_components, ax_norm, result: Result) -> None:
    for i, name in enumerate(result.axis_names):
        ax_components.plot(result.t, result.error[:, i], lw=1.0, label=f"$e_{name}$")
    ax_components.set_ylabel("error (m)")
    ax_components.legend(loc="best", fontsize="small", ncol=3)
    ax_components.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    norm = np.where(result.error_norm > 0, result.error_norm, np.nan)
    ax_norm.semilogy(result.t, norm, color="k", lw=1.0, label=r"$\|e\|_2$")
    ax_norm.axhline(result.max_error, color="tab:red", lw=0.8, ls=":", label=f"max {result.max_error:.3e} m")
    ax_norm.set_xlabel("t (s)")
    ax_norm.set_ylabel(r"$\|e\|_2$ (m)")
    ax_norm.legend(loc="best", fontsize="small")
    for ax in (ax_components, ax_norm):
        ax.grid(True, alpha=0.3)


def motion(result: Result, robot: Robot, count: int = 16) -> Figure:
    """(a) The arm as a stick figure at regular instants, with the desired and actual tip paths.

    Parameters
    ----------
    result : Result
        The run.
    robot : Robot
        The arm it was planned for.
    count : int
        Stick figures drawn.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.add_subplot(projection="3d" if len(result.axes) == 3 else None)
    _draw_motion(ax, result, robot, count, fig)
    return fig


def error(result: Result) -> Figure:
    """(b) The tip error over time: its components (m), and its norm on a log scale.

    Parameters
    ----------
    result : Result
        The run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(6, 5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    _draw_error(top, bottom, result)
    return fig


def figure(result: Result, robot: Robot, title: str = "", count: int = 16) -> Figure:
    """Both panels side by side, as the paper shows each simulation.

    Parameters
    ----------
    result : Result
        The run.
    robot : Robot
        The arm it was planned for.
    title : str
        The figure's title.
    count : int
        Stick figures drawn (at most 10 for a 3-D task).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(12, 5), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1, 1])
    ax = left.add_subplot(projection="3d" if len(result.axes) == 3 else None)
    _draw_motion(ax, result, robot, count if len(result.axes) < 3 else min(count, 10), left)
    left.suptitle("(a) arm motion", fontsize="medium")
    top, bottom = right.subplots(2, 1, sharex=True)
    _draw_error(top, bottom, result)
    right.suptitle("(b) end-effector error", fontsize="medium")
    if title:
        fig.suptitle(title)
    return fig


def joints(result: Result) -> Figure:
    """Joint space: each joint's q (left) and q̇ (right) against time.

    With the URDF's position and speed limits dashed (the view always takes them
    in, so the margin shows; it is also written in each panel).

    Parameters
    ----------
    result : Result
        The run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    dof = result.q.shape[1]
    fig = Figure(figsize=(10, 1.5 * dof + 1.0), layout="constrained")
    axes = fig.subplots(dof, 2, sharex=True, squeeze=False)
    names, units = result._names(), result._units()
    speed = result.qdot
    for j in range(dof):
        left, right = axes[j]
        left.plot(result.t, result.q[:, j], color="tab:blue", lw=1.0)
        left.set_ylabel(f"{names[j]}\n({units[j]})", fontsize="small")
        limits = [] if result.lower is None else [result.lower[j], result.upper[j]]
        finite = [v for v in limits if np.isfinite(v)]
        for v in finite:
            left.axhline(v, color="tab:red", ls="--", lw=0.8)
        if finite:
            with np.errstate(invalid="ignore"):
                margin = np.nanmin(
                    np.minimum(result.q[:, j] - result.lower[j], result.upper[j] - result.q[:, j])
                )
            left.text(
                0.99,
                0.05,
                f"closest to a limit: {margin:.3g}",
                transform=left.transAxes,
                ha="right",
                va="bottom",
                fontsize="x-small",
            )
        if speed is not None:
            right.plot(result.t, speed[:, j], color="tab:green", lw=1.0)
            vmax = np.inf if result.max_velocity is None else result.max_velocity[j]
            peak = np.nanmax(np.abs(speed[:, j])) if len(result.t) else 0.0
            if np.isfinite(vmax):
                for v in (-vmax, vmax):
                    right.axhline(v, color="tab:red", ls="--", lw=0.8)
                right.text(
                    0.99,
                    0.05,
                    f"peak {peak:.3g} of {vmax:.3g} {units[j]}/s",
                    transform=right.transAxes,
                    ha="right",
                    va="bottom",
                    fontsize="x-small",
                )
            right.set_ylabel(f"({units[j]}/s)", fontsize="small")
        else:
            right.text(
                0.5,
                0.5,
                "no joint velocities in this result",
                ha="center",
                va="center",
                transform=right.transAxes,
                fontsize="small",
            )
        for ax in (left, right):
            ax.grid(True, alpha=0.3)
            ax.yaxis.set_major_locator(MaxNLocator(4))
            ax.tick_params(labelsize="small")
    axes[0, 0].set_title("joint positions q")
    axes[0, 1].set_title("joint velocities q̇")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].plot([], [], color="tab:red", ls="--", lw=0.8, label="URDF limit")
    fig.legend(loc="outside lower center", fontsize="small", frameon=False)
    return fig


def animate(result: Result, robot: Robot, path: str | os.PathLike, frames: int = 60, fps: int = 15) -> None:
    """Write the arm's motion as an animated GIF (matplotlib's PillowWriter; needs Pillow).

    The stick figure at ``frames`` regular instants with the tip path so far. The
    file appears whole or not at all.

    Parameters
    ----------
    result : Result
        The run.
    robot : Robot
        The arm it was planned for.
    path : str or os.PathLike
        The GIF file to write.
    frames : int
        Instants shown.
    fps : int
        Frames per second of the GIF.
    """
    try:
        import PIL  # noqa: F401
    except ImportError:
        raise TaylorIKError("an animation needs Pillow, which is not installed: pip install pillow") from None
    from matplotlib.animation import FuncAnimation, PillowWriter

    ax_ids = list(result.axes)
    three_d = len(ax_ids) == 3
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.add_subplot(projection="3d" if three_d else None)
    ks = _instants(result, max(int(frames), 2))
    every = [robot.link_positions(q) for q in result.q[ks]]
    cols = ax_ids if len(ax_ids) > 1 else [0, 1]  # the plotted base coordinates
    desired = np.full((len(result.t), 3), np.nan)  # in base coordinates, NaN off the task
    actual = desired.copy()
    desired[:, ax_ids], actual[:, ax_ids] = result.desired, result.actual
    stack = np.concatenate(every + [desired])[:, cols]
    if len(ax_ids) > 1:
        ax.plot(*[desired[:, c] for c in cols], **DESIRED)
    (arm,) = ax.plot(*([[]] * len(cols)), color="0.3", lw=1.6, marker="o", ms=3)
    (tip,) = ax.plot(*([[]] * len(cols)), **ACTUAL)
    lo, hi = np.nanmin(stack, axis=0), np.nanmax(stack, axis=0)
    pad = 0.05 * max(float(np.max(hi - lo)), 1e-3)
    # every axis spans at least 40% of the widest, about its middle: equal scales, and room
    # for the tick labels of a thin one
    half = np.maximum(hi - lo, 0.4 * np.max(hi - lo)) / 2 + pad
    mid = (hi + lo) / 2
    lo, hi = mid - half, mid + half
    for setter, a, b in zip((ax.set_xlim, ax.set_ylim, getattr(ax, "set_zlim", None)), lo, hi):
        setter(a, b)
    pad = 0.0
    names = "xyz"
    ax.set_xlabel(f"{names[cols[0]]} (m)")
    ax.set_ylabel(f"{names[cols[1]]} (m)")
    if three_d:
        ax.set_xlabel(f"{names[cols[0]]} (m)", labelpad=10)
        ax.set_ylabel(f"{names[cols[1]]} (m)", labelpad=12)
        ax.set_zlabel("z (m)", labelpad=8)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.set_box_aspect(hi - lo, zoom=0.85)
    else:
        ax.set_aspect("equal", adjustable="box")
    label = ax.set_title("")

    def draw(i):
        pts = every[i][:, cols]
        k = ks[i]
        if three_d:
            arm.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
            tip.set_data_3d(*[actual[: k + 1, c] for c in cols])
        else:
            arm.set_data(pts[:, 0], pts[:, 1])
            if len(ax_ids) > 1:
                tip.set_data(actual[: k + 1, cols[0]], actual[: k + 1, cols[1]])
        label.set_text(f"t = {result.t[k]:.2f} s")
        return arm, tip, label

    anim = FuncAnimation(fig, draw, frames=len(ks), blit=False)
    target = os.path.realpath(os.fsdecode(os.fspath(path)))
    folder, name = os.path.split(target)
    tmp = os.path.join(folder, f".{name}.{secrets.token_hex(4)}.gif")  # PillowWriter wants ".gif"
    try:
        anim.save(tmp, writer=PillowWriter(fps=fps), dpi=80)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
