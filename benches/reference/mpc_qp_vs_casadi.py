"""The convex MPC's QP: argos's Riccati interior point (``argos.OcpQp``) against the QP solvers
of CasADi (PyPI) on the identical problems, in one process.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/mpc_qp_vs_casadi.py --seconds 2

The problems are real: ``argos.MpcController`` trots Argos at 1 m/s in ``argos.Sim``, stepped
from Python, and every MPC update after the first second hands its QP (``ctrl.qp``: 10 steps of
30 ms, 12 states, 12 foot forces, 24 inequalities per step) to every solver:

- argos: ``argos.OcpQp(qp.stages, qp.x0, tol=1e-8).solve()`` (the stage-structured interface
  from Python; cold: controls zero, states rolled out), 1e-8 on its scaled residuals;
- CasADi's ``conic`` on ``qp.stacked()`` (z = x_1 ... x_N, u_0 ... u_{N-1}; dynamics as
  equality rows, the friction pyramids and force bounds as inequalities): qpOASES (active set,
  sparse input), OSQP (ADMM, eps 1e-8 and polishing so that it reaches the same accuracy), HPIPM
  (a Riccati-based interior point, the structure argos exploits: given the stage layout
  x_0, u_0, x_1, ... with x_0 fixed by bounds; mode "balance", residuals 1e-6: at 1e-8 it stops
  at its 100-iteration limit on these problems), each timed around the solver call alone (its
  matrices are built in NumPy/CasADi beforehand, which favours the references).

Per problem the error is max |u_ref - u_argos| in newtons over all steps and feet; a problem
passes at <= 1e-4 m g (0.05 N). Reported: the worst error per solver, the median and p99 time per call and
the ratio to argos's median. Exits 1 if any solver that ran disagrees.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time

import casadi as ca
import numpy as np

import argos


@contextlib.contextmanager
def quiet():
    """Silences file descriptor 1 (qpOASES and OSQP print banners from C)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)


def recorded_qps(seconds: float) -> list:
    """The MPC's QPs of `seconds` of a 1 m/s trot after 1 s of start-up."""
    ctrl = argos.MpcController(vx=1.0)
    sim = argos.Sim()
    sim.reset_standing(ctrl.initial_joint_angles())
    obs = sim.observe()
    qps = []
    period = ctrl.params["mpc"]["update_period"]
    t_next = 1.0
    while obs["t"] < 1.0 + seconds:
        cmd = ctrl.update(obs["t"], obs)
        if obs["t"] >= t_next - 1e-9:
            mpc_qp = ctrl.qp
            qps.append(argos.OcpQp(mpc_qp.stages, mpc_qp.x0, tol=1e-8))
            t_next += period
        obs = sim.step(**cmd)
    return qps


def stacked_conic(qp, solver: str, opts: dict):
    """CasADi's conic for `qp.stacked()`: variables z, constraints [A; G] with the dynamics as
    equalities."""
    s = qp.stacked()
    a = np.vstack([s["A"], s["G"]])
    lba = np.concatenate([s["b"], np.full(len(s["h"]), -np.inf)])
    uba = np.concatenate([s["b"], s["h"]])
    h = ca.sparsify(ca.DM(s["P"]))
    a_dm = ca.sparsify(ca.DM(a))
    f = ca.conic("f", solver, {"h": h.sparsity(), "a": a_dm.sparsity()}, opts)
    args = {"h": h, "g": ca.DM(s["q"]), "a": a_dm, "lba": ca.DM(lba), "uba": ca.DM(uba)}
    n_states = s["A"].shape[0]
    return f, args, lambda z: np.asarray(z).ravel()[n_states:]


