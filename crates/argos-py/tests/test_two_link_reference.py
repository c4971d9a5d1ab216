"""argos against CasADi+IPOPT on the identical two-link transcriptions: case (a) of
``benches/reference/two_link_vs_casadi.py`` (the shared reference, T = 4 s fixed, objective
(3-37), N = 40, the three methods), one solve per solver and method.

Issue #5 asks for objectives within 0.1 % of IPOPT's. The swing-up is nonconvex, so this holds
only where the two solvers take the same path: argos follows IPOPT's filter line search, its
filter rules and its bound relaxation (docs/solver.md), and every method reaches IPOPT's optimum;
trapezoidal and Hermite–Simpson collocation take its exact path (22 and 38 iterations). For every
method the test checks that the dynamics hold at argos's solution (defects < 1e-8) and that
argos's multipliers make CasADi's Lagrangian stationary."""

import numpy as np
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
    # (argos and IPOPT relax the bounds by 1e-8 x max(1, |bound|): |u| <= 20 by 2e-7)
    assert row.bound_violation <= 2.5e-7, report
    # The dynamics hold at the collocation points.
    assert row.defect < reference.DEFECT_TOLERANCE, report
    assert row.rel_diff <= reference.OBJECTIVE_TOLERANCE, report
    if method in ("trapezoidal", "hermite-simpson"):
        assert row.argos_iterations == row.ipopt_iterations, report


def test_table_mode_rows_against_argos() -> None:
    """The CasADi side of `argos two-link --table` (the script's ``--json --cases table``):
    IPOPT alone on every row of Tables 3-2 and 3-3 and on single shooting's short horizons,
    JSON-serialisable, against argos.nlp.two_link on the same problems."""
    import json
    import math

    from argos import nlp

    table = json.loads(json.dumps(reference.table_json(repeats=1, with_solutions=True)))
    assert table["solver"].startswith("IPOPT via CasADi")
    rows = table["rows"]
    assert len(rows) == len(reference.CASES_TABLE) == 11
    for case, row in zip(reference.CASES_TABLE, rows):
        label = f"{case.method}, setup {case.setup}, T {row['final_time_setting']}"
        assert row["method"] == case.method and row["setup"] == case.setup, label
        for key in ("solve_time", "wall_time", "objective", "max_constraint_violation"):
            assert math.isfinite(row[key]), (label, key)
        assert row["success"] and row["status"] == "Solve_Succeeded", (label, row)
        assert row["iterations"] > 0 and row["max_constraint_violation"] < 1e-6, (label, row)
        if case.final_time is None:
            # IPOPT meets the bounds to its tolerance (6.00000006).
            assert 1.0 - 1e-6 <= row["final_time"] <= 6.0 + 1e-6, label
        else:
            assert row["final_time"] == case.final_time, label
        ours = nlp.two_link(case.method, segments=40, **case.argos_kwargs())
        assert ours["status"] == "optimal" and ours["max_violation"] < 2.5e-7, label  # relaxed bounds
        rel = abs(ours["objective"] - row["objective"]) / abs(row["objective"])
        if case.method == reference.SHOOTING and case.setup == 1:
            # argos's exact Hessian finds a lower local optimum (J 14.96) than IPOPT (17.08,
            # multiple shooting's optimum); started at IPOPT's controls argos stays there.
            assert ours["objective"] < row["objective"], (label, ours["objective"])
            ipopt_u = np.asarray(row["z"], float)
            back = nlp.two_link(
                case.method, segments=40, initial_guess=ipopt_u, **case.argos_kwargs()
            )
            assert back["status"] == "optimal", label
            assert back["objective"] == pytest.approx(row["objective"], rel=1e-6), label
        else:
            # Issue #5: the objectives agree within 0.1 % (measured 2026-12-17: every row,
            # multiple shooting setup 2 T = 6 s included, 29.569072 in IPOPT's 76 iterations).
            assert rel <= reference.OBJECTIVE_TOLERANCE, (label, ours["objective"], row)
            assert ours["final_time"] == pytest.approx(row["final_time"], abs=1e-4), label
