"""The projected Levenberg–Marquardt loop of the least-squares core, on ``M`` slots at once.

Part of the least-squares core (`solvers._residuals` gives the rows, `solvers._restarts`
the starts, `solvers._implicit` the derivatives of solutions). Nothing here knows about
targets or robots: a problem is an ``evaluate`` function and an `LMSystem`.

Internal API:

- `LMSystem` ``(n_rows, columns, dof, has_rest, n_flags)``: the static shape of a problem.
  ``columns`` are the variables (indices into ``q``'s last axis) the steps move; the others
  keep their start values.
- `levenberg_marquardt` ``(system, evaluate, limits, q_start, group, slot_valid,
  initial_damping, rest_weight, max_iterations, rest, segments, aux0)``: LM on the starts
  ``q_start`` ``(M, dof)``. ``evaluate(q)`` returns ``(residual, jacobian, done, aux)``: residual
  components ``[(M,)] * n_rows``, Jacobian rows ``[(len(columns), M)] * n_rows`` (the
  derivatives by the variables ``columns``), ``done`` flags ``(n_flags, M)`` (a slot is done
  when all its flags are), and ``aux``, any pytree of ``(M, ...)`` leaves that is kept for
  the best iterate (the IK keeps the link poses; ``aux0`` is its initial value). ``group``
  ``(M,)`` (non-decreasing, ``segments`` groups) ties slots that solve the same problem: a
  slot stops once any slot of its group is done. Returns the best iterates, their done
  flags, costs, iteration counts and ``aux``.
- `movable_joints`, `dense_step`, `spd_solve`: the projected step's pieces;
  `select_rows` / `take_rows`: per-slot selection on pytrees.
- `normal_equations_lm` ``(evaluate, solve, update, x_start, slot_valid, initial_damping,
  max_iterations)``: the same loop (acceptance, damping schedule, best iterate, done flags)
  for problems that bring their own normal equations: ``evaluate(x)`` returns ``(cost,
  system, done, aux)`` (``system`` any pytree, e.g. ``(JᵀJ, Jᵀr)`` or a banded one),
  ``solve(system, x, λ)`` the damped step ``dx`` and ``update(x, dx)`` the next iterate
  (projection or retraction). Collision-aware IK refinement (`solvers._collision`) and
  trajectory optimisation (`solvers._trajectory`) run on it;
  `projected_dense_step` is its dense ``solve`` (`movable_joints` + `spd_solve`).

Each iteration solves ``(JᵀJ + λc I) dq = Jᵀr`` (or its dual ``(JJᵀ + λc I) y = r``, ``dq =
Jᵀy``, when there are fewer rows than variables and no rest term) on the variables the
projected step may move (`movable_joints`: not those at a limit that the descent
direction pushes outwards), wraps and clips ``q - dq`` into the limits and keeps it if the
cost fell (λ shrinks) or rejects it (λ grows); ``c`` is the current cost. Small systems
(`UNROLLED_MAX`) are solved on unrolled components (`solvers._linalg`), larger
ones on dense batched arrays.
"""

import dataclasses
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from solvers import _linalg
from solvers._problem import JointLimits

UNROLLED_MAX = 8
"""Systems up to this size (``min(rows, variables)``) are solved on unrolled components;
larger ones (trees, several targets) on dense ``(M, n, n)`` arrays by batched Cholesky, whose
compile time does not grow with the size."""


@dataclasses.dataclass(frozen=True)
class LMSystem:
    """The static shape of a least-squares problem for `levenberg_marquardt`."""

    n_rows: int
    """Residual components."""
    columns: tuple[int, ...]
    """The variables (indices into ``q``'s last axis) the steps move."""
    dof: int
    """Length of ``q``'s last axis."""
    has_rest: bool
    """Whether a rest term ``rest_weight 2^-k |q - rest|²`` (``k``: the iteration) is added."""
    n_flags: int = 1
    """Done flags ``evaluate`` returns per slot (the IK: one per target)."""

    @property
    def dense(self) -> bool:
        """Whether the systems are solved on dense arrays (`UNROLLED_MAX`)."""
        return min(self.n_rows, len(self.columns)) > UNROLLED_MAX

    @property
    def primal(self) -> bool:
        """Whether the normal equations are in the variables (else in the rows: the dual)."""
        return self.has_rest or len(self.columns) <= self.n_rows


