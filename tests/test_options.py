"""One options type: SynthesisOptions, validated once when made, with the same messages from a spec
file and from the API's keywords; the engine takes it and never validates it again."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.design import options as options_module
from compliance_synth.cli.main import app
from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.errors import SpecError
from compliance_synth.design.options import SynthesisOptions

C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]

# (kind, the spec's extra YAML, the same as API keywords, the message both must give)
CASES = [
    ("serial", "samples: 2000000", {"samples": 2_000_000}, "samples: "),
    ("serial", "objective: fastest", {"objective": "fastest"}, "objective: "),
    ("serial", "min_clearance: -1", {"min_clearance": -1.0}, "min_clearance: must be a positive finite length, got -1.0"),
    ("parallel", "min_spring_length: 0", {"min_spring_length": 0.0},
     "min_spring_length: must be a positive finite length, got 0.0"),
    ("serial", "fixed: {J7: [0, 0]}", {"fixed": {"J7": [0, 0]}}, "fixed.J7: unknown joint (expected J1..J5)"),
    ("parallel", "components: 4\nfixed: {S5: {point: [0, 0], direction: [1, 0]}}",
     {"components": 4, "fixed": {"S5": {"point": [0, 0], "direction": [1, 0]}}},
     "fixed.S5: unknown spring (expected S1..S4 with components 4)"),
    ("serial", "components: 3\nfixed: {J1: [0, 0], J2: [1, 0], J3: [0, 1]}",
     {"components": 3, "fixed": {"J1": [0, 0], "J2": [1, 0], "J3": [0, 1]}},
     "fixed: at most 2 of the 3 joints can be fixed (one must stay free), got 3"),
    ("serial", "construction: {J5: [2, -2]}\nsamples: 64", {"construction": {"J5": [2, -2]}, "samples": 64},
     "construction: explicit construction choices cannot be combined with samples"),
    ("serial", "construction: {J5: [2, -2]}\ncomponents: 4", {"construction": {"J5": [2, -2]}, "components": 4},
     "construction: the paper's explicit construction (Secs. 5.1-5.3) is for five components"),
]


@pytest.mark.parametrize("kind, yaml_extra, keywords, message", CASES)
def test_a_spec_file_and_the_api_get_the_same_message(tmp_path, kind, yaml_extra, keywords, message):
    form, matrix = ("compliance", C) if kind == "serial" else ("stiffness", K)
    (tmp_path / "s.yaml").write_text(f"{form}: {matrix}\n{yaml_extra}\n")
    res = CliRunner().invoke(app, [kind, str(tmp_path / "s.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 2 and res.stderr.startswith(f"{tmp_path / 's.yaml'}: {message}"), res.stderr
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    with pytest.raises(SpecError) as info:
        synth(matrix, **keywords)
    assert str(info.value).startswith(message)
    # the CLI's line is the API's message behind the file name: one text for both
    assert res.stderr.strip() == f"{tmp_path / 's.yaml'}: {info.value}"


def test_the_options_are_frozen_and_checked_when_made():
    o = SynthesisOptions(SERIAL, components=4, samples=64)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.samples = 1  # type: ignore[misc]
    with pytest.raises(SpecError, match="^samples: "):
        dataclasses.replace(o, samples=0)
    with pytest.raises(SpecError, match="^min_spring_length: only for parallel specs"):
        SynthesisOptions(SERIAL, min_spring_length=1.0)
    assert SynthesisOptions(PARALLEL, min_spring_length=1.0).min_spring_length == 1.0
    with pytest.raises(SpecError, match="^colour: unknown option"):
        cs.synthesize_serial(C, colour="red")


def test_the_engine_takes_the_options_without_validating_them_again(monkeypatch):
    """The options are checked once, when made; synthesize and the samplers read them as they are."""
    calls = []
    real = options_module.check_options
    monkeypatch.setattr(options_module, "check_options", lambda o: calls.append(o) or real(o))
    o = SynthesisOptions(SERIAL, components=4, seed=3, objective="compact")
    assert len(calls) == 1
    a = cs.synthesize_serial(C, options=o)
    assert len(calls) == 1  # not again
    b = cs.synthesize_serial(C, components=4, seed=3, objective="compact")
    assert np.array_equal(a.elements, b.elements) and np.array_equal(a.values, b.values)
    with pytest.raises(SpecError, match="^options: give either options= or the separate arguments"):
        cs.synthesize_serial(C, options=o, seed=1)
    with pytest.raises(SpecError, match="^options: expected SynthesisOptions of a parallel synthesis"):
        cs.synthesize_parallel(K, options=o)


def test_the_spec_is_validated_into_its_options(tmp_path):
    """A spec's model carries the options it validated; --seed and --designs replace those two only."""
    from compliance_synth.schemas.spec import load_spec, synthesis_options

    (tmp_path / "s.yaml").write_text(f"stiffness: {K}\ncomponents: 6\nseed: 4\nsamples: 32\n"
                                     "workspace: {disk: {centre: [0, 0], radius: 3}}\n")
    spec = load_spec(tmp_path / "s.yaml", "parallel")
    o = synthesis_options(spec)
    assert (o.kind, o.components, o.seed, o.samples, o.designs) == (PARALLEL, 6, 4, 32, 1)
    assert o.workspace.kind == "disk" and o.workspace.radius == 3.0
    again = synthesis_options(spec, 9, 2)
    assert (again.seed, again.designs, again.samples) == (9, 2, 32) and o.seed == 4


def test_a_parallel_only_key_in_a_serial_spec_says_so(tmp_path):
    """The README's design-control block in a serial spec: one line naming the key and why."""
    (tmp_path / "s.yaml").write_text(f"compliance: {C}\nmin_spring_length: 0.2\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 2 and res.stderr.strip() == (
        f"{tmp_path / 's.yaml'}: min_spring_length: only for parallel specs (the least distance between a "
        "spring's attachment points)")
    with pytest.raises(SpecError) as info:
        cs.synthesize_serial(C, min_spring_length=0.2)
    assert res.stderr.strip().endswith(str(info.value))


def test_the_engine_takes_typed_values_and_the_api_validates_plain_data():
    """Plain spec data is the spec models' to validate (the service's API front); the engine's own
    function refuses it naming the field, and takes what the front made of it to the same result."""
    import compliance_synth as cs
    from compliance_synth.errors import SpecError
    from compliance_synth.design.options import SpecBlock
    from compliance_synth.synthesis.serial import synthesize_serial as engine

    C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    for kwargs, field in (({"fixed": {"J1": (-2, -2)}}, "fixed"),
                          ({"workspace": {"box": {"min": [-3, -3], "max": [3, 3]}}}, "workspace")):
        with pytest.raises(SpecError) as err:
            engine(C, **kwargs)
        assert err.value.field == field and "compliance_synth.synthesize_serial" in str(err.value)
    api = cs.synthesize_serial(C, fixed={"J1": (-2, -2)}, seed=3)
    typed = engine(C, fixed=SpecBlock({"J1": [-2.0, -2.0]}), seed=3)
    assert api.positions.tolist() == typed.positions.tolist() and api.values.tolist() == typed.values.tolist()
    with pytest.raises(SpecError, match="expected a number"):
        cs.synthesize_serial(C, fixed={"J1": (0, "a")})
