"""What both IK solvers share: the target check, joint limits, pose errors and the result."""

import dataclasses
import functools
from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax._se3 import se3_compose, se3_inverse, se3_log


def check_target(chain: gs.KinematicChain, target: Any) -> gs.Pose:
    """Raise ``SemanticError`` unless ``target`` has the semantics of the chain's tip pose.

    The expected semantics are ``Pose((tip,[tip])|tip,(base,[base])|base,[base])`` in the
    chain's labels; a wrong body, an inverted pose or a wrong coordinate frame is refused
    before any numeric work.
    """
    if not isinstance(target, gs.Pose):
        raise TypeError(
            f"target must be a gs.Pose with semantics {chain.pose_semantics()}, got "
            f"{type(target).__name__}"
        )
    # Always enforced: a solver fed the wrong pose would "converge" to a wrong robot motion.
    if gs.get_checks() == "raise":
        return cast(gs.Pose, gs.expect(target, chain.pose_semantics()))
    with gs.checks("raise"):
        return cast(gs.Pose, gs.expect(target, chain.pose_semantics()))


def check_start(chain: gs.KinematicChain, q0: Any, batch: tuple[int, ...]) -> Any:
    """``q0`` (default: :func:`default_start`) after checking its shape against the targets."""
    if q0 is None:
        return default_start(chain)
    shape = np.shape(q0)
    if shape[-1:] != (chain.dof,) or shape[:-1] not in ((), batch):
        raise ValueError(
            f"q0 must have shape ({chain.dof},) or (*batch, {chain.dof}) with batch {batch}, "
            f"got {shape}"
        )
    return q0


@dataclasses.dataclass(frozen=True)
class JointLimits:
    """Joint limits as the solvers apply them (float64 numpy, shape ``(dof,)``).

    Revolute and continuous joints are *wrapped* by multiples of 2π towards the middle of
    their range before clipping — clipping an angle that left a wide range by a full turn
    would throw away a good iterate.
    """

    lower: np.ndarray
    upper: np.ndarray
    angular: np.ndarray
    """Whether each joint is an angle (revolute/continuous) and may be wrapped."""

    @classmethod
    def of(cls, chain: gs.KinematicChain) -> "JointLimits":
        return _limits_of(chain)

    @property
    def center(self) -> np.ndarray:
        """The middle of each range (0 for joints without finite limits)."""
        finite = np.isfinite(self.lower) & np.isfinite(self.upper)
        return 0.5 * (np.where(finite, self.lower, 0.0) + np.where(finite, self.upper, 0.0))

    def apply(self, q: jax.Array) -> jax.Array:
        """``q`` wrapped (angles) and clipped into ``[lower, upper]``."""
        center = jnp.asarray(self.center, q.dtype)
        turns = jnp.round((q - center) / (2 * np.pi))
        q = jnp.where(self.angular, q - 2 * np.pi * turns, q)
        return jnp.clip(q, self.lower.astype(q.dtype), self.upper.astype(q.dtype))

    def sample(self, key: jax.Array | np.ndarray, shape: tuple[int, ...], dtype: Any) -> jax.Array:
        """Uniform joint vectors within the limits (angles within ±π where unbounded)."""
        low = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        high = np.where(np.isfinite(self.upper), self.upper, np.pi)
        return jax.random.uniform(key, (*shape, len(low)), dtype=dtype, minval=low, maxval=high)


DEFAULT_KEY = np.zeros(2, np.uint32)
"""``jax.random.PRNGKey(0)``, without a device call: the default key for random seeds."""


@functools.lru_cache(maxsize=64)
def _limits_of(chain: gs.KinematicChain) -> JointLimits:
    angular = np.asarray(chain.angular, bool)
    return JointLimits(np.asarray(chain.lower, float), np.asarray(chain.upper, float), angular)


@functools.lru_cache(maxsize=64)
def default_start(chain: gs.KinematicChain) -> np.ndarray:
    """The middle of the joint limits (0 for unbounded joints)."""
    return np.asarray(JointLimits.of(chain).center, np.float32)


def error_twist(target: gs.SE3, achieved: gs.SE3) -> tuple[Any, ...]:
    """``log(T_target^-1 @ T_achieved)`` as its six components ``(v, omega)``."""
    error = se3_compose(se3_inverse(target._c), achieved._c)
    v, omega = se3_log(achieved.ops, error)
    return tuple(v) + tuple(omega)


def pose_errors(target: gs.SE3, achieved: gs.SE3) -> tuple[Any, Any]:
    """Position error ``|t - t_target|`` (m) and rotation angle of ``R_target^T R`` (rad)."""
    ops = achieved.ops
    dp = [a - b for a, b in zip(achieved.xyz_components, target.xyz_components, strict=True)]
    position = ops.sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2])
    rotation_error = (target.rotation().inverse() @ achieved.rotation()).log()
    if ops.is_jax:
        return position, jnp.linalg.norm(rotation_error, axis=-1)
    return position, ops.sqrt(rotation_error.T @ rotation_error)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class IKSolution:
    """The result of an IK solve, batched like the targets.

    ``converged`` is decided from the *achieved* pose, checked by forward kinematics against
    the target (``position_error <= position_tolerance`` and
    ``rotation_error <= rotation_tolerance``), never from a solver's status alone.
    """

    q: Any
    """Joint values, shape ``(*batch, dof)``."""
    pose: gs.Pose
    """The achieved tip pose ``FK(q)``, with the chain's tip-pose semantics."""
    converged: Any
    """Shape ``batch``, bool."""
    position_error: Any
    """``|t(q) - t_target|`` in metres, shape ``batch``."""
    rotation_error: Any
    """Angle of ``R_target^T R(q)`` in radians, shape ``batch``."""
    iterations: Any
    """Solver iterations used, shape ``batch``."""


def solution_from(
    chain: gs.KinematicChain,
    target: gs.Pose,
    q: Any,
    iterations: Any,
    position_tolerance: float,
    rotation_tolerance: float,
) -> IKSolution:
    """Verify ``q`` by forward kinematics and package the result."""
    achieved = chain.pose(q)
    position_error, rotation_error = pose_errors(target.coordinates, achieved.coordinates)
    converged = (position_error <= position_tolerance) & (rotation_error <= rotation_tolerance)
    return IKSolution(q, achieved, converged, position_error, rotation_error, iterations)
