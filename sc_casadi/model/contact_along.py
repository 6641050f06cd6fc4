r"""Contact along a flexure: a whole strip against a rigid surface, split where it touches.

A :class:`StripContact` keeps every section of a flexure's centre line on the free side of a
rigid surface (:class:`~sc_casadi.model.constraints.Circle`,
:class:`~sc_casadi.model.constraints.HalfPlane` or a convex
:class:`~sc_casadi.model.constraints.Polygon`, fixed in any frame), frictionless. Where and
how long the strip touches is part of the answer; the solver
(:mod:`sc_casadi.solve.contact`) describes each answer by a *layout*: the strip's arc length
split into pieces at the contact boundaries,

* a **free** piece is a flexure of its own (:class:`Stretch`, its own Legendre series of the
  flexure's ``n`` terms), kept outside the surface at stations (:class:`StationContact`, point
  contacts along it; the solver checks the gap densely between them);
* a **contact** piece lies on the surface: on a circle of radius :math:`R` an arc of the
  surface's curvature :math:`\kappa_s = \mp 1/R`, on a flat face a straight piece
  (:class:`SurfaceArc`, no coordinates of its own), held on the surface where it does not
  start at the clamp by :class:`OnSurface` (on the surface and tangent to it);
* a **point** contact (a corner, a tip on a stop, a strip touching a circle at one section)
  is a boundary between two free pieces with a station on it.

Along a contact piece the moment :math:`EI\kappa_s` is constant, so the shear vanishes and
the internal force is an axial :math:`T` (constant: frictionless); the surface presses with
:math:`p = T\kappa_s` (:math:`T/R` on a circle, nothing on a flat face) and, where the strip
leaves it, with a concentrated force, the jump of the internal force. The piece boundaries
are parameters (one compiled model per layout shape), solved for by the solver: at a
boundary where the strip leaves the surface the free piece's curvature equals the surface's
(the moment is continuous). The internal force at a boundary is read as the gradient of the
Lagrangian with respect to a virtual cut, three parameters of every piece that are zero
(the rigid motion of everything beyond it).

Examples
--------
>>> from sc_casadi.model.constraints import Circle
>>> from sc_casadi.model.contact_along import StripContact
>>> StripContact("beam", Circle((0.0, -1.0), 1.0)).stations
32
"""

import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np

from ..errors import ModelError
from .assembly import Chain, Point, frame_bodies
from .basis import angle_basis, gauss_legendre
from .checks import check_count, check_positive
from .constraints import SURFACES, Circle, Contact, HalfPlane, Polygon, SurfaceHeld
from .flexure import SPLIT_TOL, Flexure
from .mechanism import PENETRATION_TOL, Mechanism
from .se2 import Pose, compose

__all__ = ["StripContact", "Stretch", "SurfaceArc", "StationPoint", "StationContact",
           "PointOnSurface", "OnSurface", "Piece", "Layout", "expand", "surface_gap",
           "surface_normal", "arc_points", "polygon_feature", "polygon_world", "face_of",
           "CUT", "LinkContact", "link_start_name", "SurfaceSet", "nearest_member",
           "weight_refusal", "rest_penetration", "start_problem", "check_starts"]

CUT = 3  # parameters of a piece's virtual cut (x, y, angle), always zero
ARC_NODES = 24  # Gauss nodes of a contact piece's pose (exact to rounding for |kappa s| < 2 pi)
MAX_STATIONS = 2000


@dataclass(frozen=True)
class StripContact:
    """Frictionless contact of the whole flexure named ``flexure`` with a rigid ``surface``.

    ``stations`` is the number of points of the first, plain solve at which the strip is
    kept outside (the solver refines: pieces split at the contact boundaries, a dense check).
    The centre line is what stays outside: for a strip of thickness ``t`` give the surface
    grown by ``t / 2``.
    """

    flexure: str
    surface: object
    stations: int = 32

    def __post_init__(self):
        if not isinstance(self.flexure, str) or not self.flexure:
            raise ModelError("a strip contact names its flexure (a non-empty string)")
        if not isinstance(self.surface, (*SURFACES, SurfaceSet)):
            raise ModelError(f"contact along {self.flexure!r}: the surface is a "
                             f"{type(self.surface).__name__}; use Circle, HalfPlane or Polygon")
        check_count(self.stations, f"contact along {self.flexure!r}: stations", 4, MAX_STATIONS)


