"""Synthesis of a five-component mechanism, once for both kinds (Secs. 5.1–5.3).

:func:`synthesize` takes the target in the kind's own form (C for a serial mechanism, K for a
parallel one), up to two fixed elements (unit screws in the given frame) and, optionally,
explicit construction choices; it works in the whitened frame of the target (``frames``),
draws candidates in bulk (``sampler``), keeps the best-spread admissible one and maps it back.
Stacks of targets ``(..., 3, 3)`` go through the same code; one failing element never aborts
a stack (its ``ok`` is False and its ``messages`` entry says why).
"""
from __future__ import annotations

import dataclasses
import functools
import itertools
from dataclasses import dataclass, field

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL, ElementKind
from compliance_synth.behaviour.frames import Normalization
from compliance_synth.behaviour.mixes import LETTERS
from compliance_synth.behaviour.rank import ranked_target
from compliance_synth.behaviour.realization import triple_dets, triples, values_and_residual, whitened_residual
from compliance_synth.behaviour.target import Target, assess_target
from compliance_synth.design.mechanism import from_synthesis
from compliance_synth.design.options import COMPONENTS, SynthesisOptions, check_workspace, fixed_outside
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.geometry.screws import point_from_twist, twist_from_point
from compliance_synth.numerics.linalg3 import norm
from compliance_synth.synthesis import objectives, sampler
from compliance_synth.synthesis.choice import AT_INFINITY_TYPE, ROUNDS, Selection, choose_free, rounds_of
from compliance_synth.synthesis.mix_choice import allows_choice, choose_mix
from compliance_synth.synthesis.naming import assign_free_names
from compliance_synth.synthesis.typed import TYPE_NAMES, ranked_elements, typed_elements, typed_slots
from compliance_synth.tolerances import DEGENERACY_SHOWN_ZERO, INCIDENCE_TOL, NEAR_COINCIDENT, REACH_LIMIT

__all__ = ["Synthesis", "SynthesisStack", "fields_of", "synthesize", "ROUNDS", "NEAR_COINCIDENT", "INCIDENCE_TOL",
           "COMPONENTS"]


class _Derived:
    """What a single result and a stack derive alike from their fields."""

    @property
    def names(self):
        """Component names in row order (``J1..Jn`` / ``S1..Sn``)."""
        return self.kind.names_of(self.elements.shape[-2])

    @property
    def min_clearance(self):
        """The clearance its conflicts are judged by, length units (None: the default)."""
        return None if self.options is None or self.options.min_clearance is None else float(self.options.min_clearance)

    @property
    def avoid_crossings(self) -> bool:
        return bool(self.options is not None and self.options.avoid_crossings)


