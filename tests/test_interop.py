"""geosem_jax.interop against the foreign libraries themselves: scipy, pinocchio, jaxlie, ROS.

Round trips are exact to the float64 ``value`` tolerance; each conversion is also checked
against the foreign library's own reading of the object (its matrix, its action on points, its
motion/force transport), so a swapped convention (``xyzw``/``wxyz``, ``(v, omega)``/``(omega,
v)``, ``T_a_b``/``T_b_a``) fails. ROS messages are look-alike objects and dicts (rclpy is not on
the package registries).
"""

import subprocess
import sys
import types
from typing import Any

import jax
import jax.numpy as jnp
import jaxlie
import numpy as np
import pinocchio as pin
import pytest
from _tolerances import tolerance
from scipy.spatial.transform import Rotation

import geosem_jax as gs
from geosem_jax import interop

TOL = tolerance(np.float64).value
BATCHES = [(), (5,), (2, 3)]


@pytest.fixture(autouse=True)
def _x64():
    with jax.enable_x64(True):
        yield


def _close(a: Any, b: Any) -> None:
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), atol=TOL, rtol=TOL)


def _pose_semantics(point: str = "a", ref: str = "b") -> gs.PoseCoordinatesSemantics:
    return gs.PoseCoordinatesSemantics(point, point, point.upper(), ref, ref, ref.upper(), ref)


def test_importing_the_package_imports_no_foreign_library() -> None:
    code = (
        "import sys, geosem_jax, geosem_jax.interop; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'scipy', 'pinocchio', 'jaxlie', 'rclpy', 'geometry_msgs', 'casadi'}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# -- scipy ----------------------------------------------------------------------------------


@pytest.mark.parametrize("batch", BATCHES, ids=str)
def test_scipy_round_trip_and_matrices(batch: tuple[int, ...], rng: np.random.Generator) -> None:
    if len(batch) > 1 and not hasattr(Rotation, "shape"):
        pytest.skip("this scipy's Rotation holds one batch axis (N-D batches: scipy >= 1.17)")
    r = Rotation.from_quat(rng.normal(size=(*batch, 4)))
    so3 = interop.from_scipy(r)
    assert isinstance(so3, gs.SO3) and so3.batch_axes == batch
    _close(so3.as_matrix(), r.as_matrix())
    points = rng.normal(size=(*batch, 3))
    _close(so3 @ points, r.apply(points))
    back = interop.to_scipy(so3)
    assert back.as_quat().shape == r.as_quat().shape
    _close(back.as_quat(canonical=False), r.as_quat(canonical=False))
    _close(interop.to_scipy(gs.SO3.from_quaternion_xyzw(r.as_quat())).as_matrix(), r.as_matrix())


def test_scipy_with_semantics_gives_the_checked_orientation(rng: np.random.Generator) -> None:
    r = Rotation.from_quat(rng.normal(size=(4, 4)))
    orientation = interop.from_scipy(r, gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "b"))
    assert isinstance(orientation, gs.Orientation) and orientation.batch_axes == (4,)
    _close(interop.to_scipy(orientation).as_matrix(), r.as_matrix())
    with pytest.raises(gs.SemanticError):
        interop.from_scipy(r, gs.OrientationCoordinatesSemantics("a", "A", "b", "B", "c"))
    with pytest.raises(TypeError, match="OrientationCoordinatesSemantics"):
        interop.from_scipy(r, _pose_semantics())
    with pytest.raises(TypeError, match="semantics with a coordinate frame"):
        interop.from_scipy(r, gs.OrientationSemantics("a", "A", "b", "B"))


def test_scipy_bad_input_is_named() -> None:
    with pytest.raises(TypeError, match="scipy.spatial.transform.Rotation"):
        interop.from_scipy(np.eye(3))
    with pytest.raises(TypeError, match="SO3"):
        interop.to_scipy(gs.SE3.identity())


# -- jaxlie ---------------------------------------------------------------------------------


