"""Result of a planning run: arrays over the time grid t_k = kσ."""

from __future__ import annotations

import contextlib
import csv
import os
import secrets
import stat
from dataclasses import MISSING, InitVar, dataclass, field, fields

import numpy as np

from .errors import InvalidInputError

__all__ = ["Result", "atomic_write"]

AXIS_NAMES = "xyz"


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb", **open_args):
    """Open a temporary file beside ``path``; when the block ends without error, move it over ``path``.

    The move is one step (``os.replace``). A write that fails (full disk,
    file-size limit, Ctrl-C) leaves the previous file as it was and removes the
    temporary one. An OSError names ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    mode : str
        As for :func:`open`.
    **open_args
        As for :func:`open` (e.g. ``newline=""``).

    Yields
    ------
    file object
        The temporary file, open for writing.
    """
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


#: What a file of :meth:`Result.save` holds: field -> (kind, shape). Shapes are in the
#: sizes N+1 (rows, set by t), dof (set by q) and m (task axes, set by axes), each set by
#: the first field that has it, so the order matters. A field with a default in Result
#: may be absent from a file. A new field is one line here (and one in Result).
FILE_FIELDS = {
    "t": ("real", ("N+1",)),
    "q": ("real", ("N+1", "dof")),
    "axes": ("int", ("m",)),
    "desired": ("real", ("N+1", "m")),
    "velocity": ("real", ("N+1", "m")),
    "actual": ("real", ("N+1", "m")),
    "error": ("real", ("N+1", "m+o")),  # m position rows, then orientation_rows
    "scheme": ("text", ()),
    "sigma": ("real", ()),
    "h": ("real", ()),
    "joint_names": ("text", ("dof",)),  # or empty: a Result made without names
    "min_singular_value": ("real", ()),
    "min_singular_time": ("real", ()),
    "lower": ("real", ("dof",)),
    "upper": ("real", ("dof",)),
    "task": ("text", ()),
    "orientation_rows": ("int", ()),
    "qdot": ("real", ("N+1", "dof")),
    "objectives": ("text", ("n_objectives",)),
    "min_clearance": ("real", ()),
    "min_clearance_time": ("real", ()),
    "max_velocity": ("real", ("dof",)),  # URDF speed limits, inf where none
    "joint_units": ("text", ("dof",)),  # or empty: "rad" or "m" per joint
}
_SMALLEST = {"N+1": 1, "m": 1}  # a result has at least row 0 and one task axis
_KINDS = {"real": "fiu", "int": "iu", "text": "U"}  # numpy dtype kinds each accepts
_KIND_NAMES = {
    "real": ("a real number", "real numbers"),
    "int": ("an integer", "integers"),
    "text": ("text", "text"),
}


def _check_values(name: str, value) -> None:
    if name in ("sigma", "h") and not np.isfinite(value):
        raise InvalidInputError(f"{name} = {value}: must be finite")
    if name == "axes" and (len(set(value)) != len(value) or not all(0 <= a <= 2 for a in value)):
        raise InvalidInputError(f"axes = {list(value)}: must be distinct integers 0, 1, 2 (x, y, z)")
    if name == "joint_units" and not set(value) <= {"rad", "m"}:
        raise InvalidInputError(f"joint_units = {list(value)}: each must be 'rad' or 'm'")
    if name == "max_velocity" and not np.all(value > 0):  # NaN and ≤ 0 alike
        raise InvalidInputError(f"max_velocity = {value.tolist()}: must be > 0 (inf: no limit)")


def _check_rows(out: dict) -> None:
    rows = out["error"].shape[1] - len(out["axes"])
    if rows != out.get("orientation_rows", 0) or rows not in (0, 2, 3):
        raise InvalidInputError(
            f"error has {out['error'].shape[1]} columns for {len(out['axes'])} "
            f"position rows and orientation_rows = "
            f"{out.get('orientation_rows', 0)}: they do not add up"
        )


