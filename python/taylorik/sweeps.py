"""Many plans at once.

On threads (the default: the C++ loop releases the GIL), a process pool, or
any concurrent.futures.Executor such as a Dask client's.
"""

from __future__ import annotations

import os
import sys
import threading
from concurrent.futures import Executor, ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInputError
from .paths import Path
from .planner import plan
from .result import Result
from .robot import Robot

__all__ = ["Case", "Summary", "sweep"]


@dataclass(frozen=True)
class Case:
    """One plan of a sweep: the arguments of :func:`taylorik.plan`.

    Attributes
    ----------
    robot : Robot
        The arm.
    path : taylorik.paths.Path
        Desired tip path (m).
    q0 : numpy.ndarray, shape (dof,)
        Initial joints (rad or m).
    scheme : str or Formula
        The formula.
    sigma : float
        Sampling time σ (s).
    h : float
        Step length h (dimensionless).
    options : dict
        Further keyword arguments of :func:`taylorik.plan`.
    """

    robot: Robot
    path: Path
    q0: np.ndarray
    scheme: str = "taylor"
    sigma: float = 0.01
    h: float = 0.2
    options: dict = field(default_factory=dict)

    def run(self) -> Result:
        """:func:`taylorik.plan` on this case.

        Returns
        -------
        Result
        """
        return plan(self.robot, self.path, self.q0, self.sigma, self.h, self.scheme, **self.options)


@dataclass(frozen=True)
class Summary:
    """What a summary-only sweep keeps of a run.

    Attributes
    ----------
    max_error : float
        Maximum tip error (m).
    final_q : numpy.ndarray, shape (dof,)
        Final joints (rad or m).
    min_singular_value : float
        Smallest singular value of the task Jacobian met (m/rad).
    steps : int
        Number of steps.
    """

    max_error: float
    final_q: np.ndarray
    min_singular_value: float
    steps: int


def _run(case: Case, summary: bool):
    res = case.run()
    if not summary:
        return res
    return Summary(res.max_error, res.q[-1].copy(), res.min_singular_value, len(res.t) - 1)


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.total, self.done, self.enabled = total, 0, enabled
        self.lock = threading.Lock()

    def tick(self, future=None):
        if future is not None and future.cancelled():  # a cancelled case did not run
            return
        with self.lock:
            self.done += 1
            if self.enabled:
                width = 30
                filled = width * self.done // self.total
                sys.stderr.write(
                    f"\r[sweep] [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total}"
                )
                if self.done == self.total:
                    sys.stderr.write("\n")
                sys.stderr.flush()

    def stop(self):
        """End the bar's line when the sweep stops early."""
        with self.lock:
            if self.enabled and 0 < self.done < self.total:
                sys.stderr.write("\n")
                sys.stderr.flush()
                self.enabled = False  # cases still running in the background stay quiet


def _name_case(exc: BaseException, i: int, case: Case) -> None:
    if hasattr(exc, "add_note"):  # Python >= 3.11
        exc.add_note(
            f"in sweep case {i}: {case.path.name}, {case.scheme}, sigma = {case.sigma}, h = {case.h}"
        )


def _finished(futures) -> list:
    """Results of the futures that finished without error, None for the others."""
    return [f.result() if f.done() and not f.cancelled() and f.exception() is None else None for f in futures]


def sweep(
    cases,
    executor: Executor | None = None,
    workers: int | None = None,
    summary: bool = False,
    progress: bool | None = None,
    errors: str = "raise",
) -> list:
    """Run every :class:`Case` and return their Results in the order given.

    The results are the same whichever executor runs them. A KeyboardInterrupt
    (Ctrl-C) cancels the cases not started and is raised in either ``errors`` mode.

    Parameters
    ----------
    cases : iterable of Case
        The plans.
    executor : concurrent.futures.Executor, optional
        Any executor (a ProcessPoolExecutor, a Dask ``client.get_executor()``, …);
        default a thread pool of ``workers`` threads.
    workers : int, optional
        Threads of the default pool; default the number of CPUs.
    summary : bool
        Return a :class:`Summary` per case instead of its Result.
    progress : bool, optional
        Show a progress bar on stderr; default for 20 or more cases.
    errors : {"raise", "keep"}
        What a case that raises does. "raise": the sweep stops at the first
        failure, as soon as it happens: cases not started are cancelled and the
        exception is raised, with a note naming the case and ``exc.results``, a
        list in case order of the results finished so far (None for the others);
        cases already running cannot be stopped: they finish in the background and
        are dropped. "keep": every case runs; the list holds the exception object
        in place of each failed case's result.

    Returns
    -------
    list of Result or Summary
    """
    cases = list(cases)
    for i, c in enumerate(cases):
        if not isinstance(c, Case):
            raise InvalidInputError(f"cases[{i}] is a {type(c).__name__}, not a taylorik.Case")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InvalidInputError(f"workers = {workers!r}: must be an integer >= 1")
    if errors not in ("raise", "keep"):
        raise InvalidInputError(f"errors = {errors!r}: accepted are 'raise' and 'keep'")
    if not cases:
        return []
    bar = _Progress(len(cases), len(cases) >= 20 if progress is None else progress)
    own = executor is None
    pool = ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) if own else executor
    futures = []
    try:
        for c in cases:
            futures.append(pool.submit(_run, c, summary))
            futures[-1].add_done_callback(bar.tick)
        index = {f: i for i, f in enumerate(futures)}
        out = [None] * len(cases)
        for f in as_completed(futures):  # in the order they finish: a failure is seen at once
            i = index[f]
            exc = f.exception()
            if exc is None:
                out[i] = f.result()
                continue
            _name_case(exc, i, cases[i])
            if errors == "keep" and isinstance(exc, Exception):
                out[i] = exc
                continue
            raise exc
        if own:
            pool.shutdown()
        return out
    except BaseException as exc:
        # a failure, or Ctrl-C while waiting: nothing queued may run on, and what finished is kept
        for f in futures:
            f.cancel()
        exc.results = _finished(futures) + [None] * (len(cases) - len(futures))
        bar.stop()
        if own:
            pool.shutdown(wait=False, cancel_futures=True)
        raise
