"""One way through the house — a spec's target is validated and normalized once, and
every later layer (synthesis, the verifier, the quality report, the file, the diagram) uses that
one normalization (compliance_synth.behaviour.target.Target, compliance_synth.design.mechanism.Mechanism)."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import compliance_synth as cs
import compliance_synth.behaviour.frames as frames
from compliance_synth.cli.pipeline import synthesize_spec

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture
def normalizations(monkeypatch):
    """Counts every normalization (frames.normalization computes through _normalization_unit_scale,
    looked up in the module at each call, so every importer's calls are counted)."""
    calls = []
    real = frames._normalization_unit_scale

    def counted(M, form):
        calls.append(form)
        return real(M, form)

    monkeypatch.setattr(frames, "_normalization_unit_scale", counted)
    return calls


@pytest.mark.parametrize("name", ["paper-serial", "paper-parallel", "rcc-peg-tip", "gripper-pad",
                                  "camera-isolation-mount"])
def test_one_spec_normalizes_its_target_once(name, normalizations):
    """rcc-peg-tip and gripper-pad give the other form (stiffness for serial, compliance for
    parallel): converted through the one normalization, not normalized again."""
    out = synthesize_spec(EXAMPLES / f"{name}.yaml", None, svg=True)
    assert out.status == "realized", out.message
    assert len(normalizations) == 1, normalizations


def test_verifying_a_file_normalizes_its_target_once(tmp_path, normalizations):
    src = Path(__file__).resolve().parent.parent / "docs" / "paper-parallel.mechanism.yaml"
    shutil.copy(src, tmp_path / "m.yaml")
    report = cs.verify(tmp_path / "m.yaml")
    assert report["realized"] and report["quality"] is not None
    assert len(normalizations) == 1, normalizations


def test_the_file_is_built_from_the_mechanism_it_describes():
    """What is written is the Mechanism's numbers, read back to the same floats."""
    from compliance_synth.design.mechanism import from_synthesis
    from compliance_synth.service.documents import mechanism_texts
    from compliance_synth.schemas.mechanism import validate_mechanism
    from compliance_synth.schemas.yaml_loader import load_yaml_bytes

    r = cs.synthesize_parallel([[6, -4, 2], [-4, 12, 10], [2, 10, 18]], seed=3)
    mech = from_synthesis(r)
    text, _, report = mechanism_texts(mech, svg=False)
    back = validate_mechanism(load_yaml_bytes(text.encode()), "m")
    assert (back.geometry == mech.geometry).all()
    assert (back.values == mech.values).all()
    assert back.attachment_list() == mech.attachment_list()
    assert back.extra["achieved"]["error"] == report.verification.epsilon


@pytest.mark.parametrize("name", ["paper-serial", "paper-parallel", "rcc-peg-in-hole", "flexure-stage-mm"])
def test_a_file_read_and_written_again_is_the_same_bytes(name, tmp_path):
    """file -> Mechanism (the reader) -> document (the writer, achieved and quality recomputed):
    the same bytes as the file synthesis wrote."""
    from compliance_synth.cli.main import app
    from compliance_synth.service.documents import mechanism_texts
    from compliance_synth.schemas.mechanism import load_mechanism
    from typer.testing import CliRunner

    out = tmp_path / f"{name}.mechanism.yaml"
    r = CliRunner().invoke(app, [_kind_of(name), str(EXAMPLES / f"{name}.yaml"), "-o", str(out), "--no-svg"])
    assert r.exit_code == 0, r.output
    mech = load_mechanism(out)
    text, _, _ = mechanism_texts(mech, svg=False)
    assert text == out.read_text(encoding="utf-8")


def _kind_of(name):
    """The command of an example spec (its ``mechanism:``)."""
    import yaml

    return yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text(encoding="utf-8"))["mechanism"]


@pytest.mark.parametrize("name", ["paper-serial", "paper-parallel", "rcc-peg-in-hole"])
def test_one_spec_is_validated_once(name, monkeypatch):
    """The command line's path enters the spec models once (the loader); the engine takes the
    validated fixed/construction blocks as they are (options.SpecBlock), while the Python API
    validates plain data with the same models (schemas/arguments.py)."""
    from compliance_synth.schemas import arguments as arguments_module, spec as spec_module

    calls = []
    real = spec_module.validate_spec
    counted = lambda *a, **k: calls.append(a[2]) or real(*a, **k)  # noqa: E731
    monkeypatch.setattr(spec_module, "validate_spec", counted)
    monkeypatch.setattr(arguments_module, "validate_spec", counted)  # the API's plain data, by the same check
    out = synthesize_spec(EXAMPLES / f"{name}.yaml", None, svg=False)
    assert out.status == "realized", out.message
    assert calls == [str(EXAMPLES / f"{name}.yaml")], calls
    calls.clear()
    cs.synthesize_serial([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]],
                         fixed={"J1": (-2, -2)}, seed=0)
    assert calls == ["<arguments>"]
