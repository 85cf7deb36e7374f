"""verify points at the culprit: one component of a realized mechanism displaced.

Seeded populations: random targets (compliance for serial, stiffness for parallel, random units
of length ×10^U(−2,2)), and targets across the supported envelope (κ up to 1e6, centres up to
30 ℓ from the origin, lengths and values ×10^U(−3,3)); n = 3..8 components in turn, synthesized by ``synthesize_serial`` /
``synthesize_parallel`` and written by ``write_mechanism`` (units mm and N).  One component,
chosen at random, is then displaced by d = 10^U(−3,−1) ℓ: a joint in a random direction, a spring
across its axis (its point and both attachments shifted along the axis's normal by ±d), and in a
third run a spring's axis turned about its written point by ±d/ℓ radians.  Per case:

* ``first`` — ``verify`` names that component first (``suspects[0].name``), with ``kind``
  position / axis;
* ``displacement`` — its reported displacement equals the one applied to within 1e-6 of d (a
  turn: the reported rotation within 1e-6 of the one applied, the shift at the point below 1e-6 d);
* ``refit`` — ``refit_mechanism(file, name)`` (``csynth verify --refit NAME``) gives a file that
  realizes its target again (verified from its text).

    python benchmarks/culprit.py [--cases 500] [--seed 0] [--population random|envelope|both]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import compliance_synth as cs
from compliance_synth.errors import CsynthError
from compliance_synth.behaviour.frames import normalization
from compliance_synth.service.refit import refit_mechanism
from compliance_synth.service.verify import verify_mechanism
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml


def envelope_target(rng, kind):
    """A behaviour across the supported envelope (docs/definitions.md): κ = 10^U(0,6), centre
    0–3 ℓ from the frame's origin (0–30 ℓ when κ ≤ 1e2), lengths and values ×10^U(−3,3)
    (``tests/population.py``)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
    from population import compliance_with, stiffness_with

    kappa = 10 ** rng.uniform(0, 6)
    reach = rng.uniform(0, 30) if kappa <= 1e2 else rng.uniform(0, 3)
    s, a = 10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3)
    return (compliance_with if kind == "serial" else stiffness_with)(rng, kappa, reach, s, a)[0]


def target(rng, kind, population="random"):
    """A random behaviour in random length units: compliance (serial) or stiffness (parallel)."""
    if population == "envelope":
        return envelope_target(rng, kind)
    A = rng.standard_normal((3, 3))
    C = A @ A.T + 0.3 * np.eye(3)
    s = 10 ** rng.uniform(-2, 2)
    S = np.diag([s, s, 1.0])
    C = S @ C @ S
    C = 0.5 * (C + C.T)
    if kind == "serial":
        return C
    K = np.linalg.inv(C)
    return 0.5 * (K + K.T)


def realized_file(kind, n, seed, folder, population="random"):
    """A realized mechanism file of ``n`` components for seed ``seed``, or None (no mechanism)."""
    rng = np.random.default_rng(seed)
    M = target(rng, kind, population)
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    try:
        result = synth(M, seed=seed, components=n)
    except CsynthError:
        return None, rng
    path = Path(folder) / f"{kind}-{n}-{seed}.mechanism.yaml"
    cs.write_mechanism(result, path, units={"length": "mm", "force": "N"})
    return path, rng


def displace(path, rng, out, turn=False):
    """Displace one component of the file at ``path`` by 10^U(−3,−1) ℓ; write ``out``.  ``turn``
    (springs): turn its axis instead, about its written point, by d/ℓ radians (points at ℓ from
    there move by d).  Returns ``(name, applied displacement [dx, dy] or turn in degrees, d over ℓ)``."""
    doc = load_yaml_bytes(Path(path).read_bytes())
    kind = doc["mechanism"]
    form = "compliance" if kind == "serial" else "stiffness"
    ell = float(normalization(np.array(doc["target"][form], float), form).ell)
    items = doc["joints"] if kind == "serial" else doc["springs"]
    j = int(rng.integers(len(items)))
    frac = 10 ** rng.uniform(-3, -1)
    d = frac * ell
    if kind == "serial":
        a = rng.uniform(0, 2 * np.pi)
        delta = d * np.array([np.cos(a), np.sin(a)])
        items[j]["position"] = [float(x) for x in np.array(items[j]["position"]) + delta]
    elif turn:
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        c, sn = np.cos(sign * frac), np.sin(sign * frac)
        R = np.array([[c, -sn], [sn, c]])
        p = np.array(items[j]["point"], float)
        items[j]["direction"] = [float(x) for x in R @ np.array(items[j]["direction"], float)]
        if items[j].get("attachments"):
            items[j]["attachments"] = [[float(x) for x in p + R @ (np.array(a) - p)] for a in items[j]["attachments"]]
        delta = np.degrees(sign * frac)
    else:
        u = np.array(items[j]["direction"], float)
        u = u / np.hypot(*u)
        delta = d * (1.0 if rng.uniform() < 0.5 else -1.0) * np.array([-u[1], u[0]])
        items[j]["point"] = [float(x) for x in np.array(items[j]["point"]) + delta]
        if items[j].get("attachments"):
            items[j]["attachments"] = [[float(x) for x in np.array(p) + delta] for p in items[j]["attachments"]]
    Path(out).write_text(dump_yaml(doc), encoding="utf-8")
    return items[j]["name"], delta, frac


