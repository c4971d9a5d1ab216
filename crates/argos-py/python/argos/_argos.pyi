"""Python bindings of argos-kin, argos-sim, argos-ctrl and the argos recorder (import them from
``argos``).
"""

import os
from typing import Any, Callable, ClassVar, Final, Literal, Mapping, Sequence, TypedDict, final

from typing_extensions import NotRequired

import numpy as np
from numpy.typing import ArrayLike, NDArray

_Array = NDArray[np.float64]
_BoolArray = NDArray[np.bool_]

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
    "NlpError",
    "OptimizeError",
    "RobotModel",
    "Sim",
    "SimConfig",
    "RecordError",
    "SimError",
    "SingularityError",
    "Srbd",
    "StaticsError",
    "ToeTrajectoryController",
    "TrotPlan",
    "UnreachableError",
    "UrdfError",
    "__version__",
    "euler_from_rotation",
    "euler_rate_map",
    "optimize",
    "read_run",
    "report",
    "rotation_from_euler",
    "thesis_stance",
    "walk",
]

__version__: Final[str]
GRAVITY: Final[float]
"""Standard gravity [m/s^2] (thesis (2-26)): 9.81."""
LEGS: Final[tuple[str, str, str, str]]
"""Leg names in index order: ("FL", "FR", "RL", "RR")."""
JOINTS: Final[tuple[str, str, str]]
"""Joint names of a leg in chain order: ("abad", "hip", "knee")."""

class ArgosError(Exception):
    """Base class of every error raised by argos."""

class UrdfError(ArgosError):
    """The URDF cannot be read, is malformed, lacks a leg, or has a value or structure argos's leg model does not support."""

class UnreachableError(ArgosError):
    """An inverse-kinematics target outside the leg's workspace."""

class JointLimitError(ArgosError):
    """A joint angle outside the URDF joint limits (also: an IK target reachable only outside them)."""

class NotAQuadrupedError(UrdfError):
    """The URDF is not a quadruped argos can model: a trunk with four chains of three revolute joints (an arm, a biped, a leg of two or four joints). The message says what was found."""

class InvalidInputError(ArgosError):
    """An input of the wrong length, containing NaN or infinity, an unknown name, or an invalid model parameter."""

class SingularityError(ArgosError):
    """The Euler ZYX rate map is singular (pitch = ±90°)."""

class StaticsError(ArgosError):
    """No static equilibrium with non-negative normal foot forces exists."""

class RecordError(ArgosError):
    """An MCAP run file cannot be written or read, or is not an argos run."""

class SimError(ArgosError):
    """The simulator rejected a configuration value (or TOML that does not parse), a joint command (NaN, infinity, a negative gain) or an initial state, or a step diverged. The simulator keeps its last valid state."""

class ControllerError(ArgosError):
    """A controller rejected a parameter or an observation (NaN, infinity), or failed during a run."""

class NlpError(ArgosError):
    """argos.nlp.solve could not start (a callback failed or returned NaN or infinity at the starting point) or a callback failed during the solve: it raised (the exception is chained as __cause__) or returned a value of the wrong type or length. One raised during the iterations (not at the start) carries the result dict of the solve, at its last iterate, as ``result``. An invalid problem description (lengths, bounds, sparsity structures, a Hessian structure without a Hessian) raises InvalidInputError instead."""

    result: dict[str, Any]

class OptimizeError(ArgosError):
    """argos.optimize did not find an optimal plan: the interior point stopped without converging (the iteration limit, a failed line search or restoration, a singular KKT system) or could not start. The message names the solver's status, the iterations and the constraint groups violated at the last iterate; the exception carries ``status`` (str), ``iterations`` (int) and, where the solver ran, ``plan``: the last iterate as a dict of arrays (``t``, ``states``, ``feet``, ``forces``, ``contact``), for inspection."""

    status: str
    iterations: int
    plan: _TrotPoints

class _JointTorques(TypedDict):
    abad: float
    hip: float
    knee: float

_LegStatics = TypedDict(
    "_LegStatics",
    {
        "in_stance": bool,
        "contact_point_m": _Array,
        "force_N": _Array,
        "torques_Nm": _JointTorques,
    },
)

_StaticsResult = TypedDict(
    "_StaticsResult",
    {
        "weight_N": float,
        "com_body_m": _Array,
        "trunk_height_m": float,
        "com_height_m": float,
        "legs": dict[str, _LegStatics],
    },
)

@final
class Leg:
    """One leg of the robot: geometry (thesis Table 2-3 / 2-5), limits and the kinematics of
    thesis section 2.2.

    Joint vectors are ``[abad, hip, knee]`` in radians (thesis ``[th3, th1, th2]``). Positions are
    in the leg's **hip frame** (origin at the abduction joint, axes parallel to the trunk frame:
    x forward, y left, z up) unless the method name says ``body`` (trunk frame). Obtain one with
    ``RobotModel.leg(name)``.
    """

    @property
    def id(self) -> str:
        """Leg name: "FL", "FR", "RL" or "RR" (same as ``name``)."""
    @property
    def name(self) -> str:
        """Leg name: "FL", "FR", "RL" or "RR"."""
    @property
    def index(self) -> int:
        """Leg index 0..3 in the order FL, FR, RL, RR; the leg's joints are ``3*index .. 3*index+2``
        of every 12-vector.
        """
    @property
    def l1(self) -> float:
        """Thigh length l1: distance between the hip and knee axes [m]."""
    @property
    def l2(self) -> float:
        """Calf length l2: knee axis to foot centre, across the leg plane [m]."""
    @property
    def l3(self) -> float:
        """Lateral offset l3 of the leg plane from the ab/ad axis [m]."""
    @property
    def knee_offset(self) -> float:
        """The knee angle of the stretched leg [rad] (Argos: the knee offset theta, th2eq = knee -
        theta).
        """
    @property
    def joint_names(self) -> list[str]:
        """URDF names of the leg's joints in chain order (ab/ad, hip, knee)."""
    @property
    def link_names(self) -> list[str]:
        """URDF names of the links the joints move (ab/ad body, thigh, calf)."""
    @property
    def foot_offset(self) -> _Array:
        """Foot-sphere centre in the calf (knee joint's child link) frame [m]."""
    @property
    def knee_bend(self) -> Literal["backward", "forward"]:
        """Which way the knee bends on the IK branch: "backward" or "forward"."""
    @property
    def foot_radius(self) -> float:
        """Foot sphere radius [m]."""
    @property
    def mass(self) -> float:
        """Mass of the leg's links [kg]."""
    @property
    def hip_position(self) -> _Array:
        """Abduction-joint origin (the hip frame's origin) in the trunk frame [m], shape (3,)."""
    @property
    def joint_limits(self) -> _Array:
        """Position limits [rad], shape (3, 2): rows abad, hip, knee; columns lower, upper."""
    @property
    def efforts(self) -> _Array:
        """Torque limits (symmetric, +-effort) [N m], shape (3,): abad, hip, knee."""
    @property
    def velocities(self) -> _Array:
        """Speed limits [rad/s], shape (3,): abad, hip, knee."""
    def foot_position(self, q: ArrayLike) -> _Array:
        """Foot centre in the hip frame [m] at joint angles ``q`` = [abad, hip, knee] [rad],
        thesis (2-6)-(2-9). Shape (3,).
        """
    def foot_position_body(self, q: ArrayLike) -> _Array:
        """Foot centre in the trunk (body) frame [m] at joint angles ``q`` [rad]. Shape (3,)."""
    def jacobian(self, q: ArrayLike) -> _Array:
        """Geometric foot Jacobian dp/dq (2-12) [m/rad], shape (3, 3): rows x, y, z of the hip
        (= trunk) frame axes, columns abad, hip, knee.
        """
    def foot_velocity(self, q: ArrayLike, qd: ArrayLike) -> _Array:
        """Foot velocity J(q) qd [m/s] in the hip frame for joint rates ``qd`` [rad/s]. Shape (3,)."""
    def jdot_qdot(self, q: ArrayLike, qd: ArrayLike) -> _Array:
        """Velocity-product term Jdot(q, qd) qd [m/s^2] of the foot acceleration (2-14),
        a = J qdd + Jdot qd, in the hip frame. ``q`` [rad], ``qd`` [rad/s]. Shape (3,).
        """
    def inverse_kinematics(self, p: ArrayLike, frame: Literal["hip", "body"] = "hip") -> _Array:
        """Inverse kinematics (2-15)-(2-18): joint angles [abad, hip, knee] [rad] that put the foot
        centre at ``p`` [m], given in the ``frame`` "hip" (default) or "body" (trunk frame).

        The knee bends backward (th2eq in [0, pi]); of the two abduction branches the one within
        the joint limits is returned, preferring the leg below the roll segment.
        Raises UnreachableError outside the workspace, JointLimitError if the target is reachable
        only outside the joint limits, InvalidInputError for NaN, a wrong length or an unknown
        frame name.
        """
    def check_limits(self, q: ArrayLike) -> None:
        """Checks joint angles ``q`` [rad] against the URDF limits; raises JointLimitError naming the
        first joint outside them.
        """
    def gravity_torques(self, q: ArrayLike, gravity: ArrayLike | None = None) -> _Array:
        """Gravity torques G(q) = dU/dq (4-45)-(4-48) of the leg's own links [N m], shape (3,):
        the torques the motors must supply to hold the leg still. ``gravity`` [m/s^2] is
        expressed in the hip (= trunk) frame; default (0, 0, -9.81), a level trunk.
        """
    def stance_torques(self, q: ArrayLike, force: ArrayLike, gravity: ArrayLike | None = None) -> _Array:
        """Stance joint torques (4-44), tau = G(q) - J^T F [N m], shape (3,), for the ground reaction
        force ``force`` [N] acting on the foot, in the hip (= trunk) frame. ``gravity`` [m/s^2] in
        the trunk frame, default (0, 0, -9.81).
        """

