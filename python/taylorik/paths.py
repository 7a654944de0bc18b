"""Desired end-effector paths, vectorised over time.

A path is a planar shape s(φ) (m, in the base x-y plane) traversed with the
smooth time warp φ(t) = 2π sin²(πt / 2T), which starts and ends at rest at
t = 0 and t = T (the period, s).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable

import numpy as np

from .errors import InvalidInputError

__all__ = ["Path", "tricuspid", "astroid", "circle"]

Shape = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Path:
    """A shape and its derivative, both mapping phases φ (rad, shape (K,)) to
    points (K, 3) in metres; ``period`` is T in seconds. The built-in shapes
    are module-level functions bound with functools.partial, so their paths
    pickle (for process pools and Dask)."""

    name: str
    shape: Shape
    dshape: Shape
    period: float = 10.0

    def __post_init__(self):
        if isinstance(self.period, bool) or not isinstance(self.period, (int, float, np.integer, np.floating)):
            raise InvalidInputError(f"period must be a real number (s), not {self.period!r}")
        if not (np.isfinite(self.period) and self.period > 0):
            raise InvalidInputError(f"period = {self.period} s: must be finite and > 0")

    def phase(self, t) -> tuple[np.ndarray, np.ndarray]:
        """φ(t) (rad) and φ̇(t) (rad/s) of the time warp."""
        t = np.asarray(t, dtype=np.float64)
        T = self.period
        phi = 2 * np.pi * np.sin(np.pi * t / (2 * T)) ** 2
        dphi = (np.pi**2 / T) * np.sin(np.pi * t / T)
        return phi, dphi

    def position(self, t) -> np.ndarray:
        """Points p(t) (K, 3), m, not anchored (the shape's own coordinates)."""
        phi, _ = self.phase(t)
        return self.shape(np.atleast_1d(phi))

    def velocity(self, t) -> np.ndarray:
        """Velocities ṗ(t) (K, 3), m/s."""
        phi, dphi = self.phase(t)
        return self.dshape(np.atleast_1d(phi)) * np.atleast_1d(dphi)[:, None]


def _planar(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([x, y, np.zeros_like(x)], axis=1)


def _size(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number (m), not {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise InvalidInputError(f"{name} = {value} m: must be finite and > 0")
    return float(value)


def _tricuspid(p, a):
    return _planar(a * (2 * np.cos(p) + np.cos(2 * p)), a * (2 * np.sin(p) - np.sin(2 * p)))


def _dtricuspid(p, a):
    return _planar(a * (-2 * np.sin(p) - 2 * np.sin(2 * p)), a * (2 * np.cos(p) - 2 * np.cos(2 * p)))


def _astroid(p, a):
    return _planar(a * np.cos(p) ** 3, a * np.sin(p) ** 3)


def _dastroid(p, a):
    return _planar(-3 * a * np.cos(p) ** 2 * np.sin(p), 3 * a * np.sin(p) ** 2 * np.cos(p))


def _circle(p, r):
    return _planar(r * np.cos(p), r * np.sin(p))


def _dcircle(p, r):
    return _planar(-r * np.sin(p), r * np.cos(p))


def tricuspid(a: float = 0.5, period: float = 10.0) -> Path:
    """Deltoid x = a(2cos φ + cos 2φ), y = a(2sin φ − sin 2φ); a in m."""
    a = _size(a, "a")
    return Path(f"tricuspid(a={a:g})", partial(_tricuspid, a=a), partial(_dtricuspid, a=a), period)


def astroid(a: float = 0.15, period: float = 10.0) -> Path:
    """Four-cusp hypocycloid x = a cos³φ, y = a sin³φ; a in m."""
    a = _size(a, "a")
    return Path(f"astroid(a={a:g})", partial(_astroid, a=a), partial(_dastroid, a=a), period)


def circle(radius: float = 0.1, period: float = 10.0) -> Path:
    """Circle x = r cos φ, y = r sin φ; r in m."""
    r = _size(radius, "radius")
    return Path(f"circle(radius={r:g})", partial(_circle, r=r), partial(_dcircle, r=r), period)
