"""The layers, read from every import (module level and inside functions): engine
(``compliance_synth.*`` but the service) → ``schemas`` (I/O: models, YAML, schema export, atomic
writes) → service (``compliance_synth.service``) → ``cli``, each importing only downwards, and no
import cycle: so the service is the only part of ``compliance_synth/`` that imports ``schemas``, and
the engine imports neither ``schemas`` nor ``cli``."""
from __future__ import annotations

import ast
import collections
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Upward imports and cycles that remain, each with its reason: none (the list may only stay empty).
KNOWN_UPWARD: set = set()
KNOWN_CYCLES: list = []
# csynth names imported inside functions, each for start-up (matplotlib, pydantic, one command's or
# one kind's modules only when used) with a comment saying so: counted, and may only fall.
# 44: 41, and three for the spatial drawings (diagram.spatial, imported when one is drawn; the
# diagram package from synthesize6 and the file models from outputs.diagram_of, as the planar ones).
# 46: and two for 6×6 targets in the API (the spatial engine from service.api, the fixed entries'
# models, pydantic, from service.api6 only when fixed components are given).
FUNCTION_LEVEL_IMPORTS_AT_MOST = 46


# The layers, bottom to top: inside the engine its subpackages in the order of the README's layer
# picture (errors and tolerances, imported by every layer, at the bottom; the package's own
# __init__, which only names the API, above the engine), then schemas, the service and cli.
ENGINE_ORDER = ("numerics", "geometry", "behaviour", "spatial", "design", "synthesis", "verification", "diagram")
LAYERS = ("engine", "schemas", "service", "cli")


def layer(module: str) -> int:
    """The rank of ``module``'s layer: 0 for the engine's modules at its top level (errors,
    tolerances), 1.. for the engine's subpackages in :data:`ENGINE_ORDER`, then the package's
    ``__init__``, ``schemas``, the service and ``cli``."""
    parts = module.split(".")
    top = len(ENGINE_ORDER) + 1
    if module == "compliance_synth":
        return top
    for k, name in enumerate(("schemas", "service", "cli"), start=1):
        if parts[1] == name:
            return top + k
    return ENGINE_ORDER.index(parts[1]) + 1 if parts[1] in ENGINE_ORDER else 0


def modules(root: Path):
    """Installed module name -> file (``cli/`` and ``schemas/`` are ``compliance_synth.cli`` / ``.schemas``)."""
    out = {}
    for folder in ("compliance_synth", "cli", "schemas"):
        for path in (root / folder).rglob("*.py"):
            if "__pycache__" in path.parts:
                continue
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[0] != "compliance_synth":
                parts = ["compliance_synth"] + parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def imports(mods):
    """``(importer, imported, at_module_level)`` for every import of a csynth module by another."""
    found = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        top = {id(n) for stmt in tree.body for n in ast.walk(stmt)
               if not isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))}
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(parts + ([base] if base else []))
                if base.startswith("compliance_synth"):
                    targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("compliance_synth")]
            found += [(name, t, id(node) in top) for t in targets if t != name and t in mods]
    return found


def cycles(edges):
    """The strongly connected components of more than one module (Tarjan)."""
    graph = collections.defaultdict(set)
    for a, b in edges:
        graph[a].add(b)
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def check(root: Path):
    """``(upward imports, module-level cycles, all cycles, count of function-level imports)``."""
    mods = modules(root)
    found = imports(mods)
    upward = {(a, b) for a, b, _ in found if layer(b) > layer(a)}
    return (upward, cycles([(a, b) for a, b, top in found if top]), cycles([(a, b) for a, b, _ in found]),
            sum(1 for *_, top in found if not top))


def test_imports_point_down_the_layers_and_make_no_cycle():
    upward, top_cycles, all_cycles, inside = check(ROOT)
    assert upward <= KNOWN_UPWARD, f"an upward import: {sorted(upward - KNOWN_UPWARD)}"
    assert top_cycles == [], top_cycles
    assert all(c in KNOWN_CYCLES for c in all_cycles), [sorted(c) for c in all_cycles if c not in KNOWN_CYCLES]
    assert inside <= FUNCTION_LEVEL_IMPORTS_AT_MOST, f"{inside} imports inside functions"
    print(f"imports inside functions: {inside}; remaining upward imports: {len(upward)}; "
          f"remaining cycles: {len(all_cycles)}")


