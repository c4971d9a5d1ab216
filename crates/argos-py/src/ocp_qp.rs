//! `argos.OcpQp`: a stage-structured QP of optimal control solved by argos's Riccati interior
//! point ([`argos::to::ocp_qp`], docs/mpc.md), from per-stage NumPy matrices or from a running
//! `MpcController` (`ctrl.qp`). Conversions only: every check of the problem is the solver's
//! (`QpError`, raised as `InvalidInputError` with its message).

use argos::to::ocp_qp::{OcpQp, QpError, QpOptions, QpStage, RiccatiQp};
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::InvalidInputError;

fn qp_err(e: QpError) -> PyErr {
    InvalidInputError::new_err(e.to_string())
}

/// A matrix entry of a stage dict, or None.
fn matrix(stage: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<DMatrix<f64>>> {
    let Some(v) = stage.get_item(key)? else {
        return Ok(None);
    };
    let a: PyReadonlyArray2<f64> = v
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("stage `{key}` must be a 2-D float array")))?;
    let a = a.as_array();
    Ok(Some(DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
        a[[i, j]]
    })))
}

fn vector(stage: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<DVector<f64>>> {
    let Some(v) = stage.get_item(key)? else {
        return Ok(None);
    };
    let a: PyReadonlyArray1<f64> = v
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("stage `{key}` must be a 1-D float array")))?;
    Ok(Some(DVector::from_column_slice(a.as_slice()?)))
}

fn mat_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect();
    if rows.is_empty() {
        return Ok(PyArray2::zeros(py, [0, m.ncols()], false));
    }
    Ok(PyArray2::from_vec2(py, &rows)?)
}

/// A stage-structured QP of optimal control over N stages:
///
///     min  sum_k 1/2 x_k' Q_k x_k + u_k' S_k x_k + 1/2 u_k' R_k u_k + q_k' x_k + r_k' u_k
///     s.t. x_{k+1} = A_k x_k + B_k u_k + c_k,   C_k x_k + D_k u_k <= d_k,   x_0 given
///
/// ``stages``: N + 1 dicts (the last without controls or dynamics) of NumPy arrays ``Q`` (nx, nx)
/// (required: it gives the stage's state dimension), ``R`` (nu, nu) (gives nu; absent: no
/// controls), ``S`` (nu, nx), ``q``, ``r``, ``A`` (nx', nx), ``B`` (nx', nu), ``c`` (nx') and
/// ``C`` (nc, nx), ``D`` (nc, nu), ``d`` (nc) (``d`` gives nc); missing entries are zeros.
/// Dimensions may change from stage to stage. ``x0``: the initial state. ``tol``, ``max_iter``:
/// the interior point's tolerance on its scaled residuals and iteration limit.
///
/// ``solve()`` runs argos's interior point on a Riccati recursion (its cost is linear in N;
/// docs/mpc.md) in Rust. Raises InvalidInputError for shapes that do not fit, NaN or infinity, or
/// a stage that is not convex in its controls once the dynamics are eliminated.
///
/// >>> qp = argos.OcpQp([{"Q": np.eye(2), "R": np.eye(1), "A": A, "B": B}] * 10 + [{"Q": P}], x0)
/// >>> sol = qp.solve()  # {"status", "iterations", "objective", "x", "u", "multipliers", ...}
#[pyclass(module = "argos", name = "OcpQp")]
pub(crate) struct PyOcpQp {
    qp: OcpQp,
    solver: RiccatiQp,
}

impl PyOcpQp {
    /// The Python object of an [`OcpQp`] (an MPC's), solved with `options` (the MPC's).
    pub(crate) fn of(qp: OcpQp, options: QpOptions) -> PyResult<PyOcpQp> {
        let solver = RiccatiQp::new(&qp, options).map_err(qp_err)?;
        Ok(PyOcpQp { qp, solver })
    }
}

