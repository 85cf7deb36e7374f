"""What a CI runner meets beyond the signals of test_faults.py: closed pipes, FIFO outputs, file
names that are not UTF-8, option mixes that multiply the work, file-system limits, symlink loops,
tolerances that judge nothing, SIGTERM and SIGHUP with reports, edited derived fields.

Every wait has a generous limit that only a hang exceeds; nothing here asserts a speed.
"""
from __future__ import annotations

import base64
from fractions import Fraction
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app

ROOT = Path(__file__).resolve().parent.parent
PAPER_C = "compliance:\n  - [0.58, 0.46, -0.32]\n  - [0.46, 0.52, -0.34]\n  - [-0.32, -0.34, 0.28]\n"
PAPER_K = "stiffness:\n  - [6.0, -4.0, 2.0]\n  - [-4.0, 12.0, 10.0]\n  - [2.0, 10.0, 18.0]\n"
HANG = 120  # seconds: only a hang waits this long
CSYNTH = [sys.executable, "-m", "compliance_synth.cli.main"]


def _one_line(stderr: str) -> str:
    lines = stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# --- the work budget ----------------------------------------------------------------------------

@pytest.mark.timeout(HANG)
def test_eight_springs_avoiding_crossings_with_a_million_samples_is_refused_up_front(tmp_path):
    """No workspace, avoid_crossings, eight springs, samples: 1000000: exit 3 before any work
    (the hang guard catches a search), naming the largest samples that fits; that one runs."""
    spec = tmp_path / "big.yaml"
    spec.write_text(f"mechanism: parallel\n{PAPER_K}components: 8\navoid_crossings: true\nsamples: 1000000\n")
    out = tmp_path / "m.mechanism.yaml"
    proc = subprocess.run([*CSYNTH, "parallel", str(spec), "--no-svg", "-o", str(out)],
                          capture_output=True, text=True, timeout=HANG)
    assert proc.returncode == 3, proc.stderr
    line = _one_line(proc.stderr)
    assert line.startswith(f"{spec}: samples: the search would evaluate 9000000 candidates with 8 components")
    assert "avoid_crossings (128 candidate evaluations each)" in line and "at most 10850 here" in line
    assert not out.exists()
    spec.write_text(spec.read_text().replace("1000000", "10850"))
    fits = subprocess.run([*CSYNTH, "parallel", str(spec), "--no-svg", "-o", str(out)],
                          capture_output=True, text=True, timeout=HANG)
    assert fits.returncode == 0, fits.stderr


def test_the_budget_counts_components_designs_crossings_and_vertices():
    from compliance_synth.synthesis import objectives as O
    from compliance_synth.behaviour.duality import PARALLEL, SERIAL
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.geometry.workspace import box

    assert O.candidate_units(None) == 1
    assert O.candidate_units(box((-1, -1), (1, 1)), components=8, crossings=128) == Fraction(8 * (4 + 127), 5)
    assert O.crossing_units(PARALLEL, 5) == 50 and O.crossing_units(SERIAL, 5) == 2
    assert O.crossing_units(SERIAL, 5, ("J1",)) == 2 and O.crossing_units(SERIAL, 5, ("J3",)) == 2 + 24 // 10

    def refused(candidates, **kw):
        errors = [None]
        O.check_budget(candidates, None, errors, **kw)
        return errors[0]

    assert refused(9_000_000) is None  # samples: 1000000, one design, no workspace: fits
    assert isinstance(refused(3 * 9_000_000, designs=3), NoMechanismError)  # designs multiply
    assert "at most 740740 here" in str(refused(3 * 9_000_000, designs=3))
    assert refused(9_000_000, components=8) is None and isinstance(refused(9 * 1_400_000, components=8),
                                                                   NoMechanismError)
    err = refused(9 * 5000, components=8, crossings=O.crossing_units(SERIAL, 8, ("J2",)))
    assert isinstance(err, NoMechanismError) and "at most 2744 here" in str(err)


