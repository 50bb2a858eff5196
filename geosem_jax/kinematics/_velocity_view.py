"""The velocity-level methods trees and chains share: twists, accelerations, ``J̇``."""

from typing import Any

import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend, is_casadi, is_concrete
from geosem_jax._relations import LinearAcceleration, SpatialAcceleration, Twist
from geosem_jax._semantics import TwistCoordinatesSemantics
from geosem_jax.kinematics._jacobian import JointJacobian, JointValues
from geosem_jax.kinematics._kernels import materialize
from geosem_jax.kinematics._link_relations import LinkTwists
from geosem_jax.kinematics._velocity import (
    as_kind,
    check_representation,
    classical,
    columns_in,
    columns_matrix,
    rate_columns,
    representation_semantics,
    to_representation,
    world_motion,
)

__all__ = ["MotionMethods"]

Components = tuple[Any, ...]


class MotionMethods:
    """Mixin of `ModelView`: the velocity pass's public methods."""

    __slots__ = ()
    _model: Any
    _labels: dict[str, tuple[str, str]]
    _twist_semantics: dict[str, TwistCoordinatesSemantics]

    def _link(self, link: str | None) -> str:  # pragma: no cover - ModelView's
        raise NotImplementedError

    def _resolve_link(self, link: str | None) -> str:
        """The link a velocity method is about (chains default to the tip)."""
        return self._link(link)

    # -- semantics ----------------------------------------------------------------------------
    def twist_semantics_in(
        self, link: str | None, representation: str = "local_world_aligned"
    ) -> TwistCoordinatesSemantics:
        """The semantics of the twist of ``link`` in ``representation``:
        ``"local_world_aligned"`` ``Twist(l|L,B,[b])``, ``"local"`` ``Twist(l|L,B,[l])``,
        ``"world"`` ``Twist(b|L,B,[b])`` (``l``, ``L``: the link's frame and body labels;
        ``b``, ``B``: the base's)."""
        link = self._resolve_link(link)
        return representation_semantics(
            self._twist_semantics[link],
            self._labels[link],
            self._labels[self._model.base],
            representation,
        )

    # -- inputs -------------------------------------------------------------------------------
    def _motion_inputs(
        self, q: JointValues, rates: dict[str, Any]
    ) -> tuple[Backend, Components, list[Components], tuple[int, ...], Any, Any]:
        """Check ``q`` and the joint rates; ``(ops, q, [rates], batch, dtype, like)``."""
        model = self._model
        dof = model.dof
        if any(is_casadi(x) for x in (q, *rates.values())):
            import casadi

            def to_casadi(x: Any) -> Any:
                return x if is_casadi(x) else casadi.DM(np.asarray(x, float).reshape(-1, 1))

            q = to_casadi(q)
            rates = {name: to_casadi(x) for name, x in rates.items()}
        ops, components, batch, dtype = model.prepare(q)
        out: list[Components] = []
        for name, x in rates.items():
            if not ops.is_jax:
                if tuple(x.shape) not in ((dof, 1), (1, dof)):
                    raise ValueError(
                        f"{name} must be a CasADi {dof}x1 vector (joints "
                        f"{list(model.v_names)}), got shape {tuple(x.shape)}"
                    )
                out.append(tuple(x[i] for i in range(dof)))
                continue
            x = jnp.asarray(x)
            if not jnp.issubdtype(x.dtype, jnp.floating) or x.dtype != dtype:
                x = x.astype(dtype)
            if x.ndim < 1 or x.shape[-1] != dof:
                raise ValueError(
                    f"{name} must have shape (*batch, {dof}) for the {dof} joints "
                    f"{list(model.v_names)}, got shape {x.shape}"
                )
            try:
                batch = tuple(np.broadcast_shapes(batch, x.shape[:-1]))
            except ValueError:
                raise ValueError(
                    f"{name} of batch shape {x.shape[:-1]} does not broadcast with q's {batch}"
                ) from None
            if is_concrete(x) and not np.all(np.isfinite(np.asarray(x))):
                raise ValueError(f"{name} must be finite, got non-finite values")
            out.append(tuple(x[..., i] for i in range(dof)))
        return ops, components, out, batch, dtype, q

    def _vector(self, ops: Backend, c: Components, batch: Any, dtype: Any, like: Any) -> Any:
        return ops.vector(materialize(ops, c, batch, dtype, like))

    # -- twists -------------------------------------------------------------------------------
    def twist(
        self,
        q: JointValues,
        qdot: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> Twist:
        """The twist of ``link`` w.r.t. the base at joint positions ``q`` and velocities
        ``qdot``, in ``representation`` (see [`twist_semantics_in`][]; pinocchio's
        ``getFrameVelocity`` with ``LOCAL_WORLD_ALIGNED``, ``LOCAL``, ``WORLD``)."""
        link = self._resolve_link(link)
        semantics = self.twist_semantics_in(link, representation)
        ops, qc, (qd,), batch, dtype, like = self._motion_inputs(q, {"qdot": qdot})
        poses, twists, _, _ = world_motion(self._model, ops, qc, qd, None, (link,))
        xi = to_representation(poses[link], twists[link], representation)
        return Twist._make(semantics, self._vector(ops, xi, batch, dtype, like))

    def velocities(
        self, q: JointValues, qdot: JointValues, representation: str = "local_world_aligned"
    ) -> LinkTwists:
        """The twist of every link (`links` order) as one [`LinkTwists`][], a
        ``Mapping[str, Twist]`` over one array ``(*batch, L, 6)``, from one pass."""
        check_representation(representation)
        links = self._model.links
        semantics = tuple(self.twist_semantics_in(link, representation) for link in links)
        ops, qc, (qd,), batch, dtype, like = self._motion_inputs(q, {"qdot": qdot})
        poses, twists, _, _ = world_motion(self._model, ops, qc, qd, None, links)
        per_link = [
            materialize(
                ops,
                to_representation(poses[link], twists[link], representation),
                batch,
                dtype,
                like,
            )
            for link in links
        ]
        if not ops.is_jax:
            return LinkTwists._make(links, semantics, tuple(ops.vector(c) for c in per_link))
        flat = jnp.stack([c for link_c in per_link for c in link_c], axis=0)
        array = jnp.moveaxis(flat, 0, -1).reshape(*batch, len(links), 6)
        return LinkTwists._make(links, semantics, array)

    # -- accelerations ------------------------------------------------------------------------
    def _motion(
        self, q: Any, qdot: Any, qddot: Any, link: str, representation: str
    ) -> tuple[Backend, Components, Components, Any, Any, Any]:
        ops, qc, (qd, qdd), batch, dtype, like = self._motion_inputs(
            q, {"qdot": qdot, "qddot": qddot}
        )
        poses, twists, accelerations, _ = world_motion(self._model, ops, qc, qd, qdd, (link,))
        pose = poses[link]
        xi = to_representation(pose, twists[link], representation)
        acc = to_representation(pose, accelerations[link], representation)
        return ops, xi, acc, batch, dtype, like

    def acceleration(
        self,
        q: JointValues,
        qdot: JointValues,
        qddot: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> SpatialAcceleration:
        """The spatial acceleration of ``link`` w.r.t. the base, in ``representation`` (the
        labels of [`twist`][]'s twist; pinocchio's ``getFrameAcceleration``)."""
        link = self._resolve_link(link)
        semantics = as_kind(self.twist_semantics_in(link, representation), "SpatialAcceleration")
        ops, _, acc, batch, dtype, like = self._motion(q, qdot, qddot, link, representation)
        return SpatialAcceleration._make(semantics, self._vector(ops, acc, batch, dtype, like))

    def classical_acceleration(
        self,
        q: JointValues,
        qdot: JointValues,
        qddot: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> LinearAcceleration:
        """The classical acceleration ``d²p/dt²`` of the point of ``link``'s twist in
        ``representation`` (default: the link origin, in the base frame), w.r.t. the base:
        ``LinearAcceleration(l|L,B,[b])``; pinocchio's ``getFrameClassicalAcceleration``.
        It is ``gs.spatial.classical(tree.acceleration(...), tree.twist(...))``."""
        link = self._resolve_link(link)
        semantics = as_kind(self.twist_semantics_in(link, representation), "LinearAcceleration")
        ops, xi, acc, batch, dtype, like = self._motion(q, qdot, qddot, link, representation)
        linear = classical(acc, xi)
        return LinearAcceleration._make(semantics, self._vector(ops, linear, batch, dtype, like))

    # -- Jacobians ----------------------------------------------------------------------------
    def jacobian_time_derivative(
        self,
        q: JointValues,
        qdot: JointValues,
        link: str | None = None,
        representation: str = "local_world_aligned",
    ) -> JointJacobian:
        """``J̇``, the time derivative of the Jacobian of ``link`` in ``representation``
        (pinocchio's ``getFrameJacobianTimeVariation``), ``(*batch, 6, dof)``, a
        [`JointJacobian`][] with ``rate=True``: ``J̇ q̇ + J q̈`` is the derivative of the
        twist's coordinates, the spatial acceleration in ``"local"`` and ``"world"``."""
        link = self._resolve_link(link)
        semantics = self.twist_semantics_in(link, representation)
        ops, qc, (qd,), batch, dtype, like = self._motion_inputs(q, {"qdot": qdot})
        model = self._model
        poses, twists, _, screws = world_motion(model, ops, qc, qd, None, (link,))
        pose = poses[link]
        frames = model.frames(ops, qc, (link,), with_moving=True)
        columns = columns_in(pose, model.jacobian_columns(frames, link), representation)
        rates = rate_columns(model, link, pose, twists[link], screws, columns, representation)
        matrix = columns_matrix(ops, rates, batch, dtype, like)
        return JointJacobian(semantics, matrix, model.v_names, rate=True)
