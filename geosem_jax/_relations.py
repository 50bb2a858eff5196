"""Full geometric relations: coordinate semantics (static) joined with coordinates (leaves).

A relation is a pytree whose only child is its coordinates (an [`SE3`][], an
[`SO3`][], or a ``(*batch, 3)`` / ``(*batch, 6)`` array, JAX or a CasADi ``n x 1``
expression) and whose aux data is its
`CoordinatesSemantics`. Each relation class is declared by one
statement naming its kind (``class Pose(Relation, kind="Pose")``); its semantics class,
coordinate type and size, and which operation methods apply come from the kind's entry in
`geosem_jax._kinds.KINDS` (the methods are written once on [`Relation`][], visible
to type checkers, and refuse kinds whose entry does not list them). Every operation first
runs the semantic rule of `geosem_jax._rules` on the semantics — at trace time, since
they are static — and then computes the coordinates; the compiled program is therefore the
program on bare coordinates.
"""

from collections.abc import Callable
from typing import Any, ClassVar, Self, cast

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax import _rules
from geosem_jax._backend import backend_for, is_casadi
from geosem_jax._base import LieGroup, batch_index
from geosem_jax._coordinate_adapters import (
    CoordinatesAdapter,
    RotationAdapter,
    TransformAdapter,
    coordinate_ops,
)
from geosem_jax._errors import get_checks
from geosem_jax._format import format_kdl
from geosem_jax._inertia import inertia_at, inertia_rotated, inertia_times_twist
from geosem_jax._kinds import KINDS, Kind, kinds_with
from geosem_jax._quaternion import quat_to_matrix_rows
from geosem_jax._se3 import SE3
from geosem_jax._semantics import CoordinatesSemantics, Semantics, Slotted, semantics_class
from geosem_jax._so3 import SO3, cross, quat_rotate
from geosem_jax._validation import check_finite, check_trailing_shape, real_array

_GROUPS: dict[str, Any] = {"SE3": SE3, "SO3": SO3}


def _is_abstract(value: Any) -> bool:
    return isinstance(value, jax.ShapeDtypeStruct)


def _rebuild(cls: type["Relation"], semantics: Semantics, group: Any, leaves: Any) -> "Relation":
    """Unpickle a relation (see ``Relation.__reduce__``)."""
    coordinates = leaves if group is None else group.tree_unflatten(None, leaves)
    return cls._make(semantics, coordinates)


