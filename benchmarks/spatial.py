"""Spatial (6×6) benchmark: csynth's sampler against a generic least-squares peer over six line
springs (targets: ≥ 10× per single call, ≥ 300× per spec in a stack; the peer's success rate reported).

Population: seeded trace-zero positive definite 6×6 stiffnesses, each a sum of 6..10 line springs
(values 10^±1, or 10^±2 for half of them, so that κ₆ reaches 1e3–1e4), moved up to 30 ℓ₆ from the
origin, lengths and values in units 10^±3 (``tests/spatial_cases.py``, as the spatial tests build
them): every one is line-spring realizable.

* **csynth, single call**: ``target6`` + ``synthesize6(target, "parallel", 6, seed=i)`` in-process
  (the engine's call; best of ``REPEATS`` passes over the specs, per spec).
* **csynth, stack**: one ``synthesize6_stack(K, "stiffness", "parallel", seeds)`` call on the
  whole stack (best of ``REPEATS`` calls), per spec = time / S.
* **The peer** (:func:`peer6`): ``scipy.optimize.least_squares`` (trf, xtol = ftol = gtol = 1e-15,
  max_nfev = 2000, analytic Jacobian) over six line springs' geometry — a point (3) and a direction
  (3) each — and their log-values, residuals the 21 whitened error entries (the upper triangle of
  ``L⁻¹(K̂ − K)L⁻ᵀ``, so the fit is unit- and frame-free), from starts around the centre p₀ at scale
  ℓ₆ (points N(p₀, ℓ₆²), directions uniform, equal values summing to tr K_ff); up to ``RESTARTS``
  seeded starts, stopping at the first success.
* **Success** (both, the same judge): every value > 0 and finite, and ε = ‖L⁻¹(K̂ − K)L⁻ᵀ‖₂ ≤ τ
  (docs/definitions.md), K̂ and ε recomputed in numpy from the springs' numbers.

Run alone: ``python benchmarks/spatial.py [--specs N] [--stack S]``; ``make bench`` runs it as one
section of ``benchmarks/run.py`` (``run.py --only spatial`` rewrites that section alone).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from compliance_synth.errors import CsynthError  # noqa: E402
from compliance_synth.spatial.stack6 import synthesize6_stack  # noqa: E402
from compliance_synth.spatial.synthesis6 import synthesize6  # noqa: E402
from compliance_synth.spatial.target6 import target6  # noqa: E402
from peer import SOLVER_OPTIONS  # noqa: E402
from spatial_cases import np_line, np_unit, random_rotation  # noqa: E402

__all__ = ["population6", "peer6", "bench_spatial", "render_spatial", "TARGET_SINGLE6", "TARGET_STACK6"]

TARGET_SINGLE6 = 10.0  # peer median / csynth median, single calls
TARGET_STACK6 = 300.0  # peer median / csynth per spec within a stack
RESTARTS = 3  # the peer's seeded starts at most (it stops at its first success)
REPEATS = 3  # csynth: best of this many passes (the peer runs once)
FEW_SAMPLES = 8  # the stack measured again with samples: 8 (reported, not a target)
_IU = np.triu_indices(6)  # the 21 independent entries


def _ell(K):
    C = np.linalg.inv(K)
    D = C[:3, :3] - C[:3, 3:] @ np.linalg.solve(C[3:, 3:], C[3:, :3])
    return float(np.sqrt(np.trace(D) / np.trace(C[3:, 3:])))


def line_stiffness(rng):
    """One seeded trace-zero positive definite stiffness (module docstring)."""
    n = int(rng.integers(6, 11))
    spread = 1.0 if rng.random() < 0.5 else 2.0
    W = [np_line(rng.normal(size=3), rng.normal(size=3)) for _ in range(n)]
    k = 10.0 ** rng.uniform(-spread, spread, n)
    K = sum(k[i] * np.outer(W[i], W[i]) for i in range(n))
    p = rng.normal(size=3)
    p *= 30 * _ell(K) * rng.random() / np.linalg.norm(p)
    R, P = random_rotation(rng), np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Y = np.zeros((6, 6))
    Y[:3, :3] = Y[3:, 3:] = R
    Y[3:, :3] = P @ R
    K = Y @ K @ Y.T
    s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
    d = np.array([1, 1, 1, s, s, s])
    K = a * K * d[:, None] * d[None, :]
    return 0.5 * (K + K.T)


KAPPA_MAX6 = 1e4  # the population's κ₆ at most (as the spatial tests' populations)


def population6(count, seed=6000):
    """``count`` seeded stiffnesses that csynth accepts as targets, κ₆ ≤ :data:`KAPPA_MAX6`."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        K = line_stiffness(rng)
        try:
            if not target6(K, "stiffness").kappa <= KAPPA_MAX6:
                continue
        except CsynthError:
            continue
        out.append(K)
    return np.array(out)


