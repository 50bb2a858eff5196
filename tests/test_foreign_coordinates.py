"""The paper's §7: Poses and Orientations over foreign coordinates, one suite for every type.

The relation tests that apply to poses and orientations (``test_relations.py``), run over
this library's ``SE3``/``SO3``, jaxlie's ``SE3``/``SO3`` and NumPy matrices: the same semantic
checks with the same messages, results in the input's own type, and numbers checked against
NumPy's matrix algebra on the foreign matrices themselves.
"""

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import jaxlie
import numpy as np
import pytest
from _tolerances import tolerance

import geosem_jax as gs
from geosem_jax import interop

TOL = tolerance(np.float64).value
POSE = gs.PoseCoordinatesSemantics
ORIENTATION = gs.OrientationCoordinatesSemantics
A_B = ("a", "a", "A", "b", "b", "B", "b")
B_C = ("b", "b", "B", "c", "c", "C", "c")


@pytest.fixture(autouse=True)
def _x64():
    with jax.enable_x64(True):
        yield


@dataclass(frozen=True)
class Coordinates:
    """One coordinate type: how to make its poses/rotations and read their matrices."""

    name: str
    transform: Callable[[gs.SE3], Any]
    rotation: Callable[[gs.SO3], Any]
    matrix: Callable[[Any], np.ndarray]
    transform_type: type
    rotation_type: type


def _jaxlie_matrix(x: Any) -> np.ndarray:
    return np.asarray(x.as_matrix())


TYPES = [
    Coordinates(
        "SE3", lambda T: T, lambda R: R, lambda x: np.asarray(x.as_matrix()), gs.SE3, gs.SO3
    ),
    Coordinates(
        "jaxlie", interop.to_jaxlie, interop.to_jaxlie, _jaxlie_matrix, jaxlie.SE3, jaxlie.SO3
    ),
    Coordinates(
        "numpy",
        lambda T: np.asarray(T.as_matrix()),
        lambda R: np.asarray(R.as_matrix()),
        np.asarray,
        np.ndarray,
        np.ndarray,
    ),
]


@pytest.fixture(params=TYPES, ids=lambda t: t.name)
def coords(request: pytest.FixtureRequest) -> Coordinates:
    return request.param


def _pose(c: Coordinates, labels: tuple[str, ...], key: int, batch: tuple[int, ...] = ()) -> Any:
    return gs.Pose(
        POSE(*labels), c.transform(gs.SE3.sample_uniform(jax.random.PRNGKey(key), batch))
    )


def _orientation(c: Coordinates, labels: tuple[str, ...], key: int) -> gs.Orientation:
    R = gs.SO3.sample_uniform(jax.random.PRNGKey(key))
    return gs.Orientation(ORIENTATION(*labels), c.rotation(R))


def _close(a: Any, b: Any) -> None:
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), atol=TOL, rtol=TOL)


def _message(fn: Callable[..., Any], *args: Any) -> str:
    with pytest.raises(gs.SemanticError) as info:
        fn(*args)
    return str(info.value)


