"""SO(3), the rotations, stored as a unit quaternion ``wxyz`` (Hamilton product).

The kernels are module functions on component tuples (the quaternion ones in
``_quaternion.py``) so that SE3, the kinematics and the CasADi backend use the very same
formulas. Tangent vectors are ``omega`` 3-vectors (axis * angle). Jacobians use the right
perturbation ``R ⊕ tau = R @ exp(tau)`` (Solà et al. 2018, "A micro Lie theory").
"""

from typing import Any, NamedTuple, Self

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from geosem_jax._backend import Backend, backend_for
from geosem_jax._base import LieGroup, accepts_shape_structs
from geosem_jax._numerics import (
    ROTATION_TOLERANCE,
    alternating_series,
    horner,
    safe_norm,
    series_or_exact,
    threshold_sq,
)
from geosem_jax._quaternion import (
    Quat,
    quat_conjugate,
    quat_from_matrix_rows,
    quat_from_zyx,
    quat_multiply,
    quat_normalize,
    quat_rotate,
    quat_to_matrix_rows,
)
from geosem_jax._validation import real_array, require
from geosem_jax._vector import Rows3, Vec3, add, cross, dot, hat_rows, scale

__all__ = [  # the component kernels other modules import from here
    "SO3",
    "RollPitchYaw",
    "check_representable_angle",
    "largest_angle",
    "Quat",
    "Vec3",
    "add",
    "cross",
    "dot",
    "scale",
    "quat_conjugate",
    "quat_multiply",
    "quat_rotate",
    "quat_to_matrix_rows",
    "so3_exp",
    "so3_log",
    "so3_log_parts",
]


_HALF_SINC_HALF = [0.5 * c * 4.0**-k for k, c in enumerate(alternating_series(1))]
"""``sin(t/2)/t`` as a series in ``t**2``."""


def so3_exp(ops: Backend, omega: Vec3) -> Quat:
    """Quaternion ``exp(omega)``: ``(cos(t/2), sin(t/2)/t * omega)`` with ``t = |omega|``."""
    theta_sq, t = so3_angle(ops, omega)
    small = theta_sq < threshold_sq(ops, theta_sq)
    # Safe value: the series never sees an overflowed t**2, so its gradient stays finite.
    series_sq = ops.where(small, theta_sq, 0.0)
    s = ops.once(ops.where(small, horner(series_sq, _HALF_SINC_HALF), ops.sin(0.5 * t) / t))
    c = ops.where(small, horner(series_sq, _COS_HALF), ops.cos(0.5 * t))
    return (c, s * omega[0], s * omega[1], s * omega[2])


def so3_angle(ops: Backend, omega: Vec3) -> tuple[Any, Any]:
    """``(t**2, t)`` of a rotation vector: ``t`` safe (``1``) in the series region of
    [`so3_exp`][] and exact where ``t**2`` overflows (the one shared by exp's kernels)."""
    theta_sq = dot(omega, omega)
    return theta_sq, safe_norm(ops, omega, theta_sq, theta_sq < threshold_sq(ops, theta_sq))


_COS_HALF = [c * 4.0**-k for k, c in enumerate(alternating_series(0))]
"""``cos(t/2)`` as a series in ``t**2``."""


_LOG_SERIES_THRESHOLD_SQ = 1e-6
"""Below this ``|xyz|**2`` the log factor uses its series (error < 1e-18 relative)."""


def so3_log(ops: Backend, q: Quat) -> Vec3:
    """The rotation vector ``omega`` with ``exp(omega) == q``, angle in ``[0, pi]``.

    ``omega = 2 atan2(n, w) / n * xyz`` with ``n = |xyz|`` and ``w >= 0`` (the sign of ``q`` is
    flipped when needed); near ``n = 0`` the factor is its series ``2/w (1 - r²/3 + r⁴/5)``
    with ``r = n / w``.
    """
    return so3_log_parts(ops, q)[0]


