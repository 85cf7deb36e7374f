"""Synthesis of a five-component mechanism, once for both kinds (Secs. 5.1–5.3).

:func:`synthesize` takes the target in the kind's own form (C for a serial mechanism, K for a
parallel one), up to two fixed elements (unit screws in the given frame) and, optionally,
explicit construction choices; it works in the whitened frame of the target (``frames``),
draws candidates in bulk (``sampler``), keeps the best-spread admissible one and maps it back.
Stacks of targets ``(..., 3, 3)`` go through the same code; one failing element never aborts
a stack (its ``ok`` is False and its ``messages`` entry says why).
"""
from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, field

import numpy as np

from . import objectives, sampler
from .duality import ElementKind
from .errors import NoMechanismError, SpecError
from .compensated import two_product
from .frames import Normalization, assess_behaviours, normalization
from .linalg3 import norm
from .realization import TRIPLES, triple_dets, values_and_residual
from .workspace import Workspace

__all__ = ["Synthesis", "synthesize", "ROUNDS", "NEAR_COINCIDENT", "INCIDENCE_TOL"]

# Candidates per spec in successive rounds; a spec moves on only while no candidate of the
# previous round was acceptable.  16 suffice for nearly every spec in the envelope.
ROUNDS = (16, 256, 4096)
# DESIGN.md: fixed components closer than this (whitened, ℓ = 1) waive the degeneracy bar.
NEAR_COINCIDENT = 0.05
# DESIGN.md: incidence / equality tolerance, in ℓ in the whitened frame.
INCIDENCE_TOL = 1e-9
# Fixed components farther than this from the centre (whitened, in ℓ) are beyond what double
# precision synthesizes: their values would be ~1/R² of the others (README, numerical limits).
FIXED_REACH_LIMIT = 1e6


@dataclass
class Synthesis:
    """Result of :func:`synthesize`; arrays carry the target's leading shape.

    Attributes
    ----------
    kind : ElementKind
    target : (..., 3, 3) symmetric target in the kind's form
    elements : (..., 5, 3) unit elements, rows in name order (J1..J5 / S1..S5)
    values : (..., 5) compliances (rad/(N·length)) or stiffnesses (N/length)
    fixed : (5,) bool, which names were fixed
    ok : (...) bool;  messages : (...) object array, None where ok
    degeneracy : (...) smallest whitened triple determinant
    residual : (...) double-precision bound of ε (whitened Frobenius norm; the exact ε is ``accuracy.exact_error``)
    warnings : the warnings (strings) of a single call; a stack's: one list per element (C order)
    construction : a single call's construction items (whitened; None without ``construction=``);
        a stack's: one per element

    A single call (a ``(3, 3)`` target) carries plain Python scalars — ``ok`` a ``bool``,
    ``messages`` ``None`` or a ``str``, ``degeneracy`` / ``residual`` ``float``, ``seeds`` ``int`` —
    and ``(5, 3)`` / ``(5,)`` arrays; a stack keeps its leading shape everywhere.
    """

    kind: ElementKind
    target: np.ndarray
    elements: np.ndarray
    values: np.ndarray
    fixed: np.ndarray
    ok: np.ndarray
    messages: np.ndarray
    degeneracy: np.ndarray
    residual: np.ndarray
    seeds: np.ndarray
    element_warnings: list = field(default_factory=list)  # one list per element (C order)
    element_constructions: list = field(default_factory=list)  # one dict or None per element
    errors: list = field(default_factory=list)
    single: bool = False

    @property
    def warnings(self):
        return self.element_warnings[0] if self.single else self.element_warnings

    @property
    def construction(self):
        if self.single:
            return self.element_constructions[0] if self.element_constructions else None
        return self.element_constructions

    def take(self, i: int):
        """Element ``i`` of a one-dimensional stack, as a single result of the same class."""
        import copy

        one = copy.copy(self)
        for name in ("target", "elements", "values", "ok", "messages", "degeneracy", "residual", "seeds"):
            setattr(one, name, getattr(self, name)[i])
        one.element_warnings = [self.element_warnings[i]]
        one.element_constructions = [self.element_constructions[i]] if self.element_constructions else []
        one.errors = [self.errors[i]]
        one._normalization = _subset(self._normalization, [i])
        one._whitened = tuple(a[[i]] for a in self._whitened)
        one._as_single()
        return one

    def _as_single(self):
        """Plain Python scalars for a single call's per-element fields."""
        self.single = True
        self.ok = bool(self.ok)
        message = np.asarray(self.messages, dtype=object).reshape(-1)[0]
        self.messages = None if message is None else str(message)
        self.degeneracy = float(self.degeneracy)
        self.residual = float(self.residual)
        self.seeds = int(np.asarray(self.seeds, dtype=object)[()])