class Relation(metaclass=Slotted):
    """Base of the full relations: ``X(semantics, coordinates)``."""

    __slots__ = ("_semantics", "_coordinates")
    kind: ClassVar[str]
    spec: ClassVar[Kind]
    semantics_class: ClassVar[type[CoordinatesSemantics]]
    coordinates_kind: ClassVar[str]
    """``"SE3"``, ``"SO3"``, ``"vector3"`` or ``"vector6"``."""

    _semantics: CoordinatesSemantics
    _coordinates: Any

    def __init_subclass__(cls, kind: str | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if kind is None:
            return
        spec = KINDS[kind]
        cls.kind, cls.spec = kind, spec
        cls.semantics_class = cast(type[CoordinatesSemantics], semantics_class(kind, True))
        cls.coordinates_kind = spec.representation
        _RELATION_OF[cls.semantics_class] = cls
        # The aux data is the semantics *and the check mode* (see _errors: the mode is also
        # part of the jit cache key, which covers closed-over relations as well).
        jax.tree_util.register_pytree_node(
            cls,
            lambda r: ((r._coordinates,), (r._semantics, get_checks())),
            lambda aux, children: cls._make(aux[0], children[0]),
        )

    def __init__(self, semantics: Semantics, coordinates: Any) -> None:
        if type(semantics) is not self.semantics_class:
            raise TypeError(
                f"{type(self).__name__} needs a {self.semantics_class.__name__} (the semantics "
                f"with a coordinate frame), got {type(semantics).__name__}: {semantics}"
            )
        coordinates = self._validate_coordinates(coordinates)
        if self.spec.coordinates != "vector" and get_checks() != "off":
            _rules.representation_semantics_check(semantics, self.coordinates_kind)
        object.__setattr__(self, "_semantics", semantics)
        object.__setattr__(self, "_coordinates", coordinates)

    @classmethod
    def of(cls, *labels_and_coordinates: Any, **options: str) -> Self:
        """The short form: the labels of the semantics shorthand, then the coordinates.

        ``Pose.of("obj", "cam", T, body="Object", ref_body="Camera")`` is
        ``Pose(PoseCoordinatesSemantics.between("obj", "cam", body=..., ref_body=...), T)``;
        ``Twist.of("e", "C", "D", xi, coordinate_frame="r")`` is
        ``Twist(TwistCoordinatesSemantics.at("e", "C", "D", coordinate_frame="r"), xi)``.
        Checked as the long form.
        """
        shorthand = getattr(cls.semantics_class, "between", None) or getattr(
            cls.semantics_class, "at", None
        )
        if shorthand is None:
            raise TypeError(f"{cls.__name__} has no short form; use {cls.__name__}(semantics, x)")
        if not labels_and_coordinates:
            raise TypeError(f"{cls.__name__}.of needs the labels and then the coordinates")
        *labels, coordinates = labels_and_coordinates
        return cls(shorthand(*labels, **options), coordinates)

    @classmethod
    def _validate_coordinates(cls, coordinates: Any) -> Any:
        spec = cls.spec
        if spec.coordinates != "vector":
            group = _GROUPS[spec.coordinates]
            if _is_abstract(coordinates):
                # Matrices without numbers, for gs.check: an abstract SE3/SO3 of that batch.
                return group.from_matrix(coordinates)
            if not isinstance(coordinates, group):
                # Foreign coordinates (the paper's §7): validated by their registered adapter.
                ops = coordinate_ops(coordinates, spec.coordinates, cls.__name__)
                return ops.validate(coordinates)
            for leaf in jax.tree_util.tree_leaves(coordinates):
                check_finite(f"{cls.__name__} coordinates", leaf)
            return coordinates
        size = spec.size
        if _is_abstract(coordinates):
            check_trailing_shape(f"{cls.__name__} coordinates", coordinates, (size,))
            return coordinates
        if is_casadi(coordinates):
            if coordinates.shape != (size, 1):
                raise ValueError(
                    f"{cls.__name__} coordinates must be a CasADi {size}x1 vector, got shape "
                    f"{coordinates.shape}"
                )
            return coordinates
        if isinstance(coordinates, LieGroup):
            raise TypeError(f"{cls.__name__} coordinates must be a ({size},) array, not an SE3/SO3")
        # One validation for every entry point: real float32/float64 (complex and half
        # precision refused, integers converted exactly), trailing shape, finite values.
        return real_array(f"{cls.__name__} coordinates", coordinates, (size,))

    @classmethod
    def _make(cls, semantics: Semantics, coordinates: Any) -> Self:
        """Build without re-validating (results of checked operations, pytree unflatten)."""
        obj = object.__new__(cls)
        object.__setattr__(obj, "_semantics", semantics)
        object.__setattr__(obj, "_coordinates", coordinates)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        c = self._coordinates
        if isinstance(c, LieGroup):
            return (_rebuild, (type(self), self._semantics, type(c), c.tree_flatten()[0]))
        return (_rebuild, (type(self), self._semantics, None, c))

    def _ops(self) -> CoordinatesAdapter:
        """The group operations of Pose/Orientation coordinates (SE3/SO3 or an adapter's)."""
        return coordinate_ops(self._coordinates, self.spec.coordinates, type(self).__name__)

    @property
    def semantics(self) -> CoordinatesSemantics:
        """The coordinate semantics (static pytree metadata)."""
        return self._semantics

    @property
    def coordinates(self) -> Any:
        """The coordinates (the pytree child)."""
        return self._coordinates

    @property
    def batch_axes(self) -> tuple[int, ...]:
        """The leading batch shape."""
        c = self._coordinates
        if self.spec.coordinates != "vector":
            return self._ops().batch_axes(c)
        if is_casadi(c):
            return ()
        return tuple(np.shape(c))[:-1]

    def __getitem__(self, index: Any) -> Self:
        batch = self.batch_axes
        if not batch:
            raise IndexError(f"cannot index an unbatched {type(self).__name__}")
        if not any(isinstance(i, jax.core.Tracer) for i in jax.tree_util.tree_leaves(index)):
            # NumPy's bounds rules on the batch shape (JAX would clamp out-of-range indices).
            try:
                np.broadcast_to(np.empty((), np.int8), batch)[index]
            except IndexError as error:
                raise IndexError(
                    f"index {index!r} is out of range for a {type(self).__name__} of batch "
                    f"shape {batch}: {error}"
                ) from None
        c = self._coordinates
        if self.spec.coordinates != "vector":
            return self._make(self._semantics, self._ops().index(c, index))
        return self._make(self._semantics, c[batch_index(index)])

    def __len__(self) -> int:
        if not self.batch_axes:
            raise TypeError(f"len() of an unbatched {type(self).__name__}")
        return self.batch_axes[0]

    def __bool__(self) -> bool:
        raise TypeError(
            f"the truth value of a {type(self).__name__} is undefined: test its coordinates "
            f"(e.g. `jnp.any(x.coordinates != 0)`) or compare its semantics "
            f"(`x.semantics == ...`)"
        )

    def _require(self, operation: str) -> None:
        """Raise ``TypeError`` unless the kind's table entry lists ``operation``."""
        if not self.spec.has(operation):
            raise TypeError(
                f"{operation} is not defined for {type(self).__name__} "
                f"(defined for: {', '.join(kinds_with(operation))})"
            )

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        """``np.asarray(x)`` of a vector relation: its coordinates (the semantics stay behind).

        Poses and orientations refuse: their coordinates are a group element, whose matrix or
        parameters are taken explicitly.
        """
        if self.spec.coordinates != "vector":
            raise TypeError(
                f"np.asarray of a {type(self).__name__} is ambiguous: take "
                f"x.coordinates.as_matrix() or x.coordinates.parameters()"
            )
        return np.asarray(self._coordinates, dtype=dtype)

    def change_coordinate_frame(self, orientation: "Orientation") -> Self:
        """Express in a new frame; ``orientation`` is Orientation(current frame w.r.t. new one).

        Vector kinds (``change_coordinate_frame`` in their table entry): ``R @ v``, blockwise
        ``(R @ linear, R @ angular)`` for 6-vectors.
        """
        self._require("change_coordinate_frame")
        if not isinstance(orientation, Orientation):
            raise TypeError(
                f"change_coordinate_frame needs an Orientation, got {type(orientation).__name__}"
            )
        semantics = _rules.change_coordinate_frame_semantics(self._semantics, orientation.semantics)
        _batch_shape("Change of coordinate frame", self, orientation)
        rotation, size = orientation.coordinates, self.spec.size
        if self.kind == "SpatialInertia":
            # h' = R h, I' = R I Rᵀ
            backend = backend_for(self._coordinates, *jax.tree_util.tree_leaves(rotation))
            rows = _rotation_rows(orientation)
            components = backend.unstack(self._coordinates, size)
            return self._make(semantics, backend.vector(inertia_rotated(rows, components)))
        if not isinstance(rotation, SO3):  # foreign coordinates: the adapter rotates
            ops, c = orientation._ops(), self._coordinates
            parts = [ops.apply(rotation, c[..., i : i + 3]) for i in range(0, size, 3)]
            return self._make(semantics, jnp.concatenate(parts, axis=-1))
        return self._make(semantics, _rotate(rotation, self._coordinates, size))

    def change_point(self, position: "Position") -> Self:
        """Refer a twist, wrench or spatial acceleration to a new point; ``position`` is
        Position(new point w.r.t. the old one), both fixed to the body, in the relation's
        coordinate frame."""
        self._require("change_point")
        if not isinstance(position, Position):
            raise TypeError(f"change_point needs a Position, got {type(position).__name__}")
        semantics = _rules.change_point_semantics(self._semantics, position.semantics)
        _batch_shape("Change of point", self, position)
        ops = backend_for(self._coordinates, position.coordinates)
        c = ops.unstack(self._coordinates, self.spec.size)
        p = ops.unstack(position.coordinates, 3)
        return self._make(semantics, ops.vector(_AT_NEW_POINT[self.kind](c, p)))

    def integrate(self, dt: Any) -> "Pose":
        """``Pose((e,[e])|C,(e,[e])|D,[e])`` with coordinates ``SE3.exp(dt * xi)`` (Twist)."""
        self._require("integrate")
        semantics = _rules.integrate_semantics(self._semantics)
        c = self._coordinates
        if is_casadi(c) or is_casadi(dt):
            return Pose._make(semantics, SE3.exp(c * dt))
        # dt has shape (*dt,) broadcasting against the twists' batch axes: one step per twist
        # (issue 28.4: dt of shape (6,) scaled the six coordinates of each twist instead).
        dt = real_array("integrate dt", dt)
        _batch_shapes("Integration", self, "dt", tuple(np.shape(dt)))
        return Pose._make(semantics, SE3.exp(jnp.asarray(dt, c.dtype)[..., None] * c))

    def __matmul__(self, other: Any) -> Any:
        """The strict matrix-order composition ``x @ y`` (``T_b_a @ T_a_c == T_b_c``) of the
        kinds with the ``matmul`` operation (Pose, Orientation); ``inertia @ twist`` is the
        Momentum of a twist (SpatialInertia)."""
        if self.kind == "SpatialInertia" and isinstance(other, Relation):
            semantics = _rules.momentum_semantics(self._semantics, other.semantics)
            _batch_shape("Product", self, other)
            ops = backend_for(self._coordinates, other.coordinates)
            c = ops.unstack(self._coordinates, self.spec.size)
            xi = ops.unstack(other.coordinates, 6)
            return Momentum._make(semantics, ops.vector(inertia_times_twist(c, xi)))
        if not self.spec.has("matmul") or not isinstance(other, type(self)):
            return NotImplemented
        semantics = _rules.matmul_semantics(self._semantics, other._semantics)
        _batch_shape("Composition", self, other)
        return self._make(semantics, self._ops().compose(self._coordinates, other._coordinates))

    def _with(self, semantics: Semantics, coordinates: Any) -> Any:
        return semantics_relation(semantics)._make(semantics, coordinates)

    def inverse(self) -> Self:
        """The inverse relation (rule of `geosem_jax._rules.inverse_semantics`)."""
        semantics = _rules.inverse_semantics(self._semantics)
        c = self._coordinates
        if self.spec.coordinates != "vector":
            return self._make(semantics, self._ops().inverse(c))
        return self._make(semantics, -c)

    def __str__(self) -> str:
        c = self._coordinates
        leaves = jax.tree_util.tree_leaves(c)
        concrete = not self.batch_axes and all(
            isinstance(x, (jax.Array, np.ndarray)) and not isinstance(x, jax.core.Tracer)
            for x in leaves
        )
        if concrete:
            if self.spec.coordinates != "vector":
                c = self._ops().to_native(c)
            return f"{self._semantics} with coordinates:{format_kdl(c)}"
        return f"{self._semantics} with coordinates of batch shape {self.batch_axes}"

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._semantics!r}, batch_axes={self.batch_axes})"


