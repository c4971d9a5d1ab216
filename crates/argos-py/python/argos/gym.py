"""argos.gym: a Gymnasium environment of Argos walking on flat ground (:class:`ArgosWalk`).

Needs ``gymnasium`` (``pip install 'argos[gym]'``); importing this module without it raises an
ImportError that says so. Importing it registers the environment id ``argos/ArgosWalk-v0``
(1000 policy steps = 20 s per episode)::

    import gymnasium as gym
    import argos.gym

    env = gym.make("argos/ArgosWalk-v0")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

``gym.make("argos.gym:argos/ArgosWalk-v0")`` imports the module itself. :func:`walk_reward` is
the reward function on its own and :class:`RewardWeights` its weights.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

try:
    import gymnasium as _gym
    from gymnasium import spaces as _spaces
except ImportError as _err:  # pragma: no cover - exercised only without gymnasium
    raise ImportError(
        "argos.gym needs the 'gymnasium' package (>= 1.0), which is not installed: "
        "pip install 'argos[gym]' or pip install 'gymnasium>=1.0'"
    ) from _err

from . import _argos

__all__ = ["ENV_ID", "ArgosWalk", "RewardWeights", "walk_reward"]

ENV_ID = "argos/ArgosWalk-v0"
"""The registered id of :class:`ArgosWalk` (``gymnasium.make(ENV_ID)``)."""

#: Joint-target offsets [rad] per unit action: +-0.25 rad of hip rotation swings the foot of the
#: ~1 m leg (l1 + l2 = 1.07 m) by about +-0.25 m, a 0.5 m stride, enough for framework 2's
#: fastest trot (0.6 m/s x its 0.8 s period = 0.48 m per cycle).
DEFAULT_ACTION_SCALE = 0.25
#: Joint PD gains (same on all joints). kp = 1000 N m/rad is the lower end of the thesis's
#: joint PD of framework 1 (Table 4-1: 1000-2000 N m/rad): the ~40 N m static knee load of the
#: stance deflects a joint by 0.04 rad, and 0.12 rad of error saturates the 120 N m motors.
DEFAULT_KP = 1000.0
#: kd = 50 N m s/rad: a critically damped swing hip, kd / (2 sqrt(kp I)) = 0.95 with I = 0.7
#: kg m^2 about the hip axis (thigh 2.91 kg and calf 1.74 kg of the URDF, at the stance), the
#: lighter knee overdamped, and damping ratios of 0.2-0.4 for the stance modes (a quarter of the
#: 53 kg at 0.5-0.9 m lever arms, I = 3-11 kg m^2). Measured: the standing robot's fore-aft
#: sway (period ~1.2 s) loses about 60 % of its amplitude per cycle.
DEFAULT_KD = 50.0

_Range = Tuple[float, float]


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    """Weights and kernel widths of :func:`walk_reward` (all per policy step).

    Tracking terms (positive): ``lin_vel`` x exp(-|v_cmd,xy - v_xy|^2 / ``lin_vel_sigma``^2)
    with the velocities in the heading frame [m/s], and ``yaw_rate`` x exp(-(w_cmd - w_z)^2 /
    ``yaw_rate_sigma``^2) [rad/s]. ``lin_vel_sigma`` = 0.25 m/s: an error of 0.1 m/s keeps 85 %
    of the tracking reward, standing still under the 0.4 m/s command of the thesis (Table 4-7)
    only 8 %.

    Penalties (subtracted): ``lin_vel_z`` per (m/s)^2 of vertical trunk velocity (bouncing),
    ``ang_vel_xy`` per (rad/s)^2 of roll/pitch rate, ``orientation`` per unit of |g_xy|^2 (the
    body-frame gravity direction's horizontal part, sin^2 of the tilt), ``torque`` per
    (N m)^2 of sum tau^2 (the motors' copper losses scale with tau^2; the static stance costs
    about 5500 (N m)^2, i.e. 0.055), ``power`` per W of sum |tau qd| (mechanical power, ~100-300 W
    in a trot of the 53 kg robot), ``action_rate`` per unit of |a_t - a_{t-1}|^2 (a jerk
    regulariser; uniform random actions cost about 8 units).
    """

    lin_vel: float = 1.0
    lin_vel_sigma: float = 0.25
    yaw_rate: float = 0.5
    yaw_rate_sigma: float = 0.5
    lin_vel_z: float = 2.0
    ang_vel_xy: float = 0.05
    orientation: float = 1.0
    torque: float = 1e-5
    power: float = 2e-4
    action_rate: float = 0.01

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"RewardWeights.{f.name} must be a finite number >= 0, got {v!r}")
        if self.lin_vel_sigma <= 0.0 or self.yaw_rate_sigma <= 0.0:
            raise ValueError("RewardWeights: the kernel widths must be > 0")


def walk_reward(
    *,
    command: ArrayLike,
    velocity: ArrayLike,
    yaw_rate: float,
    gravity: ArrayLike,
    angular_velocity: ArrayLike,
    torque: ArrayLike,
    joint_velocity: ArrayLike,
    action: ArrayLike,
    previous_action: ArrayLike,
    weights: RewardWeights = RewardWeights(),
) -> dict[str, float]:
    """The reward terms of :class:`ArgosWalk`, weighted (penalties negative); the reward is
    their sum.

    ``command`` = (vx, vy [m/s], yaw_rate [rad/s]) in the heading frame; ``velocity`` the trunk's
    (vx, vy, vz) [m/s] in the heading frame (world frame turned by the trunk's yaw); ``yaw_rate``
    the trunk's world z angular velocity [rad/s]; ``gravity`` the unit gravity direction in the
    body frame (3,); ``angular_velocity`` the body-frame angular velocity [rad/s] (3,);
    ``torque`` [N m] and ``joint_velocity`` [rad/s] (12,); ``action`` and ``previous_action``
    (12,) in the action space's units. Returns ``{"lin_vel", "yaw_rate", "lin_vel_z",
    "ang_vel_xy", "orientation", "torque", "power", "action_rate"}`` (see
    :class:`RewardWeights`).
    """
    w = weights
    cmd = np.asarray(command, dtype=np.float64)
    v = np.asarray(velocity, dtype=np.float64)
    g = np.asarray(gravity, dtype=np.float64)
    om = np.asarray(angular_velocity, dtype=np.float64)
    tau = np.asarray(torque, dtype=np.float64)
    qd = np.asarray(joint_velocity, dtype=np.float64)
    da = np.asarray(action, dtype=np.float64) - np.asarray(previous_action, dtype=np.float64)
    e_xy = float(np.sum((cmd[:2] - v[:2]) ** 2))
    e_yaw = float((cmd[2] - yaw_rate) ** 2)
    return {
        "lin_vel": w.lin_vel * math.exp(-e_xy / w.lin_vel_sigma**2),
        "yaw_rate": w.yaw_rate * math.exp(-e_yaw / w.yaw_rate_sigma**2),
        "lin_vel_z": -w.lin_vel_z * float(v[2] ** 2),
        "ang_vel_xy": -w.ang_vel_xy * float(om[0] ** 2 + om[1] ** 2),
        "orientation": -w.orientation * float(g[0] ** 2 + g[1] ** 2),
        "torque": -w.torque * float(np.sum(tau**2)),
        "power": -w.power * float(np.sum(np.abs(tau * qd))),
        "action_rate": -w.action_rate * float(np.sum(da**2)),
    }


def _rotation(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix body -> world of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quat_wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class ArgosWalk(_gym.Env):
    """Argos (53 kg, 1.07 m legs) learning to trot on flat ground at a commanded velocity, in the
    argos simulator (:class:`argos.Sim`: Rapier multibody, compliant stick-slip foot contact of
    thesis 2.5.2, 120 N m torque-limited motor drivers).

    **Timing.** The policy acts at ``policy_rate`` = 50 Hz; the simulator integrates at
    ``physics_rate`` = 1 kHz, its default 1 ms step (the contact of 2.5.2 is stable there), with
    the joint PD evaluated at every 1 ms substep (``SimConfig.control_period`` = 1/50 s,
    ``substeps`` = 20: the decimation runs in Rust, one ``Sim.step`` per action).

    **Action** ``Box(-1, 1, (12,), float32)``, joints indexed ``3 * leg + joint`` (legs FL, FR,
    RL, RR; joints abad, hip, knee). Each is a joint-position target offset from the nominal
    stance q_nom (Table 4-3: abad 0, hip -36 deg, knee 72 deg; trunk 0.965 m above the ground):
    q_des = q_nom + ``action_scale`` a [rad] (0.25 rad per unit), held for the policy step and
    tracked by the motor drivers' PD tau = sat(kp (q_des - q) - kd qd, +-120 N m) with ``kp`` =
    1000 N m/rad and ``kd`` = 50 N m s/rad (module constants give the reasons). Finite actions
    outside [-1, 1] are clipped; an action of another shape, or with NaN or infinity, raises
    ValueError (the simulator is not stepped).

    **Observation** ``Box((48,), float32)``, SI units, no normalisation (wrap it in
    ``gymnasium.wrappers.NormalizeObservation`` if the learner wants it):

    ====== ================================================ ========== ============
    index  quantity                                         unit       bounds
    ====== ================================================ ========== ============
    0:3    gravity direction in the body frame (R^T e_g)    unit       +-1
    3:6    trunk linear velocity, body frame                m/s        +-5
    6:9    trunk angular velocity, body frame               rad/s      +-20
    9:21   joint angles minus q_nom                         rad        +-pi
    21:33  joint velocities                                 rad/s      +-60
    33:45  previous action                                  1          +-1
    45:48  command (vx, vy, yaw_rate), heading frame        m/s, rad/s +-1.5
    ====== ================================================ ========== ============

    The bounds hold every physical value short of a fall: 5 m/s is beyond a 1 m free fall
    (4.4 m/s), 60 rad/s four times the URDF speed limit (15 rad/s), +-1.5 the commands
    framework 2 accepts; values beyond them (an impact) are clipped.

    **Reward** (per step; :func:`walk_reward`, weights :class:`RewardWeights`): 1.0 x
    exp(-|v_cmd,xy - v_xy|^2 / (0.25 m/s)^2) + 0.5 x exp(-(w_cmd - w_z)^2 / (0.5 rad/s)^2), the
    velocities in the heading frame, minus small penalties: 2.0 v_z^2, 0.05 (w_x^2 + w_y^2),
    1.0 |g_xy|^2 (tilt), 1e-5 sum tau^2 [(N m)^2], 2e-4 sum |tau qd| [W] and 0.01 |a_t -
    a_{t-1}|^2. The step's reward is the sum clipped at 0 (``clip_reward``, legged_gym's
    "only positive rewards"): with no alive bonus, negative steps (a random policy's are, at
    about -0.5 to -1) would make an early fall pay. ``info["reward_terms"]`` has the weighted
    terms of the step, before the clipping. The reward and the termination use the exact
    state at the end of the policy step (privileged: sensor noise configured in ``sim_config``
    is in the observation only) and the torques the drivers applied then.

    **Info**: ``t`` [s], ``command``, ``base_velocity`` (heading frame [m/s]), ``base_height``
    above the ground [m], and after a step ``reward_terms``, ``fell`` and, if the step
    diverged, ``sim_error``.

    **Episode.** ``reset(seed=...)`` seeds ``self.np_random``, which draws the command uniformly
    from ``command_range`` (default vx in [0, 0.6] m/s, the speeds framework 2 walks, vy = yaw
    rate = 0) and the initial state: the nominal stance with every joint perturbed by U(+-0.05)
    rad, the feet touching the ground, the trunk level with xy velocity U(+-0.1) m/s and angular
    velocity U(+-0.1) rad/s. ``reset(options={"command": (vx, vy, yaw_rate)})`` (or a number, vx)
    fixes the command instead of drawing it; ``options={"perturb": False}`` starts exactly in the
    nominal stance at rest. The episode *terminates* when the robot falls: the trunk origin
    below ``min_height`` = 0.58 m (60 % of the nominal 0.965 m; the knees are then within ~0.2 m
    of the ground, and only the feet collide in the simulator, so a lower trunk would sink into
    the floor), a tilt of the trunk's z axis beyond ``max_tilt`` = 45 deg (the simulator's own
    ``fell`` criterion), or a simulator step that diverges (``info["sim_error"]``). It is
    *truncated* after ``max_episode_steps`` = 1000 steps (20 s); the registered id wraps the same
    limit in ``TimeLimit``.

    Every ``reset`` builds a new :class:`argos.Sim` (``env.unwrapped.sim``; ~0.2 ms), so an
    episode depends on the seed and the actions only, bit for bit (a reused ``Sim.reset``
    differs in the last bits after a different history). ``render_mode``: None or
    "rgb_array", a 320 x 240 side view of the trunk and the legs (:meth:`render`, ~2 ms);
    for 3-D, record an episode with ``env.unwrapped.sim.start_recording(path)`` after
    ``reset`` and view it in Foxglove. ``sim_config``: a :class:`argos.SimConfig`
    to start from (ground, friction, sensor noise; its control period and substeps are
    replaced); the height limit is measured from the ground height under the origin. Its
    sensor noise restarts from the config's seed in every episode.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        render_mode: Optional[str] = None,
        *,
        policy_rate: float = 50.0,
        physics_rate: float = 1000.0,
        kp: float = DEFAULT_KP,
        kd: float = DEFAULT_KD,
        action_scale: Union[float, Sequence[float]] = DEFAULT_ACTION_SCALE,
        command_range: Optional[Mapping[str, _Range]] = None,
        reward_weights: Optional[RewardWeights] = None,
        min_height: float = 0.58,
        max_tilt: float = math.pi / 4,
        max_episode_steps: int = 1000,
        clip_reward: bool = True,
        sim_config: Optional[_argos.SimConfig] = None,
        model: Optional[_argos.RobotModel] = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"ArgosWalk renders only 'rgb_array' (or None), got render_mode={render_mode!r}")
        self.render_mode = render_mode
        for name, value in (("policy_rate", policy_rate), ("physics_rate", physics_rate)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number [Hz], got {value!r}")
        ratio = physics_rate / policy_rate
        substeps = int(round(ratio))
        if substeps < 1 or abs(ratio - substeps) > 1e-9 * ratio:
            raise ValueError(
                f"physics_rate / policy_rate must be a positive integer (the decimation), got {ratio!r}"
            )
        for name, value in (("kp", kp), ("kd", kd)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not (isinstance(max_episode_steps, int) and max_episode_steps >= 1):
            raise ValueError(f"max_episode_steps must be an int >= 1, got {max_episode_steps!r}")
        if not (math.isfinite(min_height) and 0.0 < min_height):
            raise ValueError(f"min_height must be a positive number [m], got {min_height!r}")
        if not (0.0 < max_tilt <= math.pi):
            raise ValueError(f"max_tilt must be in (0, pi] [rad], got {max_tilt!r}")

        self.policy_rate = float(policy_rate)
        self.dt = 1.0 / self.policy_rate
        self.kp = float(kp)
        self.kd = float(kd)
        scale = np.broadcast_to(np.asarray(action_scale, dtype=np.float64), (12,)).copy()
        if not (np.all(np.isfinite(scale)) and np.all(scale > 0)):
            raise ValueError(f"action_scale must be positive and finite, got {action_scale!r}")
        self.action_scale = scale
        self.reward_weights = reward_weights if reward_weights is not None else RewardWeights()
        self.min_height = float(min_height)
        self.max_tilt = float(max_tilt)
        self.max_episode_steps = max_episode_steps
        self.clip_reward = bool(clip_reward)

        ranges = {"vx": (0.0, 0.6), "vy": (0.0, 0.0), "yaw_rate": (0.0, 0.0)}
        if command_range is not None:
            unknown = set(command_range) - set(ranges)
            if unknown:
                raise ValueError(f"command_range: unknown keys {sorted(unknown)} (vx, vy, yaw_rate)")
            ranges.update({k: (float(v[0]), float(v[1])) for k, v in command_range.items()})
        for k, (lo, hi) in ranges.items():
            # The commands framework 2 accepts (argos.ForceDistributionController): |.| <= 1.5.
            if not (math.isfinite(lo) and math.isfinite(hi) and -1.5 <= lo <= hi <= 1.5):
                raise ValueError(f"command_range[{k!r}] must be lo <= hi within +-1.5, got {(lo, hi)}")
        self.command_range = ranges
        self._cmd_low = np.array([ranges[k][0] for k in ("vx", "vy", "yaw_rate")])
        self._cmd_high = np.array([ranges[k][1] for k in ("vx", "vy", "yaw_rate")])

        config = sim_config.from_toml(sim_config.to_toml()) if sim_config is not None else _argos.SimConfig()
        config.control_period = self.dt
        config.substeps = substeps
        self._config = config
        self.sim = _argos.Sim(model, config)
        self.model = self.sim.model
        self.q_nominal = _argos.ForceDistributionController(model=self.model).initial_joint_angles()
        limits = np.concatenate([leg.joint_limits for leg in self.model.legs])
        self._q_low, self._q_high = limits[:, 0], limits[:, 1]
        self.sim.reset_standing(self.q_nominal)
        # Trunk height above the ground in the nominal stance, feet touching: the lowest foot
        # centre one foot radius above it. reset_standing puts the ground under the origin.
        feet = self.model.foot_positions_body(self.q_nominal)
        radius = max(leg.foot_radius for leg in self.model.legs)
        self.nominal_height = float(-feet[:, 2].min() + radius)
        self.ground_height = float(self.sim.observe()["base_position"][2]) - self.nominal_height

        self.action_space: _spaces.Box = _spaces.Box(-1.0, 1.0, shape=(12,), dtype=np.float32)
        high = np.concatenate(
            [
                np.ones(3),
                np.full(3, 5.0),
                np.full(3, 20.0),
                np.full(12, math.pi),
                np.full(12, 60.0),
                np.ones(12),
            ]
        )
        # Command bounds: the commands framework 2 accepts (|.| <= 1.5), not command_range, so
        # that a range narrowed to a single value (vy = 0) still gives a proper Box.
        high = np.concatenate([high, np.full(3, 1.5)])
        low = -high
        self.observation_space: _spaces.Box = _spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

        self.command = np.zeros(3)
        self._prev_action = np.zeros(12)
        self._steps = 0
        self._obs: Mapping[str, Any] = self.sim.observe()

    # ---- helpers -------------------------------------------------------------------------

    @staticmethod
    def _kinematics(src: Mapping[str, Any]) -> dict[str, Any]:
        """Trunk kinematics of an observation (its quaternion) or of ``Sim.state()`` (Euler)."""
        if "base_orientation" in src:
            r = _rotation(np.asarray(src["base_orientation"], dtype=np.float64))
        else:
            r = _argos.rotation_from_euler(src["base_euler"])
        v_world = np.asarray(src["base_linear_velocity"], dtype=np.float64)
        w_world = np.asarray(src["base_angular_velocity"], dtype=np.float64)
        yaw = float(src["base_euler"][2])
        c, s = math.cos(yaw), math.sin(yaw)
        v_heading = np.array([c * v_world[0] + s * v_world[1], -s * v_world[0] + c * v_world[1], v_world[2]])
        return {
            "gravity": -r[2, :],  # R^T (0, 0, -1)
            "v_body": r.T @ v_world,
            "w_body": r.T @ w_world,
            "v_heading": v_heading,
            "yaw_rate": float(w_world[2]),
        }

    def _observation(self, obs: Mapping[str, Any], kin: Mapping[str, Any]) -> np.ndarray:
        x = np.concatenate(
            [
                kin["gravity"],
                kin["v_body"],
                kin["w_body"],
                np.asarray(obs["q"]) - self.q_nominal,
                np.asarray(obs["qd"]),
                self._prev_action,
                self.command,
            ]
        ).astype(np.float32)
        return np.clip(x, self.observation_space.low, self.observation_space.high)

    def _check_action(self, action: Any) -> np.ndarray:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"ArgosWalk action must be 12 numbers, got {action!r}") from e
        if a.shape != (12,):
            raise ValueError(f"ArgosWalk action must have shape (12,), got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = [int(i) for i in np.flatnonzero(~np.isfinite(a))]
            raise ValueError(f"ArgosWalk action contains NaN or infinity at indices {bad}")
        return np.clip(a, -1.0, 1.0)

    # ---- Gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Mapping[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"command", "perturb"}
        if unknown:
            raise ValueError(f"ArgosWalk.reset: unknown options {sorted(unknown)} (command, perturb)")
        rng = self.np_random
        if options.get("command") is not None:
            cmd = np.zeros(3)
            given = np.atleast_1d(np.asarray(options["command"], dtype=np.float64))
            if given.ndim != 1 or not 1 <= given.size <= 3 or not np.all(np.isfinite(given)):
                raise ValueError(f"reset option 'command' must be vx or (vx, vy, yaw_rate), got {options['command']!r}")
            cmd[: given.size] = given
            if np.any(cmd < self._cmd_low - 1e-12) or np.any(cmd > self._cmd_high + 1e-12):
                raise ValueError(f"reset option 'command' {cmd.tolist()} is outside command_range {self.command_range}")
            self.command = cmd
        else:
            self.command = rng.uniform(self._cmd_low, self._cmd_high)
        if options.get("perturb", True):
            q = self.q_nominal + rng.uniform(-0.05, 0.05, 12)
            v = np.concatenate([rng.uniform(-0.1, 0.1, 2), [0.0]])
            w = rng.uniform(-0.1, 0.1, 3)
        else:
            q, v, w = self.q_nominal.copy(), np.zeros(3), np.zeros(3)
        # A fresh simulator per episode: a reset Sim's first steps differ from a new one's in the
        # last bits (1e-16) after a different history, and the episode should depend on the seed
        # and the actions only, bit for bit (building one takes ~0.2 ms).
        self.sim = _argos.Sim(self.model, self._config)
        self.sim.reset(q=q, base_linear_velocity=v, base_angular_velocity=w)
        self._prev_action = np.zeros(12)
        self._steps = 0
        self._obs = self.sim.observe()
        state = self.sim.state()
        return (
            self._observation(self._obs, self._kinematics(self._obs)),
            self._info(state, self._kinematics(state), None),
        )

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self._check_action(action)
        q_des = np.clip(self.q_nominal + self.action_scale * a, self._q_low, self._q_high)
        sim_error = None
        try:
            self._obs = self.sim.step(q_des, kp=self.kp, kd=self.kd)
        except _argos.SimError as e:  # a diverged step: the simulator kept its last state
            sim_error = str(e)
        obs = self._obs
        # Reward, termination and info from the exact state (privileged: sensor noise, if the
        # config has any, is in the observation only); the torques are those applied.
        state = self.sim.state()
        kin = self._kinematics(state)
        terms = walk_reward(
            command=self.command,
            velocity=kin["v_heading"],
            yaw_rate=kin["yaw_rate"],
            gravity=kin["gravity"],
            angular_velocity=kin["w_body"],
            torque=obs["tau"],
            joint_velocity=state["qd"],
            action=a,
            previous_action=self._prev_action,
            weights=self.reward_weights,
        )
        self._prev_action = a
        self._steps += 1
        height = float(state["base_position"][2]) - self.ground_height
        fell = bool(height < self.min_height or kin["gravity"][2] > -math.cos(self.max_tilt))
        terminated = bool(fell or sim_error is not None)
        truncated = bool(not terminated and self._steps >= self.max_episode_steps)
        info = self._info(state, kin, terms)
        info["fell"] = fell
        if sim_error is not None:
            info["sim_error"] = sim_error
        reward = float(sum(terms.values()))
        if self.clip_reward:
            reward = max(reward, 0.0)
        return self._observation(obs, self._kinematics(obs)), reward, terminated, truncated, info

    def _info(self, state: Mapping[str, Any], kin: Mapping[str, Any], terms: Optional[dict[str, float]]) -> dict[str, Any]:
        info: dict[str, Any] = {
            "t": float(self.sim.time),
            "command": self.command.copy(),
            "base_velocity": kin["v_heading"].copy(),
            "base_height": float(state["base_position"][2]) - self.ground_height,
        }
        if terms is not None:
            info["reward_terms"] = terms
        return info

    # ---- rendering ----------------------------------------------------------------------

    RENDER_SIZE = (320, 240)
    """Width and height [px] of the ``rgb_array`` frames."""
    RENDER_SCALE = 150.0
    """Pixels per metre of the side view."""

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``: a side view of the robot (seen from its right, x to
        the right, z up, 150 px/m, the camera following the trunk) as a uint8 array of shape
        (240, 320, 3): the trunk black, the right legs red, the left legs blue, the ground grey
        with a tick every 0.5 m. With ``render_mode=None``: None."""
        if self.render_mode != "rgb_array":
            return None
        w, h = self.RENDER_SIZE
        img = np.full((h, w, 3), 255, dtype=np.uint8)
        poses = {name: pos for name, pos, _ in self.sim.link_poses()}
        feet = self.sim.foot_positions()
        cx = float(poses["trunk"][0])
        ground_px = h - 20

        def px(p: np.ndarray) -> np.ndarray:
            return np.array([w / 2 + (p[0] - cx) * self.RENDER_SCALE, ground_px - (p[1] - self.ground_height) * self.RENDER_SCALE])

        def line(p0: np.ndarray, p1: np.ndarray, colour: Tuple[int, int, int], width: int) -> None:
            a, b = px(p0), px(p1)
            n = int(np.ceil(np.abs(b - a).max())) + 1
            pts = np.rint(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)).astype(int)
            r = width // 2
            off = np.arange(-r, width - r)
            xs = (pts[:, 0, None, None] + off[None, :, None]).repeat(width, axis=2).ravel()
            ys = (pts[:, 1, None, None] + off[None, None, :]).repeat(width, axis=1).ravel()
            ok = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
            img[ys[ok], xs[ok]] = colour

        xz = lambda p: np.array([p[0], p[2]])  # noqa: E731
        img[ground_px + 1 :, :] = (225, 225, 225)
        img[ground_px, :] = (120, 120, 120)
        for k in range(int(np.floor((cx - w / 2 / self.RENDER_SCALE) / 0.5)), int(np.ceil((cx + w / 2 / self.RENDER_SCALE) / 0.5)) + 1):
            x = int(round(w / 2 + (0.5 * k - cx) * self.RENDER_SCALE))
            if 0 <= x < w:
                img[ground_px : ground_px + 8, x] = (120, 120, 120)
        # Far (left) legs first, then the trunk, then the near (right) legs on top.
        for legs, colour in ((("FL", "RL"), (60, 90, 200)), (None, (0, 0, 0)), (("FR", "RR"), (210, 50, 40))):
            if legs is None:
                line(xz(poses["FL_abad"]), xz(poses["RL_abad"]), colour, 7)
                continue
            for leg in legs:
                i = ("FL", "FR", "RL", "RR").index(leg)
                hip, knee, foot = xz(poses[f"{leg}_thigh"]), xz(poses[f"{leg}_calf"]), xz(feet[i])
                line(hip, knee, colour, 4)
                line(knee, foot, colour, 3)
        return img


def _register() -> None:
    if ENV_ID not in _gym.envs.registry:
        _gym.register(id=ENV_ID, entry_point=f"{__name__}:ArgosWalk", max_episode_steps=1000)


_register()
