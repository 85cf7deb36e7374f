"""Suspensions in tight workspaces: realized / impossible / not found per cell (workspace, n,
tightness), with an independent search run on what csynth calls impossible (contradictions) and on a
sample of what it does not find (what the sampler misses).

    python benchmarks/suspension_workspace.py [--count N] [--ns 3 5 8] [--shapes disk box1 box3 L]
        [--restarts R] [--sample S] [--write]

Workspaces, each about a centre ``c`` 0.5 ℓ from the target's stiffness centre in a random
direction, at a tightness ``t``: a disk of radius ``t · R_bound`` (``R_bound`` the necessary radius
of options.suspension_radius_needed about ``c``: √(L²/4 + (κ_c + δ⊥ᵀBδ⊥)/tr B), L = ℓ/4, the default
``min_spring_length``); a square (box1), a 3:1 box (box3) and an L-shaped hexagon (the 2 × 2
square about ``c`` less its upper right quarter), each scaled so that its farthest vertex from
``c`` lies at ``t · R_bound``: below t = 1 each lies inside an impossible disk about ``c``.
Targets from tests/population.py (κ up to 1e2, random frames and units), seeded per cell.

Outcomes through the public API (``compliance_synth.synthesize_parallel(K, components=n,
workspace=..., seed=...)``): realized (every attachment point inside, ε ≤ τ by ``verify``),
impossible (``NoMechanismError`` saying "impossible"), not found (any other ``NoMechanismError``).

The independent search (scipy ``least_squares``, ``R`` seeded restarts): the 2n attachment points
and n log-stiffnesses, the whitened error ``L⁻¹(K̂ − K)L⁻ᵀ`` (``L`` the Cholesky factor of K) and
hinge penalties for a point outside the workspace (shrunk by 1e-7 of its size) or a spring shorter
than ``L`` (1e-7 longer); a result counts when every point lies in the workspace, every spring is
at least ``L`` long and ``verify`` (the spec's exact ε, the values as found or refitted) says
realized.  Run on every spec csynth calls impossible (a realization there is a contradiction) and
on up to ``S`` not-found specs per cell.

``--write`` replaces the section between :data:`BEGIN` and :data:`END` in BENCHMARKS.md
(benchmarks/run.py keeps it, or regenerates it with ``--only suspensions``).  ``CSYNTH_CHECKOUT`` may
name another checkout ("before"): only the public API, ``behaviour.frames.normalization`` and
``geometry.workspace`` are used from it; the bound is computed here.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[0] / "tests"))
if os.environ.get("CSYNTH_CHECKOUT"):  # another checkout ("before"): ahead of the editable install's finder
    sys.meta_path[:] = [f for f in sys.meta_path if "__editable__" not in getattr(f, "__module__", "")]
    sys.path.insert(0, os.environ["CSYNTH_CHECKOUT"])
import compliance_synth as cs  # noqa: E402
from compliance_synth.behaviour.frames import normalization  # noqa: E402
from compliance_synth.errors import NoMechanismError  # noqa: E402
from compliance_synth.geometry import workspace as wsm  # noqa: E402
from compliance_synth.verification import verify  # noqa: E402
from population import compliance_with  # noqa: E402

BEGIN = "<!-- suspensions section: written by benchmarks/suspension_workspace.py --write, kept by benchmarks/run.py -->"
END = "<!-- end of the suspensions section -->"
RATIOS = (0.90, 0.97, 1.03, 1.10, 1.50, 2.00, 3.00)
SHAPES = ("disk", "box1", "box3", "L")
KINDS = ("realized", "impossible", "not found")


def radius_needed(centre, D, c_phi, c, length):
    """options.suspension_radius_needed, recomputed here (numpy) so an older checkout can be measured."""
    B = np.linalg.inv(np.asarray(D, float))
    d = np.asarray(c, float) - np.asarray(centre, float)
    p = np.array([-d[1], d[0]])
    return float(np.sqrt(0.25 * length ** 2 + (1.0 / float(c_phi) + p @ B @ p) / np.trace(B)))


def shape_of(kind, c, r):
    """(workspace, boxes) for ``kind`` about ``c`` with its farthest vertex ``r`` from ``c``; boxes
    (lo, hi) whose union is the workspace (for the search's penalty), or None for a disk."""
    c = np.asarray(c, float)
    if kind == "disk":
        return wsm.disk(c, r), None
    if kind in ("box1", "box3"):
        a = 1.0 if kind == "box1" else 3.0
        h = r * np.array([a, 1.0]) / np.hypot(a, 1.0)
        return wsm.box(c - h, c + h), [(c - h, c + h)]
    s = r / np.sqrt(2.0)  # L: the square [c − s, c + s]² less its upper right quarter
    V = c + s * np.array([[-1, -1], [1, -1], [1, 0], [0, 0], [0, 1], [-1, 1]], float)
    return wsm.polygon(V), [(c + s * np.array([-1, -1]), c + s * np.array([1, 0])),
                            (c + s * np.array([-1, -1]), c + s * np.array([0, 1]))]


def make_spec(rng, shape, ratio):
    C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2),
                              10 ** rng.uniform(-2, 2))
    K = np.linalg.inv(C)
    K = 0.5 * (K + K.T)
    nz = normalization(K, "stiffness")
    ell = float(nz.ell)
    g = rng.standard_normal(2)
    c = np.asarray(nz.centre, float) + 0.5 * ell * g / np.hypot(*g)
    L = ell / 4
    R = ratio * radius_needed(nz.centre, nz.D, nz.c_phi, c, L)
    ws, boxes = shape_of(shape, c, R)
    return {"K": K, "ws": ws, "boxes": boxes, "c": c, "R": R, "L": L, "ell": ell, "seed": int(rng.integers(1 << 16))}


