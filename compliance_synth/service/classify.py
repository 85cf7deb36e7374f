"""``csynth classify``: what a spec's behaviour is and which element types realize it
(docs/definitions.md; docs/classify-json.md lists the keys of :func:`classify_spec`'s result).

A 3×3 target: positive definite or its declared rank, τ, centre, ℓ, κ (or the rigid or free
direction below rank 3), and the planar element types.  A 6×6 target: PSD, rank, τ, D₆'s ℓ₆ and κ₆,
the centre p₀, and for each side (stiffness with springs, compliance with joints) ρ, tr QM, the
eigenvalues of MQ, the verdict for line elements, j* and ε_min with the nearest target (O1–O4).
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.kernel import ranked_behaviour
from compliance_synth.behaviour.target import target_of
from compliance_synth.schemas.behaviour_spec import load_behaviour
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.target6 import target6

__all__ = ["classify_spec", "TOP_KEYS", "SIDE_KEYS"]

TOP_KEYS = ("file", "dimension", "form", "units", "positive_semidefinite", "positive_definite", "rank", "tolerance",
            "centre", "characteristic_length", "kappa", "direction", "realized_by", "parallel", "serial")
SIDE_KEYS = ("elements", "screw_elements", "trace_q", "rho", "rho_tolerance", "eigenvalues", "realizable",
             "screws_needed", "epsilon_min", "nearest")


def _floats(x):
    return None if x is None else [float(v) for v in np.asarray(x, float).ravel()]


def _side(c):
    if c is None:
        return None
    return {"elements": c.line_elements, "screw_elements": c.screw_elements, "trace_q": c.trace_q, "rho": c.rho,
            "rho_tolerance": c.rho_tolerance, "eigenvalues": _floats(c.eigenvalues), "realizable": c.realizable,
            "screws_needed": c.screws_needed, "epsilon_min": c.epsilon_min,
            "nearest": None if c.nearest is None else [[float(v) for v in row] for row in c.nearest]}


def _realized_by(c):
    """Words for one side's verdict."""
    if c is None:
        return None
    if c.realizable:
        return c.line_elements
    if c.screws_needed is None:
        return f"not by {c.line_elements} (|ρ| = {c.epsilon_min:.3e} > τ_ρ)"
    one = c.screw_elements[:-1] if c.screws_needed == 1 else c.screw_elements
    return f"six elements of which {c.screws_needed} {one} (not by {c.line_elements} alone)"


def classify_spec(path, data=None) -> dict:
    """The classification of a spec's behaviour, as plain data with :data:`TOP_KEYS` (the sides'
    blocks with :data:`SIDE_KEYS`; docs/classify-json.md).

    Raises
    ------
    SchemaError, SpecError
        An unreadable or invalid spec, naming the file and the field (exit 2).
    """
    spec = load_behaviour(path, data)
    out = dict.fromkeys(TOP_KEYS)
    out.update(file=spec.source, dimension=spec.size, form=spec.form, units=spec.units, positive_semidefinite=True)
    try:
        if spec.size == 3:
            _planar(spec, out)
        else:
            _spatial(spec, out)
    except ValueError as exc:  # a SpecError names its field; the file is prefixed here
        raise type(exc)(f"{spec.source}: {exc}") from None
    return out


def _planar(spec, out):
    if spec.rank is None:
        t = target_of(np.array(spec.matrix), spec.form)
        out.update(positive_definite=True, rank=3, tolerance=float(t.tau), centre=_floats(t.centre),
                   characteristic_length=float(t.ell), kappa=float(t.kappa),
                   realized_by=["revolute joints (serial, 3 to 8)", "line springs (parallel, 3 to 8)"])
        return
    b = ranked_behaviour(spec.matrix, spec.form, spec.rank, spec.form)
    kind = "serial chains" if spec.form == "compliance" else "parallel suspensions"
    out.update(positive_definite=False, rank=spec.rank, tolerance=float(b.tau), direction=b.direction.text,
               realized_by=[f"{kind} keeping the kernel ({b.direction.text})"])


def _spatial(spec, out):
    t = target6(np.array(spec.matrix), spec.form, spec.rank)
    verdict = classify6(t)
    out.update(positive_definite=t.positive_definite, rank=t.rank, tolerance=t.tau,
               centre=_floats(t.centre), characteristic_length=t.ell, kappa=t.kappa,
               parallel=_side(verdict["parallel"]), serial=_side(verdict["serial"]),
               realized_by=[w for w in (_realized_by(verdict["parallel"]), _realized_by(verdict["serial"]))
                            if w is not None])
