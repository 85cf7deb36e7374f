"""Fuzzing the CLI -- whatever the bytes, csynth answers with an exit code.

Hypothesis feeds ``csynth serial`` / ``csynth parallel`` arbitrary bytes, YAML-ish token soup,
arbitrary structured documents and spec-like documents with random values in every field, and
feeds ``csynth verify`` mutated copies of real mechanism files (written by ``csynth serial``
and ``csynth parallel`` on the paper's examples and on a free synthesis): values changed, keys
deleted, types changed, joints and springs moved, swapped, dropped and duplicated.

Every run must end by ``SystemExit`` (``result.exception`` None or SystemExit), print no
"Traceback" and no "internal error", and exit with a documented code: {0, 2, 3} for synthesis,
{0, 1, 2} for verify.  Bounded and reproducible: every test is ``derandomize=True`` with a fixed
``max_examples``, sized for the suite (about 500 examples in all; ``CSYNTH_LARGE=1`` runs the
former 1,055, for a search before a release).
"""
from __future__ import annotations

import atexit
import math
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

pytestmark = pytest.mark.slow  # Makefile: `make quick` skips these

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
RUNNER = CliRunner()
SYNTH_CODES = {0, 2, 3}
VERIFY_CODES = {0, 1, 2}

# No shrink phase: the runtime stays bounded even while a defect makes examples fail (the failing
# input is printed in full by the assertion instead).
FUZZ = dict(derandomize=True, deadline=None, database=None,
            phases=(Phase.explicit, Phase.generate),
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                   HealthCheck.filter_too_much])



def _examples(suite, large):
    """``max_examples``: ``suite`` in ``make test``, ``large`` with ``CSYNTH_LARGE=1``."""
    return large if os.environ.get("CSYNTH_LARGE") == "1" else suite


_FOLDER = Path(tempfile.mkdtemp(prefix="csynth-fuzz-"))
atexit.register(shutil.rmtree, _FOLDER, ignore_errors=True)


def _invoke(args):
    return RUNNER.invoke(app, [str(a) for a in args])


def check(result, codes, given=b""):
    out = result.output
    shown = given.decode("utf-8", "replace")[:3000] if isinstance(given, bytes) else str(given)
    ctx = f"\n--- input ---\n{shown}\n--- output ---\n{out}"
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"crashed with {result.exception!r}{ctx}")
    assert "Traceback" not in out, ctx
    assert "internal error" not in out, ctx
    assert result.exit_code in codes, f"exit {result.exit_code}{ctx}"
    if result.exit_code in (2, 3):
        assert result.stderr.strip(), f"a refusal without a message{ctx}"


def synth(kind, data: bytes, svg=False):
    spec = _FOLDER / f"{kind}-spec.yaml"
    spec.write_bytes(data)
    out = _FOLDER / f"{kind}-out.mechanism.yaml"
    args = [kind, spec, "-o", out] + (["--svg", _FOLDER / f"{kind}-out.svg"] if svg else ["--no-svg"])
    r = _invoke(args)
    check(r, SYNTH_CODES, data)
    if r.exit_code == 0:  # what was written must verify
        v = _invoke(["verify", out])
        check(v, {0}, b"(the mechanism written for)\n" + data)
    return r


def verify_bytes(data: bytes, *extra):
    path = _FOLDER / "mutated.mechanism.yaml"
    path.write_bytes(data)
    r = _invoke(["verify", path, *extra])
    check(r, VERIFY_CODES, data + f"\n# options: {list(extra)}".encode())
    return r


# --------------------------------------------------------------------------------------------
# Strategies
# --------------------------------------------------------------------------------------------

SPECIAL_NUMBERS = [0, -0.0, 1, -1, 0.5, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-300, 1e-12,
                   1e12, 1e300, 1.7976931348623157e308, -1.7976931348623157e308, 2 ** 53 + 1,
                   2 ** 63, 2 ** 64, -(2 ** 63) - 1, 10 ** 30, 10 ** 400, -(10 ** 400),
                   math.inf, -math.inf, math.nan]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10, max_value=10),
    st.integers(min_value=-(10 ** 6), max_value=10 ** 6),
    st.integers(min_value=-(10 ** 500), max_value=10 ** 500),
    st.sampled_from(SPECIAL_NUMBERS),
)
junk_scalars = st.one_of(
    st.none(), st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["yes", "no", "on", "1:30", "0x1F", "0o17", "1_000", "1e400", ".nan", ".inf",
                     "~", "null", "J1", "S1", "serial", "parallel", "compliance", "stiffness", "", " "]),
)
values = st.one_of(numbers, numbers, numbers, junk_scalars)


def pair(elements=values):
    return st.one_of(st.lists(elements, min_size=2, max_size=2), st.lists(elements, max_size=4), values)


