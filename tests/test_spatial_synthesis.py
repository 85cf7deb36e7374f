"""Synthesis of 6×6 specs (docs/definitions.md, "Synthesis of spatial behaviours"):
seeded trace-zero positive definite targets realized by the sampler with 0 failures, ε recomputed
independently with numpy from the written numbers (the engine's elements, and a sample of written
files through the CLI); j* and the exit-3 certificate; invariance under rigid motions and unit
changes; seed determinism; bad input exit 2."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.errors import NoMechanismError
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.synthesis6 import synthesize6
from compliance_synth.spatial.target6 import target6
from spatial_cases import np_elements_epsilon, np_epsilon_of, np_line, random_rotation, trace_zero_target

MEASURED = {}


def wide_target(rng):
    """A trace-zero positive definite target with κ₆ up to about 1e4: a line sum of 6..10 lines with
    values spread over 10^±2, moved and rescaled as :func:`spatial_cases.line_sum`; as a stiffness
    or (block swap) a compliance of revolute joints."""
    M, form, mechanism = trace_zero_target(rng)
    if rng.random() < 0.5:
        return M, form, mechanism
    n = int(rng.integers(6, 11))
    K = np.zeros((6, 6))
    for _ in range(n):
        w = np_line(rng.normal(size=3), rng.normal(size=3))
        K += 10.0 ** rng.uniform(-2, 2) * np.outer(w, w)
    s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
    d = np.array([1, 1, 1, s, s, s])
    K = a * K * d[:, None] * d[None, :]
    if rng.random() < 0.5:
        swap = [3, 4, 5, 0, 1, 2]
        return K[np.ix_(swap, swap)], "compliance", "serial"
    return K, "stiffness", "parallel"


def _engine_population(count, seed, samples):
    rng = np.random.default_rng(seed)
    worst, kappa, failures = 0.0, 0.0, []
    for case in range(count):
        M, form, mechanism = wide_target(rng)
        try:
            t = target6(M, form)
        except ValueError:  # beyond the supported κ₆ or τ: not a case of the population
            continue
        n = 6 + case % 5
        try:
            design = synthesize6(t, mechanism, n, seed=case, samples=samples).designs[0]
        except NoMechanismError as exc:
            failures.append((case, str(exc)))
            continue
        eps = np_elements_epsilon(M, design.elements, mechanism == "serial")
        if not (eps <= t.tau and len(design.elements) == n and min(e.value for e in design.elements) > 0):
            failures.append((case, eps, t.tau))
        worst = max(worst, eps / t.tau)
        kappa = max(kappa, t.kappa)
    MEASURED[f"engine {count}"] = (len(failures), worst, kappa)
    print(f"\n{count} targets: {len(failures)} failures, worst ε/τ {worst:.2e}, largest κ₆ {kappa:.3g}")
    return failures, worst, kappa


def test_engine_population():
    failures, worst, _ = _engine_population(300, 3201, 16)
    assert not failures and worst < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("part", range(4))
def test_engine_population_large(part):
    """10⁴ targets in four parts of 2,500 (so that parallel workers share them); ε recomputed by numpy
    is itself rounded at about τ/100, hence the bound 0.1 on ε/τ (the requirement is ε ≤ τ)."""
    failures, worst, kappa = _engine_population(2_500, 3210 + part, 8)
    assert not failures and worst < 0.1 and kappa > 1e3


def run(args):
    res = CliRunner().invoke(app, args)
    return res.exit_code, res.stdout, res.stderr


def spec_file(tmp_path, name, matrix, form, **extra):
    path = tmp_path / name
    path.write_text(dump_yaml({form: [[float(v) for v in row] for row in matrix], **extra}), encoding="utf-8")
    return path


def test_written_files_verify_and_agree_with_numpy(tmp_path):
    rng = np.random.default_rng(3203)
    for case in range(24):
        M, form, mechanism = wide_target(rng)
        spec = spec_file(tmp_path, f"s{case}.yaml", M, form, components=6 + case % 5, seed=case)
        out = tmp_path / f"s{case}.mechanism.yaml"
        # the first two drawn beside the file (tests/test_spatial_drawing.py: the drawings), the rest not
        code, stdout, stderr = run([mechanism, str(spec), "-o", str(out)] + (["--no-svg"] if case >= 2 else []))
        assert code == 0, stderr
        assert sorted(p.name for p in tmp_path.glob("*.svg")) == [f"s{k}.svg" for k in range(min(case + 1, 2))]
        code, _, stderr = run(["verify", str(out)])
        assert code == 0, stderr
        doc = yaml.safe_load(out.read_text())
        assert np_epsilon_of(doc) <= target6(M, form).tau
        assert len(doc["springs" if mechanism == "parallel" else "joints"]) == 6 + case % 5


def coupled(a, b, c):
    """``K = [[aI, cI], [cI, bI]]`` (O3: j* from r = |c|/√(ab))."""
    return np.block([[a * np.eye(3), c * np.eye(3)], [c * np.eye(3), b * np.eye(3)]])


def moved(K, rng, form="stiffness"):
    """K under a random rigid motion (up to 30 ℓ₆) and unit change (10^±3)."""
    R, p = random_rotation(rng), rng.normal(size=3) * 10
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Y = np.zeros((6, 6))
    Y[:3, :3] = Y[3:, 3:] = R
    Y[3:, :3] = P @ R
    K = Y @ K @ Y.T
    s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
    d = np.array([1, 1, 1, s, s, s])
    return a * K * d[:, None] * d[None, :]


@pytest.mark.parametrize("ratio,need", [(0.1, 1), (0.35, 2), (0.7, 3)])
def test_screw_springs_needed_and_the_certificate(tmp_path, ratio, need):
    rng = np.random.default_rng(int(ratio * 100))
    for case in range(3):
        K = moved(coupled(2.0, 0.5, ratio), rng) if case else coupled(2.0, 0.5, ratio)
        assert classify6(target6(K, "stiffness"))["parallel"].screws_needed == need
        fewer = spec_file(tmp_path, "fewer.yaml", K, "stiffness", types=["S"] * (need - 1) + ["L"] * (7 - need))
        code, _, stderr = run(["parallel", str(fewer), "-o", str(tmp_path / "no.yaml")])
        assert code == 3, stderr
        assert f"needs {need} screw spring" in stderr and "no line-spring stiffness comes closer than ε = |ρ|" in stderr
        assert "the nearest is [" in stderr and len(stderr.strip().splitlines()) == 1
        assert not (tmp_path / "no.yaml").exists()
        enough = spec_file(tmp_path, "enough.yaml", K, "stiffness", types=["L"] * (6 - need) + ["S"] * need)
        out = tmp_path / "yes.yaml"
        code, _, stderr = run(["parallel", str(enough), "-o", str(out)])
        assert code == 0, stderr
        doc = yaml.safe_load(out.read_text())
        assert [s["type"] for s in doc["springs"]] == ["line"] * (6 - need) + ["screw"] * need
        assert run(["verify", str(out)])[0] == 0
        default = spec_file(tmp_path, "default.yaml", K, "stiffness")
        code, _, stderr = run(["parallel", str(default), "-o", str(out)])
        assert code == 0, stderr
        assert sum(s["type"] == "screw" for s in yaml.safe_load(out.read_text())["springs"]) == need


def test_verdict_invariant_under_motions_and_units(tmp_path):
    rng = np.random.default_rng(3204)
    for case in range(12):
        M, form, mechanism = trace_zero_target(rng)
        base = target6(M, form)
        K = M if form == "stiffness" else np.linalg.inv(M)
        K2 = moved(K, rng)
        M2 = K2 if form == "stiffness" else np.linalg.inv(K2)
        M2 = 0.5 * (M2 + M2.T)
        for matrix in (M, M2):
            t = target6(matrix, form)
            design = synthesize6(t, mechanism, 6, seed=case).designs[0]
            assert design.epsilon <= t.tau
            assert classify6(t)[mechanism].realizable == classify6(base)[mechanism].realizable
    # a target that needs screws keeps its j* and its exit 3 under motions
    K = coupled(3.0, 1.0, 0.4)
    for case in range(5):
        t = target6(moved(K, rng), "stiffness")
        with pytest.raises(NoMechanismError, match="needs 2 screw springs"):
            synthesize6(t, "parallel", 6, types=["S", "L", "L", "L", "L", "L"])
        assert len([e for e in synthesize6(t, "parallel", 6).designs[0].elements if e.kind == "screw"]) == 2


def test_seed_determinism_and_designs(tmp_path):
    spec = "docs/spatial/rcc.yaml"
    outs = {}
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        out = tmp_path / f"{name}.yaml"
        assert run(["serial", spec, "-o", str(out), "--seed", str(seed), "--components", "8"])[0] == 0
        outs[name] = out.read_bytes()
    assert outs["a"] == outs["b"] and outs["a"] != outs["c"]
    code, _, stderr = run(["parallel", spec, "-o", str(tmp_path / "d.yaml"), "--designs", "3"])
    assert code == 0, stderr
    texts = {(tmp_path / n).read_bytes() for n in ("d.yaml", "d-2.yaml", "d-3.yaml")}
    assert len(texts) == 3


def test_torsional_and_prismatic_slots(tmp_path):
    spec = yaml.safe_load(open("docs/spatial/rcc.yaml"))
    for kind, letters, far in (("parallel", ["L", "T", "L", "L", "L", "L"], "torsional"),
                               ("parallel", ["T", "L", "T", "L", "L", "L", "L", "L"], "torsional"),
                               ("serial", ["R", "R", "P", "R", "R", "R"], "prismatic")):
        path = tmp_path / "t.yaml"
        path.write_text(dump_yaml({**spec, "types": letters}))
        out = tmp_path / "t.mechanism.yaml"
        code, _, stderr = run([kind, str(path), "-o", str(out)])
        assert code == 0, stderr
        items = yaml.safe_load(out.read_text())["springs" if kind == "parallel" else "joints"]
        assert [i["type"] == far for i in items] == [x in "TP" for x in letters]
        assert run(["verify", str(out)])[0] == 0


def test_rank_deficient_target(tmp_path):
    K = np.zeros((6, 6))
    for n, r, k in (([1, 0, 0], [0, 1, 0], 2.0), ([0, 1, 0], [0, 0, 1], 3.0), ([0, 0, 1], [1, 0, 0], 5.0)):
        w = np_line(np.array(n, float), np.array(r, float))
        K += k * np.outer(w, w)
    for n in (3, 4, 5):
        spec = spec_file(tmp_path, "r.yaml", K, "stiffness", rank=3, components=n)
        out = tmp_path / "r.mechanism.yaml"
        code, _, stderr = run(["parallel", str(spec), "-o", str(out)])
        assert code == 0, stderr
        assert run(["verify", str(out)])[0] == 0
    spec = spec_file(tmp_path, "r.yaml", K, "stiffness", rank=3, components=2)
    code, _, stderr = run(["parallel", str(spec)])
    assert code == 2 and "components" in stderr


@pytest.mark.parametrize("extra,field", [
    ({"components": 13}, "components"), ({"components": 5}, "components"), ({"types": ["L", "X"] + ["L"] * 4}, "types[1]"),
    ({"types": ["L"] * 5, "components": 6}, "types"), ({"fixed": {"S1": {"point": [0, 0, 0], "direction": [0, 0, 0]}}}, "fixed.S1.direction"),
    ({"workspace": {"disk": {"centre": [0, 0], "radius": 1}}}, "workspace"), ({"objective": "robust"}, "objective"),
    ({"samples": 0}, "samples"), ({"seed": -1}, "seed"), ({"mechanism": "serial"}, "mechanism"),
    ({"colour": "red"}, "colour"), ({"types": ["S", "S", "S", "S", "L", "L"]}, "types")])
def test_bad_input_exit_2(tmp_path, extra, field):
    spec = yaml.safe_load(open("docs/spatial/rcc.yaml"))
    path = tmp_path / "bad.yaml"
    path.write_text(dump_yaml({**spec, **extra}))
    code, stdout, stderr = run(["parallel", str(path), "-o", str(tmp_path / "out.yaml")])
    assert code == 2, stderr
    line, = stderr.strip().splitlines()
    assert line.startswith(str(path)) and f": {field}" in line and "Traceback" not in line
    assert not (tmp_path / "out.yaml").exists()


def test_options_not_yet_for_spatial(tmp_path):
    for extra in (["--round", "values=3"], ["--units", "mm,N"]):
        code, _, stderr = run(["parallel", "docs/spatial/rcc.yaml", "-o", str(tmp_path / "o.yaml"), *extra])
        assert code == 2 and "not yet" in stderr, stderr
        assert not (tmp_path / "o.yaml").exists() and not (tmp_path / "x.svg").exists()
