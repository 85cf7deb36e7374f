"""A command line that fits users' habits — help, version, completion, quiet/verbose,
several files for verify, a closed or full stdout, misspelt keys and the wrong kind of file."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = ["serial", "parallel", "verify", "draw", "schema", "batch", "classify"]
USAGE = {"serial": "[OPTIONS] SPEC", "parallel": "[OPTIONS] SPEC", "verify": "[OPTIONS] MECH...",
         "draw": "[OPTIONS] MECH", "schema": "[OPTIONS]", "batch": "[OPTIONS] PATH...", "classify": "[OPTIONS] SPEC"}
FLAGS = ["--no-svg", "--quiet", "--verbose", "--help", "--json", "--version"]
C_GOOD = "compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"


def _help(*args):
    res = CliRunner().invoke(app, list(args), env={"COLUMNS": "120", "TERM": "dumb"})
    assert res.exit_code == 0, res.output
    return res.output


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_every_help_has_a_conventional_usage_line_and_no_flag_metavar(command, flag):
    text = _help(command, flag)
    assert f"Usage: csynth {command} {USAGE[command]}" in text, text
    assert "{" not in text.split("Usage:")[1].splitlines()[0]
    for line in text.splitlines():
        for name in FLAGS:
            if re.search(rf"(^|[│\s]){re.escape(name)}\s", line):
                assert not re.search(r"<\w[\w ]*>", line), line  # e.g. <bool>, <path>
        assert not re.search(r"<\w+\[|<bool>", line), line  # no Python annotation: <list[Path]>
    assert "Example: csynth" in text


def test_the_root_help_and_version():
    text = _help("-h")
    assert "Usage: csynth [OPTIONS] COMMAND [ARGS]..." in text
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["dynamic"] == ["version"]  # read from the one literal in the package
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "compliance_synth.__version__"}
    from importlib.metadata import version as installed

    version = installed("csynth")
    import compliance_synth

    assert version == compliance_synth.__version__
    for flag in ("--version", "-V"):
        res = CliRunner().invoke(app, [flag])
        assert res.exit_code == 0 and res.output.strip() == f"csynth {version}"


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completion_completes_a_command():
    csynth = Path(sys.executable).parent / "csynth"
    if not csynth.exists():
        pytest.skip("the console script is not installed beside this Python")
    script = (f'source <("{csynth}" --show-completion bash); COMP_WORDS=(csynth ser); COMP_CWORD=1; '
              f'_csynth_completion csynth; printf "%s\\n" "${{COMPREPLY[@]}}"')
    env = {**os.environ, "PATH": f"{csynth.parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, env=env, timeout=60)
    assert proc.stdout.split() == ["serial"], proc.stdout + proc.stderr


@pytest.fixture()
def two_mechanisms(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.yaml").write_text(C_GOOD)
    assert CliRunner().invoke(app, ["serial", "a.yaml", "--no-svg", "-q"]).exit_code == 0
    good = tmp_path / "a.mechanism.yaml"
    bad = tmp_path / "bad.mechanism.yaml"
    bad.write_text(good.read_text().replace("compliance: 0.", "compliance: 1.", 1))
    return good, bad


def test_quiet_prints_nothing_and_verbose_prints_choices(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.yaml").write_text(C_GOOD)
    res = CliRunner().invoke(app, ["serial", "a.yaml", "--no-svg", "-q"])
    assert res.exit_code == 0 and res.stdout == "" and res.stderr == ""
    res = CliRunner().invoke(app, ["serial", "a.yaml", "--no-svg", "-v"])
    assert res.exit_code == 0 and "realized" in res.stdout
    assert "seed 0" in res.stderr and "degeneracy" in res.stderr and " s" in res.stderr
    res = CliRunner().invoke(app, ["serial", "a.yaml", "-q", "-v"])
    assert res.exit_code == 2


def test_verify_takes_several_files(two_mechanisms, tmp_path):
    good, bad = two_mechanisms
    res = CliRunner().invoke(app, ["verify", str(good), str(bad)])
    assert res.exit_code == 1, res.output
    assert res.stdout.count("NOT REALIZED") == 1 and res.stdout.count("REALIZED") == 2
    res = CliRunner().invoke(app, ["verify", str(good), str(bad), "--json"])
    reports = json.loads(res.stdout)
    assert isinstance(reports, list) and [r["realized"] for r in reports] == [True, False]
    one = json.loads(CliRunner().invoke(app, ["verify", str(good), "--json"]).stdout)
    assert isinstance(one, dict) and one["realized"]
    res = CliRunner().invoke(app, ["verify", str(tmp_path / "missing.yaml"), "--json"])
    assert res.exit_code == 2 and json.loads(res.stdout)["exit_code"] == 2  # its entry: {file, error, exit_code}
    res = CliRunner().invoke(app, ["verify", str(good), str(tmp_path / "missing.yaml"), str(bad)])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1  # the highest status: 2 over 1 over 0


def test_a_closed_or_full_stdout_is_one_line_at_most(two_mechanisms):
    good, _ = two_mechanisms
    cmd = [sys.executable, "-c", "from compliance_synth.cli.main import main; main()", "verify", str(good), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader has gone (`| head -0`)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) in (141, 2) and len(err.splitlines()) <= 1 and "Traceback" not in err, err
    if os.path.exists("/dev/full"):
        with open("/dev/full", "w") as full:
            proc = subprocess.run(cmd, stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
        assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1, proc.stderr
        assert "cannot write to standard output" in proc.stderr


MISSPELT = [  # (spec text, field reported, suggestion)
    ("complience: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", "complience", "compliance"),
    ("stifness: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", "stifness", "stiffness"),
    ("Compliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", "Compliance", "compliance"),
    (C_GOOD + "sed: 3\n", "sed", "seed"),
    (C_GOOD + "seeds: 3\n", "seeds", "seed"),
    (C_GOOD + "fixd: {J1: [0, 0]}\n", "fixd", "fixed"),
    (C_GOOD + "fixes: {J1: [0, 0]}\n", "fixes", "fixed"),
    (C_GOOD + "unit: {length: m, force: N}\n", "unit", "units"),
    (C_GOOD + "units: {lenght: m, force: N}\n", "units.lenght", "length"),
    (C_GOOD + "units: {length: m, froce: N}\n", "units.froce", "force"),
    (C_GOOD + "units: {length: m, forces: N}\n", "units.forces", "force"),
    (C_GOOD + "objectve: compact\n", "objectve", "objective"),
    (C_GOOD + "objectives: compact\n", "objectives", "objective"),
    (C_GOOD + "sample: 100\n", "sample", "samples"),
    (C_GOOD + "samles: 100\n", "samles", "samples"),
    (C_GOOD + "workspce: {disk: {centre: [0, 0], radius: 3}}\n", "workspce", "workspace"),
    (C_GOOD + "workspace: {disc: {centre: [0, 0], radius: 3}}\n", "workspace.disc", "disk"),
    (C_GOOD + "workspace: {disk: {center: [0, 0], radius: 3}}\n", "workspace.disk.center", "centre"),
    (C_GOOD + "workspace: {disk: {centre: [0, 0], radus: 3}}\n", "workspace.disk.radus", "radius"),
    (C_GOOD + "workspace: {polygn: [[0, 0], [1, 0], [0, 1]]}\n", "workspace.polygn", "polygon"),
    (C_GOOD + "constrution: {J5: [0, 0]}\n", "constrution", "construction"),
    (C_GOOD + "construction: {l12: {piont: [0, 0], direction: [1, 0]}}\n", "construction.l12.piont", "point"),
    (C_GOOD + "construction: {l12: {point: [0, 0], directon: [1, 0]}}\n", "construction.l12.directon", "direction"),
    (C_GOOD + "construction: {l14: {dirction: [1, 0]}}\n", "construction.l14.dirction", "direction"),
    (C_GOOD + "mechansim: serial\n", "mechansim", "mechanism"),
    (C_GOOD + "mechanisms: serial\n", "mechanisms", "mechanism"),
    ("mechanism: parallel\nstiffness: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nmin_spring_lenght: 2\n",
     "min_spring_lenght", "min_spring_length"),
    ("mechanism: parallel\nstiffness: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nmin-spring-length: 2\n",
     "min-spring-length", "min_spring_length"),
    ("mechanism: parallel\nstiffness: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nfixed: {S1: {pont: [0, 0], direction: [1, 0]}}\n",
     "fixed.S1.pont", "point"),
    ("mechanism: parallel\nstiffness: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nfixed: {S1: {point: [0, 0], direktion: [1, 0]}}\n",
     "fixed.S1.direktion", "direction"),
]


@pytest.mark.parametrize("text, field, suggestion", MISSPELT)
def test_a_misspelt_key_gets_the_closest_valid_key(tmp_path, monkeypatch, text, field, suggestion):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(text)
    kind = "parallel" if "stiffness" in text or "stifness" in text else "serial"
    res = CliRunner().invoke(app, [kind, "s.yaml", "--no-svg"])
    assert res.exit_code == 2
    assert f"{field}: unknown key (did you mean `{suggestion}`?)" in res.stderr, res.stderr


def test_the_wrong_kind_of_file_names_the_command(two_mechanisms, tmp_path):
    good, _ = two_mechanisms
    res = CliRunner().invoke(app, ["serial", str(good), "--no-svg"])
    assert res.exit_code == 2 and "this is a mechanism file" in res.stderr and "csynth verify" in res.stderr
    res = CliRunner().invoke(app, ["verify", str(tmp_path / "a.yaml")])
    assert res.exit_code == 2 and "this is a spec" in res.stderr and "csynth serial" in res.stderr
    res = CliRunner().invoke(app, ["draw", str(tmp_path / "a.yaml")])
    assert res.exit_code == 2 and "this is a spec" in res.stderr


def test_specific_messages(tmp_path, monkeypatch, two_mechanisms):
    """A spring length no workspace segment reaches, a self-intersecting polygon (its crossing
    edges named), a --tol finer than the file's own floats, and workspace sizes in the spec's units."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text("mechanism: parallel\nstiffness: [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]\n"
                                     "workspace: {disk: {centre: [0, 0], radius: 1}}\nmin_spring_length: 3\n")
    res = CliRunner().invoke(app, ["parallel", "p.yaml", "--no-svg"])
    assert res.exit_code == 3 and "min_spring_length 3 is longer than any segment inside the workspace" in res.stderr
    (tmp_path / "b.yaml").write_text(C_GOOD + "workspace: {polygon: [[0, 0], [2, 2], [2, 0], [0, 2]]}\n")
    res = CliRunner().invoke(app, ["serial", "b.yaml", "--no-svg"])
    assert res.exit_code == 2 and "self-intersecting: edge 0–1 crosses edge 2–3" in res.stderr
    (tmp_path / "c.yaml").write_text(C_GOOD + "workspace: {polygon: [[-3, -3], [3, -3], [3, 3], [-3, 3], [-3, -3]]}\n")
    assert CliRunner().invoke(app, ["serial", "c.yaml", "--no-svg"]).exit_code == 0  # closed, not crossing
    good, _ = two_mechanisms
    res = CliRunner().invoke(app, ["verify", str(good), "--tol", "1e-20"])
    assert res.exit_code == 1 and "finer than τ" in res.stdout and "realizes its target" in res.stdout
    (tmp_path / "w.yaml").write_text("compliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                                     "workspace: {box: {min: [-0.1, -0.1], max: [0.1, 0.1]}}\n")
    res = CliRunner().invoke(app, ["serial", "w.yaml", "--no-svg"])
    assert res.exit_code == 3 and "impossible: no serial chain fits" in res.stderr, res.stderr
    assert "the workspace measures 0.2 across [0.141 ℓ]" in res.stderr, res.stderr


def test_warnings_reach_the_user_and_the_svg_goes_beside_the_mechanism(tmp_path, monkeypatch):
    """The paper's Sec. 6.2 mechanism is degenerate by its own definition: the
    warning is a line on stderr after the result line (-q silences it), in batch's report and in
    JUnit; without --svg the diagram goes beside -o with its stem."""
    import xml.etree.ElementTree as ET

    monkeypatch.chdir(tmp_path)
    spec = ROOT / "examples" / "paper-parallel.yaml"
    (tmp_path / "o").mkdir()
    res = CliRunner().invoke(app, ["parallel", str(spec), "-o", "o/pp.mechanism.yaml"])
    assert res.exit_code == 0 and "wrote o/pp.mechanism.yaml and o/pp.svg" in res.stdout
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["pp.mechanism.yaml", "pp.svg"]
    assert [ln for ln in res.stderr.splitlines() if ": warning: degenerate configuration" in ln], res.stderr
    res = CliRunner().invoke(app, ["parallel", str(spec), "-o", "o/pp.mechanism.yaml", "-q"])
    assert res.exit_code == 0 and res.stdout == "" and res.stderr == ""
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "pp.yaml").write_text(spec.read_text())
    res = CliRunner().invoke(app, ["batch", "in", "--out", "b", "--no-svg", "--report", "r.json", "--junit", "j.xml",
                                   "--jobs", "1"])
    assert res.exit_code == 0, res.stderr
    entry = json.loads((tmp_path / "r.json").read_text())["results"][0]
    assert any("degenerate configuration" in w for w in entry["warnings"])
    case = ET.parse(tmp_path / "j.xml").getroot().find("testsuite").find("testcase")
    assert "warning: degenerate configuration" in case.find("system-out").text
    assert case.find("properties/property").get("name") == "warning"


