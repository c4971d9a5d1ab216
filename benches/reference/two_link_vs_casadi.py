"""The two-link swing-up of thesis 3.6: argos (``argos.nlp.two_link``, the transcription and its
derivatives in Rust, argos's interior point) against CasADi+IPOPT on the identical
transcription, written here again in CasADi SX from crates/argos-to/src/ocp.rs and
crates/argos-to/src/two_link.rs, independently of argos's code.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/two_link_vs_casadi.py --repeats 5

The transcription, as argos's (N = 40 segments, h = T / N):

- variables, point-major: [x_0, u_0, (x_1/2, u_1/2,) x_1, u_1, ..., x_N, u_N, (T)], x = (q1, q2,
  q1dot, q2dot), u = (u1, u2); N + 1 points, 2N + 1 for Hermite-Simpson; T last if free;
- bounds: |q1| <= 1.5 pi, |q2| <= pi, |u| <= 20 at every point; x_0 = 0 and x_N = (pi, 0, 0, 0)
  fixed by their bounds; T in [1, 6] if free;
- initial guess: states linear from x_0 to x_N over the points, controls 0, T = 4;
- constraints per segment k, in argos's row order: trapezoidal x_{k+1} - x_k - h/2 (f_k +
  f_{k+1}); Hermite-Simpson (3-14) x_{k+1} - x_k - h/6 (f_k + 4 f_{k+1/2} + f_{k+1}) and then
  (3-15) x_{k+1/2} - (x_k + x_{k+1})/2 - h/8 (f_k - f_{k+1}); multiple shooting x_{k+1} -
  RK4(x_k, u_k, h), one RK4 step with u_k held;
- objective: ``Integral`` is the method's quadrature of w: trapezoid (weights h/2, h, ..., h,
  h/2), Simpson (h/6 at the end nodes, 2h/6 at inner nodes, 4h/6 at midpoints) or, for
  shooting, the rectangle rule (h at points 0..N-1, 0 at N); ``NodeSum`` is the sum of w over
  the nodes k = 1..N (midpoints excluded);
- w = u1^2 + u2^2 for (3-37) (setup 1 and the shared reference), (3-49) with the weights
  (3-50) Q = diag(0.1, 0.01, 0.1, 0.1), R = diag(0.08, 0.08) about x_F = (pi, 0, 0, 0) for
  setup 2;
- dynamics (3-23)-(3-35), qddot = M^-1 (u - N), two rods of 1 kg, 0.5 m, I = m l^2 / 12,
  g = 9.81.

IPOPT: exact Hessian (CasADi's SX derivatives), tol 1e-8, print_level 0, its defaults
otherwise (MUMPS, monotone barrier). Its times are ``t_wall_total`` from CasADi's stats and the
wall clock of the Python call (the solver object is built once per problem, outside the
timing); argos's are its ``solve_time`` and the wall clock of ``two_link`` (which also builds the
transcription). Median over ``--repeats`` solves. Speed-up = IPOPT / argos (> 1: argos faster).

Cases: (a) the shared reference, T = 4 s fixed, objective (3-37), all three methods; (b) the
setups of Tables 3-2 and 3-3: setup 1 (T free), setup 2 with T free and fixed at 6 s.

``--cases table``: Tables 3-2 and 3-3 side by side, argos against IPOPT on every row of
``argos two-link --table`` -- the cases (b) and RK4 single shooting on its short fixed horizons,
setup 1 with T = 1 s and setup 2 with T = 1.5 s (``ShootingTranscription``,
single_shooting.rs's formulation; the tables' own horizons are out of single shooting's reach,
see docs/solver.md). argos runs through its Python package (``argos.nlp.two_link``) or, with
``--argos-cli CMD``, through the CLI's ``CMD two-link --table --json`` (e.g. ``--argos-cli
target/release/argos``: the table the CLI prints, without the Python package); IPOPT through
CasADi (median of ``--repeats`` solves, one for single shooting, whose solves take seconds).
Prints one row per problem with both solvers' iterations, times, objectives, violations and
final times, and the relative difference of the objectives; exits 1 if a solver does not
converge or an objective differs by more than 0.1 % (the problem is nonconvex: a different
local optimum shows there).

``--json --cases table``: IPOPT alone (argos is not needed) on the same rows; prints one JSON
object ``{"solver", "repeats", "rows": [{"method", "setup", "final_time_setting" ("free" or
T), "segments", "status", "success", "iterations", "solve_time" (t_wall_total, median of
--repeats; one solve for single shooting), "wall_time", "objective",
"max_constraint_violation", "final_time"}]}``.

Checks at argos's solution, in the CasADi formulation: the objective must equal argos's
(``f chk``), the defects max |g(z)| (``defect``, the dynamics at the collocation points /
shooting nodes), the bound violation, and the stationarity of the Lagrangian with argos's
multipliers (``kkt``, over the variables that are not fixed). Where the objectives differ, both
solutions are examined: IPOPT is started again from argos's point and multipliers (warm start)
and from argos's point alone, argos from IPOPT's point (``initial_guess``); if each stays at the
other's solution, both are local optima of the same problem (it is nonconvex). ``path`` counts
the iterations through which the two solvers' iterates coincide (same objective to 1e-6), which
shows where the two implementations of the algorithm part.

Exits 1 if, on a case (a) problem, a solver does not end optimal, the objectives differ by more
than 0.1 % or argos's defects exceed 1e-8 (or the check of the objective fails).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Any, Optional

import casadi as ca
import numpy as np

# Not needed by ``--json --cases table`` (IPOPT alone) or by ``--cases table --argos-cli``.
try:
    import argos
    import argos.nlp
except ImportError:  # pragma: no cover - only without the argos package
    argos = None  # type: ignore[assignment]

METHODS = ("trapezoidal", "hermite-simpson", "multiple-shooting")
SHOOTING = "single-shooting"
OBJECTIVE_TOLERANCE = 1e-3  # relative, 0.1 %
DEFECT_TOLERANCE = 1e-8
SEGMENTS = 40
PI = math.pi
GOAL = [PI, 0.0, 0.0, 0.0]
NX, NU = 4, 2
NODE = NX + NU

# The model of two_link.rs: two uniform rods.
M = (1.0, 1.0)
L = (0.5, 0.5)
LC = (0.25, 0.25)
INERTIA = (1.0 * 0.5**2 / 12.0,) * 2
G = 9.81
U_MAX = 20.0
Q_WEIGHTS = (0.1, 0.01, 0.1, 0.1)  # (3-50)
R_WEIGHTS = (0.08, 0.08)
STATE_LB = [-1.5 * PI, -PI, -math.inf, -math.inf]  # (3-40)-(3-41)
STATE_UB = [1.5 * PI, PI, math.inf, math.inf]


def dynamics(x: Any, u: Any) -> list:
    """xdot = f(x, u) of (3-35), qddot = M^-1 (u - N)."""
    m1, m2 = M
    l1 = L[0]
    c1, c2 = LC
    i1, i2 = INERTIA
    q1, q2, w1, w2 = x[0], x[1], x[2], x[3]
    s2, co2 = ca.sin(q2), ca.cos(q2)
    b11 = 2 * m2 * l1 * c2 * co2 + (i1 + i2 + m1 * c1**2 + m2 * (l1**2 + c2**2))
    b12 = m2 * l1 * c2 * co2 + (i2 + m2 * c2**2)
    b22 = i2 + m2 * c2**2
    h = m2 * l1 * c2
    n1 = (
        -2 * h * s2 * w1 * w2
        - h * s2 * w2**2
        + G * ((m1 * c1 + m2 * l1) * ca.sin(q1) + m2 * c2 * ca.sin(q1 + q2))
    )
    n2 = h * s2 * w1**2 + G * m2 * c2 * ca.sin(q1 + q2)
    det = b11 * b22 - b12**2
    r1, r2 = u[0] - n1, u[1] - n2
    return [w1, w2, (b22 * r1 - b12 * r2) / det, (b11 * r2 - b12 * r1) / det]


def running_cost(x: Any, u: Any, tracking: bool) -> Any:
    """(3-37) u^T u, or (3-49) (x - x_F)^T Q (x - x_F) + u^T R u."""
    if not tracking:
        return u[0] ** 2 + u[1] ** 2
    c = R_WEIGHTS[0] * u[0] ** 2 + R_WEIGHTS[1] * u[1] ** 2
    for i in range(NX):
        c += Q_WEIGHTS[i] * (x[i] - GOAL[i]) ** 2
    return c


@dataclass(frozen=True)
class Case:
    """A problem: ``final_time`` None for T free in [1, 6] s (guess 4 s)."""

    group: str  # "a" or "b"
    method: str
    setup: int  # 1: (3-37) Integral, 2: (3-49) NodeSum
    final_time: Optional[float]

    @property
    def label(self) -> str:
        t = "T free" if self.final_time is None else f"T={self.final_time:g}"
        return f"({self.group}) setup {self.setup}, {t}"

    def argos_kwargs(self) -> dict:
        if self.final_time is None:
            return dict(setup=self.setup, free_time=True)
        if self.setup == 2 and self.final_time == 6.0:
            return dict(setup=2, free_time=False)
        return dict(setup=self.setup, final_time=self.final_time)


CASES_A = [Case("a", m, 1, 4.0) for m in METHODS]
CASES_B = [
    c
    for m in METHODS
    for c in (Case("b", m, 1, None), Case("b", m, 2, None), Case("b", m, 2, 6.0))
]


class Transcription:
    """ocp.rs's Transcription of the two-link swing-up, in CasADi SX."""

    def __init__(self, case: Case, segments: int = SEGMENTS):
        self.case = case
        self.method = case.method
        self.n = segments
        self.stride = 2 if self.method == "hermite-simpson" else 1
        self.points = self.stride * segments + 1
        self.free = case.final_time is None
        self.num_vars = self.points * NODE + int(self.free)
        self.tracking = case.setup == 2
        self.node_sum = case.setup == 2

    def bounds_and_guess(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lbx = np.empty(self.num_vars)
        ubx = np.empty(self.num_vars)
        x0 = np.zeros(self.num_vars)
        xi, xf = np.zeros(NX), np.array(GOAL)
        for p in range(self.points):
            o = p * NODE
            lbx[o : o + NX], ubx[o : o + NX] = STATE_LB, STATE_UB
            lbx[o + NX : o + NODE], ubx[o + NX : o + NODE] = -U_MAX, U_MAX
            x0[o : o + NX] = xi + p / (self.points - 1) * (xf - xi)
        lbx[:NX] = ubx[:NX] = xi
        o = (self.points - 1) * NODE
        lbx[o : o + NX] = ubx[o : o + NX] = xf
        if self.free:
            lbx[-1], ubx[-1], x0[-1] = 1.0, 6.0, 4.0
        return lbx, ubx, x0

    def functions(self, z: ca.SX) -> tuple[Any, ca.SX]:
        """(objective, constraints) of the decision vector z."""
        T: Any = z[-1] if self.free else self.case.final_time
        h = T / self.n
        xs = [z[p * NODE : p * NODE + NX] for p in range(self.points)]
        us = [z[p * NODE + NX : (p + 1) * NODE] for p in range(self.points)]
        last = self.points - 1
        # Objective.
        f: Any = 0
        for e in range(self.points):
            w = running_cost(xs[e], us[e], self.tracking)
            is_node = e % self.stride == 0
            if self.node_sum:
                if e > 0 and is_node:
                    f += w
                continue
            if self.method == "multiple-shooting":
                weight = 0.0 if e == last else 1.0
            elif self.method == "trapezoidal":
                weight = 0.5 if e in (0, last) else 1.0
            elif is_node:
                weight = 1 / 6 if e in (0, last) else 2 / 6
            else:
                weight = 4 / 6
            if weight:
                f += w * h * weight
        # Constraints, segment by segment.
        g = []
        fs = [ca.vertcat(*dynamics(xs[p], us[p])) for p in range(self.points)]
        for k in range(self.n):
            if self.method == "trapezoidal":
                a, b = k, k + 1
                g.append(xs[b] - xs[a] - h / 2 * (fs[a] + fs[b]))
            elif self.method == "hermite-simpson":
                a, m, b = 2 * k, 2 * k + 1, 2 * k + 2
                g.append(xs[b] - xs[a] - h / 6 * (fs[a] + 4 * fs[m] + fs[b]))
                g.append(xs[m] - (xs[a] + xs[b]) / 2 - h / 8 * (fs[a] - fs[b]))
            else:
                x, u = xs[k], us[k]

                def rhs(x: ca.SX) -> ca.SX:
                    return ca.vertcat(*dynamics(x, u))

                k1 = rhs(x)
                k2 = rhs(x + h / 2 * k1)
                k3 = rhs(x + h / 2 * k2)
                k4 = rhs(x + h * k3)
                g.append(xs[k + 1] - (x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)))
        return f, ca.vertcat(*g)


