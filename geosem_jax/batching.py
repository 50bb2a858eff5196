"""Large and sharded batches, for layers built on ``geosem_jax`` (``solvers``, users' code).

A batched function that treats its elements independently (FK, Jacobians, IK) runs on a
batch sharded over devices shard by shard (``over_batch_shards``: ``jax.shard_map`` over the
mesh axis of the batch, no communication), and on a huge batch chunk by chunk
(``over_chunks``: ``lax.map`` with a batch size, memory bounded by the chunk).
"""

from geosem_jax._batching import check_chunk_size as check_chunk_size
from geosem_jax._batching import is_batch_sharded as is_batch_sharded
from geosem_jax._batching import over_batch_shards as over_batch_shards
from geosem_jax._batching import over_chunks as over_chunks
from geosem_jax._batching import shard_like as shard_like

__all__ = [
    "check_chunk_size",
    "is_batch_sharded",
    "over_batch_shards",
    "over_chunks",
    "shard_like",
]
