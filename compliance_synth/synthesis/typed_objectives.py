"""The objectives on designs with elements at infinity (prismatic joints, torsional springs).

The sampler's objectives (:mod:`.objectives`) judge revolute joints and line springs; a typed design
(:mod:`.typed`) has components with no position (a prismatic joint, Eq. 1) or no line (a torsional
spring, Eq. 4).  Each objective keeps its meaning, "larger is better":

* ``spread`` (the default): the smallest triple determinant of the whitened elements scaled to unit
  length (:func:`projective_degeneracy`, defined for elements at infinity too) over ``R^p``, ``R``
  the whitened distance of the farthest *finite* element from the centre, at least 1 (the sampler's
  spread, :func:`.sampler.score`);
* ``compact``: minus the radius of the smallest circle holding the revolute joints (serial) or the
  line springs' attachment points (parallel), in the given frame — a prismatic joint or a torsional
  spring occupies no point of its own (one revolute joint: 0);
* ``balanced``: minus the largest ratio of two values *of one type* (values of different types are
  in different units: rad/(N·length) against length/N);
* ``robust``: the smallest leverage ``vᵢ eᵢᵀ M⁻¹ eᵢ`` (:mod:`.objectives`), dimensionless for every type.

The same functions judge a typed synthesis's candidates and rank the designs of different mixes
(:mod:`.mix_choice`).  Elementwise arithmetic and the portable 3×3 algebra: the same bits everywhere.
"""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.frames import Normalization
from compliance_synth.numerics.linalg3 import dot, norm
from compliance_synth.synthesis.objectives import metric

__all__ = ["stack_of_one", "projective_degeneracy", "typed_metric"]


def stack_of_one(n):
    """A single target's normalization (shape ``()``) as a stack of one (``(1,)``), as the
    sampler's functions take it."""
    return Normalization(*(np.asarray(getattr(n, f))[None] for f in n.__dataclass_fields__))


def projective_degeneracy(E_w):
    """The smallest triple determinant ``(...)`` of elements ``(..., m, 3)`` each scaled to unit length.

    A projective measure: unchanged by each element's scale, and finite for elements at infinity.
    """
    unit = E_w / norm(E_w, keepdims=True)
    idx = np.array(list(itertools.combinations(range(E_w.shape[-2]), 3)))
    dets = np.abs(dot(unit[..., idx[:, 0], :], np.cross(unit[..., idx[:, 1], :], unit[..., idx[:, 2], :])))
    return dets.min(-1)


def typed_metric(objective, kind, n, M_w, E_w, v, inf, degeneracy=None, min_spring_length=None):
    """The metric ``(N,)`` of ``N`` typed designs of one target for ``objective`` (larger is better).

    Parameters
    ----------
    objective : {None, "spread", "compact", "balanced", "robust"}
    kind : ElementKind
    n : frames.Normalization
        Of the target (shape ``()``).
    M_w : ndarray, shape (3, 3)
        The whitened target.
    E_w : ndarray, shape (N, m, 3)
        The designs' whitened elements, ``M_w = Σ vᵢ eᵢeᵢᵀ``.
    v : ndarray, shape (N, m)
        Their values (each type in its own unit).
    inf : ndarray of bool, shape (m,)
        Which slots are at infinity (prismatic, torsional).
    degeneracy : ndarray, shape (N,), optional
        :func:`projective_degeneracy` of ``E_w`` when already computed (``spread``).
    min_spring_length : float or None
        Parallel ``compact``: the springs' least length (None: the default, ℓ/4).
    """
    inf = np.asarray(inf, bool)
    if objective in (None, "spread"):
        deg = projective_degeneracy(E_w) if degeneracy is None else degeneracy
        finite_unit = kind.unit(np.where(inf[None, :, None], 1.0, E_w))
        return deg / np.maximum(1.0, np.max(np.where(inf, 0.0, kind.element.reach_p(finite_unit)), -1))
    if objective == "balanced":
        ratios = [v[:, sel].max(-1) / v[:, sel].min(-1) for sel in (~inf, inf) if sel.any()]
        return -np.max(ratios, axis=0)
    trace = np.trace(M_w)
    one = stack_of_one(n)
    if objective == "robust":
        return metric("robust", kind, one, (M_w / trace)[None], E_w[None], (v / trace)[None])[0]
    if objective == "compact":
        fin = ~inf
        if kind.attached or fin.sum() >= 2:
            return metric("compact", kind, one, (M_w / trace)[None], E_w[None][:, :, fin], (v / trace)[None][:, :, fin],
                          min_spring_length=min_spring_length)[0]
        return np.zeros(E_w.shape[0])  # one revolute joint: a point
    raise ValueError(f"unknown objective {objective!r}")
