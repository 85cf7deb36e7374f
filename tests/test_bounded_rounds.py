"""A round of candidates larger than choice.BLOCK is drawn and judged in blocks, keeping
only the best between blocks, so memory is bounded whatever ``samples`` is; rounds of at most BLOCK
(every default round) are drawn at once, as before."""
from __future__ import annotations

import numpy as np
import pytest

import compliance_synth as cs
import compliance_synth.synthesis.choice as choice
from compliance_synth.synthesis.choice import _merge

C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]


def test_merging_blocks_keeps_what_one_stable_sort_of_all_would():
    rng = np.random.default_rng(1)
    sc = np.round(rng.normal(size=(3, 40)), 1)  # ties
    sc[rng.random(sc.shape) < 0.2] = -np.inf
    E = rng.normal(size=(3, 40, 5, 3))
    v = rng.normal(size=(3, 40, 5))
    R = 4
    best = None
    for start in range(0, 40, 7):
        stop = min(start + 7, 40)
        best = _merge(best, sc[:, start:stop], E[:, start:stop], v[:, start:stop], start, R)
    order = np.argsort(-sc, axis=1, kind="stable")[:, :R]
    assert (best[3] == order).all()
    assert (best[0] == np.take_along_axis(sc, order, axis=1)).all()
    assert (best[1] == np.take_along_axis(E, order[..., None, None], axis=1)).all()


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_blocked_rounds_give_admissible_mechanisms(kind, monkeypatch):
    monkeypatch.setattr(choice, "BLOCK", 24)  # a 256-candidate round in 11 blocks
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    M = np.array(C) if kind == "serial" else cs.stiffness_from_compliance(np.array(C))
    r = synth(M, seed=3, samples=256, designs=3, components=6)
    assert bool(np.all(r.ok)) and np.all(r.values > 0) and np.all(r.residual <= 1e-12)
    assert len({tuple(np.round(e.ravel(), 12)) for e in r.elements}) == 3  # three distinct designs


def test_rounds_within_one_block_are_unchanged(monkeypatch):
    """The default rounds (16, 256, 4096) and samples ≤ BLOCK draw in one block: the same numbers
    whatever BLOCK is, as long as the round fits."""
    a = cs.synthesize_serial(C, seed=5, samples=300)
    monkeypatch.setattr(choice, "BLOCK", 300 * 8)
    b = cs.synthesize_serial(C, seed=5, samples=300)
    assert (a.positions == b.positions).all() and (a.compliances == b.compliances).all()
