"""Issue 28.15: trajectory lookups at times sharded on an ``Explicit`` mesh (JAX's default).

Collected only in a process whose JAX sees 4 (forced host) devices (``tests/test_sharding.py``).
"""

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import NamedSharding
from jax.sharding import PartitionSpec as P

import geosem_jax as gs


def test_trajectory_lookup_at_sharded_times_eager_and_jitted() -> None:
    samples = gs.SE3.from_translation(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
    graph = gs.FrameGraph([gs.PoseTrajectory(np.array([0.0, 1, 2]), gs.Pose.of("o", "w", samples))])
    mesh = jax.make_mesh((4,), ("batch",))  # Explicit axes by default
    times = np.linspace(0.0, 2.0, 8)
    sharded = jax.device_put(jnp.asarray(times), NamedSharding(mesh, P("batch")))

    def lookup(t: jax.Array) -> jax.Array:
        pose, valid = graph.pose("o", "w", time=t)
        return pose.coordinates.translation()[..., 0] * valid

    for fn in (lookup, jax.jit(lookup)):
        for context in (False, True):
            if context:
                with jax.set_mesh(mesh):
                    x = fn(sharded)
            else:
                x = fn(sharded)
            np.testing.assert_allclose(np.asarray(x), times, atol=1e-6)
