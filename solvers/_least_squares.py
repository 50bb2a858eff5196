"""A batched, projected Levenberg–Marquardt on any residual: the core that collision-aware
IK (``_collision``) and trajectory optimisation (``_trajectory``) share.

``levenberg_marquardt(residual, x0, data, project, free, iterations, damping)`` minimises
``|residual(x, data)|^2`` for every row of ``x0 (B, n)`` (with its row of ``data``), from
the Jacobian of ``residual`` by forward-mode autodiff (``jax.jacfwd``): a step solves
``(JᵀJ + λ (diag(JᵀJ) + ε)) δ = -Jᵀr`` over the ``free`` coordinates, the candidate
``project(x + δ)`` (joint limits) is kept when it lowers the cost (then ``λ /= 3``), else
``λ *= 4``. The residual and Jacobian of an accepted candidate serve the next step, so an
iteration costs one Jacobian evaluation. A fixed number of iterations (``lax.fori_loop``):
no host synchronisation, ``jit``/``vmap``-able.

``gauss_newton_system`` lets a caller with structure (a trajectory: block-diagonal plus a
banded smoothness term) supply ``JᵀJ`` and ``Jᵀr`` itself (``levenberg_marquardt_system``).
"""

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

__all__ = ["levenberg_marquardt", "levenberg_marquardt_system"]


def _damped_solve(h: Any, g: Any, lam: Any, free: Any) -> Any:
    """``δ`` solving ``(H + λ (diag H + ε)) δ = -g`` over the free coordinates."""
    n = h.shape[-1]
    eye = jnp.eye(n, dtype=h.dtype)
    freef = jnp.asarray(free, h.dtype)
    h = h * freef[:, None] * freef[None, :] + eye * (1.0 - freef)
    g = g * freef
    diag = jnp.diagonal(h)
    a = h + eye * (lam * (diag + 1e-6))
    chol = jnp.linalg.cholesky(a)
    step = jax.scipy.linalg.cho_solve((chol, True), -g)
    return jnp.where(jnp.all(jnp.isfinite(step)), step, jnp.zeros_like(step)) * freef


def levenberg_marquardt_system(
    system: Callable[[Any, Any], tuple[Any, Any, Any]],
    x0: Any,
    data: Any,
    project: Callable[[Any], Any],
    free: Any,
    iterations: Any,
    damping: Any,
) -> Any:
    """The LM loop on ``system(x, data) -> (cost, JᵀJ, Jᵀr)`` for one row (vmapped here over
    the rows of ``x0`` and ``data``); returns the final ``x (B, n)``."""

    def one(x: Any, d: Any) -> Any:
        cost, h, g = system(x, d)
        lam = jnp.asarray(damping, x.dtype) + jnp.zeros((), x.dtype)

        def body(_: Any, state: Any) -> Any:
            x, cost, h, g, lam = state
            candidate = project(x + _damped_solve(h, g, lam, free))
            c_cost, c_h, c_g = system(candidate, d)
            accept = c_cost < cost
            pick = lambda a, b: jnp.where(accept, a, b)  # noqa: E731
            return (
                pick(candidate, x),
                pick(c_cost, cost),
                pick(c_h, h),
                pick(c_g, g),
                jnp.where(accept, lam / 3.0, jnp.minimum(lam * 4.0, 1e8)),
            )

        return lax.fori_loop(0, iterations, body, (x, cost, h, g, lam))[0]

    return jax.vmap(one)(x0, data)


def levenberg_marquardt(
    residual: Callable[[Any, Any], Any],
    x0: Any,
    data: Any,
    project: Callable[[Any], Any],
    free: Any,
    iterations: Any,
    damping: Any,
) -> Any:
    """LM on a residual function ``residual(x (n,), data) -> r (m,)`` (see the module)."""

    def system(x: Any, d: Any) -> tuple[Any, Any, Any]:
        jac, r = jax.jacfwd(lambda y: (residual(y, d),) * 2, has_aux=True)(x)
        return jnp.sum(r * r), jac.T @ jac, jac.T @ r

    return levenberg_marquardt_system(
        system, x0, data, project, np.asarray(free, bool), iterations, damping
    )
