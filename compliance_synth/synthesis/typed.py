"""Synthesis with typed slots: revolute and prismatic joints, line and torsional springs (Eqs. 1, 4).

In the whitened frame, with ``M_w = L Lᵀ`` (Cholesky), ``M_w = Σ vᵢ eᵢeᵢᵀ`` holds exactly when the
vectors ``uᵢ = √vᵢ L⁻¹eᵢ`` form a tight frame, ``Σ uᵢuᵢᵀ = I`` (:mod:`.sampler`).  An element at
infinity is a linear condition on its ``u``:

- serial: a prismatic twist has ``t₃ = 0`` (Eq. 1), so ``u ⟂ a`` with ``a = (A⁻¹L)ᵀ e₃`` — the
  prismatic ``u`` lie in the plane ``S = a^⟂``;
- parallel: the torsional wrench is ``e₃`` (Eq. 4), so ``u ∥ b = L⁻¹ A⁻ᵀ e₃`` — ``S`` is that line.

A typed tight frame is then built directly: the ``k`` rows at infinity are ``X Sᵀ`` with ``XᵀX`` of
eigenvalues ``β`` (as many equal to 1 as the finite elements cannot supply, ``3 − f``; the others
drawn in (0, 1)), and the ``f`` finite rows are ``U Gᵀ`` with ``G Gᵀ = I − Σ_S β`` and ``U`` with
orthonormal columns — so ``Σ uᵢuᵢᵀ = I`` by construction, every slot of its type.  With one revolute
joint and two prismatic ones the revolute ``u`` is ``â`` itself: the joint at the compliance centre;
with two line springs and a torsional one the lines pass through the stiffness centre.  Which
mixes can realize a behaviour at all is :mod:`compliance_synth.behaviour.mixes`.

Candidates are drawn in bulk from the seed and the best one by the objective kept
(:mod:`.typed_objectives`; by default the most spread: the smallest triple determinant of the
whitened elements, each scaled to unit length — a projective measure that holds for elements at
infinity too — over the squared distance of the farthest finite one, as the sampler's spread,
:func:`.sampler.score`).  Arithmetic, square roots and the portable 3×3 algebra only: the
same bits on every CPU.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.behaviour.mixes import LETTERS, families, mix_text, nearest_mix, realizes
from compliance_synth.behaviour.rank import out_of_range, range_error, range_reach, subset_degeneracy
from compliance_synth.behaviour.realization import values_and_residual, whitened_residual
from compliance_synth.design.conflicts import clearance_of, find_conflicts
from compliance_synth.errors import NoMechanismError
from compliance_synth.geometry.screws import line_from_wrench
from compliance_synth.numerics.linalg3 import cholesky3, dot, matvec, norm
from compliance_synth.synthesis.objectives import within_workspace
from compliance_synth.synthesis.sliding import mounted_attachments
from compliance_synth.synthesis.typed_objectives import projective_degeneracy, stack_of_one, typed_metric
from compliance_synth.tolerances import DEGENERACY_MIN, HOMOGENEOUS_ZERO, INCIDENCE_TOL, REACH_LIMIT

__all__ = ["TYPE_NAMES", "typed_slots", "check_mix", "typed_elements", "ranked_elements", "TYPED_CANDIDATES", "TYPED_ROUNDS"]

# The type of each letter of ``types`` (a slot's component type as a Mechanism names it).
TYPE_NAMES = {"R": "revolute", "P": "prismatic", "L": "line", "T": "torsional"}

# Candidates drawn per typed synthesis when ``samples`` does not say (the sampler's first round).
TYPED_CANDIDATES = 16
# The rounds drawn when ``samples`` does not say: a later round only when the earlier ones found no
# admissible candidate (a tight workspace, fixed components), so a spec the first round realizes
# keeps its design.
TYPED_ROUNDS = (TYPED_CANDIDATES, 256, 1024)

# The range the free eigenvalues β of the rows at infinity are drawn from: away from 0 (an element
# with almost no value) and from 1 (a finite element with almost none).
_BETA_RANGE = (0.2, 0.8)


def typed_slots(kind, types):
    """Which slots are at infinity (prismatic, torsional): bool ndarray ``(n,)``, or None when
    ``types`` is None or has none (every slot of the finite type: the untyped synthesis)."""
    if types is None:
        return None
    at_infinity = np.array([t == LETTERS[kind.mechanism][1] for t in types])
    return at_infinity if at_infinity.any() else None


def check_mix(kind, types):
    """The mix of ``types`` against the rule of Sec. 2.3 for a positive definite target
    (:func:`compliance_synth.behaviour.mixes.realizes`).

    Raises
    ------
    NoMechanismError
        The mix cannot realize it, naming the nearest mix that does
        (:func:`~compliance_synth.behaviour.mixes.nearest_mix`).
    """
    finite, letter = LETTERS[kind.mechanism]
    f, k = types.count(finite), types.count(letter)
    fam = families(kind.mechanism, 3)
    if realizes(fam, f, k):
        return
    best = nearest_mix(fam, f, k)
    why = {SERIAL: "prismatic joints span only translations (t₃ = 0): a full-rank compliance needs a revolute "
                   "joint, and the elements must number at least three",
           PARALLEL: "a second torsional spring only adds to the first (both are the wrench e₃), and a full-rank "
                     "stiffness needs at least two line springs with three elements in all"}[kind]
    example = [finite] * best[0] + [letter] * best[1]
    raise NoMechanismError(f"no admissible mechanism: {mix_text(kind.mechanism, f, k)} cannot realize a full-rank "
                           f"{kind.form} ({why}, Sec. 2.3); the nearest mix that does: "
                           f"{mix_text(kind.mechanism, *best)} (types: [{', '.join(example)}])")


def _complete(a):
    """Two unit vectors completing the unit vector ``a`` (3,) to an orthonormal basis (cross products
    only)."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(a)))] = 1.0
    p = np.cross(a, axis)
    p = p / np.sqrt(dot(p, p))
    return p, np.cross(a, p)


