//! The interior point of an [`OcpQp`] on a Riccati recursion: Mehrotra's predictor-corrector
//! (a primal-dual path-following method), whose Newton systems are solved stage by stage.
//!
//! Each iteration (see [`RiccatiQp::solve`]):
//! 1. residuals: dynamics, inequalities (with slacks s ≥ 0), stationarity (the costates
//!    eliminated backwards), complementarity μ = sᵀλ / m; stop when all are below tolerance;
//! 2. factorise: the inequalities' barrier curvature W = λ / s enters each stage's Hessian,
//!    and one backward sweep gives the cost-to-go matrices P_k and the Cholesky factors of the
//!    reduced control Hessians R_k + B_kᵀ P_{k+1} B_k + D_kᵀ W D_k (the only factorisations);
//! 3. predictor: the affine-scaling direction (σ = 0), one backward sweep of vectors and one
//!    forward roll-out on the factors of 2;
//! 4. corrector: the centring σ = (μ_aff / μ)³ and Mehrotra's second-order term, a second
//!    sweep on the same factors;
//! 5. step: the largest step keeping s and λ positive, times 0.995.

use nalgebra::{DMatrix, DVector};

use super::dense::{SparseRows, cholesky_in_place};
use super::{OcpQp, QpError, QpStage};

/// Options of [`RiccatiQp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpOptions {
    /// Tolerance on the scaled residuals and on μ.
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
    /// Fraction of the step to the boundary of s, λ > 0.
    pub fraction_to_boundary: f64,
}

impl Default for QpOptions {
    fn default() -> Self {
        QpOptions {
            tol: 1e-9,
            max_iter: 50,
            fraction_to_boundary: 0.995,
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    /// Every residual below tolerance.
    Solved,
    /// The iteration limit was reached first (the iterate is the last one).
    MaxIterations,
}

impl QpStatus {
    /// A short name for logs.
    pub fn name(&self) -> &'static str {
        match self {
            QpStatus::Solved => "solved",
            QpStatus::MaxIterations => "max_iterations",
        }
    }
}

/// The outcome of a solve; the iterate itself is read from the solver ([`RiccatiQp::x`],
/// [`RiccatiQp::u`], [`RiccatiQp::multipliers`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpSolution {
    /// How it ended.
    pub status: QpStatus,
    /// Interior-point iterations.
    pub iterations: usize,
    /// The objective at the final iterate.
    pub objective: f64,
    /// ‖dynamics and inequality residuals‖∞.
    pub primal_residual: f64,
    /// ‖stationarity residual‖∞.
    pub dual_residual: f64,
    /// Complementarity sᵀλ / m.
    pub mu: f64,
}

