"""Full geometric relations: coordinate semantics (static) joined with coordinates (leaves).

A relation is a pytree whose only child is its coordinates (an :class:`SE3`, an
:class:`SO3`, or a ``(*batch, 3)`` / ``(*batch, 6)`` array, JAX or CasADi) and whose aux data
is its :class:`~geosem_jax._semantics.CoordinatesSemantics`. Every operation first runs the
semantic rule of :mod:`geosem_jax._rules` on the semantics — at trace time, since they are
static — and then computes the coordinates; the compiled program is therefore the program on
bare coordinates.
"""

from typing import Any, ClassVar, Self, cast

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax import _rules
from geosem_jax._backend import backend_for, is_casadi
from geosem_jax._base import batch_index
from geosem_jax._coordinate_adapters import (
    CoordinatesAdapter,
    RotationAdapter,
    TransformAdapter,
    coordinate_ops,
)
from geosem_jax._errors import get_checks
from geosem_jax._format import format_kdl
from geosem_jax._numerics import check_finite, check_trailing_shape
from geosem_jax._se3 import SE3
from geosem_jax._semantics import (
    AngularVelocityCoordinatesSemantics,
    CoordinatesSemantics,
    ForceCoordinatesSemantics,
    LinearVelocityCoordinatesSemantics,
    OrientationCoordinatesSemantics,
    PoseCoordinatesSemantics,
    PositionCoordinatesSemantics,
    Semantics,
    TorqueCoordinatesSemantics,
    TwistCoordinatesSemantics,
    WrenchCoordinatesSemantics,
)
from geosem_jax._so3 import SO3, cross, quat_rotate


def _is_abstract(value: Any) -> bool:
    return isinstance(value, jax.ShapeDtypeStruct)


