"""Residuals of the target kinds and their Jacobians, as the least-squares core consumes them.

Part of the least-squares core shared by [`solvers.solve_ik`][] (and, built on it, trajectory
optimisation): this module turns *targets* into *rows*; `solvers._lm` solves rows;
`solvers._restarts` schedules starts; `solvers._implicit` differentiates solutions.

Internal API (all batched over ``M`` slots, one row of ``q`` ``(M, dof)`` per slot):

- `task_rows` ``(model, specs, columns, parameters, q)``: the targets' weighted
  residual components ``[(M,)] * m`` and their Jacobian rows ``[(len(columns), M)] * m``
  (only the variables ``columns`` -- the joints the LM system solves for), each target's
  ``(position, rotation)`` errors ``(n_targets, 2, M)`` and each target link's pose. The
  Jacobian is analytic (`task_jacobian` on the model's geometric Jacobian).
- `task_linearization`, `target_tangent`, `pose_tangents`: the pieces of
  the implicit derivative (`solvers._implicit`): ``dr/dq`` as one array with the link
  Jacobians, ``(∂r/∂p) dp`` at fixed link poses, and the link poses' tangents for ``dq``.
- `target_support` ``(model, specs)``: which numbers of ``q`` move each target
  ``(n_targets, nq)``; `solved_columns` the velocities (Jacobian columns) an LM system keeps
  (of the joints moving a target, not locked), `solved_coordinates` their joints' numbers of
  ``q``. (``q``, ``v`` and the joints are the same numbers unless the model has spherical,
  floating or planar joints: `solvers._configuration`.)
"""

import functools
from collections.abc import Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from solvers import _linalg, _targets
from solvers._configuration import space_of
from solvers._targets import TargetSpec


def target_support(model: Any, specs: Sequence[TargetSpec]) -> np.ndarray:
    """Which numbers of ``q`` move each target's link, ``(n_targets, nq)`` bool: those of the
    joints of the link's path for a tree (``model.chain(link)``, i.e. the link's ancestors,
    mimic masters included); every joint of a chain. (``nq == dof`` where every joint is one
    number.)"""
    return _support(model, tuple(specs))[0]


