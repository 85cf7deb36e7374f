"""The wording of a diagnosis: why a mechanism does not realize its target, one line per reason,
in the language of Propositions 1–4 and Section 4.4."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.propositions import geometric_condition
from compliance_synth.tolerances import LOW_LEVERAGE, SCALE_FLOOR

__all__ = ["Findings", "diagnose", "finer_than_tau", "equality_text", "suspect_line"]


@dataclass(frozen=True)
class Findings:
    """What :func:`verification.verify` found, as the diagnosis needs it.

    Attributes
    ----------
    kind : duality.ElementKind
    names : list of str (n)
    M : ndarray (3, 3)
        The target in the mechanism's own form.
    E : ndarray (n, 3)
        The elements as written.
    v, computed : ndarray (n,)
        The values judged (the file's or the computed ones) and those the geometry implies.
    v_unit, computed_unit, col : ndarray (n,)
        The same on the norm-1 whitened elements, and ``|L⁻¹ ê_i|²``.
    given : bool
        The values come from the file.
    eps, tau : float
        ε and the tolerance it is judged by.
    equality : EqualityCheck
        The equality block (τ applied).
    determined : bool
    rank : int
    degeneracies : list of Degeneracy
    attachments : list of AttachmentCheck
    holds : bool
        The centre lies in the Section 4.4 region, described by ``region``.
    region : str
    lev : ndarray (n,)
        The leverages.
    """

    kind: object
    names: list
    M: np.ndarray
    E: np.ndarray
    v: np.ndarray
    computed: np.ndarray
    v_unit: np.ndarray
    computed_unit: np.ndarray
    col: np.ndarray
    given: bool
    eps: float
    tau: float
    equality: object
    determined: bool
    rank: int
    degeneracies: list
    attachments: list
    holds: bool
    region: str
    lev: np.ndarray


def finer_than_tau(eps, tau, own_tau):
    """The one-line diagnosis when ``--tol`` asks for more than the file's numbers can show.

    Parameters
    ----------
    eps : float
        ε, at most ``own_tau``.
    tau : float
        The ``--tol`` asked for, below ``own_tau``.
    own_tau : float
        τ of the file's own floats (:func:`accuracy.tolerance`).

    Returns
    -------
    list of str
        One line.

    Examples
    --------
    >>> finer_than_tau(2e-10, 1e-10, 1e-9)[0][:44]
    'ε = 2.000e-10 exceeds --tol 1.000e-10, which'
    """
    return [f"ε = {eps:.3e} exceeds --tol {tau:.3e}, which is finer than τ = {own_tau:.3e}, the "
            "finest this file's own floats can be judged (the rounding of the target's entries "
            "alone changes the behaviour by about u·γ): within τ the mechanism realizes its target"]


def diagnose(f):
    """Every reason the mechanism fails, one line each.

    Parameters
    ----------
    f : Findings

    Returns
    -------
    list of str
    """
    out = []
    if f.eps > f.tau:
        out.append(f"realization error ε = {f.eps:.3e} exceeds the tolerance τ = {f.tau:.3e}")
    out += [d.text for d in f.degeneracies]
    out += _value_lines(f)
    out += _sign_lines(f)
    if f.determined and not f.degeneracies and len(f.v) == 5:  # Props. 3/4: five, none coincident/collinear/concurrent
        for pair in ((0, 1), (2, 3)):
            holds_pair, text = geometric_condition(f.kind.mechanism, f.M, f.E, pair, f.names)
            if not holds_pair:
                out.append(text)
    out += _attachment_lines(f.attachments)
    if not f.holds:
        out.append(f"the {f.kind.form} centre is not {f.region} (Section 4.4)")
    out += _leverage_lines(f)
    return out


def _value_lines(f):
    """Why the values fail: not determined, the equality, or the file's values off the geometry's."""
    kind = f.kind
    words = kind.value_plural
    eq = f.equality
    if not f.determined:
        n = len(f.v)
        why = " (Eq. 25/26 pairings are 0/0)" if n == 5 else ""
        count = {5: "five"}.get(n, str(n))
        out = [f"the values are not determined: the {count} terms v_i e_i e_iᵀ of Eq. {kind.sum_eq} "
               f"span only {f.rank} of the 6 dimensions of symmetric matrices{why}"]
        if n > 6 and f.rank == 6:
            out = [f"the values are not unique: {n} terms of Eq. {kind.sum_eq} in 6 dimensions; "
                   "the least-squares non-negative values (Lawson-Hanson) are taken"]
        if eq.error is not None and eq.error > f.tau:
            out.append(f"no {words} at this configuration realize the target: the closest (least squares) "
                       f"give ε = {eq.error:.3e} > τ")
        return out
    if not eq.holds:
        return [equality_text(f.kind, f.names, eq, f.tau)]
    if f.given and f.eps > f.tau:
        return _moved_lines(f)
    if f.eps > f.tau:
        return [f"the equality of Eq. {kind.equality_eq} holds within τ (the smallest ε any "
                f"{words} reach is {eq.error:.3e}), but the {words} computed give ε = {f.eps:.3e}"]
    return []


def _moved_lines(f):
    """The file's values that differ from the geometry's, with the ε each difference alone gives:
    ``|Δv̂_i| |L⁻¹ê_i|²``."""
    with np.errstate(all="ignore"):
        moved = np.abs(f.v_unit - f.computed_unit) * f.col
        rel = np.abs(f.v - f.computed) / np.maximum(np.abs(f.computed), SCALE_FLOOR)
    moved = np.nan_to_num(moved, nan=np.inf)
    picked = [i for i in np.argsort(-moved) if moved[i] > 0.1 * f.tau] or [int(np.argmax(moved))]
    return [f"{f.names[i]}: {f.kind.value_name} {f.v[i]:.10g} differs from the value the geometry implies "
            f"({f.computed[i]:.10g}, relative {rel[i]:.2e}; this difference alone gives "
            f"ε ≈ {moved[i]:.2e})" for i in picked]


def _sign_lines(f):
    """Eq. 21/24: negative values (violations) and zero values (allowed, said when ε fails)."""
    ineq_eq = f.kind.sign_eq
    out = []
    for i in range(len(f.v)):
        if f.v[i] < 0:
            out.append(f"{f.names[i]} = {f.v[i]:.6g} < 0: Eq. {ineq_eq} violated (a negative {f.kind.value_name} "
                       f"is not passive; Proposition {f.kind.sign_prop})")
        elif f.v[i] == 0 and f.eps > f.tau:
            out.append(f"{f.names[i]} = 0: {f.kind.zero_phrase} (allowed; "
                       f"Eq. {ineq_eq} holds with equality)")
    return out


def _attachment_lines(attachments):
    """Springs whose attachments lie off their axis or coincide."""
    out = []
    for a in attachments:
        if a.holds:
            continue
        bad = [m for m, d in enumerate(a.distances) if not d <= a.tolerance]
        for m in bad:
            x, y = a.attachments[m]
            out.append(f"{a.spring}: attachment {m + 1} ({x:.10g}, {y:.10g}) lies {a.distances[m]:.3e} ℓ "
                       f"off the axis (tolerance {a.tolerance:.0e} ℓ): a spring mounted there acts along "
                       f"the line through its attachments, not along the axis verified")
        if not bad:
            out.append(f"{a.spring}: its two attachments coincide ({a.separation:.3e} ℓ apart): "
                       f"the spring has no line of action")
    return out


def _leverage_lines(f):
    small = [i for i in range(len(f.v)) if f.v[i] > 0 and f.lev[i] < LOW_LEVERAGE]
    if not small:
        return []
    return [f"low-leverage components (leverage < {LOW_LEVERAGE:.0e}: a change there hardly moves ε): "
            + ", ".join(f"{f.names[i]} {f.lev[i]:.2e}" for i in small)]


def equality_text(kind, names, equality, tau):
    """Proposition 3 (i) / 4 (i) (Fig. 5 / Fig. 7) for the pairings the equality used.

    Parameters
    ----------
    kind : duality.ElementKind
    names : list of str (5)
    equality : dict
        The equality block (τ applied), failing.
    tau : float

    Returns
    -------
    str
    """
    words = kind.value_plural
    if equality.lhs is None:  # no usable pairing pair: only ε_min is known
        return (f"the equality condition fails (Proposition {kind.geometric_prop} (i)): no {words} at this "
                f"configuration realize the target; the closest any values come is ε = {equality.error:.3e} > τ")
    r = equality.element[1:]
    (a1, a2), (b1, b2) = equality.pairings
    co, el, m = kind.co_element.symbol, kind.element.symbol, kind.matrix_symbol
    prop, fig, eqn = f"Proposition {kind.geometric_prop} (i)", kind.equality_fig, kind.equality_eq
    fa, fb = f"{co}{a1[1]}{a1[3]}", f"{co}{a2[1]}{a2[3]}"
    ga, gb = f"{co}{b1[1]}{b1[3]}", f"{co}{b2[1]}{b2[3]}"
    e = f"{el}{r}"
    what = kind.carriers
    return (f"the equality condition fails ({prop}, {fig}: the distance ratios differ): Eq. {eqn} for "
            f"{equality.element}, {fa}ᵀ{m}{fb}/(({fa}ᵀ{e})({fb}ᵀ{e})) = {equality.lhs:.10g} but "
            f"{ga}ᵀ{m}{gb}/(({ga}ᵀ{e})({gb}ᵀ{e})) = {equality.rhs:.10g} (relative difference "
            f"{equality.relative_difference:.2e}, ε ≤ τ allows {equality.tolerance:.2e}): no {words} "
            f"on these {what} realize {m}; the closest any values come is ε = {equality.error:.3e} > τ")


def displacement_text(dx, dy):
    """A displacement ``(dx, dy)`` with common decimals, three significant digits on the larger."""
    m = max(abs(dx), abs(dy))
    if m == 0:
        return "(0, 0)"
    exponent = int(f"{m:.2e}".split("e")[1])
    if not -4 <= exponent <= 5:
        return f"({dx:.2e}, {dy:.2e})"
    dec = max(0, 2 - exponent)
    return "(" + ", ".join(f"{(round(c, dec) + 0.0):.{dec}f}" for c in (dx, dy)) + ")"


def suspect_line(kind, suspect, ell, tau, units=None):
    """The diagnosis line naming the top suspect, distances in the file's units first, in ℓ in brackets.

    Parameters
    ----------
    kind : duality.ElementKind
    suspect : dict
        The first entry of :func:`.suspects.suspects` (``name``, ``kind``, ``displacement``,
        ``distance_ell``, ``rotation``, ``epsilon_after``; a value's ``realizing`` and
        ``relative_change``).
    ell : float
        The target's ℓ, stated in the line.
    tau : float
        The tolerance: whether undoing the move leaves ε ≤ τ decides the wording.
    units : dict, optional
        ``{"length": ..., "force": ...}`` of the file; None: numbers without units.

    Returns
    -------
    str
        One sentence: what appears moved or changed and whether undoing it realizes the target
        (with the ``csynth verify --refit`` that writes it).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> s = {"name": "J3", "kind": "position", "displacement": [1.0, 0.0], "distance": 1.0,
    ...      "distance_ell": 0.05, "epsilon_after": 1e-16}
    >>> suspect_line(SERIAL, s, 20.0, 1e-9, {"length": "mm", "force": "N"})[:77]
    'J3 appears moved by (1.00, 0.00) mm [0.05 ℓ; ℓ = 20 mm] from a realizing posi'
    >>> suspect_line(SERIAL, dict(s, epsilon_after=1e-3), 20.0, 1e-9).startswith("no single component")
    True
    """
    length = f" {units['length']}" if units else ""
    name, eps = suspect["name"], suspect["epsilon_after"]
    if suspect["kind"] == "value":
        value_unit = ""
        if units:
            value_unit = " " + kind.value_unit(units["force"], units["length"])
        rel = suspect.get("relative_change")
        what = (f"{name}'s {kind.value_name} appears changed by {suspect['displacement']:+.4g}{value_unit}"
                + (f" (relative {rel:.2e})" if rel is not None else "")
                + f" from a realizing value ({suspect['realizing']:.10g})")
    else:
        dx, dy = suspect["displacement"]
        where = f"[{suspect['distance_ell']:.3g} ℓ; ℓ = {ell:.4g}{length}]"
        if suspect["kind"] == "position":
            what = f"{name} appears moved by {displacement_text(dx, dy)}{length} {where} from a realizing position"
        else:
            what = (f"{name}'s axis appears shifted by {displacement_text(dx, dy)}{length} {where} at its written point "
                    f"and turned by {suspect['rotation']:.3g}° from a realizing axis")
    how = "the values" if suspect["kind"] != "value" else "the other values"
    if eps <= tau:
        return (f"{what}: undone, with {how} as written, ε = {eps:.1e} ≤ τ "
                f"(csynth verify --refit {name if suspect['kind'] != 'value' else 'values'} writes it)")
    return (f"no single component or value explains the error: the closest, {what}, leaves ε = {eps:.2e} > τ "
            f"when undone")
