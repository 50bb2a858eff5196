"""``CollisionAvoidance``: a ``solve_ik`` target that keeps every checked distance >= margin.

``solve_ik(tree, [targets..., CollisionAvoidance(model, world, margin)])`` solves in two
stages on the least-squares core that ``solve_ik`` and ``solve_trajectory`` share
(`solvers._residuals` rows, the `solvers._lm` loop):

1. the other targets alone, by the ordinary ``solve_ik`` (fast, with its restarts);
2. for the problems whose solution is closer than ``margin`` to a collision (checked on the
   host after stage 1; the others keep their stage-1 joints), projected Levenberg–Marquardt
   (`solvers._lm.normal_equations_lm`) on the targets' residuals plus the one-sided penalty
   ``sqrt(w) * max(0, margin + buffer - d)`` for every pair (``buffer`` = [`BUFFER`][], so
   the solution ends strictly outside the margin), with analytic Jacobians (the targets':
   `solvers._residuals.task_rows`; the distances':
   ``CollisionModel.distances_and_jacobian``); problems still colliding or missing a target
   restart from random joints (``options.restart_seeds`` passes).

``converged`` is decided from the returned joints: every target within its tolerance *and*
every distance ``>= margin - position_tolerance``.
"""

import dataclasses
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import collision
from solvers import _residuals, _targets
from solvers._configuration import check_vector_space
from solvers._lm import normal_equations_lm, projected_dense_step
from solvers._options import IKOptions
from solvers._problem import IKSolution, JointLimits, locked_values, make_problem

__all__ = ["CollisionAvoidance", "solve_with_collision", "split_collision"]

BUFFER = 2e-3
"""Metres beyond ``margin`` that the penalty aims for (float32 rounding stays outside)."""
PENALTY_WEIGHT = 10.0
"""Weight of the collision penalty against the targets' residuals."""


@dataclasses.dataclass(frozen=True)
class CollisionAvoidance:
    """No distance of ``model.pairs(world)`` below ``margin`` (metres): a target for
    [`solvers.solve_ik`][] (a one-sided penalty) and [`solvers.solve_ik_casadi`][]
    (IPOPT constraints), and a per-step cost of [`solvers.solve_trajectory`][].

    ``model`` is a [`geosem_jax.collision.CollisionModel`][] on the tree being solved;
    ``world`` an optional [`geosem_jax.collision.CollisionWorld`][] whose poses are w.r.t.
    the tree's base (``SemanticError`` otherwise).
    """

    model: collision.CollisionModel
    world: collision.CollisionWorld | None = None
    margin: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.model, collision.CollisionModel):
            raise TypeError(
                f"CollisionAvoidance.model must be a collision.CollisionModel, got "
                f"{type(self.model).__name__}"
            )
        if self.world is not None and not isinstance(self.world, collision.CollisionWorld):
            raise TypeError(
                f"CollisionAvoidance.world must be a collision.CollisionWorld or None, got "
                f"{type(self.world).__name__}"
            )
        margin = self.margin
        if isinstance(margin, bool) or not isinstance(margin, int | float | np.floating):
            raise ValueError(f"CollisionAvoidance.margin must be a finite number, got {margin!r}")
        if not np.isfinite(margin):
            raise ValueError(f"CollisionAvoidance.margin must be a finite number, got {margin!r}")
        object.__setattr__(self, "margin", float(margin))

    @property
    def pairs(self) -> tuple[Any, ...]:
        """The pairs kept apart (``model.pairs(world)``)."""
        return self.model.pairs(self.world)

    def distances(self, q: Any) -> jax.Array:
        """The signed distances of [`pairs`][] at ``q``."""
        return self.model.distances(q, self.world)


jax.tree_util.register_pytree_node(
    CollisionAvoidance,
    lambda c: ((c.world,), (c.model, c.margin)),
    lambda aux, children: CollisionAvoidance(aux[0], children[0], aux[1]),
)


def split_collision(targets: Any) -> tuple[Any, CollisionAvoidance | None]:
    """``(other targets, the CollisionAvoidance or None)``; two of them: ``ValueError``."""
    if isinstance(targets, CollisionAvoidance):
        raise ValueError(
            "CollisionAvoidance alone is no IK problem: give it with the targets to reach, "
            "solve_ik(tree, [target, CollisionAvoidance(...)])"
        )
    if not isinstance(targets, Sequence) or isinstance(targets, str):
        return targets, None
    found = [t for t in targets if isinstance(t, CollisionAvoidance)]
    if not found:
        return targets, None
    if len(found) > 1:
        raise ValueError("give one CollisionAvoidance target (one model, one world)")
    rest = [t for t in targets if not isinstance(t, CollisionAvoidance)]
    if not rest:
        raise ValueError(
            "CollisionAvoidance alone is no IK problem: give it with the targets to reach"
        )
    return rest, found[0]


