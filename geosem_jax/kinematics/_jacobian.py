"""``JointJacobian``: a geometric Jacobian with the semantics of the twists it produces."""

from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike
from jaxtyping import Array, Float

from geosem_jax._backend import is_casadi
from geosem_jax._relations import Twist
from geosem_jax._semantics import TwistCoordinatesSemantics

__all__ = ["JointJacobian", "JointValues"]

JointValues = Float[ArrayLike, "*batch dof"] | Any  # noqa: F722
"""Joint positions or velocities ``(*batch, dof)``, or a CasADi ``dof x 1`` vector."""


class JointJacobian:
    """A geometric Jacobian with the semantics of the twists it produces.

    ``matrix`` has shape ``(*batch, 6, dof)`` (rows ``(v, ω)``, columns the joints of
    ``joint_names``); ``semantics`` is ``TwistCoordinatesSemantics(link, link, base, base)``:
    the twist of the link w.r.t. the base, at the link frame's origin, in the base frame.
    ``twist(qdot) == Twist(semantics, matrix @ qdot)``. A pytree: ``matrix`` is its child.
    """

    __slots__ = ("_semantics", "_matrix", "_joint_names")
    _semantics: TwistCoordinatesSemantics
    _matrix: Any
    _joint_names: tuple[str, ...]

    def __init__(
        self,
        semantics: TwistCoordinatesSemantics,
        matrix: Float[Array, "*batch 6 dof"],  # noqa: F722
        joint_names: tuple[str, ...],
    ) -> None:
        object.__setattr__(self, "_semantics", semantics)
        object.__setattr__(self, "_matrix", matrix)
        object.__setattr__(self, "_joint_names", tuple(joint_names))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("JointJacobian is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        # Pickle and copy through the constructor (the default sets attributes, refused here).
        return (JointJacobian, (self._semantics, self._matrix, self._joint_names))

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

    def twist(self, qdot: JointValues) -> Twist:
        """The twist ``J @ qdot`` of the link w.r.t. the base (at the link origin, base frame)."""
        dof = len(self._joint_names)
        if is_casadi(self._matrix) or is_casadi(qdot):
            import casadi

            return Twist._make(self._semantics, casadi.mtimes(self._matrix, cast(Any, qdot)))
        qdot = jnp.asarray(qdot)
        if qdot.ndim < 1 or qdot.shape[-1] != dof:
            raise ValueError(f"qdot must have shape (*batch, {dof}), got shape {qdot.shape}")
        return Twist._make(self._semantics, jnp.einsum("...ij,...j->...i", self._matrix, qdot))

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
        return f"JointJacobian({self._semantics}, shape={self.shape})"


jax.tree_util.register_pytree_node(
    JointJacobian,
    lambda j: ((j._matrix,), (j._semantics, j._joint_names)),
    lambda aux, children: JointJacobian(aux[0], children[0], aux[1]),
)
