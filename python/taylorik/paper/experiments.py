"""The paper's set-ups (the defaults of docs/experiments.md) as ready arguments for :func:`taylorik.plan`.

Each function returns a :class:`Setup`; change one thing with ``setup.replace(sigma=...)``
and run it with ``setup.run()``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import paths
from ..planner import plan
from ..result import Result
from ..robot import Robot, load_robot

__all__ = [
    "Setup",
    "five_link",
    "puma560",
    "ur5",
    "figures",
    "PAPER_FIGURE_ERRORS",
    "PAPER_TABLE1",
    "TABLE1_SIGMAS",
    "TABLE1_HS",
]


@dataclass(frozen=True)
class Setup:
    """One experiment: the arguments of :func:`taylorik.plan`.

    Attributes
    ----------
    name : str
        The set-up's name.
    robot : Robot
        The arm.
    path : taylorik.paths.Path
        Desired tip path (m).
    q0 : numpy.ndarray, shape (dof,)
        Initial joints (rad).
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.
    startup : str
        The start-up: "euler" (Eq. 9), as the paper starts its formulas; plan()'s
        default rk4 start-up changes its Table 1 by up to 0.6 % at σ = 0.1 s (1e-10
        relative at σ = 0.01 s).
    """

    name: str
    robot: Robot
    path: paths.Path
    q0: np.ndarray
    sigma: float
    h: float
    scheme: str = "taylor"
    #: The paper starts its formulas by Eq. 9; plan()'s default rk4 start-up
    #: changes its Table 1 by up to 0.6 % at σ = 0.1 s (1e-10 relative at σ = 0.01 s).
    startup: str = "euler"

    def replace(self, **changes) -> "Setup":
        """A copy with some fields changed, e.g. ``setup.replace(sigma=0.001)``.

        Parameters
        ----------
        **changes
            New values of fields.

        Returns
        -------
        Setup
        """
        return dataclasses.replace(self, **changes)

    def run(self, **options) -> Result:
        """:func:`taylorik.plan` on this set-up.

        Parameters
        ----------
        **options
            Further keyword arguments of plan() (axes, duration, damping, …).

        Returns
        -------
        Result
        """
        options = {"startup": self.startup, **options}
        return plan(self.robot, self.path, self.q0, sigma=self.sigma, h=self.h, scheme=self.scheme, **options)


def five_link(scheme: str = "taylor", sigma: float = 0.01, h: float = 0.15) -> Setup:
    """Planar five-link arm (links 1 m), q0 = π/18·(1,…,1), tricuspid a = 0.5 m, T = 10 s.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.

    Returns
    -------
    Setup
    """
    return Setup(
        "planar five-link arm",
        load_robot("planar5"),
        paths.tricuspid(a=0.5),
        np.full(5, np.pi / 18),
        sigma,
        h,
        scheme,
    )


def puma560(sigma: float = 0.01, h: float = 0.2, scheme: str = "taylor") -> Setup:
    """PUMA560 (standard DH), q0 = 0, astroid a = 0.15 m, T = 10 s, task x, y, z.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.

    Returns
    -------
    Setup
    """
    return Setup("PUMA560", load_robot("puma560"), paths.astroid(a=0.15), np.zeros(6), sigma, h, scheme)


#: UR5 start: turned to +x, elbow up, wrist down; the path then runs towards the base,
#: inside the reach and away from singular configurations.
UR5_Q0 = np.array([np.pi, -np.pi / 3, np.pi / 2, -2 * np.pi / 3, -np.pi / 2, 0.0])
#: Panda: Franka's "ready" pose, flange pointing down at (0.307, 0, 0.590) m.
PANDA_Q0 = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
#: iiwa14: shoulder forward 45°, elbow bent 60°, wrist 45° (q = 0, straight up, is singular).
IIWA14_Q0 = np.array([0.0, np.pi / 4, 0.0, -np.pi / 3, 0.0, np.pi / 4, 0.0])


def ur5(sigma: float = 0.01, h: float = 0.2, scheme: str = "taylor") -> Setup:
    """UR5 (published DH), q0 = UR5_Q0, tricuspid a = 0.1 m in the base x-y plane, task x, y, z.

    The paper names the UR5 but gives no set-up; this one is taylorik's choice.

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.

    Returns
    -------
    Setup
    """
    return Setup("UR5", load_robot("ur5"), paths.tricuspid(a=0.1), UR5_Q0.copy(), sigma, h, scheme)


def panda(sigma: float = 0.01, h: float = 0.2, scheme: str = "taylor") -> Setup:
    """Panda from PANDA_Q0, astroid a = 0.1 m in the base x-y plane, task x, y, z (beyond the paper).

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.

    Returns
    -------
    Setup
    """
    return Setup("Panda", load_robot("panda"), paths.astroid(a=0.1), PANDA_Q0.copy(), sigma, h, scheme)


def iiwa14(sigma: float = 0.01, h: float = 0.2, scheme: str = "taylor") -> Setup:
    """iiwa14 from IIWA14_Q0, astroid a = 0.1 m in the base x-y plane, task x, y, z (beyond the paper).

    Parameters
    ----------
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    scheme : str
        The formula.

    Returns
    -------
    Setup
    """
    return Setup("iiwa14", load_robot("iiwa14"), paths.astroid(a=0.1), IIWA14_Q0.copy(), sigma, h, scheme)


#: The arms of the formula-family study.
FAMILY_ARMS = {"planar5": five_link, "puma560": puma560, "ur5": ur5, "panda": panda, "iiwa14": iiwa14}


def figures() -> dict[str, Setup]:
    """The paper's Fig. 1-5 set-ups.

    Returns
    -------
    dict of str to Setup
        "fig1" … "fig5".
    """
    return {
        "fig1": five_link("euler", 0.01, 0.15),
        "fig2": five_link("taylor", 0.01, 0.15),
        "fig3": five_link("taylor", 0.001, 0.15),
        "fig4": puma560(0.01, 0.2),
        "fig5": puma560(0.001, 0.2),
    }


#: Maximum errors the paper reports for its figures (m); for Fig. 3 it says only "order 1e-11".
PAPER_FIGURE_ERRORS = {
    "fig1": 8.32672e-4,
    "fig2": 4.85427e-7,
    "fig3": None,
    "fig4": 1.57055e-7,
    "fig5": 2.40417e-11,
}

TABLE1_SIGMAS = (0.1, 0.01, 0.001)
TABLE1_HS = (0.1, 0.2, 0.3)
#: Paper Table 1: PUMA560 maximum error (m) by (sigma, h).
PAPER_TABLE1 = {
    (0.1, 0.1): 3.8937e-4,
    (0.01, 0.1): 2.0870e-7,
    (0.001, 0.1): 4.6988e-11,
    (0.1, 0.2): 3.5628e-4,
    (0.01, 0.2): 1.5706e-7,
    (0.001, 0.2): 2.4042e-11,
    (0.1, 0.3): 3.2502e-4,
    (0.01, 0.3): 1.2686e-7,
    (0.001, 0.3): 1.6100e-11,
}