def check_model(model: Any, avoid: CollisionAvoidance) -> None:
    """The IK model must be the tree the collision model is built on."""
    if model is not avoid.model.tree:
        raise ValueError(
            "CollisionAvoidance: solve on the KinematicTree the CollisionModel was built on "
            f"(collision model of {avoid.model.tree!r}, solving {model!r})"
        )


def _errors(specs: tuple[Any, ...], tree: Any, q: Any, parameters: Any) -> tuple[Any, Any]:
    poses = tree.forward_kinematics(q)
    pos, rot = [], []
    for k, spec in enumerate(specs):
        target = gs.SE3.from_parameters(parameters[..., k, :])
        p, r = _targets.errors(spec, poses[spec.link].coordinates, target)
        pos.append(p)
        rot.append(r)
    return jnp.stack(pos, -1), jnp.stack(rot, -1)


_KERNELS: dict[Any, Any] = {}


DONE_FRACTION = 0.5
"""A refinement stops once its targets are within this fraction of the tolerances and every
distance is ``margin + BUFFER / 2`` clear (the verdict is the host's check)."""


def penalty_rows(
    d: jax.Array, jacobian: jax.Array, margin: Any, weight: float = PENALTY_WEIGHT
) -> tuple[jax.Array, jax.Array]:
    """The one-sided collision penalty ``sqrt(w) max(0, margin + BUFFER - d)`` of distances
    ``d`` ``(..., P)`` and its Jacobian from the distances' ``(..., P, dof)``."""
    gap = margin + BUFFER - d
    scale = jnp.sqrt(jnp.asarray(weight, d.dtype))
    residual = scale * jnp.maximum(gap, 0.0)
    return residual, jnp.where((gap > 0)[..., None], -scale * jacobian, 0.0)


def _refine_kernel(
    avoid: CollisionAvoidance, specs: tuple[Any, ...], locked: tuple[bool, ...]
) -> Any:
    key = (avoid.model, avoid.world.shapes if avoid.world is not None else None, specs, locked)
    if key in _KERNELS:
        return _KERNELS[key]
    tree = avoid.model.tree
    limits = JointLimits.of(tree)
    free = ~np.asarray(locked, bool)
    columns = tuple(range(tree.dof))

    def refine(
        q0: Any,
        parameters: Any,
        world: Any,
        margin: Any,
        iterations: Any,
        damping: Any,
        tolerances: Any,
    ) -> Any:
        lower, upper = limits.inward(q0.dtype)

        def evaluate(q: Any) -> Any:
            residual, jacobian, errors, _ = _residuals.task_rows(
                tree, specs, columns, parameters, q
            )
            r_task = jnp.stack(residual, -1)  # (M, m)
            j_task = jnp.stack(jacobian).transpose(2, 0, 1)  # (M, m, dof)
            d, d_jacobian = avoid.model.distances_and_jacobian(q, world)
            r_pen, j_pen = penalty_rows(d, d_jacobian, margin)
            normal = jnp.einsum("mic,mid->mcd", j_task, j_task) + jnp.einsum(
                "mic,mid->mcd", j_pen, j_pen
            )
            gradient = jnp.einsum("mic,mi->mc", j_task, r_task) + jnp.einsum(
                "mic,mi->mc", j_pen, r_pen
            )
            cost = jnp.sum(r_task**2, -1) + jnp.sum(r_pen**2, -1)
            reached = jnp.all(errors[:, 0] <= DONE_FRACTION * tolerances[0], axis=0) & jnp.all(
                errors[:, 1] <= DONE_FRACTION * tolerances[1], axis=0
            )
            clear = jnp.all(d >= margin + 0.5 * BUFFER, axis=-1)
            return cost, (normal, gradient), reached & clear, (d, jnp.moveaxis(errors, -1, 0))

        def solve(system: Any, q: Any, lam: Any) -> Any:
            return projected_dense_step(system[0], system[1], q, lam, lower, upper, free)

        def update(q: Any, dq: Any) -> Any:
            return limits.apply(q - dq)

        valid = jnp.ones(q0.shape[:1], bool)
        q, _, _, _, (d, errors) = normal_equations_lm(
            evaluate, solve, update, limits.apply(q0), valid, damping, iterations
        )
        return q, d, errors[:, :, 0], errors[:, :, 1]

    kernel = jax.jit(refine)
    _KERNELS[key] = kernel
    return kernel


def _check_kernel(avoid: CollisionAvoidance, specs: tuple[Any, ...]) -> Any:
    key = ("check", avoid.model, avoid.world.shapes if avoid.world is not None else None, specs)
    if key in _KERNELS:
        return _KERNELS[key]
    tree = avoid.model.tree

    def check(q: Any, parameters: Any, world: Any) -> Any:
        d = avoid.model.distances(q, world)
        pos, rot = _errors(specs, tree, q, parameters)
        return d, pos, rot

    kernel = jax.jit(check)
    _KERNELS[key] = kernel
    return kernel


