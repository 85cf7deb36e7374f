"""Synthesis of a stack of 6×6 targets in one numpy pass (docs/definitions.md, "Synthesis of
spatial behaviours (the sampler)", "Stacks").

:func:`synthesize6_stack` validates the S matrices at once (:func:`target6.targets6`), classifies
their side (:func:`classify.verdicts`), and runs the sampler of :mod:`synthesis6` over specs ×
candidates (:func:`synthesis6.candidates`, the same function the single call uses with one spec):
each spec keeps its own seeded generator and draws exactly what :func:`synthesis6.synthesize6`
draws for it, every operation is elementwise, so spec i's design is the single call's
``synthesize6(target6(M_i, form, rank), kind, seed=seeds[i], ...)`` bit for bit.  A spec that
fails (its target invalid, its side not realizable by the allowed types, no admissible candidate,
…) is run through the single call, whose error it carries (the same words); one failure never
aborts the stack.  Per spec in Python: its generator and its draws only.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from compliance_synth.errors import CsynthError, NoMechanismError, SpecError
from compliance_synth.numerics.jacobi import svd_jacobi
from compliance_synth.numerics.linalgn import congruence_n, matmul_n, sym_norm_n, transpose
from compliance_synth.spatial.classify import other_side, verdicts
from compliance_synth.spatial.lines import (ELEMENT_CODES, column_arrays, element_at, matrix_n, screw_columns,
                                            screws_n)
from compliance_synth.spatial.synthesis6 import (LETTERS6, CandidateSpace, candidate_chunk, candidates,
                                                 check_combination, check_letters, checked_options, draw_candidates,
                                                 slot_kinds, synthesize6)
from compliance_synth.spatial.target6 import target6, targets6

__all__ = ["Stack6", "synthesize6_stack", "STACK_SUBSETS6"]

# specs × candidates × r-subsets judged at once (the degeneracy's temporary arrays stay some 100 MB)
STACK_SUBSETS6 = 1 << 14
_ROUNDS = 9  # as synthesis6: rounds of samples while none is admissible


@dataclass(frozen=True)
class Stack6:
    """The designs of a stack of S 6×6 specs (n components each).

    ``ok`` (S,) whether spec i has a design; ``messages`` (S,) its error's words (None where ok),
    ``errors`` the :class:`~compliance_synth.errors.CsynthError` (or None); per spec and slot
    ``kinds`` (S, n) the element kinds (None where failed), ``values``, ``axes`` (S, n, 3) unit,
    ``points`` (S, n, 3) (NaN for torsional springs, prismatic joints and failures), ``pitches``;
    per spec ``degeneracy``, ``epsilon`` (ε in floats), ``screws`` (the screw elements used; −1 where
    failed) and ``seeds``.  :meth:`elements` gives spec i's elements as synthesize6's design does."""

    kind: str
    ok: np.ndarray
    messages: np.ndarray
    errors: list
    kinds: np.ndarray
    values: np.ndarray
    axes: np.ndarray
    points: np.ndarray
    pitches: np.ndarray
    degeneracy: np.ndarray
    epsilon: np.ndarray
    screws: np.ndarray
    seeds: np.ndarray

    def elements(self, i) -> tuple:
        """Spec i's elements (:class:`~compliance_synth.spatial.lines.Element6`, slot order), exactly
        as :func:`synthesis6.synthesize6`'s ``designs[0].elements``; ValueError for a failed spec."""
        if not self.ok[i]:
            raise ValueError(f"spec {i} has no design: {self.messages[i]}")
        codes = ELEMENT_CODES[self.kind]
        return tuple(element_at(self.kind, codes.index(self.kinds[i, c]), self.values[i, c], self.axes[i, c],
                                self.points[i, c], self.pitches[i, c]) for c in range(self.kinds.shape[1]))


