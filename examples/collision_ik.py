"""A Panda reaching into a shelf: collision-aware IK with semantic obstacles.

    python examples/collision_ik.py [--plot FILE.png]

Loads the Panda of example-robot-data (its collision meshes become bounding capsules, its
SRDF says which neighbours never collide), places a shelf and a table w.r.t. the robot's
base with semantic Poses, solves a grasp pose inside the shelf with and without
``solvers.CollisionAvoidance``, and checks both answers with coal, independently of our
distances. Then plans the motion into the shelf with ``solvers.solve_trajectory``: 32 steps
from a start configuration to the grasp, clear of the shelf at every step and halfway between
steps, within the URDF's joint velocity limits, checked by coal again. ``--plot`` draws the
robot's capsules at the grasp, the obstacles, and the hand's path along the planned
trajectory and along the joint-space line (which runs through the shelf).
"""

import argparse
import os
import sys
import time

import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
import solvers
from geosem_jax import collision

BASE = "panda_link0"


def panda_paths() -> tuple[str, str]:
    share = os.path.join(
        sys.prefix,
        "lib",
        f"python{sys.version_info.major}.{sys.version_info.minor}",
        "site-packages",
        "cmeel.prefix",
        "share",
        "example-robot-data",
        "robots",
        "panda_description",
    )
    return os.path.join(share, "urdf", "panda.urdf"), os.path.join(share, "srdf", "panda.srdf")


def placed(name: str, xyz: tuple[float, float, float]) -> gs.Pose:
    """An obstacle's frame w.r.t. the robot's base frame."""
    semantics = gs.PoseCoordinatesSemantics(name, name, name.upper(), BASE, BASE, BASE, BASE)
    return gs.Pose(semantics, gs.SE3.from_translation(jnp.asarray(xyz, jnp.float32)))


def shelf() -> collision.CollisionWorld:
    """A shelf in front of the robot (two boards, two sides, a back) and the table."""
    return collision.CollisionWorld(
        [
            (collision.Box((0.15, 0.3, 0.01)), placed("board_low", (0.6, 0.0, 0.3))),
            (collision.Box((0.15, 0.3, 0.01)), placed("board_high", (0.6, 0.0, 0.7))),
            (collision.Box((0.15, 0.01, 0.2)), placed("side_left", (0.6, 0.3, 0.5))),
            (collision.Box((0.15, 0.01, 0.2)), placed("side_right", (0.6, -0.3, 0.5))),
            (collision.Box((0.01, 0.3, 0.2)), placed("back", (0.76, 0.0, 0.5))),
            (collision.HalfSpace(), placed("table", (0.0, 0.0, -0.01))),
        ]
    )


def coal_min_distance(
    model: collision.CollisionModel, world: collision.CollisionWorld, q: np.ndarray
) -> float:
    """The least signed distance of the model's pairs at ``q``, by coal on pinocchio's link
    placements (independent of geosem_jax's distances)."""
    import coal
    import pinocchio as pin

    urdf, _ = panda_paths()
    pmodel = pin.buildModelFromUrdf(urdf)
    pdata = pmodel.createData()
    pin.framesForwardKinematics(pmodel, pdata, np.append(q, q[-1]))  # finger 2 mimics 1

    def coal_shape(shape):
        if isinstance(shape, collision.Sphere):
            return coal.Sphere(shape.radius)
        if isinstance(shape, collision.Capsule):
            return coal.Capsule(shape.radius, shape.length)
        if isinstance(shape, collision.Box):
            return coal.Box(2 * np.asarray(shape.half_extents))
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)

    shapes, placements = [], []
    for link, shape, pose in model.geometry:
        link_m = pdata.oMf[pmodel.getFrameId(link)].homogeneous
        shapes.append(shape)
        placements.append(link_m @ np.asarray(pose.coordinates.as_matrix(), float))
    for shape, pose in world.items:
        shapes.append(shape)
        placements.append(np.asarray(pose.coordinates.as_matrix(), float))
    n = len(model.geometry)
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    least = np.inf
    for i, j in model.pairs(world):
        j = n + j[1] if isinstance(j, tuple) else j
        a, b = placements[i], placements[j]
        result = coal.DistanceResult()
        d = coal.distance(
            coal_shape(shapes[i]),
            coal.Transform3s(a[:3, :3], a[:3, 3]),
            coal_shape(shapes[j]),
            coal.Transform3s(b[:3, :3], b[:3, 3]),
            request,
            result,
        )
        least = min(least, d)
    return float(least)


