"""What both IK solvers share: the problem (targets, starts, limits) and the one result path."""

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import batching
from solvers import _targets
from solvers._configuration import check_vector_space
from solvers._options import IKOptions, _float_array
from solvers._targets import TargetSpec


@dataclasses.dataclass(frozen=True)
class JointLimits:
    """Joint limits as the solvers apply them (float64 numpy, shape ``(dof,)``).

    Revolute and continuous joints are *wrapped* by multiples of 2π towards the middle of
    their range before clipping — clipping an angle that left a wide range by a full turn
    would throw away a good iterate.
    """

    lower: np.ndarray
    upper: np.ndarray
    angular: np.ndarray
    """Whether each joint is an angle (revolute/continuous) and may be wrapped."""

    @classmethod
    def of(cls, model: Any) -> "JointLimits":
        return _limits_of(model)

    @property
    def center(self) -> np.ndarray:
        """The middle of each range (0 for joints without finite limits)."""
        finite = np.isfinite(self.lower) & np.isfinite(self.upper)
        return 0.5 * (np.where(finite, self.lower, 0.0) + np.where(finite, self.upper, 0.0))

    def apply(self, q: jax.Array) -> jax.Array:
        """``q`` wrapped (angles) and clipped into ``[lower, upper]``."""
        center = jnp.asarray(self.center, q.dtype)
        turns = jnp.round((q - center) / (2 * np.pi))
        q = jnp.where(self.angular, q - 2 * np.pi * turns, q)
        lower, upper = self.inward(q.dtype)
        return jnp.clip(q, lower, upper)

    def inward(self, dtype: Any) -> tuple[np.ndarray, np.ndarray]:
        """The limits in ``dtype``, rounded towards the inside of the range (a float32 result
        clipped to them is within the float64 limits)."""
        lower, upper = self.lower.astype(dtype), self.upper.astype(dtype)
        lower = np.where(lower < self.lower, np.nextafter(lower, np.inf, dtype=dtype), lower)
        upper = np.where(upper > self.upper, np.nextafter(upper, -np.inf, dtype=dtype), upper)
        return lower, upper

    def sample(self, key: jax.Array | np.ndarray, shape: tuple[int, ...], dtype: Any) -> jax.Array:
        """Uniform joint vectors within the limits (angles within ±π where unbounded)."""
        low = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        high = np.where(np.isfinite(self.upper), self.upper, np.pi)
        return jax.random.uniform(key, (*shape, len(low)), dtype=dtype, minval=low, maxval=high)


DEFAULT_KEY = np.zeros(2, np.uint32)
"""``jax.random.PRNGKey(0)``, without a device call: the default key for random seeds."""


@functools.lru_cache(maxsize=64)
def _limits_of(model: Any) -> JointLimits:
    angular = getattr(model, "angular", None)  # a chain's or tree's angle joints
    if angular is None:  # a model without joint kinds: wrap only the unbounded joints
        angular = ~np.isfinite(np.asarray(model.lower)) & ~np.isfinite(np.asarray(model.upper))
    angular = np.asarray(angular, bool)
    return JointLimits(np.asarray(model.lower, float), np.asarray(model.upper, float), angular)


@functools.lru_cache(maxsize=64)
def default_start(model: Any) -> np.ndarray:
    """The middle of the joint limits (0 for unbounded joints)."""
    return np.asarray(JointLimits.of(model).center, np.float32)


@dataclasses.dataclass(frozen=True)
class Problem:
    """A checked IK problem: the targets (static specs + ``(*batch, n, 7)`` parameters)."""

    model: Any
    specs: tuple[TargetSpec, ...]
    parameters: Any
    """Target ``wxyz_xyz`` parameters, shape ``(*batch, len(specs), 7)`` (JAX or NumPy)."""
    batch: tuple[int, ...]
    dtype: Any


def make_problem(model: Any, targets: Any) -> Problem:
    """Resolve and check ``targets`` against ``model`` (no numeric work); broadcast batches."""
    for name in ("links", "pose", "jacobian", "pose_semantics", "joint_names"):
        if not hasattr(model, name):
            raise TypeError(
                f"model must be a gs.KinematicChain or gs.KinematicTree (it has no {name!r}), "
                f"got {type(model).__name__}"
            )
    check_vector_space(model)
    specs, values = _targets.resolve_targets(model, targets)
    if len(values) == 1 and isinstance(values[0], np.ndarray):  # nothing to broadcast
        batch = values[0].shape[:-1]
        return Problem(model, specs, values[0].reshape((*batch, 1, 7)), batch, values[0].dtype)
    shapes = [tuple(v.shape[:-1]) for v in values]
    try:
        batch = tuple(np.broadcast_shapes(*shapes))
    except ValueError:
        raise ValueError(f"the targets' batch shapes {shapes} do not broadcast") from None
    dtypes = {np.dtype(v.dtype) for v in values}
    if len(dtypes) != 1:
        raise ValueError(f"the targets have different dtypes {sorted(map(str, dtypes))}")
    (dtype,) = dtypes
    on_device = any(isinstance(v, jax.core.Tracer) or batching.is_batch_sharded(v) for v in values)
    xp: Any = jnp if on_device else np
    if len(values) == 1:
        parameters = xp.reshape(values[0], (*batch, 1, 7))
    else:
        parameters = xp.stack([xp.broadcast_to(v, (*batch, 7)) for v in values], axis=-2)
    return Problem(model, specs, parameters, batch, dtype)


