"""Rigid-body dynamics of trees and chains: RNEA, CRBA, ABA and the centroidal quantities.

The passes are Featherstone's (*Rigid Body Dynamics Algorithms*, 2008: RNEA table 5.1, CRBA
6.2, ABA 7.1), written in the **base frame** (pinocchio's "world" convention): every spatial
vector is taken at the base origin and expressed in the base frame, so a motion vector is
``(v, ω)`` (``v``: the velocity of the body point that coincides with the base origin) and a
force vector ``(f, τ)`` (``τ`` about the base origin). Then velocities and accelerations add
from parent to child without transforms and forces add from child to parent without
transforms; only the joint axes ``S`` (the motion subspace) and the inertias are carried into
the base frame once, from the link poses.

The *bodies* are the moving joints' child links; each carries its own inertia and those of
the links welded to it by fixed joints (as pinocchio appends them). The base and the links
welded to it do not move and take no part (pinocchio's universe body).

Vectorised over the tree **level by level**: the bodies of one depth form one array per
component, shaped ``(bodies at that depth, N)`` for a flattened batch of ``N``
configurations (a CasADi column ``(bodies, 1)`` for a symbolic ``q``: the same formulas), so
a pass costs a few fused kernels per depth, whatever the number of links. A joint enters
only through its motion subspace ``S`` (constant in its child frame) and its local transform
``T_parent_child(v) = (A + B sin v + C cos v, t0 + v d)``: revolute and continuous joints
(``B, C`` from the axis, ``d = 0``) and prismatic ones (``B = C = 0``) share one formula.

Mimic joints are bodies whose joint value is ``multiplier * q[master] + offset``: their rate
is ``multiplier * qdot[master]`` and their torque adds, times the multiplier, into the
master's (the mass matrix as ``Gᵀ M G``). ABA has no recursion for such coupled joints:
with mimic joints [`forward_dynamics`][] solves ``M qddot = tau - b`` by Cholesky.
"""

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import computed_once, is_casadi
from geosem_jax._errors import report
from geosem_jax._inertia import inertia_from_urdf
from geosem_jax._labels import validate_label
from geosem_jax._numerics import sum_of_products as _sp
from geosem_jax._relations import Momentum, Position, Relation, SpatialInertia, Wrench
from geosem_jax._semantics import (
    MomentumCoordinatesSemantics,
    PositionCoordinatesSemantics,
    SpatialInertiaCoordinatesSemantics,
)
from geosem_jax._spatial import components_ad as motion_cross
from geosem_jax._spatial import components_ad_star as force_cross
from geosem_jax._vector import cross as _cross
from geosem_jax.kinematics._kernels import cos_sin
from geosem_jax.kinematics._model import Model

__all__ = ["GRAVITY", "Dynamics", "DynamicsModel"]

GRAVITY = (0.0, 0.0, -9.81)
"""The default gravity, in the base frame (m/s²)."""

Comps = tuple[Any, ...]


# --------------------------------------------------------------------------- small algebra
# Components are arrays of one shape, CasADi columns or Python floats (folded by ``_sp``).


def _dot(a: Comps, b: Comps) -> Any:
    return _sp(*((x, y) for x, y in zip(a, b, strict=True)))


def _add(a: Comps, b: Comps) -> Comps:
    return tuple(_sp((x,), (y,)) for x, y in zip(a, b, strict=True))


def _sub(a: Comps, b: Comps) -> Comps:
    return tuple(_sp((x,), (-1.0, y)) for x, y in zip(a, b, strict=True))


def _scale(s: Any, a: Comps) -> Comps:
    return tuple(_sp((s, x)) for x in a)


def _matvec(r: Comps, v: Comps) -> Comps:
    """``R v`` for ``R`` as 9 row-major components."""
    return tuple(
        _sp((r[3 * i], v[0]), (r[3 * i + 1], v[1]), (r[3 * i + 2], v[2])) for i in range(3)
    )


def _matmul(a: Comps, b: Comps) -> Comps:
    return tuple(
        _sp(*((a[3 * i + k], b[3 * k + j]) for k in range(3))) for i in range(3) for j in range(3)
    )


def _inertia_rows(c: Comps) -> tuple[Comps, Comps, Comps]:
    ixx, ixy, iyy, ixz, iyz, izz = c[4:]
    return ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))


def inertia_times(c: Comps, xi: Comps) -> Comps:
    """``(m v + ω × h, I ω + h × v)``: the 10-parameter inertia ``c`` times a motion."""
    m, h = c[0], c[1:4]
    v, w = xi[:3], xi[3:]
    rows = _inertia_rows(c)
    linear = _add(_scale(m, v), _cross(w, h))
    angular = _add(tuple(_dot(row, w) for row in rows), _cross(h, v))
    return linear + angular


def inertia_to_world(c: Comps, r: Comps, p: Comps) -> Comps:
    """A body-frame inertia about the body origin, moved to the base origin in the base
    frame for the body pose ``(R, p)``: ``h' = R h + m p``; ``I' = R I Rᵀ`` about ``p``,
    then the parallel-axis shift to the origin (see ``_inertia.inertia_at`` with ``-p``)."""
    m, h = c[0], c[1:4]
    rows = _inertia_rows(c)
    rh = _matvec(r, h)
    ri = [
        [_sp(*((r[3 * i + a], rows[a][k]) for a in range(3))) for k in range(3)] for i in range(3)
    ]
    rir = {
        (i, j): _sp(*((ri[i][k], r[3 * j + k]) for k in range(3)))
        for i, j in ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))
    }
    # shift by -p: I += (m|p|² + 2 h·p) 1 - h pᵀ - p hᵀ - m p pᵀ, h += m p
    mp = _scale(m, p)
    diagonal = _sp(*((mp[k], p[k]) for k in range(3)), *((2.0, rh[k], p[k]) for k in range(3)))

    def entry(i: int, j: int) -> Any:
        value = _sp((rir[i, j],), (-1.0, rh[i], p[j]), (-1.0, p[i], rh[j]), (-1.0, mp[i], p[j]))
        return _sp((value,), (diagonal,)) if i == j else value

    return (
        m,
        *_add(rh, mp),
        entry(0, 0),
        entry(0, 1),
        entry(1, 1),
        entry(0, 2),
        entry(1, 2),
        entry(2, 2),
    )


# 6x6 symmetric matrices (articulated inertias) as their 21 upper-triangle components
_SYM = [(i, j) for i in range(6) for j in range(i, 6)]
_SYM_INDEX = {
    **{(i, j): k for k, (i, j) in enumerate(_SYM)},
    **{(j, i): k for k, (i, j) in enumerate(_SYM)},
}