def semantics_relation(semantics: Semantics) -> type[Relation]:
    """The full relation class for a coordinate-semantics object."""
    return _RELATION_OF[type(semantics)]


def _batch_shape(operation: str, x: Relation, y: Relation) -> None:
    """Raise ``ValueError`` naming ``operation`` unless the batch shapes broadcast."""
    _batch_shapes(operation, x, str(y.semantics), y.batch_axes)


def _batch_shapes(operation: str, x: Relation, other: str, other_axes: tuple[int, ...]) -> None:
    """Raise ``ValueError`` naming ``operation``, both operands and both shapes unless the
    batch axes of ``x`` broadcast with ``other_axes`` (those of the operand ``other``)."""
    try:
        np.broadcast_shapes(x.batch_axes, other_axes)
    except ValueError:
        raise ValueError(
            f"{operation} of {x.semantics} and {other}: batch shapes {x.batch_axes} and "
            f"{other_axes} do not broadcast"
        ) from None


# --------------------------------------------------------------------------- coordinate rules


def _rotate(rotation: SO3, vectors: Any, size: int) -> Any:
    """``R @ v`` for 3-vectors, blockwise ``(R @ linear, R @ angular)`` for 6-vectors."""
    ops = backend_for(vectors, *rotation.wxyz_components)
    parts = ops.unstack(vectors, size)
    q = rotation.wxyz_components
    rotated: tuple[Any, ...] = ()
    for start in range(0, size, 3):
        rotated = rotated + quat_rotate(q, parts[start : start + 3])
    return ops.vector(rotated)


