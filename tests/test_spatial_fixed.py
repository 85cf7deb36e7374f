"""Fixed components of 6×6 specs (docs/formats.md, "Spatial specs"; docs/definitions.md, "Synthesis
of spatial behaviours"): seeded trace-zero targets with 1–3 fixed line springs or revolute joints
(taken from a known realization, or random lines through the centre region) realized with 0
failures, ε recomputed independently with numpy from the returned and the written numbers, the
fixed geometry as given; the remainder positive definite and trace-zero; seed determinism; bad
entries exit 2; the refusals and the "not found" wording (exit 3)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.classify import q_matrix, sides
from compliance_synth.spatial.synthesis6 import fixed_values, synthesize6
from compliance_synth.spatial.target6 import target6
from spatial_cases import np_elements_epsilon, np_epsilon_of, np_line, np_unit, supported_targets, trace_zero_target

RCC = yaml.safe_load(open("docs/spatial/rcc.yaml"))


def fixed_case(rng, case, t, mechanism, random_lines):
    """``(n, fixed)``: k = 1..3 fixed components (random lines: k = 1..2) in random slots of n = 6 + k
    .. 10 components; from a known realization (six elements of another seed, each point moved along
    its axis) or random lines through the centre region (points p₀ + ℓ₆ N(0, 1), random directions)."""
    k = 1 + case % 2 if random_lines else 1 + case % 3
    n = 6 + k + int(rng.integers(0, 5 - k))
    slots = [int(s) for s in rng.permutation(n)[:k]]
    if random_lines:
        return n, {s: (t.centre + t.ell * rng.normal(size=3), rng.normal(size=3)) for s in slots}
    known = [e for e in synthesize6(t, mechanism, 6, seed=10_000 + case).designs[0].elements if e.point is not None]
    picks = rng.permutation(len(known))[:k]
    return n, {s: (np.array(known[p].point) + t.ell * rng.normal() * np.array(known[p].axis),
                   np.array(known[p].axis) * 10.0 ** rng.uniform(-2, 2)) for s, p in zip(slots, picks)}


def _population(count, seed):
    rng = np.random.default_rng(seed)
    failures, worst, done = [], 0.0, 0
    for case, M, form, mechanism, t in supported_targets(rng, count):
        n, fixed = fixed_case(rng, case, t, mechanism, random_lines=case % 2 == 1)
        done += 1
        try:
            design = synthesize6(t, mechanism, n, seed=case, fixed=fixed).designs[0]
        except NoMechanismError as exc:
            assert str(exc).startswith("not found with ") and "impossible:" not in str(exc).replace("not impossible:", "")
            failures.append((case, "random lines" if case % 2 else "known", str(exc)))
            continue
        serial = mechanism == "serial"
        eps = np_elements_epsilon(M, design.elements, serial)
        worst = max(worst, eps / t.tau)
        if not (eps <= t.tau and len(design.elements) == n and min(e.value for e in design.elements) > 0):
            failures.append((case, eps, t.tau))
        for slot, (point, axis) in fixed.items():
            e = design.elements[slot]
            assert e.kind == ("revolute" if serial else "line")
            assert e.point == tuple(float(v) for v in point)  # the point as given, exactly
            assert np.max(np.abs(np.array(e.axis) - np_unit(axis))) <= 4e-16  # the direction made unit
    print(f"\n{done} targets with fixed components: {len(failures)} failures, worst ε/τ {worst:.2e}")
    return done, failures, worst


@pytest.mark.parametrize("part", range(2))
def test_fixed_population(part):
    """2 × 120 seeded targets (half fixed from a known realization, k = 1..3; half random lines, k =
    1..2), n = 6 + k .. 10; ε recomputed by numpy ≤ τ (numpy's own rounding is about τ/100)."""
    done, failures, worst = _population(120, 4100 + part)
    assert done >= 100 and not failures and worst < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("part", range(4))
def test_fixed_population_large(part):
    """4 × 1,000: none of the fixed sets from a known realization is refused; random lines through the
    centre region (k = 1..2) are "not found" in 3 of 2,000 (measured: seeds 4110, 4112, 4113, one
    each; two found with samples: 512, one not with 4096 — the fixed screws' whitened volume 0.024 at
    n = 10 leaves little room above the degeneracy bar)."""
    done, failures, worst = _population(1_000, 4110 + part)
    assert worst < 0.1
    assert all(kind == "random lines" for _, kind, *_ in failures) and len(failures) <= 2


@pytest.mark.slow
def test_three_random_fixed_lines_are_mostly_found():
    """Three random lines through the centre region are sometimes too close to dependent in the
    whitened frame: measured about 1–4 % "not found" at n = 9..11; every refusal says so, exit 3."""
    rng = np.random.default_rng(4120)
    found = refused = 0
    for case, M, form, mechanism, t in supported_targets(rng, 300):
        n = 9 + case % 2
        fixed = {int(s): (t.centre + t.ell * rng.normal(size=3), rng.normal(size=3)) for s in rng.permutation(n)[:3]}
        try:
            design = synthesize6(t, mechanism, n, seed=case, fixed=fixed).designs[0]
            assert design.epsilon <= t.tau
            found += 1
        except NoMechanismError as exc:
            assert str(exc).startswith("not found with ") and "fixed" in str(exc)
            refused += 1
    print(f"\nthree random fixed lines: {found} found, {refused} not found")
    assert refused <= 0.06 * (found + refused)


def test_the_remainder_stays_positive_definite_and_trace_zero():
    rng = np.random.default_rng(4130)
    for case in range(20):
        M, form, mechanism = trace_zero_target(rng)
        t = target6(M, form)
        side = sides(t)[mechanism]
        X = np.array([np_line(rng.normal(size=3), rng.normal(size=3)) for _ in range(1 + case % 3)])
        if mechanism == "serial":
            X = X[:, [3, 4, 5, 0, 1, 2]]  # a revolute joint's twist [r × u; u]
        E = np.linalg.solve(side.factor, X.T).T  # F⁻¹x, in numpy
        values, G = fixed_values(E, np.random.default_rng(case), 8)
        P = q_matrix(side.factor)
        for c in range(8):
            R = G[c] @ G[c].T
            expected = np.eye(6) - sum(v * np.outer(e, e) for v, e in zip(values[c], E))
            assert np.allclose(R, expected, atol=1e-12)
            assert np.linalg.eigvalsh(R)[0] > 0  # positive definite
            assert abs(np.trace(P @ R)) <= 1e-11 * np.abs(np.linalg.eigvalsh(P)).sum()
            # each value is a fraction (0.2–0.8)/k of its bound in what the earlier ones leave
            left = np.eye(6)
            for v, e in zip(values[c], E):
                bound = 1.0 / (e @ np.linalg.solve(left, e))
                assert 0.2 / len(E) - 1e-12 <= v / bound <= 0.8 / len(E) + 1e-12
                left = left - v * np.outer(e, e)


def run(args):
    res = CliRunner().invoke(app, args)
    return res.exit_code, res.stdout, res.stderr


def spec_with(tmp_path, name, **extra):
    path = tmp_path / name
    path.write_text(dump_yaml({**RCC, **extra}), encoding="utf-8")
    return path


FIXED_S = {"S2": {"point": [0.0, 0.0, 0.05], "direction": [1.0, 1.0, 0.0]},
           "S5": {"point": [0.01, 0.0, 0.0], "direction": [0.0, 0.0, 2.0]}}
FIXED_J = {"J1": {"point": [0.0, 0.0, 0.1], "axis": [1.0, 0.0, 0.0]},
           "J4": {"point": [0.02, 0.0, 0.1], "axis": [0.0, 3.0, 1.0]},
           "J7": {"point": [0.0, 0.01, 0.0], "axis": [0.0, 0.0, 1.0]}}


@pytest.mark.parametrize("mechanism,fixed,components", [("parallel", FIXED_S, None), ("serial", FIXED_J, None),
                                                        ("parallel", {"S1": FIXED_S["S2"]}, 9),
                                                        ("serial", {"J3": FIXED_J["J4"]}, 7)])
def test_cli_writes_the_fixed_components_and_verifies(tmp_path, mechanism, fixed, components):
    extra = {"fixed": fixed} if components is None else {"fixed": fixed, "components": components}
    spec = spec_with(tmp_path, "f.yaml", **extra)
    out = tmp_path / "f.mechanism.yaml"
    code, _, stderr = run([mechanism, str(spec), "-o", str(out)])
    assert code == 0, stderr
    assert run(["verify", str(out)])[0] == 0
    doc = yaml.safe_load(out.read_text())
    items = doc["springs" if mechanism == "parallel" else "joints"]
    assert len(items) == (components or 6 + len(fixed))  # default: six free components
    assert np_epsilon_of(doc) <= target6(np.array(RCC["stiffness"], float), "stiffness").tau
    key = "direction" if mechanism == "parallel" else "axis"
    for item in items:
        if item["name"] in fixed:
            assert item["fixed"] is True and item["type"] == ("line" if mechanism == "parallel" else "revolute")
            assert item["point"] == fixed[item["name"]]["point"]
            assert np.max(np.abs(np.array(item[key]) - np_unit(fixed[item["name"]][key]))) <= 4e-16
        else:
            assert "fixed" not in item
    jsonschema = pytest.importorskip("jsonschema")
    import json
    jsonschema.validate(doc, json.loads(open("schemas/spatial_mechanism.schema.json").read()))


def test_seed_determinism(tmp_path):
    spec = spec_with(tmp_path, "f.yaml", fixed=FIXED_S)
    texts = {}
    for name, seed in (("a", 3), ("b", 3), ("c", 4)):
        out = tmp_path / f"{name}.yaml"
        assert run(["parallel", str(spec), "-o", str(out), "--seed", str(seed)])[0] == 0
        texts[name] = out.read_bytes()
    assert texts["a"] == texts["b"] and texts["a"] != texts["c"]
    t = target6(np.array(RCC["stiffness"], float), "stiffness")
    fixed = {1: ((0.0, 0.0, 0.05), (1.0, 1.0, 0.0))}
    one = synthesize6(t, "parallel", 7, seed=5, fixed=fixed).designs[0]
    two = synthesize6(t, "parallel", 7, seed=5, fixed=fixed).designs[0]
    assert one == two


BAD = [
    ({"fixed": {"S1": {"point": [0, 0], "direction": [1, 0, 0]}}}, "fixed.S1.point"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [0, 0, 0]}}}, "fixed.S1.direction"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0, 0]}}}, "fixed.S1.direction"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, "x", 0]}}}, "fixed.S1.direction"),
    ({"fixed": {"S1": {"point": [0, 0, 0]}}}, "fixed.S1.direction"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0], "colour": "red"}}}, "fixed.S1.colour"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0], "pitch": 0.1}}}, "fixed.S1.pitch"),
    ({"fixed": {"S1": [0, 0, 0]}}, "fixed.S1"),
    ({"fixed": {"S8": {"point": [0, 0, 0], "direction": [1, 0, 0]}}}, "fixed.S8"),  # components 7 by default
    ({"fixed": {"J1": {"point": [0, 0, 0], "axis": [1, 0, 0]}}}, "fixed.J1"),  # a joint of a parallel spec
    ({"fixed": {"s1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}}, "fixed.s1"),
    ({"fixed": [1, 2]}, "fixed"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}, "components": 6}, "components"),
    ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}, "types": ["L"] * 3 + ["T"] * 3 + ["L"] * 3},
     "fixed"),
]


