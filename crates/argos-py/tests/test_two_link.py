"""argos.nlp.two_link: the two-link swing-up of thesis 3.6 (argos-to's transcriptions and
interior point, in Rust): results, the decision-vector layout, boundary conditions, bounds,
restarts and errors. The comparison with CasADi+IPOPT is in test_two_link_reference.py."""

import math
import shutil
import threading
import time

import numpy as np
import pytest

import argos
from argos import nlp

# The interior point relaxes every bound by 1e-8 x max(1, |bound|), as IPOPT does: |u| <= 20 N m
# may end 2e-7 beyond (the collocation defects stay below 1e-8).
RELAXED_BOUNDS = 2.5e-7

METHODS = ["trapezoidal", "hermite-simpson", "multiple-shooting"]
GOAL = np.array([math.pi, 0.0, 0.0, 0.0])


def points(method: str, segments: int = 40) -> int:
    return (2 if method == "hermite-simpson" else 1) * segments + 1


def default_guess(method: str, free_time: bool, segments: int = 40) -> np.ndarray:
    """ocp.rs's initial guess: states linear from 0 to the goal over the points, controls 0,
    T = 4 s last if free."""
    n = points(method, segments)
    per_point = np.zeros((n, 6))
    per_point[:, :4] = (np.arange(n) / (n - 1))[:, None] * GOAL  # as ocp.rs rounds it
    z = per_point.ravel()
    return np.append(z, 4.0) if free_time else z


@pytest.fixture(scope="module", params=METHODS)
def reference_solve(request: pytest.FixtureRequest) -> nlp.TwoLinkResult:
    """The shared reference problem: T = 4 s fixed, objective (3-37)."""
    return nlp.two_link(request.param, final_time=4.0)


def test_reference_problem_result(reference_solve: nlp.TwoLinkResult) -> None:
    r = reference_solve
    method = r["method"]
    assert r["status"] == "optimal" and r["success"], r["status_message"]
    assert r["status_message"] is None
    assert r["setup"] == 1 and r["segments"] == 40 and not r["free_time"]
    assert r["final_time"] == 4.0
    assert r["max_violation"] < RELAXED_BOUNDS
    assert 0 < r["iterations"] < 100
    assert r["solve_time"] > 0 and r["objective"] > 0
    # Shapes: nodes, and the point-major decision vector.
    n = points(method)
    assert r["t"].shape == (41,) and r["x"].shape == (41, 4) and r["u"].shape == (41, 2)
    assert r["z"].shape == (6 * n,)
    assert r["constraints"].shape == r["lambda"].shape == ((n - 1) * 4,)
    assert r["z_lower"].shape == r["z_upper"].shape == r["z"].shape
    np.testing.assert_allclose(r["t"], np.linspace(0.0, 4.0, 41), rtol=0, atol=1e-12)
    # Nodes are every point (every other one for Hermite-Simpson, midpoints in between).
    nodes = r["z"].reshape(n, 6)[:: 2 if method == "hermite-simpson" else 1]
    np.testing.assert_array_equal(nodes[:, :4], r["x"])
    np.testing.assert_array_equal(nodes[:, 4:], r["u"])
    # Boundary conditions (fixed variables) and bounds.
    np.testing.assert_array_equal(r["x"][0], np.zeros(4))
    np.testing.assert_allclose(r["x"][-1], GOAL, rtol=0, atol=1e-12)
    u_all = r["z"].reshape(n, 6)[:, 4:]
    assert np.all(np.abs(u_all) <= 20.0 + RELAXED_BOUNDS)
    assert np.all(np.abs(r["z"].reshape(n, 6)[:, 0]) <= 1.5 * math.pi + 1e-8)
    assert np.all(np.abs(r["z"].reshape(n, 6)[:, 1]) <= math.pi + 1e-8)
    assert np.max(np.abs(r["constraints"])) < 1e-8


