"""The semantics classes: coordinate-free ``XSemantics`` and ``XCoordinatesSemantics``.

Each class is declared by one statement naming its kind, ``class PoseSemantics(Semantics,
kind="Pose")``; its fields (in positional-argument order), label attributes, printed
notation and operation methods come from the kind's entry in `geosem_jax._kinds.KINDS`.

Objects hold label names only (no arrays). They are frozen, compare by value (the class
included), are hashable with the hash computed once, and print in the paper's notation, e.g.
``Pose((a,[a])|C,(b,[b])|D)`` or ``Pose((a,[a])|C,(b,[b])|D,[b])``. Every class is a JAX
pytree node without children whose aux data is the object itself, so semantics pass through
``jax.jit`` / ``jax.eval_shape`` unchanged and take part in the jit cache key. The operation
methods delegate to the rules of `geosem_jax._rules`, written once for both levels.
"""

import inspect
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar, cast

import jax

from geosem_jax import _kinds, _rules
from geosem_jax._kinds import KINDS, Kind
from geosem_jax._labels import validate_label, validate_labels

__all__ = [
    "AngularAccelerationCoordinatesSemantics",
    "AngularAccelerationSemantics",
    "AngularVelocityCoordinatesSemantics",
    "AngularVelocitySemantics",
    "CoordinatesSemantics",
    "ForceCoordinatesSemantics",
    "ForceSemantics",
    "LinearAccelerationCoordinatesSemantics",
    "LinearAccelerationSemantics",
    "LinearVelocityCoordinatesSemantics",
    "MomentumCoordinatesSemantics",
    "MomentumSemantics",
    "LinearVelocitySemantics",
    "OrientationCoordinatesSemantics",
    "OrientationSemantics",
    "PoseCoordinatesSemantics",
    "PoseSemantics",
    "PositionCoordinatesSemantics",
    "PositionSemantics",
    "SEMANTICS_CLASSES",
    "Semantics",
    "SpatialAccelerationCoordinatesSemantics",
    "SpatialAccelerationSemantics",
    "SpatialInertiaCoordinatesSemantics",
    "SpatialInertiaSemantics",
    "TorqueCoordinatesSemantics",
    "TorqueSemantics",
    "TwistCoordinatesSemantics",
    "TwistSemantics",
    "WrenchCoordinatesSemantics",
    "WrenchSemantics",
    "semantics_class",
]

_S = TypeVar("_S", bound="Semantics")


class Slotted(type):
    """Metaclass giving every class empty ``__slots__`` unless it declares its own, so that no
    instance of a semantics or relation class has a ``__dict__`` (they are frozen and cheap)."""

    def __new__(mcs, name: str, bases: tuple[type, ...], namespace: dict[str, Any], **kw: Any):
        namespace.setdefault("__slots__", ())
        return super().__new__(mcs, name, bases, namespace, **kw)


# --------------------------------------------------------------------------- operation methods
# The methods a kind gets from its ``operations`` (see ``_kinds.OPERATIONS``); each is the
# rule of ``_rules``, which checks the arguments and infers the semantics of the result.
# (``@`` is ``Semantics.__matmul__``, which reads the table too.)


def _change_point(self: "Semantics", position: "Semantics") -> Any:
    """Return the same relation at the point of ``position`` (the new point w.r.t. this one)."""
    return _rules.change_point_semantics(self, position)


def _change_coordinate_frame(self: "Semantics", orientation: "Semantics") -> Any:
    """Return this relation expressed in the reference orientation frame of ``orientation``
    (the orientation of the current coordinate frame w.r.t. the new one)."""
    return _rules.change_coordinate_frame_semantics(self, orientation)


def _integrate(self: "Semantics", dt: Any = 1.0) -> Any:
    """Return the semantics ``Pose((e,[e])|C,(e,[e])|D,[e])`` of integrating this twist.

    ``dt`` does not enter the semantics; it is accepted for symmetry with the relation.
    """
    del dt
    return _rules.integrate_semantics(self)


