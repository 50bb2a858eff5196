"""Signed distances of placed primitives on bare arrays (the maths; no labels).

Every kernel takes the shapes' rotations ``R (..., 3, 3)`` and translations ``t (..., 3)`` in
one common frame and their parameters ``(..., 3)`` (see ``_shapes``), broadcasts the leading
axes, and returns the signed distance ``(...)``: the distance between the shapes when they
are apart, minus the penetration depth (the shortest translation that separates them) when
they overlap. All are exact (no iterations):

- swept–swept (sphere, capsule): segment–segment closest points (Ericson, *Real-Time Collision
  Detection*, 2005, §5.1.9), minus both radii;
- swept–box: apart, the least of the two end points' distances to the box and the twelve
  segment–edge distances (the closest features of a segment and a box are one of those);
  segment inside the box, the separating-axis overlap over the box's three face normals and
  the three ``segment × edge`` directions (the face normals of the segment-swept box, so the
  least overlap is the penetration depth); minus the radius in both cases;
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

# The 12 box edges in the box frame, as start + direction in units of the half extents:
# for axis k, the four edges parallel to it start at -h_k on k and at (+-h_i, +-h_j) on the
# other two, and run 2 h_k along k.
_EDGE_START = []
_EDGE_DIR = []
for _k in range(3):
    _others = [i for i in range(3) if i != _k]
    for _a in (-1.0, 1.0):
        for _b in (-1.0, 1.0):
            start = [0.0, 0.0, 0.0]
            start[_k] = -1.0
            start[_others[0]] = _a
            start[_others[1]] = _b
            direction = [0.0, 0.0, 0.0]
            direction[_k] = 2.0
            _EDGE_START.append(start)
            _EDGE_DIR.append(direction)
EDGE_START = np.array(_EDGE_START)
EDGE_DIR = np.array(_EDGE_DIR)
VERTICES = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])


def _dot(a: Array, b: Array) -> Array:
    return jnp.sum(a * b, axis=-1)


def safe_norm(x: Array) -> Array:
    """``|x|`` over the last axis, with a zero (not NaN) gradient at ``x = 0``."""
    sq = _dot(x, x)
    positive = sq > 0
    # the safe value inside jnp.where: sqrt never sees 0, so its gradient stays finite
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def _safe_unit(x: Array, tiny: float) -> tuple[Array, Array]:
    """``x / |x|`` and whether ``|x|^2 > tiny`` (else the unit is a dummy ``x``-sized zero)."""
    sq = _dot(x, x)
    ok = sq > tiny
    norm = jnp.sqrt(jnp.where(ok, sq, 1.0))
    return jnp.where(ok[..., None], x / norm[..., None], 0.0), ok


def _tiny(dtype: Any) -> float:
    return float(np.finfo(dtype).eps) ** 2 * 16.0


def segment_parameters(p1: Array, d1: Array, p2: Array, d2: Array) -> tuple[Array, Array]:
    """``(s, t)`` in ``[0, 1]`` of the closest points ``p1 + s d1`` and ``p2 + t d2`` of two
    segments (Ericson 2005, ``ClosestPtSegmentSegment``; degenerate and parallel segments
    included), without gradient."""
    p1, d1, p2, d2 = (lax.stop_gradient(x) for x in (p1, d1, p2, d2))
    dtype = jnp.result_type(p1)
    tiny = _tiny(dtype)
    eps = float(np.finfo(dtype).eps)
    r = p1 - p2
    a = _dot(d1, d1)
    e = _dot(d2, d2)
    f = _dot(d2, r)
    c = _dot(d1, r)
    b = _dot(d1, d2)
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


def segment_distance(p1: Array, d1: Array, p2: Array, d2: Array) -> Array:
    """The distance between the segments ``p1 + s d1`` and ``p2 + t d2``, ``s, t in [0, 1]``."""
    s, t = segment_parameters(p1, d1, p2, d2)
    return safe_norm(p1 + s[..., None] * d1 - p2 - t[..., None] * d2)


def _segment(rotation: Array, translation: Array, half_length: Array) -> tuple[Array, Array]:
    """Start point and direction of a swept shape's segment (along its frame's ``z``)."""
    axis = rotation[..., :, 2]
    return translation - half_length[..., None] * axis, 2.0 * half_length[..., None] * axis


def _to_local(rotation: Array, translation: Array, points: Array) -> Array:
    """Points ``(..., 3)`` in the frame ``(rotation, translation)``: ``R^T (p - t)``."""
    return jnp.einsum("...ji,...j->...i", rotation, points - translation)


def _rotate_back(rotation: Array, vectors: Array) -> Array:
    """``R^T v`` for vectors ``(..., 3)``."""
    return jnp.einsum("...ji,...j->...i", rotation, vectors)


def point_box_distance(points: Array, half: Array) -> Array:
    """Unsigned distance of points ``(..., 3)`` (box frame) to the box (0 inside)."""
    return safe_norm(jnp.maximum(jnp.abs(points) - half, 0.0))


def swept_swept(ra: Array, ta: Array, pa: Array, rb: Array, tb: Array, pb: Array) -> Array:
    """Sphere/capsule vs sphere/capsule."""
    p1, d1 = _segment(ra, ta, pa[..., 1])
    p2, d2 = _segment(rb, tb, pb[..., 1])
    return segment_distance(p1, d1, p2, d2) - pa[..., 0] - pb[..., 0]


def _interval_overlap(lo_a: Array, hi_a: Array, lo_b: Array, hi_b: Array) -> Array:
    """How far two intervals overlap (negative: the gap between them)."""
    return jnp.minimum(hi_a - lo_b, hi_b - lo_a)


def swept_box(ra: Array, ta: Array, pa: Array, rb: Array, tb: Array, pb: Array) -> Array:
    """Sphere/capsule (a) vs box (b), in the box's frame."""
    dtype = jnp.result_type(ta)
    half = pb
    p_world, d_world = _segment(ra, ta, pa[..., 1])
    p = _to_local(rb, tb, p_world)
    d = _rotate_back(rb, d_world)
    q = p + d
    batch = jnp.broadcast_shapes(p.shape, half.shape)[:-1]
    # apart: end points and the twelve edges
    edge_p = jnp.asarray(EDGE_START, dtype) * half[..., None, :]
    edge_d = jnp.asarray(EDGE_DIR, dtype) * half[..., None, :]
    edges = segment_distance(p[..., None, :], d[..., None, :], edge_p, edge_d)
    apart = jnp.minimum(
        jnp.minimum(point_box_distance(p, half), point_box_distance(q, half)),
        jnp.min(edges, axis=-1),
    )
    # overlapping: separating axes (box normals, segment x box edges)
    eye = jnp.broadcast_to(jnp.eye(3, dtype=dtype), (*batch, 3, 3))
    rel_tiny = 1e-8 if dtype == jnp.float32 else 1e-14
    threshold = rel_tiny * _dot(d, d)[..., None] + _tiny(dtype)
    crosses, ok = _safe_unit(jnp.cross(d[..., None, :], eye), threshold)
    axes = jnp.concatenate([eye, crosses], axis=-2)  # (..., 6, 3)
    valid = jnp.concatenate([jnp.ones((*batch, 3), bool), ok], axis=-1)
    sp = _dot(axes, p[..., None, :])
    sq = _dot(axes, q[..., None, :])
    radius = jnp.sum(jnp.abs(axes) * half[..., None, :], axis=-1)
    overlap = _interval_overlap(jnp.minimum(sp, sq), jnp.maximum(sp, sq), -radius, radius)
    depth = jnp.min(jnp.where(valid, overlap, jnp.inf), axis=-1)
    return jnp.where(depth > 0.0, -depth, apart) - pa[..., 0]


