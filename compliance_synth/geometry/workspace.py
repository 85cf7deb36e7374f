"""Workspaces: where components may be placed (a box, a disk or a polygon).

Serial: every joint inside.  Parallel: each spring's two attachment points inside and at least
``min_length`` apart; the axis itself may extend beyond.  All tests broadcast over leading
dimensions of points ``(..., 2)`` and lines (point, unit direction).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from compliance_synth.numerics.linalg3 import norm
from compliance_synth.tolerances import BOUNDARY_TOL, SCALE_FLOOR

__all__ = ["Workspace", "box", "disk", "polygon"]

# Points tested against a polygon's edges at once in a chord (points × vertices): memory, not results.
CHUNK_UNITS = 1 << 20


@dataclass(frozen=True)
class Workspace:
    """A closed region where components may be placed: a polygon (either orientation) or a disk.

    Make one with :func:`box`, :func:`disk` or :func:`polygon` (a spec's plain data is made one by
    the spec's own model: :func:`compliance_synth.service.api.workspace_from_spec`); pass it as
    ``workspace=`` to ``synthesize_serial`` / ``synthesize_parallel`` (``compliance_synth``'s also
    take the plain data).

    Parameters
    ----------
    kind : {"polygon", "disk"}
    vertices : ndarray, shape (n, 2), optional
        A polygon's vertices in order (None for a disk).
    centre : ndarray, shape (2,), optional
        A disk's centre (None for a polygon).
    radius : float, optional
        A disk's radius (None for a polygon).
    spec : dict, optional
        The spec's plain data it was made from, as a file records it; None for
        one made by :func:`box`, :func:`disk` or :func:`polygon`.

    Examples
    --------
    >>> box((-3, -3), (3, 3)).contains([[0, 0], [4, 0]]).tolist()
    [True, False]
    """

    kind: str
    vertices: np.ndarray | None = None
    centre: np.ndarray | None = None
    radius: float | None = None
    spec: dict | None = field(default=None, compare=False, repr=False)

    @property
    def diameter(self) -> float:
        """The longest segment inside the region (the largest distance between two of its points)."""
        if self.kind == "disk":
            return 2.0 * self.radius
        V = self.vertices
        diff = V[:, None, :] - V[None, :, :]
        return float(np.sqrt(np.max(diff[..., 0] ** 2 + diff[..., 1] ** 2)))

    @property
    def scale(self):
        """The region's size for tolerances: a disk's radius, a polygon's larger bounding-box side.

        Examples
        --------
        >>> box((0, 0), (4, 1)).scale, disk((0, 0), 2).scale
        (4.0, 2.0)
        """
        if self.kind == "disk":
            return self.radius
        return float(np.ptp(self.vertices, axis=0).max())

    def contains(self, p, exact=False):
        """Whether the points lie in the region (boundary included).

        Parameters
        ----------
        p : array_like, shape (..., 2)
            Points.
        exact : bool, optional
            Test the numbers as a reader's own test would find them written (``min ≤ x ≤ max`` for a
            box); otherwise points within :data:`BOUNDARY_TOL` (relative to :attr:`scale`) of the
            boundary count as inside.

        Returns
        -------
        ndarray of bool, shape (...)

        Examples
        --------
        >>> w = box((0, 0), (1, 1))
        >>> w.contains([[1.0, 0.5], [1.0 + 1e-14, 0.5]]).tolist()
        [True, True]
        >>> w.contains([1.0 + 1e-14, 0.5], exact=True).item()
        False
        """
        p = np.asarray(p, float)
        tol = 0.0 if exact else BOUNDARY_TOL * max(self.scale, SCALE_FLOOR)
        if self.kind == "disk":
            return norm(p - self.centre) <= self.radius + tol
        V = self.vertices
        a, b = V, np.roll(V, -1, axis=0)
        x, y = p[..., None, 0], p[..., None, 1]
        # even-odd rule, plus points within tol of an edge
        cond = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        inside = np.sum(cond & (x < xint), axis=-1) % 2 == 1
        return inside | np.any(self._edge_distances(x, y) <= tol, axis=-1)

    def _edge_distances(self, x, y):
        """Distances from points ``x, y`` ``(..., 1)`` to each polygon edge, ``(..., E)``."""
        a = self.vertices
        ab = np.roll(a, -1, axis=0) - a
        ab2 = np.einsum("ij,ij->i", ab, ab)
        with np.errstate(divide="ignore", invalid="ignore"):  # a repeated vertex: an edge of length 0
            t = ((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / ab2
        t = np.clip(np.where(ab2 > 0, t, 0.0), 0, 1)
        return np.hypot(x - (a[:, 0] + t * ab[:, 0]), y - (a[:, 1] + t * ab[:, 1]))

    def inward(self, p):
        """The points, those outside the region by rounding moved inside by the fewest units of roundoff.

        Points outside by :meth:`contains` ``exact`` but within the boundary tolerance are moved: the
        numbers written then lie in the workspace as written (docs/formats.md).  Points inside are
        returned unchanged, bit for bit.

        Parameters
        ----------
        p : array_like, shape (..., 2)
            Points (a copy is made).

        Returns
        -------
        ndarray, shape (..., 2)

        Examples
        --------
        >>> w = box((0, 0), (1, 1))
        >>> q = w.inward([[1.0 + 1e-14, 0.5], [0.5, 0.5]])
        >>> w.contains(q, exact=True).tolist(), q[1].tolist()
        ([True, True], [0.5, 0.5])
        """
        p = np.array(p, float)
        out = ~self.contains(p, exact=True)
        if not out.any():
            return p
        q = p[out]
        step = self._inward_directions(q)
        scale = np.maximum(np.max(np.abs(q), axis=-1, keepdims=True), self.scale)
        done = np.zeros(len(q), bool)
        for k in range(1, 60):
            trial = q + step * (scale * 2.0 ** (k - 53))
            ok = self.contains(trial, exact=True) & ~done
            q[ok] = trial[ok]
            done |= ok
            if done.all():
                break
        p[out] = q
        return p

    def _inward_directions(self, q):
        """Unit directions into the region from points near its boundary ``(m, 2)``: towards the
        disk's centre, or the sum of the inward normals of the polygon edges within the boundary
        tolerance (a corner's bisector)."""
        if self.kind == "disk":
            d = self.centre - q
            return d / np.maximum(norm(d, keepdims=True), SCALE_FLOOR)
        V = self.vertices
        a, b = V, np.roll(V, -1, axis=0)
        ab = b - a
        area = 0.5 * np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
        normal = np.stack([-ab[:, 1], ab[:, 0]], axis=-1) * (1.0 if area > 0 else -1.0)
        normal = normal / np.maximum(norm(normal, keepdims=True), SCALE_FLOOR)  # inward (left of a CCW edge)
        dist = self._edge_distances(q[:, None, 0], q[:, None, 1])
        near = dist <= np.maximum(dist.min(axis=-1, keepdims=True), BOUNDARY_TOL * self.scale)
        d = np.einsum("me,ei->mi", near.astype(float), normal)
        return d / np.maximum(norm(d, keepdims=True), SCALE_FLOOR)

    def chord(self, point, direction):
        """The longest segment of each line inside the region.

        Parameters
        ----------
        point : array_like, shape (..., 2)
            A point of each line.
        direction : array_like, shape (..., 2)
            Each line's direction, of unit length.

        Returns
        -------
        start, end : ndarray, shape (..., 2)
            The segment's ends (NaN where the line misses the region).
        length : ndarray, shape (...)
            Its length (0 where the line misses the region).

        Examples
        --------
        >>> start, end, length = box((0, 0), (2, 1)).chord([1.0, 0.5], [1.0, 0.0])
        >>> start.tolist(), end.tolist(), float(length)
        ([0.0, 0.5], [2.0, 0.5], 2.0)
        """
        p = np.asarray(point, float)
        d = np.asarray(direction, float)
        if self.kind == "disk":
            q = p - self.centre
            b = np.einsum("...i,...i->...", q, d)
            disc = b * b - (np.einsum("...i,...i->...", q, q) - self.radius ** 2)
            root = np.sqrt(np.maximum(disc, 0.0))
            t0, t1 = -b - root, -b + root
            hit = disc > 0
        else:
            V = self.vertices
            a, e = V, np.roll(V, -1, axis=0) - V
            # p + t d = a + s e  ->  solve for t, s per edge
            den = d[..., None, 0] * e[:, 1] - d[..., None, 1] * e[:, 0]
            rx, ry = a[:, 0] - p[..., None, 0], a[:, 1] - p[..., None, 1]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (rx * e[:, 1] - ry * e[:, 0]) / den
                s = (rx * d[..., None, 1] - ry * d[..., None, 0]) / den
            t = np.where((np.abs(den) > 0) & (s >= 0) & (s <= 1), t, np.nan)
            t = np.sort(t, axis=-1)  # NaNs last
            # Only the pieces between two crossings can be inside: past the last crossing of every
            # line the pieces have a NaN end and length 0, so they are not tested (the same result,
            # without testing every vertex against every piece).
            k_max = int(np.max(np.sum(~np.isnan(t), axis=-1), initial=0)) - 1
            k_max = min(max(k_max, 1), t.shape[-1] - 1)
            lo, hi = t[..., :k_max], t[..., 1:k_max + 1]
            mid = 0.5 * (lo + hi)
            inside = self._contains_in_chunks(p[..., None, :] + mid[..., None] * d[..., None, :])
            length = np.where(inside & np.isfinite(mid), hi - lo, 0.0)
            k = np.argmax(length, axis=-1)
            t0 = np.take_along_axis(lo, k[..., None], -1)[..., 0]
            t1 = np.take_along_axis(hi, k[..., None], -1)[..., 0]
            hit = np.take_along_axis(length, k[..., None], -1)[..., 0] > 0
        start = np.where(hit[..., None], p + t0[..., None] * d, np.nan)
        end = np.where(hit[..., None], p + t1[..., None] * d, np.nan)
        return start, end, np.where(hit, t1 - t0, 0.0)

    def _contains_in_chunks(self, q):
        """:meth:`contains` of the points ``q`` ``(..., k, 2)``, a block of rows at a time (memory)."""
        rows = q.reshape(-1, *q.shape[-2:])
        per = max(1, CHUNK_UNITS // max(1, q.shape[-2] * len(self.vertices)))
        if rows.shape[0] <= per:
            return self.contains(q)
        out = np.empty(rows.shape[:2], bool)
        for a in range(0, rows.shape[0], per):
            out[a:a + per] = self.contains(rows[a:a + per])
        return out.reshape(q.shape[:-1])

    def hull_contains(self, p):
        """Whether a point lies in the convex hull of the region (Section 4.4 shortcut for serial).

        Parameters
        ----------
        p : array_like, shape (2,)
            One point.

        Returns
        -------
        bool

        Examples
        --------
        >>> L = polygon([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
        >>> bool(L.contains([1.8, 1.8])), L.hull_contains([1.4, 1.4])
        (False, True)
        """
        if self.kind == "disk":
            return bool(self.contains(p))
        return bool(_convex_hull(self.vertices).contains(p))

    def hull_vertices(self):
        """A polygon's convex hull, counter-clockwise, without collinear vertices: ndarray ``(h, 2)``.

        Examples
        --------
        >>> polygon([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]).hull_vertices().tolist()
        [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 2.0], [0.0, 2.0]]
        """
        return _convex_hull(self.vertices).vertices


def _convex_hull(V):
    pts = sorted(map(tuple, np.asarray(V, float)))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return Workspace("polygon", vertices=np.array(lower[:-1] + upper[:-1]))


def box(lo, hi):
    """The axis-aligned rectangle with corners ``lo`` and ``hi``.

    Parameters
    ----------
    lo : sequence of float, length 2
        ``(xmin, ymin)``.
    hi : sequence of float, length 2
        ``(xmax, ymax)``.

    Returns
    -------
    Workspace
        A polygon with vertices ``(4, 2)``, counter-clockwise from ``lo``.

    Examples
    --------
    >>> box((0, 0), (2, 1)).diameter == 5 ** 0.5
    True
    """
    (x0, y0), (x1, y1) = lo, hi
    return Workspace("polygon", vertices=np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float))


def disk(centre, radius):
    """The closed disk of ``radius`` about ``centre``.

    Parameters
    ----------
    centre : sequence of float, length 2
        ``(x, y)``.
    radius : float

    Returns
    -------
    Workspace

    Examples
    --------
    >>> disk((1, 0), 2).contains([[3, 0], [3, 1]]).tolist()
    [True, False]
    """
    return Workspace("disk", centre=np.asarray(centre, float), radius=float(radius))


def polygon(vertices):
    """The polygon with ``vertices`` in order.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Either orientation; simple, ``n ≥ 3`` (not checked here: a spec's model checks it).

    Returns
    -------
    Workspace

    Examples
    --------
    >>> polygon([[0, 0], [1, 0], [0, 1]]).contains([0.2, 0.2]).item()
    True
    """
    return Workspace("polygon", vertices=np.asarray(vertices, float))