def test_engine_subpackages_follow_their_order():
    """An engine subpackage imports only those below it (a deliberate upward import is caught)."""
    assert layer("compliance_synth.numerics.linalg3") < layer("compliance_synth.geometry.screws") \
        < layer("compliance_synth.behaviour.frames") < layer("compliance_synth.design.mechanism") \
        < layer("compliance_synth.synthesis.core") < layer("compliance_synth.verification.report") \
        < layer("compliance_synth.diagram.figure") < layer("compliance_synth") \
        < layer("compliance_synth.schemas.spec") < layer("compliance_synth.service.api") < layer("compliance_synth.cli.main")
    assert layer("compliance_synth.errors") == layer("compliance_synth.tolerances") == 0


def test_the_check_fails_on_a_deliberate_upward_import_and_a_cycle(tmp_path):
    """A copy of the layout with the engine importing the CLI (inside a function) and two engine
    modules importing each other at module level: both found."""
    (tmp_path / "compliance_synth").mkdir()
    (tmp_path / "cli").mkdir()
    (tmp_path / "schemas").mkdir()
    (tmp_path / "compliance_synth" / "__init__.py").write_text("")
    (tmp_path / "cli" / "__init__.py").write_text("")
    (tmp_path / "cli" / "main.py").write_text("from compliance_synth import engine\n")
    (tmp_path / "schemas" / "__init__.py").write_text("")
    (tmp_path / "compliance_synth" / "engine.py").write_text(
        "from . import other\n\ndef f():\n    from .cli import main\n")
    (tmp_path / "compliance_synth" / "other.py").write_text("from . import engine\n")
    for sub in ("numerics", "design"):
        (tmp_path / "compliance_synth" / sub).mkdir()
        (tmp_path / "compliance_synth" / sub / "__init__.py").write_text("")
    (tmp_path / "compliance_synth" / "design" / "mechanism.py").write_text("")
    (tmp_path / "compliance_synth" / "numerics" / "linalg3.py").write_text(
        "from compliance_synth.design import mechanism\n")
    upward, top_cycles, _, inside = check(tmp_path)
    assert upward == {("compliance_synth.engine", "compliance_synth.cli.main"),
                      ("compliance_synth.numerics.linalg3", "compliance_synth.design.mechanism")}
    assert top_cycles == [{"compliance_synth.engine", "compliance_synth.other"}] and inside == 1


def uncommented_function_level_imports(path: Path):
    """``(line, text)`` of each csynth import inside a function of ``path`` with no comment saying
    why, on its line or the line above."""
    source = path.read_text(encoding="utf-8")
    lines = source.splitlines()
    found = set()
    for fn in ast.walk(ast.parse(source)):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(fn):
            ours = (isinstance(node, ast.ImportFrom) and (node.level > 0 or (node.module or "").startswith("compliance_synth"))
                    or isinstance(node, ast.Import) and node.names[0].name.startswith("compliance_synth"))
            if ours:
                line, above = lines[node.lineno - 1], lines[node.lineno - 2].strip() if node.lineno > 1 else ""
                if "#" not in line and not above.startswith("#"):
                    found.add((node.lineno, line.strip()))
    return sorted(found)


def test_every_import_inside_a_function_says_why(tmp_path):
    """An import inside a function is there for start-up (matplotlib, pydantic, one command's or one
    kind's modules only when used) and says so in a comment; everything else imports at module level."""
    missing = [f"{p.relative_to(ROOT)}:{n}: {text}" for p in modules(ROOT).values()
               for n, text in uncommented_function_level_imports(p)]
    assert missing == [], missing
    sample = tmp_path / "sample.py"
    sample.write_text("def f():\n    from compliance_synth.errors import SpecError\n\n\n"
                      "def g():\n    from .x import y  # start-up\n")
    assert uncommented_function_level_imports(sample) == [(2, "from compliance_synth.errors import SpecError")]
