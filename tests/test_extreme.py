"""Extreme but valid specs outside the supported envelope (docs/definitions.md).

Outside the envelope a spec may be refused, but only honestly: each spec below is either
realized -- the mechanism file csynth wrote loads and verifies with
``compliance_synth.verification.verify`` (ε ≤ τ, every value > 0) -- or refused with exit 3 and a
one-line reason.  Never a written mechanism that fails verification, never exit 2 for these
valid specs (except "numerically singular" for κ beyond ``KAPPA_LIMIT``), never a crash.

Classes (seeded, 10-15 specs each, a few dozen with ``CSYNTH_LARGE=1``; generators from ``tests/population.py``):

* ``ill``        κ from 1e6 up to ``KAPPA_LIMIT``, origin 0..5 ℓ from the centre, 0-2 fixed
                 components within 3 ℓ, lengths and values ×10^U(-3, 3)
* ``units``      κ up to 1e4, lengths and values scaled by 10^U(-12, 12) independently
* ``far100``     κ up to 1e2, fixed components 100 ℓ from the centre
* ``ill-far``    κ = 1e6, fixed components 30 ℓ from the centre
* ``far-frame``  κ 10^5.5..1e6 given as a *stiffness*, the frame's origin 100..300 ℓ from the
                 centre (inside the envelope: "any frame"), no fixed components
* ``huge-units`` lengths scaled by 10^±(13..75) (ℓ from 1e-75 to 1e75 units)
* ``float-edge-units`` lengths scaled by 10^±(80..150): the raw entries' squares leave the
                 float range, the behaviour does not

Parallel specs are given as a compliance or as a stiffness (built exactly in that form).
"""
from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth import tolerances
from compliance_synth.behaviour.frames import normalization
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_writer import dump_yaml

from population import compliance_with, stiffness_with

RUNNER = CliRunner()


# --------------------------------------------------------------------------------------------
# generators
# --------------------------------------------------------------------------------------------

def behaviour(rng, kind, form, kappa, origin_distance, length_scale, value_scale):
    if form == "compliance":
        M, centre, ell = compliance_with(rng, kappa, origin_distance, length_scale, value_scale)
        M = 0.5 * (M + M.T)
    else:
        M, centre, ell = stiffness_with(rng, kappa, origin_distance, length_scale, value_scale)
    return M, centre, ell


def place_fixed(rng, kind, names, centre, ell, distances):
    """Fixed components at the given distances (in ℓ) from the centre; a spring's axis passes
    at that distance (its direction is perpendicular to the radius, tilted a little)."""
    fixed = {}
    for nm, r in zip(names, distances):
        phi = rng.uniform(0, 2 * np.pi)
        radial = np.array([np.cos(phi), np.sin(phi)])
        p = centre + r * ell * radial
        if kind == "serial":
            fixed[f"J{nm}"] = [float(p[0]), float(p[1])]
        else:
            tilt = rng.uniform(-0.2, 0.2)
            d = np.array([-radial[1], radial[0]]) * np.cos(tilt) + radial * np.sin(tilt)
            fixed[f"S{nm}"] = {"point": [float(p[0]), float(p[1])],
                               "direction": [float(d[0]), float(d[1])]}
    return fixed


