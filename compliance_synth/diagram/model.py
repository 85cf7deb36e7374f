"""What the diagram draws of one mechanism: :class:`_Mech`, read leniently from a file's dict.

The scene (:mod:`.scene`), the regions (:mod:`.regions`) and the drawing (:mod:`.drawing`) read
only this object, never the file's dict: :meth:`_Mech.from_dict` is the one place that knows the
mechanism file's layout (docs/formats.md, "Mechanism file"), and another source of a mechanism (an
engine object) needs only another constructor filling the same fields.  Numpy only.
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth import screws
from compliance_synth.duality import KINDS, PARALLEL, SERIAL
from compliance_synth.frames import normalization
from compliance_synth.linalg3 import norm

# A twist whose third component is below this (relative to its norm) is a point at infinity.
_INF_TOL = 1e-12


def _vec2(value):
    """A finite 2-vector as a float array, or None (missing, null, malformed, infinite)."""
    if value is None:
        return None
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        return None
    return v


def _number(value):
    if value is None or isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _decimals(scale):
    """Decimals that show 4 significant digits of ``scale`` (> 0): 200 -> 1, 4 -> 3, 0.16 -> 4.
    The exponent is read from the number's own decimal form (no logarithm: the same on every CPU)."""
    if not (scale > 0 and math.isfinite(scale)):
        return 3
    exponent = int(f"{scale:.3e}".split("e")[1])
    return min(max(3 - exponent, 0), 15)


def _fixed(v, decimals):
    """``v`` with ``decimals`` decimals, ASCII minus, never "-0.0"."""
    text = f"{float(v):.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _step(decimals):
    """The resolution of ``decimals`` decimals as text: 0 -> "1", 2 -> "0.01"."""
    return "1" if decimals <= 0 else "0." + "0" * (decimals - 1) + "1"


