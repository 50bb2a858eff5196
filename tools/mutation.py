"""Mutation testing of the core modules, one module at a time, in bounded time.

``python -m tools.mutation [MODULE ...] [--budget SECONDS]`` runs ``mutmut run`` (mutmut 3)
for each core module of ``[tool.mutmut] only_mutate`` with only the test files of
``[tool.mutation.tests]``, under ``nice -n 19`` with one worker, JAX kept single threaded and
a persistent compilation cache, each in its own work folder ``mutants/<module>/`` (mutmut's
cached verdicts make a second run resume where the budget stopped the first). It then writes
``tools/mutation_report.json`` (per module: the status of every mutant, the diffs of the
survivors) and ``tools/mutation_report.md`` (the table, the survivors, the equivalent mutants
of ``tools/equivalent_mutants.toml`` with their arguments). ``--report-only`` rewrites the
report from the JSON without running anything.

Score of a module: ``detected / (mutants - equivalent)``, ``detected`` = killed + error +
timed out (a mutant that makes its tests hang is caught, as Stryker counts it; "error": the
test run itself failed, e.g. the package no longer imports, which mutmut calls
"suspicious"); a mutant no test reaches, or not checked within the budget, counts as not
detected.
"""

import argparse
import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import tomllib

ROOT = Path(__file__).resolve().parent.parent
TOOLS = ROOT / "tools"
REPORT_JSON = TOOLS / "mutation_report.json"
REPORT_MD = TOOLS / "mutation_report.md"
EQUIVALENT_TOML = TOOLS / "equivalent_mutants.toml"
WORK = ROOT / "mutants"

STATUS_BY_EXIT_CODE: dict[int | None, str] = {
    1: "killed",
    3: "killed",  # pytest internal error (the mutant broke an import or a fixture)
    0: "survived",
    5: "no tests",
    33: "no tests",
    34: "skipped",
    35: "error",  # mutmut's "suspicious": the test run raised (the mutant breaks the import)
    36: "timeout",
    37: "killed",  # caught by the type checker (not configured here)
    2: "interrupted",
    -24: "timeout",  # SIGXCPU: the CPU-time limit
    24: "timeout",
    152: "timeout",
    255: "timeout",
    -11: "segfault",
    -9: "segfault",
    None: "not checked",
}
"""mutmut 3's exit codes of a mutant's test run (``mutmut.stats.status_by_exit_code``)."""
STATUSES = (
    "killed",
    "error",
    "timeout",
    "survived",
    "no tests",
    "not checked",
    "suspicious",
    "segfault",
    "skipped",
    "interrupted",
)
DETECTED = ("killed", "error", "timeout")
TARGET_SCORE = 0.95


class MutationToolError(RuntimeError):
    """A configuration or report file of the mutation tool is not what it should be."""


def status_of(exit_code: int | None) -> str:
    """The status of one mutant from mutmut's exit code (unknown codes: ``suspicious``)."""
    return STATUS_BY_EXIT_CODE.get(exit_code, "suspicious")


@dataclasses.dataclass(frozen=True)
class Equivalent:
    """A mutant argued equivalent: no input tells it apart from the original."""

    mutant: str
    line: str
    """The mutated line as it reads in the mutant (``+`` line of the diff, stripped): a mutant
    whose diff no longer has it is a different mutant (mutmut renumbers after an edit)."""
    reason: str


def load_equivalents(path: Path = EQUIVALENT_TOML) -> dict[str, Equivalent]:
    """The equivalent mutants of ``path``: ``[[mutant]]`` tables with ``name``, ``line`` and
    ``reason``, each non-empty."""
    if not path.exists():
        return {}
    data = tomllib.loads(path.read_text("utf-8"))
    out: dict[str, Equivalent] = {}
    for i, entry in enumerate(data.get("mutant", [])):
        missing = [k for k in ("name", "line", "reason") if not str(entry.get(k, "")).strip()]
        if missing:
            raise MutationToolError(
                f"{path.name}: [[mutant]] #{i + 1} lacks {', '.join(missing)}; each entry needs "
                "name (mutmut's mutant name), line (the mutated line) and reason (why no input "
                "tells it apart)"
            )
        name = entry["name"]
        if name in out:
            raise MutationToolError(f"{path.name}: mutant {name} is listed twice")
        out[name] = Equivalent(name, entry["line"].strip(), entry["reason"].strip())
    return out


