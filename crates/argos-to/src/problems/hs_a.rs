//! Hock–Schittkowski problems 1–50 and 58 (HS's numbering, starting points, bounds; rows as
//! equalities g = 0 first, then inequalities g ≥ 0, unless noted).

use super::spec::{Spec, c, problem};
use crate::nlp::INF;

/// Rosenbrock's function.
fn rosenbrock<D: super::spec::Num>(x: &[D]) -> D {
    (x[1] - x[0] * x[0]).powi(2) * 100.0 + (c::<D>(1.0) - x[0]).powi(2)
}

problem!(
    /// HS1: Rosenbrock with x₂ ≥ −1.5; f* = 0.
    hs001,
    Spec::new(&[-2.0, 1.0]).lower(&[-INF, -1.5]),
    |x, g| rosenbrock(x)
);
problem!(
    /// HS2: Rosenbrock with x₂ ≥ 1.5; f* = 4.941229 (to the published digits; IPOPT
    /// 4.9412292909).
    hs002,
    Spec::new(&[-2.0, 1.0]).lower(&[-INF, 1.5]).optimum(4.941229),
    |x, g| rosenbrock(x)
);
problem!(
    /// HS3: f* = 0.
    hs003,
    Spec::new(&[10.0, 1.0]).lower(&[-INF, 0.0]),
    |x, g| x[1] + (x[1] - x[0]).powi(2) * 1e-5
);
problem!(
    /// HS4: f* = 8/3.
    hs004,
    Spec::new(&[1.125, 0.125]).lower(&[1.0, 0.0]).optimum(8.0 / 3.0),
    |x, g| (x[0] + 1.0).powi(3) / 3.0 + x[1]
);
problem!(
    /// HS5: f* = −√3/2 − π/3.
    hs005,
    Spec::new(&[0.0, 0.0])
        .lower(&[-1.5, -3.0])
        .upper(&[4.0, 3.0])
        .optimum(-(3f64.sqrt()) / 2.0 - std::f64::consts::PI / 3.0),
    |x, g| (x[0] + x[1]).sin() + (x[0] - x[1]).powi(2) - x[0] * 1.5 + x[1] * 2.5 + 1.0
);
problem!(
    /// HS6: f* = 0.
    hs006,
    Spec::new(&[-1.2, 1.0]).eq(1),
    |x, g| {
        g[0] = (x[1] - x[0] * x[0]) * 10.0;
        (c::<D>(1.0) - x[0]).powi(2)
    }
);
problem!(
    /// HS7: f* = −√3.
    hs007,
    Spec::new(&[2.0, 2.0]).eq(1).optimum(-(3f64.sqrt())),
    |x, g| {
        g[0] = (x[0] * x[0] + 1.0).powi(2) + x[1] * x[1] - 4.0;
        (x[0] * x[0] + 1.0).ln() - x[1]
    }
);
problem!(
    /// HS8: a constant objective on the intersection of a circle and a hyperbola; f* = −1.
    hs008,
    Spec::new(&[2.0, 1.0]).eq(2).optimum(-1.0),
    |x, g| {
        g[0] = x[0] * x[0] + x[1] * x[1] - 25.0;
        g[1] = x[0] * x[1] - 9.0;
        c::<D>(-1.0)
    }
);
problem!(
    /// HS9: f* = −0.5.
    hs009,
    Spec::new(&[0.0, 0.0]).eq(1).optimum(-0.5),
    |x, g| {
        g[0] = x[0] * 4.0 - x[1] * 3.0;
        let pi = std::f64::consts::PI;
        (x[0] * (pi / 12.0)).sin() * (x[1] * (pi / 16.0)).cos()
    }
);
problem!(
    /// HS10: f* = −1.
    hs010,
    Spec::new(&[-10.0, 10.0]).ge(1).optimum(-1.0),
    |x, g| {
        g[0] = x[0] * x[0] * -3.0 + x[0] * x[1] * 2.0 - x[1] * x[1] + 1.0;
        x[0] - x[1]
    }
);
problem!(
    /// HS11: f* = −8.498464223.
    hs011,
    Spec::new(&[4.9, 0.1]).ge(1).optimum(-8.498464223),
    |x, g| {
        g[0] = -x[0] * x[0] + x[1];
        (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0
    }
);
problem!(
    /// HS12: f* = −30.
    hs012,
    Spec::new(&[0.0, 0.0]).ge(1).optimum(-30.0),
    |x, g| {
        g[0] = c::<D>(25.0) - x[0] * x[0] * 4.0 - x[1] * x[1];
        x[0] * x[0] * 0.5 + x[1] * x[1] - x[0] * x[1] - x[0] * 7.0 - x[1] * 7.0
    }
);
problem!(
    /// HS13: f* = 1 at (1, 0), where the constraint's gradient vanishes (no KKT point: no
    /// constraint qualification holds). IPOPT ends "optimal" at f = 0.99458 (tol 1e-8), short
    /// of x*.
    hs013,
    Spec::new(&[-2.0, -2.0]).lower(&[0.0, 0.0]).ge(1).optimum(1.0),
    |x, g| {
        g[0] = (c::<D>(1.0) - x[0]).powi(3) - x[1];
        (x[0] - 2.0).powi(2) + x[1] * x[1]
    }
);
problem!(
    /// HS14: f* = 9 − 2.875 √7.
    hs014,
    Spec::new(&[2.0, 2.0])
        .eq(1)
        .ge(1)
        .optimum(9.0 - 2.875 * 7f64.sqrt()),
    |x, g| {
        g[0] = x[0] - x[1] * 2.0 + 1.0;
        g[1] = -x[0] * x[0] / 4.0 - x[1] * x[1] + 1.0;
        (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
    }
);
problem!(
    /// HS15: f* = 306.5.
    hs015,
    Spec::new(&[-2.0, 1.0]).upper(&[0.5, INF]).ge(2).optimum(306.5),
    |x, g| {
        g[0] = x[0] * x[1] - 1.0;
        g[1] = x[0] + x[1] * x[1];
        rosenbrock(x)
    }
);
problem!(
    /// HS16: f* = 0.25.
    hs016,
    Spec::new(&[-2.0, 1.0])
        .lower(&[-0.5, -INF])
        .upper(&[0.5, 1.0])
        .ge(2)
        .optimum(0.25),
    |x, g| {
        g[0] = x[0] + x[1] * x[1];
        g[1] = x[0] * x[0] + x[1];
        rosenbrock(x)
    }
);
problem!(
    /// HS17: f* = 1.
    hs017,
    Spec::new(&[-2.0, 1.0])
        .lower(&[-0.5, -INF])
        .upper(&[0.5, 1.0])
        .ge(2)
        .optimum(1.0),
    |x, g| {
        g[0] = x[1] * x[1] - x[0];
        g[1] = x[0] * x[0] - x[1];
        rosenbrock(x)
    }
);
problem!(
    /// HS18: f* = 5.
    hs018,
    Spec::new(&[2.0, 2.0])
        .lower(&[2.0, 0.0])
        .upper(&[50.0, 50.0])
        .ge(2)
        .optimum(5.0),
    |x, g| {
        g[0] = x[0] * x[1] - 25.0;
        g[1] = x[0] * x[0] + x[1] * x[1] - 25.0;
        x[0] * x[0] * 0.01 + x[1] * x[1]
    }
);
problem!(
    /// HS19: f* = −6961.81381.
    hs019,
    Spec::new(&[20.1, 5.84])
        .lower(&[13.0, 0.0])
        .upper(&[100.0, 100.0])
        .ge(2)
        .optimum(-6961.81381),
    |x, g| {
        g[0] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2) - 100.0;
        g[1] = c::<D>(82.81) - (x[1] - 5.0).powi(2) - (x[0] - 6.0).powi(2);
        (x[0] - 10.0).powi(3) + (x[1] - 20.0).powi(3)
    }
);
problem!(
    /// HS20: published f* = 40.199 (CUTEst's SIF file, to five digits); IPOPT reaches
    /// 40.1987272.
    hs020,
    Spec::new(&[-2.0, 1.0])
        .lower(&[-0.5, -INF])
        .upper(&[0.5, INF])
        .ge(3)
        .reached(40.198_727_2, 40.199),
    |x, g| {
        g[0] = x[0] + x[1] * x[1];
        g[1] = x[0] * x[0] + x[1];
        g[2] = x[0] * x[0] + x[1] * x[1] - 1.0;
        rosenbrock(x)
    }
);
problem!(
    /// HS21, from HS's start (−1, −1), outside the bounds: f* = −99.96.
    hs021,
    Spec::new(&[-1.0, -1.0])
        .lower(&[2.0, -50.0])
        .upper(&[50.0, 50.0])
        .ge(1)
        .optimum(-99.96),
    |x, g| {
        g[0] = x[0] * 10.0 - x[1] - 10.0;
        x[0] * x[0] * 0.01 + x[1] * x[1] - 100.0
    }
);
problem!(
    /// HS22: f* = 1.
    hs022,
    Spec::new(&[2.0, 2.0]).ge(2).optimum(1.0),
    |x, g| {
        g[0] = c::<D>(2.0) - x[0] - x[1];
        g[1] = x[1] - x[0] * x[0];
        (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
    }
);
problem!(
    /// HS23: f* = 2.
    hs023,
    Spec::new(&[3.0, 1.0])
        .lower(&[-50.0; 2])
        .upper(&[50.0; 2])
        .ge(5)
        .optimum(2.0),
    |x, g| {
        g[0] = x[0] + x[1] - 1.0;
        g[1] = x[0] * x[0] + x[1] * x[1] - 1.0;
        g[2] = x[0] * x[0] * 9.0 + x[1] * x[1] - 9.0;
        g[3] = x[0] * x[0] - x[1];
        g[4] = x[1] * x[1] - x[0];
        x[0] * x[0] + x[1] * x[1]
    }
);
problem!(
    /// HS24: f* = −1.
    hs024,
    Spec::new(&[1.0, 0.5]).lower(&[0.0, 0.0]).ge(3).optimum(-1.0),
    |x, g| {
        let s3 = 3f64.sqrt();
        g[0] = x[0] / s3 - x[1];
        g[1] = x[0] + x[1] * s3;
        g[2] = c::<D>(6.0) - x[0] - x[1] * s3;
        ((x[0] - 3.0).powi(2) - 9.0) * x[1].powi(3) / (27.0 * s3)
    }
);
problem!(
    /// HS25: a fit of 99 points; f* = 0.
    hs025,
    Spec::new(&[100.0, 12.5, 3.0])
        .lower(&[0.1, 0.0, 0.0])
        .upper(&[100.0, 25.6, 5.0]),
    |x, g| {
        let mut f = c::<D>(0.0);
        for i in 1..100 {
            let t = 0.01 * i as f64;
            let u = 25.0 + (-50.0 * t.ln()).powf(2.0 / 3.0);
            // (u − x₂)^x₃ with u − x₂ > 0 on the bounds.
            let p = ((c::<D>(u) - x[1]).ln() * x[2]).exp();
            f += ((-p / x[0]).exp() - t).powi(2);
        }
        f
    }
);
problem!(
    /// HS26: f* = 0.
    hs026,
    Spec::new(&[-2.6, 2.0, 2.0]).eq(1),
    |x, g| {
        g[0] = (x[1] * x[1] + 1.0) * x[0] + x[2].powi(4) - 3.0;
        (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4)
    }
);
problem!(
    /// HS27: f* = 0.04.
    hs027,
    Spec::new(&[2.0; 3]).eq(1).optimum(0.04),
    |x, g| {
        g[0] = x[0] + x[2] * x[2] + 1.0;
        (x[0] - 1.0).powi(2) * 0.01 + (x[1] - x[0] * x[0]).powi(2)
    }
);
problem!(
    /// HS28: f* = 0.
    hs028,
    Spec::new(&[-4.0, 1.0, 1.0]).eq(1),
    |x, g| {
        g[0] = x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0;
        (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2)
    }
);
problem!(
    /// HS29: f* = −16√2.
    hs029,
    Spec::new(&[1.0; 3]).ge(1).optimum(-16.0 * 2f64.sqrt()),
    |x, g| {
        g[0] = c::<D>(48.0) - x[0] * x[0] - x[1] * x[1] * 2.0 - x[2] * x[2] * 4.0;
        -(x[0] * x[1] * x[2])
    }
);
problem!(
    /// HS30: f* = 1.
    hs030,
    Spec::new(&[1.0; 3])
        .lower(&[1.0, -10.0, -10.0])
        .upper(&[10.0; 3])
        .ge(1)
        .optimum(1.0),
    |x, g| {
        g[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
    }
);
problem!(
    /// HS31: f* = 6.
    hs031,
    Spec::new(&[1.0; 3])
        .lower(&[-10.0, 1.0, -10.0])
        .upper(&[10.0, 10.0, 1.0])
        .ge(1)
        .optimum(6.0),
    |x, g| {
        g[0] = x[0] * x[1] - 1.0;
        x[0] * x[0] * 9.0 + x[1] * x[1] + x[2] * x[2] * 9.0
    }
);
problem!(
    /// HS32: f* = 1.
    hs032,
    Spec::new(&[0.1, 0.7, 0.2])
        .lower(&[0.0; 3])
        .eq(1)
        .ge(1)
        .optimum(1.0),
    |x, g| {
        g[0] = c::<D>(1.0) - x[0] - x[1] - x[2];
        g[1] = x[1] * 6.0 + x[2] * 4.0 - x[0].powi(3) - 3.0;
        (x[0] + x[1] * 3.0 + x[2]).powi(2) + (x[0] - x[1]).powi(2) * 4.0
    }
);
problem!(
    /// HS33: f* = √2 − 6.
    hs033,
    Spec::new(&[0.0, 0.0, 3.0])
        .lower(&[0.0; 3])
        .upper(&[INF, INF, 5.0])
        .ge(2)
        .optimum(2f64.sqrt() - 6.0),
    |x, g| {
        g[0] = x[2] * x[2] - x[0] * x[0] - x[1] * x[1];
        g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - 4.0;
        (x[0] - 1.0) * (x[0] - 2.0) * (x[0] - 3.0) + x[2]
    }
);
problem!(
    /// HS34: f* = −ln ln 10.
    hs034,
    Spec::new(&[0.0, 1.05, 2.9])
        .lower(&[0.0; 3])
        .upper(&[100.0, 100.0, 10.0])
        .ge(2)
        .optimum(-(10f64.ln().ln())),
    |x, g| {
        g[0] = x[1] - x[0].exp();
        g[1] = x[2] - x[1].exp();
        -x[0]
    }
);
problem!(
    /// HS35: f* = 1/9.
    hs035,
    Spec::new(&[0.5; 3]).ge(1).lower(&[0.0; 3]).optimum(1.0 / 9.0),
    |x, g| {
        g[0] = c::<D>(3.0) - x[0] - x[1] - x[2] * 2.0;
        c::<D>(9.0) - x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
            + x[0] * x[0] * 2.0
            + x[1] * x[1] * 2.0
            + x[2] * x[2]
            + x[0] * x[1] * 2.0
            + x[0] * x[2] * 2.0
    }
);
problem!(
    /// HS36: f* = −3300.
    hs036,
    Spec::new(&[10.0; 3])
        .lower(&[0.0; 3])
        .upper(&[20.0, 11.0, 42.0])
        .ge(1)
        .optimum(-3300.0),
    |x, g| {
        g[0] = c::<D>(72.0) - x[0] - x[1] * 2.0 - x[2] * 2.0;
        -(x[0] * x[1] * x[2])
    }
);
problem!(
    /// HS37: f* = −3456.
    hs037,
    Spec::new(&[10.0; 3])
        .lower(&[0.0; 3])
        .upper(&[42.0; 3])
        .ge(2)
        .optimum(-3456.0),
    |x, g| {
        g[0] = c::<D>(72.0) - x[0] - x[1] * 2.0 - x[2] * 2.0;
        g[1] = x[0] + x[1] * 2.0 + x[2] * 2.0;
        -(x[0] * x[1] * x[2])
    }
);
problem!(
    /// HS38: Colville's (Wood's) function in a box; f* = 0.
    hs038,
    Spec::new(&[-3.0, -1.0, -3.0, -1.0])
        .lower(&[-10.0; 4])
        .upper(&[10.0; 4]),
    |x, g| {
        (x[1] - x[0] * x[0]).powi(2) * 100.0
            + (c::<D>(1.0) - x[0]).powi(2)
            + (x[3] - x[2] * x[2]).powi(2) * 90.0
            + (c::<D>(1.0) - x[2]).powi(2)
            + ((x[1] - 1.0).powi(2) + (x[3] - 1.0).powi(2)) * 10.1
            + (x[1] - 1.0) * (x[3] - 1.0) * 19.8
    }
);
problem!(
    /// HS39: f* = −1.
    hs039,
    Spec::new(&[2.0; 4]).eq(2).optimum(-1.0),
    |x, g| {
        g[0] = x[1] - x[0].powi(3) - x[2] * x[2];
        g[1] = x[0] * x[0] - x[1] - x[3] * x[3];
        -x[0]
    }
);
problem!(
    /// HS40: f* = −0.25.
    hs040,
    Spec::new(&[0.8; 4]).eq(3).optimum(-0.25),
    |x, g| {
        g[0] = x[0].powi(3) + x[1] * x[1] - 1.0;
        g[1] = x[0] * x[0] * x[3] - x[2];
        g[2] = x[3] * x[3] - x[1];
        -(x[0] * x[1] * x[2] * x[3])
    }
);
problem!(
    /// HS41: f* = 52/27.
    hs041,
    Spec::new(&[2.0; 4])
        .lower(&[0.0; 4])
        .upper(&[1.0, 1.0, 1.0, 2.0])
        .eq(1)
        .optimum(52.0 / 27.0),
    |x, g| {
        g[0] = x[0] + x[1] * 2.0 + x[2] * 2.0 - x[3];
        c::<D>(2.0) - x[0] * x[1] * x[2]
    }
);
problem!(
    /// HS42: f* = 28 − 10√2.
    hs042,
    Spec::new(&[1.0; 4]).eq(2).optimum(28.0 - 10.0 * 2f64.sqrt()),
    |x, g| {
        g[0] = x[0] - 2.0;
        g[1] = x[2] * x[2] + x[3] * x[3] - 2.0;
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2) + (x[2] - 3.0).powi(2) + (x[3] - 4.0).powi(2)
    }
);
problem!(
    /// HS43 (Rosen–Suzuki): f* = −44.
    hs043,
    Spec::new(&[0.0; 4]).ge(3).optimum(-44.0),
    |x, g| {
        let sq = |v: D| v * v;
        g[0] = c::<D>(8.0) - sq(x[0]) - sq(x[1]) - sq(x[2]) - sq(x[3]) - x[0] + x[1] - x[2] + x[3];
        g[1] = c::<D>(10.0) - sq(x[0]) - sq(x[1]) * 2.0 - sq(x[2]) - sq(x[3]) * 2.0 + x[0] + x[3];
        g[2] = c::<D>(5.0) - sq(x[0]) * 2.0 - sq(x[1]) - sq(x[2]) - x[0] * 2.0 + x[1] + x[3];
        sq(x[0]) + sq(x[1]) + sq(x[2]) * 2.0 + sq(x[3])
            - x[0] * 5.0
            - x[1] * 5.0
            - x[2] * 21.0
            + x[3] * 7.0
    }
);
problem!(
    /// HS44: an indefinite quadratic on a polytope; f* = −15; from x0 = 0 IPOPT ends at the
    /// local minimum −13 (HS lists both).
    hs044,
    Spec::new(&[0.0; 4]).lower(&[0.0; 4]).ge(6).reached(-13.0, -15.0),
    |x, g| {
        g[0] = c::<D>(8.0) - x[0] - x[1] * 2.0;
        g[1] = c::<D>(12.0) - x[0] * 4.0 - x[1];
        g[2] = c::<D>(12.0) - x[0] * 3.0 - x[1] * 4.0;
        g[3] = c::<D>(8.0) - x[2] * 2.0 - x[3];
        g[4] = c::<D>(8.0) - x[2] - x[3] * 2.0;
        g[5] = c::<D>(5.0) - x[2] - x[3];
        x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3]
    }
);
problem!(
    /// HS45: f* = 1.
    hs045,
    Spec::new(&[2.0; 5])
        .lower(&[0.0; 5])
        .upper(&[1.0, 2.0, 3.0, 4.0, 5.0])
        .optimum(1.0),
    |x, g| c::<D>(2.0) - x[0] * x[1] * x[2] * x[3] * x[4] / 120.0
);
problem!(
    /// HS46: f* = 0.
    hs046,
    Spec::new(&[0.5 * 2f64.sqrt(), 1.75, 0.5, 2.0, 2.0]).eq(2),
    |x, g| {
        g[0] = x[0] * x[0] * x[3] + (x[3] - x[4]).sin() - 1.0;
        g[1] = x[1] + x[2].powi(4) * x[3] * x[3] - 2.0;
        (x[0] - x[1]).powi(2) + (x[2] - 1.0).powi(2) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
    }
);
problem!(
    /// HS47: f* = 0.
    hs047,
    Spec::new(&[2.0, 2f64.sqrt(), -1.0, 2.0 - 2f64.sqrt(), 0.5]).eq(3),
    |x, g| {
        g[0] = x[0] + x[1] * x[1] + x[2].powi(3) - 3.0;
        g[1] = x[1] - x[2] * x[2] + x[3] - 1.0;
        g[2] = x[0] * x[4] - 1.0;
        (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(3) + (x[2] - x[3]).powi(4) + (x[3] - x[4]).powi(4)
    }
);
problem!(
    /// HS48: f* = 0.
    hs048,
    Spec::new(&[3.0, 5.0, -3.0, 2.0, -2.0]).eq(2),
    |x, g| {
        g[0] = x[0] + x[1] + x[2] + x[3] + x[4] - 5.0;
        g[1] = x[2] - (x[3] + x[4]) * 2.0 + 3.0;
        (x[0] - 1.0).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2)
    }
);
problem!(
    /// HS49: f* = 0.
    hs049,
    Spec::new(&[10.0, 7.0, 2.0, -3.0, 0.8]).eq(2),
    |x, g| {
        g[0] = x[0] + x[1] + x[2] + x[3] * 4.0 - 7.0;
        g[1] = x[2] + x[4] * 5.0 - 6.0;
        (x[0] - x[1]).powi(2) + (x[2] - 1.0).powi(2) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
    }
);
problem!(
    /// HS50: f* = 0.
    hs050,
    Spec::new(&[35.0, -31.0, 11.0, 5.0, -5.0]).eq(3),
    |x, g| {
        g[0] = x[0] + x[1] * 2.0 + x[2] * 3.0 - 6.0;
        g[1] = x[1] + x[2] * 2.0 + x[3] * 3.0 - 6.0;
        g[2] = x[2] + x[3] * 2.0 + x[4] * 3.0 - 6.0;
        (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(2) + (x[2] - x[3]).powi(4) + (x[3] - x[4]).powi(2)
    }
);
problem!(
    /// HS58: Rosenbrock on a nonconvex region; f* = 3.19033354957.
    hs058,
    Spec::new(&[-2.0, 1.0])
        .lower(&[-2.0, -INF])
        .upper(&[0.5, INF])
        .ge(3)
        .optimum(3.190_333_549_57),
    |x, g| {
        g[0] = x[1] * x[1] - x[0];
        g[1] = x[0] * x[0] - x[1];
        g[2] = x[0] * x[0] + x[1] * x[1] - 1.0;
        rosenbrock(x)
    }
);
