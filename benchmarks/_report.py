"""Rows of results: building them, paired ratios, tables, JSON files and the baseline.

A benchmark *group* is a function ``group(config) -> list[Row]``; a benchmark *module* exposes
``GROUPS: dict[str, group]`` and, optionally, ``summarize(rows, config) -> str``. A row is a
plain dict with at least the keys of :data:`ROW_KEYS`::

    {group, op, impl, N, dtype, seconds_median, throughput_per_s, ...}
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np

from benchmarks._timing import BUSY_WARNING, Timing

Row = dict[str, Any]

ROW_KEYS = ("group", "op", "impl", "N", "dtype", "seconds_median", "throughput_per_s")
"""Keys every row has; ``(group, op, impl, N, dtype)`` identifies a row across runs."""

KEY_FIELDS = ("group", "op", "impl", "N", "dtype")


def make_row(
    group: str,
    op: str,
    impl: str,
    n: int,
    dtype: str,
    timing: Timing,
    bytes_per_element: int | None = None,
    **extra: Any,
) -> Row:
    """A row of the results table (``throughput_per_s`` is batch elements per second)."""
    row: Row = {
        "group": group,
        "op": op,
        "impl": impl,
        "N": int(n),
        "dtype": dtype,
        "seconds_median": timing.seconds_median,
        "throughput_per_s": n / timing.seconds_median,
        "seconds_min": timing.seconds_min,
        "spread": timing.spread,
        "compile_s": timing.compile_s,
        "samples": timing.samples,
        "inner": timing.inner,
        "busy_other": None if timing.busy_other is None else round(timing.busy_other, 3),
        "cores_used": None if timing.cores_used is None else round(timing.cores_used, 2),
        "rejected_blocks": timing.rejected_blocks,
        "round_medians": [float(f"{t:.4g}") for t in timing.round_medians],
        **timing.hlo,
    }
    if bytes_per_element is not None:
        row["bytes_per_element"] = bytes_per_element
        row["gbytes_per_s"] = bytes_per_element * n / timing.seconds_median / 1e9
    row.update(extra)
    return row


def paired_ratio(row: Row, other: Row) -> float | None:
    """Throughput of ``row`` over ``other``'s, as the median over rounds of the per-round ratio.

    The cases of one comparison run in the same rounds, so a slow phase of the machine
    (another process, a noisy neighbour) that hits one round hits both rows alike; the
    paired ratio cancels it where a ratio of overall medians may not.
    """
    a, b = row.get("round_medians"), other.get("round_medians")
    if not a or not b or len(a) != len(b):
        return None
    return float(np.median([tb / ta for ta, tb in zip(a, b, strict=True)]))


def largest_n(rows: Sequence[Row], group: str) -> Iterator[tuple[str, int, dict[str, Row]]]:
    """Per op of ``group`` (in first-seen order): the largest N and its rows keyed by impl."""
    mine = [r for r in rows if r["group"] == group]
    for op in dict.fromkeys(r["op"] for r in mine):
        n = max(r["N"] for r in mine if r["op"] == op)
        yield op, n, {r["impl"]: r for r in mine if r["op"] == op and r["N"] == n}


def derive_best(rows: Sequence[Row], prefix: str, name: str) -> list[Row]:
    """For each ``(group, op, N, dtype)``, a copy of the fastest row whose impl starts with
    ``prefix``, renamed ``name`` and tagged ``best_of``."""
    best: dict[tuple[Any, ...], Row] = {}
    for row in rows:
        if not row["impl"].startswith(prefix) or row.get("check") not in (None, "ok"):
            continue
        key = (row["group"], row["op"], row["N"], row["dtype"])
        if key not in best or row["seconds_median"] < best[key]["seconds_median"]:
            best[key] = row
    return [{**row, "impl": name, "best_of": row["impl"]} for row in best.values()]


# ------------------------------------------------------------------------------------------
# Correctness check of the compared implementations
# ------------------------------------------------------------------------------------------


def max_abs_error(value: Any, reference: Any) -> float:
    a = np.asarray(value, dtype=np.float64)
    b = np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape:
        return math.inf
    return float(np.max(np.abs(a - b))) if a.size else 0.0


# ------------------------------------------------------------------------------------------
# Output
# ------------------------------------------------------------------------------------------


def row_key(row: Row) -> tuple[Any, ...]:
    return tuple(row[k] for k in KEY_FIELDS)


def _fmt_n(n: int) -> str:
    if n >= 1000 and n == 10 ** round(math.log10(n)):
        return f"1e{round(math.log10(n))}"
    return str(n)


def _fmt_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.2f} s "


def _fmt_opt(value: float | None, width: int, digits: int) -> str:
    return f"{value:{width}.{digits}f}" if value is not None else f"{'':{width}}"


def _fmt_rate(per_s: float) -> str:
    return f"{per_s / 1e6:10.2f}"


def format_table(rows: Sequence[Row], baseline: dict[tuple[Any, ...], Row] | None = None) -> str:
    """The results as a text table; with ``baseline``, a ``vs base`` column (speed-up)."""
    header = (
        f"{'group':<6} {'op':<12} {'N':>5} {'impl':<11} {'median':>11} {'M elem/s':>10} "
        f"{'GB/s':>6} {'x copy':>6} {'spread':>6} {'compile':>8} {'kern':>4} {'B/elem':>6} "
        f"{'cores':>5}"
    )
    if baseline is not None:
        header += f" {'vs base':>7}"
    lines = [header, "-" * len(header)]
    copy_rate = {
        (r["group"], r["op"], r["N"], r["dtype"]): r["throughput_per_s"]
        for r in rows
        if r["impl"] == "copy"
    }
    previous: tuple[Any, ...] | None = None
    for r in rows:
        block = (r["group"], r["op"], r["N"])
        if previous is not None and block != previous:
            lines.append("")
        previous = block
        gbs = f"{r['gbytes_per_s']:6.1f}" if "gbytes_per_s" in r else f"{'':6}"
        ref = copy_rate.get((r["group"], r["op"], r["N"], r["dtype"]))
        xcopy = f"{r['throughput_per_s'] / ref:6.2f}" if ref else f"{'':6}"
        impl = r["impl"]
        line = (
            f"{r['group']:<6} {r['op']:<12} {_fmt_n(r['N']):>5} {impl:<11} "
            f"{_fmt_time(r['seconds_median']):>11} {_fmt_rate(r['throughput_per_s'])} {gbs} "
            f"{xcopy} {100 * r.get('spread', 0.0):5.0f}% "
            f"{1e3 * r.get('compile_s', 0.0):6.0f}ms {r.get('kernels', ''):>4} "
            f"{_fmt_opt(r.get('hlo_bytes_per_element'), 6, 0)} "
            f"{_fmt_opt(r.get('cores_used'), 5, 1)}"
        )
        if baseline is not None:
            base = baseline.get(row_key(r))
            ratio = base["seconds_median"] / r["seconds_median"] if base else None
            line += f" {ratio:7.2f}" if ratio else f" {'-':>7}"
        if "best_of" in r:
            line += f"  = {r['best_of']}"
        if r.get("check") not in (None, "ok"):
            line += f"  !! {r['check']}"
        if (r.get("busy_other") or 0.0) > BUSY_WARNING:
            line += f"  (contended: others used {100 * r['busy_other']:.0f}% CPU)"
        lines.append(line)
    return "\n".join(lines)


def format_device(meta: dict[str, Any]) -> str:
    return (
        f"device: {meta['device']} (platform {meta['platform']}, {meta['device_kind']}), "
        f"os.cpu_count() = {meta['cpu_count']}, CPU {meta['cpu_model']}\n"
        f"jax {meta['jax']}, jaxlib {meta['jaxlib']}, jaxlie {meta['jaxlie']}, "
        f"numpy {meta['numpy']}, python {meta['python']}, "
        f"XLA_FLAGS={meta['XLA_FLAGS']!r}, malloc tuned: {meta.get('malloc_tuned')}"
    )


def _rounded(value: Any) -> Any:
    """Floats to 5 significant digits (timings are not more precise than that)."""
    if isinstance(value, float) and math.isfinite(value):
        return float(f"{value:.5g}")
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value


def write_json(path: str, meta: dict[str, Any], rows: Sequence[Row]) -> None:
    directory = os.path.dirname(path)
    if directory:
        os.makedirs(directory, exist_ok=True)
    # One row per line: small, and diffs of a baseline show which rows changed.
    body = ",\n  ".join(json.dumps(_rounded(row)) for row in rows)
    with open(path, "w") as f:
        f.write('{"meta": ' + json.dumps(meta, indent=1) + ',\n "rows": [\n  ' + body + "\n ]}\n")


def read_json(path: str) -> tuple[dict[str, Any], list[Row]]:
    with open(path) as f:
        data = json.load(f)
    return data.get("meta", {}), data.get("rows", [])


def merge_rows(old: Iterable[Row], new: Iterable[Row]) -> list[Row]:
    """``old`` with each row that ``new`` also has replaced in place; ``new``'s others last."""
    fresh = {row_key(r): r for r in new}
    merged = [fresh.pop(row_key(r), r) for r in old]
    return merged + list(fresh.values())