def inside(spec, P, slack=1e-9):
    """Every point of P (m, 2) in the spec's workspace (relative slack of its size)."""
    tol = slack * spec["R"]
    if spec["boxes"] is None:
        return bool(np.all(np.hypot(*(P - spec["c"]).T) <= spec["R"] + tol))
    ok = np.zeros(len(P), bool)
    for lo, hi in spec["boxes"]:
        ok |= np.all((P >= lo - tol) & (P <= hi + tol), axis=1)
    return bool(ok.all())


def judged(spec, A, values):
    """Attachments A (n, 2, 2) and values realize the spec: inside, long enough, verify's ε ≤ τ."""
    if not inside(spec, A.reshape(-1, 2)):
        return False
    d = A[:, 1] - A[:, 0]
    if np.any(np.hypot(*d.T) < spec["L"] * (1 - 1e-9)):
        return False
    rows = np.hstack([A[:, 0], d / np.hypot(*d.T)[:, None]])
    att = [(a[0].tolist(), a[1].tolist()) for a in A]
    for v in (values, None):
        try:
            rep = verify("parallel", spec["K"], "stiffness", rows, values=v, attachments=att)
        except Exception:  # noqa: BLE001 - a degenerate geometry the verifier refuses is not a realization
            continue
        if rep["realized"] and float(rep["min_value"]) > 0:
            return True
    return False


def csynth_outcome(spec, n):
    try:
        r = cs.synthesize_parallel(spec["K"], components=n, workspace=spec["ws"], seed=spec["seed"])
    except NoMechanismError as exc:
        msg = str(exc)
        return "impossible" if ("impossible:" in msg or msg.startswith("impossible")
                                or "longer than any segment" in msg) else "not found"
    A = np.asarray(r.attachments, float).reshape(-1, 2, 2)
    return "realized" if judged(spec, A, np.asarray(r.stiffnesses, float)) else "wrong"


def search(spec, n, restarts, seed):
    """The independent search: True when some restart realizes the spec (judged as csynth's results)."""
    from scipy.optimize import least_squares

    K, c, R, L = spec["K"], spec["c"], spec["R"], spec["L"]
    Li = np.linalg.inv(np.linalg.cholesky(K))
    iu = np.triu_indices(3)
    shrink = 1e-7 * R
    boxes = None if spec["boxes"] is None else [(lo + shrink, hi - shrink) for lo, hi in spec["boxes"]]
    w = 10.0 / spec["ell"]

    def outside(P):
        if boxes is None:
            return np.maximum(np.hypot(*(P - c).T) - (R - shrink), 0.0)
        dist = np.full(len(P), np.inf)
        for lo, hi in boxes:
            q = np.maximum(np.maximum(lo - P, P - hi), 0.0)
            dist = np.minimum(dist, np.hypot(*q.T))
        return dist

    def unpack(x):
        return x[:4 * n].reshape(n, 2, 2), np.exp(x[4 * n:])

    def residual(x):
        A, k = unpack(x)
        d = A[:, 1] - A[:, 0]
        ln = np.hypot(*d.T)
        u = d / np.maximum(ln, 1e-300)[:, None]
        W = np.column_stack([u, A[:, 0, 0] * u[:, 1] - A[:, 0, 1] * u[:, 0]])
        Kh = (W.T * k) @ W
        X = Li @ (Kh - K) @ Li.T
        return np.concatenate([X[iu], w * outside(A.reshape(-1, 2)), w * np.maximum(L * (1 + 1e-7) - ln, 0.0), pad])

    pad = np.zeros(2 * n)  # MINPACK's LM needs as many residuals as unknowns (5n)

    rng = np.random.default_rng(seed)
    lo_bb, hi_bb = c - R, c + R
    trB = float(np.trace(np.linalg.inv(np.asarray(normalization(K, "stiffness").D, float))))
    for _ in range(restarts):
        pts = []
        while len(pts) < 2 * n:
            p = rng.uniform(lo_bb, hi_bb)
            if inside(spec, p[None], slack=-1e-6):
                pts.append(p)
        x0 = np.concatenate([np.ravel(pts), np.log(trB / n) + rng.normal(0, 0.5, n)])
        try:
            sol = least_squares(residual, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=60 * (5 * n + 1))
        except Exception:  # noqa: BLE001
            continue
        A, k = unpack(sol.x)
        if np.max(np.abs(sol.fun)) < 1e-6 and judged(spec, A, k):
            return True
    return False


