"""Inverse kinematics as a CasADi NLP solved by IPOPT, built from the semantic kinematics.

The NLP is ``min_q Σ_k w_k² |r_k(FK_k(q))|² (+ rest_weight |q - rest|²)`` subject to
``lower <= q <= upper`` (a locked joint has both bounds at its value), with the targets'
parameters a parameter of the NLP. ``r_k`` is the residual of each target's kind from
`solvers._targets` — the same formula the JAX solver uses — evaluated on CasADi ``SX``
link poses built by the model's semantic kinematics, so the semantics are checked while the
graph is built and cost nothing per solve. The graph is built once per model, targets' kinds
and links, and solver options.

On a tree with spherical or floating joints the unknowns are the ``nq`` numbers of ``q``
(quaternions ``qw, qx, qy, qz`` among them) and the NLP has one equality constraint ``qw² +
qx² + qy² + qz² = 1`` per quaternion (its components also within ``[-1, 1]``); the result's
quaternions are scaled to unit norm before the FK check. A planar joint's ``x, y, θ`` are
plain numbers with their limits.
"""

import dataclasses
import functools
import math
from typing import Any, cast

import jax
import numpy as np

import geosem_jax as gs
from solvers import _targets
from solvers._configuration import space_of
from solvers._ik_jax import padded_size, unpad
from solvers._options import IKOptions, resolve
from solvers._problem import (
    DEFAULT_KEY,
    IKSolution,
    JointLimits,
    Problem,
    build_solution,
    check_start,
    check_target_values,
    empty_solution,
    locked_values,
    make_problem,
    rest_values,
)
from solvers._targets import TargetSpec

DEFAULT_MAX_ITERATIONS = 200
"""IPOPT iterations per start when ``IKOptions.max_iterations`` is ``None``."""


@dataclasses.dataclass(frozen=True)
class _NLPKey:
    specs: tuple[TargetSpec, ...]
    has_rest: bool
    solver: str
    max_iterations: int
    tolerance: float
    extra: tuple[tuple[str, Any], ...]


def solve_ik_casadi(
    model: Any,
    targets: Any,
    q0: Any = None,
    *,
    options: IKOptions | dict[str, Any] | None = None,
    **overrides: Any,
) -> IKSolution:
    """Joint values that bring the model's links to ``targets``, solved by a CasADi NLP solver.

    Takes the same ``model``, ``targets``, ``q0`` and [`solvers.IKOptions`][] as
    [`solvers.solve_ik`][] (a ``dict`` for ``options`` is the earlier form: ``nlpsol``
    options). Here ``max_iterations`` caps IPOPT's iterations per start (default 200),
    ``solver``/``solver_tolerance``/``nlpsol_options`` configure ``casadi.nlpsol``. Starts:
    ``q0``, then — while the FK check of the best solution so far fails — ``num_seeds - 1 +
    sum(restart_seeds)`` random joint vectors within the limits, one after the other. With
    ``rest``, each solve is followed by one from its result without the rest term, so the
    targets are met exactly.

    On a tree whose configuration is not Rⁿ (spherical, floating, planar joints) IPOPT
    optimises over the ``nq`` numbers of ``q`` with one equality constraint ``|quaternion|² =
    1`` per spherical or floating joint; random starts draw uniform quaternions and keep a
    floating joint's position from ``q0``; the ``rest`` term is ``|q - rest|²`` on those
    numbers. The returned quaternions have unit norm.

    ``converged`` is decided by the same forward-kinematics check as [`solve_ik`][] (one
    path builds both results). A solve that fails (an exception or non-finite numbers from the
    solver) keeps the start it was given and counts ``iterations = -1``: every field is finite
    and defined. Non-finite targets or ``q0`` raise ``ValueError``; called inside ``jax.jit``
    (traced targets) it raises ``TypeError`` saying what to do. Targets are solved one after
    the other on the host with the same compiled NLP.
    """
    if isinstance(options, dict):  # the earlier signature: options= were nlpsol options
        overrides = {**overrides, "nlpsol_options": options}
        options = None
    options = resolve(options, overrides)
    from solvers._collision import split_collision

    if split_collision(targets)[1] is not None:
        raise ValueError(
            "solve_ik_casadi does not take CollisionAvoidance yet: the distance kernels are "
            "JAX-only (no CasADi expressions); use solvers.solve_ik"
        )
    problem = make_problem(model, targets)
    _refuse_tracers(problem, q0)
    check_target_values(problem)
    q0 = check_start(model, q0, problem.batch)
    mask, locked = locked_values(model, options)
    rest = rest_values(model, options)
    tolerances = options.tolerances(problem.dtype)
    if 0 in problem.batch:  # nothing to solve: empty fields, as FK of an empty batch
        return empty_solution(problem, tolerances)
    nlp_key = _NLPKey(
        problem.specs,
        rest is not None,
        options.solver,
        options.max_iterations or DEFAULT_MAX_ITERATIONS,
        options.solver_tolerance,
        tuple(sorted(options.nlpsol_options.items())),
    )
    limits = JointLimits.of(model)
    lower = np.where(mask, locked, limits.lower)
    upper = np.where(mask, locked, limits.upper)
    solve = _build_solve(model, nlp_key)
    n = math.prod(problem.batch)
    space = space_of(model)
    dof = space.nq
    starts = np.broadcast_to(np.asarray(q0, np.float64), (*problem.batch, dof)).reshape(n, dof)
    parameters = np.asarray(problem.parameters, np.float64).reshape(n, -1)
    extra = [] if rest is None else [rest, np.array([options.rest_weight])]
    random_count = options.num_seeds - 1 + sum(options.restart_seeds)
    drawn: list[np.ndarray] = []

    def random_start(i: int, attempt: int) -> np.ndarray:
        if not drawn:  # drawn for the whole batch when a first start fails
            key = DEFAULT_KEY if options.key is None else options.key
            drawn.append(np.asarray(limits.sample(key, (n, random_count), np.float32), np.float64))
        return drawn[0][i, attempt - 1]

    scale = np.array(tolerances, np.float64)
    n_errors = 2 * len(problem.specs)
    q = np.empty((n, dof))
    iterations = np.full(n, -1, np.int32)
    for i in range(n):
        best = np.inf
        for attempt in range(random_count + 1):
            start = starts[i] if attempt == 0 else random_start(i, attempt)
            # A floating joint's position (no limits to draw from) starts where q0 has it.
            start = np.where(space.free_positions, starts[i], start)
            if not space.vector:
                start = space.normalized(start)
            start = np.clip(np.where(mask, locked, start), lower, upper)
            p = np.concatenate([parameters[i], *extra])
            result, count = _run(solve, start, p, lower, upper, n_errors)
            if rest is not None and count >= 0:  # the rest-free refinement
                p_exact = np.concatenate([parameters[i], rest, [0.0]])
                result, more = _run(solve, result[:dof], p_exact, lower, upper, n_errors)
                count = count + more if more >= 0 else -1
            # Worst error relative to its tolerance: <= 1 means converged.
            score = float(np.max(result[dof:].reshape(-1, 2) / scale))
            if score < best or attempt == 0:
                best, q[i], iterations[i] = score, result[:dof], count
            if best <= 1.0:
                break
    return _verified(problem, q, iterations, tolerances)


