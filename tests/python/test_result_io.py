"""Result files: saving never destroys the previous file; loading refuses anything
that is not a consistent taylorik result with an InvalidInputError naming the file."""

import csv
import os
import pathlib
import struct
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

import taylorik as tk

PACKAGE_ROOT = str(pathlib.Path(tk.__file__).resolve().parent.parent)


def make_result(rows: int, dof: int = 3, axes=(0, 1), seed: int = 0, **changes) -> tk.Result:
    """A Result of random numbers (random, so that compression cannot shrink a big one)."""
    rng = np.random.default_rng(seed)
    m = len(axes)
    args = dict(
        t=np.arange(rows) * 0.01,
        q=rng.standard_normal((rows, dof)),
        desired=rng.standard_normal((rows, m)),
        velocity=rng.standard_normal((rows, m)),
        actual=rng.standard_normal((rows, m)),
        error=rng.standard_normal((rows, m)),
        axes=tuple(axes),
        scheme="taylor",
        sigma=0.01,
        h=0.2,
        joint_names=tuple(f"j{i}" for i in range(dof)),
        min_singular_value=0.5,
        min_singular_time=0.1,
        lower=-np.ones(dof),
        upper=np.ones(dof),
    )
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
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join(
            [PACKAGE_ROOT] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        ),
        MPLBACKEND="Agg",
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


# ---- item 5: a failed save leaves the previous file -----------------------------------


@pytest.mark.parametrize(
    "method, reader",
    [
        ("save", lambda p: tk.Result.load(p).q),
        ("to_csv", lambda p: np.loadtxt(p, delimiter=",", skiprows=1)),
    ],
)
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
    assert sorted(os.listdir(tmp_path)) == [target.name]  # no temporary file left behind


def test_cli_outputs_survive_a_failed_rerun(tmp_path):
    from taylorik.cli import main

    out = tmp_path / "out"
    assert main(["plan", "--robot", "planar5", "--out", str(out)]) == 0
    names = ["error.png", "joints.png", "motion.png", "result.npz", "trajectory.csv", "trajectory.yaml"]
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


# ---- item 6: load validates everything and raises only InvalidInputError -------------


def raw(res: tk.Result, tmp_path) -> dict:
    """The arrays of ``res`` as save writes them."""
    res.save(tmp_path / "good.npz")
    with np.load(tmp_path / "good.npz") as z:
        return {k: z[k] for k in z.files}


def write_raw(path, data: dict):
    np.savez(path, **data)
    return path


def test_files_written_by_save_load_back_exactly(tmp_path):
    for res in (
        make_result(6),
        make_result(1, dof=2, axes=(2,), lower=None, upper=None, joint_names=()),
        make_result(4, axes=(0, 1, 2), min_singular_value=float("inf")),
    ):
        res.save(tmp_path / "r.npz")
        back = tk.Result.load(tmp_path / "r.npz")
        for f in ("t", "q", "desired", "velocity", "actual", "error", "error_norm"):
            np.testing.assert_array_equal(getattr(back, f), getattr(res, f))
        for f in (
            "axes",
            "scheme",
            "sigma",
            "h",
            "joint_names",
            "min_singular_value",
            "min_singular_time",
            "max_error",
        ):
            assert getattr(back, f) == getattr(res, f), f
        for f in ("lower", "upper"):
            assert (getattr(back, f) is None) == (getattr(res, f) is None)
        repr(back)
        back.to_csv(tmp_path / "r.csv")


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(sigma=np.array([0.01, 0.02])), r"sigma has shape \(2,\); expected \(\)"),
        (dict(h=np.array(np.nan)), r"h = nan: must be finite"),
        (dict(sigma=np.array("fast")), r"sigma must be a real number"),
        (dict(axes=np.array([7])), r"axes = \[7\]: must be distinct integers 0, 1, 2"),
        (dict(axes=np.array([0, 0])), r"axes = \[0, 0\]: must be distinct"),
        (dict(axes=np.array([0.0, 1.0])), r"axes must be integers"),
        (dict(axes=np.zeros((1, 2), dtype=np.int64)), r"axes has shape \(1, 2\)"),
        (dict(q=np.zeros((4, 3))), r"q has shape \(4, 3\); expected \(6, 3\)"),
        (dict(t=np.zeros((6, 1))), r"t has shape \(6, 1\); expected \(N\+1,\)"),
        (dict(t=np.zeros(0)), r"t has shape \(0,\): N\+1 must be at least 1"),
        (dict(error=np.zeros((6, 3))), r"error has 3 columns for 2 position rows"),
        (dict(desired=np.zeros(6)), r"desired has shape \(6,\); expected \(6, 2\)"),
        (dict(velocity=np.zeros((6, 2), dtype=bool)), r"velocity must be real numbers"),
        (dict(joint_names=np.array(["a", "b"])), r"joint_names has shape \(2,\); expected \(3,\)"),
        (dict(joint_names=np.array([1, 2, 3])), r"joint_names must be text"),
        (dict(lower=np.zeros(2)), r"lower has shape \(2,\); expected \(3,\)"),
        (dict(scheme=np.array(3)), r"scheme must be text"),
        (dict(min_singular_value=np.zeros(3)), r"min_singular_value has shape \(3,\); expected \(\)"),
        (dict(q=None), r"q is missing"),
    ],
)
def test_inconsistent_files_are_refused_naming_the_file_and_the_field(tmp_path, change, match):
    data = raw(make_result(6), tmp_path)
    for k, v in change.items():
        if v is None:
            del data[k]
        else:
            data[k] = v
    path = write_raw(tmp_path / "bad.npz", data)
    with pytest.raises(tk.InvalidInputError, match=match) as info:
        tk.Result.load(path)
    assert "bad.npz" in str(info.value)


