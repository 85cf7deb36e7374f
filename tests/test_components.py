"""Any number of components (3 to 8), with up to n − 1 of them placed by the designer.

Every mechanism here is judged by recomputing its matrix exactly from the returned numbers
(ε ≤ τ, accuracy.exact_error), with values > 0, fixed components honoured bit for bit and the
degeneracy bar of docs/definitions.md.
"""
from __future__ import annotations

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.behaviour.accuracy import exact_error, tolerance
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.behaviour.frames import normalization
from compliance_synth.synthesis.remainder import four_component_condition
from compliance_synth.behaviour.achieved import achieved_exact_matrix
from compliance_synth.behaviour.duality import SERIAL, PARALLEL

KINDS = {"serial": SERIAL, "parallel": PARALLEL}


def _target(rng):
    A = rng.standard_normal((3, 3))
    C = A @ A.T + 0.3 * np.eye(3)
    return C


def _written(kind, r):
    if kind == "serial":
        return r.positions
    return np.concatenate([r.points, r.directions], axis=-1)


def _synth(kind, M, **kw):
    return (cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel)(M, **kw)


def _fixed_near_centre(kind, M, names, rng, low=0.3, high=3.0):
    """Fixed components ``low``–``high`` ℓ from the centre, in the given frame."""
    n = normalization(np.asarray(M, float), KINDS[kind].form)
    c, ell = np.asarray(n.centre, float), float(n.ell)
    out = {}
    for nm in names:
        a = rng.uniform(0, 2 * np.pi)
        rad = rng.uniform(low, high) * ell
        p = c + rad * np.array([np.cos(a), np.sin(a)])
        if kind == "serial":
            out[nm] = tuple(p)
        else:
            b = rng.uniform(0, np.pi)
            out[nm] = {"point": tuple(p), "direction": (np.cos(b), np.sin(b))}
    return out


def _judge(kind, M, r, fixed):
    """The realization judged from the numbers as a file would carry them."""
    W = _written(kind, r)
    own = KINDS[kind].form
    eps = exact_error(M, own, achieved_exact_matrix(KINDS[kind], W, r.values), own)
    assert eps <= float(tolerance(np.asarray(M, float), own)), eps
    assert np.all(r.values > 0)
    for nm, given in fixed.items():
        i = r.names.index(nm)
        if kind == "serial":
            assert tuple(r.positions[i]) == tuple(given)
        else:
            assert tuple(r.points[i]) == tuple(given["point"])
    assert r.degeneracy >= 1e-3 or r.warnings


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4, 6, 7, 8])
def test_every_target_realized_with_up_to_n_minus_3_fixed(kind, n):
    rng = np.random.default_rng(100 + n)
    names = KINDS[kind].names_of(n)
    for k in range(0, n - 2):
        for trial in range(4):
            M = _target(rng)
            if kind == "parallel":
                M = np.linalg.inv(M)
            chosen = [names[i] for i in rng.choice(n, k, replace=False)]
            fixed = _fixed_near_centre(kind, M, chosen, rng)
            r = _synth(kind, M, fixed=fixed, seed=trial, components=n)
            assert r.elements.shape == (n, 3) and r.names == names
            _judge(kind, M, r, fixed)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4, 5, 6, 8])
