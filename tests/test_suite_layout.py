"""The suite's own arrangement for parallel runs (tests/conftest.py, ``make test``)."""
from __future__ import annotations

import ast
from pathlib import Path

from conftest import SHARED_FIXTURE_MODULES

ROOT = Path(__file__).resolve().parent.parent


def _module_fixtures(path: Path) -> list[str]:
    """Names of the module-scoped fixtures a test module defines (not autouse ones)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.FunctionDef):
            continue
        for dec in node.decorator_list:
            if isinstance(dec, ast.Call) and ast.unparse(dec.func) == "pytest.fixture":
                kw = {k.arg: ast.literal_eval(k.value) for k in dec.keywords}
                if kw.get("scope") == "module" and not kw.get("autouse", False):
                    names.append(node.name)
    return names


def test_modules_kept_on_one_worker_share_a_module_fixture():
    """Each module the parallel run keeps whole on one worker exists and defines a module-scoped
    fixture for its tests to share (else the list is stale and only costs balance)."""
    assert SHARED_FIXTURE_MODULES
    for name in sorted(SHARED_FIXTURE_MODULES):
        path = ROOT / name
        assert path.is_file(), name
        assert _module_fixtures(path), f"{name} defines no module-scoped fixture"


def test_the_fixture_finder_can_fail(tmp_path):
    """Control: a module with only function-scoped or autouse fixtures has none."""
    path = tmp_path / "test_x.py"
    path.write_text("import pytest\n\n@pytest.fixture\ndef a():\n    pass\n\n"
                    "@pytest.fixture(scope='module', autouse=True)\ndef b():\n    pass\n")
    assert _module_fixtures(path) == []
    path.write_text("import pytest\n\n@pytest.fixture(scope='module')\ndef c():\n    pass\n")
    assert _module_fixtures(path) == ["c"]