def so3_log_parts(ops: Backend, q: Quat) -> tuple[Vec3, Any, Any]:
    """``(omega, theta_sq, cot_half)`` of [`so3_log`][]: also the squared angle and
    ``cot(theta/2) = w / n`` (finite everywhere; only meaningful away from ``theta = 0``)."""
    sign = ops.where(q[0] < 0, -1.0, 1.0)
    w, x, y, z = (sign * q[0], sign * q[1], sign * q[2], sign * q[3])
    n_sq = x * x + y * y + z * z
    small = n_sq < _LOG_SERIES_THRESHOLD_SQ
    n = ops.sqrt(ops.where(small, 1.0, n_sq))
    w_safe = ops.where(small, w, 1.0)
    r_sq = n_sq / (w_safe * w_safe)
    series = 2.0 / w_safe * (1.0 - r_sq / 3.0 + r_sq * r_sq / 5.0)
    factor = ops.once(ops.where(small, series, 2.0 * ops.atan2(n, w) / n))
    return (factor * x, factor * y, factor * z), factor * factor * n_sq, w / n


# Coefficients of the SO3 Jacobians, each with its series in t**2.
_A_SERIES = alternating_series(2)  # (1 - cos t) / t^2
_B_SERIES = alternating_series(3)  # (t - sin t) / t^3


def coefficient_a(ops: Backend, theta_sq: Any, theta: Any = None) -> Any:
    """``(1 - cos t) / t**2``, computed as ``0.5 * sinc(t/2)**2`` (no cancellation).

    ``theta``: the safe angle of `safe_norm`, when the caller has
    it (then the exact branch uses it instead of ``sqrt(t**2)``).
    """

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq) if theta is None else theta
        s = ops.sin(0.5 * t) / (0.5 * t)
        return 0.5 * s * s

    return series_or_exact(ops, theta_sq, exact, _A_SERIES)


def coefficient_b(ops: Backend, theta_sq: Any, theta: Any = None) -> Any:
    """``(t - sin t) / t**3``, with ``sin t = 2 sin(t/2) cos(t/2)``: the half-angle sine and
    cosine that ``exp`` evaluates anyway, so that XLA shares them; ``theta`` as in
    [`coefficient_a`][]."""

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq) if theta is None else theta
        half = 0.5 * t
        return (t - 2.0 * ops.sin(half) * ops.cos(half)) / (t_sq * t)

    return series_or_exact(ops, theta_sq, exact, _B_SERIES)


_C_SERIES = [1 / 12, 1 / 720, 1 / 30240, 1 / 1209600, 1 / 47900160, 691 / 1307674368000]


def coefficient_c(ops: Backend, theta_sq: Any, cot_half: Any = None) -> Any:
    """``(1 - (t/2) cot(t/2)) / t**2``, the ``K**2`` coefficient of ``J_l(omega)^-1``.

    ``cot_half``, when the caller has it (``|w| / |xyz|`` of a quaternion, safe near
    ``t = 0``), saves the sine and cosine.
    """

    def exact(t_sq: Any) -> Any:
        half = 0.5 * ops.sqrt(t_sq)
        cot = ops.cos(half) / ops.sin(half) if cot_half is None else cot_half
        return (1.0 - half * cot) / t_sq

    return series_or_exact(ops, theta_sq, exact, _C_SERIES)


def rows_identity_plus(ops: Backend, a: Any, b: Any, omega: Vec3) -> Rows3:
    """Rows of ``I + a K + b K @ K`` with ``K = hat(omega)``."""
    x, y, z = omega
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    return (
        (1.0 - b * (yy + zz), -a * z + b * xy, a * y + b * xz),
        (a * z + b * xy, 1.0 - b * (xx + zz), -a * x + b * yz),
        (-a * y + b * xz, a * x + b * yz, 1.0 - b * (xx + yy)),
    )


