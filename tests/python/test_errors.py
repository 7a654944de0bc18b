"""Every bad input gets a TaylorIKError naming the parameter; runs stop cleanly."""

import pytest

import taylorik as tk


# ---- found in review ----------------------------------------------------------


def test_formulas_given_by_the_user():
    with pytest.raises(tk.InvalidInputError, match="c has 101 entries; accepted are 1 to 16"):
        tk.Formula("long", [1.0] + [0.0] * 100, 1.0)
    with pytest.raises(tk.InvalidInputError, match="c must be a sequence of real numbers"):
        tk.Formula("x", "abc", 1.0)
    # z² − 2z + 1: a double root on the unit circle, not zero-stable: no convergent h
    assert tk.Formula("x", [2.0, -1.0], 2.0).convergent_h[1] == 0.0
    with pytest.raises(tk.InvalidInputError, match="must be finite"):
        tk.formula("taylor").spectral_radius(float("nan"))
    ab2 = tk.Formula("ab2-like", [1.0], 1.0)
    assert ab2.order == 2 and isinstance(ab2, tk.Formula)


def test_junk_or_missing_file_is_not_a_readable_result(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    for path in (junk, tmp_path / "missing.npz"):
        with pytest.raises(tk.InvalidInputError, match="not a readable taylorik result"):
            tk.Result.load(path)
