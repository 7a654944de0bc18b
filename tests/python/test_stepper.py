"""tk.Stepper, the scheme one control tick at a time, against plan()'s batch loop.

plan() is a loop over the same C++ step (cpp/src/plan.cpp), so a Stepper fed the samples of a
run must reproduce that run bit for bit: every comparison of q and e here is exact
(np.testing.assert_array_equal), not to a tolerance. Row N of res.error is plan()'s evaluation
at the last sample, from which no step is taken; a Stepper has no such call in Python, so the
stepped errors are compared on rows 0 … N−1 and the stepped joints on rows 1 … N.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import taylorik as tk
from taylorik.paper import experiments
from taylorik.paper.experiments import PANDA_Q0

OMEGA = np.array([0.0, 0.0, 0.05])  # rad/s about the base z axis, for the rotating samples


@pytest.fixture(scope="module")
def panda():
    return tk.load_robot("panda")


class Run:
    """One batch run and what a Stepper needs to replay it."""

    def __init__(self, robot, q0, sigma, h, task, startup, res, R=None, W=None, scheme="taylor"):
        self.robot, self.q0, self.sigma, self.h, self.task = robot, np.asarray(q0, float), sigma, h, task
        self.startup, self.res, self.R, self.W, self.scheme = startup, res, R, W, scheme

    @property
    def N(self):
        return len(self.res.t) - 1

    def stepper(self, **options):
        return tk.Stepper(
            self.robot,
            self.q0,
            self.sigma,
            self.h,
            self.scheme,
            task=self.task,
            startup=self.startup,
            **options,
        )

    def args(self, k):
        """step()'s positional arguments at sample k: p, pdot (and R, omega for pose tasks)."""
        r = self.res
        return (r.desired[k], r.velocity[k]) + (() if self.R is None else (self.R[k], self.W[k]))

    def keywords(self, st, k):
        """next= while an rk4 start-up needs the sample at t_{k+1}."""
        return {"next": self.args(k + 1)} if self.startup == "rk4" and st.in_startup else {}


def rotating_samples(robot, q0, sigma, path=tk.paths.astroid(a=0.1), duration=10.0):
    """The anchored path of plan() with R_d(t) = exp(t ω) R(q0), ω = OMEGA (base frame)."""
    t = np.arange(int(round(duration / sigma)) + 1) * sigma
    p = path.position(t) + (robot.position(q0) - path.shape(np.zeros(1))[0])
    R = Rotation.from_rotvec(t[:, None] * OMEGA).as_matrix() @ robot.pose(q0)[:3, :3]
    return p, path.velocity(t), R, np.tile(OMEGA, (t.size, 1))


CASES = [
    "puma560-xyz",
    "planar5-xy",
    "panda-pose",
    "panda-pose-free-z",
    "panda-pose-rotating",
    "panda-pose-free-z-rotating",
]
STARTUPS = ["euler", "rk4"]
_cache = {}


def make_run(case, startup, panda_robot=None):
    key = (case, startup)
    if key in _cache:
        return _cache[key]
    if case == "puma560-xyz":
        setup = experiments.puma560(sigma=0.01, h=0.2)
        task = tk.PositionTask("xyz")
        run = Run(
            setup.robot, setup.q0, setup.sigma, setup.h, task, startup, setup.run(task=task, startup=startup)
        )
    elif case == "planar5-xy":
        setup = experiments.five_link()  # sigma 0.01 s, h 0.15, tricuspid a = 0.5 m
        task = tk.PositionTask("xy")
        run = Run(
            setup.robot, setup.q0, setup.sigma, setup.h, task, startup, setup.run(task=task, startup=startup)
        )
    else:
        robot = panda_robot or tk.load_robot("panda")
        task = tk.PoseTask(free_axis="z") if "free-z" in case else tk.PoseTask()
        sigma, h = 0.01, 0.2
        if case.endswith("rotating"):
            p, v, R, W = rotating_samples(robot, PANDA_Q0, sigma)
            res = tk.plan_samples(
                robot, p, v, PANDA_Q0, sigma, h, task=task, orientation=R, angular_velocity=W, startup=startup
            )
        else:
            res = tk.plan(
                robot, tk.paths.astroid(a=0.1), PANDA_Q0, sigma=sigma, h=h, task=task, startup=startup
            )
            # plan() holds the orientation at q0's with zero angular velocity: the same samples
            R = np.broadcast_to(robot.pose(PANDA_Q0)[:3, :3], (len(res.t), 3, 3))
            W = np.zeros((len(res.t), 3))
        run = Run(robot, PANDA_Q0, sigma, h, task, startup, res, R, W)
    _cache[key] = run
    return run


