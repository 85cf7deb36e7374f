"""The installed package: one top-level import name, ``compliance_synth``.

The folders ``cli/`` and ``schemas/`` stay where the design card puts them and are installed as
``compliance_synth.cli`` and ``compliance_synth.schemas`` (pyproject's package-dir mapping).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built from a copy of the sources (the build leaves nothing in the checkout)."""
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    for name in ("compliance_synth", "cli", "schemas"):
        shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(out), str(src)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (path,) = out.glob("csynth-*.whl")
    return path


def test_the_wheel_installs_one_import_name(wheel):
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        tops = {n.split("/")[0] for n in names}
        meta = next(t for t in tops if t.endswith(".dist-info"))
        assert tops == {"compliance_synth", meta}
        assert "compliance_synth/cli/main.py" in names and "compliance_synth/schemas/spec.py" in names
        assert "compliance_synth/schemas/spec.schema.json" in names
        entry = zf.read(f"{meta}/entry_points.txt").decode()
        assert "csynth = compliance_synth.cli.main:main" in entry
        if f"{meta}/top_level.txt" in names:
            assert zf.read(f"{meta}/top_level.txt").decode().split() == ["compliance_synth"]


def test_import_cli_fails_where_only_the_wheel_is(wheel, tmp_path):
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(site)
    env = {"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}
    ok = subprocess.run([sys.executable, "-c", "import compliance_synth.cli.main, compliance_synth.schemas.spec"],
                        cwd=tmp_path, env=env, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    for name in ("cli", "schemas"):
        proc = subprocess.run([sys.executable, "-c", f"import {name}"], cwd=tmp_path, env=env,
                              capture_output=True, text=True)
        assert proc.returncode != 0 and "No module named" in proc.stderr, name


def test_the_wheel_holds_every_source_module(wheel):
    """Every module of the source tree is in the wheel (an explicit package list misses a new
    subpackage: compliance_synth.spatial was left out, so `csynth classify` of a 6×6 spec failed
    where only the wheel was installed)."""
    want = {f"compliance_synth/{p.relative_to(ROOT / 'compliance_synth').as_posix()}"
            for p in (ROOT / "compliance_synth").rglob("*.py") if "__pycache__" not in p.parts}
    want |= {f"compliance_synth/{top}/{p.relative_to(ROOT / top).as_posix()}"
             for top in ("cli", "schemas") for p in (ROOT / top).rglob("*.py") if "__pycache__" not in p.parts}
    with zipfile.ZipFile(wheel) as zf:
        missing = sorted(want - set(zf.namelist()))
    assert not missing, missing