def np_epsilon(K, K_hat):
    """ε = ‖L⁻¹(K̂ − K)L⁻ᵀ‖₂ in numpy."""
    L = np.linalg.cholesky(K)
    X = np.linalg.solve(L, np.linalg.solve(L, K_hat - K).T)
    return float(np.linalg.norm(0.5 * (X + X.T), 2))


def judged(K, tau, points, directions, values):
    """``(success, ε)`` of six springs (module docstring: the same judge for both)."""
    points, directions, values = (np.asarray(a, float) for a in (points, directions, values))
    if not (np.all(np.isfinite(points)) and np.all(np.isfinite(directions)) and np.all(np.isfinite(values))):
        return False, np.inf
    W = np.array([np_line(d, p) for p, d in zip(points, directions)])
    K_hat = (values[:, None, None] * (W[:, :, None] * W[:, None, :])).sum(axis=0)
    eps = np_epsilon(K, K_hat)
    return bool(np.all(values > 0) and eps <= tau), eps


def peer6(K, seed=0, springs=6):
    """The peer (module docstring): ``(points (6, 3), directions (6, 3), values (6,), info)``."""
    K = np.asarray(K, float)
    tau = target6(K, "stiffness").tau
    L_inv = np.linalg.inv(np.linalg.cholesky(K))
    C = np.linalg.inv(K)
    Cww = C[3:, 3:]
    X = C[:3, 3:] @ np.linalg.inv(Cww)
    A = 0.5 * (X - X.T)
    centre = np.array([A[2, 1], A[0, 2], A[1, 0]])
    ell = _ell(K)
    total = float(np.trace(K[:3, :3]))
    rng = np.random.default_rng(seed)
    m = springs

    def unpack(x):
        g = x[:6 * m].reshape(m, 6)
        return g[:, :3], g[:, 3:], x[6 * m:]

    def screws(p, d):
        norm = np.linalg.norm(d, axis=1)
        n = d / norm[:, None]
        return np.concatenate([n, np.cross(p, n)], axis=1), n, norm

    @np.errstate(all="ignore")  # a diverging start overflows; least_squares judges it
    def fun(x):
        p, d, s = unpack(x)
        W, _, _ = screws(p, d)
        Y = W @ L_inv.T  # rows L⁻¹w
        R = (np.exp(s)[:, None, None] * (Y[:, :, None] * Y[:, None, :])).sum(axis=0) - np.eye(6)
        return R[_IU]

    @np.errstate(all="ignore")
    def jac(x):
        p, d, s = unpack(x)
        W, n, norm = screws(p, d)
        v = np.exp(s)
        Y = W @ L_inv.T
        J = np.zeros((21, x.size))
        for i in range(m):
            # dw/dp_j = [0; e_j × n]; dw/dd = [P; [p]ₓ P], P = (I − n nᵀ)/|d|
            Pn = (np.eye(3) - np.outer(n[i], n[i])) / norm[i]
            px = np.array([[0, -p[i, 2], p[i, 1]], [p[i, 2], 0, -p[i, 0]], [-p[i, 1], p[i, 0], 0]])
            nx = np.array([[0, -n[i, 2], n[i, 1]], [n[i, 2], 0, -n[i, 0]], [-n[i, 1], n[i, 0], 0]])
            dW = np.zeros((6, 6))  # columns: d w / d (p, d)
            dW[3:, :3] = -nx  # e_j × n = −n × e_j
            dW[:3, 3:] = Pn
            dW[3:, 3:] = px @ Pn
            dY = L_inv @ dW  # (6, 6)
            for c in range(6):
                G = v[i] * (np.outer(dY[:, c], Y[i]) + np.outer(Y[i], dY[:, c]))
                J[:, 6 * i + c] = G[_IU]
            J[:, 6 * m + i] = (v[i] * np.outer(Y[i], Y[i]))[_IU]
        return J

    info = {"starts": 0, "nfev": 0}
    best = None
    for _ in range(RESTARTS):
        info["starts"] += 1
        p0 = centre + ell * rng.standard_normal((m, 3))
        d0 = rng.standard_normal((m, 3))
        d0 /= np.linalg.norm(d0, axis=1)[:, None]
        x0 = np.concatenate([np.concatenate([p0, d0], axis=1).reshape(-1), np.full(m, np.log(total / m))])
        sol = least_squares(fun, x0, jac=jac, **SOLVER_OPTIONS)
        info["nfev"] += int(sol.nfev)
        p, d, s = unpack(sol.x)
        ok, eps = judged(K, tau, p, d, np.exp(s))
        if best is None or eps < best[3]:
            best = (p, d, np.exp(s), eps)
        if ok:
            break
    info["epsilon"] = best[3]
    return best[0], best[1], best[2], info