/// The iterate and the scratch of one stage.
#[derive(Debug, Clone)]
struct StageWork {
    x: DVector<f64>,
    u: DVector<f64>,
    s: DVector<f64>,
    lam: DVector<f64>,
    dx: DVector<f64>,
    du: DVector<f64>,
    ds: DVector<f64>,
    dlam: DVector<f64>,
    /// Mehrotra's corrector term Δs_aff ∘ Δλ_aff.
    corr: DVector<f64>,
    /// W = λ / s.
    w: DVector<f64>,
    /// Inequality residual C x + D u + s − d.
    rp: DVector<f64>,
    /// Dynamics residual A x + B u + c − x_{k+1}.
    e: DVector<f64>,
    /// Cost gradients ∇_x, ∇_u (then the Newton linear terms).
    gx: DVector<f64>,
    gu: DVector<f64>,
    /// Costate π_k.
    pi: DVector<f64>,
    /// v = λ + (λ ∘ r_p − r_c) / s.
    v: DVector<f64>,
    /// C Δx + D Δu.
    gdz: DVector<f64>,
    /// The non-zeros of A, C and D by rows, and of D's coupled columns (renumbered): A is the
    /// identity plus a few entries in an MPC's model.
    a_rows: SparseRows,
    c_rows: SparseRows,
    d_rows: SparseRows,
    da_rows: SparseRows,
    /// The coupled controls (those that enter the dynamics, the constraints, S or R's off
    /// diagonal) and the decoupled rest, whose Newton step is −h_u,j / R_jj: an MPC's swing
    /// feet, half of its controls, stay out of the Riccati blocks (which are then na × na, the
    /// leading blocks of `l`, `y`, `pb`, `bt`, `yt`).
    active: Vec<usize>,
    free: Vec<usize>,
    /// B's coupled columns, R's and S's coupled rows, h_u (the full linear term).
    ba: DMatrix<f64>,
    ra: DMatrix<f64>,
    sa: DMatrix<f64>,
    hu: DVector<f64>,
    /// Aᵀ and Bᵀ (products with a transpose are slow in nalgebra; these are copied once per
    /// solve) and Yᵀ.
    at: DMatrix<f64>,
    bt: DMatrix<f64>,
    yt: DMatrix<f64>,
    /// P_{k+1} A, P_{k+1} B.
    pa: DMatrix<f64>,
    pb: DMatrix<f64>,
    /// Cholesky factor L of the reduced control Hessian, and the inverses of its diagonal
    /// (the substitutions multiply: a division's latency chained through them was a fifth of
    /// the solve).
    l: DMatrix<f64>,
    l_inv_diag: DVector<f64>,
    /// Y = L⁻¹ H_ux.
    y: DMatrix<f64>,
    /// Cost-to-go P_k and p_k.
    p_mat: DMatrix<f64>,
    p_vec: DVector<f64>,
    /// z = L⁻¹ h_u.
    z: DVector<f64>,
    /// l = p_{k+1} + P_{k+1} e_k (next-state sized) and h_x (state sized).
    lvec: DVector<f64>,
    hx: DVector<f64>,
}

impl StageWork {
    fn new(nx: usize, nu: usize, nc: usize, nx_next: usize) -> StageWork {
        let v = DVector::zeros;
        let m = DMatrix::zeros;
        StageWork {
            x: v(nx),
            u: v(nu),
            s: v(nc),
            lam: v(nc),
            dx: v(nx),
            du: v(nu),
            ds: v(nc),
            dlam: v(nc),
            corr: v(nc),
            w: v(nc),
            rp: v(nc),
            e: v(nx_next),
            gx: v(nx),
            gu: v(nu),
            pi: v(nx),
            v: v(nc),
            gdz: v(nc),
            c_rows: SparseRows::with_capacity(nc, nx),
            d_rows: SparseRows::with_capacity(nc, nu),
            at: m(nx, nx_next),
            da_rows: SparseRows::with_capacity(nc, nu),
            a_rows: SparseRows::with_capacity(nx_next, nx),
            active: Vec::with_capacity(nu),
            free: Vec::with_capacity(nu),
            ba: m(nx_next, nu),
            ra: m(nu, nu),
            sa: m(nu, nx),
            hu: v(nu),
            bt: m(nu, nx_next),
            yt: m(nx, nu),
            pa: m(nx_next, nx),
            pb: m(nx_next, nu),
            l: m(nu, nu),
            l_inv_diag: v(nu),
            y: m(nu, nx),
            p_mat: m(nx, nx),
            p_vec: v(nx),
            z: v(nu),
            lvec: v(nx_next),
            hx: v(nx),
        }
    }
}

/// The Riccati interior point for OCP-QPs of one shape (built once per shape; solves allocate
/// nothing).
#[derive(Debug, Clone)]
pub struct RiccatiQp {
    options: QpOptions,
    work: Vec<StageWork>,
    /// The dimensions it was built for, (nx, nu, nc) per stage.
    dims: Vec<(usize, usize, usize)>,
}

