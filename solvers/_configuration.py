"""The solvers on configuration spaces that are not Rⁿ: where each joint sits in ``q`` and ``v``.

A tree with ``spherical``, ``floating`` or ``planar`` joints has configurations ``q`` of
``nq`` numbers (a unit quaternion ``qw, qx, qy, qz``; a floating joint's ``x, y, z`` and
quaternion; a planar joint's ``x, y, θ``) and velocities ``v`` of ``nv`` (the Jacobians'
columns). The solvers take it on that manifold (DESIGN §16):

- ``solve_ik``'s LM systems are in the tangent space: their unknowns are Jacobian columns
  (indices into ``v``) and a step moves ``q`` by ``tree.integrate(q, -dq)`` (`TangentSteps`,
  the hook `solvers._lm.levenberg_marquardt` takes), then projects it (the box limits on the
  numbers that have them, quaternions scaled to unit norm: `solvers._problem.JointLimits`);
- random starts draw quaternions uniformly on the unit sphere (Haar-uniform rotations) and take
  a floating joint's position from the start ``q0`` (it has no limits to draw from); the
  restart passes keep a floating joint at its best placement so far (it moves every target:
  redrawing it whenever one target misses would throw away the placement the other targets
  agree on) and redraw the joints of the targets still missed;
- ``solve_ik_casadi`` optimises over the ``nq`` numbers with one equality constraint
  ``|quaternion|² = 1`` per quaternion.

On an all-Rⁿ model (every joint revolute, continuous or prismatic) ``q`` and ``v`` coincide and
none of this is traced: the solvers compile the code they always did.

Internal API: `space_of` ``(model) -> Space`` (cached per model); `TangentSteps`;
`check_vector_space` ``(model, what)``, the named refusal of what still needs Rⁿ (collision-aware
IK).
"""

import dataclasses
import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

__all__ = ["Space", "TangentSteps", "check_vector_space", "space_of"]

NOT_RN = ("spherical", "floating", "planar")

SIZES = {"spherical": (4, 3), "floating": (7, 6), "planar": (3, 3)}
"""``(nq, nv)`` of the joint types that are not one number (every other joint: ``(1, 1)``)."""


@dataclasses.dataclass(frozen=True, eq=False)
class Space:
    """Where each joint of a model sits in ``q`` (``nq``) and ``v`` (``nv``)."""

    nq: int
    nv: int
    q_slices: tuple[tuple[int, int], ...]
    """Per joint (``model.joint_names`` order): its ``[start, stop)`` in ``q``."""
    v_slices: tuple[tuple[int, int], ...]
    """Per joint: its ``[start, stop)`` in ``v``."""
    scalar: tuple[bool, ...]
    """Per joint: one number (revolute, continuous, prismatic)."""
    quaternions: tuple[int, ...]
    """The index in ``q`` of each quaternion's ``qw``."""
    free_positions: np.ndarray
    """bool ``(nq,)``: a floating joint's ``x, y, z`` (no limits; random starts keep ``q0``'s)."""
    floating: np.ndarray
    """bool ``(nq,)``: the 7 numbers of each floating joint (restarts keep their best values)."""
    neutral: np.ndarray
    """float64 ``(nq,)``: zero numbers, identity quaternions (the model's ``neutral()`` when
    it has one)."""

    @property
    def vector(self) -> bool:
        """Whether ``q`` and ``v`` are the same numbers (every joint one number)."""
        return all(self.scalar)

    def q_mask(self, per_joint: Any) -> np.ndarray:
        """bool ``(nq,)``: the numbers of ``q`` of the joints marked in ``per_joint``."""
        return _expand(self.q_slices, self.nq, per_joint)

    def v_mask(self, per_joint: Any) -> np.ndarray:
        """bool ``(nv,)``: the velocities of the joints marked in ``per_joint``."""
        return _expand(self.v_slices, self.nv, per_joint)

    def joints_of_q(self, mask: Any) -> np.ndarray:
        """bool per joint: every number of the joint is marked in ``mask`` ``(nq,)``."""
        mask = np.asarray(mask, bool)
        return np.array([bool(mask[a:b].all()) for a, b in self.q_slices], bool)

    def scalar_q_of_v(self) -> np.ndarray:
        """int ``(nv,)``: for the velocity of a 1-number joint, that number's index in ``q``;
        ``-1`` for the velocities of the other joints."""
        out = np.full(self.nv, -1, np.int64)
        for (qa, _), (va, _), scalar in zip(self.q_slices, self.v_slices, self.scalar, strict=True):
            if scalar:
                out[va] = qa
        return out

    def normalized(self, q: np.ndarray) -> np.ndarray:
        """``q`` (NumPy, ``(..., nq)``) with each quaternion scaled to unit norm."""
        q = np.array(q, dtype=np.float64)
        for start in self.quaternions:
            part = q[..., start : start + 4]
            q[..., start : start + 4] = part / np.linalg.norm(part, axis=-1, keepdims=True)
        return q


def _expand(slices: tuple[tuple[int, int], ...], size: int, per_joint: Any) -> np.ndarray:
    out = np.zeros(size, bool)
    for (a, b), marked in zip(slices, np.asarray(per_joint, bool), strict=True):
        out[a:b] = marked
    return out


def space_of(model: Any) -> Space:
    """The `Space` of ``model`` (from its public ``joint_names``/``joint_types``)."""
    return _space(model)


