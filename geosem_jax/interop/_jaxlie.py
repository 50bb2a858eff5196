"""jaxlie ``SO3``/``SE3`` <-> [`SO3`][geosem_jax.SO3]/[`SE3`][geosem_jax.SE3] (and relations).

Both libraries store quaternions ``wxyz`` and SE3 as ``wxyz_xyz`` 7-vectors, and both put the
linear part first in SE3 tangents ``(v, omega)``, so the conversion copies parameters: batch
axes are kept, no reordering. jaxlie is imported only inside these functions.
"""

from typing import Any

from geosem_jax._relations import Orientation, Pose
from geosem_jax._se3 import SE3
from geosem_jax._so3 import SO3
from geosem_jax.interop._common import conversion_error, coordinates_of, relation_or_coordinates


def from_jaxlie(element: Any, semantics: Any = None) -> Any:
    """``SO3``/``SE3`` coordinates (or, with ``semantics``, the Orientation/Pose) of a
    ``jaxlie.SO3``/``jaxlie.SE3``, batch axes kept.

    ``from_jaxlie(T).as_matrix() == T.as_matrix()``; ``T_b_a`` stays ``T_b_a``
    (``p_b = T @ p_a`` in both libraries). A non-unit quaternion raises ``ValueError``.
    """
    import jaxlie

    try:
        if isinstance(element, jaxlie.SE3):
            coordinates: Any = SE3.from_parameters(element.wxyz_xyz)
            return relation_or_coordinates(coordinates, semantics, Pose, "jaxlie.SE3")
        if isinstance(element, jaxlie.SO3):
            coordinates = SO3.from_quaternion_wxyz(element.wxyz)
            return relation_or_coordinates(coordinates, semantics, Orientation, "jaxlie.SO3")
    except ValueError as error:
        raise conversion_error(error, f"jaxlie.{type(element).__name__}") from None
    raise TypeError(f"from_jaxlie takes a jaxlie.SO3 or jaxlie.SE3, got {type(element).__name__}")


def to_jaxlie(x: Any) -> Any:
    """The ``jaxlie.SO3``/``jaxlie.SE3`` of an ``SO3``/``SE3`` or an Orientation/Pose.

    ``to_jaxlie(T).parameters() == T.parameters()`` (``wxyz`` / ``wxyz_xyz``), batch axes kept.
    """
    import jaxlie

    coordinates = coordinates_of(x, (SO3, SE3), "to_jaxlie")
    if isinstance(coordinates, SE3):
        return jaxlie.SE3(wxyz_xyz=coordinates.parameters())
    return jaxlie.SO3(wxyz=coordinates.parameters())