def make_spec(klass, kind, form, i):
    rng = np.random.default_rng([_CLASS_ID[klass],
                                 0 if kind == "serial" else 1, 0 if form == "compliance" else 1, i])
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    nfix, reach = 0, 3.0
    if klass == "ill":
        kappa = 10 ** rng.uniform(6, np.log10(tolerances.KAPPA_LIMIT) - 0.01)
        dist = rng.uniform(0, 5)
        nfix = int(rng.integers(0, 3))
        distances = rng.uniform(0, reach, 2)
    elif klass == "units":
        kappa = 10 ** rng.uniform(0, 4)
        dist = rng.uniform(0, 5)
        s = 10 ** rng.uniform(-12, 12)
        a = 10 ** rng.uniform(-12, 12)
        nfix = int(rng.integers(0, 3))
        distances = rng.uniform(0, reach, 2)
    elif klass == "far100":
        kappa = 10 ** rng.uniform(0, 2)
        dist = rng.uniform(0, 5)
        nfix = int(rng.integers(1, 3))
        distances = [100.0, rng.choice([100.0, rng.uniform(0, 100)])]
    elif klass == "ill-far":
        kappa = 1e6
        dist = rng.uniform(0, 5)
        nfix = int(rng.integers(1, 3))
        distances = [30.0, rng.choice([30.0, rng.uniform(0, 30)])]
    elif klass == "far-frame":
        kappa = 10 ** rng.uniform(5.5, 6)
        dist = 10 ** rng.uniform(2, np.log10(300))
    elif klass in ("huge-units", "float-edge-units"):
        kappa = 10 ** rng.uniform(0, 2)
        dist = rng.uniform(0, 3)
        lo, hi = (13, 75) if klass == "huge-units" else (80, 150)
        s = 10 ** (rng.choice([-1, 1]) * rng.uniform(lo, hi))
        a = 10 ** rng.uniform(-3, 3)
        nfix = int(rng.integers(0, 2))
        distances = rng.uniform(0, reach, 2)
    else:  # pragma: no cover
        raise ValueError(klass)
    M, centre, ell = behaviour(rng, kind, form, kappa, dist, s, a)
    doc = {form: M.tolist(), "seed": i}
    if nfix:
        names = rng.permutation(5)[:nfix] + 1
        doc["fixed"] = place_fixed(rng, kind, names, centre, ell, distances)
    return doc


_CLASS_ID = {"ill": 1, "units": 2, "far100": 3, "ill-far": 4, "far-frame": 5, "huge-units": 6,
             "float-edge-units": 7}


# --------------------------------------------------------------------------------------------
# the check
# --------------------------------------------------------------------------------------------

def judge(folder: Path, kind: str, doc: dict, label: str):
    """Run one spec through the CLI; return (outcome, problem or None)."""
    spec = folder / f"{label}.yaml"
    spec.write_text(dump_yaml(doc))
    out = folder / f"{label}.mechanism.yaml"
    out.unlink(missing_ok=True)
    r = RUNNER.invoke(app, [kind, str(spec), "-o", str(out), "--no-svg"])
    text = r.output
    if not (r.exception is None or isinstance(r.exception, SystemExit)):
        return "crash", f"crashed: {r.exception!r}"
    if "Traceback" in text or "internal error" in text:
        return "crash", text.strip()
    if r.exit_code == 0:
        if not out.exists():
            return "wrong", "exit 0 but no mechanism file"
        try:
            mech = load_mechanism(out)
        except Exception as exc:  # the file csynth wrote must load
            return "wrong", f"written file does not load: {exc}"
        rep = verify(kind, mech.target.matrix, mech.target.form, mech.geometry, mech.values)
        if not rep["realized"]:
            return "wrong", f"written mechanism does not verify: ε = {rep['epsilon']:.3e} > τ = {rep['tolerance']:.3e}"
        if not np.all(mech.values > 0):
            return "wrong", f"written values not all > 0: {mech.values.tolist()}"
        return "realized", None
    if out.exists():
        return "wrong", f"exit {r.exit_code} but a mechanism file was written"
    lines = r.stderr.splitlines()
    if len(lines) != 1 or not lines[0].startswith(f"{spec}: ") or len(lines[0]) <= len(f"{spec}: "):
        return "noise", f"exit {r.exit_code}, stderr not one line with a reason: {lines}"
    if r.exit_code == 3:
        return "exit 3", None
    if r.exit_code == 2 and "numerically singular" in lines[0]:
        form = "compliance" if "compliance" in doc else "stiffness"
        if float(normalization(np.array(doc[form]), form).kappa) > tolerances.KAPPA_LIMIT:
            return "singular", None
    return f"exit {r.exit_code}", f"a valid spec refused with exit {r.exit_code}: {lines[0]}"