impl RiccatiQp {
    /// A solver for problems shaped like `qp`.
    pub fn new(qp: &OcpQp, options: QpOptions) -> Result<RiccatiQp, QpError> {
        qp.validate()?;
        if !(options.tol > 0.0 && options.max_iter > 0) {
            return Err(QpError::Dimensions(
                "tolerance and iteration limit must be positive".into(),
            ));
        }
        let n = qp.horizon();
        let dims: Vec<_> = qp.stages.iter().map(|s| (s.nx(), s.nu(), s.nc())).collect();
        let work = (0..=n)
            .map(|k| {
                let (nx, nu, nc) = dims[k];
                let next = if k < n { dims[k + 1].0 } else { 0 };
                StageWork::new(nx, nu, nc, next)
            })
            .collect();
        Ok(RiccatiQp {
            options,
            work,
            dims,
        })
    }

    /// The state x_k of the last solve.
    pub fn x(&self, k: usize) -> &DVector<f64> {
        &self.work[k].x
    }

    /// The control u_k of the last solve.
    pub fn u(&self, k: usize) -> &DVector<f64> {
        &self.work[k].u
    }

    /// The inequality multipliers λ_k of the last solve.
    pub fn multipliers(&self, k: usize) -> &DVector<f64> {
        &self.work[k].lam
    }

    /// Solves `qp` from a cold start: controls zero, states rolled out, slacks and multipliers
    /// one (slacks at least the constraint margin).
    pub fn solve(&mut self, qp: &OcpQp) -> Result<QpSolution, QpError> {
        self.check_shape(qp)?;
        for k in 0..self.work.len() {
            self.work[k].u.fill(0.0);
        }
        self.roll_out(qp);
        self.init_slacks(qp, 1.0);
        self.iterate(qp)
    }

    /// Solves `qp` starting from the controls and multipliers already in the solver (the
    /// previous solution, shifted by the caller with [`RiccatiQp::shift`] for the next MPC
    /// tick, or controls set with [`RiccatiQp::u_mut`]): the states rolled out from the
    /// controls, the slacks the constraint margins, slacks and multipliers at least `floor`
    /// (away from the boundary, where an interior point cannot move).
    pub fn solve_warm(&mut self, qp: &OcpQp, floor: f64) -> Result<QpSolution, QpError> {
        self.check_shape(qp)?;
        if !(floor > 0.0 && floor.is_finite()) {
            return Err(QpError::Dimensions(format!(
                "warm-start floor must be positive, got {floor}"
            )));
        }
        self.roll_out(qp);
        for (st, wk) in qp.stages.iter().zip(&mut self.work) {
            wk.s.copy_from(&st.d);
            wk.c_rows.mul_add(-1.0, &wk.x, &mut wk.s);
            wk.d_rows.mul_add(-1.0, &wk.u, &mut wk.s);
            wk.s.apply(|v| *v = v.max(floor));
            wk.lam.apply(|v| *v = v.max(floor));
        }
        self.iterate(qp)
    }

    /// Moves the controls, slacks and multipliers one stage earlier (the MPC shift) where the
    /// neighbouring stages have the same shape; the last stage's are kept.
    pub fn shift(&mut self) {
        for k in 0..self.work.len() - 1 {
            let (a, b) = self.work.split_at_mut(k + 1);
            let (cur, next) = (&mut a[k], &b[0]);
            if cur.u.len() == next.u.len() {
                cur.u.copy_from(&next.u);
            }
            if cur.s.len() == next.s.len() {
                cur.s.copy_from(&next.s);
                cur.lam.copy_from(&next.lam);
            }
        }
    }

    /// The control of stage `k`, to set a warm start in place.
    pub fn u_mut(&mut self, k: usize) -> &mut DVector<f64> {
        &mut self.work[k].u
    }

    /// Sets every multiplier to zero (the next [`RiccatiQp::solve_warm`] starts them at its
    /// floor): for a warm start from controls alone.
    pub fn forget_multipliers(&mut self) {
        for wk in &mut self.work {
            wk.lam.fill(0.0);
        }
    }

