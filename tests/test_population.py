"""100 % of the supported envelope is realized (docs/definitions.md).

Every spec of the population (1,020 per kind) goes through the engine's API the way the CLI calls
it (:func:`compliance_synth.synthesize_serial` / ``synthesize_parallel``: the free specs in the kind's
own form as one stack of matrices with their seeds, the others one call per spec with the validated
:class:`~compliance_synth.behaviour.target.Target`, as the CLI converts the other form),
and the numbers are verified again with :func:`compliance_synth.verification.verify` against the
spec's matrix exactly as the spec gave it.  A sample of every class (the first 12 specs: every
combination of form, ``mechanism:`` key and seed source) is written as a YAML file, run through the CLI's own path without SVG (:func:`compliance_synth.cli.pipeline.synthesize_spec`)
and judged from the mechanism text it produced: the text is re-loaded and validated as a mechanism
file and judged the same way; on that sample the written numbers are the engine's to the last bit,
so the engine's population is the CLI's.

Classes (``tests/population.py``): free, one fixed, two fixed, κ 1e4–1e6 ("ill"), fixed
components up to 30 ℓ away with κ ≤ 1e2 ("far"), a fixed joint exactly at the compliance
centre / a fixed spring axis through the stiffness centre ("centre"); in any frame (centre up to
5 ℓ from the origin, any orientation), lengths and values scaled 1e-3..1e3.  Two extra classes
exercise the corners of the contract: "near" (two fixed components 1e-6..1e-1 ℓ apart in the
whitened frame, on both sides of the 0.05 waiver bar) and "far_side" (two fixed components
10–30 ℓ away on the same side of the centre).  Half the specs give the other matrix form
(``stiffness:`` for serial, ``compliance:`` for parallel), which the CLI converts.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth import stiffness_from_compliance, synthesize_parallel, synthesize_serial
from compliance_synth.design.conflicts import mechanism_conflicts
from compliance_synth.behaviour.target import target_of
from compliance_synth.behaviour.frames import normalization
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import validate_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

from population import CLASSES, EXTRA_CLASSES, envelope_case, extra_case

# Specs per class and kind: 6 envelope classes x 170 = 1,020 per kind, plus the extra classes.
PER_CLASS = 170
PER_EXTRA = 40
# Of them, through the CLI path and judged from the written file: every combination of i % 2 (form),
# i % 3 (`mechanism:` key) and i % 4 (seed source), once per class.
# CSYNTH_LARGE=1: every spec also through the CLI path (about 3x the time).
FILE_SAMPLE = PER_CLASS if os.environ.get("CSYNTH_LARGE") == "1" else 12
FILE_SAMPLE_EXTRA = PER_EXTRA if os.environ.get("CSYNTH_LARGE") == "1" else 12
BASE_SEED = 20190113  # population seed: rng = default_rng([BASE_SEED, kind, class, index])

DEGENERACY_MIN = 1e-3      # docs/definitions.md: synthesized mechanisms keep the whitened degeneracy ≥ 1e-3
NEAR_COINCIDENT = 0.05     # docs/definitions.md: fixed pairs closer than this (whitened) waive that bar
INCIDENCE = 1e-9           # docs/definitions.md: incidence / equality tolerance, ℓ in the whitened frame
# A written fixed axis may differ from the given direction only by the rounding of normalizing
# it: 1e-12 rad moves the axis by 1e-9 ℓ only 1000 ℓ from the written point.
ANGLE = 1e-12
# Do not judge the "waiver iff gap < 0.05" rule this close to the bar (two computations of the
# whitened gap may differ by rounding).
BAR_MARGIN = 1e-6

KINDS = ("serial", "parallel")
OWN_FORM = {"serial": "compliance", "parallel": "stiffness"}
OTHER_FORM = {"serial": "stiffness", "parallel": "compliance"}


def _spec(kind, klass, i):
    """The spec dict for one member of the population, and a label identifying it."""
    k_idx = KINDS.index(kind)
    c_idx = (CLASSES + EXTRA_CLASSES).index(klass)
    rng = np.random.default_rng([BASE_SEED, k_idx, c_idx, i])
    if klass in CLASSES:
        C, fixed = envelope_case(rng, kind, klass)
    else:
        C, fixed = extra_case(rng, kind, klass)
    form = OTHER_FORM[kind] if i % 2 else OWN_FORM[kind]
    M = C if form == "compliance" else stiffness_from_compliance(C)
    M = [[float(x) for x in row] for row in np.asarray(M)]
    fixed = {name: (list(v) if kind == "serial" else {"point": list(v["point"]),
                                                      "direction": list(v["direction"])})
             for name, v in fixed.items()}
    if klass == "centre":
        # exactly at the centre of the matrix as written in the spec (in the spec's own form)
        first = next(iter(fixed))
        c = [float(x) for x in normalization(M, form).centre]
        if kind == "serial":
            fixed[first] = c
        else:
            fixed[first]["point"] = c
    spec = {}
    if i % 3 == 0:
        spec["mechanism"] = kind
    spec[form] = M
    if fixed:
        spec["fixed"] = fixed
    seed = int(rng.integers(0, 2**31))
    cli_seed = None
    if i % 4 == 1:
        cli_seed = seed          # as `--seed N`
    elif i % 4 != 3:
        spec["seed"] = seed      # in the spec; i % 4 == 3: neither (default seed 0)
    else:
        seed = 0
    label = (f"{kind}/{klass}[{i}] (population rng default_rng([{BASE_SEED}, {k_idx}, {c_idx}, {i}]), "
             f"seed {seed}, {form} given, fixed {sorted(fixed)})")
    return spec, form, M, fixed, cli_seed, label


def _whitened_unit(kind, n, e):
    """Whitened unit element (third component 1 / |n| = 1) of a raw element."""
    if kind == "serial":
        t = n.twist_map @ e
        return t / t[2]
    w = n.wrench_map @ e
    return w / np.linalg.norm(w[:2])


def _raw_element(kind, value):
    if kind == "serial":
        x, y = value
        return np.array([y, -x, 1.0])
    (px, py), d = value["point"], np.asarray(value["direction"], float)
    nn = d / np.linalg.norm(d)
    return np.array([nn[0], nn[1], px * nn[1] - py * nn[0]])


def _fixed_gap(kind, n, fixed):
    """Whitened gap of the two fixed components (None unless two are fixed)."""
    if len(fixed) != 2:
        return None
    a, b = (_whitened_unit(kind, n, _raw_element(kind, v)) for v in fixed.values())
    if kind == "serial":
        return float(np.linalg.norm(a - b))
    return float(min(np.linalg.norm(a - b), np.linalg.norm(a + b)))


def _judge(kind, spec, form, M, fixed, mech_text, source):
    """Problems of one written mechanism (empty list: accepted)."""
    problems = []
    mech = validate_mechanism(load_yaml_bytes(mech_text.encode()), source)
    if mech.mechanism != kind:
        problems.append(f"mechanism: {mech.mechanism!r}, expected {kind!r}")
    if mech.target.form != form or not np.array_equal(mech.target.matrix, M):
        problems.append("target: not the spec's matrix as given")
    values = mech.values
    if values is None:
        return problems + ["the mechanism file has no values"]
    comps = {c.name: c for c in mech.components}
    for name, c in comps.items():
        if bool(c.fixed) != (name in fixed):
            problems.append(f"{name}: written fixed: {c.fixed}, spec fixed {sorted(fixed)}")
    if kind == "serial":
        for name in fixed:
            if any(type(x) is not float for x in comps[name].position):
                problems.append(f"{name}: written position {comps[name].position!r} is not floats")
    warnings = list(mech.warnings)
    return problems + _judge_numbers(kind, M, form, fixed, mech.geometry, values, warnings)


def _judge_numbers(kind, M, form, fixed, geometry, values, warnings, target=None):
    """Problems of one mechanism's numbers — geometry as written (positions, or spring rows
    ``(px, py, dx, dy)``), values, warnings — judged by the verifier against the spec's matrix as
    given (``target``: the same matrix as a validated Target, normalized once)."""
    problems = []
    rep = verify(kind, M if target is None else target, form, geometry, values)
    if not np.all(values > 0) or not rep["min_value"] > 0:
        problems.append(f"values not all > 0: {np.asarray(values).tolist()}")
    if not rep["epsilon"] <= rep["tolerance"]:
        problems.append(f"ε = {rep['epsilon']:.3e} > τ = {rep['tolerance']:.3e}")
    if not rep["realized"]:
        problems.append(f"verify: not realized: {rep['diagnosis']}")

    n = normalization(M, form)
    ell = float(n.ell)
    names = list(KIND_NAMES[kind])
    for name, given in fixed.items():
        row = np.asarray(geometry[names.index(name)], float)
        if kind == "serial":
            if row.tolist() != list(given):
                problems.append(f"{name}: written position {row.tolist()!r} is not the given {given!r}")
            continue
        g_pt = np.asarray(given["point"], float)
        g_d = np.asarray(given["direction"], float)
        g_d = g_d / np.linalg.norm(g_d)
        w_pt = row[:2]
        w_d = row[2:] / np.linalg.norm(row[2:])
        sin = abs(g_d[0] * w_d[1] - g_d[1] * w_d[0])
        if not sin <= ANGLE:
            problems.append(f"{name}: written direction {row[2:].tolist()!r} is not parallel to the given "
                            f"{given['direction']!r} (sin = {sin:.2e})")
        raw = abs((w_pt[0] - g_pt[0]) * g_d[1] - (w_pt[1] - g_pt[1]) * g_d[0]) / ell
        wg = _whitened_unit(kind, n, _raw_element(kind, given))
        tp = n.twist_map @ np.array([w_pt[1], -w_pt[0], 1.0])
        whitened = abs(float(wg @ (tp / tp[2])))
        if not (raw <= INCIDENCE and whitened <= INCIDENCE):
            problems.append(f"{name}: written point {w_pt.tolist()!r} is {raw:.2e} ℓ ({whitened:.2e} ℓ whitened) "
                            "off the given line")

    waived = any("waived" in w for w in warnings)
    gap = _fixed_gap(kind, n, fixed)
    if gap is not None and abs(gap - NEAR_COINCIDENT) > BAR_MARGIN:
        if waived != (gap < NEAR_COINCIDENT):
            problems.append(f"near-coincident warning {'given' if waived else 'missing'} for a fixed "
                            f"pair {gap:.3e} ℓ apart (whitened; bar {NEAR_COINCIDENT}): {warnings}")
    elif waived and gap is None:
        problems.append(f"near-coincident warning without two fixed components: {warnings}")
    if not waived and not rep["degeneracy"] >= DEGENERACY_MIN:
        problems.append(f"degeneracy {rep['degeneracy']:.3e} < {DEGENERACY_MIN} "
                        f"(triple {rep['degenerate_triple']})")
    return problems


KIND_NAMES = {"serial": [f"J{i}" for i in range(1, 6)], "parallel": [f"S{i}" for i in range(1, 6)]}


def _seed_of(spec, cli_seed):
    """The seed the CLI uses: ``--seed``, else the spec's ``seed:``, else 0."""
    return cli_seed if cli_seed is not None else spec.get("seed", 0)


