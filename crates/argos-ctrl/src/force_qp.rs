//! The force-distribution QP of thesis 4.3.8, (4-40)–(4-43), solved with Clarabel:
//!
//! ```text
//! minimise   (A x − b)ᵀ S (A x − b) + xᵀ W x
//! subject to F_min ≤ F_n,i ≤ F_max,   |F_t,i| ≤ μ F_n,i   (pyramid, both tangent axes)
//! ```
//!
//! with x the ground reaction forces of the stance feet only, A = \[I …; \[rᵢ\]× …\] (4-42) mapping
//! them to the wrench about the CoM, b the desired wrench (4-39). Axes: z is the ground normal
//! (flat ground), x and y its tangents; rᵢ are the contact points relative to the CoM in the
//! same axes.
//!
//! Conditioning (measured on the reference runs: with W = 1e-5 the Hessian's eigenvalues span
//! 2e-5 … several hundred and Clarabel missed 1e-3 agreement with an active-set solver on almost
//! every draw): the QP is solved in y = x − x_u, x_u the unconstrained minimiser, so the
//! objective is ½ yᵀ P y with no linear term. Each stance set (up to 16) gets its own Clarabel
//! solver, built the first time the set occurs and updated in place afterwards (P and the
//! constraint offsets change every tick; the structure does not).

use argos_kin::{GRAVITY, NUM_LEGS, RobotModel};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::CtrlError;

/// Weights and bounds of (4-40); defaults from Table 4-4 and section 4.3.8.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForceQpParams {
    /// S: weights of the wrench error (F_x, F_y, F_z, T_x, T_y, T_z), argos axes. Table 4-4's
    /// [1 1 1 20 5 20] is in thesis axes (F_x, F_up, F_lat, roll, yaw, pitch).
    pub wrench_weights: [f64; 6],
    /// W: weight of every force component (Table 4-4: 1e-5).
    pub force_weight: f64,
    /// μ of the friction pyramid (4.3.8: 0.8).
    pub mu: f64,
    /// F_min of the normal force \[N\] (4.3.8: 2 N).
    pub f_min: f64,
    /// F_max of the normal force \[N\] (4.3.8: three times the robot's weight; None = that).
    pub f_max: Option<f64>,
}

impl Default for ForceQpParams {
    fn default() -> Self {
        ForceQpParams {
            wrench_weights: [1.0, 1.0, 1.0, 20.0, 20.0, 5.0],
            force_weight: 1e-5,
            mu: 0.8,
            f_min: 2.0,
            f_max: None,
        }
    }
}

/// What one solve returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceSolution {
    /// Ground reaction force on every foot \[N\] (zero for swing feet).
    pub forces: [Vector3<f64>; NUM_LEGS],
    /// True if Clarabel solved the QP; false if the forces are the fallback.
    pub solved: bool,
    /// Interior-point iterations.
    pub iterations: u32,
}

const ROWS_PER_LEG: usize = 6;

struct StanceQp {
    legs: Vec<usize>,
    solver: DefaultSolver<f64>,
    /// Nonzeros of the upper triangle of P, column by column.
    p_values: Vec<f64>,
    b: Vec<f64>,
}

/// The force distribution of framework 2, one Clarabel solver per stance set.
pub struct ForceDistribution {
    params: ForceQpParams,
    f_max: f64,
    weight: f64,
    qps: [Option<StanceQp>; 16],
    last_good: [Option<[Vector3<f64>; NUM_LEGS]>; 16],
    faults: u64,
}

/// The wrench A x of (4-42) that `forces` at the contact points `r` (relative to the CoM) of
/// the feet in `stance` exert about the CoM: (Σ fᵢ, Σ rᵢ × fᵢ), world axes — the right-hand
/// sides of the single-rigid-body equations m (r̈ − g) = Σ fᵢ and I ω̇ + ω × I ω = Σ rᵢ × fᵢ
/// (`argos_kin::srbd`; `crates/argos-ctrl/tests/srbd_agree.rs` holds them to each other).
pub fn contact_wrench(
    stance: &[bool; NUM_LEGS],
    r: &[Vector3<f64>; NUM_LEGS],
    forces: &[Vector3<f64>; NUM_LEGS],
) -> [f64; 6] {
    let mut w = [0.0; 6];
    for i in (0..NUM_LEGS).filter(|&i| stance[i]) {
        let t = r[i].cross(&forces[i]);
        for a in 0..3 {
            w[a] += forces[i][a];
            w[3 + a] += t[a];
        }
    }
    w
}