@pytest.mark.parametrize("extra,field", BAD)
def test_bad_entries_exit_2(tmp_path, extra, field):
    path = spec_with(tmp_path, "bad.yaml", **extra)
    code, stdout, stderr = run(["parallel", str(path), "-o", str(tmp_path / "out.yaml")])
    assert code == 2, stderr
    line, = stderr.strip().splitlines()
    assert line.startswith(f"{path}: {field}:") and "Traceback" not in line
    assert not (tmp_path / "out.yaml").exists()


def test_not_yet_supported_exit_2(tmp_path):
    # a target that needs screw springs (j* = 2: the coupled wrist)
    wrist = yaml.safe_load(open("docs/spatial/wrist.yaml"))
    path = tmp_path / "w.yaml"
    path.write_text(dump_yaml({**wrist, "fixed": {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}}))
    code, _, stderr = run(["parallel", str(path), "-o", str(tmp_path / "o.yaml")])
    assert code == 2 and f"{path}: fixed: " in stderr and "needs screw springs" in stderr and "not yet" in stderr
    assert not (tmp_path / "o.yaml").exists()
    # a declared rank
    K = np.zeros((6, 6))
    for n, r, k in (([1, 0, 0], [0, 1, 0], 2.0), ([0, 1, 0], [0, 0, 1], 3.0), ([0, 0, 1], [1, 0, 0], 5.0)):
        w = np_line(np.array(n, float), np.array(r, float))
        K += k * np.outer(w, w)
    t = target6(K, "stiffness", 3)
    with pytest.raises(SpecError, match="declared rank"):
        synthesize6(t, "parallel", 7, fixed={0: ((0, 0, 0), (1, 0, 0))})


def test_not_found_exit_3(tmp_path):
    """Two fixed lines that (nearly) coincide: no six elements containing both span the degeneracy
    bar, so no candidate is admissible — exit 3 "not found with … fixed", nothing written."""
    fixed = {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}, "S2": {"point": [0, 0, 0], "direction": [1, 1e-9, 0]}}
    path = spec_with(tmp_path, "d.yaml", fixed=fixed)
    code, _, stderr = run(["parallel", str(path), "-o", str(tmp_path / "o.yaml")])
    assert code == 3, stderr
    line, = stderr.strip().splitlines()
    assert line.startswith(f"{path}: not found with S1, S2 fixed") and "degeneracy bar" in line
    assert not (tmp_path / "o.yaml").exists()
