"""SO(3), the rotations, stored as a unit quaternion ``wxyz`` (Hamilton product).

The kernels are module functions on component tuples so that SE3 and the CasADi backend use
the very same formulas. Tangent vectors are ``omega`` 3-vectors (axis * angle). Jacobians use
the right perturbation ``R ⊕ tau = R @ exp(tau)`` (Solà et al. 2018, "A micro Lie theory").
"""

from typing import Any, NamedTuple, Self

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from geosem_jax._backend import Backend, backend_for, is_concrete
from geosem_jax._base import LieGroup, accepts_shape_structs
from geosem_jax._numerics import (
    ROTATION_TOLERANCE,
    alternating_series,
    check_finite,
    check_trailing_shape,
    series_or_exact,
)
from geosem_jax._numerics import sum_of_products as _sp

Quat = tuple[Any, Any, Any, Any]
Vec3 = tuple[Any, Any, Any]

# ---------------------------------------------------------------------------------------------
# Component kernels. Components are arrays, CasADi expressions or Python floats; Python floats
# are exact constants that the constant-aware sums fold away (kinematics feeds them).
# ---------------------------------------------------------------------------------------------


def cross(a: Vec3, b: Vec3) -> Vec3:
    """``a × b`` on components."""
    return (
        _sp((a[1], b[2]), (-1.0, a[2], b[1])),
        _sp((a[2], b[0]), (-1.0, a[0], b[2])),
        _sp((a[0], b[1]), (-1.0, a[1], b[0])),
    )


def dot(a: Vec3, b: Vec3) -> Any:
    """``a · b`` on components."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(s: Any, a: Vec3) -> Vec3:
    return (s * a[0], s * a[1], s * a[2])


def quat_multiply(a: Quat, b: Quat) -> Quat:
    """Hamilton product ``a ⊗ b`` of ``wxyz`` quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        _sp((aw, bw), (-1.0, ax, bx), (-1.0, ay, by), (-1.0, az, bz)),
        _sp((aw, bx), (ax, bw), (ay, bz), (-1.0, az, by)),
        _sp((aw, by), (-1.0, ax, bz), (ay, bw), (az, bx)),
        _sp((aw, bz), (ax, by), (-1.0, ay, bx), (az, bw)),
    )


def quat_conjugate(q: Quat) -> Quat:
    return (q[0], -q[1], -q[2], -q[3])


def quat_rotate(q: Quat, v: Vec3) -> Vec3:
    """``R(q) @ v`` as ``v + w t + u × t`` with ``u = xyz(q)``, ``t = 2 u × v``."""
    w, x, y, z = q
    c = cross((x, y, z), v)
    t = (c[0] + c[0], c[1] + c[1], c[2] + c[2])  # an add, not two multiplications by 2
    return (
        _sp((v[0],), (w, t[0]), (y, t[2]), (-1.0, z, t[1])),
        _sp((v[1],), (w, t[1]), (z, t[0]), (-1.0, x, t[2])),
        _sp((v[2],), (w, t[2]), (x, t[1]), (-1.0, y, t[0])),
    )


def quat_to_matrix_rows(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    """Rows of the rotation matrix of a unit quaternion."""
    w, x, y, z = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (
        (1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)),
        (2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)),
        (2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)),
    )


