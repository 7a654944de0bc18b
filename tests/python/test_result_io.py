"""Result files: saving never destroys the previous file; loading refuses anything
that is not a consistent taylorik result with an InvalidInputError naming the file."""

import csv
import os
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import taylorik as tk

PACKAGE_ROOT = str(pathlib.Path(tk.__file__).resolve().parent.parent)


def make_result(rows: int, dof: int = 3, axes=(0, 1), seed: int = 0, **changes) -> tk.Result:
    """A Result of random numbers (random, so that compression cannot shrink a big one)."""
    rng = np.random.default_rng(seed)
    m = len(axes)
    args = dict(t=np.arange(rows) * 0.01, q=rng.standard_normal((rows, dof)),
                desired=rng.standard_normal((rows, m)), velocity=rng.standard_normal((rows, m)),
                actual=rng.standard_normal((rows, m)), error=rng.standard_normal((rows, m)),
                axes=tuple(axes), scheme="taylor", sigma=0.01, h=0.2,
                joint_names=tuple(f"j{i}" for i in range(dof)), min_singular_value=0.5,
                min_singular_time=0.1, lower=-np.ones(dof), upper=np.ones(dof))
    args.update(changes)
    return tk.Result(**args)


def run_limited(code: str, limit_bytes: int, *args) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh Python whose files may not grow beyond ``limit_bytes``
    (RLIMIT_FSIZE; SIGXFSZ ignored, so a write past the limit fails with EFBIG)."""
    prelude = textwrap.dedent(f"""
        import resource, signal, sys
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, ({limit_bytes}, {limit_bytes}))
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [PACKAGE_ROOT] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]),
        MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code), *map(str, args)],
                          capture_output=True, text=True, timeout=120, env=env)


# ---- item 5: a failed save leaves the previous file -----------------------------------

@pytest.mark.parametrize("method, reader", [
    ("save", lambda p: tk.Result.load(p).q),
    ("to_csv", lambda p: np.loadtxt(p, delimiter=",", skiprows=1)),
])
def test_save_over_a_good_file_that_fails_for_lack_of_space_keeps_the_old_file(tmp_path, method, reader):
    target = tmp_path / ("run.npz" if method == "save" else "run.csv")
    getattr(make_result(50), method)(target)
    before, old = target.read_bytes(), reader(target)
    code = f"""
        import numpy as np, taylorik as tk
        rng = np.random.default_rng(1)
        n, m = 200_000, 2
        big = tk.Result(t=np.arange(n) * 0.01, q=rng.standard_normal((n, 3)),
                        desired=rng.standard_normal((n, m)), velocity=rng.standard_normal((n, m)),
                        actual=rng.standard_normal((n, m)), error=rng.standard_normal((n, m)),
                        axes=(0, 1), scheme="taylor", sigma=0.01, h=0.2)
        try:
            big.{method}(sys.argv[1])
        except OSError as exc:
            print("failed:", exc)
            sys.exit(0)
        sys.exit("the save did not fail")
    """
    proc = run_limited(code, 1_000_000, target)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert "File too large" in proc.stdout and target.name in proc.stdout  # names the file
    assert target.read_bytes() == before
    np.testing.assert_array_equal(reader(target), old)
    assert sorted(os.listdir(tmp_path)) == [target.name]   # no temporary file left behind


def test_cli_outputs_survive_a_failed_rerun(tmp_path):
    from taylorik.cli import main

    out = tmp_path / "out"
    assert main(["plan", "--robot", "planar5", "--out", str(out)]) == 0
    names = ["error.png", "motion.png", "result.npz", "trajectory.csv"]
    assert sorted(os.listdir(out)) == names
    before = {n: (out / n).read_bytes() for n in names}
    # σ = 0.5 ms: 20,001 rows, a trajectory.csv of several MB, past the 1 MB limit
    code = """
        from taylorik.cli import main
        sys.exit(main(["plan", "--robot", "planar5", "--sigma", "0.0005", "--out", sys.argv[1]]))
    """
    proc = run_limited(code, 1_000_000, out)
    assert proc.returncode != 0
    assert "File too large" in proc.stderr and "trajectory.csv" in proc.stderr
    assert "Traceback" not in proc.stderr  # a message, not a crash
    assert sorted(os.listdir(out)) == names
    for n in names:
        assert (out / n).read_bytes() == before[n], n


def test_saves_keep_the_file_mode_and_write_through_symlinks(tmp_path):
    target = tmp_path / "run.npz"
    make_result(5).save(target)
    os.chmod(target, 0o640)
    link = tmp_path / "link.npz"
    link.symlink_to(target)
    make_result(7).save(link)
    assert link.is_symlink() and len(tk.Result.load(target).t) == 7
    assert (target.stat().st_mode & 0o777) == 0o640
