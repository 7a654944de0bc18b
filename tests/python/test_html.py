"""Result.to_html: the interactive page of a run, checked in headless Chromium."""

import json
import math
import re

import numpy as np
import pytest

import taylorik as tk

Q0 = np.full(5, np.pi / 18)
# σ = 1 ms over 3 s: 3001 samples, more than both limits of the decimation rule
RUN = dict(sigma=0.001, h=0.15, duration=3.0)


def rule(count: int, limit: int) -> np.ndarray:
    """The decimation rule as the docs state it, written out again: every s-th of the N + 1
    samples, s = ⌈N / (limit − 1)⌉, and the last one."""
    n = count - 1
    s = max(1, math.ceil(n / (limit - 1)))
    kept = list(range(0, n + 1, s))
    return np.array(kept if kept[-1] == n else kept + [n])


@pytest.fixture(scope="module")
def run(planar5):
    return tk.plan(planar5, tk.paths.tricuspid(0.5), Q0, **RUN)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """The folder of the pages opened in the browser: they share its plotly.min.js, compiled
    once (see conftest.CHROMIUM_ARGS)."""
    return tmp_path_factory.mktemp("html")


@pytest.fixture(scope="module")
def page(run, planar5, open_page, pages):
    run.to_html(pages / "run.html", planar5, shared_script=True)
    opened = open_page(pages / "run.html")
    yield opened
    opened.close()


def figures_in(path) -> dict:
    """The Plotly figures a page holds, read from its text (no browser)."""
    text = path.read_text(encoding="utf-8")
    start = text.index("const FIGURES = ") + len("const FIGURES = ")
    end = text.index(";\n", start)
    return json.loads(text[start:end].replace("\\u003c", "<"))


def arm_drawn(page) -> np.ndarray:
    """The arm's drawn joint origins (m), (points, 3): Plotly's full data, what it draws."""
    xyz = page.figure("motion", "['x', 'y', 'z'].map((c) => Array.from(gd._fullData[0][c]))")
    return np.array(xyz, dtype=float).T


def on_screen(page, css: str, text: str = "") -> dict:
    """The box (px) of the first element matching ``css`` that holds ``text``, scrolled into the
    viewport first: a mouse click outside it reaches nothing. One round trip to the page, where
    a locator's scroll and box took two and waited for the page to be still."""
    return page.page.evaluate(
        """([css, text]) => {
          const el = Array.from(document.querySelectorAll(css)).find((e) => e.textContent.includes(text));
          el.scrollIntoView({block: "center"});
          const r = el.getBoundingClientRect();
          return {x: r.x, y: r.y, width: r.width, height: r.height};
        }""",
        [css, text],
    )


def cursors_at(page, dof: int) -> float:
    """The time (s) of every cursor in the time plots, once they have caught up with the frame
    drawn (the page moves them to the latest frame only, after the previous move)."""
    page.page.wait_for_function(
        "DATA.frame_times[Number(document.body.dataset.frame)] === Number(document.body.dataset.cursor)"
    )
    shapes = "gd.layout.shapes.filter((s) => s.name === 'cursor').map((s) => s.x0)"
    error, joints = page.figure("error", shapes), page.figure("joints", shapes)
    assert len(error) == 1 and len(joints) == 2 * dof  # one in each q and q̇ panel
    (t,) = set(error + joints)
    return t


# ---- loading ------------------------------------------------------------------------------------


def test_page_loads_from_disk_with_the_network_blocked_and_no_console_errors(page):
    assert page.problems == []
    assert page.page.evaluate("typeof Plotly") == "object"  # plotly.min.js beside it, not a CDN's
    assert page.drawn_again() == []


def test_header_names_robot_task_formula_sigma_h_and_the_maximum_error(page, run):
    header = page.page.inner_text("table.header")
    for text in ["planar5", "PositionTask('xy')", "Eq. 8", "0.001 s", "0.15", f"{run.max_error:.4e} m"]:
        assert text in header


