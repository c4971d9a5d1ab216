"""The force-distribution QP of thesis 4.3.8 (argos: Clarabel) against an active-set reference
(qpOASES and DAQP through CasADi), on random wrench demands around the stance: the comparison
of ``benches/reference/force_qp_vs_casadi.py`` with fewer draws."""

import pytest

from conftest import load_reference_script

DRAWS = 2000

reference = load_reference_script("force_qp_vs_casadi")


@pytest.mark.parametrize("solver", ["qpoases", "daqp"])
def test_forces_agree_with_an_active_set_reference(solver: str) -> None:
    res = reference.compare(draws=DRAWS, seed=1, solver=solver)
    assert res.reference_failed == 0, res.report()
    assert res.argos_unsolved == 0, res.report()
    # About a third of the draws activate a friction or force bound; at least a fifth must.
    assert res.active_fraction >= 0.2, res.report()
    failing = "\n".join(
        f"draw {f['draw']}: stance {f['stance']}, error {f['error']:.2e}, objective argos "
        f"{f['objective_argos']:.10e} vs reference {f['objective_reference']:.10e}"
        for f in res.failures[:10]
    )
    assert res.passed == res.draws, f"{res.report()}\n{failing}"
    assert res.worst_error <= reference.TOLERANCE
