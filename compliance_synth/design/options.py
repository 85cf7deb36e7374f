"""Every option of one synthesis in one frozen object, validated once when it is made.

:class:`SynthesisOptions` holds the number of components, the fixed components, the explicit
construction choices, the seed, the sampler's budget and objective, the workspace and the
conflict settings.  Its checks are plain engine functions (no pydantic): the spec file's models
call the same ones (``schemas/spec.py`` makes a SynthesisOptions while it validates a spec), so a
spec file and the API's keyword arguments get the same messages, naming the spec's field.  The
engine (:func:`synthesis.synthesize`) receives the object and never validates its options again.

The workspace's own checks against a target (fixed components inside it, Sec. 4.4) need the
target and live here too (:func:`check_workspace`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL, ElementKind
from compliance_synth.behaviour.mixes import LETTERS
from compliance_synth.design.attachments import least_spring_length, spring_attachments
from compliance_synth.design.certificates import workspace_certificate
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.geometry.screws import line_from_wrench, point_from_twist
from compliance_synth.geometry.workspace import Workspace

__all__ = ["SynthesisOptions", "options_of", "PARALLEL_ONLY", "COMPONENTS", "DEFAULT_COMPONENTS", "MAX_SAMPLES", "OBJECTIVES", "SpecBlock",
           "check_fixed_names", "check_workspace", "disk_radius_needed", "suspension_radius_needed", "slot_letter",
           "fixed_outside"]

# How many components a mechanism may have (the paper's five by default; README, "Choosing n").
COMPONENTS = range(3, 9)
DEFAULT_COMPONENTS = 5
# The sampler's objectives (``objective:``), the default first (:mod:`compliance_synth.synthesis.objectives`).
OBJECTIVES = ("spread", "compact", "balanced", "robust")

# The largest candidate budget per round a spec may ask (``samples:``).
MAX_SAMPLES = 1_000_000


# What min_spring_length given to a serial synthesis is told (the spec file and the API alike).
PARALLEL_ONLY = "only for parallel specs (the least distance between a spring's attachment points)"


class SpecBlock(dict):
    """A ``fixed:`` or ``construction:`` block already validated by the spec file's models (what
    ``schemas.spec.fixed_dict`` / ``construction_dict`` return): :meth:`SynthesisOptions.of` takes
    it as it is, so a spec the command line has read is validated once, by its loader."""


@dataclass(frozen=True, eq=False)
class SynthesisOptions:
    """Every option of one synthesis (frozen; validated when made: the first problem raises).

    Attributes
    ----------
    kind : duality.ElementKind
        :data:`~duality.SERIAL` or :data:`~duality.PARALLEL`.
    components : int
        The number of joints or springs, in :data:`COMPONENTS` (default 5).
    fixed : dict
        Components already placed, by name (``J1..Jn`` / ``S1..Sn``, at most ``components − 1``):
        ``[x, y]`` for a joint, ``{"point": [x, y], "direction": [dx, dy]}`` for a spring — the
        plain data of a spec's ``fixed:``, validated (:meth:`of` validates the API's).
    construction : dict or None
        The paper's explicit choices by role name (five components; not with the sampler's
        settings).
    seed : int or array_like of int
        The sampler's seed (an int ≥ 0, or one per target of a stack).
    samples : int or None
        Candidates per round, 1 to :data:`MAX_SAMPLES` (None: the default rounds).
    designs : int
        How many best distinct designs of a single target (≥ 1).
    objective : str or None
        One of :data:`OBJECTIVES` (None: ``"spread"``).
    workspace : workspace.Workspace or None
        Where the components must lie.
    min_clearance : float or None
        Least distance between two joints or two springs' attachment points, length units
        (None: :data:`conflicts.DEFAULT_CLEARANCE` ℓ).
    avoid_crossings : bool or None
        Prefer designs without conflicts (None: not asked, as False).
    min_spring_length : float or None
        Parallel only: least distance between a spring's attachment points (None: ℓ/4).
    types : tuple of str or None
        One letter a slot (``R``/``P`` serial: revolute, prismatic; ``L``/``T`` parallel: line,
        torsional spring; :mod:`compliance_synth.behaviour.mixes`), or both letters (``RP``,
        ``LT``: either type, the synthesis chooses — :mod:`compliance_synth.synthesis.mix_choice`),
        ``components`` of them; None: every slot of the finite type (revolute joints, line
        springs), as without ``types``.
    rank : int or None
        The target's declared rank, 1 to 3 (None: 3, positive definite); below 3 the target is rigid
        (a compliance) or free (a stiffness) along its kernel (:mod:`compliance_synth.behaviour.rank`),
        and ``components`` may be as low as the rank.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> SynthesisOptions(SERIAL, components=4, samples=64).samples
    64
    >>> try:
    ...     SynthesisOptions(SERIAL, fixed={"J7": [0.0, 0.0]})
    ... except SpecError as exc:
    ...     print(exc)
    fixed.J7: unknown joint (expected J1..J5)
    """

    kind: ElementKind
    components: int = DEFAULT_COMPONENTS
    fixed: dict = field(default_factory=dict)
    construction: dict | None = None
    seed: object = 0
    samples: int | None = None
    designs: int = 1
    objective: str | None = None
    workspace: Workspace | None = None
    min_clearance: float | None = None
    avoid_crossings: bool | None = None
    min_spring_length: float | None = None
    types: tuple | None = None
    rank: int | None = None

    def __post_init__(self):
        if self.types is not None and not isinstance(self.types, tuple) and isinstance(self.types, (list, str)):
            object.__setattr__(self, "types", tuple(self.types))
        check_options(self)

    @classmethod
    def of(cls, kind: ElementKind, fixed=None, construction=None, seed=0, **options) -> "SynthesisOptions":
        """The options of an engine call: ``fixed`` and ``construction`` validated already
        (:class:`SpecBlock`, as the spec file's models make them), the rest as keywords.

        Plain data as a spec file holds it (``fixed={"J1": (0, 1)}``, ``workspace={"box": ...}``) is
        validated by those models before it reaches the engine: ``compliance_synth.synthesize_serial``
        / ``synthesize_parallel`` do so (:mod:`compliance_synth.service.api`).

        Parameters
        ----------
        kind : duality.ElementKind
        fixed, construction : SpecBlock or None
        seed : int or array_like of int
        **options
            The other attributes, by name.

        Returns
        -------
        SynthesisOptions

        Raises
        ------
        SpecError
            The first problem, naming the field (an unknown keyword, plain data, too).
        """
        unknown = sorted(set(options) - _KEYWORDS)
        if unknown:
            raise SpecError(f"unknown option (expected one of {', '.join(sorted(_KEYWORDS))})", unknown[0])
        plain = [name for name, block in (("fixed", fixed), ("construction", construction),
                                          ("workspace", options.get("workspace")))
                 if isinstance(block, dict) and block and not isinstance(block, SpecBlock)]
        if plain:
            raise SpecError(f"plain spec data is validated by the spec file's models first: call "
                            f"compliance_synth.synthesize_{kind.mechanism}, which does", plain[0])
        types = options.get("types")
        if types is not None and "components" not in options and isinstance(types, (list, tuple, str)):
            options = {**options, "components": len(types)}  # ``components`` defaults to len(types)
        return cls(kind, fixed=dict(fixed or {}), construction=construction, seed=seed, **options)

    @property
    def names(self):
        """The component names ``J1..Jn`` / ``S1..Sn`` (tuple of str)."""
        return self.kind.names_of(self.components)


def options_of(kind, options, fixed, seed, construction, keywords) -> SynthesisOptions:
    """The options of an API call: ``options`` as given (a :class:`SynthesisOptions`, with no other
    argument beside it), or made of the arguments (:meth:`SynthesisOptions.of`).

    Raises
    ------
    SpecError
        ``options`` of another kind or type, or given together with other arguments.
    """
    if options is None:
        return SynthesisOptions.of(kind, fixed, construction, seed, **keywords)
    if not isinstance(options, SynthesisOptions) or options.kind is not kind:
        raise SpecError(f"expected SynthesisOptions of a {kind.mechanism} synthesis, got {options!r}"[:200], "options")
    if fixed is not None or construction is not None or seed != 0 or keywords:
        raise SpecError("give either options= or the separate arguments (fixed, seed, construction, keywords), "
                        "not both", "options")
    return options


# The keywords of SynthesisOptions.of: every option but those it takes by position.
_KEYWORDS = {f.name for f in fields(SynthesisOptions)} - {"kind", "fixed", "construction", "seed"}


def _is_int(x):
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def check_fixed_names(kind: ElementKind, names, components: int) -> None:
    """The one rule for the names of fixed components: ``J1..Jn`` / ``S1..Sn``, at most ``n − 1``.

    Parameters
    ----------
    kind : duality.ElementKind
    names : iterable
        The names given (any objects: a spec's keys).
    components : int
        ``n``.

    Raises
    ------
    SpecError
        ``fixed.NAME: unknown joint (expected J1..J5)`` (``… with components n`` when n ≠ 5), or
        ``fixed: at most … can be fixed``.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import PARALLEL
    >>> check_fixed_names(PARALLEL, ["S1", "S4"], 4) is None
    True
    >>> try:
    ...     check_fixed_names(PARALLEL, ["S5"], 4)
    ... except SpecError as exc:
    ...     print(exc)
    fixed.S5: unknown spring (expected S1..S4 with components 4)
    """
    names = list(names)
    allowed = kind.names_of(components)
    for name in names:
        if name not in allowed:
            how = "" if components == DEFAULT_COMPONENTS else f" with components {components}"
            raise SpecError(f"unknown {kind.component} (expected {allowed[0]}..{allowed[-1]}{how})",
                            f"fixed.{name}" if isinstance(name, str) else "fixed")
    if len(names) > components - 1:
        raise SpecError(f"at most {components - 1} of the {components} {kind.component}s can be fixed "
                        f"(one must stay free), got {len(names)}", "fixed")


def _check_length(name, length):
    if length is not None:
        ok = isinstance(length, (int, float, np.integer, np.floating)) and not isinstance(length, (bool, np.bool_))
        if not (ok and np.isfinite(length) and length > 0):
            raise SpecError(f"must be a positive finite length, got {length!r}", name)


def check_options(o: SynthesisOptions) -> None:
    """Every check of :class:`SynthesisOptions`, in the order a reader of a spec meets its keys;
    the first problem raises.

    Parameters
    ----------
    o : SynthesisOptions

    Raises
    ------
    SpecError
        Naming the option, never a numpy error from deep inside.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> try:
    ...     SynthesisOptions(SERIAL, objective="fastest")
    ... except SpecError as exc:
    ...     print(exc.field)
    objective
    >>> try:
    ...     SynthesisOptions(SERIAL, construction={"J5": [0, 0]}, components=4)
    ... except SpecError as exc:
    ...     print(exc.field)
    construction
    """
    if o.kind not in (SERIAL, PARALLEL):
        raise SpecError(f"expected SERIAL or PARALLEL, got {o.kind!r}", "kind")
    if o.rank is not None and not (_is_int(o.rank) and o.rank in (1, 2, 3)):
        raise SpecError(f"must be 1, 2 or 3, got {o.rank!r}", "rank")
    least = COMPONENTS[0] if o.rank in (None, 3) else o.rank  # a rank-r target: as few as r components
    if not (_is_int(o.components) and least <= o.components <= COMPONENTS[-1]):
        raise SpecError(f"must be an integer from {least} to {COMPONENTS[-1]}, got {o.components!r}"
                        + ("" if least == COMPONENTS[0] else f" (rank {o.rank})"), "components")
    if not isinstance(o.fixed, dict):
        raise SpecError(f"expected a mapping of {o.kind.component} names, got {type(o.fixed).__name__}", "fixed")
    check_fixed_names(o.kind, o.fixed, o.components)
    if o.objective is not None and o.objective not in OBJECTIVES:
        raise SpecError(f"unknown objective {o.objective!r} (expected one of {', '.join(OBJECTIVES)})",
                        "objective")
    if o.samples is not None and not (_is_int(o.samples) and 1 <= o.samples <= MAX_SAMPLES):
        raise SpecError(f"must be an integer from 1 to {MAX_SAMPLES}, got {o.samples!r}", "samples")
    if not (_is_int(o.designs) and o.designs >= 1):
        raise SpecError(f"must be a positive integer, got {o.designs!r}", "designs")
    _check_length("min_clearance", o.min_clearance)
    if o.min_spring_length is not None and o.kind is not PARALLEL:
        raise SpecError(PARALLEL_ONLY, "min_spring_length")
    _check_length("min_spring_length", o.min_spring_length)
    if o.avoid_crossings is not None and not isinstance(o.avoid_crossings, (bool, np.bool_)):
        raise SpecError(f"must be true or false, got {o.avoid_crossings!r}", "avoid_crossings")
    if o.workspace is not None and not isinstance(o.workspace, Workspace):
        raise SpecError("expected a compliance_synth.geometry.workspace.Workspace (box, disk or polygon) or a spec's "
                        f"workspace data ({{box: ...}}, {{disk: ...}} or {{polygon: ...}}), got "
                        f"{type(o.workspace).__name__}", "workspace")
    _check_construction(o)
    check_types(o)


def _not_with_types(o, taken=frozenset()):
    """The first option given that a typed or rank-deficient synthesis does not take yet (each would
    need its typed counterpart: fixed components of a rank-deficient target, distinct designs of a
    mix, the explicit construction), or None; ``taken``: the options it does take (a typed synthesis
    of a positive definite target: :data:`_TYPED_TAKES`)."""
    given = (("fixed", bool(o.fixed)), ("construction", o.construction is not None),
             ("workspace", o.workspace is not None), ("designs", o.designs != 1),
             ("objective", o.objective not in (None, "spread")), ("avoid_crossings", bool(o.avoid_crossings)))
    return next((name for name, on in given if on and name not in taken), None)


# What a typed synthesis of a positive definite target takes (:func:`compliance_synth.synthesis.typed.typed_elements`).
_TYPED_TAKES = frozenset({"fixed", "workspace", "objective", "avoid_crossings"})


def check_types(o):
    """``types``: one letter of the kind's (``R``/``P`` or ``L``/``T``) per slot, ``components`` of
    them; with a slot at infinity (``P``, ``T``), none of the options a typed synthesis does not
    take yet.

    Raises
    ------
    SpecError
        Naming ``types`` (or the option it cannot be combined with).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> SynthesisOptions(SERIAL, components=3, types=["R", "P", "P"]).types
    ('R', 'P', 'P')
    >>> try:
    ...     SynthesisOptions(SERIAL, components=3, types=("R", "L", "P"))
    ... except SpecError as exc:
    ...     print(exc)
    types[1]: expected R (revolute), P (prismatic) or RP (either) for a serial mechanism, got 'L'
    """
    if o.rank not in (None, 3) and _not_with_types(o):
        raise SpecError(f"{_not_with_types(o)} is not yet supported with a target of rank {o.rank}", "rank")
    _check_fixed_types(o)
    if o.types is None:
        return
    letters = LETTERS[o.kind.mechanism]
    words = {"R": "revolute", "P": "prismatic", "L": "line spring", "T": "torsional spring"}
    if not isinstance(o.types, tuple):
        raise SpecError(f"expected a list of letters ({'/'.join(letters)}), got {type(o.types).__name__}", "types")
    for i, t in enumerate(o.types):
        if not slot_letter(o.kind, t):
            raise SpecError(f"expected {letters[0]} ({words[letters[0]]}), {letters[1]} ({words[letters[1]]}) "
                            f"or {''.join(letters)} (either) for a {o.kind.mechanism} mechanism, got {t!r}",
                            f"types[{i}]")
    if len(o.types) != o.components:
        raise SpecError(f"{len(o.types)} letters for {o.components} components (components defaults to "
                        "the number of letters)", "types")
    either = any(len(t) > 1 for t in o.types)
    if either and (o.rank not in (None, 3) or o.designs != 1):
        raise SpecError(f"a choice of types ({''.join(letters)}) is not yet supported with "
                        + (f"a target of rank {o.rank}" if o.rank not in (None, 3) else "designs"), "types")
    if any(letters[1] in t for t in o.types) and _not_with_types(o, _TYPED_TAKES):
        raise SpecError(f"{_not_with_types(o, _TYPED_TAKES)} is not yet supported with a {words[letters[1]]} "
                        "in types (a typed synthesis places every component itself)", "types")


def slot_letter(kind, letters):
    """Whether ``letters`` is a slot of ``types`` for ``kind``: one of its letters, or both (either
    type, in any order).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> slot_letter(SERIAL, "P"), slot_letter(SERIAL, "PR"), slot_letter(SERIAL, "RR"), slot_letter(SERIAL, "L")
    (True, True, False, False)
    """
    own = LETTERS[kind.mechanism]
    return isinstance(letters, str) and 1 <= len(letters) <= 2 and len(set(letters)) == len(letters) \
        and set(letters) <= set(own)


def _check_fixed_types(o):
    """A fixed entry's type is its slot's: a plain position (serial) or axis (parallel) a slot of the
    finite type, ``{type: prismatic, direction}`` a ``P`` slot; a torsional spring has no geometry to
    fix (``types`` alone makes it)."""
    names = o.kind.names_of(o.components)
    letters = LETTERS[o.kind.mechanism]
    for name, entry in o.fixed.items():
        i = names.index(name)
        prismatic = isinstance(entry, dict) and entry.get("type") == "prismatic"
        letter = None if o.types is None or i >= len(o.types) else o.types[i]
        if prismatic and "P" not in (letter or ""):
            raise SpecError("a fixed prismatic joint needs P at its slot in types "
                            + (f"(types[{i}] is {letter!r})" if letter else "(no types given)"), f"fixed.{name}")
        if not prismatic and letter == "P":
            raise SpecError(f"types[{i}] is P: a fixed prismatic joint is written {{type: prismatic, direction: "
                            "[dx, dy]}", f"fixed.{name}")
        if letter == "T":
            raise SpecError(f"types[{i}] is T: a torsional spring has no geometry to fix (types alone makes it); "
                            "leave it out of fixed", f"fixed.{name}")
        if letter is not None and not slot_letter(o.kind, letter):  # the letters are checked by check_types
            return


def _check_construction(o):
    """The explicit construction: a mapping, for five components, not with the sampler's settings."""
    if o.construction is None:
        return
    if not isinstance(o.construction, dict):
        raise SpecError(f"expected a mapping of role names to choices, got {type(o.construction).__name__}",
                        "construction")
    if o.components != DEFAULT_COMPONENTS:
        raise SpecError("the paper's explicit construction (Secs. 5.1-5.3) is for five components; "
                        f"with components: {o.components} leave the choices to the sampler", "construction")
    steering = [name for name, given in (("workspace", o.workspace is not None),
                                         ("objective", o.objective not in (None, "spread")),
                                         ("samples", o.samples is not None),
                                         ("avoid_crossings", bool(o.avoid_crossings))) if given]
    if steering:
        raise SpecError(f"explicit construction choices cannot be combined with {', '.join(steering)} "
                        "(the sampler's settings: workspace, objective, samples, avoid_crossings)", "construction")


def check_workspace(kind, workspace, min_spring_length, n, fixed_names, fixed_raw, errors, tau=None):
    """Fixed components must lie in the workspace (exit 2); Section 4.4 shortcut and, for a chain in a
    disk, the exact reach of every realization (:func:`disk_radius_needed`; exit 3).

    Parameters
    ----------
    kind : ElementKind
    workspace : Workspace
    min_spring_length : float or None
        In length units (springs; None: :func:`attachments.least_spring_length`).
    n : Normalization
        Of the ``S`` specs.
    fixed_names : list of str
    fixed_raw : ndarray, shape (k, 3)
        The fixed unit elements in the given frame.
    errors : list
        ``S`` entries, None for a spec still pending; a spec the workspace refuses gets its
        :class:`SpecError` or :class:`NoMechanismError` there (in place).
    tau : ndarray, shape (S,), optional
        The targets' tolerances (the disk test allows the radius a relative shortfall of τ).
    """
    longest = workspace.diameter
    tau = np.zeros(len(errors)) if tau is None else np.asarray(tau, float).reshape(-1)
    for s in range(len(errors)):
        if errors[s] is None:
            errors[s] = _WORKSPACE_CHECK[kind](s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw,
                                               float(tau[s]))


def disk_radius_needed(centre, ell, disk_centre):
    """The least radius of a disk about ``disk_centre`` that can hold the joints of a serial chain
    realizing a compliance with centre ``centre`` and characteristic length ``ell``.

    For every realization ``C = Σ cᵢ tᵢtᵢᵀ`` with ``cᵢ ≥ 0`` (any number of revolute joints) the
    compliance-weighted mean of the joint positions is the compliance centre ``p₀`` and their
    weighted mean squared distance from it is ``ℓ²`` (``Σ cᵢ = c_φ``, ``Σ cᵢ pᵢ = c_φ p₀``,
    ``Σ cᵢ |pᵢ − p₀|² = tr D = c_φ ℓ²``; Eqs. 8, 27, 54).  So the weighted mean of ``|pᵢ − c|²`` is
    ``|p₀ − c|² + ℓ²`` and some joint lies at least ``R_min = √(|p₀ − c|² + ℓ²)`` from ``c``: no chain
    fits a smaller disk.  Conversely three joints on the circle of radius ``R_min`` about ``c``
    realize the target (the trigonometric moment problem), so ``R_min`` is exact.

    Parameters
    ----------
    centre : array_like, shape (2,)
        ``p₀``, length units.
    ell : float
    disk_centre : array_like, shape (2,)

    Returns
    -------
    float
        ``R_min``, length units.

    Examples
    --------
    >>> disk_radius_needed((3.0, 0.0), 4.0, (0.0, 0.0))
    5.0
    """
    dx, dy = float(centre[0]) - float(disk_centre[0]), float(centre[1]) - float(disk_centre[1])
    return float(np.sqrt(dx * dx + dy * dy + float(ell) * float(ell)))


def fixed_outside(kind, workspace, min_spring_length, ell, fixed_names, fixed_raw):
    """The fixed component the workspace cannot hold (the last such, as a SpecError naming it), or None.

    A revolute joint outside the workspace; a line spring whose axis crosses it over less than the
    minimum spring length.  A prismatic joint (``[nx, ny, 0]``) acts the same wherever it is drawn.

    Parameters
    ----------
    kind : ElementKind
    workspace : Workspace
    min_spring_length : float or None
    ell : float
        The target's ℓ (the default minimum spring length is ℓ/4).
    fixed_names : sequence of str
    fixed_raw : ndarray, shape (k, 3)
        The fixed unit elements in the given frame.
    """
    error = None
    for nm, e in zip(fixed_names, fixed_raw):
        if kind is SERIAL:
            if e[2] != 0 and not workspace.contains(point_from_twist(e)):
                error = SpecError("outside the workspace", f"fixed.{nm}")
            continue
        p, d = line_from_wrench(e)
        min_len = least_spring_length(min_spring_length, ell)
        _, ok = spring_attachments(p, d, ell, workspace, min_len)
        if not ok:
            error = SpecError(f"the axis crosses the workspace over less than the minimum "
                              f"spring length {min_len:.6g}", f"fixed.{nm}")
    return error


def _joints_in_workspace(s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw, tau=0.0):
    """Spec ``s``: every fixed joint inside, and the compliance centre inside the workspace (a
    realization needs it inside the joints' convex hull)."""

    error = fixed_outside(SERIAL, workspace, min_spring_length, n.ell[s], fixed_names, fixed_raw)
    if error is None and not workspace.hull_contains(n.centre[s]):
        x, y = n.centre[s]
        error = NoMechanismError(
            f"the compliance centre ({x + 0.0:.6g}, {y + 0.0:.6g}) lies outside the workspace; a realization "
            "needs it inside the joints' convex hull (Section 4.4)", "workspace")
    if error is None and workspace.kind == "disk":
        error = _disk_too_small(workspace, n.centre[s], float(n.ell[s]), tau)
    if error is None and workspace.kind == "polygon":
        error = _polygon_impossible(workspace, n.centre[s], n.D[s], float(n.c_phi[s]), float(n.ell[s]), tau)
    if isinstance(error, NoMechanismError) and str(error).startswith("workspace: impossible") and not fixed_names \
            and bool(workspace.contains(n.centre[s])):
        error = NoMechanismError(f"{error.args[0]}; prismatic joints realize it inside the workspace: with types: "
                                 "[R, P, P] the revolute joint sits at the compliance centre, which lies in it, and "
                                 "the prismatic joints act wherever they are drawn", "workspace")
    return error


def _polygon_impossible(ws, centre, D, c_phi, ell, tau):
    """Exit 3 with an exact certificate when no chain fits the polygon (:mod:`.certificates`), else None."""
    cert = workspace_certificate(ws.vertices, ws.hull_vertices(), centre, D, c_phi, tau)
    if cert is None:
        return None
    (a, u), (b, v) = cert.lines
    return NoMechanismError(
        f"impossible: no serial chain fits this workspace — q = (distance inside the line through ({a[0]:.6g}, "
        f"{a[1]:.6g}) along ({u[0]:.4g}, {u[1]:.4g})) × (distance inside the line through ({b[0]:.6g}, {b[1]:.6g}) "
        f"along ({v[0]:.4g}, {v[1]:.4g})) is ≥ 0 on the workspace, but its compliance-weighted mean over the joints "
        f"of every realization is {cert.mean:.4g} (length², fixed by the target's centre and spread; ℓ = {ell:.6g}, "
        f"the workspace measures {ws.scale:.3g} across [{ws.scale / ell:.3g} ℓ]) < 0: a certificate (docs/definitions.md, \"Workspace certificates\"); widen the workspace across these "
        "lines", "workspace")


def _disk_too_small(disk, centre, ell, tau):
    """Exit 3 with the exact reason when no chain fits the disk (:func:`disk_radius_needed`): its
    radius short of ``R_min`` by more than the target's own tolerance τ (relative)."""
    need = disk_radius_needed(centre, ell, disk.centre)
    R = float(disk.radius)
    if not R < need * (1.0 - tau):
        return None
    gap = float(np.sqrt(max(R * R - ell * ell, 0.0)))
    move = (f", or move its centre to within {gap:.6g} of the compliance centre" if R > ell
            else f" (a disk of radius ≤ ℓ = {ell:.6g} holds no chain wherever it is)")
    return NoMechanismError(
        f"impossible: no serial chain fits this disk — the joints of every realization have the compliance "
        f"centre as their compliance-weighted mean and ℓ as their RMS distance from it, so one lies at least "
        f"R_min = √(|p₀ − c|² + ℓ²) = {need:.6g} [{need / ell:.4g} ℓ] from the disk's centre c, and its radius is "
        f"{R:.6g} [{R / ell:.4g} ℓ, ℓ = {ell:.6g}]; enlarge it to at least {need:.6g}{move}", "workspace")


def _springs_in_workspace(s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw, tau=0.0):
    """Spec ``s``: some segment inside (``longest``: the workspace's diameter) as long as the
    minimum spring length, and every fixed axis crossing the workspace over at least that length."""

    if min_spring_length is not None and min_spring_length > longest:
        return NoMechanismError(
            f"min_spring_length {min_spring_length:.6g} is longer than any segment inside the "
            f"workspace (the longest measures {longest:.6g} [{longest / float(n.ell[s]):.3g} ℓ]): "
            "no spring can have both attachments in it; enlarge the workspace or shorten the springs",
            "min_spring_length")
    error = fixed_outside(PARALLEL, workspace, min_spring_length, n.ell[s], fixed_names, fixed_raw)
    if error is None and workspace.kind == "disk":
        length = float(least_spring_length(min_spring_length, n.ell[s]))
        error = _disk_too_small_for_springs(workspace, n.centre[s], n.D[s], float(n.c_phi[s]), float(n.ell[s]),
                                            length, tau)
    if error is None and workspace.kind == "polygon":
        length = float(least_spring_length(min_spring_length, n.ell[s]))
        error = _polygon_in_too_small_a_disk(workspace, n.centre[s], n.D[s], float(n.c_phi[s]), float(n.ell[s]),
                                             length, tau)
    return error


def suspension_radius_needed(centre, D, c_phi, disk_centre, spring_length):
    """The least radius of a disk about ``disk_centre`` that can hold the attachment points of a
    parallel suspension realizing the stiffness with centre ``centre`` (translational compliance
    block ``D``, rotational ``c_φ`` there), each spring at least ``spring_length`` long.

    At the centre ``K = diag(B, κ_c)`` with ``B = D⁻¹`` and ``κ_c = 1/c_φ`` (Eqs. 27, 60), so every
    realization ``K = Σ kᵢ wᵢwᵢᵀ`` (``wᵢ = [nᵢ, mᵢ]``, ``mᵢ`` the moment of the unit line about the
    centre) has ``Σ kᵢ nᵢnᵢᵀ = B``, ``Σ kᵢ mᵢnᵢ = 0`` and ``Σ kᵢ mᵢ² = κ_c``.  A spring whose two
    attachment points lie in the disk, at least ``L`` apart, has its line within ``h = √(R² − L²/4)``
    of the disk's centre ``c``: ``q = h² − (mᵢ − δ⊥·nᵢ)² ≥ 0`` (``δ = c − p₀``, ``δ⊥ = (−δ_y, δ_x)``).
    Weighted by stiffness, ``Σ kᵢ q = h² tr B − κ_c − δ⊥ᵀ B δ⊥``, which must then be ≥ 0:
    ``R² ≥ L²/4 + (κ_c + δ⊥ᵀ B δ⊥) / tr B``.  A necessary condition (sufficiency is not claimed).

    Examples
    --------
    >>> suspension_radius_needed((0.0, 0.0), np.eye(2), 0.5, (0.0, 0.0), 2.0)  # κ_c = 2, tr B = 2
    1.4142135623730951
    """
    D = np.asarray(D, float)
    det = D[0, 0] * D[1, 1] - D[0, 1] * D[1, 0]
    B = np.array([[D[1, 1], -D[0, 1]], [-D[1, 0], D[0, 0]]]) / det  # D⁻¹
    dx, dy = float(disk_centre[0]) - float(centre[0]), float(disk_centre[1]) - float(centre[1])
    px, py = -dy, dx  # δ⊥
    spread = (1.0 / float(c_phi) + px * (B[0, 0] * px + B[0, 1] * py) + py * (B[1, 0] * px + B[1, 1] * py))
    return float(np.sqrt(0.25 * spring_length * spring_length + spread / (B[0, 0] + B[1, 1])))


def _disk_too_small_for_springs(disk, centre, D, c_phi, ell, length, tau):
    """Exit 3 when no suspension fits the disk (:func:`suspension_radius_needed`): its radius short of
    the bound by more than the target's own tolerance τ (relative)."""
    need = suspension_radius_needed(centre, D, c_phi, disk.centre, length)
    R = float(disk.radius)
    if not R < need * (1.0 - tau):
        return None
    return NoMechanismError(
        f"impossible: no parallel suspension fits this disk — every spring's attachment points lie in it at least "
        f"{length:.6g} apart, so its line passes within √(R² − L²/4) of the disk's centre, while the stiffness-"
        f"weighted mean squared distance of the lines of every realization from that centre is fixed by the "
        f"target; together they need a radius of at least {need:.6g} [{need / ell:.4g} ℓ, ℓ = {ell:.6g}], and it is "
        f"{R:.6g} [{R / ell:.4g} ℓ] (docs/definitions.md, \"Workspace certificates\"); enlarge it to at least "
        f"{need:.6g}, or shorten min_spring_length", "workspace")


def _polygon_in_too_small_a_disk(ws, centre, D, c_phi, ell, length, tau):
    """Exit 3 when a polygon lies inside a disk no suspension fits: the disk about ``c`` through its
    farthest vertex (which holds the polygon) short of :func:`suspension_radius_needed` about ``c``
    by more than τ (relative), for ``c`` the bounding box's centre, the vertices' mean, the stiffness
    centre or a point between it and the box's centre (any ``c`` gives a sound certificate)."""
    V = np.asarray(ws.vertices, float)
    p0 = np.asarray(centre, float)
    mid = 0.5 * (np.min(V, axis=0) + np.max(V, axis=0))
    best = None
    for c in [mid, np.mean(V, axis=0)] + [p0 + f * (mid - p0) for f in (0.0, 0.25, 0.5, 0.75)]:
        r = float(np.sqrt(np.max((V[:, 0] - c[0]) ** 2 + (V[:, 1] - c[1]) ** 2)))
        need = suspension_radius_needed(p0, D, c_phi, c, length)
        if r < need * (1.0 - tau) and (best is None or r / need < best[0]):
            best = (r / need, c, r, need)
    if best is None:
        return None
    _, c, r, need = best
    return NoMechanismError(
        f"impossible: no parallel suspension fits this workspace — it lies within {r:.6g} [{r / ell:.4g} ℓ, "
        f"ℓ = {ell:.6g}] of ({c[0] + 0.0:.6g}, {c[1] + 0.0:.6g}), and a disk about that point needs a radius of "
        f"at least {need:.6g} [{need / ell:.4g} ℓ] to hold a suspension (every spring's attachment points lie in "
        f"it at least {length:.6g} apart, so its line passes within √(R² − L²/4) of the centre, while the "
        f"stiffness-weighted mean squared distance of the lines of every realization from it is fixed by the "
        f"target; docs/definitions.md, \"Workspace certificates\"); enlarge the workspace or shorten "
        "min_spring_length", "workspace")


_WORKSPACE_CHECK = {SERIAL: _joints_in_workspace, PARALLEL: _springs_in_workspace}
