"""Tests of the URDF loader (geosem_jax.kinematics._urdf), with pinocchio as the oracle."""

import dataclasses
import math
import pathlib

import numpy as np
import pytest
import urdf_cases

from geosem_jax.kinematics._urdf import (
    Mimic,
    UrdfError,
    UrdfJoint,
    UrdfModel,
    UrdfWarning,
    chain_joints,
    parse_urdf,
)

TWO_PI = 6.283185307179586
PLACEMENT_TOL = 1e-12
"""float64 tolerance on placements composed from a handful of joints."""

SPRAY_JOINTS = urdf_cases.CASES["spray_robot"].chain_joint_names


# --- small numpy kinematics, written from the URDF specification ------------------------------


def rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """URDF rpy: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    roll, pitch, yaw = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle_matrix(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    """Rodrigues: rotation by ``angle`` about the unit ``axis``."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def homogeneous(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The 4x4 matrix ``[[R, p], [0, 1]]``."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def origin_matrix(joint: UrdfJoint) -> np.ndarray:
    """``T_parent_child`` of ``joint`` at ``q = 0``."""
    return homogeneous(rpy_matrix(joint.origin_rpy), np.asarray(joint.origin_xyz))


def joint_matrix(joint: UrdfJoint, q: float) -> np.ndarray:
    """``T_parent_child(q) = T(origin) @ motion(axis, q)``."""
    axis = np.asarray(joint.axis)
    if joint.type in ("revolute", "continuous"):
        motion = homogeneous(axis_angle_matrix(joint.axis, q), np.zeros(3))
    elif joint.type == "prismatic":
        motion = homogeneous(np.eye(3), q * axis)
    else:
        motion = np.eye(4)
    return origin_matrix(joint) @ motion


def link_poses(model: UrdfModel, q_by_name: dict[str, float]) -> dict[str, np.ndarray]:
    """The pose of every link w.r.t. the root link."""
    poses = {model.root: np.eye(4)}
    pending = list(model.child_joints(model.root))
    while pending:
        joint = pending.pop()
        poses[joint.child] = poses[joint.parent] @ joint_matrix(joint, q_by_name.get(joint.name, 0))
        pending.extend(model.child_joints(joint.child))
    return poses


def random_configuration(model: UrdfModel, rng: np.random.Generator) -> dict[str, float]:
    """Random joint values within the limits (within [-pi, pi] where unbounded)."""
    return {
        joint.name: float(rng.uniform(max(joint.lower, -math.pi), min(joint.upper, math.pi)))
        for joint in model.joints
        if not joint.is_fixed
    }


def placement_after_fixed(model: UrdfModel, joint: UrdfJoint) -> np.ndarray:
    """The origin of ``joint`` w.r.t. the nearest moving ancestor joint (or the root)."""
    placement = origin_matrix(joint)
    parent = model.parent_joint(joint.parent)
    while parent is not None and parent.is_fixed:
        placement = origin_matrix(parent) @ placement
        parent = model.parent_joint(parent.parent)
    return placement


@pytest.fixture(scope="module")
def pin():
    """The pinocchio module (the oracle), or skip."""
    return pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def spray() -> UrdfModel:
    """The shipped spray robot."""
    return parse_urdf(urdf_cases.SPRAY_ROBOT_PATH)


# --- the shipped robot -----------------------------------------------------------------------


def test_rpy_helper_matches_scipy():
    """The test's rpy helper is the URDF convention (extrinsic x-y-z)."""
    rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rpy = (0.3, -1.1, 2.4)
    expected = rotation.from_euler("xyz", rpy).as_matrix()
    np.testing.assert_allclose(rpy_matrix(rpy), expected, atol=PLACEMENT_TOL)


def test_spray_robot_structure(spray: UrdfModel):
    """The shipped robot has the documented links, joints, limits and axes."""
    assert spray.name == "spray_robot"
    assert spray.links == (
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
        "ee_link",
    )
    assert spray.joint_names == SPRAY_JOINTS
    assert spray.root == "base_link"
    assert spray.leaves == ("ee_link",)
    for joint in spray.joints[:6]:
        assert joint.type == "revolute"
        assert (joint.lower, joint.upper) == (-TWO_PI, TWO_PI)
    ee = spray.joint("ee_fixed_joint")
    assert (ee.type, ee.parent, ee.child, ee.lower, ee.upper) == (
        "fixed",
        "wrist_3_link",
        "ee_link",
        0.0,
        0.0,
    )
    axes = [joint.axis for joint in spray.joints[:6]]
    assert axes == [(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0), (0, 0, 1), (0, 1, 0)]


