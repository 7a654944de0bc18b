"""Desired end-effector paths, vectorised over time.

Every path is a :class:`Path`: ``position(t)`` (K, 3) m and ``velocity(t)``
(K, 3) m/s in the base frame, optionally ``orientation(t)`` (K, 3, 3) tool
rotations and ``angular_velocity(t)`` (K, 3) rad/s in the base frame, over a
``duration`` (s). ``sample(t)`` gives all of them in one evaluation (what
:func:`taylorik.plan` calls; each built-in path computes its trigonometry once
for position and velocity).

Kinds of path:

- shapes s(φ), φ ∈ [0, 2π], traversed with a time scaling over the duration:
  the paper's :func:`tricuspid`, :func:`astroid` and :func:`circle` (warp
  φ(t) = 2π sin²(πt / 2T), as in the paper), :func:`line` and :func:`arc`
  (minimum jerk by default); ``timing="warp"`` or ``"min_jerk"`` on any of them;
- :func:`waypoints` (and :func:`from_csv`): quintic splines through timed
  points, with exact derivatives, and optional SO(3) interpolation of tool
  orientations with its exact angular velocity;
- :func:`from_functions`: your own vectorised callables p(t), ṗ(t) [, R(t), ω(t)],
  checked against each other.

Any path can be moved into another plane or place with
``path.placed(origin=..., rotation=... or normal=...)``, given a constant tool
orientation with ``path.oriented(R)``, and have coordinates held at their start
value with ``path.projected("xz")``. Paths pickle (for process pools and Dask)
as long as the callables in them do: the built-in ones are module-level
functions bound with functools.partial.
"""

from __future__ import annotations

import copy
import csv
import os
from functools import partial
from typing import Callable, NamedTuple

import numpy as np

from . import _core
from .errors import InvalidInputError, TaylorIKError

__all__ = [
    "Path",
    "Sample",
    "tricuspid",
    "astroid",
    "circle",
    "line",
    "arc",
    "waypoints",
    "from_csv",
    "from_functions",
    "TIMINGS",
]

Shape = Callable[[np.ndarray], np.ndarray]

#: Time scalings of shape paths: u(t) from 0 at t = 0 to 1 at t = T, at rest at both ends.
#: "warp": the paper's u = sin²(πt / 2T) (zero velocity, non-zero acceleration at the ends);
#: "min_jerk": u = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T (zero velocity and acceleration at the ends;
#: held at the end for t > T).
TIMINGS = ("warp", "min_jerk")

#: Rotation matrices are accepted when orthonormal with determinant 1 to this (as plan_samples).
_ROTATION_TOL = 1e-9


class Sample(NamedTuple):
    """One evaluation of a path at K times: arrays the caller owns (fresh, writable).

    Attributes
    ----------
    position : numpy.ndarray, shape (K, 3)
        Positions (m).
    velocity : numpy.ndarray, shape (K, 3)
        Velocities (m/s).
    orientation : numpy.ndarray, shape (K, 3, 3), or None
        Tool rotations; None when the path has no orientation.
    angular_velocity : numpy.ndarray, shape (K, 3), or None
        Angular velocities (rad/s) in the base frame, or None.
    """

    position: np.ndarray  # (K, 3) m
    velocity: np.ndarray  # (K, 3) m/s
    orientation: np.ndarray | None  # (K, 3, 3) or None: the path has no orientation
    angular_velocity: np.ndarray | None  # (K, 3) rad/s, base frame, or None


# ---- checks ----------------------------------------------------------------------------


def _real(value, name: str, unit: str) -> float:
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number ({unit}), not {value!r}")
    return float(value)


def _positive(value, name: str, unit: str) -> float:
    v = _real(value, name, unit)
    if not (np.isfinite(v) and v > 0):
        raise InvalidInputError(f"{name} = {value} {unit}: must be finite and > 0")
    return v


def _size(value: float, name: str) -> float:
    return _positive(value, name, "m")


def _point(value, name: str, what: str = "x, y, z in m") -> np.ndarray:
    """``value`` as 3 finite floats (``what`` they are, for the messages), or InvalidInputError."""
    if np.iscomplexobj(value):
        raise InvalidInputError(f"{name} must be 3 real numbers ({what}), not complex")
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be 3 numbers ({what}), not {value!r}") from None
    if v.shape != (3,):
        raise InvalidInputError(f"{name} has shape {v.shape}; expected (3,): {what}")
    if not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{name} = {v.tolist()}: values must be finite")
    return v


def _timing(timing) -> str:
    if timing not in TIMINGS:
        raise InvalidInputError(f"timing = {timing!r}: accepted are {', '.join(map(repr, TIMINGS))}")
    return timing


def _rotation_matrix(value, name: str) -> np.ndarray:
    """A (3, 3) rotation from a matrix or a scipy Rotation; InvalidInputError otherwise."""
    Rotation = _scipy_rotation()
    if Rotation is not None and isinstance(value, Rotation):
        if not value.single:
            raise InvalidInputError(f"{name} must be one rotation, not {len(value)}")
        return value.as_matrix()
    try:
        R = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a 3×3 rotation matrix, not {value!r}") from None
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise InvalidInputError(f"{name} has shape {R.shape}; expected a finite 3×3 rotation matrix")
    off = np.abs(R.T @ R - np.eye(3)).max()
    if off > _ROTATION_TOL or abs(np.linalg.det(R) - 1) > _ROTATION_TOL:
        raise InvalidInputError(
            f"{name} is not a rotation: RᵀR − I is {off:.3g} off and det R = "
            f"{np.linalg.det(R):.6g} (orthonormal with det 1 to {_ROTATION_TOL:g})"
        )
    return R.copy()


