"""The point/line duality that lets one algebra serve both mechanisms (paper Secs. 3.2, 4.3).

Serial synthesis decomposes a compliance ``C = Σ c_i t_i t_iᵀ`` (Eq. 8) into *points*
(joint twists); parallel synthesis decomposes a stiffness ``K = Σ k_i w_i w_iᵀ`` (Eq. 10)
into *lines* (spring wrenches).  Both are ``M = Σ v_i e_i e_iᵀ`` over homogeneous
3-vectors; the *co-elements* that the construction chooses (lines l_ij for a serial
mechanism, points T_ij for a parallel one) are of the other type.

Everything that differs between the two mechanisms is data here, not ``if`` branches elsewhere:

- a :class:`Geometry` says how one type of homogeneous 3-vector behaves — :data:`POINTS` (twists
  ``[y, −x, 1]``) and :data:`LINES` (wrenches ``[n, m]``): its unit scaling, its random draws in the
  whitened frame, its distance from the centre, how it moves under the whitening map, how a file
  writes it (``from_written`` / ``as_written``) and the words for it;
- an :class:`ElementKind` composes two of them — :data:`SERIAL` (elements :data:`POINTS`,
  co-elements :data:`LINES`) and :data:`PARALLEL` (the converse) — with the names and words of its
  mechanism (prefix J/S, "joint"/"spring", "compliance"/"stiffness", the paper's equation numbers).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.frames import Normalization
from compliance_synth.geometry.screws import (line_from_wrench, point_from_twist, twist_from_point, unit_twist,
                                              unit_wrench, wrench_from_line)
from compliance_synth.numerics.linalg3 import norm
from compliance_synth.tolerances import AT_INFINITY, REACH_LIMIT

__all__ = ["Geometry", "POINTS", "LINES", "ElementKind", "SERIAL", "PARALLEL", "KINDS", "FORMS",
           "random_points", "random_lines"]

# Spread of random points/lines drawn in the whitened frame (where ℓ = 1): most draws fall
# within 3 ℓ of the centre, where the realization conditions leave the most room.
SAMPLING_SPREAD = 1.5


def random_points(rng, size):
    """Twists of random points, normal around the (whitened) centre.

    Parameters
    ----------
    rng : numpy.random.Generator
    size : tuple of int
        Leading shape.

    Returns
    -------
    ndarray, shape (*size, 3)
        ``[y, −x, 1]`` with ``x, y`` normal of spread :data:`SAMPLING_SPREAD` (ℓ).

    Examples
    --------
    >>> t = random_points(np.random.default_rng(0), (4,))
    >>> t.shape, t[:, 2].tolist()
    ((4, 3), [1.0, 1.0, 1.0, 1.0])
    """
    p = rng.standard_normal((*size, 2)) * SAMPLING_SPREAD
    return np.stack([p[..., 1], -p[..., 0], np.ones(size)], axis=-1)


def random_lines(rng, size):
    """Unit wrenches of random lines: uniform direction, normal offset.

    The direction is a normalized Gaussian pair turned into the upper half-plane (a line's
    direction up to sign): uniform on the circle without trigonometry, whose last bits differ
    between numpy's SIMD kernels (README, "Same bits on every machine").

    Parameters
    ----------
    rng : numpy.random.Generator
    size : tuple of int
        Leading shape.

    Returns
    -------
    ndarray, shape (*size, 3)
        ``[nx, ny, d]`` with ``|n| = 1``, ``ny ≥ 0``, and the moment ``d`` (the signed distance
        from the centre) normal of spread :data:`SAMPLING_SPREAD`.

    Examples
    --------
    >>> w = random_lines(np.random.default_rng(0), (3,))
    >>> w.shape, bool(np.allclose(np.hypot(w[:, 0], w[:, 1]), 1.0)), bool(np.all(w[:, 1] >= 0))
    ((3, 3), True, True)
    """
    g = rng.standard_normal((*size, 2))
    d = rng.standard_normal(size) * SAMPLING_SPREAD
    g = g * np.where((g[..., 1] < 0) | ((g[..., 1] == 0) & (g[..., 0] < 0)), -1.0, 1.0)[..., None]
    g = g / norm(g, keepdims=True)
    return np.stack([g[..., 0], g[..., 1], d], axis=-1)


class Geometry:
    """One type of homogeneous 3-vector of the construction: points (twists) or lines (wrenches).

    Attributes
    ----------
    name, plural : "point" / "points" or "line" / "lines"
    symbol : the paper's letter of its screws, "t" (twists) or "w" (wrenches)
    not_incident : the words for a vector of this type not incident to one of the other type
        ("does not lie on" a line, "does not pass through" a point)
    degenerate : what three of them are when their triple determinant vanishes ("collinear or
        coincident" points, "concurrent or parallel" lines)

    The two instances are :data:`POINTS` and :data:`LINES`, compared by identity (what differs
    between them is their methods and the tables keyed by them, never a test of :attr:`name`).

    Methods
    -------
    unit(e)
        Vectors ``(..., 3)`` scaled to unit screws (points: third component 1; lines: ``|n| = 1``).
    scale(e)
        ``s`` ``(...)`` with ``e = s · unit(e)``.
    random(rng, size)
        Random vectors ``(*size, 3)`` in the whitened frame (:func:`random_points`, :func:`random_lines`).
    reach(e)
        Distance ``(...)`` of unit vectors from the origin (portable: no ``hypot``).
    within_reach(e)
        ``(...)`` bool: unit vectors within the reach limit Λ (:data:`tolerances.REACH_LIMIT`) of the
        origin; False where not finite.
    reach_p(e)
        ``R^p`` ``(...)`` of the sampler's spread (:func:`sampler.score`): ``p = 2`` for points, 1 for lines.
    finiteness(e)
        ``(...)`` in [0, 1]: 0 at infinity.
    map(n), map_inv(n)
        The whitening map of a :class:`~frames.Normalization` ``n`` on this type, ``(..., 3, 3)``,
        and its inverse.
    from_written(written)
        Unit vectors ``(..., 3)`` of rows as a file writes them: ``(x, y)`` or ``(px, py, dx, dy)``.
    as_written(e)
        One vector ``(3,)`` as a file writes it, ``[x, y]`` or ``{point, direction}``; None at infinity.

    Examples
    --------
    >>> POINTS.unit(np.array([2.0, -4.0, 2.0])).tolist(), POINTS.as_written(np.array([-4.0, -2.0, 2.0]))
    ([1.0, -2.0, 1.0], [1.0, -2.0])
    >>> LINES.as_written(np.array([2.0, 0.0, 2.0])), POINTS.as_written(np.array([1.0, 0.0, 0.0]))
    ({'point': [0.0, -1.0], 'direction': [1.0, 0.0]}, None)
    """

    name: str
    plural: str
    symbol: str
    not_incident: str
    degenerate: str

    def __repr__(self):
        return self.plural.upper()

    def within_reach(self, e):
        """``(...)`` bool: unit vectors ``(..., 3)`` whose :meth:`reach` is at most the reach limit Λ
        (:data:`tolerances.REACH_LIMIT`; whitened, in ℓ); False where not finite."""
        with np.errstate(invalid="ignore", over="ignore"):
            return self.reach(e) <= REACH_LIMIT

    def __reduce__(self):  # one instance of each: pickled and copied kinds stay the same object
        return _geometry_named, (self.name,)


class _Points(Geometry):
    """Points as twists ``[y, −x, 1]`` (Eq. 1): joints, and the co-elements T_ij of a suspension."""

    name, plural, symbol, not_incident = "point", "points", "t", "does not lie on"
    degenerate = "collinear or coincident"

    def unit(self, t):
        """Twists ``(..., 3)`` scaled to third component 1 (a point at infinity gives inf/NaN;
        :func:`screws.unit_twist`)."""
        return unit_twist(t)

    def scale(self, t):
        """``s`` ``(...)`` with ``t = s · unit(t)``: the third component."""
        return t[..., 2]

    def random(self, rng, size):
        """:func:`random_points`."""
        return random_points(rng, size)

    def reach(self, t):
        """Distance ``(...)`` from the origin of unit twists ``(..., 3)``: ``sqrt(x² + y²)``."""
        return norm(t[..., :2])

    def reach_p(self, t):
        """``R^p`` ``(...)`` of the sampler's spread ``degeneracy / R^p``: ``p = 2`` for points (a
        triangle area, ℓ²), the squared distance ``x² + y²``."""
        return t[..., 0] ** 2 + t[..., 1] ** 2

    def finiteness(self, t):
        """``|t₃| / |t|`` ``(...)``: 0 at infinity, 1 at the origin."""
        return np.abs(t[..., 2]) / norm(t)

    def map(self, n: Normalization):
        """The whitening map on twists, ``A`` ``(..., 3, 3)``."""
        return n.twist_map

    def map_inv(self, n: Normalization):
        """``A⁻¹`` ``(..., 3, 3)``."""
        return n.twist_map_inv

    def from_written(self, written):
        """Unit twists ``(..., 3)`` of positions ``(x, y)`` ``(..., 2)`` as a file writes them (Eq. 1)."""
        return twist_from_point(written)

    def as_written(self, t):
        """A twist ``(3,)`` as a file writes a point, ``[x, y]``; None at (or near) infinity."""
        if not np.all(np.isfinite(t)) or abs(t[2]) <= AT_INFINITY * norm(t):
            return None
        return [float(c) for c in point_from_twist(t)]


class _Lines(Geometry):
    """Lines as wrenches ``[n, m]`` (Eq. 4): spring axes, and the co-elements l_ij of a chain."""

    name, plural, symbol, not_incident = "line", "lines", "w", "does not pass through"
    degenerate = "concurrent or parallel"

    def unit(self, w):
        """Wrenches ``(..., 3)`` scaled to ``|n| = 1`` (a line at infinity gives inf/NaN;
        :func:`screws.unit_wrench`)."""
        return unit_wrench(w)

    def scale(self, w):
        """``s`` ``(...)`` with ``w = s · unit(w)``: ``|n|``."""
        return norm(w[..., :2])

    def random(self, rng, size):
        """:func:`random_lines`."""
        return random_lines(rng, size)

    def reach(self, w):
        """Distance ``(...)`` from the origin of unit wrenches ``(..., 3)``: ``|m|``."""
        return np.abs(w[..., 2])

    def reach_p(self, w):
        """``R^p`` ``(...)`` of the sampler's spread: ``p = 1`` for lines (ℓ), ``|m|``."""
        return np.abs(w[..., 2])

    def finiteness(self, w):
        """``|n| / |w|`` ``(...)``: 0 at infinity, 1 through the origin."""
        return norm(w[..., :2]) / norm(w)

    def map(self, n: Normalization):
        """The whitening map on wrenches, ``A⁻ᵀ`` ``(..., 3, 3)``."""
        return n.wrench_map

    def map_inv(self, n: Normalization):
        """``Aᵀ`` ``(..., 3, 3)``."""
        return n.wrench_map_inv

    def from_written(self, written):
        """Unit wrenches ``(..., 3)`` of rows ``(px, py, dx, dy)`` ``(..., 4)`` (a point on the axis
        and its direction) as a file writes them (Eq. 4)."""
        return wrench_from_line(written[..., :2], written[..., 2:])

    def as_written(self, w):
        """A wrench ``(3,)`` as a file writes a line, ``{point, direction}``; None at (or near)
        infinity."""
        if not np.all(np.isfinite(w)) or norm(w[:2]) <= AT_INFINITY * norm(w):
            return None
        p, direction = line_from_wrench(w)
        return {"point": [float(c) for c in p], "direction": [float(c) for c in direction]}