@st.composite
def spd_matrix(draw):
    """A symmetric positive definite matrix at a random scale, possibly a bit asymmetric."""
    entries = draw(st.lists(st.floats(min_value=-10, max_value=10), min_size=9, max_size=9))
    L = [entries[0:3], entries[3:6], entries[6:9]]
    ridge = draw(st.sampled_from([0.0, 1e-12, 1e-6, 1e-3, 1.0]))
    M = [[sum(L[i][k] * L[j][k] for k in range(3)) + (ridge if i == j else 0.0) for j in range(3)]
         for i in range(3)]
    scale = draw(st.sampled_from([1.0, 1.0, 1e-12, 1e-6, 1e6, 1e12, 1e-300, 1e300]))
    M = [[x * scale for x in row] for row in M]
    if draw(st.booleans()):
        i, j = draw(st.sampled_from([(0, 1), (0, 2), (1, 2)]))
        M[i][j] = M[i][j] * (1 + draw(st.sampled_from([1e-15, 1e-9, 1e-3])))
    return M


matrices = st.one_of(
    spd_matrix(), spd_matrix(),
    st.lists(st.lists(values, min_size=3, max_size=3), min_size=3, max_size=3),
    st.lists(st.lists(values, max_size=4), max_size=4),
    values,
)
line = st.fixed_dictionaries({"point": pair(), "direction": pair()},
                             optional={"extra": values})
joint_names = st.sampled_from(["J1", "J2", "J3", "J4", "J5", "J0", "J6", "j1", "S1", "x", 1, True])
spring_names = st.sampled_from(["S1", "S2", "S3", "S4", "S5", "S0", "S6", "s1", "J1", "x", 1])


def spec_documents(kind):
    names = joint_names if kind == "serial" else spring_names
    fixed_value = pair() if kind == "serial" else st.one_of(line, values)
    roles = (["l12", "l34", "l23", "l14", "J5", "T12", "l5"] if kind == "serial"
             else ["T12", "T34", "T23", "l5", "T14", "l12", "J5"])
    role_value = st.one_of(line, pair(), st.fixed_dictionaries({"direction": pair()}),
                           st.fixed_dictionaries({}, optional={"x": values, "y": values}), values)
    return st.fixed_dictionaries(
        {},
        optional={
            "mechanism": st.one_of(st.sampled_from(["serial", "parallel", "Serial", ""]), values),
            "compliance": matrices,
            "stiffness": matrices,
            "fixed": st.one_of(st.dictionaries(names, fixed_value, max_size=3), values),
            "construction": st.one_of(st.dictionaries(st.sampled_from(roles), role_value, max_size=4),
                                      values),
            "seed": st.one_of(st.integers(min_value=0, max_value=2 ** 70), values),
            "units": st.one_of(st.fixed_dictionaries({"length": st.text(max_size=40),
                                                      "force": st.text(max_size=40)}), values),
            "workspace": values,
        },
    )


def plausible_specs(kind):
    """Mostly valid specs: an SPD matrix, sometimes fixed components with random numbers."""
    form = st.sampled_from(["compliance", "stiffness"])
    point = st.lists(st.one_of(st.floats(min_value=-1e3, max_value=1e3),
                               st.sampled_from([0.0, 1e-300, 1e12, -1e150, 5e-324, 1e200, 1e300])),
                     min_size=2, max_size=2)
    if kind == "serial":
        fixed = st.dictionaries(st.sampled_from(["J1", "J2", "J3", "J4", "J5"]), point, max_size=2)
    else:
        fixed = st.dictionaries(st.sampled_from(["S1", "S2", "S3", "S4", "S5"]),
                                st.fixed_dictionaries({"point": point, "direction": point}), max_size=2)

    @st.composite
    def build(draw):
        doc = {draw(form): draw(spd_matrix())}
        if draw(st.booleans()):
            doc["fixed"] = draw(fixed)
        if draw(st.booleans()):
            doc["seed"] = draw(st.integers(min_value=0, max_value=2 ** 40))
        return doc

    return build()


scalars = st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=10))
documents = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=5),
        st.dictionaries(st.one_of(st.text(max_size=10),
                                  st.sampled_from(["compliance", "stiffness", "fixed", "seed",
                                                   "construction", "units", "mechanism"]),
                                  st.integers(), st.booleans()),
                        children, max_size=5),
    ),
    max_leaves=30,
)

