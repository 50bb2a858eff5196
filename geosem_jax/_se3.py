"""SE(3), the rigid motions, stored as a unit quaternion ``wxyz`` and a translation ``xyz``.

Matrix convention: ``T.as_matrix()`` is the 4x4 homogeneous matrix of ``{point}`` in ``{ref}``,
``p_ref = T @ p_point``; composition in matrix order ``T_b_a @ T_a_c == T_b_c``. Tangent vectors
are ``xi = (v, omega)``, linear part first. Jacobians use the right perturbation
``T ⊕ xi = T @ exp(xi)``. The left Jacobian of SE3 follows Barfoot, "State Estimation for
Robotics" (2017), eq. 7.86 (its ``Q`` block).
"""

from typing import Any, Self

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from geosem_jax._backend import Backend, backend_for
from geosem_jax._base import LieGroup, accepts_shape_structs
from geosem_jax._numerics import ROTATION_TOLERANCE, alternating_series, series_or_exact
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import (
    Quat,
    quat_conjugate,
    quat_multiply,
    quat_rotate,
    quat_to_matrix_rows,
)
from geosem_jax._so3 import (
    SO3,
    RollPitchYaw,
    apply_identity_plus,
    check_representable_angle,
    coefficient_a,
    coefficient_b,
    coefficient_c,
    rows_identity_plus,
    so3_angle,
    so3_exp,
    so3_log_parts,
)
from geosem_jax._validation import real_array, require
from geosem_jax._vector import Rows3, Vec3, add, dot, hat_rows, mat_lin, mat_mul, scale

# ---------------------------------------------------------------------------------------------
# Component kernels
# ---------------------------------------------------------------------------------------------