def hpipm_conic(qp):
    """CasADi's HPIPM on the problem in its stage layout: z = (x_0, u_0, x_1, u_1, ..., x_N),
    x_0 fixed by its bounds, per stage the dynamics rows then the stage's inequalities."""
    st, x0 = qp.stages, qp.x0
    n = len(st) - 1
    nx = [s["Q"].shape[0] for s in st]
    nu = [s["R"].shape[0] for s in st[:-1]] + [0]
    ng = [len(s["d"]) for s in st]
    off, xo, uo = 0, [], []
    for k in range(n + 1):
        xo.append(off)
        off += nx[k]
        uo.append(off)
        off += nu[k]
    nz = off
    h = np.zeros((nz, nz))
    g = np.zeros(nz)
    rows_a, lb, ub = [], [], []
    for k in range(n + 1):
        s = st[k]
        h[xo[k]:xo[k] + nx[k], xo[k]:xo[k] + nx[k]] = s["Q"]
        g[xo[k]:xo[k] + nx[k]] = s["q"]
        if nu[k]:
            h[uo[k]:uo[k] + nu[k], uo[k]:uo[k] + nu[k]] = s["R"]
            h[uo[k]:uo[k] + nu[k], xo[k]:xo[k] + nx[k]] = s["S"]
            h[xo[k]:xo[k] + nx[k], uo[k]:uo[k] + nu[k]] = s["S"].T
            g[uo[k]:uo[k] + nu[k]] = s["r"]
    # HPIPM's layout: per stage the dynamics ("gap": A_k x_k + B_k u_k - x_{k+1} = -c_k), then
    # the stage's inequalities.
    for k in range(n + 1):
        s = st[k]
        if k < n:
            block = np.zeros((nx[k + 1], nz))
            block[:, xo[k]:xo[k] + nx[k]] = s["A"]
            block[:, uo[k]:uo[k] + nu[k]] = s["B"]
            block[:, xo[k + 1]:xo[k + 1] + nx[k + 1]] = -np.eye(nx[k + 1])
            rows_a.append(block)
            lb.append(-s["c"])
            ub.append(-s["c"])
        if ng[k]:
            block = np.zeros((ng[k], nz))
            block[:, xo[k]:xo[k] + nx[k]] = s["C"]
            if nu[k]:
                block[:, uo[k]:uo[k] + nu[k]] = s["D"]
            rows_a.append(block)
            lb.append(np.full(ng[k], -np.inf))
            ub.append(s["d"])
    a = np.vstack(rows_a)
    lbx = np.full(nz, -np.inf)
    ubx = np.full(nz, np.inf)
    lbx[:nx[0]] = x0
    ubx[:nx[0]] = x0
    opts = {"N": n, "nx": nx, "nu": nu, "ng": ng, "error_on_fail": False,
            "hpipm": {"mode": "balance", "iter_max": 100, "res_g_max": 1e-6, "res_b_max": 1e-6,
                      "res_d_max": 1e-6, "res_m_max": 1e-6}}
    hh, aa = ca.sparsify(ca.DM(h)), ca.sparsify(ca.DM(a))
    f = ca.conic("f", "hpipm", {"h": hh.sparsity(), "a": aa.sparsity()}, opts)
    args = {"h": hh, "g": ca.DM(g), "a": aa, "lba": ca.DM(np.concatenate(lb)),
            "uba": ca.DM(np.concatenate(ub)), "lbx": ca.DM(lbx), "ubx": ca.DM(ubx)}
    controls = np.concatenate([np.arange(uo[k], uo[k] + nu[k]) for k in range(n)])
    return f, args, lambda z: np.asarray(z).ravel()[controls]


SOLVERS = {
    "qpoases": lambda qp: stacked_conic(qp, "qpoases", {"printLevel": "none", "error_on_fail": False}),
    "osqp": lambda qp: stacked_conic(qp, "osqp", {"osqp": {"eps_abs": 1e-8, "eps_rel": 1e-8,
                                                            "polishing": True, "verbose": False,
                                                            "max_iter": 20000},
                                                  "error_on_fail": False}),
    "hpipm": hpipm_conic,
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="trot recorded after start-up [s]")
    ap.add_argument("--repeat", type=int, default=5, help="timed solves per problem and solver")
    args = ap.parse_args()
    qps = recorded_qps(args.seconds)
    weight = argos.RobotModel.argos().total_mass * argos.GRAVITY
    times = {"argos": []}
    worst = {}
    iterations = {"argos": 0}
    for qp in qps:
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            sol = qp.solve()
            times["argos"].append(time.perf_counter() - t0)
        assert sol["status"] == "solved", sol["status"]
        iterations["argos"] = max(iterations["argos"], sol["iterations"])
        u_argos = np.concatenate(sol["u"]) * weight  # the MPC's controls are forces / (m g)
        for name, build in SOLVERS.items():
            try:
                with quiet():
                    f, call, controls = build(qp)
                    f(**call)  # first call outside the timing (CasADi's lazy set-up)
            except RuntimeError as e:
                worst.setdefault(name, f"failed: {str(e).splitlines()[-1][:100]}")
                continue
            ts = []
            with quiet():
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    out = f(**call)
                    ts.append(time.perf_counter() - t0)
            times.setdefault(name, []).extend(ts)
            err = float(np.abs(controls(out["x"]) * weight - u_argos).max())
            if not isinstance(worst.get(name), str):
                worst[name] = max(worst.get(name, 0.0), err)
    med = {k: float(np.median(v)) for k, v in times.items()}
    print(f"{len(qps)} MPC QPs of a 1 m/s trot (N = {qps[0].horizon}), {args.repeat} solves each, "
          f"argos ≤ {iterations['argos']} iterations")
    print(f"{'solver':<10} {'median µs':>10} {'p99 µs':>10} {'÷ argos':>8}  worst |Δu| [N]")
    ok = True
    for name in ["argos", *SOLVERS]:
        if name not in times:
            print(f"{name:<10} {worst.get(name)}")
            continue
        p99 = float(np.percentile(times[name], 99))
        w = worst.get(name, 0.0)
        print(f"{name:<10} {med[name] * 1e6:>10.1f} {p99 * 1e6:>10.1f} {med[name] / med['argos']:>8.2f}  "
              f"{'' if name == 'argos' else f'{w:.2e}'}")
        if name != "argos" and w > 1e-4 * weight:
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
