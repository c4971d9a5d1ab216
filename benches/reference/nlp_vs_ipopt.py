"""argos's NLP solver (argos-to's interior point) against IPOPT (through CasADi) on the test
problems of argos-to (crates/argos-to/src/problems.rs): Rosenbrock, 20 Hock-Schittkowski
problems and a degenerate problem (LICQ fails at its optimum), each written here again in
CasADi SX, independently of argos, with the same bounds, starting points and constraints.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/nlp_vs_ipopt.py --repeats 20

Both solve with tol = 1e-8 and exact Hessians (IPOPT: its defaults, MUMPS, monotone barrier,
print_level 0). argos solves through ``argos.nlp.solve_test_problem`` (the problem in Rust with
automatic-differentiation derivatives, no Python callbacks); IPOPT through ``casadi.nlpsol``
(CasADi's compiled SX functions). Per problem the table reports both optimal objectives, the
difference |f_argos - f_IPOPT| / max(1, |f_IPOPT|), both iteration counts and the median time
of a solve over ``--repeats`` solves: the solvers' own figures (argos ``solve_time``, IPOPT's
``t_wall_total`` from CasADi's stats) and the wall clock of the Python call, with their ratio
argos / IPOPT (< 1: argos faster). A check column evaluates the CasADi formulation at argos's
solution: its objective must equal argos's and its constraints and bounds must hold (to 1e-6),
so a mistranscribed problem shows up even where both solvers agree.

Exits 1 if an objective differs by more than 1e-6 (relative, as above), a solver does not end
optimal, or the check fails.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import casadi as ca
import numpy as np

import argos.nlp

TOLERANCE = 1e-6
INF = math.inf


@dataclass
class Problem:
    """min f(x) s.t. lbg <= g(x) <= ubg, lbx <= x <= ubx, from x0."""

    name: str
    x0: list[float]
    f: Callable[[ca.SX], ca.SX]
    g: Callable[[ca.SX], list] = lambda x: []
    lbg: list[float] = field(default_factory=list)
    ubg: list[float] = field(default_factory=list)
    lbx: list[float] | None = None
    ubx: list[float] | None = None

    @property
    def n(self) -> int:
        return len(self.x0)


def _rosenbrock(x: ca.SX) -> ca.SX:
    return 100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2


def _hs035(x: ca.SX) -> ca.SX:
    return (
        9 - 8 * x[0] - 6 * x[1] - 4 * x[2]
        + 2 * x[0] ** 2 + 2 * x[1] ** 2 + x[2] ** 2 + 2 * x[0] * x[1] + 2 * x[0] * x[2]
    )


def _hs043_g(x: ca.SX) -> list:
    return [
        8 - x[0] ** 2 - x[1] ** 2 - x[2] ** 2 - x[3] ** 2 - x[0] + x[1] - x[2] + x[3],
        10 - x[0] ** 2 - 2 * x[1] ** 2 - x[2] ** 2 - 2 * x[3] ** 2 + x[0] + x[3],
        5 - 2 * x[0] ** 2 - x[1] ** 2 - x[2] ** 2 - 2 * x[0] + x[1] + x[3],
    ]


def _hs076(x: ca.SX) -> ca.SX:
    return (
        x[0] ** 2 + 0.5 * x[1] ** 2 + x[2] ** 2 + 0.5 * x[3] ** 2
        - x[0] * x[2] + x[2] * x[3] - x[0] - 3 * x[1] + x[2] - x[3]
    )


# Hock & Schittkowski, "Test Examples for Nonlinear Programming Codes" (1981): problems as
# there, starting points as there (HS21: from the infeasible start (-1, -1)). "g >= 0" rows
# have lbg 0, ubg inf; equalities lbg = ubg = 0.
PROBLEMS: list[Problem] = [
    Problem("Rosenbrock", [-1.2, 1.0], _rosenbrock),
    Problem("Hs001", [-2.0, 1.0], _rosenbrock, lbx=[-INF, -1.5]),
    Problem("Hs003", [10.0, 1.0], lambda x: x[1] + 1e-5 * (x[1] - x[0]) ** 2, lbx=[-INF, 0.0]),
    Problem("Hs004", [1.125, 0.125], lambda x: (x[0] + 1) ** 3 / 3 + x[1], lbx=[1.0, 0.0]),
    Problem(
        "Hs005",
        [0.0, 0.0],
        lambda x: ca.sin(x[0] + x[1]) + (x[0] - x[1]) ** 2 - 1.5 * x[0] + 2.5 * x[1] + 1,
        lbx=[-1.5, -3.0],
        ubx=[4.0, 3.0],
    ),
    Problem(
        "Hs006",
        [-1.2, 1.0],
        lambda x: (1 - x[0]) ** 2,
        lambda x: [10 * (x[1] - x[0] ** 2)],
        [0.0],
        [0.0],
    ),
    Problem(
        "Hs007",
        [2.0, 2.0],
        lambda x: ca.log(1 + x[0] ** 2) - x[1],
        lambda x: [(1 + x[0] ** 2) ** 2 + x[1] ** 2 - 4],
        [0.0],
        [0.0],
    ),
    Problem(
        "Hs009",
        [0.0, 0.0],
        lambda x: ca.sin(math.pi * x[0] / 12) * ca.cos(math.pi * x[1] / 16),
        lambda x: [4 * x[0] - 3 * x[1]],
        [0.0],
        [0.0],
    ),
    Problem(
        "Hs010",
        [-10.0, 10.0],
        lambda x: x[0] - x[1],
        lambda x: [-3 * x[0] ** 2 + 2 * x[0] * x[1] - x[1] ** 2 + 1],
        [0.0],
        [INF],
    ),
    Problem(
        "Hs011",
        [4.9, 0.1],
        lambda x: (x[0] - 5) ** 2 + x[1] ** 2 - 25,
        lambda x: [-x[0] ** 2 + x[1]],
        [0.0],
        [INF],
    ),
    Problem(
        "Hs012",
        [0.0, 0.0],
        lambda x: 0.5 * x[0] ** 2 + x[1] ** 2 - x[0] * x[1] - 7 * x[0] - 7 * x[1],
        lambda x: [25 - 4 * x[0] ** 2 - x[1] ** 2],
        [0.0],
        [INF],
    ),
    Problem(
        "Hs014",
        [2.0, 2.0],
        lambda x: (x[0] - 2) ** 2 + (x[1] - 1) ** 2,
        lambda x: [x[0] - 2 * x[1] + 1, -x[0] ** 2 / 4 - x[1] ** 2 + 1],
        [0.0, 0.0],
        [0.0, INF],
    ),
    Problem(
        "Hs021",
        [-1.0, -1.0],
        lambda x: 0.01 * x[0] ** 2 + x[1] ** 2 - 100,
        lambda x: [10 * x[0] - x[1] - 10],
        [0.0],
        [INF],
        lbx=[2.0, -50.0],
        ubx=[50.0, 50.0],
    ),
    Problem(
        "Hs028",
        [-4.0, 1.0, 1.0],
        lambda x: (x[0] + x[1]) ** 2 + (x[1] + x[2]) ** 2,
        lambda x: [x[0] + 2 * x[1] + 3 * x[2] - 1],
        [0.0],
        [0.0],
    ),
    Problem(
        "Hs035",
        [0.5, 0.5, 0.5],
        _hs035,
        lambda x: [3 - x[0] - x[1] - 2 * x[2]],
        [0.0],
        [INF],
        lbx=[0.0, 0.0, 0.0],
    ),
    Problem(
        "Hs039",
        [2.0] * 4,
        lambda x: -x[0],
        lambda x: [x[1] - x[0] ** 3 - x[2] ** 2, x[0] ** 2 - x[1] - x[3] ** 2],
        [0.0, 0.0],
        [0.0, 0.0],
    ),
    Problem(
        "Hs040",
        [0.8] * 4,
        lambda x: -x[0] * x[1] * x[2] * x[3],
        lambda x: [x[0] ** 3 + x[1] ** 2 - 1, x[0] ** 2 * x[3] - x[2], x[3] ** 2 - x[1]],
        [0.0] * 3,
        [0.0] * 3,
    ),
    Problem(
        "Hs043",
        [0.0] * 4,
        lambda x: (
            x[0] ** 2 + x[1] ** 2 + 2 * x[2] ** 2 + x[3] ** 2
            - 5 * x[0] - 5 * x[1] - 21 * x[2] + 7 * x[3]
        ),
        _hs043_g,
        [0.0] * 3,
        [INF] * 3,
    ),
    Problem(
        "Hs048",
        [3.0, 5.0, -3.0, 2.0, -2.0],
        lambda x: (x[0] - 1) ** 2 + (x[1] - x[2]) ** 2 + (x[3] - x[4]) ** 2,
        lambda x: [x[0] + x[1] + x[2] + x[3] + x[4] - 5, x[2] - 2 * (x[3] + x[4]) + 3],
        [0.0, 0.0],
        [0.0, 0.0],
    ),
    Problem(
        "Hs071",
        [1.0, 5.0, 5.0, 1.0],
        lambda x: x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        lambda x: [x[0] * x[1] * x[2] * x[3], x[0] ** 2 + x[1] ** 2 + x[2] ** 2 + x[3] ** 2],
        [25.0, 40.0],
        [INF, 40.0],
        lbx=[1.0] * 4,
        ubx=[5.0] * 4,
    ),
    Problem(
        "Hs076",
        [0.5] * 4,
        _hs076,
        lambda x: [
            5 - x[0] - 2 * x[1] - x[2] - x[3],
            4 - 3 * x[0] - x[1] - 2 * x[2] + x[3],
            x[1] + 4 * x[2] - 1.5,
        ],
        [0.0] * 3,
        [INF] * 3,
        lbx=[0.0] * 4,
    ),
    # min x0 + x1 s.t. x0 + x1 >= 1, 2 x0 + 2 x1 >= 2: both active and linearly dependent.
    Problem(
        "Degenerate",
        [3.0, -1.0],
        lambda x: x[0] + x[1],
        lambda x: [x[0] + x[1] - 1, 2 * (x[0] + x[1]) - 2],
        [0.0, 0.0],
        [INF, INF],
    ),
]


@dataclass
class Row:
    name: str
    known: float | None
    ipopt_f: float
    argos_f: float
    ipopt_status: str
    argos_status: str
    ipopt_iterations: int
    argos_iterations: int
    ipopt_time: float  # median t_wall_total [s]
    argos_time: float  # median solve_time [s]
    ipopt_wall: float  # median wall clock of the Python call [s]
    argos_wall: float
    check_error: float  # CasADi's f and violation at argos's x

    @property
    def rel_diff(self) -> float:
        return abs(self.argos_f - self.ipopt_f) / max(1.0, abs(self.ipopt_f))

    @property
    def ok(self) -> bool:
        return (
            self.rel_diff <= TOLERANCE
            and self.ipopt_status == "Solve_Succeeded"
            and self.argos_status == "optimal"
            and self.check_error <= TOLERANCE
        )


@dataclass
class Result:
    rows: list[Row]
    repeats: int

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.rows)

    @property
    def failures(self) -> list[Row]:
        return [r for r in self.rows if not r.ok]

    def report(self) -> str:
        head = (
            f"{'problem':<11} {'IPOPT f*':>16} {'argos f*':>16} {'|df| rel':>8} "
            f"{'it IPOPT':>8} {'it argos':>8} {'t IPOPT':>9} {'t argos':>9} {'ratio':>6} "
            f"{'wall IP':>9} {'wall ar':>9} {'ratio':>6}  {'check':>7}  status"
        )
        lines = [
            f"argos {argos.__version__} vs IPOPT (CasADi {ca.CasadiMeta.version()}), tol 1e-8, "
            f"median of {self.repeats} solve(s); times in ms, ratio = argos / IPOPT; t = the "
            f"solver's own time (argos solve_time, IPOPT t_wall_total), wall = the Python call",
            head,
            "-" * len(head),
        ]
        for r in self.rows:
            status = "ok" if r.ok else f"FAIL (IPOPT {r.ipopt_status}, argos {r.argos_status})"
            lines.append(
                f"{r.name:<11} {r.ipopt_f:>16.10g} {r.argos_f:>16.10g} {r.rel_diff:>8.1e} "
                f"{r.ipopt_iterations:>8d} {r.argos_iterations:>8d} "
                f"{r.ipopt_time * 1e3:>9.3f} {r.argos_time * 1e3:>9.3f} "
                f"{r.argos_time / r.ipopt_time:>6.3f} "
                f"{r.ipopt_wall * 1e3:>9.3f} {r.argos_wall * 1e3:>9.3f} "
                f"{r.argos_wall / r.ipopt_wall:>6.3f}  {r.check_error:>7.1e}  {status}"
            )
        it_ip = sum(r.ipopt_iterations for r in self.rows)
        it_ar = sum(r.argos_iterations for r in self.rows)
        t_ratio = statistics.median(r.argos_time / r.ipopt_time for r in self.rows)
        w_ratio = statistics.median(r.argos_wall / r.ipopt_wall for r in self.rows)
        worst = max(self.rows, key=lambda r: r.rel_diff)
        lines.append("-" * len(head))
        lines.append(
            f"{len(self.rows)} problems, {len(self.rows) - len(self.failures)} agree; "
            f"iterations IPOPT {it_ip}, argos {it_ar}; median time ratio {t_ratio:.3f} "
            f"(solver), {w_ratio:.3f} (wall); worst |df| rel {worst.rel_diff:.1e} ({worst.name})"
        )
        return "\n".join(lines)


def _bounds(v: list[float] | None, n: int, fill: float) -> list[float]:
    return [fill] * n if v is None else list(v)


def ipopt_solver(p: Problem) -> tuple[ca.Function, ca.Function, dict]:
    """The CasADi+IPOPT solver of ``p``, a function (f, g) of x, and the solve arguments."""
    x = ca.SX.sym("x", p.n)
    f = p.f(x)
    g = ca.vertcat(*p.g(x)) if p.g(x) else ca.SX(0, 1)
    opts: dict[str, Any] = {
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.tol": 1e-8,
        "print_time": False,
        "record_time": True,  # t_wall_total in the stats without printing it
    }
    solver = ca.nlpsol(p.name, "ipopt", {"x": x, "f": f, "g": g}, opts)
    fg = ca.Function(f"{p.name}_fg", [x], [f, g])
    args = dict(
        x0=p.x0,
        lbx=_bounds(p.lbx, p.n, -INF),
        ubx=_bounds(p.ubx, p.n, INF),
        lbg=p.lbg,
        ubg=p.ubg,
    )
    return solver, fg, args


def check_error(p: Problem, fg: ca.Function, x: np.ndarray, f_argos: float) -> float:
    """max(|f_CasADi(x) - f_argos| / max(1, |f|), violation of the CasADi bounds at x)."""
    f, g = fg(x)
    f = float(f)
    g = np.asarray(g, float).ravel()
    err = abs(f - f_argos) / max(1.0, abs(f))
    lbx, ubx = _bounds(p.lbx, p.n, -INF), _bounds(p.ubx, p.n, INF)
    viol = [0.0]
    viol += [lo - v for lo, v in zip(lbx, x)] + [v - hi for hi, v in zip(ubx, x)]
    viol += [lo - v for lo, v in zip(p.lbg, g)] + [v - hi for hi, v in zip(p.ubg, g)]
    return max(err, max(viol))


def compare_problem(p: Problem, repeats: int) -> Row:
    solver, fg, args = ipopt_solver(p)
    ip_time, ip_wall, ar_time, ar_wall = [], [], [], []
    sol = stats = res = None
    for _ in range(repeats):
        t = time.perf_counter()
        sol = solver(**args)
        ip_wall.append(time.perf_counter() - t)
        stats = solver.stats()
        ip_time.append(stats["t_wall_total"])
        t = time.perf_counter()
        res = argos.nlp.solve_test_problem(p.name)
        ar_wall.append(time.perf_counter() - t)
        ar_time.append(res["solve_time"])
    assert sol is not None and stats is not None and res is not None
    return Row(
        name=p.name,
        known=res["optimum"],
        ipopt_f=float(sol["f"]),
        argos_f=res["objective"],
        ipopt_status=stats["return_status"],
        argos_status=res["status"],
        ipopt_iterations=int(stats["iter_count"]),
        argos_iterations=res["iterations"],
        ipopt_time=statistics.median(ip_time),
        argos_time=statistics.median(ar_time),
        ipopt_wall=statistics.median(ip_wall),
        argos_wall=statistics.median(ar_wall),
        check_error=check_error(p, fg, res["x"], res["objective"]),
    )


def compare(repeats: int = 20, names: list[str] | None = None) -> Result:
    """Solves every problem (or those in ``names``) ``repeats`` times with each solver."""
    known = set(argos.nlp.test_problem_names())
    ours = {p.name for p in PROBLEMS}
    if ours != known:
        raise RuntimeError(
            f"the reference's problems differ from argos's: only here {sorted(ours - known)}, "
            f"only in argos {sorted(known - ours)}"
        )
    chosen = [p for p in PROBLEMS if names is None or p.name in names]
    return Result([compare_problem(p, repeats) for p in chosen], repeats)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=20, help="solves per problem and solver")
    ap.add_argument("problems", nargs="*", help="names (default: all)")
    args = ap.parse_args(argv)
    res = compare(args.repeats, args.problems or None)
    print(res.report())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
