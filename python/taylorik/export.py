"""Sending a trajectory to a robot: ROS 2 JointTrajectory messages as dicts and YAML.

PyYAML is not a dependency: the message has a fixed, simple structure, so a small
emitter writes it (block mappings, block sequences of mappings, flow sequences of
numbers, double-quoted strings). Floats are written by ``repr`` (they read back
exactly) with a decimal point always in the mantissa: YAML 1.1 readers such as
PyYAML, which ``ros2 topic pub`` uses, take ``1e-05`` for a string but
``1.0e-05`` for a float.
"""

from __future__ import annotations

import json
import os

import numpy as np

from .errors import InvalidInputError
from .result import Result, atomic_write

__all__ = ["joint_trajectory", "write_yaml", "yaml_text"]

NANOSECONDS = 1_000_000_000


def _duration(t: float) -> dict:
    """The builtin_interfaces/Duration of t seconds (t ≥ 0), rounded to the nanosecond."""
    sec, nanosec = divmod(int(round(t * NANOSECONDS)), NANOSECONDS)
    return {"sec": int(sec), "nanosec": int(nanosec)}


def joint_trajectory(result: Result, *, stride: int = 1, accelerations: bool = False) -> dict:
    """A result as a ROS 2 JointTrajectory dict: see :meth:`taylorik.Result.to_joint_trajectory`.

    Parameters
    ----------
    result : Result
        The run.
    stride : int
        Every stride-th sample (the last one always).
    accelerations : bool
        Also the accelerations (rad/s² or m/s²).

    Returns
    -------
    dict
    """
    if isinstance(stride, bool) or not isinstance(stride, (int, np.integer)) or stride < 1:
        raise InvalidInputError(f"stride = {stride!r}: must be an integer >= 1 (every stride-th sample)")
    n = len(result.t)
    if n == 0:
        raise InvalidInputError("the result has no samples")
    rows = np.arange(0, n, int(stride))
    if rows[-1] != n - 1:
        rows = np.append(rows, n - 1)  # the end of the motion is always sent
    arrays = {"positions": result.q}
    if result.qdot is not None:
        arrays["velocities"] = result.qdot
        if accelerations:
            arrays["accelerations"] = result.qddot
    elif accelerations:
        raise InvalidInputError("accelerations need the result's qdot, which it does not have")
    for key, a in arrays.items():
        bad = np.flatnonzero(~np.isfinite(a[rows]).all(axis=1))
        if bad.size:
            k = int(rows[bad[0]])
            raise InvalidInputError(
                f"the result's {key} are not finite at row {k} (t = "
                f"{result.t[k]:g} s): a failed run's rows cannot be sent to a robot"
            )
    picked = {key: a[rows].tolist() for key, a in arrays.items()}
    points = []
    for i, k in enumerate(rows):
        point = {key: values[i] for key, values in picked.items()}
        point["time_from_start"] = _duration(float(result.t[k]))
        points.append(point)
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(result._names()),
        "points": points,
    }


# ---- a small YAML emitter ----------------------------------------------------------------


def _float(v: float) -> str:
    if not np.isfinite(v):
        raise InvalidInputError(f"{v} cannot be sent: values must be finite")
    text = repr(float(v))
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        text = f"{mantissa}e{exponent}"  # repr signs the exponent: 1.0e-05, 1.0e+20
    return text


def _scalar(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _float(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=True)  # a JSON string is a YAML double-quoted scalar
    raise TypeError(f"cannot write {type(v).__name__} to YAML")


def _is_scalar(v) -> bool:
    return isinstance(v, (bool, int, float, str, np.integer, np.floating))


def _emit(mapping: dict, indent: int, out: list[str]) -> None:
    pad = " " * indent
    for key, value in mapping.items():
        if _is_scalar(value):
            out.append(f"{pad}{key}: {_scalar(value)}")
        elif isinstance(value, dict):
            out.append(f"{pad}{key}:")
            _emit(value, indent + 2, out)
        elif isinstance(value, list) and all(_is_scalar(v) for v in value):
            out.append(f"{pad}{key}: [{', '.join(_scalar(v) for v in value)}]")
        elif isinstance(value, list) and all(isinstance(v, dict) for v in value):
            out.append(f"{pad}{key}:")
            for item in value:
                lines: list[str] = []
                _emit(item, indent + 2, lines)
                if lines:
                    lines[0] = f"{pad}- {lines[0][indent + 2 :]}"
                else:
                    lines = [f"{pad}- {{}}"]
                out.extend(lines)
        else:
            raise TypeError(f"cannot write {key!r} ({type(value).__name__}) to YAML")


def yaml_text(data: dict, comment: str = "") -> str:
    """``data`` as YAML text.

    Parameters
    ----------
    data : dict
        Nested dicts, lists of numbers or of dicts, scalars.
    comment : str
        Lines written first, as YAML comments.

    Returns
    -------
    str
    """
    out = [f"# {line}" for line in comment.splitlines()]
    _emit(data, 0, out)
    return "\n".join(out) + "\n"


def write_yaml(path: str | os.PathLike, data: dict, comment: str = "") -> None:
    """Write :func:`yaml_text` to ``path`` atomically (the old file stays if it fails).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    data, comment
        As in :func:`yaml_text`.
    """
    text = yaml_text(data, comment)
    with atomic_write(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