#[pymethods]
impl PyOcpQp {
    #[new]
    #[pyo3(signature = (stages, x0, tol = 1e-8, max_iter = 50))]
    fn new(
        stages: &Bound<'_, PyList>,
        x0: PyReadonlyArray1<'_, f64>,
        tol: f64,
        max_iter: usize,
    ) -> PyResult<Self> {
        let mut dims = Vec::new();
        let mut parsed = Vec::new();
        for (k, item) in stages.iter().enumerate() {
            let d = item
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err(format!("stage {k} must be a dict")))?
                .clone();
            let q_xx = matrix(&d, "Q")?.ok_or_else(|| {
                InvalidInputError::new_err(format!("stage {k} needs `Q` (its state dimension)"))
            })?;
            let nu = matrix(&d, "R")?.map_or(0, |r| r.nrows());
            let nc = vector(&d, "d")?.map_or(0, |v| v.len());
            dims.push((q_xx.nrows(), nu, nc));
            parsed.push(d);
        }
        let mut qp = OcpQp::zeros(&dims).map_err(qp_err)?;
        for (st, d) in qp.stages.iter_mut().zip(&parsed) {
            let put_m = |dst: &mut DMatrix<f64>, key: &str| -> PyResult<()> {
                if let Some(m) = matrix(d, key)? {
                    *dst = m;
                }
                Ok(())
            };
            let put_v = |dst: &mut DVector<f64>, key: &str| -> PyResult<()> {
                if let Some(v) = vector(d, key)? {
                    *dst = v;
                }
                Ok(())
            };
            let QpStage {
                q_xx,
                s_ux,
                r_uu,
                q,
                r,
                a,
                b,
                c,
                cx,
                du,
                d: dd,
            } = st;
            put_m(q_xx, "Q")?;
            put_m(s_ux, "S")?;
            put_m(r_uu, "R")?;
            put_v(q, "q")?;
            put_v(r, "r")?;
            put_m(a, "A")?;
            put_m(b, "B")?;
            put_v(c, "c")?;
            put_m(cx, "C")?;
            put_m(du, "D")?;
            put_v(dd, "d")?;
        }
        qp.x0 = DVector::from_column_slice(x0.as_slice()?);
        let options = QpOptions {
            tol,
            max_iter,
            ..QpOptions::default()
        };
        let solver = RiccatiQp::new(&qp, options).map_err(qp_err)?;
        Ok(PyOcpQp { qp, solver })
    }

    /// Solves (cold, or ``warm=True`` from this object's previous solution) and returns a dict:
    /// ``status`` ("solved" or "max_iterations"), ``iterations``, ``objective``,
    /// ``primal_residual``, ``dual_residual``, ``mu``, and the lists ``x`` (N + 1 states),
    /// ``u`` (N controls), ``multipliers`` (N + 1 inequality multipliers), NumPy arrays.
    #[pyo3(signature = (warm = false))]
    fn solve<'py>(&mut self, py: Python<'py>, warm: bool) -> PyResult<Bound<'py, PyDict>> {
        let (qp, solver) = (&self.qp, &mut self.solver);
        let sol = py
            .detach(|| {
                if warm {
                    solver.solve_warm(qp, 1e-4)
                } else {
                    solver.solve(qp)
                }
            })
            .map_err(qp_err)?;
        let n = self.qp.horizon();
        let d = PyDict::new(py);
        d.set_item("status", sol.status.name())?;
        d.set_item("iterations", sol.iterations)?;
        d.set_item("objective", sol.objective)?;
        d.set_item("primal_residual", sol.primal_residual)?;
        d.set_item("dual_residual", sol.dual_residual)?;
        d.set_item("mu", sol.mu)?;
        let v = |x: &DVector<f64>| PyArray1::from_slice(py, x.as_slice());
        let xs: Vec<_> = (0..=n).map(|k| v(self.solver.x(k))).collect();
        let us: Vec<_> = (0..n).map(|k| v(self.solver.u(k))).collect();
        let ls: Vec<_> = (0..=n).map(|k| v(self.solver.multipliers(k))).collect();
        d.set_item("x", xs)?;
        d.set_item("u", us)?;
        d.set_item("multipliers", ls)?;
        Ok(d)
    }

    /// The horizon N.
    #[getter]
    fn horizon(&self) -> usize {
        self.qp.horizon()
    }

    /// The stages as dicts of NumPy arrays (the keys of the constructor, all present).
    #[getter]
    fn stages<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for st in &self.qp.stages {
            let d = PyDict::new(py);
            for (k, m) in [
                ("Q", &st.q_xx),
                ("S", &st.s_ux),
                ("R", &st.r_uu),
                ("A", &st.a),
                ("B", &st.b),
                ("C", &st.cx),
                ("D", &st.du),
            ] {
                d.set_item(k, mat_py(py, m)?)?;
            }
            for (k, v) in [("q", &st.q), ("r", &st.r), ("c", &st.c), ("d", &st.d)] {
                d.set_item(k, PyArray1::from_slice(py, v.as_slice()))?;
            }
            out.append(d)?;
        }
        Ok(out)
    }

    /// The initial state x_0.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.qp.x0.as_slice())
    }

    /// The problem as one QP in z = (x_1 ... x_N, u_0 ... u_{N-1}), for a general solver: a dict
    /// of dense NumPy arrays ``P`` (symmetric), ``q``, ``A``, ``b`` (the dynamics, A z = b),
    /// ``G``, ``h`` (G z <= h) and the float ``constant`` (the objective's terms in x_0 alone):
    /// minimise 1/2 z' P z + q' z + constant.
    fn stacked<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.qp.stacked();
        let dense = |t: &[(usize, usize, f64)], rows: usize, sym: bool| {
            let mut m = DMatrix::zeros(rows, s.n);
            for (i, j, v) in t {
                m[(*i, *j)] += v;
                if sym && i != j {
                    m[(*j, *i)] += v;
                }
            }
            m
        };
        let d = PyDict::new(py);
        d.set_item("P", mat_py(py, &dense(&s.p, s.n, true))?)?;
        d.set_item("q", PyArray1::from_slice(py, &s.q))?;
        d.set_item("A", mat_py(py, &dense(&s.a, s.b.len(), false))?)?;
        d.set_item("b", PyArray1::from_slice(py, &s.b))?;
        d.set_item("G", mat_py(py, &dense(&s.g, s.h.len(), false))?)?;
        d.set_item("h", PyArray1::from_slice(py, &s.h))?;
        d.set_item("constant", s.constant)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let st = &self.qp.stages[0];
        format!(
            "OcpQp(N={}, nx={}, nu={}, nc={} at stage 0)",
            self.qp.horizon(),
            st.nx(),
            st.nu(),
            st.nc()
        )
    }
}

/// Adds `OcpQp`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOcpQp>()
}
