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

__all__ = ["ABSENT", "ComponentCheck", "InequalityCheck", "EqualityCheck", "Degeneracy", "AttachmentCheck",
           "CentreRegion", "KernelCheck", "Suspect", "StaleField", "ConflictCheck", "RefitMove", "RefitRecord", "VerificationReport",
           "report_dict", "report_json", "json_safe"]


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


class _Record:
    """A report entry: :meth:`as_dict` gives its fields in order, as plain data."""

    def as_dict(self):
        """The entry as plain data (the JSON's object), keys in the order of the fields, an
        :data:`ABSENT` field left out, nested entries as their dicts.

        Returns
        -------
        dict
        """
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)
                if getattr(self, f.name) is not ABSENT}


@dataclass(frozen=True)
class ComponentCheck(_Record):
    """One component as verified (an entry of ``components``).

    Attributes
    ----------
    name : str
        ``J1`` … or ``S1`` ….
    value : float
        The value used for ε (the file's, or the computed one for a geometry-only file).
    computed : float
        The value from the geometry (the values with the smallest ε).
    pairing : float or None
        The best-conditioned Eq. 25/26 pairing's value; None when every pairing is 0/0.
    leverage : float
        ``v_i e_iᵀ M⁻¹ e_i`` (they sum to 3 when realized).
    status : str
        ``ok``, ``negative``, ``rigid joint`` or ``absent spring``.
    """

    name: str
    value: float
    computed: float
    pairing: float | None
    leverage: float
    status: str


@dataclass(frozen=True)
class InequalityCheck(_Record):
    """Eq. 21/24 for one element (an entry of ``inequalities``).

    Attributes
    ----------
    element : str
    pairing : list of str or None
        The two co-element pairs used; None when every pairing is 0/0 (``value`` is then the
        value computed from the geometry).
    value : float
    margin : float
        The value in the whitened frame.
    holds : bool
    """

    element: str
    pairing: list | None
    value: float
    margin: float
    holds: bool


@dataclass(frozen=True)
class EqualityCheck(_Record):
    """The equality Eq. 20/23 (Proposition 1/2; 3 (i)/4 (i)) and ε_min (the block ``equality``).

    Attributes
    ----------
    lhs, rhs : float or None
        The two sides, as values of ``element`` in the file's units (None: no element has two
        usable pairings, or the values are not determined).
    relative_difference : float or None
        ``|lhs − rhs| / max(|lhs|, |rhs|)``.
    holds : bool or None
        ``error ≤ τ`` (None below rank 3).
    element : str or None
        The element whose two best-conditioned Eq. 25/26 pairings are compared (``"J5"``).
    pairings : list or None
        The two pairings, e.g. ``[["J1J2", "J3J4"], ["J1J3", "J2J4"]]``.
    error : float or None
        ε_min: the smallest ε any values reach at this geometry.
    tolerance : float or None
        The relative difference ε ≤ τ allows.
    degenerate_pairings : list of dict
        ``{element, pairing}`` skipped as 0/0.
    """

    lhs: float | None
    rhs: float | None
    relative_difference: float | None
    holds: bool | None
    element: str | None
    pairings: list | None
    error: float | None
    tolerance: float | None
    degenerate_pairings: list


@dataclass(frozen=True)
class Degeneracy(_Record):
    """One degeneracy named by component (an entry of ``degeneracies``).

    Attributes
    ----------
    kind : str
        ``coincident``, ``collinear``, ``concurrent``, ``parallel`` or ``far``.
    components : list of str
    text : str
        One line, as in the diagnosis.
    distance : float or None or ABSENT
        ``far`` only: the reach in ℓ (None when infinite).
    """

    kind: str
    components: list
    text: str
    distance: Any = ABSENT


@dataclass(frozen=True)
class AttachmentCheck(_Record):
    """Whether a spring's attachment points lie on its axis (an entry of ``attachments``).

    Attributes
    ----------
    spring : str
    attachments : list of list of float
        The two points as written.
    distances : list of float
        Of each from the axis written (ℓ, whitened; design lengths below rank 3).
    separation : float
        Between the two, in the same unit.
    tolerance : float
        The incidence tolerance.
    holds : bool
        Both on the axis and apart.
    """

    spring: str
    attachments: list
    distances: list
    separation: float
    tolerance: float
    holds: bool


@dataclass(frozen=True)
class CentreRegion(_Record):
    """Section 4.4 (the block ``centre_region``).

    Attributes
    ----------
    holds : bool or None
        None where it does not apply (``requirement`` then starts ``n/a:``).
    requirement : str
    """

    holds: bool | None
    requirement: str


