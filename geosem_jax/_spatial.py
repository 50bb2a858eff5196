"""Spatial algebra on bare coordinates: motion and force cross products, twists and wrenches
moved by a rigid transform. One formula for JAX and CasADi.

Conventions (the library's): a twist (motion vector) is ``ξ = (v, ω)``, linear part first; a
wrench (force vector) is ``w = (f, τ)``. A transform ``T = T_b_a = (R, t)`` (an [`SE3`][],
or its components ``(qw, qx, qy, qz, tx, ty, tz)``) holds frame ``a`` in frame ``b``.

- [`ad`][] ``(a, b)``: the motion cross product ``a ×ₘ b = ad_a b = (ω×v' + v×ω', ω×ω')``
  (the Lie bracket of se(3); Featherstone's ``×``, pinocchio's ``Motion.cross(Motion)``).
- [`ad_star`][] ``(a, w)``: the force cross product ``a ×* w = -ad_aᵀ w = (ω×f, ω×τ + v×f)``
  (Featherstone's ``×*``, pinocchio's ``Motion.cross(Force)``).
- [`act_twist`][] ``(T, ξ)``: ``Ad_T ξ = (R v + t × R ω, R ω)``, the twist given in ``a``'s
  coordinates (and at ``a``'s origin) in ``b``'s (at ``b``'s origin); pinocchio's ``T.act``.
- [`act_twist_inverse`][] ``(T, ξ)``: ``Ad_T⁻¹ ξ = (Rᵀ (v - t × ω), Rᵀ ω)``; ``T.actInv``.
- [`act_wrench`][] ``(T, w)``: the dual, ``Ad_T⁻ᵀ w = (R f, R τ + t × R f)``, so that the
  power ``w · ξ`` is invariant: ``act_wrench(T, w) · act_twist(T, ξ) == w · ξ``.
- [`act_wrench_inverse`][] ``(T, w)``: ``Ad_Tᵀ w = (Rᵀ f, Rᵀ (τ - t × f))``.
- [`ad_matrix`][], [`adjoint_matrix`][]: the ``6x6`` matrices of ``ad_a`` and ``Ad_T``.

Each function takes arrays (``(*batch, 6)`` JAX arrays, broadcast against each other and the
transform's batch; CasADi ``6x1`` vectors) and returns the same; or *component tuples* (six
components for a twist or wrench, seven for a transform: arrays, CasADi expressions or Python
floats, whose exact zeros cost nothing), returning a component tuple. The kinematics passes
call them on components.
"""

from typing import Any

from geosem_jax._backend import backend_for
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_conjugate, quat_rotate, quat_to_matrix_rows
from geosem_jax._se3 import SE3
from geosem_jax._vector import cross, hat_rows, mat_mul

__all__ = [
    "act_twist",
    "act_twist_inverse",
    "act_wrench",
    "act_wrench_inverse",
    "ad",
    "ad_matrix",
    "ad_star",
    "adjoint_matrix",
    "classical_components",
    "components_act_twist",
    "components_act_twist_inverse",
    "components_act_wrench",
    "components_act_wrench_inverse",
    "components_ad",
    "components_ad_star",
]

Six = tuple[Any, Any, Any, Any, Any, Any]


def _add(a: Any, b: Any) -> Any:
    return tuple(_sp((x,), (y,)) for x, y in zip(a, b, strict=True))


def _sub(a: Any, b: Any) -> Any:
    return tuple(_sp((x,), (-1.0, y)) for x, y in zip(a, b, strict=True))


# --------------------------------------------------------------------------- on components


def components_ad(a: Six, b: Six) -> Six:
    """``ad_a b = (ω × v' + v × ω', ω × ω')`` for ``a = (v, ω)``, ``b = (v', ω')``."""
    v, w = a[:3], a[3:]
    v2, w2 = b[:3], b[3:]
    return _add(cross(w, v2), cross(v, w2)) + cross(w, w2)


def components_ad_star(a: Six, f: Six) -> Six:
    """``-ad_aᵀ f = (ω × f, ω × τ + v × f)`` for ``a = (v, ω)``, ``f = (f, τ)``."""
    v, w = a[:3], a[3:]
    force, torque = f[:3], f[3:]
    return cross(w, force) + _add(cross(w, torque), cross(v, force))


def components_act_twist(t: tuple[Any, ...], xi: Six) -> Six:
    """``Ad_T ξ = (R v + t × R ω, R ω)``."""
    q, p = t[:4], t[4:]
    w = quat_rotate(q, xi[3:])
    return _add(quat_rotate(q, xi[:3]), cross(p, w)) + w


def components_act_twist_inverse(t: tuple[Any, ...], xi: Six) -> Six:
    """``Ad_T⁻¹ ξ = (Rᵀ (v - t × ω), Rᵀ ω)``."""
    q, p = quat_conjugate(t[:4]), t[4:]
    v, w = xi[:3], xi[3:]
    return quat_rotate(q, _sub(v, cross(p, w))) + quat_rotate(q, w)