# Specs per class: sized for the suite (every class, kind and form; about half the seeds of
# before the suite was sized); CSYNTH_LARGE=1 runs the former counts.
def _count(suite, large):
    return large if os.environ.get("CSYNTH_LARGE") == "1" else suite


CASES = [
    ("ill", "serial", "compliance", _count(15, 30)),
    ("ill", "parallel", "compliance", _count(12, 24)),
    ("ill", "parallel", "stiffness", _count(12, 24)),
    ("units", "serial", "compliance", _count(15, 30)),
    ("units", "parallel", "stiffness", _count(15, 30)),
    ("far100", "serial", "compliance", _count(15, 30)),
    ("far100", "parallel", "stiffness", _count(15, 30)),
    ("ill-far", "serial", "compliance", _count(12, 24)),
    ("ill-far", "parallel", "stiffness", _count(12, 24)),
    ("far-frame", "parallel", "stiffness", _count(15, 30)),
    ("far-frame", "serial", "stiffness", _count(10, 20)),
    ("huge-units", "serial", "compliance", _count(10, 20)),
    ("huge-units", "parallel", "stiffness", _count(10, 20)),
    ("float-edge-units", "serial", "compliance", 10),
    ("float-edge-units", "parallel", "stiffness", 10),
]


@pytest.mark.timeout(120)
@pytest.mark.parametrize("klass, kind, form, n", CASES,
                         ids=[f"{c}-{k}-{f}" for c, k, f, _ in CASES])
def test_extreme_specs_are_realized_or_honestly_refused(tmp_path, klass, kind, form, n):
    tally = Counter()
    problems = []
    for i in range(n):
        doc = make_spec(klass, kind, form, i)
        outcome, problem = judge(tmp_path, kind, doc, f"{klass}-{i}")
        tally[outcome] += 1
        if problem is not None:
            problems.append(f"spec {i}: {problem}\n    {dump_yaml(doc).strip()[:600]}")
    print(f"{klass} {kind} ({form}): " + ", ".join(f"{k} {v}" for k, v in sorted(tally.items())))
    assert not problems, (f"{len(problems)} of {n} {klass} {kind} specs ({dict(tally)}):\n"
                          + "\n".join(problems[:3]))


# --------------------------------------------------------------------------------------------
# minimal reproductions of what the classes above found
# --------------------------------------------------------------------------------------------

@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_tiny_rotational_compliance_writes_a_loadable_file(tmp_path, kind):
    """κ = 1 with c_φ = 3e-262 (ℓ ≈ 8e130 units): a valid behaviour.  Whatever csynth writes
    must load and verify (a ``.inf`` anywhere in the file makes its own reader refuse it)."""
    doc = {"compliance": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.1481817113766174e-262]]}
    outcome, problem = judge(tmp_path, kind, doc, "tiny-cphi")
    assert problem is None, problem


# κ = 1e6 (inside the envelope), the stiffness centre 300 ℓ from the origin along the stiff
# direction, no fixed components: exactly positive definite (the exact Schur complement
# k33 − vᵀ D_K⁻¹ v is 0.99999920, i.e. c_φ = 1), u·γ ≈ 1e-5.
K_FAR_FRAME = [
    [87333.1052129683, -282320.95437628095, 88656061.99840187],
    [-282320.95437628095, 912667.8947870317, -286600946.7376818],
    [88656061.99840187, -286600946.7376818, 90000000001.0],
]


