"""Batched SE3/SO3 kernels: geosem_jax against hand-written jnp, jaxlie and a memory bound.

Implementations compared, side by side in one process (see ``README.md``):

``geosem``
    ``geosem_jax.SE3``/``SO3`` methods under ``jax.jit``; groups stored as one interleaved
    parameter array ``(N, 8)``/``(N, 4)`` (the library's layout: SE3's ``wxyz_xyz`` row
    padded with a zero), points ``(N, 3)`` and
    tangents ``(N, 6)`` interleaved.
``hand_aos``
    Hand-written fused quaternion kernels on interleaved arrays ``(N, 7)``/``(N, 4)``/
    ``(N, 6)``/``(N, 3)``, written the usual way: components ``x[..., i]``, result
    ``jnp.stack(..., axis=-1)``.
``hand_aos_t``
    The same maths and the same ``(N, k)`` arrays in and out, but unpacked as rows of ``x.T``
    and packed as ``jnp.stack(..., axis=0).T``. XLA:CPU then emits one loop writing the output
    contiguously (a transpose fusion) instead of a strided minor-axis concatenate; this is the
    fastest ``(N, k)`` formulation we found.
``hand_soa``
    The same maths on separate component arrays in *and* out (structure of arrays, points and
    tangents included): each input and output float is its own contiguous ``(N,)`` array.
``hand_mixed``
    (apply, exp, log) group elements as separate component arrays (geosem's first layout),
    points/tangents as ``(N, k)`` arrays, these unpacked/packed the ``hand_aos_t`` way.
``hand_packed``
    The same maths on one component-major array ``(k, N)`` in and out (structure of arrays
    in a single buffer): how separate components would do with one output buffer.
``hand_split``
    (SE3 ops) the transform as two arrays, quaternions ``(N, 4)`` and translations ``(N, 3)``
    (a two-leaf storage), unpacked and packed as in ``hand_aos_t``; a group result is two
    arrays.
``hand_pad8``
    (SE3 ops) the transform as one ``(N, 8)`` array, the ``(N, 7)`` row padded with a zero
    (a power-of-two row stride); a group result is ``(N, 8)`` too.
``hand_best``
    Derived: the fastest of the ``hand_*`` rows (``best_of`` names it).
``jaxlie``
    ``jaxlie.SE3``/``SO3`` under ``jax.jit``, when importable.
``copy_soa``, ``copy_flat``, ``copy``
    The memory bound: kernels that read exactly as many floats per element as the operation
    does and write exactly as many, with one add per input float. ``copy_soa``: separate
    contiguous ``(N,)`` arrays, ``out_j = sum(in[j::n_out])`` (one XLA kernel per output);
    ``copy_flat``: one flat array in, one out, the output the sum of the input's chunks (one
    kernel). ``copy`` is the faster of the two. No implementation can move fewer bytes;
    ``x copy`` in the table is a throughput relative to ``copy``.

All hand-written kernels use the same branch-free formulas (no matrix conversions):
Hamilton products, ``v + w t + u × t`` with ``t = 2 u × v`` for rotations, and for exp/log
one ``sin``/``cos`` of the half angle (resp. one ``atan2``) with short Taylor series near
zero selected by ``jnp.where``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from benchmarks._report import Row, derive_best, largest_n, make_row, max_abs_error, paired_ratio
from benchmarks._timing import Case, Config, time_cases
from benchmarks.hand_kernels import (
    SE3_KINDS,
    VECTOR_KINDS,
    Comps,
    aos,
    copy_flat,
    copy_soa,
    k_se3_apply,
    k_se3_compose,
    k_se3_exp,
    k_se3_inverse,
    k_se3_log,
    k_so3_compose,
    mixed,
    pack,
    pack_rows,
    pack_t,
    pad8,
    soa,
    split,
    unpack,
    unpack_t,
)

try:  # jaxlie is optional (the "bench" extra)
    import jaxlie
except ImportError:  # pragma: no cover
    jaxlie = None

GROUP = "lie"
FULL_SIZES = (1, 1_000, 100_000, 1_000_000)
QUICK_SIZES = (1, 1_000, 100_000)
CHECK_N = 1_000
BAR_OPS = ("se3_compose", "se3_apply")


# ------------------------------------------------------------------------------------------
# Operations
# ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Op:
    name: str
    inputs: tuple[str, ...]
    """Kinds of the inputs: ``se3``, ``so3``, ``points``, ``tangent``, ``se3_log``."""
    out_width: int
    kernel: Callable[..., Comps]
    geosem: Callable[..., Any]
    jaxlie: Callable[..., Any] | None
    geosem_out: Callable[[Any], Any]
    jaxlie_out: Callable[[Any], Any] | None


VECTOR_OUT = ("se3_apply", "se3_log")
"""Ops whose geosem result is an ``(N, k)`` array (the others return a group)."""


def _se3_params(t: Any) -> jax.Array:
    return t.parameters()


OPS: tuple[Op, ...] = (
    Op(
        "se3_compose",
        ("se3", "se3"),
        7,
        k_se3_compose,
        lambda a, b: a.compose(b),
        lambda a, b: a @ b,
        _se3_params,
        lambda t: t.wxyz_xyz,
    ),
    Op(
        "se3_inverse",
        ("se3",),
        7,
        k_se3_inverse,
        lambda a: a.inverse(),
        lambda a: a.inverse(),
        _se3_params,
        lambda t: t.wxyz_xyz,
    ),
    Op(
        "se3_apply",
        ("se3", "points"),
        3,
        k_se3_apply,
        lambda a, p: a.apply(p),
        lambda a, p: a.apply(p),
        lambda p: p,
        lambda p: p,
    ),
    Op(
        "se3_exp",
        ("tangent",),
        7,
        k_se3_exp,
        lambda xi: gs.SE3.exp(xi),
        lambda xi: jaxlie.SE3.exp(xi),
        _se3_params,
        lambda t: t.wxyz_xyz,
    ),
    Op(
        "se3_log",
        ("se3_log",),
        6,
        k_se3_log,
        lambda a: a.log(),
        lambda a: a.log(),
        lambda v: v,
        lambda v: v,
    ),
    Op(
        "so3_compose",
        ("so3", "so3"),
        4,
        k_so3_compose,
        lambda a, b: a.compose(b),
        lambda a, b: a @ b,
        lambda r: r.parameters(),
        lambda r: r.wxyz,
    ),
)


OPS_INDEX = {op.name: i for i, op in enumerate(OPS)}


def _unit_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Haar-uniform rotations, as ``SO3.sample_uniform``: normalised Gaussian ``wxyz``."""
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _canonical_inputs(op: Op, n: int, dtype: Any, seed: int) -> list[np.ndarray]:
    """Interleaved float arrays ``(n, width)`` for the inputs of ``op`` (numpy: no compiles).

    Group elements are distributed as ``SE3/SO3.sample_uniform`` (uniform rotations,
    translations uniform in ``[-1, 1]^3``), points are standard normal. Tangents for exp and
    the rotations for log have angles uniform in ``[0, 0.95 pi)``, a tenth of them shrunk by
    1e-3 (the small-angle branch): exp/log are unique and smooth there, so every
    implementation must agree.
    """
    rng = np.random.default_rng([seed, n, OPS_INDEX[op.name]])
    arrays = []
    for kind in op.inputs:
        if kind == "se3":
            x = np.concatenate([_unit_quaternions(rng, n), rng.uniform(-1, 1, (n, 3))], -1)
        elif kind == "so3":
            x = _unit_quaternions(rng, n)
        elif kind == "points":
            x = rng.standard_normal((n, 3))
        elif kind in ("tangent", "se3_log"):
            axis = rng.standard_normal((n, 3))
            axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
            angle = 0.95 * np.pi * rng.uniform(0, 1, (n, 1))
            angle[::10] *= 1e-3
            v = rng.uniform(-1, 1, (n, 3))
            if kind == "tangent":
                x = np.concatenate([v, axis * angle], -1)
            else:
                q = np.concatenate([np.cos(angle / 2), np.sin(angle / 2) * axis], -1)
                x = np.concatenate([q, v], -1)
        else:  # pragma: no cover
            raise ValueError(kind)
        arrays.append(np.ascontiguousarray(x, dtype=dtype))
    return arrays