def components_act_wrench(t: tuple[Any, ...], f: Six) -> Six:
    """``Ad_T⁻ᵀ w = (R f, R τ + t × R f)``."""
    q, p = t[:4], t[4:]
    force = quat_rotate(q, f[:3])
    return force + _add(quat_rotate(q, f[3:]), cross(p, force))


def components_act_wrench_inverse(t: tuple[Any, ...], f: Six) -> Six:
    """``Ad_Tᵀ w = (Rᵀ f, Rᵀ (τ - t × f))``."""
    q, p = quat_conjugate(t[:4]), t[4:]
    force, torque = f[:3], f[3:]
    return quat_rotate(q, force) + quat_rotate(q, _sub(torque, cross(p, force)))


def classical_components(acceleration: Six, twist: Six) -> tuple[Any, Any, Any]:
    """The classical acceleration of the point, ``a + ω × v``, from the spatial acceleration
    ``(a, α)`` and the twist ``(v, ω)`` at that point, in one frame."""
    return _add(acceleration[:3], cross(twist[3:], twist[:3]))


# --------------------------------------------------------------------------- on arrays


def _transform_components(transform: Any) -> tuple[Any, ...]:
    if isinstance(transform, SE3):
        return transform._c
    if isinstance(transform, tuple) and len(transform) == 7:
        return transform
    raise TypeError(
        f"the transform must be an SE3 or its 7 components (qw, qx, qy, qz, tx, ty, tz), got "
        f"{type(transform).__name__}"
    )


def _binary(kernel: Any, name: str, first: Any, second: Any, first_is_transform: bool) -> Any:
    if isinstance(second, tuple):
        a = _transform_components(first) if first_is_transform else first
        if not first_is_transform and len(a) != 6:
            raise ValueError(f"{name}: expected 6 components, got {len(a)}")
        if len(second) != 6:
            raise ValueError(f"{name}: expected 6 components, got {len(second)}")
        return kernel(a, second)
    if first_is_transform:
        a = _transform_components(first)
        ops = backend_for(second, *a)
    else:
        ops = backend_for(first, second)
        a = ops.unstack(first, 6)
    return ops.vector(kernel(a, ops.unstack(second, 6)))


def ad(a: Any, b: Any) -> Any:
    """The motion cross product ``a ×ₘ b = ad_a b`` of two twists ``(v, ω)``."""
    return _binary(components_ad, "ad", a, b, False)


def ad_star(a: Any, f: Any) -> Any:
    """The force cross product ``a ×* f = -ad_aᵀ f`` of a twist ``(v, ω)`` and a wrench
    ``(f, τ)``."""
    return _binary(components_ad_star, "ad_star", a, f, False)


def act_twist(transform: Any, xi: Any) -> Any:
    """``Ad_T ξ``: the twist ``ξ`` (in frame ``a``, at its origin) in frame ``b``, at its
    origin, for ``T = T_b_a``."""
    return _binary(components_act_twist, "act_twist", transform, xi, True)


def act_twist_inverse(transform: Any, xi: Any) -> Any:
    """``Ad_T⁻¹ ξ``: the twist ``ξ`` in frame ``b`` (at its origin) in frame ``a``."""
    return _binary(components_act_twist_inverse, "act_twist_inverse", transform, xi, True)


def act_wrench(transform: Any, w: Any) -> Any:
    """``Ad_T⁻ᵀ w``: the wrench ``w`` (in frame ``a``, moment about its origin) in frame
    ``b``, about its origin, for ``T = T_b_a``."""
    return _binary(components_act_wrench, "act_wrench", transform, w, True)


def act_wrench_inverse(transform: Any, w: Any) -> Any:
    """``Ad_Tᵀ w``: the wrench ``w`` in frame ``b`` in frame ``a``."""
    return _binary(components_act_wrench_inverse, "act_wrench_inverse", transform, w, True)


def ad_matrix(a: Any) -> Any:
    """The ``(*batch, 6, 6)`` matrix of ``ad_a = [[hat(ω), hat(v)], [0, hat(ω)]]``."""
    ops = backend_for(a)
    c = ops.unstack(a, 6)
    hv, hw = hat_rows(c[:3]), hat_rows(c[3:])
    zero = 0.0 * c[0]
    rows = [hw[i] + hv[i] for i in range(3)] + [(zero, zero, zero) + hw[i] for i in range(3)]
    return ops.matrix(rows)


def adjoint_matrix(transform: Any) -> Any:
    """The ``(*batch, 6, 6)`` matrix of ``Ad_T = [[R, hat(t) R], [0, R]]``."""
    c = _transform_components(transform)
    ops = backend_for(*c)
    r = quat_to_matrix_rows(c[:4])
    tr = mat_mul(hat_rows(c[4:]), r)
    zero = 0.0 * c[0]
    rows = [r[i] + tr[i] for i in range(3)] + [(zero, zero, zero) + r[i] for i in range(3)]
    return ops.matrix(rows)