@pytest.mark.parametrize("batch", BATCHES, ids=str)
def test_jaxlie_round_trip_matrices_and_action(batch: tuple[int, ...], key: jax.Array) -> None:
    k1, k2 = jax.random.split(key)
    T = jaxlie.SE3.exp(2.0 * jax.random.normal(k1, (*batch, 6), dtype=jnp.float64))
    se3 = interop.from_jaxlie(T)
    assert isinstance(se3, gs.SE3) and se3.batch_axes == batch
    _close(se3.as_matrix(), T.as_matrix())
    points = jax.random.normal(k2, (*batch, 3), dtype=jnp.float64)
    _close(se3 @ points, T @ points)
    _close(interop.to_jaxlie(se3).wxyz_xyz, T.wxyz_xyz)
    R = T.rotation()
    so3 = interop.from_jaxlie(R)
    assert isinstance(so3, gs.SO3) and so3.batch_axes == batch
    _close(so3.as_matrix(), R.as_matrix())
    _close(interop.to_jaxlie(so3).wxyz, R.wxyz)
    _close(se3.log(), T.log())  # the same (v, omega) tangent order


def test_jaxlie_with_semantics_and_bad_input(key: jax.Array) -> None:
    T = jaxlie.SE3.exp(2.0 * jax.random.normal(key, (3, 6), dtype=jnp.float64))
    pose = interop.from_jaxlie(T, _pose_semantics())
    assert isinstance(pose, gs.Pose) and str(pose.semantics) == "Pose((a,[a])|A,(b,[b])|B,[b])"
    _close(interop.to_jaxlie(pose).as_matrix(), T.as_matrix())
    with pytest.raises(TypeError, match="OrientationCoordinatesSemantics"):
        interop.from_jaxlie(T.rotation(), _pose_semantics())
    with pytest.raises(ValueError, match="unit norm"):
        interop.from_jaxlie(jaxlie.SO3(wxyz=jnp.array([2.0, 0.0, 0.0, 0.0])))
    with pytest.raises(TypeError, match="jaxlie.SO3 or jaxlie.SE3"):
        interop.from_jaxlie(np.eye(4))
    with pytest.raises(TypeError, match="to_jaxlie"):
        interop.to_jaxlie(jnp.zeros(6))


# -- pinocchio ------------------------------------------------------------------------------


def test_pinocchio_se3_and_xyzquat_round_trips() -> None:
    M = pin.SE3.Random()
    se3 = interop.from_pinocchio(M)
    _close(se3.as_matrix(), M.homogeneous)
    _close(interop.to_pinocchio(se3).homogeneous, M.homogeneous)
    q = pin.SE3ToXYZQUAT(M)
    from_q = interop.from_pinocchio(np.asarray(q))
    _close(from_q.as_matrix(), pin.XYZQUATToSE3(q).homogeneous)
    _close(interop.to_pinocchio(from_q, as_="XYZQUAT"), q)
    batch = [pin.SE3.Random() for _ in range(4)]
    xyzquat = np.stack([pin.SE3ToXYZQUAT(m) for m in batch]).reshape(2, 2, 7)
    batched = interop.from_pinocchio(xyzquat)
    assert batched.batch_axes == (2, 2)
    _close(interop.to_pinocchio(batched, as_="XYZQUAT"), xyzquat)
    from_list = interop.from_pinocchio(batch, _pose_semantics())
    assert isinstance(from_list, gs.Pose) and from_list.batch_axes == (4,)
    for m, back in zip(batch, interop.to_pinocchio(from_list), strict=True):
        _close(back.homogeneous, m.homogeneous)
    # pinocchio's own containers: data.oMi of a model's forward kinematics (a StdVec_SE3).
    model = pin.buildSampleModelManipulator()
    data = model.createData()
    pin.forwardKinematics(model, data, pin.randomConfiguration(model))
    placements = interop.from_pinocchio(data.oMi)
    assert placements.batch_axes == (len(data.oMi),)
    for i, m in enumerate(data.oMi):
        _close(placements[i].as_matrix(), m.homogeneous)


