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
from solvers._configuration import space_of
from solvers._options import IKOptions, _float_array
from solvers._targets import TargetSpec


@dataclasses.dataclass(frozen=True)
class JointLimits:
    """Joint limits as the solvers apply them (float64 numpy, shape ``(dof,)``).

    Revolute and continuous joints are *wrapped* by multiples of 2π towards the middle of
    their range before clipping — clipping an angle that left a wide range by a full turn
    would throw away a good iterate. On a model whose configuration is not Rⁿ the arrays are
    per number of ``q`` (``(nq,)``: a quaternion's components within ``[-1, 1]``, a floating
    joint's position unbounded) and `apply` also scales each quaternion to unit norm.
    """

    lower: np.ndarray
    upper: np.ndarray
    angular: np.ndarray
    """Whether each joint is an angle (revolute/continuous) and may be wrapped."""
    quaternions: tuple[int, ...] = ()
    """The index of each quaternion's ``qw`` in ``q`` (spherical and floating joints)."""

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
        q = jnp.clip(q, lower, upper)
        if self.quaternions:  # the nearest unit quaternion (a zero one stays the identity)
            for start in self.quaternions:
                part = q[..., start : start + 4]
                norm = jnp.linalg.norm(part, axis=-1, keepdims=True)
                identity = jnp.asarray([1.0, 0.0, 0.0, 0.0], q.dtype)
                part = jnp.where(norm > 0, part / jnp.where(norm > 0, norm, 1.0), identity)
                q = q.at[..., start : start + 4].set(part)
        return q

    def inward(self, dtype: Any) -> tuple[np.ndarray, np.ndarray]:
        """The limits in ``dtype``, rounded towards the inside of the range (a float32 result
        clipped to them is within the float64 limits)."""
        lower, upper = self.lower.astype(dtype), self.upper.astype(dtype)
        lower = np.where(lower < self.lower, np.nextafter(lower, np.inf, dtype=dtype), lower)
        upper = np.where(upper > self.upper, np.nextafter(upper, -np.inf, dtype=dtype), upper)
        return lower, upper

    def sample(self, key: jax.Array | np.ndarray, shape: tuple[int, ...], dtype: Any) -> jax.Array:
        """Uniform joint vectors within the limits (angles within ±π where unbounded);
        quaternions uniform on the unit sphere."""
        low = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        high = np.where(np.isfinite(self.upper), self.upper, np.pi)
        q = jax.random.uniform(key, (*shape, len(low)), dtype=dtype, minval=low, maxval=high)
        if self.quaternions:
            g = jax.random.normal(jax.random.fold_in(key, 1), (*shape, len(low)), dtype)
            for start in self.quaternions:
                part = g[..., start : start + 4]
                q = q.at[..., start : start + 4].set(
                    part / jnp.linalg.norm(part, axis=-1)[..., None]
                )
        return q


DEFAULT_KEY = np.zeros(2, np.uint32)
"""``jax.random.PRNGKey(0)``, without a device call: the default key for random seeds."""


@functools.lru_cache(maxsize=64)
def _limits_of(model: Any) -> JointLimits:
    angular = getattr(model, "angular", None)  # a chain's or tree's angle joints
    if angular is None:  # a model without joint kinds: wrap only the unbounded joints
        angular = ~np.isfinite(np.asarray(model.lower)) & ~np.isfinite(np.asarray(model.upper))
    angular = np.asarray(angular, bool)
    quaternions = space_of(model).quaternions
    return JointLimits(
        np.asarray(model.lower, float), np.asarray(model.upper, float), angular, quaternions
    )


@functools.lru_cache(maxsize=64)
def default_start(model: Any) -> np.ndarray:
    """The middle of the joint limits (0 for unbounded joints); the joints that are not one
    number at their neutral value (identity quaternions, a floating joint at the origin)."""
    space = space_of(model)
    center = JointLimits.of(model).center
    if not space.vector:
        center = np.where(space.q_mask(~np.asarray(space.scalar)), space.neutral, center)
    return np.asarray(center, np.float32)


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
    space_of(model)  # the layout of q and v (ValueError for a model the solvers cannot read)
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
    """``q0`` (default: the middle of the limits) after checking shape, type and values.

    ``q0`` has ``nq`` numbers per configuration (``model.q_names``); a quaternion in it is
    scaled to unit norm by the solvers, one of zero norm is refused here."""
    space = space_of(model)
    dof = space.nq
    if q0 is None:
        return default_start(model)
    if isinstance(q0, jax.core.Tracer):
        shape = tuple(q0.shape)
    else:
        q0 = _float_array(name, q0)
        shape = q0.shape
    if shape[-1:] != (dof,) or shape[:-1] not in ((), batch):
        if space.vector:
            described = f"joints {list(model.joint_names)}"
        else:
            described = f"nq = {dof} numbers {list(model.q_names)}"
        raise ValueError(
            f"{name} must have shape ({dof},) or (*batch, {dof}) with batch {batch} "
            f"({described}), got {shape}"
        )
    if not isinstance(q0, jax.core.Tracer):
        _check_quaternions(model, q0, name)
    return q0


