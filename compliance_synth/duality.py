"""The point/line duality that lets one algebra serve both mechanisms (paper Secs. 3.2, 4.3).

Serial synthesis decomposes a compliance ``C = Σ c_i t_i t_iᵀ`` (Eq. 8) into *points*
(joint twists); parallel synthesis decomposes a stiffness ``K = Σ k_i w_i w_iᵀ`` (Eq. 10)
into *lines* (spring wrenches).  Both are ``M = Σ v_i e_i e_iᵀ`` over homogeneous
3-vectors; the *co-elements* that the construction chooses (lines l_ij for a serial
mechanism, points T_ij for a parallel one) are of the other type.  An :class:`ElementKind`
says which type the elements are, how to scale them to unit screws and how they move
under the whitening map; nothing else differs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frames import Normalization
from .linalg3 import norm

__all__ = ["ElementKind", "SERIAL", "PARALLEL", "KINDS", "random_points", "random_lines"]

# Spread of random points/lines drawn in the whitened frame (where ℓ = 1): most draws fall
# within 3 ℓ of the centre, where the realization conditions leave the most room.
SAMPLING_SPREAD = 1.5


def random_points(rng, size):
    """Twists of random points, ``(*size, 3)``, normal around the (whitened) centre."""
    p = rng.standard_normal((*size, 2)) * SAMPLING_SPREAD
    return np.stack([p[..., 1], -p[..., 0], np.ones(size)], axis=-1)


def random_lines(rng, size):
    """Unit wrenches of random lines, ``(*size, 3)``: uniform direction, normal offset.

    The direction is a normalized Gaussian pair turned into the upper half-plane (a line's
    direction up to sign): uniform on the circle without trigonometry, whose last bits differ
    between numpy's SIMD kernels (README, "Same bits on every machine").
    """
    g = rng.standard_normal((*size, 2))
    d = rng.standard_normal(size) * SAMPLING_SPREAD
    g = g * np.where((g[..., 1] < 0) | ((g[..., 1] == 0) & (g[..., 0] < 0)), -1.0, 1.0)[..., None]
    g = g / norm(g, keepdims=True)
    return np.stack([g[..., 0], g[..., 1], d], axis=-1)


def _unit_point(t):
    with np.errstate(divide="ignore", invalid="ignore"):
        return t / t[..., 2:3]


def _unit_line(w):
    with np.errstate(divide="ignore", invalid="ignore"):
        return w / norm(w[..., :2], keepdims=True)


def _point_scale(t):
    return t[..., 2]


def _line_scale(w):
    return norm(w[..., :2])


@dataclass(frozen=True)
class ElementKind:
    """One side of the duality.

    Attributes
    ----------
    mechanism : "serial" or "parallel"
    form : the matrix the elements decompose, "compliance" (serial) or "stiffness" (parallel)
    element, co_element : "point" or "line"
    prefix : component name prefix, "J" or "S"
    value_name : "compliance" or "stiffness"
    """

    mechanism: str
    form: str
    element: str
    co_element: str
    prefix: str
    value_name: str

    @property
    def names(self):
        """The five names of the paper's mechanism (``names_of(n)`` for ``n`` components)."""
        return self.names_of(5)

    def names_of(self, n: int):
        """Component names ``J1..Jn`` / ``S1..Sn``."""
        return tuple(f"{self.prefix}{i}" for i in range(1, n + 1))

    @property
    def component(self):
        """"joint" or "spring"."""
        return "joint" if self.element == "point" else "spring"

    def unit(self, e):
        """Scale elements to unit screws (points: third component 1; lines: |n| = 1)."""
        return _unit_point(e) if self.element == "point" else _unit_line(e)

    def scale(self, e):
        """``s`` with ``e = s · unit(e)``; a value ``v`` on ``e`` is ``v s²`` on ``unit(e)``."""
        return _point_scale(e) if self.element == "point" else _line_scale(e)

    def unit_co(self, f):
        """Scale co-elements to unit screws."""
        return _unit_point(f) if self.co_element == "point" else _unit_line(f)

    def random_elements(self, rng, size):
        return random_points(rng, size) if self.element == "point" else random_lines(rng, size)

    def random_co_elements(self, rng, size):
        return random_points(rng, size) if self.co_element == "point" else random_lines(rng, size)

    def element_map(self, n: Normalization):
        """Matrix taking elements to the whitened frame (A for points, A⁻ᵀ for lines)."""
        return n.twist_map if self.element == "point" else n.wrench_map

    def element_map_inv(self, n: Normalization):
        return n.twist_map_inv if self.element == "point" else n.wrench_map_inv

    def co_element_map(self, n: Normalization):
        """Co-elements move by the dual map, so incidences ``fᵀ e`` are kept."""
        return n.wrench_map if self.element == "point" else n.twist_map

    def co_element_map_inv(self, n: Normalization):
        return n.wrench_map_inv if self.element == "point" else n.twist_map_inv


SERIAL = ElementKind("serial", "compliance", "point", "line", "J", "compliance")
PARALLEL = ElementKind("parallel", "stiffness", "line", "point", "S", "stiffness")
KINDS = {"serial": SERIAL, "parallel": PARALLEL}
