"""Any number of components: realization rates and where the free components go.

For n = 3..8 and each kind, random targets (seeded) with k fixed components placed 0.3–3 ℓ from
the centre in random directions (springs: random directions too), synthesized with the
``spread`` and ``compact`` objectives.  Reports, per (kind, n, k): specs realized, the exit-3
reasons, the free components' distance from the centre in ℓ (median, 90th percentile, largest)
and the time per spec.  Every realized mechanism is judged by the exact ε from its numbers.

    python benchmarks/components.py [--specs 200] [--out docs/components-rates.txt]
"""
from __future__ import annotations

import argparse
import collections
import sys
import time

import numpy as np

import compliance_synth as cs
from compliance_synth.behaviour.accuracy import exact_error, tolerance
from compliance_synth.behaviour.duality import KINDS
from compliance_synth.errors import NoMechanismError
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.achieved import achieved_exact_matrix


def target(rng, kind):
    A = rng.standard_normal((3, 3))
    C = A @ A.T + 0.3 * np.eye(3)
    return C if kind == "serial" else np.linalg.inv(C)


def placed(kind, M, names, rng):
    n = normalization(M, KINDS[kind].form)
    c, ell = np.asarray(n.centre, float), float(n.ell)
    out = {}
    for nm in names:
        a = rng.uniform(0, 2 * np.pi)
        p = c + rng.uniform(0.3, 3.0) * ell * np.array([np.cos(a), np.sin(a)])
        if kind == "serial":
            out[nm] = tuple(p)
        else:
            b = rng.uniform(0, np.pi)
            out[nm] = {"point": tuple(p), "direction": (np.cos(b), np.sin(b))}
    return out, c, ell


def distance(kind, r, i, c):
    if kind == "serial":
        return float(np.hypot(*(r.positions[i] - c)))
    p, d = r.points[i], r.directions[i]
    return float(abs((p[0] - c[0]) * d[1] - (p[1] - c[1]) * d[0]))


def run(kind, n, k, objective, specs, seed):
    rng = np.random.default_rng(seed)
    names = KINDS[kind].names_of(n)
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    realized, reasons, reach, wrong = 0, collections.Counter(), [], 0
    start = time.perf_counter()
    for s in range(specs):
        M = target(rng, kind)
        fixed, c, ell = placed(kind, M, [names[i] for i in rng.choice(n, k, replace=False)], rng)
        try:
            r = synth(M, fixed=fixed, seed=s, components=n, objective=objective)
        except NoMechanismError as exc:
            reasons[str(exc).split(":")[0][:70]] += 1
            continue
        written = r.positions if kind == "serial" else np.concatenate([r.points, r.directions], axis=-1)
        form = KINDS[kind].form
        eps = exact_error(M, form, achieved_exact_matrix(KINDS[kind], written, r.values), form)
        if not (eps <= float(tolerance(M, form)) and np.all(r.values > 0)):
            wrong += 1
        realized += 1
        reach += [distance(kind, r, i, c) / ell for i in range(n) if not r.fixed[i]]
    seconds = (time.perf_counter() - start) / specs
    return realized, reasons, np.array(reach), wrong, seconds


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specs", type=int, default=200)
    ap.add_argument("--out", default=None)
    ap.add_argument("--kinds", default="serial,parallel")
    args = ap.parse_args(argv)
    lines = [f"# Realization rates with k fixed components placed 0.3–3 ℓ from the centre ({args.specs} "
             "seeded specs per row; exact ε from the returned numbers)",
             "kind      n  k  objective  realized        wrong  free distance / ℓ: median  p90     max    ms/spec  exit-3 reasons"]
    for kind in args.kinds.split(","):
        for n in range(3, 9):
            for k in sorted({0, max(0, n - 3), n - 2}):
                for objective in ("spread", "compact"):
                    ok, reasons, reach, wrong, sec = run(kind, n, k, objective, args.specs, 1000 * n + k)
                    med, p90, top = (np.percentile(reach, [50, 90, 100]) if reach.size else (np.nan,) * 3)
                    why = "; ".join(f"{v}× {r}" for r, v in reasons.most_common(2))
                    lines.append(f"{kind:9s} {n}  {k}  {objective:9s}  {ok:4d}/{args.specs:<4d} "
                                 f"{100 * ok / args.specs:6.2f} %  {wrong:3d}  {med:26.2f}  {p90:6.2f}  {top:7.1f}"
                                 f"  {1000 * sec:7.1f}  {why}")
                    print(lines[-1], flush=True)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
