"""Result of a planning run: arrays over the time grid t_k = kσ."""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["Result"]

AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class Result:
    """One planned run. Row k of every array is time t_k = kσ.

    - ``t`` (N+1,) s; ``q`` (N+1, dof) rad or m;
    - ``desired``, ``velocity``, ``actual``, ``error`` (N+1, m) in m, m/s, m, m,
      on the task ``axes``; ``error = actual − desired``;
    - ``error_norm`` (N+1,) m and ``max_error`` (its maximum) m: the position rows;
    - ``task`` the task's name; its last ``orientation_rows`` error columns are
      orientation (rad: a PoseTask's rotation vector, or for a free-axis task the
      sines of the tool axis's tilt), and ``max_orientation_error`` (rad) their
      largest angle (None for position tasks);
    - ``min_singular_value`` (m/rad) of the task Jacobian met, at ``min_singular_time`` (s);
    - ``lower``, ``upper`` (dof,): the robot's joint limits, for :attr:`limit_violations`.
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
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    task: str = ""
    orientation_rows: int = 0
    error_norm: np.ndarray = field(init=False, repr=False)
    max_error: float = field(init=False)
    max_orientation_error: float | None = field(init=False)

    def __post_init__(self):
        p = self.error.shape[1] - self.orientation_rows
        with np.errstate(over="ignore"):  # a diverged partial result may hold huge values
            norm = np.linalg.norm(self.error[:, :p], axis=1)
        object.__setattr__(self, "error_norm", norm)
        object.__setattr__(self, "max_error", float(norm.max()) if norm.size else float("nan"))
        worst = None
        if self.orientation_rows and len(self.t):
            with np.errstate(over="ignore", invalid="ignore"):
                angle = np.linalg.norm(self.error[:, p:], axis=1)
            if self.orientation_rows == 2:  # the sine of the tool axis's tilt
                angle = np.arcsin(np.minimum(angle, 1.0))
            worst = float(angle.max())
        object.__setattr__(self, "max_orientation_error", worst)

    @property
    def limit_violations(self) -> dict[str, tuple[float, float, float]]:
        """Joints whose trajectory leaves the URDF limits: name -> (first time (s),
        last time (s), largest excess (rad or m)). Empty when all stay inside."""
        if self.lower is None or self.upper is None:
            return {}
        excess = np.maximum(self.lower - self.q, self.q - self.upper)
        out = {}
        names = self.joint_names or tuple(f"joint{i + 1}" for i in range(self.q.shape[1]))
        for j, name in enumerate(names):
            bad = np.flatnonzero(excess[:, j] > 0)
            if bad.size:
                out[name] = (float(self.t[bad[0]]), float(self.t[bad[-1]]), float(excess[bad, j].max()))
        return out

    @property
    def axis_names(self) -> str:
        """The task axes as letters, e.g. ``"xy"``."""
        return "".join(AXIS_NAMES[a] for a in self.axes)

    def save(self, path: str | os.PathLike) -> None:
        """Write every array and setting to a ``.npz`` file (see :meth:`load`)."""
        data = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        data["axes"] = np.asarray(self.axes, dtype=np.int64)
        data["joint_names"] = np.asarray(self.joint_names, dtype=str)
        for name in ("lower", "upper"):
            if data[name] is None:
                del data[name]
        with open(path, "wb") as fh:  # a file object keeps numpy from appending ".npz"
            np.savez_compressed(fh, **data)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Result":
        """Read a Result written by :meth:`save`."""
        from .errors import InvalidInputError

        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
            return cls._from_arrays(d)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise InvalidInputError(f"{os.fspath(path)!r} is not a readable taylorik result (.npz "
                                    f"from Result.save): {exc}") from None

    @classmethod
    def _from_arrays(cls, d: dict) -> "Result":
        return cls(
            t=d["t"], q=d["q"], desired=d["desired"], velocity=d["velocity"], actual=d["actual"],
            error=d["error"], axes=tuple(int(a) for a in d["axes"]), scheme=str(d["scheme"]),
            sigma=float(d["sigma"]), h=float(d["h"]),
            joint_names=tuple(str(n) for n in d["joint_names"]),
            min_singular_value=float(d["min_singular_value"]),
            min_singular_time=float(d["min_singular_time"]),
            lower=d.get("lower"), upper=d.get("upper"), task=str(d.get("task", "")),
            orientation_rows=int(d.get("orientation_rows", 0)))

    def csv_header(self) -> list[str]:
        """Column names of :meth:`to_csv`."""
        names = self.joint_names or tuple(f"joint{i + 1}" for i in range(self.q.shape[1]))
        ax = self.axis_names
        return (["t"] + [f"q_{n}" for n in names] + [f"desired_{a}" for a in ax]
                + [f"actual_{a}" for a in ax] + [f"error_{a}" for a in ax] + ["error_norm"])

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write t (s), q (rad or m), desired, actual, error (m) and the error norm (m), a row per step."""
        table = np.column_stack([self.t, self.q, self.desired, self.actual, self.error, self.error_norm])
        np.savetxt(path, table, delimiter=",", header=",".join(self.csv_header()), comments="",
                   fmt="%.17g")

    def __repr__(self) -> str:
        return (f"Result(scheme={self.scheme!r}, sigma={self.sigma:g}, h={self.h:g}, "
                f"steps={len(self.t) - 1}, axes={self.axis_names!r}, max_error={self.max_error:.4e} m)")
