"""The behaviour part of a spec for ``csynth classify``: ``compliance`` or ``stiffness`` (3 rows of
3 numbers, a 3×3 principal form, or 6 rows of 6 numbers: a spatial target), ``rank`` and ``units``
(docs/definitions.md, "Spatial behaviours (6×6): definitions"; docs/classify-json.md).  Every other
key of the spec is left to the commands that use it.  Errors name the file and the field."""
from __future__ import annotations

from dataclasses import dataclass

from pydantic import ValidationError

from compliance_synth.behaviour.principal import matrix_from_principal
from compliance_synth.behaviour.units import check_unit

from .common import SchemaError, format_validation_error, one_line
from .spec import PrincipalForm
from .yaml_loader import YamlLoadError, load_yaml_file

__all__ = ["BehaviourSpec", "load_behaviour"]


@dataclass(frozen=True)
class BehaviourSpec:
    """A spec's behaviour: ``form``, ``matrix`` (rows of floats, 3×3 or 6×6), ``rank`` (None: full),
    ``units`` (``{"length", "force"}`` or None), ``source`` (the file's name)."""

    form: str
    matrix: list
    rank: int | None
    units: dict | None
    source: str

    @property
    def size(self) -> int:
        return len(self.matrix)


def _number(x, where):
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"{where}: expected a number, got {str(x)[:40]!r}")
    return float(x)


def _rows(value, form):
    if isinstance(value, dict):
        try:
            p = PrincipalForm.model_validate(value)
        except ValidationError as exc:
            raise ValueError(one_line(format_validation_error(exc))) from None
        return [list(map(float, row)) for row in matrix_from_principal(form, p.centre, p.translational, p.angle,
                                                                        p.rotational)]
    if not isinstance(value, list) or len(value) not in (3, 6):
        raise ValueError("expected 3 rows of 3 numbers (planar) or 6 rows of 6 numbers (spatial)")
    n = len(value)
    out = []
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != n:
            raise ValueError(f"row {i + 1}: expected {n} numbers (a {n}×{n} matrix)")
        out.append([_number(x, f"row {i + 1}") for x in row])
    return out


def load_behaviour(path, data=None) -> BehaviourSpec:
    """Read a spec's behaviour (module docstring).

    Raises
    ------
    SchemaError
        ``"<file>: <field>: <message>"``: unreadable, not a mapping, neither or both of
        compliance / stiffness, a bad matrix, rank or units.

    Examples
    --------
    >>> load_behaviour("a.yaml", {"stiffness": [[2, 0, 0], [0, 2, 0], [0, 0, 1]]}).size
    3
    >>> try:
    ...     load_behaviour("a.yaml", {"stiffness": [[1, 2]] * 6})
    ... except SchemaError as exc:
    ...     print(exc)
    a.yaml: stiffness: row 1: expected 6 numbers (a 6×6 matrix)
    """
    source = str(path)
    if data is None:
        try:
            data = load_yaml_file(path)
        except YamlLoadError as exc:
            raise SchemaError(f"{source}: {exc}") from None
    if not isinstance(data, dict):
        raise SchemaError(f"{source}: expected a mapping of spec keys at the top level")
    given = [f for f in ("compliance", "stiffness") if f in data]
    if len(given) != 1:
        raise SchemaError(f"{source}: give exactly one of compliance / stiffness")
    form = given[0]
    try:
        rows = _rows(data[form], form)
    except ValueError as exc:
        raise SchemaError(f"{source}: {form}: {exc}") from None
    rank = data.get("rank")
    top = len(rows)
    if rank is not None and (isinstance(rank, bool) or not isinstance(rank, int) or not 1 <= rank <= top):
        raise SchemaError(f"{source}: rank: expected an integer from 1 to {top}, got {str(rank)[:40]!r}")
    units = data.get("units")
    if units is not None:
        if not isinstance(units, dict) or set(units) != {"length", "force"}:
            raise SchemaError(f"{source}: units: expected {{length: …, force: …}}")
        try:
            units = {"length": check_unit("length", units["length"]), "force": check_unit("force", units["force"])}
        except (ValueError, TypeError) as exc:
            raise SchemaError(f"{source}: units: {exc}") from None
    return BehaviourSpec(form, rows, None if rank in (None, top) else rank, units, source)