@dataclass(frozen=True, eq=False)
class Synthesis(_Derived):
    """The result of :func:`synthesize` for one target.

    ``n`` below is the number of components (``components=``, 3 to 8; the paper's 5).  A single
    call either returns this or raises (:class:`~compliance_synth.errors.SpecError`,
    :class:`~compliance_synth.errors.NoMechanismError`); a stack returns a :class:`SynthesisStack`.

    Attributes
    ----------
    kind : ElementKind
    target : ndarray, shape (3, 3)
        The symmetric target in the kind's form.
    elements : ndarray, shape (n, 3)
        Unit elements, rows in name order (J1..Jn / S1..Sn).
    values : ndarray, shape (n,)
        Compliances (rad/(N·length)) or stiffnesses (N/length).
    fixed : ndarray of bool, shape (n,)
        Which names were fixed.
    degeneracy : float
        The smallest whitened triple determinant.
    residual : float
        Double-precision bound of ε (whitened Frobenius norm; the exact ε is ``accuracy.exact_error``).
    seed : int
        The seed it was drawn with.
    warnings : tuple of str
    construction : dict or None
        The construction items (whitened) of an explicit construction; None without ``construction=``.
    normalization : frames.Normalization
        Of the target (shape ``()``).
    tau : float
        The target's tolerance τ.
    whitened : tuple
        ``(M_w (3, 3), the final elements in the whitened frame (n, 3))``.
    given_points : dict
        Parallel: the fixed springs' points as given.
    attachments : ndarray, shape (n, 2, 2), or None
        Parallel: each spring's two attachment points, computed once with the final geometry
        (:func:`sliding.mounted_attachments`); None for a chain.
    options : options.SynthesisOptions
        What produced it (recorded as its Mechanism's settings).
    types : tuple of str or None
        Each slot's component type (``"revolute"`` / ``"prismatic"``, ``"line"`` / ``"torsional"``)
        of a synthesis with ``types`` that has a slot at infinity; None: every slot of the finite
        type (revolute joints, line springs).  A prismatic element is ``[nx, ny, 0]`` with
        ``|n| = 1``, a torsional one ``[0, 0, 1]`` (Eqs. 1, 4).
    rank : int or None
        The target's declared rank when 1 or 2 (:mod:`compliance_synth.behaviour.rank`; then
        ``normalization`` and ``whitened`` are None, ``tau`` is τ_r and ``residual`` ε); None: 3.
    """

    kind: ElementKind
    target: np.ndarray
    elements: np.ndarray
    values: np.ndarray
    fixed: np.ndarray
    degeneracy: float
    residual: float
    seed: int
    warnings: tuple
    construction: dict | None
    normalization: Normalization
    tau: float
    whitened: tuple
    given_points: dict = field(default_factory=dict)
    attachments: np.ndarray | None = None
    options: SynthesisOptions | None = None
    types: tuple | None = None
    rank: int | None = None

    ok = True  # a single call that returns has succeeded (a failure raises)

    @functools.cached_property
    def mechanism(self):
        """The :class:`~compliance_synth.design.mechanism.Mechanism` of this result (its own target, its
        options as settings, no units; :func:`mechanism.from_synthesis` takes others)."""

        return from_synthesis(self)

    @property
    def target_object(self):
        """The target as a :class:`~compliance_synth.behaviour.target.Target` (its normalization, once)."""
        return Target(np.asarray(self.target, float), self.kind.form, self.normalization, np.asarray(self.tau))


