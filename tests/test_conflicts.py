"""Conflicts as warnings: components closer than min_clearance, crossing springs and
crossing links — in the mechanism file, on stderr, in verify's report — and ``avoid_crossings``."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth import SpecError, synthesize_parallel, synthesize_serial
from compliance_synth.cli.main import app
from compliance_synth.behaviour.duality import LINES, POINTS
from compliance_synth.design.conflicts import (DEFAULT_CLEARANCE, find_conflicts, mechanism_conflicts, segment_pairs_meet,
                                               segments_conflict)
from compliance_synth.design.mechanism import from_synthesis

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# A target and seed for which the shortest chain with J3 fixed crosses itself (found by
# benchmarks/conflicts.py: serial, n = 5, spec 63).
C_CROSSING = [[0.8857677915641027, 0.45157163412929535, 1.6478756739846583],
              [0.45157163412929535, 1.3714337574040407, 1.106828468807594],
              [1.6478756739846583, 1.106828468807594, 5.158504269050355]]
J3_CROSSING = (-0.3254290845472896, 0.0424266705236066)
# Parallel specs (n, seed, K, fixed) for which avoid_crossings found no conflict-free candidate
# while every segment was centred on its axis' foot point (benchmarks/conflicts.py, parallel rows
# n = 4..7, specs 10, 48, 23, 24, 98): the fallback warning, now none (the segments slide).
FELL_BACK = [
    (4, 10, [[0.3675946543288861, -0.09619617467670058, -0.0804588826955867],
             [-0.09619617467670061, 1.338092996162723, -0.5936352368541823],
             [-0.0804588826955867, -0.5936352368541823, 0.5755285100607866]],
     {'S1': {'point': (-1.1472755403378676, -0.9023705549711948),
             'direction': (-0.3731868872580686, 1.3334424174754023)},
      'S3': {'point': (2.442907131022845, 0.4377993074780707),
             'direction': (-1.7044439479023608, 0.8301002676117987)}}),
    (4, 48, [[0.784366324641764, -0.7936673934431153, 0.7190221984042559],
             [-0.7936673934431153, 1.2815022832445255, -0.792648385447156],
             [0.7190221984042557, -0.7926483854471559, 1.1839978612139799]],
     {'S1': {'point': (3.743571503337895, -0.42236759724794065),
             'direction': (-1.1098575300744078, 0.6728855244224954)},
      'S2': {'point': (2.4552918556837806, -4.434512608274893),
             'direction': (0.8099736059531505, -0.4228769775761866)}}),
    (5, 23, [[0.18664736344460753, -0.2061429695882325, -0.11217043497403684],
             [-0.20614296958823244, 0.5484967733024385, 0.47443097633091647],
             [-0.11217043497403684, 0.4744309763309165, 1.318041124793701]],
     {'S2': {'point': (0.2208540205476568, 0.0481104945887707),
             'direction': (1.6216209617644144, 0.512817803348213)},
      'S1': {'point': (0.1614154927244369, -2.0431305594606037),
             'direction': (0.47463078543728804, 0.01751973013210194)}}),
    (6, 24, [[0.4655821635923944, -0.49420351316466904, -0.4322851484537585],
             [-0.494203513164669, 1.0420650860681344, 0.7362289597112636],
             [-0.4322851484537585, 0.7362289597112635, 0.8422379730910531]],
     {'S5': {'point': (1.57490074839286, 0.8320056601368369),
             'direction': (-0.3834361274975014, -1.020313751024489)},
      'S1': {'point': (0.2519271703016414, 0.6726708351920293),
             'direction': (-2.560839713330867, -2.344091778425015)}}),
    (7, 98, [[2.058495998058876, 0.621993333883968, 0.585103197046448],
             [0.6219933338839683, 0.300464694500667, 0.22215828821082997],
             [0.585103197046448, 0.22215828821082997, 0.44228409918375255]], {}),
]


def _run(*args):
    return CliRunner().invoke(app, list(args), env={"COLUMNS": "200", "TERM": "dumb"})


@pytest.mark.parametrize("a, b, c, d, how", [
    ((0, 0), (2, 2), (0, 2), (2, 0), "cross"),          # proper crossing
    ((0, 0), (2, 0), (1, 0), (1, 5), "cross"),          # an end on the other segment (T)
    ((0, 0), (2, 0), (1, 0), (3, 0), "overlap"),        # collinear, sharing a stretch
    ((0, 0), (1, 0), (1, 0), (2, 1), None),             # consecutive links, sharing a joint
    ((0, 0), (1, 0), (1, 0), (0.5, 0), "overlap"),      # consecutive links folded back
    ((0, 0), (1, 0), (1, 0), (2, 0), None),             # consecutive and collinear, straight on
    ((0, 0), (1, 0), (2, 0), (3, 0), None),             # collinear, apart
    ((0, 0), (1, 1), (0.5, 0.5 + 2 ** -50), (0, 3), None),  # an end a hair off the other segment
])
def test_exact_segment_tests(a, b, c, d, how):
    assert segments_conflict(a, b, c, d) == how
    assert segments_conflict(c, d, a, b) == how
    if how == "cross":  # the bulk filter is conservative: it finds every exact crossing
        args = [np.array(p, float) for p in (a, b, c, d)]
        assert segment_pairs_meet(*args, 1e-9)


def test_constructed_conflicts_are_each_named():
    joints = [(0, 0), (2, 2), (2, 0), (0, 2), (0.001, 2.0)]  # J1–J2 crosses J3–J4; J4, J5 nearly coincide
    found = find_conflicts(POINTS, ["J1", "J2", "J3", "J4", "J5"], joints, None, 0.05)
    assert [(c.what, c.components) for c in found] == [("joints", ("J4", "J5")), ("links", ("J1", "J2", "J3", "J4"))]
    assert found[1].point == (1.0, 1.0)
    springs = [[(0, 0), (2, 0)], [(1, -1), (1, 1)], [(2.01, 0), (3, 1)]]  # S1 × S2, S1/S3 attachments 0.01 apart
    found = find_conflicts(LINES, ["S1", "S2", "S3"], None, springs, 0.05)
    assert [(c.what, c.components) for c in found] == [("attachments", ("S1", "S3")), ("springs", ("S1", "S2"))]
    assert found[0].distance == pytest.approx(0.01)
    assert found[1].point == (1.0, 0.0)


def test_near_coincident_fixed_attachments_are_warned_in_file_and_stderr(tmp_path):
    """Two fixed springs mounted 0.8 mm apart at their ends: the file and stderr say so, with the
    distance in mm and in ℓ, and the clearance given."""
    spec = tmp_path / "rcc.yaml"
    spec.write_text(yaml.safe_dump({
        "mechanism": "parallel", "stiffness": [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 20000.0]],
        "fixed": {"S1": {"point": [0.0, -40.0], "direction": [1, 0]},
                  "S2": {"point": [50.8, 10.0], "direction": [0, 1]}},
        "units": {"length": "mm", "force": "N"}, "min_clearance": 2.0, "min_spring_length": 100.0}))
    res = _run("parallel", str(spec), "-o", str(tmp_path / "rcc.mechanism.yaml"), "--no-svg")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load((tmp_path / "rcc.mechanism.yaml").read_text())
    ell = doc["target"]["characteristic_length"]
    text = f"S1 and S2 attachments 0.8 mm apart [{0.8 / ell:.3g} ℓ], closer than min_clearance 2 mm [{2 / ell:.3g} ℓ]"
    assert doc["springs"][0]["attachments"][1] == [50.0, -40.0]
    assert text in doc["achieved"]["warnings"]
    assert f"warning: {text}" in res.output
    assert doc["settings"]["min_clearance"] == 2.0
    report = json.loads(_run("verify", str(tmp_path / "rcc.mechanism.yaml"), "--json").output)
    assert [c["text"] for c in report["conflicts"]][:1] == [text]
    assert report["conflicts"][0]["distance"] == pytest.approx(0.8)


def test_crossing_springs_of_an_example_are_warned(tmp_path):
    res = _run("parallel", str(EXAMPLES / "paper-parallel.yaml"), "-o", str(tmp_path / "p.mechanism.yaml"), "--no-svg")
    assert res.exit_code == 0
    warning = "springs S1 and S4 cross at (1, -1.143) m (their segments between attachments)"
    assert warning in res.output
    assert warning in yaml.safe_load((tmp_path / "p.mechanism.yaml").read_text())["achieved"]["warnings"]
    report = json.loads(_run("verify", str(tmp_path / "p.mechanism.yaml"), "--json").output)
    assert [(c["what"], c["components"], c["how"]) for c in report["conflicts"]] == [("springs", ["S1", "S4"], "cross")]
    res = _run("batch", str(EXAMPLES / "paper-parallel.yaml"), "--out", str(tmp_path / "b"), "--no-svg",
               "--report", str(tmp_path / "b" / "r.json"))
    assert res.exit_code == 0 and warning in (tmp_path / "b" / "r.json").read_text()


def test_crossing_links_are_warned_and_avoided(tmp_path):
    r = synthesize_serial(C_CROSSING, fixed={"J3": J3_CROSSING}, seed=63)
    _, texts, _ = mechanism_conflicts(from_synthesis(r))
    assert texts == ["links J2–J3 and J4–J5 cross at (-0.2009, 0.2739)"]
    r = synthesize_serial(C_CROSSING, fixed={"J3": J3_CROSSING}, seed=63, avoid_crossings=True)
    assert mechanism_conflicts(from_synthesis(r))[0] == [] and r.warnings == ()
    # a chain renamed by hand in its file: crossing links, realized all the same (the order of a
    # serial chain's joints does not change its compliance)
    out = tmp_path / "c.mechanism.yaml"
    assert _run("serial", str(EXAMPLES / "paper-serial.yaml"), "-o", str(out), "--no-svg").exit_code == 0
    doc = yaml.safe_load(out.read_text())
    pos = [j["position"] for j in doc["joints"]]
    for j, p in zip(doc["joints"], [pos[0], pos[2], pos[1], pos[3], pos[4]]):
        j["position"] = p
    for key in ("construction", "quality"):
        doc.pop(key)
    doc["joints"] = [{k: v for k, v in j.items() if k != "compliance"} for j in doc["joints"]]  # geometry only
    out.write_text(yaml.safe_dump(doc, allow_unicode=True))
    res = _run("verify", str(out))
    report = json.loads(_run("verify", str(out), "--json").output)
    assert report["realized"]
    assert any(c["what"] == "links" for c in report["conflicts"])
    assert "conflict: links" in res.output
    # a refit file judges its conflicts again: listed once, not carried over and added
    assert _run("verify", str(out), "--refit", "values", "-o", str(tmp_path / "r.mechanism.yaml")).exit_code == 0
    warnings = yaml.safe_load((tmp_path / "r.mechanism.yaml").read_text())["achieved"]["warnings"]
    assert warnings == [c["text"] for c in report["conflicts"]]
    assert _run("verify", str(tmp_path / "r.mechanism.yaml"), "--refit", "values", "-o",
                str(tmp_path / "r2.mechanism.yaml")).exit_code == 0
    assert yaml.safe_load((tmp_path / "r2.mechanism.yaml").read_text())["achieved"]["warnings"] == warnings


def test_avoid_crossings_population_has_none():
    """A seeded population (five components, up to one fixed, both kinds), and parallel specs of
    n = 4..7 that fell back before the segments slid: with avoid_crossings none of the written
    mechanisms has a conflict; by default most parallel ones do."""
    rng = np.random.default_rng(20)
    before = after = 0
    for i in range(24):
        A = rng.standard_normal((3, 3))
        C = A @ A.T + 0.3 * np.eye(3)
        serial = i % 2 == 0
        fixed = {}
        if i % 4 < 2:
            p = (float(rng.standard_normal()), float(rng.standard_normal()))
            fixed = {f"J{1 + i % 5}": p} if serial else {f"S{1 + i % 5}": {"point": p, "direction": (1.0, 0.5)}}
        synth = synthesize_serial if serial else synthesize_parallel
        M = C if serial else np.linalg.inv(C)
        before += bool(mechanism_conflicts(from_synthesis(synth(M, fixed=fixed, seed=i)))[0])
        r = synth(M, fixed=fixed, seed=i, avoid_crossings=True)
        found = mechanism_conflicts(from_synthesis(r))[0]
        assert found == [] and not r.warnings, (i, found, r.warnings)
        after += bool(found)
    assert before >= 8 and after == 0
    slid = 0
    for n, seed, K, fixed in FELL_BACK:  # each fell back while the segments stayed centred
        r = synthesize_parallel(K, fixed=fixed, seed=seed, components=n, avoid_crossings=True)
        found = mechanism_conflicts(from_synthesis(r))[0]
        assert found == [] and not r.warnings, (n, seed, found, r.warnings)
        att, p, d = r.attachments, r.points, r.directions
        off = att - p[:, None, :]  # on the axis, by construction
        assert np.abs(off[..., 0] * d[:, None, 1] - off[..., 1] * d[:, None, 0]).max() < 1e-12 * float(r.normalization.ell)
        slid += int(np.abs(att.mean(axis=1) - p).max() > 1e-9)
    assert slid == len(FELL_BACK)


def test_avoid_crossings_slides_springs_within_the_workspace():
    """Inside a workspace the slid segments stay on their chords: inside, min_spring_length long,
    without conflicts; the default places them as before (the chord's middle)."""
    from compliance_synth.behaviour.duality import KINDS
    from compliance_synth.behaviour.frames import normalization
    from compliance_synth.geometry.workspace import box, disk

    rng = np.random.default_rng(3)
    for i in range(12):
        A = rng.standard_normal((3, 3))
        K = np.linalg.inv(A @ A.T + 0.3 * np.eye(3))
        norm = normalization(K, KINDS["parallel"].form)
        c, ell = np.asarray(norm.centre, float), float(norm.ell)
        ws = disk(c, 2.0 * ell) if i % 2 else box(c - 1.6 * ell, c + 1.6 * ell)
        n = 4 + i % 4
        r = synthesize_parallel(K, seed=i, components=n, workspace=ws, avoid_crossings=True)
        att = r.attachments
        assert np.all(ws.contains(att.reshape(-1, 2))), i
        assert np.all(np.hypot(*(att[:, 1] - att[:, 0]).T) >= 0.25 * ell * (1 - 1e-12)), i
        assert mechanism_conflicts(from_synthesis(r))[0] == [] and not r.warnings, i


def test_avoid_crossings_keeps_min_clearance_and_says_when_it_cannot(tmp_path):
    C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    r = synthesize_serial(C, seed=1, min_clearance=0.5, avoid_crossings=True)
    d = np.sqrt(((r.positions[:, None] - r.positions[None]) ** 2).sum(-1)) + np.eye(5) * 1e9
    assert d.min() >= 0.5 and mechanism_conflicts(from_synthesis(r))[0] == []
    r = synthesize_serial(C, seed=1, min_clearance=1e3, avoid_crossings=True)  # no chain is that wide
    assert r.ok and r.warnings[0].startswith("avoid_crossings: none of the 4368 candidates searched keeps its free joints")
    fewest = int(r.warnings[0].split("fewest conflicts (")[1].split(",")[0])
    texts = from_synthesis(r).warnings[1:]  # the result's clearance, as a file written from it judges it
    assert len(texts) == fewest and texts[0].endswith("closer than min_clearance 1e+03 [%.3g ℓ]" % (1e3 / float(r.normalization.ell)))


def test_default_clearance_is_a_twentieth_of_ell():
    r = synthesize_parallel(np.linalg.inv([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]), seed=0)
    assert mechanism_conflicts(from_synthesis(r))[2] == pytest.approx(DEFAULT_CLEARANCE * float(float(r.normalization.ell)))


def test_spec_keys_are_checked(tmp_path):
    base = "mechanism: serial\ncompliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"
    for extra, message in (("min_clearance: -1\n", "min_clearance"), ("avoid_crossings: 1\n", "avoid_crossings"),
                           ("avoid_crosings: true\n", "did you mean `avoid_crossings`"),
                           ("avoid_crossings: true\nconstruction: {l12: {point: [-2, -2], direction: [1, 1]}}\n",
                            "avoid_crossings")):
        spec = tmp_path / "s.yaml"
        spec.write_text(base + extra)
        res = _run("serial", str(spec), "--no-svg", "-o", str(tmp_path / "s.mechanism.yaml"))
        assert res.exit_code == 2 and message in res.output, (extra, res.output)
    with pytest.raises(SpecError, match="min_clearance"):
        synthesize_serial(np.eye(3), min_clearance=0)
    with pytest.raises(SpecError, match="avoid_crossings"):
        synthesize_serial(np.eye(3), avoid_crossings="yes")


def test_slide_segments_stays_within_its_room_and_never_adds_conflicts():
    """sliding.slide_segments: free segments move along their axes by at most their room, fixed
    ones not at all, and no candidate's count of conflicting pairs grows."""
    from compliance_synth.synthesis.sliding import pair_conflicts, slide_segments

    rng = np.random.default_rng(7)
    N, m = 400, 6
    p = rng.uniform(-0.5, 0.5, (N, m, 2))
    phi = rng.uniform(0, np.pi, (N, m))
    d = np.stack([np.cos(phi), np.sin(phi)], -1)
    att = np.stack([p - 0.5 * d, p + 0.5 * d], -2)
    room = rng.choice([0.0, 0.7, 1.3, np.inf], (N, m))
    moves = np.arange(m) >= 1  # the first spring fixed
    slid = slide_segments(att, d, room, moves, 0.05, 1e-9)

    def count(a):
        i, j = np.triu_indices(m, 1)
        return pair_conflicts(a[:, i], a[:, j], 0.05, 1e-9).sum(-1)

    off = (slid - att).mean(-2)  # (N, m, 2): the shift of each segment
    along = off[..., 0] * d[..., 0] + off[..., 1] * d[..., 1]
    assert np.abs(off - along[..., None] * d).max() < 1e-12  # along the axis
    assert np.all(np.abs(along) <= room + 1e-12) and np.all(along[:, 0] == 0)
    assert np.all(count(slid) <= count(att)) and count(slid).sum() < count(att).sum()
