"""Synthesis of a 6×6 target: the seeded sampler over the realizations of docs/definitions.md,
"Synthesis of spatial behaviours (the sampler)" (after O1–O4).

On a side ``M = F Fᵀ`` (6 × r; ``P = FᵀQF``) a realization by n elements is an r × n matrix
``W`` with ``W Wᵀ = I`` whose columns give the elements ``xᵢ = F uᵢ`` (``M = Σ xᵢxᵢᵀ``): a column
with ``uᵢᵀPuᵢ = 0`` is a line (O1), one in the null space of F's line part (f = 0, ω = 0) a
torsional spring or prismatic joint, and O3's screw columns (``lines.screw_columns``) screw springs
or helical joints.  The sampler fixes the screw and at-infinity columns, draws the line columns as
seeded random tight frames on the rest (the first m rows of a product of Householder reflections of
seeded normals) and makes their Q-diagonal zero by :func:`lines.zero_diagonals` (Givens rotations
in the column space), keeps the admissible candidates (degeneracy ≥ 1e-3, reach ≤ Λ, no line
column at infinity) and ranks them by the objective.  Elementwise arithmetic, square roots and the
portable Jacobi methods only: the same bits on every CPU.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from math import comb

import numpy as np

from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.numerics.jacobi import svd_jacobi
from compliance_synth.numerics.linalgn import congruence_n, matmul_n, sym_norm_n, transpose
from compliance_synth.spatial.classify import Classification, classify_side, q_matrix, sides
from compliance_synth.spatial.lines import (column_element, length_scale, axis_reach, matrix_of, screw_columns,
                                            subset_degeneracy, zero_diagonals)
from compliance_synth.spatial.screws6 import cross
from compliance_synth.spatial.target6 import Target6
from compliance_synth.tolerances import DEGENERACY_MIN, REACH_LIMIT, SPATIAL_AT_INFINITY

__all__ = ["Design6", "Synthesis6", "synthesize6", "LETTERS6", "COMPONENTS6", "DEFAULT_COMPONENTS6",
           "DEFAULT_SAMPLES6", "MAX_SAMPLES6", "OBJECTIVES6", "random_orthogonal", "screw_certificate"]

# the letters of ``types`` per side: line, at infinity, screw (definitions' table)
LETTERS6 = {"parallel": {"L": "line", "T": "torsional", "S": "screw"},
            "serial": {"R": "revolute", "P": "prismatic", "H": "helical"}}
# from the rank to 12 components (the degeneracy's subsets: at most C(12, 6) = 924); six by default
COMPONENTS6 = range(1, 13)
DEFAULT_COMPONENTS6 = 6
# candidates drawn (``samples:``) by default and at most, for a 6×6 spec
DEFAULT_SAMPLES6 = 64
MAX_SAMPLES6 = 4096
OBJECTIVES6 = ("spread", "compact")
# rounds of ``samples`` candidates drawn while none is admissible (as the planar sampler's nine)
_ROUNDS = 9
# subsets × candidates evaluated at once (the temporary arrays of the degeneracy stay small)
_CHUNK_SUBSETS = 1 << 15


@dataclass(frozen=True)
class Design6:
    """One realization: ``elements`` (lines.Element6, slot order), its ``degeneracy`` (by elimination:
    ``lines.subset_degeneracy``; the verifier's by the definition agrees to rounding), its largest
    ``reach`` (None without a centre), ``score`` (larger is better) and ``epsilon`` (in floats)."""

    elements: tuple
    degeneracy: float
    reach: float | None
    score: float
    epsilon: float


@dataclass(frozen=True)
class Synthesis6:
    """The sampler's result: ``designs`` (best first), the ``candidates`` drawn and how many were
    ``admissible``, the screw columns used (``screws``) and the side's classification."""

    kind: str
    designs: tuple
    candidates: int
    admissible: int
    screws: int
    verdict: Classification


def _sum_squares(v):
    """``Σ vₖ²`` over the last axis, in increasing k."""
    total = v[..., 0] * v[..., 0]
    for k in range(1, v.shape[-1]):
        total = total + v[..., k] * v[..., k]
    return total


def random_orthogonal(rng, count, n):
    """``count`` seeded random orthogonal n×n matrices: products of n Householder reflections
    ``I − 2vvᵀ/vᵀv`` of standard normal v (elementwise: the same bits on every CPU)."""
    V = rng.standard_normal((count, n, n))
    O = np.array(np.broadcast_to(np.eye(n), (count, n, n)))
    for k in range(n):
        v = V[:, k, :]
        Ov = matmul_n(O, v[:, :, None])[:, :, 0]
        O = O - (2.0 / _sum_squares(v))[:, None, None] * (Ov[:, :, None] * v[:, None, :])
    return O


def screw_certificate(verdict: Classification, allowed: int, noun: str) -> str:
    """The exit-3 words when ``allowed`` screw elements are fewer than j* (O2, O3)."""
    need = verdict.screws_needed
    many = "" if need == 1 else "s"
    head = f"needs {need} {noun}{many} (j*, O3), types allows {allowed}"
    line = "line-spring" if verdict.kind == "parallel" else "revolute-joint"
    nearest = "; ".join(", ".join(f"{v:.6g}" for v in row) for row in verdict.nearest)
    return (f"{head}: no {line} {'stiffness' if verdict.kind == 'parallel' else 'compliance'} comes closer than "
            f"ε = |ρ| = {verdict.epsilon_min:.1e} (O2); the nearest is [{nearest}]")


def _letters(types, kind, n):
    letters = LETTERS6[kind]
    if types is None:
        return None
    if len(types) != n:
        raise SpecError(f"{len(types)} letters for {n} components (components defaults to the number of letters)",
                        "types")
    for i, t in enumerate(types):
        if t not in letters:
            words = " or ".join(f"{k} ({v})" for k, v in letters.items())
            raise SpecError(f"expected {words} for a {kind} mechanism, got {t!r}", f"types[{i}]")
    return list(types)


def synthesize6(target: Target6, kind: str, components: int = DEFAULT_COMPONENTS6, types=None,
                objective: str | None = None, seed: int = 0, samples: int | None = None,
                designs: int = 1) -> Synthesis6:
    """The best ``designs`` realizations of a 6×6 target by ``components`` elements (module docstring).

    Parameters
    ----------
    target : Target6
    kind : "parallel" (springs, the stiffness) or "serial" (joints, the compliance)
    components : int
        From the rank to 12.
    types : sequence of str or None
        One letter a slot (:data:`LETTERS6`); None: line elements, and O3's j* screw elements where
        line elements do not realize the target.
    objective : "spread" (default) or "compact"
        spread: the degeneracy over max(1, largest reach)²; compact: the smallest largest reach.
    seed : int
    samples : int or None
        Candidates per round (default :data:`DEFAULT_SAMPLES6`, at most :data:`MAX_SAMPLES6`); further
        rounds, up to nine, only while none is admissible.
    designs : int

    Raises
    ------
    SpecError
        An option out of range or a combination not supported (exit 2).
    NoMechanismError
        The allowed types cannot realize the target (with the certificate), or no candidate is
        admissible (exit 3).
    """
    side = sides(target)[kind]
    form = "stiffness" if kind == "parallel" else "compliance"
    if side is None:
        raise SpecError(f"a target of rank {target.rank} has no {form} (a {kind} mechanism needs it): give the "
                        f"{form} of rank {target.rank}", "rank")
    r = target.rank
    if not (isinstance(components, int) and max(r, 1) <= components <= COMPONENTS6[-1]):
        raise SpecError(f"a 6×6 target of rank {r} takes {r} to {COMPONENTS6[-1]} components, got {components!r}",
                        "components")
    n = components
    objective = objective or "spread"
    if objective not in OBJECTIVES6:
        raise SpecError(f"expected one of {', '.join(OBJECTIVES6)} for a 6×6 spec, got {objective!r}", "objective")
    samples = DEFAULT_SAMPLES6 if samples is None else samples
    if not (isinstance(samples, int) and 1 <= samples <= MAX_SAMPLES6):
        raise SpecError(f"a 6×6 spec draws 1 to {MAX_SAMPLES6} candidates, got {samples!r}", "samples")
    letters = _letters(types, kind, n)
    names = LETTERS6[kind]
    line_letter, far_letter, screw_letter = names
    verdict = classify_side(side, target)
    screw_noun = "screw spring" if kind == "parallel" else "helical joint"
    far_noun = "torsional spring" if kind == "parallel" else "prismatic joint"
    s = letters.count(screw_letter) if letters is not None else (0 if verdict.realizable else verdict.screws_needed)
    t = letters.count(far_letter) if letters is not None else 0
    if not verdict.realizable:
        if not target.positive_definite:
            raise NoMechanismError(f"not realizable by {verdict.line_elements}: ρ = {verdict.rho:.3e} (|ρ| > τ_ρ = "
                                   f"{verdict.rho_tolerance:.1e}), and {verdict.screw_elements} are constructed for "
                                   "positive definite targets only")
        if s < verdict.screws_needed:
            raise NoMechanismError(screw_certificate(verdict, s, screw_noun))
    if s > 3:
        raise SpecError(f"at most 3 {screw_noun}s (j* ≤ 3, O3), {s} given", "types")
    if s and t:
        raise SpecError(f"{screw_noun}s and {far_noun}s together are not yet supported for 6×6 specs", "types")
    if s and not target.positive_definite:
        raise SpecError(f"{screw_noun}s are constructed for positive definite targets only", "types")
    if t and not target.positive_definite:
        raise SpecError(f"{far_noun}s are not yet supported for a 6×6 target of a declared rank", "types")
    if t > 3:
        raise SpecError(f"at most 3 {far_noun}s (their screws span three dimensions), {t} given", "types")
    if s and n > r:
        raise SpecError(f"{screw_noun}s with more than {r} components are not yet supported (O3's screw columns "
                        f"leave {r - s} dimensions to {n - s} line elements: degenerate)", "components")
    if t and r < n < r + t:
        raise NoMechanismError(f"{t} {far_noun}(s) among {n}: the {n - t} line elements would carry the "
                               f"{r - t}-dimensional rest, degenerate; give {r} or at least {r + t} components")
    F, P = side.factor, q_matrix(side.factor)
    scale = length_scale(side.matrix, kind)
    rng = np.random.default_rng(seed)
    fixed_cols = np.zeros((r, 0))
    B = np.eye(r)
    if s:
        fixed_cols, B = screw_columns(P, s)
    null = rest = None
    if t:
        _, _, V = svd_jacobi(F[:3, :] if kind == "parallel" else F[3:, :])
        rest, null = V[:, :3], V[:, 3:]
    nl = n - s - t
    # the slots of each kind of column, in the order of the letters (none: the screws first)
    if letters is None:
        order = list(range(n))
    else:
        order = ([i for i, x in enumerate(letters) if x == screw_letter] + [i for i, x in enumerate(letters) if x == far_letter]
                 + [i for i, x in enumerate(letters) if x == line_letter])
    slot_of = np.argsort(np.array(order), kind="stable")  # column of each slot
    chunk = max(1, min(256, _CHUNK_SUBSETS // comb(n, r)))
    found = []  # (score, index, U, degeneracy)
    drawn = admissible = 0
    budget = samples
    while drawn < budget:
        count = min(chunk, budget - drawn)
        if t and n == r:  # orthonormal at-infinity columns: the lines on their complement
            Ot = random_orthogonal(rng, count, 3)
            far = matmul_n(null[None], Ot)  # (count, r, 3)
            base = np.concatenate([far[:, :, t:], np.broadcast_to(rest, (count,) + rest.shape)], axis=2)
            far = far[:, :, :t]
        elif t:  # at-infinity columns α tₖ (α in [0.3, 0.9)): the lines on (I − Σ α² tₖtₖᵀ)^½, full rank
            far = matmul_n(null[None], random_orthogonal(rng, count, 3))[:, :, :t]
            alpha = 0.3 + 0.6 * rng.random((count, t))
            shrink = 1.0 - np.sqrt(1.0 - alpha * alpha)
            base = np.array(np.broadcast_to(np.eye(r), (count, r, r)))
            for k in range(t):
                base = base - shrink[:, k, None, None] * (far[:, :, k, None] * far[:, None, :, k])
            far = far * alpha[:, None, :]
        else:
            far = np.zeros((count, r, 0))
            base = np.broadcast_to(B, (count,) + B.shape)
        m = base.shape[2]
        Z = random_orthogonal(rng, count, nl)[:, :m, :]
        Pm = congruence_n(transpose(base), P)  # Bᵀ P B, trace zero to rounding
        G, _ = zero_diagonals(congruence_n(transpose(Z), Pm))
        lines = matmul_n(base, matmul_n(Z, G))
        U = np.concatenate([np.broadcast_to(fixed_cols, (count,) + fixed_cols.shape), far, lines], axis=2)
        U = U[:, :, slot_of]
        score, ok, degeneracy = _judge(target, kind, F, U, scale, slot_kinds(letters, kind, n, s), objective)
        for k in range(count):
            if ok[k]:
                found.append((-float(score[k]), drawn + k, U[k], float(degeneracy[k])))
        admissible += int(ok.sum())
        drawn += count
        if drawn == budget and not found and budget < _ROUNDS * samples:
            budget += samples  # none admissible yet: another round of samples, up to _ROUNDS
    if not found:
        raise NoMechanismError(f"none of the {drawn} candidates drawn ({_ROUNDS} rounds of {samples}) is admissible "
                               f"(degeneracy ≥ {DEGENERACY_MIN:g}, reach ≤ {REACH_LIMIT:g} ℓ₆): raise samples: (at "
                               f"most {MAX_SAMPLES6})")
    found.sort(key=lambda item: (item[0], item[1]))
    kinds = slot_kinds(letters, kind, n, s)
    chosen = []
    for negative, _, Uk, degeneracy in found:
        X = matmul_n(F, Uk)
        elements = tuple(column_element(X[:, c], kind, scale, kinds[c] == "screw", kinds[c] == "far")
                         for c in range(n))
        delta = matrix_of(elements) - side.matrix
        epsilon = float(sym_norm_n(congruence_n(side.factor_pinv, 0.5 * (delta + delta.T))))
        if not epsilon <= target.tau:
            continue
        reach = _largest_reach(target, elements)
        chosen.append(Design6(elements, degeneracy, reach, -negative, epsilon))
        if len(chosen) == designs:
            break
    if not chosen:
        raise NoMechanismError(f"no candidate of the {drawn} drawn realizes it within τ = {target.tau:.1e}")
    return Synthesis6(kind, tuple(chosen), drawn, admissible, s, verdict)


def slot_kinds(letters, kind, n, s):
    """Each slot's column kind: "screw", "far" (at infinity) or "line"."""
    if letters is None:
        return ["screw"] * s + ["line"] * (n - s)
    screw_letter, far_letter = list(LETTERS6[kind])[2], list(LETTERS6[kind])[1]
    return ["screw" if x == screw_letter else "far" if x == far_letter else "line" for x in letters]


def _largest_reach(target, elements):
    reaches = [float(axis_reach(np.asarray(e.point), np.asarray(e.axis), target.centre, target.ell))
               for e in elements if e.point is not None and target.positive_definite]
    return max(reaches) if reaches else None


def _judge(target, kind, F, U, scale, kinds, objective):
    """``(score, admissible)`` of candidates ``U (count, r, n)``: degeneracy ≥ 1e-3, every line and
    screw column finite (not at infinity), every reach ≤ Λ; spread or compact."""
    X = matmul_n(F[None], U)  # (count, 6, n)
    line, moment = (X[:, :3, :], X[:, 3:, :]) if kind == "parallel" else (X[:, 3:, :], X[:, :3, :])
    line, moment = np.swapaxes(line, 1, 2), np.swapaxes(moment, 1, 2)  # (count, n, 3)
    a2, b2 = _sum_squares(line), _sum_squares(moment)
    a, b = np.sqrt(a2), np.sqrt(b2)
    finite = np.array([k != "far" for k in kinds])
    with np.errstate(invalid="ignore", divide="ignore"):
        at_infinity = (a * scale < SPATIAL_AT_INFINITY * b) | (a == 0.0)
        ok = ~np.any(at_infinity & finite[None, :], axis=1)
        degeneracy = subset_degeneracy(np.swapaxes(U, 1, 2), by="elimination")
        ok &= degeneracy >= DEGENERACY_MIN
        if target.positive_definite and finite.any():
            points = cross(line, moment) / a2[..., None]
            axes = line / a[..., None]
            reach = np.where(finite[None, :], axis_reach(points, axes, target.centre, target.ell), 0.0)
            R = np.max(reach, axis=1)
            ok &= R <= REACH_LIMIT
        else:
            R = np.zeros(U.shape[0])
        ok &= np.isfinite(degeneracy) & np.isfinite(R)
        wide = np.maximum(R, 1.0)
        score = degeneracy / (wide * wide) if objective == "spread" else -R
    return np.where(ok, score, -math.inf), ok, degeneracy
