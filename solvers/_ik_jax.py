"""Batched gradient-based inverse kinematics in JAX: Levenberg–Marquardt on the SE3 log error.

For a target ``T_t`` the residual is ``e(q) = log(T_t^-1 @ FK(q))`` (a twist ``(v, omega)``
in the tip frame). With the body Jacobian ``J_b`` (``FK(q + dq) ≈ FK(q) @ exp(J_b dq)``),
``de/dq = J_r(e)^-1 @ J_b``. Each iteration solves ``(J^T J + λ I) dq = -J^T e``, wraps and
clips the step into the joint limits, accepts it if the squared error fell (λ shrinks) and
rejects it otherwise (λ grows). Every target and every seed iterates independently inside
one ``lax.while_loop`` that stops when all targets have a converged seed.
"""

import dataclasses
import functools
import math
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax._so3 import cross, quat_conjugate, quat_rotate
from solvers import _linalg
from solvers._problem import (
    DEFAULT_KEY,
    IKSolution,
    JointLimits,
    check_start,
    check_target,
    error_twist,
    solution_from,
)


@dataclasses.dataclass(frozen=True)
class LMOptions:
    """Static options of the Levenberg–Marquardt kernel (part of the compilation key)."""

    max_iterations: int = 50
    num_seeds: int = 1
    initial_damping: float = 1e-3
    position_tolerance: float = 1e-6
    rotation_tolerance: float = 1e-6


def solve_ik(
    chain: gs.KinematicChain,
    target: gs.Pose,
    q0: Any = None,
    *,
    max_iterations: int = 50,
    num_seeds: int = 1,
    key: jax.Array | np.ndarray | None = None,
    position_tolerance: float = 1e-6,
    rotation_tolerance: float = 1e-6,
    initial_damping: float = 1e-3,
) -> IKSolution:
    """Joint values that bring the chain's tip to ``target``, for every target of a batch.

    Args:
        chain: the kinematic chain.
        target: ``Pose((tip,[tip])|tip,(base,[base])|base,[base])`` with SE3 coordinates of
            batch shape ``batch``; any other semantics raise ``SemanticError`` here, before
            any numeric work.
        q0: initial joint values, shape ``(dof,)`` or ``(*batch, dof)``; default: the middle
            of the joint limits (0 for unbounded joints).
        max_iterations: iteration cap.
        num_seeds: independent starts per target — ``q0`` plus ``num_seeds - 1`` random
            joint vectors within the limits (drawn with ``key``); the best is kept.
        key: PRNG key for the random seeds (default ``PRNGKey(0)``).
        position_tolerance: a solution is ``converged`` when its FK position is this close
            to the target (metres) ...
        rotation_tolerance: ... and its FK rotation this close (radians).

    Jit-compiled once per chain, options and batch shape; never raises inside ``jit``.
    Random reachable targets of the shipped 6-DOF robot: one start solves ~90 %;
    ``num_seeds=16, max_iterations=15`` ~99.6 % and ``num_seeds=12, max_iterations=20``
    ~99.8 % (``python -m benchmarks --only ik``).
    """
    target = check_target(chain, target)
    options = LMOptions(
        max_iterations=int(max_iterations),
        num_seeds=int(num_seeds),
        initial_damping=float(initial_damping),
        position_tolerance=float(position_tolerance),
        rotation_tolerance=float(rotation_tolerance),
    )
    if options.num_seeds < 1 or options.max_iterations < 1:
        raise ValueError("num_seeds and max_iterations must be >= 1")
    q0 = check_start(chain, q0, target.coordinates.batch_axes)
    if key is None:
        key = DEFAULT_KEY
    return _kernel(chain, options)(target, q0, key)


@functools.lru_cache(maxsize=64)
def _kernel(chain: gs.KinematicChain, options: LMOptions) -> Any:
    limits = JointLimits.of(chain)

    def solve(target: gs.Pose, q0: jax.Array, key: jax.Array) -> IKSolution:
        batch = target.coordinates.batch_axes
        q0 = jnp.broadcast_to(jnp.asarray(q0, target.coordinates.dtype), (*batch, chain.dof))
        count = math.prod(batch)
        seeds = options.num_seeds
        dof = chain.dof
        # Flatten targets to (count,), then repeat each over its seeds: (count * seeds,).
        parameters = jnp.reshape(target.coordinates.parameters(), (count, 7))
        flat_target = gs.SE3.from_parameters(jnp.repeat(parameters, seeds, axis=0))
        starts = jnp.reshape(q0, (count, 1, dof))
        if seeds > 1:
            random = limits.sample(key, (count, seeds - 1), q0.dtype)
            starts = jnp.concatenate([starts, random], axis=1)
        q_best, cost, iterations = _levenberg_marquardt(
            chain, limits, options, flat_target, jnp.reshape(starts, (count * seeds, dof)), seeds
        )
        # Keep the best seed of each target (by its squared log error).
        best = jnp.argmin(jnp.reshape(cost, (count, seeds)), axis=1)
        pick = jnp.arange(count) * seeds + best
        q = jnp.reshape(q_best[pick], (*batch, dof))
        iterations = jnp.reshape(iterations[pick], batch)
        return solution_from(
            chain, target, q, iterations, options.position_tolerance, options.rotation_tolerance
        )

    return jax.jit(solve)