@dataclass(frozen=True, eq=False)
class SynthesisStack(_Derived):
    """The result of :func:`synthesize` for a stack of targets ``(..., 3, 3)`` (or ``designs > 1``):
    every array carries the stack's leading shape; one failing element never aborts the stack.

    Attributes
    ----------
    kind : ElementKind
    target : ndarray, shape (..., 3, 3)
    elements : ndarray, shape (..., n, 3)
        NaN for an element that failed.
    values : ndarray, shape (..., n)
    fixed : ndarray of bool, shape (n,)
    ok : ndarray of bool, shape (...)
    messages : ndarray of object, shape (...)
        Why an element failed; None where ok.
    degeneracy, residual : ndarray, shape (...)
    seeds : ndarray of object (int), shape (...)
    warnings : list of tuple of str
        One per element, C order.
    constructions : list
        One construction-items dict or None per element, C order.
    errors : list
        The :class:`~compliance_synth.errors.CsynthError` of each element (C order), None where ok.
    normalization : frames.Normalization
        Flat, ``(S, ...)`` shaped.
    tau : ndarray, shape (S,)
    whitened : tuple
        ``(M_w (S, 3, 3), the final whitened elements (S, n, 3))``.
    given_points, attachments, options
        As :class:`Synthesis` (attachments ``(..., n, 2, 2)``).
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
    warnings: list
    constructions: list
    errors: list
    normalization: Normalization
    tau: np.ndarray
    whitened: tuple
    given_points: dict = field(default_factory=dict)
    attachments: np.ndarray | None = None
    options: SynthesisOptions | None = None

    # the single result type of each stack type (the kind's API subclasses map to theirs)
    single = Synthesis

    def take(self, i: int):
        """Element ``i`` of the stack (its flat index, C order), as a single result (:attr:`single`).

        Parameters
        ----------
        i : int
            The flat index into the leading shape.

        Returns
        -------
        Synthesis
            ``elements`` ``(n, 3)``, ``values`` ``(n,)`` and plain Python scalars.

        Raises
        ------
        CsynthError
            The element's own error when it failed.

        Examples
        --------
        >>> from compliance_synth.behaviour.duality import SERIAL
        >>> stack = synthesize(SERIAL, np.stack([np.diag([2.0, 1.0, 0.5])] * 2), SynthesisOptions(SERIAL, components=4))
        >>> one = stack.take(1)
        >>> stack.elements.shape, one.elements.shape, one.ok, one.warnings
        ((2, 4, 3), (4, 3), True, ())
        """
        if self.errors[i] is not None:
            raise self.errors[i]
        n = self.elements.shape[-2]
        flat = lambda a, *tail: np.reshape(a, (-1,) + tail)[i]  # noqa: E731
        return self.single(
            kind=self.kind, target=flat(self.target, 3, 3), elements=flat(self.elements, n, 3),
            values=flat(self.values, n), fixed=self.fixed, degeneracy=float(flat(self.degeneracy)),
            residual=float(flat(self.residual)), seed=int(flat(self.seeds)), warnings=tuple(self.warnings[i]),
            construction=self.constructions[i] if self.constructions else None,
            normalization=self.normalization.take(i), tau=float(np.asarray(self.tau)[i]),
            whitened=tuple(a[i] for a in self.whitened), given_points=self.given_points,
            attachments=None if self.attachments is None else flat(self.attachments, n, 2, 2), options=self.options)


def fields_of(result) -> dict:
    """A result's fields by name (to make the kind's own result type of the same values)."""
    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}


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


@functools.lru_cache(maxsize=None)
def _triples_with(n):
    """``(n, C(n, 3))`` bool: which triples (:func:`realization.triples`) contain slot ``i``."""
    t = np.array([[i in row for row in triples(n)] for i in range(n)])
    t.setflags(write=False)
    return t


def _fixed_whitened(kind, n_flat, fixed_raw):
    """Fixed raw unit elements (k, 3) -> whitened unit elements (S, k, 3)."""
    B = kind.element_map(n_flat)
    return kind.unit(np.einsum("sij,kj->ski", B, fixed_raw))


def _fixed_gap(fw, i=0, j=1):
    """Whitened distance between fixed unit elements ``i`` and ``j`` (up to sign), ``(S,)``."""
    a, b = fw[:, i], fw[:, j]
    return np.minimum(norm(a - b), norm(a + b))


@dataclass
class _Job:
    """One call's state between the stages of :func:`synthesize` (per-spec lists, ``S`` long)."""

    kind: ElementKind
    n: int
    fixed_names: list
    fixed_raw: np.ndarray  # (k, 3) unit elements in the given frame
    single: bool
    errors: list
    warnings: list
    designs: int = 1
    construction: bool = False  # the paper's construction with the user's choices
    workspace: object = None  # where the free components must lie, as the numbers are written
    near_pairs: list = field(default_factory=list)  # (i, j, (S,) bool): fixed i and j near-coincident

    @property
    def names(self):
        return self.kind.names_of(self.n)

    def stop_single(self):
        """A single call stops at its first error (a stack carries on, per element)."""
        if self.single and self.errors[0] is not None:
            raise self.errors[0]

    def good(self):
        return np.array([e is None for e in self.errors], dtype=bool)


