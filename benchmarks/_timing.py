"""Timing of benchmark cases compared side by side: configuration, cases, the protocol.

Timing protocol (:func:`time_cases`): every case is compiled ahead of time first
(``jax.jit(f).lower(*args).compile()``; that wall time -- trace, lower, XLA compile -- is
``compile_s``), then run, warmed up, calibrated so that one *sample* lasts at least
``min_sample_s`` (``inner`` back-to-back calls, each followed by ``jax.block_until_ready``),
and then sampled in ``rounds`` rounds. In each round the cases of one comparison run one
after another, each as a block of back-to-back samples after one re-warming call (hot
caches, steady state), so slow phases of the machine hit all the implementations compared
alike. ``seconds_median`` is the median over all samples of the per-call time; the per-round
medians are kept for paired ratios (``_report.paired_ratio``).

Shared machines: each block also measures ``busy_other``, the share of the CPUs other
processes used meanwhile (rows above ``BUSY_WARNING`` are flagged in the table); with a
``wait_idle_s`` budget a comparison first waits for the machine to go idle and re-measures
blocks that ran while others used more than ``REJECT_BLOCK`` of it. Per case, XLA's view of
the compiled program is recorded too: ``kernels`` (HLO instructions that run, mostly
fusions), and per batch element the bytes the kernels access, flops and transcendentals --
deterministic numbers that explain the timings.
"""

from __future__ import annotations

import gc
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatch
from typing import Any

import jax
import numpy as np

from benchmarks._machine import cpu_busy_s

BUSY_WARNING = 0.1
"""Rows measured while other processes used more than this share of the CPUs are flagged."""
REJECT_BLOCK = 0.2
"""With a ``wait_idle_s`` budget, a block of samples during which other processes used more
than this share of the CPUs is measured again (``/proc/stat`` ticks are 10 ms, so a lower
threshold would reject on noise)."""


