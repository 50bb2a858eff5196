"""Whole-body IK of a floating-base humanoid: both feet and both hands, the base free.

    python examples/floating_base_ik.py [--n 1000] [--mjcf]

Loads the Unitree G1 of example-robot-data with a floating base (``from_urdf(...,
floating_base=True)``: ``q`` holds the base's ``x y z qw qx qy qz`` and the joints), or with
``--mjcf`` MuJoCo's humanoid (a free joint and hinges, from the ``mujoco`` package's test
models). Random valid configurations give reachable targets for both feet and both hands;
``solvers.solve_ik`` solves all of them at once from ``tree.neutral()`` with its defaults (LM
steps in the tangent space: the base moves by ``T @ exp(ξ)``). The answers are then checked
independently of the solver: forward kinematics of the returned ``q`` against the targets,
unit base quaternions, joints within their limits. Last, a target given w.r.t. the robot's
root body instead of the world is refused before any numeric work.
"""

import argparse
import sys
import sysconfig
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
import solvers

G1 = "example-robot-data/robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf"
G1_LINKS = ("left_ankle_roll_link", "right_ankle_roll_link", "left_hand_palm_link",
            "right_hand_palm_link")  # fmt: skip
MJCF_LINKS = ("foot_left", "foot_right", "hand_left", "hand_right")


def load(mjcf: bool) -> tuple[gs.KinematicTree, tuple[str, ...]]:
    """The humanoid with a free base, and its feet and hands."""
    if mjcf:
        import mujoco

        path = Path(mujoco.__file__).parent / "mjx" / "test_data" / "humanoid" / "humanoid.xml"
        tree = gs.KinematicTree.from_mjcf(str(path))
        links = tuple(link for link in MJCF_LINKS if link in tree.links)
        return tree, links
    roots = [Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"]
    roots += [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p]
    for root in roots:
        if (root / G1).exists():
            return gs.KinematicTree.from_urdf(str(root / G1), floating_base=True), G1_LINKS
    sys.exit("example-robot-data's G1 is not installed (pip install example-robot-data); "
             "run with --mjcf for MuJoCo's humanoid")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000, help="problems solved at once")
    parser.add_argument("--mjcf", action="store_true", help="MuJoCo's humanoid instead of the G1")
    args = parser.parse_args()
    tree, links = load(args.mjcf)
    print(f"{tree.name}: joints {tree.joint_types[0]} + {len(tree.joint_names) - 1} more, "
          f"nq = {tree.nq}, nv = {tree.nv}; targets on {', '.join(links)}")  # fmt: skip

    # Reachable targets: the links' poses (w.r.t. the world) at random valid configurations.
    q_true = tree.random_configuration(jax.random.key(0), (args.n,), jnp.float32)
    targets = [tree.pose(q_true, link) for link in links]
    print(f"target semantics: {targets[0].semantics}")

    start = time.perf_counter()
    solution = solvers.solve_ik(tree, targets, tree.neutral())
    jax.block_until_ready(solution.q)
    first = time.perf_counter() - start
    start = time.perf_counter()
    solution = solvers.solve_ik(tree, targets, tree.neutral())
    jax.block_until_ready(solution.q)
    steady = time.perf_counter() - start
    converged = np.asarray(solution.converged)
    print(f"solve_ik from neutral(), defaults: {converged.mean():.1%} of {args.n} converged "
          f"in {steady:.2f} s (first call, with compilation: {first:.1f} s)")  # fmt: skip

    # Checked independently of the solver's own flags.
    q = np.asarray(solution.q)
    poses = tree.forward_kinematics(jnp.asarray(q))
    worst = 0.0
    for link, target in zip(links, targets, strict=True):
        error = poses[link].coordinates.translation() - target.coordinates.translation()
        worst = max(worst, float(np.max(np.linalg.norm(error, axis=-1)[converged])))
    quaternions = [i for i, name in enumerate(tree.q_names) if name.endswith(":qw")]
    norms = np.concatenate([np.linalg.norm(q[:, i : i + 4], axis=-1) for i in quaternions])
    scalar = np.array([":" not in name for name in tree.q_names])
    within = np.all((q[:, scalar] >= tree.lower[scalar]) & (q[:, scalar] <= tree.upper[scalar]))
    print(f"FK check: largest position error of the converged problems {worst:.1e} m; "
          f"quaternion norms within {np.max(np.abs(norms - 1)):.1e} of 1; joints within "
          f"their limits: {bool(within)}")  # fmt: skip
    base = q[0, :7]
    print(f"problem 0: base at {np.round(base[:3], 3)}, orientation (qw qx qy qz) "
          f"{np.round(base[3:], 3)}")  # fmt: skip

    # A foot target w.r.t. the robot's root body (the pelvis, the torso) is not one of the
    # tree's link poses, which are w.r.t. the world.
    root = tree.links[1]
    wrong = gs.compose(tree.pose(q_true, root).inverse(), targets[0])
    try:
        solvers.solve_ik(tree, wrong)
    except gs.SemanticError as error:
        print(f"refused: {str(error).splitlines()[0]}")


if __name__ == "__main__":
    main()
