"""Opt-in fuzz job (scripts/fuzz.sh): mutated URDFs and random plan() arguments.

Whatever comes in, only TaylorIKError subclasses may come out: no other
exception, no crash, no NaN in a returned result. Each test runs
TAYLORIK_FUZZ_EXAMPLES inputs (default 2,500; four tests make 10,000).
"""

import math
import os
import pathlib

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import taylorik as tk

EXAMPLES = int(os.environ.get("TAYLORIK_FUZZ_EXAMPLES", "2500"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=False,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEEDS = [p.read_text() for p in sorted((ROOT / "urdf").glob("*.urdf"))]
SEEDS.append((ROOT / "tests" / "data" / "features.urdf").read_text())
LINKS = ["base_link", "tool0", "world", "link1", "link3", "l2", "l4", "finger", "camera",
         "free_body", "", "nope", "link6"]
NUMBERS = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0", "abc", "1 2", "", "3.14.15"]
TOKENS = ["<", ">", "/>", "</joint>", "<joint>", '"', "=", " type=\"floating\"", " type=\"planar\"",
          "<mimic joint=\"j1\"/>", "<limit/>", "&amp;", "&bogus;", "\x00", "é", "<!--", "]]>"]


@st.composite
def mutated_urdf(draw):
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["delete", "insert", "duplicate", "number", "token"]))
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 200)))
        if kind == "delete":
            text = text[:i] + text[j:]
        elif kind == "insert":
            text = text[:i] + draw(st.text(max_size=20)) + text[i:]
        elif kind == "duplicate":
            text = text[:j] + text[i:j] + text[j:]
        elif kind == "number":
            k = text.find('"', i)
            if k >= 0:
                end = text.find('"', k + 1)
                if end > k:
                    text = text[:k + 1] + draw(st.sampled_from(NUMBERS)) + text[end:]
        else:
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
    return text


def _check_robot(robot, q):
    for value in (robot.pose(q), robot.jacobian(q)):
        assert np.all(np.isfinite(value)) or not np.all(np.isfinite(q))


@FUZZ
@given(text=mutated_urdf(), base=st.sampled_from(LINKS), tip=st.sampled_from(LINKS),
       q=st.lists(st.floats(-10, 10), min_size=0, max_size=8))
def test_mutated_urdf_raises_only_taylorik_errors(text, base, tip, q):
    try:
        robot = tk.Robot.from_urdf(text, base, tip)
    except tk.TaylorIKError:
        return
    try:
        _check_robot(robot, q)
    except tk.TaylorIKError:
        pass


@FUZZ
@given(text=st.text(max_size=300), base=st.text(max_size=10), tip=st.text(max_size=10))
def test_random_text_raises_only_taylorik_errors(text, base, tip):
    try:
        tk.Robot.from_urdf("<" + text, base, tip)
    except tk.TaylorIKError:
        pass


ROBOTS = {name: tk.load_robot(name) for name in ("planar5", "puma560", "ur5")}
ODD_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                       st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, 0.5, 0.2, 0.01, 2 / 3]))
ANY_VALUE = st.one_of(ODD_FLOATS, st.integers(-5, 5), st.text(max_size=3), st.none(), st.booleans())


@st.composite
def plan_arguments(draw):
    name = draw(st.sampled_from(sorted(ROBOTS)))
    robot = ROBOTS[name]
    dof = draw(st.sampled_from([robot.dof, robot.dof, robot.dof - 1, robot.dof + 1, 0]))
    q0 = draw(st.one_of(
        st.lists(st.floats(-4, 4), min_size=dof, max_size=dof),
        st.lists(ODD_FLOATS, min_size=dof, max_size=dof),
        ANY_VALUE))
    sigma = draw(st.one_of(st.sampled_from([0.1, 0.05, 0.02, 0.01]), ANY_VALUE))
    h = draw(st.one_of(st.floats(-0.5, 2.5), ANY_VALUE))
    kw = dict(scheme=draw(st.sampled_from(["taylor", "euler", "rk4", 3, None])))
    if draw(st.booleans()):
        kw["axes"] = draw(st.one_of(st.sampled_from(["xy", "xyz", "z", "xx", "", "q", (0, 5), [1]]),
                                    st.text(max_size=4)))
    if draw(st.booleans()):
        kw["duration"] = draw(st.one_of(st.floats(0.01, 20), ANY_VALUE))
    if draw(st.booleans()):
        kw["damping"] = draw(st.one_of(st.floats(0, 1), ANY_VALUE))
    if draw(st.booleans()):
        kw["check_h"] = False
    if draw(st.booleans()):
        kw["anchor"] = False
    make = draw(st.sampled_from([tk.paths.tricuspid, tk.paths.astroid, tk.paths.circle]))
    size = draw(st.one_of(st.floats(0.001, 3), ANY_VALUE))
    return robot, make, size, q0, sigma, h, kw


def _steps(sigma, kw):
    duration = kw.get("duration", 10.0)
    try:
        return float(duration) / float(sigma)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return 0.0


@FUZZ
@given(args=plan_arguments())
def test_random_plan_arguments_raise_only_taylorik_errors(args):
    robot, make, size, q0, sigma, h, kw = args
    steps = _steps(sigma, kw)
    assume(not (math.isfinite(steps) and 2e4 < steps < 1e9))  # keep each example fast
    try:
        path = make(size)
        res = tk.plan(robot, path, q0, sigma, h, **kw)
    except tk.TaylorIKError:
        return
    assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.error))


@FUZZ
@given(rows=st.integers(0, 40), cols=st.integers(0, 4), axes=st.sampled_from(["x", "xy", "xyz"]),
       fill=ODD_FLOATS, sigma=ODD_FLOATS, h=st.floats(-1, 1), vshape=st.booleans())
def test_random_sample_arrays_raise_only_taylorik_errors(rows, cols, axes, fill, sigma, h, vshape):
    robot = ROBOTS["puma560"]
    desired = np.full((rows, cols), fill) + np.resize(robot.position(np.zeros(6)), cols)
    velocity = np.zeros((rows + (1 if vshape else 0), cols))
    try:
        res = tk.plan_samples(robot, desired, velocity, np.zeros(6), sigma, h, axes=axes)
    except tk.TaylorIKError:
        return
    assert np.all(np.isfinite(res.q))