def _normal_rotation(normal) -> np.ndarray:
    """The rotation taking the base z axis onto ``normal`` (the smallest one; about x for −z)."""
    _needs_scipy("placed(normal=...)")
    from scipy.spatial.transform import Rotation

    n = _point(normal, "normal")
    length = np.linalg.norm(n)
    if length == 0:
        raise InvalidInputError("normal = [0, 0, 0]: must be a non-zero vector")
    n = n / length
    if n[2] < -1 + 1e-15:  # align_vectors picks an arbitrary axis for opposite vectors
        return np.diag([1.0, -1.0, -1.0])
    return Rotation.align_vectors([n], [[0.0, 0.0, 1.0]])[0].as_matrix()


def _scipy_rotation():
    """SciPy's Rotation class, or None when scipy is not installed (then only matrices work)."""
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:
        return None
    return Rotation


def _needs_scipy(what: str):
    try:
        import scipy  # noqa: F401
    except ImportError:
        raise TaylorIKError(
            f"{what} needs SciPy, which is not installed: pip install scipy (or taylorik[bench])"
        ) from None


def _times(t) -> np.ndarray:
    try:
        t = np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"t must be a time or a sequence of times (s), not {t!r}") from None
    if t.ndim > 1:
        raise InvalidInputError(f"t has shape {t.shape}: give a time or a sequence of times (s), shape (K,)")
    return np.atleast_1d(t) if t.ndim == 0 else t


# ---- the path type -----------------------------------------------------------------------


