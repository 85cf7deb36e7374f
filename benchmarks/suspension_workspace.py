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
# Earlier measurements shown before this checkout's: label -> (JSON of --json, what was measured). Made
# with `git worktree add --detach /tmp/x COMMIT` and `CSYNTH_CHECKOUT=/tmp/x python
# benchmarks/suspension_workspace.py --restarts 0 --sample 0 --power 0 --json benchmarks/FILE` (the
# "main" one with the search too, its numbers in the section's text).
BEFORES = {
    "before": ("suspension_workspace_before.json", "e823c54, the commit before the #30 work"),
    "main": ("suspension_workspace_main.json", "c25aaf2, with the disk bound, before the constructions "
             "and the polygon certificate"),
}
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
        """Distance of each point outside the (shrunk) workspace and its gradient (m, 2)."""
        if boxes is None:
            r = P - c
            dist = np.hypot(*r.T)
            grad = r / np.maximum(dist, 1e-300)[:, None]
            out = dist - (R - shrink)
            return np.maximum(out, 0.0), grad * (out > 0)[:, None]
        best, grad = np.full(len(P), np.inf), np.zeros_like(P)
        for lo, hi in boxes:
            below, above = lo - P, P - hi
            q = np.maximum(np.maximum(below, above), 0.0)
            dist = np.hypot(*q.T)
            g = np.where(above >= below, 1.0, -1.0) * q / np.maximum(dist, 1e-300)[:, None]
            take = dist < best
            best = np.where(take, dist, best)
            grad = np.where(take[:, None], g, grad)
        return best, grad * (best > 0)[:, None]

    def unpack(x):
        return x[:4 * n].reshape(n, 2, 2), np.exp(x[4 * n:])

    def parts(x):
        A, k = unpack(x)
        a, d = A[:, 0], A[:, 1] - A[:, 0]
        ln = np.hypot(*d.T)
        u = d / np.maximum(ln, 1e-300)[:, None]
        W = np.column_stack([u, a[:, 0] * u[:, 1] - a[:, 1] * u[:, 0]])
        return A, k, a, ln, u, W

    pad = np.zeros(2 * n)  # MINPACK's LM needs as many residuals as unknowns (5n)
    LKL = Li @ K @ Li.T

    def residual(x):
        A, k, a, ln, u, W = parts(x)
        V = W @ Li.T
        X = (V.T * k) @ V - LKL
        return np.concatenate([X[iu], w * outside(A.reshape(-1, 2))[0], w * np.maximum(L * (1 + 1e-7) - ln, 0.0), pad])

    def jacobian(x):
        A, k, a, ln, u, W = parts(x)
        V = W @ Li.T  # (n, 3): v_i = Li w_i
        J = np.zeros((6 + 2 * n + n + 2 * n, 5 * n))
        P = np.eye(2)[None] - u[:, :, None] * u[:, None, :]  # (n, 2, 2)
        dud = P / ln[:, None, None]  # du/d(b − a)
        for i in range(n):
            # dw/dθ for θ = a_x, a_y, b_x, b_y: (4, 3)
            du = np.concatenate([-dud[i].T, dud[i].T])  # row j: du/dθ_j
            dm = a[i, 0] * du[:, 1] - a[i, 1] * du[:, 0]
            dm[0] += u[i, 1]
            dm[1] -= u[i, 0]
            dW = np.column_stack([du, dm])
            dV = dW @ Li.T  # (4, 3)
            for j in range(4):
                M = k[i] * (np.outer(V[i], dV[j]) + np.outer(dV[j], V[i]))
                J[:6, 4 * i + j] = M[iu]
            J[:6, 4 * n + i] = (k[i] * np.outer(V[i], V[i]))[iu]
        _, g = outside(A.reshape(-1, 2))
        for p in range(2 * n):  # point p is A[p // 2, p % 2]: columns 2p, 2p + 1
            J[6 + p, 2 * p:2 * p + 2] = w * g[p]
        short = (L * (1 + 1e-7) - ln) > 0
        for i in range(n):
            if short[i]:
                J[6 + 2 * n + i, 4 * i:4 * i + 2] = w * u[i]
                J[6 + 2 * n + i, 4 * i + 2:4 * i + 4] = -w * u[i]
        return J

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
            sol = least_squares(residual, x0, jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=300)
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


def table(cells, shapes, ns, ratios, befores=()):
    """Markdown: one row per (shape, n), one column per tightness; cells 'realized/impossible/not
    found', earlier measurements' counts first, joined by arrows (``befores``: cells dicts)."""
    L = ["| workspace | n | " + " | ".join(f"t = {r:.2f}" for r in ratios) + " |",
         "| --- | ---: |" + " ---: |" * len(ratios)]
    for shape in shapes:
        for n in ns:
            row = []
            for r in ratios:
                parts = [b[shape, n, r] for b in befores if (shape, n, r) in b] + [cells[shape, n, r]]
                row.append(" → ".join("/".join(str(c[k]) for k in KINDS) for c in parts))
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


def load_cells(path):
    import json
    return {tuple(k): v for k, v in json.loads(Path(path).read_text())}