def test_spray_robot_ur5_parameters(spray: UrdfModel):
    """The joint origins carry the UR5's public kinematic parameters."""
    xyz = {joint.name: joint.origin_xyz for joint in spray.joints}
    assert xyz["shoulder_pan_joint"] == (0, 0, 0.089159)
    assert xyz["shoulder_lift_joint"] == (0, 0.13585, 0)
    assert xyz["elbow_joint"] == (0, -0.1197, 0.425)
    assert xyz["wrist_1_joint"] == (0, 0, 0.39225)
    assert xyz["wrist_2_joint"] == (0, 0.093, 0)
    assert xyz["wrist_3_joint"] == (0, 0, 0.09465)
    assert xyz["ee_fixed_joint"] == (0, 0.0823, 0)
    assert spray.joint("ee_fixed_joint").origin_rpy == (0, 0, math.pi / 2)
    # the DH d4 is the sum of the offsets along the shoulder/elbow/wrist axes
    assert 0.13585 - 0.1197 + 0.093 == pytest.approx(0.10915, abs=1e-15)


def test_spray_robot_default_chain(spray: UrdfModel):
    """Without base/tip the chain runs from base_link to ee_link through all joints."""
    base, tip, joints = chain_joints(spray)
    assert (base, tip) == ("base_link", "ee_link")
    assert tuple(joint.name for joint in joints) == SPRAY_JOINTS


def test_spray_robot_reaches_paper_pose(pin):
    """Each listed solution puts ee_link at the paper's poseE_B (pinocchio FK)."""
    model = pin.buildModelFromUrdf(str(urdf_cases.SPRAY_ROBOT_PATH))
    data = model.createData()
    frame = model.getFrameId("ee_link")
    target = pin.SE3(
        np.array(urdf_cases.PAPER_POSE_E_B_ROTATION),
        np.array(urdf_cases.PAPER_POSE_E_B_TRANSLATION),
    )
    assert len(urdf_cases.SPRAY_ROBOT_PAPER_POSE_SOLUTIONS) == 8
    for q in urdf_cases.SPRAY_ROBOT_PAPER_POSE_SOLUTIONS:
        pin.framesForwardKinematics(model, data, np.array(q))
        residual = pin.log6(target.inverse() * data.oMf[frame]).vector
        assert np.linalg.norm(residual) < 1e-10
        assert all(-TWO_PI <= value <= TWO_PI for value in q)


# --- sources ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make_source",
    [str, pathlib.Path, lambda path: path.read_text(), lambda path: "\n  " + path.read_text()],
    ids=["str-path", "pathlike", "xml-string", "xml-string-leading-space"],
)
def test_sources(make_source, spray: UrdfModel):
    """A str path, a PathLike and an XML string (even with leading space) give the same model."""
    assert parse_urdf(make_source(urdf_cases.SPRAY_ROBOT_PATH)) == spray


def test_xml_string_with_encoding_declaration():
    """An XML string that declares its encoding parses."""
    model = parse_urdf(
        '<?xml version="1.0" encoding="UTF-8"?>\n<robot name="r"><link name="a"/></robot>'
    )
    assert (model.name, model.links, model.joints, model.root, model.leaves) == (
        "r",
        ("a",),
        (),
        "a",
        ("a",),
    )


def test_missing_file():
    """A path that does not exist is a ValueError naming it."""
    path, expected = urdf_cases.MALFORMED_PATH
    with pytest.raises(ValueError, match=expected) as info:
        parse_urdf(path)
    assert path in str(info.value)


def test_directory_is_not_a_file(tmp_path: pathlib.Path):
    """A directory is not a URDF file."""
    with pytest.raises(ValueError, match="URDF file not found"):
        parse_urdf(tmp_path)


def test_malformed_file(tmp_path: pathlib.Path):
    """A file holding malformed XML is a ValueError naming the file."""
    path = tmp_path / "broken.urdf"
    path.write_text("<robot name='r'>")
    with pytest.raises(ValueError, match="broken.urdf.*not well-formed XML"):
        parse_urdf(path)


def test_wrong_source_type():
    """Bytes are neither a path nor an XML string."""
    with pytest.raises(TypeError, match="bytes"):
        parse_urdf(b"<robot/>")  # type: ignore[arg-type]


