"""The shipped example specs (examples/), planar (3×3) and spatial (6×6): the tests of planar
outputs (build views, labels, rounding, quality blocks) take the planar ones; the spatial ones are
checked in tests/test_spatial_examples.py."""
from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


def _is_spatial(path: Path) -> bool:
    data = yaml.safe_load(path.read_text())
    return any(isinstance(data.get(form), list) and len(data[form]) == 6 for form in ("compliance", "stiffness"))


SPATIAL_EXAMPLES = [p for p in EXAMPLES if _is_spatial(p)]
PLANAR_EXAMPLES = [p for p in EXAMPLES if p not in SPATIAL_EXAMPLES]
