import ast
import csv
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import taylorik as tk
from taylorik.paper import experiments, studies

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run(
        [sys.executable, "-m", "taylorik.cli", "reproduce", "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


def test_reproduce_writes_report_tables_and_figures(quick_run):
    out, stdout = quick_run
    for name in [
        "fig1",
        "fig2",
        "fig3",
        "fig4",
        "fig5",
        "ur5",
        "convergence_planar5",
        "convergence_puma560",
        "convergence_ur5",
    ]:
        data = (out / f"{name}.png").read_bytes()
        assert data.startswith(PNG) and len(data) > 20_000, name
    report = (out / "report.md").read_text()
    for heading in ["## Figures 1-5", "## Table 1", "## Convergence"]:
        assert heading in report
    assert "slope" in stdout and "Table 1" in stdout  # the terminal summary
    res = tk.Result.load(out / "fig2.npz")
    assert res.scheme == "taylor" and res.q.shape == (1001, 5) and res.max_error < 1e-6


def test_table1_within_a_factor_of_two_of_the_paper(quick_run):
    out, _ = quick_run
    with open(out / "table1.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 9
    for row in rows:
        key = (float(row["sigma_s"]), float(row["h"]))
        ours, paper = float(row["max_error_m"]), experiments.PAPER_TABLE1[key]
        assert paper == pytest.approx(float(row["paper_m"]))
        # the paper leaves path sizes open (docs/experiments.md): agreement to a small factor
        assert 0.5 < ours / paper < 2, key


def test_convergence_slopes_in_the_report_csv(quick_run):
    out, _ = quick_run
    with open(out / "convergence.csv") as fh:
        rows = list(csv.DictReader(fh))
    for arm in ("planar5", "puma560", "ur5"):
        for scheme, order in (("euler", 2), ("taylor", 4)):
            pts = [r for r in rows if r["arm"] == arm and r["scheme"] == scheme and r["in_fit"] == "1"]
            assert len(pts) >= 6
            s = np.log10([float(r["sigma_s"]) for r in pts])
            e = np.log10([float(r["max_error_m"]) for r in pts])
            slope = np.polyfit(s, e, 1)[0]
            assert abs(slope - order) < 0.3, (arm, scheme, slope)  # higher-order terms bend it a little


def test_convergence_study_excludes_the_rounding_floor(puma560):
    # σ down to 4e-5 s: Taylor's error levels off near 6e-16 m, which must not enter the fit.
    c = studies.convergence(
        puma560, tk.paths.astroid(0.15), np.zeros(6), [0.01 / 2**i for i in range(9)], h=0.2, scheme="taylor"
    )
    assert not c.used.all() and c.used[:6].all()
    assert abs(c.slope - 4) < 0.3
    assert np.all(c.max_errors[~c.used] < 100 * c.floor)


def test_plan_command_writes_files_that_load_back(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "taylorik.cli",
            "plan",
            "--robot",
            "puma560",
            "--path",
            "astroid",
            "--size",
            "0.15",
            "--sigma",
            "0.01",
            "--h",
            "0.2",
            "--duration",
            "5",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "max error" in proc.stdout
    direct = tk.plan(
        tk.load_robot("puma560"), tk.paths.astroid(0.15), np.zeros(6), sigma=0.01, h=0.2, duration=5
    )
    loaded = tk.Result.load(tmp_path / "result.npz")
    for name in ("t", "q", "desired", "velocity", "actual", "error", "error_norm"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(direct, name))
    assert loaded.axes == direct.axes and loaded.joint_names == direct.joint_names
    table = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 1:7], direct.q)  # %.17g round-trips doubles exactly
    np.testing.assert_array_equal(table[:, -1], direct.error_norm)
    for png in ("motion.png", "error.png"):
        assert (tmp_path / png).read_bytes().startswith(PNG)


def test_plan_command_reports_bad_input_without_a_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "taylorik.cli", "plan", "--h", "0.9", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    assert "h = 0.9" in proc.stderr and "Traceback" not in proc.stderr


def test_import_taylorik_leaves_the_paper_subpackage_unloaded():
    # a fresh interpreter: this one has imported taylorik.paper for the tests above
    code = "import sys, taylorik; print(sorted(m for m in sys.modules if m.startswith('taylorik')))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    loaded = ast.literal_eval(proc.stdout)
    assert "taylorik.planner" in loaded  # the library is there
    assert [m for m in loaded if m == "taylorik.paper" or m.startswith("taylorik.paper.")] == []


def test_experiments_are_ready_arguments():
    setup = experiments.five_link("euler").replace(sigma=0.02)
    res = setup.run()
    assert res.scheme == "euler" and res.sigma == 0.02 and len(res.t) == 501


# ---- the web pages ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def index(quick_run, open_page):
    opened = open_page(quick_run[0] / "index.html")
    yield opened
    opened.close()


def test_index_loads_from_disk_with_the_network_blocked_and_no_console_errors(index):
    assert index.problems == []
    assert index.drawn_again() == []


def test_index_links_a_page_per_run_and_every_link_resolves(index):
    opened = index
    links = opened.page.evaluate("Array.from(document.querySelectorAll('a')).map((a) => a.href)")
    pages = {"fig1", "fig2", "fig3", "fig4", "fig5", "ur5", "eq3_obstacle"}
    assert {f"{name}.html" for name in pages} <= {link.rsplit("/", 1)[-1] for link in links}
    for link in links:  # all relative: file:// URLs of files in the output folder
        assert link.startswith("file://") and Path(urllib.request.url2pathname(link[7:])).is_file(), link


def test_index_has_table1_and_log_log_convergence_plots_with_values_on_hover(index):
    opened = index
    table = opened.page.inner_text("#table1")
    for (sigma, h), paper in experiments.PAPER_TABLE1.items():
        assert f"{paper:.4e}" in table
    assert "8.3267e-04" in opened.page.inner_text("#figures")  # Fig. 1's maximum in the paper
    for arm in ("planar5", "puma560", "ur5"):
        div = f"convergence_{arm}"
        axes = opened.figure(div, "[gd._fullLayout.xaxis.type, gd._fullLayout.yaxis.type]")
        assert axes == ["log", "log"]
        hover = opened.figure(div, "gd._fullData.map((d) => d.hovertemplate)")
        assert len(hover) == 2 and all("%{y:.4e} m" in h for h in hover)


def test_every_page_of_the_reproduction_stays_small_and_shares_one_plotly_script(quick_run):
    out, _ = quick_run
    pages = sorted(out.glob("*.html"))
    assert len(pages) == 8  # six runs, the obstacle run and the index
    for page in pages:
        assert page.stat().st_size < 10e6 and '<script src="plotly.min.js"></script>' in page.read_text()
    assert (out / "plotly.min.js").stat().st_size > 1e6