@dataclass(frozen=True)
class KernelCheck(_Record):
    """A rank-1/2 target's rigid or free direction and whether the mechanism keeps it (``kernel``).

    Attributes
    ----------
    kind : str
        ``force line``, ``couple``, ``rotation``, ``translation``, ``pivot``, ``guide``, ``line`` or
        ``torsion``.
    point : list of float or None
    direction : list of float or None
    text : str
        The words the file's ``target.direction`` records.
    kept : bool
        Every element in the target's range, within ``tolerance``.
    tolerance : float
    out_of_range : dict
        Per component, its part out of the range.
    """

    kind: str
    point: list | None
    direction: list | None
    text: str
    kept: bool
    tolerance: float
    out_of_range: dict


@dataclass(frozen=True)
class Suspect(_Record):
    """A single change that explains the error (an entry of ``suspects``).

    Attributes
    ----------
    name : str
    kind : str
        ``position``, ``axis`` or ``value``.
    displacement : list of float or float
        Written minus realizing (a position's ``[dx, dy]``, an axis' normal shift, a value's change).
    rotation : float or None
        An axis' turn from the realizing direction to the written one, degrees.
    distance, distance_ell : float or None
        ``|displacement|`` in the file's length unit and in ℓ (None for a value).
    relative_change : float or None
        A value's change over the realizing value.
    epsilon_after : float
        The exact ε with the change undone.
    realizing : list of float or float
        The realizing row or value.
    """

    name: str
    kind: str
    displacement: Any
    rotation: float | None
    distance: float | None
    distance_ell: float | None
    relative_change: float | None
    epsilon_after: float
    realizing: Any


@dataclass(frozen=True)
class StaleField(_Record):
    """A derived field the file records that its matrix does not give (an entry of ``stale``).

    Attributes
    ----------
    field : str
        ``centre``, ``characteristic_length``, ``kappa``, ``principal`` or ``direction``.
    file : Any
        The value recorded.
    matrix : Any
        The value the matrix gives.
    text : str
        The warning the human report prints.
    """

    field: str
    file: Any
    matrix: Any
    text: str


@dataclass(frozen=True)
class ConflictCheck(_Record):
    """A physical conflict of the mechanism as written (an entry of ``conflicts``).

    Attributes
    ----------
    what : str
        ``joints`` or ``attachments`` (closer than the clearance), ``links`` or ``springs`` (crossing).
    components : list of str
    how : str or None
        ``cross`` or ``overlap``; None for a clearance.
    distance : float or None
        The distance apart, or an overlap's length, in the file's length unit; None for a crossing.
    distance_ell : float or None
        ``distance`` / ℓ.
    point : list of float or None
        Where they cross.
    clearance : float
        In length units.
    text : str
        The warning, as in the mechanism file.
    """

    what: str
    components: list
    how: str | None
    distance: float | None
    distance_ell: float | None
    point: list | None
    clearance: float
    text: str


@dataclass(frozen=True)
class RefitMove(_Record):
    """The component a ``--refit NAME`` moved back (``refit.moved``).

    Attributes
    ----------
    name : str
    displacement : list of float
        Written minus refit, in the file's length unit (an axis: the shift normal to it).
    rotation : float or None
        An axis' turn, degrees; None for a joint.
    """

    name: str
    displacement: list
    rotation: float | None


@dataclass(frozen=True)
class RefitRecord(_Record):
    """What ``--refit`` wrote, or why nothing was (the block ``refit``).

    Attributes
    ----------
    which : str
        ``values`` or the component.
    written : str or None
        The path, ``stdout``, or None when nothing was written.
    error : str or ABSENT
        Why no refit is admissible (exit 3); the other fields are then ABSENT.
    moved : RefitMove or None or ABSENT
        None for ``values``.
    epsilon, tolerance : float or ABSENT
        Of the refit file.
    values : list of float or ABSENT
        Of the refit file.
    """

    which: str
    written: str | None
    error: str = ABSENT
    moved: Any = ABSENT
    epsilon: float = ABSENT
    tolerance: float = ABSENT
    values: list = ABSENT


