"""argos against CasADi+IPOPT on the identical two-link transcriptions: case (a) of
``benches/reference/two_link_vs_casadi.py`` (the shared reference, T = 4 s fixed, objective
(3-37), N = 40, the three methods), one solve per solver and method.

Issue #5 asks for objectives within 0.1 % of IPOPT's. The swing-up is nonconvex, so this holds
only where the two solvers take the same path: argos follows IPOPT's filter line search, its
filter rules, its watchdog, its soft restoration phase and its bound relaxation (docs/solver.md),
and every method reaches IPOPT's optimum along its path, in its iteration count (trapezoidal 22,
Hermite–Simpson 38, multiple shooting 46 through IPOPT's soft restoration phase). For every
method the test checks that the dynamics hold at argos's solution (defects < 1e-8) and that
argos's multipliers make CasADi's Lagrangian stationary."""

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
    assert row.argos_iterations == row.ipopt_iterations, report


def test_table_mode_rows_against_argos() -> None:
    """IPOPT on the rows of `argos two-link --table` (the script's ``--json --cases table``):
    every row of Tables 3-2 and 3-3 and single shooting's short horizons, JSON-serialisable,
    against argos.nlp.two_link on the same problems."""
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
        rel = (ours["objective"] - row["objective"]) / abs(row["objective"])
        # Issue #5: the objectives agree within 0.1 % on every row (multiple shooting setup 2
        # T = 6 s: 29.569072 in IPOPT's 76 iterations), or argos is at a lower local optimum:
        # single shooting setup 1 (T = 1 s) has two, IPOPT's J = 17.079074 and J = 14.963832,
        # where argos ends (223 iterations) since it keeps the filter after a restoration
        # phase as IPOPT does (it ended at IPOPT's before, 230 iterations; docs/solver.md).
        assert rel <= reference.OBJECTIVE_TOLERANCE, (label, ours["objective"], row)
        assert ours["final_time"] == pytest.approx(row["final_time"], abs=1e-4), label
        if case.method != reference.SHOOTING:
            # IPOPT's path: the same iteration count on every collocation and multiple-shooting
            # row (2026-12-17, with the watchdog and the soft restoration phase).
            assert ours["iterations"] == row["iterations"], (label, ours["iterations"], row)


def test_table_side_by_side() -> None:
    """The script's ``--cases table``, the side-by-side that `argos two-link --table` no
    longer runs itself: argos (argos.nlp.two_link) beside IPOPT on every row, both converged,
    every objective within 0.1 % or lower (another local optimum), and the report says so."""
    rows = reference.table_compare(repeats=1)
    report = reference.table_report(rows, repeats=1)
    assert [r.case for r in rows] == reference.CASES_TABLE, report
    for r in rows:
        assert r.argos["status"] == "optimal" and r.ipopt["success"], report
        assert r.rel_diff <= reference.OBJECTIVE_TOLERANCE or r.lower, report
        assert r.ok, report
    assert "every objective agrees with IPOPT's within 0.1 % or is lower" in report, report
