"""Properties stated exactly (equivariance under units and translation, seed determinism), for both mechanism kinds, on seeded populations drawn by hypothesis:

* units — lengths ×s and values ×α are C′ = α·S C S, S = diag(s, s, 1) (compliance) and
  K′ = α·T K T, T = diag(1, 1, s) (stiffness); the same seed gives the same mechanism with
  positions ×s and values ×α (to 1e-9, positions in ℓ, values relative; for the
  powers of two used here, bit for bit);
* translation — the same seed gives the same mechanism moved, to 1e-9;
* rotation — the result realizes the rotated spec;
* seeds matter — where nothing pins the design, different seeds give different mechanisms;
* same seed → same bytes of the mechanism file and the SVG (the CLI, run twice);
* duality — a serial realization of C = M read as lines is a parallel realization of K = M
  (and the other way round), and both `csynth serial` and `csynth parallel` on M verify;
* the stacked API — element i of a stack equals the single call with seed s + i bitwise, and one
  invalid element fails alone (ok False, NaN arrays, a message).
"""
from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth import (CsynthError, stiffness_from_compliance, synthesize_parallel,
                              synthesize_serial)
from compliance_synth.behaviour.frames import normalization
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_writer import dump_yaml

from population import (CLASSES, compliance_with, envelope_case, exact_parts,
                        exact_translation_pair, short)

KINDS = ("serial", "parallel")
FORM = {"serial": "compliance", "parallel": "stiffness"}
EQUIVARIANCE_TOL = 1e-9   # units and translation, positions in ℓ and values relative
DIFFERENT = 1e-6          # seeds matter: some component moves by more than this (ℓ, whitened)
DEGENERACY_MIN = 1e-3

