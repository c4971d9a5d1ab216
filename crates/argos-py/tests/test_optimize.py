"""argos.optimize: the trajectory optimisation of the Argos trot (thesis 4.4, Appendix F,
``argos::to::trot``): Table 4-7, the solution's feasibility and physics, the evaluators against
the arrays at the collocation points, the options, and the errors. The comparison with
CasADi+IPOPT on the identical NLP is in test_optimize_reference.py."""

import json
import math
import threading
import time

import numpy as np
import pytest

import argos

MASS = 52.96
G = 9.81
# Table 4-7: commanded -> mean planned forward velocity [m/s].
TABLE_4_7 = {0.2: 0.19, 0.4: 0.39, 0.6: 0.57}


@pytest.fixture(scope="module")
def plans() -> dict[float, argos.TrotPlan]:
    return {vx: argos.optimize(vx) for vx in TABLE_4_7}


@pytest.fixture(scope="module")
def plan(plans: dict[float, argos.TrotPlan]) -> argos.TrotPlan:
    return plans[0.4]


@pytest.mark.parametrize("vx", sorted(TABLE_4_7))
def test_table_4_7(plans: dict[float, argos.TrotPlan], vx: float) -> None:
    p = plans[vx]
    assert p.status == "optimal"
    assert abs(p.mean_vx - TABLE_4_7[vx]) <= 0.02, (vx, p.mean_vx)
    # The planned mean is below the command: the robot starts at vx and stops (v_x <= 0) at T.
    assert p.mean_vx < vx
    assert p.max_violation < 1e-6
    assert all(v < 1e-6 for v in p.violations.values()), p.violations
    assert p.mean_velocity()[0] == pytest.approx(p.mean_vx, abs=1e-15)


def test_appendix_f_problem(plan: argos.TrotPlan) -> None:
    # 4 cycles of 6 segments of 0.3 s: 24 segments, 49 points, 7.2 s.
    assert (plan.num_segments, plan.h, plan.duration) == (24, 0.3, pytest.approx(7.2))
    assert (plan.num_variables, plan.num_constraints) == (1122, 1628)
    assert plan.vx == 0.4
    # IPOPT reaches 799.2838888 on the same NLP (benches/reference/trot_vs_casadi.py).
    assert plan.objective == pytest.approx(799.28389, abs=1e-3)
    assert 0 < plan.iterations < 200
    assert plan.solve_time > 0
    assert 0 <= plan.callback_time <= plan.solve_time
    assert 0 <= plan.linear_solver_time <= plan.solve_time
    groups = {"dynamics (4-58)-(4-59)", "foot box (4-60)", "friction pyramid (4-65)"}
    assert set(plan.violations) >= groups
    assert "TrotPlan(vx=0.4" in repr(plan)


def test_arrays_and_schedule(plan: argos.TrotPlan) -> None:
    n = 2 * plan.num_segments + 1
    assert plan.t.shape == (n,)
    np.testing.assert_allclose(plan.t, np.arange(n) * plan.h / 2, rtol=0, atol=1e-12)
    assert plan.states.shape == plan.derivatives.shape == (n, 12)
    assert plan.feet.shape == plan.forces.shape == (n, 4, 3)
    assert plan.contact.shape == (n, 4) and plan.contact.dtype == np.bool_
    sched = plan.schedule
    assert sched["h"] == 0.3
    # FL and RR swing first (after one double-support segment), FR and RL three segments later.
    assert sched["legs"][0][:3] == [
        {"contact": True, "segments": 1},
        {"contact": False, "segments": 2},
        {"contact": True, "segments": 4},
    ]
    assert sched["legs"][1][:2] == [
        {"contact": True, "segments": 4},
        {"contact": False, "segments": 2},
    ]
    for legs in sched["legs"]:
        assert sum(p["segments"] for p in legs) == plan.num_segments
    # Setup: the initial state is fixed, the final v_x <= 0.
    x0 = plan.states[0]
    np.testing.assert_allclose(x0, [0, 0, 0.9231, 0.4, 0, 0, 0, 0, 0, 0, 0, 0], atol=1e-12)
    assert plan.states[-1, 3] <= 1e-8
    assert np.all(np.abs(plan.states[:, 5]) <= 0.3 + 1e-8)
    assert np.all(np.abs(plan.states[:, 2] - 0.9231) <= 0.05 + 1e-8)
    assert plan.setup["mass"] == MASS and plan.setup["vx"] == 0.4


