"""Collision geometry: primitives placed by semantic Poses, exact signed distances, robot models.

- ``Sphere``, ``Capsule``, ``Box``, ``HalfSpace``: the primitives (``_shapes``);
- ``distance(a, pose_a, b, pose_b)``: the signed distance of two placed shapes (``_distance``,
  on the bare-array kernels of ``_kernels``);
- ``CollisionWorld``: obstacles placed in one frame, from Poses or a ``FrameGraph``;
- ``CollisionModel``: a robot's ``<collision>`` geometry attached to its links, the checked
  pairs and their distances at joint values ``q`` (``_model``, ``_urdf_geometry``).
"""

from geosem_jax.collision._distance import CollisionWorld as CollisionWorld
from geosem_jax.collision._distance import distance as distance
from geosem_jax.collision._model import CollisionModel as CollisionModel
from geosem_jax.collision._shapes import Box as Box
from geosem_jax.collision._shapes import Capsule as Capsule
from geosem_jax.collision._shapes import HalfSpace as HalfSpace
from geosem_jax.collision._shapes import Shape as Shape
from geosem_jax.collision._shapes import Sphere as Sphere
from geosem_jax.collision._urdf_geometry import bounding_capsule as bounding_capsule
