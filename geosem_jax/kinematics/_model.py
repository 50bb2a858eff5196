"""The compiled kinematic model behind trees and chains: its joints, folded, in tree order.

A [`Model`][] is built once from a parsed URDF and a set of links (a whole subtree for
``KinematicTree``, a path for ``KinematicChain``). Everything structural is resolved in Python
before anything is traced:

- the links are ordered depth first from the base, the children of a link in the order of
  their joint names (urdfdom's, hence pinocchio's, order);
- the degrees of freedom are the independent moving joints in that order, then the masters of
  mimic joints whose master is not in the model (a chain through one finger of a gripper);
  a mimic joint's value is ``multiplier * q[master] + offset``;
- every joint's constant origin, and any fixed joints between the last moving joint (its
  *anchor*) and it, are folded in float64 into the constants of its joint type
  (`fold`), so a link's pose is
  ``pose(anchor) @ local(value)`` with one joint-type formula per link.

The same [`Model.frames`][] serves batched JAX arrays and CasADi expressions (the backend is
picked from the type of ``q``). For JAX, the half-angle cosines and sines of all angular joints
are computed in one kernel and the pose of every moving joint's child is materialised once
(see ``_kernels``); above [`UNROLL_MAX_JOINTS`][] moving joints the vectorised evaluation of
``_vectorized`` is used instead, whose compiled size does not grow with the number of joints.
"""

import math
from collections.abc import Iterable, Mapping
from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import JAX, Backend, backend_for, is_concrete
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._quaternion import quat_from_zyx as _quat_zyx
from geosem_jax._quaternion import quat_rotate as _quat_rotate
from geosem_jax._se3 import SE3
from geosem_jax._se3 import se3_compose as _compose
from geosem_jax._validation import host_exact
from geosem_jax.kinematics._joints import Components, Folded, JointType, snap
from geosem_jax.kinematics._kernels import (
    STACKED_ANCHORS_MAX_BATCH,
    computed_once_all,
    cos_sin,
    materialize,
)
from geosem_jax.kinematics._levels import LevelSchedule, level_link_poses
from geosem_jax.kinematics._urdf import UrdfError, UrdfJoint, UrdfModel
from geosem_jax.kinematics._vectorized import VectorizedTree

__all__ = ["IDENTITY", "UNROLL_MAX_JOINTS", "Model", "Step", "tree_order"]

IDENTITY: Components = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

UNROLL_MAX_JOINTS = 48
"""Full-tree FK of models with up to this many moving joints takes the unrolled kernel
(fastest for robots; its compile time grows with the joints), larger ones the level kernel
(``_levels``); a link's pose or Jacobian is unrolled over its path when the path has up to
this many moving joints, else vectorised."""


LEVELS_MAX_DEPTH = 64
"""Full-tree FK of models with more levels than this (moving joints on one path, long
chains) takes the vectorised kernel, whose compiled size grows with ``log(depth)``."""

FULL_TREE_KERNEL: str | None = None
"""Force the kernel of full-tree FK (``"levels"``, ``"unrolled"``, ``"vectorized"``; tests and
benchmarks); ``None``: `full_tree_kernel`'s rule."""


class _MathOps:
    """``cos``/``sin`` on Python floats, for evaluating the rpy kernel of ``_so3`` on floats."""

    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)


def origin_components(joint: UrdfJoint) -> Components:
    """``T(origin_xyz, origin_rpy)`` (or ``origin_quat``) of a joint as Python floats."""
    if joint.origin_quat is not None:
        quat: Any = joint.origin_quat
    else:
        roll, pitch, yaw = joint.origin_rpy
        quat = _quat_zyx(cast(Backend, _MathOps), yaw, pitch, roll)
    return tuple(snap(float(v)) for v in (*quat, *joint.origin_xyz))


def tree_order(model: UrdfModel, base: str) -> tuple[UrdfJoint, ...]:
    """The joints below ``base``, depth first, the children of a link by joint name (or in
    document order, for a description whose ``joint_order`` is ``"document"``: MJCF, whose
    ``qpos`` is in body order)."""
    children: dict[str, list[UrdfJoint]] = {}
    for joint in model.joints:
        children.setdefault(joint.parent, []).append(joint)
    position = {joint.name: i for i, joint in enumerate(model.joints)}
    by_name = getattr(model, "joint_order", "name") == "name"

    def key(joint: UrdfJoint) -> Any:
        return joint.name if by_name else position[joint.name]

    order: list[UrdfJoint] = []
    stack = sorted(children.get(base, ()), key=key, reverse=True)
    while stack:
        joint = stack.pop()
        order.append(joint)
        stack.extend(sorted(children.get(joint.child, ()), key=key, reverse=True))
    return tuple(order)


