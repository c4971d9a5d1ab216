"""The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F): argos
(``argos.optimize``: the transcription and its derivatives in Rust, argos's interior point)
against CasADi+IPOPT on the identical NLP, written here again in CasADi SX from
crates/argos-to/src/trot/{mod.rs,schedule.rs,plan.rs}, independently of argos's code.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/trot_vs_casadi.py --repeats 3
    .venv/bin/python benches/reference/trot_vs_casadi.py --vx 0.4 --steps 4 --json

The NLP, as argos's (``TrotSetup::appendix_f``), argos axes (x forward, y left, z up):

- schedule: ``steps`` trot cycles of 2 swing + 2 double segments of h = 0.3 s (swing 2, double
  support 1: a cycle of 6 h); FL and RR swing first, after one double-support segment; N
  segments, 2N + 1 collocation points every h/2 (Hermite-Simpson, separated form);
- variables, argos's layout exactly: the 12 states [r, rdot, theta, omega] of every point,
  point-major; then per leg (FL, FR, RL, RR), for each of its phases in time order: a stance's
  foot position (x, y) (z is the terrain's: no slip by construction) followed by its forces
  (f_x, f_y, f_z) at the stance's points without its touch-down and lift-off points (those
  are kept at the horizon's ends); then the leg's free swing points (x, y, z), point by point
  (argos's stance positions and forces are variables of the stance, not Appendix F's
  per-point copies tied by equality constraints);
- dynamics (4-52)-(4-53), (2-29): rdot = v, vdot = sum f / m - g e_z, thetadot = E(theta)
  omega (ZYX, world omega), omegadot = I^-1 (sum (p - r) x f - omega x I omega), with
  Appendix F's m = 52.96 kg and inertia mapped to argos axes; per segment 12 rows (4-58)
  x_b - x_a - h/6 (F_a + 4 F_m + F_b) then 12 rows (4-59) x_m - (x_a + x_b)/2 - h/8 (F_a - F_b);
- foot box (4-60)-(4-61) at every point and leg: p - r (or R(theta)^T (p - r) with
  ``--rotate-foot-box``) within Table 4-6's offsets around the nominal foot; the friction
  pyramid (4-65) |f_x|, |f_y| <= 0.8 f_z; with a step terrain, the swing points above it;
  with ``--force-continuity`` the C1 rows f_{p-2} - 4 f_{p-1} + 6 f_p - 4 f_{p+1} + f_{p+2} = 0
  at inner stance nodes;
- bounds: the first state fixed (origin, z = 0.9231, v_x = target), |v_z| <= 0.3, z within
  0.9231 +- 0.05 (on a step terrain: z minus the terrain height under the CoM, as constraint
  rows after all others), v_x <= 0 at the last point, 0 <= f_z <= 3 m g, f_z >= 200 N at the
  last point for the legs in stance there, swing z >= 0 on flat ground;
- objective (4-50) by Simpson's rule (weights h/6 (1, 4, 2, ..., 4, 1)) of
  (x - x_ref)^T Q (x - x_ref) + R sum f_z^2, Q = 1 but 1e-4 on z and 0 on v_x, R = 1e-3,
  x_ref = (v_x t, 0, 0.9231 + terrain(v_x t), 0, ...);
- initial guess: Appendix F's (the initial state with x and z on the reference, stance feet
  under their nominal positions at the stance's mid time, swing heights 0.1, 0.2, 0.1 m,
  f_z 200 N at the ends of a stance and 300 N inside).

The mean planned v_x is computed here from each solver's points as Appendix F does: the
mean of v_x of the cubic Hermite interpolant (4-72) of the states at 1000 instants of
linspace(0, T).

IPOPT: exact Hessian (CasADi SX derivatives, its fastest mode), tol 1e-8, its defaults
otherwise (MUMPS, monotone barrier; ``--bound-mult-init mu-based`` gives both solvers IPOPT's
mu-based bound multipliers: 18/19/17 iterations instead of 24/25/23 for IPOPT, and the same
for argos; IPOPT's adaptive barrier was slower than its monotone one in every run measured, so
``--barrier adaptive`` changes argos's strategy only). Its time is ``t_wall_total`` from
CasADi's stats (the
solver object is built once per problem, outside the timing); argos's is ``solve_time``
(building the NLP excluded). Median over ``--repeats`` solves. Ratio = IPOPT / argos (> 1:
argos faster).

Checks at argos's solution, in the CasADi formulation (argos's plan mapped onto this layout):
the objective must equal argos's (``f chk``), the largest constraint and bound violation
(``viol``), and the distance of the two solutions per group of variables (``d``: states,
stance foot positions, swing points, forces). The swing points enter neither the objective nor
the dynamics (a swing foot carries no force), only the foot box and z >= 0, so the optimum is
not unique in them and the two solvers may end at different swing points with the same J.
Nor is it unique in the tangential forces: f_x and f_y carry no weight in (4-50), and a force
change of +c at the nodes of a stance and -c/2 at its midpoints leaves every Hermite-Simpson
row unchanged (h/6 (c - 4 c/2 + c) = 0 in (4-58), c - c = 0 in (4-59)), so the two solvers'
f_x may differ by ~100 N in this node/midpoint pattern at the same J (``--force-continuity``
removes the mode: the C1 rows see it).
Where the objectives differ by more than 0.1 %, IPOPT is started again from argos's solution:
if it stays there, argos's point is a local optimum of this problem too.

Exits 1 if a solver does not end optimal, the objectives differ by more than 0.1 % or argos's
solution violates the CasADi constraints by more than 1e-6.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field
from typing import Any, Optional

import casadi as ca
import numpy as np

import argos

OBJECTIVE_TOLERANCE = 1e-3  # relative, 0.1 %
VIOLATION_TOLERANCE = 1e-6
VELOCITIES = (0.2, 0.4, 0.6)
SCALING_STEPS = (4, 8, 16)
# Table 4-7 of the thesis: commanded -> mean planned v_x [m/s].
THESIS_TABLE_4_7 = {0.2: 0.19, 0.4: 0.39, 0.6: 0.57}

# Appendix F's problem in argos axes (TrotSetup::appendix_f).
MASS = 52.96
G = 9.81
# Thesis [3.7223 0.6859 0; 0.6859 8.1901 0; 0 0 8.8015] (x, y up, z right) -> argos axes
# [Ixx -Ixz Ixy; . Izz -Iyz; . . Iyy].
INERTIA = np.array([[3.7223, 0.0, 0.6859], [0.0, 8.8015, 0.0], [0.6859, 0.0, 8.1901]])
COM_HEIGHT = 0.9231
NOMINAL_FEET = np.array(
    [
        [0.42, 0.23, -COM_HEIGHT],
        [0.42, -0.23, -COM_HEIGHT],
        [-0.44, 0.23, -COM_HEIGHT],
        [-0.44, -0.23, -COM_HEIGHT],
    ]
)
# Table 4-6: x +-0.4, vertical +-0.05, lateral inner 0.03 / outer 0.2.
_LEFT_LO, _LEFT_HI = [-0.4, -0.03, -0.05], [0.4, 0.2, 0.05]
_RIGHT_LO, _RIGHT_HI = [-0.4, -0.2, -0.05], [0.4, 0.03, 0.05]
BOX_LOWER = np.array([_LEFT_LO, _RIGHT_LO, _LEFT_LO, _RIGHT_LO])
BOX_UPPER = np.array([_LEFT_HI, _RIGHT_HI, _LEFT_HI, _RIGHT_HI])
FRICTION = 0.8
MAX_NORMAL_FORCE = 3.0 * MASS * G
FINAL_NORMAL_FORCE = 200.0
MAX_VERTICAL_SPEED = 0.3
HEIGHT_BAND = 0.05
Q = np.ones(12)
Q[2] = 1e-4  # z
Q[3] = 0.0  # v_x
R_WEIGHT = 1e-3
# Legs that start in stance and swing second (Appendix F's C0 = [0, 1, 1, 0]).
FIRST_IN_STANCE = (False, True, True, False)
LEGS = ("FL", "FR", "RL", "RR")
VX, VZ, Z = 3, 5, 2
DISTANCE_GROUPS = ("states", "stance", "swing", "forces")


@dataclass(frozen=True)
class Case:
    """One problem: the target velocity, the schedule and the options."""

    vx: float = 0.4
    steps: int = 4
    h: float = 0.3
    swing: int = 2
    double: int = 1
    rotate_foot_box: bool = False
    force_continuity: bool = False
    # None (flat) or (x_step, height, width) [m].
    step: Optional[tuple[float, float, float]] = None
    # argos's barrier strategy; IPOPT keeps its fastest, monotone (its adaptive strategy took
    # 23-37 iterations on the flat trot against 23-25 and was slower in every run measured).
    barrier: str = "monotone"
    # Both solvers' bound multipliers at the start (IPOPT's bound_mult_init_method): "constant"
    # (1, IPOPT's default) or "mu-based" (mu_init / gap).
    bound_mult_init: str = "constant"

    @property
    def label(self) -> str:
        extra = []
        if self.rotate_foot_box:
            extra.append("rot box")
        if self.force_continuity:
            extra.append("C1")
        if self.step is not None:
            extra.append(f"step {self.step[1]:+g} m at x={self.step[0]:g}")
        if self.barrier != "monotone":
            extra.append(f"argos {self.barrier}")
        if self.bound_mult_init != "constant":
            extra.append(self.bound_mult_init)
        tail = (", " + ", ".join(extra)) if extra else ""
        return f"vx={self.vx:g}, {self.steps} steps{tail}"

    def argos_kwargs(self) -> dict[str, Any]:
        kw: dict[str, Any] = dict(
            steps=self.steps,
            h=self.h,
            swing_segments=self.swing,
            double_support_segments=self.double,
            rotate_foot_box=self.rotate_foot_box,
            force_continuity=self.force_continuity,
            barrier=self.barrier,
            bound_mult_init=self.bound_mult_init,
        )
        if self.step is not None:
            x, height, width = self.step
            kw["terrain"] = {"kind": "step", "x": x, "height": height, "width": width}
        return kw


Spans = list[list[tuple[bool, int, int]]]


def trot_spans(steps: int, swing: int, double: int) -> tuple[int, Spans]:
    """ContactSchedule::trot: N and per leg its phases (contact, first segment, end segment)."""
    cycle = 2 * swing + 2 * double
    n = steps * cycle
    legs = []
    for first_in_stance in FIRST_IN_STANCE:
        start = 2 * double + swing if first_in_stance else double
        spans: list[tuple[bool, int, int]] = []
        t = 0
        for c in range(steps):
            s = c * cycle + start
            if s > t:
                spans.append((True, t, s))
            spans.append((False, s, s + swing))
            t = s + swing
        if n > t:
            spans.append((True, t, n))
        legs.append(spans)
    return n, legs


class Layout:
    """The variables of argos's TrotProblem: which indices hold what."""

    def __init__(self, case: Case):
        self.case = case
        self.n_seg, self.spans = trot_spans(case.steps, case.swing, case.double)
        self.points = 2 * self.n_seg + 1
        np_ = self.points
        nxt = 12 * np_

        def alloc(k: int) -> list[int]:
            nonlocal nxt
            v = list(range(nxt, nxt + k))
            nxt += k
            return v

        # feet[p][leg] = ("stance", [ix, iy]) or ("free", [ix, iy, iz]).
        self.feet: list[list[Any]] = [[None] * 4 for _ in range(np_)]
        self.forces: list[list[Optional[list[int]]]] = [[None] * 4 for _ in range(np_)]
        for leg in range(4):
            for contact, first, end in self.spans[leg]:
                a, b = 2 * first, 2 * end
                if contact:
                    v = alloc(2)
                    for p in range(a, b + 1):
                        self.feet[p][leg] = ("stance", v)
                    lo = a + 1 if first > 0 else a
                    hi = b - 1 if end < self.n_seg else b
                    for p in range(lo, hi + 1):
                        self.forces[p][leg] = alloc(3)
            for p in range(np_):
                if self.feet[p][leg] is None:
                    self.feet[p][leg] = ("free", alloc(3))
        self.num_vars = nxt

    def t(self, p: int) -> float:
        return p * self.case.h / 2.0

    def z_from_plan(self, plan: Any) -> np.ndarray:
        """argos's solution (``argos.TrotPlan``) as a decision vector of this layout."""
        z = np.full(self.num_vars, np.nan)
        states, feet, forces = plan.states, plan.feet, plan.forces
        z[: 12 * self.points] = states.ravel()
        for p in range(self.points):
            for leg in range(4):
                kind, v = self.feet[p][leg]
                z[v] = feet[p, leg, : len(v)]
                if self.forces[p][leg] is not None:
                    z[self.forces[p][leg]] = forces[p, leg]
        assert not np.isnan(z).any(), "a variable of the layout has no value in argos's plan"
        return z