def test_pinocchio_motion_and_force_keep_their_order_and_transport() -> None:
    """``M.act(motion)`` / ``M.act(force)`` (pinocchio's change of frame and point) equals our
    change_coordinate_frame then change_point of the Twist / Wrench read from pinocchio."""
    M_a_b = pin.SE3.Random()
    motion, force = pin.Motion.Random(), pin.Force.Random()
    twist = interop.from_pinocchio(motion, gs.TwistCoordinatesSemantics("b", "C", "D", "b"))
    wrench = interop.from_pinocchio(force, gs.WrenchCoordinatesSemantics("b", "C", "D", "b"))
    _close(twist.coordinates, motion.vector)
    _close(wrench.coordinates, force.vector)
    b_in_a = gs.Orientation(
        gs.OrientationCoordinatesSemantics("b", "C", "a", "C", "a"),
        interop.from_pinocchio(M_a_b).rotation(),
    )
    # Position of the new point a w.r.t. the old point b, in [a]: -(translation of M_a_b).
    a_from_b = gs.Position(
        gs.PositionCoordinatesSemantics("a", "C", "b", "C", "a"), -np.asarray(M_a_b.translation)
    )
    moved_twist = twist.change_coordinate_frame(b_in_a).change_point(a_from_b)
    moved_wrench = wrench.change_coordinate_frame(b_in_a).change_point(a_from_b)
    _close(moved_twist.coordinates, M_a_b.act(motion).vector)
    _close(moved_wrench.coordinates, M_a_b.act(force).vector)
    _close(interop.to_pinocchio(moved_twist).vector, M_a_b.act(motion).vector)
    _close(interop.to_pinocchio(moved_wrench).vector, M_a_b.act(force).vector)
    batch = interop.from_pinocchio([pin.Force.Random() for _ in range(3)])
    assert batch.shape == (3, 6)
    assert len(interop.to_pinocchio(batch, as_="Force")) == 3


def test_pinocchio_bad_input_is_named() -> None:
    with pytest.raises(TypeError, match="as_='Motion' or as_='Force'"):
        interop.to_pinocchio(jnp.zeros(6))
    with pytest.raises(TypeError, match="is a pin.Motion, not a pin.Force"):
        interop.to_pinocchio(
            gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "e"), jnp.zeros(6)), as_="Force"
        )
    with pytest.raises(TypeError, match="WrenchCoordinatesSemantics"):
        interop.from_pinocchio(pin.Force.Random(), gs.TwistCoordinatesSemantics("e", "C", "D", "e"))
    with pytest.raises(ValueError, match=r"\(\*batch, 7\)"):
        interop.from_pinocchio(np.zeros(6))
    with pytest.raises(ValueError, match="unit norm"):
        interop.from_pinocchio(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0]))
    with pytest.raises(TypeError, match="element 1"):
        interop.from_pinocchio([pin.SE3.Random(), pin.Motion.Random()])
    with pytest.raises(ValueError, match="one of"):
        interop.to_pinocchio(gs.SE3.identity(), as_="Matrix")
    with pytest.raises(ValueError, match="batch axes"):
        interop.to_pinocchio(gs.SE3.identity((2, 2)))


# -- ROS ------------------------------------------------------------------------------------


def _vec(x: float, y: float, z: float) -> dict[str, float]:
    return {"x": x, "y": y, "z": z}


def _quat(xyzw: np.ndarray) -> dict[str, float]:
    return dict(zip("xyzw", map(float, xyzw), strict=True))


def _header(frame_id: str) -> dict[str, Any]:
    return {"stamp": {"sec": 3, "nanosec": 4}, "frame_id": frame_id}


def _as_object(value: Any) -> Any:
    """A look-alike message object (attributes instead of keys)."""
    if isinstance(value, dict):
        return types.SimpleNamespace(**{k: _as_object(v) for k, v in value.items()})
    return value