IPOPT_OPTIONS: dict[str, Any] = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-8,
    "ipopt.hessian_approximation": "exact",
    "print_time": False,
    "record_time": True,
}
# Starting IPOPT at a given primal-dual point and keeping it there if it is optimal.
WARM_OPTIONS: dict[str, Any] = {
    **IPOPT_OPTIONS,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-9,
}


@dataclass
class Problem:
    """A case transcribed in CasADi: the solvers and the functions for the checks."""

    case: Case
    tr: Transcription
    solver: ca.Function
    warm_solver: ca.Function
    fg: ca.Function  # z -> (f, g)
    grad_l: ca.Function  # (z, lam_g) -> grad_z (f + lam_g^T g)
    lbx: np.ndarray
    ubx: np.ndarray
    x0: np.ndarray

    @classmethod
    def build(cls, case: Case, segments: int = SEGMENTS) -> "Problem":
        tr = Transcription(case, segments)
        z = ca.SX.sym("z", tr.num_vars)
        f, g = tr.functions(z)
        lam = ca.SX.sym("lam", g.shape[0])
        nlp = {"x": z, "f": f, "g": g}
        name = f"two_link_{case.method.replace('-', '_')}_{case.setup}"
        lbx, ubx, x0 = tr.bounds_and_guess()
        return cls(
            case=case,
            tr=tr,
            solver=ca.nlpsol(name, "ipopt", nlp, IPOPT_OPTIONS),
            warm_solver=ca.nlpsol(name + "_warm", "ipopt", nlp, WARM_OPTIONS),
            fg=ca.Function(name + "_fg", [z], [f, g]),
            grad_l=ca.Function(name + "_gl", [z, lam], [ca.gradient(f + ca.dot(lam, g), z)]),
            lbx=lbx,
            ubx=ubx,
            x0=x0,
        )

    @property
    def num_constraints(self) -> int:
        return int(self.fg.size1_out(1))

    def solve(self, **start: Any) -> tuple[dict, dict, float]:
        """IPOPT from the transcription's guess (or ``start``): (solution, stats, wall [s])."""
        solver = self.warm_solver if "lam_g0" in start else self.solver
        args: dict[str, Any] = dict(lbx=self.lbx, ubx=self.ubx, lbg=0.0, ubg=0.0, x0=self.x0)
        args.update(start)
        t = time.perf_counter()
        sol = solver(**args)
        wall = time.perf_counter() - t
        return sol, solver.stats(), wall

    def evaluate(self, z: np.ndarray) -> tuple[float, float, float]:
        """(objective, max |defect|, bound violation) at z, in CasADi."""
        f, g = self.fg(z)
        g = np.asarray(g, float).ravel()
        viol = max(0.0, float(np.max(self.lbx - z)), float(np.max(z - self.ubx)))
        return float(f), float(np.max(np.abs(g))), viol

    def stationarity(
        self, z: np.ndarray, lam: np.ndarray, z_l: np.ndarray, z_u: np.ndarray
    ) -> float:
        """max |grad f + J^T lam - z_L + z_U| over the variables that are not fixed."""
        r = np.asarray(self.grad_l(z, lam), float).ravel() - z_l + z_u
        free = self.lbx < self.ubx
        return float(np.max(np.abs(r[free])))


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-12)


