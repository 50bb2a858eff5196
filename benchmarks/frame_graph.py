"""The frame graph: a lookup against the hand-written composition, and its trace cost.

Rows (group ``graph``):

- ``lookup5``: ``graph.pose("x", "w")`` along a 5-edge path whose edges are stored in mixed
  directions (two of them inverted), in a graph of 7 edges, vs the same product of ``@`` and
  ``inverse()`` written by hand on the bare SE3 coordinates (``tests/test_frame_graph.py``
  proves the optimised HLO identical). Bar: graph / hand <= 1.05 at N = 1e6.
- ``trace200``: wall time of ``jax.jit(lookup).lower(graph)`` (trace + lower, no compile) of
  one lookup between the two frames farthest apart in a random 200-frame tree (edges in
  random directions), each repeat on a freshly built graph so no path is cached; and of the
  same composition written by hand on the bare coordinates (the same 199 arguments), which
  traces the SE3 kernels once per edge where the graph traces them once per shape.
  Bar: 100 ms.
- ``compile``: wall time of ``jax.jit(f).lower(x).compile()`` (trace, lower and XLA compile)
  of a chain of 200 ``SE3 @`` products, geosem against jaxlie side by side (bar: geosem <=
  2x jaxlie), and of a lookup along a path of 200 and of 1000 edges, a third of them stored
  inverted (bars: 2 s and 10 s). Issue 28.14: before each traced product became its own
  kernel (an ``optimization_barrier``), XLA:CPU fused the chain into one loop and compiled
  200 products in 37 s (jaxlie 0.76 s), a 200-edge lookup in 39 s, 1000 edges not in 300 s.
"""

import statistics
import time
from typing import Any

import jax
import numpy as np

import geosem_jax as gs
from benchmarks._report import Row, make_row, paired_ratio
from benchmarks._timing import Case, Config, time_cases

GROUP = "graph"
FULL_SIZES = (1_000, 1_000_000)
QUICK_SIZES = (1_000, 100_000)
TRACE_FRAMES = 200


def _semantics(child: str, parent: str) -> gs.PoseCoordinatesSemantics:
    return gs.PoseCoordinatesSemantics(
        child, child, child.upper(), parent, parent, parent.upper(), parent
    )


def five_edge_graph(n: int, seed: int, dtype: Any) -> gs.FrameGraph:
    """The path w - a - b - c - d - x (edges a|b and c|d stored inverted) and two edges off it."""
    keys = jax.random.split(jax.random.PRNGKey(seed), 7)
    pairs = [("c", "d"), ("y", "a"), ("a", "w"), ("x", "d"), ("a", "b"), ("w", "z"), ("c", "b")]
    return gs.FrameGraph(
        gs.Pose(_semantics(child, parent), gs.SE3.sample_uniform(key, (n,), dtype))
        for (child, parent), key in zip(pairs, keys, strict=True)
    )


def graph_lookup(graph: gs.FrameGraph) -> gs.Pose:
    return graph.pose("x", "w")


def hand_lookup(
    c_d: gs.SE3, y_a: gs.SE3, a_w: gs.SE3, x_d: gs.SE3, a_b: gs.SE3, w_z: gs.SE3, c_b: gs.SE3
) -> gs.SE3:
    return a_w @ (a_b.inverse() @ (c_b @ (c_d.inverse() @ x_d)))


def _lookup_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "lookup5"):
        return []
    rows: list[Row] = []
    dtype = jax.numpy.dtype(config.dtype)
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        graph = five_edge_graph(n, config.seed, dtype)
        coordinates = tuple(edge.coordinates for edge in graph.edges)
        cases = [
            Case("graph", graph_lookup, (graph,)),
            Case("hand", hand_lookup, coordinates),
        ]
        config.log(f"  {GROUP}.lookup5 N={n}: graph vs hand")
        timings = time_cases(cases, config, n=n)
        made = {
            case.impl: make_row(GROUP, "lookup5", case.impl, n, config.dtype, timings[case.impl])
            for case in cases
        }
        ratio = timings["graph"].seconds_median / timings["hand"].seconds_median
        paired = paired_ratio(made["hand"], made["graph"])
        for row in made.values():
            row["graph_over_hand"] = round(ratio, 3)
            row["graph_over_hand_paired"] = None if paired is None else round(paired, 3)
            rows.append(row)
    return rows