YAML_TOKENS = ["compliance", "stiffness", "fixed", "seed", "construction", "units", "mechanism",
               "serial", "parallel", "J1", "J5", "S1", "l12", "T14", "point", "direction", "x",
               ":", ": ", "-", "- ", "[", "]", "{", "}", ",", ", ", "\n", "\n  ", "  ", "\t", "#",
               "'", '"', "?", "|", ">", "&a", "*a", "&b ", "*b", "!!python/object/apply:os.system",
               "!x", "!!float", "---", "...", "%YAML 1.2", "%TAG ! tag:x,2000:", "<<: ", "@", "`",
               "0", "1", "-1", "0.58", "1e-3", "1e400", ".nan", ".inf", "-.inf", "0x1F", "0o17", "017",
               "1:30", "yes", "~", "null", "true", "\\u0000", "\x00", "\x85", "\u2028", "\ufeff",
               "é", "µm", "\xff"]
yaml_soup = st.lists(st.sampled_from(YAML_TOKENS), max_size=60).map("".join)


def _encode(text: str) -> bytes:
    return text.encode("utf-8", "surrogatepass")


# --------------------------------------------------------------------------------------------
# Synthesis commands
# --------------------------------------------------------------------------------------------

@pytest.mark.timeout(120)
@settings(max_examples=_examples(50, 120), **FUZZ)
@given(data=st.binary(max_size=600), kind=st.sampled_from(["serial", "parallel"]))
def test_arbitrary_bytes(data, kind):
    synth(kind, data)


@pytest.mark.timeout(120)
@settings(max_examples=_examples(60, 150), **FUZZ)
@given(text=yaml_soup, kind=st.sampled_from(["serial", "parallel"]))
def test_yaml_ish_token_soup(text, kind):
    synth(kind, _encode(text))


@pytest.mark.timeout(120)
@settings(max_examples=_examples(50, 120), **FUZZ)
@given(doc=documents, kind=st.sampled_from(["serial", "parallel"]))
def test_arbitrary_structured_documents(doc, kind):
    try:
        text = dump_yaml(doc)
    except (TypeError, ValueError):  # e.g. duplicate keys after conversion: not a document
        return
    synth(kind, text.encode())


@pytest.mark.timeout(120)
@settings(max_examples=_examples(80, 200), **FUZZ)
@given(data=st.data(), kind=st.sampled_from(["serial", "parallel"]))
def test_spec_like_documents_with_random_values(data, kind):
    doc = data.draw(spec_documents(kind))
    synth(kind, dump_yaml(doc).encode())


@pytest.mark.timeout(120)
@settings(max_examples=100, **FUZZ)  # kept: with 40 examples it draws the defect below
@given(data=st.data(), kind=st.sampled_from(["serial", "parallel"]))
def test_plausible_specs(data, kind):
    doc = data.draw(plausible_specs(kind))
    synth(kind, dump_yaml(doc).encode())


def test_found_tiny_stiffness_is_refused_without_a_warning():
    """Drawn by test_plausible_specs (40 examples): exit 2 with the range message, and no
    RuntimeWarning on the way (frames.normalization's scaling back overflowed once)."""
    synth("serial", b"stiffness:\n- [1.0405878229874063e-298, 5.637284118693218e-299, 0.0]\n"
                    b"- [5.637284118693218e-299, 1.2433666247760372e-298, 0.0]\n- [0.0, 0.0, 1.0e-312]\n"
                    b"fixed:\n  J4: [1000000000000.0, 1.0e+300]\n  J2: [1.0e+200, 5.0e-324]\nseed: 20373023\n")


@pytest.mark.timeout(120)
@settings(max_examples=_examples(8, 15), **FUZZ)
@given(data=st.data(), kind=st.sampled_from(["serial", "parallel"]))
def test_plausible_specs_with_diagram(data, kind):
    """The SVG renderer also sees whatever geometry the engine produced."""
    doc = data.draw(plausible_specs(kind))
    synth(kind, dump_yaml(doc).encode(), svg=True)


# --------------------------------------------------------------------------------------------
# verify on mutated mechanism files
# --------------------------------------------------------------------------------------------

def _real_mechanisms():
    folder = _FOLDER / "mechanisms"
    folder.mkdir()
    texts = {}
    specs = {
        "paper-serial": EXAMPLES / "paper-serial.yaml",
        "paper-parallel": EXAMPLES / "paper-parallel.yaml",
    }
    free = {"free-serial": ("serial", {"compliance": [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34],
                                                      [-0.32, -0.34, 0.28]], "seed": 3,
                                       "units": {"length": "mm", "force": "N"}}),
            "free-parallel": ("parallel", {"stiffness": [[6, -4, 2], [-4, 12, 10], [2, 10, 18]],
                                           "fixed": {"S2": {"point": [0, 0], "direction": [1, 0]}}})}
    for name, (kind, doc) in free.items():
        p = folder / f"{name}.yaml"
        p.write_text(dump_yaml(doc))
        specs[name] = p
    for name, spec in specs.items():
        kind = "serial" if "serial" in name else "parallel"
        out = folder / f"{name}.mechanism.yaml"
        r = _invoke([kind, spec, "-o", out, "--no-svg"])
        assert r.exit_code == 0, r.output
        texts[name] = out.read_text()
    return texts


