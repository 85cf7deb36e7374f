"""The verification report as a typed value: :class:`VerificationReport`, and the one conversion
to the data ``csynth verify --json`` prints (:func:`report_json`; ``docs/verify-json.md``).

The engine's verifier fills the judgement (:func:`~.orchestration.verification_report`); the file
layer adds what it judges of a file (conflicts, stale fields, the deviation, quality) and the
command line the file's name, units and a refit, each with :func:`dataclasses.replace`.  A field
whose value is :data:`ABSENT` is not part of the report (not judged on that path: for instance
``deviation`` and ``within`` without ``--within``); every other field is a key of the JSON, in the
order of the fields.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

__all__ = ["ABSENT", "VerificationReport", "report_dict", "report_json", "json_safe"]


class _Absent:
    """The marker of a report field that is not part of the report (no key in the JSON)."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self):
        return "ABSENT"

    def __bool__(self):
        return False


ABSENT: Any = _Absent()


@dataclass(frozen=True)
class VerificationReport:
    """One mechanism judged against its target, from its numbers as written.

    The nested blocks (components, equality, …) are plain data, as ``docs/verify-json.md``
    describes them; ``quality`` is a :class:`~compliance_synth.quality.QualityReport` and
    ``deviation`` a :class:`~compliance_synth.deviation.Deviation`.

    Attributes
    ----------
    mechanism : {"serial", "parallel"}
    achieved_matrix : list of list of float or None
        The achieved matrix in the target's form; None when it leaves the float range.
    realized : bool
        ε ≤ τ, no value negative, every spring's attachments on its axis, no component beyond
        the reach limit.
    epsilon : float
        The realization error ε (``inf`` when not finite).
    tolerance : float
        τ, or the ``--tol`` value.
    value_source : str
        ``"file"``, or how a geometry-only file's values were computed.
    components : list of dict
        Per component: ``name``, ``value``, ``computed``, ``pairing``, ``leverage``, ``status``.
    min_value : float
        The smallest value.
    equality : dict
        The equality Eq. 20/23 and ε_min.
    inequalities : list of dict
        Eq. 21/24 per element.
    degeneracy : float
        The smallest whitened triple determinant.
    degenerate_triple : list of str
        The triple at which it is smallest.
    degenerate : bool
        ``degeneracy`` below the degeneracy threshold.
    degeneracies : list of dict
        What is degenerate, named by component.
    values_determined : bool
        The geometry determines the values.
    attachments : list of dict
        Per spring with attachments, whether they lie on its axis.
    centre : list of float
        The compliance / stiffness centre ``[x, y]``.
    centre_region : dict
        ``holds``, ``requirement`` (Section 4.4).
    characteristic_length : float
        ℓ of the target.
    kappa : float
        κ of the target.
    diagnosis : list of str
        Empty when realized; otherwise what does not hold, one line each.
    suspects : list of dict
        Single changes that explain the error, best first.
    conflicts : list of dict or ABSENT
        Physical conflicts as written (the file layer).
    stale : list of dict or ABSENT
        Derived fields the file records that differ from what its matrix gives; ABSENT when none.
    deviation : Deviation or None or ABSENT
        ``--within``: the :class:`~compliance_synth.deviation.Deviation` of the achieved matrix
        (None: the achieved matrix is not representable).
    within : dict or ABSENT
        ``--within``: its verdict.
    quality : QualityReport or None or ABSENT
        The quality block (None: it cannot be computed).
    file : str or ABSENT
        The mechanism file (the command line).
    units : dict or None or ABSENT
        The file's units.
    refit : dict or ABSENT
        ``--refit``: what was written, or why nothing was.
    """

    mechanism: str
    achieved_matrix: list | None
    realized: bool
    epsilon: float
    tolerance: float
    value_source: str
    components: list
    min_value: float
    equality: dict
    inequalities: list
    degeneracy: float
    degenerate_triple: list
    degenerate: bool
    degeneracies: list
    values_determined: bool
    attachments: list
    centre: list
    centre_region: dict
    characteristic_length: float
    kappa: float
    diagnosis: list
    suspects: list
    conflicts: list = ABSENT
    stale: list = ABSENT
    deviation: Any = ABSENT
    within: dict = ABSENT
    quality: Any = ABSENT
    file: str = ABSENT
    units: dict | None = ABSENT
    refit: dict = ABSENT


def report_dict(report):
    """The report as plain Python data: its fields in order, the ABSENT ones left out, the
    quality and deviation blocks as their dicts (numbers as computed: ``inf`` stays ``inf``).

    Parameters
    ----------
    report : VerificationReport

    Returns
    -------
    dict
        What the Python API's ``verify`` returns.
    """
    out = {}
    for f in fields(report):
        value = getattr(report, f.name)
        if value is ABSENT:
            continue
        out[f.name] = value.as_dict() if hasattr(value, "as_dict") else value
    return out


def report_json(report):
    """The data ``csynth verify --json`` prints for one file: :func:`report_dict` made JSON-safe
    (:func:`json_safe`).

    Parameters
    ----------
    report : VerificationReport

    Returns
    -------
    dict
    """
    return json_safe(report_dict(report))


def json_safe(x):
    """JSON data: numbers that are not finite (ε of a component 1e300 away) → None (null).

    Parameters
    ----------
    x : dict, list, tuple, float or other plain data

    Returns
    -------
    The same data, tuples as lists, non-finite floats as None.
    """
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    return x