@final
class RobotModel:
    """The robot: trunk and four legs loaded from a URDF (``assets/argos.urdf`` by default), the
    single source of every mass, length and limit.

    12-vectors of joint angles are indexed ``3*leg + joint`` with legs FL, FR, RL, RR and joints
    abad, hip, knee, in radians. The trunk frame is x forward, y left, z up.
    """

    @staticmethod
    def argos() -> RobotModel:
        """The Argos robot of the thesis, from the URDF embedded at build time (assets/argos.urdf)."""
    @staticmethod
    def from_urdf(
        path: str | os.PathLike[str], overrides: str | os.PathLike[str] | None = None
    ) -> RobotModel:
        """Loads a robot from a URDF file (str or os.PathLike): legs found in the kinematic tree,
        whatever the names. ``overrides`` is a robot data file (TOML; by default ``NAME.toml``
        beside ``NAME.urdf`` when there is one). Raises UrdfError, or NotAQuadrupedError for a
        URDF without four 3-joint legs.
        """
    @staticmethod
    def named(name: str) -> RobotModel:
        """The robot called ``name``: "argos", or a folder of ``assets/robots`` or of the
        directories in ``ARGOS_ROBOT_PATH`` (``known_robots()`` lists them). Raises
        InvalidInputError for an unknown name, with the known ones.
        """
    @property
    def stance(self) -> _Array:
        """The standing posture [rad], shape (12,): the robot data file's, or feet below the hips
        at 0.8 of the stretched leg.
        """
    @property
    def walking_stance(self) -> _Array:
        """The nominal posture of a gait [rad], shape (12,): the data file's ``[walking_stance]``
        (Argos: Table 4-3, hip -36 deg, knee 72 deg), else the standing posture.
        """
    @staticmethod
    def from_urdf_string(text: str) -> RobotModel:
        """Loads a robot from URDF text. Raises UrdfError."""
    @property
    def name(self) -> str:
        """URDF robot name."""
    @property
    def total_mass(self) -> float:
        """Total mass [kg] (thesis Table 2-1: 52.96 kg)."""
    @property
    def trunk_mass(self) -> float:
        """Trunk mass [kg], fixed children merged in."""
    @property
    def legs(self) -> tuple[Leg, Leg, Leg, Leg]:
        """The four legs in the order FL, FR, RL, RR."""
    def leg(self, name: str) -> Leg:
        """The leg named ``name`` ("FL", "FR", "RL", "RR"; case-insensitive). Raises
        InvalidInputError for another name.
        """
    def foot_positions_body(self, q12: ArrayLike) -> _Array:
        """Foot centres in the trunk frame [m], shape (4, 3), rows FL, FR, RL, RR, for the joint
        angles ``q12`` [rad].
        """
    def foot_jacobians(self, q12: ArrayLike) -> _Array:
        """Foot Jacobians ∂p/∂q of all legs, shape (4, 3, 3): ``[leg, xyz, joint]`` with joints
        (abad, hip, knee) of that leg, trunk-frame axes [m/rad], at joint angles ``q12`` [rad].
        """
    def foot_positions_hip(self, q12: ArrayLike) -> _Array:
        """Foot centres in their legs' hip frames [m], shape (4, 3), for joint angles ``q12`` [rad]."""
    def foot_positions_world(self, position: ArrayLike, euler: ArrayLike, q12: ArrayLike) -> _Array:
        """Foot centres in the world frame [m], shape (4, 3), for the trunk at ``position`` [m]
        with Euler ZYX angles ``euler`` = [roll, pitch, yaw] [rad] and joint angles ``q12`` [rad].
        """
    def com_body(self, q12: ArrayLike) -> _Array:
        """Whole-robot centre of mass in the trunk frame [m], shape (3,), at joint angles ``q12``."""
    def composite_inertia(self, q12: ArrayLike) -> tuple[float, _Array, _Array]:
        """The whole robot as one rigid body at joint angles ``q12``, in the trunk frame:
        ``(mass [kg], com [m] shape (3,), inertia about the CoM [kg m^2] shape (3, 3))``.
        """
    def gravity_torques(self, q12: ArrayLike, euler: ArrayLike | None = None) -> _Array:
        """Gravity torques G(q) = dU/dq of all 12 joints [N m], shape (12,): the torques the motors
        must supply to hold still, for joint angles ``q12`` [rad] and trunk orientation
        ``euler`` = [roll, pitch, yaw] [rad] (Euler ZYX, body to world), default level.
        """
    @property
    def joint_limits(self) -> _Array:
        """Joint limits of all 12 joints [rad], shape (12, 2): columns lower, upper."""
    def statics(self, q12: ArrayLike | None = None, stance: Sequence[bool] | None = None) -> _StaticsResult:
        """Statics of section 2.4 (Table 2-7): foot forces and joint torques of the robot standing
        still on level ground with a level trunk, at joint angles ``q12`` [rad] (default: the
        thesis stance, ``thesis_stance()``) with the feet flagged in ``stance`` (FL, FR, RL, RR;
        default all four) carrying load.

        Returns a dict: ``weight_N``, ``com_body_m`` (3,), ``trunk_height_m``, ``com_height_m``,
        and ``legs``: {leg name: {``in_stance``, ``contact_point_m`` (3,) in the trunk frame,
        ``force_N`` (3,) ground reaction on the foot, ``torques_Nm``: {``abad``, ``hip``,
        ``knee``}}}. Raises StaticsError if no equilibrium with non-negative normal forces exists,
        JointLimitError if ``q12`` is outside the joint limits.
        """

@final
class Srbd:
    """Single-rigid-body dynamics (2-25)-(2-29) with analytic Jacobians.

    State x = [r, rd, theta, omega] (12,): CoM position [m], CoM velocity [m/s], Euler ZYX
    angles [roll, pitch, yaw] [rad], angular velocity in the world frame [rad/s]. Inputs: foot
    contact points p (12,) [m] and ground reaction forces f (12,) [N], world frame, stacked
    FL, FR, RL, RR. ``Srbd(mass, inertia)``: mass [kg] > 0 and a symmetric positive definite
    inertia about the CoM with world-parallel axes [kg m^2], shape (3, 3).
    """

    def __new__(cls, mass: float, inertia: ArrayLike) -> Srbd: ...
    @staticmethod
    def from_robot(model: RobotModel, q12: ArrayLike | None = None) -> Srbd:
        """The robot as one rigid body at the joint angles ``q12`` [rad] (default: the thesis
        stance): total mass and composite inertia about the whole-robot CoM (trunk level).
        """
    @property
    def mass(self) -> float:
        """Total mass m [kg]."""
    @property
    def inertia(self) -> _Array:
        """Inertia about the CoM, world-parallel axes [kg m^2], shape (3, 3)."""
    @property
    def inertia_inv(self) -> _Array:
        """Inverse of the inertia [1/(kg m^2)], shape (3, 3)."""
    @property
    def gravity(self) -> _Array:
        """Gravity [m/s^2] in the world frame, shape (3,): (0, 0, -9.81)."""
    def rhs(self, x: ArrayLike, p: ArrayLike, f: ArrayLike) -> _Array:
        """The right-hand side xdot = F(x, p, f), shape (12,). Raises SingularityError at pitch
        +-90 deg.
        """
    def jacobians(self, x: ArrayLike, p: ArrayLike, f: ArrayLike) -> tuple[_Array, _Array, _Array]:
        """Analytic Jacobians of ``rhs``: ``(dxdot/dx, dxdot/dp, dxdot/df)``, each shape (12, 12).
        Raises SingularityError at pitch +-90 deg.
        """

@final
class Lipm:
    """The linear inverted pendulum (2-30): rdd = g/h (r - p_c) in x and y, constant CoM height h
    [m] > 0, standard gravity. Horizontal vectors are shape (2,) [m], world x and y.
    """

    def __new__(cls, height: float) -> Lipm: ...
    @property
    def height(self) -> float:
        """CoM height above the ground h [m]."""
    @property
    def gravity(self) -> float:
        """Gravity g [m/s^2]."""
    @property
    def omega(self) -> float:
        """Natural frequency omega0 = sqrt(g/h) [1/s]."""
    def acceleration(self, r: ArrayLike, cop: ArrayLike) -> _Array:
        """Horizontal CoM acceleration (2-30) [m/s^2], shape (2,), for CoM position ``r`` [m] and
        centre of pressure ``cop`` [m].
        """
    def propagate(self, r0: ArrayLike, v0: ArrayLike, cop: ArrayLike, t: float) -> tuple[_Array, _Array]:
        """Exact solution of (2-30) after time ``t`` [s] with a constant centre of pressure ``cop``
        [m], from CoM position ``r0`` [m] and velocity ``v0`` [m/s]: ``(position, velocity)``,
        each shape (2,).
        """
    @staticmethod
    def center_of_pressure(points: ArrayLike, fz: ArrayLike) -> _Array:
        """Centre of pressure [m], shape (2,), of the vertical forces ``fz`` [N] (>= 0, not all zero)
        at the contact points ``points`` [m], shape (n, 3) (x and y used).
        """

class _Observation(TypedDict):
    t: float
    q: _Array
    qd: _Array
    tau: _Array
    base_position: _Array
    base_orientation: _Array
    base_euler: _Array
    base_linear_velocity: _Array
    base_angular_velocity: _Array
    foot_forces: _Array
    contact: _BoolArray

class _SimState(TypedDict):
    base_position: _Array
    base_euler: _Array
    q: _Array
    qd: _Array
    base_linear_velocity: _Array
    base_angular_velocity: _Array

