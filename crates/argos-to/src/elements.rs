//! NLPs assembled from small *elements*: an objective term or a block of constraint rows that
//! each depend on a few variables (one node or one segment of a transcription). Each element is
//! written once, generically over the number type; [`ElementNlp`] gives the sparse NLP with
//! exact derivatives by forward-mode AD per element, the structures computed once. An element
//! of up to [`MAX_ONE_PASS`] variables is evaluated once with statically sized vector duals
//! (`DualSVec64<N>`: value and full gradient, i.e. all its Jacobian rows; `Dual2SVec64<N>`:
//! value, gradient and Hessian of every row, weighted by the multipliers). Larger elements take
//! one dual pass per variable and one hyper-dual pass per variable pair.
//!
//! Fewer passes where the structure allows: a linear element's Jacobian is computed once; an
//! element whose rows have constant Hessians gets them once and its Jacobian as the affine
//! function ∇g(x₀) + ∇²g (x − x₀); an element may supply analytic derivatives
//! ([`Elements::constraint_jacobian`], [`Elements::constraint_hessian`]), checked against AD by
//! [`ElementNlp::analytic_derivative_mismatch`].

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use num_dual::{Dual64, HyperDual64};

use crate::ad::{First, Scalar, Second};

use crate::nlp::{EvalError, Nlp};

/// A multiplicative hash for the (row, column) index pairs of the structure maps: SipHash,
/// the default, took a third of building the trot's NLP, and these keys come from the
/// problem, not from an adversary.
#[derive(Default)]
struct PairHasher(u64);

impl Hasher for PairHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

type PairMap = HashMap<(usize, usize), usize, BuildHasherDefault<PairHasher>>;

/// A problem made of elements.
pub trait Elements {
    /// Number of variables.
    fn num_variables(&self) -> usize;
    /// Variable bounds and the starting point.
    fn variables(&self, x_l: &mut [f64], x_u: &mut [f64], x0: &mut [f64]);
    /// Number of objective elements.
    fn num_objective_elements(&self) -> usize;
    /// The global variables objective element `e` depends on.
    fn objective_vars(&self, e: usize) -> Vec<usize>;
    /// The value of objective element `e` at its variables `v`.
    fn objective_element<D: Scalar>(&self, e: usize, v: &[D]) -> D;
    /// Number of constraint elements.
    fn num_constraint_elements(&self) -> usize;
    /// The global variables constraint element `e` depends on.
    fn constraint_vars(&self, e: usize) -> Vec<usize>;
    /// Its rows (global row indices, in the order of its values). Several elements may add to
    /// the same rows (a constraint row is the sum of its elements' values): splitting a row
    /// block into terms that each depend on fewer variables makes its Hessian cheaper. An
    /// element lists each variable once.
    fn constraint_rows(&self, e: usize) -> Vec<usize>;
    /// Whether element `e` is linear in its variables: it then adds nothing to the Hessian of
    /// the Lagrangian (neither values nor structure, which keeps the KKT matrix sparser).
    fn constraint_is_linear(&self, e: usize) -> bool {
        let _ = e;
        false
    }
    /// Whether element `e` is at most quadratic in its variables, so that the Hessian of each
    /// of its rows is a constant: [`ElementNlp`] then computes those Hessians once and
    /// assembles the Hessian of the Lagrangian from them with the multipliers, without an AD
    /// pass, and the Jacobian as the affine function ∇g_r(x₀) + ∇²g_r (x − x₀). A wrong `true`
    /// gives a wrong Hessian and Jacobian: [`ElementNlp::constant_hessian_mismatch`] checks the
    /// claim at a point.
    fn constraint_hessian_is_constant(&self, e: usize) -> bool {
        let _ = e;
        false
    }
    /// Whether objective element `e` is at most quadratic in its variables (its Hessian is
    /// computed once), as [`Elements::constraint_hessian_is_constant`].
    fn objective_hessian_is_constant(&self, e: usize) -> bool {
        let _ = e;
        false
    }
    /// Rows per block of element `e`'s Hessian: Some(b) adds Σ_r λ_r ∇²g_{e,r} into the
    /// Hessian of the Lagrangian one block of b consecutive rows at a time, as b-row elements
    /// would (the same additions in the same order), None all rows at once.
    fn constraint_row_block(&self, e: usize) -> Option<usize> {
        let _ = e;
        None
    }
    /// Analytic first derivatives of nonlinear element `e` at its variables `v`, in place of an
    /// AD pass: the Jacobian of its rows into `jac` (row-major, rows × variables, every entry
    /// written, structural zeros included). `false` (the default) leaves them to AD.
    /// [`ElementNlp::analytic_derivative_mismatch`] checks them against AD at a point.
    fn constraint_jacobian(&self, e: usize, v: &[f64], jac: &mut [f64]) -> bool {
        let _ = (e, v, jac);
        false
    }
    /// Analytic second derivatives of element `e` (nonlinear, without a constant Hessian or a
    /// [`Elements::constraint_row_block`]): the Hessian of Σ_r w_r g_{e,r} (`w`: one weight per
    /// row of the element, in order) at its variables `v`, its lower triangle (the pairs
    /// (a, c) with c ≤ a, a-major) into `hess`, every entry written. `false` (the default)
    /// leaves it to AD.
    fn constraint_hessian(&self, e: usize, v: &[f64], w: &[f64], hess: &mut [f64]) -> bool {
        let _ = (e, v, w, hess);
        false
    }
    /// Its row bounds.
    fn constraint_bounds(&self, e: usize, lo: &mut [f64], hi: &mut [f64]);
    /// Its values at its variables `v`.
    fn constraint_element<D: Scalar>(&self, e: usize, v: &[D], out: &mut [D]);
    /// Total number of constraint rows.
    fn num_constraints(&self) -> usize;
}

