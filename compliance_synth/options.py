"""The keyword options of :func:`synthesis.synthesize` checked as the spec schema checks them,
and the workspace's own checks before sampling (fixed components inside it, Sec. 4.4)."""
from __future__ import annotations

import numpy as np

from . import objectives
from .duality import PARALLEL, SERIAL
from .errors import NoMechanismError, SpecError
from .workspace import Workspace

__all__ = ["COMPONENTS", "SpecBlock", "plain_workspace", "spec_form", "check_options", "check_workspace"]

# How many components a mechanism may have (the paper's five by default; README, "Choosing n").
COMPONENTS = range(3, 9)


def plain_workspace(options: dict) -> dict:
    """``options`` with a spec-form ``workspace`` made a :class:`~compliance_synth.workspace.Workspace`.

    Parameters
    ----------
    options : dict
        Keyword options of a synthesis; ``workspace`` may be plain data as in a spec file.

    Returns
    -------
    dict
        ``options`` itself when its workspace is not plain data, else a copy
        (:meth:`Workspace.from_spec`).
    """
    if isinstance(options.get("workspace"), dict):
        return {**options, "workspace": Workspace.from_spec(options["workspace"])}
    return options


class SpecBlock(dict):
    """A ``fixed:`` or ``construction:`` block already validated by the spec file's models (what
    ``schemas.spec.fixed_dict`` / ``construction_dict`` return): :func:`spec_form` takes it as it
    is, so a spec the command line has read is validated once, by its loader."""


def spec_form(kind, fixed, construction, options: dict):
    """``fixed``, ``construction`` and ``options`` with the spec file's plain data validated by
    the spec file's models (``schemas/arguments.py``, imported only when such data is given) and
    the workspace made a :class:`~compliance_synth.workspace.Workspace`.

    Parameters
    ----------
    kind : duality.ElementKind
    fixed, construction : dict or None
        As the API takes them; a :class:`SpecBlock` (validated already) passes as it is.
    options : dict
        The API's keyword options (``workspace`` may be the spec's plain data).

    Returns
    -------
    fixed : dict
    construction : dict or None
    options : dict

    Raises
    ------
    SpecError
        The spec file's message for the first problem, naming the field (``fixed.J1``).
    """
    given = [b for b in (fixed, construction) if b is not None and not isinstance(b, SpecBlock)]
    if given:
        from .schemas.arguments import spec_arguments

        components = options.get("components")
        fixed, construction = spec_arguments(kind, fixed, construction, components if _is_int(components) else None)
    return fixed, construction, plain_workspace(options)


def _is_int(x):
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def check_options(objective, samples, designs, min_spring_length, workspace, construction, components=5,
                  min_clearance=None, avoid_crossings=False):
    """The keyword options as the spec schema checks them (``schemas/spec.py``).

    Parameters
    ----------
    objective : str or None
        One of ``objectives.OBJECTIVES`` (None: ``"spread"``).
    samples : int or None
        From 1 to 1 000 000.
    designs : int
        At least 1.
    min_spring_length : float or None
        Positive and finite.
    workspace : Workspace or None
        A :class:`~compliance_synth.workspace.Workspace` (plain data is converted before:
        :func:`plain_workspace`).
    construction : dict or None
        Only with five components, and without a workspace, objective, samples or
        avoid_crossings (those steer the sampler).
    components : int
        In :data:`COMPONENTS` (3 to 8).
    min_clearance : float or None
        Positive and finite.
    avoid_crossings : bool

    Returns
    -------
    None

    Raises
    ------
    SpecError
        Naming the option, never a numpy error from deep inside.

    Examples
    --------
    >>> check_options(None, 256, 1, None, None, None) is None
    True
    >>> try:
    ...     check_options("fastest", None, 1, None, None, None)
    ... except SpecError as exc:
    ...     print(exc.field)
    objective
    >>> try:
    ...     check_options(None, None, 1, None, None, {"J5": [0, 0]}, components=4)
    ... except SpecError as exc:
    ...     print(exc.field)
    construction
    """
    if objective is not None and objective not in objectives.OBJECTIVES:
        raise SpecError(f"unknown objective {objective!r} (expected one of {', '.join(objectives.OBJECTIVES)})",
                        "objective")
    if samples is not None and not (_is_int(samples) and 1 <= samples <= 1_000_000):
        raise SpecError(f"must be an integer from 1 to 1000000, got {samples!r}", "samples")
    if not (_is_int(designs) and designs >= 1):
        raise SpecError(f"must be a positive integer, got {designs!r}", "designs")
    for name, length in (("min_spring_length", min_spring_length), ("min_clearance", min_clearance)):
        if length is not None:
            ok = isinstance(length, (int, float, np.integer, np.floating)) and not isinstance(length, (bool, np.bool_))
            if not (ok and np.isfinite(length) and length > 0):
                raise SpecError(f"must be a positive finite length, got {length!r}", name)
    if not isinstance(avoid_crossings, (bool, np.bool_)):
        raise SpecError(f"must be true or false, got {avoid_crossings!r}", "avoid_crossings")
    if workspace is not None and not isinstance(workspace, Workspace):
        raise SpecError("expected a compliance_synth.workspace.Workspace (box, disk or polygon) or a spec's "
                        f"workspace data ({{box: ...}}, {{disk: ...}} or {{polygon: ...}}), got "
                        f"{type(workspace).__name__}", "workspace")
    if not (_is_int(components) and components in COMPONENTS):
        raise SpecError(f"must be an integer from {COMPONENTS[0]} to {COMPONENTS[-1]}, got {components!r}",
                        "components")
    if construction is not None and components != 5:
        raise SpecError("the paper's explicit construction (Secs. 5.1-5.3) is for five components; "
                        f"with {components} leave the choices to the sampler", "construction")
    if construction is not None and not isinstance(construction, dict):
        raise SpecError(f"expected a mapping of role names to choices, got {type(construction).__name__}",
                        "construction")
    if construction is not None and (workspace is not None or objective not in (None, "spread")
                                     or samples is not None or avoid_crossings):
        raise SpecError("explicit construction choices cannot be combined with a workspace, objective, "
                        "samples or avoid_crossings (those steer the sampler)", "construction")