    /// Checks `qp` against the shape the solver was built for and reads the non-zeros of its
    /// inequality matrices.
    fn check_shape(&mut self, qp: &OcpQp) -> Result<(), QpError> {
        qp.validate()?;
        let same = qp.stages.len() == self.dims.len()
            && qp
                .stages
                .iter()
                .zip(&self.dims)
                .all(|(s, d)| (s.nx(), s.nu(), s.nc()) == *d);
        if !same {
            return Err(QpError::Dimensions(
                "the problem's shape is not the one the solver was built for".into(),
            ));
        }
        for (k, (st, wk)) in qp.stages.iter().zip(&mut self.work).enumerate() {
            wk.a_rows.load(&st.a);
            wk.c_rows.load(&st.cx);
            wk.d_rows.load(&st.du);
            split_controls(st, wk);
            // A decoupled control's Hessian is its R_jj alone: checked here, once per solve.
            if wk.free.iter().any(|&j| st.r_uu[(j, j)] <= 0.0) {
                return Err(QpError::NotConvex { stage: k });
            }
            gather(st, wk);
        }
        Ok(())
    }

    /// The interior-point loop.
    fn iterate(&mut self, qp: &OcpQp) -> Result<QpSolution, QpError> {
        let o = self.options;
        let mut iterations = 0;
        loop {
            let res = self.residuals(qp);
            let converged = res.primal <= o.tol * res.primal_scale
                && res.dual <= o.tol * res.dual_scale
                && res.mu <= o.tol;
            if converged || iterations >= o.max_iter {
                let status = if converged {
                    QpStatus::Solved
                } else {
                    QpStatus::MaxIterations
                };
                return Ok(QpSolution {
                    status,
                    iterations,
                    objective: self.objective(qp),
                    primal_residual: res.primal,
                    dual_residual: res.dual,
                    mu: res.mu,
                });
            }
            self.factorise(qp)?;
            // Predictor: the affine-scaling direction.
            self.newton_direction(qp, None);
            let alpha_aff = self.max_step(1.0);
            let mu_aff = self.mu_after(alpha_aff);
            let sigma = (mu_aff / res.mu).powi(3).min(1.0);
            for wk in &mut self.work {
                wk.corr.copy_from(&wk.ds);
                wk.corr.component_mul_assign(&wk.dlam);
            }
            // Corrector: centring plus Mehrotra's second-order term, on the same factors.
            self.newton_direction(qp, Some(sigma * res.mu));
            let alpha = self.max_step(o.fraction_to_boundary);
            self.take_step(alpha);
            iterations += 1;
        }
    }

    /// x_1 … x_N from x_0 and the controls.
    fn roll_out(&mut self, qp: &OcpQp) {
        self.work[0].x.copy_from(&qp.x0);
        for k in 0..qp.horizon() {
            let st = &qp.stages[k];
            let (a, b) = self.work.split_at_mut(k + 1);
            let (cur, next) = (&a[k], &mut b[0]);
            next.x.copy_from(&st.c);
            next.x.gemv(1.0, &st.a, &cur.x, 1.0);
            next.x.gemv(1.0, &st.b, &cur.u, 1.0);
        }
    }

    /// Slacks s = max(d − C x − D u, floor), multipliers λ = floor / … so that s λ = floor².
    fn init_slacks(&mut self, qp: &OcpQp, floor: f64) {
        for (st, wk) in qp.stages.iter().zip(&mut self.work) {
            wk.s.copy_from(&st.d);
            wk.c_rows.mul_add(-1.0, &wk.x, &mut wk.s);
            wk.d_rows.mul_add(-1.0, &wk.u, &mut wk.s);
            for i in 0..wk.s.len() {
                wk.s[i] = wk.s[i].max(floor);
                wk.lam[i] = floor * floor / wk.s[i];
            }
        }
    }

    /// The objective from the gradients [`RiccatiQp::residuals`] left in the work:
    /// f = ½ (xᵀ∇_x + uᵀ∇_u) + ½ (qᵀx + rᵀu) (no allocation).
    fn objective(&self, qp: &OcpQp) -> f64 {
        let mut f = 0.0;
        for (st, wk) in qp.stages.iter().zip(&self.work) {
            f += 0.5 * (wk.x.dot(&wk.gx) + wk.u.dot(&wk.gu) + st.q.dot(&wk.x) + st.r.dot(&wk.u));
        }
        f
    }

