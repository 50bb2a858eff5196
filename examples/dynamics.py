"""Rigid-body dynamics with checked semantics: gravity compensation and computed-torque
control of a 7-dof arm, a contact wrench on a humanoid's foot mapped to joint torques, and a
wrench given for the wrong body caught as a SemanticError.

Run: ``python examples/dynamics.py``. The robots are shipped example robots
(``gs.examples_data.example_robot_urdf_path``): a serial 7-dof arm (``"arm7"``) and a 44-dof
humanoid (``"humanoid44"``), both with random but physical inertials on their links.
"""

import time

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs

jax.config.update("jax_enable_x64", True)

DT = 1e-3
STEPS = 1000
KP, KD = 400.0, 40.0  # critically damped error dynamics: e'' + 40 e' + 400 e = 0


def arm_control() -> None:
    tree = gs.KinematicTree.from_urdf(gs.examples_data.example_robot_urdf_path("arm7"))
    q0 = np.linspace(-0.8, 0.8, tree.dof)
    print(f"arm: {tree.dof} dof, {float(tree.total_mass):.2f} kg")
    amplitude, omega = 0.3, 2 * np.pi

    def desired(t):
        s, c = jnp.sin(omega * t), jnp.cos(omega * t)
        return q0 + amplitude * s, amplitude * omega * c, -amplitude * omega**2 * s

    def controller(gains, t, q, qdot):
        """``gains = (computed torque, PD, gravity)`` weights of the three laws:
        computed torque ``M(q) (qddot_d + KP e + KD edot) + b(q, qdot)`` (M by CRBA, b by
        RNEA), PD ``KP e + KD edot``, gravity compensation ``g(q)``."""
        qd, vd, ad = desired(t)
        e, edot = qd - q, vd - qdot
        computed = tree.mass_matrix(q) @ (ad + KP * e + KD * edot) + tree.bias_torques(q, qdot)
        return (
            gains[0] * computed
            + gains[1] * (KP * e + KD * edot)
            + gains[2] * (tree.gravity_torques(q))
        )

    @jax.jit
    def simulate(gains):
        """``STEPS`` steps of ``DT`` (semi-implicit Euler) from rest at ``q0``, the plant
        being ``tree.forward_dynamics`` (ABA); the joint path."""

        def step(state, k):
            q, qdot = state
            tau = controller(gains, (k + 1) * DT, q, qdot)
            qdot = qdot + DT * tree.forward_dynamics(q, qdot, tau)
            q = q + DT * qdot
            return (q, qdot), q

        start = (jnp.asarray(q0), jnp.zeros(tree.dof))
        return jax.lax.scan(step, start, jnp.arange(STEPS))[1]

    # 1. Gravity compensation: tau = g(q) holds the arm still; with no torque it falls.
    held = np.asarray(simulate(jnp.array([0.0, 0.0, 1.0])))
    fallen = np.asarray(simulate(jnp.array([0.0, 0.0, 0.0])))
    print(f"gravity compensation: drift after 1 s {np.abs(held[-1] - q0).max():.2e} rad")
    print(f"no torque:            drift after 1 s {np.abs(fallen[-1] - q0).max():.2e} rad")

    # 2. Computed-torque control of a sinusoidal joint path, against PD + gravity with the
    #    same gains.
    times = DT * (np.arange(STEPS) + 1)
    target = q0 + amplitude * np.sin(omega * times)[:, None]
    for name, gains in (("computed torque", (1.0, 0.0, 0.0)), ("PD + gravity", (0.0, 1.0, 1.0))):
        path = np.asarray(simulate(jnp.array(gains)))
        error = np.abs(path - target)[STEPS // 2 :].max()
        print(f"{name:>15}: tracking error over the last 0.5 s {error:.2e} rad")


def foot_contact() -> None:
    tree = gs.KinematicTree.from_urdf(gs.examples_data.example_robot_urdf_path("humanoid44"))
    q = np.zeros(tree.dof)
    weight = float(tree.total_mass) * 9.81
    print(f"humanoid: {tree.dof} dof, {float(tree.total_mass):.2f} kg, pelvis fixed")

    # 3. The ground pushes up on the left sole with the robot's weight, expressed in the
    #    pelvis (base) frame at the sole: Wrench(left_leg_sole|left_leg_sole,ground,[pelvis]).
    push = np.array([0.0, 0.0, weight, 0.0, 0.0, 0.0])
    contact = gs.Wrench(
        gs.WrenchCoordinatesSemantics("left_leg_sole", "left_leg_sole", "ground", tree.base),
        push,
    )

    @jax.jit
    def contact_torques(q, wrench):
        """Gravity torques, the torques with the contact, and the sole's Jacobian (one
        compiled function: the tree is large)."""
        zero = jnp.zeros_like(q)
        with_contact = tree.inverse_dynamics(
            q, zero, zero, external_wrenches={"left_leg_sole": wrench}
        )
        jacobian = tree.jacobian(q, "left_leg_sole", representation="local_world_aligned")
        return tree.gravity_torques(q), with_contact, jacobian.matrix

    gravity, tau, jacobian = map(np.asarray, contact_torques(q, contact))
    relief = gravity - tau  # = J(q)ᵀ f of the contact
    leg = [i for i, name in enumerate(tree.joint_names) if name.startswith("left_leg_")]
    print(f"contact {contact.semantics}: {push[2]:.1f} N up")
    print("left-leg torques the contact takes over:", np.array2string(relief[leg], precision=3))
    print(f"equal to Jᵀ f: {np.allclose(relief, jacobian.T @ push, atol=1e-9)}")
    untouched = np.abs(np.delete(relief, leg)).max()
    print(f"other joints unchanged: {untouched:.1e}")

    # 4. The mistake: the right sole's wrench filed under the left sole's link.
    wrong = gs.Wrench(
        gs.WrenchCoordinatesSemantics("right_leg_sole", "right_leg_sole", "ground", tree.base),
        push,
    )
    try:
        tree.inverse_dynamics(
            q, np.zeros(tree.dof), np.zeros(tree.dof), external_wrenches={"left_leg_sole": wrong}
        )
    except gs.SemanticError as error:
        print(f"Caught: {error}")


def main() -> None:
    start = time.perf_counter()
    arm_control()
    print(f"({time.perf_counter() - start:.1f} s)")
    start = time.perf_counter()
    foot_contact()
    print(f"({time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