def _run(
    solve: Any,
    start: np.ndarray,
    p: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_errors: int,
) -> tuple[np.ndarray, int]:
    """One solve: ``([q, errors...], iterations)``, or the start and ``-1`` if it failed."""
    try:
        result = np.asarray(solve(start, p, lower, upper).full()).ravel()
        count = int(solve.stats().get("iter_count", -1))
    except RuntimeError:
        result, count = np.full(1, np.nan), -1
    if not np.all(np.isfinite(result)):  # keep the start: finite, within the limits
        result = np.concatenate([start, np.full(n_errors, np.inf)])
        count = -1
    return result, count


def _refuse_tracers(problem: Problem, q0: Any) -> None:
    if isinstance(problem.parameters, jax.core.Tracer) or isinstance(q0, jax.core.Tracer):
        raise TypeError(
            "solve_ik_casadi runs IPOPT on the host and cannot be traced by jax.jit, vmap or "
            "grad: call it outside the jitted function (on concrete targets), or use "
            "solvers.solve_ik, which is jittable and takes the same targets and options"
        )


def _verified(
    problem: Problem, q: np.ndarray, iterations: np.ndarray, tolerances: Any
) -> IKSolution:
    """[`build_solution`][] of host results, jitted on the padded batch bucket (as the JAX
    solver's kernel: a new batch size within a bucket compiles nothing)."""
    n = max(1, math.prod(problem.batch))
    size = padded_size(n)
    single = problem.batch == ()
    parameters = np.asarray(problem.parameters).reshape(n, len(problem.specs), 7)
    q = np.asarray(q, problem.dtype).reshape(n, -1)
    if size > n:
        pad = size - n
        parameters = np.concatenate([parameters, np.repeat(parameters[-1:], pad, 0)])
        q = np.concatenate([q, np.repeat(q[-1:], pad, 0)])
        iterations = np.concatenate([iterations, np.repeat(iterations[-1:], pad, 0)])
    verify = _verifier(problem.model, problem.specs, single)
    solution = verify(parameters, q, iterations, np.asarray(tolerances, problem.dtype))
    if single or problem.batch == (size,):
        return solution
    return unpad(solution, n, problem.batch)


@functools.lru_cache(maxsize=32)
def _verifier(model: Any, specs: tuple[TargetSpec, ...], single: bool) -> Any:
    @jax.jit
    def verify(parameters: Any, q: Any, iterations: Any, tolerances: Any) -> IKSolution:
        if single:
            parameters, q, iterations = parameters[0], q[0], iterations[0]
        batch = () if single else (q.shape[0],)
        problem = Problem(model, specs, parameters, batch, parameters.dtype)
        return build_solution(problem, q, iterations, (tolerances[0], tolerances[1]))

    return verify


