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

import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import computed_once
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_multiply as _quat_multiply
from geosem_jax._quaternion import quat_rotate as _quat_rotate
from geosem_jax._vector import cross as _cross
from geosem_jax.kinematics._kernels import cos_sin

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
    motion: "ScalarMotion | ConfigurationMotion"
    """The batched formula of the level kernel (``_levels``) for joints of this type: types
    sharing one formula are evaluated together, one formula per depth of the tree."""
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
    return tuple(v) if _is_identity(a) else _quat_rotate(a, v)


def _premultiplied(a: Any, q: Components) -> Components:
    return tuple(q) if _is_identity(a) else _quat_multiply(a, q)


def _is_identity(a: Any) -> bool:
    return all(isinstance(c, float) for c in a) and tuple(a) == (1.0, 0.0, 0.0, 0.0)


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
    rotation = _premultiplied(folded.a, turn)
    return rotation + _translated(folded.t0, _rotated(folded.a, (x, y, 0.0)))


class ScalarMotion:
    """The level kernel's one formula for the joint types of one scalar (or none):
    revolute, continuous, prismatic and fixed.

    For ``k`` steps at once: rotation ``a cos(v/2) + b sin(v/2)`` and translation ``t0 + v d``
    from the folded constants (`Folded`), with ``cos = 1`` for the non-angular types and
    ``v = 0`` for fixed ones (whose ``b`` and ``d`` are exact zeros, as an angular joint's ``d``
    and a prismatic joint's ``b``). Arrays are in the level kernel's tiled layout
    ``(M, k, T)``: the batch of ``M * T`` configurations in ``M`` tiles of ``T`` lanes, the
    steps on the middle axis (see ``_levels``).

    A joint type of another shape (several values, ``nq != nv``) brings its own formula object
    with the same three methods: `values` (the joint data of all its steps, computed
    once from ``q``), `constants` and `local` (the transforms of a contiguous
    slice of those steps).
    """

    name = "scalar"

    def values(self, q: Any, steps: list[Any], dtype: Any) -> Any:
        """``(cos(v/2), sin(v/2), v)`` of the ``steps`` as one materialised ``(3, M, k, T)``
        array, from the tiled joint vector ``q`` ``(M, dof, T)``; ``step.column`` is the
        offset of the step's value in ``q`` (``-1``: fixed, value 0)."""
        dof = q.shape[1]
        columns = np.array([s.column if s.column >= 0 else dof for s in steps], np.int64)
        if np.all(columns < dof) and np.array_equal(
            columns, np.arange(columns[0], columns[0] + len(columns))
        ):
            picked = q[:, int(columns[0]) : int(columns[0]) + len(columns)]
        else:
            padded = jnp.concatenate([q, jnp.zeros((q.shape[0], 1, q.shape[2]), q.dtype)], 1)
            picked = padded[:, columns]
        multiplier = np.array([s.multiplier if s.column >= 0 else 0.0 for s in steps])
        offset = np.array([s.offset if s.column >= 0 else 0.0 for s in steps])
        if np.all(multiplier[columns < dof] == 1.0) and np.all(offset == 0.0):
            v = picked
        else:
            v = jnp.asarray(multiplier[:, None], dtype) * picked + jnp.asarray(
                offset[:, None], dtype
            )
        v = v.astype(dtype)
        cos, sin = cos_sin(0.5 * v)
        angular = np.array([s.kind.moves and s.kind.angular for s in steps])
        if not np.all(angular):
            cos = jnp.where(jnp.asarray(angular[:, None]), cos, 1.0)
        return computed_once(jnp.stack([cos, sin, v]))

    def constants(self, steps: list[Any], dtype: Any) -> dict[str, Any]:
        """The folded constants ``a``, ``b`` (4 arrays ``(k, 1)`` each), ``t0``, ``d`` (3 each)
        of the ``steps`` (NumPy, ``dtype``)."""

        def stack(field: str, width: int) -> tuple[Any, ...]:
            values = np.array([getattr(s.folded, field) for s in steps], np.float64)
            return tuple(values[:, k, None].astype(dtype) for k in range(width))

        return {"a": stack("a", 4), "b": stack("b", 4), "t0": stack("t0", 3), "d": stack("d", 3)}

    def local(self, values: Any, constants: dict[str, Any], rows: slice) -> Components:
        """``T_anchor_child`` of the steps ``rows`` (7 arrays ``(M, k, T)``; constants that
        are all ``0`` or all ``±1`` on the slice are folded away)."""
        cos, sin, v = values[0, :, rows], values[1, :, rows], values[2, :, rows]
        a = [_dropping_zeros(c[rows]) for c in constants["a"]]
        b = [_dropping_zeros(c[rows]) for c in constants["b"]]
        t0 = [_dropping_zeros(c[rows]) for c in constants["t0"]]
        d = [_dropping_zeros(c[rows]) for c in constants["d"]]
        rotation = tuple(_sp((ak, cos), (bk, sin)) for ak, bk in zip(a, b, strict=True))
        translation = tuple(_sp((tk,), (dk, v)) for tk, dk in zip(t0, d, strict=True))
        return rotation + translation