class Path:
    """A desired tip path (m, s, base frame).

    Built directly, ``Path(name, shape, dshape, period=10.0, timing="warp")`` is a
    shape traversed with a time scaling; the other kinds are subclasses.

    Every path has ``name``, ``duration`` (s; ``period`` is the same),
    ``has_orientation``, ``position(t)``, ``velocity(t)``, ``orientation(t)``
    and ``angular_velocity(t)`` (None without an orientation), ``sample(t)``
    (all at once), and ``placed()``, ``oriented()``, ``projected()``, which
    return new paths. Paths are immutable.

    Parameters
    ----------
    name : str
        Name in messages and results.
    shape, dshape : callable
        Map phases φ, shape (K,), in rad to points s(φ), shape (K, 3), in m and to
        their derivatives dS/dφ (m/rad).
    period : float
        Time T over which φ runs from 0 to 2π (s).
    timing : {"warp", "min_jerk"}
        The time scaling φ(t) (:data:`TIMINGS`).
    shapes : callable, optional
        ``shapes(φ, φ̇)`` giving (s(φ), s'(φ) φ̇) in one pass (one evaluation of the trigonometry for both).
    """

    #: a built-in shape's (kind, parameters) for taylorik._core.sample_shape, else None
    _builtin = None
    #: a caller's one-pass shapes(φ, φ̇), else None
    _shapes = None

    def __init__(
        self,
        name: str,
        shape: Shape,
        dshape: Shape,
        period: float = 10.0,
        *,
        timing: str = "warp",
        shapes: Callable | None = None,
    ):
        if isinstance(period, bool) or not isinstance(period, (int, float, np.integer, np.floating)):
            raise InvalidInputError(f"period must be a real number (s), not {period!r}")
        if not (np.isfinite(period) and period > 0):
            raise InvalidInputError(f"period = {period} s: must be finite and > 0")
        self._init(name, float(period))
        self._set(shape=shape, dshape=dshape, timing=_timing(timing), _shapes=shapes)

    # -- common state: a placement (p ↦ origin + R p), a constant orientation, held axes --
    def _init(self, name: str, duration: float) -> None:
        if not isinstance(name, str):
            raise InvalidInputError(f"name must be a str, not {type(name).__name__}")
        self._set(name=name, period=duration, _origin=None, _rotation=None, _constant_R=None, _hold=())

    def _set(self, **values) -> None:
        for k, v in values.items():
            object.__setattr__(self, k, v)

    def __setattr__(self, name, value):
        raise AttributeError(
            f"paths are immutable: cannot set {name!r} (placed(), oriented(), projected() return new paths)"
        )

    def _set_builtin(self, kind: str, *params: float) -> "Path":
        """Mark the path as the built-in shape ``kind`` (taylorik._core.sample_shape); return it."""
        self._set(_builtin=(kind, [float(x) for x in params]))
        return self

    def _copy(self, **values) -> "Path":
        new = copy.copy(self)
        new._set(**values)
        return new

    @property
    def duration(self) -> float:
        """The path's time span T (s): plan() runs over it unless given a duration."""
        return self.period

    @property
    def has_orientation(self) -> bool:
        """True when the path gives tool orientations (and angular velocities)."""
        return self._constant_R is not None or self._has_local_orientation()

    def _has_local_orientation(self) -> bool:
        return False

    # -- evaluation ---------------------------------------------------------------------
    def _local(self, t: np.ndarray, rotations: bool) -> Sample:
        """The path in its own frame (before placement). Shapes: s(φ(t)), ṡ = s'(φ) φ̇."""
        if self._builtin is not None:  # a built-in shape: in one pass, the same bits
            p, v = _core.sample_shape(*self._builtin, self.timing, self.period, t)
            return Sample(p, v, None, None)
        phi, dphi = self._phase(t)
        if self._shapes is not None:  # one evaluation of the trigonometry for both
            p, v = self._shapes(phi, dphi)  # a caller's arrays: copied, since sample() writes into p
            return Sample(*(np.array(a, dtype=np.float64) for a in (p, v)), None, None)
        else:  # a shape of the caller's: copied, since plan() writes into the samples
            p, dp = self.shape(phi), self.dshape(phi)
            if isinstance(p, np.ndarray):
                p = p.astype(np.float64, copy=True)
        return Sample(
            p, dp * dphi[:, None] if isinstance(dp, np.ndarray) and dp.ndim == 2 else dp, None, None
        )

    def sample(self, t, orientation: bool = True) -> Sample:
        """Everything the path gives at the times ``t``, in one evaluation; fresh arrays.

        Parameters
        ----------
        t : array_like, shape (K,)
            Times (s).
        orientation : bool
            Also the orientation and angular velocity, when the path has them.

        Returns
        -------
        Sample
            Position (K, 3) m, velocity (K, 3) m/s and, when the path has one and
            ``orientation`` is true, orientation (K, 3, 3) and angular velocity (K, 3)
            rad/s in the base frame (else None).
        """
        t = _times(t)
        want = bool(orientation) and self.has_orientation
        s = self._local(t, want and self._constant_R is None)
        p, v, R, w = s
        if self._rotation is not None and isinstance(p, np.ndarray) and p.ndim == 2 and p.shape[1] == 3:
            A = self._rotation
            if isinstance(v, np.ndarray) and v.shape == p.shape:  # onto kept memory (empty_rows)
                p, v = (np.matmul(x, A.T, out=_core.empty_rows(x.shape[0], 3)) for x in (p, v))
            else:
                p, v = p @ A.T, v @ A.T
            if R is not None:
                R = A @ R
                w = w @ A.T
        if self._origin is not None and isinstance(p, np.ndarray):
            if p.ndim == 2 and p.shape[1] == 3 and p.dtype == np.float64:  # p is this call's own
                _shift_rows(p, self._origin)
            else:
                p = p + self._origin
        if want and self._constant_R is not None:
            R = np.broadcast_to(self._constant_R, (t.size, 3, 3)).copy()
            w = np.zeros((t.size, 3))
        if not want:
            R = w = None
        if self._hold and isinstance(p, np.ndarray) and p.ndim == 2:
            start = self._start_position()
            axes = list(self._hold)
            p[:, axes] = start[axes]
            v[:, axes] = 0.0
        return Sample(p, v, R, w)

    def _start_position(self) -> np.ndarray:
        return self._copy(_hold=()).sample(np.zeros(1), orientation=False).position[0]

    def position(self, t) -> np.ndarray:
        """Points p(t), not anchored (the path's own coordinates).

        Parameters
        ----------
        t : array_like, shape (K,)
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (K, 3)
            Positions (m).
        """
        return self.sample(t, orientation=False).position

    def velocity(self, t) -> np.ndarray:
        """Velocities ṗ(t).

        Parameters
        ----------
        t : array_like, shape (K,)
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (K, 3)
            Velocities (m/s).
        """
        return self.sample(t, orientation=False).velocity

    def orientation(self, t) -> np.ndarray | None:
        """Tool rotations R(t) in the base frame.

        Parameters
        ----------
        t : array_like, shape (K,)
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (K, 3, 3), or None
            Rotation matrices; None without an orientation.
        """
        return self.sample(t).orientation

    def angular_velocity(self, t) -> np.ndarray | None:
        """Angular velocities ω(t) in the base frame (Ṙ Rᵀ = [ω]×).

        Parameters
        ----------
        t : array_like, shape (K,)
            Times (s).

        Returns
        -------
        numpy.ndarray, shape (K, 3), or None
            Angular velocities (rad/s); None without an orientation.
        """
        return self.sample(t).angular_velocity

    @property
    def start(self) -> np.ndarray:
        """p(0), shape (3,), in m: the point that plan() moves to the tip when anchoring."""
        return self.position(np.zeros(1))[0]

    def phase(self, t) -> tuple[np.ndarray, np.ndarray]:
        """φ(t) and φ̇(t) of a shape's time scaling.

        Parameters
        ----------
        t : array_like
            Times (s).

        Returns
        -------
        phi : numpy.ndarray
            Phases (rad).
        dphi : numpy.ndarray
            Their rates (rad/s).
        """
        if not hasattr(self, "timing"):
            raise InvalidInputError(f"path {self.name!r} is not a shape: it has no phase")
        return self._phase(np.asarray(t, dtype=np.float64))

    def _phase(self, t):
        T = self.period
        if self.timing == "warp":  # the paper's, as taylorik 0.1 computed it (the same bits)
            # φ = 2π sin²(πt / 2T), φ̇ = (π²/T) sin(πt / T), each operation in place (on
            # arrays: a number is made one, and given back as one)
            x = np.multiply(np.pi, np.atleast_1d(t))
            phi = np.divide(x, 2 * T)
            np.sin(phi, out=phi)
            np.square(phi, out=phi)
            np.multiply(2 * np.pi, phi, out=phi)
            np.divide(x, T, out=x)
            np.sin(x, out=x)
            np.multiply(np.pi**2 / T, x, out=x)
            return (phi[0], x[0]) if np.ndim(t) == 0 else (phi, x)
        tau = np.clip(t / T, 0.0, 1.0)  # minimum jerk: u = 10τ³ − 15τ⁴ + 6τ⁵, held after T
        tau2 = tau * tau
        return (
            (2 * np.pi) * (tau2 * tau * (10 + tau * (6 * tau - 15))),
            (60 * np.pi / T) * (tau2 * (1 - tau) ** 2),
        )

    # -- new paths from this one ----------------------------------------------------------
    def placed(self, origin=None, rotation=None, normal=None) -> "Path":
        """The path moved rigidly: p ↦ origin + A p (and R ↦ A R, ω ↦ A ω).

        Composes with earlier placements. A is ``rotation``, or the smallest
        rotation taking the base z axis onto ``normal`` (so a shape drawn in the x-y
        plane comes to lie in the plane with that normal), or I.

        Parameters
        ----------
        origin : array_like, shape (3,), optional
            Where the path's own origin goes (m); default: it stays.
        rotation : array_like, shape (3, 3), or scipy Rotation, optional
            A rotation matrix.
        normal : array_like, shape (3,), optional
            The normal of the plane a planar shape is to lie in (instead of ``rotation``).

        Returns
        -------
        Path
            A new path.
        """
        if rotation is not None and normal is not None:
            raise InvalidInputError("give rotation or normal, not both")
        A = (
            _rotation_matrix(rotation, "rotation")
            if rotation is not None
            else _normal_rotation(normal)
            if normal is not None
            else None
        )
        o = _point(origin, "origin") if origin is not None else None
        R_old, o_old = self._rotation, self._origin
        R_new = A if R_old is None else (R_old if A is None else A @ R_old)
        o_new = o_old if A is None or o_old is None else A @ o_old
        if o is not None:
            o_new = o if o_new is None else o_new + o
        if self._hold:
            raise InvalidInputError("place a path before projecting it (projected() holds base-frame axes)")
        constant = self._constant_R if (A is None or self._constant_R is None) else A @ self._constant_R
        return self._copy(_rotation=R_new, _origin=o_new, _constant_R=constant, name=f"{self.name}.placed()")

    def oriented(self, rotation) -> "Path":
        """The path with the tool held at a constant orientation and zero angular velocity.

        Parameters
        ----------
        rotation : array_like, shape (3, 3), or scipy Rotation
            The tool's orientation in the base frame.

        Returns
        -------
        Path
            A new path.
        """
        return self._copy(_constant_R=_rotation_matrix(rotation, "rotation"))

    def projected(self, axes) -> "Path":
        """The path with the base coordinates not in ``axes`` held at their start value.

        Their velocity is zero: say so when a task is to leave a moving coordinate out
        (plan() refuses to drop one silently).

        Parameters
        ----------
        axes : str or sequence
            The coordinates kept, e.g. "xz".

        Returns
        -------
        Path
            A new path.
        """
        from .planner import parse_axes

        keep = parse_axes(axes)
        return self._copy(
            _hold=tuple(a for a in range(3) if a not in keep),
            name=f"{self.name}.projected({''.join('xyz'[a] for a in keep)!r})",
        )

    def __repr__(self) -> str:
        turn = ", with orientation" if self.has_orientation else ""
        return f"<taylorik path {self.name!r}, duration {self.duration:g} s{turn}>"


