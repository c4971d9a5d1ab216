"""argos's NLP solver against IPOPT (CasADi) on argos-to's test problems, written again in
CasADi: the comparison of ``benches/reference/nlp_vs_ipopt.py`` with one solve each."""

from conftest import load_reference_script

reference = load_reference_script("nlp_vs_ipopt")


def test_objectives_agree_with_ipopt_on_the_short_set() -> None:
    res = reference.compare(repeats=1, problem_set="short")
    report = res.report()
    assert len(res.rows) == 22, report
    for row in res.rows:
        assert row.ipopt_status == "Solve_Succeeded", report
        assert row.argos_status == "optimal", report
        assert row.rel_diff <= reference.TOLERANCE, report
        # The CasADi formulation at argos's solution: same objective, feasible.
        assert row.check_error <= reference.TOLERANCE, report
        # Both follow the same algorithm: the iteration counts stay close (HS6 takes 10 to
        # IPOPT's 5 today, HS28 3 to 1).
        assert row.argos_iterations <= 2 * row.ipopt_iterations + 5, report
    assert res.ok, report


def test_the_whole_collection_agrees_but_for_the_known_disagreements() -> None:
    # Every problem (the Hock-Schittkowski collection, the degenerate and infeasible ones):
    # where argos and IPOPT end differently, the problem is listed in KNOWN_DISAGREEMENTS (a
    # regression elsewhere fails; a listed problem that now agrees fails too, to be removed).
    res = reference.compare(repeats=1)
    report = res.report()
    assert len(res.rows) == 115, report
    assert all(row.check_error <= reference.TOLERANCE for row in res.rows if row.agree), report
    assert res.ok, report
