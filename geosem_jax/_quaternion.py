"""Unit-quaternion kernels on components ``(w, x, y, z)`` (Hamilton product).

Written once on component tuples through a `Backend`, so that SO3,
SE3, the kinematics and the CasADi expressions use the very same formulas.
"""

from typing import Any

from geosem_jax._backend import Backend
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._vector import Rows3, Vec3, cross

Quat = tuple[Any, Any, Any, Any]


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
    """``q*``, the inverse of a unit quaternion."""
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


def quat_to_matrix_rows(q: Quat) -> Rows3:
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


def quat_from_matrix_rows(ops: Backend, m: Rows3) -> Quat:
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
    """``q / |q|``."""
    inv = 1.0 / ops.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv)


def quat_from_zyx(ops: Backend, z: Any, y: Any, x: Any) -> Quat:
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
