"""argos's NLP solver (argos-to's interior point) against IPOPT (through CasADi) on the test
problems of argos-to (crates/argos-to/src/problems/): Rosenbrock and a degenerate problem (LICQ
fails at its optimum) of the short set, the Hock-Schittkowski collection (every smooth problem of
HS1-HS119, "hs001" ... "hs119") and the degenerate and infeasible problems beside it
(complementarity, dependent equalities, a singular Hessian; infeasible linear, box and nonconvex
problems), each written here again in CasADi SX, independently of argos, with the same bounds,
starting points and constraints.

Run after `bash scripts/test.sh` (which installs argos and casadi into .venv):

    .venv/bin/python benches/reference/nlp_vs_ipopt.py --repeats 20
    .venv/bin/python benches/reference/nlp_vs_ipopt.py --repeats 1 --set short  # the 22 of old

Both solve with tol = 1e-8 and exact Hessians (IPOPT: its defaults, MUMPS, monotone barrier,
print_level 0). argos solves through ``argos.nlp.solve_test_problem`` (the problem in Rust with
automatic-differentiation derivatives, no Python callbacks); IPOPT through ``casadi.nlpsol``
(CasADi's compiled SX functions). Per problem the table reports both statuses, both final
objectives, the difference |f_argos - f_IPOPT| / max(1, |f_IPOPT|), both iteration counts and
the median time of a solve over ``--repeats`` solves: the solvers' own figures (argos
``solve_time``, IPOPT's ``t_wall_total`` from CasADi's stats) and the wall clock of the Python
call, with their ratio argos / IPOPT (< 1: argos faster). A check column evaluates the CasADi
formulation at argos's final point: its objective must equal argos's and (for the feasible
problems) its constraints and bounds must hold (to 1e-6, beyond the bound relaxation of 1e-8
max(1, |bound|) both solvers apply), so a mistranscribed problem shows up even where both
solvers agree. The summary gives the median iteration counts of both.

A problem agrees when both solvers end optimal at the same objective (1e-6, as above) and the
check holds, or, for the infeasible ones, when both report infeasibility. The disagreements of
today are listed in ``KNOWN_DISAGREEMENTS`` (argos's failures of crates/argos-to/tests/
hs_collection.rs, docs/hock-schittkowski.md). Exits 1 if another problem disagrees or a listed
one now agrees.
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
    Problem("hs001", [-2.0, 1.0], _rosenbrock, lbx=[-INF, -1.5]),
    Problem("hs003", [10.0, 1.0], lambda x: x[1] + 1e-5 * (x[1] - x[0]) ** 2, lbx=[-INF, 0.0]),
    Problem("hs004", [1.125, 0.125], lambda x: (x[0] + 1) ** 3 / 3 + x[1], lbx=[1.0, 0.0]),
    Problem(
        "hs005",
        [0.0, 0.0],
        lambda x: ca.sin(x[0] + x[1]) + (x[0] - x[1]) ** 2 - 1.5 * x[0] + 2.5 * x[1] + 1,
        lbx=[-1.5, -3.0],
        ubx=[4.0, 3.0],
    ),
    Problem(
        "hs006",
        [-1.2, 1.0],
        lambda x: (1 - x[0]) ** 2,
        lambda x: [10 * (x[1] - x[0] ** 2)],
        [0.0],
        [0.0],
    ),
    Problem(
        "hs007",
        [2.0, 2.0],
        lambda x: ca.log(1 + x[0] ** 2) - x[1],
        lambda x: [(1 + x[0] ** 2) ** 2 + x[1] ** 2 - 4],
        [0.0],
        [0.0],
    ),
    Problem(
        "hs009",
        [0.0, 0.0],
        lambda x: ca.sin(math.pi * x[0] / 12) * ca.cos(math.pi * x[1] / 16),
        lambda x: [4 * x[0] - 3 * x[1]],
        [0.0],
        [0.0],
    ),
    Problem(
        "hs010",
        [-10.0, 10.0],
        lambda x: x[0] - x[1],
        lambda x: [-3 * x[0] ** 2 + 2 * x[0] * x[1] - x[1] ** 2 + 1],
        [0.0],
        [INF],
    ),
    Problem(
        "hs011",
        [4.9, 0.1],
        lambda x: (x[0] - 5) ** 2 + x[1] ** 2 - 25,
        lambda x: [-x[0] ** 2 + x[1]],
        [0.0],
        [INF],
    ),
    Problem(
        "hs012",
        [0.0, 0.0],
        lambda x: 0.5 * x[0] ** 2 + x[1] ** 2 - x[0] * x[1] - 7 * x[0] - 7 * x[1],
        lambda x: [25 - 4 * x[0] ** 2 - x[1] ** 2],
        [0.0],
        [INF],
    ),
    Problem(
        "hs014",
        [2.0, 2.0],
        lambda x: (x[0] - 2) ** 2 + (x[1] - 1) ** 2,
        lambda x: [x[0] - 2 * x[1] + 1, -x[0] ** 2 / 4 - x[1] ** 2 + 1],
        [0.0, 0.0],
        [0.0, INF],
    ),
    Problem(
        "hs021",
        [-1.0, -1.0],
        lambda x: 0.01 * x[0] ** 2 + x[1] ** 2 - 100,
        lambda x: [10 * x[0] - x[1] - 10],
        [0.0],
        [INF],
        lbx=[2.0, -50.0],
        ubx=[50.0, 50.0],
    ),
    Problem(
        "hs028",
        [-4.0, 1.0, 1.0],
        lambda x: (x[0] + x[1]) ** 2 + (x[1] + x[2]) ** 2,
        lambda x: [x[0] + 2 * x[1] + 3 * x[2] - 1],
        [0.0],
        [0.0],
    ),
    Problem(
        "hs035",
        [0.5, 0.5, 0.5],
        _hs035,
        lambda x: [3 - x[0] - x[1] - 2 * x[2]],
        [0.0],
        [INF],
        lbx=[0.0, 0.0, 0.0],
    ),
    Problem(
        "hs039",
        [2.0] * 4,
        lambda x: -x[0],
        lambda x: [x[1] - x[0] ** 3 - x[2] ** 2, x[0] ** 2 - x[1] - x[3] ** 2],
        [0.0, 0.0],
        [0.0, 0.0],
    ),
    Problem(
        "hs040",
        [0.8] * 4,
        lambda x: -x[0] * x[1] * x[2] * x[3],
        lambda x: [x[0] ** 3 + x[1] ** 2 - 1, x[0] ** 2 * x[3] - x[2], x[3] ** 2 - x[1]],
        [0.0] * 3,
        [0.0] * 3,
    ),
    Problem(
        "hs043",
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
        "hs048",
        [3.0, 5.0, -3.0, 2.0, -2.0],
        lambda x: (x[0] - 1) ** 2 + (x[1] - x[2]) ** 2 + (x[3] - x[4]) ** 2,
        lambda x: [x[0] + x[1] + x[2] + x[3] + x[4] - 5, x[2] - 2 * (x[3] + x[4]) + 3],
        [0.0, 0.0],
        [0.0, 0.0],
    ),
    Problem(
        "hs071",
        [1.0, 5.0, 5.0, 1.0],
        lambda x: x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        lambda x: [x[0] * x[1] * x[2] * x[3], x[0] ** 2 + x[1] ** 2 + x[2] ** 2 + x[3] ** 2],
        [25.0, 40.0],
        [INF, 40.0],
        lbx=[1.0] * 4,
        ubx=[5.0] * 4,
    ),
    Problem(
        "hs076",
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


def hs(name, x0, f, eq=None, ge=None, lbx=None, ubx=None) -> Problem:
    """A problem in Hock & Schittkowski's form: equalities eq(x) = 0, inequalities ge(x) >= 0."""
    ne = len(eq(ca.SX.sym("t", len(x0)))) if eq else 0
    ni = len(ge(ca.SX.sym("t", len(x0)))) if ge else 0
    return Problem(
        name,
        [float(v) for v in x0],
        f,
        lambda x: (eq(x) if eq else []) + (ge(x) if ge else []),
        [0.0] * (ne + ni),
        [0.0] * ne + [INF] * ni,
        lbx,
        ubx,
    )


def _sq(v):
    return v * v


def _rb(x):
    return 100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2


_SQ2 = math.sqrt(2.0)
_SQ3 = math.sqrt(3.0)


def _hs025(x):
    s = 0
    for i in range(1, 100):
        u = 25 + (-50 * math.log(0.01 * i)) ** (2 / 3)
        s += (-0.01 * i + ca.exp(-((u - x[1]) ** x[2]) / x[0])) ** 2
    return s


_HS057_A = [8] * 2 + [10] * 4 + [12] * 4 + [14] * 3 + [16] * 3 + [18] * 2 + [20] * 3 + [22] * 3
_HS057_A += [24] * 3 + [26] * 3 + [28] * 2 + [30] * 3 + [32] * 2 + [34] + [36] * 2 + [38] * 2
_HS057_A += [40, 42]
_HS057_B = [0.49, 0.49, 0.48, 0.47, 0.48, 0.47, 0.46, 0.46, 0.45, 0.43, 0.45, 0.43, 0.43]
_HS057_B += [0.44, 0.43, 0.43, 0.46, 0.45, 0.42, 0.42, 0.43, 0.41, 0.41, 0.40, 0.42, 0.40]
_HS057_B += [0.40, 0.41, 0.40, 0.41, 0.41, 0.40, 0.40, 0.40, 0.38, 0.41, 0.40, 0.40, 0.41]
_HS057_B += [0.38, 0.40, 0.40, 0.39, 0.39]


