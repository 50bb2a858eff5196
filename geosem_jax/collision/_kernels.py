"""Signed distances of placed primitives on bare arrays (the maths; no labels).

Layout: structure of arrays. A vector is a tuple of 3 arrays, a rotation a tuple of 3 rows
of 3 arrays (``R[i][j]``), shape parameters a tuple of 3 arrays; all broadcast together, so
XLA runs every formula over contiguous batches (an array with a trailing axis of 3 would
vectorise poorly on CPUs). Every kernel ``kernel(ra, ta, pa, rb, tb, pb)`` takes the shapes'
rotations and translations in one common frame and their parameters (see ``_shapes``), and
returns the signed distance: the distance between the shapes when apart, minus the
penetration depth (the shortest translation that separates them) when they overlap. All are
exact (no iterations):

- swept–swept (sphere, capsule): segment–segment closest points (Ericson, *Real-Time Collision
  Detection*, 2005, §5.1.9), minus both radii;
- swept–box: apart, the least of the two end points' distances to the box and the twelve
  segment–edge distances (the closest features of a segment and a box are one of those);
  segment inside the box, the separating-axis overlap over the box's three face normals and
  the three ``segment × edge`` directions (the face normals of the box swept along the
  segment, so the least overlap is the penetration depth); minus the radius in both cases;
- box–box: apart, the least of the 16 vertex–box and 144 edge–edge distances; overlapping,
  the least overlap over the 15 separating axes (face normals of the Minkowski difference:
  the exact penetration depth);
- swept–half space, box–half space: the lowest support point's height.

Gradients: closest-point parameters go through ``lax.stop_gradient`` (the envelope theorem:
the derivative of a minimum is the partial derivative at the minimiser), norms and
normalisations are "safe" (``jnp.where`` guards, zero gradient at zero length), so values and
gradients are finite at contact, at zero distance, and for parallel or coincident segments.
"""

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

Array = Any
Vec = tuple[Any, Any, Any]
Rot = tuple[Vec, Vec, Vec]

# The 12 box edges in units of the half extents: for axis k, the four edges parallel to it
# start at -h_k on k and at (+-h_i, +-h_j) on the other two, and run 2 h_k along k.
_start, _direction = [], []
for _k in range(3):
    _others = [i for i in range(3) if i != _k]
    for _a in (-1.0, 1.0):
        for _b in (-1.0, 1.0):
            _s = [0.0, 0.0, 0.0]
            _s[_k], _s[_others[0]], _s[_others[1]] = -1.0, _a, _b
            _d = [0.0, 0.0, 0.0]
            _d[_k] = 2.0
            _start.append(_s)
            _direction.append(_d)
EDGE_START = np.array(_start).T  # (3, 12)
EDGE_DIR = np.array(_direction).T
VERTICES = np.array(
    [[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)]
).T  # (3, 8)


def dot(a: Vec, b: Vec) -> Array:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a: Vec, s: Array) -> Vec:
    return (a[0] * s, a[1] * s, a[2] * s)


def cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def column(r: Rot, j: int) -> Vec:
    return (r[0][j], r[1][j], r[2][j])


def rotate(r: Rot, v: Vec) -> Vec:
    """``R v``."""
    return (dot(r[0], v), dot(r[1], v), dot(r[2], v))


def rotate_back(r: Rot, v: Vec) -> Vec:
    """``Rᵀ v``."""
    return (dot(column(r, 0), v), dot(column(r, 1), v), dot(column(r, 2), v))


def safe_sqrt_of_square(sq: Array) -> Array:
    """``sqrt(sq)`` for ``sq >= 0`` with a zero (not NaN) gradient at 0."""
    positive = sq > 0
    # the safe value inside jnp.where: sqrt never sees 0, so its gradient stays finite
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def safe_norm(v: Vec) -> Array:
    return safe_sqrt_of_square(dot(v, v))


def _tiny(dtype: Any) -> float:
    return float(np.finfo(dtype).eps) ** 2 * 16.0