@functools.lru_cache(maxsize=256)
def _support(model: Any, specs: tuple[TargetSpec, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(support over q (n_targets, nq), support over joints (n_targets, n_joints))``."""
    names = tuple(model.joint_names)
    if not hasattr(model, "chain"):
        joints = np.ones((len(specs), len(names)), bool)
    else:
        rows = []
        for spec in specs:
            on_path = set(model.chain(spec.link).joint_names)
            rows.append([name in on_path for name in names])
        joints = np.array(rows, bool).reshape(len(specs), len(names))
    space = space_of(model)
    support = joints if space.vector else np.array([space.q_mask(row) for row in joints], bool)
    support = support.reshape(len(specs), space.nq)
    support.setflags(write=False)
    joints.setflags(write=False)
    return support, joints


def solved_columns(
    model: Any, specs: Sequence[TargetSpec], locked: Sequence[bool]
) -> tuple[int, ...]:
    """The velocities (Jacobian columns, indices into ``v``) an IK system solves for, in
    joint order: those of the joints that move at least one target (`target_support`) and
    are not locked (``locked``: over the numbers of ``q``). The others stay where they start.
    Where every joint is one number, ``v`` and ``q`` are the same numbers."""
    space = space_of(model)
    moves = np.any(_support(model, tuple(specs))[1], axis=0)
    solved = moves & ~space.joints_of_q(locked)
    if space.vector:
        return tuple(int(i) for i in np.flatnonzero(solved))
    return tuple(int(i) for i in np.flatnonzero(space.v_mask(solved)))


def solved_coordinates(
    model: Any, specs: Sequence[TargetSpec], locked: Sequence[bool]
) -> np.ndarray:
    """bool ``(nq,)``: the numbers of ``q`` of the joints `solved_columns` solves for."""
    space = space_of(model)
    moves = np.any(_support(model, tuple(specs))[1], axis=0)
    return space.q_mask(moves & ~space.joints_of_q(locked))


def pose_and_jacobian(model: Any, q: jax.Array, link: str) -> tuple[gs.Pose, Any]:
    """The link's pose and geometric Jacobian from one pass where the model offers it."""
    if hasattr(model, "pose_and_jacobian"):
        return model.pose_and_jacobian(q, link)
    return model.pose(q, link), model.jacobian(q, link)


def _cross(a: Sequence[Any], b: Sequence[Any]) -> list[Any]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def task_jacobian(
    spec: TargetSpec, achieved: gs.SE3, residual: Sequence[Any], jacobian: _linalg.Matrix
) -> _linalg.Matrix:
    """``dr/dq`` (``m x dof`` components) of ``spec``'s residual ``r`` at the link pose.

    ``jacobian`` is the link's geometric Jacobian (``(v, ω)`` rows, base frame); ``dr/dq =
    dr/dξ @ J`` for the perturbation ``T ↦ (exp(δω) R, t + δt)``: position ``[I 0]``; axis
    ``[I 0; 0 -[R a]×]``; orientation ``J_r(e)⁻¹ Rᵀ`` on the ``ω`` rows; pose ``J_r(e)⁻¹
    diag(Rᵀ, Rᵀ)``, with ``J_r(e)⁻¹ ≈ I + ad(e)/2`` (exact to first order in ``e``, which keeps
    Gauss–Newton's quadratic convergence near the solution).
    """
    dof = len(jacobian[0])
    linear, angular = jacobian[:3], jacobian[3:]
    if spec.kind == "position":
        return [list(row) for row in linear]
    rotation = _linalg.unstack_matrix(achieved.rotation().as_matrix())

    def columns(rows: _linalg.Matrix) -> list[list[Any]]:  # the dof columns of a 3-row block
        return [[rows[i][c] for i in range(3)] for c in range(dof)]

    def body(rows: _linalg.Matrix) -> list[list[Any]]:  # columns of R^T @ rows
        return [
            [sum(rotation[k][i] * rows[k][c] for k in range(3)) for i in range(3)]
            for c in range(dof)
        ]

    if spec.kind == "axis":
        assert spec.axis is not None
        direction = [sum(rotation[i][k] * spec.axis[k] for k in range(3)) for i in range(3)]
        turned = [_cross(w, direction) for w in columns(angular)]  # d(R a) = δω × (R a)
        return [list(row) for row in linear] + [
            [turned[c][i] for c in range(dof)] for i in range(3)
        ]
    if spec.kind == "orientation":
        e = residual[:3]
        out = [[b[i] + 0.5 * x for i, x in enumerate(_cross(e, b))] for b in body(angular)]
        return [[out[c][i] for c in range(dof)] for i in range(3)]
    v_e, w_e = residual[:3], residual[3:]
    out = []
    for a, b in zip(body(linear), body(angular), strict=True):
        wa, vb, wb = _cross(w_e, a), _cross(v_e, b), _cross(w_e, b)
        out.append(
            [a[i] + 0.5 * (wa[i] + vb[i]) for i in range(3)]
            + [b[i] + 0.5 * wb[i] for i in range(3)]
        )
    return [[out[c][i] for c in range(dof)] for i in range(6)]


def task_rows(
    model: Any,
    specs: Sequence[TargetSpec],
    columns: Sequence[int],
    parameters: jax.Array,
    q: jax.Array,
) -> tuple[list[jax.Array], list[jax.Array], jax.Array, tuple[gs.SE3, ...]]:
    """The targets' weighted residuals and the rows of their Jacobian at ``q`` ``(M, dof)``
    for targets ``parameters`` ``(M, n_targets, 7)``: residual components ``(M,)`` and
    ``dr/dq`` rows ``(len(columns), M)`` (the derivatives by the joints ``columns`` only), in
    target order; each target's ``(position, rotation)`` errors, shape ``(n_targets, 2, M)``,
    and each target link's pose (batch ``(M,)``).

    `task_jacobian` is applied to the link Jacobian's six rows at once: each entry of
    its one "column" is a whole row ``(len(columns), M)``, which the per-slot components
    ``(M,)`` broadcast against (about a quarter fewer XLA kernels than per-entry components).
    """
    residual, jacobian, errors, poses, _ = _rows(model, specs, columns, parameters, q, True)
    return residual, jacobian, jnp.stack(errors), poses


def task_linearization(
    model: Any,
    specs: Sequence[TargetSpec],
    columns: Sequence[int],
    parameters: jax.Array,
    q: jax.Array,
) -> tuple[jax.Array, tuple[Any, ...]]:
    """``dr/dq`` by the joints ``columns`` at ``q`` ``(M, nq)``, as one array ``(M, m,
    len(columns))``, and each target link's geometric Jacobian ``(M, 6, nv)`` (all joints)."""
    _, jacobian, _, _, links = _rows(model, specs, columns, parameters, q, False)
    return jnp.stack(jacobian).transpose(2, 0, 1), links


def _rows(
    model: Any,
    specs: Sequence[TargetSpec],
    columns: Sequence[int],
    parameters: jax.Array,
    q: jax.Array,
    with_errors: bool,
) -> tuple[list[jax.Array], list[jax.Array], list[Any], tuple[gs.SE3, ...], tuple[Any, ...]]:
    residual: list[jax.Array] = []
    jacobian: list[jax.Array] = []
    errors = []
    poses = []
    links = []
    index = np.asarray(columns, np.int64)
    for k, spec in enumerate(specs):
        pose, link_jacobian = pose_and_jacobian(model, q, spec.link)
        nv = link_jacobian.matrix.shape[-1]  # == q.shape[-1] unless q is not Rⁿ
        every = len(index) == nv and np.array_equal(index, np.arange(nv))
        achieved = pose.coordinates
        target = gs.SE3.from_parameters(parameters[:, k])
        r = _targets.residual(spec, achieved, target)
        r_components = [r[:, i] for i in range(r.shape[-1])]
        matrix = link_jacobian.matrix if every else link_jacobian.matrix[..., index]
        link_rows = [[row.T] for row in jnp.unstack(matrix, axis=-2)]
        rows = task_jacobian(spec, achieved, r_components, link_rows)
        residual.extend(spec.weight * r_i for r_i in r_components)
        jacobian.extend(spec.weight * row[0] for row in rows)
        if with_errors:
            p_error, r_error = _targets.errors(spec, achieved, target)
            errors.append(jnp.stack([p_error, r_error]))
        poses.append(achieved)
        links.append(link_jacobian.matrix)
    return residual, jacobian, errors, tuple(poses), tuple(links)


def target_tangent(
    specs: Sequence[TargetSpec], poses: Sequence[gs.SE3], parameters: jax.Array, dp: jax.Array
) -> jax.Array:
    """``(∂r/∂p) dp`` ``(M, m)``: the change of the weighted residual when the targets'
    parameters ``(M, n_targets, 7)`` move by ``dp`` and the link poses ``poses`` stay."""

    def residual(p: jax.Array) -> jax.Array:
        parts = []
        for k, spec in enumerate(specs):
            target = gs.SE3.from_parameters(p[:, k])
            parts.append(spec.weight * _targets.residual(spec, poses[k], target))
        return jnp.concatenate(parts, axis=-1)

    return jax.jvp(residual, (parameters,), (dp,))[1]


def pose_tangents(
    poses: Sequence[gs.SE3], link_jacobians: Sequence[Any], dq: jax.Array
) -> tuple[gs.SE3, ...]:
    """The tangents (as ``SE3`` pytrees of parameter tangents) of the link poses ``poses``
    ``(M,)`` when the joints move by ``dq`` ``(M, dof)``: ``dt = J_v dq`` and ``dw = ½ (0, ω)
    ⊗ w`` with ``ω = J_ω dq`` (base-frame angular velocity)."""
    tangents = []
    for pose, jacobian in zip(poses, link_jacobians, strict=True):
        twist = jnp.einsum("mij,mj->mi", jacobian, dq)
        v, w = twist[:, :3], twist[:, 3:]
        qw, qx, qy, qz = pose.wxyz_components
        vector = jnp.stack([qx, qy, qz], axis=-1)
        scalar = -0.5 * jnp.sum(w * vector, axis=-1)
        axis = 0.5 * (qw[:, None] * w + jnp.cross(w, vector))
        padding = jnp.zeros((v.shape[0], gs.SE3.storage_dim - gs.SE3.parameters_dim), v.dtype)
        leaf = jnp.concatenate([scalar[:, None], axis, v, padding], axis=-1)
        tangents.append(jax.tree_util.tree_unflatten(jax.tree_util.tree_structure(pose), [leaf]))
    return tuple(tangents)


def residual_size(specs: Sequence[TargetSpec]) -> int:
    """Rows of the stacked residual of ``specs``."""
    return sum(_targets.RESIDUAL_SIZE[spec.kind] for spec in specs)
