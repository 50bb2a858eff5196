"""Batched gradient-based inverse kinematics in JAX: Levenberg–Marquardt with restarts.

``solve_ik`` checks its inputs, buckets and pads the batch, picks a kernel (single concrete
target: the packed latency path; batches; sharded batches) and packages the result. The
numerics live in the least-squares core it shares with trajectory optimisation:

- `solvers._residuals`: the targets' residuals (`solvers._targets`, one formula per
  kind) and their analytic Jacobians on the joints the system solves for;
- `solvers._lm`: the projected LM loop on ``M`` slots;
- `solvers._restarts`: the seeds and restart passes (random starts drawn from a key
  folded with each target's own coordinates, so a target's result does not depend on the
  batch it is solved in: single, batched and chunked solves agree);
- `solvers._implicit`: the derivative of the solution in the targets (implicit function
  theorem), for ``jax.jacfwd``/``jacrev``/``grad``.

On a model whose configuration space is not Rⁿ (spherical, floating, planar joints) the LM
unknowns are velocities and the steps go through ``model.integrate``
(`solvers._configuration.TangentSteps`); on an all-Rⁿ model nothing of it is traced.

The LM systems leave out the joints that move no target (a joint moves a target iff it is on
the path from the base to the target's link) and the locked joints: those keep their start
values (locked: their values; the others: ``rest`` when given, else ``q0``). A single target
(batch ``()``, concrete values) first runs the first pass alone on its own slots and the
restart kernel only if it missed.
"""

import dataclasses
import functools
import math
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import batching
from solvers import _implicit, _lm, _residuals
from solvers import _restarts as _restarts_module
from solvers._configuration import TangentSteps, space_of
from solvers._lm import take_rows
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

DEFAULT_MAX_ITERATIONS = 30
"""LM iterations per start when ``IKOptions.max_iterations`` is ``None``."""
DONE_FRACTION = 0.5
"""A start stops once its errors are within this fraction of the tolerances (the final
``converged`` verdict is the FK check against the tolerances themselves)."""
COUPLED_MISS = 0.5
"""With a floating joint (which moves every target) and several targets, a restart redraws
the joints of the targets whose error (in units of its tolerance) is at least this fraction of
the worst target's; the others' misses are the floating joint sharing the worst one's error
among all targets, and their joints keep their best values. (The G1 with a floating base,
four pose targets: the restarts' CPU time 4.0 s -> 3.0 s, 100 % converged; a start that
meets every target is done either way.)"""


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
        q0: initial joint values ``(nq,)`` or ``(*batch, nq)`` (``model.q_names``; ``nq ==
            dof`` unless the model has spherical, floating or planar joints, whose steps are
            taken in the tangent space: ``q ⊕ -dq`` through ``model.integrate``); default:
            the middle of the joint limits (``neutral()`` values for the joints that are not
            one number). Among converged starts, the solution nearest ``q0`` is returned.
        options: [`solvers.IKOptions`][]; ``overrides`` change single fields
            (``solve_ik(chain, target, num_seeds=4)``); ``initial_damping`` is ``damping``.

    Returns an [`IKSolution`][] batched like the targets (an empty batch gives empty
    fields). Joints that move no target keep their start values (``rest`` when given, else
    ``q0``): they are not unknowns of the LM systems. The solution is differentiable w.r.t. the
    targets (``jax.jacfwd``/``jacrev``/``grad``: the implicit derivative ``dq = -J⁺ (∂r/∂p)
    dp``, `solvers._implicit`). Non-finite targets or ``q0`` raise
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
    from solvers._collision import solve_with_collision, split_collision

    targets, avoid = split_collision(targets)
    if avoid is not None:  # CollisionAvoidance: the two-stage solve of solvers/_collision.py
        return solve_with_collision(model, targets, avoid, q0, options, solve_ik)
    problem = make_problem(model, targets)
    check_target_values(problem)
    q0 = check_start(model, q0, problem.batch)
    mask, locked = locked_values(model, options)
    rest = rest_values(model, options)
    tolerances = options.tolerances(problem.dtype)
    if 0 in problem.batch:  # nothing to solve: empty fields, as FK of an empty batch
        return empty_solution(problem, tolerances)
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
        rest if rest is not None else _zeros(space_of(model).nq),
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
    dof = space_of(static.model).nq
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
    dof, n_targets = space_of(static.model).nq, len(static.specs)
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
    dof, n_targets = space_of(static.model).nq, len(static.specs)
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
    locked_mask = np.array(static.locked, bool)
    unsolved = ~solved_coordinates(static)
    idle = unsolved & ~locked_mask  # moves no target: rest when given, else q0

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
        q0 = jnp.where(locked_mask, locked, q0)
        if static.has_rest and idle.any():
            q0 = jnp.where(idle, rest, q0)
        q0 = limits.apply(q0)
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
        # The iterations see no tangents; the solution's derivative in the targets is the
        # implicit one (solvers._implicit), attached after them.
        targets = parameters
        parameters, q0, scalars, locked, rest = jax.lax.stop_gradient(
            (parameters, q0, scalars, locked, rest)
        )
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
        q, poses = _implicit_solution(static, limits, q.dtype)(targets, q, poses)
        parameters = targets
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


def uses_dense_systems(static: _Static) -> bool:
    """Whether the LM systems of ``static`` are solved on dense arrays
    (`solvers._lm.UNROLLED_MAX`)."""
    return lm_system(static).dense


@functools.lru_cache(maxsize=64)
def solved_columns(static: _Static) -> tuple[int, ...]:
    """The joints the LM systems of ``static`` solve for: those that move a target and are
    not locked (`solvers._residuals.solved_columns`)."""
    return _residuals.solved_columns(static.model, static.specs, static.locked)


