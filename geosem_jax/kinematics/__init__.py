"""Kinematics of URDF robots: trees, their serial chains, Jacobians, all with semantics.

- ``_urdf``: the strict URDF parser (plain dataclasses, no JAX);
- ``_joints``: the one table of joint types (local transform, Jacobian column, limits);
- ``_model``: the folded model of a tree or path and its unrolled evaluation (JAX, CasADi);
- ``_vectorized``: the evaluation for large trees, whose compiled size does not grow with it;
- ``_tree`` / ``_chain``: :class:`KinematicTree` and its serial view :class:`KinematicChain`;
- ``_jacobian``: :class:`JointJacobian`;
- ``_configuration``: configuration spaces (``neutral``, ``integrate``, ``difference``, ...);
- ``_mjcf``: MJCF models compiled by MuJoCo, converted into the URDF loader's description;
- ``_link_relations``: :class:`LinkPoses` (every link's pose over one array) and its generic
  base :class:`LinkRelations`.
"""

from geosem_jax.kinematics._chain import KinematicChain as KinematicChain
from geosem_jax.kinematics._jacobian import JointJacobian as JointJacobian
from geosem_jax.kinematics._joints import JOINT_TYPES as JOINT_TYPES
from geosem_jax.kinematics._joints import JointType as JointType
from geosem_jax.kinematics._link_relations import LinkPoses as LinkPoses
from geosem_jax.kinematics._link_relations import LinkRelations as LinkRelations
from geosem_jax.kinematics._mjcf import Inertial as Inertial
from geosem_jax.kinematics._mjcf import MjcfError as MjcfError
from geosem_jax.kinematics._mjcf import MjcfModel as MjcfModel
from geosem_jax.kinematics._mjcf import MjcfWarning as MjcfWarning
from geosem_jax.kinematics._mjcf import parse_mjcf as parse_mjcf
from geosem_jax.kinematics._tree import KinematicTree as KinematicTree
from geosem_jax.kinematics._urdf import Mimic as Mimic
from geosem_jax.kinematics._urdf import UrdfError as UrdfError
from geosem_jax.kinematics._urdf import UrdfJoint as UrdfJoint
from geosem_jax.kinematics._urdf import UrdfModel as UrdfModel
from geosem_jax.kinematics._urdf import UrdfWarning as UrdfWarning
from geosem_jax.kinematics._urdf import parse_urdf as parse_urdf
