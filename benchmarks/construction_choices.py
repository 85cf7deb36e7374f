"""Random explicit construction choices through the whole pipeline: realized, exit 3, or exit 2.

Not a test (the suite runs a small sample, ``tests/test_numerics_robust.py``): a measurement for
the issue notes.  Draws ``--n`` random choices over every role of the paper's construction
(serial ``l12``, ``l34``, ``l23``, ``l14``, ``J5``; parallel ``T12``, ``T34``, ``T23``, ``l5``,
``T14``), one to five at a time, with and without fixed components, writes each as a spec and
runs it as ``csynth serial|parallel`` would (``cli.pipeline.synthesize_spec``, whose written file
is verified from its text before it is accepted).  Counts the outcomes; an internal error, or a
written file that does not verify, is a defect.

Usage:  python benchmarks/construction_choices.py [--n 2000]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from compliance_synth.cli.pipeline import synthesize_spec  # noqa: E402
from compliance_synth.schemas.yaml_writer import dump_yaml  # noqa: E402
from test_numerics_robust import C_PAPER, K_PAPER, PARALLEL_ROLES, SERIAL_ROLES, _choice  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000)
    args = parser.parse_args()
    rng = np.random.default_rng(20261217)
    tally, by_role, examples = Counter(), Counter(), {}
    with tempfile.TemporaryDirectory() as tmp:
        for trial in range(args.n):
            kind = "serial" if trial % 2 == 0 else "parallel"
            roles = SERIAL_ROLES if kind == "serial" else PARALLEL_ROLES
            chosen = rng.choice(len(roles), size=int(rng.integers(1, 6)), replace=False)
            doc = {"mechanism": kind, ("compliance" if kind == "serial" else "stiffness"):
                   (C_PAPER if kind == "serial" else K_PAPER).tolist(),
                   "construction": {roles[i]: _choice(rng, roles[i]) for i in chosen}, "seed": trial}
            fixed = int(rng.integers(0, 3))
            if fixed:
                names = ["J1", "J5"] if kind == "serial" else ["S1", "S5"]
                doc["fixed"] = {}
                for name in names[:fixed]:
                    p = [float(x) for x in rng.normal(size=2) * 2]
                    doc["fixed"][name] = p if kind == "serial" else {"point": p, "direction": [float(x) for x in rng.normal(size=2)]}
            path = Path(tmp) / f"c{trial}.yaml"
            path.write_text(dump_yaml(doc))
            out = synthesize_spec(path, kind, svg=False)
            what = {0: "realized", 2: "exit 2", 3: "exit 3"}.get(out.exit_code, f"exit {out.exit_code}")
            if "internal" in out.message:
                what = "INTERNAL"
            tally[(kind, fixed > 0, what)] += 1
            for i in chosen:
                by_role[(roles[i], what)] += 1
            examples.setdefault((what, out.message.split(": ", 1)[-1][:70]), out.message.split(": ", 1)[-1][:200])
    for key in sorted(tally):
        print(f"{key[0]:8s} fixed={'yes' if key[1] else 'no ':3s} {key[2]:9s} {tally[key]}")
    print("per role:", ", ".join(f"{r} {w}: {c}" for (r, w), c in sorted(by_role.items())))
    for (what, _), msg in sorted(examples.items()):
        if what != "realized":
            print(f"e.g. {what}: {msg}")
    bad = sum(c for (_, _, w), c in tally.items() if w == "INTERNAL")
    print(f"{args.n} choices, {bad} internal errors")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
