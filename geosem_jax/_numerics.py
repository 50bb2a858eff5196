"""Small-angle series and constant-aware arithmetic for the kernels.

Coefficient functions of the exponential map (``(1 - cos t)/t**2``, ``(t - sin t)/t**3``, …)
lose all their digits to cancellation near ``t = 0``. Each is evaluated by its exact formula
away from zero and by its Taylor series in ``t**2`` below a dtype-keyed threshold; the
exact branch is fed a *safe* ``t**2`` inside the series region so that neither branch ever
produces a NaN value or a NaN gradient (the ``jnp.where`` double-where trick).
"""

from collections.abc import Callable, Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend

# Below this t**2 a coefficient is taken from its series. The series keep 7 terms, so the
# truncation error at the threshold is < 1e-10 relative; above it, the exact formulas lose
# < 1e-6 (float32) / 1e-13 (float64) relative to cancellation.
SERIES_THRESHOLD_SQ = {np.dtype("float32"): 2.0, np.dtype("float64"): 0.05}
_CASADI_THRESHOLD_SQ = 0.05

# A rotation matrix is accepted when max |R^T R - I| is below this (and det R > 0).
ROTATION_TOLERANCE = {np.dtype("float32"): 1e-4, np.dtype("float64"): 1e-6}


def threshold_sq(ops: Backend, theta_sq: Any) -> float:
    """The series threshold on ``t**2`` for the dtype of ``theta_sq``."""
    if not ops.is_jax:
        return _CASADI_THRESHOLD_SQ
    return SERIES_THRESHOLD_SQ.get(jnp.result_type(theta_sq), 0.05)


def safe_norm(ops: Backend, v: Sequence[Any], v_sq: Any, small: Any) -> Any:
    """``|v|`` from ``v_sq = v · v``; ``1`` where ``small`` (a safe value whose gradient is
    finite, for the exact branch of a series); exact where ``v_sq`` overflows to infinity
    (there ``v`` is divided by its largest entry first)."""
    safe_sq = ops.where(small, 1.0, v_sq)
    if not ops.is_jax:
        return ops.sqrt(safe_sq)
    finfo = jnp.finfo(jnp.result_type(v_sq))
    huge = v_sq > finfo.max
    # Rescale by a power of two (exact) where v_sq overflows. The factors are selected per
    # element, not constants: XLA would fold (c x)(c x) into (x x)(c c), which overflows again.
    # |v| does not depend on them, so no gradient flows through them.
    exponent = finfo.maxexp // 2 + 4
    down = jax.lax.stop_gradient(ops.where(huge, 2.0**-exponent, 1.0))
    up = jax.lax.stop_gradient(ops.where(huge, 2.0**exponent, 1.0))
    x, y, z = (c * down for c in v)
    return ops.sqrt(ops.where(huge, x * x + y * y + z * z, safe_sq)) * up


def horner(x: Any, coefficients: Sequence[float]) -> Any:
    """``sum(c_k * x**k)`` by Horner's rule."""
    result = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        result = result * x + c
    return result


def series_or_exact(
    ops: Backend,
    theta_sq: Any,
    exact: Callable[[Any], Any],
    series: Sequence[float],
) -> Any:
    """``exact(theta_sq)`` away from zero, the series in ``theta_sq`` near it, NaN-free."""
    small = theta_sq < threshold_sq(ops, theta_sq)
    # Safe value: the exact branch never sees a t**2 near zero, so its gradient stays finite.
    safe_sq = ops.where(small, 1.0, theta_sq)
    return ops.where(small, horner(theta_sq, series), exact(safe_sq))


def _factorial(n: int) -> float:
    return float(np.prod(np.arange(1, n + 1, dtype=np.float64)))


def alternating_series(first_denominator: int, sign: int = 1, terms: int = 7) -> list[float]:
    """Coefficients ``sign * (-1)**k / (2k + first_denominator)!`` for ``k = 0..terms-1``."""
    return [sign * (-1) ** k / _factorial(2 * k + first_denominator) for k in range(terms)]


def sum_of_products(*terms: tuple[Any, ...]) -> Any:
    """``sum(prod(factors) for factors in terms)``, folding the Python-float factors.

    A term whose constant factors multiply to zero is dropped; a coefficient ``±1`` costs no
    multiplication; constant terms are summed in Python. The result is a Python float when
    every term is constant.
    """
    constant = 0.0
    positive: list[tuple[float, Any]] = []
    negative: list[tuple[float, Any]] = []
    for factors in terms:
        coefficient = 1.0
        product = None
        for factor in factors:
            if isinstance(factor, float):
                coefficient *= factor
            else:
                product = factor if product is None else product * factor
        if coefficient == 0.0:
            continue
        if product is None:
            constant += coefficient
        elif coefficient > 0.0:
            positive.append((coefficient, product))
        else:
            negative.append((-coefficient, product))
    result: Any = None
    for coefficient, product in positive:
        term = product if coefficient == 1.0 else coefficient * product
        result = term if result is None else result + term
    if result is None and negative and constant != 0.0:
        result, constant = constant, 0.0
    for coefficient, product in negative:
        term = product if coefficient == 1.0 else coefficient * product
        result = -term if result is None else result - term
    if result is None:
        return constant
    return result if constant == 0.0 else result + constant
