"""Configuration spaces that are not Rⁿ: ``neutral``, ``integrate``, ``difference``, ...

A tree's configuration ``q`` has ``nq`` numbers and its velocity ``v`` has ``nv``: a 1-dof
joint contributes one of each, a ``spherical`` joint a unit quaternion ``(qw, qx, qy, qz)``
and an angular velocity, a ``floating`` joint ``(x, y, z, qw, qx, qy, qz)`` and a twist
``(v, ω)``, a ``planar`` joint ``(x, y, θ)`` and ``(vx, vy, ωz)`` (see ``_joints``). Each
joint's velocity is its child's twist w.r.t. its parent in the child's frame (pinocchio's
``"local"``), so each joint's configuration space is a Lie group with the *right* update:

- 1-dof joints: ``R``, ``q ⊕ v = q + v``;
- ``spherical``: ``SO(3)``, ``q ⊕ ω = q ⊗ exp(ω)``;
- ``floating``: ``SE(3)``, ``T ⊕ ξ = T @ exp(ξ)`` (rotation and translation together, as
  pinocchio's free-flyer; not MuJoCo's ``mj_integratePos``, which moves the position by a
  world-frame velocity);
- ``planar``: ``SE(2)``, ``T ⊕ ξ = T @ exp(ξ)``.

``difference(q0, q1)`` is the ``v`` with ``integrate(q0, v) == q1`` (the log of
``T0⁻¹ T1``; the shortest rotation, angle in ``[0, π]``; a 1-dof joint's plain ``q1 - q0``).
These are pinocchio's ``integrate``/``difference`` (with quaternions ``wxyz`` here, ``xyzw``
there, and the planar angle ``θ`` here, ``(cos θ, sin θ)`` there). Everything is written on
components (``_backend``), so JAX arrays (batched over leading axes) and CasADi expressions
take the same formulas.
"""

import math
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend, backend_for
from geosem_jax._numerics import horner
from geosem_jax._quaternion import quat_multiply, quat_normalize
from geosem_jax._se3 import se3_compose, se3_exp, se3_inverse, se3_log
from geosem_jax._so3 import so3_exp, so3_log

__all__ = [
    "check_q",
    "difference",
    "integrate",
    "neutral",
    "normalize",
    "random_configuration",
]

Components = tuple[Any, ...]


# ---------------------------------------------------------------------------------------------
# One joint: the Lie-group formulas of each type, on components
# ---------------------------------------------------------------------------------------------

# SE(2)'s V(θ) = [[A, -B], [B, A]] with A = sin θ / θ and B = (1 - cos θ) / θ, as series in θ²
# below _SE2_SERIES_BELOW (error < 1e-17 relative there).
_A_SERIES = [(-1) ** k / math.factorial(2 * k + 1) for k in range(6)]
_B_SERIES = [(-1) ** k / math.factorial(2 * k + 2) for k in range(6)]  # B / θ
_SE2_SERIES_BELOW = 1e-2


def _se2_v(ops: Backend, theta: Any) -> tuple[Any, Any]:
    """``(A, B)`` of ``V(θ)``, NaN-free (values and gradients) at ``θ = 0``."""
    theta_sq = theta * theta
    small = theta_sq < _SE2_SERIES_BELOW
    safe = ops.where(small, 1.0, theta)  # the exact branch never divides by 0
    series_sq = ops.where(small, theta_sq, 0.0)
    a = ops.where(small, horner(series_sq, _A_SERIES), ops.sin(safe) / safe)
    b = ops.where(small, theta * horner(series_sq, _B_SERIES), (1.0 - ops.cos(safe)) / safe)
    return a, b


def _integrate_joint(ops: Backend, kind: str, q: Components, v: Components) -> Components:
    if kind == "spherical":
        return quat_normalize(ops, quat_multiply(q, so3_exp(ops, v)))
    if kind == "floating":
        t = se3_compose((*q[3:], *q[:3]), se3_exp(ops, v[:3], v[3:]))
        return (*t[4:], *quat_normalize(ops, t[:4]))
    if kind == "planar":
        x, y, theta = q
        vx, vy, w = v
        a, b = _se2_v(ops, w)
        dx, dy = a * vx - b * vy, b * vx + a * vy  # V(ω) (vx, vy)
        c, s = ops.cos(theta), ops.sin(theta)
        return (x + c * dx - s * dy, y + s * dx + c * dy, theta + w)
    return tuple(a + b for a, b in zip(q, v, strict=True))