def _seeds(seed, lead):
    """Per-element seeds as Python ints (any size: ``numpy.random.default_rng`` takes them all)."""
    count = int(np.prod(lead, dtype=int))
    if isinstance(seed, (bool, np.bool_)):
        raise SpecError("seed must be a non-negative integer", "seed")
    if isinstance(seed, (int, np.integer)):
        if seed < 0:
            raise SpecError("seed must be a non-negative integer", "seed")
        return np.array([int(seed) + i for i in range(count)], dtype=object).reshape(lead)
    arr = np.asarray(seed)
    items = arr.reshape(-1).tolist()
    if arr.shape != tuple(lead) or not all(isinstance(x, int) and not isinstance(x, bool) and x >= 0
                                           for x in items):
        raise SpecError(f"seed must be a non-negative integer or an integer array of shape {tuple(lead)}", "seed")
    return np.array(items, dtype=object).reshape(lead)


def _assign_free_names(kind: ElementKind, E_raw, E_w, fixed_names):
    """Which slot takes each name: fixed components keep theirs; free ones take the rest.

    Rule: serial — the assignment giving the shortest chain J1→…→J5 (sum of link lengths); a
    chain and its reverse are equally long, so among chains within a relative 1e-9 of the
    shortest the one whose J1 has the smallest whitened x wins (the whitened frame does not
    move with the given frame, so the choice is the same in any frame and units);
    parallel — free springs in order of axis angle in [0, π).  ``E_raw`` is ``(S, 5, 3)`` in
    slot order (fixed first); returns ``(S, 5)``: slot index for J1..J5 / S1..S5.
    """
    S = E_raw.shape[0]
    k = len(fixed_names)
    names = list(kind.names)
    free_idx = [i for i, nm in enumerate(names) if nm not in fixed_names]
    base = np.zeros(5, dtype=int)
    for slot, nm in enumerate(fixed_names):
        base[names.index(nm)] = slot
    if kind.element == "point":
        pts = np.stack([-E_raw[..., 1], E_raw[..., 0]], axis=-1)  # (S, 5, 2)
        table, links = _chain_tables(tuple(base.tolist()), tuple(free_idx), k)
        diff = pts[:, :, None, :] - pts[:, None, :, :]
        dist = np.sqrt(diff[..., 0] ** 2 + diff[..., 1] ** 2).reshape(S, 25)
        length = dist[:, links].sum(-1)  # (S, P)
        tied = length <= length.min(axis=1, keepdims=True) * (1.0 + 1e-9)
        first_x = -E_w[..., 1][:, table[:, 0]]  # whitened x of the joint taking J1, (S, P)
        return table[np.argmin(np.where(tied, first_x, np.inf), axis=1)]
    order = np.tile(base, (S, 1))
    order[:, free_idx] = np.argsort(_angle_ranks(E_raw[:, k:, :2]), axis=-1, kind="stable") + k
    return order