@pytest.fixture(params=[(c, s) for c in CASES for s in STARTUPS], ids=lambda p: f"{p[0]}-{p[1]}")
def run(request, panda):
    return make_run(*request.param, panda_robot=panda)


def replay(run, st, *, closed_loop=False, out=None):
    """Step st over the run's samples; the returned q_{k+1} and e_k, stacked."""
    qs, errors = [], []
    q = run.q0
    for k in range(run.N):
        kw = run.keywords(st, k)
        if closed_loop:
            kw["q_measured"] = q
        if out is not None:
            kw["out"] = out
        q = st.step(*run.args(k), **kw)
        if out is not None:
            assert q is out  # returned, not a copy
        qs.append(np.array(q))
        errors.append(np.array(st.error))
    return np.array(qs), np.array(errors)


# ---------------------------------------------------------------------------------------------
# stepping == batch


def test_stepping_matches_batch_bit_for_bit(run):
    st = run.stepper()
    assert st.in_startup and st.steps == 0 and st.status == "ok"
    qs, errors = replay(run, st)
    np.testing.assert_array_equal(qs, run.res.q[1:])
    np.testing.assert_array_equal(errors, run.res.error[:-1])
    assert st.steps == run.N and st.status == "ok" and not st.in_startup
    np.testing.assert_array_equal(st.q, run.res.q[-1])


@pytest.mark.parametrize(
    "case, startup",
    [
        ("puma560-xyz", "euler"),
        ("planar5-xy", "rk4"),
        ("panda-pose", "rk4"),
        ("panda-pose-free-z-rotating", "euler"),
    ],
)
def test_closed_loop_with_its_own_output_matches_open_loop(case, startup, panda):
    # q_measured = the previous return value is the q_k the Stepper holds anyway: same run.
    run = make_run(case, startup, panda)
    qs, errors = replay(run, run.stepper(), closed_loop=True)
    np.testing.assert_array_equal(qs, run.res.q[1:])
    np.testing.assert_array_equal(errors, run.res.error[:-1])


@pytest.mark.parametrize("case, startup", [("puma560-xyz", "rk4"), ("panda-pose-rotating", "rk4")])
def test_out_writes_into_the_given_array_and_returns_it(case, startup, panda):
    run = make_run(case, startup, panda)
    buffer = np.full(run.robot.dof, np.nan)
    qs, _ = replay(run, run.stepper(), out=buffer)  # replay asserts the identity at every step
    np.testing.assert_array_equal(qs, run.res.q[1:])
    np.testing.assert_array_equal(buffer, run.res.q[-1])


@pytest.mark.parametrize("case, startup", [("puma560-xyz", "rk4"), ("panda-pose-free-z", "euler")])
def test_reset_reproduces_the_run(case, startup, panda):
    run = make_run(case, startup, panda)
    st = run.stepper()
    for k in range(7):  # part way, past the start-up
        st.step(*run.args(k), **run.keywords(st, k))
    assert st.steps == 7
    st.reset(run.q0)
    assert st.steps == 0 and st.in_startup and st.status == "ok" and st.message == ""
    assert st.min_singular_value == np.inf and not st.error.any()  # e is zero before a step
    np.testing.assert_array_equal(st.q, run.q0)
    first = replay(run, st)
    st.reset(run.q0)
    second = replay(run, st)
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(second[0], run.res.q[1:])


def test_state_before_and_along_a_run(panda):
    run = make_run("panda-pose", "rk4", panda)
    st = run.stepper()
    # before the first step: a zero error, q_0, nothing watched
    assert st.steps == 0 and st.status == "ok" and st.message == "" and st.in_startup
    assert st.error.shape == (6,) and not st.error.any() and st.min_singular_value == np.inf
    np.testing.assert_array_equal(st.q, PANDA_Q0)
    for k in range(6):
        q = st.step(*run.args(k), **run.keywords(st, k))
        assert st.steps == k + 1
        assert st.in_startup == (k + 1 < 4)  # Taylor: 4 start-up steps (s − 1 = 4)
        np.testing.assert_array_equal(st.q, q)  # the new q_k is the value just returned
        assert st.error.shape == (6,)
        assert np.isfinite(st.min_singular_value) and st.min_singular_value > 0