def apply_identity_plus(a: Any, b: Any, omega: Vec3, v: Vec3) -> Vec3:
    """``(I + a K + b K @ K) @ v`` with ``K = hat(omega)``, via two cross products."""
    kv = cross(omega, v)
    kkv = cross(omega, kv)
    return add(v, add(scale(a, kv), scale(b, kkv)))


# ---------------------------------------------------------------------------------------------
# The group
# ---------------------------------------------------------------------------------------------


class RollPitchYaw(NamedTuple):
    """Roll, pitch, yaw in radians (KDL ``Rotation::GetRPY``), each of shape ``batch``."""

    roll: Any
    pitch: Any
    yaw: Any


QUATERNION_ROUNDING = 1e-3
"""A quaternion whose norm is off by less than this is taken as a rounded unit quaternion
and normalised (``[0, 0, 0.383, 0.924]`` is off by 2.3e-4); worse ones need
``normalize=True``."""


def check_quaternion(wxyz: Any, normalize: bool) -> None:
    """Refuse zero quaternions, and without ``normalize`` those that are not rounded unit
    quaternions (see `QUATERNION_ROUNDING`)."""
    require(
        wxyz,
        lambda xp, q: xp.sum(q * q, axis=-1) == 0,
        "quaternion must be non-zero (unit norm expected)",
        lambda q: "got a zero quaternion",
    )
    if not normalize:
        require(
            wxyz,
            lambda xp, q: xp.abs(xp.sqrt(xp.sum(q * q, axis=-1)) - 1.0) > QUATERNION_ROUNDING,
            f"quaternion must have unit norm (within {QUATERNION_ROUNDING:g}); pass "
            "normalize=True to accept any non-zero quaternion and normalise it",
            lambda q: (
                "got norms off by up to "
                f"{float(np.max(np.abs(np.linalg.norm(q, axis=-1) - 1.0))):.3g}"
            ),
        )


def check_rotation_matrix(matrix: Any) -> None:
    """Refuse matrices that are not rotations: ``max|RᵀR − I|`` above the dtype's tolerance
    (``_numerics.ROTATION_TOLERANCE``), or ``det R <= 0``."""
    tol = ROTATION_TOLERANCE.get(np.dtype(matrix.dtype), 1e-6)

    def orthonormality_error(xp: Any, m: Any) -> Any:
        gram = xp.swapaxes(m, -1, -2) @ m
        return xp.max(xp.abs(gram - xp.eye(3, dtype=m.dtype)), axis=(-1, -2))

    require(
        matrix,
        lambda xp, m: (orthonormality_error(xp, m) > tol) | (xp.linalg.det(m) <= 0),
        f"matrix is not a rotation: expected R^T R == I within {tol:g} and det R > 0",
        lambda m: (
            f"got max |R^T R - I| = {float(np.max(orthonormality_error(np, m))):.3g}, "
            f"min det = {float(np.min(np.linalg.det(m))):.3g}"
        ),
    )


def largest_angle(dtype: Any) -> float:
    """The largest rotation-vector component [`so3_exp`][] takes in ``dtype``:
    ``sqrt(eps) / (2 tiny)`` (≈ 1.5e34 in float32, 3.3e299 in float64). The angle ``t`` is
    then below ``sqrt(eps) / tiny``: where ``sin(t/2)/t`` underflows (XLA flushes it to zero),
    ``|sin(t/2)| < sqrt(eps)`` and the quaternion ``(cos(t/2), 0)`` is still of unit norm to
    rounding; beyond, its vector part vanishes while ``cos(t/2)`` is far from 1."""
    info = np.finfo(np.dtype(dtype))
    return float(np.sqrt(info.eps)) / (2.0 * float(info.tiny))