def _check_quaternions(model: Any, q: np.ndarray, name: str) -> None:
    """``ValueError`` naming the joint whose quaternion in ``q`` has (nearly) zero norm."""
    space = space_of(model)
    for qw in space.quaternions:
        if np.any(np.linalg.norm(q[..., qw : qw + 4], axis=-1) < 1e-9):
            joint = next(j for j, (a, b) in enumerate(space.q_slices) if a <= qw < b)
            kind = model.joint_types[joint]
            raise ValueError(
                f"{name} holds a zero quaternion for the {kind} joint "
                f"{model.joint_names[joint]!r} (numbers {qw}..{qw + 3}, qw qx qy qz); give a "
                "unit quaternion, e.g. (1, 0, 0, 0)"
            )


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
    """``(mask, values)`` of ``options.locked_joints`` over the numbers of ``q`` (``(nq,)``;
    the model's joint order where every joint is one number)."""
    if not options.locked_joints:
        return _nothing_locked(model)
    names = tuple(model.joint_names)
    unknown = sorted(set(options.locked_joints) - set(names))
    if unknown:
        raise ValueError(
            f"locked_joints names {unknown}, not joints of the model; joints: {list(names)}"
        )
    space = space_of(model)
    types = tuple(getattr(model, "joint_types", ()))
    several = [
        f"{name!r} ({kind})"
        for name, kind, scalar in zip(names, types, space.scalar, strict=False)
        if name in options.locked_joints and not scalar
    ]
    if several:
        raise ValueError(
            f"locked_joints {', '.join(several)}: a joint whose configuration is not one number "
            "cannot be locked to a value; load the tree without it (e.g. floating_base=False) "
            "and express the targets in its child's frame"
        )
    joints = tuple(name in options.locked_joints for name in names)
    mask = tuple(bool(m) for m in space.q_mask(joints))
    values = np.zeros(space.nq)
    for name, (start, _) in zip(names, space.q_slices, strict=True):
        if name in options.locked_joints:
            values[start] = options.locked_joints[name]
    limits = JointLimits.of(model)
    outside = [
        name
        for name, (start, _) in zip(names, space.q_slices, strict=True)
        if name in options.locked_joints
        and not limits.lower[start] <= values[start] <= limits.upper[start]
    ]
    if outside:
        raise ValueError(f"locked_joints values outside the joint limits for {outside}")
    return mask, values


@functools.lru_cache(maxsize=64)
def _nothing_locked(model: Any) -> tuple[tuple[bool, ...], np.ndarray]:
    dof = space_of(model).nq
    values = np.zeros(dof)
    values.setflags(write=False)
    return (False,) * dof, values


def rest_values(model: Any, options: IKOptions) -> np.ndarray | None:
    if options.rest is None:
        return None
    space = space_of(model)
    dof = space.nq
    if options.rest.shape != (dof,):
        described = "" if space.vector else " (nq numbers)"
        raise ValueError(f"rest must have shape ({dof},){described}, got {options.rest.shape}")
    if space.vector:
        return options.rest
    _check_quaternions(model, options.rest, "rest")
    rest = space.normalized(options.rest)
    rest.setflags(write=False)
    return rest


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
    """Joint values, shape ``(*batch, nq)`` (``model.q_names``; ``nq == dof`` unless the
    model has spherical, floating or planar joints), within the joint limits, quaternions of
    unit norm."""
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
    q = np.broadcast_to(default_start(problem.model), (*problem.batch, space_of(problem.model).nq))
    q = np.asarray(q, problem.dtype)
    return build_solution(problem, q, np.zeros(problem.batch, np.int32), tolerances)
