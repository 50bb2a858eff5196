"""``KinematicTree``: a whole URDF robot below a base link, one joint vector for all of it."""

import os
from collections.abc import Mapping
from typing import Any

import jax

from geosem_jax._relations import Pose
from geosem_jax._semantics import PoseCoordinatesSemantics, TwistCoordinatesSemantics
from geosem_jax.kinematics._chain import KinematicChain
from geosem_jax.kinematics._jacobian import JointJacobian, JointValues
from geosem_jax.kinematics._link_relations import LinkPoses
from geosem_jax.kinematics._mjcf import parse_mjcf
from geosem_jax.kinematics._model import Model
from geosem_jax.kinematics._urdf import (
    FLOATING_BASE_LINK,
    UrdfModel,
    chain_joints,
    parse_urdf,
    with_floating_base,
)
from geosem_jax.kinematics._view import ModelView

__all__ = ["KinematicTree"]


class KinematicTree(ModelView):
    """Every link of a URDF robot below ``base``, with semantic kinematics.

    The joint vector ``q`` (shape ``(*batch, dof)``) holds the independent moving joints
    (`joint_names`) depth first from the base, the children of a link in the order of
    their joint names: urdfdom's, and so pinocchio's, order (with no continuous joints,
    pinocchio's ``q`` is this ``q``; pinocchio stores a continuous joint as ``(cos, sin)``).
    Mimic joints (`mimic`) are not degrees of freedom: their value is
    ``multiplier * q[master] + offset``. If ``base`` is not the root, masters of mimic joints
    outside the subtree are appended after the subtree's own joints.

    The pose of a link is ``Pose((link,[link])|link,(base,[base])|base,[base])`` (labels as
    for [`KinematicChain`][]); with ``base_pose``, a ``Pose((base,[base])|base,
    (w,[w])|W,[w])`` of the base w.r.t. a world frame (a floating base), the poses are
    ``gs.compose(base_pose, pose)``, w.r.t. ``w`` (the semantics are checked by that rule:
    a base pose of other frames raises ``SemanticError``). Batched, ``jit``/``vmap``/``grad``
    -able, float32/float64, CasADi ``q`` as for chains. Immutable, picklable, a leafless pytree.
    """

    __slots__ = ("_urdf_args",)
    _urdf_args: tuple[Any, ...]
    _what = "tree"

    def __init__(
        self,
        model: UrdfModel,
        base: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> None:
        base = model.root if base is None else base
        object.__setattr__(self, "_urdf_args", (model, base, labels))
        self._init_view(Model(model, base), labels)

    @classmethod
    def from_urdf(
        cls,
        source: str | os.PathLike[str],
        base: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
        floating_base: bool = False,
    ) -> "KinematicTree":
        """The tree below ``base`` (default: the URDF root) of the URDF file or XML ``source``.

        ``labels`` maps link names to ``(frame, body)`` label names. With ``floating_base``,
        a ``floating`` joint named ``"root_joint"`` (pinocchio's name for its free-flyer)
        moves ``base`` w.r.t. a new base link ``"world"``: ``q`` starts with the base's
        ``x, y, z, qw, qx, qy, qz``. Malformed URDF, refused joints and bad arguments raise
        ``ValueError`` naming them.
        """
        model = parse_urdf(source)
        if floating_base is not True and floating_base is not False:
            raise TypeError(f"floating_base must be True or False, got {floating_base!r}")
        if floating_base:
            model = with_floating_base(model, model.root if base is None else base)
            base = FLOATING_BASE_LINK
        return cls(model, base, labels)

    @classmethod
    def from_mjcf(
        cls,
        source: Any,
        base: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> "KinematicTree":
        """The tree below ``base`` (default: ``"world"``) of an MJCF model compiled by MuJoCo.

        ``source``: an MJCF path, an XML string or a ``mujoco.MjModel`` (needs the optional
        ``mujoco`` package, ``pip install 'geosem_jax[mujoco]'``). Bodies and sites are links
        (sites by their names), joints MuJoCo's, ``q`` is ``qpos`` (see ``_mjcf`` and
        ``docs/mjcf.md``). What MuJoCo refuses is a ``ValueError`` with its message; tendons,
        equality constraints and other features that are no joints are ignored with a
        ``gs.MjcfWarning`` naming them.
        """
        return cls(parse_mjcf(source), base, labels)

    def __reduce__(self) -> tuple[Any, ...]:
        return (KinematicTree, self._urdf_args)

    def __repr__(self) -> str:
        return (
            f"KinematicTree({self.name!r}, base={self.base!r}, links={len(self.links)}, "
            f"dof={self.dof})"
        )

    def parent_link(self, link: str) -> str | None:
        """The parent link of ``link`` (``None`` for the base)."""
        return self._model.parent_link(self._link(link))

    def pose_semantics(self, link: str) -> PoseCoordinatesSemantics:
        """The semantics of [`pose`][] for ``link`` (without ``base_pose``)."""
        return self._pose_semantics[self._link(link)]

    def twist_semantics(self, link: str) -> TwistCoordinatesSemantics:
        """The semantics of [`jacobian`][] (and its twists) for ``link``."""
        return self._twist_semantics[self._link(link)]

    # -- kinematics ---------------------------------------------------------------------------
    def forward_kinematics(
        self, q: JointValues, base_pose: Pose | None = None, chunk_size: int | None = None
    ) -> LinkPoses:
        """The pose of every link: a [`LinkPoses`][geosem_jax.LinkPoses] (``Mapping[str, Pose]``
        in `links` order) over one ``SE3`` batched ``(*batch, L)``, in one kernel.

        ``chunk_size``: compute a large batch ``chunk_size`` configurations at a time
        (``lax.map``), so memory is bounded by the chunk; the values equal the unchunked ones.
        """
        return self._link_poses(q, base_pose, chunk_size)

    def pose(
        self,
        q: JointValues,
        link: str,
        base_pose: Pose | None = None,
        chunk_size: int | None = None,
    ) -> Pose:
        """The pose of ``link`` w.r.t. the base (or ``base_pose``'s reference), computing
        only the joints on its path."""
        return self._pose(q, self._link(link), base_pose, chunk_size)

    def jacobian(
        self, q: JointValues, link: str, representation: str = "local_world_aligned"
    ) -> JointJacobian:
        """The geometric Jacobian of ``link`` w.r.t. the base, ``(*batch, 6, dof)``.

        Columns in `joint_names` order, zero for joints off the link's path; a mimic
        joint's column, times its multiplier, is added into its master's. Rows ``(v, ω)``.
        ``representation`` (pinocchio's names): ``"local_world_aligned"`` (default) the
        velocity of the link frame's origin and the link's angular velocity, in the base
        frame, ``Twist(link|link,base,[base])``; ``"local"`` the same in the link frame,
        ``Twist(link|link,base,[link])``; ``"world"`` the velocity of the link's point at the
        base origin, in the base frame, ``Twist(base|link,base,[base])``. Each is the default
        one moved by ``change_point`` / ``change_coordinate_frame`` (the Twist rules).
        """
        return self._pose_and_jacobian(q, self._link(link), representation)[1]

    def pose_and_jacobian(
        self, q: JointValues, link: str, representation: str = "local_world_aligned"
    ) -> tuple[Pose, JointJacobian]:
        """[`pose`][] and [`jacobian`][] of ``link`` from one pass."""
        return self._pose_and_jacobian(q, self._link(link), representation)

    def casadi_function(self, link: str) -> Any:
        """``casadi.Function("fk", [q], [T])``: ``q`` is ``dof x 1``, ``T = T_base_link``, 4x4."""
        return self._casadi_function(self._link(link))

    def chain(self, tip: str, base: str | None = None) -> KinematicChain:
        """The serial chain from ``base`` (default: the tree's base) to ``tip``.

        It shares the tree's parsed model and labels; its ``q`` holds only the joints of the
        path (see [`KinematicChain`][]), ``tree_q[..., [tree.joint_names.index(j) for j in
        chain.joint_names]]``.
        """
        base = self.base if base is None else base
        self._link(base)
        self._link(tip)
        model = self._urdf_args[0]
        _, _, joints = chain_joints(model, base, tip)
        labels = {link: self._labels[link] for link in (base, *(j.child for j in joints))}
        return KinematicChain(model, base, tip, labels)


jax.tree_util.register_pytree_node(
    KinematicTree,
    lambda tree: ((), tree),
    lambda tree, _: tree,
)