struct Block {
    vars: Vec<usize>,
    /// For constraint blocks: global Jacobian entry of (local row, local var), row-major.
    jac: Vec<usize>,
    /// Global Hessian entry of every local lower-triangle pair (a ≥ b), in order.
    hess: Vec<usize>,
    rows: Vec<usize>,
    /// For an element with a constant Hessian: its nonzero entries (local row, global Hessian
    /// entry, value); the objective's have local row 0.
    constant: Option<Vec<(u32, u32, f64)>>,
    /// For a linear constraint element: its Jacobian values (as `jac`), which do not depend
    /// on x (AD of a linear function computes the same coefficients at every point).
    jac_const: Option<Vec<f64>>,
    /// For a constraint element with a constant Hessian: its Jacobian as an affine function.
    jac_affine: Option<Affine>,
}

/// The Jacobian of an element whose rows have constant Hessians: row r's gradient at x is
/// ∇g_r(x₀) + ∇²g_r (x − x₀), exactly (to rounding) for an at most quadratic g_r.
struct Affine {
    /// The element's local variables at x₀.
    x0: Vec<f64>,
    /// Its Jacobian at x₀ (row-major, as `Block::jac`).
    j0: Vec<f64>,
    /// (Jacobian entry r · n + a, local variable c, ∂²g_r/∂x_a∂x_c), both orders of each
    /// off-diagonal pair.
    terms: Vec<(u32, u32, f64)>,
}

/// An [`Elements`] problem as a sparse [`Nlp`].
pub struct ElementNlp<E> {
    /// The problem.
    pub elements: E,
    obj: Vec<Block>,
    con: Vec<Block>,
    jac_structure: Vec<(usize, usize)>,
    hess_structure: Vec<(usize, usize)>,
    start: Option<Vec<f64>>,
    /// The constraint elements whose Jacobian [`Nlp::jacobian_values_varying`] evaluates: the
    /// nonlinear ones and the linear ones sharing an entry with them.
    varying: Vec<usize>,
    /// The Jacobian entries of those elements (no other element adds to them).
    varying_entries: Vec<usize>,
}

fn hessian_index(
    vars: &[usize],
    map: &mut PairMap,
    structure: &mut Vec<(usize, usize)>,
) -> Vec<usize> {
    let mut out = Vec::new();
    for a in 0..vars.len() {
        for b in 0..=a {
            let key = (vars[a].max(vars[b]), vars[a].min(vars[b]));
            let next = structure.len();
            let k = *map.entry(key).or_insert_with(|| {
                structure.push(key);
                next
            });
            out.push(k);
        }
    }
    out
}

