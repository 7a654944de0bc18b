"""Result of a planning run: arrays over the time grid t_k = kσ."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Result"]

AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class Result:
    """One planned run. Row k of every array is time t_k = kσ.

    - ``t`` (N+1,) s; ``q`` (N+1, dof) rad or m;
    - ``desired``, ``velocity``, ``actual``, ``error`` (N+1, m) in m, m/s, m, m,
      on the task ``axes``; ``error = actual − desired``;
    - ``error_norm`` (N+1,) m and ``max_error`` (its maximum) m;
    - ``min_singular_value`` (m/rad) of the task Jacobian met, at ``min_singular_time`` (s).
    """

    t: np.ndarray
    q: np.ndarray
    desired: np.ndarray
    velocity: np.ndarray
    actual: np.ndarray
    error: np.ndarray
    axes: tuple[int, ...]
    scheme: str
    sigma: float
    h: float
    joint_names: tuple[str, ...] = ()
    min_singular_value: float = float("inf")
    min_singular_time: float = 0.0
    error_norm: np.ndarray = field(init=False, repr=False)
    max_error: float = field(init=False)

    def __post_init__(self):
        norm = np.linalg.norm(self.error, axis=1)
        object.__setattr__(self, "error_norm", norm)
        object.__setattr__(self, "max_error", float(norm.max()) if norm.size else float("nan"))

    @property
    def axis_names(self) -> str:
        """The task axes as letters, e.g. ``"xy"``."""
        return "".join(AXIS_NAMES[a] for a in self.axes)

    def __repr__(self) -> str:
        return (f"Result(scheme={self.scheme!r}, sigma={self.sigma:g}, h={self.h:g}, "
                f"steps={len(self.t) - 1}, axes={self.axis_names!r}, max_error={self.max_error:.4e} m)")