def test_an_npy_file_is_refused(tmp_path):
    path = tmp_path / "array.npy"
    np.save(path, np.zeros(3))
    with pytest.raises(tk.InvalidInputError, match="array.npy.*not a readable taylorik result"):
        tk.Result.load(path)


def test_object_arrays_are_refused_without_unpickling(tmp_path):
    data = raw(make_result(6), tmp_path)
    data["scheme"] = np.array([{"x": 1}], dtype=object)
    with pytest.raises(tk.InvalidInputError, match="bad.npz"):
        tk.Result.load(write_raw(tmp_path / "bad.npz", data))


def test_every_flipped_byte_and_every_truncation_gives_a_result_or_invalid_input(tmp_path):
    make_result(6).save(tmp_path / "good.npz")
    good = (tmp_path / "good.npz").read_bytes()
    path = tmp_path / "damaged.npz"
    kinds = set()
    for i in range(0, len(good), 11):  # every 11th byte: all parts of the file, in seconds
        path.write_bytes(good[:i] + bytes([good[i] ^ 0x5A]) + good[i + 1 :])
        try:
            tk.Result.load(path)
            kinds.add("loaded")  # a byte zip ignores, such as a time stamp
        except tk.InvalidInputError as exc:
            assert "damaged.npz" in str(exc)
            kinds.add("refused")
        path.write_bytes(good[:i])  # truncated: always refused
        with pytest.raises(tk.InvalidInputError, match="damaged.npz"):
            tk.Result.load(path)
    assert "refused" in kinds


def test_flipped_byte_in_compressed_data_is_invalid_input_not_zlib_error(tmp_path):
    make_result(6).save(tmp_path / "good.npz")
    good = bytearray((tmp_path / "good.npz").read_bytes())
    with zipfile.ZipFile(tmp_path / "good.npz") as z:
        offset = z.getinfo("q.npy").header_offset
    # the member's deflated data follow its 30-byte local header, name and extra field;
    # bits 1-2 of their first byte are the block type, and 0b11 is none (zlib.error)
    name_length, extra_length = struct.unpack("<HH", good[offset + 26 : offset + 30])
    good[offset + 30 + name_length + extra_length] |= 0b110
    (tmp_path / "flipped.npz").write_bytes(bytes(good))
    with pytest.raises(tk.InvalidInputError, match="flipped.npz.*error: Error -3 while decompressing"):
        tk.Result.load(tmp_path / "flipped.npz")


def test_load_wants_a_path(tmp_path):
    with pytest.raises(tk.InvalidInputError, match="path must be a file path"):
        tk.Result.load(3)  # not file descriptor 3
    with pytest.raises(tk.InvalidInputError, match="not a readable taylorik result.*IsADirectoryError"):
        tk.Result.load(tmp_path)


def test_junk_or_missing_file_is_not_a_readable_result(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    for path in (junk, tmp_path / "missing.npz"):
        with pytest.raises(tk.InvalidInputError, match="not a readable taylorik result"):
            tk.Result.load(path)


# ---- item 9: the CSV header survives joint names with commas and quotes ---------------


def test_csv_header_quotes_joint_names_with_commas_and_quotes(tmp_path):
    names = ("shoulder,pan", 'elbow "lift"', "wrist")
    res = make_result(4, joint_names=names)
    res.to_csv(tmp_path / "r.csv")
    with open(tmp_path / "r.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == res.csv_header()
    assert rows[0][1:4] == [f"q_{n} [rad or m]" for n in names]  # units in the header; unknown here
    assert all(len(row) == len(rows[0]) for row in rows[1:]) and len(rows) == 5
    np.testing.assert_array_equal(np.array(rows[1:], dtype=float)[:, 1:4], res.q)
