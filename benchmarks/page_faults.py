"""What a result's memory costs a run: page faults, plan() against taylorik 0.1's loop.

    python benchmarks/page_faults.py          # glibc's default allocator settings
    python benchmarks/page_faults.py keep     # glibc keeps freed memory in the heap

glibc hands a freed result of some MB back to the kernel, so a run that
allocates its result afresh faults every page of it in again as it first
writes it: taylorik 0.1's loop does (203 faults a run at σ = 1 ms). plan() from
Python takes its result from a pool that keeps the last freed block
(cpp/bindings/result_pool.hpp), and faults only a few pages. ``keep`` raises
glibc's mmap and trim thresholds (mallopt) for this process, so that neither
side faults, which compares the two loops' own work. Needs the benchmark
module (scripts/setup.sh builds it).
"""

import ctypes
import resource
import sys
import time

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters

if len(sys.argv) > 1 and sys.argv[1] == "keep":
    libc = ctypes.CDLL("libc.so.6")
    libc.mallopt(M_MMAP_THRESHOLD, 512 << 20)
    libc.mallopt(M_TRIM_THRESHOLD, 1 << 30)

from taylorik import _bench, _core  # noqa: E402  (after mallopt: no array allocated before)
from taylorik.bench import _best  # noqa: E402
from taylorik.paper import experiments  # noqa: E402
from taylorik.planner import make_options  # noqa: E402


def best(fn, rounds: int, keep: bool) -> float:
    """Shortest wall time of ``rounds`` calls (s).

    keep: the last call's result stays alive during the next call (``res = plan(...)`` in
    a loop) or is dropped at once (a result reduced to a number straight away).
    """
    if keep:
        return _best(fn, rounds)[0]
    out = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - start)
    return out


def faults() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


mode = sys.argv[1] if len(sys.argv) > 1 else "default"
for sigma, rounds in ((1e-3, 40), (1e-4, 10)):
    setup = experiments.puma560(sigma=sigma, h=0.2)
    ref = setup.run()
    options = make_options(setup.robot, sigma, 0.2, startup="euler")
    steps = len(ref.desired) - 1
    for keep in (False, True):
        f0 = faults()
        t_plan = best(
            lambda: _core.plan(setup.robot._core, ref.desired, ref.velocity, None, None, setup.q0, options),
            rounds,
            keep,
        )
        f1 = faults()
        t_legacy = best(
            lambda: _bench.legacy_plan(setup.robot, ref.desired, ref.velocity, setup.q0, sigma, 0.2),
            rounds,
            keep,
        )
        f2 = faults()
        print(
            f"{mode}, sigma = {sigma:g} s, last result {'kept' if keep else 'dropped'}: plan() "
            f"{1e9 * t_plan / steps:.1f} ns/step ({(f1 - f0) / rounds:.0f} page faults a run), "
            f"taylorik 0.1's loop {1e9 * t_legacy / steps:.1f} ({(f2 - f1) / rounds:.0f}), "
            f"ratio {t_plan / t_legacy:.3f}"
        )
