"""Robot descriptions for the tree tests: real-world-like URDF trees and random ones.

``ROBOTS`` maps a name to URDF text written here from the usual geometry of such robots
(approximate public dimensions, not copied from any vendor file):

- ``humanoid``: a 32-dof humanoid (waist, neck, 7-dof arms, 6-dof legs with soles) with a
  parallel gripper on each hand whose second finger and knuckle are mimic joints;
- ``quadruped``: a 12-dof quadruped (abduction, hip, knee per leg; fixed feet and an IMU);
- ``bimanual``: a torso on a prismatic lift with two 7-dof arms and mimic grippers;
- ``arm_gripper``: a 7-dof arm with a hand and two fingers, the second mimicking the first.

``QUIRKS`` holds documents with ``<mimic>`` elements that urdfdom and pinocchio ignore (and so
does the loader, with a ``gs.UrdfWarning``).

:func:`random_tree` writes a random URDF tree (random parents, kinds, axes, origins, mimic
multipliers and offsets). Every document loads in pinocchio (``pin.buildModelFromXML(xml,
mimic=True)``) as well as here.
"""

import math
from dataclasses import dataclass, field

import numpy as np

_LIMIT = 'effort="50" velocity="2"'


@dataclass
class _Writer:
    """Accumulates ``<link>``/``<joint>`` elements of one robot."""

    name: str
    root: str
    parts: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.parts.append(
            f'<link name="{self.root}"><inertial><mass value="5"/>'
            '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'
        )

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        xyz: tuple[float, ...] = (0.0, 0.0, 0.0),
        rpy: tuple[float, ...] = (0.0, 0.0, 0.0),
        axis: tuple[float, ...] | None = (0.0, 0.0, 1.0),
        limits: tuple[float, float] | None = (-2.0, 2.0),
        mimic: tuple[str, float, float] | None = None,
    ) -> str:
        """Add ``child`` and the joint ``name`` that attaches it to ``parent``; return ``child``."""
        inner = [
            f'<parent link="{parent}"/><child link="{child}"/>',
            f'<origin xyz="{" ".join(map(repr, xyz))}" rpy="{" ".join(map(repr, rpy))}"/>',
        ]
        if axis is not None and kind != "fixed":
            inner.append(f'<axis xyz="{" ".join(map(repr, axis))}"/>')
        if kind in ("revolute", "prismatic") and limits is not None:
            inner.append(f'<limit lower="{limits[0]!r}" upper="{limits[1]!r}" {_LIMIT}/>')
        elif kind == "continuous":
            inner.append(f"<limit {_LIMIT}/>")
        if mimic is not None:
            inner.append(
                f'<mimic joint="{mimic[0]}" multiplier="{mimic[1]!r}" offset="{mimic[2]!r}"/>'
            )
        self.parts.append(
            f'<link name="{child}"><visual><geometry><box size="0.1 0.1 0.1"/>'
            "</geometry></visual></link>"
        )
        self.parts.append(f'<joint name="{name}" type="{kind}">{"".join(inner)}</joint>')
        return child

    def xml(self) -> str:
        extras = f'<gazebo reference="{self.root}"><sensor type="imu" name="imu"/></gazebo>'
        return f'<robot name="{self.name}">{"".join(self.parts)}{extras}</robot>'


def _gripper(w: _Writer, prefix: str, wrist: str, rpy: tuple[float, ...] = (0.0, 0.0, 0.0)) -> None:
    """A parallel gripper: a fixed hand, finger 1 driven, finger 2 and a knuckle mimic it."""
    hand = w.joint(f"{prefix}hand_joint", "fixed", wrist, f"{prefix}hand", (0, 0, 0.107), rpy)
    w.joint(
        f"{prefix}finger_joint1",
        "prismatic",
        hand,
        f"{prefix}finger1",
        (0, 0.0, 0.0584),
        axis=(0, 1, 0),
        limits=(0.0, 0.04),
    )
    w.joint(
        f"{prefix}finger_joint2",
        "prismatic",
        hand,
        f"{prefix}finger2",
        (0, 0.0, 0.0584),
        axis=(0, -1, 0),
        limits=(0.0, 0.04),
        mimic=(f"{prefix}finger_joint1", 1.0, 0.0),
    )
    knuckle = w.joint(
        f"{prefix}knuckle_joint",
        "revolute",
        hand,
        f"{prefix}knuckle",
        (0.0, 0.03, 0.04),
        axis=(1, 0, 0),
        limits=(-0.8, 0.8),
        mimic=(f"{prefix}finger_joint1", -12.5, 0.1),
    )
    w.joint(f"{prefix}tcp_joint", "fixed", knuckle, f"{prefix}tcp", (0, 0, 0.05))