def _sym_from_inertia(c: Comps) -> Comps:
    """The 21 components of ``[[m 1, -[h]×], [[h]×, I]]``."""
    m, (hx, hy, hz) = c[0], c[1:4]
    rows = _inertia_rows(c)
    full = [[0.0] * 6 for _ in range(6)]
    for i in range(3):
        full[i][i] = m
        for j in range(3):
            full[3 + i][3 + j] = rows[i][j]
    hat = ((0.0, _sp((-1.0, hz)), hy), (hz, 0.0, _sp((-1.0, hx))), (_sp((-1.0, hy)), hx, 0.0))
    for i in range(3):
        for j in range(3):
            full[3 + i][j] = hat[i][j]
            full[j][3 + i] = hat[i][j]  # -[h]× = [h]×ᵀ
    return tuple(full[i][j] for i, j in _SYM)


def _sym_times(a: Comps, x: Comps) -> Comps:
    return tuple(_sp(*((a[_SYM_INDEX[i, j]], x[j]) for j in range(6))) for i in range(6))


# --------------------------------------------------------------------------- array adapter

_MAX_RUNS = 4
"""Static row selections of up to this many consecutive runs are slices (fused into their
consumers), longer ones one gather."""


class _Ops:
    """What the passes need of arrays beyond arithmetic: constants, gathers, concatenation.

    JAX: components ``(n, N)``; CasADi: columns ``(n, 1)``.
    """

    def __init__(self, casadi: bool, dtype: Any) -> None:
        self.casadi = casadi
        self.dtype = dtype
        if casadi:
            import casadi as ca

            self._ca = ca

    def const(self, values: np.ndarray) -> Any:
        """A per-body constant column; a Python float when all bodies share the value."""
        values = np.asarray(values, np.float64)
        if values.size and np.all(values == values.flat[0]):
            return float(values.flat[0])
        if self.casadi:
            return self._ca.DM(values.reshape(-1, 1))
        return jnp.asarray(values.reshape(-1, 1), self.dtype)

    def take(self, x: Any, index: np.ndarray, n_from: int) -> Any:
        """Rows ``index`` of ``x`` (a float stays a float)."""
        if isinstance(x, float):
            return x
        if len(index) == n_from and np.array_equal(index, np.arange(n_from)):
            return x
        if self.casadi:
            return x[[int(i) for i in index], 0]
        # static rows: slices of the consecutive runs, concatenated (no gather kernel)
        runs: list[tuple[int, int]] = []
        for i in (int(i) for i in index):
            if runs and runs[-1][1] == i:
                runs[-1] = (runs[-1][0], i + 1)
            else:
                runs.append((i, i + 1))
        if len(runs) > _MAX_RUNS:  # a scattered map: one gather kernel
            return x.at[np.asarray(index)].get(mode="promise_in_bounds")
        parts = [x[a:b] for a, b in runs]
        return parts[0] if len(parts) == 1 else jnp.concatenate(parts)

    def pad(self, x: Any, n: int) -> Any:
        """``x`` (``n`` rows) with a zero row appended."""
        if self.casadi:
            return self._ca.vertcat(x, self._ca.DM.zeros(1, 1))
        return jnp.concatenate([x, jnp.zeros((1, *x.shape[1:]), x.dtype)])

    def full(self, x: Any, n: int, width: Any) -> Any:
        """``x`` as an ``(n, N)`` array (a float broadcast)."""
        if self.casadi:
            if isinstance(x, float):
                return self._ca.DM.ones(n, 1) * x
            return x if x.shape[0] == n else self._ca.repmat(x, n, 1)
        return jnp.broadcast_to(jnp.asarray(x, self.dtype), (n, width))

    def concat(self, parts: Sequence[Any]) -> Any:
        if self.casadi:
            return self._ca.vertcat(*parts)
        return jnp.concatenate(parts)

    def once(self, comps: Comps) -> Comps:
        """The components evaluated once, by one kernel (JAX; see ``_backend.computed_once``:
        XLA:CPU would otherwise recompute each level's values inside every consumer down the
        tree). Python floats stay constants."""
        if self.casadi:
            return comps
        arrays = [c for c in comps if not isinstance(c, float)]
        if not arrays:
            return comps
        done = iter(computed_once(jnp.stack(jnp.broadcast_arrays(*arrays))))
        return tuple(c if isinstance(c, float) else next(done) for c in comps)

    def sin_cos(self, x: Any) -> tuple[Any, Any]:
        if self.casadi:
            return self._ca.sin(x), self._ca.cos(x)
        cos, sin = cos_sin(x)
        return sin, cos


# --------------------------------------------------------------------------- the static model


class _Level:
    """The bodies of one depth and their constants (NumPy, float64)."""

    def __init__(self, bodies: list[int], parent_pos: np.ndarray, n_parent_level: int) -> None:
        self.bodies = bodies
        self.n = len(bodies)
        self.parent = parent_pos  # position of each body's parent in the previous level
        self.n_parent_level = n_parent_level
        # children in the next level (filled by DynamicsModel)
        self.child_index: np.ndarray = np.zeros((self.n, 0), np.int64)
        self.child_count: np.ndarray = np.zeros(self.n, np.int64)
        self.n_next = 0