    /// Residuals of the current iterate; leaves ∇f in gx, gu and r_p, e in the work.
    fn residuals(&mut self, qp: &OcpQp) -> Residuals {
        let n = qp.horizon();
        let (mut primal, mut dual, mut comp, mut m) = (0f64, 0f64, 0.0, 0usize);
        let (mut d_scale, mut g_scale) = (0f64, 0f64);
        for k in 0..=n {
            let st = &qp.stages[k];
            let (a, b) = self.work.split_at_mut(k + 1);
            let wk = &mut a[k];
            // Inequalities.
            wk.rp.copy_from(&wk.s);
            wk.rp -= &st.d;
            wk.c_rows.mul_add(1.0, &wk.x, &mut wk.rp);
            wk.d_rows.mul_add(1.0, &wk.u, &mut wk.rp);
            primal = primal.max(wk.rp.amax());
            d_scale = d_scale.max(st.d.amax());
            comp += wk.s.dot(&wk.lam);
            m += wk.s.len();
            // Cost gradients.
            wk.gx.copy_from(&st.q);
            wk.gx.gemv(1.0, &st.q_xx, &wk.x, 1.0);
            wk.gx.gemv_tr(1.0, &st.s_ux, &wk.u, 1.0);
            wk.gu.copy_from(&st.r);
            wk.gu.gemv(1.0, &st.r_uu, &wk.u, 1.0);
            wk.gu.gemv(1.0, &st.s_ux, &wk.x, 1.0);
            g_scale = g_scale.max(wk.gx.amax()).max(wk.gu.amax());
            // Dynamics.
            if k < n {
                let next = &b[0];
                wk.e.copy_from(&st.c);
                wk.e -= &next.x;
                wk.e.gemv(1.0, &st.a, &wk.x, 1.0);
                wk.e.gemv(1.0, &st.b, &wk.u, 1.0);
                primal = primal.max(wk.e.amax());
            }
        }
        // Stationarity in u with the costates eliminated backwards:
        // π_N = ∇x_N + C_Nᵀλ_N, π_k = ∇x_k + C_kᵀλ_k + A_kᵀπ_{k+1}, r_u = ∇u + Dᵀλ + Bᵀπ_{k+1}.
        for k in (0..=n).rev() {
            let (a, b) = self.work.split_at_mut(k + 1);
            let wk = &mut a[k];
            wk.pi.copy_from(&wk.gx);
            wk.c_rows.tr_mul_add(&wk.lam, &mut wk.pi);
            if k < n {
                let next = &b[0];
                wk.pi.gemv(1.0, &wk.at, &next.pi, 1.0);
                // r_u kept in hx's place would need a buffer of nu: use z (free until factorise).
                wk.z.copy_from(&wk.gu);
                wk.d_rows.tr_mul_add(&wk.lam, &mut wk.z);
                // Bᵀπ over the coupled controls (a decoupled one's column of B is zero).
                let na = wk.active.len();
                let mut bp = wk.hu.rows_mut(0, na);
                bp.gemv(1.0, &wk.bt.rows(0, na), &next.pi, 0.0);
                for (i, &j) in wk.active.iter().enumerate() {
                    wk.z[j] += wk.hu[i];
                }
                dual = dual.max(wk.z.amax());
            }
        }
        Residuals {
            primal,
            dual,
            mu: if m > 0 { comp / m as f64 } else { 0.0 },
            primal_scale: 1.0 + d_scale,
            dual_scale: 1.0 + g_scale,
        }
    }

