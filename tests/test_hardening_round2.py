"""Regression tests of issue 28 (hardening, round 2) and issue 27.3 (errors that name the fix).

Each test fails on the code before the fix; oracles are finite differences, pinocchio, NumPy
float64 and exact integer arithmetic, never the library itself. Hypothesis properties cover
the families of defects (complex, integer overflow, half precision, epoch times, batched
times against batched edges) with few examples, so the module stays fast.
"""

import copy
import pickle

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import geosem_jax as gs

FEW = settings(max_examples=8, deadline=None, derandomize=True)

VECTOR_RELATIONS = [
    (gs.Position, 3, {}),
    (gs.LinearVelocity, 3, {}),
    (gs.AngularVelocity, 3, {}),
    (gs.Force, 3, {}),
    (gs.Torque, 3, {}),
    (gs.Twist, 6, {"coordinate_frame": "e"}),
    (gs.Wrench, 6, {"coordinate_frame": "e"}),
]


def _vector(cls: type, size: int, options: dict, coordinates: object) -> object:
    fields = cls.semantics_class.fields
    return cls(cls.semantics_class(*[f"l{i}" for i in range(len(fields))]), coordinates)


def _line(times: np.ndarray) -> gs.PoseTrajectory:
    """x = sample index along a line, one sample per stamp."""
    xs = np.arange(len(times), dtype=np.float64)
    samples = gs.SE3.from_translation(np.stack([xs, 0 * xs, 0 * xs], axis=-1))
    return gs.PoseTrajectory(times, gs.Pose.of("o", "w", samples))


TRAJECTORY = _line(np.array([0.0, 1.0, 2.0]))


# -- 28.1: the derivative at a sample stamp -----------------------------------------------------


@pytest.mark.parametrize("t", [0.0, 1.0, 1.5, 2.0])
def test_grad_of_a_lookup_at_sample_stamps_equals_finite_differences(t: float) -> None:
    graph = gs.FrameGraph([TRAJECTORY])

    def x(time: jax.Array) -> jax.Array:
        return graph.pose("o", "w", time=time)[0].coordinates.translation()[0]

    assert float(jax.grad(x)(t)) == pytest.approx(1.0, abs=1e-5)  # dx/dt = 1 on [0, 2]
    assert float(jax.grad(x)(2.5)) == 0.0  # clamped outside the span


# -- 28.3: (*time, *batch) timed lookups --------------------------------------------------------


def _static_batched(n: int) -> gs.Pose:
    ys = np.arange(n, dtype=np.float64)
    return gs.Pose.of("a", "o", gs.SE3.from_translation(np.stack([0 * ys, ys, 0 * ys], -1)))


@FEW
@given(time_shape=st.sampled_from([(), (1,), (2,), (3,), (2, 3)]), n=st.integers(1, 4))
def test_batched_times_against_batched_edges(time_shape: tuple[int, ...], n: int) -> None:
    graph = gs.FrameGraph([TRAJECTORY, _static_batched(n)])
    times = np.linspace(0.0, 2.0, int(np.prod(time_shape))).reshape(time_shape)
    pose, valid = graph.pose("a", "w", time=times)
    assert pose.batch_axes == (*time_shape, n)
    assert valid.shape == time_shape
    t = np.asarray(pose.coordinates.translation())
    np.testing.assert_allclose(
        t[..., 0], np.broadcast_to(times[..., None], (*time_shape, n)), atol=1e-6
    )
    np.testing.assert_allclose(
        t[..., 1], np.broadcast_to(np.arange(n), (*time_shape, n)), atol=1e-6
    )


# -- 28.4: Twist.integrate with batched dt ------------------------------------------------------


def test_integrate_scales_each_twist_by_its_own_dt() -> None:
    twists = gs.Twist.of("e", "C", "D", np.tile([1.0, 0, 0, 0, 0, 0], (6, 1)), coordinate_frame="e")
    pose = twists.integrate(np.arange(6.0))
    np.testing.assert_allclose(np.asarray(pose.coordinates.translation())[:, 0], np.arange(6.0))
    with pytest.raises(ValueError, match=r"Integration of Twist.*\(6,\) and \(5,\)"):
        twists.integrate(np.arange(5.0))


