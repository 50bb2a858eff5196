"""Batched gradient-based inverse kinematics in JAX: Levenberg–Marquardt with restarts.

Residual: the targets' residuals stacked (`solvers._targets`, one formula per kind).
Its Jacobian: ``dr/dq = dr/dξ @ J`` with ``J`` the model's geometric Jacobian of the link
(``(v, ω)`` of the link origin in the base frame) and ``dr/dξ`` the derivative of the same
residual formula under that perturbation, ``T ↦ (exp(δω) R, t + δt)``, by forward-mode
autodiff. Each iteration solves ``(JᵀJ + λc I) dq = -Jᵀr`` (or its dual ``(JJᵀ + λc I) y = r``,
``dq = -Jᵀy``, when there are fewer residual rows than joints) on the joints the projected
step may move ([`movable_joints`][]: not those at a limit that the descent direction pushes
outwards), wraps and clips the step into the joint limits and keeps it if the cost fell
(λ shrinks) or rejects it (λ grows); ``c`` is the current cost.

Starts ("slots"): a fixed number ``M`` of LM problems run side by side in one
``lax.while_loop``. The first pass gives every target ``num_seeds`` starts (``q0``, then random
joint vectors within the limits); each further pass gives every target that is still
unconverged ``restart_seeds[p]`` starts, in rounds of ``M // restart_seeds[p]`` targets: its
best joints so far with the joints that move a target it still misses
([`target_support`][]) redrawn at random within the limits.
A target stops as soon as one of its starts converges; among the converged starts of a target
the one nearest ``q0`` is kept. Random starts are drawn from a key folded with the target's
own coordinates, so a target's result does not depend on the batch it is solved in (single,
batched and chunked solves agree). A single target (batch ``()``, concrete values) first runs
the first pass alone on its own slots and the restart kernel only if it missed.
"""

import dataclasses
import functools
import math
import time
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import batching
from solvers import _linalg, _targets
from solvers._options import IKOptions, resolve
from solvers._problem import (
    DEFAULT_KEY,
    IKSolution,
    JointLimits,
    Problem,
    build_solution,
    check_start,
    check_target_values,
    locked_values,
    make_problem,
    rest_values,
)
from solvers._targets import TargetSpec

DEFAULT_MAX_ITERATIONS = 30
"""LM iterations per start when ``IKOptions.max_iterations`` is ``None``."""
DONE_FRACTION = 0.5
"""A start stops once its errors are within this fraction of the tolerances (the final
``converged`` verdict is the FK check against the tolerances themselves)."""


def solve_ik(
    model: Any,
    targets: Any,
    q0: Any = None,
    *,
    options: IKOptions | None = None,
    **overrides: Any,
) -> IKSolution:
    """Joint values that bring the model's links to ``targets``, for every target of a batch.

    Args:
        model: a ``gs.KinematicChain`` (or any model with ``links``, ``pose(q, link)``,
            ``jacobian(q, link)``, ``pose_semantics(link)``, ``joint_names``, limits).
        targets: one target or a sequence of targets on different links — ``gs.Pose``,
            ``gs.Position``, ``gs.Orientation``, [`solvers.AxisTarget`][],
            [`solvers.Weighted`][] — each with the semantics of a link of the model w.r.t.
            its base (``model.pose_semantics(link)``); batched over the leading axes of their
            coordinates (broadcast against each other). Anything else raises
            ``SemanticError``/``TypeError`` here, before any numeric work.
        q0: initial joint values ``(dof,)`` or ``(*batch, dof)``; default: the middle of the
            joint limits. Among converged starts, the solution nearest ``q0`` is returned.
        options: [`solvers.IKOptions`][]; ``overrides`` change single fields
            (``solve_ik(chain, target, num_seeds=4)``); ``initial_damping`` is ``damping``.

    Returns an [`IKSolution`][] batched like the targets. Non-finite targets or ``q0`` raise
    ``ValueError`` eagerly; inside ``jit`` nothing raises (a NaN target ends unconverged).
    For one concrete target (batch ``()``, called outside any trace) the fields are NumPy
    arrays, unpacked from one kernel call (the latency path, `_solve_on_host`); a batch
    returns JAX arrays.

    Compiled once per model, targets' kinds and links, seeds schedule, locked-joint names,
    ``rest`` given or not, chunk size, dtype and *batch bucket*: batches are padded to the
    next of 1, 2, 3, 4, 6, 8, 12, 16, ... targets, so a new batch size within a bucket, new
    tolerances, damping, iteration counts, locked values, rest values or a new key compile
    nothing.
    """
    options = resolve(options, overrides)
    problem = make_problem(model, targets)
    check_target_values(problem)
    q0 = check_start(model, q0, problem.batch)
    mask, locked = locked_values(model, options)
    rest = rest_values(model, options)
    tolerances = options.tolerances(problem.dtype)
    iterations = options.max_iterations or DEFAULT_MAX_ITERATIONS
    key = DEFAULT_KEY if options.key is None else options.key
    static = _Static(
        model=model,
        specs=problem.specs,
        num_seeds=options.num_seeds,
        restart_seeds=options.restart_seeds,
        locked=mask,
        has_rest=rest is not None,
        chunk=options.chunk_size,
        single=problem.batch == (),
    )
    # Host values (float64); each path converts them to the targets' dtype.
    numbers = (
        key,
        np.array([*tolerances, options.damping, options.rest_weight], np.float64),
        np.int32(iterations),
        locked,
        rest if rest is not None else _zeros(len(model.joint_names)),
    )
    if problem.batch and batching.is_batch_sharded(problem.parameters):
        # Every device solves its own rows (restarts, buckets and all): no communication.
        if np.ndim(q0) > 1:
            q0 = batching.shard_like(jnp.asarray(q0), problem.parameters)
        return batching.over_batch_shards(_flat_solver(static), problem.parameters, q0, *numbers)
    if static.single and not _traced(problem.parameters, q0, key) and _top_level():
        return _solve_single(static, tolerances, problem.parameters, q0, *numbers)
    return _solve_flat(static, problem.parameters, q0, *numbers)


