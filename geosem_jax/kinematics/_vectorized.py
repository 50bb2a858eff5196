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

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import JAX, computed_once
from geosem_jax._se3 import SE3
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
        scalar = [steps[i].kind.scalar for i in moving]
        self.angular = np.array([steps[i].kind.angular for i in moving], bool)
        # Joints that are not 1-dof (spherical, floating, planar) get the value 0 here
        # (rotation a, translation t0) and their rows replaced by their own formula.
        picked = [(steps[i], k) for i, k in zip(moving, scalar, strict=True)]
        self.column = np.array([s.column if k else 0 for s, k in picked], np.int32)
        self.multiplier = np.array([s.multiplier if k else 0.0 for s, k in picked])
        self.offset = np.array([s.offset if k else 0.0 for s, k in picked])
        self.other = [(row, s) for row, (s, k) in enumerate(picked) if not k]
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

    def frames(self, q: Any, root: Components) -> dict[int, Components]:
        """``{step: T_root_child}`` for every step (components of shape ``batch``), from the
        joint vector ``q`` of shape ``(*batch, dof)``."""
        rows, order = self.stacked(q, root)
        return {step: tuple(c[k] for c in rows) for k, step in enumerate(order)}

    def packed(self, q: Any, root: Components) -> tuple[SE3, dict[int, int]]:
        """All the steps' poses as one SE3 batched ``(steps, *batch)`` (written by one kernel)
        and each step's row in it."""
        rows, order = self.stacked(q, root)
        # Materialised once (a division, see _backend.computed_once): else XLA fuses the
        # packing into each link's slice of it, one large kernel per link to compile.
        packed = jax.tree.map(computed_once, SE3._from_components(rows))
        return packed, {step: k for k, step in enumerate(order)}

    def stacked(self, q: Any, root: Components) -> tuple[Components, list[int]]:
        """The 7 components of every step's ``T_root_child``, stacked ``(steps, *batch)``, and
        the step of each row."""
        batch_ndim = q.ndim - 1
        dtype = q.dtype
        m = len(self.moving)

        def const(values: np.ndarray) -> Any:
            return jnp.asarray(values.reshape(values.shape + (1,) * batch_ndim), dtype)

        identity = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        rows: Components = ()
        if m:
            stacked_q = jnp.moveaxis(q, -1, 0)  # (dof, *batch)
            v = const(self.multiplier) * stacked_q[self.column] + const(self.offset)
            cos, sin = cos_sin(0.5 * v)
            cos = jnp.where(const(self.angular.astype(np.float64)) > 0.5, cos, 1.0)
            rotation = tuple(
                const(self.a[:, k]) * cos + const(self.b[:, k]) * sin for k in range(4)
            )
            translation = tuple(const(self.t0[:, k]) + v * const(self.d[:, k]) for k in range(3))
            local = rotation + translation
            if self.other:
                columns = tuple(q[..., i] for i in range(q.shape[-1]))
                own = [
                    step.kind.local(step.folded, step.values(columns), JAX)
                    for _, step in self.other
                ]
                where = np.array([k for k, _ in self.other])
                local = tuple(
                    jnp.broadcast_to(c, (m, *q.shape[:-1]))
                    .at[where]
                    .set(jnp.stack(jnp.broadcast_arrays(*(o[n] for o in own))).astype(dtype))
                    for n, c in enumerate(local)
                )
            rows = _once(local)
            for pointer in self.rounds:
                # T[k] <- T[p[k]] @ T[k], the identity appended as row m (the root)
                extended = jnp.stack(
                    [
                        jnp.concatenate([c, jnp.full((1, *c.shape[1:]), e, c.dtype)])
                        for c, e in zip(rows, identity, strict=True)
                    ]
                )[:, pointer]
                rows = _once(_compose(tuple(extended), rows))
            if not _is_identity(root):
                rows = _compose(root, rows)
        if not self.fixed:
            return rows, list(self.moving)
        if m:
            with_root = tuple(
                jnp.concatenate([c, jnp.broadcast_to(jnp.asarray(e, c.dtype), (1, *c.shape[1:]))])
                for c, e in zip(rows, root, strict=True)
            )
            anchors = tuple(c[self.fixed_anchor] for c in with_root)
        else:
            anchors = tuple(_leading_one(e) for e in root)
        offsets = tuple(const(self.fixed_a[:, k]) for k in range(4)) + tuple(
            const(self.fixed_t0[:, k]) for k in range(3)
        )
        fixed_rows = _compose(anchors, offsets)
        if not m:
            shape = jnp.broadcast_shapes(*(np.shape(c) for c in fixed_rows))
            shape = (len(self.fixed), *jnp.broadcast_shapes(shape[1:], q.shape[:-1]))
            return tuple(jnp.broadcast_to(c, shape) for c in fixed_rows), list(self.fixed)
        shape = (len(self.fixed), *rows[0].shape[1:])
        both = tuple(
            jnp.concatenate([c, jnp.broadcast_to(f, shape)])
            for c, f in zip(rows, fixed_rows, strict=True)
        )
        return both, [*self.moving, *self.fixed]


def _once(components: Components) -> Components:
    """The 7 ``(joints, *batch)`` components materialised by one kernel (see _kernels)."""
    return tuple(computed_once(jnp.stack(jnp.broadcast_arrays(*components))))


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
