//! The Hock–Schittkowski collection (W. Hock, K. Schittkowski, *Test Examples for Nonlinear
//! Programming Codes*, Lecture Notes in Economics and Mathematical Systems 187, Springer,
//! 1981): every problem of HS1–HS119 with smooth functions, under the names "hs001" …
//! "hs119", with HS's starting points and bounds and the published optimal value. Each entry's
//! [`Reference`](super::Reference) is the optimum IPOPT reaches from the starting point; where
//! that differs from the published value by more than 1e-6 (relative), the problem's
//! documentation gives both and why (a local minimum HS lists too; a published figure that
//! the published data do not reproduce, IPOPT ending below it). The formulas were
//! cross-checked against the transcriptions of OptimizationProblems.jl (JuMP) and of CUTEst's
//! SIF files (S2MPJ); where OptimizationProblems.jl departs from HS and the SIF file (HS54's
//! constraint, HS83's signs, HS70's Stirling factor, HS108's thirteenth row, HS117's and
//! HS119's constraints, HS118's ramp ranges, the ½ in front of the least-squares objectives),
//! HS and the SIF file are followed. Each problem was also solved by IPOPT through CasADi
//! from a transcription written independently (`benches/reference/nlp_vs_ipopt.py`); the
//! optima agree with the published ones but where the problem's documentation says otherwise.
//!
//! Left out (13 of 119; 106 in the collection):
//! - HS67: its functions are defined by an iterative subprocess (a fixed point solved to a
//!   tolerance), not smooth in x;
//! - HS68, HS69: need the normal distribution function (erf), which num-dual does not have;
//! - HS82, HS94, HS115: numbers HS does not use;
//! - HS85: piecewise-defined functions (a table of regimes) with non-smooth branches;
//! - HS87: a piecewise-linear objective (cost rates changing at 300 and at 100, 200);
//! - HS88–HS92: functions defined by sums over the roots of a transcendental equation
//!   (μⱼ tan μⱼ = 1) with non-smooth points at the origin.
//!
//! Like HS, rows are written equalities (g = 0) first, then inequalities (g ≥ 0); a
//! two-sided constraint of HS (HS37, HS74, HS75, HS83, HS84, HS101–HS104, HS109, HS116, HS118)
//! is its two rows. HS71 keeps its row bounds g ≥ 25, g = 40 (IPOPT's example).

use super::Problem;

/// Every problem of the collection, in HS's order.
pub fn collection() -> Vec<Problem> {
    super::all()
        .into_iter()
        .filter(|p| p.name().starts_with("hs"))
        .collect()
}

/// The problem named `name` ("hs071"; any case), if it is in the collection.
pub fn get(name: &str) -> Option<Problem> {
    collection()
        .into_iter()
        .find(|p| p.name().eq_ignore_ascii_case(name))
}
