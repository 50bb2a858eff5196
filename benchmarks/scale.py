"""Scale: FK and IK throughput per device count, and the memory of a huge IK batch.

Rows (group ``scale``):

- ``fk_devices``: ``jax.jit(chain.pose)`` of the shipped arm on N = 1e5 configurations
  sharded ``NamedSharding(mesh, P("batch"))`` over the first 1, 2, 4, ... devices
  (``impl`` = ``1dev``, ``2dev``, ...; ``speedup`` against one device). Run with
  ``python -m benchmarks --devices 4`` to have 4 (forced host) CPU devices; on a GPU machine
  the real devices are used.
- ``ik_devices``: ``solvers.solve_ik`` with its defaults on 1000 sharded reachable targets,
  likewise (each device solves its own rows under ``shard_map``).
- ``ik_memory``: a 10⁶-target IK (10⁵ with ``--quick``) in a fresh process, with the
  defaults (``impl`` ``whole``) and with ``chunk_size=50_000`` (``chunk5e4``): the row's
  ``extra_rss_gib`` is the peak resident memory of the process minus its resident memory
  once the targets are built (``ru_maxrss`` and ``/proc/self/status``); the time is one solve
  including its compile. Bar: <= 3 GiB extra with the chunks.

On the 2-core CPU machine forced host devices share the same two cores: the scaling they
show is XLA's per-device thread pool and the cost of splitting, not more hardware.
"""

import json
import os
import subprocess
import sys
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import NamedSharding
from jax.sharding import PartitionSpec as P

import geosem_jax as gs
import solvers
from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, Timing, time_cases

GROUP = "scale"
MEMORY_CHUNK = 50_000


def _device_counts() -> list[int]:
    counts, k = [], 1
    while k <= jax.device_count():
        counts.append(k)
        k *= 2
    return counts


def _sharded(x: Any, devices: int) -> Any:
    mesh = jax.sharding.Mesh(np.array(jax.devices()[:devices]), ("batch",))
    return jax.device_put(x, NamedSharding(mesh, P("batch")))


def _targets(chain: gs.KinematicChain, n: int, seed: int, dtype: Any) -> gs.Pose:
    rng = np.random.default_rng(seed)
    q = rng.uniform(chain.lower, chain.upper, (n, chain.dof)).astype(dtype)
    return chain.pose(jnp.asarray(q))


def _fk_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "fk_devices"):
        return []
    chain = gs.examples_data.spray_robot_chain()
    (n,) = config.sizes_for((100_000,), (10_000,))
    rng = np.random.default_rng(config.seed)
    q = rng.uniform(chain.lower, chain.upper, (n, chain.dof)).astype(config.dtype)
    counts = [k for k in _device_counts() if n % k == 0]
    cases = [Case(f"{k}dev", chain.pose, (_sharded(q, k),)) for k in counts]
    config.log(f"  {GROUP}.fk_devices N={n}: devices {counts}")
    return _device_rows("fk_devices", n, config, time_cases(cases, config, n=n))


def _ik_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "ik_devices"):
        return []
    chain = gs.examples_data.spray_robot_chain()
    (n,) = config.sizes_for((1_000,), (256,))
    targets = _targets(chain, n, config.seed, config.dtype)
    counts = [k for k in _device_counts() if n % k == 0]
    cases = [
        Case(f"{k}dev", lambda t: solvers.solve_ik(chain, t).q, (_sharded(targets, k),), jit=False)
        for k in counts
    ]
    config.log(f"  {GROUP}.ik_devices N={n}: devices {counts}")
    timings = time_cases(cases, config, n=n, keep_outputs=True)
    rows = _device_rows("ik_devices", n, config, timings)
    return rows


def _device_rows(op: str, n: int, config: Config, timings: dict[str, Timing]) -> list[Row]:
    one = timings["1dev"].seconds_median
    return [
        make_row(
            GROUP,
            op,
            impl,
            n,
            config.dtype,
            timing,
            devices=int(impl[:-3]),
            speedup=round(one / timing.seconds_median, 3),
            platform=jax.devices()[0].platform,
        )
        for impl, timing in timings.items()
    ]


_MEMORY_PROBE = r"""
import json, resource, sys, time
import jax, jax.numpy as jnp, numpy as np
import geosem_jax as gs, solvers
n, dtype = int(sys.argv[1]), sys.argv[3]
chunk = None if sys.argv[2] == "none" else int(sys.argv[2])
chain = gs.examples_data.spray_robot_chain()
rng = np.random.default_rng(0)
q = rng.uniform(chain.lower, chain.upper, (n, chain.dof)).astype(dtype)
targets = jax.block_until_ready(chain.pose(jnp.asarray(q)))
def rss_kib():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
before = rss_kib()
start = time.perf_counter()
solution = solvers.solve_ik(chain, targets, chunk_size=chunk)
converged = float(np.asarray(solution.converged).mean())
seconds = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"seconds": seconds, "before_kib": before, "peak_kib": peak,
                  "converged": converged}))
"""


def _memory_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "ik_memory"):
        return []
    (n,) = config.sizes_for((1_000_000,), (100_000,))
    rows = []
    env = dict(os.environ)
    env.pop("XLA_FLAGS", None)  # one device: the memory of one process's batch
    for impl, chunk in (("whole", None), ("chunk5e4", MEMORY_CHUNK)):
        config.log(f"  {GROUP}.ik_memory N={n}: {impl}")
        result = subprocess.run(
            [sys.executable, "-c", _MEMORY_PROBE, str(n), str(chunk or "none"), config.dtype],
            capture_output=True,
            text=True,
            env=env,
            check=True,
        )
        probe = json.loads(result.stdout.strip().splitlines()[-1])
        seconds = probe["seconds"]
        timing = Timing(0.0, seconds, seconds, seconds, seconds, 1, 1)
        extra = (probe["peak_kib"] - probe["before_kib"]) / 2**20
        rows.append(
            make_row(
                GROUP,
                "ik_memory",
                impl,
                n,
                config.dtype,
                timing,
                chunk_size=chunk,
                extra_rss_gib=round(extra, 3),
                converged=round(probe["converged"], 4),
            )
        )
    return rows


def scale(config: Config) -> list[Row]:
    """FK/IK throughput per device count; memory of a huge IK batch with and without chunks."""
    return _fk_rows(config) + _ik_rows(config) + _memory_rows(config)


GROUPS = {GROUP: scale}


def summarize(rows: list[Row], config: Config) -> str:
    lines = []
    for row in rows:
        if row["group"] != GROUP:
            continue
        if row["op"] == "ik_memory":
            lines.append(
                f"{row['op']} N={row['N']:.0e} {row['impl']}: {row['extra_rss_gib']:.2f} GiB "
                f"extra resident, {row['seconds_median']:.1f} s, converged {row['converged']:.4f}"
            )
        else:
            lines.append(
                f"{row['op']} N={row['N']} on {row['devices']} {row['platform']} device(s): "
                f"{row['throughput_per_s'] / 1e6:.3f} M/s, x{row['speedup']:.2f} vs one"
            )
    return "\n".join(lines)