def test_every_example_fits_the_budget():
    """The shipped examples are all accepted (their outputs are checked byte for byte elsewhere)."""
    import yaml

    from compliance_synth.synthesis import objectives as O
    from compliance_synth.synthesis.choice import rounds_of
    from compliance_synth.behaviour.duality import PARALLEL, SERIAL
    from compliance_synth.schemas.spec import load_spec, synthesis_options

    from shipped import PLANAR_EXAMPLES  # a 6×6 spec has its own sampler and budget (synthesis6)

    for path in PLANAR_EXAMPLES:
        spec = load_spec(str(path), None, None, yaml.safe_load(path.read_text()))
        if spec.construction is not None:
            continue
        opts = synthesis_options(spec)
        kind = SERIAL if spec.mechanism == "serial" else PARALLEL
        m = opts.components
        crossings = O.crossing_units(kind, m, tuple(spec.fixed or ())) if opts.avoid_crossings else 1
        objective = None if opts.objective == "spread" else opts.objective
        assert sum(rounds_of(opts)) * O.candidate_units(opts.workspace, objective,
                                               O.occupied_points(kind, m), m, crossings) <= O.WORK_BUDGET, path


# --- file-system limits and symlink loops ---------------------------------------------------------

@pytest.mark.parametrize("command", ["serial", "draw", "schema"])
def test_a_name_beyond_the_file_system_limit_is_one_io_line(tmp_path, command):
    spec = tmp_path / "spec.yaml"
    spec.write_text("mechanism: serial\n" + PAPER_C)
    long = tmp_path / ("m" * 300 + ".mechanism.yaml")
    args = {"serial": ["serial", str(spec), "-o", str(long), "--no-svg"],
            "draw": ["draw", str(ROOT / "docs" / "paper-serial.mechanism.yaml"), "-o", str(tmp_path / ("d" * 300 + ".svg"))],
            "schema": ["schema", "--out", str(tmp_path / ("s" * 300))]}[command]
    proc = subprocess.run([*CSYNTH, *args], capture_output=True, text=True, timeout=HANG)
    assert proc.returncode == 2, proc.stderr
    line = _one_line(proc.stderr)
    assert "internal error" not in line and ("File name too long" in line), line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.yaml"]


@pytest.mark.parametrize("loop", ["self", "pair"])
def test_a_symlink_loop_given_as_output_is_refused_and_kept(tmp_path, loop):
    spec = tmp_path / "spec.yaml"
    spec.write_text("mechanism: serial\n" + PAPER_C)
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    if loop == "self":
        a.symlink_to(a.name)
    else:
        a.symlink_to(b.name)
        b.symlink_to(a.name)
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(a), "--no-svg"])
    assert res.exit_code == 2, res.output
    assert _one_line(res.stderr) == f"{a}: cannot write: Too many levels of symbolic links"
    assert a.is_symlink() and os.readlink(a) == (a.name if loop == "self" else b.name)
    assert not list(tmp_path.glob(".*"))  # no temporary left


# --- verify --tol ---------------------------------------------------------------------------------

@pytest.mark.parametrize("tol", ["inf", "nan", "0", "-1e-3", "-inf"])
def test_verify_refuses_a_tolerance_that_is_not_finite_and_positive(tol):
    res = CliRunner().invoke(app, ["verify", str(ROOT / "docs" / "paper-serial.mechanism.yaml"), "--tol", tol])
    assert res.exit_code == 2, res.output
    assert _one_line(res.stderr).startswith("--tol ") and "finite positive" in res.stderr
    fine = CliRunner().invoke(app, ["verify", str(ROOT / "docs" / "paper-serial.mechanism.yaml"), "--tol", "1e-6"])
    assert fine.exit_code == 0, fine.output


# --- closed pipes ---------------------------------------------------------------------------------

def default_signals():
    """For ``preexec_fn``: SIGHUP and SIGINT at their defaults in the child, whatever this process
    inherited (``nohup``, an xdist worker, a background job): the signal a test sends must arrive."""
    for sig in (signal.SIGHUP, signal.SIGINT):
        signal.signal(sig, signal.SIG_DFL)