@final
class SimConfig:
    """Simulator parameters (argos-sim ``SimConfig``); ``SimConfig()`` is the thesis defaults:
    1 ms control period, one physics substep, gravity (0, 0, -9.81), the walking ground of
    section 2.5.2 (k = 1e4 N/m, b = 5e2 N s/m, mu_s = 0.9, mu_k = 0.88), flat terrain at height 0,
    the URDF torque limits, no pushes, no noise, momentum correction on.

    Every field that has no property here is reachable through TOML (``from_toml`` /
    ``to_toml``). Every setter validates the whole configuration and raises SimError (leaving it
    unchanged) for a value outside its domain, NaN and infinity included; an input of the wrong
    length raises InvalidInputError. A ``Sim`` copies its configuration when it is built.
    """

    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __new__(cls) -> SimConfig: ...
    def __eq__(self, other: object, /) -> bool: ...
    @staticmethod
    def from_toml(text: str) -> SimConfig:
        """Parses a TOML configuration (the format of argos-sim's config files); missing fields
        take their defaults. Raises SimError if it does not parse or a value is invalid.
        """
    @staticmethod
    def statics_experiment() -> SimConfig:
        """The defaults with the stiff ground of the statics experiments of section 2.6
        (contact stiffness 1e5 N/m, damping 1e4 N s/m).
        """
    def to_toml(self) -> str:
        """The configuration as TOML text (every field); ``SimConfig.from_toml`` reads it back."""
    @property
    def control_period(self) -> float:
        """Control period: the time one ``Sim.step`` advances [s] (default 1e-3)."""
    @control_period.setter
    def control_period(self, value: float) -> None: ...
    @property
    def substeps(self) -> int:
        """Physics substeps per control period, 1..=10000 (default 1); the motor drivers and the
        contact are evaluated at every substep.
        """
    @substeps.setter
    def substeps(self, value: int) -> None: ...
    @property
    def gravity(self) -> _Array:
        """Gravity in the world frame [m/s^2], shape (3,) (default (0, 0, -9.81))."""
    @gravity.setter
    def gravity(self, value: ArrayLike) -> None: ...
    @property
    def contact_stiffness(self) -> float:
        """Normal contact stiffness k of (2-40) [N/m], > 0 (default 1e4; 1e5 for the statics of 2.6)."""
    @contact_stiffness.setter
    def contact_stiffness(self, value: float) -> None: ...
    @property
    def contact_damping(self) -> float:
        """Normal contact damping b of (2-40) [N s/m], >= 0 (default 5e2; 1e4 for the statics of
        2.6).
        """
    @contact_damping.setter
    def contact_damping(self, value: float) -> None: ...
    @property
    def mu_static(self) -> float:
        """Static friction coefficient mu_s, >= mu_kinetic (default 0.9)."""
    @mu_static.setter
    def mu_static(self, value: float) -> None: ...
    @property
    def mu_kinetic(self) -> float:
        """Kinetic friction coefficient mu_k, in [0, mu_static] (default 0.88)."""
    @mu_kinetic.setter
    def mu_kinetic(self, value: float) -> None: ...
    @property
    def torque_limit(self) -> float | None:
        """Torque limit of every joint [N m], > 0, or None for the URDF efforts (the default)."""
    @torque_limit.setter
    def torque_limit(self, value: float | None) -> None: ...
    @property
    def momentum_correction(self) -> bool:
        """Correct the trunk twist after every substep so that the total momentum changes by exactly
        the impulse of the external forces (default True).
        """
    @momentum_correction.setter
    def momentum_correction(self, value: bool) -> None: ...
    @property
    def joint_hard_stops(self) -> bool:
        """Stop every joint at its URDF position limits (default True)."""
    @joint_hard_stops.setter
    def joint_hard_stops(self, value: bool) -> None: ...
    @property
    def body_contacts(self) -> bool:
        """Ground contact for the trunk and leg links from the URDF's collision shapes, not only
        the feet (default True).
        """
    @body_contacts.setter
    def body_contacts(self, value: bool) -> None: ...
    def set_terrain_flat(self, height: float) -> None:
        """Flat ground z = ``height`` [m] (the default terrain, at height 0)."""
    def set_terrain_plane(self, height: float, slope: float, heading: float) -> None:
        """An inclined plane through (0, 0, ``height``) [m] rising at ``slope`` [rad]
        (|slope| < 1.5) towards ``heading`` [rad] (in the x-y plane, from +x towards +y).
        """
    def set_terrain_steps(self, heading: float, edges: ArrayLike, heights: ArrayLike) -> None:
        """Steps along ``heading`` [rad]: with s the distance along the heading, the ground height
        is ``heights[i]`` [m] for ``edges[i-1] <= s < edges[i]``. ``edges`` [m] increase and there
        is one more height than edges.
        """
    def set_terrain_heightfield(self, origin_xy: ArrayLike, cell: float, heights: ArrayLike) -> None:
        """A heightfield: ``heights[iy][ix]`` [m] (a 2-D array, at least 2 x 2) sampled on a grid of
        spacing ``cell`` [m] > 0 whose sample (0, 0) is at world ``origin_xy`` = (x, y) [m];
        bilinear between samples, the edge value outside.
        """
    def add_push(
        self,
        start: float,
        duration: float,
        force: ArrayLike,
        torque: ArrayLike | None = None,
        point: ArrayLike | None = None,
    ) -> None:
        """Adds a push: an external ``force`` [N] and ``torque`` [N m] (world frame) on the trunk,
        applied at ``point`` [m] (trunk frame, default the trunk origin) while
        ``start <= t < start + duration`` [s].
        """
    def clear_pushes(self) -> None:
        """Removes every push."""
    def set_noise(
        self,
        seed: int,
        joint_position: float = 0.0,
        joint_velocity: float = 0.0,
        base_position: float = 0.0,
        base_orientation: float = 0.0,
        base_linear_velocity: float = 0.0,
        base_angular_velocity: float = 0.0,
        foot_force: float = 0.0,
    ) -> None:
        """Gaussian sensor noise: standard deviations (>= 0; 0 = noiseless) of the joint angles
        [rad], joint speeds [rad/s], base position [m], base orientation (a rotation vector)
        [rad], base linear [m/s] and angular [rad/s] velocity and foot forces [N], drawn from a
        generator seeded with ``seed`` (reseeded at every ``Sim.reset``).
        """

@final
class Sim:
    """The Argos simulator (argos-sim): the robot as a Rapier floating-base multibody with
    motor-driver actuators, compliant foot contact (2-40) with stick-slip friction, terrain,
    sensor noise and pushes.

    ``Sim(model=None, config=None)``: ``model`` defaults to ``RobotModel.argos()``, ``config``
    to ``SimConfig()`` (copied). The robot starts at rest in the thesis stance with its feet
    touching the ground below the world origin. ``step`` advances one control period.

    Observations (``step``, ``observe``) are dicts of: ``t`` [s] (float), ``q`` [rad], ``qd``
    [rad/s], ``tau`` [N m] (the torques the drivers applied), each shape (12,);
    ``base_position`` [m] (3,), the trunk-frame origin in the world; ``base_orientation`` (4,),
    the unit quaternion body -> world in the order **(w, x, y, z)**; ``base_euler`` [rad] (3,),
    Euler ZYX [roll, pitch, yaw]; ``base_linear_velocity`` [m/s] and ``base_angular_velocity``
    [rad/s] (3,), world frame; ``foot_forces`` [N] (4, 3), the ground reaction on each foot,
    world frame, rows FL, FR, RL, RR; ``contact`` (4,) bool; ``imu``: None or the trunk IMU's
    sample of this control period, ``{"gyro": (3,) rad/s, "accel": (3,) m/s²}`` in the trunk
    frame (the specific force: +g up at rest; docs/estimation.md). Sensor noise, if configured,
    applies to observations only, not to ``state()`` and the other queries.
    """

    def __new__(cls, model: RobotModel | None = None, config: SimConfig | None = None) -> Sim: ...
    def step(
        self,
        q_des: ArrayLike,
        qd_des: ArrayLike | None = None,
        kp: ArrayLike | float | None = None,
        kd: ArrayLike | float | None = None,
        tau_ff: ArrayLike | None = None,
    ) -> _Observation:
        """Advances one control period under the joint command
        tau = sat(kp (q_des - q) + kd (qd_des - qd) + tau_ff, +-torque limit) on every joint and
        returns the observation at its end (see the class docstring).

        ``q_des`` [rad], ``qd_des`` [rad/s] and ``tau_ff`` [N m] are 12-vectors, ``kp``
        [N m/rad] and ``kd`` [N m s/rad] 12-vectors or scalars for all joints; None is zeros.
        A wrong length raises InvalidInputError; a NaN or infinite value or a negative gain
        raises SimError, as does a step that diverges: the simulator then keeps its state.
        """
    def observe(self) -> _Observation:
        """The observation of the current state without stepping (same dict as ``step``; with
        sensor noise each call draws new noise).
        """
    def reset(
        self,
        base_position: ArrayLike | None = None,
        base_euler: ArrayLike | None = None,
        q: ArrayLike | None = None,
        qd: ArrayLike | None = None,
        base_linear_velocity: ArrayLike | None = None,
        base_angular_velocity: ArrayLike | None = None,
    ) -> None:
        """Puts the robot in a state at time 0, clearing contact memory and applied torques, and
        reseeds the sensor noise. Defaults: ``q`` the thesis stance [rad], ``qd`` zeros [rad/s],
        ``base_euler`` [roll, pitch, yaw] zeros [rad], ``base_position`` [m] the standing height
        for ``q`` (feet just touching level ground at the terrain height under the world origin,
        as ``reset_standing``), velocities (world frame) zeros [m/s, rad/s].

        ``state()`` returns these arguments, so ``sim.reset(**sim.state())`` restores a state.
        A wrong length, NaN or infinity raises InvalidInputError; joint angles outside the
        limits raise SimError.
        """
    def reset_standing(self, q: ArrayLike | None = None, clearance: float = 0.0) -> None:
        """Resets to rest at joint angles ``q`` [rad] (default the thesis stance) with the trunk
        level above the world origin and the lowest foot ``clearance`` [m] above level ground at
        the terrain height under the origin (RobotState::standing).

        >>> ctrl = argos.ToeTrajectoryController()
        >>> sim.reset_standing(ctrl.initial_joint_angles())  # feet where the trot begins
        >>> summary = sim.run(ctrl, 20.0)
        """
    @property
    def time(self) -> float:
        """Simulated time [s] since the last reset."""
    @property
    def total_mass(self) -> float:
        """Total mass of the simulated robot [kg]."""
    @property
    def config(self) -> SimConfig:
        """A copy of the simulator's configuration (changing it does not change the simulator)."""
    @property
    def model(self) -> RobotModel:
        """A copy of the simulated robot model."""
    def foot_positions(self) -> _Array:
        """Foot-sphere centres in the world [m], shape (4, 3), rows FL, FR, RL, RR (exact)."""
    def momentum(self) -> tuple[_Array, _Array]:
        """``(p, L)``: linear momentum [kg m/s] and angular momentum about the world origin
        [kg m^2/s] of the whole robot, each shape (3,).
        """
    def center_of_mass(self) -> _Array:
        """Whole-robot centre of mass in the world [m], shape (3,)."""
    def link_poses(self) -> list[tuple[str, _Array, _Array]]:
        """World poses of the trunk frame and of every leg link frame (abad, thigh, calf per leg,
        legs FL, FR, RL, RR), for visualisation: a list of ``(name, position [m] shape (3,),
        quaternion body -> world (w, x, y, z) shape (4,))`` with the URDF link names.
        """
    def start_recording(self, path: str | os.PathLike[str], rate_hz: float = 250.0, controller: str = "python") -> None:
        """Starts recording every following ``step`` to the MCAP file ``path`` (Foxglove schemas:
        see the Rust docs of ``argos::record``) at ``rate_hz`` [Hz]; ``controller`` names the
        controller in the file's metadata. Raises RecordError if the file cannot be created, or
        if a recording is already running.
        """
    def stop_recording(self, stop: str = "completed") -> None:
        """Finishes the recording: writes the summary (``stop`` says why the run ended, e.g.
        "completed" or "interrupted") and closes the file. Without a running recording this
        does nothing.
        """
    def state(self) -> _SimState:
        """The exact (noiseless) state as a dict of the arguments of ``reset``: ``base_position``
        [m], ``base_euler`` [roll, pitch, yaw] [rad], ``base_linear_velocity`` [m/s],
        ``base_angular_velocity`` [rad/s] (world frame), each shape (3,), and ``q`` [rad], ``qd``
        [rad/s], shape (12,).
        """
    def run(
        self,
        controller: ToeTrajectoryController | ForceDistributionController | JointPdStand,
        duration: float,
        record: str | os.PathLike[str] | None = None,
        rate_hz: float = 250.0,
    ) -> _RunSummary:
        """Runs the native controller ``controller`` (a ``ToeTrajectoryController``, a
        ``ForceDistributionController`` or a ``JointPdStand``) for ``duration`` [s] entirely in
        Rust (``argos::scenario::run``, no Python per step, the GIL released) and returns the run
        summary as a dict.

        The loop is ``obs = sim.observe()``, ``controller.reset(obs)``, then every control
        period ``cmd = controller.update(obs["t"], obs)`` and ``obs = sim.step(**cmd)``. A
        controller error is survived by repeating the last good command (counted in
        ``controller_faults``). The simulator and the controller keep their state afterwards, so
        runs can be chained.

        ``record``: an MCAP file (str or os.PathLike) to record the run to at ``rate_hz`` [Hz]
        (as ``start_recording``, plus the controller's internals for a
        ``ForceDistributionController``), finished with the summary; without it, a recording
        started with ``start_recording`` records the run's steps too.

        Summary keys: ``controller``, ``simulated_time`` [s], ``steps``, ``stop`` (``{"kind":
        "completed"}``), ``controller_faults``, ``final_base_position`` [m] (3),
        ``final_base_euler`` [rad] (3), ``max_foot_slip`` [m], ``base_drift`` [m],
        ``final_torques`` [N m] (12), ``final_foot_forces`` (normal, FL, FR, RL, RR) [N] (4),
        ``mean_base_velocity`` [m/s] (3), ``steady_mean_base_velocity`` [m/s] (3, over the last
        three quarters of the run), ``steady_max_roll_pitch`` [rad] (2, same span),
        ``steady_mean_yaw_rate`` [rad/s] (same span), ``min_base_height`` [m], ``fell`` (the
        trunk sank below half its starting height or tilted beyond 45 deg), ``qp`` (for a
        ``ForceDistributionController``: ``{solves, failures, median_us, p99_us,
        max_iterations}``, else None), ``wall_time`` [s], ``real_time_factor``.

        Raises ControllerError if the controller fails 50 times in a row (or its ``reset``
        fails), SimError if a step is rejected or diverges, RecordError if the file cannot be
        written, KeyboardInterrupt on Ctrl-C; the run stops there, the recording is finished
        with the summary, and the exception carries it as ``summary``. InvalidInputError for a
        negative or non-finite ``duration`` or a non-positive ``rate_hz``, TypeError for another
        controller (a Python controller runs in a loop over ``step``).

        >>> ctrl = argos.ToeTrajectoryController()
        >>> sim.reset_standing(ctrl.initial_joint_angles())
        >>> summary = sim.run(ctrl, 20.0)  # 20 s of trot in about 1.5 s
        >>> summary["steady_mean_base_velocity"][0]  # m/s forward
        >>> sim.run(ctrl, 5.0, record="walk.mcap")  # walks on, recorded
        """