def test_n_minus_2_fixed_in_general_position(kind, n):
    """k = n − 2 fixed 0.3–3 ℓ from the centre: realized (five with three fixed included)."""
    rng = np.random.default_rng(200 + n)
    names = KINDS[kind].names_of(n)
    realized = 0
    trials = 8
    for trial in range(trials):
        M = _target(rng)
        if kind == "parallel":
            M = np.linalg.inv(M)
        fixed = _fixed_near_centre(kind, M, [names[i] for i in rng.choice(n, n - 2, replace=False)], rng)
        try:
            r = _synth(kind, M, fixed=fixed, seed=trial, components=n)
        except NoMechanismError as exc:
            assert "no admissible" in str(exc)
            continue
        _judge(kind, M, r, fixed)
        realized += 1
    assert realized >= trials - 1


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
def test_n_minus_1_fixed_from_a_realizing_mechanism(kind, n):
    """Drawn mechanisms given back with n − 1 components fixed are realized."""
    rng = np.random.default_rng(300 + n)
    names = KINDS[kind].names_of(n)
    for trial in range(4):
        M = _target(rng)
        if kind == "parallel":
            M = np.linalg.inv(M)
        drawn = _synth(kind, M, seed=trial, components=n)
        keep = rng.choice(n, n - 1, replace=False)
        if kind == "serial":
            fixed = {names[i]: tuple(drawn.positions[i]) for i in keep}
        else:
            fixed = {names[i]: {"point": tuple(drawn.points[i]), "direction": tuple(drawn.directions[i])}
                     for i in keep}
        r = _synth(kind, M, fixed=fixed, seed=trial, components=n)
        _judge(kind, M, r, fixed)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_four_components_three_fixed_follow_the_closed_form(kind):
    """n = 4, k = 3: realized exactly when G₁₂G₁₃G₂₃ > 0 and every w_i > 0."""
    from compliance_synth.numerics.linalg3 import cholesky3, solve_lower3
    from compliance_synth.synthesis.core import _fixed_whitened
    from compliance_synth.synthesis.parallel import fixed_springs
    from compliance_synth.synthesis.serial import fixed_joints
    from compliance_synth.behaviour.frames import normalization as norm_of

    rng = np.random.default_rng(4)
    kd = KINDS[kind]
    names = kd.names_of(4)
    outcomes = {True: 0, False: 0}
    for trial in range(40):
        M = _target(rng)
        if kind == "parallel":
            M = np.linalg.inv(M)
        fixed = _fixed_near_centre(kind, M, names[:3], rng, 0.2, 2.0)
        raw = (fixed_joints(fixed) if kind == "serial" else fixed_springs(fixed)[0])
        nrm = norm_of(M[None], kd.form)
        fw = _fixed_whitened(kd, nrm, np.array(list(raw.values())))
        Mn = nrm.whitened / np.trace(nrm.whitened, axis1=-2, axis2=-1)[:, None, None]
        w, _, _, product = four_component_condition(solve_lower3(cholesky3(Mn)[:, None], fw))
        feasible = bool(product[0] > 0 and np.all(w[0] > 0))
        try:
            r = _synth(kind, M, fixed=fixed, seed=trial, components=4)
            assert feasible
            _judge(kind, M, r, fixed)
        except NoMechanismError as exc:
            assert not feasible, str(exc)
            assert "G12·G13·G23" in str(exc)
        outcomes[feasible] += 1
    assert outcomes[True] and outcomes[False]  # both sides of the condition were exercised


def test_three_joints_one_at_the_compliance_centre_is_refused_with_the_reason():
    C = np.diag([1.0, 2.0, 0.5])  # compliance centre at the origin
    with pytest.raises(NoMechanismError, match="prismatic"):
        cs.synthesize_serial(C, fixed={"J2": (0.0, 0.0)}, components=3)


def test_three_springs_one_through_the_stiffness_centre_is_realized():
    """The dual is not an exception: the two free springs come out parallel, which lines may be."""
    K = np.diag([1.0, 2.0, 0.5])
    fixed = {"S1": {"point": (0.0, 0.0), "direction": (1.0, 0.0)}}
    r = cs.synthesize_parallel(K, fixed=fixed, components=3)
    _judge("parallel", K, r, fixed)


def test_components_and_fixed_names_are_checked():
    C = np.diag([1.0, 2.0, 0.5])
    for bad in (2, 9, 5.0, True, "5"):
        with pytest.raises(SpecError, match="components|from 3 to 8"):
            cs.synthesize_serial(C, components=bad)
    with pytest.raises(SpecError, match=r"expected J1\.\.J4"):
        cs.synthesize_serial(C, fixed={"J5": (1.0, 1.0)}, components=4)
    with pytest.raises(SpecError, match="at most 3 of the 4 joints"):
        cs.synthesize_serial(C, fixed={f"J{i}": (i, 1.0) for i in range(1, 5)}, components=4)
    with pytest.raises(SpecError, match="five components"):
        cs.synthesize_serial(C, components=4, construction={"J5": (1.0, 1.0)})


def test_stacks_share_n():
    rng = np.random.default_rng(9)
    Ms = np.stack([_target(rng) for _ in range(6)]).reshape(2, 3, 3, 3)
    r = cs.synthesize_serial(Ms, components=7, seed=np.arange(6).reshape(2, 3).tolist())
    assert r.positions.shape == (2, 3, 7, 2) and r.compliances.shape == (2, 3, 7)
    assert bool(np.all(r.ok))


def test_five_with_three_fixed_is_always_realizable():
    rng = np.random.default_rng(53)
    for trial in range(6):
        M = _target(rng)
        fixed = _fixed_near_centre("serial", M, ["J1", "J3", "J5"], rng)
        r = cs.synthesize_serial(M, fixed=fixed, seed=trial)
        _judge("serial", M, r, fixed)


def test_collinear_fixed_joints_are_the_designers_choice():
    """Three mounting holes on one straight edge: realized, with a warning (not refused)."""
    C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    fixed = {"J1": (-2.0, -2.0), "J3": (0.0, -2.0), "J5": (2.0, -2.0)}
    r = cs.synthesize_serial(C, fixed=fixed, seed=0)
    _judge("serial", C, r, fixed)
    assert any("collinear" in w for w in r.warnings)


