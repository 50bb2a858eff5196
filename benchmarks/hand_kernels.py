"""Hand-written baselines of the Lie-group kernels, and the memory-bound copy kernels.

The same branch-free formulas on components as the library (Hamilton products,
``v + w t + u × t`` with ``t = 2 u × v`` for rotations, one ``sin``/``cos`` of the half angle
resp. one ``atan2`` with short Taylor series near zero for exp/log), written the way one would
by hand, and adapters that run one component kernel on each memory layout compared in
``benchmarks/lie.py`` (``README.md`` there describes the layouts).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp

Comps = tuple[Any, ...]

VECTOR_KINDS = ("points", "tangent")
"""Input kinds that geosem takes as interleaved ``(N, k)`` arrays (groups: components)."""


# ------------------------------------------------------------------------------------------
# Hand-written kernels on components (one formula, three layouts)
# ------------------------------------------------------------------------------------------


def cross(a: Comps, b: Comps) -> Comps:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def k_quat_mul(a: Comps, b: Comps) -> Comps:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def k_quat_rotate(q: Comps, v: Comps) -> Comps:
    """``R(q) v = v + w t + u × t``, ``t = 2 u × v`` (15 mul, 15 add)."""
    w, u = q[0], q[1:4]
    c = cross(u, v)
    t = (c[0] + c[0], c[1] + c[1], c[2] + c[2])
    d = cross(u, t)
    return (v[0] + w * t[0] + d[0], v[1] + w * t[1] + d[1], v[2] + w * t[2] + d[2])


def k_so3_compose(a: Comps, b: Comps) -> Comps:
    return k_quat_mul(a, b)


def k_se3_compose(a: Comps, b: Comps) -> Comps:
    r = k_quat_rotate(a[:4], b[4:])
    return k_quat_mul(a[:4], b[:4]) + (r[0] + a[4], r[1] + a[5], r[2] + a[6])


def k_se3_inverse(a: Comps) -> Comps:
    q = (a[0], -a[1], -a[2], -a[3])
    r = k_quat_rotate(q, a[4:])
    return q + (-r[0], -r[1], -r[2])


def k_se3_apply(a: Comps, p: Comps) -> Comps:
    r = k_quat_rotate(a[:4], p)
    return (r[0] + a[4], r[1] + a[5], r[2] + a[6])


_EXP_SMALL = 0.3
"""``theta**2`` below which exp uses its series (float32-accurate both sides)."""
_LOG_SMALL = 0.1
"""``theta**2`` below which log's ``V^-1`` coefficient uses its series."""


def k_se3_exp(xi: Comps) -> Comps:
    """``exp((v, omega))``: one ``sin`` and one ``cos`` of the half angle.

    ``q = (cos h, sin h / t * omega)``, ``h = t / 2``; ``V v = v + a ω×v + b ω×(ω×v)`` with
    ``a = (1 - cos t)/t² = 2 (sin h / t)²`` and ``b = (t - sin t)/t³``, ``sin t = 2 sin h cos h``.
    """
    v, w = xi[:3], xi[3:]
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    small = t2 < _EXP_SMALL
    t2_safe = jnp.where(small, 1.0, t2)
    t = jnp.sqrt(t2_safe)
    sh, ch = jnp.sin(0.5 * t), jnp.cos(0.5 * t)
    s = jnp.where(small, 0.5 + t2 * (-1 / 48 + t2 * (1 / 3840 - t2 / 645120)), sh / t)
    qw = jnp.where(small, 1.0 + t2 * (-1 / 8 + t2 * (1 / 384 - t2 / 46080)), ch)
    a = 2.0 * s * s
    b = jnp.where(
        small,
        1 / 6 + t2 * (-1 / 120 + t2 * (1 / 5040 - t2 / 362880)),
        (t - 2.0 * sh * ch) / (t2_safe * t),
    )
    wv = cross(w, v)
    wwv = cross(w, wv)
    return (qw, s * w[0], s * w[1], s * w[2]) + tuple(
        v[i] + a * wv[i] + b * wwv[i] for i in range(3)
    )


