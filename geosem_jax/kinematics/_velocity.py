"""The velocity pass over a tree model: link twists, spatial accelerations, Jacobians in every
representation and their time derivatives, on components (JAX arrays or CasADi expressions).

The pass accumulates, in tree order, the twist of every needed link w.r.t. the base *at the
base origin, in the base frame* (pinocchio's ``WORLD``): there, a joint adds its screw ``S q̇``
to its parent's twist, ``V_child = V_parent + S q̇``, with ``S = (o × a, a)`` for a revolute
joint of axis ``a`` through ``o`` and ``(a, 0)`` for a prismatic one (the joint-type table's
column at the base origin). The spatial acceleration adds ``S q̈ + (V_child ×ₘ S) q̇`` (the
derivative of a screw fixed to a moving body is ``V ×ₘ S``); the world Jacobian's time
derivative has the columns ``V_child ×ₘ S``. A mimic joint's rate is its multiplier times its
master's. Each result is then brought to the representation asked for:

| representation | Twist | coordinates from the world ones |
|---|---|---|
| ``"world"`` | ``Twist(b\\|L,B,[b])`` | themselves |
| ``"local_world_aligned"`` | ``Twist(l\\|L,B,[b])`` | at the link origin ``t``: ``v + ω × t`` |
| ``"local"`` | ``Twist(l\\|L,B,[l])`` | ``Ad_T⁻¹``: also rotated into the link frame |

Spatial accelerations change representation by the same rules (pinocchio's frame
accelerations). The Jacobian time derivative is the time derivative of the Jacobian *matrix*
of that representation (pinocchio's ``getFrameJacobianTimeVariation``), which adds to the
transformed world one ``-V_b ×ₘ J_local`` (local) or ``-(ṫ × ω_J, 0)`` (local world aligned).
"""

from collections.abc import Iterable
from typing import Any

import jax.numpy as jnp

from geosem_jax import _rules
from geosem_jax._backend import Backend
from geosem_jax._kinds import class_of
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_conjugate, quat_rotate, quat_to_matrix_rows
from geosem_jax._semantics import (
    OrientationCoordinatesSemantics,
    PositionCoordinatesSemantics,
    TwistCoordinatesSemantics,
)
from geosem_jax._spatial import (
    classical_components,
    components_act_twist_inverse,
    components_ad,
)
from geosem_jax._vector import cross
from geosem_jax.kinematics._kernels import materialize
from geosem_jax.kinematics._model import IDENTITY, Model

__all__ = [
    "REPRESENTATIONS",
    "check_representation",
    "columns_in",
    "columns_matrix",
    "rate_columns",
    "representation_semantics",
    "to_representation",
    "world_motion",
]

Components = tuple[Any, ...]
ZERO6: Components = (0.0,) * 6
ORIGIN = (0.0, 0.0, 0.0)

REPRESENTATIONS = ("local_world_aligned", "local", "world")
"""The representations by pinocchio's names (``LOCAL_WORLD_ALIGNED``, ``LOCAL``, ``WORLD``)."""


def check_representation(representation: str) -> str:
    """``representation`` if it is one of [`REPRESENTATIONS`][], else ``ValueError``."""
    if representation not in REPRESENTATIONS:
        raise ValueError(
            f"representation must be one of {', '.join(map(repr, REPRESENTATIONS))} "
            f"(pinocchio's LOCAL_WORLD_ALIGNED, LOCAL, WORLD), got {representation!r}"
        )
    return representation


def representation_semantics(
    lwa: TwistCoordinatesSemantics,
    labels: tuple[str, str],
    base_labels: tuple[str, str],
    representation: str,
) -> TwistCoordinatesSemantics:
    """The twist semantics of a link in ``representation``, derived from the
    local-world-aligned ``Twist(l|L,B,[b])`` by the Twist rules (checked):
    ``change_point(Position(b|L,l|L,[b]))`` for ``"world"``,
    ``change_coordinate_frame(Orientation([b]|B,[l]|L,[l]))`` for ``"local"``."""
    check_representation(representation)
    frame, body = labels
    base_frame, base_body = base_labels
    if representation == "world":
        position = PositionCoordinatesSemantics(base_frame, body, frame, body, base_frame)
        return _rules.change_point_semantics(lwa, position)
    if representation == "local":
        orientation = OrientationCoordinatesSemantics(base_frame, base_body, frame, body, frame)
        return _rules.change_coordinate_frame_semantics(lwa, orientation)
    return lwa


