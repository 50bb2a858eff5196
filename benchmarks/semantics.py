"""The cost of the semantics: checked vs bare runtime, and the trace-time cost of the checks.

Rows (group ``sem``):

- ``compose``: batched ``gs.compose`` of two semantic Poses vs ``a @ b`` on bare SE3;
- ``spray_chain``: the paper's outline (one inverse, two order-free compositions) on
  semantic Poses vs the same matrix products on bare SE3;
- ``trace``: wall time to trace (``jax.make_jaxpr``) the spray chain with and without the
  semantics — the whole price of the checks, paid once per compilation;
- ``rules``: the semantic rules alone, without JAX: the spray chain (one inverse, two
  order-free compositions) on coordinate semantics (impl ``chain``), and building one
  ``PoseCoordinatesSemantics`` from its seven labels (impl ``construct``).

The goal for the runtime ratio semantic / bare is 1.00 within noise: the compiled programs
are identical (``tests/test_zero_cost.py`` proves it on the optimised HLO).
"""

import statistics
import time
from typing import Any

import jax

import geosem_jax as gs
from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases

GROUP = "sem"
FULL_SIZES = (1, 1_000, 1_000_000)
QUICK_SIZES = (1, 1_000, 100_000)

S = gs.PoseCoordinatesSemantics
O1_B = S("o1", "o1", "O1", "b", "b", "B", "b")
O2_E = S("o2", "o2", "O2", "e", "e", "E", "e")
O2_O1 = S("o2", "o2", "O2", "o1", "o1", "O1", "o1")


def _poses(n: int, seed: int, dtype: Any) -> tuple[gs.SE3, gs.SE3, gs.SE3]:
    keys = jax.random.split(jax.random.PRNGKey(seed), 3)
    return tuple(gs.SE3.sample_uniform(k, (n,), dtype) for k in keys)  # type: ignore[return-value]


def checked_compose(x: gs.Pose, y: gs.Pose) -> gs.Pose:
    return gs.compose(x, y)


def bare_compose(x: gs.SE3, y: gs.SE3) -> gs.SE3:
    return x @ y


def checked_spray_chain(o1_b: gs.Pose, o2_e: gs.Pose, o2_o1: gs.Pose) -> gs.Pose:
    return gs.compose(gs.compose(o2_o1, gs.inverse(o2_e)), o1_b)


def bare_spray_chain(o1_b: gs.SE3, o2_e: gs.SE3, o2_o1: gs.SE3) -> gs.SE3:
    return o1_b @ (o2_o1 @ o2_e.inverse())


def _runtime_rows(config: Config) -> list[Row]:
    rows: list[Row] = []
    dtype = jax.numpy.dtype(config.dtype)
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        a, b, c = _poses(n, config.seed, dtype)
        pa, pb, pc = gs.Pose(O1_B, a), gs.Pose(O2_E, b), gs.Pose(O2_O1, c)
        b_c = gs.Pose(gs.PoseCoordinatesSemantics("e", "e", "E", "o2", "o2", "O2", "o2"), b)
        comparisons = {
            "compose": [
                Case("semantic", checked_compose, (b_c, pc)),
                Case("bare", bare_compose, (c, b)),
            ],
            "spray_chain": [
                Case("semantic", checked_spray_chain, (pa, pb, pc)),
                Case("bare", bare_spray_chain, (a, b, c)),
            ],
        }
        for op, cases in comparisons.items():
            if not config.wants(GROUP, op):
                continue
            config.log(f"  {GROUP}.{op} N={n}: semantic vs bare")
            timings = time_cases(cases, config, n=n)
            ratio = timings["semantic"].seconds_median / timings["bare"].seconds_median
            for case in cases:
                rows.append(
                    make_row(
                        GROUP,
                        op,
                        case.impl,
                        n,
                        config.dtype,
                        timings[case.impl],
                        semantic_over_bare=round(ratio, 3),
                    )
                )
    return rows


def _trace_seconds(fn: Any, args: tuple[Any, ...], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        jax.make_jaxpr(fn)(*args)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def _trace_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "trace"):
        return []
    a, b, c = _poses(8, config.seed, jax.numpy.dtype(config.dtype))
    repeats = 20 if config.quick else 100
    semantic = _trace_seconds(
        checked_spray_chain, (gs.Pose(O1_B, a), gs.Pose(O2_E, b), gs.Pose(O2_O1, c)), repeats
    )
    bare = _trace_seconds(bare_spray_chain, (a, b, c), repeats)
    rows = []
    for impl, seconds in (("semantic", semantic), ("bare", bare)):
        rows.append(
            {
                "group": GROUP,
                "op": "trace",
                "impl": impl,
                "N": 8,
                "dtype": config.dtype,
                "seconds_median": seconds,
                "throughput_per_s": 1.0 / seconds,
                "samples": repeats,
                "check_overhead_s": round(semantic - bare, 6),
            }
        )
    return rows


def _best_seconds(fn: Any, repeats: int, inner: int = 100) -> float:
    """The fastest of ``repeats`` timings of ``inner`` calls, per call (no JAX involved)."""
    best = float("inf")
    for _ in range(repeats):
        started = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - started) / inner)
    return best


def _rules_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "rules"):
        return []
    repeats = 20 if config.quick else 200
    cases = {
        "chain": lambda: gs.compose(gs.compose(O2_O1, O2_E.inverse()), O1_B),
        "construct": lambda: S("o1", "o1", "O1", "b", "b", "B", "b"),
    }
    rows = []
    for impl, fn in cases.items():
        seconds = _best_seconds(fn, repeats)
        rows.append(
            {
                "group": GROUP,
                "op": "rules",
                "impl": impl,
                "N": 1,
                "dtype": config.dtype,
                "seconds_median": seconds,
                "throughput_per_s": 1.0 / seconds,
                "samples": repeats,
            }
        )
    return rows


def semantics(config: Config) -> list[Row]:
    """Runtime of checked vs bare programs, and the trace-time cost of the checks."""
    return _runtime_rows(config) + _trace_rows(config) + _rules_rows(config)


GROUPS = {GROUP: semantics}


def summarize(rows: list[Row], config: Config) -> str:
    """Semantic / bare runtime ratios per op and N, and the trace-time overhead."""
    mine = [r for r in rows if r["group"] == GROUP]
    lines = [f"{'op':<12} {'N':>8} {'semantic/bare':>14}"]
    for row in mine:
        if row["impl"] == "semantic" and row["op"] not in ("trace", "rules"):
            lines.append(f"{row['op']:<12} {row['N']:>8} {row['semantic_over_bare']:>14.3f}")
    trace = {r["impl"]: r for r in mine if r["op"] == "trace"}
    if trace:
        lines.append(
            "trace of the spray chain: semantic "
            f"{trace['semantic']['seconds_median'] * 1e3:.2f} ms, "
            f"bare {trace['bare']['seconds_median'] * 1e3:.2f} ms "
            f"(checks add {trace['semantic']['check_overhead_s'] * 1e3:.2f} ms per trace)"
        )
    rules = {r["impl"]: r for r in mine if r["op"] == "rules"}
    if rules:
        lines.append(
            f"rules of the spray chain {rules['chain']['seconds_median'] * 1e6:.1f} us, "
            f"one PoseCoordinatesSemantics {rules['construct']['seconds_median'] * 1e6:.1f} us"
        )
    return "\n".join(lines)
