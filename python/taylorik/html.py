"""Interactive web pages of runs and of the reproduction, drawn with Plotly.

A run's page shows the arm's motion in 3-D (links as segments between joint
origins, the desired and the actual tip path, obstacles) with play/pause and a
time slider, the error norm against time (log scale) and the joint angles and
velocities against time with their limits; a cursor in each time plot follows
the slider. The pages need no network and no server: Plotly's script is either
inlined (one self-contained file, about 5 MB) or written once as
``plotly.min.js`` beside the pages of a folder and shared by them.

Decimation (so that a long run stays small and plays smoothly): of the N+1
samples, the animation shows at most :data:`FRAMES` and each time curve at most
:data:`CURVE_POINTS`, chosen by :func:`decimate`: every s-th sample, s = ⌈N / (L − 1)⌉,
and the last one. The error curve also has the sample of the largest error, so
its peak is never decimated away.
"""

from __future__ import annotations

import base64
import functools
import json
import math
import os
import tempfile
from html import escape
from pathlib import Path

import numpy as np

from . import formulas
from .errors import InvalidInputError

__all__ = ["FRAMES", "CURVE_POINTS", "decimate", "write_run_page", "write_index", "check_target"]

#: At most this many frames in a page's animation.
FRAMES = 200
#: At most this many samples in each curve of the time plots (the error curve has one more: its peak).
CURVE_POINTS = 2000
#: The shared script's file name, beside the pages that use it.
PLOTLY_FILE = "plotly.min.js"
#: Real-time playback, but at most one frame every this many milliseconds, so that the
#: browser has the time to redraw the 3-D scene.
MIN_FRAME_MS = 40

DESIRED = dict(color="#d62728", width=3, dash="dash")
ACTUAL = dict(color="#1f77b4", width=2)
LIMIT = dict(color="#d62728", width=1, dash="dash")
CONFIG = {"displaylogo": False, "responsive": True}
#: The time plots' margins (px): wide enough for their tick labels and axis titles, so that
#: Plotly's automargin does not widen them after the first draw and draw the plot a second
#: time (needed at most 72 px left and 53 px below on the reproduction's pages; the second
#: draw cost 0.1-0.2 s of a run page's load in the tests' headless Chromium).
TIME_MARGIN = dict(l=80, r=20, t=50, b=60)
FAILED = ' class="failure"'


def decimate(count: int, limit: int) -> np.ndarray:
    """Indices of the samples kept of ``count`` (N + 1) samples.

    0, s, 2s, … with s = ⌈N / (limit − 1)⌉, and N. All of them when count ≤ limit.

    Parameters
    ----------
    count : int
        Samples, N + 1.
    limit : int
        At most this many kept (≥ 2).

    Returns
    -------
    numpy.ndarray of int
    """
    if count <= 0:
        return np.zeros(0, dtype=int)
    n = count - 1
    stride = max(1, math.ceil(n / (limit - 1)))
    kept = np.arange(0, count, stride)
    return kept if kept[-1] == n else np.append(kept, n)


