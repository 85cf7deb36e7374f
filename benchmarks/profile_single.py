"""Where csynth's single-spec time goes: cProfile of single ``synthesize_serial`` calls.

    python benchmarks/profile_single.py [--calls 200] [--top 15] [--kind serial|parallel]

The specs cycle through the envelope classes of ``tests/population.py`` (seed = call index);
prints the top functions by cumulative time.  Not part of BENCHMARKS.md.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

import numpy as np  # noqa: E402

from compliance_synth import stiffness_from_compliance, synthesize_parallel, synthesize_serial  # noqa: E402
from population import CLASSES, envelope_case  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--kind", choices=("serial", "parallel"), default="serial")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(42)
    specs = []
    for i in range(args.calls):
        C, fixed = envelope_case(rng, args.kind, CLASSES[i % len(CLASSES)])
        specs.append((C if args.kind == "serial" else stiffness_from_compliance(C), fixed))
    synth = synthesize_serial if args.kind == "serial" else synthesize_parallel
    synth(*specs[0])  # warm-up outside the profile

    prof = cProfile.Profile()
    prof.enable()
    for i, (M, fixed) in enumerate(specs):
        synth(M, fixed=fixed, seed=i)
    prof.disable()
    out = io.StringIO()
    st = pstats.Stats(prof, stream=out)
    print(f"{args.calls} single synthesize_{args.kind} calls: {st.total_tt:.3f} s total "
          f"({1e3 * st.total_tt / args.calls:.2f} ms per call, profiler overhead included)")
    st.sort_stats("cumulative").print_stats(args.top)
    print(out.getvalue())


if __name__ == "__main__":
    main()