# ---- shapes ------------------------------------------------------------------------------


def _planar(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    out = np.empty((x.shape[0], 3))
    out[:, 0] = x
    out[:, 1] = y
    out[:, 2] = 0.0
    return out


def _shift_rows(a: np.ndarray, offset) -> None:
    """Add the 3-vector ``offset`` to every row of the (K, 3) ``a``, in place.

    A column at a time: numpy broadcasts a 3-vector over (K, 3) row by row, 4 times
    slower (55 against 15 µs for 10,001 rows); the same additions, so the same bits.
    """
    for c in range(3):
        a[:, c] += offset[c]


# The built-in shapes: s(φ) and s'(φ) as numpy functions (Path.shape, Path.dshape), the
# reference for Path.sample, which evaluates them with their time scaling in one pass in C++
# (taylorik._core.sample_shape, cpp/bindings/shapes.hpp) with the same operations in the same
# order, so the same bits (tests/python/test_sampling_kernels.py).


def _tricuspid(p, a):
    return _planar(a * (2 * np.cos(p) + np.cos(2 * p)), a * (2 * np.sin(p) - np.sin(2 * p)))


def _dtricuspid(p, a):
    return _planar(a * (-2 * np.sin(p) - 2 * np.sin(2 * p)), a * (2 * np.cos(p) - 2 * np.cos(2 * p)))


def _astroid(p, a):
    # c³ as c·c·c, not c**3: numpy's power calls pow() per element, 60 times slower (Table 1
    # moves in its seventh digit)
    c, s = np.cos(p), np.sin(p)
    return _planar(a * (c * c * c), a * (s * s * s))


def _dastroid(p, a):
    return _planar(-3 * a * np.cos(p) ** 2 * np.sin(p), 3 * a * np.sin(p) ** 2 * np.cos(p))


def _circle(p, r):
    return _planar(r * np.cos(p), r * np.sin(p))


def _dcircle(p, r):
    return _planar(-r * np.sin(p), r * np.cos(p))


def _line(p, start, delta):
    return start + (p / (2 * np.pi))[:, None] * delta


def _dline(p, delta):
    return np.broadcast_to(delta / (2 * np.pi), (p.shape[0], 3)).copy()


def _arc(p, r, a0, span):
    theta = a0 + (span / (2 * np.pi)) * p
    return _planar(r * np.cos(theta), r * np.sin(theta))


def _darc(p, r, a0, span):
    theta, k = a0 + (span / (2 * np.pi)) * p, r * span / (2 * np.pi)
    return _planar(-k * np.sin(theta), k * np.cos(theta))


def _in_plane(path: Path, center, normal) -> Path:
    """A shape drawn about the x-y origin moved to ``center`` in the plane of ``normal``."""
    if normal is not None and not np.array_equal(np.asarray(normal, dtype=float), [0.0, 0.0, 1.0]):
        path = path.placed(normal=normal)
    if center is not None:
        path = path.placed(origin=center)
    name = path.name.replace(".placed()", "")
    return path._copy(name=name)


def tricuspid(a: float = 0.5, period: float = 10.0, *, timing: str = "warp") -> Path:
    """Deltoid x = a(2cos φ + cos 2φ), y = a(2sin φ − sin 2φ), 4.5 a across.

    Parameters
    ----------
    a : float
        Size (m).
    period : float
        Duration T (s).
    timing : {"warp", "min_jerk"}
        The time scaling (:data:`TIMINGS`); "warp" is the paper's.

    Returns
    -------
    Path
    """
    a = _size(a, "a")
    return Path(
        f"tricuspid(a={a:g})",
        partial(_tricuspid, a=a),
        partial(_dtricuspid, a=a),
        period,
        timing=timing,
    )._set_builtin("tricuspid", a)


def astroid(a: float = 0.15, period: float = 10.0, *, timing: str = "warp") -> Path:
    """Four-cusp hypocycloid x = a cos³φ, y = a sin³φ.

    Parameters
    ----------
    a : float
        Size (m).
    period : float
        Duration T (s).
    timing : {"warp", "min_jerk"}
        The time scaling (:data:`TIMINGS`); "warp" is the paper's.

    Returns
    -------
    Path
    """
    a = _size(a, "a")
    return Path(
        f"astroid(a={a:g})",
        partial(_astroid, a=a),
        partial(_dastroid, a=a),
        period,
        timing=timing,
    )._set_builtin("astroid", a)


def circle(
    radius: float = 0.1, period: float = 10.0, *, center=None, normal=(0.0, 0.0, 1.0), timing: str = "warp"
) -> Path:
    """Circle once round: x = r cos φ, y = r sin φ about the origin of the x-y plane.

    ``center`` and ``normal`` place it in any plane (its start is then
    center + r·(the image of the x axis)).

    Parameters
    ----------
    radius : float
        r (m).
    period : float
        Duration T (s).
    center : array_like, shape (3,), optional
        Centre (m); default the origin.
    normal : array_like, shape (3,)
        Normal of the circle's plane.
    timing : {"warp", "min_jerk"}
        The time scaling (:data:`TIMINGS`).

    Returns
    -------
    Path
    """
    r = _size(radius, "radius")
    path = Path(
        f"circle(radius={r:g})",
        partial(_circle, r=r),
        partial(_dcircle, r=r),
        period,
        timing=timing,
    )._set_builtin("circle", r)
    return _in_plane(path, center, normal)


def arc(
    radius: float,
    angle: float,
    start_angle: float = 0.0,
    *,
    center=None,
    normal=(0.0, 0.0, 1.0),
    duration: float = 10.0,
    timing: str = "min_jerk",
) -> Path:
    """Arc of a circle, at rest at both ends.

    Parameters
    ----------
    radius : float
        Radius (m).
    angle : float
        Angle swept (rad), signed: > 0 counter-clockwise about ``normal``.
    start_angle : float
        Angle of the start point (rad).
    center : array_like, shape (3,), optional
        Centre (m); default the origin.
    normal : array_like, shape (3,)
        Normal of the arc's plane.
    duration : float
        Duration (s).
    timing : {"min_jerk", "warp"}
        The time scaling (:data:`TIMINGS`).

    Returns
    -------
    Path
    """
    r = _size(radius, "radius")
    span = _real(angle, "angle", "rad")
    a0 = _real(start_angle, "start_angle", "rad")
    if not (np.isfinite(span) and span != 0 and np.isfinite(a0)):
        raise InvalidInputError(
            f"angle = {angle} rad, start_angle = {start_angle} rad: must be finite and the angle non-zero"
        )
    path = Path(
        f"arc(radius={r:g}, angle={span:g})",
        partial(_arc, r=r, a0=a0, span=span),
        partial(_darc, r=r, a0=a0, span=span),
        _positive(duration, "duration", "s"),
        timing=timing,
    )._set_builtin("arc", r, a0, span)
    return _in_plane(path, center, normal)


def line(start, end, duration: float = 10.0, *, timing: str = "min_jerk") -> Path:
    """Straight line from ``start`` to ``end``, at rest at both ends.

    Parameters
    ----------
    start, end : array_like, shape (3,)
        x, y, z (m).
    duration : float
        Duration (s).
    timing : {"min_jerk", "warp"}
        The time scaling (:data:`TIMINGS`): minimum jerk by default, "warp" for the paper's.

    Returns
    -------
    Path
    """
    a, b = _point(start, "start"), _point(end, "end")
    if np.array_equal(a, b):
        raise InvalidInputError(f"start = end = {a.tolist()} m: a line needs two different points")
    delta = b - a
    return Path(
        f"line({a.tolist()} → {b.tolist()})",
        partial(_line, start=a, delta=delta),
        partial(_dline, delta=delta),
        _positive(duration, "duration", "s"),
        timing=timing,
    )._set_builtin("line", *a, *delta)


# ---- waypoints ---------------------------------------------------------------------------

#: End conditions of waypoint splines (quintic: two conditions at each end).
ENDS = ("rest", "free")


class Waypoints(Path):
    """A quintic (C⁴) interpolating spline through timed points, from :func:`waypoints`.

    As scipy PPoly; derivatives are the spline's own (exact). Orientations, if
    given, by scipy's RotationSpline (C², its exact angular rate turned into the
    base frame). Before t = 0 and after the last time the path holds its end.
    """

    def __init__(self, name, spline, dspline, duration, rotations=None):
        self._init(name, duration)
        self._set(_spline=spline, _dspline=dspline, _rotations=rotations)

    def _has_local_orientation(self) -> bool:
        return self._rotations is not None

    def _local(self, t, rotations):
        T = self.period
        # the spline and its derivative at t clipped to [0, T], in one pass, by SciPy's
        # arithmetic (the same bits as self._spline(tc), self._dspline(tc)): 0.11 against
        # 0.44 ms for 10,001 samples (cpp/bindings/piecewise.hpp); the velocity is 0 outside
        s = self._spline
        p, v = _core.piecewise_rows(s.x, s.c, self._dspline.c, t, T)
        R = w = None
        if rotations:
            tc = np.clip(t, 0.0, T)
            R = self._rotations(tc).as_matrix()
            w = np.einsum("kij,kj->ki", R, self._rotations(tc, 1))  # body rate -> base frame
            w[(t < 0) | (t > T)] = 0.0
        return Sample(p, v, R, w)


def _rotations(value, count: int, name: str = "orientations"):
    """SciPy Rotations from (K, 3, 3) matrices, (K, 4) quaternions (x, y, z, w) or a Rotation."""
    from scipy.spatial.transform import Rotation

    if isinstance(value, Rotation):
        if value.single or len(value) != count:
            raise InvalidInputError(
                f"{name} holds {1 if value.single else len(value)} rotations; expected {count}, one per time"
            )
        return value
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be an array of numbers") from None
    if a.shape == (count, 4):
        norms = np.linalg.norm(a, axis=1)
        bad = np.flatnonzero(~(np.abs(norms - 1) <= QUATERNION_TOL))
        if bad.size:
            k = int(bad[0])
            raise InvalidInputError(
                f"{name} row {k}: quaternion {a[k].tolist()} has norm "
                f"{norms[k]:.9g}; quaternions (qx, qy, qz, qw) must be unit to "
                f"{QUATERNION_TOL:g}"
            )
        return Rotation.from_quat(a)
    if a.shape == (count, 3, 3):
        if not np.all(np.isfinite(a)):
            raise InvalidInputError(f"{name} holds non-finite values")
        off = np.abs(np.einsum("kji,kjl->kil", a, a) - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(a)
        bad = np.flatnonzero((off > _ROTATION_TOL) | (np.abs(det - 1) > _ROTATION_TOL))
        if bad.size:
            k = int(bad[0])
            raise InvalidInputError(
                f"{name}[{k}] is not a rotation (orthonormal with det 1 to "
                f"{_ROTATION_TOL:g}): RᵀR − I is {off[k]:.3g} off, det {det[k]:.6g}"
            )
        return Rotation.from_matrix(a)
    raise InvalidInputError(
        f"{name} has shape {a.shape}; expected ({count}, 3, 3) matrices or "
        f"({count}, 4) quaternions (qx, qy, qz, qw)"
    )


#: Quaternions read or given are accepted when their norm is 1 to this, then normalised:
#: a unit quaternion printed with 6 decimals is off by at most 4 · 5e-7 in norm.
QUATERNION_TOL = 1e-5


def waypoints(t, points, orientations=None, *, ends: str = "rest", name: str = "waypoints") -> Path:
    """A path through timed points.

    Position: the quintic interpolating spline (scipy make_interp_spline, k = 5),
    four times continuously differentiable, so the Taylor formula keeps O(σ⁴) on
    it; its velocity is the spline's exact derivative. Orientations are
    interpolated by scipy's RotationSpline (angular rate and acceleration
    continuous), with its exact angular velocity in the base frame. Two points make
    a minimum-jerk line.

    Parameters
    ----------
    t : array_like, shape (K,)
        Times (s), strictly increasing; shifted to start at 0, so the duration is
        t[-1] − t[0].
    points : array_like, shape (K, 3)
        Positions (m).
    orientations : array_like or scipy Rotation, optional
        (K, 3, 3) rotation matrices, (K, 4) unit quaternions (qx, qy, qz, qw) or a
        scipy Rotation of K.
    ends : {"rest", "free"}
        "rest": velocity and acceleration zero at both ends (a robot starts and
        stops at rest); "free": third and fourth derivatives zero there instead.
    name : str
        The path's name.

    Returns
    -------
    Path
    """
    _needs_scipy("waypoints()")
    from scipy.interpolate import PPoly, make_interp_spline
    from scipy.spatial.transform import RotationSpline

    if ends not in ENDS:
        raise InvalidInputError(
            f"ends = {ends!r}: accepted are 'rest' (zero velocity and acceleration at both ends) and 'free'"
        )
    try:
        times = np.asarray(t, dtype=np.float64)
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"t and points must be arrays of numbers: {exc}") from None
    if times.ndim != 1 or times.size < 2:
        raise InvalidInputError(f"t has shape {times.shape}; expected (K,) with K >= 2 times (s)")
    if pts.shape != (times.size, 3):
        raise InvalidInputError(
            f"points has shape {pts.shape}; expected ({times.size}, 3): x, y, z "
            f"(m) at each of the {times.size} times"
        )
    for label, a in (("t", times), ("points", pts)):
        bad = np.flatnonzero(~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1))
        if bad.size:
            raise InvalidInputError(f"{label} row {int(bad[0])} is not finite: {a[bad[0]].tolist()}")
    steps = np.diff(times)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InvalidInputError(
            f"t must increase strictly: t[{k}] = {times[k]:g} s follows t[{k - 1}] = {times[k - 1]:g} s"
        )
    times = times - times[0]
    duration = float(times[-1])
    zero = np.zeros(3)
    bc = (
        ([(1, zero), (2, zero)], [(1, zero), (2, zero)])
        if ends == "rest"
        else ([(3, zero), (4, zero)], [(3, zero), (4, zero)])
    )
    spline = make_interp_spline(times, pts, k=5, bc_type=bc)
    # the same spline in piecewise-polynomial form (equal to rounding, 1e-16 m on the astroid):
    # scipy's PPoly evaluates 2.3 times as fast as the B-spline on 10,001 samples; its
    # derivative is exact too
    pieces = [PPoly.from_spline((spline.t, spline.c[:, j], spline.k)) for j in range(3)]
    poly = PPoly(np.stack([piece.c for piece in pieces], axis=-1), pieces[0].x)
    rot = None
    if orientations is not None:
        rot = RotationSpline(times, _rotations(orientations, times.size))
    return Waypoints(name, poly, poly.derivative(), duration, rot)


_CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")


def from_csv(file: str | os.PathLike, *, ends: str = "rest") -> Path:
    """A :func:`waypoints` path from a CSV file.

    4 or 8 columns, comma-separated, an optional header line naming them in this
    order, blank lines and lines starting with ``#`` skipped. Errors name the
    file, line and column: wrong column count, text that is not a number, NaN or
    infinity, times that do not increase, quaternions not of unit norm (to
    :data:`QUATERNION_TOL`; accepted ones are normalised).

    Parameters
    ----------
    file : str or os.PathLike
        A file with columns t (s), x, y, z (m) and optionally qx, qy, qz, qw (a
        unit quaternion, scalar last, base frame).
    ends : {"rest", "free"}
        End conditions, as in :func:`waypoints`.

    Returns
    -------
    Path
    """
    if not isinstance(file, (str, bytes, os.PathLike)):
        raise InvalidInputError(f"file must be a path (str or os.PathLike), not {type(file).__name__}")
    shown = os.fsdecode(os.fspath(file))
    try:
        with open(file, newline="", encoding="utf-8-sig") as fh:
            lines = list(csv.reader(fh))
    except OSError as exc:
        raise InvalidInputError(f"path file {shown!r} cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise InvalidInputError(f"path file {shown!r} is not UTF-8 text: {exc}") from None
    rows, numbers, width = [], [], None
    for number, fields in enumerate(lines, start=1):
        cells = [c.strip() for c in fields]
        if not cells or all(c == "" for c in cells) or cells[0].startswith("#"):
            continue
        if width is None and not _is_number(cells[0]):
            names = tuple(c.lower() for c in cells)
            if names not in (_CSV_COLUMNS[:4], _CSV_COLUMNS):
                raise InvalidInputError(
                    f"{shown}, line {number}: header {cells} is not 't,x,y,z' or 't,x,y,z,qx,qy,qz,qw'"
                )
            width = len(names)
            continue
        if width is None:
            width = len(cells)
            if width not in (4, 8):
                raise InvalidInputError(
                    f"{shown}, line {number}: {width} columns; expected 4 "
                    f"(t, x, y, z) or 8 (t, x, y, z, qx, qy, qz, qw)"
                )
        if len(cells) != width:
            raise InvalidInputError(
                f"{shown}, line {number}: {len(cells)} columns; expected {width} like the lines before"
            )
        values = []
        for col, cell in zip(_CSV_COLUMNS, cells):
            try:
                v = float(cell)
            except ValueError:
                raise InvalidInputError(
                    f"{shown}, line {number}, column {col}: {cell!r} is not a number"
                ) from None
            if not np.isfinite(v):
                raise InvalidInputError(f"{shown}, line {number}, column {col}: {cell} is not finite")
            values.append(v)
        rows.append(values)
        numbers.append(number)
    if len(rows) < 2:
        raise InvalidInputError(f"{shown}: {len(rows)} data lines; a path needs at least 2")
    table = np.array(rows)
    steps = np.diff(table[:, 0])
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InvalidInputError(
            f"{shown}, line {numbers[k]}: t = {table[k, 0]:g} s does not come "
            f"after t = {table[k - 1, 0]:g} s (line {numbers[k - 1]}): times "
            f"must increase"
        )
    quats = None
    if width == 8:
        quats = table[:, 4:]
        norms = np.linalg.norm(quats, axis=1)
        bad = np.flatnonzero(~(np.abs(norms - 1) <= QUATERNION_TOL))
        if bad.size:
            k = int(bad[0])
            raise InvalidInputError(
                f"{shown}, line {numbers[k]}: quaternion (qx, qy, qz, qw) = "
                f"{quats[k].tolist()} has norm {norms[k]:.9g}, not 1 (to "
                f"{QUATERNION_TOL:g})"
            )
        quats = quats / norms[:, None]
    name = os.path.basename(shown)
    return waypoints(table[:, 0], table[:, 1:4], quats, ends=ends, name=name)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


# ---- your own functions ------------------------------------------------------------------


class FunctionPath(Path):
    """A path from vectorised callables, from :func:`from_functions`."""

    def __init__(self, name, duration, p, v, R=None, w=None):
        self._init(name, duration)
        self._set(_p=p, _v=v, _R=R, _w=w)

    def _has_local_orientation(self) -> bool:
        return self._R is not None

    def _local(self, t, rotations):
        p = _called(self._p, t, (t.size, 3), "position", self.name)
        v = _called(self._v, t, (t.size, 3), "velocity", self.name)
        R = w = None
        if rotations:
            R = _called(self._R, t, (t.size, 3, 3), "orientation", self.name)
            w = _called(self._w, t, (t.size, 3), "angular_velocity", self.name)
        return Sample(p, v, R, w)


def _called(f, t, shape, what, name):
    out = f(t)
    try:
        a = np.array(out, dtype=np.float64)  # a copy: plan() writes into the samples
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"path {name!r}: its {what} gave {type(out).__name__}, not an array of numbers"
        ) from None
    if a.shape != shape:
        raise InvalidInputError(f"path {name!r}: its {what} gave shape {a.shape}, expected {shape}")
    return a