def check_target(path) -> Path:
    """``path`` as a Path if a page can be written there.

    Its folder exists and takes a new file, and ``path`` is not a folder.

    Parameters
    ----------
    path : str or os.PathLike
        The page's file.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InvalidInputError
        Naming ``path``, before anything is computed.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInputError(f"path must be a file path (str or os.PathLike), not {type(path).__name__}")
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        raise InvalidInputError(f"path {str(target)!r} is a folder; give the page's file name")
    if not folder.is_dir():
        raise InvalidInputError(f"path {str(target)!r}: {str(folder)!r} is not an existing folder")
    try:
        with tempfile.TemporaryFile(dir=folder):  # can we write there at all?
            pass
    except OSError as exc:
        raise InvalidInputError(
            f"path {str(target)!r}: the folder cannot be written ({exc.strerror})"
        ) from None
    return target


# ---- one run -------------------------------------------------------------------------------


def write_run_page(
    result,
    robot,
    path,
    *,
    title: str | None = None,
    obstacles=(),
    failure=None,
    shared_script: bool = False,
) -> None:
    """Write ``result``'s page for ``robot`` to ``path``.

    Parameters
    ----------
    result, robot, path, title, obstacles, failure, shared_script
        As for :meth:`taylorik.Result.to_html`.
    """
    target = check_target(path)
    if robot.dof != result.q.shape[1]:
        raise InvalidInputError(
            f"robot has {robot.dof} joints but the result's q has {result.q.shape[1]} columns: not its arm"
        )
    spheres = _spheres(obstacles)
    stop = _failure(result, failure)
    frames = decimate(len(result.t), FRAMES)
    curve = decimate(len(result.t), CURVE_POINTS)
    figures = {
        "motion": _motion(result, robot, frames, curve, spheres),
        "error": _error(result, curve, stop),
        "joints": _joints(result, curve, stop),
    }
    times = result.t[frames]
    labels = [f"{t:.3g}" for t in times]
    data = {
        "frame_samples": frames.tolist(),
        "frame_times": times.tolist(),
        "frame_labels": labels,
        # real time, but at most one frame every MIN_FRAME_MS
        "frame_ms": MIN_FRAME_MS if len(frames) < 2 else max(MIN_FRAME_MS, 1000 * float(times[1] - times[0])),
        "curve_samples": curve.tolist(),
    }
    body = _run_header(result, robot, title, frames, stop) + "".join(
        f'<div id="{name}" class="plot"></div>\n' + (_player(labels) if name == "motion" else "")
        for name in figures
    )
    _write_page(target, title or _robot_name(robot), body, figures, data, shared_script)


def _player(labels: list[str]) -> str:
    """The motion's controls, plain HTML under its plot (see PLAYER); ``labels``, the frames' times."""
    return (
        '<div class="player"><button id="play" type="button">▶ Play</button>'
        '<button id="pause" type="button">❚❚ Pause</button>'
        f'<input id="frame" type="range" min="0" max="{len(labels) - 1}" value="0" aria-label="time">'
        f'<output id="time" for="frame">t = {escape(labels[0])} s</output></div>\n'
    )


def _spheres(obstacles) -> list[tuple[np.ndarray, float]]:
    """``obstacles`` as (centre (3,) m, radius m) pairs: from pairs, or Obstacles objectives."""
    out = []
    for i, item in enumerate(obstacles or ()):
        spheres = getattr(item, "spheres", None)
        pairs = spheres if spheres is not None else [item]
        for pair in pairs:
            try:
                centre, radius = pair
                c, r = np.asarray(centre, dtype=np.float64), float(radius)
            except (TypeError, ValueError):
                raise InvalidInputError(f"obstacles[{i}] must be (centre, radius), not {item!r}") from None
            if c.shape != (3,) or not (np.all(np.isfinite(c)) and np.isfinite(r) and r > 0):
                raise InvalidInputError(
                    f"obstacles[{i}]: the centre must be 3 finite numbers (m) and the radius > 0 (m)"
                )
            out.append((c, r))
    return out


def _failure(result, failure) -> tuple[float, str] | None:
    """Where and why the run stopped: (t in s, text), or None for a complete run.

    ``failure`` is the exception (a DivergenceError: its partial result ends at the
    failing step) or a text; without one, the first row with a non-finite q or q̇
    (what a failed row holds) marks it.
    """
    if failure is not None:
        text = str(failure).strip().splitlines()[0] if str(failure).strip() else type(failure).__name__
        when = getattr(failure, "time", None)
        return (float(when) if when is not None else float(result.t[-1]), text)
    rows = ~np.isfinite(result.q).all(axis=1)
    if result.qdot is not None:
        rows |= ~np.isfinite(result.qdot).all(axis=1)
    if rows.any():
        k = int(np.argmax(rows))
        return (float(result.t[k]), f"non-finite joint values from t = {result.t[k]:g} s")
    return None


def _robot_name(robot) -> str:
    return Path(robot.source).stem if robot.source else "URDF from text"


def _link_points(robot, q: np.ndarray) -> np.ndarray:
    """The joint origins (m) at q; NaN for a row that is not finite (a failed row): no arm drawn."""
    if not np.all(np.isfinite(q)):
        return np.full((len(robot.link_positions(np.zeros(robot.dof))), 3), np.nan)
    return robot.link_positions(q)


def _motion(result, robot, frames, curve, spheres):
    """The motion's figure as Plotly's JSON (see _joints)."""
    arms = [_link_points(robot, result.q[k]) for k in frames]
    tips = np.array([_link_points(robot, result.q[k])[-1] for k in curve])
    desired = tips.copy()  # the task's axes from the path; free axes (none in the task) the tip's
    desired[:, list(result.axes)] = result.desired[curve]

    traces = [
        dict(
            type="scatter3d",
            **_xyz(arms[0]),
            mode="lines+markers",
            line=dict(color="#333333", width=7),
            marker=dict(size=4, color="#333333"),
            name="arm (joint origins)",
            meta="arm",
        ),
        dict(type="scatter3d", **_xyz(desired), mode="lines", line=DESIRED, name="desired path"),
        dict(type="scatter3d", **_xyz(tips), mode="lines", line=ACTUAL, name="actual path"),
    ]
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    ball = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    for i, (c, r) in enumerate(spheres):
        x, y, z = (c[:, None, None] + r * ball)[[0, 1, 2]]
        traces.append(
            dict(
                type="surface",
                x=_typed(x),
                y=_typed(y),
                z=_typed(z),
                opacity=0.35,
                showscale=False,
                colorscale=[[0, "#ff7f0e"], [1, "#ff7f0e"]],
                name=f"obstacle {i + 1}",
                showlegend=True,
                hoverinfo="name",
            )
        )
    # fixed axes (an autorange would jump from frame to frame), equal scales, every axis at
    # least 40% of the widest so that a flat motion still shows depth
    stack = np.concatenate([*arms, desired, tips, *[np.stack([c - r, c + r]) for c, r in spheres]])
    lo, hi = np.nanmin(stack, axis=0), np.nanmax(stack, axis=0)
    if not np.all(np.isfinite(lo)):  # nothing finite to show: a unit box
        lo, hi = -np.ones(3), np.ones(3)
    widest = max(float(np.max(hi - lo)), 1e-3)
    half = np.maximum(hi - lo, 0.4 * widest) / 2 + 0.05 * widest
    mid = (hi + lo) / 2
    ranges = [[float(mid[i] - half[i]), float(mid[i] + half[i])] for i in range(3)]
    ratio = half / half.max()
    layout = dict(
        title=dict(text="Arm motion", x=0.02),
        template=_template(),
        height=560,  # the player's controls below it, in the page (PLAYER)
        margin=dict(l=0, r=0, t=40, b=0),
        legend=dict(x=0.01, y=0.98),
        scene=dict(
            xaxis=dict(title=dict(text="x (m)"), range=ranges[0]),
            yaxis=dict(title=dict(text="y (m)"), range=ranges[1]),
            zaxis=dict(title=dict(text="z (m)"), range=ranges[2]),
            aspectmode="manual",
            aspectratio=dict(x=float(ratio[0]), y=float(ratio[1]), z=float(ratio[2])),
            uirevision="keep",  # the user's camera stays while the frames play
        ),
    )
    # the frames as Plotly's JSON too: validating a trace per frame was most of the page's
    # Python time (benchmarks/README.md)
    frames = [
        {"name": str(i), "data": [{"type": "scatter3d", **_xyz(arm)}], "traces": [0]}
        for i, arm in enumerate(arms)
    ]
    return {"data": traces, "layout": layout, "frames": frames}


def _xyz(points: np.ndarray) -> dict:
    """x, y and z of (n, 3) points as Plotly's typed arrays (float64, base64): the same bits."""
    return {axis: _typed(points[:, k]) for k, axis in enumerate("xyz")}


