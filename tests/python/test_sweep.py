import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import taylorik as tk


@pytest.fixture(scope="module")
def cases():
    planar, puma = tk.load_robot("planar5"), tk.load_robot("puma560")
    out = []
    for scheme in ("euler", "taylor"):
        for sigma in (0.02, 0.01, 0.005):
            out.append(tk.Case(planar, tk.paths.tricuspid(0.5), np.full(5, np.pi / 18), scheme, sigma, 0.15))
            out.append(tk.Case(puma, tk.paths.astroid(0.15), np.zeros(6), scheme, sigma, 0.2))
    return out


@pytest.fixture(scope="module")
def reference(cases):
    return [c.run() for c in cases]


def assert_same(results, reference):
    assert len(results) == len(reference)
    for a, b in zip(results, reference):
        np.testing.assert_array_equal(a.q, b.q)  # deterministic core: bit for bit
        np.testing.assert_array_equal(a.error, b.error)


def test_threads_by_default_and_one_worker(cases, reference):
    assert_same(tk.sweep(cases), reference)
    assert_same(tk.sweep(cases, workers=1), reference)


def test_process_pool(cases, reference):
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert_same(tk.sweep(cases, executor=pool), reference)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
@pytest.mark.filterwarnings("ignore::UserWarning")
def test_dask_local_cluster(cases, reference):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert_same(tk.sweep(cases, executor=client.get_executor()), reference)


def test_summary_only(cases, reference):
    summaries = tk.sweep(cases, summary=True)
    for s, r in zip(summaries, reference):
        assert isinstance(s, tk.Summary)
        assert s.max_error == r.max_error and s.steps == len(r.t) - 1
        np.testing.assert_array_equal(s.final_q, r.q[-1])


def test_progress_bar_and_errors(cases, capsys):
    tk.sweep(cases[:3], progress=True)
    err = capsys.readouterr().err
    assert "[sweep]" in err and "3/3" in err
    bad = tk.Case(cases[0].robot, cases[0].path, np.zeros(5), "taylor", 0.01, 0.15)  # stretched: singular
    with pytest.raises(tk.SingularityError):
        tk.sweep([cases[0], bad])
    with pytest.raises(tk.InvalidInputError, match="cases\\[0\\] is a str"):
        tk.sweep(["planar5"])
    with pytest.raises(tk.InvalidInputError, match="workers = 0"):
        tk.sweep(cases, workers=0)


def test_robots_and_paths_pickle(features_urdf):
    for robot in (tk.load_robot("ur5"), tk.Robot.from_urdf(features_urdf.read_text(), "world", "tool0")):
        clone = pickle.loads(pickle.dumps(robot))
        q = np.linspace(0.1, 0.6, robot.dof)
        np.testing.assert_array_equal(clone.pose(q), robot.pose(q))
        assert clone.source == robot.source and clone.joint_names == robot.joint_names
    path = pickle.loads(pickle.dumps(tk.paths.astroid(0.2)))
    np.testing.assert_array_equal(path.position([1.0]), tk.paths.astroid(0.2).position([1.0]))
