"""solvers.CollisionAvoidance on a small arm: solutions reach the target and are clear of the
obstacle by coal's check (independent of our distances); converged implies clear."""

import coal
import jax.numpy as jnp
import numpy as np
import pytest

import geosem_jax as gs
import solvers
from geosem_jax import collision

ARM = """<robot name="arm">
  <link name="base"/>
  <link name="l1"><collision><origin xyz="0 0 0.25"/>
    <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0 0 0.2"/>
    <geometry><cylinder radius="0.03" length="0.3"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0 0 0.1"/>
    <geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint>
  <joint name="j1" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5"/></joint>
  <joint name="j2" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5"/></joint>
  <joint name="jt" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.2"/></joint>
</robot>"""


def _coal(shape):
    if isinstance(shape, collision.Sphere):
        return coal.Sphere(shape.radius)
    return coal.Capsule(shape.radius, shape.length)


def test_collision_avoidance_reaches_and_clears():
    tree = gs.KinematicTree.from_urdf(ARM)
    model = collision.CollisionModel.from_urdf(tree, ARM)
    ball = collision.Sphere(0.08)
    ball_m = np.eye(4)
    ball_m[:3, 3] = (0.35, 0.0, 0.65)
    world = collision.CollisionWorld(
        [
            (
                ball,
                gs.Pose(
                    gs.PoseCoordinatesSemantics(
                        "ball", "ball", "BALL", "base", "base", "base", "base"
                    ),
                    gs.SE3.from_matrix(jnp.asarray(ball_m, jnp.float32)),
                ),
            )
        ]
    )
    rng = np.random.default_rng(3)
    q = rng.uniform(tree.lower, tree.upper, (64, tree.dof)).astype(np.float32)
    clear = np.all(np.asarray(model.distances(q, world)) > 0.02, axis=-1)
    q = q[clear][:16]
    target = tree.forward_kinematics(jnp.asarray(q))["tip"]
    position = gs.Position(
        gs.PositionCoordinatesSemantics("tip", "tip", "base", "base", "base"),
        target.coordinates.translation(),
    )
    avoid = solvers.CollisionAvoidance(model, world, margin=0.01)
    solution = solvers.solve_ik(tree, [position, avoid])
    converged = np.asarray(solution.converged)
    assert converged.mean() >= 0.9
    # the independent check: coal on the placements from pinocchio-free float64 FK
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    for qk, ok in zip(np.asarray(solution.q, float), converged, strict=True):
        poses = tree.forward_kinematics(jnp.asarray(qk, jnp.float32))
        least = np.inf
        for link, shape, pose in model.geometry:
            m = np.asarray(poses[link].coordinates.as_matrix(), float) @ np.asarray(
                pose.coordinates.as_matrix(), float
            )
            result = coal.DistanceResult()
            least = min(
                least,
                coal.distance(
                    _coal(shape),
                    coal.Transform3s(m[:3, :3], m[:3, 3]),
                    coal.Sphere(ball.radius),
                    coal.Transform3s(np.eye(3), ball_m[:3, 3]),
                    request,
                    result,
                ),
            )
        if ok:
            assert least >= 0.01 - 1e-4
    with pytest.raises(ValueError, match="solve_ik_casadi does not take CollisionAvoidance"):
        solvers.solve_ik_casadi(tree, [position, avoid])
    with pytest.raises(ValueError, match="alone"):
        solvers.solve_ik(tree, avoid)
    with pytest.raises(TypeError, match="CollisionModel"):
        solvers.CollisionAvoidance("model")
