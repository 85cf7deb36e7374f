"""Suspensions in tight disks: realized / impossible / not found per cell (n, R/R_bound), R_bound the
necessary radius of options.suspension_radius_needed (the default spring length ℓ/4).

    python benchmarks/suspension_disk.py [targets per cell] [n ...]

Below the bound every spec is impossible by the bound's proof: before the certificate those ended
"not found" (exit 3, the same sentence as a feasible spec the sampler missed); above it nothing
changed. Targets from tests/population.py (κ up to 1e2, random frames and units), seeded; the disk's
centre 0.5 ℓ from the stiffness centre in a random direction.

Superseded by benchmarks/suspension_workspace.py (disks, boxes and an L-shaped polygon, an
independent search's verdicts, the section of BENCHMARKS.md); since the tangent construction
(geometry.circle.tangent_suspensions) every cell at or above the bound is realized.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import compliance_synth as cs  # noqa: E402
from compliance_synth.behaviour.frames import normalization  # noqa: E402
from compliance_synth.design.options import suspension_radius_needed  # noqa: E402
from compliance_synth.errors import NoMechanismError  # noqa: E402
from compliance_synth.geometry.workspace import disk  # noqa: E402
from population import compliance_with  # noqa: E402

RATIOS = (0.90, 0.97, 1.03, 1.10, 1.50, 2.00)


def outcome(rng, n, ratio, seed):
    C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2),
                              10 ** rng.uniform(-2, 2))
    K = np.linalg.inv(C)
    nz = normalization(K, "stiffness")
    ell = float(nz.ell)
    g = rng.standard_normal(2)
    c = np.asarray(nz.centre, float) + 0.5 * ell * g / np.hypot(*g)
    R = ratio * suspension_radius_needed(nz.centre, nz.D, float(nz.c_phi), c, ell / 4)
    ws = disk(c, R)
    try:
        r = cs.synthesize_parallel(K, components=n, workspace=ws, seed=seed)
    except NoMechanismError as exc:
        return "impossible" if str(exc).startswith("impossible") or "impossible:" in str(exc) else "not found"
    inside = np.hypot(*(r.attachments.reshape(-1, 2) - c).T) <= R * (1 + 1e-9)
    return "realized" if inside.all() else "outside"


def main(count=10, ns=(3, 5, 8)):
    print(f"| n | {' | '.join(f'{r:.2f}' for r in RATIOS)} |  (realized / impossible / not found of {count})")
    print("|---|" + "---|" * len(RATIOS))
    t0 = time.perf_counter()
    for n in ns:
        cells = []
        for ratio in RATIOS:
            rng = np.random.default_rng(int(1000 * ratio) + n)
            got = [outcome(rng, n, ratio, s) for s in range(count)]
            cells.append("/".join(str(got.count(k)) for k in ("realized", "impossible", "not found")))
        print(f"| {n} | {' | '.join(cells)} |")
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(*(args[:1] or [10]), *([tuple(args[1:])] if len(args) > 1 else []))