def _checked_fields(arrays: dict) -> dict:
    """The Result arguments from a file's arrays, checked against FILE_FIELDS.

    InvalidInputError names the first field that does not fit.
    """
    defaults = {f.name for f in fields(Result) if f.init and f.default is not MISSING}
    sizes: dict[str, int] = {}
    out = {}
    for name, (kind, shape) in FILE_FIELDS.items():
        if name not in arrays:
            if name in defaults:
                continue
            raise InvalidInputError(f"{name} is missing")
        a = arrays[name]
        if a.dtype.kind not in _KINDS[kind]:
            raise InvalidInputError(
                f"{name} must be {_KIND_NAMES[kind][bool(shape)]}, not an array of dtype {a.dtype}"
            )
        if not (name in ("joint_names", "joint_units") and a.shape == (0,)):
            if a.ndim == len(shape):
                for symbol, n in zip(shape, a.shape):
                    if symbol not in sizes:
                        if n < _SMALLEST.get(symbol, 0):
                            raise InvalidInputError(
                                f"{name} has shape {a.shape}: {symbol} must be at least {_SMALLEST[symbol]}"
                            )
                        sizes[symbol] = n
            want = tuple(sizes.get(symbol, symbol) for symbol in shape)
            if a.shape != want:
                text = ", ".join(map(str, want)) + ("," if len(want) == 1 else "")
                raise InvalidInputError(f"{name} has shape {a.shape}; expected ({text})")
        if not shape:
            value = a.item() if kind == "text" else int(a) if kind == "int" else float(a)
        elif kind == "real":
            value = a.astype(np.float64, copy=False)
        else:
            value = tuple(a.tolist())
        _check_values(name, value)
        out[name] = value
    _check_rows(out)
    return out


def _position_norm(error: np.ndarray, p: int) -> np.ndarray:
    """‖e_k‖ over the first ``p`` columns of ``error`` (m)."""
    with np.errstate(over="ignore"):  # a diverged partial result may hold huge values
        # np.linalg.norm(e, axis=1) term by term, in its order (the same bits) but with no
        # (N+1, p) temporaries, which were a large part of plan()'s time outside the core
        columns = [error[:, i] for i in range(p)]
        norm = columns[0] * columns[0] if p else np.zeros(len(error))
        for c in columns[1:]:
            norm = norm + c * c
        return np.sqrt(norm)