def _orthonormal(G):
    """The columns of ``G`` ``(c, m, r)`` orthonormalized by Gram-Schmidt, twice (r ≤ 3)."""
    Q = G.copy()
    for _ in range(2):
        for j in range(Q.shape[-1]):
            for i in range(j):
                Q[..., j] = Q[..., j] - np.einsum("cm,cm->c", Q[..., i], Q[..., j])[:, None] * Q[..., i]
            Q[..., j] = Q[..., j] / np.sqrt(np.einsum("cm,cm->c", Q[..., j], Q[..., j]))[:, None]
    return Q


def _tight_frames(rng, count, f, k, S, C):
    """``count`` typed tight frames ``(count, f + k, r)``: ``f`` finite rows then ``k`` rows in span(S).

    ``S`` (r, d) and ``C`` (r, r − d) are orthonormal bases of the subspace at infinity and of its
    complement in R^r (r = 3 for a positive definite target, the target's rank otherwise)."""
    r, d = S.shape
    m = min(k, d)
    need = max(0, r - f)  # eigenvalues β that must be 1: what the f finite rows cannot supply
    if k == 0 or d == 0:  # no rows at infinity: the finite rows alone are a tight frame of R^r
        return _orthonormal(rng.standard_normal((count, f, r)))
    beta = np.concatenate([np.ones((count, need)), rng.uniform(*_BETA_RANGE, (count, m - need))], axis=1)
    if d == 2:  # a random rotation of the plane S (a normalized Gaussian pair: no trigonometry)
        g = rng.standard_normal((count, 2))
        c, s = (g / np.sqrt(np.einsum("ci,ci->c", g, g))[:, None]).T
        V = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (count, 2, 2), columns
    else:
        V = np.ones((count, 1, 1))
    W = _orthonormal(rng.standard_normal((count, k, m)))
    X = np.einsum("ckm,cm,cdm->ckd", W, np.sqrt(beta), V[:, :, :m])  # (count, k, d)
    rows_inf = np.einsum("ckd,id->cki", X, S)
    # G: the complement, the directions of S with β < 1 (weight √(1 − β)), and those of S beyond V
    cols = [np.broadcast_to(C[:, j], (count, r)) for j in range(C.shape[1])]
    cols += [np.einsum("id,cd->ci", S, V[:, :, j]) * np.sqrt(1.0 - beta[:, j])[:, None] for j in range(need, m)]
    cols += [np.einsum("id,cd->ci", S, V[:, :, j]) for j in range(m, d)]
    if f == 0:  # every row at infinity (need = r = d: X has orthonormal columns)
        return rows_inf
    G = np.stack(cols, -1)  # (count, r, r − need)
    U = _orthonormal(rng.standard_normal((count, f, G.shape[-1])))
    rows_fin = np.einsum("cfr,cir->cfi", U, G)
    return np.concatenate([rows_fin, rows_inf], axis=1)


