"""Full relations: coordinates computed with the semantics, through every JAX transform."""

import io
import warnings

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import geosem_jax as gs
from geosem_jax import testing

POSE = gs.PoseCoordinatesSemantics


@pytest.fixture(autouse=True)
def _x64():
    with jax.enable_x64(True):
        yield


def _pose(labels: tuple[str, ...], key: int, batch: tuple[int, ...] = ()) -> gs.Pose:
    return gs.Pose(POSE(*labels), gs.SE3.sample_uniform(jax.random.PRNGKey(key), batch))


A_B = ("a", "a", "A", "b", "b", "B", "b")
B_C = ("b", "b", "B", "c", "c", "C", "c")


def test_compose_picks_the_matrix_order_from_the_semantics() -> None:
    a_b, b_c = _pose(A_B, 0), _pose(B_C, 1)
    expected = b_c.coordinates.as_matrix() @ a_b.coordinates.as_matrix()
    for result in (gs.compose(a_b, b_c), gs.compose(b_c, a_b), b_c @ a_b):
        assert str(result.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
        np.testing.assert_allclose(result.coordinates.as_matrix(), expected, atol=1e-12)


def test_strict_matmul_refuses_the_wrong_order() -> None:
    a_b, b_c = _pose(A_B, 0), _pose(B_C, 1)
    with pytest.raises(gs.SemanticError, match="is NOK since"):
        a_b @ b_c


def test_ambiguous_composition_is_an_error() -> None:
    a_b = _pose(A_B, 0)
    b_a = _pose(("b", "b", "B", "a", "a", "A", "a"), 1)
    with pytest.raises(gs.SemanticError, match="ambiguous"):
        gs.compose(a_b, b_a)


def test_inverse_is_expressed_in_the_new_reference_frame() -> None:
    a_b = _pose(A_B, 0)
    inv = a_b.inverse()
    assert str(inv.semantics) == "Pose((b,[b])|B,(a,[a])|A,[a])"
    np.testing.assert_allclose(
        inv.coordinates.as_matrix(), np.linalg.inv(a_b.coordinates.as_matrix()), atol=1e-12
    )


def test_orientation_and_position_inverse() -> None:
    o = gs.Orientation(
        gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "b"), gs.SO3.from_rpy(0.1, 0.2, 0.3)
    )
    assert str(o.inverse().semantics) == "Orientation([b]|B,[a]|A,[a])"
    p = gs.Position(
        gs.PositionCoordinatesSemantics("e", "C", "f", "D", "r"), jnp.array([1.0, 2.0, 3.0])
    )
    inv = p.inverse()
    assert str(inv.semantics) == "Position(f|D,e|C,[r])"
    np.testing.assert_allclose(inv.coordinates, [-1.0, -2.0, -3.0])


def test_pose_representation_constraints_are_checked_at_construction() -> None:
    with pytest.raises(gs.SemanticError, match="same frame"):
        gs.Pose(POSE("a", "x", "A", "b", "b", "B", "b"), gs.SE3.identity())
    with pytest.raises(gs.SemanticError):
        gs.Pose(POSE("a", "a", "A", "b", "b", "B", "r"), gs.SE3.identity())
    with pytest.raises(gs.SemanticError):
        gs.Orientation(
            gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "r"), gs.SO3.identity()
        )


def test_bad_coordinates_raise_clear_errors() -> None:
    with pytest.raises(TypeError, match="PoseCoordinatesSemantics"):
        gs.Pose(gs.PoseSemantics("a", "a", "A", "b", "b", "B"), gs.SE3.identity())
    with pytest.raises(TypeError, match="SE3"):
        gs.Pose(POSE(*A_B), jnp.eye(4))
    with pytest.raises(ValueError, match=r"\(\*batch, 6\)"):
        gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        gs.Position(
            gs.PositionCoordinatesSemantics("e", "C", "f", "D", "r"), jnp.array([0.0, jnp.nan, 0.0])
        )


def test_change_coordinate_frame_rotates_vectors_and_keeps_the_physics() -> None:
    r_s = gs.Orientation(
        gs.OrientationCoordinatesSemantics("r", "R", "s", "S", "s"), gs.SO3.from_rpy(0.3, -0.2, 1.1)
    )
    xi = jnp.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), xi)
    in_s = twist.change_coordinate_frame(r_s)
    assert str(in_s.semantics) == "Twist(e|C,D,[s])"
    rot = r_s.coordinates.as_matrix()
    np.testing.assert_allclose(
        in_s.coordinates, np.concatenate([rot @ xi[:3], rot @ xi[3:]]), atol=1e-12
    )
    wrench = gs.Wrench(
        gs.WrenchCoordinatesSemantics("e", "C", "D", "r"),
        jnp.array([1.0, -2.0, 0.5, 0.3, 0.2, -0.1]),
    )
    # Power is frame independent.
    np.testing.assert_allclose(
        gs.power(wrench, twist), gs.power(wrench.change_coordinate_frame(r_s), in_s), atol=1e-12
    )
    with pytest.raises(gs.SemanticError):
        in_s.change_coordinate_frame(r_s)  # its frame is now s, not r