# -- 28.5: a float32 continuous joint at large q ------------------------------------------------

_CONTINUOUS = """<robot name="c"><link name="base"/><link name="tip"/>
<joint name="j" type="continuous"><parent link="base"/><child link="tip"/>
<origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/><axis xyz="0.6 0 0.8"/></joint></robot>"""


@pytest.mark.parametrize("q", [3e4, 1e6, 1e7, 5e7])
def test_float32_continuous_joint_at_large_angles_matches_pinocchio(q: float) -> None:
    pin = pytest.importorskip("pinocchio")
    value = np.float32(q)
    model = pin.buildModelFromXML(_CONTINUOUS)
    data = model.createData()
    pin.forwardKinematics(model, data, np.array([np.cos(float(value)), np.sin(float(value))]))
    expected = data.oMi[1].homogeneous
    chain = gs.KinematicChain.from_urdf(_CONTINUOUS)
    got = np.asarray(chain.pose(np.array([value])).coordinates.as_matrix(), np.float64)
    np.testing.assert_allclose(got, expected, atol=2e-6)


def test_float32_joint_angle_without_digits_below_a_turn_is_nan_not_a_wrong_pose() -> None:
    chain = gs.KinematicChain.from_urdf(_CONTINUOUS)
    rotation = chain.pose(np.array([1e10], np.float32)).coordinates.as_quaternion_wxyz()
    assert np.all(np.isnan(np.asarray(rotation)))


# -- 28.6: epoch stamps ------------------------------------------------------------------------


@FEW
@given(epoch=st.floats(1e8, 2e9), step=st.floats(0.01, 500.0), fraction=st.floats(0.0, 1.0))
def test_epoch_stamps_keep_their_precision(epoch: float, step: float, fraction: float) -> None:
    stamps = epoch + step * np.arange(4.0)
    trajectory = _line(stamps)
    assert trajectory.time_origin == stamps[0]
    # float64 absolute times, the relative part to float32's resolution
    np.testing.assert_allclose(trajectory.times, stamps, rtol=0, atol=2e-7 * 3 * step)
    t = stamps[1] + fraction * step
    pose, valid = trajectory.at(t)
    assert bool(valid)
    x = float(pose.coordinates.translation()[0])
    assert x == pytest.approx(1.0 + fraction, abs=2e-4 + 2e-6 * step)


def test_times_that_float32_cannot_tell_apart_are_refused() -> None:
    with pytest.raises(ValueError, match="cannot tell them apart"):
        _line(np.array([0.0, 1e8, 1e8 + 1.0]))


# -- 28.7: integers beyond int32 or beyond the float mantissa -----------------------------------


@FEW
@given(value=st.integers(-(2**62), 2**62))
def test_integers_convert_exactly_or_are_refused(value: int) -> None:
    array = np.array([value, 0, 0], np.int64)
    exact = int(np.float32(value)) == value
    if exact:
        x = gs.Position.of("a", "b", array).coordinates
        assert int(np.asarray(x)[0]) == value  # never wrapped through int32
    else:
        with pytest.raises(ValueError, match="cannot represent exactly"):
            gs.Position.of("a", "b", array)


def test_integer_overflow_cases_of_the_issue() -> None:
    assert float(gs.Position.of("a", "b", np.array([3_000_000_000, 0, 0])).coordinates[0]) == 3e9
    with pytest.raises(ValueError, match="roll holds the integer 8589934593"):
        gs.SO3.from_rpy(np.int64(2**33 + 1), 0, 0)
    chain = gs.examples_data.spray_robot_chain()
    at_int = chain.pose(np.full(6, 2**20)).coordinates.as_matrix()
    at_float = chain.pose(np.full(6, float(2**20), np.float32)).coordinates.as_matrix()
    np.testing.assert_array_equal(np.asarray(at_int), np.asarray(at_float))
    assert not np.allclose(
        np.asarray(at_int), np.asarray(chain.pose(np.zeros(6)).coordinates.as_matrix())
    )