@dataclass(frozen=True)
class Stretch(Flexure):
    """A free piece of a split flexure: a smooth-curvature flexure of its own length, after
    a virtual cut. Parameters ``[L, EI, mass per length, cut x, cut y, cut angle]`` (the cut
    always zero: the gradient there is the internal force)."""

    n_parameters = 3 + CUT

    def structure(self):
        return ("stretch", *super().structure())

    def parameters(self):
        return np.r_[super().parameters(), np.zeros(CUT)]

    # ``p`` is passed whole to Flexure's methods: they read L, EI and mass per length from
    # p[:3] and a split piece's arc lengths after this class's n_parameters (the cut's).
    def transform(self, q, p):
        return compose((p[3], p[4], p[5]), super().transform(q, p))

    def pose_at(self, q, p, s, stretch=None):
        return compose((p[3], p[4], p[5]), super().pose_at(q, p, s, stretch))

    def pose_at_fraction(self, q, p, u):
        """:meth:`pose_at` at the fixed fraction ``u`` of the length (a station): the Gauss
        nodes on ``[0, u L]`` are numbers, so the angles there are linear in ``q`` with
        constant coefficients (a graph far smaller than for a symbolic arc length). On a
        piece split at points along it (a load there) the pose inside the stretch that holds
        it."""
        if self.splits:
            return self.pose_at(q, p, u * p[0], self.stretch_of(u * self.length))
        x, w = gauss_legendre(max(6, math.ceil(self.nodes * u)))
        phi = ca.mtimes(ca.DM(angle_basis(self.n, u * (1.0 + x) - 1.0)), q)
        half = u * p[0] / 2
        local = (half * ca.mtimes(ca.DM(w).T, ca.cos(phi)),
                 half * ca.mtimes(ca.DM(w).T, ca.sin(phi)),
                 ca.mtimes(ca.DM(angle_basis(self.n, np.array([2.0 * u - 1.0]))), q))
        return compose((p[3], p[4], p[5]), local)

    def first_moment(self, q, p):
        m, sx, sy = super().first_moment(q, p)
        c, s = ca.cos(p[5]), ca.sin(p[5])
        return m, m * p[3] + c * sx - s * sy, m * p[4] + s * sx + c * sy


@dataclass(frozen=True)
class SurfaceArc:
    """A contact piece: the strip lying on the surface, of constant ``curvature`` (the
    surface's, signed as the strip turns; 0 on a flat face), no coordinates of its own.
    Parameters ``[L, EI, mass per length, cut at the start (x, y, angle), curvature, cut at
    the end (x, y, angle)]``: the gradients at the two cuts are the internal forces just
    before the piece and just after it."""

    name: str
    length: float
    EI: float
    curvature: float = 0.0
    mass_per_length: float = 0.0
    E: float | None = None
    c: float | None = None

    kind = "arc"
    nq = 0
    n_parameters = 4 + 2 * CUT
    has_length = True
    model = "surface_arc"

    def __post_init__(self):
        check_positive(self.length, f"contact piece {self.name!r}: length")
        check_positive(self.EI, f"contact piece {self.name!r}: EI")

    def structure(self):
        return ("arc",)

    def parameters(self):
        return np.r_[self.length, self.EI, self.mass_per_length, np.zeros(CUT),
                     self.curvature, np.zeros(CUT)]

    def rest(self):
        return np.zeros(0)

    def elastic_scale(self):
        return self.EI / self.length

    def extent(self):
        return self.length

    def pose_at(self, q, p, s):
        nodes, weights = gauss_legendre(ARC_NODES)
        k = p[6]
        phi = k * s * (1.0 + ca.DM(nodes)) / 2.0
        w = ca.DM(weights).T
        local = (s / 2 * ca.mtimes(w, ca.cos(phi)), s / 2 * ca.mtimes(w, ca.sin(phi)), k * s)
        return compose((p[3], p[4], p[5]), local)

    def transform(self, q, p):
        return compose(self.pose_at(q, p, p[0]), (p[7], p[8], p[9]))

    def energy(self, q, p):
        return p[1] * p[6] ** 2 * p[0] / 2

    def first_moment(self, q, p):
        nodes, weights = gauss_legendre(8)
        mx = my = 0.0
        for x, w in zip(nodes, weights):
            px, py, _ = self.pose_at(q, p, p[0] * (1 + x) / 2)
            mx, my = mx + w * px, my + w * py
        m = p[2] * p[0]
        return m, m * mx / 2, m * my / 2

    def curvature_at(self, s):
        return np.full(np.shape(s), self.curvature)

    def shape(self, q, num=101):
        s = np.linspace(0.0, self.length, num)
        return arc_points(self.curvature, s)


