"""``KinematicChain``: the serial view of a URDF tree, from a base link down to a tip link."""

import os
from collections.abc import Mapping
from typing import Any

import jax

from geosem_jax._relations import Pose
from geosem_jax._semantics import PoseCoordinatesSemantics, TwistCoordinatesSemantics
from geosem_jax.kinematics._jacobian import JointJacobian, JointValues
from geosem_jax.kinematics._link_relations import LinkPoses
from geosem_jax.kinematics._model import Model
from geosem_jax.kinematics._urdf import UrdfModel, chain_joints, parse_urdf
from geosem_jax.kinematics._view import ModelView

__all__ = ["KinematicChain"]


class KinematicChain(ModelView):
    """A serial chain of a URDF robot, from ``base`` to ``tip``, with semantic kinematics.

    Each link of the chain has a frame label and a body label (default: both are the link
    name; ``labels={"base_link": ("b", "B")}`` renames them so the chain speaks a scene's
    names). The pose of a link is ``Pose((f,[f])|F,(b,[b])|B,[b])`` for the link's frame ``f``
    and body ``F`` and the base's ``b``, ``B``: coordinates ``T_base_link`` with
    ``p_base = T @ p_link``.

    Only the joints on the path from ``base`` to ``tip`` are used; the rest of the robot may
    be anything the loader accepts. The degrees of freedom (`joint_names`, the columns
    of ``q``) are the independent moving joints of the path, base to tip, then the masters of
    the path's mimic joints whose master is not on the path (e.g. the driven finger joint of a
    gripper for a chain through the other finger), in the order of their first mimic joint.

    ``q`` has shape ``(*batch, dof)``; results are batched over its leading axes, have its
    float dtype, and are ``jit``/``vmap``/``grad``-able. ``q`` may also be a CasADi
    ``SX``/``MX`` ``dof x 1`` vector: the poses then hold CasADi expressions. The chain is
    immutable, picklable, and a pytree without leaves, so it can be passed through
    ``jax.jit`` as an argument.
    """

    __slots__ = ("_tip", "_urdf_args")
    _tip: str
    _urdf_args: tuple[Any, ...]
    _what = "chain"

    def __init__(
        self,
        model: UrdfModel,
        base: str | None = None,
        tip: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> None:
        base, tip, joints = chain_joints(model, base, tip)
        object.__setattr__(self, "_tip", tip)
        object.__setattr__(self, "_urdf_args", (model, base, tip, labels))
        path = (base, *(joint.child for joint in joints))
        self._init_view(Model(model, base, path), labels)

    @classmethod
    def from_urdf(
        cls,
        source: str | os.PathLike[str],
        base: str | None = None,
        tip: str | None = None,
        labels: Mapping[str, tuple[str, str]] | None = None,
    ) -> "KinematicChain":
        """The chain from ``base`` (default: the root) to ``tip`` (default: the only leaf).

        ``source`` is a path or the XML text. ``labels`` maps link names to ``(frame, body)``
        label names, e.g. ``{"base_link": ("b", "B"), "ee_link": ("e", "E")}``; they must be
        valid labels, name links of the chain, and give every link its own frame label.
        Malformed URDF or bad arguments raise ``ValueError``.
        """
        return cls(parse_urdf(source), base, tip, labels)

    def __reduce__(self) -> tuple[Any, ...]:
        # Pickle and copy by rebuilding from the parsed URDF (attributes are immutable).
        return (KinematicChain, self._urdf_args)

    @property
    def tip(self) -> str:
        """The tip link name."""
        return self._tip

    @property
    def links(self) -> tuple[str, ...]:
        """The link names from base to tip, fixed-joint links included."""
        return self._model.links

    def pose_semantics(self, link: str | None = None) -> PoseCoordinatesSemantics:
        """The semantics of [`pose`][] for ``link`` (default: the tip)."""
        return self._pose_semantics[self._link_or_tip(link)]

    def twist_semantics(self, link: str | None = None) -> TwistCoordinatesSemantics:
        """The semantics of [`jacobian`][] (and its twists) for ``link`` (default: the tip)."""
        return self._twist_semantics[self._link_or_tip(link)]

    def __repr__(self) -> str:
        return (
            f"KinematicChain({self.name!r}, base={self.base!r}, tip={self._tip!r}, "
            f"dof={self.dof}, joints={list(self.joint_names)})"
        )

    # -- kinematics ---------------------------------------------------------------------------
    def forward_kinematics(self, q: JointValues, chunk_size: int | None = None) -> LinkPoses:
        """The pose of every link of the chain w.r.t. the base: a
        [`LinkPoses`][geosem_jax.LinkPoses] (``Mapping[str, Pose]`` over one ``SE3`` batched
        ``(*batch, L)``, links base to tip).

        ``Pose((link,[link])|link,(base,[base])|base,[base])`` with the default labels.
        ``chunk_size``: compute a large batch ``chunk_size`` configurations at a time
        (``lax.map``), so memory is bounded by the chunk; the values equal the unchunked ones.
        """
        return self._link_poses(q, None, chunk_size)

    def pose(self, q: JointValues, link: str | None = None, chunk_size: int | None = None) -> Pose:
        """The pose of ``link`` (default: the tip) w.r.t. the base, computing only what it needs.

        ``Pose((link,[link])|link,(base,[base])|base,[base])``; coordinates ``T_base_link``.
        """
        return self._pose(q, self._link_or_tip(link), None, chunk_size)

    def jacobian(
        self,
        q: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> JointJacobian:
        """The geometric Jacobian of ``link`` (default: the tip) w.r.t. the base.

        By default ``J @ qdot`` is the twist ``Twist(link|link,base,[base])``: the velocity of
        the *origin of the link frame* and the angular velocity of the link, both relative to
        the base and expressed in the *base frame* (pinocchio's ``LOCAL_WORLD_ALIGNED``; rows
        ``(v, ω)``). Its ``v`` rows are therefore exactly ``d p_link / d q``.
        ``representation="local"``: in the link frame, ``Twist(link|link,base,[link])``;
        ``"world"``: at the base origin, ``Twist(base|link,base,[base])``. Columns of joints
        after ``link`` are zero; a mimic joint's column, times its multiplier, is in its
        master's. Shape ``(*batch, 6, dof)``.
        """
        return self.pose_and_jacobian(q, link, representation)[1]

    def pose_and_jacobian(
        self,
        q: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> tuple[Pose, JointJacobian]:
        """[`pose`][] and [`jacobian`][] of ``link`` from one pass over the chain."""
        return self._pose_and_jacobian(q, self._link_or_tip(link), representation)

    def casadi_function(self, link: str | None = None) -> Any:
        """``casadi.Function("fk", [q], [T])``: ``q`` is ``dof x 1``, ``T`` = ``T_base_link``, 4x4.

        Built from [`pose`][] on a CasADi ``SX`` symbol, so the semantics are those of
        [`pose_semantics`][]; inputs and outputs are named ``"q"`` and ``"T"``.
        """
        return self._casadi_function(self._link_or_tip(link))

    def _link_or_tip(self, link: str | None) -> str:
        return self._tip if link is None else self._link(link)

    def _resolve_link(self, link: str | None) -> str:
        return self._link_or_tip(link)

    def _describe(self) -> str:
        return f"{self.base!r} -> {self._tip!r}"


jax.tree_util.register_pytree_node(
    KinematicChain,
    lambda chain: ((), chain),
    lambda chain, _: chain,
)