def from_functions(
    position: Callable,
    velocity: Callable,
    duration: float,
    orientation=None,
    angular_velocity=None,
    *,
    name: str = "custom",
    check: bool = True,
) -> Path:
    """A path from your own vectorised functions of t.

    With ``check`` (default), each derivative is compared with central differences
    of its function at 41 times over [0, duration], and a mismatch above 1e-4 of
    the path's speed (plus the differences' own error) is refused, naming the time:
    an inconsistent velocity (zero, say) otherwise costs accuracy silently. For
    process pools the functions must pickle (module-level functions, not lambdas).

    Parameters
    ----------
    position : callable
        t (s), shape (K,), → positions (K, 3) in m.
    velocity : callable
        t → velocities (K, 3) in m/s.
    duration : float
        Duration (s).
    orientation : callable, optional
        t → tool rotations (K, 3, 3), base frame; give it with ``angular_velocity``.
    angular_velocity : callable, optional
        t → angular velocities (K, 3) in rad/s, base frame.
    name : str
        The path's name.
    check : bool
        Check the derivatives against central differences.

    Returns
    -------
    Path
    """
    T = _positive(duration, "duration", "s")
    for f, label in ((position, "position"), (velocity, "velocity")):
        if not callable(f):
            raise InvalidInputError(f"{label} must be a function of t, not {type(f).__name__}")
    if (orientation is None) != (angular_velocity is None):
        raise InvalidInputError("give orientation and angular_velocity together, or neither")
    for f, label in ((orientation, "orientation"), (angular_velocity, "angular_velocity")):
        if f is not None and not callable(f):
            raise InvalidInputError(f"{label} must be a function of t, not {type(f).__name__}")
    path = FunctionPath(name, T, position, velocity, orientation, angular_velocity)
    if check:
        _check_derivatives(path, T)
    return path


