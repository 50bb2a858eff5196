"""The paper's running example as data: the spray robot and the poses of Section 2.

``spray_robot_chain()`` is the shipped 6-DOF UR5-class arm with the scene's labels
(``base_link`` -> frame ``b`` of body ``B``, ``ee_link`` -> frame ``e`` of body ``E``);
``pose_o1_b()``, ``pose_o2_e()`` and ``pose_o2_o1()`` are the three poses of Listing 7, and
``pose_e_b()`` is the end-effector pose they imply (Listing 8),
``[[0,0,-1;0,1,0;1,0,0][0.1,0.5,0.5]]``.

``example_robot_urdf_path(name)`` is one of the small synthetic robots the examples and docs
use beyond the paper (`EXAMPLE_ROBOTS` lists them): a 7-dof arm with a mimic-joint gripper,
and a 7-dof arm and a 44-dof humanoid with physical inertials for dynamics.
"""

from importlib import resources
from pathlib import Path
from typing import Any, cast

from geosem_jax._operations import compose
from geosem_jax._relations import Pose
from geosem_jax._scene import (
    pose_o1_b,
    pose_o2_e,
    pose_o2_o1,
    spray_robot_chain,
    spray_robot_urdf_path,
)


def pose_e_b(dtype: Any = None) -> Pose:
    """``Pose((e,[e])|E,(b,[b])|B,[b])`` from the paper's solution outline (inverse, compose)."""
    return cast(
        Pose, compose(compose(pose_o2_o1(dtype), pose_o2_e(dtype).inverse()), pose_o1_b(dtype))
    )


EXAMPLE_ROBOTS: dict[str, str] = {
    "arm_gripper": "7-dof arm with a two-finger gripper, the second finger mimicking the first",
    "arm7": "7-dof arm with inertials on its links",
    "humanoid44": "44-dof humanoid (legs, torso, arms, three-finger hands) with inertials",
}
"""The shipped example robots: ``name -> description``."""


def example_robot_urdf_path(name: str) -> Path:
    """The path of the shipped example robot ``name`` (a key of `EXAMPLE_ROBOTS`)."""
    if name not in EXAMPLE_ROBOTS:
        raise ValueError(
            f"no example robot named {name!r}; the example robots are {sorted(EXAMPLE_ROBOTS)}"
        )
    return Path(str(resources.files("geosem_jax") / "data" / f"{name}.urdf"))


__all__ = [
    "EXAMPLE_ROBOTS",
    "example_robot_urdf_path",
    "pose_e_b",
    "pose_o1_b",
    "pose_o2_e",
    "pose_o2_o1",
    "spray_robot_chain",
    "spray_robot_urdf_path",
]