def se3_compose(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
    """``a @ b`` on ``(w, x, y, z, tx, ty, tz)`` components."""
    qa, ta = a[:4], a[4:]
    qb, tb = b[:4], b[4:]
    r = quat_rotate(qa, tb)
    return quat_multiply(qa, qb) + tuple(_sp((t,), (u,)) for t, u in zip(ta, r, strict=True))


def se3_inverse(a: tuple[Any, ...]) -> tuple[Any, ...]:
    """``a^-1``: ``(q*, -R(q*) t)``."""
    q_inv = quat_conjugate(a[:4])
    return q_inv + scale(-1.0, quat_rotate(q_inv, a[4:]))


def se3_exp(ops: Backend, v: Vec3, omega: Vec3) -> tuple[Any, ...]:
    """``exp((v, omega))``: rotation ``exp(omega)``, translation ``V(omega) @ v``.

    ``V = I + a K + b K²`` with ``K = hat(omega)``, ``a = (1-cos t)/t²``, ``b = (t-sin t)/t³``:
    exact series near ``t = 0`` (``V`` is *not* replaced by ``I`` or ``R`` there).
    """
    theta_sq, theta = so3_angle(ops, omega)
    a = ops.once(coefficient_a(ops, theta_sq, theta))
    b = ops.once(coefficient_b(ops, theta_sq, theta))
    return so3_exp(ops, omega) + apply_identity_plus(a, b, omega, v)


def se3_log(ops: Backend, c: tuple[Any, ...]) -> tuple[Vec3, Vec3]:
    """``(v, omega)`` with ``exp((v, omega)) == c``: ``v = V(omega)^-1 t``."""
    omega, theta_sq, cot_half = so3_log_parts(ops, c[:4])
    v = apply_identity_plus(-0.5, ops.once(coefficient_c(ops, theta_sq, cot_half)), omega, c[4:])
    return v, omega


_C2_SERIES = alternating_series(4)  # (t² + 2 cos t - 2) / (2 t⁴)
_C3_SERIES = [(-1) ** k * (k + 1) / float(np.prod(np.arange(1.0, 2 * k + 6))) for k in range(7)]
# (2t - 3 sin t + t cos t) / (2 t⁵)


def coefficient_q2(ops: Backend, theta_sq: Any) -> Any:
    """``(t**2 + 2 cos t - 2) / (2 t**4)``, the ``WWV`` coefficient of Barfoot's ``Q``."""

    def exact(t_sq: Any) -> Any:
        return (t_sq + 2.0 * ops.cos(ops.sqrt(t_sq)) - 2.0) / (2.0 * t_sq * t_sq)

    return series_or_exact(ops, theta_sq, exact, _C2_SERIES)


def coefficient_q3(ops: Backend, theta_sq: Any) -> Any:
    """``(2t - 3 sin t + t cos t) / (2 t**5)``, the ``WVWW`` coefficient of Barfoot's ``Q``."""

    def exact(t_sq: Any) -> Any:
        t = ops.sqrt(t_sq)
        return (2.0 * t - 3.0 * ops.sin(t) + t * ops.cos(t)) / (2.0 * t_sq * t_sq * t)

    return series_or_exact(ops, theta_sq, exact, _C3_SERIES)


def _q_block(ops: Backend, v: Vec3, omega: Vec3) -> Rows3:
    """Barfoot's ``Q(v, omega)``, the off-diagonal block of the SE3 left Jacobian."""
    theta_sq = dot(omega, omega)
    c1 = coefficient_b(ops, theta_sq)
    c2 = coefficient_q2(ops, theta_sq)
    c3 = coefficient_q3(ops, theta_sq)
    V, W = hat_rows(v), hat_rows(omega)
    WV, VW = mat_mul(W, V), mat_mul(V, W)
    WVW = mat_mul(WV, W)
    WWV, VWW = mat_mul(W, WV), mat_mul(VW, W)
    WVWW, WWVW = mat_mul(WVW, W), mat_mul(W, WVW)
    return mat_lin(
        (0.5, V),
        (c1, WV),
        (c1, VW),
        (c1, WVW),
        (c2, WWV),
        (c2, VWW),
        (-3.0 * c2, WVW),
        (c3, WVWW),
        (c3, WWVW),
    )


def _block_matrix(ops: Backend, top_left: Rows3, top_right: Rows3, bottom_right: Rows3) -> Any:
    zero = 0.0 * top_left[0][0]
    rows = [tuple(top_left[i]) + tuple(top_right[i]) for i in range(3)]
    rows += [(zero, zero, zero) + tuple(bottom_right[i]) for i in range(3)]
    return ops.matrix(rows)


def _se3_jacobian(xi: Any, sign: float, inverse: bool) -> Any:
    ops = backend_for(xi)
    if ops.is_jax:
        xi = real_array("se3 tangent xi", xi, (6,), finite=False)
    c = ops.unstack(xi, 6)
    v = scale(sign, c[:3])
    omega = scale(sign, c[3:])
    theta_sq = dot(omega, omega)
    Q = _q_block(ops, v, omega)
    if not inverse:
        J = rows_identity_plus(
            ops, coefficient_a(ops, theta_sq), coefficient_b(ops, theta_sq), omega
        )
        return _block_matrix(ops, J, Q, J)
    J_inv = rows_identity_plus(ops, -0.5, coefficient_c(ops, theta_sq), omega)
    off = mat_lin((-1.0, mat_mul(mat_mul(J_inv, Q), J_inv)))
    return _block_matrix(ops, J_inv, off, J_inv)


# ---------------------------------------------------------------------------------------------
# The group
# ---------------------------------------------------------------------------------------------


class SE3(LieGroup):
    """A batch of rigid motions: unit quaternion ``wxyz`` plus translation ``xyz``.

    Components ``(w, x, y, z, tx, ty, tz)``, each of shape ``batch_axes``.
    ``T.as_matrix() == [[R, t], [0, 1]]`` with ``p_ref == T @ p_point``; the adjoint satisfies
    ``T @ SE3.exp(xi) == SE3.exp(T.adjoint() @ xi) @ T`` for ``xi = (v, omega)``.
    """

    __slots__ = ()
    matrix_dim = 4
    parameters_dim = 7
    storage_dim = 8
    tangent_dim = 6

    # -- constructors -------------------------------------------------------------------------

    @classmethod
    @accepts_shape_structs
    def from_rotation_translation(
        cls, rotation: SO3, translation: Float[Array, "*batch 3"]
    ) -> Self:
        """``[[R, t], [0, 1]]`` from an [`SO3`][] and translations ``(*batch, 3)``."""
        if not isinstance(rotation, SO3):
            raise TypeError(f"rotation must be an SO3, got {type(rotation).__name__}")
        ops = backend_for(translation, *rotation.wxyz_components)
        if ops.is_jax:
            translation = real_array("translation", translation, (3,))
        return cls._from_broadcast_components(
            rotation.wxyz_components + tuple(ops.unstack(translation, 3))
        )

    @classmethod
    @accepts_shape_structs
    def from_translation(cls, translation: Float[Array, "*batch 3"]) -> Self:
        """A pure translation."""
        ops = backend_for(translation)
        if not ops.is_jax:
            return cls.from_rotation_translation(
                SO3._from_components((1.0, 0.0, 0.0, 0.0)), translation
            )
        translation = real_array("translation", translation, (3,))
        shape = np.shape(translation)[:-1]
        return cls.from_rotation_translation(SO3.identity(shape, translation.dtype), translation)

    @classmethod
    @accepts_shape_structs
    def from_parameters(cls, wxyz_xyz: Float[Array, "*batch 7"], normalize: bool = False) -> Self:
        """From the interleaved layout ``wxyz_xyz``, shape ``(*batch, 7)`` (the quaternion as
        in [`SO3.from_quaternion_wxyz`][])."""
        ops = backend_for(wxyz_xyz)
        if ops.is_jax:
            wxyz_xyz = real_array("wxyz_xyz parameters", wxyz_xyz, (7,), finite=False)
            return cls.from_rotation_translation(
                SO3.from_quaternion_wxyz(wxyz_xyz[..., :4], normalize), wxyz_xyz[..., 4:]
            )
        c = ops.unstack(wxyz_xyz, 7)
        return cls.from_rotation_translation(
            SO3.from_quaternion_wxyz(ops.vector(c[:4]), normalize), ops.vector(c[4:])
        )

    @classmethod
    @accepts_shape_structs
    def from_matrix(cls, matrix: Float[Array, "*batch 4 4"]) -> Self:
        """From homogeneous matrices ``[[R, t], [0, 1]]``, shape ``(*batch, 4, 4)``."""
        ops = backend_for(matrix)
        if not ops.is_jax:
            return cls.from_rotation_translation(SO3.from_matrix(matrix[:3, :3]), matrix[:3, 3])
        matrix = real_array("homogeneous matrix", matrix, (4, 4))
        tol = ROTATION_TOLERANCE.get(np.dtype(matrix.dtype), 1e-6)
        require(
            matrix[..., 3, :],
            lambda xp, row: xp.any(xp.abs(row - xp.asarray([0.0, 0.0, 0.0, 1.0])) > tol, axis=-1),
            f"homogeneous matrix must have the bottom row [0, 0, 0, 1] (within {tol:g})",
            lambda row: f"got {row.reshape(-1, 4)[0]}",
        )
        return cls.from_rotation_translation(
            SO3.from_matrix(matrix[..., :3, :3]), matrix[..., :3, 3]
        )

    @classmethod
    @accepts_shape_structs
    def from_quaternion_wxyz(
        cls, wxyz: Any, translation: Any = None, normalize: bool = False
    ) -> Self:
        """From unit quaternions ``wxyz`` ``(*batch, 4)`` (as [`SO3.from_quaternion_wxyz`][])
        and optional translations."""
        return cls._with_translation(SO3.from_quaternion_wxyz(wxyz, normalize), translation)

    @classmethod
    @accepts_shape_structs
    def from_quaternion_xyzw(
        cls, xyzw: Any, translation: Any = None, normalize: bool = False
    ) -> Self:
        """From unit quaternions ``xyzw`` (ROS/scipy order) and optional translations."""
        return cls._with_translation(SO3.from_quaternion_xyzw(xyzw, normalize), translation)

    @classmethod
    @accepts_shape_structs
    def from_rpy(cls, roll: Any, pitch: Any, yaw: Any, translation: Any = None) -> Self:
        """KDL ``Frame(Rotation::RPY(roll, pitch, yaw), translation)``."""
        return cls._with_translation(SO3.from_rpy(roll, pitch, yaw), translation)

    @classmethod
    @accepts_shape_structs
    def from_euler_zyx(cls, z: Any, y: Any, x: Any, translation: Any = None) -> Self:
        """KDL ``Frame(Rotation::EulerZYX(z, y, x), translation)``."""
        return cls._with_translation(SO3.from_euler_zyx(z, y, x), translation)

    @classmethod
    @accepts_shape_structs
    def from_axis_angle(cls, axis: Any, angle: Any, translation: Any = None) -> Self:
        """Rotation by ``angle`` about ``axis``, then the optional translation."""
        return cls._with_translation(SO3.from_axis_angle(axis, angle), translation)

    @classmethod
    def _with_translation(cls, rotation: SO3, translation: Any) -> Self:
        if translation is None:
            ops = rotation.ops
            zero = jnp.zeros(rotation.batch_axes, rotation.dtype) if ops.is_jax else 0.0
            return cls._from_components(rotation.wxyz_components + (zero, zero, zero))
        return cls.from_rotation_translation(rotation, translation)

    @classmethod
    @accepts_shape_structs
    def exp(cls, xi: Float[Array, "*batch 6"]) -> Self:
        """``exp(hat(xi))`` for twists ``xi = (v, omega)``, shape ``(*batch, 6)``."""
        ops = backend_for(xi)
        if ops.is_jax:
            xi = real_array("se3 tangent xi", xi, (6,))
            check_representable_angle("se3 tangent xi", xi[..., 3:])
        c = ops.unstack(xi, 6)
        result = cls._from_broadcast_components(se3_exp(ops, c[:3], c[3:]))
        if ops.is_jax:
            # V v = v + a ω×v + b ω×(ω×v) overflows where |ω|²|v| does: say so, eagerly.
            require(
                result._p,
                lambda xp, p: ~xp.isfinite(p),
                "se3 tangent xi: exp overflows the float range (|omega|**2 |v| too large); "
                "reduce the rotation angle modulo 2 pi or the translation",
            )
        return result

    @classmethod
    def sample_uniform(
        cls, key: jax.Array, batch_axes: tuple[int, ...] = (), dtype: Any = None
    ) -> Self:
        """Uniform rotations and translations uniform in ``[-1, 1]³``."""
        key_r, key_t = jax.random.split(key)
        dtype = dtype or jnp.result_type(float)
        rotation = SO3.sample_uniform(key_r, batch_axes, dtype)
        t = jax.random.uniform(key_t, (*batch_axes, 3), dtype=dtype, minval=-1.0, maxval=1.0)
        return cls._from_components(rotation.wxyz_components + (t[..., 0], t[..., 1], t[..., 2]))

    # -- accessors ----------------------------------------------------------------------------
    @property
    def wxyz_components(self) -> Quat:
        """The rotation components ``(w, x, y, z)``."""
        return self._c[:4]

    @property
    def xyz_components(self) -> Vec3:
        """The translation components ``(tx, ty, tz)``."""
        return self._c[4:]

    def rotation(self) -> SO3:
        """The rotation part ``R``."""
        if isinstance(self._p, tuple):
            return SO3._from_stored(self._p[:4])
        return SO3._from_stored(self._p[..., :4])

    def translation(self) -> Float[Array, "*batch 3"]:
        """The translation part ``t``, shape ``(*batch, 3)``."""
        if isinstance(self._p, tuple):
            return self.ops.vector(self._p[4:])
        return self._p[..., 4:7]

    def parameters(self) -> Float[Array, "*batch 7"]:
        """The parameters interleaved as ``wxyz_xyz``, shape ``(*batch, 7)``."""
        return super().parameters()

    def as_rpy(self) -> RollPitchYaw:
        """The rotation's roll, pitch, yaw (KDL ``GetRPY``)."""
        return self.rotation().as_rpy()

    def as_matrix(self) -> Float[Array, "*batch 4 4"]:
        """Homogeneous matrices ``[[R, t], [0, 1]]``, shape ``(*batch, 4, 4)``."""
        r = quat_to_matrix_rows(self.wxyz_components)
        t = self.xyz_components
        zero = 0.0 * t[0]
        rows = [r[i] + (t[i],) for i in range(3)] + [(zero, zero, zero, zero + 1.0)]
        return self.ops.matrix(rows)

    def log(self) -> Float[Array, "*batch 6"]:
        """Twists ``xi = (v, omega)`` with ``SE3.exp(xi) == self``, angle in ``[0, pi]``."""
        v, omega = se3_log(self.ops, self._c)
        return self.ops.vector(v + omega)

    def adjoint(self) -> Float[Array, "*batch 6 6"]:
        """``Ad_T = [[R, hat(t) R], [0, R]]``: ``T @ exp(xi) == exp(Ad_T @ xi) @ T``."""
        r = quat_to_matrix_rows(self.wxyz_components)
        return _block_matrix(self.ops, r, mat_mul(hat_rows(self.xyz_components), r), r)

    # -- group operations ---------------------------------------------------------------------
    @staticmethod
    def _compose_components(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
        return se3_compose(a, b)

    def inverse(self) -> Self:
        """``T^-1 = [[R^T, -R^T t], [0, 1]]``."""
        return type(self)._from_components(se3_inverse(self._c))

    def apply(self, points: Float[Array, "*batch 3"]) -> Float[Array, "*batch 3"]:
        """``R @ p + t`` for points of shape ``(*batch, 3)``."""
        ops, p = self._points(points)
        return ops.vector(add(quat_rotate(self.wxyz_components, p), self.xyz_components))

    def normalize(self) -> Self:
        """The same motion with its quaternion renormalised."""
        return type(self)._from_components(
            self.rotation().normalize().wxyz_components + self.xyz_components
        )

    # -- tangent space ------------------------------------------------------------------------
    @staticmethod
    def hat(xi: Float[Array, "*batch 6"]) -> Float[Array, "*batch 4 4"]:
        """``hat((v, omega)) = [[hat(omega), v], [0, 0]]``."""
        ops = backend_for(xi)
        c = ops.unstack(xi, 6)
        w = hat_rows(c[3:])
        zero = 0.0 * c[0]
        rows = [w[i] + (c[i],) for i in range(3)] + [(zero, zero, zero, zero)]
        return ops.matrix(rows)

    @staticmethod
    def vee(matrix: Float[Array, "*batch 4 4"]) -> Float[Array, "*batch 6"]:
        """Inverse of [`hat`][]: ``vee(hat(xi)) == xi``."""
        return LieGroup._matrix_entries(matrix, ((0, 3), (1, 3), (2, 3), (2, 1), (0, 2), (1, 0)))

    @classmethod
    def _jacobian(cls, xi: Any, sign: float, inverse: bool) -> Any:
        # ``J_l(xi) = [[J_l(w), Q(v, w)], [0, J_l(w)]]`` (Barfoot 2017, eq. 7.86).
        return _se3_jacobian(xi, sign, inverse)