def default_specs(model: Any) -> tuple[TargetSpec, ...]:
    """A full-pose target on the model's default link (a chain's tip)."""
    return (TargetSpec("pose", _targets.default_link(model), None, 1.0),)


def ik_nlp_expressions(
    model: Any, specs: tuple[TargetSpec, ...] | None = None, has_rest: bool = False
) -> tuple[Any, Any, Any]:
    """``(q, p, cost)``: SX symbols for the joints and the parameters, and the cost.

    ``p`` is the targets' ``wxyz_xyz`` parameters, 7 per target (default: one full pose on the
    tip), then with ``has_rest`` the rest joints and the rest weight. Built with the semantic
    operations, so a semantic mistake here raises ``SemanticError`` while the graph is built.
    """
    import casadi

    specs = default_specs(model) if specs is None else specs
    dof = space_of(model).nq
    q = casadi.SX.sym("q", dof)
    p = casadi.SX.sym("p", 7 * len(specs) + (dof + 1 if has_rest else 0))
    cost: Any = 0
    for k, spec in enumerate(specs):
        # The target's quaternion was validated (unit) when its relation was built: no
        # renormalising inside the cost, which IPOPT evaluates at every iteration.
        target = gs.SE3.from_parameters(cast(Any, p[7 * k : 7 * k + 7]))
        achieved = model.pose(q, spec.link).coordinates
        r = _targets.residual(spec, achieved, target)
        cost = cost + spec.weight**2 * casadi.dot(r, r)
    if has_rest:
        rest, weight = p[7 * len(specs) : 7 * len(specs) + dof], p[-1]
        cost = cost + weight * casadi.dot(q - rest, q - rest)
    return q, p, cost


def nlpsol_options(solver: str, max_iterations: int, tolerance: float) -> dict[str, Any]:
    """The ``nlpsol`` options [`solve_ik_casadi`][] uses (quiet, no timing records)."""
    options: dict[str, Any] = {"print_time": False, "record_time": False}
    if solver == "ipopt":
        options.update(
            {
                "ipopt.print_level": 0,
                "ipopt.sb": "yes",
                "ipopt.max_iter": max_iterations,
                "ipopt.tol": tolerance,
                "ipopt.honor_original_bounds": "yes",
            }
        )
    return options


@functools.lru_cache(maxsize=32)
def _build_solve(model: Any, key: _NLPKey) -> Any:
    """One CasADi Function ``(q0, p, lower, upper) -> [q, (position, rotation) error per
    target]`` (a column).

    It runs the NLP solver from ``q0``, clips the solution to the bounds (IPOPT may end a hair
    outside a bound it relaxed; the limits are hard) and evaluates each target's error measure
    (`solvers._targets.errors`, the formula of the final check) in the same call. Its
    ``stats()`` are the solver's.
    """
    import casadi

    q, p, cost = ik_nlp_expressions(model, key.specs, key.has_rest)
    errors: list[Any] = []
    for k, spec in enumerate(key.specs):
        target = gs.SE3.from_parameters(cast(Any, p[7 * k : 7 * k + 7]))
        achieved = model.pose(cast(Any, q), spec.link).coordinates
        errors.extend(_targets.errors(spec, achieved, target))
    verify = casadi.Function("ik_verify", [q, p], [casadi.vertcat(*errors)])
    options = nlpsol_options(key.solver, key.max_iterations, key.tolerance)
    options.update(dict(key.extra))
    space = space_of(model)
    problem = {"x": q, "p": p, "f": cost}
    if space.quaternions:  # unit quaternions: one equality constraint each
        norms = [casadi.sumsqr(q[i : i + 4]) - 1.0 for i in space.quaternions]
        problem["g"] = casadi.vertcat(*norms)
    nlp = casadi.nlpsol("ik", key.solver, problem, options)
    dof = space.nq
    start, parameters = casadi.MX.sym("q0", dof), casadi.MX.sym("p", p.shape[0])
    lower, upper = casadi.MX.sym("lower", dof), casadi.MX.sym("upper", dof)
    bounds: dict[str, Any] = {"lbg": 0.0, "ubg": 0.0} if space.quaternions else {}
    solution = nlp(x0=start, p=parameters, lbx=lower, ubx=upper, **bounds)["x"]
    solution = casadi.fmin(casadi.fmax(solution, lower), upper)
    if space.quaternions:  # scaled to unit norm (IPOPT meets the constraint to its tolerance)
        parts = casadi.vertsplit(solution)
        for i in space.quaternions:
            norm = casadi.sqrt(casadi.sumsqr(solution[i : i + 4]))
            parts[i : i + 4] = casadi.vertsplit(solution[i : i + 4] / norm)
        solution = casadi.vertcat(*parts)
    checked = verify(solution, parameters)
    return casadi.Function(
        "ik_solve", [start, parameters, lower, upper], [casadi.vertcat(solution, checked)]
    )


__all__ = ["IKSolution", "ik_nlp_expressions", "nlpsol_options", "solve_ik_casadi"]