def terrain_height(case: Case, x: Any) -> Any:
    """z = height / (1 + exp(-(x - x_step) / width)), 0 on flat ground."""
    if case.step is None:
        return 0.0
    xs, height, width = case.step
    return height / (1.0 + ca.exp(-(x - xs) / width))


def euler_rate_matrix(th: Any) -> Any:
    """E(theta) of (2-29) for ZYX angles [roll, pitch, yaw] and world omega."""
    cp, sp = ca.cos(th[1]), ca.sin(th[1])
    cy, sy = ca.cos(th[2]), ca.sin(th[2])
    return ca.vertcat(
        ca.horzcat(cy / cp, sy / cp, 0),
        ca.horzcat(-sy, cy, 0),
        ca.horzcat(cy * sp / cp, sy * sp / cp, 1),
    )


def rotation(th: Any) -> Any:
    """R = Rz(yaw) Ry(pitch) Rx(roll), body -> world."""
    cr, sr = ca.cos(th[0]), ca.sin(th[0])
    cp, sp = ca.cos(th[1]), ca.sin(th[1])
    cy, sy = ca.cos(th[2]), ca.sin(th[2])
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cr, -sr), ca.horzcat(0, sr, cr))
    ry = ca.vertcat(ca.horzcat(cp, 0, sp), ca.horzcat(0, 1, 0), ca.horzcat(-sp, 0, cp))
    rz = ca.vertcat(ca.horzcat(cy, -sy, 0), ca.horzcat(sy, cy, 0), ca.horzcat(0, 0, 1))
    return ca.mtimes([rz, ry, rx])


