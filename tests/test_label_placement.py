"""Where the diagrams' labels sit, measured on the drawn figures (:mod:`label_measure`).

In both views (the construction diagram, the build view) of every shipped example no label is
nearer another joint or attachment point than its own, none lies across a link or a spring, and
no two leaders cross; over a seeded population (3 to 8 components, both kinds, both views) at most
0.5 % of the labels are nearer another's joint or attachment point or lie across a link or spring.
The measure's controls move drawn labels where they must be found.
"""
from __future__ import annotations

import ast
import collections
from pathlib import Path

import numpy as np
import pytest
import yaml

from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.diagram.placement import line_variants
from compliance_synth.schemas.mechanism import validate_mechanism
from label_measure import KINDS_OF_FAULT, drawn_figure, faulty, figure_labels, labels_of
from population import compliance_with, stiffness_with
from shipped import PLANAR_EXAMPLES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = PLANAR_EXAMPLES  # the spatial ones: tests/test_spatial_examples.py
VIEWS = ("construction", "build")
# At most this share of a population's labels may be faulty: a few mechanisms crowd their joints or
# attachment points closer than a label is long (an attachment point 2 points from another, a
# joint between two others a label's height apart), where no box is nearer its own.
POPULATION_SHARE = 0.005
POPULATION = 120  # specs: 10 of each kind and number of components


def _mechanism(spec: Path):
    """The Mechanism that ``csynth serial|parallel`` writes for ``spec`` (as the spec says)."""
    outcome = synthesize_spec(spec, None, svg=False)
    assert outcome.status == "realized", outcome.message
    return validate_mechanism(yaml.safe_load(outcome.mechanism_text), f"{spec.stem}.mechanism.yaml")


@pytest.fixture(scope="module")
def examples():
    return {spec.stem: _mechanism(spec) for spec in EXAMPLES}


@pytest.mark.parametrize("view", VIEWS)
@pytest.mark.parametrize("name", [s.stem for s in EXAMPLES])
def test_every_label_of_the_examples_sits_by_its_own(examples, name, view):
    labels = figure_labels(examples[name], view)
    assert labels
    assert [(lab.panel, lab.text, lab.faults) for lab in faulty(labels)] == []


def _moved(mechanism, view, moves):
    """The labels of the figure after moving drawn labels: ``moves(joint)`` maps a label's first
    word to the display point its box's centre is moved to, ``joint(name)`` being where that
    joint is drawn in the panel (the main one, or the build view)."""
    fig, renderer, mechs = drawn_figure(mechanism, view)
    ax = fig.axes[-1] if view == "build" else fig.axes[0]
    positions = {c.name: np.asarray(c.position, dtype=float) for c in mechanism.components}
    targets = moves(lambda name: ax.transData.transform(positions[name]))
    for ann in ax.texts:
        words = ann.get_text().split()
        if words and words[0] in targets:
            anchor = ax.transData.transform(np.asarray(ann.xy, dtype=float))
            ann.xyann = tuple(float(v) for v in np.asarray(targets[words[0]], dtype=float) - anchor)  # points
    fig.draw(renderer)
    return labels_of(fig, renderer, mechs, view)


def _first_words(labels, kind):
    return sorted(lab.text.split()[0] for lab in faulty(labels, (kind,)))


def test_the_measure_finds_a_label_beside_another_joint(examples):
    """Control: J3's label moved beside J2 (just above it) is nearer J2 than J3."""
    for view in VIEWS:
        labels = _moved(examples["paper-serial"], view, lambda joint: {"J3": joint("J2") + (0.0, 16.0)})
        assert _first_words(labels, "nearer") == ["J3"], view


def test_the_measure_finds_a_label_across_a_link(examples):
    """Control: J2's label moved onto the middle of the link J2-J3 lies across it."""
    for view in VIEWS:
        labels = _moved(examples["paper-serial"], view, lambda joint: {"J2": 0.5 * (joint("J2") + joint("J3"))})
        assert _first_words(labels, "covers") == ["J2"], view


def test_the_measure_finds_crossed_leaders(examples):
    """Control: J2's and J3's labels moved each below the other's joint (J2 and J3 side by side):
    their leaders cross and both sit by another joint."""
    labels = _moved(examples["paper-serial"], "build",
                    lambda joint: {"J2": joint("J3") + (0.0, -40.0), "J3": joint("J2") + (0.0, -40.0)})
    assert _first_words(labels, "leaders") == ["J2", "J3"]
    assert _first_words(labels, "nearer") == ["J2", "J3"]


