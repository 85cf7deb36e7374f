"""The start-up benchmark's bookkeeping (benchmarks/startup.py): its section of BENCHMARKS.md is
replaced in place, kept when benchmarks/run.py rewrites the file, and each ratio is to its floor."""
from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _startup():
    spec = importlib.util.spec_from_file_location("startup", ROOT / "benchmarks" / "startup.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_section_is_replaced_in_place_and_kept_by_a_rewrite(tmp_path):
    s = _startup()
    path = tmp_path / "BENCHMARKS.md"
    path.write_text("# head\n\n## Engine\n")
    s.write_section(path, "first")
    s.write_section(path, "second")
    text = path.read_text()
    assert text.count(s.BEGIN) == 1 and "second" in text and "first" not in text
    kept = s.keep_section(text, "# new head\n")
    assert kept.startswith("# new head\n") and f"{s.BEGIN}\nsecond\n{s.END}" in kept
    assert s.keep_section("no section", "new") == "new"


def test_each_ratio_is_over_its_floor():
    s = _startup()
    result = {s.FLOOR_DEPS: 0.5, s.FLOOR_SVG: 1.0, "csynth serial --no-svg [after]": 0.6,
              "csynth verify [after]": 0.7, "csynth serial (with SVG) [after]": 1.5}
    rows = s.table(result, 7).splitlines()
    assert "| `csynth serial --no-svg`, after | 0.600 s | 1.20× | ≤ 1.3× pass |" in rows
    assert "| `csynth verify`, after | 0.700 s | 1.40× | ≤ 1.3× **FAIL** |" in rows
    assert "| `csynth serial (with SVG)`, after | 1.500 s | 1.50× | ≤ 1.4× **FAIL** |" in rows