def dense_step(
    system: jax.Array,
    q: jax.Array,
    lam: jax.Array,
    weight: Any,
    rest: jax.Array,
    movable: Any,
    primal: bool,
    has_rest: bool,
) -> jax.Array:
    """The LM step of a dense system ``(M, m, 1 + n)`` (residual, then Jacobian columns)
    on the variables ``movable`` ``(M, n)`` (the others' columns are removed); ``q`` and
    ``rest`` are the ``n`` variables' values: ``(JᵀJ + (λ + w) I) dq = Jᵀr + w (q - rest)``
    (primal), or ``dq = Jᵀ (JJᵀ + λ I)⁻¹ r`` (dual: fewer rows than variables, no rest)."""
    r, jac = system[..., 0], system[..., 1:] * movable[:, None, :]
    if primal:
        normal = jnp.einsum("mic,mid->mcd", jac, jac)
        gradient = jnp.einsum("mic,mi->mc", jac, r)
        if has_rest:
            gradient = gradient + weight * (q - rest) * movable
        return spd_solve(normal, gradient, lam + weight)
    gram = jnp.einsum("mic,mjc->mij", jac, jac)
    return jnp.einsum("mic,mi->mc", jac, spd_solve(gram, r, lam))


def spd_solve(a: jax.Array, b: jax.Array, damping: jax.Array) -> jax.Array:
    """``(a + damping I)⁻¹ b`` for symmetric positive semi-definite ``a`` ``(M, n, n)``,
    ``b`` ``(M, n)``, by batched Cholesky (an SPD system: half the flops of LU). A
    factorisation that fails (numerically singular at tiny damping) gives a zero step: the
    iterate is kept and the damping grows."""
    a = a + damping[:, None, None] * jnp.eye(a.shape[-1], dtype=a.dtype)
    x = jax.scipy.linalg.cho_solve(jax.scipy.linalg.cho_factor(a, lower=True), b[..., None])
    return jnp.where(jnp.all(jnp.isfinite(x[..., 0]), axis=-1, keepdims=True), x[..., 0], 0.0)


def movable_joints(
    gradient: jax.Array, q: jax.Array, lower: np.ndarray, upper: np.ndarray, free: np.ndarray
) -> jax.Array:
    """The joints a projected LM step may move, ``(M, n)``: the free ones, less those at a
    limit whose descent direction ``-gradient`` points out of the range (the active set of
    Bertsekas' projected Newton method, 1982): their columns leave the system, so the other
    joints take up the task instead of a step that clipping at the limit would spoil."""
    outward = ((q <= lower) & (gradient > 0)) | ((q >= upper) & (gradient < 0))
    return jnp.asarray(free) & ~outward


