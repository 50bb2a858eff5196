"""One generic property suite over every Lie group × batch shape × sampling regime × dtype.

The fixtures ``group``, ``batch_shape`` and ``regime`` below (and ``dtype`` from
``conftest.py``) parametrise every test that asks for them, so that a property is written once
and checked on SO3 and SE3, unbatched and batched, on uniform samples and on the edge cases near
the identity and near the half turn (where the closed forms divide by zero or the logarithm is
ambiguous), in float32 and float64. Tolerances come from ``_tolerances.TOL`` only.

Conventions under test: quaternions ``wxyz`` (Hamilton), twists ``(v, omega)``, ``SE3`` matrices
``p_ref = T @ p_point``, right perturbations ``X ⊕ tau = X @ exp(tau)``, KDL
``RPY(r, p, y) = Rz(y) Ry(p) Rx(r)`` and ``EulerZYX(z, y, x) = Rz(z) Ry(y) Rx(x)``.

Speed: eager JAX compiles every primitive once per shape and dtype (~30 ms each on CPU), which
dominates this suite. So the library is called on few distinct shapes (the grid's batch shapes,
``FLAT_BATCH`` being the largest of them), the assertions do their own arithmetic in NumPy, and
the jit test and the two derivative checks (``jacfwd``, reverse-mode gradients), whose eager
forms would compile many new primitives, are module-level jitted functions compiled once per
group and dtype.
"""

import functools
import math
import re
from collections.abc import Callable
from typing import Any

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _tolerances import Tolerance, tolerance
from scipy.spatial.transform import Rotation

import geosem_jax as gs
from geosem_jax._numerics import SERIES_THRESHOLD_SQ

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
# Group axioms
# ---------------------------------------------------------------------------------------------


def test_identity_is_neutral(group: Any, element: Any, batch_shape: tuple, tol: Tolerance) -> None:
    identity = group.identity(batch_shape, dtype=element.dtype)
    assert identity.batch_axes == batch_shape
    assert identity.dtype == element.dtype
    assert_close(identity.as_matrix(), eye_batch(group.matrix_dim, batch_shape), 0.0)
    assert_close(identity.log(), np.zeros((*batch_shape, group.tangent_dim)), 0.0)
    assert_close((element @ identity).parameters(), element.parameters(), tol.value)
    assert_close((identity @ element).parameters(), element.parameters(), tol.value)
    # An unbatched identity broadcasts against the batch.
    assert_same_element(element @ group.identity(dtype=element.dtype), element, tol.value)


def test_inverse(group: Any, element: Any, batch_shape: tuple, tol: Tolerance) -> None:
    identity = eye_batch(group.matrix_dim, batch_shape)
    inverse = element.inverse()
    assert type(inverse) is group
    assert_close((element @ inverse).as_matrix(), identity, tol.value)
    assert_close((inverse @ element).as_matrix(), identity, tol.value)
    assert_close(inverse.inverse().parameters(), element.parameters(), tol.value)
    assert_close(inverse.as_matrix(), np.linalg.inv(np64(element.as_matrix())), tol.value)


def test_associativity_and_matrix_homomorphism(
    group: Any,
    element: Any,
    batch_shape: tuple,
    dtype: Any,
    rng: np.random.Generator,
    tol: Tolerance,
) -> None:
    y = group.exp(sample_tangent(rng, group, "uniform", batch_shape, dtype))
    z = group.exp(sample_tangent(rng, group, "uniform", batch_shape, dtype))
    assert_same_element((element @ y) @ z, element @ (y @ z), tol.value)
    assert_close(
        (element @ y).as_matrix(), np64(element.as_matrix()) @ np64(y.as_matrix()), tol.value
    )
    assert_same_element((element @ y).inverse(), y.inverse() @ element.inverse(), tol.value)


# ---------------------------------------------------------------------------------------------
# Round trips
# ---------------------------------------------------------------------------------------------


def test_exp_log_round_trips(
    group: Any, xi: jax.Array, element: Any, regime: str, tol: Tolerance
) -> None:
    assert type(element) is group
    assert element.batch_axes == xi.shape[:-1]
    assert element.dtype == xi.dtype
    log = element.log()
    assert log.dtype == xi.dtype
    assert_log_of_exp(log, xi, regime, tol.value)
    assert_same_element(group.exp(log), element, tol.value)


def test_from_matrix_as_matrix(
    group: Any, element: Any, batch_shape: tuple, tol: Tolerance
) -> None:
    matrix = element.as_matrix()
    chex.assert_shape(matrix, (*batch_shape, group.matrix_dim, group.matrix_dim))
    m = np64(matrix)
    rotation = m[..., :3, :3]
    assert_close(np.swapaxes(rotation, -1, -2) @ rotation, eye_batch(3, batch_shape), tol.value)
    assert_close(np.linalg.det(rotation), np.ones(batch_shape), tol.value)
    if group is gs.SE3:
        assert_close(m[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (*batch_shape, 4)), 0.0)
    back = group.from_matrix(matrix)
    assert_same_element(back, element, tol.value)
    # from_matrix picks the canonical quaternion sign w >= 0.
    assert np.all(np64(back.parameters())[..., 0] >= 0.0)