class Transcription:
    """The NLP in CasADi SX on argos's layout."""

    def __init__(self, case: Case):
        self.case = case
        self.lay = Layout(case)
        lay = self.lay
        n = lay.num_vars
        self.z = ca.SX.sym("z", n)
        z = self.z
        np_ = lay.points
        h = case.h
        self.states = [z[12 * p : 12 * p + 12] for p in range(np_)]

        def foot(p: int, leg: int) -> Any:
            kind, v = lay.feet[p][leg]
            if kind == "stance":
                return ca.vertcat(z[v[0]], z[v[1]], terrain_height(case, z[v[0]]))
            return z[v]

        def force(p: int, leg: int) -> Any:
            f = lay.forces[p][leg]
            return None if f is None else z[f]

        self.foot, self.force = foot, force
        i_inv = np.linalg.inv(INERTIA)

        def rhs(p: int) -> Any:
            x = self.states[p]
            r, v, th, w = x[0:3], x[3:6], x[6:9], x[9:12]
            f_sum = ca.DM([0.0, 0.0, -MASS * G])
            tau = ca.DM.zeros(3)
            for leg in range(4):
                f = force(p, leg)
                if f is not None:
                    f_sum = f_sum + f
                    tau = tau + ca.cross(foot(p, leg) - r, f)
            wdot = ca.mtimes(i_inv, tau - ca.cross(w, ca.mtimes(INERTIA, w)))
            return ca.vertcat(v, f_sum / MASS, ca.mtimes(euler_rate_matrix(th), w), wdot)

        self.rhs = [rhs(p) for p in range(np_)]

        g: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []

        def add(expr: Any, lo: Any, hi: Any) -> None:
            k = expr.shape[0]
            g.append(expr)
            lbg.extend(np.broadcast_to(lo, (k,)).tolist())
            ubg.extend(np.broadcast_to(hi, (k,)).tolist())

        # Dynamics: per segment the 12 rows (4-58), then the 12 rows (4-59).
        for k in range(lay.n_seg):
            a, m, b = 2 * k, 2 * k + 1, 2 * k + 2
            xa, xm, xb = self.states[a], self.states[m], self.states[b]
            fa, fm, fb = self.rhs[a], self.rhs[m], self.rhs[b]
            add(xb - xa - h / 6 * (fa + 4 * fm + fb), 0.0, 0.0)
            add(xm - (xa + xb) / 2 - h / 8 * (fa - fb), 0.0, 0.0)
        # Foot box (4-60).
        for p in range(np_):
            x = self.states[p]
            for leg in range(4):
                d = foot(p, leg) - x[0:3]
                if case.rotate_foot_box:
                    d = ca.mtimes(rotation(x[6:9]).T, d)
                add(d, NOMINAL_FEET[leg] + BOX_LOWER[leg], NOMINAL_FEET[leg] + BOX_UPPER[leg])
        # Friction pyramid (4-65).
        for p in range(np_):
            for leg in range(4):
                f = force(p, leg)
                if f is not None:
                    mu = FRICTION
                    add(
                        ca.vertcat(
                            f[0] - mu * f[2], -f[0] - mu * f[2], f[1] - mu * f[2], -f[1] - mu * f[2]
                        ),
                        -math.inf,
                        0.0,
                    )
        # Swing points above a non-flat terrain.
        if case.step is not None:
            for p in range(np_):
                for leg in range(4):
                    kind, v = lay.feet[p][leg]
                    if kind == "free":
                        add(z[v[2]] - terrain_height(case, z[v[0]]), 0.0, math.inf)
        # C1 force continuity at inner stance nodes.
        if case.force_continuity:
            for p in range(2, np_ - 2, 2):
                for leg in range(4):
                    fp = lay.feet[p][leg]
                    if lay.forces[p][leg] is None or fp[0] != "stance":
                        continue
                    if lay.feet[p - 2][leg] != fp or lay.feet[p + 2][leg] != fp:
                        continue
                    fs = [force(j, leg) for j in range(p - 2, p + 3)]
                    fs = [ca.DM.zeros(3) if f is None else f for f in fs]
                    add(fs[0] - 4 * fs[1] + 6 * fs[2] - 4 * fs[3] + fs[4], 0.0, 0.0)
        # On non-flat terrain the CoM height band is relative to the terrain under the CoM.
        if case.step is not None:
            for p in range(np_):
                x = self.states[p]
                add(
                    x[2] - terrain_height(case, x[0]),
                    COM_HEIGHT - HEIGHT_BAND,
                    COM_HEIGHT + HEIGHT_BAND,
                )
        self.g = ca.vertcat(*g)
        self.lbg = np.array(lbg)
        self.ubg = np.array(ubg)

        # Objective (4-50), Simpson's rule.
        f_obj: Any = 0
        for p in range(np_):
            w = h / 6 * (1.0 if p in (0, np_ - 1) else (4.0 if p % 2 == 1 else 2.0))
            ref = self.reference(p)
            x = self.states[p]
            for i in range(12):
                if Q[i] != 0.0:
                    f_obj += w * Q[i] * (x[i] - ref[i]) ** 2
            for leg in range(4):
                f = force(p, leg)
                if f is not None:
                    f_obj += w * R_WEIGHT * f[2] ** 2
        self.f = f_obj
        self.lbx, self.ubx, self.x0 = self.bounds_and_guess()

    def reference(self, p: int) -> np.ndarray:
        """x on the line at v_x, the nominal height above the terrain there, the rest 0."""
        r = np.zeros(12)
        r[0] = self.case.vx * self.lay.t(p)
        r[Z] = COM_HEIGHT + float(terrain_height(self.case, r[0]))
        return r

    def initial_state(self) -> np.ndarray:
        x = np.zeros(12)
        x[Z] = COM_HEIGHT
        x[VX] = self.case.vx
        return x

    def bounds_and_guess(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lay, case = self.lay, self.case
        n, np_ = lay.num_vars, lay.points
        lbx, ubx, x0 = np.full(n, -math.inf), np.full(n, math.inf), np.zeros(n)
        init = self.initial_state()
        for p in range(np_):
            o = 12 * p
            x0[o : o + 12] = init
            x0[o], x0[o + Z] = self.reference(p)[0], self.reference(p)[Z]
            lbx[o + VZ], ubx[o + VZ] = -MAX_VERTICAL_SPEED, MAX_VERTICAL_SPEED
            if case.step is None:
                lbx[o + Z], ubx[o + Z] = COM_HEIGHT - HEIGHT_BAND, COM_HEIGHT + HEIGHT_BAND
        lbx[:12] = ubx[:12] = init
        ubx[12 * (np_ - 1) + VX] = 0.0
        t_end = lay.n_seg * case.h
        for leg in range(4):
            nom = NOMINAL_FEET[leg]
            for contact, first, end in lay.spans[leg]:
                a, b = 2 * first, 2 * end
                if contact:
                    _, (ix, iy) = lay.feet[a][leg]
                    t_mid = 0.5 * (lay.t(a) + lay.t(b))
                    x0[ix], x0[iy] = case.vx * t_mid + nom[0], nom[1]
                else:
                    for p in range(a, b + 1):
                        kind, v = lay.feet[p][leg]
                        if kind != "free":
                            continue
                        u = (p - a) / (b - a)
                        x0[v[0]] = case.vx * min(lay.t(p), t_end) + nom[0]
                        x0[v[1]] = nom[1]
                        x0[v[2]] = 0.4 * min(u, 1.0 - u)
                        if case.step is None:
                            lbx[v[2]] = 0.0
            ends_in_stance = any(c and e == lay.n_seg for c, _, e in lay.spans[leg])
            for p in range(np_):
                f = lay.forces[p][leg]
                if f is None:
                    continue
                lbx[f[2]], ubx[f[2]] = 0.0, MAX_NORMAL_FORCE
                inner = (
                    lay.forces[max(p - 1, 0)][leg] is not None
                    and p + 1 < np_
                    and lay.forces[p + 1][leg] is not None
                )
                x0[f[2]] = 300.0 if inner else 200.0
                if p == np_ - 1 and ends_in_stance:
                    lbx[f[2]] = FINAL_NORMAL_FORCE
        return lbx, ubx, x0


IPOPT_OPTIONS: dict[str, Any] = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-8,
    "ipopt.hessian_approximation": "exact",
    "print_time": False,
    "record_time": True,
}


