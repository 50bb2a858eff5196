"""Forward kinematics of large trees, vectorised over the joints (JAX only).

The unrolled kernel of ``_model`` emits a few materialised kernels per joint: fastest for
robots, but XLA compiles each of them, so its compile time grows with the number of joints.
Here the joints are arrays instead:

1. the local transform of every moving joint, ``T_anchor_child``, at once: rotation
   ``a cos(v/2) + b sin(v/2)``, translation ``t0 + v d`` (the folded constants of the joint-type
   table stacked as ``(joints, 1)`` arrays; a prismatic joint has ``b = 0``, ``cos = 1``, an
   angular one ``d = 0``);
2. their composition down the tree by *pointer jumping*: ``T[k] <- T[p[k]] @ T[k]``,
   ``p[k] <- p[p[k]]``, with the anchors ``p`` known statically; after ``ceil(log2(depth))``
   rounds every ``T[k]`` is ``T_root_k``;
3. the fixed-joint links as one composition with their constant offsets.

The compiled program thus has a number of operations that grows with ``log(depth)``, not with
the number of joints.
"""

from typing import Any

import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import computed_once
from geosem_jax._se3 import se3_compose as _compose
from geosem_jax.kinematics._joints import Components
from geosem_jax.kinematics._kernels import cos_sin

__all__ = ["VectorizedTree"]


class VectorizedTree:
    """The stacked constants and static index arrays of a model's steps."""

    def __init__(self, steps: tuple[Any, ...]) -> None:
        moving = [i for i, step in enumerate(steps) if step.kind.moves]
        fixed = [i for i, step in enumerate(steps) if not step.kind.moves]
        row = {step_index: k for k, step_index in enumerate(moving)}
        self.moving = moving
        self.fixed = fixed
        self.row = row
        m = len(moving)

        def stack(field: str, indices: list[int]) -> np.ndarray:
            return np.array([getattr(steps[i].folded, field) for i in indices], np.float64)

        self.a, self.b = stack("a", moving), stack("b", moving)
        self.t0, self.d = stack("t0", moving), stack("d", moving)
        self.angular = np.array([steps[i].kind.angular for i in moving], bool)
        self.column = np.array([steps[i].column for i in moving], np.int32)
        self.multiplier = np.array([steps[i].multiplier for i in moving], np.float64)
        self.offset = np.array([steps[i].offset for i in moving], np.float64)
        # anchor rows (m = the root) and the pointer-jumping rounds
        parent = np.array([row.get(steps[i].anchor, m) for i in moving], np.int64)
        rounds = []
        pointer = parent.copy()
        while np.any(pointer < m):
            rounds.append(pointer.copy())
            extended = np.append(pointer, m)
            pointer = extended[pointer]
        self.rounds = rounds
        self.fixed_anchor = np.array([row.get(steps[i].anchor, m) for i in fixed], np.int64)
        self.fixed_a = stack("a", fixed)
        self.fixed_t0 = stack("t0", fixed)

    def frames(self, q: tuple[Any, ...], root: Components) -> dict[int, Components]:
        """``{step: T_root_child}`` for every step (components of shape ``batch``)."""
        batch_ndim = np.ndim(q[0]) if q else 0
        dtype = q[0].dtype if q else jnp.float32
        m = len(self.moving)

        def const(values: np.ndarray) -> Any:
            return jnp.asarray(values.reshape(values.shape + (1,) * batch_ndim), dtype)

        poses: dict[int, Components] = {}
        identity = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        rows: Components = ()
        if m:
            stacked_q = jnp.stack(q)  # (dof, *batch)
            v = const(self.multiplier) * stacked_q[self.column] + const(self.offset)
            cos, sin = cos_sin(0.5 * v)
            cos = jnp.where(const(self.angular.astype(np.float64)) > 0.5, cos, 1.0)
            rotation = tuple(
                const(self.a[:, k]) * cos + const(self.b[:, k]) * sin for k in range(4)
            )
            translation = tuple(const(self.t0[:, k]) + v * const(self.d[:, k]) for k in range(3))
            rows = tuple(computed_once(c) for c in rotation + translation)
            for pointer in self.rounds:
                extended = tuple(
                    jnp.concatenate([c, jnp.full((1, *c.shape[1:]), e, c.dtype)])
                    for c, e in zip(rows, identity, strict=True)
                )
                gathered = tuple(c[pointer] for c in extended)
                rows = tuple(computed_once(c) for c in _compose(gathered, rows))
            if not _is_identity(root):
                rows = _compose(root, rows)
            for k, step in enumerate(self.moving):
                poses[step] = tuple(c[k] for c in rows)
        if self.fixed:
            if m:
                extended = tuple(
                    jnp.concatenate(
                        [c, jnp.broadcast_to(jnp.asarray(e, c.dtype), (1, *c.shape[1:]))]
                    )
                    for c, e in zip(rows, root, strict=True)
                )
                anchors = tuple(c[self.fixed_anchor] for c in extended)
            else:
                anchors = tuple(_leading_one(e) for e in root)
            offsets = tuple(const(self.fixed_a[:, k]) for k in range(4)) + tuple(
                const(self.fixed_t0[:, k]) for k in range(3)
            )
            fixed_rows = _compose(anchors, offsets)
            for k, step in enumerate(self.fixed):
                poses[step] = tuple(
                    c[k] if np.ndim(c) else c for c in jnp.broadcast_arrays(*fixed_rows)
                )
        return poses


def _leading_one(component: Any) -> Any:
    """A constant as is, an array with a leading axis of one (to broadcast over joints)."""
    return component if isinstance(component, float) else jnp.asarray(component)[None]


def _is_identity(components: Components) -> bool:
    return all(isinstance(c, float) for c in components) and tuple(components) == (
        1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    )