def test_reference_objective_is_the_methods_quadrature_of_u_squared(
    reference_solve: nlp.TwoLinkResult,
) -> None:
    r = reference_solve
    method, h = r["method"], 4.0 / 40
    n = points(method)
    w = np.sum(r["z"].reshape(n, 6)[:, 4:] ** 2, axis=1)
    if method == "trapezoidal":
        weights = np.full(n, h)
        weights[[0, -1]] = h / 2
    elif method == "hermite-simpson":
        weights = np.where(np.arange(n) % 2 == 1, 4 * h / 6, 2 * h / 6)
        weights[[0, -1]] = h / 6
    else:  # the rectangle rule, controls constant over a segment
        weights = np.full(n, h)
        weights[-1] = 0.0
    assert math.isclose(float(weights @ w), r["objective"], rel_tol=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("setup,free_time", [(1, True), (2, True), (2, False)])
def test_the_setups_of_tables_3_2_and_3_3(method: str, setup: int, free_time: bool) -> None:
    r = nlp.two_link(method, setup=setup, free_time=free_time)
    assert r["status"] == "optimal", r["status_message"]
    assert r["setup"] == setup and r["free_time"] == free_time
    assert r["max_violation"] < RELAXED_BOUNDS
    n = points(method)
    assert r["z"].shape == (6 * n + int(free_time),)
    if free_time:
        assert 1.0 - 1e-7 <= r["final_time"] <= 6.0 + 1e-7 and r["z"][-1] == r["final_time"]
    else:
        assert r["final_time"] == 6.0
    assert r["t"][-1] == pytest.approx(r["final_time"], abs=1e-12)
    np.testing.assert_array_equal(r["x"][0], np.zeros(4))
    np.testing.assert_allclose(r["x"][-1], GOAL, rtol=0, atol=1e-12)
    assert np.all(np.abs(r["u"]) <= 20.0 + RELAXED_BOUNDS)
    if setup == 2:
        # (3-49) with (3-50): the node sum over k = 1..N.
        q, rr = np.array([0.1, 0.01, 0.1, 0.1]), np.array([0.08, 0.08])
        j = np.sum((r["x"][1:] - GOAL) ** 2 @ q + r["u"][1:] ** 2 @ rr)
        assert math.isclose(j, r["objective"], rel_tol=1e-12)


@pytest.mark.parametrize("setup,free_time", [(1, True), (2, False)])
def test_the_default_guess_given_explicitly_gives_the_same_solve(
    setup: int, free_time: bool
) -> None:
    # Two paths in the binding (SwingUp::solve, and the transcription started from a point):
    # from the default guess they are the same solve.
    a = nlp.two_link("hermite-simpson", setup=setup, free_time=free_time)
    b = nlp.two_link(
        "hermite-simpson",
        setup=setup,
        free_time=free_time,
        initial_guess=default_guess("hermite-simpson", free_time),
    )
    assert a["iterations"] == b["iterations"]
    assert a["objective"] == b["objective"]
    np.testing.assert_array_equal(a["z"], b["z"])


def test_restart_from_a_solution_stays_there() -> None:
    a = nlp.two_link("multiple-shooting", final_time=4.0)
    b = nlp.two_link("multiple-shooting", final_time=4.0, initial_guess=a["z"])
    assert b["status"] == "optimal"
    assert b["iterations"] < a["iterations"]
    assert b["objective"] == pytest.approx(a["objective"], rel=1e-9)
    assert np.max(np.abs(b["z"] - a["z"])) < 1e-6


def test_segments_and_final_time_options() -> None:
    r = nlp.two_link("trapezoidal", segments=10, final_time=3.0, setup=2)
    assert r["status"] == "optimal"
    assert r["x"].shape == (11, 4) and r["z"].shape == (66,)
    assert r["final_time"] == 3.0 and not r["free_time"]
    # final_time overrides free_time.
    r = nlp.two_link("trapezoidal", segments=10, final_time=3.0, free_time=True)
    assert r["final_time"] == 3.0


def test_max_iterations_is_a_status() -> None:
    r = nlp.two_link("trapezoidal", final_time=4.0, max_iter=3)
    assert r["status"] == "max_iterations" and not r["success"] and r["iterations"] == 3


def test_errors() -> None:
    with pytest.raises(
        argos.InvalidInputError,
        match=r'unknown method "rk4"; expected one of .*"single-shooting"',
    ):
        nlp.two_link("rk4")
    with pytest.raises(argos.InvalidInputError, match="unknown method"):
        nlp.two_link("Trapezoidal")
    with pytest.raises(argos.InvalidInputError, match="segments must be at least 1, got 0"):
        nlp.two_link(segments=0)
    with pytest.raises(argos.InvalidInputError, match="segments must be at least 1, got -3"):
        nlp.two_link(segments=-3)
    with pytest.raises(argos.InvalidInputError, match="setup must be 1 or 2, got 3"):
        nlp.two_link(setup=3)
    with pytest.raises(argos.InvalidInputError, match="setup 1 .* free final time only"):
        nlp.two_link(setup=1, free_time=False)
    for t in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(argos.InvalidInputError, match="final_time must be positive"):
            nlp.two_link(final_time=t)
    with pytest.raises(argos.InvalidInputError, match="tol must be positive"):
        nlp.two_link(tol=0.0)
    wrong_length = "initial_guess must have 247 elements, got 3"
    with pytest.raises(argos.InvalidInputError, match=wrong_length):
        nlp.two_link(initial_guess=[0.0, 0.0, 0.0])
    bad = default_guess("trapezoidal", free_time=False)
    bad[7] = math.nan
    with pytest.raises(argos.InvalidInputError, match="NaN"):
        nlp.two_link(final_time=4.0, initial_guess=bad)
    with pytest.raises(TypeError):
        nlp.two_link(3)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        nlp.two_link(initial_guess="abc")
    with pytest.raises(TypeError):
        nlp.two_link("trapezoidal", 2)  # type: ignore[misc]  # setup is keyword-only


def rk4_rollout(u: np.ndarray, t_f: float) -> np.ndarray:
    """The states of single shooting, simulated here in numpy: (3-35) with the rods of
    two_link.rs, one RK4 step per segment with u_k held, from hanging at rest."""
    m, l, c, g = 1.0, 0.5, 0.25, 9.81
    inertia = m * l * l / 12.0

    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        q1, q2, w1, w2 = x
        s2, c2 = math.sin(q2), math.cos(q2)
        b11 = 2 * m * l * c * c2 + (2 * inertia + m * c * c + m * (l * l + c * c))
        b12 = m * l * c * c2 + (inertia + m * c * c)
        b22 = inertia + m * c * c
        h = m * l * c
        n1 = -2 * h * s2 * w1 * w2 - h * s2 * w2**2 + g * (
            (m * c + m * l) * math.sin(q1) + m * c * math.sin(q1 + q2)
        )
        n2 = h * s2 * w1**2 + g * m * c * math.sin(q1 + q2)
        det = b11 * b22 - b12**2
        r1, r2 = u[0] - n1, u[1] - n2
        return np.array([w1, w2, (b22 * r1 - b12 * r2) / det, (b11 * r2 - b12 * r1) / det])

    n = len(u)
    h = t_f / n
    xs = [np.zeros(4)]
    for k in range(n):
        x = xs[-1]
        k1 = f(x, u[k])
        k2 = f(x + h / 2 * k1, u[k])
        k3 = f(x + h / 2 * k2, u[k])
        k4 = f(x + h * k3, u[k])
        xs.append(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
    return np.array(xs)


def test_single_shooting_on_a_short_horizon() -> None:
    # Setup 2, T = 1.5 s, N = 20: the controls are the variables, the states are simulated.
    r = nlp.two_link("single-shooting", setup=2, final_time=1.5, segments=20)
    assert r["status"] == "optimal" and r["success"], r["status_message"]
    assert r["method"] == "single-shooting" and not r["free_time"]
    assert r["z"].shape == (40,)
    assert r["t"].shape == (21,) and r["x"].shape == (21, 4) and r["u"].shape == (21, 2)
    # Constraints: x_N = x_F (4 rows), then q1, q2 within their bounds at the nodes 1 .. N-1.
    assert r["constraints"].shape == r["lambda"].shape == (4 + 2 * 19,)
    np.testing.assert_allclose(r["constraints"][:4], GOAL, rtol=0, atol=1e-8)
    np.testing.assert_allclose(r["x"][-1], GOAL, rtol=0, atol=1e-8)
    assert r["max_violation"] < RELAXED_BOUNDS
    # The controls are z, piecewise constant; the last node's is 0 (the (3-49) cost's minimum).
    np.testing.assert_array_equal(r["u"][:-1].ravel(), r["z"])
    np.testing.assert_array_equal(r["u"][-1], [0.0, 0.0])
    assert np.all(np.abs(r["z"]) <= 20.0 + RELAXED_BOUNDS)
    # The states are the RK4 rollout of the controls, recomputed here.
    np.testing.assert_allclose(r["x"], rk4_rollout(r["u"][:-1], 1.5), rtol=0, atol=1e-9)
    # (3-49) with (3-50) over the nodes k = 1..N.
    q, rr = np.array([0.1, 0.01, 0.1, 0.1]), np.array([0.08, 0.08])
    j = np.sum((r["x"][1:] - GOAL) ** 2 @ q + r["u"][1:] ** 2 @ rr)
    assert math.isclose(j, r["objective"], rel_tol=1e-12)
    # From u = 0 it ends at multiple shooting's optimum (the same discretisation with the
    # states as variables), J = 54.87412, as IPOPT does (IPOPT 3.14: 54.8741161 in 394
    # iterations; argos ended at a local optimum of its own, 55.74537, before it treated
    # numerically singular factorisations as IPOPT does).
    assert r["objective"] == pytest.approx(54.87412, rel=1e-5)
    ms = nlp.two_link("multiple-shooting", setup=2, final_time=1.5, segments=20)
    assert ms["status"] == "optimal"
    assert ms["objective"] == pytest.approx(54.87412, rel=1e-5)
    # Started at multiple shooting's controls, single shooting stays at multiple shooting's
    # optimum (the states follow: its nodes are single shooting's rollout).
    warm = nlp.two_link(
        "single-shooting",
        setup=2,
        final_time=1.5,
        segments=20,
        initial_guess=ms["u"][:-1].ravel(),
    )
    assert warm["status"] == "optimal"
    assert warm["objective"] == pytest.approx(ms["objective"], rel=1e-7)
    np.testing.assert_allclose(warm["x"], ms["x"], rtol=0, atol=1e-6)


def test_single_shooting_errors_and_failures() -> None:
    with pytest.raises(argos.InvalidInputError, match="initial_guess must have 40 elements"):
        nlp.two_link("single-shooting", setup=2, final_time=1.5, segments=20, initial_guess=[0.0])
    with pytest.raises(argos.InvalidInputError, match="segments must be at least 1"):
        nlp.two_link("single-shooting", segments=0)
    bad = np.zeros(40)
    bad[3] = math.inf
    with pytest.raises(argos.InvalidInputError, match="not finite"):
        nlp.two_link("single-shooting", setup=2, final_time=1.5, segments=20, initial_guess=bad)
    # One segment: 4 final-state equalities on 2 controls. A status, not an exception.
    r = nlp.two_link("single-shooting", final_time=1.0, segments=1)
    assert r["status"] == "locally_infeasible" and not r["success"]
    assert r["z"].shape == (2,)


def test_the_gil_is_released_during_the_solve() -> None:
    ticks = 0
    stop = threading.Event()

    def ticker() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.002)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        time.sleep(0.01)
        before = ticks
        r = nlp.two_link("multiple-shooting", setup=1)  # about 0.2 s
        during = ticks - before
    finally:
        stop.set()
        thread.join()
    assert r["status"] == "optimal"
    # With the GIL held the ticker could not run during the solve.
    assert during >= 0.2 * r["solve_time"] / 0.002 * 0.5, (during, r["solve_time"])


def test_table_3_1_final_time_rule() -> None:
    """One rule for Python and the CLI (argos_to::two_link::Setup::final_time): setup 1 has a
    free final time only (3.6.1, Table 3-2: the thesis gives it no fixed value), setup 2 a free
    one or one fixed at 6 s (Table 3-3); a given final time fixes either."""
    r = nlp.two_link("trapezoidal", segments=10)
    assert r["setup"] == 1 and r["free_time"] and 1.0 - 1e-7 <= r["final_time"] <= 6.0 + 1e-7
    with pytest.raises(argos.InvalidInputError, match=r"setup 1 \(Table 3-2\) has a free final"):
        nlp.two_link("trapezoidal", segments=10, free_time=False)
    r = nlp.two_link("trapezoidal", segments=10, free_time=False, final_time=4.0)
    assert not r["free_time"] and r["final_time"] == 4.0
    r = nlp.two_link("trapezoidal", setup=2, segments=10, free_time=False)
    assert not r["free_time"] and r["final_time"] == 6.0
    r = nlp.two_link("trapezoidal", setup=2, segments=10)
    assert r["free_time"]


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_the_cli_poses_the_setups_as_python_does() -> None:
    """`argos two-link` and argos.nlp.two_link pose a setup from the one source: the same final
    time and the same solve (setup 1 without a final time is free in both; setup 2 without
    --free-time is fixed at 6 s, as free_time=False)."""
    import json
    import subprocess

    from conftest import REPO_ROOT

    for cli_args, py_kwargs in [
        ([], {}),
        (["--setup", "2"], {"setup": 2, "free_time": False}),
        (["--final-time", "4"], {"final_time": 4.0}),
    ]:
        out = subprocess.run(
            ["cargo", "run", "--release", "-q", "--", "two-link", "--segments", "10", "--json"]
            + cli_args,
            cwd=REPO_ROOT,
            capture_output=True,
            text=True,
            timeout=1200,
        )
        assert out.returncode == 0, out.stderr[-3000:]
        cli = json.loads(out.stdout)
        py = nlp.two_link("trapezoidal", segments=10, **py_kwargs)
        assert ("Free" in cli["final_time_setting"]) == py["free_time"], (cli_args, cli)
        assert cli["final_time"] == py["final_time"], cli_args
        assert cli["iterations"] == py["iterations"] and cli["objective"] == py["objective"]
