"""Kinematic chains from URDF: forward kinematics and geometric Jacobians with semantics.

The forward kinematics is written once, on components (``w, x, y, z, tx, ty, tz``), with the
sines and cosines taken from the backend of ``q`` (:func:`~geosem_jax._backend.backend_for`),
so the same code serves batched JAX arrays and CasADi ``SX``/``MX`` column vectors.

Speed comes from the structure of a URDF chain, resolved in Python before anything is traced:

- every joint's constant origin (and any fixed joints before it) is folded, in float64, into
  the joint: a revolute joint's local rotation is ``A cos(q/2) + B sin(q/2)`` for constant
  quaternions ``A = q_origin`` and ``B = q_origin ⊗ (0, axis)``, its translation a constant;
  a prismatic joint's rotation is constant and its translation ``t0 + q d``;
- constants are plain Python floats, and the kernels below multiply and add through a tiny
  *constant-aware* sum of products that drops exact zeros, skips multiplications by ``±1`` and
  folds constant terms. Axis-aligned axes and zero-rpy origins (the common case) thus cost
  nothing, and the traced graph holds only the arithmetic that the numbers need;
- ``cos(q/2)`` and ``sin(q/2)`` come from one shared range reduction and two short
  polynomials (:func:`_cos_sin`), ~18x faster than XLA:CPU's ``cos``/``sin`` beyond
  ``|x| > pi/4``, and each is evaluated once (``_backend.computed_once``) instead of once
  per fused output.

Alternatives measured (shipped robot, N = 1e5 float32, 2-core CPU, ``jax.jit(chain.pose)``):
plain ``jnp.cos``/``jnp.sin`` re-evaluated in every output fusion ~3-6 M poses/s; evaluated
once ~12-15 M/s; with :func:`_cos_sin` ~25-35 M/s (``benchmarks/kinematics.py``). The
Jacobian is packed entry-major then transposed (2x faster than stacking on the minor axes).
SE3 stores one packed ``(N, 8)`` array, written by a single fusion that would recompute the
whole chain for each of its 7 entries (10 M/s); so the running transform is materialised after
every moving joint (``computed_once``), ~50 M/s. (With the earlier one-leaf-per-component
storage, that materialisation was slower: more memory traffic than the arithmetic it saved.)
The half-angle cosines and sines of all joints are computed and materialised as one stacked
array (one kernel instead of two per joint), and up to ``_STACKED_ANCHORS_MAX_BATCH``
configurations so is each running transform: at N = 1e3 XLA:CPU's per-kernel launch cost
dominated (FK 192 -> 97 µs), at N = 1e5 the tip pose went 1.91 -> 1.62 ms.
"""

import decimal
import math
import os
from collections.abc import Mapping
from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike
from jaxtyping import Array, Float

from geosem_jax._backend import Backend, backend_for, is_casadi, is_concrete
from geosem_jax._backend import computed_once as _computed_once
from geosem_jax._labels import validate_label
from geosem_jax._numerics import horner
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._relations import Pose, Twist
from geosem_jax._se3 import SE3
from geosem_jax._se3 import se3_compose as _compose
from geosem_jax._semantics import PoseCoordinatesSemantics, TwistCoordinatesSemantics
from geosem_jax._so3 import _quat_zyx
from geosem_jax._so3 import cross as _cross
from geosem_jax._so3 import quat_multiply as _quat_multiply
from geosem_jax._so3 import quat_rotate as _quat_rotate
from geosem_jax._urdf import UrdfJoint, UrdfModel, chain_joints, parse_urdf

__all__ = ["JointJacobian", "KinematicChain"]

Quat = tuple[Any, ...]
"""``(w, x, y, z)``: Python floats (exact constants) or arrays / CasADi expressions."""
Vec3 = tuple[Any, ...]
Components = tuple[Any, ...]
"""``(w, x, y, z, tx, ty, tz)`` of a rigid transform."""
JointValues = Float[ArrayLike, "*batch dof"] | Any  # noqa: F722
"""Joint positions or velocities ``(*batch, dof)``, or a CasADi ``dof x 1`` vector."""

_SNAP = 1e-14


def _snap(value: float) -> float:
    """Round float64 round-off near ``0`` and ``±1`` to the exact value (for folding)."""
    value = float(value)
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) <= _SNAP:
            return exact
    return value


