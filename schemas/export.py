"""JSON Schemas of the spec, mechanism and spatial mechanism files, exported from the pydantic models, with a
description and an example for every top-level key (what an editor shows; docs/formats.md)."""
from __future__ import annotations

from .mechanism import MechanismFile
from .spatial_mechanism import SpatialMechanismFile
from .spatial_spec import ParallelSpec6, SerialSpec6
from .spec import ParallelSpec, SerialSpec

__all__ = ["json_schemas"]

_MATRIX_EXAMPLE = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]

# key -> (description, example); docs/formats.md says the same at more length
_SPEC_KEYS = {
    "mechanism": ("serial or parallel; optional for `csynth serial|parallel` (must match), required in "
                  "specs given to `csynth batch`", "serial"),
    "compliance": ("the target compliance C (exactly one of compliance / stiffness): 3x3, symmetric, positive "
                   "definite, rows and columns in the order (x, y, θ); docs/conventions.md", _MATRIX_EXAMPLE),
    "stiffness": ("the target stiffness K = C⁻¹ (exactly one of compliance / stiffness): 3x3, symmetric, "
                  "positive definite; docs/conventions.md", [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]),
    "components": ("number of joints (serial) or springs (parallel), 3 to 8 (default 5, the paper's); "
                   "--components N overrides it", 5),
    "fixed": ("components already placed, by name (J1..Jn or S1..Sn), at most n - 1: a joint's position "
              "[x, y] (a prismatic joint's {type: prismatic, direction: [dx, dy]}, with types), a spring's axis "
              "{point: [x, y], direction: [dx, dy]}", {"J1": [-2.0, -2.0], "J5": [2.0, -2.0]}),
    "construction": ("explicit choices of the paper's procedure (Secs. 5.1-5.3, five components) by role "
                     "name; not with workspace, objective, samples or avoid_crossings",
                     {"l12": {"point": [-2, -2], "direction": [1, 1]}, "J5": [0.5, -1.5]}),
    "seed": ("the sampler's seed, a non-negative integer (default 0); --seed overrides it", 0),
    "units": ("names of the length and force units, copied to the mechanism file and the diagram's axes",
              {"length": "mm", "force": "N"}),
    "workspace": ("where the components may be placed: a box, a disk or a simple polygon (3 to 256 vertices)",
                  {"box": {"min": [-3, -3], "max": [3, 3]}}),
    "objective": ("how the sampler chooses among admissible mechanisms: spread (default), compact, balanced "
                  "or robust", "compact"),
    "samples": ("the sampler's candidate budget per round (1 to 1000000; default 16/256/4096, or 256 with "
                "an objective or a workspace)", 1000),
    "min_spring_length": ("parallel: the attachment points of each spring at least this far apart (default "
                          "ℓ/4), in length units", 0.2),
    "min_clearance": ("the least distance between two joints, or two springs' attachment points, in length "
                      "units (default 0.05 ℓ): closer ones are warned of", 2.0),
    "avoid_crossings": ("the sampler prefers designs without crossing links or springs and with min_clearance "
                        "kept (a warning when none is found; default false)", True),
    "types": ("one letter a slot: serial R (revolute) / P (prismatic), parallel L (line spring) / T (torsional "
              "spring), or both (RP, LT: either type, the synthesis chooses by the objective); components "
              "defaults to its length", ["R", "P", "P"]),
    "rank": ("the target's rank (default 3, positive definite); 1 or 2: rigid (compliance) or free "
             "(stiffness) along its kernel, given in the mechanism's own form (not yet written to files)", 2),
}

_MECHANISM_KEYS = {
    "mechanism": ("serial (joints) or parallel (springs)", "serial"),
    "format": ("the file format: csynth writes 2 in a file with a prismatic joint or a torsional spring and "
               "nothing otherwise (absent: 1, or 2 when such a component is present)", 2),
    "units": ("the spec's units and the unit of the values (rad/(force·length) for joint compliances, "
              "force/length for spring stiffnesses)", {"length": "mm", "force": "N", "compliance": "rad/(N·mm)"}),
    "target": ("the target as the spec gave it (compliance or stiffness) and, as information, its centre, "
               "characteristic length ℓ and κ", {"compliance": _MATRIX_EXAMPLE}),
    "joints": ("serial: J1..Jn in chain order from the base to the end effector: position [x, y], "
               "compliance (rad/(force·length)), fixed; a prismatic joint (type: prismatic): direction, "
               "compliance (length/force), an optional drawing position", [{"name": "J1", "position": [-2.0, -2.0],
                                                          "compliance": 0.1, "fixed": True}]),
    "springs": ("parallel: S1..Sn: a point on the axis, its unit direction, the stiffness (force/length), fixed "
                "and the two attachment points; a torsional spring (type: torsional): the stiffness "
                "(force·length/rad), an optional drawing point", [{"name": "S1", "point": [0.0, 0.0], "direction": [1.0, 0.0],
                                                  "stiffness": 4.0, "fixed": False,
                                                  "attachments": [[-0.5, 0.0], [0.5, 0.0]]}]),
    "achieved": ("recomputed from the numbers as written: the matrix, ε, τ, the smallest value, the "
                 "degeneracy and the synthesis' warnings", {"error": 5.5e-16, "tolerance": 1e-9}),
    "quality": ("enclosing radius, value ratio, margin (smallest leverage), sensitivities per ℓ and the "
                "effect of rounding the values", {"margin": 0.23}),
    "construction": ("the paper's construction as this mechanism instantiates it (five components): roles, "
                     "lines, points, γ′", {"roles": {"J1": "J1"}}),
    "seed": ("the seed the mechanism was synthesized with", 0),
    "settings": ("the sampler settings used: components, objective, samples, minimum spring length, workspace, "
                 "min_clearance and avoid_crossings as the spec gave them",
                 {"components": 5, "objective": "spread"}),
    "written_by": ("the csynth that wrote the file", "csynth 0.1.0"),
}