def synthesize(kind: ElementKind, M, options: SynthesisOptions, fixed=None, fixed_points=None):
    """Synthesize mechanisms realizing ``M`` (``(3, 3)`` or a stack ``(..., 3, 3)``).

    The stages: validate the targets, fix the given components, choose the free ones, map them
    back to the given frame, compute the values, judge the result.  The options were validated
    when they were made (:class:`~compliance_synth.design.options.SynthesisOptions`): not again here.

    Parameters
    ----------
    kind : duality.SERIAL or duality.PARALLEL
    M : array_like, shape (3, 3) or (..., 3, 3), or target.Target
        The target in ``kind.form``, or a single :class:`~compliance_synth.behaviour.target.Target`
        (validated and normalized once, in either form).
    options : options.SynthesisOptions
        Every option of the synthesis (components, construction, seed — one, element ``i`` of a
        stack drawn with ``seed + i``, or one per element of the leading shape — samples, designs
        — with a single target, the best distinct designs as a stack ``(designs,)`` — objective,
        workspace, min_clearance, avoid_crossings, min_spring_length).
    fixed : dict, optional
        ``options.fixed`` as unit elements: name -> unit element, shape (3,), in the given frame.
    fixed_points : dict, optional
        Parallel: the fixed springs' given points by name (their attachments' centre).

    Returns
    -------
    Synthesis or SynthesisStack
        A single target: :class:`Synthesis`, ``elements`` ``(n, 3)`` and ``values`` ``(n,)``; a stack
        (or ``designs > 1``): :class:`SynthesisStack` over the target's leading shape
        (``(designs, n, 3)`` with ``designs > 1``).

    Raises
    ------
    SpecError
        An invalid target (a single target; a stack reports per element, ``ok`` False).
    NumericallySingularError
        A single target beyond what double precision synthesizes reliably.
    NoMechanismError
        A single valid target for which no admissible mechanism was found.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> r = synthesize(SERIAL, np.diag([2.0, 1.0, 0.5]), SynthesisOptions(SERIAL))
    >>> r.ok, r.names, r.elements.shape, r.values.shape, bool((r.values > 0).all())
    (True, ('J1', 'J2', 'J3', 'J4', 'J5'), (5, 3), (5,), True)
    >>> synthesize(SERIAL, np.diag([2.0, 1.0, 0.5]), SynthesisOptions(SERIAL, designs=3)).elements.shape
    (3, 5, 3)
    """
    o = options
    if allows_choice(o.types):  # a slot of either type: each allowed mix, the best by the objective
        return choose_mix(synthesize, kind, M, o, fixed, fixed_points)
    components, designs, workspace, construction = o.components, o.designs, o.workspace, o.construction
    objective = None if o.objective == "spread" else o.objective
    given = M if isinstance(M, Target) else None
    M, seed = _targets(kind, M, given, o.seed, designs)
    lead = M.shape[:-2]
    seeds = _seeds(seed, lead).reshape(-1)
    flat = M.reshape(-1, 3, 3)
    S = flat.shape[0]
    fixed = dict(fixed or {})
    job = _Job(kind, components, list(fixed), np.array(list(fixed.values()), float).reshape(-1, 3),
               M.ndim == 2, [None] * S, [[] for _ in range(S)], designs, construction is not None, workspace)

    if o.rank in (1, 2):
        return _ranked(job, o, flat, seeds)
    sym, n, tau = _validate(job, flat) if given is None else _as_stack(given, kind.form, S)
    if typed_slots(kind, o.types) is not None:
        return _typed(job, o, sym, n, tau, seeds)
    fw, waived = _fix(job, n)
    if workspace is not None:
        check_workspace(kind, workspace, o.min_spring_length, n, job.fixed_names, job.fixed_raw, job.errors, tau)
        job.stop_single()
    if construction is not None:
        E_w, v_w, items, user_chose_all, slot_fixed = _explicit(job, n, fw, construction, seeds)
    else:
        objectives.check_budget(designs * sum(rounds_of(o)), workspace, job.errors, objective,
                                objectives.occupied_points(kind, components), components,
                                objectives.crossing_units(kind, components, job.fixed_names) if o.avoid_crossings else 1,
                                designs)
        job.stop_single()
        ranks = np.arange(S) if designs > 1 else np.zeros(S, dtype=int)
        selection = Selection(o, ranks, tuple(job.fixed_names), _given_points(job.fixed_names, fixed_points))
        E_w, v_w = choose_free(kind, n.whitened, n, fw, seeds, waived, _mask(job, range(len(fixed))),
                               job.errors, selection, components, job.warnings)
        # two fixed of three, or three of four: the fixed components determine the rest (no choice left)
        items, user_chose_all = [None] * S, components - len(fixed) == 1 and len(fixed) <= 3
        slot_fixed = {nm: i for i, nm in enumerate(job.fixed_names)}
    job.stop_single()
    E_raw, Ew_final, v_w = _map_back(job, n, E_w, v_w, slot_fixed, named=construction is None)
    v, residual = _values(job, n, E_raw, Ew_final, v_w)
    deg, worst = _degeneracy(kind, Ew_final, _mask(job, [job.names.index(nm) for nm in job.fixed_names]))
    _judge(job, v, residual, tau, deg, worst, waived, user_chose_all, Ew_final)
    job.stop_single()
    result = _result(job, M, sym, n, tau, E_raw, Ew_final, v, residual, deg, seeds, items)
    return dataclasses.replace(result, options=o)