def added_lines(diff: str) -> list[str]:
    """The ``+`` lines of a unified diff, stripped (without the ``+++`` header)."""
    return [
        line[1:].strip()
        for line in diff.splitlines()
        if line.startswith("+") and not line.startswith("+++")
    ]


def summarize(
    statuses: Mapping[str, str], diffs: Mapping[str, str], equivalents: Mapping[str, Equivalent]
) -> dict[str, Any]:
    """Counts and score of one module from the status of each of its mutants.

    A survivor listed in ``equivalents`` whose diff has the listed line is ``equivalent``; a
    listed mutant that is killed, or whose line no longer matches, is reported as ``stale``.
    """
    counts = dict.fromkeys((*STATUSES, "equivalent"), 0)
    stale = []
    for name, status in statuses.items():
        if status not in counts:
            raise MutationToolError(f"mutant {name} has unknown status {status!r}")
        known = equivalents.get(name)
        matches = known is not None and known.line in added_lines(diffs.get(name, ""))
        if known is not None and (status in DETECTED or not matches):
            stale.append(name)
        counts["equivalent" if matches and status not in DETECTED else status] += 1
    total = len(statuses)
    considered = total - counts["equivalent"]
    detected = sum(counts[s] for s in DETECTED)
    score = detected / considered if considered else 1.0
    return {"total": total, **counts, "score": score, "stale_equivalents": sorted(stale)}


