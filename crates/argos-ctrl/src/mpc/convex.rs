//! The convex MPC of Di Carlo et al. 2018 (thesis ref. \[17\]): the single rigid body
//! (the model of [`argos_kin::Srbd`], with the inertia of [`MpcBody`]) linearised about the reference trajectory, ground reaction forces the
//! only controls, friction pyramids and normal-force bounds on the feet the gait schedule puts
//! in stance, solved as a stage-structured QP by [`argos_to::ocp_qp::RiccatiQp`].
//!
//! The model at stage k, state x = [r, ṙ, θ, ω] ([`SrbdState`] order), yaw ψ_k of the reference:
//!
//! ```text
//! ṙ = ṙ,  r̈ = Σ f_i / m + g,  θ̇ ≈ R_z(ψ_k)ᵀ ω,  ω̇ ≈ I_k⁻¹ Σ (p_i − r_ref,k) × f_i
//! ```
//!
//! with I_k = R_z(ψ_k) I R_z(ψ_k)ᵀ the inertia turned with the heading (I of the step's
//! stance feet, [`MpcBody::ByContact`]). The approximations are
//! Di Carlo's: small roll and pitch (the Euler-rate map reduces to the yaw rotation), ω × I ω
//! dropped, lever arms taken about the reference CoM. The continuous matrix A_c is nilpotent
//! (A_c² = 0), so the zero-order-hold discretisation is exact and cheap:
//! A = I + A_c Δt, B = (I Δt + A_c Δt²/2) B_c, c = (I Δt + A_c Δt²/2) c_c.

use argos_kin::{Inertial, Mat12, NUM_LEGS, SrbdState};
use argos_to::ocp_qp::{OcpQp, QpError, QpOptions, QpSolution, RiccatiQp};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::CtrlError;

/// Inequality rows per foot: four friction-pyramid faces, F_max, F_min.
const ROWS_PER_FOOT: usize = 6;
const NX: usize = 12;
const NU: usize = 3 * NUM_LEGS;

/// The inertia the MPC plans with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MpcBody {
    /// The composite inertia of the whole robot at the nominal stance, legs rigid (the SRBD of
    /// the thesis, 2-27).
    Composite,
    /// The trunk's inertia with each leg's mass lumped at its hip: a planted foot does not let
    /// its leg turn with the trunk.
    PlantedLegs,
    /// At each step of the horizon, the legs in swing rigid with the trunk (their PD holds
    /// them) and those in stance lumped at their hips. On Argos, whose legs are 53 % of its
    /// mass, the composite roll inertia (3.3 kg m²) is 12.7 times the planted one (0.26 kg m²,
    /// the trunk's: its hips lie on the centre line): planning standing on four feet with it,
    /// the MPC under-predicts the roll response and rocks itself over at 50 Hz; planning a trot
    /// with the planted one, it loses 5 % of the speed at 1 m/s and falls at 2 m/s
    /// (docs/mpc.md).
    ByContact,
}

/// The MPC body's inverse inertia (trunk-parallel axes) for each set of stance feet.
#[derive(Debug, Clone)]
struct BodyInertia {
    /// Indexed by the stance feet as bits (leg i: bit i).
    inverse: [Matrix3<f64>; 1 << NUM_LEGS],
}

impl BodyInertia {
    fn new(
        model: &argos_kin::RobotModel,
        q: &[f64; argos_kin::NUM_JOINTS],
        body: MpcBody,
    ) -> Result<BodyInertia, CtrlError> {
        let links = model.link_inertials_body(q);
        let rigid: [Inertial; NUM_LEGS] = std::array::from_fn(|i| {
            links[1 + 3 * i..4 + 3 * i]
                .iter()
                .fold(Inertial::zero(), |acc, l| acc.combined(l))
        });
        let planted: [Inertial; NUM_LEGS] = std::array::from_fn(|i| Inertial {
            mass: rigid[i].mass,
            com: model.legs[i].hip_position,
            inertia: Matrix3::zeros(),
        });
        let mut inverse = [Matrix3::zeros(); 1 << NUM_LEGS];
        for (mask, inv) in inverse.iter_mut().enumerate() {
            let whole = (0..NUM_LEGS).fold(model.trunk, |acc, i| {
                let stance = mask & (1 << i) != 0;
                let lumped = match body {
                    MpcBody::Composite => false,
                    MpcBody::PlantedLegs => true,
                    MpcBody::ByContact => stance,
                };
                acc.combined(if lumped { &planted[i] } else { &rigid[i] })
            });
            *inv = whole
                .inertia
                .try_inverse()
                .ok_or_else(|| CtrlError::Parameter("the MPC body's inertia is singular".into()))?;
        }
        Ok(BodyInertia { inverse })
    }