def _vline(name: str, xref: str, yref: str, x: float, color: str, width: float) -> dict:
    """A vertical line across a time plot at time ``x`` (s), as a Plotly shape."""
    return dict(
        type="line",
        name=name,
        xref=xref,
        yref=f"{yref} domain",
        x0=x,
        x1=x,
        y0=0,
        y1=1,
        line=dict(color=color, width=width),
    )


def _cursor(xref: str, yref: str, t0: float) -> dict:
    """A time plot's cursor, drawn at ``t0``, the first frame's time.

    The page moves it only when the frame changes (a relayout at load would draw the
    time plots twice).
    """
    return _vline("cursor", xref, yref, t0, "#555555", 1.5)


def _stop_mark(stop, xref: str, yref: str, label: bool) -> list[dict]:
    """The failure on the time axis: a red line at the failing time, labelled on one plot."""
    if stop is None:
        return []
    mark = _vline("failure", xref, yref, stop[0], "#d62728", 3)
    if label:
        mark["label"] = dict(text="run stopped", textposition="end", font=dict(color="#d62728"))
    return [mark]


def _error(result, curve, stop):
    """The error's figure as Plotly's JSON (see _joints)."""
    peak = int(np.nanargmax(result.error_norm)) if np.isfinite(result.error_norm).any() else 0
    kept = np.union1d(curve, [peak])
    traces = [
        dict(
            type="scatter",
            x=_typed(result.t[kept]),
            y=_typed(result.error_norm[kept]),
            mode="lines",
            name="‖e‖ position (m)",
            meta="error_norm",
            line=dict(color="#111111", width=1.5),
            hovertemplate="t = %{x:.4g} s<br>‖e‖ = %{y:.4e} m<extra></extra>",
        ),
        dict(
            type="scatter",
            x=[float(result.t[peak])],
            y=[float(result.error_norm[peak])],
            mode="markers",
            marker=dict(color="#d62728", size=9, symbol="x"),
            name=f"max {result.max_error:.4e} m at t = {result.t[peak]:.4g} s",
            hovertemplate="max ‖e‖ = %{y:.4e} m at t = %{x:.4g} s<extra></extra>",
        ),
    ]
    if result.orientation_rows:
        p = result.error.shape[1] - result.orientation_rows
        with np.errstate(over="ignore", invalid="ignore"):
            angle = np.linalg.norm(result.error[kept, p:], axis=1)
        if result.orientation_rows == 2:  # the sine of the tool axis's tilt
            angle = np.arcsin(np.minimum(angle, 1.0))
        traces.append(
            dict(
                type="scatter",
                x=_typed(result.t[kept]),
                y=_typed(angle),
                mode="lines",
                name="orientation error (rad)",
                meta="orientation_error",
                line=dict(color="#9467bd", width=1.2),
            )
        )
    layout = dict(
        title=dict(text="Tip error ‖e‖ = ‖f(q) − p‖ (log scale; a zero error is not drawn)", x=0.02),
        template=_template(),
        height=330,
        margin=TIME_MARGIN,
        xaxis=dict(title=dict(text="t (s)")),
        yaxis=dict(title=dict(text="‖e‖ (m)"), type="log", exponentformat="power"),
        shapes=[_cursor("x", "y", float(result.t[0])), *_stop_mark(stop, "x", "y", True)],
        legend=dict(orientation="h", y=1.0, yanchor="bottom", x=1, xanchor="right"),
    )
    if len(result.t) > 1:
        layout["xaxis"]["range"] = [float(result.t[0]), float(result.t[-1])]
    return {"data": traces, "layout": layout}