def arc_points(k, s):
    """``(x, y)`` of an arc of curvature ``k`` from the origin along +x, at arc lengths ``s``."""
    s = np.asarray(s, dtype=float)
    u = k * s
    small = np.abs(u) < 1e-6
    x = np.where(small, s * (1 - u**2 / 6), np.sin(u) / np.where(small, 1.0, k))
    y = np.where(small, s * u / 2, (1 - np.cos(u)) / np.where(small, 1.0, k))
    return x, y


@dataclass(frozen=True)
class StationPoint(Point):
    """A point on a free piece at the fixed ``fraction`` of its length (``s`` is kept equal
    to ``fraction * length``): its pose graph has constant Gauss nodes."""

    fraction: float | None = None
    divides: ClassVar[bool] = False  # a check of the gap, not a load: no split here

    def structure(self):
        return (self.frame, "station", self.fraction)


@dataclass(frozen=True)
class SurfaceSet:
    r"""Several rigid surfaces one flexure must stay outside of, fixed in one ``frame``: the
    union of the bodies. Its gap is the smallest of theirs,
    :math:`g = \min_j g_j`, so a station outside it is outside every one (a strip between
    two cylinders, pressed by one onto a flat). The solver treats it as one surface and
    reports each member's forces under its own contact."""

    members: tuple

    def __post_init__(self):
        if len(self.members) < 2 or not all(isinstance(m, SURFACES) for m in self.members):
            raise ModelError("a surface set holds two or more of Circle, HalfPlane, Polygon")
        frames = {m.frame for m in self.members}
        if len(frames) != 1:
            raise ModelError(f"the surfaces on one flexure are fixed in one frame; they are "
                             f"in {', '.join(sorted(frames))}")

    @property
    def frame(self):
        return self.members[0].frame

    @property
    def shape(self):
        return "set:" + ",".join(m.shape for m in self.members)

    @property
    def n_parameters(self):
        return sum(m.n_parameters for m in self.members)

    def parameters(self):
        return np.concatenate([m.parameters() for m in self.members])

    def gap(self, pose, frame, p):
        out, i = None, 0
        for m in self.members:
            g = m.gap(pose, frame, p[i:i + m.n_parameters])
            out = g if out is None else ca.fmin(out, g)
            i += m.n_parameters
        return out


def nearest_member(surface, xy, frame_pose):
    """The member of a :class:`SurfaceSet` nearest to the world point ``xy`` (the surface
    itself if it is not a set), and its index (0)."""
    if not isinstance(surface, SurfaceSet):
        return surface, 0
    gaps = [abs(float(surface_gap(m, [xy], frame_pose)[0])) for m in surface.members]
    j = int(np.argmin(gaps))
    return surface.members[j], j


@dataclass(frozen=True)
class StationContact(Contact):
    """A station of a strip contact: a point contact whose point starts from a solved shape,
    not from rest (the solver checks it); its surface may be a :class:`SurfaceSet`."""

    open_at_rest = False

    def __post_init__(self):
        if not isinstance(self.surface, SurfaceSet):
            super().__post_init__()


@dataclass(frozen=True)
class PointOnSurface(Contact):
    """A point contact held closed (an equality, the gap zero): a point contact of a solved
    layout, whose force the solver checks pushes."""

    equality = True
    open_at_rest = False


@dataclass(frozen=True)
class OnSurface(SurfaceHeld):
    """A contact piece's start held on a circle or a line (a polygon's face): the point on
    the surface and its tangent along it (two equalities: the gap, and the gap's slope along
    the point's x axis)."""

    point: str
    surface: object

    size = 2
    equality = True

    def __post_init__(self):
        if not isinstance(self.surface, (Circle, HalfPlane)):
            raise ModelError("a contact piece lies on a circle or a line")

    def structure(self):
        return ("on_surface", self.surface.shape, self.point, self.surface.frame)

    def residual(self, pa, frame, p):
        xy = ca.SX.sym("xy", 2)
        g = self.surface.gap((xy[0], xy[1], 0.0), frame, p)
        slope = ca.mtimes(ca.jacobian(g, xy), ca.vertcat(ca.cos(pa[2]), ca.sin(pa[2])))
        at = ca.vertcat(pa[0], pa[1])
        return [ca.substitute(g, xy, at), ca.substitute(slope, xy, at)]

    def reaction_entry(self, residual, force, active):
        return {"kind": "on_surface"}

    def is_angle(self):
        return [False, True]