def _csynth_springs(elements):
    points = np.array([e.point for e in elements], float)
    directions = np.array([e.axis for e in elements], float)
    return points, directions, np.array([e.value for e in elements], float)


def bench_spatial(specs=100, stack=1000, log=print):
    """The measurements of the section (one run, side by side): a dict."""
    Ks = population6(max(specs, stack))
    taus = np.array([target6(K, "stiffness").tau for K in Ks])
    kappas = np.array([target6(K, "stiffness").kappa for K in Ks])
    seeds = np.arange(len(Ks))
    few = Ks[:specs]
    # csynth, single calls (best of REPEATS passes per spec)
    single = np.full(specs, np.inf)
    single_ok = np.zeros(specs, bool)
    for _ in range(REPEATS):
        for i, K in enumerate(few):
            t0 = time.perf_counter()
            try:
                design = synthesize6(target6(K, "stiffness"), "parallel", 6, seed=int(seeds[i])).designs[0]
            except CsynthError:
                design = None
            single[i] = min(single[i], time.perf_counter() - t0)
            if design is not None and all(e.kind == "line" for e in design.elements):
                single_ok[i] = judged(K, taus[i], *_csynth_springs(design.elements))[0]
    targets = [target6(K, "stiffness") for K in few]
    engine = np.full(specs, np.inf)  # synthesize6 alone, on the validated target
    for _ in range(REPEATS):
        for i, t in enumerate(targets):
            t0 = time.perf_counter()
            try:
                synthesize6(t, "parallel", 6, seed=int(seeds[i]))
            except CsynthError:
                pass
            engine[i] = min(engine[i], time.perf_counter() - t0)
    log(f"  spatial csynth single: median {1e3 * np.median(single):.2f} ms ({1e3 * np.median(engine):.2f} ms "
        f"without target6), ok {single_ok.mean():.3f}")
    # csynth, stacked
    synthesize6_stack(Ks[:20], "stiffness", "parallel", seeds[:20])  # warm-up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = synthesize6_stack(Ks[:stack], "stiffness", "parallel", seeds[:stack])
        times.append(time.perf_counter() - t0)
    stack_ok = np.zeros(stack, bool)
    for i in range(stack):
        if result.ok[i] and all(k == "line" for k in result.kinds[i]):
            stack_ok[i] = judged(Ks[i], taus[i], result.points[i], result.axes[i], result.values[i])[0]
    few_times = []  # reported beside it: the same stack with samples: 8 (a spec's own option; not the target's)
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result8 = synthesize6_stack(Ks[:stack], "stiffness", "parallel", seeds[:stack], samples=FEW_SAMPLES)
        few_times.append(time.perf_counter() - t0)
    few_ok = sum(bool(result8.ok[i]) and judged(Ks[i], taus[i], result8.points[i], result8.axes[i], result8.values[i])[0]
                 for i in range(stack))
    per_spec = min(times) / stack
    log(f"  spatial csynth stack: {stack} in {min(times):.2f} s = {1e3 * per_spec:.3f} ms per spec, "
        f"ok {stack_ok.mean():.4f}")
    # the peer, once per spec
    peer = np.zeros(specs)
    peer_ok = np.zeros(specs, bool)
    starts, nfev = [], []
    for i, K in enumerate(few):
        t0 = time.perf_counter()
        p, d, v, info = peer6(K, seed=int(seeds[i]))
        peer[i] = time.perf_counter() - t0
        peer_ok[i] = judged(K, taus[i], p, d, v)[0]
        starts.append(info["starts"])
        nfev.append(info["nfev"])
        if i % 10 == 9:
            log(f"  spatial peer: {i + 1}/{specs}, median so far {1e3 * np.median(peer[:i + 1]):.0f} ms, "
                f"ok {peer_ok[:i + 1].mean():.2f}")
    return {"specs": specs, "stack": stack, "single_s": single.tolist(), "single_ok": int(single_ok.sum()),
            "engine_s": engine.tolist(), "few_times": few_times, "few_ok": int(few_ok),
            "stack_times": times, "stack_ok": int(stack_ok.sum()), "peer_s": peer.tolist(),
            "peer_ok": int(peer_ok.sum()), "peer_starts": starts, "peer_nfev": nfev,
            "kappa_max": float(kappas[:stack].max()), "kappa_median": float(np.median(kappas[:stack])),
            "single_stack_equal": _agree(few, seeds, result)}