def test_change_point_moves_twists_and_wrenches_and_keeps_the_power() -> None:
    frame = "r"
    xi = jnp.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", frame), xi)
    wrench = gs.Wrench(
        gs.WrenchCoordinatesSemantics("e", "C", "D", frame),
        jnp.array([1.0, -2.0, 0.5, 0.3, 0.2, -0.1]),
    )
    p = jnp.array([0.7, -0.1, 0.4])
    f_wrt_e = gs.Position(gs.PositionCoordinatesSemantics("f", "C", "e", "C", frame), p)
    moved = twist.change_point(f_wrt_e)
    assert str(moved.semantics) == "Twist(f|C,D,[r])"
    np.testing.assert_allclose(moved.coordinates[:3], xi[:3] + np.cross(xi[3:], p), atol=1e-12)
    moved_wrench = wrench.change_point(f_wrt_e)
    np.testing.assert_allclose(gs.power(wrench, twist), gs.power(moved_wrench, moved), atol=1e-12)
    with pytest.raises(gs.SemanticError):
        twist.change_point(
            gs.Position(gs.PositionCoordinatesSemantics("f", "C", "g", "C", frame), p)
        )
    with pytest.raises(gs.SemanticError):
        gs.power(moved_wrench, twist)  # different points


def test_integrate_gives_the_exponential_with_the_paper_semantics() -> None:
    xi = jnp.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "e"), xi)
    pose = twist.integrate(0.5)
    assert str(pose.semantics) == "Pose((e,[e])|C,(e,[e])|D,[e])"
    np.testing.assert_allclose(
        pose.coordinates.as_matrix(), gs.SE3.exp(0.5 * xi).as_matrix(), atol=1e-12
    )
    with pytest.raises(gs.SemanticError, match="Coordinate frame of Twist"):
        gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), xi).integrate(1.0)


def test_pose_from_position_and_orientation() -> None:
    p = gs.Position(
        gs.PositionCoordinatesSemantics("a", "A", "b", "B", "b"), jnp.array([1.0, 2.0, 3.0])
    )
    o = gs.Orientation(
        gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "b"), gs.SO3.from_rpy(0.1, 0.2, 0.3)
    )
    pose = gs.Pose.from_position_orientation(p, o)
    assert str(pose.semantics) == "Pose((a,[a])|A,(b,[b])|B,[b])"
    np.testing.assert_allclose(pose.coordinates.translation(), [1.0, 2.0, 3.0])
    wrong = gs.Position(gs.PositionCoordinatesSemantics("a", "X", "b", "B", "b"), jnp.zeros(3))
    with pytest.raises(gs.SemanticError):
        gs.Pose.from_position_orientation(wrong, o)


def test_relations_pass_through_jit_vmap_grad_scan_and_cond_with_their_labels() -> None:
    a_b, b_c = _pose(A_B, 0, (5,)), _pose(B_C, 1, (5,))
    jitted = jax.jit(gs.compose)(a_b, b_c)
    eager = gs.compose(a_b, b_c)
    assert jitted.semantics == eager.semantics
    chex.assert_trees_all_close(jitted.coordinates, eager.coordinates, atol=1e-12)

    vmapped = jax.vmap(gs.compose)(a_b, b_c)
    assert vmapped.semantics == eager.semantics
    chex.assert_trees_all_close(vmapped.coordinates, eager.coordinates, atol=1e-12)

    def cost(x: gs.Pose) -> jax.Array:
        return jnp.sum(gs.compose(x, b_c[0]).coordinates.translation() ** 2)

    grad = jax.grad(cost)(a_b[0])
    assert isinstance(grad, gs.Pose) and grad.semantics == a_b.semantics

    def step(carry: gs.Pose, x: gs.Pose) -> tuple[gs.Pose, None]:
        return gs.compose(carry, x), None

    motions = _pose(("b", "b", "B", "b", "b", "B", "b"), 2, (5,))
    final, _ = jax.lax.scan(step, a_b[0], motions)
    assert final.semantics == a_b.semantics
    expected = a_b[0].coordinates
    for i in range(5):
        expected = motions.coordinates[i] @ expected
    chex.assert_trees_all_close(final.coordinates, expected, atol=1e-12)
    chosen = jax.lax.cond(True, lambda: a_b[0], lambda: a_b[1])
    assert chosen.semantics == a_b.semantics


