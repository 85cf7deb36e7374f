"""The Python API's spec-form arguments, validated by the spec file's own models.

``synthesize_serial(C, fixed=..., construction=...)`` (and the parallel one) take the plain
data a spec file holds under ``fixed:`` and ``construction:``; this module runs it through
:func:`~compliance_synth.schemas.spec.validate_spec`, the very check a spec file gets, so a bad
argument gets the spec file's message (``fixed.J1: expected a pair [x, y]``, a misspelt role
with "did you mean") as a :class:`~compliance_synth.errors.SpecError` naming the field.
Imported by the engine's API functions only when such an argument is given, so that
``import compliance_synth`` loads no pydantic.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.errors import SpecError

from .spec import SchemaError, construction_dict, fixed_dict, validate_spec

__all__ = ["spec_arguments"]

_IDENTITY = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
_SOURCE = "<arguments>"


def _plain(value):
    """numpy arrays and scalars as the lists and Python numbers a spec file would hold."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def spec_arguments(kind, fixed, construction, components=None, types=None):
    """``fixed`` and ``construction`` validated as a spec file's blocks of the same names.

    Parameters
    ----------
    kind : ElementKind
        ``SERIAL`` or ``PARALLEL`` (``compliance_synth.behaviour.duality``).
    fixed : dict or None
        ``{"J1": [x, y], ...}`` (serial) or ``{"S1": {"point": [x, y], "direction": [dx, dy]}, ...}``
        (parallel); tuples and numpy arrays are taken as the lists they hold.
    construction : dict or None
        The explicit choices by role name, as under a spec's ``construction:``.
    components : int, optional
        The number of components the names are checked against (default 5).
    types : sequence of str, optional
        The slots' types, as a spec's ``types`` (a fixed prismatic joint needs its slot's ``P``).

    Returns
    -------
    fixed : dict
        ``{name: [x, y]}`` or ``{name: {"point": [x, y], "direction": [dx, dy]}}`` of floats.
    construction : dict or None

    Raises
    ------
    SpecError
        Whatever the spec file's check reports first, naming the field (``fixed.J1``).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> spec_arguments(SERIAL, {"J1": (0, np.float64(1))}, None)
    ({'J1': [0.0, 1.0]}, None)
    >>> spec_arguments(SERIAL, {"J1": (0, "a")}, None)
    Traceback (most recent call last):
    compliance_synth.errors.SpecError: fixed.J1: expected a number, got str 'a'
    """

    data = {kind.form: _IDENTITY}
    if fixed is not None:
        data["fixed"] = _plain(fixed)
    if construction is not None:
        data["construction"] = _plain(construction)
    if types is not None:
        data["types"] = [str(t) for t in types]
    try:
        spec = validate_spec(data, kind.mechanism, _SOURCE, components)
    except SchemaError as exc:
        field, _, message = str(exc).removeprefix(f"{_SOURCE}: ").partition(": ")
        raise SpecError(message, field) from None
    return fixed_dict(spec), construction_dict(spec)