@pytest.mark.parametrize("batch", [(), (4,)], ids=str)
def test_compose_picks_the_order_and_returns_the_foreign_type(
    coords: Coordinates, batch: tuple[int, ...]
) -> None:
    a_b, b_c = _pose(coords, A_B, 0, batch), _pose(coords, B_C, 1, batch)
    expected = coords.matrix(b_c.coordinates) @ coords.matrix(a_b.coordinates)
    for result in (gs.compose(a_b, b_c), gs.compose(b_c, a_b), b_c @ a_b):
        assert isinstance(result.coordinates, coords.transform_type)
        assert str(result.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
        assert result.batch_axes == batch
        _close(coords.matrix(result.coordinates), expected)


def test_the_same_semantic_errors_with_the_same_messages(coords: Coordinates) -> None:
    native = TYPES[0]
    b_a = ("b", "b", "B", "a", "a", "A", "a")
    for make in (
        lambda c: _pose(c, A_B, 0) @ _pose(c, B_C, 1),  # strict order
        lambda c: gs.compose(_pose(c, A_B, 0), _pose(c, b_a, 1)),  # ambiguous
        lambda c: gs.compose(_pose(c, A_B, 0), _pose(c, A_B, 1)),  # nothing chains
        lambda c: gs.expect(_pose(c, A_B, 0), POSE(*B_C)),
    ):
        assert _message(make, coords) == _message(make, native)
    with pytest.raises(gs.SemanticError, match="same frame"):
        gs.Pose(POSE("a", "x", "A", "b", "b", "B", "b"), coords.transform(gs.SE3.identity()))
    with pytest.raises(gs.SemanticError):
        gs.Pose(POSE("a", "a", "A", "b", "b", "B", "r"), coords.transform(gs.SE3.identity()))
    with pytest.raises(gs.SemanticError):
        gs.Orientation(ORIENTATION("a", "A", "b", "B", "r"), coords.rotation(gs.SO3.identity()))


def test_inverse_is_expressed_in_the_new_reference_frame(coords: Coordinates) -> None:
    a_b = _pose(coords, A_B, 0, (3,))
    inv = a_b.inverse()
    assert str(inv.semantics) == "Pose((b,[b])|B,(a,[a])|A,[a])"
    assert isinstance(inv.coordinates, coords.transform_type)
    _close(coords.matrix(inv.coordinates), np.linalg.inv(coords.matrix(a_b.coordinates)))
    r = _orientation(coords, ("a", "A", "b", "B", "b"), 2)
    _close(coords.matrix(r.inverse().coordinates), coords.matrix(r.coordinates).T)
    _close(coords.matrix(gs.inverse(r).coordinates), coords.matrix(r.coordinates).T)


def test_orientations_compose_in_matrix_order(coords: Coordinates) -> None:
    a_b = _orientation(coords, ("a", "A", "b", "B", "b"), 0)
    b_c = _orientation(coords, ("b", "B", "c", "C", "c"), 1)
    result = gs.compose(a_b, b_c)
    assert str(result.semantics) == "Orientation([a]|A,[c]|C,[c])"
    assert isinstance(result.coordinates, coords.rotation_type)
    _close(
        coords.matrix(result.coordinates),
        coords.matrix(b_c.coordinates) @ coords.matrix(a_b.coordinates),
    )


def test_change_coordinate_frame_with_a_foreign_orientation(coords: Coordinates) -> None:
    r_s = _orientation(coords, ("r", "R", "s", "S", "s"), 3)
    R = coords.matrix(r_s.coordinates)
    v = np.array([0.3, -1.0, 2.0])
    xi = np.array([0.3, -1.0, 2.0, 0.5, 0.1, -0.7])
    w = gs.AngularVelocity(gs.AngularVelocityCoordinatesSemantics("C", "D", "r"), v)
    t = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), xi)
    w_s, t_s = w.change_coordinate_frame(r_s), t.change_coordinate_frame(r_s)
    assert str(w_s.semantics) == "AngularVelocity(C,D,[s])"
    _close(w_s.coordinates, R @ v)
    _close(t_s.coordinates, np.concatenate([R @ xi[:3], R @ xi[3:]]))
    wrong = _orientation(coords, ("q", "R", "s", "S", "s"), 3)
    assert _message(lambda: w.change_coordinate_frame(wrong)) == _message(
        lambda: w.change_coordinate_frame(_orientation(TYPES[0], ("q", "R", "s", "S", "s"), 3))
    )


def test_pose_parts_and_pose_from_parts(coords: Coordinates) -> None:
    a_b = _pose(coords, A_B, 4)
    T = coords.matrix(a_b.coordinates)
    position, orientation = a_b.position(), a_b.orientation()
    assert str(position.semantics) == "Position(a|A,b|B,[b])"
    assert isinstance(orientation.coordinates, coords.rotation_type)
    _close(position.coordinates, T[:3, 3])
    _close(coords.matrix(orientation.coordinates), T[:3, :3])
    rebuilt = gs.Pose.from_position_orientation(position, orientation)
    assert rebuilt.semantics == a_b.semantics
    assert isinstance(rebuilt.coordinates, coords.transform_type)
    _close(coords.matrix(rebuilt.coordinates), T)


def test_indexing_and_printing(coords: Coordinates) -> None:
    a_b = _pose(coords, A_B, 5, (2, 3))
    assert a_b.batch_axes == (2, 3) and len(a_b) == 2
    matrices = coords.matrix(a_b.coordinates)  # (2, 3, 4, 4)
    for index, expected in (
        (1, matrices[1]),
        ((1, 2), matrices[1, 2]),
        ((slice(None), 0), matrices[:, 0]),
        ((Ellipsis, 1), matrices[:, 1]),
    ):
        item = a_b[index]
        assert item.semantics == a_b.semantics
        assert isinstance(item.coordinates, coords.transform_type)
        _close(coords.matrix(item.coordinates), expected)
    native = gs.Pose(POSE(*A_B), gs.SE3.sample_uniform(jax.random.PRNGKey(5)))
    assert str(gs.Pose(POSE(*A_B), coords.transform(native.coordinates))) == str(native)
    with pytest.raises(IndexError):
        _pose(coords, A_B, 0)[0]


