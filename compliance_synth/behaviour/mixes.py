"""Which mixes of element types realize a behaviour (paper Sec. 2.3, Eqs. 1 and 4).

The paper's four elements are homogeneous 3-vectors: a revolute joint ``t = [y, −x, 1]`` and a
prismatic joint ``t = [n̂; 0]`` (Eq. 1), a line spring ``w = [n̂; d]`` and a torsional spring
``w = [0, 0, 1]`` (Eq. 4).  In ``M = Σ vᵢ eᵢeᵢᵀ`` with ``vᵢ > 0`` every ``eᵢ`` lies in range(M), so
what a mix of types can realize is decided by which elements of each type lie in that range:

- serial: the prismatic twists form the plane Π = {t₃ = 0}; range(C) ∩ Π has dimension r − 1 when
  the rotational compliance c_φ = C₃₃ > 0 and r when c_φ = 0 (then range(C) ⊆ Π and no revolute
  twist lies in it).  Revolute twists in range(C) (c_φ > 0): every point for r = 3, the points of a
  line L for r = 2, one point for r = 1;
- parallel: the torsional wrench is the single vector e₃; it lies in range(K) or not.  Line wrenches
  in range(K): every line for r = 3, a one-parameter family for r = 2 (lines through one point, or
  parallel lines when e₃ ∈ range(K)), one line for r = 1 (none for pure torsion, range(K) = e₃).

A family of one element can hold one component only: two equal elements (coincident joints,
duplicate directions) are degenerate, so they count as not realizable.  Likewise elements at
infinity beyond the dimension of their span in the range are degenerate (the degeneracy is judged
over every r-subset, docs/definitions.md): three prismatic twists all lie in Π, so for r = 3 at most
two prismatic joints (and for r = 2, c_φ > 0, at most one) — the at-infinity family counts as
``r − 1`` then, unless the whole range lies at infinity (c_φ = 0).  Then a mix of ``f``
components of the finite type (revolute, line) and ``a`` at infinity (prismatic, torsional)
realizes the behaviour iff each count fits its family, ``f + a ≥ r`` (the elements span the
range), and ``f ≥ 1`` unless the range lies in the span of the elements at infinity (c_φ = 0;
pure torsion).  With those counts the values are found: the elements at infinity span a plane
(prismatic) or a line (torsional), so the finite ones are needed exactly to reach out of it.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MANY", "LETTERS", "Families", "families", "realizes", "smallest_mix", "nearest_mix", "mix_text"]

# A family with infinitely many distinct elements (a plane of points, a pencil of lines, …).
MANY = float("inf")

# The letters of a ``types:`` list: the finite type first, then the type at infinity.
LETTERS = {"serial": ("R", "P"), "parallel": ("L", "T")}
_WORDS = {"R": ("revolute joint", "revolute joints"), "P": ("prismatic joint", "prismatic joints"),
          "L": ("line spring", "line springs"), "T": ("torsional spring", "torsional springs")}


@dataclass(frozen=True)
class Families:
    """How many distinct elements of each type lie in the range of a behaviour.

    Attributes
    ----------
    mechanism : {"serial", "parallel"}
    rank : int
        r, 1 to 3.
    finite, at_infinity : float
        The number of distinct elements of the finite type (revolute, line) and of the type at
        infinity (prismatic, torsional) in range(M): 0, 1 or :data:`MANY`.
    needs_finite : bool
        Whether range(M) reaches out of the span of the elements at infinity (then at least one
        finite element is needed).
    """

    mechanism: str
    rank: int
    finite: float
    at_infinity: float
    needs_finite: bool


def families(mechanism: str, rank: int, infinity_only: bool = False, couple_in_range: bool = True) -> Families:
    """The element families of a behaviour of rank ``rank``.

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    rank : int
        1, 2 or 3.
    infinity_only : bool
        Serial: c_φ = 0 (rigid in rotation: range(C) ⊆ Π); parallel: pure torsion (range(K) = e₃).
    couple_in_range : bool
        Parallel: e₃ ∈ range(K) (always for r = 3; for r = 2 the parallel-springs case, not the
        pivot; for r = 1 pure torsion).  Ignored for serial.

    Returns
    -------
    Families

    Examples
    --------
    >>> families("serial", 3)
    Families(mechanism='serial', rank=3, finite=inf, at_infinity=2, needs_finite=True)
    >>> families("parallel", 2, couple_in_range=False).at_infinity
    0
    """
    if mechanism == "serial":
        if infinity_only:  # range(C) ⊆ Π: prismatic directions only, an r-dimensional family
            return Families(mechanism, rank, 0, MANY if rank >= 2 else 1, False)
        prismatic = rank - 1  # range ∩ Π has dimension r − 1: more prismatic twists than that are dependent
        return Families(mechanism, rank, MANY if rank >= 2 else 1, prismatic, True)
    if infinity_only:  # pure torsion k e₃e₃ᵀ
        return Families(mechanism, 1, 0, 1, False)
    torsional = 1 if (rank == 3 or couple_in_range) else 0
    return Families(mechanism, rank, MANY if rank >= 2 else 1, torsional if rank >= 2 else 0, True)


def realizes(fam: Families, finite: int, at_infinity: int) -> bool:
    """Whether ``finite`` components of the finite type and ``at_infinity`` of the type at infinity
    realize a behaviour with these families, with distinct elements and positive values.

    Examples
    --------
    >>> pd = families("serial", 3)
    >>> realizes(pd, 1, 2), realizes(pd, 2, 1), realizes(pd, 0, 3), realizes(pd, 2, 0), realizes(pd, 1, 3)
    (True, True, False, False, False)
    >>> realizes(families("parallel", 3), 2, 1), realizes(families("parallel", 3), 3, 2)
    (True, False)
    """
    if finite < 0 or at_infinity < 0 or finite > fam.finite or at_infinity > fam.at_infinity:
        return False
    if fam.needs_finite and finite == 0:
        return False
    return finite + at_infinity >= fam.rank


def smallest_mix(fam: Families, most: int = 8):
    """The realizing mix with the fewest components (then the fewest at infinity), or None.

    Returns
    -------
    (int, int) or None
        ``(finite, at_infinity)``.

    Examples
    --------
    >>> smallest_mix(families("serial", 2, infinity_only=True))
    (0, 2)
    >>> smallest_mix(families("parallel", 1, infinity_only=True))
    (0, 1)
    """
    for total in range(1, most + 1):
        for at_infinity in range(total + 1):
            if realizes(fam, total - at_infinity, at_infinity):
                return total - at_infinity, at_infinity
    return None


def nearest_mix(fam: Families, finite: int, at_infinity: int, most: int = 8):
    """The realizing mix nearest to one that does not realize: as many components if possible (else
    the fewest more), keeping as many elements at infinity as it can; None if none realizes.

    Examples
    --------
    >>> nearest_mix(families("serial", 3), 0, 3), nearest_mix(families("serial", 3), 1, 1)
    ((1, 2), (2, 1))
    """
    for total in range(max(1, finite + at_infinity), most + 1):
        for k in range(min(at_infinity, total), -1, -1):
            if realizes(fam, total - k, k):
                return total - k, k
    return None


def mix_text(mechanism: str, finite: int, at_infinity: int) -> str:
    """``"1 revolute joint and 2 prismatic joints"`` (``types`` letters: R/P, L/T).

    Examples
    --------
    >>> mix_text("parallel", 2, 1)
    '2 line springs and 1 torsional spring'
    """
    parts = []
    for letter, count in zip(LETTERS[mechanism], (finite, at_infinity)):
        if count:
            parts.append(f"{count} {_WORDS[letter][count != 1]}")
    return " and ".join(parts) or "no component"
