"""Forward kinematics of large batches in chunks: the same values, bounded memory."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import robots

import geosem_jax as gs


@pytest.fixture(scope="module")
def humanoid() -> gs.KinematicTree:
    return gs.KinematicTree.from_urdf(robots.humanoid())


def _q(model: gs.KinematicTree | gs.KinematicChain, shape: tuple[int, ...], seed: int) -> jax.Array:
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    upper = np.where(np.isfinite(model.upper), model.upper, np.pi)
    return jnp.asarray(rng.uniform(lower, upper, (*shape, model.dof)), jnp.float32)


def _assert_same_poses(a: dict[str, gs.Pose], b: dict[str, gs.Pose]) -> None:
    assert list(a) == list(b)
    for link in a:
        assert a[link].semantics == b[link].semantics
        assert a[link].coordinates.batch_axes == b[link].coordinates.batch_axes
        np.testing.assert_allclose(
            np.asarray(a[link].coordinates.as_matrix()),
            np.asarray(b[link].coordinates.as_matrix()),
            atol=2e-6,
        )


@pytest.mark.parametrize("chunk_size", [1, 4, 7, 64])
def test_chain_forward_kinematics_in_chunks_equals_one_batch(chunk_size: int) -> None:
    chain = gs.examples_data.spray_robot_chain()
    q = _q(chain, (5, 9), seed=chunk_size)
    _assert_same_poses(
        chain.forward_kinematics(q, chunk_size=chunk_size), chain.forward_kinematics(q)
    )
    tip = jax.jit(lambda q: chain.pose(q, chunk_size=chunk_size))(q)
    np.testing.assert_allclose(
        np.asarray(tip.coordinates.as_matrix()),
        np.asarray(chain.pose(q).coordinates.as_matrix()),
        atol=2e-6,
    )


def test_tree_in_chunks_with_a_batched_base_pose_equals_one_batch(
    humanoid: gs.KinematicTree,
) -> None:
    q = _q(humanoid, (6,), seed=1)
    base = humanoid.base
    semantics = gs.PoseCoordinatesSemantics(base, base, base, "w", "w", "W", "w")
    moving = gs.Pose(semantics, gs.SE3.sample_uniform(jax.random.PRNGKey(0), (6,)))
    fixed = gs.Pose(semantics, gs.SE3.sample_uniform(jax.random.PRNGKey(1)))
    for base_pose in (None, moving, fixed):
        _assert_same_poses(
            humanoid.forward_kinematics(q, base_pose, chunk_size=4),
            humanoid.forward_kinematics(q, base_pose),
        )


def test_chunk_sizes_that_are_not_positive_integers_are_refused() -> None:
    chain = gs.examples_data.spray_robot_chain()
    q = _q(chain, (3,), seed=0)
    for bad in (0, -2, 2.5, "4", True):
        with pytest.raises(ValueError, match="chunk_size must be a positive integer"):
            chain.forward_kinematics(q, chunk_size=bad)  # type: ignore[arg-type]


def test_chunks_bound_the_memory_of_the_compiled_program() -> None:
    chain = gs.examples_data.spray_robot_chain()
    q = jax.ShapeDtypeStruct((200_000, chain.dof), jnp.float32)

    def temp_bytes(chunk_size: int | None) -> int:
        compiled = jax.jit(lambda q: chain.forward_kinematics(q, chunk_size=chunk_size))
        analysis = compiled.lower(q).compile().memory_analysis()
        return int(analysis.temp_size_in_bytes)

    # The outputs (8 links x 200k x 8 floats) are the same; the temporaries shrink with the chunk.
    assert temp_bytes(1000) * 10 < temp_bytes(None)
