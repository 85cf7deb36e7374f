"""The README's diagrams of the paper examples (docs/) are current: `make diagrams` regenerates them."""
from __future__ import annotations

import math
import re
from pathlib import Path
from xml.etree import ElementTree as ET

import matplotlib
import numpy
import pytest

from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from conftest import pinned_bytes

ROOT = Path(__file__).resolve().parent.parent


def _numbers_agree(committed, made, path="") -> list[str]:
    """Where two loaded documents differ: keys, strings and integers exactly, floats to 1e-9
    relative (an absolute 1e-12 near zero), so the comparison holds on every CPU and BLAS kernel."""
    if isinstance(committed, dict) and isinstance(made, dict):
        if committed.keys() != made.keys():
            return [f"{path}: keys {sorted(committed)} != {sorted(made)}"]
        return [d for k in committed for d in _numbers_agree(committed[k], made[k], f"{path}.{k}")]
    if isinstance(committed, list) and isinstance(made, list):
        if len(committed) != len(made):
            return [f"{path}: {len(committed)} items != {len(made)}"]
        return [d for k, (a, b) in enumerate(zip(committed, made)) for d in _numbers_agree(a, b, f"{path}[{k}]")]
    if isinstance(committed, float) and isinstance(made, float):
        return [] if math.isclose(committed, made, rel_tol=1e-9, abs_tol=1e-12) else [f"{path}: {committed!r} != {made!r}"]
    return [] if committed == made and type(committed) is type(made) else [f"{path}: {committed!r} != {made!r}"]


def _pinned(package: str) -> str | None:
    """The version constraints.txt pins ``package`` to (the versions the references were made with)."""
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        name, _, version = line.partition("==")
        if name.strip().lower() == package:
            return version.strip()
    return None


def test_numbers_agree_can_fail():
    """Control: the comparison above notices a changed value, key and string."""
    doc = {"a": [1.0, 2.0], "b": "x", "c": 3}
    assert _numbers_agree(doc, {"a": [1.0, 2.0 + 1e-12], "b": "x", "c": 3}) == []
    assert _numbers_agree(doc, {"a": [1.0, 2.0001], "b": "x", "c": 3}) == [".a[1]: 2.0 != 2.0001"]
    assert _numbers_agree(doc, {"a": [1.0, 2.0], "b": "y", "c": 3})
    assert _numbers_agree(doc, {"a": [1.0, 2.0], "b": "x"})


def _texts(svg: str):
    ns = {"svg": "http://www.w3.org/2000/svg"}
    return sorted("".join(t.itertext()) for t in ET.fromstring(svg).iter(f"{{{ns['svg']}}}text"))


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pinned_bytes
def test_committed_paper_diagrams_are_current(kind):
    outcome = synthesize_spec(ROOT / "examples" / f"paper-{kind}.yaml", kind)
    assert outcome.exit_code == 0, outcome.message
    committed_mech = (ROOT / "docs" / f"paper-{kind}.mechanism.yaml").read_text()
    differences = _numbers_agree(load_yaml_bytes(committed_mech.encode()),
                                 load_yaml_bytes(outcome.mechanism_text.encode()))
    assert differences == [], f"stale docs/ (run `make diagrams`): {differences[:5]}"
    if _pinned("numpy") == numpy.__version__:  # csynth's output is CPU-independent (README): bit for bit
        assert committed_mech == outcome.mechanism_text, "stale docs/: run `make diagrams`"
    committed_svg = (ROOT / "docs" / f"paper-{kind}.svg").read_text()
    made_with = re.search(r"Matplotlib v([0-9.]+)", committed_svg)
    if committed_mech == outcome.mechanism_text and made_with and made_with.group(1) == matplotlib.__version__:
        assert committed_svg == outcome.svg_text, "stale docs/: run `make diagrams`"
    else:  # another matplotlib draws other path bytes; the content must still agree
        assert _texts(committed_svg) == _texts(outcome.svg_text), "stale docs/: run `make diagrams`"


def test_readme_shows_the_diagrams():
    readme = (ROOT / "README.md").read_text()
    assert "docs/paper-serial.svg" in readme and "docs/paper-parallel.svg" in readme


def test_every_local_link_of_the_readme_and_docs_resolves():
    """A reader who has only the repository finds everything the README and docs/ cite."""
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = page.read_text()
        assert "DESIGN.md" not in text and "../shared" not in text, page
        for target in re.findall(r"\]\(([^)#]+)\)", text):
            if "://" in target:
                continue
            assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_the_worked_example_of_the_conventions_page():
    """docs/conventions.md: its spec has the centre and principal compliances it was built from."""
    import numpy as np

    from compliance_synth import synthesize_serial
    from compliance_synth.behaviour.frames import normalization

    text = (ROOT / "docs" / "conventions.md").read_text()
    block = re.search(r"```yaml\n(mechanism: serial.*?)```", text, re.S).group(1)
    spec = load_yaml_bytes(block.encode())
    C = np.array(spec["compliance"])
    n = normalization(C, "compliance")
    assert np.allclose(n.centre, [10.0, -5.0], rtol=0, atol=1e-9)
    D = C[:2, :2] - np.outer(C[:2, 2], C[:2, 2]) / C[2, 2]
    lam, vec = np.linalg.eigh(D)
    assert np.allclose(lam, [0.005, 0.02], rtol=1e-9)
    assert np.isclose(abs(vec[:, 1] @ [0.6, 0.8]), 1.0)  # the larger one along (3, 4)/5
    assert np.isclose(C[2, 2], 1e-4) and np.isclose(float(n.ell), np.sqrt(250.0))
    r = synthesize_serial(C, seed=0)
    assert r.ok and np.all(r.compliances > 0)
