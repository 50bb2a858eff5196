"""Inverse kinematics as a CasADi NLP solved by IPOPT, built from the semantic kinematics.

The NLP is ``min_q |log(T_t^-1 @ FK(q))|²`` subject to ``lower <= q <= upper``, with the
target ``T_t`` a parameter. Its expression graph is built *once per chain and options* by
the library's own semantic operations on CasADi ``SX`` coordinates — ``chain.pose(q)``,
``target.inverse() @ fk`` and ``SE3.log`` — so the semantics are checked while the graph is
built and cost nothing per solve.
"""

import dataclasses
import functools
import math
from typing import Any, cast

import numpy as np

import geosem_jax as gs
from solvers._problem import (
    DEFAULT_KEY,
    IKSolution,
    JointLimits,
    check_start,
    check_target,
    pose_errors,
)


@dataclasses.dataclass(frozen=True)
class _NLPKey:
    solver: str
    max_iterations: int
    tolerance: float
    extra: tuple[tuple[str, Any], ...]


def solve_ik_casadi(
    chain: gs.KinematicChain,
    target: gs.Pose,
    q0: Any = None,
    *,
    solver: str = "ipopt",
    max_iterations: int = 200,
    tolerance: float = 1e-14,
    options: dict[str, Any] | None = None,
    num_seeds: int = 1,
    key: Any = None,
    position_tolerance: float = 1e-6,
    rotation_tolerance: float = 1e-6,
) -> IKSolution:
    """Joint values that bring the chain's tip to ``target``, solved by a CasADi NLP solver.

    Args:
        chain: as :func:`solvers.solve_ik`.
        target: as :func:`solvers.solve_ik`; its semantics are checked against the chain's
            tip pose before any numeric work.
        q0: initial joint values ``(dof,)`` or ``(*batch, dof)``; default the middle of the
            limits (0 for unbounded joints).
        solver: a CasADi ``nlpsol`` plugin (``"ipopt"``).
        max_iterations: the solver's iteration cap.
        tolerance: the solver's convergence tolerance.
        options: extra ``nlpsol`` options (e.g. ``{"ipopt.linear_solver": "mumps"}``).
        num_seeds: starts per target: ``q0`` and, while the FK check of the best solution so
            far fails, up to ``num_seeds - 1`` random joint vectors within the limits (drawn
            with ``key``, default ``PRNGKey(0)``, as :func:`solvers.solve_ik` draws them); the
            solution closest to the target is kept.
        position_tolerance: ``converged`` is decided by forward kinematics of the returned
            ``q`` against the target, never by the solver's status (metres) ...
        rotation_tolerance: ... and radians.

    Batched targets are solved one after the other with the same compiled NLP; ``iterations``
    holds each solve's iteration count.
    """
    target = check_target(chain, target)
    coordinates = target.coordinates
    batch, dtype = coordinates.batch_axes, coordinates.dtype
    q0 = check_start(chain, q0, batch)
    num_seeds = int(num_seeds)
    if num_seeds < 1:
        raise ValueError(f"num_seeds must be >= 1, got {num_seeds}")
    nlp_key = _NLPKey(
        solver, int(max_iterations), float(tolerance), tuple(sorted((options or {}).items()))
    )
    solve = _build_solve(chain, nlp_key)
    count = math.prod(batch)
    starts = np.broadcast_to(np.asarray(q0, np.float64), (*batch, chain.dof)).reshape(-1, chain.dof)
    parameters = coordinates._parameters_numpy().astype(np.float64).reshape(-1, 7)
    random_starts = None
    if num_seeds > 1:
        random_starts = np.asarray(
            JointLimits.of(chain).sample(
                DEFAULT_KEY if key is None else key, (count, num_seeds - 1), np.float32
            ),
            np.float64,
        )
    tolerances = np.array([position_tolerance, rotation_tolerance])
    results = np.empty((count, chain.dof + 9))
    iterations = np.empty(count, np.int32)
    for i in range(count):
        best = np.inf
        for seed in range(num_seeds):
            start = starts[i] if random_starts is None or seed == 0 else random_starts[i, seed - 1]
            result = solve(start, parameters[i]).full().ravel()
            # Worst error relative to its tolerance: <= 1 means converged.
            score = float(np.max(result[-2:] / tolerances))
            if score < best:
                best, results[i] = score, result
                iterations[i] = solve.stats().get("iter_count", -1)
            if best <= 1.0:
                break
    solutions, fk, errors = np.split(results, [chain.dof, chain.dof + 7], axis=1)
    position_error = errors[:, 0].reshape(batch).astype(dtype)
    rotation_error = errors[:, 1].reshape(batch).astype(dtype)
    # The chain's own tip semantics, valid for SE3 coordinates by construction.
    achieved = gs.Pose._make(
        chain.pose_semantics(), gs.SE3._from_parameters_array(fk.reshape(*batch, 7).astype(dtype))
    )
    return IKSolution(
        q=solutions.reshape(*batch, chain.dof).astype(dtype),
        pose=achieved,
        converged=(position_error <= position_tolerance) & (rotation_error <= rotation_tolerance),
        position_error=position_error,
        rotation_error=rotation_error,
        iterations=iterations.reshape(batch),
    )


