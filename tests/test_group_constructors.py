"""Constructors (KDL RPY / EulerZYX, axis-angle, uniform sampling, normalisation) and the
errors for bad input (shapes, values, types).

The grid, samplers and fixtures are shared through ``lie_cases.py`` (see its docstring).
"""

import re
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _tolerances import Tolerance, tolerance
from lie_cases import (
    FLAT_BATCH,
    GIMBAL_MARGIN,
    assert_close,
    assert_same_element,
    np64,
    on_backend,
    sample_points,
    square,
)
from scipy.spatial.transform import Rotation

import geosem_jax as gs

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


def test_rpy_lock_margin_is_kdls_in_float64_and_wider_in_float32(dtype: Any) -> None:
    """Just outside KDL's float64 margin (``pi/2 - 1e-5`` is far above 1e-12) the angles come
    back in float64, to the rounding magnified by ``1 / cos(pitch)``; float32's margin
    (``sqrt(eps)``) holds that pitch locked: roll 0, the turn about z in the yaw."""
    roll, pitch, yaw = 0.3, np.pi / 2 - 1e-5, -0.4
    got = gs.SO3.from_rpy(*(jnp.asarray(a, dtype) for a in (roll, pitch, yaw))).as_rpy()
    if np.dtype(dtype) == np.float64:
        conditioned = tolerance(np.float64).value / np.cos(pitch)
        assert_close(tuple(got), (roll, pitch, yaw), conditioned)
    else:
        assert float(got.roll) == 0.0
        kdl = kdl_get_rpy(kdl_rpy_matrix(roll, np.pi / 2, yaw))
        assert_close(np.cos(np64(got.yaw)), np.cos(kdl[2]), tolerance(np.float32).value)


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


# ---------------------------------------------------------------------------------------------
# Both backends: the constructors on JAX arrays and on CasADi DM / SX values
# ---------------------------------------------------------------------------------------------


def _constructions(group: Any, rpy: Any, matrix: Any, q: Any, axis: Any) -> dict[str, Any]:
    out = {
        "from_rpy": group.from_rpy(rpy[0], rpy[1], rpy[2]).as_matrix(),
        "from_euler_zyx": group.from_euler_zyx(rpy[2], rpy[1], rpy[0]).as_matrix(),
        "from_matrix": group.from_matrix(square(matrix, group.matrix_dim)).as_matrix(),
        "from_quaternion_wxyz": group.from_quaternion_wxyz(q).as_matrix(),
        "from_quaternion_xyzw": group.from_quaternion_xyzw(q).as_matrix(),
        "from_axis_angle": group.from_axis_angle(axis, rpy[0]).as_matrix(),
    }
    if group is gs.SE3:
        rotation = gs.SO3.from_quaternion_wxyz(q)
        out["from_rotation_translation"] = gs.SE3.from_rotation_translation(
            rotation, axis
        ).as_matrix()
    return out


def test_constructors_on_every_backend(group: Any, backend: str, rng: np.random.Generator) -> None:
    tol = tolerance(np.float64).value
    rpy = rng.uniform(-np.pi, np.pi, 3)
    matrix = np.eye(group.matrix_dim)
    matrix[:3, :3] = Rotation.from_euler("xyz", rng.uniform(-3, 3, 3)).as_matrix()
    if group is gs.SE3:
        matrix[:3, 3] = rng.normal(size=3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    axis = rng.normal(size=3)
    inputs = (rpy, matrix.ravel(), q, axis)
    out = on_backend(backend, lambda *a: _constructions(group, *a), *inputs)
    reference = on_backend("jax", lambda *a: _constructions(group, *a), *inputs)
    for key, value in out.items():
        np.testing.assert_allclose(value, reference[key], atol=tol, err_msg=key)
    # And each is the right rotation (scipy), on this backend.
    rotation = out["from_rpy"][:3, :3]
    np.testing.assert_allclose(rotation, Rotation.from_euler("xyz", rpy).as_matrix(), atol=tol)
    np.testing.assert_allclose(out["from_matrix"], matrix, atol=tol)
    expected_q = Rotation.from_quat(np.roll(q, -1)).as_matrix()
    np.testing.assert_allclose(out["from_quaternion_wxyz"][:3, :3], expected_q, atol=tol)
