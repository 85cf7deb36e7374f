"""csynth engine: geometry-based synthesis of planar compliances (Huang & Schimmels 2019).

Importing the package loads only its exceptions (:mod:`.errors`).  The API functions are imported
on first use (:func:`__getattr__`) from the service layer (:mod:`compliance_synth.service`):
``synthesize_serial`` and ``synthesize_parallel`` (the engine's, their spec-form arguments validated
by the spec's models when given as plain data), ``load_mechanism``, ``verify``, ``write_mechanism``
and ``draw``; ``compliance_from_stiffness`` and ``stiffness_from_compliance`` are the engine's
(numpy).  So ``import compliance_synth`` loads neither YAML, pydantic nor matplotlib; matplotlib is
imported by :mod:`compliance_synth.diagram` when a diagram is drawn.

Examples
--------
>>> import compliance_synth
>>> compliance_synth.synthesize_serial.__module__, compliance_synth.verify.__name__
('compliance_synth.service.api', 'verify_mechanism')
"""
from .errors import CsynthError, InternalError, NoMechanismError, NumericallySingularError, SpecError

# The one place the version is written (pyproject.toml reads it: [tool.setuptools.dynamic]);
# a literal, so no csynth process pays for importlib.metadata (~10 ms) to write it into a file.
__version__ = "0.1.0"

__all__ = [
    "CsynthError",
    "SpecError",
    "NumericallySingularError",
    "NoMechanismError",
    "InternalError",
    "synthesize_serial",
    "synthesize_parallel",
    "compliance_from_stiffness",
    "stiffness_from_compliance",
    "load_mechanism",
    "verify",
    "write_mechanism",
    "draw",
    "__version__",
]

# Loaded on first use: numpy for the engine, YAML/pydantic for files; importing the package (as
# ``csynth --help`` does, through compliance_synth.cli) loads none of them.
_LAZY = {
    "synthesize_serial": ("compliance_synth.service.api", "synthesize_serial"),
    "synthesize_parallel": ("compliance_synth.service.api", "synthesize_parallel"),
    "compliance_from_stiffness": ("compliance_synth.behaviour.frames", "compliance_from_stiffness"),
    "stiffness_from_compliance": ("compliance_synth.behaviour.frames", "stiffness_from_compliance"),
    # a planar file's Mechanism, or a spatial file's SpatialMechanism
    "load_mechanism": ("compliance_synth.schemas.mechanism", "load_any_mechanism"),
    "verify": ("compliance_synth.service.verify", "verify_mechanism"),
    "write_mechanism": ("compliance_synth.service.outputs", "write_mechanism"),
    "draw": ("compliance_synth.service.outputs", "draw"),
}


def __getattr__(name):
    """An API function of :data:`_LAZY`, imported on first use and kept (PEP 562).

    Parameters
    ----------
    name : str

    Returns
    -------
    function
        ``synthesize_serial``, ``synthesize_parallel``, ``compliance_from_stiffness``,
        ``stiffness_from_compliance``, ``load_mechanism`` (``schemas.mechanism.load_any_mechanism``: a
        planar or a spatial file), ``verify`` (``service.verify.verify_mechanism``),
        ``write_mechanism`` or ``draw``.

    Raises
    ------
    AttributeError
        For any other name.
    """
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'compliance_synth' has no attribute {name!r}")


def __dir__():
    """The module's names, the lazy ones included (PEP 562).

    Returns
    -------
    list of str
    """
    return sorted(set(globals()) | set(__all__))