def _hs057(x):
    return sum(
        (b - x[0] - (0.49 - x[0]) * ca.exp(-x[1] * (a - 8))) ** 2
        for a, b in zip(_HS057_A, _HS057_B)
    )


def _hs059(x):
    x1, x2 = x[0], x[1]
    return (
        -75.196 + 3.8112 * x1 + 0.0020567 * x1**3 - 1.0345e-5 * x1**4 + 6.8306 * x2
        - 0.030234 * x1 * x2 + 1.28134e-3 * x2 * x1**2 + 2.266e-7 * x1**4 * x2
        - 0.25645 * x2**2 + 0.0034604 * x2**3 - 1.3514e-5 * x2**4 + 28.106 / (x2 + 1)
        + 5.2375e-6 * x1**2 * x2**2 + 6.3e-8 * x1**3 * x2**2 - 7e-10 * x1**3 * x2**3
        - 3.405e-4 * x1 * x2**2 + 1.6638e-6 * x1 * x2**3 + 2.8673 * ca.exp(0.0005 * x1 * x2)
        - 3.5256e-5 * x1**3 * x2 - 0.12694 * x1**2
    )


def _hs062(x):
    return -32.174 * (
        255 * ca.log((x[0] + x[1] + x[2] + 0.03) / (0.09 * x[0] + x[1] + x[2] + 0.03))
        + 280 * ca.log((x[1] + x[2] + 0.03) / (0.07 * x[1] + x[2] + 0.03))
        + 290 * ca.log((x[2] + 0.03) / (0.13 * x[2] + 0.03))
    )


_HS070_Y = [0.00189, 0.1038, 0.268, 0.506, 0.577, 0.604, 0.725, 0.898, 0.947, 0.845, 0.702]
_HS070_Y += [0.528, 0.385, 0.257, 0.159, 0.0869, 0.0453, 0.01509, 0.00189]


def _hs070(x):
    b = x[2] + (1 - x[2]) * x[3]
    s = 0
    for i, y in enumerate(_HS070_Y):
        c = 0.1 if i == 0 else float(i)
        # As in the SIF transcription (CUTEst): divided by 1 + 1/(12 x); its optimum is HS's.
        y1 = x[2] / (1 + 1 / (12 * x[1])) * b ** x[1] * (x[1] / 6.2832) ** 0.5
        y1 = y1 * (c / 7.658) ** (x[1] - 1) * ca.exp(x[1] - b * c * x[1] / 7.658)
        y2 = (1 - x[2]) / (1 + 1 / (12 * x[0])) * (b / x[3]) ** x[0] * (x[0] / 6.2832) ** 0.5
        y2 = y2 * (c / 7.658) ** (x[0] - 1) * ca.exp(x[0] - b * c * x[0] / (7.658 * x[3]))
        s += (y1 + y2 - y) ** 2
    return s


def _hs073_ge(x):
    q = 0.28 * x[0] ** 2 + 0.19 * x[1] ** 2 + 20.5 * x[2] ** 2 + 0.62 * x[3] ** 2
    return [
        2.3 * x[0] + 5.6 * x[1] + 11.1 * x[2] + 1.3 * x[3] - 5,
        12 * x[0] + 11.9 * x[1] + 41.8 * x[2] + 52.1 * x[3] - 21 - 1.645 * ca.sqrt(q),
    ]


def _hs074(a, c4):
    def eq(x):
        return [
            1000 * ca.sin(-x[2] - 0.25) + 1000 * ca.sin(-x[3] - 0.25) + 894.8 - x[0],
            1000 * ca.sin(x[2] - 0.25) + 1000 * ca.sin(x[2] - x[3] - 0.25) + 894.8 - x[1],
            1000 * ca.sin(x[3] - 0.25) + 1000 * ca.sin(x[3] - x[2] - 0.25) + c4,
        ]

    return dict(
        f=lambda x: 3 * x[0] + 1e-6 * x[0] ** 3 + 2 * x[1] + 2e-6 / 3 * x[1] ** 3,
        eq=eq,
        ge=lambda x: [x[3] - x[2] + a, x[2] - x[3] + a],
        lbx=[0, 0, -a, -a],
        ubx=[1200, 1200, a, a],
    )


def _hs078_eq(x):
    return [
        sum(x[i] ** 2 for i in range(5)) - 10,
        x[1] * x[2] - 5 * x[3] * x[4],
        x[0] ** 3 + x[1] ** 3 + 1,
    ]


def _prod(x, n):
    p = x[0]
    for i in range(1, n):
        p = p * x[i]
    return p


_HS083_A = [85.334407, 0.0056858, 0.0006262, 0.0022053, 80.51249, 0.0071317, 0.0029955]
_HS083_A += [0.0021813, 9.300961, 0.0047026, 0.0012547, 0.0019085]


def _hs083_ge(x):
    a = _HS083_A
    v1 = a[0] + a[1] * x[1] * x[4] + a[2] * x[0] * x[3] - a[3] * x[2] * x[4]
    v2 = a[4] + a[5] * x[1] * x[4] + a[6] * x[0] * x[1] + a[7] * x[2] ** 2 - 90
    v3 = a[8] + a[9] * x[2] * x[4] + a[10] * x[0] * x[2] + a[11] * x[2] * x[3] - 20
    return [v1, 92 - v1, v2, 20 - v2, v3, 5 - v3]


_HS084_A = [-24345, -8720288.849, 150512.5253, -156.6950325, 476470.3222, 729482.8271]
_HS084_A += [-145421.402, 2931.1506, -40.427932, 5106.192, 15711.36, -155011.1084]
_HS084_A += [4360.53352, 12.9492344, 10236.884, 13176.786, -326669.5104, 7390.68412]
_HS084_A += [-27.8986976, 16643.076, 30988.146]


def _hs084_row(x, k):
    a = _HS084_A
    return x[0] * (a[k] + a[k + 1] * x[1] + a[k + 2] * x[2] + a[k + 3] * x[3] + a[k + 4] * x[4])


def _hs084_ge(x):
    r1, r2, r3 = _hs084_row(x, 6), _hs084_row(x, 11), _hs084_row(x, 16)
    return [r1, 294000 - r1, r2, 294000 - r2, r3, 277200 - r3]


def _hs084(x):
    a = _HS084_A
    return -a[0] - x[0] * (a[1] + a[2] * x[1] + a[3] * x[2] + a[4] * x[3] + a[5] * x[4])


_HS086_A = [
    [-16, 2, 0, 1, 0], [0, -2, 0, 4, 2], [-3.5, 0, 2, 0, 0], [0, -2, 0, -4, -1],
    [0, -9, -2, 1, -2.8], [2, 0, -4, 0, 0], [-1, -1, -1, -1, -1], [-1, -2, -3, -2, -1],
    [1, 2, 3, 4, 5], [1, 1, 1, 1, 1],
]
_HS086_B = [-40, -2, -0.25, -4, -4, -1, -40, -60, 5, 1]
_HS086_C = [
    [30, -20, -10, 32, -10], [-20, 39, -6, -31, 32], [-10, -6, 10, -6, -10],
    [32, -31, -6, 39, -20], [-10, 32, -10, -20, 30],
]
_HS086_D = [4, 8, 10, 6, 2]
_HS086_E = [-15, -27, -36, -18, -12]


def _hs086(x):
    f = sum(_HS086_E[j] * x[j] + _HS086_D[j] * x[j] ** 3 for j in range(5))
    return f + sum(_HS086_C[i][j] * x[i] * x[j] for i in range(5) for j in range(5))


def _hs086_ge(x):
    return [sum(a[j] * x[j] for j in range(5)) - b for a, b in zip(_HS086_A, _HS086_B)]


def _hs093(x):
    p = x[0] * x[3] * (x[0] + x[1] + x[2])
    q = x[1] * x[2] * (x[0] + 1.57 * x[1] + x[3])
    return 0.0204 * p + 0.0187 * q + 0.0607 * p * x[4] ** 2 + 0.0437 * q * x[5] ** 2


def _hs093_ge(x):
    p = x[0] * x[3] * (x[0] + x[1] + x[2])
    q = x[1] * x[2] * (x[0] + 1.57 * x[1] + x[3])
    return [0.001 * _prod(x, 6) - 2.07, 1 - 0.00062 * p * x[4] ** 2 - 0.00058 * q * x[5] ** 2]


