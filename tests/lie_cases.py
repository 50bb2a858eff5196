"""Shared cases of the Lie-group property suite: the grid, samplers, fixtures, assertions.

The fixtures ``group``, ``batch_shape`` and ``regime`` (and ``dtype`` from ``conftest.py``)
parametrise every test that asks for them, so that a property is written once and checked on
SO3 and SE3, unbatched and batched, on uniform samples and on the edge cases near the identity
and near the half turn (where the closed forms divide by zero or the logarithm is ambiguous),
in float32 and float64. Tolerances come from ``_tolerances.TOL`` only. The property files
(``test_group_*.py``) import what they use from here.

Conventions under test: quaternions ``wxyz`` (Hamilton), twists ``(v, omega)``, ``SE3``
matrices ``p_ref = T @ p_point``, right perturbations ``X ⊕ tau = X @ exp(tau)``, KDL
``RPY(r, p, y) = Rz(y) Ry(p) Rx(r)`` and ``EulerZYX(z, y, x) = Rz(z) Ry(y) Rx(x)``.

Speed: eager JAX compiles every primitive once per shape and dtype (~30 ms each on CPU), which
dominates this suite. So the library is called on few distinct shapes (the grid's batch shapes,
``FLAT_BATCH`` being the largest of them), the assertions do their own arithmetic in NumPy, and
the jit test and the two derivative checks (``jacfwd``, reverse-mode gradients), whose eager
forms would compile many new primitives, are module-level jitted functions compiled once per
group and dtype.
"""

import math
from collections.abc import Callable
from typing import Any

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import geosem_jax as gs

GROUPS = (gs.SO3, gs.SE3)
BATCH_SHAPES = ((), (1,), (3, 1, 2))
REGIMES = ("uniform", "near_identity", "near_pi")
JAC_KINDS = ("right_jacobian", "left_jacobian", "right_jacobian_inverse", "left_jacobian_inverse")

FLAT_BATCH = BATCH_SHAPES[-1]
"""The batch of the checks that do not vary the batch shape: the grid's largest, whose
primitives are compiled already (see the module docstring)."""
NEAR_LOG10_RANGE = (-9.0, -3.0)
"""The "near" regimes sample a distance 10**U(-9, -3) to the identity / the half turn."""
GIMBAL_MARGIN = 0.1
"""Pitch kept this far from +-pi/2 where RPY angles must round-trip (away from gimbal lock)."""


@pytest.fixture(params=GROUPS, ids=lambda g: g.__name__)
def group(request: pytest.FixtureRequest) -> Any:
    return request.param


@pytest.fixture(params=BATCH_SHAPES, ids=lambda s: "batch(" + ",".join(map(str, s)) + ")")
def batch_shape(request: pytest.FixtureRequest) -> tuple[int, ...]:
    return request.param


@pytest.fixture(params=REGIMES)
def regime(request: pytest.FixtureRequest) -> str:
    return request.param


# ---------------------------------------------------------------------------------------------
# Sampling (seeded NumPy in float64, then cast to the test's dtype)
# ---------------------------------------------------------------------------------------------


def _unit(rng: np.random.Generator, n: int, dim: int = 3) -> np.ndarray:
    v = rng.normal(size=(n, dim))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def sample_rotation_vectors(rng: np.random.Generator, regime: str, n: int) -> np.ndarray:
    """``n`` rotation vectors ``axis * angle``, float64, shape ``(n, 3)``.

    ``uniform``: Haar-uniform rotations (normalised Gaussian quaternions), angle in
    ``[0, pi]``. ``near_identity``: angle ``10**U(-9, -3)``. ``near_pi``: ``pi`` minus that.
    In a batch of more than one element the first is exactly the identity / exactly ``pi``
    (``np.pi``; float32 rounds it up, just past the half turn).
    """
    if regime == "uniform":
        q = _unit(rng, n, 4)
        q *= np.where(q[:, :1] < 0, -1.0, 1.0)
        norm = np.linalg.norm(q[:, 1:], axis=-1, keepdims=True)
        return q[:, 1:] / norm * 2.0 * np.arctan2(norm, q[:, :1])
    delta = 10.0 ** rng.uniform(*NEAR_LOG10_RANGE, n)
    if n > 1:
        delta[0] = 0.0
    angle = delta if regime == "near_identity" else np.pi - delta
    return _unit(rng, n) * angle[:, None]


def sample_tangent(
    rng: np.random.Generator, group: Any, regime: str, batch_shape: tuple[int, ...], dtype: Any
) -> jax.Array:
    """Tangents of ``group``: ``omega``, or ``(v, omega)`` with ``v`` uniform in ``[-1, 1]³``."""
    n = math.prod(batch_shape)
    tangent = sample_rotation_vectors(rng, regime, n)
    if group is gs.SE3:
        tangent = np.concatenate([rng.uniform(-1.0, 1.0, (n, 3)), tangent], axis=-1)
    return jnp.asarray(tangent.reshape(*batch_shape, group.tangent_dim), dtype)


def sample_small_tangent(
    rng: np.random.Generator, group: Any, batch_shape: tuple[int, ...], dtype: Any
) -> jax.Array:
    """A second, moderate tangent (entries in ``[-0.5, 0.5]``) to perturb or act with."""
    tangent = rng.uniform(-0.5, 0.5, (*batch_shape, group.tangent_dim))
    return jnp.asarray(tangent, dtype)


def sample_points(rng: np.random.Generator, batch_shape: tuple[int, ...], dtype: Any) -> jax.Array:
    return jnp.asarray(rng.uniform(-1.0, 1.0, (*batch_shape, 3)), dtype)


