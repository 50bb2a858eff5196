"""What trees and chains share: labels, semantics, and poses and Jacobians from the model."""

import functools
from collections.abc import Callable, Mapping
from typing import Any

import jax.numpy as jnp
import numpy as np

from geosem_jax._batching import check_chunk_size, over_batch_shards, over_chunks
from geosem_jax._operations import compose
from geosem_jax._relations import Pose
from geosem_jax._se3 import SE3
from geosem_jax._semantics import PoseCoordinatesSemantics, TwistCoordinatesSemantics
from geosem_jax.kinematics import _configuration
from geosem_jax.kinematics._dynamics import Dynamics
from geosem_jax.kinematics._jacobian import JointJacobian, JointValues
from geosem_jax.kinematics._kernels import materialize
from geosem_jax.kinematics._link_labels import resolve_labels
from geosem_jax.kinematics._link_relations import LinkPoses
from geosem_jax.kinematics._model import IDENTITY, Model
from geosem_jax.kinematics._velocity import check_representation, columns_in
from geosem_jax.kinematics._velocity_view import MotionMethods

__all__ = ["ModelView"]

Components = tuple[Any, ...]


class ModelView(MotionMethods, Dynamics):
    """Semantic poses, Jacobians, velocities and dynamics of the links of a `Model`.

    Subclasses set ``_what`` (``"chain"``/``"tree"``, for messages) and choose a default link.
    """

    __slots__ = ("_model", "_labels", "_pose_semantics", "_twist_semantics")
    _model: Model
    _labels: dict[str, tuple[str, str]]
    _pose_semantics: dict[str, PoseCoordinatesSemantics]
    _twist_semantics: dict[str, TwistCoordinatesSemantics]
    _what = "model"

    def _init_view(self, model: Model, labels: Mapping[str, tuple[str, str]] | None) -> None:
        set_ = object.__setattr__
        set_(self, "_model", model)
        resolved = resolve_labels(model.links, labels, self._what)
        set_(self, "_labels", resolved)
        base_frame, base_body = resolved[model.base]
        set_(
            self,
            "_pose_semantics",
            {
                link: PoseCoordinatesSemantics(
                    frame, frame, body, base_frame, base_frame, base_body, base_frame
                )
                for link, (frame, body) in resolved.items()
            },
        )
        set_(
            self,
            "_twist_semantics",
            {
                link: TwistCoordinatesSemantics(frame, body, base_body, base_frame)
                for link, (frame, body) in resolved.items()
            },
        )
        # The semantics must satisfy the SE3 representation rules (they do by construction).
        for link in model.links:
            Pose(self._pose_semantics[link], SE3.identity())

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    # -- description --------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The URDF robot name."""
        return self._model.urdf.name

    @property
    def base(self) -> str:
        """The base link name."""
        return self._model.base

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The independent joints, in the order of their numbers in ``q`` (see the class)."""
        return self._model.joint_names

    @property
    def joint_types(self) -> tuple[str, ...]:
        """The type (``"revolute"``, ``"continuous"``, ``"prismatic"``, ``"spherical"``,
        ``"floating"``, ``"planar"``) of each joint of ``joint_names``."""
        return tuple(kind.name for kind in self._model.joint_kinds)

    @property
    def dof(self) -> int:
        """The number of degrees of freedom, ``nv`` (the Jacobian's columns)."""
        return self._model.nv

    @property
    def nq(self) -> int:
        """The size of a configuration ``q`` (a quaternion joint has 4 or 7 numbers)."""
        return self._model.nq

    @property
    def nv(self) -> int:
        """The size of a velocity ``v`` (the tangent space; ``dof == nv``)."""
        return self._model.nv

    @property
    def q_names(self) -> tuple[str, ...]:
        """The name of each number of ``q``: a 1-dof joint's name, ``"<joint>:<component>"``
        for the others (``"root:x"``, ``"root:qw"``, ...)."""
        return self._model.q_names

    @property
    def v_names(self) -> tuple[str, ...]:
        """The name of each velocity (Jacobian column): a 1-dof joint's name,
        ``"<joint>:<component>"`` for the others (``"root:vx"``, ``"root:wz"``, ...)."""
        return self._model.v_names

    @property
    def lower(self) -> np.ndarray:
        """Lower limits of the numbers of ``q``, float64 ``(nq,)`` (``-inf`` for continuous
        joints and free positions, ``-1`` for quaternion components)."""
        return self._model.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper limits of the numbers of ``q``, float64 ``(nq,)``."""
        return self._model.upper

    @property
    def velocity_limit(self) -> np.ndarray:
        """The largest speed of each velocity ``v`` (rad/s, m/s), float64 ``(nv,)``: a joint's
        URDF ``<limit velocity>``, ``inf`` where none is given (and for the components of
        multi-dof joints and MJCF models)."""
        return self._model.velocity_limit

    @property
    def angular(self) -> np.ndarray:
        """bool ``(nq,)``: the number is an angle (``q`` and ``q + 2 pi`` give the same
        pose), as for revolute and continuous joints and a planar joint's ``θ``."""
        return self._model.q_angular

    @property
    def wraps(self) -> np.ndarray:
        """bool ``(nq,)``: an unbounded angle (continuous joint, planar ``θ``): any value is
        valid and ``q`` and ``q + 2 pi`` are the same configuration (limits ``±inf``)."""
        return self._model.q_wraps

    # -- configuration space (see ``_configuration``) -------------------------------------------
    def neutral(self) -> np.ndarray:
        """The neutral configuration, float64 ``(nq,)``: zero joint values, identity
        quaternions (MJCF models: MuJoCo's ``qpos0``)."""
        return _configuration.neutral(self._model)

    def integrate(self, q: JointValues, v: JointValues) -> Any:
        """``q ⊕ v``, ``(*batch, nq)``: each joint moved by its velocity ``v`` (``(*batch,
        nv)``) for unit time, on its Lie group (``T @ exp(ξ)`` for floating and planar
        joints, ``q ⊗ exp(ω)`` for spherical ones): pinocchio's ``integrate``."""
        return _configuration.integrate(self._model, q, v)

    def difference(self, q0: JointValues, q1: JointValues) -> Any:
        """``v`` with ``integrate(q0, v) == q1``, ``(*batch, nv)``: pinocchio's
        ``difference``."""
        return _configuration.difference(self._model, q0, q1)

    def random_configuration(self, key: Any, shape: Any = (), dtype: Any = None) -> Any:
        """Random configurations ``(*shape, nq)`` within the limits (unbounded angles in
        ``[-π, π]``, free positions in ``[-1, 1]``, uniform rotations)."""
        return _configuration.random_configuration(self._model, key, shape, dtype)

    def normalize(self, q: JointValues) -> Any:
        """``q`` with every quaternion scaled to unit norm."""
        return _configuration.normalize(self._model, q)

    @property
    def mimic(self) -> dict[str, tuple[str, float, float]]:
        """``{mimic joint: (master, multiplier, offset)}``: ``q_joint = m * q_master + offset``."""
        return dict(self._model.mimic)

    @property
    def links(self) -> tuple[str, ...]:
        """The link names, base first (tree order), fixed-joint links included."""
        return self._model.links

    @property
    def labels(self) -> dict[str, tuple[str, str]]:
        """``{link: (frame label, body label)}`` for every link."""
        return dict(self._labels)

    # -- kinematics ---------------------------------------------------------------------------
    def _link(self, link: str | None) -> str:
        if link is None or link not in self._labels:
            raise ValueError(
                f"link {link!r} is not a link of the {self._what} "
                f"{self._describe()}; links: {list(self._model.links)}"
            )
        return link

    def _describe(self) -> str:
        return f"below {self.base!r}"

    def _what_name(self) -> str:
        return self._what

    def _base_root(self, base_pose: Pose | None, q: Any) -> tuple[Any, Components | None]:
        """The semantic check of ``base_pose`` (against the base link's pose semantics) and
        its components; ``(None, None)`` without a base pose."""
        if base_pose is None:
            return None, None
        if not isinstance(base_pose, Pose):
            raise TypeError(
                f"base_pose must be a gs.Pose of the base {self.base!r} w.r.t. a world frame "
                f"(Pose(({self.base},[{self.base}])|...,(w,[w])|W,[w])), got "
                f"{type(base_pose).__name__}"
            )
        return base_pose, base_pose.coordinates._c

    def _pose(
        self,
        q: JointValues,
        link: str,
        base_pose: Pose | None = None,
        chunk_size: int | None = None,
    ) -> Pose:
        """The pose of ``link`` from the joints on its path only; shard by shard for a sharded
        batch (see `over_batch_shards`), in chunks of
        ``chunk_size`` configurations when given."""
        chunk_size = check_chunk_size(chunk_size)  # before the cache: True == 1 there
        return over_batch_shards(_pose_fn(self, link, chunk_size), q, base_pose)

    def _link_poses(
        self, q: JointValues, base_pose: Pose | None = None, chunk_size: int | None = None
    ) -> LinkPoses:
        """The poses of every link as one [`LinkPoses`][] (sharded and chunked as
        `_pose`)."""
        chunk_size = check_chunk_size(chunk_size)
        return over_batch_shards(_link_poses_fn(self, chunk_size), q, base_pose)

    def _local_pose(self, q: JointValues, link: str, base_pose: Pose | None) -> Pose:
        base_pose, root = self._base_root(base_pose, q)
        ops, components, batch, dtype = self._model.prepare(q)
        if root is not None:
            batch = tuple(np.broadcast_shapes(batch, base_pose.coordinates.batch_axes))
        if not ops.is_jax and root is None:
            frame = self._model.pose_right_to_left(ops, components, link)
        else:
            frame = self._model.frames(
                ops, components, (link,), IDENTITY if root is None else root
            )[link]
        coordinates = SE3._from_components(materialize(ops, frame, batch, dtype, q))
        return Pose._make(self._semantics_wrt(link, base_pose), coordinates)

    def _local_link_poses(self, q: JointValues, base_pose: Pose | None) -> LinkPoses:
        base_pose, root = self._base_root(base_pose, q)
        ops, components, batch, dtype = self._model.prepare(q)
        if root is not None:
            batch = tuple(np.broadcast_shapes(batch, base_pose.coordinates.batch_axes))
        links = self._model.links
        semantics = tuple(self._semantics_wrt(link, base_pose) for link in links)
        root = IDENTITY if root is None else root
        if ops.is_jax:
            coordinates: Any = self._model.link_poses(components, root, batch, dtype)
        else:
            frames = self._model.frames(ops, components, links, root)
            coordinates = tuple(
                SE3._from_components(materialize(ops, frames[link], batch, dtype, q))
                for link in links
            )
        return LinkPoses._make(links, semantics, coordinates)

    def _semantics_wrt(self, link: str, base_pose: Pose | None) -> Any:
        semantics: Any = self._pose_semantics[link]
        if base_pose is not None:
            # The rule is the semantic composition T_w_base @ T_base_link (SemanticError for
            # a base pose of the wrong frames); the numbers are computed by the kernels.
            semantics = compose(base_pose.semantics, semantics)
        return semantics

    def _pose_and_jacobian(
        self, q: JointValues, link: str, representation: str = "local_world_aligned"
    ) -> tuple[Pose, JointJacobian]:
        check_representation(representation)
        return over_batch_shards(_pose_and_jacobian_fn(self, link, representation), q)

    def _local_pose_and_jacobian(
        self, q: JointValues, link: str, representation: str = "local_world_aligned"
    ) -> tuple[Pose, JointJacobian]:
        semantics = self.twist_semantics_in(link, representation)
        ops, components, batch, dtype = self._model.prepare(q)
        frames = self._model.frames(ops, components, (link,), with_moving=True)
        columns = self._model.jacobian_columns(frames, link)
        frame = frames[link] if link != self._model.base else IDENTITY
        columns = columns_in(frame, columns, representation)
        rows = [
            materialize(ops, tuple(column[row] for column in columns), batch, dtype, q)
            for row in range(6)
        ]
        if not ops.is_jax:
            matrix = ops.matrix(rows)
        elif self.dof == 0:
            matrix = jnp.zeros((*batch, 6, 0), dtype)
        else:
            # Entries stacked on a leading axis, then moved last: XLA:CPU writes each entry in
            # one contiguous loop and transposes once (2x faster than a minor-axis stack).
            flat = jnp.stack([entry for row in rows for entry in row], axis=0)
            matrix = jnp.moveaxis(flat, 0, -1).reshape(*batch, 6, self.dof)
        pose = Pose._make(
            self._pose_semantics[link],
            SE3._from_components(materialize(ops, frames[link], batch, dtype, q)),
        )
        return pose, JointJacobian(semantics, matrix, self._model.v_names)

    def _casadi_function(self, link: str) -> Any:
        import casadi

        q = casadi.SX.sym("q", self.nq)
        matrix = self._local_pose(q, link, None).coordinates.as_matrix()
        return casadi.Function("fk", [q], [matrix], ["q"], ["T"])


# One function object per (model view, link(s), chunk): sharded programs are compiled once.
@functools.lru_cache(maxsize=256)
def _pose_fn(view: ModelView, link: str, chunk_size: int | None) -> Callable[[Any, Any], Pose]:
    def pose(q: Any, base_pose: Pose | None) -> Pose:
        return over_chunks(lambda q, b: view._local_pose(q, link, b), chunk_size, q, base_pose)

    return pose


@functools.lru_cache(maxsize=64)
def _link_poses_fn(view: ModelView, chunk_size: int | None) -> Callable[[Any, Any], LinkPoses]:
    def poses(q: Any, base_pose: Pose | None) -> LinkPoses:
        return over_chunks(view._local_link_poses, chunk_size, q, base_pose)

    return poses


@functools.lru_cache(maxsize=256)
def _pose_and_jacobian_fn(
    view: ModelView, link: str, representation: str
) -> Callable[[Any], tuple[Pose, JointJacobian]]:
    return lambda q: view._local_pose_and_jacobian(q, link, representation)