@dataclass(frozen=True)
class LinkContact(SurfaceHeld):
    r"""Frictionless contact of a rigid link's centre line, the segment
    :math:`a + t\,\ell\,e`, :math:`t \in [0, 1]`, from its proximal pose :math:`(a, e)` (the
    named ``point``, at the link's start) along the link's length ``length``, with a rigid
    ``surface``: the segment stays outside it everywhere. Residuals (inequalities, each
    :math:`\ge 0`; each one's multiplier a concentrated force):

    * circle (centre :math:`c`, radius :math:`R`): the distance of its nearest point,
      :math:`|a + t^*\ell e - c| - R`, :math:`t^* = \mathrm{clip}((c - a)\cdot e/\ell, 0, 1)`
      (one residual, continuously differentiable: the touch may slide along the link);
    * half-plane: the two ends' gaps (the segment is outside a half-plane exactly when both
      ends are; a link lying flat on it presses at both);
    * polygon: the two ends' gaps, and per vertex :math:`v_i` its side of the link's line,
      :math:`\sigma\, n\cdot(v_i - a)`, where it projects inside the segment (:math:`\sigma`:
      the side the polygon's centroid lies on; elsewhere its distance from the nearer end):
      a vertex pressing the link's side, or an end on a face.
    """

    point: str
    surface: object
    length: float

    equality = False
    # Made by expand() from a StripContact, whose rule of where it may start
    # (start_problem) the solve checks before: not the mechanism's point rule again.
    open_at_rest = False

    def __post_init__(self):
        if not isinstance(self.surface, SURFACES):
            raise ModelError(f"link contact at {self.point!r}: the surface is a "
                             f"{type(self.surface).__name__}; use Circle, HalfPlane or Polygon")
        check_positive(self.length, f"link contact at {self.point!r}: length")

    @property
    def size(self):
        if isinstance(self.surface, Circle):
            return 1
        if isinstance(self.surface, HalfPlane):
            return 2
        return 2 + len(self.surface.vertices)

    @property
    def n_parameters(self):
        return 1 + self.surface.n_parameters

    def structure(self):
        return ("link_contact", self.surface.shape, self.point, self.surface.frame,
                self.surface.n_parameters)

    def parameters(self):
        return np.r_[self.length, self.surface.parameters()]

    def ends(self, pa, p):
        """The segment's ends (symbolic ``(x, y, angle)``)."""
        c, s = ca.cos(pa[2]), ca.sin(pa[2])
        return (pa[0], pa[1], pa[2]), (pa[0] + p[0] * c, pa[1] + p[0] * s, pa[2])

    def residual(self, pa, frame, p):
        a, b = self.ends(pa, p)
        q = p[1:]
        surf = self.surface
        if isinstance(surf, Circle):
            cx, cy, _ = compose(frame, (q[0], q[1], 0.0))
            ex, ey = ca.cos(pa[2]), ca.sin(pa[2])
            t = ca.fmin(ca.fmax((cx - a[0]) * ex + (cy - a[1]) * ey, 0.0), p[0])
            return [ca.sqrt((a[0] + t * ex - cx) ** 2 + (a[1] + t * ey - cy) ** 2 + 1e-300)
                    - q[2]]
        out = [surf.gap(a, frame, q), surf.gap(b, frame, q)]
        if isinstance(surf, HalfPlane):
            return out
        m = len(surf.vertices)
        verts = [compose(frame, (q[2 * i], q[2 * i + 1], 0.0))[:2] for i in range(m)]
        ex, ey = ca.cos(pa[2]), ca.sin(pa[2])
        gx = sum(v[0] for v in verts) / m - a[0]
        gy = sum(v[1] for v in verts) / m - a[1]
        side = ca.sign(-ey * gx + ex * gy)
        for vx, vy in verts:
            dx, dy = vx - a[0], vy - a[1]
            t = dx * ex + dy * ey
            across = side * (-ey * dx + ex * dy)
            beyond = ca.if_else(t < 0.0, ca.sqrt(dx ** 2 + dy ** 2 + 1e-300),
                                ca.sqrt((vx - b[0]) ** 2 + (vy - b[1]) ** 2 + 1e-300))
            out.append(ca.if_else((t >= 0.0) * (t <= p[0]), across, beyond))
        return out

    def reaction_entry(self, residual, force, active):
        return {"kind": "link_contact", "gap": float(np.min(residual)),
                "normal_force": float(np.sum(force)), "active": bool(np.any(active))}

    def is_angle(self):
        return [False] * self.size


