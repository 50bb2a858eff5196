"""Batches sharded along a mesh axis stay sharded, labels intact, and equal the unsharded run.

Collected only in a process whose JAX sees 4 (forced host) devices: ``tests/test_sharding.py``
starts one with ``XLA_FLAGS=--xla_force_host_platform_device_count=4``.
"""

from collections.abc import Iterator

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from jax.sharding import AxisType, NamedSharding
from jax.sharding import PartitionSpec as P

import geosem_jax as gs
import solvers

N_DEVICES = 4
BATCH = 64

COLLECTIVES = ("all-gather", "all-reduce", "all-to-all", "collective-permute", "reduce-scatter")


def setup_module() -> None:
    assert jax.device_count() == N_DEVICES, "run through tests/test_sharding.py"


@pytest.fixture(params=[AxisType.Explicit, AxisType.Auto], ids=["explicit", "auto"])
def sharding(request: pytest.FixtureRequest) -> Iterator[NamedSharding]:
    """``NamedSharding(mesh, P("batch"))`` on a 4-device mesh, with either axis type."""
    mesh = jax.make_mesh((N_DEVICES,), ("batch",), axis_types=(request.param,))
    with jax.set_mesh(mesh):
        yield NamedSharding(mesh, P("batch"))


@pytest.fixture(scope="module")
def chain() -> gs.KinematicChain:
    return gs.examples_data.spray_robot_chain()


def _joint_values(chain: gs.KinematicChain, n: int = BATCH, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 2.0, (n, chain.dof)).astype(np.float32)


