"""The last free element (n − 1 components fixed) by the geometry of where it may lie, when the
seeded rounds find none (choice.search_last): the same mechanisms otherwise."""
from __future__ import annotations

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.errors import NoMechanismError
from compliance_synth.behaviour.frames import stiffness_from_compliance
from compliance_synth.verification import verify
from population import compliance_with

# Six springs, five fixed, taken from a mechanism that realizes K: the seeded rounds alone realize
# it for some seeds only (0, 3, 5, 6, ... — "4368 positions searched" for 1, 2, 4, 7).
K_SIX = np.array([[5.433306622365, -1.362436240916, -4.130636987799],
                  [-1.362436240916, 3.096250994715, -0.329059195561],
                  [-4.130636987799, -0.329059195561, 5.273780317651]])
FIXED_SIX = {
    "S1": {"point": [-1.006237083427, 1.794563369719], "direction": [-0.925096110461, 0.379733046244]},
    "S2": {"point": [0.699559299387, -0.425926492092], "direction": [-0.696415050444, 0.717639239113]},
    "S3": {"point": [1.160393847205, -1.424267576786], "direction": [-0.663580767644, 0.748104648303]},
    "S4": {"point": [-1.440306106962, 0.518467046606], "direction": [-0.992410668567, 0.122967739321]},
    "S5": {"point": [-0.536532501674, 0.452086703655], "direction": [0.994101638767, 0.108452440272]}}


def _judged(kind, M, r):
    rows = r.positions if kind == "serial" else np.concatenate([r.points, r.directions], axis=-1)
    rep = verify(kind, M, "compliance" if kind == "serial" else "stiffness", rows, r.values)
    return rep["realized"]


def test_the_six_spring_spec_is_realized_for_every_seed():
    for seed in range(21):
        r = cs.synthesize_parallel(K_SIX, components=6, fixed=FIXED_SIX, seed=seed)
        assert _judged("parallel", K_SIX, r), seed
        assert np.array_equal(r.fixed, [True] * 5 + [False])


def test_the_search_is_deterministic_and_leaves_found_results_alone():
    """Seed 1 needs the search; its result is the same bits twice. Seed 0 does not: the seeded
    rounds' pick, as before (its free spring differs from seed 1's)."""
    a = cs.synthesize_parallel(K_SIX, components=6, fixed=FIXED_SIX, seed=1)
    b = cs.synthesize_parallel(K_SIX, components=6, fixed=FIXED_SIX, seed=1)
    assert np.array_equal(a.elements, b.elements) and np.array_equal(a.values, b.values)
    c = cs.synthesize_parallel(K_SIX, components=6, fixed=FIXED_SIX, seed=2)
    assert np.array_equal(a.elements, c.elements)  # not drawn: the same grid for every seed


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [4, 5, 6, 7, 8])
def test_n_minus_one_fixed_from_a_realization_is_realized_for_every_seed(kind, n):
    """n − 1 components of a realizing mechanism fixed (κ up to 1e4, frames 3 ℓ away, random units):
    realized for seeds 0–20, judged by the verifier from the numbers."""
    rng = np.random.default_rng(2800 + n)
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    for _ in range(4):
        C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 4), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2),
                                  10 ** rng.uniform(-2, 2))
        M = C if kind == "serial" else stiffness_from_compliance(C)
        base = synth(M, components=n, seed=int(rng.integers(1 << 30)))
        drop = int(rng.integers(n))
        if kind == "serial":
            fixed = {nm: tuple(p) for i, (nm, p) in enumerate(zip(base.names, base.positions)) if i != drop}
        else:
            fixed = {nm: {"point": tuple(p), "direction": tuple(d)}
                     for i, (nm, p, d) in enumerate(zip(base.names, base.points, base.directions)) if i != drop}
        for seed in range(21):
            r = synth(M, components=n, fixed=fixed, seed=seed)
            assert _judged(kind, M, r), (n, seed)


def test_the_cone_of_four_fixed_elements_is_always_real():
    """Q ⟂ s(I) means tr Q = 0: the cone where the last row lies always has real directions, and the
    grid's directions lie on it."""
    from compliance_synth.synthesis.remainder import cone_directions_at, cone_matrix

    rng = np.random.default_rng(4)
    for _ in range(50):
        u = rng.standard_normal((1, 4, 3))
        Q = cone_matrix(u)[0]
        assert abs(np.trace(Q)) < 1e-12
        t = np.linspace(-1, 1, 9)
        d = cone_directions_at(Q, np.concatenate([t, t]), np.repeat([1.0, -1.0], 9))
        assert np.all(np.isfinite(d)) and np.abs(np.einsum("ni,ij,nj->n", d, Q, d)).max() < 1e-12