class Columns(tuple[Any, ...]):
    """The ``dof`` columns ``q[..., i]`` of a JAX joint vector, with the vector itself
    (``array``) for the vectorised evaluation (unused slices cost nothing in XLA)."""

    array: Any

    def __new__(cls, q: Any, dof: int) -> "Columns":
        columns = super().__new__(cls, tuple(q[..., i] for i in range(dof)))
        columns.array = q
        return columns


class Step:
    """One joint of the model (and its child link), folded for evaluation.

    ``anchor`` is the index of the step whose child is the link this step's constants are
    relative to (the nearest ancestor moved by a joint), ``-1`` for the base. ``column`` is
    the joint's (first) column in ``q`` (``-1`` if it does not move), ``v_column`` its first
    velocity (Jacobian column); a 1-dof joint's value is ``multiplier * q[column] + offset``,
    another type's are the ``nq`` numbers from ``q[column]`` on. ``moving_path``: the moving
    steps from the base down to this one (itself included if it moves), the joints whose
    motion moves this link.
    """

    __slots__ = (
        "link",
        "joint",
        "kind",
        "anchor",
        "column",
        "multiplier",
        "offset",
        "folded",
        "moving_path",
        "v_column",
    )

    def __init__(
        self,
        link: str,
        joint: str,
        kind: JointType,
        anchor: int,
        column: int,
        multiplier: float,
        offset: float,
        folded: Folded,
        moving_path: tuple[int, ...],
        v_column: int = -1,
    ) -> None:
        self.link = link
        self.joint = joint
        self.kind = kind
        self.anchor = anchor
        self.column = column
        self.multiplier = multiplier
        self.offset = offset
        self.folded = folded
        self.moving_path = moving_path
        self.v_column = v_column

    def values(self, q: tuple[Any, ...]) -> tuple[Any, ...]:
        """The ``nq`` configuration numbers of a joint that is not 1-dof."""
        return tuple(q[self.column + k] for k in range(self.kind.nq))

    def value(self, q: tuple[Any, ...]) -> Any:
        """The joint value ``multiplier * q[column] + offset``."""
        return _sp((self.multiplier, q[self.column]), (self.offset,))


