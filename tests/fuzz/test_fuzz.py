"""Opt-in fuzz job (scripts/fuzz.sh): mutated URDFs and random plan() arguments.

Whatever comes in, only TaylorIKError subclasses may come out: no other
exception, no crash, no NaN in a returned result. Each test runs
TAYLORIK_FUZZ_EXAMPLES inputs (default 2,500; four tests make 10,000).

Hardening classes after them: deeply nested XML, a cycle in the link graph
away from the root and a link with two parent joints must each be a
URDFError, loaded in a child process so that a crash or a runaway load is a
failure, not the end of the run (TAYLORIK_FUZZ_EXAMPLES / 100 examples for the
nesting, / 50 for each of the other two, at least 5); chains with joint axes at,
near and around ±z must give the same kinematics from the one-pass evaluation
as from KDL (TAYLORIK_FUZZ_EXAMPLES).
"""

import math
import os
import pathlib

import numpy as np
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

import taylorik as tk

EXAMPLES = int(os.environ.get("TAYLORIK_FUZZ_EXAMPLES", "2500"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEEDS = [p.read_text() for p in sorted((ROOT / "urdf").glob("*.urdf"))]
SEEDS.append((ROOT / "tests" / "data" / "features.urdf").read_text())
LINKS = [
    "base_link",
    "tool0",
    "world",
    "link1",
    "link3",
    "l2",
    "l4",
    "finger",
    "camera",
    "free_body",
    "",
    "nope",
    "link6",
]
NUMBERS = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0", "abc", "1 2", "", "3.14.15"]
TOKENS = [
    "<",
    ">",
    "/>",
    "</joint>",
    "<joint>",
    '"',
    "=",
    ' type="floating"',
    ' type="planar"',
    '<mimic joint="j1"/>',
    "<limit/>",
    "&amp;",
    "&bogus;",
    "\x00",
    "é",
    "<!--",
    "]]>",
]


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
                    text = text[: k + 1] + draw(st.sampled_from(NUMBERS)) + text[end:]
        else:
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
    return text


def _check_robot(robot, q):
    for value in (robot.pose(q), robot.jacobian(q)):
        assert np.all(np.isfinite(value)) or not np.all(np.isfinite(q))


@FUZZ
@given(
    text=mutated_urdf(),
    base=st.sampled_from(LINKS),
    tip=st.sampled_from(LINKS),
    q=st.lists(st.floats(-10, 10), min_size=0, max_size=8),
)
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
ODD_FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, 0.5, 0.2, 0.01, 2 / 3]),
)
ANY_VALUE = st.one_of(ODD_FLOATS, st.integers(-5, 5), st.text(max_size=3), st.none(), st.booleans())


@st.composite
def plan_arguments(draw):
    name = draw(st.sampled_from(sorted(ROBOTS)))
    robot = ROBOTS[name]
    dof = draw(st.sampled_from([robot.dof, robot.dof, robot.dof - 1, robot.dof + 1, 0]))
    q0 = draw(
        st.one_of(
            st.lists(st.floats(-4, 4), min_size=dof, max_size=dof),
            st.lists(ODD_FLOATS, min_size=dof, max_size=dof),
            ANY_VALUE,
        )
    )
    sigma = draw(st.one_of(st.sampled_from([0.1, 0.05, 0.02, 0.01]), ANY_VALUE))
    h = draw(st.one_of(st.floats(-0.5, 2.5), ANY_VALUE))
    kw = dict(scheme=draw(st.sampled_from(["taylor", "euler", "rk4", 3, None])))
    if draw(st.booleans()):
        kw["axes"] = draw(
            st.one_of(st.sampled_from(["xy", "xyz", "z", "xx", "", "q", (0, 5), [1]]), st.text(max_size=4))
        )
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
@given(
    rows=st.integers(0, 40),
    cols=st.integers(0, 4),
    axes=st.sampled_from(["x", "xy", "xyz"]),
    fill=ODD_FLOATS,
    sigma=ODD_FLOATS,
    h=st.floats(-1, 1),
    vshape=st.booleans(),
)
def test_random_sample_arrays_raise_only_taylorik_errors(rows, cols, axes, fill, sigma, h, vshape):
    robot = ROBOTS["puma560"]
    desired = np.full((rows, cols), fill) + np.resize(robot.position(np.zeros(6)), cols)
    velocity = np.zeros((rows + (1 if vshape else 0), cols))
    try:
        res = tk.plan_samples(robot, desired, velocity, np.zeros(6), sigma, h, axes=axes)
    except tk.TaylorIKError:
        return
    assert np.all(np.isfinite(res.q))


# ---------------------------------------------------------------------------
# Hardening classes: deep nesting, cycles and two-parent links, axes near ±z.
# ---------------------------------------------------------------------------

# A valid three-link arm the graph and nesting strategies build on.
ARM_LINKS = ["base", "l1", "l2", "tip"]