def _residual_and_jacobian(
    chain: gs.KinematicChain, target: gs.SE3, q: jax.Array
) -> tuple[list[Any], _linalg.Matrix]:
    """``e(q)`` (6 components) and ``de/dq`` (6 x dof components).

    ``de/dq = J_r(e)^-1 @ J_b`` with ``J_r(e)^-1 ≈ I + ad(e)/2`` (exact to first order in
    ``e``, so the quadratic convergence of Gauss–Newton near the solution is kept).
    """
    pose_relation, jacobian_relation = chain.pose_and_jacobian(q)
    pose = pose_relation.coordinates
    jacobian = _linalg.unstack_matrix(jacobian_relation.matrix)  # base-aligned (v, omega)
    error = error_twist(target, pose)
    v_e, w_e = error[:3], error[3:]
    q_inv = quat_conjugate(pose.wxyz_components)
    columns = []
    for j in range(chain.dof):
        # Body Jacobian column (a, b): both halves rotated into the tip frame.
        a = quat_rotate(q_inv, (jacobian[0][j], jacobian[1][j], jacobian[2][j]))
        b = quat_rotate(q_inv, (jacobian[3][j], jacobian[4][j], jacobian[5][j]))
        # (I + ad(e)/2) (a, b) = (a + (w_e × a + v_e × b)/2, b + (w_e × b)/2)
        wa, vb, wb = cross(w_e, a), cross(v_e, b), cross(w_e, b)
        columns.append(
            tuple(a[i] + 0.5 * (wa[i] + vb[i]) for i in range(3))
            + tuple(b[i] + 0.5 * wb[i] for i in range(3))
        )
    return list(error), [[columns[j][i] for j in range(chain.dof)] for i in range(6)]


def _levenberg_marquardt(
    chain: gs.KinematicChain,
    limits: JointLimits,
    options: LMOptions,
    target: gs.SE3,
    q_start: jax.Array,
    seeds: int,
) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Run LM on ``(M, dof)`` starts; return the best iterates, their costs and iterations."""
    dtype = q_start.dtype
    # Stop a problem once its residual is well inside the tolerances.
    v_stop, w_stop = 0.25 * options.position_tolerance, 0.25 * options.rotation_tolerance

    def evaluate(q: jax.Array) -> tuple[jax.Array, list[Any], _linalg.Matrix, jax.Array]:
        error, jac = _residual_and_jacobian(chain, target, q)
        cost = sum(e * e for e in error)
        v_sq = error[0] ** 2 + error[1] ** 2 + error[2] ** 2
        w_sq = error[3] ** 2 + error[4] ** 2 + error[5] ** 2
        done = (v_sq <= v_stop**2) & (w_sq <= w_stop**2)
        return cost, error, jac, done

    def target_done(done: jax.Array) -> jax.Array:
        return jnp.any(jnp.reshape(done, (-1, seeds)), axis=1)

    # State: the best iterate so far (its cost, residual, Jacobian) and the next candidate.
    # The candidate is evaluated at the top of each iteration, so the residual graph is
    # traced once (it dominates the compile time).
    q0 = limits.apply(q_start)
    m, dof = q0.shape
    state0 = (
        0,
        q0,  # candidate
        q0,  # best
        jnp.full((m,), jnp.inf, dtype),  # best cost
        jnp.zeros((6 + 6 * dof, m), dtype),  # best residual and Jacobian, one row each
        jnp.zeros((m,), bool),  # best is done
        jnp.full((m,), options.initial_damping, dtype),
        jnp.zeros((m,), jnp.int32),
    )

    def cond(state: tuple[Any, ...]) -> jax.Array:
        it, done = state[0], state[5]
        return (it <= options.max_iterations) & ~jnp.all(target_done(done))

    def body(state: tuple[Any, ...]) -> tuple[Any, ...]:
        it, candidate, q, cost, residual_and_jacobian, done, damping, iterations = state
        active = ~jnp.repeat(target_done(done), seeds)
        cost_new, error_new, jac_new, done_new = evaluate(candidate)
        accept = active & (cost_new < cost)

        def keep(new: Any, old: Any) -> Any:
            return jnp.where(accept, new, old)

        q = jnp.where(accept[:, None], candidate, q)
        # Residual and Jacobian travel as one (6 + 6 dof, m) array: one select, not 42.
        packed = jnp.stack([*error_new, *(x for row in jac_new for x in row)])
        packed = jnp.where(accept, packed, residual_and_jacobian)
        error = [packed[i] for i in range(6)]
        jac = [[packed[6 + i * dof + j] for j in range(dof)] for i in range(6)]
        cost = keep(cost_new, cost)
        done = keep(done_new, done)
        grow = jnp.where(accept, jnp.maximum(damping * 0.3, 1e-9), jnp.minimum(damping * 4.0, 1e9))
        damping = jnp.where(active & (it > 0), grow, damping)
        # The next candidate: a damped Gauss-Newton step from the best iterate.
        normal = _linalg.gram(jac, damping * jnp.maximum(cost, 1e-12))
        step = _linalg.cholesky_solve(normal, _linalg.transpose_matvec(jac, error))
        candidate = limits.apply(q - jnp.stack(step, axis=-1))
        iterations = iterations + (active & (it > 0)).astype(jnp.int32)
        return (it + 1, candidate, q, cost, packed, done, damping, iterations)

    state = jax.lax.while_loop(cond, body, state0)
    return state[2], state[3], state[7]


__all__ = ["IKSolution", "LMOptions", "solve_ik"]
