"""MJCF models: forward kinematics of MuJoCo's humanoid against MJX and MuJoCo itself.

Rows (group ``mjcf``), on ``mjx/test_data/humanoid/humanoid.xml`` of the ``mujoco`` package
(a free joint and 21 hinges, ``nq = 28``; 16 bodies), N = 1e4 configurations (1e3 with
``--quick``) in the run's dtype (float32 by default):

- ``fk`` ``geosem``: ``jax.jit`` of ``tree.forward_kinematics(q).coordinates.parameters()``
  (the tree from ``gs.KinematicTree.from_mjcf``; every link: the 16 bodies and the frames at
  the joint anchors, as ``wxyz_xyz``);
- ``fk`` ``mjx``: ``jax.jit(jax.vmap(mjx.kinematics))`` on ``mjx.put_model`` of the same
  model, returning ``xpos`` and ``xquat`` (XLA drops what else ``kinematics`` computes);
- ``fk`` ``mj_loop``: a Python loop of ``mujoco.mj_kinematics`` over the N configurations
  (``qpos`` copied in, ``xpos``/``xquat`` copied out), MuJoCo's C in float64.

``speedup_vs_mjx`` / ``speedup_vs_loop`` are the ratios of the medians in the same run (bars:
>= 20x and >= 10x).
"""

import os
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases

GROUP = "mjcf"


def _humanoid_path() -> str:
    import mujoco

    return os.path.join(
        os.path.dirname(mujoco.__file__), "mjx", "test_data", "humanoid", "humanoid.xml"
    )


def _configurations(m: Any, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = m.qpos0 + 0.5 * rng.standard_normal((n, m.nq))
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=-1, keepdims=True)
    return q


def _fk_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "fk"):
        return []
    import mujoco
    from mujoco import mjx

    path = _humanoid_path()
    tree = gs.KinematicTree.from_mjcf(path)
    m = mujoco.MjModel.from_xml_path(path)
    (n,) = config.sizes_for((10_000,), (1_000,))
    q64 = _configurations(m, n, config.seed)
    q = jnp.asarray(q64.astype(config.dtype))

    mx = mjx.put_model(m)
    dx = mjx.make_data(mx)

    def mjx_fk(qpos: Any) -> Any:
        def one(qp: Any) -> Any:
            out = mjx.kinematics(mx, dx.replace(qpos=qp))
            return out.xpos, out.xquat

        return jax.vmap(one)(qpos)

    data = mujoco.MjData(m)

    def mj_loop(qpos: np.ndarray) -> np.ndarray:
        out = np.empty((qpos.shape[0], m.nbody, 7))
        for i in range(qpos.shape[0]):
            data.qpos[:] = qpos[i]
            mujoco.mj_kinematics(m, data)
            out[i, :, :3] = data.xpos
            out[i, :, 3:] = data.xquat
        return out

    cases = [
        Case("geosem", lambda q: tree.forward_kinematics(q).coordinates.parameters(), (q,)),
        Case("mjx", mjx_fk, (q,)),
        Case("mj_loop", mj_loop, (q64,), jit=False),
    ]
    config.log(f"  {GROUP}.fk N={n}: geosem, mjx, mj_kinematics loop")
    timings = time_cases(cases, config, n=n)
    ours = timings["geosem"].seconds_median
    rows = []
    for impl, timing in timings.items():
        extra: dict[str, Any] = {"links": len(tree.links), "bodies": m.nbody, "nq": m.nq}
        if impl == "geosem":
            extra["speedup_vs_mjx"] = round(timings["mjx"].seconds_median / ours, 2)
            extra["speedup_vs_loop"] = round(timings["mj_loop"].seconds_median / ours, 2)
        rows.append(make_row(GROUP, "fk", impl, n, config.dtype, timing, **extra))
    return rows


def mjcf(config: Config) -> list[Row]:
    """FK of MuJoCo's humanoid: geosem vs vmap(mjx.kinematics) vs an mj_kinematics loop."""
    return _fk_rows(config)


GROUPS = {GROUP: mjcf}


def summarize(rows: list[Row], config: Config) -> str:
    lines = []
    for row in rows:
        if row["group"] != GROUP:
            continue
        line = (
            f"{row['op']} {row['impl']} N={row['N']}: {row['seconds_median'] * 1e3:.2f} ms "
            f"({row['throughput_per_s'] / 1e6:.3f} M/s), compile {row['compile_s']:.2f} s"
        )
        if "speedup_vs_mjx" in row:
            line += f", x{row['speedup_vs_mjx']} vs MJX, x{row['speedup_vs_loop']} vs loop"
        lines.append(line)
    return "\n".join(lines)
