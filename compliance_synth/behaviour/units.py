"""The units a spec and a mechanism file may name: a fixed, documented table, checked by dimension.

csynth computes in whatever units the numbers are written in; the names only label outputs (files,
reports, diagram axes) — and a name outside this table is refused, so that ``force: kg`` (a mass)
or a typo never labels a design.  Each unit's size in SI is an exact decimal (a string), for
conversions that must be exact: lengths in metres, forces in newtons (``lbf`` = 0.45359237 kg ×
9.80665 m/s², ``kgf`` = 9.80665 N, both exact by definition).

>>> check_unit("length", "mm"), check_unit("force", "kN")
('mm', 'kN')
>>> try:
...     check_unit("force", "kg")
... except ValueError as exc:
...     print(exc)
kg is a mass, not a force (kgf is the force of a kilogram under standard gravity)
"""
from __future__ import annotations

__all__ = ["LENGTHS", "FORCES", "check_unit"]

# Metres per unit (exact decimals); "µ" is MICRO SIGN (U+00B5), "μ" GREEK SMALL LETTER MU (U+03BC),
# "u" the ASCII spelling: three names of one unit.
LENGTHS = {"m": "1", "cm": "0.01", "mm": "0.001", "µm": "0.000001", "μm": "0.000001", "um": "0.000001",
           "nm": "0.000000001", "in": "0.0254", "ft": "0.3048"}
# Newtons per unit (exact decimals).
FORCES = {"N": "1", "kN": "1000", "mN": "0.001", "µN": "0.000001", "μN": "0.000001", "uN": "0.000001",
          "lbf": "4.4482216152605", "kgf": "9.80665"}
# Names of other dimensions a user may write by mistake, and what they are.
_OTHER = {"kg": "a mass", "g": "a mass", "mg": "a mass", "lb": "a mass", "t": "a mass", "s": "a time",
          "ms": "a time", "Pa": "a pressure", "MPa": "a pressure", "J": "an energy", "Nm": "a moment",
          "N·m": "a moment", "N*m": "a moment", "rad": "an angle", "deg": "an angle"}
_TABLES = {"length": LENGTHS, "force": FORCES}


def check_unit(dimension: str, name: str) -> str:
    """``name`` if it is a unit of ``dimension`` in the table, else a ValueError saying what it is.

    Parameters
    ----------
    dimension : {"length", "force"}
    name : str

    Returns
    -------
    str
        ``name``, as written.

    Raises
    ------
    ValueError
        A unit of the other dimension (``N is a force, not a length``), a name of another quantity
        (``kg is a mass, not a force``) or an unknown name (the table listed).
    """
    table = _TABLES[dimension]
    if name in table:
        return name
    other = "force" if dimension == "length" else "length"
    if name in _TABLES[other]:
        raise ValueError(f"{name} is a {other}, not a {dimension}")
    if name in _OTHER:
        hint = " (kgf is the force of a kilogram under standard gravity)" if name == "kg" and dimension == "force" else ""
        raise ValueError(f"{name} is {_OTHER[name]}, not a {dimension}{hint}")
    names = ", ".join(dict.fromkeys(k for k in table if k not in ("μm", "μN")))
    raise ValueError(f"unknown {dimension} unit {name[:32]!r} (expected one of {names})")