def check_representable_angle(name: str, omega: Any, dtype: Any = None) -> None:
    """Refuse rotation vectors ``(*batch, 3)`` (or angles, last axis 1) with a component
    above [`largest_angle`][] of ``dtype`` (default: ``omega``'s), naming ``name``, the
    limit and the remedy."""
    limit = largest_angle(omega.dtype if dtype is None else dtype)
    require(
        omega,
        lambda xp, w: xp.max(xp.abs(w), axis=-1) > limit,
        f"{name}: the angle must be below {limit:.3g} (beyond it sin(t/2)/t underflows and "
        "the quaternion loses its vector part); reduce it modulo 2 pi",
    )


class SO3(LieGroup):
    """A batch of 3D rotations, stored as unit quaternions ``wxyz`` (Hamilton).

    Components: ``w, x, y, z``, each of shape ``batch_axes``. Composition is in matrix order,
    ``(R_b_a @ R_a_c).as_matrix() == R_b_a.as_matrix() @ R_a_c.as_matrix()``, and the
    defining identity of the adjoint is ``R @ exp(w) == exp(R.adjoint() @ w) @ R``.
    """

    __slots__ = ()
    matrix_dim = 3
    parameters_dim = 4
    storage_dim = 4
    tangent_dim = 3

    # -- constructors -------------------------------------------------------------------------
    @classmethod
    @accepts_shape_structs
    def from_quaternion_wxyz(cls, wxyz: Float[Array, "*batch 4"], normalize: bool = False) -> Self:
        """From unit quaternions ``(w, x, y, z)``, shape ``(*batch, 4)``, normalised here.

        Norms off by less than `QUATERNION_ROUNDING` (rounded, hand-typed quaternions)
        are accepted; ``normalize=True`` accepts any non-zero quaternion.
        """
        ops = backend_for(wxyz)
        if ops.is_jax:
            wxyz = real_array("quaternion wxyz", wxyz, (4,))
            check_quaternion(wxyz, normalize)
        return cls._from_components(quat_normalize(ops, ops.unstack(wxyz, 4)))

    @classmethod
    @accepts_shape_structs
    def from_quaternion_xyzw(cls, xyzw: Float[Array, "*batch 4"], normalize: bool = False) -> Self:
        """From unit quaternions in the ROS/scipy order ``(x, y, z, w)``, shape ``(*batch, 4)``."""
        ops = backend_for(xyzw)
        if ops.is_jax:
            xyzw = real_array("quaternion xyzw", xyzw, (4,), finite=False)
        x, y, z, w = ops.unstack(xyzw, 4)
        return cls.from_quaternion_wxyz(ops.vector((w, x, y, z)), normalize)

    @classmethod
    @accepts_shape_structs
    def from_matrix(cls, matrix: Float[Array, "*batch 3 3"]) -> Self:
        """From rotation matrices, shape ``(*batch, 3, 3)``; non-rotations raise ``ValueError``."""
        ops = backend_for(matrix)
        if ops.is_jax:
            matrix = real_array("rotation matrix", matrix, (3, 3))
            check_rotation_matrix(matrix)
            rows = tuple(tuple(matrix[..., i, j] for j in range(3)) for i in range(3))
        else:
            rows = tuple(tuple(matrix[i, j] for j in range(3)) for i in range(3))
        q = quat_from_matrix_rows(ops, rows)  # type: ignore[arg-type]
        return cls._from_components(quat_normalize(ops, q))

    @classmethod
    @accepts_shape_structs
    def from_rpy(cls, roll: Any, pitch: Any, yaw: Any) -> Self:
        """KDL's ``Rotation::RPY``: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (fixed axes X, Y, Z)."""
        ops = backend_for(roll, pitch, yaw)
        if ops.is_jax:
            roll, pitch, yaw = jnp.broadcast_arrays(
                real_array("roll", roll), real_array("pitch", pitch), real_array("yaw", yaw)
            )
        return cls._from_broadcast_components(quat_from_zyx(ops, yaw, pitch, roll))

    @classmethod
    @accepts_shape_structs
    def from_euler_zyx(cls, z: Any, y: Any, x: Any) -> Self:
        """KDL's ``Rotation::EulerZYX``: rotate about Z, then the new Y, then the new X.

        Equal to ``from_rpy(x, y, z)``: ``Rz(z) @ Ry(y) @ Rx(x)``.
        """
        return cls.from_rpy(x, y, z)

    @classmethod
    @accepts_shape_structs
    def from_axis_angle(cls, axis: Float[Array, "*batch 3"], angle: Any) -> Self:
        """Rotation by ``angle`` (radians) about the unit ``axis`` (normalised here)."""
        ops = backend_for(axis, angle)
        if ops.is_jax:
            axis = real_array("axis", axis, (3,))
            angle = real_array("angle", angle)
            require(
                axis,
                lambda xp, a: xp.sum(a * a, axis=-1) == 0,
                "axis must be a non-zero 3-vector",
                lambda a: "got a zero axis",
            )
            dtype = jnp.result_type(axis, angle)  # the rotation vector's
            check_representable_angle("angle", angle[..., None], dtype)
        a = ops.unstack(axis, 3)
        inv = 1.0 / ops.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        omega = (a[0] * inv * angle, a[1] * inv * angle, a[2] * inv * angle)
        return cls._from_broadcast_components(so3_exp(ops, omega))

    @classmethod
    @accepts_shape_structs
    def exp(cls, omega: Float[Array, "*batch 3"]) -> Self:
        """``exp(hat(omega))`` for rotation vectors ``omega`` (axis·angle), ``(*batch, 3)``."""
        ops = backend_for(omega)
        if ops.is_jax:
            omega = real_array("so3 tangent omega", omega, (3,))
            check_representable_angle("so3 tangent omega", omega)
        return cls._from_broadcast_components(so3_exp(ops, ops.unstack(omega, 3)))

    @classmethod
    def sample_uniform(
        cls, key: jax.Array, batch_axes: tuple[int, ...] = (), dtype: Any = None
    ) -> Self:
        """Rotations drawn uniformly (Haar measure): normalised Gaussian quaternions."""
        q = jax.random.normal(key, (*batch_axes, 4), dtype=dtype or jnp.result_type(float))
        ops = backend_for(q)
        return cls._from_components(quat_normalize(ops, ops.unstack(q, 4)))

    # -- accessors ----------------------------------------------------------------------------
    @property
    def wxyz_components(self) -> Quat:
        """The components ``(w, x, y, z)``, each of shape ``batch_axes``."""
        return self._c

    def rotation(self) -> Self:
        """The rotation part: the element itself (as ``SE3.rotation()`` of a pure rotation)."""
        return self

    def translation(self) -> Float[Array, "*batch 3"]:
        """The translation part of a pure rotation: zeros, shape ``(*batch, 3)``."""
        if isinstance(self._p, tuple):
            zero = 0.0 * self._p[0]
            return self.ops.vector((zero, zero, zero))
        return jnp.zeros((*self.batch_axes, 3), self.dtype)

    def as_quaternion_wxyz(self) -> Float[Array, "*batch 4"]:
        """Unit quaternions ``(w, x, y, z)``, shape ``(*batch, 4)``."""
        return self.parameters()

    def as_matrix(self) -> Float[Array, "*batch 3 3"]:
        """Rotation matrices, shape ``(*batch, 3, 3)``."""
        return self.ops.matrix(quat_to_matrix_rows(self.wxyz_components))

    def as_rpy(self) -> RollPitchYaw:
        """Roll, pitch, yaw as KDL's ``GetRPY`` (roll = 0 at gimbal lock).

        Values and gradients are finite everywhere: each ``atan2`` of the branch not taken
        is fed safe arguments (the ``jnp.where`` double-where trick).
        """
        ops = self.ops
        m = quat_to_matrix_rows(self.wxyz_components)
        cos_pitch_sq = m[0][0] * m[0][0] + m[1][0] * m[1][0]
        # sqrt has an infinite derivative at 0: there cos(pitch) is 0 with a zero derivative.
        positive = cos_pitch_sq > 0
        cos_pitch = ops.where(positive, ops.sqrt(ops.where(positive, cos_pitch_sq, 1.0)), 0.0)
        pitch = ops.atan2(-m[2][0], cos_pitch)
        # KDL's lock margin is 1e-12 (double); in float32 the matrix entries carry ~1e-7 of
        # noise, so the margin is sqrt(eps) ≈ 3e-4 (the roll/yaw split is ill-posed inside it).
        margin = 1e-12 if ops.is_jax and self.dtype == jnp.float64 else 3e-4
        locked = ops.abs(pitch) > np.pi / 2 - margin

        # atan2(0, 0) has a NaN derivative: the branch not taken sees atan2(0, 1) instead.
        roll = ops.where(
            locked,
            0.0 * m[2][1],
            ops.atan2(ops.where(locked, 0.0, m[2][1]), ops.where(locked, 1.0, m[2][2])),
        )
        yaw = ops.where(
            locked,
            ops.atan2(ops.where(locked, -m[0][1], 0.0), ops.where(locked, m[1][1], 1.0)),
            ops.atan2(ops.where(locked, 0.0, m[1][0]), ops.where(locked, 1.0, m[0][0])),
        )
        return RollPitchYaw(roll, pitch, yaw)

    def log(self) -> Float[Array, "*batch 3"]:
        """Rotation vectors ``omega`` with ``SO3.exp(omega) == self``, angle in ``[0, pi]``."""
        return self.ops.vector(so3_log(self.ops, self.wxyz_components))

    def adjoint(self) -> Float[Array, "*batch 3 3"]:
        """The adjoint matrix, equal to the rotation matrix: ``R @ exp(w) == exp(Ad w) @ R``."""
        return self.as_matrix()

    # -- group operations ---------------------------------------------------------------------
    @staticmethod
    def _compose_components(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
        return quat_multiply(a, b)

    def inverse(self) -> Self:
        """The inverse rotation (conjugate quaternion)."""
        return type(self)._from_components(quat_conjugate(self.wxyz_components))

    def apply(self, points: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3"]:
        """``R @ p`` for points/vectors of shape ``(*batch, 3)``."""
        ops, p = self._points(points)
        return ops.vector(quat_rotate(self.wxyz_components, p))

    def normalize(self) -> Self:
        """The nearest unit quaternion (projects accumulated round-off back onto SO3)."""
        return type(self)._from_components(quat_normalize(self.ops, self.wxyz_components))

    # -- tangent space ------------------------------------------------------------------------
    @staticmethod
    def hat(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """The skew matrix ``hat(omega)`` with ``hat(omega) @ v == cross(omega, v)``."""
        ops = backend_for(omega)
        return ops.matrix(hat_rows(ops.unstack(omega, 3)))

    @staticmethod
    def vee(matrix: Float[Array, "*batch 3 3"]) -> Float[Array, "*batch 3"]:
        """Inverse of [`hat`][]: ``vee(hat(omega)) == omega``."""
        return LieGroup._matrix_entries(matrix, ((2, 1), (0, 2), (1, 0)))

    @classmethod
    def _jacobian(cls, omega: Any, sign: float, inverse: bool) -> Any:
        ops = backend_for(omega)
        if ops.is_jax:
            omega = real_array("so3 tangent omega", omega, (3,), finite=False)
        w = ops.unstack(omega, 3)
        theta_sq = dot(w, w)
        if inverse:
            a, b = -0.5, coefficient_c(ops, theta_sq)
        else:
            a, b = coefficient_a(ops, theta_sq), coefficient_b(ops, theta_sq)
        return ops.matrix(rows_identity_plus(ops, sign * a, b, w))
