"""The paper's running example, end to end: a robot spray-paints a cylinder.

1. The four use cases of the paper (Listings 1-8): coordinate calculations, semantics
   checking, coordinate semantics checking, and both together, with the paper's numbers.
2. The joint angles for the resulting end-effector pose Pose({e}|E,{b}|B), solved by the
   gradient-based JAX solver and by IPOPT through CasADi, verified by forward kinematics.

Run: ``python examples/spray_painting.py [--plot FILE.png]``.
"""

import argparse
import time
from typing import Any

import jax
import numpy as np

import geosem_jax as gs

jax.config.update("jax_enable_x64", True)  # the paper's KDL computes in double precision


# The coordinates of Listing 1 (KDL Rotation::EulerZYX and Vector).
COORD_ROT_O1_B = (0.0, 0.0, 0.0)
COORD_POS_O1_B = np.array([-0.5, 0.5, 0.5])
COORD_ROT_O2_E = (0.0, 0.0, 0.0)
COORD_POS_O2_E = np.array([0.0, 0.0, 0.1])
COORD_ROT_O2_O1 = (0.0, -np.pi / 2, 0.0)
COORD_POS_O2_O1 = np.array([0.5, 0.0, 0.0])


def use_case_1_coordinate_calculations() -> gs.SE3:
    """Listing 1/2: bare SE3 coordinates; the multiplication order is the programmer's job."""
    print("=== Use case 1: coordinate calculations ===")
    print("//Construction of poses")
    pose_o1_b = gs.SE3.from_euler_zyx(*COORD_ROT_O1_B, translation=COORD_POS_O1_B)
    pose_o2_e = gs.SE3.from_euler_zyx(*COORD_ROT_O2_E, translation=COORD_POS_O2_E)
    pose_o2_o1 = gs.SE3.from_euler_zyx(*COORD_ROT_O2_O1, translation=COORD_POS_O2_O1)
    print(f"Result: poseO1_B = {gs.format_kdl(pose_o1_b)}")
    print(f"Result: poseO2_E = {gs.format_kdl(pose_o2_e)}")
    print(f"Result: poseO2_O1 = {gs.format_kdl(pose_o2_o1)}")
    print("//Step1: Determine poseE_O2 by inverting poseO2_E")
    pose_e_o2 = pose_o2_e.inverse()
    print(f"Result: poseE_O2 = {gs.format_kdl(pose_e_o2)}")
    print("//Step2: Determine poseE_O1 by composing poseE_O2 and poseO2_O1")
    pose_e_o1 = pose_o2_o1 @ pose_e_o2
    print(f"Result: poseE_O1 = {gs.format_kdl(pose_e_o1)}")
    print("//Step3: Determine poseE_B by composing poseE_O1 and poseO1_B")
    pose_e_b = pose_o1_b @ pose_e_o1
    print(f"Result: poseE_B = {gs.format_kdl(pose_e_b)}")
    return pose_e_b


def use_case_2_semantics_checking() -> gs.PoseSemantics:
    """Listing 3/4: semantics only; results inferred, every operation checked."""
    print("=== Use case 2: semantics checking ===")
    print("//Construction of poses")
    pose_o1_b = gs.PoseSemantics("o1", "o1", "O1", "b", "b", "B")
    pose_o2_e = gs.PoseSemantics("o2", "o2", "O2", "e", "e", "E")
    pose_o2_o1 = gs.PoseSemantics("o2", "o2", "O2", "o1", "o1", "O1")
    print(f"Result: poseO1_B = {pose_o1_b}")
    print(f"Result: poseO2_E = {pose_o2_e}")
    print(f"Result: poseO2_O1 = {pose_o2_o1}")
    return _solution_outline(pose_o1_b, pose_o2_e, pose_o2_o1)


def use_case_3_coordinate_semantics_checking() -> gs.PoseCoordinatesSemantics:
    """Listing 5/6: semantics plus coordinate frames, still without numbers."""
    print("=== Use case 3: coordinate semantics checking ===")
    print("//Construction of poses")
    pose_o1_b = gs.PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "b")
    pose_o2_e = gs.PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "e")
    pose_o2_o1 = gs.PoseCoordinatesSemantics("o2", "o2", "O2", "o1", "o1", "O1", "o1")
    print(f"Result: poseO1_B = {pose_o1_b}")
    print(f"Result: poseO2_E = {pose_o2_e}")
    print(f"Result: poseO2_O1 = {pose_o2_o1}")
    return _solution_outline(pose_o1_b, pose_o2_e, pose_o2_o1)