def test_a_self_contained_page_stays_under_10_mb(run, planar5, tmp_path):
    from plotly.offline import get_plotlyjs

    run.to_html(tmp_path / "run.html", planar5)
    assert (tmp_path / "run.html").stat().st_size < 10e6
    assert list(tmp_path.iterdir()) == [tmp_path / "run.html"]  # nothing beside it
    # the page the browser tests open (shared_script=True), but for the script: Plotly's, whole,
    # in one element that nothing inside it can end early (an HTML parser ends a script at the
    # first "</script", or at a later one after "<!--<script")
    text, script = (tmp_path / "run.html").read_text(encoding="utf-8"), get_plotlyjs()
    assert not any(s in script.lower() for s in ("</script", "<script", "<!--"))
    run.to_html(tmp_path / "shared.html", planar5, shared_script=True)
    shared = (tmp_path / "shared.html").read_text(encoding="utf-8")
    assert text == shared.replace('<script src="plotly.min.js"></script>', f"<script>{script}</script>")


def test_shared_script_is_written_once_beside_the_pages(run, planar5, tmp_path):
    run.to_html(tmp_path / "a.html", planar5, shared_script=True)
    run.to_html(tmp_path / "b.html", planar5, shared_script=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.html", "b.html", "plotly.min.js"]
    assert (tmp_path / "a.html").stat().st_size < 1e6
    assert '<script src="plotly.min.js"></script>' in (tmp_path / "a.html").read_text()


# ---- the motion -----------------------------------------------------------------------------------


def test_motion_has_as_many_frames_as_the_decimation_rule_says(page, run):
    frames = rule(len(run.t), tk.html.FRAMES)
    assert len(frames) <= tk.html.FRAMES
    assert page.page.evaluate("ARM_FRAMES.length") == len(frames)  # the arm's poses the player draws
    assert page.page.evaluate("Number(document.getElementById('frame').max) + 1") == len(frames)


def test_moving_the_slider_draws_the_arm_at_the_matching_sample(page, run, planar5):
    frames = rule(len(run.t), tk.html.FRAMES)
    rail = on_screen(page, "#frame")
    page.page.mouse.click(rail["x"] + 0.6 * rail["width"], rail["y"] + rail["height"] / 2)
    page.page.wait_for_function("document.body.dataset.frame !== '0'")
    i = int(page.page.evaluate("document.body.dataset.frame"))
    assert 0.5 * len(frames) < i < 0.7 * len(frames)  # where the click was
    k = frames[i]
    # the page holds float64 (Plotly's base64 arrays): the same bits as link_positions gives
    np.testing.assert_array_equal(arm_drawn(page), planar5.link_positions(run.q[k]))
    assert cursors_at(page, planar5.dof) == run.t[k]


def test_play_runs_the_arm_through_the_samples_and_pause_stops_it(page, run, planar5):
    frames = rule(len(run.t), tk.html.FRAMES)
    start = int(page.page.evaluate("document.body.dataset.frame"))
    play, pause = (on_screen(page, ".player button", label) for label in ("Play", "Pause"))
    # the mouse at the buttons: a locator's click would wait for the playing page to be still
    page.page.mouse.click(play["x"] + play["width"] / 2, play["y"] + play["height"] / 2)
    page.page.wait_for_function(f"Number(document.body.dataset.frame) > {start}")
    page.page.mouse.click(pause["x"] + pause["width"] / 2, pause["y"] + pause["height"] / 2)
    # the frame under way when Pause was pressed is drawn to the end, then the player stops
    page.page.wait_for_function("document.body.dataset.playing === undefined")
    i = int(page.page.evaluate("document.body.dataset.frame"))
    assert i > start
    np.testing.assert_array_equal(arm_drawn(page), planar5.link_positions(run.q[frames[i]]))
    assert cursors_at(page, planar5.dof) == run.t[frames[i]]


# ---- the time plots -------------------------------------------------------------------------------


def test_error_plot_points_are_the_error_norm_at_the_decimated_samples(page, run):
    kept = np.union1d(rule(len(run.t), tk.html.CURVE_POINTS), [np.argmax(run.error_norm)])
    trace = "gd._fullData.find((d) => d.meta === 'error_norm')"
    x = page.figure("error", f"Array.from({trace}.x)")
    y = page.figure("error", f"Array.from({trace}.y)")
    np.testing.assert_array_equal(x, run.t[kept])
    np.testing.assert_array_equal(y, run.error_norm[kept])
    assert page.figure("error", "gd._fullLayout.yaxis.type") == "log"


def test_joint_plots_show_q_qdot_and_the_urdf_limits(page, run, planar5):
    kept = rule(len(run.t), tk.html.CURVE_POINTS)
    for j in range(planar5.dof):
        for uid, values in ((f"q{j}", run.q), (f"qdot{j}", run.qdot)):
            y = page.figure("joints", f"Array.from(gd._fullData.find((d) => d.meta === '{uid}').y)")
            np.testing.assert_array_equal(y, values[kept, j])
    limits = page.figure("joints", "gd._fullData.filter((d) => d.name === 'URDF limit').map((d) => d.y[0])")
    finite = [v for v in np.r_[planar5.lower, planar5.upper] if np.isfinite(v)]
    speeds = [v for v in planar5.max_velocity if np.isfinite(v)]
    assert sorted(limits) == pytest.approx(sorted(finite + speeds + [-v for v in speeds]))


# ---- obstacles, failures, bad input -------------------------------------------------------------


def test_obstacles_are_drawn_as_spheres(run, planar5, tmp_path):
    objective = tk.objectives.Obstacles([((1.0, 2.0, 0.0), 0.1)])
    run.to_html(
        tmp_path / "run.html", planar5, obstacles=[((3.0, 1.0, 0.0), 0.25), objective], shared_script=True
    )
    spheres = [t for t in figures_in(tmp_path / "run.html")["motion"]["data"] if t["type"] == "surface"]
    assert [s["name"] for s in spheres] == ["obstacle 1", "obstacle 2"]


def test_an_obstacle_that_is_not_a_sphere_is_refused(run, planar5, tmp_path):
    with pytest.raises(tk.InvalidInputError, match=r"obstacles\[0\]: .* radius > 0"):
        run.to_html(tmp_path / "run.html", planar5, obstacles=[((0.0, 0.0, 0.0), -1.0)])


def test_a_partial_result_renders_with_the_failure_marked_on_the_time_axes(planar5, open_page, pages):
    with pytest.raises(tk.DivergenceError) as info:
        tk.plan(planar5, tk.paths.tricuspid(0.5), Q0, sigma=0.01, h=1.2, check_h=False, startup="euler")
    partial = info.value.partial
    partial.to_html(pages / "failed.html", planar5, failure=info.value, shared_script=True)
    opened = open_page(pages / "failed.html")
    assert opened.problems == []
    for div in ("error", "joints"):
        marks = opened.figure(div, "gd.layout.shapes.filter((s) => s.name === 'failure').map((s) => s.x0)")
        assert marks and set(marks) == {partial.t[-1]}  # the partial result ends at the failing step
    assert re.search(
        r"run stopped\s+at t = 0\.69 s: the run diverged at step 69", opened.page.inner_text("body")
    )
    opened.close()


@pytest.mark.parametrize(
    "where, match",
    [
        ("missing/run.html", "is not an existing folder"),
        ("a-file/run.html", "is not an existing folder"),  # its parent is a file
        (".", "is a folder"),
    ],
)
def test_an_unwritable_place_fails_before_any_work(run, planar5, tmp_path, monkeypatch, where, match):
    (tmp_path / "a-file").write_text("")

    def no_work(*args):
        raise AssertionError("the page was built before its place was checked")

    monkeypatch.setattr(tk.html, "_motion", no_work)
    with pytest.raises(tk.InvalidInputError, match=rf"path .*{match}"):
        run.to_html(tmp_path / where, planar5)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_another_arm_than_the_results_is_refused(run, puma560, tmp_path):
    with pytest.raises(tk.InvalidInputError, match="robot has 6 joints but the result's q has 5"):
        run.to_html(tmp_path / "run.html", puma560)
