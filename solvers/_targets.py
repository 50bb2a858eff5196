"""IK targets: what each kind constrains, written once for JAX and CasADi.

A target is a ``gs.Pose`` (6-D), a ``gs.Position`` (the link origin), a ``gs.Orientation``, an
[`AxisTarget`][] (the link origin and the direction of one link axis; rotation about it
free) or a [`Weighted`][] one of these. The link it constrains is found from its semantics:
it must be the relation of a link of the model w.r.t. the model's base, in the base frame,
with the model's labels (``model.pose_semantics(link)``).

Each kind has ONE residual and ONE error measure, written on the public ``SE3``/``SO3`` API
and [`geosem_jax.backend`][], so JAX arrays (the LM solver) and CasADi expressions (the
IPOPT solver) run the same formula. Every kind is carried as an ``SE3`` target (a Position has
the identity rotation, an Orientation zero translation); ``T`` is the link pose ``FK(q)``:

| kind | residual | position error | rotation error |
|---|---|---|---|
| pose | ``log(T_t^-1 @ T)`` (6) | ``|t - t_t|`` | angle of ``R_t^T R`` |
| position | ``t - t_t`` (3) | ``|t - t_t|`` | 0 |
| orientation | ``log(R_t^T R)`` (3) | 0 | angle of ``R_t^T R`` |
| axis | ``(t - t_t, R a - R_t a)`` (6) | ``|t - t_t|`` | angle between ``R a``, ``R_t a`` |
"""

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import batching

KINDS = ("pose", "position", "orientation", "axis")
RESIDUAL_SIZE = {"pose": 6, "position": 3, "orientation": 3, "axis": 6}


@dataclasses.dataclass(frozen=True)
class AxisTarget:
    """Position of a link origin plus the direction of its ``axis``; roll about it is free.

    ``pose`` has the semantics of the link's pose (as a full-pose target would); only its
    translation and the direction ``R_pose @ axis`` are targets. ``axis`` (in the link frame,
    normalised here) is e.g. a nozzle, drill or camera axis. ``AxisTarget(pose).axis == (0, 0, 1)``.
    """

    pose: gs.Pose
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        if not isinstance(self.pose, gs.Pose):
            raise TypeError(f"AxisTarget.pose must be a gs.Pose, got {type(self.pose).__name__}")
        axis = np.asarray(self.axis, dtype=np.float64)
        if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-9:
            raise ValueError(
                f"AxisTarget.axis must be a finite non-zero 3-vector, got {self.axis!r}"
            )
        unit = axis / np.linalg.norm(axis)
        object.__setattr__(self, "axis", (float(unit[0]), float(unit[1]), float(unit[2])))


@dataclasses.dataclass(frozen=True)
class Weighted:
    """``target`` with its residual multiplied by ``weight`` (relative to the other targets).

    ``Weighted(target, 2.0)`` counts ``target``'s squared residual 4x. ``converged`` still
    checks ``target`` against the tolerances, whatever its weight.
    """

    target: Any
    weight: float

    def __post_init__(self) -> None:
        if isinstance(self.target, Weighted):
            raise TypeError("Weighted(Weighted(...)): give one weight")
        weight = self.weight
        if isinstance(weight, bool) or not isinstance(weight, int | float | np.floating):
            raise ValueError(f"Weighted.weight must be a finite number > 0, got {weight!r}")
        if not np.isfinite(weight) or weight <= 0:
            raise ValueError(f"Weighted.weight must be a finite number > 0, got {weight!r}")
        object.__setattr__(self, "weight", float(weight))


jax.tree_util.register_pytree_node(
    AxisTarget,
    lambda t: ((t.pose,), t.axis),
    lambda axis, children: AxisTarget(children[0], axis),
)
jax.tree_util.register_pytree_node(
    Weighted,
    lambda t: ((t.target,), t.weight),
    lambda weight, children: Weighted(children[0], weight),
)


@dataclasses.dataclass(frozen=True)
class TargetSpec:
    """The static part of one resolved target: what it constrains and how much."""

    kind: str
    link: str
    axis: tuple[float, float, float] | None
    weight: float


