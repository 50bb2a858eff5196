"""Every example runs, and prints the paper's numbers and messages."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import dynamics_robots
import pytest
import robots

import geosem_jax as gs

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _run(name: str, *args: str, timeout: float = 300) -> str:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    return result.stdout


@pytest.fixture(scope="module")
def spray_plot(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("spray") / "spray.png"


@pytest.fixture(scope="module")
def spray_output(spray_plot: Path) -> str:
    """The main job's output, run once (with its plot) for all the spray tests."""
    return _run("spray_painting.py", "--plot", str(spray_plot))


def test_spray_painting_use_case_1_reproduces_listing_2(spray_output: str) -> None:
    for line in (
        "Result: poseO1_B = [[1,0,0;0,1,0;0,0,1][-0.5,0.5,0.5]]",
        "Result: poseO2_E = [[1,0,0;0,1,0;0,0,1][0,0,0.1]]",
        "Result: poseO2_O1 = [[0,0,-1;0,1,0;1,0,0][0.5,0,0]]",
        "Result: poseE_O2 = [[1,0,0;0,1,0;0,0,1][0,0,-0.1]]",
        "Result: poseE_O1 = [[0,0,-1;0,1,0;1,0,0][0.6,0,0]]",
        "Result: poseE_B = [[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]",
    ):
        assert line in spray_output.splitlines()


def test_spray_painting_use_cases_2_to_4_reproduce_listings_4_6_8(spray_output: str) -> None:
    lines = spray_output.splitlines()
    for line in (
        # Listing 4
        "Result: poseE_O2 = Pose((e,[e])|E,(o2,[o2])|O2)",
        "Semantic output: Pose((o2,[o2])|O2,(e,[e])|E).inverse() is OK.",
        "Semantic output: Composition of Pose((o2,[o2])|O2,(o1,[o1])|O1) and "
        "Pose((e,[e])|E,(o2,[o2])|O2) is OK.",
        "Result: poseE_B = Pose((e,[e])|E,(b,[b])|B)",
        # Listing 6
        "CoordSemantic output: Pose((o2,[o2])|O2,(e,[e])|E,[e]).inverse() is OK.",
        "CoordSemantic output: Composition of Pose((e,[e])|E,(o1,[o1])|O1,[o1]) and "
        "Pose((o1,[o1])|O1,(b,[b])|B,[b]) is OK.",
        "Result: poseE_B = Pose((e,[e])|E,(b,[b])|B,[b])",
        # Listing 8
        "Result: poseO2_O1 = Pose((o2,[o2])|O2,(o1,[o1])|O1,[o1]) with coordinates:"
        "[[0,0,-1;0,1,0;1,0,0][0.5,0,0]]",
        "Result: poseE_O1 = Pose((e,[e])|E,(o1,[o1])|O1,[o1]) with coordinates:"
        "[[0,0,-1;0,1,0;1,0,0][0.6,0,0]]",
        "Result: poseE_B = Pose((e,[e])|E,(b,[b])|B,[b]) with coordinates:"
        "[[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]",
    ):
        assert line in lines, line
    assert "Verdict of the outline: OK; result Pose((e,[e])|E,(b,[b])|B,[b])" in lines
    assert "Verdict of the outline without the inverse: NOK: Composition of" in spray_output


def test_spray_painting_solves_the_pose_with_both_solvers(spray_output: str) -> None:
    lines = spray_output.splitlines()
    for solver in ("solve_ik (JAX, LM)", "solve_ik_casadi (IPOPT)"):
        index = next(i for i, line in enumerate(lines) if line.startswith(solver + ": q = ["))
        assert lines[index + 1].strip().startswith("converged=True")
        assert lines[index + 2].endswith("with coordinates:[[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]")
    assert "An inverted target is refused before any numeric work:" in lines


def test_spray_painting_plots(spray_output: str, spray_plot: Path) -> None:
    assert f"Plot written to {spray_plot}" in spray_output
    assert spray_plot.stat().st_size > 10_000