@pytest.mark.parametrize("case", ["puma560-xyz", "planar5-xy", "panda-pose", "panda-pose-free-z"])
def test_min_singular_value_matches_plan(case, panda):
    # A Stepper stepped over samples 0 … N−1 has watched q_0 … q_{N−1}; plan() on all N+1 samples
    # also watches q_N (its evaluation at the last sample). So the exact comparison is with
    # plan_samples on samples 0 … N−1: N−1 steps and the evaluation at q_{N−1}, the same
    # configurations, hence the same minimum (bit for bit: the same SVD at the same q).
    run = make_run(case, "euler", panda)
    st = run.stepper()
    replay(run, st)
    r, n = run.res, run.N
    extra = {} if run.R is None else {"orientation": run.R[:n], "angular_velocity": run.W[:n]}
    head = tk.plan_samples(
        run.robot,
        r.desired[:n],
        r.velocity[:n],
        run.q0,
        run.sigma,
        run.h,
        task=run.task,
        startup=run.startup,
        **extra,
    )
    np.testing.assert_array_equal(head.q, r.q[:n])
    assert st.min_singular_value == head.min_singular_value
    assert st.min_singular_time == head.min_singular_time
    # against the full run: one configuration fewer watched, so no smaller; equal unless the
    # full run's minimum is at its last sample
    assert st.min_singular_value >= r.min_singular_value
    if r.min_singular_time < r.t[-1]:
        assert st.min_singular_value == r.min_singular_value


# ---------------------------------------------------------------------------------------------
# bad input


def pose_stepper(panda, **options):
    return tk.Stepper(panda, PANDA_Q0, 0.01, 0.2, task=tk.PoseTask(), **{"startup": "euler", **options})


def pose_sample(panda):
    return panda.position(PANDA_Q0), np.zeros(3), panda.pose(PANDA_Q0)[:3, :3], np.zeros(3)


def assert_untouched(st, q0):
    """A refused call changed nothing: no step taken, no failure latched."""
    assert st.steps == 0 and st.status == "ok"
    np.testing.assert_array_equal(st.q, q0)


R_NOT_ORTHONORMAL = np.eye(3) + np.diag([1e-6, 0, 0])  # off by 1e-6 (the check is to 1e-9)


@pytest.mark.parametrize(
    "label, change, match",
    [
        pytest.param(*c, id=c[0])
        for c in [
            ("p of 2 entries", lambda a: (np.zeros(2),) + a[1:], r"\bp\b"),
            ("pdot of 4 entries", lambda a: (a[0], np.zeros(4)) + a[2:], r"pdot"),
            ("R 2x2", lambda a: a[:2] + (np.eye(2), a[3]), r"\bR\b"),
            ("R 3x4", lambda a: a[:2] + (np.zeros((3, 4)), a[3]), r"\bR\b"),
            ("R flat 9", lambda a: a[:2] + (np.eye(3).ravel(), a[3]), r"\bR\b"),
            ("omega of 2 entries", lambda a: a[:3] + (np.zeros(2),), r"omega"),
            ("R with det -1", lambda a: a[:2] + (-a[2], a[3]), r"\bR\b.*rotation"),
            (
                "R not orthonormal by 1e-6",
                lambda a: a[:2] + (R_NOT_ORTHONORMAL @ a[2], a[3]),
                r"\bR\b.*rotation",
            ),
            ("R with NaN", lambda a: a[:2] + (np.full((3, 3), np.nan), a[3]), r"\bR\b"),
            ("omega with NaN", lambda a: a[:3] + (np.array([np.nan, 0, 0]),), r"omega"),
            ("no R, no omega", lambda a: a[:2], r"R, omega"),
            ("R without omega", lambda a: a[:3], r"R, omega"),
        ]
    ],
)
def test_pose_step_refuses_bad_samples(panda, label, change, match):
    st = pose_stepper(panda)
    with pytest.raises(tk.InvalidInputError, match=match):
        st.step(*change(pose_sample(panda)))
    assert_untouched(st, PANDA_Q0)