def typed_elements(kind, n, types, seed, samples=None, workspace=None, fixed=None, objective=None,
                   min_spring_length=None, avoid_crossings=False, min_clearance=None):
    """The elements and values of a typed synthesis of one target, the best of its candidates by
    ``objective`` (:func:`.typed_objectives.typed_metric`; None: the most spread).

    Parameters
    ----------
    kind : ElementKind
    n : frames.Normalization
        Of the one target (shape ``()``).
    types : tuple of str
        One letter a slot (``R``/``P`` or ``L``/``T``), at least one at infinity.
    seed : int
    samples : int or None
        Candidates to draw (None: the rounds of :data:`TYPED_ROUNDS`, each only when the earlier found none).
    workspace : geometry.workspace.Workspace or None
        A chain's: every revolute joint inside it (prismatic joints act the same wherever they are
        drawn).  The revolute joints' compliance-weighted mean is the compliance centre whatever the
        prismatic joints (they add nothing to C's third row), so the centre must lie in the
        workspace's convex hull, and with one revolute joint (which sits at the centre) in the
        workspace itself: else exit 3 "impossible" before drawing.  A suspension's: every line
        spring's attachment points inside it, at least ``min_spring_length`` apart
        (:func:`~compliance_synth.synthesis.objectives.within_workspace`; a torsional spring acts the
        same wherever it is drawn).
    fixed : dict or None
        Slot index → the fixed component's unit element in the given frame (by type, as
        ``E_raw``): its geometry kept, its value chosen (:func:`_fixed_values`).
    objective : {None, "spread", "compact", "balanced", "robust"}
        What the admissible candidates are ranked by.
    min_spring_length : float or None
        A suspension's springs' least length (None: ℓ/4), in the workspace and for ``compact``.
    avoid_crossings : bool
        Prefer the candidates with the fewest conflicts of their revolute joints / line springs
        (:func:`_conflict_counts`), then the objective; a warning when every one has some.
    min_clearance : float or None
        The clearance those conflicts are judged by (None: 0.05 ℓ).

    Returns
    -------
    E_raw : ndarray, shape (n, 3)
        Unit elements in the given frame by type: revolute ``[y, −x, 1]``, prismatic ``[nx, ny, 0]``
        with ``|n| = 1``, line ``[n, m]`` with ``|n| = 1``, torsional ``[0, 0, 1]``.
    E_w : ndarray, shape (n, 3)
        The same elements in the whitened frame.
    values : ndarray, shape (n,)
    residual : float
        The whitened Frobenius residual of those values (an upper bound of ε).
    degeneracy : float
        The smallest triple determinant of the whitened elements scaled to unit length.

    Raises
    ------
    NoMechanismError
        The mix cannot realize the target (:func:`check_mix`), or no candidate is admissible.
    """
    fixed = dict(fixed or {})
    free = np.array([i not in fixed for i in range(len(types))])
    free_types = tuple(t for t, f in zip(types, free) if f)
    if fixed:
        _check_free_mix(kind, types, free_types, fixed)
    else:
        check_mix(kind, types)
    finite_letter, inf_letter = LETTERS[kind.mechanism]
    inf = np.array([t == inf_letter for t in types])
    f, k = int((~inf).sum()), int(inf.sum())
    if workspace is not None and kind is SERIAL:
        _centre_reachable(workspace, n.centre, f)
    M_w = np.asarray(n.whitened, float)
    rng = np.random.default_rng(seed)
    drawn = 0
    for count in (samples,) if samples else TYPED_ROUNDS:  # later rounds only when one finds none
        raw, E_w_final, v, residual, degeneracy, admissible = _candidates(
            kind, n, M_w, types, inf, rng, count, fixed, workspace, min_spring_length)
        drawn += count
        if admissible.any():
            break
    else:
        inside = ((" with its revolute joints in the workspace" if kind is SERIAL else
                   " with its line springs mounted in the workspace") if workspace is not None else "")
        held = " and these fixed components" if fixed else ""
        raise NoMechanismError(f"no admissible mechanism of the mix {mix_text(kind.mechanism, f, k)}{inside}{held} "
                               f"found: {drawn} candidates drawn (not found, not impossible: raise samples: to draw "
                               "more)")
    # the objective's metric (spread by default: the sampler's, over the finite elements' reach)
    score = typed_metric(objective, kind, n, M_w, E_w_final, v, inf, degeneracy, min_spring_length)
    warnings = ()
    if avoid_crossings:  # the fewest conflicts first, then the objective
        held = np.array([i in fixed for i in range(len(types))])
        conflicts = _conflict_counts(kind, n, raw, inf, held, admissible, workspace, min_spring_length, min_clearance)
        admissible = admissible & (conflicts == conflicts.min())
        if conflicts.min() > 0:
            warnings = (f"avoid_crossings: none of the {drawn} candidates drawn keeps its "
                        f"{'revolute joints' if kind is SERIAL else 'line springs'} clear of crossings and of "
                        f"min_clearance; kept the one with the fewest conflicts ({int(conflicts.min())}, listed below); "
                        "raise samples: to search further",)
    best = int(np.argmax(np.where(admissible, score, -np.inf)))
    return raw[best], E_w_final[best], v[best], float(residual[best]), float(degeneracy[best]), warnings


