"""ROS 2 ``geometry_msgs`` <-> relations; the frame ids of a message become semantics.

Accepted messages: rclpy message objects when ROS is installed, or *any* object with the same
attribute names, or a ``dict`` with the same keys (nested as the message; rosbridge / JSON
shape). The message type is recognised by its fields:

- ``TransformStamped`` (``header.frame_id``, ``child_frame_id``, ``transform.translation``,
  ``transform.rotation``), ``PoseStamped`` (``header.frame_id``, ``pose.position``,
  ``pose.orientation``), ``Transform`` and ``Pose``: a Pose;
- ``TwistStamped`` (``header.frame_id``, ``twist.linear``, ``twist.angular``) and ``Twist``:
  a Twist ``(v, omega)``;
- ``WrenchStamped`` (``header.frame_id``, ``wrench.force``, ``wrench.torque``) and
  ``Wrench``: a Wrench ``(f, tau)``.

Labels (see [`from_ros`][]): a transform from ``header.frame_id`` (parent) to
``child_frame_id`` (child) is ``T_parent_child`` (``p_parent = T @ p_child``), so it is the
Pose of the child w.r.t. the parent, ``Pose((child,[child])|child,(parent,[parent])|parent,
[parent])`` — bodies default to the frame names. A stamped twist's or wrench's
``header.frame_id`` is its coordinate frame. Quaternions are ``xyzw`` in ROS; they are read
into this library's ``wxyz`` through ``SE3.from_quaternion_xyzw`` (non-unit: ``ValueError``).
"""

import types
import warnings
from collections.abc import Mapping
from typing import Any, cast

import jax.numpy as jnp
import numpy as np

from geosem_jax._relations import Pose, Relation, Twist, Wrench
from geosem_jax._se3 import SE3
from geosem_jax._semantics import (
    PoseCoordinatesSemantics,
    TwistCoordinatesSemantics,
    WrenchCoordinatesSemantics,
)
from geosem_jax._so3 import SO3
from geosem_jax.interop._common import conversion_error, native_coordinates

# message type -> (fields that identify it, relation); stamped types first.
_MESSAGES: dict[str, tuple[tuple[str, ...], type[Relation]]] = {
    "TransformStamped": (("header", "child_frame_id", "transform"), Pose),
    "PoseStamped": (("header", "pose"), Pose),
    "TwistStamped": (("header", "twist"), Twist),
    "WrenchStamped": (("header", "wrench"), Wrench),
    "Transform": (("translation", "rotation"), Pose),
    "Pose": (("position", "orientation"), Pose),
    "Twist": (("linear", "angular"), Twist),
    "Wrench": (("force", "torque"), Wrench),
}
# The body of each message type: where its 3+3 numbers are, and what they mean.
_BODY = {
    "TransformStamped": ("transform", "translation", "rotation"),
    "PoseStamped": ("pose", "position", "orientation"),
    "Transform": ("", "translation", "rotation"),
    "Pose": ("", "position", "orientation"),
    "TwistStamped": ("twist", "linear", "angular"),
    "Twist": ("", "linear", "angular"),
    "WrenchStamped": ("wrench", "force", "torque"),
    "Wrench": ("", "force", "torque"),
}
_DEFAULT_MESSAGE = {Pose: "TransformStamped", Twist: "TwistStamped", Wrench: "WrenchStamped"}


def _has(msg: Any, field: str) -> bool:
    return field in msg if isinstance(msg, Mapping) else hasattr(msg, field)


def _get(msg: Any, path: str, kind: str) -> Any:
    value = msg
    for field in path.split("."):
        if not _has(value, field):
            raise ValueError(f"geometry_msgs/{kind} message is missing the field '{path}'")
        value = value[field] if isinstance(value, Mapping) else getattr(value, field)
    return value


def _float_precision(values: np.ndarray, path: str, kind: str) -> Any:
    """``values`` (float64 message fields) in JAX's float dtype, with a ``ValueError`` naming
    the field where they overflow it and a warning where float32 rounds them by more than
    0.1 mm (issue 28.6: a ROS translation 500123.456 came back as 500123.469)."""
    dtype = np.dtype(jnp.result_type(float))
    with np.errstate(over="ignore"):
        converted = values.astype(dtype)
    if not np.all(np.isfinite(converted)):
        raise ValueError(
            f"geometry_msgs/{kind} field '{path}': {values.tolist()} overflows {dtype.name}"
        )
    error = float(np.max(np.abs(converted.astype(np.float64) - values), initial=0.0))
    if error > 1e-4:
        warnings.warn(
            f"geometry_msgs/{kind} field '{path}': {values.tolist()} is rounded by up to "
            f"{error:.3g} in {dtype.name}; enable jax_enable_x64 for float64 coordinates, or "
            "express the pose w.r.t. a nearer frame",
            RuntimeWarning,
            stacklevel=3,
        )
    return jnp.asarray(converted)


def _number(msg: Any, path: str, kind: str) -> float:
    value = _get(msg, path, kind)
    if isinstance(value, complex | np.complexfloating):
        raise TypeError(
            f"geometry_msgs/{kind} field '{path}' must be a real number, got complex {value!r}"
        )
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise TypeError(
            f"geometry_msgs/{kind} field '{path}' must be a number, got {type(value).__name__}"
        )
    return float(value)