PROPERTY = settings(max_examples=int(__import__("os").environ.get("PROP_N", 20)), derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
SLOW = settings(max_examples=4, derandomize=True, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

population_seeds = st.integers(0, 2**32 - 1)
synthesis_seeds = st.integers(0, 2**31 - 1)


def _symmetric(M):
    M = np.asarray(M, float)
    return 0.5 * (M + M.T)


def _case(kind, klass, pop_seed):
    """(M in the kind's own form, fixed in API form, ℓ, label) from the shared population."""
    rng = np.random.default_rng([pop_seed, CLASSES.index(klass), KINDS.index(kind)])
    C, fixed = envelope_case(rng, kind, klass)
    M = C if kind == "serial" else stiffness_from_compliance(C)
    ell = float(normalization(M, FORM[kind]).ell)
    label = f"{kind}/{klass} population seed {pop_seed} fixed {sorted(fixed)}"
    return M, fixed, ell, label


def _draws(pop_seed):
    """The transformation's own random numbers: from the population seed, so that every example
    hypothesis generates is a fresh draw (hypothesis-drawn floats favour trivial values like 0)."""
    return np.random.default_rng([pop_seed, 31337])


def _synth(kind, M, fixed, seed):
    return (synthesize_serial if kind == "serial" else synthesize_parallel)(M, fixed=fixed, seed=seed)


def _geometry(kind, r):
    """Written-geometry rows for verify: positions (5, 2) or (px, py, dx, dy) (5, 4)."""
    if kind == "serial":
        return np.asarray(r.positions, float)
    return np.hstack([r.points, r.directions])


def _lines_close(p1, d1, p2, d2, ell):
    """Largest deviation (ℓ; directions as plain numbers) between two written axes, up to the
    sign of the direction: the axis is a line, its direction's sign carries no meaning."""
    sign = 1.0 if float(np.dot(d1, d2)) >= 0 else -1.0
    return max(float(np.max(np.abs(p1 - p2))) / ell, float(np.max(np.abs(d1 - sign * d2))))


def _compare(kind, r_expected_pos, r_expected_dir, r_expected_val, r, ell):
    """(position deviation in ℓ, largest relative value deviation) of result r vs the expectation."""
    if kind == "serial":
        dp = float(np.max(np.abs(r.positions - r_expected_pos))) / ell
    else:
        dp = max(_lines_close(r.points[i], r.directions[i], r_expected_pos[i], r_expected_dir[i], ell)
                 for i in range(5))
    dv = float(np.max(np.abs(r.values / r_expected_val - 1.0)))
    return dp, dv


# ----------------------------------------------------------------------------------------------
# Units
#
# The scales are powers of two (2^-10..2^10, i.e. 1e-3..1e3), so the scaled spec C′ = α·S C S
# (K′ = α·T K T) is exactly the scaled behaviour: rounding an arbitrary scaling would itself move
# the behaviour by up to u·γ (≈ 1e-8 for κ = 1e6 with the origin 5 ℓ away), more than the 1e-9 the
# property states, and the test would judge the rounding of its own input instead of the engine.

@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(CLASSES), pop_seed=population_seeds, seed=synthesis_seeds)
def test_units_scale_the_same_mechanism(kind, klass, pop_seed, seed):
    M, fixed, ell, label = _case(kind, klass, pop_seed)
    k_s, k_a = (int(k) for k in _draws(pop_seed).integers(-10, 11, size=2))
    s, a = 2.0 ** k_s, 2.0 ** k_a
    if kind == "serial":
        X = np.diag([s, s, 1.0])                        # C′ = α S C S
        fixed2 = {k: (s * v[0], s * v[1]) for k, v in fixed.items()}
    else:
        X = np.diag([1.0, 1.0, s])                      # K′ = α T K T
        fixed2 = {k: {"point": (s * v["point"][0], s * v["point"][1]), "direction": v["direction"]}
                  for k, v in fixed.items()}
    M2 = a * X @ M @ X                                   # exact (powers of two)
    assert np.array_equal(M2, M2.T)
    r1 = _synth(kind, M, fixed, seed)
    r2 = _synth(kind, M2, fixed2, seed)
    if kind == "serial":
        exp_pos, exp_dir = s * r1.positions, None
    else:
        exp_pos, exp_dir = s * r1.points, r1.directions
    dp, dv = _compare(kind, exp_pos, exp_dir, a * r1.values, r2, s * ell)
    # 1e-9 is the bound; the engine works in units prescaled by powers of two
    # (frames.normalization), so the two syntheses are the same computation: equal bit for bit.
    assert dp == 0 and dv == 0, (
        f"{label}, seed {seed}, s = 2^{k_s}, α = 2^{k_a}: positions differ by {dp:.3e} ℓ, values by "
        f"{dv:.3e} (relative)\nexpected positions ×s:\n{exp_pos}\ngot:\n"
        f"{r2.positions if kind == 'serial' else r2.points}")


# ----------------------------------------------------------------------------------------------
# Translation
#
# The behaviour is assembled exactly (tests/population.py: short-mantissa centre-frame parts, a
# dyadic centre and shift) so that both frames hold exactly the same behaviour; fixed components
# are placed at dyadic offsets from the centre, so they move exactly too.

def _exact_fixed(kind, klass, rng, ell, centre):
    """Fixed components (offsets from the centre, exact floats) for a translation case."""
    nfix = {"free": 0, "one": 1, "two": 2, "centre": int(rng.integers(1, 3))}[klass]
    names = rng.permutation(5)[:nfix] + 1
    out = {}
    for k, i in enumerate(names):
        r = 0.0 if (klass == "centre" and k == 0) else rng.uniform(0.2, 3.0) * ell
        phi = rng.uniform(0, 2 * np.pi)
        off = [short(r * np.cos(phi), 6), short(r * np.sin(phi), 6)]
        if kind == "serial":
            out[f"J{i}"] = off
        else:
            d = rng.normal(size=2)
            out[f"S{i}"] = {"point": off, "direction": [float(d[0]), float(d[1])]}
    return out


def _placed(kind, offsets, origin):
    """Fixed components at ``origin + offset``; None unless every sum is exact."""
    out = {}
    for name, v in offsets.items():
        off = v if kind == "serial" else v["point"]
        p = (origin[0] + off[0], origin[1] + off[1])
        if p[0] - origin[0] != off[0] or p[1] - origin[1] != off[1]:
            return None
        out[name] = p if kind == "serial" else {"point": p, "direction": tuple(v["direction"])}
    return out


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(("free", "one", "two", "centre")), pop_seed=population_seeds,
       seed=synthesis_seeds)
