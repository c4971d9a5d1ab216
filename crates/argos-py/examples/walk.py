"""Framework 1 of the thesis (section 4.2) from Python: Argos trots for 20 s under the
toe-trajectory controller (defaults of section 4.2.3 and Tables 4-1 and 4-3) on the walking
ground of 4.2.3 (contact damping 1e3 N s/m). The whole run happens in Rust (``Sim.run``); it is
recorded to ``walk.mcap`` (open it in Foxglove, or read it back with ``argos.read_run``).

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/walk.py [DURATION_S] [OUT.mcap]
"""

import math
import sys

import argos


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    out = sys.argv[2] if len(sys.argv) > 2 else "walk.mcap"

    ctrl = argos.ToeTrajectoryController()
    config = argos.SimConfig()
    config.contact_damping = 1e3  # thesis 4.2.3
    sim = argos.Sim(config=config)
    # Start with the feet where the trot begins.
    sim.reset_standing(ctrl.initial_joint_angles())

    s = sim.run(ctrl, duration, record=out)

    p = ctrl.params
    print(
        f"{ctrl.name}: T = {p['period']} s, step {p['step_length']} m, swing height "
        f"{p['swing_height']} m, kp {p['kp'].tolist()}, kd {p['kd'].tolist()}"
    )
    print(
        f"{s['simulated_time']:.1f} s simulated in {s['wall_time']:.2f} s "
        f"({s['real_time_factor']:.1f}x real time), stop: {s['stop']['kind']}"
    )
    vx, vy, _ = s["steady_mean_base_velocity"]
    roll, pitch = s["steady_max_roll_pitch"]
    print(f"steady forward velocity {vx:.3f} m/s (lateral {vy:+.3f} m/s)")
    print(f"steady max |roll| {math.degrees(roll):.2f} deg, |pitch| {math.degrees(pitch):.2f} deg")
    x, y, z = s["final_base_position"]
    print(f"trunk at ({x:.2f}, {y:.2f}, {z:.3f}) m, max foot slip {s['max_foot_slip'] * 100:.1f} cm")
    print(f"controller faults {s['controller_faults']}, IK faults {ctrl.ik_faults}")

    run = argos.read_run(out)
    print(f"recorded {len(run['t'])} samples to {out}")


if __name__ == "__main__":
    main()
