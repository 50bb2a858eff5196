"""URDF documents shared by the URDF-parser and kinematics-oracle tests.

``CASES`` maps a case name to a :class:`UrdfCase`: the XML text, the ``base``/``tip`` to take
the chain between, and the names of the joints that chain must hold (all of them, fixed
included, from base to tip) and of its moving joints. Every document is also loadable by
pinocchio (``pin.buildModelFromXML``), which tests use as the oracle.

``MALFORMED`` maps a description of what is wrong to ``(xml, expected_error_substring)``.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

SPRAY_ROBOT_PATH = Path(__file__).resolve().parents[1] / "geosem_jax" / "data" / "spray_robot.urdf"
"""The shipped 6-DOF spray-painting robot (UR5-class geometry)."""

PAPER_POSE_E_B_ROTATION = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))
PAPER_POSE_E_B_TRANSLATION = (0.1, 0.5, 0.5)
"""The paper's ``poseE_B`` (Listing 2): ``T_b_e``, the pose of ee_link w.r.t. base_link."""

SPRAY_ROBOT_PAPER_POSE_SOLUTIONS: tuple[tuple[float, ...], ...] = (
    (
        -1.5524616846173176,
        -2.0689079338121785,
        -1.1871876486618436,
        1.6852992556791258,
        1.5707963267948966,
        -1.5891309689724755,
    ),
    (
        -1.5524616846173176,
        -1.6251038236877466,
        -1.763301705774859,
        -1.3239834509220838,
        -1.5707963267948966,
        1.5524616846173176,
    ),
    (
        -1.5524616846173176,
        2.9919804970778134,
        1.7633017057748592,
        3.098699431121811,
        -1.5707963267948966,
        1.5524616846173176,
    ),
    (
        -1.5524616846173176,
        3.0811574830327864,
        1.187187648661844,
        0.44404384869005975,
        1.5707963267948966,
        -1.5891309689724755,
    ),
    (
        1.1576705649175563,
        -1.516488829902046,
        1.763301705774859,
        -1.8176092026677089,
        1.5707963267948966,
        1.983922088672237,
    ),
    (
        1.157670564917556,
        -1.0726847197776141,
        1.1871876486618433,
        1.456293397910668,
        -1.5707963267948966,
        -1.157670564917556,
    ),
    (
        1.157670564917556,
        0.06043517055700744,
        -1.1871876486618438,
        2.697548804899734,
        -1.5707963267948966,
        -1.157670564917556,
    ),
    (
        1.1576705649175558,
        0.14961215651198068,
        -1.7633017057748595,
        0.042893222467982856,
        1.5707963267948966,
        1.9839220886722373,
    ),
)
"""The 8 inverse-kinematics solutions (rad, wrapped to [-pi, pi)) at which the spray robot's
ee_link reaches the paper's ``poseE_B``; found with pinocchio + scipy, residual < 1e-15."""

_LIMIT = 'effort="10" velocity="1"'


@dataclass(frozen=True)
class UrdfCase:
    """A URDF document and the chain to take through it."""

    xml: str
    base: str | None
    tip: str | None
    chain_joint_names: tuple[str, ...]
    moving_joint_names: tuple[str, ...]


