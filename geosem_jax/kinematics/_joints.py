"""The one table of joint types: each type's local transform, Jacobian column and limits.

A joint of the tree moves its child link frame w.r.t. its parent link frame as
``T_parent_child(v) = T_origin @ motion(axis, v)`` (the URDF convention), where ``v`` is the
joint value (``v = q[i]`` for an independent joint, ``multiplier * q[master] + offset`` for a
mimic joint). Every kinematics routine (the unrolled kernel, the vectorised kernel for large
trees, CasADi, the Jacobians, the URDF parser's limit handling, the solvers' wrapping) reads a
type's behaviour from its [`JointType`][] entry in [`JOINT_TYPES`][]; adding a joint type
is adding one entry there.

Evaluation is *folded*: the constant transform in front of the motion (the origin, and any
fixed joints between the last moving joint and this one) is multiplied into the type's
constants once, in float64, when the model is built ([`JointType.fold`][]); at run time
[`JointType.local`][] combines those constants with the joint value. Constants are Python
floats (exact zeros and ones then cost nothing, see ``_numerics.sum_of_products``) or, in the
vectorised kernel, float arrays of shape ``(joints, 1)``; the formulas are the same.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_multiply as _quat_multiply
from geosem_jax._quaternion import quat_rotate as _quat_rotate
from geosem_jax._vector import cross as _cross

__all__ = ["JOINT_TYPES", "REFUSED_JOINT_TYPES", "Folded", "JointType", "joint_type"]

Components = tuple[Any, ...]
"""``(w, x, y, z, tx, ty, tz)`` of a rigid transform (floats, arrays or CasADi expressions)."""


@dataclass(frozen=True)
class Folded:
    """A joint's constants, relative to the frame of its *anchor* (the last moving ancestor).

    ``T_anchor_child(v)`` has rotation ``a cos(v/2) + b sin(v/2)`` and translation ``t0`` for
    an angular joint (``a = q_pre``, ``b = q_pre ⊗ (0, axis)`` for the quaternion ``q_pre`` of
    the constant transform in front of the motion); rotation ``a`` and translation
    ``t0 + v d`` (``d = R(q_pre) axis``) for a prismatic joint; the constant ``a, t0`` for a
    fixed joint. ``axis`` is the unit joint axis in the child frame.
    """

    a: tuple[float, float, float, float]
    b: tuple[float, float, float, float]
    t0: tuple[float, float, float]
    d: tuple[float, float, float]
    axis: tuple[float, float, float]


@dataclass(frozen=True)
class JointType:
    """One kind of joint: what it reads from a URDF and how it moves its child link.

    ``moves``: the joint has one degree of freedom (else it is a constant transform).
    ``angular``: its value is an angle (a rotation about ``axis``; evaluated through the
    half-angle cosine and sine), so ``v`` and ``v + 2 pi`` give the same pose.
    ``limited``: ``<limit lower upper>`` bound it; otherwise the limits are ``(-inf, inf)``
    when it moves (a *continuous* joint, which wraps), ``(0, 0)`` when it does not.
    """

    name: str
    moves: bool
    angular: bool
    limited: bool
    _local: Callable[[Folded, Any], Components]
    _column: Callable[[Any, Any, Any], Components]

    @property
    def wraps(self) -> bool:
        """An unbounded angle: any real value, ``v`` and ``v + 2 pi`` the same configuration."""
        return self.angular and not self.limited

    def limits(self, lower: float, upper: float) -> tuple[float, float]:
        """The position limits of a joint of this type whose ``<limit>`` reads ``lower, upper``."""
        if self.limited:
            return lower, upper
        return (-math.inf, math.inf) if self.moves else (0.0, 0.0)

    def fold(self, pre: Components, axis: tuple[float, float, float]) -> Folded:
        """The constants of ``pre @ motion(axis, v)`` for the constant transform ``pre``."""
        a = cast(tuple[float, float, float, float], tuple(pre[:4]))
        t0 = cast(tuple[float, float, float], tuple(pre[4:]))
        zero4, zero3 = (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        b = _quat_multiply(a, (0.0, *axis)) if self.moves and self.angular else zero4
        d = _quat_rotate(a, axis) if self.moves and not self.angular else zero3
        return Folded(a, _snap_all(b), t0, _snap_all(d), axis)

    def local(self, folded: Folded, value: Any) -> Components:
        """``T_anchor_child``; ``value`` is ``(cos(v/2), sin(v/2))`` if angular, else ``v``."""
        return self._local(folded, value)

    def column(self, axis: Any, origin: Any, point: Any) -> Components:
        """The Jacobian column ``(v, ω)`` of unit joint rate at ``point`` (all in one frame).

        ``axis`` is the joint axis and ``origin`` the child frame's origin (a point on the
        axis), both in the frame of the result; ``point`` is where the velocity is taken.
        """
        return self._column(axis, origin, point)


def _snap_all(values: tuple[Any, ...]) -> Any:
    return tuple(snap(v) for v in values)


SNAP = 1e-14
"""float64 round-off below this, near ``0`` and ``±1``, is rounded to the exact value."""


def snap(value: float) -> float:
    """Round float64 round-off near ``0`` and ``±1`` to the exact value (for folding)."""
    value = float(value)
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) <= SNAP:
            return exact
    return value


def _fixed_local(folded: Folded, value: Any) -> Components:
    return folded.a + folded.t0


def _angular_local(folded: Folded, value: Any) -> Components:
    # exp of a rotation by v about the axis: (cos(v/2), sin(v/2) axis); pre ⊗ that = a c + b s
    c, s = value
    rotation = tuple(_sp((a, c), (b, s)) for a, b in zip(folded.a, folded.b, strict=True))
    return rotation + folded.t0


def _prismatic_local(folded: Folded, value: Any) -> Components:
    # pre @ T(v axis): rotation a, translation t0 + v R(a) axis
    return folded.a + tuple(_sp((t,), (d, value)) for t, d in zip(folded.t0, folded.d, strict=True))


def _no_column(axis: Any, origin: Any, point: Any) -> Components:
    return (0.0,) * 6


def _angular_column(axis: Any, origin: Any, point: Any) -> Components:
    # v = ω × (p - o) with ω = axis
    lever = tuple(_sp((p,), (-1.0, o)) for p, o in zip(point, origin, strict=True))
    return _cross(axis, lever) + tuple(axis)


def _prismatic_column(axis: Any, origin: Any, point: Any) -> Components:
    return tuple(axis) + (0.0, 0.0, 0.0)


JOINT_TYPES: dict[str, JointType] = {
    jt.name: jt
    for jt in (
        JointType("revolute", True, True, True, _angular_local, _angular_column),
        JointType("continuous", True, True, False, _angular_local, _angular_column),
        JointType("prismatic", True, False, True, _prismatic_local, _prismatic_column),
        JointType("fixed", False, False, False, _fixed_local, _no_column),
    )
}
"""The joint types the URDF loader accepts, by their URDF ``type`` name."""

REFUSED_JOINT_TYPES: dict[str, str] = {
    "floating": (
        "a floating joint is a free base, not a joint of the tree: load the tree below its "
        "child link (base=...) and give the base's pose as base_pose=... to "
        "forward_kinematics/pose"
    ),
    "planar": (
        "a planar joint (a mobile base) is not supported: load the tree below its child link "
        "(base=...) and give the base's pose as base_pose=... to forward_kinematics/pose"
    ),
    "spherical": "spherical is not a URDF joint type; model it as three revolute joints",
}
"""Joint types that exist but are refused, with what to do instead."""


def joint_type(name: str) -> JointType:
    """The entry of [`JOINT_TYPES`][] for a URDF type name (``KeyError`` if none)."""
    return JOINT_TYPES[name]