def _specs(folder: Path, bad=False) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(2):
        (folder / f"s{k}.yaml").write_text(f"mechanism: serial\n{PAPER_C}seed: {k}\n")
    if bad:
        (folder / "bad.yaml").write_text("mechanism: serial\ncompliance: [[1, 2], [3]]\n")
    return folder


def _reports(out: Path):
    report = json.loads((out / "r.json").read_bytes().decode("utf-8"))
    junit = ET.parse(out / "j.xml").getroot().find("testsuite")
    return report, junit


@pytest.mark.parametrize("bad", [False, True], ids=["all realized", "one invalid"])
@pytest.mark.parametrize("closed", ["2>&1 | head -0", "| head -0", "2>&1 | head -c 10"])
def test_a_batch_whose_reader_has_gone_writes_everything_and_exits_with_its_status(tmp_path, bad, closed):
    specs, out = _specs(tmp_path / "specs", bad), tmp_path / "out"
    command = " ".join([*CSYNTH, "batch", str(specs), "--out", str(out), "--jobs", "1", "--report",
                        str(out / "r.json"), "--junit", str(out / "j.xml")])
    status = tmp_path / "status"
    proc = subprocess.run(["bash", "-c", f"{command} {closed}; echo ${{PIPESTATUS[0]}} > {status}"],
                          capture_output=True, text=True, timeout=HANG)
    assert status.read_text().split() == [str(int(bad))], (proc.stdout, proc.stderr)
    report, junit = _reports(out)
    assert report["specs"] == 3 if bad else 2 and not report["interrupted"]
    assert report["realized"] == 2 and junit.get("tests") == str(report["specs"])
    assert len(list(out.glob("*.mechanism.yaml"))) == 2 and len(list(out.glob("*.svg"))) == 2


@pytest.mark.parametrize("command", [["schema"], ["serial", "-", "-o", "-"]])
def test_a_command_whose_product_is_stdout_still_ends_141_when_its_reader_has_gone(tmp_path, command):
    spec = tmp_path / "s.yaml"
    spec.write_text("mechanism: serial\n" + PAPER_C)
    line = " ".join([*CSYNTH, *command]) + f" < {spec} | head -c 0; echo status=${{PIPESTATUS[0]}}"
    proc = subprocess.run(["bash", "-c", line], capture_output=True, text=True, timeout=HANG)
    assert "status=141" in proc.stdout, (proc.stdout, proc.stderr)


def _wait_for_workers(pid, count=1, limit=HANG):
    """Until ``pid`` has ``count`` batch workers (children carrying its pid in their environment)."""
    end = time.monotonic() + limit
    while time.monotonic() < end:
        workers = 0
        for entry in os.listdir("/proc"):
            try:
                if entry.isdigit() and f"CSYNTH_BATCH_PARENT={pid}".encode() in Path(f"/proc/{entry}/environ").read_bytes():
                    workers += 1
            except OSError:
                pass
        if workers >= count:
            return True
        time.sleep(0.05)
    return False


needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")


def _slow_specs(folder: Path, count=4) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    import math

    polygon = [[3 * math.cos(2 * math.pi * k / 256), 3 * math.sin(2 * math.pi * k / 256)] for k in range(256)]
    for k in range(count):
        (folder / f"slow{k}.yaml").write_text(f"mechanism: serial\n{PAPER_C}workspace: {{polygon: "
                                              f"{json.dumps(polygon)}}}\nsamples: 8000\nseed: {k}\n")
    return folder


@needs_proc
def test_sigint_after_the_reader_died_is_130_with_the_reports(tmp_path):
    """``csynth batch … 2>&1 | cat``, cat gone, then Ctrl-C: exit 130, the reports of what finished."""
    specs, out = _slow_specs(tmp_path / "specs"), tmp_path / "out"
    proc = subprocess.Popen([*CSYNTH, "batch", str(specs), "--out", str(out), "--jobs", "2", "--report",
                             str(out / "r.json"), "--junit", str(out / "j.xml")], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True, preexec_fn=default_signals)
    try:
        proc.stdout.close()  # the reader dies
        assert _wait_for_workers(proc.pid, 2), "the batch started no workers"
        os.kill(proc.pid, signal.SIGINT)
        proc.wait(timeout=HANG)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    report, junit = _reports(out)
    assert proc.returncode == (130 if report["interrupted"] else 0)
    assert report["specs"] == len(report["results"]) and junit.get("tests") == str(report["specs"])


