"""Derivatives of least-squares solutions by the implicit function theorem.

Part of the least-squares core (`solvers._residuals`, `solvers._lm`,
`solvers._restarts`). The iterations (``lax.while_loop`` s) run on
``lax.stop_gradient`` of their inputs; the solution then passes through
`implicit_solution`, an identity on its primal values whose ``jax.custom_jvp`` rule is
the implicit derivative, so ``jax.jvp``/``jacfwd``, ``jax.vjp``/``jacrev``/``grad`` (the rule
is linear in the tangent, which JAX transposes) and ``vmap`` all see it.

The derivative: at a solution ``q*(p)`` of ``r(q, p) ≈ 0``, perturbing the data ``p`` by
``dp`` moves the solution by ``dq = -J⁺ (∂r/∂p) dp`` with ``J = ∂r/∂q`` restricted to the
variables that may move (``columns``, less any at a joint limit: those are held) and ``J⁺``
its Moore–Penrose pseudo-inverse (``jnp.linalg.pinv``: singular values below its default
cut-off count as zero). That is the implicit function theorem on the residual where ``J`` is
square and regular; with more variables than residual rows (a redundant arm) it is the
*minimum-norm* change that keeps the residual at zero to first order -- what LM's own steps
do from a start that already solves the problem (its dual step is ``-Jᵀ(JJᵀ + λ)⁻¹ r``).
With more rows than variables it is the derivative of the Gauss–Newton (least-squares)
solution. At a solution that does not reach ``r = 0`` (unconverged, unreachable) it is the same
formula at the returned point: the first-order change of the *linearised* least-squares
solution, not the derivative of the returned iterate (which is piecewise constant in ``p``).

Internal API: `implicit_solution` ``(linearize, data_tangent, aux_tangent, columns,
lower, upper)`` -> ``f(parameters, q, aux) -> (q, aux)`` for batched ``q`` ``(B, dof)``:

- ``linearize(parameters, q, aux) -> (jacobian, extra)``: ``∂r/∂q`` by the variables
  ``columns``, ``(B, m, len(columns))``, at the solution, and anything the other two reuse;
- ``data_tangent(parameters, q, aux, extra, dp) -> (B, m)``: ``(∂r/∂p) dp`` (linear in
  ``dp``; the IK differentiates only the target side of its residual, at the solution's link
  poses);
- ``aux_tangent(parameters, q, aux, extra, dq) -> daux``: the tangent of ``aux`` (the IK: the
  link poses, through their geometric Jacobians) for the joint tangent ``dq``.

Analytic pieces rather than ``jax.jacfwd`` through forward kinematics: the derivative
compiles in about the size of one LM evaluation.
"""

from collections.abc import Callable, Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np


def implicit_solution(
    linearize: Callable[[Any, jax.Array, Any], tuple[jax.Array, Any]],
    data_tangent: Callable[[Any, jax.Array, Any, Any, Any], jax.Array],
    aux_tangent: Callable[[Any, jax.Array, Any, Any, jax.Array], Any],
    columns: Sequence[int],
    lower: np.ndarray,
    upper: np.ndarray,
    space: Any = None,
) -> Callable[[Any, jax.Array, Any], tuple[jax.Array, Any]]:
    """The identity ``(parameters, q, aux) -> (q, aux)`` whose JVP is the implicit derivative
    of ``q`` (and ``aux``) in ``parameters`` (see the module docstring; the tangents of ``q``
    and ``aux`` themselves are ignored: the solution does not depend on them to first
    order). ``lower``/``upper``: the limits ``q`` was clipped to (variables at one are
    held).

    ``space`` (`solvers._configuration.TangentSteps`, a configuration space that is not Rⁿ):
    ``columns`` are velocities; the step ``dv`` is solved in the tangent space (held where
    ``space.variables`` is at ``space.lower``/``upper``), ``aux_tangent`` gets ``dv`` and
    ``q``'s tangent is ``d/dt integrate(q, t dv)`` (``space.q_tangent``)."""
    index = np.asarray(columns, np.int64)

    @jax.custom_jvp
    def identity(parameters: Any, q: jax.Array, aux: Any) -> tuple[jax.Array, Any]:
        return q, aux

    @identity.defjvp
    def identity_jvp(primals: Any, tangents: Any) -> tuple[Any, Any]:
        parameters, q, aux = primals
        dp = tangents[0]
        if len(index) == 0:
            dq = jnp.zeros_like(q)
            extra = None
        else:
            jacobian, extra = linearize(parameters, q, aux)
            if space is None:
                x, low, high = q[:, index], lower[index], upper[index]
            else:
                x, low, high = space.variables(q), space.lower, space.upper
            held = (x <= jnp.asarray(low, q.dtype)) | (x >= jnp.asarray(high, q.dtype))
            jacobian = jnp.where(held[:, None, :], 0.0, jacobian)
            b = data_tangent(parameters, q, aux, extra, dp)
            step = -jnp.einsum("bnm,bm->bn", jnp.linalg.pinv(jacobian), b)
            if space is None:
                dq = jnp.zeros_like(q).at[:, index].set(step, unique_indices=True)
            else:
                dq = space.velocity(q, step)
        daux = aux_tangent(parameters, q, aux, extra, dq)
        if space is not None:  # the velocity as the tangent of q's nq numbers
            dq = jnp.zeros_like(q) if len(index) == 0 else space.q_tangent(q, dq)
        return (q, aux), (dq, daux)

    return identity