def _far_frame_stiffness(kappa, d, th):
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    DK = R @ np.diag([1.0, kappa]) @ R.T
    stiff = R[:, 1]
    cx, cy = -stiff[1] * d, stiff[0] * d
    Ti = np.array([[1, 0, -cy], [0, 1, cx], [0, 0, 1.0]])
    K0 = np.zeros((3, 3))
    K0[:2, :2] = DK
    K0[2, 2] = 1.0
    K = Ti.T @ K0 @ Ti
    return 0.5 * (K + K.T)


def _exact_schur(K):
    from fractions import Fraction as F

    q = [[F(float(x)) for x in row] for row in K]
    a, b, c = q[0]
    d, e, f = q[1]
    i = q[2][2]
    det2 = a * e - b * d
    x0 = (e * c - b * f) / det2
    x1 = (-d * c + a * f) / det2
    return float(i - (c * x0 + f * x1))


@pytest.mark.timeout(20)
def test_far_frame_stiffness_normalization_is_accurate():
    """The centre-frame c_φ of K_FAR_FRAME is 1.0000008 exactly; csynth's normalization must
    get it to a few digits (u·γ ≈ 1e-5 allows ~1e-5), not 0.46."""
    c_phi_exact = 1.0 / _exact_schur(K_FAR_FRAME)
    assert abs(c_phi_exact - 1.0) < 1e-5
    n = normalization(K_FAR_FRAME, "stiffness")
    assert abs(float(n.c_phi) / c_phi_exact - 1.0) < 1e-3, (float(n.c_phi), c_phi_exact)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("th", [0.257, 0.879])
@pytest.mark.parametrize("kind", ["parallel", "serial"])
def test_far_frame_stiffness_is_not_refused_as_indefinite(tmp_path, kind, th):
    """κ = 1e6, origin 300 ℓ away (inside the envelope): exit 0, not "matrix is not positive
    definite" (csynth computes c_φ = −68.6 and −0.15 for these two)."""
    K = _far_frame_stiffness(1e6, 300.0, th)
    assert _exact_schur(K) > 0.99
    outcome, problem = judge(tmp_path, kind, {"stiffness": K.tolist()}, "far-frame")
    assert problem is None, problem
    assert outcome == "realized"


# κ = 1e8 (below KAPPA_LIMIT), compliance centre 3 ℓ from the origin, no fixed components:
# ``csynth serial`` realizes it; ``csynth parallel`` converts it to a stiffness and then calls
# that (non-existent) ``stiffness`` field "not positive definite".
C_KAPPA_1E8 = [
    [7.34128563333361, 3.4707321164661997, 3.3796026357163687],
    [3.4707321164661997, 2.6587144666663898, 1.9963684129372625],
    [3.3796026357163687, 1.9963684129372625, 1.7119111846047406],
]


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_ill_conditioned_compliance_is_not_refused_as_indefinite(tmp_path, kind):
    n = normalization(C_KAPPA_1E8, "compliance")
    assert 0.9e8 < float(n.kappa) < 1.1e8 < tolerances.KAPPA_LIMIT
    outcome, problem = judge(tmp_path, kind, {"compliance": C_KAPPA_1E8}, "kappa-1e8")
    assert problem is None, problem


