"""Batched forward kinematics of the shipped spray-painting robot, with semantics.

    python examples/batched_kinematics.py [--n 100000] [--dtype float32]

Loads the 6-DOF robot as a ``gs.KinematicChain`` that speaks the paper's labels (base frame
``b`` on body ``B``, end-effector frame ``e`` on body ``E``), jit-compiles its forward
kinematics once for ``N`` random configurations, prints the throughput, and shows a few of the
resulting semantic poses and the Jacobian's twist. The forward kinematics of all links is a
``gs.LinkPoses``: a ``Mapping[str, Pose]`` over one SE3 batched ``(N, links)``.
"""

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from geosem_jax import _scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="number of configurations")
    parser.add_argument("--dtype", default="float32", choices=["float32", "float64"])
    parser.add_argument("--repeats", type=int, default=20, help="timed calls")
    args = parser.parse_args()
    if args.dtype == "float64":
        jax.config.update("jax_enable_x64", True)

    chain = _scene.spray_robot_chain()
    print(chain)
    print(f"joints: {', '.join(chain.joint_names)}")
    rng = np.random.default_rng(0)
    q = jnp.asarray(rng.uniform(chain.lower, chain.upper, (args.n, chain.dof)), args.dtype)

    for name, fn in (("tip pose", chain.pose), ("all link poses", chain.forward_kinematics)):
        compiled = jax.jit(fn)
        start = time.perf_counter()
        jax.block_until_ready(compiled(q))
        compile_s = time.perf_counter() - start
        best = np.inf
        for _ in range(args.repeats):
            start = time.perf_counter()
            jax.block_until_ready(compiled(q))
            best = min(best, time.perf_counter() - start)
        print(
            f"{name:>15}: N = {args.n} {args.dtype} in {best * 1e3:.2f} ms "
            f"= {args.n / best / 1e6:.2f} M configurations/s (compile {compile_s:.2f} s)"
        )

    poses = jax.jit(chain.pose)(q)
    print(f"\n{poses!r}")
    for i in range(3):
        print(f"q[{i}] = {np.round(np.asarray(q[i]), 3)}\n  {poses[i]}")

    # The paper's end-effector pose, reached by one of its inverse-kinematics solutions.
    target = gs.compose(
        gs.compose(_scene.pose_o2_o1(), _scene.pose_o2_e().inverse()), _scene.pose_o1_b()
    )
    q_paper = jnp.asarray(
        [-1.5524616846173176, -2.0689079338121785, -1.1871876486618436,
         1.6852992556791258, 1.5707963267948966, -1.5891309689724755],
    )  # fmt: skip
    print(f"\npaper target: {target}")
    print(f"FK(q_paper):  {chain.pose(q_paper)}")
    jacobian = chain.jacobian(q_paper)
    print(f"Jacobian {jacobian.semantics}, shape {jacobian.matrix.shape}")
    print(f"J @ [0.1]*6:  {jacobian.twist(jnp.full(chain.dof, 0.1))}")

    # The same robot as a tree (every link, one joint vector) on a mobile base: the base pose
    # w.r.t. a world frame {w} of body W, one per configuration, composed by its semantics.
    tree = gs.KinematicTree.from_urdf(
        _scene.spray_robot_urdf_path(), labels=_scene.SPRAY_ROBOT_LABELS
    )
    world = gs.PoseCoordinatesSemantics("b", "b", "B", "w", "w", "W", "w")
    offsets = jnp.stack([jnp.linspace(0.0, 1.0, args.n), jnp.zeros(args.n), jnp.zeros(args.n)], -1)
    base_pose = gs.Pose(world, gs.SE3.from_rpy(0.0, 0.0, 0.0, offsets.astype(q.dtype)))
    links = jax.jit(tree.forward_kinematics)(q, base_pose)
    # A gs.LinkPoses: a Mapping[str, Pose] whose one array holds every link's pose.
    print(f"\ntree: {links!r}, one SE3 of batch shape {links.coordinates.batch_axes}")
    print(f"on a moving base: {links['ee_link'].semantics}")


if __name__ == "__main__":
    main()