def test_position_task_refuses_orientation(puma560):
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, task=tk.PositionTask("xyz"), startup="euler")
    p = puma560.position(np.zeros(6))
    with pytest.raises(tk.InvalidInputError, match=r"no orientation rows: pass no R"):
        st.step(p, np.zeros(3), np.eye(3), np.zeros(3))
    with pytest.raises(tk.InvalidInputError, match=r"pass no R or omega"):
        st.step(p, np.zeros(3), omega=np.zeros(3))
    assert_untouched(st, np.zeros(6))


def test_rk4_startup_needs_next(puma560, panda):
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="rk4")
    p = puma560.position(np.zeros(6))
    with pytest.raises(tk.InvalidInputError, match=r"startup = 'rk4' needs the next sample.*next="):
        st.step(p, np.zeros(3))
    with pytest.raises(tk.InvalidInputError, match=r"next must be \(p, pdot\)"):
        st.step(p, np.zeros(3), next=(p, np.zeros(3), np.eye(3)))
    with pytest.raises(tk.InvalidInputError, match=r"next: p and pdot must have 3 entries"):
        st.step(p, np.zeros(3), next=(p[:2], np.zeros(3)))
    assert_untouched(st, np.zeros(6))
    sp = pose_stepper(panda, startup="rk4")
    a = pose_sample(panda)
    with pytest.raises(tk.InvalidInputError, match=r"next: R is not a rotation"):
        sp.step(*a, next=(a[0], a[1], -a[2], a[3]))
    assert_untouched(sp, PANDA_Q0)


def test_next_without_orientation_for_a_pose_task_names_next(panda):
    # next=(p, pdot) for a pose task lacks R_next and omega_next; the message should say that
    # it is next that lacks them (the current sample has them).
    sp = pose_stepper(panda, startup="rk4")
    a = pose_sample(panda)
    with pytest.raises(tk.InvalidInputError, match=r"next"):
        sp.step(*a, next=a[:2])
    assert_untouched(sp, PANDA_Q0)


@pytest.mark.parametrize(
    "q_measured, match",
    [
        (np.zeros(5), r"q_measured has 5 entries"),
        (np.array([0, 0, np.nan, 0, 0, 0.0]), r"q_measured\[2\] is nan"),
    ],
    ids=["wrong length", "NaN"],
)
def test_q_measured_checked(puma560, q_measured, match):
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler")
    with pytest.raises(tk.InvalidInputError, match=match):
        st.step(puma560.position(np.zeros(6)), np.zeros(3), q_measured=q_measured)
    assert_untouched(st, np.zeros(6))


@pytest.mark.parametrize(
    "p, pdot",
    [
        (np.array([np.nan, 0, 0]), np.zeros(3)),
        (np.array([np.inf, 0, 0]), np.zeros(3)),
        (None, np.array([0, np.nan, 0])),
    ],
    ids=["p NaN", "p inf", "pdot NaN"],
)
def test_non_finite_p_or_pdot_is_bad_input(puma560, p, pdot):
    # A non-finite sample is an input error, as plan() has it ("desired row r has a non-finite
    # entry") and as step() has it for omega ("omega must be finite"); it should not be
    # reported as a divergence of the run, nor leave the Stepper failed until reset.
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler")
    p = puma560.position(np.zeros(6)) if p is None else p
    with pytest.raises(tk.InvalidInputError, match=r"p|pdot"):
        st.step(p, pdot)
    assert_untouched(st, np.zeros(6))


@pytest.mark.parametrize(
    "out", [np.zeros(5), np.zeros(12)[::2], np.zeros((2, 3))], ids=["length 5", "strided", "2-d"]
)
def test_bad_out_is_refused_before_the_step(puma560, out):
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler")
    with pytest.raises(tk.InvalidInputError, match=r"out must be"):
        st.step(puma560.position(np.zeros(6)), np.zeros(3), out=out)
    # refused, so no step may have been taken (else q_1 is lost to the caller)
    assert_untouched(st, np.zeros(6))


def test_read_only_out_is_refused_before_the_step(puma560):
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler")
    out = np.zeros(6)
    out.flags.writeable = False
    with pytest.raises(tk.InvalidInputError, match=r"out must be a writeable"):
        st.step(puma560.position(np.zeros(6)), np.zeros(3), out=out)
    assert_untouched(st, np.zeros(6))