# operation -> (method name, function, coordinate level only)
_METHODS: dict[str, tuple[str, Callable[..., Any], bool]] = {
    "change_point": ("change_point", _change_point, False),
    "change_coordinate_frame": ("change_coordinate_frame", _change_coordinate_frame, True),
    "integrate": ("integrate", _integrate, True),
}


def _label_property(index: int, role: str) -> property:
    return property(lambda self: self._labels[index], doc=f"The {role} label.")


def _flatten(obj: "Semantics") -> tuple[tuple[()], "Semantics"]:
    """Pytree flatten: no children, the object itself is the aux data."""
    return (), obj


def _unflatten(aux: "Semantics", children: Any) -> "Semantics":
    """Pytree unflatten: the aux data is the object."""
    return aux


# --------------------------------------------------------------------------- base classes


class Semantics(metaclass=Slotted):
    """Base class of all semantics objects (coordinate-free and coordinate semantics).

    Class attributes:
        kind: the relation type, e.g. ``"Pose"``.
        spec: its `Kind` entry.
        is_coordinate: whether the class carries a coordinate frame.
        fields: the label roles in positional-argument order.
    """

    __slots__ = ("_labels", "_hash", "_str")

    kind: ClassVar[str] = ""
    spec: ClassVar[Kind]
    is_coordinate: ClassVar[bool] = False
    fields: ClassVar[tuple[str, ...]] = ()
    coordinate_class: ClassVar[type["CoordinatesSemantics"]]

    _labels: tuple[str, ...]
    _hash: int
    _str: str | None

    if TYPE_CHECKING:  # the label attributes (point, body, ...) are derived from the kind

        def __getattr__(self, role: str) -> str: ...

    def __init_subclass__(cls, kind: str | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if kind is None:
            return  # an abstract base (CoordinatesSemantics)
        spec = KINDS[kind]
        cls.kind, cls.spec = kind, spec
        cls.fields = spec.fields + (("coordinate_frame",) if cls.is_coordinate else ())
        for index, role in enumerate(cls.fields):
            setattr(cls, role, _label_property(index, role))
        cls.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
            [
                inspect.Parameter(role, inspect.Parameter.POSITIONAL_OR_KEYWORD)
                for role in cls.fields
            ]
        )
        for operation in spec.operations:
            if operation in _METHODS:
                name, function, coordinate_only = _METHODS[operation]
                if cls.is_coordinate or not coordinate_only:
                    setattr(cls, name, function)
        _kinds.register(cls)
        jax.tree_util.register_pytree_node(cls, _flatten, _unflatten)

    def __init__(self, *labels: str, **named: str) -> None:
        if named or len(labels) != len(self.fields):
            bound = type(self).__signature__.bind(*labels, **named)  # type: ignore[attr-defined]
            labels = tuple(bound.arguments[role] for role in self.fields)
        self._setup(validate_labels(labels, self.fields))

    def _setup(self, labels: tuple[str, ...]) -> None:
        """Store already validated ``labels`` and the cached hash."""
        set_ = object.__setattr__
        set_(self, "_labels", labels)
        set_(self, "_hash", hash((self.kind, self.is_coordinate, labels)))
        set_(self, "_str", None)

    @classmethod
    def _new(cls: type[_S], labels: tuple[str, ...]) -> _S:
        """Build an object from already validated labels (internal fast path)."""
        obj = object.__new__(cls)
        obj._setup(labels)
        return obj

    @classmethod
    def from_labels(cls: type[_S], labels: Mapping[str, str]) -> _S:
        """Build an object from a mapping role -> label, e.g. ``{"point": "a", ...}``."""
        missing = [name for name in cls.fields if name not in labels]
        extra = [name for name in labels if name not in cls.fields]
        if missing or extra:
            raise TypeError(
                f"{cls.__name__} takes the labels {', '.join(cls.fields)}"
                + (f"; missing {', '.join(missing)}" if missing else "")
                + (f"; unexpected {', '.join(extra)}" if extra else "")
            )
        return cls(*(labels[name] for name in cls.fields))

    @property
    def labels(self) -> tuple[str, ...]:
        """The label names in positional-argument order."""
        return self._labels

    def as_dict(self) -> dict[str, str]:
        """Return the mapping role -> label name."""
        return dict(zip(self.fields, self._labels, strict=True))

    def replace(self: _S, **changes: str) -> _S:
        """Return a copy with some labels replaced (validated), e.g. ``s.replace(body="B")``."""
        unknown = [name for name in changes if name not in self.fields]
        if unknown:
            raise TypeError(f"{type(self).__name__} has no label {', '.join(unknown)}")
        values = self.as_dict()
        values.update(changes)
        return type(self).from_labels(values)

    def with_coordinate_frame(self, coordinate_frame: str) -> "CoordinatesSemantics":
        """Return the coordinate semantics of this relation expressed in ``coordinate_frame``."""
        frame = validate_label(coordinate_frame, "coordinate_frame")
        base = self.semantics if isinstance(self, CoordinatesSemantics) else self
        return base.coordinate_class._wrap(base, frame)

    def _format(self) -> str:
        """The paper's notation, from the kind's template."""
        return self.spec.notation.format(**self.as_dict())

    def __matmul__(self, other: object) -> Any:
        """The strict matrix-order composition ``x @ y`` of the kinds with the ``matmul``
        operation: the point part of ``x`` is the reference part of ``y``; the result is
        ``y``'s point part w.r.t. ``x``'s reference part."""
        if self.kind == "SpatialInertia" and _kinds.is_semantics(other):
            return _rules.momentum_semantics(self, other)
        if not self.spec.has("matmul") or not _kinds.is_semantics(other):
            return NotImplemented
        return _rules.matmul_semantics(self, other)

    def inverse(self: _S) -> _S:
        """Return the semantics of the inverse relation (see ``inverse_semantics``)."""
        return cast(_S, _rules.inverse_semantics(self))

    def __str__(self) -> str:
        text = self._str
        if text is None:
            text = self._format()
            object.__setattr__(self, "_str", text)
        return text

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(map(repr, self._labels))})"

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not type(self):
            return NotImplemented
        other = cast(Semantics, other)
        return self._hash == other._hash and self._labels == other._labels

    def __hash__(self) -> int:
        return self._hash

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} is frozen: cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} is frozen: cannot delete {name!r}")

    def __reduce__(self) -> tuple[type, tuple[str, ...]]:
        return (type(self), self._labels)

    def __copy__(self: _S) -> _S:
        return self

    def __deepcopy__(self: _S, memo: dict[int, Any]) -> _S:
        return self


