"""``csynth verify``: a mechanism judged against its target from its numbers as written, with what the
file layer adds to the engine's report (conflicts, stale recorded fields, the deviation and its
verdict, quality).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from compliance_synth.behaviour.principal import principal_form
from compliance_synth.design.conflicts import mechanism_conflicts
from compliance_synth.design.quality import mechanism_quality
from compliance_synth.errors import CsynthError
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.tolerances import STALE_TOLERANCE
from compliance_synth.verification import report_dict, report_of
from compliance_synth.verification.report import ConflictCheck, StaleField

from .documents import as_any_mechanism, as_mechanism, deviation_verdict
from .verify6 import verify_spatial

__all__ = ["verify_mechanism", "verification_report_of", "stale_fields"]


def verify_mechanism(mechanism, tol=None, round_digits=3, within=None) -> dict:
    """Judge a mechanism against its target, from its numbers as written (``csynth verify``).

    Parameters
    ----------
    mechanism : path, Mechanism, SpatialMechanism or a 6×6 result
        A mechanism file, or a Mechanism (one read by :func:`compliance_synth.load_mechanism`, or
        synthesized); a spatial file (``space: spatial``), SpatialMechanism or 6×6 result gets the
        spatial report (docs/verify-json.md, "Spatial files"; ``round_digits`` unused).
    tol : float, optional
        Tolerance on ε instead of the file's τ.
    round_digits : int
        Significant digits of the quality block's rounding check.
    within : (percent, angle or None), optional
        A physical tolerance (``verify --within``): the report gains ``deviation``
        (:func:`deviation_verdict`) and ``within`` (its verdict).

    Returns
    -------
    dict
        The report ``csynth verify --json`` prints (``docs/verify-json.md``): ``realized``,
        ``epsilon``, ``tolerance``, ``components``, the diagnosis, ``quality`` ... as plain data
        (:func:`~compliance_synth.verification.report_dict` of :func:`verification_report_of`;
        a number that is not finite stays a float here, where the JSON has null).

    Raises
    ------
    CsynthError
        The file cannot be read or is invalid (exit 2 on the command line).

    Examples
    --------
    >>> import compliance_synth as cs
    >>> report = cs.verify("docs/paper-serial.mechanism.yaml")
    >>> report["realized"], report["epsilon"] <= report["tolerance"]
    (True, True)
    """

    mechanism = as_any_mechanism(mechanism)
    if isinstance(mechanism, SpatialMechanism):  # its own report (docs/verify-json.md, "Spatial files")
        if within is not None:
            raise CsynthError(f"{mechanism.source}: --within: not for spatial mechanism files yet (the deviation "
                              "is planar)", "within")
        return verify_spatial(mechanism, tol)
    return report_dict(verification_report_of(mechanism, tol, round_digits, within))


def verification_report_of(mechanism, tol=None, round_digits=3, within=None):
    """:func:`verify_mechanism` as a typed value: the engine's report with what the file layer
    judges (conflicts, stale fields, the deviation with ``within``, quality).

    Parameters
    ----------
    mechanism, tol, round_digits, within
        As for :func:`verify_mechanism`.

    Returns
    -------
    VerificationReport
        ``file``, ``units`` and ``refit`` ABSENT (the command line adds them).

    Raises
    ------
    CsynthError
        The file cannot be read or is invalid, or ``tol`` is not finite and positive.
    """

    mech = as_mechanism(mechanism)
    if tol is not None and not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise CsynthError("--tol must be a finite positive number", "tol")
    if within is not None and mech.rank < 3:
        raise CsynthError("--within: the deviation is measured at the compliance centre and in ℓ, which a target "
                          f"of rank {mech.rank} does not have", "within")
    report = report_of(mech, tol=tol, units=mech.units)  # its target validated when the file was read
    extra = {"conflicts": _conflicts_of(mech)}
    stale = stale_fields(mech)
    if stale:  # only then: the report of a file whose derived fields agree stays as it was
        extra["stale"] = stale
    if within is not None:  # ``verify --within P% --within-angle A``: the deviation and its verdict
        extra["deviation"], extra["within"] = deviation_verdict(mech, report, *within)
    values = np.array([c.value for c in report.components])
    extra["quality"] = None
    if np.all(np.isfinite(values)) and mech.rank == 3:  # below rank 3: no ℓ to measure it in
        # defined for any finite values; value_ratio (largest over smallest) only when all are > 0,
        # quality_report sets it to null otherwise
        try:
            extra["quality"] = mechanism_quality(mech, values, round_digits)
        except (ArithmeticError, ValueError):  # e.g. a component 1e300 away: the sums overflow
            extra["quality"] = None
    return replace(report, **extra)


def stale_fields(mech):
    """The derived target fields a mechanism file records (``target.centre``,
    ``characteristic_length``, ``kappa``) that differ from what its matrix gives: information only,
    the verdict is the matrix's (``csynth verify`` warns of each).

    Parameters
    ----------
    mech : Mechanism
        As read (:func:`~compliance_synth.schemas.mechanism.load_mechanism`: ``extra["target"]`` holds
        the recorded fields).

    Returns
    -------
    list of StaleField
        Per stale field, in file order: ``field`` (its key), ``file`` (the value recorded),
        ``matrix`` (the value the matrix gives) and ``text`` (``stale centre: file says (1.3,
        -1.14), the matrix gives (1.21, -1.14)``).  Empty when every recorded field agrees (to
        :data:`compliance_synth.tolerances.STALE_TOLERANCE`) or none is recorded.
    """

    recorded, target = mech.extra.get("target", {}), mech.target
    if mech.rank < 3:  # its direction in words only, recomputed by verify (no centre, ℓ or κ)
        given = recorded.get("direction")
        derived = target.direction.text
        return [] if given is None or given == derived else [
            StaleField("direction", given, derived, f"stale direction: file says {given!r}, the matrix gives {derived!r}")]
    ell = float(target.ell)
    stale = []
    if recorded.get("centre") is not None:
        given, derived = [float(c) for c in recorded["centre"]], [float(c) for c in target.centre]
        if not float(np.hypot(given[0] - derived[0], given[1] - derived[1])) <= STALE_TOLERANCE * ell:
            stale.append(_stale("centre", "centre", given, derived))
    for field, name, derived in (("characteristic_length", "ℓ (characteristic_length)", ell),
                                 ("kappa", "κ (kappa)", float(target.kappa))):
        given = recorded.get(field)
        if given is not None and not abs(float(given) - derived) <= STALE_TOLERANCE * abs(derived):
            stale.append(_stale(field, name, float(given), derived))
    if recorded.get("principal") is not None and not _same_principal(recorded["principal"], target, ell):
        derived = principal_form(target.centre, target.normalization.D, float(target.normalization.c_phi),
                                 target.form)
        stale.append(StaleField("principal", recorded["principal"], derived,
                                f"stale principal form: file says {_form_text(recorded['principal'])}, the matrix "
                                f"gives {_form_text(derived)}"))
    return stale


def _same_principal(given, target, ell):
    """Whether a recorded principal form is the target's (centre within the stale tolerance of ℓ,
    values relative, the angle modulo 180° unless the translational values are equal)."""
    n = target.normalization
    derived = principal_form(target.centre, n.D, float(n.c_phi), target.form)
    a, b = (float(v) for v in given["translational"])
    angle = float(given["angle"])
    if a < b:  # the larger first, as principal_form gives it
        a, b, angle = b, a, angle + 90.0
    tol = STALE_TOLERANCE
    (x, y), (dx, dy) = given["centre"], derived["centre"]
    same = (float(np.hypot(float(x) - dx, float(y) - dy)) <= tol * ell and _close(a, derived["translational"][0])
            and _close(b, derived["translational"][1]) and _close(float(given["rotational"]), derived["rotational"]))
    turn = abs(math.remainder(angle - derived["angle"], 180.0))
    return same and (_close(a, b) or turn <= tol * 180.0)


def _close(u, v):
    """Equal to the stale tolerance, relative."""
    return abs(u - v) <= STALE_TOLERANCE * max(abs(u), abs(v))


def _form_text(form):
    """``centre (1, 2), translational 0.5 along 30°, 0.2 across, rotational 0.1``."""
    (x, y), (a, b) = form["centre"], form["translational"]
    return (f"centre ({float(x):.6g}, {float(y):.6g}), translational {float(a):.6g} along {float(form['angle']):.6g}°, "
            f"{float(b):.6g} across, rotational {float(form['rotational']):.6g}")


def _stale(field, name, given, derived):
    """One entry of :func:`stale_fields`."""
    show = (lambda v: f"({v[0]:.6g}, {v[1]:.6g})") if isinstance(given, list) else (lambda v: f"{v:.6g}")
    return StaleField(field, given, derived, f"stale {name}: file says {show(given)}, the matrix gives {show(derived)}")


def _conflicts_of(mech):
    """The report's ``conflicts``: each of :func:`compliance_synth.design.conflicts.mechanism_conflicts` as
    plain data (``what``, ``components``, ``distance`` and ``distance_ell`` or ``point``, ``text``)."""

    found, texts, clearance = mechanism_conflicts(mech)
    ell = mech.ell
    return [ConflictCheck(c.what, list(c.components), c.how, c.distance,
                          None if c.distance is None else c.distance / ell,
                          None if c.point is None else list(c.point), clearance, t)
            for c, t in zip(found, texts)]
