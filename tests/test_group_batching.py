"""Batching: jit equals eager, no retracing, vmap equals the batched call, broadcasting
between batch shapes, indexing.

The grid, samplers and fixtures are shared through ``lie_cases.py`` (see its docstring).
"""

from typing import Any

import chex
import jax
import numpy as np
import pytest
from _tolerances import Tolerance
from lie_cases import (
    BATCH_SHAPES,
    FLAT_BATCH,
    assert_close,
    matvec,
    np64,
    sample_points,
    sample_small_tangent,
    sample_tangent,
)

import geosem_jax as gs

# ---------------------------------------------------------------------------------------------
# Batching: jit, vmap, broadcasting, indexing
# ---------------------------------------------------------------------------------------------


def _many_results(group: Any, xi: jax.Array, eta: jax.Array, points: jax.Array) -> dict:
    x, y = group.exp(xi), group.exp(eta)
    return {
        "exp": x.parameters(),
        "log": x.log(),
        "compose": (x @ y).parameters(),
        "inverse": x.inverse().parameters(),
        "matrix": x.as_matrix(),
        "from_matrix": group.from_matrix(x.as_matrix()).as_matrix(),
        "adjoint": x.adjoint(),
        "apply": x @ points,
        "rpy": gs.SO3.from_rpy(*x.as_rpy()).as_matrix(),
        "right_jacobian": group.right_jacobian(xi),
    }


_many_results_jit = jax.jit(_many_results, static_argnums=0)


def test_jit_equals_eager(
    group: Any, regime: str, dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    shape = BATCH_SHAPES[-1]  # One shape for every regime: one compilation per group and dtype.
    xi = sample_tangent(rng, group, regime, shape, dtype)
    eta = sample_small_tangent(rng, group, shape, dtype)
    points = sample_points(rng, shape, dtype)
    eager = _many_results(group, xi, eta, points)
    jitted = _many_results_jit(group, xi, eta, points)
    chex.assert_trees_all_equal_shapes_and_dtypes(jitted, eager)
    if regime == "near_pi":
        # At the half turn the sign of w ~ 0 decides which of two valid logarithms comes out,
        # and XLA may round it differently once fused: compare exp(log) instead.
        eager["log"] = group.exp(eager.pop("log")).as_matrix()
        jitted["log"] = group.exp(jitted.pop("log")).as_matrix()
    assert_close(jitted, eager, tol.jit)


def test_jit_does_not_retrace(group: Any, dtype: Any, rng: np.random.Generator) -> None:
    @jax.jit
    @chex.assert_max_traces(n=1)
    def compose_log(x: Any, y: Any) -> jax.Array:
        return (x @ y.inverse()).log()

    chex.clear_trace_counter()  # The counter is global; each parametrisation starts afresh.
    a, b, c, d = (group.exp(sample_small_tangent(rng, group, FLAT_BATCH, dtype)) for _ in range(4))
    compose_log(a, b)
    compose_log(c, d)  # New values, same shapes and dtypes: no retrace.


def test_vmap_equals_batched(
    group: Any, dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    shape = BATCH_SHAPES[-1]
    xi = sample_tangent(rng, group, "uniform", shape, dtype)
    eta = sample_small_tangent(rng, group, shape, dtype)
    points = sample_points(rng, shape, dtype)
    x, y = group.exp(xi), group.exp(eta)

    def f(x: Any, y: Any, xi: jax.Array, points: jax.Array) -> dict:
        return {
            "compose": (x @ y).parameters(),
            "log": (x @ y).log(),
            "apply": x.inverse() @ points,
            "exp": group.exp(xi).parameters(),
        }

    assert_close(jax.vmap(f)(x, y, xi, points), f(x, y, xi, points), tol.jit)
    # vmap returns the group type, the mapped axis in front.
    z = jax.vmap(lambda a, b: a @ b)(x, y)
    assert type(z) is group
    assert z.batch_axes == shape


def test_broadcasting_between_batch_shapes(
    group: Any, dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    big = group.exp(sample_tangent(rng, group, "uniform", BATCH_SHAPES[-1], dtype))
    x, y = big[:, :, 0], big[0]  # Batch axes (3, 1) and (1, 2).
    assert (x.batch_axes, y.batch_axes) == ((3, 1), (1, 2))
    z = x @ y
    assert type(z) is group
    assert z.batch_axes == (3, 2)
    m = np64(big.as_matrix())
    expected = np.matmul(m[:, :, 0], m[0])  # (3, 1, n, n) @ (1, 2, n, n)
    assert_close(z.as_matrix(), expected, tol.value)
    # A batch of elements against points of another batch shape: (3, 1, 2) with (2,).
    points = sample_points(rng, (2,), dtype)
    moved = big @ points
    chex.assert_shape(moved, (3, 1, 2, 3))
    expected_points = matvec(m[..., :3, :3], points) + (m[..., :3, 3] if group is gs.SE3 else 0.0)
    assert_close(moved, expected_points, tol.value)


def test_indexing_keeps_the_type(group: Any, dtype: Any, rng: np.random.Generator) -> None:
    x = group.exp(sample_tangent(rng, group, "uniform", BATCH_SHAPES[-1], dtype))
    params = np64(x.parameters())
    assert len(x) == 3
    for index in (0, -1, slice(1, None), (slice(None), 0, 1), (2, 0, 1)):
        item = x[index]
        assert type(item) is group
        assert item.dtype == x.dtype
        assert item.batch_axes == params[index].shape[:-1]
        assert_close(item.parameters(), params[index], 0.0)
    assert_close(x[..., 1].parameters(), params[:, :, 1], 0.0)
    unbatched = x[2, 0, 1]
    assert unbatched.batch_axes == ()
    with pytest.raises(IndexError):
        unbatched[0]
    with pytest.raises(TypeError):
        len(unbatched)