def use_case_4_coordinates_and_semantics() -> gs.Pose:
    """Listing 7/8: full poses; the multiplication order is derived from the semantics."""
    print("=== Use case 4: coordinate calculations and coordinate semantics checking ===")
    print("//Construction of poses")
    pose_o1_b = gs.Pose(
        gs.PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "b"),
        gs.SE3.from_euler_zyx(*COORD_ROT_O1_B, translation=COORD_POS_O1_B),
    )
    pose_o2_e = gs.Pose(
        gs.PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "e"),
        gs.SE3.from_euler_zyx(*COORD_ROT_O2_E, translation=COORD_POS_O2_E),
    )
    pose_o2_o1 = gs.Pose(
        gs.PoseCoordinatesSemantics("o2", "o2", "O2", "o1", "o1", "O1", "o1"),
        gs.SE3.from_euler_zyx(*COORD_ROT_O2_O1, translation=COORD_POS_O2_O1),
    )
    print(f"Result: poseO1_B = {pose_o1_b}")
    print(f"Result: poseO2_E = {pose_o2_e}")
    print(f"Result: poseO2_O1 = {pose_o2_o1}")
    return _solution_outline(pose_o1_b, pose_o2_e, pose_o2_o1)


def _solution_outline(pose_o1_b: Any, pose_o2_e: Any, pose_o2_o1: Any) -> Any:
    """Section 2's outline, written once for every level: invert, compose, compose."""
    print("//Step1: Determine poseE_O2 by inverting poseO2_E")
    pose_e_o2 = gs.inverse(pose_o2_e)
    print(f"Result: poseE_O2 = {pose_e_o2}")
    print("//Step2: Determine poseE_O1 by composing poseE_O2 and poseO2_O1")
    pose_e_o1 = gs.compose(pose_o2_o1, pose_e_o2)
    print(f"Result: poseE_O1 = {pose_e_o1}")
    print("//Step3: Determine poseE_B by composing poseE_O1 and poseO1_B")
    pose_e_b = gs.compose(pose_e_o1, pose_o1_b)
    print(f"Result: poseE_B = {pose_e_b}")
    return pose_e_b


def check_without_numbers() -> None:
    """Use cases 2/3 on a whole program: the outline traced by ``gs.check``, no arithmetic."""
    print("=== The whole outline checked without numbers (gs.check) ===")
    abstract = gs.SE3.abstract()
    poses = (
        gs.Pose(gs.PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "b"), abstract),
        gs.Pose(gs.PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "e"), abstract),
        gs.Pose(gs.PoseCoordinatesSemantics("o2", "o2", "O2", "o1", "o1", "O1", "o1"), abstract),
    )

    def outline(o1_b: gs.Pose, o2_e: gs.Pose, o2_o1: gs.Pose) -> gs.Relation:
        return gs.compose(gs.compose(o2_o1, o2_e.inverse()), o1_b)

    def wrong_outline(o1_b: gs.Pose, o2_e: gs.Pose, o2_o1: gs.Pose) -> gs.Relation:
        return gs.compose(gs.compose(o2_o1, o2_e), o1_b)  # forgot the inverse

    verdict = gs.check(outline, *poses)
    print(f"Verdict of the outline: {verdict}; result {verdict.output.semantics}")
    verdict = gs.check(wrong_outline, *poses)
    print(f"Verdict of the outline without the inverse: {verdict}")


def solve_joint_angles(pose_e_b: gs.Pose) -> tuple[np.ndarray, gs.KinematicChain]:
    """The joint angles for Pose({e}|E,{b}|B), by both solvers, verified by forward kinematics."""
    import solvers

    print("=== Inverse kinematics of the spray robot for poseE_B ===")
    chain = gs.examples_data.spray_robot_chain()
    print(f"Robot: {chain}")
    print(f"Target semantics expected by the solvers: {chain.pose_semantics()}")
    solutions = {}
    for name, solve in (
        ("solve_ik (JAX, LM)", solvers.solve_ik),
        ("solve_ik_casadi (IPOPT)", solvers.solve_ik_casadi),
    ):
        solution = solve(chain, pose_e_b)  # compiles / builds the NLP once
        jax.block_until_ready(solution.q)
        started = time.perf_counter()
        solution = solve(chain, pose_e_b)
        jax.block_until_ready(solution.q)
        elapsed = time.perf_counter() - started
        solutions[name] = solution
        q = np.asarray(solution.q)
        print(f"{name}: q = [{', '.join(f'{v:.6f}' for v in q)}]")
        print(
            f"  converged={bool(solution.converged)}"
            f"  position error={float(solution.position_error):.3g} m"
            f"  rotation error={float(solution.rotation_error):.3g} rad"
            f"  iterations={int(solution.iterations)}  solve time={elapsed * 1e3:.3f} ms"
        )
        # Verify independently: FK of the joints, composed with the inverse target, is identity.
        achieved = chain.pose(solution.q)
        error = (pose_e_b.inverse() @ achieved).coordinates.log()
        assert solution.converged, f"{name} did not reach the spray pose"
        assert float(np.linalg.norm(error)) < 1e-6, error
        print(f"  FK check: {achieved}")
    wrong = pose_e_b.inverse()
    try:
        solvers.solve_ik(chain, wrong)
    except gs.SemanticError as error:
        print(
            f"An inverted target is refused before any numeric work:\n{error.level} output: {error}"
        )
    solve_nozzle_axis(chain, pose_e_b, np.asarray(solutions["solve_ik (JAX, LM)"].q))
    return np.asarray(solutions["solve_ik (JAX, LM)"].q), chain


