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
column at infinity) and ranks them by the objective.  Fixed line elements (:func:`fixed_values`)
take seeded fractions of their Christoffel bounds, and the free line columns realize the
positive definite, trace-zero remainder on its Cholesky factor.  Elementwise arithmetic, square roots and the
portable Jacobi methods only: the same bits on every CPU.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from math import comb

import numpy as np

from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.numerics.jacobi import svd_jacobi
from compliance_synth.numerics.linalgn import cholesky_n, congruence_n, lower_inverse_n, matmul_n, sym_norm_n, transpose
from compliance_synth.spatial.classify import Classification, classify_side, q_matrix, sides
from compliance_synth.spatial.lines import (Element6, column_arrays, element_at, length_scale, axis_reach, matrix_of,
                                            screw_columns, screws_of, subset_degeneracy, zero_diagonals)
from compliance_synth.spatial.screws6 import cross, unit
from compliance_synth.spatial.target6 import Target6
from compliance_synth.tolerances import DEGENERACY_MIN, REACH_LIMIT, SPATIAL_AT_INFINITY

__all__ = ["is_count", "checked_options", "Design6", "Synthesis6", "synthesize6", "LETTERS6", "COMPONENTS6", "DEFAULT_COMPONENTS6",
           "DEFAULT_SAMPLES6", "MAX_SAMPLES6", "OBJECTIVES6", "random_orthogonal", "householder_product",
           "screw_certificate", "CandidateSpace", "candidate_chunk", "draw_candidates", "candidates",
           "judge_candidates", "slot_kinds", "fixed_values", "fixed_volume", "check_letters", "check_combination"]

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
# each fixed element's value: a seeded fraction in this range, over the number of fixed elements, of
# its Christoffel bound in what the earlier ones leave (as the planar typed synthesis draws it)
FIXED_FRACTION6 = (0.2, 0.8)
# the free slots realize a full-rank remainder: six of them at least
FREE_MIN6 = 6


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


def is_count(x):
    """An integer (a numpy integer too), not a bool: a count of candidates, components, designs."""
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_))


def checked_options(components, r, objective, samples):
    """``(n, objective, samples)`` of a synthesis on a target of rank r, each checked against its
    range (a SpecError naming it); the defaults filled in (spread, :data:`DEFAULT_SAMPLES6`)."""
    if not (isinstance(components, int) and max(r, 1) <= components <= COMPONENTS6[-1]):
        raise SpecError(f"a 6×6 target of rank {r} takes {r} to {COMPONENTS6[-1]} components, got {components!r}",
                        "components")
    objective = objective or "spread"
    if objective not in OBJECTIVES6:
        raise SpecError(f"expected one of {', '.join(OBJECTIVES6)} for a 6×6 spec, got {objective!r}", "objective")
    samples = DEFAULT_SAMPLES6 if samples is None else samples
    if not (is_count(samples) and 1 <= samples <= MAX_SAMPLES6):
        raise SpecError(f"a 6×6 spec draws 1 to {MAX_SAMPLES6} candidates, got {samples!r}", "samples")
    samples = int(samples)
    return components, objective, samples


def _sum_squares(v):
    """``Σ vₖ²`` over the last axis, in increasing k."""
    total = v[..., 0] * v[..., 0]
    for k in range(1, v.shape[-1]):
        total = total + v[..., k] * v[..., k]
    return total


def random_orthogonal(rng, count, n):
    """``count`` seeded random orthogonal n×n matrices: products of n Householder reflections
    ``I − 2vvᵀ/vᵀv`` of standard normal v (elementwise: the same bits on every CPU)."""
    return householder_product(rng.standard_normal((count, n, n)))


def householder_product(V):
    """The orthogonal matrices of :func:`random_orthogonal` from its normals ``V (..., n, n)`` (row k
    the k-th reflection's v); stacks broadcast, each element the same bits alone or in a stack."""
    n = V.shape[-1]
    O = np.array(np.broadcast_to(np.eye(n), V.shape))
    for k in range(n):
        v = V[..., k, :]
        Ov = matmul_n(O, v[..., :, None])[..., :, 0]
        O = O - (2.0 / _sum_squares(v))[..., None, None] * (Ov[..., :, None] * v[..., None, :])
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