def _geometry(kind, r, i=None):
    """Geometry as the mechanism file writes it, of a single result or element ``i`` of a stack."""
    pick = (lambda a: a) if i is None else (lambda a: a[i])  # noqa: E731
    if kind == "serial":
        return pick(r.positions), pick(r.compliances)
    return np.concatenate([pick(r.points), pick(r.directions)], axis=-1), pick(r.stiffnesses)


def _engine_outcomes(kind, klass, count):
    """``(spec, form, M, fixed, label, problems_or_None, geometry, values, warnings, target)`` of the
    first ``count`` specs of a class, through the engine as the CLI calls it; the free specs in the
    kind's own form as one stack, with their per-spec seeds."""
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    specs = [_spec(kind, klass, i) for i in range(count)]
    out = [None] * count
    if klass == "free":  # the specs giving the kind's own form: one stack (the others as the CLI: below)
        form = OWN_FORM[kind]
        idx = [i for i, s in enumerate(specs) if s[1] == form]
        if idx:
            seeds = np.array([_seed_of(specs[i][0], specs[i][4]) for i in idx], dtype=object)
            r = synth(np.array([specs[i][2] for i in idx]), seed=seeds)
            for j, i in enumerate(idx):
                spec, form_i, M, fixed, _, label = specs[i]
                if not r.ok[j]:
                    out[i] = (spec, form_i, M, fixed, label, [f"not ok: {r.messages[j]}"], None, None, None, None)
                    continue
                out[i] = (spec, form_i, M, fixed, label, None, *_geometry(kind, r, j), r.warnings[j],
                          target_of(M, form_i))
    for i, (spec, form, M, fixed, cli_seed, label) in enumerate(specs):
        if out[i] is not None:
            continue
        target = target_of(M, form)
        try:
            r = synth(target, fixed=fixed, seed=_seed_of(spec, cli_seed))
        except Exception as exc:  # noqa: BLE001 - a refusal is a failure of this spec
            out[i] = (spec, form, M, fixed, label, [f"{type(exc).__name__}: {exc}"], None, None, None, None)
            continue
        out[i] = (spec, form, M, fixed, label, None, *_geometry(kind, r), list(r.warnings), target)
    return out