@dataclass
class Row:
    case: Case
    ipopt_f: float
    argos_f: float
    ipopt_status: str
    argos_status: str
    ipopt_iterations: int
    argos_iterations: int
    ipopt_time: float  # median t_wall_total [s]
    ipopt_wall: float  # median wall of the call [s]
    argos_time: float  # median solve_time [s]
    argos_wall: float
    ipopt_T: float
    argos_T: float
    # Where the time goes (median [s]): IPOPT in CasADi's functions (t_wall_nlp_*; of which the
    # Hessian), argos in the callbacks (its AD derivatives) and in the linear solver.
    ipopt_functions: float
    ipopt_hessian: float
    argos_callbacks: float
    argos_linear: float
    f_check: float  # |f_CasADi(z_argos) - J_argos| relative
    defect: float  # max |g_CasADi(z_argos)|
    bound_violation: float
    kkt: float  # stationarity at argos's primal-dual point, in CasADi
    ipopt_defect: float  # max |g| at IPOPT's solution
    # IPOPT started again from argos's solution (warm: with argos's multipliers).
    warm_f: float = math.nan
    warm_iterations: int = 0
    warm_status: str = ""
    warm_move: float = math.nan  # max |z_warm - z_argos|
    cold_f: float = math.nan
    cold_iterations: int = 0
    cold_status: str = ""
    distance: float = math.nan  # max |z_ipopt - z_argos|
    # argos started from IPOPT's solution (its primal point only).
    back_f: float = math.nan
    back_iterations: int = 0
    back_status: str = ""
    back_move: float = math.nan  # max |z_back - z_ipopt|
    # The iterations through which both solvers' iterates agree (same_path) and the step sizes
    # of the first iteration where they differ.
    same_path: int = 0
    ipopt_alpha: float = math.nan
    ipopt_alpha_dual: float = math.nan
    argos_alpha: float = math.nan

    @property
    def rel_diff(self) -> float:
        return _rel(self.argos_f, self.ipopt_f)

    @property
    def agree(self) -> bool:
        return self.rel_diff <= OBJECTIVE_TOLERANCE

    @property
    def speedup(self) -> float:
        return self.ipopt_time / self.argos_time

    @property
    def wall_speedup(self) -> float:
        return self.ipopt_wall / self.argos_wall

    @property
    def ok(self) -> bool:
        """The acceptance test of case (a)."""
        return (
            self.agree
            and self.ipopt_status == "Solve_Succeeded"
            and self.argos_status == "optimal"
            and self.defect < DEFECT_TOLERANCE
            and self.f_check <= 1e-9
        )

    def verdict(self) -> str:
        """Agreement, or what the disagreement is."""
        if self.ipopt_status != "Solve_Succeeded" or self.argos_status != "optimal":
            return f"status: IPOPT {self.ipopt_status}, argos {self.argos_status}"
        if self.agree:
            return "agree"
        better = "argos" if self.argos_f < self.ipopt_f else "IPOPT"
        ipopt_stays = (
            self.warm_status == "Solve_Succeeded" and _rel(self.warm_f, self.argos_f) < 1e-6
        ) or (self.cold_status == "Solve_Succeeded" and _rel(self.cold_f, self.argos_f) < 1e-6)
        argos_stays = self.back_status == "optimal" and _rel(self.back_f, self.ipopt_f) < 1e-6
        if ipopt_stays and argos_stays and self.defect < DEFECT_TOLERANCE and self.f_check < 1e-9:
            return (
                f"different local optima of the same problem (each solver restarted at the "
                f"other's solution stays there); lower J: {better}"
            )
        return (
            f"not explained by local optima: IPOPT from argos's point "
            f"{'stays' if ipopt_stays else 'leaves'}, argos from IPOPT's point "
            f"{'stays' if argos_stays else 'leaves'}; lower J: {better}"
        )

    def diagnosis(self) -> str:
        return (
            f"same iterates through iteration {self.same_path} of {self.ipopt_iterations} "
            f"(IPOPT) / {self.argos_iterations} (argos); at iteration {self.same_path + 1} the "
            f"iterates part (IPOPT steps alpha_pr "
            f"{self.ipopt_alpha:.3g}, alpha_du {self.ipopt_alpha_dual:.3g}; argos alpha "
            f"{self.argos_alpha:.3g}); "
            f"max |z_IPOPT - z_argos| = {self.distance:.3g}; IPOPT from argos's z and "
            f"multipliers: J = {self.warm_f:.7g}, {self.warm_iterations} it, {self.warm_status}, "
            f"moved {self.warm_move:.1e}; IPOPT from argos's z alone: J = {self.cold_f:.7g}, "
            f"{self.cold_iterations} it, {self.cold_status}; argos from IPOPT's z: "
            f"J = {self.back_f:.7g}, {self.back_iterations} it, {self.back_status}, moved "
            f"{self.back_move:.1e}"
        )