def _arm_elements():
    return [
        '<link name="base"/>',
        '<link name="l1"/>',
        '<link name="l2"/>',
        '<link name="tip"/>',
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>',
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        '<origin xyz="0.2 0 0" rpy="0.3 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>',
        '<joint name="j3" type="fixed"><parent link="l2"/><child link="tip"/>'
        '<origin xyz="0.1 0 0.05"/></joint>',
    ]


# These loads run in a child process: a stack overflow there is a negative
# return code here, and a walk round a cycle that never ends (today: memory
# grows until std::bad_alloc) meets the child's 2 GiB address-space limit or
# the timeout, instead of taking pytest down with it.
_LOAD_CHILD = r"""
import json, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
import taylorik as tk
case = json.loads(sys.stdin.read())
try:
    tk.Robot.from_urdf(case["text"], case["base"], case["tip"])
    print("LOADED")
except tk.URDFError:
    print("URDFError")
except BaseException as exc:
    print("OTHER", type(exc).__name__, str(exc)[:200])
"""


def _load_in_subprocess(text, base, tip, timeout=120):
    """(return code, first line printed, stderr tail) of loading in a child process;
    code None if it did not finish within ``timeout`` s."""
    import json
    import subprocess
    import sys

    try:
        proc = subprocess.run(
            [sys.executable, "-c", _LOAD_CHILD],
            capture_output=True,
            text=True,
            input=json.dumps({"text": text, "base": base, "tip": tip}),
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return None, "", f"no answer within {timeout} s"
    return proc.returncode, proc.stdout.strip(), proc.stderr[-2000:]


def _assert_urdf_error_in_subprocess(text, base, tip, what):
    code, out, err = _load_in_subprocess(text, base, tip)
    # A negative code is the signal that killed the child (-11: SIGSEGV).
    assert code == 0, f"{what}: the loading process died (code {code}): {err}\n{text[:3000]}"
    assert out == "URDFError", (
        f"{what}: expected URDFError, got {out!r} (base {base!r}, tip {tip!r})\n{text[:3000]}"
    )


@st.composite
def deeply_nested_urdf(draw):
    """The valid arm with ``depth`` nested elements put inside <robot>, a <link>, a
    <joint> or a <visual>; closed or left open (malformed)."""
    depth = draw(st.one_of(st.integers(1, 3000), st.integers(50_000, 250_000)))
    tag = draw(st.sampled_from(["x", "link", "joint", "visual", "origin", "robot", "a:b"]))
    closed = draw(st.booleans())
    attrs = draw(st.sampled_from(["", ' name="n"', ' xyz="0 0 0"']))
    nest = f"<{tag}{attrs}>" * depth + (f"</{tag}>" * depth if closed else "")
    where = draw(st.sampled_from(["robot", "link", "joint", "visual"]))
    parts = _arm_elements()
    if where == "robot":
        parts.insert(draw(st.integers(0, len(parts))), nest)
    elif where == "link":
        parts[1] = f'<link name="l1">{nest}</link>'
    elif where == "joint":
        parts[4] = parts[4].replace("</joint>", nest + "</joint>")
    else:
        parts[2] = f'<link name="l2"><visual>{nest}<geometry><box size="1 1 1"/></geometry></visual></link>'
    return depth, closed, '<robot name="deep">' + "".join(parts) + "</robot>"


# Each example is a child process (and a deep one today takes seconds to crash),
# so no shrinking: the failure message carries the case (depth, text, links).
_NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]
SUBPROCESS = settings(FUZZ, max_examples=max(5, EXAMPLES // 50), phases=_NO_SHRINK)
NESTING = settings(FUZZ, max_examples=max(5, EXAMPLES // 100), phases=_NO_SHRINK)


@NESTING
@given(case=deeply_nested_urdf())
def test_deeply_nested_xml_raises_urdf_error_and_never_crashes(case):
    depth, closed, text = case
    if depth >= 50_000 or not closed:
        _assert_urdf_error_in_subprocess(text, "base", "tip", f"{depth} nested elements, closed={closed}")
    else:
        code, out, err = _load_in_subprocess(text, "base", "tip")
        assert code == 0, f"{depth} nested elements: the loading process died (code {code}): {err}"
        assert out in ("LOADED", "URDFError"), f"{depth} nested elements: {out!r}"


@st.composite
def cyclic_urdf(draw):
    """The valid arm (its root ``base`` untouched) plus a cycle of 1..5 links, each
    with exactly one parent joint, which the root does not reach."""
    size = draw(st.integers(1, 5))
    names = [f"c{i}" for i in range(size)]
    kind = draw(st.sampled_from(["fixed", "revolute", "continuous", "prismatic"]))
    parts = _arm_elements() + [f'<link name="{n}"/>' for n in names]
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    for i, name in enumerate(names):  # c_i -> c_{i+1}, the last back to c_0 (size 1: a self-loop)
        parts.append(
            f'<joint name="cyc{i}" type="{kind}"><parent link="{name}"/>'
            f'<child link="{names[(i + 1) % size]}"/><axis xyz="0 0 1"/>{limit}</joint>'
        )
    parts = draw(st.permutations(parts))
    base = draw(st.sampled_from(ARM_LINKS + names))
    tip = draw(st.sampled_from(ARM_LINKS + names))
    return '<robot name="cyclic">' + "".join(parts) + "</robot>", base, tip


@SUBPROCESS
@given(case=cyclic_urdf())
def test_cycle_not_through_the_root_raises_urdf_error(case):
    text, base, tip = case
    _assert_urdf_error_in_subprocess(text, base, tip, "a cycle in the link graph")


@st.composite
def two_parent_urdf(draw):
    """The valid arm plus one more joint whose child already has a parent joint,
    from any link, possibly a new one or the child itself. (A second joint into
    the root would only make a new root, a valid tree.)"""
    child = draw(st.sampled_from(ARM_LINKS[1:]))
    parent = draw(st.sampled_from(ARM_LINKS + ["extra"]))
    kind = draw(st.sampled_from(["fixed", "revolute", "continuous", "prismatic"]))
    parts = _arm_elements() + [
        '<link name="extra"/>',
        '<joint name="to_extra" type="fixed"><parent link="base"/><child link="extra"/></joint>',
    ]  # one root only
    parts.append(
        f'<joint name="second" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        '<origin xyz="0.1 0.2 0.3"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )
    parts = draw(st.permutations(parts))
    base = draw(st.sampled_from(ARM_LINKS + ["extra"]))
    tip = draw(st.sampled_from(ARM_LINKS + ["extra"]))
    return '<robot name="two_parents">' + "".join(parts) + "</robot>", base, tip


@SUBPROCESS
@given(case=two_parent_urdf())
def test_link_with_two_parent_joints_raises_urdf_error(case):
    text, base, tip = case
    _assert_urdf_error_in_subprocess(text, base, tip, "a link with two parent joints")


NEAR_PI = st.builds(
    lambda sign, exp, u: sign * (math.pi - u * 10.0**-exp),
    st.sampled_from([1.0, -1.0]),
    st.integers(1, 16),
    st.floats(-1, 1),
)
NEAR_ZERO = st.builds(lambda exp, u: u * 10.0**-exp, st.integers(1, 16), st.floats(-1, 1))
ANGLE = st.one_of(
    NEAR_PI,
    NEAR_ZERO,
    st.sampled_from(
        [0.0, math.pi, -math.pi, math.pi / 2, -math.pi / 2, 3.14158, 3.14159, 3.1416, 3.1415, 3.14, 3.141]
    ),
    st.floats(-math.pi, math.pi),
)
TINY = st.one_of(st.just(0.0), NEAR_ZERO)
AXIS = st.one_of(
    st.builds(lambda a, b, s: (a, b, s), TINY, TINY, st.sampled_from([1.0, -1.0])),  # near ±z
    st.sampled_from([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0)]),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
        lambda v: 0.1 < math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    ),
)
OFFSET = st.tuples(*[st.floats(-0.5, 0.5)] * 3)


@st.composite
def near_z_chain(draw):
    """1..7 joints whose origin rpy or axis points them at, near or anywhere around
    ±z, each followed by an offset; the tip behind a rotated fixed joint."""
    n = draw(st.integers(1, 7))
    parts = [f'<link name="l{i}"/>' for i in range(n + 2)]
    size = 0.0
    kinds = []
    for i in range(n + 1):
        kind = draw(st.sampled_from(["revolute", "continuous", "prismatic"])) if i < n else "fixed"
        xyz = draw(OFFSET)
        rpy = tuple(draw(ANGLE) for _ in range(3))
        axis = draw(AXIS)
        size += math.sqrt(sum(v * v for v in xyz))
        kinds.append(kind)
        f = "{:.17g}".format
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i}"/><child link="l{i + 1}"/>'
            f'<origin xyz="{" ".join(map(f, xyz))}" rpy="{" ".join(map(f, rpy))}"/>'
            f'<axis xyz="{" ".join(map(f, axis))}"/>'
            '<limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>'
        )
    qs = draw(
        st.lists(
            st.lists(st.one_of(st.floats(-2 * math.pi, 2 * math.pi), NEAR_PI), min_size=n, max_size=n),
            min_size=1,
            max_size=4,
        )
    )
    # a prismatic joint moves at most |q| ≤ 2π m
    size += sum(2 * math.pi for k in kinds if k == "prismatic")
    return '<robot name="near_z">' + "".join(parts) + "</robot>", f"l{n + 1}", n, size, qs


@FUZZ
@given(case=near_z_chain())
def test_axes_near_z_onepass_equals_kdl(case):
    text, tip, n, size, qs = case
    robot = tk.Robot.from_urdf(text, "l0", tip)  # a valid chain: it must load
    # Rounding only: a few ulps per joint of the unit entries and of the size (m).
    tol = 1e-15 * (1 + size) * n
    for q in qs:
        for what in ("pose", "jacobian"):
            a = getattr(robot, what)(q)
            b = getattr(robot, what)(q, backend="kdl")
            err = float(np.max(np.abs(a - b)))
            assert err <= tol, f"{what}: onepass - kdl = {err:.3g} > {tol:.3g} at q = {q!r}\n{text}"
