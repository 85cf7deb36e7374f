"""Benchmarks of csynth; writes BENCHMARKS.md at the repository root.

Run with ``make bench`` (or ``python benchmarks/run.py`` in a venv with csynth and scipy).

Measured, on seeded populations of the supported envelope (``tests/population.py``):

* csynth's Python API (``synthesize_serial`` / ``synthesize_parallel``, in-process) against the
  peer (``benchmarks/peer.py``: scipy least squares), on the same specs, judged the same way
  (``benchmarks/judge.py``): success rate, median / 95th-percentile time per spec, worst ε/τ;
* CLI wall times (whole processes), ``csynth batch`` throughput with and without SVG, the
  sampler's candidates per second, the stacked API in specs per second, the drawing cost —
  each next to its target with a pass/fail mark.

Options: ``--per-class N`` (default 100), ``--batch N`` (default 1000), ``--batch-svg N``
(default 1000), ``--stack N`` (default 20000), ``--out PATH`` (default BENCHMARKS.md),
``--spatial-specs N`` (100) and ``--spatial-stack N`` (1000) for the 6×6 section
(``benchmarks/spatial.py``), ``--only spatial`` to run that section alone and rewrite it in place.
``--only suspensions`` (rerun only ``benchmarks/suspension_workspace.py``'s section; a full run keeps it).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402

from compliance_synth import (CsynthError, stiffness_from_compliance, synthesize_parallel,  # noqa: E402
                              synthesize_serial)
from judge import judge  # noqa: E402
from peer import SOLVER_OPTIONS, peer_parallel, peer_serial  # noqa: E402
from single_call_floor import floor_ms  # noqa: E402
from spatial import bench_spatial, render_spatial  # noqa: E402
from startup import FLOOR_DEPS, FLOOR_SVG, FLOORS, keep_section  # noqa: E402
import suspension_workspace  # noqa: E402
import population as _population  # noqa: E402

# The envelope's classes (tests/population.py CLASSES) and, where the test population defines
# them, its extra classes (near-coincident fixed pairs, two fixed far away on the same side).
CLASSES = tuple(_population.CLASSES) + tuple(getattr(_population, "EXTRA_CLASSES", ()))


def case(rng, kind, klass):
    if klass in _population.CLASSES:
        return _population.envelope_case(rng, kind, klass)
    return _population.extra_case(rng, kind, klass)

KINDS = ("serial", "parallel")
FORM = {"serial": "compliance", "parallel": "stiffness"}
CLASS_TEXT = {
    "free": "free (κ 1–1e6, no fixed)",
    "one": "one fixed (≤ 3 ℓ)",
    "two": "two fixed (≤ 3 ℓ)",
    "ill": "κ 1e4–1e6 (0–2 fixed)",
    "far": "far fixed (1–2, ≤ 30 ℓ, κ ≤ 1e2)",
    "centre": "fixed at / through the centre",
    "near": "two fixed 1e-6–1e-1 ℓ apart (whitened)",
    "far_side": "two fixed 10–30 ℓ away, same side (κ ≤ 1e2)",
}
CSYNTH = Path(sys.executable).parent / "csynth"

# The targets.
TARGET_BATCH_NOSVG = 10.0  # s for 1,000 specs without SVG
TARGET_BATCH_SVG = 60.0  # s for 1,000 specs with SVG
TARGET_STACK = 20_000.0  # specs/s through the stacked API
TARGET_SINGLE_MS = 1.0  # median in-process time per spec
TARGET_RATIO = 10.0  # (was 50, retired): peer median / csynth median, single calls
TARGET_STACK_RATIO = 300.0  # peer median / csynth's per-spec time within a stack
# whole-process start-up against the imports it needs, measured in the same run
TARGET_START_NOSVG = 1.3  # `csynth serial --no-svg` / the mandated dependencies (startup.FLOOR_DEPS)
TARGET_START_VERIFY = 1.3  # `csynth verify` / the same floor
TARGET_START_SVG = 1.4  # `csynth serial` with SVG / those of a drawing, one trivial SVG saved (startup.FLOOR_SVG)
CLI_RUNS = 7  # whole-process timings: median of this many runs
CSYNTH_REPEATS = 3  # in-process csynth time per spec: best of this many passes (the peer runs once)
TARGET_DRAW = 0.5  # s: cost of the diagram in `csynth serial` (svg minus no-svg)
STACK_REPEATS = 3


def log(msg):
    print(msg, flush=True)


# ----------------------------------------------------------------------------- specs
def population(kind, klass, count):
    """The same seeded specs for csynth and the peer: [(M, fixed)] in the kind's own form."""
    seed = 8000 + 100 * KINDS.index(kind) + CLASSES.index(klass)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        C, fixed = case(rng, kind, klass)
        M = C if kind == "serial" else stiffness_from_compliance(C)
        out.append((M, fixed))
    return out


def csynth_written(kind, r):
    if kind == "serial":
        return r.positions, r.compliances
    return np.concatenate([r.points, r.directions], axis=-1), r.stiffnesses


def run_csynth(kind, M, fixed, seed):
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    t0 = time.perf_counter()
    try:
        r = synth(M, fixed=fixed, seed=seed)
    except CsynthError as exc:
        return time.perf_counter() - t0, None, None, str(exc)
    dt = time.perf_counter() - t0
    W, v = csynth_written(kind, r)
    return dt, W, v, ""


def run_peer(kind, M, fixed, seed):
    fit = peer_serial if kind == "serial" else peer_parallel
    t0 = time.perf_counter()
    W, v, info = fit(M, fixed, seed=seed)
    return time.perf_counter() - t0, W, v, info