class _JointCommand(TypedDict):
    q_des: _Array
    qd_des: _Array
    kp: _Array
    kd: _Array
    tau_ff: _Array

class _RunStop(TypedDict):
    kind: Literal["completed", "controller_failed", "simulator_failed", "stopped"]
    message: NotRequired[str]

class _QpStats(TypedDict):
    solves: int
    failures: int
    median_us: float
    p99_us: float
    max_iterations: int

class _RunSummary(TypedDict):
    controller: str
    simulated_time: float
    steps: int
    stop: _RunStop
    controller_faults: int
    final_base_position: list[float]
    final_base_euler: list[float]
    max_foot_slip: float
    base_drift: float
    final_torques: list[float]
    final_foot_forces: list[float]
    mean_base_velocity: list[float]
    steady_mean_base_velocity: list[float]
    steady_max_roll_pitch: list[float]
    min_base_height: float
    steady_mean_yaw_rate: float
    fell: bool
    qp: _QpStats | None
    wall_time: float
    real_time_factor: float | None

class _ToeTrajectoryParams(TypedDict):
    period: float
    step_length: float
    swing_height: float
    kp: _Array
    kd: _Array
    nominal_hip: float
    nominal_knee: float

class _GaitSchedule(TypedDict):
    period: float
    swing_duration: float
    offsets: _Array

@final
class ToeTrajectoryController:
    """Framework 1 of the thesis (section 4.2): toe-level trajectory tracking of a trot.

    Every foot follows, in its hip frame, a sixth-order swing polynomial (4-1)-(4-4) and a
    linear stance segment (4-3) of a trot schedule (Fig. 4-1: diagonal pairs alternate, FL and
    RR lift off at t = 0, swing and stance T/2 each); inverse kinematics (2-15)-(2-18) gives the
    joint angles, the 2-D Jacobian (4-7)-(4-8) the joint speeds, and the motor drivers run the
    joint PD (4-9)-(4-11).

    The defaults are the thesis's (``ToeTrajectoryParams::default()``): ``period`` T = 0.75 s,
    ``step_length`` 0.2 m and ``swing_height`` 0.07 m (section 4.2.3), gains ``kp`` =
    (2000, 1000, 2000) N m/rad and ``kd`` = (100, 300, 300) N m s/rad for (abad, hip, knee)
    (Table 4-1), nominal stance ``nominal_hip`` = -36 deg and ``nominal_knee`` = 72 deg in rad
    (Table 4-3). ``model`` defaults to ``RobotModel.argos()``. ``kp`` and ``kd`` are a number
    for all three joints or 3 numbers. Raises ControllerError for a NaN or infinite parameter, a
    negative gain or height, a non-positive period, or a foot trajectory that leaves the leg's
    workspace.

    The controller keeps state (the last reachable joint angles, ``ik_faults``), changed by
    ``update`` and by ``Sim.run``, which runs it in Rust without Python per step:

    >>> ctrl = argos.ToeTrajectoryController()
    >>> config = argos.SimConfig()
    >>> config.contact_damping = 1e3  # the walking ground of section 4.2.3
    >>> sim = argos.Sim(config=config)
    >>> sim.reset_standing(ctrl.initial_joint_angles())
    >>> summary = sim.run(ctrl, 20.0)
    >>> summary["steady_mean_base_velocity"][0]  # m/s forward
    """

    def __new__(
        cls,
        model: RobotModel | None = None,
        period: float = 0.75,
        step_length: float = 0.2,
        swing_height: float = 0.07,
        kp: ArrayLike | float = (2000.0, 1000.0, 2000.0),
        kd: ArrayLike | float = (100.0, 300.0, 300.0),
        nominal_hip: float = -0.6283185307179586,
        nominal_knee: float = 1.2566370614359172,
    ) -> ToeTrajectoryController: ...
    def update(self, t: float, obs: Mapping[str, Any]) -> _JointCommand:
        """The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
        ``Sim.step`` / ``Sim.observe`` returns; ``base_euler`` is ignored): a dict of 12-arrays
        ``q_des`` [rad], ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff``
        [N m], so ``sim.step(**cmd)`` applies it.

        ``Sim.run`` calls ``update(obs["t"], obs)`` with the observation of the previous step,
        starting from ``sim.observe()``; a Python loop doing the same reproduces it exactly. A
        missing key or a wrong length raises InvalidInputError; NaN or infinity in ``obs`` or
        ``t`` raises ControllerError.
        """
    def reset(self, obs: Mapping[str, Any]) -> None:
        """Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
        the first ``update``; framework 1 keeps no per-run state, so this only checks ``obs``'s
        layout).
        """
    def initial_joint_angles(self) -> _Array:
        """The joint angles at t = 0 [rad], shape (12,): a robot started in them
        (``sim.reset_standing(ctrl.initial_joint_angles())``) has its feet where the trot begins.
        """
    def foot_reference(self, leg: str, t: float) -> tuple[_Array, _Array]:
        """``(position [m], velocity [m/s])``, each shape (3,): the desired foot centre of leg
        ``leg`` ("FL", "FR", "RL", "RR") at time ``t`` [s], in the leg's hip frame. Raises
        InvalidInputError for another name or a non-finite ``t``.
        """
    @property
    def ik_faults(self) -> int:
        """Times an IK target was unreachable and the leg kept its last good angles (since the
        controller was built).
        """
    @property
    def params(self) -> _ToeTrajectoryParams:
        """The parameters as a dict of the constructor's keyword arguments: ``period`` [s],
        ``step_length`` [m], ``swing_height`` [m], ``kp`` [N m/rad] and ``kd`` [N m s/rad]
        (shape (3,): abad, hip, knee), ``nominal_hip`` and ``nominal_knee`` [rad]; so
        ``ToeTrajectoryController(**ctrl.params)`` builds the same controller for the Argos model.
        """
    @property
    def gait(self) -> _GaitSchedule:
        """The gait schedule as a dict: ``period`` T [s], ``swing_duration`` [s] and ``offsets``
        (shape (4,), legs FL, FR, RL, RR), each leg's lift-off in the cycle as a fraction of T:
        leg i swings while ``(t / T - offsets[i]) % 1 < swing_duration / T``.
        """
    @property
    def name(self) -> str:
        """The controller's name in recordings and run summaries: "toe_trajectory"."""