PRISMATIC_FIXED_CHAIN = f"""<?xml version="1.0"?>
<robot name="prismatic_fixed_chain">
  <link name="base"/>
  <link name="l1"/>
  <link name="l1_mount"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l3_flange"/>
  <link name="l3_flange_b"/>
  <link name="l4"/>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0.1 -0.05 0.3" rpy="0.3 -0.2 0.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" {_LIMIT}/>
  </joint>
  <joint name="f_mount" type="fixed">
    <parent link="l1"/>
    <child link="l1_mount"/>
    <origin xyz="0 0.02 0.15" rpy="1.5707963267948966 0 0.4"/>
  </joint>
  <joint name="p2" type="prismatic">
    <parent link="l1_mount"/>
    <child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 0.5 0"/>
    <axis xyz="1 2 2"/>
    <limit lower="-0.1" upper="0.4" {_LIMIT}/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0 0.25 -0.05" rpy="-0.6 0.1 2.0"/>
    <axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-1.0" upper="1.5" {_LIMIT}/>
  </joint>
  <joint name="f_flange" type="fixed">
    <parent link="l3"/>
    <child link="l3_flange"/>
    <origin xyz="0.05 0.05 0.1" rpy="0 0 -0.9"/>
    <axis xyz="0 0 0"/>
  </joint>
  <joint name="f_flange_b" type="fixed">
    <parent link="l3_flange"/>
    <child link="l3_flange_b"/>
    <origin xyz="0 0 0.03" rpy="0.2 0.2 0.2"/>
  </joint>
  <joint name="p4" type="prismatic">
    <parent link="l3_flange_b"/>
    <child link="l4"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.2" {_LIMIT}/>
  </joint>
  <joint name="f_tool" type="fixed">
    <parent link="l4"/>
    <child link="tool"/>
    <origin xyz="0.01 0.02 0.03" rpy="3.0 -1.2 0.5"/>
  </joint>
</robot>
"""
"""(a) A chain with fixed joints in the middle (two in a row), prismatic joints, non-trivial rpy
origins, non-axis-aligned (and non-normalised) axes, an origin without rpy."""


BRANCHING_TREE = f"""<?xml version="1.0"?>
<robot name="torso_two_arms">
  <link name="world"/>
  <link name="pelvis"/>
  <link name="torso"/>
  <link name="head"/>
  <link name="left_upper_arm"/>
  <link name="left_forearm"/>
  <link name="left_hand"/>
  <link name="right_upper_arm"/>
  <link name="right_forearm"/>
  <link name="right_wrist"/>
  <link name="right_hand"/>
  <joint name="world_to_pelvis" type="fixed">
    <parent link="world"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0.9" rpy="0 0 0.25"/>
  </joint>
  <joint name="torso_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" {_LIMIT}/>
  </joint>
  <joint name="neck" type="continuous">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.45"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="left_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="left_upper_arm"/>
    <origin xyz="0 0.2 0.35" rpy="-0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" {_LIMIT}/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper_arm"/>
    <child link="left_forearm"/>
    <origin xyz="0 0 -0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" {_LIMIT}/>
  </joint>
  <joint name="left_hand_fixed" type="fixed">
    <parent link="left_forearm"/>
    <child link="left_hand"/>
    <origin xyz="0 0 -0.25"/>
  </joint>
  <joint name="right_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="right_upper_arm"/>
    <origin xyz="0 -0.2 0.35" rpy="0.3 0 0"/>
    <axis xyz="0.2 1 0.1"/>
    <limit lower="-3.0" upper="3.0" {_LIMIT}/>
  </joint>
  <joint name="right_elbow" type="prismatic">
    <parent link="right_upper_arm"/>
    <child link="right_forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0.4 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.15" {_LIMIT}/>
  </joint>
  <joint name="right_wrist_roll" type="continuous">
    <parent link="right_forearm"/>
    <child link="right_wrist"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0.6"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="right_hand_fixed" type="fixed">
    <parent link="right_wrist"/>
    <child link="right_hand"/>
    <origin xyz="0.03 0 -0.08" rpy="0 -0.5 0"/>
  </joint>
</robot>
"""
"""(b) A branching tree (a torso with a head and two arms, three leaves) through which the chain
``pelvis -> right_hand`` is taken; holds continuous joints on and off that chain."""


CONTINUOUS_CHAIN = f"""<robot name="continuous_chain">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <link name="flange"/>
  <joint name="c1" type="continuous">
    <parent link="base"/>
    <child link="a"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="r2" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <origin xyz="0.3 0 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.7" {_LIMIT}/>
  </joint>
  <joint name="c3" type="continuous">
    <parent link="b"/>
    <child link="c"/>
    <origin xyz="0.25 0.01 0" rpy="-0.4 0 0"/>
    <axis xyz="1 0 0"/>
    <limit {_LIMIT}/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="c"/>
    <child link="flange"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
"""
"""(c) A chain whose first and third joints are continuous (no limits: ``(-inf, inf)``); no XML
declaration, ``<limit>`` with effort/velocity only on a continuous joint (ignored)."""