def _hs095(b):
    def ge(x):
        return [
            17.1 * x[0] + 38.2 * x[1] + 204.2 * x[2] + 212.3 * x[3] + 623.4 * x[4]
            + 1495.5 * x[5] - 169 * x[0] * x[2] - 3580 * x[2] * x[4] - 3810 * x[3] * x[4]
            - 18500 * x[3] * x[5] - 24300 * x[4] * x[5] - b[0],
            17.9 * x[0] + 36.8 * x[1] + 113.9 * x[2] + 169.7 * x[3] + 337.8 * x[4]
            + 1385.2 * x[5] - 139 * x[0] * x[2] - 2450 * x[3] * x[4] - 16600 * x[3] * x[5]
            - 17200 * x[4] * x[5] - b[1],
            -273 * x[1] - 70 * x[3] - 819 * x[4] + 26000 * x[3] * x[4] - b[2],
            159.9 * x[0] - 311 * x[1] + 587 * x[3] + 391 * x[4] + 2198 * x[5]
            - 14000 * x[0] * x[5] - b[3],
        ]

    return dict(
        f=lambda x: 4.3 * x[0] + 31.8 * x[1] + 63.3 * x[2] + 15.8 * x[3] + 68.5 * x[4]
        + 4.7 * x[5],
        ge=ge,
        lbx=[0.0] * 6,
        ubx=[0.31, 0.046, 0.068, 0.042, 0.028, 0.0134],
    )


_HS099_A = [0, 50, 50, 75, 75, 75, 100, 100]
_HS099_T = [0, 25, 50, 100, 150, 200, 290, 380]


def _hs099_rpq(x):
    # HS99's recursions: r (the objective's sum), p and q (the two equalities' left sides).
    r, p, q = 0, 0, 0
    for i in range(1, 8):
        dt = _HS099_T[i] - _HS099_T[i - 1]
        acc = _HS099_A[i] * ca.sin(x[i - 1]) - 32
        r = r + _HS099_A[i] * dt * ca.cos(x[i - 1])
        p = p + dt * q + 0.5 * dt**2 * acc
        q = q + dt * acc
    return r, p, q


def _hs101(a, lo, hi):
    def pw(x, e):
        t = 1
        for i, ei in enumerate(e):
            if ei != 0:
                t = t * x[i] ** ei
        return t

    def f(x):
        return (
            10 * pw(x, [1, -1, 0, 2, 0, -3, a]) + 15 * pw(x, [-1, -2, 1, 1, -1, 0, -0.5])
            + 20 * pw(x, [-2, 1, 0, -1, -2, 1, 0]) + 25 * pw(x, [2, 2, -1, 0, 0.5, -2, 1])
        )

    def ge(x):
        return [
            1 - 0.5 * pw(x, [0.5, 0, -1, 0, 0, -2, 1]) - 0.7 * pw(x, [3, 1, -2, 0, 0, 1, 0.5])
            - 0.2 * pw(x, [0, -1, 1, -0.5, 0, 2 / 3, 0.25]),
            1 - 1.3 * pw(x, [-0.5, 1, -1, 0, -1, 1, 0]) - 0.8 * pw(x, [0, 0, 1, -1, -1, 2, 0])
            - 3.1 * pw(x, [-1, 0.5, 0, -2, -1, 1 / 3, 0]),
            1 - 2 * pw(x, [1, 0, -1.5, 0, 1, -1, 1 / 3]) - 0.1 * pw(x, [0, 1, -0.5, 0, 1, -1, -0.5])
            - pw(x, [-1, 1, 0.5, 0, 1, 0, 0]) - 0.65 * pw(x, [0, -2, 1, 0, 1, -1, 1]),
            1 - 0.2 * pw(x, [-2, 1, 0, -1, 0.5, 0, 1 / 3])
            - 0.3 * pw(x, [0.5, 2, 1, 1 / 3, -2 / 3, 0, 0.25])
            - 0.4 * pw(x, [-3, -2, 1, 0, 1, 0, 0.75]) - 0.5 * pw(x, [0, 0, -2, 1, 0, 0, 0.5]),
            f(x) - lo,
            hi - f(x),
        ]

    return dict(f=f, ge=ge, lbx=[0.1] * 6 + [0.01], ubx=[10.0] * 7)


def _hs104_f(x):
    return (
        0.4 * x[0] ** 0.67 * x[6] ** -0.67 + 0.4 * x[1] ** 0.67 * x[7] ** -0.67 + 10 - x[0] - x[1]
    )


def _hs104_ge(x):
    return [
        1 - 0.0588 * x[4] * x[6] - 0.1 * x[0],
        1 - 0.0588 * x[5] * x[7] - 0.1 * x[0] - 0.1 * x[1],
        1 - 4 * x[2] / x[4] - 2 * x[2] ** -0.71 / x[4] - 0.0588 * x[2] ** -1.3 * x[6],
        1 - 4 * x[3] / x[5] - 2 * x[3] ** -0.71 / x[5] - 0.0588 * x[3] ** -1.3 * x[7],
        _hs104_f(x) - 1,
        4.2 - _hs104_f(x),
    ]


# HS105's data: y_i, i = 1..235, in runs (value, count).
_HS105_RUNS = [
    (95, 1), (105, 1), (110, 4), (115, 4), (120, 15), (125, 15), (130, 15), (135, 13),
    (140, 21), (145, 12), (150, 17), (155, 4), (160, 20), (165, 8), (170, 17), (175, 8),
    (180, 6), (185, 6), (190, 7), (195, 4), (200, 3), (205, 3), (210, 8), (215, 1), (220, 6),
    (230, 5), (235, 1), (240, 7), (245, 1), (250, 2),
]


def _hs105(x):
    s = 0
    for y, count in _HS105_RUNS:
        a = x[0] / x[5] * ca.exp(-((y - x[2]) ** 2) / (2 * x[5] ** 2))
        b = x[1] / x[6] * ca.exp(-((y - x[3]) ** 2) / (2 * x[6] ** 2))
        c = (1 - x[1] - x[0]) / x[7] * ca.exp(-((y - x[4]) ** 2) / (2 * x[7] ** 2))
        s += count * ca.log((a + b + c) / math.sqrt(2 * math.pi))
    return -s


def _hs107_eq(x):
    c = 48.4 / 50.176 * math.sin(0.25)
    d = 48.4 / 50.176 * math.cos(0.25)
    y1, y2, y3, y4 = ca.sin(x[7]), ca.cos(x[7]), ca.sin(x[8]), ca.cos(x[8])
    y5, y6 = ca.sin(x[7] - x[8]), ca.cos(x[7] - x[8])
    v5, v6, v7 = x[4], x[5], x[6]
    return [
        0.4 - x[0] + 2 * c * v5**2 - v5 * v6 * (d * y1 + c * y2) - v5 * v7 * (d * y3 + c * y4),
        0.4 - x[1] + 2 * c * v6**2 + v5 * v6 * (d * y1 - c * y2) + v6 * v7 * (d * y5 - c * y6),
        0.8 + 2 * c * v7**2 + v5 * v7 * (d * y3 - c * y4) - v6 * v7 * (d * y5 + c * y6),
        0.2 - x[2] + 2 * d * v5**2 + v5 * v6 * (c * y1 - d * y2) + v5 * v7 * (c * y3 - d * y4),
        0.2 - x[3] + 2 * d * v6**2 - v5 * v6 * (c * y1 + d * y2) - v6 * v7 * (c * y5 + d * y6),
        -0.337 + 2 * d * v7**2 - v5 * v7 * (c * y3 + d * y4) + v6 * v7 * (c * y5 - d * y6),
    ]


def _hs108_ge(x):
    return [
        1 - x[2] ** 2 - x[3] ** 2,
        1 - x[4] ** 2 - x[5] ** 2,
        1 - x[8] ** 2,
        1 - x[0] ** 2 - (x[1] - x[8]) ** 2,
        1 - (x[0] - x[4]) ** 2 - (x[1] - x[5]) ** 2,
        1 - (x[0] - x[6]) ** 2 - (x[1] - x[7]) ** 2,
        1 - (x[2] - x[4]) ** 2 - (x[3] - x[5]) ** 2,
        1 - (x[2] - x[6]) ** 2 - (x[3] - x[7]) ** 2,
        1 - x[6] ** 2 - (x[7] - x[8]) ** 2,
        x[0] * x[3] - x[1] * x[2],
        x[2] * x[8],
        -x[4] * x[8],
        x[4] * x[7] - x[5] * x[6],
    ]


def _hs109_eq(x):
    a, b, c = 50.176, math.sin(0.25), math.cos(0.25)
    s, co = ca.sin, ca.cos
    return [
        x[4] * x[5] * s(-x[2] - 0.25) + x[4] * x[6] * s(-x[3] - 0.25) + 2 * b * x[4] ** 2
        - a * x[0] + 400 * a,
        x[4] * x[5] * s(x[2] - 0.25) + x[5] * x[6] * s(x[2] - x[3] - 0.25) + 2 * b * x[5] ** 2
        - a * x[1] + 400 * a,
        x[4] * x[6] * s(x[3] - 0.25) + x[5] * x[6] * s(x[3] - x[2] - 0.25) + 2 * b * x[6] ** 2
        + 881.779 * a,
        a * x[7] + x[4] * x[5] * co(-x[2] - 0.25) + x[4] * x[6] * co(-x[3] - 0.25) - 200 * a
        - 2 * c * x[4] ** 2 + 0.7533e-3 * a * x[4] ** 2,
        a * x[8] + x[4] * x[5] * co(x[2] - 0.25) + x[5] * x[6] * co(x[2] - x[3] - 0.25)
        - 2 * c * x[5] ** 2 + 0.7533e-3 * a * x[5] ** 2 - 200 * a,
        x[4] * x[6] * co(x[3] - 0.25) + x[5] * x[6] * co(x[3] - x[2] - 0.25) - 2 * c * x[6] ** 2
        + 22.938 * a + 0.7533e-3 * a * x[6] ** 2,
    ]