def _arm7(
    w: _Writer,
    prefix: str,
    parent: str,
    xyz: tuple[float, ...],
    rpy: tuple[float, ...],
    wrist_kind: str = "revolute",
) -> str:
    """A 7-dof anthropomorphic arm (Panda-like link lengths); returns the flange link."""
    link = w.joint(
        f"{prefix}joint1", "revolute", parent, f"{prefix}link1", xyz, rpy, limits=(-2.9, 2.9)
    )
    link = w.joint(
        f"{prefix}joint2",
        "revolute",
        link,
        f"{prefix}link2",
        (0, 0, 0.333),
        (-math.pi / 2, 0, 0),
        limits=(-1.76, 1.76),
    )
    link = w.joint(
        f"{prefix}joint3",
        "revolute",
        link,
        f"{prefix}link3",
        (0, -0.316, 0),
        (math.pi / 2, 0, 0),
        limits=(-2.9, 2.9),
    )
    link = w.joint(
        f"{prefix}joint4",
        "revolute",
        link,
        f"{prefix}link4",
        (0.0825, 0, 0),
        (math.pi / 2, 0, 0),
        limits=(-3.07, -0.07),
    )
    link = w.joint(
        f"{prefix}joint5",
        "revolute",
        link,
        f"{prefix}link5",
        (-0.0825, 0.384, 0),
        (-math.pi / 2, 0, 0),
        limits=(-2.9, 2.9),
    )
    link = w.joint(
        f"{prefix}joint6",
        "revolute",
        link,
        f"{prefix}link6",
        (0, 0, 0),
        (math.pi / 2, 0, 0),
        limits=(-0.02, 3.75),
    )
    link = w.joint(
        f"{prefix}joint7",
        wrist_kind,
        link,
        f"{prefix}link7",
        (0.088, 0, 0),
        (math.pi / 2, 0, 0),
        limits=(-2.9, 2.9),
    )
    return w.joint(
        f"{prefix}flange_joint", "fixed", link, f"{prefix}flange", (0, 0, 0.107), axis=None
    )


def _leg6(w: _Writer, prefix: str, parent: str, side: float) -> None:
    """A 6-dof humanoid leg (hip yaw, roll, pitch, knee, ankle pitch, roll) and its sole."""
    link = w.joint(f"{prefix}hip_yaw", "revolute", parent, f"{prefix}hip1", (0, side * 0.09, -0.06))
    link = w.joint(
        f"{prefix}hip_roll",
        "revolute",
        link,
        f"{prefix}hip2",
        (0, 0, -0.05),
        axis=(1, 0, 0),
        limits=(-0.5, 0.5),
    )
    link = w.joint(
        f"{prefix}hip_pitch",
        "revolute",
        link,
        f"{prefix}thigh",
        (0, side * 0.02, 0),
        axis=(0, 1, 0),
        limits=(-2.2, 0.9),
    )
    link = w.joint(
        f"{prefix}knee",
        "revolute",
        link,
        f"{prefix}shank",
        (0.0, 0, -0.40),
        rpy=(0.0, 0.05, 0.0),
        axis=(0, 1, 0),
        limits=(0.0, 2.4),
    )
    link = w.joint(
        f"{prefix}ankle_pitch",
        "revolute",
        link,
        f"{prefix}ankle",
        (0, 0, -0.38),
        axis=(0, 1, 0),
        limits=(-1.0, 0.8),
    )
    link = w.joint(
        f"{prefix}ankle_roll",
        "revolute",
        link,
        f"{prefix}foot",
        (0, 0, -0.02),
        axis=(1, 0, 0),
        limits=(-0.4, 0.4),
    )
    w.joint(f"{prefix}sole_joint", "fixed", link, f"{prefix}sole", (0.03, 0, -0.05))