def _angle_ranks(d):
    """Rank of each direction ``d`` ``(S, m, 2)`` by its angle in [0, π) (a line's direction up
    to sign), ties by index: the number of directions before it.  Decided by the signs of cross
    products, formed with error-free products (no ``arctan2``, whose last bits depend on the
    CPU's SIMD kernels), so the order is the same on every machine."""
    flip = (d[..., 1] < 0) | ((d[..., 1] == 0) & (d[..., 0] < 0))
    d = np.where(flip[..., None], -d, d)
    a, b = d[:, :, None, :], d[:, None, :, :]  # a: direction j, b: direction i
    p, e = two_product(a[..., 0], b[..., 1])
    q, f = two_product(a[..., 1], b[..., 0])
    cross = (p - q) + (e - f)  # sign of a × b: > 0 when j's angle is smaller than i's
    m = d.shape[1]
    earlier = np.arange(m)[:, None] < np.arange(m)[None, :]
    before = (cross > 0) | ((cross == 0) & earlier)
    return before.sum(axis=1)


# _TRIPLES_WITH[i]: which of the ten triples contain slot i (10,)
_TRIPLES_WITH = np.array([[i in t for t in TRIPLES] for i in range(5)])
_TRIPLES_WITH.setflags(write=False)


@functools.lru_cache(maxsize=None)
def _chain_tables(base, free_idx, k):
    """Every assignment of the free slots to the free names, ``(P, 5)``, and the index of each
    of its four links in a flattened 5×5 distance table, ``(P, 4)``."""
    perms = np.array(list(itertools.permutations(range(k, 5))))  # (P, 5-k)
    table = np.tile(np.array(base), (len(perms), 1))
    table[:, list(free_idx)] = perms
    table.setflags(write=False)
    links = table[:, :-1] * 5 + table[:, 1:]
    links.setflags(write=False)
    return table, links


def _fixed_whitened(kind, n_flat, fixed_raw):
    """Fixed raw unit elements (k, 3) -> whitened unit elements (S, k, 3)."""
    B = kind.element_map(n_flat)
    return kind.unit(np.einsum("sij,kj->ski", B, fixed_raw))


def _fixed_gap(fw):
    """Whitened distance between two fixed unit elements (up to sign), ``(S,)``."""
    a, b = fw[:, 0], fw[:, 1]
    return np.minimum(norm(a - b), norm(a + b))