def _agree(few, seeds, result):
    """How many of the first specs' stacked designs equal their single calls' bit for bit."""
    same = 0
    for i, K in enumerate(few):
        try:
            design = synthesize6(target6(K, "stiffness"), "parallel", 6, seed=int(seeds[i])).designs[0]
        except CsynthError:
            same += int(not result.ok[i])
            continue
        same += int(bool(result.ok[i]) and result.elements(i) == design.elements
                    and result.epsilon[i] == design.epsilon)
    return same


def _mark(ok):
    return "met" if ok else "**not met**"


def render_spatial(m):
    """The section "Spatial (6×6) against a least-squares peer" (Markdown lines)."""
    cm = 1e3 * statistics.median(m["single_s"])
    pm = 1e3 * statistics.median(m["peer_s"])
    per = 1e3 * min(m["stack_times"]) / m["stack"]
    n, S = m["specs"], m["stack"]
    L = ["## Spatial (6×6) against a least-squares peer", ""]
    L.append(f"`benchmarks/spatial.py`, in the same run: {n} seeded trace-zero positive definite 6×6 stiffnesses "
             "(sums of 6..10 line springs, values 10^±1 or 10^±2, moved up to 30 ℓ₆ out, units 10^±3; κ₆ up to "
             f"{m['kappa_max']:.2g}, median {m['kappa_median']:.2g}), six line springs each. csynth: "
             "`target6` + `synthesize6(target, \"parallel\", 6, seed=i)` per call (in-process, best of "
             f"{REPEATS} passes), and one `synthesize6_stack` call on the first {S:,} specs (best of {REPEATS} calls). "
             "The peer: `scipy.optimize.least_squares` (method 'trf', xtol = ftol = gtol = 1e-15, max_nfev = "
             f"{SOLVER_OPTIONS['max_nfev']}, analytic Jacobian) over each spring's point (3), direction (3) and "
             "log-value, residuals the 21 whitened error entries (upper triangle of L⁻¹(K̂ − K)L⁻ᵀ), from starts "
             f"around the centre at scale ℓ₆ with equal values, up to {RESTARTS} seeded starts (stopping at the first "
             "success). Success, for both: every value > 0 and ε ≤ τ, recomputed in numpy from the springs' numbers.")
    L.append("")
    L.append("| measurement | target | measured | |")
    L.append("| --- | --- | --- | --- |")
    L.append(f"| peer median / csynth median per single call | ≥ {TARGET_SINGLE6:.0f}× | {pm:.1f} ms / {cm:.2f} ms = "
             f"{pm / cm:.1f}× | {_mark(pm / cm >= TARGET_SINGLE6)} |")
    L.append(f"| peer median per call / csynth per spec in a stack of {S:,} | ≥ {TARGET_STACK6:.0f}× | {pm:.1f} ms / "
             f"{per:.3f} ms = {pm / per:.0f}× | {_mark(pm / per >= TARGET_STACK6)} |")
    few = 1e3 * min(m["few_times"]) / S
    L.append(f"| (reported) the same, both with `samples: {FEW_SAMPLES}` instead of 64: peer median / csynth per spec "
             f"in the stack | – | {pm:.1f} ms / {few:.3f} ms = {pm / few:.0f}× ({m['few_ok']}/{S} realized) | |")
    L.append(f"| csynth success, single calls | – | {m['single_ok']}/{n} = {100 * m['single_ok'] / n:.1f} % | |")
    L.append(f"| csynth success, stack | – | {m['stack_ok']}/{S} = {100 * m['stack_ok'] / S:.1f} % | |")
    L.append(f"| peer success (up to {RESTARTS} starts) | – | {m['peer_ok']}/{n} = {100 * m['peer_ok'] / n:.1f} % | |")
    L.append(f"| stacked designs equal to the single calls' bit for bit (first {n}) | all | {m['single_stack_equal']}/{n} "
             f"| {_mark(m['single_stack_equal'] == n)} |")
    L.append("")
    peer_p95 = 1e3 * float(np.percentile(m["peer_s"], 95))
    L.append(f"Peer: median {pm:.1f} ms, p95 {peer_p95:.1f} ms per call, median {statistics.median(m['peer_nfev']):.0f} "
             f"function evaluations, {sum(s > 1 for s in m['peer_starts'])} of {n} specs needed more than one start. "
             f"csynth single call: median {cm:.2f} ms, p95 {1e3 * float(np.percentile(m['single_s'], 95)):.2f} ms "
             f"(`synthesize6` alone on the validated target: median {1e3 * statistics.median(m['engine_s']):.2f} ms); "
             f"stack: {', '.join(f'{t:.2f}' for t in m['stack_times'])} s for {S:,} specs.")
    L.append("")
    return L


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specs", type=int, default=100)
    ap.add_argument("--stack", type=int, default=1000)
    args = ap.parse_args(argv)
    print("\n".join(render_spatial(bench_spatial(args.specs, args.stack))))


if __name__ == "__main__":
    main()