def render(cells, shapes, ns, ratios, count, restarts, sample, power, seconds, befores=()):
    """The section's Markdown (between BEGIN and END)."""
    contra, checked, found, nf, again, ok, wrong = search_summary(cells)
    L = ["## Suspensions in tight workspaces", "",
         f"Measured by `python benchmarks/suspension_workspace.py --count {count} --ns {' '.join(map(str, ns))} "
         f"--restarts {restarts} --sample {sample} --power {power} --write` ({seconds:.0f} s; "
         "`benchmarks/run.py --only suspensions` reruns it, a full run keeps the section). "
         f"{count} seeded targets per cell (`tests/population.py`: κ up to 1e2, random frames and units; cell "
         "seeds `[shape, n, 100 t]`, csynth's `seed=` drawn from them), `synthesize_parallel(K, components=n, "
         "workspace=…, seed=…)`, the default `min_spring_length` L = ℓ/4. Each workspace is about a centre `c` "
         "0.5 ℓ from the stiffness centre (random direction); its size is the tightness t times "
         "R_bound = √(L²/4 + (κ_c + δ⊥ᵀBδ⊥)/tr B), the necessary radius of a disk about `c` "
         "(`options.suspension_radius_needed`): a disk of radius t·R_bound; a square and a 3:1 box whose "
         "half-diagonal, and an L-shaped hexagon (the square less a quarter) whose farthest vertex from `c`, "
         "is t·R_bound — below t = 1 each lies inside a disk no suspension fits.", "",
         "Cells: realized / impossible / not found"
         + (", " + " → ".join(befores) + " → this checkout (the same targets and seeds; "
            + "; ".join(f"{lab}: {what}" for lab, (what, _) in befores.items()) + ")" if befores else "")
         + ". Realized: every attachment point inside, every spring at least L long, `verify`'s ε ≤ τ; "
         "impossible: `NoMechanismError` saying impossible; not found: any other `NoMechanismError`.", "",
         table(cells, shapes, ns, ratios, [b for _, b in befores.values()]), "",
         f"Independent search (`scipy.optimize.least_squares`, {restarts} seeded restarts: the 2n attachment "
         "points and n log-stiffnesses, the whitened error and hinge penalties keeping the points inside and "
         "the springs at least L long; a result counts only when judged as csynth's are):", "",
         f"- on every spec csynth called impossible: **{contra} contradictions** of {checked};",
         f"- on up to {sample} not-found specs per cell: realized {found} of {nf} (what csynth misses; the rest "
         "may be infeasible or beyond the search);",
         f"- its power, on up to {power} realized spec(s) per cell: it realized {again} of {ok}."]
    for lab, (what, b) in befores.items():
        bc, bk, bf, bn, ba, bo, _ = search_summary(b)
        if bk or bn:
            L.append(f"- the same search on {lab}'s outcomes: {bc} contradictions of {bk} impossible, realized {bf} "
                     f"of its {bn} not found, {ba} of {bo} of its realized.")
    if wrong:
        L.append(f"- csynth results judged not realized or outside: {wrong}.")
    L += ["", "Reading: a disk is decided exactly (below R_bound impossible by the bound's proof, at or above it "
          "the lines touching the circle of radius ρ realize the target: docs/definitions.md, \"Workspace "
          "certificates\"); below t = 1 every workspace here lies inside a disk below its bound, which is a "
          "certificate for boxes and polygons too. Between t = 1 and the first realized column a box or "
          "polygon has no certificate either way: those specs stay \"not found\" (the square's inscribed disk "
          "is t/√2 R_bound, the 3:1 box's t/√10 R_bound: many may be infeasible; the search realized none there "
          "unless listed below). The before column ran no search (`--restarts 0`)."]
    missed = [(k, c) for k, c in cells.items() if c["nf_found"]]
    if missed:
        L += ["", "Cells where the search realized specs csynth did not find: "
              + ", ".join(f"{k[0]} n = {k[1]} t = {k[2]:.2f} ({c['nf_found']}/{c['nf_checked']})" for k, c in missed)
              + "."]
    return "\n".join(L)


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
    ap.add_argument("--restarts", type=int, default=8)
    ap.add_argument("--sample", type=int, default=10, help="not-found specs per cell given to the search")
    ap.add_argument("--power", type=int, default=2, help="realized specs per cell given to the search")
    ap.add_argument("--json", type=Path, help="dump the cells as JSON")
    ap.add_argument("--before", nargs="*", default=list(BEFORES),
                    help="labels of BEFORES (cells measured on earlier checkouts, JSON of --json) shown first")
    ap.add_argument("--cells", type=Path, help="render these cells (JSON of --json, same arguments) instead of measuring")
    ap.add_argument("--seconds", type=float, default=0.0, help="with --cells: the time the measurement took")
    ap.add_argument("--write", action="store_true", help="write the section into BENCHMARKS.md")
    ap.add_argument("--out", type=Path, default=HERE.parent / "BENCHMARKS.md")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.cells:  # a measurement made before (--json), rendered only
        cells = load_cells(args.cells)
        t0 -= args.seconds
    else:
        cells = measure(args.count, args.ns, args.shapes, args.ratios, args.restarts, args.sample, args.power)
    print(table(cells, args.shapes, args.ns, args.ratios))
    print("contradictions %d of %d impossible; search realized %d of %d not found, %d of %d csynth realized; "
          "wrong results %d" % search_summary(cells))
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.json:
        import json
        args.json.write_text(json.dumps([[list(k), v] for k, v in cells.items()], indent=0))
    if args.write:
        befores = {lab: (BEFORES[lab][1], load_cells(HERE / BEFORES[lab][0])) for lab in args.before}
        write_section(args.out, render(cells, args.shapes, args.ns, args.ratios, args.count, args.restarts,
                                       args.sample, args.power, time.perf_counter() - t0, befores))


if __name__ == "__main__":
    main()