def _joints(result, curve, stop):
    """The joints' figure as Plotly's JSON.

    make_subplots lays out the panels; the traces, shapes and axis titles are written as dicts,
    the JSON that graph objects gave (validating them was 0.1 s of a 3001-sample page's 0.19 s).
    """
    from plotly.subplots import make_subplots

    dof = result.q.shape[1]
    names, units = result._names(), result._units()
    cols = 2 if result.qdot is not None else 1
    layout = make_subplots(
        rows=dof,
        cols=cols,
        shared_xaxes=True,
        vertical_spacing=min(0.04, 0.3 / dof),
        horizontal_spacing=0.08,
        column_titles=["joint positions q", "joint velocities q̇"][:cols],
    ).layout.to_plotly_json()
    t = _typed(result.t[curve])
    span = [float(result.t[0]), float(result.t[-1])]
    data, shapes = [], []
    for j in range(dof):
        series = [
            (
                1,
                result.q[curve, j],
                f"q{j}",
                [] if result.lower is None else [result.lower[j], result.upper[j]],
            )
        ]
        if result.qdot is not None:
            vmax = np.inf if result.max_velocity is None else result.max_velocity[j]
            series.append((2, result.qdot[curve, j], f"qdot{j}", [-vmax, vmax]))
        for col, y, uid, limits in series:
            unit = units[j] + ("/s" if col == 2 else "")
            hover = f"t = %{{x:.4g}} s<br>%{{y:.6g}} {unit}<extra>{escape(names[j])}</extra>"
            n = j * cols + col  # make_subplots numbers the panels row by row
            xref, yref = ("x", "y") if n == 1 else (f"x{n}", f"y{n}")
            axes = {"xaxis": xref, "yaxis": yref}
            data.append(
                {
                    "hovertemplate": hover,
                    "line": {"color": "#1f77b4" if col == 1 else "#2ca02c", "width": 1.3},
                    "meta": uid,
                    "mode": "lines",
                    "name": f"{names[j]} {'q̇' if col == 2 else 'q'}",
                    "showlegend": False,
                    "x": t,
                    "y": _typed(y),
                    "type": "scatter",
                    **axes,
                }
            )
            for v in (float(v) for v in limits if np.isfinite(v)):
                data.append(
                    {
                        "hovertemplate": f"limit {v:.6g} {unit}<extra></extra>",
                        "line": LIMIT,
                        "mode": "lines",
                        "name": "URDF limit",
                        "showlegend": False,
                        "x": span,
                        "y": [v, v],
                        "type": "scatter",
                        **axes,
                    }
                )
            shapes += [_cursor(xref, yref, span[0]), *_stop_mark(stop, xref, yref, j == 0)]
            xaxis, yaxis = layout["xaxis" + xref[1:]], layout["yaxis" + yref[1:]]
            if len(result.t) > 1:
                xaxis["range"] = span
            if j == dof - 1:
                xaxis["title"] = {"text": "t (s)"}
            yaxis["title"] = {"font": {"size": 11}, "text": f"{names[j]}<br>({unit})"}
    layout.update(
        template=_template(),
        shapes=shapes,
        title=dict(text="Joints against time, URDF limits dashed red", x=0.02),
        height=140 * dof + 120,
        margin=dict(TIME_MARGIN, l=90, t=70),
    )
    return {"data": data, "layout": layout}