def test_physics_of_the_solution(plan: argos.TrotPlan) -> None:
    f, feet, contact = plan.forces, plan.feet, plan.contact
    # No force off the ground; normal forces within [0, 3 m g], the friction pyramid.
    assert np.all(f[~contact] == 0.0)
    assert np.all(f[..., 2] >= -1e-8) and np.all(f[..., 2] <= 3 * MASS * G + 1e-6)
    assert np.all(np.abs(f[..., :2]) <= 0.8 * f[..., 2:3] + 1e-8)
    # Stance feet on the ground and still; swing feet above it.
    assert np.all(np.abs(feet[..., 2][contact]) <= 1e-12)
    assert np.all(feet[..., 2] >= -1e-8)
    for leg in range(4):
        for a, b in zip(range(plan.t.size - 1), range(1, plan.t.size)):
            if contact[a, leg] and contact[b, leg]:
                np.testing.assert_array_equal(feet[a, leg], feet[b, leg])
    # Over the horizon the feet carry the weight: the Simpson mean of sum f_z is m g up to the
    # change of momentum m (v_z(T) - v_z(0)) / T.
    n = plan.t.size
    w = np.where(np.arange(n) % 2 == 1, 4.0, 2.0)
    w[0] = w[-1] = 1.0
    w *= plan.h / 6
    impulse = float(np.sum(w * f[..., 2].sum(axis=1)))
    dv = plan.states[-1, 5] - plan.states[0, 5]
    assert impulse - MASS * G * plan.duration == pytest.approx(MASS * dv, abs=1e-4)
    # The state derivatives are those of the SRBD at the points.
    np.testing.assert_allclose(plan.derivatives[:, :3], plan.states[:, 3:6], atol=1e-12)
    np.testing.assert_allclose(
        plan.derivatives[:, 3:6] * MASS, f.sum(axis=1) - [0, 0, MASS * G], atol=1e-9
    )
    # Forward progress: about vx T (the mean planned velocity times the horizon).
    assert plan.states[-1, 0] == pytest.approx(plan.mean_vx * plan.duration, rel=0.05)


