"""Conflicts: how often a synthesized mechanism has them, and whether
``avoid_crossings: true`` removes them.

Seeded random targets per kind and number of components n, with k fixed components (0, 1 or 2;
placed 0.3–3 ℓ from the centre in random directions, with random names, so that a fixed joint
may take an inner name of the chain), synthesized with the default and with
``avoid_crossings=True``; each written mechanism (:func:`compliance_synth.design.mechanism.from_synthesis`)
is judged by the exact conflict test of :mod:`compliance_synth.design.conflicts` on its numbers; a
conflict among fixed components only (the designer's choice, which no sampler can undo) is not
counted.
Reports per (kind, n): specs, with conflicts by default, with conflicts under avoid_crossings
(the fallback's warning), exit 3, and the time per spec of each.

    python benchmarks/conflicts.py [--specs 100] [--kinds serial,parallel] [--n 3,4,5,6,7,8]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import compliance_synth as cs
from compliance_synth.design.conflicts import mechanism_conflicts
from compliance_synth.errors import NoMechanismError
from compliance_synth.design.mechanism import from_synthesis


def case(rng, kind, n):
    """A target in the kind's form and up to two fixed components (API form)."""
    A = rng.standard_normal((3, 3))
    C = A @ A.T + 0.3 * np.eye(3)
    M = C if kind == "serial" else np.linalg.inv(C)
    from compliance_synth.behaviour.duality import KINDS
    from compliance_synth.behaviour.frames import normalization

    norm = normalization(M, KINDS[kind].form)
    c, ell = np.asarray(norm.centre, float), float(norm.ell)
    k = int(rng.integers(0, 3))
    names = [f"{'J' if kind == 'serial' else 'S'}{i + 1}" for i in rng.permutation(n)[:k]]
    fixed = {}
    for nm in names:
        v = rng.standard_normal(2)
        p = c + rng.uniform(0.3, 3.0) * ell * v / np.hypot(*v)
        if kind == "serial":
            fixed[nm] = (float(p[0]), float(p[1]))
        else:
            d = rng.standard_normal(2)
            fixed[nm] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return M, fixed


def run(kind, n, specs, seed0=0):
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    rng = np.random.default_rng(1000 * n + (kind == "parallel"))
    counts = {"default": 0, "avoid": 0, "fallback": 0, "exit3": 0, "exit3_avoid": 0}
    times = {"default": 0.0, "avoid": 0.0}
    for i in range(specs):
        M, fixed = case(rng, kind, n)
        for mode in ("default", "avoid"):
            t = time.perf_counter()
            try:
                r = synth(M, fixed=fixed, seed=i, components=n, avoid_crossings=mode == "avoid")
            except NoMechanismError:
                counts["exit3" if mode == "default" else "exit3_avoid"] += 1
                continue
            finally:
                times[mode] += time.perf_counter() - t
            mech = from_synthesis(r)
            found, _, _ = mechanism_conflicts(mech)
            placed = dict(zip(mech.names, mech.fixed))
            # conflicts among fixed components only are the designer's: avoid_crossings leaves them
            counts[mode] += any(not all(placed[nm] for nm in c.components) for c in found)
            if mode == "avoid":
                counts["fallback"] += any(w.startswith("avoid_crossings:") for w in r.warnings)
    return counts, {m: times[m] / specs for m in times}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--specs", type=int, default=100)
    ap.add_argument("--kinds", default="serial,parallel")
    ap.add_argument("--n", default="3,4,5,6,7,8")
    args = ap.parse_args()
    print(f"{'kind':8} {'n':>2} {'specs':>5} {'conflicts':>9} {'avoid':>5} {'fallback':>8} {'exit3':>5} "
          f"{'exit3 avoid':>11} {'s/spec':>7} {'s/spec avoid':>12}")
    for kind in args.kinds.split(","):
        for n in map(int, args.n.split(",")):
            c, t = run(kind, n, args.specs)
            print(f"{kind:8} {n:>2} {args.specs:>5} {c['default']:>9} {c['avoid']:>5} {c['fallback']:>8} "
                  f"{c['exit3']:>5} {c['exit3_avoid']:>11} {t['default']:>7.3f} {t['avoid']:>12.3f}", flush=True)


if __name__ == "__main__":
    main()
