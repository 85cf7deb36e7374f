"""Measure where synthesis stops being reliable as the intrinsic condition number κ grows.

Not a test: a measurement that decides the documented ``KAPPA_LIMIT`` (README, "Numerical
limits").  For κ = 1e6, 1e7, …, 1e14 and frames whose origin lies 0, 5 and 30 ℓ from the
compliance centre, it writes ~100 seeded specs per cell (serial specs as a compliance, parallel
specs as a stiffness; random rotation, lengths scaled 10^U(-3,3), values 10^U(-3,3), no fixed
components), runs each through the same pipeline as ``csynth serial|parallel``
(``cli.pipeline.synthesize_spec``) with ``compliance_synth.tolerances.KAPPA_LIMIT`` raised for the
run, and re-verifies every written mechanism independently from its text
(``compliance_synth.verification.verify``: ε ≤ τ and every value > 0).

Columns:
  realized   written and independently verified
  τ≤1e-6     realized with a tolerance of at most 1e-6 (the spec's own floats pin the behaviour
             to 6 digits or better; a "realized" with τ = 0.3 promises little)
  exit 3     refused as "no admissible mechanism" (including the pipeline's own
             "internal check failed" gate, counted separately as `gate`)
  exit 2     refused as invalid (e.g. "not positive definite") -- never expected below the limit;
  (PD)       of those, specs whose floats are exactly positive definite (checked in rationals)
  WRONG      written although the written file does not verify (a defect at any κ)
  τ med      median tolerance τ = max(1e-9, 100·u·γ) of the cell (how much "realized" means)
  ε max      largest ε among the realized ones

Usage:  python benchmarks/kappa_limit.py [--n 100] [--kinds serial,parallel]
        [--exponents 6-14] [--distances 0,5,30]
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import compliance_synth.tolerances as tolerances  # noqa: E402
from compliance_synth.cli.pipeline import synthesize_spec  # noqa: E402
from compliance_synth.behaviour.frames import normalization  # noqa: E402
from compliance_synth.verification import verify  # noqa: E402
from compliance_synth.schemas.mechanism import validate_mechanism  # noqa: E402
from compliance_synth.schemas.yaml_loader import load_yaml_bytes  # noqa: E402
from compliance_synth.schemas.yaml_writer import dump_yaml  # noqa: E402


def behaviour(rng, kind, kappa, distance, parallel_form="stiffness"):
    """(matrix, form): a behaviour with intrinsic condition number ``kappa`` whose centre lies
    ``distance`` ℓ from the frame origin, in random units, built exactly in its own form
    (a stiffness is not obtained by inverting a compliance)."""
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    lam = np.array([1.0, 1.0 / kappa])
    c_phi = rng.uniform(0.5, 2.0)
    ell = np.sqrt(lam.sum() / c_phi)
    u = rng.normal(size=2)
    cx, cy = u / np.linalg.norm(u) * distance * ell
    T = np.array([[1, 0, cy], [0, 1, -cx], [0, 0, 1.0]])  # twists: centre frame -> given frame
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    if kind == "serial" or parallel_form == "compliance":
        C0 = np.zeros((3, 3))
        C0[:2, :2] = R @ np.diag(lam) @ R.T
        C0[2, 2] = c_phi
        S = np.diag([s, s, 1.0])
        M = a * S @ (T @ C0 @ T.T) @ S
        form = "compliance"
    else:
        K0 = np.zeros((3, 3))
        K0[:2, :2] = R @ np.diag(1.0 / lam) @ R.T
        K0[2, 2] = 1.0 / c_phi
        Ti = np.array([[1, 0, -cy], [0, 1, cx], [0, 0, 1.0]])
        Sk = np.diag([1.0, 1.0, s])
        M = a * Sk @ (Ti.T @ K0 @ Ti) @ Sk
        form = "stiffness"
    M = 0.5 * (M + M.T)
    return M, form


def exactly_positive_definite(M):
    """Leading principal minors of the float matrix, in exact rational arithmetic."""
    from fractions import Fraction

    q = [[Fraction(float(x)) for x in row] for row in M]
    (a, b, c), (d, e, f), (g, h, i) = q
    return a > 0 and a * e - b * d > 0 and a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0


def run_cell(kind, kappa, distance, n, folder, stats_seed, parallel_form):
    counts = dict(realized=0, exit3=0, gate=0, exit2=0, exit2pd=0, wrong=0, internal=0, sharp=0)
    taus, eps_ok, messages = [], [], {}
    t0 = time.perf_counter()
    for i in range(n):
        rng = np.random.default_rng([stats_seed, int(round(np.log10(kappa) * 10)), int(distance), i])
        M, form = behaviour(rng, kind, kappa, distance, parallel_form)
        spec = folder / f"{kind}-{i}.yaml"
        spec.write_text(dump_yaml({"mechanism": kind, form: M.tolist(), "seed": i}))
        out = synthesize_spec(spec, kind, svg=False)
        if out.exit_code == 0:
            mech = validate_mechanism(load_yaml_bytes(out.mechanism_text.encode()), str(spec))
            rep = verify(kind, mech.target.matrix, mech.target.form, mech.geometry, mech.values)
            taus.append(rep["tolerance"])
            if rep["realized"] and np.all(mech.values > 0):
                counts["realized"] += 1
                counts["sharp"] += rep["tolerance"] <= 1e-6
                eps_ok.append(rep["epsilon"])
            else:
                counts["wrong"] += 1
                key = f"WRONG: ε = {rep['epsilon']:.2e} τ = {rep['tolerance']:.2e} min value {np.min(mech.values):.2e}"
                messages[key] = messages.get(key, 0) + 1
        else:
            msg = out.message.split(": ", 1)[-1]
            if "internal error" in out.message:
                counts["internal"] += 1
            elif out.exit_code == 3:
                counts["exit3"] += 1
                if "internal check failed" in out.message:
                    counts["gate"] += 1
            else:
                counts["exit2"] += 1
                counts["exit2pd"] += exactly_positive_definite(M)
            key = " ".join(msg.split()[:6])
            messages[key] = messages.get(key, 0) + 1
    dt = time.perf_counter() - t0
    return counts, taus, eps_ok, messages, dt


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", type=int, default=100, help="specs per cell and kind")
    p.add_argument("--kinds", default="serial,parallel")
    p.add_argument("--exponents", default="6-14", help="κ = 10^e for e in this range (a-b)")
    p.add_argument("--distances", default="0,5,30", help="origin-to-centre distances in ℓ")
    p.add_argument("--seed", type=int, default=2019)
    p.add_argument("--parallel-form", choices=("stiffness", "compliance"), default="stiffness",
                   help="matrix form of the parallel specs (serial specs are compliances)")
    p.add_argument("--messages", action="store_true", help="print the refusal reasons per cell")
    args = p.parse_args(argv)
    lo, hi = (int(x) for x in args.exponents.split("-"))
    kinds = args.kinds.split(",")
    distances = [float(d) for d in args.distances.split(",")]

    saved = tolerances.KAPPA_LIMIT
    # Raise the limit wherever it is read (tolerances, and any module that imported the name).
    patched = [m for m in list(sys.modules.values())
               if m is not None and getattr(m, "__name__", "").startswith("compliance_synth")
               and isinstance(getattr(m, "KAPPA_LIMIT", None), float)]
    for m in patched:
        m.KAPPA_LIMIT = float("inf")  # measure beyond the documented limit
    np.seterr(all="ignore")
    import warnings

    warnings.simplefilter("ignore")
    rows = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            header = (f"{'kind':8s} {'κ':>6s} {'d/ℓ':>4s} {'n':>4s} {'realized':>9s} {'τ≤1e-6':>7s} "
                      f"{'exit 3':>7s} {'(gate)':>6s} {'exit 2':>6s} {'(PD)':>5s} {'WRONG':>6s} "
                      f"{'internal':>8s} {'τ med':>9s} {'ε max':>9s} {'s/spec':>7s}")
            print(f"KAPPA_LIMIT raised from {saved:.0e} for the measurement; n = {args.n} per row; "
                  f"parallel specs given as {args.parallel_form}")
            print(header)
            print("-" * len(header))
            for kind in kinds:
                for e in range(lo, hi + 1):
                    for d in distances:
                        c, taus, eps_ok, msgs, dt = run_cell(kind, 10.0 ** e, d, args.n, folder, args.seed,
                                                                    args.parallel_form)
                        tau_med = f"{np.median(taus):.1e}" if taus else "-"
                        eps_max = f"{max(eps_ok):.1e}" if eps_ok else "-"
                        line = (f"{kind:8s} {'1e%d' % e:>6s} {d:4.0f} {args.n:4d} "
                                f"{100 * c['realized'] / args.n:8.0f}% {100 * c['sharp'] / args.n:6.0f}% "
                                f"{100 * c['exit3'] / args.n:6.0f}% "
                                f"{c['gate']:6d} {c['exit2']:6d} {c['exit2pd']:5d} {c['wrong']:6d} "
                                f"{c['internal']:8d} {tau_med:>9s} {eps_max:>9s} {dt / args.n:7.3f}")
                        print(line, flush=True)
                        if args.messages and msgs:
                            for k, v in msgs.items():
                                print(f"{'':10s}{v}× {k}")
                        rows.append((kind, e, d, c))
    finally:
        for m in patched:
            m.KAPPA_LIMIT = saved
    wrong = sum(r[3]["wrong"] for r in rows)
    print(f"\nwrongly written mechanisms in total: {wrong}")
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())