def _numbers(msg: Any, prefix: str, names: str, kind: str) -> list[float]:
    return [_number(msg, f"{prefix}.{name}", kind) for name in names]


def _frame_id(msg: Any, path: str, kind: str) -> str:
    value = _get(msg, path, kind)
    if not isinstance(value, str):
        raise TypeError(f"geometry_msgs/{kind} field '{path}' must be a str, got {value!r}")
    if not value:
        raise ValueError(f"geometry_msgs/{kind} field '{path}' is empty; a frame id is needed")
    return value


def message_type(msg: Any) -> str:
    """The ``geometry_msgs`` type name of ``msg``, recognised by its fields (see the table)."""
    for kind, (fields, _relation) in _MESSAGES.items():
        if all(_has(msg, field) for field in fields):
            return kind
    raise TypeError(
        f"from_ros: {type(msg).__name__} is not a geometry_msgs message or look-alike: expected "
        "the fields of one of " + ", ".join(_MESSAGES) + " (an object or a dict)"
    )


def _agree(name: str, given: str | None, from_message: str | None, kind: str, path: str) -> str:
    """A label the message may name (``path``) and the caller may give; they must agree."""
    if from_message is None:
        if given is None:
            raise ValueError(
                f"from_ros: a geometry_msgs/{kind} does not name its {name}; pass {name}=..."
            )
        return given
    if given is not None and given != from_message:
        raise ValueError(
            f"from_ros: {name}={given!r} contradicts the message's {path} {from_message!r}"
        )
    return from_message


def from_ros(
    msg: Any,
    *,
    point: str | None = None,
    body: str | None = None,
    ref_body: str | None = None,
    frame_id: str | None = None,
) -> Relation:
    """The relation of a ``geometry_msgs`` message (object or dict), labelled by its frame ids.

    Poses (``TransformStamped``, ``PoseStamped``, ``Transform``, ``Pose``) give
    ``Pose((point,[point])|body,(ref,[ref])|ref_body,[ref])`` with coordinates ``T_ref_point``:

    - ``ref`` is ``header.frame_id``; an unstamped message needs ``frame_id=``;
    - ``point`` is ``child_frame_id`` of a ``TransformStamped``; other poses need ``point=``;
    - ``body`` defaults to ``point``, ``ref_body`` to ``ref`` (one body per frame, as a URDF).

    Twists and wrenches (``TwistStamped``, ``WrenchStamped``, ``Twist``, ``Wrench``) give
    ``Twist(point|body,ref_body,[frame])`` / ``Wrench(point|body,ref_body,[frame])``:

    - ``frame`` is ``header.frame_id``; an unstamped message needs ``frame_id=``;
    - ``point`` defaults to ``frame`` (the velocity of, or the moment about, the frame's
      origin: ROS's convention), ``body`` to ``point``;
    - ``ref_body`` must be given (a twist's reference body / the body exerting a wrench is
      named by no message field), else ``ValueError``.

    A label given both by the message and by the caller must agree (``ValueError``); a
    missing field or empty frame id is a ``ValueError`` naming the field, a non-number a
    ``TypeError``, a non-unit quaternion a ``ValueError``.
    """
    kind = message_type(msg)
    relation = _MESSAGES[kind][1]
    stamped = kind.endswith("Stamped")
    header = _frame_id(msg, "header.frame_id", kind) if stamped else None
    frame = _agree("frame_id", frame_id, header, kind, "header.frame_id")
    prefix, linear, angular = _BODY[kind]
    where = f"{prefix}." if prefix else ""
    if relation is Pose:
        child = _frame_id(msg, "child_frame_id", kind) if kind == "TransformStamped" else None
        point = _agree("point", point, child, kind, "child_frame_id")
        xyz = _numbers(msg, where + linear, "xyz", kind)
        xyzw = _numbers(msg, where + angular, "xyzw", kind)
        try:
            rotation = SO3.from_quaternion_xyzw(jnp.asarray(xyzw))
        except ValueError as error:
            error = conversion_error(error, f"geometry_msgs/{kind}")
            raise ValueError(f"geometry_msgs/{kind} field '{where}{angular}': {error}") from None
        translation = _float_precision(np.asarray(xyz), f"{where}{linear}", kind)
        try:
            se3 = SE3.from_rotation_translation(rotation, translation)
        except ValueError as error:
            raise ValueError(f"geometry_msgs/{kind} field '{where}{linear}': {error}") from None
        semantics = PoseCoordinatesSemantics(
            point, point, body or point, frame, frame, ref_body or frame, frame
        )
        return Pose(semantics, se3)
    point = point or frame
    if ref_body is None:
        raise ValueError(
            f"from_ros: a geometry_msgs/{kind} does not name the reference body of its "
            f"{relation.__name__.lower()}; pass ref_body=..."
        )
    six = _numbers(msg, where + linear, "xyz", kind) + _numbers(msg, where + angular, "xyz", kind)
    semantics_class = TwistCoordinatesSemantics if relation is Twist else WrenchCoordinatesSemantics
    values = np.asarray(six)
    _float_precision(values[:3], where + linear, kind)
    _float_precision(values[3:], where + angular, kind)
    return relation(semantics_class(point, body or point, ref_body, frame), values)