def k_se3_log(a: Comps) -> Comps:
    """``(v, omega)``: ``omega = 2 atan2(n, w)/n * xyz`` (``w >= 0``), ``v = V^-1 t``.

    ``V^-1 t = t - ω×t/2 + c ω×(ω×t)`` with ``c = (1 - h cot h)/t²``, ``h = atan2(n, w)`` and
    ``cot h = w / n`` -- no further trigonometry.
    """
    sign = jnp.where(a[0] < 0, -1.0, 1.0)
    w, x, y, z = sign * a[0], sign * a[1], sign * a[2], sign * a[3]
    n2 = x * x + y * y + z * z
    tiny = n2 < 1e-8
    n = jnp.sqrt(jnp.where(tiny, 1.0, n2))
    h = jnp.arctan2(n, w)
    k = jnp.where(tiny, 2.0 / w * (1.0 - n2 / (3.0 * w * w)), 2.0 * h / n)
    om = (k * x, k * y, k * z)
    t2 = 4.0 * h * h
    small = t2 < _LOG_SMALL
    c = jnp.where(
        small,
        1 / 12 + t2 * (1 / 720 + t2 / 30240),
        (1.0 - h * w / n) / jnp.where(small, 1.0, t2),
    )
    tr = a[4:]
    wt = cross(om, tr)
    wwt = cross(om, wt)
    return tuple(tr[i] - 0.5 * wt[i] + c * wwt[i] for i in range(3)) + om


# Layout adapters --------------------------------------------------------------------------


def unpack(x: jax.Array) -> Comps:
    return tuple(x[..., i] for i in range(x.shape[-1]))


def pack(c: Comps) -> jax.Array:
    return jnp.stack(c, axis=-1)


def unpack_t(x: jax.Array) -> Comps:
    return tuple(jnp.moveaxis(x, -1, 0))


def pack_t(c: Comps) -> jax.Array:
    return jnp.moveaxis(jnp.stack(c, axis=0), 0, -1)


def pack_rows(c: Comps) -> jax.Array:
    return jnp.stack(c, axis=0)


def aos(kernel: Callable[..., Comps], unpack: Callable, pack: Callable) -> Callable:
    def fn(*arrays: jax.Array) -> jax.Array:
        return pack(kernel(*(unpack(x) for x in arrays)))

    return fn


def mixed(kernel: Callable[..., Comps], kinds: tuple[str, ...], vector_out: bool) -> Callable:
    def fn(*args: Any) -> Any:
        comps = [unpack_t(a) if k in VECTOR_KINDS else a for k, a in zip(kinds, args, strict=True)]
        out = kernel(*comps)
        return pack_t(out) if vector_out else out

    return fn


SE3_KINDS = ("se3", "se3_log")


def split(kernel: Callable[..., Comps], kinds: tuple[str, ...], group_out: bool) -> Callable:
    """Transforms as ``(quaternions (N, 4), translations (N, 3))`` pairs, in and out."""

    def fn(*args: Any) -> Any:
        comps = [
            unpack_t(a[0]) + unpack_t(a[1]) if k in SE3_KINDS else unpack_t(a)
            for k, a in zip(kinds, args, strict=True)
        ]
        out = kernel(*comps)
        return (pack_t(out[:4]), pack_t(out[4:])) if group_out else pack_t(out)

    return fn


def pad8(kernel: Callable[..., Comps], kinds: tuple[str, ...], group_out: bool) -> Callable:
    """Transforms as ``(N, 8)`` rows (``wxyz_xyz`` and a zero), in and out."""

    def fn(*args: Any) -> Any:
        comps = [
            unpack_t(a)[:7] if k in SE3_KINDS else unpack_t(a)
            for k, a in zip(kinds, args, strict=True)
        ]
        out = kernel(*comps)
        return pack_t(out + (jnp.zeros_like(out[0]),)) if group_out else pack_t(out)

    return fn


def soa(kernel: Callable[..., Comps]) -> Callable:
    return lambda *tuples: kernel(*tuples)


def copy_soa(n_out: int) -> Callable:
    """``n_in`` arrays ``(N,)`` -> ``n_out`` arrays: ``out_j = sum(in[j::n_out])``."""

    def fn(*inputs: jax.Array) -> Comps:
        outs = []
        for j in range(n_out):
            terms = inputs[j::n_out] or (inputs[j % len(inputs)],)
            acc = terms[0] + 1.0 if len(terms) == 1 else terms[0]
            for term in terms[1:]:
                acc = acc + term
            outs.append(acc)
        return tuple(outs)

    return fn


def copy_flat(n: int, n_out: int) -> Callable:
    """One array of ``n_in * n`` floats -> one of ``n_out * n``: the sum of its chunks."""
    m = n_out * n

    def fn(x: jax.Array) -> jax.Array:
        acc = None
        for start in range(0, x.shape[0], m):
            chunk = x[start : start + m]
            if chunk.shape[0] < m:
                chunk = jnp.pad(chunk, (0, m - chunk.shape[0]))
            acc = chunk + 1.0 if acc is None else acc + chunk
        return acc

    return fn
