"""3-vector and 3x3 kernels on components, shared by the groups, relations and kinematics.

A 3-vector is a tuple of three components and a 3x3 matrix a tuple of three rows; components
are arrays, CasADi expressions or Python floats (exact constants that the constant-aware sums
of `sum_of_products` fold away).
"""

from typing import Any

from geosem_jax._numerics import sum_of_products as _sp

Vec3 = tuple[Any, Any, Any]
Rows3 = tuple[Vec3, Vec3, Vec3]


def cross(a: Vec3, b: Vec3) -> Vec3:
    """``a × b``."""
    return (
        _sp((a[1], b[2]), (-1.0, a[2], b[1])),
        _sp((a[2], b[0]), (-1.0, a[0], b[2])),
        _sp((a[0], b[1]), (-1.0, a[1], b[0])),
    )


def dot(a: Vec3, b: Vec3) -> Any:
    """``a · b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def add(a: Vec3, b: Vec3) -> Vec3:
    """``a + b``."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(s: Any, a: Vec3) -> Vec3:
    """``s * a``."""
    return (s * a[0], s * a[1], s * a[2])


def hat_rows(w: Vec3) -> Rows3:
    """Rows of the skew matrix ``hat(w)``: ``hat(w) @ v == cross(w, v)``."""
    zero = 0.0 * w[0]
    return ((zero, -w[2], w[1]), (w[2], zero, -w[0]), (-w[1], w[0], zero))


def mat_mul(a: Rows3, b: Rows3) -> Rows3:
    """``a @ b``."""
    return tuple(  # type: ignore[return-value]
        tuple(a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3))
        for i in range(3)
    )


def mat_lin(*terms: tuple[Any, Rows3]) -> Rows3:
    """``sum(coefficient * matrix for coefficient, matrix in terms)``."""
    return tuple(  # type: ignore[return-value]
        tuple(sum(c * m[i][j] for c, m in terms) for j in range(3)) for i in range(3)
    )
