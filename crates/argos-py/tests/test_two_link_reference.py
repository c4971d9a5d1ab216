"""argos against CasADi+IPOPT on the identical two-link transcriptions: case (a) of
``benches/reference/two_link_vs_casadi.py`` (the shared reference, T = 4 s fixed, objective
(3-37), N = 40, the three methods), one solve per solver and method.

Issue #5 asks for objectives within 0.1 % of IPOPT's. The swing-up is nonconvex. Trapezoidal
collocation and multiple shooting reach IPOPT's optimum; trapezoidal also takes its exact path,
22 iterations each. On Hermite–Simpson the two solvers' iterates part at iteration 17 and reach
different local optima. So for Hermite–Simpson the test asserts only that each solver started at
the other's solution stays there: both answers are local optima of the same problem. For every
method it checks that the dynamics hold at argos's solution (defects < 1e-8) and that argos's
multipliers make CasADi's Lagrangian stationary."""

import pytest
from conftest import load_reference_script

reference = load_reference_script("two_link_vs_casadi")


@pytest.mark.parametrize("method", reference.METHODS)
def test_case_a_against_ipopt(method: str) -> None:
    res = reference.compare(repeats=1, groups="a", methods=(method,))
    report = res.report()
    (row,) = res.rows
    assert row.ipopt_status == "Solve_Succeeded", report
    assert row.argos_status == "optimal", report
    # The same problem: CasADi's objective at argos's solution is argos's, and argos's
    # multipliers make the CasADi Lagrangian stationary there.
    assert row.f_check <= 1e-9, report
    assert row.kkt <= 1e-6, report
    assert row.bound_violation <= 1e-8, report
    # The dynamics hold at the collocation points.
    assert row.defect < reference.DEFECT_TOLERANCE, report
    verdict = row.verdict()
    if method == "hermite-simpson":
        assert verdict == "agree" or verdict.startswith("different local optima"), report
    else:
        assert row.rel_diff <= reference.OBJECTIVE_TOLERANCE, report
    if method == "trapezoidal":
        assert row.argos_iterations == row.ipopt_iterations, report