# --- the cases -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(urdf_cases.CASES))
def test_case_chain(name: str):
    """Each case yields the documented chain."""
    case = urdf_cases.CASES[name]
    base, tip, joints = chain_joints(parse_urdf(case.xml), case.base, case.tip)
    assert tuple(joint.name for joint in joints) == case.chain_joint_names
    assert tuple(joint.name for joint in joints if not joint.is_fixed) == case.moving_joint_names
    assert joints[0].parent == base and joints[-1].child == tip
    for previous, joint in zip(joints, joints[1:], strict=False):
        assert previous.child == joint.parent


@pytest.mark.parametrize("name", list(urdf_cases.CASES))
def test_axes_are_unit(name: str):
    """Every stored axis is a unit vector."""
    for joint in parse_urdf(urdf_cases.CASES[name].xml).joints:
        assert math.isclose(math.hypot(*joint.axis), 1.0, rel_tol=1e-15)


@pytest.mark.parametrize("name", list(urdf_cases.EXPECTED_LIMITS))
def test_limits(name: str):
    """Limits: as written for revolute/prismatic, unbounded for continuous, zero for fixed."""
    model = parse_urdf(urdf_cases.CASES[name].xml)
    for joint_name, limits in urdf_cases.EXPECTED_LIMITS[name].items():
        joint = model.joint(joint_name)
        assert (joint.lower, joint.upper) == limits


def test_prismatic_fixed_chain_details():
    """Non-normalised axes are normalised; missing rpy/axis take the URDF defaults."""
    model = parse_urdf(urdf_cases.PRISMATIC_FIXED_CHAIN)
    assert model.joint("p2").axis == pytest.approx((1 / 3, 2 / 3, 2 / 3), abs=1e-16)
    norm = math.sqrt(0.3**2 + 0.5**2 + 0.8**2)
    assert model.joint("j3").axis == pytest.approx((0.3 / norm, -0.5 / norm, 0.8 / norm), abs=1e-16)
    assert model.joint("p4").axis == (0, 0, -1)
    assert model.joint("p4").origin_rpy == (0, 0, 0)
    assert model.joint("f_mount").axis == (1, 0, 0)
    # a zero axis on a fixed joint (as exporters write it) means nothing and is accepted
    assert model.joint("f_flange").axis == (1, 0, 0)
    assert model.joint("j1").origin_xyz == (0.1, -0.05, 0.3)
    assert model.joint("j1").origin_rpy == (0.3, -0.2, 0.7)


def test_missing_origin_and_axis_defaults():
    """No <origin>: zeros; no <axis>: (1, 0, 0)."""
    xml = """<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
        <limit lower="0" upper="1" effort="1" velocity="1"/>
        <dynamics damping="0.1"/><safety_controller k_velocity="1"/></joint>
      <transmission name="t"><joint name="j"><hardwareInterface>x</hardwareInterface></joint>
      </transmission><gazebo reference="a"/></robot>"""
    joint = parse_urdf(xml).joint("j")
    assert (joint.origin_xyz, joint.origin_rpy, joint.axis) == ((0, 0, 0), (0, 0, 0), (1, 0, 0))


def test_model_helpers():
    """root, leaves, parent/child joints, ancestors and descendants of a branching tree."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    assert model.root == "world"
    assert model.leaves == ("head", "left_hand", "right_hand")
    assert model.parent_joint("world") is None
    torso_joint = model.parent_joint("torso")
    assert torso_joint is not None and torso_joint.name == "torso_yaw"
    assert [j.name for j in model.child_joints("torso")] == [
        "neck",
        "left_shoulder",
        "right_shoulder",
    ]
    assert model.ancestors("left_forearm") == ("left_upper_arm", "torso", "pelvis", "world")
    assert model.descendants("right_upper_arm") == ("right_forearm", "right_wrist", "right_hand")
    with pytest.raises(ValueError, match="unknown link 'nope'.*known links: \\['world'"):
        model.parent_joint("nope")
    with pytest.raises(ValueError, match="no joint named 'nope'"):
        model.joint("nope")


def test_dataclasses_are_frozen_and_checked():
    """The model is immutable and its constructor checks the tree."""
    model = parse_urdf(urdf_cases.CONTINUOUS_CHAIN)
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.joints[0].lower = 0.0  # type: ignore[misc]
    assert hash(model) == hash(parse_urdf(urdf_cases.CONTINUOUS_CHAIN))
    with pytest.raises(ValueError, match="no parent joint"):
        UrdfModel(name="m", links=(*model.links, "extra"), joints=model.joints)


# --- malformed documents ---------------------------------------------------------------------


@pytest.mark.parametrize("what", list(urdf_cases.MALFORMED))
def test_malformed(what: str):
    """Every malformed document raises a ValueError whose message names the element."""
    xml, expected = urdf_cases.MALFORMED[what]
    with pytest.raises(ValueError) as info:
        parse_urdf(xml)
    assert isinstance(info.value, UrdfError)
    assert expected in str(info.value)


# --- chain selection -------------------------------------------------------------------------


def test_ambiguous_tip_lists_leaves():
    """A tree with several leaves needs tip=; the error lists the leaves."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    with pytest.raises(ValueError, match="3 leaf links") as info:
        chain_joints(model)
    message = str(info.value)
    assert "tip=" in message
    for leaf in ("'head'", "'left_hand'", "'right_hand'"):
        assert leaf in message