def synthesize(kind: ElementKind, M, fixed=None, construction=None, seed=0, *, workspace=None,
               min_spring_length=None, objective=None, samples=None, designs=1) -> Synthesis:
    """Synthesize mechanisms realizing ``M`` (``(3, 3)`` or a stack ``(..., 3, 3)``).

    Parameters
    ----------
    kind : duality.SERIAL or duality.PARALLEL
    M : array_like, target in ``kind.form``
    fixed : dict name -> unit element (3,) in the given frame (at most two)
    construction : dict of explicit choices by role name (see ``explicit``), or None
    seed : int, or int array of the leading shape
    workspace : workspace.Workspace, optional — where components may go
    min_spring_length : attachment points at least this far apart (parallel; default ℓ/4)
    objective : None (``"spread"``), ``"compact"``, ``"balanced"`` or ``"robust"`` (``objectives``)
    samples : candidate budget per round (default 16, then 256 and 4096; 256 with an objective
              or a workspace)
    designs : with a single target, return this many best distinct designs as a stack

    Single targets raise :class:`CsynthError` subclasses; stacks report per element.
    """
    _check_options(objective, samples, designs, min_spring_length, workspace, construction)
    M = np.asarray(M, dtype=float)
    if designs > 1:
        if M.ndim != 2:
            raise SpecError("designs > 1 needs a single target", "designs")
        M = np.broadcast_to(M, (designs, 3, 3)).copy()
        seed = np.array([int(seed)] * designs, dtype=object)
    if M.ndim < 2 or M.shape[-2:] != (3, 3):
        raise SpecError(f"expected a 3x3 matrix or a stack (..., 3, 3), got shape {M.shape}", kind.form)
    single = M.ndim == 2
    lead = M.shape[:-2]
    seeds = _seeds(seed, lead).reshape(-1)
    flat = M.reshape(-1, 3, 3)
    S = flat.shape[0]
    fixed = dict(fixed or {})
    fixed_names = list(fixed)
    for nm in fixed_names:
        if nm not in kind.names:
            raise SpecError(f"unknown {'joint' if kind.element == 'point' else 'spring'} "
                            f"(expected {kind.names[0]}..{kind.names[-1]})", f"fixed.{nm}")
    if len(fixed_names) > 2:
        raise SpecError("at most two components can be fixed (Section 5.3)", "fixed")
    fixed_raw = np.array([fixed[nm] for nm in fixed_names], float).reshape(-1, 3)

    # Validation, element by element (a stack never aborts on one bad element).
    sym, errors, n, tau = assess_behaviours(flat, kind.form)
    bad = np.array([e is not None for e in errors], dtype=bool)
    if bad.any():
        sym[bad] = np.diag([1.0, 1.0, 1.0])
        n = normalization(sym, kind.form)
    if single and errors[0] is not None:
        raise errors[0]

    M_w = n.whitened  # B sym Bᵀ, computed at the centre (frames.normalization)
    fw = _fixed_whitened(kind, n, fixed_raw)  # (S, k, 3)
    with np.errstate(all="ignore"):
        reach = (norm(fw[..., :2]) if kind.element == "point"
                 else np.abs(fw[..., 2])) if fw.shape[1] else np.zeros((S, 0))
    for s, j in zip(*np.nonzero(~(reach <= FIXED_REACH_LIMIT))):
        if errors[s] is None:
            errors[s] = NoMechanismError(
                f"{fixed_names[j]} lies {reach[s, j]:.3g} characteristic lengths from the centre (whitened): "
                f"beyond the {FIXED_REACH_LIMIT:.0e} ℓ that double precision can synthesize", f"fixed.{fixed_names[j]}")
    if single and errors[0] is not None:
        raise errors[0]
    fw = np.where(np.isfinite(fw), fw, 0.0)
    waived = np.zeros(S, bool)
    if len(fixed_names) == 2:
        gap = _fixed_gap(fw)
        for s in np.nonzero(gap <= INCIDENCE_TOL)[0]:
            if errors[s] is None:
                errors[s] = SpecError(f"{fixed_names[0]} and {fixed_names[1]} coincide", "fixed")
        if single and errors[0] is not None:
            raise errors[0]
        waived = gap < NEAR_COINCIDENT
    if objective == "spread":
        objective = None
    if workspace is not None:
        _check_workspace(kind, workspace, min_spring_length, n, fixed_names, fixed_raw, errors)
        if single and errors[0] is not None:
            raise errors[0]
    warnings = [[] for _ in range(S)]
    for s in np.nonzero(waived)[0]:
        warnings[s].append(f"fixed {fixed_names[0]} and {fixed_names[1]} are within "
                           f"{NEAR_COINCIDENT} ℓ of each other: the degeneracy bar is waived")

    if construction is not None:
        from .explicit import complete_construction  # the paper's route with user choices

        E_w, items, user_chose_all = complete_construction(
            kind, M_w, n, fixed_names, fw, construction, seeds, errors,
            np.arange(S) if designs > 1 else None)
        if designs > 1 and user_chose_all:
            raise SpecError(f"{designs} designs asked, but the construction fixes every choice: "
                            "there is only one design", "designs")
        slot_fixed = {nm: kind.names.index(nm) for nm in fixed_names}
    else:
        objectives.check_budget(designs * sum(Selection(objective, workspace, None, samples).rounds), workspace, errors)
        ranks = np.arange(S) if designs > 1 else np.zeros(S, dtype=int)
        E_w, items = _free_synthesis(kind, M_w, n, fw, seeds, waived, errors,
                                     Selection(objective, workspace, min_spring_length, samples, ranks))
        slot_fixed = {nm: i for i, nm in enumerate(fixed_names)}
        user_chose_all = False
    if single and errors[0] is not None:
        raise errors[0]

    # Back to the given frame as unit elements; fixed ones are copied verbatim.
    B_inv = kind.element_map_inv(n)
    E_raw = kind.unit(np.einsum("sij,smj->smi", B_inv, E_w))
    for nm, slot in slot_fixed.items():
        E_raw[:, slot] = fixed_raw[fixed_names.index(nm)]
    if construction is None:
        order = _assign_free_names(kind, E_raw, E_w, fixed_names)
        E_raw = np.take_along_axis(E_raw, order[..., None], axis=1)
        E_w = np.take_along_axis(E_w, order[..., None], axis=1)
    fixed_mask = np.array([nm in fixed for nm in kind.names])

    # Values from the final elements by a least-squares solve in the whitened frame.
    scale = np.trace(M_w, axis1=-2, axis2=-1)[:, None, None]
    Ew_final = np.einsum("sij,smj->smi", kind.element_map(n), E_raw)
    good = np.array([e is None for e in errors], dtype=bool)
    safe_E = np.where(good[:, None, None], Ew_final, np.eye(3)[[0, 1, 2, 0, 1]] + 1.0)
    safe_M = np.where(good[:, None, None], M_w / scale, np.eye(3))
    v, residual = values_and_residual(safe_M, safe_E)
    v = v * scale[:, :, 0]
    deg = triple_dets(kind.unit(Ew_final))
    if len(fixed_names) == 2:
        i0, i1 = (kind.names.index(nm) for nm in fixed_names)
        both = _TRIPLES_WITH[i0] & _TRIPLES_WITH[i1]
        deg = np.where(waived[:, None] & both, np.inf, deg)
    worst_triple = deg.argmin(-1)
    deg = deg.min(-1)
    good = np.array([e is None for e in errors], dtype=bool)
    positive = np.all(v > 0, axis=-1)
    accurate = residual <= tau
    spread = (deg >= sampler.DEGENERACY_MIN) | waived
    for s in np.nonzero(good & ~(positive & accurate & spread))[0]:
        if not positive[s]:
            bad = [f"{kind.names[i]} = {v[s, i]:.3g}" for i in range(5) if not v[s, i] > 0]
            errors[s] = NoMechanismError("no admissible mechanism: the final values are not all "
                                         "positive (" + ", ".join(bad) + ")")
        elif not accurate[s]:
            errors[s] = NoMechanismError(f"no admissible mechanism: realization error {residual[s]:.2e} "
                                         f"exceeds the tolerance {tau[s]:.2e}")
        elif user_chose_all:
            trio = ", ".join(kind.names[i] for i in TRIPLES[worst_triple[s]])
            shape = "collinear or coincident" if kind.element == "point" else "concurrent or parallel"
            level = "≈ 0" if deg[s] < 1e-12 else f"{deg[s]:.2e}"
            warnings[s].append(f"degenerate configuration: {trio} are {shape} (degeneracy {level} < "
                               f"{sampler.DEGENERACY_MIN}); the chosen construction is singular "
                               "(Section 5.3): values are unique but some Eq. 25/26 pairings are 0/0")
        else:
            errors[s] = NoMechanismError(f"no admissible mechanism: degeneracy {deg[s]:.2e} "
                                         f"below {sampler.DEGENERACY_MIN}")
    if single and errors[0] is not None:
        raise errors[0]
    ok = np.array([e is None for e in errors], dtype=bool)
    messages = np.array([None if e is None else str(e) for e in errors], dtype=object)
    nan = ~ok
    E_raw[nan] = np.nan
    v[nan] = np.nan
    if construction is None:
        items = [None] * S
    result = Synthesis(
        kind=kind,
        target=sym.reshape(M.shape),
        elements=E_raw.reshape(*lead, 5, 3),
        values=v.reshape(*lead, 5),
        fixed=fixed_mask,
        ok=ok.reshape(lead),
        messages=messages.reshape(lead),
        degeneracy=np.where(ok, deg, np.nan).reshape(lead),
        residual=np.where(ok, residual, np.nan).reshape(lead),
        seeds=seeds.reshape(lead),
        element_warnings=warnings,
        element_constructions=items,
        errors=errors,
    )
    result._normalization = n  # for construction records
    result._whitened = (M_w, Ew_final)
    if single:
        result._as_single()
    return result


