"""argos.nlp: argos's own NLP solver (argos-to's primal-dual interior point, IPOPT's algorithm)
for problems given by Python callbacks, in the style of cyipopt::

    minimise f(x)  subject to  cl <= g(x) <= cu,  lb <= x <= ub

The constraint Jacobian and the Hessian of the Lagrangian are sparse: each callback returns the
values of the entries whose (row, column) indices a structure ``(rows, cols)`` gives once.
Bounds at or beyond +-1e19 (``INF``), ``inf`` included, are absent; rows with ``cl == cu`` are
equalities; a variable with ``lb == ub`` is fixed. The Lagrangian is f + lambda^T g (IPOPT's
sign), so ``lambda`` is IPOPT's ``mult_g`` and ``z_lower``/``z_upper`` are ``mult_x_L`` and
``mult_x_U``.

:func:`two_link` solves the two-link swing-up of thesis 3.6 (argos-to's transcriptions:
trapezoidal, Hermite-Simpson, RK4 multiple shooting, and RK4 single shooting) entirely in Rust,
:func:`nmpc` runs its closed-loop NMPC (Setup 4 of 3.6.4) and :func:`solve_test_problem`
argos-to's built-in test problems.

Errors: an invalid problem description raises :class:`argos.InvalidInputError` (messages of the
solver's own checks are the Rust solver's), a callback that cannot be evaluated at the starting
point or that raises during the solve raises :class:`NlpError` (``argos.NlpError``). A solve
that ends without convergence is not an error: read ``status``.

>>> import numpy as np
>>> from argos import nlp
>>> res = nlp.solve(
...     lambda x: (x[0] - 1) ** 2 + (x[1] - 2) ** 2,
...     lambda x: np.array([2 * (x[0] - 1), 2 * (x[1] - 2)]),
...     [0.0, 0.0],
...     hessian=lambda x, lagrange, obj_factor: obj_factor * np.array([2.0, 2.0]),
...     hessian_structure=([0, 1], [0, 1]),
...     ub=[0.5, np.inf],
... )
>>> res["status"], res["x"]  # ('optimal', array([0.5, 2. ]))
>>> nlp.solve_test_problem("Hs071")["objective"]  # 17.0140173
>>> swing = nlp.two_link("hermite-simpson", final_time=4.0)  # thesis 3.6, in Rust
>>> swing["objective"], swing["x"][-1]  # J of (3-37); (pi, 0, 0, 0)
>>> nlp.two_link("single-shooting", setup=2, final_time=1.5)["objective"]  # 123.7337
>>> run = nlp.nmpc("rti")  # Setup 4 in closed loop
>>> run["goal_time"], run["solve_time_median"]  # 1.95 s, ~0.4 ms
"""

from __future__ import annotations

from typing import Callable, Optional, Sequence, Tuple, TypedDict, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _argos
from ._argos import (
    ArgosError,
    NlpError,
    _nlp_solve,
    _nlp_solve_test_problem,
    _nlp_test_problem_names,
    _nlp_two_link,
)

__all__ = [
    "INF",
    "NlpError",
    "NlpLog",
    "NlpResult",
    "NmpcResult",
    "TestProblemResult",
    "TwoLinkResult",
    "nmpc",
    "solve",
    "solve_test_problem",
    "test_problem_names",
    "two_link",
]

INF = 1e19
"""Bounds at or beyond +-INF are infinite (IPOPT's ``nlp_lower_bound_inf``)."""

_Array = NDArray[np.float64]
_Structure = Union[Tuple[ArrayLike, ArrayLike], ArrayLike]
_StructureArg = Optional[Union[_Structure, Callable[[], _Structure]]]


class NlpLog(TypedDict):
    """One entry per step of the solve (a restoration phase counts as an iteration but adds no
    entry), each of shape (steps,)."""

    objective: _Array
    primal_infeasibility: _Array
    dual_infeasibility: _Array
    mu: _Array
    alpha: _Array
    delta_w: _Array


NlpResult = TypedDict(
    "NlpResult",
    {
        "success": bool,
        "status": str,
        "status_message": Optional[str],
        "x": _Array,
        "objective": float,
        "lambda": _Array,
        "z_lower": _Array,
        "z_upper": _Array,
        "constraints": _Array,
        "max_violation": float,
        "iterations": int,
        "solve_time": float,
        "callback_time": float,
        "linear_solver_time": float,
        "log": NlpLog,
    },
)
NlpResult.__doc__ = """The result of :func:`solve` (see there)."""


