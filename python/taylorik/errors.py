"""Exceptions of taylorik. Every error raised on purpose is a TaylorIKError;
those caused by a bad input are ValueErrors too."""

__all__ = [
    "TaylorIKError",
    "InvalidInputError",
    "URDFError",
    "URDFNotFoundError",
    "SingularityError",
    "DivergenceError",
    "JointLimitError",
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

    Attributes: ``step`` (k), ``time`` (kσ, s), ``q`` (q_k), ``value`` (its
    smallest singular value)."""


class DivergenceError(TaylorIKError):
    """The recurrence blew up. ``step`` is the first bad step and ``partial``
    the :class:`taylorik.Result` of rows 0 … step."""


class JointLimitError(TaylorIKError):
    """A joint limit and the task could not both hold (``JointLimits()`` with
    ``infeasible="stop"``): the message names the joint and the time; ``step``
    is the step and ``partial`` the :class:`taylorik.Result` of rows 0 … step."""