def test_semantic_errors_surface_under_every_transform() -> None:
    a_b = _pose(A_B, 0, (3,))
    wrong = _pose(("x", "x", "X", "y", "y", "Y", "y"), 1, (3,))
    for transform in (lambda f: f, jax.jit, jax.vmap):
        with pytest.raises(gs.SemanticError, match="is NOK since"):
            transform(gs.compose)(a_b, wrong)
    with pytest.raises(gs.SemanticError):
        jax.grad(lambda x: gs.compose(x, wrong[0]).coordinates.translation().sum())(a_b[0])


def test_indexing_and_slicing_keep_the_semantics() -> None:
    batch = _pose(A_B, 0, (4, 2))
    assert batch[1].semantics == batch.semantics and batch[1].batch_axes == (2,)
    assert batch[1:3, 0].batch_axes == (2,)
    twists = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros((4, 6)))
    assert twists[2].batch_axes == () and twists[2].semantics == twists.semantics
    assert len(twists) == 4


def test_warn_and_off_modes_let_the_computation_go_on() -> None:
    a_b = _pose(A_B, 0)
    wrong = _pose(("x", "x", "X", "y", "y", "Y", "y"), 1)
    with gs.checks("warn"), pytest.warns(gs.SemanticWarning, match="is NOK since"):
        result = gs.compose(a_b, wrong)
    np.testing.assert_allclose(
        result.coordinates.as_matrix(),
        a_b.coordinates.as_matrix() @ wrong.coordinates.as_matrix(),
        atol=1e-12,
    )
    with gs.checks("off"), warnings.catch_warnings():
        warnings.simplefilter("error")
        gs.compose(a_b, wrong)
        gs.Pose(POSE("a", "x", "A", "b", "b", "B", "b"), gs.SE3.identity())


def test_expect_names_each_differing_label() -> None:
    pose = _pose(A_B, 0)
    assert gs.expect(pose, POSE(*A_B)) is pose
    with pytest.raises(gs.SemanticError) as info:
        gs.expect(pose, POSE("a", "a", "A", "w", "w", "W", "w"))
    message = str(info.value)
    for role in ("ref_point", "ref_orientation_frame", "ref_body", "coordinate_frame"):
        assert role in message
    assert "'point'" not in message and len(info.value.reasons) == 4


def test_check_runs_a_program_without_numbers() -> None:
    abstract = gs.Pose(POSE(*A_B), gs.SE3.abstract((1000,)))
    other = gs.Pose(POSE(*B_C), gs.SE3.abstract((1000,)))
    verdict = gs.check(gs.compose, abstract, other)
    assert verdict.ok and str(verdict.output.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
    assert verdict.output.coordinates.batch_axes == (1000,)
    bad = gs.check(lambda x, y: x @ y, abstract, other)
    assert not bad.ok and isinstance(bad.error, gs.SemanticError)
    vector = gs.Twist(
        gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jax.ShapeDtypeStruct((7, 6), jnp.float32)
    )
    assert gs.check(lambda t: t.integrate(0.1), vector).error.reasons == (
        "Coordinate frame of Twist(e|C,D,[r]) != point of Twist(e|C,D,[r])",
    )
    # Semantics objects are checked the same way.
    assert gs.check(
        gs.compose,
        gs.PoseSemantics("a", "a", "A", "b", "b", "B"),
        gs.PoseSemantics("b", "b", "B", "c", "c", "C"),
    ).ok


def test_testing_helpers_for_users_own_semantic_tests() -> None:
    abstract = gs.Pose(POSE(*A_B), gs.SE3.abstract())

    def my_component(pose: gs.Pose) -> gs.Pose:
        return pose.inverse()

    testing.assert_semantics(
        my_component, abstract, expected=POSE("b", "b", "B", "a", "a", "A", "a")
    )
    with pytest.raises(AssertionError, match="semantics differ"):
        testing.assert_semantics(my_component, abstract, expected=POSE(*A_B))
    error = testing.assert_semantic_error(lambda p: p @ p, abstract, match="is NOK since")
    assert error.level == "Semantic"
    with pytest.raises(AssertionError, match="expected a SemanticError"):
        testing.assert_semantic_error(my_component, abstract)


def test_paper_scene_numbers_at_full_level() -> None:
    o1_b = gs.Pose(
        POSE("o1", "o1", "O1", "b", "b", "B", "b"),
        gs.SE3.from_euler_zyx(0.0, 0.0, 0.0, translation=jnp.array([-0.5, 0.5, 0.5])),
    )
    o2_e = gs.Pose(
        POSE("o2", "o2", "O2", "e", "e", "E", "e"),
        gs.SE3.from_euler_zyx(0.0, 0.0, 0.0, translation=jnp.array([0.0, 0.0, 0.1])),
    )
    o2_o1 = gs.Pose(
        POSE("o2", "o2", "O2", "o1", "o1", "O1", "o1"),
        gs.SE3.from_euler_zyx(0.0, -np.pi / 2, 0.0, translation=jnp.array([0.5, 0.0, 0.0])),
    )
    e_b = gs.compose(gs.compose(o2_o1, o2_e.inverse()), o1_b)
    assert (
        str(e_b)
        == "Pose((e,[e])|E,(b,[b])|B,[b]) with coordinates:[[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]"
    )


def test_power_of_forces_and_velocities_and_of_torques_and_angular_velocities() -> None:
    force = gs.Force(gs.ForceCoordinatesSemantics("e", "C", "D", "r"), jnp.array([1.0, 2.0, 3.0]))
    velocity = gs.LinearVelocity(
        gs.LinearVelocityCoordinatesSemantics("e", "C", "D", "r"), jnp.array([0.5, -1.0, 2.0])
    )
    torque = gs.Torque(gs.TorqueCoordinatesSemantics("C", "D", "r"), jnp.array([1.0, 0.0, -2.0]))
    omega = gs.AngularVelocity(
        gs.AngularVelocityCoordinatesSemantics("C", "D", "r"), jnp.array([3.0, 1.0, 1.0])
    )
    np.testing.assert_allclose(gs.power(force, velocity), 0.5 - 2.0 + 6.0)
    np.testing.assert_allclose(gs.power(torque, omega), 3.0 - 2.0)
    with pytest.raises(TypeError, match="not defined"):
        gs.power(force, omega)
    with pytest.raises(TypeError, match="needs relations"):
        gs.power(force, np.ones(3))
    elsewhere = gs.LinearVelocity(
        gs.LinearVelocityCoordinatesSemantics("f", "C", "D", "r"), jnp.ones(3)
    )
    with pytest.raises(gs.SemanticError):
        gs.power(force, elsewhere)


def test_vector_relations_convert_to_arrays_and_poses_refuse_to() -> None:
    xi = np.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), xi)
    np.testing.assert_array_equal(np.asarray(twist), xi)
    with pytest.raises(TypeError, match="as_matrix"):
        np.asarray(_pose(A_B, 0))