def check_letters(types, kind, n):
    """The slots' letters (a list; None without ``types``), each checked for the kind (SpecError)."""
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
                designs: int = 1, fixed=None) -> Synthesis6:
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
    fixed : mapping or None
        Fixed components: slot (0-based) -> ``(point, axis)``, a line spring through ``point`` along
        ``axis`` (parallel) or a revolute joint about it (serial), any non-zero ``axis`` (made unit).
        Their geometry is kept exactly; each value is drawn below its Christoffel bound in what the
        earlier ones leave (:func:`fixed_values`) and the free slots, at least six, realize the
        positive definite, trace-zero remainder.  Not yet: with screw or torsional (helical or
        prismatic) elements, a target that needs screw elements, or a declared rank (exit 2).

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
    n, objective, samples = checked_options(components, r, objective, samples)
    letters = check_letters(types, kind, n)
    names = LETTERS6[kind]
    line_letter, far_letter, screw_letter = names
    verdict = classify_side(side, target)
    screw_noun = "screw spring" if kind == "parallel" else "helical joint"
    far_noun = "torsional spring" if kind == "parallel" else "prismatic joint"
    s = letters.count(screw_letter) if letters is not None else (0 if verdict.realizable else verdict.screws_needed)
    t = letters.count(far_letter) if letters is not None else 0
    fixed = dict(fixed or {})
    E_fix = _fixed_screws(fixed, kind, n, target, verdict, s, t, screw_noun, far_noun) if fixed else None
    if not verdict.realizable:
        if not target.positive_definite:
            raise NoMechanismError(f"not realizable by {verdict.line_elements}: ρ = {verdict.rho:.3e} (|ρ| > τ_ρ = "
                                   f"{verdict.rho_tolerance:.1e}), and {verdict.screw_elements} are constructed for "
                                   "positive definite targets only")
        if s < verdict.screws_needed:
            raise NoMechanismError(screw_certificate(verdict, s, screw_noun))
    check_combination(kind, s, t, n, r, target.positive_definite)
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
    nl = n - s - t - len(fixed)
    # the slots of each kind of column, in the order of the letters (none: the screws first)
    if fixed:  # the fixed slots first, in slot order (line columns only: no screw or at-infinity slots)
        order = sorted(fixed) + [i for i in range(n) if i not in fixed]
    elif letters is None:
        order = list(range(n))
    else:
        order = ([i for i, x in enumerate(letters) if x == screw_letter] + [i for i, x in enumerate(letters) if x == far_letter]
                 + [i for i, x in enumerate(letters) if x == line_letter])
    slot_of = np.argsort(np.array(order), kind="stable")  # column of each slot
    kinds = slot_kinds(letters, kind, n, s)
    chunk = candidate_chunk(n, r)
    found = []  # (score, index, U, degeneracy, fixed values)
    drawn = admissible = 0
    budget = samples
    space = CandidateSpace(kind, n, s, t, slot_of, kinds, objective, target.positive_definite, F[None], P[None],
                           np.array([scale]), fixed_cols[None], B[None], None if null is None else null[None],
                           None if rest is None else rest[None],
                           None if target.centre is None else np.asarray(target.centre)[None],
                           None if target.ell is None else np.array([target.ell]))
    while drawn < budget:
        count = min(chunk, budget - drawn)
        values = None
        if fixed:  # the fixed columns √v e; the free lines on the remainder's factor (I − Σ v e eᵀ = G Gᵀ)
            values, base = fixed_values(E_fix, rng, count)
            far = np.sqrt(values)[:, None, :] * transpose(E_fix)[None]  # (count, r, k): in the place of
            # the at-infinity columns, which fixed components exclude
            draws = {"base": base[None], "far": far[None], "z": rng.standard_normal((count, nl, nl))[None]}
        else:
            draws = {key: value[None] for key, value in draw_candidates(rng, count, n, r, t, nl).items()}
        U, score, ok, degeneracy = candidates(space, draws)
        U, score, ok, degeneracy = U[0], score[0], ok[0], degeneracy[0]
        for k in range(count):
            if ok[k]:
                found.append((-float(score[k]), drawn + k, U[k], float(degeneracy[k]),
                              None if values is None else values[k]))
        admissible += int(ok.sum())
        drawn += count
        if drawn == budget and not found and budget < _ROUNDS * samples:
            budget += samples  # none admissible yet: another round of samples, up to _ROUNDS
    if not found:
        raise NoMechanismError(f"{_not_found(kind, fixed)}none of the {drawn} candidates drawn ({_ROUNDS} rounds of "
                               f"{samples}) is admissible "
                               f"(degeneracy ≥ {DEGENERACY_MIN:g}, reach ≤ {REACH_LIMIT:g} ℓ₆): raise samples: (at "
                               f"most {MAX_SAMPLES6})")
    found.sort(key=lambda item: (item[0], item[1]))
    screw_slots, far_slots = np.array([k == "screw" for k in kinds]), np.array([k == "far" for k in kinds])
    chosen = []
    for negative, _, Uk, degeneracy, values in found:
        arrays = column_arrays(matmul_n(F, Uk), kind, scale, screw_slots, far_slots)
        elements = tuple(element_at(kind, *(a[c] for a in arrays)) for c in range(n))
        if fixed:  # the fixed slots as given (the axis made unit), with their drawn values
            elements = tuple(_fixed_element(fixed[c], kind, float(values[sorted(fixed).index(c)])) if c in fixed
                             else elements[c] for c in range(n))
        delta = matrix_of(elements) - side.matrix
        epsilon = float(sym_norm_n(congruence_n(side.factor_pinv, 0.5 * (delta + delta.T))))
        if not epsilon <= target.tau:
            continue
        reach = _largest_reach(target, elements)
        chosen.append(Design6(elements, degeneracy, reach, -negative, epsilon))
        if len(chosen) == designs:
            break
    if not chosen:
        raise NoMechanismError(f"{_not_found(kind, fixed)}no candidate of the {drawn} drawn realizes it within τ = "
                               f"{target.tau:.1e}")
    return Synthesis6(kind, tuple(chosen), drawn, admissible, s, verdict)