@dataclass
class Problem:
    """A case in CasADi: the solver and the functions for the checks."""

    case: Case
    tr: Transcription
    solver: ca.Function
    fg: ca.Function  # z -> (f, g)
    rhs: ca.Function  # z -> the SRBD right-hand side at the points, (2N + 1) x 12
    build_time: float

    @classmethod
    def build(cls, case: Case) -> "Problem":
        t = time.perf_counter()
        tr = Transcription(case)
        nlp = {"x": tr.z, "f": tr.f, "g": tr.g}
        solver = ca.nlpsol(
            "trot",
            "ipopt",
            nlp,
            {**IPOPT_OPTIONS, "ipopt.bound_mult_init_method": case.bound_mult_init},
        )
        fg = ca.Function("trot_fg", [tr.z], [tr.f, tr.g])
        rhs = ca.Function("trot_rhs", [tr.z], [ca.horzcat(*tr.rhs).T])
        return cls(case, tr, solver, fg, rhs, time.perf_counter() - t)

    @property
    def num_constraints(self) -> int:
        return int(self.tr.g.shape[0])

    def solve(self, x0: Optional[np.ndarray] = None) -> tuple[np.ndarray, float, dict]:
        tr = self.tr
        sol = self.solver(
            x0=tr.x0 if x0 is None else x0, lbx=tr.lbx, ubx=tr.ubx, lbg=tr.lbg, ubg=tr.ubg
        )
        return np.asarray(sol["x"], float).ravel(), float(sol["f"]), self.solver.stats()

    def evaluate(self, z: np.ndarray) -> tuple[float, float]:
        """(objective, largest violation of a constraint or bound) at z."""
        f, g = self.fg(z)
        g = np.asarray(g, float).ravel()
        tr = self.tr
        viol = max(
            0.0,
            float(np.max(tr.lbg - g)),
            float(np.max(g - tr.ubg)),
            float(np.max(tr.lbx - z)),
            float(np.max(z - tr.ubx)),
        )
        return float(f), viol

    def mean_vx(self, z: np.ndarray, samples: int = 1000) -> float:
        """Mean v_x of the cubic Hermite interpolant (4-72) over linspace(0, T, samples)."""
        lay = self.tr.lay
        h = self.case.h
        x = z[: 12 * lay.points].reshape(lay.points, 12)
        f = np.asarray(self.rhs(z), float)
        t = np.linspace(0.0, lay.n_seg * h, samples)
        k = np.minimum(np.floor(t / h).astype(int), lay.n_seg - 1)
        tau = t - k * h
        x0, x1 = x[2 * k, VX], x[2 * k + 2, VX]
        f0, f1 = f[2 * k, VX], f[2 * k + 2, VX]
        a = (2 * (x0 - x1) + h * (f0 + f1)) / h**3
        b = -(3 * (x0 - x1) + h * (2 * f0 + f1)) / h**2
        return float(np.mean(x0 + tau * (f0 + tau * (b + tau * a))))

    def groups(self) -> dict[str, np.ndarray]:
        """Indices of the states, stance foot positions, swing points and forces."""
        lay = self.tr.lay
        stance, swing, forces = set(), set(), set()
        for p in range(lay.points):
            for leg in range(4):
                kind, v = lay.feet[p][leg]
                (stance if kind == "stance" else swing).update(v)
                if lay.forces[p][leg] is not None:
                    forces.update(lay.forces[p][leg])
        return {
            "states": np.arange(12 * lay.points),
            "stance": np.array(sorted(stance), dtype=int),
            "swing": np.array(sorted(swing), dtype=int),
            "forces": np.array(sorted(forces), dtype=int),
        }

    def distance(self, z1: np.ndarray, z2: np.ndarray) -> dict[str, float]:
        """max |z1 - z2| per group: states [m, m/s, rad, rad/s], stance foot positions [m], swing
        points [m], forces [N]."""
        return {
            k: float(np.max(np.abs(z1[i] - z2[i]))) if i.size else 0.0
            for k, i in self.groups().items()
        }


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-12)