def weight_refusal(contact_name, flexure, loads):
    r"""Why a strip contact cannot take ``loads`` on ``flexure``, or None: the strip's own
    weight (``mass_per_length`` under a gravity load) would act along its contact regions,
    where the report holds the tension constant and the pressure at :math:`T|\kappa_s|`
    (a distributed load there changes both). Point loads along the strip are taken.

    Examples
    --------
    >>> from sc_casadi import Flexure, Gravity
    >>> weight_refusal("m", Flexure("beam", 1.0, 1.0), [Gravity((0.0, -9.81))]) is None
    True
    """
    if float(getattr(flexure, "mass_per_length", 0.0) or 0.0) > 0.0 and any(
            getattr(load, "kind", "") == "gravity" for load in loads):
        return (f"contact {contact_name!r}: flexure {flexure.name!r} has a mass per length "
                "and a gravity load acts: its weight along a contact region is not supported "
                "(the contact forces there assume no distributed load); set the flexure's "
                "mass_per_length to 0 (its weight as point forces along it, which are), or "
                "remove the gravity load")
    return None


def link_start_name(contact, link):
    """The name of the point at the start of a contacted ``link`` (its proximal pose)."""
    return f"{contact}~{link}.start"


@dataclass(frozen=True)
class Piece:
    """One piece of a split strip: ``kind`` ``"free"`` or ``"contact"`` over
    ``[start, end]``; a contact piece has the surface's signed ``curvature`` and is
    ``anchored`` (held on the surface by :class:`OnSurface`) unless it starts at the clamp;
    ``face`` is the line it lies on for a polygon."""

    kind: str
    start: float
    end: float
    curvature: float = 0.0
    anchored: bool = False
    face: object = None

    @property
    def length(self):
        return self.end - self.start


@dataclass(frozen=True)
class Layout:
    """How one contacted flexure is split: its ``pieces`` (covering ``[0, L]`` in order),
    the station fractions of each free piece and the arc lengths of point contacts."""

    pieces: tuple
    fractions: tuple  # per piece: station fractions in [0, 1] (empty for contact pieces)
    ends: tuple = ()  # per piece: the point contact at its end, or None

    def end(self, k):
        """The point contact at the end of piece ``k``: ``("corner", vertex, side)`` (a
        polygon's vertex, in the surface's frame, on the tangent line of the strip there, the
        polygon on the strip's ``side``: +1 its left), ``("touch", face)`` (the end on the
        surface or a polygon's face line), or None."""
        return self.ends[k] if k < len(self.ends) else None


def piece_name(flexure, k, count):
    """The frame name of piece ``k`` of ``count``: the last keeps the flexure's name."""
    return flexure if k == count - 1 else f"{flexure}~{k}"


def station_name(contact, k, j):
    return f"{contact}~{k}.{j}"


def _split_elements(e, layout):
    out = []
    count = len(layout.pieces)
    for k, pc in enumerate(layout.pieces):
        name = piece_name(e.name, k, count)
        if pc.kind == "free":
            out.append(Stretch(name, pc.length, e.EI, n=e.n, quadrature_nodes=e.quadrature_nodes,
                               mass_per_length=e.mass_per_length, E=e.E, c=e.c,
                               allowable_stress=e.allowable_stress))
        else:
            out.append(SurfaceArc(name, pc.length, e.EI, pc.curvature, e.mass_per_length,
                                  e.E, e.c))
    return out


def _remap_point(pt, layouts, elements):
    """A point along a split flexure moves to the piece that holds its arc length; a point
    at a piece's end (the solver splits every layout at the points along the strip) to that piece's
    tip frame, so that it acts beyond the piece's end cut (what the contact forces read)."""
    if pt.s is None or pt.frame not in layouts:
        return pt
    layout = layouts[pt.frame]
    count = len(layout.pieces)
    total = layout.pieces[-1].end
    for k, pc in enumerate(layout.pieces):
        if k < count - 1 and pt.divides and abs(pt.s - pc.end) <= SPLIT_TOL * total:
            return Point(piece_name(pt.frame, k, count), pt.at)
        if pt.s <= pc.end or k == count - 1:
            return Point(piece_name(pt.frame, k, count), pt.at, min(max(pt.s - pc.start, 0.0),
                                                                   pc.length))
    return pt


