"""The force-distribution QP of thesis 4.3.8, (4-40)-(4-43): argos (Clarabel, from Rust) against
an active-set reference (qpOASES or DAQP through CasADi), built here independently.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/force_qp_vs_casadi.py --draws 10000 --seed 0

The reference QP, over the forces x of the stance feet only (argos axes: x forward, y left,
z up; force then torque about the CoM):

    minimise   (A x - b)^T S (A x - b) + x^T W x,   A = [I ...; [r_i]x ...]
    subject to F_min <= F_z,i <= F_max,  |F_x,i| <= mu F_z,i,  |F_y,i| <= mu F_z,i

with S = diag(1, 1, 1, 20, 20, 5), W = 1e-5 I, F_min = 2 N, F_max = 3 m g (m from
`argos.RobotModel`), mu = 0.8. Draws: stance sets (all four legs, both diagonal pairs, the four
three-leg sets), contact points around the nominal stance of framework 2 (from argos's
kinematics) jittered by a few cm, wrenches around [0, 0, m g, 0, 0, 0] spread so that about a
third of the reference solutions have an active bound or friction constraint.

Per draw the error is max_k |f_argos,k - f_ref,k| / max(1 N, |f_ref|_inf) over the twelve force
components; a draw passes at <= 1e-4. Reported: worst error, passes, the active fraction, and
the median time per solver call of each (both through Python, so the per-call binding overhead
is in both figures; the reference's timing excludes building its matrices in NumPy). Exits 1 if
any draw fails.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

import argos

LEGS = ("FL", "FR", "RL", "RR")
S = np.array([1.0, 1.0, 1.0, 20.0, 20.0, 5.0])
W = 1e-5
MU = 0.8
F_MIN = 2.0
TOLERANCE = 1e-4
# A constraint of the reference solution counts as active within this slack [N].
ACTIVE_SLACK = 1e-6

# Standard deviations of the wrench draws (F_x, F_y, F_z [N], T_x, T_y, T_z [N m]): with these
# about a third of the reference solutions have an active constraint (most on three- and
# four-leg stances; a diagonal pair can produce every wrench but a torque about its diagonal).
WRENCH_SPREAD = (80.0, 80.0, 90.0, 22.0, 22.0, 11.0)
# Contact points: nominal +- this, uniform per coordinate [m].
CONTACT_JITTER = 0.03

STANCE_SETS = (
    ((True, True, True, True), 0.35),
    ((True, False, False, True), 0.2),  # FL + RR
    ((False, True, True, False), 0.2),  # FR + RL
    ((False, True, True, True), 0.0625),
    ((True, False, True, True), 0.0625),
    ((True, True, False, True), 0.0625),
    ((True, True, True, False), 0.0625),
)


@contextlib.contextmanager
def _quiet_stdout():
    """Silences file descriptor 1 (qpOASES prints its licence banner from C++)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def nominal_contacts(model: argos.RobotModel) -> np.ndarray:
    """Contact points of framework 2's nominal stance (Table 4-3) relative to the CoM, trunk
    level [m], shape (4, 3): the foot centres minus the foot radius in z."""
    q0 = argos.ForceDistributionController(vx=0.0, model=model).initial_joint_angles()
    feet = model.foot_positions_body(q0)
    com = model.com_body(q0)
    radius = np.array([model.leg(n).foot_radius for n in LEGS])
    return feet - com - np.outer(radius, [0.0, 0.0, 1.0])