@dataclass
class Row:
    case: Case
    num_variables: int
    num_constraints: int
    ipopt_f: float
    argos_f: float
    ipopt_status: str
    argos_status: str
    ipopt_iterations: int
    argos_iterations: int
    ipopt_time: float  # median t_wall_total [s]
    argos_time: float  # median solve_time [s]
    ipopt_wall: float  # median wall of the Python call [s]
    argos_wall: float  # median wall of argos.optimize (builds the NLP too) [s]
    ipopt_mean_vx: float
    argos_mean_vx: float
    argos_reported_mean_vx: float  # argos's own mean_vx (the same formula in Rust)
    f_check: float  # |f_CasADi(z_argos) - J_argos| / J
    argos_violation: float  # in the CasADi formulation
    ipopt_violation: float
    # max |z_IPOPT - z_argos| per group (states, stance, swing, forces [N]).
    distance: dict[str, float]
    casadi_build_time: float
    # IPOPT started from argos's solution (only where the objectives differ).
    restart_f: float = math.nan
    restart_iterations: int = 0
    restart_status: str = ""
    restart_move: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def rel_diff(self) -> float:
        return _rel(self.argos_f, self.ipopt_f)

    @property
    def agree(self) -> bool:
        return self.rel_diff <= OBJECTIVE_TOLERANCE

    @property
    def ratio(self) -> float:
        return self.ipopt_time / self.argos_time

    @property
    def ok(self) -> bool:
        return (
            self.agree
            and self.ipopt_status == "Solve_Succeeded"
            and self.argos_status == "optimal"
            and self.argos_violation <= VIOLATION_TOLERANCE
            and self.f_check <= 1e-9
        )

    def verdict(self) -> str:
        if self.ipopt_status != "Solve_Succeeded" or self.argos_status != "optimal":
            return f"status: IPOPT {self.ipopt_status}, argos {self.argos_status}"
        if self.f_check > 1e-9:
            return (
                f"formulation mismatch: CasADi's objective at argos's point differs from argos's "
                f"by {self.f_check:.1e} (relative)"
            )
        if self.argos_violation > VIOLATION_TOLERANCE:
            return (
                f"formulation mismatch: argos's solution violates the CasADi constraints by "
                f"{self.argos_violation:.1e}"
            )
        if self.agree:
            return "agree"
        better = "argos" if self.argos_f < self.ipopt_f else "IPOPT"
        stays = (
            self.restart_status == "Solve_Succeeded" and _rel(self.restart_f, self.argos_f) < 1e-6
        )
        return (
            f"objectives differ by {self.rel_diff:.2%}; IPOPT from argos's point "
            f"{'stays (argos found another local optimum)' if stays else 'leaves'} "
            f"(J = {self.restart_f:.9g}, {self.restart_iterations} it); lower J: {better}"
        )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["case"] = asdict(self.case)
        d.update(
            label=self.case.label,
            rel_diff=self.rel_diff,
            agree=self.agree,
            ratio=self.ratio,
            ok=self.ok,
            verdict=self.verdict(),
        )
        return d