def test_default_tip_is_the_single_leaf_below_base():
    """With a base whose subtree has one leaf, that leaf is the default tip."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    base, tip, joints = chain_joints(model, base="right_upper_arm")
    assert (base, tip) == ("right_upper_arm", "right_hand")
    assert [j.name for j in joints] == ["right_elbow", "right_wrist_roll", "right_hand_fixed"]


def test_default_base_is_root():
    """Without base the chain starts at the root, through fixed joints."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    base, tip, joints = chain_joints(model, tip="left_hand")
    assert (base, tip) == ("world", "left_hand")
    assert [j.name for j in joints] == [
        "world_to_pelvis",
        "torso_yaw",
        "left_shoulder",
        "left_elbow",
        "left_hand_fixed",
    ]


def test_chain_to_an_inner_link():
    """The tip may be an inner link of the tree."""
    base, tip, joints = chain_joints(parse_urdf(urdf_cases.BRANCHING_TREE), "pelvis", "torso")
    assert [j.name for j in joints] == ["torso_yaw"]


def test_base_equal_to_tip_is_empty():
    """base == tip is the empty chain."""
    assert chain_joints(parse_urdf(urdf_cases.BRANCHING_TREE), "torso", "torso") == (
        "torso",
        "torso",
        (),
    )


@pytest.mark.parametrize("role", ["base", "tip"])
def test_unknown_base_or_tip(role: str):
    """An unknown base or tip link is an error listing the known links."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    with pytest.raises(ValueError, match=f"unknown {role} link 'elbow'") as info:
        chain_joints(model, **{role: "elbow"})
    assert "known links: ['world', 'pelvis'" in str(info.value)


def test_base_not_ancestor_of_tip():
    """Links on different branches do not form a chain."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    with pytest.raises(ValueError, match="'left_hand' is not an ancestor of tip link 'right_hand'"):
        chain_joints(model, "left_hand", "right_hand")


def test_swapped_base_and_tip():
    """A tip above the base is an error that suggests the swap."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    with pytest.raises(ValueError, match="did you swap base and tip"):
        chain_joints(model, "right_hand", "pelvis")


# --- pinocchio as the oracle -----------------------------------------------------------------


@pytest.mark.parametrize("name", list(urdf_cases.CASES))
def test_pinocchio_joints_and_limits(pin, name: str):
    """Pinocchio loads the same moving joints (same order along a chain) and limits."""
    case = urdf_cases.CASES[name]
    model = parse_urdf(case.xml)
    pin_model = pin.buildModelFromXML(case.xml)
    moving = [joint.name for joint in model.joints if not joint.is_fixed]
    assert sorted(pin_model.names[1:]) == sorted(moving)
    pin_order = [n for n in pin_model.names[1:] if n in case.moving_joint_names]
    assert pin_order == list(case.moving_joint_names)
    for joint in model.joints:
        if joint.type in ("revolute", "prismatic"):
            joint_id = pin_model.getJointId(joint.name)
            index = pin_model.idx_qs[joint_id]
            assert pin_model.lowerPositionLimit[index] == joint.lower
            assert pin_model.upperPositionLimit[index] == joint.upper


@pytest.mark.parametrize("name", list(urdf_cases.CASES))
def test_pinocchio_joint_placements(pin, name: str):
    """Pinocchio's joint placements are our origins composed over the fixed joints above."""
    case = urdf_cases.CASES[name]
    model = parse_urdf(case.xml)
    pin_model = pin.buildModelFromXML(case.xml)
    for joint in model.joints:
        if not joint.is_fixed:
            placement = pin_model.jointPlacements[pin_model.getJointId(joint.name)]
            expected = placement_after_fixed(model, joint)
            np.testing.assert_allclose(placement.homogeneous, expected, atol=PLACEMENT_TOL)