class Reference:
    """The QP (4-40)-(4-43) in CasADi, one conic solver per stance size (the sparsity of its
    Hessian and constraint matrix depends only on the number of stance legs)."""

    def __init__(self, f_max: float, solver: str = "qpoases"):
        self.f_max = f_max
        self.solver = solver
        self._solvers: dict[int, ca.Function] = {}

    def _conic(self, n: int) -> ca.Function:
        if n not in self._solvers:
            nx = 3 * n
            h = ca.Sparsity.dense(nx, nx)
            a = ca.Sparsity.dense(4 * n, nx)
            opts: dict = {"error_on_fail": False}
            if self.solver == "qpoases":
                opts["printLevel"] = "none"
            with _quiet_stdout():
                conic = ca.conic("force_qp", self.solver, {"h": h, "a": a}, opts)
                conic(h=np.eye(nx), g=np.zeros(nx), a=np.zeros((4 * n, nx)))
            self._solvers[n] = conic
        return self._solvers[n]

    def matrices(self, stance, r: np.ndarray, wrench: np.ndarray):
        """H, g, A_c, bounds of 0.5 x^T H x + g^T x, lba <= A_c x <= uba, lbx <= x <= ubx."""
        legs = [i for i in range(4) if stance[i]]
        n = len(legs)
        a = np.zeros((6, 3 * n))
        for k, leg in enumerate(legs):
            a[0:3, 3 * k : 3 * k + 3] = np.eye(3)
            a[3:6, 3 * k : 3 * k + 3] = skew(r[leg])
        sa = S[:, None] * a
        hess = 2.0 * (a.T @ sa + W * np.eye(3 * n))
        grad = -2.0 * sa.T @ wrench
        # Friction pyramid: +-F_x - mu F_z <= 0, +-F_y - mu F_z <= 0.
        ac = np.zeros((4 * n, 3 * n))
        for k in range(n):
            for j, (axis, sign) in enumerate(((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))):
                ac[4 * k + j, 3 * k + axis] = sign
                ac[4 * k + j, 3 * k + 2] = -MU
        lbx = np.tile([-np.inf, -np.inf, F_MIN], n)
        ubx = np.tile([np.inf, np.inf, self.f_max], n)
        lba = np.full(4 * n, -np.inf)
        uba = np.zeros(4 * n)
        return legs, dict(h=hess, g=grad, a=ac, lbx=lbx, ubx=ubx, lba=lba, uba=uba)

    def solve(self, stance, r, wrench):
        """(forces (4, 3), success, call time [s], active)."""
        legs, args = self.matrices(stance, r, wrench)
        conic = self._conic(len(legs))
        t0 = time.perf_counter()
        sol = conic(**args)
        elapsed = time.perf_counter() - t0
        ok = conic.stats()["success"]
        x = np.asarray(sol["x"]).ravel()
        forces = np.zeros((4, 3))
        for k, leg in enumerate(legs):
            forces[leg] = x[3 * k : 3 * k + 3]
        return forces, ok, elapsed, self.active(stance, forces)

    def active(self, stance, forces) -> bool:
        """Whether a bound or friction constraint holds with equality (within ACTIVE_SLACK)."""
        for i in range(4):
            if not stance[i]:
                continue
            fx, fy, fz = forces[i]
            slacks = (fz - F_MIN, self.f_max - fz, MU * fz - abs(fx), MU * fz - abs(fy))
            if min(slacks) <= ACTIVE_SLACK:
                return True
        return False


@dataclass
class Draw:
    stance: tuple
    r: np.ndarray
    wrench: np.ndarray


@dataclass
class Result:
    draws: int
    passed: int
    worst_error: float
    worst_draw: int
    active: int
    argos_unsolved: int
    reference_failed: int
    argos_median_us: float
    reference_median_us: float
    errors: np.ndarray = field(repr=False)
    failures: list = field(default_factory=list, repr=False)
    # stance set -> (draws, active draws, passing draws)
    by_stance: dict = field(default_factory=dict, repr=False)

    @property
    def active_fraction(self) -> float:
        return self.active / self.draws

    @property
    def ok(self) -> bool:
        return self.passed == self.draws and self.reference_failed == 0

    def report(self) -> str:
        ratio = self.reference_median_us / self.argos_median_us
        lines = [
            f"force QP (4-40)-(4-43): argos (Clarabel) vs CasADi reference, {self.draws} draws",
            f"agreement: {self.passed}/{self.draws} within {TOLERANCE:g} relative; worst "
            f"{self.worst_error:.3e} (draw {self.worst_draw})",
            f"active constraints (reference solution): {self.active}/{self.draws} "
            f"= {100 * self.active_fraction:.1f}%",
            f"argos unsolved: {self.argos_unsolved}; reference failures: {self.reference_failed}",
            "by stance set (FL FR RL RR): draws, active, passing",
        ]
        for stance, (n, act, ok) in self.by_stance.items():
            legs = " ".join(name for name, s in zip(LEGS, stance) if s)
            lines.append(f"  {legs:<12} {n:>6} {act:>6} {ok:>6}")
        lines += [
            f"median time per call (through Python): argos {self.argos_median_us:.1f} us, "
            f"reference {self.reference_median_us:.1f} us; reference / argos = {ratio:.2f}",
        ]
        return "\n".join(lines)