POINTS = _Points()
LINES = _Lines()


@dataclass(frozen=True, eq=False)
class ElementKind:
    """One side of the duality: a mechanism, its element and co-element geometries and its words.

    Attributes
    ----------
    mechanism : "serial" or "parallel"
    form : the matrix the elements decompose, "compliance" (serial) or "stiffness" (parallel)
    element, co_element : :data:`POINTS` or :data:`LINES`
    prefix : component name prefix, "J" or "S"
    value_plural, value_symbol : "compliances"/"c" or "stiffnesses"/"k" (the value's name is
        :attr:`form`: :attr:`value_name`)
    component : "joint" or "spring" (plural :attr:`components`, also the file's list key)
    matrix_symbol : "C" or "K"
    zero_phrase : what a value 0 makes of a component, "a rigid joint" or "an absent spring"
    carriers : what carries the geometry, "joints" or "axes"
    value_units : the unit of a value from ``{force}`` and ``{length}`` (:meth:`value_unit`)
    attached : whether components carry attachment points (springs)
    sum_eq, equality_eq, sign_eq : the paper's equations of ``M = Σ v e eᵀ`` (8/10), of the
        equality condition (20/23) and of the sign condition (21/24)
    sign_prop, geometric_prop : the Propositions of the sign condition (1/2) and of its
        geometric reading (3/4)
    equality_fig : the paper's figure of the equality condition, "Fig. 5" or "Fig. 7"
    degenerate_triple : what a degenerate triple is, "joints collinear" or "axes concurrent or
        parallel"

    Examples
    --------
    >>> SERIAL.element, SERIAL.co_element, PARALLEL.form, KINDS["parallel"] is PARALLEL
    (POINTS, LINES, 'stiffness', True)
    """

    mechanism: str
    form: str
    element: Geometry
    co_element: Geometry
    prefix: str
    value_plural: str
    value_symbol: str
    component: str
    matrix_symbol: str
    zero_phrase: str
    carriers: str
    value_units: str
    attached: bool
    sum_eq: str
    equality_eq: str
    sign_eq: str
    sign_prop: str
    geometric_prop: str
    equality_fig: str
    degenerate_triple: str

    @property
    def value_name(self):
        """"compliance" or "stiffness": a value is of the form its elements decompose."""
        return self.form

    @property
    def components(self):
        """"joints" or "springs" (also the file's list key)."""
        return f"{self.component}s"

    @property
    def centre_symbol(self):
        """"Cc" (compliance centre) or "Ck" (stiffness centre)."""
        return f"C{self.value_symbol}"

    def __repr__(self):
        return self.mechanism.upper()

    def __reduce__(self):  # one instance of each: pickled and copied kinds stay the same object
        return _kind_named, (self.mechanism,)

    @property
    def names(self):
        """The five names of the paper's mechanism, tuple of str (:meth:`names_of` for any number)."""
        return self.names_of(5)

    def names_of(self, n: int):
        """Component names ``J1..Jn`` / ``S1..Sn``.

        Parameters
        ----------
        n : int
            The number of components (a count, not a normalization).

        Returns
        -------
        tuple of str

        Examples
        --------
        >>> SERIAL.names_of(3), PARALLEL.names_of(2)
        (('J1', 'J2', 'J3'), ('S1', 'S2'))
        """
        return tuple(f"{self.prefix}{i}" for i in range(1, n + 1))

    @property
    def dual(self) -> "ElementKind":
        """The other kind: its elements are this kind's co-elements (:data:`SERIAL` ↔ :data:`PARALLEL`)."""
        return next(k for k in KINDS.values() if k is not self)

    @property
    def zero_status(self):
        """"rigid joint" or "absent spring" (:attr:`zero_phrase` without its article), str."""
        return self.zero_phrase.split(" ", 1)[1]

    @property
    def centre_name(self):
        """"compliance centre Cc" or "stiffness centre Ck", str."""
        return f"{self.form} centre {self.centre_symbol}"

    def value_unit(self, force: str, length: str) -> str:
        """The unit of a value: "rad/(N·m)" for a joint compliance, "N/m" for a spring stiffness.

        Parameters
        ----------
        force, length : str
            The spec's unit names.

        Returns
        -------
        str

        Examples
        --------
        >>> SERIAL.value_unit("N", "mm"), PARALLEL.value_unit("N", "mm")
        ('rad/(N·mm)', 'N/mm')
        """
        return self.value_units.format(force=force, length=length)

    def unit(self, e):
        """Scale elements to unit screws (points: third component 1, Eq. 30; lines: ``|n| = 1``, Eq. 38).

        Parameters
        ----------
        e : ndarray, shape (..., 3)

        Returns
        -------
        ndarray, shape (..., 3)
            inf/NaN for an element at infinity, without a floating-point warning.

        Examples
        --------
        >>> SERIAL.unit(np.array([2.0, -4.0, 2.0])).tolist(), PARALLEL.unit(np.array([3.0, 4.0, 10.0])).tolist()
        ([1.0, -2.0, 1.0], [0.6, 0.8, 2.0])
        """
        return self.element.unit(e)

    def scale(self, e):
        """``s`` with ``e = s · unit(e)``; a value ``v`` on ``e`` is ``v s²`` on ``unit(e)``.

        Parameters
        ----------
        e : ndarray, shape (..., 3)

        Returns
        -------
        ndarray, shape (...)
            The third component (points) or ``|n|`` (lines).

        Examples
        --------
        >>> float(SERIAL.scale(np.array([2.0, -4.0, 2.0]))), float(PARALLEL.scale(np.array([3.0, 4.0, 10.0])))
        (2.0, 5.0)
        """
        return self.element.scale(e)

    def unit_co(self, f):
        """Scale co-elements to unit screws (lines of a chain, points of a suspension).

        Parameters
        ----------
        f : ndarray, shape (..., 3)

        Returns
        -------
        ndarray, shape (..., 3)

        Examples
        --------
        >>> SERIAL.unit_co(np.array([3.0, 4.0, 10.0])).tolist()
        [0.6, 0.8, 2.0]
        """
        return self.co_element.unit(f)

    def random_elements(self, rng, size):
        """Random elements in the whitened frame (:func:`random_points` or :func:`random_lines`).

        Parameters
        ----------
        rng : numpy.random.Generator
        size : tuple of int
            Leading shape.

        Returns
        -------
        ndarray, shape (*size, 3)
        """
        return self.element.random(rng, size)

    def random_co_elements(self, rng, size):
        """Random co-elements in the whitened frame.

        Parameters
        ----------
        rng : numpy.random.Generator
        size : tuple of int
            Leading shape.

        Returns
        -------
        ndarray, shape (*size, 3)
        """
        return self.co_element.random(rng, size)

    def element_map(self, n: Normalization):
        """Matrix taking elements to the whitened frame (A for points, A⁻ᵀ for lines).

        Parameters
        ----------
        n : frames.Normalization
            Of one target or a stack (a normalization, not a count).

        Returns
        -------
        ndarray, shape (..., 3, 3)
            The normalization's leading shape.
        """
        return self.element.map(n)

    def element_map_inv(self, n: Normalization):
        """The inverse of :meth:`element_map`.

        Parameters
        ----------
        n : frames.Normalization

        Returns
        -------
        ndarray, shape (..., 3, 3)
        """
        return self.element.map_inv(n)

    def co_element_map(self, n: Normalization):
        """Matrix taking co-elements to the whitened frame: the dual map, so incidences ``fᵀ e`` are kept.

        Parameters
        ----------
        n : frames.Normalization

        Returns
        -------
        ndarray, shape (..., 3, 3)
            ``A⁻ᵀ`` for lines (a chain's co-elements), ``A`` for points.

        Examples
        --------
        >>> from compliance_synth.behaviour.frames import normalization
        >>> n = normalization([[6, -4, 2], [-4, 12, 10], [2, 10, 18]], "stiffness")
        >>> t, w = np.array([1.0, 2.0, 1.0]), np.array([0.0, 1.0, 3.0])
        >>> incidence = (PARALLEL.co_element_map(n) @ t) @ (PARALLEL.element_map(n) @ w)
        >>> bool(np.isclose(incidence, t @ w))
        True
        """
        return self.co_element.map(n)

    def co_element_map_inv(self, n: Normalization):
        """The inverse of :meth:`co_element_map`.

        Parameters
        ----------
        n : frames.Normalization

        Returns
        -------
        ndarray, shape (..., 3, 3)
        """
        return self.co_element.map_inv(n)