def synthesize6_stack(matrices, form, kind, seeds, *, rank=None, components=6, types=None,
                      objective=None, samples=None, fixed=None) -> Stack6:
    """Designs of S 6×6 targets (module docstring): ``matrices`` (S, 6, 6) in ``form``
    ("compliance" or "stiffness"), ``kind`` "serial" or "parallel", one seed per spec; ``rank``,
    ``components``, ``types``, ``objective`` and ``samples`` as :func:`synthesis6.synthesize6`,
    common to the stack.

    Raises
    ------
    SpecError
        What is wrong for every spec alike: an option out of range, letters not of the kind, a
        combination of types not supported, a side the declared rank does not have, ``fixed``.
    NoMechanismError
        A count of torsional (prismatic) slots no target can take (as the single call).
    """
    if fixed:
        raise SpecError("fixed components: not yet in a stack of 6×6 targets", "fixed")
    if kind not in LETTERS6:
        raise SpecError(f"expected serial or parallel, got {kind!r}", "mechanism")
    matrices = np.asarray(matrices, float)
    if matrices.ndim != 3 or matrices.shape[1:] != (6, 6):
        raise SpecError(f"expected a stack of 6×6 matrices, got shape {matrices.shape}", form)
    S = matrices.shape[0]
    seeds = np.asarray(seeds)
    if seeds.shape != (S,) or (S and not np.issubdtype(seeds.dtype, np.integer)):
        raise SpecError(f"expected {S} integer seeds, got shape {seeds.shape}", "seed")
    T = targets6(matrices, form, rank)
    r = T.rank
    pd = r == 6
    side_form = "stiffness" if kind == "parallel" else "compliance"
    if side_form != form and not pd:
        raise SpecError(f"a target of rank {r} has no {side_form} (a {kind} mechanism needs it): give the "
                        f"{side_form} of rank {r}", "rank")
    n, objective, samples = checked_options(components, r, objective, samples)
    letters = check_letters(types, kind, n)
    line_letter, far_letter, screw_letter = LETTERS6[kind]
    t = letters.count(far_letter) if letters is not None else 0
    every_refused = False
    if letters is not None:  # the combinations no target of the stack can take: as the single call
        try:
            check_combination(kind, letters.count(screw_letter), t, n, r, pd)
        except NoMechanismError:  # per target, after its verdict (the single call's words): all retried
            every_refused = True

    if side_form == form:
        M_side, F, F_pinv, given = T.matrix, T.factor, T.factor_pinv, True
    else:
        (M_side, F, F_pinv), given = other_side(T.factor, T.factor_pinv), False
    P, _, _, _, _, _, _, realizable, needed = verdicts(F, M_side, given, T.gamma, pd)
    s_of = np.full(S, letters.count(screw_letter)) if letters is not None else np.where(realizable, 0, needed)
    # what the single call refuses per target: run through it for its words
    refused = ~T.ok | (~realizable & ((not pd) | (needed < 0) | (s_of < needed))) | (s_of < 0) | (s_of > 3)
    if letters is None:
        refused |= (s_of > 0) & (n > r)
    if every_refused:
        refused = np.ones(S, bool)

    out = _Outcome(S, n)
    for i in np.flatnonzero(~T.ok):
        out.fail(i, T.errors[i])
    top = M_side[:, 0, 0] + M_side[:, 1, 1] + M_side[:, 2, 2]
    bottom = M_side[:, 3, 3] + M_side[:, 4, 4] + M_side[:, 5, 5]
    with np.errstate(all="ignore"):  # lines.length_scale of each
        scale = (np.where(top > 0, np.sqrt(bottom / np.where(top > 0, top, 1.0)), 0.0) if kind == "parallel"
                 else np.where(bottom > 0, np.sqrt(top / np.where(bottom > 0, bottom, 1.0)), 0.0))
    retry = [int(i) for i in np.flatnonzero(refused & T.ok)]
    for s in sorted({int(v) for v in s_of[~refused]}):
        group = np.flatnonzero(~refused & (s_of == s))
        kinds = slot_kinds(letters, kind, n, s)
        if letters is None:
            order = list(range(n))
        else:
            order = ([i for i, x in enumerate(letters) if x == screw_letter] + [i for i, x in enumerate(letters)
                     if x == far_letter] + [i for i, x in enumerate(letters) if x == line_letter])
        slot_of = np.argsort(np.array(order), kind="stable")
        per_block = max(1, STACK_SUBSETS6 // (min(samples, candidate_chunk(n, r)) * comb(n, r)))
        for start in range(0, group.size, per_block):
            idx = group[start:start + per_block]
            if s:  # O3's screw columns of each target (the Jacobi method's scalar path, as alone)
                pairs = [screw_columns(P[i], s) for i in idx]
                fixed_cols, B = np.stack([c for c, _ in pairs]), np.stack([b for _, b in pairs])
            else:
                fixed_cols, B = np.zeros((idx.size, r, 0)), np.broadcast_to(np.eye(r), (idx.size, r, r))
            null = rest = None
            if t:
                _, _, V = svd_jacobi(F[idx, :3, :] if kind == "parallel" else F[idx, 3:, :])
                rest, null = V[..., :, :3], V[..., :, 3:]
            space = CandidateSpace(kind, n, s, t, slot_of, kinds, objective, pd, F[idx], P[idx], scale[idx],
                                   fixed_cols, B, null, rest, T.centre[idx] if pd else None,
                                   T.ell[idx] if pd else None)
            retry += _sample_block(space, idx, seeds, samples, r, M_side, F_pinv, T.tau, out)
    for i in sorted(retry):  # the single call: its design, or its error's words
        try:
            result = synthesize6(target6(matrices[i], form, rank), kind, n, letters, objective, int(seeds[i]),
                                 samples)
        except CsynthError as exc:
            out.fail(i, exc)
            continue
        out.design(i, result.designs[0].elements, result.designs[0].degeneracy, result.designs[0].epsilon,
                   result.screws)
    return out.stack(kind, seeds)


def _sample_block(space, idx, seeds, samples, r, M_side, F_pinv, tau, out):
    """The sampler on the specs ``idx`` (one CandidateSpace): rounds of ``samples`` candidates in
    the single call's chunks while a spec has none admissible, the best of each (the largest score,
    the first drawn of ties), its elements and ε; the specs to retry by the single call (none
    admissible, ε > τ, a zero column) returned."""
    n, t = space.n, space.t
    nl = n - space.s - t
    G = idx.size
    rngs = [np.random.default_rng(int(seeds[i])) for i in idx]
    chunk = candidate_chunk(n, r)
    best = np.full(G, -np.inf)
    best_deg = np.zeros(G)
    best_U = np.zeros((G, r, n))
    found = np.zeros(G, bool)
    active = np.arange(G)
    for _ in range(_ROUNDS):
        drawn = 0
        while drawn < samples:
            count = min(chunk, samples - drawn)
            draws = [draw_candidates(rngs[k], count, n, r, t, nl) for k in active]
            stacked = {key: np.stack([d[key] for d in draws]) for key in draws[0]}
            sub = _subspace(space, active)
            U, score, ok, degeneracy = candidates(sub, stacked)
            k = np.argmax(score, axis=1)
            rows = np.arange(active.size)
            top = score[rows, k]
            better = ok[rows, k] & (top > best[active])
            hit = active[better]
            best[hit], best_deg[hit], best_U[hit] = top[better], degeneracy[rows, k][better], U[rows, k][better]
            found[hit] = True
            drawn += count
        active = np.flatnonzero(~found)
        if not active.size:
            break
    done = np.flatnonzero(found)
    retry = [int(idx[k]) for k in np.flatnonzero(~found)]
    if not done.size:
        return retry
    spec = idx[done]
    X = matmul_n(space.F[done], best_U[done])
    screw_slots = np.array([k == "screw" for k in space.kinds])
    far_slots = np.array([k == "far" for k in space.kinds])
    code, value, axis, point, pitch = column_arrays(X, space.kind, space.scale[done], screw_slots, far_slots)
    delta = matrix_n(value, screws_n(space.kind, code, axis, point, pitch)) - M_side[spec]
    epsilon = sym_norm_n(congruence_n(F_pinv[spec], 0.5 * (delta + transpose(delta))))
    good = (epsilon <= tau[spec]) & np.all(code > 0, axis=1)
    names = np.array(ELEMENT_CODES[space.kind], dtype=object)
    for j in np.flatnonzero(good):
        out.row(int(spec[j]), names[code[j]], value[j], axis[j], point[j], pitch[j], best_deg[done[j]],
                epsilon[j], space.s)
    return retry + [int(i) for i in spec[~good]]


def _subspace(space, rows):
    """The CandidateSpace of some of its specs."""
    pick = (lambda a: None if a is None else a[rows])
    return CandidateSpace(space.kind, space.n, space.s, space.t, space.slot_of, space.kinds, space.objective,
                          space.positive_definite, space.F[rows], space.P[rows], space.scale[rows],
                          space.fixed_cols[rows], space.B[rows], pick(space.null), pick(space.rest),
                          pick(space.centre), pick(space.ell))


class _Outcome:
    """The stack's arrays, filled spec by spec (rows) or from the single call's elements."""

    def __init__(self, S, n):
        self.ok = np.zeros(S, bool)
        self.messages = np.full(S, None, dtype=object)
        self.errors = [None] * S
        self.kinds = np.full((S, n), None, dtype=object)
        self.values = np.full((S, n), np.nan)
        self.axes = np.full((S, n, 3), np.nan)
        self.points = np.full((S, n, 3), np.nan)
        self.pitches = np.full((S, n), np.nan)
        self.degeneracy = np.full(S, np.nan)
        self.epsilon = np.full(S, np.nan)
        self.screws = np.full(S, -1)

    def fail(self, i, error):
        self.errors[i], self.messages[i] = error, str(error)

    def row(self, i, kinds, values, axes, points, pitches, degeneracy, epsilon, screws):
        self.ok[i] = True
        self.kinds[i], self.values[i], self.axes[i], self.points[i], self.pitches[i] = kinds, values, axes, points, pitches
        self.degeneracy[i], self.epsilon[i], self.screws[i] = degeneracy, epsilon, screws

    def design(self, i, elements, degeneracy, epsilon, screws):
        self.row(i, [e.kind for e in elements], [e.value for e in elements], [e.axis for e in elements],
                 [(np.nan,) * 3 if e.point is None else e.point for e in elements], [e.pitch for e in elements],
                 degeneracy, epsilon, screws)

    def stack(self, kind, seeds):
        return Stack6(kind, self.ok, self.messages, self.errors, self.kinds, self.values, self.axes, self.points,
                      self.pitches, self.degeneracy, self.epsilon, self.screws, np.asarray(seeds))
