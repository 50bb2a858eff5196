"""solvers.solve_trajectory on a small arm: trajectories reach their targets at their steps, stay
clear of an obstacle by coal's check (independent of our distances, at every step and halfway
between steps), keep every joint within its URDF velocity limit, and ``converged`` never
claims a trajectory that fails one of those independent checks."""

import coal
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
from test_collision_ik import ARM, _coal

import geosem_jax as gs
import solvers
from geosem_jax import collision

VELOCITY = 2.0
ARM_LIMITED = ARM.replace(
    '<limit lower="-3" upper="3"/>',
    f'<limit lower="-3" upper="3" velocity="{VELOCITY}" effort="10"/>',
).replace(
    '<limit lower="-2.5" upper="2.5"/>',
    f'<limit lower="-2.5" upper="2.5" velocity="{VELOCITY}" effort="10"/>',
)
BALL_RADIUS = 0.1
BALL_AT = (0.45, 0.0, 0.75)
MARGIN = 0.01
STEPS = 24
DURATION = 2.0


def _base_pose(name, matrix):
    return gs.Pose(
        gs.PoseCoordinatesSemantics(name, name, name.upper(), "base", "base", "base", "base"),
        gs.SE3.from_matrix(jnp.asarray(matrix, jnp.float32)),
    )


@pytest.fixture(scope="module")
def scene():
    tree = gs.KinematicTree.from_urdf(ARM_LIMITED)
    model = collision.CollisionModel.from_urdf(tree, ARM_LIMITED)
    m = np.eye(4)
    m[:3, 3] = BALL_AT
    world = collision.CollisionWorld([(collision.Sphere(BALL_RADIUS), _base_pose("ball", m))])
    rng = np.random.default_rng(0)
    n = 64
    start = np.stack(
        [rng.uniform(-0.8, -0.5, n), rng.uniform(0.6, 0.9, n), rng.uniform(0.3, 0.6, n)], -1
    ).astype(np.float32)
    goal_q = start * np.array([-1.0, 1.0, 1.0], np.float32)  # mirrored across the ball
    # problems whose ends are clear and whose joint-space line runs through the ball
    ends = np.asarray(model.distances(np.stack([start, goal_q]), world)).min(axis=(0, -1))
    halfway = np.asarray(model.distances(0.5 * (start + goal_q), world)).min(axis=-1)
    keep = np.flatnonzero((ends > 0.03) & (halfway < -0.02))[:6]
    start, goal_q = start[keep], goal_q[keep]
    return tree, model, world, start, goal_q


def _tip_position(tree, q):
    tip = tree.forward_kinematics(jnp.asarray(q))["tip"]
    return gs.Position(
        gs.PositionCoordinatesSemantics("tip", "tip", "base", "base", "base"),
        tip.coordinates.translation(),
    )


def _coal_least(model, q):
    """The least signed distance robot–ball by coal, placements by pinocchio (float64)."""
    pmodel = pin.buildModelFromXML(ARM_LIMITED)
    data = pmodel.createData()
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    ball = coal.Sphere(BALL_RADIUS)
    ball_at = coal.Transform3s(np.eye(3), np.asarray(BALL_AT))
    least = np.inf
    for configuration in np.asarray(q, float):
        pin.framesForwardKinematics(pmodel, data, configuration)
        for link, shape, pose in model.geometry:
            placement = data.oMf[pmodel.getFrameId(link)].homogeneous @ np.asarray(
                pose.coordinates.as_matrix(), float
            )
            result = coal.DistanceResult()
            least = min(
                least,
                coal.distance(
                    _coal(shape),
                    coal.Transform3s(placement[:3, :3], placement[:3, 3]),
                    ball,
                    ball_at,
                    request,
                    result,
                ),
            )
    return least


