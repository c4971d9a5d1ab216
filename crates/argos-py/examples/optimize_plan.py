"""Thesis section 4.4 (Appendix F) from Python: ``argos.optimize`` plans a trot of Argos by
trajectory optimisation (single-rigid-body dynamics, Hermite-Simpson collocation, argos's own
interior point in Rust), prints the solver's statistics and plots the planned CoM x(t) and z(t)
and the planned normal foot forces.

Build and run (from the repository root):

    VIRTUAL_ENV=$PWD/.venv .venv/bin/maturin develop --release -m crates/argos-py/Cargo.toml
    .venv/bin/python crates/argos-py/examples/optimize_plan.py [OUT.png] [--vx V] [--steps N]
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import argos  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="optimize_plan.png", help="PNG to write")
    parser.add_argument("--vx", type=float, default=0.4, help="target mean forward velocity [m/s]")
    parser.add_argument("--steps", type=int, default=4, help="gait cycles (Appendix F: 4)")
    args = parser.parse_args()

    plan = argos.optimize(args.vx, steps=args.steps)
    print(
        f"trot at {plan.vx:g} m/s: {plan.status} after {plan.iterations} iterations, "
        f"objective {plan.objective:.2f}, max violation {plan.max_violation:.1e}"
    )
    print(
        f"{plan.num_variables} variables, {plan.num_constraints} constraints, "
        f"{plan.num_segments} segments of {plan.h:g} s ({plan.duration:g} s)"
    )
    print(
        f"solve {plan.solve_time * 1e3:.1f} ms (callbacks {plan.callback_time * 1e3:.1f} ms, "
        f"linear solver {plan.linear_solver_time * 1e3:.1f} ms)"
    )
    print(f"planned mean v_x {plan.mean_vx:.4f} m/s (Table 4-7 at 0.4 m/s: 0.39)")

    s = plan.samples(0.01)
    t, states, forces, contact = s["t"], s["states"], s["forces"], s["contact"]
    weight = plan.setup["mass"] * plan.setup["gravity"]
    total_fz = forces[:, :, 2].sum(axis=1)
    print(
        f"CoM height {states[:, 2].min():.3f}-{states[:, 2].max():.3f} m; total normal force "
        f"mean {total_fz.mean():.1f} N (weight {weight:.1f} N), peak per foot "
        f"{forces[:, :, 2].max():.0f} N"
    )

    fig, (ax_x, ax_z, ax_f) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    ax_x.plot(t, states[:, 0], color="C0", label="planned CoM x")
    ax_x.plot(t, plan.vx * t, "--", color="0.5", label=f"reference {plan.vx:g} t")
    ax_x.plot(plan.t, plan.states[:, 0], ".", color="C0", ms=4, label="collocation points")
    ax_x.set(ylabel="x [m]", title=f"argos.optimize({plan.vx:g}): {plan.status}, "
             f"{plan.iterations} iterations, mean $v_x$ {plan.mean_vx:.3f} m/s")
    ax_x.legend(fontsize="small")
    ax_z.plot(t, states[:, 2], color="C1")
    ax_z.set(ylabel="CoM z [m]")
    # Diagonal pairs carry nearly equal forces in a trot: rear legs dashed over the front ones.
    for i, leg in enumerate(argos.LEGS):
        style = dict(lw=2.2, ls="-") if leg.startswith("F") else dict(lw=1.2, ls="--")
        ax_f.plot(t, forces[:, i, 2], color=f"C{i}", label=leg, **style)
    ax_f.plot(t, total_fz, color="k", lw=0.8, alpha=0.6, label="sum")
    ax_f.axhline(weight, color="0.5", ls="--", lw=0.8, label="weight")
    ax_f.set(xlabel="t [s]", ylabel="normal force $F_z$ [N]")
    ax_f.set_ylim(0, 1.35 * total_fz.max())
    ax_f.legend(fontsize="small", ncol=6, loc="upper center")
    for ax in (ax_x, ax_z, ax_f):
        ax.grid(alpha=0.3)
    # Shade the swing phases of FL (and RR; FR and RL swing in the other half of the trot).
    swing = ~contact[:, 0]
    edges = np.flatnonzero(np.diff(np.r_[0, swing.astype(int), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        ax_f.axvspan(t[a], t[min(b, len(t) - 1)], color="C0", alpha=0.08, lw=0)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
