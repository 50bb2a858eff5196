"""``JointJacobian``: a geometric Jacobian with the semantics of the twists it produces."""

from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike
from jaxtyping import Array, Float

from geosem_jax import _rules
from geosem_jax._backend import backend_for, is_casadi
from geosem_jax._errors import report
from geosem_jax._quaternion import quat_rotate
from geosem_jax._relations import Orientation, Position, SpatialAcceleration, Twist, Wrench
from geosem_jax._semantics import TwistCoordinatesSemantics
from geosem_jax._so3 import SO3
from geosem_jax._validation import real_array
from geosem_jax._vector import cross

__all__ = ["JointJacobian", "JointValues"]

JointValues = Float[ArrayLike, "*batch dof"] | Any  # noqa: F722
"""Joint positions or velocities ``(*batch, dof)``, or a CasADi ``dof x 1`` vector."""


class JointJacobian:
    """A geometric Jacobian with the semantics of the twists it produces.

    ``matrix`` has shape ``(*batch, 6, dof)`` (rows ``(v, ω)``, columns the joints of
    ``joint_names``); ``semantics`` is ``TwistCoordinatesSemantics(link, link, base, base)``:
    the twist of the link w.r.t. the base, at the link frame's origin, in the base frame.
    ``twist(qdot) == Twist(semantics, matrix @ qdot)``. A pytree: ``matrix`` is its child.

    Other representations (``tree.jacobian(q, link, representation=...)``) carry other twist
    semantics; [`change_point`][] and [`change_coordinate_frame`][] reach any point fixed
    to the link and any frame, with exactly the rules of a [`Twist`][geosem_jax.Twist] (each
    column transforms as a twist). [`joint_torques`][] maps a wrench on the link to the
    joint torques ``Jᵀ w``.

    With ``rate=True`` it is the time derivative ``J̇`` of such a Jacobian
    (``tree.jacobian_time_derivative``): ``J̇ @ qdot`` is then the bias
    [`SpatialAcceleration`][] ``J̇ q̇`` (of the same labels) where the twist's
    coordinate frame has its origin at the twist's point (``"local"``, ``"world"``); in
    ``"local_world_aligned"`` ``J̇ q̇ + J q̈`` is the derivative of the twist's coordinates,
    ``(classical acceleration of the point, α)``, which is not a spatial acceleration: there
    ``J̇ @ qdot`` refuses (take ``J̇.matrix``).
    """

    __slots__ = ("_semantics", "_matrix", "_joint_names", "_rate")
    _semantics: TwistCoordinatesSemantics
    _matrix: Any
    _joint_names: tuple[str, ...]
    _rate: bool

    def __init__(
        self,
        semantics: TwistCoordinatesSemantics,
        matrix: Float[Array, "*batch 6 dof"],  # noqa: F722
        joint_names: tuple[str, ...],
        rate: bool = False,
    ) -> None:
        object.__setattr__(self, "_semantics", semantics)
        object.__setattr__(self, "_matrix", matrix)
        object.__setattr__(self, "_joint_names", tuple(joint_names))
        object.__setattr__(self, "_rate", bool(rate))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("JointJacobian is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        # Pickle and copy through the constructor (the default sets attributes, refused here).
        return (JointJacobian, (self._semantics, self._matrix, self._joint_names, self._rate))

    @property
    def semantics(self) -> TwistCoordinatesSemantics:
        """The semantics of ``J @ qdot``."""
        return self._semantics

    @property
    def matrix(self) -> Float[Array, "*batch 6 dof"]:  # noqa: F722
        """The ``(*batch, 6, dof)`` matrix, rows ``(v, ω)``."""
        return self._matrix

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints of the columns."""
        return self._joint_names

    @property
    def rate(self) -> bool:
        """Whether this is the time derivative ``J̇`` of a Jacobian."""
        return self._rate

    def twist(self, qdot: JointValues) -> Any:
        """The twist ``J @ qdot`` with this Jacobian's semantics (for ``J̇``: the bias
        acceleration, see the class)."""
        dof = len(self._joint_names)
        if self._rate:
            s = self._semantics
            if s.point != s.coordinate_frame:
                raise TypeError(
                    f"J̇ @ qdot of the Jacobian of {s} is not a spatial acceleration: its "
                    f"coordinate frame [{s.coordinate_frame}] does not have its origin at the "
                    f"point {s.point} (local_world_aligned), so J̇ q̇ + J q̈ is the derivative of "
                    f"the twist's coordinates, (classical acceleration of the point, α); use "
                    f"tree.acceleration / tree.classical_acceleration, the 'local' or 'world' "
                    f"representation, or the numbers J̇.matrix @ qdot"
                )
            relation: Any = SpatialAcceleration
            semantics: Any = SpatialAcceleration.semantics_class._new(s.labels)
        else:
            relation, semantics = Twist, self._semantics
        if is_casadi(self._matrix) or is_casadi(qdot):
            import casadi

            return relation._make(semantics, casadi.mtimes(self._matrix, cast(Any, qdot)))
        qdot = real_array("qdot", qdot)  # complex/half refused, integers exact (issue 28.8)
        if qdot.ndim < 1 or qdot.shape[-1] != dof:
            raise ValueError(f"qdot must have shape (*batch, {dof}), got shape {qdot.shape}")
        return relation._make(semantics, jnp.einsum("...ij,...j->...i", self._matrix, qdot))

    # -- representations ----------------------------------------------------------------------
    def _refuse_rate(self, operation: str) -> None:
        if self._rate:
            raise TypeError(
                f"{operation} of a Jacobian time derivative J̇ is not defined: the derivative "
                f"of a Jacobian in another representation has extra terms (ask "
                f"tree.jacobian_time_derivative for that representation)"
            )

    def _rows(self) -> tuple[Any, tuple[Any, ...]]:
        ops = backend_for(self._matrix)
        m = self._matrix
        if ops.is_jax:
            return ops, tuple(m[..., i, :] for i in range(6))
        return ops, tuple(m[i, :] for i in range(6))

    def _from_rows(self, ops: Any, semantics: Any, rows: tuple[Any, ...]) -> "JointJacobian":
        if ops.is_jax:
            matrix = jnp.stack(jnp.broadcast_arrays(*rows), axis=-2)
        else:
            import casadi

            matrix = casadi.vertcat(*rows)
        return JointJacobian(semantics, matrix, self._joint_names)

    def change_point(self, position: Position) -> "JointJacobian":
        """The Jacobian of the twists at another point: ``position`` is the Position of the
        new point w.r.t. the Jacobian's point, both fixed to the link, in the Jacobian's
        coordinate frame (the rule of ``Twist.change_point``); each column's linear part
        gains ``ω × p``."""
        self._refuse_rate("change_point")
        if not isinstance(position, Position):
            raise TypeError(f"change_point needs a gs.Position, got {type(position).__name__}")
        semantics = _rules.change_point_semantics(self._semantics, position.semantics)
        ops, rows = self._rows()
        p = ops.unstack(position.coordinates, 3)
        if ops.is_jax:
            p = tuple(jnp.asarray(c)[..., None] for c in p)
        wp = cross(rows[3:], p)
        moved = (rows[0] + wp[0], rows[1] + wp[1], rows[2] + wp[2]) + rows[3:]
        return self._from_rows(ops, semantics, moved)

    def change_coordinate_frame(self, orientation: Orientation) -> "JointJacobian":
        """The Jacobian of the same twists expressed in another frame: ``orientation`` is the
        Orientation of the current coordinate frame w.r.t. the new one (the rule of
        ``Twist.change_coordinate_frame``); each column is rotated, blockwise."""
        self._refuse_rate("change_coordinate_frame")
        if not isinstance(orientation, Orientation):
            raise TypeError(
                f"change_coordinate_frame needs a gs.Orientation, got {type(orientation).__name__}"
            )
        semantics = _rules.change_coordinate_frame_semantics(self._semantics, orientation.semantics)
        rotation = orientation.coordinates
        if not isinstance(rotation, SO3):
            raise TypeError("change_coordinate_frame of a JointJacobian needs SO3 coordinates")
        ops, rows = self._rows()
        quat: tuple[Any, ...] = rotation.wxyz_components
        if ops.is_jax:
            quat = tuple(jnp.asarray(c)[..., None] for c in quat)
        rotated = quat_rotate(quat, rows[:3]) + quat_rotate(quat, rows[3:])
        return self._from_rows(ops, semantics, rotated)

    def joint_torques(self, wrench: Wrench) -> Any:
        """``Jᵀ w``, ``(*batch, dof)``: the joint torques whose power on any joint velocity
        equals the wrench's power on the twist ``J q̇`` (a CasADi ``dof x 1`` vector for
        CasADi inputs).

        The wrench must be power-compatible with this Jacobian's twists, as ``gs.power``
        requires: the same point, the same body and the same coordinate frame; otherwise
        [`SemanticError`][geosem_jax.SemanticError], with a hint naming the ``change_point`` /
        ``change_coordinate_frame`` that brings the wrench (or the Jacobian) to the other.
        """
        self._refuse_rate("joint_torques")
        if not isinstance(wrench, Wrench):
            raise TypeError(
                f"joint_torques needs a gs.Wrench on the link, got {type(wrench).__name__}"
            )
        _joint_torques_rule(wrench.semantics, self._semantics)
        w = wrench.coordinates
        if is_casadi(self._matrix) or is_casadi(w):
            import casadi

            return casadi.mtimes(cast(Any, self._matrix).T, w)
        return jnp.einsum("...ij,...i->...j", self._matrix, w)

    # -- the matrix as an array: J @ qdot is the twist, np.asarray(J) / J[...] the numbers --
    @property
    def shape(self) -> tuple[int, ...]:
        """``(*batch, 6, dof)``."""
        return tuple(np.shape(self._matrix))

    @property
    def dtype(self) -> Any:
        """The dtype of the matrix (float32 or float64)."""
        return self._matrix.dtype

    @property
    def ndim(self) -> int:
        """``len(shape)``: the batch axes plus two."""
        return len(self.shape)

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return np.asarray(self._matrix, dtype=dtype)

    def __getitem__(self, index: Any) -> Any:
        """Entries of the matrix (an array, without semantics)."""
        return self._matrix[index]

    def __matmul__(self, qdot: JointValues) -> Twist:
        """``J @ qdot`` is [`twist`][]: the Twist with this Jacobian's semantics."""
        return self.twist(qdot)

    def __repr__(self) -> str:
        name = "JointJacobian (time derivative)" if self._rate else "JointJacobian"
        return f"{name}({self._semantics}, shape={self.shape})"


