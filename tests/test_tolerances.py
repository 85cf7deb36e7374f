"""Every numerical threshold of the product is a named constant in ``compliance_synth/tolerances.py``
with its reason: no bare small float literal (0 < |x| < 1e-2) in the code of ``compliance_synth/``,
``cli/`` or ``schemas/`` outside that module.

The rule reads the code with :mod:`ast`, so text is exempt by construction: docstrings and their
doctests, comments, messages and format strings (``f"{x:.2e}"``) are strings, not float literals.
A literal counts wherever it stands in code: a comparison, an argument, an operand, and also a
module-level assignment (``X = 1e-9`` outside tolerances.py is a threshold kept in the wrong place).
Exempt besides:

* ``EXAMPLES``: data shown to a reader (the example report in the JSON schema's description), not a
  threshold;
* ``PENDING``: none left (an entry must still be found, so the list can only shrink).
"""
from __future__ import annotations

import ast
import collections
from pathlib import Path

from compliance_synth import tolerances

ROOT = Path(__file__).resolve().parent.parent
SMALL = 1e-2

EXAMPLES = {("schemas/export.py", 5.5e-16): 1, ("schemas/export.py", 1e-9): 1}
PENDING: dict = {}


def bare_small_literals(source: str):
    """``(line, value)`` of every float literal with ``0 < |value| < SMALL`` in the code of ``source``."""
    return [(node.lineno, node.value) for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Constant) and type(node.value) is float and 0 < abs(node.value) < SMALL]


def _product_files():
    for folder in ("compliance_synth", "cli", "schemas"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if "__pycache__" not in path.parts and path.name != "tolerances.py":
                yield path


def test_no_bare_small_literal_outside_tolerances():
    found = collections.Counter()
    where = collections.defaultdict(list)
    for path in _product_files():
        rel = path.relative_to(ROOT).as_posix()
        for line, value in bare_small_literals(path.read_text(encoding="utf-8")):
            found[(rel, value)] += 1
            where[(rel, value)].append(f"{rel}:{line}: {value!r}")
    allowed = collections.Counter(EXAMPLES) + collections.Counter(PENDING)
    extra = [w for key, n in found.items() if n > allowed[key] for w in where[key]]
    assert extra == [], "name these in compliance_synth/tolerances.py, with a reason: " + "; ".join(extra)
    gone = sorted(key for key in PENDING if found[key] < PENDING[key])
    assert gone == [], f"no longer there, remove from PENDING: {gone}"


def test_the_rule_can_fail():
    sample = ('"""Doctest text: >>> 1e-9 is a string."""\n'
              'LIMIT = 1e-9\n'
              'def f(res, x):\n'
              '    s = f"{x:.1e}"\n'
              '    return res < 1e-8 and max(x, 1e-300) > -2.5e-3 and x > 0.5\n')
    assert bare_small_literals(sample) == [(2, 1e-9), (5, 1e-8), (5, 1e-300), (5, 2.5e-3)]


def test_every_tolerance_has_its_reason():
    """Each name in ``tolerances.__all__`` is defined there under a comment that gives its reason."""
    lines = (ROOT / "compliance_synth" / "tolerances.py").read_text(encoding="utf-8").splitlines()
    defined = {}
    for i, line in enumerate(lines):
        name = line.split(" = ")[0]
        if " = " in line and name.isupper() and not line.startswith(" "):
            j = i
            while j > 0 and not lines[j - 1].startswith("#") and " = " in lines[j - 1]:
                j -= 1  # a group of constants under one comment (CROSSING_MARGIN, CLEARANCE_MARGIN)
            defined[name] = j > 0 and lines[j - 1].startswith("# ") and not lines[j - 1].startswith("# ---")
    assert sorted(defined) == sorted(tolerances.__all__)
    assert [name for name, reasoned in defined.items() if not reasoned] == []


def test_one_value_for_at_infinity():
    """The file's record (construction points, whitened frame) and the diagram (length units) call
    the same homogeneous points "at infinity"."""
    import numpy as np

    from compliance_synth.diagram.model import finite_point
    from compliance_synth.behaviour.duality import POINTS

    far = np.array([1.0, 0.0, 0.5 * tolerances.AT_INFINITY])  # 2e9 units out
    near = np.array([1.0, 0.0, 2.0 * tolerances.AT_INFINITY])  # 5e8 units out
    assert POINTS.as_written(far) is None and finite_point(far) is None
    assert POINTS.as_written(near) is not None and finite_point(near) is not None