def test_poses_and_orientations_without_numbers_from_shape_structs() -> None:
    matrices = jax.ShapeDtypeStruct((10, 4, 4), jnp.float32)
    a_b = gs.Pose(POSE(*A_B), matrices)
    b_c = gs.Pose(POSE(*B_C), jax.ShapeDtypeStruct((10, 4, 4), jnp.float32))
    assert a_b.coordinates.batch_axes == (10,)
    verdict = gs.check(lambda x, y: y @ x, a_b, b_c)
    assert verdict.ok and str(verdict.output.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
    assert not gs.check(lambda x, y: x @ y, a_b, b_c).ok
    rotations = gs.Orientation(
        gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "b"),
        jax.ShapeDtypeStruct((3, 3), jnp.float64),
    )
    assert rotations.coordinates.batch_axes == ()
    with pytest.raises(ValueError, match=r"\(\*batch, 4, 4\)"):
        gs.Pose(POSE(*A_B), jax.ShapeDtypeStruct((10, 3, 3), jnp.float32))


# --------------------------------------------------------------------------- short forms


def test_short_forms_build_and_check_like_the_long_forms() -> None:
    T = gs.SE3.from_rpy(0.1, 0.2, 0.3, translation=[1.0, 2.0, 3.0])
    pose = gs.Pose.of("obj", "camera_optical", T, body="Object", ref_body="Camera")
    long = gs.Pose(
        POSE(
            "obj", "obj", "Object", "camera_optical", "camera_optical", "Camera", "camera_optical"
        ),
        T,
    )
    assert pose.semantics == long.semantics and pose.coordinates is T
    assert gs.Orientation.of("a", "b", T.rotation()).semantics == (
        gs.OrientationCoordinatesSemantics("a", "a", "b", "b", "b")
    )
    position = gs.Position.of("e", "f", [1.0, 2.0, 3.0], body="C", coordinate_frame="r")
    assert position.semantics == gs.PositionCoordinatesSemantics("e", "C", "f", "f", "r")
    twist = gs.Twist.of("e", "C", "D", jnp.arange(6.0))
    assert twist.semantics == gs.TwistCoordinatesSemantics("e", "C", "D", "e")
    assert str(twist.integrate(1.0).semantics) == "Pose((e,[e])|C,(e,[e])|D,[e])"
    wrench = gs.Wrench.of("e", "C", "D", jnp.ones(6), coordinate_frame="r")
    assert wrench.semantics == gs.WrenchCoordinatesSemantics("e", "C", "D", "r")
    # Checked like the long form: the SE3 representation refuses another coordinate frame.
    with pytest.raises(gs.SemanticError, match="has to be equal to its reference orientation"):
        gs.Pose.of("a", "b", T, coordinate_frame="a")
    with pytest.raises(ValueError, match=r"\(\*batch, 6\)"):
        gs.Twist.of("e", "C", "D", jnp.ones(3))
    with pytest.raises(TypeError, match="AngularVelocity has no short form"):
        gs.AngularVelocity.of("C", "D", jnp.ones(3))


