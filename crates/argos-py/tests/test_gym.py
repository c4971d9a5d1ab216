"""argos.gym.ArgosWalk: the Gymnasium API (check_env), its spaces, seeding, input errors, the
physics of standing and falling, and the reward function."""

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import argos  # noqa: E402
import argos.gym as ag  # noqa: E402


def test_check_env_passes_without_warnings():
    env = gym.make(ag.ENV_ID)
    assert env.spec.max_episode_steps == 1000
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    # The lazily imported submodule is the same module, and the class is the registered one.
    assert argos.gym is ag and isinstance(env.unwrapped, ag.ArgosWalk)
    assert env.action_space.shape == (12,) and env.observation_space.shape == (48,)
    env.close()


def test_random_rollout_stays_in_the_spaces():
    env = ag.ArgosWalk()
    env.action_space.seed(0)
    obs, info = env.reset(seed=0)
    assert obs in env.observation_space
    episodes, steps, rewards = 0, 0, []
    for _ in range(100):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps += 1
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs))
        assert obs in env.observation_space
        assert math.isfinite(reward)
        assert reward == pytest.approx(max(0.0, sum(info["reward_terms"].values())), abs=1e-12)
        rewards.append(sum(info["reward_terms"].values()))
        # The previous-action and command slots hold what the env says they hold.
        assert np.array_equal(obs[45:48], info["command"].astype(np.float32))
        if terminated or truncated:
            episodes += 1
            obs, info = env.reset()
    assert steps == 100
    # Random actions flail: their unclipped reward is mostly negative (clipped to 0).
    assert np.mean(np.array(rewards) < 0) > 0.5
    # The command is drawn from the default range, vx in [0, 0.6] m/s.
    assert 0.0 <= info["command"][0] <= 0.6 and info["command"][1:].tolist() == [0.0, 0.0]


def _trajectory(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, terminated, truncated, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards), info["command"]


def test_seeding_reproduces_the_trajectory():
    rng = np.random.default_rng(7)
    actions = rng.uniform(-0.5, 0.5, (40, 12))
    env_a, env_b = ag.ArgosWalk(), ag.ArgosWalk()
    # env_b first lives through another episode: the trajectory may depend on the seed only.
    _trajectory(env_b, 99, rng.uniform(-1, 1, (30, 12)))
    obs_a, rew_a, cmd_a = _trajectory(env_a, 3, actions)
    obs_b, rew_b, cmd_b = _trajectory(env_b, 3, actions)
    assert np.array_equal(cmd_a, cmd_b)
    assert obs_a.shape == obs_b.shape and np.array_equal(obs_a, obs_b)
    assert np.array_equal(rew_a, rew_b)
    # Another seed: another command and another initial perturbation.
    obs_c, _, cmd_c = _trajectory(env_a, 4, actions)
    assert not np.array_equal(cmd_a, cmd_c)
    assert not np.array_equal(obs_a[0, 9:21], obs_c[0, 9:21])
    # The robot moved under these actions (the trajectory is not trivially constant).
    assert np.ptp(obs_a[:, 9:21]) > 0.05


@pytest.mark.parametrize(
    "action, match",
    [
        (np.full(12, np.nan), "NaN or infinity at indices"),
        (np.r_[np.zeros(11), np.inf], r"NaN or infinity at indices \[11\]"),
        (np.zeros(11), r"shape \(12,\), got shape \(11,\)"),
        (np.zeros((12, 1)), r"shape \(12,\), got shape \(12, 1\)"),
        ("forward", "12 numbers"),
    ],
)
def test_invalid_action_raises_a_clear_error(action, match):
    env = ag.ArgosWalk()
    env.reset(seed=0)
    t0 = env.sim.time
    with pytest.raises(ValueError, match=match):
        env.step(action)
    assert env.sim.time == t0  # not stepped
    obs, *_ = env.step(np.zeros(12))  # and still usable
    assert obs in env.observation_space and env.sim.time == pytest.approx(t0 + 0.02)


def test_out_of_range_actions_are_clipped():
    env = ag.ArgosWalk()
    env.reset(seed=1)
    obs_big, *_ = env.step(np.full(12, 5.0))
    env.reset(seed=1)
    obs_one, *_ = env.step(np.ones(12))
    assert np.array_equal(obs_big, obs_one)
    assert np.all(obs_one[33:45] == 1.0)  # the previous action as applied