def as_kind(semantics: Any, kind: str) -> Any:
    """The coordinate semantics of ``kind`` with the labels of ``semantics`` (a twist's)."""
    return class_of(kind, True)._new(semantics.labels)


# --------------------------------------------------------------------------- component algebra


def _add(a: Components, b: Components) -> Components:
    return tuple(_sp((x,), (y,)) for x, y in zip(a, b, strict=True))


def _scaled(a: Components, s: Any) -> Components:
    return tuple(_sp((x, s)) for x in a)


def _neg(a: Components) -> Components:
    return tuple(_sp((-1.0, x)) for x in a)


def _mat_vec(rows: Any, v: Components) -> Components:
    return tuple(_sp((r[0], v[0]), (r[1], v[1]), (r[2], v[2])) for r in rows)


def to_representation(pose: Components, xi: Components, representation: str) -> Components:
    """A twist or spatial acceleration at the base origin in the base frame (``world``)
    in ``representation`` for the link at ``pose`` (``T_base_link``)."""
    if representation == "world":
        return xi
    if representation == "local":
        return components_act_twist_inverse(pose, xi)
    return _add(xi[:3], cross(xi[3:], pose[4:])) + tuple(xi[3:])


def columns_in(
    pose: Components, columns: list[Components], representation: str
) -> list[Components]:
    """Local-world-aligned Jacobian columns (at the link origin ``t``, in the base frame) in
    ``representation``: ``v - ω × t`` (world) or rotated into the link frame (local)."""
    if representation == "local_world_aligned":
        return columns
    out = []
    # Rᵀ as a matrix: 9 products per rotated vector, not a quaternion rotation's 15. (Not
    # materialised: that costs XLA:CPU more bytes than it saves flops, 10.5 vs 10.1 kB per
    # configuration of the humanoid's Jacobian, against 9.4 kB for local_world_aligned.)
    rows = quat_to_matrix_rows(quat_conjugate(pose[:4])) if representation == "local" else None
    for column in columns:
        if all(isinstance(c, float) and c == 0.0 for c in column):
            out.append(column)
        elif representation == "local":
            out.append(_mat_vec(rows, column[:3]) + _mat_vec(rows, column[3:]))
        else:
            out.append(_add(column[:3], cross(pose[4:], column[3:])) + tuple(column[3:]))
    return out


# --------------------------------------------------------------------------- the pass


def _needed(model: Model, links: Iterable[str]) -> list[int]:
    needed = model.needed(links)
    for link in links:
        if link != model.base:
            needed.update(model.steps[model.step_of[link]].moving_path)
    return sorted(needed)