def test_common_errors_prints_the_papers_five_messages() -> None:
    out = _run("common_errors.py")
    lines = out.splitlines()
    expected = [
        "Result: Inverse of Position(e|C,f|D) is Position(f|D,e|C)",
        "Result: Inverse of LinearVelocity(e|C,D) is LinearVelocity(e|D,C)",
        "Semantic output: Composition of Pose((g,[g])|C,(h,[h])|D) and Pose((i,[i])|E,(h,[h])|D) "
        "is NOK since:",
        "* Either the reference point, reference orientation frame, and reference body of "
        "Pose((g,[g])|C,(h,[h])|D) have to be equal to the point, orientation frame, and body of "
        "Pose((i,[i])|E,(h,[h])|D) respectively",
        "OR",
        "the point, orientation frame, and body of Pose((g,[g])|C,(h,[h])|D) have to be equal to "
        "the reference point, reference orientation frame, and reference body of "
        "Pose((i,[i])|E,(h,[h])|D) respectively.",
        "Semantic output: Composition of Twist(e|C,D) and Twist(f|D,E) is NOK since:",
        "* The point of Twist(e|C,D) and Twist(f|D,E) have to be equal.",
        "Semantic output: Composition of AngularVelocity(C,D) and AngularVelocity(D,E) is OK.",
        "CoordSemantic output: Composition of AngularVelocity(C,D,[r1]) and "
        "AngularVelocity(D,E,[r2]) is NOK since:",
        "* Coordinate frame of AngularVelocity(C,D,[r1]) != coordinate frame of "
        "AngularVelocity(D,E,[r2])",
        "Result: coordinatesRot_composition_wrong = [-0.0794593,-0.786566,0.612372; "
        "-0.862372,0.362372,0.353553; -0.5,-0.5,-0.707107]",
        "Result: coordinatesRot_composition_correct = [-0.707107,-0.683013,0.183013; "
        "0.707107,-0.683013,0.183013; 0,0.258819,0.965926]",
        "Semantic output: Composition of Orientation([a]|C,[b]|D) and Orientation([b]|D,[c]|E) "
        "is OK.",
        "CoordSemantic output: Composition of Orientation([a]|C,[b]|D,[b]) and "
        "Orientation([b]|D,[c]|E,[c]) is OK.",
        "Result: orient_composition = Orientation([a]|C,[c]|E,[c])= [-0.707107,-0.683013,0.183013; "
        "0.707107,-0.683013,0.183013; 0,0.258819,0.965926]",
        "CoordSemantic output: Twist(e|C,D,[r]).integrate() is NOK since:",
        "* Coordinate frame of Twist(e|C,D,[r]) != point of Twist(e|C,D,[r])",
    ]
    for line in expected:
        assert line in lines, line


def test_frame_graph_example_looks_up_interpolates_and_catches_the_mistakes() -> None:
    lines = _run("frame_graph.py").splitlines()
    for line in (
        "└── (obj,[obj])|OBJ  Pose((obj,[obj])|OBJ,(w,[w])|W,[w])  "
        "[trajectory: 5 samples, t in [0, 4]]",
        "Composed by hand (wrist, mount, inverse, object at t): "
        "Pose((obj,[obj])|OBJ,(cam,[cam])|CAM,[cam]) - equal",
        "A misspelt frame: Lookup of frame 'camera' (wrt) in the frame graph is NOK since:",
        "* 'camera' names no frame of the graph; the closest known: (cam,[cam])|CAM",
        "A detection added as a second parent of the object: Adding "
        "Pose((obj,[obj])|OBJ,(cam,[cam])|CAM,[cam]) to the frame graph is NOK since:",
        "Composing poses that do not chain: Composition of "
        "Pose((cam,[cam])|CAM,(wrist_3_link,[wrist_3_link])|wrist_3_link) and "
        "Pose((obj,[obj])|OBJ,(w,[w])|W) is NOK since:",
    ):
        assert line in lines, line
    for start in (
        "Pose of the object in the camera at t = 1.5 s (valid=True): ",
        "The belt velocity LinearVelocity(obj|OBJ,W,[w]) in the camera: "
        "LinearVelocity(obj|OBJ,W,[cam]) = [",
    ):
        assert any(line.startswith(start) for line in lines), start
    stamps = [line for line in lines if line.startswith("t = ") and " in {cam}, valid=" in line]
    assert [line.endswith("valid=True") for line in stamps] == [True] * 5 + [False]
    assert (
        stamps[-1].split(" in {cam}")[0].split("at ")[1]
        == stamps[-2].split(" in {cam}")[0].split("at ")[1]
    )  # clamped: after the last stamp the last sample holds


