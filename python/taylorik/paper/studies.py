"""Convergence study: the maximum error over a grid of σ and its log-log slope."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InvalidInputError
from ..planner import formula, plan
from ..tolerance import rounding_floor

__all__ = [
    "Convergence",
    "convergence",
    "DEFAULT_SIGMAS",
    "PoseConvergence",
    "pose_convergence",
    "POSE_SIGMAS",
    "FAMILY_SIGMAS",
    "family_convergence",
    "plot_convergence",
    "plot_pose_convergence",
]

#: σ grid (s): halvings from 0.02 s, small enough to be in the asymptotic range
#: and large enough that Taylor's error stays above the rounding floor.
DEFAULT_SIGMAS = (0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625)


@dataclass(frozen=True)
class Convergence:
    """A convergence study: the maximum error at each σ and the fitted log-log slope.

    Attributes
    ----------
    label : str
        The study's name in figures.
    scheme : str
        The formula's name.
    h : float
        Step length h.
    sigmas : numpy.ndarray
        Sampling times σ (s), coarse to fine.
    max_errors : numpy.ndarray
        Maximum tip error at each σ (m).
    used : numpy.ndarray of bool
        The points in the fit.
    slope, intercept : float
        The fitted line log10(error / 1 m) = slope · log10(σ / 1 s) + intercept.
    order : int
        The formula's theoretical order.
    floor : float
        The rounding floor (m) of the task (taylorik.tolerance.rounding_floor; in a
        :func:`family_convergence`, the floor measured on the arm's grid).
    """

    label: str
    scheme: str
    h: float
    sigmas: np.ndarray
    max_errors: np.ndarray
    used: np.ndarray
    slope: float
    intercept: float
    order: int
    floor: float

    @property
    def follows_order(self) -> bool:
        """The fitted slope is within 0.5 of the formula's order.

        Not so, for instance, when the Euler start-up dominates (a path that starts
        with a non-zero acceleration: see plan(startup="rk4")).
        """
        return bool(abs(self.slope - self.order) <= 0.5)

    @property
    def local_slopes(self) -> np.ndarray:
        """Slopes between neighbouring σ in the fit, coarse to fine.

        A high-order formula's rise towards its order (its coarse σ are not yet
        asymptotic) and, near the rounding floor, its fall.
        """
        k = np.nonzero(self.used)[0]
        return _slopes(self.max_errors[k], self.sigmas[k])

    @property
    def approach(self) -> np.ndarray:
        """Slopes between neighbouring σ from the coarsest to the end of the fit, coarse to fine.

        How the slope rises to the order over the pre-asymptotic σ that a fit over the
        finest points (:func:`family_convergence`) leaves out.
        """
        end = int(np.nonzero(self.used)[0].max()) + 1 if self.used.any() else 0
        return _slopes(self.max_errors[:end], self.sigmas[:end])

    @property
    def excluded(self) -> np.ndarray:
        """σ values left out of the fit: at the rounding floor or, in a family study, pre-asymptotic."""
        return self.sigmas[~self.used]


def convergence(
    robot,
    path,
    q0,
    sigmas=DEFAULT_SIGMAS,
    h: float = 0.15,
    scheme="taylor",
    label: str = "",
    progress=None,
    **options,
) -> Convergence:
    """Run ``plan`` at every σ in ``sigmas`` and fit the slope of the maximum error against σ on log-log axes.

    Points below the rounding floor, or falling by less than the square root of
    the expected factor (σ_i/σ_{i-1})^order (the error has stopped following
    σ^order), are left out of the fit.

    Parameters
    ----------
    robot : Robot
        The arm.
    path : taylorik.paths.Path
        Desired tip path (m).
    q0 : array_like, shape (dof,)
        Initial joints (rad or m).
    sigmas : sequence of float
        Sampling times σ (s), at least two.
    h : float
        Step length h.
    scheme : str or Formula
        The formula.
    label : str
        The study's name; default the formula's.
    progress : callable, optional
        Called with a line of text per run.
    **options
        Further keyword arguments of :func:`taylorik.plan`.

    Returns
    -------
    Convergence
    """
    sigmas = np.array(sorted((float(s) for s in sigmas), reverse=True))
    if sigmas.size < 2 or not np.all(np.isfinite(sigmas)) or np.any(sigmas <= 0):
        raise InvalidInputError(f"sigmas = {sigmas!r}: give at least two finite values > 0 (s)")
    f = formula(scheme)
    errors = np.empty_like(sigmas)
    scale = 0.0
    for i, s in enumerate(sigmas):
        res = plan(robot, path, q0, sigma=s, h=h, scheme=f, **options)
        errors[i] = res.max_error
        scale = max(scale, float(np.abs(res.desired).max()))
        if progress:
            progress(f"{label or f.name}: sigma = {s:g} s, max error {errors[i]:.4e} m")
    floor = rounding_floor(scale)
    used = errors > floor
    for i in range(1, len(errors)):
        # Past the floor the error stops following σ^order: flag the first point
        # that falls by less than the square root of the factor theory expects.
        if errors[i] > errors[i - 1] * (sigmas[i] / sigmas[i - 1]) ** (f.order / 2):
            used[i:] = False
            break
    if used.sum() >= 2:
        slope, intercept = np.polyfit(np.log10(sigmas[used]), np.log10(errors[used]), 1)
    else:
        slope = intercept = float("nan")
    return Convergence(
        label or f.name,
        f.name,
        float(h),
        sigmas,
        errors,
        used,
        float(slope),
        float(intercept),
        f.order,
        floor,
    )


#: σ grid (s) of the formula-family study: steps of √2 from 0.02 s to 0.625 ms.
#: The higher orders reach their asymptotic slope only a factor 2-3 in σ above
#: the rounding floor (near σ = 1-3 ms), so the grid is twice as fine as
#: DEFAULT_SIGMAS there.
FAMILY_SIGMAS = tuple(0.02 / 2 ** (i / 2) for i in range(11))

#: The family fit: the finest FAMILY_FIT_POINTS σ whose errors stay above
#: FAMILY_FLOOR_MARGIN times the arm's measured floor.
FAMILY_FIT_POINTS = 3
FAMILY_FLOOR_MARGIN = 10.0


def family_convergence(setup, sigmas=FAMILY_SIGMAS, names=None, progress=None) -> list[Convergence]:
    """A convergence study of every built-in formula on a set-up, fitted in its asymptotic range.

    Each formula runs at its recommended h (taylorik.formulas.optimal_h) with plan()'s
    default start-up. Its slope is fitted over the finest :data:`FAMILY_FIT_POINTS` σ
    whose errors exceed :data:`FAMILY_FLOOR_MARGIN` times the measured floor, the
    smallest error any formula reaches on the grid, where the errors stop falling (a
    grid too short to reach it uses taylorik.tolerance.rounding_floor instead):
    the observed order of a convergence study is read from its finest points above
    the rounding noise, since the coarse σ of a high-order formula are not yet
    asymptotic (its local slopes, kept in the result, rise towards the order). At 10
    times the floor, rounding moves an error by at most 10%, a slope by at most 0.3
    over a step of √2 and much less over the fit.

    Parameters
    ----------
    setup : taylorik.paper.experiments.Setup
        The arm, path and q0.
    sigmas : sequence of float
        Sampling times σ (s).
    names : sequence of str, optional
        Some of the built-in formulas; default all.
    progress : callable, optional
        Called with a line of text per formula.

    Returns
    -------
    list of Convergence
        One per formula; ``floor`` is the measured floor (m), ``used`` the fitted σ.
    """
    from .. import formulas

    runs = []
    for name in names or formulas.names():
        f = formulas.get(name)
        h = formulas.optimal_h(f)[0]
        label = f"{setup.name}, {name}"
        runs.append(convergence(setup.robot, setup.path, setup.q0, sigmas, h=h, scheme=f, label=label))
    # The measured floor, if the grid reaches it: some formula's error stops falling (its
    # last slope below half its order); else the estimate of tolerance.rounding_floor
    # (a short grid's smallest error is no floor).
    flat = any(c.sigmas.size >= 2 and _slopes(c.max_errors, c.sigmas)[-1] < c.order / 2 for c in runs)
    floor = float(min(c.max_errors.min() for c in runs)) if flat else runs[0].floor
    out = [_fit_asymptotic(c, FAMILY_FLOOR_MARGIN * floor, floor) for c in runs]
    if progress:
        for c in out:
            progress(f"[formulas] {c.label}: slope {c.slope:.3f} over {c.used.sum()} points")
    return out


def _slopes(errors: np.ndarray, sigmas: np.ndarray) -> np.ndarray:
    """Log-log slopes between neighbouring (σ, error) points, coarse to fine."""
    return np.log(errors[:-1] / errors[1:]) / np.log(sigmas[:-1] / sigmas[1:])


def _fit_asymptotic(c: Convergence, threshold: float, floor: float) -> Convergence:
    """``c`` refitted over its finest FAMILY_FIT_POINTS σ with errors above ``threshold`` (m)."""
    above = c.max_errors > threshold
    # the range ends at the first σ whose error is not above the threshold
    end = int(np.argmin(above)) if not above.all() else len(above)
    used = np.zeros_like(above)
    used[max(0, end - FAMILY_FIT_POINTS) : end] = True
    if used.sum() >= 2:
        slope, intercept = np.polyfit(np.log10(c.sigmas[used]), np.log10(c.max_errors[used]), 1)
    else:
        slope = intercept = float("nan")
    return replace(c, used=used, slope=float(slope), intercept=float(intercept), floor=floor)


#: σ grid (s) of the pose-task study: the range over which the issue asks for slope 4.
POSE_SIGMAS = (0.02, 0.01, 0.005)


@dataclass(frozen=True)
class PoseConvergence:
    """Position and orientation maximum errors of a pose task over σ, with their fitted log-log slopes.

    Attributes
    ----------
    label : str
        The study's name in figures.
    sigmas : numpy.ndarray
        Sampling times σ (s), coarse to fine.
    position_errors : numpy.ndarray
        Maximum position error at each σ (m).
    orientation_errors : numpy.ndarray
        Maximum orientation error at each σ (rad).
    position_slope, orientation_slope : float
        The fitted log-log slopes.
    """

    label: str
    sigmas: np.ndarray
    position_errors: np.ndarray
    orientation_errors: np.ndarray
    position_slope: float
    orientation_slope: float


def pose_convergence(
    robot, path, q0, task, sigmas=POSE_SIGMAS, h: float = 0.3, scheme="taylor", label: str = "", **options
) -> PoseConvergence:
    """Run ``plan(task=task)`` at every σ and fit both errors' slopes.

    All points are fitted: the grid is meant to stay above the rounding floor.

    Parameters
    ----------
    robot : Robot
        The arm.
    path : taylorik.paths.Path
        Desired tip path (m).
    q0 : array_like, shape (dof,)
        Initial joints (rad or m).
    task : PoseTask
        The pose task.
    sigmas : sequence of float
        Sampling times σ (s).
    h : float
        Step length h.
    scheme : str or Formula
        The formula.
    label : str
        The study's name; default the task's.
    **options
        Further keyword arguments of :func:`taylorik.plan`.

    Returns
    -------
    PoseConvergence
    """
    sigmas = np.array(sorted((float(s) for s in sigmas), reverse=True))
    pos, rot = [], []
    for s in sigmas:
        res = plan(robot, path, q0, sigma=s, h=h, scheme=scheme, task=task, **options)
        pos.append(res.max_error)
        rot.append(res.max_orientation_error)
    pos, rot = np.array(pos), np.array(rot)
    slope = lambda e: float(np.polyfit(np.log10(sigmas), np.log10(e), 1)[0])  # noqa: E731
    return PoseConvergence(label or task.name, sigmas, pos, rot, slope(pos), slope(rot))


def plot_convergence(studies, title: str = ""):
    """Maximum error against σ on log-log axes, with reference lines ∝ σ², σ⁴ and σ^order.

    Parameters
    ----------
    studies : Convergence or sequence of Convergence
        The studies.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    studies = [studies] if hasattr(studies, "sigmas") else list(studies)
    fig = Figure(figsize=(6.5, 5), layout="constrained")
    ax = fig.add_subplot()
    markers = "osD^v<>"
    for i, st in enumerate(studies):
        (line,) = ax.loglog(
            st.sigmas,
            st.max_errors,
            marker=markers[i % 7],
            lw=1.2,
            label=f"{st.label} (slope {st.slope:.2f})",
        )
        if (~st.used).any():
            ax.loglog(
                st.sigmas[~st.used],
                st.max_errors[~st.used],
                marker=markers[i % 7],
                ls="none",
                mfc="white",
                color=line.get_color(),
            )
    s = np.array([min(st.sigmas.min() for st in studies), max(st.sigmas.max() for st in studies)])
    styles = (":", "--", "-.", (0, (1, 3)), (0, (5, 3, 1, 3)), (0, (3, 1)))
    for order, ls in zip(sorted({2, 4} | {st.order for st in studies}), styles):
        # through a point 4x above the largest-σ point of a study of that order
        match = [st for st in studies if st.order == order] or studies
        anchor = 4 * max(st.max_errors[np.argmax(st.sigmas)] for st in match)
        ax.loglog(
            s, anchor * (s / s[-1]) ** order, color="grey", ls=ls, lw=1, label=rf"$\propto\sigma^{order}$"
        )
    if any((~st.used).any() for st in studies):
        ax.plot(
            [],
            [],
            marker="o",
            ls="none",
            mfc="white",
            color="grey",
            label="open: left out of the fit (pre-asymptotic, or at the rounding floor)",
        )
    ax.set_xlabel(r"$\sigma$ (s)")
    ax.set_ylabel("maximum error (m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    if title:
        ax.set_title(title)
    return fig


def plot_pose_convergence(studies, title: str = ""):
    """Position (m) and orientation (rad) maximum errors of pose tasks against σ.

    Log-log, with a σ⁴ reference line.

    Parameters
    ----------
    studies : sequence of PoseConvergence
        The studies.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 5), layout="constrained")
    ax = fig.add_subplot()
    for st, marker in zip(studies, "osD^"):
        ax.loglog(
            st.sigmas,
            st.position_errors,
            marker=marker,
            lw=1.2,
            label=f"{st.label}: position, m (slope {st.position_slope:.2f})",
        )
        ax.loglog(
            st.sigmas,
            st.orientation_errors,
            marker=marker,
            lw=1.2,
            ls="-.",
            label=f"{st.label}: orientation, rad (slope {st.orientation_slope:.2f})",
        )
    s = np.array([min(st.sigmas.min() for st in studies), max(st.sigmas.max() for st in studies)])
    anchor = 4 * max(st.position_errors.max() for st in studies)
    ax.loglog(s, anchor * (s / s[-1]) ** 4, color="grey", ls="--", lw=1, label=r"$\propto\sigma^4$")
    ax.set_xlabel(r"$\sigma$ (s)")
    ax.set_ylabel("maximum error (m or rad)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    if title:
        ax.set_title(title)
    return fig