def _joint_torques_rule(wrench: Any, twist: Any) -> None:
    """The power rule between a wrench and a Jacobian's twists, with a hint naming the
    operation that makes them compatible."""
    free_w, free_t = wrench.semantics, twist.semantics
    reasons = []
    if free_w.point != free_t.point:
        reasons.append(f"The point of {free_w} and {free_t} have to be equal.")
    if free_w.body != free_t.body:
        reasons.append(f"The body of {free_w} and {free_t} have to be equal.")
    if wrench.coordinate_frame != twist.coordinate_frame:
        reasons.append(f"Coordinate frame of {wrench} != coordinate frame of {twist}")
    hints = []
    if free_w.point != free_t.point and free_w.body == free_t.body:
        body, frame = free_w.body, wrench.coordinate_frame
        hints.append(
            f"wrench.change_point(Position({free_t.point}|{body},{free_w.point}|{body},"
            f"[{frame}])) brings the wrench to the Jacobian's point (or J.change_point("
            f"Position({free_w.point}|{body},{free_t.point}|{body},[{twist.coordinate_frame}])) "
            f"the Jacobian to the wrench's)"
        )
    if wrench.coordinate_frame != twist.coordinate_frame:
        hints.append(
            f"wrench.change_coordinate_frame(Orientation([{wrench.coordinate_frame}]|...,"
            f"[{twist.coordinate_frame}]|...,[{twist.coordinate_frame}])) expresses the wrench "
            f"in the Jacobian's frame (or J.change_coordinate_frame the Jacobian in the "
            f"wrench's)"
        )
    if free_w.body != free_t.body:
        hints.append(
            f"a wrench on {free_w.body} does no work through the joints moving {free_t.body}: "
            f"take the Jacobian of the link the wrench acts on"
        )
    report(
        lambda: f"Joint torques of {wrench} through the Jacobian of {twist}",
        reasons,
        "Semantic" if any(not r.startswith("Coordinate") for r in reasons) else "CoordSemantic",
        "; ".join(hints) if hints else None,
    )


jax.tree_util.register_pytree_node(
    JointJacobian,
    lambda j: ((j._matrix,), (j._semantics, j._joint_names, j._rate)),
    lambda aux, children: JointJacobian(aux[0], children[0], aux[1], aux[2]),
)
