"""Ctrl-C stops a long run promptly and keeps what was computed."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import taylorik as tk
from taylorik.paper import experiments


def test_ctrl_c_raises_keyboard_interrupt_within_0_1_s_with_the_partial_result():
    # KDL's solvers at sigma = 5e-6 s: 2 million steps, about 4 s of work
    setup = experiments.puma560(sigma=5e-6, h=0.2)
    robot, path, q0 = setup.robot, setup.path, setup.q0
    t = np.arange(2_000_001) * setup.sigma
    offset = robot.position(q0) - path.shape(np.zeros(1))[0]
    desired, velocity = path.position(t) + offset, path.velocity(t)
    sent = []

    def interrupt():
        time.sleep(0.3)
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt) as info:
        tk.plan_samples(robot, desired, velocity, q0, setup.sigma, 0.2, backend="kdl")
    latency = time.perf_counter() - sent[0]
    assert latency < 0.1, f"KeyboardInterrupt came {latency:.3f} s after SIGINT"
    partial = info.value.partial
    assert isinstance(partial, tk.Result)
    rows = len(partial.t)
    assert 0 < rows < len(t) and partial.q.shape == (rows, 6)
    assert np.all(np.isfinite(partial.q)) and np.all(np.isfinite(partial.error))
    # the rows done are the run's own: the same as a short run over those samples
    short = tk.plan_samples(robot, desired[:rows], velocity[:rows], q0, setup.sigma, 0.2, backend="kdl")
    np.testing.assert_array_equal(short.q, partial.q)


def test_runs_off_the_main_thread_are_not_polled():
    # Python delivers signals to the main thread only; a worker thread's run
    # must not take the GIL to look (and must still finish normally).
    setup = experiments.puma560(sigma=0.001, h=0.2)
    out = []
    t = threading.Thread(target=lambda: out.append(setup.run()))
    t.start()
    t.join()
    assert out and out[0].max_error < 1e-10