@pytest.mark.parametrize(
    "out",
    [np.zeros(6, dtype=np.float32), np.zeros(6, dtype=np.int64), [0.0] * 6],
    ids=["float32", "int64", "list"],
)
def test_out_of_another_type_is_written_or_refused(puma560, out):
    # Either q_{k+1} ends up in the caller's out, or the call is refused: never a silent
    # "success" that returns the caller's array unchanged.
    st = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler")
    p, pdot = puma560.position(np.zeros(6)), np.array([0.1, 0.0, 0.0])  # a step that moves
    expected = tk.Stepper(puma560, np.zeros(6), 0.01, 0.2, startup="euler").step(p, pdot)
    assert np.abs(expected).max() > 1e-4  # so that an untouched out cannot pass for q_1
    try:
        returned = st.step(p, pdot, out=out)
    except tk.InvalidInputError as exc:
        assert "out" in str(exc)
        assert_untouched(st, np.zeros(6))
    else:
        assert returned is out
        # float32 holds q_1 to its precision (rel. 6e-8); an int array cannot hold it at all,
        # so for it only a refusal can pass
        np.testing.assert_allclose(np.asarray(out, dtype=float), expected, rtol=1e-6, atol=1e-7)


def test_step_after_a_failed_step_until_reset(planar5):
    # planar5 stretched out along x: every joint moves the tip along y only, the xy Jacobian has
    # rank 1, its smallest singular value is 0 < singular_threshold, and the run is undamped.
    st = tk.Stepper(planar5, np.zeros(5), 0.01, 0.15, task=tk.PositionTask("xy"), startup="euler")
    p = planar5.position(np.zeros(5))[:2]
    with pytest.raises(tk.SingularityError, match=r"singular at step 0.*singular_threshold") as info:
        st.step(p, np.zeros(2))
    assert info.value.step == 0 and info.value.time == 0.0
    np.testing.assert_array_equal(info.value.q, np.zeros(5))
    assert st.status == "singular" and "singular" in st.message and st.steps == 0
    for _ in range(2):  # every later step, whatever its input, until reset
        with pytest.raises(tk.InvalidInputError, match=r"step\(\) after a failed step.*reset\(q0\)"):
            st.step(p, np.zeros(2))
    # reset to the same singular start: a SingularityError again (the latch is cleared) ...
    st.reset(np.zeros(5))
    assert st.status == "ok" and st.message == ""
    with pytest.raises(tk.SingularityError):
        st.step(p, np.zeros(2))
    # ... and to a regular start the run goes on, as plan() has it
    run = make_run("planar5-xy", "euler")
    st.reset(run.q0)
    qs, errors = replay(run, st)
    np.testing.assert_array_equal(qs, run.res.q[1:])


def test_task_with_more_rows_than_joints(planar5):
    with pytest.raises(tk.InvalidInputError, match=r"task PoseTask\(\) has 6 rows.*5 joints"):
        tk.Stepper(planar5, np.full(5, 0.1), 0.01, 0.15, task=tk.PoseTask())
    # (a free-axis task has 5 rows: allowed on 5 joints; what it meets there is a singularity
    # matter, not a shape one)


def test_free_axis_must_be_x_y_or_z():
    with pytest.raises(tk.InvalidInputError, match=r"free_axis = 'w'"):
        tk.PoseTask(free_axis="w")
    assert tk.PoseTask(free_axis="y").free_axis == "y" and tk.PoseTask().free_axis is None


def test_free_axis_of_another_type_is_bad_input():
    # Every error on a bad input is an InvalidInputError naming the parameter (README, "When
    # things go wrong"); a non-str free_axis falls through to pybind11's cast.
    with pytest.raises(tk.InvalidInputError, match=r"free_axis"):
        tk.PoseTask(free_axis=2)


def test_task_must_be_a_task(puma560):
    with pytest.raises(tk.InvalidInputError, match=r"task must be a taylorik.PositionTask"):
        tk.Stepper(puma560, np.zeros(6), task="xyz")
    with pytest.raises(tk.InvalidInputError, match=r"q0 has shape \(5,\)"):
        tk.Stepper(puma560, np.zeros(5))