impl<E: Elements> ElementNlp<E> {
    /// Adds constraint element `e`'s Jacobian at `x` into `values`: a linear element's from its
    /// cache, one with a constant Hessian as an affine function of x, a nonlinear one's from
    /// [`Elements::constraint_jacobian`] where the element has it, by AD otherwise. `scratch`:
    /// the local variables and Jacobian.
    fn add_jacobian(
        &self,
        e: usize,
        x: &[f64],
        values: &mut [f64],
        scratch: &mut (Vec<f64>, Vec<f64>),
    ) {
        let b = &self.con[e];
        if let Some(c) = &b.jac_const {
            for (&k, &j) in b.jac.iter().zip(c) {
                values[k] += j;
            }
            return;
        }
        let (v, jac) = scratch;
        v.clear();
        v.extend(b.vars.iter().map(|&i| x[i]));
        jac.clear();
        if let Some(af) = &b.jac_affine {
            jac.extend_from_slice(&af.j0);
            for (vi, x0) in v.iter_mut().zip(&af.x0) {
                *vi -= x0;
            }
            for &(k, c, h) in &af.terms {
                jac[k as usize] += h * v[c as usize];
            }
            for (&k, &j) in b.jac.iter().zip(jac.iter()) {
                values[k] += j;
            }
            return;
        }
        jac.resize(b.jac.len(), 0.0);
        if self.elements.constraint_jacobian(e, v, jac) {
            for (&k, &j) in b.jac.iter().zip(jac.iter()) {
                values[k] += j;
            }
            return;
        }
        let p = Jac {
            el: &self.elements,
            e,
            b,
            x,
            values,
        };
        dispatch(b.vars.len(), p);
    }

    /// The Hessian of the Lagrangian into `values` (constant Hessians from their cache).
    fn hessian_into(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        values.fill(0.0);
        let widest = self.obj.iter().chain(&self.con).map(|b| b.hess.len()).max();
        let mut scratch = vec![0.0; widest.unwrap_or(0)];
        let (mut v, mut w) = (Vec::new(), Vec::new());
        // One block: σ f_e (`Ok(σ)`) or Σ_r λ_r g_{e,r} (`Err(λ)`).
        let mut block = |e: usize, b: &Block, weights: Result<f64, &[f64]>, values: &mut [f64]| {
            let Some(c) = &b.constant else {
                if let Err(lambda) = weights
                    && self.elements.constraint_row_block(e).is_none()
                {
                    v.clear();
                    v.extend(b.vars.iter().map(|&i| x[i]));
                    w.clear();
                    w.extend(b.rows.iter().map(|&r| lambda[r]));
                    let local = &mut scratch[..b.hess.len()];
                    if self.elements.constraint_hessian(e, &v, &w, local) {
                        for (&k, &h) in b.hess.iter().zip(local.iter()) {
                            values[k] += h;
                        }
                        return;
                    }
                }
                let block = match weights {
                    Ok(_) => 1,
                    Err(_) => self
                        .elements
                        .constraint_row_block(e)
                        .unwrap_or(b.rows.len()),
                };
                let p = Hess {
                    el: &self.elements,
                    e,
                    b,
                    x,
                    weights,
                    values,
                    block: block.max(1),
                };
                dispatch(b.vars.len(), p);
                return;
            };
            // Summed per element first, in the order of an AD pass (the same rounding).
            let local = &mut scratch[..b.hess.len()];
            local.fill(0.0);
            for &(r, k, h) in c {
                let w = match weights {
                    Ok(sigma) => sigma,
                    Err(lambda) => lambda[b.rows[r as usize]],
                };
                if w != 0.0 {
                    local[k as usize] += h * w;
                }
            }
            for (k, &h) in local.iter().enumerate() {
                values[b.hess[k]] += h;
            }
        };
        if obj_factor != 0.0 {
            for (e, b) in self.obj.iter().enumerate() {
                block(e, b, Ok(obj_factor), values);
            }
        }
        for (e, b) in self.con.iter().enumerate() {
            if !b.hess.is_empty() && b.rows.iter().any(|&r| lambda[r] != 0.0) {
                block(e, b, Err(lambda), values);
            }
        }
    }

