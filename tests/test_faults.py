"""Faults a CI job meets: signals to ``csynth batch`` at any moment, killed workers and
parents, leftover temporary files, special files in input folders, long names, unbounded work.

Signal trials run the real command in a subprocess, a few each; every wait has a generous limit
that only a hang exceeds, and nothing here asserts a speed (DEVELOPERS.md).
"""
from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.cli import batch as B
from compliance_synth.cli.batch_work import declared_kind
from compliance_synth.cli.main import app
from compliance_synth.cli.pipeline import Outcome
from compliance_synth.schemas import atomic as F
from compliance_synth.schemas.atomic import _host_tag

PAPER_C = "compliance:\n  - [0.58, 0.46, -0.32]\n  - [0.46, 0.52, -0.34]\n  - [-0.32, -0.34, 0.28]\n"
HANG = 120  # seconds: only a hang waits this long
CSYNTH = [sys.executable, "-m", "compliance_synth.cli.main"]


def _polygon(n, r=3.0, centre=(0.0, 0.0)):
    th = np.arange(n) * 2 * np.pi / n
    return [[float(centre[0] + r * np.cos(t)), float(centre[1] + r * np.sin(t))] for t in th]


def _slow_specs(folder: Path, count=6, samples=8000) -> Path:
    """Specs that keep a worker busy for a while (a 256-vertex polygon workspace)."""
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(count):
        (folder / f"s{k}.yaml").write_text(f"mechanism: serial\n{PAPER_C}workspace: {{polygon: "
                                           f"{json.dumps(_polygon(256))}}}\nsamples: {samples}\nseed: {k}\n")
    return folder


# --- processes -------------------------------------------------------------------------------

def _ppids():
    out = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            out[int(entry)] = (int(fields[1]), fields[0])  # ppid, state
    return out


def _descendants(pid):
    table = _ppids()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, (pp, _) in table.items() if pp in frontier} - found
        found |= frontier
    return found


def _running(pids):
    """The pids among ``pids`` that still run (a zombie has ended)."""
    table = _ppids()
    return {p for p in pids if p in table and table[p][1] != "Z"}