def compare_case(case: Case, repeats: int, segments: int = SEGMENTS) -> Row:
    p = Problem.build(case, segments)
    ip_time, ip_wall, ar_time, ar_wall = [], [], [], []
    ip_fun, ip_hess, ar_cb, ar_lin = [], [], [], []
    sol = stats = res = None
    for _ in range(repeats):
        sol, stats, wall = p.solve()
        ip_wall.append(wall)
        ip_time.append(stats["t_wall_total"])
        ip_fun.append(sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_")))
        ip_hess.append(stats["t_wall_nlp_hess_l"])
        t = time.perf_counter()
        res = argos.nlp.two_link(case.method, segments=segments, **case.argos_kwargs())
        ar_wall.append(time.perf_counter() - t)
        ar_time.append(res["solve_time"])
        ar_cb.append(res["callback_time"])
        ar_lin.append(res["linear_solver_time"])
    assert sol is not None and stats is not None and res is not None
    z_ip = np.asarray(sol["x"], float).ravel()
    z_ar = np.asarray(res["z"], float)
    if z_ar.shape != z_ip.shape:
        raise RuntimeError(
            f"{case}: argos has {z_ar.size} variables, the CasADi transcription {z_ip.size}"
        )
    f_cas, defect, viol = p.evaluate(z_ar)
    _, ip_defect, _ = p.evaluate(z_ip)
    row = Row(
        case=case,
        ipopt_f=float(sol["f"]),
        argos_f=float(res["objective"]),
        ipopt_status=stats["return_status"],
        argos_status=res["status"],
        ipopt_iterations=int(stats["iter_count"]),
        argos_iterations=int(res["iterations"]),
        ipopt_time=statistics.median(ip_time),
        ipopt_wall=statistics.median(ip_wall),
        argos_time=statistics.median(ar_time),
        argos_wall=statistics.median(ar_wall),
        ipopt_T=float(z_ip[-1]) if case.final_time is None else case.final_time,
        argos_T=float(res["final_time"]),
        ipopt_functions=statistics.median(ip_fun),
        ipopt_hessian=statistics.median(ip_hess),
        argos_callbacks=statistics.median(ar_cb),
        argos_linear=statistics.median(ar_lin),
        f_check=_rel(f_cas, float(res["objective"])),
        defect=defect,
        bound_violation=viol,
        kkt=p.stationarity(z_ar, res["lambda"], res["z_lower"], res["z_upper"]),
        ipopt_defect=ip_defect,
        distance=float(np.max(np.abs(z_ip - z_ar))),
    )
    row.same_path, row.ipopt_alpha, row.ipopt_alpha_dual, row.argos_alpha = same_path(stats, res)
    if not row.agree:
        # Is argos's point a local optimum of the CasADi problem too?
        lam_x = np.asarray(res["z_upper"]) - np.asarray(res["z_lower"])
        w, ws, _ = p.solve(x0=z_ar, lam_g0=res["lambda"], lam_x0=lam_x)
        row.warm_f, row.warm_iterations, row.warm_status = (
            float(w["f"]),
            int(ws["iter_count"]),
            ws["return_status"],
        )
        row.warm_move = float(np.max(np.abs(np.asarray(w["x"], float).ravel() - z_ar)))
        c, cs, _ = p.solve(x0=z_ar)
        row.cold_f, row.cold_iterations, row.cold_status = (
            float(c["f"]),
            int(cs["iter_count"]),
            cs["return_status"],
        )
        # And IPOPT's a local optimum of argos's problem?
        b = argos.nlp.two_link(
            case.method, segments=segments, initial_guess=z_ip, **case.argos_kwargs()
        )
        row.back_f, row.back_iterations, row.back_status = (
            float(b["objective"]),
            int(b["iterations"]),
            b["status"],
        )
        row.back_move = float(np.max(np.abs(np.asarray(b["z"]) - z_ip)))
    return row


def same_path(stats: dict, res: Any) -> tuple[int, float, float, float]:
    """Through which iteration both solvers' iterates agree (the objective to 1e-6 relative to
    max(1, |f|)), and IPOPT's primal and dual step sizes and argos's step size at the first
    that differs. IPOPT's iteration k is argos's log entry k - 1 (argos logs nothing for the
    starting point). (argos logs its dual infeasibility scaled by s_d, IPOPT unscaled, so only
    the objectives are compared.)"""
    it = stats["iterations"]
    ip_obj = np.asarray(it["obj"], float)
    ar_obj = np.asarray(res["log"]["objective"], float)
    last = min(ip_obj.size - 1, ar_obj.size)
    for k in range(1, last + 1):
        if abs(ip_obj[k] - ar_obj[k - 1]) > 1e-6 * max(1.0, abs(ip_obj[k])):
            return (
                k - 1,
                float(it["alpha_pr"][k]),
                float(it["alpha_du"][k]),
                float(res["log"]["alpha"][k - 1]),
            )
    return last, math.nan, math.nan, math.nan


@dataclass
class Result:
    rows: list[Row]
    repeats: int

    @property
    def rows_a(self) -> list[Row]:
        return [r for r in self.rows if r.case.group == "a"]

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.rows_a)

    def report(self) -> str:
        head = (
            f"{'method':<17} {'case':<20} {'IPOPT J':>12} {'argos J':>12} {'rel diff':>8} "
            f"{'it IP':>5} {'it ar':>5} {'IP t_wall':>9} {'IP wall':>8} {'ar solve':>8} "
            f"{'ar wall':>8} {'speedup':>7} {'wall sp':>7} {'T IPOPT':>7} {'T argos':>7} "
            f"{'defect':>7} {'IP def':>7} {'f chk':>7} {'kkt':>7} {'path':>4}"
        )
        lines = [
            f"argos {argos.__version__} vs IPOPT (CasADi {ca.CasadiMeta.version()}, SX, exact "
            f"Hessian), tol 1e-8, N = {SEGMENTS}, median of {self.repeats} solve(s); times in "
            f"ms; speedup = IPOPT t_wall_total / argos solve_time, wall sp = the Python calls'; "
            f"defect = max |g| of the CasADi transcription at argos's z (IP def: at IPOPT's); "
            f"f chk = |f_CasADi(z_argos) - J_argos| / J; kkt = stationarity in CasADi with "
            f"argos's multipliers; path = iterations with the same iterates (objective to 1e-6)",
            head,
            "-" * len(head),
        ]
        for r in self.rows:
            c = r.case
            lines.append(
                f"{c.method:<17} {c.label:<20} {r.ipopt_f:>12.7g} {r.argos_f:>12.7g} "
                f"{r.rel_diff:>8.1e} {r.ipopt_iterations:>5d} {r.argos_iterations:>5d} "
                f"{r.ipopt_time * 1e3:>9.2f} {r.ipopt_wall * 1e3:>8.2f} "
                f"{r.argos_time * 1e3:>8.2f} {r.argos_wall * 1e3:>8.2f} {r.speedup:>7.2f} "
                f"{r.wall_speedup:>7.2f} {r.ipopt_T:>7.4f} {r.argos_T:>7.4f} {r.defect:>7.1e} "
                f"{r.ipopt_defect:>7.1e} {r.f_check:>7.1e} {r.kkt:>7.1e} {r.same_path:>4d}"
            )
        lines.append("-" * len(head))
        lines.append(
            "time split, ms per solve (median): IPOPT = CasADi functions (of which Hessian) + "
            "the rest (IPOPT, MUMPS); argos = callbacks (AD) + linear solver + the rest; "
            "per iteration"
        )
        for r in self.rows:
            c = r.case
            ip_rest = r.ipopt_time - r.ipopt_functions
            ar_rest = r.argos_time - r.argos_callbacks - r.argos_linear
            lines.append(
                f"{c.method:<17} {c.label:<20} IPOPT {r.ipopt_functions * 1e3:7.2f} "
                f"({r.ipopt_hessian * 1e3:6.2f}) + {ip_rest * 1e3:7.2f}, "
                f"{r.ipopt_time / max(r.ipopt_iterations, 1) * 1e3:5.2f}/it; "
                f"argos {r.argos_callbacks * 1e3:7.2f} + {r.argos_linear * 1e3:6.2f} + "
                f"{ar_rest * 1e3:7.2f}, {r.argos_time / max(r.argos_iterations, 1) * 1e3:5.2f}/it"
            )
        lines.append("-" * len(head))
        for r in self.rows:
            c = r.case
            lines.append(f"{c.method:<17} {c.label:<20} {r.verdict()}")
            if not r.agree:
                lines.append(f"{'':<38} {r.diagnosis()}")
        a = self.rows_a
        if a:
            lines.append(
                f"case (a): {sum(r.ok for r in a)}/{len(a)} pass (objective within 0.1 %, "
                f"defects < 1e-8); speedup (solver times) "
                + ", ".join(f"{r.case.method} {r.speedup:.2f}x" for r in a)
                + f"; target >= 10x: {'met' if all(r.speedup >= 10 for r in a) else 'not met'}"
            )
        return "\n".join(lines)