def test_quaternion_round_trips(group: Any, element: Any, tol: Tolerance) -> None:
    wxyz, xyzw = np64(element.as_quaternion_wxyz()), element.as_quaternion_xyzw()
    params = np64(element.parameters())
    assert_close(xyzw, np.roll(wxyz, -1, axis=-1), 0.0)
    assert_close(np.linalg.norm(wxyz, axis=-1), np.ones(element.batch_axes), tol.value)
    assert_close(params[..., :4], wxyz, 0.0)
    if group is gs.SO3:
        assert_close(
            group.from_quaternion_wxyz(element.as_quaternion_wxyz()).parameters(), params, tol.value
        )
        assert_close(group.from_quaternion_xyzw(xyzw).parameters(), params, tol.value)
        return
    t = element.translation()
    assert_close(params[..., 4:], t, 0.0)
    assert_close(
        group.from_quaternion_wxyz(element.as_quaternion_wxyz(), t).parameters(), params, tol.value
    )
    assert_close(group.from_quaternion_xyzw(xyzw, t).parameters(), params, tol.value)
    assert_close(group.from_parameters(element.parameters()).parameters(), params, tol.value)
    assert_close(group.from_rotation_translation(element.rotation(), t).parameters(), params, 0.0)


def test_rpy_of_element_rebuilds_it(group: Any, element: Any, tol: Tolerance) -> None:
    """``from_rpy(*X.as_rpy()) == X`` for the rotations of every regime."""
    rpy = element.as_rpy()
    assert isinstance(rpy, gs.RollPitchYaw)
    for angle in rpy:
        chex.assert_shape(angle, element.batch_axes)
    if group is gs.SO3:
        rebuilt = group.from_rpy(*rpy)
    else:
        rebuilt = group.from_rpy(*rpy, translation=element.translation())
    assert_same_element(rebuilt, element, tol.value)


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
# Points, hat/vee
# ---------------------------------------------------------------------------------------------


def test_action_on_points(
    group: Any,
    element: Any,
    batch_shape: tuple,
    dtype: Any,
    rng: np.random.Generator,
    tol: Tolerance,
) -> None:
    points = sample_points(rng, batch_shape, dtype)
    moved = element @ points
    chex.assert_shape(moved, (*batch_shape, 3))
    assert moved.dtype == dtype
    assert_close(moved, element.apply(points), 0.0)
    m = np64(element.as_matrix())
    expected = matvec(m[..., :3, :3], points)
    if group is gs.SE3:
        expected = expected + m[..., :3, 3]
        assert_close(element.translation(), m[..., :3, 3], 0.0)
        assert_close(element.rotation() @ points, matvec(m[..., :3, :3], points), tol.value)
    assert_close(moved, expected, tol.value)
    assert_close(element.inverse() @ moved, points, tol.value)


def test_hat_vee(group: Any, xi: jax.Array, tol: Tolerance) -> None:
    hat = group.hat(xi)
    n = group.matrix_dim
    chex.assert_shape(hat, (*xi.shape[:-1], n, n))
    assert_close(group.vee(hat), xi, 0.0)
    h, x = np64(hat), np64(xi)
    assert_close(h[..., :3, :3], -np.swapaxes(h[..., :3, :3], -1, -2), 0.0)
    v = np.broadcast_to([0.3, -0.7, 0.2], (*xi.shape[:-1], 3))
    assert_close(matvec(h[..., :3, :3], v), np.cross(x[..., -3:], v), tol.value)
    if group is gs.SE3:
        assert_close(h[..., :3, 3], x[..., :3], 0.0)
        assert_close(h[..., 3, :], np.zeros((*xi.shape[:-1], 4)), 0.0)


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


# ---------------------------------------------------------------------------------------------
# Constructors: RPY / Euler (KDL), axis-angle, sampling, normalisation
# ---------------------------------------------------------------------------------------------


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def kdl_rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """KDL ``Rotation::RPY(roll, pitch, yaw)``: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def kdl_get_rpy(m: np.ndarray) -> tuple[float, float, float]:
    """KDL ``Rotation::GetRPY`` transcribed (frames.cpp, epsilon 1e-12)."""
    pitch = np.arctan2(-m[2, 0], np.sqrt(m[0, 0] ** 2 + m[1, 0] ** 2))
    if abs(pitch) > np.pi / 2 - 1e-12:
        return 0.0, pitch, np.arctan2(-m[0, 1], m[1, 1])
    return np.arctan2(m[2, 1], m[2, 2]), pitch, np.arctan2(m[1, 0], m[0, 0])


def _rpy_samples(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, yaw in ``(-pi, pi)``, pitch at least ``GIMBAL_MARGIN`` from ``+-pi/2``."""
    edge = np.pi - GIMBAL_MARGIN
    return (
        rng.uniform(-edge, edge, FLAT_BATCH),
        rng.uniform(-np.pi / 2 + GIMBAL_MARGIN, np.pi / 2 - GIMBAL_MARGIN, FLAT_BATCH),
        rng.uniform(-edge, edge, FLAT_BATCH),
    )


