"""The README's diagrams of the paper examples (docs/) are current: `make diagrams` regenerates them."""
from __future__ import annotations

import re
from pathlib import Path
from xml.etree import ElementTree as ET

import matplotlib
import pytest

from cli.pipeline import synthesize_spec

ROOT = Path(__file__).resolve().parent.parent


def _texts(svg: str):
    ns = {"svg": "http://www.w3.org/2000/svg"}
    return sorted("".join(t.itertext()) for t in ET.fromstring(svg).iter(f"{{{ns['svg']}}}text"))


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_committed_paper_diagrams_are_current(kind):
    outcome = synthesize_spec(ROOT / "examples" / f"paper-{kind}.yaml", kind)
    assert outcome.exit_code == 0, outcome.message
    committed_mech = (ROOT / "docs" / f"paper-{kind}.mechanism.yaml").read_text()
    assert committed_mech == outcome.mechanism_text, "stale docs/: run `make diagrams`"
    committed_svg = (ROOT / "docs" / f"paper-{kind}.svg").read_text()
    made_with = re.search(r"Matplotlib v([0-9.]+)", committed_svg)
    if made_with and made_with.group(1) == matplotlib.__version__:
        assert committed_svg == outcome.svg_text, "stale docs/: run `make diagrams`"
    else:  # another matplotlib draws other path bytes; the content must still agree
        assert _texts(committed_svg) == _texts(outcome.svg_text), "stale docs/: run `make diagrams`"


def test_readme_shows_the_diagrams():
    readme = (ROOT / "README.md").read_text()
    assert "docs/paper-serial.svg" in readme and "docs/paper-parallel.svg" in readme