def test_translation_moves_the_same_mechanism(kind, klass, pop_seed, seed):
    rng = np.random.default_rng([pop_seed, 99, KINDS.index(kind)])
    log_kappa = rng.uniform(0.0, 6.0)
    parts = exact_parts(rng, kind, 10.0 ** log_kappa, 10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3))
    ell0 = parts[2]
    pair = exact_translation_pair(kind, parts, rng.uniform(-5, 5, 2) * ell0, rng.uniform(-5, 5, 2) * ell0)
    assume(pair is not None)
    M1, M2, c, d = pair
    offsets = _exact_fixed(kind, klass, rng, ell0, c)
    fixed1 = _placed(kind, offsets, c)
    fixed2 = _placed(kind, offsets, (c[0] + d[0], c[1] + d[1]))
    assume(fixed1 is not None and fixed2 is not None)
    ell = float(normalization(M1, FORM[kind]).ell)
    label = (f"{kind}/{klass} exact population seed {pop_seed}, κ = 10^{log_kappa:.3f}, centre {c}, "
             f"fixed {fixed1}")
    r1 = _synth(kind, M1, fixed1, seed)
    r2 = _synth(kind, M2, fixed2, seed)
    move = np.array(d)
    if kind == "serial":
        exp_pos, exp_dir = r1.positions + move, None
    else:
        exp_pos, exp_dir = r1.points + move, r1.directions
    dp, dv = _compare(kind, exp_pos, exp_dir, r1.values, r2, ell)
    assert dp <= EQUIVARIANCE_TOL and dv <= EQUIVARIANCE_TOL, (
        f"{label}, seed {seed}, moved by {d}: positions differ by {dp:.3e} ℓ, values by "
        f"{dv:.3e} (relative)\nexpected:\n{exp_pos}\ngot:\n{r2.positions if kind == 'serial' else r2.points}")


# ----------------------------------------------------------------------------------------------
# Units and translation with arbitrary real factors, on the well-conditioned part of the envelope
# (κ ≤ 1e2, centre within 1 ℓ of the origin, shifts up to 5 ℓ): there γ stays below ~1e4, so
# rounding the transformed spec moves the behaviour by < 1e-11 and 1e-9 judges the engine alone.