def test_standing_with_zero_action_keeps_its_height_for_a_second():
    env = ag.ArgosWalk()
    obs, info = env.reset(seed=0, options={"command": 0.0, "perturb": False})
    h0 = info["base_height"]
    assert h0 == pytest.approx(env.nominal_height, abs=1e-9)  # 0.965 m, feet touching
    assert h0 == pytest.approx(0.965, abs=0.002)
    feet0 = env.sim.foot_positions()
    heights, x, speed = [], [], []
    for _ in range(50):  # 1 s at 50 Hz
        obs, reward, terminated, truncated, info = env.step(np.zeros(12))
        assert not terminated and not truncated
        heights.append(info["base_height"])
        x.append(env.sim.observe()["base_position"][0])
        speed.append(np.linalg.norm(info["base_velocity"]))
        tilt = math.degrees(math.acos(-float(obs[2])))
        assert tilt < 2.0  # the sway pitches the trunk by up to ~1 deg
    heights, speed = np.array(heights), np.array(speed)
    # It sinks by the ground compression (4 feet, k = 1e4 N/m: 1.3 cm) and the PD deflection
    # under the stance's gravity torques (2.2 cm in all), and stays there.
    assert np.all(np.abs(heights - h0) < 0.03), heights
    assert np.ptp(heights[-25:]) < 0.005
    # The trunk sways fore-aft on the compliant joints (period ~1.2 s), a few cm, decaying; the
    # feet do not slide.
    assert np.all(np.abs(x) < 0.07) and np.all(speed < 0.25)
    assert speed[25:].max() < 0.8 * speed[:25].max()
    assert np.abs(env.sim.foot_positions() - feet0)[:, :2].max() < 0.01
    # Standing under the zero command earns most of the tracking reward (the sway costs a little).
    assert info["reward_terms"]["lin_vel"] > 0.85 and reward > 1.2


def test_weak_joints_fall_and_terminate():
    # The negative control of the standing test: with kp = 150 N m/rad the ~35 N m static knee
    # load cannot be held; the trunk sinks below min_height and the episode terminates.
    env = ag.ArgosWalk(kp=150.0, kd=10.0)
    env.reset(seed=0, options={"perturb": False})
    for step in range(1, 101):
        obs, reward, terminated, truncated, info = env.step(np.zeros(12))
        assert obs in env.observation_space
        if terminated:
            break
    assert terminated and not truncated and info["fell"]
    assert info["base_height"] < env.min_height or obs[2] > -math.cos(env.max_tilt)
    assert step < 100