def test_kdl_rpy_and_euler_zyx_formulas(
    dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    roll, pitch, yaw = _rpy_samples(rng)
    expected = np.stack(
        [kdl_rpy_matrix(*a) for a in zip(roll.flat, pitch.flat, yaw.flat, strict=True)]
    )
    expected = expected.reshape(*FLAT_BATCH, 3, 3)
    r, p, y = (jnp.asarray(a, dtype) for a in (roll, pitch, yaw))
    x = gs.SO3.from_rpy(r, p, y)
    assert_close(x.as_matrix(), expected, tol.value)
    assert_close(gs.SO3.from_euler_zyx(y, p, r).as_matrix(), expected, tol.value)
    t = sample_points(rng, FLAT_BATCH, dtype)
    pose = np64(gs.SE3.from_rpy(r, p, y, translation=t).as_matrix())
    assert_close(pose[..., :3, :3], expected, tol.value)
    assert_close(pose[..., :3, 3], t, 0.0)
    assert_close(gs.SE3.from_euler_zyx(y, p, r, translation=t).as_matrix(), pose, tol.value)
    # Single axes (roll, pitch, yaw by 0.7 then by -0.7), and one value checked by hand:
    # RPY(pi/2, 0, 0) takes y to z.
    angles = np.concatenate([0.7 * np.eye(3), -0.7 * np.eye(3)]).reshape(*FLAT_BATCH, 3)
    single = gs.SO3.from_rpy(*(jnp.asarray(angles[..., i], dtype) for i in range(3)))
    expected_single = np.stack([f(a) for a in (0.7, -0.7) for f in (rot_x, rot_y, rot_z)])
    assert_close(single.as_matrix(), expected_single.reshape(*FLAT_BATCH, 3, 3), tol.value)
    quarter = gs.SO3.from_rpy(np.pi / 2, 0.0, 0.0)
    assert_close(quarter @ np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), tol.value)
    # Back to angles: KDL's GetRPY, which away from gimbal lock gives the angles back.
    got = x.as_rpy()
    kdl = np.array([kdl_get_rpy(m) for m in expected.reshape(-1, 3, 3)]).T.reshape(3, *FLAT_BATCH)
    assert_close(tuple(got), tuple(kdl), tol.value)
    assert_close(tuple(got), (roll, pitch, yaw), tol.value)
    # EulerZYX(z, y, x) is RPY(x, y, z): its angles come back as (roll, pitch, yaw) = (x, y, z).
    assert_close(tuple(gs.SO3.from_euler_zyx(y, p, r).as_rpy()), (roll, pitch, yaw), tol.value)


def test_rpy_angles_broadcast(dtype: Any, tol: Tolerance) -> None:
    roll = jnp.asarray(0.1, dtype)
    pitch = jnp.asarray([[0.3, -0.4]], dtype)
    yaw = jnp.asarray([[[0.5]], [[-0.6]], [[1.2]]], dtype)
    x = gs.SO3.from_rpy(roll, pitch, yaw)
    assert x.batch_axes == (3, 1, 2)
    assert_close(np64(x.as_matrix())[1, 0, 1], kdl_rpy_matrix(0.1, -0.4, -0.6), tol.value)


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["pitch+pi/2", "pitch-pi/2"])
def test_rpy_at_gimbal_lock(
    sign: float, dtype: Any, rng: np.random.Generator, tol: Tolerance
) -> None:
    """At pitch = +-pi/2 KDL sets roll = 0 and puts the whole turn about z into the yaw."""
    roll, _, yaw = _rpy_samples(rng)
    pitch = np.full(FLAT_BATCH, sign * np.pi / 2)
    x = gs.SO3.from_rpy(*(jnp.asarray(a, dtype) for a in (roll, pitch, yaw)))
    got = x.as_rpy()
    assert_close(got.roll, np.zeros(FLAT_BATCH), 0.0)
    assert_close(got.pitch, pitch, tol.value)
    angles = zip(roll.flat, pitch.flat, yaw.flat, strict=True)
    kdl_yaw = np.array([kdl_get_rpy(kdl_rpy_matrix(*a))[2] for a in angles]).reshape(FLAT_BATCH)
    # The yaw is an angle: compare it on the circle.
    got_yaw = np64(got.yaw)
    assert_close(np.cos(got_yaw), np.cos(kdl_yaw), tol.value)
    assert_close(np.sin(got_yaw), np.sin(kdl_yaw), tol.value)
    assert_same_element(gs.SO3.from_rpy(*got), x, tol.value)


def test_from_axis_angle(dtype: Any, rng: np.random.Generator, tol: Tolerance) -> None:
    axis = rng.normal(size=(*FLAT_BATCH, 3))
    angle = rng.uniform(-np.pi, np.pi, FLAT_BATCH)
    x = gs.SO3.from_axis_angle(jnp.asarray(axis, dtype), jnp.asarray(angle, dtype))
    unit = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    assert_same_element(x, gs.SO3.exp(jnp.asarray(unit * angle[..., None], dtype)), tol.value)
    t = sample_points(rng, FLAT_BATCH, dtype)
    pose = gs.SE3.from_axis_angle(jnp.asarray(axis, dtype), jnp.asarray(angle, dtype), t)
    assert_close(pose.rotation().parameters(), x.parameters(), 0.0)
    assert_close(pose.translation(), t, 0.0)


def test_sample_uniform(dtype: Any, key: jax.Array, tol: Tolerance) -> None:
    n = 400
    pose = gs.SE3.sample_uniform(key, (n,), dtype)
    assert type(pose) is gs.SE3
    assert pose.batch_axes == (n,)
    assert pose.dtype == dtype
    params = np64(pose.parameters())
    assert_close(gs.SE3.sample_uniform(key, (n,), dtype).parameters(), params, 0.0)
    other = gs.SE3.sample_uniform(jax.random.split(key)[0], (n,), dtype)
    assert not np.allclose(np64(other.parameters()), params)
    assert np.all(np.abs(params[:, 4:]) <= 1.0)
    rotation = gs.SO3.sample_uniform(key, (n,), dtype)
    assert type(rotation) is gs.SO3
    assert rotation.batch_axes == (n,)
    assert rotation.dtype == dtype
    for q in (params[:, :4], np64(rotation.parameters())):
        assert_close(np.linalg.norm(q, axis=-1), np.ones(n), tol.value)
        # Haar measure: E[R] = 0, each entry of variance 1/3: allow six standard errors. The
        # matrices are NumPy's (scipy's Rotation takes xyzw).
        matrix = Rotation.from_quat(np.roll(q, -1, axis=-1)).as_matrix()
        mean = matrix.mean(axis=0)
        assert np.abs(mean).max() < 6.0 / np.sqrt(3.0 * n), mean