class Relation:
    """Base of the nine full relations: ``X(semantics, coordinates)``."""

    __slots__ = ("_semantics", "_coordinates")
    semantics_class: ClassVar[type[CoordinatesSemantics]]
    coordinates_kind: ClassVar[str]
    """``"SE3"``, ``"SO3"``, ``"vector3"`` or ``"vector6"``."""

    _semantics: CoordinatesSemantics
    _coordinates: Any

    def __init__(self, semantics: Semantics, coordinates: Any) -> None:
        if not isinstance(semantics, self.semantics_class):
            raise TypeError(
                f"{type(self).__name__} needs a {self.semantics_class.__name__} (the semantics "
                f"with a coordinate frame), got {type(semantics).__name__}: {semantics}"
            )
        coordinates = self._validate_coordinates(coordinates)
        if self.coordinates_kind in ("SE3", "SO3") and get_checks() != "off":
            _rules.representation_semantics_check(semantics, self.coordinates_kind)
        object.__setattr__(self, "_semantics", semantics)
        object.__setattr__(self, "_coordinates", coordinates)

    @classmethod
    def _validate_coordinates(cls, coordinates: Any) -> Any:
        kind = cls.coordinates_kind
        if kind in ("SE3", "SO3"):
            expected = SE3 if kind == "SE3" else SO3
            if _is_abstract(coordinates):
                # Matrices without numbers, for gs.check: an abstract SE3/SO3 of that batch.
                return expected.from_matrix(coordinates)
            if not isinstance(coordinates, expected):
                # Foreign coordinates (the paper's §7): validated by their registered adapter.
                return coordinate_ops(coordinates, kind, cls.__name__).validate(coordinates)
            return coordinates
        size = 3 if kind == "vector3" else 6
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
        if isinstance(coordinates, (SE3, SO3)):
            raise TypeError(f"{cls.__name__} coordinates must be a ({size},) array, not an SE3/SO3")
        array = jnp.asarray(coordinates)
        if not jnp.issubdtype(array.dtype, jnp.floating):
            array = array.astype(jnp.result_type(float))
        check_trailing_shape(f"{cls.__name__} coordinates", array, (size,))
        check_finite(f"{cls.__name__} coordinates", array)
        return array

    @classmethod
    def _make(cls, semantics: Semantics, coordinates: Any) -> Self:
        """Build without re-validating (results of checked operations, pytree unflatten)."""
        obj = object.__new__(cls)
        object.__setattr__(obj, "_semantics", semantics)
        object.__setattr__(obj, "_coordinates", coordinates)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        # The aux data is the semantics *and the check mode*: a jitted function traced with
        # checks off is traced again (and checked) when called with checks on.
        jax.tree_util.register_pytree_node(
            cls,
            lambda r: ((r._coordinates,), (r._semantics, get_checks())),
            lambda aux, children: cls._make(aux[0], children[0]),
        )

    def _ops(self) -> CoordinatesAdapter:
        """The group operations of Pose/Orientation coordinates (SE3/SO3 or an adapter's)."""
        return coordinate_ops(self._coordinates, self.coordinates_kind, type(self).__name__)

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
        if self.coordinates_kind in ("SE3", "SO3"):
            return self._ops().batch_axes(c)
        if is_casadi(c):
            return ()
        return tuple(np.shape(c))[:-1]

    def __getitem__(self, index: Any) -> Self:
        if not self.batch_axes:
            raise IndexError(f"cannot index an unbatched {type(self).__name__}")
        c = self._coordinates
        if self.coordinates_kind in ("SE3", "SO3"):
            return self._make(self._semantics, self._ops().index(c, index))
        return self._make(self._semantics, c[batch_index(index)])

    def __len__(self) -> int:
        if not self.batch_axes:
            raise TypeError(f"len() of an unbatched {type(self).__name__}")
        return self.batch_axes[0]

    def _with(self, semantics: Semantics, coordinates: Any) -> Any:
        return semantics_relation(semantics)._make(semantics, coordinates)

    def inverse(self) -> Self:
        """The inverse relation (rule of :func:`geosem_jax._rules.inverse_semantics`)."""
        semantics = _rules.inverse_semantics(self._semantics)
        c = self._coordinates
        if self.coordinates_kind in ("SE3", "SO3"):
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
            if self.coordinates_kind in ("SE3", "SO3"):
                c = self._ops().to_native(c)
            return f"{self._semantics} with coordinates:{format_kdl(c)}"
        return f"{self._semantics} with coordinates of batch shape {self.batch_axes}"

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._semantics!r}, batch_axes={self.batch_axes})"


def semantics_relation(semantics: Semantics) -> type[Relation]:
    """The full relation class for a coordinate-semantics object."""
    return _RELATION_OF[type(semantics)]


class _Vector(Relation):
    """Relations with vector coordinates: frame changes rotate them."""

    __slots__ = ()

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        """``np.asarray(x)``: the coordinates (the semantics stay behind)."""
        return np.asarray(self._coordinates, dtype=dtype)

    def change_coordinate_frame(self, orientation: "Orientation") -> Self:
        """Express in a new frame; ``orientation`` is Orientation(current frame w.r.t. new one)."""
        if not isinstance(orientation, Orientation):
            raise TypeError(
                f"change_coordinate_frame needs an Orientation, got {type(orientation).__name__}"
            )
        semantics = _rules.change_coordinate_frame_semantics(self._semantics, orientation.semantics)
        size = 3 if self.coordinates_kind == "vector3" else 6
        rotation = orientation.coordinates
        if not isinstance(rotation, SO3):  # foreign coordinates: the adapter rotates
            ops = orientation._ops()
            c = self._coordinates
            rotated = [ops.apply(rotation, c[..., i : i + 3]) for i in range(0, size, 3)]
            return self._make(semantics, jnp.concatenate(rotated, axis=-1))
        return self._make(semantics, _rotate(rotation, self._coordinates, size))


def _rotate(rotation: SO3, vectors: Any, size: int) -> Any:
    """``R @ v`` for 3-vectors, blockwise ``(R @ linear, R @ angular)`` for 6-vectors."""
    ops = backend_for(vectors, *rotation.wxyz_components)
    parts = ops.unstack(vectors, size)
    q = rotation.wxyz_components
    rotated: tuple[Any, ...] = quat_rotate(q, parts[:3])
    if size == 6:
        rotated = rotated + quat_rotate(q, parts[3:])
    return ops.vector(rotated)


