"""argos against CasADi+IPOPT on the identical trot NLP: ``benches/reference/trot_vs_casadi.py``
(the formulation of crates/argos-to/src/trot written again in CasADi SX on argos's variable
layout, the same bounds, objective and initial guess), v_x = 0.4, one solve per solver.

Both solvers must end optimal; the objectives must agree within 0.1 % and the mean planned
v_x within 1e-3; CasADi's objective at argos's solution must be argos's (the same problem) and
argos's solution must satisfy the CasADi constraints."""

import pytest

pytest.importorskip("casadi")

from conftest import load_reference_script  # noqa: E402

reference = load_reference_script("trot_vs_casadi")


def test_trot_against_ipopt() -> None:
    res = reference.compare(velocities=(0.4,), scaling_steps=(), repeats=1)
    report = res.report()
    (row,) = res.rows
    assert row.ipopt_status == "Solve_Succeeded", report
    assert row.argos_status == "optimal", report
    # The same NLP: sizes, and CasADi's objective and constraints at argos's point.
    assert (row.num_variables, row.num_constraints) == (1122, 1628), report
    assert row.f_check <= 1e-9, report
    assert row.argos_violation <= 1e-6, report
    assert row.ipopt_violation <= 1e-6, report
    # The same optimum.
    assert row.rel_diff <= reference.OBJECTIVE_TOLERANCE, report
    assert abs(row.argos_mean_vx - row.ipopt_mean_vx) <= 1e-3, report
    # argos's own mean (Rust) is the one computed here from its points.
    assert abs(row.argos_reported_mean_vx - row.argos_mean_vx) <= 1e-9, report
    assert abs(row.ipopt_mean_vx - 0.39) <= 0.02, report
    assert row.verdict() == "agree", report
    assert res.ok, report