class DynamicsModel:
    """The bodies of a `Model`, by depth, with their joint and inertia
    constants; built once per tree or chain."""

    def __init__(self, model: Model) -> None:
        self.model = model
        steps = model.steps
        urdf = model.urdf
        moving = [i for i, step in enumerate(steps) if step.kind.moves]
        for i in moving:
            if not steps[i].kind.scalar:
                raise ValueError(
                    f"joint {steps[i].joint!r} is a {steps[i].kind.name!r} joint: the dynamics "
                    "algorithms take 1-dof joints only so far (kinematics, Jacobians, "
                    "velocities and the configuration space take every joint type)"
                )
        body_of_step = {step_index: k for k, step_index in enumerate(moving)}
        self.nb = nb = len(moving)
        self.dof = model.dof
        self.joint_of_body = [steps[i].joint for i in moving]
        self.link_of_body = [steps[i].link for i in moving]
        parent = np.array([body_of_step.get(steps[i].anchor, -1) for i in moving], np.int64)
        self.parent = parent
        self.column = np.array([steps[i].column for i in moving], np.int64)
        self.multiplier = np.array([steps[i].multiplier for i in moving], np.float64)
        self.offset = np.array([steps[i].offset for i in moving], np.float64)
        self.has_mimic = bool(model.mimic)

        # inertias: each link's own, about its origin in its frame; then welded links folded
        # into their moving anchor (the base's are kept apart: they do not move)
        def own(link: str) -> np.ndarray:
            inertial = urdf.inertial(link)
            if inertial is None:
                return np.zeros(10)
            return np.array(
                inertia_from_urdf(
                    inertial.mass, inertial.origin_xyz, inertial.origin_rpy, inertial.inertia
                )
            )

        self.link_inertia = {link: own(link) for link in model.links}
        inertia = np.array([self.link_inertia[steps[i].link] for i in moving]).reshape(nb, 10)
        self.base_inertia = self.link_inertia[model.base].copy()
        self.link_body: dict[str, int] = {model.base: -1}  # link -> body (-1: the base)
        self.link_offset: dict[str, tuple[np.ndarray, np.ndarray]] = {
            model.base: (np.eye(3), np.zeros(3))
        }
        for i, step in enumerate(steps):
            if step.kind.moves:
                self.link_body[step.link] = body_of_step[i]
                self.link_offset[step.link] = (np.eye(3), np.zeros(3))
                continue
            folded = step.folded
            rotation = _quat_matrix(folded.a)
            translation = np.array(folded.t0, np.float64)
            anchor = body_of_step.get(step.anchor, -1)
            self.link_body[step.link] = anchor
            self.link_offset[step.link] = (rotation, translation)
            moved = np.array(
                _numpy_inertia_to_parent(self.link_inertia[step.link], rotation, translation)
            )
            if anchor < 0:
                self.base_inertia = self.base_inertia + moved
            else:
                inertia[anchor] += moved
        self.inertia = inertia

        # joint constants in the child frame: T(v) = (A + B sin v + C cos v, t0 + v d); S
        a = np.zeros((nb, 9))
        b = np.zeros((nb, 9))
        c = np.zeros((nb, 9))
        t0 = np.zeros((nb, 3))
        d = np.zeros((nb, 3))
        s = np.zeros((nb, 6))
        self.angular = np.zeros(nb, bool)
        for k, i in enumerate(moving):
            step = steps[i]
            folded = step.folded
            axis = np.array(folded.axis, np.float64)
            # the rotation in front of the motion, pre = a (the folded constant at v = 0)
            pre = _quat_matrix(folded.a)
            t0[k] = folded.t0
            if step.kind.angular:
                self.angular[k] = True
                hat = _hat(axis)
                a[k] = (pre @ (np.eye(3) + hat @ hat)).ravel()
                b[k] = (pre @ hat).ravel()
                c[k] = (-pre @ hat @ hat).ravel()
                s[k, 3:] = axis
            else:
                a[k] = pre.ravel()
                d[k] = pre @ axis
                s[k, :3] = axis
        self.a, self.b, self.c, self.t0, self.d, self.s = a, b, c, t0, d, s

        # levels: depth 1 = the children of the base; within a level, by parent position
        depth = np.zeros(nb, np.int64)
        for k in range(nb):
            depth[k] = 1 if parent[k] < 0 else depth[parent[k]] + 1
        self.depth = depth
        levels: list[_Level] = []
        position = np.zeros(nb, np.int64)
        previous: list[int] = [-1]
        max_depth = int(depth.max()) if nb else 0
        for level_depth in range(1, max_depth + 1):
            members = [k for k in range(nb) if depth[k] == level_depth]
            prev_pos = {body: j for j, body in enumerate(previous)}
            members.sort(key=lambda k: (prev_pos[int(parent[k])], k))
            for j, k in enumerate(members):
                position[k] = j
            level = _Level(
                members,
                np.array([prev_pos[int(parent[k])] for k in members], np.int64),
                len(previous),
            )
            levels.append(level)
            previous = members
        for upper, lower in zip(levels, levels[1:], strict=False):
            counts = np.bincount(lower.parent, minlength=upper.n)
            width = int(counts.max()) if lower.n else 0
            index = np.full((upper.n, width), lower.n, np.int64)
            fill = np.zeros(upper.n, np.int64)
            for j, p in enumerate(lower.parent):
                index[p, fill[p]] = j
                fill[p] += 1
            upper.child_index, upper.child_count, upper.n_next = index, counts, lower.n
        self.levels = levels
        self.position = position
        # the level order: bodies concatenated level by level
        self.order = np.array([k for level in levels for k in level.bodies], np.int64)
        self.rank = np.empty(nb, np.int64)
        self.rank[self.order] = np.arange(nb)

        # dof assembly of body torques (mimic joints add, times the multiplier)
        self.torque_index, self.torque_weight = _assembly(
            [
                [
                    (int(self.rank[k]), float(self.multiplier[k]))
                    for k in range(nb)
                    if self.column[k] == i
                ]
                for i in range(self.dof)
            ],
            nb,
        )
        # mass matrix pairs (i, j): j an ancestor of i or i itself; M_ij = (Ic_i S_i)·S_j
        pairs: list[tuple[int, int]] = []
        for k in range(nb):
            j = k
            while j >= 0:
                pairs.append((k, j))
                j = int(parent[j])
        self.pair_i = np.array([self.rank[i] for i, _ in pairs], np.int64)
        self.pair_j = np.array([self.rank[j] for _, j in pairs], np.int64)
        entries: list[list[tuple[int, float]]] = [[] for _ in range(self.dof * self.dof)]
        for n, (i, j) in enumerate(pairs):
            ci, cj = int(self.column[i]), int(self.column[j])
            w = float(self.multiplier[i] * self.multiplier[j])
            entries[ci * self.dof + cj].append((n, w))
            if i != j:
                entries[cj * self.dof + ci].append((n, w))
        self.mass_index, self.mass_weight = _assembly(entries, len(pairs))
        self.total_mass = float(self.inertia[:, 0].sum()) if nb else 0.0

    # -- inputs ---------------------------------------------------------------------------
    def columns(self, ops: _Ops, x: Any, level: _Level, scale: bool = True) -> Any:
        """The joint values (``scale``: ``m q + o``) or rates (``m qdot``) of a level's
        bodies from a ``(dof, N)`` array ``x``."""
        cols = self.column[level.bodies]
        picked = ops.take(x, cols, self.dof)
        mult = ops.const(self.multiplier[level.bodies])
        if not scale:
            return _sp((mult, picked))
        return _sp((mult, picked), (ops.const(self.offset[level.bodies]),))

    # -- the forward kinematics pass -----------------------------------------------------
    def kinematics(self, ops: _Ops, qt: Any) -> list[dict[str, Comps]]:
        """Per level: the world rotation ``R`` (9), origin ``p`` (3) and axis ``S`` (6)."""
        out: list[dict[str, Comps]] = []
        parent_r: Comps = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        parent_p: Comps = (0.0, 0.0, 0.0)
        n_parent = 1
        for level in self.levels:
            bodies = level.bodies
            value = self.columns(ops, qt, level)
            b = [ops.const(self.b[bodies, k]) for k in range(9)]
            c = [ops.const(self.c[bodies, k]) for k in range(9)]
            if any(not (isinstance(x, float) and x == 0.0) for x in (*b, *c)):
                sin, cos = ops.sin_cos(value)
            else:
                sin = cos = 0.0
            local_r = tuple(
                _sp((ops.const(self.a[bodies, k]),), (b[k], sin), (c[k], cos)) for k in range(9)
            )
            local_p = tuple(
                _sp((ops.const(self.t0[bodies, k]),), (ops.const(self.d[bodies, k]), value))
                for k in range(3)
            )
            pr = tuple(ops.take(x, level.parent, n_parent) for x in parent_r)
            pp = tuple(ops.take(x, level.parent, n_parent) for x in parent_p)
            r = _matmul(pr, local_r)
            p = _add(pp, _matvec(pr, local_p))
            s_lin = tuple(ops.const(self.s[bodies, k]) for k in range(3))
            s_ang = tuple(ops.const(self.s[bodies, 3 + k]) for k in range(3))
            r, p = self._split(ops.once(r + p), 9)
            w = _matvec(r, s_ang)
            axis = ops.once(_add(_matvec(r, s_lin), _cross(p, w)) + w)
            out.append({"R": r, "p": p, "S": axis})
            parent_r, parent_p, n_parent = r, p, level.n
        return out

    @staticmethod
    def _split(comps: Comps, at: int) -> tuple[Comps, Comps]:
        return comps[:at], comps[at:]

    def world_inertias(self, ops: _Ops, frames: list[dict[str, Comps]]) -> list[Comps]:
        """Per level: each body's inertia about the base origin, in the base frame."""
        out = []
        for level, frame in zip(self.levels, frames, strict=True):
            local = tuple(ops.const(self.inertia[level.bodies, k]) for k in range(10))
            out.append(ops.once(inertia_to_world(local, frame["R"], frame["p"])))
        return out

    def child_sum(self, ops: _Ops, x: Any, level: _Level) -> Any:
        """For each body of ``level``, the sum of ``x`` over its children (``x``: a component
        of the next level)."""
        if isinstance(x, float):
            return ops.const(x * level.child_count.astype(np.float64))
        index = level.child_index
        width = index.shape[1]
        if (
            width == 1
            and np.array_equal(index[:, 0], np.arange(level.n))
            and level.n == level.n_next
        ):
            return x
        padded = ops.pad(x, level.n_next)
        total: Any = None
        for k in range(width):
            part = ops.take(padded, index[:, k], level.n_next + 1)
            total = part if total is None else total + part
        return total

    def body_stack(self, ops: _Ops, per_level: list[Any], width: Any) -> Any:
        """One component of every body, concatenated in level order ``(nb, N)``."""
        return ops.concat(
            [ops.full(x, level.n, width) for x, level in zip(per_level, self.levels, strict=True)]
        )

    def assemble(
        self, ops: _Ops, values: Any, index: np.ndarray, weight: np.ndarray, n: int
    ) -> Any:
        """``out[r] = sum_k weight[r, k] * values[index[r, k]]`` (``index == n``: zero)."""
        padded = ops.pad(values, n)
        total: Any = None
        for k in range(index.shape[1]):
            part = ops.take(padded, index[:, k], n + 1)
            w = weight[:, k]
            if not np.all(w == 1.0):
                part = ops.const(w) * part if not np.all(w == 0.0) else None
            if part is not None:
                total = part if total is None else total + part
        return total

    # -- RNEA -----------------------------------------------------------------------------
    def rnea(
        self,
        ops: _Ops,
        qt: Any,
        qdt: Any | None,
        qddt: Any | None,
        gravity: Comps,
        fext: Mapping[int, Comps],
        width: Any,
    ) -> Any:
        """Joint torques ``(dof, N)`` (``None`` rates are zero)."""
        frames = self.kinematics(ops, qt)
        inertias = self.world_inertias(ops, frames)
        forces: list[Comps] = []
        parent_v: Comps = (0.0,) * 6
        parent_a: Comps = (-gravity[0], -gravity[1], -gravity[2], 0.0, 0.0, 0.0)
        n_parent = 1
        for level, frame, inertia in zip(self.levels, frames, inertias, strict=True):
            s = frame["S"]
            pv = tuple(ops.take(x, level.parent, n_parent) for x in parent_v)
            pa = tuple(ops.take(x, level.parent, n_parent) for x in parent_a)
            if qdt is not None:
                rate = self.columns(ops, qdt, level, scale=False)
                joint_v = _scale(rate, s)
                v = _add(pv, joint_v)
                a = _add(pa, motion_cross(v, joint_v))
            else:
                v, a = pv, pa
            if qddt is not None:
                a = _add(a, _scale(self.columns(ops, qddt, level, scale=False), s))
            f = inertia_times(inertia, a)
            if qdt is not None:
                f = _add(f, force_cross(v, inertia_times(inertia, v)))
            f = _sub(f, self._level_external(ops, fext, level, width))
            if qdt is None:
                a, f = self._split(ops.once(a + f), 6)
            else:
                v, a, f = _three(ops.once(v + a + f))
            forces.append(f)
            parent_v, parent_a, n_parent = v, a, level.n
        torques = self._backward_torques(ops, frames, forces)
        return self.assemble(
            ops,
            self.body_stack(ops, torques, width),
            self.torque_index,
            self.torque_weight,
            self.nb,
        )

    def _level_external(
        self, ops: _Ops, fext: Mapping[int, Comps], level: _Level, width: Any
    ) -> Comps:
        members = [k for k in level.bodies if k in fext]
        if not members:
            return (0.0,) * 6
        out = []
        for i in range(6):
            rows = [fext[k][i] if k in fext else 0.0 for k in level.bodies]
            out.append(ops.concat([ops.full(r, 1, width) for r in rows]))
        return tuple(out)

    def _backward_torques(
        self, ops: _Ops, frames: list[dict[str, Comps]], forces: list[Comps]
    ) -> list[Any]:
        torques: list[Any] = [None] * len(self.levels)
        below: Comps | None = None
        for d in range(len(self.levels) - 1, -1, -1):
            level = self.levels[d]
            f = forces[d]
            if below is not None:
                f = ops.once(_add(f, tuple(self.child_sum(ops, x, level) for x in below)))
            torques[d] = _dot(frames[d]["S"], f)
            below = f
        return torques

    # -- CRBA -----------------------------------------------------------------------------
    def composite(self, ops: _Ops, frames: list[dict[str, Comps]]) -> list[Comps]:
        """Per level: the composite inertia of each body's subtree (base origin, base frame)."""
        inertias = self.world_inertias(ops, frames)
        out: list[Comps] = [()] * len(self.levels)
        below: Comps | None = None
        for d in range(len(self.levels) - 1, -1, -1):
            level = self.levels[d]
            c = inertias[d]
            if below is not None:
                c = ops.once(_add(c, tuple(self.child_sum(ops, x, level) for x in below)))
            out[d] = c
            below = c
        return out

    def momenta_columns(
        self, ops: _Ops, qt: Any, width: Any
    ) -> tuple[list[dict[str, Comps]], list[Comps]]:
        """Per level, ``Y = Ic S`` (the momentum of the subtree for a unit joint rate)."""
        frames = self.kinematics(ops, qt)
        composite = self.composite(ops, frames)
        ys = [
            ops.once(inertia_times(c, frame["S"]))
            for c, frame in zip(composite, frames, strict=True)
        ]
        return frames, ys

    def crba(self, ops: _Ops, qt: Any, width: Any) -> Any:
        """The mass matrix, flattened row-major ``(dof * dof, N)``."""
        frames, ys = self.momenta_columns(ops, qt, width)
        y = [self.body_stack(ops, [y[i] for y in ys], width) for i in range(6)]
        s = [self.body_stack(ops, [f["S"][i] for f in frames], width) for i in range(6)]
        npairs = len(self.pair_i)
        values = _dot(
            tuple(ops.take(x, self.pair_i, self.nb) for x in y),
            tuple(ops.take(x, self.pair_j, self.nb) for x in s),
        )
        return self.assemble(ops, values, self.mass_index, self.mass_weight, npairs)

    # -- ABA ------------------------------------------------------------------------------
    def aba(
        self,
        ops: _Ops,
        qt: Any,
        qdt: Any,
        taut: Any,
        gravity: Comps,
        fext: Mapping[int, Comps],
        width: Any,
    ) -> Any:
        """Joint accelerations ``(dof, N)`` (no mimic joints)."""
        frames = self.kinematics(ops, qt)
        inertias = self.world_inertias(ops, frames)
        n_levels = len(self.levels)
        bias: list[Comps] = []
        art: list[Comps] = []
        pa: list[Comps] = []
        parent_v: Comps = (0.0,) * 6
        n_parent = 1
        for level, frame, inertia in zip(self.levels, frames, inertias, strict=True):
            s = frame["S"]
            pv = tuple(ops.take(x, level.parent, n_parent) for x in parent_v)
            joint_v = _scale(self.columns(ops, qdt, level, scale=False), s)
            v = _add(pv, joint_v)
            p = force_cross(v, inertia_times(inertia, v))
            p = _sub(p, self._level_external(ops, fext, level, width))
            v, c, p = _three(ops.once(v + motion_cross(v, joint_v) + p))
            bias.append(c)
            art.append(_sym_from_inertia(inertia))
            pa.append(p)
            parent_v, n_parent = v, level.n
        u_vec: list[Comps] = [()] * n_levels
        d_inv: list[Any] = [None] * n_levels
        u_scalar: list[Any] = [None] * n_levels
        below_ia: Comps | None = None
        below_pa: Comps | None = None
        for d in range(n_levels - 1, -1, -1):
            level = self.levels[d]
            ia, p = art[d], pa[d]
            if below_ia is not None and below_pa is not None:
                ia = _add(ia, tuple(self.child_sum(ops, x, level) for x in below_ia))
                p = _add(p, tuple(self.child_sum(ops, x, level) for x in below_pa))
            s = frames[d]["S"]
            u = _sym_times(ia, s)
            dinv = 1.0 / _dot(s, u)
            tau = ops.take(taut, self.column[level.bodies], self.dof)
            us = _sp((tau,), (-1.0, _dot(s, p)))
            done = ops.once((*ia, *p, *u, dinv, us))
            ia, p, u, (dinv, us) = done[:21], done[21:27], done[27:33], done[33:]
            u_vec[d], d_inv[d], u_scalar[d] = u, dinv, us
            if d == 0:
                break
            # Ia = IA - U Uᵀ / D; pa = pA + Ia c + U u / D
            ud = _scale(dinv, u)
            ia_art = tuple(_sp((ia[k],), (-1.0, ud[i], u[j])) for k, (i, j) in enumerate(_SYM))
            below_ia = ia_art
            below_pa = _add(_add(p, _sym_times(ia_art, bias[d])), _scale(_sp((us, dinv)), u))
        qdd: list[Any] = []
        parent_a: Comps = (-gravity[0], -gravity[1], -gravity[2], 0.0, 0.0, 0.0)
        n_parent = 1
        for d, level in enumerate(self.levels):
            a = _add(tuple(ops.take(x, level.parent, n_parent) for x in parent_a), bias[d])
            acc = _sp((_sp((u_scalar[d],), (-1.0, _dot(u_vec[d], a))), d_inv[d]))
            done = ops.once((acc, *_add(a, _scale(acc, frames[d]["S"]))))
            qdd.append(done[0])
            parent_a, n_parent = done[1:], level.n
        return self.assemble(
            ops, self.body_stack(ops, qdd, width), self.torque_index, self.torque_weight, self.nb
        )

    # -- centre of mass and momentum ----------------------------------------------------
    def first_moment(self, ops: _Ops, qt: Any, width: Any) -> Comps:
        """``sum_b h_b`` (world first moment, 3 components of shape ``(N,)``)."""
        frames = self.kinematics(ops, qt)
        inertias = self.world_inertias(ops, frames)
        return tuple(
            _total(ops, [self_i[1 + k] for self_i in inertias], self.levels, width)
            for k in range(3)
        )

    def momentum(self, ops: _Ops, qt: Any, qdt: Any, width: Any) -> tuple[Comps, Comps]:
        """The total momentum at the base origin (6) and the first moment (3), ``(N,)``."""
        frames = self.kinematics(ops, qt)
        inertias = self.world_inertias(ops, frames)
        parts: list[Comps] = []
        parent_v: Comps = (0.0,) * 6
        n_parent = 1
        for level, frame, inertia in zip(self.levels, frames, inertias, strict=True):
            pv = tuple(ops.take(x, level.parent, n_parent) for x in parent_v)
            v = _add(pv, _scale(self.columns(ops, qdt, level, scale=False), frame["S"]))
            v = ops.once(v)
            parts.append(inertia_times(inertia, v))
            parent_v, n_parent = v, level.n
        h = tuple(_total(ops, [p[k] for p in parts], self.levels, width) for k in range(6))
        first = tuple(
            _total(ops, [i[1 + k] for i in inertias], self.levels, width) for k in range(3)
        )
        return h, first