def box_box(ra: Array, ta: Array, pa: Array, rb: Array, tb: Array, pb: Array) -> Array:
    """Box (a) vs box (b), in a's frame."""
    dtype = jnp.result_type(ta)
    rel = jnp.einsum("...ji,...jk->...ik", ra, rb)  # R_a^T R_b: b's axes in a's frame
    c = _to_local(ra, ta, tb)  # b's centre in a's frame
    batch = jnp.broadcast_shapes(rel.shape[:-2], c.shape[:-1], pa.shape[:-1], pb.shape[:-1])
    rel = jnp.broadcast_to(rel, (*batch, 3, 3))
    c = jnp.broadcast_to(c, (*batch, 3))
    ha = jnp.broadcast_to(pa, (*batch, 3))
    hb = jnp.broadcast_to(pb, (*batch, 3))
    # separating axes: a's normals, b's normals, the nine edge crosses (in a's frame)
    eye = jnp.broadcast_to(jnp.eye(3, dtype=dtype), (*batch, 3, 3))
    b_axes = jnp.swapaxes(rel, -1, -2)  # row j: b's axis j
    crosses = jnp.cross(eye[..., :, None, :], b_axes[..., None, :, :]).reshape(*batch, 9, 3)
    units, ok = _safe_unit(crosses, 1e-8 if dtype == jnp.float32 else 1e-14)
    axes = jnp.concatenate([eye, b_axes, units], axis=-2)  # (..., 15, 3)
    valid = jnp.concatenate([jnp.ones((*batch, 6), bool), ok], axis=-1)
    radius_a = jnp.sum(jnp.abs(axes) * ha[..., None, :], axis=-1)
    radius_b = jnp.sum(jnp.abs(jnp.einsum("...ni,...ij->...nj", axes, rel)) * hb[..., None, :], -1)
    overlap = radius_a + radius_b - jnp.abs(_dot(axes, c[..., None, :]))
    depth = jnp.min(jnp.where(valid, overlap, jnp.inf), axis=-1)
    # apart: vertices of each against the other, edges against edges
    verts = jnp.asarray(VERTICES, dtype)
    vb = jnp.einsum("...ij,...vj->...vi", rel, verts * hb[..., None, :]) + c[..., None, :]
    va_in_b = jnp.einsum("...ji,...vj->...vi", rel, verts * ha[..., None, :] - c[..., None, :])
    vertex = jnp.minimum(
        jnp.min(point_box_distance(vb, ha[..., None, :]), axis=-1),
        jnp.min(point_box_distance(va_in_b, hb[..., None, :]), axis=-1),
    )
    ea_p = jnp.asarray(EDGE_START, dtype) * ha[..., None, :]
    ea_d = jnp.asarray(EDGE_DIR, dtype) * ha[..., None, :]
    eb_p = jnp.einsum("...ij,...ej->...ei", rel, jnp.asarray(EDGE_START, dtype) * hb[..., None, :])
    eb_p = eb_p + c[..., None, :]
    eb_d = jnp.einsum("...ij,...ej->...ei", rel, jnp.asarray(EDGE_DIR, dtype) * hb[..., None, :])
    edges = segment_distance(
        ea_p[..., :, None, :], ea_d[..., :, None, :], eb_p[..., None, :, :], eb_d[..., None, :, :]
    )
    apart = jnp.minimum(vertex, jnp.min(edges, axis=(-1, -2)))
    return jnp.where(depth > 0.0, -depth, apart)


def swept_halfspace(ra: Array, ta: Array, pa: Array, rb: Array, tb: Array, pb: Array) -> Array:
    """Sphere/capsule (a) vs the half space ``z <= 0`` of b's frame."""
    normal = rb[..., :, 2]
    height = _dot(normal, ta - tb)
    reach = jnp.abs(_dot(normal, ra[..., :, 2])) * pa[..., 1]
    return height - reach - pa[..., 0]


def box_halfspace(ra: Array, ta: Array, pa: Array, rb: Array, tb: Array, pb: Array) -> Array:
    """Box (a) vs the half space ``z <= 0`` of b's frame."""
    normal = rb[..., :, 2]
    height = _dot(normal, ta - tb)
    reach = jnp.sum(jnp.abs(jnp.einsum("...i,...ij->...j", normal, ra)) * pa, axis=-1)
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