def compare_case(case: Case, repeats: int = 1) -> Row:
    p = Problem.build(case)
    ip_t, ip_wall, ar_t, ar_wall = [], [], [], []
    z_ip = f_ip = stats = plan = None
    for _ in range(repeats):
        t = time.perf_counter()
        z_ip, f_ip, stats = p.solve()
        ip_wall.append(time.perf_counter() - t)
        ip_t.append(stats["t_wall_total"])
        t = time.perf_counter()
        plan = argos.optimize(case.vx, **case.argos_kwargs())
        ar_wall.append(time.perf_counter() - t)
        ar_t.append(plan.solve_time)
    assert z_ip is not None and f_ip is not None and stats is not None and plan is not None
    lay = p.tr.lay
    if plan.num_variables != lay.num_vars or plan.num_constraints != p.num_constraints:
        raise RuntimeError(
            f"{case.label}: argos has {plan.num_variables} variables and {plan.num_constraints} "
            f"constraints, the CasADi transcription {lay.num_vars} and {p.num_constraints}"
        )
    z_ar = lay.z_from_plan(plan)
    f_cas, viol = p.evaluate(z_ar)
    _, ip_viol = p.evaluate(z_ip)
    row = Row(
        case=case,
        num_variables=lay.num_vars,
        num_constraints=p.num_constraints,
        ipopt_f=f_ip,
        argos_f=plan.objective,
        ipopt_status=stats["return_status"],
        argos_status=plan.status,
        ipopt_iterations=int(stats["iter_count"]),
        argos_iterations=plan.iterations,
        ipopt_time=statistics.median(ip_t),
        argos_time=statistics.median(ar_t),
        ipopt_wall=statistics.median(ip_wall),
        argos_wall=statistics.median(ar_wall),
        ipopt_mean_vx=p.mean_vx(z_ip),
        argos_mean_vx=p.mean_vx(z_ar),
        argos_reported_mean_vx=plan.mean_vx,
        f_check=_rel(f_cas, plan.objective),
        argos_violation=viol,
        ipopt_violation=ip_viol,
        distance=p.distance(z_ip, z_ar),
        casadi_build_time=p.build_time,
    )
    if not row.agree:
        z_re, f_re, st_re = p.solve(x0=z_ar)
        row.restart_f = f_re
        row.restart_iterations = int(st_re["iter_count"])
        row.restart_status = st_re["return_status"]
        row.restart_move = p.distance(z_re, z_ar)
    return row


