"""Geodesic interpolation of poses and orientations, and time-stamped pose trajectories.

``interpolate(a, b, alpha)`` is the Lie-group geodesic ``a @ exp(alpha * log(a^-1 @ b))``
between two relations of the same semantics; [`PoseTrajectory`][] is a time series of one
Pose, evaluated at any time by interpolating between its two neighbouring samples.
"""

from typing import Any, TypeVar

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float

from geosem_jax._errors import report
from geosem_jax._relations import Orientation, Pose

__all__ = ["PoseTrajectory", "interpolate"]

_M = TypeVar("_M", Pose, Orientation)


def _semantics_differences(a: Any, b: Any) -> list[str]:
    """One reason per label in which ``b``'s semantics differ from ``a``'s."""
    fields = a.semantics.fields
    return [
        f"The {name} of {a.semantics} and {b.semantics} have to be equal ({x!r} != {y!r})"
        for name, x, y in zip(fields, a.semantics.labels, b.semantics.labels, strict=True)
        if x != y
    ]


def interpolate(a: _M, b: _M, alpha: Any) -> _M:
    """The geodesic from ``a`` (``alpha = 0``) to ``b`` (``alpha = 1``): same semantics as both.

    ``interpolate(a, b, t).coordinates == a.coordinates @ exp(t * log(a.coordinates^-1 @
    b.coordinates))`` for two Poses (SE3: the screw motion) or two Orientations (SO3: slerp)
    of *equal* semantics — anything else raises [`SemanticError`][] naming each differing
    label. ``alpha`` broadcasts against the batch axes of ``a`` and ``b`` (shape
    ``(*batch,)``, or a scalar); values outside ``[0, 1]`` extrapolate along the geodesic.
    """
    if not isinstance(a, (Pose, Orientation)) or type(a) is not type(b):
        raise TypeError(
            "interpolate takes two Poses or two Orientations, got "
            f"{type(a).__name__} and {type(b).__name__}"
        )
    report(
        lambda: f"Interpolation of {a.semantics} and {b.semantics}",
        _semantics_differences(a, b),
        "CoordSemantic",
    )
    ca, cb = a.coordinates, b.coordinates
    delta = (ca.inverse() @ cb).log()
    step = type(ca).exp(jnp.asarray(alpha, delta.dtype)[..., None] * delta)
    return type(a)(a.semantics, ca @ step)


def _is_concrete(x: Any) -> bool:
    return isinstance(x, (np.ndarray, jax.Array)) and not isinstance(x, jax.core.Tracer)


class PoseTrajectory:
    """A Pose sampled at increasing times: ``PoseTrajectory(times, pose)``.

    ``times`` has shape ``(T,)`` and is strictly increasing and finite (checked when the
    values are concrete, with a ``ValueError``); ``pose`` is one [`Pose`][] batched over a
    leading time axis, batch axes ``(T, *batch)``. [`at`][] interpolates along the SE3
    geodesic between the two samples around ``t`` and reports whether ``t`` lies in
    ``[times[0], times[-1]]``; outside it the first or last sample holds (clamped). A pytree:
    ``times`` and the pose's coordinates are its leaves.
    """

    __slots__ = ("_times", "_pose")
    _times: Float[Array, " T"]
    _pose: Pose

    def __init__(self, times: Any, pose: Pose) -> None:
        if not isinstance(pose, Pose):
            raise TypeError(f"PoseTrajectory needs a Pose, got {type(pose).__name__}")
        if not pose.batch_axes:
            raise ValueError(
                f"the Pose {pose.semantics} of a PoseTrajectory needs a leading time axis "
                "(batch axes (T, ...)), got an unbatched pose"
            )
        times = jnp.asarray(times)
        if not jnp.issubdtype(times.dtype, jnp.floating):
            times = times.astype(pose.coordinates.dtype)
        if times.ndim != 1 or times.shape[0] != pose.batch_axes[0]:
            raise ValueError(
                f"PoseTrajectory times must have shape (T,) with T = {pose.batch_axes[0]} "
                f"(the pose's leading axis), got shape {times.shape}"
            )
        if _is_concrete(times):
            values = np.asarray(times)
            if not np.all(np.isfinite(values)):
                raise ValueError(f"PoseTrajectory times must be finite, got {values}")
            steps = np.diff(values)
            if np.any(steps <= 0):
                k = int(np.argmax(steps <= 0))
                raise ValueError(
                    "PoseTrajectory times must be strictly increasing; times["
                    f"{k + 1}] = {values[k + 1]} follows times[{k}] = {values[k]}"
                )
        object.__setattr__(self, "_times", times)
        object.__setattr__(self, "_pose", pose)

    @classmethod
    def _make(cls, times: Any, pose: Pose) -> "PoseTrajectory":
        obj = object.__new__(cls)
        object.__setattr__(obj, "_times", times)
        object.__setattr__(obj, "_pose", pose)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("PoseTrajectory is immutable")

    @property
    def times(self) -> Float[Array, " T"]:
        """The sample times, shape ``(T,)``."""
        return self._times

    @property
    def pose(self) -> Pose:
        """The samples: a Pose with batch axes ``(T, *batch)``."""
        return self._pose

    @property
    def semantics(self) -> Any:
        """The coordinate semantics of every sample."""
        return self._pose.semantics

    @property
    def batch_axes(self) -> tuple[int, ...]:
        """The batch axes of one sample (the pose's axes after the time axis)."""
        return self._pose.batch_axes[1:]

    def __len__(self) -> int:
        return int(self._times.shape[0])

    def at(self, time: Any) -> tuple[Pose, Bool[Array, "*time"]]:
        """``(pose, valid)`` at ``time`` (a scalar or an array of shape ``(*time,)``).

        The pose has batch axes ``(*time, *batch)``; between samples ``k`` and ``k + 1`` it is
        ``interpolate(pose[k], pose[k + 1], (t - t_k) / (t_(k+1) - t_k))``; ``valid`` is
        ``times[0] <= t <= times[-1]`` (shape ``(*time,)``); outside, the end sample holds.
        Differentiable in ``time`` and in the coordinates; never raises inside ``jit``.
        """
        times = self._times
        t = jnp.asarray(time, times.dtype)
        valid = (t >= times[0]) & (t <= times[-1])
        tail = (1,) * len(self.batch_axes)
        if len(self) == 1:
            index = jnp.zeros(t.shape, jnp.int32)
            pose = self._pose[index]
            # The single sample, with the time axes broadcast (d pose / d t = 0).
            return pose, valid
        k = jnp.clip(jnp.searchsorted(times, t, side="right") - 1, 0, len(self) - 2)
        t0, t1 = times[k], times[k + 1]
        alpha = jnp.clip((t - t0) / (t1 - t0), 0.0, 1.0)
        return interpolate(self._pose[k], self._pose[k + 1], alpha.reshape(t.shape + tail)), valid

    def __repr__(self) -> str:
        return f"PoseTrajectory({self.semantics!r}, samples={len(self)})"


jax.tree_util.register_pytree_node(
    PoseTrajectory,
    lambda trajectory: ((trajectory._times, trajectory._pose), None),
    lambda _, children: PoseTrajectory._make(*children),
)
