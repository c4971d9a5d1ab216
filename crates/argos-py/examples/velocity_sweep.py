"""Framework 2 of the thesis (section 4.3) at several commanded forward speeds: how well does the
force-distribution controller track its velocity command? Each speed is one ``argos.walk`` run
(entirely in Rust with the GIL released, so the runs go in parallel threads); the plot shows
the achieved steady velocity (mean over the last three quarters of the run) against the
command, and the forward velocity of every run over time.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/velocity_sweep.py [OUT.png] [--duration S]
        [--speeds V ...]
"""

import argparse
from concurrent.futures import ThreadPoolExecutor

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import argos  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="velocity_sweep.png", help="PNG to write")
    parser.add_argument("--duration", type=float, default=8.0, help="simulated seconds per run")
    parser.add_argument(
        "--speeds", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        help="commanded forward speeds [m/s]",
    )
    args = parser.parse_args()

    def run(vx: float) -> dict:
        return argos.walk(controller="vmc", vx=vx, duration=args.duration, record_rate=50.0)

    with ThreadPoolExecutor() as pool:
        runs = list(pool.map(run, args.speeds))

    print(f"{'command':>8} {'achieved':>9} {'error':>7} {'lateral':>8} {'fell':>5} {'wall':>6}  [m/s, s]")
    achieved = []
    for vx, r in zip(args.speeds, runs):
        s = r["summary"]
        v = s["steady_mean_base_velocity"]
        achieved.append(v[0])
        print(f"{vx:8.2f} {v[0]:9.3f} {v[0] - vx:+7.3f} {v[1]:+8.3f} {str(s['fell']):>5} {s['wall_time']:6.2f}")

    fig, (ax_v, ax_t) = plt.subplots(1, 2, figsize=(11, 4.5))
    lim = [0.0, max(max(args.speeds), max(achieved)) * 1.1]
    ax_v.plot(lim, lim, "--", color="0.6", label="achieved = commanded")
    ax_v.plot(args.speeds, achieved, "o-", color="C0", label="framework 2 (argos.walk)")
    ax_v.set(xlabel="commanded $v_x$ [m/s]", ylabel="achieved steady $v_x$ [m/s]", xlim=lim, ylim=lim,
             title=f"velocity tracking, {args.duration:g} s runs")
    ax_v.grid(alpha=0.3)
    ax_v.legend(loc="upper left")
    for i, (vx, r) in enumerate(zip(args.speeds, runs)):
        ax_t.plot(r["t"], r["base_linear_velocity"][:, 0], color=f"C{i % 10}", lw=1, label=f"{vx:g} m/s")
        ax_t.axhline(vx, color=f"C{i % 10}", ls=":", lw=1)
    ax_t.set(xlabel="t [s]", ylabel="trunk $v_x$ [m/s]", title="forward velocity (dotted: command)")
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    rms = float(np.sqrt(np.mean((np.array(achieved) - np.array(args.speeds)) ** 2)))
    print(f"RMS tracking error over the sweep: {rms:.3f} m/s")


if __name__ == "__main__":
    main()
