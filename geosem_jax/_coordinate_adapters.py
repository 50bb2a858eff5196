"""Foreign coordinates under the semantic relations: the adapter protocol (the paper's §7).

The paper extends an existing geometry library with semantics by implementing "a limited
number of functions, which make the connection between semantic operations (for instance
composition) and actual coordinate representation calculations (for instance multiplication
of homogeneous transformation matrices)". Here those functions are a
[`CoordinatesAdapter`][]: register one for a foreign type with
[`register_coordinates`][], and ``gs.Pose(semantics, foreign_transform)`` /
``gs.Orientation(semantics, foreign_rotation)`` run every semantic rule unchanged (they
live once, in ``_rules.py``) while the coordinates are computed by the adapter, and results
come back in the foreign type.

The relations look an adapter up by [`coordinate_ops`][] where they validate coordinates
and where they compose, invert, act on points or split a pose; this library's own ``SE3``
and ``SO3`` are served by the same protocol ([`NATIVE`][]). Adapters for jaxlie and for
NumPy matrices (``geosem_jax.interop``) are registered on first use; this module imports no
foreign library.
"""

import abc
import importlib
from typing import Any, ClassVar

from geosem_jax._se3 import SE3
from geosem_jax._so3 import SO3

KINDS = ("SE3", "SO3")
"""``"SE3"``: Pose coordinates (rigid transforms); ``"SO3"``: Orientation coordinates."""


class CoordinatesAdapter(abc.ABC):
    """The operations a Pose's or an Orientation's coordinates must offer, for one type.

    Elements are batched over leading axes like this library's groups. ``compose(a, b)`` is
    the product in matrix order (``T_c_b @ T_b_a``), ``apply(a, points)`` the action on
    points ``(*batch, 3)`` (``p_ref = T @ p``); every identity of ``SE3``/``SO3`` holds.
    """

    kind: ClassVar[str]
    """``"SE3"`` (Pose coordinates) or ``"SO3"`` (Orientation coordinates)."""

    @abc.abstractmethod
    def validate(self, element: Any) -> Any:
        """``element`` checked (type, shape, a rotation / rigid transform) at construction;
        raises ``TypeError``/``ValueError`` as ``SE3``/``SO3``'s constructors do."""

    @abc.abstractmethod
    def batch_axes(self, element: Any) -> tuple[int, ...]:
        """The leading batch shape."""

    @abc.abstractmethod
    def index(self, element: Any, index: Any) -> Any:
        """``element[index]`` over the batch axes."""

    @abc.abstractmethod
    def compose(self, a: Any, b: Any) -> Any:
        """``a @ b`` (matrix order); ``b`` of the same type, else ``TypeError``."""

    @abc.abstractmethod
    def inverse(self, a: Any) -> Any:
        """``a⁻¹``: ``compose(a, inverse(a))`` is the identity."""

    @abc.abstractmethod
    def apply(self, a: Any, points: Any) -> Any:
        """``a @ p`` for points ``(*batch, 3)`` (a rotation: ``R p``; a transform: ``R p + t``)."""

    @abc.abstractmethod
    def to_native(self, a: Any) -> Any:
        """The same element as this library's ``SE3``/``SO3`` (for printing and interop)."""


class TransformAdapter(CoordinatesAdapter):
    """Adapter for Pose coordinates: a rigid transform, split into rotation and translation."""

    kind = "SE3"

    @abc.abstractmethod
    def rotation(self, a: Any) -> Any:
        """The rotation part, an element of the family's rotation type."""

    @abc.abstractmethod
    def translation(self, a: Any) -> Any:
        """The translation part, shape ``(*batch, 3)``."""


class RotationAdapter(CoordinatesAdapter):
    """Adapter for Orientation coordinates: a rotation, joined with a translation to a pose."""

    kind = "SO3"

    @abc.abstractmethod
    def with_translation(self, rotation: Any, translation: Any) -> Any:
        """The family's transform ``[R t; 0 1]`` (``Pose.from_position_orientation``)."""