def test_trajectory_goes_around_the_obstacle(scene):
    tree, model, world, start, goal_q = scene
    # the joint-space line collides: the obstacle is in the way of every problem
    halfway = 0.5 * (start + goal_q)
    assert all(_coal_least(model, h[None]) < 0 for h in halfway)
    goal = _tip_position(tree, goal_q)
    avoid = solvers.CollisionAvoidance(model, world, margin=MARGIN)
    trajectory = solvers.solve_trajectory(
        tree, [(-1, goal), (None, avoid)], start, num_steps=STEPS, duration=DURATION
    )
    q = np.asarray(trajectory.q, float)
    assert q.shape == (len(start), STEPS, tree.dof)
    assert trajectory.qdot.shape == q.shape
    assert trajectory.distances.shape == (len(start), STEPS, len(avoid.pairs))
    np.testing.assert_allclose(
        np.asarray(trajectory.times), np.linspace(0.0, DURATION, STEPS), rtol=1e-6
    )
    np.testing.assert_allclose(q[:, 0], start, atol=1e-6)
    converged = np.asarray(trajectory.converged)
    assert converged.mean() >= 5 / 6
    dt = DURATION / (STEPS - 1)
    pmodel = pin.buildModelFromXML(ARM_LIMITED)
    data = pmodel.createData()
    tip = pmodel.getFrameId("tip")
    for k in np.flatnonzero(converged):
        # the goal by pinocchio's forward kinematics, at the last step
        pin.framesForwardKinematics(pmodel, data, q[k, -1])
        reached = data.oMf[tip].translation
        wanted = np.asarray(goal.coordinates[k], float)
        assert np.linalg.norm(reached - wanted) <= 1e-3
        # clear of the ball by coal at every step and halfway between steps
        middle = 0.5 * (q[k, 1:] + q[k, :-1])
        assert _coal_least(model, np.concatenate([q[k], middle])) >= MARGIN - 1e-3
        # within the velocity limits and the position limits
        assert np.max(np.abs(np.diff(q[k], axis=0)) / dt) <= VELOCITY * (1 + 1e-4)
        assert np.all(q[k] >= tree.lower - 1e-6) and np.all(q[k] <= tree.upper + 1e-6)
    # the reported errors are the achieved ones
    assert np.all(np.asarray(trajectory.target_position_errors)[converged] <= 1e-3)
    assert np.all(np.asarray(trajectory.max_velocity_ratio)[converged] <= 1 + 1e-4)


def test_velocity_limits_bound_the_motion(scene):
    """A goal too far for the duration at the velocity limit is not reported converged; with
    time enough it is, and every step's speed is within the limit."""
    tree, _, _, start, goal_q = scene
    start, goal_q = start[:2], goal_q[:2]
    goal = _tip_position(tree, goal_q)
    travel = np.max(np.abs(goal_q - start), axis=-1)  # rad, the largest joint move
    short = float(0.5 * travel.min() / VELOCITY)  # half the time the limit allows
    hurried = solvers.solve_trajectory(tree, [(-1, goal)], start, num_steps=8, duration=short)
    assert not np.any(np.asarray(hurried.converged))
    assert np.all(np.asarray(hurried.max_velocity_ratio) > 1.0)
    # one problem, unbatched: unbatched results
    relaxed = solvers.solve_trajectory(
        tree, [(-1, _tip_position(tree, goal_q[0]))], start[0], num_steps=8, duration=4.0
    )
    assert relaxed.q.shape == (8, 3) and relaxed.converged.shape == ()
    assert bool(relaxed.converged)
    q = np.asarray(relaxed.q, float)[None]
    assert np.max(np.abs(np.diff(q, axis=1))) / (4.0 / 7) <= VELOCITY * (1 + 1e-4)
    # a smooth trajectory eases in and out (rest at the ends): the first and last moves are
    # the smallest
    speed = np.abs(np.diff(q, axis=1)).max(axis=-1)
    assert np.all(speed[:, 0] < speed.max(axis=1)) and np.all(speed[:, -1] < speed.max(axis=1))


def test_targets_at_intermediate_steps_and_batch_shapes(scene):
    tree, _, _, start, goal_q = scene
    via_q = 0.5 * (start[:4] + goal_q[:4]) + np.array([0.0, -0.3, 0.0], np.float32)
    start = start[:4].reshape(2, 2, 3)
    via = _tip_position(tree, via_q.reshape(2, 2, 3))
    goal = _tip_position(tree, goal_q[:4].reshape(2, 2, 3))
    trajectory = solvers.solve_trajectory(
        tree, [(5, via), (-1, goal)], start, num_steps=10, duration=3.0
    )
    assert trajectory.q.shape == (2, 2, 10, 3)
    assert trajectory.converged.shape == (2, 2)
    assert trajectory.target_position_errors.shape == (2, 2, 2)
    assert np.all(np.asarray(trajectory.converged))
    reached = tree.forward_kinematics(trajectory.q[:, :, 5])["tip"].coordinates.translation()
    np.testing.assert_allclose(np.asarray(reached), np.asarray(via.coordinates), atol=1e-3)