def _ros_messages(rng: np.random.Generator) -> dict[str, dict[str, Any]]:
    xyzw = Rotation.random(rng=rng).as_quat(canonical=False)
    t, a = rng.normal(size=3), rng.normal(size=3)
    tf = {"translation": _vec(*t), "rotation": _quat(xyzw)}
    pose = {"position": _vec(*t), "orientation": _quat(xyzw)}
    twist = {"linear": _vec(*t), "angular": _vec(*a)}
    wrench = {"force": _vec(*t), "torque": _vec(*a)}
    return {
        "TransformStamped": {"header": _header("map"), "child_frame_id": "tool", "transform": tf},
        "PoseStamped": {"header": _header("map"), "pose": pose},
        "Transform": tf,
        "Pose": pose,
        "TwistStamped": {"header": _header("tool"), "twist": twist},
        "Twist": twist,
        "WrenchStamped": {"header": _header("tool"), "wrench": wrench},
        "Wrench": wrench,
    }


_ROS_LABELS = {
    "TransformStamped": ({}, "Pose((tool,[tool])|tool,(map,[map])|map,[map])"),
    "PoseStamped": ({"point": "tool"}, "Pose((tool,[tool])|tool,(map,[map])|map,[map])"),
    "Transform": (
        {"point": "tool", "frame_id": "map", "body": "T", "ref_body": "W"},
        "Pose((tool,[tool])|T,(map,[map])|W,[map])",
    ),
    "Pose": (
        {"point": "tool", "frame_id": "map"},
        "Pose((tool,[tool])|tool,(map,[map])|map,[map])",
    ),
    "TwistStamped": ({"ref_body": "W"}, "Twist(tool|tool,W,[tool])"),
    "Twist": ({"frame_id": "base", "point": "e", "ref_body": "W"}, "Twist(e|e,W,[base])"),
    "WrenchStamped": ({"ref_body": "env", "body": "B"}, "Wrench(tool|B,env,[tool])"),
    "Wrench": ({"frame_id": "tool", "ref_body": "env"}, "Wrench(tool|tool,env,[tool])"),
}


@pytest.mark.parametrize("kind", list(_ROS_LABELS))
@pytest.mark.parametrize("form", ["dict", "object"])
def test_ros_messages_to_relations_and_back(kind: str, form: str, rng: np.random.Generator) -> None:
    message = _ros_messages(rng)[kind]
    kwargs, expected = _ROS_LABELS[kind]
    msg = message if form == "dict" else _as_object(message)
    assert interop.message_type(msg) == kind
    relation = interop.from_ros(msg, **kwargs)
    assert str(relation.semantics) == expected
    body = message.get("transform") or message.get("pose") or message.get("twist")
    body = body or message.get("wrench") or message
    if isinstance(relation, gs.Pose):
        # The ROS quaternion is xyzw, as scipy's: the same rotation matrix.
        rotation = body.get("rotation") or body.get("orientation")
        xyzw = [rotation[c] for c in "xyzw"]
        _close(relation.coordinates.rotation().as_matrix(), Rotation.from_quat(xyzw).as_matrix())
        translation = body.get("translation") or body.get("position")
        _close(relation.coordinates.translation(), [translation[c] for c in "xyz"])
    else:
        first, second = list(body.values())
        _close(relation.coordinates, [first[c] for c in "xyz"] + [second[c] for c in "xyz"])
    back = interop.to_ros(relation, kind, as_dict=True)
    if "header" in message:
        message = {**message, "header": {**message["header"], "stamp": {"sec": 0, "nanosec": 0}}}
    assert back.keys() == message.keys()
    _close_tree(back, message)
    again = interop.from_ros(interop.to_ros(relation, kind), **kwargs)
    assert again.semantics == relation.semantics
    _close(np.asarray(_coordinates_array(again)), _coordinates_array(relation))


def _close_tree(a: Any, b: Any) -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _close_tree(a[k], b[k])
    elif isinstance(a, str):
        assert a == b
    else:
        assert abs(a - b) <= TOL * (1 + abs(b))


def _coordinates_array(relation: gs.Relation) -> Any:
    c = relation.coordinates
    return c.parameters() if isinstance(c, gs.SE3) else c