@dataclass
class Result:
    velocity_rows: list[Row]
    scaling_rows: list[Row]
    repeats: int

    @property
    def rows(self) -> list[Row]:
        return self.velocity_rows + self.scaling_rows

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.rows)

    def report(self) -> str:
        head = (
            f"{'case':<24} {'vars':>5} {'cons':>5} {'IPOPT J':>13} {'argos J':>13} "
            f"{'rel diff':>8} {'it IP':>5} {'it ar':>5} {'IPOPT ms':>9} {'argos ms':>9} "
            f"{'IP/ar':>6} {'vx IPOPT':>8} {'vx argos':>8} {'f chk':>7} {'viol':>7} "
            f"{'d state':>7} {'d stnc':>7} {'d swing':>7} {'d f [N]':>7}"
        )
        lines = [
            f"argos {argos.__version__} vs IPOPT (CasADi {ca.CasadiMeta.version()}, SX, exact "
            f"Hessian), tol 1e-8, the same NLP and initial guess, median of {self.repeats} "
            f"solve(s); times = IPOPT t_wall_total / argos solve_time; IP/ar = their ratio; "
            f"vx = mean planned v_x (1000 samples of the (4-72) interpolant); f chk = "
            f"|f_CasADi(z_argos) - J_argos| / J; viol = largest CasADi constraint or bound "
            f"violation at argos's point; d = max |z_IPOPT - z_argos| over the states, the stance "
            f"foot positions [m], the swing points [m] and the forces [N]",
            head,
            "-" * len(head),
        ]

        def line(r: Row) -> str:
            return (
                f"{r.case.label:<24} {r.num_variables:>5d} {r.num_constraints:>5d} "
                f"{r.ipopt_f:>13.7f} {r.argos_f:>13.7f} {r.rel_diff:>8.1e} "
                f"{r.ipopt_iterations:>5d} {r.argos_iterations:>5d} {r.ipopt_time * 1e3:>9.1f} "
                f"{r.argos_time * 1e3:>9.1f} {r.ratio:>6.2f} {r.ipopt_mean_vx:>8.4f} "
                f"{r.argos_mean_vx:>8.4f} {r.f_check:>7.1e} {r.argos_violation:>7.1e} "
                + " ".join(f"{r.distance[k]:>7.1e}" for k in DISTANCE_GROUPS)
            )

        if self.velocity_rows:
            lines.append("Table 4-7: mean planned v_x (thesis: 0.19, 0.39, 0.57 m/s)")
            lines.extend(line(r) for r in self.velocity_rows)
        if self.scaling_rows:
            vx = self.scaling_rows[0].case.vx
            lines.append(f"scaling with the horizon (same h), v_x = {vx:g}")
            lines.extend(line(r) for r in self.scaling_rows)
        lines.append("-" * len(head))
        for r in self.rows:
            lines.append(f"{r.case.label:<24} {r.verdict()}")
        lines.append(
            f"{sum(r.ok for r in self.rows)}/{len(self.rows)} agree (objective within 0.1 %, "
            f"both optimal, argos's point feasible in CasADi)"
        )
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps(
            {
                "argos_version": argos.__version__,
                "casadi_version": ca.CasadiMeta.version(),
                "repeats": self.repeats,
                "objective_tolerance": OBJECTIVE_TOLERANCE,
                "velocities": [r.to_dict() for r in self.velocity_rows],
                "scaling": [r.to_dict() for r in self.scaling_rows],
                "ok": self.ok,
            },
            indent=2,
        )