    fn inverse(&self, stance: &[bool; NUM_LEGS]) -> &Matrix3<f64> {
        let mask = (0..NUM_LEGS).fold(0, |m, i| m | (usize::from(stance[i]) << i));
        &self.inverse[mask]
    }
}

/// Parameters of the convex MPC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConvexMpcParams {
    /// The body's inertia.
    pub body: MpcBody,
    /// Horizon N \[steps\] (Cheetah-Software: 10).
    pub horizon: usize,
    /// Step of the horizon Δt \[s\] (Cheetah-Software: about 0.03).
    pub dt: f64,
    /// The QP is solved again every `update_period` \[s\]; between solves the torque loop
    /// applies the plan's forces of the current step (100 Hz).
    pub update_period: f64,
    /// The reference starts at the commanded CoM position, integrated from the commanded
    /// velocity and held within this distance of the CoM (Cheetah-Software's 5 cm) \[m\]:
    /// position feedback that removes a steady velocity error, bounded after a push.
    pub max_position_error: f64,
    /// Weights of the state error in [`SrbdState`] order: CoM position (3), velocity (3),
    /// roll/pitch/yaw (3), angular velocity (3). Cheetah-Software's (x, y 2, z 50; v_x, v_y
    /// 0.2, v_z 0.1; roll, pitch 0.25, yaw 10; ω 0, 0, 0.3) with x, y 5, v_x, v_y 0.5, roll
    /// and pitch 1 and their rates 0.05: with Cheetah-Software's, Argos bounds pitching 15°
    /// at 8.5 % below the commanded 1 m/s, with these at 4° and 4 % (docs/controllers.md).
    pub state_weights: [f64; 12],
    /// Weight α of every force component's deviation from the weight shared by the stance
    /// feet \[1/N²\]: Cheetah-Software's 4e-5 for the 9 kg Mini Cheetah times the squared mass
    /// ratio (9 / 53)², the same trade of force against state error per unit of weight
    /// (with 4e-5 itself, Argos standing on four feet drifts backwards and falls within 6 s).
    pub force_weight: f64,
    /// Friction coefficient μ of the pyramids (framework 2's 0.8 is the thesis's; the MPC
    /// plans with a margin below the ground's).
    pub mu: f64,
    /// Normal-force bounds of a stance foot \[N\]: F_min and F_max (None: three times the
    /// robot's weight, as framework 2's QP).
    pub f_min: f64,
    /// F_max \[N\].
    pub f_max: Option<f64>,
    /// Tolerance of the QP.
    pub tol: f64,
    /// Iteration limit of the QP.
    pub max_iter: usize,
}

impl Default for ConvexMpcParams {
    fn default() -> Self {
        ConvexMpcParams {
            body: MpcBody::ByContact,
            horizon: 10,
            dt: 0.03,
            update_period: 0.01,
            max_position_error: 0.05,
            state_weights: [
                5.0, 5.0, 50.0, 0.5, 0.5, 0.1, 1.0, 1.0, 10.0, 0.05, 0.05, 0.3,
            ],
            force_weight: 1.2e-6,
            mu: 0.6,
            f_min: 2.0,
            f_max: None,
            tol: 1e-6,
            max_iter: 40,
        }
    }
}

