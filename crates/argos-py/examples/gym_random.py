"""A random policy in the Gymnasium environment ``argos/ArgosWalk-v0`` (:class:`argos.gym.ArgosWalk`):
uniform random joint-target offsets at 50 Hz, beside the zero action (the nominal stance held
by the joint PD) as a baseline. Prints the episodes' returns, lengths and why they ended, the
mean of every reward term, and plots a filmstrip (the env's ``rgb_array`` side view), the reward
terms and the trunk height of the first random episode. Needs ``gymnasium`` (``pip install 'argos[gym]'``).

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/gym_random.py [OUT.png] [--steps N] [--seed S]
"""

import argparse
import time
from collections import defaultdict

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import argos.gym  # noqa: E402,F401  (registers argos/ArgosWalk-v0)


def rollout(env, policy, steps, seed):
    """Runs ``steps`` steps (resetting after every episode); returns the episodes and the
    per-step records of the first one."""
    obs, info = env.reset(seed=seed)
    episodes, ret, length = [], 0.0, 0
    first = defaultdict(list)
    terms_sum = defaultdict(float)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        ret += reward
        length += 1
        for k, v in info["reward_terms"].items():
            terms_sum[k] += v
        if not episodes:
            first["t"].append(info["t"])
            first["height"].append(info["base_height"])
            first["reward"].append(reward)
            if length % 20 == 1:
                first["frames"].append(env.render())
            for k, v in info["reward_terms"].items():
                first[k].append(v)
        if terminated or truncated:
            episodes.append({"return": ret, "length": length, "end": "fell" if terminated else "time limit",
                             "command": info["command"][0]})
            obs, info = env.reset()
            ret, length = 0.0, 0
    if length:
        episodes.append({"return": ret, "length": length, "end": "cut", "command": info["command"][0]})
    return episodes, first, {k: v / steps for k, v in terms_sum.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="gym_random.png", help="PNG to write")
    parser.add_argument("--steps", type=int, default=1000, help="policy steps per policy (50 Hz)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    env = gym.make("argos/ArgosWalk-v0", render_mode="rgb_array")
    print(f"observation space {env.observation_space.shape}, action space {env.action_space}")
    env.action_space.seed(args.seed)
    results = {}
    for name, policy in (
        ("random", lambda obs: env.action_space.sample()),
        ("zero", lambda obs: np.zeros(12, dtype=np.float32)),
    ):
        t0 = time.perf_counter()
        episodes, first, means = rollout(env, policy, args.steps, args.seed)
        wall = time.perf_counter() - t0
        results[name] = first
        print(f"\n{name} policy: {args.steps} steps ({args.steps / 50:g} s simulated) in {wall:.2f} s "
              f"({args.steps / wall:.0f} steps/s)")
        for i, e in enumerate(episodes):
            print(f"  episode {i}: command {e['command']:.2f} m/s, {e['length']} steps, "
                  f"return {e['return']:.1f}, ended: {e['end']}")
        print("  mean reward terms per step: " + ", ".join(f"{k} {v:+.3f}" for k, v in means.items()))
    env.close()

    fig = plt.figure(figsize=(9, 8))
    ax_f = fig.add_axes((0.02, 0.70, 0.96, 0.26))
    ax_r = fig.add_axes((0.09, 0.38, 0.88, 0.27))
    ax_h = fig.add_axes((0.09, 0.07, 0.88, 0.27), sharex=ax_r)
    first = results["random"]
    strip = np.concatenate(first["frames"][:6], axis=1)
    ax_f.imshow(strip)
    ax_f.set_axis_off()
    ax_f.set_title("random policy, every 0.4 s (side view: right legs red, left blue)", fontsize="small")
    for k in ("lin_vel", "yaw_rate", "lin_vel_z", "ang_vel_xy", "orientation", "torque", "power", "action_rate"):
        ax_r.plot(first["t"], first[k], lw=1, label=k)
    ax_r.plot(first["t"], first["reward"], color="k", lw=1.5, label="reward (clipped at 0)")
    ax_r.set(ylabel="reward term", title="ArgosWalk, first episode of the random policy")
    plt.setp(ax_r.get_xticklabels(), visible=False)
    ax_r.legend(fontsize="x-small", ncol=3)
    for name, r in results.items():
        ax_h.plot(r["t"], r["height"], label=f"{name} policy")
    ax_h.axhline(env.get_wrapper_attr("min_height"), color="r", ls="--", lw=1, label="min_height (fall)")
    ax_h.set(xlabel="t [s]", ylabel="trunk height [m]")
    ax_h.legend(fontsize="small")
    for ax in (ax_r, ax_h):
        ax.grid(alpha=0.3)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