def _workers_of(pid):
    mine = []
    for p in _descendants(pid):
        try:
            env = Path(f"/proc/{p}/environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if f"CSYNTH_BATCH_PARENT={pid}".encode() in env:
            mine.append(p)
    return mine


def _wait_until(condition, limit=HANG, step=0.05):
    end = time.monotonic() + limit
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(step)
    return condition()


def _visible_files_verify(out: Path):
    for path in out.rglob("*.mechanism.yaml"):
        assert cs.verify(path)["realized"], path
    for path in out.rglob("*.svg"):
        assert path.read_text().rstrip().endswith("</svg>"), path


def _temporaries(out: Path):
    return [p.name for p in out.rglob(".*") if p.name.endswith((".tmp", ".bak"))]


needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")


def default_signals():
    """For ``preexec_fn``: SIGHUP and SIGINT at their defaults in the child, whatever this process
    inherited (``nohup`` ignores SIGHUP, an xdist worker or a background job SIGINT, and csynth
    rightly keeps an ignored signal ignored): the signal a test sends must reach the command."""
    for sig in (signal.SIGHUP, signal.SIGINT):
        signal.signal(sig, signal.SIG_DFL)


@needs_proc
# every signal, both moments (early and late in the computation) for SIGTERM, one for the others
@pytest.mark.parametrize("sig, delay", [(signal.SIGTERM, 0.3), (signal.SIGTERM, 1.5), (signal.SIGINT, 1.5),
                                        (signal.SIGHUP, 0.8), (signal.SIGKILL, 0.3)],
                         ids=lambda v: signal.Signals(v).name if isinstance(v, signal.Signals) else f"{v}s")
def test_a_signalled_batch_leaves_nothing_running_and_closes_its_output(tmp_path, sig, delay):
    """SIGTERM, SIGINT, SIGHUP or SIGKILL to a batch while its workers compute: the batch's output
    pipe reaches end-of-file (no worker or helper holds it), none of its processes keeps running,
    no temporary file stays (but after SIGKILL), every visible file verifies."""
    specs = _slow_specs(tmp_path / "specs")
    out = tmp_path / "out"
    proc = subprocess.Popen([*CSYNTH, "batch", str(specs), "--out", str(out), "--jobs", "2", "--report",
                             str(out / "r.json"), "--junit", str(out / "j.xml")],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True,
                            preexec_fn=default_signals)
    family = set()
    try:
        assert _wait_until(lambda: len(_workers_of(proc.pid)) >= 2), "the batch started no workers"
        time.sleep(delay)
        family = _descendants(proc.pid)
        os.kill(proc.pid, sig)
        output, _ = proc.communicate(timeout=HANG)  # EOF: every holder of the pipe has gone
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for p in _running(family):  # what this test started, if it outlived the batch
            os.kill(p, signal.SIGKILL)
    assert family, "no workers seen"
    left = _wait_until(lambda: not _running(family), limit=30)
    assert left, f"still running after the batch ended: {_running(family)}"
    text = output.decode()
    if sig != signal.SIGKILL:  # the reports of the specs finished, as for SIGINT
        report = json.loads((out / "r.json").read_text())
        by = "" if sig == signal.SIGINT else f" by {signal.Signals(sig).name}"
        if report["interrupted"]:
            n = len(report["results"])
            assert text.splitlines()[-1] == f"interrupted{by}: {n} of 6 specs written", text
            assert report["specs"] == n and report["specs_planned"] == 6
            assert report.get("signal") == (by[4:] or None)
            suite = ET.parse(out / "j.xml").getroot().find("testsuite")
            assert suite.find("properties/property[@name='interrupted']").get("value") == "true"
        else:  # every spec was written before the signal: the normal end
            assert report["specs"] == 6, text
    if sig == signal.SIGINT:
        assert proc.returncode == (130 if report["interrupted"] else 0), text
    else:  # then the signal's own end
        assert proc.returncode == -sig, (proc.returncode, text)
    if sig != signal.SIGKILL:
        assert _temporaries(out) == []
    _visible_files_verify(out)


@needs_proc
def test_workers_die_with_a_killed_parent_also_in_a_pipeline(tmp_path):
    """``csynth batch … 2>&1 | cat``: a SIGKILL of the batch ends the pipeline (cat sees EOF)."""
    specs = _slow_specs(tmp_path / "specs", count=4)
    script = f"{' '.join(CSYNTH)} batch {specs} --out {tmp_path / 'out'} --jobs 2 2>&1 | cat > {tmp_path / 'log'}"
    shell = subprocess.Popen(["bash", "-c", script], start_new_session=True)
    try:
        def batch_pid():
            for p in _descendants(shell.pid):
                if _workers_of(p):
                    return p
        pid = _wait_until(batch_pid)
        assert pid, "no batch with workers seen"
        family = _descendants(pid)
        os.kill(pid, signal.SIGKILL)
        shell.wait(timeout=HANG)
    finally:
        if shell.poll() is None:
            os.killpg(shell.pid, signal.SIGKILL)
            shell.wait()
    assert _wait_until(lambda: not _running(family), limit=30), _running(family)


def _sleeps_or_dies(spec, no_svg):
    marker = Path(spec)
    if marker.name.startswith("sleep"):
        time.sleep(600)
    if marker.name.startswith("die-once") and not marker.exists():
        marker.write_text("died once")
        os._exit(9)
    return Outcome(spec, "serial", "realized", ""), 0.0


def test_a_spec_past_its_timeout_is_stopped_and_a_worker_that_died_once_is_rerun(tmp_path):
    work = [str(tmp_path / n) for n in ("a", "sleep", "die-once", "b")]
    seen = {}
    start = time.monotonic()
    B.run_in_processes(work, True, 2, lambda i, o, s: seen.setdefault(i, o), fn=_sleeps_or_dies, timeout=2)
    assert time.monotonic() - start < 300  # not the 600 s of the sleeping spec
    assert [seen[i].status for i in range(4)] == ["realized", "timeout", "realized", "realized"]
    assert seen[1].message == f"{work[1]}: timeout: still running after 2 s (--timeout), stopped"
    assert (tmp_path / "die-once").read_text() == "died once"  # it did die, and was re-run


def test_timeout_status_in_summary_report_and_junit(tmp_path):
    specs = _slow_specs(tmp_path / "specs", count=1, samples=8000)
    (specs / "quick.yaml").write_text("mechanism: serial\n" + PAPER_C)
    out = tmp_path / "out"
    proc = subprocess.run([*CSYNTH, "batch", str(specs), "--out", str(out), "--timeout", "0.001", "--no-svg",
                           "--report", str(out / "r.json"), "--junit", str(out / "j.xml")],
                          capture_output=True, text=True, timeout=HANG)
    report = json.loads((out / "r.json").read_text())
    status = {Path(r["path"]).name: r["status"] for r in report["results"]}
    assert status["s0.yaml"] == "timeout" and report["timeout"] >= 1, proc.stderr
    assert proc.returncode == 1 and "timeout" in proc.stderr
    cases = {Path(c.get("name")).name: c for c in ET.parse(out / "j.xml").getroot().iter("testcase")}
    assert cases["s0.yaml"].find("error").get("type") == "timeout"
    bad = CliRunner().invoke(app, ["batch", str(specs), "--out", str(out), "--timeout", "0"])  # a usage error
    assert bad.exit_code == 2 and bad.stderr.startswith("--timeout:") and len(bad.stderr.splitlines()) == 1


# --- SIGINT at chosen moments, in this process --------------------------------------------------

@pytest.mark.parametrize("moment", ["first spec", "last spec", "summary", "report"])
def test_sigint_at_any_moment(tmp_path, monkeypatch, moment):
    """A SIGINT while specs remain: exit 130, one line, the report of the finished specs marked
    interrupted.  Once every spec is written (even 0 ms after the last): the normal end."""
    specs = tmp_path / "specs"
    specs.mkdir()
    for k in range(3):
        (specs / f"{k}.yaml").write_text(f"mechanism: serial\n{PAPER_C}seed: {k}\n")
    out = tmp_path / "out"
    real_write, real_summary, real_atomic = B._write, B._summary, F.write_atomically
    calls = []
    before = signal.getsignal(signal.SIGINT)  # Python's default_int_handler; SIG_IGN in an xdist worker

    def write(outcome, files):
        written = real_write(outcome, files)
        calls.append(outcome.spec)
        if (moment == "first spec" and len(calls) == 1) or (moment == "last spec" and len(calls) == 3):
            os.kill(os.getpid(), signal.SIGINT)
        return written

    def summary(*a):
        if moment == "summary":
            os.kill(os.getpid(), signal.SIGINT)
        return real_summary(*a)

    def atomic(files):
        if moment == "report" and any(Path(k).name == "r.json" for k in files):
            os.kill(os.getpid(), signal.SIGINT)
        return real_atomic(files)

    monkeypatch.setattr(B, "_write", write)
    monkeypatch.setattr(B, "_summary", summary)
    monkeypatch.setattr("compliance_synth.schemas.atomic.write_atomically", atomic)
    res = CliRunner().invoke(app, ["batch", str(specs), "--out", str(out), "--jobs", "1", "--no-svg",
                                   "--report", str(out / "r.json"), "--junit", str(out / "j.xml")])
    report = json.loads((out / "r.json").read_text())
    if moment == "first spec":
        assert res.exit_code == 130, res.output
        assert res.stderr.splitlines() == ["interrupted: 1 of 3 specs written"]
        assert report["interrupted"] and report["specs"] == 1 and report["specs_planned"] == 3
        assert len(list(out.glob("*.mechanism.yaml"))) == 1
    else:
        assert res.exit_code == 0, res.output
        assert "interrupted" not in res.stderr and "csynth batch: 3 specs" in res.stderr
        assert not report["interrupted"] and report["realized"] == 3
    assert signal.getsignal(signal.SIGINT) is before  # put back


# --- temporary files ---------------------------------------------------------------------------

_SLOW_WRITER = """
import os, sys, time
from pathlib import Path
from compliance_synth.cli import signals
from compliance_synth.schemas.atomic import write_atomically
signals.install()
real = os.fsync
def slow(fd):
    Path(sys.argv[2]).write_text("writing")
    time.sleep(600)
os.fsync = slow
try:
    write_atomically({Path(sys.argv[1]): "x" * 100000})
except signals.Terminated as t:
    signals.die(t.signum)
"""


@needs_proc
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGUSR1])
def test_a_signal_during_a_write_removes_the_temporary_file(tmp_path, sig):
    target, flag = tmp_path / "m.mechanism.yaml", tmp_path / "flag"
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_WRITER, str(target), str(flag)], preexec_fn=default_signals)
    try:
        assert _wait_until(flag.exists), "the writer never reached its write"
        assert _temporaries(tmp_path)  # the temporary file exists while it is written
        os.kill(proc.pid, sig)
        proc.wait(timeout=HANG)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -sig
    assert _temporaries(tmp_path) == [] and not target.exists()