# --------------------------------------------------------------------------- hardening


def _one_relation(kind: str) -> gs.Relation:
    """A (batched where possible) relation of each kind, built with the long form."""
    xi = jnp.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
    v = jnp.array([[1.0, -2.0, 0.5], [0.3, 0.2, -0.1]])
    if kind == "Pose":
        return _pose(A_B, 0, (2,))
    if kind == "Orientation":
        semantics = gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "b")
        return gs.Orientation(semantics, gs.SO3.from_rpy(0.1, 0.2, 0.3))
    cls = getattr(gs, kind)
    semantics_cls = getattr(gs, kind + "CoordinatesSemantics")
    labels = {"Position": ("e", "C", "f", "D"), "AngularVelocity": ("C", "D"), "Torque": ("C", "D")}
    coordinates = jnp.stack([xi, -xi]) if kind in ("Twist", "Wrench") else v
    return cls(semantics_cls(*labels.get(kind, ("e", "C", "D")), "r"), coordinates)


@pytest.mark.parametrize(
    "kind",
    [
        "Position",
        "Orientation",
        "Pose",
        "LinearVelocity",
        "AngularVelocity",
        "Twist",
        "Force",
        "Torque",
        "Wrench",
    ],
)
def test_relations_pickle_copy_and_deepcopy_with_their_semantics(kind: str) -> None:
    import copy
    import pickle

    relation = _one_relation(kind)

    for clone in (
        pickle.loads(pickle.dumps(relation)),
        copy.copy(relation),
        copy.deepcopy(relation),
    ):
        assert type(clone) is type(relation) and clone.semantics == relation.semantics
        chex.assert_trees_all_equal(clone.coordinates, relation.coordinates)
        assert jax.tree_util.tree_structure(clone) == jax.tree_util.tree_structure(relation)
    if kind not in ("Pose", "Orientation"):
        np.testing.assert_array_equal(np.asarray(relation), np.asarray(relation.coordinates))


def test_eager_indexing_out_of_range_raises_index_error() -> None:
    positions = gs.Position(
        gs.PositionCoordinatesSemantics("e", "C", "f", "D", "r"), jnp.zeros((3, 3))
    )
    poses = _pose(A_B, 0, (3, 2))
    for batch, index in ((positions, 10), (positions, -4), (poses, (0, 2)), (poses, (5,))):
        with pytest.raises(IndexError, match="out of range .* batch shape"):
            batch[index]
    assert positions[-3].batch_axes == () and poses[2, 1].batch_axes == ()
    assert positions[np.array([0, 2])].batch_axes == (2,)
    # Traced indices follow JAX (no eager check inside jit).
    assert jax.jit(lambda i: positions[i].coordinates)(1).shape == (3,)


def test_truth_value_of_a_relation_says_what_to_do() -> None:
    twists = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros((2, 6)))
    with pytest.raises(TypeError, match=r"truth value of a Twist is undefined.*coordinates"):
        bool(twists[0])
    with pytest.raises(TypeError, match="truth value of a Pose"):
        if _pose(A_B, 0):
            pass