def levenberg_marquardt(
    system: LMSystem,
    evaluate: Callable[[jax.Array], tuple[Any, Any, jax.Array, Any]],
    limits: JointLimits,
    q_start: jax.Array,
    group: jax.Array,
    slot_valid: jax.Array,
    initial_damping: jax.Array,
    rest_weight: jax.Array,
    max_iterations: jax.Array,
    rest: jax.Array,
    segments: int,
    aux0: Any,
    space: Any = None,
) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array, Any]:
    """LM on ``(M, dof)`` starts (see the module docstring); returns the best iterates, their
    done flags ``(n_flags, M)``, costs, iterations and ``aux`` at the best iterates.

    The first evaluation (of the start itself) is always kept, so every best iterate is an
    evaluated one, also where the cost is NaN.

    ``space``: for a configuration space that is not Rⁿ, the unknowns ``columns`` are
    velocities and ``space`` (`solvers._configuration.TangentSteps`) gives their positions
    against the limits (``variables(q)``, ``lower``, ``upper``, ``rest``) and the step
    (``retract(q, dq)``: ``q ⊕ -dq``, projected); ``None``: ``q - dq`` on ``q[columns]``.
    """
    dtype = q_start.dtype
    m_slots, dof = q_start.shape
    n_rows, columns = system.n_rows, np.asarray(system.columns, np.int64)
    n = len(columns)
    every = n == dof and np.array_equal(columns, np.arange(dof))
    primal, dense = system.primal, system.dense
    lower_all, upper_all = limits.inward(dtype)
    lower, upper = lower_all[columns], upper_all[columns]
    rest_columns = rest if every else rest[columns]
    all_free = np.ones(n, bool)
    if space is not None:  # steps in the tangent space (solvers._configuration)
        every, lower, upper, rest_columns = False, space.lower, space.upper, space.rest

    def variables(q: jax.Array) -> jax.Array:
        if space is not None:
            return space.variables(q)
        return q if every else q[:, columns]

    def evaluate_packed(q: jax.Array) -> tuple[Any, ...]:
        """``(cost, system, done flags, aux)``; the system (residual and Jacobian) as one
        array."""
        residual, jacobian, flags, aux = evaluate(q)
        cost = sum(e * e for e in residual)
        if dense:  # (M, m, 1 + n)
            packed = jnp.concatenate(
                [jnp.stack(residual, axis=-1)[..., None], jnp.stack(jacobian).transpose(2, 0, 1)],
                axis=-1,
            )
        else:
            packed = jnp.concatenate([jnp.stack(residual), *jacobian])
        return cost, packed, flags, aux

    def solve_step(packed: jax.Array, q: jax.Array, lam: jax.Array, weight: Any) -> jax.Array:
        """The projected LM step ``dq`` of the ``n`` variables (``q_next = clip(q - dq)``)
        from the best iterate's system, on the variables `movable_joints` leaves
        free."""
        x = variables(q)
        if n == 0:  # nothing to solve for (every joint locked or moving no target)
            return jnp.zeros((q.shape[0], 0), dtype)
        if dense:
            dense_gradient = jnp.einsum("mic,mi->mc", packed[..., 1:], packed[..., 0])
            if system.has_rest:
                dense_gradient = dense_gradient + weight * (x - rest_columns)
            mask = movable_joints(dense_gradient, x, lower, upper, all_free).astype(dtype)
            return dense_step(packed, x, lam, weight, rest_columns, mask, primal, system.has_rest)
        error = [packed[i] for i in range(n_rows)]
        jac = [[packed[n_rows + i * n + j] for j in range(n)] for i in range(n_rows)]
        gradient = _linalg.transpose_matvec(jac, error)
        if system.has_rest:
            gradient = [g + weight * (x[:, c] - rest_columns[c]) for c, g in enumerate(gradient)]
        movable = movable_joints(jnp.stack(gradient, axis=-1), x, lower, upper, all_free)
        keep = [movable[:, c].astype(dtype) for c in range(n)]
        jac = [[value * keep[c] for c, value in enumerate(row)] for row in jac]
        if primal:
            normal = _linalg.gram(jac, lam + weight)
            step = _linalg.cholesky_solve(
                normal, [g * k for g, k in zip(gradient, keep, strict=True)]
            )
        else:
            transposed = [list(column) for column in zip(*jac, strict=True)]
            dual = _linalg.cholesky_solve(_linalg.gram(transposed, lam), error)
            step = _linalg.transpose_matvec(jac, dual)
        return jnp.stack(step, axis=-1)

    def moved(q: jax.Array, step: jax.Array) -> jax.Array:
        if space is not None:
            return space.retract(q, step)
        if every:
            return limits.apply(q - step)
        return limits.apply(q.at[:, columns].add(-step))

    system_shape = (m_slots, n_rows, 1 + n) if dense else (n_rows + n_rows * n, m_slots)
    n_flags = system.n_flags

    def group_done(done: jax.Array) -> jax.Array:
        # Slots are grouped contiguously (``group`` is non-decreasing).
        per_group = jax.ops.segment_max(
            done.astype(jnp.int32), group, segments, indices_are_sorted=True
        )
        return per_group[group] > 0

    q0 = limits.apply(q_start)
    state0 = (
        jnp.int32(0),
        q0,  # candidate
        q0,  # best
        jnp.full((m_slots,), jnp.inf, dtype),  # best task cost
        jnp.zeros((m_slots,), dtype),  # best |q - rest|^2
        jnp.zeros(system_shape, dtype),  # best residual and Jacobian
        jnp.zeros((n_flags, m_slots), bool),  # best is done, per flag
        jnp.full((m_slots,), initial_damping, dtype),
        jnp.zeros((m_slots,), jnp.int32),
        slot_valid,  # active: valid, and no slot of its group is done
        aux0,  # aux of the best
    )

    def cond(state: tuple[Any, ...]) -> jax.Array:
        it, active = state[0], state[9]
        return (it <= max_iterations) & jnp.any(active)

    def body(state: tuple[Any, ...]) -> tuple[Any, ...]:
        (
            it,
            candidate,
            q,
            cost,
            rest_distance,
            packed,
            done,
            damping,
            iterations,
            active,
            aux,
        ) = state
        weight = rest_weight * jnp.exp2(-it.astype(dtype)) if system.has_rest else 0.0
        cost_new, packed_new, flags_new, aux_new = evaluate_packed(candidate)
        distance_new: Any = 0.0
        if system.has_rest:
            distance_new = jnp.sum((variables(candidate) - rest_columns) ** 2, axis=1)
        total_new = cost_new + weight * distance_new
        accept = active & ((total_new < cost + weight * rest_distance) | (it == 0))
        aux = select_rows(accept, aux_new, aux)

        def keep(new: Any, old: Any) -> Any:
            return jnp.where(accept, new, old)

        q = jnp.where(accept[:, None], candidate, q)
        select = accept[:, None, None] if dense else accept
        packed = jnp.where(select, packed_new, packed)
        cost = keep(cost_new, cost)
        if system.has_rest:
            rest_distance = keep(distance_new, rest_distance)
        done = jnp.where(accept, flags_new, done)
        grow = jnp.where(accept, jnp.maximum(damping * 0.3, 1e-9), jnp.minimum(damping * 4.0, 1e9))
        damping = jnp.where(active & (it > 0), grow, damping)
        lam = damping * jnp.maximum(cost, 1e-12)
        candidate = moved(q, solve_step(packed, q, lam, weight))
        iterations = iterations + (active & (it > 0)).astype(jnp.int32)
        active = slot_valid & ~group_done(jnp.all(done, axis=0))
        return (
            it + 1,
            candidate,
            q,
            cost,
            rest_distance,
            packed,
            done,
            damping,
            iterations,
            active,
            aux,
        )

    state = jax.lax.while_loop(cond, body, state0)
    return state[2], state[6], state[3], state[8], state[10]