def _conflict_counts(kind, n, raw, inf, held, admissible, workspace, min_spring_length, min_clearance):
    """The conflicts (:func:`~compliance_synth.design.conflicts.find_conflicts`, exact) of each
    admissible candidate's revolute joints in chain order (their links join consecutive revolute
    joints) or line springs mounted as the result will be (:func:`.sliding.mounted_attachments`, the
    free ones slid off conflicts; ``held`` the fixed slots); the others ``inf``."""
    ell = float(n.ell)
    clearance = float(clearance_of(min_clearance, ell))
    keep = np.nonzero(~inf)[0]
    names = kind.names_of(len(inf))
    out = np.full(len(raw), np.inf)
    for c in np.nonzero(admissible)[0]:
        e = raw[c, keep]
        if kind is SERIAL:
            layout, att = np.stack([-e[:, 1], e[:, 0]], -1), None
        else:
            foot, d = line_from_wrench(e)
            p = foot + np.einsum("ni,ni->n", np.asarray(n.centre, float) - foot, d)[:, None] * d
            att = mounted_attachments(p, d, np.array([ell]), held[keep], min_clearance, workspace, min_spring_length,
                                      True)
            layout = None
        out[c] = len(find_conflicts(kind.element, [names[i] for i in keep], layout, att, clearance))
    return out