@pytest.mark.parametrize("name", list(urdf_cases.CASES))
def test_pinocchio_link_frames(pin, name: str):
    """Every link frame agrees with pinocchio at q = 0 and at random configurations."""
    case = urdf_cases.CASES[name]
    model = parse_urdf(case.xml)
    pin_model = pin.buildModelFromXML(case.xml)
    pin_data = pin_model.createData()
    rng = np.random.default_rng(0)
    configurations: list[dict[str, float]] = [{}] + [
        random_configuration(model, rng) for _ in range(5)
    ]
    for q_by_name in configurations:
        q = urdf_cases.pinocchio_configuration(pin_model, q_by_name)
        pin.framesForwardKinematics(pin_model, pin_data, q)
        poses = link_poses(model, q_by_name)
        assert set(poses) == set(model.links)
        for link, pose in poses.items():
            frame = pin_data.oMf[pin_model.getFrameId(link, pin.BODY)]
            np.testing.assert_allclose(frame.homogeneous, pose, atol=PLACEMENT_TOL, err_msg=link)


def test_origin_rpy_is_rz_ry_rx_written_by_hand():
    """A fixed joint's ``rpy="r p y"`` is ``Rz(y) @ Ry(p) @ Rx(r)`` (URDF), matrices by hand."""
    import geosem_jax as gs

    r, p, y = 0.3, -0.7, 1.9
    xml = f"""<robot name="rpy">
      <link name="a"/><link name="b"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/>
        <origin xyz="0.1 -0.2 0.3" rpy="{r} {p} {y}"/></joint>
    </robot>"""
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    tree = gs.KinematicTree.from_urdf(xml)
    matrix = np.asarray(tree.pose(np.zeros(0), "b").coordinates.as_matrix())
    np.testing.assert_allclose(matrix[:3, :3], rz @ ry @ rx, atol=1e-6)
    np.testing.assert_allclose(matrix[:3, 3], [0.1, -0.2, 0.3], atol=1e-6)


def _two_joints(first: str, second_type: str = "revolute", second: str = "") -> str:
    return (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
        f"{first}</joint>"
        f'<joint name="j2" type="{second_type}"><parent link="b"/><child link="c"/>'
        f"{second}</joint></robot>"
    )


def test_limit_and_mimic_defaults_and_refusals_by_message():
    """``<limit>``: lower and upper default to 0, ``lower == upper`` is allowed; ``<mimic>``:
    multiplier and offset default to 1 and 0; a bad velocity is refused naming the joint."""
    model = parse_urdf(
        _two_joints(
            '<limit lower="-1"/>', second='<limit lower="0.5" upper="0.5"/><mimic joint="j1"/>'
        )
    )
    j1, j2 = model.joints
    assert (j1.lower, j1.upper) == (-1.0, 0.0)
    assert (j2.lower, j2.upper) == (0.5, 0.5)
    assert (j2.mimic.joint, j2.mimic.multiplier, j2.mimic.offset) == ("j1", 1.0, 0.0)
    refusals = {
        _two_joints('<limit lower="-1" velocity="fast"/>', "fixed"): (
            "joint 'j1': <limit velocity='fast'>: 'fast' is not a finite number"
        ),
    }
    for xml, message in refusals.items():
        with pytest.raises(UrdfError) as exc:
            parse_urdf(xml)
        assert str(exc.value) == message