# --- FIFOs where outputs go -----------------------------------------------------------------------

@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_where_a_batch_output_goes_is_an_io_error_never_opened(tmp_path):
    """The FIFO is found with stat, never opened (opening one waits for a reader, inside the
    section where the batch defers signals): io error, the batch goes on and ends with status 1."""
    specs, out = _specs(tmp_path / "specs"), tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / "s0.mechanism.yaml")
    proc = subprocess.run([*CSYNTH, "batch", str(specs), "--out", str(out), "--timeout", "60", "--report",
                           str(out / "r.json"), "--junit", str(out / "j.xml")],
                          capture_output=True, text=True, timeout=HANG)
    assert proc.returncode == 1, proc.stderr
    report, junit = _reports(out)
    status = {Path(r["path"]).name: (r["status"], r["message"]) for r in report["results"]}
    assert status["s0.yaml"] == ("io error", f"{out / 's0.mechanism.yaml'}: cannot write: not a regular file "
                                 "(a FIFO); batch writes regular files only")
    assert status["s1.yaml"][0] == "realized"
    assert Path(out / "s0.mechanism.yaml").is_fifo() and not (out / "s0.svg").exists()


@needs_proc
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_single_command_waiting_on_a_fifo_output_ends_on_a_signal(tmp_path, sig):
    """``-o FIFO`` waits for a reader (it is written to directly); a signal ends the wait."""
    spec, fifo = tmp_path / "s.yaml", tmp_path / "m.mechanism.yaml"
    spec.write_text("mechanism: serial\n" + PAPER_C)
    os.mkfifo(fifo)
    proc = subprocess.Popen([*CSYNTH, "serial", str(spec), "-o", str(fifo), "--no-svg"], stderr=subprocess.PIPE,
                            text=True, start_new_session=True, preexec_fn=default_signals)
    try:
        def waiting():  # blocked in open(2) of the FIFO, waiting for a reader
            try:
                return Path(f"/proc/{proc.pid}/wchan").read_text() in ("wait_for_partner", "fifo_open")
            except OSError:
                return False

        end = time.monotonic() + HANG
        while not waiting() and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()
        os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=HANG)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == (-sig if sig == signal.SIGTERM else 130), err
    assert fifo.is_fifo() and not list(tmp_path.glob(".*"))


# --- names that are not UTF-8, or hold control characters -------------------------------------------

def test_odd_spec_names_give_reports_every_strict_parser_accepts(tmp_path):
    specs, out = tmp_path / "in", tmp_path / "out"
    specs.mkdir()
    names = [b"bad\xff.yaml", b"ctl\x01.yaml", "caf\u00e9.yaml".encode(), b"nl\n.yaml"]
    for name in names:
        Path(os.fsdecode(os.fsencode(specs) + b"/" + name)).write_text("mechanism: serial\n" + PAPER_C)
    proc = subprocess.run([*CSYNTH, "batch", str(specs), "--out", str(out), "--jobs", "1", "--no-svg", "--report",
                           str(out / "r.json"), "--junit", str(out / "j.xml")], capture_output=True, timeout=HANG)
    assert proc.returncode == 0, proc.stderr
    raw_json, raw_xml = (out / "r.json").read_bytes(), (out / "j.xml").read_bytes()
    report = json.loads(raw_json.decode("utf-8", "strict"))
    raw_xml.decode("utf-8", "strict")
    minidom.parseString(raw_xml)
    suite = ET.fromstring(raw_xml).find("testsuite")
    by_bytes = {base64.b64decode(r["path_bytes_b64"]): r for r in report["results"]}
    assert sorted(by_bytes) == sorted(os.fsencode(specs) + b"/" + n for n in names)
    shown = {Path(r["path"]).name for r in report["results"]}
    assert shown == {"bad\\xff.yaml", "ctl\\x01.yaml", "caf\u00e9.yaml", "nl\\x0a.yaml"}
    for r in report["results"]:
        assert r["status"] == "realized" and not any(ord(c) < 0x20 for c in r["path"] + "".join(r["outputs"]))
    cases = {Path(c.get("name")).name: c for c in suite.iter("testcase")}
    assert set(cases) == shown
    prop = cases["bad\\xff.yaml"].find("properties/property[@name='path_bytes_b64']")
    assert base64.b64decode(prop.get("value")) == os.fsencode(specs) + b"/bad\xff.yaml"
    assert cases["caf\u00e9.yaml"].find("properties/property[@name='path_bytes_b64']") is None  # UTF-8 as it is