CASES = [(kind, klass, PER_CLASS) for kind in KINDS for klass in CLASSES] + \
        [(kind, klass, PER_EXTRA) for kind in KINDS for klass in EXTRA_CLASSES]


@pytest.mark.slow
@pytest.mark.parametrize("kind, klass, count", CASES, ids=[f"{k}-{c}" for k, c, _ in CASES])
def test_envelope_is_realized_by_the_engine(kind, klass, count):
    failures = []
    for spec, form, M, fixed, label, problems, geometry, values, warnings, target in _engine_outcomes(kind, klass,
                                                                                                     count):
        if problems is None:
            try:
                problems = _judge_numbers(kind, M, form, fixed, geometry, values, warnings, target)
            except Exception as exc:  # noqa: BLE001
                problems = [f"{type(exc).__name__}: {exc}"]
        failures.extend(f"{label}: {p}" for p in problems)
    assert not failures, (f"{len(failures)} problem(s) in {count} {kind} specs of class {klass!r}:\n"
                          + "\n".join(failures[:20]))


FILE_CASES = [(kind, klass, FILE_SAMPLE if klass in CLASSES else FILE_SAMPLE_EXTRA) for kind, klass, _ in CASES]


@pytest.mark.parametrize("kind, klass, count", FILE_CASES, ids=[f"{k}-{c}" for k, c, _ in FILE_CASES])
def test_envelope_is_realized_from_the_written_file(kind, klass, count, tmp_path):
    failures = []
    engine = _engine_outcomes(kind, klass, count)
    for i in range(count):
        spec, form, M, fixed, cli_seed, label = _spec(kind, klass, i)
        path = tmp_path / f"{kind}-{klass}-{i}.yaml"
        path.write_text(dump_yaml(spec), encoding="utf-8")
        outcome = synthesize_spec(path, kind, seed=cli_seed, svg=False)
        if outcome.exit_code != 0 or outcome.mechanism_text is None:
            failures.append(f"{label}: exit {outcome.exit_code}: {outcome.message}")
            continue
        if outcome.svg_text is not None:
            failures.append(f"{label}: an SVG was drawn with svg=False")
        try:
            problems = _judge(kind, spec, form, M, fixed, outcome.mechanism_text, str(path))
            # the engine's population is the CLI's: the same numbers to the last bit, the same warnings
            mech = validate_mechanism(load_yaml_bytes(outcome.mechanism_text.encode()), str(path))
            *_, geometry, values, warnings, _ = engine[i]
            if geometry is None or not (np.array_equal(mech.geometry, geometry)
                                        and np.array_equal(mech.values, values)):
                problems.append("the written numbers are not the engine's")
            # ... and then the conflicts of the numbers as written (the file layer adds them)
            conflicts = mechanism_conflicts(mech)[1]
            if warnings is not None and list(mech.warnings) != list(warnings) + conflicts:
                problems.append(f"warnings {list(mech.warnings)} are not the engine's {warnings} "
                                f"and the file's conflicts {conflicts}")
        except Exception as exc:  # a written file that does not even load is a failure of this spec
            problems = [f"{type(exc).__name__}: {exc}"]
        failures.extend(f"{label}: {p}" for p in problems)
    assert not failures, (f"{len(failures)} problem(s) in {count} {kind} specs of class {klass!r}:\n"
                          + "\n".join(failures[:20]))