@pytest.fixture
def xi(
    rng: np.random.Generator, group: Any, regime: str, batch_shape: tuple[int, ...], dtype: Any
) -> jax.Array:
    """Tangents of the test's group, regime, batch shape and dtype."""
    return sample_tangent(rng, group, regime, batch_shape, dtype)


@pytest.fixture
def element(group: Any, xi: jax.Array) -> Any:
    """The group elements ``exp(xi)``."""
    return group.exp(xi)


# ---------------------------------------------------------------------------------------------
# Assertions (NumPy arithmetic: no compilation)
# ---------------------------------------------------------------------------------------------


def assert_close(actual: Any, expected: Any, tol: float) -> None:
    """Pytrees equal within ``tol``, absolute and relative."""
    chex.assert_trees_all_close(actual, expected, atol=tol, rtol=tol)


def assert_same_element(actual: Any, expected: Any, tol: float) -> None:
    """Same type, batch axes and dtype, and the same matrices (the quaternion sign is free)."""
    assert type(actual) is type(expected)
    assert actual.batch_axes == expected.batch_axes
    assert actual.dtype == expected.dtype
    assert_close(actual.as_matrix(), expected.as_matrix(), tol)


def assert_log_of_exp(log: jax.Array, xi: jax.Array, regime: str, tol: float) -> None:
    """``log(exp(xi)) == xi``; near the half turn ``-omega (2 pi - t) / t`` may answer instead.

    The logarithm returns angles in ``[0, pi]``; at ``pi`` (and past it, where float32 rounds
    ``pi - 1e-9``) the antipodal rotation vector is an equally valid logarithm, and its SE3
    linear part then differs too; ``exp(log) == X`` is checked separately.
    """
    chex.assert_shape(log, xi.shape)
    if regime != "near_pi":
        assert_close(log, xi, tol)
        return
    omega, omega_log = np.asarray(xi, float)[..., -3:], np.asarray(log, float)[..., -3:]
    theta = np.linalg.norm(omega, axis=-1, keepdims=True)
    antipode = -omega * (2.0 * np.pi - theta) / theta
    err = np.minimum(
        np.abs(omega_log - omega).max(axis=-1), np.abs(omega_log - antipode).max(axis=-1)
    )
    assert np.all(err <= tol * np.pi), f"log(exp(xi)) is neither omega nor its antipode: {err}"
    assert np.all(np.linalg.norm(omega_log, axis=-1) <= np.pi + tol)


def _assert_finite_tree(tree: Any, what: str) -> None:
    for leaf in jax.tree_util.tree_leaves(tree):
        bad = ~np.isfinite(np.asarray(leaf))
        assert not bad.any(), f"{what} is not finite at {np.argwhere(bad).tolist()}"


def np64(x: Any) -> np.ndarray:
    """A float64 NumPy copy, for the arithmetic of the assertions."""
    return np.array(x, dtype=np.float64)


def matvec(matrix: Any, vector: Any) -> np.ndarray:
    return np.einsum("...ij,...j->...i", np64(matrix), np64(vector))


def eye_batch(n: int, batch_shape: tuple[int, ...]) -> np.ndarray:
    return np.broadcast_to(np.eye(n), (*batch_shape, n, n))


# ---------------------------------------------------------------------------------------------
# Backends: the same formulas on JAX arrays and on CasADi values (numeric DM, symbolic SX)
# ---------------------------------------------------------------------------------------------

BACKENDS = ("jax", "casadi_dm", "casadi_sx")
"""``casadi_sx`` builds the expression graph on symbols and evaluates it as a ``Function``."""


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    return request.param


def sample_tangent64(
    rng: np.random.Generator, group: Any, regime: str, batch_shape: tuple[int, ...]
) -> np.ndarray:
    """:func:`sample_tangent` in float64, as NumPy (the CasADi backends compute in float64)."""
    with jax.enable_x64(True):
        return np64(sample_tangent(rng, group, regime, batch_shape, np.float64))


def _casadi_to_numpy(value: Any) -> np.ndarray:
    import casadi

    array = np.array(casadi.DM(value), dtype=np.float64)
    return array[:, 0] if array.ndim == 2 and array.shape[1] == 1 else array


def on_backend(
    backend: str, fn: Callable[..., dict[str, Any]], *inputs: np.ndarray
) -> dict[str, np.ndarray]:
    """``fn(*inputs)`` computed on ``backend`` from float64 vectors; outputs as float64 NumPy
    arrays (CasADi columns flattened), keyed as ``fn`` keys them."""
    if backend == "jax":
        with jax.enable_x64(True):
            out = fn(*(jnp.asarray(x, jnp.float64) for x in inputs))
            return {k: np64(v) for k, v in out.items()}
    import casadi

    if backend == "casadi_dm":
        out = fn(*(casadi.DM(x) for x in inputs))
        return {k: _casadi_to_numpy(v) for k, v in out.items()}
    symbols = [casadi.SX.sym(f"x{i}", len(x)) for i, x in enumerate(inputs)]
    out = fn(*symbols)
    function = casadi.Function("f", symbols, [casadi.SX(v) for v in out.values()])
    values = function(*(casadi.DM(x) for x in inputs))
    values = values if isinstance(values, (list, tuple)) else [values]
    return {k: _casadi_to_numpy(v) for k, v in zip(out, values, strict=True)}


def square(flat: Any, n: int) -> Any:
    """The ``n x n`` matrix whose rows are the consecutive entries of ``flat`` (any backend)."""
    if isinstance(flat, jax.Array):
        return flat.reshape(n, n)
    import casadi

    return casadi.reshape(flat, n, n).T  # CasADi reshapes column by column
