"""The one table of joint types: each type's local transform, Jacobian column and limits.

A joint of the tree moves its child link frame w.r.t. its parent link frame as
``T_parent_child(v) = T_origin @ motion(axis, v)`` (the URDF convention), where ``v`` is the
joint value (``v = q[i]`` for an independent joint, ``multiplier * q[master] + offset`` for a
mimic joint). Every kinematics routine (the unrolled kernel, the vectorised kernel for large
trees, CasADi, the Jacobians, the URDF parser's limit handling, the solvers' wrapping) reads a
type's behaviour from its [`JointType`][] entry in [`JOINT_TYPES`][]; adding a joint type
is adding one entry there.

A type has ``nq`` configuration numbers and ``nv`` velocities (``JointType.nq``,
``JointType.nv``): one each for revolute, continuous and prismatic joints; none for a
fixed joint; a unit quaternion ``(qw, qx, qy, qz)`` and 3 angular velocities for ``spherical``;
``(x, y, z, qw, qx, qy, qz)`` (MuJoCo's free-joint ``qpos`` order) and 6 velocities ``(v, ω)``
for ``floating``; ``(x, y, θ)`` in the joint frame's xy-plane and ``(vx, vy, ωz)`` for
``planar``. The velocity of every joint is the twist of its child w.r.t. its parent at the
child's origin in the child's frame (pinocchio's ``"local"`` joint velocity; for a 1-dof
joint the joint rate), ``twist = S @ v`` with ``S`` = ``JointType.motion_subspace``.
The configuration-space maths of each type (``integrate``, ``difference``, ...) is in
``_configuration``.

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

import numpy as np

from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_multiply as _quat_multiply
from geosem_jax._quaternion import quat_rotate as _quat_rotate
from geosem_jax._vector import cross as _cross

__all__ = [
    "JOINT_TYPES",
    "REFUSED_JOINT_TYPES",
    "URDF_JOINT_TYPES",
    "Folded",
    "JointType",
    "joint_type",
]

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
    ``nq``/``nv``: the numbers of configuration values and velocities; ``q_components`` and
    ``v_components`` name them (empty for a 1-dof joint, whose one value is the joint's).
    ``subspace``: the columns of the motion subspace as ``(kind, axis)`` with kind
    ``"angular"`` or ``"linear"`` and ``axis`` a unit vector of the child frame (``None``: the
    joint axis).
    """

    name: str
    moves: bool
    angular: bool
    limited: bool
    _local: Callable[..., Components]
    _column: Callable[[Any, Any, Any], Components]
    nq: int = 1
    nv: int = 1
    q_components: tuple[str, ...] = ()
    v_components: tuple[str, ...] = ()
    subspace: tuple[tuple[str, tuple[float, float, float] | None], ...] = ()

    @property
    def scalar(self) -> bool:
        """One configuration number that is the joint value (revolute, continuous,
        prismatic): the types of the half-angle and vectorised kernels, and of mimic joints."""
        return self.moves and not self.q_components

    @property
    def q_angular(self) -> tuple[bool, ...]:
        """Per configuration number: it is an angle (``q`` and ``q + 2 pi`` the same pose)."""
        return (self.angular,) if self.scalar else tuple(c == "theta" for c in self.q_components)

    @property
    def q_wraps(self) -> tuple[bool, ...]:
        """Per configuration number: an unbounded angle (continuous joint, planar ``θ``)."""
        return (self.wraps,) if self.scalar else tuple(c == "theta" for c in self.q_components)

    def q_limits(self, lower: float, upper: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The limits of the ``nq`` configuration numbers (a 1-dof joint's from ``lower``,
        ``upper``; positions unbounded; quaternion components in ``[-1, 1]``, as pinocchio)."""
        if not self.q_components:
            low, high = self.limits(lower, upper)
            return ((low,), (high,)) if self.moves else ((), ())
        lows = tuple(-1.0 if c in _QUATERNION else -math.inf for c in self.q_components)
        return lows, tuple(-v for v in lows)

    def motion_subspace(self, axis: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> np.ndarray:
        """``S``, float64 ``(6, nv)``: the twist ``(v, ω)`` of the child w.r.t. the parent, at
        the child's origin in the child frame, is ``S @ v`` (``axis``: the joint axis in the
        child frame, for 1-dof types)."""
        s = np.zeros((6, self.nv))
        for k, (kind, direction) in enumerate(self.subspace):
            row = 3 if kind == "angular" else 0
            s[row : row + 3, k] = axis if direction is None else direction
        return s

    def columns(self, rotation: Any, origin: Any, point: Any, axis: Any) -> list[Components]:
        """The ``nv`` Jacobian columns ``(v, ω)`` at ``point`` of the joint whose child frame
        has orientation ``rotation`` (a quaternion) and origin ``origin`` (all in the frame of
        the result; ``axis``: the joint axis in the child frame)."""
        out = []
        for kind, direction in self.subspace:
            world = _quat_rotate(rotation, axis if direction is None else direction)
            column = _angular_column if kind == "angular" else _prismatic_column
            out.append(column(world, origin, point))
        return out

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
        b = _quat_multiply(a, (0.0, *axis)) if self.scalar and self.angular else zero4
        d = _quat_rotate(a, axis) if self.scalar and not self.angular else zero3
        return Folded(a, _snap_all(b), t0, _snap_all(d), axis)

    def local(self, folded: Folded, value: Any, ops: Any = None) -> Components:
        """``T_anchor_child``; ``value`` is ``(cos(v/2), sin(v/2))`` if angular, else ``v``
        (1-dof types), or the ``nq`` configuration numbers (other moving types, whose
        formulas take the backend ``ops``; a quaternion is normalised first, as MuJoCo does)."""
        if self.q_components:
            return cast(Components, self._local(folded, value, ops))
        return cast(Components, self._local(folded, value))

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


def _unit_quaternion(ops: Any, q: Components) -> Components:
    # q / |q|, as MuJoCo's mj_kinematics normalises ball and free joint quaternions
    norm_sq = _sp(*((c, c) for c in q))
    inv = 1.0 / ops.sqrt(norm_sq)
    return tuple(c * inv for c in q)


def _rotated(a: Any, v: Components) -> Components:
    # R(a) v for a constant quaternion a (nothing to compute for the identity)
    return tuple(v) if tuple(a) == (1.0, 0.0, 0.0, 0.0) else _quat_rotate(a, v)


def _premultiplied(a: Any, q: Components) -> Components:
    return tuple(q) if tuple(a) == (1.0, 0.0, 0.0, 0.0) else _quat_multiply(a, q)


def _translated(t0: tuple[float, ...], d: Components) -> Components:
    return tuple(_sp((t,), (1.0, x)) for t, x in zip(t0, d, strict=True))


def _spherical_local(folded: Folded, value: Any, ops: Any) -> Components:
    # pre @ (R(q), 0)
    return _premultiplied(folded.a, _unit_quaternion(ops, value)) + tuple(folded.t0)


def _floating_local(folded: Folded, value: Any, ops: Any) -> Components:
    # pre @ (R(q), p) with value = (x, y, z, qw, qx, qy, qz)
    rotation = _premultiplied(folded.a, _unit_quaternion(ops, value[3:]))
    return rotation + _translated(folded.t0, _rotated(folded.a, value[:3]))


def _planar_local(folded: Folded, value: Any, ops: Any) -> Components:
    # pre @ (Rz(θ), (x, y, 0)) with value = (x, y, θ)
    x, y, theta = value
    half = 0.5 * theta
    turn = (ops.cos(half), 0.0, 0.0, ops.sin(half))
    rotation = _premultiplied(folded.a, turn) if tuple(folded.a) != (1.0, 0.0, 0.0, 0.0) else turn
    return rotation + _translated(folded.t0, _rotated(folded.a, (x, y, 0.0)))


def _no_column(axis: Any, origin: Any, point: Any) -> Components:
    return (0.0,) * 6


def _angular_column(axis: Any, origin: Any, point: Any) -> Components:
    # v = ω × (p - o) with ω = axis
    lever = tuple(_sp((p,), (-1.0, o)) for p, o in zip(point, origin, strict=True))
    return _cross(axis, lever) + tuple(axis)


def _prismatic_column(axis: Any, origin: Any, point: Any) -> Components:
    return tuple(axis) + (0.0, 0.0, 0.0)


_EX, _EY, _EZ = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_ANGULAR3 = (("angular", _EX), ("angular", _EY), ("angular", _EZ))
_LINEAR3 = (("linear", _EX), ("linear", _EY), ("linear", _EZ))
_QUATERNION = ("qw", "qx", "qy", "qz")

JOINT_TYPES: dict[str, JointType] = {
    jt.name: jt
    for jt in (
        JointType(
            "revolute", True, True, True, _angular_local, _angular_column,
            subspace=(("angular", None),),
        ),
        JointType(
            "continuous", True, True, False, _angular_local, _angular_column,
            subspace=(("angular", None),),
        ),
        JointType(
            "prismatic", True, False, True, _prismatic_local, _prismatic_column,
            subspace=(("linear", None),),
        ),
        JointType("fixed", False, False, False, _fixed_local, _no_column, nq=0, nv=0),
        JointType(
            "spherical", True, False, False, _spherical_local, _no_column, nq=4, nv=3,
            q_components=_QUATERNION, v_components=("wx", "wy", "wz"), subspace=_ANGULAR3,
        ),
        JointType(
            "floating", True, False, False, _floating_local, _no_column, nq=7, nv=6,
            q_components=("x", "y", "z", *_QUATERNION),
            v_components=("vx", "vy", "vz", "wx", "wy", "wz"),
            subspace=_LINEAR3 + _ANGULAR3,
        ),
        JointType(
            "planar", True, False, False, _planar_local, _no_column, nq=3, nv=3,
            q_components=("x", "y", "theta"), v_components=("vx", "vy", "wz"),
            subspace=(("linear", _EX), ("linear", _EY), ("angular", _EZ)),
        ),
    )
}  # fmt: skip
"""Every joint type of the kinematics, by name (the URDF ``type`` name where URDF has it)."""

URDF_JOINT_TYPES: tuple[str, ...] = (
    "revolute", "continuous", "prismatic", "fixed", "floating", "planar",
)  # fmt: skip
"""The joint types a URDF may declare (``spherical`` comes from MJCF ``ball`` joints)."""

REFUSED_JOINT_TYPES: dict[str, str] = {
    "spherical": (
        "spherical is not a URDF joint type; model it as three revolute joints, or load an "
        "MJCF model (a ball joint) with KinematicTree.from_mjcf"
    ),
}
"""Joint types that exist but are refused by the URDF loader, with what to do instead."""


def joint_type(name: str) -> JointType:
    """The entry of [`JOINT_TYPES`][] for a URDF type name (``KeyError`` if none)."""
    return JOINT_TYPES[name]
