"""Framework 2 of the thesis (section 4.3) from Python: Argos walks under the force-distribution
controller (virtual model (4-39), QP (4-40)-(4-43), torques (4-44)) through ``argos.walk``, the
same run as the CLI's ``argos walk --controller vmc``, and the controller's internals come back
as NumPy arrays beside the robot's.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/force_distribution_walk.py [VX] [DURATION] [OUT]
"""

import sys

import numpy as np

import argos


def main() -> None:
    vx = float(sys.argv[1]) if len(sys.argv) > 1 else 0.4
    duration = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    out = sys.argv[3] if len(sys.argv) > 3 else None

    run = argos.walk(controller="vmc", vx=vx, duration=duration, record=out)
    s = run["summary"]
    print(
        f"{s['simulated_time']:.1f} s simulated in {s['wall_time']:.2f} s "
        f"({s['real_time_factor']:.1f}x real time), stop: {s['stop']['kind']}, fell: {s['fell']}"
    )
    mvx, mvy, _ = s["steady_mean_base_velocity"]
    print(f"command {vx:.2f} m/s: steady v_x {mvx:.3f} m/s, v_y {mvy:+.3f} m/s, "
          f"yaw rate {s['steady_mean_yaw_rate']:+.3f} rad/s")
    qp = s["qp"]
    print(f"QP: {qp['solves']} solves, {qp['failures']} failures, median {qp['median_us']:.1f} us, "
          f"p99 {qp['p99_us']:.1f} us")
    print(f"faults survived: {run['faults']}")

    # Internals: how the legs were controlled, and what the QP asked of the stance feet.
    mode = run["leg_mode"]
    for i, leg in enumerate(argos.LEGS):
        stance = mode[:, i] == 1
        fz = run["qp_forces"][stance, i, 2]
        print(f"{leg}: stance {100 * stance.mean():.0f}% of the time, QP normal force "
              f"mean {fz.mean():.0f} N, max {fz.max():.0f} N")
    err = run["com"] - run["desired_com"]
    print(f"CoM height error: mean {np.mean(err[:, 2]) * 100:+.1f} cm")
    if out:
        print(f"recorded {len(run['t'])} samples to {out}")


if __name__ == "__main__":
    main()