class _NativeSE3(TransformAdapter):
    def validate(self, element: Any) -> Any:
        return element

    def batch_axes(self, element: Any) -> tuple[int, ...]:
        return element.batch_axes

    def index(self, element: Any, index: Any) -> Any:
        return element[index]

    def compose(self, a: Any, b: Any) -> Any:
        return a.compose(b)  # TypeError for another type

    def inverse(self, a: Any) -> Any:
        return a.inverse()

    def apply(self, a: Any, points: Any) -> Any:
        return a.apply(points)

    def to_native(self, a: Any) -> Any:
        return a

    def rotation(self, a: Any) -> Any:
        return a.rotation()

    def translation(self, a: Any) -> Any:
        return a.translation()


class _NativeSO3(RotationAdapter):
    validate = _NativeSE3.validate
    batch_axes = _NativeSE3.batch_axes
    index = _NativeSE3.index
    compose = _NativeSE3.compose
    inverse = _NativeSE3.inverse
    apply = _NativeSE3.apply
    to_native = _NativeSE3.to_native

    def with_translation(self, rotation: Any, translation: Any) -> Any:
        return SE3.from_rotation_translation(rotation, translation)


NATIVE: dict[type, CoordinatesAdapter] = {SE3: _NativeSE3(), SO3: _NativeSO3()}
"""This library's own groups, served through the same protocol."""

_REGISTRY: dict[tuple[type, str], CoordinatesAdapter] = {}
_RESOLVED: dict[tuple[type, str], CoordinatesAdapter] = {}
"""Lookups already made (through the MRO), cleared when an adapter is registered."""

# Adapters shipped with geosem_jax.interop, imported when a value of the library is first seen.
_BUILTIN = {"jaxlie": "geosem_jax.interop._adapters", "numpy": "geosem_jax.interop._adapters"}


def register_coordinates(cls: type, adapter: CoordinatesAdapter) -> None:
    """Let ``cls`` be the coordinates of Poses (``adapter.kind == "SE3"``) or Orientations
    (``"SO3"``). One type may have one adapter per kind (NumPy: 4x4 and 3x3 matrices)."""
    if not isinstance(cls, type):
        raise TypeError(f"register_coordinates takes a type, got {cls!r}")
    if not isinstance(adapter, TransformAdapter | RotationAdapter):
        raise TypeError(
            "register_coordinates takes a TransformAdapter (Pose coordinates) or a "
            f"RotationAdapter (Orientation coordinates), got {type(adapter).__name__}"
        )
    if cls in NATIVE:
        raise ValueError(f"{cls.__name__} is this library's own group; it needs no adapter")
    _REGISTRY[(cls, adapter.kind)] = adapter
    _RESOLVED.clear()


def _lookup(cls: type, kind: str) -> CoordinatesAdapter | None:
    for base in cls.__mro__:
        adapter = _REGISTRY.get((base, kind))
        if adapter is not None:
            return adapter
    return None


def coordinate_ops(coordinates: Any, kind: str, owner: str) -> CoordinatesAdapter:
    """The adapter serving ``coordinates`` as ``kind`` (``"SE3"``/``"SO3"``) coordinates.

    ``owner`` (the relation's name) is used in the ``TypeError`` raised for a type with no
    adapter.
    """
    cls = type(coordinates)
    native = NATIVE.get(cls)
    if native is not None and native.kind == kind:
        return native
    resolved = _RESOLVED.get((cls, kind))
    if resolved is not None:
        return resolved
    adapter = _lookup(cls, kind)
    if adapter is None and cls.__module__.split(".")[0] in _BUILTIN:
        importlib.import_module(_BUILTIN[cls.__module__.split(".")[0]])
        adapter = _lookup(cls, kind)
    if adapter is None:
        raise TypeError(
            f"{owner} coordinates must be an {kind} (or a type registered with "
            f"geosem_jax.interop.register_coordinates for {kind}), got {cls.__name__}"
            + _hint(coordinates)
        )
    _RESOLVED[(cls, kind)] = adapter
    return adapter


def _hint(coordinates: Any) -> str:
    import jax

    if isinstance(coordinates, jax.core.Tracer):
        return (
            "; NumPy matrices do not pass through jax transformations: inside jit, vmap or "
            "grad use gs.SE3/gs.SO3 (or jaxlie) coordinates"
        )
    return ""