def random_tree_edges(
    frames: int, seed: int, dtype: Any
) -> tuple[list[gs.Pose], str, str, list[tuple[int, bool]]]:
    """Edges of a random tree of ``frames`` frames in random directions, its two frames
    farthest apart (``of``, ``wrt``: the ends of its longest path), and that path from ``wrt``
    to ``of`` as ``(edge index, stored inverted)`` steps."""
    rng = np.random.default_rng(seed)
    keys = jax.random.split(jax.random.PRNGKey(seed), frames - 1)
    names = [f"f{i}" for i in range(frames)]
    parent = [-1] + [int(rng.integers(0, i)) for i in range(1, frames)]
    edges = []
    stored_child = {}
    adjacency: dict[int, list[tuple[int, int]]] = {i: [] for i in range(frames)}
    for i in range(1, frames):
        child, ref = i, parent[i]
        if rng.random() < 0.5:
            child, ref = ref, child
        stored_child[i - 1] = child
        edges.append(
            gs.Pose(
                _semantics(names[child], names[ref]),
                gs.SE3.sample_uniform(keys[i - 1], (), dtype),
            )
        )
        adjacency[i].append((parent[i], i - 1))
        adjacency[parent[i]].append((i, i - 1))

    def farthest(start: int) -> tuple[int, dict[int, tuple[int, int] | None]]:
        came_from: dict[int, tuple[int, int] | None] = {start: None}
        queue = [start]
        for node in queue:
            for other, edge in adjacency[node]:
                if other not in came_from:
                    came_from[other] = (node, edge)
                    queue.append(other)
        return queue[-1], came_from

    of, _ = farthest(0)
    wrt, came_from = farthest(of)
    # came_from leads from wrt back to of: the path wrt -> of in order, each step as
    # Pose(next wrt node), stored that way or inverted.
    steps = []
    node = wrt
    while node != of:
        step = came_from[node]
        assert step is not None
        nxt, edge = step
        steps.append((edge, stored_child[edge] != nxt))
        node = nxt
    return edges, names[of], names[wrt], steps


def _trace_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "trace200"):
        return []
    dtype = jax.numpy.dtype(config.dtype)
    edges, of, wrt, steps = random_tree_edges(TRACE_FRAMES, config.seed, dtype)
    coordinates = [edge.coordinates for edge in edges]
    repeats = 5 if config.quick else 20

    def by_hand(*c: gs.SE3) -> gs.SE3:
        result = None
        for edge, inverted in reversed(steps):  # T_w_a @ (T_a_b @ ...), as the graph
            step = c[edge].inverse() if inverted else c[edge]
            result = step if result is None else step @ result
        assert result is not None
        return result

    seconds: dict[str, list[float]] = {"graph": [], "hand": []}
    for _ in range(repeats):
        graph = gs.FrameGraph(edges)  # a fresh structure: no cached path

        def lookup(g: gs.FrameGraph) -> gs.Pose:
            return g.pose(of, wrt)

        started = time.perf_counter()
        jax.jit(lookup).lower(graph)
        seconds["graph"].append(time.perf_counter() - started)

        def hand(*c: gs.SE3) -> gs.SE3:  # a fresh function: no jit cache
            return by_hand(*c)

        started = time.perf_counter()
        jax.jit(hand).lower(*coordinates)
        seconds["hand"].append(time.perf_counter() - started)
    rows = []
    for impl, values in seconds.items():
        median = statistics.median(values)
        rows.append(
            {
                "group": GROUP,
                "op": "trace200",
                "impl": impl,
                "N": TRACE_FRAMES,
                "dtype": config.dtype,
                "seconds_median": median,
                "seconds_min": min(values),
                "throughput_per_s": 1.0 / median,
                "samples": repeats,
                "path_edges": len(steps),
            }
        )
    return rows


COMPILE_CHAIN = 200
COMPILE_LOOKUPS = (200, 1000)


def _compile_seconds(fn: Any, *args: Any) -> float:
    started = time.perf_counter()
    jax.jit(fn).lower(*args).compile()
    return time.perf_counter() - started


