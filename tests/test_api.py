"""A Python API that fits users' habits — plain data in, plain Python out, only
CsynthError subclasses raised, the file functions public and loaded lazily."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.geometry.workspace import box, disk, polygon

ROOT = Path(__file__).resolve().parent.parent
C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]


def _same(a, b):
    for name in ("elements", "values", "target"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert (a.degeneracy, a.warnings) == (b.degeneracy, b.warnings)


@pytest.mark.parametrize("plain, model", [
    ({"box": {"min": [-3, -3], "max": [3, 3]}}, box((-3, -3), (3, 3))),
    ({"disk": {"centre": [0.5, 0], "radius": 3}}, disk((0.5, 0), 3)),
    ({"polygon": [[-3, -3], [3, -3], [0, 3]]}, polygon([[-3, -3], [3, -3], [0, 3]])),
])
def test_plain_workspace_data_gives_the_same_result(plain, model):
    _same(cs.synthesize_serial(C, workspace=plain, seed=4), cs.synthesize_serial(C, workspace=model, seed=4))
    a = cs.synthesize_parallel(K, workspace=plain, seed=4)
    b = cs.synthesize_parallel(K, workspace=model, seed=4)
    _same(a, b)
    assert np.array_equal(a.attachments, b.attachments)


def test_plain_fixed_and_construction_data():
    r = cs.synthesize_serial(C, fixed={"J1": [-2, -2], "J5": [2, -2]},
                             construction={"l12": {"point": [-2, -2], "direction": [1, 1]}}, seed=0)
    s = cs.synthesize_serial(C, fixed={"J1": (-2.0, -2.0), "J5": np.array([2.0, -2.0])},
                             construction={"l12": {"point": (-2, -2), "direction": (1, 1)}}, seed=0)
    _same(r, s)


def _walk(value, where):
    """Every value reachable in a result: no numpy 0-d array anywhere."""
    if isinstance(value, np.ndarray):
        assert value.ndim > 0, where
    elif isinstance(value, np.generic):
        pytest.fail(f"{where}: numpy scalar {value!r}")
    elif isinstance(value, dict):
        for k, v in value.items():
            _walk(v, f"{where}.{k}")
    elif isinstance(value, (list, tuple)):
        for k, v in enumerate(value):
            _walk(v, f"{where}[{k}]")


@pytest.mark.parametrize("kind, block", [
    ("serial", {"fixed": {"J1": (0, "a")}}), ("serial", {"fixed": {"J1": [0, 0, 1]}}),
    ("serial", {"fixed": {"J6": (0, 0)}}), ("serial", {"fixed": {"j1": (0, 0)}}),
    ("serial", {"fixed": {f"J{i}": (i, i * i) for i in range(1, 6)}}),
    ("serial", {"construction": {"l13": {"point": [0, 0], "direction": [1, 0]}}}),
    ("serial", {"construction": {"l12": {"point": [0, 0], "drection": [1, 0]}}}),
    ("serial", {"construction": {"l14": {"direction": [0, 0]}}}),
    ("parallel", {"fixed": {"S1": {"point": (0, 0)}}}),
    ("parallel", {"fixed": {"S1": {"point": (0, 0), "direction": (0, 0)}}}),
    ("parallel", {"construction": {"T14": {"z": 1}}}), ("parallel", {"construction": {"T12": "x"}}),
])
def test_a_bad_argument_gets_the_spec_files_message(kind, block):
    """The API validates ``fixed=`` / ``construction=`` with the spec file's model: the same
    field and message as the same block in a spec file."""
    from compliance_synth.schemas.spec import SchemaError, validate_spec

    matrix = {"serial": {"compliance": C}, "parallel": {"stiffness": K}}[kind]
    plain = {k: {n: list(v) if isinstance(v, tuple) else v for n, v in b.items()} for k, b in block.items()}
    with pytest.raises(SchemaError) as in_file:
        validate_spec({**matrix, **plain}, kind, "spec.yaml")
    synth = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    with pytest.raises(cs.SpecError) as in_api:
        synth(next(iter(matrix.values())), **block)
    assert f"spec.yaml: {in_api.value}" == str(in_file.value)


def test_numpy_arguments_are_the_lists_they_hold():
    a = cs.synthesize_parallel(K, fixed={"S1": {"point": np.array([1.0, 0.5]), "direction": (np.int64(0), 1)}},
                               construction={"T12": np.array([1.0, -0.25])}, seed=3)
    b = cs.synthesize_parallel(K, fixed={"S1": {"point": [1.0, 0.5], "direction": [0, 1]}},
                               construction={"T12": [1.0, -0.25]}, seed=3)
    _same(a, b)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_a_single_call_returns_plain_python(kind):
    """One target: one result type whose fields never change type — plain Python scalars and
    (n, 2) / (n,) arrays, no stack-of-one wrappers; a stack is another type, and its take(i) is
    the single type again."""
    from compliance_synth.synthesis.core import Synthesis, SynthesisStack

    r = cs.synthesize_serial(C, seed=0) if kind == "serial" else cs.synthesize_parallel(K, seed=0)
    assert isinstance(r, Synthesis) and not isinstance(r, SynthesisStack) and r.ok is True
    assert type(r.degeneracy) is float and type(r.residual) is float and type(r.seed) is int
    assert type(r.tau) is float and not hasattr(r, "messages") and not hasattr(r, "seeds")
    assert isinstance(r.warnings, tuple) and all(isinstance(w, str) for w in r.warnings)
    assert r.construction is None and r.whitened[0].shape == (3, 3) and r.whitened[1].shape == (5, 3)
    assert np.shape(r.normalization.ell) == () and r.target.shape == (3, 3)
    stack = (cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel)(
        np.stack([C, C] if kind == "serial" else [K, K]), seed=0)
    assert isinstance(stack, SynthesisStack) and type(stack.take(0)) is type(r)
    assert np.array_equal(stack.take(0).elements, r.elements) and stack.take(0).seed == 0
    names = [f.name for f in dataclasses.fields(r) if f.name not in ("normalization", "whitened")]
    names += ["positions", "compliances"] if kind == "serial" else ["points", "directions", "stiffnesses",
                                                                   "attachments"]
    for name in names:
        _walk(getattr(r, name), name)
    shapes = {"serial": {"positions": (5, 2), "compliances": (5,)},
              "parallel": {"points": (5, 2), "directions": (5, 2), "stiffnesses": (5,)}}[kind]
    for name, shape in shapes.items():
        assert getattr(r, name).shape == shape


def test_a_stack_keeps_its_leading_shape():
    r = cs.synthesize_serial(np.broadcast_to(np.array(C), (2, 3, 3)), seed=0)
    assert r.ok.shape == (2,) and r.positions.shape == (2, 5, 2) and len(r.warnings) == 2


@pytest.mark.parametrize("kwargs, field", [
    ({"fixed": [(0, 0)]}, "fixed"), ({"fixed": "abc"}, "fixed"), ({"fixed": {"J1": "ab"}}, "fixed.J1"),
    ({"fixed": {"J9": (0, 0)}}, "fixed.J9"), ({"construction": "x"}, "construction"),
    ({"workspace": {"bx": 1}}, "workspace.bx"), ({"workspace": 3}, "workspace"), ({"seed": "a"}, "seed"),
    ({"samples": 0}, "samples"), ({"objective": "nice"}, "objective"),
])
def test_any_bad_argument_is_a_csynth_error_naming_it(kwargs, field):
    with pytest.raises(cs.CsynthError) as info:
        cs.synthesize_serial(C, **kwargs)
    assert str(info.value).startswith(f"{field}:") and not isinstance(info.value, cs.InternalError)


def test_the_file_functions_and_version(tmp_path):
    from importlib.metadata import version

    from compliance_synth.design.mechanism import Mechanism

    assert cs.__version__ == version("csynth")  # the literal pyproject.toml reads (dynamic version)
    r = cs.synthesize_parallel(K, seed=2)
    cs.write_mechanism(r, tmp_path / "m.mechanism.yaml", units={"length": "mm", "force": "N"},
                       svg=tmp_path / "m.svg")
    mech = cs.load_mechanism(tmp_path / "m.mechanism.yaml")  # the engine's Mechanism
    assert isinstance(mech, Mechanism) and mech.space == "planar" and mech.types == ("line",) * 5
    assert mech.units["length"] == "mm" and cs.verify(mech)["realized"]
    cs.draw(mech, tmp_path / "again.svg")
    assert (tmp_path / "again.svg").read_text() == (tmp_path / "m.svg").read_text()
    cs.draw(mech, tmp_path / "x.png")  # by the suffix
    assert (tmp_path / "x.png").read_bytes().startswith(b"\x89PNG")
    with pytest.raises(cs.CsynthError):
        cs.draw(mech, tmp_path / "x.gif")  # SVG, PNG or PDF by the suffix: another is an error
    with pytest.raises(cs.CsynthError):
        cs.write_mechanism(cs.synthesize_serial(np.broadcast_to(np.array(C), (2, 3, 3))), tmp_path / "s.yaml")


def test_importing_the_engine_loads_no_io_library():
    code = ("import sys, compliance_synth as cs; cs.synthesize_serial(%r);"
            "print(sorted(m for m in ('yaml', 'pydantic', 'matplotlib', 'typer') if m in sys.modules))" % (C,))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