def _three(comps: Comps) -> tuple[Comps, Comps, Comps]:
    return comps[:6], comps[6:12], comps[12:18]


def _total(ops: _Ops, per_level: list[Any], levels: list[_Level], width: Any) -> Any:
    """The sum over every body of a component given per level."""
    total: Any = 0.0
    for x, level in zip(per_level, levels, strict=True):
        if isinstance(x, float):
            total = _sp((total,), (x * level.n,))
        elif ops.casadi:
            import casadi

            total = _sp((total,), (casadi.sum1(x),))
        else:
            total = _sp((total,), (jnp.sum(x, axis=0),))
    return total


def _assembly(entries: list[list[tuple[int, float]]], pad: int) -> tuple[np.ndarray, np.ndarray]:
    width = max((len(e) for e in entries), default=0)
    width = max(width, 1)
    index = np.full((len(entries), width), pad, np.int64)
    weight = np.zeros((len(entries), width))
    for r, entry in enumerate(entries):
        for k, (i, w) in enumerate(entry):
            index[r, k] = i
            weight[r, k] = w
    return index, weight


def _quat_matrix(q: Sequence[float]) -> np.ndarray:
    w, x, y, z = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _hat(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _numpy_inertia_to_parent(c: np.ndarray, rotation: np.ndarray, translation: np.ndarray) -> Comps:
    r = tuple(float(x) for x in rotation.ravel())
    p = tuple(float(x) for x in translation)
    return tuple(float(x) for x in inertia_to_world(tuple(float(x) for x in c), r, p))


# --------------------------------------------------------------------------- the public methods


class Dynamics:
    """The dynamics methods of trees and chains (mixed into their common view class).

    Joint vectors have shape ``(*batch, dof)`` (``q``, ``qdot``, ``qddot``, ``tau``; their
    batch shapes broadcast), or are CasADi ``dof x 1`` vectors (the results are then CasADi
    expressions from the same formulas). Everything is in the base frame; gravity defaults
    to ``(0, 0, -9.81)`` there.
    """

    __slots__ = ()

    # provided by the view
    _model: Model
    _labels: dict[str, tuple[str, str]]

    if TYPE_CHECKING:

        @property
        def base(self) -> str: ...
        @property
        def name(self) -> str: ...
        @property
        def dof(self) -> int: ...
        @property
        def joint_names(self) -> tuple[str, ...]: ...
        def _link(self, link: str | None) -> str: ...
        def pose(self, q: Any, link: str) -> Any: ...

    # -- model ------------------------------------------------------------------------------
    def _dynamics(self) -> DynamicsModel:
        model = self._model
        cached = model.__dict__.get("_dynamics_model")
        if cached is None:
            cached = DynamicsModel(model)
            model.__dict__["_dynamics_model"] = cached
        return cached

    @property
    def total_mass(self) -> float:
        """The mass of the bodies the joints move (the base and the links welded to it
        excluded, as pinocchio's ``data.mass[0]``)."""
        return self._dynamics().total_mass

    def inertia(self, link: str) -> SpatialInertia:
        """The URDF ``<inertial>`` of ``link`` (zero if it has none) as a
        ``SpatialInertia(link|link,[link])``: about the link origin, in the link frame
        (labels: the link's frame and body labels), float64 NumPy values in the default
        float dtype."""
        link = self._link(link)
        frame, body = self._labels[link]
        values = self._dynamics().link_inertia[link]
        return SpatialInertia(
            SpatialInertiaCoordinatesSemantics(body, frame, frame),
            jnp.asarray(values, jnp.result_type(float)),
        )

    def _robot_label(self) -> str:
        try:
            return validate_label(self.name, "body")
        except ValueError:
            return "robot"

    # -- inputs -----------------------------------------------------------------------------
    def _inputs(
        self, q: Any, **rates: Any
    ) -> tuple[_Ops, Any, dict[str, Any], tuple[int, ...], Any]:
        """``(ops, qt, rates, batch, width)``: ``q`` and the named joint vectors as
        ``(dof, N)`` arrays (CasADi: columns), ``None`` kept."""
        ops_backend, _, batch, dtype = self._model.prepare(q)
        dof = self.dof
        if not ops_backend.is_jax:
            out = {}
            for name, value in rates.items():
                if value is not None:
                    value = _casadi_vector(value, dof, name, self.joint_names)
                out[name] = value
            return _Ops(True, None), q, out, (), None
        arrays: dict[str, Any] = {}
        for name, value in rates.items():
            if value is None:
                arrays[name] = None
                continue
            if is_casadi(value):
                raise TypeError(f"{name} is a CasADi value but q is not; give both as CasADi")
            value = jnp.asarray(value)
            if not jnp.issubdtype(value.dtype, jnp.floating):
                value = value.astype(dtype)
            if value.ndim < 1 or value.shape[-1] != dof:
                raise ValueError(
                    f"{name} must have shape (*batch, {dof}) for the {dof} joints "
                    f"{list(self.joint_names)}, got shape {value.shape}"
                )
            arrays[name] = value.astype(dtype)
        try:
            batch = tuple(
                np.broadcast_shapes(
                    batch, *(v.shape[:-1] for v in arrays.values() if v is not None)
                )
            )
        except ValueError:
            shapes = {name: v.shape for name, v in arrays.items() if v is not None}
            raise ValueError(
                f"the batch shapes of q {tuple(np.shape(q))} and {shapes} do not broadcast"
            ) from None
        width = int(np.prod(batch, dtype=np.int64))

        def flat(x: Any) -> Any:
            return jnp.broadcast_to(x, (*batch, dof)).reshape(width, dof).T

        q_array = jnp.asarray(q)
        if not jnp.issubdtype(q_array.dtype, jnp.floating) or q_array.dtype not in (
            jnp.float32,
            jnp.float64,
        ):
            q_array = q_array.astype(dtype)
        out = {name: None if v is None else flat(v) for name, v in arrays.items()}
        return _Ops(False, dtype), flat(q_array), out, batch, width

    def _gravity(self, ops: _Ops, gravity: Any, batch: tuple[int, ...], width: Any) -> Comps:
        if gravity is None:
            return GRAVITY
        base_frame = self._labels[self.base][0]
        if isinstance(gravity, Relation):
            if gravity.kind != "LinearAcceleration":
                raise TypeError(
                    f"gravity must be a gs.LinearAcceleration (or 3 numbers in the base frame), "
                    f"got a {type(gravity).__name__}"
                )
            frame = gravity.semantics.coordinate_frame
            reasons = (
                []
                if frame == base_frame
                else [
                    f"The coordinate frame [{frame}] of {gravity.semantics} has to be the base "
                    f"frame [{base_frame}] (use change_coordinate_frame)"
                ]
            )
            report(f"Gravity {gravity.semantics}", reasons, "CoordSemantic")
            gravity = gravity.coordinates
        if ops.casadi:
            if is_casadi(gravity):
                return tuple(gravity[i] for i in range(3))
            values = np.asarray(gravity, np.float64)
            if values.shape != (3,):
                raise ValueError(
                    f"gravity must be 3 numbers (base frame), got shape {values.shape}"
                )
            return tuple(float(v) for v in values)
        array = jnp.asarray(gravity, ops.dtype)
        if array.shape[-1:] != (3,):
            raise ValueError(
                f"gravity must have shape (*batch, 3) (base frame), got shape {array.shape}"
            )
        if array.ndim == 1 and not isinstance(array, jax.core.Tracer):
            values = np.asarray(array, np.float64)
            return tuple(float(v) for v in values)
        flat = jnp.broadcast_to(array, (*batch, 3)).reshape(width, 3)
        return tuple(flat[:, i][None] for i in range(3))

    def _external(
        self,
        ops: _Ops,
        q: Any,
        wrenches: Mapping[str, Any] | None,
        batch: tuple[int, ...],
        width: Any,
    ) -> dict[int, Comps]:
        """``{body: (f, τ) at the base origin in the base frame}`` of ``external_wrenches``,
        brought there by ``change_coordinate_frame`` and ``change_point``."""
        if not wrenches:
            return {}
        if not isinstance(wrenches, Mapping):
            raise TypeError(
                f"external_wrenches must map link names to gs.Wrench, got {type(wrenches).__name__}"
            )
        dyn = self._dynamics()
        base_frame, base_body = self._labels[self.base]
        frame_link = {frame: link for link, (frame, _) in self._labels.items()}
        out: dict[int, Comps] = {}
        for link, wrench in wrenches.items():
            link = self._link(link)
            if not isinstance(wrench, Wrench):
                raise TypeError(
                    f"external_wrenches[{link!r}] must be a gs.Wrench, got {type(wrench).__name__}"
                )
            frame, body = self._labels[link]
            sem = wrench.semantics
            reasons = []
            if sem.body != body:
                reasons.append(
                    f"The body of {sem} has to be the body {body} of link {link!r} (a wrench on "
                    f"another body acts on another link)"
                )
            for role in ("point", "coordinate_frame"):
                label = getattr(sem, role)
                if label not in frame_link:
                    reasons.append(
                        f"The {role.replace('_', ' ')} {label} of {sem} has to be a frame of the "
                        f"{self._what_name()} (one of {sorted(frame_link)}) to be brought to the "
                        f"base"
                    )
            report(f"External wrench {sem} on link {link!r}", reasons, "Semantic")
            if reasons:  # "warn"/"off": skip what cannot be computed
                continue
            orientation = self.pose(q, frame_link[sem.coordinate_frame]).orientation()
            in_base = wrench.change_coordinate_frame(orientation)
            origin = self.pose(q, frame_link[sem.point]).position()
            lever = Position(
                PositionCoordinatesSemantics(base_frame, sem.body, sem.point, sem.body, base_frame),
                -origin.coordinates,
            )
            at_base = in_base.change_point(lever)
            body_index = dyn.link_body[link]
            if body_index < 0:
                continue  # a wrench on the base (or a link welded to it) moves nothing
            c = at_base.coordinates
            if ops.casadi:
                comps = tuple(c[i] for i in range(6))
            else:
                flat = jnp.broadcast_to(c, (*batch, 6)).reshape(width, 6).astype(ops.dtype)
                comps = tuple(flat[:, i] for i in range(6))
            previous = out.get(body_index)
            out[body_index] = comps if previous is None else _add(previous, comps)
        return out

    def _what_name(self) -> str:
        return "model"

    def _out(self, ops: _Ops, x: Any, batch: tuple[int, ...], shape: tuple[int, ...]) -> Any:
        """``(prod(shape), N)`` -> ``(*batch, *shape)`` (CasADi: the column or matrix)."""
        if ops.casadi:
            import casadi

            if len(shape) == 2:
                return casadi.reshape(x, shape[1], shape[0]).T
            return x
        return jnp.moveaxis(x, 0, -1).reshape(*batch, *shape)

    def _zeros(self, q: Any, shape: tuple[int, ...]) -> Any:
        ops, _, batch, dtype = self._model.prepare(q)
        if not ops.is_jax:
            import casadi

            return casadi.SX.zeros(*shape) if len(shape) == 2 else casadi.SX.zeros(shape[0], 1)
        return jnp.zeros((*batch, *shape), dtype)

    # -- algorithms ---------------------------------------------------------------------
    def inverse_dynamics(
        self,
        q: Any,
        qdot: Any,
        qddot: Any,
        external_wrenches: Mapping[str, Wrench] | None = None,
        gravity: Any = None,
    ) -> Any:
        """The joint torques ``tau = M(q) qddot + b(q, qdot) - sum_links J_linkᵀ w_link``
        (RNEA; pinocchio's ``rnea``), ``(*batch, dof)``.

        ``external_wrenches``: ``{link: gs.Wrench}``, each exerted on that link's body at a
        point that is a frame of the model, in any of its frames (``Wrench(e|L,E,[r])``);
        brought to the base by ``change_coordinate_frame`` and ``change_point``. A wrench on
        another body raises ``SemanticError``. ``gravity``: 3 numbers in the base frame
        (default ``(0, 0, -9.81)``) or a ``gs.LinearAcceleration`` expressed in the base frame.
        """
        dyn = self._dynamics()
        if dyn.nb == 0:
            return self._zeros(q, (self.dof,))
        ops, qt, rates, batch, width = self._inputs(q, qdot=qdot, qddot=qddot)
        g = self._gravity(ops, gravity, batch, width)
        fext = self._external(ops, q, external_wrenches, batch, width)
        tau = dyn.rnea(ops, qt, rates["qdot"], rates["qddot"], g, fext, width)
        return self._out(ops, tau, batch, (self.dof,))

    def gravity_torques(self, q: Any, gravity: Any = None) -> Any:
        """The torques that hold the joints against gravity, ``g(q)`` (pinocchio's
        ``computeGeneralizedGravity``), ``(*batch, dof)``."""
        dyn = self._dynamics()
        if dyn.nb == 0:
            return self._zeros(q, (self.dof,))
        ops, qt, _, batch, width = self._inputs(q)
        g = self._gravity(ops, gravity, batch, width)
        return self._out(ops, dyn.rnea(ops, qt, None, None, g, {}, width), batch, (self.dof,))

    def bias_torques(self, q: Any, qdot: Any, gravity: Any = None) -> Any:
        """Coriolis, centrifugal and gravity torques ``b(q, qdot) = C(q, qdot) qdot + g(q)``
        (pinocchio's ``nonLinearEffects``), ``(*batch, dof)``."""
        dyn = self._dynamics()
        if dyn.nb == 0:
            return self._zeros(q, (self.dof,))
        ops, qt, rates, batch, width = self._inputs(q, qdot=qdot)
        g = self._gravity(ops, gravity, batch, width)
        tau = dyn.rnea(ops, qt, rates["qdot"], None, g, {}, width)
        return self._out(ops, tau, batch, (self.dof,))

    def mass_matrix(self, q: Any) -> Any:
        """The joint-space inertia matrix ``M(q)`` (CRBA; pinocchio's ``crba``, symmetric),
        ``(*batch, dof, dof)``."""
        dyn = self._dynamics()
        if dyn.nb == 0:
            return self._zeros(q, (self.dof, self.dof))
        ops, qt, _, batch, width = self._inputs(q)
        return self._out(ops, dyn.crba(ops, qt, width), batch, (self.dof, self.dof))

    def forward_dynamics(
        self,
        q: Any,
        qdot: Any,
        tau: Any,
        external_wrenches: Mapping[str, Wrench] | None = None,
        gravity: Any = None,
        *,
        method: str | None = None,
    ) -> Any:
        """The joint accelerations ``qddot = M⁻¹ (tau - b + sum_links J_linkᵀ w_link)``,
        ``(*batch, dof)``.

        ``method``: ``"aba"`` (the articulated-body algorithm, pinocchio's ``aba``; the
        default without mimic joints) or ``"cholesky"`` (a Cholesky solve of the CRBA mass
        matrix and the RNEA bias; the default, and the only method, with mimic joints).
        """
        dyn = self._dynamics()
        if method is None:
            method = "cholesky" if dyn.has_mimic else "aba"
        if method not in ("aba", "cholesky"):
            raise ValueError(f"method must be 'aba' or 'cholesky', got {method!r}")
        if method == "aba" and dyn.has_mimic:
            raise ValueError(
                "method='aba' has no recursion for mimic joints (coupled joints); the model has "
                f"mimic joints {sorted(self._model.mimic)}: use method='cholesky'"
            )
        if dyn.nb == 0:
            return self._zeros(q, (self.dof,))
        ops, qt, rates, batch, width = self._inputs(q, qdot=qdot, tau=tau)
        if rates["qdot"] is None or rates["tau"] is None:
            raise ValueError("forward_dynamics needs qdot and tau")
        g = self._gravity(ops, gravity, batch, width)
        fext = self._external(ops, q, external_wrenches, batch, width)
        if method == "aba":
            qdd = dyn.aba(ops, qt, rates["qdot"], rates["tau"], g, fext, width)
            return self._out(ops, qdd, batch, (self.dof,))
        mass = self._out(ops, dyn.crba(ops, qt, width), batch, (self.dof, self.dof))
        bias = self._out(
            ops, dyn.rnea(ops, qt, rates["qdot"], None, g, fext, width), batch, (self.dof,)
        )
        tau_b = self._out(ops, rates["tau"], batch, (self.dof,))
        if ops.casadi:
            import casadi

            return casadi.solve(mass, tau_b - bias)
        factor = jax.scipy.linalg.cho_factor(mass)
        return jax.scipy.linalg.cho_solve(factor, (tau_b - bias)[..., None])[..., 0]

    def center_of_mass(self, q: Any) -> Position:
        """``Position(com|robot, base|base, [base])`` of the centre of mass of the bodies the
        joints move (pinocchio's ``centerOfMass``: the base and the links welded to it are
        excluded); ``robot`` is the URDF robot name."""
        dyn = self._dynamics()
        if dyn.total_mass <= 0.0:
            raise ValueError(
                f"the {self._what_name()} has no mass below its base {self.base!r} (no <inertial> "
                "on a moving link): its centre of mass is undefined"
            )
        ops, qt, _, batch, width = self._inputs(q)
        first = dyn.first_moment(ops, qt, width)
        com = _scale(1.0 / dyn.total_mass, first)
        base_frame, base_body = self._labels[self.base]
        semantics = PositionCoordinatesSemantics(
            "com", self._robot_label(), base_frame, base_body, base_frame
        )
        return Position._make(semantics, self._stacked_vector(ops, com, batch))

    def centroidal_momentum(self, q: Any, qdot: Any) -> Momentum:
        """``Momentum(com|robot, base, [base])``: the linear momentum and the angular
        momentum about the centre of mass, in the base frame (pinocchio's
        ``computeCentroidalMomentum``)."""
        dyn = self._dynamics()
        if dyn.total_mass <= 0.0:
            raise ValueError(f"the {self._what_name()} has no moving mass: no centroidal momentum")
        ops, qt, rates, batch, width = self._inputs(q, qdot=qdot)
        h, first = dyn.momentum(ops, qt, rates["qdot"], width)
        com = _scale(1.0 / dyn.total_mass, first)
        at_com = h[:3] + _add(h[3:], _cross(h[:3], com))
        base_frame, base_body = self._labels[self.base]
        semantics = MomentumCoordinatesSemantics("com", self._robot_label(), base_body, base_frame)
        return Momentum._make(semantics, self._stacked_vector(ops, at_com, batch))

    def centroidal_momentum_matrix(self, q: Any) -> Any:
        """``A(q)``, ``(*batch, 6, dof)``, with ``A(q) qdot`` the coordinates of
        [`centroidal_momentum`][] (pinocchio's ``ccrba``)."""
        dyn = self._dynamics()
        if dyn.total_mass <= 0.0:
            raise ValueError(f"the {self._what_name()} has no moving mass: no centroidal momentum")
        ops, qt, _, batch, width = self._inputs(q)
        frames, ys = dyn.momenta_columns(ops, qt, width)
        inertias = dyn.world_inertias(ops, frames)
        first = tuple(
            _total(ops, [i[1 + k] for i in inertias], dyn.levels, width) for k in range(3)
        )
        com = _scale(1.0 / dyn.total_mass, first)
        columns = []
        for i in range(6):
            stacked = dyn.body_stack(ops, [y[i] for y in ys], width)
            columns.append(dyn.assemble(ops, stacked, dyn.torque_index, dyn.torque_weight, dyn.nb))
        if not ops.casadi:
            com = tuple(jnp.asarray(c)[None] if not isinstance(c, float) else c for c in com)
        at_com = tuple(columns[:3]) + _add(tuple(columns[3:]), _cross(tuple(columns[:3]), com))
        if ops.casadi:
            import casadi

            return casadi.horzcat(*at_com).T
        matrix = jnp.stack([jnp.broadcast_to(c, (self.dof, width)) for c in at_com])  # (6, dof, N)
        return jnp.moveaxis(matrix, -1, 0).reshape(*batch, 6, self.dof)

    def _stacked_vector(self, ops: _Ops, comps: Comps, batch: tuple[int, ...]) -> Any:
        if ops.casadi:
            import casadi

            return casadi.vertcat(*comps)
        arrays = [jnp.asarray(c, ops.dtype) for c in comps]
        width = int(np.prod(batch, dtype=np.int64))
        stacked = jnp.stack([jnp.broadcast_to(a, (width,)) for a in arrays], axis=-1)
        return stacked.reshape(*batch, len(comps))


def _casadi_vector(value: Any, dof: int, name: str, names: Sequence[str]) -> Any:
    if not is_casadi(value):
        import casadi

        array = np.asarray(value, np.float64).reshape(-1)
        if array.shape != (dof,):
            raise ValueError(f"{name} must be {dof} numbers for the joints {list(names)}")
        return casadi.DM(array)
    shape = tuple(value.shape)
    if shape not in ((dof, 1), (1, dof)):
        raise ValueError(
            f"{name} must be a CasADi {dof}x1 vector (joints {list(names)}), got {shape}"
        )
    return value if shape == (dof, 1) else value.T
