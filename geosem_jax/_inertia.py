"""Spatial inertia on bare coordinates: one formula for JAX arrays, CasADi and Python floats.

A spatial inertia about a point ``o``, in a coordinate frame, is the 10-vector
``(m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz)`` (pinocchio's dynamic-parameter order):
the mass ``m``, the first moment ``h = m c`` (``c``: the centre of mass w.r.t. ``o``) and the
rotational inertia ``I_o`` about ``o`` (not about the centre of mass). With a twist
``ξ = (v, ω)`` at ``o`` in the same frame the momentum ``(p, L)`` at ``o`` is::

    p = m v + ω × h          (the linear momentum, m times the velocity of the centre of mass)
    L = I_o ω + h × v        (the angular momentum about o)

Every function takes and returns *component tuples* (10 components for an inertia, 6 for
twists and momenta, 3 for vectors, 9 row-major for a rotation matrix): arrays of one shape,
CasADi expressions or Python floats.
"""

import math
from typing import Any

import numpy as np

__all__ = [
    "INERTIA_SIZE",
    "inertia_at",
    "inertia_from_urdf",
    "inertia_matrix",
    "inertia_rotated",
    "inertia_times_twist",
]

INERTIA_SIZE = 10

Ten = tuple[Any, ...]


def _sym(c: Ten) -> tuple[tuple[Any, Any, Any], tuple[Any, Any, Any], tuple[Any, Any, Any]]:
    """The symmetric 3x3 rotational inertia of ``c`` as rows."""
    ixx, ixy, iyy, ixz, iyz, izz = c[4:]
    return ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))


def _cross(a: Any, b: Any) -> tuple[Any, Any, Any]:
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def inertia_at(c: Ten, p: Any) -> Ten:
    """The inertia about the point ``o + p`` (``p``: the new point w.r.t. the old one).

    Parallel-axis theorem without dividing by the mass:
    ``h' = h - m p``, ``I' = I + (m |p|² - 2 h·p) 1 + h pᵀ + p hᵀ - m p pᵀ``.
    """
    m, hx, hy, hz = c[:4]
    px, py, pz = p
    ixx, ixy, iyy, ixz, iyz, izz = c[4:]
    hp = hx * px + hy * py + hz * pz
    diagonal = m * (px * px + py * py + pz * pz) - 2.0 * hp
    return (
        m,
        hx - m * px,
        hy - m * py,
        hz - m * pz,
        ixx + diagonal + 2.0 * hx * px - m * px * px,
        ixy + hx * py + px * hy - m * px * py,
        iyy + diagonal + 2.0 * hy * py - m * py * py,
        ixz + hx * pz + px * hz - m * px * pz,
        iyz + hy * pz + py * hz - m * py * pz,
        izz + diagonal + 2.0 * hz * pz - m * pz * pz,
    )


def inertia_rotated(rows: Any, c: Ten) -> Ten:
    """The inertia in a new coordinate frame: ``h' = R h``, ``I' = R I Rᵀ``; ``rows`` are
    the 3 rows of ``R`` (the current frame w.r.t. the new one)."""
    m = c[0]
    h = c[1:4]
    inertia = _sym(c)
    rh = tuple(r[0] * h[0] + r[1] * h[1] + r[2] * h[2] for r in rows)
    # (R I)[i][k], then (R I Rᵀ)[i][j] = sum_k (R I)[i][k] R[j][k]
    ri = [[sum(rows[i][a] * inertia[a][k] for a in range(3)) for k in range(3)] for i in range(3)]
    out = {}
    for i, j in ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)):
        out[i, j] = ri[i][0] * rows[j][0] + ri[i][1] * rows[j][1] + ri[i][2] * rows[j][2]
    return (m, *rh, out[0, 0], out[0, 1], out[1, 1], out[0, 2], out[1, 2], out[2, 2])


def inertia_times_twist(c: Ten, xi: Any) -> tuple[Any, ...]:
    """The momentum ``(m v + ω × h, I ω + h × v)`` of the twist ``ξ = (v, ω)``."""
    m, h = c[0], c[1:4]
    v, w = xi[:3], xi[3:]
    wh = _cross(w, h)
    hv = _cross(h, v)
    inertia = _sym(c)
    linear = tuple(m * v[i] + wh[i] for i in range(3))
    angular = tuple(
        inertia[i][0] * w[0] + inertia[i][1] * w[1] + inertia[i][2] * w[2] + hv[i] for i in range(3)
    )
    return linear + angular


def inertia_matrix(c: Any) -> np.ndarray:
    """The 6x6 matrix of a (NumPy) inertia for twists ``(v, ω)``:
    ``[[m 1, -[h]×], [[h]×, I]]``."""
    c = np.asarray(c, dtype=np.float64)
    m, h = c[..., 0], c[..., 1:4]
    zero = np.zeros_like(m)
    hx = np.stack(
        [
            np.stack([zero, -h[..., 2], h[..., 1]], -1),
            np.stack([h[..., 2], zero, -h[..., 0]], -1),
            np.stack([-h[..., 1], h[..., 0], zero], -1),
        ],
        -2,
    )
    rows = np.array(_sym(tuple(np.moveaxis(c, -1, 0))))
    inertia = np.moveaxis(rows, (0, 1), (-2, -1))
    top = np.concatenate([m[..., None, None] * np.eye(3), -hx], -1)
    bottom = np.concatenate([hx, inertia], -1)
    return np.concatenate([top, bottom], -2)


def _rpy_rows(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (URDF)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def inertia_from_urdf(
    mass: float, xyz: tuple[float, ...], rpy: tuple[float, ...], inertia: tuple[float, ...]
) -> tuple[float, ...]:
    """The 10 float64 coordinates, about the link origin in the link frame, of a URDF
    ``<inertial>`` (``inertia = (ixx, ixy, ixz, iyy, iyz, izz)`` about the centre of mass, in
    the axes of ``rpy``; the centre of mass at ``xyz``)."""
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    at_com = (mass, 0.0, 0.0, 0.0, ixx, ixy, iyy, ixz, iyz, izz)
    rows = tuple(tuple(float(v) for v in row) for row in _rpy_rows(*rpy))
    rotated = inertia_rotated(rows, at_com)
    # the centre of mass is at xyz: the link origin is at -xyz w.r.t. it
    about_origin = inertia_at(rotated, tuple(-float(v) for v in xyz))
    return tuple(float(v) for v in about_origin)