def segment_parameters(p1: Vec, d1: Vec, p2: Vec, d2: Vec) -> tuple[Array, Array]:
    """``(s, t)`` in ``[0, 1]`` of the closest points ``p1 + s d1`` and ``p2 + t d2`` of two
    segments (Ericson 2005, ``ClosestPtSegmentSegment``; degenerate and parallel segments
    included), without gradient."""
    p1, d1, p2, d2 = jax.tree_util.tree_map(lax.stop_gradient, (p1, d1, p2, d2))
    dtype = jnp.result_type(*p1, *d1, *p2, *d2)
    tiny = _tiny(dtype)
    eps = float(np.finfo(dtype).eps)
    r = sub(p1, p2)
    a = dot(d1, d1)
    e = dot(d2, d2)
    f = dot(d2, r)
    c = dot(d1, r)
    b = dot(d1, d2)
    a_ok = a > tiny
    e_ok = e > tiny
    a_safe = jnp.where(a_ok, a, 1.0)
    e_safe = jnp.where(e_ok, e, 1.0)
    denom = a * e - b * b
    d_ok = denom > 16.0 * eps * a * e
    s = jnp.where(d_ok, jnp.clip((b * f - c * e) / jnp.where(d_ok, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e_safe
    s = jnp.where(
        t < 0.0,
        jnp.clip(-c / a_safe, 0.0, 1.0),
        jnp.where(t > 1.0, jnp.clip((b - c) / a_safe, 0.0, 1.0), s),
    )
    t = jnp.clip(t, 0.0, 1.0)
    s_point = jnp.clip(-c / a_safe, 0.0, 1.0)  # the second segment is a point
    t_point = jnp.clip(f / e_safe, 0.0, 1.0)  # the first segment is a point
    s = jnp.where(a_ok, jnp.where(e_ok, s, s_point), 0.0)
    t = jnp.where(a_ok, jnp.where(e_ok, t, 0.0), jnp.where(e_ok, t_point, 0.0))
    return s, t


def segment_distance(p1: Vec, d1: Vec, p2: Vec, d2: Vec) -> Array:
    """The distance between the segments ``p1 + s d1`` and ``p2 + t d2``, ``s, t in [0, 1]``."""
    s, t = segment_parameters(p1, d1, p2, d2)
    return safe_norm(sub(add(p1, scale(d1, s)), add(p2, scale(d2, t))))


def _segment(r: Rot, t: Vec, half_length: Array) -> tuple[Vec, Vec]:
    """Start point and direction of a swept shape's segment (along its frame's ``z``)."""
    axis = column(r, 2)
    return sub(t, scale(axis, half_length)), scale(axis, 2.0 * half_length)


def point_box_distance(p: Vec, half: Vec) -> Array:
    """Unsigned distance of a point (box frame) to the box (0 inside)."""
    gap = tuple(jnp.maximum(jnp.abs(p[i]) - half[i], 0.0) for i in range(3))
    return safe_norm(gap)  # type: ignore[arg-type]


def swept_swept(ra: Rot, ta: Vec, pa: Vec, rb: Rot, tb: Vec, pb: Vec) -> Array:
    """Sphere/capsule vs sphere/capsule."""
    p1, d1 = _segment(ra, ta, pa[1])
    p2, d2 = _segment(rb, tb, pb[1])
    return segment_distance(p1, d1, p2, d2) - pa[0] - pb[0]


def _overlap(lo_a: Array, hi_a: Array, lo_b: Array, hi_b: Array) -> Array:
    """How far two intervals overlap (negative: the gap between them)."""
    return jnp.minimum(hi_a - lo_b, hi_b - lo_a)


def expand(v: Vec) -> Vec:
    """A trailing axis of one on every component (to broadcast against edges/vertices)."""
    return (v[0][..., None], v[1][..., None], v[2][..., None])


def _edges(half: Vec, dtype: Any) -> tuple[Vec, Vec]:
    """The twelve edges of a box (its frame): start points and directions, trailing axis 12.
    (A trailing axis measured faster than a leading one with XLA on CPUs.)"""
    start = tuple(jnp.asarray(EDGE_START[i], dtype) * half[i][..., None] for i in range(3))
    direction = tuple(jnp.asarray(EDGE_DIR[i], dtype) * half[i][..., None] for i in range(3))
    return start, direction


def swept_box(ra: Rot, ta: Vec, pa: Vec, rb: Rot, tb: Vec, pb: Vec) -> Array:
    """Sphere/capsule (a) vs box (b), in the box's frame."""
    dtype = jnp.result_type(*ta, *tb)
    half = pb
    p_world, d_world = _segment(ra, ta, pa[1])
    p = rotate_back(rb, sub(p_world, tb))
    d = rotate_back(rb, d_world)
    q = add(p, d)
    # apart: end points and the twelve edges
    edge_p, edge_d = _edges(half, dtype)
    edges = segment_distance(expand(p), expand(d), edge_p, edge_d)
    apart = jnp.minimum(
        jnp.minimum(point_box_distance(p, half), point_box_distance(q, half)),
        jnp.min(edges, axis=-1),
    )
    # overlapping: separating axes. Box normals: the segment's interval against [-h, h];
    depth = jnp.min(
        jnp.stack(
            [
                _overlap(jnp.minimum(p[i], q[i]), jnp.maximum(p[i], q[i]), -half[i], half[i])
                for i in range(3)
            ]
        ),
        axis=0,
    )
    # d x e_i (perpendicular to the segment, which projects to the point n·p).
    rel_tiny = 1e-8 if dtype == jnp.float32 else 1e-14
    threshold = rel_tiny * dot(d, d) + _tiny(dtype)
    zero = 0.0 * d[0]
    for n in ((zero, d[2], -d[1]), (-d[2], zero, d[0]), (d[1], -d[0], zero)):
        sq = dot(n, n)
        ok = sq > threshold
        inv = jnp.where(ok, 1.0 / jnp.sqrt(jnp.where(ok, sq, 1.0)), 0.0)
        centre = dot(n, p) * inv
        radius = (jnp.abs(n[0]) * half[0] + jnp.abs(n[1]) * half[1] + jnp.abs(n[2]) * half[2]) * inv
        depth = jnp.where(ok, jnp.minimum(depth, radius - jnp.abs(centre)), depth)
    return jnp.where(depth > 0.0, -depth, apart) - pa[0]


def box_box(ra: Rot, ta: Vec, pa: Vec, rb: Rot, tb: Vec, pb: Vec) -> Array:
    """Box (a) vs box (b), in a's frame."""
    dtype = jnp.result_type(*ta, *tb)
    # b's axes and centre in a's frame: rel[i][j] = (R_aᵀ R_b)[i][j]
    b_axes = [rotate_back(ra, column(rb, j)) for j in range(3)]
    rel = tuple(tuple(b_axes[j][i] for j in range(3)) for i in range(3))
    c = rotate_back(ra, sub(tb, ta))
    ha, hb = pa, pb
    a_axes = [
        (1.0 + 0.0 * c[0], 0.0 * c[0], 0.0 * c[0]),
        (0.0 * c[0], 1.0 + 0.0 * c[0], 0.0 * c[0]),
        (0.0 * c[0], 0.0 * c[0], 1.0 + 0.0 * c[0]),
    ]
    depth: Any = None
    candidates = a_axes + b_axes + [cross(a, b) for a in a_axes for b in b_axes]
    threshold = 1e-8 if dtype == jnp.float32 else 1e-14
    for k, n in enumerate(candidates):
        sq = dot(n, n)
        ok = sq > threshold
        inv = jnp.where(ok, 1.0 / jnp.sqrt(jnp.where(ok, sq, 1.0)), 0.0)
        radius_a = (jnp.abs(n[0]) * ha[0] + jnp.abs(n[1]) * ha[1] + jnp.abs(n[2]) * ha[2]) * inv
        radius_b = sum(jnp.abs(dot(n, b_axes[j])) * hb[j] for j in range(3)) * inv
        overlap = radius_a + radius_b - jnp.abs(dot(n, c)) * inv
        overlap = overlap if k < 6 else jnp.where(ok, overlap, jnp.inf)
        depth = overlap if depth is None else jnp.minimum(depth, overlap)
    # apart: vertices of each against the other, edges against edges
    corners_b = tuple(jnp.asarray(VERTICES[i], dtype) * hb[i][..., None] for i in range(3))
    rel_e = tuple(tuple(x[..., None] for x in row) for row in rel)
    vb = add(rotate(rel_e, corners_b), expand(c))  # type: ignore[arg-type]
    corners_a = tuple(jnp.asarray(VERTICES[i], dtype) * ha[i][..., None] for i in range(3))
    va_in_b = rotate_back(rel_e, sub(corners_a, expand(c)))  # type: ignore[arg-type]
    vertex = jnp.minimum(
        jnp.min(point_box_distance(vb, expand(ha)), axis=-1),
        jnp.min(point_box_distance(va_in_b, expand(hb)), axis=-1),
    )
    ea_p, ea_d = _edges(ha, dtype)
    eb_p0, eb_d0 = _edges(hb, dtype)
    eb_p = add(rotate(rel_e, eb_p0), expand(c))  # type: ignore[arg-type]
    eb_d = rotate(rel_e, eb_d0)  # type: ignore[arg-type]
    col = lambda v: tuple(x[..., :, None] for x in v)  # noqa: E731
    row = lambda v: tuple(x[..., None, :] for x in v)  # noqa: E731
    edges = segment_distance(col(ea_p), col(ea_d), row(eb_p), row(eb_d))
    apart = jnp.minimum(vertex, jnp.min(edges, axis=(-1, -2)))
    return jnp.where(depth > 0.0, -depth, apart)


def swept_halfspace(ra: Rot, ta: Vec, pa: Vec, rb: Rot, tb: Vec, pb: Vec) -> Array:
    """Sphere/capsule (a) vs the half space ``z <= 0`` of b's frame."""
    normal = column(rb, 2)
    height = dot(normal, sub(ta, tb))
    reach = jnp.abs(dot(normal, column(ra, 2))) * pa[1]
    return height - reach - pa[0]


def box_halfspace(ra: Rot, ta: Vec, pa: Vec, rb: Rot, tb: Vec, pb: Vec) -> Array:
    """Box (a) vs the half space ``z <= 0`` of b's frame."""
    normal = column(rb, 2)
    height = dot(normal, sub(ta, tb))
    reach = sum(jnp.abs(dot(normal, column(ra, j))) * pa[j] for j in range(3))
    return height - reach


KERNELS = {
    ("swept", "swept"): swept_swept,
    ("swept", "box"): swept_box,
    ("box", "box"): box_box,
    ("swept", "halfspace"): swept_halfspace,
    ("box", "halfspace"): box_halfspace,
}
"""The kernel of each unordered pair of kinds, keyed in the order of its arguments."""

JITTED = {key: jax.jit(kernel) for key, kernel in KERNELS.items()}
"""The kernels compiled once per argument shapes and dtype (parameters are arguments, so
shapes of any size share one compilation); inlined when called inside a user's ``jit``."""


def kernel_for(kind_a: str, kind_b: str) -> tuple[Any, bool]:
    """The (jitted) kernel of a pair of kinds and whether its arguments must be swapped."""
    if (kind_a, kind_b) in KERNELS:
        return JITTED[(kind_a, kind_b)], False
    if (kind_b, kind_a) in KERNELS:
        return JITTED[(kind_b, kind_a)], True
    raise ValueError(
        "the distance between two half spaces is not defined (they intersect unless parallel); "
        "collision pairs need at least one bounded shape"
    )


def matrix_to_soa(matrix: Array) -> tuple[Rot, Vec]:
    """``(R rows, t)`` components of homogeneous matrices ``(..., 4, 4)``."""
    r = tuple(tuple(matrix[..., i, j] for j in range(3)) for i in range(3))
    t = tuple(matrix[..., i, 3] for i in range(3))
    return r, t  # type: ignore[return-value]


def parameters_soa(values: Array) -> Vec:
    """Shape parameters ``(..., 3)`` as three arrays."""
    return (values[..., 0], values[..., 1], values[..., 2])