def test_relations_refuse_concrete_nan_coordinates_eagerly() -> None:
    # An SE3 holding a NaN, as a jitted computation may return it.
    bad = jax.jit(gs.SE3.from_parameters)(jnp.array([1.0, 0.0, 0.0, 0.0, jnp.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="Pose coordinates must be finite"):
        gs.Pose(POSE(*A_B), bad)
    with pytest.raises(ValueError, match="Twist coordinates must be finite"):
        gs.Twist(
            gs.TwistCoordinatesSemantics("e", "C", "D", "r"),
            jnp.array([0.0, 0.0, jnp.inf, 0.0, 0.0, 0.0]),
        )
    # Inside jit the values are not known: the relation is built (see the README).
    jax.jit(lambda p: gs.Pose(POSE(*A_B), gs.SE3.from_parameters(p)).coordinates)(
        jnp.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    )


def test_shape_errors_of_compose_name_the_operation_and_both_batch_shapes() -> None:
    a_b, b_c = _pose(A_B, 0, (3,)), _pose(B_C, 1, (4,))
    expected = (
        r"Composition of Pose\(\(a,\[a\]\)\|A,\(b,\[b\]\)\|B,\[b\]\) and "
        r"Pose\(\(b,\[b\]\)\|B,\(c,\[c\]\)\|C,\[c\]\): "
        r"batch shapes \(3,\) and \(4,\) do not broadcast"
    )
    for operation in (gs.compose, jax.jit(gs.compose)):
        with pytest.raises(ValueError, match=expected):
            operation(a_b, b_c)
    with pytest.raises(ValueError, match=r"Composition of .*: batch shapes \(4,\) and \(3,\)"):
        b_c @ a_b
    t1 = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros((3, 6)))
    t2 = gs.Twist(gs.TwistCoordinatesSemantics("e", "D", "E", "r"), jnp.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"batch shapes \(3,\) and \(2,\)"):
        gs.compose(t1, t2)
    assert gs.compose(a_b, _pose(B_C, 1, (1,))).batch_axes == (3,)  # broadcasting is fine


def test_cond_refuses_branches_whose_semantics_differ() -> None:
    a_b = _pose(A_B, 0)
    a_c = gs.Pose(POSE("a", "a", "A", "c", "c", "C", "c"), a_b.coordinates)
    with pytest.raises(TypeError, match="same pytree structure") as info:
        jax.lax.cond(True, lambda: a_b, lambda: a_c)
    message = str(info.value)
    assert repr(a_b.semantics) in message and repr(a_c.semantics) in message
    # Same semantics, different numbers: one branch is taken, labels intact.
    chosen = jax.jit(lambda p: jax.lax.cond(p, lambda: a_b, lambda: a_b.inverse().inverse()))(False)
    assert chosen.semantics == a_b.semantics


def test_operations_outside_a_kinds_table_entry_are_refused() -> None:
    pose = _pose(A_B, 0)
    position = gs.Position(gs.PositionCoordinatesSemantics("f", "A", "a", "A", "a"), jnp.ones(3))
    with pytest.raises(TypeError, match=r"change_point is not defined for Pose \(defined for: "):
        pose.change_point(position)
    with pytest.raises(TypeError, match=r"integrate is not defined for Wrench \(defined for: Tw"):
        gs.Wrench(gs.WrenchCoordinatesSemantics("e", "C", "D", "e"), jnp.ones(6)).integrate(1.0)
    with pytest.raises(TypeError, match="change_coordinate_frame is not defined for Orientation"):
        pose.orientation().change_coordinate_frame(pose.orientation())
    with pytest.raises(TypeError, match="unsupported operand"):
        position @ position


@pytest.mark.parametrize(
    "kind", ["LinearVelocity", "AngularVelocity", "Twist", "Force", "Torque", "Wrench"]
)
def test_the_inverse_of_every_body_vector_negates_it_and_undoes_a_composition(kind: str) -> None:
    relation = getattr(gs, kind)
    semantics = getattr(gs, f"{kind}CoordinatesSemantics")
    size = 6 if kind in ("Twist", "Wrench") else 3
    point = () if kind in ("AngularVelocity", "Torque") else ("e",)
    a = np.arange(1.0, size + 1.0, dtype=np.float32) * np.float32(0.5)
    b = np.linspace(-2.0, 3.0, size, dtype=np.float32)
    x = relation(semantics(*point, "C", "D", "r"), a)
    y = relation(semantics(*point, "D", "E", "r"), b)
    np.testing.assert_allclose(np.asarray(y.inverse().coordinates), -b)
    if kind in ("Force", "Torque", "Wrench"):
        return  # forces do not compose
    back = gs.compose(gs.compose(x, y), y.inverse())  # (x + y) + (-y) == x
    assert back.semantics == x.semantics
    np.testing.assert_allclose(np.asarray(back.coordinates), a, atol=1e-6)


@pytest.mark.parametrize("label", ["point", "body", "coordinate_frame"])
def test_power_refuses_each_label_difference_on_its_own(label: str) -> None:
    labels = {"point": "e", "body": "C", "ref_body": "D", "coordinate_frame": "r"}
    wrench = gs.Wrench(gs.WrenchCoordinatesSemantics(*labels.values()), np.ones(6))
    gs.power(wrench, gs.Twist(gs.TwistCoordinatesSemantics(*labels.values()), np.ones(6)))
    other = dict(labels, **{label: "x"})
    twist = gs.Twist(gs.TwistCoordinatesSemantics(*other.values()), np.ones(6))
    with pytest.raises(gs.SemanticError):
        gs.power(wrench, twist)


def test_str_shows_the_coordinates_of_one_concrete_relation_only() -> None:
    """KDL-style numbers for one concrete relation (vector, native SE3, or foreign SE3
    converted first); the batch shape for a batch or a traced relation."""
    twist = gs.Twist(
        gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    )
    assert str(twist) == "Twist(e|C,D,[r]) with coordinates:[1,2,3,4,5,6]"
    jaxlie = pytest.importorskip("jaxlie")
    foreign = gs.Pose(POSE(*A_B), jaxlie.SE3.from_translation(jnp.array([1.0, 2.0, 3.0])))
    assert str(foreign) == (
        "Pose((a,[a])|A,(b,[b])|B,[b]) with coordinates:[[1,0,0;0,1,0;0,0,1][1,2,3]]"
    )
    batch = gs.Pose(POSE(*A_B), gs.SE3.identity((2,)))
    assert str(batch) == "Pose((a,[a])|A,(b,[b])|B,[b]) with coordinates of batch shape (2,)"
    printed = []

    def traced(x: gs.SE3) -> jax.Array:
        printed.append(str(gs.Pose(POSE(*A_B), x)))
        return x.parameters()

    jax.jit(traced)(gs.SE3.identity())
    assert printed == ["Pose((a,[a])|A,(b,[b])|B,[b]) with coordinates of batch shape ()"]


def test_pose_from_position_orientation_refuses_each_wrong_argument_on_its_own() -> None:
    position = gs.Position(
        gs.PositionCoordinatesSemantics("e", "C", "f", "D", "f"), jnp.array([1.0, 2.0, 3.0])
    )
    orientation = gs.Orientation(
        gs.OrientationCoordinatesSemantics("e", "C", "f", "D", "f"), gs.SO3.identity()
    )
    message = "^from_position_orientation needs a Position and an Orientation$"
    for args in ((position, position), (orientation, orientation)):
        with pytest.raises(TypeError, match=message):
            gs.Pose.from_position_orientation(*args)


def test_the_parts_of_a_pose_keep_its_labels_and_split_its_coordinates() -> None:
    """``Pose.position()`` / ``.orientation()``: the translation and rotation of the pose,
    with the pose's point / orientation frame, bodies and coordinate frame."""
    labels = ("p", "p", "B", "q", "q", "C", "q")
    pose = gs.Pose(POSE(*labels), gs.SE3.sample_uniform(jax.random.PRNGKey(3), (2,)))
    position, orientation = pose.position(), pose.orientation()
    assert position.semantics == gs.PositionCoordinatesSemantics("p", "B", "q", "C", "q")
    assert orientation.semantics == gs.OrientationCoordinatesSemantics("p", "B", "q", "C", "q")
    matrix = np.asarray(pose.coordinates.as_matrix())
    np.testing.assert_allclose(position.coordinates, matrix[..., :3, 3], atol=1e-12)
    np.testing.assert_allclose(orientation.coordinates.as_matrix(), matrix[..., :3, :3], atol=1e-12)
    assert repr(orientation) == (
        "Orientation(OrientationCoordinatesSemantics('p', 'B', 'q', 'C', 'q'), batch_axes=(2,))"
    )


def test_change_coordinate_frame_by_a_foreign_orientation_rotates_each_block() -> None:
    """A jaxlie ``SO3`` orientation rotates a batch of twists block by block, like its
    matrix."""
    jaxlie = pytest.importorskip("jaxlie")
    rotation = jaxlie.SO3.from_rpy_radians(0.1, 0.2, 0.3)
    r_s = gs.Orientation(gs.OrientationCoordinatesSemantics("r", "D", "s", "D", "s"), rotation)
    xi = np.arange(12.0).reshape(2, 6)
    moved = gs.Twist(
        gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.asarray(xi)
    ).change_coordinate_frame(r_s)
    matrix = np.asarray(rotation.as_matrix())
    expected = np.concatenate([xi[:, :3] @ matrix.T, xi[:, 3:] @ matrix.T], axis=-1)
    np.testing.assert_allclose(moved.coordinates, expected, atol=1e-12)
    assert str(moved.semantics) == "Twist(e|C,D,[s])"


def test_change_coordinate_frame_needs_an_orientation() -> None:
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros(6))
    with pytest.raises(
        TypeError, match="^change_coordinate_frame needs an Orientation, got Twist$"
    ):
        twist.change_coordinate_frame(twist)