def _snapped(values: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(_snap(v) for v in values)


_IDENTITY: Components = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------------------------
# cos and sin of the half joint angles
# ---------------------------------------------------------------------------------------------


def _split_half_pi(bits: int, dtype: Any) -> tuple[float, float, float]:
    """``pi/2 = c1 + c2 + c3`` (Cody-Waite): ``c1``, ``c2`` of ``bits`` significant bits.

    With ``|k| < 2**(mantissa - bits)`` the products ``k * c1`` and ``k * c2`` are exact, so
    ``x - k c1 - k c2 - k c3`` is ``x mod pi/2`` to about the precision of ``dtype``.
    """
    decimal.getcontext().prec = 60
    rest = decimal.Decimal(_PI_DIGITS) / 2
    parts = []
    for _ in range(2):
        mantissa, exponent = math.frexp(float(rest))
        head = decimal.Decimal(round(mantissa * 2**bits)) * decimal.Decimal(2) ** (exponent - bits)
        parts.append(float(head))
        rest -= head
    parts.append(float(np.asarray(float(rest), dtype)))
    return parts[0], parts[1], parts[2]


_PI_DIGITS = "3.14159265358979323846264338327950288419716939937510582097494459230781640629"
_HALF_PI_PARTS = {
    np.dtype(np.float32): _split_half_pi(12, np.float32),
    np.dtype(np.float64): _split_half_pi(33, np.float64),
}
# Taylor coefficients of sin(r)/r and cos(r) in r**2 on |r| <= pi/4: truncation error
# (pi/4)**11/11! = 2e-9 (float32) and (pi/4)**17/17! = 5e-17 (float64).
_SIN_SERIES = {
    np.dtype(np.float32): [(-1) ** k / math.factorial(2 * k + 1) for k in range(5)],
    np.dtype(np.float64): [(-1) ** k / math.factorial(2 * k + 1) for k in range(8)],
}
_COS_SERIES = {
    np.dtype(np.float32): [(-1) ** k / math.factorial(2 * k) for k in range(6)],
    np.dtype(np.float64): [(-1) ** k / math.factorial(2 * k) for k in range(9)],
}


@jax.custom_jvp
def _cos_sin(x: jax.Array) -> tuple[jax.Array, jax.Array]:
    """``(cos x, sin x)`` by one shared range reduction and two short polynomials.

    XLA:CPU's ``sin``/``cos`` leave their vectorised fast path for ``|x| > pi/4`` (measured
    ~15 ns for the pair per float32 element at ``|x| < 3.2``, against 0.8 ns here). Here:
    ``k = round(x / (pi/2))``, ``r = x - k pi/2`` (Cody-Waite, three parts), Taylor series of
    ``sin r`` and ``cos r`` on ``|r| <= pi/4``, and the quadrant ``k mod 4`` swaps and negates
    them, all branch-free. Error: about 1.5 ulp in float32 and 1 ulp in float64 for joint
    angles up to ``|x| < 1e4``. Other dtypes use ``jnp.cos``/``jnp.sin``.
    """
    dtype = np.dtype(x.dtype)
    if dtype not in _HALF_PI_PARTS:
        return jnp.cos(x), jnp.sin(x)
    c1, c2, c3 = _HALF_PI_PARTS[dtype]
    k = jnp.round(x * (2.0 / math.pi))
    r = ((x - k * c1) - k * c2) - k * c3
    r2 = r * r
    sin_r = r * horner(r2, _SIN_SERIES[dtype])
    cos_r = horner(r2, _COS_SERIES[dtype])
    quadrant = k - 4.0 * jnp.floor(0.25 * k)  # k mod 4, exact in floating point
    odd = (quadrant == 1.0) | (quadrant == 3.0)
    sin = jnp.where(odd, cos_r, sin_r)
    cos = jnp.where(odd, sin_r, cos_r)
    sin = jnp.where(quadrant >= 2.0, -sin, sin)
    cos = jnp.where((quadrant == 1.0) | (quadrant == 2.0), -cos, cos)
    return cos, sin


@_cos_sin.defjvp
def _cos_sin_jvp(primals: tuple[Any, ...], tangents: tuple[Any, ...]) -> tuple[Any, Any]:
    (x,), (dx,) = primals, tangents
    cos, sin = _cos_sin(x)
    return (cos, sin), (-sin * dx, cos * dx)


class _MathOps:
    """``cos``/``sin`` on Python floats, for evaluating the rpy kernel of ``_so3`` on floats."""

    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)