def compare(
    velocities: tuple[float, ...] = VELOCITIES,
    scaling_steps: tuple[int, ...] = SCALING_STEPS,
    scaling_vx: float = 0.4,
    repeats: int = 1,
    **options: Any,
) -> Result:
    """The Table 4-7 rows (4 steps) and the scaling rows (``scaling_steps`` at ``scaling_vx``;
    a 4-step scaling row at a velocity of the first table is not solved again)."""
    vel = [compare_case(Case(vx=v, **options), repeats) for v in velocities]
    scaling = []
    for s in scaling_steps:
        case = Case(vx=scaling_vx, steps=s, **options)
        same = [r for r in vel if r.case == case]
        scaling.append(same[0] if same else compare_case(case, repeats))
    return Result(vel, scaling, repeats)


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3, help="solves per problem and solver")
    ap.add_argument(
        "--vx", type=float, action="append", help="target velocities (default 0.2, 0.4, 0.6)"
    )
    ap.add_argument(
        "--steps",
        type=int,
        action="append",
        help="trot cycles of the scaling table (default 4, 8, 16; 0: no scaling table)",
    )
    ap.add_argument("--rotate-foot-box", action="store_true")
    ap.add_argument("--force-continuity", action="store_true")
    ap.add_argument(
        "--step",
        type=float,
        nargs=3,
        metavar=("X", "HEIGHT", "WIDTH"),
        help="a smoothed step terrain instead of flat ground [m]",
    )
    ap.add_argument(
        "--barrier",
        choices=("monotone", "adaptive"),
        default="monotone",
        help="argos's barrier strategy (IPOPT always runs monotone, its fastest here)",
    )
    ap.add_argument(
        "--bound-mult-init",
        choices=("constant", "mu-based"),
        default="constant",
        help="both solvers' bound multipliers at the start (IPOPT's bound_mult_init_method)",
    )
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    args = ap.parse_args(argv)
    steps = tuple(s for s in (args.steps or SCALING_STEPS) if s > 0)
    res = compare(
        tuple(args.vx or VELOCITIES),
        steps,
        repeats=args.repeats,
        rotate_foot_box=args.rotate_foot_box,
        force_continuity=args.force_continuity,
        step=tuple(args.step) if args.step else None,
        barrier=args.barrier,
        bound_mult_init=args.bound_mult_init,
    )
    print(res.to_json() if args.json else res.report())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