impl ConvexMpcParams {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), CtrlError> {
        let bad = |m: String| Err(CtrlError::Parameter(m));
        if self.horizon == 0 || self.horizon > 200 {
            return bad(format!(
                "MPC horizon must be 1 … 200 steps, got {}",
                self.horizon
            ));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad(format!("MPC step must be positive, got {}", self.dt));
        }
        if !(self.update_period.is_finite()
            && self.update_period > 0.0
            && self.update_period <= self.dt * self.horizon as f64)
        {
            return bad(format!(
                "MPC update period must lie in (0, horizon × dt], got {}",
                self.update_period
            ));
        }
        if self
            .state_weights
            .iter()
            .any(|w| !(w.is_finite() && *w >= 0.0))
        {
            return bad("MPC state weights must be finite and ≥ 0".into());
        }
        if !(self.force_weight.is_finite() && self.force_weight > 0.0) {
            return bad(format!(
                "MPC force weight must be positive, got {}",
                self.force_weight
            ));
        }
        if !(self.mu.is_finite() && self.mu > 0.0) {
            return bad(format!(
                "MPC friction coefficient must be positive, got {}",
                self.mu
            ));
        }
        let fmax_ok = self.f_max.is_none_or(|f| f.is_finite() && f > self.f_min);
        if !(self.f_min.is_finite() && self.f_min >= 0.0 && fmax_ok) {
            return bad("MPC normal-force bounds must satisfy 0 ≤ F_min < F_max".into());
        }
        if !(self.tol > 0.0 && self.max_iter > 0) {
            return bad("MPC QP tolerance and iteration limit must be positive".into());
        }
        Ok(())
    }
}

/// What the MPC is asked at one update: the measured state, the reference over the horizon,
/// which feet stand at each step and where their contact points are.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcInput<'a> {
    /// The state now (x_0).
    pub x0: SrbdState,
    /// Reference states x_ref,1 … x_ref,N.
    pub reference: &'a [SrbdState],
    /// Feet in stance at steps 0 … N−1.
    pub stance: &'a [[bool; NUM_LEGS]],
    /// Contact points (world) of the feet at steps 0 … N−1 \[m\].
    pub feet: &'a [[Vector3<f64>; NUM_LEGS]],
}

/// The convex MPC: the QP of one shape, its solver and the model.
pub struct ConvexMpc {
    params: ConvexMpcParams,
    /// Total mass \[kg\] and gravity \[m/s²\].
    mass: f64,
    gravity: Vector3<f64>,
    inertia: BodyInertia,
    f_max: f64,
    /// The QP's controls are forces over this scale, the robot's weight m g \[N\] (forces of
    /// order one: the interior point's slacks and multipliers start well scaled).
    f_scale: f64,
    qp: OcpQp,
    solver: RiccatiQp,
    /// True once a solve succeeded (the next one may start warm).
    warm: bool,
}