def check_start(model: Any, q0: Any, batch: tuple[int, ...], name: str = "q0") -> Any:
    """``q0`` (default: the middle of the limits) after checking shape, type and values."""
    dof = len(model.joint_names)
    if q0 is None:
        return default_start(model)
    if isinstance(q0, jax.core.Tracer):
        shape = tuple(q0.shape)
    else:
        q0 = _float_array(name, q0)
        shape = q0.shape
    if shape[-1:] != (dof,) or shape[:-1] not in ((), batch):
        raise ValueError(
            f"{name} must have shape ({dof},) or (*batch, {dof}) with batch {batch} "
            f"(joints {list(model.joint_names)}), got {shape}"
        )
    return q0


def check_target_values(problem: Problem) -> None:
    """Refuse targets holding NaN or inf (when their values are known, i.e. outside ``jit``)."""
    parameters = problem.parameters
    if isinstance(parameters, jax.core.Tracer):
        return
    if batching.is_batch_sharded(parameters):
        # Reduced where the targets are (a sharded batch is not gathered to one device).
        on_device = jnp.isfinite(parameters).all(axis=-1)
        if bool(on_device.all()):
            return
        finite = np.asarray(on_device)
    else:  # NumPy: no JAX computation to compile per batch shape
        finite = np.isfinite(np.asarray(parameters)).all(axis=-1)
    if not finite.all():
        bad = np.argwhere(~finite)[0]
        raise ValueError(
            f"target {int(bad[-1])} (batch index {tuple(int(i) for i in bad[:-1])}) holds "
            "non-finite coordinates (NaN or inf); IK needs finite targets"
        )


def locked_values(model: Any, options: IKOptions) -> tuple[tuple[bool, ...], np.ndarray]:
    """``(mask, values)`` of ``options.locked_joints`` in the model's joint order."""
    if not options.locked_joints:
        return _nothing_locked(model)
    names = tuple(model.joint_names)
    unknown = sorted(set(options.locked_joints) - set(names))
    if unknown:
        raise ValueError(
            f"locked_joints names {unknown}, not joints of the model; joints: {list(names)}"
        )
    mask = tuple(name in options.locked_joints for name in names)
    values = np.array([options.locked_joints.get(name, 0.0) for name in names])
    limits = JointLimits.of(model)
    outside = [
        name
        for name, value, low, high in zip(names, values, limits.lower, limits.upper, strict=True)
        if name in options.locked_joints and not low <= value <= high
    ]
    if outside:
        raise ValueError(f"locked_joints values outside the joint limits for {outside}")
    return mask, values


@functools.lru_cache(maxsize=64)
def _nothing_locked(model: Any) -> tuple[tuple[bool, ...], np.ndarray]:
    dof = len(model.joint_names)
    values = np.zeros(dof)
    values.setflags(write=False)
    return (False,) * dof, values


def rest_values(model: Any, options: IKOptions) -> np.ndarray | None:
    if options.rest is None:
        return None
    dof = len(model.joint_names)
    if options.rest.shape != (dof,):
        raise ValueError(f"rest must have shape ({dof},), got {options.rest.shape}")
    return options.rest


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class IKSolution:
    """The result of an IK solve, batched like the targets.

    ``converged`` is decided from the *achieved* poses: forward kinematics of ``q`` checked
    against each target (``target_position_errors <= position_tolerance`` and
    ``target_rotation_errors <= rotation_tolerance`` for every target), never from a solver's
    status. Every field is defined whatever happened: a failed solve is ``converged=False``
    with the (finite) joints it ended at. Pickles and copies.

    Joints that move none of the targets (not on the path from the base to any target's link)
    are left out of [`solvers.solve_ik`][]'s LM systems: in ``q`` they keep their start
    values (``rest`` when given, else ``q0``), as locked joints keep their locked values.
    ``solve_ik``'s fields are differentiable w.r.t. the targets by JAX (the implicit
    derivative ``dq = -J⁺ (∂r/∂p) dp``: minimum-norm for redundant arms; see the solvers
    documentation for unconverged solutions).
    """

    q: Any
    """Joint values, shape ``(*batch, dof)``, within the joint limits."""
    pose: gs.Pose
    """The achieved pose ``FK(q)`` of the first target's link (its link-pose semantics)."""
    converged: Any
    """Shape ``batch``, bool: every target within the tolerances."""
    position_error: Any
    """The largest position error over the targets (m), shape ``batch``."""
    rotation_error: Any
    """The largest rotation error over the targets (rad), shape ``batch``."""
    iterations: Any
    """Solver iterations of the start that gave ``q`` (``-1``: no solver iteration ran),
    int32, shape ``batch``."""
    target_position_errors: Any = None
    """Per target, in the order given: ``|t(q) - t_target|`` (m), ``0`` for an Orientation
    target; shape ``(*batch, n_targets)``."""
    target_rotation_errors: Any = None
    """Per target: angle of ``R_target^T R(q)`` (rad; for an AxisTarget the angle between the
    axis directions), ``0`` for a Position target; shape ``(*batch, n_targets)``."""
    poses: tuple[gs.Pose, ...] = ()
    """The achieved pose of every target's link, in the order given."""

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # Poses travel as (semantics, stored numpy leaf), rebuilt through the pytree API.
        def flat(value: Any) -> Any:
            return None if value is None else np.asarray(value)

        def pose(p: gs.Pose) -> tuple[Any, np.ndarray]:
            return p.semantics, np.asarray(jax.tree_util.tree_leaves(p.coordinates)[0])

        fields = [flat(getattr(self, name)) for name in _ARRAY_FIELDS]
        return (_rebuild, (fields, pose(self.pose), tuple(pose(p) for p in self.poses)))

    def __deepcopy__(self, memo: dict[int, Any]) -> "IKSolution":
        function, arguments = self.__reduce__()
        return function(*arguments)

    def __copy__(self) -> "IKSolution":
        return self