    /// The largest difference, over the elements that claim a constant Hessian
    /// ([`Elements::constraint_hessian_is_constant`], [`Elements::objective_hessian_is_constant`]),
    /// between the Hessians of their rows evaluated by AD at `x` and the ones computed at the
    /// starting point and used by [`Nlp::hessian_values`]: zero (to rounding) when the claims
    /// hold.
    pub fn constant_hessian_mismatch(&self, x: &[f64]) -> f64 {
        let mut worst = 0.0f64;
        let blocks = self.obj.iter().map(|b| (b, true)).enumerate();
        let blocks = blocks.chain(self.con.iter().map(|b| (b, false)).enumerate());
        for (e, (b, objective)) in blocks {
            let Some(c) = &b.constant else { continue };
            let rows = if objective { 1 } else { b.rows.len() };
            let at_x = local_constants(&self.elements, e, &b.vars, rows, x, objective);
            let ntri = b.hess.len();
            let mut diff = vec![0.0; rows * ntri];
            for &(r, k, h) in c {
                diff[r as usize * ntri + k as usize] -= h;
            }
            for &(r, k, h) in &at_x {
                diff[r as usize * ntri + k as usize] += h;
            }
            worst = diff.iter().fold(worst, |m, d| m.max(d.abs()));
        }
        worst
    }

    /// The largest difference, relative to max(1, |AD value|), between the analytic derivatives
    /// of the elements that provide them ([`Elements::constraint_jacobian`],
    /// [`Elements::constraint_hessian`] with the multipliers `lambda`) and AD's, at `x`; and the
    /// number of elements checked. Zero (to rounding) when they agree.
    pub fn analytic_derivative_mismatch(&self, x: &[f64], lambda: &[f64]) -> (f64, usize) {
        let (mut worst, mut checked) = (0.0f64, 0);
        let mut cmp = |a: &[f64], ad: &[f64]| {
            for (p, q) in a.iter().zip(ad) {
                worst = worst.max((p - q).abs() / q.abs().max(1.0));
            }
        };
        for (e, b) in self.con.iter().enumerate() {
            if b.jac_const.is_some() {
                continue;
            }
            let v: Vec<f64> = b.vars.iter().map(|&i| x[i]).collect();
            let mut jac = vec![0.0; b.jac.len()];
            let has_jac = self.elements.constraint_jacobian(e, &v, &mut jac);
            let w: Vec<f64> = b.rows.iter().map(|&r| lambda[r]).collect();
            let mut hess = vec![0.0; b.hess.len()];
            let has_hess = b.constant.is_none()
                && !b.hess.is_empty()
                && self.elements.constraint_row_block(e).is_none()
                && self.elements.constraint_hessian(e, &v, &w, &mut hess);
            if !has_jac && !has_hess {
                continue;
            }
            checked += 1;
            // AD on the element alone: local entries, local rows.
            let nv = b.vars.len();
            let local = Block {
                vars: b.vars.clone(),
                jac: (0..b.rows.len() * nv).collect(),
                hess: (0..b.hess.len()).collect(),
                rows: (0..b.rows.len()).collect(),
                constant: None,
                jac_const: None,
                jac_affine: None,
            };
            if has_jac {
                let mut ad = vec![0.0; jac.len()];
                let p = Jac {
                    el: &self.elements,
                    e,
                    b: &local,
                    x,
                    values: &mut ad,
                };
                dispatch(nv, p);
                cmp(&jac, &ad);
            }
            if has_hess {
                let mut ad = vec![0.0; hess.len()];
                let p = Hess {
                    el: &self.elements,
                    e,
                    b: &local,
                    x,
                    weights: Err(&w),
                    values: &mut ad,
                    block: b.rows.len().max(1),
                };
                dispatch(nv, p);
                cmp(&hess, &ad);
            }
        }
        (worst, checked)
    }

    /// Starts the solver at `x` instead of the problem's own guess (e.g. an interpolated
    /// coarser solution, or a piecewise-linear guess); `x` must have one entry per variable.
    pub fn with_initial_point(mut self, x: Vec<f64>) -> Result<Self, crate::nlp::ProblemError> {
        if x.len() != self.elements.num_variables() {
            return Err(crate::nlp::ProblemError::Start(format!(
                "{} values for {} variables",
                x.len(),
                self.elements.num_variables()
            )));
        }
        self.start = Some(x);
        Ok(self)
    }