def _origin(joint: UrdfJoint) -> Components:
    """``T(origin_xyz, origin_rpy)`` of a joint as Python floats (float64)."""
    roll, pitch, yaw = joint.origin_rpy
    quat = _quat_zyx(cast(Backend, _MathOps), yaw, pitch, roll)
    return _snapped(tuple(quat) + tuple(joint.origin_xyz))


# ---------------------------------------------------------------------------------------------
# The chain
# ---------------------------------------------------------------------------------------------


class _Step:
    """One link of the chain: the transform from the previous link, folded for evaluation.

    ``index`` is the joint's column in ``q`` (``-1`` for a fixed joint). For a moving joint
    the constants are relative to the *last moving joint's child* (fixed joints in between
    folded in): revolute ``rotation = a cos(q/2) + b sin(q/2)``, ``translation = t0``;
    prismatic ``rotation = a``, ``translation = t0 + q d``. For a fixed joint ``a, t0`` give the
    constant transform from the last moving joint's child (``offset``).
    """

    __slots__ = ("link", "joint", "kind", "index", "a", "b", "t0", "d", "axis")
    link: str
    joint: str
    kind: str
    index: int
    a: Quat
    b: Quat
    t0: Vec3
    d: Vec3
    axis: Vec3

    def __init__(
        self,
        link: str,
        joint: UrdfJoint,
        index: int,
        pending: Components,
    ) -> None:
        self.link = link
        self.joint = joint.name
        self.kind = "fixed" if joint.is_fixed else joint.type
        self.index = index
        self.axis = _snapped(joint.axis)
        local = _compose(pending, _origin(joint))
        q_local = local[:4]
        self.a = _snapped(q_local)
        self.t0 = _snapped(local[4:])
        self.b = (0.0, 0.0, 0.0, 0.0)
        self.d = (0.0, 0.0, 0.0)
        if self.kind in ("revolute", "continuous"):
            self.b = _snapped(_quat_multiply(q_local, cast(Quat, (0.0, *self.axis))))
        elif self.kind == "prismatic":
            self.d = _snapped(_quat_rotate(q_local, cast(Vec3, self.axis)))

    def local(
        self, ops: Backend, q: tuple[Any, ...], half_angles: Mapping[int, tuple[Any, Any]]
    ) -> Components:
        """The transform of this link w.r.t. the last moving joint's child (or the base).

        ``half_angles`` maps a revolute joint's index to ``(cos(q/2), sin(q/2))`` where they
        were evaluated for all joints at once (JAX); missing, they are evaluated here.
        """
        if self.kind == "fixed":
            return self.a + self.t0
        angle = q[self.index]
        if self.kind == "prismatic":
            return self.a + tuple(
                _sp((t,), (d, angle)) for t, d in zip(self.t0, self.d, strict=True)
            )
        if self.index in half_angles:
            c, s = half_angles[self.index]
        else:
            half = 0.5 * angle
            c, s = ops.cos(half), ops.sin(half)
        rotation = tuple(_sp((a, c), (b, s)) for a, b in zip(self.a, self.b, strict=True))
        return rotation + self.t0