_ARRAY_FIELDS = (
    "q",
    "converged",
    "position_error",
    "rotation_error",
    "iterations",
    "target_position_errors",
    "target_rotation_errors",
)


def _pose_of(semantics: Any, stored: np.ndarray) -> gs.Pose:
    # Rebuilt through the pytree API from the stored leaf: bit for bit, no renormalisation.
    coordinates = jax.tree_util.tree_unflatten(_SE3_TREE, [jax.device_put(stored)])
    return gs.Pose(semantics, coordinates)


_SE3_TREE = jax.tree_util.tree_structure(gs.SE3.identity())


def _rebuild(fields: list[Any], pose: tuple[Any, np.ndarray], poses: tuple[Any, ...]) -> IKSolution:
    values = {
        name: (None if value is None else jax.device_put(value))
        for name, value in zip(_ARRAY_FIELDS, fields, strict=True)
    }
    return IKSolution(pose=_pose_of(*pose), poses=tuple(_pose_of(*p) for p in poses), **values)


def build_solution(
    problem: Problem,
    q: Any,
    iterations: Any,
    tolerances: tuple[Any, Any],
    link_poses: Sequence[gs.SE3] | None = None,
) -> IKSolution:
    """THE result path of both solvers: verify ``q`` by forward kinematics, package it.

    ``q`` ``(*batch, dof)`` and ``iterations`` ``batch`` may be NumPy (CasADi) or JAX (also
    traced); the verification is the model's JAX forward kinematics with the targets' own
    error measures (`solvers._targets.errors`). ``link_poses``: the coordinates of
    each target link's pose at ``q`` when the solver has them from that same forward
    kinematics (``solve_ik``: the evaluation that accepted ``q``), else computed here.
    """
    model = problem.model
    q = jnp.asarray(q, problem.dtype)
    parameters = jnp.asarray(problem.parameters, problem.dtype)
    poses, position, rotation = [], [], []
    for k, spec in enumerate(problem.specs):
        if link_poses is None:
            achieved = model.pose(q, spec.link)
        else:
            achieved = gs.Pose(model.pose_semantics(spec.link), link_poses[k])
        target = gs.SE3.from_parameters(parameters[..., k, :])
        p_error, r_error = _targets.errors(spec, achieved.coordinates, target)
        poses.append(achieved)
        position.append(jnp.broadcast_to(p_error, problem.batch))
        rotation.append(jnp.broadcast_to(r_error, problem.batch))
    position_errors = jnp.stack(position, axis=-1)
    rotation_errors = jnp.stack(rotation, axis=-1)
    position_tolerance, rotation_tolerance = tolerances
    within = (position_errors <= position_tolerance) & (rotation_errors <= rotation_tolerance)
    return IKSolution(
        q=q,
        pose=poses[0],
        converged=jnp.all(within, axis=-1),
        position_error=jnp.max(position_errors, axis=-1),
        rotation_error=jnp.max(rotation_errors, axis=-1),
        iterations=jnp.asarray(iterations, jnp.int32).reshape(problem.batch),
        target_position_errors=position_errors,
        target_rotation_errors=rotation_errors,
        poses=tuple(poses),
    )


def empty_solution(problem: Problem, tolerances: tuple[Any, Any]) -> IKSolution:
    """The result of a batch with no targets (a zero in ``problem.batch``): every field
    empty, shaped ``(*batch, ...)`` as for any other batch (as forward kinematics of an empty
    batch is)."""
    dof = len(problem.model.joint_names)
    q = np.zeros((*problem.batch, dof), problem.dtype)
    return build_solution(problem, q, np.zeros(problem.batch, np.int32), tolerances)
