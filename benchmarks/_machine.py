"""Facts about the machine a benchmark runs on: CPU load, CPU model, versions, malloc."""

from __future__ import annotations

import ctypes
import os
import platform
import sys
from typing import Any

import jax
import numpy as np


def cpu_busy_s() -> float | None:
    """CPU seconds all processes have spent busy so far (Linux ``/proc/stat``)."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()[1:]
    except OSError:
        return None
    ticks = [int(v) for v in fields]
    idle = ticks[3] + (ticks[4] if len(ticks) > 4 else 0)
    return (sum(ticks[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _version(dist: str) -> str | None:
    from importlib import metadata

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def device_info() -> dict[str, Any]:
    device = jax.devices()[0]
    return {
        "device": str(device),
        "platform": device.platform,
        "device_kind": getattr(device, "device_kind", ""),
        "cpu_count": os.cpu_count(),
        "cpu_model": _cpu_model(),
        "jax": jax.__version__,
        "jaxlib": _version("jaxlib"),
        "jaxlie": _version("jaxlie"),
        "numpy": np.__version__,
        "python": platform.python_version(),
        "XLA_FLAGS": os.environ.get("XLA_FLAGS", ""),
    }


def tune_malloc() -> bool:
    """Keep freed buffers inside the process (glibc): no ``mmap``/``munmap`` per call.

    XLA:CPU allocates every output buffer with ``malloc``. With glibc defaults a buffer of a
    few MB or more may be ``mmap``-ed and unmapped again on free, so each call page-faults its
    output in afresh -- a cost that depends on the allocator's history (what ran before), not
    on the kernel, and that differs between one ``(N, 7)`` output and seven ``(N,)`` ones.
    Disabling ``mmap`` and trimming makes every implementation run on recycled memory.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    m_trim_threshold, m_mmap_max = -1, -4
    ok_mmap = libc.mallopt(m_mmap_max, 0) == 1
    ok_trim = libc.mallopt(m_trim_threshold, 2**31 - 1) == 1
    return ok_mmap and ok_trim
