"""The same bits on every machine: run one seeded population through ``csynth batch`` under
several OpenBLAS kernels and compare every output byte for byte.

Not a test (OPENBLAS_CORETYPE is never set in tests or CI): a measurement for the README and the
issue notes.  It writes ``--per-class`` seeded specs per envelope class and kind (every class of
``tests/population.py``, random frame and units), plus the shipped examples, into a folder; runs
``csynth batch`` (with SVG) once per kernel, each in a fresh process with ``OPENBLAS_CORETYPE``
set (the default kernel first); and counts the mechanism files, SVGs and report entries that are
byte-identical to the default kernel's.  Report entries are compared without their timing fields.

Usage:  python benchmarks/portability.py [--per-class 17] [--kernels Prescott,Sandybridge,Haswell]
        [--work DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from population import CLASSES, envelope_case  # noqa: E402


def _yaml_matrix(M):
    return "\n".join(f"  - [{', '.join(repr(float(x)) for x in row)}]" for row in M)


def write_population(folder: Path, per_class: int) -> int:
    rng = np.random.default_rng(2026)
    count = 0
    for kind in ("serial", "parallel"):
        for klass in CLASSES:
            for i in range(per_class):
                C, fixed = envelope_case(rng, kind, klass)
                form = "compliance" if (kind == "serial") == (i % 2 == 0) else "stiffness"
                M = C if form == "compliance" else np.linalg.inv(C)  # the other form: as users give it
                lines = [f"mechanism: {kind}", f"{form}:", _yaml_matrix(M), f"seed: {i}"]
                if fixed:
                    lines.append("fixed:")
                    for name, value in fixed.items():
                        if kind == "serial":
                            lines.append(f"  {name}: [{value[0]!r}, {value[1]!r}]")
                        else:
                            p, d = value["point"], value["direction"]
                            lines.append(f"  {name}: {{point: [{p[0]!r}, {p[1]!r}], direction: [{d[0]!r}, {d[1]!r}]}}")
                (folder / f"{kind}-{klass}-{i:03d}.yaml").write_text("\n".join(lines) + "\n")
                count += 1
    for example in sorted((ROOT / "examples").glob("*.yaml")):
        shutil.copy(example, folder / f"example-{example.name}")
        count += 1
    return count


def run(specs: Path, out: Path, kernel: str | None) -> int:
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    if kernel:
        env["OPENBLAS_CORETYPE"] = kernel
    csynth = Path(sys.executable).parent / "csynth"
    proc = subprocess.run([str(csynth), "batch", str(specs), "--out", str(out), "--report",
                           str(out.parent / f"{out.name}.json")], env=env, capture_output=True, text=True)
    return proc.returncode


def _report_entries(path: Path):
    """Report entries by spec, without timing and with the output folder's name taken out."""
    out = str(path.with_suffix(""))
    report = json.loads(path.read_text().replace(out, "OUT"))
    return {r["path"]: {k: v for k, v in r.items() if k != "seconds"} for r in report["results"]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-class", type=int, default=17)
    parser.add_argument("--kernels", default="Prescott,Sandybridge,Haswell")
    parser.add_argument("--work", type=Path, default=None)
    args = parser.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="csynth-portability-"))
    specs = work / "specs"
    specs.mkdir(parents=True, exist_ok=True)
    n = write_population(specs, args.per_class)
    kernels = [None] + [k for k in args.kernels.split(",") if k]
    codes = {}
    for kernel in kernels:
        codes[kernel or "default"] = run(specs, work / (kernel or "default"), kernel)
    base = work / "default"
    base_files = sorted(p.relative_to(base) for p in base.rglob("*") if p.is_file())
    base_report = _report_entries(work / "default.json")
    print(f"{n} specs ({args.per_class} per class and kind over {len(CLASSES)} classes, plus the examples); "
          f"default kernel wrote {len(base_files)} files; exit codes {codes}")
    realized = sum(r["status"] == "realized" for r in base_report.values())
    print(f"default kernel: {realized} of {len(base_report)} specs realized")
    failures = 0
    for kernel in kernels[1:]:
        other = work / kernel
        files = sorted(p.relative_to(other) for p in other.rglob("*") if p.is_file())
        same = [f for f in base_files if (other / f).is_file() and (other / f).read_bytes() == (base / f).read_bytes()]
        mech = [f for f in base_files if f.suffix == ".yaml"]
        svg = [f for f in base_files if f.suffix == ".svg"]
        report = _report_entries(work / f"{kernel}.json")
        same_report = sum(report.get(k) == v for k, v in base_report.items())
        print(f"OPENBLAS_CORETYPE={kernel}: mechanism files {sum(f in same for f in mech)}/{len(mech)} identical, "
              f"SVGs {sum(f in same for f in svg)}/{len(svg)}, report entries {same_report}/{len(base_report)}, "
              f"extra files {len(set(files) - set(base_files))}")
        failures += (len(same) != len(base_files)) + (same_report != len(base_report)) + (files != base_files)
    print(f"work folder: {work}")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