# -- 28.8 / 28.9: complex and half precision refused, naming the argument -----------------------


@pytest.mark.parametrize(
    "cls,size,options", VECTOR_RELATIONS, ids=lambda v: getattr(v, "__name__", "")
)
@pytest.mark.parametrize("dtype", [np.complex64, jnp.float16, jnp.bfloat16], ids=str)
def test_vector_relations_refuse_complex_and_half_precision(cls, size, options, dtype) -> None:
    coordinates = jnp.ones(size, dtype)
    with pytest.raises(TypeError, match=f"{cls.__name__} coordinates must be"):
        _vector(cls, size, options, coordinates)
    with pytest.raises(TypeError, match=f"{cls.__name__} coordinates must be"):
        jax.jit(lambda c: _vector(cls, size, options, c).coordinates)(coordinates)
    with pytest.raises(TypeError, match=f"{cls.__name__} coordinates must be"):
        jax.vmap(lambda c: _vector(cls, size, options, c).coordinates)(coordinates[None])


def test_complex_is_refused_at_every_entry_point() -> None:
    with pytest.raises(TypeError, match="Pose coordinates .*complex"):
        gs.Pose.of("a", "w", np.eye(4) + 0j)
    with pytest.raises(TypeError, match="Orientation coordinates .*complex"):
        gs.Orientation.of("a", "w", np.eye(3) + 0j)
    with pytest.raises(TypeError, match="PoseTrajectory times must be real"):
        _line(np.array([0.0, 1.0]) + 0j)
    with pytest.raises(TypeError, match="time must be real"):
        TRAJECTORY.at(1.0 + 1j)
    with pytest.raises(TypeError, match="float16"):
        _line(np.array([0.0, 1.0], np.float16))
    a = TRAJECTORY.pose[0]
    with pytest.raises(TypeError, match="interpolate alpha must be real"):
        gs.interpolate(a, a, 0.5 + 1j)
    chain = gs.examples_data.spray_robot_chain()
    jacobian = chain.jacobian(np.zeros(6))
    with pytest.raises(TypeError, match="qdot must be real"):
        jacobian.twist(np.ones(6) + 1j)