def _message_dict(relation: Relation, kind: str, stamp: Any) -> dict[str, Any]:
    """The message of an unbatched relation as nested dicts of ``float``/``str``."""
    prefix, linear, angular = _BODY[kind]
    s = relation.semantics
    c = native_coordinates(relation)
    if isinstance(c, SE3):
        xyz = np.asarray(c.translation(), dtype=np.float64)
        xyzw = np.asarray(c.as_quaternion_xyzw(), dtype=np.float64)
        content = {
            linear: dict(zip("xyz", map(float, xyz), strict=True)),
            angular: dict(zip("xyzw", map(float, xyzw), strict=True)),
        }
    else:
        six = np.asarray(c, dtype=np.float64)
        content = {
            linear: dict(zip("xyz", map(float, six[:3]), strict=True)),
            angular: dict(zip("xyz", map(float, six[3:]), strict=True)),
        }
    if not kind.endswith("Stamped"):
        return content
    message: dict[str, Any] = {
        "header": {"stamp": _stamp(stamp), "frame_id": s.coordinate_frame},
        prefix: content,
    }
    if kind == "TransformStamped":
        message["child_frame_id"] = cast(PoseCoordinatesSemantics, s).point
    return message


def _stamp(stamp: Any) -> dict[str, int]:
    if stamp is None:
        return {"sec": 0, "nanosec": 0}
    sec, nanosec = (_get(stamp, field, "Time") for field in ("sec", "nanosec"))
    if not all(
        isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in (sec, nanosec)
    ):
        raise TypeError(f"to_ros: stamp.sec and stamp.nanosec must be integers, got {stamp!r}")
    return {"sec": int(sec), "nanosec": int(nanosec)}


def _geometry_msgs() -> Any:
    try:
        import geometry_msgs.msg
    except ImportError:
        return None
    return geometry_msgs.msg


def _fill(target: Any, values: Mapping[str, Any]) -> Any:
    for field, value in values.items():
        if isinstance(value, Mapping):
            _fill(getattr(target, field), value)
        else:
            setattr(target, field, value)
    return target


def _namespace(values: Mapping[str, Any]) -> types.SimpleNamespace:
    return types.SimpleNamespace(
        **{k: _namespace(v) if isinstance(v, Mapping) else v for k, v in values.items()}
    )


def to_ros(
    relation: Relation, as_: str | None = None, *, as_dict: bool = False, stamp: Any = None
) -> Any:
    """The ``geometry_msgs`` message of a Pose, Twist or Wrench (a list for one batch axis).

    ``as_`` names the message type: a Pose gives ``"TransformStamped"`` (default: both frame
    ids survive), ``"PoseStamped"``, ``"Transform"`` or ``"Pose"``; a Twist
    ``"TwistStamped"`` (default) or ``"Twist"``; a Wrench ``"WrenchStamped"`` (default) or
    ``"Wrench"``. ``header.frame_id`` is the coordinate frame, ``child_frame_id`` the Pose's
    point; bodies and a twist's or wrench's point have no field and are dropped
    (``from_ros(to_ros(x), point=..., body=..., ref_body=...)`` restores them).
    ``header.stamp`` is ``stamp`` (anything with ``sec``/``nanosec``) or zero.

    Returns rclpy messages when ``geometry_msgs`` is importable, else a
    ``types.SimpleNamespace`` tree with the same attribute names; ``as_dict=True`` returns
    nested dicts (the rosbridge/JSON form) in either case.
    """
    if not isinstance(relation, Relation):
        raise TypeError(
            f"to_ros needs a Pose, Twist or Wrench relation (its semantics give the frame ids), "
            f"got {type(relation).__name__}"
        )
    default = _DEFAULT_MESSAGE.get(type(relation))
    if default is None:
        raise TypeError(
            f"to_ros converts a Pose, Twist or Wrench; a {type(relation).__name__} has no "
            "geometry_msgs type"
        )
    kind = as_ or default
    allowed = [k for k, (_fields, r) in _MESSAGES.items() if r is type(relation)]
    if kind not in allowed:
        raise ValueError(
            f"to_ros: a {type(relation).__name__} converts to one of {allowed}, got {kind!r}"
        )
    batch = relation.batch_axes
    if len(batch) > 1:
        raise ValueError(
            f"to_ros gives one message, or a list for one batch axis; got batch axes {batch}"
        )
    elements = [relation[i] for i in range(batch[0])] if batch else [relation]
    dicts = [_message_dict(element, kind, stamp) for element in elements]
    module = None if as_dict else _geometry_msgs()
    if as_dict:
        messages: list[Any] = dicts
    elif module is not None:
        messages = [_fill(getattr(module, kind)(), d) for d in dicts]
    else:
        messages = [_namespace(d) for d in dicts]
    return messages if batch else messages[0]