def check_workspace(kind, workspace, min_spring_length, n, fixed_names, fixed_raw, errors):
    """Fixed components must lie in the workspace (exit 2); Section 4.4 shortcut (exit 3).

    Parameters
    ----------
    kind : ElementKind
    workspace : Workspace
    min_spring_length : float or None
        In length units (springs; None: :data:`objectives.DEFAULT_SPRING_LENGTH` ℓ).
    n : Normalization
        Of the ``S`` specs.
    fixed_names : list of str
    fixed_raw : ndarray, shape (k, 3)
        The fixed unit elements in the given frame.
    errors : list
        ``S`` entries, None for a spec still pending; a spec the workspace refuses gets its
        :class:`SpecError` or :class:`NoMechanismError` there (in place).
    """
    longest = workspace.diameter
    for s in range(len(errors)):
        if errors[s] is None:
            errors[s] = _WORKSPACE_CHECK[kind](s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw)


def _joints_in_workspace(s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw):
    """Spec ``s``: every fixed joint inside, and the compliance centre inside the workspace (a
    realization needs it inside the joints' convex hull)."""
    from .screws import point_from_twist

    error = None
    for nm, e in zip(fixed_names, fixed_raw):
        if not workspace.contains(point_from_twist(e)):
            error = SpecError("outside the workspace", f"fixed.{nm}")
    if error is None and not workspace.hull_contains(n.centre[s]):
        x, y = n.centre[s]
        error = NoMechanismError(
            f"the compliance centre ({x + 0.0:.6g}, {y + 0.0:.6g}) lies outside the workspace; a realization "
            "needs it inside the joints' convex hull (Section 4.4)", "workspace")
    return error


def _springs_in_workspace(s, workspace, longest, min_spring_length, n, fixed_names, fixed_raw):
    """Spec ``s``: some segment inside (``longest``: the workspace's diameter) as long as the
    minimum spring length, and every fixed axis crossing the workspace over at least that length."""
    from .objectives import DEFAULT_SPRING_LENGTH, spring_attachments
    from .screws import line_from_wrench

    if min_spring_length is not None and min_spring_length > longest:
        return NoMechanismError(
            f"min_spring_length {min_spring_length:.6g} is longer than any segment inside the "
            f"workspace (the longest measures {longest:.6g} [{longest / float(n.ell[s]):.3g} ℓ]): "
            "no spring can have both attachments in it; enlarge the workspace or shorten the springs",
            "min_spring_length")
    error = None
    for nm, e in zip(fixed_names, fixed_raw):
        p, d = line_from_wrench(e)
        min_len = DEFAULT_SPRING_LENGTH * n.ell[s] if min_spring_length is None else min_spring_length
        _, ok = spring_attachments(p, d, n.ell[s], workspace, min_len)
        if not ok:
            error = SpecError(f"the axis crosses the workspace over less than the minimum "
                              f"spring length {min_len:.6g}", f"fixed.{nm}")
    return error


_WORKSPACE_CHECK = {SERIAL: _joints_in_workspace, PARALLEL: _springs_in_workspace}
