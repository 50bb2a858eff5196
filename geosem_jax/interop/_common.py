"""What every converter of [`geosem_jax.interop`][] shares: coordinates or a relation.

Every ``from_<library>(obj, semantics=None)`` converts the foreign object to this library's
coordinates ([`SO3`][geosem_jax.SO3], [`SE3`][geosem_jax.SE3] or a ``(*batch, 6)`` array)
and, when ``semantics`` is given, wraps them in the relation those semantics name — with the
construction checks of that relation. Every ``to_<library>(x)`` takes coordinates or a
relation and reads the coordinates (the semantics cannot travel where the foreign type has no
place for them; ROS messages are the exception, see `geosem_jax.interop._ros`).
"""

from typing import Any

import numpy as np

from geosem_jax._coordinate_adapters import KINDS, coordinate_ops
from geosem_jax._relations import Relation
from geosem_jax._semantics import CoordinatesSemantics
from geosem_jax._validation import check_dtype, check_finite, check_trailing_shape


def relation_or_coordinates(
    coordinates: Any, semantics: Any, relation: type[Relation], source: str
) -> Any:
    """``coordinates`` itself when ``semantics`` is ``None``, else ``relation(semantics, …)``.

    ``source`` names the foreign object in the error raised when the semantics belong to
    another relation (a pinocchio ``Motion`` is a Twist, never a Wrench).
    """
    if semantics is None:
        return coordinates
    if not isinstance(semantics, relation.semantics_class):
        expected = relation.semantics_class.__name__
        got = type(semantics).__name__
        hint = (
            ""
            if isinstance(semantics, CoordinatesSemantics)
            else " (semantics with a coordinate frame)"
        )
        raise TypeError(
            f"a {source} converts to a {relation.__name__}: semantics must be a {expected}"
            f"{hint}, got {got}: {semantics}"
        )
    return relation(semantics, coordinates)


def native_coordinates(x: Any) -> Any:
    """The coordinates of a relation (``x`` itself if it is none), foreign Pose/Orientation
    coordinates (the §7 adapters: jaxlie, NumPy matrices) read as this library's SE3/SO3."""
    if not isinstance(x, Relation):
        return x
    kind = x.coordinates_kind
    if kind in KINDS:
        return coordinate_ops(x.coordinates, kind, type(x).__name__).to_native(x.coordinates)
    return x.coordinates


def coordinates_of(x: Any, accepted: tuple[type, ...], target: str) -> Any:
    """The coordinates of a relation (see [`native_coordinates`][]), or ``x`` itself;
    ``TypeError`` unless of an ``accepted`` type."""
    coordinates = native_coordinates(x)
    if not isinstance(coordinates, accepted):
        names = " or ".join(t.__name__ for t in accepted)
        raise TypeError(
            f"{target} takes an {names} or a relation holding one, got {type(x).__name__}"
            + (f" with {type(coordinates).__name__} coordinates" if isinstance(x, Relation) else "")
        )
    return coordinates


def float_array(value: Any, name: str, trailing: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float64 NumPy array of shape ``(*batch, *trailing)``; ``ValueError``
    naming ``name`` for another shape or non-finite values, ``TypeError`` for non-numbers."""
    try:
        given = np.asarray(value)
        if not (np.issubdtype(given.dtype, np.integer) or given.dtype == np.bool_):
            check_dtype(name, given.dtype)  # complex, half precision: TypeError (issue 28.8)
        array = given.astype(np.float64)
    except (TypeError, ValueError) as error:
        if isinstance(error, TypeError) and str(error).startswith(name):
            raise
        raise TypeError(f"{name} must be numbers, got {type(value).__name__}: {error}") from None
    check_trailing_shape(name, array, trailing)
    check_finite(name, array)
    return array


NORMALIZE_HINT = "pass normalize=True to accept any non-zero quaternion and normalise it"


def conversion_error(error: ValueError, source: str) -> ValueError:
    """``error`` of a group constructor, reworded for a converter that has no ``normalize``
    argument (issue 28.19: "pass normalize=True" named an argument the converter lacks)."""
    text = str(error).replace(
        NORMALIZE_HINT, f"normalise the quaternion of the {source} first (q / |q|)"
    )
    return ValueError(text)
