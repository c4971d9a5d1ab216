"""A tour of the argos Python bindings: the model, the Table 2-7 statics, IK and its errors.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/kinematics_tour.py
"""

import math

import numpy as np

import argos


def main() -> None:
    model = argos.RobotModel.argos()
    print(f"{model!r}: trunk {model.trunk_mass:.2f} kg, argos {argos.__version__}")
    for leg in model.legs:
        print(f"  {leg!r} hip at {np.round(leg.hip_position, 3)} m")

    # Statics of the thesis stance (Table 2-7): hip -45 deg, knee 90 deg, abad 0 on all legs.
    s = model.statics()
    print(
        f"\nStatics at the thesis stance: weight {s['weight_N']:.1f} N, "
        f"trunk {s['trunk_height_m']:.3f} m and CoM {s['com_height_m']:.3f} m above the ground"
    )
    print(f"  {'leg':<4}{'F_z [N]':>9}{'abad':>9}{'hip':>9}{'knee':>9}  [N m]")
    for name, row in s["legs"].items():  # keys FL, FR, RL, RR
        t = row["torques_Nm"]
        print(f"  {name:<4}{row['force_N'][2]:>9.1f}{t['abad']:>9.1f}{t['hip']:>9.1f}{t['knee']:>9.1f}")

    # Inverse kinematics of a foot target in the FL hip frame (x forward, y left, z up).
    fl = model.leg("FL")
    target = np.array([0.10, 0.25, -0.85])
    q = fl.inverse_kinematics(target)
    print(f"\nIK of FL to {target} m (hip frame): q = {np.degrees(q).round(2)} deg (abad, hip, knee)")
    print(f"  FK back: {fl.foot_position(q)} m, error {np.linalg.norm(fl.foot_position(q) - target):.1e} m")
    print(f"  torques to hold it against gravity: {fl.gravity_torques(q).round(2)} N m")
    body = fl.foot_position_body(q)
    print(f"  same target in the trunk frame {body} m -> q = {np.degrees(fl.inverse_kinematics(body, frame='body')).round(2)} deg")

    # A target beyond the stretched leg, one only reachable outside the joint limits, and a NaN.
    for what, p in [
        ("too far", [0.0, fl.l3, -(fl.l1 + fl.l2) - 0.05]),
        ("sideways", [0.0, fl.l3 + 0.8, -0.2]),
        ("NaN", [math.nan, 0.23, -0.9]),
    ]:
        try:
            fl.inverse_kinematics(p)
        except argos.ArgosError as e:
            print(f"\n{what}: {type(e).__name__}: {e}")


if __name__ == "__main__":
    main()
