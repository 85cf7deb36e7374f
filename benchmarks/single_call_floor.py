"""How fast can one single-spec synthesis be in numpy at all?  A lower bound, not a product.

    python benchmarks/single_call_floor.py [--specs 300]

:func:`bare_serial` is the fewest numpy calls that synthesize one free serial spec by csynth's
method and nothing else: the centre frame and the whitening (Eqs. 27, 54), the Cholesky factor of
the whitened target, 16 tight-frame candidates (``compliance_synth.synthesis.sampler``), their triple
determinants, the best-spread one, its values by least squares (Eq. 8) and its residual.  It
leaves out everything csynth must also do for a spec: validation (finite, symmetric, positive
definite, κ), fixed components, the tolerance τ (γ, docs/definitions.md), the naming of the joints, the
checks of the result, error messages and the result object.  No user could use it; its time is
what numpy's fixed cost per call leaves of the peer-ratio budget.

``make bench`` reports its time for scale (``benchmarks/run.py``).
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

_TRIPLES = np.array(list(itertools.combinations(range(5), 3)))
_UPPER = ([0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2])  # the six entries of a symmetric 3×3
_IDENTITY6 = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


def bare_serial(C, seed):
    """Joint twists (5, 3) in the given frame, compliances (5,) and the whitened residual."""
    b, c33 = C[:2, 2], C[2, 2]
    D = C[:2, :2] - np.outer(b, b) / c33  # Eq. 27
    w, V = np.linalg.eigh(D)
    H = np.sqrt(c33 / 2.0) * (V / np.sqrt(w)) @ V.T  # D -> (c_φ/2) I
    A = np.eye(3)
    A[:2, :2] = H
    A[:2, 2] = H @ (-b / c33)  # H τ: τ = (−y_c, x_c) = −b / c33 for r_c = S b / c33 (Eq. 54)
    L = np.linalg.cholesky(A @ C @ A.T)
    G = np.random.default_rng(seed).standard_normal((16, 5, 3))
    Q, _ = np.linalg.qr(G)  # orthonormal columns: a tight frame
    E = Q @ L.T  # e_i = L q_i, value 1
    E = E / np.linalg.norm(E, axis=-1, keepdims=True)
    dets = np.abs(np.linalg.det(E[:, _TRIPLES]))  # (16, 10)
    reach2 = (E[..., 0] ** 2 + E[..., 1] ** 2).max(-1)
    Ew = E[np.argmax(dets.min(-1) / np.maximum(1.0, reach2))]
    U = np.linalg.solve(L, Ew.T).T
    Phi = (U[:, _UPPER[0]] * U[:, _UPPER[1]]).T  # Eq. 8 as a 6×5 system (unweighted)
    v = np.linalg.lstsq(Phi, _IDENTITY6, rcond=None)[0]
    residual = np.abs(np.linalg.eigvalsh((U.T * v) @ U - np.eye(3))).max()
    return np.linalg.solve(A, Ew.T).T, v, residual


def floor_ms(specs=300, repeats=3):
    """Best-of-``repeats`` mean time per call of :func:`bare_serial` (ms) on free serial specs of the
    test population, and the worst residual (a check that it does synthesize)."""
    from population import envelope_case

    rng = np.random.default_rng(42)
    Cs = [envelope_case(rng, "serial", "free")[0] for _ in range(specs)]
    for C in Cs[:20]:
        bare_serial(C, 0)  # warm-up
    best = np.inf
    worst = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i, C in enumerate(Cs):
            _, _, res = bare_serial(C, i)
            worst = max(worst, res)
        best = min(best, (time.perf_counter() - t0) / specs)
    return 1e3 * best, worst


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--specs", type=int, default=300)
    args = ap.parse_args(argv)
    ms, worst = floor_ms(args.specs)
    print(f"bare numpy algebra of one free serial spec: {ms:.3f} ms per call "
          f"(worst whitened residual {worst:.1e})")


if __name__ == "__main__":
    main()