def _geosem_input(kind: str, x: np.ndarray) -> Any:
    if kind in ("se3", "se3_log"):
        return gs.SE3.from_parameters(jnp.asarray(x))
    if kind == "so3":
        return gs.SO3.from_quaternion_wxyz(jnp.asarray(x))
    return jnp.asarray(x)


def _jaxlie_input(kind: str, x: np.ndarray) -> Any:
    if kind in ("se3", "se3_log"):
        return jaxlie.SE3(wxyz_xyz=jnp.asarray(x))
    if kind == "so3":
        return jaxlie.SO3(wxyz=jnp.asarray(x))
    return jnp.asarray(x)


def _soa_input(x: np.ndarray) -> Comps:
    return tuple(jnp.asarray(np.ascontiguousarray(x[:, i])) for i in range(x.shape[1]))


def _cases(op: Op, xs: list[np.ndarray]) -> tuple[list[Case], dict[str, Callable]]:
    """The implementations of ``op`` on inputs ``xs`` and, per impl, output -> ``(n, k)``."""
    to_canon: dict[str, Callable] = {}
    cases = [
        Case(
            "geosem",
            op.geosem,
            tuple(_geosem_input(k, x) for k, x in zip(op.inputs, xs, strict=True)),
        )
    ]
    to_canon["geosem"] = op.geosem_out
    aos_args = tuple(jnp.asarray(x) for x in xs)
    cases.append(Case("hand_aos", aos(op.kernel, unpack, pack), aos_args))
    cases.append(Case("hand_aos_t", aos(op.kernel, unpack_t, pack_t), aos_args))
    to_canon["hand_aos"] = to_canon["hand_aos_t"] = lambda y: y
    cases.append(Case("hand_soa", soa(op.kernel), tuple(_soa_input(x) for x in xs)))
    to_canon["hand_soa"] = lambda c: jnp.stack(c, axis=-1)
    vector_out = op.name in VECTOR_OUT
    if vector_out or any(k in VECTOR_KINDS for k in op.inputs):
        # groups as separate components (geosem's first layout), points/tangents (N, k)
        # (these unpacked and packed the transposed way, as in hand_aos_t).
        mixed_args = tuple(
            jnp.asarray(x) if k in VECTOR_KINDS else _soa_input(x)
            for k, x in zip(op.inputs, xs, strict=True)
        )
        cases.append(Case("hand_mixed", mixed(op.kernel, op.inputs, vector_out), mixed_args))
        to_canon["hand_mixed"] = (lambda y: y) if vector_out else to_canon["hand_soa"]
    if any(k in SE3_KINDS for k in op.inputs):
        group_out = not vector_out and op.out_width == 7
        split_args = tuple(
            (
                jnp.asarray(np.ascontiguousarray(x[:, :4])),
                jnp.asarray(np.ascontiguousarray(x[:, 4:])),
            )
            if k in SE3_KINDS
            else jnp.asarray(x)
            for k, x in zip(op.inputs, xs, strict=True)
        )
        cases.append(Case("hand_split", split(op.kernel, op.inputs, group_out), split_args))
        to_canon["hand_split"] = (lambda y: jnp.concatenate(y, -1)) if group_out else (lambda y: y)
        pad_args = tuple(
            jnp.asarray(np.concatenate([x, np.zeros_like(x[:, :1])], -1))
            if k in SE3_KINDS
            else jnp.asarray(x)
            for k, x in zip(op.inputs, xs, strict=True)
        )
        cases.append(Case("hand_pad8", pad8(op.kernel, op.inputs, group_out), pad_args))
        to_canon["hand_pad8"] = (lambda y: y[:, :7]) if group_out else (lambda y: y)
    packed_args = tuple(jnp.asarray(np.ascontiguousarray(x.T)) for x in xs)
    cases.append(Case("hand_packed", aos(op.kernel, tuple, pack_rows), packed_args))
    to_canon["hand_packed"] = lambda y: y.T
    if jaxlie is not None and op.jaxlie is not None:
        args = tuple(_jaxlie_input(k, x) for k, x in zip(op.inputs, xs, strict=True))
        cases.append(Case("jaxlie", op.jaxlie, args))
        to_canon["jaxlie"] = op.jaxlie_out
    components = tuple(c for x in xs for c in _soa_input(x))
    cases.append(Case("copy_soa", copy_soa(op.out_width), components))
    flat = jnp.asarray(np.concatenate([x.ravel() for x in xs]))
    cases.append(Case("copy_flat", copy_flat(xs[0].shape[0], op.out_width), (flat,)))
    return cases, to_canon