def _typed(job, o, sym, n, tau, seeds):
    """A synthesis with slots at infinity (prismatic joints, torsional springs): one target, the
    typed tight frame of :mod:`.typed`, judged as any candidate is (positive values, ε within τ)."""
    if not job.single:
        raise SpecError("a synthesis with types takes one target (call it once per target of a stack)", "types")
    job.stop_single()
    if o.workspace is not None:  # a fixed revolute joint or spring the workspace cannot hold: exit 2
        outside = fixed_outside(job.kind, o.workspace, o.min_spring_length, n.ell[0], job.fixed_names, job.fixed_raw)
        if outside is not None:
            raise outside
    slot = {nm: i for i, nm in enumerate(job.names)}
    fixed = {slot[nm]: job.fixed_raw[j] for j, nm in enumerate(job.fixed_names)}
    E_raw, E_w, v, residual, deg, warnings = typed_elements(
        job.kind, n.take(0), o.types, int(seeds[0]), o.samples, o.workspace, fixed, o.objective, o.min_spring_length,
        bool(o.avoid_crossings), o.min_clearance)
    if not residual <= float(tau[0]):
        raise NoMechanismError(f"no admissible mechanism: realization error {residual:.2e} exceeds the tolerance "
                               f"{float(tau[0]):.2e}")
    return Synthesis(kind=job.kind, target=sym.reshape(3, 3), elements=E_raw, values=v,
                     fixed=np.array([i in fixed for i in range(job.n)], dtype=bool), degeneracy=deg,
                     residual=residual, seed=int(seeds[0]), warnings=warnings, construction=None,
                     normalization=n.take(0), tau=float(tau[0]), whitened=(n.whitened[0], E_w), options=o,
                     types=tuple(TYPE_NAMES[t] for t in o.types))


def _ranked(job, o, flat, seeds):
    """A synthesis of one target of rank 1 or 2 (:func:`.typed.ranked_elements`): the rank test,
    then the typed tight frame in the range's coordinates (every slot of the finite type without
    ``types``).  No normalization (ℓ and the centre need a positive definite target): the result's
    ``normalization`` is None, ``rank`` its rank, ``tau`` τ_r and ``residual`` ε."""
    if not job.single:
        raise SpecError("a target of rank 1 or 2 is synthesized one at a time (call it once per target)", "rank")
    job.stop_single()
    target = ranked_target(flat[0], job.kind.form, o.rank, job.kind.form)
    types = o.types if o.types is not None else (LETTERS[job.kind.mechanism][0],) * job.n
    E, v, eps, deg = ranked_elements(job.kind, target, types, int(seeds[0]), o.samples)
    return Synthesis(kind=job.kind, target=target.M, elements=E, values=v, fixed=np.zeros(job.n, dtype=bool),
                     degeneracy=deg, residual=eps, seed=int(seeds[0]), warnings=(), construction=None,
                     normalization=None, tau=target.tau, whitened=None, options=o,
                     types=tuple(TYPE_NAMES[t] for t in types), rank=o.rank)


def _given_points(fixed_names, fixed_points):
    """The fixed springs' given points ``(k, 2)`` in slot order, or None (serial, or none given)."""
    if not fixed_points:
        return None
    return np.array([fixed_points[nm] for nm in fixed_names], float).reshape(-1, 2)


def _targets(kind, M, given, seed, designs):
    """The targets as a float array ``(..., 3, 3)`` in the kind's form (``designs`` copies of a
    single one), and the seed to go with them."""
    if given is not None:  # validated and normalized already (target.py): not again
        if np.ndim(given.matrix) != 2:
            raise SpecError("expected a single Target (a stack: pass the matrices)", kind.form)
        M = given.matrix_in(kind.form)
    M = np.asarray(M, dtype=float)
    if designs > 1:
        if M.ndim != 2:
            raise SpecError("designs > 1 needs a single target", "designs")
        M = np.broadcast_to(M, (designs, 3, 3)).copy()
        seed = np.array([int(seed)] * designs, dtype=object)
    if M.ndim < 2 or M.shape[-2:] != (3, 3):
        raise SpecError(f"expected a 3x3 matrix or a stack (..., 3, 3), got shape {M.shape}", kind.form)
    return M, seed


