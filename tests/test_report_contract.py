"""The contract of ``csynth verify --json``: docs/verify-json.md lists the fields of
:class:`~compliance_synth.verification.report.VerificationReport`, and the JSON carries them."""
from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest

from compliance_synth.verification.report import ABSENT, VerificationReport, json_safe, report_dict, report_json

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAPER_SERIAL = DOCS / "paper-serial.mechanism.yaml"


def documented_keys(text):
    """The keys named in the first column of the report table (``| `a`, `b` | type | meaning |``),
    up to the first heading after it."""
    table = text.split("| key | type | meaning |", 1)[1].split("\n## ", 1)[0]
    keys = []
    for line in table.splitlines():
        cells = line.split("|")
        if len(cells) > 2 and not set(cells[1].strip()) <= set("- "):
            keys += re.findall(r"`([a-z_]+)`", cells[1])
    return keys


def contract_difference(doc_keys, field_names):
    """What differs between the documented keys and the dataclass fields: ``(undocumented,
    documented but no field)``; both empty when they agree."""
    doc, fields = set(doc_keys), set(field_names)
    return sorted(fields - doc), sorted(doc - fields)


FIELDS = [f.name for f in dataclasses.fields(VerificationReport)]


def test_documented_keys_are_the_fields():
    keys = documented_keys((DOCS / "verify-json.md").read_text(encoding="utf-8"))
    assert len(keys) == len(set(keys)), "a key documented twice"
    assert contract_difference(keys, FIELDS) == ([], [])


def test_the_comparison_fails_when_they_differ():
    text = (DOCS / "verify-json.md").read_text(encoding="utf-8")
    without_kappa = text.replace("| `characteristic_length`, `kappa` |", "| `characteristic_length` |")
    assert contract_difference(documented_keys(without_kappa), FIELDS) == (["kappa"], [])
    extra = text.replace("| `units` |", "| `units`, `colour` |")
    assert contract_difference(documented_keys(extra), FIELDS) == ([], ["colour"])


def test_every_field_has_a_docstring_entry():
    doc = VerificationReport.__doc__
    for name in FIELDS:
        assert re.search(rf"^    {name} : ", doc, re.M), name