@pytest.mark.timeout(60)
@pytest.mark.parametrize("command", ["parallel", "serial"])
def test_successful_runs_print_nothing_on_stderr(tmp_path, command):
    """A realized extreme spec (c_φ = 3e-262: construction points overflow to infinity on the
    way) is a success: the one-line report on stdout, nothing on stderr (no numpy warnings).

    One real process (Python's default warning filters, which pytest's capture would hide) runs
    the three commands through the console entry point one after the other; before each it
    writes a marker line to stderr, so stderr must be exactly the three markers, and each
    command's exit status is printed."""
    import json
    import subprocess
    import sys

    spec = tmp_path / "tiny.yaml"
    spec.write_text(dump_yaml({"compliance": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                                              [0.0, 0.0, 3.1481817113766174e-262]]}))
    mech = str(tmp_path / "m.mechanism.yaml")
    # -q: csynth's own warnings (its springs cross: a conflict) silenced, numpy's would not be
    commands = [[command, str(spec), "-o", mech, "--svg", str(tmp_path / "m.svg"), "-q"], ["verify", mech],
                ["draw", mech, "-o", str(tmp_path / "again.svg")]]
    script = ("import json, sys\nfrom compliance_synth.cli.main import main\n"
              "for args in json.loads(sys.argv[1]):\n"
              "    print('@@', args[0], file=sys.stderr, flush=True)\n"
              "    sys.argv = ['csynth', *args]\n"
              "    try:\n        main()\n        code = 0\n"
              "    except SystemExit as exc:\n        code = exc.code or 0\n"
              "    sys.stdout.flush()\n    print('exit', args[0], code, flush=True)\n")
    root = Path(__file__).resolve().parent.parent
    r = subprocess.run([sys.executable, "-c", script, json.dumps(commands)], capture_output=True, text=True,
                       cwd=root)
    assert r.returncode == 0, r.stderr
    assert [ln for ln in r.stdout.splitlines() if ln.startswith("exit ")] == \
        [f"exit {args[0]} 0" for args in commands], r.stdout + r.stderr
    assert r.stderr.splitlines() == [f"@@ {args[0]}" for args in commands], r.stderr  # nothing else
    assert (tmp_path / "m.svg").is_file() and (tmp_path / "again.svg").is_file()


@pytest.mark.timeout(20)
@pytest.mark.parametrize("entry, code", [(1e308, 2), (1e301, 2), (1e300, 0), (1e-300, 0), (1e-301, 2)])
def test_entries_near_the_float_limits_are_realized_or_refused_by_name(tmp_path, entry, code):
    """Entries up to 1e±300 are computed with; beyond, exit 2 naming the field and asking for
    other units (never a wrong "not positive definite" or "no admissible mechanism")."""
    doc = {"compliance": (np.eye(3) * entry).tolist()}
    outcome, problem = judge(tmp_path, "serial", doc, "edge")
    if code == 0:
        assert problem is None and outcome == "realized", problem
    else:
        spec = tmp_path / "edge.yaml"
        r = RUNNER.invoke(app, ["serial", str(spec), "--no-svg", "-o", str(tmp_path / "x.mechanism.yaml")])
        assert r.exit_code == 2
        assert r.stderr.startswith(f"{spec}: compliance: matrix entries beyond 1e+300")
        assert "other units" in r.stderr and len(r.stderr.splitlines()) == 1


@pytest.mark.timeout(20)
@pytest.mark.parametrize("text", ["1e-400", "-2.5e-330", "0.000001e-320"])
def test_a_literal_that_underflows_to_zero_is_refused_not_zeroed(tmp_path, text):
    """No silent change of the user's numbers: a non-zero literal that rounds to 0.0 is an error
    naming the field (exit 2), while ``0.0e-400`` (zero) and the subnormal 5e-324 are numbers."""
    spec = tmp_path / "uf.yaml"
    spec.write_text("mechanism: serial\ncompliance:\n"
                    f"- [1.0, {text}, 0.0]\n- [{text}, 1.0, 0.0]\n- [0.0, 0.0, 1.0]\n")
    r = RUNNER.invoke(app, ["serial", str(spec), "--no-svg", "-o", str(tmp_path / "x.mechanism.yaml")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"{spec}: compliance: row 1: {text} is not zero but rounds to 0")
    assert len(r.stderr.splitlines()) == 1
    for ok in ("0.0e-400", "5e-324"):
        spec.write_text("mechanism: serial\ncompliance:\n"
                        f"- [1.0, {ok}, 0.0]\n- [{ok}, 1.0, 0.0]\n- [0.0, 0.0, 1.0]\n")
        r = RUNNER.invoke(app, ["serial", str(spec), "--no-svg", "-o", str(tmp_path / "x.mechanism.yaml")])
        assert r.exit_code == 0, r.output