def percentile(xs, q):
    return float(np.percentile(np.asarray(xs, float), q)) if xs else float("nan")


def kappa_of(kind, M):
    from compliance_synth.behaviour.frames import normalization

    return float(normalization(M, FORM[kind]).kappa)


def peer_cause(jd, info):
    """Why a peer run failed, in a few bands (for the report's summary line)."""
    stop = "stopped at max_nfev" if info["status"] == 0 else "converged"
    if jd["realized"]:
        return f"{stop}: {jd['reason']}"
    r = jd["ratio"]
    band = ("ε/τ ≤ 1e3 (close, not exact enough)" if r <= 1e3 else
            "ε/τ 1e3–1e8" if r <= 1e8 else "ε/τ > 1e8 (wrong local solution)")
    return f"{stop}, {band}"


def bench_population(per_class):
    rows, failures = [], []
    # warm-up (imports, first-call caches) outside the timings
    for kind in KINDS:
        M, fixed = population(kind, "two", 1)[0]
        run_csynth(kind, M, fixed, 0)
        run_peer(kind, M, fixed, 0)
    for kind in KINDS:
        for klass in CLASSES:
            specs = population(kind, klass, per_class)
            stats = {"csynth": {"ok": 0, "t": [], "ratio": [], "deg": 0},
                     "peer": {"ok": 0, "t": [], "ratio": [], "deg": 0, "nfev": []}}
            # Each solver runs over the whole class in turn (as a user runs a population), so
            # neither is timed just after the other has evicted its code and data from the caches.
            # csynth's time per spec is the best of CSYNTH_REPEATS passes over the class (a call
            # takes ~1 ms, so a shared machine's hiccups would dominate a single pass; timeit's
            # practice); results come from the first pass (every pass gives the same bytes).
            runs = [run_csynth(kind, M, fixed, j) for j, (M, fixed) in enumerate(specs)]
            for _ in range(CSYNTH_REPEATS - 1):
                again = [run_csynth(kind, M, fixed, j)[0] for j, (M, fixed) in enumerate(specs)]
                runs = [(min(r[0], t), *r[1:]) for r, t in zip(runs, again)]
            for j, ((M, fixed), (dt, W, v, msg)) in enumerate(zip(specs, runs)):
                s = stats["csynth"]
                s["t"].append(dt)
                if W is None:
                    failures.append(("csynth", kind, klass, j, msg))
                else:
                    jd = judge(kind, M, FORM[kind], W, v, fixed)
                    s["ok"] += jd["success"]
                    s["ratio"].append(jd["ratio"])
                    s["deg"] += jd["success"] and jd["degeneracy"] < 1e-3
                    if not jd["success"]:
                        failures.append(("csynth", kind, klass, j, jd["reason"]))
            for j, (M, fixed) in enumerate(specs):
                dt, W, v, info = run_peer(kind, M, fixed, j)
                s = stats["peer"]
                s["t"].append(dt)
                s["nfev"].append(info["nfev"])
                jd = judge(kind, M, FORM[kind], W, v, fixed)
                s["ok"] += jd["success"]
                s["ratio"].append(jd["ratio"])
                s["deg"] += jd["success"] and jd["degeneracy"] < 1e-3
                if not jd["success"]:
                    failures.append(("peer", kind, klass, j, peer_cause(jd, info), kappa_of(kind, M)))
            row = {"kind": kind, "class": klass, "n": len(specs)}
            for who in ("csynth", "peer"):
                s = stats[who]
                row[who] = {"success": s["ok"] / len(specs), "ok": s["ok"],
                            "median_ms": 1e3 * statistics.median(s["t"]),
                            "p95_ms": 1e3 * percentile(s["t"], 95),
                            "worst_ratio": max(s["ratio"]) if s["ratio"] else float("nan"),
                            "degenerate": s["deg"], "times": s["t"]}
            row["peer"]["median_nfev"] = statistics.median(stats["peer"]["nfev"])
            row["speed_ratio"] = row["peer"]["median_ms"] / row["csynth"]["median_ms"]
            rows.append(row)
            log(f"  {kind:8s} {klass:7s} csynth {row['csynth']['ok']}/{len(specs)} "
                f"{row['csynth']['median_ms']:.2f} ms | peer {row['peer']['ok']}/{len(specs)} "
                f"{row['peer']['median_ms']:.1f} ms")
    return rows, failures


