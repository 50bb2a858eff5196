"""Benchmark suite of geosem_jax: ``python -m benchmarks [--quick] [--only GROUP] [--compare]``.

See ``benchmarks/README.md``. Modules are registered in ``benchmarks/__main__.py``
(``MODULES``); the shared machinery is split by job: ``_timing.py`` (cases and the timing
protocol), ``_machine.py`` (machine facts) and ``_report.py`` (rows, tables, JSON).
"""