def test_the_papers_scene_over_every_type(coords: Coordinates) -> None:
    scene = gs.examples_data

    def convert(pose: gs.Pose) -> gs.Pose:
        return gs.Pose(pose.semantics, coords.transform(pose.coordinates))

    o1_b, o2_e, o2_o1 = (convert(p()) for p in (scene.pose_o1_b, scene.pose_o2_e, scene.pose_o2_o1))
    e_b = gs.compose(gs.compose(o2_o1, o2_e.inverse()), o1_b)
    assert isinstance(e_b.coordinates, coords.transform_type)
    assert str(e_b) == str(scene.pose_e_b())
    _close(coords.matrix(e_b.coordinates), scene.pose_e_b().coordinates.as_matrix())


def test_warn_and_off_modes_let_the_computation_go_on(coords: Coordinates) -> None:
    a_b, b_c = _pose(coords, A_B, 0), _pose(coords, B_C, 1)
    with gs.checks("warn"), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = a_b @ b_c
    assert any(issubclass(w.category, gs.SemanticWarning) for w in caught)
    assert isinstance(result.coordinates, coords.transform_type)
    _close(
        coords.matrix(result.coordinates),
        coords.matrix(a_b.coordinates) @ coords.matrix(b_c.coordinates),
    )


def test_jaxlie_relations_pass_through_jit_vmap_and_check_with_their_labels() -> None:
    c = TYPES[1]
    a_b, b_c = _pose(c, A_B, 0, (5,)), _pose(c, B_C, 1, (5,))
    eager = gs.compose(a_b, b_c)
    jitted = jax.jit(gs.compose)(a_b, b_c)
    assert jitted.semantics == eager.semantics and isinstance(jitted.coordinates, jaxlie.SE3)
    _close(jitted.coordinates.as_matrix(), eager.coordinates.as_matrix())
    mapped = jax.vmap(gs.compose)(a_b, b_c)
    _close(mapped.coordinates.as_matrix(), eager.coordinates.as_matrix())
    with pytest.raises(gs.SemanticError):
        jax.jit(lambda x, y: x @ y)(a_b, b_c)
    # ... and programs over them are checked without numbers (use cases 2 and 3).
    abstract = jaxlie.SE3(jax.ShapeDtypeStruct((5, 7), jnp.float64))
    x, y = gs.Pose(POSE(*A_B), abstract), gs.Pose(POSE(*B_C), abstract)
    verdict = gs.check(gs.compose, x, y)
    assert verdict.ok and str(verdict.output.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
    assert isinstance(verdict.output.coordinates, jaxlie.SE3)
    assert not gs.check(lambda p, q: p @ q, x, y).ok


def test_bad_foreign_coordinates_are_named() -> None:
    with pytest.raises(ValueError, match="not a rotation"):
        gs.Pose(POSE(*A_B), np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="bottom row"):
        gs.Pose(POSE(*A_B), np.vstack([np.eye(4)[:3], [[1.0, 0.0, 0.0, 1.0]]]))
    with pytest.raises(ValueError, match=r"\(\*batch, 4, 4\)"):
        gs.Pose(POSE(*A_B), np.eye(3))
    with pytest.raises(ValueError, match=r"\(\*batch, 3, 3\)"):
        gs.Orientation(ORIENTATION("a", "A", "b", "B", "b"), np.eye(4))
    with pytest.raises(ValueError, match="unit norm"):
        gs.Pose(POSE(*A_B), jaxlie.SE3(jnp.array([2.0, 0, 0, 0, 0, 0, 0])))
    with pytest.raises(TypeError, match="must be an SE3"):
        gs.Pose(POSE(*A_B), jaxlie.SO3.identity())
    with pytest.raises(TypeError, match="SE3"):
        gs.Pose(POSE(*A_B), jnp.eye(4))  # JAX arrays stay refused: SE3 is the JAX type
    numpy_pose, jaxlie_pose = _pose(TYPES[2], A_B, 0), _pose(TYPES[1], B_C, 1)
    with pytest.raises(TypeError, match="cannot compose"):
        gs.compose(numpy_pose, jaxlie_pose)
    with pytest.raises(TypeError, match="do not pass through jax transformations"):
        jax.jit(lambda p: p.inverse())(numpy_pose)


class _RowMajorPose:
    """A user's own pose type: a 3x4 ``[R | t]`` NumPy matrix in a small class."""

    def __init__(self, rt: np.ndarray) -> None:
        self.rt = rt


class _RowMajorAdapter(interop.TransformAdapter):
    def validate(self, element: Any) -> Any:
        if element.rt.shape != (3, 4):
            raise ValueError(f"a _RowMajorPose holds a (3, 4) matrix, got {element.rt.shape}")
        return element

    def batch_axes(self, element: Any) -> tuple[int, ...]:
        return ()

    def index(self, element: Any, index: Any) -> Any:
        raise IndexError("unbatched")

    def _full(self, a: Any) -> np.ndarray:
        return np.vstack([a.rt, [0.0, 0.0, 0.0, 1.0]])

    def compose(self, a: Any, b: Any) -> Any:
        return _RowMajorPose((self._full(a) @ self._full(b))[:3])

    def inverse(self, a: Any) -> Any:
        return _RowMajorPose(np.linalg.inv(self._full(a))[:3])

    def apply(self, a: Any, points: Any) -> Any:
        return a.rt[:, :3] @ np.asarray(points) + a.rt[:, 3]

    def to_native(self, a: Any) -> Any:
        return gs.SE3.from_matrix(jnp.asarray(self._full(a)))

    def rotation(self, a: Any) -> Any:
        return a.rt[:, :3].copy()

    def translation(self, a: Any) -> Any:
        return a.rt[:, 3].copy()


def test_a_users_own_type_through_register_coordinates() -> None:
    interop.register_coordinates(_RowMajorPose, _RowMajorAdapter())
    T1, T2 = (gs.SE3.sample_uniform(jax.random.PRNGKey(k)) for k in (0, 1))
    a_b = gs.Pose(POSE(*A_B), _RowMajorPose(np.asarray(T1.as_matrix())[:3]))
    b_c = gs.Pose(POSE(*B_C), _RowMajorPose(np.asarray(T2.as_matrix())[:3]))
    a_c = gs.compose(b_c, a_b)
    assert isinstance(a_c.coordinates, _RowMajorPose)
    _close(a_c.coordinates.rt, np.asarray((T2 @ T1).as_matrix())[:3])
    assert str(a_c.inverse().semantics) == "Pose((c,[c])|C,(a,[a])|A,[a])"
    with pytest.raises(gs.SemanticError):
        a_b @ b_c
    with pytest.raises(ValueError, match=r"\(3, 4\)"):
        gs.Pose(POSE(*A_B), _RowMajorPose(np.eye(4)))
    with pytest.raises(TypeError, match="TransformAdapter"):
        interop.register_coordinates(_RowMajorPose, object())  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="own group"):
        interop.register_coordinates(gs.SE3, _RowMajorAdapter())