def _compile_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "compile"):
        return []
    import jaxlie

    n = COMPILE_CHAIN
    p = np.tile(np.array([1.0, 0, 0, 0, 0.1, 0, 0], config.dtype), (n, 1))

    def chain_geosem(p: Any) -> Any:
        T = gs.SE3.from_parameters(p[0])
        for i in range(1, n):
            T = T @ gs.SE3.from_parameters(p[i])
        return T.parameters()

    def chain_jaxlie(p: Any) -> Any:
        T = jaxlie.SE3(p[0])
        for i in range(1, n):
            T = T @ jaxlie.SE3(p[i])
        return T.wxyz_xyz

    rows: list[Row] = []

    def row(op: str, impl: str, size: int, seconds: float) -> Row:
        return {
            "group": GROUP,
            "op": op,
            "impl": impl,
            "N": size,
            "dtype": config.dtype,
            "seconds_median": seconds,
            "seconds_min": seconds,
            "throughput_per_s": 1.0 / seconds,
            "samples": 1,
        }

    for impl, fn in (("jaxlie", chain_jaxlie), ("geosem", chain_geosem)):
        rows.append(row("compile_chain", impl, n, _compile_seconds(fn, p)))
    rng = np.random.default_rng(config.seed)
    for edges in COMPILE_LOOKUPS:
        poses = []
        for i in range(1, edges + 1):
            T = gs.SE3.exp(rng.normal(size=6).astype(config.dtype))
            child, parent = (f"f{i}", f"f{i - 1}") if i % 3 else (f"f{i - 1}", f"f{i}")
            poses.append(gs.Pose(_semantics(child, parent), T))
        graph = gs.FrameGraph(poses)
        end = f"f{edges}"

        def lookup(g: gs.FrameGraph, end: str = end) -> Any:
            return g.pose(end, "f0").coordinates.parameters()

        rows.append(row("compile_lookup", "graph", edges, _compile_seconds(lookup, graph)))
    return rows


def frame_graph(config: Config) -> list[Row]:
    """Frame-graph lookup vs the hand-written composition, the trace cost of a lookup, and
    compile times of long chains of products."""
    return _lookup_rows(config) + _trace_rows(config) + _compile_rows(config)


GROUPS = {GROUP: frame_graph}


def summarize(rows: list[Row], config: Config) -> str:
    """Graph / hand runtime per N, and the trace + lower time in the 200-frame graph."""
    mine = [r for r in rows if r["group"] == GROUP]
    lines = [f"{'op':<10} {'N':>8} {'graph/hand':>11} {'paired':>7}"]
    for row in mine:
        if row["op"] == "lookup5" and row["impl"] == "graph":
            paired = row["graph_over_hand_paired"]
            lines.append(
                f"{'lookup5':<10} {row['N']:>8} {row['graph_over_hand']:>11.3f} "
                f"{'' if paired is None else f'{paired:.3f}':>7}"
            )
    trace = {r["impl"]: r for r in mine if r["op"] == "trace200"}
    if trace:
        graph, hand = trace["graph"], trace["hand"]
        lines.append(
            f"trace + lower of one lookup ({graph['path_edges']} edges) in a "
            f"{graph['N']}-frame graph: {graph['seconds_median'] * 1e3:.1f} ms median "
            f"(min {graph['seconds_min'] * 1e3:.1f}; bar 100 ms); the same composition by "
            f"hand {hand['seconds_median'] * 1e3:.1f} ms (min {hand['seconds_min'] * 1e3:.1f})"
        )
    chain = {r["impl"]: r for r in mine if r["op"] == "compile_chain"}
    if chain:
        g, j = chain["geosem"]["seconds_median"], chain["jaxlie"]["seconds_median"]
        lines.append(
            f"compile of a chain of {chain['geosem']['N']} SE3 @: geosem {g:.2f} s, jaxlie "
            f"{j:.2f} s, ratio {g / j:.2f} (bar 2)"
        )
    for r in mine:
        if r["op"] == "compile_lookup":
            bar = 2.0 if r["N"] <= 200 else 10.0
            lines.append(
                f"compile of a lookup along {r['N']} edges: {r['seconds_median']:.2f} s "
                f"(bar {bar:g} s)"
            )
    return "\n".join(lines)
