//! NLPs assembled from small *elements*: an objective term or a block of constraint rows that
//! each depend on a few variables (one node or one segment of a transcription). Each element is
//! written once, generically over the number type; [`ElementNlp`] gives the sparse NLP with
//! exact derivatives by forward-mode AD per element (dual numbers for gradients and Jacobian
//! blocks, hyper-dual numbers for Hessian blocks), the structures computed once.

use std::collections::HashMap;

use num_dual::{Dual64, DualNum, HyperDual64};

use crate::nlp::{EvalError, Nlp};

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
    fn objective_element<D: DualNum<Primitive = f64> + Copy>(&self, e: usize, v: &[D]) -> D;
    /// Number of constraint elements.
    fn num_constraint_elements(&self) -> usize;
    /// The global variables constraint element `e` depends on.
    fn constraint_vars(&self, e: usize) -> Vec<usize>;
    /// Its rows: (first global row, number of rows). Several elements may add to the same rows
    /// (a constraint row is the sum of its elements' values): splitting a row block into terms
    /// that each depend on fewer variables makes its Hessian cheaper. An element lists each
    /// variable once.
    fn constraint_rows(&self, e: usize) -> (usize, usize);
    /// Its row bounds.
    fn constraint_bounds(&self, e: usize, lo: &mut [f64], hi: &mut [f64]);
    /// Its values at its variables `v`.
    fn constraint_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        e: usize,
        v: &[D],
        out: &mut [D],
    );
    /// Total number of constraint rows.
    fn num_constraints(&self) -> usize;
}

struct Block {
    vars: Vec<usize>,
    /// For constraint blocks: global Jacobian entry of (local row, local var), row-major.
    jac: Vec<usize>,
    /// Global Hessian entry of every local lower-triangle pair (a ≥ b), in order.
    hess: Vec<usize>,
    rows: (usize, usize),
}

/// An [`Elements`] problem as a sparse [`Nlp`].
pub struct ElementNlp<E> {
    /// The problem.
    pub elements: E,
    obj: Vec<Block>,
    con: Vec<Block>,
    jac_structure: Vec<(usize, usize)>,
    hess_structure: Vec<(usize, usize)>,
}

fn hessian_index(
    vars: &[usize],
    map: &mut HashMap<(usize, usize), usize>,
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
    /// Computes the structures once.
    pub fn new(elements: E) -> Self {
        let mut hmap = HashMap::new();
        let mut hess_structure = Vec::new();
        let mut obj = Vec::new();
        for e in 0..elements.num_objective_elements() {
            let vars = elements.objective_vars(e);
            let hess = hessian_index(&vars, &mut hmap, &mut hess_structure);
            obj.push(Block {
                vars,
                jac: Vec::new(),
                hess,
                rows: (0, 0),
            });
        }
        let mut jac_structure = Vec::new();
        let mut jmap = HashMap::new();
        let mut con = Vec::new();
        for e in 0..elements.num_constraint_elements() {
            let vars = elements.constraint_vars(e);
            let rows = elements.constraint_rows(e);
            let mut jac = Vec::new();
            for r in 0..rows.1 {
                for &v in &vars {
                    let key = (rows.0 + r, v);
                    let next = jac_structure.len();
                    let k = *jmap.entry(key).or_insert_with(|| {
                        jac_structure.push(key);
                        next
                    });
                    jac.push(k);
                }
            }
            let hess = hessian_index(&vars, &mut hmap, &mut hess_structure);
            con.push(Block {
                vars,
                jac,
                hess,
                rows,
            });
        }
        ElementNlp {
            elements,
            obj,
            con,
            jac_structure,
            hess_structure,
        }
    }
}

fn local<T: Copy>(x: &[f64], vars: &[usize], f: impl Fn(usize, f64) -> T) -> Vec<T> {
    vars.iter().enumerate().map(|(i, &v)| f(i, x[v])).collect()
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
        for (e, b) in self.con.iter().enumerate() {
            let (r0, nr) = b.rows;
            self.elements
                .constraint_bounds(e, &mut g_l[r0..r0 + nr], &mut g_u[r0..r0 + nr]);
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        let n = x.len();
        let (mut l, mut u) = (vec![0.0; n], vec![0.0; n]);
        self.elements.variables(&mut l, &mut u, x);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((0..self.obj.len())
            .map(|e| {
                let v = local(x, &self.obj[e].vars, |_, v| v);
                self.elements.objective_element(e, &v)
            })
            .sum())
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        for (e, b) in self.obj.iter().enumerate() {
            for j in 0..b.vars.len() {
                let v = local(x, &b.vars, |i, v| {
                    Dual64::new(v, if i == j { 1.0 } else { 0.0 })
                });
                grad[b.vars[j]] += self.elements.objective_element(e, &v).eps;
            }
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g.iter_mut().for_each(|v| *v = 0.0);
        for (e, b) in self.con.iter().enumerate() {
            let v = local(x, &b.vars, |_, v| v);
            let (r0, nr) = b.rows;
            let mut out = vec![0.0; nr];
            self.elements.constraint_element(e, &v, &mut out);
            for r in 0..nr {
                g[r0 + r] += out[r];
            }
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac_structure.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        values.iter_mut().for_each(|v| *v = 0.0);
        for (e, b) in self.con.iter().enumerate() {
            let nv = b.vars.len();
            let mut out = vec![Dual64::from(0.0); b.rows.1];
            for j in 0..nv {
                let v = local(x, &b.vars, |i, v| {
                    Dual64::new(v, if i == j { 1.0 } else { 0.0 })
                });
                out.iter_mut().for_each(|o| *o = Dual64::from(0.0));
                self.elements.constraint_element(e, &v, &mut out);
                for r in 0..b.rows.1 {
                    values[b.jac[r * nv + j]] += out[r].eps;
                }
            }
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
        values.iter_mut().for_each(|v| *v = 0.0);
        let hd = |b: &Block, a: usize, c: usize| {
            local(x, &b.vars, |i, v| {
                HyperDual64::new(
                    v,
                    if i == a { 1.0 } else { 0.0 },
                    if i == c { 1.0 } else { 0.0 },
                    0.0,
                )
            })
        };
        if obj_factor != 0.0 {
            for (e, b) in self.obj.iter().enumerate() {
                let mut k = 0;
                for a in 0..b.vars.len() {
                    for c in 0..=a {
                        let h = self.elements.objective_element(e, &hd(b, a, c)).eps1eps2;
                        values[b.hess[k]] += obj_factor * h;
                        k += 1;
                    }
                }
            }
        }
        for (e, b) in self.con.iter().enumerate() {
            let (r0, nr) = b.rows;
            if lambda[r0..r0 + nr].iter().all(|l| *l == 0.0) {
                continue;
            }
            let mut out = vec![HyperDual64::from(0.0); nr];
            let mut k = 0;
            for a in 0..b.vars.len() {
                for c in 0..=a {
                    out.iter_mut().for_each(|o| *o = HyperDual64::from(0.0));
                    self.elements.constraint_element(e, &hd(b, a, c), &mut out);
                    values[b.hess[k]] += (0..nr)
                        .map(|r| lambda[r0 + r] * out[r].eps1eps2)
                        .sum::<f64>();
                    k += 1;
                }
            }
        }
        Ok(())
    }
}