def _candidates(kind, n, M_w, types, inf, rng, count, fixed, workspace, min_spring_length):
    """``count`` typed candidates drawn from ``rng`` (see :func:`typed_elements`): their unit elements
    in the given frame ``(count, n, 3)``, whitened, values, residuals, degeneracies and which are
    admissible (values > 0, within the reach limit, spread, inside the workspace)."""
    A, A_inv = kind.element_map(n), kind.element_map_inv(n)
    free = np.array([i not in fixed for i in range(len(types))])
    if not fixed:
        raw, scale = _free_frames(kind, A, A_inv, cholesky3(M_w), inf, rng, count)
    else:  # each candidate its fixed values, drawn below each one's Christoffel bound: a PD remainder
        slots = sorted(fixed)
        raw, scale = np.empty((count, len(types), 3)), np.empty((count, len(types)))
        E_fix = np.array([matvec(A, np.asarray(fixed[i], float)) for i in slots])  # whitened, as given
        v_fix, remainder = _fixed_values(M_w, E_fix, rng, count)
        raw[:, slots] = np.asarray([fixed[i] for i in slots], float)
        scale[:, slots] = np.sqrt(v_fix)
        for c in range(count):  # the free slots: the typed tight frame of what the fixed leave
            r_raw, r_scale = _free_frames(kind, A, A_inv, cholesky3(remainder[c]), inf[free], rng, 1)
            raw[c, free], scale[c, free] = r_raw[0], r_scale[0]
    E_w_final = np.einsum("ij,cnj->cni", A, raw)
    degeneracy = projective_degeneracy(E_w_final)
    finite_unit = kind.unit(np.where(inf[None, :, None], 1.0, E_w_final))
    far = np.where(inf, 0.0, kind.element.reach(finite_unit))
    trace = np.trace(M_w)
    if len(types) <= 6:
        v, residual = values_and_residual(M_w / trace, E_w_final)
        v = v * trace
    else:  # values free beyond six components: the construction's, carried to the unit elements
        v = scale ** 2
        residual = whitened_residual(M_w / trace, E_w_final, v / trace)
    admissible = np.all(v > 0, -1) & np.all(far <= REACH_LIMIT, -1) & (degeneracy >= DEGENERACY_MIN)
    if workspace is not None and kind is SERIAL:  # revolute joints [y, −x, 1] inside (prismatic rows: any point)
        joints = np.stack([-raw[..., 1], raw[..., 0]], -1)
        admissible &= np.all(np.where(inf, True, workspace.contains(np.where(inf[..., None], 0.0, joints))), -1)
    elif workspace is not None:  # line springs mounted inside (a torsional spring: anywhere)
        admissible &= within_workspace(kind, stack_of_one(n), E_w_final[None][:, :, ~inf], workspace,
                                       min_spring_length)[0]
    return raw, E_w_final, v, residual, degeneracy, admissible


def _free_frames(kind, A, A_inv, L, inf, rng, count):
    """``count`` candidates of the free slots (``inf`` marks those at infinity) realizing
    ``L Lᵀ`` in the whitened frame: unit elements in the given frame by type ``(count, m, 3)`` and
    their scales (values ``scale²``)."""
    f, k = int((~inf).sum()), int(inf.sum())
    e3 = np.array([0.0, 0.0, 1.0])
    if kind is SERIAL:  # u ⟂ a: the prismatic twists' third component (A⁻¹ L u)₃ = 0
        a = np.einsum("ij,i->j", matmul3(A_inv, L), e3)
        a = a / np.sqrt(dot(a, a))
        S, C = np.stack(_complete(a), -1), a[:, None]
    else:  # u ∥ b = L⁻¹ (A e₃): the torsional wrench in the whitened frame, through the Cholesky factor
        b = _lower_solve(L, matvec(A, e3))
        b = b / np.sqrt(dot(b, b))
        S, C = b[:, None], np.stack(_complete(b), -1)
    rows = _tight_frames(rng, count, f, k, S, C)  # (count, m, 3)
    order = np.concatenate([np.nonzero(~inf)[0], np.nonzero(inf)[0]])
    u = np.empty_like(rows)
    u[:, order] = rows
    E_w = np.einsum("ij,cnj->cni", L, u)  # whitened elements, value 1 each
    return _unit_by_type(kind, np.einsum("ij,cnj->cni", A_inv, E_w), inf)