# ------------------------------------------------------------------------------------------
# Configuration
# ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Config:
    """What to run and how long to sample it."""

    quick: bool = False
    dtype: str = "float32"
    only: tuple[str, ...] = ()
    """Selectors ``GROUP`` or ``GROUP.OP`` (shell wildcards allowed); empty: everything."""
    sizes: tuple[int, ...] | None = None
    """Batch sizes overriding each group's defaults."""
    seed: int = 0
    target_s: float = 0.4
    """Sampling time aimed at per case (compile and warm-up not counted)."""
    min_samples: int = 24
    max_samples: int = 400
    min_sample_s: float = 2e-3
    """One sample repeats the call until it lasts at least this long."""
    rounds: int = 8
    max_case_s: float = 4.0
    """Cap on one case's sampling time (a slow case gets fewer samples, at least 7)."""
    wait_idle_s: float = 0.0
    """Before sampling a comparison, wait up to this long for other processes to go idle."""
    verbose: bool = True

    @classmethod
    def make(cls, quick: bool, **kwargs: Any) -> Config:
        if quick:
            defaults = dict(target_s=0.04, min_samples=6, min_sample_s=5e-4, rounds=2)
        else:
            defaults = dict(target_s=0.4, min_samples=24, min_sample_s=2e-3, rounds=8)
        defaults.update(kwargs)
        return cls(quick=quick, **defaults)

    def wants_group(self, group: str) -> bool:
        return not self.only or any(fnmatch(group, s.split(".", 1)[0]) for s in self.only)

    def wants(self, group: str, op: str) -> bool:
        if not self.only:
            return True
        name = f"{group}.{op}"
        return any(fnmatch(group, s) or fnmatch(name, s) for s in self.only)

    def sizes_for(self, full: Sequence[int], quick: Sequence[int]) -> tuple[int, ...]:
        if self.sizes is not None:
            return tuple(self.sizes)
        return tuple(quick if self.quick else full)

    def log(self, message: str) -> None:
        if self.verbose:
            print(message, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------------
# Timing
# ------------------------------------------------------------------------------------------


@dataclass
class Case:
    """One implementation of one operation at one size, ready to call.

    ``fn`` is jitted here unless ``jit=False``; ``args`` are its (already placed) inputs.
    Extra ``meta`` ends up in the row.
    """

    impl: str
    fn: Callable[..., Any]
    args: tuple[Any, ...]
    jit: bool = True
    meta: dict[str, Any] = field(default_factory=dict)


@dataclass
class Timing:
    compile_s: float
    seconds_median: float
    seconds_min: float
    seconds_q1: float
    seconds_q3: float
    samples: int
    inner: int
    busy_other: float | None = None
    """Share of the machine's CPUs that *other* processes used while this case was sampled."""
    round_medians: list[float] = field(default_factory=list)
    """Median per-call time of each round (for paired comparisons, :func:`paired_ratio`)."""
    rejected_blocks: int = 0
    """Sample blocks of this comparison thrown away because other processes ran meanwhile."""
    cores_used: float | None = None
    """This process's CPU time over wall time while the case was sampled (threads at work)."""
    hlo: dict[str, Any] = field(default_factory=dict)
    output: Any = None
    """The result of the first call (kept for correctness checks; not part of a row)."""

    @property
    def spread(self) -> float:
        """Interquartile range relative to the median."""
        return (self.seconds_q3 - self.seconds_q1) / self.seconds_median


def _fresh(fn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapper(*args: Any) -> Any:
        return fn(*args)

    return wrapper


def _call(fn: Callable[..., Any], args: tuple[Any, ...]) -> None:
    jax.block_until_ready(fn(*args))


def _sample(fn: Callable[..., Any], args: tuple[Any, ...], inner: int) -> float:
    start = time.perf_counter()
    for _ in range(inner):
        jax.block_until_ready(fn(*args))
    return (time.perf_counter() - start) / inner


def _hlo_stats(compiled: Any, n: int) -> dict[str, Any]:
    """Kernels and XLA's cost model (bytes, flops, transcendentals) per batch element."""
    stats: dict[str, Any] = {}
    try:
        text = compiled.as_text()
        entry = text[text.index("ENTRY") :].split("\n")[1:]
        skip = ("parameter(", "tuple(", "get-tuple-element(", "bitcast(", "constant(")
        stats["kernels"] = sum(
            1 for line in entry if " = " in line and not any(k in line for k in skip)
        )
    except (ValueError, AttributeError):
        pass
    try:
        cost = compiled.cost_analysis()
        if isinstance(cost, (list, tuple)):
            cost = cost[0] if cost else {}
        for src, dst in (
            ("bytes accessed", "hlo_bytes_per_element"),
            ("flops", "hlo_flops_per_element"),
            ("transcendentals", "hlo_transcendentals_per_element"),
        ):
            if cost and src in cost:
                stats[dst] = round(float(cost[src]) / max(n, 1), 2)
    except Exception:  # noqa: BLE001 - the cost model is optional extra information
        pass
    return stats


def other_load(window_s: float = 0.5) -> float | None:
    """Share of the CPUs that other processes use, measured over ``window_s``."""
    busy0, own0, wall0 = cpu_busy_s(), time.process_time(), time.perf_counter()
    if busy0 is None:
        return None
    time.sleep(window_s)
    busy1, own1, wall1 = cpu_busy_s(), time.process_time(), time.perf_counter()
    capacity = (wall1 - wall0) * (os.cpu_count() or 1)
    return max(0.0, ((busy1 or 0.0) - busy0 - (own1 - own0)) / capacity)


def wait_idle(config: Config) -> float:
    """Wait (at most ``config.wait_idle_s``) until others use < ``BUSY_WARNING`` of the CPUs."""
    if config.wait_idle_s <= 0:
        return 0.0
    start = time.perf_counter()
    announced = False
    while time.perf_counter() - start < config.wait_idle_s:
        load = other_load()
        if load is None or load < BUSY_WARNING:
            break
        if not announced:
            config.log(f"    waiting for other processes to go idle (they use {100 * load:.0f}%)")
            announced = True
    return time.perf_counter() - start


def time_cases(
    cases: Sequence[Case], config: Config, n: int = 1, keep_outputs: bool = False
) -> dict[str, Timing]:
    """Time cases that are compared with each other (see the module docstring).

    ``n`` (the batch size) only scales the per-element HLO statistics in ``Timing.hlo``;
    with ``keep_outputs`` each ``Timing.output`` holds the case's first result.
    """
    fns: list[Callable[..., Any]] = []
    compile_s: list[float] = []
    hlo: list[dict[str, Any]] = []
    outputs: list[Any] = []
    for case in cases:
        start = time.perf_counter()
        if case.jit:
            # Ahead-of-time: trace + lower + compile, timed without the first execution.
            # (A fresh wrapper per case: jit's caches are keyed on the function, so an
            # earlier use of the same function would otherwise hide the compile time.)
            fn = jax.jit(_fresh(case.fn)).lower(*case.args).compile()
            compile_s.append(time.perf_counter() - start)
            hlo.append(_hlo_stats(fn, n))
        else:
            fn = case.fn
            _call(fn, case.args)
            compile_s.append(time.perf_counter() - start)
            hlo.append({})
        fns.append(fn)

    inner: list[int] = []
    per_round: list[int] = []
    for fn, case in zip(fns, cases, strict=True):
        first = jax.block_until_ready(fn(*case.args))
        outputs.append(first if keep_outputs else None)
        del first
        estimate = min(_sample(fn, case.args, 1) for _ in range(3))
        n_inner = max(1, math.ceil(config.min_sample_s / max(estimate, 1e-9)))
        wanted = config.target_s / (estimate * n_inner)
        samples = int(min(config.max_samples, max(config.min_samples, wanted)))
        # Slow cases (jaxlie at N = 1e6): at most ~max_case_s of samples, but never < 7.
        samples = min(samples, max(7, int(config.max_case_s / (estimate * n_inner))))
        inner.append(n_inner)
        per_round.append(max(1, math.ceil(samples / config.rounds)))

    deadline = time.perf_counter() + config.wait_idle_s
    wait_idle(config)
    samples_of: list[list[float]] = [[] for _ in cases]
    round_medians: list[list[float]] = [[] for _ in cases]
    cpu_s = [0.0] * len(cases)
    wall_s = [0.0] * len(cases)
    other_s = [0.0] * len(cases)  # CPU-seconds of other processes during accepted blocks
    rejected = 0
    gc_was_enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        for r in range(config.rounds):
            order = list(range(len(cases)))
            shift = r % len(cases)
            order = order[shift:] + order[:shift]
            for i in order:
                while True:
                    _call(fns[i], cases[i].args)  # re-warm caches after the previous case
                    busy0, cpu0, t0 = cpu_busy_s(), time.process_time(), time.perf_counter()
                    block = [_sample(fns[i], cases[i].args, inner[i]) for _ in range(per_round[i])]
                    busy1, cpu1, t1 = cpu_busy_s(), time.process_time(), time.perf_counter()
                    others = 0.0
                    if busy0 is not None and busy1 is not None:
                        others = max(0.0, (busy1 - busy0) - (cpu1 - cpu0))
                    contended = others > REJECT_BLOCK * (t1 - t0) * (os.cpu_count() or 1)
                    if contended and time.perf_counter() < deadline:
                        rejected += 1  # measured while others ran: retry (within budget)
                        time.sleep(0.2)
                        continue
                    samples_of[i] += block
                    round_medians[i].append(float(np.median(block)))
                    cpu_s[i] += cpu1 - cpu0
                    wall_s[i] += t1 - t0
                    other_s[i] += others
                    break
    finally:
        if gc_was_enabled:
            gc.enable()
    if rejected:
        config.log(f"    retried {rejected} sample blocks measured while other processes ran")

    out: dict[str, Timing] = {}
    for case, c_s, n_inner, samples, rounds, stats, cpu, wall, other, output in zip(
        cases,
        compile_s,
        inner,
        samples_of,
        round_medians,
        hlo,
        cpu_s,
        wall_s,
        other_s,
        outputs,
        strict=True,
    ):
        s = np.asarray(samples)
        q1, med, q3 = np.percentile(s, [25, 50, 75])
        out[case.impl] = Timing(
            compile_s=c_s,
            seconds_median=float(med),
            seconds_min=float(s.min()),
            seconds_q1=float(q1),
            seconds_q3=float(q3),
            samples=len(samples),
            inner=n_inner,
            busy_other=other / (wall * (os.cpu_count() or 1)) if wall > 0 else None,
            cores_used=cpu / wall if wall > 0 else None,
            rejected_blocks=rejected,
            round_medians=rounds,
            hlo=stats,
            output=output,
        )
    return out
