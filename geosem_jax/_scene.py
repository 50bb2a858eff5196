"""The paper's spray-painting scene as library data: the robot and the poses of Section 2.

The scene (De Laet et al., Part 2, Section 2 and Listing 7): a robot with base frame ``{b}``
on body ``B`` and end-effector frame ``{e}`` on body ``E`` paints a cylinder; ``{o1}`` is a
frame on the cylinder (body ``O1``), ``{o2}`` a frame on the spray gun (body ``O2``). The three
known poses give, by one inverse and two compositions, the end-effector pose
``Pose((e,[e])|E,(b,[b])|B,[b]) = [[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]`` (Listing 2), which the
shipped robot reaches ([`spray_robot_chain`][]).
"""

import functools
import math
from importlib import resources
from pathlib import Path
from typing import Any

import jax.numpy as jnp

from geosem_jax._relations import Pose
from geosem_jax._se3 import SE3
from geosem_jax._semantics import PoseCoordinatesSemantics
from geosem_jax.kinematics import KinematicChain

__all__ = [
    "SPRAY_ROBOT_LABELS",
    "pose_o1_b",
    "pose_o2_e",
    "pose_o2_o1",
    "spray_robot_chain",
    "spray_robot_urdf_path",
]

SPRAY_ROBOT_LABELS: dict[str, tuple[str, str]] = {"base_link": ("b", "B"), "ee_link": ("e", "E")}
"""The scene's ``(frame, body)`` labels of the robot's base and end-effector links."""


def spray_robot_urdf_path() -> Path:
    """The path of the shipped 6-DOF spray-painting robot (UR5-class geometry)."""
    return Path(str(resources.files("geosem_jax") / "data" / "spray_robot.urdf"))


@functools.cache
def spray_robot_chain() -> KinematicChain:
    """The shipped robot, ``base_link -> ee_link``, speaking the scene's labels.

    ``base_link`` is frame ``b`` on body ``B`` and ``ee_link`` frame ``e`` on body ``E``, so
    ``chain.pose(q)`` is a ``Pose((e,[e])|E,(b,[b])|B,[b])``. (The chain is immutable; the same
    object is returned on every call.)
    """
    return KinematicChain.from_urdf(spray_robot_urdf_path(), labels=SPRAY_ROBOT_LABELS)


def _pose(
    labels: tuple[str, str, str, str],
    euler_zyx: tuple[float, float, float],
    translation: tuple[float, float, float],
    dtype: Any,
) -> Pose:
    frame, body, ref_frame, ref_body = labels
    semantics = PoseCoordinatesSemantics(
        frame, frame, body, ref_frame, ref_frame, ref_body, ref_frame
    )
    dtype = jnp.result_type(float) if dtype is None else jnp.dtype(dtype)
    z, y, x = (jnp.asarray(angle, dtype) for angle in euler_zyx)
    coordinates = SE3.from_euler_zyx(z, y, x, jnp.asarray(translation, dtype))
    return Pose(semantics, coordinates)


def pose_o1_b(dtype: Any = None) -> Pose:
    """``Pose((o1,[o1])|O1,(b,[b])|B,[b])``: ``R = EulerZYX(0, 0, 0)``, ``p = (-0.5, 0.5, 0.5)``."""
    return _pose(("o1", "O1", "b", "B"), (0.0, 0.0, 0.0), (-0.5, 0.5, 0.5), dtype)


def pose_o2_e(dtype: Any = None) -> Pose:
    """``Pose((o2,[o2])|O2,(e,[e])|E,[e])``: ``R = I``, ``p = (0, 0, 0.1)``."""
    return _pose(("o2", "O2", "e", "E"), (0.0, 0.0, 0.0), (0.0, 0.0, 0.1), dtype)


def pose_o2_o1(dtype: Any = None) -> Pose:
    """``Pose((o2,[o2])|O2,(o1,[o1])|O1,[o1])``: ``R = EulerZYX(0,-pi/2,0)``, ``p = (0.5,0,0)``."""
    return _pose(("o2", "O2", "o1", "O1"), (0.0, -math.pi / 2, 0.0), (0.5, 0.0, 0.0), dtype)