# --- through the files: what a user gets from `csynth serial|parallel` and `csynth verify` -----

def _spec_text(kind, M, n, fixed, seed):
    from compliance_synth.schemas.yaml_writer import dump_yaml

    doc = {"mechanism": kind, KINDS[kind].form: np.asarray(M).tolist(), "components": n, "seed": seed}
    if fixed:
        doc["fixed"] = {k: (list(v) if kind == "serial" else {"point": list(v["point"]),
                                                              "direction": list(v["direction"])})
                        for k, v in fixed.items()}
    return dump_yaml(doc)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4, 6, 7, 8])
def test_written_files_verify_for_every_n(kind, n, tmp_path):
    """Judged from the file: re-read and validated, ε exact from the written numbers, values > 0,
    fixed components as given, every component named J1..Jn / S1..Sn; the file without its values
    verifies too (the non-negative least-squares values)."""
    from compliance_synth.cli.pipeline import synthesize_spec
    from compliance_synth.schemas.mechanism import validate_mechanism
    from compliance_synth.schemas.yaml_loader import load_yaml_bytes

    rng = np.random.default_rng(500 + n)
    names = KINDS[kind].names_of(n)
    for trial in range(2):
        M = _target(rng)
        if kind == "parallel":
            M = np.linalg.inv(M)
        fixed = _fixed_near_centre(kind, M, names[: max(0, n - 3)], rng)
        spec = tmp_path / f"{kind}-{n}-{trial}.yaml"
        spec.write_text(_spec_text(kind, M, n, fixed, trial))
        out = synthesize_spec(spec, None, svg=trial == 0)
        assert out.status == "realized", out.message
        assert out.svg_text is None or f"({n} {'joints' if kind == 'serial' else 'springs'})" in out.svg_text
        doc = load_yaml_bytes(out.mechanism_text.encode())
        mech = validate_mechanism(doc, "file")
        assert [c.name for c in mech.components] == list(names)
        report = cs.verify(mech)
        assert report["realized"] and report["epsilon"] <= report["tolerance"]
        assert all(c["value"] > 0 for c in report["components"])
        W = mech.geometry
        for i, nm in enumerate(names):
            if nm in fixed:
                given = fixed[nm] if kind == "serial" else fixed[nm]["point"]
                assert tuple(W[i, :2]) == tuple(given)
        key = "compliance" if kind == "serial" else "stiffness"
        for c in doc["joints" if kind == "serial" else "springs"]:
            del c[key]
        del doc["achieved"]
        bare = cs.verify(validate_mechanism(doc, "file"))
        assert bare["realized"], bare["diagnosis"]
        assert all(c["value"] >= 0 for c in bare["components"])


def test_nonnegative_least_squares_matches_a_brute_force_search():
    from itertools import combinations

    from compliance_synth.numerics.linalg3 import nonnegative_least_squares

    rng = np.random.default_rng(11)
    for _ in range(200):
        A = rng.standard_normal((6, int(rng.integers(3, 9))))
        b = rng.standard_normal(6)
        x = nonnegative_least_squares(A, b)
        assert np.all(x >= 0)
        best = np.linalg.norm(b)
        for size in range(1, min(6, A.shape[1]) + 1):
            for cols in combinations(range(A.shape[1]), size):
                z, *_ = np.linalg.lstsq(A[:, cols], b, rcond=None)
                if np.all(z >= 0):
                    best = min(best, np.linalg.norm(A[:, cols] @ z - b))
        assert np.linalg.norm(A @ x - b) <= best * (1 + 1e-9) + 1e-12


def test_components_option_overrides_the_spec(tmp_path):
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    spec = tmp_path / "s.yaml"
    spec.write_text("compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\ncomponents: 4\n")
    out = tmp_path / "m.yaml"
    r = CliRunner().invoke(app, ["serial", str(spec), "--components", "6", "-o", str(out), "--no-svg"])
    assert r.exit_code == 0, r.output
    assert out.read_text().count("- name: J") == 6
    r = CliRunner().invoke(app, ["serial", str(spec), "--components", "9", "--no-svg"])
    assert r.exit_code == 2