def solve_nozzle_axis(chain: gs.KinematicChain, pose_e_b: gs.Pose, q_pose: np.ndarray) -> None:
    """The spray task as it is: nozzle (e's z axis, through {o2}) on the line, roll free.

    Solved as a ``solvers.AxisTarget`` from the robot's current joints (the full-pose solution
    with the last wrist turned by 0.8 rad); among the solutions the one nearest them is
    returned, so the wrist need not turn back.
    """
    import solvers

    q_now = q_pose + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.8])
    target = solvers.AxisTarget(pose_e_b, axis=(0.0, 0.0, 1.0))
    for name, solve in (
        ("solve_ik (JAX, LM)", solvers.solve_ik),
        ("solve_ik_casadi (IPOPT)", solvers.solve_ik_casadi),
    ):
        solution = solve(chain, target, q_now)
        q = np.asarray(solution.q)
        joints = ", ".join(f"{v:.6f}" for v in q)
        print(f"AxisTarget (nozzle axis fixed, roll free) by {name}: q = [{joints}]")
        print(
            f"  converged={bool(solution.converged)}"
            f"  position error={float(solution.position_error):.3g} m"
            f"  nozzle axis error={float(solution.rotation_error):.3g} rad"
            f"  |q - q_now|={np.linalg.norm(q - q_now):.3f} (full pose: "
            f"{np.linalg.norm(q_pose - q_now):.3f})"
        )
        assert solution.converged, f"{name} did not reach the nozzle line"


BASE_IN_WORLD = np.array([0.0, 0.0, 0.2])  # the robot stands on a 0.2 m pedestal


def scene_graph(pose_e_b: gs.Pose) -> gs.FrameGraph:
    """The scene as a frame graph: world, robot base, cylinder, nozzle; the IK target from it."""
    print("=== The scene as a frame graph ===")
    base = gs.Pose(
        gs.PoseCoordinatesSemantics("b", "b", "B", "w", "w", "W", "w"),
        gs.SE3.from_translation(BASE_IN_WORLD),
    )
    data = gs.examples_data
    scene = gs.FrameGraph([base, data.pose_o1_b(), data.pose_o2_o1(), data.pose_o2_e()])
    print(scene)
    target = scene.pose("e", "b")  # b -> o1 -> o2 -> e, composed and checked by the graph
    print(f"IK target looked up from the graph: {target}")
    error = (gs.inverse(pose_e_b) @ target).coordinates.log()
    assert float(np.linalg.norm(error)) < 1e-12, error
    return scene


