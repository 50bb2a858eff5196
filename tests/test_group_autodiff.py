"""Adjoint and Jacobians: defining identities, ``jax.jacfwd`` of the maps that define them,
and central finite differences.

The grid, samplers and fixtures are shared through ``lie_cases.py`` (see its docstring).
"""

import functools
from collections.abc import Callable
from typing import Any

import chex
import jax
import jax.numpy as jnp
import numpy as np
from _tolerances import Tolerance, tolerance
from lie_cases import (
    FLAT_BATCH,
    JAC_KINDS,
    REGIMES,
    _assert_finite_tree,
    assert_close,
    assert_same_element,
    eye_batch,
    matvec,
    np64,
    on_backend,
    sample_small_tangent,
    sample_tangent,
    sample_tangent64,
)

# ---------------------------------------------------------------------------------------------
# Adjoint and Jacobians
# ---------------------------------------------------------------------------------------------


def test_adjoint_identity(
    group: Any,
    element: Any,
    batch_shape: tuple,
    dtype: Any,
    rng: np.random.Generator,
    tol: Tolerance,
) -> None:
    """``T @ exp(xi) == exp(Ad_T xi) @ T``, ``Ad(X Y) = Ad X Ad Y``, ``Ad(X^-1) = Ad(X)^-1``."""
    n = group.tangent_dim
    eta = sample_small_tangent(rng, group, batch_shape, dtype)
    adjoint = element.adjoint()
    chex.assert_shape(adjoint, (*batch_shape, n, n))
    moved = jnp.asarray(matvec(adjoint, eta), dtype)
    other = group.exp(eta)
    assert_same_element(element @ other, group.exp(moved) @ element, tol.value)
    assert_close((element @ other).adjoint(), np64(adjoint) @ np64(other.adjoint()), tol.value)
    assert_close(
        np64(element.inverse().adjoint()) @ np64(adjoint), eye_batch(n, batch_shape), tol.value
    )


def test_jacobian_identities(group: Any, xi: jax.Array, element: Any, tol: Tolerance) -> None:
    """``J_r(xi) = J_l(-xi)``, ``J_l = Ad(exp xi) J_r``, and the inverses invert."""
    n, batch = group.tangent_dim, xi.shape[:-1]
    jac = {kind: getattr(group, kind)(xi) for kind in JAC_KINDS}
    for jacobian in jac.values():
        chex.assert_shape(jacobian, (*batch, n, n))
        assert jacobian.dtype == xi.dtype
    minus_xi = jnp.asarray(-np64(xi), xi.dtype)
    assert_close(jac["right_jacobian"], group.left_jacobian(minus_xi), tol.value)
    assert_close(jac["right_jacobian_inverse"], group.left_jacobian_inverse(minus_xi), tol.value)
    j = {kind: np64(value) for kind, value in jac.items()}
    assert_close(j["left_jacobian"], np64(element.adjoint()) @ j["right_jacobian"], tol.value)
    assert_close(j["right_jacobian_inverse"] @ j["right_jacobian"], eye_batch(n, batch), tol.value)
    assert_close(j["left_jacobian_inverse"] @ j["left_jacobian"], eye_batch(n, batch), tol.value)


def _defining_maps(group: Any) -> dict[str, Callable[[Any, jax.Array], jax.Array]]:
    """For each Jacobian, ``f(at, d)`` whose derivative in ``d`` at ``d = 0`` defines it.

    ``exp(xi + d) ≈ exp(xi) @ exp(J_r d)`` and ``≈ exp(J_l d) @ exp(xi)``;
    ``log(X @ exp(d)) ≈ log X + J_r(log X)^-1 d`` and ``log(exp(d) @ X) ≈ log X + J_l^-1 d``.
    ``at`` is ``xi`` for the first two and ``X`` for the inverses, which are compared at
    ``log X`` so as to stay on the principal branch of the logarithm near the half turn.
    """
    return {
        "right_jacobian": lambda x, d: (group.exp(x).inverse() @ group.exp(x + d)).log(),
        "left_jacobian": lambda x, d: (group.exp(x + d) @ group.exp(x).inverse()).log(),
        "right_jacobian_inverse": lambda big_x, d: (big_x @ group.exp(d)).log(),
        "left_jacobian_inverse": lambda big_x, d: (group.exp(d) @ big_x).log(),
    }