def test_mimics_that_urdfdom_ignores_are_ignored_with_a_warning_naming_the_joint():
    """A ``<mimic>`` on a fixed joint, and one naming no joint of the robot, are dropped with
    a ``UrdfWarning`` (urdfdom and pinocchio ignore them); built by hand, a mimic of an
    unknown joint is still refused."""
    with pytest.warns(UrdfWarning, match="joint 'j2' of type 'fixed' has a <mimic joint='j1'>"):
        model = parse_urdf(_two_joints('<limit lower="-1"/>', "fixed", '<mimic joint="j1"/>'))
    assert [joint.mimic for joint in model.joints] == [None, None]
    with pytest.warns(UrdfWarning, match="joint 'j2': <mimic joint='k'> names no joint"):
        model = parse_urdf(
            _two_joints('<limit lower="-1"/>', second=_LIMITS + '<mimic joint="k"/>')
        )
    assert [joint.mimic for joint in model.joints] == [None, None]
    by_hand = dataclasses.replace(model.joints[1], mimic=Mimic("k", 1.0, 0.0))
    with pytest.raises(UrdfError, match="joint 'j2': <mimic joint='k'> names an unknown joint"):
        UrdfModel(model.name, model.links, (model.joints[0], by_hand))


_LIMITS = '<limit lower="-1" upper="1"/>'


def _one_joint(inner: str = _LIMITS, attributes: str = 'name="j" type="revolute"') -> str:
    return (
        '<robot name="r"><link name="a"/><link name="b"/>'
        f'<joint {attributes}><parent link="a"/><child link="b"/>{inner}</joint></robot>'
    )


_MIMICS = f'{_LIMITS}<mimic joint="{{}}"/>'

REFUSED_BY_MESSAGE: dict[str, tuple[str, str]] = {
    "robot without links": ('<robot name="r"/>', "the robot declares no <link>"),
    "robot without name": ('<robot><link name="a"/></robot>', "<robot> has no 'name' attribute"),
    "link without name": (
        '<robot name="r"><link/></robot>',
        "<link> element without a 'name' attribute",
    ),
    "joint without name": (
        _one_joint("", 'type="fixed"'),
        "<joint> element without a 'name' attribute",
    ),
    "two parents": (
        _one_joint(f'<parent link="a"/>{_LIMITS}'),
        "joint 'j' has 2 <parent> elements, expected at most one",
    ),
    "two axes": (
        _one_joint(f'<axis xyz="0 0 1"/><axis xyz="0 1 0"/>{_LIMITS}'),
        "joint 'j' has 2 <axis> elements, expected at most one",
    ),
    "two limits": (
        _one_joint(_LIMITS * 2),
        "joint 'j' has 2 <limit> elements, expected at most one",
    ),
    "non-numeric upper limit": (
        _one_joint('<limit lower="-1" upper="up"/>'),
        "joint 'j': <limit upper='up'>: 'up' is not a finite number",
    ),
    "non-numeric mimic offset": (
        _two_joints(_LIMITS, second=f'{_LIMITS}<mimic joint="j1" offset="half"/>'),
        "joint 'j2': <mimic offset='half'>: 'half' is not a finite number",
    ),
    "mimic of a mimic (no cycle)": (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>'
        f'<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>{_LIMITS}</joint>'
        '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/>'
        f"{_MIMICS.format('j1')}</joint>"
        '<joint name="j3" type="revolute"><parent link="c"/><child link="d"/>'
        f"{_MIMICS.format('j2')}</joint></robot>",
        "joint 'j3': <mimic joint='j2'>: the master itself mimics 'j1'; mimic the independent "
        "joint directly",
    ),
    "mimic cycle": (
        _two_joints(_MIMICS.format("j2"), second=_MIMICS.format("j1")),
        "joint 'j1': <mimic joint='j2'>: the master itself mimics 'j1' (a cycle); mimic the "
        "independent joint directly",
    ),
    "forest": (
        '<robot name="r"><link name="a"/><link name="b"/><link name="lonely"/>'
        f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>{_LIMITS}</joint>'
        "</robot>",
        "the links must form one tree, but 2 links have no parent joint: ['a', 'lonely']",
    ),
}
"""Malformed documents and the whole message each is refused with (what is wrong, where, and
what was expected), for the refusals whose substring in ``urdf_cases.MALFORMED`` leaves the rest
of the message free."""


@pytest.mark.parametrize("what", list(REFUSED_BY_MESSAGE))
def test_refusal_messages_in_full(what: str):
    """Each refusal's message is exactly the documented one: no part missing or extra."""
    xml, message = REFUSED_BY_MESSAGE[what]
    with pytest.raises(UrdfError) as exc:
        parse_urdf(xml)
    assert str(exc.value) == message


def test_malformed_xml_string_is_named_a_string():
    """Malformed XML text is refused as a "URDF string", followed by the parser's reason."""
    with pytest.raises(UrdfError) as exc:
        parse_urdf('<robot name="bad"><link name="a"></robot>')
    assert str(exc.value).startswith("URDF string is not well-formed XML: mismatched tag")