    /// Computes the structures once.
    pub fn new(elements: E) -> Self {
        let mut hmap = PairMap::default();
        let mut hess_structure = Vec::new();
        // Constant Hessians are computed at the starting point (their structure stays that
        // of a full element: pruning it changed the KKT ordering's rounding and saved 1 %).
        let nv = elements.num_variables();
        let (mut x_l, mut x_u, mut x0) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
        elements.variables(&mut x_l, &mut x_u, &mut x0);
        let mut obj = Vec::new();
        for e in 0..elements.num_objective_elements() {
            let vars = elements.objective_vars(e);
            let (hess, constant) = if elements.objective_hessian_is_constant(e) {
                let c = local_constants(&elements, e, &vars, 1, &x0, true);
                (
                    hessian_index(&vars, &mut hmap, &mut hess_structure),
                    Some(c),
                )
            } else {
                (hessian_index(&vars, &mut hmap, &mut hess_structure), None)
            };
            obj.push(Block {
                vars,
                jac: Vec::new(),
                hess,
                rows: Vec::new(),
                constant,
                jac_const: None,
                jac_affine: None,
            });
        }
        let mut jac_structure = Vec::new();
        let mut jmap = PairMap::default();
        let mut con = Vec::new();
        for e in 0..elements.num_constraint_elements() {
            let vars = elements.constraint_vars(e);
            let rows = elements.constraint_rows(e);
            let mut jac = Vec::new();
            for &r in &rows {
                for &v in &vars {
                    let key = (r, v);
                    let next = jac_structure.len();
                    let k = *jmap.entry(key).or_insert_with(|| {
                        jac_structure.push(key);
                        next
                    });
                    jac.push(k);
                }
            }
            let (hess, constant) = if elements.constraint_is_linear(e) {
                (Vec::new(), None)
            } else if elements.constraint_hessian_is_constant(e) {
                let c = local_constants(&elements, e, &vars, rows.len(), &x0, false);
                (
                    hessian_index(&vars, &mut hmap, &mut hess_structure),
                    Some(c),
                )
            } else {
                (hessian_index(&vars, &mut hmap, &mut hess_structure), None)
            };
            let mut block = Block {
                vars,
                jac,
                hess,
                rows,
                constant,
                jac_const: None,
                jac_affine: None,
            };
            if elements.constraint_is_linear(e) {
                block.jac_const = Some(local_jacobian(&elements, e, &block, &x0));
            } else if let Some(c) = &block.constant {
                let nv = block.vars.len();
                let pairs: Vec<(u32, u32)> = (0..nv as u32)
                    .flat_map(|a| (0..=a).map(move |c| (a, c)))
                    .collect();
                let mut terms = Vec::new();
                for &(r, k, h) in c {
                    let (a, c) = pairs[k as usize];
                    terms.push((r * nv as u32 + a, c, h));
                    if a != c {
                        terms.push((r * nv as u32 + c, a, h));
                    }
                }
                block.jac_affine = Some(Affine {
                    x0: block.vars.iter().map(|&i| x0[i]).collect(),
                    j0: local_jacobian(&elements, e, &block, &x0),
                    terms,
                });
            }
            con.push(block);
        }
        // Elements with a constant Jacobian block: linear, and no entry shared with an element
        // that is not (to the fixed point), so a constant entry is the same sum as in a full
        // evaluation.
        let mut varies: Vec<bool> = (0..con.len())
            .map(|e| !elements.constraint_is_linear(e))
            .collect();
        let mut entry_varies = vec![false; jac_structure.len()];
        loop {
            for (e, b) in con.iter().enumerate() {
                if varies[e] {
                    b.jac.iter().for_each(|&k| entry_varies[k] = true);
                }
            }
            let mut changed = false;
            for (e, b) in con.iter().enumerate() {
                if !varies[e] && b.jac.iter().any(|&k| entry_varies[k]) {
                    varies[e] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        ElementNlp {
            elements,
            obj,
            con,
            jac_structure,
            hess_structure,
            start: None,
            varying: (0..varies.len()).filter(|&e| varies[e]).collect(),
            varying_entries: (0..entry_varies.len())
                .filter(|&k| entry_varies[k])
                .collect(),
        }
    }
}

/// The Jacobian values of constraint element `e` (block `b`, row-major rows × variables) at
/// `x`, by AD.
fn local_jacobian<E: Elements>(el: &E, e: usize, b: &Block, x: &[f64]) -> Vec<f64> {
    let nv = b.vars.len();
    let local = Block {
        vars: b.vars.clone(),
        jac: (0..b.rows.len() * nv).collect(),
        hess: Vec::new(),
        rows: b.rows.clone(),
        constant: None,
        jac_const: None,
        jac_affine: None,
    };
    let mut values = vec![0.0; b.rows.len() * nv];
    let p = Jac {
        el,
        e,
        b: &local,
        x,
        values: &mut values,
    };
    dispatch(nv, p);
    values
}

/// The nonzero Hessian entries (local row, local lower-triangle pair, value) of every row of
/// an element (an objective element has the one row 0) at `x`, by one AD pass per row.
fn local_constants<E: Elements>(
    el: &E,
    e: usize,
    vars: &[usize],
    rows: usize,
    x: &[f64],
    objective: bool,
) -> Vec<(u32, u32, f64)> {
    let ntri = vars.len() * (vars.len() + 1) / 2;
    let local = Block {
        vars: vars.to_vec(),
        jac: Vec::new(),
        hess: (0..ntri).collect(),
        rows: (0..rows).collect(),
        constant: None,
        jac_const: None,
        jac_affine: None,
    };
    let mut out = Vec::new();
    if !objective {
        // Every row's Hessian from one second-order pass (the same values as a pass per row
        // with unit weights), where the element is small enough for one.
        let mut done = false;
        let p = RowHessians {
            el,
            e,
            vars,
            x,
            rows,
            out: &mut out,
            done: &mut done,
        };
        dispatch(vars.len(), p);
        if done {
            return out;
        }
    }
    let mut values = vec![0.0; ntri];
    let mut unit = vec![0.0; rows];
    for r in 0..rows {
        values.fill(0.0);
        unit.fill(0.0);
        unit[r] = 1.0;
        let p = Hess {
            el,
            e,
            b: &local,
            x,
            weights: if objective { Ok(1.0) } else { Err(&unit) },
            values: &mut values,
            block: rows.max(1),
        };
        dispatch(vars.len(), p);
        for (k, &v) in values.iter().enumerate() {
            if v != 0.0 {
                out.push((r as u32, k as u32, v));
            }
        }
    }
    out
}

/// The nonzero Hessian entries of every row of a constraint element, by one pass with
/// `Second<N>` (elements of at most [`MAX_ONE_PASS`] variables; `done` stays false otherwise).
struct RowHessians<'a, E> {
    el: &'a E,
    e: usize,
    vars: &'a [usize],
    x: &'a [f64],
    rows: usize,
    out: &'a mut Vec<(u32, u32, f64)>,
    done: &'a mut bool,
}

impl<E: Elements> PerSize for RowHessians<'_, E> {
    fn call<const N: usize>(self) {
        let v = duals2::<N>(self.x, self.vars);
        let mut o = vec![Second::<N>::from(0.0); self.rows];
        self.el.constraint_element(self.e, &v, &mut o);
        for (r, row) in o.iter().enumerate() {
            let mut k = 0u32;
            for a in 0..N {
                for c in 0..=a {
                    let h = row.h[a][c];
                    if h != 0.0 {
                        self.out.push((r as u32, k, h));
                    }
                    k += 1;
                }
            }
        }
        *self.done = true;
    }
    fn fallback(self) {}
}

fn local<T: Copy>(x: &[f64], vars: &[usize], f: impl Fn(usize, f64) -> T) -> Vec<T> {
    vars.iter().enumerate().map(|(i, &v)| f(i, x[v])).collect()
}

/// Largest element (number of local variables) evaluated in one pass with statically sized
/// vector duals; larger elements fall back to one hyper-dual pass per variable pair.
pub const MAX_ONE_PASS: usize = 16;

/// A computation done for one static element size `N`.
trait PerSize {
    fn call<const N: usize>(self);
    fn fallback(self);
}

macro_rules! dispatch_sizes {
    ($n:expr, $p:expr, $($k:literal)*) => {
        match $n {
            $($k => $p.call::<$k>(),)*
            _ => $p.fallback(),
        }
    };
}

fn dispatch<P: PerSize>(n: usize, p: P) {
    dispatch_sizes!(n, p, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

fn duals<const N: usize>(x: &[f64], vars: &[usize]) -> [First<N>; N] {
    std::array::from_fn(|i| First::<N>::variable(x[vars[i]], i))
}

fn duals2<const N: usize>(x: &[f64], vars: &[usize]) -> [Second<N>; N] {
    std::array::from_fn(|i| Second::<N>::variable(x[vars[i]], i))
}

/// The objective gradient of one element.
struct Grad<'a, E> {
    el: &'a E,
    e: usize,
    b: &'a Block,
    x: &'a [f64],
    grad: &'a mut [f64],
}

impl<E: Elements> PerSize for Grad<'_, E> {
    fn call<const N: usize>(self) {
        let f = self
            .el
            .objective_element(self.e, &duals::<N>(self.x, &self.b.vars));
        for (i, &v) in self.b.vars.iter().enumerate() {
            self.grad[v] += f.g[i];
        }
    }
    fn fallback(self) {
        let b = self.b;
        for j in 0..b.vars.len() {
            let v = local(self.x, &b.vars, |i, v| {
                Dual64::new(v, if i == j { 1.0 } else { 0.0 })
            });
            self.grad[b.vars[j]] += self.el.objective_element(self.e, &v).eps;
        }
    }
}

/// The Jacobian block of one constraint element.
struct Jac<'a, E> {
    el: &'a E,
    e: usize,
    b: &'a Block,
    x: &'a [f64],
    values: &'a mut [f64],
}