def _difference_joint(ops: Backend, kind: str, q0: Components, q1: Components) -> Components:
    if kind == "spherical":
        return so3_log(ops, quat_multiply(_conjugate(q0), q1))
    if kind == "floating":
        t0, t1 = (*q0[3:], *q0[:3]), (*q1[3:], *q1[:3])
        v, w = se3_log(ops, se3_compose(se3_inverse(t0), t1))
        return (*v, *w)
    if kind == "planar":
        c0, s0 = ops.cos(q0[2]), ops.sin(q0[2])
        turn = q1[2] - q0[2]
        theta = ops.atan2(ops.sin(turn), ops.cos(turn))  # in (-π, π]
        ex, ey = q1[0] - q0[0], q1[1] - q0[1]
        tx, ty = c0 * ex + s0 * ey, -s0 * ex + c0 * ey  # R(θ0)ᵀ (p1 - p0)
        a, b = _se2_v(ops, theta)
        inv = 1.0 / (a * a + b * b)  # V⁻¹ = [[A, B], [-B, A]] / (A² + B²)
        return ((a * tx + b * ty) * inv, (-b * tx + a * ty) * inv, theta)
    return tuple(b - a for a, b in zip(q0, q1, strict=True))


def _conjugate(q: Components) -> Components:
    return (q[0], -q[1], -q[2], -q[3])


def _normalize_joint(ops: Backend, kind: str, q: Components) -> Components:
    if kind == "spherical":
        return quat_normalize(ops, q)
    if kind == "floating":
        return (*q[:3], *quat_normalize(ops, q[3:]))
    return tuple(q)


# ---------------------------------------------------------------------------------------------
# A whole tree (a ``Model``): the joints' slices of q and v
# ---------------------------------------------------------------------------------------------


class _Layout:
    """Where each joint of a model sits in ``q`` and ``v``; the 1-dof joints as index arrays
    (one vectorised update for all of them), the others one by one."""

    def __init__(self, model: Any) -> None:
        self.nq, self.nv = model.nq, model.nv
        scalar_q, scalar_v, others = [], [], []
        for kind, qo, vo in zip(model.joint_kinds, model.q_offsets, model.v_offsets, strict=True):
            if kind.scalar:
                scalar_q.append(qo)
                scalar_v.append(vo)
            else:
                others.append((kind.name, qo, kind.nq, vo, kind.nv))
        self.scalar_q = np.array(scalar_q, np.int64)
        self.scalar_v = np.array(scalar_v, np.int64)
        self.others = others
        # the pieces [scalar joints, other joint 1, ...] concatenated, then put in q order
        order = [*scalar_q, *(qo + k for _, qo, nq, _, _ in others for k in range(nq))]
        self.q_from_pieces = np.argsort(np.array(order, np.int64))
        order_v = [*scalar_v, *(vo + k for _, _, _, vo, nv in others for k in range(nv))]
        self.v_from_pieces = np.argsort(np.array(order_v, np.int64))


def _layout(model: Any) -> _Layout:
    layout = getattr(model, "_configuration_layout", None)
    if layout is None:
        layout = _Layout(model)
        model._configuration_layout = layout
    return layout


def check_q(model: Any, q: Any, name: str = "q", size: str = "nq") -> Any:
    """``q`` as a float JAX array of shape ``(*batch, nq)`` (or a CasADi vector as is);
    ``ValueError`` naming the argument otherwise. ``size="nv"`` for velocities."""
    n = model.nq if size == "nq" else model.nv
    names = model.q_names if size == "nq" else model.v_names
    ops = backend_for(q)
    if not ops.is_jax:
        shape = tuple(q.shape)
        if shape not in ((n, 1), (1, n)) and not (n == 0 and 0 in shape):
            raise ValueError(f"{name} must be a CasADi {n}x1 vector ({list(names)}), got {shape}")
        return q
    q = jnp.asarray(q)
    if not jnp.issubdtype(q.dtype, jnp.floating):
        q = q.astype(jnp.result_type(float))
    if q.ndim < 1 or q.shape[-1] != n:
        raise ValueError(
            f"{name} must have shape (*batch, {n}) ({size} = {n}: {list(names)}), got shape "
            f"{q.shape}"
        )
    return q


def _pieces_to_vector(ops: Backend, pieces: list[Any], perm: np.ndarray, like: Any) -> Any:
    if not ops.is_jax:
        flat = [c for piece in pieces for c in piece]
        return ops.vector([flat[i] for i in perm])
    arrays = [p if not isinstance(p, tuple) else ops.vector(p) for p in pieces]
    arrays = [a for a in arrays if a.shape[-1]]
    if not arrays:
        return jnp.zeros(like.shape[:-1] + (0,), like.dtype)
    arrays = jnp.broadcast_arrays(*arrays) if len(arrays) == 1 else _broadcast_last(arrays)
    return jnp.concatenate(arrays, axis=-1)[..., perm]


def _broadcast_last(arrays: Sequence[Any]) -> list[Any]:
    batch = jnp.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    return [jnp.broadcast_to(a, (*batch, a.shape[-1])) for a in arrays]


def _split(ops: Backend, x: Any, n: int) -> Any:
    return tuple(x[..., i] for i in range(n)) if ops.is_jax else tuple(x[i] for i in range(n))


