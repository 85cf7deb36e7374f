"""Certificates that no serial chain fits a polygon workspace (a box is a polygon).

For every realization ``C = Σ cᵢ tᵢtᵢᵀ`` (cᵢ ≥ 0, any number of revolute joints; Eq. 8) the weights
``wᵢ = cᵢ / c_φ`` are a probability measure on the joints with mean ``p₀`` (the compliance centre) and
covariance ``Σ = R₉₀ D R₉₀ᵀ / c_φ`` (``tr Σ = ℓ²``; Eqs. 27, 54).  So for any quadratic ``q(x, y)`` its
weighted mean over the joints, ``E[q]``, is fixed by the target alone.  If ``q ≥ 0`` on the whole
workspace and ``E[q] < 0``, no chain has all its joints in the workspace: an exact certificate of
impossibility (the dual of the moment problem).

The quadratics tried are products of two supporting half-planes of the workspace,
``q = g_i g_j`` with ``g(p) = n·p − a`` and ``a = min n·v`` over the workspace's vertices (``|n| = 1``:
``g`` is the distance inside the supporting line), non-negative on the workspace.  The normals are
those of the convex hull's edges and 256 directions of the rational parametrization
``((1 − t²), 2t)/(1 + t²)`` (arithmetic only: no trigonometry).  Then
``E[q] = g_i(p₀) g_j(p₀) + n_iᵀ Σ n_j`` — for two opposite sides of a box, the spread of the
compliance across them exceeds what the box's width allows.  The pair with the most negative
``E[q]`` (relative to its scale ``s = |g_i(p₀) g_j(p₀)| + ℓ²``) is then checked exactly, in rational
arithmetic from the floats of the workspace, of the two normals and of the target's centre frame:
``a`` recomputed exactly as the least ``n·v`` (so ``g ≥ 0`` on every vertex, hence on the workspace)
and ``E[q] < −τ s`` (the target is known to within its tolerance τ).  Without such a pair nothing is
claimed: the workspace may or may not hold a chain.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

__all__ = ["WorkspaceCertificate", "workspace_certificate"]

# Directions tried besides the hull's edge normals: the rational parametrization at this many t.
_DIRECTIONS = 128


@dataclass(frozen=True)
class WorkspaceCertificate:
    """``q = g₁ g₂``, ``g(p)`` the distance inside a supporting line of the workspace.

    Attributes
    ----------
    lines : tuple of ((float, float), (float, float))
        The two supporting lines, each as a vertex of the workspace it touches and its direction
        (the workspace on the left).
    mean : float
        ``E[q]`` under the target's compliance weights (length², the spec's units), negative.
    relative : float
        ``E[q] / s`` (module docstring), below ``−τ``.
    """

    lines: tuple
    mean: float
    relative: float


def _normals(H):
    """Unit inward normals ``(N, 2)``: the hull's edges' (counter-clockwise), then :data:`_DIRECTIONS`
    pairs ``±((1 − t²), 2t)/(1 + t²)`` for t uniform in [−1, 1)."""
    start, end = H, np.roll(H, -1, axis=0)
    edge = np.stack([-(end[:, 1] - start[:, 1]), end[:, 0] - start[:, 0]], -1)
    t = np.arange(-_DIRECTIONS, _DIRECTIONS, 2) / _DIRECTIONS
    half = np.stack([1.0 - t * t, 2.0 * t], -1) / (1.0 + t * t)[:, None]
    normal = np.concatenate([edge, half, -half])
    return normal / np.sqrt(normal[:, 0] ** 2 + normal[:, 1] ** 2)[:, None]


def workspace_certificate(vertices, hull_vertices, centre, D, c_phi, tau):
    """An exact certificate that no chain fits the polygon, or None (module docstring).

    Parameters
    ----------
    vertices : array_like, shape (m, 2)
        The workspace polygon's vertices.
    hull_vertices : array_like, shape (h, 2)
        Its convex hull, counter-clockwise.
    centre : array_like, shape (2,)
        The compliance centre ``p₀``.
    D : array_like, shape (2, 2)
        The translational block at the centre.
    c_phi : float
    tau : float
        The target's tolerance.

    Returns
    -------
    WorkspaceCertificate or None

    Examples
    --------
    A compliance spread 1 in x about the origin (Σ = diag(1, 0.01)) and a box 1.6 wide: every
    realization has some joint at |x| ≥ 1.

    >>> from compliance_synth.geometry.workspace import box
    >>> ws = box([-0.8, -1], [0.8, 1])
    >>> cert = workspace_certificate(ws.vertices, ws.vertices, (0, 0), np.diag([0.01, 1.0]), 1.0, 1e-9)
    >>> cert.lines, round(cert.mean, 12)
    ((((0.8, -1.0), (0.0, 1.0)), ((-0.8, -1.0), (0.0, -1.0))), -0.36)
    """
    H = np.asarray(hull_vertices, float)
    V = np.asarray(vertices, float)
    if len(H) < 3:
        return None
    p0 = np.asarray(centre, float)
    D = np.asarray(D, float)
    S = np.array([[D[1, 1], -D[0, 1]], [-D[1, 0], D[0, 0]]]) / float(c_phi)  # R₉₀ D R₉₀ᵀ / c_φ
    S = 0.5 * (S + S.T)
    normal = _normals(H)
    reach = normal[:, None, 0] * V[None, :, 0] + normal[:, None, 1] * V[None, :, 1]  # n·v
    touch = np.argmin(reach, axis=1)
    a = reach[np.arange(len(normal)), touch]
    g0 = normal[:, 0] * p0[0] + normal[:, 1] * p0[1] - a
    cross = (normal[:, None, 0] * (S[0, 0] * normal[None, :, 0] + S[0, 1] * normal[None, :, 1])
             + normal[:, None, 1] * (S[1, 0] * normal[None, :, 0] + S[1, 1] * normal[None, :, 1]))
    mean = g0[:, None] * g0[None, :] + cross
    scale = np.abs(g0[:, None] * g0[None, :]) + (S[0, 0] + S[1, 1])
    relative = mean / scale
    i, j = np.unravel_index(int(np.argmin(relative)), relative.shape)
    if not relative[i, j] < -tau:
        return None
    if not _exact(V, normal[[i, j]], p0, S, tau, scale[i, j]):
        return None
    lines = tuple((tuple(map(float, V[touch[k]])), (float(normal[k, 1]) + 0.0, float(-normal[k, 0]) + 0.0)) for k in (i, j))
    return WorkspaceCertificate(lines, float(mean[i, j]), float(relative[i, j]))


def _exact(V, normals, p0, S, tau, scale):
    """Rational check: ``a`` the least ``n·v`` over the vertices, exactly, and ``E[q] < −τ s``."""
    F = Fraction
    g = []
    for nx, ny in normals:
        ax, ay = F(nx), F(ny)
        least = min(ax * F(x) + ay * F(y) for x, y in V)
        g.append(ax * F(p0[0]) + ay * F(p0[1]) - least)
    (ax, ay), (bx, by) = ((F(nx), F(ny)) for nx, ny in normals)
    Sxx, Sxy, Syy = F(S[0, 0]), F(S[0, 1]), F(S[1, 1])
    mean = g[0] * g[1] + ax * (Sxx * bx + Sxy * by) + ay * (Sxy * bx + Syy * by)
    return mean < -F(tau) * F(float(scale))
