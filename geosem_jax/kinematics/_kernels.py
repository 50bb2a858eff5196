"""Numerical kernels of the forward kinematics: half-angle cosines and sines, materialisation.

- ``cos(v/2)`` and ``sin(v/2)`` of all angular joints come from one shared range reduction and
  two short polynomials ([`cos_sin`][]), much faster than XLA:CPU's ``cos``/``sin`` beyond
  ``|x| > pi/4``, and are evaluated once for all joints in one kernel;
- XLA:CPU re-evaluates a shared elementwise value inside every fused consumer, so the running
  transform of a chain is materialised after every moving joint ([`computed_once_all`][]),
  as one stacked array up to [`STACKED_ANCHORS_MAX_BATCH`][] configurations (one kernel per
  joint) and component by component above it. Measurements: ``benchmarks/README.md``.
"""

import decimal
import math
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend
from geosem_jax._backend import computed_once as _computed_once
from geosem_jax._numerics import horner

__all__ = ["STACKED_ANCHORS_MAX_BATCH", "computed_once_all", "cos_sin", "materialize"]

# ---------------------------------------------------------------------------------------------
# cos and sin of the half joint angles
# ---------------------------------------------------------------------------------------------


def _split_half_pi(bits: int, dtype: Any, count: int = 2) -> tuple[float, ...]:
    """``pi/2 = c_1 + ... + c_count + rest`` (Cody-Waite): ``count`` parts of ``bits``
    significant bits each, then the rest rounded to ``dtype``.

    With ``|k| < 2**(mantissa - bits)`` the products ``k * c_i`` are exact, so
    ``x - k c_1 - ... - k rest`` is ``x mod pi/2`` to about the precision of ``dtype``.
    """
    decimal.getcontext().prec = 80
    rest = decimal.Decimal(_PI_DIGITS) / 2
    parts = []
    for _ in range(count):
        mantissa, exponent = math.frexp(float(rest))
        head = decimal.Decimal(round(mantissa * 2**bits)) * decimal.Decimal(2) ** (exponent - bits)
        parts.append(float(head))
        rest -= head
    parts.append(float(np.asarray(float(rest), dtype)))
    return tuple(parts)


_PI_DIGITS = (
    "3.14159265358979323846264338327950288419716939937510582097494459230781640628620899862803"
)


@dataclass(frozen=True)
class _Reduction:
    """The two passes of the range reduction of [`cos_sin`][] for one dtype.

    Pass 1 reduces a large ``x`` by ``k = round(x / (pi/2))``: ``k`` is split exactly into
    two halves of ``split_bits`` (Veltkamp), and ``pi/2`` into ``wide`` parts of as many
    bits, so every product ``k_half * part`` is exact and the remainder keeps the precision
    of ``dtype`` for ``|x| < bound`` (``|k| < 2**mantissa``: beyond it ``x`` has no digits
    left below a quarter turn). ``k`` may be off by one from rounding ``x / (pi/2)``, so
    pass 2 reduces the remainder once more by a plain three-part Cody-Waite (``narrow``).
    """

    veltkamp: float
    wide: tuple[float, ...]
    narrow: tuple[float, ...]
    bound: float