    /// The backward sweep of matrices: W, P_k, the factors L_k and Y_k = L_k⁻¹ H_ux.
    fn factorise(&mut self, qp: &OcpQp) -> Result<(), QpError> {
        let n = qp.horizon();
        for k in (0..=n).rev() {
            let st = &qp.stages[k];
            let (a, b) = self.work.split_at_mut(k + 1);
            let wk = &mut a[k];
            for i in 0..wk.w.len() {
                wk.w[i] = wk.lam[i] / wk.s[i];
            }
            // H_xx into p_mat (it becomes P_k below).
            wk.p_mat.copy_from(&st.q_xx);
            wk.c_rows
                .add_weighted_cross(&wk.w, &wk.c_rows, &mut wk.p_mat);
            if k == n {
                continue;
            }
            let next = &b[0];
            let (na, nx) = (wk.active.len(), wk.p_mat.nrows());
            wk.a_rows.right_mul(&next.p_mat, &mut wk.pa);
            wk.a_rows.tr_left_mul_add(&wk.pa, &mut wk.p_mat);
            if na > 0 {
                // The coupled controls: H_uu into l, H_ux into y (leading na rows).
                let mut pb = wk.pb.columns_mut(0, na);
                pb.gemm(1.0, &next.p_mat, &wk.ba.columns(0, na), 0.0);
                let bt = wk.bt.rows(0, na);
                let mut l = wk.l.view_mut((0, 0), (na, na));
                l.copy_from(&wk.ra.view((0, 0), (na, na)));
                l.gemm(1.0, &bt, &wk.pb.columns(0, na), 1.0);
                wk.da_rows.add_weighted_cross(&wk.w, &wk.da_rows, &mut l);
                let mut y = wk.y.rows_mut(0, na);
                y.copy_from(&wk.sa.rows(0, na));
                y.gemm(1.0, &bt, &wk.pa, 1.0);
                wk.da_rows.add_weighted_cross(&wk.w, &wk.c_rows, &mut y);
                if !cholesky_in_place(&mut wk.l, na) {
                    return Err(QpError::NotConvex { stage: k });
                }
                for i in 0..na {
                    wk.l_inv_diag[i] = 1.0 / wk.l[(i, i)];
                }
                forward_substitute(&wk.l, &wk.l_inv_diag, &mut wk.y, na);
                // P_k = H_xx − Yᵀ Y, kept symmetric.
                for i in 0..na {
                    for c in 0..nx {
                        wk.yt[(c, i)] = wk.y[(i, c)];
                    }
                }
                wk.p_mat
                    .gemm(-1.0, &wk.yt.columns(0, na), &wk.y.rows(0, na), 1.0);
            }
            symmetrise(&mut wk.p_mat);
        }
        Ok(())
    }

