"""Kinematics of URDF robots: trees, their serial chains and Jacobians, all with semantics.

[`KinematicTree`][] is the whole robot below a base link with one joint vector;
[`KinematicChain`][] its serial view from a base to a tip; both give every link's pose as one
[`LinkPoses`][] and Jacobians as a [`JointJacobian`][]. [`parse_urdf`][] is the strict parser
they share ([`UrdfError`][] names what it refuses, [`UrdfWarning`][] what it ignores).
"""

# Modules: _urdf (the strict URDF parser: plain dataclasses, no JAX); _joints (the one table of
# joint types); _model (the folded model of a tree or path and its evaluation, JAX and CasADi);
# _vectorized (the evaluation for large trees); _tree / _chain (KinematicTree, KinematicChain);
# _jacobian (JointJacobian); _link_relations (LinkPoses on the generic LinkRelations base);
# _configuration (configuration spaces: neutral, integrate, difference, ...); _mjcf (MJCF
# models compiled by MuJoCo, converted into the URDF loader's description).

from geosem_jax.kinematics._chain import KinematicChain as KinematicChain
from geosem_jax.kinematics._jacobian import JointJacobian as JointJacobian
from geosem_jax.kinematics._joints import JOINT_TYPES as JOINT_TYPES
from geosem_jax.kinematics._joints import JointType as JointType
from geosem_jax.kinematics._link_relations import LinkPoses as LinkPoses
from geosem_jax.kinematics._link_relations import LinkRelations as LinkRelations
from geosem_jax.kinematics._link_relations import LinkTwists as LinkTwists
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