class TestProblemResult(NlpResult):
    """The result of :func:`solve_test_problem`: :func:`solve`'s with the problem's ``name``,
    the optimal objective ``optimum`` a solver should reach from the problem's start (IPOPT's)
    and the ``published`` one (the literature's; they differ where the problem's documentation
    in argos-to says why), both None for the infeasible problems."""

    name: str
    optimum: Optional[float]
    published: Optional[float]


TwoLinkResult = TypedDict(
    "TwoLinkResult",
    {
        "success": bool,
        "status": str,
        "status_message": Optional[str],
        "objective": float,
        "lambda": _Array,
        "z_lower": _Array,
        "z_upper": _Array,
        "constraints": _Array,
        "max_violation": float,
        "iterations": int,
        "solve_time": float,
        "callback_time": float,
        "linear_solver_time": float,
        "log": NlpLog,
        "z": _Array,
        "method": str,
        "setup": int,
        "segments": int,
        "free_time": bool,
        "final_time": float,
        "t": _Array,
        "x": _Array,
        "u": _Array,
    },
)
TwoLinkResult.__doc__ = """The result of :func:`two_link` (see there)."""


class NmpcResult(TypedDict):
    """The result of :func:`nmpc` (see there)."""

    solver: str
    method: str
    horizon: int
    dt: float
    duration: float
    goal_tolerance: float
    steps: int
    goal_time: Optional[float]
    not_optimal: int
    t: _Array
    x: _Array
    u: _Array
    solve_times: _Array
    transcription_times: _Array
    feedback_times: _Array
    iterations: NDArray[np.int64]
    qp_iterations: NDArray[np.int64]
    solve_time_median: float
    solve_time_p99: float