TARGET_FORMS = (
    "gs.Pose, gs.Position, gs.Orientation, solvers.AxisTarget(pose, axis) or "
    "solvers.Weighted(target, weight)"
)


def resolve_targets(model: Any, targets: Any) -> tuple[tuple[TargetSpec, ...], list[Any]]:
    """``(specs, parameters)``: each target's kind and link, and its coordinates as SE3
    parameters ``wxyz_xyz`` of shape ``(*batch, 7)`` (NumPy, or JAX when traced).

    Raises ``TypeError`` for objects that are not targets, ``SemanticError`` for a target whose
    semantics are those of no link of the model (listing the forms expected), before any
    numeric work. Enforced whatever the check mode: a solver fed the wrong target would
    "converge" to a wrong robot motion.
    """
    if isinstance(targets, Sequence) and not isinstance(targets, str):
        items = list(targets)
        if not items:
            raise ValueError("targets is an empty sequence; give at least one target")
    else:
        items = [targets]
    specs, parameters = [], []
    for item in items:
        spec, values = _resolve_one(model, item)
        specs.append(spec)
        parameters.append(values)
    links = [(spec.link, spec.kind) for spec in specs]
    if len(set(links)) != len(links):
        raise ValueError(f"two targets of the same kind on the same link: {links}")
    return tuple(specs), parameters


def _resolve_one(model: Any, target: Any) -> tuple[TargetSpec, Any]:
    weight = 1.0
    if isinstance(target, Weighted):
        weight, target = target.weight, target.target
    axis = None
    relation: Any
    if isinstance(target, AxisTarget):
        kind, relation, axis = "axis", target.pose, target.axis
    elif isinstance(target, gs.Pose):
        kind, relation = "pose", target
    elif isinstance(target, gs.Position):
        kind, relation = "position", target
    elif isinstance(target, gs.Orientation):
        kind, relation = "orientation", target
    else:
        raise TypeError(
            f"a target must be a {TARGET_FORMS} with the semantics of a link of the model "
            f"(e.g. gs.Pose {model.pose_semantics(default_link(model))}), got "
            f"{type(target).__name__}"
        )
    link = _link_of(model, relation)
    return TargetSpec(kind, link, axis, weight), _parameters(kind, relation.coordinates)


def _parameters(kind: str, coordinates: Any) -> Any:
    """The target as SE3 ``wxyz_xyz`` parameters: a Position with the identity rotation, an
    Orientation with zero translation. No JAX dispatch for concrete values (the stored leaf of
    a group element is read through the pytree API)."""
    leaf = coordinates if kind == "position" else jax.tree_util.tree_leaves(coordinates)[0]
    # A sharded batch stays on its devices (NumPy would gather it to the host).
    on_device = isinstance(leaf, jax.core.Tracer) or batching.is_batch_sharded(leaf)
    xp: Any = jnp if on_device else np
    leaf = xp.asarray(leaf)
    if kind == "position":
        ones = xp.ones_like(leaf[..., :1])
        return xp.concatenate([ones, 0 * leaf, leaf], axis=-1)
    if kind == "orientation":
        return xp.concatenate([leaf[..., :4], xp.zeros_like(leaf[..., :3])], -1)
    return leaf[..., :7]


def default_link(model: Any) -> str:
    """A chain's tip; a tree's last link (the one error messages use as the example)."""
    return getattr(model, "tip", None) or model.links[-1]


def link_semantics(model: Any, link: str, relation: type) -> gs.Semantics:
    """The coordinate semantics a ``relation`` (Pose/Position/Orientation) target on ``link``
    must have: the link w.r.t. the model's base, in the base frame."""
    pose = model.pose_semantics(link)
    if relation is gs.Pose:
        return pose
    if relation is gs.Position:
        return gs.PositionCoordinatesSemantics(
            pose.point, pose.body, pose.ref_point, pose.ref_body, pose.coordinate_frame
        )
    return gs.OrientationCoordinatesSemantics(
        pose.orientation_frame,
        pose.body,
        pose.ref_orientation_frame,
        pose.ref_body,
        pose.coordinate_frame,
    )


