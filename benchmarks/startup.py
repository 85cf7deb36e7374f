"""Whole-process start-up of csynth against the floors its dependencies set, alone or side by side
with another checkout of csynth (``--before ROOT``), without the rest of ``make bench``.

Every row is the median wall time of ``--runs`` processes (default 7).  With ``--before``, each
csynth command runs once from this checkout and once from ROOT in turn, round after round, so
that both see the same machine load; both are started by the same launcher (:data:`LAUNCHER`),
which points this venv's editable install at the checkout asked for before importing csynth.

Printed as a Markdown table, with the load average before and after; ``--write`` also puts it
into BENCHMARKS.md's start-up section (between :data:`BEGIN` and :data:`END`, which
``benchmarks/run.py`` keeps when it rewrites the file).
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BEGIN = "<!-- start-up section: written by benchmarks/startup.py --write, kept by benchmarks/run.py -->"
END = "<!-- end of the start-up section -->"

# The floors: the mandated dependencies of the commands without a diagram, and those of a
# drawing (matplotlib, with one trivial figure saved as SVG).
FLOOR_DEPS = "floor: numpy, yaml, typer and one pydantic model"
FLOOR_SVG = "floor: numpy, yaml, pydantic, matplotlib, one trivial SVG"
FLOORS = {
    FLOOR_DEPS: "import numpy, yaml, typer\nfrom pydantic import BaseModel\nclass M(BaseModel):\n    x: int\nM(x=1)",
    FLOOR_SVG: ("import numpy, yaml, pydantic, matplotlib; matplotlib.use('svg'); "
                "import matplotlib.pyplot as plt; plt.figure().savefig('floor.svg')"),
}

# Runs csynth's console entry point from the checkout given as its first argument: the editable
# install's finder (in this venv) maps the package names to that checkout's folders.
LAUNCHER = """\
import sys
root = sys.argv.pop(1)
finder = next(m for name, m in sys.modules.items() if name.startswith('__editable__') and name.endswith('_finder'))
finder.MAPPING.update({'compliance_synth': root + '/compliance_synth', 'compliance_synth.cli': root + '/cli',
                       'compliance_synth.schemas': root + '/schemas'})
from compliance_synth.cli.main import main
sys.exit(main())
"""


def commands(tmp: Path) -> dict:
    """label -> csynth arguments of the start-up rows (``verify`` reads what ``serial`` wrote)."""
    spec = str(ROOT / "examples" / "paper-serial.yaml")
    return {
        "csynth serial --no-svg": ["serial", spec, "-o", str(tmp / "a.mechanism.yaml"), "--no-svg"],
        "csynth verify": ["verify", str(tmp / "a.mechanism.yaml")],
        "csynth serial (with SVG)": ["serial", spec, "-o", str(tmp / "b.mechanism.yaml"), "--svg", str(tmp / "b.svg")],
    }


def wall(args, cwd) -> float:
    """Seconds one process takes (it must succeed)."""
    t0 = time.perf_counter()
    subprocess.run(args, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(runs=7, before=None) -> dict:
    """``{label: median seconds}``: the floors, then each command from this checkout ("after")
    and, with ``before``, from that checkout, run in turn round after round."""
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        launcher = tmp / "launch.py"
        launcher.write_text(LAUNCHER)
        roots = {"after": str(ROOT)} | ({"before": str(before)} if before else {})
        cmds = commands(tmp)
        subprocess.run([py, str(launcher), str(ROOT), *cmds["csynth serial --no-svg"]], cwd=tmp, check=True,
                       stdout=subprocess.DEVNULL)  # verify's input
        rows = {label: [py, "-c", code] for label, code in FLOORS.items()}
        for which, root in roots.items():
            for label, args in cmds.items():
                rows[f"{label} [{which}]"] = [py, str(launcher), root, *args]
        times = {label: [] for label in rows}
        for _ in range(runs):
            for label, args in rows.items():
                times[label].append(wall(args, tmp))
    return {label: statistics.median(t) for label, t in times.items()}


TARGETS = (("csynth serial --no-svg", FLOOR_DEPS, 1.3), ("csynth verify", FLOOR_DEPS, 1.3),
           ("csynth serial (with SVG)", FLOOR_SVG, 1.4))


def table(result: dict, runs: int) -> str:
    """The Markdown table of ``result`` (:func:`measure`): every row, and each ratio to its target."""
    lines = [f"| process (median of {runs}) | wall time | over its floor | target |", "| --- | ---: | ---: | --- |"]
    for label in FLOORS:
        lines.append(f"| `{label}` | {result[label]:.3f} s | | |")
    for which in ("before", "after"):
        for label, floor, limit in TARGETS:
            key = f"{label} [{which}]"
            if key in result:
                ratio = result[key] / result[floor]
                lines.append(f"| `{label}`, {which} | {result[key]:.3f} s | {ratio:.2f}× | ≤ {limit}× "
                             f"{'pass' if ratio <= limit else '**FAIL**'} |")
    return "\n".join(lines)


def keep_section(old: str, new: str) -> str:
    """``new`` (a BENCHMARKS.md text) with the start-up section of ``old`` at its end, if it has one."""
    if BEGIN not in old or BEGIN in new:
        return new
    section = old[old.index(BEGIN):old.index(END) + len(END)]
    return new.rstrip("\n") + "\n\n" + section + "\n"


def write_section(path: Path, body: str) -> None:
    """Replace the start-up section of the Markdown file ``path`` by ``body`` (appended if none)."""
    text = path.read_text(encoding="utf-8")
    section = f"{BEGIN}\n{body.strip()}\n{END}"
    if BEGIN in text:
        text = text[:text.index(BEGIN)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.write_text(text, encoding="utf-8")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--before", type=Path, help="another checkout of csynth, measured side by side")
    parser.add_argument("--write", action="store_true", help="also write the table into BENCHMARKS.md")
    parser.add_argument("--before-label", default="the checkout given by --before",
                        help="what --before is, for the text written (e.g. the commit it was taken from)")
    args = parser.parse_args(argv)
    load0 = os.getloadavg()[0]
    result = measure(args.runs, args.before)
    load1 = os.getloadavg()[0]
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    how = (f"Measured by `benchmarks/startup.py{' --before ROOT' if args.before else ''} --runs {args.runs}` on "
           f"{when}, outside `make bench`: the floors and each command in turn, {args.runs} rounds, medians"
           + (f"; \"before\" is {args.before_label}, \"after\" this checkout, both run by the same launcher "
              "from this venv, side by side in the same rounds." if args.before else "."))
    text = ("## Start-up against the dependencies' floors\n\n" + how + "\n\n" + table(result, args.runs)
            + f"\n\nLoad average (1 min): {load0:.2f} at the start, {load1:.2f} at the "
            f"end, {os.cpu_count()} cores (near or above the core count: the machine was shared).")
    print(text)
    if args.write:
        write_section(ROOT / "BENCHMARKS.md", text)


if __name__ == "__main__":
    main()