def _solve_single(static: "_Static", tolerances: tuple[float, float], *inputs: Any) -> IKSolution:
    """One concrete target: the first pass on its own slots, the restarts only if it missed
    (the same result as the full kernel's, whose restarts run only for a missed target)."""
    if static.restart_seeds:
        first = _solve_on_host(_first_pass(static), *inputs)
        position, rotation = first.position_error, first.rotation_error
        if position <= DONE_FRACTION * tolerances[0] and rotation <= DONE_FRACTION * tolerances[1]:
            return first
    return _solve_on_host(static, *inputs)


@functools.lru_cache(maxsize=16)
def _zeros(size: int) -> np.ndarray:
    zeros = np.zeros(size)
    zeros.setflags(write=False)
    return zeros


@functools.lru_cache(maxsize=64)
def _first_pass(static: "_Static") -> "_Static":
    """``static`` without its restart passes."""
    return dataclasses.replace(static, restart_seeds=())


def _traced(*values: Any) -> bool:
    return any(isinstance(x, jax.core.Tracer) for x in values)


@functools.lru_cache(maxsize=64)
def _flat_solver(static: "_Static") -> Any:
    """`_solve_flat` for ``static``, one function object per kernel (see
    ``geosem_jax.batching.over_batch_shards``)."""
    return functools.partial(_solve_flat, static)