_HS111_C = [-6.089, -17.164, -34.054, -5.914, -24.721, -14.986, -24.1, -10.708, -26.662, -22.179]


def _hs111(x):
    e = [ca.exp(x[j]) for j in range(10)]
    tot = ca.log(sum(e))
    return sum(e[j] * (_HS111_C[j] + x[j] - tot) for j in range(10))


def _hs111_eq(x):
    e = [ca.exp(x[j]) for j in range(10)]
    return [
        e[0] + 2 * e[1] + 2 * e[2] + e[5] + e[9] - 2,
        e[3] + 2 * e[4] + e[5] + e[6] - 1,
        e[2] + e[6] + e[7] + 2 * e[8] + e[9] - 1,
    ]


def _hs112(x):
    tot = sum(x[j] for j in range(10))
    return sum(x[j] * (_HS111_C[j] + ca.log(x[j] / tot)) for j in range(10))


def _hs113(x):
    return (
        x[0] ** 2 + x[1] ** 2 + x[0] * x[1] - 14 * x[0] - 16 * x[1] + (x[2] - 10) ** 2
        + 4 * (x[3] - 5) ** 2 + (x[4] - 3) ** 2 + 2 * (x[5] - 1) ** 2 + 5 * x[6] ** 2
        + 7 * (x[7] - 11) ** 2 + 2 * (x[8] - 10) ** 2 + (x[9] - 7) ** 2 + 45
    )


def _hs113_ge(x):
    return [
        105 - 4 * x[0] - 5 * x[1] + 3 * x[6] - 9 * x[7],
        -10 * x[0] + 8 * x[1] + 17 * x[6] - 2 * x[7],
        8 * x[0] - 2 * x[1] - 5 * x[8] + 2 * x[9] + 12,
        -3 * (x[0] - 2) ** 2 - 4 * (x[1] - 3) ** 2 - 2 * x[2] ** 2 + 7 * x[3] + 120,
        -5 * x[0] ** 2 - 8 * x[1] - (x[2] - 6) ** 2 + 2 * x[3] + 40,
        -0.5 * (x[0] - 8) ** 2 - 2 * (x[1] - 4) ** 2 - 3 * x[4] ** 2 + x[5] + 30,
        -x[0] ** 2 - 2 * (x[1] - 2) ** 2 + 2 * x[0] * x[1] - 14 * x[4] + 6 * x[5],
        3 * x[0] - 6 * x[1] - 12 * (x[8] - 8) ** 2 + 7 * x[9],
    ]


def _hs114_ge(x):
    a, b = 0.99, 0.9
    g1 = 35.82 - 0.222 * x[9] - b * x[8]
    g2 = -133 + 3 * x[6] - a * x[9]
    g5 = 1.12 * x[0] + 0.13167 * x[0] * x[7] - 0.00667 * x[0] * x[7] ** 2 - a * x[3]
    g6 = 57.425 + 1.098 * x[7] - 0.038 * x[7] ** 2 + 0.325 * x[5] - a * x[6]
    return [
        g1, g2, -g1 + x[8] * (1 / b - b), -g2 + (1 / a - a) * x[9],
        g5, g6, -g5 + (1 / a - a) * x[3], -g6 + (1 / a - a) * x[6],
    ]


def _hs114_eq(x):
    return [
        1.22 * x[3] - x[0] - x[4],
        98000 * x[2] / (x[3] * x[8] + 1000 * x[2]) - x[5],
        (x[1] + x[4]) / x[0] - x[7],
    ]


def _hs116_ge(x):
    a, b, c, d, e, f = 0.002, 1.262626, 1.231059, 0.03475, 0.975, 0.00975
    return [
        x[2] - x[1],
        x[1] - x[0],
        1 - a * x[6] + a * x[7],
        x[10] + x[11] + x[12] - 50,
        250 - x[10] - x[11] - x[12],
        x[12] - b * x[9] + c * x[2] * x[9],
        x[4] - d * x[1] - e * x[1] * x[4] + f * x[1] ** 2,
        x[5] - d * x[2] - e * x[2] * x[5] + f * x[2] ** 2,
        x[3] - d * x[0] - e * x[0] * x[3] + f * x[0] ** 2,
        x[11] - b * x[8] + c * x[1] * x[8],
        x[10] - b * x[7] + c * x[0] * x[7],
        x[4] * x[6] - x[0] * x[7] - x[3] * x[6] + x[3] * x[7],
        1 - a * (x[1] * x[8] + x[4] * x[7] - x[0] * x[7] - x[5] * x[8]) - x[4] - x[5],
        x[1] * x[8] - x[2] * x[9] - x[5] * x[8] - 500 * x[1] + 500 * x[5] + x[1] * x[9],
        x[1] - 0.9 - a * (x[1] * x[9] - x[2] * x[9]),
    ]


def _hs117(x):
    y = [x[10 + j] for j in range(5)]
    f = -sum(_HS086_B[j] * x[j] for j in range(10))
    f += sum(_HS086_C[k][j] * y[k] * y[j] for k in range(5) for j in range(5))
    return f + 2 * sum(_HS086_D[j] * y[j] ** 3 for j in range(5))


def _hs117_ge(x):
    y = [x[10 + j] for j in range(5)]
    return [
        2 * sum(_HS086_C[k][j] * y[k] for k in range(5)) + 3 * _HS086_D[j] * y[j] ** 2
        + _HS086_E[j] - sum(_HS086_A[k][j] * x[k] for k in range(10))
        for j in range(5)
    ]


def _hs118(x):
    return sum(
        2.3 * x[3 * k] + 0.0001 * x[3 * k] ** 2 + 1.7 * x[3 * k + 1]
        + 0.0001 * x[3 * k + 1] ** 2 + 2.2 * x[3 * k + 2] + 0.00015 * x[3 * k + 2] ** 2
        for k in range(5)
    )


def _hs118_ge(x):
    rows = []
    for j in range(1, 5):
        for i, top in enumerate([13, 14, 13]):
            d = x[3 * j + i] - x[3 * j - 3 + i] + 7
            rows += [d, top - d]
    rows += [x[0] + x[1] + x[2] - 60, x[3] + x[4] + x[5] - 50, x[6] + x[7] + x[8] - 70]
    rows += [x[9] + x[10] + x[11] - 85, x[12] + x[13] + x[14] - 100]
    return rows


# HS119: the nonzero a_ij (1-based (i, j), i <= j) and b's columns.
_HS119_A = [
    (1, 1), (1, 4), (1, 7), (1, 8), (1, 16), (2, 2), (2, 3), (2, 7), (2, 10), (3, 3), (3, 7),
    (3, 9), (3, 10), (3, 14), (4, 4), (4, 7), (4, 11), (4, 15), (5, 5), (5, 6), (5, 10),
    (5, 12), (5, 16), (6, 6), (6, 8), (6, 15), (7, 7), (7, 11), (7, 13), (8, 8), (8, 10),
    (8, 15), (9, 9), (9, 12), (9, 16), (10, 10), (10, 14), (11, 11), (11, 13), (12, 12),
    (12, 14), (13, 13), (13, 14), (14, 14), (15, 15), (16, 16),
]
_HS119_B = [
    [0.22, 0.20, 0.19, 0.25, 0.15, 0.11, 0.12, 0.13, 1, 0, 0, 0, 0, 0, 0, 0],
    [-1.46, 0, -1.30, 1.82, -1.15, 0, 0.80, 0, 0, 1, 0, 0, 0, 0, 0, 0],
    [1.29, -0.89, 0, 0, -1.16, -0.96, 0, -0.49, 0, 0, 1, 0, 0, 0, 0, 0],
    [-1.10, -1.06, 0.95, -0.54, 0, -1.78, -0.41, 0, 0, 0, 0, 1, 0, 0, 0, 0],
    [0, 0, 0, -1.43, 1.51, 0.59, -0.33, -0.43, 0, 0, 0, 0, 1, 0, 0, 0],
    [0, -1.72, -0.33, 0, 1.62, 1.24, 0.21, -0.26, 0, 0, 0, 0, 0, 1, 0, 0],
    [1.12, 0, 0, 0.31, 0, 0, 1.12, 0, -0.36, 0, 0, 0, 0, 0, 1, 0],
    [0, 0.45, 0.26, -1.10, 0.58, 0, -1.03, 0.10, 0, 0, 0, 0, 0, 0, 0, 1],
]
_HS119_C = [2.5, 1.1, -3.1, -3.5, 1.3, 2.1, 2.3, -1.5]


def _hs119(x):
    q = [x[i] ** 2 + x[i] + 1 for i in range(16)]
    return sum(q[i - 1] * q[j - 1] for i, j in _HS119_A)


def _hs119_eq(x):
    return [sum(b[j] * x[j] for j in range(16)) - c for b, c in zip(_HS119_B, _HS119_C)]