def test_stdout_stdin_symlinks_and_fifos(tmp_path, monkeypatch):
    """`-o -` pipes a mechanism into `verify -`; a symlinked output keeps its link
    and updates its target; a FIFO output receives the file and stays a FIFO; a folder is exit 2."""
    import stat
    import threading

    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.yaml").write_text(C_GOOD)
    csynth = [sys.executable, "-c", "from compliance_synth.cli.main import main; main()"]
    producer = subprocess.Popen([*csynth, "serial", "a.yaml", "-o", "-"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, cwd=tmp_path)
    consumer = subprocess.run([*csynth, "verify", "-"], stdin=producer.stdout, capture_output=True, text=True,
                              cwd=tmp_path, timeout=120)
    producer.stdout.close()
    assert producer.wait(timeout=120) == 0 and consumer.returncode == 0, consumer.stderr
    assert "wrote stdout" in producer.stderr.read().decode() and "REALIZED" in consumer.stdout
    assert sorted(os.listdir(tmp_path)) == ["a.yaml"]  # no SVG unless --svg names one, no file "-"

    (tmp_path / "real").mkdir()
    (tmp_path / "real" / "m.yaml").write_text("old\n")
    (tmp_path / "link.yaml").symlink_to(tmp_path / "real" / "m.yaml")
    res = CliRunner().invoke(app, ["serial", "a.yaml", "-o", "link.yaml", "--no-svg"])
    assert res.exit_code == 0, res.stderr
    assert (tmp_path / "link.yaml").is_symlink() and "joints:" in (tmp_path / "real" / "m.yaml").read_text()

    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    got = {}
    reader = threading.Thread(target=lambda: got.setdefault("text", fifo.read_text()))
    reader.start()
    res = CliRunner().invoke(app, ["serial", "a.yaml", "-o", str(fifo), "--no-svg"])
    reader.join(timeout=60)
    assert res.exit_code == 0 and "joints:" in got.get("text", "") and stat.S_ISFIFO(os.stat(fifo).st_mode)

    (tmp_path / "folder.yaml").mkdir()
    res = CliRunner().invoke(app, ["serial", "a.yaml", "-o", "folder.yaml", "--no-svg"])
    assert res.exit_code == 2 and "is a folder" in res.stderr


def test_fewer_designs_than_asked_are_written_with_a_warning(tmp_path, monkeypatch):
    """--designs N that finds k < N writes the k found (exit 0) and says how many,
    suggesting a larger samples: budget (a box with a fixed joint: a disk's or a polygon's misses
    without fixed joints are built, on the circle or from the moments)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.yaml").write_text("compliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nsamples: 2\n"
                                     "fixed: {J1: [0.5, 0.0]}\nworkspace: {box: {min: [-4, -4], max: [4, 4]}}\n")
    res = CliRunner().invoke(app, ["serial", "f.yaml", "--designs", "8", "--no-svg"])
    assert res.exit_code == 0, res.stderr
    written = sorted(p.name for p in tmp_path.glob("f*.mechanism.yaml"))
    k = len(written)
    assert 1 <= k < 8 and written[0] == "f-2.mechanism.yaml" and "f.mechanism.yaml" in written
    assert f"only {k} of the 8 designs asked" in res.stderr and "raise samples:" in res.stderr


def test_quiet_on_every_command_that_prints_a_result(tmp_path):
    """-q prints errors only: draw and schema too (-q/-v were on three commands)."""
    mech = ROOT / "docs" / "paper-serial.mechanism.yaml"
    for args in (["draw", str(mech), "-o", str(tmp_path / "d.svg"), "-q"], ["schema", "--out", str(tmp_path), "-q"]):
        res = CliRunner().invoke(app, args)
        assert res.exit_code == 0 and res.output == "", (args, res.output)
    assert (tmp_path / "d.svg").exists() and (tmp_path / "spec.schema.json").exists()


def test_batch_quiet_prints_the_failures_only(tmp_path):
    """batch -q: no header, no table; a failing spec's line (and the exit status) as without -q."""
    good = tmp_path / "in" / "good.yaml"
    good.parent.mkdir()
    good.write_text((ROOT / "examples" / "paper-serial.yaml").read_text())
    res = subprocess.run([sys.executable, "-m", "compliance_synth.cli.main", "batch", "-q", str(good.parent),
                          "--out", str(tmp_path / "o1"), "--jobs", "1"], capture_output=True, text=True)
    assert (res.returncode, res.stdout, res.stderr) == (0, "", "")
    (good.parent / "bad.yaml").write_text(good.read_text() + "foo: 1\n")
    res = subprocess.run([sys.executable, "-m", "compliance_synth.cli.main", "batch", "-q", str(good.parent),
                          "--out", str(tmp_path / "o2"), "--jobs", "1"], capture_output=True, text=True)
    assert res.returncode == 1 and res.stderr == f"1 failed:\n{good.parent / 'bad.yaml'}: foo: unknown key\n"
    assert (tmp_path / "o2" / "good.mechanism.yaml").exists()


@pytest.mark.parametrize("shell, first", [("bash", "_csynth_completion()"), ("zsh", "#compdef csynth"),
                                          ("fish", "complete --command csynth")])
def test_completion_is_for_the_shell_named(shell, first):
    res = CliRunner().invoke(app, ["--show-completion", shell])
    assert res.exit_code == 0 and res.output.lstrip().startswith(first), res.output[:80]
    res = CliRunner().invoke(app, ["--show-completion", "tcsh"])
    assert res.exit_code == 2 and "expected one of bash, zsh, fish, powershell, pwsh" in res.stderr


def test_a_device_output_gets_no_diagram_beside_it(tmp_path, monkeypatch):
    """-o /dev/null writes the mechanism there and no /dev/null.svg; -v says it drew nothing."""
    import os

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(C_GOOD)
    existed = os.path.exists("/dev/null.svg")
    res = CliRunner().invoke(app, ["serial", "s.yaml", "-o", "/dev/null", "-v"])
    assert res.exit_code == 0 and "wrote /dev/null" in res.stdout and ".svg" not in res.stdout
    assert os.path.exists("/dev/null.svg") == existed
    assert "synthesized and verified in" in res.stderr and "drawn" not in res.stderr
    res = CliRunner().invoke(app, ["serial", "s.yaml", "-o", "m.yaml", "--no-svg", "-v"])
    assert "synthesized and verified in" in res.stderr and "drawn" not in res.stderr


def test_verify_json_has_one_entry_per_file(tmp_path):
    """An unreadable file among others: its entry says why ({file, error, exit_code}); one file alone too."""
    import json

    (tmp_path / "s.yaml").write_text(C_GOOD)
    assert CliRunner().invoke(app, ["serial", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "m.yaml"),
                                    "--no-svg"]).exit_code == 0
    (tmp_path / "bad.yaml").write_text("x: [\n")
    res = CliRunner().invoke(app, ["verify", str(tmp_path / "m.yaml"), str(tmp_path / "bad.yaml"), "--json"])
    entries = json.loads(res.stdout)
    assert res.exit_code == 2 and len(entries) == 2 and entries[0]["realized"] is True
    assert entries[1] == {"file": str(tmp_path / "bad.yaml"), "exit_code": 2,
                          "error": "YAML error at line 2, column 1: did not find expected node content"}
    res = CliRunner().invoke(app, ["verify", str(tmp_path / "bad.yaml"), "--json"])
    assert res.exit_code == 2 and json.loads(res.stdout)["exit_code"] == 2