def _well_conditioned_case(kind, klass, pop_seed):
    rng = np.random.default_rng([pop_seed, 55, KINDS.index(kind), ("free", "one", "two").index(klass)])
    C, centre, ell = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 1),
                                     10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3))
    fixed = {}
    for i in rng.permutation(5)[:("free", "one", "two").index(klass)] + 1:
        p = centre + rng.uniform(0, 3) * ell * np.array([np.cos(phi := rng.uniform(0, 2 * np.pi)), np.sin(phi)])
        if kind == "serial":
            fixed[f"J{i}"] = (float(p[0]), float(p[1]))
        else:
            dd = rng.normal(size=2)
            fixed[f"S{i}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(dd[0]), float(dd[1]))}
    M = C if kind == "serial" else stiffness_from_compliance(C)
    ell = float(normalization(M, FORM[kind]).ell)
    return M, fixed, ell, f"{kind}/{klass} well-conditioned population seed {pop_seed} fixed {sorted(fixed)}"


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(("free", "one", "two")), pop_seed=population_seeds, seed=synthesis_seeds)
def test_units_any_real_factors(kind, klass, pop_seed, seed):
    M, fixed, ell, label = _well_conditioned_case(kind, klass, pop_seed)
    log_s, log_a = (float(x) for x in _draws(pop_seed).uniform(-3.0, 3.0, size=2))
    s, a = 10.0 ** log_s, 10.0 ** log_a
    if kind == "serial":
        X = np.diag([s, s, 1.0])
        fixed2 = {k: (s * v[0], s * v[1]) for k, v in fixed.items()}
    else:
        X = np.diag([1.0, 1.0, s])
        fixed2 = {k: {"point": (s * v["point"][0], s * v["point"][1]), "direction": v["direction"]}
                  for k, v in fixed.items()}
    M2 = _symmetric(a * X @ M @ X)
    r1 = _synth(kind, M, fixed, seed)
    r2 = _synth(kind, M2, fixed2, seed)
    exp_pos = s * (r1.positions if kind == "serial" else r1.points)
    dp, dv = _compare(kind, exp_pos, None if kind == "serial" else r1.directions, a * r1.values, r2, s * ell)
    assert dp <= EQUIVARIANCE_TOL and dv <= EQUIVARIANCE_TOL, (
        f"{label}, seed {seed}, s = {s!r}, α = {a!r}: positions differ by {dp:.3e} ℓ, values by "
        f"{dv:.3e} (relative)\nexpected positions ×s:\n{exp_pos}\ngot:\n"
        f"{r2.positions if kind == 'serial' else r2.points}")


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(("free", "one", "two")), pop_seed=population_seeds, seed=synthesis_seeds)
def test_translation_any_real_shift(kind, klass, pop_seed, seed):
    M, fixed, ell, label = _well_conditioned_case(kind, klass, pop_seed)
    shift = [float(x) for x in _draws(pop_seed).uniform(-5.0, 5.0, size=2)]
    a, b = shift[0] * ell, shift[1] * ell
    X = np.array([[1.0, 0.0, b], [0.0, 1.0, -a], [0.0, 0.0, 1.0]])
    if kind == "serial":
        M2 = _symmetric(X @ M @ X.T)
        fixed2 = {k: (v[0] + a, v[1] + b) for k, v in fixed.items()}
    else:
        Xi = np.array([[1.0, 0.0, -b], [0.0, 1.0, a], [0.0, 0.0, 1.0]])
        M2 = _symmetric(Xi.T @ M @ Xi)
        fixed2 = {k: {"point": (v["point"][0] + a, v["point"][1] + b), "direction": v["direction"]}
                  for k, v in fixed.items()}
    r1 = _synth(kind, M, fixed, seed)
    r2 = _synth(kind, M2, fixed2, seed)
    move = np.array([a, b])
    exp_pos = (r1.positions if kind == "serial" else r1.points) + move
    dp, dv = _compare(kind, exp_pos, None if kind == "serial" else r1.directions, r1.values, r2, ell)
    assert dp <= EQUIVARIANCE_TOL and dv <= EQUIVARIANCE_TOL, (
        f"{label}, seed {seed}, moved by ({a!r}, {b!r}): positions differ by {dp:.3e} ℓ, values by "
        f"{dv:.3e} (relative)\nexpected:\n{exp_pos}\ngot:\n{r2.positions if kind == 'serial' else r2.points}")


# ----------------------------------------------------------------------------------------------
# Rotation

@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(CLASSES), pop_seed=population_seeds, seed=synthesis_seeds)
def test_rotation_realizes_the_rotated_spec(kind, klass, pop_seed, seed):
    M, fixed, ell, label = _case(kind, klass, pop_seed)
    theta = float(_draws(pop_seed).uniform(-np.pi, np.pi))
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s], [s, c]])
    X = np.eye(3)
    X[:2, :2] = R  # twists [y, −x, 1] and wrenches [n, p × n] both rotate by diag(R, 1)
    M2 = _symmetric(X @ M @ X.T)
    if kind == "serial":
        fixed2 = {k: tuple(float(x) for x in R @ np.asarray(v, float)) for k, v in fixed.items()}
    else:
        fixed2 = {k: {"point": tuple(float(x) for x in R @ np.asarray(v["point"], float)),
                      "direction": tuple(float(x) for x in R @ np.asarray(v["direction"], float))}
                  for k, v in fixed.items()}
    r = _synth(kind, M2, fixed2, seed)
    rep = verify(kind, M2, FORM[kind], _geometry(kind, r), r.values)
    where = f"{label}, seed {seed}, rotated by {theta!r}"
    assert rep["realized"] and rep["epsilon"] <= rep["tolerance"], f"{where}: {rep['diagnosis']}"
    assert np.all(r.values > 0), f"{where}: values {r.values}"
    assert rep["degeneracy"] >= DEGENERACY_MIN or any("waived" in w for w in r.warnings), \
        f"{where}: degeneracy {rep['degeneracy']:.3e}"
    names = list(r.kind.names)
    for k, v in fixed2.items():
        i = names.index(k)
        if kind == "serial":
            assert tuple(r.positions[i]) == v, f"{where}: {k} moved"
        else:
            d = np.asarray(v["direction"]) / np.linalg.norm(v["direction"])
            assert abs(d[0] * r.directions[i][1] - d[1] * r.directions[i][0]) <= 1e-12, f"{where}: {k} turned"