CASES: dict[str, UrdfCase] = {
    "spray_robot": UrdfCase(
        xml=SPRAY_ROBOT_PATH.read_text(),
        base=None,
        tip=None,
        chain_joint_names=(
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
            "ee_fixed_joint",
        ),
        moving_joint_names=(
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ),
    ),
    "prismatic_fixed_chain": UrdfCase(
        xml=PRISMATIC_FIXED_CHAIN,
        base=None,
        tip=None,
        chain_joint_names=("j1", "f_mount", "p2", "j3", "f_flange", "f_flange_b", "p4", "f_tool"),
        moving_joint_names=("j1", "p2", "j3", "p4"),
    ),
    "branching_tree": UrdfCase(
        xml=BRANCHING_TREE,
        base="pelvis",
        tip="right_hand",
        chain_joint_names=(
            "torso_yaw",
            "right_shoulder",
            "right_elbow",
            "right_wrist_roll",
            "right_hand_fixed",
        ),
        moving_joint_names=("torso_yaw", "right_shoulder", "right_elbow", "right_wrist_roll"),
    ),
    "continuous_chain": UrdfCase(
        xml=CONTINUOUS_CHAIN,
        base=None,
        tip=None,
        chain_joint_names=("c1", "r2", "c3", "flange_fixed"),
        moving_joint_names=("c1", "r2", "c3"),
    ),
}
"""Well-formed URDF cases by name."""

EXPECTED_LIMITS: dict[str, dict[str, tuple[float, float]]] = {
    "prismatic_fixed_chain": {
        "j1": (-2.5, 2.5),
        "f_mount": (0.0, 0.0),
        "p2": (-0.1, 0.4),
        "j3": (-1.0, 1.5),
        "p4": (0.0, 0.2),
    },
    "branching_tree": {
        "neck": (-math.inf, math.inf),
        "left_elbow": (-2.5, 0.0),
        "right_elbow": (0.0, 0.15),
        "right_wrist_roll": (-math.inf, math.inf),
    },
    "continuous_chain": {
        "c1": (-math.inf, math.inf),
        "r2": (-1.7, 1.7),
        "c3": (-math.inf, math.inf),
    },
}
"""Expected ``(lower, upper)`` of some joints of the cases."""


def _robot(body: str, links: tuple[str, ...] = ("a", "b")) -> str:
    """A ``<robot>`` document declaring ``links`` and holding ``body``."""
    declared = "".join(f'<link name="{link}"/>' for link in links)
    return f'<robot name="bad">{declared}{body}</robot>'


def _joint(
    name: str = "j",
    joint_type: str = "revolute",
    parent: str = "a",
    child: str = "b",
    inner: str = f'<limit lower="-1" upper="1" {_LIMIT}/>',
) -> str:
    """A ``<joint>`` element."""
    return (
        f'<joint name="{name}" type="{joint_type}">'
        f'<parent link="{parent}"/><child link="{child}"/>{inner}</joint>'
    )


_MIMIC = f'<limit lower="-1" upper="1" {_LIMIT}/><mimic joint="j1" {{}}/>'
"""The inner elements of a revolute joint that mimics ``j1`` (format: extra attributes)."""

