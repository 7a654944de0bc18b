"""plan(): the front door. Samples the path, runs the native recurrence, wraps the result."""

from __future__ import annotations

import os

import numpy as np

from . import _core
from .errors import DivergenceError, InvalidInputError
from .paths import Path
from .result import Result
from .robot import Robot, as_vector

__all__ = ["plan", "Formula", "formula", "parse_axes"]

Formula = _core.Formula


def formula(scheme) -> Formula:
    """The Formula for ``scheme``: ``"euler"`` (Eq. 6), ``"taylor"`` (Eq. 8) or a Formula."""
    if isinstance(scheme, Formula):
        return scheme
    if not isinstance(scheme, str):
        raise InvalidInputError(f"scheme must be 'euler', 'taylor' or a Formula, not {scheme!r}")
    return Formula.by_name(scheme)


def parse_axes(axes) -> tuple[int, ...]:
    """Task axes from ``"xy"``, ``("x", "z")`` or ``(0, 1, 2)`` to a tuple of 0/1/2."""
    items = list(axes) if not isinstance(axes, int) else [axes]
    out = []
    for a in items:
        if isinstance(a, str) and a.lower() in ("x", "y", "z"):
            out.append("xyz".index(a.lower()))
        elif isinstance(a, (int, np.integer)) and not isinstance(a, bool) and 0 <= a <= 2:
            out.append(int(a))
        else:
            raise InvalidInputError(f"axes entry {a!r} is not one of 'x', 'y', 'z' (or 0, 1, 2)")
    if not out or len(set(out)) != len(out):
        raise InvalidInputError(f"axes = {axes!r}: give 1 to 3 distinct axes out of x, y, z")
    return tuple(out)


def _positive(value, name: str, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number ({unit}), not {value!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise InvalidInputError(f"{name} = {value} {unit}: must be finite and > 0")
    return v


def _available_bytes() -> float:
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return float("inf")


def plan(robot: Robot, path: Path, q0, sigma: float = 0.01, h: float = 0.2,
         scheme="taylor", *, axes=None, duration: float | None = None, anchor: bool = True,
         damping: float = 0.0, singular_threshold: float = 1e-4, check_h: bool = True,
         max_error_growth: float = 1.0, max_joint_step: float = np.pi) -> Result:
    """Plan a joint trajectory that makes the tip of ``robot`` follow ``path``.

    Runs q_{k+1} = Σ c_j q_{k−j} + J⁺(q_k)(b σ ṗ_k − h e_k) (paper Eq. 8 for
    ``scheme="taylor"``, Eq. 6 for ``"euler"``, the first steps by Eq. 9).

    robot: the arm. path: desired tip path (m). q0: initial joints (rad or m).
    sigma: sampling time σ (s). h: step length (Euler 0 < h < 2, Taylor 0 < h < 2/3).
    axes: task rows, e.g. "xy" (default "xy" for a planar arm, else "xyz").
    duration: time span (s), default the path's period. anchor: shift the path
    so it starts at the tip's position at q0 (else the path's own coordinates).
    damping: λ (m) > 0 for damped least squares through singularities.
    singular_threshold: smallest singular value (m/rad) at which an undamped run stops.
    check_h: refuse an h outside the formula's convergence interval.
    max_error_growth (m), max_joint_step (rad or m): divergence guards.
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a taylorik.Robot, not {type(robot).__name__}")
    if not isinstance(path, Path):
        raise InvalidInputError(f"path must be a taylorik.paths.Path, not {type(path).__name__}")
    f = formula(scheme)
    q0 = as_vector(q0, robot.dof, "q0")
    sigma = _positive(sigma, "sigma", "s")
    duration = path.period if duration is None else _positive(duration, "duration", "s")
    axes = parse_axes(("x", "y") if robot.is_planar(q0) else ("x", "y", "z")) if axes is None \
        else parse_axes(axes)
    m = len(axes)

    steps = duration / sigma
    if steps > 1e12:
        raise InvalidInputError(
            f"duration / sigma = {steps:.3g} steps is too many: raise sigma or shorten the duration")
    n_steps = int(np.floor(steps + 1e-9))
    if n_steps < f.steps:
        raise InvalidInputError(
            f"duration = {duration} s with sigma = {sigma} s gives {n_steps} steps; formula "
            f"'{f.name}' needs at least {f.steps} (its {f.steps - 1} Euler start-up steps and one "
            f"of its own): lengthen the duration or shorten sigma")
    rows = n_steps + 1
    need = rows * (robot.dof + 4 * m + 2) * 8.0
    if need > _available_bytes():
        raise InvalidInputError(
            f"duration = {duration} s with sigma = {sigma} s needs {rows} rows, about "
            f"{need / 2**30:.3g} GiB, more than this machine's {_available_bytes() / 2**30:.3g} GiB: "
            f"raise sigma or shorten the duration")

    t = np.arange(rows, dtype=np.float64) * sigma
    position = path.position(t)
    velocity = path.velocity(t)
    if anchor:
        position = position + (robot.position(q0) - path.shape(np.zeros(1))[0])
    desired = np.ascontiguousarray(position[:, axes])
    velocity = np.ascontiguousarray(velocity[:, axes])

    def wrap(arrays, n_rows):
        return Result(
            t=t[:n_rows], q=arrays["q"], desired=desired[:n_rows], velocity=velocity[:n_rows],
            actual=arrays["actual"], error=arrays["error"], axes=axes, scheme=f.name,
            sigma=sigma, h=float(h), joint_names=robot.joint_names,
            min_singular_value=float(arrays["min_singular_value"]),
            min_singular_time=float(arrays["min_singular_step"]) * sigma)

    try:
        arrays = _core.plan(robot._core, desired, velocity, q0, f, sigma, float(h), list(axes),
                            float(damping), float(singular_threshold), bool(check_h),
                            float(max_error_growth), float(max_joint_step))
    except DivergenceError as exc:
        part = exc.partial_arrays
        exc.partial = wrap(part, part["q"].shape[0])
        del exc.partial_arrays
        raise
    return wrap(arrays, rows)