def test_normalize(group: Any, element: Any, tol: Tolerance) -> None:
    (parameters,), treedef = jax.tree_util.tree_flatten(element)  # one leaf: wxyz[_xyz]
    scale = 1.0 + 100 * tol.value  # Stretch the quaternion (the first four parameters) only.
    stretched = jax.tree_util.tree_unflatten(treedef, [parameters.at[..., :4].multiply(scale)])
    fixed = stretched.normalize()
    assert type(fixed) is group
    wxyz = np64(fixed.as_quaternion_wxyz())
    assert_close(np.linalg.norm(wxyz, axis=-1), np.ones(element.batch_axes), tol.value)
    assert_close(fixed.parameters(), element.parameters(), tol.value)


# ---------------------------------------------------------------------------------------------
# Edge cases: NaN-free values and gradients, the small-angle series
# ---------------------------------------------------------------------------------------------

EDGE_AXES = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, 1, 0], [0.3, -0.2, 0.9]], float
)
EDGE_AXES /= np.linalg.norm(EDGE_AXES, axis=-1, keepdims=True)
"""The coordinate axes, diagonals (ties between the pivots of ``from_matrix``), a generic one."""
EDGE_ANGLES = {
    "identity": np.zeros(6),
    "near_identity": np.array([1e-12, 1e-9, 1e-7, 1e-6, 1e-4, 1e-3]),
    "pi": np.full(6, np.pi),
    "near_pi": np.pi - np.array([1e-9, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3]),
}
"""One angle per edge axis: each point is a batch of ``FLAT_BATCH`` rows."""
EDGE_TRANSLATION = np.array([0.3, -0.5, 0.7])


def edge_tangents(group: Any, point: str, dtype: Any) -> jax.Array:
    """The tangents of an edge point, one row per edge axis, shape ``(*FLAT_BATCH, n)``."""
    omega = EDGE_AXES * EDGE_ANGLES[point][:, None]
    if group is gs.SE3:
        omega = np.concatenate([np.tile(EDGE_TRANSLATION, (len(omega), 1)), omega], axis=-1)
    return jnp.asarray(omega.reshape(*FLAT_BATCH, group.tangent_dim), dtype)


def _weights(shape: tuple[int, ...], dtype: Any) -> jax.Array:
    """Distinct weights in ``[0.5, 1.5]``, so that no symmetry cancels a gradient."""
    return jnp.asarray(np.linspace(0.5, 1.5, math.prod(shape)).reshape(shape), dtype)


@functools.partial(jax.jit, static_argnums=0)
def _edge_gradients(group: Any, xi: jax.Array, x: Any, m: jax.Array) -> dict[str, Any]:
    """``jax.grad`` of ``sum(weights * f(input))`` for exp, log, as_matrix and from_matrix.

    Jitted: one compilation per group and dtype serves every edge point (eager reverse mode
    would compile its many transposed primitives one by one).
    """
    dtype = xi.dtype
    maps: dict[str, tuple[Callable[[Any], jax.Array], Any]] = {
        "exp": (lambda t: group.exp(t).parameters(), xi),
        "log": (lambda y: y.log(), x),
        "as_matrix": (lambda y: y.as_matrix(), x),
        "from_matrix": (lambda a: group.from_matrix(a).parameters(), m),
        "from_matrix.log": (lambda a: group.from_matrix(a).log(), m),
        "log(exp)": (lambda t: group.exp(t).log(), xi),
    }
    out = {}
    for name, (f, arg) in maps.items():
        w = _weights(jax.eval_shape(f, arg).shape, dtype)
        out[name] = jax.grad(lambda a, f=f, w=w: jnp.sum(w * f(a)))(arg)
    return out


@pytest.mark.parametrize("point", list(EDGE_ANGLES))
def test_nan_free_values_and_gradients(group: Any, point: str, dtype: Any, tol: Tolerance) -> None:
    xi = edge_tangents(group, point, dtype)
    x = group.exp(xi)
    m = x.as_matrix()
    if point == "pi":
        # The exact half-turn matrices 2 a a^T - I, not the rounded exp(pi a).
        half_turns = 2.0 * EDGE_AXES[:, :, None] * EDGE_AXES[:, None, :] - np.eye(3)
        m = np64(m)
        m[..., :3, :3] = half_turns.reshape(*FLAT_BATCH, 3, 3)
        m = jnp.asarray(m, dtype)
    from_m = group.from_matrix(m)
    values = {
        "exp": x.parameters(),
        "log": x.log(),
        "as_matrix": m,
        "from_matrix": from_m.parameters(),
        "from_matrix.log": from_m.log(),
        "adjoint": x.adjoint(),
        **{kind: getattr(group, kind)(xi) for kind in JAC_KINDS},
    }
    for name, value in values.items():
        _assert_finite_tree(value, f"{group.__name__}.{name} at {point}")
    gradients = _edge_gradients(group, xi, x, m)
    for name, gradient in gradients.items():
        _assert_finite_tree(gradient, f"gradient of {group.__name__}.{name} at {point}")
    if point in ("identity", "near_identity"):
        # d log(exp(xi)) / d xi = I, so the gradient of w . log(exp(xi)) is w.
        assert_close(gradients["log(exp)"], _weights(xi.shape, dtype), tol.jacobian)
    if point == "identity":
        assert_close(np64(x.as_matrix())[..., :3, :3], eye_batch(3, FLAT_BATCH), 0.0)
        assert_close(values["log"], xi, 0.0)
    if point == "pi":
        # The half turn about a is the quaternion +-(0, a); its log has angle pi along +-a.
        q = np64(values["from_matrix"]).reshape(-1, group.parameters_dim)[:, :4]
        q *= np.where((q[:, 1:] * EDGE_AXES).sum(-1, keepdims=True) < 0, -1.0, 1.0)
        assert_close(q, np.concatenate([np.zeros((len(q), 1)), EDGE_AXES], axis=-1), tol.value)
        omega = np64(values["from_matrix.log"]).reshape(-1, group.tangent_dim)[:, -3:]
        assert_close(np.abs((omega * EDGE_AXES).sum(-1)), np.full(len(omega), np.pi), tol.value)


