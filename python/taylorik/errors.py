"""Exceptions of taylorik.

Every error raised on purpose is a TaylorIKError; those caused by a bad input
are ValueErrors too.
"""

__all__ = [
    "TaylorIKError",
    "InvalidInputError",
    "URDFError",
    "URDFNotFoundError",
    "SingularityError",
    "DivergenceError",
    "JointLimitError",
    "TrackingWarning",
]


class TaylorIKError(Exception):
    """Root of every error taylorik raises on purpose."""


class InvalidInputError(TaylorIKError, ValueError):
    """A parameter is outside what is accepted; the message names it and the accepted range."""


class URDFError(InvalidInputError):
    """A URDF could not be read or does not describe a usable chain."""


class URDFNotFoundError(URDFError, FileNotFoundError):
    """The URDF file does not exist or cannot be read."""


class SingularityError(TaylorIKError):
    """The task Jacobian became singular in an undamped run.

    Attributes
    ----------
    step : int
        The step k at which it happened.
    time : float
        Its time kσ (s).
    q : numpy.ndarray
        The joints q_k (rad or m).
    value : float
        The task Jacobian's smallest singular value there (m/rad on position rows);
        not set by a Stepper.
    partial : taylorik.Result
        From plan(): the run's rows 0 … step.
    """


class DivergenceError(TaylorIKError):
    """The recurrence blew up.

    Attributes
    ----------
    step : int
        The first bad step.
    partial : taylorik.Result
        From plan(): the run's rows 0 … step.
    """


class JointLimitError(TaylorIKError):
    """A joint limit and the task could not both hold.

    Raised by ``JointLimits()`` with ``infeasible="stop"``; the message names the
    joint and the time.

    Attributes
    ----------
    step : int
        The step at which it happened.
    partial : taylorik.Result
        From plan(): the run's rows 0 … step.
    """


class TrackingWarning(UserWarning):
    """A run that finished but lost its path.

    plan() warns (the result is returned as it is) when the tip error rises above its
    lowest value so far by more than TRACKING_LOST_FRACTION (0.1) of the path's extent
    on the task axes, and by at least 1 mm (for a pose task's orientation rows: a tenth
    of the path's largest turn, at least 1 mrad). The scheme's own error at a σ that
    suits the path is far smaller, so such a run has most often left the arm's real
    workspace (the reach check's bound, the sum of the link lengths, is looser), met a
    joint limit or a singularity, or given the task up to an objective, or its σ is too
    coarse for the path. The message says when, how far, and the likely causes.
    ``taylorik plan`` writes its files and exits with status 2.
    """