# The fixed components' values as fractions of their Christoffel bounds, drawn from this range: the
# remainder stays positive definite, and no fixed component is left with almost no value.
_FIXED_FRACTION = (0.2, 0.8)


def _fixed_values(M_w, E_fix, rng, count):
    """Values of the fixed elements (whitened, ``(k, 3)``) for ``count`` candidates, and what they leave.

    One after the other, element ``e`` takes a drawn fraction of its Christoffel bound
    ``1 / (eᵀ R⁻¹ e)`` in what the earlier ones left, ``R``: below the bound ``R − v eeᵀ`` stays
    positive definite (its determinant is ``det R · (1 − v eᵀR⁻¹e)``), so the free slots realize a
    full-rank remainder.  Returns ``(count, k)`` values and ``(count, 3, 3)`` remainders."""
    k = len(E_fix)
    fractions = rng.uniform(*_FIXED_FRACTION, (count, k)) / k
    R = np.array(np.broadcast_to(M_w, (count, 3, 3)))
    v = np.empty((count, k))
    for c in range(count):
        for j in range(k):
            y = _lower_solve(cholesky3(R[c]), E_fix[j])
            v[c, j] = fractions[c, j] / dot(y, y)
            R[c] = R[c] - v[c, j] * np.einsum("i,j->ij", E_fix[j], E_fix[j])
    return v, R


def _check_free_mix(kind, types, free_types, fixed):
    """With fixed components the free slots realize a full-rank remainder (:func:`_fixed_values`):
    their own mix must realize a positive definite target (Sec. 2.3; :func:`check_mix`'s rule)."""
    finite, letter = LETTERS[kind.mechanism]
    f, k = free_types.count(finite), free_types.count(letter)
    if realizes(families(kind.mechanism, 3), f, k):
        return
    names = kind.names_of(len(types))
    held = ", ".join(names[i] for i in sorted(fixed))
    need = {SERIAL: "a revolute joint among three or more", PARALLEL: "two line springs among three or more"}[kind]
    raise NoMechanismError(f"not found with {held} fixed: a typed synthesis leaves the free slots a full-rank "
                           f"remainder of the target (each fixed component takes part of it), which "
                           f"{mix_text(kind.mechanism, f, k)} cannot realize (Sec. 2.3: {need}); free another slot "
                           "or change a free slot's type")


def _centre_reachable(workspace, centre, finite):
    """Exit 3 "impossible" when no chain of this mix has its revolute joints in the workspace: the
    compliance centre outside its convex hull (the joints' weighted mean), or — one revolute joint,
    which then sits at the centre — outside the workspace."""
    x, y = (float(c) for c in centre)
    where = f"the compliance centre ({x + 0.0:.6g}, {y + 0.0:.6g})"
    if not workspace.hull_contains(centre):
        raise NoMechanismError(f"impossible: {where} lies outside the workspace's convex hull, and the revolute joints' "
                               "compliance-weighted mean is the centre whatever the prismatic joints (they add nothing "
                               "to C's third row; Eq. 8)", "workspace")
    if finite == 1 and not bool(workspace.contains(centre)):
        raise NoMechanismError(f"impossible: with one revolute joint the joint sits at {where}, which lies outside "
                               "the workspace; move the workspace or add a revolute joint to types", "workspace")