def test_file_is_decoded_by_its_xml_declaration(tmp_path: pathlib.Path):
    """A file is read as bytes, so the XML declaration's encoding decides (here Latin-1, whose
    ``é`` is not valid UTF-8)."""
    path = tmp_path / "latin1.urdf"
    path.write_bytes(
        '<?xml version="1.0" encoding="ISO-8859-1"?><robot name="bras_articulé">'
        '<link name="épaule"/></robot>'.encode("latin-1")
    )
    model = parse_urdf(path)
    assert (model.name, model.links) == ("bras_articulé", ("épaule",))


def test_unreadable_file_is_named(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch):
    """A file that exists but cannot be read is refused naming the file and the OS reason."""
    from geosem_jax.kinematics import _urdf

    path = tmp_path / "locked.urdf"
    path.write_text('<robot name="r"><link name="a"/></robot>')

    def refuse(*args: object, **kwargs: object) -> None:
        raise PermissionError("permission denied")

    # As root a chmod would not stop the read: make the module's open() fail instead.
    monkeypatch.setattr(_urdf, "open", refuse, raising=False)
    with pytest.raises(UrdfError) as exc:
        parse_urdf(path)
    assert str(exc.value) == f"cannot read URDF file {str(path)!r}: permission denied"


def test_mimic_multiplier_and_offset_are_read():
    """``<mimic multiplier offset>`` are read as written (not their defaults 1 and 0)."""
    model = parse_urdf(
        _two_joints(_LIMITS, second=f'{_LIMITS}<mimic joint="j1" multiplier="-2" offset="0.25"/>')
    )
    assert model.joint("j2").mimic == Mimic("j1", -2.0, 0.25)


def test_zero_axis_threshold_is_inclusive():
    """An axis of norm at most ``_ZERO_AXIS_NORM`` is refused; twice that norm is a direction."""
    from geosem_jax.kinematics._urdf import _ZERO_AXIS_NORM

    at, above = _ZERO_AXIS_NORM, 2 * _ZERO_AXIS_NORM
    assert math.hypot(at, 0.0, 0.0) == at  # the norm of (at, 0, 0) is exactly the threshold
    with pytest.raises(UrdfError) as exc:
        parse_urdf(_one_joint(f'<axis xyz="{at!r} 0 0"/>{_LIMITS}'))
    assert (
        str(exc.value) == f"joint 'j': <axis xyz> must be a non-zero vector, got {(at, 0.0, 0.0)}"
    )
    assert parse_urdf(_one_joint(f'<axis xyz="0 {above!r} 0"/>{_LIMITS}')).joint("j").axis == (
        0.0,
        1.0,
        0.0,
    )


def test_required_number_without_default_is_refused_by_name():
    """``_number`` without a default refuses a missing attribute naming element and attribute
    (the parser reads ``effort``/``velocity`` only when present, so no document reaches it)."""
    import xml.etree.ElementTree as ET

    from geosem_jax.kinematics._urdf import _number

    with pytest.raises(UrdfError) as exc:
        _number(ET.fromstring("<limit/>"), "joint 'j'", "limit", "effort")
    assert str(exc.value) == "joint 'j': <limit> has no 'effort' attribute"
    assert _number(ET.fromstring('<limit effort=" 2.5 "/>'), "joint 'j'", "limit", "effort") == 2.5


def test_chain_refusal_messages_in_full():
    """Off-path base and tip: the message names both, hints at a swap only when the tip lies
    above the base, and lists the tip's ancestors."""
    model = parse_urdf(urdf_cases.BRANCHING_TREE)
    expected = {
        ("left_hand", "right_hand"): (
            "base link 'left_hand' is not an ancestor of tip link 'right_hand'; ancestors of "
            "'right_hand': ['right_wrist', 'right_forearm', 'right_upper_arm', 'torso', 'pelvis', "
            "'world']"
        ),
        ("right_hand", "pelvis"): (
            "base link 'right_hand' is not an ancestor of tip link 'pelvis' (did you swap base "
            "and tip?); ancestors of 'pelvis': ['world']"
        ),
    }
    for (base, tip), message in expected.items():
        with pytest.raises(UrdfError) as exc:
            chain_joints(model, base, tip)
        assert str(exc.value) == message
