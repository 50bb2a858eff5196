"""Geodesic interpolation of poses and orientations, and time-stamped pose trajectories.

``interpolate(a, b, alpha)`` is the Lie-group geodesic ``a @ exp(alpha * log(a^-1 @ b))``
between two relations of the same semantics; [`PoseTrajectory`][] is a time series of one
Pose, evaluated at any time by interpolating between its two neighbouring samples.
"""

import math
from typing import Any, TypeVar

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float

from geosem_jax._errors import report
from geosem_jax._relations import Orientation, Pose
from geosem_jax._validation import check_dtype, real_array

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
    alpha = real_array("interpolate alpha", alpha)
    step = type(ca).exp(jnp.asarray(alpha, delta.dtype)[..., None] * delta)
    return type(a)(a.semantics, ca @ step)


def _is_concrete(x: Any) -> bool:
    return isinstance(x, (np.ndarray, jax.Array)) and not isinstance(x, jax.core.Tracer)


def _time_dtype(name: str, dtype: Any) -> None:
    """Refuse complex and half-precision times (``TypeError`` naming the argument)."""
    dtype = np.dtype(dtype)
    if np.issubdtype(dtype, np.integer) or dtype == np.bool_:
        return
    check_dtype(name, dtype)


def _host_times(name: str, value: Any) -> np.ndarray | None:
    """``value`` as a float64 NumPy array if it holds concrete numbers, else ``None``."""
    if isinstance(value, jax.core.Tracer | jax.ShapeDtypeStruct):
        return None
    if isinstance(value, jax.Array) and not value.is_fully_addressable:
        return None
    try:
        host = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise TypeError(
            f"{name} must be a real array of times, got {type(value).__name__}: {error}"
        ) from None
    if host.dtype == object:
        raise TypeError(f"{name} must be a real array of times, got {value!r}")
    _time_dtype(name, host.dtype)
    if np.issubdtype(host.dtype, np.integer) and np.any(np.abs(host.astype(np.float64)) >= 2.0**53):
        raise ValueError(f"{name} holds integers beyond ±2**53; pass floating-point times")
    return host.astype(np.float64)