class CoordinatesSemantics(Semantics):
    """Base class of the coordinate semantics: a coordinate-free semantics plus a frame.

    Attributes:
        semantics: the coordinate-free semantics object.
        coordinate_frame: the frame in which the coordinates are expressed.

    The label attributes of ``semantics`` are available directly on the object too.
    """

    __slots__ = ("semantics",)

    is_coordinate: ClassVar[bool] = True
    semantics_class: ClassVar[type[Semantics]]

    semantics: Semantics
    coordinate_frame: str

    def __init_subclass__(cls, kind: str | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(kind=kind, **kwargs)
        if kind is not None:
            free = _kinds.class_of(kind, False)
            cls.semantics_class, free.coordinate_class = free, cls
            if "ref_body" in cls.spec.ref_part and len(cls.spec.ref_part) > 1:
                cls.between = classmethod(_between)  # type: ignore[attr-defined]
            elif "point" in cls.spec.shared:
                cls.at = classmethod(_at)  # type: ignore[attr-defined]

    def _setup(self, labels: tuple[str, ...]) -> None:
        super()._setup(labels)
        object.__setattr__(self, "semantics", self.semantics_class._new(labels[:-1]))

    @classmethod
    def _wrap(cls, semantics: Semantics, coordinate_frame: str) -> Any:
        """Build from a coordinate-free object and an (already validated) frame (internal)."""
        obj = object.__new__(cls)
        Semantics._setup(obj, semantics._labels + (coordinate_frame,))
        object.__setattr__(obj, "semantics", semantics)
        return obj

    def _with_frame(self: _S, coordinate_frame: str) -> _S:
        """Return a copy with another (already validated) coordinate frame (internal)."""
        return self._new(self._labels[:-1] + (coordinate_frame,))

    def _format(self) -> str:
        inner = str(self.semantics)
        return f"{inner[:-1]},[{self.coordinate_frame}])"


# --------------------------------------------------------------------------- shorthands


def _between(
    cls: type[CoordinatesSemantics],
    frame: str,
    ref_frame: str,
    *,
    body: str | None = None,
    ref_body: str | None = None,
    coordinate_frame: str | None = None,
) -> Any:
    """The semantics of frame ``frame`` w.r.t. frame ``ref_frame``, expressed in ``ref_frame``.

    ``PoseCoordinatesSemantics.between("obj", "cam", body="Object", ref_body="Camera")`` is
    ``Pose((obj,[obj])|Object,(cam,[cam])|Camera,[cam])``: each frame stands for its point
    and its orientation frame, ``body`` and ``ref_body`` default to the frames' names and
    the coordinate frame to ``ref_frame`` (another one, ``coordinate_frame=``, only
    for Positions: SO3/SE3 coordinates need the reference frame). The labels are validated
    as by the long form.
    """
    ends = {"": frame, "ref_": ref_frame}
    bodies = {
        "": frame if body is None else body,
        "ref_": ref_frame if ref_body is None else ref_body,
    }
    labels = []
    for role in cls.fields[:-1]:
        prefix = "ref_" if role.startswith("ref_") else ""
        labels.append(bodies[prefix] if role.endswith("body") else ends[prefix])
    return cls(*labels, ref_frame if coordinate_frame is None else coordinate_frame)


def _at(
    cls: type[CoordinatesSemantics],
    point: str,
    body: str,
    ref_body: str,
    *,
    coordinate_frame: str | None = None,
) -> Any:
    """The semantics of a velocity, force or screw of ``body`` w.r.t. ``ref_body`` at
    ``point``, expressed in ``coordinate_frame`` (default: the frame whose origin is
    ``point``, as ``integrate`` needs): ``TwistCoordinatesSemantics.at("e", "C", "D")`` is
    ``Twist(e|C,D,[e])``. The labels are validated as by the long form."""
    return cls(point, body, ref_body, point if coordinate_frame is None else coordinate_frame)


# --------------------------------------------------------------------------- the 24 classes


class PositionSemantics(Semantics, kind="Position"):
    """Position of point ``point`` of ``body`` w.r.t. point ``ref_point`` of ``ref_body``."""


class OrientationSemantics(Semantics, kind="Orientation"):
    """Orientation of frame ``orientation_frame`` of ``body`` w.r.t. a frame of ``ref_body``."""


class PoseSemantics(Semantics, kind="Pose"):
    """Pose of frame (``point``, [``orientation_frame``]) of ``body`` w.r.t. one of ``ref_body``."""


class LinearVelocitySemantics(Semantics, kind="LinearVelocity"):
    """Linear velocity of point ``point`` of ``body`` w.r.t. ``ref_body``."""


class AngularVelocitySemantics(Semantics, kind="AngularVelocity"):
    """Angular velocity of ``body`` w.r.t. ``ref_body``."""


class TwistSemantics(Semantics, kind="Twist"):
    """Twist of ``body`` w.r.t. ``ref_body``, linear velocity taken at point ``point``."""


class ForceSemantics(Semantics, kind="Force"):
    """Force exerted by ``ref_body`` on ``body``, applied at point ``point`` of ``body``."""


class TorqueSemantics(Semantics, kind="Torque"):
    """Pure torque exerted by ``ref_body`` on ``body``."""


class WrenchSemantics(Semantics, kind="Wrench"):
    """Wrench exerted by ``ref_body`` on ``body``: force plus moment about point ``point``."""


class SpatialAccelerationSemantics(Semantics, kind="SpatialAcceleration"):
    """Spatial acceleration of ``body`` w.r.t. ``ref_body`` (the derivative of their twist),
    linear part taken at point ``point``."""


class LinearAccelerationSemantics(Semantics, kind="LinearAcceleration"):
    """Classical (linear) acceleration of point ``point`` of ``body`` w.r.t. ``ref_body``."""


class AngularAccelerationSemantics(Semantics, kind="AngularAcceleration"):
    """Angular acceleration of ``body`` w.r.t. ``ref_body``."""


class PositionCoordinatesSemantics(CoordinatesSemantics, kind="Position"):
    """Position semantics plus the coordinate frame of the position vector."""


class OrientationCoordinatesSemantics(CoordinatesSemantics, kind="Orientation"):
    """Orientation semantics plus the coordinate frame of its coordinates."""


class PoseCoordinatesSemantics(CoordinatesSemantics, kind="Pose"):
    """Pose semantics plus the coordinate frame of its coordinates."""


class LinearVelocityCoordinatesSemantics(CoordinatesSemantics, kind="LinearVelocity"):
    """Linear velocity semantics plus the coordinate frame of the velocity vector."""


class AngularVelocityCoordinatesSemantics(CoordinatesSemantics, kind="AngularVelocity"):
    """Angular velocity semantics plus the coordinate frame of the velocity vector."""


class TwistCoordinatesSemantics(CoordinatesSemantics, kind="Twist"):
    """Twist semantics plus the coordinate frame of the 6-vector ``(v, ω)``."""


class ForceCoordinatesSemantics(CoordinatesSemantics, kind="Force"):
    """Force semantics plus the coordinate frame of the force vector."""


class TorqueCoordinatesSemantics(CoordinatesSemantics, kind="Torque"):
    """Torque semantics plus the coordinate frame of the torque vector."""


class WrenchCoordinatesSemantics(CoordinatesSemantics, kind="Wrench"):
    """Wrench semantics plus the coordinate frame of the 6-vector ``(f, τ)``."""


class SpatialAccelerationCoordinatesSemantics(CoordinatesSemantics, kind="SpatialAcceleration"):
    """Spatial acceleration semantics plus the coordinate frame of the 6-vector ``(a, α)``."""


class LinearAccelerationCoordinatesSemantics(CoordinatesSemantics, kind="LinearAcceleration"):
    """Linear acceleration semantics plus the coordinate frame of the acceleration vector."""


class AngularAccelerationCoordinatesSemantics(CoordinatesSemantics, kind="AngularAcceleration"):
    """Angular acceleration semantics plus the coordinate frame of the acceleration vector."""


class SpatialInertiaSemantics(Semantics, kind="SpatialInertia"):
    """Spatial inertia of ``body`` about its point ``point``."""


class SpatialInertiaCoordinatesSemantics(CoordinatesSemantics, kind="SpatialInertia"):
    """Spatial inertia semantics plus the coordinate frame of its 10 coordinates."""


class MomentumSemantics(Semantics, kind="Momentum"):
    """Momentum of ``body`` moving w.r.t. ``ref_body``, angular part about point ``point``."""


class MomentumCoordinatesSemantics(CoordinatesSemantics, kind="Momentum"):
    """Momentum semantics plus the coordinate frame of the 6-vector ``(p, L)``."""


SEMANTICS_CLASSES: tuple[type[Semantics], ...] = tuple(
    _kinds.class_of(kind, coordinate) for kind in KINDS for coordinate in (False, True)
)


def semantics_class(kind: str, coordinate: bool = False) -> type[Semantics]:
    """Return the semantics class of relation ``kind`` (e.g. ``"Pose"``) at the given level."""
    return cast(type[Semantics], _kinds.class_of(kind, coordinate))
