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


def _split_half_pi(bits: int, dtype: Any) -> tuple[float, float, float]:
    """``pi/2 = c1 + c2 + c3`` (Cody-Waite): ``c1``, ``c2`` of ``bits`` significant bits.

    With ``|k| < 2**(mantissa - bits)`` the products ``k * c1`` and ``k * c2`` are exact, so
    ``x - k c1 - k c2 - k c3`` is ``x mod pi/2`` to about the precision of ``dtype``.
    """
    decimal.getcontext().prec = 60
    rest = decimal.Decimal(_PI_DIGITS) / 2
    parts = []
    for _ in range(2):
        mantissa, exponent = math.frexp(float(rest))
        head = decimal.Decimal(round(mantissa * 2**bits)) * decimal.Decimal(2) ** (exponent - bits)
        parts.append(float(head))
        rest -= head
    parts.append(float(np.asarray(float(rest), dtype)))
    return parts[0], parts[1], parts[2]


_PI_DIGITS = "3.14159265358979323846264338327950288419716939937510582097494459230781640629"
_HALF_PI_PARTS = {
    np.dtype(np.float32): _split_half_pi(12, np.float32),
    np.dtype(np.float64): _split_half_pi(33, np.float64),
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
    if dtype not in _HALF_PI_PARTS:
        return jnp.cos(x), jnp.sin(x)
    c1, c2, c3 = _HALF_PI_PARTS[dtype]
    k = jnp.round(x * (2.0 / math.pi))
    r = ((x - k * c1) - k * c2) - k * c3
    r2 = r * r
    sin_r = r * horner(r2, _SIN_SERIES[dtype])
    cos_r = horner(r2, _COS_SERIES[dtype])
    quadrant = k - 4.0 * jnp.floor(0.25 * k)  # k mod 4, exact in floating point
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