def solve(
    objective: Callable[[_Array], float],
    gradient: Callable[[_Array], ArrayLike],
    x0: ArrayLike,
    *,
    constraints: Optional[Callable[[_Array], ArrayLike]] = None,
    jacobian: Optional[Callable[[_Array], ArrayLike]] = None,
    jacobian_structure: _StructureArg = None,
    hessian: Optional[Callable[[_Array, _Array, float], ArrayLike]] = None,
    hessian_structure: _StructureArg = None,
    lb: Optional[ArrayLike] = None,
    ub: Optional[ArrayLike] = None,
    cl: Optional[ArrayLike] = None,
    cu: Optional[ArrayLike] = None,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> NlpResult:
    """Solves min f(x) s.t. cl <= g(x) <= cu, lb <= x <= ub from ``x0`` with argos's interior
    point, calling back into Python for every function and derivative (cyipopt's conventions).

    Callbacks (each receives a fresh float64 array ``x`` of shape (n,)):

    - ``objective(x) -> float``: f(x);
    - ``gradient(x) -> array (n,)``: the gradient of f;
    - ``constraints(x) -> array (m,)``: g(x), with m = ``len(cl)`` (or ``len(cu)``);
    - ``jacobian(x) -> array (nnz,)``: the entries dg_rows[k]/dx_cols[k] of the Jacobian, in
      the order of ``jacobian_structure = (rows, cols)`` (default: dense, row by row; a dense
      (m, n) array may then be returned);
    - ``hessian(x, lagrange, obj_factor) -> array (nnz_h,)``: the entries of the lower triangle
      (rows[k] >= cols[k]) of obj_factor * Hess f(x) + sum_i lagrange[i] * Hess g_i(x) in the
      order of ``hessian_structure = (rows, cols)`` (default: the dense lower triangle row by
      row, the order of ``numpy.tril_indices(n)``). Duplicate entries are summed. Optional:
      without it the solver approximates the Hessian by limited-memory BFGS (IPOPT's
      ``hessian_approximation="limited-memory"``, memory 6), usually with more iterations.

    A structure is ``(rows, cols)`` (two integer sequences of one length, e.g. the result of
    ``numpy.nonzero``) or a callable returning it (cyipopt's ``jacobianstructure``).

    Bounds: ``lb``, ``ub`` (n,) default to -inf and +inf; ``cl``, ``cu`` (m,), of which at least
    one is needed with ``constraints``, default to -inf and +inf. Values at or beyond +-1e19
    (``inf`` included) are infinite.

    ``tol`` is the tolerance on IPOPT's scaled optimality error (IPOPT's ``tol``), ``max_iter``
    the iteration limit; ``verbose`` prints one line per iteration to stderr. ``barrier`` is
    IPOPT's ``mu_strategy``: "monotone" (Fiacco-McCormick, the default, IPOPT's too) or
    "adaptive" (a new barrier parameter every iteration from Mehrotra's probing heuristic,
    globalised by the decrease of the KKT error, falling back to a monotone phase where it
    stalls; one more linear solve per iteration, often fewer iterations on hard problems).
    ``watchdog`` is IPOPT's ``watchdog_shortened_iter_trigger``: after that many successive
    iterations with a shortened step the next up to 3 steps are taken in full, and if none of
    them is acceptable to the iterate where that began, the solver returns there and
    backtracks (IPOPT's watchdog; 0 turns it off). ``refinement_tol`` stops the iterative
    refinement of each linear solve once the residual is below that fraction of the
    right-hand side (None: 1e-14, which in practice means at least one refinement step, as
    IPOPT's; 1e-10 skips the refinement where the first solve is that accurate, fewer solves
    but a slightly different path). ``bound_mult_init`` sets the bound multipliers of the
    start: "constant" (all 1, IPOPT's default) or "mu-based" (mu_init / gap, so that every
    complementarity starts at mu_init; IPOPT's ``bound_mult_init_method``).

    Returns a dict: ``x`` (n,), ``objective``, ``constraints`` g(x) (m,), ``lambda`` (m,) the
    constraint multipliers (cyipopt's ``mult_g``; the Lagrangian is f + lambda^T g),
    ``z_lower``, ``z_upper`` (n,) the bound multipliers >= 0 (``mult_x_L``, ``mult_x_U``),
    ``status`` ("optimal", "max_iterations", "locally_infeasible", "restoration_failed",
    "diverging", "step_computation_failed", "invalid_number", "callback_failed"),
    ``status_message`` (what was invalid, for the last two; else None), ``success`` (status is
    "optimal"), ``iterations``, ``max_violation`` (the largest violation of a constraint or
    bound), ``solve_time``, ``callback_time`` (of which in the callbacks, Python included) and
    ``linear_solver_time`` [s], and ``log``: per step ``objective``, ``primal_infeasibility``,
    ``dual_infeasibility``, ``mu``, ``alpha``, ``delta_w`` arrays.

    Raises InvalidInputError for an invalid description: lengths of ``lb``, ``ub``, ``cl``,
    ``cu`` that do not match, bounds with lower > upper or NaN, a structure whose ``rows`` and
    ``cols`` differ in length, with a negative or out-of-range index or (Hessian) an entry above
    the diagonal, a non-finite ``x0``, a ``hessian_structure`` without ``hessian``, ``constraints`` without
    ``jacobian`` or bounds, a non-positive ``tol`` or a ``barrier`` other than "monotone" and
    "adaptive" or a ``bound_mult_init`` other than "constant" and "mu-based"; TypeError for a
    callback that is not
    callable. Raises NlpError if the solve cannot start (a callback returns NaN or infinity at
    the starting point) or a callback fails: it raises (the NlpError names the callback, carries
    the exception's message and is chained from it) or returns a value of the wrong type or
    length. KeyboardInterrupt and other non-``Exception`` errors are re-raised as they are. An
    error during the iterations (not at the start) carries the result dict, at the last
    iterate, as its ``result`` attribute.

    NaN or infinity returned at a trial point is not an error: the step is cut (return NaN where
    the functions are undefined). At an accepted iterate it ends the solve with status
    "invalid_number".
    """
    return cast(
        NlpResult,
        _nlp_solve(
            objective,
            gradient,
            x0,
            constraints=constraints,
            jacobian=jacobian,
            jacobian_structure=jacobian_structure,
            hessian=hessian,
            hessian_structure=hessian_structure,
            lb=lb,
            ub=ub,
            cl=cl,
            cu=cu,
            tol=tol,
            max_iter=max_iter,
            verbose=verbose,
            barrier=barrier,
            watchdog=watchdog,
            refinement_tol=refinement_tol,
            bound_mult_init=bound_mult_init,
        ),
    )


def test_problem_names(
    *, include_infeasible: bool = False, collection: str = "short"
) -> list[str]:
    """The names of argos-to's built-in test problems (``argos::to::problems``), by
    ``collection``:

    - "short" (the default): ``TestProblem``'s set, Rosenbrock, 20 Hock-Schittkowski problems
      ("Hs001" ... "Hs076", HS071 is "Hs071") and "Degenerate" (two linearly dependent active
      constraints); with ``include_infeasible`` also "Infeasible" (no feasible point);
    - "hs": the Hock-Schittkowski collection, every smooth problem of HS1-HS119 ("hs001" ...
      "hs119", 106 problems);
    - "degenerate": the degenerate problems beside it ("mpcc_corner", "mpcc_equality",
      "dependent_equalities", "singular_hessian"); with ``include_infeasible`` also
      "infeasible_linear", "infeasible_box", "infeasible_nonconvex";
    - "all": "hs" then "degenerate".

    Raises InvalidInputError for another ``collection``."""
    return list(
        _nlp_test_problem_names(include_infeasible=include_infeasible, collection=collection)
    )


# Not a test for pytest to collect when a test module imports it.
test_problem_names.__test__ = False  # type: ignore[attr-defined]


def solve_test_problem(
    name: str,
    *,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> TestProblemResult:
    """Solves the built-in test problem ``name`` (one of :func:`test_problem_names` of any
    collection, case ignored; "Hs071" and "hs071" are the same problem) with exact derivatives
    by automatic differentiation, entirely in Rust (the GIL is released), with the options of
    :func:`solve`. Returns :func:`solve`'s dict with ``name`` (as listed), the optimal objective
    ``optimum`` to reach and the ``published`` one (None for the infeasible problems). Raises
    InvalidInputError for an unknown name, a non-positive ``tol``, an unknown ``barrier`` or
    ``bound_mult_init``."""
    return cast(
        TestProblemResult,
        _nlp_solve_test_problem(
            name,
            tol=tol,
            max_iter=max_iter,
            verbose=verbose,
            barrier=barrier,
            watchdog=watchdog,
            refinement_tol=refinement_tol,
            bound_mult_init=bound_mult_init,
        ),
    )


def two_link(
    method: str = "trapezoidal",
    *,
    setup: int = 1,
    free_time: bool = True,
    segments: int = 40,
    final_time: Optional[float] = None,
    initial_guess: Optional[ArrayLike] = None,
    tol: float = 1e-8,
    max_iter: int = 3000,
    verbose: bool = False,
    barrier: str = "monotone",
    watchdog: int = 10,
    refinement_tol: float | None = None,
    bound_mult_init: str = "constant",
) -> TwoLinkResult:
    """The two-link swing-up of thesis 3.6 (``argos::to::two_link::SwingUp``): from hanging,
    x = (q1, q2, q1dot, q2dot) = 0, to upright, (pi, 0, 0, 0), transcribed and solved entirely in
    Rust (the GIL is released) with the options of :func:`solve`.

    The manipulator is (3-23)-(3-35) with two uniform rods of 1 kg and 0.5 m, |u| <= 20 N m,
    |q1| <= 1.5 pi, |q2| <= pi. ``method`` is the transcription on ``segments`` uniform
    segments: "trapezoidal" collocation (3-6)-(3-12), "hermite-simpson" collocation in separated
    form (3-13)-(3-15) (the midpoint states and controls are variables), "multiple-shooting"
    (3-4)-(3-5) with one RK4 step per segment and the controls constant over it, or
    "single-shooting" (3-1)-(3-3): the same RK4 steps with the states eliminated, so the
    variables are the controls alone (``argos::to::single_shooting``). Single shooting of this
    unstable system works only on short horizons (the sensitivity of the final state to the
    controls grows like e^(lambda t), about 1e10 at T = 4.6 s): pass e.g. ``final_time=1.0``
    for setup 1 or ``final_time=1.5`` for setup 2; on the setups' own horizons (up to 6 s) it
    ends without convergence (read ``status``), as IPOPT does. ``setup`` is
    Table 3-1's: 1 minimises (3-37), the integral of u^2 by the method's quadrature
    (trapezoid, Simpson, or the rectangle rule for shooting), with the final time free in
    [1, 6] s (guess 4 s; Table 3-2); 2 minimises (3-49), the sum over the nodes k = 1..N of
    (x_k - x_F)^T Q (x_k - x_F) + u_k^T R u_k with the weights (3-50), with the final time free
    in [1, 6] s or, if not ``free_time``, fixed at 6 s (Table 3-3). A ``final_time`` [s] fixes
    the final time at that value instead, for either setup (setup 1 without it must have
    ``free_time``).

    The decision vector ``z`` is point-major, [x_0, u_0, (x_1/2, u_1/2,) x_1, u_1, ..., x_N, u_N,
    (T)]: 6 values per point, N + 1 points (2N + 1 for Hermite-Simpson, with the midpoints
    between the nodes), T last with a free final time. The solve starts from ``initial_guess``,
    such a vector (e.g. another solver's solution; only the primal point, the multipliers start
    as in a cold start), or by default from the linear interpolation of the states from the
    initial to the final state over the points (3-43)-(3-46), controls 0 (and T = 4 s). For
    single shooting ``z`` is [u_0, ..., u_{N-1}, (T)] (2N (+ 1) values; the default start is
    u = 0, as in thesis 3.6.3; a given one is clamped into the bounds), the constraints are the
    final state x_N = x_F (4 rows) and the bounds of q1, q2 at the nodes 1 .. N-1 as
    inequality rows, the objective is multiple shooting's with the states eliminated (for
    setup 2 the last node's control is 0), and ``x`` is the simulated state trajectory.

    Returns :func:`solve`'s dict in which ``x`` is the state trajectory and the decision vector
    is ``z``, with ``method``, ``setup``, ``segments``, ``free_time``, ``final_time`` T [s] and
    the node trajectories ``t`` (N + 1,) [s], ``x`` (N + 1, 4) and ``u`` (N + 1, 2) [N m]; the
    constraints are the transcription's defects (all equalities, ``max_violation`` includes
    them; for single shooting the final-state and bound rows). Raises InvalidInputError for an
    unknown ``method``, a ``setup`` other than 1 or 2,
    ``segments`` < 1, a non-positive or non-finite ``final_time``, setup 1 without a free or
    given final time, an ``initial_guess`` of the wrong length or not finite, a non-positive
    ``tol``, an unknown ``barrier`` or ``bound_mult_init``; TypeError for arguments of the wrong type."""
    return cast(
        TwoLinkResult,
        _nlp_two_link(
            method,
            setup=setup,
            free_time=free_time,
            segments=segments,
            final_time=final_time,
            initial_guess=initial_guess,
            tol=tol,
            max_iter=max_iter,
            verbose=verbose,
            barrier=barrier,
            watchdog=watchdog,
            refinement_tol=refinement_tol,
            bound_mult_init=bound_mult_init,
        ),
    )


def nmpc(
    solver: str = "rti",
    *,
    duration: float = 6.0,
    horizon: int = 20,
    dt: float = 0.05,
    x0: Optional[ArrayLike] = None,
    goal_tolerance: float = 0.05,
    rti_converge_first: bool = True,
) -> NmpcResult:
    """The closed-loop NMPC of the two-link swing-up, Setup 4 of thesis 3.6.4
    (``argos::to::nmpc::run_with``), run entirely in Rust (the GIL is released).

    At every sampling instant the problem over the next ``horizon`` intervals of ``dt`` [s] is
    transcribed by RK4 multiple shooting from the measured state, with objective (3-53) and the
    weights (3-55), Q = diag(0.6, 0.06, 0.001, 0.01), R = diag(0.06, 0.006), about the goal
    (pi, 0, 0, 0), |u| <= 20 N m, no terminal constraint; the first control is applied to the
    plant (one RK4 step of the same model) and the shifted solution warm-starts the next step.
    The run starts from ``x0`` (default hanging at rest, 0) and lasts ``duration`` [s].

    ``solver``: "ipm" (argos's interior point to convergence every step), "sqp" (SQP to
    convergence) or "rti" (the real-time iteration: one QP per step, linearised at the shifted
    previous solution; with ``rti_converge_first`` the first step is solved to convergence, as
    the scheme assumes a good initial guess).

    Returns a dict: ``t`` (steps + 1,) [s], ``x`` (steps + 1, 4) the plant's states,
    ``u`` (steps, 2) [N m] the controls applied over each interval, per step
    ``solve_times`` [s] (the whole controller step: updating the problem, shifting, solving;
    not the plant), ``transcription_times`` (of which updating and shifting),
    ``feedback_times`` (for RTI the QP solve after the measurement; the whole step otherwise),
    ``iterations`` and ``qp_iterations`` (integer arrays), ``solve_time_median`` and
    ``solve_time_p99`` [s], ``steps``, ``goal_time`` (the first time every state is within
    ``goal_tolerance`` of the goal, None if never), ``not_optimal`` (steps whose solve did not
    converge or whose QP failed; their control is applied anyway), and the arguments
    ``solver``, ``method``, ``horizon``, ``dt``, ``duration``, ``goal_tolerance``.

    Raises InvalidInputError for an unknown ``solver``, ``horizon`` < 1, a non-positive or
    non-finite ``dt`` or ``goal_tolerance``, a negative or non-finite ``duration``, or an
    ``x0`` that does not have 4 finite values; NlpError if a step's problem is refused by the
    solver."""
    native = getattr(_argos, "_nlp_nmpc", None)
    if native is None:  # a native module built before _nlp_nmpc was registered in lib.rs
        raise ArgosError(
            "this build of argos's native module has no _nlp_nmpc: rebuild it (maturin develop)"
        )
    return cast(
        NmpcResult,
        native(
            solver,
            duration=duration,
            horizon=horizon,
            dt=dt,
            x0=x0,
            goal_tolerance=goal_tolerance,
            rti_converge_first=rti_converge_first,
        ),
    )
