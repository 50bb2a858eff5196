"""The mutation tool's bookkeeping (``tools/mutation.py``), without running mutmut: exit codes,
scores, equivalent mutants, the import-time coverage patch, the committed report."""

import json
import sys
from pathlib import Path

import pytest

pytest.importorskip(
    "tomllib", reason="the mutation tool reads pyproject.toml with Python 3.11's tomllib"
)
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tools import mutation  # noqa: E402

DIFF = """--- geosem_jax/_vector.py
+++ geosem_jax/_vector.py
@@ -1,4 +1,4 @@
 def hat_rows(w):
-    zero = 0.0 * w[0]
+    zero = 0.0 * w[1]
     return zero"""


def test_exit_codes_map_to_statuses() -> None:
    assert mutation.status_of(1) == "killed"
    assert mutation.status_of(0) == "survived"
    assert mutation.status_of(33) == "no tests"
    assert mutation.status_of(36) == "timeout"
    assert mutation.status_of(-24) == "timeout"
    assert mutation.status_of(None) == "not checked"
    assert mutation.status_of(35) == "error"
    assert mutation.status_of(12345) == "suspicious"


def test_score_counts_timeouts_as_detected_and_leaves_equivalents_out() -> None:
    statuses = {
        "m.x_f__mutmut_1": "killed",
        "m.x_f__mutmut_2": "timeout",
        "m.x_f__mutmut_3": "survived",
        "m.x_f__mutmut_4": "survived",
        "m.x_f__mutmut_5": "no tests",
        "m.x_f__mutmut_6": "not checked",
        "m.x_f__mutmut_7": "error",
    }
    equivalent = {
        "m.x_f__mutmut_4": mutation.Equivalent("m.x_f__mutmut_4", "zero = 0.0 * w[1]", "r")
    }
    s = mutation.summarize(statuses, {"m.x_f__mutmut_4": DIFF}, equivalent)
    assert (s["total"], s["killed"], s["timeout"], s["survived"], s["error"]) == (7, 1, 1, 1, 1)
    assert (s["equivalent"], s["no tests"], s["not checked"]) == (1, 1, 1)
    assert s["score"] == pytest.approx(3 / 6)
    assert s["stale_equivalents"] == []


def test_an_equivalent_whose_line_is_gone_or_that_is_killed_is_stale() -> None:
    listed = {
        name: mutation.Equivalent(name, "zero = 0.0 * w[2]", "r")
        for name in ("m.x_f__mutmut_1", "m.x_f__mutmut_2")
    }
    statuses = {"m.x_f__mutmut_1": "survived", "m.x_f__mutmut_2": "killed"}
    s = mutation.summarize(statuses, {"m.x_f__mutmut_1": DIFF}, listed)
    assert s["equivalent"] == 0 and s["survived"] == 1
    assert s["stale_equivalents"] == ["m.x_f__mutmut_1", "m.x_f__mutmut_2"]


def test_equivalents_file_needs_name_line_and_reason(tmp_path: Path) -> None:
    path = tmp_path / "eq.toml"
    path.write_text('[[mutant]]\nname = "m.x_f__mutmut_1"\nline = "x = 1"\n')
    with pytest.raises(mutation.MutationToolError, match="lacks reason"):
        mutation.load_equivalents(path)
    path.write_text('[[mutant]]\nname = "a"\nline = "x"\nreason = "r"\n' * 2)
    with pytest.raises(mutation.MutationToolError, match="listed twice"):
        mutation.load_equivalents(path)


def test_import_time_functions_get_every_test_and_their_verdicts_are_reset() -> None:
    stats = {
        "tests_by_mangled_function_name": {
            "m.x_called": ["t1"],
            "m.x_empty": [],
            "m.x_known": ["t1"],
        },
        "duration_by_test": {"t1": 1.0, "t2": 2.0},
    }
    meta = {
        "hash_by_function_name": dict.fromkeys(("x_called", "x_empty", "x_import", "x_known"), "h"),
        "exit_code_by_key": {
            "m.x_called__mutmut_1": 0,
            "m.x_empty__mutmut_1": 33,
            "m.x_import__mutmut_1": 33,
            "m.x_import__mutmut_2": 1,
            "m.x_known__mutmut_1": 0,
        },
    }
    functions, reset = mutation.cover_import_time_functions(stats, meta, "m.py", ["m.x_known"])
    assert functions == ["m.x_empty", "m.x_import", "m.x_known"]
    assert sorted(reset) == ["m.x_empty__mutmut_1", "m.x_import__mutmut_1", "m.x_known__mutmut_1"]
    by_function = stats["tests_by_mangled_function_name"]
    assert all(by_function[f] == ["t1", "t2"] for f in functions)
    assert by_function["m.x_called"] == ["t1"]
    codes = meta["exit_code_by_key"]
    assert codes["m.x_called__mutmut_1"] == 0 and codes["m.x_import__mutmut_2"] == 1
    assert mutation.cover_import_time_functions(stats, meta, "m.py", functions)[1] == []


def test_read_meta_refuses_a_file_that_is_not_mutmuts(tmp_path: Path) -> None:
    meta = tmp_path / "a.py.meta"
    meta.write_text(json.dumps({"exit_code_by_key": {"m.x_f__mutmut_1": 0}}))
    assert mutation.read_meta(meta) == {"m.x_f__mutmut_1": "survived"}
    meta.write_text("{}")
    with pytest.raises(mutation.MutationToolError, match="exit_code_by_key"):
        mutation.read_meta(meta)


def test_the_committed_report_is_the_rendering_of_its_json() -> None:
    """The markdown report is regenerated from the JSON and the equivalents file (nobody
    edits it by hand), every listed equivalent matches a surviving mutant, and the modules are
    the configured core modules."""
    report = json.loads(mutation.REPORT_JSON.read_text("utf-8"))
    equivalents = mutation.load_equivalents()
    core = mutation._config()["mutmut"]["only_mutate"]
    assert mutation.REPORT_MD.read_text("utf-8") == mutation.render(report, equivalents, core)
    readme = mutation.TABLE_PAGE.read_text("utf-8")
    table = mutation.render_table(report, equivalents, core)
    assert mutation.with_table(readme, table) == readme
    assert all(f"`{module}`" in table for module in core)
    assert set(report["modules"]) <= set(core)
    for entry in report["modules"].values():
        s = mutation.summarize(entry["statuses"], entry["diffs"], equivalents)
        assert s["stale_equivalents"] == [], s["stale_equivalents"]