def _link_of(model: Any, relation: Any) -> str:
    kind: Any = type(relation)
    link = _link_named_by(model, kind, relation.semantics)
    if link is not None:
        return link
    # No link matches: name the differences from the closest link (the one whose frame label
    # is the target's point or orientation frame, else the default link), then the forms.
    label = getattr(relation.semantics, "point", None) or relation.semantics.orientation_frame
    closest = next(
        (link for link in model.links if model.pose_semantics(link).point == label), None
    )
    expected = link_semantics(model, closest or default_link(model), kind)
    forms = "; ".join(str(link_semantics(model, link, kind)) for link in model.links[:12])
    more = f" (and {len(model.links) - 12} more links)" if len(model.links) > 12 else ""
    hint = (
        f"An IK target must be a {kind.__name__} of a link of the model w.r.t. its base "
        f"{model.links[0]!r}, in the base frame: one of {forms}{more}"
    )
    try:
        with gs.checks("raise"):
            gs.expect(relation, expected)
    except gs.SemanticError as error:
        raise gs.SemanticError(error.operation, (*error.reasons, hint), error.level) from None
    raise gs.SemanticError(
        f"Interface check of {relation.semantics} against the links of the model", (hint,)
    )


@functools.lru_cache(maxsize=256)
def _link_named_by(model: Any, kind: Any, semantics: gs.Semantics) -> str | None:
    """The link whose ``kind`` target semantics are ``semantics`` (``None``: no link)."""
    for link in model.links:
        if semantics == link_semantics(model, link, kind):
            return link
    return None


def residual(spec: TargetSpec, achieved: gs.SE3, target: gs.SE3) -> Any:
    """The residual of ``spec`` at the link pose ``achieved`` (zero at the target).

    JAX: shape ``(*batch, RESIDUAL_SIZE[kind])``; CasADi: a column of that size.
    """
    ops = achieved.ops
    if spec.kind == "pose":
        return (target.inverse() @ achieved).log()
    if spec.kind == "orientation":
        return (target.rotation().inverse() @ achieved.rotation()).log()
    delta = _delta_translation(ops, achieved, target)
    if spec.kind == "position":
        return ops.vector(delta)
    axis = _axis(ops, spec, achieved)
    direction = ops.unstack(achieved.rotation().apply(axis), 3)
    wanted = ops.unstack(target.rotation().apply(axis), 3)
    return ops.vector(delta + tuple(a - b for a, b in zip(direction, wanted, strict=True)))


def errors(spec: TargetSpec, achieved: gs.SE3, target: gs.SE3) -> tuple[Any, Any]:
    """``(position error m, rotation error rad)`` of ``spec`` at the link pose ``achieved``.

    Zero for what the kind does not constrain (an Orientation target's position error).
    """
    ops = achieved.ops
    zero = 0.0 * achieved.xyz_components[0]
    position = zero
    if spec.kind != "orientation":
        delta = _delta_translation(ops, achieved, target)
        position = _norm(ops, delta)
    if spec.kind == "position":
        return position, zero
    if spec.kind == "axis":
        axis = _axis(ops, spec, achieved)
        a = ops.unstack(achieved.rotation().apply(axis), 3)
        b = ops.unstack(target.rotation().apply(axis), 3)
        cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
        return position, ops.atan2(_norm(ops, cross), dot)
    relative = (target.rotation().inverse() @ achieved.rotation()).log()
    return position, _norm(ops, ops.unstack(relative, 3))


def _axis(ops: gs.backend.Backend, spec: TargetSpec, achieved: gs.SE3) -> Any:
    assert spec.axis is not None
    return np.asarray(spec.axis, achieved.dtype) if ops.is_jax else ops.vector(spec.axis)


def _delta_translation(ops: Any, achieved: gs.SE3, target: gs.SE3) -> tuple[Any, ...]:
    return tuple(a - b for a, b in zip(achieved.xyz_components, target.xyz_components, strict=True))


def _norm(ops: gs.backend.Backend, components: Sequence[Any]) -> Any:
    return ops.sqrt(sum(c * c for c in components))
