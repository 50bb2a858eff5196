"""Robots with inertias for the dynamics tests.

- :func:`with_inertials` gives every link of a URDF document that has none a random
  ``<inertial>`` (a random mass, centre of mass, principal moments and axes), except a few
  that stay massless;
- ``humanoid44``: a 44-dof humanoid (waist, neck, 7-dof arms, 6-dof legs, a three-finger hand
  of six joints on each wrist) with a parallel gripper on each hand whose second finger and
  knuckle mimic the first (the mimic joints of ``robots._gripper``);
- ``arm7``: a serial 7-dof arm (a chain is the whole robot);
- ``quadruped``, ``arm_gripper``: ``robots``' with inertias.
"""

import math
import os
import sysconfig
import xml.etree.ElementTree as ET

import numpy as np
import robots


def g1_urdf() -> str | None:
    """The path of example-robot-data's Unitree G1 with hands (43 dof), ``None`` if absent."""
    path = os.path.join(
        sysconfig.get_paths()["purelib"],
        "cmeel.prefix/share/example-robot-data/robots/g1_description/urdf/"
        "g1_29dof_with_hand_rev_1_0.urdf",
    )
    return path if os.path.isfile(path) else None


def _random_inertial(rng: np.random.Generator) -> str:
    mass = float(rng.uniform(0.2, 4.0))
    xyz = rng.uniform(-0.1, 0.1, 3)
    rpy = rng.uniform(-math.pi, math.pi, 3)
    # principal moments obeying the triangle inequality
    a, b = rng.uniform(0.002, 0.05, 2)
    c = float(rng.uniform(abs(a - b) + 1e-4, a + b))
    moments = np.array([a, b, c])
    axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    inertia = (axes @ np.diag(moments) @ axes.T).tolist()
    return (
        f'<inertial><origin xyz="{" ".join(map(repr, map(float, xyz)))}" '
        f'rpy="{" ".join(map(repr, map(float, rpy)))}"/><mass value="{mass!r}"/>'
        f'<inertia ixx="{inertia[0][0]!r}" ixy="{inertia[0][1]!r}" ixz="{inertia[0][2]!r}" '
        f'iyy="{inertia[1][1]!r}" iyz="{inertia[1][2]!r}" izz="{inertia[2][2]!r}"/></inertial>'
    )


def with_inertials(xml: str, seed: int, massless: float = 0.1) -> str:
    """``xml`` with a random ``<inertial>`` on each link that has none (a fraction
    ``massless`` of them stays massless)."""
    rng = np.random.default_rng(seed)
    root = ET.fromstring(xml)
    for link in root.findall("link"):
        if link.find("inertial") is not None or rng.random() < massless:
            continue
        link.append(ET.fromstring(_random_inertial(rng)))
    return ET.tostring(root, encoding="unicode")


def _hand3(w: robots._Writer, prefix: str, parent: str) -> None:
    """Three two-joint fingers on a palm welded to ``parent``."""
    palm = w.joint(f"{prefix}palm_joint", "fixed", parent, f"{prefix}palm", (0, 0, 0.05))
    for k, y in enumerate((-0.03, 0.0, 0.03)):
        link = w.joint(
            f"{prefix}f{k}_j1",
            "revolute",
            palm,
            f"{prefix}f{k}_l1",
            (0.02, y, 0.04),
            axis=(0, 1, 0),
            limits=(-0.2, 1.6),
        )
        w.joint(
            f"{prefix}f{k}_j2",
            "revolute",
            link,
            f"{prefix}f{k}_l2",
            (0, 0, 0.04),
            rpy=(0.1 * k, 0.0, 0.0),
            axis=(0, 1, 0),
            limits=(0.0, 1.8),
        )


def humanoid44() -> str:
    w = robots._Writer("humanoid44", "pelvis")
    torso = w.joint("waist_yaw", "revolute", "pelvis", "waist", (0, 0, 0.1))
    torso = w.joint(
        "waist_pitch", "revolute", torso, "torso", (0, 0, 0.05), axis=(0, 1, 0), limits=(-0.5, 1.2)
    )
    head = w.joint("neck_yaw", "revolute", torso, "neck", (0, 0, 0.45))
    w.joint("neck_pitch", "revolute", head, "head", (0, 0, 0.08), axis=(0, 1, 0))
    for prefix, side in (("left_", 1.0), ("right_", -1.0)):
        flange = robots._arm7(
            w, f"{prefix}arm_", torso, (0, side * 0.22, 0.35), (side * math.pi / 2, 0, 0)
        )
        robots._gripper(w, f"{prefix}gripper_", flange, (0, 0, -math.pi / 4))
        _hand3(w, f"{prefix}hand_", flange)
        robots._leg6(w, f"{prefix}leg_", "pelvis", side)
    return with_inertials(w.xml(), 44)


def arm7() -> str:
    w = robots._Writer("arm7", "base_link")
    robots._arm7(w, "arm_", "base_link", (0, 0, 0.1), (0, 0, 0), "continuous")
    return with_inertials(w.xml(), 7, massless=0.0)


ROBOTS: dict[str, str] = {
    "humanoid44": humanoid44(),
    "arm7": arm7(),
    "quadruped": with_inertials(robots.quadruped(), 4),
    "arm_gripper": with_inertials(robots.arm_gripper(), 8),
}
"""URDF documents with inertias: name -> XML."""


def _random_trees(count: int) -> dict[str, str]:
    """``count`` random trees (20 to 50 joints, mimic joints included) that pinocchio's
    ``mimic=True`` loader accepts, with random inertias."""
    import pinocchio as pin

    found: dict[str, str] = {}
    seed = 30
    while len(found) < count:
        xml = robots.random_tree(np.random.default_rng(seed), 20 + 10 * len(found) + seed % 7)
        try:
            pin.buildModelFromXML(xml, mimic=True)
        except ValueError:
            seed += 1
            continue
        found[f"random{seed}"] = with_inertials(xml, seed)
        seed += 1
    return found


ROBOTS.update(_random_trees(3))