def _closed_form_translation(theta: float, direction: np.ndarray) -> np.ndarray:
    """``V(omega) @ (1, 0, 0)`` for ``omega = theta * direction``, cancellation-free, float64.

    ``V = I + (1 - cos t)/t² K + (t - sin t)/t³ K²`` with ``K = hat(omega)``, through
    ``(1 - cos t)/t² = sinc(t/2)²/2`` and the series of ``(t - sin t)/t³`` below ``t = 1e-2``.
    """
    v = np.array([1.0, 0.0, 0.0])
    k = theta * np.cross(direction, v)
    kk = theta * np.cross(direction, k)
    a = 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2  # np.sinc(x) is sin(pi x) / (pi x)
    t2 = theta * theta
    b = 1 / 6 - t2 / 120 + t2 * t2 / 5040 if theta < 1e-2 else (theta - np.sin(theta)) / theta**3
    return v + a * k + b * kk


_THRESHOLDS = {
    np.dtype(dt).name: float(np.sqrt(SERIES_THRESHOLD_SQ[np.dtype(dt)]))
    for dt in (np.float32, np.float64)
}
SMALL_ANGLES = {
    **{f"{t:g}": t for t in (1e-9, 1e-6, 1e-4, 1e-3, 1e-2)},
    **{
        f"{name}-threshold{f - 1:+g}": t * f
        for name, t in _THRESHOLDS.items()
        for f in (1 - 1e-3, 1 - 1e-6, 1 + 1e-6, 1 + 1e-3)
    },
}
"""Tiny angles, and angles just below/above each dtype's series threshold (from the library)."""


@pytest.mark.parametrize("theta", list(SMALL_ANGLES.values()), ids=list(SMALL_ANGLES))
@pytest.mark.parametrize("direction", ["z", "oblique"])
def test_se3_exp_small_angle_translation(theta: float, direction: str, x64: None) -> None:
    """Regression: SE3.exp((v=(1,0,0), omega)) translates by V v, not R v nor v, in float32
    as in float64, on both sides of the series threshold of either dtype."""
    d = np.array([0.0, 0.0, 1.0]) if direction == "z" else np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    xi = np.concatenate([[1.0, 0.0, 0.0], theta * d])
    t64 = np64(gs.SE3.exp(jnp.asarray(xi, jnp.float64)).translation())
    x32 = gs.SE3.exp(jnp.asarray(xi, jnp.float32))
    assert x32.dtype == jnp.float32
    t32 = np64(x32.translation())
    expected = _closed_form_translation(theta, d)
    tiny = np.finfo(np.float32).tiny  # Zero components must come out zero.
    err64 = np.abs(t64 - expected) / np.maximum(np.abs(expected), tiny)
    err32 = np.abs(t32 - t64) / np.maximum(np.abs(t64), tiny)
    assert err64.max() <= tolerance(np.float64).series, (t64, expected)
    assert err32.max() <= tolerance(np.float32).series, (t32, t64)
    if direction == "z":
        # The tell-tale of a V = R shortcut: here t_y = (1 - cos t)/t ~ t/2, where R v has sin t.
        y = 2.0 * np.sin(theta / 2) ** 2 / theta
        assert abs(t32[1] - y) <= tolerance(np.float32).series * y, (t32, y, np.sin(theta))


@pytest.mark.parametrize("theta", list(SMALL_ANGLES.values()), ids=list(SMALL_ANGLES))
def test_small_angle_float32_matches_float64(group: Any, theta: float, x64: None) -> None:
    """exp, log and the four Jacobians agree across dtypes around the series thresholds."""
    direction = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    xi = (
        theta * direction
        if group is gs.SO3
        else np.concatenate([[0.4, -0.3, 0.8], theta * direction])
    )
    f32, f64 = tolerance(np.float32), tolerance(np.float64)
    for kind in ("exp", *JAC_KINDS):
        if kind == "exp":
            r32, r64 = (
                group.exp(jnp.asarray(xi, dt)).parameters() for dt in (jnp.float32, jnp.float64)
            )
            tol = f32.series
        else:
            r32, r64 = (
                getattr(group, kind)(jnp.asarray(xi, dt)) for dt in (jnp.float32, jnp.float64)
            )
            tol = f32.value  # A dozen float32 products and sums.
        assert r32.dtype == jnp.float32
        try:
            assert_close(np64(r32), r64, tol)
        except AssertionError as error:
            raise AssertionError(
                f"{group.__name__}.{kind} float32 != float64 at {theta}"
            ) from error
    log32 = np64(group.exp(jnp.asarray(xi, jnp.float32)).log())
    log64 = np64(group.exp(jnp.asarray(xi, jnp.float64)).log())
    assert_close(log64, xi, f64.series)
    assert np.abs(log32 - xi).max() <= f32.series * np.abs(xi).max(), log32 - xi


