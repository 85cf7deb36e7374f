"""A choice of element types: ``types`` slots that allow either element (``RP``, ``LT``).

A slot written with both letters (serial ``RP``: a revolute or a prismatic joint; parallel ``LT``: a
line or a torsional spring) leaves its type to the synthesis.  The mixes a spec allows are tried in
order, the fewest elements at infinity first; a mix with ``k`` of them takes the *last* ``k`` free
either-slots at infinity (a fixed component's entry decides its own slot's type).  A mix the rule of
Sec. 2.3 excludes (:func:`compliance_synth.behaviour.mixes.realizes`; e.g. three prismatic joints) is
not drawn.  Each other mix is synthesized as a spec with those types would be — same seed, same
options — and the designs that realize the target are ranked by the objective's metric on the
finished design (:func:`.typed_objectives.typed_metric`, one measure for every mix); a tie (within
:data:`~compliance_synth.tolerances.RELATIVE_TIE` of the best) keeps the earlier mix.  So
``compact`` takes the canonical designs of Sec. 2.3 whenever they are allowed: one revolute joint at
the compliance centre with two prismatic joints (enclosing radius 0).  No mix realized: exit 3 with
each mix's reason.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from compliance_synth.behaviour.mixes import LETTERS, families, mix_text, realizes
from compliance_synth.design.components import AT_INFINITY_TYPES
from compliance_synth.errors import NoMechanismError
from compliance_synth.synthesis.typed_objectives import typed_metric
from compliance_synth.tolerances import RELATIVE_TIE

__all__ = ["allows_choice", "concrete_mixes", "design_score", "choose_mix"]


def allows_choice(types) -> bool:
    """Whether ``types`` has a slot that allows either type."""
    return types is not None and any(len(t) > 1 for t in types)


def concrete_mixes(kind, types, fixed=None):
    """The concrete ``types`` a spec's ``types`` allows, in the order they are tried.

    Parameters
    ----------
    kind : ElementKind
    types : tuple of str
        One or two letters a slot.
    fixed : dict, optional
        The options' fixed entries by name (a ``{type: prismatic, …}`` entry makes its slot ``P``,
        any other entry its slot's finite letter).

    Returns
    -------
    list of tuple of str
        One letter a slot; the fewest at infinity first, the later either-slots at infinity first.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> concrete_mixes(SERIAL, ("R", "RP", "PR"))
    [('R', 'R', 'R'), ('R', 'R', 'P'), ('R', 'P', 'P')]
    """
    finite, letter = LETTERS[kind.mechanism]
    names = kind.names_of(len(types))
    fixed = fixed or {}
    resolved = []
    for name, t in zip(names, types):
        if len(t) > 1 and name in fixed:
            entry = fixed[name]
            t = letter if isinstance(entry, dict) and entry.get("type") == "prismatic" else finite
        resolved.append(t)
    either = [i for i, t in enumerate(resolved) if len(t) > 1]
    mixes = []
    for k in range(len(either) + 1):
        mix = list(resolved)
        for j, i in enumerate(either):
            mix[i] = letter if j >= len(either) - k else finite
        mixes.append(tuple(mix))
    return mixes


def design_score(result, objective, min_spring_length=None) -> float:
    """The objective's metric of a finished design of rank 3 (:func:`.typed_objectives.typed_metric`):
    its elements whitened again from the given frame, each type's values as they are."""
    kind, n = result.kind, result.normalization
    A = kind.element_map(n)
    E_w = np.einsum("ij,nj->ni", A, np.asarray(result.elements, float))
    inf = np.array([t in AT_INFINITY_TYPES for t in (result.types or ("",) * len(result.values))])
    return float(typed_metric(objective, kind, n, np.asarray(result.whitened[0], float), E_w[None],
                              np.asarray(result.values, float)[None], inf, min_spring_length=min_spring_length)[0])


def choose_mix(synthesize, kind, M, options, fixed=None, fixed_points=None):
    """The best design over the mixes ``options.types`` allows (see the module).

    Parameters
    ----------
    synthesize : callable
        :func:`compliance_synth.synthesis.core.synthesize` (called once per mix).
    kind, M, options, fixed, fixed_points
        As :func:`~compliance_synth.synthesis.core.synthesize`; ``options.types`` has an either-slot.

    Returns
    -------
    Synthesis
        The chosen mix's design, with ``options`` (the spec's ``types``) as its options.

    Raises
    ------
    NoMechanismError
        No mix realized the target: each mix tried and why.
    """
    finite, letter = LETTERS[kind.mechanism]
    designs, reasons = [], []
    for mix in concrete_mixes(kind, options.types, options.fixed):
        f, k = mix.count(finite), mix.count(letter)
        if not realizes(families(kind.mechanism, 3), f, k):
            reasons.append(f"{mix_text(kind.mechanism, f, k)} cannot (Sec. 2.3)")
            continue
        try:
            designs.append(synthesize(kind, M, dataclasses.replace(options, types=mix), fixed, fixed_points))
        except NoMechanismError as exc:
            reasons.append(f"{mix_text(kind.mechanism, f, k)}: {exc}")
    if not designs:
        raise NoMechanismError("no admissible mechanism of any mix types allows: " + "; ".join(reasons))
    scores = np.array([design_score(r, options.objective, options.min_spring_length) for r in designs])
    scores = np.where(np.isfinite(scores), scores, -np.inf)
    top = scores.max()
    # the earliest mix within a relative tie of the best (three components: every mix's leverages are 1)
    best = int(np.argmax(scores >= top - RELATIVE_TIE * abs(top))) if np.isfinite(top) else 0
    return dataclasses.replace(designs[best], options=options)