def _compose_vectors(x: Relation, y: Relation) -> Any:
    semantics, _order = _rules.compose_semantics(x.semantics, y.semantics)
    return x._with(semantics, x.coordinates + y.coordinates)


class Position(_Vector):
    """``Position(PositionCoordinatesSemantics, (*batch, 3))``: a point w.r.t. another point."""

    __slots__ = ()
    semantics_class = PositionCoordinatesSemantics
    coordinates_kind = "vector3"


class LinearVelocity(_Vector):
    """``LinearVelocity(semantics, (*batch, 3))``."""

    __slots__ = ()
    semantics_class = LinearVelocityCoordinatesSemantics
    coordinates_kind = "vector3"


class AngularVelocity(_Vector):
    """``AngularVelocity(semantics, (*batch, 3))``."""

    __slots__ = ()
    semantics_class = AngularVelocityCoordinatesSemantics
    coordinates_kind = "vector3"


class Force(_Vector):
    """``Force(semantics, (*batch, 3))``: force by the reference body on the body, at the point."""

    __slots__ = ()
    semantics_class = ForceCoordinatesSemantics
    coordinates_kind = "vector3"


class Torque(_Vector):
    """``Torque(semantics, (*batch, 3))``: pure torque by the reference body on the body."""

    __slots__ = ()
    semantics_class = TorqueCoordinatesSemantics
    coordinates_kind = "vector3"


class _ScrewVector(_Vector):
    """Twists and wrenches: 6-vectors ``(linear, angular)`` that depend on a point."""

    __slots__ = ()

    def change_point(self, position: Position) -> Self:
        """Refer to a new point; ``position`` is Position(new point w.r.t. old point)."""
        if not isinstance(position, Position):
            raise TypeError(f"change_point needs a Position, got {type(position).__name__}")
        semantics = _rules.change_point_semantics(self._semantics, position.semantics)
        ops = backend_for(self._coordinates, position.coordinates)
        c = ops.unstack(self._coordinates, 6)
        p = ops.unstack(position.coordinates, 3)
        return self._make(semantics, ops.vector(self._shift(c, p)))

    @staticmethod
    def _shift(c: tuple[Any, ...], p: tuple[Any, ...]) -> tuple[Any, ...]:
        raise TypeError("abstract")  # overridden by Twist and Wrench


class Twist(_ScrewVector):
    """``Twist(semantics, (*batch, 6))`` with coordinates ``(v, omega)``."""

    __slots__ = ()
    semantics_class = TwistCoordinatesSemantics
    coordinates_kind = "vector6"

    @staticmethod
    def _shift(c: tuple[Any, ...], p: tuple[Any, ...]) -> tuple[Any, ...]:
        # v_f = v_e + omega × p_(e->f)
        v, w = c[:3], c[3:]
        wp = cross(w, p)
        return (v[0] + wp[0], v[1] + wp[1], v[2] + wp[2]) + tuple(w)

    def integrate(self, dt: Any) -> "Pose":
        """``Pose((e,[e])|C,(e,[e])|D,[e])`` with coordinates ``SE3.exp(dt * xi)``."""
        semantics = _rules.integrate_semantics(self._semantics)
        return Pose._make(semantics, SE3.exp(self._coordinates * dt))


class Wrench(_ScrewVector):
    """``Wrench(semantics, (*batch, 6))`` with coordinates ``(f, tau)``, tau about the point."""

    __slots__ = ()
    semantics_class = WrenchCoordinatesSemantics
    coordinates_kind = "vector6"

    @staticmethod
    def _shift(c: tuple[Any, ...], p: tuple[Any, ...]) -> tuple[Any, ...]:
        # tau_f = tau_e + f × p_(e->f)
        f, tau = c[:3], c[3:]
        fp = cross(f, p)
        return tuple(f) + (tau[0] + fp[0], tau[1] + fp[1], tau[2] + fp[2])