def check_combination(kind, s, t, n, r, positive_definite):
    """The refusals of s screw and t at-infinity slots among n on rank r (a positive definite target
    or not): SpecError, or NoMechanismError for n strictly between r and r + t."""
    screw_noun = "screw spring" if kind == "parallel" else "helical joint"
    far_noun = "torsional spring" if kind == "parallel" else "prismatic joint"
    if s > 3:
        raise SpecError(f"at most 3 {screw_noun}s (j* ≤ 3, O3), {s} given", "types")
    if s and t:
        raise SpecError(f"{screw_noun}s and {far_noun}s together are not yet supported for 6×6 specs", "types")
    if s and not positive_definite:
        raise SpecError(f"{screw_noun}s are constructed for positive definite targets only", "types")
    if t and not positive_definite:
        raise SpecError(f"{far_noun}s are not yet supported for a 6×6 target of a declared rank", "types")
    if t > 3:
        raise SpecError(f"at most 3 {far_noun}s (their screws span three dimensions), {t} given", "types")
    if s and n > r:
        raise SpecError(f"{screw_noun}s with more than {r} components are not yet supported (O3's screw columns "
                        f"leave {r - s} dimensions to {n - s} line elements: degenerate)", "components")
    if t and r < n < r + t:
        raise NoMechanismError(f"{t} {far_noun}(s) among {n}: the {n - t} line elements would carry the "
                               f"{r - t}-dimensional rest, degenerate; give {r} or at least {r + t} components")


def _not_found(kind, fixed, searched=True):
    """The head of exit 3's words with fixed components ("not found", never "impossible")."""
    if not fixed:
        return ""
    names = ", ".join(f"{'S' if kind == 'parallel' else 'J'}{slot + 1}" for slot in sorted(fixed))
    why = " (not impossible: other values of the fixed components are not searched)" if searched else ""
    return f"not found with {names} fixed{why}: "


def _fixed_element(entry, kind, value):
    """The Element6 of a fixed entry ``(point, axis)``: a line spring or revolute joint, axis made unit."""
    point, axis = entry
    a = unit(np.array(axis, float))
    return Element6("line" if kind == "parallel" else "revolute", value, tuple(float(v) for v in a),
                    tuple(float(v) for v in np.array(point, float)))


def _fixed_screws(fixed, kind, n, target, verdict, s, t, screw_noun, far_noun):
    """The fixed elements' whitened screws ``e = F⁺x`` (k × 6, slot order), each entry checked."""
    k = len(fixed)
    for slot in fixed:
        if not (isinstance(slot, int) and 0 <= slot < n):
            raise SpecError(f"no slot {slot!r} among {n} components", "fixed")
    if not target.positive_definite:
        raise SpecError("fixed components are not yet supported for a 6×6 target of a declared rank", "fixed")
    if not verdict.realizable:
        raise SpecError(f"fixed components with a target that needs {screw_noun}s (ρ = {verdict.rho:.3e}, j* = "
                        f"{verdict.screws_needed}, O3) are not yet supported: give them for a target that "
                        f"{verdict.line_elements} realize (|ρ| ≤ τ_ρ)", "fixed")
    if s or t:
        raise SpecError(f"fixed components with {screw_noun}s or {far_noun}s are not yet supported for 6×6 specs "
                        "(fixed components take line elements only)", "fixed")
    if n - k < FREE_MIN6:
        raise SpecError(f"{k} fixed component(s) among {n}: the free slots realize a full-rank remainder, six of "
                        f"them at least: give components: {k + FREE_MIN6} or more", "components")
    side = sides(target)[kind]
    X = screws_of([_fixed_element(fixed[c], kind, 1.0) for c in sorted(fixed)])  # (k, 6) unit screws
    E = transpose(matmul_n(side.factor_pinv, transpose(X)))
    volume = fixed_volume(E)
    if not volume >= DEGENERACY_MIN:
        raise NoMechanismError(f"{_not_found(kind, fixed, False)}the fixed components' whitened unit screws span a volume "
                               f"of {volume:.2g} only, and every six elements that contain them span no more (the "
                               f"degeneracy bar is {DEGENERACY_MIN:g}): choose fixed lines further apart")
    return E


