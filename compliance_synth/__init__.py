"""csynth engine: geometry-based synthesis of planar compliances (Huang & Schimmels 2019).

Numpy only at import time; matplotlib is imported by :mod:`compliance_synth.diagram` when a
diagram is drawn.
"""
from .errors import CsynthError, InternalError, NoMechanismError, NumericallySingularError, SpecError
from .frames import compliance_from_stiffness, stiffness_from_compliance
from .parallel import synthesize_parallel
from .serial import synthesize_serial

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
]