@final
class JointPdStand:
    """The joint PD of thesis section 2.6 holding a fixed stance: every joint's driver runs
    tau = kp (q_des - q) - kd qd (2-47).

    ``q_des`` [rad], shape (12,), defaults to the standing posture of ``model`` (a
    ``RobotModel``, default Argos: the thesis stance, ``thesis_stance()``); ``kp`` [N m/rad] and
    ``kd`` [N m s/rad] default to Table 2-6 (1e6 and 1e4) for Argos, carried over to another
    robot by similarity, and are a number for all joints or 3 numbers (abad, hip, knee) for every
    leg. A wrong length raises
    InvalidInputError; NaN, infinity or a negative gain raises ControllerError.
    """

    def __new__(
        cls,
        q_des: ArrayLike | None = None,
        kp: ArrayLike | float | None = None,
        kd: ArrayLike | float | None = None,
        model: RobotModel | None = None,
    ) -> JointPdStand: ...
    def update(self, t: float, obs: Mapping[str, Any]) -> _JointCommand:
        """The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
        ``Sim.step`` / ``Sim.observe`` returns): a dict of 12-arrays ``q_des`` [rad], ``qd_des``
        [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff`` [N m] for ``sim.step(**cmd)``.
        A missing key or a wrong length raises InvalidInputError; NaN or infinity in ``obs``
        raises ControllerError.
        """
    def reset(self, obs: Mapping[str, Any]) -> None:
        """Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
        the first ``update``): checks the parameters.
        """
    @property
    def q_des(self) -> _Array:
        """Desired joint angles [rad], shape (12,)."""
    @property
    def kp(self) -> _Array:
        """Position gains [N m/rad] of (abad, hip, knee), shape (3,), the same on every leg."""
    @property
    def kd(self) -> _Array:
        """Velocity gains [N m s/rad] of (abad, hip, knee), shape (3,), the same on every leg."""
    @property
    def name(self) -> str:
        """The controller's name in recordings and run summaries: "joint_pd_stand"."""

class _WalkCommand(TypedDict):
    vx: float
    vy: float
    yaw_rate: float

class _QpTick(TypedDict):
    solved: bool
    iterations: int
    solve_time: float

class _Telemetry(TypedDict):
    t: float
    stride_phase: _Array
    leg_mode: tuple[str, str, str, str]
    desired_com: _Array
    com: _Array
    desired_euler: _Array
    desired_velocity: _Array
    wrench: _Array
    qp_forces: _Array
    measured_forces: _Array
    footholds: _Array
    desired_feet: _Array
    qp: _QpTick | None
    support_margin: float | None

class _ControllerFaults(TypedDict):
    ik: int
    contact_recoveries: int
    qp_failures: int
    qp_solves: int

@final
class ForceDistributionController:
    """Framework 2 of the thesis (section 4.3): motion planning and control by optimal force
    distribution, commanded by the forward velocity ``vx`` [m/s], the lateral velocity ``vy``
    [m/s] (positive left) and the yaw rate ``yaw_rate`` [rad/s] (positive counter-clockwise),
    in the heading frame.

    Every control period the gait scheduler (4.3.1: a trot with all-stance phases, T = 0.8 s,
    T_sw = 0.3 s) picks the swing legs; swing feet go to the footholds of (4-13)-(4-17) along
    the ellipse (4-18)-(4-33) under a joint PD (4-38); the pose finder (4-34)-(4-37) and the
    virtual model (4-39) give the wrench the stance feet must apply, the QP (4-40)-(4-43) (see
    ``ForceDistribution``) distributes it over them and (4-44) turns the forces into joint
    torques. A foot in stance by the schedule that senses no force moves straight down until it
    does (4.3.4).

    ``params``: a dict of ``ForceDistributionParams`` fields (the keys of ``ctrl.params``, with
    nested dicts for ``gait``, ``vmc`` and ``qp``); missing keys keep the defaults (section
    4.3.10 and Tables 4-2 to 4-4, with the changes argos measured, documented in the Rust
    docs). ``model`` defaults to ``RobotModel.argos()``. Raises ControllerError for an unknown
    key, a value of the wrong type, NaN, infinity or a value outside its domain, and for a
    command that is not finite or beyond |vx|, |vy| <= 3 m/s, |yaw_rate| <= 3 rad/s.

    The controller keeps state (gait clock, leg modes, integral terms, fault counts), changed
    by ``update`` and by ``Sim.run``, which runs it in Rust without Python per step (its
    ``reset``, called at the start of every run, restarts the gait from standing):

    >>> ctrl = argos.ForceDistributionController(vx=0.4)
    >>> sim = argos.Sim()
    >>> sim.reset_standing(ctrl.initial_joint_angles())
    >>> summary = sim.run(ctrl, 10.0)
    >>> summary["steady_mean_base_velocity"][0]  # about 0.4 m/s forward
    """

    def __new__(
        cls,
        vx: float = 0.4,
        vy: float = 0.0,
        yaw_rate: float = 0.0,
        params: Mapping[str, Any] | None = None,
        model: RobotModel | None = None,
    ) -> ForceDistributionController: ...
    def update(self, t: float, obs: Mapping[str, Any]) -> _JointCommand:
        """The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
        ``Sim.step`` / ``Sim.observe`` returns; ``base_euler`` is ignored): a dict of 12-arrays
        ``q_des`` [rad], ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff``
        [N m], so ``sim.step(**cmd)`` applies it (stance legs are torque-controlled: kp = kd = 0).

        The first call after construction calls ``reset(obs)``. A missing key or a wrong length
        raises InvalidInputError; NaN or infinity in ``obs`` or ``t`` raises ControllerError.
        """
    def reset(self, obs: Mapping[str, Any]) -> None:
        """Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
        the first ``update``): restarts the gait clock (all legs stand for the settle time), takes
        the desired yaw and the ground height from ``obs`` and clears the integral terms.
        """
    def set_command(self, vx: float, vy: float = 0.0, yaw_rate: float = 0.0) -> None:
        """Changes the command (takes effect at the next tick): forward ``vx`` and lateral ``vy``
        [m/s], ``yaw_rate`` [rad/s]. Raises ControllerError (keeping the old command) for a value
        that is not finite or beyond 3.
        """
    @property
    def command(self) -> _WalkCommand:
        """The current command as a dict: ``vx``, ``vy`` [m/s], ``yaw_rate`` [rad/s]."""
    def initial_joint_angles(self) -> _Array:
        """The joint angles of the nominal stance (Table 4-3: hip -36 deg, knee 72 deg) [rad],
        shape (12,), for starting a run (``sim.reset_standing(ctrl.initial_joint_angles())``).
        """
    @property
    def com_height(self) -> float:
        """Desired CoM height above the ground [m] (the nominal stance's)."""
    @property
    def params(self) -> dict[str, Any]:
        """The parameters as a dict of ``ForceDistributionParams`` fields (nested dicts ``gait``,
        ``vmc``, ``qp``), so ``ForceDistributionController(params=ctrl.params)`` builds the same
        controller.
        """
    @property
    def faults(self) -> _ControllerFaults:
        """The recoverable faults survived since the controller was built, as a dict: ``ik``
        (position targets out of reach), ``contact_recoveries`` (stance feet that lost contact
        and were moved down, 4.3.4), ``qp_failures`` (QP solves that fell back), plus
        ``qp_solves``.
        """
    @property
    def telemetry(self) -> _Telemetry:
        """The internals of the last tick as a dict (world frame): ``t`` [s], ``stride_phase`` (4,),
        ``leg_mode`` (4 of "swing", "stance", "recovery"), ``desired_com``, ``com`` [m],
        ``desired_euler`` [rad], ``desired_velocity`` [m/s] (3,), ``wrench`` (6,) (force [N],
        torque about the CoM [N m]), ``qp_forces``, ``measured_forces`` [N], ``footholds``,
        ``desired_feet`` [m] (4, 3), ``qp`` (``{solved, iterations, solve_time}`` or None).
        """
    @property
    def name(self) -> str:
        """The controller's name in recordings and run summaries: "force_distribution"."""

@final
class OcpQp:
    """A stage-structured QP of optimal control over N stages:

        min  sum_k 1/2 x_k' Q_k x_k + u_k' S_k x_k + 1/2 u_k' R_k u_k + q_k' x_k + r_k' u_k
        s.t. x_{k+1} = A_k x_k + B_k u_k + c_k,   C_k x_k + D_k u_k <= d_k,   x_0 given

    ``stages``: N + 1 dicts (the last without controls or dynamics) of NumPy arrays ``Q`` (nx, nx)
    (required: it gives the stage's state dimension), ``R`` (nu, nu) (gives nu; absent: no
    controls), ``S`` (nu, nx), ``q``, ``r``, ``A`` (nx', nx), ``B`` (nx', nu), ``c`` (nx') and
    ``C`` (nc, nx), ``D`` (nc, nu), ``d`` (nc) (``d`` gives nc); missing entries are zeros.
    Dimensions may change from stage to stage. ``x0``: the initial state. ``tol``, ``max_iter``:
    the interior point's tolerance on its scaled residuals and iteration limit.

    ``solve()`` runs argos's interior point on a Riccati recursion (its cost is linear in N;
    docs/mpc.md) in Rust. Raises InvalidInputError for shapes that do not fit, NaN or infinity, or
    a stage that is not convex in its controls once the dynamics are eliminated.

    >>> qp = argos.OcpQp([{"Q": np.eye(2), "R": np.eye(1), "A": A, "B": B}] * 10 + [{"Q": P}], x0)
    >>> sol = qp.solve()  # {"status", "iterations", "objective", "x", "u", "multipliers", ...}
    """

    def __new__(
        cls,
        stages: Sequence[Mapping[str, Any]],
        x0: ArrayLike,
        tol: float = 1e-8,
        max_iter: int = 50,
    ) -> OcpQp: ...
    def solve(self, warm: bool = False) -> dict[str, Any]:
        """Solves (cold, or ``warm=True`` from this object's previous solution) and returns a dict:
        ``status`` ("solved" or "max_iterations"), ``iterations``, ``objective``,
        ``primal_residual``, ``dual_residual``, ``mu``, and the lists ``x`` (N + 1 states),
        ``u`` (N controls), ``multipliers`` (N + 1 inequality multipliers), NumPy arrays.
        """
    @property
    def horizon(self) -> int:
        """The horizon N."""
    @property
    def stages(self) -> list[dict[str, _Array]]:
        """The stages as dicts of NumPy arrays (the keys of the constructor, all present)."""
    @property
    def x0(self) -> _Array:
        """The initial state x_0."""
    def stacked(self) -> dict[str, Any]:
        """The problem as one QP in z = (x_1 ... x_N, u_0 ... u_{N-1}), for a general solver: a dict
        of dense NumPy arrays ``P`` (symmetric), ``q``, ``A``, ``b`` (the dynamics, A z = b),
        ``G``, ``h`` (G z <= h) and the float ``constant`` (the objective's terms in x_0 alone):
        minimise 1/2 z' P z + q' z + constant.
        """