def quat_from_matrix_rows(ops: Backend, m: tuple[Vec3, Vec3, Vec3]) -> Quat:
    """Unit quaternion of a rotation matrix (Shepperd's method, branch-free and NaN-free)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = m
    trace = m00 + m11 + m22
    # Four candidate solutions, each accurate where its pivot (4 * component**2) is largest.
    pivots = (1 + trace, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22)
    candidates = (
        (pivots[0], m21 - m12, m02 - m20, m10 - m01),
        (m21 - m12, pivots[1], m01 + m10, m02 + m20),
        (m02 - m20, m01 + m10, pivots[2], m12 + m21),
        (m10 - m01, m02 + m20, m12 + m21, pivots[3]),
    )
    best = candidates[3]
    best_pivot = pivots[3]
    for pivot, candidate in zip(pivots[2::-1], candidates[2::-1], strict=True):
        take = pivot >= best_pivot
        best = tuple(ops.where(take, a, b) for a, b in zip(candidate, best, strict=True))
        best_pivot = ops.where(take, pivot, best_pivot)
    # The chosen pivot is >= 1 for any rotation, so the sqrt and division are safe.
    inv = 0.5 / ops.sqrt(ops.where(best_pivot > 0.25, best_pivot, 1.0))
    q = tuple(c * inv for c in best)
    # Canonical sign: w >= 0.
    sign = ops.where(q[0] < 0, -1.0, 1.0)
    return (sign * q[0], sign * q[1], sign * q[2], sign * q[3])


def quat_normalize(ops: Backend, q: Quat) -> Quat:
    inv = 1.0 / ops.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv)


_HALF_SINC_HALF = [0.5 * c * 4.0**-k for k, c in enumerate(alternating_series(1))]
"""``sin(t/2)/t`` as a series in ``t**2``."""


def so3_exp(ops: Backend, omega: Vec3) -> Quat:
    """Quaternion ``exp(omega)``: ``(cos(t/2), sin(t/2)/t * omega)`` with ``t = |omega|``."""
    theta_sq = dot(omega, omega)

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq)
        return ops.sin(0.5 * t) / t

    s = ops.once(series_or_exact(ops, theta_sq, exact, _HALF_SINC_HALF))
    c = series_or_exact(ops, theta_sq, lambda t_sq: ops.cos(0.5 * ops.sqrt(t_sq)), _COS_HALF)
    return (c, s * omega[0], s * omega[1], s * omega[2])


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
    """``(omega, theta_sq, cot_half)`` of :func:`so3_log`: also the squared angle and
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


def coefficient_a(ops: Backend, theta_sq: Any) -> Any:
    """``(1 - cos t) / t**2``, computed as ``0.5 * sinc(t/2)**2`` (no cancellation)."""

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq)
        s = ops.sin(0.5 * t) / (0.5 * t)
        return 0.5 * s * s

    return series_or_exact(ops, theta_sq, exact, _A_SERIES)


def coefficient_b(ops: Backend, theta_sq: Any) -> Any:
    """``(t - sin t) / t**3``, with ``sin t = 2 sin(t/2) cos(t/2)``: the half-angle sine and
    cosine that ``exp`` evaluates anyway, which XLA shares (SE3 exp 49 -> 57 M/s, paired)."""

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq)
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


def rows_identity_plus(ops: Backend, a: Any, b: Any, omega: Vec3) -> tuple[Vec3, Vec3, Vec3]:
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


