"""geosem_jax: semantically checked, differentiable and fast rigid-body geometry in JAX.

Conventions (see the README): quaternions ``wxyz`` (Hamilton); twists ``(v, omega)``, wrenches
``(f, tau)``; ``Pose((a,[a])|A,(b,[b])|B,[b])`` holds ``T_b_a`` with ``p_b = T_b_a @ p_a``;
composition in matrix order; Jacobians for the right perturbation ``X @ exp(tau)``.
"""

from geosem_jax import backend as backend
from geosem_jax import batching as batching
from geosem_jax import collision as collision
from geosem_jax import examples_data as examples_data
from geosem_jax import spatial as spatial
from geosem_jax import testing as testing
from geosem_jax._errors import SemanticError as SemanticError
from geosem_jax._errors import SemanticWarning as SemanticWarning
from geosem_jax._errors import checks as checks
from geosem_jax._errors import get_checks as get_checks
from geosem_jax._errors import print_checks as print_checks
from geosem_jax._errors import set_checks as set_checks
from geosem_jax._format import format_kdl as format_kdl
from geosem_jax._frame_graph import FrameGraph as FrameGraph
from geosem_jax._frame_graph import FrameLookupError as FrameLookupError
from geosem_jax._interpolation import PoseTrajectory as PoseTrajectory
from geosem_jax._interpolation import interpolate as interpolate
from geosem_jax._operations import Verdict as Verdict
from geosem_jax._operations import check as check
from geosem_jax._operations import compose as compose
from geosem_jax._operations import expect as expect
from geosem_jax._operations import inverse as inverse
from geosem_jax._operations import power as power
from geosem_jax._relations import AngularAcceleration as AngularAcceleration
from geosem_jax._relations import AngularVelocity as AngularVelocity
from geosem_jax._relations import Force as Force
from geosem_jax._relations import LinearAcceleration as LinearAcceleration
from geosem_jax._relations import LinearVelocity as LinearVelocity
from geosem_jax._relations import Momentum as Momentum
from geosem_jax._relations import Orientation as Orientation
from geosem_jax._relations import Pose as Pose
from geosem_jax._relations import Position as Position
from geosem_jax._relations import Relation as Relation
from geosem_jax._relations import SpatialAcceleration as SpatialAcceleration
from geosem_jax._relations import SpatialInertia as SpatialInertia
from geosem_jax._relations import Torque as Torque
from geosem_jax._relations import Twist as Twist
from geosem_jax._relations import Wrench as Wrench
from geosem_jax._se3 import SE3 as SE3
from geosem_jax._semantics import (
    AngularAccelerationCoordinatesSemantics as AngularAccelerationCoordinatesSemantics,
)
from geosem_jax._semantics import AngularAccelerationSemantics as AngularAccelerationSemantics
from geosem_jax._semantics import (
    AngularVelocityCoordinatesSemantics as AngularVelocityCoordinatesSemantics,
)
from geosem_jax._semantics import AngularVelocitySemantics as AngularVelocitySemantics
from geosem_jax._semantics import CoordinatesSemantics as CoordinatesSemantics
from geosem_jax._semantics import ForceCoordinatesSemantics as ForceCoordinatesSemantics
from geosem_jax._semantics import ForceSemantics as ForceSemantics
from geosem_jax._semantics import (
    LinearAccelerationCoordinatesSemantics as LinearAccelerationCoordinatesSemantics,
)
from geosem_jax._semantics import LinearAccelerationSemantics as LinearAccelerationSemantics
from geosem_jax._semantics import (
    LinearVelocityCoordinatesSemantics as LinearVelocityCoordinatesSemantics,
)
from geosem_jax._semantics import LinearVelocitySemantics as LinearVelocitySemantics
from geosem_jax._semantics import MomentumCoordinatesSemantics as MomentumCoordinatesSemantics
from geosem_jax._semantics import MomentumSemantics as MomentumSemantics
from geosem_jax._semantics import (
    OrientationCoordinatesSemantics as OrientationCoordinatesSemantics,
)
from geosem_jax._semantics import OrientationSemantics as OrientationSemantics
from geosem_jax._semantics import PoseCoordinatesSemantics as PoseCoordinatesSemantics
from geosem_jax._semantics import PoseSemantics as PoseSemantics
from geosem_jax._semantics import PositionCoordinatesSemantics as PositionCoordinatesSemantics
from geosem_jax._semantics import PositionSemantics as PositionSemantics
from geosem_jax._semantics import Semantics as Semantics
from geosem_jax._semantics import (
    SpatialAccelerationCoordinatesSemantics as SpatialAccelerationCoordinatesSemantics,
)
from geosem_jax._semantics import SpatialAccelerationSemantics as SpatialAccelerationSemantics
from geosem_jax._semantics import (
    SpatialInertiaCoordinatesSemantics as SpatialInertiaCoordinatesSemantics,
)
from geosem_jax._semantics import SpatialInertiaSemantics as SpatialInertiaSemantics
from geosem_jax._semantics import TorqueCoordinatesSemantics as TorqueCoordinatesSemantics
from geosem_jax._semantics import TorqueSemantics as TorqueSemantics
from geosem_jax._semantics import TwistCoordinatesSemantics as TwistCoordinatesSemantics
from geosem_jax._semantics import TwistSemantics as TwistSemantics
from geosem_jax._semantics import WrenchCoordinatesSemantics as WrenchCoordinatesSemantics
from geosem_jax._semantics import WrenchSemantics as WrenchSemantics
from geosem_jax._so3 import SO3 as SO3
from geosem_jax._so3 import RollPitchYaw as RollPitchYaw
from geosem_jax._validation import checkify as checkify
from geosem_jax._validation import value_checks as value_checks
from geosem_jax.kinematics import JointJacobian as JointJacobian
from geosem_jax.kinematics import KinematicChain as KinematicChain
from geosem_jax.kinematics import KinematicTree as KinematicTree
from geosem_jax.kinematics import LinkPoses as LinkPoses
from geosem_jax.kinematics import LinkTwists as LinkTwists
from geosem_jax.kinematics import MjcfError as MjcfError
from geosem_jax.kinematics import MjcfWarning as MjcfWarning
from geosem_jax.kinematics import UrdfError as UrdfError
from geosem_jax.kinematics import UrdfWarning as UrdfWarning

__version__ = "0.1.0"