def _assert_batch_sharded(tree: object, n_devices: int = N_DEVICES) -> None:
    """Every leaf is split along its leading (batch) axis over all devices."""
    leaves = jax.tree_util.tree_leaves(tree)
    assert leaves
    for leaf in leaves:
        assert isinstance(leaf.sharding, NamedSharding), leaf.sharding
        assert leaf.sharding.spec[0] == "batch", leaf.sharding.spec
        assert len(leaf.sharding.device_set) == n_devices
        shard_rows = {shard.data.shape[0] for shard in leaf.addressable_shards}
        assert shard_rows == {leaf.shape[0] // n_devices}


def _assert_no_collectives(compiled_text: str) -> None:
    found = [op for op in COLLECTIVES if op in compiled_text]
    assert not found, f"the compiled program communicates between devices: {found}"


def test_composed_poses_stay_sharded_with_their_labels(sharding: NamedSharding) -> None:
    S = gs.PoseCoordinatesSemantics
    keys = jax.random.split(jax.random.PRNGKey(1), 2)
    a, b = (gs.SE3.sample_uniform(k, (BATCH,)) for k in keys)
    o2_o1 = gs.Pose(S("o2", "o2", "O2", "o1", "o1", "O1", "o1"), a)
    o1_b = gs.Pose(S("o1", "o1", "O1", "b", "b", "B", "b"), b)
    expected = gs.compose(o2_o1, o1_b)
    sharded = jax.device_put((o2_o1, o1_b), sharding)
    for result in (gs.compose(*sharded), jax.jit(gs.compose)(*sharded)):
        assert result.semantics == expected.semantics
        _assert_batch_sharded(result)
        np.testing.assert_allclose(
            result.coordinates.as_matrix(), expected.coordinates.as_matrix(), atol=1e-6
        )


def test_forward_kinematics_and_jacobians_stay_sharded(
    chain: gs.KinematicChain, sharding: NamedSharding
) -> None:
    q = _joint_values(chain)
    q_sharded = jax.device_put(q, sharding)
    for fn in (chain.pose, chain.jacobian):
        expected = fn(jnp.asarray(q))
        for result in (fn(q_sharded), jax.jit(fn)(q_sharded)):
            assert result.semantics == expected.semantics
            _assert_batch_sharded(result)
            for got, want in zip(
                jax.tree_util.tree_leaves(result), jax.tree_util.tree_leaves(expected), strict=True
            ):
                np.testing.assert_allclose(np.asarray(got), np.asarray(want), atol=1e-5)
        _assert_no_collectives(jax.jit(fn).lower(q_sharded).compile().as_text())


def test_every_link_of_the_forward_kinematics_stays_sharded(
    chain: gs.KinematicChain, sharding: NamedSharding
) -> None:
    q_sharded = jax.device_put(_joint_values(chain), sharding)
    auto = sharding.mesh.axis_types[0] == AxisType.Auto
    for jitted in (False, True):
        fk = jax.jit(chain.forward_kinematics) if jitted else chain.forward_kinematics
        poses = fk(q_sharded)
        assert tuple(poses) == chain.links
        _assert_batch_sharded(poses.coordinates)
        for link, pose in poses.items():
            assert pose.coordinates.batch_axes == (BATCH,)
            if jitted and auto and link == chain.base:
                # Inside jit on an Auto mesh XLA's partitioner places outputs; the base link's
                # pose does not depend on q and may come back replicated (README, Scale).
                continue
            _assert_batch_sharded(pose)


def test_solve_ik_on_sharded_targets_equals_the_unsharded_run(
    chain: gs.KinematicChain, sharding: NamedSharding
) -> None:
    targets = chain.pose(jnp.asarray(_joint_values(chain, seed=3)))
    expected = solvers.solve_ik(chain, targets)
    sharded = jax.device_put(targets, sharding)
    solution = solvers.solve_ik(chain, sharded)
    _assert_batch_sharded((solution.q, solution.converged, solution.pose))
    same = np.asarray(solution.converged) == np.asarray(expected.converged)
    assert same.mean() >= 0.99
    both = np.asarray(solution.converged) & np.asarray(expected.converged)
    np.testing.assert_allclose(
        np.asarray(solution.pose.coordinates.as_matrix())[both],
        np.asarray(targets.coordinates.as_matrix())[both],
        atol=1e-4,
    )


def test_tree_forward_kinematics_on_a_fixed_base_pose_stays_sharded(
    sharding: NamedSharding,
) -> None:
    import robots

    tree = gs.KinematicTree.from_urdf(robots.quadruped())
    rng = np.random.default_rng(5)
    q = rng.uniform(-1.0, 1.0, (BATCH, tree.dof)).astype(np.float32)
    base = tree.base
    base_pose = gs.Pose(
        gs.PoseCoordinatesSemantics(base, base, base, "w", "w", "W", "w"),
        gs.SE3.from_translation(np.array([0.0, 0.0, 0.4], np.float32)),
    )
    expected = tree.forward_kinematics(jnp.asarray(q), base_pose)
    result = tree.forward_kinematics(jax.device_put(q, sharding), base_pose)
    assert list(result) == list(expected)
    for link, pose in result.items():
        assert pose.semantics == expected[link].semantics
        _assert_batch_sharded(pose)
        np.testing.assert_allclose(
            np.asarray(pose.coordinates.as_matrix()),
            np.asarray(expected[link].coordinates.as_matrix()),
            atol=1e-5,
        )


def test_frame_graph_lookups_on_sharded_edges_stay_sharded(sharding: NamedSharding) -> None:
    S = gs.PoseCoordinatesSemantics
    keys = jax.random.split(jax.random.PRNGKey(7), 3)
    edges = [
        gs.Pose(S("b", "b", "B", "w", "w", "W", "w"), gs.SE3.sample_uniform(keys[0], (BATCH,))),
        gs.Pose(S("c", "c", "C", "b", "b", "B", "b"), gs.SE3.sample_uniform(keys[1])),
        gs.Pose(S("c", "c", "C", "o", "o", "O", "o"), gs.SE3.sample_uniform(keys[2], (BATCH,))),
    ]
    expected = gs.FrameGraph(edges).pose("o", "w")
    graph = gs.FrameGraph([jax.device_put(e, sharding) if e.batch_axes else e for e in edges])
    for result in (graph.pose("o", "w"), jax.jit(lambda g: g.pose("o", "w"))(graph)):
        assert result.semantics == expected.semantics
        _assert_batch_sharded(result)
        np.testing.assert_allclose(
            np.asarray(result.coordinates.as_matrix()),
            np.asarray(expected.coordinates.as_matrix()),
            atol=1e-5,
        )