@final
class MpcController:
    """The MPC walking controller: the convex MPC of Di Carlo et al. (thesis 5.2's future work)
    on argos's Riccati QP, re-planned at 100 Hz, with framework 2's leg layer (footholds, swing,
    contact handling, stance torques at the control rate), commanded by ``vx``, ``vy`` [m/s]
    and ``yaw_rate`` [rad/s], walking ``gait``: "trot" (default), "pace", "bound", "pronk",
    "walk" or "stand". ``params``: a dict of ``MpcParams`` fields over the robot's defaults
    (``legs``: framework 2's parameters, ``mpc``: horizon, dt, update_period, weights, friction,
    ``gait_changes``); ``model``: the robot (default Argos). Raises ControllerError for a bad
    command, gait or parameter.

    >>> ctrl = argos.MpcController(vx=1.0, gait="bound")
    >>> sim = argos.Sim()
    >>> sim.reset_standing(ctrl.initial_joint_angles())
    >>> summary = sim.run(ctrl, 5.0)
    >>> ctrl.plan["states"].shape  # (11, 12): the predicted CoM, velocity, angles, rates
    """

    def __new__(
        cls,
        vx: float = 0.4,
        vy: float = 0.0,
        yaw_rate: float = 0.0,
        gait: Literal["trot", "pace", "bound", "pronk", "walk", "stand"] = "trot",
        params: Mapping[str, Any] | None = None,
        model: RobotModel | None = None,
    ) -> MpcController: ...
    def update(self, t: float, obs: Mapping[str, Any]) -> _JointCommand:
        """The joint command for time ``t`` [s] given the observation ``obs``, as
        ``ForceDistributionController.update``.
        """
    def reset(self, obs: Mapping[str, Any]) -> None:
        """Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it): restarts
        the gait and the gait changes, forgets the last plan.
        """
    def set_command(self, vx: float, vy: float = 0.0, yaw_rate: float = 0.0) -> None:
        """Changes the command (takes effect at the next tick), as
        ``ForceDistributionController.set_command``.
        """
    def set_gait(self, gait: Literal["trot", "pace", "bound", "pronk", "walk", "stand"]) -> None:
        """Changes the gait while walking ("trot", "pace", "bound", "pronk", "walk", "stand"): it
        takes over at the next stride boundary. Raises ControllerError for an unknown name.
        """
    @property
    def command(self) -> _WalkCommand:
        """The current command as a dict: ``vx``, ``vy`` [m/s], ``yaw_rate`` [rad/s]."""
    @property
    def gait(self) -> dict[str, Any]:
        """The gait schedule now as a dict: ``period``, ``swing_duration`` [s], ``offsets`` (4,)."""
    def initial_joint_angles(self) -> _Array:
        """The joint angles of the nominal stance [rad], shape (12,), for starting a run."""
    @property
    def params(self) -> dict[str, Any]:
        """The parameters it was built with, as a dict of ``MpcParams`` fields."""
    @property
    def qp(self) -> OcpQp:
        """The MPC's last QP as an ``OcpQp`` with the MPC's tolerance and iteration limit (solve it
        again, or hand ``qp.stacked()`` to another QP solver).
        """
    @property
    def plan(self) -> dict[str, Any]:
        """The last plan: ``states`` (N + 1, 12) (CoM position [m], velocity [m/s], roll, pitch,
        yaw [rad], angular velocity [rad/s], world frame) and ``forces`` (N, 4, 3) [N] on each
        foot at each step of the horizon, ``dt`` [s] the step.
        """
    @property
    def faults(self) -> dict[str, int]:
        """The recoverable faults survived, as ``ForceDistributionController.faults``
        (``qp_failures``: MPC solves that did not converge; the previous plan or the force QP
        took over).
        """
    @property
    def telemetry(self) -> _Telemetry:
        """The internals of the last tick, as ``ForceDistributionController.telemetry``
        (``qp_forces``: the MPC's forces now, ``wrench``: their sum and moment about the CoM).
        """
    @property
    def name(self) -> str:
        """The controller's name in recordings and run summaries: "mpc"."""

class _ForceQpParams(TypedDict):
    wrench_weights: list[float]
    force_weight: float
    mu: float
    f_min: float
    f_max: float | None

@final
class ForceDistribution:
    """The force-distribution QP of thesis 4.3.8, (4-40)-(4-43), solved with Clarabel:
    minimise (A x - b)^T S (A x - b) + x^T W x subject to F_min <= F_z,i <= F_max,
    |F_x,i| <= mu F_z,i and |F_y,i| <= mu F_z,i, over the ground reaction forces x of the stance
    feet only; A = [I ...; [r_i]x ...] (4-42) maps them to the force and the torque about the
    CoM, b is the desired wrench. Axes x forward, y left, z up (z the ground normal).

    ``params``: a dict of ``ForceQpParams`` fields: ``wrench_weights`` S of (F_x, F_y, F_z, T_x,
    T_y, T_z) (default 1, 1, 1, 20, 20, 5: Table 4-4 in argos axes), ``force_weight`` W (1e-5),
    ``mu`` (0.8), ``f_min`` [N] (2) and ``f_max`` [N] (None: three times the weight of
    ``model``, which defaults to ``RobotModel.argos()``). Raises ControllerError for an unknown
    key or a value outside its domain. One solver per stance set is kept and updated in place,
    as in the controller.
    """

    def __new__(
        cls,
        params: Mapping[str, Any] | None = None,
        model: RobotModel | None = None,
    ) -> ForceDistribution: ...
    def solve(self, stance: Sequence[bool], r: ArrayLike, wrench: ArrayLike) -> tuple[_Array, bool, int]:
        """Distributes ``wrench`` = (F_x, F_y, F_z [N], T_x, T_y, T_z [N m]), the force and the
        torque about the CoM, over the feet flagged in ``stance`` (4 bools, FL, FR, RL, RR) at
        the contact points ``r`` [m], shape (4, 3), relative to the CoM (rows of swing feet are
        ignored).

        Returns ``(forces, solved, iterations)``: the ground reaction forces [N], shape (4, 3),
        zero for swing feet; whether Clarabel solved the QP; its interior-point iterations. If
        it did not solve, the forces are the last good ones of this stance set (or the weight
        split evenly) and ``faults`` counts it. A wrong length, NaN or infinity raises
        InvalidInputError.
        """
    def objective(self, stance: Sequence[bool], r: ArrayLike, wrench: ArrayLike, forces: ArrayLike) -> float:
        """The objective (4-40), (A x - b)^T S (A x - b) + x^T W x, of ``forces`` [N], shape (4, 3),
        for ``stance``, ``r`` and ``wrench`` as in ``solve`` (rows of swing feet are ignored).
        """
    def feasible(self, stance: Sequence[bool], forces: ArrayLike, tol: float = 1e-6) -> bool:
        """Whether ``forces`` [N], shape (4, 3), satisfy the constraints of (4-40) to ``tol`` [N]
        for the feet flagged in ``stance`` (swing feet must have exactly zero force).
        """
    @property
    def f_max(self) -> float:
        """F_max, the upper bound of every normal force [N]."""
    @property
    def faults(self) -> int:
        """Solves that fell back (not solved) since the QP was built."""
    @property
    def params(self) -> _ForceQpParams:
        """The parameters as a dict of ``ForceQpParams`` fields (``f_max`` None: three times the
        weight), so ``ForceDistribution(params=qp.params)`` builds the same QP.
        """

