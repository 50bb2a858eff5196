"""Starts and restarts of the least-squares core: many LM problems per target, in fixed slots.

Part of the least-squares core (`solvers._residuals`, `solvers._lm`,
`solvers._implicit`). A fixed number ``M`` of LM problems ("slots") run side by side in
one ``lax.while_loop`` of `solvers._lm.levenberg_marquardt`. The first pass gives every
problem ``schedule[0]`` starts (``q0``, then random vectors within the limits); each further
pass ``p`` gives every problem that is still unconverged ``schedule[p]`` starts, in rounds of
``M // schedule[p]`` problems: its best variables so far with those that move a task it still
misses (``support``) redrawn at random within the limits. A problem stops as soon as one of
its starts converges; among the converged starts of a problem the one nearest ``q0`` is kept.

Internal API:

- `multistart` ``(schedule, lm, limits, q0, valid, seeds, support, hold, aux_init)``:
  ``lm(rows, start, group, slot_valid, segments)`` runs LM on starts ``(M, dof)`` of the
  problems ``rows`` ``(M,)`` (indices into the batch; ``None``: the slots are the problems)
  and returns ``(q, each_done (n_tasks, M), cost, iterations, aux)``; ``hold`` ``(dof,)``
  marks the variables every start keeps at ``q0`` (locked joints, joints that move no
  task). Returns the best ``q``, iterations (``-1``: none ran) and ``aux`` per problem.
- `problem_seeds` ``(key, parameters)``: one 32-bit seed per problem from the key and the
  bits of its data, so a problem's random starts do not depend on the batch it is solved in.
"""

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from solvers._lm import select_rows, take_rows
from solvers._problem import JointLimits


def _hash32(x: jax.Array) -> jax.Array:
    """A 32-bit integer hash (``lowbias32``, C. Wellons): a counter-based random source that
    XLA fuses into one elementwise kernel (threefry runs several small loops per call)."""
    x = x ^ (x >> 16)
    x = x * jnp.uint32(0x7FEB352D)
    x = x ^ (x >> 15)
    x = x * jnp.uint32(0x846CA68B)
    return x ^ (x >> 16)


def problem_seeds(key: jax.Array, parameters: jax.Array) -> jax.Array:
    """One 32-bit seed per problem (row of ``parameters``) from ``key`` and the bits of the
    problem's data."""
    bits = jax.lax.bitcast_convert_type(parameters.astype(jnp.float32), jnp.uint32)
    bits = bits.reshape(bits.shape[0], -1)
    key = jnp.asarray(key, jnp.uint32).reshape(-1)
    seed = _hash32(key[0] ^ _hash32(key[-1] + jnp.uint32(0x9E3779B9)))
    for i in range(bits.shape[1]):
        seed = _hash32(seed ^ bits[:, i])
    return seed


def random_starts(
    limits: JointLimits, seeds: jax.Array, counter: jax.Array, dtype: Any
) -> jax.Array:
    """Joint vectors uniform within the limits (±π where unbounded), ``(M, dof)``, a
    deterministic function of each slot's problem seed and ``counter``; quaternions
    (``limits.quaternions``) uniform on the unit sphere (Haar-uniform rotations, Shoemake's
    construction from three of the uniform numbers)."""
    low = np.where(np.isfinite(limits.lower), limits.lower, -np.pi)
    high = np.where(np.isfinite(limits.upper), limits.upper, np.pi)
    joint = jnp.arange(len(low), dtype=jnp.uint32)
    bits = _hash32(_hash32(seeds ^ _hash32(counter.astype(jnp.uint32)))[:, None] ^ joint)
    unit = (bits >> 8).astype(dtype) * (1.0 / (1 << 24))
    q = jnp.asarray(low, dtype) + jnp.asarray(high - low, dtype) * unit
    for start in limits.quaternions:
        u1, u2, u3 = unit[:, start], unit[:, start + 1], unit[:, start + 2]
        a, b = jnp.sqrt(1.0 - u1), jnp.sqrt(u1)
        turn2, turn3 = 2 * np.pi * u2, 2 * np.pi * u3
        quaternion = [
            b * jnp.cos(turn3),
            a * jnp.sin(turn2),
            a * jnp.cos(turn2),
            b * jnp.sin(turn3),
        ]
        q = q.at[:, start : start + 4].set(jnp.stack(quaternion, axis=-1))
    return q


LM = Callable[..., tuple[jax.Array, jax.Array, jax.Array, jax.Array, Any]]