    /// The Newton direction on the factors of [`RiccatiQp::factorise`]: the affine-scaling one
    /// (`centre` None: r_c = s ∘ λ) or the corrected one (r_c = s ∘ λ + Δs_aff ∘ Δλ_aff − σμ).
    fn newton_direction(&mut self, qp: &OcpQp, centre: Option<f64>) {
        let n = qp.horizon();
        // Linear terms g = ∇f + Gᵀ v, v = λ + (λ ∘ r_p − r_c) / s.
        for wk in &mut self.work {
            for i in 0..wk.v.len() {
                let rc = match centre {
                    None => wk.s[i] * wk.lam[i],
                    Some(sm) => wk.s[i] * wk.lam[i] + wk.corr[i] - sm,
                };
                wk.v[i] = wk.lam[i] + (wk.lam[i] * wk.rp[i] - rc) / wk.s[i];
            }
            wk.hx.copy_from(&wk.gx);
            wk.c_rows.tr_mul_add(&wk.v, &mut wk.hx);
            wk.hu.copy_from(&wk.gu);
            wk.d_rows.tr_mul_add(&wk.v, &mut wk.hu);
        }
        // Backward sweep of vectors: p_N = g_x,N; l = p_{k+1} + P_{k+1} e_k,
        // h_u = g_u + Bᵀ l, h_x = g_x + Aᵀ l, z = L⁻¹ h_u, p_k = h_x − Yᵀ z.
        for k in (0..=n).rev() {
            let (a, b) = self.work.split_at_mut(k + 1);
            let wk = &mut a[k];
            if k == n {
                wk.p_vec.copy_from(&wk.hx);
                continue;
            }
            let next = &b[0];
            let na = wk.active.len();
            wk.lvec.copy_from(&next.p_vec);
            wk.lvec.gemv(1.0, &next.p_mat, &wk.e, 1.0);
            wk.hx.gemv(1.0, &wk.at, &wk.lvec, 1.0);
            wk.p_vec.copy_from(&wk.hx);
            if na > 0 {
                // z = L⁻¹ h_u over the coupled controls.
                for (i, &j) in wk.active.iter().enumerate() {
                    wk.z[i] = wk.hu[j];
                }
                let mut z = wk.z.rows_mut(0, na);
                z.gemv(1.0, &wk.bt.rows(0, na), &wk.lvec, 1.0);
                forward_substitute_slice(&wk.l, &wk.l_inv_diag, &mut wk.z.as_mut_slice()[..na]);
                wk.p_vec
                    .gemv(-1.0, &wk.yt.columns(0, na), &wk.z.rows(0, na), 1.0);
            }
        }
        // Forward roll-out: Δx_0 = 0, Δu = −L⁻ᵀ (Y Δx + z), Δx' = A Δx + B Δu + e.
        self.work[0].dx.fill(0.0);
        for k in 0..=n {
            let st = &qp.stages[k];
            let (a, b) = self.work.split_at_mut(k + 1);
            let wk = &mut a[k];
            if k < n {
                let na = wk.active.len();
                // Coupled: Δu_a = −L⁻ᵀ (Y Δx + z); decoupled: Δu_j = −h_u,j / R_jj.
                let mut za = wk.z.rows_mut(0, na);
                za.gemv(1.0, &wk.y.rows(0, na), &wk.dx, 1.0);
                back_substitute_slice(&wk.l, &wk.l_inv_diag, &mut wk.z.as_mut_slice()[..na]);
                for (i, &j) in wk.active.iter().enumerate() {
                    wk.du[j] = -wk.z[i];
                }
                for &j in &wk.free {
                    wk.du[j] = -wk.hu[j] / st.r_uu[(j, j)];
                }
                let next = &mut b[0];
                next.dx.copy_from(&wk.e);
                next.dx.gemv(1.0, &st.a, &wk.dx, 1.0);
                next.dx.gemv(1.0, &st.b, &wk.du, 1.0);
            }
            // Δs = −r_p − G Δz, Δλ = W G Δz + (v − λ).
            wk.gdz.fill(0.0);
            wk.c_rows.mul_add(1.0, &wk.dx, &mut wk.gdz);
            wk.d_rows.mul_add(1.0, &wk.du, &mut wk.gdz);
            for i in 0..wk.ds.len() {
                wk.ds[i] = -wk.rp[i] - wk.gdz[i];
                wk.dlam[i] = wk.w[i] * wk.gdz[i] + wk.v[i] - wk.lam[i];
            }
        }
    }

    /// The largest α ≤ 1 with s + α Δs, λ + α Δλ ≥ (1 − τ) (s, λ), τ = `fraction`.
    fn max_step(&self, fraction: f64) -> f64 {
        let mut alpha: f64 = 1.0;
        for wk in &self.work {
            for i in 0..wk.s.len() {
                if wk.ds[i] < 0.0 {
                    alpha = alpha.min(-fraction * wk.s[i] / wk.ds[i]);
                }
                if wk.dlam[i] < 0.0 {
                    alpha = alpha.min(-fraction * wk.lam[i] / wk.dlam[i]);
                }
            }
        }
        alpha
    }

    fn mu_after(&self, alpha: f64) -> f64 {
        let (mut c, mut m) = (0.0, 0usize);
        for wk in &self.work {
            for i in 0..wk.s.len() {
                c += (wk.s[i] + alpha * wk.ds[i]) * (wk.lam[i] + alpha * wk.dlam[i]);
            }
            m += wk.s.len();
        }
        if m > 0 { c / m as f64 } else { 0.0 }
    }

