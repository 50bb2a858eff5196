"""Batched inverse kinematics over several processes, with ``jax.distributed`` on the CPU.

    python examples/distributed_ik.py [--processes 2] [--targets 1024] [--out result.npz]

Starts ``--processes`` local worker processes (this script again, with ``--process-id``).
Each calls ``jax.distributed.initialize`` (gloo CPU collectives), draws the same seeded
batch of reachable targets for the shipped spray robot, and places *its* rows on its own
device of a global mesh: one ``gs.Pose`` whose SE3 coordinates are a ``jax.Array`` sharded
over the processes (``NamedSharding(mesh, P("batch"))``). ``solvers.solve_ik`` runs once on
that global batch — each process solves its shard, nothing is gathered inside the solve —
and the joint values and ``converged`` flags are gathered at the end
(``multihost_utils.process_allgather``). Process 0 prints a summary and, with ``--out``,
saves the gathered result, so it can be compared with a one-process run
(``--processes 1``): ``tests/test_distributed_ik.py`` does exactly that.
"""

import argparse
import os
import socket
import subprocess
import sys
import time

import numpy as np


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def launch(args: argparse.Namespace) -> int:
    """Start the workers and wait for all of them; the exit code is the first failure's."""
    address = f"127.0.0.1:{_free_port()}"
    env = dict(os.environ, JAX_PLATFORMS="cpu")
    env.pop("XLA_FLAGS", None)  # one CPU device per process
    common = ["--processes", str(args.processes), "--targets", str(args.targets)]
    if args.out:
        common += ["--out", args.out]
    workers = [
        subprocess.Popen(
            [sys.executable, __file__, *common, "--process-id", str(i), "--coordinator", address],
            env=env,
        )
        for i in range(args.processes)
    ]
    try:
        codes = [worker.wait(timeout=args.timeout) for worker in workers]
    finally:
        for worker in workers:
            if worker.poll() is None:
                worker.kill()
    return next((code for code in codes if code), 0)


def reachable_targets(chain, n: int):  # type: ignore[no-untyped-def]
    """``n`` seeded reachable target poses (FK of random joint values within the limits)."""
    import jax.numpy as jnp

    rng = np.random.default_rng(2024)
    q = rng.uniform(chain.lower, chain.upper, (n, chain.dof)).astype(np.float32)
    return chain.pose(jnp.asarray(q))


def work(args: argparse.Namespace) -> None:
    """One process: its shard of the global batch of targets, solved and gathered."""
    import jax

    jax.config.update("jax_cpu_collectives_implementation", "gloo")
    jax.distributed.initialize(
        coordinator_address=args.coordinator,
        num_processes=args.processes,
        process_id=args.process_id,
    )
    from jax.experimental import multihost_utils
    from jax.sharding import NamedSharding
    from jax.sharding import PartitionSpec as P

    import geosem_jax as gs
    import solvers

    chain = gs.examples_data.spray_robot_chain()
    if args.targets % jax.device_count():
        raise SystemExit(f"--targets must be a multiple of the {jax.device_count()} devices")
    targets = reachable_targets(chain, args.targets)
    rows = args.targets // jax.process_count()
    mine = slice(jax.process_index() * rows, (jax.process_index() + 1) * rows)

    mesh = jax.make_mesh((jax.device_count(),), ("batch",))
    sharding = NamedSharding(mesh, P("batch"))
    local = np.asarray(targets.coordinates.parameters())[mine]
    parameters = jax.make_array_from_process_local_data(sharding, local)
    global_targets = gs.Pose(targets.semantics, gs.SE3.from_parameters(parameters))

    start = time.perf_counter()
    solution = solvers.solve_ik(chain, global_targets)
    jax.block_until_ready(solution.q)
    seconds = time.perf_counter() - start
    shard_rows = {shard.data.shape[0] for shard in solution.q.addressable_shards}

    q = multihost_utils.process_allgather(solution.q, tiled=True)
    converged = multihost_utils.process_allgather(solution.converged, tiled=True)
    print(
        f"process {jax.process_index()}/{jax.process_count()}: solved {sorted(shard_rows)} "
        f"of {args.targets} targets here in {seconds:.2f} s (compile included)",
        flush=True,
    )
    if jax.process_index() == 0:
        print(f"converged: {int(converged.sum())} of {args.targets}", flush=True)
        if args.out:
            np.savez(args.out, q=np.asarray(q), converged=np.asarray(converged))
    jax.distributed.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=2, help="local worker processes")
    parser.add_argument("--targets", type=int, default=1024, help="targets in the global batch")
    parser.add_argument("--out", default=None, help="save the gathered q and converged (.npz)")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per worker")
    parser.add_argument("--process-id", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--coordinator", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.processes < 1:
        parser.error("--processes must be >= 1")
    if args.process_id is None:
        sys.exit(launch(args))
    work(args)


if __name__ == "__main__":
    main()
