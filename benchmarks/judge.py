"""One judgement for csynth and for the peer (the definitions of docs/definitions.md).

A mechanism succeeds when ``compliance_synth.verification.verify`` says it is realized (exact ε ≤ τ,
no negative value), every value is > 0, and every fixed component is honoured: a fixed joint
is written within the incidence tolerance (1e-9 ℓ in the whitened frame) of the given
position; a fixed spring's axis is the given line to the same tolerance (whitened unit
wrenches, up to sign).
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.frames import normalization
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line
from compliance_synth.tolerances import INCIDENCE_TOL  # docs/definitions.md "Incidence and equality tolerance"
from compliance_synth.verification import verify

__all__ = ["judge", "INCIDENCE_TOL"]


def _fixed_gap(kind, M, form, written, fixed):
    """Largest whitened deviation of a written fixed component from the given one."""
    if not fixed:
        return 0.0
    own = "compliance" if kind == "serial" else "stiffness"
    if form != own:
        from compliance_synth.behaviour.frames import compliance_from_stiffness, stiffness_from_compliance

        M = compliance_from_stiffness(M) if own == "compliance" else stiffness_from_compliance(M)
    n = normalization(np.asarray(M, float), own)
    worst = 0.0
    W = np.asarray(written, float)
    for name, given in fixed.items():
        i = int(name[1:]) - 1
        if kind == "serial":
            A = n.twist_map
            a = A @ twist_from_point(np.asarray(given, float))
            b = A @ twist_from_point(W[i])
            gap = np.linalg.norm(a[:2] / a[2] - b[:2] / b[2])
        else:
            B = n.wrench_map
            a = B @ wrench_from_line(np.asarray(given["point"], float), np.asarray(given["direction"], float))
            b = B @ wrench_from_line(W[i, :2], W[i, 2:])
            a, b = a / np.linalg.norm(a[:2]), b / np.linalg.norm(b[:2])
            gap = min(np.linalg.norm(a - b), np.linalg.norm(a + b))
        worst = max(worst, float(gap))
    return worst


def judge(kind, M, form, written, values, fixed):
    """Returns dict(success, realized, epsilon, tolerance, ratio, min_value, fixed_gap, degeneracy)."""
    written = np.asarray(written, float)
    values = np.asarray(values, float)
    if not (np.all(np.isfinite(written)) and np.all(np.isfinite(values))):
        return dict(success=False, realized=False, epsilon=np.inf, tolerance=np.nan, ratio=np.inf,
                    min_value=np.nan, fixed_gap=np.inf, degeneracy=np.nan, reason="non-finite output")
    rep = verify(kind, M, form, written, values)
    gap = _fixed_gap(kind, M, form, written, fixed)
    positive = bool(np.all(values > 0))
    honoured = gap <= INCIDENCE_TOL
    success = bool(rep["realized"] and positive and honoured)
    reason = ""
    if not rep["realized"]:
        reason = f"not realized: ε = {rep['epsilon']:.2e} > τ = {rep['tolerance']:.2e}"
    elif not positive:
        reason = "a value ≤ 0"
    elif not honoured:
        reason = f"fixed component moved by {gap:.2e} ℓ"
    return dict(success=success, realized=bool(rep["realized"]), epsilon=float(rep["epsilon"]),
                tolerance=float(rep["tolerance"]), ratio=float(rep["epsilon"] / rep["tolerance"]),
                min_value=float(np.min(values)), fixed_gap=gap, degeneracy=float(rep["degeneracy"]),
                reason=reason)