MECHANISMS = _real_mechanisms()


def _paths(node, prefix=()):
    """Every path into the document (containers and leaves)."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _parent(doc, path):
    return _get(doc, path[:-1]), path[-1]


@st.composite
def mutated_mechanism(draw):
    name = draw(st.sampled_from(sorted(MECHANISMS)))
    doc = load_yaml_bytes(MECHANISMS[name].encode())
    comps = "joints" if "joints" in doc else "springs"
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        op = draw(st.sampled_from(["set", "set", "delete", "retype", "move", "move", "swap",
                                   "drop", "duplicate", "rename", "scale", "nudge", "wipe-values"]))
        paths = _paths(doc)
        if op in ("set", "delete", "retype") and paths:
            path = draw(st.sampled_from(paths))
            parent, key = _parent(doc, path)
            if op == "set":
                parent[key] = draw(values)
            elif op == "delete":
                del parent[key]
            else:
                old = parent[key]
                parent[key] = draw(st.sampled_from([str(old), [old], {"value": old}, None, True,
                                                    repr(old)[:20]]))
            continue
        items = doc.get(comps)
        if not isinstance(items, list) or not items or not all(isinstance(c, dict) for c in items):
            continue
        i = draw(st.integers(min_value=0, max_value=len(items) - 1))
        c = items[i]
        if op == "move":
            key = "position" if comps == "joints" else draw(st.sampled_from(["point", "direction"]))
            if isinstance(c.get(key), list) and len(c[key]) == 2:
                mag = draw(st.sampled_from([1e-15, 1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e12, 1e300]))
                dx = draw(st.floats(min_value=-1, max_value=1)) * mag
                dy = draw(st.floats(min_value=-1, max_value=1)) * mag
                try:
                    c[key] = [c[key][0] + dx, c[key][1] + dy]
                except TypeError:
                    pass
        elif op == "swap" and len(items) > 1:
            j = draw(st.integers(min_value=0, max_value=len(items) - 1))
            items[i], items[j] = items[j], items[i]
            if draw(st.booleans()) and "name" in items[i] and "name" in items[j]:
                items[i]["name"], items[j]["name"] = items[j]["name"], items[i]["name"]
        elif op == "drop":
            del items[i]
        elif op == "duplicate":
            items.append(dict(c))
        elif op == "rename":
            c["name"] = draw(st.sampled_from(["J1", "J5", "J6", "S1", "S6", "", "j2", 3]))
        elif op == "scale":
            key = "compliance" if comps == "joints" else "stiffness"
            if isinstance(c.get(key), (int, float)) and not isinstance(c.get(key), bool):
                c[key] = c[key] * draw(st.sampled_from([0.0, -1.0, 1 + 1e-12, 1 + 1e-6, 2.0, 1e300]))
        elif op == "nudge":  # the smallest change: one ulp on a coordinate
            key = "position" if comps == "joints" else "point"
            if isinstance(c.get(key), list) and c[key] and isinstance(c[key][0], float):
                c[key][0] = math.nextafter(c[key][0], math.inf)
        elif op == "wipe-values":
            key = "compliance" if comps == "joints" else "stiffness"
            for comp in items:
                if isinstance(comp, dict):
                    comp.pop(key, None)
    return doc


@pytest.mark.timeout(120)
@settings(max_examples=_examples(100, 250), **FUZZ)
@given(doc=mutated_mechanism(), as_json=st.booleans())
def test_verify_mutated_mechanism_files(doc, as_json):
    try:
        text = dump_yaml(doc)
    except (TypeError, ValueError):
        return
    verify_bytes(text.encode(), *(["--json"] if as_json else []))


@pytest.mark.timeout(120)
@settings(max_examples=_examples(30, 60), **FUZZ)
@given(name=st.sampled_from(sorted(MECHANISMS)), cut=st.floats(min_value=0, max_value=1),
       flip=st.integers(min_value=0, max_value=255))
def test_verify_truncated_and_bit_flipped_files(name, cut, flip):
    data = MECHANISMS[name].encode()
    n = int(cut * len(data))
    verify_bytes(data[:n])
    if data:
        k = min(n, len(data) - 1)
        verify_bytes(data[:k] + bytes([data[k] ^ flip]) + data[k + 1:])


@pytest.mark.timeout(120)
@settings(max_examples=_examples(20, 40), **FUZZ)
@given(name=st.sampled_from(sorted(MECHANISMS)),
       tol=st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from(["nan", "-0", "1e400", "-1e-400", "0x10", "abc", ""])))
def test_verify_with_odd_tolerances(name, tol):
    verify_bytes(MECHANISMS[name].encode(), "--tol", str(tol))