# The collection beyond the problems above: Hock & Schittkowski (1981) numbering, x0 and bounds
# as there; HS's own form (equalities = 0 first, then inequalities >= 0).
HS_PROBLEMS: list[Problem] = [
    hs("hs002", [-2, 1], _rb, lbx=[-INF, 1.5]),
    hs("hs008", [2, 1], lambda x: -1 + 0 * x[0],
       eq=lambda x: [x[0] ** 2 + x[1] ** 2 - 25, x[0] * x[1] - 9]),
    hs("hs013", [-2, -2], lambda x: (x[0] - 2) ** 2 + x[1] ** 2,
       ge=lambda x: [(1 - x[0]) ** 3 - x[1]], lbx=[0, 0]),
    hs("hs015", [-2, 1], _rb, ge=lambda x: [x[0] * x[1] - 1, x[0] + x[1] ** 2],
       ubx=[0.5, INF]),
    hs("hs016", [-2, 1], _rb, ge=lambda x: [x[0] + x[1] ** 2, x[0] ** 2 + x[1]],
       lbx=[-0.5, -INF], ubx=[0.5, 1]),
    hs("hs017", [-2, 1], _rb, ge=lambda x: [x[1] ** 2 - x[0], x[0] ** 2 - x[1]],
       lbx=[-0.5, -INF], ubx=[0.5, 1]),
    hs("hs018", [2, 2], lambda x: 0.01 * x[0] ** 2 + x[1] ** 2,
       ge=lambda x: [x[0] * x[1] - 25, x[0] ** 2 + x[1] ** 2 - 25], lbx=[2, 0], ubx=[50, 50]),
    hs("hs019", [20.1, 5.84], lambda x: (x[0] - 10) ** 3 + (x[1] - 20) ** 3,
       ge=lambda x: [(x[0] - 5) ** 2 + (x[1] - 5) ** 2 - 100,
                     -((x[1] - 5) ** 2) - (x[0] - 6) ** 2 + 82.81],
       lbx=[13, 0], ubx=[100, 100]),
    hs("hs020", [-2, 1], _rb,
       ge=lambda x: [x[0] + x[1] ** 2, x[0] ** 2 + x[1], x[0] ** 2 + x[1] ** 2 - 1],
       lbx=[-0.5, -INF], ubx=[0.5, INF]),
    hs("hs022", [2, 2], lambda x: (x[0] - 2) ** 2 + (x[1] - 1) ** 2,
       ge=lambda x: [2 - x[0] - x[1], x[1] - x[0] ** 2]),
    hs("hs023", [3, 1], lambda x: x[0] ** 2 + x[1] ** 2,
       ge=lambda x: [x[0] + x[1] - 1, x[0] ** 2 + x[1] ** 2 - 1, 9 * x[0] ** 2 + x[1] ** 2 - 9,
                     x[0] ** 2 - x[1], x[1] ** 2 - x[0]],
       lbx=[-50, -50], ubx=[50, 50]),
    hs("hs024", [1, 0.5], lambda x: ((x[0] - 3) ** 2 - 9) * x[1] ** 3 / (27 * _SQ3),
       ge=lambda x: [x[0] / _SQ3 - x[1], x[0] + _SQ3 * x[1], 6 - x[0] - _SQ3 * x[1]],
       lbx=[0, 0]),
    hs("hs025", [100, 12.5, 3], _hs025, lbx=[0.1, 0, 0], ubx=[100, 25.6, 5]),
    hs("hs026", [-2.6, 2, 2], lambda x: (x[0] - x[1]) ** 2 + (x[1] - x[2]) ** 4,
       eq=lambda x: [(1 + x[1] ** 2) * x[0] + x[2] ** 4 - 3]),
    hs("hs027", [2, 2, 2], lambda x: 0.01 * (x[0] - 1) ** 2 + (x[1] - x[0] ** 2) ** 2,
       eq=lambda x: [x[0] + x[2] ** 2 + 1]),
    hs("hs029", [1, 1, 1], lambda x: -x[0] * x[1] * x[2],
       ge=lambda x: [48 - x[0] ** 2 - 2 * x[1] ** 2 - 4 * x[2] ** 2]),
    hs("hs030", [1, 1, 1], lambda x: x[0] ** 2 + x[1] ** 2 + x[2] ** 2,
       ge=lambda x: [x[0] ** 2 + x[1] ** 2 - 1], lbx=[1, -10, -10], ubx=[10, 10, 10]),
    hs("hs031", [1, 1, 1], lambda x: 9 * x[0] ** 2 + x[1] ** 2 + 9 * x[2] ** 2,
       ge=lambda x: [x[0] * x[1] - 1], lbx=[-10, 1, -10], ubx=[10, 10, 1]),
    hs("hs032", [0.1, 0.7, 0.2], lambda x: (x[0] + 3 * x[1] + x[2]) ** 2 + 4 * (x[0] - x[1]) ** 2,
       eq=lambda x: [1 - x[0] - x[1] - x[2]],
       ge=lambda x: [6 * x[1] + 4 * x[2] - x[0] ** 3 - 3], lbx=[0, 0, 0]),
    hs("hs033", [0, 0, 3], lambda x: (x[0] - 1) * (x[0] - 2) * (x[0] - 3) + x[2],
       ge=lambda x: [x[2] ** 2 - x[0] ** 2 - x[1] ** 2, x[0] ** 2 + x[1] ** 2 + x[2] ** 2 - 4],
       lbx=[0, 0, 0], ubx=[INF, INF, 5]),
    hs("hs034", [0, 1.05, 2.9], lambda x: -x[0],
       ge=lambda x: [x[1] - ca.exp(x[0]), x[2] - ca.exp(x[1])],
       lbx=[0, 0, 0], ubx=[100, 100, 10]),
    hs("hs036", [10, 10, 10], lambda x: -x[0] * x[1] * x[2],
       ge=lambda x: [72 - x[0] - 2 * x[1] - 2 * x[2]], lbx=[0, 0, 0], ubx=[20, 11, 42]),
    hs("hs037", [10, 10, 10], lambda x: -x[0] * x[1] * x[2],
       ge=lambda x: [72 - x[0] - 2 * x[1] - 2 * x[2], x[0] + 2 * x[1] + 2 * x[2]],
       lbx=[0, 0, 0], ubx=[42, 42, 42]),
    hs("hs038", [-3, -1, -3, -1],
       lambda x: 100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2 + 90 * (x[3] - x[2] ** 2) ** 2
       + (1 - x[2]) ** 2 + 10.1 * ((x[1] - 1) ** 2 + (x[3] - 1) ** 2)
       + 19.8 * (x[1] - 1) * (x[3] - 1),
       lbx=[-10] * 4, ubx=[10] * 4),
    hs("hs041", [2, 2, 2, 2], lambda x: 2 - x[0] * x[1] * x[2],
       eq=lambda x: [x[0] + 2 * x[1] + 2 * x[2] - x[3]], lbx=[0] * 4, ubx=[1, 1, 1, 2]),
    hs("hs042", [1, 1, 1, 1],
       lambda x: (x[0] - 1) ** 2 + (x[1] - 2) ** 2 + (x[2] - 3) ** 2 + (x[3] - 4) ** 2,
       eq=lambda x: [x[0] - 2, x[2] ** 2 + x[3] ** 2 - 2]),
    hs("hs044", [0, 0, 0, 0],
       lambda x: x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3],
       ge=lambda x: [8 - x[0] - 2 * x[1], 12 - 4 * x[0] - x[1], 12 - 3 * x[0] - 4 * x[1],
                     8 - 2 * x[2] - x[3], 8 - x[2] - 2 * x[3], 5 - x[2] - x[3]],
       lbx=[0] * 4),
    hs("hs045", [2] * 5, lambda x: 2 - _prod(x, 5) / 120, lbx=[0] * 5, ubx=[1, 2, 3, 4, 5]),
    hs("hs046", [_SQ2 / 2, 1.75, 0.5, 2, 2],
       lambda x: (x[0] - x[1]) ** 2 + (x[2] - 1) ** 2 + (x[3] - 1) ** 4 + (x[4] - 1) ** 6,
       eq=lambda x: [x[0] ** 2 * x[3] + ca.sin(x[3] - x[4]) - 1,
                     x[1] + x[2] ** 4 * x[3] ** 2 - 2]),
    hs("hs047", [2, _SQ2, -1, 2 - _SQ2, 0.5],
       lambda x: (x[0] - x[1]) ** 2 + (x[1] - x[2]) ** 3 + (x[2] - x[3]) ** 4
       + (x[3] - x[4]) ** 4,
       eq=lambda x: [x[0] + x[1] ** 2 + x[2] ** 3 - 3, x[1] - x[2] ** 2 + x[3] - 1,
                     x[0] * x[4] - 1]),
    hs("hs049", [10, 7, 2, -3, 0.8],
       lambda x: (x[0] - x[1]) ** 2 + (x[2] - 1) ** 2 + (x[3] - 1) ** 4 + (x[4] - 1) ** 6,
       eq=lambda x: [x[0] + x[1] + x[2] + 4 * x[3] - 7, x[2] + 5 * x[4] - 6]),
    hs("hs050", [35, -31, 11, 5, -5],
       lambda x: (x[0] - x[1]) ** 2 + (x[1] - x[2]) ** 2 + (x[2] - x[3]) ** 4
       + (x[3] - x[4]) ** 2,
       eq=lambda x: [x[0] + 2 * x[1] + 3 * x[2] - 6, x[1] + 2 * x[2] + 3 * x[3] - 6,
                     x[2] + 2 * x[3] + 3 * x[4] - 6]),
    hs("hs051", [2.5, 0.5, 2, -1, 0.5],
       lambda x: (x[0] - x[1]) ** 2 + (x[1] + x[2] - 2) ** 2 + (x[3] - 1) ** 2 + (x[4] - 1) ** 2,
       eq=lambda x: [x[0] + 3 * x[1] - 4, x[2] + x[3] - 2 * x[4], x[1] - x[4]]),
    hs("hs052", [2] * 5,
       lambda x: (4 * x[0] - x[1]) ** 2 + (x[1] + x[2] - 2) ** 2 + (x[3] - 1) ** 2
       + (x[4] - 1) ** 2,
       eq=lambda x: [x[0] + 3 * x[1], x[2] + x[3] - 2 * x[4], x[1] - x[4]]),
    hs("hs053", [2] * 5,
       lambda x: (x[0] - x[1]) ** 2 + (x[1] + x[2] - 2) ** 2 + (x[3] - 1) ** 2 + (x[4] - 1) ** 2,
       eq=lambda x: [x[0] + 3 * x[1], x[2] + x[3] - 2 * x[4], x[1] - x[4]],
       lbx=[-10] * 5, ubx=[10] * 5),
    hs("hs054", [6e3, 1.5, 4e6, 2, 3e-3, 5e7],
       lambda x: -ca.exp(-0.5 * (
           ((x[0] - 1e4) ** 2 / 6.4e7 + (x[0] - 1e4) * (x[1] - 1) / 2e4 + (x[1] - 1) ** 2) / 0.96
           + (x[2] - 2e6) ** 2 / 4.9e13 + (x[3] - 10) ** 2 / 2.5e3
           + (x[4] - 1e-3) ** 2 / 2.5e-3 + (x[5] - 1e8) ** 2 / 2.5e17)),
       eq=lambda x: [x[0] + 4e3 * x[1] - 1.76e4],
       lbx=[0, -10, 0, 0, -1, 0], ubx=[2e4, 10, 1e7, 20, 1, 2e8]),
    hs("hs055", [1, 2, 0, 0, 0, 2], lambda x: x[0] + 2 * x[1] + 4 * x[4] + ca.exp(x[0] * x[3]),
       eq=lambda x: [x[0] + 2 * x[1] + 5 * x[4] - 6, x[0] + x[1] + x[2] - 3,
                     x[3] + x[4] + x[5] - 2, x[0] + x[3] - 1, x[1] + x[4] - 2, x[2] + x[5] - 2],
       lbx=[0] * 6, ubx=[1, INF, INF, 1, INF, INF]),
    hs("hs056",
       [1, 1, 1] + [math.asin(math.sqrt(1 / 4.2))] * 3 + [math.asin(math.sqrt(5 / 7.2))],
       lambda x: -x[0] * x[1] * x[2],
       eq=lambda x: [x[0] - 4.2 * ca.sin(x[3]) ** 2, x[1] - 4.2 * ca.sin(x[4]) ** 2,
                     x[2] - 4.2 * ca.sin(x[5]) ** 2,
                     x[0] + 2 * x[1] + 2 * x[2] - 7.2 * ca.sin(x[6]) ** 2]),
    hs("hs057", [0.42, 5], _hs057, ge=lambda x: [0.49 * x[1] - x[0] * x[1] - 0.09],
       lbx=[0.4, -4]),
    hs("hs059", [90, 10], _hs059,
       ge=lambda x: [x[0] * x[1] - 700, x[1] - x[0] ** 2 / 125,
                     (x[1] - 50) ** 2 - 5 * (x[0] - 55)],
       lbx=[0, 0], ubx=[75, 65]),
    hs("hs060", [2, 2, 2], lambda x: (x[0] - 1) ** 2 + (x[0] - x[1]) ** 2 + (x[1] - x[2]) ** 4,
       eq=lambda x: [x[0] * (1 + x[1] ** 2) + x[2] ** 4 - 4 - 3 * _SQ2],
       lbx=[-10] * 3, ubx=[10] * 3),
    hs("hs061", [0, 0, 0],
       lambda x: 4 * x[0] ** 2 + 2 * x[1] ** 2 + 2 * x[2] ** 2 - 33 * x[0] + 16 * x[1]
       - 24 * x[2],
       eq=lambda x: [3 * x[0] - 2 * x[1] ** 2 - 7, 4 * x[0] - x[2] ** 2 - 11]),
    hs("hs062", [0.7, 0.2, 0.1], _hs062, eq=lambda x: [x[0] + x[1] + x[2] - 1],
       lbx=[0] * 3, ubx=[1] * 3),
    hs("hs063", [2, 2, 2],
       lambda x: 1000 - x[0] ** 2 - 2 * x[1] ** 2 - x[2] ** 2 - x[0] * x[1] - x[0] * x[2],
       eq=lambda x: [8 * x[0] + 14 * x[1] + 7 * x[2] - 56,
                     x[0] ** 2 + x[1] ** 2 + x[2] ** 2 - 25],
       lbx=[0] * 3),
    hs("hs064", [1, 1, 1],
       lambda x: 5 * x[0] + 50000 / x[0] + 20 * x[1] + 72000 / x[1] + 10 * x[2] + 144000 / x[2],
       ge=lambda x: [1 - 4 / x[0] - 32 / x[1] - 120 / x[2]], lbx=[1e-5] * 3),
    hs("hs065", [-5, 5, 0],
       lambda x: (x[0] - x[1]) ** 2 + (x[0] + x[1] - 10) ** 2 / 9 + (x[2] - 5) ** 2,
       ge=lambda x: [48 - x[0] ** 2 - x[1] ** 2 - x[2] ** 2],
       lbx=[-4.5, -4.5, -5], ubx=[4.5, 4.5, 5]),
    hs("hs066", [0, 1.05, 2.9], lambda x: 0.2 * x[2] - 0.8 * x[0],
       ge=lambda x: [x[1] - ca.exp(x[0]), x[2] - ca.exp(x[1])],
       lbx=[0, 0, 0], ubx=[100, 100, 10]),
    hs("hs070", [2, 4, 0.04, 2], _hs070, ge=lambda x: [x[2] + (1 - x[2]) * x[3]],
       lbx=[1e-5] * 4, ubx=[100, 100, 1, 100]),
    hs("hs072", [1] * 4, lambda x: 1 + x[0] + x[1] + x[2] + x[3],
       ge=lambda x: [0.0401 - 4 / x[0] - 2.25 / x[1] - 1 / x[2] - 0.25 / x[3],
                     0.010085 - 0.16 / x[0] - 0.36 / x[1] - 0.64 / x[2] - 0.64 / x[3]],
       lbx=[0.001] * 4, ubx=[4e5, 3e5, 2e5, 1e5]),
    hs("hs073", [1] * 4, lambda x: 24.55 * x[0] + 26.75 * x[1] + 39 * x[2] + 40.5 * x[3],
       eq=lambda x: [x[0] + x[1] + x[2] + x[3] - 1], ge=_hs073_ge, lbx=[0] * 4),
    hs("hs074", [0] * 4, **_hs074(0.55, 1294.8)),
    hs("hs075", [0] * 4, **_hs074(0.48, 1294.8)),
    hs("hs077", [2] * 5,
       lambda x: (x[0] - 1) ** 2 + (x[0] - x[1]) ** 2 + (x[2] - 1) ** 2 + (x[3] - 1) ** 4
       + (x[4] - 1) ** 6,
       eq=lambda x: [x[0] ** 2 * x[3] + ca.sin(x[3] - x[4]) - 2 * _SQ2,
                     x[1] + x[2] ** 4 * x[3] ** 2 - 8 - _SQ2]),
    hs("hs078", [-2, 1.5, 2, -1, -1], lambda x: _prod(x, 5), eq=_hs078_eq),
    hs("hs079", [2] * 5,
       lambda x: (x[0] - 1) ** 2 + (x[0] - x[1]) ** 2 + (x[1] - x[2]) ** 2 + (x[2] - x[3]) ** 4
       + (x[3] - x[4]) ** 4,
       eq=lambda x: [x[0] + x[1] ** 2 + x[2] ** 3 - 2 - 3 * _SQ2,
                     x[1] - x[2] ** 2 + x[3] + 2 - 2 * _SQ2, x[0] * x[4] - 2]),
    hs("hs080", [-2, 2, 2, -1, -1], lambda x: ca.exp(_prod(x, 5)), eq=_hs078_eq,
       lbx=[-2.3, -2.3, -3.2, -3.2, -3.2], ubx=[2.3, 2.3, 3.2, 3.2, 3.2]),
    hs("hs081", [-2, 2, 2, -1, -1],
       lambda x: ca.exp(_prod(x, 5)) - 0.5 * (x[0] ** 3 + x[1] ** 3 + 1) ** 2, eq=_hs078_eq,
       lbx=[-2.3, -2.3, -3.2, -3.2, -3.2], ubx=[2.3, 2.3, 3.2, 3.2, 3.2]),
    hs("hs083", [78, 33, 27, 27, 27],
       lambda x: 5.3578547 * x[2] ** 2 + 0.8356891 * x[0] * x[4] + 37.293239 * x[0]
       - 40792.141,
       ge=_hs083_ge, lbx=[78, 33, 27, 27, 27], ubx=[102, 45, 45, 45, 45]),
    hs("hs084", [2.52, 2, 37.5, 9.25, 6.8], _hs084, ge=_hs084_ge,
       lbx=[0, 1.2, 20, 9, 6.5], ubx=[1000, 2.4, 60, 9.3, 7]),
    hs("hs086", [0, 0, 0, 0, 1], _hs086, ge=_hs086_ge, lbx=[0] * 5),
    hs("hs093", [5.54, 4.4, 12.02, 11.82, 0.702, 0.852], _hs093, ge=_hs093_ge, lbx=[0] * 6),
    hs("hs095", [0] * 6, **_hs095([4.97, -1.88, -29.08, -78.02])),
    hs("hs096", [0] * 6, **_hs095([4.97, -1.88, -69.08, -118.02])),
    hs("hs097", [0] * 6, **_hs095([32.97, 25.12, -29.08, -78.02])),
    hs("hs098", [0] * 6, **_hs095([32.97, 25.12, -124.08, -173.02])),
    hs("hs099", [0.5] * 7, lambda x: -(_hs099_rpq(x)[0] ** 2),
       eq=lambda x: [_hs099_rpq(x)[1] - 1e5, _hs099_rpq(x)[2] - 1e3],
       lbx=[0] * 7, ubx=[1.58] * 7),
    hs("hs100", [1, 2, 0, 4, 0, 1, 1],
       lambda x: (x[0] - 10) ** 2 + 5 * (x[1] - 12) ** 2 + x[2] ** 4 + 3 * (x[3] - 11) ** 2
       + 10 * x[4] ** 6 + 7 * x[5] ** 2 + x[6] ** 4 - 4 * x[5] * x[6] - 10 * x[5] - 8 * x[6],
       ge=lambda x: [
           127 - 2 * x[0] ** 2 - 3 * x[1] ** 4 - x[2] - 4 * x[3] ** 2 - 5 * x[4],
           282 - 7 * x[0] - 3 * x[1] - 10 * x[2] ** 2 - x[3] + x[4],
           196 - 23 * x[0] - x[1] ** 2 - 6 * x[5] ** 2 + 8 * x[6],
           -4 * x[0] ** 2 - x[1] ** 2 + 3 * x[0] * x[1] - 2 * x[2] ** 2 - 5 * x[5] + 11 * x[6],
       ]),
    hs("hs101", [6] * 7, **_hs101(-0.25, 100, 3000)),
    hs("hs102", [6] * 7, **_hs101(0.125, 100, 3000)),
    hs("hs103", [6] * 7, **_hs101(0.5, 100, 3000)),
    hs("hs104", [6, 3, 0.4, 0.2, 6, 6, 1, 0.5], _hs104_f, ge=_hs104_ge,
       lbx=[0.1] * 8, ubx=[10] * 8),
    hs("hs105", [0.1, 0.2, 100, 125, 175, 11.2, 13.2, 15.8], _hs105,
       ge=lambda x: [1 - x[0] - x[1]],
       lbx=[0.001, 0.001, 100, 130, 170, 5, 5, 5], ubx=[0.499, 0.499, 180, 210, 240, 25, 25, 25]),
    hs("hs106", [5000, 5000, 5000, 200, 350, 150, 225, 425], lambda x: x[0] + x[1] + x[2],
       ge=lambda x: [
           1 - 0.0025 * (x[3] + x[5]),
           1 - 0.0025 * (x[4] + x[6] - x[3]),
           1 - 0.01 * (x[7] - x[4]),
           x[0] * x[5] - 833.33252 * x[3] - 100 * x[0] + 83333.333,
           x[1] * x[6] - 1250 * x[4] - x[1] * x[3] + 1250 * x[3],
           x[2] * x[7] - 1250000 - x[2] * x[4] + 2500 * x[4],
       ],
       lbx=[100, 1000, 1000, 10, 10, 10, 10, 10], ubx=[10000] * 3 + [1000] * 5),
    hs("hs107", [0.8, 0.8, 0.2, 0.2, 1.0454, 1.0454, 1.0454, 0, 0],
       lambda x: 3000 * x[0] + 1000 * x[0] ** 3 + 2000 * x[1] + 666.667 * x[1] ** 3,
       eq=_hs107_eq,
       lbx=[0, 0, -INF, -INF, 0.90909, 0.90909, 0.90909, -INF, -INF],
       ubx=[INF] * 4 + [1.0909] * 3 + [INF] * 2),
    hs("hs108", [1] * 9,
       lambda x: -0.5 * (x[0] * x[3] - x[1] * x[2] + x[2] * x[8] - x[4] * x[8] + x[4] * x[7]
                         - x[5] * x[6]),
       ge=_hs108_ge, lbx=[-INF] * 8 + [0]),
    hs("hs109", [0] * 9,
       lambda x: 3 * x[0] + 1e-6 * x[0] ** 3 + 2 * x[1] + 0.522074e-6 * x[1] ** 3,
       eq=_hs109_eq,
       ge=lambda x: [x[3] - x[2] + 0.55, x[2] - x[3] + 0.55, 2250000 - x[0] ** 2 - x[7] ** 2,
                     2250000 - x[1] ** 2 - x[8] ** 2],
       lbx=[0, 0, -0.55, -0.55, 196, 196, 196, -400, -400],
       ubx=[INF, INF, 0.55, 0.55, 252, 252, 252, 800, 800]),
    hs("hs110", [9] * 10,
       lambda x: sum(ca.log(x[i] - 2) ** 2 + ca.log(10 - x[i]) ** 2 for i in range(10))
       - _prod(x, 10) ** 0.2,
       lbx=[2.001] * 10, ubx=[9.999] * 10),
    hs("hs111", [-2.3] * 10, _hs111, eq=_hs111_eq, lbx=[-100] * 10, ubx=[100] * 10),
    hs("hs112", [0.1] * 10, _hs112,
       eq=lambda x: [x[0] + 2 * x[1] + 2 * x[2] + x[5] + x[9] - 2,
                     x[3] + 2 * x[4] + x[5] + x[6] - 1,
                     x[2] + x[6] + x[7] + 2 * x[8] + x[9] - 1],
       lbx=[1e-6] * 10),
    hs("hs113", [2, 3, 5, 5, 1, 2, 7, 3, 6, 10], _hs113, ge=_hs113_ge),
    hs("hs114", [1745, 12000, 110, 3048, 1974, 89.2, 92.8, 8, 3.6, 145],
       lambda x: 5.04 * x[0] + 0.035 * x[1] + 10 * x[2] + 3.36 * x[4] - 0.063 * x[3] * x[6],
       eq=_hs114_eq, ge=_hs114_ge,
       lbx=[1e-5] * 5 + [85, 90, 3, 1.2, 145],
       ubx=[2000, 16000, 120, 5000, 2000, 93, 95, 12, 4, 162]),
    hs("hs116", [0.5, 0.8, 0.9, 0.1, 0.14, 0.5, 489, 80, 650, 450, 150, 150, 150],
       lambda x: x[10] + x[11] + x[12], ge=_hs116_ge,
       lbx=[0.1, 0.1, 0.1, 0.0001, 0.1, 0.1, 0.1, 0.1, 500, 0.1, 1, 0.0001, 0.0001],
       ubx=[1, 1, 1, 0.1, 0.9, 0.9, 1000, 1000, 1000, 500, 150, 150, 150]),
    hs("hs117", [0.001] * 6 + [60] + [0.001] * 8, _hs117, ge=_hs117_ge, lbx=[0] * 15),
    hs("hs118", [20, 55, 15, 20, 60, 20, 20, 60, 20, 20, 60, 20, 20, 60, 20], _hs118,
       ge=_hs118_ge, lbx=[8, 43, 3] + [0] * 12, ubx=[21, 57, 16] + [90, 120, 60] * 4),
    hs("hs119", [10] * 16, _hs119, eq=_hs119_eq, lbx=[0] * 16, ubx=[5] * 16),
]
HS_PROBLEMS.append(
    hs("hs058", [-2, 1], _rb,
       ge=lambda x: [x[1] ** 2 - x[0], x[0] ** 2 - x[1], x[0] ** 2 + x[1] ** 2 - 1],
       lbx=[-2, -INF], ubx=[0.5, INF])
)


