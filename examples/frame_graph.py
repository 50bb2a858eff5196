"""A frame graph: a camera on the robot's wrist watches an object carried through the world.

The scene: the spray robot stands in the world {w}; a camera {cam} is mounted on its wrist
link; an object {obj} moves through the world along a time-stamped trajectory (a conveyor
log). The graph answers "where is the object as the camera sees it, at time t" — path found
and semantics checked while JAX traces, the pose interpolated along the SE3 geodesic,
jit-compiled, batched over times, differentiable in t — and catches the common mistakes.

Run: ``python examples/frame_graph.py``.
"""

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs

jax.config.update("jax_enable_x64", True)

S = gs.PoseCoordinatesSemantics


def build_scene() -> gs.FrameGraph:
    chain = gs.examples_data.spray_robot_chain()
    q = jnp.array([0.3, -1.2, 1.4, -1.8, -1.57, 0.0])
    base = gs.Pose(S("b", "b", "B", "w", "w", "W", "w"), gs.SE3.from_translation([0.0, 0.0, 0.2]))
    # The camera looks along its z axis; mounted 5 cm off the wrist, tilted by 30 degrees.
    camera = gs.Pose(
        S("cam", "cam", "CAM", "wrist_3_link", "wrist_3_link", "wrist_3_link", "wrist_3_link"),
        gs.SE3.from_rpy(np.pi / 6, 0.0, 0.0, translation=[0.0, 0.05, 0.0]),
    )
    # The conveyor log: the object at 5 time stamps (s), sliding along y and turning about z.
    times = jnp.array([0.0, 1.0, 2.0, 3.0, 4.0])
    yaw = 0.25 * times
    xyz = jnp.stack([0.6 + 0.0 * times, -0.4 + 0.2 * times, 0.3 + 0.0 * times], axis=-1)
    zero = jnp.zeros_like(times)
    trajectory = gs.PoseTrajectory(
        times,
        gs.Pose(S("obj", "obj", "OBJ", "w", "w", "W", "w"), gs.SE3.from_rpy(zero, zero, yaw, xyz)),
    )
    return gs.FrameGraph([base, camera, trajectory]).add_robot(chain, q)


def main() -> None:
    scene = build_scene()
    print("=== The scene ===")
    print(scene)

    print("=== What the camera sees ===")
    seen, valid = scene.pose("obj", "cam", time=1.5)
    print(f"Pose of the object in the camera at t = 1.5 s (valid={bool(valid)}): {seen}")
    # The same by hand: wrist in world, camera on wrist, object in world at t (interpolated).
    wrist = scene.pose("wrist_3_link", "w")
    obj_w, _ = scene.edges[2].at(1.5)
    by_hand = gs.compose(gs.inverse(gs.compose(wrist, scene.edges[1])), obj_w)
    error = (gs.inverse(by_hand) @ seen).coordinates.log()
    assert float(jnp.linalg.norm(error)) < 1e-12, error
    print(f"Composed by hand (wrist, mount, inverse, object at t): {by_hand.semantics} - equal")

    @jax.jit
    def in_camera(graph: gs.FrameGraph, t: jax.Array) -> tuple[gs.Pose, jax.Array]:
        return graph.pose("obj", "cam", time=t)

    t = jnp.linspace(0.0, 5.0, 6)
    poses, valid = in_camera(scene, t)
    for k in range(len(t)):
        position = np.round(np.asarray(poses.coordinates.translation()[k]), 4)
        print(f"t = {float(t[k]):.1f} s: object at {position} in {{cam}}, valid={bool(valid[k])}")
    print("(t = 5 s lies after the last stamp: the pose holds the last sample, valid=False)")

    def position_in_camera(t: jax.Array) -> jax.Array:
        return scene.pose("obj", "cam", time=t)[0].coordinates.translation()

    # (Close to the belt velocity below, not equal: between two samples the object follows
    # the SE3 geodesic, a screw motion, while it turns.)
    velocity = jax.jacfwd(position_in_camera)(2.5)
    print(f"d/dt of the object's position in {{cam}} at t = 2.5 s: {np.round(velocity, 4)} m/s")

    print("=== Vectors re-expressed with the graph's orientations ===")
    belt = gs.LinearVelocity(
        gs.LinearVelocityCoordinatesSemantics("obj", "OBJ", "W", "w"), [0, 0.2, 0]
    )
    in_cam = scene.express(belt, "cam")
    r_cam_w = np.asarray(scene.pose("w", "cam").coordinates.rotation().as_matrix())
    assert np.allclose(np.asarray(in_cam), r_cam_w @ np.asarray(belt), atol=1e-12)
    print(
        f"The belt velocity {belt.semantics} in the camera: {in_cam.semantics} = "
        f"{np.round(np.asarray(in_cam), 4)} (= R_cam_w @ v)"
    )

    print("=== Common mistakes, caught ===")
    try:
        scene.pose("obj", "camera", time=1.0)
    except gs.FrameLookupError as err:
        print(f"A misspelt frame: {err}")
    detection = gs.Pose(S("obj", "obj", "OBJ", "cam", "cam", "CAM", "cam"), seen.coordinates)
    try:
        scene.add(detection)
    except gs.SemanticError as err:
        print(f"A detection added as a second parent of the object: {err}")
    try:
        gs.compose(scene.edges[1], obj_w)  # the camera mount and the object: no common frame
    except gs.SemanticError as err:
        print(f"Composing poses that do not chain: {err}")


if __name__ == "__main__":
    main()