def plain_workspace(options: dict) -> dict:
    """``options`` with a spec-form ``workspace`` (plain data, as in a spec file) made a
    :class:`~compliance_synth.workspace.Workspace` (:meth:`Workspace.from_spec`)."""
    if isinstance(options.get("workspace"), dict):
        return {**options, "workspace": Workspace.from_spec(options["workspace"])}
    return options


def _is_int(x):
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _check_options(objective, samples, designs, min_spring_length, workspace, construction):
    """The keyword options as the spec schema checks them (``schemas/spec.py``): a SpecError naming
    the option, never a numpy error from deep inside."""
    if objective is not None and objective not in objectives.OBJECTIVES:
        raise SpecError(f"unknown objective {objective!r} (expected one of {', '.join(objectives.OBJECTIVES)})",
                        "objective")
    if samples is not None and not (_is_int(samples) and 1 <= samples <= 1_000_000):
        raise SpecError(f"must be an integer from 1 to 1000000, got {samples!r}", "samples")
    if not (_is_int(designs) and designs >= 1):
        raise SpecError(f"must be a positive integer, got {designs!r}", "designs")
    if min_spring_length is not None:
        ok = isinstance(min_spring_length, (int, float, np.integer, np.floating)) and not isinstance(
            min_spring_length, (bool, np.bool_))
        if not (ok and np.isfinite(min_spring_length) and min_spring_length > 0):
            raise SpecError(f"must be a positive finite length, got {min_spring_length!r}",
                            "min_spring_length")
    if workspace is not None and not isinstance(workspace, Workspace):
        raise SpecError("expected a compliance_synth.workspace.Workspace (box, disk or polygon) or a spec's "
                        f"workspace data ({{box: ...}}, {{disk: ...}} or {{polygon: ...}}), got "
                        f"{type(workspace).__name__}", "workspace")
    if construction is not None and not isinstance(construction, dict):
        raise SpecError(f"expected a mapping of role names to choices, got {type(construction).__name__}",
                        "construction")
    if construction is not None and (workspace is not None or objective not in (None, "spread")
                                     or samples is not None):
        raise SpecError("explicit construction choices cannot be combined with a workspace, objective "
                        "or samples (those steer the sampler)", "construction")