def test_population_size_meets_the_acceptance_bar():
    """At least 1,000 seeded specs per mechanism kind across the envelope classes."""
    for kind in KINDS:
        assert sum(c for k, klass, c in CASES if k == kind and klass in CLASSES) >= 1000


def _distance_from_centre(kind, v, centre):
    """Distance of a fixed joint, or of a fixed spring's axis, from the centre (docs/definitions.md, "The supported envelope")."""
    if kind == "serial":
        return float(np.linalg.norm(np.asarray(v, float) - centre))
    p, d = np.asarray(v["point"], float), np.asarray(v["direction"], float)
    d = d / np.linalg.norm(d)
    return float(abs((p[0] - centre[0]) * d[1] - (p[1] - centre[1]) * d[0]))


def test_population_is_what_it_claims():
    """The generator really produces the classes: κ ranges, distances, exact centre, near gaps."""
    for kind in KINDS:
        for klass in CLASSES + EXTRA_CLASSES:
            for i in range(0, 40):
                spec, form, M, fixed, _, label = _spec(kind, klass, i)
                n = normalization(M, form)
                kappa, ell = float(n.kappa), float(n.ell)
                centre = np.asarray(n.centre, float)
                limit = 1e6 if klass in ("free", "one", "two", "centre", "ill", "near") else 1e2
                assert 1 - 1e-6 <= kappa <= limit * (1 + 1e-6), label
                if klass == "ill":
                    assert kappa >= 1e4 * (1 - 1e-6), label
                # "near": the second component is the first one moved by ≤ 0.1 ℓ (whitened)
                reach = {"far": 30.0, "far_side": 30.0, "near": 3.2}.get(klass, 3.0)
                for name, v in fixed.items():
                    d = _distance_from_centre(kind, v, centre)
                    assert d <= reach * ell * (1 + 1e-6) + 1e-9 * ell, (label, name, d / ell)
                    if klass == "far_side":
                        assert d >= 10 * ell * np.cos(0.3) * (1 - 1e-6), (label, name, d / ell)
                if klass == "centre":
                    first = next(iter(fixed.values()))
                    p = first if kind == "serial" else first["point"]
                    assert p == [float(x) for x in centre], label
                if klass == "near":
                    assert _fixed_gap(kind, n, fixed) < 0.2, label


