"""Group axioms and round trips: identity, inverse, associativity, the matrix
homomorphism, exp/log, matrix and quaternion round trips, the action on points, hat/vee.

The grid, samplers and fixtures are shared through ``lie_cases.py`` (see its docstring).
"""

from typing import Any

import chex
import jax
import numpy as np
from _tolerances import Tolerance, tolerance
from lie_cases import (
    REGIMES,
    assert_close,
    assert_log_of_exp,
    assert_same_element,
    eye_batch,
    matvec,
    np64,
    on_backend,
    sample_points,
    sample_tangent,
    sample_tangent64,
)

import geosem_jax as gs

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
# Both backends: the group laws on JAX arrays and on CasADi DM / SX values
# ---------------------------------------------------------------------------------------------


def _group_laws(group: Any, xi: Any, eta: Any, p: Any) -> dict[str, Any]:
    x, y = group.exp(xi), group.exp(eta)
    identity = group.exp(0.0 * xi)
    return {
        "X": x.as_matrix(),
        "Y": y.as_matrix(),
        "XY": (x @ y).as_matrix(),
        "IX": (identity @ x).as_matrix(),
        "X Xinv": (x @ x.inverse()).as_matrix(),
        "exp(log X)": group.exp(x.log()).as_matrix(),
        "X p": x @ p,
        "X exp(eta)": (x @ group.exp(eta)).as_matrix(),
        "exp(Ad eta) X": (group.exp(x.adjoint() @ eta) @ x).as_matrix(),
        "vee(hat(xi))": group.vee(group.hat(xi)),
        "log X": x.log(),
    }


def test_group_laws_on_every_backend(group: Any, backend: str, rng: np.random.Generator) -> None:
    tol = tolerance(np.float64).value
    for regime in REGIMES:
        xi, eta = sample_tangent64(rng, group, regime, (2,))
        p = rng.normal(size=3)
        out = on_backend(backend, lambda a, b, q: _group_laws(group, a, b, q), xi, eta, p)
        n = group.matrix_dim
        np.testing.assert_allclose(out["XY"], out["X"] @ out["Y"], atol=tol)
        np.testing.assert_allclose(out["IX"], out["X"], atol=tol)
        np.testing.assert_allclose(out["X Xinv"], np.eye(n), atol=tol)
        np.testing.assert_allclose(out["exp(log X)"], out["X"], atol=tol)
        np.testing.assert_allclose(
            out["X p"], out["X"][:3, :3] @ p + out["X"][:3, n - 1] * (n == 4), atol=tol
        )
        np.testing.assert_allclose(out["X exp(eta)"], out["exp(Ad eta) X"], atol=tol)
        np.testing.assert_allclose(out["vee(hat(xi))"], xi, atol=tol)
        # The backends agree with each other (CasADi against the JAX reference).
        reference = on_backend("jax", lambda a, b, q: _group_laws(group, a, b, q), xi, eta, p)
        for key, value in out.items():
            np.testing.assert_allclose(value, reference[key], atol=tol, err_msg=key)