impl<E: Elements> PerSize for Jac<'_, E> {
    fn call<const N: usize>(self) {
        let nr = self.b.rows.len();
        let mut out = vec![First::<N>::from(0.0); nr];
        self.el
            .constraint_element(self.e, &duals::<N>(self.x, &self.b.vars), &mut out);
        for (r, o) in out.iter().enumerate() {
            for i in 0..N {
                self.values[self.b.jac[r * N + i]] += o.g[i];
            }
        }
    }
    fn fallback(self) {
        let b = self.b;
        let nv = b.vars.len();
        let mut out = vec![Dual64::from(0.0); b.rows.len()];
        for j in 0..nv {
            let v = local(self.x, &b.vars, |i, v| {
                Dual64::new(v, if i == j { 1.0 } else { 0.0 })
            });
            out.iter_mut().for_each(|o| *o = Dual64::from(0.0));
            self.el.constraint_element(self.e, &v, &mut out);
            for r in 0..b.rows.len() {
                self.values[b.jac[r * nv + j]] += out[r].eps;
            }
        }
    }
}

/// The Hessian block of σ f_e (objective element) or of Σ_r λ_r g_{e,r} (constraint element).
struct Hess<'a, E> {
    el: &'a E,
    e: usize,
    b: &'a Block,
    x: &'a [f64],
    /// `Ok(σ)`: an objective element with factor σ; `Err(λ)`: the multipliers of all rows.
    weights: Result<f64, &'a [f64]>,
    values: &'a mut [f64],
    /// Rows per separately added block ([`Elements::constraint_row_block`]).
    block: usize,
}