def _solve_flat(
    static: "_Static",
    parameters: Any,
    q0: Any,
    key: Any,
    scalars: Any,
    iterations: Any,
    locked: Any,
    rest: Any,
) -> IKSolution:
    """The kernel on targets ``(*batch, n_targets, 7)`` padded to their bucket, and unpadded."""
    batch = tuple(parameters.shape[:-2])
    dtype = parameters.dtype
    n = max(1, math.prod(batch))
    chunk = static.chunk
    size = padded_size(n) if chunk is None else chunk * padded_size(-(-n // chunk))
    traced = any(isinstance(x, jax.core.Tracer) for x in (parameters, q0, key))
    xp: Any = jnp if traced else np
    dof = len(static.model.joint_names)
    parameters = xp.reshape(xp.asarray(parameters), (n, len(static.specs), 7))
    starts = xp.reshape(xp.broadcast_to(xp.asarray(q0, dtype), (*batch, dof)), (n, dof))
    if size > n:  # pad with copies of the last target (never solved: see ``valid``)
        parameters = xp.concatenate([parameters, xp.repeat(parameters[-1:], size - n, 0)])
        starts = xp.concatenate([starts, xp.repeat(starts[-1:], size - n, 0)])
    solution = _kernel(static, not traced and _top_level())(
        parameters.astype(dtype),
        starts.astype(dtype),
        key,
        xp.asarray(scalars, dtype),
        iterations,
        np.int32(n),
        xp.asarray(locked, dtype),
        xp.asarray(rest, dtype),
    )
    if batch == (size,) or static.single:
        return solution
    return unpad(solution, n, batch)


POLL_SECONDS = 2e-3
"""How long `_solve_on_host` polls for its result before it blocks on it. A thread
that blocks and is woken by XLA's worker costs ~0.05–0.08 ms on a virtual machine (the idle
vCPU's wake-up), half the spray pose's whole solve; polling spends that time computing
nothing instead, holding the GIL (other Python threads wait at most this long; measurements:
``benchmarks/README.md``)."""


def _solve_on_host(
    static: "_Static",
    parameters: np.ndarray,
    q0: Any,
    key: Any,
    scalars: np.ndarray,
    iterations: np.ndarray,
    locked: np.ndarray,
    rest: np.ndarray,
) -> IKSolution:
    """One concrete target (batch ``()``) through the packed kernel (``_kernel(...,
    packed=True)``): its inputs in one array per dtype, its results in one float and one
    int32 array, unpacked here into an [`IKSolution`][] of NumPy arrays. (Each input and
    output of an XLA:CPU call costs microseconds; the unpacked kernel's 8 inputs and 9 outputs
    cost more than its LM iterations.)"""
    dtype = parameters.dtype
    floats = np.concatenate(
        [np.ravel(parameters), np.ravel(q0), scalars, locked, rest], dtype=dtype
    )
    kernel = _kernel(static, True, packed=True)
    float_results, int_results = kernel(floats, iterations, key)
    deadline = time.perf_counter() + POLL_SECONDS
    while not float_results.is_ready() and time.perf_counter() < deadline:
        pass
    return unpack_solution(_solution_layout(static, np.dtype(dtype)), float_results, int_results)


@functools.lru_cache(maxsize=64)
def _solution_layout(static: "_Static", dtype: np.dtype) -> tuple[Any, tuple[Any, ...]]:
    """Where [`pack_solution`][] puts each leaf of a single target's [`IKSolution`][]:
    its pytree structure and, per leaf, ``(packed in the int32 array, start, stop, shape,
    dtype)``."""
    dof, n_targets = len(static.model.joint_names), len(static.specs)
    floats = jax.ShapeDtypeStruct((n_targets * 7 + 4 + 3 * dof,), dtype)
    iterations = jax.ShapeDtypeStruct((), np.int32)
    key = jax.ShapeDtypeStruct(DEFAULT_KEY.shape, DEFAULT_KEY.dtype)
    shapes = jax.eval_shape(functools.partial(solve_packed_inputs, static), floats, iterations, key)
    leaves, tree = jax.tree_util.tree_flatten(shapes)
    places, ends = [], [0, 0]
    for leaf in leaves:
        packed_as_int = np.dtype(leaf.dtype) != dtype
        size = math.prod(leaf.shape)
        start, ends[packed_as_int] = ends[packed_as_int], ends[packed_as_int] + size
        places.append((packed_as_int, start, start + size, leaf.shape, np.dtype(leaf.dtype)))
    return tree, tuple(places)


def pack_solution(solution: IKSolution) -> tuple[jax.Array, jax.Array]:
    """The leaves of ``solution`` raveled into one array of its float dtype and one int32
    array (the bool and integer leaves), in leaf order; [`unpack_solution`][] inverts it."""
    leaves = jax.tree_util.tree_leaves(solution)
    dtype = solution.q.dtype
    floats = [jnp.ravel(x) for x in leaves if x.dtype == dtype]
    ints = [jnp.ravel(x).astype(jnp.int32) for x in leaves if x.dtype != dtype]
    return jnp.concatenate(floats), jnp.concatenate(ints)


def unpack_solution(layout: tuple[Any, tuple[Any, ...]], floats: Any, ints: Any) -> IKSolution:
    """The [`IKSolution`][] of ``layout`` (`_solution_layout`) from the arrays of
    [`pack_solution`][], as NumPy arrays (views of one host copy each)."""
    tree, places = layout
    arrays = (np.asarray(floats), np.asarray(ints))
    leaves = []
    for packed_as_int, start, stop, shape, dtype in places:
        leaf = arrays[packed_as_int][start:stop].reshape(shape)
        leaves.append(leaf if leaf.dtype == dtype else leaf.astype(dtype))
    return jax.tree_util.tree_unflatten(tree, leaves)


def padded_size(n: int) -> int:
    """The bucket of ``n`` targets: the next of 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, ..."""
    if n <= 2:
        return max(n, 1)
    power = 1 << (n - 1).bit_length()
    return 3 * power // 4 if 3 * power // 4 >= n else power


def unpad(solution: IKSolution, n: int, batch: tuple[int, ...]) -> IKSolution:
    """The first ``n`` entries of a padded solution, reshaped to ``batch`` (on the host for
    concrete results, put back in one transfer: no XLA computation to compile per batch
    size)."""
    leaves, tree = jax.tree_util.tree_flatten(solution)
    if any(isinstance(x, jax.core.Tracer) for x in leaves):
        cut = [jnp.reshape(x[:n], (*batch, *x.shape[1:])) for x in leaves]
    elif all(x.shape[0] == n for x in leaves):  # nothing to cut: a reshape on the device
        cut = [x.reshape((*batch, *x.shape[1:])) for x in leaves]
    else:
        cut = jax.device_put([np.asarray(x)[:n].reshape((*batch, *x.shape[1:])) for x in leaves])
    return jax.tree_util.tree_unflatten(tree, cut)


@dataclasses.dataclass(frozen=True)
class _Static:
    """Everything a kernel is compiled for (besides the shapes and dtypes of its inputs)."""

    model: Any
    specs: tuple[TargetSpec, ...]
    num_seeds: int
    restart_seeds: tuple[int, ...]
    locked: tuple[bool, ...]
    has_rest: bool
    chunk: int | None
    single: bool
    """One target (batch ``()``): the kernel returns its result unbatched."""


def _top_level() -> bool:
    """Whether JAX traces nothing around this call (then a kernel may carry its own compile
    options; JAX refuses them on a jit nested in another trace). Read from JAX's private
    trace state; without it, ``False`` (XLA's default options)."""
    return _trace_state_clean is not None and bool(_trace_state_clean())


_trace_state_clean: Any
try:
    from jax._src.core import trace_state_clean as _trace_state_clean
except ImportError:  # a JAX without it: never "top level"
    _trace_state_clean = None


@functools.lru_cache(maxsize=64)
def _kernel(static: _Static, top_level: bool, packed: bool = False) -> Any:
    """The jitted solver for ``static``; with [`compiler_options`][] when ``top_level``.

    ``packed``: the kernel of one target (``static.single``) on the packed inputs of
    [`solve_packed_inputs`][], returning [`pack_solution`][]'s two arrays
    (`_solve_on_host`)."""
    if packed:

        def function(floats: jax.Array, max_iterations: jax.Array, key: jax.Array) -> Any:
            return pack_solution(solve_packed_inputs(static, floats, max_iterations, key))

    else:
        function = _solver(static)
    # The dense kernels compile no faster with the options and run slower (benchmarks/README).
    options = compiler_options() if top_level and not uses_dense_systems(static) else None
    return jax.jit(function, compiler_options=options)


def solve_packed_inputs(
    static: _Static, floats: jax.Array, max_iterations: jax.Array, key: jax.Array
) -> IKSolution:
    """`_solver` of one target (``static.single``) on the packed float input of
    `_solve_on_host`: the target parameters ``(n_targets * 7)``, ``q0``, the four
    scalars, the locked and the rest values, in that order."""
    dof, n_targets = len(static.model.joint_names), len(static.specs)
    parameters, q0, scalars, locked, rest = jnp.split(
        floats, np.cumsum([n_targets * 7, dof, 4, dof])
    )
    return _solver(static)(
        parameters.reshape(1, n_targets, 7),
        q0[None],
        key,
        scalars,
        max_iterations,
        np.int32(1),
        locked,
        rest,
    )


@functools.lru_cache(maxsize=64)
def _solver(static: _Static) -> Any:
    """The solver function of ``static`` (traced by `_kernel`): ``(parameters (B,
    n_targets, 7), q0 (B, dof), key, scalars (4,), max_iterations, n, locked (dof,), rest
    (dof,)) -> IKSolution`` for the first ``n`` of ``B`` rows (unbatched when
    ``static.single``)."""
    model = static.model
    limits = JointLimits.of(model)
    free = np.logical_not(np.array(static.locked, bool))

    def solve_batch(
        parameters: jax.Array,
        q0: jax.Array,
        valid: jax.Array,
        key: jax.Array,
        scalars: jax.Array,
        max_iterations: jax.Array,
        locked: jax.Array,
        rest: jax.Array,
    ) -> tuple[jax.Array, jax.Array, tuple[gs.SE3, ...]]:
        q0 = limits.apply(jnp.where(free, q0, locked))
        return _restarts(static, limits, parameters, q0, valid, key, scalars, max_iterations, rest)

    def solve(
        parameters: jax.Array,
        q0: jax.Array,
        key: jax.Array,
        scalars: jax.Array,
        max_iterations: jax.Array,
        n: jax.Array,
        locked: jax.Array,
        rest: jax.Array,
    ) -> IKSolution:
        size, dof = q0.shape
        valid = jnp.arange(size) < n
        common = (key, scalars, max_iterations, locked, rest)
        if static.chunk is None:
            q, iterations, poses = solve_batch(parameters, q0, valid, *common)
        else:
            chunks = size // static.chunk

            def one(xs: tuple[jax.Array, ...]) -> tuple[Any, ...]:
                return solve_batch(xs[0], xs[1], xs[2], *common)

            q, iterations, poses = jax.lax.map(
                one,
                (
                    parameters.reshape(chunks, static.chunk, *parameters.shape[1:]),
                    q0.reshape(chunks, static.chunk, dof),
                    valid.reshape(chunks, static.chunk),
                ),
            )
            q, iterations = q.reshape(size, dof), iterations.reshape(size)
            poses = jax.tree.map(lambda x: x.reshape(size, *x.shape[2:]), poses)
        if static.single:
            parameters, q, iterations = parameters[0], q[0], iterations[0]
            poses = take_rows(poses, 0)
        batch = () if static.single else (size,)
        problem = Problem(model, static.specs, parameters, batch, parameters.dtype)
        # The links' poses at q are those the iterations evaluated q by (its FK check).
        return build_solution(problem, q, iterations, (scalars[0], scalars[1]), poses)

    return solve


CPU_COMPILER_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
"""XLA options of the unrolled solver kernels (arms) on CPU: the elemental loop emitter
instead of the newer fusion emitters. Those LM kernels are hundreds of small loop fusions;
with these options they compile in about 0.6x the time and a single solve runs faster
(measurements: ``benchmarks/README.md``)."""


@functools.lru_cache(maxsize=1)
def compiler_options() -> dict[str, Any] | None:
    """[`CPU_COMPILER_OPTIONS`][] when JAX's default backend is the CPU and its XLA knows
    them (probed once by compiling a one-op program), else ``None`` (XLA's defaults)."""
    if jax.default_backend() != "cpu":
        return None
    try:
        jax.jit(lambda x: x + 1).lower(np.float32(0)).compile(dict(CPU_COMPILER_OPTIONS))
    except Exception:  # an XLA without the option: "No such compile option"
        return None
    return dict(CPU_COMPILER_OPTIONS)


def _hash32(x: jax.Array) -> jax.Array:
    """A 32-bit integer hash (``lowbias32``, C. Wellons): a counter-based random source that
    XLA fuses into one elementwise kernel (threefry runs several small loops per call)."""
    x = x ^ (x >> 16)
    x = x * jnp.uint32(0x7FEB352D)
    x = x ^ (x >> 15)
    x = x * jnp.uint32(0x846CA68B)
    return x ^ (x >> 16)


def _target_keys(key: jax.Array, parameters: jax.Array) -> jax.Array:
    """One 32-bit seed per target from ``key`` and the bits of the target's coordinates."""
    bits = jax.lax.bitcast_convert_type(parameters.astype(jnp.float32), jnp.uint32)
    bits = bits.reshape(bits.shape[0], -1)
    key = jnp.asarray(key, jnp.uint32).reshape(-1)
    seed = _hash32(key[0] ^ _hash32(key[-1] + jnp.uint32(0x9E3779B9)))
    for i in range(bits.shape[1]):
        seed = _hash32(seed ^ bits[:, i])
    return seed


def _random_starts(
    limits: JointLimits, seeds: jax.Array, counter: jax.Array, dtype: Any
) -> jax.Array:
    """Joint vectors uniform within the limits (±π where unbounded), ``(M, dof)``, a
    deterministic function of each slot's target seed and ``counter``."""
    low = np.where(np.isfinite(limits.lower), limits.lower, -np.pi)
    high = np.where(np.isfinite(limits.upper), limits.upper, np.pi)
    joint = jnp.arange(len(low), dtype=jnp.uint32)
    bits = _hash32(_hash32(seeds ^ _hash32(counter.astype(jnp.uint32)))[:, None] ^ joint)
    unit = (bits >> 8).astype(dtype) * (1.0 / (1 << 24))
    return jnp.asarray(low, dtype) + jnp.asarray(high - low, dtype) * unit


def _restarts(
    static: _Static,
    limits: JointLimits,
    parameters: jax.Array,
    q0: jax.Array,
    valid: jax.Array,
    key: jax.Array,
    scalars: jax.Array,
    max_iterations: jax.Array,
    rest: jax.Array,
) -> tuple[jax.Array, jax.Array, tuple[gs.SE3, ...]]:
    """Best joints, their iteration counts and the target links' poses at them (batch
    ``(B,)``) for ``(B, n_targets, 7)`` target parameters."""
    size, dof = q0.shape
    dtype = q0.dtype
    schedule = (static.num_seeds, *static.restart_seeds)
    slots = max(size * static.num_seeds, *schedule)
    if slots == 1:  # one target, one start, no restarts: the pass loop would run LM once
        group = jnp.zeros(1, jnp.int32)
        q, each_done, cost, iterations, poses = _levenberg_marquardt(
            static, limits, parameters, q0, group, valid, scalars, max_iterations, rest, 1
        )
        # Not kept (a NaN or infinite cost): q is the evaluated start, q0 within the limits.
        kept = valid & (jnp.all(each_done, axis=0) | (cost < jnp.inf))
        return q, jnp.where(kept, iterations, -1), poses
    schedule_array = jnp.asarray(schedule, jnp.int32)
    target_keys = _target_keys(key, parameters)
    slot_index = jnp.arange(slots)
    support = jnp.asarray(target_support(static.model, static.specs))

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
            best_poses,
        ) = state
        seeds = schedule_array[pass_index]
        per_round = slots // seeds
        rank = jnp.cumsum(pending) - 1
        selected = pending & (rank < per_round)
        order = jnp.nonzero(selected, size=size, fill_value=size)[0]
        j, seed = slot_index // seeds, slot_index % seeds
        group = jnp.where(j < per_round, order[jnp.minimum(j, size - 1)], size)
        slot_valid = group < size
        safe = jnp.minimum(group, size - 1)
        random = _random_starts(limits, target_keys[safe], pass_index * 4096 + seed, dtype)
        # Restarts keep the best joints so far except those that move a target it missed.
        redraw = jnp.any(failing[safe][:, :, None] & support, axis=1) | (pass_index == 0)
        start = jnp.where(redraw, random, best_q[safe])
        use_q0 = (pass_index == 0) & (seed == 0)
        start = jnp.where(use_q0[:, None], q0[safe], start)
        start = jnp.where(jnp.asarray(static.locked), q0[safe], start)
        q, each_done, cost, iterations, poses = _levenberg_marquardt(
            static,
            limits,
            parameters[safe],
            start,
            group,
            slot_valid,
            scalars,
            max_iterations,
            rest,
            size + 1,
        )
        done = jnp.all(each_done, axis=0)
        # Per target: the converged start nearest q0, else the one of least cost.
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
        # Nothing kept in the first pass (a NaN cost in every start): the target's first
        # start, which evaluated q0 (its q and poses; no iterations are credited).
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
        best_q, best_poses = select_rows(
            better | fallback, take_rows((q, poses), winner), (best_q, best_poses)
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
            best_poses,
        )

    state = (
        jnp.int32(0),
        valid,
        q0,
        jnp.zeros(size, bool),
        jnp.full(size, jnp.inf, dtype),
        jnp.full(size, -1, jnp.int32),
        jnp.ones((size, len(static.specs)), bool),
        tuple(gs.SE3.identity((size,), dtype) for _ in static.specs),
    )
    state = jax.lax.while_loop(cond, body, state)
    return state[2], state[5], state[7]


@functools.lru_cache(maxsize=64)
def target_support(model: Any, specs: tuple[TargetSpec, ...]) -> np.ndarray:
    """Which joints move each target's link, ``(n_targets, dof)`` bool: the joints of the
    link's path for a tree (``model.chain(link)``, mimic masters included); every joint of a
    chain."""
    names = tuple(model.joint_names)
    if not hasattr(model, "chain"):
        return np.ones((len(specs), len(names)), bool)
    return np.array(
        [[name in set(model.chain(spec.link).joint_names) for name in names] for spec in specs]
    )


def _pose_and_jacobian(model: Any, q: jax.Array, link: str) -> tuple[gs.Pose, Any]:
    if hasattr(model, "pose_and_jacobian"):
        return model.pose_and_jacobian(q, link)
    return model.pose(q, link), model.jacobian(q, link)


def _cross(a: Sequence[Any], b: Sequence[Any]) -> list[Any]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def task_jacobian(
    spec: TargetSpec, achieved: gs.SE3, residual: Sequence[Any], jacobian: _linalg.Matrix
) -> _linalg.Matrix:
    """``dr/dq`` (``m x dof`` components) of ``spec``'s residual ``r`` at the link pose.

    ``jacobian`` is the link's geometric Jacobian (``(v, ω)`` rows, base frame); ``dr/dq =
    dr/dξ @ J`` for the perturbation ``T ↦ (exp(δω) R, t + δt)``: position ``[I 0]``; axis
    ``[I 0; 0 -[R a]×]``; orientation ``J_r(e)⁻¹ Rᵀ`` on the ``ω`` rows; pose ``J_r(e)⁻¹
    diag(Rᵀ, Rᵀ)``, with ``J_r(e)⁻¹ ≈ I + ad(e)/2`` (exact to first order in ``e``, which keeps
    Gauss–Newton's quadratic convergence near the solution).
    """
    dof = len(jacobian[0])
    linear, angular = jacobian[:3], jacobian[3:]
    if spec.kind == "position":
        return [list(row) for row in linear]
    rotation = _linalg.unstack_matrix(achieved.rotation().as_matrix())

    def columns(rows: _linalg.Matrix) -> list[list[Any]]:  # the dof columns of a 3-row block
        return [[rows[i][c] for i in range(3)] for c in range(dof)]

    def body(rows: _linalg.Matrix) -> list[list[Any]]:  # columns of R^T @ rows
        return [
            [sum(rotation[k][i] * rows[k][c] for k in range(3)) for i in range(3)]
            for c in range(dof)
        ]

    if spec.kind == "axis":
        assert spec.axis is not None
        direction = [sum(rotation[i][k] * spec.axis[k] for k in range(3)) for i in range(3)]
        turned = [_cross(w, direction) for w in columns(angular)]  # d(R a) = δω × (R a)
        return [list(row) for row in linear] + [
            [turned[c][i] for c in range(dof)] for i in range(3)
        ]
    if spec.kind == "orientation":
        e = residual[:3]
        out = [[b[i] + 0.5 * x for i, x in enumerate(_cross(e, b))] for b in body(angular)]
        return [[out[c][i] for c in range(dof)] for i in range(3)]
    v_e, w_e = residual[:3], residual[3:]
    out = []
    for a, b in zip(body(linear), body(angular), strict=True):
        wa, vb, wb = _cross(w_e, a), _cross(v_e, b), _cross(w_e, b)
        out.append(
            [a[i] + 0.5 * (wa[i] + vb[i]) for i in range(3)]
            + [b[i] + 0.5 * wb[i] for i in range(3)]
        )
    return [[out[c][i] for c in range(dof)] for i in range(6)]


def task_rows(
    static: _Static, parameters: jax.Array, q: jax.Array
) -> tuple[list[jax.Array], list[jax.Array], jax.Array, tuple[gs.SE3, ...]]:
    """The targets' weighted residuals and the rows of their Jacobian at ``q`` ``(M, dof)``:
    residual rows ``(M,)`` and ``dr/dq`` rows ``(dof, M)`` (the locked joints' entries zero),
    in target order; each target's ``(position, rotation)`` errors, shape ``(n_targets, 2,
    M)``, and each target link's pose (batch ``(M,)``).

    [`task_jacobian`][] is applied to the link Jacobian's six rows at once: each entry of
    its one "column" is a whole row ``(dof, M)``, which the per-slot components ``(M,)``
    broadcast against (about a quarter fewer XLA kernels than per-entry components).
    """
    residual: list[jax.Array] = []
    jacobian: list[jax.Array] = []
    errors = []
    poses = []
    free = np.logical_not(np.array(static.locked, bool)).astype(q.dtype)[:, None]
    for k, spec in enumerate(static.specs):
        pose, link_jacobian = _pose_and_jacobian(static.model, q, spec.link)
        achieved = pose.coordinates
        target = gs.SE3.from_parameters(parameters[:, k])
        r = _targets.residual(spec, achieved, target)
        r_components = [r[:, i] for i in range(r.shape[-1])]
        link_rows = [[row.T] for row in jnp.unstack(link_jacobian.matrix, axis=-2)]
        rows = task_jacobian(spec, achieved, r_components, link_rows)
        residual.extend(spec.weight * r_i for r_i in r_components)
        jacobian.extend(spec.weight * row[0] * free for row in rows)
        p_error, r_error = _targets.errors(spec, achieved, target)
        errors.append(jnp.stack([p_error, r_error]))
        poses.append(achieved)
    return residual, jacobian, jnp.stack(errors), tuple(poses)


UNROLLED_MAX = 8
"""Systems up to this size (``min(rows, dof)``) are solved on unrolled components; larger
ones (trees, several targets) on dense ``(M, n, n)`` arrays by ``jnp.linalg.solve``, whose
compile time does not grow with the size."""


def uses_dense_systems(static: _Static) -> bool:
    """Whether the LM systems of ``static`` are solved on dense arrays ([`UNROLLED_MAX`][])."""
    n_rows = sum(_targets.RESIDUAL_SIZE[s.kind] for s in static.specs)
    return min(n_rows, len(static.model.joint_names)) > UNROLLED_MAX


def _dense_step(
    system: jax.Array,
    q: jax.Array,
    lam: jax.Array,
    weight: Any,
    rest: jax.Array,
    movable: Any,
    primal: bool,
    has_rest: bool,
) -> jax.Array:
    """The LM step of a dense system ``(M, m, 1 + dof)`` (residual, then Jacobian columns)
    on the joints ``movable`` ``(M, dof)`` (the others' columns are removed):
    ``(JᵀJ + (λ + w) I) dq = Jᵀr + w (q - rest)`` (primal), or ``dq = Jᵀ (JJᵀ + λ I)⁻¹ r``
    (dual: fewer rows than joints, no rest)."""
    r, jac = system[..., 0], system[..., 1:] * movable[:, None, :]
    if primal:
        normal = jnp.einsum("mic,mid->mcd", jac, jac)
        gradient = jnp.einsum("mic,mi->mc", jac, r)
        if has_rest:
            gradient = gradient + weight * (q - rest) * movable
        return _spd_solve(normal, gradient, lam + weight)
    gram = jnp.einsum("mic,mjc->mij", jac, jac)
    return jnp.einsum("mic,mi->mc", jac, _spd_solve(gram, r, lam))


def _spd_solve(a: jax.Array, b: jax.Array, damping: jax.Array) -> jax.Array:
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
    """The joints a projected LM step may move, ``(M, dof)``: the free ones, less those at a
    limit whose descent direction ``-gradient`` points out of the range (the active set of
    Bertsekas' projected Newton method, 1982): their columns leave the system, so the other
    joints take up the task instead of a step that clipping at the limit would spoil."""
    outward = ((q <= lower) & (gradient > 0)) | ((q >= upper) & (gradient < 0))
    return jnp.asarray(free) & ~outward


def _levenberg_marquardt(
    static: _Static,
    limits: JointLimits,
    parameters: jax.Array,
    q_start: jax.Array,
    group: jax.Array,
    slot_valid: jax.Array,
    scalars: jax.Array,
    max_iterations: jax.Array,
    rest: jax.Array,
    segments: int,
) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array, tuple[gs.SE3, ...]]:
    """LM on ``(M, dof)`` starts; the best iterates, their done flags per target
    ``(n_targets, M)``, task costs, iterations and the target links' poses at the best
    iterates (the forward kinematics the iterations evaluated them by).

    ``group`` maps each start to its target (``B`` for an unused slot): a start stops once any
    start of its target is done. The first evaluation (of the start itself) is always kept,
    so every best iterate is an evaluated one, also where the cost is NaN.
    """
    dtype = q_start.dtype
    m_slots, dof = q_start.shape
    free = np.logical_not(np.array(static.locked, bool))
    position_stop = DONE_FRACTION * scalars[0]
    rotation_stop = DONE_FRACTION * scalars[1]
    initial_damping, rest_weight = scalars[2], scalars[3]
    n_rows = sum(_targets.RESIDUAL_SIZE[s.kind] for s in static.specs)
    primal = static.has_rest or dof <= n_rows
    dense = uses_dense_systems(static)

    def evaluate(q: jax.Array) -> tuple[Any, ...]:
        """``(cost, system, each done, poses)``; the system (residual and Jacobian) as one
        array, the done flags per target ``(n_targets, M)``."""
        residual, jacobian, errors, poses = task_rows(static, parameters, q)
        cost = sum(e * e for e in residual)
        if dense:  # (M, m, 1 + dof)
            system = jnp.concatenate(
                [jnp.stack(residual, axis=-1)[..., None], jnp.stack(jacobian).transpose(2, 0, 1)],
                axis=-1,
            )
        else:
            system = jnp.concatenate([jnp.stack(residual), *jacobian])
        each = (errors[:, 0] <= position_stop) & (errors[:, 1] <= rotation_stop)
        return cost, system, each, poses

    lower, upper = limits.inward(dtype)

    def solve_step(system: jax.Array, q: jax.Array, lam: jax.Array, weight: Any) -> jax.Array:
        """The projected LM step ``dq`` (``q_next = clip(q - dq)``) from the best iterate's
        system, on the joints [`movable_joints`][] leaves free."""
        if dense:
            dense_gradient = jnp.einsum("mic,mi->mc", system[..., 1:], system[..., 0])
            if static.has_rest:
                dense_gradient = dense_gradient + weight * (q - rest)
            mask = movable_joints(dense_gradient, q, lower, upper, free).astype(dtype)
            return _dense_step(system, q, lam, weight, rest, mask, primal, static.has_rest)
        error = [system[i] for i in range(n_rows)]
        jac = [[system[n_rows + i * dof + j] for j in range(dof)] for i in range(n_rows)]
        gradient = _linalg.transpose_matvec(jac, error)
        if static.has_rest:
            gradient = [g + weight * (q[:, c] - rest[c]) for c, g in enumerate(gradient)]
        movable = movable_joints(jnp.stack(gradient, axis=-1), q, lower, upper, free)
        keep = [movable[:, c].astype(dtype) for c in range(dof)]
        jac = [[x * keep[c] for c, x in enumerate(row)] for row in jac]
        if primal:
            normal = _linalg.gram(jac, lam + weight)
            step = _linalg.cholesky_solve(
                normal, [g * k for g, k in zip(gradient, keep, strict=True)]
            )
        else:
            transposed = [list(column) for column in zip(*jac, strict=True)]
            dual = _linalg.cholesky_solve(_linalg.gram(transposed, lam), error)
            step = _linalg.transpose_matvec(jac, dual)
        step = [s if free[c] else jnp.zeros_like(s) for c, s in enumerate(step)]
        return jnp.stack(step, axis=-1)

    system_shape = (m_slots, n_rows, 1 + dof) if dense else (n_rows + n_rows * dof, m_slots)

    def group_done(done: jax.Array) -> jax.Array:
        # Slots are grouped contiguously by target (``group`` is non-decreasing).
        per_target = jax.ops.segment_max(
            done.astype(jnp.int32), group, segments, indices_are_sorted=True
        )
        return per_target[group] > 0

    q0 = limits.apply(q_start)
    state0 = (
        jnp.int32(0),
        q0,  # candidate
        q0,  # best
        jnp.full((m_slots,), jnp.inf, dtype),  # best task cost
        jnp.zeros((m_slots,), dtype),  # best |q - rest|^2
        jnp.zeros(system_shape, dtype),  # best residual and Jacobian
        jnp.zeros((len(static.specs), m_slots), bool),  # best is done, per target
        jnp.full((m_slots,), initial_damping, dtype),
        jnp.zeros((m_slots,), jnp.int32),
        slot_valid,  # active: valid, and no start of its target is done
        tuple(gs.SE3.identity((m_slots,), dtype) for _ in static.specs),  # poses of the best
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
            poses,
        ) = state
        weight = rest_weight * jnp.exp2(-it.astype(dtype)) if static.has_rest else 0.0
        cost_new, system_new, each_new, poses_new = evaluate(candidate)
        distance_new = jnp.sum((candidate - rest) ** 2, axis=1) if static.has_rest else 0.0
        total_new = cost_new + weight * distance_new
        accept = active & ((total_new < cost + weight * rest_distance) | (it == 0))
        poses = select_rows(accept, poses_new, poses)

        def keep(new: Any, old: Any) -> Any:
            return jnp.where(accept, new, old)

        q = jnp.where(accept[:, None], candidate, q)
        select = accept[:, None, None] if dense else accept
        packed = jnp.where(select, system_new, packed)
        cost = keep(cost_new, cost)
        if static.has_rest:
            rest_distance = keep(distance_new, rest_distance)
        done = jnp.where(accept, each_new, done)
        grow = jnp.where(accept, jnp.maximum(damping * 0.3, 1e-9), jnp.minimum(damping * 4.0, 1e9))
        damping = jnp.where(active & (it > 0), grow, damping)
        lam = damping * jnp.maximum(cost, 1e-12)
        candidate = limits.apply(q - solve_step(packed, q, lam, weight))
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
            poses,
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


__all__ = ["IKSolution", "solve_ik"]