# ---------------------------------------------------------------------------------------------
# dtypes under x64
# ---------------------------------------------------------------------------------------------


def _float32_constructions() -> dict[str, Callable[[], Any]]:
    f = np.float32
    q = np.array([1.0, 0.0, 0.0, 0.0], f)
    t = np.array([0.1, 0.2, 0.3], f)
    w = np.array([0.3, -0.2, 0.1], f)
    angle = np.float32(0.4)
    return {
        "SO3.identity": lambda: gs.SO3.identity((2,), dtype=f),
        "SE3.identity": lambda: gs.SE3.identity((2,), dtype=f),
        "SO3.exp": lambda: gs.SO3.exp(w),
        "SE3.exp": lambda: gs.SE3.exp(np.concatenate([t, w])),
        "SO3.from_matrix": lambda: gs.SO3.from_matrix(np.eye(3, dtype=f)),
        "SE3.from_matrix": lambda: gs.SE3.from_matrix(np.eye(4, dtype=f)),
        "SO3.from_quaternion_wxyz": lambda: gs.SO3.from_quaternion_wxyz(q),
        "SO3.from_quaternion_xyzw": lambda: gs.SO3.from_quaternion_xyzw(q),
        "SE3.from_quaternion_wxyz": lambda: gs.SE3.from_quaternion_wxyz(q, t),
        "SO3.from_rpy": lambda: gs.SO3.from_rpy(angle, angle, angle),
        "SE3.from_euler_zyx": lambda: gs.SE3.from_euler_zyx(angle, angle, angle, t),
        "SO3.from_axis_angle": lambda: gs.SO3.from_axis_angle(w, angle),
        "SE3.from_rotation_translation": lambda: gs.SE3.from_rotation_translation(gs.SO3.exp(w), t),
        "SE3.from_parameters": lambda: gs.SE3.from_parameters(np.concatenate([q, t])),
        "SE3.from_translation": lambda: gs.SE3.from_translation(t),
        "SO3.sample_uniform": lambda: gs.SO3.sample_uniform(jax.random.key(0), (), f),
        "SE3.sample_uniform": lambda: gs.SE3.sample_uniform(jax.random.key(0), (), f),
    }


@pytest.mark.parametrize("name", list(_float32_constructions()))
def test_float32_stays_float32_under_x64(name: str, x64: None) -> None:
    """With x64 on, float32 inputs give float32 elements, every component of them."""
    x = _float32_constructions()[name]()
    dtypes = sorted({str(jnp.result_type(c)) for c in jax.tree_util.tree_leaves(x)})
    assert dtypes == ["float32"], f"{name} of float32 inputs has components of dtypes {dtypes}"
    assert x.as_matrix().dtype == jnp.float32


# ---------------------------------------------------------------------------------------------
# Bad inputs
# ---------------------------------------------------------------------------------------------


def _matrix_with(m: np.ndarray, index: tuple[int, int], value: float) -> np.ndarray:
    m = np.array(m, float)
    m[index] = value
    return m