class Model:
    """The joints of a URDF below ``base`` restricted to ``links``, folded and ordered.

    ``links`` (default: every link below ``base``) must be closed under parents up to
    ``base``. Attributes: ``base``, ``links`` (tree order, base first), ``steps`` (one per
    link but the base), ``joint_names``/``joint_types`` (the degrees of freedom),
    ``lower``/``upper``, ``mimic`` (joint -> ``(master, multiplier, offset)``).
    """

    def __init__(self, urdf: UrdfModel, base: str, links: Iterable[str] | None = None) -> None:
        urdf._check_link(base, "base link")
        order = tree_order(urdf, base)
        if links is not None:
            keep = set(links)
            order = tuple(joint for joint in order if joint.child in keep)
        self.urdf = urdf
        self.base = base
        self.links: tuple[str, ...] = (base, *(joint.child for joint in order))
        by_name = {joint.name: joint for joint in urdf.joints}
        in_model = {joint.name for joint in order}

        dof: list[UrdfJoint] = [j for j in order if not j.is_fixed and j.mimic is None]
        for joint in order:
            if joint.mimic is not None and joint.mimic.joint not in in_model:
                master = by_name[joint.mimic.joint]
                if master not in dof:
                    dof.append(master)
        # Each joint's first configuration number (in q) and first velocity (in v).
        columns: dict[str, tuple[int, int]] = {}
        nq = nv = 0
        for joint in dof:
            columns[joint.name] = (nq, nv)
            nq, nv = nq + joint.kind.nq, nv + joint.kind.nv
        self.nq, self.nv = nq, nv
        self.joint_names: tuple[str, ...] = tuple(joint.name for joint in dof)
        self.joint_kinds: tuple[JointType, ...] = tuple(joint.kind for joint in dof)
        self.q_offsets: tuple[int, ...] = tuple(columns[j.name][0] for j in dof)
        self.v_offsets: tuple[int, ...] = tuple(columns[j.name][1] for j in dof)
        self.q_names: tuple[str, ...] = _component_names(dof, "q")
        self.v_names: tuple[str, ...] = _component_names(dof, "v")
        limits = [joint.kind.q_limits(joint.lower, joint.upper) for joint in dof]
        self.lower = _frozen([v for low, _ in limits for v in low])
        self.upper = _frozen([v for _, high in limits for v in high])
        # a 1-dof joint's <limit velocity>; none for the multi-dof joints' velocities
        self.velocity_limit = _frozen(
            [
                joint.velocity if joint.kind.nv == 1 else math.inf
                for joint in dof
                for _ in range(joint.kind.nv)
            ]
        )
        self.q_angular = _frozen_bool([a for joint in dof for a in joint.kind.q_angular])
        self.q_wraps = _frozen_bool([w for joint in dof for w in joint.kind.q_wraps])
        self.neutral_q = _frozen([v for joint in dof for v in _neutral(joint)])
        self.mimic: dict[str, tuple[str, float, float]] = {
            joint.name: (joint.mimic.joint, joint.mimic.multiplier, joint.mimic.offset)
            for joint in order
            if joint.mimic is not None
        }

        # Fold each joint's origin (and the fixed joints since its anchor) into its constants.
        anchor_of: dict[str, int] = {base: -1}  # link -> the step its pose is relative to
        offset_of: dict[str, Components] = {base: IDENTITY}  # link -> T_anchor_link (fixed)
        path_of: dict[str, tuple[int, ...]] = {base: ()}
        steps: list[Step] = []
        for joint in order:
            pre = _compose(offset_of[joint.parent], origin_components(joint))
            pre = tuple(snap(float(v)) for v in pre)
            kind = joint.kind
            folded = kind.fold(pre, tuple(snap(a) for a in joint.axis))  # type: ignore[arg-type]
            index = len(steps)
            if joint.is_fixed:
                column, v_column, multiplier, offset = -1, -1, 0.0, 0.0
                anchor_of[joint.child] = anchor_of[joint.parent]
                offset_of[joint.child] = pre
                path_of[joint.child] = path_of[joint.parent]
            else:
                if joint.mimic is None:
                    (column, v_column), multiplier, offset = columns[joint.name], 1.0, -joint.ref
                else:
                    mimic = joint.mimic
                    (column, v_column), multiplier, offset = (
                        columns[mimic.joint],
                        mimic.multiplier,
                        mimic.offset - joint.ref,
                    )
                anchor_of[joint.child] = index
                offset_of[joint.child] = IDENTITY
                path_of[joint.child] = (*path_of[joint.parent], index)
            steps.append(
                Step(
                    joint.child,
                    joint.name,
                    kind,
                    anchor_of[joint.parent],
                    column,
                    multiplier,
                    offset,
                    folded,
                    path_of[joint.child],
                    v_column,
                )
            )
        self.steps: tuple[Step, ...] = tuple(steps)
        self.step_of: dict[str, int] = {step.link: i for i, step in enumerate(steps)}
        self.n_moving = sum(1 for step in steps if step.kind.moves)
        self._vectorized: VectorizedTree | None = None
        self._levels: LevelSchedule | None = None

    def level_schedule(self) -> LevelSchedule:
        """The steps by depth (see ``_levels``): per-level index arrays of the links, their
        anchors and joints, for passes over the tree level by level (built once)."""
        if self._levels is None:
            self._levels = LevelSchedule(self.steps)
        return self._levels

    def full_tree_kernel(self) -> str:
        """The kernel of `link_poses`: ``"levels"``, ``"unrolled"`` or ``"vectorized"``
        (`FULL_TREE_KERNEL` when set, else the rule measured in ``benchmarks/tree.py``)."""
        if FULL_TREE_KERNEL is not None:
            return FULL_TREE_KERNEL
        if self.n_moving <= UNROLL_MAX_JOINTS:
            return "unrolled"
        if self.level_schedule().depth > LEVELS_MAX_DEPTH:
            return "vectorized"
        return "levels"

    @property
    def dof(self) -> int:
        """The number of degrees of freedom, ``nv`` (the Jacobian's columns)."""
        return self.nv

    def parent_link(self, link: str) -> str | None:
        if link == self.base:
            return None
        return self.urdf.parent_joint(link).parent  # type: ignore[union-attr]

    # -- checking q ---------------------------------------------------------------------------
    def prepare(self, q: Any) -> tuple[Backend, tuple[Any, ...], tuple[int, ...], Any]:
        """Check ``q`` and split it into its ``nq`` components: ``(ops, q, batch, dtype)``."""
        ops = backend_for(q)
        nq = self.nq
        expected = f"(*batch, {nq})"
        names = list(self.q_names)
        if not ops.is_jax:
            shape = tuple(q.shape)
            if shape not in ((nq, 1), (1, nq)) and not (nq == 0 and 0 in shape):
                raise ValueError(
                    f"q must be a CasADi {nq}x1 vector (joints {names}), got shape {shape}"
                )
            return ops, tuple(q[i] for i in range(nq)), (), None
        if isinstance(q, jax.ShapeDtypeStruct):
            raise ValueError("q must be an array, not a ShapeDtypeStruct (trace under eval_shape)")
        q = jnp.asarray(host_exact("q", q))  # integers exactly, never wrapped (issue 28.7)
        if jnp.issubdtype(q.dtype, jnp.complexfloating):
            raise TypeError(
                f"q must hold real joint values (float32 or float64, or integers/bools, which "
                f"are converted to the default float), got dtype {q.dtype}"
            )
        if not jnp.issubdtype(q.dtype, jnp.floating):
            q = q.astype(jnp.result_type(float))
        if q.dtype not in (jnp.float32, jnp.float64):
            q = q.astype(jnp.promote_types(q.dtype, jnp.float32))
        if q.ndim < 1 or q.shape[-1] != nq:
            what = f"the {nq} joints" if nq == self.nv else f"the {nq} configuration numbers"
            raise ValueError(
                f"q must have shape {expected} for {what} {names}, got shape "
                f"{q.shape} (last axis {q.shape[-1] if q.ndim else 'missing'}, expected "
                f"{nq})"
            )
        if is_concrete(q) and not np.all(np.isfinite(np.asarray(q))):
            raise ValueError(f"q of shape {expected} must be finite, got non-finite values")
        return ops, Columns(q, nq), q.shape[:-1], q.dtype

    # -- evaluation ---------------------------------------------------------------------------
    def needed(self, links: Iterable[str]) -> set[int]:
        """The steps whose poses the poses of ``links`` are computed from (theirs included)."""
        found: set[int] = set()
        for link in links:
            index = self.step_of.get(link, -1)
            while index >= 0 and index not in found:
                found.add(index)
                index = self.steps[index].anchor
        return found

    def frames(
        self,
        ops: Backend,
        q: tuple[Any, ...],
        links: Iterable[str],
        root: Components = IDENTITY,
        with_moving: bool = False,
    ) -> dict[str, Components]:
        """Components of the poses of ``links`` w.r.t. the frame of ``root`` (``T_root_base``).

        With ``with_moving`` also the poses of the moving joints' children on their paths (for
        the Jacobian). Unrolled over the steps, in tree order.
        """
        links = tuple(links)
        needed = self.needed(links)
        if with_moving:
            for link in links:
                if link != self.base:
                    needed.update(self.steps[self.step_of[link]].moving_path)
        if ops.is_jax and sum(self.steps[i].kind.moves for i in needed) > UNROLL_MAX_JOINTS:
            # Only paths through more moving joints than the unrolled kernel compiles quickly
            # (long chains) take the vectorised kernel; one link's path costs that path only.
            return self._frames_vectorized(q, links, root, with_moving)
        wanted = set(links)
        half_angles = self._half_angles(ops, q, needed)
        stacked = ops.is_jax and bool(q) and np.size(q[0]) <= STACKED_ANCHORS_MAX_BATCH
        poses: dict[int, Components] = {}
        out: dict[str, Components] = {}
        if self.base in wanted:
            out[self.base] = root
        for index, step in enumerate(self.steps):
            if index not in needed:
                continue
            anchor = root if step.anchor < 0 else poses[step.anchor]
            pose = _compose(anchor, self.local(ops, q, index, half_angles))
            if step.kind.moves and ops.is_jax:
                # Materialise the running transform: the packed (N, 8) output is written by
                # one fusion, which would otherwise recompute the whole path per entry.
                pose = computed_once_all(pose, stacked=stacked)
            poses[index] = pose
            if step.link in wanted or (with_moving and step.kind.moves):
                out[step.link] = pose
        return out

    def packed_poses(self, q: tuple[Any, ...], root: Components) -> tuple[Any, dict[str, int]]:
        """The vectorised kernel's poses of all links but the base as one SE3 batched
        ``(links, *batch)``, and each link's row (JAX only)."""
        if self._vectorized is None:
            self._vectorized = VectorizedTree(self.steps)
        packed, rows = self._vectorized.packed(cast(Columns, q).array, root)
        return packed, {self.steps[i].link: k for i, k in rows.items()}

    def link_poses(
        self, q: tuple[Any, ...], root: Components, batch: tuple[int, ...], dtype: Any
    ) -> SE3:
        """The poses of all `links` w.r.t. the frame of ``root`` as one SE3 batched
        ``(*batch, L)`` (JAX only; ``q`` from [`prepare`][])."""
        kernel = self.full_tree_kernel()
        if kernel == "levels":
            return level_link_poses(
                self.level_schedule(), self.steps, cast(Columns, q).array, root, batch, dtype
            )
        if kernel == "vectorized":
            packed, rows = self.packed_poses(q, root)
            base = SE3._from_components(materialize(JAX, root, batch, dtype, None))._p
            stored = jnp.concatenate([packed._p, jnp.broadcast_to(base, packed._p.shape[1:])[None]])
            order = np.array([rows.get(link, len(rows)) for link in self.links])
            return SE3._from_stored(jnp.moveaxis(stored[order], 0, -2))
        frames = self.frames(JAX, q, self.links, root)
        per_link = [
            SE3._from_components(materialize(JAX, frames[link], batch, dtype, None))._p
            for link in self.links
        ]
        return SE3._from_stored(jnp.stack(per_link, axis=-2))

    def _frames_vectorized(
        self, q: tuple[Any, ...], links: tuple[str, ...], root: Components, with_moving: bool
    ) -> dict[str, Components]:
        if self._vectorized is None:
            self._vectorized = VectorizedTree(self.steps)
        by_step = self._vectorized.frames(cast(Columns, q).array, root)
        out = {self.steps[i].link: c for i, c in by_step.items()}
        if self.base in links:
            out[self.base] = root
        return out

    def local(
        self, ops: Backend, q: tuple[Any, ...], index: int, half_angles: Mapping[int, Any]
    ) -> Components:
        """``T_anchor_link`` of step ``index`` at ``q``."""
        step = self.steps[index]
        kind = step.kind
        if not kind.moves:
            return kind.local(step.folded, None)
        if not kind.scalar:
            return kind.local(step.folded, step.values(q), ops)
        if kind.angular:
            if index in half_angles:
                value = half_angles[index]
            else:
                half = 0.5 * step.value(q)
                value = (ops.cos(half), ops.sin(half))
            return kind.local(step.folded, value)
        return kind.local(step.folded, step.value(q))

    def _half_angles(
        self, ops: Backend, q: tuple[Any, ...], needed: set[int]
    ) -> dict[int, tuple[Any, Any]]:
        """``{step: (cos(v/2), sin(v/2))}`` of the needed angular steps, by [`cos_sin`][] on
        all of them at once and materialised together: one XLA:CPU kernel, not two per joint."""
        if not ops.is_jax:
            return {}
        indices = [
            i for i in sorted(needed) if self.steps[i].kind.scalar and self.steps[i].kind.angular
        ]
        if not indices:
            return {}
        steps = [self.steps[i] for i in indices]
        # v / 2 of all of them at once: the columns stacked when they are consecutive (chains;
        # XLA:CPU fuses the slices into the stack), else gathered (per-column slices that are
        # not consecutive cost it one kernel each)
        columns = np.array([s.column for s in steps])
        if np.array_equal(columns, np.arange(columns[0], columns[0] + len(columns))):
            picked = jnp.stack(jnp.broadcast_arrays(*[q[c] for c in columns]))
        else:
            picked = jnp.moveaxis(cast(Columns, q).array[..., columns], -1, 0)
        scale = np.array([0.5 * s.multiplier for s in steps])
        shift = np.array([0.5 * s.offset for s in steps])
        if np.all(scale == 0.5) and np.all(shift == 0.0):
            halves = 0.5 * picked
        else:
            shape = (len(steps),) + (1,) * (picked.ndim - 1)
            halves = jnp.asarray(scale.reshape(shape), picked.dtype) * picked + jnp.asarray(
                shift.reshape(shape), picked.dtype
            )
        cos, sin = computed_once_all(cos_sin(halves))
        return {i: (cos[k], sin[k]) for k, i in enumerate(indices)}

    def pose_right_to_left(self, ops: Backend, q: tuple[Any, ...], link: str) -> Components:
        """The pose of ``link`` as the same product of joint transforms, associated from the
        link: ``T_1 (T_2 (... T_n))``.

        For expression graphs that are differentiated twice (IPOPT's exact Hessian) this
        multiplies each joint's shallow transform into the deep remainder instead of the
        deep running product into a shallow joint: smaller Hessian graphs.
        """
        if link == self.base:
            return IDENTITY
        factors = []
        index = self.step_of[link]
        while index >= 0:
            factors.append(self.local(ops, q, index, {}))
            index = self.steps[index].anchor
        product = factors[0]
        for factor in factors[1:]:
            product = _compose(factor, product)
        return product

    def jacobian_columns(
        self, frames: Mapping[str, Components], link: str
    ) -> list[tuple[Any, ...]]:
        """The ``nv`` columns ``(v, ω)`` of the Jacobian of ``link``'s origin, in the frame
        of the poses in ``frames`` (which [`frames`][] gave ``with_moving``). A mimic
        joint's column, times its multiplier, is added into its master's; a joint of ``nv``
        velocities fills ``nv`` columns (its motion subspace, in the child's frame)."""
        columns: list[tuple[Any, ...]] = [(0.0,) * 6 for _ in range(self.dof)]
        if link == self.base:
            return columns
        point = frames[link][4:]
        for index in self.steps[self.step_of[link]].moving_path:
            step = self.steps[index]
            frame = frames[step.link]
            if not step.kind.scalar:
                for k, column in enumerate(
                    step.kind.columns(frame[:4], frame[4:], point, step.folded.axis)
                ):
                    columns[step.v_column + k] = column
                continue
            axis = _quat_rotate(frame[:4], step.folded.axis)
            column = step.kind.column(axis, frame[4:], point)
            columns[step.v_column] = tuple(
                _sp((old,), (step.multiplier, new))
                for old, new in zip(columns[step.v_column], column, strict=True)
            )
        return columns


