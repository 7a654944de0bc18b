"""taylorik bench --quick runs end to end, and what it compares agrees where it must."""

import pytest

from taylorik import bench


@pytest.mark.skipif(bench._bench is None, reason="the yardsticks module _bench is not built")
def test_quick_bench_runs_and_its_loops_agree_bit_for_bit(tmp_path):
    out = bench.main(tmp_path, quick=True, progress=lambda _line: None)
    agree = out["speed"]["agreement"]
    # the same recurrence, the same start-up (Eq. 9), the same arithmetic: equal to the bit
    assert agree["plan() vs C++ Stepper loop, max |dq| (bit for bit: 0)"] == 0.0
    assert agree["one-pass vs taylorik 0.1 loop, max |dq|"] == 0.0
    assert (tmp_path / "accuracy_vs_cost.png").is_file()
    assert all(r["max_error"] <= r["tol"] for r in out["tolerance"])
    assert {r["method"] for r in out["accuracy"]} >= {"solve_ivp DOP853 (Eq. 4)", "solve_ivp Radau (Eq. 4)"}