def humanoid() -> str:
    w = _Writer("humanoid", "pelvis")
    torso = w.joint("waist_yaw", "revolute", "pelvis", "waist", (0, 0, 0.1))
    torso = w.joint(
        "waist_pitch", "revolute", torso, "torso", (0, 0, 0.05), axis=(0, 1, 0), limits=(-0.5, 1.2)
    )
    head = w.joint("neck_yaw", "revolute", torso, "neck", (0, 0, 0.45))
    head = w.joint("neck_pitch", "revolute", head, "head", (0, 0, 0.08), axis=(0, 1, 0))
    w.joint(
        "camera_joint", "fixed", head, "camera", (0.08, 0, 0.05), (-math.pi / 2, 0, -math.pi / 2)
    )
    for prefix, side in (("left_", 1.0), ("right_", -1.0)):
        flange = _arm7(
            w,
            f"{prefix}arm_",
            torso,
            (0, side * 0.22, 0.35),
            (side * math.pi / 2, 0, 0),
            "continuous" if side > 0 else "revolute",
        )
        _gripper(w, f"{prefix}gripper_", flange, (0, 0, -math.pi / 4))
        _leg6(w, f"{prefix}leg_", "pelvis", side)
    return w.xml()


def quadruped() -> str:
    w = _Writer("quadruped", "trunk")
    w.joint("imu_joint", "fixed", "trunk", "imu", (-0.02, 0.0, 0.05), axis=None)
    for name, x, y in (
        ("FL", 0.19, 0.05),
        ("FR", 0.19, -0.05),
        ("RL", -0.19, 0.05),
        ("RR", -0.19, -0.05),
    ):
        side = 1.0 if y > 0 else -1.0
        link = w.joint(
            f"{name}_hip_joint",
            "revolute",
            "trunk",
            f"{name}_hip",
            (x, y, 0),
            axis=(1, 0, 0),
            limits=(-0.8, 0.8),
        )
        link = w.joint(
            f"{name}_thigh_joint",
            "revolute",
            link,
            f"{name}_thigh",
            (0, side * 0.083, 0),
            axis=(0, 1, 0),
            limits=(-1.0, 3.9),
        )
        link = w.joint(
            f"{name}_calf_joint",
            "revolute",
            link,
            f"{name}_calf",
            (0, 0, -0.2),
            axis=(0, 1, 0),
            limits=(-2.7, -0.9),
        )
        w.joint(f"{name}_foot_fixed", "fixed", link, f"{name}_foot", (0, 0, -0.2), axis=None)
    return w.xml()


def bimanual() -> str:
    w = _Writer("bimanual", "base_link")
    lift = w.joint(
        "torso_lift", "prismatic", "base_link", "torso", (-0.05, 0, 0.38), limits=(0.0, 0.4)
    )
    w.joint("head_pan", "continuous", lift, "head", (0, 0, 0.7))
    for prefix, side in (("l_", 1.0), ("r_", -1.0)):
        flange = _arm7(w, f"{prefix}", lift, (0.1, side * 0.19, 0.5), (0, 0.3, side * 0.6))
        _gripper(w, f"{prefix}gripper_", flange)
    return w.xml()


def arm_gripper() -> str:
    w = _Writer("arm_gripper", "world_link")
    w.joint("world_joint", "fixed", "world_link", "link0", (0.1, 0.2, 0.0), (0, 0, 0.3), None)
    flange = _arm7(w, "arm_", "link0", (0, 0, 0), (0, 0, 0))
    _gripper(w, "", flange, (0, 0, -math.pi / 4))
    return w.xml()


def urdfdom_quirks() -> str:
    """A 7-dof arm with two ``<mimic>`` elements that urdfdom and pinocchio ignore (the shapes of
    example-robot-data's Talos gripper and Alex hand): a ``fixed`` joint with a ``<mimic>``, and
    a revolute joint whose ``<mimic>`` names a joint the robot does not have."""
    w = _Writer("quirks", "base_link")
    flange = _arm7(w, "arm_", "base_link", (0, 0, 0.1), (0, 0, 0))
    w.joint("gripper_joint", "revolute", flange, "gripper_base", (0, 0, 0.05), limits=(-1.0, 0.2))
    w.joint(
        "gripper_inner_double_joint",
        "fixed",
        "gripper_base",
        "gripper_inner_double",
        (0.02, 0, 0.03),
        (0.1, 0, 0),
        mimic=("gripper_joint", -1.0, 0.0),
    )
    w.joint(
        "index_q2",
        "revolute",
        "gripper_inner_double",
        "index_tip",
        (0.03, 0, 0.01),
        axis=(0, 1, 0),
        limits=(0.0, 2.6),
        mimic=("index_q1", 1.05, 0.72),
    )
    return w.xml()


