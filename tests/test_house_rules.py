"""Rules of the house that a reader of the code relies on: code and docs state rules, not the numbers
of an issue tracker that is not in the repository; tests import what they use from the modules that
define it (no shims kept for them)."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ISSUE = re.compile(r"\b[Ii]ssues? #?\d+|\(issue \d")


def _texts():
    for folder in ("compliance_synth", "cli", "schemas", "tests", "benchmarks", "docs"):
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in (".py", ".md") and "__pycache__" not in path.parts:
                yield path
    yield ROOT / "README.md"


def test_no_issue_numbers_in_code_or_docs():
    found = [f"{p.relative_to(ROOT)}:{i}" for p in _texts() if p.name != "test_house_rules.py"
             for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if ISSUE.search(line)]
    assert found == [], found[:10]


def test_the_rule_can_fail():
    assert ISSUE.search("see issue 20") and ISSUE.search("(issue 7, part)") and not ISSUE.search("issues")


def test_the_loader_keeps_no_shim_for_the_writer():
    from compliance_synth.schemas import yaml_loader

    assert not hasattr(yaml_loader, "dump_yaml") and not hasattr(yaml_loader, "__getattr__")


def test_the_diagram_package_re_exports_no_internals():
    """Tests import the drawing's internals from the modules that define them (figure, svg, placement)."""
    import compliance_synth.diagram as diagram

    assert not hasattr(diagram, "__getattr__") and not hasattr(diagram, "_build") and not hasattr(diagram, "build_figure") and not hasattr(diagram, "_LAZY")


def test_no_private_module_of_a_dependency_is_imported():
    """typer's vendored click (typer._click) and other underscored modules of a dependency change
    with its releases: the product uses public names only."""
    private = re.compile(r"^\s*(from|import)\s+(typer|matplotlib|numpy|pydantic|yaml|rich)\.?_\w*|"
                         r"^\s*from\s+(typer|matplotlib|numpy|pydantic|yaml|rich)\S*\s+import\s+_")
    found = [f"{p.relative_to(ROOT)}:{i}" for folder in ("compliance_synth", "cli", "schemas")
             for p in sorted((ROOT / folder).rglob("*.py"))
             for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if private.search(line)]
    assert found == [], found
    assert private.search("        from typer import _click") and private.search("import matplotlib._api")


def _own_private_names():
    """Every underscored name the product defines itself: functions, classes, assigned names and
    attributes, imported names."""
    import ast

    own = set()
    for folder in ("compliance_synth", "cli", "schemas"):
        for path in (ROOT / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    own.add(node.name)
                elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                    own.add(node.id)
                elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                    own.add(node.attr)
                elif isinstance(node, ast.alias):
                    own.add(node.asname or node.name.split(".")[-1])
    return own


def _foreign_private_uses(source, own):
    """``(line, name)`` of every underscored attribute ``source`` reads that the product does not
    define (a dependency's internals), and of every class it derives from a matplotlib class."""
    import ast

    tree = ast.parse(source)
    mpl = {a.asname or a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
           and (getattr(node, "module", None) or node.names[0].name).startswith("matplotlib") for a in node.names}
    found = [(node.lineno, node.attr) for node in ast.walk(tree) if isinstance(node, ast.Attribute)
             and node.attr.startswith("_") and not node.attr.startswith("__") and node.attr not in own]
    found += [(node.lineno, f"class {node.name}({ast.unparse(base)})") for node in ast.walk(tree)
              if isinstance(node, ast.ClassDef) for base in node.bases
              if isinstance(base, (ast.Name, ast.Attribute)) and ast.unparse(base).split(".")[0] in mpl]
    return found


def test_the_diagram_uses_only_matplotlibs_public_api():
    """The drawing and its SVG output go through matplotlib's public API: no underscored attribute
    of matplotlib's objects, no subclass of its canvases or renderers, no pickled figures."""
    own = _own_private_names()
    found = []
    for path in sorted((ROOT / "compliance_synth" / "diagram").glob("*.py")):
        source = path.read_text(encoding="utf-8")
        found += [f"{path.name}:{line}: {what}" for line, what in _foreign_private_uses(source, own)]
        found += [f"{path.name}: imports pickle" for line in source.splitlines() if re.match(r"\s*import pickle", line)]
    assert found == [], found
    sample = ("from matplotlib.backends.backend_svg import RendererSVG\n"
              "class R(RendererSVG):\n    pass\nfont = fontManager._find_fonts_by_props(p)\n")
    assert _foreign_private_uses(sample, own) == [(4, "_find_fonts_by_props"), (2, "class R(RendererSVG)")]
