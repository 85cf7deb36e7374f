"""One verifier, and no private name across modules.

* The engine outside ``compliance_synth/verification/`` (synthesis, design, geometry, the diagram)
  imports nothing from ``compliance_synth.verification``: what both need (the written elements, the
  exact achieved matrix, the refit, Props. 3/4 (ii)) lives below both, in
  :mod:`compliance_synth.behaviour.achieved` and :mod:`compliance_synth.behaviour.propositions`.  Only the layers above
  the engine (``schemas``, the service, ``cli``) call the verifier.
* No module of ``compliance_synth/``, ``cli/`` or ``schemas/`` imports an underscored name from
  another csynth module (``from .frames import _eig2``): a name shared across modules is public in
  its defining module, with a proper name and docstring.  Tests may import privates.  ``PENDING``
  is empty (an entry must still be found, so the list can only shrink).

Both rules read every import with :mod:`ast`, at module level and inside functions.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CSYNTH = ("compliance_synth", "cli", "schemas")

PENDING: set = set()


def _imported(tree, package):
    """``(module, name)`` of every ``from … import …`` of ``tree`` (relative imports resolved
    against ``package``; ``import a.b`` gives ``(a.b, None)``)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            for alias in node.names:
                yield base, alias.name
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, None


def _modules():
    """``(relative path, installed package name, tree)`` of every product module."""
    for folder in CSYNTH:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[0] != "compliance_synth":
                parts = ["compliance_synth"] + parts
            package = ".".join(parts if path.name == "__init__.py" else parts[:-1])
            yield path.relative_to(ROOT).as_posix(), package, ast.parse(path.read_text(encoding="utf-8"))


def private_imports(tree, package):
    """``(module, name)`` of the underscored names ``tree`` imports from csynth modules."""
    return sorted({(m, n) for m, n in _imported(tree, package)
                   if m.split(".")[0] in CSYNTH and n and n.startswith("_") and not n.startswith("__")})


def verification_imports(tree, package):
    """The csynth verification modules ``tree`` imports from."""
    return sorted({m for m, n in _imported(tree, package)
                   if m == "compliance_synth.verification" or m.startswith("compliance_synth.verification.")})


def test_no_private_name_is_imported_across_modules():
    found = {(rel, m, n) for rel, package, tree in _modules() for m, n in private_imports(tree, package)}
    assert sorted(found - PENDING) == []
    assert sorted(PENDING - found) == [], "no longer there: remove from PENDING"


def test_the_engine_imports_nothing_from_the_verifier():
    engine = [(rel, package, tree) for rel, package, tree in _modules()
              if rel.startswith("compliance_synth/") and not rel.startswith(("compliance_synth/verification/",
                                                                             "compliance_synth/service"))]
    assert len(engine) > 40
    found = [(rel, verification_imports(tree, package)) for rel, package, tree in engine
             if verification_imports(tree, package)]
    assert found == []


def test_the_rules_can_fail():
    sample = ast.parse("from .frames import _eig2, normalization\n"
                       "from __future__ import annotations\n"
                       "def f():\n"
                       "    from ..verification.orchestration import _achieved_float\n"
                       "    from compliance_synth.verification import written_elements\n"
                       "    from numpy import _core\n")
    package = "compliance_synth.diagram"
    assert private_imports(sample, package) == [("compliance_synth.diagram.frames", "_eig2"),
                                                ("compliance_synth.verification.orchestration", "_achieved_float")]
    assert verification_imports(sample, package) == ["compliance_synth.verification",
                                                     "compliance_synth.verification.orchestration"]