def read_run(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Reads an MCAP run written by argos (the CLI's ``--out`` or ``Sim.start_recording``) into
    NumPy arrays, one row per recorded control period: ``t`` (N,) [s]; ``q``, ``qd``, ``tau``,
    ``q_des``, ``qd_des``, ``kp``, ``kd``, ``tau_ff`` (N, 12); ``base_position``,
    ``base_euler``, ``base_linear_velocity``, ``base_angular_velocity`` (N, 3);
    ``base_orientation`` (N, 4) as (w, x, y, z); ``foot_forces`` and ``foot_positions``
    (N, 4, 3); ``contact`` (N, 4) bool; ``config_toml`` (str) and ``summary`` (dict, or None if
    the file was cut short). Raises RecordError for a missing or foreign file.

    The controller's internals, one row per recorded period of a controller that reports them
    (``ForceDistributionController``; M = 0 rows otherwise): ``controller_t`` (M,) [s], the
    time of the control tick (one control period before ``t``, the time after its step);
    ``stride_phase`` (M, 4); ``leg_mode`` (M, 4) uint8, 0 swing, 1 stance (force control),
    2 contact-loss recovery; ``desired_com`` and ``com`` (M, 3) [m]; ``wrench`` (M, 6), the
    virtual wrench (force [N], torque about the CoM [N m]); ``qp_forces`` (M, 4, 3) [N];
    ``footholds`` (M, 4, 3) [m]; ``qp_solve_time`` (M,) [s], NaN where no QP ran.

    The state estimate the controller ran on, one row per recorded period of a run on the
    estimate (K = 0 rows otherwise; the ``base_*`` arrays are always the truth):
    ``estimate_t`` (K,) [s], the control tick's time; ``estimate_position``,
    ``estimate_euler`` [rad], ``estimate_linear_velocity`` [m/s] and their standard deviations
    ``estimate_position_sd``, ``estimate_velocity_sd`` (K, 3).
    """

def report(
    path: str | os.PathLike[str],
    out: str | os.PathLike[str],
    title: str | None = None,
) -> dict[str, Any]:
    """Writes the report of a recorded run (``argos report``): the thesis's figures as PNGs into
    ``out`` (created if missing) and ``index.md`` / ``index.html`` with the run's summary.
    Figures: ``com_position``, ``com_velocity``, ``orientation`` (simulated, desired, planned),
    ``joint_angles``, ``joint_velocities`` (desired vs actual), ``joint_torques`` (with the
    URDF's limits), ``foot_trajectories``, ``foot_forces`` (measured vs QP vs planned),
    ``body_wrench`` (virtual vs of the measured foot forces), ``top_view`` (support polygons),
    ``tracking_error`` (tracked plans). Figures without data in the run are listed in
    ``skipped`` with the reason. Returns a dict: ``dir``, ``figures`` (list of dicts with
    ``file``, ``caption``, ``thesis``), ``skipped`` (list of (file, why)), ``index_md``,
    ``index_html``, ``title``. Raises RecordError for a missing or foreign file, ArgosError if
    a figure cannot be drawn (e.g. no TrueType font).
    """

class _WalkFaults(TypedDict):
    ik: int
    contact_recoveries: int
    qp_failures: int

def walk(
    controller: Literal["vmc", "force_distribution", "mpc", "toe"] = "vmc",
    vx: float = 0.4,
    vy: float = 0.0,
    yaw_rate: float = 0.0,
    duration: float = 10.0,
    terrain: Literal["flat", "ramp", "hill", "step"] = "flat",
    angle_deg: float = 10.0,
    step_height: float = -0.03,
    pushes: Sequence[Sequence[float]] | None = None,
    params: Mapping[str, Any] | None = None,
    sim_config: SimConfig | None = None,
    record: str | os.PathLike[str] | None = None,
    record_rate: float = 250.0,
    robot: str | RobotModel | None = None,
    estimator: bool | Mapping[str, Any] | None = None,
    gait: Literal["trot", "pace", "bound", "pronk", "walk", "stand"] | None = None,
    gaits: str | Sequence[tuple[str, float]] | None = None,
) -> dict[str, Any]:
    """Walks Argos in the simulator with a thesis framework, as the CLI's ``argos walk`` does
    (the steps of ``argos::walk::walk``, entirely in Rust with the GIL released), and returns the
    run as NumPy arrays, collected while it runs.

    ``controller``: "vmc" (alias "force_distribution"; framework 2 of 4.3, optimal force
    distribution, commanded by ``vx``, ``vy`` [m/s] and ``yaw_rate`` [rad/s]), "mpc" (the
    convex MPC of Di Carlo et al. on argos's Riccati QP with framework 2's leg layer, the same
    command; ``gait``: "trot" (default), "pace", "bound", "pronk", "walk" or "stand";
    ``gaits``: changes while walking, "trot:0,bound:5" or ``[("bound", 5.0), …]``, each at the
    first stride boundary after its time) or "toe" (framework 1 of 4.2, toe trajectories at its
    fixed stride; the command is checked but not used). ``duration``: simulated time [s]. ``terrain``: "flat"; "ramp" (level to x = 1 m, then
    a 5 m ramp of ``angle_deg`` [deg], negative downhill); "hill" (up a 3 m ramp of
    ``angle_deg`` from x = 1 m, then down again); "step" (a step of ``step_height`` [m] at
    x = 1.5 m, negative down). ``pushes``: a sequence of ``(fx, fy, start, duration)`` [N, N, s,
    s], world-frame forces on the trunk. ``params``: a dict of the controller's parameters (the
    keys of ``ForceDistributionController.params``, or of ``ToeTrajectoryParams``: those of
    ``ToeTrajectoryController.params``); missing keys keep the defaults. ``sim_config``: a
    ``SimConfig`` instead of the default ground (vmc: that of 2.5.2; toe: that of 4.2.3, damping
    1e3 N s/m); a ``terrain`` other than "flat" and the ``pushes`` are applied on top.
    ``record``: an MCAP file to record the run to as well (open it in Foxglove; ``read_run``
    reads back the arrays returned). ``record_rate`` [Hz]: rows per simulated second.
    ``robot``: the robot, a name (``known_robots()``) or a ``RobotModel`` (default Argos); for
    another robot framework 2's parameters and the simulator's substeps are carried over from
    Argos's (``ForceDistributionParams::for_robot``, docs/robots.md), ``params`` on top.
    ``estimator``: True to run the controller on the state estimate from the IMU, the joint
    encoders and the contact switches instead of the simulator's true base state, or a dict of
    the estimator's parameters over its defaults (docs/estimation.md); the returned robot
    arrays stay the truth.

    Returns the dict of ``read_run`` (robot arrays of N rows; the controller's internals
    ``controller_t``, ``stride_phase``, ``leg_mode`` (0 swing, 1 stance, 2 recovery),
    ``desired_com``, ``com``, ``wrench``, ``qp_forces``, ``footholds``, ``qp_solve_time``, with
    no rows for "toe") with ``summary``: the run summary (the keys of ``Sim.run``'s, among them
    ``steady_mean_base_velocity``, ``steady_mean_yaw_rate`` [rad/s], ``fell`` and ``qp``:
    ``{solves, failures, median_us, p99_us, max_iterations}``, None for "toe"); ``faults``:
    ``{ik, contact_recoveries, qp_failures}``; ``command``: ``{vx, vy, yaw_rate}``; with an
    estimator, ``estimator_faults``: ``{imu_rejected, imu_missing, covariance_repairs, slips,
    update_failures}``.

    Raises InvalidInputError for an unknown controller or terrain, NaN or infinity in the
    terrain or the pushes, a negative push time or a non-positive ``record_rate``;
    ControllerError for a bad command (not finite, |vx|, |vy| > 3 m/s, |yaw_rate| > 3
    rad/s), a non-positive ``duration``, an unknown, mistyped or out-of-range parameter, or a
    controller that fails 50 times in a row; SimError for a rejected configuration or a diverged
    step; RecordError if the file cannot be written; KeyboardInterrupt on Ctrl-C. An exception
    raised after the run started carries its summary as ``summary`` (the recording is finished).

    >>> run = argos.walk(vx=0.4, duration=10.0)
    >>> run["summary"]["steady_mean_base_velocity"][0]  # m/s forward
    >>> run["qp_forces"].shape  # (2500, 4, 3) at 250 Hz
    >>> run = argos.walk(terrain="step", pushes=[(0.0, 100.0, 4.0, 0.2)], record="walk.mcap")
    """

def known_robots() -> list[str]:
    """The names ``RobotModel.named`` knows: "argos" first, then the robots found in
    ``ARGOS_ROBOT_PATH`` and ``assets/robots``."""

def thesis_stance() -> _Array:
    """The joint configuration of the thesis statics (2-44)-(2-46) on all four legs [rad],
    shape (12,): abad 0, hip -pi/4, knee pi/2.
    """

def rotation_from_euler(euler: ArrayLike) -> _Array:
    """Rotation matrix body -> world, shape (3, 3), of Euler ZYX angles ``euler`` =
    [roll, pitch, yaw] [rad]: R = Rz(yaw) Ry(pitch) Rx(roll).
    """

def euler_from_rotation(rotation: ArrayLike) -> _Array:
    """Euler ZYX angles [roll, pitch, yaw] [rad], shape (3,), of a rotation matrix body -> world
    (pitch in [-pi/2, pi/2]).
    """

def euler_rate_map(euler: ArrayLike) -> _Array:
    """The Euler-rate map E(theta) of (2-29), shape (3, 3): thetadot = E(theta) omega with omega
    the angular velocity in the world frame [rad/s], for ``euler`` = [roll, pitch, yaw] [rad].
    Raises SingularityError at pitch = +-90 deg.
    """

class _TrotTerrain(TypedDict):
    kind: Literal["flat", "step"]
    x: NotRequired[float]
    height: NotRequired[float]
    width: NotRequired[float]

class _TrotPoints(TypedDict):
    t: _Array
    states: _Array
    feet: _Array
    forces: _Array
    contact: _BoolArray

def optimize(
    vx: float = 0.4,
    *,
    steps: int = 4,
    h: float | None = None,
    swing_segments: int = 2,
    double_support_segments: int = 1,
    rotate_foot_box: bool = False,
    force_continuity: bool = False,
    terrain: Literal["flat"] | _TrotTerrain | None = None,
    robot: str | RobotModel | None = None,
    final_x_min: float | None = None,
    phase_bounds: tuple[float, float] | None = None,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: Literal["monotone", "adaptive"] = "monotone",
    bound_mult_init: Literal["constant", "mu-based"] = "constant",
) -> TrotPlan:
    """The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F), solved by argos's
    interior point in Rust (``argos::to::trot``, the GIL released): single-rigid-body dynamics
    by Hermite-Simpson collocation on segments of ``h`` [s], the feet parameterised by phase
    (one constant position per stance on the terrain, the swing points as variables), the foot
    box of Table 4-6, the friction pyramid, Appendix F's bounds, objective (4-50) and initial
    guess. Axes are argos's (x forward, y left, z up); the state is [r, rdot, theta, omega]
    (12): position, velocity, Euler ZYX [roll, pitch, yaw], world angular velocity.

    ``vx``: the target mean forward velocity [m/s] (the reference x(t) = vx t and the initial
    velocity). ``robot``: None for Appendix F's numbers (mass, inertia, nominal feet and height,
    as the thesis), or a ``RobotModel`` or a robot's name (``known_robots()``) for its numbers plus the swing shaping (8 cm
    apex) and tangential-force weight that a plan meant to be tracked needs (``argos optimize``
    without ``--thesis``; see docs/trajectory_optimization.md). ``final_x_min``: a hard lower
    bound on the final CoM x [m] (Appendix F's x reference is only a cost). ``phase_bounds``:
    ``(min_factor, max_factor)`` for free phase durations (thesis ref. [63]): each phase of the
    gait (a run of segments with one contact set) lasts between these factors of its nominal
    duration, 0 < min_factor <= 1 <= max_factor, the horizon fixed; ``t`` and the evaluators
    then follow the plan's unequal segments, ``phase_durations`` lists them. ``steps``: gait cycles of the trot, each ``2 swing_segments + 2
    double_support_segments`` segments (Appendix F: 4 of 2 + 1, h = 0.3 s: 24 segments, 7.2 s);
    ``h`` [s] defaults to 0.3 for Argos and to 0.3 s × sqrt(leg length ratio) for another ``robot``.
    ``rotate_foot_box``: the foot box in the body frame with the body rotation, as (4-60) writes
    it (False: without it, as Appendix F). ``force_continuity``: C1 continuity of the force
    between the quadratic pieces of a stance (4.4.13). ``terrain``: None or "flat", or
    ``{"kind": "step", "x": x_step, "height": height, "width": width}`` [m], a step smoothed by a
    logistic of length ``width``. ``tol``, ``max_iter``, ``verbose``: the interior point's
    tolerance, iteration limit and per-iteration log (stderr); ``barrier``: its barrier strategy,
    "monotone" (IPOPT's default) or "adaptive" (IPOPT's ``mu_strategy adaptive``; on the trot
    19 iterations instead of 25, each with one more, coarse, linear solve; 168 on the 5 cm
    step). ``bound_mult_init``: the cold start's bound multipliers, "constant" (1, IPOPT's
    default) or "mu-based" (mu_init over each bound's gap, IPOPT's ``bound_mult_init_method``;
    on the flat trot 17-19 iterations instead of 23-25, as IPOPT with it; 113 instead of 55 with
    free phase durations).

    Returns the ``TrotPlan``. Raises ValueError for an invalid setup (NaN or infinite ``vx``,
    ``h`` <= 0, ``steps`` = 0, a swing of zero segments, a negative count, an unknown or invalid
    terrain, ``tol`` <= 0, an unknown ``barrier`` or ``bound_mult_init``) and OptimizeError when the solver stops without an optimal point.

    >>> plan = argos.optimize(0.4)
    >>> plan.objective, plan.iterations, plan.mean_vx  # 799.28, 41, 0.3878
    >>> plan.state(1.5)[3]  # planned v_x at t = 1.5 s
    """

@final
class TrotPlan:
    """A solved trot of ``argos.optimize``: the plan at its 2N + 1 collocation points (every h/2)
    as NumPy arrays, its interpolants as evaluators, and the solver's statistics.

    Evaluators take a time ``t`` [s] as a number (result shape ``(k,)``) or an array of any
    shape ``S`` (result shape ``S + (k,)``), clamped to the horizon [0, T]: ``state`` by the
    cubic Hermite interpolant of the collocation (4-72), ``foot`` constant in stance and the
    Lagrange polynomial through a swing's points (4-82), ``force`` by one quadratic per segment
    (4-70). Legs are ``"FL"``, ``"FR"``, ``"RL"``, ``"RR"`` or their indices 0-3.
    """

    def track(
        self,
        hold: float = 1.0,
        sim_config: SimConfig | None = None,
        record: str | os.PathLike[str] | None = None,
    ) -> dict[str, Any]:
        """Tracks the plan in the simulator (``argos optimize --track``, thesis 4.4.13's future
        work): ``argos.ctrl.PlanTracker`` (stance legs: the plan's forces plus a base PD through
        the force-distribution QP, mapped by (4-44); swing legs: the plan's foot polynomials by
        IK and a joint PD) for the plan's horizon, then ``hold`` [s] standing. The plan is
        shifted to the robot's start. ``sim_config``: the simulator (default ``SimConfig()``);
        ``record``: an MCAP path for the run with the plan beside it (``argos.report`` draws
        both). Plans made with ``robot=`` are tracked on that robot, Appendix F plans on Argos:
        those leave their swing feet on the ground (their swing points sit at the box centres)
        and use the thesis's mass, so the robot falls following them (measured: 1.5 m off at
        0.4 m/s); plan with ``robot=`` to track.

        Returns a dict: ``final_position_error`` (horizontal CoM error at the plan's end [m]),
        ``max_position_error``, ``hold_position_error`` (after the hold), ``final_planned`` and
        ``final_actual`` (CoM [m]), ``mean_vx`` [m/s], ``fell``, ``faults`` (ik,
        contact_recoveries, qp_failures), ``summary`` (the run summary), and arrays over the
        plan's horizon, one row per control period: ``t`` (N,) [s], ``planned`` (N, 12) (the
        plan's state, shifted), ``com``, ``euler``, ``velocity`` (N, 3), ``feet`` and ``forces``
        (N, 4, 3), ``tau`` (N, 12). Raises ControllerError, SimError or RecordError.
        """

    @property
    def t(self) -> _Array:
        """Times of the collocation points [s], shape (2N + 1,): 0, h/2, h, ..., T."""
    @property
    def states(self) -> _Array:
        """States [x, y, z, vx, vy, vz, roll, pitch, yaw, wx, wy, wz] at the points, shape
        (2N + 1, 12) [m, m/s, rad, rad/s].
        """
    @property
    def derivatives(self) -> _Array:
        """The state derivatives (the SRBD right-hand side) at the points, shape (2N + 1, 12)."""
    @property
    def feet(self) -> _Array:
        """World foot positions at the points, shape (2N + 1, 4, 3) [m], legs FL, FR, RL, RR."""
    @property
    def forces(self) -> _Array:
        """Foot forces (ground on robot, world frame) at the points, shape (2N + 1, 4, 3) [N]; zero
        in swing and at touch-down and lift-off.
        """
    @property
    def contact(self) -> _BoolArray:
        """Whether each foot is in stance at the points, shape (2N + 1, 4) (a touch-down or
        lift-off point counts as stance).
        """
    @property
    def schedule(self) -> dict[str, Any]:
        """The contact schedule: ``{"h": h, "legs": [[{"contact": bool, "segments": n}, ...] x 4]}``,
        the phases of each leg (FL, FR, RL, RR) in time order.
        """
    @property
    def setup(self) -> dict[str, Any]:
        """The whole setup of the problem as a dict (mass, inertia, nominal feet, foot box,
        friction, force bounds, weights, schedule, terrain, ...), argos axes, SI units.
        """

    @property
    def phase_durations(self) -> _Array:
        """The duration of each phase of the gait [s] (a run of segments with one contact set), in
        order: the nominal ones (segments x h) unless the plan was made with ``phase_bounds``.
        """

    @property
    def h(self) -> float:
        """Nominal segment duration h [s] (free phase durations scale it per phase)."""

    @property
    def num_segments(self) -> int:
        """Number of segments N."""
    @property
    def duration(self) -> float:
        """Horizon T = N h [s]."""
    @property
    def vx(self) -> float:
        """The target forward velocity vx [m/s] the plan was optimised for."""
    @property
    def status(self) -> Literal["optimal", "target_reached"]:
        """The solver's status: "optimal" (or "target_reached")."""
    @property
    def iterations(self) -> int:
        """Interior-point iterations."""
    @property
    def objective(self) -> float:
        """The objective (4-50) at the solution."""
    @property
    def max_violation(self) -> float:
        """Largest violation of a constraint or bound at the solution."""
    @property
    def violations(self) -> dict[str, float]:
        """The largest violation per constraint group, ``{group name: violation}``."""
    @property
    def mean_vx(self) -> float:
        """Mean planned forward velocity [m/s]: the mean of v_x of the state interpolant at 1000
        uniform instants of [0, T], as Appendix F computes it (Table 4-7).
        """
    @property
    def num_variables(self) -> int:
        """Decision variables of the NLP."""
    @property
    def num_constraints(self) -> int:
        """Constraint rows of the NLP."""
    @property
    def solve_time(self) -> float:
        """Wall-clock time of the solve [s] (building the NLP excluded)."""
    @property
    def callback_time(self) -> float:
        """Of the solve time, the time in the callbacks (the derivatives) [s]."""
    @property
    def linear_solver_time(self) -> float:
        """Of the solve time, the time in KKT factorisations and solves [s]."""
    def state(self, t: ArrayLike) -> _Array:
        """The base state at ``t`` [s]: shape (12,), or ``t.shape + (12,)`` for an array."""
    def foot(self, leg: str | int, t: ArrayLike) -> _Array:
        """The world position of ``leg``'s foot at ``t`` [s]: shape (3,), or ``t.shape + (3,)``."""
    def force(self, leg: str | int, t: ArrayLike) -> _Array:
        """The force of ``leg``'s foot at ``t`` [s] [N]: shape (3,), or ``t.shape + (3,)``."""
    def samples(self, dt: float) -> _TrotPoints:
        """The plan every ``dt`` [s] from 0 to T (T included): a dict of arrays ``t`` (n,),
        ``states`` (n, 12), ``feet`` (n, 4, 3), ``forces`` (n, 4, 3) and ``contact`` (n, 4).
        Raises ValueError unless ``dt`` is positive and finite (and gives at most 1e7 samples).
        """
    def mean_velocity(self, samples: int = 1000) -> _Array:
        """Mean base velocity [vx, vy, vz] [m/s] of the state interpolant over ``samples`` uniform
        instants of [0, T] (ends included), shape (3,). Raises ValueError for ``samples`` < 2.
        """
    def to_json(self) -> str:
        """The setup and the solution (plan, statistics, violations) as a JSON string:
        ``{"setup": {...}, "plan": {"schedule", "states", "derivatives", "feet", "forces"},
        "status", "iterations", "objective", ...}``.
        """

# The native side of ``argos.nlp`` (the Python module documents the API and its types).

def _nlp_solve(
    objective: Callable[[_Array], float],
    gradient: Callable[[_Array], ArrayLike],
    x0: ArrayLike,
    *,
    constraints: Callable[[_Array], ArrayLike] | None = None,
    jacobian: Callable[[_Array], ArrayLike] | None = None,
    jacobian_structure: Any = None,
    hessian: Callable[[_Array, _Array, float], ArrayLike] | None = None,
    hessian_structure: Any = None,
    lb: ArrayLike | None = None,
    ub: ArrayLike | None = None,
    cl: ArrayLike | None = None,
    cu: ArrayLike | None = None,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> dict[str, Any]:
    """The native side of ``argos.nlp.solve`` (which documents it)."""

def _nlp_test_problem_names(*, include_infeasible: bool = False) -> list[str]:
    """The native side of ``argos.nlp.test_problem_names`` (which documents it)."""

def _nlp_solve_test_problem(
    name: str, *, tol: float = 1e-8, max_iter: int = 3000, verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> dict[str, Any]:
    """The native side of ``argos.nlp.solve_test_problem`` (which documents it)."""

def _nlp_two_link(
    method: str = "trapezoidal",
    *,
    setup: int = 1,
    free_time: bool = True,
    segments: int = 40,
    final_time: float | None = None,
    initial_guess: ArrayLike | None = None,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> dict[str, Any]:
    """The native side of ``argos.nlp.two_link`` (which documents it)."""

def _nlp_nmpc(
    solver: str = "rti",
    *,
    duration: float = 6.0,
    horizon: int = 20,
    dt: float = 0.05,
    x0: ArrayLike | None = None,
    goal_tolerance: float = 0.05,
    rti_converge_first: bool = True,
) -> dict[str, Any]:
    """The native side of ``argos.nlp.nmpc`` (which documents it)."""