def test_temporary_names_carry_the_writer_and_stale_ones_are_removed(tmp_path, monkeypatch):
    host = _host_tag()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    live = os.getppid()
    stale = tmp_path / f".a.mechanism.yaml.{dead.pid}.{host}.abcd1234.tmp"
    stale_bak = tmp_path / f".a.mechanism.yaml.{dead.pid}.{host}.0.bak"
    alive = tmp_path / f".b.mechanism.yaml.{live}.{host}.abcd1234.tmp"
    elsewhere = tmp_path / f".c.mechanism.yaml.{dead.pid}.{'0' * 8 if host != '0' * 8 else '1' * 8}.abcd1234.tmp"
    users = tmp_path / ".notes.1.tmp"
    for p in (stale, stale_bak, alive, elsewhere, users):
        p.write_text("partial")
    seen = []
    real = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (seen.append(os.path.basename(a)), real(a, b)))
    F.write_atomically({tmp_path / "x.yaml": "x\n"})
    assert re.fullmatch(rf"\.x\.yaml\.{os.getpid()}\.{host}\.[a-z0-9_]{{8}}\.tmp", seen[0]), seen
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted([alive.name, elsewhere.name, users.name, "x.yaml"]), left


@pytest.mark.parametrize("length", [240, 250, 255])
def test_a_name_at_the_file_system_limit_is_written(tmp_path, length):
    spec = tmp_path / "spec.yaml"
    spec.write_text("mechanism: serial\n" + PAPER_C)
    name = "m" * (length - len(".mechanism.yaml")) + ".mechanism.yaml"
    for _ in range(2):  # a new file, then replacing it (the backup's name is shortened too)
        res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(tmp_path / name), "--no-svg"])
        assert res.exit_code == 0, res.output
    assert cs.verify(tmp_path / name)["realized"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([name, "spec.yaml"])


# --- special files ------------------------------------------------------------------------------

@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_batch_skips_fifos_and_sockets_in_folders_without_opening_them(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "a.yaml").write_text("mechanism: serial\n" + PAPER_C)
    os.mkfifo(specs / "pipe.yaml")
    sock = socket.socket(socket.AF_UNIX)
    try:
        sock.bind(str(specs / "sock.yaml"))
    except OSError:  # a path too long for AF_UNIX: the FIFO alone
        sock.close()
        sock = None
    out = tmp_path / "out"
    try:
        proc = subprocess.run([*CSYNTH, "batch", str(specs), "--out", str(out), "--no-svg", "--report",
                               str(out / "r.json"), "--junit", str(out / "j.xml")],
                              capture_output=True, text=True, timeout=HANG)
    finally:
        if sock is not None:
            sock.close()
    assert proc.returncode == 0, proc.stderr
    status = {Path(r["path"]).name: (r["status"], r["message"]) for r in json.loads((out / "r.json").read_text())["results"]}
    assert status["a.yaml"][0] == "realized"
    assert status["pipe.yaml"] == ("skipped", f"{specs / 'pipe.yaml'}: skipped: not a regular file (a FIFO)")
    if sock is not None:
        assert status["sock.yaml"][0] == "skipped" and "a socket" in status["sock.yaml"][1]
    assert f"{specs / 'pipe.yaml'}: skipped: not a regular file (a FIFO)" in proc.stderr
    cases = {Path(c.get("name")).name: c for c in ET.parse(out / "j.xml").getroot().iter("testcase")}
    assert cases["pipe.yaml"].find("skipped") is not None
    given = subprocess.run([*CSYNTH, "batch", str(specs / "pipe.yaml"), "--out", str(out)],
                           capture_output=True, text=True, timeout=HANG)
    assert given.returncode == 2 and "not a regular file (a FIFO)" in given.stderr
    assert len(given.stderr.splitlines()) == 1
    assert declared_kind(str(specs / "pipe.yaml")) is None  # the parent never opens it


# --- statuses ---------------------------------------------------------------------------------

def test_an_output_that_cannot_be_written_is_an_io_error(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "a.yaml").write_text("mechanism: serial\n" + PAPER_C)
    (specs / "b.yaml").write_text("mechanism: serial\n" + PAPER_C)
    out = tmp_path / "out"
    (out / "b.mechanism.yaml").mkdir(parents=True)  # in the way of b's file, as a full disk would be
    res = CliRunner().invoke(app, ["batch", str(specs), "--out", str(out), "--jobs", "1", "--report",
                                   str(out / "r.json"), "--junit", str(out / "j.xml")])
    assert res.exit_code == 1
    report = json.loads((out / "r.json").read_text())
    assert (report["realized"], report["io_error"], report["invalid"]) == (1, 1, 0)
    assert any("realized" in line and "io error" in line for line in res.stderr.splitlines())  # the table
    cases = {Path(c.get("name")).name: c for c in ET.parse(out / "j.xml").getroot().iter("testcase")}
    assert cases["b.yaml"].find("error").get("type") == "io error" and cases["b.yaml"].find("failure") is None


# --- bounded work ------------------------------------------------------------------------------

def test_a_spec_beyond_the_work_budget_is_exit_3_with_the_reason(tmp_path):
    spec = tmp_path / "big.yaml"
    spec.write_text(f"mechanism: parallel\nstiffness:\n  - [6.0, -4.0, 2.0]\n  - [-4.0, 12.0, 10.0]\n"
                    f"  - [2.0, 10.0, 18.0]\nworkspace: {{polygon: {json.dumps(_polygon(256))}}}\n"
                    "samples: 1000000\n")
    proc = subprocess.run([*CSYNTH, "parallel", str(spec), "--no-svg", "-o", str(tmp_path / "m.yaml")],
                          capture_output=True, text=True, timeout=HANG)
    assert proc.returncode == 3, proc.stderr
    assert proc.stderr.startswith(f"{spec}: samples: the search would test 9000000 candidates against a "
                                  "workspace of 256 vertices")
    assert "work budget" in proc.stderr and "at most 8680" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert not (tmp_path / "m.yaml").exists()


def test_check_budget_counts_candidates_times_vertices():
    from compliance_synth.synthesis import objectives as O
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.geometry.workspace import box, disk, polygon

    square, ring = box((-1, -1), (1, 1)), polygon(_polygon(100))
    for ws, vertices in ((square, 4), (ring, 100), (disk((0, 0), 1), 1)):
        fits = O.WORK_BUDGET // vertices
        errors = [None, ValueError("kept")]
        O.check_budget(fits, ws, errors)
        assert errors[0] is None
        O.check_budget(fits + 1, ws, errors)
        assert isinstance(errors[0], NoMechanismError) and isinstance(errors[1], ValueError)
    errors = [None]
    O.check_budget(9_000_000, None, errors)  # samples: 1000000 without a workspace fits
    assert errors == [None]
    O.check_budget(10 ** 12, None, errors)  # without a workspace the budget applies too
    assert isinstance(errors[0], NoMechanismError)


def _cases():
    C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    K = np.linalg.inv(C)
    K = 0.5 * (K + K.T)
    star = [[(3 if k % 2 == 0 else 1.2) * np.cos(k * np.pi / 8), (3 if k % 2 == 0 else 1.2) * np.sin(k * np.pi / 8)]
            for k in range(16)]
    from compliance_synth.geometry.workspace import box, disk, polygon

    for ws in (box((-3, -3), (3, 3)), disk((0, 0), 2.5), polygon(_polygon(40, 2.5, (-0.5, 0.3))), polygon(star)):
        for obj in (None, "compact", "robust"):
            yield cs.synthesize_serial, np.stack([C, 2 * C]), ws, obj
            yield cs.synthesize_parallel, np.stack([K, 0.5 * K]), ws, obj


def test_chunks_change_no_number(monkeypatch):
    """Candidates evaluated a few at a time give exactly the numbers of one evaluation."""
    from compliance_synth.synthesis import objectives as O
    from compliance_synth.geometry import workspace as W

    def run():
        got = []
        for f, M, ws, obj in _cases():
            r = f(M, workspace=ws, objective=obj, samples=120, seed=5)
            got += [r.ok] + ([r.positions, r.compliances] if f is cs.synthesize_serial
                             else [r.points, r.directions, r.stiffnesses])
        return got

    whole = run()
    monkeypatch.setattr(O, "CHUNK_UNITS", 2000)
    monkeypatch.setattr(W, "CHUNK_UNITS", 300)
    for a, b in zip(whole, run(), strict=True):
        np.testing.assert_array_equal(a, b)


def _chord_reference(ws, p, d):
    """Workspace.chord as it was before the crossings were counted (every piece tested)."""
    V = ws.vertices
    a, e = V, np.roll(V, -1, axis=0) - V
    den = d[..., None, 0] * e[:, 1] - d[..., None, 1] * e[:, 0]
    rx, ry = a[:, 0] - p[..., None, 0], a[:, 1] - p[..., None, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (rx * e[:, 1] - ry * e[:, 0]) / den
        s = (rx * d[..., None, 1] - ry * d[..., None, 0]) / den
    t = np.sort(np.where((np.abs(den) > 0) & (s >= 0) & (s <= 1), t, np.nan), axis=-1)
    lo, hi = t[..., :-1], t[..., 1:]
    mid = 0.5 * (lo + hi)
    inside = ws.contains(p[..., None, :] + mid[..., None] * d[..., None, :])
    length = np.where(inside & np.isfinite(mid), hi - lo, 0.0)
    k = np.argmax(length, axis=-1)
    t0 = np.take_along_axis(lo, k[..., None], -1)[..., 0]
    t1 = np.take_along_axis(hi, k[..., None], -1)[..., 0]
    hit = np.take_along_axis(length, k[..., None], -1)[..., 0] > 0
    return (np.where(hit[..., None], p + t0[..., None] * d, np.nan), np.where(hit[..., None], p + t1[..., None] * d, np.nan),
            np.where(hit, t1 - t0, 0.0))


def test_chords_are_those_of_testing_every_piece(monkeypatch):
    from compliance_synth.geometry import workspace as W

    rng = np.random.default_rng(21)
    comb = [[-3, -3], [3, -3], [3, 3]] + [[x, 3 if i % 2 else -2] for i, x in enumerate(np.linspace(2.5, -2.5, 12))] \
        + [[-3, 3]]
    monkeypatch.setattr(W, "CHUNK_UNITS", 500)
    for ws in (W.polygon(_polygon(7)), W.polygon(comb), W.box((-1, -1), (1, 1))):
        p = rng.uniform(-4, 4, size=(300, 2))
        p[:20] = ws.vertices[rng.integers(0, len(ws.vertices), 20)]  # lines through vertices
        phi = rng.uniform(0, np.pi, 300)
        d = np.stack([np.cos(phi), np.sin(phi)], -1)
        d[20:40] = [1.0, 0.0]  # along edges
        for got, want in zip(ws.chord(p, d), _chord_reference(ws, p, d), strict=True):
            np.testing.assert_array_equal(got, want)


def test_candidate_evaluation_memory_is_bounded():
    """A large round against a 256-vertex polygon: numpy's temporaries (tracked by tracemalloc)
    stay far below what one evaluation of the whole round would take (~1 GB here)."""
    import tracemalloc

    from compliance_synth.behaviour import duality
    from compliance_synth.synthesis import objectives as O
    from compliance_synth.behaviour.frames import normalization
    from compliance_synth.geometry.workspace import polygon

    C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    n = normalization(C[None], "compliance")
    rng = np.random.default_rng(0)
    E = rng.normal(size=(1, 12000, 5, 3))
    ws = polygon(_polygon(256))
    tracemalloc.start()
    try:
        O.within_workspace(duality.SERIAL, n, E, ws)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 256 * 2 ** 20, peak


def test_the_compact_objective_counts_its_points_in_the_budget():
    """compact finds a smallest enclosing circle per candidate (work like points⁴): eight springs'
    sixteen attachment points with samples: 1000000 are refused at once, as a 256-vertex polygon is."""
    from compliance_synth.synthesis import objectives as O
    from compliance_synth.errors import NoMechanismError

    assert O.compact_units(5) == 1 and O.compact_units(10) == 16 and O.compact_units(16) == 105
    errors = [None]
    O.check_budget(9_000_000, None, errors, "compact", 16)
    assert isinstance(errors[0], NoMechanismError) and "at most 21164" in str(errors[0])
    errors = [None]
    O.check_budget(9 * 21164, None, errors, "compact", 16)
    assert errors == [None]
    errors = [None]
    O.check_budget(9_000_000, None, errors, "spread", 16)  # spread: one unit a candidate
    assert errors == [None]
