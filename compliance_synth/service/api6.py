"""``compliance_synth.synthesize_serial`` / ``synthesize_parallel`` on a 6×6 target (docs/formats.md,
"The Python API on 6×6 targets"): the keywords of a 6×6 spec (``components``, ``types``,
``objective``, ``samples``, ``designs``, ``rank``; ``fixed`` as a spec's plain data, validated by the
spec's own model), the sampler of :mod:`compliance_synth.spatial.synthesis6`, and its designs as
:class:`~compliance_synth.spatial.result6.SpatialResult` / ``SpatialStack``.

A stack ``(..., 6, 6)`` goes through the stacked sampler
(:func:`compliance_synth.spatial.stack6.synthesize6_stack`, one numpy pass; every element seeded
``seed + i`` in C order, or by an int array of the leading shape, and its design the single call's
bit for bit), reporting per element (``ok``, ``messages``) instead of raising.  The planar options (``construction``, ``workspace``, ``min_clearance``,
``avoid_crossings``, ``options=``) are refused for 6×6 targets, naming the argument.
"""
from __future__ import annotations

import numbers

import numpy as np

from compliance_synth.errors import CsynthError, NoMechanismError, SpecError, guarded
from compliance_synth.spatial.result6 import SpatialResult, SpatialStack
from compliance_synth.spatial.stack6 import synthesize6_stack
from compliance_synth.spatial.synthesis6 import DEFAULT_COMPONENTS6, synthesize6
from compliance_synth.spatial.target6 import target6

__all__ = ["synthesize6_api", "API_KEYWORDS6"]

# the keywords a 6×6 call takes beside fixed and seed (a 6×6 spec's keys)
API_KEYWORDS6 = ("components", "types", "objective", "samples", "designs", "rank")
# designs of one 6×6 target at most (as `--designs`)
MAX_DESIGNS6 = 100
# a stack's seeds are int64 (the largest seed of a single call is any integer)
_SEED_MAX = 2 ** 63 - 1


def _count(x):
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


@guarded
def synthesize6_api(kind, M, fixed=None, seed=0, construction=None, options=None, **keywords):
    """A 6×6 synthesis through the API (module docstring).

    Parameters
    ----------
    kind : "serial" or "parallel"
    M : array_like (6, 6) or (..., 6, 6)
        The compliance (serial) or stiffness (parallel).
    fixed : mapping, optional
        ``{"S1": {"point": [x, y, z], "direction": [dx, dy, dz]}}`` (parallel) or ``{"J1": {"point":
        [...], "axis": [...]}}`` (serial), as a 6×6 spec's ``fixed:`` (single targets only).
    seed : int, or (stacks) an int array of the leading shape
    construction, options
        Planar only (a SpecError when given).
    **keywords
        :data:`API_KEYWORDS6`.

    Returns
    -------
    SpatialResult or SpatialStack

    Raises
    ------
    SpecError
        An invalid argument or single target (naming it).
    NoMechanismError
        A single target that the allowed types cannot realize, or no admissible candidate.
    """
    if construction is not None:
        raise SpecError("the paper's construction is planar: not for a 6×6 target", "construction")
    if options is not None:
        raise SpecError("SynthesisOptions are planar: give a 6×6 target's options as keywords "
                        f"({', '.join(API_KEYWORDS6)})", "options")
    for key in keywords:
        if key not in API_KEYWORDS6:
            raise SpecError(f"not a keyword of a 6×6 synthesis (its keywords: {', '.join(API_KEYWORDS6)}; "
                            "workspaces, clearances and crossings are not yet supported for 6×6 targets)", key)
    designs = keywords.pop("designs", 1)
    if not (_count(designs) and 1 <= designs <= MAX_DESIGNS6):
        raise SpecError(f"expected an integer 1..{MAX_DESIGNS6} (as `--designs`), got {designs!r}"[:200], "designs")
    designs = int(designs)
    rank = keywords.pop("rank", None)
    if rank is not None and not (_count(rank) and 1 <= rank <= 6):
        raise SpecError(f"expected an integer 1..6, got {rank!r}"[:200], "rank")
    types = keywords.get("types")
    if types is not None:  # a list, a tuple or a string of letters
        types = keywords["types"] = list(types)
    if "components" not in keywords:
        keywords["components"] = (len(types) if types is not None else
                                  DEFAULT_COMPONENTS6 + (len(fixed) if isinstance(fixed, dict) else 0))
    if not _count(keywords["components"]):
        raise SpecError(f"expected an integer, got {keywords['components']!r}"[:200], "components")
    keywords["components"] = int(keywords["components"])
    form = "compliance" if kind == "serial" else "stiffness"
    try:
        matrices = np.asarray(M, dtype=float)
    except (TypeError, ValueError):
        raise SpecError("expected a 6×6 matrix of numbers (or a stack of them)", form) from None
    if fixed is not None:
        fixed = _fixed(fixed, kind, keywords["components"])
    if matrices.ndim == 2:
        if not _count(seed) or seed < 0:
            raise SpecError(f"expected a non-negative integer, got {seed!r}"[:200], "seed")
        target = target6(matrices, form, rank)
        result = synthesize6(target, kind, seed=int(seed), designs=designs, fixed=fixed, **keywords)
        made = [SpatialResult(kind, target, matrices, d.elements, tuple(sorted(fixed or {})), d.degeneracy, d.epsilon,
                              int(seed), result.screws) for d in result.designs]
        return made[0] if designs == 1 else _designs_stack(kind, matrices, form, rank, made, designs,
                                                           keywords["components"], fixed)
    if fixed:
        raise SpecError("fixed components: not yet in a stack of 6×6 targets (give one target)", "fixed")
    if designs != 1:
        raise SpecError("designs > 1: one target at a time for 6×6 targets", "designs")
    return _stack(kind, matrices, form, rank, _seeds(seed, matrices.shape[:-2]), keywords)