def fixed_volume(E):
    """The k-volume ``√det(ÊÊᵀ)`` of the rows of E made unit (the product of the Gram matrix's
    Cholesky diagonal; 0 when it is singular): every r-subset that contains them has |det| at most
    this, so below the degeneracy bar no candidate is admissible."""
    En = E / np.sqrt(_sum_squares(E))[:, None]
    L = cholesky_n(matmul_n(En, transpose(En)))
    volume = 1.0
    for j in range(L.shape[0]):
        volume *= float(L[j, j])
    return volume if math.isfinite(volume) else 0.0


def fixed_values(E_fix, rng, count):
    """Values of the fixed elements (whitened screws ``E_fix``, ``(k, r)``) for ``count`` candidates,
    and the factor of what they leave.

    One after the other, element ``e`` takes a seeded fraction (:data:`FIXED_FRACTION6` over k) of
    its Christoffel bound ``1/(eᵀR⁻¹e)`` in what the earlier ones left, R (from I): below the bound
    ``R − v eeᵀ`` stays positive definite (``det R · (1 − v eᵀR⁻¹e)``), and for a line element it
    keeps ``tr(P R)`` (``eᵀPe = xᵀQx = 0``).  ``eᵀR⁻¹e = |G⁻¹e|²`` with ``R = G Gᵀ`` (the portable
    Cholesky factor).  Returns ``(count, k)`` values and the ``(count, r, r)`` factor G of the
    remainder."""
    k, r = E_fix.shape
    fractions = rng.uniform(*FIXED_FRACTION6, (count, k)) / k
    R = np.array(np.broadcast_to(np.eye(r), (count, r, r)))
    values = np.empty((count, k))
    for j in range(k):
        y = matmul_n(lower_inverse_n(cholesky_n(R)), np.broadcast_to(E_fix[j][:, None], (count, r, 1)))[:, :, 0]
        values[:, j] = fractions[:, j] / _sum_squares(y)
        R = R - values[:, j, None, None] * (E_fix[j][:, None] * E_fix[j][None, :])
    return values, cholesky_n(R)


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


