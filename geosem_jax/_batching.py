"""Large and sharded batches: run a batched function shard by shard, or chunk by chunk.

FK, Jacobians and ``solve_ik`` act on every element of a batch independently, so a batch
sharded over devices needs no communication at all. [`over_batch_shards`][] makes that
explicit: when an argument's leading (batch) axis is sharded by a ``NamedSharding`` — a
concrete ``jax.Array``, or under ``jit`` a value whose type carries an explicit mesh axis —
the function runs under ``jax.shard_map`` on each device's rows, and every output comes back
sharded the same way along its leading axis. Otherwise (one device, no sharding, or an
``Auto`` mesh axis seen only by XLA's partitioner inside ``jit``) it is called as it is.
"""

import functools
import math
import operator
from collections.abc import Callable
from typing import Any, TypeVar

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import NamedSharding, PartitionSpec

T = TypeVar("T")


def _named_sharding(leaf: Any) -> NamedSharding | None:
    if isinstance(leaf, jax.core.Tracer):
        sharding = getattr(jax.typeof(leaf), "sharding", None)
    else:
        sharding = getattr(leaf, "sharding", None)
    return sharding if isinstance(sharding, NamedSharding) else None


def _batch_axis(leaves: list[Any]) -> tuple[Any, Any] | None:
    """The mesh and mesh axis (or axes) of the first leaf whose leading axis is sharded."""
    for leaf in leaves:
        sharding = _named_sharding(leaf)
        if sharding is None or getattr(leaf, "ndim", 0) == 0 or not sharding.spec:
            continue
        axis = sharding.spec[0]
        if axis is not None and sharding.mesh.shape_tuple and not sharding.mesh.empty:
            return sharding.mesh, axis
    return None


def is_batch_sharded(x: Any) -> bool:
    """Whether the leading (batch) axis of an array in ``x`` is sharded by a ``NamedSharding``."""
    if isinstance(x, np.ndarray):
        return False
    return _batch_axis(jax.tree_util.tree_leaves(x)) is not None


def shard_like(x: jax.Array, reference: Any) -> jax.Array:
    """``x`` placed with its leading axis sharded as ``reference``'s batch axis is."""
    found = _batch_axis(jax.tree_util.tree_leaves(reference))
    if found is None:
        return x
    mesh, axis = found
    sharding = NamedSharding(mesh, PartitionSpec(axis))
    if isinstance(x, jax.core.Tracer):
        return jax.lax.with_sharding_constraint(x, sharding)
    return jax.device_put(x, sharding)


def over_batch_shards(fn: Callable[..., T], *args: Any) -> T:
    """``fn(*args)``, run shard by shard when the leading axis of an argument is sharded.

    Every array in ``args`` whose leading axis is sharded over the same mesh axis is split
    along it; other leaves (unbatched constants, replicated arrays) are passed whole to every
    shard. ``fn`` must treat batch elements independently, and every leaf it returns must
    have the batch as its leading axis: the outputs are sharded ``P(axis)``. The sharded
    program is compiled once per ``fn`` (pass the same function object each time), mesh and
    argument structure.
    """
    leaves = jax.tree_util.tree_leaves(args)
    found = _batch_axis(leaves)
    if found is None:
        return fn(*args)
    mesh, axis = found

    def spec(leaf: Any) -> PartitionSpec:
        sharding = _named_sharding(leaf)
        if sharding is not None and sharding.spec and sharding.spec[0] == axis:
            return PartitionSpec(axis)
        return PartitionSpec()

    in_specs = jax.tree_util.tree_map(spec, args)
    flat_specs, spec_tree = jax.tree_util.tree_flatten(in_specs)
    return _shard_mapped(fn, mesh, axis, spec_tree, tuple(flat_specs))(*args)


@functools.lru_cache(maxsize=256)
def _shard_mapped(
    fn: Callable[..., Any], mesh: Any, axis: Any, spec_tree: Any, flat_specs: tuple[Any, ...]
) -> Callable[..., Any]:
    in_specs = jax.tree_util.tree_unflatten(spec_tree, flat_specs)
    return jax.jit(
        jax.shard_map(
            fn, mesh=mesh, in_specs=in_specs, out_specs=PartitionSpec(axis), check_vma=False
        )
    )


def check_chunk_size(chunk_size: Any) -> int | None:
    """``chunk_size`` as a positive ``int`` (or ``None``); anything else is a ``ValueError``."""
    if chunk_size is None:
        return None
    if isinstance(chunk_size, bool):
        raise ValueError(f"chunk_size must be a positive integer or None, got {chunk_size!r}")
    try:
        value = operator.index(chunk_size)
    except TypeError:
        raise ValueError(
            f"chunk_size must be a positive integer or None, got {chunk_size!r}"
        ) from None
    if value < 1:
        raise ValueError(f"chunk_size must be a positive integer or None, got {chunk_size!r}")
    return value


def over_chunks(
    fn: Callable[[Any, Any], T], chunk_size: int | None, q: Any, extra: Any = None
) -> T:
    """``fn(q, extra)``, computed ``chunk_size`` batch elements at a time (``lax.map``).

    ``q`` is ``(*batch, n)``; ``extra`` is ``None`` or a relation whose batch shape
    broadcasts against ``batch`` (an unbatched one is shared by every element). ``fn`` must
    treat batch elements independently; every leaf it returns gets the batch shape back as
    its leading axes. Memory is bounded by the chunk, not the batch; values equal
    ``fn(q, extra)``.
    """
    chunk_size = check_chunk_size(chunk_size)
    if chunk_size is None or not isinstance(q, (jax.Array, np.ndarray)) or np.ndim(q) < 2:
        return fn(q, extra)
    batch = tuple(q.shape[:-1])
    extra_batch = tuple(getattr(extra, "batch_axes", ()))
    if extra is not None and extra_batch:
        batch = tuple(np.broadcast_shapes(batch, extra_batch))
    count = math.prod(batch)

    def rows(x: Any, core: int) -> Any:
        return jnp.reshape(
            jnp.broadcast_to(x, (*batch, *x.shape[x.ndim - core :])),
            (count, *x.shape[x.ndim - core :]),
        )

    flat_q = rows(jnp.asarray(q), 1)
    if extra is not None and extra_batch:
        flat_extra = jax.tree_util.tree_map(lambda x: rows(x, x.ndim - len(extra_batch)), extra)
        out = jax.lax.map(lambda args: fn(*args), (flat_q, flat_extra), batch_size=chunk_size)
    else:
        out = jax.lax.map(lambda row: fn(row, extra), flat_q, batch_size=chunk_size)
    return jax.tree_util.tree_map(lambda x: jnp.reshape(x, (*batch, *x.shape[1:])), out)
