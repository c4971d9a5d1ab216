"""FK + Jacobian (+ IK) of Argos's four legs from Python: argos vs Pinocchio, in one process.

Run after `bash scripts/test.sh` (which installs both into .venv):

    .venv/bin/python benches/reference/kinematics_vs_pinocchio.py

Both libraries are called through their Python bindings, so the per-call binding overhead is part
of both figures; the Rust-side cost without Python is in `cargo bench --bench kinematics`.
Reported: µs per evaluation of all four feet, and the ratio Pinocchio / argos.
"""

from __future__ import annotations

import pathlib
import time

import numpy as np
import pinocchio as pin

import argos

ROOT = pathlib.Path(__file__).resolve().parents[2]
LEGS = ("FL", "FR", "RL", "RR")


def best_of(fn, repeat: int = 5, number: int = 2000) -> float:
    """Best mean time per call [s] over `repeat` runs of `number` calls."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def main() -> None:
    model = argos.RobotModel.argos()
    legs = [model.leg(n) for n in LEGS]
    q12 = np.asarray(argos.thesis_stance(), dtype=float)
    qs = [q12[3 * i : 3 * i + 3].copy() for i in range(4)]
    targets = [leg.foot_position(q) for leg, q in zip(legs, qs)]

    pm = pin.buildModelFromUrdf(str(ROOT / "assets" / "argos.urdf"), pin.JointModelFreeFlyer())
    pd = pm.createData()
    qp = pin.neutral(pm)
    for i, leg in enumerate(LEGS):
        for j, name in enumerate(("abad", "hip", "knee")):
            qp[pm.joints[pm.getJointId(f"{leg}_{name}_joint")].idx_q] = qs[i][j]
    frames = [pm.getFrameId(f"{leg}_foot") for leg in LEGS]

    def argos_fk_jac():
        for leg, q in zip(legs, qs):
            leg.foot_position(q)
            leg.jacobian(q)

    def argos_fk_jac_batched():
        model.foot_positions_body(q12)
        model.foot_jacobians(q12)

    def argos_fk_jac_ik():
        for leg, q, p in zip(legs, qs, targets):
            leg.foot_position(q)
            leg.jacobian(q)
            leg.inverse_kinematics(p)

    def pin_fk_jac():
        pin.forwardKinematics(pm, pd, qp)
        pin.updateFramePlacements(pm, pd)
        for f in frames:
            pd.oMf[f].translation
            pin.computeFrameJacobian(pm, pd, qp, f, pin.LOCAL_WORLD_ALIGNED)

    t_a = best_of(argos_fk_jac)
    t_ab = best_of(argos_fk_jac_batched)
    t_ai = best_of(argos_fk_jac_ik)
    t_p = best_of(pin_fk_jac)
    print(f"argos     FK+J, 4 legs:    {t_a * 1e6:8.2f} us")
    print(f"argos     FK+J, 4 legs, 2 batched calls: {t_ab * 1e6:8.2f} us")
    print(f"argos     FK+J+IK, 4 legs: {t_ai * 1e6:8.2f} us (Pinocchio has no analytic leg IK)")
    print(f"Pinocchio FK+J, 4 legs:    {t_p * 1e6:8.2f} us")
    print(f"ratio Pinocchio / argos (FK+J, per-leg calls): {t_p / t_a:.2f}")
    print(f"ratio Pinocchio / argos (FK+J, batched calls): {t_p / t_ab:.2f}")


if __name__ == "__main__":
    main()