MALFORMED: dict[str, tuple[str, str]] = {
    "not well-formed XML": ('<robot name="bad"><link name="a"></robot>', "not well-formed XML"),
    "root is not <robot>": ('<model name="m"><link name="a"/></model>', "<robot>"),
    "robot without name": ('<robot><link name="a"/></robot>', "'name'"),
    "robot without links": ('<robot name="bad"/>', "declares no <link>"),
    "link without name": (_robot("<link/>"), "<link> element without a 'name'"),
    "joint without name": (
        _robot('<joint type="fixed"><parent link="a"/><child link="b"/></joint>'),
        "<joint> element without a 'name'",
    ),
    "joint without type": (
        _robot('<joint name="j"><parent link="a"/><child link="b"/></joint>'),
        "joint 'j' has no 'type'",
    ),
    "joint without parent": (
        _robot('<joint name="j" type="fixed"><child link="b"/></joint>'),
        "joint 'j' has no <parent",
    ),
    "joint without child": (
        _robot('<joint name="j" type="fixed"><parent link="a"/></joint>'),
        "joint 'j' has no <child",
    ),
    "parent without link attribute": (
        _robot('<joint name="j" type="fixed"><parent/><child link="b"/></joint>'),
        "joint 'j' has no <parent",
    ),
    "spherical joint": (
        _robot(_joint(joint_type="spherical")),
        "joint 'j' has unsupported joint type 'spherical': spherical is not a URDF joint type",
    ),
    "planar joint with another normal": (
        _robot(_joint(joint_type="planar", inner='<axis xyz="1 0 0"/>')),
        "joint 'j' of type 'planar' has <axis xyz> (1.0, 0.0, 0.0): only the normal 0 0 1",
    ),
    "mimic on a floating joint": (
        _robot(_joint(joint_type="floating", inner='<mimic joint="j"/>')),
        "joint 'j' of type 'floating' has a <mimic>: only 1-dof joints",
    ),
    "bogus joint type": (_robot(_joint(joint_type="bogus")), "unknown joint type 'bogus'"),
    "mimic of itself": (
        _robot(_joint(inner=f'<limit lower="-1" upper="1" {_LIMIT}/><mimic joint="j"/>')),
        "joint 'j': <mimic joint='j'>: a joint cannot mimic itself",
    ),
    "mimic without master": (
        _robot(_joint(inner=f'<limit lower="-1" upper="1" {_LIMIT}/><mimic multiplier="2"/>')),
        "joint 'j': <mimic> has no 'joint' attribute",
    ),
    "mimic with a non-numeric multiplier": (
        _robot(
            _joint("j1", child="b")
            + _joint("j2", parent="b", child="c", inner=_MIMIC.format('multiplier="two"')),
            links=("a", "b", "c"),
        ),
        "joint 'j2': <mimic multiplier='two'>",
    ),
    "mimic of a mimic": (
        _robot(
            _joint("j1", child="b")
            + _joint("j2", parent="b", child="c", inner=_MIMIC.format(""))
            + _joint("j3", parent="c", child="d", inner=_MIMIC.format("").replace("j1", "j2")),
            links=("a", "b", "c", "d"),
        ),
        "joint 'j3': <mimic joint='j2'>: the master itself mimics 'j1'",
    ),
    "mimic cycle": (
        _robot(
            _joint("j1", child="b", inner=_MIMIC.format("").replace("j1", "j2"))
            + _joint("j2", parent="b", child="c", inner=_MIMIC.format("")),
            links=("a", "b", "c"),
        ),
        "the master itself mimics 'j1' (a cycle)",
    ),
    "mimic of a fixed joint": (
        _robot(
            _joint("j1", "fixed", child="b", inner="")
            + _joint("j2", parent="b", child="c", inner=_MIMIC.format("")),
            links=("a", "b", "c"),
        ),
        "joint 'j2': <mimic joint='j1'>: the master is a 'fixed' joint",
    ),
    "two mimic elements": (
        _robot(
            _joint("j1", child="b")
            + _joint("j2", parent="b", child="c", inner=_MIMIC.format("") + '<mimic joint="j1"/>'),
            links=("a", "b", "c"),
        ),
        "joint 'j2' has 2 <mimic> elements",
    ),
    "undeclared parent link": (
        _robot(_joint(parent="ghost")),
        "parent link 'ghost' is not declared",
    ),
    "undeclared child link": (_robot(_joint(child="ghost")), "child link 'ghost' is not declared"),
    "duplicate link": (_robot(_joint(), links=("a", "b", "a")), "duplicate link name 'a'"),
    "duplicate joint": (
        _robot(_joint() + _joint(parent="b", child="c"), links=("a", "b", "c")),
        "duplicate joint name 'j'",
    ),
    "link with two parents": (
        _robot(_joint("j1", child="c") + _joint("j2", parent="b", child="c"), ("a", "b", "c")),
        "link 'c' has two parent joints: 'j1' and 'j2'",
    ),
    "cycle": (
        _robot(
            _joint("ab", parent="a", child="b")
            + _joint("bc", parent="b", child="c")
            + _joint("ca", parent="c", child="a"),
            links=("a", "b", "c"),
        ),
        "form a cycle",
    ),
    "cycle beside a tree": (
        _robot(
            _joint("ab", parent="a", child="b")
            + _joint("cd", parent="c", child="d")
            + _joint("dc", parent="d", child="c"),
            links=("a", "b", "c", "d"),
        ),
        "form a cycle",
    ),
    "self loop": (_robot(_joint(parent="a", child="a"), links=("a",)), "form a cycle"),
    "forest": (_robot(_joint(), links=("a", "b", "lonely")), "2 links have no parent joint"),
    "revolute without limit": (_robot(_joint(inner="")), "joint 'j' of type 'revolute' needs"),
    "prismatic without limit": (
        _robot(_joint(joint_type="prismatic", inner='<axis xyz="0 0 1"/>')),
        "joint 'j' of type 'prismatic' needs",
    ),
    "limit without lower above 0": (
        _robot(_joint(inner=f'<limit upper="-1" {_LIMIT}/>')),
        "joint 'j': <limit lower> = 0.0 is greater than <limit upper> = -1.0",
    ),
    "lower above upper": (
        _robot(_joint(inner=f'<limit lower="1" upper="-1" {_LIMIT}/>')),
        "joint 'j': <limit lower> = 1.0 is greater than <limit upper> = -1.0",
    ),
    "non-numeric limit": (
        _robot(_joint(inner=f'<limit lower="-one" upper="1" {_LIMIT}/>')),
        "joint 'j': <limit lower='-one'>",
    ),
    "infinite limit": (
        _robot(_joint(inner=f'<limit lower="-inf" upper="1" {_LIMIT}/>')),
        "'-inf' is not a finite number",
    ),
    "non-numeric effort": (
        _robot(_joint(inner='<limit lower="-1" upper="1" effort="lots" velocity="1"/>')),
        "joint 'j': <limit effort='lots'>",
    ),
    "non-numeric origin xyz": (
        _robot(_joint(inner=f'<origin xyz="0 a 0"/><limit lower="-1" upper="1" {_LIMIT}/>')),
        "joint 'j': <origin xyz='0 a 0'>: 'a' is not a finite number",
    ),
    "nan origin rpy": (
        _robot(_joint(inner=f'<origin rpy="nan 0 0"/><limit lower="-1" upper="1" {_LIMIT}/>')),
        "joint 'j': <origin rpy='nan 0 0'>: 'nan' is not a finite number",
    ),
    "two numbers in origin xyz": (
        _robot(_joint(inner=f'<origin xyz="0 0"/><limit lower="-1" upper="1" {_LIMIT}/>')),
        "joint 'j': <origin xyz='0 0'> must hold 3 numbers, got 2",
    ),
    "four numbers in axis": (
        _robot(_joint(inner=f'<axis xyz="0 0 1 0"/><limit lower="-1" upper="1" {_LIMIT}/>')),
        "joint 'j': <axis xyz='0 0 1 0'> must hold 3 numbers, got 4",
    ),
    "zero axis": (
        _robot(_joint(inner=f'<axis xyz="0 0 0"/><limit lower="-1" upper="1" {_LIMIT}/>')),
        "joint 'j': <axis xyz> must be a non-zero vector",
    ),
    "two origins": (
        _robot(_joint(joint_type="fixed", inner="<origin/><origin/>")),
        "joint 'j' has 2 <origin> elements",
    ),
}
"""Malformed URDF documents: ``{what is wrong: (xml, expected error substring)}``."""


def pinocchio_configuration(model: Any, q_by_name: Mapping[str, float]) -> np.ndarray:
    """Pinocchio's configuration vector for joint values given by joint name (missing: 0).

    Continuous joints take two entries ``(cos q, sin q)`` in pinocchio; others take one.
    """
    q = np.zeros(model.nq)
    for joint_id in range(1, model.njoints):
        value = float(q_by_name.get(model.names[joint_id], 0.0))
        index, size = model.idx_qs[joint_id], model.nqs[joint_id]
        if size == 1:
            q[index] = value
        elif size == 2:
            q[index : index + 2] = (math.cos(value), math.sin(value))
        else:
            raise ValueError(f"unexpected pinocchio joint {model.names[joint_id]!r} with nq={size}")
    return q


MALFORMED_PATH = ("/nonexistent/dir/robot.urdf", "URDF file not found")
"""A path that does not exist and the expected error substring."""