def test_bad_inputs_are_refused(scene):
    tree, model, world, start, goal_q = scene
    goal = _tip_position(tree, goal_q[0])
    q0 = start[0]
    run = solvers.solve_trajectory
    with pytest.raises(ValueError, match="num_steps must be an integer >= 2"):
        run(tree, [(-1, goal)], q0, num_steps=1, duration=1.0)
    with pytest.raises(ValueError, match="duration must be a finite number of seconds > 0"):
        run(tree, [(-1, goal)], q0, num_steps=4, duration=0.0)
    with pytest.raises(ValueError, match="step 0, q_start, which is fixed"):
        run(tree, [(0, goal)], q0, num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match="out of range for num_steps=4"):
        run(tree, [(4, goal)], q0, num_steps=4, duration=1.0)
    with pytest.raises(TypeError, match=r"waypoints\[0\] must be a \(step, target\) pair"):
        run(tree, [goal], q0, num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match="no target to reach"):
        run(tree, [(None, solvers.CollisionAvoidance(model, world))], q0, num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match=r"q_start must have shape \(3,\)"):
        run(tree, [(-1, goal)], q0[:2], num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match="outside the joint limits"):
        run(tree, [(-1, goal)], np.array([0.0, 3.0, 0.0]), num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match="non-finite"):
        run(tree, [(-1, goal)], np.array([0.0, np.nan, 0.0]), num_steps=4, duration=1.0)
    with pytest.raises(ValueError, match="two|one CollisionAvoidance"):
        avoid = solvers.CollisionAvoidance(model, world)
        run(tree, [(-1, goal), (None, avoid), (2, avoid)], q0, num_steps=4, duration=1.0)
    elsewhere = gs.Position(
        gs.PositionCoordinatesSemantics("tip", "tip", "world", "world", "world"),
        goal.coordinates,
    )
    with pytest.raises(gs.SemanticError):
        run(tree, [(-1, elsewhere)], q0, num_steps=4, duration=1.0)
    with pytest.raises(TypeError, match="unknown trajectory options"):
        run(tree, [(-1, goal)], q0, num_steps=4, duration=1.0, max_iteration=3)
    with pytest.raises(ValueError, match="velocity_scale"):
        solvers.TrajectoryOptions(velocity_scale=0.0)
    with pytest.raises(ValueError, match="not joints of the model"):
        run(tree, [(-1, goal)], q0, num_steps=4, duration=1.0, locked_joints=("elbow",))


@pytest.mark.parametrize("joints", [3, 10])
@pytest.mark.parametrize("band", [1, 3])
@pytest.mark.parametrize("coupled", [False, True])
def test_block_banded_solve_equals_the_dense_solve(joints, band, coupled, x64):
    """`solvers._banded.solve` (both its unrolled path, n <= 8, and its blocked one) against
    numpy's dense solve of the same SPD matrix."""
    from solvers import _banded

    rng = np.random.default_rng(joints + 10 * band + 100 * coupled)
    batch, steps = 2, 7
    a = rng.normal(size=(batch, steps, joints, joints))
    diagonal = a @ np.swapaxes(a, -1, -2) + 4 * joints * np.eye(joints)
    off = 0.3 * rng.normal(size=(batch, steps, band, joints))
    for k in range(band):
        off[:, : k + 1, k] = 0.0  # no block before the first step
    first = 0.2 * rng.normal(size=(batch, steps, joints, joints)) if coupled else None
    if first is not None:
        first[:, 0] = 0.0
    rhs = rng.normal(size=(batch, steps, joints))
    h = _banded.dense(diagonal, off, first)
    assert np.all(np.linalg.eigvalsh(h) > 0)
    expected = np.linalg.solve(h, rhs.reshape(batch, -1, 1))[..., 0].reshape(rhs.shape)
    got = _banded.solve(
        jnp.asarray(diagonal),
        jnp.asarray(off),
        jnp.asarray(rhs),
        None if first is None else jnp.asarray(first),
    )
    np.testing.assert_allclose(np.asarray(got), expected, rtol=1e-9, atol=1e-10)