@functools.lru_cache(maxsize=64)
def _space(model: Any) -> Space:
    names = tuple(model.joint_names)
    types = tuple(getattr(model, "joint_types", ("revolute",) * len(names)))
    q_slices, v_slices, scalar, quaternions = [], [], [], []
    free: list[int] = []
    qo = vo = 0
    for kind in types:
        nq, nv = SIZES.get(kind, (1, 1))
        q_slices.append((qo, qo + nq))
        v_slices.append((vo, vo + nv))
        scalar.append(kind not in SIZES)
        if kind == "spherical":
            quaternions.append(qo)
        elif kind == "floating":
            quaternions.append(qo + 3)
            free.extend(range(qo, qo + 3))
        qo, vo = qo + nq, vo + nv
    expected = (getattr(model, "nq", qo), getattr(model, "nv", vo))
    if (qo, vo) != expected:  # a model whose q is not laid out joint by joint
        raise ValueError(
            f"the solvers expect q laid out joint by joint in joint_names order; the model's "
            f"(nq, nv) = {expected}, its joint types give {(qo, vo)}"
        )
    free_positions = np.zeros(qo, bool)
    free_positions[free] = True
    free_positions.setflags(write=False)
    floating = np.zeros(qo, bool)
    for (a, b), kind in zip(q_slices, types, strict=True):
        floating[a:b] = kind == "floating"
    floating.setflags(write=False)
    if hasattr(model, "neutral"):
        neutral = np.asarray(model.neutral(), np.float64)
    else:
        neutral = np.zeros(qo)
        for start in quaternions:
            neutral[start] = 1.0
    neutral.setflags(write=False)
    return Space(
        qo, vo, tuple(q_slices), tuple(v_slices), tuple(scalar), tuple(quaternions),
        free_positions, floating, neutral,
    )  # fmt: skip


def check_vector_space(model: Any, what: str) -> None:
    """``ValueError`` naming the joints of ``model`` whose configuration is not a number, for
    ``what`` (a solver path that still steps ``q - dq`` in Rⁿ)."""
    types = getattr(model, "joint_types", ())
    names = getattr(model, "joint_names", ())
    found = [f"{n!r} ({t})" for n, t in zip(names, types, strict=False) if t in NOT_RN]
    if found:
        raise ValueError(
            f"{what} is not supported yet on joints whose configuration is not a number: "
            f"{', '.join(found)}; load the tree without those joints (e.g. without "
            "floating_base=True)"
        )


@dataclasses.dataclass(frozen=True, eq=False)
class TangentSteps:
    """The hook of `solvers._lm.levenberg_marquardt` for a model that is not Rⁿ: its LM
    unknowns are the velocities ``columns`` (indices into ``v``).

    - `variables` ``(q) -> (M, n)``: where each unknown stands against `lower`/`upper` (the
      projected step's active set) and `rest`: a 1-number joint's value; for the others
      (no limits) ``difference(rest, q)``'s component when there is a rest term, else 0;
    - `retract` ``(q, step) -> q``: ``integrate(q, -step)`` (``step`` on the ``columns``),
      projected by ``limits`` (box limits; unit quaternions).
    """

    model: Any
    columns: tuple[int, ...]
    limits: Any
    """`solvers._problem.JointLimits` of the model."""
    dtype: Any
    rest_q: Any = None
    """The rest configuration ``(nq,)`` when there is a rest term."""

    @functools.cached_property
    def _layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        index = np.asarray(self.columns, np.int64)
        q_of = space_of(self.model).scalar_q_of_v()[index]
        scalar = q_of >= 0
        return index, np.where(scalar, q_of, 0), scalar

    @property
    def lower(self) -> np.ndarray:
        index, q_of, scalar = self._layout
        return np.where(scalar, self.limits.inward(self.dtype)[0][q_of], -np.inf)

    @property
    def upper(self) -> np.ndarray:
        index, q_of, scalar = self._layout
        return np.where(scalar, self.limits.inward(self.dtype)[1][q_of], np.inf)

    @property
    def rest(self) -> Any:
        """The unknowns' rest values (a 1-number joint's rest value; 0 for the others, whose
        `variables` are already offsets from the rest)."""
        index, q_of, scalar = self._layout
        if self.rest_q is None:
            return np.zeros(len(index), self.dtype)
        return jnp.where(scalar, jnp.asarray(self.rest_q)[q_of], 0.0)

    def variables(self, q: jax.Array) -> jax.Array:
        index, q_of, scalar = self._layout
        x = jnp.where(scalar, q[:, q_of], 0.0)
        if self.rest_q is not None and not scalar.all():
            rest = jnp.broadcast_to(self.rest_q, q.shape)
            offset = self.model.difference(rest, q)[:, index]
            x = jnp.where(scalar, x, offset)
        return x

    def velocity(self, q: jax.Array, step: jax.Array) -> jax.Array:
        """``step`` on the ``columns`` as a full velocity ``(M, nv)``."""
        index = self._layout[0]
        full = jnp.zeros((q.shape[0], space_of(self.model).nv), step.dtype)
        return full.at[:, index].set(step, unique_indices=True)

    def retract(self, q: jax.Array, step: jax.Array) -> jax.Array:
        return self.limits.apply(self.model.integrate(q, -self.velocity(q, step)))

    def q_tangent(self, q: jax.Array, dv: jax.Array) -> jax.Array:
        """The tangent of ``q`` ``(M, nq)`` when it moves by the velocity ``dv`` ``(M, nv)``:
        ``d/dt integrate(q, t dv)`` at ``t = 0``."""
        zero = jnp.zeros_like(dv)
        return jax.jvp(lambda v: self.model.integrate(q, v), (zero,), (dv,))[1]