def _reduction(dtype: Any) -> _Reduction:
    mantissa = np.finfo(dtype).nmant + 1
    split = (mantissa + 1) // 2  # float32: 12, float64: 27 (k_lo has split - 1 bits)
    k_bits = mantissa
    parts = -(-(k_bits + mantissa + 4) // (mantissa - split))  # enough bits of pi/2
    return _Reduction(
        veltkamp=float(2**split + 1),
        wide=_split_half_pi(mantissa - split, dtype, parts),
        narrow=_split_half_pi(mantissa - 14, dtype),
        bound=float(2.0**k_bits * math.pi / 2),
    )


_REDUCTIONS = {
    np.dtype(np.float32): _reduction(np.float32),
    np.dtype(np.float64): _reduction(np.float64),
}
# Taylor coefficients of sin(r)/r and cos(r) in r**2 on |r| <= pi/4: truncation error
# (pi/4)**11/11! = 2e-9 (float32) and (pi/4)**17/17! = 5e-17 (float64).
_SIN_SERIES = {
    np.dtype(np.float32): [(-1) ** k / math.factorial(2 * k + 1) for k in range(5)],
    np.dtype(np.float64): [(-1) ** k / math.factorial(2 * k + 1) for k in range(8)],
}
_COS_SERIES = {
    np.dtype(np.float32): [(-1) ** k / math.factorial(2 * k) for k in range(6)],
    np.dtype(np.float64): [(-1) ** k / math.factorial(2 * k) for k in range(9)],
}


@jax.custom_jvp
def cos_sin(x: jax.Array) -> tuple[jax.Array, jax.Array]:
    """``(cos x, sin x)`` by one shared range reduction and two short polynomials.

    XLA:CPU's ``sin``/``cos`` leave their vectorised fast path for ``|x| > pi/4`` (measured
    ~15 ns for the pair per float32 element at ``|x| < 3.2``, against 0.8 ns here). Here:
    ``k = round(x / (pi/2))``, ``r = x - k pi/2`` (Cody-Waite, three parts), Taylor series of
    ``sin r`` and ``cos r`` on ``|r| <= pi/4``, and the quadrant ``k mod 4`` swaps and negates
    them, all branch-free. Error: about 1.5 ulp in float32 and 1 ulp in float64 for joint
    angles up to ``|x| < 1e4``. Other dtypes use ``jnp.cos``/``jnp.sin``.
    """
    dtype = np.dtype(x.dtype)
    if dtype not in _REDUCTIONS:
        return jnp.cos(x), jnp.sin(x)
    reduction = _REDUCTIONS[dtype]
    # Pass 1 (issue 28.5: a float32 continuous joint at q = 3e4 was off by 8e-4, NaN at
    # 1e10): r = x - k pi/2 with k split exactly in two halves and pi/2 in parts whose
    # products with either half are exact.
    k = jnp.round(x * (2.0 / math.pi))
    big = k * reduction.veltkamp
    k_hi = big - (big - k)
    k_lo = k - k_hi
    r = x
    for part in reduction.wide[:-1]:
        r = (r - k_hi * part) - k_lo * part
    r = r - k * reduction.wide[-1]
    # Pass 2: the rounding of x / (pi/2) may leave k off by one.
    k2 = jnp.round(r * (2.0 / math.pi))
    c1, c2, c3 = reduction.narrow
    r = ((r - k2 * c1) - k2 * c2) - k2 * c3
    # Beyond the bound the joint angle has no digits left below a turn: NaN, not a wrong pose.
    r = jnp.where(jnp.abs(x) < reduction.bound, r, jnp.nan)
    r2 = r * r
    sin_r = r * horner(r2, _SIN_SERIES[dtype])
    cos_r = horner(r2, _COS_SERIES[dtype])
    # (k + k2) mod 4, exact in floating point
    quadrant = (k - 4.0 * jnp.floor(0.25 * k)) + (k2 - 4.0 * jnp.floor(0.25 * k2))
    quadrant = quadrant - 4.0 * jnp.floor(0.25 * quadrant)
    odd = (quadrant == 1.0) | (quadrant == 3.0)
    sin = jnp.where(odd, cos_r, sin_r)
    cos = jnp.where(odd, sin_r, cos_r)
    sin = jnp.where(quadrant >= 2.0, -sin, sin)
    cos = jnp.where((quadrant == 1.0) | (quadrant == 2.0), -cos, cos)
    return cos, sin


@cos_sin.defjvp
def _cos_sin_jvp(primals: tuple[Any, ...], tangents: tuple[Any, ...]) -> tuple[Any, Any]:
    (x,), (dx,) = primals, tangents
    cos, sin = cos_sin(x)
    return (cos, sin), (-sin * dx, cos * dx)


STACKED_ANCHORS_MAX_BATCH = 8192
"""Up to this batch size a running transform is materialised as one stacked array (one kernel
per joint), above it component by component (one kernel per component): XLA:CPU launches a
kernel in a few µs, but its loop over a stacked output branches per element."""


def computed_once_all(components: tuple[Any, ...], stacked: bool = True) -> tuple[Any, ...]:
    """The components, their arrays evaluated once per element ([`computed_once`][]): by
    ONE kernel when ``stacked`` (stack, materialise, unstack), else one kernel each. Python
    floats stay constants."""
    arrays = [c for c in components if not isinstance(c, float)]
    if not arrays:
        return components
    if stacked:
        done = iter(_computed_once(jnp.stack(jnp.broadcast_arrays(*arrays))))
    else:
        done = iter([_computed_once(c) for c in arrays])
    return tuple(c if isinstance(c, float) else next(done) for c in components)


def materialize(
    ops: Backend, components: tuple[Any, ...], batch: tuple[int, ...], dtype: Any, like: Any
) -> tuple[Any, ...]:
    """Turn constant (Python float) components into arrays of the batch shape and dtype."""
    if ops.is_jax:
        return tuple(
            jnp.full(batch, c, dtype=dtype) if isinstance(c, float) else jnp.broadcast_to(c, batch)
            for c in components
        )
    cls = type(like)
    return tuple(cls(c) if isinstance(c, float) else c for c in components)
