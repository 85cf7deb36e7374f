"""JSON Schemas of the spec and mechanism files, exported from the pydantic models."""
from __future__ import annotations

from .mechanism import MechanismFile
from .spec import ParallelSpec, SerialSpec

__all__ = ["json_schemas"]


def json_schemas() -> dict:
    """``{"spec": ..., "mechanism": ...}``; the spec schema is either kind's spec."""
    spec = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "csynth spec",
        "oneOf": [SerialSpec.model_json_schema(ref_template="#/$defs/{model}"),
                  ParallelSpec.model_json_schema(ref_template="#/$defs/{model}")],
    }
    defs = {}
    for sub in spec["oneOf"]:
        defs.update(sub.pop("$defs", {}))
    spec["$defs"] = defs
    mech = MechanismFile.model_json_schema()
    mech["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    mech["title"] = "csynth mechanism"
    return {"spec": spec, "mechanism": mech}