def ik_nlp_expressions(chain: gs.KinematicChain) -> tuple[Any, Any, Any]:
    """``(q, p, cost)``: SX symbols for the joints and the target ``wxyz_xyz``, and the cost.

    Built with the semantic operations, so a semantic mistake here raises ``SemanticError``
    while the graph is built.
    """
    import casadi

    q = casadi.SX.sym("q", chain.dof)
    p = casadi.SX.sym("p", 7)
    # The target's quaternion was validated (unit) when its Pose was built: no renormalising
    # inside the cost, which IPOPT evaluates at every iteration.
    target = gs.Pose(chain.pose_semantics(), _se3_of_parameters(p))
    achieved = chain.pose(q)
    error = (target.inverse() @ achieved).coordinates.log()
    return q, p, casadi.dot(error, error)


def nlpsol_options(solver: str, max_iterations: int, tolerance: float) -> dict[str, Any]:
    """The ``nlpsol`` options :func:`solve_ik_casadi` uses (quiet, no timing records)."""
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


def _se3_of_parameters(p: Any) -> gs.SE3:
    """An SE3 whose ``wxyz_xyz`` parameters are the entries of the CasADi 7-vector ``p``."""
    return gs.SE3._from_components(tuple(p[i] for i in range(7)))


@functools.lru_cache(maxsize=32)
def _build_solve(chain: gs.KinematicChain, key: _NLPKey) -> Any:
    """One CasADi Function ``(q0, p) -> [q, FK(q) wxyz_xyz, |dt|, angle]`` (a column).

    It runs the NLP solver from ``q0`` for the target parameters ``p``, clips the solution to
    the joint limits (IPOPT may end a hair outside a bound it relaxed; the limits are hard)
    and verifies it by forward kinematics built from the same semantic operations as the
    cost, all in one call: no per-solve conversions between the steps. Its ``stats()`` are
    the solver's.
    """
    import casadi

    q, p, cost = ik_nlp_expressions(chain)
    achieved = chain.pose(cast(Any, q)).coordinates
    position_error, rotation_error = pose_errors(_se3_of_parameters(p), achieved)
    verify = casadi.Function(
        "ik_verify", [q, p], [achieved.parameters(), position_error, rotation_error]
    )
    options = nlpsol_options(key.solver, key.max_iterations, key.tolerance)
    options.update(dict(key.extra))
    nlp = casadi.nlpsol("ik", key.solver, {"x": q, "p": p, "f": cost}, options)
    limits = JointLimits.of(chain)
    lower, upper = casadi.DM(limits.lower), casadi.DM(limits.upper)
    start, target = casadi.MX.sym("q0", chain.dof), casadi.MX.sym("p", 7)
    solution = nlp(x0=start, p=target, lbx=lower, ubx=upper)["x"]
    solution = casadi.fmin(casadi.fmax(solution, lower), upper)
    checked = verify(solution, target)
    return casadi.Function("ik_solve", [start, target], [casadi.vertcat(solution, *checked)])


__all__ = ["IKSolution", "ik_nlp_expressions", "nlpsol_options", "solve_ik_casadi"]