def candidate_chunk(n, r):
    """Candidates drawn at once for n elements on rank r (the degeneracy's C(n, r) subsets of each
    stay within :data:`_CHUNK_SUBSETS`, at most 256)."""
    return max(1, min(256, _CHUNK_SUBSETS // comb(n, r)))


@dataclass(frozen=True, eq=False)
class CandidateSpace:
    """What the sampler's candidates of a stack of G specs share (:func:`candidates`): the side
    ``kind``, n, the screw and at-infinity counts s and t, the slot order and kinds, the objective,
    whether the targets are positive definite; and per spec (leading axis G) the factor F (6 × r),
    ``P = FᵀQF``, the length scale, the screw columns and their complement B, the at-infinity null
    space and its complement (t > 0), the centre and ℓ₆ (positive definite)."""

    kind: str
    n: int
    s: int
    t: int
    slot_of: np.ndarray
    kinds: list
    objective: str
    positive_definite: bool
    F: np.ndarray
    P: np.ndarray
    scale: np.ndarray
    fixed_cols: np.ndarray
    B: np.ndarray
    null: np.ndarray | None
    rest: np.ndarray | None
    centre: np.ndarray | None
    ell: np.ndarray | None


def draw_candidates(rng, count, n, r, t, nl):
    """One spec's seeded draws for ``count`` candidates (module docstring), in the order the
    sampler has always drawn them: the at-infinity rotation's normals and α's uniforms (t > 0), then
    the line columns' normals (``nl`` line slots)."""
    out = {}
    if t:
        out["far"] = rng.standard_normal((count, 3, 3))
        if n != r:
            out["alpha"] = rng.random((count, t))
    out["z"] = rng.standard_normal((count, nl, nl))
    return out


def candidates(space: CandidateSpace, draws):
    """``(U, score, admissible, degeneracy)`` of the candidates of G specs from their draws
    (:func:`draw_candidates` of each, stacked: leading axes (G, count)); fixed components give
    ``draws["base"]`` and ``draws["far"]`` instead.  Elementwise on the stack: each spec's
    candidates have the same bits alone or among others."""
    z = draws["z"]
    G, count = z.shape[:2]
    r = space.F.shape[-1]
    t = space.t
    if "base" in draws:
        base, far = draws["base"], draws["far"]
    elif t and space.n == r:  # orthonormal at-infinity columns: the lines on their complement
        far = matmul_n(space.null[:, None], householder_product(draws["far"]))  # (G, count, r, 3)
        rest = np.broadcast_to(space.rest[:, None], (G, count) + space.rest.shape[1:])
        base = np.concatenate([far[..., t:], rest], axis=-1)
        far = far[..., :t]
    elif t:  # at-infinity columns α tₖ (α in [0.3, 0.9)): the lines on (I − Σ α² tₖtₖᵀ)^½, full rank
        far = matmul_n(space.null[:, None], householder_product(draws["far"]))[..., :t]
        alpha = 0.3 + 0.6 * draws["alpha"]
        shrink = 1.0 - np.sqrt(1.0 - alpha * alpha)
        base = np.array(np.broadcast_to(np.eye(r), (G, count, r, r)))
        for k in range(t):
            base = base - shrink[..., k, None, None] * (far[..., :, k, None] * far[..., None, :, k])
        far = far * alpha[..., None, :]
    else:
        far = np.zeros((G, count, r, 0))
        base = np.broadcast_to(space.B[:, None], (G, count) + space.B.shape[1:])
    m = base.shape[-1]
    Z = householder_product(z)[..., :m, :]
    Pm = congruence_n(transpose(base), space.P[:, None])  # Bᵀ P B, trace zero to rounding
    Gz, _ = zero_diagonals(congruence_n(transpose(Z), Pm))
    lines = matmul_n(base, matmul_n(Z, Gz))
    fixed_cols = np.broadcast_to(space.fixed_cols[:, None], (G, count) + space.fixed_cols.shape[1:])
    U = np.concatenate([fixed_cols, far, lines], axis=-1)
    U = U[..., space.slot_of]
    score, ok, degeneracy = judge_candidates(space, U)
    return U, score, ok, degeneracy


def judge_candidates(space: CandidateSpace, U):
    """``(score, admissible, degeneracy)`` of candidates ``U (G, count, r, n)``: degeneracy ≥ 1e-3,
    every line and screw column finite (not at infinity), every reach ≤ Λ; spread or compact."""
    X = matmul_n(space.F[:, None], U)  # (G, count, 6, n)
    parallel = space.kind == "parallel"
    line, moment = (X[..., :3, :], X[..., 3:, :]) if parallel else (X[..., 3:, :], X[..., :3, :])
    line, moment = np.swapaxes(line, -1, -2), np.swapaxes(moment, -1, -2)  # (G, count, n, 3)
    a2, b2 = _sum_squares(line), _sum_squares(moment)
    a, b = np.sqrt(a2), np.sqrt(b2)
    finite = np.array([k != "far" for k in space.kinds])
    with np.errstate(invalid="ignore", divide="ignore"):
        at_infinity = (a * space.scale[:, None, None] < SPATIAL_AT_INFINITY * b) | (a == 0.0)
        ok = ~np.any(at_infinity & finite, axis=-1)
        degeneracy = subset_degeneracy(np.swapaxes(U, -1, -2), by="elimination")
        ok &= degeneracy >= DEGENERACY_MIN
        if space.positive_definite and finite.any():
            points = cross(line, moment) / a2[..., None]
            axes = line / a[..., None]
            reach = np.where(finite, axis_reach(points, axes, space.centre[:, None, None],
                                                space.ell[:, None, None]), 0.0)
            R = np.max(reach, axis=-1)
            ok &= R <= REACH_LIMIT
        else:
            R = np.zeros(U.shape[:2])
        ok &= np.isfinite(degeneracy) & np.isfinite(R)
        wide = np.maximum(R, 1.0)
        score = degeneracy / (wide * wide) if space.objective == "spread" else -R
    return np.where(ok, score, -math.inf), ok, degeneracy