class KinematicChain:
    """A serial chain of a URDF robot, from ``base`` to ``tip``, with semantic kinematics.

    Each link of the chain has a frame label and a body label (default: both are the link
    name; ``labels={"base_link": ("b", "B")}`` renames them so the chain speaks a scene's
    names). The pose of a link is ``Pose((f,[f])|F,(b,[b])|B,[b])`` for the link's frame ``f``
    and body ``F`` and the base's ``b``, ``B``: coordinates ``T_base_link`` with
    ``p_base = T @ p_link``.

    ``q`` has shape ``(*batch, dof)`` (``dof`` moving joints, base to tip, as
    :attr:`joint_names`); results are batched over its leading axes, have its float dtype, and
    are ``jit``/``vmap``/``grad``-able. ``q`` may also be a CasADi ``SX``/``MX`` ``dof x 1``
    vector: the poses then hold CasADi expressions. The chain is immutable and a pytree
    without leaves, so it can be passed through ``jax.jit`` as an argument.
    """

    __slots__ = (
        "_base",
        "_tip",
        "_links",
        "_joint_names",
        "_joint_types",
        "_lower",
        "_upper",
        "_labels",
        "_steps",
        "_pose_semantics",
        "_twist_semantics",
        "_name",
    )
    _base: str
    _tip: str
    _links: tuple[str, ...]
    _joint_names: tuple[str, ...]
    _joint_types: tuple[str, ...]
    _lower: np.ndarray
    _upper: np.ndarray
    _labels: dict[str, tuple[str, str]]
    _steps: tuple[_Step, ...]
    _pose_semantics: dict[str, PoseCoordinatesSemantics]
    _twist_semantics: dict[str, TwistCoordinatesSemantics]
    _name: str

    def __init__(
        self,
        model: UrdfModel,
        base: str | None = None,
        tip: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> None:
        base, tip, joints = chain_joints(model, base, tip)
        links = (base, *(joint.child for joint in joints))
        moving = tuple(joint for joint in joints if not joint.is_fixed)
        set_ = object.__setattr__
        set_(self, "_name", model.name)
        set_(self, "_base", base)
        set_(self, "_tip", tip)
        set_(self, "_links", links)
        set_(self, "_joint_names", tuple(joint.name for joint in moving))
        set_(self, "_joint_types", tuple(joint.type for joint in moving))
        lower = np.array([joint.lower for joint in moving], dtype=np.float64)
        upper = np.array([joint.upper for joint in moving], dtype=np.float64)
        lower.setflags(write=False)
        upper.setflags(write=False)
        set_(self, "_lower", lower)
        set_(self, "_upper", upper)
        resolved = _resolve_labels(links, labels)
        set_(self, "_labels", resolved)

        steps: list[_Step] = []
        pending: Components = _IDENTITY
        index = 0
        for joint in joints:
            step = _Step(joint.child, joint, -1 if joint.is_fixed else index, pending)
            steps.append(step)
            if joint.is_fixed:
                pending = step.a + step.t0
            else:
                pending = _IDENTITY
                index += 1
        set_(self, "_steps", tuple(steps))

        base_frame, base_body = resolved[base]
        set_(
            self,
            "_pose_semantics",
            {
                link: PoseCoordinatesSemantics(
                    frame, frame, body, base_frame, base_frame, base_body, base_frame
                )
                for link, (frame, body) in resolved.items()
            },
        )
        set_(
            self,
            "_twist_semantics",
            {
                link: TwistCoordinatesSemantics(frame, body, base_body, base_frame)
                for link, (frame, body) in resolved.items()
            },
        )
        # The semantics must satisfy the SE3 representation rules (they do by construction).
        for link in links:
            Pose(self._pose_semantics[link], SE3.identity())

    @classmethod
    def from_urdf(
        cls,
        source: str | os.PathLike[str],
        base: str | None = None,
        tip: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> "KinematicChain":
        """The chain from ``base`` (default: the root) to ``tip`` (default: the only leaf).

        ``source`` is a path or the XML text. ``labels`` maps link names to ``(frame, body)``
        label names, e.g. ``{"base_link": ("b", "B"), "ee_link": ("e", "E")}``; they must be
        valid labels, name links of the chain, and give every link its own frame label.
        Malformed URDF or bad arguments raise ``ValueError``.
        """
        return cls(parse_urdf(source), base, tip, labels)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("KinematicChain is immutable")

    # -- description --------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The URDF robot name."""
        return self._name

    @property
    def base(self) -> str:
        """The base link name."""
        return self._base

    @property
    def tip(self) -> str:
        """The tip link name."""
        return self._tip

    @property
    def links(self) -> tuple[str, ...]:
        """The link names from base to tip, fixed-joint links included."""
        return self._links

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The moving joints from base to tip: the columns of ``q``."""
        return self._joint_names

    @property
    def joint_types(self) -> tuple[str, ...]:
        """``"revolute"``, ``"continuous"`` or ``"prismatic"`` for each moving joint."""
        return self._joint_types

    @property
    def dof(self) -> int:
        """The number of moving joints."""
        return len(self._joint_names)

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits, float64 ``(dof,)`` (``-inf`` for continuous joints)."""
        return self._lower

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits, float64 ``(dof,)`` (``+inf`` for continuous joints)."""
        return self._upper

    @property
    def labels(self) -> dict[str, tuple[str, str]]:
        """``{link: (frame label, body label)}`` for every link of the chain."""
        return dict(self._labels)

    def pose_semantics(self, link: str | None = None) -> PoseCoordinatesSemantics:
        """The semantics of :meth:`pose` for ``link`` (default: the tip)."""
        return self._pose_semantics[self._link(link)]

    def twist_semantics(self, link: str | None = None) -> TwistCoordinatesSemantics:
        """The semantics of :meth:`jacobian` (and its twists) for ``link`` (default: the tip)."""
        return self._twist_semantics[self._link(link)]

    def __repr__(self) -> str:
        return (
            f"KinematicChain({self._name!r}, base={self._base!r}, tip={self._tip!r}, "
            f"dof={self.dof}, joints={list(self._joint_names)})"
        )

    # -- kinematics ---------------------------------------------------------------------------
    def forward_kinematics(self, q: JointValues) -> dict[str, Pose]:
        """The pose of every link of the chain w.r.t. the base: ``{link: Pose}``.

        ``Pose((link,[link])|link,(base,[base])|base,[base])`` with the default labels.
        """
        ops, components, batch, dtype = self._prepare(q)
        poses = self._walk(ops, components, self._links[-1], want_all=True)
        return {
            link: Pose._make(
                self._pose_semantics[link],
                SE3._from_components(_materialize(ops, c, batch, dtype, q)),
            )
            for link, c in poses.items()
        }

    def pose(self, q: JointValues, link: str | None = None) -> Pose:
        """The pose of ``link`` (default: the tip) w.r.t. the base, computing only what it needs.

        ``Pose((link,[link])|link,(base,[base])|base,[base])``; coordinates ``T_base_link``.
        """
        link = self._link(link)
        ops, components, batch, dtype = self._prepare(q)
        c = self._walk(ops, components, link, want_all=False)[link]
        return Pose._make(
            self._pose_semantics[link],
            SE3._from_components(_materialize(ops, c, batch, dtype, q)),
        )

    def jacobian(self, q: JointValues, link: str | None = None) -> "JointJacobian":
        """The geometric Jacobian of ``link`` (default: the tip) w.r.t. the base.

        ``J @ qdot`` is the twist ``Twist(link|link,base,[base])``: the velocity of the *origin
        of the link frame* and the angular velocity of the link, both relative to the base and
        expressed in the *base frame* (pinocchio's ``LOCAL_WORLD_ALIGNED``; rows ``(v, ω)``).
        Its ``v`` rows are therefore exactly ``d p_link / d q``. Columns of joints after
        ``link`` are zero. Shape ``(*batch, 6, dof)``.
        """
        return self.pose_and_jacobian(q, link)[1]

    def pose_and_jacobian(
        self, q: JointValues, link: str | None = None
    ) -> tuple[Pose, "JointJacobian"]:
        """:meth:`pose` and :meth:`jacobian` of ``link`` from one pass over the chain."""
        link = self._link(link)
        ops, components, batch, dtype = self._prepare(q)
        frames = self._walk(ops, components, link, want_all=False, want_moving=True)
        p_link = frames[link][4:]
        columns: list[tuple[Any, ...]] = [(0.0,) * 6 for _ in range(self.dof)]
        for step in self._steps:
            if step.kind != "fixed" and step.link in frames:
                frame = frames[step.link]
                axis = _quat_rotate(frame[:4], step.axis)
                if step.kind == "prismatic":
                    columns[step.index] = axis + (0.0, 0.0, 0.0)
                else:
                    lever = tuple(
                        _sp((p,), (-1.0, o)) for p, o in zip(p_link, frame[4:], strict=True)
                    )
                    columns[step.index] = _cross(axis, lever) + axis
            if step.link == link:
                break
        rows = [
            _materialize(ops, tuple(column[row] for column in columns), batch, dtype, q)
            for row in range(6)
        ]
        if not ops.is_jax:
            matrix = ops.matrix(rows)
        elif self.dof == 0:
            matrix = jnp.zeros((*batch, 6, 0), dtype)
        else:
            # Entries stacked on a leading axis, then moved last: XLA:CPU writes each entry in
            # one contiguous loop and transposes once (2x faster than a minor-axis stack).
            flat = jnp.stack([entry for row in rows for entry in row], axis=0)
            matrix = jnp.moveaxis(flat, 0, -1).reshape(*batch, 6, self.dof)
        pose = Pose._make(
            self._pose_semantics[link],
            SE3._from_components(_materialize(ops, frames[link], batch, dtype, q)),
        )
        return pose, JointJacobian(self._twist_semantics[link], matrix, self._joint_names)

    def casadi_function(self, link: str | None = None) -> Any:
        """``casadi.Function("fk", [q], [T])``: ``q`` is ``dof x 1``, ``T`` = ``T_base_link``, 4x4.

        Built from :meth:`pose` on a CasADi ``SX`` symbol, so the semantics are those of
        :meth:`pose_semantics`; inputs and outputs are named ``"q"`` and ``"T"``.
        """
        import casadi

        q = casadi.SX.sym("q", self.dof)
        matrix = self.pose(cast(Any, q), link).coordinates.as_matrix()
        return casadi.Function("fk", [q], [matrix], ["q"], ["T"])

    # -- internals ----------------------------------------------------------------------------
    def _link(self, link: str | None) -> str:
        if link is None:
            return self._tip
        if link not in self._labels:
            raise ValueError(
                f"link {link!r} is not a link of the chain {self._base!r} -> {self._tip!r}; "
                f"links: {list(self._links)}"
            )
        return link

    def _prepare(self, q: Any) -> tuple[Backend, tuple[Any, ...], tuple[int, ...], Any]:
        """Check ``q`` and split it into its ``dof`` components."""
        ops = backend_for(q)
        expected = f"(*batch, {self.dof})"
        if not ops.is_jax:
            shape = tuple(q.shape)
            if shape not in ((self.dof, 1), (1, self.dof)) and not (self.dof == 0 and 0 in shape):
                raise ValueError(
                    f"q must be a CasADi {self.dof}x1 vector (joints {list(self._joint_names)}), "
                    f"got shape {shape}"
                )
            return ops, tuple(q[i] for i in range(self.dof)), (), None
        if isinstance(q, jax.ShapeDtypeStruct):
            raise ValueError("q must be an array, not a ShapeDtypeStruct (trace under eval_shape)")
        q = jnp.asarray(q)
        if not jnp.issubdtype(q.dtype, jnp.floating):
            q = q.astype(jnp.result_type(float))
        if q.ndim < 1 or q.shape[-1] != self.dof:
            raise ValueError(
                f"q must have shape {expected} for the joints {list(self._joint_names)}, "
                f"got shape {q.shape}"
            )
        if is_concrete(q) and not np.all(np.isfinite(np.asarray(q))):
            raise ValueError(f"q of shape {expected} must be finite, got non-finite values")
        return ops, tuple(q[..., i] for i in range(self.dof)), q.shape[:-1], q.dtype

    def _walk(
        self,
        ops: Backend,
        q: tuple[Any, ...],
        last: str,
        want_all: bool,
        want_moving: bool = False,
    ) -> dict[str, Components]:
        """Components of the link poses up to ``last`` (all, or ``last`` and the moving ones)."""
        anchor: Components = _IDENTITY  # pose of the last moving joint's child (or the base)
        frames: dict[str, Components] = {self._base: anchor}
        if last == self._base:
            return frames
        if not ops.is_jax:
            if not (want_all or want_moving):
                frames[last] = self._tip_right_to_left(ops, q, last)
                return frames
            half_angles: Mapping[int, tuple[Any, Any]] = {}
        else:
            half_angles = self._half_angles(q)
            stack_anchors = bool(q) and np.size(q[0]) <= _STACKED_ANCHORS_MAX_BATCH
        for step in self._steps:
            needed = want_all or step.link == last
            if step.kind == "fixed":
                if needed:
                    frames[step.link] = _compose(anchor, step.local(ops, q, half_angles))
            else:
                anchor = _compose(anchor, step.local(ops, q, half_angles))
                if ops.is_jax:
                    # Materialise the running transform: the packed (N, 8) output is written by
                    # one fusion, which would otherwise recompute the whole chain per entry.
                    anchor = _computed_once_all(anchor, stacked=stack_anchors)
                if needed or want_moving:
                    frames[step.link] = anchor
            if step.link == last:
                break
        return frames

    def _half_angles(self, q: tuple[Any, ...]) -> dict[int, tuple[Any, Any]]:
        """``{index: (cos(q/2), sin(q/2))}`` of the revolute joints, by :func:`_cos_sin` on all
        of them at once and materialised together: one XLA:CPU kernel, not two per joint."""
        indices = [s.index for s in self._steps if s.kind in ("revolute", "continuous")]
        if not indices:
            return {}
        halves = 0.5 * jnp.stack([q[i] for i in indices])
        cos, sin = _computed_once_all(_cos_sin(halves))
        return {i: (cos[k], sin[k]) for k, i in enumerate(indices)}

    def _tip_right_to_left(self, ops: Backend, q: tuple[Any, ...], last: str) -> Components:
        """The pose of ``last`` as the same product of joint transforms, associated from the
        tip: ``T_1 (T_2 (... T_n))``.

        For expression graphs that are differentiated twice (IPOPT's exact Hessian) this
        multiplies each joint's shallow transform into the deep remainder instead of the
        deep running product into a shallow joint: the spray robot's IK Hessian shrinks from
        8035 to 6702 SX instructions (the forward graph from 449 to 410).
        """
        factors = []
        for step in self._steps:
            if step.kind != "fixed" or step.link == last:
                factors.append(step.local(ops, q, {}))
            if step.link == last:
                break
        product = factors[-1]
        for factor in reversed(factors[:-1]):
            product = _compose(factor, product)
        return product


_STACKED_ANCHORS_MAX_BATCH = 8192
"""Up to this batch size the running transform is materialised as one stacked array (one
kernel per joint), above it component by component (one kernel per component). Measured on
the spray robot, ``jit(chain.pose)``, float32: stacked 71 vs 110 µs at N = 1e3, 154 vs 164 µs
at 4e3, 470 vs 434 µs at 1.6e4, 2.17 vs 1.55 ms at 1e5 (XLA:CPU launches a kernel in a few
µs, but its loop over a stacked output branches per element)."""


def _computed_once_all(components: tuple[Any, ...], stacked: bool = True) -> tuple[Any, ...]:
    """The components, their arrays evaluated once per element (:func:`computed_once`): by
    ONE kernel when ``stacked`` (stack, materialise, unstack), else one kernel each. Python
    floats stay constants."""
    arrays = [c for c in components if not isinstance(c, float)]
    if not arrays:
        return components
    if stacked:
        done = iter(_computed_once(jnp.stack(jnp.broadcast_arrays(*arrays))))
    else:
        done = iter([_computed_once(c) for c in arrays])
    return tuple(c if isinstance(c, float) else next(done) for c in components)


def _materialize(
    ops: Backend, components: tuple[Any, ...], batch: tuple[int, ...], dtype: Any, like: Any
) -> tuple[Any, ...]:
    """Turn constant (Python float) components into arrays of the batch shape and dtype."""
    if ops.is_jax:
        return tuple(
            jnp.full(batch, c, dtype=dtype) if isinstance(c, float) else c for c in components
        )
    cls = type(like)
    return tuple(cls(c) if isinstance(c, float) else c for c in components)


def _resolve_labels(
    links: tuple[str, ...], labels: Mapping[str, tuple[str, str]] | None
) -> dict[str, tuple[str, str]]:
    """``{link: (frame, body)}`` for every link, defaults filled in, checked."""
    resolved = {link: (link, link) for link in links}
    if labels is not None:
        if not isinstance(labels, Mapping):
            raise ValueError(
                f"labels must map link names to (frame, body) label pairs, got "
                f"{type(labels).__name__}"
            )
        for link, pair in labels.items():
            if link not in resolved:
                raise ValueError(
                    f"labels names link {link!r}, which is not a link of the chain; "
                    f"links: {list(links)}"
                )
            if isinstance(pair, str) or not isinstance(pair, tuple | list) or len(pair) != 2:
                raise ValueError(
                    f"labels[{link!r}] must be a (frame, body) pair of label names, got {pair!r}"
                )
            frame = validate_label(pair[0], f"frame (for link {link!r})")
            body = validate_label(pair[1], f"body (for link {link!r})")
            resolved[link] = (frame, body)
    for link in links:
        if labels is None or link not in labels:
            try:
                validate_label(link, "frame")
            except ValueError as error:
                raise ValueError(
                    f"link name {link!r} is not a valid label ({error}); give it one with "
                    f"labels={{{link!r}: (frame, body)}}"
                ) from None
    seen: dict[str, str] = {}
    for link, (frame, _body) in resolved.items():
        if frame in seen:
            raise ValueError(
                f"links {seen[frame]!r} and {link!r} have the same frame label {frame!r}; "
                "every link of the chain needs its own frame label"
            )
        seen[frame] = link
    return resolved


jax.tree_util.register_pytree_node(
    KinematicChain,
    lambda chain: ((), chain),
    lambda chain, _: chain,
)


class JointJacobian:
    """A geometric Jacobian with the semantics of the twists it produces.

    ``matrix`` has shape ``(*batch, 6, dof)`` (rows ``(v, ω)``, columns the joints of
    ``joint_names``); ``semantics`` is ``TwistCoordinatesSemantics(link, link, base, base)``:
    the twist of the link w.r.t. the base, at the link frame's origin, in the base frame.
    ``twist(qdot) == Twist(semantics, matrix @ qdot)``. A pytree: ``matrix`` is its child.
    """

    __slots__ = ("_semantics", "_matrix", "_joint_names")
    _semantics: TwistCoordinatesSemantics
    _matrix: Any
    _joint_names: tuple[str, ...]

    def __init__(
        self,
        semantics: TwistCoordinatesSemantics,
        matrix: Float[Array, "*batch 6 dof"],  # noqa: F722
        joint_names: tuple[str, ...],
    ) -> None:
        object.__setattr__(self, "_semantics", semantics)
        object.__setattr__(self, "_matrix", matrix)
        object.__setattr__(self, "_joint_names", tuple(joint_names))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("JointJacobian is immutable")

    @property
    def semantics(self) -> TwistCoordinatesSemantics:
        """The semantics of ``J @ qdot``."""
        return self._semantics

    @property
    def matrix(self) -> Float[Array, "*batch 6 dof"]:  # noqa: F722
        """The ``(*batch, 6, dof)`` matrix, rows ``(v, ω)``."""
        return self._matrix

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints of the columns."""
        return self._joint_names

    def twist(self, qdot: JointValues) -> Twist:
        """The twist ``J @ qdot`` of the link w.r.t. the base (at the link origin, base frame)."""
        dof = len(self._joint_names)
        if is_casadi(self._matrix) or is_casadi(qdot):
            import casadi

            return Twist._make(self._semantics, casadi.mtimes(self._matrix, cast(Any, qdot)))
        qdot = jnp.asarray(qdot)
        if qdot.ndim < 1 or qdot.shape[-1] != dof:
            raise ValueError(f"qdot must have shape (*batch, {dof}), got shape {qdot.shape}")
        return Twist._make(self._semantics, jnp.einsum("...ij,...j->...i", self._matrix, qdot))

    # -- the matrix as an array: J @ qdot is the twist, np.asarray(J) / J[...] the numbers --
    @property
    def shape(self) -> tuple[int, ...]:
        """``(*batch, 6, dof)``."""
        return tuple(np.shape(self._matrix))

    @property
    def dtype(self) -> Any:
        return self._matrix.dtype

    @property
    def ndim(self) -> int:
        return len(self.shape)

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return np.asarray(self._matrix, dtype=dtype)

    def __getitem__(self, index: Any) -> Any:
        """Entries of the matrix (an array, without semantics)."""
        return self._matrix[index]

    def __matmul__(self, qdot: JointValues) -> Twist:
        """``J @ qdot`` is :meth:`twist`: the Twist with this Jacobian's semantics."""
        return self.twist(qdot)

    def __repr__(self) -> str:
        return f"JointJacobian({self._semantics}, shape={self.shape})"


jax.tree_util.register_pytree_node(
    JointJacobian,
    lambda j: ((j._matrix,), (j._semantics, j._joint_names)),
    lambda aux, children: JointJacobian(aux[0], children[0], aux[1]),
)