@dataclass
class Selection:
    """How the free sampler chooses among admissible candidates (``objectives``)."""

    objective: str | None = None
    workspace: object = None
    min_spring_length: float | None = None
    samples: int | None = None
    ranks: np.ndarray | None = None

    @property
    def rounds(self):
        if self.samples is not None:
            return (int(self.samples), 8 * int(self.samples))
        if self.objective is not None or self.workspace is not None:
            return (256, 2048)
        return ROUNDS


def _free_synthesis(kind, M_w, n, fw, seeds, waived, errors, selection):
    """Tight-frame candidates, the best acceptable kept (``sampler``, ``objectives``).

    Returns the chosen whitened unit elements ``(S, 5, 3)``, slots in fixed-first order.
    """
    S = M_w.shape[0]
    k = fw.shape[1]
    scale = np.trace(M_w, axis1=-2, axis2=-1)[:, None, None]
    Mn = M_w / scale
    free_mask = np.arange(5) >= k
    both = None
    if k == 2:
        both = _TRIPLES_WITH[0] & _TRIPLES_WITH[1]
    rngs = [np.random.default_rng(int(sd)) for sd in seeds]
    chosen = np.full((S, 5, 3), np.nan)
    pending = np.array([errors[s] is None for s in range(S)])
    ranks = selection.ranks if selection.ranks is not None else np.zeros(S, dtype=int)
    fullrank = selection.objective is not None or selection.workspace is not None
    for count in selection.rounds:
        idx = np.nonzero(pending)[0]
        if idx.size == 0:
            break
        gauss = np.empty((idx.size, count, 5, 3))
        unif = np.empty((idx.size, count, 2))
        for j, s in enumerate(idx):
            rngs[s].standard_normal(out=gauss[j])
            rngs[s].random(out=unif[j])
        E, v = sampler.free_candidates(Mn[idx], fw[idx], gauss, unif)
        Eu = kind.unit(E)
        w = None if both is None else (waived[idx][:, None, None] & both)
        # Scoring only ranks candidates and compares with DEGENERACY_MIN: single precision suffices.
        sc, deg = sampler.score(kind, Eu.astype(np.float32), free_mask, w)
        acceptable = (deg >= sampler.DEGENERACY_MIN) | waived[idx][:, None]
        if fullrank:
            sub = _subset(n, idx)
            acceptable &= objectives.within_workspace(kind, sub, E, selection.workspace,
                                                      selection.min_spring_length)
            if selection.objective is not None:
                sc = objectives.metric(selection.objective, kind, sub, Mn[idx], E, v,
                                       selection.workspace, selection.min_spring_length)
        sc = np.where(acceptable, sc, -np.inf)
        order = np.argsort(-sc, axis=1, kind="stable")
        pick = np.take_along_axis(order, np.minimum(ranks[idx], count - 1)[:, None], axis=1)[:, 0]
        ok = np.isfinite(np.take_along_axis(sc, pick[:, None], axis=1)[:, 0])
        chosen[idx[ok]] = np.take_along_axis(Eu, pick[:, None, None, None], axis=1)[:, 0][ok]
        pending[idx[ok]] = False
    for s in np.nonzero(pending)[0]:
        where = " inside the workspace" if selection.workspace is not None else ""
        why = ""
        if selection.workspace is not None:
            ws = selection.workspace
            size = (2 * ws.scale if ws.kind == "disk" else ws.scale) / float(n.ell[s])
            if kind.element == "point":
                why = ("; the five joints must lie in it around the compliance centre with all "
                       "compliances positive (Eq. 21, Sec. 4.4)")
            else:
                why = ("; each spring needs both attachment points in it, at least the minimum spring "
                       "length apart, with all five stiffnesses positive (Eq. 24)")
            why += (f"; the workspace measures {size * float(n.ell[s]):.3g} across [{size:.3g} ℓ, "
                    f"ℓ = {float(n.ell[s]):.3g}]")
        elif k:
            why = " (the fixed components leave too little room)"
        errors[s] = NoMechanismError(
            f"no admissible non-degenerate mechanism{where} found in {sum(selection.rounds)} candidates"
            + why + (f" (design {ranks[s] + 1})" if ranks[s] else ""))
    return chosen, None


