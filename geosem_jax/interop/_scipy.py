"""scipy ``Rotation`` <-> [`SO3`][geosem_jax.SO3] / [`Orientation`][geosem_jax.Orientation].

scipy stores quaternions ``xyzw`` (scalar last); this library ``wxyz``. A ``Rotation`` holding
a batch of any shape (``Rotation.shape``) converts to an ``SO3`` of the same batch axes, and
back. scipy is imported only inside these functions.
"""

from typing import Any

import jax.numpy as jnp
import numpy as np

from geosem_jax._relations import Orientation
from geosem_jax._so3 import SO3
from geosem_jax.interop._common import coordinates_of, relation_or_coordinates


def from_scipy(rotation: Any, semantics: Any = None) -> Any:
    """An ``SO3`` (or, with ``semantics``, an [`Orientation`][geosem_jax.Orientation]) from a
    ``scipy.spatial.transform.Rotation``.

    ``from_scipy(r).as_matrix() == r.as_matrix()``; batch axes ``r.shape`` (``()`` for a
    single rotation). The quaternion is read scalar first (``r.as_quat(scalar_first=True)``),
    so no ``xyzw``/``wxyz`` reordering is left to the caller.
    """
    from scipy.spatial.transform import Rotation

    if not isinstance(rotation, Rotation):
        raise TypeError(
            f"from_scipy takes a scipy.spatial.transform.Rotation, got {type(rotation).__name__}"
        )
    wxyz = jnp.asarray(rotation.as_quat(canonical=False, scalar_first=True))
    return relation_or_coordinates(
        SO3.from_quaternion_wxyz(wxyz), semantics, Orientation, "scipy Rotation"
    )


def to_scipy(x: Any) -> Any:
    """The ``scipy.spatial.transform.Rotation`` of an ``SO3`` or an Orientation (any batch).

    ``to_scipy(R).as_matrix() == R.as_matrix()``; ``to_scipy(R).shape == R.batch_axes``.
    An ``SE3``/Pose raises ``TypeError``: take its ``.rotation()`` / ``.orientation()``.
    """
    from scipy.spatial.transform import Rotation

    rotation = coordinates_of(x, (SO3,), "to_scipy")
    wxyz = np.asarray(rotation.as_quaternion_wxyz(), dtype=np.float64)
    return Rotation.from_quat(wxyz, scalar_first=True)
