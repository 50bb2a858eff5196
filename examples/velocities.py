"""Velocities and forces with checked semantics: a tool point's twist, J̇q̇, a contact wrench
mapped to joint torques, and a common mistake caught as a SemanticError.

Run: ``python examples/velocities.py``. The robot is the shipped example arm with a gripper
(``gs.examples_data.example_robot_urdf_path("arm_gripper")``: 7 dof, the second finger
mimics the first).
"""

import jax
import numpy as np

import geosem_jax as gs

jax.config.update("jax_enable_x64", True)


def main() -> None:
    tree = gs.KinematicTree.from_urdf(gs.examples_data.example_robot_urdf_path("arm_gripper"))
    q = np.linspace(-0.6, 0.6, tree.dof)
    qdot = np.linspace(0.3, -0.2, tree.dof)

    # 1. The twist of the tool point in the three representations (pinocchio's names).
    for representation in ("local_world_aligned", "local", "world"):
        twist = tree.twist(q, qdot, "tcp", representation=representation)
        print(f"{representation:>20}: {twist}")

    # 2. J̇ q̇, the bias acceleration of operational-space control, in the tool frame.
    jdot = tree.jacobian_time_derivative(q, qdot, "tcp", representation="local")
    bias = jdot @ qdot
    print(f"J̇ q̇: {bias}")

    # 3. A contact force of 10 N pushing on the tool point along the tool's z axis.
    jacobian = tree.jacobian(q, "tcp", representation="local")
    wrench = gs.Wrench(
        gs.WrenchCoordinatesSemantics("tcp", "tcp", "environment", "tcp"),
        np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]),
    )
    tau = jacobian.joint_torques(wrench)
    print("joint torques balancing it:", np.array2string(np.asarray(tau), precision=4))

    # 4. The common mistake: the same numbers, read as a wrench in the base frame, against
    #    the tool-frame Jacobian.
    in_base = gs.Wrench(
        gs.WrenchCoordinatesSemantics("tcp", "tcp", "environment", tree.base),
        np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]),
    )
    try:
        jacobian.joint_torques(in_base)
    except gs.SemanticError as error:
        print(f"Caught: {error}")


if __name__ == "__main__":
    main()
