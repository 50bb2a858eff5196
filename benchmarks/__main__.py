"""``python -m benchmarks``: run the benchmark groups, print a table, write JSON, compare.

Benchmark modules are listed in :data:`MODULES`; each exposes ``GROUPS`` (name -> function
``config -> rows``) and optionally ``summarize(rows, config) -> str``. To add one, write
``benchmarks/<name>.py`` and append ``"benchmarks.<name>"`` to :data:`MODULES`.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
import traceback
from datetime import datetime, timezone
from types import ModuleType

MODULES: list[str] = [
    "benchmarks.lie",
    "benchmarks.kinematics",
    "benchmarks.ik",
    "benchmarks.semantics",
    "benchmarks.frame_graph",
    "benchmarks.interop",
    "benchmarks.scale",
    "benchmarks.tree",
    "benchmarks.velocity",
    "benchmarks.mjcf",
    "benchmarks.collision",
    "benchmarks.dynamics",
]

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_JSON = os.path.join(HERE, "results", "latest.json")
BASELINE = os.path.join(HERE, "baseline.json")


def _parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes, short sampling (< 60 s)")
    p.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="GROUP[.OP]",
        help="run only these groups/ops (repeatable, comma-separated, wildcards allowed), "
        "e.g. --only lie or --only 'lie.se3_*'",
    )
    p.add_argument("--list", action="store_true", help="list the groups and exit")
    p.add_argument("--json", default=DEFAULT_JSON, metavar="PATH", help="results file")
    p.add_argument("--compare", action="store_true", help="print the speed-up vs the baseline")
    p.add_argument("--baseline", default=BASELINE, metavar="PATH", help="baseline file")
    p.add_argument(
        "--update-baseline",
        action="store_true",
        help="write this run's rows into the baseline (rows not run are kept)",
    )
    p.add_argument("--sizes", default=None, help="comma-separated batch sizes, e.g. 1,1000")
    p.add_argument("--dtype", default="float32", choices=["float32", "float64"])
    p.add_argument(
        "--platform",
        default=os.environ.get("JAX_PLATFORMS", "cpu"),
        help="JAX platform to run on (default: $JAX_PLATFORMS, else cpu; '' = JAX's choice)",
    )
    p.add_argument(
        "--devices",
        type=int,
        default=None,
        metavar="N",
        help="on the CPU, run with N forced host devices (the scale group shards over them); "
        "on a GPU the real devices are used",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--wait-idle",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="before each comparison wait up to SECONDS for other processes to go idle "
        "(for shared machines; rows still record busy_other)",
    )
    p.add_argument(
        "--no-malloc-tuning",
        action="store_true",
        help="leave glibc malloc at its defaults (see _machine.tune_malloc)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p.parse_args(argv)


def _load_modules() -> list[ModuleType]:
    """The registered modules; one that does not exist (yet) is skipped with a note."""
    modules = []
    for name in MODULES:
        try:
            modules.append(importlib.import_module(name))
        except ModuleNotFoundError as error:
            if error.name != name:
                raise
            print(f"(skipping {name}: no such module)", file=sys.stderr)
    return modules


def main(argv: list[str] | None = None) -> int:
    args = _parse(argv)
    only = tuple(s.strip() for arg in args.only for s in arg.split(",") if s.strip())

    if args.devices is not None:
        if args.devices < 1:
            print("--devices must be >= 1", file=sys.stderr)
            return 2
        if args.platform in ("", "cpu"):
            # Read by XLA when JAX starts, so it must be set before the first import of jax.
            flags = os.environ.get("XLA_FLAGS", "")
            os.environ["XLA_FLAGS"] = (
                f"{flags} --xla_force_host_platform_device_count={args.devices}".strip()
            )

    import jax

    if args.platform:
        jax.config.update("jax_platforms", args.platform)
    if args.dtype == "float64":
        jax.config.update("jax_enable_x64", True)

    from benchmarks import _machine, _report, _timing

    malloc_tuned = False if args.no_malloc_tuning else _machine.tune_malloc()
    modules = _load_modules()
    groups = {name: (m, fn) for m in modules for name, fn in getattr(m, "GROUPS", {}).items()}
    if args.list:
        for name, (m, fn) in groups.items():
            doc = (fn.__doc__ or "").strip().splitlines()
            print(f"{name:<12} {m.__name__:<24} {doc[0] if doc else ''}")
        return 0

    sizes = tuple(int(float(s)) for s in args.sizes.split(",")) if args.sizes else None
    config = _timing.Config.make(
        args.quick,
        dtype=args.dtype,
        only=only,
        sizes=sizes,
        seed=args.seed,
        wait_idle_s=args.wait_idle,
        verbose=not args.quiet,
    )
    unknown = [s for s in only if not any(config.wants_group(g) for g in groups)]
    if not any(config.wants_group(g) for g in groups) or unknown:
        print(f"no group matches {only}; groups: {', '.join(groups)}", file=sys.stderr)
        return 2

    meta = _machine.device_info()
    meta.update(
        malloc_tuned=malloc_tuned,
        quick=args.quick,
        only=list(only),
        argv=sys.argv[1:] if argv is None else argv,
        started=datetime.now(timezone.utc).isoformat(timespec="seconds"),  # noqa: UP017
    )
    print(_report.format_device(meta), flush=True)

    start = time.perf_counter()
    rows: list[_report.Row] = []
    meta["group_wall_s"] = {}
    for name, (_, fn) in groups.items():
        if config.wants_group(name):
            config.log(f"group {name}")
            group_start = time.perf_counter()
            try:
                rows += fn(config)
            except Exception:  # noqa: BLE001 - one broken group must not lose the others
                traceback.print_exc()
                print(f"group {name} FAILED (traceback above); continuing", file=sys.stderr)
                meta.setdefault("failed_groups", []).append(name)
            meta["group_wall_s"][name] = round(time.perf_counter() - group_start, 1)
    meta["wall_s"] = round(time.perf_counter() - start, 1)

    baseline_rows: dict | None = None
    base_meta: dict = {}
    if args.compare:
        if os.path.exists(args.baseline):
            base_meta, base = _report.read_json(args.baseline)
            baseline_rows = {_report.row_key(r): r for r in base}
        else:
            print(f"(no baseline at {args.baseline})", file=sys.stderr)

    print()
    print(_report.format_table(rows, baseline_rows))
    ran = {row["group"] for row in rows}
    for m in modules:
        if hasattr(m, "summarize") and ran & set(getattr(m, "GROUPS", {})):
            text = m.summarize(rows, config)
            if text:
                print(f"\n{m.__name__}: geosem against the others at the largest N")
                print(text)
    if baseline_rows is not None:
        keys = ("device", "cpu_count", "cpu_model", "jax", "jaxlib")
        diff = [k for k in keys if base_meta.get(k) != meta.get(k)]
        note = f" (differs in {', '.join(diff)}: ratios are not like for like)" if diff else ""
        print(f"\nvs base = baseline median time / this median time (>1: faster now){note}")
    per_group = ", ".join(f"{k} {v} s" for k, v in meta["group_wall_s"].items())
    print(f"\ntotal {meta['wall_s']} s ({per_group})")
    failed = meta.get("failed_groups", [])
    if failed:
        print(f"FAILED groups (no rows): {', '.join(failed)}")

    _report.write_json(args.json, meta, rows)
    print(f"wrote {os.path.relpath(args.json)}")
    if args.update_baseline:
        old = _report.read_json(args.baseline)[1] if os.path.exists(args.baseline) else []
        _report.write_json(args.baseline, meta, _report.merge_rows(old, rows))
        print(f"updated {os.path.relpath(args.baseline)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