def _frozen(values: list[float]) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array


def _frozen_bool(values: list[bool]) -> np.ndarray:
    array = np.array(values, dtype=bool)
    array.setflags(write=False)
    return array


_IDENTITY_Q = {"spherical": (1.0, 0.0, 0.0, 0.0), "floating": (0.0,) * 3 + (1.0, 0.0, 0.0, 0.0)}


def _neutral(joint: UrdfJoint) -> tuple[float, ...]:
    """A joint's configuration numbers in ``neutral()``: its own ``neutral`` if it has one
    (MJCF's ``qpos0``), else ``ref`` (1-dof) or the identity (zero positions, ``qw = 1``)."""
    if joint.neutral is not None:
        return tuple(joint.neutral)
    if joint.kind.scalar:
        return (joint.ref,)
    return _IDENTITY_Q.get(joint.type, (0.0,) * joint.kind.nq)


def _component_names(joints: list[UrdfJoint], which: str) -> tuple[str, ...]:
    """The name of each configuration number (``which="q"``) or velocity (``"v"``): a 1-dof
    joint's own name, ``"<joint>:<component>"`` for the others (``root:qw``, ``root:vx``)."""
    names: list[str] = []
    for joint in joints:
        kind = joint.kind
        components = kind.q_components if which == "q" else kind.v_components
        names.extend(f"{joint.name}:{c}" for c in components) if components else names.append(
            joint.name
        )
    return tuple(names)


def check_tree_link(model: Model, link: str, what: str) -> str:
    """``link`` if it is a link of ``model``; ``ValueError`` listing the links otherwise."""
    if link not in model.step_of and link != model.base:
        raise ValueError(f"link {link!r} is not a link of the {what}; links: {list(model.links)}")
    return link


__all__ += ["UrdfError", "check_tree_link", "origin_components"]