def _envelope_case(rng, kind, klass, n):
    """The envelope classes of tests/population.py for ``n`` components and k ≤ n − 3 fixed: κ up
    to 1e6 with fixed components up to 3 ℓ away, up to 30 ℓ at κ ≤ 1e2, a fixed one exactly at the
    centre; any frame (centre up to 5 ℓ from the origin), lengths and values scaled 1e-3..1e3."""
    from population import compliance_with

    s, a = 10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3)
    kappa, reach = {"ill": (10 ** rng.uniform(4, 6), 3.0), "far": (10 ** rng.uniform(0, 2), 30.0)}.get(
        klass, (10 ** rng.uniform(0, 6), 3.0))
    C, centre, ell = compliance_with(rng, kappa, rng.uniform(0, 5), s, a)
    top = n - 3
    k = {"free": 0, "most": top, "ill": int(rng.integers(0, top + 1))}.get(klass, min(1, top) if klass != "far"
                                                                        else int(rng.integers(min(1, top), top + 1)))
    fixed = {}
    for j, i in enumerate(rng.permutation(n)[:k] + 1):
        phi = rng.uniform(0, 2 * np.pi)
        p = centre + rng.uniform(0, reach) * ell * np.array([np.cos(phi), np.sin(phi)])
        if klass == "centre" and j == 0:
            p = centre.copy()
        if kind == "serial":
            fixed[f"J{i}"] = (float(p[0]), float(p[1]))
        else:
            d = rng.normal(size=2)
            fixed[f"S{i}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return C, fixed


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4, 6, 7, 8])
def test_envelope_for_every_n_judged_from_the_file(kind, n, tmp_path):
    """The acceptance, sized for the suite (the full counts: benchmarks/components.py):
    every envelope class with k ≤ n − 3 fixed is realized, judged from the written file."""
    from compliance_synth import stiffness_from_compliance
    from compliance_synth.cli.pipeline import synthesize_spec
    from compliance_synth.schemas.mechanism import validate_mechanism
    from compliance_synth.schemas.yaml_loader import load_yaml_bytes

    rng = np.random.default_rng(700 + 10 * n + (kind == "parallel"))
    for klass in ("free", "most", "ill", "far", "centre"):
        for trial in range(2):
            C, fixed = _envelope_case(rng, kind, klass, n)
            M = C if kind == "serial" else stiffness_from_compliance(C)
            spec = tmp_path / f"{klass}-{trial}.yaml"
            spec.write_text(_spec_text(kind, M, n, fixed, trial))
            out = synthesize_spec(spec, None, svg=False)
            assert out.status == "realized", (klass, fixed, out.message)
            report = cs.verify(validate_mechanism(load_yaml_bytes(out.mechanism_text.encode()), "f"))
            assert report["realized"] and all(c["value"] > 0 for c in report["components"]), (klass, report)
            assert report["degeneracy"] >= 1e-3 or out.warnings, (klass, report["degeneracy"])


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("n", [3, 4])
def test_the_construction_record_states_what_the_literature_says_for_three_and_four(kind, n):
    """n = 3: T_ij = C·w_ij is the third joint (dually w_ij = K·t_ij the third axis); n = 4: T_ij on
    the line through the other two joints (w_ij through the point where the other two axes meet)."""
    from compliance_synth.design.record import construction_record
    from compliance_synth.geometry.screws import twist_from_point, wrench_from_line

    rng = np.random.default_rng(40 + n)
    for trial in range(5):
        M = _target(rng)
        if kind == "parallel":
            M = np.linalg.inv(M)
        r = _synth(kind, M, seed=trial, components=n)
        rec = construction_record(r)
        assert rec["statement"].startswith({3: "three", 4: "four"}[n])
        E = r.elements / np.linalg.norm(r.elements, axis=-1, keepdims=True)
        for i, j in [(a, b) for a in range(n) for b in range(a + 1, n)]:
            ij = f"{i + 1}{j + 1}"
            others = [k for k in range(n) if k not in (i, j)]
            if kind == "serial":
                T = twist_from_point(np.array(rec["points"][f"T{ij}"]))
                if n == 3:
                    assert np.allclose(rec["points"][f"T{ij}"], r.positions[others[0]], atol=1e-9)
                else:  # on the line through the other two joints: det[t_p, t_q, T] = 0
                    assert abs(np.linalg.det(np.stack([E[others[0]], E[others[1]], T / np.linalg.norm(T)]))) < 1e-9
            else:
                w = rec["lines"][f"w{ij}"]
                W = wrench_from_line(np.array(w["point"]), np.array(w["direction"]))
                W = W / np.linalg.norm(W)
                if n == 3:  # the third axis, up to sign
                    assert min(np.linalg.norm(W - E[others[0]]), np.linalg.norm(W + E[others[0]])) < 1e-9
                else:  # through the meet of the other two axes: det[w_p, w_q, W] = 0
                    assert abs(np.linalg.det(np.stack([E[others[0]], E[others[1]], W]))) < 1e-9