def expand(assembly, contacts, layouts, chain_name="strip", links=None):
    """The mechanism that solves ``assembly`` with the strip ``contacts`` in ``layouts``.

    Each contacted flexure becomes its pieces in series (the last keeps the flexure's name,
    so its tip frame, the points on it and the loads keep theirs), each free piece carries
    its stations (point contacts named ``contact~piece.station``) and each anchored contact
    piece an :class:`OnSurface` closure. A :class:`Chain` becomes a one-chain mechanism
    named ``chain_name`` on a ground at the chain's base pose (with ``~`` appended while
    that name is one of the chain's frames: a chain and an element never share a name).

    Parameters
    ----------
    assembly : Chain or Mechanism
    contacts : mapping of str to StripContact
    layouts : mapping of str to Layout
        By contact name.
    links : mapping of str to StripContact, optional
        Contacts naming a rigid link: each adds a point at the link's start (its proximal
        pose, named :func:`link_start_name`) and a :class:`LinkContact` of the link's
        segment with the surface, named as the contact.
    """
    by_flexure = {c.flexure: (name, layouts[name]) for name, c in contacts.items()}
    flex_layouts = {f: lay for f, (_, lay) in by_flexure.items()}
    if isinstance(assembly, Chain):
        while chain_name in assembly.frame_names or chain_name in assembly.points:
            chain_name += "~"
        chains = {chain_name: Chain(assembly.elements, assembly.points, Pose())}
        mounts, points, springs, constraints, base = {}, {}, {}, {}, assembly.base
    else:
        chains = dict(assembly.chains)
        mounts = dict(assembly.mounts)
        own = {n for ch in chains.values() for n in ch.points}
        points = {n: p for n, p in assembly.points.items() if n not in own}
        springs, constraints, base = dict(assembly.springs), dict(assembly.constraints), \
            assembly.base
    new_chains = {}
    for cname, chain in chains.items():
        elements = []
        for e in chain.elements:
            if e.name in flex_layouts:
                elements += _split_elements(e, flex_layouts[e.name])
            else:
                elements.append(e)
        pts = {n: _remap_point(p, flex_layouts, elements) for n, p in chain.points.items()}
        new_chains[cname] = Chain(elements, pts, chain.base)
    points = {n: _remap_point(p, flex_layouts, None) for n, p in points.items()}
    for cname_contact, contact in contacts.items():
        layout = layouts[cname_contact]
        count = len(layout.pieces)
        for k, (pc, fr) in enumerate(zip(layout.pieces, layout.fractions)):
            frame = piece_name(contact.flexure, k, count)
            if pc.kind == "contact":
                if pc.anchored:
                    pname = station_name(cname_contact, k, "start")
                    points[pname] = Point(frame, (0.0, 0.0), 0.0)
                    constraints[f"{cname_contact}~{k}.on"] = OnSurface(pname, pc.face)
                continue
            for j, u in enumerate(fr):
                pname = station_name(cname_contact, k, j)
                points[pname] = StationPoint(frame, (0.0, 0.0), float(u) * pc.length, float(u))
                constraints[pname] = StationContact(pname, contact.surface)
            end = layout.end(k)
            if end is not None:
                pname = station_name(cname_contact, k, "end")
                if end[0] == "corner":
                    # the vertex on the strip's tangent line at the piece's end
                    points[pname] = Point(contact.surface.frame, end[1])
                    constraints[pname] = PointOnSurface(
                        pname, HalfPlane((0.0, 0.0), (0.0, end[2]), frame))
                else:
                    points[pname] = StationPoint(frame, (0.0, 0.0), pc.length, 1.0)
                    constraints[pname] = PointOnSurface(pname, end[1])
    for lname, contact in (links or {}).items():
        for cname, chain in new_chains.items():
            names = [e.name for e in chain.elements]
            if contact.flexure in names:
                k = names.index(contact.flexure)
                start = link_start_name(lname, contact.flexure)
                points[start] = Point(names[k - 1] if k else cname, (0.0, 0.0))
                constraints[lname] = LinkContact(start, contact.surface,
                                                 chain.elements[k].length)
    return Mechanism(new_chains, mounts=mounts, points=points, springs=springs,
                     constraints=constraints, base=base)


# -- numeric geometry of the surfaces ------------------------------------------------------
def _world(frame_pose, xy):
    c, s = math.cos(frame_pose.angle), math.sin(frame_pose.angle)
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    return np.c_[frame_pose.x + c * xy[:, 0] - s * xy[:, 1],
                 frame_pose.y + s * xy[:, 0] + c * xy[:, 1]]