def _line_spec(spec):
    """``{point, direction}`` (or a 3-vector wrench) -> unit wrench, or None."""
    if spec is None:
        return None
    if isinstance(spec, dict):
        p, d = _vec2(spec.get("point")), _vec2(spec.get("direction"))
        if p is None or d is None or not norm(d) > 0:
            return None
        return screws.wrench_from_line(p, d)
    try:
        w = np.asarray(spec, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if w.shape != (3,) or not np.all(np.isfinite(w)) or not norm(w[:2]) > 0:
        return None
    return screws.unit_wrench(w)


def _finite_point(twist):
    """Point of a homogeneous twist, or None at (or numerically near) infinity."""
    t = np.asarray(twist, dtype=float)
    if not np.all(np.isfinite(t)) or abs(t[2]) <= _INF_TOL * max(norm(t), 1e-300):
        return None
    p = screws.point_from_twist(t)
    return p if np.all(np.isfinite(p)) else None


def _spread(points):
    if not points:
        return 0.0
    arr = np.asarray(points, dtype=float)
    return float(np.max(np.ptp(arr, axis=0)))


def _target_normalization(target):
    """The normalization (``frames.normalization``: the engine's one computation of the centre,
    ℓ and the whitened frame) of a file's ``target`` section -- its compliance, else its
    stiffness, symmetrized -- or None when it has no finite 3×3 matrix."""
    target = target if isinstance(target, dict) else {}
    for form in ("compliance", "stiffness"):
        value = target.get(form)
        if value is None:
            continue
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            continue
        if arr.shape == (3, 3) and np.all(np.isfinite(arr)):
            with np.errstate(all="ignore"):
                return normalization(0.5 * (arr + arr.T), form)
    return None


def _component_from_dict(kind, item, default_name):
    """One joint (``pos``) or spring (``point``, ``dir``, ``wrench``, ``attachments``) as the
    drawing's dict, with ``name``, ``fixed`` and ``value``; None when its geometry is unusable."""
    item = item or {}
    comp = {"name": str(item.get("name", default_name)), "fixed": bool(item.get("fixed", False))}
    return _READ[kind](comp, item)


def _joint_from_dict(comp, item):
    comp["pos"] = _vec2(item.get("position"))
    comp["value"] = _number(item.get("compliance"))
    return comp if comp["pos"] is not None else None


def _spring_from_dict(comp, item):
    p, d = _vec2(item.get("point")), _vec2(item.get("direction"))
    if p is None or d is None or not norm(d) > 0:
        return None
    comp["point"] = p
    comp["dir"] = d / norm(d)
    comp["wrench"] = screws.wrench_from_line(p, d)
    comp["value"] = _number(item.get("stiffness"))
    att = item.get("attachments")
    pts = [_vec2(a) for a in att] if isinstance(att, (list, tuple)) else []
    comp["attachments"] = (pts[0], pts[1]) if len(pts) == 2 and all(a is not None for a in pts) else None
    return comp


def _joint_item(mech, i):
    """Joint ``i`` of a Mechanism as a file's item (its position and compliance)."""
    return {"position": mech.geometry[i], "compliance": None if mech.values is None else mech.values[i]}


def _spring_item(mech, i):
    """Spring ``i`` of a Mechanism as a file's item (its axis, stiffness and attachments)."""
    g = mech.geometry[i]
    return {"point": g[:2], "direction": g[2:], "stiffness": None if mech.values is None else mech.values[i],
            "attachments": None if mech.attachments is None else list(mech.attachments[i])}


def _joint_points(comp):
    """The points a joint occupies: its position."""
    return [comp["pos"]]


def _spring_points(comp):
    """The points a spring occupies: its axis point and its two ends."""
    return [comp["point"], *comp["ends"]]


_READ = {SERIAL: _joint_from_dict, PARALLEL: _spring_from_dict}  # a file's item, read leniently
_ITEM = {SERIAL: _joint_item, PARALLEL: _spring_item}  # a Mechanism's component as a file's item
_POINTS_OF = {SERIAL: _joint_points, PARALLEL: _spring_points}  # what a component occupies


def _workspace_region(spec):
    """The region of a workspace in spec form (``{box: ...}``, ``{disk: ...}``, ``{polygon: ...}``,
    as ``Settings.workspace`` and a file's ``settings.workspace`` hold it) as the drawing's dict:
    ``{"kind": "polygon", "vertices": (n, 2)}`` (a box is its four corners) or ``{"kind": "disk",
    "centre", "radius"}``; None when there is none or it is not a valid workspace (a hand-edited
    file is drawn without it)."""
    if not isinstance(spec, dict) or not spec:
        return None
    from compliance_synth.errors import CsynthError
    from compliance_synth.workspace import Workspace

    try:
        region = Workspace.from_spec(spec)
    except (CsynthError, TypeError, ValueError):
        return None
    if region.kind == "disk":
        centre = _vec2(region.centre)
        radius = _number(region.radius)
        if centre is None or radius is None or not radius > 0:
            return None
        return {"kind": "disk", "centre": centre, "radius": radius}
    v = np.asarray(region.vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
        return None
    return {"kind": "polygon", "vertices": v}


def _workspace_points(ws):
    """Points whose bounding box is the workspace's (a disk's four extreme points)."""
    if ws is None:
        return []
    if ws["kind"] == "disk":
        c, r = ws["centre"], ws["radius"]
        return [c + np.array([r, 0.0]), c - np.array([r, 0.0]), c + np.array([0.0, r]), c - np.array([0.0, r])]
    return list(ws["vertices"])


class _Mech:
    """The mechanism as the diagram draws it.

    ``kind`` (:data:`duality.SERIAL` | :data:`duality.PARALLEL`); ``components``: dicts with ``name``, ``fixed``, ``value``
    and ``pos`` (joint) or ``point``, ``dir``, ``wrench``, ``attachments``, ``ends``,
    ``ends_given`` (spring); ``normalization`` of the target (or None), and from it ``centre``
    and ``ell``; the construction: ``has_construction``, ``roles`` (role -> component name),
    ``lines`` (name -> unit wrench), ``points`` (name -> point), ``ratio``; the units' names;
    ``workspace`` (:func:`_workspace_region`, or None).
    """

    def __init__(self, kind, components, normalization=None, *, length_unit=None, force_unit=None,
                 has_construction=False, roles=None, lines=None, points=None, ratio=None, count=None,
                 workspace=None):
        self.kind = kind
        self.workspace = workspace
        self.count = len(components) if count is None else count  # components in the file, drawn or not
        self.length_unit, self.force_unit = length_unit, force_unit
        self.normalization = normalization  # once: the centre, ℓ and the whitened frame
        self.centre = self._centre()
        self.ell = self._ell()
        self.components = components
        self.by_name = {c["name"]: c for c in components}
        self.has_construction = has_construction
        self.roles = {r: str((roles or {}).get(r, r)) for r in kind.names}
        self.lines = dict(lines or {})
        self.points = dict(points or {})
        self.ratio = ratio
        if kind.attached:
            self._spring_geometry()

    @classmethod
    def of(cls, mechanism):
        """From a :class:`compliance_synth.mechanism.Mechanism` or a mechanism file's plain dict."""
        from compliance_synth.mechanism import Mechanism

        return cls.from_mechanism(mechanism) if isinstance(mechanism, Mechanism) else cls.from_dict(mechanism)

    @classmethod
    def from_mechanism(cls, mech):
        """From a :class:`compliance_synth.mechanism.Mechanism`: its numbers as written and its
        target's one normalization (nothing parsed, nothing computed again)."""
        components = []
        for i, name in enumerate(mech.names):
            item = {"name": name, "fixed": bool(mech.fixed[i]) if mech.fixed else False}
            item.update(_ITEM[mech.kind](mech, i))
            comp = _component_from_dict(mech.kind, item, name)
            if comp is not None:
                components.append(comp)
        cons = mech.construction or {}
        units = mech.units or {}
        return cls(mech.kind, components, mech.target.normalization,
                   length_unit=units.get("length"), force_unit=units.get("force"),
                   has_construction=mech.construction is not None, roles=cons.get("roles") or {},
                   lines={k: w for k, spec in (cons.get("lines") or {}).items() if (w := _line_spec(spec)) is not None},
                   points={k: p for k, val in (cons.get("points") or {}).items() if (p := _vec2(val)) is not None},
                   ratio=_number(cons.get("ratio")), count=mech.n,
                   workspace=_workspace_region(mech.settings.workspace if mech.settings is not None else None))

    @classmethod
    def from_dict(cls, mech: dict):
        """Read the plain dict of a mechanism file, leniently: what is missing or malformed is
        left out (a component without a usable position or axis, a line or point that is null)."""
        mech = mech or {}
        written = mech.get("mechanism")
        kind = KINDS.get(written, SERIAL) if isinstance(written, str) else SERIAL
        units = mech.get("units") or {}
        units = units if isinstance(units, dict) else {}
        items = mech.get(kind.components) or []
        components = [c for i, item in enumerate(items)
                      if (c := _component_from_dict(kind, item, f"{kind.prefix}{i + 1}")) is not None]
        cons = mech.get("construction")
        has_construction = isinstance(cons, dict)
        cons = cons if has_construction else {}
        roles = cons.get("roles") if isinstance(cons.get("roles"), dict) else {}
        lines = {str(k): w for k, spec in (cons.get("lines") or {}).items() if (w := _line_spec(spec)) is not None}
        points = {str(k): p for k, val in (cons.get("points") or {}).items() if (p := _vec2(val)) is not None}
        settings = mech.get("settings")
        return cls(kind, components, _target_normalization(mech.get("target")),
                   length_unit=units.get("length"), force_unit=units.get("force"),
                   has_construction=has_construction, roles=roles, lines=lines, points=points,
                   ratio=_number(cons.get("ratio")), count=len(items) if isinstance(items, list) else None,
                   workspace=_workspace_region(settings.get("workspace") if isinstance(settings, dict) else None))

    def _centre(self):
        n = self.normalization
        if n is None:
            return None
        r = np.asarray(n.centre, float)
        return r if np.all(np.isfinite(r)) else None

    def _ell(self):
        """Characteristic length sqrt(tr(D)/c_phi) in the centre frame (docs/definitions.md), or None."""
        n = self.normalization
        val = float(n.ell) if n is not None else math.nan
        return val if math.isfinite(val) and val > 0 else None

    def _spring_geometry(self):
        """Attachment points of every spring (given, or the axis point +- half a length)."""
        pts = [c["point"] for c in self.components]
        spread = _spread(pts)
        length = self.ell if self.ell is not None else (spread if spread > 0 else 1.0)
        if spread > 0:
            length = min(max(length, 0.15 * spread), 0.6 * spread)
        for c in self.components:
            if c["attachments"] is None:
                c["ends"] = (c["point"] - 0.5 * length * c["dir"], c["point"] + 0.5 * length * c["dir"])
                c["ends_given"] = False
            else:
                c["ends"] = c["attachments"]
                c["ends_given"] = True

    def points_of(self, comp):
        """The points component ``comp`` occupies (a joint's position; a spring's axis point and ends)."""
        return _POINTS_OF[self.kind](comp)

    def component_points(self):
        """The points every component occupies, in order."""
        return [p for c in self.components for p in self.points_of(c)]

    def role(self, role_name):
        return self.by_name.get(self.roles.get(role_name, role_name))