def test_evaluators_match_the_arrays_at_the_points(plan: argos.TrotPlan) -> None:
    t = plan.t
    # The state interpolant goes through the nodes and, by the collocation constraint (4-59),
    # through the midpoints.
    np.testing.assert_allclose(plan.state(t), plan.states, rtol=0, atol=1e-7)
    np.testing.assert_allclose(plan.state(t[::2]), plan.states[::2], rtol=0, atol=1e-12)
    for leg, name in enumerate(argos.LEGS):
        np.testing.assert_allclose(plan.foot(name, t), plan.feet[:, leg], rtol=0, atol=1e-12)
        np.testing.assert_allclose(plan.force(leg, t), plan.forces[:, leg], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(plan.foot(leg, t), plan.foot(name.lower(), t))
    # Shapes: a number gives a vector; an array of shape S gives S + (k,).
    s = plan.state(1.5)
    assert s.shape == (12,)
    np.testing.assert_array_equal(plan.state(np.float64(1.5)), s)
    np.testing.assert_array_equal(plan.state([1.5])[0], s)
    grid = np.linspace(0, plan.duration, 12).reshape(3, 4)
    assert plan.state(grid).shape == (3, 4, 12)
    assert plan.foot("RR", grid).shape == plan.force("RR", grid).shape == (3, 4, 3)
    np.testing.assert_array_equal(plan.state(grid)[1, 2], plan.state(grid[1, 2]))
    assert plan.state(np.array([])).shape == (0, 12)
    # Clamped to the horizon.
    np.testing.assert_array_equal(plan.state(-1.0), plan.states[0])
    np.testing.assert_array_equal(plan.state(plan.duration + 5), plan.state(plan.duration))
    # Forces are zero in swing.
    swing = ~plan.contact[:, 0]
    assert np.all(plan.force("FL", t[swing]) == 0.0)


def test_samples_and_mean_velocity(plan: argos.TrotPlan) -> None:
    s = plan.samples(0.01)
    n = round(plan.duration / 0.01) + 1
    assert s["t"].shape == (n,) and s["t"][-1] == pytest.approx(plan.duration)
    assert s["states"].shape == (n, 12)
    assert s["feet"].shape == s["forces"].shape == (n, 4, 3)
    assert s["contact"].shape == (n, 4)
    np.testing.assert_array_equal(s["states"], plan.state(s["t"]))
    np.testing.assert_array_equal(s["feet"][:, 2], plan.foot("RL", s["t"]))
    np.testing.assert_array_equal(s["forces"][:, 1], plan.force("FR", s["t"]))
    # Both diagonal pairs are never in the air at once.
    assert np.all(s["contact"][:, [0, 3]].any(axis=1) | s["contact"][:, [1, 2]].any(axis=1))
    # Appendix F's mean: 1000 samples of linspace(0, T).
    vx = plan.state(np.linspace(0, plan.duration, 1000))[:, 3].mean()
    assert plan.mean_vx == pytest.approx(vx, abs=1e-12)
    assert plan.mean_velocity(50).shape == (3,)


def test_to_json(plan: argos.TrotPlan) -> None:
    d = json.loads(plan.to_json())
    assert d["objective"] == plan.objective and d["iterations"] == plan.iterations
    assert d["status"] == {"kind": "optimal"}
    assert d["num_variables"] == 1122 and d["mean_vx"] == plan.mean_vx
    np.testing.assert_array_equal(np.array(d["plan"]["states"]), plan.states)
    np.testing.assert_array_equal(np.array(d["plan"]["forces"]), plan.forces)
    assert d["setup"]["vx"] == 0.4 and d["setup"]["terrain"] == {"kind": "flat"}
    assert dict((k, v) for k, v in d["violations"]) == plan.violations


def test_options_solve_to_optimal_points() -> None:
    base = argos.optimize(0.4)
    rotated = argos.optimize(0.4, rotate_foot_box=True)
    smooth = argos.optimize(0.4, force_continuity=True)
    for p in (rotated, smooth):
        assert p.status == "optimal" and p.max_violation < 1e-6
        assert abs(p.mean_vx - 0.39) <= 0.02
    # C1 continuity adds rows and can only raise the optimum.
    assert smooth.num_constraints > base.num_constraints
    assert smooth.objective >= base.objective - 1e-6
    assert smooth.violations["force continuity"] < 1e-6
    # A longer horizon: 8 cycles.
    long = argos.optimize(0.4, steps=8)
    assert long.num_segments == 48 and long.status == "optimal"
    assert long.max_violation < 1e-6


def test_step_terrain() -> None:
    step = {"kind": "step", "x": 1.5, "height": 0.04, "width": 0.02}
    p = argos.optimize(0.3, terrain=step)
    assert p.status == "optimal" and p.max_violation < 1e-6
    feet = p.feet
    height = 0.04 / (1 + np.exp(-(feet[..., 0] - 1.5) / 0.02))
    # Stance feet on the terrain, swing feet above it.
    np.testing.assert_allclose(feet[..., 2][p.contact], height[p.contact], atol=1e-12)
    assert np.all(feet[..., 2] >= height - 1e-8)
    assert p.setup["terrain"] == step
    assert argos.optimize(0.3, terrain={"kind": "flat"}).objective == pytest.approx(
        argos.optimize(0.3, terrain="flat").objective, rel=0, abs=0
    )


def test_the_adaptive_barrier_plans_the_same_trot() -> None:
    monotone = argos.optimize(0.4)
    adaptive = argos.optimize(0.4, barrier="adaptive")
    assert adaptive.objective == pytest.approx(monotone.objective, rel=1e-9)
    assert adaptive.mean_vx == pytest.approx(monotone.mean_vx, abs=1e-6)
    assert adaptive.max_violation < 1e-6
    with pytest.raises(ValueError, match='barrier must be "monotone" or "adaptive", got "mehrotra"'):
        argos.optimize(0.4, barrier="mehrotra")


def test_mu_based_bound_multipliers_plan_the_same_trot_in_fewer_iterations() -> None:
    # IPOPT with bound_mult_init_method mu-based: 19 iterations against 25 on this NLP.
    constant = argos.optimize(0.4)
    mu_based = argos.optimize(0.4, bound_mult_init="mu-based")
    assert mu_based.status == "optimal"
    assert mu_based.objective == pytest.approx(constant.objective, rel=1e-9)
    assert mu_based.mean_vx == pytest.approx(constant.mean_vx, abs=1e-6)
    assert mu_based.iterations + 4 <= constant.iterations
    with pytest.raises(ValueError, match='bound_mult_init must be "constant" or "mu-based"'):
        argos.optimize(0.4, bound_mult_init="zero")


def test_invalid_arguments_raise_value_error() -> None:
    with pytest.raises(ValueError, match="NaN or infinite"):
        argos.optimize(math.nan)
    with pytest.raises(ValueError, match="NaN or infinite"):
        argos.optimize(math.inf)
    with pytest.raises(ValueError, match="segment duration h must be positive, got 0"):
        argos.optimize(0.4, h=0.0)
    with pytest.raises(ValueError, match="segment duration h must be positive, got -0.3"):
        argos.optimize(0.4, h=-0.3)
    with pytest.raises(ValueError, match="the schedule has no segments"):
        argos.optimize(0.4, steps=0)
    with pytest.raises(ValueError, match="steps must be a non-negative integer, got -1"):
        argos.optimize(0.4, steps=-1)
    with pytest.raises(ValueError, match="a phase of zero segments"):
        argos.optimize(0.4, swing_segments=0)
    with pytest.raises(ValueError, match="tol must be positive"):
        argos.optimize(0.4, tol=0.0)
    with pytest.raises(ValueError, match="max_iter must be a non-negative integer"):
        argos.optimize(0.4, max_iter=-5)
    with pytest.raises(ValueError, match="unknown terrain kind \"hill\""):
        argos.optimize(0.4, terrain={"kind": "hill"})
    with pytest.raises(ValueError, match="unknown terrain \"stairs\""):
        argos.optimize(0.4, terrain="stairs")
    with pytest.raises(ValueError, match="needs the key \"width\""):
        argos.optimize(0.4, terrain={"kind": "step", "x": 1.0, "height": 0.05})
    with pytest.raises(ValueError, match="must be positive, got 0"):
        argos.optimize(0.4, terrain={"kind": "step", "x": 1.0, "height": 0.05, "width": 0.0})
    with pytest.raises(ValueError, match="must be finite"):
        argos.optimize(0.4, terrain={"kind": "step", "x": math.nan, "height": 0.05, "width": 0.1})
    with pytest.raises(ValueError, match="unknown key \"heigth\""):
        argos.optimize(0.4, terrain={"kind": "step", "x": 1, "heigth": 0.05, "width": 0.1})
    with pytest.raises(TypeError):
        argos.optimize(0.4, terrain=3)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        argos.optimize(0.4, 4)  # type: ignore[misc]  # steps is keyword-only
    # ValueError, not an ArgosError: the argument, not the solver.
    with pytest.raises(ValueError) as e:
        argos.optimize(0.4, h=0.0)
    assert not isinstance(e.value, argos.ArgosError)


def test_evaluator_errors(plan: argos.TrotPlan) -> None:
    with pytest.raises(ValueError, match="unknown leg \"XX\""):
        plan.foot("XX", 1.0)
    with pytest.raises(ValueError, match="leg index must be 0-3"):
        plan.force(4, 1.0)
    with pytest.raises(TypeError):
        plan.foot(1.5, 1.0)
    with pytest.raises(ValueError, match="NaN"):
        plan.state(math.nan)
    with pytest.raises(ValueError, match="NaN"):
        plan.state([0.0, math.nan])
    with pytest.raises(TypeError):
        plan.state("soon")
    with pytest.raises(ValueError, match="dt must be positive"):
        plan.samples(0.0)
    with pytest.raises(ValueError, match="dt must be positive"):
        plan.samples(math.nan)
    with pytest.raises(ValueError, match="at most"):
        plan.samples(1e-9)
    with pytest.raises(ValueError, match="samples must be at least 2"):
        plan.mean_velocity(1)


def test_a_failed_solve_raises_optimize_error() -> None:
    with pytest.raises(argos.OptimizeError) as e:
        argos.optimize(0.4, max_iter=3)
    err = e.value
    assert isinstance(err, argos.ArgosError)
    assert "did not converge: MaxIterations after 3 iterations" in str(err)
    assert "violated constraint groups" in str(err)
    assert err.status == "max_iterations" and err.iterations == 3
    assert err.plan["states"].shape == (49, 12)
    assert err.plan["feet"].shape == err.plan["forces"].shape == (49, 4, 3)
    assert err.plan["contact"].shape == (49, 4)
    assert err.plan["t"][-1] == pytest.approx(7.2)


def test_the_gil_is_released_during_the_solve() -> None:
    ticks = 0
    stop = threading.Event()

    def ticker() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        time.sleep(0.01)
        before = ticks
        t = time.perf_counter()
        p = argos.optimize(0.4, steps=8)
        wall = time.perf_counter() - t
        during = ticks - before
    finally:
        stop.set()
        thread.join()
    assert p.status == "optimal"
    # With the GIL held the ticker could not run during the solve; released, it ticks about
    # once a millisecond (sleep granularity allowing).
    assert during >= 0.25 * wall / 0.001, (during, wall)