def random_draws(model: argos.RobotModel, n: int, seed: int) -> list[Draw]:
    rng = np.random.default_rng(seed)
    r0 = nominal_contacts(model)
    weight = model.total_mass * argos.GRAVITY
    sets = [s for s, _ in STANCE_SETS]
    p = np.array([w for _, w in STANCE_SETS])
    choice = rng.choice(len(sets), size=n, p=p / p.sum())
    draws = []
    for k in range(n):
        r = r0 + rng.uniform(-CONTACT_JITTER, CONTACT_JITTER, size=(4, 3))
        wrench = np.array([0.0, 0.0, weight, 0.0, 0.0, 0.0]) + rng.normal(0.0, WRENCH_SPREAD)
        draws.append(Draw(sets[choice[k]], r, wrench))
    return draws


def compare(draws: int = 10_000, seed: int = 0, solver: str = "qpoases") -> Result:
    model = argos.RobotModel.argos()
    qp = argos.ForceDistribution(model=model)
    ref = Reference(qp.f_max, solver)
    cases = random_draws(model, draws, seed)
    errors = np.zeros(draws)
    t_argos = np.zeros(draws)
    t_ref = np.zeros(draws)
    active = unsolved = ref_failed = 0
    failures = []
    by_stance = {s: (0, 0, 0) for s, _ in STANCE_SETS}
    for k, d in enumerate(cases):
        stance = list(d.stance)
        t0 = time.perf_counter()
        f_a, solved, _ = qp.solve(stance, d.r, d.wrench)
        t_argos[k] = time.perf_counter() - t0
        f_r, ok, t_ref[k], act = ref.solve(stance, d.r, d.wrench)
        unsolved += not solved
        ref_failed += not ok
        active += act
        errors[k] = np.max(np.abs(f_a - f_r)) / max(1.0, np.max(np.abs(f_r)))
        n_s, a_s, p_s = by_stance.get(d.stance, (0, 0, 0))
        by_stance[d.stance] = (n_s + 1, a_s + act, p_s + (errors[k] <= TOLERANCE))
        if errors[k] > TOLERANCE or not ok:
            failures.append(
                dict(
                    draw=k,
                    stance=d.stance,
                    r=d.r,
                    wrench=d.wrench,
                    argos=f_a,
                    argos_solved=solved,
                    reference=f_r,
                    reference_ok=ok,
                    error=errors[k],
                    objective_argos=qp.objective(stance, d.r, d.wrench, f_a),
                    objective_reference=qp.objective(stance, d.r, d.wrench, f_r),
                    active=act,
                )
            )
    worst = int(np.argmax(errors))
    return Result(
        draws=draws,
        passed=int(np.sum(errors <= TOLERANCE)),
        worst_error=float(errors[worst]),
        worst_draw=worst,
        active=active,
        argos_unsolved=unsolved,
        reference_failed=ref_failed,
        argos_median_us=float(np.median(t_argos) * 1e6),
        reference_median_us=float(np.median(t_ref) * 1e6),
        errors=errors,
        failures=failures,
        by_stance=by_stance,
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--draws", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--solver", choices=("qpoases", "daqp"), default="qpoases")
    ap.add_argument("--show", type=int, default=5, help="failing draws to print")
    args = ap.parse_args(argv)
    res = compare(args.draws, args.seed, args.solver)
    print(f"reference: {args.solver} through CasADi {ca.CasadiMeta.version()}")
    print(res.report())
    np.set_printoptions(precision=6, suppress=False, linewidth=120)
    for f in res.failures[: args.show]:
        print(f"\nfailing draw {f['draw']}: stance {f['stance']}, error {f['error']:.3e}, "
              f"active {f['active']}, argos solved {f['argos_solved']}, "
              f"reference ok {f['reference_ok']}")
        print(f"  r =\n{f['r']}\n  wrench = {f['wrench']}")
        print(f"  argos =\n{f['argos']}\n  reference =\n{f['reference']}")
        print(f"  objective argos {f['objective_argos']:.9e}, "
              f"reference {f['objective_reference']:.9e}")
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
