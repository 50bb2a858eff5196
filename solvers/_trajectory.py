"""``solvers.solve_trajectory``: smooth, collision-free joint trajectories through targets.

A trajectory is ``num_steps`` configurations ``q_0 … q_{T-1}`` at the times ``t_k = k dt``,
``dt = duration / (T - 1)``; ``q_0`` is ``q_start`` (fixed), the others are the unknowns.
Its cost, a sum of squares on the least-squares core ``solve_ik`` uses (`solvers._residuals`
for the targets' rows, the `solvers._lm` loop):

- each target at its step (any ``solve_ik`` target; step ``None``: at every step), with the
  residuals and analytic Jacobians of ``solve_ik``;
- smoothness: ``w_v ∫|q̇|² + w_a ∫|q̈|² + w_j ∫|q⃛|²`` by finite differences (with
  ``rest_at_ends`` the robot is at rest before ``t_0`` and after ``t_{T-1}``);
- joint velocity limits (the URDF ``<limit velocity>``, `KinematicTree.velocity_limit`): a
  one-sided penalty on each step's ``|q_{k+1} - q_k| / dt`` above the limit;
- `CollisionAvoidance` (at every step, or at one): the one-sided penalty of ``solve_ik``;
- joint position limits: the projected step (every iterate is within them).

The normal equations are block-banded (per-step blocks from the targets and the distances,
finite differences coupling ``p + 1`` consecutive steps per joint): `solvers._banded` solves
them in ``O(T p² n³)``. The solve runs in two phases: *shape* (the smoothness at its weights),
then *polish* (the smoothness times ``polish_scale``) so that the targets are met to their
tolerances rather than traded against smoothness. The start trajectory goes through ``solve_ik``
solutions at the targets' steps (collision-aware with a `CollisionAvoidance`), linearly
in joint space; problems that end unconverged restart through a random via configuration
(``restarts`` passes). ``converged`` is decided afterwards from the returned joints: forward
kinematics against each target's tolerance, the distances at every checked step ``>= margin -
position_tolerance`` and every step's velocity within the limits.
"""

import dataclasses
import functools
import math
import numbers
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from solvers import _banded, _residuals, _targets
from solvers._collision import BUFFER, CollisionAvoidance, check_model
from solvers._configuration import check_vector_space
from solvers._lm import movable_joints, normal_equations_lm
from solvers._options import (
    IKOptions,
    _finite,
    _float_array,
    _integer,
    _key,
    _positive,
    filled_tolerances,
)
from solvers._problem import JointLimits
from solvers._targets import TargetSpec

__all__ = ["Trajectory", "TrajectoryOptions", "solve_trajectory"]

DONE_FRACTION = 0.5
"""The polish phase stops once every target is within this fraction of its tolerances (and
the distances and velocities are clear); the verdict is the check afterwards."""
VELOCITY_BUFFER = 1e-3
"""The velocity penalty aims this fraction below the limit (float32 rounding stays within)."""
VELOCITY_TOLERANCE = 1e-5
"""Relative excess over a velocity limit that ``converged`` still accepts (rounding)."""
STALL = 1e-4
"""A phase stops for a problem whose accepted step lowers its cost by less than this
fraction."""