impl<E: Elements> Hess<'_, E> {
    fn scatter(&mut self, k: usize, h: f64) {
        self.values[self.b.hess[k]] += h;
    }
}

impl<E: Elements> PerSize for Hess<'_, E> {
    fn call<const N: usize>(mut self) {
        let v = duals2::<N>(self.x, &self.b.vars);
        let mut h = [[0.0; N]; N];
        match self.weights {
            Ok(sigma) => {
                let m = self.el.objective_element(self.e, &v).h;
                for a in 0..N {
                    for c in 0..=a {
                        h[a][c] = m[a][c] * sigma;
                    }
                }
            }
            Err(lambda) => {
                let mut out = vec![Second::<N>::from(0.0); self.b.rows.len()];
                self.el.constraint_element(self.e, &v, &mut out);
                let block = self.block;
                for (oc, rc) in out.chunks(block).zip(self.b.rows.chunks(block)) {
                    let mut h = [[0.0; N]; N];
                    for (o, &r) in oc.iter().zip(rc) {
                        let l = lambda[r];
                        if l != 0.0 {
                            for a in 0..N {
                                for c in 0..=a {
                                    h[a][c] += o.h[a][c] * l;
                                }
                            }
                        }
                    }
                    let mut k = 0;
                    for a in 0..N {
                        for c in 0..=a {
                            self.scatter(k, h[a][c]);
                            k += 1;
                        }
                    }
                }
                return;
            }
        }
        let mut k = 0;
        for a in 0..N {
            for c in 0..=a {
                self.scatter(k, h[a][c]);
                k += 1;
            }
        }
    }
    fn fallback(mut self) {
        let b = self.b;
        let x = self.x;
        let hd = |a: usize, c: usize| {
            local(x, &b.vars, |i, v| {
                HyperDual64::new(
                    v,
                    if i == a { 1.0 } else { 0.0 },
                    if i == c { 1.0 } else { 0.0 },
                    0.0,
                )
            })
        };
        let mut out = vec![HyperDual64::from(0.0); b.rows.len()];
        let nb = b.rows.len().div_ceil(self.block).max(1);
        let mut blocks = vec![0.0; nb];
        let ntri = b.vars.len() * (b.vars.len() + 1) / 2;
        let mut h_of = vec![0.0; nb * ntri];
        let mut k = 0;
        for a in 0..b.vars.len() {
            for c in 0..=a {
                match self.weights {
                    Ok(sigma) => {
                        blocks[0] = sigma * self.el.objective_element(self.e, &hd(a, c)).eps1eps2;
                    }
                    Err(lambda) => {
                        out.iter_mut().for_each(|o| *o = HyperDual64::from(0.0));
                        self.el.constraint_element(self.e, &hd(a, c), &mut out);
                        for (j, (oc, rc)) in out
                            .chunks(self.block)
                            .zip(b.rows.chunks(self.block))
                            .enumerate()
                        {
                            blocks[j] = oc
                                .iter()
                                .zip(rc)
                                .map(|(o, &r)| lambda[r] * o.eps1eps2)
                                .sum();
                        }
                    }
                }
                for j in 0..nb {
                    h_of[j * ntri + k] = blocks[j];
                }
                k += 1;
            }
        }
        // Block by block, as separate elements would add them.
        let used = if self.weights.is_ok() { 1 } else { nb };
        for j in 0..used {
            for k in 0..ntri {
                self.scatter(k, h_of[j * ntri + k]);
            }
        }
    }
}