def _result(job, M, sym, n, tau, E_raw, Ew_final, v, residual, deg, seeds, items):
    """The :class:`Synthesis` of a single target, or the :class:`SynthesisStack` of the stages'
    results (failed elements NaN) in the targets' shape."""
    lead = M.shape[:-2]
    ok = job.good()
    fixed = np.array([nm in job.fixed_names for nm in job.names])
    tau = np.asarray(tau)
    if job.single:
        return Synthesis(kind=job.kind, target=sym.reshape(3, 3), elements=E_raw[0], values=v[0], fixed=fixed,
                         degeneracy=float(deg[0]), residual=float(residual[0]), seed=int(seeds[0]),
                         warnings=tuple(job.warnings[0]), construction=items[0], normalization=n.take(0),
                         tau=float(tau[0]), whitened=(n.whitened[0], Ew_final[0]))
    E_raw[~ok] = np.nan
    v[~ok] = np.nan
    return SynthesisStack(
        kind=job.kind,
        target=sym.reshape(M.shape),
        elements=E_raw.reshape(*lead, job.n, 3),
        values=v.reshape(*lead, job.n),
        fixed=fixed,
        ok=ok.reshape(lead),
        messages=np.array([None if e is None else str(e) for e in job.errors], dtype=object).reshape(lead),
        degeneracy=np.where(ok, deg, np.nan).reshape(lead),
        residual=np.where(ok, residual, np.nan).reshape(lead),
        seeds=seeds.reshape(lead),
        warnings=[tuple(w) for w in job.warnings],
        constructions=list(items),
        errors=job.errors,
        normalization=n,
        tau=tau,
        whitened=(n.whitened, Ew_final),
    )


def _validate(job, flat):
    """Stage 1: each target checked and normalized once (a stack never aborts on one bad element:
    target.assess_target puts the identity in its place)."""
    target, errors = assess_target(flat, job.kind.form)
    job.errors[:] = errors
    job.stop_single()
    return target.matrix, target.normalization, target.tau


def _as_stack(target, form, S):
    """A single validated target as ``S`` identical elements (``designs``): matrix, normalization
    with its whitened matrix in ``form``, τ."""
    n = target.normalization_in(form)
    stack = lambda a: np.broadcast_to(np.asarray(a)[None], (S,) + np.shape(a)).copy()  # noqa: E731
    return (stack(target.matrix_in(form)), Normalization(*(stack(getattr(n, f)) for f in n.__dataclass_fields__)),
            stack(target.tau))


def _fix(job, n):
    """Stage 2: the fixed elements in the whitened frame, their reach and coincidences.

    Returns the whitened fixed elements ``(S, k, 3)`` and ``waived`` ``(S,)`` (two fixed components
    within :data:`NEAR_COINCIDENT`); the near pairs are kept in ``job.near_pairs`` (:func:`_mask`).
    Degenerate triples of fixed components only are the designer's choice: a warning, never a refusal.
    """
    kind, names, errors = job.kind, job.fixed_names, job.errors
    fw = _fixed_whitened(kind, n, job.fixed_raw)  # (S, k, 3)
    S, k = fw.shape[:2]
    with np.errstate(all="ignore"):
        reach = kind.element.reach(fw) if k else np.zeros((S, 0))
    for s, j in zip(*np.nonzero(~(reach <= REACH_LIMIT))):
        if errors[s] is None:
            errors[s] = NoMechanismError(
                f"{names[j]} lies {reach[s, j]:.3g} characteristic lengths from the {kind.form} centre "
                f"(whitened): beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ of a mechanism one can build "
                f"({_beyond(kind)})", f"fixed.{names[j]}")
    job.stop_single()
    fw = np.where(np.isfinite(fw), fw, 0.0)
    waived = np.zeros(S, bool)
    for i, j in itertools.combinations(range(k), 2):
        gap = _fixed_gap(fw, i, j)
        for s in np.nonzero(gap <= INCIDENCE_TOL)[0]:
            if errors[s] is None:
                errors[s] = SpecError(f"{names[i]} and {names[j]} coincide", "fixed")
        near = gap < NEAR_COINCIDENT
        waived |= near
        job.near_pairs.append((i, j, near))
        for s in np.nonzero(near)[0]:
            job.warnings[s].append(f"fixed {names[i]} and {names[j]} are within {NEAR_COINCIDENT} ℓ of each "
                                   "other: the degeneracy bar is waived")
    job.stop_single()
    if k >= 3:
        dets = triple_dets(kind.unit(fw))  # over the k fixed elements: the same triples, first
        for s, t in zip(*np.nonzero(dets < sampler.DEGENERACY_MIN)):
            trio = ", ".join(names[x] for x in triples(k)[t])
            job.warnings[s].append(f"fixed {trio} are {_degenerate_shape(kind)} (degeneracy {dets[s, t]:.2e} < "
                                   f"{sampler.DEGENERACY_MIN}): kept as placed; their Eq. 25/26 pairings may be 0/0")
    return fw, waived