def _tampered(text, edit):
    doc = load_yaml_bytes(text.encode())
    edit(doc)
    return dump_yaml(doc)


def _realized_two_fixed(tmp_path, kind):
    """A realized spec of the "two fixed" class: (judge inputs, mechanism text, ℓ, index of a fixed
    component)."""
    spec, form, M, fixed, cli_seed, label = _spec(kind, "two", 0)
    path = tmp_path / f"{kind}.yaml"
    path.write_text(dump_yaml(spec))
    out = synthesize_spec(path, kind, seed=cli_seed, svg=False)
    assert out.exit_code == 0, out.message
    judged = (kind, spec, form, M, fixed)
    assert _judge(*judged, out.mechanism_text, path.name) == []
    return judged, out.mechanism_text, float(normalization(M, form).ell), int(next(iter(fixed))[1]) - 1


def _assert_caught(judged, text, edits):
    for edit, words in edits:
        problems = _judge(*judged, _tampered(text, edit), "tampered.yaml")
        assert any(words in p for p in problems), (edit.__name__, problems)


def test_the_judge_fails_tampered_files(tmp_path):
    """The acceptance check above can fail: small edits of a realized file are caught."""
    # serial, two fixed joints
    judged, text, ell, fixed_i = _realized_two_fixed(tmp_path, "serial")
    free = next(j for j in range(5) if f"J{j + 1}" not in judged[4])

    def move_free(doc):
        doc["joints"][free]["position"][0] += 1e-6 * ell

    def move_fixed(doc):
        x = doc["joints"][fixed_i]["position"][0]
        doc["joints"][fixed_i]["position"][0] = float(np.nextafter(x, np.inf))

    def negate(doc):
        doc["joints"][free]["compliance"] *= -1

    def unflag(doc):
        doc["joints"][fixed_i]["fixed"] = False

    _assert_caught(judged, text, ((move_free, "ε"), (move_fixed, "not the given"), (negate, "values"),
                                  (unflag, "written fixed")))

    # parallel, two fixed springs
    judged, text, ell, fixed_i = _realized_two_fixed(tmp_path, "parallel")

    def turn_fixed(doc):
        dx, dy = doc["springs"][fixed_i]["direction"]
        c, s = np.cos(1e-9), np.sin(1e-9)
        doc["springs"][fixed_i]["direction"] = [float(c * dx - s * dy), float(s * dx + c * dy)]

    def shift_fixed(doc):
        dx, dy = doc["springs"][fixed_i]["direction"]
        px, py = doc["springs"][fixed_i]["point"]
        h = 1e-8 * ell
        doc["springs"][fixed_i]["point"] = [px - h * dy, py + h * dx]

    _assert_caught(judged, text, ((turn_fixed, "not parallel"), (shift_fixed, "off the given line")))