class PoseTrajectory:
    """A Pose sampled at increasing times: ``PoseTrajectory(times, pose)``.

    ``times`` has shape ``(T,)`` with ``T >= 1`` and is strictly increasing and finite
    (checked when the values are concrete, with a ``ValueError``); ``pose`` is one
    [`Pose`][] batched over a leading time axis, batch axes ``(T, *batch)``. [`at`][]
    interpolates along the SE3 geodesic between the two samples around ``t`` and reports
    whether ``t`` lies in ``[times[0], times[-1]]``; outside it the first or last sample holds
    (clamped). A pytree: the times and the pose's coordinates are its leaves.

    Precision of the times: concrete times (NumPy, Python or JAX numbers) are stored *relative
    to the first stamp* ([`time_origin`][], a float64 Python float kept as static pytree
    data), computed in float64 on the host, so epoch stamps (ROS: ``1.7e9`` s) keep their
    sub-second digits in float32; a lookup time given as NumPy/Python numbers is made relative
    the same way. A traced lookup time (inside ``jit``) is made relative in its own dtype, so
    pass traced times relative to [`time_origin`][] (or use float64). Complex and half
    precision times raise ``TypeError``; relative times that float32 cannot tell apart raise
    ``ValueError``.
    """

    __slots__ = ("_times", "_pose", "_origin")
    _times: Float[Array, " T"]
    _pose: Pose
    _origin: float

    def __init__(self, times: Any, pose: Pose) -> None:
        if not isinstance(pose, Pose):
            raise TypeError(f"PoseTrajectory needs a Pose, got {type(pose).__name__}")
        if not pose.batch_axes:
            raise ValueError(
                f"the Pose {pose.semantics} of a PoseTrajectory needs a leading time axis "
                "(batch axes (T, ...)), got an unbatched pose"
            )
        if pose.batch_axes[0] == 0:
            raise ValueError(
                f"a PoseTrajectory of {pose.semantics} needs at least one sample, got a pose "
                f"with batch axes {pose.batch_axes}"
            )
        dtype = _pose_dtype(pose)
        host = _host_times("PoseTrajectory times", times)
        origin = 0.0
        if host is not None:
            if host.ndim != 1 or host.shape[0] != pose.batch_axes[0]:
                raise ValueError(
                    f"PoseTrajectory times must have shape (T,) with T = {pose.batch_axes[0]} "
                    f"(the pose's leading axis), got shape {host.shape}"
                )
            if not np.all(np.isfinite(host)):
                raise ValueError(f"PoseTrajectory times must be finite, got {host}")
            _increasing("PoseTrajectory times", host, host)
            origin = float(host[0])
            relative = host - origin
            stored = relative.astype(dtype)
            _increasing(
                f"PoseTrajectory times (relative to the first, in {dtype.name})",
                stored,
                host,
                f": {dtype.name} cannot tell them apart {float(relative[-1]):g} s after the "
                "first stamp; split the trajectory or use float64 (jax_enable_x64)",
            )
            times = jnp.asarray(stored)
        else:
            _time_dtype("PoseTrajectory times", times.dtype)
            times = jnp.asarray(times)
            if not jnp.issubdtype(times.dtype, jnp.floating):
                times = times.astype(dtype)
            if times.ndim != 1 or times.shape[0] != pose.batch_axes[0]:
                raise ValueError(
                    f"PoseTrajectory times must have shape (T,) with T = {pose.batch_axes[0]} "
                    f"(the pose's leading axis), got shape {times.shape}"
                )
        object.__setattr__(self, "_times", times)
        object.__setattr__(self, "_pose", pose)
        object.__setattr__(self, "_origin", origin)

    @classmethod
    def _make(cls, times: Any, pose: Pose, origin: float = 0.0) -> "PoseTrajectory":
        obj = object.__new__(cls)
        object.__setattr__(obj, "_times", times)
        object.__setattr__(obj, "_pose", pose)
        object.__setattr__(obj, "_origin", origin)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("PoseTrajectory is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        # __setattr__ is disabled: rebuild from the fields (pickle, copy, deepcopy).
        return (PoseTrajectory._make, (self._times, self._pose, self._origin))

    @property
    def times(self) -> Any:
        """The sample times, shape ``(T,)``: the stored array when [`time_origin`][] is 0,
        else the absolute times, float64 NumPy (``time_origin + relative_times``)."""
        if self._origin == 0.0:
            return self._times
        if _is_concrete(self._times):
            return self._origin + np.asarray(self._times, np.float64)
        return self._times + self._origin

    @property
    def relative_times(self) -> Float[Array, " T"]:
        """The stored sample times, relative to [`time_origin`][]."""
        return self._times

    @property
    def time_origin(self) -> float:
        """The first stamp of concrete times (float64), which the stored times are relative to;
        ``0.0`` for times given as traced values."""
        return self._origin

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

    def _relative(self, time: Any) -> Any:
        """``time - time_origin`` in the dtype of the stored times (float64 on the host when
        ``time`` is concrete); ``TypeError``/``ValueError`` for complex, half-precision or
        non-finite times."""
        dtype = self._times.dtype
        host = _host_times("time", time)
        if host is not None:
            if not np.all(np.isfinite(host)):
                raise ValueError(f"time must be finite, got {host}")
            return jnp.asarray((host - self._origin).astype(dtype))
        if isinstance(time, jax.ShapeDtypeStruct):
            raise TypeError("time must be an array, not a ShapeDtypeStruct")
        _time_dtype("time", time.dtype)
        t = jnp.asarray(time, dtype)
        return t - self._origin if self._origin != 0.0 else t

    def at(self, time: Any) -> tuple[Pose, Bool[Array, "*time"]]:
        """``(pose, valid)`` at ``time`` (a scalar or an array of shape ``(*time,)``).

        The pose has batch axes ``(*time, *batch)``; between samples ``k`` and ``k + 1`` it is
        ``interpolate(pose[k], pose[k + 1], (t - t_k) / (t_(k+1) - t_k))``; ``valid`` is
        ``times[0] <= t <= times[-1]`` (shape ``(*time,)``); outside, the end sample holds.
        Differentiable in ``time`` and in the coordinates; never raises inside ``jit``.
        """
        times = self._times
        t = self._relative(time)
        valid = (t >= times[0]) & (t <= times[-1])
        tail = (1,) * len(self.batch_axes)
        if len(self) == 1:
            index = jnp.zeros_like(t, jnp.int32)
            pose = _take_pose(self._pose, index)
            # The single sample, with the time axes broadcast (d pose / d t = 0).
            return pose, valid
        k = jnp.clip(_count_at_or_before(times, t) - 1, 0, len(self) - 2)
        t0, t1 = _take(times, k), _take(times, k + 1)
        # Clamped by strict comparisons, not jnp.clip: clip's max/min split the gradient at a
        # tie (a time on a sample stamp got half the derivative, issue 28.1); here the stamp
        # belongs to the segment starting at it and the derivative is the segment's.
        alpha = (t - t0) / (t1 - t0)
        alpha = jnp.where(alpha < 0.0, 0.0, jnp.where(alpha > 1.0, 1.0, alpha))
        start, end = _take_pose(self._pose, k), _take_pose(self._pose, k + 1)
        return interpolate(start, end, alpha.reshape(t.shape + tail)), valid

    def __repr__(self) -> str:
        return f"PoseTrajectory({self.semantics!r}, samples={len(self)})"


def _take(array: Any, index: Any) -> Any:
    """``array[index]`` over the leading axis; for an ``index`` sharded over an ``Explicit``
    mesh, with the output sharded like it (JAX's gather needs the ``out_sharding`` there)."""
    sharding: Any = getattr(jax.typeof(index), "sharding", None)
    spec = tuple(getattr(sharding, "spec", ()))
    if sharding is None or not any(part is not None for part in spec):
        return array[index]
    spec = spec + (None,) * (index.ndim - len(spec) + array.ndim - 1)
    return array.at[index].get(
        out_sharding=jax.sharding.NamedSharding(sharding.mesh, jax.sharding.PartitionSpec(*spec))
    )


def _take_pose(pose: Pose, index: Any) -> Pose:
    """``pose[index]`` over the leading batch axis (see `_take`), unchecked."""
    coordinates = jax.tree_util.tree_map(lambda leaf: _take(leaf, index), pose.coordinates)
    return Pose._make(pose.semantics, coordinates)


def _count_at_or_before(times: Any, t: Any) -> Any:
    """``jnp.searchsorted(times, t, side="right")``: how many stamps are ``<= t``.

    A binary search unrolled over ``ceil(log2(T + 1))`` steps of elementwise operations and
    gathers from the (small, replicated) ``times``: ``jnp.searchsorted``'s scan fails on ``t``
    sharded over an ``Explicit`` mesh (issue 28.15: "Resource axis ... not found in mesh"),
    and its ``compare_all`` method holds a ``(*t, T)`` array.
    """
    n = int(times.shape[0])
    lo = jnp.zeros_like(t, jnp.int32)  # *_like: the sharding of t (an Explicit mesh's)
    hi = jnp.full_like(t, n, jnp.int32)
    for _ in range(max(1, math.ceil(math.log2(n + 1)))):
        mid = (lo + hi) // 2
        after = _take(times, jnp.minimum(mid, n - 1)) <= t
        go = after & (mid < hi)
        lo = jnp.where(go, mid + 1, lo)
        hi = jnp.where(go, hi, mid)
    return lo


def _pose_dtype(pose: Pose) -> np.dtype:
    leaves = jax.tree_util.tree_leaves(pose.coordinates)
    dtype = np.dtype(leaves[0].dtype) if leaves else np.dtype(jnp.result_type(float))
    return dtype if dtype in (np.float32, np.float64) else np.dtype(jnp.result_type(float))


def _increasing(name: str, values: np.ndarray, shown: np.ndarray, hint: str = "") -> None:
    steps = np.diff(values)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise ValueError(
            f"{name} must be strictly increasing; times[{k + 1}] = {float(shown[k + 1])!r} "
            f"follows times[{k}] = {float(shown[k])!r}{hint}"
        )


jax.tree_util.register_pytree_node(
    PoseTrajectory,
    lambda trajectory: ((trajectory._times, trajectory._pose), trajectory._origin),
    lambda origin, children: PoseTrajectory._make(*children, origin),
)
