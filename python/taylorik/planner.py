"""plan(): the front door. Samples the path, runs the native recurrence, wraps the result."""

from __future__ import annotations

import contextlib
import functools
import contextvars
import math
import os
import threading
import warnings
from fractions import Fraction

import numpy as np

from . import _core
from .errors import DivergenceError, InvalidInputError, JointLimitError, SingularityError, TrackingWarning
from .objectives import Custom
from .paths import Path
from .result import Result
from .robot import Robot, as_vector, check_backend, check_radians

__all__ = [
    "plan",
    "plan_samples",
    "Formula",
    "formula",
    "parse_axes",
    "PositionTask",
    "PoseTask",
    "Stepper",
    "make_options",
]

PositionTask = _core.PositionTask
PoseTask = _core.PoseTask


class Formula(_core.Formula):
    """An s-step formula q_{k+1} = Σ c_j q_{k−j} + J⁺(b σ ṗ_k − h e_k) as data.

    Given as ints and fractions.Fraction, the formula keeps its coefficients
    exactly (``exact``); floats are checked to rounding relative to their size.
    Its ``order``, ``convergent_h`` interval and ``spectral_radius(h)`` are derived.

    Parameters
    ----------
    name : str
        The formula's name (``Result.scheme``).
    c : sequence of int, Fraction or float
        Coefficients c_0 … c_{s−1} of the past values, 1 to 16 numbers summing to 1.
    b : int, Fraction or float
        Weight of the velocity term.
    """

    def __init__(self, name: str, c, b):
        if not isinstance(name, str):
            raise InvalidInputError(f"name must be a str, not {type(name).__name__}")
        if isinstance(c, (str, bytes)) or np.iscomplexobj(c):
            raise InvalidInputError(f"c must be a sequence of real numbers, not {c!r}")
        try:
            items = list(c)
        except TypeError:
            raise InvalidInputError(f"c must be a sequence of real numbers, not {c!r}") from None
        if all(_is_rational(v) for v in [*items, b]):
            pairs = [_pair(Fraction(v), f"c[{j}]") for j, v in enumerate(items)]
            super().__init__(name, pairs, _pair(Fraction(b), "b"))
            return
        try:
            coefficients = [float(v) for v in items]
            weight = float(b)
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"c must be a sequence of real numbers and b a number, got c = {c!r}, b = {b!r}"
            ) from None
        super().__init__(name, coefficients, weight)


def _is_rational(v) -> bool:
    return isinstance(v, (int, np.integer, Fraction)) and not isinstance(v, bool)


def _pair(v: Fraction, what: str) -> tuple[int, int]:
    if max(abs(v.numerator), v.denominator) >= 2**53:  # beyond it num/den is not exact in double
        raise InvalidInputError(f"{what} = {v}: numerator and denominator must be below 2**53")
    return v.numerator, v.denominator


def formula(scheme) -> _core.Formula:
    """The Formula for ``scheme``.

    Parameters
    ----------
    scheme : str or Formula
        A built-in name (taylorik.formulas.names(): "euler" is Eq. 6, "taylor"
        Eq. 8) or a Formula.

    Returns
    -------
    Formula
    """
    if isinstance(scheme, _core.Formula):
        return scheme
    if not isinstance(scheme, str):
        raise InvalidInputError(f"scheme must be a formula name or a Formula, not {scheme!r}")
    return _formula_by_name(scheme)


@functools.lru_cache(maxsize=64)
def _formula_by_name(name: str) -> _core.Formula:
    """A built-in Formula, made once: a Formula is immutable, and making one is a call into the bindings."""
    return _core.Formula.by_name(name)


def parse_axes(axes) -> tuple[int, ...]:
    """Task axes from ``"xy"``, ``("x", "z")`` or ``(0, 1, 2)`` to a tuple of 0/1/2.

    Parameters
    ----------
    axes : str, int or sequence
        1 to 3 distinct axes out of x, y, z (letters or 0, 1, 2).

    Returns
    -------
    tuple of int
    """
    try:
        items = [axes] if isinstance(axes, (int, np.integer)) else list(axes)
    except TypeError:
        raise InvalidInputError(f"axes = {axes!r}: give 1 to 3 distinct axes out of x, y, z") from None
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