@functools.lru_cache(maxsize=64)
def solved_coordinates(static: _Static) -> np.ndarray:
    """bool ``(nq,)``: the numbers of ``q`` of the joints the LM systems solve for."""
    return _residuals.solved_coordinates(static.model, static.specs, static.locked)


def tangent_steps(static: _Static, limits: JointLimits, dtype: Any, rest: Any) -> Any:
    """`solvers._configuration.TangentSteps` of ``static``'s LM systems where the model's
    configuration space is not Rⁿ; ``None`` where it is (``q - dq``: nothing else traced)."""
    if space_of(static.model).vector:
        return None
    return TangentSteps(
        static.model, solved_columns(static), limits, dtype, rest if static.has_rest else None
    )


@functools.lru_cache(maxsize=64)
def lm_system(static: _Static) -> _lm.LMSystem:
    """The static shape of ``static``'s LM problems."""
    return _lm.LMSystem(
        n_rows=_residuals.residual_size(static.specs),
        columns=solved_columns(static),
        dof=space_of(static.model).nq,
        has_rest=static.has_rest,
        n_flags=len(static.specs),
    )


def _ik_lm(
    static: _Static,
    limits: JointLimits,
    parameters: jax.Array,
    scalars: jax.Array,
    max_iterations: jax.Array,
    rest: jax.Array,
) -> Any:
    """The ``lm`` of `solvers._restarts.multistart` for the targets ``parameters``
    ``(B, n_targets, 7)``: LM on the slots' starts, done when every target is within
    `DONE_FRACTION` of its tolerances, keeping the target links' poses."""
    system = lm_system(static)
    floating = space_of(static.model).floating & solved_coordinates(static)
    coupled = len(static.specs) > 1 and bool(floating.any())  # see COUPLED_MISS
    position_stop = DONE_FRACTION * scalars[0]
    rotation_stop = DONE_FRACTION * scalars[1]

    def lm(
        rows: jax.Array | None,
        start: jax.Array,
        group: jax.Array,
        slot_valid: jax.Array,
        segments: int,
    ) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array, Any]:
        targets = parameters if rows is None else parameters[rows]

        def evaluate(q: jax.Array) -> tuple[Any, Any, jax.Array, Any]:
            residual, jacobian, errors, poses = _residuals.task_rows(
                static.model, static.specs, system.columns, targets, q
            )
            flags = (errors[:, 0] <= position_stop) & (errors[:, 1] <= rotation_stop)
            if coupled:  # a target missed by far less than the worst one is not redrawn
                scaled = jnp.maximum(errors[:, 0] / position_stop, errors[:, 1] / rotation_stop)
                flags = flags | (scaled < COUPLED_MISS * jnp.max(scaled, axis=0))
            return residual, jacobian, flags, poses

        slots = start.shape[0]
        aux0 = tuple(gs.SE3.identity((slots,), start.dtype) for _ in static.specs)
        return _lm.levenberg_marquardt(
            system,
            evaluate,
            limits,
            start,
            group,
            slot_valid,
            scalars[2],
            scalars[3],
            max_iterations,
            rest,
            segments,
            aux0,
            space=tangent_steps(static, limits, start.dtype, rest),
        )

    return lm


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
    ``(B,)``) for ``(B, n_targets, 7)`` target parameters (`solvers._restarts.multistart`;
    locked joints and joints that move no target keep their ``q0`` values)."""
    size = q0.shape[0]
    schedule = (static.num_seeds, *static.restart_seeds)
    lm = _ik_lm(static, limits, parameters, scalars, max_iterations, rest)
    space = space_of(static.model)
    # A restart redraws the joints that move a target it still misses, except a floating
    # joint (it moves every target): it keeps its best placement so far.
    support = _residuals.target_support(static.model, static.specs) & ~space.floating
    # Random starts keep q0's locked joints, joints that move no target and floating positions.
    hold = ~solved_coordinates(static) | space.free_positions
    slots = max(size * schedule[0], *schedule)
    seeds = None if slots == 1 else _restarts_module.problem_seeds(key, parameters)
    aux_init = tuple(gs.SE3.identity((size,), q0.dtype) for _ in static.specs)
    return _restarts_module.multistart(
        schedule, lm, limits, q0, valid, seeds, support, hold, aux_init
    )


def _implicit_solution(static: _Static, limits: JointLimits, dtype: Any) -> Any:
    """`solvers._implicit.implicit_solution` of ``static``'s targets: the derivative of
    the returned joints (and link poses) in the targets' parameters ``(B, n_targets, 7)``."""
    model, specs = static.model, static.specs
    columns = solved_columns(static)

    def linearize(parameters: jax.Array, q: jax.Array, poses: Any) -> tuple[jax.Array, Any]:
        return _residuals.task_linearization(model, specs, columns, parameters, q)

    def data_tangent(parameters: jax.Array, q: Any, poses: Any, links: Any, dp: Any) -> Any:
        return _residuals.target_tangent(specs, poses, parameters, dp)

    def aux_tangent(parameters: Any, q: jax.Array, poses: Any, links: Any, dq: Any) -> Any:
        if links is None:  # no joint moves a target
            return jax.tree.map(jnp.zeros_like, poses)
        return _residuals.pose_tangents(poses, links, dq)

    lower, upper = limits.inward(dtype)
    space = tangent_steps(static, limits, dtype, None)
    return _implicit.implicit_solution(
        linearize, data_tangent, aux_tangent, columns, lower, upper, space=space
    )


__all__ = ["IKSolution", "solve_ik"]