def _check_derivatives(path: FunctionPath, T: float) -> None:
    # Central differences with step d = 1e-5 T err by about d²|p'''|/6 + ε|p|/d: far below the
    # 1e-4 threshold (the first term is ~1e-9 of the speed for a path smooth on the scale
    # T/10) for any path that is smooth on the scale of T/100; a wrong velocity (zero, a
    # factor, a shift) is off by the order of the speed itself.
    t = np.linspace(0.0, T, 41)
    d = 1e-5 * T
    s = path._local(t, path.has_orientation)
    ahead = path._local(t + d, path.has_orientation)
    behind = path._local(t - d, path.has_orientation)
    fd = (ahead.position - behind.position) / (2 * d)
    speed = max(np.abs(fd).max(), np.abs(s.velocity).max(), 1e-300)
    scale = max(np.abs(s.position).max(), 1.0)
    tol = 1e-4 * speed + 1e-13 * scale / d  # 1e-13: ~450 ε, the rounding of p(t ± d)
    bad = np.abs(s.velocity - fd).max(axis=1)
    if not np.all(np.isfinite(bad)):
        raise InvalidInputError(f"path {path.name!r}: position or velocity is not finite on [0, {T:g}] s")
    if bad.max() > tol:
        k = int(np.argmax(bad))
        raise InvalidInputError(
            f"path {path.name!r}: velocity does not match the derivative of position: at t = "
            f"{t[k]:g} s velocity gives {np.round(s.velocity[k], 9).tolist()} m/s, central "
            f"differences of position {np.round(fd[k], 9).tolist()} m/s (off by {bad.max():.3g}, "
            f"tolerance {tol:.3g}); check=False to skip"
        )
    if s.orientation is not None:
        R = s.orientation
        off = np.abs(np.einsum("kji,kjl->kil", R, R) - np.eye(3)).max()
        if (
            not np.isfinite(off)
            or off > _ROTATION_TOL
            or np.any(np.abs(np.linalg.det(R) - 1) > _ROTATION_TOL)
        ):
            raise InvalidInputError(
                f"path {path.name!r}: orientation gives matrices that are not "
                f"rotations (orthonormal with det 1 to {_ROTATION_TOL:g})"
            )
        W = np.einsum("kij,klj->kil", (ahead.orientation - behind.orientation) / (2 * d), R)
        w_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        rate = max(np.abs(w_fd).max(), np.abs(s.angular_velocity).max(), 1e-300)
        bad = np.abs(s.angular_velocity - w_fd).max(axis=1)
        tol = 1e-4 * rate + 1e-13 / d
        if bad.max() > tol:
            k = int(np.argmax(bad))
            raise InvalidInputError(
                f"path {path.name!r}: angular_velocity does not match the orientation's rate "
                f"(Ṙ Rᵀ, base frame): at t = {t[k]:g} s it gives "
                f"{np.round(s.angular_velocity[k], 9).tolist()} rad/s, central differences "
                f"{np.round(w_fd[k], 9).tolist()} rad/s; check=False to skip"
            )