def plot(tree, model, world, trajectory_q, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    q_start, q_goal = trajectory_q[0], trajectory_q[-1]
    poses = tree.forward_kinematics(jnp.asarray(q_goal, jnp.float32))
    for link, shape, pose in model.geometry:
        m = np.asarray(poses[link].coordinates.as_matrix()) @ np.asarray(
            pose.coordinates.as_matrix()
        )
        if isinstance(shape, collision.Capsule):
            half = shape.length / 2
            a, b = m[:3, :3] @ [0, 0, -half] + m[:3, 3], m[:3, :3] @ [0, 0, half] + m[:3, 3]
            ax.plot(
                *np.stack([a, b]).T,
                lw=shape.radius * 200,
                alpha=0.4,
                color="tab:orange",
                solid_capstyle="round",
            )
        else:
            ax.scatter(*m[:3, 3], color="tab:orange", s=4)
    for shape, pose in world.items:
        if not isinstance(shape, collision.Box):
            continue
        c = np.asarray(pose.coordinates.translation())
        h = np.asarray(shape.half_extents)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h + c
        for i in range(8):
            for j in range(i + 1, 8):
                if np.sum(np.abs(corners[i] - corners[j]) > 1e-9) == 1:
                    ax.plot(*corners[[i, j]].T, color="tab:blue", lw=0.8)
    alphas = np.linspace(0.0, 1.0, len(trajectory_q))[:, None]
    line = (1 - alphas) * q_start + alphas * q_goal
    for qs, style, label in (
        (trajectory_q, dict(color="k", lw=1.5), "hand path (solve_trajectory)"),
        (line, dict(color="tab:red", lw=1.0, ls="--"), "hand path (joint-space line)"),
    ):
        hand = np.asarray(
            tree.forward_kinematics(jnp.asarray(qs, jnp.float32))[
                "panda_hand_tcp"
            ].coordinates.translation()
        )
        ax.plot(*hand.T, label=label, **style)
    ax.set_xlim(-0.3, 0.9)
    ax.set_ylim(-0.6, 0.6)
    ax.set_zlim(0.0, 1.2)
    ax.legend()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", metavar="FILE.png")
    args = parser.parse_args(argv)
    urdf, srdf = panda_paths()
    tree = gs.KinematicTree.from_urdf(urdf)
    model = collision.CollisionModel.from_urdf(tree, urdf, srdf=srdf)
    world = shelf()
    print(f"{model}: {len(model.pairs(world))} pairs with the shelf and the table")
    # the grasp: the hand between the boards, pointing into the shelf (+x)
    grasp = gs.Pose(
        tree.pose_semantics("panda_hand_tcp"),
        gs.SE3.from_rotation_translation(
            gs.SO3.from_rpy(0.0, np.pi / 2, 0.0), jnp.asarray([0.6, 0.0, 0.5])
        ),
    )
    options = solvers.IKOptions(locked_joints={"panda_finger_joint1": 0.02})
    plain = solvers.solve_ik(tree, grasp, options=options)
    started = time.perf_counter()
    avoid = solvers.CollisionAvoidance(model, world, margin=0.005)
    solution = solvers.solve_ik(tree, [grasp, avoid], options=options)
    seconds = time.perf_counter() - started
    for name, sol in (("without collisions", plain), ("with CollisionAvoidance", solution)):
        q = np.asarray(sol.q, float)
        print(
            f"{name:>24}: converged={bool(sol.converged)}, position error "
            f"{float(sol.position_error):.1e} m, least distance (coal) "
            f"{coal_min_distance(model, world, q):+.4f} m"
        )
    print(f"collision-aware solve (first call, compile included): {seconds:.1f} s")
    # the motion into the shelf: from a start beside it to the grasp
    start = np.array([-1.2, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8, 0.02], np.float32)
    steps, duration = 32, 4.0
    started = time.perf_counter()
    trajectory = solvers.solve_trajectory(
        tree,
        [(-1, grasp), (None, avoid)],
        start,
        num_steps=steps,
        duration=duration,
        locked_joints=("panda_finger_joint1",),
    )
    seconds = time.perf_counter() - started
    q = np.asarray(trajectory.q, float)
    middle = 0.5 * (q[1:] + q[:-1])
    least = min(coal_min_distance(model, world, c) for c in np.concatenate([q, middle]))
    alphas = np.linspace(0.0, 1.0, 2 * steps - 1)[:, None]
    line = (1 - alphas) * q[0] + alphas * q[-1]
    line_least = min(coal_min_distance(model, world, c) for c in line)
    goal_error = float(trajectory.target_position_errors[0])
    print(
        f"trajectory: {steps} steps over {duration:.0f} s, converged="
        f"{bool(trajectory.converged)}, goal error {goal_error:.1e}"
        f" m, fastest joint at {float(trajectory.max_velocity_ratio):.0%} of its velocity limit,"
        f" least distance (coal, steps and midpoints) {least:+.4f} m"
    )
    print(f"the joint-space line from the start to the grasp: least distance {line_least:+.4f} m")
    print(f"trajectory solve (first call, compile included): {seconds:.1f} s")
    if args.plot:
        plot(tree, model, world, q, args.plot)


if __name__ == "__main__":
    main()