def test_relations_over_foreign_coordinates_convert_like_any_other(coords: Coordinates) -> None:
    """The interop converters read a Pose/Orientation over foreign coordinates as its SE3/SO3."""
    from scipy.spatial.transform import Rotation

    native = gs.Pose(POSE(*A_B), gs.SE3.sample_uniform(jax.random.PRNGKey(7), (2,)))
    pose = gs.Pose(native.semantics, coords.transform(native.coordinates))
    for ours, theirs in zip(
        interop.to_ros(pose, as_dict=True), interop.to_ros(native, as_dict=True), strict=True
    ):
        assert (ours["header"], ours["child_frame_id"]) == (
            theirs["header"],
            theirs["child_frame_id"],
        )
        for part in ("translation", "rotation"):
            a, b = ours["transform"][part], theirs["transform"][part]
            assert a.keys() == b.keys()
            _close(list(a.values()), list(b.values()))
    _close(interop.to_jaxlie(pose).as_matrix(), native.coordinates.as_matrix())
    _close(
        interop.to_pinocchio(pose, as_="XYZQUAT"),
        interop.to_pinocchio(native, as_="XYZQUAT"),
    )
    orientation = pose.orientation()
    expected = Rotation.from_matrix(np.asarray(native.coordinates.rotation().as_matrix()))
    _close(interop.to_scipy(orientation).as_matrix(), expected.as_matrix())
