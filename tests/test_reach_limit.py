"""Exit 0 means a mechanism one can build: no element of a result, or of a file that verify
passes, lies beyond the reach limit Λ (tolerances.REACH_LIMIT, whitened distance from the centre
in ℓ; docs/definitions.md, "The reach limit")."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from compliance_synth import NoMechanismError, synthesize_parallel, synthesize_serial
from compliance_synth.tolerances import REACH_LIMIT

DATA = Path(__file__).resolve().parent / "data"
CSYNTH = [sys.executable, "-W", "error", "-m", "compliance_synth.cli.main"]

# Three joints, J1 fixed δ from the compliance centre (30, 0): the two free joints lie on a line
# 1/(2δ) ℓ (whitened) away.  Three springs, S1 and S2 fixed through (near) the stiffness centre:
# the third would be a pure couple.
C_THREE = [[1.0, 0.0, 0.0], [0.0, 902.0, -30.0], [0.0, -30.0, 1.0]]
K_THREE = [[1.0, 0.0, 0.0], [0.0, 1.0, 30.0], [0.0, 30.0, 901.0]]
OFFSETS = [0.0, 1e-15, 1e-13, 1e-12, 1e-10, 1e-8, 1e-6, 1e-5, 1e-4]


def _spec(kind, n, offset, seed):
    if kind == "serial":
        return {"mechanism": "serial", "compliance": C_THREE, "components": n,
                "fixed": {"J1": [30.0 + offset, 0.0]}, "seed": seed}
    return {"mechanism": "parallel", "stiffness": K_THREE, "components": n, "seed": seed,
            "fixed": {"S1": {"point": [30.0, 0.0], "direction": [1.0, 0.0]},
                      "S2": {"point": [30.0 + offset, 0.0], "direction": [0.0, 1.0]}}}


def _run(*args, cwd=None):
    env = dict(os.environ, PYTHONWARNINGS="error")
    return subprocess.run(CSYNTH + [str(a) for a in args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=300)


def _independent_reach(kind, target, rows):
    """Whitened distances of the written elements from the centre, computed here with numpy from the
    target's blocks (docs/definitions.md: D, c_φ, centre; whitening x' = sqrt(c_φ/2) D^(-1/2) (x − p₀))."""
    C = np.asarray(target, float) if kind == "serial" else np.linalg.inv(np.asarray(target, float))
    A, b, c = C[:2, :2], C[:2, 2], C[2, 2]
    D = A - np.outer(b, b) / c
    p0 = np.array([-b[1], b[0]]) / c
    lam, V = np.linalg.eigh(D)
    H = np.sqrt(c / 2.0) * (V / np.sqrt(lam)) @ V.T
    if kind == "serial":
        return [float(np.linalg.norm(H @ (np.array(p) - p0))) for p in rows]
    out = []
    for point, direction in rows:  # a line maps to a line: its whitened distance from the origin
        q = H @ (np.array(point) - p0)
        d = H @ np.array(direction)
        d = d / np.linalg.norm(d)
        out.append(float(abs(q[0] * d[1] - q[1] * d[0])))
    return out


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4])
def test_near_centre_variants_never_realize_an_element_beyond_the_limit(kind, n):
    """Offsets 0 and 1e-15 … 1e-4 ℓ, three seeds: exit 0 only with every element within Λ (recomputed
    here from the target), otherwise exit 3 with its reason; never a warning (warnings are errors)."""
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    for offset in OFFSETS:
        for seed in range(3):
            spec = _spec(kind, n, offset, seed)
            M = np.array(spec.get("compliance") or spec["stiffness"])
            fixed = {k: (tuple(v) if kind == "serial" else v) for k, v in spec["fixed"].items()}
            try:
                r = synth(M, fixed=fixed, seed=seed, components=n)
            except NoMechanismError as e:
                assert "reach limit" in str(e) or "at infinity" in str(e) or "no admissible" in str(e)
                continue
            rows = (r.positions.tolist() if kind == "serial"
                    else list(zip(r.points.tolist(), r.directions.tolist())))
            assert max(_independent_reach(kind, M, rows)) <= REACH_LIMIT * (1 + 1e-9), (offset, seed)


def test_the_reported_specs_exit_3_with_the_reason_on_one_line(tmp_path):
    """The two reported specs (and their exact versions): exit 3, one line on stderr naming the element
    type that would realize them, nothing written."""
    cases = [("serial", 1e-12, "would have to be prismatic"), ("serial", 0.0, "would have to be prismatic"),
             ("parallel", 1e-12, "would lie 7.08e+11 ℓ from the stiffness centre"),
             ("parallel", 0.0, "third spring would be at infinity")]
    for kind, offset, words in cases:
        spec = tmp_path / f"{kind}-{offset}.yaml"
        spec.write_text(yaml.safe_dump(_spec(kind, 3, offset, 0)))
        res = _run(kind, spec, "-o", tmp_path / "m.yaml", "--no-svg")
        assert res.returncode == 3, res.stderr
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert words in res.stderr and "does not place" in res.stderr, res.stderr
        assert "cosine between them is 0" not in res.stderr  # 0 *is* conjugate
        assert not (tmp_path / "m.yaml").exists()


@pytest.mark.parametrize("name, far", [("beyond-reach-serial", ["J2", "J3"]), ("beyond-reach-parallel", ["S3"])])
def test_verify_refuses_the_files_written_before(name, far):
    """The mechanism files csynth wrote for the reported specs before the limit (ε ≤ τ, elements some
    1e12 ℓ away): NOT REALIZED, exit 1, the reason on the first line; --json names each and how far."""
    path = DATA / f"{name}.mechanism.yaml"
    res = _run("verify", path)
    assert res.returncode == 1
    first = res.stdout.splitlines()[0]
    assert "NOT REALIZED" in first and "beyond the reach limit Λ = 1e+04 ℓ" in first
    assert all(nm in first for nm in far)
    res = _run("verify", path, "--json")
    assert res.returncode == 1
    report = json.loads(res.stdout)
    beyond = [d for d in report["degeneracies"] if d["kind"] == "far"]
    assert not report["realized"] and report["epsilon"] <= report["tolerance"]
    assert [d["components"][0] for d in beyond] == far
    assert all(d["distance"] > 1e11 for d in beyond)


def test_verify_judges_by_the_limit_not_by_the_values(tmp_path):
    """A hand-written chain with one joint just inside and just outside Λ: the same verdict logic
    (values computed from the geometry), far named only beyond the limit."""
    from compliance_synth.verification import verify

    C = np.diag([1.0, 1.0, 2.0])  # centre at the origin, D = I, c_φ = 2: the whitened frame is the given one
    base = [[1.0, 0.0], [-0.5, 0.8], [-0.5, -0.8], [0.3, 0.3]]
    for distance, beyond in ((0.9 * REACH_LIMIT, False), (1.1 * REACH_LIMIT, True)):
        joints = base + [[distance, 0.0]]
        rep = verify("serial", C, "compliance", joints)
        far = [d for d in rep["degeneracies"] if d["kind"] == "far"]
        assert bool(far) == beyond
        if beyond:
            assert not rep["realized"] and far[0]["components"] == ["J5"]
            assert far[0]["distance"] == pytest.approx(1.1 * REACH_LIMIT, rel=1e-12)


def test_a_fixed_component_beyond_the_limit_is_exit_3():
    """A fixed joint 2Λ from the centre (whitened): exit 3 naming it and the limit; within it, realized."""
    C = np.diag([1.0, 1.0, 2.0])
    with pytest.raises(NoMechanismError, match=r"J1 lies 2e\+04 characteristic lengths .*reach limit Λ = 1e\+04"):
        synthesize_serial(C, fixed={"J1": (2 * REACH_LIMIT, 0.0)})
    with pytest.raises(NoMechanismError, match=r"S2 lies .*reach limit Λ = 1e\+04 ℓ .*torsional spring"):
        synthesize_parallel(np.diag([1.0, 1.0, 0.5]), fixed={"S2": {"point": (0.0, 2 * REACH_LIMIT),
                                                                   "direction": (1.0, 0.0)}})
    assert synthesize_serial(C, fixed={"J1": (30.0, 0.0)}).ok