def test_ros_and_pinocchio_refuse_complex_and_name_the_right_field() -> None:
    from geosem_jax import interop

    message = {
        "header": {"frame_id": "w"},
        "child_frame_id": "a",
        "transform": {
            "translation": {"x": 1e39, "y": 0.0, "z": 0.0},
            "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
    }
    with pytest.raises(ValueError, match="transform.translation"):
        interop.from_ros(message)
    message["transform"]["translation"]["x"] = np.complex128(1 + 1j)
    with pytest.raises(TypeError, match="must be a real number"):
        interop.from_ros(message)
    message["transform"]["translation"]["x"] = 0.0
    message["transform"]["rotation"]["w"] = 2.0
    with pytest.raises(ValueError, match="normalise the quaternion") as raised:
        interop.from_ros(message)
    assert "normalize=True" not in str(raised.value)
    with pytest.raises(TypeError, match="XYZQUAT vector must be real"):
        interop.from_pinocchio(np.array([0, 0, 0, 0, 0, 0, 1.0]) + 0j)
    with pytest.raises(ValueError, match="normalise the quaternion") as raised:
        interop.from_pinocchio(np.array([0, 0, 0, 0, 0, 0, 2.0]))
    assert "normalize=True" not in str(raised.value)
    with pytest.raises(TypeError, match="must be real"):
        interop.to_pinocchio(np.ones(6) + 1j, as_="Motion")


def test_ros_translation_that_float32_rounds_warns() -> None:
    from geosem_jax import interop

    message = {
        "header": {"frame_id": "w"},
        "child_frame_id": "a",
        "transform": {
            "translation": {"x": 500123.456, "y": 0.0, "z": 0.0},
            "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
    }
    with pytest.warns(RuntimeWarning, match="transform.translation.*jax_enable_x64"):
        interop.from_ros(message)


def test_a_nan_lookup_time_names_the_time() -> None:
    with pytest.raises(ValueError, match="time must be finite"):
        gs.FrameGraph([TRAJECTORY]).pose("o", "w", time=np.nan)


# -- 28.10 / 28.11: URDF labels and mimic ranges -------------------------------------------------

_TWO_LINKS = """<robot name="r"><link name="base"/><link name="{a}"/><link name="{b}"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="{a}"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1"/></joint>
<joint name="j2" type="revolute"><parent link="{a}"/><child link="{b}"/><origin xyz="1 0 0"/>
<axis xyz="0 0 1"/><limit lower="-1" upper="1"/>{mimic}</joint></robot>"""


def test_urdf_links_equal_after_unicode_normalisation_are_refused() -> None:
    with pytest.raises(gs.UrdfError, match=r"U\+00E9.*U\+0065 U\+0301.*NFC"):
        gs.KinematicTree.from_urdf(_TWO_LINKS.format(a="\u00e9", b="e\u0301", mimic=""))


@pytest.mark.parametrize("attribute", ["multiplier", "offset"])
def test_absurd_mimic_values_are_refused_naming_the_joint(attribute: str) -> None:
    mimic = f'<mimic joint="j1" {attribute}="1e300"/>'
    with pytest.raises(gs.UrdfError, match=f"joint 'j2'.*{attribute}"):
        gs.KinematicTree.from_urdf(_TWO_LINKS.format(a="a", b="b", mimic=mimic))


# -- 28.12 / 28.13: data that comes back -------------------------------------------------------


def test_frame_graph_and_trajectory_pickle_copy_and_deepcopy() -> None:
    epoch = _line(1.7e9 + np.array([0.0, 200.0, 400.0]))
    graph = gs.FrameGraph([gs.Pose.of("a", "w", gs.SE3.identity()), epoch])
    for clone in (pickle.loads(pickle.dumps(graph)), copy.copy(graph), copy.deepcopy(graph)):
        assert clone.frames == graph.frames
        assert str(clone) == str(graph)
        pose, _ = clone.pose("o", "w", time=1.7e9 + 300.0)
        assert float(pose.coordinates.translation()[0]) == pytest.approx(1.5, abs=1e-5)
    for clone in (pickle.loads(pickle.dumps(epoch)), copy.deepcopy(epoch)):
        assert clone.time_origin == epoch.time_origin
        np.testing.assert_array_equal(clone.times, epoch.times)


def test_numpy_matrices_are_copied_on_construction() -> None:
    m = np.eye(4)
    pose = gs.Pose.of("a", "w", m)
    m[0, 3] = np.nan
    assert np.all(np.isfinite(pose.coordinates))
    str(pose)
    r = np.eye(3)
    orientation = gs.Orientation.of("a", "w", r)
    r[0, 0] = 5.0
    assert orientation.coordinates[0, 0] == 1.0


# -- 28.17 / 28.18: inverse lookups over foreign coordinates, batch mismatch errors --------------


def test_inverse_lookups_over_numpy_and_jaxlie_coordinates() -> None:
    jaxlie = pytest.importorskip("jaxlie")
    m = np.eye(4)
    m[:3, 3] = [1.0, 2.0, 3.0]
    back = gs.FrameGraph([gs.Pose.of("a", "w", m)]).pose("w", "a").coordinates
    np.testing.assert_allclose(back, np.linalg.inv(m), atol=1e-12)
    edge = gs.Pose.of("a", "w", jaxlie.SE3.from_translation(jnp.array([1.0, 2.0, 3.0])))
    back = gs.FrameGraph([edge]).pose("w", "a").coordinates
    np.testing.assert_allclose(np.asarray(back.translation()), [-1.0, -2.0, -3.0], atol=1e-6)


def test_zero_sample_trajectory_is_refused() -> None:
    with pytest.raises(ValueError, match="at least one sample"):
        gs.PoseTrajectory(np.zeros(0), gs.Pose.of("o", "w", gs.SE3.identity((0,))))


def test_batch_mismatches_name_the_operation_and_both_shapes() -> None:
    twists = gs.Twist.of("e", "C", "D", np.zeros((3, 6)), coordinate_frame="r")
    orientation = gs.Orientation.of("r", "s", gs.SO3.identity((4,)))
    with pytest.raises(ValueError, match=r"Change of coordinate frame.*\(3,\) and \(4,\)"):
        twists.change_coordinate_frame(orientation)
    position = gs.Position.of(
        "f", "e", np.zeros((4, 3)), body="C", ref_body="C", coordinate_frame="r"
    )
    with pytest.raises(ValueError, match=r"Change of point.*\(3,\) and \(4,\)"):
        twists.change_point(position)
    graph = gs.FrameGraph(
        [gs.Pose.of("a", "w", gs.SE3.identity((3,))), gs.Pose.of("b", "a", gs.SE3.identity((4,)))]
    )
    with pytest.raises(ValueError, match=r"lookup of \(b,\[b\]\)\|b.*\(3,\).*\(4,\)"):
        graph.pose("b", "w")


# -- 27.3: errors that name the near miss and the fix ---------------------------------------------

_I = gs.SE3.identity()


def test_lookup_failing_on_one_label_names_the_near_miss() -> None:
    graph = gs.FrameGraph(
        [
            gs.Pose.of("camera", "wrist", _I),
            gs.Pose.of("wrist", "base", _I),
            gs.Pose.of("object", "camera", _I, ref_body="Camera"),
        ]
    )
    with pytest.raises(gs.FrameLookupError) as raised:
        graph.pose("object", "base")
    text = str(raised.value)
    assert "not connected" in text
    assert (
        "(camera,[camera])|Camera and (camera,[camera])|camera share the point and "
        "orientation frame but not the body ('Camera' vs 'camera')"
    ) in text


def test_misspelt_frames_get_did_you_mean() -> None:
    graph = gs.FrameGraph([gs.Pose.of("camera", "wrist", _I), gs.Pose.of("object", "camrea", _I)])
    with pytest.raises(gs.FrameLookupError, match="'camrea' vs 'camera'"):
        graph.pose("object", "wrist")
    with pytest.raises(gs.FrameLookupError, match=r"did you mean \(wrist,\[wrist\]\)\|wrist\?"):
        graph.pose("wirst", "camera")
    with pytest.raises(gs.FrameLookupError, match=r"not the body.*did you mean \(camera"):
        graph.pose(("camera", "camera", "Camera"), "wrist")


def test_change_point_and_change_coordinate_frame_say_what_to_pass() -> None:
    twist = gs.Twist.of("e", "C", "D", np.zeros(6), coordinate_frame="r")
    backwards = gs.Position.of("e", "f", np.zeros(3), body="C", ref_body="C", coordinate_frame="r")
    with pytest.raises(gs.SemanticError, match=r"wrong way round.*gs\.inverse\(position\)"):
        twist.change_point(backwards)
    inverted = gs.Orientation.of("s", "r", gs.SO3.identity())
    with pytest.raises(gs.SemanticError, match=r"wrong way round.*gs\.inverse\(orientation\)"):
        twist.change_coordinate_frame(inverted)


# -- 28.14: compile time of long chains of products ---------------------------------------------


def test_each_traced_product_is_its_own_kernel() -> None:
    """A chain of products must not fuse into one loop whose body grows with the chain
    (XLA:CPU compiled that superlinearly: 200 products took 37 s, jaxlie 0.76 s); the timings
    are ``benchmarks/lie.py``'s ``compose_chain`` rows. Lowering only: no compile here."""
    n = 12

    def chain(p: jax.Array) -> jax.Array:
        T = gs.SE3.from_parameters(p[0])
        for i in range(1, n):
            T = T @ gs.SE3.from_parameters(p[i])
        return T.parameters()

    p = np.tile(np.array([1.0, 0, 0, 0, 0.1, 0, 0], np.float32), (n, 1))
    text = jax.jit(chain).lower(p).as_text()
    assert text.count("optimization_barrier") == n - 1
    np.testing.assert_allclose(np.asarray(jax.jit(chain)(p))[4], 0.1 * n, rtol=1e-5)
