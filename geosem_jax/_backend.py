"""The one small adapter through which the Lie-group formulas serve JAX and CasADi.

Every formula in ``_quaternion.py``, ``_so3.py`` and ``_se3.py`` is written once on
*components* (tuples of scalars or same-shaped arrays) and calls only the functions of a
[`Backend`][]. [`backend_for`][] picks JAX (``jax.numpy``) or CasADi (symbolic
``SX``/``MX``/``DM``) from the *types* of the components. CasADi is imported only when a
CasADi value is actually seen, so ``import geosem_jax`` never imports it.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np


@dataclass(frozen=True)
class Backend:
    """Elementwise maths used by the group formulas (all arguments broadcast)."""

    name: str
    sin: Callable[[Any], Any]
    cos: Callable[[Any], Any]
    sqrt: Callable[[Any], Any]
    atan2: Callable[[Any, Any], Any]
    abs: Callable[[Any], Any]
    where: Callable[[Any, Any, Any], Any]
    """``where(condition, if_true, if_false)``; both branches are evaluated."""
    matrix: Callable[[Sequence[Sequence[Any]]], Any]
    """Rows of components -> a ``(*batch, m, n)`` array (JAX) or an ``m x n`` matrix (CasADi)."""
    vector: Callable[[Sequence[Any]], Any]
    """Components -> a ``(*batch, n)`` array (JAX) or an ``n x 1`` column (CasADi)."""
    unstack: Callable[[Any, int], tuple[Any, ...]]
    """A ``(*batch, n)`` array (or ``n``-vector) -> its ``n`` components."""
    once: Callable[[Any], Any]
    """The value itself, evaluated once per element (see [`computed_once`][])."""
    is_jax: bool


# Packing idiom: stacking components on a *new leading* axis and moving it last compiles on
# XLA:CPU to one contiguous loop plus one transpose instead of a concatenate on the minor axis
# (why, and the measurements: the README's "Storage" convention and benchmarks/README.md).


def _jax_vector(components: Sequence[Any]) -> jax.Array:
    return jnp.moveaxis(jnp.stack(jnp.broadcast_arrays(*components), axis=0), 0, -1)


def interleave_lanes(components: Sequence[Any]) -> jax.Array:
    """The components as one ``(*batch, n)`` array, entry ``i`` of the last axis selected
    from component ``i`` by a lane index (``where(lane == i, c_i, ...)``).

    The same array as `_jax_vector`, packed differently: XLA:CPU writes it in the
    row-major layout directly, where the stack-and-move idiom computes planar and then
    transposes. Better when the components are already materialised arrays and many such
    outputs are written (every link of a tree); worse when the packing fuses with the
    computation of the components (one pose): ``benchmarks/README.md`` has the numbers.
    """
    arrays = jnp.broadcast_arrays(*components)
    last = len(arrays) - 1
    lane = jax.lax.broadcasted_iota(np.int32, (*arrays[0].shape, len(arrays)), arrays[0].ndim)
    packed = arrays[last][..., None]
    for i in range(last - 1, -1, -1):
        packed = jnp.where(lane == i, arrays[i][..., None], packed)
    return packed


def _jax_matrix(rows: Sequence[Sequence[Any]]) -> jax.Array:
    m, n = len(rows), len(rows[0])
    flat = _jax_vector([entry for row in rows for entry in row])
    return flat.reshape(*flat.shape[:-1], m, n)


def _jax_unstack(array: Any, n: int) -> tuple[Any, ...]:
    array = jnp.asarray(array)
    if array.shape[-1:] != (n,):
        raise ValueError(f"expected an array of shape (*batch, {n}), got shape {array.shape}")
    # ``jnp.unstack`` slices; iterating an array eagerly would gather a sharded batch.
    return tuple(jnp.unstack(array, axis=-1))


@jax.custom_jvp
def computed_once(x: jax.Array) -> jax.Array:
    """``x``, made to be evaluated once per element by XLA:CPU.

    XLA:CPU counts elementwise arithmetic, ``sin``/``cos`` and ``atan2`` as cheap and
    re-evaluates a shared value inside *every* fused consumer that needs it: each of the 7
    outputs of a 6-joint pose would recompute all 12 joint sines and cosines (with ``jnp.sin``:
    42 ``sine`` ops in the optimised HLO), each of the 6 outputs of ``SE3.log`` its ``atan2``.
    ``optimization_barrier`` does not help on CPU (it is expanded before fusion), but a
    division is never duplicated, and ``x / 1`` is exact: so dividing by a ``1`` that XLA does
    not fold (``0 * x + 1``; floating ``0 * x`` is not simplified without fast-math)
    materialises ``x`` once. Values are unchanged, and so are derivatives (the custom JVP
    passes the tangent through). Should XLA ever fold it, only the speed changes.
    """
    return x / (0.0 * x + 1.0)


@computed_once.defjvp
def _computed_once_jvp(primals: tuple[Any, ...], tangents: tuple[Any, ...]) -> tuple[Any, Any]:
    return computed_once(primals[0]), tangents[0]


JAX = Backend(
    name="jax",
    sin=jnp.sin,
    cos=jnp.cos,
    sqrt=jnp.sqrt,
    atan2=jnp.arctan2,
    abs=jnp.abs,
    where=jnp.where,
    matrix=_jax_matrix,
    vector=_jax_vector,
    unstack=_jax_unstack,
    once=computed_once,
    is_jax=True,
)

_CASADI_BACKEND: Backend | None = None


def _casadi_backend() -> Backend:
    global _CASADI_BACKEND
    if _CASADI_BACKEND is None:
        import casadi

        def matrix(rows: Sequence[Sequence[Any]]) -> Any:
            return casadi.vertcat(*[casadi.horzcat(*row) for row in rows])

        def vector(components: Sequence[Any]) -> Any:
            return casadi.vertcat(*components)

        def unstack(value: Any, n: int) -> tuple[Any, ...]:
            if isinstance(value, (list, tuple)):
                if len(value) != n:
                    raise ValueError(f"expected {n} components, got {len(value)}")
                return tuple(value)
            if value.shape not in ((n, 1), (1, n)):
                raise ValueError(f"expected a CasADi {n}-vector, got shape {value.shape}")
            return tuple(value[i] for i in range(n))

        _CASADI_BACKEND = Backend(
            name="casadi",
            sin=casadi.sin,
            cos=casadi.cos,
            sqrt=casadi.sqrt,
            atan2=casadi.atan2,
            abs=casadi.fabs,
            where=lambda c, a, b: casadi.if_else(c, a, b),
            matrix=matrix,
            vector=vector,
            unstack=unstack,
            once=lambda x: x,  # an expression graph evaluates each node once anyway
            is_jax=False,
        )
    return _CASADI_BACKEND


def is_casadi(value: Any) -> bool:
    """Whether ``value`` is a CasADi object (checked by type, without importing CasADi)."""
    return type(value).__module__.split(".", 1)[0] == "casadi"


def backend_for(*values: Any) -> Backend:
    """The backend of the given components: CasADi if any of them is a CasADi object."""
    for value in values:
        if is_casadi(value):
            return _casadi_backend()
    return JAX


def is_concrete(value: Any) -> bool:
    """Whether ``value`` holds numbers we may inspect now (not a tracer or a shape struct)."""
    if isinstance(value, jax.Array):
        # A batch sharded over several processes holds numbers this process cannot read.
        return not isinstance(value, jax.core.Tracer) and value.is_fully_addressable
    return isinstance(value, (np.ndarray, np.generic, float, int))