def _check_workspace(kind, workspace, min_spring_length, n, fixed_names, fixed_raw, errors):
    """Fixed components must lie in the workspace (exit 2); Section 4.4 shortcut (exit 3)."""
    from .objectives import DEFAULT_SPRING_LENGTH, spring_attachments
    from .screws import line_from_wrench, point_from_twist

    longest = workspace.diameter
    for s in range(len(errors)):
        if errors[s] is not None:
            continue
        if kind.element == "line" and min_spring_length is not None and min_spring_length > longest:
            errors[s] = NoMechanismError(
                f"min_spring_length {min_spring_length:.6g} is longer than any segment inside the "
                f"workspace (the longest measures {longest:.6g} [{longest / float(n.ell[s]):.3g} ℓ]): "
                "no spring can have both attachments in it; enlarge the workspace or shorten the springs",
                "min_spring_length")
            continue
        for nm, e in zip(fixed_names, fixed_raw):
            if kind.element == "point":
                if not workspace.contains(point_from_twist(e)):
                    errors[s] = SpecError("outside the workspace", f"fixed.{nm}")
            else:
                p, d = line_from_wrench(e)
                min_len = (DEFAULT_SPRING_LENGTH * n.ell[s] if min_spring_length is None
                           else min_spring_length)
                _, ok = spring_attachments(p, d, n.ell[s], workspace, min_len)
                if not ok:
                    errors[s] = SpecError(f"the axis crosses the workspace over less than the minimum "
                                          f"spring length {min_len:.6g}", f"fixed.{nm}")
        if errors[s] is None and kind.element == "point" and not workspace.hull_contains(n.centre[s]):
            x, y = n.centre[s]
            errors[s] = NoMechanismError(
                f"the compliance centre ({x + 0.0:.6g}, {y + 0.0:.6g}) lies outside the workspace; a realization "
                "needs it inside the joints' convex hull (Section 4.4)", "workspace")


def _subset(n: Normalization, idx):
    """The normalization of a subset of specs."""
    return Normalization(*(getattr(n, f)[idx] for f in n.__dataclass_fields__))
