"""The paper's Eq. 3 shown: null-space objectives on closed paths, joint limits and an obstacle.

The set-ups of ``taylorik reproduce``'s Eq. 3 part.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .. import objectives, paths
from . import experiments
from ..planner import plan
from ..result import Result
from ..robot import Robot, load_robot

__all__ = ["drift_runs", "tightened_panda", "joint_limit_runs", "obstacle_runs", "plot"]


#: The tool put on the PUMA560 for the drift runs (m, along the last joint's axis): the
#: bundled arm's tip is its wrist centre, which the wrist joints do not move.
PUMA_TOOL = (0.0, 0.0, 0.1)


def drift_runs() -> dict[str, tuple[Result, Result]]:
    """(u = 0, RepetitiveMotion(gain=5)) on the paper's closed paths.

    The planar five-link tricuspid (σ = 0.01 s, h = 0.15), the PUMA560 astroid
    (h = 0.2), bare and with a 0.1 m tool (:data:`PUMA_TOOL`), and a 0.1 m circle on
    the Panda (σ = 0.01 s, h = 0.2, rk4 start-up). The bare PUMA560 has no drift to
    remove: its tip is the wrist centre, so the three wrist joints are the position
    task's whole null space and J⁺ never moves them; with the tool they take part,
    and the u = 0 run drifts.

    Returns
    -------
    dict of str to (Result, Result)
        "planar5", "puma560", "puma560 + 0.1 m tool", "panda": the run without and
        with the objective.
    """
    out = {}
    puma = experiments.puma560(sigma=0.01, h=0.2)
    for key, setup in (
        ("planar5", experiments.five_link(sigma=0.01, h=0.15)),
        ("puma560", puma),
        ("puma560 + 0.1 m tool", puma.replace(robot=puma.robot.with_tool(PUMA_TOOL))),
    ):
        out[key] = (setup.run(), setup.run(objectives=[objectives.RepetitiveMotion(gain=5.0)]))
    panda = load_robot("panda")
    run = dict(sigma=0.01, h=0.2, startup="rk4")
    circle = paths.circle(0.1)
    out["panda"] = (
        plan(panda, circle, experiments.PANDA_Q0, **run),
        plan(panda, circle, experiments.PANDA_Q0, objectives=[objectives.RepetitiveMotion(gain=5.0)], **run),
    )
    return out


def tightened_panda(joint: str = "panda_joint2", lower: float | None = None) -> Robot:
    """The bundled Panda with one joint's lower limit raised.

    Parameters
    ----------
    joint : str
        The joint's name.
    lower : float, optional
        Its new lower limit (rad); by default half way between q0 and where the
        u = 0 circle run takes it.

    Returns
    -------
    Robot
    """
    panda = load_robot("panda")
    j = panda.joint_names.index(joint)
    if lower is None:
        free = plan(panda, paths.circle(0.1), experiments.PANDA_Q0, sigma=0.01, h=0.2, startup="rk4")
        lower = float(experiments.PANDA_Q0[j] - 0.5 * (experiments.PANDA_Q0[j] - free.q[:, j].min()))
    xml = open(panda.source, encoding="utf-8").read()
    block = re.search(rf'<joint name="{joint}".*?</joint>', xml, re.S).group(0)
    return Robot.from_urdf_string(
        xml.replace(block, re.sub(r'lower="[^"]*"', f'lower="{lower!r}"', block)), panda.base, panda.tip
    )


@dataclass
class LimitRuns:
    """The joint-limit runs of :func:`joint_limit_runs`.

    Attributes
    ----------
    robot : Robot
        The Panda with the tightened limit.
    joint : int
        The index of the limited joint.
    free, limited : Result
        The runs with u = 0 and with JointLimits().
    """

    robot: Robot
    joint: int
    free: Result
    limited: Result


def joint_limit_runs(sigma: float = 0.01) -> LimitRuns:
    """The Panda circle with panda_joint2's range cut: u = 0 crosses the limit, JointLimits() keeps it.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).

    Returns
    -------
    LimitRuns
    """
    robot = tightened_panda()
    run = dict(sigma=sigma, h=0.2, startup="rk4")
    free = plan(robot, paths.circle(0.1), experiments.PANDA_Q0, **run)
    limited = plan(
        robot, paths.circle(0.1), experiments.PANDA_Q0, objectives=[objectives.JointLimits()], **run
    )
    return LimitRuns(robot, robot.joint_names.index("panda_joint2"), free, limited)


@dataclass
class ObstacleRuns:
    """The obstacle runs of :func:`obstacle_runs`.

    Attributes
    ----------
    robot : Robot
        The Panda.
    sphere : (numpy.ndarray, float)
        The sphere's centre (3,) and radius (m).
    free, avoided : Result
        The runs with u = 0 and with Obstacles().
    free_clearance, avoided_clearance : numpy.ndarray
        The arm's clearance to the sphere at each sample (m).
    """

    robot: Robot
    sphere: tuple[np.ndarray, float]
    free: Result
    avoided: Result
    free_clearance: np.ndarray
    avoided_clearance: np.ndarray


def obstacle_runs(sigma: float = 0.01, margin: float = 0.02, gain: float = 0.05) -> ObstacleRuns:
    """A sphere in the elbow's way on the Panda circle, hit with u = 0 and cleared with Obstacles().

    The sphere is where the u = 0 run puts its elbow at mid-run (the point of the
    arm that moved farthest from its start).

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    margin : float
        Obstacles' margin (m).
    gain : float
        Obstacles' gain (m/s).

    Returns
    -------
    ObstacleRuns
    """
    panda = load_robot("panda")
    run = dict(sigma=sigma, h=0.2, startup="rk4")
    free = plan(panda, paths.circle(0.1), experiments.PANDA_Q0, **run)
    start = panda.link_positions(experiments.PANDA_Q0)
    moved = [
        np.linalg.norm(panda.link_positions(q) - start, axis=1) for q in free.q[:: max(1, len(free.q) // 50)]
    ]
    k, i = np.unravel_index(np.argmax(moved), np.shape(moved))
    center = panda.link_positions(free.q[k * max(1, len(free.q) // 50)])[i]
    radius = 0.4 * float(np.max(moved))
    obstacle = objectives.Obstacles([(center, radius)], margin=margin, gain=gain)
    avoided = plan(panda, paths.circle(0.1), experiments.PANDA_Q0, objectives=[obstacle], **run)
    return ObstacleRuns(
        panda,
        (center, radius),
        free,
        avoided,
        obstacle.clearances(panda, free.q),
        obstacle.clearances(panda, avoided.q),
    )


def plot(drift, limits, obstacle):
    """The Eq. 3 runs in a figure of three panels.

    Joint drift ‖q_k − q_0‖ with and without RepetitiveMotion, the limited joint
    against its limit, and the clearance to the sphere with and without Obstacles.

    Parameters
    ----------
    drift : dict
        From :func:`drift_runs`.
    limits : LimitRuns
        From :func:`joint_limit_runs`.
    obstacle : ObstacleRuns
        From :func:`obstacle_runs`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 4), layout="constrained")
    a, b, c = fig.subplots(1, 3)
    for (key, (free, rep)), color in zip(drift.items(), ("tab:blue", "tab:orange", "tab:red", "tab:green")):
        a.semilogy(
            free.t,
            np.linalg.norm(free.q - free.q[0], axis=1) + 1e-16,
            color=color,
            lw=1,
            label=f"{key}, u = 0",
        )
        a.semilogy(
            rep.t,
            np.linalg.norm(rep.q - rep.q[0], axis=1) + 1e-16,
            color=color,
            lw=1,
            ls="--",
            label=f"{key}, RepetitiveMotion",
        )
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
