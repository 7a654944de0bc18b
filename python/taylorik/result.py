"""Result of a planning run: arrays over the time grid t_k = kσ."""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
import zipfile
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["Result", "atomic_write"]

AXIS_NAMES = "xyz"


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb", **open_args):
    """Open a temporary file beside ``path`` for writing; when the block ends
    without error, move it over ``path`` in one step (``os.replace``).

    A write that fails (full disk, file-size limit, Ctrl-C) leaves the previous
    file as it was and removes the temporary one. ``mode`` and ``open_args`` as
    for :func:`open` (e.g. ``"w", newline=""``). An OSError names ``path``."""
    target = os.path.realpath(os.fsdecode(os.fspath(path)))  # through a symlink, as open() writes
    folder, name = os.path.split(target)
    tmp = os.path.join(folder, f".{name}.{secrets.token_hex(4)}.tmp")
    try:
        # 0o666 and O_EXCL as open() does: the umask applies, and no other file is reused
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, mode, **open_args) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())  # the data is on disk before the name points at it
        with contextlib.suppress(FileNotFoundError):  # overwriting keeps the old file's mode
            os.chmod(tmp, stat.S_IMODE(os.stat(target).st_mode))
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename in (None, tmp):  # EFBIG from a write has none
            exc.filename = os.fsdecode(os.fspath(path))
        raise


@dataclass(frozen=True)
class Result:
    """One planned run. Row k of every array is time t_k = kσ.

    - ``t`` (N+1,) s; ``q`` (N+1, dof) rad or m;
    - ``desired``, ``velocity``, ``actual``, ``error`` (N+1, m) in m, m/s, m, m,
      on the task ``axes``; ``error = actual − desired``;
    - ``error_norm`` (N+1,) m and ``max_error`` (its maximum) m;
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
    error_norm: np.ndarray = field(init=False, repr=False)
    max_error: float = field(init=False)

    def __post_init__(self):
        with np.errstate(over="ignore"):  # a diverged partial result may hold huge values
            norm = np.linalg.norm(self.error, axis=1)
        object.__setattr__(self, "error_norm", norm)
        object.__setattr__(self, "max_error", float(norm.max()) if norm.size else float("nan"))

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
        with atomic_write(path) as fh:  # a file object also keeps numpy from appending ".npz"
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
            lower=d.get("lower"), upper=d.get("upper"))

    def csv_header(self) -> list[str]:
        """Column names of :meth:`to_csv`."""
        names = self.joint_names or tuple(f"joint{i + 1}" for i in range(self.q.shape[1]))
        ax = self.axis_names
        return (["t"] + [f"q_{n}" for n in names] + [f"desired_{a}" for a in ax]
                + [f"actual_{a}" for a in ax] + [f"error_{a}" for a in ax] + ["error_norm"])

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write t (s), q (rad or m), desired, actual, error (m) and the error norm (m), a row per
        step, under a header of :meth:`csv_header`."""
        table = np.column_stack([self.t, self.q, self.desired, self.actual, self.error, self.error_norm])
        with atomic_write(path, "w", newline="", encoding="utf-8") as fh:
            fh.write(",".join(self.csv_header()) + "\n")
            np.savetxt(fh, table, delimiter=",", fmt="%.17g")

    def __repr__(self) -> str:
        return (f"Result(scheme={self.scheme!r}, sigma={self.sigma:g}, h={self.h:g}, "
                f"steps={len(self.t) - 1}, axes={self.axis_names!r}, max_error={self.max_error:.4e} m)")