# --- derived target fields edited by hand -----------------------------------------------------------

def test_verify_warns_of_stale_derived_target_fields_and_judges_by_the_matrix(tmp_path):
    text = (ROOT / "docs" / "paper-serial.mechanism.yaml").read_text()
    edited = (text.replace("  centre: [1.2142857142857142, -1.1428571428571428]", "  centre: [1.3, -1.1428571428571428]")
              .replace("  characteristic_length: 1.0714285714285714", "  characteristic_length: 2.0"))
    assert edited != text
    path = tmp_path / "m.mechanism.yaml"
    path.write_text(edited)
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 0, res.output  # the verdict is the matrix's
    lines = res.stdout.splitlines()
    assert "REALIZED" in lines[0]
    assert lines[1:3] == [f"{path}: warning: stale centre: file says (1.3, -1.14286), the matrix gives (1.21429, -1.14286)",
                          f"{path}: warning: stale ℓ (characteristic_length): file says 2, the matrix gives 1.07143"]
    report = json.loads(CliRunner().invoke(app, ["verify", str(path), "--json"]).stdout)
    assert [s["field"] for s in report["stale"]] == ["centre", "characteristic_length"]
    assert report["stale"][1] == {"field": "characteristic_length", "file": 2.0, "matrix": 1.0714285714285714,
                                  "text": "stale ℓ (characteristic_length): file says 2, the matrix gives 1.07143"}
    same = json.loads(CliRunner().invoke(app, ["verify", str(ROOT / "docs" / "paper-serial.mechanism.yaml"), "--json"]).stdout)
    assert "stale" not in same and "warning" not in CliRunner().invoke(
        app, ["verify", str(ROOT / "docs" / "paper-serial.mechanism.yaml")]).stdout


@needs_proc
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_sigterm_while_a_fifo_report_waits_for_its_reader_ends_the_batch(tmp_path):
    """--report FIFO: the batch waits for its reader (outside any section that defers signals);
    SIGTERM then ends it by that signal, the FIFO left out of the cleanup's reports (no second wait
    that no signal could end), the JUnit written."""
    specs, out = _specs(tmp_path / "specs"), tmp_path / "out"
    out.mkdir()
    fifo = out / "r.json"
    os.mkfifo(fifo)
    proc = subprocess.Popen([*CSYNTH, "batch", str(specs), "--out", str(out), "--jobs", "1", "--no-svg", "--report",
                             str(fifo), "--junit", str(out / "j.xml")], stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=default_signals)
    try:
        end = time.monotonic() + HANG
        while proc.poll() is None and time.monotonic() < end:
            try:
                if Path(f"/proc/{proc.pid}/wchan").read_text() in ("wait_for_partner", "fifo_open"):
                    break
            except OSError:
                pass
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()
        os.kill(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=HANG)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGTERM, err
    assert f"{fifo}: not written after SIGTERM: not a regular file (a FIFO)" in err.splitlines()
    junit = ET.parse(out / "j.xml").getroot().find("testsuite")
    assert junit.get("tests") == "2" and fifo.is_fifo() and not list(out.glob(".*"))