fn skew(v: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Coefficients of constraint row `r` (0..6) of one leg on (F_x, F_y, F_z): the rows of
/// [`ForceDistribution`]'s A y ≤ b.
fn row_coefficients(r: usize, mu: f64) -> [f64; 3] {
    match r {
        0 => [0.0, 0.0, -1.0],
        1 => [0.0, 0.0, 1.0],
        2 => [1.0, 0.0, -mu],
        3 => [-1.0, 0.0, -mu],
        4 => [0.0, 1.0, -mu],
        _ => [0.0, -1.0, -mu],
    }
}

const MAX_N: usize = 3 * NUM_LEGS;
const MAX_KKT: usize = 2 * MAX_N;

/// Active-set polishing of an interior-point solution of min yᵀ H_s y s.t. A y ≤ b (H_s = H on
/// the stance indices `idx`): starting from the constraints Clarabel's duals mark active
/// (z > s), solve the equality-constrained KKT system, add the most violated constraint or drop
/// the most negative multiplier, at most 6 rounds. Returns the exact optimum if the KKT
/// conditions hold (feasible, multipliers ≥ 0), else None (Clarabel's answer stands).
///
/// Why: with W = 1e-5 the objective is nearly flat along some force directions (Hessian
/// condition number ~7e6): Clarabel's default stop (1e-8 relative gap) then left forces off by
/// up to 2e-3 relative on 23 of 10 000 random 3- and 4-leg draws against qpOASES/DAQP
/// (`benches/reference/force_qp_vs_casadi.py`); tighter tolerances cost up to 131 iterations.
/// Fixed-size matrices: no allocation.
fn polish(
    h: &SMatrix<f64, 12, 12>,
    idx: &[usize],
    b: &[f64],
    mu: f64,
    mut active: [bool; ROWS_PER_LEG * NUM_LEGS],
) -> Option<[f64; MAX_N]> {
    let n = idx.len();
    let m_all = ROWS_PER_LEG * n / 3;
    let scale = b[..m_all].iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let tol = 1e-9 * scale;
    for _round in 0..6 {
        let mut list = [0usize; MAX_N];
        let mut m = 0;
        for (i, a) in active.iter().enumerate().take(m_all) {
            if *a {
                if m == MAX_N {
                    return None;
                }
                list[m] = i;
                m += 1;
            }
        }
        // KKT [2 H_s  Aᵀ; A  0] [y; λ] = [0; b], padded to a fixed size with the identity.
        let mut k = SMatrix::<f64, MAX_KKT, MAX_KKT>::identity();
        let mut rhs = SVector::<f64, MAX_KKT>::zeros();
        for r in 0..n {
            for c in 0..n {
                k[(r, c)] = 2.0 * h[(idx[r], idx[c])];
            }
        }
        for (a, &i) in list[..m].iter().enumerate() {
            let (leg, rr) = (i / ROWS_PER_LEG, i % ROWS_PER_LEG);
            let coef = row_coefficients(rr, mu);
            for (d, cf) in coef.iter().enumerate() {
                k[(n + a, 3 * leg + d)] = *cf;
                k[(3 * leg + d, n + a)] = *cf;
            }
            k[(n + a, n + a)] = 0.0;
            rhs[n + a] = b[i];
        }
        let sol = k.lu().solve(&rhs)?;
        if !sol.iter().all(|v| v.is_finite()) {
            return None;
        }
        // Most violated inactive constraint, most negative multiplier.
        let mut worst_viol = (tol, None);
        for i in 0..m_all {
            if active[i] {
                continue;
            }
            let (leg, rr) = (i / ROWS_PER_LEG, i % ROWS_PER_LEG);
            let coef = row_coefficients(rr, mu);
            let g = (0..3).map(|d| coef[d] * sol[3 * leg + d]).sum::<f64>() - b[i];
            if g > worst_viol.0 {
                worst_viol = (g, Some(i));
            }
        }
        let mut worst_mult = (-1e-9, None);
        for a in 0..m {
            if sol[n + a] < worst_mult.0 {
                worst_mult = (sol[n + a], Some(list[a]));
            }
        }
        match (worst_viol.1, worst_mult.1) {
            (None, None) => {
                let mut y = [0.0; MAX_N];
                y[..n].copy_from_slice(&sol.as_slice()[..n]);
                return Some(y);
            }
            (Some(i), _) => active[i] = true,
            (None, Some(i)) => active[i] = false,
        }
    }
    None
}

impl ForceDistribution {
    /// The QP for `model` (its weight sets F_max = 3 m g unless given).
    pub fn new(model: &RobotModel, params: ForceQpParams) -> Result<Self, CtrlError> {
        let weight = model.total_mass() * GRAVITY;
        let f_max = params.f_max.unwrap_or(3.0 * weight);
        let ok = params
            .wrench_weights
            .iter()
            .all(|w| w.is_finite() && *w >= 0.0)
            && params.force_weight.is_finite()
            && params.force_weight > 0.0
            && params.mu.is_finite()
            && params.mu > 0.0
            && params.f_min.is_finite()
            && params.f_min >= 0.0
            && f_max.is_finite()
            && f_max > params.f_min;
        if !ok {
            return Err(CtrlError::Parameter(format!(
                "force QP parameters out of range (S ≥ 0, W > 0, μ > 0, 0 ≤ F_min < F_max): {params:?}"
            )));
        }
        Ok(ForceDistribution {
            params,
            f_max,
            weight,
            qps: std::array::from_fn(|_| None),
            last_good: [None; 16],
            faults: 0,
        })
    }

    /// Times the QP was not solved and the fallback forces were used.
    pub fn faults(&self) -> u64 {
        self.faults
    }

    /// F_max \[N\].
    pub fn f_max(&self) -> f64 {
        self.f_max
    }

    /// Hessian H = AᵀSA + W (12 × 12, swing blocks the identity) and gradient term AᵀSb of the
    /// stance legs.
    fn normal_equations(
        &self,
        stance: &[bool; NUM_LEGS],
        r: &[Vector3<f64>; NUM_LEGS],
        wrench: &[f64; 6],
    ) -> (SMatrix<f64, 12, 12>, SVector<f64, 12>) {
        let s = SVector::<f64, 6>::from_column_slice(&self.params.wrench_weights);
        let b = SVector::<f64, 6>::from_column_slice(wrench);
        let mut a = SMatrix::<f64, 6, 12>::zeros();
        for i in 0..NUM_LEGS {
            if stance[i] {
                a.fixed_view_mut::<3, 3>(0, 3 * i)
                    .copy_from(&SMatrix::<f64, 3, 3>::identity());
                a.fixed_view_mut::<3, 3>(3, 3 * i).copy_from(&skew(&r[i]));
            }
        }
        let sa = SMatrix::<f64, 6, 6>::from_diagonal(&s) * a;
        let mut h = a.transpose() * sa;
        for i in 0..NUM_LEGS {
            for k in 0..3 {
                let d = 3 * i + k;
                h[(d, d)] += if stance[i] {
                    self.params.force_weight
                } else {
                    1.0
                };
            }
        }
        (h, sa.transpose() * b)
    }

    fn build(&self, mask: usize, legs: Vec<usize>) -> Result<StanceQp, String> {
        let n = 3 * legs.len();
        // Upper triangle of a dense n × n P, column-major.
        let (mut colptr, mut rowval) = (vec![0usize], Vec::new());
        for c in 0..n {
            for r in 0..=c {
                rowval.push(r);
            }
            colptr.push(rowval.len());
        }
        let p_values = vec![0.0; rowval.len()];
        let p = CscMatrix::new(n, n, colptr, rowval, p_values.clone());
        // Constraint rows per leg (A y + s = b, s ≥ 0): −F_n ≤ −F_min, F_n ≤ F_max,
        // ±F_x − μ F_n ≤ 0, ±F_y − μ F_n ≤ 0.
        let mu = self.params.mu;
        let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
        for (k, _) in legs.iter().enumerate() {
            let (row, col) = (ROWS_PER_LEG * k, 3 * k);
            let entries = [
                (0, 2, -1.0),
                (1, 2, 1.0),
                (2, 0, 1.0),
                (2, 2, -mu),
                (3, 0, -1.0),
                (3, 2, -mu),
                (4, 1, 1.0),
                (4, 2, -mu),
                (5, 1, -1.0),
                (5, 2, -mu),
            ];
            for (r, c, v) in entries {
                ii.push(row + r);
                jj.push(col + c);
                vv.push(v);
            }
        }
        let m = ROWS_PER_LEG * legs.len();
        let a = CscMatrix::new_from_triplets(m, n, ii, jj, vv);
        let b = vec![0.0; m];
        let settings = DefaultSettings {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            ..Default::default()
        };
        let cones = [SupportedConeT::NonnegativeConeT(m)];
        let q = vec![0.0; n];
        let solver =
            DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| e.to_string())?;
        let _ = mask;
        Ok(StanceQp {
            legs,
            solver,
            p_values,
            b,
        })
    }

    /// Distributes `wrench` (force, torque about the CoM) over the stance feet at contact points
    /// `r` (relative to the CoM). If Clarabel does not report `Solved`, returns the last good
    /// forces of this stance set or, before any, the weight split evenly over the stance feet,
    /// and counts a fault: never NaN.
    pub fn solve(
        &mut self,
        stance: [bool; NUM_LEGS],
        r: &[Vector3<f64>; NUM_LEGS],
        wrench: &[f64; 6],
    ) -> ForceSolution {
        let mask = (0..NUM_LEGS).fold(0usize, |m, i| m | ((stance[i] as usize) << i));
        // No allocation per tick: the stance legs in a fixed array.
        let mut leg_buf = [0usize; NUM_LEGS];
        let mut n_legs = 0;
        for i in 0..NUM_LEGS {
            if stance[i] {
                leg_buf[n_legs] = i;
                n_legs += 1;
            }
        }
        let legs = &leg_buf[..n_legs];
        let mut forces = [Vector3::zeros(); NUM_LEGS];
        if legs.is_empty() {
            return ForceSolution {
                forces,
                solved: true,
                iterations: 0,
            };
        }
        let finite = r.iter().all(|v| v.iter().all(|x| x.is_finite()))
            && wrench.iter().all(|x| x.is_finite());
        let outcome = if !finite {
            Err("non-finite QP input".to_string())
        } else {
            self.solve_qp(mask, legs, &stance, r, wrench)
        };
        match outcome {
            Ok((f, iters)) => {
                self.last_good[mask] = Some(f);
                ForceSolution {
                    forces: f,
                    solved: true,
                    iterations: iters,
                }
            }
            Err(_) => {
                self.faults += 1;
                let f = self.last_good[mask].unwrap_or_else(|| {
                    let mut even = [Vector3::zeros(); NUM_LEGS];
                    for &i in legs {
                        even[i] = Vector3::new(0.0, 0.0, self.weight / legs.len() as f64);
                    }
                    even
                });
                forces.copy_from_slice(&f);
                ForceSolution {
                    forces,
                    solved: false,
                    iterations: 0,
                }
            }
        }
    }

    fn solve_qp(
        &mut self,
        mask: usize,
        legs: &[usize],
        stance: &[bool; NUM_LEGS],
        r: &[Vector3<f64>; NUM_LEGS],
        wrench: &[f64; 6],
    ) -> Result<([Vector3<f64>; NUM_LEGS], u32), String> {
        let (h, g) = self.normal_equations(stance, r, wrench);
        let x_u = h
            .cholesky()
            .ok_or("the QP Hessian is not positive definite")?
            .solve(&g);
        if self.qps[mask].is_none() {
            self.qps[mask] = Some(self.build(mask, legs.to_vec())?);
        }
        let (mu, f_min, f_max) = (self.params.mu, self.params.f_min, self.f_max);
        let qp = self.qps[mask].as_mut().expect("built above");
        // P = 2 H restricted to the stance legs, upper triangle column by column.
        let mut idx = [0usize; 3 * NUM_LEGS];
        for (j, &l) in qp.legs.iter().enumerate() {
            for k in 0..3 {
                idx[3 * j + k] = 3 * l + k;
            }
        }
        let n = 3 * qp.legs.len();
        let idx = &idx[..n];
        let mut k = 0;
        for c in 0..idx.len() {
            for rr in 0..=c {
                qp.p_values[k] = 2.0 * h[(idx[rr], idx[c])];
                k += 1;
            }
        }
        // Offsets b − A x_u.
        for (j, &l) in qp.legs.iter().enumerate() {
            let (fx, fy, fz) = (x_u[3 * l], x_u[3 * l + 1], x_u[3 * l + 2]);
            let row = ROWS_PER_LEG * j;
            qp.b[row] = -f_min + fz;
            qp.b[row + 1] = f_max - fz;
            qp.b[row + 2] = -(fx - mu * fz);
            qp.b[row + 3] = -(-fx - mu * fz);
            qp.b[row + 4] = -(fy - mu * fz);
            qp.b[row + 5] = -(-fy - mu * fz);
        }
        qp.solver
            .update_P(&qp.p_values)
            .map_err(|e| e.to_string())?;
        qp.solver.update_b(&qp.b).map_err(|e| e.to_string())?;
        qp.solver.solve();
        let sol = &qp.solver.solution;
        if sol.status != SolverStatus::Solved || !sol.x.iter().all(|v| v.is_finite()) {
            return Err(format!("Clarabel status {:?}", sol.status));
        }
        let mut y = [0.0; 3 * NUM_LEGS];
        y[..n].copy_from_slice(&sol.x[..n]);
        let mut active = [false; ROWS_PER_LEG * NUM_LEGS];
        for (i, a) in active
            .iter_mut()
            .enumerate()
            .take(ROWS_PER_LEG * qp.legs.len())
        {
            *a = sol.z[i] > sol.s[i];
        }
        if let Some(polished) = polish(&h, idx, &qp.b, mu, active) {
            y = polished;
        }
        let mut f = [Vector3::zeros(); NUM_LEGS];
        for (j, &l) in qp.legs.iter().enumerate() {
            f[l] = Vector3::new(
                y[3 * j] + x_u[3 * l],
                y[3 * j + 1] + x_u[3 * l + 1],
                y[3 * j + 2] + x_u[3 * l + 2],
            );
        }
        Ok((f, sol.iterations))
    }

    /// The objective (4-40) of `forces`.
    pub fn objective(
        &self,
        stance: &[bool; NUM_LEGS],
        r: &[Vector3<f64>; NUM_LEGS],
        wrench: &[f64; 6],
        forces: &[Vector3<f64>; NUM_LEGS],
    ) -> f64 {
        let w = contact_wrench(stance, r, forces);
        let mut reg = 0.0;
        for i in 0..NUM_LEGS {
            if stance[i] {
                reg += self.params.force_weight * forces[i].norm_squared();
            }
        }
        (0..6)
            .map(|k| self.params.wrench_weights[k] * (w[k] - wrench[k]).powi(2))
            .sum::<f64>()
            + reg
    }

    /// Whether `forces` satisfy the constraints of (4-40) to `tol`.
    pub fn feasible(
        &self,
        stance: &[bool; NUM_LEGS],
        forces: &[Vector3<f64>; NUM_LEGS],
        tol: f64,
    ) -> bool {
        (0..NUM_LEGS).all(|i| {
            let f = forces[i];
            if !stance[i] {
                return f == Vector3::zeros();
            }
            f.z >= self.params.f_min - tol
                && f.z <= self.f_max + tol
                && f.x.abs() <= self.params.mu * f.z + tol
                && f.y.abs() <= self.params.mu * f.z + tol
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Independent dense formulation: H, g of f(x) = xᵀHx − 2gᵀx and constraints C x ≤ d over the
    /// stance legs' forces.
    fn dense(
        p: &ForceQpParams,
        f_max: f64,
        legs: &[usize],
        r: &[Vector3<f64>; 4],
        w: &[f64; 6],
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let n = 3 * legs.len();
        let mut a = DMatrix::zeros(6, n);
        for (k, &l) in legs.iter().enumerate() {
            for d in 0..3 {
                a[(d, 3 * k + d)] = 1.0;
            }
            let s = skew(&r[l]);
            for i in 0..3 {
                for j in 0..3 {
                    a[(3 + i, 3 * k + j)] = s[(i, j)];
                }
            }
        }
        let s = DMatrix::from_diagonal(&DVector::from_column_slice(&p.wrench_weights));
        let h = a.transpose() * &s * &a + DMatrix::identity(n, n) * p.force_weight;
        let g = a.transpose() * &s * DVector::from_column_slice(w);
        let mut c = DMatrix::zeros(6 * legs.len(), n);
        let mut d = DVector::zeros(6 * legs.len());
        for k in 0..legs.len() {
            let (row, col) = (6 * k, 3 * k);
            c[(row, col + 2)] = -1.0;
            d[row] = -p.f_min;
            c[(row + 1, col + 2)] = 1.0;
            d[row + 1] = f_max;
            for (o, (ax, sgn)) in [(0usize, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
                .iter()
                .enumerate()
            {
                c[(row + 2 + o, col + ax)] = *sgn;
                c[(row + 2 + o, col + 2)] = -p.mu;
            }
        }
        (h, g, c, d)
    }

    /// KKT solution on a given active set: (x, λ) or None if singular.
    fn kkt(
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        c: &DMatrix<f64>,
        d: &DVector<f64>,
        active: &[usize],
    ) -> Option<(DVector<f64>, DVector<f64>)> {
        let n = h.nrows();
        let m = active.len();
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(&(h * 2.0));
        let mut rhs = DVector::zeros(n + m);
        rhs.rows_mut(0, n).copy_from(&(g * 2.0));
        for (j, &a) in active.iter().enumerate() {
            for i in 0..n {
                k[(i, n + j)] = c[(a, i)];
                k[(n + j, i)] = c[(a, i)];
            }
            rhs[n + j] = d[a];
        }
        let sol = k.lu().solve(&rhs)?;
        Some((sol.rows(0, n).into_owned(), sol.rows(n, m).into_owned()))
    }

    fn random_case(seed: u64) -> ([Vector3<f64>; 4], [f64; 6]) {
        // A small LCG: reproducible without a dependency.
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut u = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let r = [
            Vector3::new(0.45 + 0.1 * u(), 0.23, -0.85),
            Vector3::new(0.45 + 0.1 * u(), -0.23, -0.85),
            Vector3::new(-0.35 + 0.1 * u(), 0.23, -0.85),
            Vector3::new(-0.35 + 0.1 * u(), -0.23, -0.85),
        ];
        // Lateral forces up to ±400 N and torques up to ±100 N m: friction and force bounds
        // become active on many draws.
        let w = [
            800.0 * (u() - 0.5),
            800.0 * (u() - 0.5),
            519.5 + 600.0 * (u() - 0.5),
            200.0 * (u() - 0.5),
            200.0 * (u() - 0.5),
            100.0 * (u() - 0.5),
        ];
        (r, w)
    }

    #[test]
    fn matches_the_exact_optimum_of_two_leg_stances() {
        let model = RobotModel::argos().unwrap();
        let p = ForceQpParams::default();
        let mut qp = ForceDistribution::new(&model, p).unwrap();
        let mut active_cases = 0;
        for seed in 0..25 {
            let (r, w) = random_case(seed);
            for stance in [[true, false, false, true], [false, true, true, false]] {
                let legs: Vec<usize> = (0..4).filter(|&i| stance[i]).collect();
                let sol = qp.solve(stance, &r, &w);
                assert!(sol.solved);
                let (h, g, c, d) = dense(&p, qp.f_max(), &legs, &r, &w);
                // Enumerate all active sets of the 12 constraints: the optimum is the equality-
                // constrained minimiser of its active set, and no feasible point is lower, so it
                // is the feasible candidate of least objective.
                let f = |x: &DVector<f64>| (x.transpose() * &h * x)[(0, 0)] - 2.0 * g.dot(x);
                let mut best: Option<(f64, DVector<f64>, usize)> = None;
                for set in 0u32..(1 << 12) {
                    let active: Vec<usize> = (0..12).filter(|b| set & (1 << b) != 0).collect();
                    if active.len() > 6 {
                        continue;
                    }
                    let Some((x, _)) = kkt(&h, &g, &c, &d, &active) else {
                        continue;
                    };
                    if x.iter().all(|v| v.is_finite()) && (&c * &x - &d).iter().all(|v| *v <= 1e-9)
                    {
                        let fx = f(&x);
                        if best.as_ref().is_none_or(|b| fx < b.0) {
                            best = Some((fx, x, active.len()));
                        }
                    }
                }
                let (_, exact, n_active) = best.expect("the QP is feasible");
                if n_active > 0 {
                    active_cases += 1;
                }
                let fx: [Vector3<f64>; 4] =
                    std::array::from_fn(|i| match legs.iter().position(|&l| l == i) {
                        Some(k) => Vector3::new(exact[3 * k], exact[3 * k + 1], exact[3 * k + 2]),
                        None => Vector3::zeros(),
                    });
                let (o_c, o_x) = (
                    qp.objective(&stance, &r, &w, &sol.forces),
                    qp.objective(&stance, &r, &w, &fx),
                );
                assert!(
                    o_c <= o_x * (1.0 + 1e-7) + 1e-7,
                    "seed {seed}: Clarabel objective {o_c} above the exact {o_x}"
                );
                for (k, &l) in legs.iter().enumerate() {
                    let diff = (sol.forces[l]
                        - Vector3::new(exact[3 * k], exact[3 * k + 1], exact[3 * k + 2]))
                    .norm();
                    assert!(
                        diff < 1e-4 * (1.0 + exact.norm()),
                        "seed {seed}: leg {l} differs by {diff} N"
                    );
                }
                assert!(qp.feasible(&stance, &sol.forces, 1e-6));
            }
        }
        assert!(
            active_cases > 10,
            "too few draws with active constraints ({active_cases})"
        );
    }

    #[test]
    fn four_leg_solutions_are_not_improved_by_any_feasible_neighbour() {
        let model = RobotModel::argos().unwrap();
        let p = ForceQpParams::default();
        let mut qp = ForceDistribution::new(&model, p).unwrap();
        for seed in 100..130 {
            let (r, w) = random_case(seed);
            let stance = [true; 4];
            let sol = qp.solve(stance, &r, &w);
            assert!(sol.solved);
            assert!(qp.feasible(&stance, &sol.forces, 1e-6));
            // Convex: a point no feasible neighbour improves on is the optimum. Probe 3000
            // random feasible neighbours at several scales.
            let o = qp.objective(&stance, &r, &w, &sol.forces);
            let mut state = seed;
            let mut u = move || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let mut probes = 0;
            for k in 0..3000 {
                let scale = [1e-3, 1e-2, 1e-1, 1.0][k % 4];
                let f: [Vector3<f64>; 4] =
                    std::array::from_fn(|i| sol.forces[i] + Vector3::new(u(), u(), u()) * scale);
                if qp.feasible(&stance, &f, 0.0) {
                    probes += 1;
                    let of = qp.objective(&stance, &r, &w, &f);
                    assert!(
                        o <= of + 1e-6 * o.abs().max(1.0),
                        "seed {seed}: a neighbour is better ({of} < {o})"
                    );
                }
            }
            assert!(probes > 20, "seed {seed}: only {probes} feasible probes");
        }
    }

    #[test]
    fn standing_wrench_is_distributed_like_the_statics() {
        let model = RobotModel::argos().unwrap();
        let q = argos_kin::thesis_stance();
        let s = argos_kin::solve_statics(&model, &q, [true; 4]).unwrap();
        let r: [Vector3<f64>; 4] = std::array::from_fn(|i| s.legs[i].contact_point - s.com);
        let mut qp = ForceDistribution::new(&model, ForceQpParams::default()).unwrap();
        let sol = qp.solve([true; 4], &r, &[0.0, 0.0, s.weight, 0.0, 0.0, 0.0]);
        assert!(sol.solved);
        let total: Vector3<f64> = sol.forces.iter().sum();
        // W = 1e-5 shrinks each force by about W·F/S ≈ 1e-3 N.
        assert!(
            (total - Vector3::new(0.0, 0.0, s.weight)).norm() < 0.05,
            "{total:?}"
        );
        // Left/right symmetric, and more load on the rear feet, as in the statics.
        assert!((sol.forces[0].z - sol.forces[1].z).abs() < 1e-3);
        assert!(sol.forces[2].z > sol.forces[0].z);
    }

    #[test]
    fn failures_fall_back_and_are_counted() {
        let model = RobotModel::argos().unwrap();
        let mut qp = ForceDistribution::new(&model, ForceQpParams::default()).unwrap();
        let (r, w) = random_case(1);
        let stance = [true, false, false, true];
        let good = qp.solve(stance, &r, &w);
        assert!(good.solved);
        let mut bad = w;
        bad[2] = f64::NAN;
        let fb = qp.solve(stance, &r, &bad);
        assert!(!fb.solved);
        assert_eq!(
            fb.forces, good.forces,
            "last good forces of this stance set"
        );
        assert_eq!(qp.faults(), 1);
        // No good solution yet for another set: the weight split evenly.
        let fb = qp.solve([true; 4], &r, &bad);
        assert!((fb.forces[2].z - 52.96 * 9.81 / 4.0).abs() < 1e-9);
        assert!(fb.forces.iter().all(|f| f.iter().all(|v| v.is_finite())));
        assert!(
            ForceDistribution::new(
                &model,
                ForceQpParams {
                    mu: -1.0,
                    ..Default::default()
                }
            )
            .is_err()
        );
    }
}