QUIRKS = {
    "quirks": (urdfdom_quirks(), ("gripper_inner_double_joint", "index_q2")),
}
"""Documents that load with a ``gs.UrdfWarning`` per ignored ``<mimic>``, naming these joints."""


ROBOTS: dict[str, str] = {
    "humanoid": humanoid(),
    "quadruped": quadruped(),
    "bimanual": bimanual(),
    "arm_gripper": arm_gripper(),
}

END_LINKS: dict[str, tuple[str, ...]] = {
    "humanoid": ("left_gripper_tcp", "right_gripper_finger2", "left_leg_sole", "head"),
    "quadruped": ("FL_foot", "FR_foot", "RL_foot", "RR_foot"),
    "bimanual": ("l_gripper_tcp", "r_gripper_finger2", "head", "torso"),
    "arm_gripper": ("finger1", "finger2", "tcp", "arm_flange"),
}
"""Four end links of each robot (the Jacobian benchmark and leaf-Jacobian tests)."""


def random_tree(
    rng: np.random.Generator,
    n_joints: int,
    continuous_masters: bool = False,
    masters_first: bool = True,
) -> str:
    """A random URDF tree of ``n_joints`` joints: parents, kinds, axes, origins and mimics.

    By default the documents are ones pinocchio's ``mimic=True`` loader accepts: masters are
    revolute or prismatic joints (one configuration entry, as their mimic joints) and come
    before their mimic joints in depth-first order. ``continuous_masters`` also lets
    continuous joints mimic or be mimicked, ``masters_first=False`` lets a master come
    anywhere in the tree (both fine here; pinocchio then needs ``mimic=False``).
    """
    specs = []
    for i in range(1, n_joints + 1):
        kind = str(
            rng.choice(("revolute", "continuous", "prismatic", "fixed"), p=(0.45, 0.15, 0.2, 0.2))
        )
        axis = tuple(float(a) for a in rng.normal(size=3))
        if rng.random() < 0.3:
            axis = tuple(float(a) for a in np.eye(3)[rng.integers(0, 3)] * rng.choice((-1, 1)))
        rpy = tuple(float(a) for a in rng.uniform(-math.pi, math.pi, 3))
        low = float(rng.uniform(-2.5, 0.0))
        specs.append(
            {
                "name": f"{kind[0]}{i:03d}",
                "kind": kind,
                "parent": f"l{int(rng.integers(0, i))}",
                "child": f"l{i}",
                "xyz": tuple(float(a) for a in rng.uniform(-0.3, 0.3, 3)),
                "rpy": (0.0, 0.0, 0.0) if rng.random() < 0.2 else rpy,
                "axis": axis,
                "limits": (low, low + float(rng.uniform(0.1, 3.0))),
                "mimic": None,
            }
        )
    # Depth-first order, children by joint name (names sort in creation order).
    children: dict[str, list[dict]] = {}
    for spec in specs:
        children.setdefault(spec["parent"], []).append(spec)
    order, stack = [], list(reversed(children.get("l0", [])))
    while stack:
        spec = stack.pop()
        order.append(spec)
        stack.extend(reversed(children.get(spec["child"], [])))
    masters: list[str] = []
    for spec in order if masters_first else list(rng.permutation(order)):
        if spec["kind"] == "fixed":
            continue
        allowed = [m for m in masters if continuous_masters or not m.startswith("c")]
        if spec["kind"] == "continuous" and not continuous_masters:
            allowed = []
        if allowed and rng.random() < 0.3:
            spec["mimic"] = (
                str(rng.choice(allowed)),
                float(rng.uniform(-2.0, 2.0)),
                float(rng.uniform(-0.5, 0.5)),
            )
        else:
            masters.append(spec["name"])
    w = _Writer("random", "l0")
    for spec in specs:
        w.joint(**spec)
    return w.xml()