_EYE6 = [[1 if i == j else 0 for j in range(6)] for i in range(6)]

# the keys of a 6×6 spec (their descriptions are the models' own: schemas/spatial_spec.py)
_SPEC6_KEYS = {
    "mechanism": ("serial or parallel; optional for `csynth serial|parallel` (must match), required in "
                  "specs given to `csynth batch`", "parallel"),
    "compliance": ("", _EYE6),
    "stiffness": ("", _EYE6),
    "rank": ("", 6),
    "units": ("names of the length and force units, copied to the mechanism file and the drawing",
              {"length": "mm", "force": "N"}),
    "seed": ("", 0),
    "components": ("", 6),
    "types": ("", ["L", "L", "L", "L", "S", "S"]),
    "objective": ("", "compact"),
    "samples": ("", 256),
    "fixed": ("", {"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}),
}

_SPATIAL_KEYS = {
    "space": ("spatial: a 6x6 target and elements in space (docs/formats.md, \"Spatial mechanism files\")",
              "spatial"),
    "mechanism": ("serial (joints: C = Σ c t tᵀ) or parallel (springs: K = Σ k w wᵀ)", "parallel"),
    "units": ("names of the length and force units (information; the values are in them)",
              {"length": "m", "force": "N"}),
    "target": ("the 6x6 target, compliance (twists [v; ω]) or stiffness (wrenches [f; m]), and an optional rank",
               {"stiffness": [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0],
                              [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]}),
    "joints": ("serial: 1 to 12 joints, each {name, type: revolute|prismatic|helical, point (not prismatic), "
               "axis, pitch (helical), compliance}", [{"name": "J1", "type": "revolute", "point": [0, 0, 0],
                                                       "axis": [0, 0, 1], "compliance": 0.1}]),
    "springs": ("parallel: 1 to 12 springs, each {name, type: line|torsional|screw, point (not torsional), "
                "direction, pitch (screw), stiffness, attachments (line, screw)}",
                [{"name": "S1", "type": "line", "point": [0, 0, 0], "direction": [1, 0, 0], "stiffness": 2000}]),
    "written_by": ("the csynth that wrote the file", "csynth 0.1.0"),
}


def _describe(schema: dict, keys: dict) -> dict:
    for key, (description, example) in keys.items():
        prop = schema.get("properties", {}).get(key)
        if prop is not None:
            if description:  # else the model's own
                prop.setdefault("description", description)
            prop.setdefault("examples", [example])
    return schema


def json_schemas() -> dict:
    """The JSON Schemas of the three file formats: specs, (planar) mechanism files and spatial
    mechanism files (``csynth schema`` writes them to ``schemas/``).

    A spec is a serial or a parallel one, planar (3×3) or spatial (6×6); one without ``mechanism:``
    and ``fixed:`` is both kinds (the command decides), hence ``anyOf``.

    Returns
    -------
    dict
        ``{"spec": ..., "mechanism": ..., "spatial_mechanism": ...}``: draft 2020-12 schemas as plain data.

    Examples
    --------
    >>> s = json_schemas()
    >>> sorted(s), len(s["spec"]["anyOf"]), s["mechanism"]["title"]
    (['mechanism', 'spatial_mechanism', 'spec'], 4, 'csynth mechanism')
    """
    kinds = [_describe(model.model_json_schema(ref_template="#/$defs/{model}"), keys)
             for model, keys in ((SerialSpec, _SPEC_KEYS), (ParallelSpec, _SPEC_KEYS), (SerialSpec6, _SPEC6_KEYS),
                                 (ParallelSpec6, _SPEC6_KEYS))]
    defs = {}
    for sub in kinds:
        defs.update(sub.pop("$defs", {}))
    spec = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "csynth spec",
            "description": ("A csynth spec: the target behaviour (3×3 planar or 6×6 spatial) and what the designer "
                            "fixed (docs/formats.md)"),
            "anyOf": kinds, "$defs": defs}
    mech = _describe(MechanismFile.model_json_schema(), _MECHANISM_KEYS)
    mech["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    mech["title"] = "csynth mechanism"
    mech["description"] = "A csynth mechanism file: the mechanism, its target and how well it realizes it"
    spatial = _describe(SpatialMechanismFile.model_json_schema(), _SPATIAL_KEYS)
    spatial["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    spatial["title"] = "csynth spatial mechanism"
    spatial["description"] = ("A csynth spatial mechanism file: a 6x6 target and the joints or springs in space "
                              "that realize it (docs/formats.md)")
    return {"spec": spec, "mechanism": mech, "spatial_mechanism": spatial}