def polygon_world(surface, frame_pose):
    """The vertices of a polygon in the world."""
    return _world(frame_pose, np.array(surface.vertices))


def surface_gap(surface, xy, frame_pose):
    """Signed distance of world points ``xy`` (N x 2) from ``surface`` (fixed in a frame at
    ``frame_pose``): positive outside. The same gap as the symbolic contacts'."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    if isinstance(surface, SurfaceSet):
        return np.min([surface_gap(m, xy, frame_pose) for m in surface.members], axis=0)
    if isinstance(surface, Circle):
        c = _world(frame_pose, [surface.center])[0]
        return np.hypot(xy[:, 0] - c[0], xy[:, 1] - c[1]) - surface.radius
    if isinstance(surface, HalfPlane):
        p0 = _world(frame_pose, [surface.through])[0]
        a = frame_pose.angle
        n = (math.cos(a) * surface.normal[0] - math.sin(a) * surface.normal[1],
             math.sin(a) * surface.normal[0] + math.cos(a) * surface.normal[1])
        return n[0] * (xy[:, 0] - p0[0]) + n[1] * (xy[:, 1] - p0[1])
    v = polygon_world(surface, frame_pose)
    depth = np.full(len(xy), -np.inf)
    dist = np.full(len(xy), np.inf)
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        e = b - a
        side = (e[1] * (xy[:, 0] - a[0]) - e[0] * (xy[:, 1] - a[1])) / np.hypot(*e)
        t = np.clip(((xy - a) @ e) / (e @ e), 0.0, 1.0)
        d = np.hypot(xy[:, 0] - a[0] - t * e[0], xy[:, 1] - a[1] - t * e[1])
        depth, dist = np.maximum(depth, side), np.minimum(dist, d)
    return np.where(depth > 0, dist, depth)


def rest_penetration(assembly, contact, clamp_only=False):
    """``(depth, s)``: how deep the unloaded element of a :class:`StripContact` (a
    smooth-curvature flexure or a link, straight at rest) lies inside its surface at its
    deepest section, and that section's arc length (``clamp_only``: at its start, s = 0);
    ``depth <= 0`` where it is outside.

    A link's contact must start open or touching (:class:`LinkContact`, as a point
    contact); a strip may start inside (the solve pushes it out), but not with its clamp
    inside a surface on the clamp's own body. The gap of a convex body (circle, half-plane,
    convex polygon) is a convex function along a straight segment, so its least value is
    found by a golden-section search."""
    frames, _, _ = assembly.model().evaluate(assembly.rest(), assembly.parameters())
    for frame, _, chain in assembly.subchains():
        names = [e.name for e in chain.elements]
        if contact.flexure in names:
            k = names.index(contact.flexure)
            start = frames[names[k - 1] if k else (frame or "base")]
            length = chain.elements[k].length
            break
    else:
        raise ModelError(f"a strip contact names {contact.flexure!r}, no element of the "
                         f"assembly")
    along = (math.cos(start.angle), math.sin(start.angle))

    def gap(t):
        xy = [start.x + t * length * along[0], start.y + t * length * along[1]]
        return float(surface_gap(contact.surface, [xy], frames[contact.surface.frame])[0])

    if clamp_only:
        return -gap(0.0), 0.0
    lo, hi = 0.0, 1.0
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    ga, gb = gap(a), gap(b)
    for _ in range(60):  # the bracket shrinks to 0.618^60 = 3e-13 of the length
        if ga < gb:
            hi, b, gb = b, a, ga
            a = hi - ratio * (hi - lo)
            ga = gap(a)
        else:
            lo, a, ga = a, b, gb
            b = lo + ratio * (hi - lo)
            gb = gap(b)
    t, g = min(((0.0, gap(0.0)), (1.0, gap(1.0)), ((lo + hi) / 2, gap((lo + hi) / 2))),
               key=lambda c: c[1])
    return -g, t * length


def start_problem(assembly, name, contact):
    """``(at the element, reason)`` if the :class:`StripContact` ``contact`` named ``name``
    can never hold or never changes in the unloaded ``assembly``, else None: the one rule
    of where a strip contact may start, which the scenario check (at its key path and line)
    and the solve (:func:`check_starts`) both apply.

    A link's contact must start open or touching (within ``PENETRATION_TOL`` of the
    assembly's length), as a point contact: one penetrated at rest would be pushed out on
    an arbitrary side. A flexure's may start inside, the solve pushing the strip out (an
    object indenting a finger), but not where its clamp (the section at s = 0) is inside a
    surface fixed on the clamp's own body, which it can never leave. A link on the body the
    surface is fixed in never changes its gap. ``at the element``: True where the element
    named (the contact's ``flexure``) is at fault, False where the surface's place is."""
    frame_body, proximal = frame_bodies((f, m, c.elements) for f, m, c in
                                        assembly.subchains())
    e = next((x for x in assembly.elements if x.name == contact.flexure), None)
    if e is None:
        raise ModelError(f"contact {name!r} names {contact.flexure!r}, no element of the "
                         f"assembly", subject=("contact", name))
    tol = PENETRATION_TOL * assembly.characteristic_length()
    frame = contact.surface.frame
    same = frame_body.get(proximal[e.name]) == frame_body.get(frame, frame)
    if e.kind == "link":
        if same:
            return True, (f"link {e.name!r} is on the body the surface is fixed in (frame "
                          f"{frame!r}, no joint between them), so its gap never changes; "
                          f"fix the surface in another frame (frame: base for the ground) or "
                          f"name a link on a moving body")
        depth, s = rest_penetration(assembly, contact)
        if depth > tol:
            return False, (f"contact {name!r}: the unloaded link {e.name!r} is {depth:.6g} "
                           f"inside the surface at s = {s:.6g} along it; a contact must start "
                           f"open or touching: move the surface or the link by at least that "
                           f"much")
        return None
    if not same:  # the surface moves with respect to the clamp
        return None
    depth, _ = rest_penetration(assembly, contact, clamp_only=True)
    if depth > tol:
        return False, (f"contact {name!r}: the clamp of flexure {e.name!r} (its section at s = "
                       f"0) is {depth:.6g} inside the surface and on the "
                       f"body the surface is fixed in, so the strip can never get out; move "
                       f"the surface or the clamp by at least that much")
    return None


def check_starts(assembly, contacts):
    """Raise a :class:`~sc_casadi.errors.ModelError` (its subject the contact) for the
    first of ``contacts`` (``{name: StripContact}``) that cannot start in the unloaded
    ``assembly`` (:func:`start_problem`)."""
    for name, contact in contacts.items():
        why = start_problem(assembly, name, contact)
        if why is not None:
            raise ModelError(why[1], subject=("contact", name))


def surface_normal(surface, xy, frame_pose):
    """The outward unit normal of ``surface`` at (the point nearest to) world points
    ``xy``: the direction a frictionless contact pushes."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    h = 1e-7 * max(1.0, float(np.max(np.abs(xy))))
    gx = (surface_gap(surface, xy + [h, 0], frame_pose)
          - surface_gap(surface, xy - [h, 0], frame_pose)) / (2 * h)
    gy = (surface_gap(surface, xy + [0, h], frame_pose)
          - surface_gap(surface, xy - [0, h], frame_pose)) / (2 * h)
    size = np.hypot(gx, gy)
    return np.c_[gx, gy] / np.where(size > 0, size, 1.0)[:, None]


def polygon_feature(surface, xy, frame_pose, tol):
    """Per world point the polygon feature nearest to it: ``("edge", i)`` (vertex ``i`` to
    ``i + 1``) or ``("vertex", i)`` where it is within ``tol`` of a vertex."""
    v = polygon_world(surface, frame_pose)
    out = []
    for p in np.atleast_2d(xy):
        dv = np.hypot(*(v - p).T)
        i = int(np.argmin(dv))
        if dv[i] <= tol:
            out.append(("vertex", i))
            continue
        best, which = np.inf, 0
        for j in range(len(v)):
            a, b = v[j], v[(j + 1) % len(v)]
            e = b - a
            t = np.clip((p - a) @ e / (e @ e), 0, 1)
            d = np.hypot(*(p - a - t * e))
            if d < best:
                best, which = d, j
        out.append(("edge", which))
    return out


def face_of(surface, feature, frame_pose):
    """The line (a :class:`HalfPlane` in the surface's frame) of a polygon's edge, or the
    surface itself for a circle or a half-plane."""
    if not isinstance(surface, Polygon):
        return surface
    i = feature[1]
    a, b = np.array(surface.vertices[i]), np.array(surface.vertices[(i + 1) % len(
        surface.vertices)])
    e = b - a
    return HalfPlane(tuple(a), (e[1], -e[0]), surface.frame)