def _unit_by_type(kind, e, inf):
    """Elements ``(c, n, 3)`` scaled to unit form by type (see :func:`typed_elements`), and the scale
    ``s`` ``(c, n)`` with ``e = s · unit``; a component at infinity is set exactly at infinity."""
    if kind is SERIAL:
        s = np.where(inf, norm(e[..., :2]), e[..., 2])
    else:
        s = np.where(inf, e[..., 2], norm(e[..., :2]))
    out = e / s[..., None]
    if kind is SERIAL:
        out[..., 2] = np.where(inf, 0.0, 1.0)
    else:
        out[..., :2] = np.where(inf[..., None], 0.0, out[..., :2])
        out[..., 2] = np.where(inf, 1.0, out[..., 2])
    return out, s


def matmul3(A, B):
    """``A B`` of two 3×3 matrices, as sums of products in a fixed order (no BLAS)."""
    return np.einsum("ij,jk->ik", A, B)


def _lower_solve(L, b):
    """``L⁻¹ b`` for a lower-triangular 3×3 ``L`` by forward substitution."""
    x0 = b[0] / L[0, 0]
    x1 = (b[1] - L[1, 0] * x0) / L[1, 1]
    x2 = (b[2] - L[2, 0] * x0 - L[2, 1] * x1) / L[2, 2]
    return np.array([x0, x1, x2])


def ranked_elements(kind, target, types, seed, samples=None):
    """The elements and values of a synthesis of a target of rank 1 or 2, the most spread of its
    candidates (:mod:`compliance_synth.behaviour.rank`).

    The typed tight frame of the module docstring in the coordinates of the range: ``M ≈ F Fᵀ``
    (``F`` 3 × r), rows ``u`` with ``Σ uuᵀ = I_r`` and elements ``F u``, so every element lies in
    range(M) (the kernel kept).  At infinity: serial, ``(F u)₃ = 0``, ``u ⟂ a = Fᵀe₃`` (every ``u`` when
    ``a = 0``: rigid in rotation, prismatic joints only); parallel, ``F u ∥ e₃`` when the couple lies
    in the range (``u ∥ F⁺e₃``), no torsional spring otherwise (a virtual pivot).

    Parameters
    ----------
    kind : ElementKind
    target : rank.RankedTarget
    types : tuple of str
        One letter a slot.
    seed : int
    samples : int or None
        Candidates to draw (None: :data:`TYPED_CANDIDATES`).

    Returns
    -------
    E_raw : ndarray, shape (n, 3)
        Unit elements by type (as :func:`typed_elements`).
    values : ndarray, shape (n,)
    epsilon : float
        ε of those values (:func:`~compliance_synth.behaviour.rank.range_error`).
    degeneracy : float
        The smallest ``|det|`` over r-subsets of the elements in the range's coordinates (``F⁺ e``
        scaled to unit norm).

    Raises
    ------
    NoMechanismError
        The mix cannot realize the target (naming the nearest that does), or no candidate is
        admissible.
    """
    finite_letter, inf_letter = LETTERS[kind.mechanism]
    F, r = target.F, target.rank
    S, C, fam = _range_families(kind, target)
    _check_ranked_mix(kind, fam, types, target)
    inf = np.array([t == inf_letter for t in types])
    f, k = int((~inf).sum()), int(inf.sum())
    count = samples or TYPED_CANDIDATES
    rows = _tight_frames(np.random.default_rng(seed), count, f, k, S, C)  # (count, n, r)
    order = np.concatenate([np.nonzero(~inf)[0], np.nonzero(inf)[0]])
    u = np.empty_like(rows)
    u[:, order] = rows
    raw = sum(F[None, None, :, j] * u[:, :, j, None] for j in range(r))  # F u, value 1 each
    raw, scale = _unit_by_type(kind, raw, inf)
    v = scale ** 2
    w = np.stack([raw[..., 0] * target.F_pinv[j, 0] + raw[..., 1] * target.F_pinv[j, 1]
                  + raw[..., 2] * target.F_pinv[j, 2] for j in range(r)], -1)  # F⁺ e: range coordinates
    w = w / np.sqrt(np.sum(w * w, -1, keepdims=True))
    degeneracy = subset_degeneracy(w, r)
    reach = range_reach(target, w, inf)
    eps = np.array([range_error(target, _achieved(raw[c], v[c])) for c in range(count)])
    kept = np.array([np.max(out_of_range(target, raw[c]), initial=0.0) for c in range(count)]) <= INCIDENCE_TOL
    admissible = (np.all(v > 0, -1) & np.all(reach <= REACH_LIMIT, -1) & (degeneracy >= DEGENERACY_MIN)
                  & (eps <= target.tau) & kept)
    if not admissible.any():
        raise NoMechanismError(f"no admissible mechanism of the mix {mix_text(kind.mechanism, f, k)} found: "
                               f"{count} candidates drawn (raise samples: to draw more)")
    spread = degeneracy / np.maximum(1.0, np.max(reach, -1)) ** 2
    best = int(np.argmax(np.where(admissible, spread, -np.inf)))
    return raw[best], v[best], float(eps[best]), float(degeneracy[best])