@functools.partial(jax.jit, static_argnums=0)
def _jacfwd_of_definitions(group: Any, xi: jax.Array, x: Any) -> dict[str, jax.Array]:
    """``jax.jacfwd`` of each defining map at ``xi`` or ``x = exp(xi)``, ``(*batch, n, n)``.

    Jitted, as one compilation per group and dtype costs less than eager ``jacfwd``'s many
    new primitives; the analytic Jacobians it is compared with are evaluated eagerly. ``x``
    comes in computed eagerly: near the half turn the branch of the logarithm follows the
    sign of ``w ~ 0``, which must be the very one the eager ``log x`` saw.
    """
    zero = jnp.zeros(group.tangent_dim, xi.dtype)
    out = {}
    for kind, f in _defining_maps(group).items():
        at = xi if kind in ("right_jacobian", "left_jacobian") else x
        # One perturbation d shared by the whole batch: element b of the output depends on d
        # through its own map only, so the jacfwd of the batch is the batch of Jacobians.
        out[kind] = jax.jacfwd(lambda d, f=f, at=at: f(at, d))(zero)
    return out


def test_jacobians_match_jacfwd(
    group: Any, regime: str, dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    xi = sample_tangent(rng, group, regime, FLAT_BATCH, dtype)
    x = group.exp(xi)
    log_x = x.log()
    for kind, numeric in _jacfwd_of_definitions(group, xi, x).items():
        _assert_finite_tree(numeric, f"jacfwd of the definition of {group.__name__}.{kind}")
        analytic = getattr(group, kind)(
            xi if kind in ("right_jacobian", "left_jacobian") else log_x
        )
        try:
            assert_close(analytic, numeric, tol.jacobian)
        except AssertionError as error:
            raise AssertionError(f"{group.__name__}.{kind} != jacfwd of its definition") from error


def test_jacobians_match_finite_differences(
    group: Any, regime: str, x64: None, rng: np.random.Generator
) -> None:
    """Central differences in float64. Near pi only ``J_r`` and ``J_l``: a step on
    ``log(X @ exp(d))`` may cross the half turn, where the principal logarithm jumps."""
    tol = tolerance(np.float64)
    n, h = group.tangent_dim, tol.fd_step
    xi = sample_tangent(rng, group, regime, FLAT_BATCH, np.float64)
    x = group.exp(xi)
    # The steps +h e_i and -h e_i, each broadcast over the batch (its shape, compiled already).
    steps = [jnp.asarray(np.broadcast_to(s * h * e, xi.shape)) for e in np.eye(n) for s in (1, -1)]
    maps = _defining_maps(group)
    kinds = JAC_KINDS if regime != "near_pi" else JAC_KINDS[:2]
    for kind in kinds:
        at = xi if kind in ("right_jacobian", "left_jacobian") else x
        analytic = getattr(group, kind)(xi if at is xi else x.log())
        values = [np64(maps[kind](at, step)) for step in steps]
        columns = [
            (plus - minus) / (2.0 * h)
            for plus, minus in zip(values[::2], values[1::2], strict=True)
        ]
        numeric = np.stack(columns, axis=-1)
        try:
            assert_close(analytic, numeric, tol.finite_difference)
        except AssertionError as error:
            raise AssertionError(f"{group.__name__}.{kind} != finite differences") from error


# ---------------------------------------------------------------------------------------------
# Both backends: the Jacobians on JAX arrays and on CasADi DM / SX values
# ---------------------------------------------------------------------------------------------


def test_jacobians_on_every_backend(group: Any, backend: str, rng: np.random.Generator) -> None:
    tol = tolerance(np.float64).jacobian
    for regime in REGIMES:
        xi = sample_tangent64(rng, group, regime, ())

        def jacobians(t: Any) -> dict[str, Any]:
            return {kind: getattr(group, kind)(t) for kind in JAC_KINDS}

        out = on_backend(backend, jacobians, xi)
        reference = on_backend("jax", jacobians, xi)
        n = group.tangent_dim
        for kind in JAC_KINDS:
            np.testing.assert_allclose(out[kind], reference[kind], atol=tol, err_msg=kind)
        # J_r(xi) J_r(xi)^-1 = I and J_l(xi) = J_r(-xi) hold on this backend too.
        np.testing.assert_allclose(
            out["right_jacobian"] @ out["right_jacobian_inverse"], np.eye(n), atol=tol
        )
        minus = on_backend(backend, jacobians, -xi)
        np.testing.assert_allclose(out["left_jacobian"], minus["right_jacobian"], atol=tol)