def test_asarray_of_a_vector_relation_and_of_a_group_relation() -> None:
    """A vector relation converts to its coordinates (in the dtype asked for); a Pose or an
    Orientation is refused by name, with the two ways to get numbers."""
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.arange(6.0))
    as_float32 = np.asarray(twist, dtype=np.float32)
    assert as_float32.dtype == np.float32
    np.testing.assert_array_equal(as_float32, np.arange(6.0, dtype=np.float32))
    with pytest.raises(TypeError, match=r"^np.asarray of a Pose is ambiguous: take x\.coordinates"):
        np.asarray(gs.Pose(POSE(*A_B), gs.SE3.identity()))


def test_power_of_batches_is_one_dot_product_per_element() -> None:
    """``f . v + tau . omega`` per batch element (broadcast), refused with both shapes named
    when the batches do not broadcast, and refused by type name for non-relations."""
    rng = np.random.default_rng(7)
    w, t = rng.normal(size=(2, 6)), rng.normal(size=(2, 6))
    wrench = gs.Wrench(gs.WrenchCoordinatesSemantics("e", "C", "D", "r"), jnp.asarray(w))
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.asarray(t))
    np.testing.assert_allclose(gs.power(wrench, twist), np.einsum("bi,bi->b", w, t), atol=1e-12)
    one = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.asarray(t[0]))
    np.testing.assert_allclose(gs.power(wrench, one), w @ t[0], atol=1e-12)
    three = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros((3, 6)))
    with pytest.raises(ValueError) as exc:
        gs.power(wrench, three)
    assert str(exc.value) == (
        "Power of Wrench(e|C,D,[r]) and Twist(e|C,D,[r]): batch shapes (2,) and (3,) do not "
        "broadcast"
    )
    for args, got in (((1.0, twist), "float and Twist"), ((wrench, 1.0), "Wrench and float")):
        with pytest.raises(TypeError, match=f"AngularVelocity\\), got {got}$"):
            gs.power(*args)