def _typed(values) -> dict:
    """An array as Plotly's typed array (float64, base64): the same bits."""
    values = np.ascontiguousarray(values, "<f8")
    typed = {"dtype": "f8", "bdata": base64.b64encode(values).decode()}
    if values.ndim > 1:
        typed["shape"] = ", ".join(map(str, values.shape))
    return typed


@functools.cache
def _template() -> dict:
    """Plotly's "plotly_white" template, as the figures' JSON holds it."""
    import plotly.io as pio

    return pio.templates["plotly_white"].to_plotly_json()


def _run_header(result, robot, title, frames, stop) -> str:
    task = result.task or f"position on {result.axis_names}"
    scheme = {"taylor": "Taylor-type, Eq. 8 (O(σ⁴))", "euler": "Euler, Eq. 6 (O(σ²))"}.get(result.scheme)
    if scheme is None:  # another built-in formula, or a user's own
        try:
            scheme = f"{result.scheme} (O(σ^{formulas.get(result.scheme).order}))"
        except InvalidInputError:
            scheme = result.scheme
    peak = int(np.nanargmax(result.error_norm)) if np.isfinite(result.error_norm).any() else 0
    rows = [
        ("robot", f"{_robot_name(robot)} ({robot.base} → {robot.tip}, {robot.dof} joints)"),
        ("task", task),
        ("formula", scheme),
        ("σ", f"{result.sigma:g} s"),
        ("h", f"{result.h:g}"),
        ("steps", f"{len(result.t) - 1} (t = {result.t[0]:g} … {result.t[-1]:g} s)"),
        ("max error", f"{result.max_error:.4e} m at t = {result.t[peak]:.4g} s"),
    ]
    if result.max_orientation_error is not None:
        rows.append(("max orientation error", f"{result.max_orientation_error:.4e} rad"))
    if np.isfinite(result.min_singular_value):
        rows.append(
            (
                "smallest singular value",
                f"{result.min_singular_value:.4g} at t = {result.min_singular_time:.4g} s",
            )
        )
    if result.objectives:
        rows.append(("null-space objectives", ", ".join(result.objectives)))
    if result.min_clearance is not None:
        rows.append(
            ("smallest clearance", f"{result.min_clearance:.4g} m at t = {result.min_clearance_time:.4g} s")
        )
    for label, found in (
        ("joint limits left", result.limit_violations),
        ("speed limits exceeded", result.velocity_violations),
    ):
        rows.append(
            (label, ", ".join(f"{n} (t = {a:g} … {b:g} s)" for n, (a, b, _) in found.items()) or "none")
        )
    if stop is not None:
        rows.append(("run stopped", f"at t = {stop[0]:g} s: {stop[1]}"))
    stride = frames[1] - frames[0] if len(frames) > 1 else 1
    rows.append(
        (
            "shown",
            f"{len(frames)} frames of {len(result.t)} samples (every {stride}-th and the last); "
            f"curves at most {CURVE_POINTS} samples and the error's peak",
        )
    )
    cells = "".join(
        f"<tr{FAILED if k == 'run stopped' else ''}><th>{escape(k)}</th><td>{escape(v)}</td></tr>"
        for k, v in rows
    )
    heading = title or f"{_robot_name(robot)}: {result.scheme}, σ = {result.sigma:g} s, h = {result.h:g}"
    return f'<h1>{escape(heading)}</h1>\n<table class="header">{cells}</table>\n'