def _bucket(n: int) -> int:
    size = 1
    while size < n:
        size *= 2
    return size


def solve_with_collision(
    model: Any,
    targets: Any,
    avoid: CollisionAvoidance,
    q0: Any,
    options: IKOptions,
    solve_ik: Any,
) -> IKSolution:
    """``solve_ik`` of ``targets`` with ``avoid`` (see the module)."""
    check_vector_space(model, "solve_ik with CollisionAvoidance")
    check_model(model, avoid)
    problem = make_problem(model, targets)
    if isinstance(problem.parameters, jax.core.Tracer) or isinstance(q0, jax.core.Tracer):
        raise ValueError(
            "solve_ik with CollisionAvoidance runs outside jit (its restarts are chosen on the "
            "host): call it with concrete targets"
        )
    batch = problem.batch
    parameters = jnp.asarray(problem.parameters).reshape(-1, len(problem.specs), 7)
    dtype = parameters.dtype
    n = parameters.shape[0]
    tolerances = options.tolerances(problem.dtype)
    mask, locked = locked_values(model, options)
    margin = jnp.asarray(avoid.margin, dtype)
    world = avoid.world
    first = solve_ik(model, targets, q0, options=options)
    q = jnp.asarray(first.q, dtype).reshape(n, -1)
    check = _check_kernel(avoid, problem.specs)
    refine = _refine_kernel(avoid, problem.specs, mask)
    limits = JointLimits.of(model)
    rng = np.random.default_rng(0 if options.key is None else int(np.sum(np.asarray(options.key))))
    iterations = jnp.int32(options.max_iterations or 30)
    damping = jnp.asarray(options.damping, dtype)

    def status(d: Any, pos: Any, rot: Any) -> np.ndarray:
        clear = np.all(np.asarray(d) >= avoid.margin - tolerances[0], axis=-1)
        reached = np.all(np.asarray(pos) <= tolerances[0], axis=-1) & np.all(
            np.asarray(rot) <= tolerances[1], axis=-1
        )
        return clear & reached

    d, pos, rot = check(q, parameters, world)
    ok = status(d, pos, rot)
    clear_margin = np.all(np.asarray(d) >= avoid.margin + 0.5 * BUFFER, axis=-1)
    q_np = np.array(q)
    d_np, pos_np, rot_np = np.array(d), np.array(pos), np.array(rot)
    schedule = [None, *([1] * len(options.restart_seeds or ()))]
    todo = np.flatnonzero(~(ok & clear_margin))
    for attempt in schedule:
        if len(todo) == 0:
            break
        size = _bucket(len(todo))
        index = np.concatenate([todo, np.full(size - len(todo), todo[0])])
        if attempt is None:
            start = q_np[index]
        else:
            low = np.where(np.isfinite(limits.lower), limits.lower, -np.pi)
            high = np.where(np.isfinite(limits.upper), limits.upper, np.pi)
            start = rng.uniform(low, high, (size, len(low)))
            start = np.where(np.asarray(mask), locked, start)
        qr, dr, pr, rr = refine(
            jnp.asarray(start, dtype),
            parameters[index],
            world,
            margin,
            iterations,
            damping,
            jnp.asarray(tolerances, dtype),
        )
        good = status(dr, pr, rr)[: len(todo)]
        better = good | (attempt is None)
        rows = todo[better]
        q_np[rows] = np.asarray(qr)[: len(todo)][better]
        d_np[rows] = np.asarray(dr)[: len(todo)][better]
        pos_np[rows] = np.asarray(pr)[: len(todo)][better]
        rot_np[rows] = np.asarray(rr)[: len(todo)][better]
        ok = status(d_np, pos_np, rot_np)
        todo = np.flatnonzero(~ok)
    q_out = jnp.asarray(q_np.reshape(*batch, -1), dtype)
    poses = model.forward_kinematics(q_out)
    target_poses = tuple(poses[spec.link] for spec in problem.specs)
    return IKSolution(
        q=q_out,
        pose=target_poses[0],
        converged=jnp.asarray(ok.reshape(batch)),
        position_error=jnp.asarray(pos_np.max(-1).reshape(batch)),
        rotation_error=jnp.asarray(rot_np.max(-1).reshape(batch)),
        iterations=jnp.asarray(first.iterations),
        target_position_errors=jnp.asarray(pos_np.reshape(*batch, -1)),
        target_rotation_errors=jnp.asarray(rot_np.reshape(*batch, -1)),
        poses=target_poses,
    )