def select_rows(mask: jax.Array, new: Any, old: Any) -> Any:
    """``new`` where ``mask`` ``(M,)``, else ``old``, leaf by leaf for leaves ``(M, ...)``
    (pytrees of arrays, e.g. group elements)."""

    def pick(a: jax.Array, b: jax.Array) -> jax.Array:
        return jnp.where(mask.reshape(mask.shape + (1,) * (a.ndim - 1)), a, b)

    return jax.tree.map(pick, new, old)


def take_rows(tree: Any, index: Any) -> Any:
    """The rows ``index`` of every leaf of ``tree``."""
    return jax.tree.map(lambda x: x[index], tree)


ACCEPT_FACTOR = 0.3
"""The damping's factor after an accepted step (`levenberg_marquardt` uses the same)."""
REJECT_FACTOR = 4.0
"""The damping's factor after a rejected step."""
DAMPING_RANGE = (1e-9, 1e9)
"""The damping's bounds."""


def normal_equations_lm(
    evaluate: Callable[[Any], tuple[jax.Array, Any, jax.Array, Any]],
    solve: Callable[[Any, Any, jax.Array], Any],
    update: Callable[[Any, Any], Any],
    x_start: Any,
    slot_valid: jax.Array,
    initial_damping: Any,
    max_iterations: Any,
    relative_decrease: float | None = None,
) -> tuple[Any, jax.Array, jax.Array, jax.Array, Any]:
    """Levenberg–Marquardt on ``M`` slots whose problems give their normal equations.

    ``x_start`` is any pytree of ``(M, ...)`` leaves (the variables of each slot);
    ``evaluate(x)`` returns ``(cost (M,), system, done (M,), aux)``: the cost, the system the
    step is solved from (any pytree of ``(M, ...)`` leaves), whether the slot is done, and
    ``aux`` (kept for the best iterate); ``solve(system, x, lam)`` returns the step ``dx`` of
    the damped system at the damping ``lam`` ``(M,)`` (absolute: ``damping * cost``), and
    ``update(x, dx)`` the candidate (e.g. ``limits.apply(x - dx)``, or a retraction).

    The iteration is `levenberg_marquardt`'s: the start is always evaluated and kept; a
    candidate is accepted when its cost is lower (the damping shrinks by `ACCEPT_FACTOR`),
    else rejected (it grows by `REJECT_FACTOR`); an iteration costs one evaluation (the
    accepted candidate's system serves the next step); a slot stops when it is done or
    invalid, the loop when every slot has stopped or after ``max_iterations`` steps. With
    ``relative_decrease``, a slot also stops (not done) once an accepted step lowers its cost
    by less than that fraction (a stalled problem). Returns the best iterates, their done
    flags, costs, iteration counts and ``aux``.
    """
    cost0, system0, done0, aux0 = evaluate(x_start)
    dtype = cost0.dtype
    m_slots = cost0.shape[0]
    low, high = DAMPING_RANGE

    def cond(state: tuple[Any, ...]) -> jax.Array:
        return (state[0] < max_iterations) & jnp.any(state[7])

    def body(state: tuple[Any, ...]) -> tuple[Any, ...]:
        it, x, cost, system, done, aux, damping, active, iterations = state
        lam = damping * jnp.maximum(cost, 1e-12)
        candidate = update(x, solve(system, x, lam))
        cost_new, system_new, done_new, aux_new = evaluate(candidate)
        accept = active & (cost_new < cost)
        stalled = jnp.zeros_like(accept)
        if relative_decrease is not None:
            stalled = accept & (cost - cost_new <= relative_decrease * cost)
        x = select_rows(accept, candidate, x)
        system = select_rows(accept, system_new, system)
        aux = select_rows(accept, aux_new, aux)
        cost = jnp.where(accept, cost_new, cost)
        done = jnp.where(accept, done_new, done)
        grow = jnp.where(
            accept,
            jnp.maximum(damping * ACCEPT_FACTOR, low),
            jnp.minimum(damping * REJECT_FACTOR, high),
        )
        damping = jnp.where(active, grow, damping)
        iterations = iterations + active.astype(jnp.int32)
        active = active & ~done & ~stalled
        return (it + 1, x, cost, system, done, aux, damping, active, iterations)

    state0 = (
        jnp.int32(0),
        x_start,
        cost0,
        system0,
        done0,
        aux0,
        jnp.full((m_slots,), initial_damping, dtype),
        slot_valid & ~done0,
        jnp.zeros((m_slots,), jnp.int32),
    )
    state = jax.lax.while_loop(cond, body, state0)
    return state[1], state[4], state[2], state[8], state[5]


def projected_dense_step(
    normal: jax.Array,
    gradient: jax.Array,
    x: jax.Array,
    lam: jax.Array,
    lower: Any,
    upper: Any,
    free: Any,
) -> jax.Array:
    """The projected LM step of dense normal equations ``JᵀJ`` ``(M, n, n)``, ``Jᵀr``
    ``(M, n)`` at ``x`` ``(M, n)``: ``(JᵀJ + λ I) dx = Jᵀr`` on the variables
    `movable_joints` leaves free (the others' rows and columns removed; their step is 0);
    the next iterate is ``clip(x - dx)``."""
    keep = movable_joints(gradient, x, lower, upper, free).astype(normal.dtype)
    masked = normal * keep[:, :, None] * keep[:, None, :]
    return spd_solve(masked, gradient * keep, lam) * keep
