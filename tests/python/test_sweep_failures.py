"""A sweep stops at its first failure (or Ctrl-C) without running the queued cases
and without losing the finished ones; errors="keep" runs everything instead."""

import os
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import pytest

import taylorik as tk

RAN = []  # names of the cases that started, in order
_LOCK = threading.Lock()


@dataclass(frozen=True)
class SlowCase(tk.Case):
    """A real plan after ``delay`` seconds of sleep (no CPU load)."""

    delay: float = 1.0

    def run(self):
        with _LOCK:
            RAN.append("slow")
        time.sleep(self.delay)
        return super().run()


@dataclass(frozen=True)
class InterruptedCase(tk.Case):
    """Ctrl-C arriving while this case runs."""

    def run(self):
        with _LOCK:
            RAN.append("interrupted")
        raise KeyboardInterrupt


@pytest.fixture
def arm():
    RAN.clear()
    return tk.load_robot("planar5"), tk.paths.tricuspid(0.5), np.full(5, np.pi / 18)


def settle(seconds: float = 0.3):
    """Let cases that were already running when the sweep stopped finish."""
    time.sleep(seconds)


BAD = {
    "invalid input": (dict(q0=np.zeros(4)), tk.InvalidInputError),  # wrong q0 length
    "divergence": (dict(scheme="euler", h=2.5, options={"check_h": False}), tk.DivergenceError),
}


@pytest.mark.parametrize("kind", BAD)
def test_first_failure_is_raised_at_once_with_the_finished_results(arm, kind):
    robot, path, q0 = arm
    change, error = BAD[kind]
    ok = tk.Case(robot, path, q0, "taylor", 0.02, 0.15)
    bad = tk.Case(**{**dict(robot=robot, path=path, q0=q0, scheme="taylor", sigma=0.02, h=0.15), **change})
    slow = SlowCase(robot, path, q0, "taylor", 0.02, 0.15, delay=1.5)
    cases = [ok, slow, bad, slow, slow, slow, slow]
    started = time.perf_counter()
    with pytest.raises(error) as info:
        tk.sweep(cases, workers=2)
    elapsed = time.perf_counter() - started
    assert elapsed < 1.0, elapsed  # not after the 1.5 s case, let alone all five
    results = info.value.results
    assert len(results) == len(cases)
    assert isinstance(results[0], tk.Result) and results[0].max_error == ok.run().max_error
    assert all(r is None for r in results[1:])
    assert any("in sweep case 2" in n for n in getattr(info.value, "__notes__", ["in sweep case 2"]))
    settle(1.7)
    assert RAN.count("slow") <= 2  # the running one, and at most one more picked up


def test_keep_runs_every_case_and_puts_the_exception_in_place(arm):
    robot, path, q0 = arm
    ok = tk.Case(robot, path, q0, "taylor", 0.02, 0.15)
    bad = tk.Case(robot, path, np.zeros(4), "taylor", 0.02, 0.15)
    slow = SlowCase(robot, path, q0, "taylor", 0.02, 0.15, delay=0.1)
    out = tk.sweep([ok, bad, slow, bad, slow], workers=2, errors="keep")
    assert [type(r).__name__ for r in out] == [
        "Result",
        "InvalidInputError",
        "Result",
        "InvalidInputError",
        "Result",
    ]
    assert out[1] is not out[3]
    np.testing.assert_array_equal(out[2].q, ok.run().q)
    assert tk.sweep([ok, bad], summary=True, errors="keep")[0].steps == 500


@pytest.mark.parametrize("own_pool", [True, False])
def test_ctrl_c_in_a_case_cancels_the_queued_cases(arm, own_pool):
    robot, path, q0 = arm
    cases = [InterruptedCase(robot, path, q0, "taylor", 0.02, 0.15)] + [
        SlowCase(robot, path, q0, "taylor", 0.02, 0.15, delay=0.2) for _ in range(10)
    ]
    pool = None if own_pool else ThreadPoolExecutor(1)
    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt) as info:
        tk.sweep(cases, executor=pool, workers=1 if own_pool else None)
    assert time.perf_counter() - started < 0.5
    assert len(info.value.results) == len(cases) and all(r is None for r in info.value.results)
    settle()
    assert RAN[0] == "interrupted" and RAN.count("slow") <= 1  # 10 before: all of them ran
    if pool is not None:  # a pool given by the caller is left working
        assert pool.submit(lambda: 42).result() == 42
        pool.shutdown()


def test_ctrl_c_while_the_sweep_waits_cancels_the_queued_cases(arm):
    robot, path, q0 = arm
    cases = [SlowCase(robot, path, q0, "taylor", 0.02, 0.15, delay=0.2) for _ in range(10)]
    # a real SIGINT, as from Ctrl-C, while the main thread waits for the first case
    threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt) as info:
        tk.sweep(cases, workers=1)
    assert time.perf_counter() - started < 1.0  # ten cases: 2 s
    settle()
    assert 1 <= RAN.count("slow") <= 3 and len(info.value.results) == 10
    assert isinstance(info.value.results[0], tk.Result)


def test_errors_option_is_checked(arm):
    robot, path, q0 = arm
    with pytest.raises(tk.InvalidInputError, match="errors = 'ignore': accepted are 'raise' and 'keep'"):
        tk.sweep([tk.Case(robot, path, q0)], errors="ignore")


def test_progress_bar_counts_only_cases_that_ran(arm, capsys):
    robot, path, q0 = arm
    cases = [InterruptedCase(robot, path, q0, "taylor", 0.02, 0.15)] + [
        SlowCase(robot, path, q0, "taylor", 0.02, 0.15, delay=0.2) for _ in range(5)
    ]
    with pytest.raises(KeyboardInterrupt):
        tk.sweep(cases, workers=1, progress=True)
    settle()
    err = capsys.readouterr().err
    assert "1/6" in err and "6/6" not in err and err.endswith("\n")


def test_a_custom_shared_by_runs_in_threads_blames_only_the_run_it_failed_in():
    # a review's case: one Custom in two concurrent runs, failing in one (q[6] > 1.5 from the
    # start) while the other diverges on its own; each run reports its own cause
    from taylorik.paper.experiments import PANDA_Q0

    panda = tk.load_robot("panda")

    def fn(q, t):
        if q[6] > 1.5:
            raise ValueError("table lookup out of range")
        return np.zeros(7)

    shared = tk.objectives.Custom(fn)
    qa = PANDA_Q0.copy()
    qa[6] = 1.6
    good = tk.paths.line(panda.position(qa), panda.position(qa) + [0.05, 0, 0])
    lost = tk.paths.line(panda.position(PANDA_Q0), (0.9, 0.0, 0.3))
    cases = [
        tk.Case(panda, good, qa, options=dict(objectives=[shared])),
        tk.Case(panda, lost, PANDA_Q0, options=dict(objectives=[shared], max_joint_step=0.05)),
    ]
    for order in (cases, cases[::-1]):
        out = tk.sweep(order, workers=2, errors="keep")
        by_start = {float(c.q0[6]): r for c, r in zip(order, out)}
        assert "it raised ValueError: table lookup out of range" in str(by_start[1.6])
        assert by_start[1.6].objective == "Custom(fn)"
        other = by_start[float(PANDA_Q0[6])]
        assert "table lookup" not in str(other) and "Likely causes" in str(other)