impl<E: Elements> Nlp for ElementNlp<E> {
    fn num_variables(&self) -> usize {
        self.elements.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.elements.num_constraints()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        let mut x0 = vec![0.0; x_l.len()];
        self.elements.variables(x_l, x_u, &mut x0);
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for (e, b) in self.con.iter().enumerate() {
            lo.clear();
            lo.resize(b.rows.len(), 0.0);
            hi.clear();
            hi.resize(b.rows.len(), 0.0);
            self.elements.constraint_bounds(e, &mut lo, &mut hi);
            for (k, &r) in b.rows.iter().enumerate() {
                (g_l[r], g_u[r]) = (lo[k], hi[k]);
            }
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        let n = x.len();
        let (mut l, mut u) = (vec![0.0; n], vec![0.0; n]);
        self.elements.variables(&mut l, &mut u, x);
        if let Some(s) = &self.start {
            x.copy_from_slice(s);
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let mut sum = 0.0;
        let mut v = Vec::new();
        for (e, b) in self.obj.iter().enumerate() {
            v.clear();
            v.extend(b.vars.iter().map(|&i| x[i]));
            sum += self.elements.objective_element(e, &v);
        }
        Ok(sum)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad.fill(0.0);
        for (e, b) in self.obj.iter().enumerate() {
            let p = Grad {
                el: &self.elements,
                e,
                b,
                x,
                grad: &mut *grad,
            };
            dispatch(b.vars.len(), p);
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g.fill(0.0);
        let (mut v, mut out) = (Vec::new(), Vec::new());
        for (e, b) in self.con.iter().enumerate() {
            v.clear();
            v.extend(b.vars.iter().map(|&i| x[i]));
            out.clear();
            out.resize(b.rows.len(), 0.0);
            self.elements.constraint_element(e, &v, &mut out);
            for (o, &r) in out.iter().zip(&b.rows) {
                g[r] += o;
            }
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac_structure.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values.fill(0.0);
        let mut scratch = (Vec::new(), Vec::new());
        for e in 0..self.con.len() {
            self.add_jacobian(e, x, values, &mut scratch);
        }
        Ok(())
    }
    fn jacobian_values_varying(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        for &k in &self.varying_entries {
            values[k] = 0.0;
        }
        let mut scratch = (Vec::new(), Vec::new());
        for &e in &self.varying {
            self.add_jacobian(e, x, values, &mut scratch);
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess_structure.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.hessian_into(x, obj_factor, lambda, values);
        Ok(())
    }
}