class _Matrix(Relation):
    """Orientation and Pose: group-valued coordinates composed by multiplication."""

    __slots__ = ()

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        raise TypeError(
            f"np.asarray of a {type(self).__name__} is ambiguous: take "
            f"x.coordinates.as_matrix() or x.coordinates.parameters()"
        )

    def __matmul__(self, other: Any) -> Any:
        if not isinstance(other, type(self)):
            return NotImplemented
        semantics = _rules.matmul_semantics(self._semantics, other._semantics)
        return self._make(semantics, self._ops().compose(self._coordinates, other._coordinates))


class Orientation(_Matrix):
    """``Orientation(semantics, SO3)``; the coordinate frame must be the reference frame."""

    __slots__ = ()
    semantics_class = OrientationCoordinatesSemantics
    coordinates_kind = "SO3"


class Pose(_Matrix):
    """``Pose(semantics, SE3)`` holding ``T_ref_point`` (``p_ref = T @ p_point``)."""

    __slots__ = ()
    semantics_class = PoseCoordinatesSemantics
    coordinates_kind = "SE3"

    @classmethod
    def from_position_orientation(cls, position: Position, orientation: Orientation) -> "Pose":
        """Pose of ``(point, [frame])`` from its Position and Orientation, checked as the paper."""
        if not isinstance(position, Position) or not isinstance(orientation, Orientation):
            raise TypeError("from_position_orientation needs a Position and an Orientation")
        semantics = _rules.pose_from_position_orientation_semantics(
            position.semantics, orientation.semantics
        )
        rotation, translation = orientation.coordinates, position.coordinates
        return cls(
            semantics,
            cast(RotationAdapter, orientation._ops()).with_translation(rotation, translation),
        )

    def position(self) -> Position:
        """The translation part as a Position (point w.r.t. reference point, in [ref])."""
        s = cast(PoseCoordinatesSemantics, self._semantics)
        sem = PositionCoordinatesSemantics(
            s.point,
            s.body,
            s.ref_point,
            s.ref_body,
            s.coordinate_frame,
        )
        return Position._make(
            sem, cast(TransformAdapter, self._ops()).translation(self._coordinates)
        )

    def orientation(self) -> Orientation:
        """The rotation part as an Orientation."""
        s = cast(PoseCoordinatesSemantics, self._semantics)
        sem = OrientationCoordinatesSemantics(
            s.orientation_frame,
            s.body,
            s.ref_orientation_frame,
            s.ref_body,
            s.coordinate_frame,
        )
        return Orientation._make(
            sem, cast(TransformAdapter, self._ops()).rotation(self._coordinates)
        )


def compose_relations(x: Relation, y: Relation) -> Relation:
    """Order-free composition at the full level (multiplication order from the semantics)."""
    if type(x) is not type(y):
        raise TypeError(f"cannot compose a {type(x).__name__} with a {type(y).__name__}")
    if isinstance(x, _Matrix):
        semantics, order = _rules.compose_semantics(x.semantics, y.semantics)
        a, b = (x, y) if order == "xy" else (y, x)
        return x._make(semantics, a._ops().compose(a.coordinates, b.coordinates))
    if isinstance(x, (Position, LinearVelocity, AngularVelocity, Twist)):
        return _compose_vectors(x, y)
    raise TypeError(f"{type(x).__name__} relations do not compose")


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
    return (
        (wrench.coordinates * twist.coordinates).sum(axis=-1)
        if not is_casadi(wrench.coordinates)
        else (wrench.coordinates.T @ twist.coordinates)
    )


_RELATION_OF: dict[type, type[Relation]] = {
    cls.semantics_class: cls
    for cls in (
        Position,
        Orientation,
        Pose,
        LinearVelocity,
        AngularVelocity,
        Twist,
        Force,
        Torque,
        Wrench,
    )
}