def test_indexing_length_and_short_form_refusals_name_the_relation() -> None:
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros(6))
    batch = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros((2, 6)))
    refusals = [
        (lambda: gs.Twist.of(), TypeError, "Twist.of needs the labels and then the coordinates"),
        (lambda: twist[0], IndexError, "cannot index an unbatched Twist"),
        (lambda: len(twist), TypeError, "len() of an unbatched Twist"),
        (
            lambda: batch[5],
            IndexError,
            "index 5 is out of range for a Twist of batch shape (2,): index 5 is out of bounds "
            "for axis 0 with size 2",
        ),
        (
            lambda: gs.Pose(POSE(*A_B), gs.SE3.identity()).change_point(None),
            TypeError,
            "change_point is not defined for Pose (defined for: Twist, Wrench, "
            "SpatialAcceleration, SpatialInertia, Momentum)",
        ),
    ]
    for call, error, message in refusals:
        with pytest.raises(error) as exc:
            call()
        assert str(exc.value) == message


def test_change_coordinate_frame_by_a_foreign_orientation_keeps_a_2d_batch() -> None:
    """The blocks are joined along the last axis, whatever the number of batch axes."""
    jaxlie = pytest.importorskip("jaxlie")
    rotation = jaxlie.SO3.from_rpy_radians(0.3, -0.2, 0.1)
    r_s = gs.Orientation(gs.OrientationCoordinatesSemantics("r", "D", "s", "D", "s"), rotation)
    xi = np.arange(24.0).reshape(2, 2, 6)
    moved = gs.Wrench(
        gs.WrenchCoordinatesSemantics("e", "C", "D", "r"), jnp.asarray(xi)
    ).change_coordinate_frame(r_s)
    matrix = np.asarray(rotation.as_matrix())
    expected = np.concatenate([xi[..., :3] @ matrix.T, xi[..., 3:] @ matrix.T], axis=-1)
    np.testing.assert_allclose(moved.coordinates, expected, atol=1e-12)


def test_construction_and_composition_refusals_name_the_relations() -> None:
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros(6))
    pose = gs.Pose(POSE(*A_B), gs.SE3.identity())
    refusals = [
        (
            lambda: gs.Twist(gs.TwistSemantics("e", "C", "D"), jnp.zeros(6)),
            "Twist needs a TwistCoordinatesSemantics (the semantics with a coordinate frame), "
            "got TwistSemantics: Twist(e|C,D)",
        ),
        (lambda: gs.compose(pose, twist), "cannot compose a Pose with a Twist"),
        (
            lambda: gs.Pose(POSE(*A_B), gs.SO3.identity()),
            "Pose coordinates must be an SE3 (or a type registered with "
            "geosem_jax.interop.register_coordinates for SE3), got SO3",
        ),
    ]
    for call, message in refusals:
        with pytest.raises(TypeError) as exc:
            call()
        assert str(exc.value) == message


def test_only_group_relations_report_a_representation_check_when_built() -> None:
    """Building a Pose checks (and, under ``print_checks``, prints) its representation
    constraints; a vector relation has none and reports nothing."""
    stream = io.StringIO()
    with gs.print_checks(stream):
        gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), jnp.zeros(6))
        assert stream.getvalue() == ""
        gs.Pose(POSE(*A_B), gs.SE3.identity())
    assert stream.getvalue() == (
        "CoordSemantic output: Pose((a,[a])|A,(b,[b])|B,[b]) with SE3 coordinates is OK.\n"
    )