def test_truncation_by_max_episode_steps():
    env = ag.ArgosWalk(max_episode_steps=5)
    env.reset(seed=0)
    flags = [env.step(np.zeros(12))[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_reward_prefers_tracking_the_command_to_standing_still():
    w = ag.RewardWeights()
    level = dict(gravity=[0.0, 0.0, -1.0], angular_velocity=[0.0, 0.0, 0.0], yaw_rate=0.0)
    cmd = [0.4, 0.0, 0.0]
    stance_tau = np.tile([2.0, -10.0, -35.0], 4)  # N m, about the stance's gravity torques
    standing = ag.walk_reward(
        command=cmd, velocity=[0.0, 0.0, 0.0], torque=stance_tau, joint_velocity=np.zeros(12),
        action=np.zeros(12), previous_action=np.zeros(12), weights=w, **level,
    )
    # Tracking exactly, paying for it as a trot does: 4 N m more at the joints, 3 rad/s joint
    # speeds (~500 W of |tau qd|), an action change of 0.3 per joint per step and some bounce.
    walking = ag.walk_reward(
        command=cmd, velocity=[0.4, 0.0, 0.05], torque=stance_tau * 1.1,
        joint_velocity=np.full(12, 3.0), action=np.full(12, 0.3),
        previous_action=np.zeros(12), weights=w, **level,
    )
    assert walking["lin_vel"] == pytest.approx(1.0)
    assert standing["lin_vel"] == pytest.approx(math.exp(-0.4**2 / 0.25**2))  # 0.077
    assert sum(walking.values()) > sum(standing.values()) + 0.5
    # Every penalty is <= 0, every tracking term in [0, weight].
    for terms in (standing, walking):
        assert all(terms[k] <= 0.0 for k in terms if k not in ("lin_vel", "yaw_rate"))
        assert 0.0 <= terms["lin_vel"] <= w.lin_vel and 0.0 <= terms["yaw_rate"] <= w.yaw_rate
    # The kernel is in the heading frame's xy only: lateral error costs like forward error.
    side = ag.walk_reward(command=cmd, velocity=[0.4, 0.1, 0.0], torque=np.zeros(12),
                          joint_velocity=np.zeros(12), action=np.zeros(12),
                          previous_action=np.zeros(12), **level)
    slow = ag.walk_reward(command=cmd, velocity=[0.3, 0.0, 0.0], torque=np.zeros(12),
                          joint_velocity=np.zeros(12), action=np.zeros(12),
                          previous_action=np.zeros(12), **level)
    assert side["lin_vel"] == pytest.approx(slow["lin_vel"]) == pytest.approx(math.exp(-0.16))


def test_env_reward_is_walk_reward_of_the_step():
    env = ag.ArgosWalk()
    env.reset(seed=5, options={"command": (0.4, 0.0, 0.0)})
    a = np.linspace(-0.2, 0.2, 12)
    _, reward, _, _, info = env.step(a)
    o = env.sim.observe()
    v = o["base_linear_velocity"]
    yaw = o["base_euler"][2]
    v_heading = [math.cos(yaw) * v[0] + math.sin(yaw) * v[1],
                 -math.sin(yaw) * v[0] + math.cos(yaw) * v[1], v[2]]
    rot = argos.rotation_from_euler(o["base_euler"])
    terms = ag.walk_reward(
        command=[0.4, 0.0, 0.0], velocity=v_heading, yaw_rate=o["base_angular_velocity"][2],
        gravity=rot.T @ [0.0, 0.0, -1.0], angular_velocity=rot.T @ o["base_angular_velocity"],
        torque=o["tau"], joint_velocity=o["qd"], action=a, previous_action=np.zeros(12),
    )
    assert terms == pytest.approx(info["reward_terms"], abs=1e-9)
    assert reward == pytest.approx(max(0.0, sum(terms.values())), abs=1e-9)


def test_reward_is_clipped_at_zero_unless_asked_not_to():
    raw = []
    for clip in (True, False):
        env = ag.ArgosWalk(clip_reward=clip)
        env.reset(seed=2)
        out = [env.step(np.full(12, (-1.0) ** k))[1::3] for k in range(10)]  # (reward, info)
        raw.append([(r, sum(info["reward_terms"].values())) for r, info in out])
    clipped, unclipped = raw
    assert all(r == max(0.0, s) for r, s in clipped)
    assert all(r == s for r, s in unclipped)
    assert min(s for _, s in unclipped) < 0.0  # the clipping did something


def test_invalid_configuration_and_options():
    with pytest.raises(ValueError, match="render_mode='human'"):
        ag.ArgosWalk(render_mode="human")
    with pytest.raises(ValueError, match="integer"):
        ag.ArgosWalk(policy_rate=300.0)
    with pytest.raises(ValueError, match="command_range"):
        ag.ArgosWalk(command_range={"vx": (0.0, 3.0)})
    with pytest.raises(ValueError, match="unknown keys"):
        ag.ArgosWalk(command_range={"speed": (0.0, 1.0)})
    with pytest.raises(ValueError, match=">= 0"):
        ag.RewardWeights(power=-1.0)
    env = ag.ArgosWalk(command_range={"vx": (0.2, 0.4), "yaw_rate": (-0.5, 0.5)})
    with pytest.raises(ValueError, match="outside command_range"):
        env.reset(options={"command": 0.6})
    with pytest.raises(ValueError, match="unknown options"):
        env.reset(options={"speed": 0.3})
    cmds = np.array([env.reset(seed=s)[1]["command"] for s in range(20)])
    assert np.all((cmds[:, 0] >= 0.2) & (cmds[:, 0] <= 0.4))
    assert np.all(np.abs(cmds[:, 2]) <= 0.5) and np.ptp(cmds[:, 2]) > 0.3
    # The 100 Hz policy: 10 substeps per action at the same 1 kHz physics.
    fast = ag.ArgosWalk(policy_rate=100.0)
    fast.reset(seed=0)
    fast.step(np.zeros(12))
    assert fast.sim.time == pytest.approx(0.01) and fast.sim.config.substeps == 10


def test_without_gymnasium_argos_imports_and_argos_gym_says_what_is_missing():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import argos\n"
        "try:\n"
        "    argos.gym\n"
        "except ImportError as e:\n"
        "    print('ImportError:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "ImportError: argos.gym needs the 'gymnasium' package" in out.stdout
    assert "pip install 'argos[gym]'" in out.stdout


def test_sensor_noise_is_in_the_observation_only():
    config = argos.SimConfig()
    config.set_noise(seed=3, base_linear_velocity=0.5, joint_position=0.05)
    env = ag.ArgosWalk(sim_config=config)
    env.reset(seed=0, options={"command": 0.0, "perturb": False})
    for _ in range(5):
        obs, reward, terminated, _, info = env.step(np.zeros(12))
    state = env.sim.state()
    rot = argos.rotation_from_euler(state["base_euler"])
    v_exact = rot.T @ state["base_linear_velocity"]
    # The observation is noisy (sigma 0.5 m/s on a robot nearly at rest, 0.05 rad on the joints)...
    assert np.abs(obs[3:6] - v_exact).max() > 0.05
    assert np.abs(obs[9:21] - (state["q"] - env.q_nominal)).max() > 0.01
    # ... the reward and the info are not: the standing robot tracks the zero command.
    assert np.allclose(info["base_velocity"], state["base_linear_velocity"], atol=1e-3)
    assert info["reward_terms"]["lin_vel"] > 0.8 and not terminated
    # The noise did not leak into the config used without it.
    quiet = ag.ArgosWalk()
    quiet.reset(seed=0, options={"command": 0.0, "perturb": False})
    q_obs = quiet.step(np.zeros(12))[0]
    assert np.allclose(q_obs[9:21], quiet.sim.state()["q"] - quiet.q_nominal, atol=1e-6)


def test_vector_env_matches_single_envs():
    venv = gym.make_vec(ag.ENV_ID, num_envs=2, vectorization_mode="sync")
    obs, info = venv.reset(seed=[11, 12])
    actions = np.random.default_rng(0).uniform(-0.3, 0.3, (5, 2, 12)).astype(np.float32)
    rewards = []
    for a in actions:
        obs, r, *_ = venv.step(a)
        rewards.append(r)
    venv.close()
    for k, seed in enumerate((11, 12)):
        env = gym.make("argos.gym:argos/ArgosWalk-v0")  # the module:id form imports argos.gym
        env.reset(seed=seed)
        steps = [env.step(a[k]) for a in actions]
        assert np.array_equal(np.array(rewards)[:, k], [s[1] for s in steps])
        assert np.array_equal(obs[k], steps[-1][0])


def test_rgb_array_render_is_a_side_view_of_the_robot():
    assert ag.ArgosWalk().render() is None  # render_mode None
    env = gym.make(ag.ENV_ID, render_mode="rgb_array")
    env.reset(seed=0, options={"perturb": False})
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    # The trunk (black, 7 px thick) spans the hips, 0.965 m above the ground line at row 220
    # at 150 px/m: row 75, columns 160 -+ 0.43 m * 150 = 95..225.
    assert np.all(frame[75, 100:220] == 0)
    assert not np.any(np.all(frame[40:65] == 0, axis=-1))  # nothing black above it
    assert np.all(frame[220] == 120)  # the ground line
    # Legs between the trunk and the ground: the near (right) ones red, the far (left) ones blue,
    # hidden behind them in the symmetric stance and visible once the legs move differently.
    def colour_in_legs(img, rgb):
        return np.any(np.all(img[80:220] == rgb, axis=-1))

    assert colour_in_legs(frame, (210, 50, 40)) and not colour_in_legs(frame, (60, 90, 200))
    env.action_space.seed(0)
    for _ in range(40):
        env.step(env.action_space.sample())
    moved = env.render()
    assert not np.array_equal(moved, frame)
    assert colour_in_legs(moved, (210, 50, 40)) and colour_in_legs(moved, (60, 90, 200))
    env.close()