def _check(outputs: dict[str, Any], to_canon: dict[str, Callable]) -> dict[str, str]:
    """Every implementation's result against geosem's (max abs error, float32 tolerance)."""
    reference = np.asarray(to_canon["geosem"](outputs["geosem"]))
    results = {}
    for impl, convert in to_canon.items():
        err = max_abs_error(np.asarray(convert(outputs[impl])), reference)
        results[impl] = "ok" if err < 2e-4 else f"max abs err {err:.2g} vs geosem"
    return results


def run_op(op: Op, config: Config) -> list[Row]:
    dtype = np.dtype(config.dtype)
    sizes = config.sizes_for(FULL_SIZES, QUICK_SIZES)
    checks: dict[str, str] = {}
    if CHECK_N not in sizes:
        cases, to_canon = _cases(op, _canonical_inputs(op, CHECK_N, dtype, config.seed))
        outputs = {c.impl: jax.jit(c.fn)(*c.args) for c in cases if c.impl in to_canon}
        checks = _check(outputs, to_canon)
    rows: list[Row] = []
    for n in sizes:
        xs = _canonical_inputs(op, n, dtype, config.seed)
        cases, to_canon = _cases(op, xs)
        n_in = sum(x.shape[1] for x in xs)
        bytes_per_element = (n_in + op.out_width) * dtype.itemsize
        config.log(f"  {GROUP}.{op.name} N={n}: {', '.join(c.impl for c in cases)}")
        timings = time_cases(cases, config, n, keep_outputs=n == CHECK_N)
        if n == CHECK_N:
            checks = _check({k: t.output for k, t in timings.items()}, to_canon)
        op_rows = [
            make_row(
                GROUP,
                op.name,
                c.impl,
                n,
                config.dtype,
                timings[c.impl],
                bytes_per_element=bytes_per_element,
                floats_in=n_in,
                floats_out=op.out_width,
            )
            for c in cases
        ]
        rows += op_rows
    for row in rows:  # the check at CHECK_N applies to every size
        if row["impl"] in checks:
            row["check"] = checks[row["impl"]]
    out: list[Row] = []
    order = ["geosem", "hand_best", "hand_aos", "hand_aos_t", "hand_soa", "hand_mixed"]
    order += ["hand_split", "hand_pad8", "hand_packed", "jaxlie", "copy", "copy_soa", "copy_flat"]
    for n in sizes:
        op_rows = [r for r in rows if r["N"] == n]
        op_rows += derive_best(op_rows, prefix="hand_", name="hand_best")
        op_rows += derive_best(op_rows, prefix="copy_", name="copy")
        op_rows.sort(key=lambda r: order.index(r["impl"]) if r["impl"] in order else 99)
        out += op_rows
    return out


