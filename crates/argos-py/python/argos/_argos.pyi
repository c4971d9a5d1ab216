"""Python bindings of argos-kin (import them from ``argos``)."""

import os
from typing import Final, Literal, Sequence, TypedDict, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

_Array = NDArray[np.float64]

__all__ = [
    "GRAVITY",
    "JOINTS",
    "LEGS",
    "ArgosError",
    "InvalidInputError",
    "JointLimitError",
    "Leg",
    "Lipm",
    "RobotModel",
    "SingularityError",
    "Srbd",
    "StaticsError",
    "UnreachableError",
    "UrdfError",
    "__version__",
    "euler_from_rotation",
    "euler_rate_map",
    "rotation_from_euler",
    "thesis_stance",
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

class InvalidInputError(ArgosError):
    """An input of the wrong length, containing NaN or infinity, an unknown name, or an invalid model parameter."""

class SingularityError(ArgosError):
    """The Euler ZYX rate map is singular (pitch = ±90°)."""

class StaticsError(ArgosError):
    """No static equilibrium with non-negative normal foot forces exists."""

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
        """Upper segment (thigh) length l1, hip joint to knee joint [m]."""
    @property
    def l2(self) -> float:
        """Lower segment (calf) length l2, knee joint to foot centre [m]."""
    @property
    def l3(self) -> float:
        """Roll segment length l3, abduction axis to the hip joint, lateral [m]."""
    @property
    def knee_offset(self) -> float:
        """Knee offset theta [rad]: th2eq = knee - theta."""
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
    def from_urdf(path: str | os.PathLike[str]) -> RobotModel:
        """Loads a robot from a URDF file (str or os.PathLike). Raises UrdfError."""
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