def test_velocities_example_prints_the_twists_and_catches_the_mistake() -> None:
    out = _run("velocities.py")
    assert "Twist(tcp|tcp,world_link,[tcp]) with coordinates" in out
    assert "J̇ q̇: SpatialAcceleration(tcp|tcp,world_link,[tcp])" in out
    assert "joint torques balancing it:" in out
    assert "Caught: Joint torques of Wrench(tcp|tcp,environment,[world_link])" in out
    assert "change_coordinate_frame" in out


def test_dynamics_example_controls_the_arm_maps_the_contact_and_catches_the_mistake() -> None:
    out = _run("dynamics.py")
    lines = out.splitlines()
    drift = {
        line.split(":")[0].strip(): float(line.split()[-2]) for line in lines if "drift" in line
    }
    assert drift["gravity compensation"] < 1e-9 < 1e-1 < drift["no torque"]
    error = {
        line.split(":")[0].strip(): float(line.split()[-2])
        for line in lines
        if "tracking error" in line
    }
    assert error["computed torque"] < 1e-2 < error["PD + gravity"]
    assert "contact Wrench(left_leg_sole|left_leg_sole,ground,[pelvis])" in out
    assert "equal to Jᵀ f: True" in out
    assert "Caught: External wrench Wrench(right_leg_sole|right_leg_sole,ground,[pelvis])" in out
    assert "a wrench on another body acts on another link" in out


def _canonical(text: str) -> bytes:
    """The URDF's elements and attributes, whitespace and comments aside."""
    root = ET.fromstring(text)
    for element in root.iter():
        element.tail = None
        if element.text is not None and not element.text.strip():
            element.text = None
    return ET.tostring(root)


@pytest.mark.parametrize("name", sorted(gs.examples_data.EXAMPLE_ROBOTS))
def test_shipped_example_robots_are_the_test_fixtures(name: str) -> None:
    generated = {
        "arm_gripper": robots.ROBOTS["arm_gripper"],
        "arm7": dynamics_robots.ROBOTS["arm7"],
        "humanoid44": dynamics_robots.ROBOTS["humanoid44"],
    }[name]
    shipped = gs.examples_data.example_robot_urdf_path(name).read_text()
    assert _canonical(shipped) == _canonical(generated)


def test_an_unknown_example_robot_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"no example robot named 'arm9'.*'arm7'"):
        gs.examples_data.example_robot_urdf_path("arm9")


def test_floating_base_ik_example_reaches_feet_and_hands_with_valid_configurations() -> None:
    pytest.importorskip("mujoco")
    out = _run("floating_base_ik.py", "--mjcf", "--n", "24")
    assert "joints floating + 21 more, nq = 28, nv = 27" in out
    line = next(x for x in out.splitlines() if x.startswith("solve_ik from neutral()"))
    assert float(line.split("%")[0].split()[-1]) >= 90.0
    check = next(x for x in out.splitlines() if x.startswith("FK check"))
    assert float(check.split("problems ")[1].split(" m")[0]) < 1e-4
    assert "joints within their limits: True" in check
    assert "refused: Interface check of Pose((foot_left" in out