# Degenerate and infeasible problems beside the collection (argos-to's problems::degenerate).
DEGENERATE_PROBLEMS: list[Problem] = [
    Problem("mpcc_corner", [0.5, 1.0], lambda x: (x[0] - 1) ** 2 + (x[1] - 2) ** 2,
            lambda x: [x[0] * x[1]], [-INF], [0.0], lbx=[0.0, 0.0]),
    hs("mpcc_equality", [2.0, 0.5], lambda x: (x[0] - 1) ** 2 + (x[1] - 2) ** 2,
       eq=lambda x: [x[0] * x[1]]),
    hs("dependent_equalities", [3.0, 0.0, -1.0], lambda x: x[0] ** 2 + x[1] ** 2 + x[2] ** 2,
       eq=lambda x: [x[0] + x[1] + x[2] - 3, 2 * (x[0] + x[1] + x[2]) - 6, x[0] - x[1]]),
    hs("singular_hessian", [3.0, -1.0], lambda x: (x[0] - 1) ** 4 + (x[1] - 2) ** 4,
       eq=lambda x: [x[0] + x[1] - 3]),
    Problem("infeasible_linear", [0.0, 0.0], lambda x: x[0] ** 2 + x[1] ** 2,
            lambda x: [x[0] + x[1], x[0] + x[1]], [2.0, -INF], [INF, 1.0]),
    hs("infeasible_box", [0.5, 0.5], lambda x: x[0] - x[1], eq=lambda x: [x[0] + x[1] - 3],
       lbx=[0.0, 0.0], ubx=[1.0, 1.0]),
    hs("infeasible_nonconvex", [1.0, 1.0], lambda x: x[0] ** 2 + x[1] ** 2,
       eq=lambda x: [x[1] - x[0] ** 2, x[1] - x[0] + 1]),
]


