"""taylorik: high-precision motion planning for redundant robot arms.

The pseudo-inverse scheme discretised by Euler (error O(σ²)) and by the
5-step Taylor-type formula (error O(σ⁴)), on a C++ core (Eigen, KDL, urdfdom).
"""

from . import html, objectives, paths
from .errors import (
    DivergenceError,
    InvalidInputError,
    JointLimitError,
    SingularityError,
    TaylorIKError,
    TrackingWarning,
    URDFError,
    URDFNotFoundError,
)
from .planner import Formula, PoseTask, PositionTask, Stepper, formula, plan, plan_samples
from .result import Result
from .robot import BUNDLED_ROBOTS, Robot, load_robot
from .sweeps import Case, Summary, sweep

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("taylorik")  # pyproject.toml's, the one place it is written
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "BUNDLED_ROBOTS",
    "Case",
    "DivergenceError",
    "Formula",
    "InvalidInputError",
    "JointLimitError",
    "PoseTask",
    "PositionTask",
    "Result",
    "Robot",
    "SingularityError",
    "Stepper",
    "Summary",
    "TaylorIKError",
    "TrackingWarning",
    "URDFError",
    "URDFNotFoundError",
    "formula",
    "html",
    "load_robot",
    "objectives",
    "paths",
    "plan",
    "plan_samples",
    "sweep",
]
