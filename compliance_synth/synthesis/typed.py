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

Candidates are drawn in bulk from the seed and the most spread one kept: the smallest triple
determinant of the whitened elements, each scaled to unit length (a projective measure that holds
for elements at infinity too), over the squared distance of the farthest finite one, as the
sampler's spread (:func:`.sampler.score`).  Arithmetic, square roots and the portable 3×3 algebra only: the
same bits on every CPU.
"""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.behaviour.mixes import LETTERS, families, mix_text, nearest_mix, realizes
from compliance_synth.behaviour.realization import values_and_residual, whitened_residual
from compliance_synth.errors import NoMechanismError
from compliance_synth.numerics.linalg3 import cholesky3, dot, matvec, norm
from compliance_synth.tolerances import DEGENERACY_MIN, REACH_LIMIT

__all__ = ["TYPE_NAMES", "typed_slots", "check_mix", "typed_elements", "TYPED_CANDIDATES"]

# The type of each letter of ``types`` (a slot's component type as a Mechanism names it).
TYPE_NAMES = {"R": "revolute", "P": "prismatic", "L": "line", "T": "torsional"}

# Candidates drawn per typed synthesis when ``samples`` does not say (the sampler's first round).
TYPED_CANDIDATES = 16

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
    """``count`` typed tight frames ``(count, f + k, 3)``: ``f`` finite rows then ``k`` rows in span(S).

    ``S`` (3, d) and ``C`` (3, 3 − d) are orthonormal bases of the subspace at infinity and of its
    complement."""
    d = S.shape[1]
    m = min(k, d)
    need = max(0, 3 - f)  # eigenvalues β that must be 1: what the f finite rows cannot supply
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
    cols = [np.broadcast_to(C[:, j], (count, 3)) for j in range(C.shape[1])]
    cols += [np.einsum("id,cd->ci", S, V[:, :, j]) * np.sqrt(1.0 - beta[:, j])[:, None] for j in range(need, m)]
    cols += [np.einsum("id,cd->ci", S, V[:, :, j]) for j in range(m, d)]
    G = np.stack(cols, -1)  # (count, 3, r), r = 3 − need
    U = _orthonormal(rng.standard_normal((count, f, G.shape[-1])))
    rows_fin = np.einsum("cfr,cir->cfi", U, G)
    return np.concatenate([rows_fin, rows_inf], axis=1)


def typed_elements(kind, n, types, seed, samples=None):
    """The elements and values of a typed synthesis of one target, the most spread of its candidates.

    Parameters
    ----------
    kind : ElementKind
    n : frames.Normalization
        Of the one target (shape ``()``).
    types : tuple of str
        One letter a slot (``R``/``P`` or ``L``/``T``), at least one at infinity.
    seed : int
    samples : int or None
        Candidates to draw (None: :data:`TYPED_CANDIDATES`).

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
    check_mix(kind, types)
    finite_letter, inf_letter = LETTERS[kind.mechanism]
    inf = np.array([t == inf_letter for t in types])
    f, k = int((~inf).sum()), int(inf.sum())
    M_w = np.asarray(n.whitened, float)
    A, A_inv = kind.element_map(n), kind.element_map_inv(n)
    L = cholesky3(M_w)
    e3 = np.array([0.0, 0.0, 1.0])
    if kind is SERIAL:  # u ⟂ a: the prismatic twists' third component (A⁻¹ L u)₃ = 0
        a = np.einsum("ij,i->j", matmul3(A_inv, L), e3)
        a = a / np.sqrt(dot(a, a))
        S, C = np.stack(_complete(a), -1), a[:, None]
    else:  # u ∥ b = L⁻¹ (A e₃): the torsional wrench in the whitened frame, through the Cholesky factor
        b = _lower_solve(L, matvec(A, e3))
        b = b / np.sqrt(dot(b, b))
        S, C = b[:, None], np.stack(_complete(b), -1)
    count = samples or TYPED_CANDIDATES
    rows = _tight_frames(np.random.default_rng(seed), count, f, k, S, C)  # (count, n, 3)
    order = np.concatenate([np.nonzero(~inf)[0], np.nonzero(inf)[0]])
    u = np.empty_like(rows)
    u[:, order] = rows
    E_w = np.einsum("ij,cnj->cni", L, u)  # whitened elements, value 1 each
    raw = np.einsum("ij,cnj->cni", A_inv, E_w)
    raw, scale = _unit_by_type(kind, raw, inf)
    E_w_final = np.einsum("ij,cnj->cni", A, raw)
    unit = E_w_final / norm(E_w_final, keepdims=True)
    idx = np.array(list(itertools.combinations(range(len(types)), 3)))
    dets = np.abs(dot(unit[:, idx[:, 0]], np.cross(unit[:, idx[:, 1]], unit[:, idx[:, 2]])))
    degeneracy = dets.min(-1)
    finite_unit = kind.unit(np.where(inf[None, :, None], 1.0, E_w_final))
    far = np.where(inf, 0.0, kind.element.reach(finite_unit))
    # the sampler's spread (sampler.score): degeneracy over R^p, R the farthest finite element (≥ 1)
    spread = degeneracy / np.maximum(1.0, np.max(np.where(inf, 0.0, kind.element.reach_p(finite_unit)), -1))
    trace = np.trace(M_w)
    if len(types) <= 6:
        v, residual = values_and_residual(M_w / trace, E_w_final)
        v = v * trace
    else:  # values free beyond six components: the construction's, carried to the unit elements
        v = scale ** 2
        residual = whitened_residual(M_w / trace, E_w_final, v / trace)
    admissible = np.all(v > 0, -1) & np.all(far <= REACH_LIMIT, -1) & (degeneracy >= DEGENERACY_MIN)
    if not admissible.any():
        raise NoMechanismError(f"no admissible mechanism of the mix {mix_text(kind.mechanism, f, k)} found: "
                               f"{count} candidates drawn (raise samples: to draw more)")
    best = int(np.argmax(np.where(admissible, spread, -np.inf)))
    return raw[best], E_w_final[best], v[best], float(residual[best]), float(degeneracy[best])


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