def test_to_ros_defaults_batches_stamps_and_the_rclpy_path(
    monkeypatch: pytest.MonkeyPatch, key: jax.Array
) -> None:
    pose = gs.Pose(_pose_semantics("tool", "map"), gs.SE3.sample_uniform(key, (3,)))
    messages = interop.to_ros(pose, stamp={"sec": 7, "nanosec": 8})
    assert len(messages) == 3
    for i, msg in enumerate(messages):
        assert (msg.header.frame_id, msg.child_frame_id) == ("map", "tool")
        assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (7, 8)
        back = interop.from_ros(msg, body="TOOL", ref_body="MAP")
        assert back.semantics == pose.semantics
        _close(back.coordinates.as_matrix(), pose.coordinates[i].as_matrix())

    # With geometry_msgs importable, to_ros fills its message classes.
    class Vector3:
        def __init__(self) -> None:
            self.x = self.y = self.z = 0.0

    class Quaternion(Vector3):
        def __init__(self) -> None:
            super().__init__()
            self.w = 1.0

    class Transform:
        def __init__(self) -> None:
            self.translation, self.rotation = Vector3(), Quaternion()

    class Header:
        def __init__(self) -> None:
            self.stamp, self.frame_id = types.SimpleNamespace(sec=0, nanosec=0), ""

    class TransformStamped:
        def __init__(self) -> None:
            self.header, self.child_frame_id, self.transform = Header(), "", Transform()

    module = types.ModuleType("geometry_msgs.msg")
    module.TransformStamped = TransformStamped  # type: ignore[attr-defined]
    package = types.ModuleType("geometry_msgs")
    package.msg = module  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "geometry_msgs", package)
    monkeypatch.setitem(sys.modules, "geometry_msgs.msg", module)
    msg = interop.to_ros(pose[1])
    assert isinstance(msg, TransformStamped) and msg.child_frame_id == "tool"
    _close(
        [msg.transform.rotation.w, msg.transform.rotation.x], pose.coordinates[1].parameters()[:2]
    )


def test_ros_bad_messages_are_named(rng: np.random.Generator) -> None:
    messages = _ros_messages(rng)
    tf = messages["TransformStamped"]
    broken = {**tf, "transform": {"translation": tf["transform"]["translation"]}}
    with pytest.raises(TypeError, match="not a geometry_msgs message"):
        interop.from_ros({"header": tf["header"], "child_frame_id": "x"})
    broken = {**tf, "transform": {**tf["transform"], "rotation": {"x": 0.0, "y": 0.0, "z": 0.0}}}
    with pytest.raises(ValueError, match="missing the field 'transform.rotation.w'"):
        interop.from_ros(broken)
    zero = {**tf, "transform": {**tf["transform"], "rotation": _quat(np.zeros(4))}}
    with pytest.raises(ValueError, match="transform.rotation.*unit norm"):
        interop.from_ros(zero)
    with pytest.raises(ValueError, match="header.frame_id' is empty"):
        interop.from_ros({**tf, "header": _header("")})
    with pytest.raises(TypeError, match="must be a number"):
        interop.from_ros(
            {**messages["Twist"], "linear": _vec("1", 0, 0)}, frame_id="a", ref_body="W"
        )  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="contradicts the message's child_frame_id"):
        interop.from_ros(tf, point="other")
    with pytest.raises(ValueError, match="pass point="):
        interop.from_ros(messages["PoseStamped"])
    with pytest.raises(ValueError, match="pass frame_id="):
        interop.from_ros(messages["Pose"], point="tool")
    with pytest.raises(ValueError, match="pass ref_body="):
        interop.from_ros(messages["WrenchStamped"])
    with pytest.raises(ValueError, match="label"):
        interop.from_ros({**tf, "child_frame_id": "a|b"})
    twist = interop.from_ros(messages["TwistStamped"], ref_body="W")
    with pytest.raises(ValueError, match="converts to one of"):
        interop.to_ros(twist, "Pose")
    with pytest.raises(TypeError, match="no geometry_msgs type"):
        interop.to_ros(
            gs.Position(gs.PositionCoordinatesSemantics("a", "A", "b", "B", "b"), jnp.zeros(3))
        )
    with pytest.raises(TypeError, match="needs a Pose, Twist or Wrench relation"):
        interop.to_ros(gs.SE3.identity())  # type: ignore[arg-type]
