"""The paper's Eq. 3 null-space objectives: q̇ = J⁺(ṗ − μ(f(q) − p)) + (I − J⁺J) u.

Pass a list to ``plan(..., objectives=[...])`` or ``Stepper(..., objectives=[...])``;
their velocities u add up. All but :class:`Custom` run in C++ with no Python
in the loop. Units: joints in rad (or m), gains in 1/s, lengths in m.
"""

from __future__ import annotations

import numpy as np

from . import _core
from .errors import InvalidInputError

__all__ = ["RepetitiveMotion", "JointLimits", "Obstacles", "Manipulability", "Custom", "Objective"]

Objective = _core.Objective


class RepetitiveMotion(_core.RepetitiveMotion):
    """u = −κ (q − q_home): a closed path brings the joints back home.

    Parameters
    ----------
    q_home : array_like, shape (dof,), optional
        Home joints (rad or m); default the run's q0.
    gain : float
        κ ≥ 0 (1/s).
    """

    def __init__(self, q_home=None, gain: float = 5.0):
        home = None if q_home is None else np.asarray(q_home, dtype=np.float64)
        if home is not None and home.ndim != 1:
            hint = " (the gain is the second argument: RepetitiveMotion(gain=5.0))" if home.ndim == 0 else ""
            raise InvalidInputError(f"q_home must be a vector of joint values, not shape {home.shape}{hint}")
        super().__init__(float(gain), home)


class JointLimits(_core.JointLimits):
    """Keep every joint inside its URDF limits.

    A smooth push back within ``margin`` of a limit and, with ``hard=True``,
    saturation in the null space (SNS), so that a limit is never crossed while the
    task can be held. Joints without limits (continuous) are ignored.

    Parameters
    ----------
    margin : float
        Distance from a limit at which the push starts (rad or m).
    gain : float
        Strength of the push (1/s).
    hard : bool
        Saturate in the null space (SNS) so that no limit is crossed.
    infeasible : {"stop", "relax"}
        When a limit and the task cannot both hold: "stop" ends the run with
        JointLimitError naming the joint and the time; "relax" keeps the limits
        and gives up task accuracy for those steps.
    """

    def __init__(self, margin: float = 0.2, gain: float = 20.0, hard: bool = True, infeasible: str = "stop"):
        if infeasible not in ("stop", "relax"):
            raise InvalidInputError(f"infeasible = {infeasible!r}: accepted are 'stop' and 'relax'")
        super().__init__(float(margin), float(gain), bool(hard), _core.Infeasible.__members__[infeasible])


class Obstacles(_core.Obstacles):
    """Keep the arm at least ``margin`` away from spheres.

    The links are the segments between consecutive joint origins, base to tip.
    Within ``influence`` beyond the margin a repulsion acts at each segment's
    closest point through its Jacobian, rising smoothly from 0 and growing without
    bound (a barrier) as the clearance nears the margin. ``res.min_clearance``
    reports the smallest clearance met.

    Parameters
    ----------
    spheres : sequence of (center, radius)
        Each a centre, shape (3,), in the base frame (m) and a radius (m).
    margin : float
        Smallest clearance to keep (m).
    gain : float
        Scale of the repulsion (m/s).
    link_radius : float
        Radius of the link segments (m).
    influence : float
        Distance beyond the margin within which the repulsion acts (m).
    """

    def __init__(
        self,
        spheres,
        margin: float = 0.05,
        gain: float = 1.0,
        link_radius: float = 0.0,
        influence: float = 0.2,
    ):
        parsed = []
        for i, item in enumerate(spheres):
            try:
                center, radius = item
                c = np.asarray(center, dtype=np.float64)
                r = float(radius)
            except (TypeError, ValueError):
                raise InvalidInputError(f"spheres[{i}] must be (center, radius), not {item!r}") from None
            if c.shape != (3,):
                raise InvalidInputError(f"spheres[{i}] has a centre of shape {c.shape}; expected (3,)")
            parsed.append((c, r))
        super().__init__(parsed, float(margin), float(gain), float(link_radius), float(influence))


class Manipulability(_core.Manipulability):
    """Ascend the manipulability √det(J Jᵀ).

    Of the tip's position rows (and angular rows with ``orientation=True``), by
    central differences: 2·dof kinematics evaluations per step.

    Parameters
    ----------
    gain : float
        ≥ 0 (1/s per unit of manipulability).
    orientation : bool
        Include the angular rows of J.
    """

    def __init__(self, gain: float = 1.0, orientation: bool = False):
        super().__init__(float(gain), bool(orientation))


class Custom:
    """An objective from Python, ``fn(q, t) -> u``, for prototyping.

    It holds the GIL at every step (the loop calls back into Python: a few µs a
    step, see ``taylorik bench``). A wrong shape or a non-finite u stops the run
    with DivergenceError naming the objective (the partial result is kept).

    Parameters
    ----------
    fn : callable
        ``fn(q, t)`` with q (dof,) joints (rad or m) and t the time (s); returns u,
        shape (dof,), in rad/s or m/s.
    name : str, optional
        Name in messages and ``res.objectives``; default ``Custom(<fn's name>)``.
    """

    def __init__(self, fn, name: str | None = None):
        if not callable(fn):
            raise InvalidInputError(f"Custom needs a callable fn(q, t) -> u, not {fn!r}")
        self.fn = fn
        self.name = name or f"Custom({getattr(fn, '__name__', 'fn')})"

    def _bind(self, dof: int, problems: list | None = None) -> _core.CustomObjective:
        """The core objective for one run; what fn does wrong goes into that run's own record.

        The record, {"name", "problem"}, is appended to ``problems``: runs in threads may
        share this Custom, and each must report its own failure, so nothing is kept on it.
        """
        record = {"name": self.name, "problem": ""}
        if problems is not None:
            problems.append(record)

        def fail(why: str) -> np.ndarray:
            record["problem"] = why
            return np.full(dof, np.nan)

        def checked(q, t):
            try:
                u = np.asarray(self.fn(q, t), dtype=np.float64)
            except Exception as exc:  # the run stops with a DivergenceError that says why
                return fail(f"it raised {type(exc).__name__}: {exc}")
            if u.shape != (dof,):
                return fail(f"it returned shape {u.shape}, expected ({dof},)")
            if not np.all(np.isfinite(u)):
                record["problem"] = "it returned a non-finite value"
            return u

        return _core.CustomObjective(self.name, checked, dof)

    def __repr__(self) -> str:
        return self.name
