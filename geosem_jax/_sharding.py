"""Batches sharded along their leading axis: run a batched function shard by shard.

FK, Jacobians and ``solve_ik`` act on every element of a batch independently, so a batch
sharded over devices needs no communication at all. :func:`over_batch_shards` makes that
explicit: when an argument's leading (batch) axis is sharded by a ``NamedSharding`` — a
concrete ``jax.Array``, or under ``jit`` a value whose type carries an explicit mesh axis —
the function runs under ``jax.shard_map`` on each device's rows, and every output comes back
sharded the same way along its leading axis. Otherwise (one device, no sharding, or an
``Auto`` mesh axis seen only by XLA's partitioner inside ``jit``) it is called as it is.
"""

from collections.abc import Callable
from typing import Any, TypeVar

import jax
from jax.sharding import Mesh, NamedSharding, PartitionSpec

__all__ = ["over_batch_shards"]

T = TypeVar("T")


def _named_sharding(leaf: Any) -> NamedSharding | None:
    if isinstance(leaf, jax.core.Tracer):
        sharding = getattr(jax.typeof(leaf), "sharding", None)
    else:
        sharding = getattr(leaf, "sharding", None)
    return sharding if isinstance(sharding, NamedSharding) else None


def _batch_axis(leaves: list[Any]) -> tuple[Mesh, Any] | None:
    """The mesh and mesh axis (or axes) of the first leaf whose leading axis is sharded."""
    for leaf in leaves:
        sharding = _named_sharding(leaf)
        if sharding is None or getattr(leaf, "ndim", 0) == 0 or not sharding.spec:
            continue
        axis = sharding.spec[0]
        if axis is not None and sharding.mesh.shape_tuple and not sharding.mesh.empty:
            return sharding.mesh, axis
    return None


def over_batch_shards(fn: Callable[..., T], *args: Any) -> T:
    """``fn(*args)``, run shard by shard when the leading axis of an argument is sharded.

    Every array in ``args`` whose leading axis is sharded over the same mesh axis is split
    along it; other leaves (unbatched constants, replicated arrays) are passed whole to every
    shard. ``fn`` must treat batch elements independently, and every leaf it returns must
    have the batch as its leading axis: the outputs are sharded ``P(axis)``.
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
    mapped = jax.shard_map(
        lambda *shard_args: fn(*shard_args),
        mesh=mesh,
        in_specs=in_specs,
        out_specs=PartitionSpec(axis),
        check_vma=False,
    )
    return mapped(*args)