def _range_families(kind, target):
    """The subspace at infinity ``S`` (r, d) and its complement ``C`` (r, r − d) in the range's
    coordinates, and the element families of the target (:func:`~compliance_synth.behaviour.mixes.families`)."""
    r = target.rank
    eye = np.eye(r)
    if kind is SERIAL:
        a = target.F[2, :].copy()  # (F u)₃ = a·u
        size = np.sqrt(np.sum(a * a))
        if not size > INCIDENCE_TOL * np.sqrt(np.sum(target.F * target.F)):  # rigid in rotation: range ⊆ Π
            return eye, eye[:, :0], families("serial", r, infinity_only=True)
        a = a / size
        S = _complement(a)
        return S, a[:, None], families("serial", r)
    couple = np.array([0.0, 0.0, 1.0])
    if out_of_range(target, couple[None])[0] > INCIDENCE_TOL:  # a virtual pivot: no torsional spring
        return eye[:, :0], eye, families("parallel", r, couple_in_range=False)
    b = target.F_pinv[:, 2].copy()
    b = b / np.sqrt(np.sum(b * b))
    if r == 1:  # pure torsion
        return eye, eye[:, :0], families("parallel", 1, infinity_only=True)
    return b[:, None], _complement(b), families("parallel", r, couple_in_range=True)


def _complement(a):
    """An orthonormal basis (columns) of the complement of the unit vector ``a`` in R^r (r ≤ 3)."""
    r = a.shape[0]
    if r == 1:
        return np.zeros((1, 0))
    if r == 2:
        return np.array([[-a[1]], [a[0]]])
    return np.stack(_complete(a), -1)


def _check_ranked_mix(kind, fam, types, target):
    """The mix of ``types`` against the rule for this target's families (exit 3 naming the nearest
    mix that realizes it)."""
    finite, letter = LETTERS[kind.mechanism]
    f, k = types.count(finite), types.count(letter)
    if realizes(fam, f, k):
        return
    best = nearest_mix(fam, f, k)
    what = {"serial": "compliance", "parallel": "stiffness"}[kind.mechanism]
    hint = ("no mix realizes it" if best is None else
            f"the nearest mix that does: {mix_text(kind.mechanism, *best)} "
            f"(types: [{', '.join([finite] * best[0] + [letter] * best[1])}])")
    raise NoMechanismError(f"no admissible mechanism: {mix_text(kind.mechanism, f, k)} cannot realize this rank-"
                           f"{target.rank} {what} (Sec. 2.3; docs/definitions.md); {hint}")


def _achieved(E, v):
    """``Σ vᵢ eᵢeᵢᵀ`` (3, 3), sums of products in element order."""
    out = np.zeros((3, 3))
    for e, c in zip(E, v):
        out = out + c * (e[:, None] * e[None, :])
    return out
