"""argos.nlp: argos's interior point on problems given as Python callbacks (cyipopt's
conventions), its errors, and the built-in test problems with their known optima."""

import math
from typing import Any, Callable

import numpy as np
import pytest

import argos
import argos.nlp
from argos import nlp

# ---------------------------------------------------------------------------------------------
# HS071 (Hock & Schittkowski problem 71, the example of IPOPT and cyipopt):
#   min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  |x|^2 = 40,  1 <= x <= 5
# ---------------------------------------------------------------------------------------------

# The interior point relaxes every bound by 1e-8 x max(1, |bound|), as IPOPT does: HS071's active
# g0 >= 25 ends 2.5e-7 below 25 (IPOPT's too), so its largest violation is that.
RELAXED_HS071 = 3e-7

HS071_X = np.array([1.0, 4.74299964, 3.82114998, 1.37940829])
HS071_F = 17.0140173
HS071_LAMBDA = np.array([-0.55229366, 0.16146856])
# IPOPT's documented bound multipliers at the solution.
HS071_Z_LOWER = np.array([1.08787121, 0.0, 0.0, 0.0])

HS071_JAC_ROWS = np.array([0, 0, 0, 0, 1, 1, 1, 1])
HS071_JAC_COLS = np.array([0, 1, 2, 3, 0, 1, 2, 3])
# The lower triangle, row by row.
HS071_HESS_ROWS, HS071_HESS_COLS = np.tril_indices(4)


def hs071_objective(x: np.ndarray) -> float:
    return float(x[0] * x[3] * np.sum(x[0:3]) + x[2])


def hs071_gradient(x: np.ndarray) -> np.ndarray:
    return np.array(
        [
            x[0] * x[3] + x[3] * np.sum(x[0:3]),
            x[0] * x[3],
            x[0] * x[3] + 1.0,
            x[0] * np.sum(x[0:3]),
        ]
    )


def hs071_constraints(x: np.ndarray) -> np.ndarray:
    return np.array([np.prod(x), np.dot(x, x)])


def hs071_jacobian(x: np.ndarray) -> np.ndarray:
    # Entries (0, j): prod(x) / x_j, (1, j): 2 x_j.
    products = [x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2]]
    return np.concatenate([products, 2 * x])


def hs071_hessian_dense(x: np.ndarray, lagrange: np.ndarray, obj_factor: float) -> np.ndarray:
    h = obj_factor * np.array(
        [
            [2 * x[3], 0, 0, 0],
            [x[3], 0, 0, 0],
            [x[3], 0, 0, 0],
            [2 * x[0] + x[1] + x[2], x[0], x[0], 0],
        ]
    )
    h = h + lagrange[0] * np.array(
        [
            [0, 0, 0, 0],
            [x[2] * x[3], 0, 0, 0],
            [x[1] * x[3], x[0] * x[3], 0, 0],
            [x[1] * x[2], x[0] * x[2], x[0] * x[1], 0],
        ]
    )
    h = h + lagrange[1] * 2 * np.eye(4)
    return h  # lower triangle; the upper is 0


def hs071_hessian(x: np.ndarray, lagrange: np.ndarray, obj_factor: float) -> np.ndarray:
    return hs071_hessian_dense(x, lagrange, obj_factor)[HS071_HESS_ROWS, HS071_HESS_COLS]


def hs071(**overrides: Any) -> dict[str, Any]:
    """The keyword arguments of ``nlp.solve`` for HS071 from IPOPT's start (1, 5, 5, 1)."""
    kw: dict[str, Any] = dict(
        objective=hs071_objective,
        gradient=hs071_gradient,
        x0=[1.0, 5.0, 5.0, 1.0],
        constraints=hs071_constraints,
        jacobian=hs071_jacobian,
        jacobian_structure=(HS071_JAC_ROWS, HS071_JAC_COLS),
        hessian=hs071_hessian,
        hessian_structure=(HS071_HESS_ROWS, HS071_HESS_COLS),
        lb=[1.0] * 4,
        ub=[5.0] * 4,
        cl=[25.0, 40.0],
        cu=[np.inf, 40.0],
    )
    kw.update(overrides)
    return kw


