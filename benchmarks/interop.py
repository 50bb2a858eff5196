"""Single checked poses outside ``jit``: NumPy coordinates (the §7 adapter) vs JAX dispatch.

Rows (group ``interop``), at N = 1 (one pose; also N = 1000 to show where the paths cross):

- ``compose``: ``gs.compose`` of two semantic Poses; ``inverse``: ``pose.inverse()``;
  ``spray_chain``: the paper's outline (one inverse, two order-free compositions).

- ``numpy``: Poses holding NumPy ``(4, 4)`` matrices (the ``geosem_jax.interop`` adapter),
  eager: the semantic checks in Python, the maths in NumPy, no JAX dispatch;
- ``jax_eager``: Poses holding ``gs.SE3``, eager: every ``SE3`` op a JAX dispatch;
- ``jax_jit``: the same function under ``jax.jit`` (one compiled call; checks at trace time);
- ``numpy_bare``: the bare NumPy matrix products, no semantics (the floor of ``numpy``).

Every row's result is checked against ``numpy_bare`` (``check``: ``ok`` below 2e-4 in float32,
1e-9 in float64). The summary gives
``jax_jit / numpy`` and ``jax_eager / numpy`` time ratios per op and N.
"""

from typing import Any

import jax
import numpy as np

import geosem_jax as gs
from benchmarks._report import Row, make_row, max_abs_error, paired_ratio
from benchmarks._timing import Case, Config, time_cases

GROUP = "interop"
FULL_SIZES = (1, 1_000)
QUICK_SIZES = (1, 1_000)

S = gs.PoseCoordinatesSemantics
O1_B = S("o1", "o1", "O1", "b", "b", "B", "b")
O2_E = S("o2", "o2", "O2", "e", "e", "E", "e")
O2_O1 = S("o2", "o2", "O2", "o1", "o1", "O1", "o1")
E_O2 = S("e", "e", "E", "o2", "o2", "O2", "o2")


def _compose(x: gs.Pose, y: gs.Pose) -> gs.Pose:
    return gs.compose(x, y)


def _inverse(x: gs.Pose) -> gs.Pose:
    return x.inverse()


def _spray_chain(o1_b: gs.Pose, o2_e: gs.Pose, o2_o1: gs.Pose) -> gs.Pose:
    return gs.compose(gs.compose(o2_o1, gs.inverse(o2_e)), o1_b)


def _bare_compose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.matmul(y, x)  # compose(Pose(e wrt o2), Pose(o2 wrt o1)) = T_o1_o2 @ T_o2_e


def _bare_inverse(x: np.ndarray) -> np.ndarray:
    # [R t; 0 1]^-1 = [R^T -R^T t; 0 1], as the adapter computes it
    rt = np.swapaxes(x[..., :3, :3], -1, -2)
    out = np.zeros_like(x)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.matmul(rt, x[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def _bare_spray_chain(o1_b: np.ndarray, o2_e: np.ndarray, o2_o1: np.ndarray) -> np.ndarray:
    return o1_b @ (o2_o1 @ _bare_inverse(o2_e))


def _matrix(result: Any) -> np.ndarray:
    c = result.coordinates if isinstance(result, gs.Pose) else result
    return np.asarray(c.as_matrix() if isinstance(c, gs.SE3) else c)


def _check(error: float, tol: float) -> str:
    return "ok" if error < tol else f"max abs err {error:.2g} vs numpy_bare"


def _matrices(n: int, seed: int, dtype: Any) -> list[np.ndarray]:
    keys = jax.random.split(jax.random.PRNGKey(seed), 3)
    batch = () if n == 1 else (n,)
    return [np.asarray(gs.SE3.sample_uniform(k, batch, dtype).as_matrix()) for k in keys]


def interop(config: Config) -> list[Row]:
    """NumPy-backed semantic Poses vs JAX dispatch (eager and jitted) for small batches."""
    rows: list[Row] = []
    dtype = np.dtype(config.dtype)
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        m_a, m_b, m_c = _matrices(n, config.seed, dtype)
        se3 = [gs.SE3.from_matrix(m) for m in (m_a, m_b, m_c)]
        np_a, np_b, np_c = (
            gs.Pose(s, m) for s, m in zip((O1_B, O2_E, O2_O1), (m_a, m_b, m_c), strict=True)
        )
        jx_a, jx_b, jx_c = (gs.Pose(s, t) for s, t in zip((O1_B, O2_E, O2_O1), se3, strict=True))
        np_eo2, jx_eo2 = gs.Pose(E_O2, m_b), gs.Pose(E_O2, se3[1])
        comparisons = {
            "compose": (
                _compose,
                (np_eo2, np_c),
                (jx_eo2, jx_c),
                Case("numpy_bare", _bare_compose, (m_b, m_c), jit=False),
            ),
            "inverse": (
                _inverse,
                (np_b,),
                (jx_b,),
                Case("numpy_bare", _bare_inverse, (m_b,), jit=False),
            ),
            "spray_chain": (
                _spray_chain,
                (np_a, np_b, np_c),
                (jx_a, jx_b, jx_c),
                Case("numpy_bare", _bare_spray_chain, (m_a, m_b, m_c), jit=False),
            ),
        }
        for op, (fn, numpy_args, jax_args, bare) in comparisons.items():
            if not config.wants(GROUP, op):
                continue
            config.log(f"  {GROUP}.{op} N={n}: numpy vs jax eager vs jax jit")
            cases = [
                Case("numpy", fn, numpy_args, jit=False),
                Case("jax_eager", fn, jax_args, jit=False),
                Case("jax_jit", fn, jax_args),
                bare,
            ]
            timings = time_cases(cases, config, n=n, keep_outputs=True)
            reference = _matrix(timings["numpy_bare"].output)
            numpy_s = timings["numpy"].seconds_median
            tol = 2e-4 if dtype == np.float32 else 1e-9
            for case in cases:
                timing = timings[case.impl]
                rows.append(
                    make_row(
                        GROUP,
                        op,
                        case.impl,
                        n,
                        config.dtype,
                        timing,
                        check=_check(max_abs_error(_matrix(timing.output), reference), tol),
                        over_numpy=round(timing.seconds_median / numpy_s, 3),
                    )
                )
    return rows


GROUPS = {GROUP: interop}


def summarize(rows: list[Row], config: Config) -> str:
    """Per op and N: time of each JAX path over the NumPy path (> 1: NumPy is faster), as
    paired ratios (median over rounds)."""
    mine = [r for r in rows if r["group"] == GROUP]
    lines = [f"{'op':<12} {'N':>6} {'jax_eager/numpy':>16} {'jax_jit/numpy':>14}"]
    by_key: dict[tuple[str, int], dict[str, Row]] = {}
    for row in mine:
        by_key.setdefault((row["op"], row["N"]), {})[row["impl"]] = row
    for (op, n), impls in by_key.items():
        if not {"numpy", "jax_eager", "jax_jit"} <= impls.keys():
            continue
        ratios = [paired_ratio(impls["numpy"], impls[k]) for k in ("jax_eager", "jax_jit")]
        lines.append(
            f"{op:<12} {n:>6} "
            + " ".join(
                f"{r:>{w}.2f}" if r else f"{'-':>{w}}"
                for r, w in zip(ratios, (16, 14), strict=True)
            )
        )
    return "\n".join(lines)
