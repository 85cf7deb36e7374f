"""Chains in tight disks: realized / specs per cell (n, δ, R/R_min), each result verified from its
numbers (verification.verify) with every joint inside the disk.

    python benchmarks/disk_feasible.py [targets per cell] [n ...]

δ is the offset of the disk's centre from the compliance centre in ℓ; targets from
tests/population.py (κ up to 1e3, random frames and units), seeded.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import compliance_synth as cs  # noqa: E402
from compliance_synth.behaviour.frames import normalization  # noqa: E402
from compliance_synth.design.options import disk_radius_needed  # noqa: E402
from compliance_synth.verification import verify  # noqa: E402
from population import compliance_with  # noqa: E402

RATIOS = (1.01, 1.03, 1.10, 1.25)
OFFSETS = (0.0, 0.8)


def disk_spec(rng, offset, ratio):
    """A target ``C`` and a disk about ``c`` of radius ``ratio · R_min``."""
    C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 3), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2),
                              10 ** rng.uniform(-2, 2))
    nz = normalization(C, "compliance")
    p0, ell = np.asarray(nz.centre, float), float(nz.ell)
    phi = rng.uniform(0, 2 * np.pi)
    c = p0 + offset * ell * np.array([np.cos(phi), np.sin(phi)])
    return C, c, float(ratio * disk_radius_needed(p0, ell, c))


def realized(C, n, c, R, seed):
    """Whether the synthesis in the disk succeeds, verified independently."""
    ws = {"disk": {"centre": c.tolist(), "radius": R}}
    try:
        r = cs.synthesize_serial(C, components=n, workspace=ws, seed=seed)
    except cs.NoMechanismError:
        return False
    p = np.asarray(r.positions, float)
    inside = bool(np.all(np.sum((p - c) ** 2, axis=-1) <= R * R))
    rep = verify("serial", C, "compliance", p, values=np.asarray(r.compliances, float))
    return inside and bool(rep["realized"]) and bool(np.all(np.asarray(r.compliances) > 0))


def cell(n, offset, ratio, count):
    rng = np.random.default_rng([n, int(10 * offset), int(round(100 * ratio))])
    return sum(_one(rng, n, offset, ratio) for _ in range(count))


def _one(rng, n, offset, ratio):
    C, c, R = disk_spec(rng, offset, ratio)
    return realized(C, n, c, R, int(rng.integers(1 << 16)))


def main(argv):
    count = int(argv[0]) if argv else 10
    ns = [int(a) for a in argv[1:]] or list(range(3, 9))
    print(f"| n | δ | " + " | ".join(f"{r:.2f}" for r in RATIOS) + " |")
    print("|---|---|" + "---|" * len(RATIOS))
    for n in ns:
        for off in OFFSETS:
            t = time.perf_counter()
            row = [cell(n, off, r, count) for r in RATIOS]
            print(f"| {n} | {off} | " + " | ".join(f"{k}/{count}" for k in row) + f" |  ({time.perf_counter() - t:.1f} s)",
                  flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