# ---- the page ------------------------------------------------------------------------------

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.5em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.92em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
table.header th { background: #f5f5f5; font-weight: 600; }
tr.failure td, tr.failure th { color: #b00; font-weight: 600; }
.plot { margin: 0.5em 0 1em; }
.player { display: flex; align-items: center; gap: 0.6em; margin: -0.5em 0 1.5em; }
.player button { padding: 0.3em 0.8em; } .player input { flex: 1; }
.player output { min-width: 7em; font-variant-numeric: tabular-nums; }
"""

#: The motion's player. Play, Pause and the slider are the page's own controls under the 3-D plot,
#: not Plotly's: Plotly redraws its slider (a step per frame) and buttons with every change of the
#: figure, which took more than half of a frame's script (45 against 19 ms a frame, the load's
#: 3-D plot 0.1 s longer, in the tests' headless Chromium; planar5, 3001 samples). A frame is
#: drawn with a restyle of the arm's trace, where Plotly's animate with redraw took twice the
#: time. The player draws the latest frame asked for once the one under way is drawn, so that
#: dragging the slider does not queue frames; while playing, each frame stays at least
#: DATA.frame_ms. ``body.dataset.frame`` says which frame the 3-D plot has drawn;
#: ``body.dataset.playing`` is set from Play until the player has stopped (Pause, the slider, or
#: the last frame drawn).
#:
#: The time plots' cursors follow the frame drawn. A relayout of many subplots is slow, slower
#: still in a software-rendering browser: while the motion moves, at most one runs every
#: CURSOR_MS, always for the latest frame, so that the cursors do not hold the motion back; once
#: it stops, the cursors move there at once. ``body.dataset.cursor`` says the cursors' time.
PLAYER = """
const ARM_FRAMES = FIGURES.motion.frames.map((f) => f.data[0]);
let drawn = 0, asked = null, drawing = false, playing = false, timer = null, nextFrame = null;
function show(i) {
  asked = i;
  if (!drawing) drawAsked();
}
function drawAsked() {
  drawing = true;
  const i = asked, arm = ARM_FRAMES[i], started = performance.now();
  asked = null;
  Plotly.restyle("motion", {x: [arm.x], y: [arm.y], z: [arm.z]}, [0]).then(() => {
    drawn = i;
    if (playing) document.getElementById("frame").value = String(i);  // else the user moved it there
    document.getElementById("time").value = `t = ${DATA.frame_labels[i]} s`;
    document.body.dataset.frame = String(i);
    drawing = false;
    if (asked !== null) {
      moveCursors(i);
      drawAsked();
    } else if (playing && i < ARM_FRAMES.length - 1) {
      moveCursors(i);
      const wait = Math.max(0, DATA.frame_ms - (performance.now() - started));
      // the next one at the browser's next frame: this one reaches the screen first
      timer = setTimeout(() => { nextFrame = requestAnimationFrame(() => show(drawn + 1)); }, wait);
    } else {
      halt();
      settle();
    }
  });
}
function play() {
  if (playing) return;
  playing = true;
  document.body.dataset.playing = "1";
  show(drawn < ARM_FRAMES.length - 1 ? drawn + 1 : 0);  // from the first frame again at the end
}
function halt() {
  playing = false;
  clearTimeout(timer);
  cancelAnimationFrame(nextFrame);
}
function pause() {
  halt();
  if (!drawing) settle();  // else once the frame under way is drawn
}
function settle() {  // nothing more to draw: the cursors follow now, without waiting out CURSOR_MS
  delete document.body.dataset.playing;
  moveCursors(drawn);
}

const CURSOR_MS = 250;
let cursorTime = null, cursorShown = DATA.frame_times[0], cursorsBusy = false, cooldown = null;
function moveCursors(i) {
  cursorTime = DATA.frame_times[i];
  if (cooldown !== null && !playing && !drawing && asked === null) {
    clearTimeout(cooldown);
    cooldown = null;
    cursorsBusy = false;
  }
  if (!cursorsBusy) flushCursors();
}
function flushCursors() {
  const t = cursorTime;
  cursorTime = null;
  if (t === cursorShown) return;
  cursorsBusy = true;
  Promise.all(["error", "joints"].map((id) => {
    const gd = document.getElementById(id);
    const update = {};
    (gd.layout.shapes || []).forEach((s, n) => {
      if (s.name === "cursor") { update[`shapes[${n}].x0`] = t; update[`shapes[${n}].x1`] = t; }
    });
    return Plotly.relayout(gd, update);
  })).then(() => {
    cursorShown = t;
    document.body.dataset.cursor = String(t);
    cooldown = setTimeout(() => {
      cooldown = null;
      cursorsBusy = false;
      if (cursorTime !== null) flushCursors();
    }, CURSOR_MS);
  });
}

function hookPlayer() {
  document.getElementById("play").addEventListener("click", play);
  document.getElementById("pause").addEventListener("click", pause);
  document.getElementById("frame").addEventListener("input", (e) => {
    halt();
    show(Number(e.target.value));
  });
  document.body.dataset.cursor = String(DATA.frame_times[0]);  // drawn there (see _cursor)
  document.body.dataset.frame = "0";
}
"""


def _write_page(target: Path, title: str, body: str, figures: dict, data: dict, shared_script: bool) -> None:
    import plotly.io as pio

    from .result import atomic_write

    if shared_script:
        _write_shared_script(target.parent)
        script = f'<script src="{PLOTLY_FILE}"></script>'
    else:
        from plotly.offline import get_plotlyjs

        script = f"<script>{get_plotlyjs()}</script>"

    def js(value) -> str:  # JSON inside <script>: no "</script>" can end it early
        return value.replace("<", "\\u003c")

    specs = ",\n".join(
        f"{json.dumps(name)}: {js(pio.to_json(fig, validate=False))}" for name, fig in figures.items()
    )
    hook = "hookPlayer();" if "motion" in figures else ""
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{escape(title)}</title>
<style>{STYLE}</style>
{script}
</head>
<body>
{body}
<script>
const DATA = {js(json.dumps(data))};
const FIGURES = {{{specs}}};
const CONFIG = {json.dumps(CONFIG)};
// WebGL at the screen's resolution: Plotly's default, twice it, draws four times an ordinary
// screen's pixels for each frame of the 3-D plot (its antialiasing smooths the lines already)
CONFIG.plotGlPixelRatio = Math.min(4, Math.max(1, window.devicePixelRatio || 1));
{PLAYER if "motion" in figures else ""}
Promise.all(Object.entries(FIGURES).map(([id, f]) => Plotly.newPlot(id, f.data, f.layout, CONFIG)))
  .then(() => {{ {hook} document.body.dataset.ready = "1"; }});
</script>
</body>
</html>
"""
    with atomic_write(target, "w", encoding="utf-8") as fh:
        fh.write(page)


def _write_shared_script(folder: Path) -> None:
    """Plotly's script once per folder, rewritten only when it is not this Plotly's."""
    from plotly.offline import get_plotlyjs

    from .result import atomic_write

    text = get_plotlyjs()
    shared = folder / PLOTLY_FILE
    if shared.is_file() and shared.stat().st_size == len(text.encode("utf-8")):
        return
    with atomic_write(shared, "w", encoding="utf-8") as fh:
        fh.write(text)


# ---- the reproduction's index -----------------------------------------------------------------


def write_index(path, figures, table, paper_table, convergence, *, pages=(), notes: str = "") -> None:
    """The reproduction's index page at ``path`` (Plotly's script shared in its folder).

    Parameters
    ----------
    path : str or os.PathLike
        The page's file.
    figures : sequence of tuple
        Per run: (page file, case, scheme, σ (s), h, max error (m), the paper's:
        m, a text or None).
    table, paper_table : dict
        {(σ (s), h): max error (m)} of Table 1, taylorik's and the paper's.
    convergence : dict
        {(arm, scheme): taylorik.paper.studies.Convergence}.
    pages : sequence of (str, str)
        Further (file, description) links.
    notes : str
        A line under the title.
    """
    import plotly.graph_objects as go

    target = check_target(path)
    esc = escape
    parts = ["<h1>taylorik: reproduction of the paper</h1>"]
    if notes:
        parts.append(f"<p>{esc(notes)}</p>")
    parts.append("<h2>Figures 1-5 and the UR5: maximum error (m)</h2>")
    parts.append(
        '<table id="figures"><tr><th>case</th><th>scheme</th><th>σ (s)</th><th>h</th><th>taylorik</th>'
        "<th>paper</th><th>ratio</th><th>run</th></tr>"
    )
    for page, case, scheme, sigma, h, ours, paper in figures:
        number = isinstance(paper, (int, float))
        ratio = f"{ours / paper:.3f}" if number else "—"
        shown = f"{paper:.4e}" if number else esc(paper or "—")
        parts.append(
            f"<tr><td>{esc(case)}</td><td>{esc(scheme)}</td><td>{sigma:g}</td><td>{h:g}</td>"
            f"<td>{ours:.4e}</td><td>{shown}</td><td>{ratio}</td>"
            f'<td><a href="{esc(page)}">interactive page</a></td></tr>'
        )
    parts.append("</table>")
    sigmas = sorted({s for s, _ in paper_table}, reverse=True)
    hs = sorted({h for _, h in paper_table})
    parts.append("<h2>Table 1: PUMA560, Taylor, maximum error (m): taylorik / paper (ratio)</h2>")
    parts.append(
        '<table id="table1"><tr><th></th>' + "".join(f"<th>σ = {s:g} s</th>" for s in sigmas) + "</tr>"
    )
    for h in hs:
        pairs = [(table[(s, h)], paper_table[(s, h)]) for s in sigmas]
        cells = "".join(f"<td>{ours:.4e} / {paper:.4e} ({ours / paper:.2f})</td>" for ours, paper in pairs)
        parts.append(f"<tr><th>h = {h:g}</th>{cells}</tr>")
    parts.append("</table>")
    parts.append("<h2>Convergence: maximum error against σ (log-log; hover for the values)</h2>")
    figs = {}
    for arm in dict.fromkeys(a for a, _ in convergence):
        traces = []
        for (a, scheme), c in convergence.items():
            if a != arm:
                continue
            traces.append(
                go.Scatter(
                    x=np.asarray(c.sigmas),
                    y=np.asarray(c.max_errors),
                    mode="lines+markers",
                    name=f"{scheme} (slope {c.slope:.2f}, expected {c.order})",
                    meta=f"{arm}-{scheme}",
                    marker=dict(symbol=["circle" if u else "circle-open" for u in c.used], size=8),
                    hovertemplate="σ = %{x:.4g} s<br>max error = %{y:.4e} m<extra>"
                    + esc(scheme)
                    + "</extra>",
                )
            )
        figs[f"convergence_{arm}"] = go.Figure(
            traces,
            dict(
                title=dict(text=f"{arm} (open markers: left out of the fit)", x=0.02),
                template="plotly_white",
                height=380,
                width=560,
                margin=dict(TIME_MARGIN, b=70),  # log σ's labels are taller
                xaxis=dict(title="σ (s)", type="log", exponentformat="power"),
                yaxis=dict(title="maximum error (m)", type="log", exponentformat="power"),
                legend=dict(x=0.02, y=0.98),
            ),
        )
    parts.append('<div style="display:flex;flex-wrap:wrap">')
    parts.extend(f'<div id="{name}" class="plot"></div>' for name in figs)
    parts.append("</div>")
    if pages:
        parts.append("<h2>More</h2><ul>")
        parts.extend(f'<li><a href="{esc(file)}">{esc(text)}</a></li>' for file, text in pages)
        parts.append("</ul>")
    _write_page(target, "taylorik: reproduction", "\n".join(parts) + "\n", figs, {}, True)