def _mask(job, positions):
    """``(S, C(n, 3))`` bool: the triples whose degeneracy is not judged, with fixed component ``i`` at
    index ``positions[i]`` (slot order for the sampler, name order for the final judgement): those
    with a near-coincident fixed pair, and those of fixed components only (the designer's choice)."""
    within = _triples_with(job.n)
    mask = np.zeros((len(job.errors), within.shape[1]), bool)
    for i, j, near in job.near_pairs:
        mask |= near[:, None] & (within[positions[i]] & within[positions[j]])[None, :]
    if len(positions) >= 3:
        mask |= np.all(np.isin(triples(job.n), list(positions)), axis=1)[None, :]
    return mask


def _degenerate_shape(kind):
    return kind.element.degenerate


def _beyond(kind):
    """What an element beyond the reach limit is, in effect (:data:`choice.AT_INFINITY_TYPE`)."""
    return f"a {kind.component} that far is in effect a {AT_INFINITY_TYPE[kind][0]}"


def _explicit(job, n, fw, construction, seeds):
    """Stage 3 with the user's construction choices (the paper's route, five components)."""
    from compliance_synth.synthesis.explicit import complete_construction  # the paper's route with user choices

    S = len(job.errors)
    E_w, items, user_chose_all = complete_construction(
        job.kind, n.whitened, n, job.fixed_names, fw, construction, seeds, job.errors,
        np.arange(S) if job.designs > 1 else None)
    if job.designs > 1 and user_chose_all:
        raise SpecError(f"{job.designs} designs asked, but the construction fixes every choice: "
                        "there is only one design", "designs")
    return E_w, None, items, user_chose_all, {nm: job.names.index(nm) for nm in job.fixed_names}


def _map_back(job, n, E_w, v_w, slot_fixed, named):
    """Stage 4: back to the given frame as unit elements (fixed ones copied verbatim), in name order.

    Returns ``E_raw``, the whitened elements of those (``Ew_final``) and the sampler's values
    ``v_w`` in the same order (or None)."""
    kind = job.kind
    E_raw = kind.unit(np.einsum("sij,smj->smi", kind.element_map_inv(n), E_w))
    for nm, slot in slot_fixed.items():
        E_raw[:, slot] = job.fixed_raw[job.fixed_names.index(nm)]
    if named:
        order = assign_free_names(kind, E_raw, E_w, job.fixed_names)
        E_raw = np.take_along_axis(E_raw, order[..., None], axis=1)
        if v_w is not None:
            v_w = np.take_along_axis(v_w, order, axis=1)
    if job.workspace is not None:
        _INWARD[kind](job, E_raw)
    return E_raw, np.einsum("sij,smj->smi", kind.element_map(n), E_raw), v_w