def _twist_at(c: tuple[Any, ...], p: tuple[Any, ...]) -> tuple[Any, ...]:
    # v_f = v_e + omega × p_(e->f)
    v, w = c[:3], c[3:]
    wp = cross(w, p)
    return (v[0] + wp[0], v[1] + wp[1], v[2] + wp[2]) + tuple(w)


def _wrench_at(c: tuple[Any, ...], p: tuple[Any, ...]) -> tuple[Any, ...]:
    # tau_f = tau_e + f × p_(e->f)
    f, tau = c[:3], c[3:]
    fp = cross(f, p)
    return tuple(f) + (tau[0] + fp[0], tau[1] + fp[1], tau[2] + fp[2])


_AT_NEW_POINT: dict[str, Callable[[tuple[Any, ...], tuple[Any, ...]], tuple[Any, ...]]] = {
    "Twist": _twist_at,
    "Wrench": _wrench_at,
    "SpatialAcceleration": _twist_at,
    "Momentum": _wrench_at,
    "SpatialInertia": inertia_at,
}
"""The coordinates of a screw at a new point, from its components and the offset ``p``."""


_RELATION_OF: dict[type, type[Relation]] = {}


# --------------------------------------------------------------------------- the relations


class Position(Relation, kind="Position"):
    """``Position(PositionCoordinatesSemantics, (*batch, 3))``: a point w.r.t. another point."""