# ----------------------------------------------------------------------------------------------
# Seeds matter

def _whitened_units(kind, M, r):
    n = normalization(M, FORM[kind])
    E = np.asarray(r.elements, float)
    W = E @ (n.twist_map if kind == "serial" else n.wrench_map).T
    return W / W[:, 2:3] if kind == "serial" else W / np.linalg.norm(W[:, :2], axis=1, keepdims=True)


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(klass=st.sampled_from(("free", "one", "two")), pop_seed=population_seeds, seed=synthesis_seeds,
       step=st.integers(1, 1000))
def test_different_seeds_give_different_mechanisms(kind, klass, pop_seed, seed, step):
    M, fixed, ell, label = _case(kind, klass, pop_seed)
    A = _whitened_units(kind, M, _synth(kind, M, fixed, seed))
    B = _whitened_units(kind, M, _synth(kind, M, fixed, seed + step))
    # some component of A has no counterpart in B (whatever the names): a different mechanism
    gaps = []
    for a in A:
        d = np.linalg.norm(B - a, axis=1)
        if kind == "parallel":
            d = np.minimum(d, np.linalg.norm(B + a, axis=1))
        gaps.append(float(d.min()))
    assert max(gaps) > DIFFERENT, f"{label}: seeds {seed} and {seed + step} give the same mechanism"


# ----------------------------------------------------------------------------------------------
# Same seed -> same bytes (the CLI, twice, into two folders)

def _spec_yaml(kind, M, fixed, seed):
    spec = {"mechanism": kind, FORM[kind]: [[float(x) for x in row] for row in M], "seed": int(seed)}
    if fixed:
        spec["fixed"] = {k: (list(v) if kind == "serial" else {"point": list(v["point"]),
                                                               "direction": list(v["direction"])})
                         for k, v in fixed.items()}
    return dump_yaml(spec)


@pytest.mark.parametrize("kind", KINDS)
@SLOW
@given(klass=st.sampled_from(CLASSES), pop_seed=population_seeds, seed=synthesis_seeds)
def test_same_seed_gives_the_same_bytes(kind, klass, pop_seed, seed):
    M, fixed, ell, label = _case(kind, klass, pop_seed)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = tmp / "spec.yaml"
        spec.write_text(_spec_yaml(kind, M, fixed, seed), encoding="utf-8")
        outputs = []
        for folder in ("first", "second"):
            (tmp / folder).mkdir()
            with contextlib.chdir(tmp / folder):
                res = CliRunner().invoke(app, [kind, str(spec)])
            assert res.exit_code == 0, f"{label}: exit {res.exit_code}: {res.stderr}"
            outputs.append({name: (tmp / folder / name).read_bytes()
                            for name in ("spec.mechanism.yaml", "spec.svg")})
        for name in outputs[0]:
            assert outputs[0][name] == outputs[1][name], f"{label}, seed {seed}: {name} differs between runs"


# ----------------------------------------------------------------------------------------------
# Duality

def _serial_as_parallel(positions, compliances):
    """Joint twists t = [y, −x, 1] read as wrench coordinates: the line with n = (y, −x)/r and
    moment 1/r (r = |(x, y)|), i.e. through −(x, y)/r² along (y, −x); value c·r²."""
    P = np.asarray(positions, float)
    r2 = P[:, 0] ** 2 + P[:, 1] ** 2
    rows = np.column_stack([-P[:, 0] / r2, -P[:, 1] / r2, P[:, 1], -P[:, 0]])
    return rows, np.asarray(compliances, float) * r2