def _dropping_zeros(constant: Any) -> Any:
    """A constant array as is, or the Python float it is when all its entries are equal to
    ``0`` or ``1`` (so `sum_of_products` folds it)."""

    flat = np.asarray(constant).reshape(-1)
    if flat.size and np.all(flat == flat[0]) and float(flat[0]) in (0.0, 1.0, -1.0):
        return float(flat[0])
    return jnp.asarray(constant)


SCALAR_MOTION = ScalarMotion()


class ConfigurationMotion:
    """The level kernel's formula for a joint type whose configuration is not one number
    (``spherical``, ``floating``, ``planar``), in the layout of `ScalarMotion`.

    `values` turns each step's ``nq`` numbers into a unit quaternion and a translation
    ``(w, x, y, z, px, py, pz)`` (``(7, M, k, T)``): the normalised quaternion of a spherical
    or floating joint (as ``mj_kinematics``), ``(cos(θ/2), 0, 0, sin(θ/2))`` and ``(x, y, 0)``
    of a planar one; `local` is then ``(a ⊗ quat, t0 + R(a) p)`` with the folded constants.
    """

    def __init__(self, name: str) -> None:
        self.name = name

    def values(self, q: Any, steps: list[Any], dtype: Any) -> Any:
        """``(7, M, k, T)``: each step's rotation and translation, from the tiled ``q``
        ``(M, nq, T)`` (``step.column``: the offset of its first number)."""
        width = {"spherical": 4, "floating": 7, "planar": 3}[self.name]
        index = np.array([[s.column + j for j in range(width)] for s in steps], np.int64)
        picked = jnp.moveaxis(q[:, index], 2, 0).astype(dtype)  # (width, M, k, T)
        zero = jnp.zeros_like(picked[0])
        if self.name == "planar":
            cos, sin = cos_sin(0.5 * picked[2])
            parts = [cos, zero, zero, sin, picked[0], picked[1], zero]
        else:
            quat = picked[3:7] if self.name == "floating" else picked
            quat = quat / jnp.sqrt(jnp.sum(quat * quat, axis=0, keepdims=True))
            position = list(picked[:3]) if self.name == "floating" else [zero, zero, zero]
            parts = [*quat, *position]
        return computed_once(jnp.stack(parts))

    def constants(self, steps: list[Any], dtype: Any) -> dict[str, Any]:
        """The folded constants ``a`` (4 arrays ``(k, 1)``) and ``t0`` (3) of the ``steps``."""

        def stack(field: str, width: int) -> tuple[Any, ...]:
            values = np.array([getattr(s.folded, field) for s in steps], np.float64)
            return tuple(values[:, k, None].astype(dtype) for k in range(width))

        return {"a": stack("a", 4), "t0": stack("t0", 3)}

    def local(self, values: Any, constants: dict[str, Any], rows: slice) -> Components:
        """``T_anchor_child`` of the steps ``rows``: ``(a ⊗ quat, t0 + R(a) p)``."""
        quat = tuple(values[k, :, rows] for k in range(4))
        position = tuple(values[k, :, rows] for k in range(4, 7))
        a = tuple(_dropping_zeros(c[rows]) for c in constants["a"])
        t0 = tuple(_dropping_zeros(c[rows]) for c in constants["t0"])
        rotation = _premultiplied(a, quat)
        moved = _rotated(a, position)
        return rotation + tuple(_sp((t,), (1.0, m)) for t, m in zip(t0, moved, strict=True))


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
        JointType("revolute", True, True, True, _angular_local, _angular_column, SCALAR_MOTION,
                  subspace=(("angular", None),)),
        JointType("continuous", True, True, False, _angular_local, _angular_column, SCALAR_MOTION,
                  subspace=(("angular", None),)),
        JointType("prismatic", True, False, True, _prismatic_local, _prismatic_column,
                  SCALAR_MOTION, subspace=(("linear", None),)),
        JointType("fixed", False, False, False, _fixed_local, _no_column, SCALAR_MOTION,
                  nq=0, nv=0),
        JointType(
            "spherical", True, False, False, _spherical_local, _no_column,
            ConfigurationMotion("spherical"), nq=4, nv=3,
            q_components=_QUATERNION, v_components=("wx", "wy", "wz"), subspace=_ANGULAR3,
        ),
        JointType(
            "floating", True, False, False, _floating_local, _no_column,
            ConfigurationMotion("floating"), nq=7, nv=6,
            q_components=("x", "y", "z", *_QUATERNION),
            v_components=("vx", "vy", "vz", "wx", "wy", "wz"),
            subspace=_LINEAR3 + _ANGULAR3,
        ),
        JointType(
            "planar", True, False, False, _planar_local, _no_column,
            ConfigurationMotion("planar"), nq=3, nv=3,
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
