"""``CollisionModel``: a robot's collision geometry on its links, its pairs and distances."""

import os
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from geosem_jax._quaternion import quat_to_matrix_rows
from geosem_jax._relations import Pose
from geosem_jax._se3 import SE3
from geosem_jax._semantics import PoseCoordinatesSemantics
from geosem_jax.collision._distance import CollisionWorld, check_same_reference
from geosem_jax.collision._kernels import kernel_for, matrix_to_soa
from geosem_jax.collision._shapes import Shape, check_shape, kernel_kind, kernel_parameters
from geosem_jax.collision._urdf_geometry import read_collisions, read_disabled_pairs
from geosem_jax.kinematics import KinematicTree, LinkPoses

__all__ = ["CollisionModel"]

Pair = tuple[int, Any]


class CollisionModel:
    """The collision geometry of a [`KinematicTree`][geosem_jax.KinematicTree]: shapes on its links.

    ``geometry[i] = (link, shape, pose)``: ``pose`` is the Pose of the shape's frame w.r.t.
    the link (``Pose((g,[g])|B,(link,[link])|B,[link])`` with the link's labels, ``g`` =
    ``"<link frame>_collision<i>"``). [`pairs`][] lists the pairs checked and
    [`distances`][] their signed distances (negative: penetration depth) at joint values
    ``q``, computed from one forward-kinematics array ([`LinkPoses`][geosem_jax.LinkPoses]) and one
    vectorised kernel per pair of shape kinds (the compiled size does not grow with the
    number of pairs).

    Self pairs are every two shapes on different links except those of *adjacent* links (a
    link and its nearest ancestor that carries geometry: they meet at their joint) and those
    touching (distance <= 0) in the neutral configuration (each joint at 0, clipped into its
    limits), as an SRDF's disabled pairs. World pairs: every shape against every obstacle,
    except shapes on links fixed to the base that already touch the obstacle in the neutral
    configuration (a base standing on a table: no joint can change that distance).
    """

    __slots__ = (
        "_tree",
        "_geometry",
        "_links",
        "_transforms",
        "_self_pairs",
        "_jitted",
        "_jitted_jacobian",
        "_fixed",
        "_base_world_pairs",
        "_disabled",
    )
    _tree: KinematicTree
    _geometry: tuple[tuple[str, Shape, Pose], ...]
    _links: tuple[str, ...]
    _transforms: np.ndarray
    _self_pairs: tuple[tuple[int, int], ...]
    _jitted: Any
    _jitted_jacobian: Any
    _fixed: tuple[bool, ...]
    _base_world_pairs: bool
    _disabled: frozenset[frozenset[str]]

    def __init__(
        self,
        tree: KinematicTree,
        geometry: Sequence[tuple[str, Shape, Any]],
        *,
        base_world_pairs: bool = False,
        disabled: Sequence[tuple[str, str]] = (),
    ) -> None:
        """``geometry``: ``(link, shape, T_link_shape)`` with a 4x4 matrix or an ``SE3``;
        ``disabled``: link pairs never checked (an SRDF's ``<disable_collisions>``)."""
        if not isinstance(tree, KinematicTree):
            raise TypeError(f"tree must be a gs.KinematicTree, got {type(tree).__name__}")
        set_ = object.__setattr__
        set_(self, "_tree", tree)
        links, shapes, transforms, poses = [], [], [], []
        labels = tree.labels
        for i, item in enumerate(geometry):
            link, shape, transform = item
            if link not in labels:
                raise ValueError(
                    f"geometry[{i}]: {link!r} is not a link of the tree; links: {list(tree.links)}"
                )
            shape = check_shape(shape, f"geometry[{i}] shape")
            matrix = np.asarray(
                transform.as_matrix() if isinstance(transform, SE3) else transform, float
            )
            if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
                raise ValueError(f"geometry[{i}]: the shape's pose must be a finite 4x4 matrix")
            frame, body = labels[link]
            name = f"{frame}_collision{i}"
            semantics = PoseCoordinatesSemantics(name, name, body, frame, frame, body, frame)
            links.append(link)
            shapes.append(shape)
            transforms.append(matrix)
            poses.append(Pose(semantics, SE3.from_matrix(jnp.asarray(matrix))))
        set_(self, "_links", tuple(links))
        set_(self, "_geometry", tuple(zip(links, shapes, poses, strict=True)))
        set_(self, "_transforms", np.stack(transforms) if transforms else np.zeros((0, 4, 4)))
        set_(self, "_jitted", jax.jit(self._evaluate, static_argnums=3))
        set_(self, "_jitted_jacobian", jax.jit(self._evaluate_jacobian, static_argnums=2))
        set_(self, "_fixed", tuple(self._fixed_to_base(link) for link in links))
        set_(self, "_base_world_pairs", bool(base_world_pairs))
        set_(self, "_disabled", frozenset(frozenset(pair) for pair in disabled))
        set_(self, "_self_pairs", ())
        set_(self, "_self_pairs", self._filter_self_pairs())

    @classmethod
    def from_urdf(
        cls,
        tree: KinematicTree,
        source: str | os.PathLike[str],
        package_dirs: Sequence[str | os.PathLike[str]] | None = None,
        *,
        base_world_pairs: bool = False,
        srdf: str | os.PathLike[str] | None = None,
    ) -> "CollisionModel":
        """The ``<collision>`` elements of the links of ``tree`` in the URDF ``source``.

        Primitives map one to one (``<box>``, ``<sphere>``), a ``<cylinder>`` becomes the
        [`Capsule`][] of its radius and length, a ``<mesh>`` the least-volume bounding
        capsule of its vertices (``trimesh``; without it a ``ValueError`` names the mesh).
        ``package://`` meshes are looked up in ``package_dirs``, then next to the URDF.
        ``srdf`` (a path or XML text): its ``<disable_collisions link1 link2>`` pairs are not
        checked (bounding capsules are fatter than the meshes: an arm's SRDF says which
        neighbours never collide).
        """
        dirs = [os.fspath(d) for d in (package_dirs or ())]
        found = read_collisions(source, tree.links, dirs)
        geometry = [(c.link, c.shape, c.transform) for c in found]
        disabled = read_disabled_pairs(srdf) if srdf is not None else ()
        return cls(tree, geometry, base_world_pairs=base_world_pairs, disabled=disabled)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("CollisionModel is immutable")

    def __repr__(self) -> str:
        return (
            f"CollisionModel({self._tree.name!r}, shapes={len(self._geometry)}, "
            f"self_pairs={len(self._self_pairs)})"
        )

    @property
    def tree(self) -> KinematicTree:
        """The kinematic tree the geometry is attached to."""
        return self._tree

    @property
    def geometry(self) -> tuple[tuple[str, Shape, Pose], ...]:
        """``(link, shape, Pose of the shape w.r.t. the link)`` for every shape."""
        return self._geometry

    # -- pairs --------------------------------------------------------------------------------
    def neutral(self) -> np.ndarray:
        """The neutral configuration of the pair filter: 0, clipped into the joint limits."""
        return np.clip(np.zeros(self._tree.dof), self._tree.lower, self._tree.upper)

    def _geometric_parent(self, link: str) -> str | None:
        carrying = set(self._links)
        parent = self._tree.parent_link(link)
        while parent is not None and parent not in carrying:
            parent = self._tree.parent_link(parent)
        return parent

    def _fixed_to_base(self, link: str) -> bool:
        tree = self._tree
        model = tree._urdf_args[0]
        while link != tree.base:
            joint = model.parent_joint(link)
            if joint is None or not joint.is_fixed:
                return False
            link = joint.parent
        return True

    def _filter_self_pairs(self) -> tuple[tuple[int, int], ...]:
        n = len(self._geometry)
        candidates = []
        for i in range(n):
            for j in range(i + 1, n):
                a, b = self._links[i], self._links[j]
                if a == b or self._geometric_parent(a) == b or self._geometric_parent(b) == a:
                    continue
                if frozenset((a, b)) in self._disabled:
                    continue
                candidates.append((i, j))
        if not candidates:
            return ()
        d = np.asarray(self._jitted(jnp.asarray(self.neutral()), None, None, tuple(candidates)))
        return tuple(pair for pair, value in zip(candidates, d, strict=True) if value > 0)

    def pairs(self, world: CollisionWorld | None = None) -> tuple[Pair, ...]:
        """The checked pairs in the order of [`distances`][]: ``(i, j)`` (indices into
        [`geometry`][]) for self pairs, then ``(i, ("world", k))`` for shape ``i`` against
        ``world.items[k]``."""
        if world is None:
            return self._self_pairs
        return self._self_pairs + self._world_pairs(world)

    def _world_pairs(self, world: CollisionWorld) -> tuple[Pair, ...]:
        if not isinstance(world, CollisionWorld):
            raise TypeError(f"world must be a collision.CollisionWorld, got {type(world).__name__}")
        return tuple(
            (i, ("world", k))
            for i in range(len(self._geometry))
            if self._base_world_pairs or not self._fixed[i]
            for k in range(len(world))
        )

    # -- distances ----------------------------------------------------------------------------
    def distances(
        self, q: Any, world: CollisionWorld | None = None, base_pose: Pose | None = None
    ) -> jax.Array:
        """Signed distances of [`pairs`][] at joint values ``q (*batch, dof)``: shape
        ``(*batch, len(model.pairs(world)))`` (broadcast with the world's and base pose's
        batch axes). The world's poses must be w.r.t. the frame of the link poses (the base,
        or ``base_pose``'s reference): ``SemanticError`` otherwise. Differentiable in ``q``,
        the world's and the base's poses; ``jit``/``vmap``-able."""
        pairs = self.pairs(world)
        return self._jitted(q, world, base_pose, pairs)

    def _evaluate(self, q: Any, world: Any, base_pose: Any, pairs: Sequence[Pair]) -> jax.Array:
        return self.distances_from_poses(self._tree.forward_kinematics(q, base_pose), world, pairs)

    def distances_from_poses(
        self, poses: LinkPoses, world: CollisionWorld | None, pairs: Sequence[Pair]
    ) -> jax.Array:
        """The signed distances of ``pairs`` from link poses already computed
        (``tree.forward_kinematics(q, base_pose)``): for solvers that use the same poses
        for their other costs. ``pairs`` as [`pairs`][] lists them."""
        rot, trans, shapes = self._placements(poses, world)
        return self._pair_distances(rot, trans, shapes, pairs, False)[0]

    def distances_and_jacobian(
        self, q: Any, world: CollisionWorld | None = None
    ) -> tuple[jax.Array, jax.Array]:
        """The signed distances of [`pairs`][] at ``q (*batch, dof)`` and their Jacobian by
        the joints, ``(*batch, P)`` and ``(*batch, P, dof)`` (``P = len(model.pairs(world))``).

        The Jacobian is analytic: one reverse pass through each pair's distance gives its
        gradient by the two shapes' placements (the closest points' normal, by the envelope
        theorem), a wrench on each shape that the links' geometric Jacobians carry to the
        joints. It equals ``jax.jacfwd`` of [`distances`][] (to rounding) at a fraction of
        its cost, for solvers that need every pair's gradient at many configurations.
        ``jit``/``vmap``-able; poses w.r.t. the tree's base (no ``base_pose``)."""
        pairs = self.pairs(world)
        return self._jitted_jacobian(q, world, pairs)

    def _evaluate_jacobian(
        self, q: Any, world: Any, pairs: Sequence[Pair]
    ) -> tuple[jax.Array, jax.Array]:
        tree = self._tree
        poses = tree.forward_kinematics(q)
        dtype = poses.coordinates.dtype
        rot, trans, shapes = self._placements(poses, world)
        batch = trans[0].shape[:-1]
        dof = tree.dof
        if not pairs:
            return jnp.zeros((*batch, 0), dtype), jnp.zeros((*batch, 0, dof), dtype)
        distances, sides = self._pair_distances(rot, trans, shapes, pairs, True)
        # sides: per pair side, the shape indices and the gradient by their placements as
        # (force on the origin, torque about it), three components (*batch, P) each
        n_robot = len(self._geometry)
        link_translation = poses.coordinates.xyz_components
        link_index = np.array([poses.links.index(link) for link in self._links], np.intp)
        matrices = {}  # each geometry link's Jacobian rows (*batch, dof), computed once
        rows: list[Any] = []  # per side: its gradient rows of every pair, (*batch, dof, P)
        for shape_ids, force, torque in sides:
            side_rows: list[Any] = []
            where: list[np.ndarray] = []
            for link in sorted({self._links[i] for i in shape_ids if i < n_robot}):
                members = np.flatnonzero(
                    [i < n_robot and self._links[i] == link for i in shape_ids]
                )
                if link not in matrices:
                    matrix = tree.jacobian(q, link).matrix
                    matrices[link] = [
                        jnp.broadcast_to(matrix[..., k, :], (*batch, dof)) for k in range(6)
                    ]
                ids = shape_ids[members]
                # r = shape origin - link origin (the Jacobian's v is the link origin's velocity)
                k_link = link_index[ids[0]]
                r = [
                    _pick(trans[i], ids) - link_translation[i][..., k_link, None] for i in range(3)
                ]
                f = [_pick(force[i], members) for i in range(3)]
                t = [_pick(torque[i], members) for i in range(3)]
                moment = [
                    r[1] * f[2] - r[2] * f[1] + t[0],
                    r[2] * f[0] - r[0] * f[2] + t[1],
                    r[0] * f[1] - r[1] * f[0] + t[2],
                ]
                wrench = f + moment
                side_rows.append(
                    sum(
                        w[..., None, :] * m[..., :, None]
                        for w, m in zip(wrench, matrices[link], strict=True)
                    )
                )  # (*batch, dof, members)
                where.append(members)
            # the side's rows of every pair (zero for an obstacle), by a static permutation
            world_side = np.flatnonzero(shape_ids >= n_robot)
            if len(world_side):
                side_rows.append(jnp.zeros((*batch, dof, len(world_side)), dtype))
                where.append(world_side)
            order = np.concatenate(where)
            inverse = np.empty(len(order), np.intp)
            inverse[order] = np.arange(len(order))
            rows.append(_pick(jnp.concatenate(side_rows, axis=-1), inverse))
        jacobian = jnp.swapaxes(rows[0] + rows[1], -1, -2)
        return distances, jacobian

    def _placements(
        self, poses: LinkPoses, world: CollisionWorld | None
    ) -> tuple[Any, Any, list[Shape]]:
        """Every shape's rotation rows and translation in the base frame (robot shapes, then
        the obstacles), ``(*batch, S)`` components, and the shapes."""
        if world is not None:
            first = poses[self._tree.base]
            check_same_reference(
                f"Distances of the collision model of {self._tree.name!r} at {first.semantics} "
                f"and the obstacles",
                [("link poses", first)]
                + [(f"world.items[{k}]", p) for k, (_, p) in enumerate(world.items)],
            )
        coordinates = poses.coordinates
        dtype = coordinates.dtype
        index = np.array([poses.links.index(link) for link in self._links], np.intp)
        # every link's rotation rows and translation, (*batch, L) each, gathered per shape
        rows = quat_to_matrix_rows(coordinates.wxyz_components)
        r_link = [[_pick(rows[i][k], index) for k in range(3)] for i in range(3)]
        t_link = [_pick(coordinates.xyz_components[i], index) for i in range(3)]
        local = self._transforms
        # T_base_shape = T_base_link @ T_link_shape, component by component
        rot = [
            [sum(r_link[i][k] * local[:, k, j].astype(dtype) for k in range(3)) for j in range(3)]
            for i in range(3)
        ]
        trans = [
            sum(r_link[i][k] * local[:, k, 3].astype(dtype) for k in range(3)) + t_link[i]
            for i in range(3)
        ]
        shapes: list[Shape] = [s for _, s, _ in self._geometry]
        if world is not None:
            placed = [
                matrix_to_soa(jnp.asarray(p.coordinates.as_matrix(), dtype)) for _, p in world.items
            ]
            w_rot = [
                [jnp.stack([p[0][i][j] for p in placed], -1) for j in range(3)] for i in range(3)
            ]
            w_trans = [jnp.stack([p[1][i] for p in placed], -1) for i in range(3)]
            batch = jnp.broadcast_shapes(trans[0].shape[:-1], w_trans[0].shape[:-1])

            def join(a: Any, b: Any) -> Any:
                return jnp.concatenate(
                    [
                        jnp.broadcast_to(a, (*batch, a.shape[-1])),
                        jnp.broadcast_to(b, (*batch, b.shape[-1])),
                    ],
                    axis=-1,
                )

            rot = [[join(rot[i][j], w_rot[i][j]) for j in range(3)] for i in range(3)]
            trans = [join(trans[i], w_trans[i]) for i in range(3)]
            shapes += list(world.shapes)
        # Materialise the placements once: otherwise XLA fuses (recomputes) them into every
        # consumer, e.g. once per box edge of every capsule-box pair.
        rot, trans = lax.optimization_barrier((rot, trans))
        return rot, trans, shapes

    def _pair_distances(
        self, rot: Any, trans: Any, shapes: list[Shape], pairs: Sequence[Pair], gradient: bool
    ) -> tuple[jax.Array, list[tuple[np.ndarray, Any, Any]]]:
        """The distances of ``pairs`` ``(*batch, P)`` and, with ``gradient``, for each side
        of the pairs (first, second): the shape indices ``(P,)`` and the gradient of each
        distance by that shape's placement, as a force on its origin and a torque about it
        (base frame), ``(*batch, P, 3)`` each."""
        dtype = trans[0].dtype
        n_robot = len(self._geometry)
        if not pairs:
            return jnp.zeros((*trans[0].shape[:-1], 0), dtype), []
        slots = [(i, n_robot + j[1] if isinstance(j, tuple) else j) for i, j in pairs]
        groups: dict[Any, list[tuple[int, int, int]]] = {}
        for position, (i, j) in enumerate(slots):
            kernel, swap = kernel_for(kernel_kind(shapes[i]), kernel_kind(shapes[j]))
            a, b = (j, i) if swap else (i, j)
            groups.setdefault(kernel, []).append((position, a, b))
        values: list[Any] = []
        order: list[int] = []
        # per kernel side: shape ids and (force, torque) components of the gradients
        grads: list[tuple[np.ndarray, np.ndarray, Any, Any]] = []

        def gather(ids: np.ndarray) -> tuple[Any, Any, Any]:
            r = tuple(tuple(_pick(rot[i][j], ids) for j in range(3)) for i in range(3))
            t = tuple(_pick(trans[i], ids) for i in range(3))
            p = np.array([kernel_parameters(shapes[k]) for k in ids])
            return r, t, tuple(jnp.asarray(p[:, c], dtype) for c in range(3))

        for kernel, members in groups.items():
            ids_a = np.array([m[1] for m in members])
            ids_b = np.array([m[2] for m in members])
            ra, ta, pa = gather(ids_a)
            rb, tb, pb = gather(ids_b)
            ra, ta, rb, tb = lax.optimization_barrier((ra, ta, rb, tb))
            if gradient:

                def value(
                    ra: Any, ta: Any, rb: Any, tb: Any, pa: Any = pa, pb: Any = pb, f: Any = kernel
                ) -> Any:
                    return f(ra, ta, pa, rb, tb, pb)

                out, pullback = jax.vjp(value, ra, ta, rb, tb)
                g_ra, g_ta, g_rb, g_tb = pullback(jnp.ones_like(out))
                for ids, r, g_r, g_t in ((ids_a, ra, g_ra, g_ta), (ids_b, rb, g_rb, g_tb)):
                    grads.append(
                        (np.array([m[0] for m in members]), ids, g_t, _rotation_gradient(r, g_r))
                    )
            else:
                out = kernel(ra, ta, pa, rb, tb, pb)
            values.append(out)
            order.extend(m[0] for m in members)
        stacked = jnp.concatenate(values, axis=-1)
        inverse = np.empty(len(order), np.intp)
        inverse[np.array(order)] = np.arange(len(order))
        distances = stacked[..., inverse]
        if not gradient:
            return distances, []
        # Each pair has two sides; collect them in pair order (the first side of a pair is
        # the one a kernel lists first, whatever the pair's own order: the sum is the same).
        sides: list[tuple[np.ndarray, Any, Any]] = []
        for k in range(2):
            positions = np.concatenate([grads[2 * g + k][0] for g in range(len(groups))])
            ids = np.concatenate([grads[2 * g + k][1] for g in range(len(groups))])
            back = np.empty(len(positions), np.intp)
            back[positions] = np.arange(len(positions))
            force, torque = (
                tuple(
                    _pick(
                        jnp.concatenate(
                            [grads[2 * g + k][part][c] for g in range(len(groups))], -1
                        ),
                        back,
                    )
                    for c in range(3)
                )
                for part in (2, 3)
            )
            sides.append((ids[back], force, torque))
        return distances, sides


def _rotation_gradient(r: Any, g: Any) -> tuple[Any, Any, Any]:
    """The torque ``τ`` with ``δd = τ · ω`` when the rotation ``R`` (rows ``r``) turns by
    ``δR = [ω]× R`` (base frame), from the gradient ``G = ∂d/∂R`` (rows ``g``): the axial
    vector of ``M - Mᵀ``, ``M = G Rᵀ``."""

    def m(i: int, k: int) -> Any:
        return sum(g[i][j] * r[k][j] for j in range(3))

    return (m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1))


def _pick(x: Any, ids: np.ndarray) -> Any:
    """``x[..., ids]`` for static ``ids``, as contiguous static slices (XLA's CPU gather is
    element by element; slices and a concatenation fuse into the consumer)."""
    runs: list[tuple[int, int]] = []
    for i in (int(v) for v in ids):
        if runs and runs[-1][1] == i:
            runs[-1] = (runs[-1][0], i + 1)
        else:
            runs.append((i, i + 1))
    parts = [x[..., a:b] for a, b in runs]
    return parts[0] if len(parts) == 1 else jnp.concatenate(parts, axis=-1)
