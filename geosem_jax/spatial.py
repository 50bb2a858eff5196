"""Spatial (6-D) velocities, accelerations and forces: the classical acceleration of a point,
and the bare-coordinate spatial algebra.

- [`classical`][] ``(acceleration, twist)``: the classical acceleration ``a + ω × v`` of the
  point of a [`SpatialAcceleration`][geosem_jax.SpatialAcceleration] (pinocchio's
  ``getFrameClassicalAcceleration``), checked against the twist of the same labels.
- On bare coordinates (``(*batch, 6)`` arrays or CasADi ``6x1`` vectors; twists ``(v, ω)``,
  wrenches ``(f, τ)``): [`ad`][] (motion cross product), [`ad_star`][] (force cross
  product, ``-ad_aᵀ``), [`act_twist`][] / [`act_twist_inverse`][] (``Ad_T``, ``Ad_T⁻¹``),
  [`act_wrench`][] / [`act_wrench_inverse`][] (``Ad_T⁻ᵀ``, ``Ad_Tᵀ``), [`ad_matrix`][],
  [`adjoint_matrix`][].
"""

from typing import Any

from geosem_jax import _rules
from geosem_jax._backend import backend_for
from geosem_jax._relations import LinearAcceleration, SpatialAcceleration, Twist
from geosem_jax._semantics import Semantics
from geosem_jax._spatial import (
    act_twist,
    act_twist_inverse,
    act_wrench,
    act_wrench_inverse,
    ad,
    ad_matrix,
    ad_star,
    adjoint_matrix,
    classical_components,
)

__all__ = [
    "act_twist",
    "act_twist_inverse",
    "act_wrench",
    "act_wrench_inverse",
    "ad",
    "ad_matrix",
    "ad_star",
    "adjoint_matrix",
    "classical",
]


def classical(acceleration: Any, twist: Any) -> Any:
    """The classical acceleration ``a + ω × v`` of the point of a spatial acceleration.

    ``acceleration`` is ``SpatialAcceleration(e|C,D,[r])`` with coordinates ``(a, α)`` and
    ``twist`` the ``Twist(e|C,D,[r])`` ``(v, ω)`` of the same point, bodies and coordinate
    frame (otherwise [`SemanticError`][geosem_jax.SemanticError] naming the labels that differ).
    Returns ``LinearAcceleration(e|C,D,[r])``: ``d²p_e/dt²`` as seen from ``D``, in ``[r]``.
    On semantics objects (either level), only the rule runs and the result's semantics is
    returned.
    """
    if isinstance(acceleration, Semantics) and isinstance(twist, Semantics):
        return _rules.classical_semantics(acceleration, twist)
    if not isinstance(acceleration, SpatialAcceleration) or not isinstance(twist, Twist):
        raise TypeError(
            "classical(acceleration, twist) needs a gs.SpatialAcceleration and a gs.Twist (or "
            f"their semantics), got {type(acceleration).__name__} and {type(twist).__name__}"
        )
    semantics = _rules.classical_semantics(acceleration.semantics, twist.semantics)
    ops = backend_for(acceleration.coordinates, twist.coordinates)
    a = ops.unstack(acceleration.coordinates, 6)
    xi = ops.unstack(twist.coordinates, 6)
    return LinearAcceleration._make(semantics, ops.vector(classical_components(a, xi)))