def lie(config: Config) -> list[Row]:
    """All Lie-group operations (``--only lie.se3_compose`` etc. selects some)."""
    rows: list[Row] = []
    for op in OPS:
        if config.wants(GROUP, op.name):
            rows += run_op(op, config)
    return rows


GROUPS = {GROUP: lie}


# ------------------------------------------------------------------------------------------
# Summary
# ------------------------------------------------------------------------------------------


def summarize(rows: list[Row], config: Config) -> str:
    """Per op at the largest N: geosem against jaxlie, the best hand-written kernel, copy.

    Ratios are throughput ratios, paired by round (:func:`paired_ratio`); the ratio of the
    table's medians follows in parentheses where it differs by more than 5 %.
    """
    mine = [r for r in rows if r["group"] == GROUP]
    if not mine:
        return ""
    lines = [
        f"{'op':<12} {'N':>8} {'geosem M/s':>10} {'geosem/jaxlie':>15} "
        f"{'geosem/hand_best':>17} {'hand_best':>11} {'geosem/copy':>13}  bar"
    ]
    for op, n, by_impl in largest_n(rows, GROUP):
        g = by_impl.get("geosem")
        if g is None:
            continue

        def ratio(impl: str, g: Row = g, by_impl: dict = by_impl) -> tuple[float, float] | None:
            r = by_impl.get(impl)
            if r is None:
                return None
            medians = g["throughput_per_s"] / r["throughput_per_s"]
            paired = paired_ratio(g, r)
            return (paired if paired is not None else medians), medians

        def fmt(x: tuple[float, float] | None, width: int) -> str:
            if x is None:
                return f"{'-':>{width}}"
            text = f"{x[0]:.2f}"
            if abs(x[1] / x[0] - 1) > 0.05:
                text += f" ({x[1]:.2f})"
            return f"{text:>{width}}"

        vs_jaxlie, vs_hand, vs_copy = ratio("jaxlie"), ratio("hand_best"), ratio("copy")
        bar = ""
        if op in BAR_OPS:
            ok = (vs_jaxlie or (0, 0))[0] >= 10 and (vs_hand or (0, 0))[0] >= 0.9
            bar = "PASS" if ok else "FAIL"
            bar += " (>=10x jaxlie, >=0.9x hand_best"
            bar += ", at N=1e6)" if n >= 1_000_000 else f"; measured at N={n}, bar is at 1e6)"
        best_of = by_impl["hand_best"]["best_of"] if "hand_best" in by_impl else "-"
        lines.append(
            f"{op:<12} {n:>8} {g['throughput_per_s'] / 1e6:10.1f} {fmt(vs_jaxlie, 15)} "
            f"{fmt(vs_hand, 17)} {best_of:>11} {fmt(vs_copy, 13)}  {bar}"
        )
    return "\n".join(lines)