    fn take_step(&mut self, alpha: f64) {
        for wk in &mut self.work {
            wk.x.axpy(alpha, &wk.dx, 1.0);
            wk.u.axpy(alpha, &wk.du, 1.0);
            wk.s.axpy(alpha, &wk.ds, 1.0);
            wk.lam.axpy(alpha, &wk.dlam, 1.0);
        }
    }
}

/// Residual norms of an iterate.
struct Residuals {
    primal: f64,
    dual: f64,
    mu: f64,
    primal_scale: f64,
    dual_scale: f64,
}

/// Y ← L⁻¹ Y for the leading na × na block of the lower-triangular `l` (its diagonal's inverses
/// `inv_diag`) and the leading na rows of `y`, column by column.
fn forward_substitute(l: &DMatrix<f64>, inv_diag: &DVector<f64>, y: &mut DMatrix<f64>, na: usize) {
    let ld = y.nrows();
    for c in 0..y.ncols() {
        forward_substitute_slice(l, inv_diag, &mut y.as_mut_slice()[c * ld..c * ld + na]);
    }
}

/// x ← L⁻¹ x over the leading x.len() × x.len() block of `l`.
fn forward_substitute_slice(l: &DMatrix<f64>, inv_diag: &DVector<f64>, x: &mut [f64]) {
    let (n, ld) = (x.len(), l.nrows());
    for j in 0..n {
        let xj = x[j] * inv_diag[j];
        x[j] = xj;
        let col = &l.as_slice()[j * ld..j * ld + n];
        for i in j + 1..n {
            x[i] -= col[i] * xj;
        }
    }
}

/// x ← L⁻ᵀ x over the leading x.len() × x.len() block of `l`.
fn back_substitute_slice(l: &DMatrix<f64>, inv_diag: &DVector<f64>, x: &mut [f64]) {
    let (n, ld) = (x.len(), l.nrows());
    for j in (0..n).rev() {
        let col = &l.as_slice()[j * ld..j * ld + n];
        let mut v = x[j];
        for i in j + 1..n {
            v -= col[i] * x[i];
        }
        x[j] = v * inv_diag[j];
    }
}

/// Sorts a stage's controls into coupled (`active`) and decoupled (`free`: a zero column of B
/// and of D, a zero row of S, nothing off R's diagonal).
fn split_controls(st: &QpStage, wk: &mut StageWork) {
    wk.active.clear();
    wk.free.clear();
    for j in 0..st.nu() {
        let decoupled = st.b.column(j).iter().all(|v| *v == 0.0)
            && st.du.column(j).iter().all(|v| *v == 0.0)
            && st.s_ux.row(j).iter().all(|v| *v == 0.0)
            && (0..st.nu()).all(|i| i == j || (st.r_uu[(i, j)] == 0.0 && st.r_uu[(j, i)] == 0.0));
        if decoupled {
            wk.free.push(j);
        } else {
            wk.active.push(j);
        }
    }
}

/// Copies the coupled controls' parts of B (and Bᵀ), R, S and D into the leading blocks, and
/// Aᵀ (products with a transpose are slow in nalgebra; these are copied once per solve).
fn gather(st: &QpStage, wk: &mut StageWork) {
    st.a.transpose_to(&mut wk.at);
    for (c, &j) in wk.active.iter().enumerate() {
        wk.ba.column_mut(c).copy_from(&st.b.column(j));
        wk.bt.row_mut(c).copy_from(&st.b.column(j).transpose());
        wk.sa.row_mut(c).copy_from(&st.s_ux.row(j));
        for (r, &i) in wk.active.iter().enumerate() {
            wk.ra[(r, c)] = st.r_uu[(i, j)];
        }
    }
    wk.da_rows.load_columns(&st.du, &wk.active);
}

/// (M + Mᵀ) / 2 in place.
fn symmetrise(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}