class Orientation(Relation, kind="Orientation"):
    """``Orientation(semantics, SO3)``; the coordinate frame must be the reference frame."""


class Pose(Relation, kind="Pose"):
    """``Pose(semantics, SE3)`` holding ``T_ref_point`` (``p_ref = T @ p_point``)."""

    @classmethod
    def from_position_orientation(cls, position: Position, orientation: Orientation) -> "Pose":
        """Pose of ``(point, [frame])`` from its Position and Orientation, checked as the paper."""
        if not isinstance(position, Position) or not isinstance(orientation, Orientation):
            raise TypeError("from_position_orientation needs a Position and an Orientation")
        semantics = _rules.pose_from_position_orientation_semantics(
            position.semantics, orientation.semantics
        )
        return cls(
            semantics,
            cast(RotationAdapter, orientation._ops()).with_translation(
                orientation.coordinates, position.coordinates
            ),
        )

    def position(self) -> Position:
        """The translation part as a Position (point w.r.t. reference point, in [ref])."""
        s = self._semantics
        sem = Position.semantics_class(s.point, s.body, s.ref_point, s.ref_body, s.coordinate_frame)
        return Position._make(
            sem, cast(TransformAdapter, self._ops()).translation(self._coordinates)
        )

    def orientation(self) -> Orientation:
        """The rotation part as an Orientation."""
        s = self._semantics
        sem = Orientation.semantics_class(
            s.orientation_frame, s.body, s.ref_orientation_frame, s.ref_body, s.coordinate_frame
        )
        return Orientation._make(
            sem, cast(TransformAdapter, self._ops()).rotation(self._coordinates)
        )


class LinearVelocity(Relation, kind="LinearVelocity"):
    """``LinearVelocity(semantics, (*batch, 3))``."""


class AngularVelocity(Relation, kind="AngularVelocity"):
    """``AngularVelocity(semantics, (*batch, 3))``."""


class Twist(Relation, kind="Twist"):
    """``Twist(semantics, (*batch, 6))`` with coordinates ``(v, omega)``."""


class Force(Relation, kind="Force"):
    """``Force(semantics, (*batch, 3))``: force by the reference body on the body, at the point."""