impl ConvexMpc {
    /// The MPC for `model` about its joint angles `q_nominal`, with `params`.
    pub fn new(
        model: &argos_kin::RobotModel,
        q_nominal: &[f64; argos_kin::NUM_JOINTS],
        params: ConvexMpcParams,
    ) -> Result<ConvexMpc, CtrlError> {
        params.validate()?;
        let inertia = BodyInertia::new(model, q_nominal, params.body)?;
        let (mass, gravity) = (model.total_mass(), argos_kin::gravity_world());
        let n = params.horizon;
        let mut dims = vec![(NX, NU, ROWS_PER_FOOT * NUM_LEGS); n];
        dims.push((NX, 0, 0));
        let mut qp = OcpQp::zeros(&dims).map_err(qp_error)?;
        let f_scale = mass * gravity.norm();
        let f_max = params.f_max.unwrap_or(3.0 * f_scale);
        // The parts that do not change from tick to tick: the weights.
        for k in 0..=n {
            let st = &mut qp.stages[k];
            for i in 0..NX {
                st.q_xx[(i, i)] = params.state_weights[i];
            }
            if k < n {
                for i in 0..NU {
                    st.r_uu[(i, i)] = params.force_weight * f_scale * f_scale;
                }
            }
        }
        let options = QpOptions {
            tol: params.tol,
            max_iter: params.max_iter,
            ..QpOptions::default()
        };
        let solver = RiccatiQp::new(&qp, options).map_err(qp_error)?;
        Ok(ConvexMpc {
            params,
            mass,
            gravity,
            inertia,
            f_max,
            f_scale,
            qp,
            solver,
            warm: false,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ConvexMpcParams {
        &self.params
    }

    /// The QP of the last [`ConvexMpc::solve`] (for replaying it in another solver).
    pub fn qp(&self) -> &OcpQp {
        &self.qp
    }

    /// Builds the QP of `input` and solves it (warm from the shifted previous solution once
    /// one exists).
    pub fn solve(&mut self, input: &MpcInput) -> Result<QpSolution, CtrlError> {
        let n = self.params.horizon;
        if input.reference.len() != n || input.stance.len() != n || input.feet.len() != n {
            return Err(CtrlError::Parameter(format!(
                "MPC input must cover the horizon of {n} steps"
            )));
        }
        self.build(input);
        if self.warm {
            self.solver.shift();
        } else {
            self.solver.forget_multipliers();
        }
        self.start_forces(input);
        let sol = self.solver.solve_warm(&self.qp, 1e-2).map_err(qp_error)?;
        self.warm = sol.status == argos_to::ocp_qp::QpStatus::Solved;
        Ok(sol)
    }

    /// Forgets the previous solution (the next solve starts cold).
    pub fn forget(&mut self) {
        self.warm = false;
    }

    /// The planned force on each foot at step `k` of the last solve \[N\].
    pub fn forces(&self, k: usize) -> [Vector3<f64>; NUM_LEGS] {
        let u = self.solver.u(k);
        std::array::from_fn(|i| Vector3::new(u[3 * i], u[3 * i + 1], u[3 * i + 2]) * self.f_scale)
    }

    /// The starting forces: the previous plan's (shifted) where they lie inside the friction
    /// pyramid and the force bounds of the step, else the weight shared by the stance feet;
    /// zero in the air.
    fn start_forces(&mut self, input: &MpcInput) {
        let (mu, lo, hi) = (
            self.params.mu,
            self.params.f_min / self.f_scale,
            self.f_max / self.f_scale,
        );
        for k in 0..self.params.horizon {
            let n_stance = input.stance[k].iter().filter(|s| **s).count().max(1) as f64;
            let u = self.solver.u_mut(k);
            for i in 0..NUM_LEGS {
                let f = Vector3::new(u[3 * i], u[3 * i + 1], u[3 * i + 2]);
                let inside = f.z > lo && f.z < hi && f.x.abs() < mu * f.z && f.y.abs() < mu * f.z;
                let start = if !input.stance[k][i] {
                    Vector3::zeros()
                } else if inside {
                    f
                } else {
                    Vector3::new(0.0, 0.0, 1.0 / n_stance)
                };
                u.fixed_rows_mut::<3>(3 * i).copy_from(&start);
            }
        }
    }

    /// The predicted state at step `k` (0 … N) of the last solve.
    pub fn predicted(&self, k: usize) -> SrbdState {
        SrbdState::from_iterator(self.solver.x(k).iter().copied())
    }

    /// Fills the QP's data for `input`.
    fn build(&mut self, input: &MpcInput) {
        let (n, dt) = (self.params.horizon, self.params.dt);
        let (mu, f_min, f_max) = (self.params.mu, self.params.f_min, self.f_max);
        self.qp.x0.copy_from_slice(input.x0.as_slice());
        for k in 0..n {
            // The lever arms about the CoM predicted at the step: the CoM now moved on at the
            // reference velocity (the reference's position may lie up to
            // `max_position_error` away, which as a lever arm would be a torque bias of
            // m g times that); the heading of the step's reference.
            let r_ref = if k == 0 {
                input.x0.fixed_rows::<3>(0).into_owned()
            } else {
                input.x0.fixed_rows::<3>(0)
                    + input.reference[k - 1].fixed_rows::<3>(3) * (k as f64 * dt)
            };
            let yaw = if k == 0 {
                input.x0[8]
            } else {
                input.reference[k - 1][8]
            };
            let rz = *Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix();
            let i_inv = rz * self.inertia.inverse(&input.stance[k]) * rz.transpose();
            let (mass, gravity) = (self.mass, self.gravity);
            let st = &mut self.qp.stages[k];
            discretise(
                &mut st.a,
                &mut st.b,
                &mut st.c,
                &rz,
                &i_inv,
                mass,
                &gravity,
                dt,
                |i| input.stance[k][i].then(|| input.feet[k][i] - r_ref),
            );
            st.b.scale_mut(self.f_scale);
            // The force cost is on the deviation from the weight shared by the stance feet:
            // a cost on the forces themselves makes every plan sink (less force now, the
            // height error paid later), so a standing robot sags unless α is tiny.
            let n_stance = input.stance[k].iter().filter(|s| **s).count();
            let r_uz =
                -self.params.force_weight * self.f_scale * self.f_scale / n_stance.max(1) as f64;
            st.r.fill(0.0);
            for i in 0..NUM_LEGS {
                if input.stance[k][i] {
                    st.r[3 * i + 2] = r_uz;
                }
            }
            // Friction pyramids and normal-force bounds; a swing foot's rows are 0 ≤ 1 (its
            // force does not enter the dynamics, so its weight alone sets it to zero).
            st.du.fill(0.0);
            st.d.fill(1.0);
            for i in 0..NUM_LEGS {
                if !input.stance[k][i] {
                    continue;
                }
                let (row, col) = (ROWS_PER_FOOT * i, 3 * i);
                for (j, (ax, sign)) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
                    .into_iter()
                    .enumerate()
                {
                    st.du[(row + j, col + ax)] = sign;
                    st.du[(row + j, col + 2)] = -mu;
                    st.d[row + j] = 0.0;
                }
                st.du[(row + 4, col + 2)] = 1.0;
                st.d[row + 4] = f_max / self.f_scale;
                st.du[(row + 5, col + 2)] = -1.0;
                st.d[row + 5] = -f_min / self.f_scale;
            }
        }
        // Tracking cost q = −Q x_ref at steps 1 … N.
        for k in 1..=n {
            let st = &mut self.qp.stages[k];
            for i in 0..NX {
                st.q[i] = -self.params.state_weights[i] * input.reference[k - 1][i];
            }
        }
    }
}

/// The exact zero-order-hold discretisation of the linearised body at one step into `a`, `b`,
/// `c`; `lever(i)` is foot i's lever arm about the CoM, None for a foot in the air. Fixed-size
/// blocks: no allocation.
#[allow(clippy::too_many_arguments)]
fn discretise(
    a: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
    c: &mut DVector<f64>,
    rz: &Matrix3<f64>,
    i_inv: &Matrix3<f64>,
    mass: f64,
    gravity: &Vector3<f64>,
    dt: f64,
    lever: impl Fn(usize) -> Option<Vector3<f64>>,
) {
    // A_c: ṙ ← ṙ (rows 0–2, cols 3–5), θ̇ ← R_zᵀ ω (rows 6–8, cols 9–11).
    let mut ac = Mat12::zeros();
    ac.fixed_view_mut::<3, 3>(0, 3).fill_with_identity();
    ac.fixed_view_mut::<3, 3>(6, 9).copy_from(&rz.transpose());
    // B_c: r̈ ← f / m (rows 3–5), ω̇ ← I⁻¹ [l]× f (rows 9–11).
    let mut bc = Mat12::zeros();
    for i in 0..NUM_LEGS {
        if let Some(l) = lever(i) {
            bc.fixed_view_mut::<3, 3>(3, 3 * i)
                .copy_from(&(Matrix3::identity() / mass));
            bc.fixed_view_mut::<3, 3>(9, 3 * i)
                .copy_from(&(i_inv * l.cross_matrix()));
        }
    }
    let mut cc = SrbdState::zeros();
    cc.fixed_rows_mut::<3>(3).copy_from(gravity);
    // A = I + A_c Δt; M = I Δt + A_c Δt² / 2; B = M B_c; c = M c_c.
    let m = Mat12::identity() * dt + ac * (0.5 * dt * dt);
    a.copy_from(&(Mat12::identity() + ac * dt));
    b.copy_from(&(m * bc));
    c.copy_from(&(m * cc));
}

fn qp_error(e: QpError) -> CtrlError {
    CtrlError::Parameter(format!("MPC QP: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use argos_kin::{FootStack, RobotModel, Srbd};

    fn feet_and_forces() -> ([Vector3<f64>; NUM_LEGS], [Vector3<f64>; NUM_LEGS]) {
        let feet = [
            Vector3::new(0.45, 0.3, -0.85),
            Vector3::new(0.5, -0.28, -0.9),
            Vector3::new(-0.42, 0.31, -0.88),
            Vector3::new(-0.47, -0.29, -0.86),
        ];
        let forces = [
            Vector3::new(12.0, -5.0, 140.0),
            Vector3::new(-8.0, 3.0, 120.0),
            Vector3::new(4.0, 9.0, 150.0),
            Vector3::new(-3.0, -6.0, 110.0),
        ];
        (feet, forces)
    }

    #[test]
    fn the_linear_model_is_the_srbd_where_di_carlo_s_approximations_are_exact() {
        // Pitch 0 (the Euler-rate map is R_zᵀ exactly), ω = 0 (no ω × Iω), lever arms about
        // the CoM now: the continuous model's derivative is argos_kin::Srbd's.
        let model = RobotModel::argos().unwrap();
        let q = model.walking_stance;
        let srbd = Srbd::from_robot(&model, &q).unwrap();
        let body = BodyInertia::new(&model, &q, MpcBody::Composite).unwrap();
        let yaw = 0.7;
        let rz = *Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix();
        let i_inv = rz * body.inverse(&[true; NUM_LEGS]) * rz.transpose();
        let srbd_turned = Srbd::new(srbd.mass, rz * srbd.inertia * rz.transpose()).unwrap();
        let (feet, forces) = feet_and_forces();
        let mut x = SrbdState::zeros();
        x.fixed_rows_mut::<3>(0)
            .copy_from(&Vector3::new(0.1, -0.2, 0.9));
        x.fixed_rows_mut::<3>(3)
            .copy_from(&Vector3::new(0.8, 0.1, -0.05));
        x[6] = 0.2;
        x[8] = yaw;
        let r = x.fixed_rows::<3>(0).into_owned();
        let (mut a, mut b, mut c) = (
            DMatrix::zeros(NX, NX),
            DMatrix::zeros(NX, NU),
            DVector::zeros(NX),
        );
        // A step so small that (A − I)/dt, B/dt, c/dt are the continuous matrices to 1e-9.
        let dt = 1e-9;
        discretise(
            &mut a,
            &mut b,
            &mut c,
            &rz,
            &i_inv,
            srbd.mass,
            &srbd.gravity,
            dt,
            |i| Some(feet[i] + r - r),
        );
        let u = FootStack::from_fn(|k, _| forces[k / 3][k % 3]);
        let xv = DVector::from_column_slice(x.as_slice());
        let uv = DVector::from_column_slice(u.as_slice());
        let linear = ((&a - DMatrix::identity(NX, NX)) * &xv + &b * &uv + &c) / dt;
        let p = FootStack::from_fn(|k, _| (feet[k / 3] + r)[k % 3]);
        let exact = srbd_turned.rhs(&x, &p, &u).unwrap();
        for k in 0..NX {
            assert!(
                (linear[k] - exact[k]).abs() < 1e-5 * (1.0 + exact[k].abs()),
                "row {k}: {} vs {}",
                linear[k],
                exact[k]
            );
        }
    }

    #[test]
    fn the_zero_order_hold_is_exact() {
        // The discrete step against the continuous linear model integrated by RK4 in 1000
        // substeps with the forces held: A_c is nilpotent, so they agree to round-off.
        let model = RobotModel::argos().unwrap();
        let body = BodyInertia::new(&model, &model.walking_stance, MpcBody::ByContact).unwrap();
        let (feet, forces) = feet_and_forces();
        let stance = [true, false, false, true];
        let rz = *Rotation3::from_axis_angle(&Vector3::z_axis(), -0.4).matrix();
        let i_inv = rz * body.inverse(&stance) * rz.transpose();
        let (mass, g) = (model.total_mass(), argos_kin::gravity_world());
        let lever = |i: usize| stance[i].then(|| feet[i]);
        let dt = 0.03;
        let (mut a, mut b, mut c) = (
            DMatrix::zeros(NX, NX),
            DMatrix::zeros(NX, NU),
            DVector::zeros(NX),
        );
        discretise(&mut a, &mut b, &mut c, &rz, &i_inv, mass, &g, dt, lever);
        let (mut ac, mut bc, mut cc) = (
            DMatrix::zeros(NX, NX),
            DMatrix::zeros(NX, NU),
            DVector::zeros(NX),
        );
        discretise(
            &mut ac, &mut bc, &mut cc, &rz, &i_inv, mass, &g, 1e-9, lever,
        );
        let (ac, bc, cc) = (
            (ac - DMatrix::identity(NX, NX)) / 1e-9,
            bc / 1e-9,
            cc / 1e-9,
        );
        let u = DVector::from_fn(NU, |k, _| forces[k / 3][k % 3]);
        let x0 = DVector::from_fn(NX, |k, _| 0.1 * (k as f64 + 1.0).sin());
        let f = |x: &DVector<f64>| &ac * x + &bc * &u + &cc;
        let (mut x, h) = (x0.clone(), dt / 1000.0);
        for _ in 0..1000 {
            let k1 = f(&x);
            let k2 = f(&(&x + &k1 * (h / 2.0)));
            let k3 = f(&(&x + &k2 * (h / 2.0)));
            let k4 = f(&(&x + &k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        let step = &a * &x0 + &b * &u + &c;
        assert!((step - x).amax() < 1e-6);
    }

    #[test]
    fn the_inertia_by_contact_lies_between_planted_and_composite() {
        let model = RobotModel::argos().unwrap();
        let q = model.walking_stance;
        let inertia = |body, stance: [bool; 4]| {
            BodyInertia::new(&model, &q, body)
                .unwrap()
                .inverse(&stance)
                .try_inverse()
                .unwrap()
        };
        let composite = inertia(MpcBody::Composite, [true; 4]);
        let reference = model.composite_inertial(&q).inertia;
        assert!((composite - reference).norm() < 1e-9);
        let planted = inertia(MpcBody::PlantedLegs, [false; 4]);
        assert!((inertia(MpcBody::ByContact, [true; 4]) - planted).norm() < 1e-9);
        assert!((inertia(MpcBody::ByContact, [false; 4]) - composite).norm() < 1e-9);
        let trot = inertia(MpcBody::ByContact, [true, false, false, true]);
        for k in 0..3 {
            assert!(planted[(k, k)] < trot[(k, k)] && trot[(k, k)] < composite[(k, k)]);
        }
        // Argos's legs: the composite roll inertia is more than twice the planted one.
        assert!(composite[(0, 0)] > 2.0 * planted[(0, 0)]);
    }

    #[test]
    fn bad_parameters_and_inputs_are_typed_errors() {
        let model = RobotModel::argos().unwrap();
        let q = model.walking_stance;
        for bad in [
            ConvexMpcParams {
                horizon: 0,
                ..Default::default()
            },
            ConvexMpcParams {
                dt: f64::NAN,
                ..Default::default()
            },
            ConvexMpcParams {
                update_period: 1.0,
                ..Default::default()
            },
            ConvexMpcParams {
                force_weight: 0.0,
                ..Default::default()
            },
            ConvexMpcParams {
                mu: -0.1,
                ..Default::default()
            },
            ConvexMpcParams {
                f_max: Some(1.0),
                ..Default::default()
            },
        ] {
            assert!(ConvexMpc::new(&model, &q, bad).is_err());
        }
        let mut mpc = ConvexMpc::new(&model, &q, ConvexMpcParams::default()).unwrap();
        let short = vec![SrbdState::zeros(); 3];
        let input = MpcInput {
            x0: SrbdState::zeros(),
            reference: &short,
            stance: &[[true; 4]; 3],
            feet: &[[Vector3::zeros(); 4]; 3],
        };
        assert!(mpc.solve(&input).is_err());
        let n = mpc.params().horizon;
        let reference = vec![SrbdState::zeros(); n];
        let mut x0 = SrbdState::zeros();
        x0[3] = f64::NAN;
        let input = MpcInput {
            x0,
            reference: &reference,
            stance: &vec![[true; 4]; n],
            feet: &vec![[Vector3::zeros(); 4]; n],
        };
        assert!(
            matches!(mpc.solve(&input), Err(CtrlError::Parameter(m)) if m.contains("not finite"))
        );
    }
}
