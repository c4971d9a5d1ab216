"""A controller written in Python driving ``argos.Sim`` step by step at 1 kHz: Argos stands, then
squats (the trunk follows a 0.5 Hz sinusoid of +-5 cm in height with the feet kept in place).

Every control period the controller turns the desired trunk height into joint targets by
inverse kinematics of each foot in the trunk frame (``Leg.inverse_kinematics(frame="body")``)
and commands the motor drivers' joint PD, tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff.
Two variants run side by side:

- ``pd``: the joint PD alone (kp = 500 N m/rad, kd = 20 N m s/rad): the ~35 N m static knee
  load needs a standing position error, so the trunk sags;
- ``pd+gravity``: the same PD plus the gravity compensation tau_ff of the statics of section
  2.4 at the desired configuration (``RobotModel.statics``: tau = G(q) - J^T F with the foot
  forces that hold the robot up), so the PD only corrects the dynamic error. What remains of
  its height error (about -1.3 cm) is the ground: the statics assume rigid ground, the
  walking ground of 2.5.2 (k = 1e4 N/m) sinks by ~130 N / k under each foot.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/custom_controller.py [OUT.png] [--duration S]
"""

import argparse
import math

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import argos  # noqa: E402


class SquatController:
    """Joint-space squat: feet fixed under the hips, trunk height h(t) = h0 - a (1 - cos(2 pi f t))/2."""

    def __init__(self, model, q0, kp, kd, gravity_compensation, amplitude=0.05, frequency=0.5, hold=1.0):
        self.model = model
        self.kp = np.full(12, kp)
        self.kd = np.full(12, kd)
        self.gravity_compensation = gravity_compensation
        self.amplitude, self.frequency, self.hold = amplitude, frequency, hold
        self.feet0 = model.foot_positions_body(q0)  # (4, 3) in the trunk frame at the start
        self.q0 = np.asarray(q0, dtype=float)

    def depth(self, t):
        """How far the trunk is below its start [m], and its rate [m/s]."""
        if t < self.hold:
            return 0.0, 0.0
        w = 2 * math.pi * self.frequency
        s = t - self.hold
        return self.amplitude * (1 - math.cos(w * s)) / 2, self.amplitude * w * math.sin(w * s) / 2

    def update(self, t, obs):
        d, d_rate = self.depth(t)
        q_des = np.empty(12)
        for i, leg in enumerate(self.model.legs):
            foot = self.feet0[i] + [0.0, 0.0, d]  # the trunk lower = the feet higher in its frame
            q_des[3 * i : 3 * i + 3] = leg.inverse_kinematics(foot, frame="body")
        # Joint rates of the squat by finite difference of the IK (1 ms ahead).
        q_next = np.empty(12)
        d_next = d + d_rate * 1e-3
        for i, leg in enumerate(self.model.legs):
            q_next[3 * i : 3 * i + 3] = leg.inverse_kinematics(self.feet0[i] + [0.0, 0.0, d_next], frame="body")
        qd_des = (q_next - q_des) / 1e-3
        tau_ff = np.zeros(12)
        if self.gravity_compensation:
            statics = self.model.statics(q_des)
            for i, name in enumerate(argos.LEGS):
                tq = statics["legs"][name]["torques_Nm"]
                tau_ff[3 * i : 3 * i + 3] = (tq["abad"], tq["hip"], tq["knee"])
        return {"q_des": q_des, "qd_des": qd_des, "kp": self.kp, "kd": self.kd, "tau_ff": tau_ff}


def run(name, gravity_compensation, duration):
    model = argos.RobotModel.argos()
    q0 = argos.ForceDistributionController(model=model).initial_joint_angles()
    sim = argos.Sim(model)  # walking ground of 2.5.2, 1 ms control period
    sim.reset_standing(q0)
    ctrl = SquatController(model, q0, kp=500.0, kd=20.0, gravity_compensation=gravity_compensation)
    obs = sim.observe()
    z0 = obs["base_position"][2]
    t, z, z_des, tau_knee = [], [], [], []
    for _ in range(int(round(duration / sim.config.control_period))):
        cmd = ctrl.update(obs["t"], obs)
        obs = sim.step(**cmd)
        t.append(obs["t"])
        z.append(obs["base_position"][2])
        z_des.append(z0 - ctrl.depth(obs["t"])[0])
        tau_knee.append(obs["tau"][2])
    t, z, z_des = map(np.array, (t, z, z_des))
    err = z - z_des
    print(
        f"{name:>11}: trunk height error mean {err.mean() * 100:+.2f} cm, RMS {np.sqrt(np.mean(err**2)) * 100:.2f} cm, "
        f"max |error| {np.abs(err).max() * 100:.2f} cm; final pitch {math.degrees(obs['base_euler'][1]):+.2f} deg"
    )
    return {"t": t, "z": z, "z_des": z_des, "tau_knee": np.array(tau_knee)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="custom_controller.png", help="PNG to write")
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per run")
    args = parser.parse_args()

    runs = {name: run(name, gc, args.duration) for name, gc in (("pd", False), ("pd+gravity", True))}
    fig, (ax_z, ax_tau) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ref = runs["pd"]
    ax_z.plot(ref["t"], ref["z_des"], "--", color="0.4", label="desired")
    for i, (name, r) in enumerate(runs.items()):
        ax_z.plot(r["t"], r["z"], color=f"C{i}", label=name)
        ax_tau.plot(r["t"], r["tau_knee"], color=f"C{i}", label=name)
    ax_z.set(ylabel="trunk height [m]", title="Python squat controller on argos.Sim (1 kHz)")
    ax_tau.set(xlabel="t [s]", ylabel="FL knee torque [N m]")
    for ax in (ax_z, ax_tau):
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
