//! An MPC problem replayed in Clarabel (the design card's general sparse QP solver): the
//! reference the Riccati interior point is tested and measured against, and a second opinion
//! on a solve that failed in a running controller ([`crate::ConvexMpc::qp`] holds the last
//! problem).

use argos_to::ocp_qp::{OcpQp, StackedQp};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::CtrlError;

/// What Clarabel returned for an [`OcpQp`].
#[derive(Debug, Clone, PartialEq)]
pub struct ClarabelSolution {
    /// z = (x_1 … x_N, u_0 … u_{N−1}) of [`OcpQp::stacked`].
    pub z: Vec<f64>,
    /// The objective, x_0's constant terms included (as [`argos_to::ocp_qp::QpSolution`]'s).
    pub objective: f64,
    /// Clarabel's iterations.
    pub iterations: u32,
    /// True if Clarabel reports solved.
    pub solved: bool,
}

/// A Clarabel solver set up for `qp` (the set-up is part of what a controller would pay).
pub struct ClarabelQp {
    solver: DefaultSolver<f64>,
    constant: f64,
}

impl ClarabelQp {
    /// Sets Clarabel up for `qp` with `settings` (None: Clarabel's defaults, quiet).
    pub fn new(
        qp: &OcpQp,
        settings: Option<DefaultSettings<f64>>,
    ) -> Result<ClarabelQp, CtrlError> {
        let s = qp.stacked();
        let csc = |t: &[(usize, usize, f64)], rows: usize| {
            let (i, j, v) =
                t.iter()
                    .fold((Vec::new(), Vec::new(), Vec::new()), |mut a, (i, j, v)| {
                        a.0.push(*i);
                        a.1.push(*j);
                        a.2.push(*v);
                        a
                    });
            CscMatrix::new_from_triplets(rows, s.n, i, j, v)
        };
        let StackedQp { a, b, g, h, .. } = &s;
        // Clarabel: A z + s = b, s in the cones: the dynamics (zero cone) over G z ≤ h.
        let rows = b.len();
        let mut stacked: Vec<(usize, usize, f64)> = a.clone();
        stacked.extend(g.iter().map(|(i, j, v)| (rows + i, *j, *v)));
        let rhs: Vec<f64> = b.iter().chain(h.iter()).copied().collect();
        let cones = [
            SupportedConeT::ZeroConeT(rows),
            SupportedConeT::NonnegativeConeT(h.len()),
        ];
        let settings = settings.unwrap_or(DefaultSettings {
            verbose: false,
            ..Default::default()
        });
        let solver = DefaultSolver::new(
            &csc(&s.p, s.n),
            &s.q,
            &csc(&stacked, rows + h.len()),
            &rhs,
            &cones,
            settings,
        )
        .map_err(|e| CtrlError::Parameter(format!("Clarabel set-up: {e}")))?;
        Ok(ClarabelQp {
            solver,
            constant: s.constant,
        })
    }

    /// Solves.
    pub fn solve(&mut self) -> ClarabelSolution {
        self.solver.solve();
        let sol = &self.solver.solution;
        ClarabelSolution {
            z: sol.x.clone(),
            objective: sol.obj_val + self.constant,
            iterations: sol.iterations,
            solved: sol.status == SolverStatus::Solved,
        }
    }
}