def _as_float(value: Any) -> jax.Array:
    array = jnp.asarray(value)
    if not jnp.issubdtype(array.dtype, jnp.floating):
        array = array.astype(jnp.result_type(float))
    return array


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
    def identity(cls, batch_axes: tuple[int, ...] = (), dtype: Any = None) -> Self:
        """The identity rotation, repeated over ``batch_axes``."""
        one = jnp.ones(batch_axes, dtype=dtype)
        zero = jnp.zeros(batch_axes, dtype=dtype)
        return cls._from_components((one, zero, zero, zero))

    @classmethod
    @accepts_shape_structs
    def from_quaternion_wxyz(cls, wxyz: Float[Array, "*batch 4"]) -> Self:
        """From unit quaternions ``(w, x, y, z)``, shape ``(*batch, 4)`` (normalised here)."""
        ops = backend_for(wxyz)
        if ops.is_jax:
            wxyz = _as_float(wxyz)
            check_trailing_shape("quaternion wxyz", wxyz, (4,))
            check_finite("quaternion wxyz", wxyz)
            _check_unit_norm(wxyz)
        return cls._from_components(quat_normalize(ops, ops.unstack(wxyz, 4)))

    @classmethod
    @accepts_shape_structs
    def from_quaternion_xyzw(cls, xyzw: Float[Array, "*batch 4"]) -> Self:
        """From unit quaternions in the ROS/scipy order ``(x, y, z, w)``, shape ``(*batch, 4)``."""
        ops = backend_for(xyzw)
        if ops.is_jax:
            xyzw = _as_float(xyzw)
            check_trailing_shape("quaternion xyzw", xyzw, (4,))
        x, y, z, w = ops.unstack(xyzw, 4)
        return cls.from_quaternion_wxyz(ops.vector((w, x, y, z)))

    @classmethod
    @accepts_shape_structs
    def from_matrix(cls, matrix: Float[Array, "*batch 3 3"]) -> Self:
        """From rotation matrices, shape ``(*batch, 3, 3)``; non-rotations raise ``ValueError``."""
        ops = backend_for(matrix)
        if ops.is_jax:
            matrix = _as_float(matrix)
            check_trailing_shape("rotation matrix", matrix, (3, 3))
            check_finite("rotation matrix", matrix)
            _check_rotation_matrix(matrix)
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
                _as_float(roll), _as_float(pitch), _as_float(yaw)
            )
            for name, angle in (("roll", roll), ("pitch", pitch), ("yaw", yaw)):
                check_finite(name, angle)
        return cls._from_broadcast_components(_quat_zyx(ops, yaw, pitch, roll))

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
            axis = _as_float(axis)
            angle = _as_float(angle)
            check_trailing_shape("axis", axis, (3,))
            check_finite("axis", axis)
            check_finite("angle", angle)
            if is_concrete(axis) and np.any(np.linalg.norm(np.asarray(axis), axis=-1) == 0):
                raise ValueError("axis must be a non-zero 3-vector, got a zero axis")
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
            omega = _as_float(omega)
            check_trailing_shape("so3 tangent omega", omega, (3,))
            check_finite("so3 tangent omega", omega)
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
        if isinstance(self._p, tuple):
            return self.ops.vector(self._p)
        return self._p

    def as_quaternion_xyzw(self) -> Float[Array, "*batch 4"]:
        """Unit quaternions in the ROS/scipy order ``(x, y, z, w)``, shape ``(*batch, 4)``."""
        w, x, y, z = self._c
        return self.ops.vector((x, y, z, w))

    def parameters(self) -> Float[Array, "*batch 4"]:
        """The stored parameters as one array ``wxyz``, shape ``(*batch, 4)``."""
        return self.as_quaternion_wxyz()

    def as_matrix(self) -> Float[Array, "*batch 3 3"]:
        """Rotation matrices, shape ``(*batch, 3, 3)``."""
        return self.ops.matrix(quat_to_matrix_rows(self.wxyz_components))

    def as_rpy(self) -> RollPitchYaw:
        """Roll, pitch, yaw as KDL's ``GetRPY`` (roll = 0 at gimbal lock)."""
        ops = self.ops
        m = quat_to_matrix_rows(self.wxyz_components)
        pitch = ops.atan2(-m[2][0], ops.sqrt(m[0][0] * m[0][0] + m[1][0] * m[1][0]))
        # KDL's lock margin is 1e-12 (double); in float32 the matrix entries carry ~1e-7 of
        # noise, so the margin is sqrt(eps) ≈ 3e-4 (the roll/yaw split is ill-posed inside it).
        margin = 1e-12 if ops.is_jax and self.dtype == jnp.float64 else 3e-4
        locked = ops.abs(pitch) > np.pi / 2 - margin
        roll = ops.where(locked, 0.0 * m[2][1], ops.atan2(m[2][1], m[2][2]))
        yaw = ops.where(locked, ops.atan2(-m[0][1], m[1][1]), ops.atan2(m[1][0], m[0][0]))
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
        ops = backend_for(points, *self._c)
        if ops.is_jax:
            check_trailing_shape("points", points, (3,))
        return ops.vector(quat_rotate(self.wxyz_components, ops.unstack(points, 3)))

    def normalize(self) -> Self:
        """The nearest unit quaternion (projects accumulated round-off back onto SO3)."""
        return type(self)._from_components(quat_normalize(self.ops, self.wxyz_components))

    # -- tangent space ------------------------------------------------------------------------
    @staticmethod
    def hat(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """The skew matrix ``hat(omega)`` with ``hat(omega) @ v == cross(omega, v)``."""
        ops = backend_for(omega)
        x, y, z = ops.unstack(omega, 3)
        zero = 0.0 * x
        return ops.matrix(((zero, -z, y), (z, zero, -x), (-y, x, zero)))

    @staticmethod
    def vee(matrix: Float[Array, "*batch 3 3"]) -> Float[Array, "*batch 3"]:
        """Inverse of :meth:`hat`: ``vee(hat(omega)) == omega``."""
        ops = backend_for(matrix)
        if ops.is_jax:
            return jnp.stack([matrix[..., 2, 1], matrix[..., 0, 2], matrix[..., 1, 0]], axis=-1)
        return ops.vector((matrix[2, 1], matrix[0, 2], matrix[1, 0]))

    @staticmethod
    def left_jacobian(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """``J_l(omega)``: ``exp(omega + d) ≈ exp(J_l d) @ exp(omega)``; ``I + aK + bK²``."""
        return _jacobian(omega, sign=1.0, inverse=False)

    @staticmethod
    def right_jacobian(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """``J_r(omega) = J_l(-omega)``: ``exp(omega + d) ≈ exp(omega) @ exp(J_r d)``."""
        return _jacobian(omega, sign=-1.0, inverse=False)

    @staticmethod
    def left_jacobian_inverse(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """``J_l(omega)^-1 = I - K/2 + c K²``."""
        return _jacobian(omega, sign=1.0, inverse=True)

    @staticmethod
    def right_jacobian_inverse(omega: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3 3"]:
        """``J_r(omega)^-1 = I + K/2 + c K²``."""
        return _jacobian(omega, sign=-1.0, inverse=True)


def _jacobian(omega: Any, sign: float, inverse: bool) -> Any:
    ops = backend_for(omega)
    if ops.is_jax:
        omega = _as_float(omega)
        check_trailing_shape("so3 tangent omega", omega, (3,))
    w = ops.unstack(omega, 3)
    theta_sq = dot(w, w)
    if inverse:
        a, b = -0.5, coefficient_c(ops, theta_sq)
    else:
        a, b = coefficient_a(ops, theta_sq), coefficient_b(ops, theta_sq)
    return ops.matrix(rows_identity_plus(ops, sign * a, b, w))


def _quat_zyx(ops: Backend, z: Any, y: Any, x: Any) -> Quat:
    """Quaternion of ``Rz(z) @ Ry(y) @ Rx(x)``."""
    cz, sz = ops.cos(0.5 * z), ops.sin(0.5 * z)
    cy, sy = ops.cos(0.5 * y), ops.sin(0.5 * y)
    cx, sx = ops.cos(0.5 * x), ops.sin(0.5 * x)
    return (
        cz * cy * cx + sz * sy * sx,
        cz * cy * sx - sz * sy * cx,
        cz * sy * cx + sz * cy * sx,
        sz * cy * cx - cz * sy * sx,
    )


def _check_unit_norm(wxyz: Any) -> None:
    if is_concrete(wxyz):
        q = np.asarray(wxyz)
        tol = ROTATION_TOLERANCE.get(q.dtype, 1e-6)
        err = np.abs(np.linalg.norm(q, axis=-1) - 1.0)
        if np.any(err > tol):
            raise ValueError(
                f"quaternion must have unit norm (tolerance {tol:g}), got norms off by up to "
                f"{float(np.max(err)):.3g}"
            )


def _check_rotation_matrix(matrix: Any) -> None:
    if is_concrete(matrix):
        m = np.asarray(matrix)
        tol = ROTATION_TOLERANCE.get(m.dtype, 1e-6)
        err = np.max(np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3)), axis=(-1, -2), initial=0.0)
        det = np.linalg.det(m) if m.size else np.ones(())
        if np.any(err > tol) or np.any(det <= 0):
            raise ValueError(
                "matrix is not a rotation: expected R^T R == I within "
                f"{tol:g} and det R > 0, got max |R^T R - I| = {float(np.max(err)):.3g}, "
                f"min det = {float(np.min(det)):.3g}"
            )