def integrate(model: Any, q: Any, v: Any) -> Any:
    """``q ⊕ v``, ``(*batch, nq)``: every joint moved by its velocity for unit time."""
    q, v = check_q(model, q, "q"), check_q(model, v, "v", "nv")
    ops = backend_for(q, v)
    layout = _layout(model)
    qc, vc = _split(ops, q, layout.nq), _split(ops, v, layout.nv)
    pieces: list[Any] = []
    if ops.is_jax:
        pieces.append(q[..., layout.scalar_q] + v[..., layout.scalar_v])
    else:
        pieces.append(
            tuple(qc[i] + vc[j] for i, j in zip(layout.scalar_q, layout.scalar_v, strict=True))
        )
    for kind, qo, nq, vo, nv in layout.others:
        pieces.append(_integrate_joint(ops, kind, qc[qo : qo + nq], vc[vo : vo + nv]))
    return _pieces_to_vector(ops, pieces, layout.q_from_pieces, q)


def difference(model: Any, q0: Any, q1: Any) -> Any:
    """``v``, ``(*batch, nv)``, with ``integrate(q0, v) == q1`` (see the module)."""
    q0, q1 = check_q(model, q0, "q0"), check_q(model, q1, "q1")
    ops = backend_for(q0, q1)
    layout = _layout(model)
    c0, c1 = _split(ops, q0, layout.nq), _split(ops, q1, layout.nq)
    pieces: list[Any] = []
    if ops.is_jax:
        pieces.append(q1[..., layout.scalar_q] - q0[..., layout.scalar_q])
    else:
        pieces.append(tuple(c1[i] - c0[i] for i in layout.scalar_q))
    for kind, qo, nq, _, _ in layout.others:
        pieces.append(_difference_joint(ops, kind, c0[qo : qo + nq], c1[qo : qo + nq]))
    return _pieces_to_vector(ops, pieces, layout.v_from_pieces, q0)


def normalize(model: Any, q: Any) -> Any:
    """``q`` with every quaternion scaled to unit norm (other numbers unchanged)."""
    q = check_q(model, q)
    ops = backend_for(q)
    layout = _layout(model)
    if not any(kind in ("spherical", "floating") for kind, *_ in layout.others):
        return q
    qc = _split(ops, q, layout.nq)
    scalar = q[..., layout.scalar_q] if ops.is_jax else tuple(qc[i] for i in layout.scalar_q)
    pieces: list[Any] = [scalar]
    for kind, qo, nq, _, _ in layout.others:
        pieces.append(_normalize_joint(ops, kind, qc[qo : qo + nq]))
    return _pieces_to_vector(ops, pieces, layout.q_from_pieces, q)


def neutral(model: Any) -> np.ndarray:
    """The neutral configuration, float64 ``(nq,)`` (a copy)."""
    return np.array(model.neutral_q, dtype=np.float64)


UNBOUNDED_ANGLE = math.pi
"""Unbounded angles (continuous joints, planar θ) are drawn from ``[-π, π]``."""
UNBOUNDED_POSITION = 1.0
"""Unbounded positions (floating and planar translations) are drawn from ``[-1, 1]``."""


def random_configuration(model: Any, key: Any, shape: Sequence[int] = (), dtype: Any = None) -> Any:
    """Configurations uniform in the limits, ``(*shape, nq)``: bounded numbers uniform in
    ``[lower, upper]``, unbounded angles in ``[-π, π]`` and positions in ``[-1, 1]``,
    quaternions uniform on the unit sphere (Haar-uniform rotations)."""
    if isinstance(shape, int):
        shape = (shape,)
    shape = tuple(int(s) for s in shape)
    dtype = jnp.result_type(float) if dtype is None else dtype
    lower, upper = np.asarray(model.lower), np.asarray(model.upper)
    span = np.where(model.q_angular, UNBOUNDED_ANGLE, UNBOUNDED_POSITION)
    low = np.where(np.isfinite(lower), lower, -span)
    high = np.where(np.isfinite(upper), upper, span)
    k_uniform, k_normal = jax.random.split(key)
    q = jax.random.uniform(k_uniform, (*shape, model.nq), dtype, 0.0, 1.0)
    q = jnp.asarray(low, dtype) + jnp.asarray(high - low, dtype) * q
    layout = _layout(model)
    quaternions = [
        qo + (3 if kind == "floating" else 0)
        for kind, qo, *_ in layout.others
        if kind in ("spherical", "floating")
    ]
    if quaternions:
        g = jax.random.normal(k_normal, (*shape, len(quaternions), 4), dtype)
        g = g / jnp.linalg.norm(g, axis=-1, keepdims=True)
        index = np.array([[start + k for k in range(4)] for start in quaternions])
        q = q.at[..., index].set(g)
    return q