@pytest.mark.parametrize("text, count", [("J5 (2.000, -2.000)  c = 0.08000 rad/(N·m)  (fixed)", 3),
                                         ("S1  k = 4.255 N/mm  L = 54.8 mm", 3), ("(58.0, -75.0)", 2),
                                         ("Cc (1.214, -1.143)", 1)])
def test_a_label_broken_over_lines_reads_back_as_written(text, count):
    """The build view's long labels may be drawn on two or three lines (``line_variants``); the
    lines joined back (tests/test_build_view.py: a double space, or a space after a comma) are
    the label's text."""
    variants = line_variants(text)
    assert len(variants) == count and variants[0] == text
    for n, v in enumerate(variants, 1):
        lines = v.split("\n")
        assert len(lines) == n
        joined = lines[0]
        for line in lines[1:]:
            joined += (" " if joined.endswith(",") else "  ") + line
        assert joined == text


# What the placement may not compute with: products and sums whose rounding depends on the BLAS
# kernel or on how a reduction is split (np.sum pairs its terms), the library's special functions.
_NOT_ELEMENTWISE = {"dot", "matmul", "einsum", "tensordot", "inner", "vdot", "linalg", "sum", "mean", "average",
                    "prod", "std", "var", "hypot", "exp", "log", "sin", "cos", "arctan2"}


def _not_elementwise(source: str):
    tree = ast.parse(source)
    found = [(n.lineno, "@") for n in ast.walk(tree) if isinstance(n, (ast.BinOp, ast.AugAssign))
             and isinstance(n.op, ast.MatMult)]
    found += [(n.lineno, n.attr) for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr in _NOT_ELEMENTWISE
              and not (isinstance(n.value, ast.Name) and n.value.id == "math")]
    return found


def test_the_placement_computes_elementwise():
    """The placer and its box geometry use elementwise arithmetic, comparisons and exact reductions
    (minimum, maximum, a cumulative sum in order): the same boxes on every CPU."""
    for name in ("placement.py", "boxes.py"):
        path = ROOT / "compliance_synth" / "diagram" / name
        assert _not_elementwise(path.read_text(encoding="utf-8")) == [], name
    assert _not_elementwise("a = b @ c\nd = np.sum(e) + x.dot(y) + math.hypot(1, 2)\n") == [(1, "@"), (2, "sum"), (2, "dot")]


def _population_spec(i: int) -> dict:
    """Seeded spec ``i``: serial and parallel in turn, 3 to 8 components (each kind and number
    every 12 specs), units in two of three, a workspace (6 ℓ around the centre) in every other
    dozen -- the build view then frames the workspace too, and the mechanism is drawn smaller."""
    rng = np.random.default_rng(3100 + i)
    kind = ("serial", "parallel")[i % 2]
    make = compliance_with if kind == "serial" else stiffness_with
    matrix, centre, ell = make(rng, 10 ** rng.uniform(0, 1.5), rng.uniform(0, 2), length_scale=10 ** rng.uniform(-2, 2))
    spec = {"mechanism": kind, "compliance" if kind == "serial" else "stiffness": matrix.tolist(),
            "components": 3 + (i // 2) % 6, "seed": i}
    if i % 3 != 2:
        spec["units"] = {"length": "mm", "force": "N"}
    if (i // 12) % 2 == 1:
        r = 6 * ell
        spec["workspace"] = {"box": {"min": [float(centre[0] - r), float(centre[1] - r)],
                                     "max": [float(centre[0] + r), float(centre[1] + r)]}}
    return spec


@pytest.mark.slow
def test_a_seeded_population_labels_almost_everything_by_its_own(tmp_path):
    labels, bad = collections.Counter(), collections.Counter()
    examples_of_faults = []
    for i in range(POPULATION):
        path = tmp_path / f"pop{i}.yaml"
        path.write_text(yaml.safe_dump(_population_spec(i)))
        mech = _mechanism(path)
        for view in VIEWS:
            drawn = figure_labels(mech, view)
            key = (mech.kind.mechanism, view)
            labels[key] += len(drawn)
            wrong = faulty(drawn, ("nearer", "covers"))
            bad[key] += len(wrong)
            examples_of_faults += [(i, view, lab.text, lab.faults) for lab in wrong]
    total, faults = sum(labels.values()), sum(bad.values())
    summary = {f"{k} {v}": f"{bad[(k, v)]}/{labels[(k, v)]}" for k, v in sorted(labels)}
    assert set(labels) == {(k, v) for k in ("serial", "parallel") for v in VIEWS}
    assert faults <= POPULATION_SHARE * total, (f"{faults}/{total} labels faulty", summary, examples_of_faults[:10])
    assert set(KINDS_OF_FAULT) >= {f for *_, fs in examples_of_faults for f in fs}