def _number(value, name: str, unit: str, *, positive: bool = False, minimum: float | None = None) -> float:
    if (
        type(value) is float
        and math.isfinite(value)
        and (value > 0 or not positive)
        and (minimum is None or value >= minimum)
    ):
        return value  # the usual case, without the checks' numpy calls (plan() makes some ten)
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()  # a 0-d array, e.g. from arithmetic on numpy scalars
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a real number ({unit}), not {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise InvalidInputError(f"{name} = {value} {unit}: must be finite")
    if positive and not v > 0:
        raise InvalidInputError(f"{name} = {value} {unit}: must be > 0")
    if minimum is not None and v < minimum:
        raise InvalidInputError(f"{name} = {value} {unit}: must be >= {minimum}")
    return v


@functools.lru_cache(maxsize=1)
def _available_bytes() -> float:
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return float("inf")


#: Peak bytes per sample of plan(), in doubles: t and the error norm (2), the
#: path's positions and velocities with their anchored and task-axis copies
#: (4 × 3 + 2m), the core's q, q̇ and error and the tip (2 dof + 2m), and the path
#: evaluation's temporaries (about 5). PUMA560, 3 axes: 43 doubles, 344 B.
def _peak_doubles_per_sample(dof: int, m: int) -> int:
    return 2 + 12 + 2 * m + 2 * dof + 2 * m + 5  # m: task rows (an upper bound for pose tasks)


def _check_memory(rows: float, dof: int, m: int, what) -> None:
    """InvalidInputError when ``rows`` samples would not fit in memory; ``what()`` names the settings."""
    need = rows * _peak_doubles_per_sample(dof, m) * 8.0
    have = _available_bytes()
    if need > have:
        raise InvalidInputError(
            f"{what()} gives {rows:.4g} samples, which would need about {need / 2**30:.4g} GiB, "
            f"more than this machine's {have / 2**30:.4g} GiB: raise sigma or shorten the duration"
        )


class _Sampled(np.ndarray):
    """Samples plan() made itself (fresh, referenced nowhere else): plan_samples keeps them as they are.

    Any other array is copied, so that a Result never changes when its caller later
    writes into the array it passed; a copy of plan()'s own samples would only cost
    time (a fresh array of some 100 kB faults its pages in again).
    """


def _samples(array, name: str, rows: int | None, m: int) -> np.ndarray:
    if type(array) is _Sampled and array.dtype == np.float64 and array.flags.c_contiguous:
        array = array.view(np.ndarray)
        if array.ndim == 2 and array.shape[1] == m and (rows is None or array.shape[0] == rows):
            return array
    try:
        a = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be an array of numbers: {exc}") from None
    if a.ndim != 2 or a.shape[1] != m or (rows is not None and a.shape[0] != rows):
        want = f"({rows if rows is not None else 'N+1'}, {m})"
        raise InvalidInputError(
            f"{name} has shape {a.shape}; expected {want}: a row per sample, a column per task axis"
        )
    # A copy, not a view: the Result keeps it, and must not change when the
    # caller later writes into their array. The core checks the values. Onto
    # memory kept from freed arrays: a fresh one faults its pages in again.
    out = _core.empty_rows(a.shape[0], m)
    np.copyto(out, a)
    return out


def make_options(
    robot: Robot,
    sigma,
    h,
    scheme="taylor",
    task=None,
    *,
    damping: float = 0.0,
    singular_threshold: float = 1e-4,
    check_h: bool = True,
    max_error_growth: float = 1.0,
    max_joint_step: float = np.pi,
    backend: str = "onepass",
    startup: str = "rk4",
    objectives=(),
) -> _core.PlanOptions:
    """The core's option struct for these settings, validated by the core.

    The core checks the ranges (PlanOptions::validate); here only what Python
    alone sees (types).

    Parameters
    ----------
    robot : Robot
        The arm.
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h (dimensionless).
    scheme : str or Formula
        The formula (:func:`formula`).
    task : PositionTask or PoseTask, optional
        Default PositionTask("xyz").
    damping : float
        λ (m) ≥ 0. With λ > 0, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ (damped least squares) and the run
        carries on through singularities; with λ = 0 it stops at one.
    singular_threshold : float
        Smallest singular value of the task Jacobian (m/rad) below which an undamped run
        stops with SingularityError.
    check_h : bool
        False to allow an h outside the formula's convergent interval.
    max_error_growth : float
        Divergence guard: the run stops with DivergenceError once ‖e_k‖ exceeds
        ‖e_0‖ + max_error_growth (m).
    max_joint_step : float
        Divergence guard: the run stops once a joint moves more than this in one step
        (rad or m).
    backend : {"onepass", "kdl"}
        Kinematics by taylorik's one-pass solver or by KDL's solvers.
    startup : {"rk4", "euler"}
        The first s−1 steps, as in :func:`plan_samples`.
    objectives : sequence
        Eq. 3's null-space objectives (taylorik.objectives).

    Returns
    -------
    taylorik._core.PlanOptions
    """
    o = _core.PlanOptions()
    o.sigma = _number(sigma, "sigma", "s")
    o.h = _number(h, "h", "")
    o.formula = formula(scheme)
    o.task = PositionTask("xyz") if task is None else _task(task)
    o.damping = _number(damping, "damping", "m")
    o.singular_threshold = _number(singular_threshold, "singular_threshold", "m/rad")
    o.check_h = bool(check_h)
    o.max_error_growth = _number(max_error_growth, "max_error_growth", "m")
    o.max_joint_step = _number(max_joint_step, "max_joint_step", "rad or m")
    o.backend = _BACKENDS[check_backend(backend)]
    if startup not in ("euler", "rk4"):
        raise InvalidInputError(f"startup = {startup!r}: accepted are 'euler' (Eq. 9) and 'rk4'")
    o.startup = _STARTUPS[startup]
    o.objectives = _objectives(objectives, robot.dof)
    o.validate(robot._core)
    return o


#: The core's enums by name (pybind11 builds __members__ afresh at each use).
_BACKENDS = dict(_core.Backend.__members__)
_STARTUPS = dict(_core.Startup.__members__)


def _objectives(objectives, dof: int) -> list:
    if isinstance(objectives, (_core.Objective, Custom)):
        objectives = [objectives]
    out = []
    for i, obj in enumerate(objectives or ()):
        if isinstance(obj, Custom):
            out.append(obj._bind(dof))
        elif isinstance(obj, _core.Objective):
            out.append(obj)
        else:
            raise InvalidInputError(f"objectives[{i}] is {obj!r}, not a taylorik.objectives objective")
    return out


@functools.lru_cache(maxsize=64)
def _task_axes(task: _core.Task) -> tuple[int, ...]:
    """task.position_axes, read once per task (immutable; reading it is a call into the bindings)."""
    return tuple(task.position_axes)


@functools.lru_cache(maxsize=16)
def _position_task(letters: str) -> _core.Task:
    """PositionTask(letters), made once: a task is immutable, and making one is a call into the bindings."""
    return PositionTask(letters)


def _task(task) -> _core.Task:
    if not isinstance(task, _core.Task):
        raise InvalidInputError(f"task must be a taylorik.PositionTask or taylorik.PoseTask, not {task!r}")
    return task


def _letters(axes) -> str:
    return "".join("xyz"[a] for a in parse_axes(axes))


def _rotations(array, rows: int) -> np.ndarray:
    try:
        a = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"orientation must be an array of numbers: {exc}") from None
    if a.shape != (rows, 3, 3):
        raise InvalidInputError(
            f"orientation has shape {a.shape}; expected ({rows}, 3, 3): a rotation matrix per sample"
        )
    return np.array(a.reshape(rows, 9), order="C", copy=True)