def read_meta(meta: Path) -> dict[str, str]:
    """``{mutant: status}`` from mutmut's ``<module>.py.meta`` JSON."""
    try:
        data = json.loads(meta.read_text("utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise MutationToolError(f"cannot read mutmut's results {meta}: {error}") from error
    codes = data.get("exit_code_by_key")
    if not isinstance(codes, dict):
        raise MutationToolError(f"{meta} has no exit_code_by_key table (not a mutmut 3 file?)")
    return {name: status_of(code) for name, code in codes.items()}


# ------------------------------------------------------------------------------ running


def _config() -> dict[str, Any]:
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["tool"]
    modules = tool["mutmut"]["only_mutate"]
    tests = tool["mutation"]["tests"]
    if sorted(modules) != sorted(tests):
        raise MutationToolError(
            "[tool.mutation.tests] must name the test files of exactly the modules of "
            f"[tool.mutmut] only_mutate; differ: {sorted(set(modules) ^ set(tests))}"
        )
    return tool


def _work_folder(module: str, tests: Sequence[str], deselect: Sequence[str] = ()) -> Path:
    """``mutants/<module>/``: links to the sources and tests, a pyproject restricted to one
    module and its tests."""
    folder = WORK / module.removesuffix(".py").replace("/", ".")
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("geosem_jax", "solvers", "tests", "examples"):
        link = folder / name
        if not link.is_symlink():
            link.symlink_to(ROOT / name)
    text = (ROOT / "pyproject.toml").read_text("utf-8")
    text = re.sub(r"(?ms)^\[tool\.mutation\b.*\Z", "", text)  # the last tables: ours
    text, found = re.subn(
        r"(?ms)^only_mutate = \[.*?^\]\n",
        f"only_mutate = [{json.dumps(module)}]\n"
        "pytest_add_cli_args_test_selection = "
        f"{json.dumps([*tests, *(a for t in deselect for a in ('--deselect', t))])}\n",
        text,
        count=1,
    )
    if not found:
        raise MutationToolError("pyproject.toml: no multi-line only_mutate list in [tool.mutmut]")
    (folder / "pyproject.toml").write_text(text, "utf-8")
    return folder


def _environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(
        XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1",
        JAX_COMPILATION_CACHE_DIR=str(WORK / "jax-cache"),
        JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS="0",
        JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES="0",
        OMP_NUM_THREADS="1",
    )
    return env


def cover_import_time_functions(
    stats: dict[str, Any], meta: dict[str, Any], module: str, known: Sequence[str] = ()
) -> tuple[list[str], list[str]]:
    """Give every test of the selection to the functions of ``module`` that no test called.

    mutmut maps a function to the tests during which it ran; a function that runs only while
    the module is imported (a table built at import, a dataclass ``__post_init__`` of a module
    constant) gets none, and its mutants would be reported "no tests". Each test's child
    process imports the mutated module afresh, so every test of the selection runs it.
    ``known``: such functions found by an earlier run (after a test file changes, mutmut maps
    them to the tests of the unchanged files only). Resets the verdicts of their mutants that
    were not detected, so that mutmut checks them again; returns ``(functions, reset)``.
    """
    prefix = module.removesuffix(".py").replace("/", ".") + "."
    by_function = stats["tests_by_mangled_function_name"]
    every_test = sorted(stats["duration_by_test"])
    functions = sorted(
        {
            prefix + f
            for f in meta.get("hash_by_function_name", {})
            if not by_function.get(prefix + f)
        }
        | set(known)
    )
    patched = [f for f in functions if by_function.get(f) != every_test]
    for function in functions:
        by_function[function] = every_test
    codes = meta["exit_code_by_key"]
    reset = [
        name
        for name, code in codes.items()
        if name.rpartition("__mutmut_")[0] in patched and status_of(code) not in DETECTED
    ]
    for name in reset:
        codes[name] = None
    return functions, reset


def _mutmut(folder: Path, seconds: float) -> None:
    """``nice -n 19 mutmut run --max-children 1`` in ``folder``, stopped after ``seconds``
    (SIGTERM to its process group: mutmut has saved every verdict as it came; SIGINT would
    be ignored when this tool runs in the background)."""
    mutmut = shutil.which("mutmut") or str(Path(sys.executable).parent / "mutmut")
    with open(folder / "run.log", "a", encoding="utf-8") as log:
        process = subprocess.Popen(
            ["nice", "-n", "19", mutmut, "run", "--max-children", "1"],
            cwd=folder,
            env=_environment(),
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            process.wait(timeout=max(seconds, 1.0))
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


_ACCEPT_TEST_FILES = """
import json
from mutmut.__main__ import _hash_files
path = "mutants/mutmut-stats.json"
stats = json.load(open(path, encoding="utf-8"))
stats["test_file_hashes"] = _hash_files(sorted(stats["test_file_hashes"]))
json.dump(stats, open(path, "w", encoding="utf-8"))
"""


def run_module(
    module: str,
    tests: Sequence[str],
    budget_s: float,
    deselect: Sequence[str] = (),
    tests_added_only: bool = False,
) -> float:
    """Mutation testing of one module in its work folder within ``budget_s`` seconds: a first
    ``mutmut run``, then (see :func:`cover_import_time_functions`) a second one for the mutants
    of import-time functions. Returns the wall time.

    ``tests_added_only``: the test files changed since the last run only by *added* tests.
    mutmut re-checks every mutant a changed file covers (an edited test may be weaker); here
    the files are accepted as they are, so that mutmut collects the new tests only and
    re-checks the mutants they reach that were not detected."""
    folder = _work_folder(module, tests, deselect)
    (folder / "run.log").write_text("", "utf-8")
    start = time.monotonic()
    if tests_added_only and (folder / "mutants" / "mutmut-stats.json").exists():
        subprocess.run(
            [sys.executable, "-c", _ACCEPT_TEST_FILES], cwd=folder, env=_environment(), check=True
        )
    _mutmut(folder, budget_s)
    stats_path = folder / "mutants" / "mutmut-stats.json"
    meta_path = folder / "mutants" / (module + ".meta")
    left = budget_s - (time.monotonic() - start)
    known_path = folder / "import_time_functions.json"
    if left > 0 and stats_path.exists() and meta_path.exists():
        stats = json.loads(stats_path.read_text("utf-8"))
        meta = json.loads(meta_path.read_text("utf-8"))
        known = json.loads(known_path.read_text("utf-8")) if known_path.exists() else []
        functions, reset = cover_import_time_functions(stats, meta, module, known)
        known_path.write_text(json.dumps(functions), "utf-8")
        stats_path.write_text(json.dumps(stats), "utf-8")
        if reset:
            meta_path.write_text(json.dumps(meta, indent=4), "utf-8")
            _mutmut(folder, left)
    return time.monotonic() - start


_DIFFS = """
import json, sys
from mutmut.mutation.diff_apply import get_diff_for_mutant
path, names = json.load(sys.stdin)
print(json.dumps({name: get_diff_for_mutant(name, path=path) for name in names}))
"""


def _diffs(folder: Path, module: str, mutants: Sequence[str]) -> dict[str, str]:
    """mutmut's diff (``mutmut show``) of each of ``mutants``, in one process."""
    if not mutants:
        return {}
    shown = subprocess.run(
        [sys.executable, "-c", _DIFFS],
        cwd=folder,
        env=_environment(),
        input=json.dumps([module, list(mutants)]),
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(shown.stdout.splitlines()[-1])


def collect_module(module: str, wall_s: float | None) -> dict[str, Any]:
    """The statuses of a module's mutants from its work folder, with the diffs of those not
    detected."""
    folder = WORK / module.removesuffix(".py").replace("/", ".")
    meta = folder / "mutants" / (module + ".meta")
    statuses = read_meta(meta)
    listed = [n for n, st in sorted(statuses.items()) if st not in (*DETECTED, "not checked")]
    diffs = _diffs(folder, module, listed)
    return {"statuses": statuses, "diffs": diffs, "wall_s": wall_s, "finished": time.time()}


# ------------------------------------------------------------------------------ report


def render_table(
    report: Mapping[str, Any], equivalents: Mapping[str, Equivalent], core: Sequence[str] = ()
) -> str:
    """The per-module table of the report (also on the docs page `docs/testing.md`); a core
    module never run gets a row that says so."""
    lines = [
        "| module | mutants | killed | error | timeout | survived | no tests | not checked | "
        "equivalent | score |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for module, entry in sorted(report.get("modules", {}).items()):
        s = summarize(entry["statuses"], entry["diffs"], equivalents)
        mark = "" if s["score"] >= TARGET_SCORE and not s["not checked"] else " ✗"
        lines.append(
            f"| `{module}` | {s['total']} | {s['killed']} | {s['error']} | {s['timeout']} | "
            f"{s['survived']} | "
            f"{s['no tests']} | {s['not checked']} | {s['equivalent']} | {s['score']:.1%}{mark} |"
        )
    for module in sorted(set(core) - set(report.get("modules", {}))):
        lines.append(f"| `{module}` | – | – | – | – | – | – | – | – | not run ✗ |")
    return "\n".join(lines) + "\n"


def render(
    report: Mapping[str, Any], equivalents: Mapping[str, Equivalent], core: Sequence[str] = ()
) -> str:
    """The markdown report from the JSON one."""
    lines = [
        "# Mutation testing: last result",
        "",
        "Written by `python -m tools.mutation` (see docs/testing.md); do not edit by hand.",
        "Score = (killed + error + timeout) / (mutants - equivalent); target "
        f"{TARGET_SCORE:.0%} per module; ✗: below it, or mutants left unchecked.",
        "",
        render_table(report, equivalents, core).rstrip("\n"),
        "",
        "Wall time of each module's last run (s): "
        + ", ".join(
            f"`{m}` {round(e['wall_s'])}"
            for m, e in sorted(report.get("modules", {}).items())
            if e.get("wall_s") is not None
        )
        + ".",
    ]
    details = []
    for module, entry in sorted(report.get("modules", {}).items()):
        undetected = [
            n
            for n, st in sorted(entry["statuses"].items(), key=lambda kv: _mutant_key(kv[0]))
            if st not in (*DETECTED, "not checked")
        ]
        if not undetected:
            continue
        details += ["", f"## `{module}`", ""]
        for name in undetected:
            status = entry["statuses"][name]
            known = equivalents.get(name)
            if known is not None and known.line in added_lines(entry["diffs"].get(name, "")):
                status = f"equivalent: {known.reason}"
            details += [f"- `{name}` ({status})", "", "  ```diff"]
            details += ["  " + d for d in entry["diffs"].get(name, "").splitlines()]
            details += ["  ```", ""]
    return "\n".join(lines + details).rstrip() + "\n"


TABLE_PAGE = ROOT / "docs" / "testing.md"
TABLE_START, TABLE_END = "<!-- mutation-table -->", "<!-- /mutation-table -->"


def with_table(readme: str, table: str) -> str:
    """``readme`` with the text between the table markers replaced by ``table``."""
    head, start, rest = readme.partition(TABLE_START)
    _, end, tail = rest.partition(TABLE_END)
    if not start or not end:
        raise MutationToolError(f"{TABLE_PAGE} lacks the markers {TABLE_START} ... {TABLE_END}")
    return f"{head}{TABLE_START}\n{table}{TABLE_END}{tail}"


def _mutant_key(name: str) -> tuple[str, int]:
    head, _, number = name.rpartition("__mutmut_")
    return head, int(number) if number.isdigit() else 0


def _load_report() -> dict[str, Any]:
    report = json.loads(REPORT_JSON.read_text("utf-8")) if REPORT_JSON.exists() else {}
    report.setdefault("modules", {})
    return report


def write_report(report: Mapping[str, Any]) -> None:
    """The JSON and markdown reports, and the table on the testing page."""
    equivalents = load_equivalents()
    core = _config()["mutmut"]["only_mutate"]
    REPORT_JSON.write_text(json.dumps(report, indent=1, sort_keys=True) + "\n", "utf-8")
    REPORT_MD.write_text(render(report, equivalents, core), "utf-8")
    TABLE_PAGE.write_text(
        with_table(TABLE_PAGE.read_text("utf-8"), render_table(report, equivalents, core)), "utf-8"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.mutation", description=__doc__)
    parser.add_argument("modules", nargs="*", help="core modules (default: all, smallest first)")
    parser.add_argument("--budget", type=float, help="seconds per module (default: pyproject)")
    parser.add_argument("--report-only", action="store_true", help="rewrite the report only")
    parser.add_argument(
        "--collect-only", action="store_true", help="read the work folders, run nothing"
    )
    parser.add_argument(
        "--tests-added-only",
        action="store_true",
        help="the test files changed only by added tests: keep the verdicts of the old tests",
    )
    args = parser.parse_args(argv)
    tool = _config()
    tests = tool["mutation"]["tests"]
    modules = args.modules or sorted(
        tool["mutmut"]["only_mutate"], key=lambda m: len((ROOT / m).read_text("utf-8"))
    )
    unknown = [m for m in modules if m not in tests]
    if unknown:
        raise MutationToolError(f"not core modules (see [tool.mutmut] only_mutate): {unknown}")
    if not args.report_only:
        for module in modules:
            wall = None
            if not args.collect_only:
                wall = run_module(
                    module,
                    tests[module],
                    args.budget or tool["mutation"]["budget_s"],
                    tool["mutation"].get("deselect", {}).get(module, ()),
                    args.tests_added_only,
                )
            entry = collect_module(module, wall)
            report = _load_report()  # afresh: another module's run may have written it
            if wall is None:
                entry["wall_s"] = report["modules"].get(module, {}).get("wall_s")
            report["modules"][module] = entry
            write_report(report)
            s = summarize(entry["statuses"], entry["diffs"], load_equivalents())
            print(f"{module}: {s['total']} mutants, score {s['score']:.1%}")
    report = _load_report()
    write_report(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