def _joints_inward(job, E_raw):
    """Free joints that rounding put outside the workspace as written: moved in by a few ulps (in place)."""
    free = np.array([nm not in job.fixed_names for nm in job.names])
    pts = point_from_twist(E_raw[:, free])
    inside = job.workspace.inward(np.where(np.isfinite(pts), pts, 0.0))
    E_raw[:, free] = np.where(np.isfinite(pts).all(-1, keepdims=True), twist_from_point(inside), E_raw[:, free])


def _springs_inward(job, E_raw):
    """Springs are not moved: their attachment points, not their axes, lie in the workspace."""


_INWARD = {SERIAL: _joints_inward, PARALLEL: _springs_inward}


def _values(job, n, E_raw, Ew_final, v_w):
    """Stage 5: values from the final elements by a least-squares solve in the whitened frame
    (unique for n ≤ 6), or for n > 6 — where Eq. 8/10's six equations leave them free — the
    sampler's own values carried to the final elements' scale; and the realization residual."""
    M_w = n.whitened
    scale = np.trace(M_w, axis1=-2, axis2=-1)[:, None, None]
    good = job.good()
    pad = np.eye(3)[np.arange(job.n) % 3] + 1.0
    safe_E = np.where(good[:, None, None], Ew_final, pad)
    safe_M = np.where(good[:, None, None], M_w / scale, np.eye(3))
    if job.n <= 6:
        v, residual = values_and_residual(safe_M, safe_E)
    else:  # the sampler's values on its unit elements, carried to the scale of the final ones
        v = np.where(good[:, None], v_w / job.kind.scale(safe_E) ** 2, 1.0)
        residual = whitened_residual(safe_M, safe_E, v)
    return v * scale[:, :, 0], residual


def _degeneracy(kind, Ew_final, mask):
    """The smallest judged triple determinant ``(S,)`` and which triple it is."""
    deg = np.where(mask, np.inf, triple_dets(kind.unit(Ew_final)))
    return deg.min(-1), deg.argmin(-1)


def _judge(job, v, residual, tau, deg, worst, waived, user_chose_all, Ew_final):
    """Stage 6: every element within the reach limit, positive values, ε within τ, a spread
    configuration — or the reason it is not."""
    kind, names = job.kind, job.names
    good = job.good()
    unit = kind.unit(np.where(good[:, None, None], Ew_final, 1.0))
    near = kind.element.within_reach(unit)  # (S, n)
    positive = np.all(v > 0, axis=-1)
    accurate = residual <= tau
    spread = (deg >= sampler.DEGENERACY_MIN) | waived
    for s in np.nonzero(good & ~(near.all(-1) & positive & accurate & spread))[0]:
        if not near[s].all():
            i = int(np.argmin(near[s]))
            job.errors[s] = NoMechanismError(
                f"no admissible mechanism: {names[i]} would lie {float(kind.element.reach(unit[s, i])):.3g} ℓ "
                f"from the {kind.form} centre (whitened), beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ "
                f"({_beyond(kind)})")
        elif not positive[s]:
            bad = [f"{names[i]} = {v[s, i]:.3g}" for i in range(job.n) if not v[s, i] > 0]
            job.errors[s] = NoMechanismError("no admissible mechanism: the final values are not all "
                                             "positive (" + ", ".join(bad) + ")")
        elif not accurate[s]:
            job.errors[s] = NoMechanismError(f"no admissible mechanism: realization error {residual[s]:.2e} "
                                             f"exceeds the tolerance {tau[s]:.2e}")
        elif user_chose_all:
            trio = ", ".join(names[i] for i in triples(job.n)[worst[s]])
            level = "≈ 0" if deg[s] < DEGENERACY_SHOWN_ZERO else f"{deg[s]:.2e}"
            why = ("the chosen construction is singular (Section 5.3): values are unique but some Eq. 25/26 "
                   "pairings are 0/0") if job.construction else (
                   f"the {len(job.fixed_names)} fixed {kind.component}s determine the rest: there is no other choice")
            job.warnings[s].append(f"degenerate configuration: {trio} are {_degenerate_shape(kind)} (degeneracy "
                                   f"{level} < {sampler.DEGENERACY_MIN}); {why}")
        else:
            job.errors[s] = NoMechanismError(f"no admissible mechanism: degeneracy {deg[s]:.2e} "
                                             f"below {sampler.DEGENERACY_MIN}")


