"""Explicit construction choices (``construction:`` in a spec), completed by the sampler.

Role names are the paper's.  Serial (Secs. 5.1, 5.3): lines ``l12``, ``l34``, ``l23`` as
``{point, direction}``, ``l14`` as ``{direction}`` (it passes through P), point ``J5``.
Parallel (Sec. 5.2): points ``T12``, ``T34``, ``T23``, line ``l5``, and ``T14`` as ``{x: a}``
or ``{y: b}`` (where l_t meets that vertical / horizontal line) or ``[x, y]`` (on l_t).
Fixed components must then be J1/J5 (S1/S5): J5 (S5) *is* the element e5, and l12 passes
through J1 (T12 lies on S1), which also fixes l14 = J1 P (T14 = S1 ∩ l_t) (Sec. 5.3).
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import LINES, PARALLEL, POINTS, SERIAL, ElementKind
from compliance_synth.behaviour.propositions import geometric_condition
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.geometry.screws import twist_at_infinity, twist_from_point, wrench_from_line
from compliance_synth.numerics.linalg3 import dot, matvec, norm
from compliance_synth.synthesis import sampler
from compliance_synth.tolerances import CLOSURE_RESIDUAL, DEGENERACY_MIN, INCIDENCE_TOL

__all__ = ["complete_construction", "role_vectors"]

# role -> its slot in construct(), per kind
_SLOTS = {
    SERIAL: {"l12": "f12", "l34": "f34", "l23": "f23", "l14": "h", "J5": "e5"},
    PARALLEL: {"T12": "f12", "T34": "f34", "T23": "f23", "T14": "h", "l5": "e5"},
}
_ROLE = {kind: {slot: role for role, slot in table.items()} for kind, table in _SLOTS.items()}  # slot -> role
# Candidates drawn to complete a partial construction (in rounds, until one is admissible).
COMPLETION_ROUNDS = (512, 8192)


def _line(value, field):
    if not isinstance(value, dict) or set(value) != {"point", "direction"}:
        raise SpecError("expected {point: [x, y], direction: [dx, dy]}", field)
    d = np.asarray(value["direction"], float)
    if not np.any(d != 0):
        raise SpecError("direction must be a non-zero vector", field + ".direction")
    return wrench_from_line(value["point"], d)


def _point(value, field):
    p = np.asarray(value, float)
    if p.shape != (2,):
        raise SpecError("expected a point [x, y]", field)
    return twist_from_point(p)


def _l14(value, field):
    """Serial ``l14`` (it passes through P): its direction, as the point at infinity ``("h", t)``."""
    if not isinstance(value, dict) or set(value) != {"direction"}:
        raise SpecError("expected {direction: [dx, dy]} (l14 passes through P)", field)
    d = np.asarray(value["direction"], float)
    if not np.any(d != 0):
        raise SpecError("direction must be a non-zero vector", field + ".direction")
    return "h", twist_at_infinity(d)


def _t14(value, field):
    """Parallel ``T14``: ``{x: a}`` / ``{y: b}`` (the line l_t meets, ``("h", w)``) or a point on
    l_t (``("f14", t)``)."""
    if isinstance(value, dict) and set(value) == {"x"}:
        return "h", np.array([0.0, 1.0, float(value["x"])])  # the line x = a
    if isinstance(value, dict) and set(value) == {"y"}:
        return "h", np.array([1.0, 0.0, -float(value["y"])])  # the line y = b
    return "f14", _point(value, field)


def _direction(t):
    """A point at infinity (serial l14's direction) scaled to norm 1: the unit-point scaling would
    void it."""
    return t / norm(t)


_READ = {POINTS: _point, LINES: _line}  # a choice of a point or a line, by its geometry
# The choice of slot "h": how it is read, and how it is scaled in the whitened frame.
_FOURTH = {SERIAL: (_l14, _direction), PARALLEL: (_t14, LINES.unit)}


def role_vectors(kind: ElementKind, construction: dict):
    """Raw-frame vectors of the user's choices.

    Parameters
    ----------
    kind : duality.ElementKind
    construction : dict
        Role name (serial ``l12``, ``l34``, ``l23``, ``l14``, ``J5``; parallel ``T12``, ``T34``,
        ``T23``, ``l5``, ``T14``) -> the choice as the spec writes it (module docstring).

    Returns
    -------
    dict of str to ndarray, shape (3,)
        Slot of :func:`construction.construct` (``f12``, ``f34``, ``f23``, ``h``, ``e5``, or
        ``f14`` for a given T14 point) -> homogeneous vector.

    Raises
    ------
    SpecError
        For an unknown role, or a choice not of its role's form (a zero direction included).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import PARALLEL
    >>> vectors = role_vectors(PARALLEL, {"T14": {"x": 1.0}, "l5": {"point": [0, -0.5], "direction": [1, 0]}})
    >>> {slot: v.tolist() for slot, v in vectors.items()}  # T14 on the line x = 1; l5: y = -0.5
    {'h': [0.0, 1.0, 1.0], 'e5': [1.0, 0.0, 0.5]}
    >>> role_vectors(PARALLEL, {"l12": {"point": [0, 0], "direction": [1, 0]}})
    Traceback (most recent call last):
    ...
    compliance_synth.errors.SpecError: construction.l12: unknown construction choice (expected one of T12, T34, T23, T14, l5)
    """
    table = _SLOTS[kind]
    out = {}
    for role, value in construction.items():
        field = f"construction.{role}"
        if role not in table:
            raise SpecError(f"unknown construction choice (expected one of {', '.join(table)})", field)
        slot = table[role]
        if slot == "h":
            slot, vec = _FOURTH[kind][0](value, field)
            out[slot] = vec
        elif slot == "e5":
            out["e5"] = _READ[kind.element](value, field)
        else:
            out[slot] = _READ[kind.co_element](value, field)
    return out


def _unit(kind, v, co):
    return kind.unit_co(v) if co else kind.unit(v)


def complete_construction(kind, M_w, n, fixed_names, fw, construction, seeds, errors, ranks=None):
    """Whitened elements, construction items per spec, and whether all was given.

    Parameters
    ----------
    kind : duality.ElementKind
    M_w : ndarray, shape (S, 3, 3)
        The targets in their whitened frames.
    n : frames.Normalization
        Of the stack of S targets.
    fixed_names : sequence of str
        J1 and/or J5 (S1 and/or S5) only (Section 5.3).
    fw : ndarray, shape (S, k, 3)
        The fixed elements in the whitened frames.
    construction : dict
        Role name -> the choice as the spec writes it (:func:`role_vectors`).
    seeds : array_like of int, shape (S,)
    errors : list, length S
        Per spec its error so far (None: none); a spec that fails here gets its error.
    ranks : ndarray of int, shape (S,), optional
        Which admissible completion each spec takes, 0 the best-spread (several designs of one
        target share its seed and differ in rank, as in the free synthesis).

    Returns
    -------
    E : ndarray, shape (S, 5, 3)
        The whitened unit elements (NaN for a spec with an error).
    items : list, length S
        The construction items of each spec (dict, or None).
    all_given : bool
        Whether the choices determine the construction (no random completion).

    Raises
    ------
    SpecError
        For the whole stack: a fixed component other than J1/J5 (S1/S5), a choice of l14 (T14)
        with J1 (S1) fixed, or a choice :func:`role_vectors` refuses.  Per spec (into
        ``errors``, not raised): a choice contradicting a fixed component; NoMechanismError when
        no admissible construction is found.
    """
    S = M_w.shape[0]
    ranks = np.zeros(S, dtype=int) if ranks is None else ranks
    roles = (kind.names[0], kind.names[4])
    for nm in fixed_names:
        if nm not in roles:
            raise SpecError(f"with explicit construction choices, fixed components must be "
                            f"{roles[0]}/{roles[1]} (Section 5.3)", f"fixed.{nm}")
    raw = role_vectors(kind, construction)
    first, last = roles
    if first in fixed_names and ("h" in raw or "f14" in raw):
        raise SpecError(f"determined by the fixed {first} (Section 5.3); omit it",
                        f"construction.{_ROLE[kind]['h']}")
    all_given = all(k in raw for k in ("f12", "f34", "f23")) and (
        "e5" in raw or last in fixed_names) and ("h" in raw or "f14" in raw or first in fixed_names)
    E_out = np.full((S, 5, 3), np.nan)
    items_out = [None] * S
    Bco = kind.co_element_map(n)
    Bel = kind.element_map(n)
    for s in range(S):
        if errors[s] is not None:
            continue
        try:
            given, fixed = _mapped_choices(kind, raw, Bco[s], Bel[s], fixed_names, fw[s], first, last)
            E_out[s], items_out[s] = _complete_one(kind, M_w[s], given, fixed, all_given,
                                                   np.random.default_rng(int(seeds[s])), int(ranks[s]))
        except (SpecError, NoMechanismError) as exc:
            errors[s] = exc
    return E_out, items_out, all_given


def _mapped_choices(kind, raw, Bco, Bel, fixed_names, fw, first, last):
    """The user's choices and the fixed elements in the whitened frame of one spec, checked against
    each other (Sec. 5.3: l12 through the fixed J1, J5 equal to the fixed one)."""
    given = {}
    for slot, vec in raw.items():
        co = slot in ("f12", "f34", "f23", "f14")
        mapped = matvec(Bco if co else Bel, vec)
        given[slot] = _FOURTH[kind][1](mapped) if slot == "h" else _unit(kind, mapped, co)
    fixed = {("e1" if nm == first else "e5"): vec for nm, vec in zip(fixed_names, fw)}
    if "e5" in fixed:
        if "e5" in given:
            a, b = given["e5"], fixed["e5"]
            if min(norm(a - b), norm(a + b)) > INCIDENCE_TOL:
                raise SpecError(f"contradicts the fixed {last}", f"construction.{_ROLE[kind]['e5']}")
        given["e5"] = fixed["e5"]
    if "e1" in fixed and "f12" in given:
        if abs(dot(given["f12"], fixed["e1"])) > INCIDENCE_TOL:
            raise SpecError(f"{kind.co_element.not_incident} the fixed {first} (Section 5.3)",
                            f"construction.{_ROLE[kind]['f12']}")
    return given, fixed


def _complete_one(kind, M_w, given, fixed, all_given, rng, rank):
    """The construction of one spec completed with random draws for what the user left open: the
    whitened unit elements ``(5, 3)`` and the construction items of the pick of rank ``rank``."""
    singular = nonpositive = 0  # why the draws failed, for the message
    for count in ((1,) if all_given else COMPLETION_ROUNDS):
        E, v, items, res = sampler.completion_candidates(kind, M_w, given, fixed, rng, count)
        if "f14" in given:
            off = np.abs(np.einsum("ni,ni->n", kind.unit(items["p"]), kind.unit_co(items["f14"])))
            if all_given and not off[0] <= INCIDENCE_TOL:
                raise NoMechanismError("does not lie on l_t (Eq. 66): the equality condition "
                                       "(Eq. 65) fails", "construction.T14")
        admissible = np.all(v > 0, axis=-1) & (res < CLOSURE_RESIDUAL)
        closed = np.all(np.isfinite(v), axis=-1) & (res < CLOSURE_RESIDUAL)
        singular += int(np.sum(~closed))
        nonpositive += int(np.sum(closed & ~admissible))
        if all_given:
            if not admissible[0]:
                raise NoMechanismError(_inadmissible(kind, v[0], res[0], M_w, E[0]), "construction")
            pick = 0
        else:
            free_mask = np.array([i not in (0 if "e1" in fixed else -1, 4 if "e5" in fixed else -1)
                                  for i in range(5)])
            sc, deg = sampler.score(kind, kind.unit(E), free_mask)
            sc = np.where(admissible & (deg >= DEGENERACY_MIN), sc, -np.inf)
            order = np.argsort(-sc, kind="stable")
            pick = int(order[min(rank, count - 1)])
            if not np.isfinite(sc[pick]):
                continue
        return kind.unit(E[pick]), {key: val[pick] for key, val in items.items()}
    raise NoMechanismError(_no_completion(kind, singular, nonpositive, sum(COMPLETION_ROUNDS))
                           + (f" (design {rank + 1})" if rank else ""), "construction")


def _no_completion(kind, singular, nonpositive, draws):
    """Why no random completion of the user's choices was admissible, in the paper's terms."""
    prop = f"Proposition {kind.sign_prop} (Eq. {kind.sign_eq})"
    parts = []
    if singular:
        parts.append(f"{singular} singular (the given choices leave the construction of Secs. 5.1–5.3 "
                     "no proper intersection: coincident, parallel or concurrent elements)")
    if nonpositive:
        parts.append(f"{nonpositive} with a {kind.value_name} ≤ 0 (condition (ii) of {prop} fails)")
    rest = draws - singular - nonpositive
    if rest:
        parts.append(f"{rest} degenerate (a triple of {kind.degenerate_triple})")
    return (f"no admissible completion of the given construction choices in {draws} draws: "
            + "; ".join(parts))


def _inadmissible(kind, v, res, M_w, E):
    """Name the failed condition; the geometric reading (Props. 3/4) is affine invariant, so it is
    evaluated in the whitened frame."""

    if not np.all(np.isfinite(v)) or not res < CLOSURE_RESIDUAL:
        return ("inadmissible: the chosen lines and points give a singular construction "
                "(coincident or parallel choices)")
    prop = f"Proposition {kind.sign_prop} (Eq. {kind.sign_eq})"
    bad = ", ".join(f"{kind.names[i]}: {kind.value_name} {v[i]:.4g}" for i in range(5) if not v[i] > 0)
    why = []
    for pair in ((0, 1), (2, 3)):
        holds, text = geometric_condition(kind.mechanism, M_w, E, pair)
        if not holds:
            why.append(text)
    return f"inadmissible: {bad} not positive; condition (ii) of {prop} fails" + (
        ": " + "; ".join(why) if why else "")