# Rosenbrock, the collection in HS's order, the short set's degenerate problem, the others.
PROBLEMS = (
    PROBLEMS[:1]
    + sorted(PROBLEMS[1:-1] + HS_PROBLEMS, key=lambda p: p.name)
    + PROBLEMS[-1:]
    + DEGENERATE_PROBLEMS
)
INFEASIBLE = {"infeasible_linear", "infeasible_box", "infeasible_nonconvex"}
# The 22 problems of the short set (argos-to's TestProblem), under their collection names.
SHORT = ["Rosenbrock"] + [p.name for p in PROBLEMS if p.name.startswith("hs") and p.name in {
    "hs001", "hs003", "hs004", "hs005", "hs006", "hs007", "hs009", "hs010", "hs011", "hs012",
    "hs014", "hs021", "hs028", "hs035", "hs039", "hs040", "hs043", "hs048", "hs071", "hs076",
}] + ["Degenerate"]

# Where argos and IPOPT end differently today (argos's KNOWN_FAILURES of
# crates/argos-to/tests/hs_collection.rs, with IPOPT's side).
KNOWN_DISAGREEMENTS = {
    "hs013": "no KKT point at x*: both stop short of f* = 1, at different points",
    "hs016": "argos: the local minimum 23.1447 at (-0.5, 1/sqrt 2); IPOPT: f* = 0.25",
    "hs057": "argos: Diverging (x2 -> 1e21 along a flat direction); IPOPT: 0.0306476",
    "hs097": "argos: HS98's local minimum 4.0712; IPOPT: 3.1358",
}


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
    def infeasible(self) -> bool:
        return self.name in INFEASIBLE

    @property
    def agree(self) -> bool:
        if self.infeasible:
            return (
                self.ipopt_status == "Infeasible_Problem_Detected"
                and self.argos_status == "locally_infeasible"
                and self.check_error <= TOLERANCE
            )
        return (
            self.rel_diff <= TOLERANCE
            and self.ipopt_status == "Solve_Succeeded"
            and self.argos_status == "optimal"
            and self.check_error <= TOLERANCE
        )

    @property
    def ok(self) -> bool:
        """Agrees, or is a known disagreement that still disagrees."""
        return self.agree != (self.name in KNOWN_DISAGREEMENTS)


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

    @property
    def disagreements(self) -> list[Row]:
        return [r for r in self.rows if not r.agree]

    def report(self) -> str:
        head = (
            f"{'problem':<21} {'IPOPT status':<27} {'argos status':<18} {'IPOPT f':>16} "
            f"{'argos f':>16} {'|df| rel':>8} {'it IP':>5} {'it ar':>5} {'t IPOPT':>9} "
            f"{'t argos':>9} {'ratio':>6} {'wall IP':>9} {'wall ar':>9} {'ratio':>6}  "
            f"{'check':>7}  verdict"
        )
        lines = [
            f"argos {argos.__version__} vs IPOPT (CasADi {ca.CasadiMeta.version()}), tol 1e-8, "
            f"median of {self.repeats} solve(s); times in ms, ratio = argos / IPOPT; t = the "
            f"solver's own time (argos solve_time, IPOPT t_wall_total), wall = the Python call",
            head,
            "-" * len(head),
        ]
        for r in self.rows:
            if r.agree:
                verdict = "agree"
            elif r.name in KNOWN_DISAGREEMENTS:
                verdict = f"known: {KNOWN_DISAGREEMENTS[r.name]}"
            else:
                verdict = "DISAGREE"
            diff = "-" if r.infeasible else f"{r.rel_diff:.1e}"
            lines.append(
                f"{r.name:<21} {r.ipopt_status:<27} {r.argos_status:<18} {r.ipopt_f:>16.10g} "
                f"{r.argos_f:>16.10g} {diff:>8} {r.ipopt_iterations:>5d} {r.argos_iterations:>5d} "
                f"{r.ipopt_time * 1e3:>9.3f} {r.argos_time * 1e3:>9.3f} "
                f"{r.argos_time / r.ipopt_time:>6.3f} "
                f"{r.ipopt_wall * 1e3:>9.3f} {r.argos_wall * 1e3:>9.3f} "
                f"{r.argos_wall / r.ipopt_wall:>6.3f}  {r.check_error:>7.1e}  {verdict}"
            )
        feasible = [r for r in self.rows if not r.infeasible]
        ip_solved = sum(r.ipopt_status == "Solve_Succeeded" for r in feasible)
        ar_solved = sum(r.argos_status == "optimal" for r in feasible)
        both = [r for r in self.rows if r.agree]
        t_ratio = statistics.median(r.argos_time / r.ipopt_time for r in self.rows)
        w_ratio = statistics.median(r.argos_wall / r.ipopt_wall for r in self.rows)
        worst = max((r for r in feasible if r.agree), key=lambda r: r.rel_diff, default=None)
        lines.append("-" * len(head))
        lines.append(
            f"{len(self.rows)} problems, {len(both)} agree, {len(self.disagreements)} disagree "
            f"({len(self.failures)} not as listed in KNOWN_DISAGREEMENTS); of the "
            f"{len(feasible)} feasible ones IPOPT ends optimal on {ip_solved}, argos on "
            f"{ar_solved}"
        )
        med = statistics.median
        lines.append(
            f"median iterations: IPOPT {med(r.ipopt_iterations for r in self.rows)}, argos "
            f"{med(r.argos_iterations for r in self.rows)} (all); IPOPT "
            f"{med(r.ipopt_iterations for r in both)}, argos "
            f"{med(r.argos_iterations for r in both)} (where they agree); median time ratio "
            f"{t_ratio:.3f} (solver), {w_ratio:.3f} (wall)"
            + (f"; worst |df| rel {worst.rel_diff:.1e} ({worst.name})" if worst else "")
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
    if p.name in INFEASIBLE:
        return err
    lbx, ubx = _bounds(p.lbx, p.n, -INF), _bounds(p.ubx, p.n, INF)
    # Beyond the bounds relaxed as both solvers relax them (IPOPT's bound_relax_factor 1e-8:
    # each bound moves out by 1e-8 max(1, |bound|); HS109's x <= 252 ends 2.5e-6 past 252).
    def out(lo: float, v: float, hi: float) -> float:
        past = max(lo - v, v - hi)
        bound = lo if lo - v > v - hi else hi
        return past - 1.01e-8 * max(1.0, abs(bound)) if past > 0 else 0.0

    viol = [0.0] + [out(lo, v, hi) for lo, v, hi in zip(lbx, x, ubx)]
    viol += [out(lo, v, hi) for lo, v, hi in zip(p.lbg, g, p.ubg)]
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


def compare(
    repeats: int = 20, names: list[str] | None = None, problem_set: str = "all"
) -> Result:
    """Solves every problem of ``problem_set`` ("all": PROBLEMS; "short": the 22 of argos-to's
    TestProblem), or those in ``names``, ``repeats`` times with each solver."""
    known = {"Rosenbrock", "Degenerate"}
    known |= set(argos.nlp.test_problem_names(collection="all", include_infeasible=True))
    ours = {p.name for p in PROBLEMS}
    if ours != known:
        raise RuntimeError(
            f"the reference's problems differ from argos's: only here {sorted(ours - known)}, "
            f"only in argos {sorted(known - ours)}"
        )
    chosen = [p for p in PROBLEMS if problem_set == "all" or p.name in SHORT]
    chosen = [p for p in chosen if names is None or p.name in names]
    return Result([compare_problem(p, repeats) for p in chosen], repeats)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=20, help="solves per problem and solver")
    ap.add_argument("--set", default="all", choices=["all", "short"], help="problem set")
    ap.add_argument("problems", nargs="*", help="names (default: all of the set)")
    args = ap.parse_args(argv)
    res = compare(args.repeats, args.problems or None, args.set)
    print(res.report())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