def compare(
    repeats: int = 5, groups: str = "ab", methods: tuple[str, ...] = METHODS
) -> Result:
    cases = [c for c in CASES_A + CASES_B if c.group in groups and c.method in methods]
    return Result([compare_case(c, repeats) for c in cases], repeats)


class ShootingTranscription:
    """single_shooting.rs's RK4 single shooting of the swing-up with a fixed final time, in
    CasADi SX: variables [u_0, ..., u_{N-1}], the states x_{k+1} = RK4(x_k, u_k, h) from
    x_0 = 0 eliminated; constraints x_N = x_F (4 rows) and then, for k = 1 .. N-1, the bounds
    (3-40)-(3-41) of q1 and q2 at x_k as inequality rows; objective ``Integral`` the rectangle
    rule h sum_{k<N} w(x_k, u_k), ``NodeSum`` sum_{k=1..N} w(x_k, u_k) with u_N = 0 (the point of
    the control box nearest 0); start u = 0."""

    def __init__(self, case: Case, segments: int = SEGMENTS):
        if case.final_time is None:
            raise ValueError("single shooting is transcribed here with a fixed final time only")
        self.case = case
        self.n = segments
        self.num_vars = segments * NU
        self.tracking = case.setup == 2
        self.node_sum = case.setup == 2

    def bounds_and_guess(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (
            np.full(self.num_vars, -U_MAX),
            np.full(self.num_vars, U_MAX),
            np.zeros(self.num_vars),
        )

    def constraint_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lbg, ubg = list(GOAL), list(GOAL)
        for _ in range(1, self.n):
            lbg += STATE_LB[:2]
            ubg += STATE_UB[:2]
        return np.array(lbg), np.array(ubg)

    def functions(self, z: ca.SX) -> tuple[Any, ca.SX]:
        assert self.case.final_time is not None
        h = self.case.final_time / self.n
        x: Any = ca.SX.zeros(NX)
        xs, f = [x], 0
        for k in range(self.n):
            u = z[k * NU : (k + 1) * NU]
            if not self.node_sum:
                f += h * running_cost(x, u, self.tracking)

            def rhs(x: ca.SX, u: ca.SX = u) -> ca.SX:
                return ca.vertcat(*dynamics(x, u))

            k1 = rhs(x)
            k2 = rhs(x + h / 2 * k1)
            k3 = rhs(x + h / 2 * k2)
            k4 = rhs(x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            xs.append(x)
        if self.node_sum:
            # sum_{k=1..N} w(x_k, u_k): u_k is a variable for k < N, 0 at N.
            for k in range(1, self.n + 1):
                u = z[k * NU : (k + 1) * NU] if k < self.n else ca.SX.zeros(NU)
                f += running_cost(xs[k], u, self.tracking)
        g = [xs[self.n]] + [xs[k][:2] for k in range(1, self.n)]
        return f, ca.vertcat(*g)


# The rows of `argos two-link --table`: Tables 3-2 (setup 1, T free in [1, 6] s) and 3-3 (setup 2, T free
# and T = 6 s), and single shooting on the short fixed horizons it can solve (setup 1 T = 1 s,
# setup 2 T = 1.5 s).
CASES_TABLE = [
    c
    for m in METHODS
    for c in (Case("t", m, 1, None), Case("t", m, 2, None), Case("t", m, 2, 6.0))
] + [Case("t", SHOOTING, 1, 1.0), Case("t", SHOOTING, 2, 1.5)]


def ipopt_case(
    case: Case, repeats: int, segments: int = SEGMENTS, with_solution: bool = False
) -> dict[str, Any]:
    """IPOPT alone on ``case`` (no argos): status, iterations, median t_wall_total and wall
    time [s] over ``repeats`` solves (1 for single shooting, whose solves take seconds),
    objective, the largest violation of a constraint or bound, the final time, and with
    ``with_solution`` the decision vector ``z``."""
    shooting = case.method == SHOOTING
    tr: Any = ShootingTranscription(case, segments) if shooting else Transcription(case, segments)
    z = ca.SX.sym("z", tr.num_vars)
    f, g = tr.functions(z)
    name = f"table_{case.method.replace('-', '_')}_{case.setup}"
    solver = ca.nlpsol(name, "ipopt", {"x": z, "f": f, "g": g}, IPOPT_OPTIONS)
    lbx, ubx, x0 = tr.bounds_and_guess()
    if shooting:
        lbg, ubg = tr.constraint_bounds()
    else:
        lbg = ubg = np.zeros(g.shape[0])
    times, walls = [], []
    sol: Any = None
    stats: dict = {}
    for _ in range(1 if shooting else max(repeats, 1)):
        t = time.perf_counter()
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        walls.append(time.perf_counter() - t)
        stats = solver.stats()
        times.append(stats["t_wall_total"])
    zs = np.asarray(sol["x"], float).ravel()
    gs = np.asarray(sol["g"], float).ravel()
    violation = max(
        0.0,
        float(np.max(lbx - zs, initial=0.0)),
        float(np.max(zs - ubx, initial=0.0)),
        float(np.max(lbg - gs, initial=0.0)),
        float(np.max(gs - ubg, initial=0.0)),
    )
    if case.final_time is None:
        final_time = float(zs[-1])
    else:
        final_time = float(case.final_time)
    row = {
        "method": case.method,
        "setup": case.setup,
        "final_time_setting": "free" if case.final_time is None else case.final_time,
        "segments": segments,
        "status": stats["return_status"],
        "success": bool(stats["success"]),
        "iterations": int(stats["iter_count"]),
        "solve_time": statistics.median(times),
        "wall_time": statistics.median(walls),
        "objective": float(sol["f"]),
        "max_constraint_violation": violation,
        "final_time": final_time,
    }
    if with_solution:
        row["z"] = zs.tolist()
    return row


def table_json(repeats: int, with_solutions: bool = False) -> dict[str, Any]:
    """IPOPT on the rows of `argos two-link --table`, as one JSON-able dict: ``solver``,
    ``repeats`` and one row per case of ``CASES_TABLE`` (see :func:`ipopt_case`)."""
    return {
        "solver": f"IPOPT via CasADi {ca.CasadiMeta.version()} (SX, exact Hessian, tol 1e-8)",
        "repeats": repeats,
        "rows": [ipopt_case(c, repeats, with_solution=with_solutions) for c in CASES_TABLE],
    }


TableKey = tuple[str, int, Optional[float]]  # method, setup, fixed T (None: free)


def _key(case: Case) -> TableKey:
    return (case.method, case.setup, case.final_time)


def argos_table_rows(argos_cli: Optional[str] = None) -> dict[TableKey, dict[str, Any]]:
    """argos on the rows of ``CASES_TABLE``: status, iterations, solve time [s], objective,
    largest violation and final time, by (method, setup, fixed T or None). From
    ``argos_cli two-link --table --json`` if given, else from ``argos.nlp.two_link``."""
    rows: dict[TableKey, dict[str, Any]] = {}
    if argos_cli:
        out = subprocess.run(
            [*shlex.split(argos_cli), "two-link", "--table", "--json"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for r in json.loads(out)["rows"]:
            p, a = r["problem"], r["argos"]
            fixed = p["final_time"].get("Fixed")
            rows[(p["method"], int(p["setup"]), None if fixed is None else float(fixed))] = {
                k: a[k]
                for k in (
                    "status",
                    "iterations",
                    "solve_time",
                    "objective",
                    "max_constraint_violation",
                    "final_time",
                )
            }
        return rows
    if argos is None:
        raise RuntimeError(
            "argos runs through its Python package (bash scripts/test.sh) or --argos-cli"
        )
    for case in CASES_TABLE:
        res = argos.nlp.two_link(case.method, segments=SEGMENTS, **case.argos_kwargs())
        rows[_key(case)] = {
            "status": res["status"],
            "iterations": int(res["iterations"]),
            "solve_time": float(res["solve_time"]),
            "objective": float(res["objective"]),
            "max_constraint_violation": float(res["max_violation"]),
            "final_time": float(res["final_time"]),
        }
    return rows


@dataclass
class TableRow:
    """One row of the side-by-side table: the case, argos's and IPOPT's numbers."""

    case: Case
    argos: dict[str, Any]
    ipopt: dict[str, Any]

    @property
    def rel_diff(self) -> float:
        return _rel(self.argos["objective"], self.ipopt["objective"])

    @property
    def lower(self) -> bool:
        """argos ended at a lower local optimum than IPOPT's (the problems are nonconvex)."""
        return self.argos["objective"] < self.ipopt["objective"] * (1.0 - OBJECTIVE_TOLERANCE)

    @property
    def ok(self) -> bool:
        return (
            self.argos["status"] == "optimal"
            and self.ipopt["success"]
            and (self.rel_diff <= OBJECTIVE_TOLERANCE or self.lower)
        )


def table_compare(repeats: int, argos_cli: Optional[str] = None) -> list[TableRow]:
    """argos (:func:`argos_table_rows`) beside IPOPT (:func:`ipopt_case`) on every row of
    ``CASES_TABLE``."""
    ours = argos_table_rows(argos_cli)
    missing = [c for c in CASES_TABLE if _key(c) not in ours]
    if missing:
        raise RuntimeError(f"argos gave no result for {missing}")
    return [TableRow(c, ours[_key(c)], ipopt_case(c, repeats)) for c in CASES_TABLE]


def table_report(rows: list[TableRow], repeats: int) -> str:
    """The side-by-side table as text, with a verdict line."""
    cols = f"{'it':>5} {'time ms':>9} {'J':>12} {'viol':>8} {'T s':>7}"
    head = f"{'table':<5} {'method':<17} {'case':<14} | {cols} | {cols} | {'dJ rel':>8}"

    def columns(c: dict[str, Any]) -> str:
        return (
            f"{c['iterations']:>5d} {c['solve_time'] * 1e3:>9.2f} {c['objective']:>12.6f} "
            f"{c['max_constraint_violation']:>8.1e} {c['final_time']:>7.4f}"
        )

    lines = [
        f"two-link swing-up, Tables 3-2 and 3-3 (N = {SEGMENTS}): argos (interior point, exact "
        f"Hessian) beside IPOPT via CasADi {ca.CasadiMeta.version()} (SX, exact Hessian, tol "
        f"1e-8) on the identical transcriptions; IPOPT's time: median t_wall_total of {repeats} "
        f"solve(s) (single shooting: 1)",
        f"{'':<39} | {'argos':<45} | {'CasADi+IPOPT':<45} |",
        head,
        "-" * len(head),
    ]
    for r in rows:
        c = r.case
        table = "3-2" if c.setup == 1 else "3-3"
        t = "T free" if c.final_time is None else f"T = {c.final_time:g} s"
        lines.append(
            f"{table:<5} {c.method:<17} {t:<14} | {columns(r.argos)} | {columns(r.ipopt)} | "
            f"{r.rel_diff:>8.1e}"
        )
    lines.append("-" * len(head))
    failed = [
        f"{r.case.method} setup {r.case.setup} ({r.argos['status']}, {r.ipopt['status']})"
        for r in rows
        if r.argos["status"] != "optimal" or not r.ipopt["success"]
    ]
    if failed:
        lines.append("not converged: " + "; ".join(failed))
    def name(r: TableRow) -> str:
        return f"{r.case.method} setup {r.case.setup} T {r.case.final_time or 'free'}"

    lower = [name(r) for r in rows if r.rel_diff > OBJECTIVE_TOLERANCE and r.lower]
    higher = [name(r) for r in rows if r.rel_diff > OBJECTIVE_TOLERANCE and not r.lower]
    lines.append(
        "every objective agrees with IPOPT's within 0.1 % or is lower"
        if not higher
        else "objectives above IPOPT's by more than 0.1 % (different local optima of the "
        "nonconvex problem, see docs/solver.md): " + "; ".join(higher)
    )
    if lower:
        lines.append(
            "argos at a lower local optimum than IPOPT's (docs/solver.md): " + "; ".join(lower)
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="solves per problem and solver")
    ap.add_argument(
        "--cases",
        default="ab",
        help="'a', 'b' or 'ab' (default); 'table': the rows of `argos two-link --table`, argos "
        "beside IPOPT (with --json: IPOPT alone)",
    )
    ap.add_argument("--method", action="append", choices=METHODS, help="(default: all)")
    ap.add_argument(
        "--json", action="store_true", help="print IPOPT's rows as JSON (only with --cases table)"
    )
    ap.add_argument(
        "--argos-cli",
        metavar="CMD",
        help="with --cases table: argos's rows from `CMD two-link --table --json` (e.g. "
        "target/release/argos) instead of the Python package",
    )
    args = ap.parse_args(argv)
    if args.json:
        if args.cases != "table":
            ap.error("--json goes with --cases table")
        print(json.dumps(table_json(args.repeats)))
        return 0
    if args.cases == "table":
        if argos is None and not args.argos_cli:
            ap.error("argos runs through its Python package (bash scripts/test.sh) or --argos-cli")
        rows = table_compare(args.repeats, args.argos_cli)
        print(table_report(rows, args.repeats))
        return 0 if all(r.ok for r in rows) else 1
    if argos is None:
        ap.error("the comparison needs the argos Python package (bash scripts/test.sh)")
    res = compare(args.repeats, args.cases, tuple(args.method or METHODS))
    print(res.report())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