def measure(count, ns, shapes, ratios, restarts, sample, power=1, log=print):
    """Per cell the csynth counts, and the independent search's contradictions / checked,
    realizations among the sampled not found, and among ``power`` specs csynth realized (the
    search's own power: how often it finds what is known to exist)."""
    cells, t0 = {}, time.perf_counter()
    for si, shape in enumerate(shapes):
        for n in ns:
            for ratio in ratios:
                rng = np.random.default_rng([si, n, int(round(100 * ratio))])
                specs = [make_spec(rng, shape, ratio) for _ in range(count)]
                got = [csynth_outcome(s, n) for s in specs]
                imp = [s for s, g in zip(specs, got) if g == "impossible"]
                nf = [s for s, g in zip(specs, got) if g == "not found"][:sample]
                ok = [s for s, g in zip(specs, got) if g == "realized"][:power]
                if restarts:
                    contra = sum(search(s, n, restarts, j) for j, s in enumerate(imp))
                    found = sum(search(s, n, restarts, j) for j, s in enumerate(nf))
                    again = sum(search(s, n, restarts, j) for j, s in enumerate(ok))
                else:
                    contra = found = again = 0
                    imp, nf, ok = [], [], []
                cells[shape, n, ratio] = {**{k: got.count(k) for k in KINDS}, "wrong": got.count("wrong"),
                                          "contra": contra, "imp_checked": len(imp),
                                          "nf_found": found, "nf_checked": len(nf),
                                          "ok_found": again, "ok_checked": len(ok)}
                c = cells[shape, n, ratio]
                log(f"{shape} n={n} t={ratio:.2f}: {c['realized']}/{c['impossible']}/{c['not found']}"
                    f" wrong {c['wrong']}; search: {contra}/{len(imp)} impossible realized, "
                    f"{found}/{len(nf)} not found realized ({time.perf_counter() - t0:.0f} s)")
    return cells


SHAPE_WORDS = {"disk": "disk, radius t·R_bound", "box1": "square, half-diagonal t·R_bound",
               "box3": "3:1 box, half-diagonal t·R_bound", "L": "L-shaped hexagon, farthest vertex t·R_bound"}


def table(cells, shapes, ns, ratios, before=None):
    """Markdown: one row per (shape, n), one column per tightness; cells 'realized/impossible/not
    found', with the before counts after an arrow when given."""
    L = ["| workspace | n | " + " | ".join(f"t = {r:.2f}" for r in ratios) + " |",
         "| --- | ---: |" + " ---: |" * len(ratios)]
    for shape in shapes:
        for n in ns:
            row = []
            for r in ratios:
                c = cells[shape, n, r]
                now = "/".join(str(c[k]) for k in KINDS)
                if before is not None and (shape, n, r) in before:
                    b = before[shape, n, r]
                    now = "/".join(str(b[k]) for k in KINDS) + " → " + now
                row.append(now)
            L.append(f"| {shape} | {n} | " + " | ".join(row) + " |")
    return "\n".join(L)


def search_summary(cells):
    contra = sum(c["contra"] for c in cells.values())
    checked = sum(c["imp_checked"] for c in cells.values())
    found = sum(c["nf_found"] for c in cells.values())
    nf = sum(c["nf_checked"] for c in cells.values())
    wrong = sum(c["wrong"] for c in cells.values())
    again = sum(c["ok_found"] for c in cells.values())
    ok = sum(c["ok_checked"] for c in cells.values())
    return contra, checked, found, nf, again, ok, wrong


def write_section(path, body):
    text = path.read_text(encoding="utf-8")
    section = f"{BEGIN}\n{body.strip()}\n{END}"
    if BEGIN in text:
        text = text[:text.index(BEGIN)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.write_text(text, encoding="utf-8")


def keep_section(old: str, new: str) -> str:
    """``new`` (a BENCHMARKS.md text) with the suspensions section of ``old`` at its end, if it has one."""
    if BEGIN not in old or BEGIN in new:
        return new
    return new.rstrip("\n") + "\n\n" + old[old.index(BEGIN):old.index(END) + len(END)] + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10)
    ap.add_argument("--ns", type=int, nargs="+", default=[3, 5, 8])
    ap.add_argument("--shapes", nargs="+", default=list(SHAPES), choices=SHAPES)
    ap.add_argument("--ratios", type=float, nargs="+", default=list(RATIOS))
    ap.add_argument("--restarts", type=int, default=6)
    ap.add_argument("--sample", type=int, default=3, help="not-found specs per cell given to the search")
    ap.add_argument("--power", type=int, default=1, help="realized specs per cell given to the search")
    ap.add_argument("--json", type=Path, help="dump the cells as JSON")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cells = measure(args.count, args.ns, args.shapes, args.ratios, args.restarts, args.sample, args.power)
    print(table(cells, args.shapes, args.ns, args.ratios))
    print("contradictions %d of %d impossible; search realized %d of %d not found, %d of %d csynth realized; "
          "wrong results %d" % search_summary(cells))
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.json:
        import json
        args.json.write_text(json.dumps([[list(k), v] for k, v in cells.items()], indent=0))


if __name__ == "__main__":
    main()