class Torque(Relation, kind="Torque"):
    """``Torque(semantics, (*batch, 3))``: pure torque by the reference body on the body."""


class Wrench(Relation, kind="Wrench"):
    """``Wrench(semantics, (*batch, 6))`` with coordinates ``(f, tau)``, tau about the point."""


class SpatialAcceleration(Relation, kind="SpatialAcceleration"):
    """``SpatialAcceleration(semantics, (*batch, 6))`` with coordinates ``(a, α)``: the time
    derivative of the twist, referred to points and frames as a twist is
    (``a_f = a_e + α × p_(e->f)``); pinocchio's spatial acceleration."""


class LinearAcceleration(Relation, kind="LinearAcceleration"):
    """``LinearAcceleration(semantics, (*batch, 3))``: the classical acceleration of the point
    (``d²p/dt²`` in the reference body); it changes coordinate frame, never point."""


class AngularAcceleration(Relation, kind="AngularAcceleration"):
    """``AngularAcceleration(semantics, (*batch, 3))``: ``dω/dt``."""


class SpatialInertia(Relation, kind="SpatialInertia"):
    """``SpatialInertia(semantics, (*batch, 10))``: the inertia of a body about a point, with
    coordinates ``(m, m c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz)`` (mass, first moment of the centre of
    mass ``c`` w.r.t. the point, rotational inertia about the point; pinocchio's
    dynamic-parameter order). ``change_point`` is the parallel-axis theorem,
    ``change_coordinate_frame`` rotates ``h`` and ``I``, ``gs.compose`` adds two bodies'
    inertias about one point, and ``inertia @ twist`` is a [`Momentum`][]."""


class Momentum(Relation, kind="Momentum"):
    """``Momentum(semantics, (*batch, 6))`` with coordinates ``(p, L)``: the linear momentum
    and the angular momentum about the point (wrench-like: ``L_f = L_e + p × p_(e->f)``)."""


def _rotation_rows(orientation: Relation) -> tuple[tuple[Any, ...], ...]:
    """The three rows of the rotation matrix of an Orientation's coordinates."""
    rotation = orientation.coordinates
    if isinstance(rotation, SO3):
        return tuple(tuple(row) for row in quat_to_matrix_rows(rotation.wxyz_components))
    ops = orientation._ops()
    return tuple(
        tuple(ops.apply(rotation, jnp.asarray(np.eye(3)[k], float))[..., i] for k in range(3))
        for i in range(3)
    )


# --------------------------------------------------------------------------- free functions


def compose_relations(x: Relation, y: Relation) -> Relation:
    """Order-free composition at the full level (multiplication order from the semantics)."""
    if type(x) is not type(y):
        raise TypeError(f"cannot compose a {type(x).__name__} with a {type(y).__name__}")
    if not x.spec.has("compose"):
        raise TypeError(f"{type(x).__name__} relations do not compose")
    semantics, order = _rules.compose_semantics(x.semantics, y.semantics)
    _batch_shape("Composition", x, y)
    if x.spec.coordinates == "vector":
        return x._with(semantics, x.coordinates + y.coordinates)
    a, b = (x, y) if order == "xy" else (y, x)
    return x._make(semantics, a._ops().compose(a.coordinates, b.coordinates))


def power_relations(wrench: Relation, twist: Relation) -> Any:
    """``f · v + tau · omega`` after the semantic check; shape ``batch``. Also ``f · v`` of a
    Force and a LinearVelocity and ``tau · omega`` of a Torque and an AngularVelocity."""
    if not isinstance(wrench, Relation) or not isinstance(twist, Relation):
        raise TypeError(
            f"power needs relations (Wrench and Twist, Force and LinearVelocity, or Torque and "
            f"AngularVelocity), got {type(wrench).__name__} and {type(twist).__name__}"
        )
    # The rule names the pairs it defines and raises on any other.
    _rules.power_semantics(wrench.semantics, twist.semantics)
    _batch_shape("Power", wrench, twist)
    return (
        (wrench.coordinates * twist.coordinates).sum(axis=-1)
        if not is_casadi(wrench.coordinates)
        else (wrench.coordinates.T @ twist.coordinates)
    )