@dataclass(frozen=True)
class Result:
    """One planned run. Row k of every array is time t_k = kσ.

    For a controller: :meth:`to_csv`, :meth:`to_joint_trajectory` (ROS 2
    trajectory_msgs/JointTrajectory as a dict) and :meth:`to_ros_yaml`.

    Attributes
    ----------
    t : numpy.ndarray, shape (N+1,)
        Times t_k (s).
    q : numpy.ndarray, shape (N+1, dof)
        Joints q_k (rad or m).
    desired, velocity, actual : numpy.ndarray, shape (N+1, m)
        Desired path p_k (m), its velocity ṗ_k (m/s) and the tip's position (m), on
        the task ``axes``. plan() makes ``actual`` as desired + the error's position
        rows (the core stores only e_k, a smaller result): f(q_k) exactly where f and p
        are within a factor 2 of each other (f − p is then exact), else within half an
        ulp of e_k plus half an ulp of f(q_k).
    error : numpy.ndarray, shape (N+1, m + orientation_rows)
        e_k = actual − desired (m), then the orientation rows (rad: a PoseTask's
        rotation vector, or for a free-axis task the sines of the tool axis's tilt).
    axes : tuple of int
        The task's position axes, 0, 1, 2 for x, y, z.
    scheme : str
        The formula's name.
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h.
    joint_names : tuple of str
        The joints' names (empty when not known).
    min_singular_value : float
        Smallest singular value of the task Jacobian met (m/rad).
    min_singular_time : float
        When it was met (s).
    lower, upper : numpy.ndarray, shape (dof,), or None
        The robot's joint limits (rad or m), for :attr:`limit_violations`.
    task : str
        The task's name.
    orientation_rows : int
        How many of the last error columns are orientation (0, 2 or 3).
    qdot : numpy.ndarray, shape (N+1, dof), or None
        The scheme's own joint velocity at each sample, q̇_k = J⁺(v_k − μ e_k) +
        (I − J⁺J) u_k at q_k: Eq. 3 with the paper's μ = h/(bσ), the velocity the
        formula's step takes, q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k. In the start-up, b = 1
        (μ = h/σ); an rk4 or refined start-up step is not q_k + σ q̇_k (rad/s or m/s;
        NaN in a failed row).
    objectives : tuple of str
        The names of Eq. 3's null-space objectives of the run.
    min_clearance : float or None
        Smallest clearance to the obstacles of an Obstacles objective (m); None
        without obstacles.
    min_clearance_time : float or None
        When it was met (s).
    max_velocity : numpy.ndarray, shape (dof,), or None
        The robot's speed limits (rad/s or m/s; inf: none), for :attr:`velocity_violations`.
    joint_units : tuple of str
        "rad" or "m" per joint (empty when not known).
    tolerance_runs : tuple of taylorik.tolerance.ToleranceRun
        From ``plan(..., tol=)``, the runs that chose this one (scheme, h, sigma,
        max_error, cost); not saved.
    error_norm : numpy.ndarray, shape (N+1,)
        Norm of the position rows of ``error`` (m).
    max_error : float
        Its maximum (m).
    max_orientation_error : float or None
        The orientation rows' largest angle (rad); None for position tasks.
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
    qdot: np.ndarray | None = None
    objectives: tuple[str, ...] = ()
    min_clearance: float | None = None
    min_clearance_time: float | None = None
    max_velocity: np.ndarray | None = None
    joint_units: tuple[str, ...] = ()
    tolerance_runs: tuple = ()
    error_norm: np.ndarray = field(init=False, repr=False)
    max_error: float = field(init=False)
    max_orientation_error: float | None = field(init=False)
    #: ``error_norm`` when the caller has it already (plan_samples: the core's, the same bits)
    _error_norm: InitVar[np.ndarray | None] = None

    def __post_init__(self, _error_norm):
        p = self.error.shape[1] - self.orientation_rows
        norm = _position_norm(self.error, p) if _error_norm is None else _error_norm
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
        """Joints whose trajectory leaves the URDF limits.

        name -> (first time (s), last time (s), largest excess (rad or m)). Empty when
        all stay inside.
        """
        if self.lower is None or self.upper is None:
            return {}
        excess = np.maximum(self.lower - self.q, self.q - self.upper)
        return self._violations(excess)

    @property
    def qddot(self) -> np.ndarray | None:
        """Joint accelerations (N+1, dof), rad/s² or m/s².

        ``np.gradient`` of :attr:`qdot` over t, second-order central differences inside
        and one-sided second-order ones at the two ends (error O(σ²) |q⁽⁴⁾|; the scheme
        gives q̇ at the samples only). None without qdot; NaN next to a failed row.
        """
        if self.qdot is None:
            return None
        if len(self.t) < 3:
            return (
                np.zeros_like(self.qdot)
                if len(self.t) < 2
                else np.repeat(np.diff(self.qdot, axis=0) / self.sigma, 2, axis=0)
            )
        return np.gradient(self.qdot, self.sigma, axis=0, edge_order=2)

    @property
    def velocity_violations(self) -> dict[str, tuple[float, float, float]]:
        """Joints whose speed |q̇| exceeds the URDF's velocity limit.

        name -> (first time (s), last time (s), largest excess (rad/s or m/s)). Empty
        when all stay inside, when the URDF gives no limits, or without qdot.
        """
        if self.qdot is None or self.max_velocity is None:
            return {}
        with np.errstate(invalid="ignore"):
            excess = np.abs(self.qdot) - self.max_velocity
        return self._violations(excess)

    def _violations(self, excess: np.ndarray) -> dict[str, tuple[float, float, float]]:
        out = {}
        for j, name in enumerate(self._names()):
            with np.errstate(invalid="ignore"):
                bad = np.flatnonzero(excess[:, j] > 0)
            if bad.size:
                out[name] = (float(self.t[bad[0]]), float(self.t[bad[-1]]), float(excess[bad, j].max()))
        return out

    def _names(self) -> tuple[str, ...]:
        return self.joint_names or tuple(f"joint{i + 1}" for i in range(self.q.shape[1]))

    def _units(self) -> tuple[str, ...]:
        return self.joint_units or ("rad or m",) * self.q.shape[1]

    @property
    def axis_names(self) -> str:
        """The task axes as letters, e.g. ``"xy"``."""
        return "".join(AXIS_NAMES[a] for a in self.axes)

    def save(self, path: str | os.PathLike) -> None:
        """Write every array and setting to a ``.npz`` file (see :meth:`load`).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        """
        data = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        data["axes"] = np.asarray(self.axes, dtype=np.int64)
        data["joint_names"] = np.asarray(self.joint_names, dtype=str)
        data["objectives"] = np.asarray(self.objectives, dtype=str)
        data["joint_units"] = np.asarray(self.joint_units, dtype=str)
        for name in ("lower", "upper", "qdot", "max_velocity", "min_clearance", "min_clearance_time"):
            if data[name] is None:
                del data[name]
        with atomic_write(path) as fh:  # a file object also keeps numpy from appending ".npz"
            np.savez_compressed(fh, **data)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Result":
        """Read a Result written by :meth:`save`.

        Anything else (a damaged or truncated file, arrays whose shapes or types do not
        fit together) raises InvalidInputError naming the file and the field. Arrays a
        newer taylorik may add and this one does not know are ignored.

        Parameters
        ----------
        path : str or os.PathLike
            A ``.npz`` file.

        Returns
        -------
        Result
        """
        if not isinstance(path, (str, bytes, os.PathLike)):  # an int would be taken as a descriptor
            raise InvalidInputError(
                f"path must be a file path (str or os.PathLike), not {type(path).__name__}"
            )
        shown = os.fsdecode(os.fspath(path))

        def refused(reason: str) -> InvalidInputError:
            return InvalidInputError(
                f"{shown!r} is not a readable taylorik result (.npz from Result.save): {reason}"
            )

        try:
            with open(path, "rb") as fh:  # our own handle: closed even when numpy fails half-way
                z = np.load(fh, allow_pickle=False)
                if not isinstance(z, np.lib.npyio.NpzFile):
                    raise refused("it holds a single array (.npy), not the arrays of a Result")
                with z:
                    arrays = {k: z[k] for k in z.files if k in FILE_FIELDS}
        except InvalidInputError:
            raise
        except Exception as exc:  # a damaged file gets OSError, zlib.error, BadZipFile, ValueError, …
            raise refused(f"{type(exc).__name__}: {exc}") from None
        try:
            return cls(**_checked_fields(arrays))
        except InvalidInputError as exc:
            raise refused(str(exc)) from None

    def csv_header(self) -> list[str]:
        """Column names of :meth:`to_csv`, each with its unit in brackets."""
        names, units = self._names(), self._units()
        ax = self.axis_names
        turn = {
            0: [],
            2: ["error_tilt1 [1]", "error_tilt2 [1]"],  # sines of the tilt
            3: ["error_rx [rad]", "error_ry [rad]", "error_rz [rad]"],
        }
        speeds = [] if self.qdot is None else [f"qdot_{n} [{u}/s]" for n, u in zip(names, units)]
        return (
            ["t [s]"]
            + [f"q_{n} [{u}]" for n, u in zip(names, units)]
            + speeds
            + [f"desired_{a} [m]" for a in ax]
            + [f"actual_{a} [m]" for a in ax]
            + [f"error_{a} [m]" for a in ax]
            + turn[self.orientation_rows]
            + ["error_norm [m]"]
        )

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write the run as CSV, a row per step.

        Columns t (s), q (rad or m), q̇ (rad/s or m/s; when the result has it), desired,
        actual, error (m; orientation error columns in rad) and the error norm (m),
        under one header line of :meth:`csv_header` (names with units, quoted where a
        joint name needs it). Doubles as %.17g: they read back exactly.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        """
        speeds = [] if self.qdot is None else [self.qdot]
        table = np.column_stack(
            [self.t, self.q, *speeds, self.desired, self.actual, self.error, self.error_norm]
        )
        with atomic_write(path, "w", newline="", encoding="utf-8") as fh:
            # the csv module quotes a name holding a comma or a quote; "\n" as savetxt ends rows
            csv.writer(fh, lineterminator="\n").writerow(self.csv_header())
            np.savetxt(fh, table, delimiter=",", fmt="%.17g")

    def to_joint_trajectory(self, *, stride: int = 1, accelerations: bool = False) -> dict:
        """The trajectory as a ROS 2 ``trajectory_msgs/msg/JointTrajectory`` in dict form.

        ``header`` (stamp 0: start on receipt; frame_id ""), ``joint_names`` and
        ``points``, each with ``positions`` (rad or m), ``velocities`` (q̇, rad/s or
        m/s) and ``time_from_start`` {``sec``, ``nanosec``}. A result with non-finite
        rows (a failed run's) is refused.

        Parameters
        ----------
        stride : int
            Every stride-th sample (the last one always).
        accelerations : bool
            Also ``accelerations`` (q̈, central differences).

        Returns
        -------
        dict
        """
        from .export import joint_trajectory

        return joint_trajectory(self, stride=stride, accelerations=accelerations)

    def to_ros_yaml(self, path: str | os.PathLike, *, stride: int = 1, accelerations: bool = False) -> None:
        """Write :meth:`to_joint_trajectory` as YAML, atomically.

        For ``ros2 topic pub`` or a FollowJointTrajectory goal's ``trajectory``.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        stride, accelerations
            As in :meth:`to_joint_trajectory`.
        """
        from .export import write_yaml

        write_yaml(
            path,
            self.to_joint_trajectory(stride=stride, accelerations=accelerations),
            comment=f"trajectory_msgs/msg/JointTrajectory from taylorik: {self!r}",
        )

    def to_html(
        self,
        path: str | os.PathLike,
        robot,
        *,
        title: str | None = None,
        obstacles=(),
        failure=None,
        shared_script: bool = False,
    ) -> None:
        """Write an interactive web page of the run.

        The motion in 3-D with play/pause and a time slider, the error norm (log scale)
        and the joints' q and q̇ against time with their limits, a cursor following the
        slider, and a header with the robot, task, formula, σ, h and the headline
        numbers. It opens from disk with no network. Frames and curves are decimated
        (see :mod:`taylorik.html`). A path whose folder is missing or cannot be written
        raises InvalidInputError before any work; the page appears whole or not at all.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        robot : Robot
            The arm it was planned for.
        title : str, optional
            The page's title.
        obstacles : sequence
            Spheres (centre (3,) m, radius m) or Obstacles objectives to draw.
        failure : Exception or str, optional
            The exception whose ``partial`` this result is (or a text), marked on the
            time axes; without it, a first non-finite row is marked.
        shared_script : bool
            Write Plotly's script once as ``plotly.min.js`` beside the page instead of
            inlining it (about 5 MB) in every page.
        """
        from .html import write_run_page

        write_run_page(
            self, robot, path, title=title, obstacles=obstacles, failure=failure, shared_script=shared_script
        )

    def __repr__(self) -> str:
        turn = (
            ""
            if self.max_orientation_error is None
            else f", max_orientation_error={self.max_orientation_error:.4e} rad"
        )
        what = f"task={self.task}" if self.task else f"axes={self.axis_names!r}"
        return (
            f"Result(scheme={self.scheme!r}, sigma={self.sigma:g}, h={self.h:g}, "
            f"steps={len(self.t) - 1}, {what}, max_error={self.max_error:.4e} m{turn})"
        )