def case(kind, n, seed, folder, turn=False, population="random"):
    """One case: ``None`` when no realized mechanism was synthesized, else a dict of outcomes."""
    path, rng = realized_file(kind, n, seed, folder, population)
    if path is None:
        return None
    moved = Path(folder) / f"{kind}-{n}-{seed}.moved.yaml"
    name, delta, frac = displace(path, rng, moved, turn)
    report = verify_mechanism(moved)
    top = (report.get("suspects") or [None])[0]
    first = bool(top is not None and top["name"] == name and top["kind"] in ("position", "axis"))
    if turn:  # the turn reported, the written point on the realizing axis
        close = bool(first and abs(top["rotation"] - delta) <= 1e-6 * abs(delta)
                     and top["distance_ell"] <= 1e-6 * frac)
    else:
        close = bool(first and np.hypot(*(np.array(top["displacement"]) - delta)) <= 1e-6 * np.hypot(*delta))
    try:
        text, _, _ = refit_mechanism(moved, name)
        refit_path = Path(folder) / f"{kind}-{n}-{seed}.refit.yaml"
        refit_path.write_text(text, encoding="utf-8")
        refit = bool(verify_mechanism(load_mechanism(refit_path))["realized"])
    except CsynthError:
        refit = False
    return {"kind": kind, "n": n, "seed": seed, "name": name, "frac": frac, "still_realized": report["realized"],
            "first": first, "displacement": close, "refit": refit,
            "top": None if top is None else (top["name"], top["kind"], top["epsilon_after"])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=500, help="cases per kind")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--population", choices=("random", "envelope", "both"), default="both",
                    help="random: A Aᵀ + 0.3 I in random length units; envelope: across the supported envelope")
    args = ap.parse_args(argv)
    print(f"# {args.cases} cases per kind and population, n = 3..8 in turn, displacement 1e-3..1e-1 ℓ "
          "(log-uniform); benchmarks/culprit.py")
    print("| population | kind | n | cases | named first | displacement right | refit realizes | s/case |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |")
    misses = []
    populations = ("random", "envelope") if args.population == "both" else (args.population,)
    runs = [(pop, kind, turn) for pop in populations
            for kind, turn in (("serial", False), ("parallel", False), ("parallel", True))]
    with tempfile.TemporaryDirectory() as folder:
        for population, kind, turn in runs:
            rows = {}
            start = time.perf_counter()
            seed, done = args.seed, 0
            label = f"{population} | {kind}" + (" (axis turned)" if turn else "")
            while done < args.cases:
                n = 3 + done % 6
                out = case(kind, n, seed, folder, turn, population)
                seed += 1
                if out is None or out["still_realized"]:
                    continue
                done += 1
                rows.setdefault(n, []).append(out)
                if not (out["first"] and out["displacement"] and out["refit"]):
                    misses.append(out)
            seconds = (time.perf_counter() - start) / max(done, 1)
            every = [o for n in sorted(rows) for o in rows[n]]
            for n in [*sorted(rows), "all"]:
                sel = every if n == "all" else rows[n]
                k = len(sel)
                print(f"| {label} | {n} | {k} | {sum(o['first'] for o in sel) / k:.1%} | "
                      f"{sum(o['displacement'] for o in sel) / k:.1%} | {sum(o['refit'] for o in sel) / k:.1%} | "
                      + (f"{seconds:.3f} |" if n == "all" else "|"))
    for o in misses[:20]:
        print(f"miss: {o}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