def world_motion(
    model: Model,
    ops: Backend,
    q: Components,
    qdot: Components,
    qddot: Components | None,
    links: tuple[str, ...],
) -> tuple[dict[str, Components], dict[str, Components], dict[str, Components], dict[int, Any]]:
    """Poses, twists and (with ``qddot``) spatial accelerations of ``links`` w.r.t. the base,
    the motion ones at the base origin in the base frame; and, per moving step on their paths,
    ``(screw, twist of its child)`` for the Jacobian and its derivative."""
    frames = model.frames(ops, q, links, with_moving=True)
    twists: dict[int, Components] = {}
    accelerations: dict[int, Components] = {}
    screws: dict[int, Any] = {}
    for index in _needed(model, links):
        step = model.steps[index]
        v0 = ZERO6 if step.anchor < 0 else twists[step.anchor]
        a0 = ZERO6 if step.anchor < 0 or qddot is None else accelerations[step.anchor]
        if not step.kind.moves:
            twists[index], accelerations[index] = v0, a0
            continue
        frame = frames[step.link]
        if step.kind.scalar:
            axis = quat_rotate(frame[:4], step.folded.axis)
            joint_screws = [step.kind.column(axis, frame[4:], ORIGIN)]
            multiplier = step.multiplier
        else:  # its nv screws: the motion subspace (constant in the child frame)
            joint_screws = step.kind.columns(frame[:4], frame[4:], ORIGIN, step.folded.axis)
            multiplier = 1.0
        rates = [_sp((multiplier, qdot[step.v_column + k])) for k in range(len(joint_screws))]
        twist = v0
        for screw, rate in zip(joint_screws, rates, strict=True):
            twist = _add(twist, _scaled(screw, rate))
        twists[index] = twist
        screws[index] = [(screw, twist) for screw in joint_screws]
        if qddot is not None:
            acceleration = a0
            for k, (screw, rate) in enumerate(zip(joint_screws, rates, strict=True)):
                rate2 = _sp((multiplier, qddot[step.v_column + k]))
                bias = components_ad(twist, screw)
                acceleration = _add(_add(acceleration, _scaled(screw, rate2)), _scaled(bias, rate))
            accelerations[index] = acceleration
    poses, v_out, a_out = {}, {}, {}
    for link in links:
        if link == model.base:
            poses[link], v_out[link], a_out[link] = IDENTITY, ZERO6, ZERO6
            continue
        index = model.step_of[link]
        poses[link] = frames[link]
        v_out[link] = twists[index]
        a_out[link] = accelerations.get(index, ZERO6)
    return poses, v_out, a_out, screws


def rate_columns(
    model: Model,
    link: str,
    pose: Components,
    twist_world: Components,
    screws: dict[int, Any],
    columns: list[Components],
    representation: str,
) -> list[Components]:
    """The columns of the time derivative of the Jacobian of ``link`` in ``representation``
    (``columns``: its Jacobian's columns in that representation)."""
    world: list[Components] = [ZERO6 for _ in range(model.dof)]
    if link != model.base:
        for index in model.steps[model.step_of[link]].moving_path:
            step = model.steps[index]
            multiplier = step.multiplier if step.kind.scalar else 1.0
            for k, (screw, child_twist) in enumerate(screws[index]):
                rate = _scaled(components_ad(child_twist, screw), multiplier)
                world[step.v_column + k] = _add(world[step.v_column + k], rate)
    if representation == "world":
        return world
    out = []
    if representation == "local":
        body_twist = components_act_twist_inverse(pose, twist_world)
        for dj, column in zip(world, columns, strict=True):
            moved = components_act_twist_inverse(pose, dj)
            out.append(_add(moved, _neg(components_ad(body_twist, column))))
        return out
    origin_velocity = to_representation(pose, twist_world, representation)[:3]
    for dj, column in zip(world, columns, strict=True):
        moved = to_representation(pose, dj, representation)
        extra = cross(origin_velocity, column[3:])
        out.append(_add(moved[:3], _neg(extra)) + tuple(moved[3:]))
    return out


def classical(acceleration: Components, twist: Components) -> Components:
    """``a + ω × v``."""
    return classical_components(acceleration, twist)


def columns_matrix(
    ops: Backend,
    columns: list[Components],
    batch: tuple[int, ...],
    dtype: Any,
    like: Any,
) -> Any:
    """The ``(*batch, 6, dof)`` matrix (JAX) or ``6 x dof`` CasADi matrix of ``columns``."""
    dof = len(columns)
    rows = [
        materialize(ops, tuple(column[row] for column in columns), batch, dtype, like)
        for row in range(6)
    ]
    if not ops.is_jax:
        if dof == 0:
            import casadi

            return casadi.SX(6, 0)
        return ops.matrix(rows)
    if dof == 0:
        return jnp.zeros((*batch, 6, 0), dtype)
    flat = jnp.stack([entry for row in rows for entry in row], axis=0)
    return jnp.moveaxis(flat, 0, -1).reshape(*batch, 6, dof)