@pytest.fixture(scope="module")
def cli_json():
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    res = CliRunner().invoke(app, ["verify", str(PAPER_SERIAL), "--json", "--within", "1"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_the_json_keys_are_fields_in_their_order(cli_json):
    keys = list(cli_json)
    assert set(keys) <= set(FIELDS)
    assert keys == [name for name in FIELDS if name in keys]
    # only when non-empty / with --refit / with a prismatic joint or a torsional spring / below rank 3
    assert set(FIELDS) - set(keys) == {"stale", "refit", "types", "not_applicable", "rank", "kernel"}


def test_report_json_is_the_cli_json(cli_json):
    from compliance_synth.service.verify import verification_report_of
    from compliance_synth.schemas.mechanism import load_mechanism

    mech = load_mechanism(PAPER_SERIAL)
    report = dataclasses.replace(verification_report_of(mech, within=(1.0, None)), file=str(PAPER_SERIAL),
                                 units=dict(mech.units))
    assert report_json(report) == cli_json


def test_absent_fields_are_left_out_and_non_finite_numbers_are_null():
    from compliance_synth.verification import report_of
    from compliance_synth.schemas.mechanism import load_mechanism

    report = report_of(load_mechanism(PAPER_SERIAL))
    assert report.quality is ABSENT and "quality" not in report_dict(report)
    far = dataclasses.replace(report, epsilon=float("inf"), quality=None)
    assert report_dict(far)["epsilon"] == float("inf") and report_dict(far)["quality"] is None
    assert report_json(far)["epsilon"] is None
    assert json_safe({"a": (1.0, float("nan"))}) == {"a": [1.0, None]}
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.realized = False


def test_quality_fields_are_the_documented_block(cli_json):
    from compliance_synth.design.quality import QualityReport

    names = [f.name for f in dataclasses.fields(QualityReport)]
    assert list(cli_json["quality"]) == names
    row = next(ln for ln in (DOCS / "verify-json.md").read_text(encoding="utf-8").splitlines()
               if ln.startswith("| `quality`"))
    assert all(f"`{name}`" in row for name in names)


def test_deviation_fields_are_the_block(cli_json):
    from compliance_synth.behaviour.deviation import Deviation

    names = [f.name for f in dataclasses.fields(Deviation)]
    assert list(cli_json["deviation"]) == [n for n in names if n != "note"]  # note: only when stated
    from compliance_synth.behaviour.deviation import Within

    assert list(cli_json["within"]) == [f.name for f in dataclasses.fields(Within)]


def test_refit_of_an_unreadable_file_is_its_one_line(tmp_path):
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    bad = tmp_path / "bad.yaml"
    bad.write_text("garbage: [\n", encoding="utf-8")
    res = CliRunner().invoke(app, ["verify", str(bad), "--refit", "values"])
    assert res.exit_code == 2 and "internal error" not in res.output and res.stderr.count("\n") == 1
    res = CliRunner().invoke(app, ["verify", str(bad), "--refit", "values", "--json"])
    assert res.exit_code == 2 and set(json.loads(res.stdout)) == {"file", "error", "exit_code"}


@pytest.mark.parametrize("record, row", [("ComponentCheck", "components"), ("InequalityCheck", "inequalities")])
def test_entry_fields_are_documented_and_are_the_json(cli_json, record, row):
    from compliance_synth.verification import report as module

    names = [f.name for f in dataclasses.fields(getattr(module, record))]
    assert all(list(entry) == names for entry in cli_json[row])
    line = next(ln for ln in (DOCS / "verify-json.md").read_text(encoding="utf-8").splitlines()
                if ln.startswith(f"| `{row}`"))
    assert all(f"`{name}`" in line for name in names)


def test_the_api_report_is_plain_data():
    from compliance_synth.verification import verify_of
    from compliance_synth.schemas.mechanism import load_mechanism

    plain = verify_of(load_mechanism(PAPER_SERIAL))
    assert type(plain["components"][0]) is dict and type(plain["inequalities"][0]) is dict


# The typed entries and blocks of the report: the key of the table row that describes each.
from compliance_synth.verification import report as _report  # noqa: E402

NESTED = {"components": _report.ComponentCheck, "inequalities": _report.InequalityCheck,
          "equality": _report.EqualityCheck, "degeneracies": _report.Degeneracy,
          "attachments": _report.AttachmentCheck, "conflicts": _report.ConflictCheck,
          "stale": _report.StaleField, "kernel": _report.KernelCheck, "suspects": _report.Suspect,
          "refit": _report.RefitRecord, "centre_region": _report.CentreRegion}


def row_of(text, key):
    """The meaning cell of the table row whose first column names ``key``."""
    for line in text.split("| key | type | meaning |", 1)[1].splitlines():
        cells = line.split("|")
        if len(cells) > 3 and f"`{key}`" in cells[1]:
            return "|".join(cells[3:])
    raise AssertionError(f"no row for {key}")


def undocumented_fields(text, key, record):
    """The fields of ``record`` its row in docs/verify-json.md does not name in backticks."""
    row = row_of(text, key)
    return [f.name for f in dataclasses.fields(record) if f"`{f.name}`" not in row]


@pytest.mark.parametrize("key", sorted(NESTED))
def test_every_typed_entry_field_is_documented_in_its_row(key):
    text = (DOCS / "verify-json.md").read_text(encoding="utf-8")
    assert undocumented_fields(text, key, NESTED[key]) == []
    doc = NESTED[key].__doc__
    for f in dataclasses.fields(NESTED[key]):
        assert re.search(rf"^    ([\w, ]*\b)?{f.name}\b[\w, ]* : ", doc, re.M), (key, f.name)


def test_the_row_comparison_fails_when_a_field_is_not_named():
    text = (DOCS / "verify-json.md").read_text(encoding="utf-8")
    assert undocumented_fields(text.replace("`separation`", "separation"), "attachments",
                               _report.AttachmentCheck) == ["separation"]