def _parallel_as_serial(points, directions, stiffnesses):
    """Unit wrenches w = [n, m] read as twists: the point (−w₂/w₃, w₁/w₃); value k·m²."""
    P, D = np.asarray(points, float), np.asarray(directions, float)
    m = P[:, 0] * D[:, 1] - P[:, 1] * D[:, 0]
    return np.column_stack([-D[:, 1] / m, D[:, 0] / m]), np.asarray(stiffnesses, float) * m ** 2


@PROPERTY
@given(klass=st.sampled_from(CLASSES), pop_seed=population_seeds, seed=synthesis_seeds)
def test_duality_serial_and_parallel_on_the_same_matrix(klass, pop_seed, seed):
    M, fixed, ell, label = _case("serial", klass, pop_seed)
    where = f"{label}, seed {seed}"
    # a serial realization of C = M, read as lines, is a parallel realization of K = M
    rs = synthesize_serial(M, fixed=fixed, seed=seed)
    rows, k = _serial_as_parallel(rs.positions, rs.compliances)
    rep = verify("parallel", M, "stiffness", rows, k)
    assert rep["realized"] and np.all(k > 0), f"{where}: serial read as lines: {rep['diagnosis']}"
    # a parallel realization of K = M, read as points, is a serial realization of C = M
    rp = synthesize_parallel(M, seed=seed)
    pts, c = _parallel_as_serial(rp.points, rp.directions, rp.stiffnesses)
    rep = verify("serial", M, "compliance", pts, c)
    assert rep["realized"] and np.all(c > 0), f"{where}: parallel read as points: {rep['diagnosis']}"
    # both commands on that M verify
    matrix = [[float(x) for x in row] for row in M]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for kind, form in (("serial", "compliance"), ("parallel", "stiffness")):
            spec = tmp / f"{kind}.yaml"
            spec.write_text(dump_yaml({form: matrix, "seed": int(seed)}), encoding="utf-8")
            out = tmp / f"{kind}.mechanism.yaml"
            res = CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--no-svg"])
            assert res.exit_code == 0, f"{where}: csynth {kind}: exit {res.exit_code}: {res.stderr}"
            mech = load_mechanism(out)
            rep = verify(kind, matrix, form, mech.geometry, mech.values)
            assert rep["realized"] and np.all(mech.values > 0), f"{where}: csynth {kind}: {rep['diagnosis']}"


# ----------------------------------------------------------------------------------------------
# Stacked API

def _stack(pop_seed, size):
    rng = np.random.default_rng([pop_seed, 77])
    return np.stack([compliance_with(rng, 10 ** rng.uniform(0, 6), rng.uniform(0, 5),
                                     10 ** rng.uniform(-1, 1), 10 ** rng.uniform(-3, 3))[0]
                     for _ in range(size)])


def _same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _check_against_single_calls(kind, stack, fixed, seed, result, skip=()):
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    for i in range(stack.shape[0]):
        if i in skip:
            continue
        try:
            single = synth(stack[i], fixed=fixed, seed=seed + i)
        except CsynthError as exc:
            assert not result.ok[i], f"element {i}: the single call fails ({exc}) but the stack's is ok"
            assert result.messages[i] == str(exc), f"element {i}: {result.messages[i]!r} != {str(exc)!r}"
            continue
        assert result.ok[i], f"element {i}: the single call succeeds but the stack says {result.messages[i]}"
        assert result.messages[i] is None
        for name in ("elements", "values"):
            assert _same_bits(getattr(result, name)[i], getattr(single, name)), \
                f"element {i} (seed {seed + i}): {name} differ from the single call"
        if kind == "serial":
            assert _same_bits(result.positions[i], single.positions)
        else:
            assert _same_bits(result.points[i], single.points)
            assert _same_bits(result.directions[i], single.directions)


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(pop_seed=population_seeds, size=st.integers(1, 6), seed=synthesis_seeds,
       fixed_class=st.sampled_from(("free", "one", "two")))
