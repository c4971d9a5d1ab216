"""Thesis section 2.6 from Python: Argos holds the thesis stance under the joint PD of Table 2-6
(kp = 1e6 N m/rad, kd = 1e4 N m s/rad) on the stiff ground of the statics experiments
(k = 1e5 N/m, b = 1e4 N s/m); after 1.5 s the joint torques are compared with Table 2-7.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/stand.py [STEPS]
"""

import sys
import time

import numpy as np

import argos

# Table 2-7, simulation (forward dynamics) column: (abad, hip, knee) [N m].
TABLE_2_7_SIM = {"front": (-9.4, -9.9, -34.1), "rear": (-20.7, -10.6, -50.0)}


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 1500
    model = argos.RobotModel.argos()
    sim = argos.Sim(model, argos.SimConfig.statics_experiment())
    q = argos.thesis_stance()

    t0 = time.perf_counter()
    obs = sim.observe()
    for _ in range(steps):
        obs = sim.step(q, kp=1e6, kd=1e4)
    wall = time.perf_counter() - t0
    print(
        f"{steps} steps of {sim.config.control_period * 1e3:g} ms: t = {obs['t']:.3f} s simulated "
        f"in {wall:.3f} s ({obs['t'] / wall:.0f}x real time)"
    )
    print(
        f"trunk at z = {obs['base_position'][2]:.4f} m, pitch {np.degrees(obs['base_euler'][1]):.3f} deg"
    )

    statics = model.statics(q)  # the analytic column of Table 2-7 (section 2.4)
    print(f"\n{'leg':<4}{'joint':<6}{'sim [N m]':>11}{'Table 2-7 sim':>15}{'diff':>8}{'analytic':>10}")
    for i, leg in enumerate(argos.LEGS):
        want = TABLE_2_7_SIM["front" if leg.startswith("F") else "rear"]
        t = statics["legs"][leg]["torques_Nm"]
        analytic = (t["abad"], t["hip"], t["knee"])
        for k, joint in enumerate(argos.JOINTS):
            got = obs["tau"][3 * i + k]
            print(
                f"{leg if k == 0 else '':<4}{joint:<6}{got:>11.2f}{want[k]:>15.1f}"
                f"{got - want[k]:>+8.2f}{analytic[k]:>10.2f}"
            )

    fz = obs["foot_forces"][:, 2]
    weight = sim.total_mass * argos.GRAVITY
    print("\nnormal foot forces [N]: " + ", ".join(f"{n} {f:.1f}" for n, f in zip(argos.LEGS, fz)))
    print(f"sum {fz.sum():.2f} N vs weight {weight:.2f} N ({(fz.sum() / weight - 1) * 100:+.4f} %)")


if __name__ == "__main__":
    main()