def _homogeneous(rotation: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    return m


_SHEAR = np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
_REFLECTION = np.diag([1.0, 1.0, -1.0])
_Z = np.zeros

SHAPE_ERRORS: dict[str, tuple[Callable[[], Any], str]] = {
    "SO3.exp (4,)": (lambda: gs.SO3.exp(_Z(4)), "(*batch, 3)"),
    "SO3.exp (2, 2)": (lambda: gs.SO3.exp(_Z((2, 2))), "(*batch, 3)"),
    "SO3.exp scalar": (lambda: gs.SO3.exp(0.0), "(*batch, 3)"),
    "SE3.exp (2, 3)": (lambda: gs.SE3.exp(_Z((2, 3))), "(*batch, 6)"),
    "SO3.from_matrix (4, 4)": (lambda: gs.SO3.from_matrix(np.eye(4)), "(*batch, 3, 3)"),
    "SO3.from_matrix (3, 4)": (lambda: gs.SO3.from_matrix(np.eye(3, 4)), "(*batch, 3, 3)"),
    "SE3.from_matrix (3, 3)": (lambda: gs.SE3.from_matrix(np.eye(3)), "(*batch, 4, 4)"),
    "SO3.from_quaternion_wxyz (3,)": (lambda: gs.SO3.from_quaternion_wxyz(_Z(3)), "(*batch, 4)"),
    "SO3.from_quaternion_xyzw (2, 5)": (
        lambda: gs.SO3.from_quaternion_xyzw(_Z((2, 5))),
        "(*batch, 4)",
    ),
    "SE3.from_parameters (6,)": (lambda: gs.SE3.from_parameters(_Z(6)), "(*batch, 7)"),
    "SE3.from_rotation_translation t (2,)": (
        lambda: gs.SE3.from_rotation_translation(gs.SO3.identity(), _Z(2)),
        "(*batch, 3)",
    ),
    "SO3.from_axis_angle (2,)": (lambda: gs.SO3.from_axis_angle(np.ones(2), 0.1), "(*batch, 3)"),
    "SO3.apply (2,)": (lambda: gs.SO3.identity().apply(_Z(2)), "(*batch, 3)"),
    "SE3 @ points (4, 2)": (lambda: gs.SE3.identity() @ _Z((4, 2)), "(*batch, 3)"),
    "SO3.right_jacobian (6,)": (lambda: gs.SO3.right_jacobian(_Z(6)), "(*batch, 3)"),
    "SE3.left_jacobian_inverse (3,)": (lambda: gs.SE3.left_jacobian_inverse(_Z(3)), "(*batch, 6)"),
}

VALUE_ERRORS: dict[str, tuple[Callable[[], Any], str]] = {
    # Non-finite values.
    "SO3.from_matrix nan": (
        lambda: gs.SO3.from_matrix(_matrix_with(np.eye(3), (0, 1), np.nan)),
        "must be finite",
    ),
    "SE3.from_matrix inf": (
        lambda: gs.SE3.from_matrix(_matrix_with(np.eye(4), (1, 3), np.inf)),
        "must be finite",
    ),
    "SO3.from_quaternion_wxyz nan": (
        lambda: gs.SO3.from_quaternion_wxyz(np.array([np.nan, 0.0, 0.0, 0.0])),
        "must be finite",
    ),
    "SO3.from_quaternion_xyzw inf": (
        lambda: gs.SO3.from_quaternion_xyzw(np.array([0.0, 0.0, 0.0, np.inf])),
        "must be finite",
    ),
    "SO3.from_rpy nan": (lambda: gs.SO3.from_rpy(np.nan, 0.0, 0.0), "must be finite"),
    "SO3.from_euler_zyx inf": (lambda: gs.SO3.from_euler_zyx(0.0, np.inf, 0.0), "must be finite"),
    "SO3.from_axis_angle nan axis": (
        lambda: gs.SO3.from_axis_angle(np.array([np.nan, 0.0, 1.0]), 0.3),
        "must be finite",
    ),
    "SO3.from_axis_angle inf angle": (
        lambda: gs.SO3.from_axis_angle(np.array([0.0, 0.0, 1.0]), np.inf),
        "must be finite",
    ),
    "SE3.from_rotation_translation nan": (
        lambda: gs.SE3.from_rotation_translation(gs.SO3.identity(), np.array([0.0, np.nan, 0.0])),
        "must be finite",
    ),
    "SE3.from_parameters nan translation": (
        lambda: gs.SE3.from_parameters(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, np.nan])),
        "must be finite",
    ),
    # Not a rotation.
    "SO3.from_matrix scaled": (lambda: gs.SO3.from_matrix(2.0 * np.eye(3)), "not a rotation"),
    "SO3.from_matrix reflection": (lambda: gs.SO3.from_matrix(_REFLECTION), "not a rotation"),
    "SO3.from_matrix shear": (lambda: gs.SO3.from_matrix(_SHEAR), "not a rotation"),
    "SO3.from_matrix zero": (lambda: gs.SO3.from_matrix(np.zeros((3, 3))), "not a rotation"),
    "SO3.from_matrix one bad in a batch": (
        lambda: gs.SO3.from_matrix(np.stack([np.eye(3), rot_x(0.3), _SHEAR])),
        "not a rotation",
    ),
    "SE3.from_matrix reflection": (
        lambda: gs.SE3.from_matrix(_homogeneous(_REFLECTION)),
        "not a rotation",
    ),
    # Not a unit quaternion.
    "SO3.from_quaternion_wxyz norm 2": (
        lambda: gs.SO3.from_quaternion_wxyz(np.array([2.0, 0.0, 0.0, 0.0])),
        "unit norm",
    ),
    "SO3.from_quaternion_wxyz zero": (
        lambda: gs.SO3.from_quaternion_wxyz(np.zeros(4)),
        "unit norm",
    ),
    "SO3.from_quaternion_xyzw one bad in a batch": (
        lambda: gs.SO3.from_quaternion_xyzw(np.array([[0.0, 0.0, 0.0, 1.0], [0.5, 0.5, 0.5, 0.6]])),
        "unit norm",
    ),
    "SE3.from_parameters norm 1.1": (
        lambda: gs.SE3.from_parameters(np.array([1.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
        "unit norm",
    ),
    # A zero axis.
    "SO3.from_axis_angle zero axis": (lambda: gs.SO3.from_axis_angle(np.zeros(3), 0.5), "non-zero"),
    "SE3.from_axis_angle zero axis in a batch": (
        lambda: gs.SE3.from_axis_angle(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]), 0.5),
        "non-zero",
    ),
    # The bottom row of a homogeneous matrix.
    "SE3.from_matrix bottom [0,0,0,2]": (
        lambda: gs.SE3.from_matrix(_matrix_with(np.eye(4), (3, 3), 2.0)),
        "bottom row",
    ),
    "SE3.from_matrix bottom [0,0,1,1]": (
        lambda: gs.SE3.from_matrix(_matrix_with(np.eye(4), (3, 2), 1.0)),
        "bottom row",
    ),
    "SE3.from_matrix bottom [1,0,0,1] in a batch": (
        lambda: gs.SE3.from_matrix(np.stack([np.eye(4), _matrix_with(np.eye(4), (3, 0), 1.0)])),
        "bottom row",
    ),
}


@pytest.mark.parametrize("name", list(SHAPE_ERRORS))
def test_wrong_trailing_shape_raises(name: str) -> None:
    make, expected_shape = SHAPE_ERRORS[name]
    with pytest.raises(ValueError, match=re.escape(f"must have shape {expected_shape}")):
        make()