def _fixed(fixed, kind, n):
    """A 6×6 spec's ``fixed`` entries as plain data, validated by its model (field-named SpecError)."""
    # start-up: pydantic only when fixed components are given
    from compliance_synth.schemas.spatial_spec import fixed_entries6

    if not isinstance(fixed, dict):
        raise SpecError("expected a mapping of component names to axes", "fixed")
    try:
        return fixed_entries6(fixed, None, kind, n)
    except CsynthError as exc:
        field, _, message = str(exc).partition(": ")
        raise SpecError(message, field) from None


def _seeds(seed, lead):
    """One seed per element of a stack: ``seed + i`` (C order) or an int array of the leading shape."""
    size = int(np.prod(lead, dtype=np.int64))
    if _count(seed):
        if not 0 <= int(seed) <= _SEED_MAX - max(size - 1, 0):
            raise SpecError(f"expected a non-negative integer with seed + {max(size - 1, 0)} (the last element's) at "
                            f"most 2**63 - 1, got {seed!r}"[:200], "seed")
        return np.arange(size, dtype=np.int64) + np.int64(int(seed))
    seeds = np.asarray(seed)
    if (seeds.shape != tuple(lead) or seeds.dtype.kind not in "iu" or (seeds < 0).any()
            or (seeds.size and int(seeds.max()) > _SEED_MAX)):
        raise SpecError(f"expected a non-negative integer or an integer array of shape {tuple(lead)} (each at most "
                        "2**63 - 1)", "seed")
    return seeds.reshape(-1).astype(np.int64)


def _stack(kind, matrices, form, rank, seeds, keywords):
    """Every element of a stack through the stacked sampler (:func:`stack6.synthesize6_stack`: one
    pass; each element the single call's design bit for bit), one failure never aborting the others."""
    lead = matrices.shape[:-2]
    made = synthesize6_stack(matrices.reshape((-1, 6, 6)), form, kind, seeds, rank=rank, **keywords)
    size = made.ok.shape[0]
    elements = [made.elements(i) if made.ok[i] else None for i in range(size)]
    screws = np.where(made.ok, made.screws, 0)
    return _packed(kind, matrices, form, rank, elements, list(made.errors), made.degeneracy, made.epsilon, seeds,
                   screws, lead, keywords["components"], ())


def _designs_stack(kind, given, form, rank, made, designs, components, fixed):
    """``designs > 1`` of one target: a stack of shape (designs,), best first; designs not found
    carry the message of how many were."""
    elements = [r.elements for r in made] + [None] * (designs - len(made))
    missing = NoMechanismError(f"only {len(made)} of {designs} designs found")
    errors = [None] * len(made) + [missing] * (designs - len(made))
    pad = designs - len(made)
    degeneracy = np.array([r.degeneracy for r in made] + [np.nan] * pad)
    epsilon = np.array([r.epsilon for r in made] + [np.nan] * pad)
    seeds = np.full(designs, made[0].seed, dtype=np.int64)
    screws = np.array([r.screws for r in made] + [0] * pad, dtype=np.int64)
    return _packed(kind, np.broadcast_to(given, (designs, 6, 6)), form, rank, elements, errors, degeneracy, epsilon,
                   seeds, screws, (designs,), components, tuple(sorted(fixed or {})))


def _packed(kind, given, form, rank, elements, errors, degeneracy, epsilon, seeds, screws, lead, components, fixed):
    ok = np.array([e is None for e in errors], dtype=bool).reshape(lead)
    messages = np.array([None if e is None else str(e) for e in errors], dtype=object).reshape(lead)
    return SpatialStack(kind, np.asarray(given, float), form, rank, elements, ok, messages, errors,
                        degeneracy.reshape(lead), epsilon.reshape(lead), np.asarray(seeds).reshape(lead),
                        np.asarray(screws).reshape(lead), components, fixed)
