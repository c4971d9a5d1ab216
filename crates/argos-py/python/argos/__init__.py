"""argos: the Argos quadruped's robot model, kinematics, simulator and controllers, from Rust
(argos-kin, argos-sim, argos-ctrl) and its own NLP solver (argos-to).

Conventions (all SI, radians):

- Trunk/world frames: x forward, y left, z up; gravity (0, 0, -9.81) m/s^2.
- Legs in the order FL, FR, RL, RR (``LEGS``); joints per leg abad, hip, knee (``JOINTS``),
  with the thesis's zeros and signs. 12-vectors are indexed ``3 * leg + joint``.
- A leg's *hip frame* has its origin at the abduction joint and axes parallel to the trunk.
- Euler angles are ZYX ``[roll, pitch, yaw]`` with R = Rz(yaw) Ry(pitch) Rx(roll), body -> world.

Every error is an :class:`ArgosError`; inputs of the wrong length or with NaN/inf raise
:class:`InvalidInputError` before any computation. The simulator (:class:`Sim`,
:class:`SimConfig`) raises :class:`SimError` for invalid configuration values and rejected
joint commands (NaN included), keeping its state. The native controllers
(:class:`ToeTrajectoryController`, framework 1 of the thesis, :class:`ForceDistributionController`,
framework 2, :class:`MpcController`, the convex MPC of thesis 5.2's future work, every gait, and
:class:`JointPdStand`) raise :class:`ControllerError` for invalid parameters and
observations; ``Sim.run`` runs them in Rust, without Python per step. :func:`walk` runs a whole
walking experiment (``argos walk``) and returns it as arrays; :class:`ForceDistribution` is
framework 2's force-distribution QP on its own. :mod:`argos.nlp` is argos's own NLP solver (an
interior point, IPOPT's algorithm) for problems given as Python callbacks in cyipopt's style,
its built-in test problems and the two-link swing-up of thesis 3.6 (:func:`argos.nlp.two_link`);
it raises :class:`NlpError` when a callback fails. :func:`optimize` is the trajectory
optimisation of the Argos trot of thesis 4.4 (Appendix F), solved in Rust by the same solver; it
returns a :class:`TrotPlan` (arrays at the collocation points, interpolating evaluators and the
solver's statistics) and raises :class:`OptimizeError` when the solve does not converge.
:mod:`argos.gym` (imported on first use; needs ``gymnasium``, ``pip install 'argos[gym]'``) is a
Gymnasium environment of Argos learning to walk, :class:`argos.gym.ArgosWalk`, registered as
``"argos/ArgosWalk-v0"``. ``__version__`` is the version of the Rust crates (the package's).

>>> import argos
>>> model = argos.RobotModel.argos()
>>> fl = model.leg("FL")
>>> q = fl.inverse_kinematics([0.0, 0.23, -0.9])
>>> sim = argos.Sim(model, argos.SimConfig.statics_experiment())
>>> obs = sim.step(argos.thesis_stance(), kp=1e6, kd=1e4)
>>> ctrl = argos.ToeTrajectoryController()
>>> sim.reset_standing(ctrl.initial_joint_angles())
>>> summary = sim.run(ctrl, 20.0)  # the trot of thesis section 4.2
>>> run = argos.walk(controller="vmc", vx=0.4, duration=10.0)  # framework 2 of section 4.3
>>> run["summary"]["steady_mean_base_velocity"], run["qp_forces"].shape
>>> argos.nlp.solve_test_problem("Hs071")["x"]  # [1.0, 4.743, 3.821, 1.379]
>>> argos.nlp.two_link("trapezoidal", final_time=4.0)["objective"]  # 4.5148
>>> plan = argos.optimize(0.4)  # thesis 4.4: the trot planned at 0.4 m/s
>>> plan.mean_vx, plan.state(1.5), plan.foot("FL", 1.5)  # 0.3878 m/s (Table 4-7: 0.39)
>>> env = argos.gym.ArgosWalk()  # gymnasium.make("argos/ArgosWalk-v0") after import argos.gym
"""

from ._argos import (
    GRAVITY,
    JOINTS,
    LEGS,
    ArgosError,
    ControllerError,
    ForceDistribution,
    ForceDistributionController,
    InvalidInputError,
    JointLimitError,
    JointPdStand,
    Leg,
    Lipm,
    MpcController,
    NlpError,
    OcpQp,
    OptimizeError,
    RecordError,
    RobotModel,
    Sim,
    SimConfig,
    SimError,
    SingularityError,
    Srbd,
    StaticsError,
    ToeTrajectoryController,
    TrotPlan,
    UnreachableError,
    UrdfError,
    NotAQuadrupedError,
    __version__,
    euler_from_rotation,
    euler_rate_map,
    optimize,
    read_run,
    report,
    rotation_from_euler,
    thesis_stance,
    known_robots,
    walk,
)
from . import nlp

__all__ = [
    "GRAVITY",
    "JOINTS",
    "LEGS",
    "ArgosError",
    "ControllerError",
    "ForceDistribution",
    "ForceDistributionController",
    "InvalidInputError",
    "JointLimitError",
    "JointPdStand",
    "Leg",
    "Lipm",
    "MpcController",
    "NlpError",
    "OcpQp",
    "OptimizeError",
    "RecordError",
    "RobotModel",
    "Sim",
    "SimConfig",
    "SimError",
    "SingularityError",
    "Srbd",
    "StaticsError",
    "ToeTrajectoryController",
    "TrotPlan",
    "UnreachableError",
    "UrdfError",
    "NotAQuadrupedError",
    "__version__",
    "euler_from_rotation",
    "euler_rate_map",
    "optimize",
    "read_run",
    "report",
    "rotation_from_euler",
    "thesis_stance",
    "known_robots",
    "walk",
]


def __getattr__(name: str):
    # argos.gym needs gymnasium, an optional dependency: import it on first use only, so that
    # ``import argos`` works without it and ``argos.gym`` raises its ImportError then.
    if name == "gym":
        import importlib

        return importlib.import_module(".gym", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