@pytest.mark.parametrize("name", list(VALUE_ERRORS))
def test_bad_values_raise(name: str) -> None:
    make, message = VALUE_ERRORS[name]
    with pytest.raises(ValueError, match=re.escape(message)):
        make()


def test_round_off_is_not_an_error() -> None:
    """Rounding-level deviations pass the checks: a float32 rotation, a quaternion 1 ulp off."""
    m = np.asarray(gs.SO3.exp(np.array([0.3, -1.2, 2.0], np.float32)).as_matrix())
    assert gs.SO3.from_matrix(m).batch_axes == ()
    q = np.array([1.0 + np.finfo(np.float32).eps, 0.0, 0.0, 0.0], np.float32)
    assert gs.SO3.from_quaternion_wxyz(q).batch_axes == ()


def test_composing_so3_with_se3_raises() -> None:
    r, t = gs.SO3.identity(), gs.SE3.identity()
    with pytest.raises(TypeError, match="cannot compose SO3 with SE3"):
        r @ t
    with pytest.raises(TypeError, match="cannot compose SE3 with SO3"):
        t @ r
    with pytest.raises(TypeError, match="must be an SO3"):
        gs.SE3.from_rotation_translation(t, np.zeros(3))


@pytest.mark.parametrize("order", ["SO3.compose(SE3)", "SE3.compose(SO3)"])
def test_compose_method_rejects_the_other_group(order: str) -> None:
    """``compose`` is public (``@`` calls it) and must refuse a mixed pair, as ``@`` does."""
    r = gs.SO3.exp(np.array([0.1, 0.2, 0.3]))
    t = gs.SE3.exp(np.array([1.0, 2.0, 3.0, 0.3, 0.2, 0.1]))
    a, b = (r, t) if order == "SO3.compose(SE3)" else (t, r)
    try:
        result = a.compose(b)
    except TypeError:
        return
    except Exception as error:  # Any other error is the bug being reported.
        raise AssertionError(
            f"{order} raised {type(error).__name__}: {error}; expected TypeError"
        ) from error
    raise AssertionError(f"{order} returned {result!r}; expected TypeError")


def test_groups_are_immutable_and_built_by_named_constructors() -> None:
    with pytest.raises(TypeError, match="named constructors"):
        gs.SO3()
    x = gs.SE3.identity()
    with pytest.raises(AttributeError, match="immutable"):
        x.foo = 1
    assert (gs.SO3.tangent_dim, gs.SO3.parameters_dim, gs.SO3.matrix_dim) == (3, 4, 3)
    assert (gs.SE3.tangent_dim, gs.SE3.parameters_dim, gs.SE3.matrix_dim) == (6, 7, 4)


def test_se3_storage_pads_its_row_with_a_zero_that_stays_zero() -> None:
    key = jax.random.PRNGKey(3)
    a = gs.SE3.sample_uniform(key, (5,))
    b = gs.SE3.exp(jax.random.normal(key, (5, 6)))
    results = [a @ b, a.inverse(), a.normalize(), gs.SE3.from_matrix(a.as_matrix()), a[1:3]]
    results += [jax.jit(lambda x, y: x @ y)(a, b), jax.vmap(lambda x: x.inverse())(a)]
    for t in results:
        (leaf,) = jax.tree_util.tree_leaves(t)
        assert leaf.shape[-1] == gs.SE3.storage_dim == 8
        np.testing.assert_array_equal(np.asarray(leaf[..., 7]), 0.0)
        assert t.parameters().shape == (*t.batch_axes, 7)
    np.testing.assert_allclose(
        np.asarray(gs.SE3.from_parameters(a.parameters()).parameters()),
        np.asarray(a.parameters()),
        atol=1e-6,
    )
    assert gs.SO3.storage_dim == gs.SO3.parameters_dim == 4


@pytest.mark.parametrize(
    ("build", "shape", "batch"),
    [
        (gs.SE3.from_matrix, (5, 4, 4), (5,)),
        (gs.SE3.from_parameters, (2, 3, 7), (2, 3)),
        (gs.SE3.exp, (6,), ()),
        (gs.SO3.from_matrix, (4, 3, 3), (4,)),
        (gs.SO3.from_quaternion_wxyz, (4,), ()),
        (gs.SO3.exp, (7, 3), (7,)),
    ],
)
def test_constructors_take_shape_structs_and_build_elements_without_numbers(
    build: Callable[..., Any], shape: tuple[int, ...], batch: tuple[int, ...]
) -> None:
    element = build(jax.ShapeDtypeStruct(shape, jnp.float32))
    assert element.batch_axes == batch and element.dtype == jnp.float32
    (leaf,) = jax.tree_util.tree_leaves(element)
    assert isinstance(leaf, jax.ShapeDtypeStruct)
    with pytest.raises(ValueError, match="shape"):
        build(jax.ShapeDtypeStruct((*shape[:-1], shape[-1] + 1), jnp.float32))


def test_so3_rotation_is_itself_and_its_translation_zero() -> None:
    r = gs.SO3.sample_uniform(jax.random.PRNGKey(4), (2, 3))
    assert r.rotation() is r
    np.testing.assert_array_equal(np.asarray(r.translation()), np.zeros((2, 3, 3)))
    t = gs.SE3.from_rotation_translation(r, r.translation())
    np.testing.assert_allclose(np.asarray(t.rotation().as_matrix()), np.asarray(r.as_matrix()))
