"""The Python API's synthesis functions (``compliance_synth.synthesize_serial`` /
``synthesize_parallel``): the engine's, with their spec-form arguments validated first.

``fixed=``, ``construction=`` and ``workspace=`` may be given as the plain data a spec file holds
under the keys of the same names; they are validated here by the spec file's own models
(:mod:`compliance_synth.schemas.arguments`, :mod:`compliance_synth.schemas.spec`), so a bad argument
gets the spec file's message naming the field, and the engine
(:func:`compliance_synth.synthesis.serial.synthesize_serial`, :func:`compliance_synth.synthesis.parallel.synthesize_parallel`)
receives typed values only.  The models (pydantic) are imported only when such data is given:
``cs.synthesize_serial(C)`` loads none of them.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.design.options import DEFAULT_COMPONENTS, SpecBlock
from compliance_synth.errors import SpecError

__all__ = ["synthesize_serial", "synthesize_parallel", "workspace_from_spec"]


def synthesize_serial(C, fixed=None, seed=0, construction=None, *, options=None, **keywords):
    """:func:`compliance_synth.synthesis.serial.synthesize_serial`, its ``fixed``, ``construction`` and
    ``workspace`` accepted as a spec file's plain data (see there for every parameter).

    Examples
    --------
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> r = synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0)
    >>> r.positions.shape, bool((r.compliances > 0).all())
    ((5, 2), True)
    """
    if _is_6x6(C):  # a 6×6 compliance (or a stack): joints in space
        return _spatial("serial", C, fixed, seed, construction, options, keywords)
    # start-up: this kind's engine module only
    from compliance_synth.synthesis.serial import synthesize_serial as engine

    fixed, construction, keywords = spec_form(SERIAL, fixed, construction, keywords)
    return engine(C, fixed, seed, construction, options=options, **keywords)


def synthesize_parallel(K, fixed=None, seed=0, construction=None, *, options=None, **keywords):
    """:func:`compliance_synth.synthesis.parallel.synthesize_parallel`, its ``fixed``, ``construction`` and
    ``workspace`` accepted as a spec file's plain data (see there for every parameter).

    Examples
    --------
    >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
    >>> r = synthesize_parallel(K, fixed={"S1": {"point": (0, 0), "direction": (1, 0)}}, seed=0)
    >>> r.directions.shape, bool((r.stiffnesses > 0).all())
    ((5, 2), True)
    """
    if _is_6x6(K):  # a 6×6 stiffness (or a stack): springs in space
        return _spatial("parallel", K, fixed, seed, construction, options, keywords)
    # start-up: this kind's engine module only
    from compliance_synth.synthesis.parallel import synthesize_parallel as engine

    fixed, construction, keywords = spec_form(PARALLEL, fixed, construction, keywords)
    return engine(K, fixed, seed, construction, options=options, **keywords)


def spec_form(kind, fixed, construction, keywords):
    """``fixed``, ``construction`` and a keyword ``workspace`` given as plain data, validated by the
    spec file's models and returned marked validated (:class:`~compliance_synth.design.options.SpecBlock`, a
    :class:`~compliance_synth.geometry.workspace.Workspace`); typed values and absent ones as given.

    Raises
    ------
    SpecError
        The spec file's first message, naming the field (``fixed.J1: expected a pair [x, y]``).
    """
    plain = [b for b in (fixed, construction) if b and not isinstance(b, SpecBlock)]
    if plain:
        # start-up: pydantic only when plain data is given
        from compliance_synth.schemas.arguments import spec_arguments

        types = keywords.get("types")
        types = list(types) if isinstance(types, (list, tuple, str)) and all(isinstance(t, str) for t in types) else None
        components = keywords.get("components", DEFAULT_COMPONENTS if types is None else len(types))
        valid, made = spec_arguments(kind, fixed, construction, components if _is_count(components) else None, types)
        fixed = SpecBlock(valid) if fixed else fixed
        construction = None if made is None else SpecBlock(made)
    if isinstance(keywords.get("workspace"), dict):
        keywords = {**keywords, "workspace": workspace_from_spec(keywords["workspace"])}
    return fixed, construction, keywords


def _spatial(kind, M, fixed, seed, construction, options, keywords):
    """:func:`compliance_synth.service.api6.synthesize6_api`, the spatial engine loaded on first use."""
    from .api6 import synthesize6_api  # start-up: the spatial engine only for 6×6 targets

    return synthesize6_api(kind, M, fixed, seed, construction, options, **keywords)


def _is_6x6(M):
    """Whether ``M`` is a 6×6 matrix or a stack of them (the spatial engine's); an array_like numpy
    cannot shape (ragged rows) is not, and the planar engine reports it."""
    try:
        shape = np.shape(M)
    except (TypeError, ValueError):
        return False
    return len(shape) >= 2 and tuple(shape[-2:]) == (6, 6)


def _is_count(x):
    """An integer (not a bool): a count the names can be checked against."""
    import numbers

    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


def workspace_from_spec(data):
    """The workspace of a spec's ``workspace:`` block given as plain data, validated by the spec
    file's own model with its messages.

    Parameters
    ----------
    data : dict
        ``{"box": {"min": [x, y], "max": [x, y]}}``, ``{"disk": {"centre": [x, y], "radius": r}}``
        or ``{"polygon": [[x, y], ...]}``.

    Returns
    -------
    Workspace

    Raises
    ------
    SpecError
        The data is not a valid workspace (the message names the field, ``workspace.…``).

    Examples
    --------
    >>> workspace_from_spec({"box": {"min": [0, 0], "max": [2, 1]}}).vertices.tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
    """
    from pydantic import ValidationError

    # start-up: pydantic only when plain data is given
    from compliance_synth.schemas.common import format_validation_error, one_line
    # start-up: pydantic only when plain data is given
    from compliance_synth.schemas.spec import Workspace as WorkspaceModel

    try:
        model = WorkspaceModel.model_validate(data)
    except ValidationError as exc:
        lines = [f"workspace.{ln}" if ln[:1].isalpha() else f"workspace{ln}"
                 for ln in format_validation_error(exc)]
        field, _, message = one_line(lines).partition(": ")
        raise SpecError(message, field) from None
    return model.region()