def test_stack_element_equals_single_call_with_seed_plus_i(kind, pop_seed, size, seed, fixed_class):
    stack = _stack(pop_seed, size)
    if kind == "parallel":
        stack = np.stack([stiffness_from_compliance(C) for C in stack])
    fixed = {}
    if fixed_class != "free":
        # (fixed components chosen for element 0 apply to every element; an element for which
        # they are out of reach fails in the stack exactly as in its single call)
        stack[0], fixed, _, _ = _case(kind, fixed_class, pop_seed)
    result = (synthesize_serial if kind == "serial" else synthesize_parallel)(stack, fixed=fixed, seed=seed)
    assert result.ok.shape == (size,) and result.values.shape == (size, 5)
    _check_against_single_calls(kind, stack, fixed, seed, result)
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    # the stacked call itself is reproducible bitwise
    again = synth(stack, fixed=fixed, seed=seed)
    assert _same_bits(again.elements, result.elements) and _same_bits(again.values, result.values)
    # an int array of seeds of the leading shape: the same as seed + i
    arr = synth(stack, fixed=fixed, seed=np.arange(size) + seed)
    assert _same_bits(arr.elements, result.elements) and _same_bits(arr.values, result.values)
    # a leading shape of two dimensions: seed + i in C order
    if size % 2 == 0:
        grid = synth(stack.reshape(2, size // 2, 3, 3), fixed=fixed, seed=seed)
        assert grid.ok.shape == (2, size // 2) and grid.values.shape == (2, size // 2, 5)
        assert _same_bits(grid.elements.reshape(size, 5, 3), result.elements)
        assert _same_bits(grid.values.reshape(size, 5), result.values)


@pytest.mark.parametrize("kind", KINDS)
@PROPERTY
@given(pop_seed=population_seeds, size=st.integers(2, 6), bad=st.integers(0, 5), seed=synthesis_seeds,
       which=st.sampled_from(("negative corner", "indefinite D", "negated")))
def test_one_invalid_element_fails_alone(kind, pop_seed, size, bad, seed, which):
    bad = bad % size
    stack = _stack(pop_seed, size)
    if kind == "parallel":
        stack = np.stack([stiffness_from_compliance(C) for C in stack])
    if which == "negative corner":
        stack[bad] = np.diag([1.0, 1.0, -1.0])
    elif which == "indefinite D":
        stack[bad] = np.diag([1.0, -1.0, 1.0])
    else:
        stack[bad] = -stack[bad]
    result = (synthesize_serial if kind == "serial" else synthesize_parallel)(stack, seed=seed)
    assert not result.ok[bad], "the invalid element is reported ok"
    assert isinstance(result.messages[bad], str) and "positive definite" in result.messages[bad], \
        result.messages[bad]
    assert np.all(np.isnan(result.elements[bad])) and np.all(np.isnan(result.values[bad]))
    if kind == "serial":
        assert np.all(np.isnan(result.positions[bad]))
    else:
        assert np.all(np.isnan(result.points[bad])) and np.all(np.isnan(result.directions[bad]))
    others = [i for i in range(size) if i != bad]
    assert np.all(result.ok[others]), [result.messages[i] for i in others]
    _check_against_single_calls(kind, stack, {}, seed, result, skip=(bad,))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([(3,), (5, 3), (4, 1, 3)]))
def test_join_is_the_cross_product_bitwise(seed, shape):
    """screws.join (Eqs. 13, 22) writes the cross product out: the same floats as np.cross,
    broadcasting included, for finite and for infinite/NaN entries."""
    from compliance_synth.geometry import screws

    rng = np.random.default_rng(seed)
    a = rng.standard_normal(shape) * 10.0 ** rng.integers(-150, 150, shape)
    b = rng.standard_normal((2,) + shape if len(shape) > 1 else shape)
    a.flat[rng.integers(0, a.size)] = rng.choice([np.inf, -np.inf, np.nan, 0.0])
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(screws.join(a, b), np.cross(a, b))