SERIAL = ElementKind(
    mechanism="serial", form="compliance", element=POINTS, co_element=LINES, prefix="J",
    value_plural="compliances", value_symbol="c", component="joint",
    matrix_symbol="C", zero_phrase="a rigid joint", carriers="joints", value_units="rad/({force}·{length})", attached=False, sum_eq="8",
    equality_eq="20", sign_eq="21", sign_prop="1", geometric_prop="3", equality_fig="Fig. 5",
    degenerate_triple="joints collinear")
PARALLEL = ElementKind(
    mechanism="parallel", form="stiffness", element=LINES, co_element=POINTS, prefix="S",
    value_plural="stiffnesses", value_symbol="k", component="spring",
    matrix_symbol="K", zero_phrase="an absent spring", carriers="axes", value_units="{force}/{length}", attached=True, sum_eq="10",
    equality_eq="23", sign_eq="24", sign_prop="2", geometric_prop="4", equality_fig="Fig. 7",
    degenerate_triple="axes concurrent or parallel")
KINDS = {"serial": SERIAL, "parallel": PARALLEL}
FORMS = {kind.form: kind for kind in KINDS.values()}  # the kind whose elements decompose a form


def _kind_named(mechanism):
    return KINDS[mechanism]


def _geometry_named(name):
    return {"point": POINTS, "line": LINES}[name]