@dataclasses.dataclass(frozen=True)
class TrajectoryOptions:
    """Options of [`solvers.solve_trajectory`][]; every field is checked on construction
    (``ValueError`` naming the field). ``options.replace(max_iterations=50)`` derives a
    variant.

    The weights are relative to the targets' squared residuals (metres², radians²) and the
    collision penalty's (metres²): the smoothness terms integrate over the duration
    (``w_v ∫|q̇|² dt`` in rad²/s …), the velocity penalty is in (rad/s)² s.
    """

    max_iterations: int = 30
    """LM iterations of the shape phase."""
    polish_iterations: int = 20
    """LM iterations of the polish phase."""
    velocity_weight: float = 1e-4
    """``w_v`` of ``∫|q̇|² dt``."""
    acceleration_weight: float = 1e-4
    """``w_a`` of ``∫|q̈|² dt``."""
    jerk_weight: float = 1e-7
    """``w_j`` of ``∫|q⃛|² dt`` (0: no jerk term, a narrower band)."""
    polish_scale: float = 1e-4
    """The smoothness weights' factor in the polish phase."""
    rest_at_ends: bool = True
    """The robot rests before the start and after the end (the finite differences see
    ``q_start`` before step 0 and the last step after it): the velocity eases in and out."""
    collision_weight: float = 10.0
    """Weight of the collision penalty (as `solve_ik`'s)."""
    velocity_limit_weight: float = 10.0
    """Weight of the velocity-limit penalty."""
    velocity_scale: float = 1.0
    """The fraction of each joint's velocity limit the trajectory may use."""
    collision_midpoints: bool = True
    """Keep the distances clear halfway between consecutive steps too (with a
    `CollisionAvoidance` at every step): a step cannot jump across a thin obstacle."""
    position_tolerance: float | None = None
    """Metres; ``None``: by the targets' dtype (as ``IKOptions``)."""
    rotation_tolerance: float | None = None
    """Radians; ``None``: by the targets' dtype."""
    damping: float = 1e-3
    """Initial LM damping, relative to the cost."""
    locked_joints: tuple[str, ...] = ()
    """Joints held at their ``q_start`` values at every step."""
    num_seeds: int = 8
    """Start trajectories scored per problem with a `CollisionAvoidance`: the joint-space
    line through the targets' IK solutions and ``num_seeds - 1`` bent through random via
    configurations; the solve starts from the one that collides least."""
    restarts: int = 2
    """Passes that restart the unconverged problems (from the least colliding of
    ``num_seeds`` new bent starts)."""
    key: Any = None
    """PRNG key of the restarts (``jax.random.PRNGKey(seed)``, ``jax.random.key(seed)`` or
    ``None``)."""
    ik_options: IKOptions | None = None
    """Options of the ``solve_ik`` calls that give the start trajectory (``None``: defaults)."""

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "max_iterations", _integer("max_iterations", self.max_iterations, 0))
        set_(self, "polish_iterations", _integer("polish_iterations", self.polish_iterations, 0))
        for name in (
            "velocity_weight",
            "acceleration_weight",
            "jerk_weight",
            "collision_weight",
            "velocity_limit_weight",
        ):
            set_(self, name, _positive(name, getattr(self, name), allow_zero=True))
        for name in ("polish_scale", "velocity_scale", "damping"):
            set_(self, name, _positive(name, getattr(self, name)))
        for name in ("position_tolerance", "rotation_tolerance"):
            if getattr(self, name) is not None:
                set_(self, name, _positive(name, getattr(self, name)))
        for name in ("rest_at_ends", "collision_midpoints"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
            set_(self, name, bool(getattr(self, name)))
        locked = self.locked_joints
        if isinstance(locked, str) or not isinstance(locked, Sequence):
            raise ValueError(f"locked_joints must be a sequence of joint names, got {locked!r}")
        if not all(isinstance(name, str) for name in locked):
            raise ValueError(f"locked_joints must be joint names (str), got {list(locked)!r}")
        set_(self, "locked_joints", tuple(locked))
        set_(self, "restarts", _integer("restarts", self.restarts, 0))
        set_(self, "num_seeds", _integer("num_seeds", self.num_seeds, 1))
        key = _key(self.key)
        set_(self, "key", None if key is None else tuple(int(k) for k in np.asarray(key)))
        if self.ik_options is not None and not isinstance(self.ik_options, IKOptions):
            raise ValueError(
                f"ik_options must be a solvers.IKOptions or None, got "
                f"{type(self.ik_options).__name__}"
            )

    def replace(self, **overrides: Any) -> "TrajectoryOptions":
        """A copy with some fields changed (validated like the constructor)."""
        return _resolve(self, overrides)

    def tolerances(self, dtype: Any) -> tuple[float, float]:
        """``(position, rotation)`` tolerances, defaults filled in for ``dtype``."""
        return filled_tolerances(self.position_tolerance, self.rotation_tolerance, dtype)


_FIELDS = {field.name for field in dataclasses.fields(TrajectoryOptions)}


def _resolve(options: TrajectoryOptions | None, overrides: dict[str, Any]) -> TrajectoryOptions:
    if options is None:
        options = TrajectoryOptions()
    elif not isinstance(options, TrajectoryOptions):
        raise TypeError(
            f"options must be a solvers.TrajectoryOptions, got {type(options).__name__}"
        )
    unknown = sorted(set(overrides) - _FIELDS)
    if unknown:
        raise TypeError(f"unknown trajectory options {unknown}; options are {sorted(_FIELDS)}")
    return dataclasses.replace(options, **overrides) if overrides else options


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Trajectory:
    """The result of [`solvers.solve_trajectory`][], batched like the problems.

    ``converged`` is decided from the returned joints, never from the solver's status: every
    target within its tolerance at its step (every step for step ``None``; forward
    kinematics), every checked distance ``>= margin - position_tolerance``, every step's
    velocity ``|q_{k+1} - q_k| / dt`` within the velocity limits (times ``velocity_scale``);
    the joint position limits hold at every step by construction.
    """

    times: Any
    """``(T,)``: ``k * duration / (T - 1)``."""
    q: Any
    """``(*batch, T, nq)``: the configurations; ``q[..., 0, :]`` is ``q_start``."""
    qdot: Any
    """``(*batch, T, nq)``: velocities by finite differences (central inside, one-sided at
    the ends; between steps the motion is ``(q_{k+1} - q_k) / dt``, which the limits bound, and
    these are averages of those)."""
    converged: Any
    """``batch``, bool (see the class)."""
    distances: Any
    """``(*batch, T, P)``: the signed distances of the `CollisionAvoidance`'s pairs at every
    step (``P = 0`` without one)."""
    target_position_errors: Any
    """``(*batch, n_targets)``: per target of ``waypoints`` (the `CollisionAvoidance` left
    out), in order, its position error at its step (the largest over the steps for step
    ``None``)."""
    target_rotation_errors: Any
    """``(*batch, n_targets)``: the same for the rotation errors."""
    max_velocity_ratio: Any
    """``batch``: the largest ``|q_{k+1} - q_k| / dt`` over the steps and joints, as a fraction
    of the joint's velocity limit (0 without limits)."""
    iterations: Any
    """``batch``, int32: LM iterations (both phases, the returned restart)."""


# -- inputs ----------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Static:
    """What a kernel is compiled for (besides the shapes and dtypes of its inputs)."""

    model: Any
    num_steps: int
    steps: tuple[int, ...]
    """The steps (1 .. T-1) with targets, increasing."""
    step_specs: tuple[tuple[TargetSpec, ...], ...]
    every_specs: tuple[TargetSpec, ...]
    collision: Any
    """``(collision model, world shapes)`` or ``None``."""
    collision_steps: tuple[bool, ...]
    """Per step 0 .. T-1: whether the distances are kept clear there."""
    free: tuple[bool, ...]
    band: int
    rest_at_ends: bool
    midpoints: bool
    """Whether the distances are also kept clear halfway between consecutive steps."""


def _check_model(model: Any) -> None:
    for name in ("links", "pose", "jacobian", "pose_semantics", "joint_names", "lower", "upper"):
        if not hasattr(model, name):
            raise TypeError(
                f"model must be a gs.KinematicChain or gs.KinematicTree (it has no {name!r}), "
                f"got {type(model).__name__}"
            )
    check_vector_space(model, "solvers.solve_trajectory")


def _check_steps(num_steps: Any, duration: Any) -> tuple[int, float]:
    if isinstance(num_steps, bool) or not isinstance(num_steps, numbers.Integral):
        raise ValueError(f"num_steps must be an integer >= 2, got {num_steps!r}")
    if int(num_steps) < 2:
        raise ValueError(
            f"num_steps must be an integer >= 2 (q_start and at least one more step), got "
            f"{num_steps!r}"
        )
    duration = _finite("duration", duration)
    if duration <= 0:
        raise ValueError(f"duration must be a finite number of seconds > 0, got {duration!r}")
    return int(num_steps), duration


def _parse_waypoints(
    waypoints: Any, num_steps: int
) -> tuple[list[tuple[int | None, Any]], tuple[int | None, CollisionAvoidance] | None]:
    """The ``(step, target)`` pairs (steps resolved to 1 .. T-1, or ``None``) and the
    `CollisionAvoidance` with its step."""
    if isinstance(waypoints, str | bytes) or not isinstance(waypoints, Sequence):
        raise TypeError(
            "waypoints must be a list of (step, target) pairs, e.g. [(-1, goal_pose), "
            f"(None, solvers.CollisionAvoidance(model, world))], got {type(waypoints).__name__}"
        )
    pairs: list[tuple[int | None, Any]] = []
    avoid = None
    for k, item in enumerate(waypoints):
        if not isinstance(item, tuple | list) or len(item) != 2:
            raise TypeError(
                f"waypoints[{k}] must be a (step, target) pair, got {type(item).__name__}"
            )
        step, target = item
        if step is not None:
            if isinstance(step, bool) or not isinstance(step, numbers.Integral):
                raise TypeError(
                    f"waypoints[{k}]: a step is an int (negative counts from the end) or None "
                    f"(every step), got {step!r}"
                )
            resolved = int(step) + num_steps if int(step) < 0 else int(step)
            if not 0 <= resolved < num_steps:
                raise ValueError(
                    f"waypoints[{k}]: step {step} is out of range for num_steps={num_steps} "
                    f"(steps 1 .. {num_steps - 1}, or -1 .. -{num_steps - 1} from the end)"
                )
            if resolved == 0:
                raise ValueError(
                    f"waypoints[{k}]: step {step} is step 0, q_start, which is fixed; put "
                    f"targets at steps 1 .. {num_steps - 1}"
                )
            step = resolved
        if isinstance(target, CollisionAvoidance):
            if avoid is not None:
                raise ValueError("give one CollisionAvoidance (one collision model, one world)")
            avoid = (step, target)
        else:
            pairs.append((step, target))
    if not pairs:
        raise ValueError(
            "waypoints hold no target to reach: give at least one (step, target), e.g. "
            "(-1, goal_pose)"
        )
    return pairs, avoid


def _joint_mask(model: Any, names: Sequence[str]) -> np.ndarray:
    joints = tuple(model.joint_names)
    unknown = sorted(set(names) - set(joints))
    if unknown:
        raise ValueError(f"locked_joints names {unknown}, not joints of the model: {list(joints)}")
    return np.array([name in names for name in joints], bool)


def _rebuild(model: Any, spec: TargetSpec, parameters: Any) -> Any:
    """A target object of ``spec`` at ``parameters`` ``(*batch, 7)`` (for ``solve_ik``)."""
    pose = gs.SE3.from_parameters(jnp.asarray(parameters))
    target: Any
    if spec.kind == "pose":
        target = gs.Pose(model.pose_semantics(spec.link), pose)
    elif spec.kind == "axis":
        assert spec.axis is not None
        target = _targets.AxisTarget(gs.Pose(model.pose_semantics(spec.link), pose), spec.axis)
    elif spec.kind == "position":
        semantics = _targets.link_semantics(model, spec.link, gs.Position)
        target = gs.Position(semantics, jnp.asarray(parameters)[..., 4:7])
    else:
        semantics = _targets.link_semantics(model, spec.link, gs.Orientation)
        target = gs.Orientation(semantics, pose.rotation())
    return target if spec.weight == 1.0 else _targets.Weighted(target, spec.weight)


# -- the smoothness terms ----------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def _stencils(num_steps: int, rest_at_ends: bool) -> tuple[np.ndarray, ...]:
    """The unit finite differences of order 1, 2, 3 as matrices on ``q_0 … q_{T-1}``
    (``(rows, T)`` each); with ``rest_at_ends`` the sequence is extended by ``q_0`` before and
    ``q_{T-1}`` after (two each: the jerk's reach)."""
    t = num_steps
    pad = 2 if rest_at_ends else 0
    extend = np.zeros((t + 2 * pad, t))
    for i in range(t + 2 * pad):
        extend[i, min(max(i - pad, 0), t - 1)] = 1.0
    out = []
    for coefficients in ((-1.0, 1.0), (1.0, -2.0, 1.0), (-1.0, 3.0, -3.0, 1.0)):
        width = len(coefficients)
        rows = t + 2 * pad - width + 1
        d = np.zeros((max(rows, 0), t + 2 * pad))
        for r in range(max(rows, 0)):
            d[r, r : r + width] = coefficients
        m = d @ extend
        m = m[np.any(m[:, 1:] != 0, axis=1)]  # rows on q_0 alone are constants: dropped
        out.append(m)
    return tuple(out)


def _bands(matrix: np.ndarray, p: int) -> np.ndarray:
    """``H = Mᵀ M`` restricted to the unknowns ``q_1 …`` as bands ``(p + 1, T - 1)``:
    ``[k, t] = H[t, t - k]``."""
    x = matrix[:, 1:]
    h = x.T @ x
    n = h.shape[0]
    bands = np.zeros((p + 1, n))
    for k in range(p + 1):
        for t in range(k, n):
            bands[k, t] = h[t, t - k]
    if np.any(np.abs(np.tril(h, -(p + 1))) > 0):
        raise AssertionError("stencil wider than the band")
    return bands


def _band_width(options: TrajectoryOptions) -> int:
    if options.jerk_weight > 0:
        return 3
    if options.acceleration_weight > 0:
        return 2
    return 1


# -- the kernel --------------------------------------------------------------------------------

_KERNELS: dict[Any, Any] = {}


def _kernel(static: _Static) -> Any:
    """The jitted solve of ``static``'s problems from start trajectories (both phases)."""
    if static in _KERNELS:
        return _KERNELS[static]
    model = static.model
    steps_t = static.num_steps
    unknowns = steps_t - 1
    dof = len(model.joint_names)
    p = static.band
    free = np.asarray(static.free, bool)
    solved = np.flatnonzero(free)  # the unknowns' joints: the others keep q_start's values
    n = len(solved)
    # each joint's column among the unknowns (locked joints: any; they are masked)
    position = np.cumsum(free) - 1
    position[~free] = 0
    limits = JointLimits.of(model)
    stencils = _stencils(steps_t, static.rest_at_ends)
    stencil_bands = np.stack([_bands(m, p) for m in stencils])  # (3, p + 1, T - 1)
    collision_model = None if static.collision is None else static.collision[0]
    checked = np.asarray(static.collision_steps[1:], bool)  # the unknowns' steps
    columns = tuple(int(c) for c in solved)

    def run(
        x0: Any,
        q_start: Any,
        step_parameters: Any,
        every_parameters: Any,
        world: Any,
        scalars: Any,
        velocity_limit: Any,
        iterations: Any,
        valid: Any,
    ) -> Any:
        dtype = x0.dtype
        batch = x0.shape[0]
        lower_all, upper_all = limits.inward(dtype)
        lower, upper = lower_all[solved], upper_all[solved]
        tile = (unknowns, 1)
        lower_t, upper_t = np.tile(lower, tile).ravel(), np.tile(upper, tile).ravel()
        # the shape phase holds the target steps at their start (IK) configurations: it
        # shapes the path between them; the polish phase moves every step
        anchored = np.ones((unknowns, n), bool)
        anchored[[step - 1 for step in static.steps]] = False
        movable_by_phase = jnp.asarray(np.stack([anchored.ravel(), np.ones(unknowns * n, bool)]))
        dt = scalars[0]
        margin, collision_weight, limit_weight = scalars[4], scalars[5], scalars[6]
        tolerances = scalars[7:9]
        v_max = velocity_limit[solved]
        limit = v_max * (1 - VELOCITY_BUFFER)
        eye = jnp.eye(n, dtype=dtype)
        start = q_start[:, solved]

        def block(h: Any) -> Any:
            """The unknowns' rows and columns of blocks ``(..., dof, dof)``."""
            return h if n == dof else h[..., solved[:, None], solved]

        def joints(x: Any) -> Any:
            """All joints ``(B, T - 1, dof)`` of the unknowns ``x`` ``(B, T - 1, n)``."""
            if n == dof:
                return x
            return jnp.where(free, x[..., position], q_start[:, None, :])

        def evaluate(x: Any, smooth: Any, polish: Any) -> Any:
            q_all = joints(x)
            diagonal = jnp.zeros((batch, unknowns, n, n), dtype)
            gradient = jnp.zeros((batch, unknowns, n), dtype)
            cost = jnp.zeros((batch,), dtype)
            ok = jnp.ones((batch,), bool)
            # targets at their steps
            for s, specs, parameters in zip(
                static.steps, static.step_specs, step_parameters, strict=True
            ):
                residual, jacobian, errors, _ = _residuals.task_rows(
                    model, specs, columns, parameters, q_all[:, s - 1]
                )
                r = jnp.stack(residual, -1)
                j = jnp.stack(jacobian).transpose(2, 0, 1)
                diagonal = diagonal.at[:, s - 1].add(jnp.einsum("bmi,bmj->bij", j, j))
                gradient = gradient.at[:, s - 1].add(jnp.einsum("bmi,bm->bi", j, r))
                cost = cost + jnp.sum(r * r, -1)
                ok = ok & _within(errors, tolerances)
            flat = q_all.reshape(batch * unknowns, dof)
            if static.every_specs:
                parameters = jnp.repeat(every_parameters, unknowns, axis=0)
                residual, jacobian, errors, _ = _residuals.task_rows(
                    model, static.every_specs, columns, parameters, flat
                )
                r = jnp.stack(residual, -1)
                j = jnp.stack(jacobian).transpose(2, 0, 1)
                diagonal = diagonal + jnp.einsum("bmi,bmj->bij", j, j).reshape(diagonal.shape)
                gradient = gradient + jnp.einsum("bmi,bm->bi", j, r).reshape(gradient.shape)
                cost = cost + jnp.sum((r * r).reshape(batch, -1), -1)
                ok = ok & jnp.all(_within(errors, tolerances).reshape(batch, unknowns), -1)
            first = None
            if collision_model is not None:
                # penalty rows r = sqrt(w) max(0, gap), gap = margin + BUFFER - d, whose
                # Jacobian is -sqrt(w) dd/dq where active: JᵀJ = w Jdᵀ Jd, Jᵀr = -w Jdᵀ gap
                d, d_jacobian = collision_model.distances_and_jacobian(flat, world)
                shape = (batch, unknowns, -1)
                gap = (margin + BUFFER - d).reshape(shape)
                weight = collision_weight * ((gap > 0) & checked[None, :, None])
                step_weight, pull = weight, weight * gap
                ok = ok & jnp.all((gap <= 0.5 * BUFFER) | ~checked[None, :, None], axis=(1, 2))
                cost = cost + jnp.sum(weight * gap * gap, axis=(1, 2))
                j = d_jacobian.reshape(batch, unknowns, *d_jacobian.shape[1:])  # (B, T-1, P, dof)
                if static.midpoints:
                    # halfway between consecutive steps (segment k ends at x_k): the midpoint
                    # moves by half of each end; its distances' Jacobian is taken as its ends'
                    # (at the steps, computed already; the first segment's start is fixed)
                    q_prev = jnp.concatenate([q_start[:, None], q_all[:, :-1]], axis=1)
                    middle = (0.5 * (q_prev + q_all)).reshape(batch * unknowns, dof)
                    gap_mid = (margin + BUFFER - collision_model.distances(middle, world)).reshape(
                        shape
                    )
                    weight_mid = collision_weight * (gap_mid > 0)
                    cost = cost + jnp.sum(weight_mid * gap_mid * gap_mid, axis=(1, 2))
                    ok = ok & jnp.all(gap_mid <= 0.5 * BUFFER, axis=(1, 2))
                    after = jnp.concatenate(
                        [weight_mid[:, 1:], jnp.zeros_like(weight_mid[:, :1])], axis=1
                    )
                    after_pull = jnp.concatenate(
                        [(weight_mid * gap_mid)[:, 1:], jnp.zeros_like(gap_mid[:, :1])], axis=1
                    )
                    step_weight = step_weight + 0.25 * (weight_mid + after)
                    pull = pull + 0.5 * (weight_mid * gap_mid + after_pull)
                    # H[x_k, x_{k-1}] = 1/4 sum_p w_p J_k,p J_{k-1},p
                    coupling = 0.25 * _weighted_gram(j[:, 1:], weight_mid[:, 1:], j[:, :-1])
                    first = jnp.concatenate([jnp.zeros_like(coupling[:, :1]), coupling], axis=1)[
                        ..., solved[:, None], solved
                    ]
                blocks = _weighted_gram(j, step_weight, j)
                diagonal = diagonal + blocks[..., solved[:, None], solved]
                gradient = gradient - jnp.einsum("btpi,btp->bti", j, pull)[..., solved]
            # smoothness (linear in q): residuals, gradient and the constant bands
            q = jnp.concatenate([start[:, None], x], axis=1)  # (B, T, n)
            bands = jnp.zeros((batch, p + 1, unknowns, n), dtype)
            for order, matrix in enumerate(stencils):
                weight = smooth * scalars[1 + order]
                scale = jnp.sqrt(weight * dt) / dt ** (order + 1)
                r = scale * jnp.einsum("rt,btj->brj", jnp.asarray(matrix, dtype), q)
                gradient = gradient + scale * jnp.einsum(
                    "rt,brj->btj", jnp.asarray(matrix[:, 1:], dtype), r
                )
                cost = cost + jnp.sum(r * r, axis=(1, 2))
                bands = (
                    bands + (scale**2) * jnp.asarray(stencil_bands[order], dtype)[None, :, :, None]
                )
            # velocity limits: sqrt(w dt) max(0, |v| - limit), v = (q_{k+1} - q_k) / dt
            v = (q[:, 1:] - q[:, :-1]) / dt
            excess = jnp.abs(v) - limit
            c = jnp.sqrt(limit_weight * dt) / dt
            r = c * jnp.maximum(excess, 0.0)
            cost = cost + jnp.sum(r * r, axis=(1, 2))
            slope = jnp.where(excess > 0, c * jnp.sign(v), 0.0)  # d r_k / d q_{k+1}
            push = slope * r  # segment k: +push on q_{k+1}, -push on q_k
            later = jnp.concatenate([push[:, 1:], jnp.zeros_like(push[:, :1])], axis=1)
            gradient = gradient + push - later
            a = slope * slope
            next_a = jnp.concatenate([a[:, 1:], jnp.zeros_like(a[:, :1])], axis=1)
            bands = bands.at[:, 0].add(a + next_a)
            bands = bands.at[:, 1, 1:].add(-a[:, 1:])
            ok = ok & jnp.all(jnp.abs(v) <= v_max * (1 + VELOCITY_TOLERANCE), axis=(1, 2))
            if first is None:
                first = jnp.zeros((batch, 0), dtype)  # none: a placeholder leaf
            return cost, (diagonal, gradient, bands, first), ok & polish, None

        def solve(system: Any, x: Any, lam: Any, movable: Any) -> Any:
            diagonal, gradient, bands, first = system
            keep = movable_joints(
                gradient.reshape(batch, -1), x.reshape(batch, -1), lower_t, upper_t, movable
            ).reshape(x.shape)
            m = keep.astype(dtype)
            blocks = (
                diagonal * m[..., :, None] * m[..., None, :]
                + eye * ((bands[:, 0] + lam[:, None, None]) * m + (1 - m))[..., None]
            )
            off = []
            for k in range(1, p + 1):
                shifted = jnp.concatenate([jnp.zeros_like(m[:, :k]), m[:, : unknowns - k]], axis=1)
                off.append(bands[:, k] * m * shifted)
            off_diagonal = jnp.stack(off, axis=2)  # (B, T-1, p, n)
            coupling = None
            if static.midpoints:
                before = jnp.concatenate([jnp.zeros_like(m[:, :1]), m[:, :-1]], axis=1)
                coupling = first * m[..., :, None] * before[..., None, :]
            step = _banded.solve(blocks, off_diagonal, gradient * m, coupling) * m
            return jnp.where(jnp.all(jnp.isfinite(step), axis=(1, 2), keepdims=True), step, 0.0)

        def update(x: Any, dx: Any) -> Any:
            return jnp.clip(x - dx, lower, upper)

        def phase(x: Any, settings: Any) -> Any:
            smooth, limit_iterations, polish, movable = settings

            def evaluate_phase(y: Any) -> Any:
                return evaluate(y, smooth, polish)

            def solve_phase(system: Any, y: Any, lam: Any) -> Any:
                return solve(system, y, lam, movable)

            x, _, _, count, _ = normal_equations_lm(
                evaluate_phase,
                solve_phase,
                update,
                x,
                valid,
                scalars[9],
                limit_iterations,
                relative_decrease=STALL,
            )
            return x, count

        # shape, then polish: one compiled loop for both (a scan over the two phases)
        settings = (
            jnp.stack([jnp.asarray(1.0, dtype), scalars[10]]),
            iterations,
            jnp.asarray([False, True]),
            movable_by_phase,
        )
        x, counts = jax.lax.scan(phase, jnp.clip(x0[..., solved], lower, upper), settings)
        return joints(x), counts[0] + 1000 * counts[1]

    kernel = jax.jit(run)
    _KERNELS[static] = kernel
    return kernel


def _weighted_gram(a: Any, weight: Any, b: Any) -> Any:
    """``sum_p w_p a_p b_pᵀ`` over axis -2 of ``a``, ``b`` ``(..., P, n)``: broadcast
    products and one reduction (XLA:CPU runs this batched ``einsum`` ~4x slower as a dot)."""
    return jnp.sum(a[..., :, None] * (weight[..., None] * b)[..., None, :], axis=-3)


def _within(errors: Any, tolerances: Any) -> Any:
    """Every target within `DONE_FRACTION` of the tolerances: errors ``(k, 2, M)`` -> ``(M,)``."""
    return jnp.all(errors[:, 0] <= DONE_FRACTION * tolerances[0], axis=0) & jnp.all(
        errors[:, 1] <= DONE_FRACTION * tolerances[1], axis=0
    )


# -- the check ---------------------------------------------------------------------------------


def _check_kernel(static: _Static) -> Any:
    key = ("check", static)
    if key in _KERNELS:
        return _KERNELS[key]
    model = static.model
    collision_model = None if static.collision is None else static.collision[0]

    def check(q: Any, step_parameters: Any, every_parameters: Any, world: Any) -> Any:
        batch, steps_t, dof = q.shape
        position, rotation = [], []
        for s, specs, parameters in zip(
            static.steps, static.step_specs, step_parameters, strict=True
        ):
            poses = model.forward_kinematics(q[:, s])
            for k, spec in enumerate(specs):
                target = gs.SE3.from_parameters(parameters[:, k])
                p_error, r_error = _targets.errors(spec, poses[spec.link].coordinates, target)
                position.append(p_error)
                rotation.append(r_error)
        if static.every_specs:
            poses = model.forward_kinematics(q)
            for k, spec in enumerate(static.every_specs):
                target = gs.SE3.from_parameters(every_parameters[:, None, k])
                p_error, r_error = _targets.errors(spec, poses[spec.link].coordinates, target)
                position.append(jnp.max(p_error, -1))
                rotation.append(jnp.max(r_error, -1))
        if collision_model is not None:
            d = collision_model.distances(q, world)
            if static.midpoints:
                middle = collision_model.distances(0.5 * (q[:, 1:] + q[:, :-1]), world)
            else:
                middle = jnp.zeros((batch, steps_t - 1, d.shape[-1]), q.dtype)
        else:
            d = jnp.zeros((batch, steps_t, 0), q.dtype)
            middle = jnp.zeros((batch, steps_t - 1, 0), q.dtype)
        return jnp.stack(position, -1), jnp.stack(rotation, -1), d, middle

    kernel = jax.jit(check)
    _KERNELS[key] = kernel
    return kernel


def _pick_kernel(static: _Static) -> Any:
    """Scores of start trajectories ``(K, B, T - 1, dof)``: the collision penalty (steps and
    midpoints) plus the shape phase's velocity term, ``(K, B)``."""
    key = ("pick", static)
    if key in _KERNELS:
        return _KERNELS[key]
    collision_model = static.collision[0]
    checked = np.asarray(static.collision_steps[1:], bool)

    def score(candidates: Any, q_start: Any, world: Any, scalars: Any) -> Any:
        count, batch, unknowns, dof = candidates.shape
        dt, margin, weight = scalars[0], scalars[4], scalars[5]
        q = jnp.concatenate(
            [jnp.broadcast_to(q_start[None, :, None], (count, batch, 1, dof)), candidates], axis=2
        )
        v = (q[:, :, 1:] - q[:, :, :-1]) / dt
        total = scalars[1] * dt * jnp.sum(v * v, axis=(2, 3))
        configs = [candidates]
        if static.midpoints:
            configs.append(0.5 * (q[:, :, 1:] + q[:, :, :-1]))
        for c, mask in zip(configs, (checked, np.ones(unknowns, bool)), strict=False):
            d = collision_model.distances(c.reshape(-1, dof), world).reshape(
                count, batch, unknowns, -1
            )
            gap = jnp.maximum(margin + BUFFER - d, 0.0) * jnp.asarray(mask, d.dtype)[:, None]
            total = total + weight * jnp.sum(gap * gap, axis=(2, 3))
        return total

    kernel = jax.jit(score)
    _KERNELS[key] = kernel
    return kernel


# -- the solve -------------------------------------------------------------------------------------


def _bucket(n: int) -> int:
    """The padded batch of ``n`` problems: the next of ``2^k {1, 1.25, 1.5, 1.75}``."""
    if n <= 4:
        return max(n, 1)
    power = 1 << (n.bit_length() - 1)
    for factor in (1.0, 1.25, 1.5, 1.75, 2.0):
        size = int(power * factor)
        if size >= n:
            return size
    return 2 * power


def solve_trajectory(
    model: Any,
    waypoints: Sequence[tuple[int | None, Any]],
    q_start: Any,
    *,
    num_steps: int,
    duration: float,
    options: TrajectoryOptions | None = None,
    **overrides: Any,
) -> Trajectory:
    """A smooth trajectory from ``q_start`` through ``waypoints`` within the joint limits.

    Args:
        model: a ``gs.KinematicTree`` or ``gs.KinematicChain`` (joints whose configurations are
            numbers; velocity limits from its URDF, `velocity_limit`).
        waypoints: ``[(step, target), ...]``: ``target`` any [`solvers.solve_ik`][] target
            (``gs.Pose``, ``gs.Position``, ``gs.Orientation``, [`solvers.AxisTarget`][],
            [`solvers.Weighted`][]) with the semantics of a link of the model w.r.t. its base
            (``SemanticError`` otherwise), to be met at ``step`` (``1 .. num_steps - 1``;
            negative counts from the end, ``-1`` is the last step; ``None``: at every step), or
            one [`solvers.CollisionAvoidance`][] (``(None, avoid)``: every step kept clear).
            Targets are batched over the leading axes of their coordinates.
        q_start: the first configuration, fixed, ``(nq,)`` or ``(*batch, nq)``, within the
            joint limits.
        num_steps: ``T >= 2`` configurations, ``q_start`` included.
        duration: seconds from the first step to the last (``dt = duration / (T - 1)``).
        options: [`solvers.TrajectoryOptions`][]; ``overrides`` change single fields.

    Returns a [`solvers.Trajectory`][] batched like the broadcast of the targets' batch and
    ``q_start``'s. Wrong inputs raise (``TypeError``/``ValueError``/``SemanticError``) before
    any numeric work: shapes, ``num_steps < 2``, a duration that is not a positive number, a
    step out of range or at 0, non-finite numbers, a ``q_start`` outside the limits. It runs
    outside ``jit`` (the start trajectories and restarts are chosen on the host); compiled
    once per model, targets' kinds, links and steps, ``num_steps``, options' structure
    (locked joints, which smoothness terms), batch bucket and dtype.
    """
    options = _resolve(options, overrides)
    _check_model(model)
    num_steps, duration = _check_steps(num_steps, duration)
    pairs, avoid_item = _parse_waypoints(waypoints, num_steps)
    avoid = None if avoid_item is None else avoid_item[1]
    if avoid is not None:
        check_model(model, avoid)
    # the targets, grouped by step (waypoint order kept for the errors)
    groups: dict[int | None, list[int]] = {}
    for index, (step, _) in enumerate(pairs):
        groups.setdefault(step, []).append(index)
    resolved: dict[int | None, tuple[tuple[TargetSpec, ...], list[Any]]] = {}
    for step, indices in groups.items():
        specs, values = _targets.resolve_targets(model, [pairs[i][1] for i in indices])
        resolved[step] = (specs, values)
    values_all = [v for _, values in resolved.values() for v in values]
    if any(isinstance(v, jax.core.Tracer) for v in values_all) or isinstance(
        q_start, jax.core.Tracer
    ):
        raise ValueError(
            "solve_trajectory runs outside jit (its start trajectories and restarts are chosen "
            "on the host): call it with concrete targets and q_start"
        )
    values_np = {id(v): np.asarray(v) for v in values_all}
    dtypes = {values_np[id(v)].dtype for v in values_all}
    if len(dtypes) != 1:
        raise ValueError(f"the targets have different dtypes {sorted(map(str, dtypes))}")
    (dtype,) = dtypes
    for step, (specs, values) in resolved.items():
        for spec, value in zip(specs, values, strict=True):
            if not np.all(np.isfinite(values_np[id(value)])):
                where = "every step" if step is None else f"step {step}"
                raise ValueError(
                    f"the target on {spec.link!r} at {where} holds non-finite coordinates "
                    "(NaN or inf)"
                )
    dof = len(model.joint_names)
    start = _float_array("q_start", q_start)
    if start.ndim == 0 or start.shape[-1] != dof:
        raise ValueError(
            f"q_start must have shape ({dof},) or (*batch, {dof}) (joints "
            f"{list(model.joint_names)}), got {start.shape}"
        )
    shapes = [values_np[id(v)].shape[:-1] for v in values_all] + [start.shape[:-1]]
    try:
        batch = tuple(np.broadcast_shapes(*shapes))
    except ValueError:
        raise ValueError(
            f"the targets' and q_start's batch shapes {shapes} do not broadcast"
        ) from None
    limits = JointLimits.of(model)
    slack = 1e-6 * (1 + np.abs(start))
    outside = (start < limits.lower - slack) | (start > limits.upper + slack)
    if np.any(outside):
        names = [model.joint_names[j] for j in np.flatnonzero(np.any(outside.reshape(-1, dof), 0))]
        raise ValueError(f"q_start is outside the joint limits of {names}")
    locked = _joint_mask(model, options.locked_joints)
    if avoid_item is not None and avoid_item[0] is not None:
        collision_steps = tuple(k == avoid_item[0] for k in range(num_steps))
    else:
        collision_steps = (avoid is not None,) * num_steps
    n = math.prod(batch)
    if n == 0:
        return _empty(model, resolved, pairs, avoid, batch, num_steps, duration, dtype)
    steps = tuple(sorted(s for s in resolved if s is not None))
    static = _Static(
        model=model,
        num_steps=num_steps,
        steps=steps,
        step_specs=tuple(resolved[s][0] for s in steps),
        every_specs=resolved[None][0] if None in resolved else (),
        collision=None
        if avoid is None
        else (avoid.model, avoid.world.shapes if avoid.world is not None else None),
        collision_steps=collision_steps,
        free=tuple(bool(f) for f in ~locked),
        band=_band_width(options),
        rest_at_ends=options.rest_at_ends,
        midpoints=options.collision_midpoints and avoid_item is not None and avoid_item[0] is None,
    )

    def flat(value: Any) -> np.ndarray:
        array = np.broadcast_to(values_np[id(value)], (*batch, 7)).reshape(n, 7)
        return array.astype(dtype)

    step_parameters = [
        np.stack([flat(v) for v in resolved[s][1]], axis=1) for s in steps
    ]  # (n, k, 7) each
    every_parameters = (
        np.stack([flat(v) for v in resolved[None][1]], axis=1)
        if None in resolved
        else np.zeros((n, 0, 7), dtype)
    )
    q0 = np.clip(np.broadcast_to(start, (*batch, dof)).reshape(n, dof), limits.lower, limits.upper)
    tolerances = options.tolerances(dtype)
    velocity_limit = np.asarray(getattr(model, "velocity_limit", np.full(dof, np.inf)), float)
    velocity_limit = velocity_limit * options.velocity_scale
    big = np.finfo(np.float32).max / 4
    velocity_limit = np.where(np.isfinite(velocity_limit), velocity_limit, big)
    dt = duration / (num_steps - 1)
    scalars = np.array(
        [
            dt,
            options.velocity_weight,
            options.acceleration_weight,
            options.jerk_weight,
            avoid.margin if avoid is not None else 0.0,
            options.collision_weight,
            options.velocity_limit_weight,
            tolerances[0],
            tolerances[1],
            options.damping,
            options.polish_scale,
        ]
    )
    world = None if avoid is None else avoid.world
    seed = _seed_trajectory(
        model, static, avoid_item, q0, step_parameters, every_parameters, options, dtype
    )
    kernel = _kernel(static)
    check = _check_kernel(static)
    rng = np.random.default_rng(
        0 if options.key is None else (options.key[0] << 32) + options.key[1]
    )

    def pick(rows: np.ndarray, seeds: np.ndarray, straight: bool) -> np.ndarray:
        """The least colliding of ``num_seeds`` starts per problem (``seeds`` and bends of
        it; ``straight``: ``seeds`` itself is one of them)."""
        count = options.num_seeds - 1 if straight else options.num_seeds
        if avoid is None or count < 1:
            return seeds
        bent = [_via_seed(seeds, limits, locked, rng) for _ in range(count)]
        candidates = np.stack(([seeds] if straight else []) + bent)
        score = _pick_kernel(static)(
            jnp.asarray(candidates, dtype),
            jnp.asarray(q0[rows], dtype),
            world,
            jnp.asarray(scalars, dtype),
        )
        best = np.asarray(score).argmin(0)
        return candidates[best, np.arange(len(rows))]

    def run(
        rows: np.ndarray, x_start: np.ndarray, restart: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        # restarts run in few sizes (8, 16, 32, ...): each size is a compile
        size = max(8, 1 << (len(rows) - 1).bit_length()) if restart else _bucket(len(rows))
        local = np.minimum(np.arange(size), len(rows) - 1)  # padded with the last row
        index = rows[local]
        valid = np.arange(size) < len(rows)
        x, iterations = kernel(
            jnp.asarray(x_start[local], dtype),
            jnp.asarray(q0[index], dtype),
            tuple(jnp.asarray(p[index]) for p in step_parameters),
            jnp.asarray(every_parameters[index]),
            world,
            jnp.asarray(scalars, dtype),
            jnp.asarray(velocity_limit, dtype),
            jnp.asarray([options.max_iterations, options.polish_iterations], jnp.int32),
            jnp.asarray(valid),
        )
        return np.array(x)[: len(rows)], np.array(iterations)[: len(rows)]

    def verdict(q: np.ndarray, rows: np.ndarray) -> tuple[Any, ...]:
        position, rotation, d, middle = check(
            jnp.asarray(q, dtype),
            tuple(jnp.asarray(p[rows]) for p in step_parameters),
            jnp.asarray(every_parameters[rows]),
            world,
        )
        position, rotation, d = np.array(position), np.array(rotation), np.array(d)
        ok = np.all(position <= tolerances[0], -1) & np.all(rotation <= tolerances[1], -1)
        if avoid is not None:
            mask = np.asarray(collision_steps, bool)
            low = np.where(mask[None, :, None], d, np.inf)
            ok &= np.all(low >= avoid.margin - tolerances[0], axis=(1, 2))
            if static.midpoints:
                ok &= np.all(np.asarray(middle) >= avoid.margin - tolerances[0], axis=(1, 2))
        ratio = np.max(np.abs(np.diff(q, axis=1)) / dt / velocity_limit, axis=(1, 2))
        ok &= ratio <= 1 + VELOCITY_TOLERANCE
        return ok, position, rotation, d, ratio

    all_rows = np.arange(n)
    picked = pick(all_rows, seed, True)
    x, iterations = run(all_rows, picked)
    q = np.concatenate([q0[:, None], x], axis=1)
    ok, position, rotation, d, ratio = verdict(q, all_rows)
    for _ in range(options.restarts):
        todo = np.flatnonzero(~ok)
        if len(todo) == 0:
            break
        xr, ir = run(todo, pick(todo, seed[todo], False), restart=True)
        qr = np.concatenate([q0[todo, None], xr], axis=1)
        okr, pr, rr, dr, vr = verdict(qr, todo)
        better = okr
        rows = todo[better]
        q[rows], iterations[rows], ok[rows] = qr[better], ir[better], True
        position[rows], rotation[rows], d[rows], ratio[rows] = (
            pr[better],
            rr[better],
            dr[better],
            vr[better],
        )
    # the errors in waypoint order
    order = [i for s in steps for i in groups[s]] + list(groups.get(None, []))
    inverse = np.argsort(order)
    position, rotation = position[:, inverse], rotation[:, inverse]
    qdot = (
        np.gradient(q, dt, axis=1)
        if num_steps > 2
        else np.repeat(np.diff(q, axis=1) / dt, 2, axis=1)
    )
    finite_limit = np.isfinite(velocity_limit) & (velocity_limit < big)
    if not finite_limit.any():
        ratio = np.zeros_like(ratio)

    def shape(a: np.ndarray) -> np.ndarray:
        return a.reshape(batch + a.shape[1:])

    return Trajectory(
        times=jnp.asarray(np.arange(num_steps) * dt, dtype),
        q=jnp.asarray(shape(q), dtype),
        qdot=jnp.asarray(shape(qdot), dtype),
        converged=jnp.asarray(shape(ok)),
        distances=jnp.asarray(shape(d), dtype),
        target_position_errors=jnp.asarray(shape(position), dtype),
        target_rotation_errors=jnp.asarray(shape(rotation), dtype),
        max_velocity_ratio=jnp.asarray(shape(ratio), dtype),
        iterations=jnp.asarray(shape(iterations), jnp.int32),
    )


def _seed_trajectory(
    model: Any,
    static: _Static,
    avoid_item: Any,
    q0: np.ndarray,
    step_parameters: Sequence[np.ndarray],
    every_parameters: np.ndarray,
    options: TrajectoryOptions,
    dtype: Any,
) -> np.ndarray:
    """The start trajectory ``(n, T - 1, dof)``: joint-space lines from ``q_start`` through
    ``solve_ik`` solutions of each step's targets (with the every-step targets and the
    `CollisionAvoidance` that apply there), each solved from the previous one; held after
    the last target step."""
    from solvers._ik_jax import solve_ik

    n, dof = q0.shape
    steps_t = static.num_steps
    ik_options = options.ik_options or IKOptions()
    avoid_at, avoid = (None, None) if avoid_item is None else avoid_item
    every = [
        (spec, _rebuild(model, spec, every_parameters[:, k]))
        for k, spec in enumerate(static.every_specs)
    ]
    wraps = np.asarray(getattr(model, "wraps", np.zeros(dof, bool)), bool)
    locked = ~np.asarray(static.free, bool)
    anchors = [(0, q0)]
    previous = q0
    for s, specs, parameters in zip(static.steps, static.step_specs, step_parameters, strict=True):
        targets = [_rebuild(model, spec, parameters[:, k]) for k, spec in enumerate(specs)]
        taken = {(spec.link, spec.kind) for spec in specs}
        targets += [t for spec, t in every if (spec.link, spec.kind) not in taken]
        if avoid is not None and avoid_at in (None, s):
            targets.append(avoid)
        solution = solve_ik(model, targets, jnp.asarray(previous, dtype), options=ik_options)
        q = np.asarray(solution.q, float).reshape(n, dof)
        # a continuous joint takes the turn nearest the previous anchor
        q = np.where(wraps, q - 2 * np.pi * np.round((q - previous) / (2 * np.pi)), q)
        q = np.where(locked, q0, q)
        anchors.append((s, q))
        previous = q
    x = np.empty((n, steps_t - 1, dof))
    for t in range(1, steps_t):
        after = next((a for a in anchors if a[0] >= t), None)
        if after is None:  # past the last target step: hold
            x[:, t - 1] = anchors[-1][1]
            continue
        before = max((a for a in anchors if a[0] < t), key=lambda a: a[0])
        alpha = (t - before[0]) / (after[0] - before[0])
        x[:, t - 1] = (1 - alpha) * before[1] + alpha * after[1]
    return x


def _via_seed(seed: np.ndarray, limits: JointLimits, locked: np.ndarray, rng: Any) -> np.ndarray:
    """A restart: ``seed`` bent through a random via configuration, ``seed + sin(π t / (T -
    1)) δ`` with ``δ`` uniform within a quarter of each joint's range (the ends stay)."""
    n, unknowns, dof = seed.shape
    low = np.where(np.isfinite(limits.lower), limits.lower, -np.pi)
    high = np.where(np.isfinite(limits.upper), limits.upper, np.pi)
    delta = rng.uniform(-1.0, 1.0, (n, dof)) * 0.25 * (high - low)
    delta = np.where(locked, 0.0, delta)
    bump = np.sin(np.pi * np.arange(1, unknowns + 1) / unknowns)
    return np.clip(seed + bump[None, :, None] * delta[:, None, :], limits.lower, limits.upper)


def _empty(
    model: Any,
    resolved: Any,
    pairs: Any,
    avoid: Any,
    batch: tuple[int, ...],
    num_steps: int,
    duration: float,
    dtype: Any,
) -> Trajectory:
    """The result of an empty batch: every field shaped ``(*batch, ...)``."""
    dof = len(model.joint_names)
    n_pairs = 0 if avoid is None else len(avoid.pairs)
    times = np.arange(num_steps) * duration / (num_steps - 1)
    return Trajectory(
        times=jnp.asarray(times, dtype),
        q=jnp.zeros((*batch, num_steps, dof), dtype),
        qdot=jnp.zeros((*batch, num_steps, dof), dtype),
        converged=jnp.zeros(batch, bool),
        distances=jnp.zeros((*batch, num_steps, n_pairs), dtype),
        target_position_errors=jnp.zeros((*batch, len(pairs)), dtype),
        target_rotation_errors=jnp.zeros((*batch, len(pairs)), dtype),
        max_velocity_ratio=jnp.zeros(batch, dtype),
        iterations=jnp.zeros(batch, jnp.int32),
    )