def plot(path: str, chain: gs.KinematicChain, q: np.ndarray, scene: gs.FrameGraph) -> None:
    """Draw the robot at ``q``, the cylinder and the frames {w}, {b}, {e}, {o1}, {o2}.

    Everything is looked up in a frame graph of the scene with the robot added at ``q``
    (the painted pose {o2} w.r.t. {o1} is left out: the solved robot closes that loop).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    edges = [e for e in scene.edges if e.semantics != gs.examples_data.pose_o2_o1().semantics]
    solved = gs.FrameGraph(edges).add_robot(chain, q)
    painted = solved.pose("o2", "o1")  # read back at the solved joints: the task's pose
    task = scene.pose("o2", "o1")
    error = (gs.inverse(task) @ painted).coordinates.log()
    assert float(np.linalg.norm(error)) < 1e-6, error

    def world(frame: Any) -> gs.SE3:
        return solved.pose(frame, "w").coordinates

    links = [chain.labels[link][0] for link in chain.links]
    origins = np.array([np.asarray(world(link).translation()) for link in links])
    # The cylinder's axis is the z axis of {o1}; the painted frame {o2} lies on its surface.
    o2_in_o1 = np.asarray(task.coordinates.translation())
    radius = float(np.hypot(o2_in_o1[0], o2_in_o1[1]))
    angle, height = np.meshgrid(np.linspace(0, 2 * np.pi, 241), np.linspace(-0.3, 0.3, 25))
    local = np.stack([radius * np.cos(angle), radius * np.sin(angle), height], axis=-1)
    surface = np.asarray(world("o1").apply(local))
    nozzle, painted_point = (np.asarray(world(f).translation()) for f in ("e", "o2"))

    def draw(ax: Any, frames: dict[str, tuple[float, tuple[float, float, float]]]) -> None:
        """The robot, the cylinder, the spray {e} -> {o2} (along z of {e}) and each frame's
        axes (x red, y green, z blue) with its label at the end of a leader line; all clipped
        to the axes' limits (set before)."""
        clip = {"axlim_clip": True}
        ax.plot(*origins.T, "-o", color="0.3", linewidth=4, markersize=5, **clip)
        ax.plot_surface(*np.moveaxis(surface, -1, 0), color="tab:orange", alpha=0.2, **clip)
        ax.plot(*np.stack([nozzle, painted_point]).T, "--", color="tab:purple", lw=3, **clip)
        for name, (length, offset) in frames.items():
            pose = world(name)
            origin = np.asarray(pose.translation())
            axes = np.asarray(pose.rotation().as_matrix())
            for k, color in enumerate(("tab:red", "tab:green", "tab:blue")):
                ax.quiver(*origin, *(length * axes[:, k]), color=color, linewidth=2)
            anchor = origin + np.asarray(offset)
            ax.plot(*np.stack([origin, anchor]).T, color="0.5", linewidth=0.8)
            ax.text(*anchor, f"{{{name}}}", fontsize=12, ha="center", va="center")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.view_init(elev=22, azim=-60)

    def frame_box(ax: Any, low: np.ndarray, high: np.ndarray) -> None:
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_zlim(low[2], high[2])
        ax.set_box_aspect(tuple(high - low))  # equal scale on the three axes
        ax.locator_params(nbins=5)

    fig = plt.figure(figsize=(13, 6.5))
    overview = fig.add_subplot(1, 2, 1, projection="3d")
    points = np.concatenate([origins, surface.reshape(-1, 3), painted_point[None]])
    low, high = points.min(axis=0) - 0.05, points.max(axis=0) + 0.05
    frame_box(overview, np.array([low[0], low[1], 0.0]), high)
    draw(
        overview,
        {
            "w": (0.12, (-0.15, -0.05, 0.12)),
            "b": (0.12, (0.15, 0.1, 0.08)),
            "o1": (0.12, (-0.15, 0.05, 0.15)),
            "e": (0.06, (0.15, 0.0, -0.15)),
        },
    )
    overview.set_title("the robot at the solved joints, the cylinder, frames in {w}")
    # The nozzle close up: {e} and {o2} are 0.1 m apart, too close to read in the overview.
    close_up = fig.add_subplot(1, 2, 2, projection="3d")
    centre = (nozzle + painted_point) / 2
    frame_box(close_up, centre - 0.1, centre + 0.1)
    draw(close_up, {"e": (0.04, (0.05, -0.03, -0.04)), "o2": (0.04, (-0.05, 0.03, 0.05))})
    close_up.set_title("close up: the spray from the nozzle {e} to the painted frame {o2}")
    legend = [
        Line2D([], [], color="0.3", linewidth=4, marker="o", label="spray robot (link origins)"),
        Line2D([], [], color="tab:purple", linestyle="--", linewidth=3, label="spray {e} → {o2}"),
        Patch(color="tab:orange", alpha=0.3, label="cylinder (axis: z of {o1})"),
        Line2D([], [], color="tab:red", linewidth=2, label="frame axis x"),
        Line2D([], [], color="tab:green", linewidth=2, label="frame axis y"),
        Line2D([], [], color="tab:blue", linewidth=2, label="frame axis z"),
    ]
    fig.legend(handles=legend, loc="lower center", ncol=6, fontsize=10)
    fig.suptitle("Spray painting: the pose of the paper's running example, solved by IK")
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    fig.savefig(path, dpi=120)
    print(f"Plot written to {path}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", metavar="FILE.png", help="draw the robot, cylinder and frames")
    args = parser.parse_args(argv)

    with gs.print_checks():
        use_case_1_coordinate_calculations()
        use_case_2_semantics_checking()
        use_case_3_coordinate_semantics_checking()
        pose_e_b = use_case_4_coordinates_and_semantics()
    check_without_numbers()
    scene = scene_graph(pose_e_b)
    q, chain = solve_joint_angles(scene.pose("e", "b"))
    if args.plot:
        plot(args.plot, chain, q, scene)


if __name__ == "__main__":
    main()