def plan_samples(
    robot: Robot,
    desired,
    velocity,
    q0,
    sigma: float,
    h: float = 0.2,
    scheme="taylor",
    *,
    axes=None,
    task=None,
    orientation=None,
    angular_velocity=None,
    damping: float = 0.0,
    singular_threshold: float = 1e-4,
    check_h: bool = True,
    max_error_growth: float = 1.0,
    max_joint_step: float = np.pi,
    backend: str = "onepass",
    startup: str = "rk4",
    objectives=(),
    start_up=None,
) -> Result:
    """Run the recurrence on a sampled path.

    q_{k+1} = Σ c_j q_{k−j} + J⁺(bσṗ_k − h e_k) + bσ(I − J⁺J)u_k, with row k of
    every sample array at time kσ.

    Parameters
    ----------
    robot : Robot
        The arm.
    desired : array_like, shape (N+1, p)
        Desired positions p_k (m), a column per position row of the task (a
        PositionTask's axes; x, y, z for a PoseTask).
    velocity : array_like, shape (N+1, p)
        Desired velocities ṗ_k (m/s).
    q0 : array_like, shape (dof,)
        Initial joints (rad or m).
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h (dimensionless; Euler 0 < h < 2, Taylor 0 < h < 2/3).
    scheme : str or Formula
        The formula (:func:`formula`).
    axes : str or sequence, optional
        Shorthand for ``PositionTask(axes)``; default "xyz".
    task : PositionTask or PoseTask, optional
        Default ``PositionTask(axes)``.
    orientation : array_like, shape (N+1, 3, 3), optional
        Desired tool rotations in the base frame, for pose tasks.
    angular_velocity : array_like, shape (N+1, 3), optional
        Desired angular velocities (rad/s) in the base frame, for pose tasks.
    damping : float
        λ (m) ≥ 0. With λ > 0, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ (damped least squares) and the run
        carries on through singularities; with λ = 0 it stops at one.
    singular_threshold : float
        Smallest singular value of the task Jacobian (m/rad) below which an undamped run
        stops with SingularityError.
    check_h : bool
        False to allow an h outside the formula's convergent interval.
    max_error_growth : float
        Divergence guard: the run stops with DivergenceError once ‖e_k‖ exceeds
        ‖e_0‖ + max_error_growth (m).
    max_joint_step : float
        Divergence guard: the run stops once a joint moves more than this in one step
        (rad or m).
    backend : {"onepass", "kdl"}
        Kinematics by taylorik's one-pass solver or by KDL's solvers.
    startup : {"rk4", "euler"}
        The first s−1 steps by "rk4" (Runge-Kutta on Eq. 4, which keeps the
        formula's order for paths that start with a non-zero acceleration) or
        "euler" (the paper's Eq. 9, which there leaves an O(σ²) error near t = 0;
        on the paper's cusped paths the two agree).
    objectives : sequence
        Eq. 3's null-space objectives (taylorik.objectives), whose velocities u add up.
    start_up : array_like, shape (s−1, dof), optional
        Rows q_1 … q_{s−1} (rad or m) to use instead of the start-up steps
        (plan()'s "refined" start-up gives them from a finer run).

    Returns
    -------
    Result
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a taylorik.Robot, not {type(robot).__name__}")
    if task is not None and axes is not None:
        raise InvalidInputError("give task or axes, not both (axes is shorthand for PositionTask(axes))")
    if task is None:
        task = _position_task(_letters(("x", "y", "z") if axes is None else axes))
    task = _task(task)
    q0 = as_vector(q0, robot.dof, "q0")
    check_radians(robot, q0, "q0")
    return _run(
        robot,
        desired,
        velocity,
        q0,
        sigma,
        h,
        scheme,
        task,
        orientation,
        angular_velocity,
        None,
        damping=damping,
        singular_threshold=singular_threshold,
        check_h=check_h,
        max_error_growth=max_error_growth,
        max_joint_step=max_joint_step,
        backend=backend,
        startup=startup,
        objectives=objectives,
        start_up=start_up,
    )


def _run(
    robot: Robot,
    desired,
    velocity,
    q0: np.ndarray,
    sigma,
    h,
    scheme,
    task,
    orientation,
    angular_velocity,
    t: np.ndarray | None,
    *,
    objectives,
    start_up,
    **settings,
) -> Result:
    """plan_samples() after its checks of robot, task and q0 (plan() has made those already).

    ``t``: the sample times, or None to make them (rows · σ); ``settings``: make_options'
    keywords (damping, singular_threshold, check_h, max_error_growth, max_joint_step,
    backend, startup).
    """
    # this run's own record of what each Custom's fn did wrong: concurrent runs may share one
    problems: list[dict] = []
    if isinstance(objectives, (Custom, _core.Objective)):
        objectives = [objectives]
    try:
        objectives = [] if objectives is None else list(objectives)  # a tuple, a list, an array…
    except TypeError:
        raise InvalidInputError(
            f"objectives = {objectives!r}: give a taylorik.objectives objective or a sequence of them"
        ) from None
    objectives = [x._bind(robot.dof, problems) if isinstance(x, Custom) else x for x in objectives]
    o = _options(robot, objectives, sigma=sigma, h=h, scheme=scheme, task=task, **settings)
    p = task.position_rows
    desired = _samples(desired, "desired", None, p)
    velocity = _samples(velocity, "velocity", desired.shape[0], p)
    rows = desired.shape[0]
    rotation = omega = None
    if task.needs_rotation:
        if orientation is None or angular_velocity is None:
            raise InvalidInputError(
                f"task {task.name} needs orientation (N+1, 3, 3) and angular_velocity (N+1, 3) samples"
            )
        rotation = _rotations(orientation, rows)
        omega = _samples(angular_velocity, "angular_velocity", rows, 3)
    elif orientation is not None or angular_velocity is not None:
        raise InvalidInputError(
            f"task {task.name} has no orientation rows: pass no orientation or angular_velocity"
        )
    if not math.isfinite((rows - 1) * o.sigma):
        raise InvalidInputError(
            f"sigma = {o.sigma} s over {rows} samples spans a time that overflows: give a sigma in seconds"
        )
    if t is None:
        t = np.arange(rows, dtype=np.float64) * o.sigma
    f = o.formula

    bound = o.objectives if objectives else []  # (reading o.objectives converts the whole list)
    obstacles = [obj for obj in bound if isinstance(obj, _core.Obstacles)]

    def clearance(q):
        if not obstacles:
            return None, None
        c = np.min([obs.clearances(robot, q) for obs in obstacles], axis=0)
        k = int(np.nanargmin(c)) if np.isfinite(c).any() else 0
        return float(c[k]), float(t[k])

    # the Result's fields that do not depend on the run, gathered before it: the core's loop
    # leaves the caches cold, and each of these is a call into the bindings
    fixed = dict(
        axes=tuple(task.position_axes),
        scheme=f.name,
        sigma=o.sigma,
        h=o.h,
        task=task.name,
        orientation_rows=task.rows - p,
        objectives=tuple(obj.name for obj in bound),
        **_robot_fields(robot),
    )

    def wrap(arrays) -> Result:
        n = arrays["q"].shape[0]
        min_clearance, min_clearance_time = clearance(arrays["q"])
        return Result(
            t=t[:n],
            q=arrays["q"],
            desired=desired[:n],
            velocity=velocity[:n],
            # the tip, desired + e_k's position rows, and ‖e_k‖: the core makes both after a
            # run, in its result's block (a partial result has the tip only)
            actual=arrays["actual"],
            error=arrays["error"],
            min_singular_value=float(arrays["min_singular_value"]),
            min_singular_time=float(arrays["min_singular_step"]) * o.sigma,
            qdot=arrays["qdot"],
            min_clearance=min_clearance,
            min_clearance_time=min_clearance_time,
            _error_norm=arrays.get("error_norm"),
            **fixed,
        )

    try:
        arrays = _core.plan(
            robot._core,
            desired,
            velocity,
            rotation,
            omega,
            q0,
            o,
            interruptible=threading.current_thread() is threading.main_thread(),
            start_up=None if start_up is None else _start_rows(start_up, f.steps - 1, robot.dof),
        )
    except (DivergenceError, SingularityError, JointLimitError, KeyboardInterrupt) as exc:
        # the rows computed before the run stopped, as a Result
        if hasattr(exc, "partial_arrays"):
            exc.partial = wrap(exc.partial_arrays)
            del exc.partial_arrays
        for c in problems:  # what a Python function did wrong, in the message itself
            if c["problem"]:
                exc.args = (f"{exc.args[0] if exc.args else exc}: {c['problem']}",) + exc.args[1:]
                exc.objective = c["name"]  # plan() adds no path hints to an objective's failure
                break
        raise
    return wrap(arrays)


_OPTIONS: dict = {}


def _options(robot: Robot, objectives: list, **settings) -> _core.PlanOptions:
    """make_options(robot, objectives=objectives, **settings), validated once per robot and settings.

    A run only reads its options, so runs without objectives and with the same settings share
    one (plan() in a sweep or a benchmark loop makes a dozen calls into the bindings less); a run
    with objectives (whose Custom functions are bound per run) gets its own.
    """
    key = None
    if not objectives:
        values = tuple(sorted(settings.items(), key=lambda item: item[0]))  # plan()'s order or plan_samples'
        # with the settings' types: False == 0.0, but make_options refuses a bool where a number goes
        key = (robot._xml, robot.base, robot.tip, values, tuple(type(v) for _, v in values))
        try:
            o = _OPTIONS.get(key)
        except TypeError:  # an unhashable setting (an array): no sharing
            o, key = None, None
        if o is not None:
            return o
    o = make_options(robot, objectives=objectives, **settings)
    if key is not None:
        if len(_OPTIONS) >= 32:
            _OPTIONS.clear()
        _OPTIONS[key] = o
    return o


def _start_rows(start_up, rows: int, dof: int) -> np.ndarray:
    try:
        a = np.ascontiguousarray(start_up, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"start_up must be an array of numbers: {exc}") from None
    if a.shape != (rows, dof):
        raise InvalidInputError(
            f"start_up has shape {a.shape}; expected ({rows}, {dof}): q_1 … q_s−1, a row per start-up step"
        )
    return a


#: The "refined" start-up runs the formula on a grid this many times finer over
#: the start-up interval: its own rk4 start-up error, O((σ/16)⁴), is 16⁴ = 65536
#: times smaller than rk4's at σ, which leaves the formula's order visible down
#: to its rounding floor (docs/formulas.md, "The start-up").
REFINE = 16


def _refined_start_up(robot, path, q0, sigma, h, f, kwargs) -> np.ndarray | None:
    """q_1 … q_{s−1} for a formula of s > 1 past values, from a run REFINE times finer."""
    if f.steps == 1:
        return None
    with _no_tracking_warning():  # the run it starts says so, if it comes to that
        fine = plan(
            robot,
            path,
            q0,
            sigma / REFINE,
            h,
            f,
            duration=(f.steps - 1) * sigma + 0.5 * sigma / REFINE,
            **{**kwargs, "startup": "rk4"},
        )
    return fine.q[REFINE : REFINE * f.steps : REFINE]


def plan(
    robot: Robot,
    path: Path,
    q0,
    sigma: float | None = None,
    h: float | None = None,
    scheme=None,
    *,
    axes=None,
    task=None,
    duration: float | None = None,
    anchor: bool = True,
    tol: float | None = None,
    damping: float = 0.0,
    singular_threshold: float = 1e-4,
    check_h: bool = True,
    max_error_growth: float = 1.0,
    max_joint_step: float = np.pi,
    backend: str = "onepass",
    startup: str | None = None,
    objectives=(),
) -> Result:
    """Plan a joint trajectory that makes the tip of ``robot`` follow ``path``.

    Runs q_{k+1} = Σ c_j q_{k−j} + J⁺(q_k)(b σ ṗ_k − h e_k) (paper Eq. 8 for
    ``scheme="taylor"``, Eq. 6 for ``"euler"``, the first steps by Eq. 9 or a
    start-up that keeps the formula's order).

    Parameters
    ----------
    robot : Robot
        The arm.
    path : taylorik.paths.Path
        Desired tip path (m).
    q0 : array_like, shape (dof,)
        Initial joints (rad or m).
    sigma : float, optional
        Sampling time σ (s); default 0.01 s.
    h : float, optional
        Step length h (dimensionless; Euler 0 < h < 2, Taylor 0 < h < 2/3); default 0.2.
    scheme : str or Formula, optional
        The formula; default "taylor" (taylorik.formulas.names() lists the built-in ones).
    axes : str or sequence, optional
        Shorthand for ``PositionTask(axes)``, e.g. "xy"; default "xy" for a planar
        arm, else "xyz". Axes that leave out a coordinate in which the path moves
        are refused (``path.projected(axes)`` holds it on purpose), and so is a
        path with a point beyond the arm's reach bound (the sum of its link lengths).
    task : PositionTask or PoseTask, optional
        What the tip must do: ``PositionTask(axes)``, ``PoseTask()`` (the full
        pose: the path's orientation when it has one, else the tool's orientation
        at q0, held) or ``PoseTask(free_axis="z")`` (position and the tool z
        axis's direction).
    duration : float, optional
        Time span (s); default the path's duration. When it is not a whole number
        of σ the run goes on to the next sample after it.
    anchor : bool
        Shift the path so it starts at the tip's position at q0, and turn a path's
        orientation so it starts at the tool's (R(t) R(0)ᵀ R_tool; its angular
        velocity is kept); else the path's own coordinates and orientations.
    tol : float, optional
        Tolerance mode (m): the run's maximum tip error must be at most tol;
        whatever of scheme, h and sigma is left out is chosen (taylorik.tolerance)
        at the least cost, and ``res.tolerance_runs`` lists the runs it took. When
        no built-in formula reaches tol, ToleranceError says the best error reached.
    damping : float
        λ (m) ≥ 0. With λ > 0, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ (damped least squares) and the run
        carries on through singularities; with λ = 0 it stops at one.
    singular_threshold : float
        Smallest singular value of the task Jacobian (m/rad) below which an undamped run
        stops with SingularityError.
    check_h : bool
        False to allow an h outside the formula's convergent interval.
    max_error_growth : float
        Divergence guard: the run stops with DivergenceError once ‖e_k‖ exceeds
        ‖e_0‖ + max_error_growth (m).
    max_joint_step : float
        Divergence guard: the run stops once a joint moves more than this in one step
        (rad or m).
    backend : {"onepass", "kdl"}
        Kinematics by taylorik's one-pass solver or by KDL's solvers.
    startup : {"euler", "rk4", "refined"}, optional
        The first s−1 steps by "euler" (the paper's Eq. 9), "rk4" (Runge-Kutta on
        Eq. 4, see :func:`plan_samples`) or "refined" (the formula itself on a grid
        16 times finer over the start-up interval, then every 16th value); default
        rk4 for formulas of order up to 4, refined above, where rk4's O(σ⁴)
        start-up error would cap the order (docs/formulas.md).
    objectives : sequence
        Eq. 3's null-space objectives (taylorik.objectives).

    Returns
    -------
    Result
        The run: joints, desired and actual tip positions, errors (m).

    Raises
    ------
    InvalidInputError
        A bad argument; the message names it and what is accepted.
    SingularityError, DivergenceError, JointLimitError
        The run stopped; ``exc.partial`` holds its rows so far.
    """
    options = dict(
        damping=damping,
        singular_threshold=singular_threshold,
        check_h=check_h,
        max_error_growth=max_error_growth,
        max_joint_step=max_joint_step,
        backend=backend,
        startup=startup,
        objectives=objectives,
    )
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a taylorik.Robot, not {type(robot).__name__}")
    if not isinstance(path, Path):
        raise InvalidInputError(f"path must be a taylorik.paths.Path, not {type(path).__name__}")
    if task is not None and axes is not None:
        raise InvalidInputError("give task or axes, not both (axes is shorthand for PositionTask(axes))")
    q0 = as_vector(q0, robot.dof, "q0")
    check_radians(robot, q0, "q0")
    duration = path.duration if duration is None else _number(duration, "duration", "s", positive=True)
    if tol is not None:
        from .tolerance import plan_to_tolerance

        with _no_tracking_warning():  # its trial runs: ToleranceError reports on them
            res = plan_to_tolerance(
                plan,
                robot,
                path,
                q0,
                tol,
                sigma=sigma,
                scheme=scheme,
                h=h,
                duration=duration,
                axes=axes,
                task=task,
                anchor=anchor,
                **options,
            )
        return res
    sigma = 0.01 if sigma is None else sigma
    h = 0.2 if h is None else h
    scheme = "taylor" if scheme is None else scheme
    sigma = _number(sigma, "sigma", "s", positive=True)
    if task is None:
        planar = axes is None and _is_planar(robot, q0)
        letters = ("xy" if planar else "xyz") if axes is None else _letters(axes)
        task = _position_task(letters)
    task = _task(task)
    f = formula(scheme)
    steps = duration / sigma - 1e-9  # steps to the last sample at or just after the duration
    steps = math.ceil(steps) if math.isfinite(steps) else steps
    _check_memory(steps + 1, robot.dof, task.rows, lambda: f"duration = {duration} s with sigma = {sigma} s")
    if steps < f.steps:
        raise InvalidInputError(
            f"duration = {duration} s with sigma = {sigma} s gives {int(steps)} steps; formula "
            f"'{f.name}' needs at least {f.steps} (its {f.steps - 1} start-up steps and one "
            f"of its own): lengthen the duration or shorten sigma"
        )

    t = np.arange(int(steps) + 1, dtype=np.float64) * sigma
    with np.errstate(all="ignore"):  # an overflowing path shows up as non-finite samples below
        s = path.sample(t, orientation=task.needs_rotation)  # fresh arrays: written in place below
    position, velocity = s.position, s.velocity
    for name, a in (("position", position), ("velocity", velocity)):
        if not (isinstance(a, np.ndarray) and a.shape == (t.size, 3)):
            raise InvalidInputError(
                f"path {path.name!r}: its {name} gave shape "
                f"{getattr(a, 'shape', type(a).__name__)}, expected ({t.size}, 3)"
            )
    if not (position.dtype == np.float64 and position.flags.c_contiguous and position.flags.writeable):
        position = np.array(position, dtype=np.float64, order="C")  # a caller's path's own kind of array
    cols = list(_task_axes(task))
    # the anchoring shift (row 0, the path's start, onto the tip at q0), each coordinate's range
    # and the farthest distance, in one pass
    tip = robot._core.pose(q0, "onepass")[:3, 3] if anchor else None
    lo, hi, far = _core.shift_and_bound(position, tip, cols)
    orientation = omega = None
    if task.needs_rotation:
        tool = robot.pose(q0)[:3, :3]
        if s.orientation is not None:
            orientation, omega = s.orientation, s.angular_velocity
            if anchor:  # the path's rotation from its start, applied from the tool's orientation at
                # q0: R_d(t) = R(t) R(0)ᵀ R_tool; ω_d = Ṙ_d R_dᵀ = ω unchanged
                orientation = orientation @ (orientation[0].T @ tool)
        else:  # a path without orientation: hold the tool's orientation at q0
            orientation = np.broadcast_to(tool, (t.size, 3, 3))
            omega = np.zeros((t.size, 3))
    _check_axes(path, lo, hi, cols)
    reach = _reach(robot)
    _check_reach(path, position, cols, t, far, reach)
    everything = position
    if cols != [0, 1, 2]:
        position, velocity = position[:, cols], velocity[:, cols]
    startup = options.pop("startup", None)
    if startup is None:  # rk4 keeps orders up to 4 (docs/formulas.md, "The start-up")
        startup = "refined" if f.order > 4 else "rk4"
    if startup == "refined":
        options["start_up"] = _refined_start_up(
            robot, path, q0, sigma, h, f, dict(task=task, anchor=anchor, **options)
        )
    elif startup in ("euler", "rk4"):
        options["startup"] = startup
    else:
        raise InvalidInputError(
            f"startup = {startup!r}: accepted are 'euler' (Eq. 9), 'rk4' and 'refined' (or None: "
            f"rk4 for formulas of order up to 4, refined above)"
        )
    try:
        res = _run(
            robot,
            position.view(_Sampled),
            velocity.view(_Sampled),
            q0,
            sigma,
            h,
            f,
            task,
            orientation,
            omega,
            t,
            **{"startup": "rk4", "start_up": None, **options},
        )
    except DivergenceError as exc:  # the core's message says what blew up; add why it may have
        if getattr(exc, "objective", None):  # a Custom objective's own failure, named already
            raise
        exc.args = (
            f"{exc.args[0] if exc.args else exc}{_divergence_hint(robot, q0, task, far, reach, sigma, h)}",
        ) + exc.args[1:]
        raise
    _warn_if_lost(
        res, everything, cols, orientation, robot, q0, task, far, reach, sigma, h, options["damping"]
    )
    return res


#: plan() warns (TrackingWarning) when the tip error exceeds this fraction of the path's
#: extent on the task axes, and 1 mm: a run that has lost its path, not the scheme's error.
TRACKING_LOST_FRACTION = 0.1


_QUIET: contextvars.ContextVar[bool] = contextvars.ContextVar("taylorik_no_tracking_warning", default=False)


@contextlib.contextmanager
def _no_tracking_warning():
    """No TrackingWarning from the runs inside.

    Per thread and task (a ContextVar), not through the process-wide warning filters.
    """
    token = _QUIET.set(True)
    try:
        yield
    finally:
        _QUIET.reset(token)


def _growth(e: np.ndarray) -> np.ndarray:
    """How far each e_k has risen above the smallest e_j before it (j ≤ k)."""
    with np.errstate(invalid="ignore"):
        return e - np.minimum.accumulate(e)


def _rotation_range(orientation) -> float:
    """The largest angle (rad) of R_d,k away from R_d,0; 0 without orientations."""
    if orientation is None or len(orientation) == 0:
        return 0.0
    R = np.asarray(orientation)
    cos = (np.einsum("ij,kij->k", R[0], R) - 1.0) / 2.0  # tr(R_0ᵀ R_k) = Σ_ij R0_ij Rk_ij
    return float(np.arccos(np.clip(cos, -1.0, 1.0)).max())


def _warn_if_lost(
    res: Result,
    position: np.ndarray,
    cols: list[int],
    orientation,
    robot,
    q0,
    task,
    far,
    reach,
    sigma,
    h,
    damping,
) -> None:
    """TrackingWarning when ``res``'s error has risen above its lowest so far by a tenth of the path's size.

    At least 1 mm; for a pose task's orientation rows, a tenth of the path's turn and at least
    1 mrad.
    """
    if _QUIET.get() or not len(res.t):
        return
    # a rise is at most the largest error, and every limit at least 1 mm (1 mrad): the usual run,
    # far below, costs nothing more (the rise below takes 50 µs for 10,001 samples)
    if not (res.max_error > 1e-3 or (res.max_orientation_error or 0.0) > 1e-3):
        return
    extent = float(np.ptp(position[:, cols], axis=0).max())
    limit = max(TRACKING_LOST_FRACTION * extent, 1e-3)
    # the rise above the lowest error so far: a run that starts off its path (anchor=False) is
    # pulled onto it, and has lost it only if the error rises again
    rise = _growth(res.error_norm)
    what = f"the tip error rose {np.nanmax(rise):.4g} m above its lowest so far, past " + (
        f"a tenth of the path's {extent:.3g} m extent" if limit > 1e-3 else "1 mm"
    )
    lost, e, unit = rise > limit, res.error_norm, "m"
    if not lost.any() and res.orientation_rows:
        turn = _rotation_range(orientation)
        limit_r = max(TRACKING_LOST_FRACTION * turn, 1e-3)
        e = np.linalg.norm(res.error[:, res.error.shape[1] - res.orientation_rows :], axis=1)
        rise = _growth(e)
        lost, unit = rise > limit_r, "rad"
        what = f"the orientation error rose {np.nanmax(rise):.4g} rad above its lowest so far, past " + (
            f"a tenth of the path's {turn:.3g} rad turn" if limit_r > 1e-3 else "1 mrad"
        )
    if not lost.any():
        return
    first, worst = int(np.argmax(lost)), int(np.nanargmax(e))
    causes = []
    if res.objectives:
        causes.append(
            f"the objectives {', '.join(res.objectives)} (a limit objective that relaxes gives the task up)"
        )
    if res.limit_violations:
        causes.append(f"joints leaving their limits: {', '.join(res.limit_violations)}")
    if damping > 0:
        causes.append(f"damping = {damping:g} m trades accuracy for passing near singularities")
    hint = _divergence_hint(robot, q0, task, far, reach, sigma, h)
    if causes:
        hint = hint.replace("Likely causes:\n", "Likely causes:\n" + "".join(f"  - {c}\n" for c in causes), 1)
    warnings.warn(
        TrackingWarning(
            f"the run lost its path: {what} at t = {res.t[first]:.4g} s, and reached "
            f"{e[worst]:.4g} {unit} at t = {res.t[worst]:.4g} s. The result is returned as it is{hint}"
        ),
        stacklevel=3,
    )


#: A coordinate the task leaves out may vary by this much (m): rounding in placed paths.
AXIS_MOTION_TOL = 1e-9


def _check_axes(path: Path, lo, hi, cols: list[int]) -> None:
    """Refuse a task that leaves out a base coordinate in which the path moves.

    ``lo``, ``hi``: each coordinate's smallest and largest finite value (m; non-finite rows
    are the core's to name).
    """
    for a in range(3):
        if a not in cols and hi[a] - lo[a] > AXIS_MOTION_TOL:
            letters, name = "".join("xyz"[c] for c in cols), "xyz"[a]
            raise InvalidInputError(
                f"axes = {letters!r} leaves out {name}, in which path {path.name!r} moves by "
                f"{hi[a] - lo[a]:.4g} m (from {lo[a]:.6g} to {hi[a]:.6g} m): the plan would ignore that "
                f"motion. Add {name} to the axes, or hold it on purpose with path.projected({letters!r})"
            )


_FACTS: dict = {}


def _chain_facts(robot: Robot) -> tuple[float, tuple[str, ...]]:
    """(reach bound in m, each joint's unit "rad" or "m"), cached per URDF text and chain.

    The reach bound is the sum of the distances between consecutive frame origins
    along the chain (robot.link_positions) at q = 0, plus each prismatic joint's
    largest |limit|: no tip position is farther from the base origin (triangle
    inequality; a revolute joint keeps the distance between its frames). A joint is
    prismatic when moving it by 1 changes one of those distances.
    """
    key = (robot._xml, robot.base, robot.tip)
    if key not in _FACTS:
        if len(_FACTS) > 64:
            _FACTS.clear()
        q = np.zeros(robot.dof)
        lengths = np.linalg.norm(np.diff(robot.link_positions(q), axis=0), axis=1)
        reach, units = float(lengths.sum()), []
        for j in range(robot.dof):
            q[j] = 1.0
            moved = np.linalg.norm(np.diff(robot.link_positions(q), axis=0), axis=1)
            q[j] = 0.0
            prismatic = bool(np.abs(moved - lengths).max() > 1e-9)
            units.append("m" if prismatic else "rad")
            if prismatic:
                reach += max(abs(robot.lower[j]), abs(robot.upper[j]))
        _FACTS[key] = (reach, tuple(units))
    return _FACTS[key]


def _robot_fields(robot: Robot) -> dict:
    """A Result's fields from the robot (names, limits, units), gathered once per URDF text and chain.

    The limits are the robot's own read-only arrays, as its properties give them.
    """
    key = ("fields", robot._xml, robot.base, robot.tip)
    if key not in _FACTS:
        _FACTS[key] = dict(
            joint_names=robot.joint_names,
            lower=robot.lower,
            upper=robot.upper,
            max_velocity=robot.max_velocity,
            joint_units=_chain_facts(robot)[1],
        )
    return _FACTS[key]


def _is_planar(robot: Robot, q0: np.ndarray) -> bool:
    """robot.is_planar(q0), remembered for the last q0 of each URDF text and chain (plan()'s default axes)."""
    key = ("planar", robot._xml, robot.base, robot.tip)
    seen, at = _FACTS.get(key), q0.tobytes()
    if seen is None or seen[0] != at:
        seen = _FACTS[key] = (at, robot.is_planar(q0))
    return seen[1]


def _reach(robot: Robot) -> float:
    return _chain_facts(robot)[0]


def _check_reach(
    path: Path, position: np.ndarray, cols: list[int], t: np.ndarray, far: float, reach: float
) -> None:
    """InvalidInputError when the path point farthest on the task axes, ``far`` m away, is beyond reach."""
    if not far > reach:
        return
    with np.errstate(all="ignore"):  # which point: a distance per sample, only now
        d2 = np.einsum("ij,ij->i", position[:, cols], position[:, cols])
        k = int(np.argmax(np.where(np.isfinite(d2), d2, -1.0)))
    point = ", ".join(f"{v:.4g}" for v in position[k])
    raise InvalidInputError(
        f"path {path.name!r} is out of reach: its point at t = {t[k]:g} s, ({point}) m, is "
        f"{far:.4g} m from the base origin, beyond the arm's reach of {reach:.4g} m (the sum of "
        f"its link lengths): make the path smaller or move it towards the base"
    )


def _divergence_hint(
    robot: Robot, q0: np.ndarray, task, far: float, reach: float, sigma: float, h: float
) -> str:
    lines = []
    if np.isfinite(far) and np.isfinite(reach) and reach > 0:
        lines.append(
            f"the path comes to {far:.4g} m from the base, {100 * far / reach:.0f}% of the "
            f"arm's reach bound {reach:.4g} m: near the edge of the workspace the arm "
            f"stretches into a singular pose (make the path smaller or move it inwards)"
        )
    try:
        J = robot.jacobian(q0)
        rows = list(task.position_axes) + ([3, 4, 5] if task.needs_rotation else [])
        smallest = float(np.linalg.svd(J[rows], compute_uv=False).min())
        lines.append(
            f"the start: the task Jacobian's smallest singular value at q0 is "
            f"{smallest:.3g} m/rad (near 0: a singular start; bend the arm, or damping=)"
        )
    except Exception:  # a hint must never hide the error it explains
        pass
    big = np.abs(q0).max() if q0.size else 0.0
    if big > 2 * np.pi:
        lines.append(f"q0 has values up to {big:.4g} rad: given in degrees? (np.radians(q0))")
    lines.append(f"sigma = {sigma:g} s, h = {h:g}: a fast path may need a smaller sigma")
    return "\nLikely causes:\n" + "\n".join(f"  - {line}" for line in lines)


class Stepper(_core.Stepper):
    """The scheme one control tick at a time: the same step as :func:`plan`.

    ``step(p, pdot)`` (pose tasks: ``step(p, pdot, R, omega)``) takes the desired
    position (m) and velocity (m/s) at t_k on the task's position rows and returns
    q_{k+1}; keyword ``q_measured`` replaces q_k by measured joints (closed loop),
    ``next`` gives the sample at t_{k+1} (needed while ``in_startup`` with
    ``startup="rk4"``), ``out`` an array to write q_{k+1} into. A failed step
    raises SingularityError or DivergenceError; later steps raise until
    ``reset(q0)``. ``error`` (e_k), ``status``, ``steps``, ``q``,
    ``min_singular_value`` report the state.

    Parameters
    ----------
    robot : Robot
        The arm.
    q0 : array_like, shape (dof,)
        Initial joints (rad or m).
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h (dimensionless).
    scheme : str or Formula
        The formula (:func:`formula`).
    task : PositionTask or PoseTask, optional
        Default PositionTask("xyz").
    **options
        The options of :func:`plan_samples` (damping, singular_threshold, check_h,
        max_error_growth, max_joint_step, backend, startup, objectives).
    """

    def __init__(
        self, robot: Robot, q0, sigma: float = 0.01, h: float = 0.2, scheme="taylor", *, task=None, **options
    ):
        if not isinstance(robot, Robot):
            raise InvalidInputError(f"robot must be a taylorik.Robot, not {type(robot).__name__}")
        q0 = as_vector(q0, robot.dof, "q0")
        check_radians(robot, q0, "q0")
        super().__init__(robot._core, q0, make_options(robot, sigma, h, scheme, task, **options))
        self.robot = robot

    def reset(self, q0) -> None:
        """Start again from q0: step count, history, singularity watch and status cleared.

        Parameters
        ----------
        q0 : array_like, shape (dof,)
            Initial joints (rad or m; more than 2π outside a joint's limits is refused).
        """
        q0 = as_vector(q0, self.robot.dof, "q0")
        check_radians(self.robot, q0, "q0")
        super().reset(q0)