def solve_kw(kw: dict[str, Any]) -> Any:
    kw = dict(kw)
    return nlp.solve(kw.pop("objective"), kw.pop("gradient"), kw.pop("x0"), **kw)


def _fd(fun: Callable[[np.ndarray], Any], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of ``fun`` at x: one column per variable."""
    cols = []
    for j in range(len(x)):
        e = np.zeros_like(x)
        e[j] = h
        cols.append((np.asarray(fun(x + e), float) - np.asarray(fun(x - e), float)) / (2 * h))
    return np.array(cols).T


def test_hs071_derivatives_of_the_test_equal_finite_differences():
    # The callbacks below are the reference's input: check them before trusting a solve.
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.uniform(1.0, 5.0, 4)
        lam = rng.normal(size=2)
        sigma = rng.uniform(0.5, 2.0)
        grad_fd = _fd(hs071_objective, x)
        np.testing.assert_allclose(hs071_gradient(x), grad_fd, rtol=1e-7, atol=1e-7)
        jac = np.zeros((2, 4))
        jac[HS071_JAC_ROWS, HS071_JAC_COLS] = hs071_jacobian(x)
        np.testing.assert_allclose(jac, _fd(hs071_constraints, x), rtol=1e-7, atol=1e-6)

        def lagrangian_gradient(y: np.ndarray) -> np.ndarray:
            j = np.zeros((2, 4))
            j[HS071_JAC_ROWS, HS071_JAC_COLS] = hs071_jacobian(y)
            return sigma * hs071_gradient(y) + j.T @ lam

        h = hs071_hessian_dense(x, lam, sigma)
        h_fd = np.tril(_fd(lagrangian_gradient, x))
        np.testing.assert_allclose(np.tril(h), h_fd, rtol=1e-6, atol=1e-6)


def test_hs071_through_python_callbacks_matches_ipopt():
    res = solve_kw(hs071())
    assert res["status"] == "optimal" and res["success"], res["status_message"]
    assert res["status_message"] is None
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)
    assert res["objective"] == pytest.approx(HS071_F, abs=1e-6)
    np.testing.assert_allclose(res["lambda"], HS071_LAMBDA, atol=1e-6)
    np.testing.assert_allclose(res["z_lower"], HS071_Z_LOWER, atol=1e-6)
    np.testing.assert_allclose(res["z_upper"], 0.0, atol=1e-6)
    np.testing.assert_allclose(res["constraints"], [25.0, 40.0], atol=1e-7)
    assert res["max_violation"] <= RELAXED_HS071
    for key in ("x", "z_lower", "z_upper"):
        assert res[key].shape == (4,) and res[key].dtype == np.float64
    assert res["lambda"].shape == (2,) and res["constraints"].shape == (2,)
    # IPOPT takes 8 iterations from this start; so does argos.
    assert 1 <= res["iterations"] <= 15
    log = res["log"]
    assert set(log) == {
        "objective",
        "primal_infeasibility",
        "dual_infeasibility",
        "mu",
        "alpha",
        "delta_w",
    }
    for v in log.values():
        assert v.shape == (res["iterations"],)
    assert log["objective"][-1] == pytest.approx(res["objective"])
    assert 0.0 < res["callback_time"] <= res["solve_time"]
    assert 0.0 < res["linear_solver_time"] <= res["solve_time"]


def test_hs071_callbacks_agree_with_the_builtin_problem():
    py = solve_kw(hs071())
    native = nlp.solve_test_problem("Hs071")
    assert native["name"] == "Hs071"
    assert native["optimum"] == pytest.approx(HS071_F, abs=1e-6)
    assert py["iterations"] == native["iterations"]
    np.testing.assert_allclose(py["x"], native["x"], atol=1e-9)
    np.testing.assert_allclose(py["lambda"], native["lambda"], atol=1e-9)


def test_hs071_with_cyipopt_style_structure_callables_and_dense_defaults():
    # Structures as callables (cyipopt's jacobianstructure / hessianstructure), as lists.
    res = solve_kw(
        hs071(
            jacobian_structure=lambda: (list(HS071_JAC_ROWS), list(HS071_JAC_COLS)),
            hessian_structure=lambda: np.nonzero(np.tril(np.ones((4, 4)))),
        )
    )
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)
    # No structures: dense Jacobian row by row (a (2, 4) array may be returned), dense lower
    # triangle in the order of numpy.tril_indices, values as lists.
    res = solve_kw(
        hs071(
            jacobian=lambda x: np.stack([np.prod(x) / x, 2 * x]),
            jacobian_structure=None,
            hessian=lambda x, lam, s: hs071_hessian(x, lam, s).tolist(),
            hessian_structure=None,
        )
    )
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)


def test_sparse_structures_with_duplicates_are_summed():
    # min sum (x_i - i)^2 + x0 x4 over 5 variables, unconstrained: the Hessian has a diagonal
    # and one off-diagonal entry, given here split into two duplicates each.
    n = 5
    target = np.arange(n, dtype=float)

    def f(x: np.ndarray) -> float:
        return float(np.sum((x - target) ** 2) + x[0] * x[4])

    def grad(x: np.ndarray) -> np.ndarray:
        g = 2 * (x - target)
        g[0] += x[4]
        g[4] += x[0]
        return g

    rows = list(range(n)) + list(range(n)) + [4, 4]
    cols = list(range(n)) + list(range(n)) + [0, 0]

    def hess(x: np.ndarray, lam: np.ndarray, s: float) -> np.ndarray:
        return s * np.array([1.0] * n + [1.0] * n + [0.5, 0.5])

    res = nlp.solve(f, grad, np.zeros(n), hessian=hess, hessian_structure=(rows, cols))
    assert res["status"] == "optimal"
    h = 2 * np.eye(n)
    h[0, 4] = h[4, 0] = 1.0
    b = 2 * target
    np.testing.assert_allclose(res["x"], np.linalg.solve(h, b), atol=1e-8)
    assert res["lambda"].shape == (0,) and res["constraints"].shape == (0,)


def _quadratic_2d(**kw: Any) -> Any:
    """min (x0 - 1)^2 + (x1 - 2)^2 with a diagonal Hessian."""
    return nlp.solve(
        lambda x: (x[0] - 1.0) ** 2 + (x[1] - 2.0) ** 2,
        lambda x: np.array([2 * (x[0] - 1.0), 2 * (x[1] - 2.0)]),
        kw.pop("x0", [0.0, 0.0]),
        hessian=lambda x, lam, s: s * np.array([2.0, 2.0]),
        hessian_structure=([0, 1], [0, 1]),
        **kw,
    )


def test_bounds_only_problem():
    res = _quadratic_2d(lb=[-np.inf, -1e20], ub=[0.5, np.inf])
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], [0.5, 2.0], atol=1e-7)
    assert res["objective"] == pytest.approx(0.25, abs=1e-8)
    # df/dx0 + z_upper = 0 at x0 = 0.5: z_upper[0] = 1; the free variable has no multiplier.
    np.testing.assert_allclose(res["z_upper"], [1.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(res["z_lower"], [0.0, 0.0], atol=1e-7)
    # Both bounds active from below and above on different variables, infinite as +-1e19.
    res = _quadratic_2d(lb=[2.0, -1e19], ub=[3.0, 1.5], x0=[2.5, 0.0])
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], [2.0, 1.5], atol=1e-7)
    np.testing.assert_allclose(res["z_lower"], [2.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(res["z_upper"], [0.0, 1.0], atol=1e-7)
    # A fixed variable (lb == ub) stays where it is fixed.
    res = _quadratic_2d(lb=[0.25, -np.inf], ub=[0.25, np.inf])
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], [0.25, 2.0], atol=1e-8)


def test_linear_equality_constraints():
    # min |x|^2 s.t. A x = b: x = A^T (A A^T)^-1 b and lambda = -2 (A A^T)^-1 b (the
    # Lagrangian is f + lambda^T g).
    a = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, 0.0]])
    b = np.array([3.0, 1.0])
    res = nlp.solve(
        lambda x: float(x @ x),
        lambda x: 2 * x,
        [5.0, -3.0, 0.0],
        constraints=lambda x: a @ x,
        jacobian=lambda x: a[a != 0],
        jacobian_structure=np.nonzero(a),
        hessian=lambda x, lam, s: s * np.full(3, 2.0),
        hessian_structure=([0, 1, 2], [0, 1, 2]),
        cl=b,
        cu=b,
    )
    assert res["status"] == "optimal"
    aat = a @ a.T
    np.testing.assert_allclose(res["x"], a.T @ np.linalg.solve(aat, b), atol=1e-8)
    np.testing.assert_allclose(res["lambda"], -2 * np.linalg.solve(aat, b), atol=1e-7)
    np.testing.assert_allclose(res["constraints"], b, atol=1e-9)


def test_nonlinear_equality_constraint_with_dense_defaults():
    # min x0 + x1 s.t. x0^2 + x1^2 = 2: x = (-1, -1), lambda = 1/2.
    res = nlp.solve(
        lambda x: x[0] + x[1],
        lambda x: [1.0, 1.0],
        [-0.5, -1.5],
        constraints=lambda x: [x[0] ** 2 + x[1] ** 2],
        jacobian=lambda x: 2 * x,
        hessian=lambda x, lam, s: [2 * lam[0], 0.0, 2 * lam[0]],
        cl=[2.0],
        cu=[2.0],
    )
    assert res["status"] == "optimal"
    np.testing.assert_allclose(res["x"], [-1.0, -1.0], atol=1e-8)
    np.testing.assert_allclose(res["lambda"], [0.5], atol=1e-8)


def test_nan_at_a_trial_point_cuts_the_step():
    # min x - log(x) from x = 3: the full Newton step lands at x = -3, where log is NaN; the
    # half step at x = 0 gives inf; the solver cuts the step and converges to x = 1.
    trial_x = []

    def f(x: np.ndarray) -> float:
        trial_x.append(x[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            return float(x[0] - np.log(x[0]))

    res = nlp.solve(
        f,
        lambda x: [1.0 - 1.0 / x[0]],
        [3.0],
        hessian=lambda x, lam, s: [s / x[0] ** 2],
    )
    assert res["status"] == "optimal"
    assert res["x"][0] == pytest.approx(1.0, abs=1e-8)
    assert min(trial_x) < 0.0


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------


def test_the_adaptive_barrier_reaches_the_same_hs071_point():
    # IPOPT's mu_strategy="adaptive": Mehrotra's probing oracle for the barrier parameter.
    res = solve_kw({**hs071(), "barrier": "adaptive"})
    assert res["status"] == "optimal", res["status_message"]
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)
    np.testing.assert_allclose(res["lambda"], HS071_LAMBDA, atol=1e-6)
    # mu changes every iteration (the monotone strategy keeps it for several).
    mu = res["log"]["mu"]
    assert len(set(mu.tolist())) > len(mu) // 2
    for name in nlp.test_problem_names():
        r = nlp.solve_test_problem(name, barrier="adaptive")
        assert r["status"] == "optimal", name
        tol = 1e-6 * max(1.0, abs(r["optimum"]))
        assert r["objective"] == pytest.approx(r["optimum"], abs=tol), name
    with pytest.raises(argos.InvalidInputError, match='barrier must be "monotone" or "adaptive"'):
        solve_kw({**hs071(), "barrier": "probing"})
    with pytest.raises(argos.InvalidInputError, match="barrier must be"):
        nlp.two_link(barrier="fast")


def test_the_refinement_tolerance_is_an_option():
    # A looser refinement (IPOPT's residual_ratio_max) reaches HS071's optimum too.
    res = solve_kw({**hs071(), "refinement_tol": 1e-10})
    assert res["status"] == "optimal", res["status_message"]
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)
    np.testing.assert_allclose(res["lambda"], HS071_LAMBDA, atol=1e-6)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(argos.InvalidInputError, match="refinement_tol must be positive"):
            solve_kw({**hs071(), "refinement_tol": bad})
    with pytest.raises(argos.InvalidInputError, match="refinement_tol"):
        nlp.two_link(refinement_tol=0.0)


def test_the_watchdog_gives_ipopts_iteration_count():
    # IPOPT's watchdog (watchdog_shortened_iter_trigger 10): multiple shooting of setup 1 (T
    # free) takes IPOPT 3.14's 93 iterations to J = 8.416885; without it argos takes more.
    on = nlp.two_link("multiple-shooting", setup=1)
    off = nlp.two_link("multiple-shooting", setup=1, watchdog=0)
    assert on["status"] == off["status"] == "optimal"
    assert on["iterations"] == 93
    assert off["iterations"] > 93
    assert on["objective"] == pytest.approx(8.416885, abs=1e-6)
    assert off["objective"] == pytest.approx(on["objective"], rel=1e-9)
    with pytest.raises(OverflowError):
        nlp.two_link(watchdog=-1)


def test_inconsistent_bounds_raise_the_solvers_message():
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(lb=[2.0, 1.0, 1.0, 1.0], ub=[1.0, 5.0, 5.0, 5.0]))
    assert str(e.value) == "inconsistent bounds: x[0]: lower 2 > upper 1 (or NaN)"
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(cl=[25.0, 41.0], cu=[np.inf, 40.0]))
    assert str(e.value) == "inconsistent bounds: g[1]: lower 41 > upper 40 (or NaN)"
    with pytest.raises(argos.InvalidInputError, match=r"x\[3\]: lower NaN"):
        solve_kw(hs071(lb=[1.0, 1.0, 1.0, np.nan]))


def test_bound_and_start_lengths_and_values_are_checked():
    with pytest.raises(argos.InvalidInputError, match="lb"):
        solve_kw(hs071(lb=[1.0] * 3))
    with pytest.raises(argos.InvalidInputError, match="cu"):
        solve_kw(hs071(cu=[np.inf]))
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(x0=[1.0, np.nan, 5.0, 1.0]))
    assert str(e.value) == "starting point: x0[1] = NaN"
    with pytest.raises(argos.InvalidInputError, match="cl and/or cu"):
        solve_kw(hs071(cl=None, cu=None))
    with pytest.raises(argos.InvalidInputError, match="need constraints"):
        _quadratic_2d(cl=[0.0])
    with pytest.raises(argos.InvalidInputError, match="jacobian"):
        solve_kw(hs071(jacobian=None))
    with pytest.raises(argos.InvalidInputError, match="tol"):
        solve_kw(hs071(tol=0.0))
    with pytest.raises(TypeError, match="objective must be callable"):
        solve_kw(hs071(objective=3.0))


def test_structure_arrays_of_wrong_length_or_out_of_range():
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS, HS071_JAC_COLS[:-1])))
    assert str(e.value) == "jacobian_structure: 8 rows but 7 cols (entry k is (rows[k], cols[k]))"
    with pytest.raises(argos.InvalidInputError, match="hessian_structure: 10 rows but 9 cols"):
        solve_kw(hs071(hessian_structure=(HS071_HESS_ROWS, HS071_HESS_COLS[1:])))
    with pytest.raises(argos.InvalidInputError, match=r"must be \(rows, cols\)"):
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS, HS071_JAC_COLS, HS071_JAC_COLS)))
    with pytest.raises(argos.InvalidInputError, match="negative index"):
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS - 1, HS071_JAC_COLS)))
    with pytest.raises(TypeError, match="integers"):
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS * 1.0, HS071_JAC_COLS)))
    # Out of range or above the diagonal: the solver's own check and message.
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS + 1, HS071_JAC_COLS)))
    assert str(e.value) == "bad sparsity structure: Jacobian entry (2, 0) outside 2 × 4"
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(jacobian_structure=(HS071_JAC_ROWS, HS071_JAC_COLS + 1)))
    assert str(e.value) == "bad sparsity structure: Jacobian entry (0, 4) outside 2 × 4"
    with pytest.raises(argos.InvalidInputError) as e:
        solve_kw(hs071(hessian_structure=(HS071_HESS_COLS, HS071_HESS_ROWS)))
    assert str(e.value) == (
        "bad sparsity structure: Hessian entry (0, 1) is outside the lower triangle of 4 × 4"
    )
    # A callback returning a number of values other than its structure's.
    with pytest.raises(argos.NlpError) as e:
        solve_kw(hs071(jacobian=lambda x: hs071_jacobian(x)[:-1]))
    assert str(e.value) == (
        "at the starting point: jacobian callback returned 7 values, expected 8"
    )
    with pytest.raises(argos.NlpError, match="gradient callback returned 3 values, expected 4"):
        solve_kw(hs071(gradient=lambda x: hs071_gradient(x)[:3]))


def test_hs071_without_a_hessian_uses_lbfgs_and_matches_ipopt():
    # No Hessian callback: limited-memory BFGS (10 iterations in Rust against 8 exact).
    res = solve_kw(hs071(hessian=None, hessian_structure=None))
    assert res["status"] == "optimal" and res["success"], res["status_message"]
    np.testing.assert_allclose(res["x"], HS071_X, atol=1e-6)
    assert res["objective"] == pytest.approx(HS071_F, abs=1e-6)
    np.testing.assert_allclose(res["lambda"], HS071_LAMBDA, atol=1e-5)
    assert res["max_violation"] <= RELAXED_HS071
    assert 1 <= res["iterations"] <= 40


def test_a_hessian_structure_without_a_hessian_is_invalid():
    with pytest.raises(argos.InvalidInputError, match="hessian_structure needs hessian"):
        solve_kw(hs071(hessian=None))


def test_nan_from_the_objective_at_the_start():
    with pytest.raises(argos.NlpError) as e:
        solve_kw(hs071(objective=lambda x: float("nan")))
    assert str(e.value) == (
        "at the starting point: non-finite objective, gradient or constraint value"
    )
    assert e.value.__cause__ is None


def test_nan_from_the_hessian_at_an_iterate_is_a_status():
    res = solve_kw(hs071(hessian=lambda x, lam, s: np.full(10, np.nan)))
    assert res["status"] == "invalid_number" and not res["success"]
    assert res["status_message"] == "non-finite Hessian value"


def test_a_callback_raising_at_the_start_is_chained():
    def bad(x: np.ndarray) -> np.ndarray:
        raise ValueError("constraint model exploded")

    with pytest.raises(argos.NlpError) as e:
        solve_kw(hs071(constraints=bad))
    assert "constraint model exploded" in str(e.value)
    assert str(e.value) == (
        "at the starting point: constraints callback raised ValueError: constraint model exploded"
    )
    assert isinstance(e.value.__cause__, ValueError)
    assert str(e.value.__cause__) == "constraint model exploded"
    assert isinstance(e.value, argos.ArgosError)


def test_a_callback_raising_during_the_solve_stops_it():
    calls = {"hessian": 0, "objective": 0, "objective_at_failure": -1}

    def hessian(x: np.ndarray, lam: np.ndarray, s: float) -> np.ndarray:
        calls["hessian"] += 1
        if calls["hessian"] == 3:
            calls["objective_at_failure"] = calls["objective"]
            raise ValueError("singular model at the third Hessian")
        return hs071_hessian(x, lam, s)

    def objective(x: np.ndarray) -> float:
        calls["objective"] += 1
        return hs071_objective(x)

    with pytest.raises(argos.NlpError) as e:
        solve_kw(hs071(hessian=hessian, objective=objective))
    msg = str(e.value)
    assert "hessian callback raised ValueError: singular model at the third Hessian" in msg
    assert isinstance(e.value.__cause__, ValueError)
    # The last iterate comes with the error; no callback was called after the failure.
    result = e.value.result
    assert result["iterations"] == 2 and result["x"].shape == (4,)
    assert calls["hessian"] == 3
    assert calls["objective"] == calls["objective_at_failure"]


def test_a_callback_returning_none_or_a_bad_type():
    with pytest.raises(argos.NlpError) as e:
        solve_kw(hs071(objective=lambda x: None))
    assert str(e.value) == (
        "at the starting point: objective callback returned NoneType, not a number"
    )
    with pytest.raises(argos.NlpError, match="gradient callback returned str, not an array of 4"):
        solve_kw(hs071(gradient=lambda x: "1234"))


def test_keyboard_interrupt_in_a_callback_is_reraised_as_it_is():
    n = {"calls": 0}

    def objective(x: np.ndarray) -> float:
        n["calls"] += 1
        if n["calls"] == 4:
            raise KeyboardInterrupt
        return hs071_objective(x)

    with pytest.raises(KeyboardInterrupt):
        solve_kw(hs071(objective=objective))


def test_max_iterations_is_a_status():
    res = solve_kw(hs071(max_iter=2))
    assert res["status"] == "max_iterations" and not res["success"]
    assert res["iterations"] == 2


# ---------------------------------------------------------------------------------------------
# Built-in test problems
# ---------------------------------------------------------------------------------------------


def test_test_problem_names():
    names = nlp.test_problem_names()
    assert len(names) == 22 and len(set(names)) == 22
    assert names[0] == "Rosenbrock" and "Hs071" in names and "Degenerate" in names
    assert "Infeasible" not in names
    assert nlp.test_problem_names(include_infeasible=True) == names + ["Infeasible"]
    assert argos.nlp.solve_test_problem is nlp.solve_test_problem


@pytest.mark.parametrize("name", nlp.test_problem_names())
def test_every_test_problem_is_solved_to_its_optimum(name: str):
    res = nlp.solve_test_problem(name)
    assert res["name"] == name
    assert res["status"] == "optimal", (res["status"], res["status_message"])
    assert res["optimum"] is not None
    assert abs(res["objective"] - res["optimum"]) <= 1e-6 * max(1.0, abs(res["optimum"]))
    assert res["max_violation"] <= RELAXED_HS071
    assert res["iterations"] < 100


def test_infeasible_test_problem_and_unknown_names():
    res = nlp.solve_test_problem("infeasible")  # case ignored
    assert res["name"] == "Infeasible" and res["optimum"] is None
    assert res["status"] == "locally_infeasible"
    unknown = r'unknown test problem "hs999"; expected one of .*Hs071'
    with pytest.raises(argos.InvalidInputError, match=unknown):
        nlp.solve_test_problem("hs999")


def test_module_exports():
    assert argos.nlp.NlpError is argos.NlpError
    assert issubclass(argos.NlpError, argos.ArgosError)
    assert nlp.INF == 1e19
    for name in nlp.__all__:
        obj = getattr(nlp, name)
        if callable(obj):
            assert obj.__doc__, name
    assert math.isfinite(nlp.INF)