def multistart(
    schedule: tuple[int, ...],
    lm: LM,
    limits: JointLimits,
    q0: jax.Array,
    valid: jax.Array,
    seeds: jax.Array | None,
    support: np.ndarray,
    hold: np.ndarray,
    aux_init: Any,
) -> tuple[jax.Array, jax.Array, Any]:
    """Best ``q``, their iteration counts and ``aux`` (batch ``(B,)``) for ``B`` problems
    started at ``q0`` ``(B, dof)`` (see the module docstring)."""
    size, dof = q0.shape
    dtype = q0.dtype
    n_tasks = support.shape[0]
    slots = max(size * schedule[0], *schedule)
    if slots == 1:  # one problem, one start, no restarts: the pass loop would run LM once
        q, each_done, cost, iterations, aux = lm(None, q0, jnp.zeros(1, jnp.int32), valid, 1)
        # Not kept (a NaN or infinite cost): q is the evaluated start, q0 within the limits.
        kept = valid & (jnp.all(each_done, axis=0) | (cost < jnp.inf))
        return q, jnp.where(kept, iterations, -1), aux
    schedule_array = jnp.asarray(schedule, jnp.int32)
    slot_index = jnp.arange(slots)
    supports = jnp.asarray(support)
    held = jnp.asarray(hold)

    def cond(state: tuple[Any, ...]) -> jax.Array:
        pass_index, pending = state[0], state[1]
        return (pass_index < len(schedule)) & jnp.any(pending)

    def body(state: tuple[Any, ...]) -> tuple[Any, ...]:
        (
            pass_index,
            pending,
            best_q,
            best_converged,
            best_metric,
            best_iterations,
            failing,
            best_aux,
        ) = state
        starts_per = schedule_array[pass_index]
        per_round = slots // starts_per
        rank = jnp.cumsum(pending) - 1
        selected = pending & (rank < per_round)
        order = jnp.nonzero(selected, size=size, fill_value=size)[0]
        j, seed = slot_index // starts_per, slot_index % starts_per
        group = jnp.where(j < per_round, order[jnp.minimum(j, size - 1)], size)
        slot_valid = group < size
        safe = jnp.minimum(group, size - 1)
        assert seeds is not None
        random = random_starts(limits, seeds[safe], pass_index * 4096 + seed, dtype)
        # Restarts keep the best joints so far except those that move a task it missed.
        redraw = jnp.any(failing[safe][:, :, None] & supports, axis=1) | (pass_index == 0)
        start = jnp.where(redraw, random, best_q[safe])
        use_q0 = (pass_index == 0) & (seed == 0)
        start = jnp.where(use_q0[:, None], q0[safe], start)
        start = jnp.where(held, q0[safe], start)
        q, each_done, cost, iterations, aux = lm(safe, start, group, slot_valid, size + 1)
        done = jnp.all(each_done, axis=0)
        # Per problem: the converged start nearest q0, else the one of least cost.
        segments = size + 1
        distance = jnp.sum((q - q0[safe]) ** 2, axis=1)
        any_done = (
            jax.ops.segment_max(done.astype(jnp.int32), group, segments, indices_are_sorted=True)
            > 0
        )
        inf = jnp.asarray(jnp.inf, dtype)
        metric = jnp.where(any_done[group], jnp.where(done, distance, inf), cost)
        least = jax.ops.segment_min(
            jnp.where(slot_valid, metric, inf), group, segments, indices_are_sorted=True
        )
        wins = slot_valid & (metric == least[group])
        winner = jax.ops.segment_min(
            jnp.where(wins, slot_index, slots), group, segments, indices_are_sorted=True
        )[:size]
        has_winner = selected & (winner < slots)
        # Nothing kept in the first pass (a NaN cost in every start): the problem's first
        # start, which evaluated q0 (its q and aux; no iterations are credited).
        first = jax.ops.segment_min(
            jnp.where(slot_valid, slot_index, slots), group, segments, indices_are_sorted=True
        )[:size]
        winner = jnp.minimum(jnp.where(has_winner, winner, first), slots - 1)
        new_converged, new_metric = any_done[:size], least[:size]
        better = has_winner & (
            (new_converged & ~best_converged)
            | ((new_converged == best_converged) & (new_metric < best_metric))
        )
        fallback = selected & ~better & (pass_index == 0) & (first < slots)
        best_q, best_aux = select_rows(
            better | fallback, take_rows((q, aux), winner), (best_q, best_aux)
        )
        best_iterations = jnp.where(better, iterations[winner], best_iterations)
        best_metric = jnp.where(better, new_metric, best_metric)
        failing = jnp.where(better[:, None], ~each_done[:, winner].T, failing)
        best_converged = best_converged | (has_winner & new_converged)
        pending = pending & ~selected
        finished_pass = ~jnp.any(pending)
        pass_index = jnp.where(finished_pass, pass_index + 1, pass_index)
        pending = jnp.where(finished_pass, valid & ~best_converged, pending)
        return (
            pass_index,
            pending,
            best_q,
            best_converged,
            best_metric,
            best_iterations,
            failing,
            best_aux,
        )

    state = (
        jnp.int32(0),
        valid,
        q0,
        jnp.zeros(size, bool),
        jnp.full(size, jnp.inf, dtype),
        jnp.full(size, -1, jnp.int32),
        jnp.ones((size, n_tasks), bool),
        aux_init,
    )
    state = jax.lax.while_loop(cond, body, state)
    return state[2], state[5], state[7]
