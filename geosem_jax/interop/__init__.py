"""Interop: ROS ``geometry_msgs``, scipy ``Rotation``, pinocchio and jaxlie, with semantics.

Each ``from_<library>(obj, semantics=None)`` gives this library's coordinates (``SO3``,
``SE3`` or a ``(*batch, 6)`` array) or, with ``semantics``, the relation; ROS messages carry
frame ids, so [`from_ros`][] always gives a relation. Each ``to_<library>(x)`` takes
coordinates or a relation. The foreign libraries are imported only inside these functions:
``import geosem_jax.interop`` imports none of them, and none is a dependency.

Foreign coordinates under the relations (the paper's §7): ``gs.Pose(semantics, T)`` and
``gs.Orientation(semantics, R)`` also accept ``jaxlie.SE3``/``jaxlie.SO3`` and NumPy
``(*batch, 4, 4)``/``(*batch, 3, 3)`` matrices, and any type registered with
[`register_coordinates`][] and a [`TransformAdapter`][]/[`RotationAdapter`][]; the
semantic rules run unchanged and results come back in the foreign type.

Conventions handled here, so that callers never reorder by hand:

- geosem_jax: quaternions ``wxyz``; twists ``(v, omega)``, wrenches ``(f, tau)``; a Pose
  holds ``T_ref_point`` (``p_ref = T @ p_point``).
- ROS ``geometry_msgs``: quaternion fields ``x, y, z, w``; ``linear``/``angular`` and
  ``force``/``torque`` fields; a ``TransformStamped`` holds ``T_parent_child``.
- scipy ``Rotation``: ``xyzw`` (read here with ``scalar_first=True``).
- pinocchio: ``XYZQUAT`` is ``xyz`` then ``xyzw``; ``Motion`` ``(v, omega)``, ``Force``
  ``(f, tau)``; ``SE3`` ``oMi`` (``p_o = oMi * p_i``).
- jaxlie: ``wxyz``, ``SE3`` parameters ``wxyz_xyz``, tangents ``(v, omega)``, ``T_world_body``.
"""

from geosem_jax._coordinate_adapters import CoordinatesAdapter as CoordinatesAdapter
from geosem_jax._coordinate_adapters import RotationAdapter as RotationAdapter
from geosem_jax._coordinate_adapters import TransformAdapter as TransformAdapter
from geosem_jax._coordinate_adapters import register_coordinates as register_coordinates
from geosem_jax.interop._jaxlie import from_jaxlie as from_jaxlie
from geosem_jax.interop._jaxlie import to_jaxlie as to_jaxlie
from geosem_jax.interop._pinocchio import from_pinocchio as from_pinocchio
from geosem_jax.interop._pinocchio import to_pinocchio as to_pinocchio
from geosem_jax.interop._ros import from_ros as from_ros
from geosem_jax.interop._ros import message_type as message_type
from geosem_jax.interop._ros import to_ros as to_ros
from geosem_jax.interop._scipy import from_scipy as from_scipy
from geosem_jax.interop._scipy import to_scipy as to_scipy