@dataclass(frozen=True)
class VerificationReport:
    """One mechanism judged against its target, from its numbers as written.

    Its entries and blocks are typed records of this module (:class:`ComponentCheck`,
    :class:`EqualityCheck`, :class:`Degeneracy`, … : the fields ``docs/verify-json.md`` lists for
    each, compared by tests/test_report_contract.py); ``quality`` is a
    :class:`~compliance_synth.design.quality.QualityReport` and ``deviation`` a
    :class:`~compliance_synth.behaviour.deviation.Deviation`.  Mappings stay mappings: ``units``
    (the file's, by quantity), ``not_applicable`` (a reason per check), ``target_form`` (the keys a
    spec's principal form takes) and a kernel's ``out_of_range`` (per component).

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
    components : list of ComponentCheck
        Per component: ``name``, ``value``, ``computed``, ``pairing``, ``leverage``, ``status``.
    min_value : float
        The smallest value.
    equality : EqualityCheck
        The equality Eq. 20/23 and ε_min.
    inequalities : list of InequalityCheck
        Eq. 21/24 per element.
    degeneracy : float
        The smallest whitened triple determinant.
    degenerate_triple : list of str
        The triple at which it is smallest.
    degenerate : bool
        ``degeneracy`` below the degeneracy threshold.
    degeneracies : list of Degeneracy
        What is degenerate, named by component.
    values_determined : bool
        The geometry determines the values.
    attachments : list of AttachmentCheck
        Per spring with attachments, whether they lie on its axis.
    centre : list of float or None
        The compliance / stiffness centre ``[x, y]`` (None below rank 3).
    centre_region : CentreRegion
        ``holds``, ``requirement`` (Section 4.4).
    characteristic_length : float or None
        ℓ of the target (None below rank 3).
    kappa : float or None
        κ of the target (None below rank 3).
    target_form : dict or None
        The target in principal form, in its own form's values (:func:`compliance_synth.behaviour.principal.principal_form`):
        ``centre``, ``translational`` (the larger first), ``angle`` (degrees of the first's direction,
        in (−90, 90]) and ``rotational``; None below rank 3.
    diagnosis : list of str
        Empty when realized; otherwise what does not hold, one line each.
    suspects : list of Suspect
        Single changes that explain the error, best first.
    rank : int or ABSENT
        The target's rank, only when 1 or 2 (:mod:`~compliance_synth.verification.ranked`).
    kernel : KernelCheck or ABSENT
        With ``rank``: the target's rigid or free direction (``kind``, ``point``, ``direction``,
        ``text``) and whether the mechanism keeps it (``kept``, ``tolerance``, ``out_of_range``
        per component).
    types : list of str or ABSENT
        Per component its type, only for a mechanism with a prismatic joint or a torsional spring
        (or of a rank-deficient target).
    not_applicable : dict or ABSENT
        For such a mechanism: the checks that do not apply to it (``inequalities``,
        ``centre_region``, ``suspects``, ``reach``), each with the reason.
    conflicts : list of ConflictCheck or ABSENT
        Physical conflicts as written (the file layer).
    stale : list of StaleField or ABSENT
        Derived fields the file records that differ from what its matrix gives; ABSENT when none.
    deviation : Deviation or None or ABSENT
        ``--within``: the :class:`~compliance_synth.behaviour.deviation.Deviation` of the achieved matrix
        (None: the achieved matrix is not representable).
    within : Within or ABSENT
        ``--within``: its verdict (:class:`~compliance_synth.behaviour.deviation.Within`).
    quality : QualityReport or None or ABSENT
        The quality block (None: it cannot be computed).
    file : str or ABSENT
        The mechanism file (the command line).
    units : dict or None or ABSENT
        The file's units.
    refit : RefitRecord or ABSENT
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
    equality: EqualityCheck
    inequalities: list
    degeneracy: float
    degenerate_triple: list
    degenerate: bool
    degeneracies: list
    values_determined: bool
    attachments: list
    centre: list
    centre_region: CentreRegion
    characteristic_length: float
    kappa: float
    target_form: dict
    diagnosis: list
    suspects: list
    rank: int = ABSENT
    kernel: Any = ABSENT
    types: list = ABSENT
    not_applicable: dict = ABSENT
    conflicts: list = ABSENT
    stale: list = ABSENT
    deviation: Any = ABSENT
    within: Any = ABSENT
    quality: Any = ABSENT
    file: str = ABSENT
    units: dict | None = ABSENT
    refit: Any = ABSENT


def report_dict(report):
    """The report as plain Python data: its fields in order, the ABSENT ones left out, its typed
    entries and blocks as their dicts (numbers as computed: ``inf`` stays ``inf``).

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
        out[f.name] = _plain(value)
    return out


def _plain(value):
    """A field's value as plain data: a typed entry or block as its dict, a list of them as a list
    of dicts; anything else as it is."""
    if hasattr(value, "as_dict"):
        return value.as_dict()
    if isinstance(value, list) and any(hasattr(v, "as_dict") for v in value):
        return [v.as_dict() if hasattr(v, "as_dict") else v for v in value]
    return value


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