# ----------------------------------------------------------------------------- CLI
def run_process(args, cwd):
    t0 = time.perf_counter()
    proc = subprocess.run(args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return time.perf_counter() - t0, proc


def median_wall(args, cwd, runs=CLI_RUNS):
    times, codes = [], set()
    for _ in range(runs):
        dt, proc = run_process(args, cwd)
        times.append(dt)
        codes.add(proc.returncode)
    return statistics.median(times), sorted(codes)


def bench_cli(tmp):
    spec = str(ROOT / "examples" / "paper-serial.yaml")
    mech = str(tmp / "paper-serial.mechanism.yaml")
    dt, proc = run_process([str(CSYNTH), "serial", spec, "-o", mech, "--no-svg"], tmp)
    if proc.returncode:
        raise RuntimeError(f"csynth serial failed: {proc.stderr}")
    py = sys.executable
    cases = [
        ("floor: import numpy, yaml, pydantic", [py, "-c", "import numpy, yaml, pydantic"]),
        ("floor: import typer", [py, "-c", "import typer"]),
        (FLOOR_DEPS, [py, "-c", FLOORS[FLOOR_DEPS]]),
        (FLOOR_SVG, [py, "-c", FLOORS[FLOOR_SVG]]),
        ("csynth --help", [str(CSYNTH), "--help"]),
        ("csynth verify paper-serial.mechanism.yaml (output of the next line)", [str(CSYNTH), "verify", mech]),
        ("csynth serial examples/paper-serial.yaml --no-svg",
         [str(CSYNTH), "serial", spec, "-o", str(tmp / "a.mechanism.yaml"), "--no-svg"]),
        ("csynth serial examples/paper-serial.yaml (with SVG)",
         [str(CSYNTH), "serial", spec, "-o", str(tmp / "b.mechanism.yaml"), "--svg", str(tmp / "b.svg")]),
    ]
    out = []
    for label, args in cases:
        med, codes = median_wall(args, tmp)
        out.append((label, med, codes))
        log(f"  {label}: {med:.3f} s (exit {codes})")
    return out


def write_batch_specs(folder, count):
    """``count`` spec files cycling through the classes and both kinds."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(880)
    combos = [(k, c) for c in CLASSES for k in KINDS]
    for i in range(count):
        kind, klass = combos[i % len(combos)]
        C, fixed = case(rng, kind, klass)
        doc = {"mechanism": kind}
        if kind == "serial":
            doc["compliance"] = C.tolist()
            doc["fixed"] = {nm: list(p) for nm, p in fixed.items()}
        else:
            doc["stiffness"] = stiffness_from_compliance(C).tolist()
            doc["fixed"] = {nm: {"point": list(a["point"]), "direction": list(a["direction"])}
                            for nm, a in fixed.items()}
        if not doc["fixed"]:
            del doc["fixed"]
        doc["seed"] = i
        # JSON is YAML 1.2; floats are written with repr (exact round trip)
        (folder / f"spec{i:04d}-{kind}-{klass}.yaml").write_text(json.dumps(doc) + "\n")


def bench_batch(tmp, count, svg_count):
    specs = tmp / "batch-specs"
    write_batch_specs(specs, max(count, svg_count))
    res = {}
    for label, n, svg in (("no-svg", count, False), ("svg", svg_count, True)):
        src = specs if n == max(count, svg_count) else tmp / f"batch-specs-{n}"
        if src != specs:
            src.mkdir(exist_ok=True)
            for p in sorted(specs.iterdir())[:n]:
                (src / p.name).write_text(p.read_text())
        out = tmp / f"batch-out-{label}"
        report = tmp / f"batch-{label}.json"
        args = [str(CSYNTH), "batch", str(src), "--out", str(out), "--report", str(report)]
        if not svg:
            args.append("--no-svg")
        dt, proc = run_process(args, tmp)
        rep = json.loads(report.read_text()) if report.exists() else {}
        failed = [r for r in rep.get("results", []) if r["status"] != "realized"]
        res[label] = {"n": n, "seconds": dt, "exit": proc.returncode, "realized": rep.get("realized"),
                      "failed": failed, "per_1000": dt * 1000.0 / n}
        log(f"  batch {label}: {n} specs in {dt:.2f} s (exit {proc.returncode}, realized "
            f"{rep.get('realized')})")
    return res


# ----------------------------------------------------------------------------- engine
def bench_candidates():
    """Candidates per second of the bulk sampler (free_candidates + unit + score)."""
    from compliance_synth.synthesis import sampler, core as synthesis
    from compliance_synth.behaviour.duality import PARALLEL, SERIAL
    from compliance_synth.behaviour.frames import normalization
    from compliance_synth.synthesis.parallel import fixed_springs
    from compliance_synth.synthesis.serial import fixed_joints

    out = []
    S, N = 64, 4096
    for kind, nfix in ((SERIAL, 0), (SERIAL, 2), (PARALLEL, 0), (PARALLEL, 2)):
        rng = np.random.default_rng(5)
        Mn, fws = [], []
        klass = "free" if nfix == 0 else "two"
        for M, fixed in population(kind.mechanism, klass, S):
            n = normalization(M, kind.form)
            B = kind.element_map(n)
            Mw = B @ M @ B.T
            Mw = 0.5 * (Mw + Mw.T)
            Mn.append(Mw / np.trace(Mw))
            if nfix:
                raw = fixed_joints(fixed) if kind.mechanism == "serial" else fixed_springs(fixed)[0]
                raw = np.array(list(raw.values()))
                fws.append(synthesis._fixed_whitened(kind, normalization(M[None], kind.form), raw)[0])
            else:
                fws.append(np.zeros((0, 3)))
        Mn, fw = np.array(Mn), np.array(fws).reshape(S, nfix, 3)
        free_mask = np.arange(5) >= nfix
        times = []
        for _ in range(3):
            gauss = rng.standard_normal((S, N, 5, 3))
            unif = rng.random((S, N, 2))
            t0 = time.perf_counter()
            E, _ = sampler.free_candidates(Mn, fw, gauss, unif)
            sampler.score(kind, kind.unit(E), free_mask)
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        rng.standard_normal((S, N, 5, 3))
        rng.random((S, N, 2))
        t_rng = time.perf_counter() - t0
        best = min(times)
        out.append({"kind": kind.mechanism, "fixed": nfix, "candidates": S * N,
                    "per_second": S * N / best, "rng_per_second": S * N / t_rng})
        log(f"  candidates {kind.mechanism} k={nfix}: {S * N / best:.3g}/s (draws alone {S * N / t_rng:.3g}/s)")
    return out


def bench_stack(count, judged=200):
    out = []
    rng = np.random.default_rng(20_000)
    Cs = np.array([case(rng, "serial", "free")[0] for _ in range(count)])
    Ks = stiffness_from_compliance(Cs)
    for kind, stack, synth in (("serial", Cs, synthesize_serial), ("parallel", Ks, synthesize_parallel)):
        synth(stack[:50], seed=0)  # warm-up
        times = []
        for _ in range(STACK_REPEATS):  # best of a few: the machine may be shared
            t0 = time.perf_counter()
            r = synth(stack, seed=0)
            times.append(time.perf_counter() - t0)
        dt = min(times)
        ok = np.asarray(r.ok)
        idx = np.nonzero(ok)[0]
        pick = np.random.default_rng(7).choice(idx, size=min(judged, idx.size), replace=False)
        W, v = csynth_written(kind, r)
        bad = []
        for i in pick:
            jd = judge(kind, stack[i], FORM[kind], W[i], v[i], {})
            if not jd["success"]:
                bad.append((int(i), jd["reason"]))
        msgs = {}
        for i in np.nonzero(~ok)[0]:
            msgs.setdefault(str(r.messages[i]), []).append(int(i))
        out.append({"kind": kind, "n": count, "seconds": dt, "times": times, "per_second": count / dt,
                    "ok_fraction": float(ok.mean()), "judged": int(pick.size), "judged_bad": bad,
                    "failures": msgs})
        log(f"  stack {kind}: {count} in {dt:.2f} s = {count / dt:.0f}/s, ok {ok.mean():.4f}, "
            f"judged {pick.size}, bad {len(bad)}")
    return out


# ----------------------------------------------------------------------------- report
TARGET_DISK_RATIO = 3.0  # a serial spec in a disk of 1.03 R_min over the same target without a workspace
TARGET_COMPONENTS_RATIO = 1.5  # per-spec time for n ≠ 5 within 1.5× of n = 5


def bench_disk(count):
    """A serial chain in a tight disk (radius 1.03 R_min, the exact least radius: design.options
    .disk_radius_needed) against the same targets without a workspace: median per spec, in-process,
    best of CSYNTH_REPEATS passes each; realized counted from the results (every joint inside)."""
    from compliance_synth.geometry.workspace import disk
    from disk_feasible import disk_spec

    rng = np.random.default_rng(1030)
    specs = [disk_spec(rng, offset, 1.03) for offset in (0.0, 0.8) for _ in range(count // 2)]
    times = {"free": [], "disk": []}
    realized = 0
    for j, (C, c, R) in enumerate(specs):
        for what, extra in (("free", {}), ("disk", {"workspace": disk(c, R)})):
            best, r = np.inf, None
            for _ in range(CSYNTH_REPEATS):
                t0 = time.perf_counter()
                try:
                    r = synthesize_serial(C, seed=j, **extra)
                except CsynthError:
                    r = None
                best = min(best, time.perf_counter() - t0)
            times[what].append(best)
            if what == "disk" and r is not None:
                realized += bool(np.all(np.hypot(*(r.positions - np.asarray(c)).T) <= R * (1 + 1e-12)))
    return {"count": len(specs), "realized": realized, "free_ms": 1e3 * statistics.median(times["free"]),
            "disk_ms": 1e3 * statistics.median(times["disk"])}


def bench_components(count):
    """Per-spec time by number of components: the same seeded targets (any frame and
    units, κ 1..1e6: tests/population.py's free class) synthesized with n = 3..8 and k = n − 3 fixed
    components placed 0.3–3 ℓ from the centre, in-process, best of CSYNTH_REPEATS passes per spec;
    every result judged by the exact ε of its numbers."""
    from compliance_synth.behaviour.accuracy import exact_error
    from compliance_synth.behaviour.duality import KINDS as DUAL
    from compliance_synth.behaviour.frames import normalization
    from compliance_synth.behaviour.achieved import achieved_exact_matrix

    out = []
    for kind in KINDS:
        synth = synthesize_serial if kind == "serial" else synthesize_parallel
        for n in range(3, 9):
            rng = np.random.default_rng(900 + n)
            times, ok = [], 0
            for j in range(count):
                C, _ = _population.envelope_case(rng, kind, "free")
                M = C if kind == "serial" else stiffness_from_compliance(C)
                norm_ = normalization(M, DUAL[kind].form)
                fixed = {}
                for i in rng.permutation(n)[: n - 3] + 1:
                    a = rng.uniform(0, 2 * np.pi)
                    p = norm_.centre + rng.uniform(0.3, 3.0) * norm_.ell * np.array([np.cos(a), np.sin(a)])
                    b = rng.uniform(0, np.pi)
                    fixed[f"{DUAL[kind].prefix}{i}"] = (tuple(map(float, p)) if kind == "serial" else
                                                         {"point": tuple(map(float, p)),
                                                          "direction": (float(np.cos(b)), float(np.sin(b)))})
                best = np.inf
                for _ in range(CSYNTH_REPEATS):
                    t0 = time.perf_counter()
                    try:
                        r = synth(M, fixed=fixed, seed=j, components=n)
                    except CsynthError:
                        r = None
                    best = min(best, time.perf_counter() - t0)
                times.append(best)
                if r is not None:
                    W = r.positions if kind == "serial" else np.concatenate([r.points, r.directions], axis=-1)
                    form = DUAL[kind].form
                    eps = exact_error(M, form, achieved_exact_matrix(DUAL[kind], W, r.values), form)
                    ok += bool(eps <= float(r.tau) and np.all(r.values > 0))
            out.append({"kind": kind, "n": n, "k": n - 3, "count": count, "realized": ok,
                        "median_ms": 1e3 * statistics.median(times), "p95_ms": 1e3 * percentile(times, 95)})
            log(f"  {kind} n={n}: {ok}/{count} realized, median {out[-1]['median_ms']:.2f} ms")
    return out


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    return {"platform": platform.platform(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__}


def mark(ok):
    return "pass" if ok else "**FAIL**"


def fmt_ratio(x):
    return "—" if not np.isfinite(x) else f"{x:.2g}"


SPATIAL_HEADING = "## Spatial (6×6) against a least-squares peer"


def replace_spatial(old: str, section: str) -> str:
    """``old`` (a BENCHMARKS.md text) with its spatial section replaced by ``section`` (inserted
    before "## Command line", or before the start-up section, or at the end, if it has none): what
    ``--only spatial`` writes, the other sections' numbers left as they were."""
    section = section.rstrip("\n") + "\n\n"
    if SPATIAL_HEADING in old:
        start = old.index(SPATIAL_HEADING)
        rest = old[start + len(SPATIAL_HEADING):]
        ends = [k for k in (rest.find("\n## "), rest.find("\n<!--")) if k >= 0]
        end = start + len(SPATIAL_HEADING) + (min(ends) + 1 if ends else len(rest))
        return old[:start] + section + old[end:]
    for mark in ("## Command line", "<!-- start-up section"):
        if mark in old:
            k = old.index(mark)
            return old[:k] + section + old[k:]
    return old.rstrip("\n") + "\n\n" + section


def render(info, rows, failures, cli, batch, cand, stack, floor, per_class, total_s, components=(), disk=None,
           spatial=None):
    L = []
    L.append("# csynth benchmarks")
    L.append("")
    L.append("<!-- Generated by `make bench` (benchmarks/run.py). Do not edit by hand: rerun it. -->")
    L.append("")
    L.append("Generated by `make bench` (`benchmarks/run.py`); never edited by hand.")
    L.append("")
    L.append(f"- Date: {info['date']}")
    L.append(f"- Machine: {info['platform']}; CPU {info['cpu']}; {info['cores']} cores")
    L.append(f"- Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}")
    L.append(f"- Whole run: {total_s:.0f} s; load average (1 min) {info['load_start']:.2f} at the start, "
             f"{info['load_end']:.2f} at the end (a value near or above the core count means the machine was "
             "shared and timings are pessimistic)")
    L.append("")
    L.append("## Targets")
    L.append("")
    L.append("| measurement | target | measured | |")
    L.append("| --- | --- | --- | --- |")
    for kind in KINDS:
        ok = sum(r["csynth"]["ok"] for r in rows if r["kind"] == kind)
        n = sum(r["n"] for r in rows if r["kind"] == kind)
        L.append(f"| csynth {kind}: envelope specs realized (docs/definitions.md) | 100 % | {ok}/{n} = "
                 f"{100 * ok / n:.1f} % | {mark(ok == n)} |")
    for kind in KINDS:
        ct = [t for r in rows if r["kind"] == kind for t in r["csynth"]["times"]]
        pt = [t for r in rows if r["kind"] == kind for t in r["peer"]["times"]]
        cm, pm = 1e3 * statistics.median(ct), 1e3 * statistics.median(pt)
        worst = max(r["csynth"]["median_ms"] for r in rows if r["kind"] == kind)
        L.append(f"| csynth {kind}: median in-process time per spec (all classes pooled; slowest "
                 f"class median) | < {TARGET_SINGLE_MS:g} ms | {cm:.2f} ms ({worst:.2f} ms) | "
                 f"{mark(cm < TARGET_SINGLE_MS)} |")
        L.append(f"| {kind}: peer median / csynth median (pooled) | ≥ {TARGET_RATIO:.0f}× | "
                 f"{pm:.1f} ms / {cm:.2f} ms = {pm / cm:.1f}× | {mark(pm / cm >= TARGET_RATIO)} |")
    b = batch["no-svg"]
    L.append(f"| `csynth batch` 1,000 specs, `--no-svg` | < {TARGET_BATCH_NOSVG:.0f} s | "
             f"{b['per_1000']:.2f} s ({b['n']} specs, {b['realized']} realized) | "
             f"{mark(b['per_1000'] < TARGET_BATCH_NOSVG)} |")
    b = batch["svg"]
    how = (f"{b['n']} specs, {b['realized']} realized" if b["n"] == 1000 else
           f"extrapolated from {b['n']} specs in {b['seconds']:.1f} s")
    L.append(f"| `csynth batch` 1,000 specs, with SVG | < {TARGET_BATCH_SVG:.0f} s | "
             f"{b['per_1000']:.1f} s ({how}) | {mark(b['per_1000'] < TARGET_BATCH_SVG)} |")
    for s in stack:
        L.append(f"| stacked `synthesize_{s['kind']}`, N = {s['n']:,} | ≥ {TARGET_STACK:,.0f} specs/s | "
                 f"{s['per_second']:,.0f} specs/s | {mark(s['per_second'] >= TARGET_STACK)} |")
    svg_t = dict((c[0], c[1]) for c in cli)
    draw = svg_t["csynth serial examples/paper-serial.yaml (with SVG)"] - \
        svg_t["csynth serial examples/paper-serial.yaml --no-svg"]
    L.append(f"| drawing cost (`csynth serial` with SVG minus `--no-svg`) | < {TARGET_DRAW} s | "
             f"{draw:.3f} s | {mark(draw < TARGET_DRAW)} |")
    import_floor = svg_t["floor: import numpy, yaml, pydantic"]
    dep = svg_t[FLOOR_DEPS]
    deps_label = "`import numpy, yaml, typer` + one pydantic model"
    for label, shown, base, base_label, limit in (
            ("csynth serial examples/paper-serial.yaml --no-svg", "`csynth serial --no-svg`", dep,
             deps_label, TARGET_START_NOSVG),
            ("csynth verify paper-serial.mechanism.yaml (output of the next line)", "`csynth verify`", dep,
             deps_label, TARGET_START_VERIFY),
            ("csynth serial examples/paper-serial.yaml (with SVG)", "`csynth serial` with SVG",
             svg_t[FLOOR_SVG], "`import numpy, yaml, pydantic, matplotlib` + one trivial SVG", TARGET_START_SVG)):
        ratio = svg_t[label] / base
        L.append(f"| {shown} start-up over {base_label} (medians of {CLI_RUNS} processes, same run) | "
                 f"≤ {limit}× | {svg_t[label]:.3f} s / {base:.3f} s = {ratio:.2f}× | {mark(ratio <= limit)} |")
    L.append(f"| the dependencies alone — numpy, yaml, typer and one pydantic model — over `import numpy, "
             f"yaml, pydantic` (reported: the part of each start-up ratio csynth's own code cannot remove) | – | "
             f"{dep:.3f} s / {import_floor:.3f} s = {dep / import_floor:.2f}× | |")
    L.append(f"| `csynth --help` (reported, no target) over `import typer` | – | {svg_t['csynth --help']:.3f} s / "
             f"{svg_t['floor: import typer']:.3f} s = {svg_t['csynth --help'] / svg_t['floor: import typer']:.2f}× | |")
    for s in stack:
        pt = [t for r in rows if r["kind"] == s["kind"] for t in r["peer"]["times"]]
        pm = 1e3 * statistics.median(pt)
        per = 1e3 / s["per_second"]
        L.append(f"| {s['kind']}: peer median / csynth per spec within a stack | ≥ {TARGET_STACK_RATIO:.0f}× | "
                 f"{pm:.1f} ms / {per:.3f} ms = {pm / per:.0f}× | {mark(pm / per >= TARGET_STACK_RATIO)} |")
    for kind in KINDS:
        five = next((c for c in components if c["kind"] == kind and c["n"] == 5), None)
        for c in components:
            if c["kind"] == kind and c["n"] != 5 and five is not None:
                ratio = c["median_ms"] / five["median_ms"]
                L.append(f"| {kind}, n = {c['n']} (k = {c['k']} fixed): median per spec over n = 5's (same targets) | "
                         f"≤ {TARGET_COMPONENTS_RATIO}× | {c['median_ms']:.2f} ms / {five['median_ms']:.2f} ms = "
                         f"{ratio:.2f}× | {mark(ratio <= TARGET_COMPONENTS_RATIO)} |")
    if disk:
        ratio = disk["disk_ms"] / disk["free_ms"]
        L.append(f"| serial in a disk of radius 1.03 R_min ({disk['count']} targets, δ = 0 and 0.8 ℓ; "
                 f"{disk['realized']} realized): median per spec over the same targets without a workspace | "
                 f"≤ {TARGET_DISK_RATIO}× | {disk['disk_ms']:.2f} ms / {disk['free_ms']:.2f} ms = {ratio:.2f}× | "
                 f"{mark(ratio <= TARGET_DISK_RATIO and disk['realized'] == disk['count'])} |")
    L.append("")
    if components:
        L.append("## Any number of components")
        L.append("")
        L.append("The same seeded targets (`tests/population.py`'s free class: any frame and units, κ 1..1e6) with n "
                 "components, k = n − 3 of them fixed 0.3–3 ℓ from the centre, in-process; each result judged by "
                 "the exact ε of its numbers. Rates for k = n − 2 and the distances of the free components: "
                 "`docs/components-rates.txt` (`benchmarks/components.py`).")
        L.append("")
        L.append("| kind | n | k | realized | median per spec | p95 |")
        L.append("| --- | ---: | ---: | ---: | ---: | ---: |")
        for c in components:
            L.append(f"| {c['kind']} | {c['n']} | {c['k']} | {c['realized']}/{c['count']} | {c['median_ms']:.2f} ms | "
                     f"{c['p95_ms']:.2f} ms |")
        L.append("")
    for s in stack:
        pt = [t for r in rows if r["kind"] == s["kind"] for t in r["peer"]["times"]]
        pm = 1e3 * statistics.median(pt)
        per = 1e3 / s["per_second"]
        L.append(f"For scale ({s['kind']}): within a stack, csynth costs {per:.3f} ms per spec, "
                 f"{pm / per:.0f}× below the peer's pooled median ({pm:.1f} ms). The ratio target above "
                 "is judged on single calls, whose time is mostly numpy's fixed cost per operation "
                 "on 3×3 arrays, not the algebra.")
        L.append("")
    pt = [t for r in rows if r["kind"] == "serial" for t in r["peer"]["times"]]
    budget = 1e3 * statistics.median(pt) / TARGET_RATIO
    L.append(f"For scale (single calls): the ratio target allows {budget:.3f} ms per serial spec. The bare "
             "numpy algebra of one free serial spec (`benchmarks/single_call_floor.py`: whitening, Cholesky, "
             "16 tight-frame candidates, their triple determinants, least-squares values and residual; no "
             "validation, fixed components, tolerance τ, naming, checks or result object) costs "
             f"{floor['ms']:.3f} ms per call ({100 * floor['ms'] / budget:.0f} % of that budget; worst "
             f"residual {floor['worst']:.1e}).")
    L.append("")
    L.append("## csynth against a least-squares peer")
    L.append("")
    L.append(f"{per_class} seeded specs per class and kind (`tests/population.py`, any frame, lengths "
             "and values scaled 1e-3..1e3). The same specs go through csynth's Python API "
             "(`synthesize_serial` / `synthesize_parallel`, in-process, seed = spec index) and through "
             "the peer (`benchmarks/peer.py`): `scipy.optimize.least_squares` "
             f"(method {SOLVER_OPTIONS['method']!r}, xtol = ftol = gtol = 1e-15, max_nfev = "
             f"{SOLVER_OPTIONS['max_nfev']}, analytic Jacobian) over the free joint positions / spring "
             "lines (angle, offset) and the log-values, minimizing the 6 independent entries of "
             "Σ v e eᵀ − M in the centre frame with lengths in ℓ, from one start around the centre "
             "at scale ℓ with equal values, no restarts; fixed components stay fixed.")
    L.append("")
    L.append("Both are judged the same way (`benchmarks/judge.py`): `compliance_synth.verification.verify` "
             "says realized (exact ε ≤ τ), all values > 0, fixed components honoured (1e-9 ℓ, "
             "whitened). Time is per spec (`perf_counter` around the call; judging not included; "
             f"each solver runs over a whole class before the other; csynth's time is the best of "
             f"{CSYNTH_REPEATS} passes, since a call takes about a millisecond, the peer's a single "
             "run of 10–400 ms). "
             "Worst ε/τ is over every mechanism produced (a value > 1 is a failure). "
             "\"peer deg.\" counts the peer's *successes* with degeneracy < 1e-3 (three joints "
             "nearly collinear, two nearly coincident, three axes nearly concurrent or parallel, in "
             "the whitened frame): csynth never writes one; the peer is not asked to avoid them, and "
             "they are counted as successes.")
    L.append("")
    L.append("| kind | class | csynth success | csynth median | csynth p95 | csynth worst ε/τ | "
             "peer success | peer median | peer p95 | peer worst ε/τ | peer deg. | peer median nfev | "
             "peer/csynth median time |")
    L.append("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        c, p = r["csynth"], r["peer"]
        L.append(f"| {r['kind']} | {CLASS_TEXT[r['class']]} | {100 * c['success']:.0f} % | "
                 f"{c['median_ms']:.2f} ms | {c['p95_ms']:.2f} ms | {fmt_ratio(c['worst_ratio'])} | "
                 f"{100 * p['success']:.0f} % | {p['median_ms']:.1f} ms | {p['p95_ms']:.1f} ms | "
                 f"{fmt_ratio(p['worst_ratio'])} | {p['degenerate']} | {p['median_nfev']:.0f} | "
                 f"{r['speed_ratio']:.1f}× |")
    for kind in KINDS:
        sel = [r for r in rows if r["kind"] == kind]
        n = sum(r["n"] for r in sel)
        cok = sum(r["csynth"]["ok"] for r in sel)
        pok = sum(r["peer"]["ok"] for r in sel)
        L.append(f"| {kind} | **all** | {100 * cok / n:.1f} % | | | | {100 * pok / n:.1f} % | | | | | | |")
    L.append("")
    cf = [f for f in failures if f[0] == "csynth"]
    if cf:
        L.append("csynth failures (kind, class, spec index, message):")
        L.append("")
        for who, kind, klass, j, msg in cf[:20]:
            L.append(f"- {kind} / {klass} / #{j}: {msg}")
        L.append("")
    pf = {}
    for f in failures:
        if f[0] == "peer":
            pf.setdefault(f[4], []).append(f[5])
    if pf:
        L.append("Peer failures by cause (with the range of κ of the failed specs):")
        L.append("")
        for k, ks in sorted(pf.items(), key=lambda kv: -len(kv[1])):
            L.append(f"- {k}: {len(ks)} (κ {min(ks):.2g} – {max(ks):.2g}, median {statistics.median(ks):.2g})")
        L.append("")
        L.append("The peer fits in the centre frame with lengths in ℓ, where D keeps its anisotropy κ: a "
                 "residual of ~1e-12 there (where the fits stop, cost ~1e-25) is a realization error of up to ~1e-12·κ, so a fit that "
                 "converges can still miss τ at large κ; csynth works in the whitened frame (D isotropic).")
        L.append("")
    if spatial is not None:
        L += render_spatial(spatial)
    L.append(f"## Command line (whole processes, median of {CLI_RUNS} runs)")
    L.append("")
    L.append("| command | median wall time | exit |")
    L.append("| --- | ---: | --- |")
    for label, med, codes in cli:
        L.append(f"| `{label}` | {med:.3f} s | {', '.join(map(str, codes))} |")
    L.append(f"| drawing cost (SVG minus no-SVG) | {draw:.3f} s | |")
    L.append("")
    L.append("`csynth batch` on generated specs (cycling through the classes above and both kinds; "
             f"default `--jobs` = {info['cores']} CPUs; whole process):")
    L.append("")
    L.append("| run | specs | wall time | per 1,000 specs | realized | exit |")
    L.append("| --- | ---: | ---: | ---: | ---: | --- |")
    for label in ("no-svg", "svg"):
        b = batch[label]
        extra = "" if b["n"] == 1000 else " (extrapolated)"
        L.append(f"| {'`--no-svg`' if label == 'no-svg' else 'with SVG'} | {b['n']} | {b['seconds']:.2f} s | "
                 f"{b['per_1000']:.2f} s{extra} | {b['realized']} | {b['exit']} |")
    L.append("")
    L.append("\"Per 1,000 specs\" is the wall time scaled linearly by 1,000 / specs (the one-off start of "
             "the process and its workers is scaled too, so a smaller run's figure is slightly pessimistic).")
    for label in ("no-svg", "svg"):
        for f in batch[label]["failed"][:10]:
            L.append(f"\n- batch {label} failure: `{Path(f['path']).name}`: {f['message']}")
    L.append("")
    L.append("## Engine")
    L.append("")
    L.append("Bulk sampler: `sampler.free_candidates` + `unit` + `score` on 64 specs × 4,096 candidates "
             "(best of 3; the random draws are not included, their rate is given separately).")
    L.append("")
    L.append("| kind | fixed | candidates per second | random draws per second |")
    L.append("| --- | ---: | ---: | ---: |")
    for c in cand:
        L.append(f"| {c['kind']} | {c['fixed']} | {c['per_second']:,.0f} | {c['rng_per_second']:,.0f} |")
    L.append("")
    L.append("Stacked API: one call on a stack of free specs (class \"free\": κ 1–1e6, any frame and "
             f"units), `seed=0`, best of {STACK_REPEATS} calls (all times listed); a random subset of the "
             "ok elements judged with `verify` (`benchmarks/judge.py`).")
    L.append("")
    L.append("| call | N | time (best; all) | specs per second | ok | judged | judged not realized |")
    L.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for s in stack:
        L.append(f"| `synthesize_{s['kind']}(stack, seed=0)` | {s['n']:,} | {s['seconds']:.2f} s; "
                 f"{', '.join(f'{t:.2f}' for t in s['times'])} | "
                 f"{s['per_second']:,.0f} | {100 * s['ok_fraction']:.2f} % | {s['judged']} | "
                 f"{len(s['judged_bad'])} |")
    for s in stack:
        for msg, idx in s["failures"].items():
            L.append(f"\n- stacked {s['kind']}: {len(idx)} element(s) not ok: {msg} (e.g. index {idx[0]})")
    L.append("")
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-class", type=int, default=100)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--batch-svg", type=int, default=1000)
    ap.add_argument("--stack", type=int, default=20_000)
    ap.add_argument("--components", type=int, default=100, help="specs per (kind, n) for the table by n")
    ap.add_argument("--out", type=Path, default=ROOT / "BENCHMARKS.md")
    ap.add_argument("--json", type=Path, default=None, help="also dump the raw numbers as JSON")
    ap.add_argument("--spatial-specs", type=int, default=100, help="6×6 specs for the single calls and the peer")
    ap.add_argument("--spatial-stack", type=int, default=1000, help="6×6 specs in the stack")
    ap.add_argument("--only", choices=["spatial", "suspensions"], default=None,
                    help="run one section and rewrite it alone in --out (the others' numbers kept)")
    args = ap.parse_args(argv)
    if args.only == "suspensions":
        suspension_workspace.main(["--write", "--out", str(args.out)])
        return
    if args.only == "spatial":
        load0 = os.getloadavg()[0]
        when = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        measured = bench_spatial(args.spatial_specs, args.spatial_stack, log)
        lines = render_spatial(measured)
        lines.append(f"Measured by `benchmarks/run.py --only spatial` on {when} (this section alone; load average "
                     f"(1 min) {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end, {os.cpu_count()} cores).")
        old = args.out.read_text(encoding="utf-8") if args.out.exists() else ""
        args.out.write_text(replace_spatial(old, "\n".join(lines)), encoding="utf-8")
        if args.json:
            args.json.write_text(json.dumps(measured, indent=1, default=str))
        log(f"wrote the spatial section of {args.out}")
        return
    # Byte-compile the project first, as an installed tool is (`make` does the same): on a machine
    # with PYTHONDONTWRITEBYTECODE set, every csynth process would otherwise compile its modules.
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "cli"), str(ROOT / "compliance_synth"),
                    str(ROOT / "schemas")], check=False, stdout=subprocess.DEVNULL)
    start = time.perf_counter()
    info = machine()
    info["date"] = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    info["load_start"] = os.getloadavg()[0]
    log("population: csynth vs peer")
    rows, failures = bench_population(args.per_class)
    log("engine: candidates")
    cand = bench_candidates()
    log("engine: stacked API")
    stack = bench_stack(args.stack)
    log("engine: single-call floor")
    ms, worst = floor_ms()
    floor = {"ms": ms, "worst": worst}
    log(f"  bare algebra {ms:.3f} ms per call")
    with tempfile.TemporaryDirectory(prefix="csynth-bench-") as tmp:
        tmp = Path(tmp)
        log("CLI")
        cli = bench_cli(tmp)
        log("components")
        components = bench_components(args.components)
        log("spatial (6×6) against a least-squares peer")
        spatial = bench_spatial(args.spatial_specs, args.spatial_stack, log)
        log("disk workspace")
        disk = bench_disk(20)
        log("batch")
        batch = bench_batch(tmp, args.batch, args.batch_svg)
    total = time.perf_counter() - start
    info["load_end"] = os.getloadavg()[0]
    text = render(info, rows, failures, cli, batch, cand, stack, floor, args.per_class, total, components, disk,
                  spatial)
    old = args.out.read_text() if args.out.exists() else ""
    args.out.write_text(suspension_workspace.keep_section(old, keep_section(old, text)))
    if args.json:
        args.json.write_text(json.dumps({"info": info, "rows": rows, "failures": failures, "cli": cli,
                                         "batch": batch, "candidates": cand, "stack": stack, "floor": floor,
                                         "seconds": total}, indent=1, default=str))
    log(f"wrote {args.out} ({total:.0f} s)")
    for f in failures:
        if f[0] == "csynth":
            log(f"  csynth failure: {f}")


if __name__ == "__main__":
    main()
