r"""Contact along flexures: the solver that finds where a strip touches, and how hard.

A mechanism with :class:`~sc_casadi.model.contact_along.StripContact` s is solved in three
stages, each an ordinary constrained equilibrium (:mod:`sc_casadi.solve.constrained`, the
same verdict, :func:`~sc_casadi.solve.verify.verdict`) of the mechanism with the contacted
flexures split (:func:`~sc_casadi.model.contact_along.expand`):

1. **Plain**: every contacted flexure whole, kept outside at ``stations`` points (point
   contacts, inequalities in IPOPT), loaded from rest. This is also the baseline the benchmark
   compares with (``method="plain"``).
2. **Layout**: the touching stations give the contact regions: a run of them a contact
   piece (the strip on the surface: an arc of the surface's curvature, or straight on a flat
   face), a lone one a point contact (a corner, a tip on a stop). The strip is split at the
   region ends into free pieces, each its own Legendre series, and contact pieces.
3. **Boundaries**: each region end is solved for. Where the strip leaves the surface at
   :math:`b` the free piece's curvature must equal the surface's (the moment is continuous;
   the concentrated force at :math:`b` does the rest): with
   :math:`h(b) = \sigma(\kappa_f(b^+) - \kappa_s) L` (:math:`\sigma` the side of the
   surface), :math:`h > 0` where the strip leaves cleanly and the free piece touches again
   where :math:`b` is too short, so :math:`b` is the clean side's root of :math:`h`, found
   by secant steps bracketed by bisection. A point contact's arc length is where the strip
   passes closest to the surface (a fixed point). Then a dense check of the gap along every
   free piece (``DENSE`` samples a piece) adds stations where the strip dips between them.
   The answer is a contact equilibrium only where every region end is settled (the
   moment's jump :math:`EI|h|/L` within ``END_MISMATCH`` of the strip's moment scale,
   :math:`\max(EI/L, F L)`) and every point contact pushes: a layout that
   cannot settle (a neighbour's region the strip has left, started from another load or
   geometry) is never reported as converged.

**Loads along the strip** (a force, a moment, a tendon's guide or anchor at a point with
``s``): every layout is also split at their arc lengths, the *cuts* (the point at the end
of the piece before, beyond its end cut). A cut inside a contact region splits it into two
contact pieces, the second continuing the first on the surface; a region end that would
cross a cut is moved past it and the layout rebuilt from its regions. At a cut on the
surface the internal force jumps by the load :math:`G` and the surface's concentrated force
:math:`P\nu`: with :math:`n(c^\mp) = T_{1,2}\,t`,

.. math::

    T_1 = T_2 + G\cdot t, \qquad P = -G\cdot\nu ,

:math:`G` read as the jump of the two pieces' end-cut forces. A concentrated force that
pulls (:math:`P < 0`: the load lifts the strip off there) is no contact equilibrium.

The contact forces (:func:`contact_report`): on a contact piece the shear vanishes
(:math:`EI\kappa` is constant), the axial force :math:`T = n(b^+)\cdot t(b)` is constant,
the surface presses with :math:`p = T|\kappa_s|` along it and with the concentrated
:math:`P_b = -n(b^+)\cdot\nu(b)` where the strip leaves it (and
:math:`P_a = (n(a^-) - T t(a))\cdot\nu(a)` where it lands). The internal forces
:math:`n` are the gradients of the Lagrangian :math:`V - \nu\cdot c` with respect to the
pieces' virtual cuts (zero parameters). A point contact's force is its station's multiplier.

Examples
--------
A strip clamped tangent to a mandrel of radius 0.8 L, pushed down at its tip by
:math:`3 EI/L^2`, lies on it up to :math:`s^* = 0.4227 L`
(:func:`~sc_casadi.reference.mandrel.solve_mandrel`):

>>> from sc_casadi import Chain, Flexure, Point, Force
>>> from sc_casadi.model.constraints import Circle
>>> from sc_casadi.model.contact_along import StripContact
>>> from sc_casadi.solve.contact import solve_contact
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
>>> res = solve_contact(chain, [Force("tip", (0.0, -3.0))],
...                     {"mandrel": StripContact("beam", Circle((0.0, -0.8), 0.8))})
>>> res.converged, [round(r["to_s"], 4) for r in res.contacts["mandrel"]["regions"]]
(True, [0.4227])
"""

import math
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import casadi as ca
import numpy as np
from numpy.polynomial import legendre as npleg

from ..cache import cached
from ..errors import ModelError
from ..model.assembly import Chain
from ..model.basis import angle_basis, gauss_legendre
from ..model.constraints import Polygon
from ..model.contact_along import (
    Layout,
    LinkContact,
    Piece,
    Stretch,
    StripContact,
    SurfaceArc,
    SurfaceSet,
    arc_points,
    check_starts,
    expand,
    face_of,
    link_start_name,
    nearest_member,
    piece_name,
    polygon_feature,
    polygon_world,
    station_name,
    surface_gap,
    surface_normal,
    weight_refusal,
)
from ..model.flexure import REFINE_BY, SPLIT_TOL, Flexure, with_more_terms
from ..model.links import Link
from ..model.loads import load_structure, load_values
from .formulation import problem_for
from .path import LoadPath
from .verify import FEASIBILITY_TOL, balanced, verdict

__all__ = ["solve_contact", "sweep_contact", "ContactResult", "RefinedAnswer", "contact_report",
           "link_report", "sliding_terms",
           "support_reactions", "PIECE_STATIONS", "DENSE"]

PIECE_STATIONS = 16  # stations of a free piece of the split layout
CUT_STATIONS = 8  # the fewest stations of a piece of the plain layout between two cuts
CUT_MARGIN = 1e-6  # a region end is kept this share of the length off a cut
PULL_TOL = 1e-7  # a concentrated force of a region pulling by more than this share of the
# force scale makes the answer no contact equilibrium
CROSS_STEP = 1e-2  # a region end that goes on past a cut starts this far beyond it
DENSE = 400  # samples of the gap along a free piece in the dense check
REFINE_ROUNDS = 3  # times the dense check may double a piece's stations
BOUNDARY_TOL = 1e-9  # region ends to this fraction of the length
SWEEPS = 4  # Gauss-Seidel passes over the region ends
POINT_ITERATIONS = 30  # fixed-point steps of the point contacts in one pass
NEIGHBOUR_STEP = 2e-3  # first bracket step of an end from a neighbouring answer
TRUNCATION_STEP = 1e-4  # first bracket step of an end in the refined (n + 2) solve (it starts at
# the coarse answer's ends, which move by their truncation error: 0.01 cost 10 solves a step
# more in a 16-step closing sweep, 685 solves against 575)
MAX_EVALS = 40  # solves spent on one region end in one pass
# The moment jump at a region end of a split answer, EI |h| / L, above this share of the
# strip's moment scale max(EI / L, F L) (F the largest load) makes it no contact equilibrium
# (_unsettled): the settled ends of the contact tests have |h| <= 2e-9 (the bracket leaves
# an end within 1e-9 L, where h changes by up to about F L^2 / EI per L); a region left from
# another geometry, |h| of 1e-1 and more
END_MISMATCH = 1e-6
POINT_RUN = 2  # a run of at most this many touching stations is a point contact
# A station force below this share of the largest counts as none (interior-point residue).
FORCE_FLOOR = 1e-5
CHAIN_NAME = "strip"
# A station touches where its gap is below this share of the length: IPOPT leaves active
# stations within ~1e-13 of the surface, and stations that nearly touch (the strip leaving
# the surface tangentially) 1e-9 and more away with small multipliers.
TOUCH_GAP = 1e-10
# Stations this close to the surface (over the length) between touching ones, or between the
# clamp and the first touching one, belong to the same contact region.
NEAR_GAP = 1e-3


def _fractions(m, first=False, last=True):
    """``m`` stations clustered towards the ends (Chebyshev), with or without the ends."""
    u = (1.0 - np.cos(np.pi * np.arange(m + 1) / m)) / 2.0
    return tuple(float(x) for x in u[(0 if first else 1):(m + 1 if last else m)])


@dataclass(frozen=True)
class RefinedAnswer:
    """A contact answer solved again with ``n + 2`` terms (``solve_contact(...,
    truncation=True)``), for the truncation estimate.

    Attributes
    ----------
    converged : bool
        Whether the refined solve (and its region ends) converged.
    message : str
        Why not, where it did not.
    result : ContactResult or None
        The refined answer.
    ends : mapping of str to tuple
        Per contact, each region end found by the root of :math:`h` (``(k, end, coarse,
        refined)``: contact piece ``k``'s end, else its start) at that root in the coarse
        and in the refined answer, one secant step from where the bracket search stopped.
    moved : bool
        Whether the refined solve moved at all from its start (the coarse answer padded
        with zero terms, its layout): where it did not, nothing is measured.
    """

    converged: bool
    message: str = ""
    result: object = field(repr=False, default=None)
    ends: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    moved: bool = False


@dataclass(frozen=True)
class ContactResult:
    """An equilibrium with strip contacts.

    Attributes
    ----------
    equilibrium : EquilibriumResult
        The verified equilibrium of the split mechanism (its frames include the pieces',
        named ``flexure~k``, and its points the stations).
    contacts : mapping of str to dict
        Per contact (:func:`contact_report`): ``active``, ``force`` (the resultant on the
        strip), ``regions`` (``from_s``, ``to_s``; a region with a load on it in the two
        stretches the load splits it into), ``forces`` (``s``, ``force``, ``kind``:
        ``"concentrated"`` or ``"distributed"``, a pressure given as forces at Gauss points
        of its region, ``pressure`` per length), ``gap`` (the smallest distance of the strip
        from the surface: 0 where it touches), ``tension`` per region.
    layouts : mapping of str to Layout
    method : str
        ``"split"`` (pieces split at the boundaries) or ``"plain"`` (stations only).
    penetration : float
        The deepest a free piece enters a surface (a fraction of its length), checked on
        ``DENSE`` samples a piece: at most ``FEASIBILITY_TOL`` for a converged split answer;
        the plain baseline's dips between its stations.
    refined : RefinedAnswer or None
        With ``truncation=True``: the answer again with ``n + 2`` terms in every
        smooth-curvature flexure and its region ends solved anew. The truncation estimate
        compares the two (:func:`~sc_casadi.analysis.contact_accuracy.contact_truncation`).
    """

    equilibrium: object
    contacts: MappingProxyType
    layouts: MappingProxyType
    method: str
    names: tuple = field(repr=False, default=())
    frame_names: tuple = field(repr=False, default=())
    refined: object = None
    message: str = ""
    converged: bool = False
    stable: bool = False
    descriptions: MappingProxyType = field(repr=False,
                                           default_factory=lambda: MappingProxyType({}))
    penetration: float = math.nan
    given: object = field(repr=False, default=None)
    # a contact whose flexure has other surfaces too: the name its flexure is solved under
    aliases: MappingProxyType = field(repr=False,
                                      default_factory=lambda: MappingProxyType({}))
    links: MappingProxyType = field(repr=False, default_factory=lambda: MappingProxyType({}))
    options: object = field(repr=False, default=None)  # the solver options it was solved with

    def flexure_stress(self, name):
        """``flexures`` entry of the flexure of contact ``name`` (peak curvature over its
        pieces, strain and stress where its section is known): the layout of
        :meth:`~sc_casadi.model.stress.FlexureStress.as_dict`."""
        e = self.equilibrium_flexure(name)
        s, _, _, kappa = self.strip(name)
        i = int(np.argmax(np.abs(kappa)))
        kmax = float(abs(kappa[i]))
        strain = None if e.c is None else e.c * kmax
        stress = None if strain is None or e.E is None else e.E * strain
        safety = None if stress is None or e.allowable_stress is None or stress == 0 else \
            e.allowable_stress / stress
        out = {"max_curvature": kmax, "at_s": float(s[i]), "max_strain": strain,
               "max_stress": stress, "safety_factor": safety,
               "over_allowable": bool(safety is not None and safety < 1.0),
               "note": "the peak over the pieces the contact splits the strip into, sampled"}
        return out

    def equilibrium_flexure(self, name):
        flexure = self.descriptions[name].flexure
        return next(e for e in self.assembly.elements if e.name == flexure)

    @property
    def assembly(self):
        return self.given

    def as_dict(self):
        """The ``equilibrium`` entry of results.json, with ``contacts``: the split
        mechanism's answer told in the terms of the mechanism given (its frames, points and
        coordinates; a contacted flexure's ``q`` is its pieces', by piece frame name)."""
        res = self.equilibrium
        split = {d.flexure for d in self.descriptions.values()}
        names = [e.name for e in self.assembly.elements]
        flexures = {k: v.as_dict() for k, v in res.flexures.items()
                    if k in names and k not in split}
        for name, d in self.descriptions.items():
            flexures[d.flexure] = self.flexure_stress(name)
        constraints = getattr(self.assembly, "constraints", {})
        # the equilibrium entry, written once: the split mechanism's answer with the keys
        # the mechanism given tells otherwise; the contacts' own keys beside it
        entry = res.as_dict(
            converged=self.converged, stable=self.stable, message=self.message,
            points={n: p.as_dict() for n, p in self.points.items()},
            frames={n: f.as_dict() for n, f in self.frames.items()},
            flexures={n: flexures[n] for n in names if n in flexures},
            reactions={k: dict(v) for k, v in res.reactions.items() if k in constraints})
        entry["contacts"] = {n: {**c, "method": self.method, "penetration": self.penetration}
                             for n, c in self.contacts.items()}
        entry["layouts"] = {n: [{"kind": pc.kind, "from_s": pc.start, "to_s": pc.end}
                                for pc in lay.pieces] for n, lay in self.layouts.items()}
        return entry

    def strip(self, name, num=DENSE):
        """``(s, xy, angle, curvature)`` sampled along the flexure of contact ``name``
        (``num`` samples a piece, ends included): for dense checks and plots."""
        con = self.equilibrium.chain.constraints.get(name)
        if isinstance(con, LinkContact):  # a link: its centre line (curvature 0)
            start = self.equilibrium.points[con.point]
            s = np.linspace(0.0, con.length, num)
            xy = np.c_[start.x + s * math.cos(start.angle), start.y + s * math.sin(start.angle)]
            return s, xy, np.full(num, start.angle), np.zeros(num)
        name = self.aliases.get(name, name)
        return strip_samples(self.equilibrium, self.descriptions[name], self.layouts[name],
                             num)

    @property
    def status(self):
        if not self.converged:
            return "failed"
        return "ok" if self.stable else "unstable"

    @property
    def points(self):
        """World poses of the named points of the mechanism given (no stations)."""
        pts = self.equilibrium.points
        return MappingProxyType({n: pts[n] for n in self.names})

    @property
    def frames(self):
        """World poses of the frames of the mechanism given (no piece frames)."""
        fr = self.equilibrium.frames
        return MappingProxyType({n: fr[n] for n in self.frame_names if n in fr})


# -- the pieces of a solved answer -----------------------------------------------------------
def _pieces_state(res, contact, layout):
    """Per piece ``(piece, element, proximal world pose, q)`` of a solved split mechanism."""
    mech = res.chain
    names = [piece_name(contact.flexure, k, len(layout.pieces))
             for k in range(len(layout.pieces))]
    out = []
    for cname, chain in mech.chains.items():
        prev = cname
        for e in chain.elements:
            if e.name in names:
                k = names.index(e.name)
                out.append((layout.pieces[k], e, res.frames[prev], np.asarray(
                    res.q.get(e.name, np.zeros(0)), dtype=float)))
            prev = e.name
    return out


def _local_samples(e, q, u):
    """``(x, y, angle)`` in the piece's proximal frame at fractions ``u`` of its length."""
    u = np.asarray(u, dtype=float)
    if e.kind == "arc":
        x, y = arc_points(e.curvature, u * e.length)
        return x, y, e.curvature * u * e.length
    xi = 2.0 * u - 1.0
    gx, gw = gauss_legendre(12)
    # position: integral of (cos, sin) phi between consecutive samples, a Gauss rule each
    a = np.r_[-1.0, xi[:-1]]
    t = (a + xi)[:, None] / 2 + (xi - a)[:, None] / 2 * gx[None, :]
    phi = (angle_basis(e.n, t.ravel()) @ q).reshape(t.shape)
    w = gw[None, :] * ((xi - a) / 2 * e.length / 2)[:, None]
    return (np.cumsum(np.sum(w * np.cos(phi), axis=1)),
            np.cumsum(np.sum(w * np.sin(phi), axis=1)), angle_basis(e.n, xi) @ q)


def _world_samples(pose, local):
    x, y, a = local
    c, s = math.cos(pose.angle), math.sin(pose.angle)
    return np.c_[pose.x + c * x - s * y, pose.y + s * x + c * y], pose.angle + a


def _piece_curvature(e, q, u):
    if e.kind == "arc":
        return np.full(np.shape(u), e.curvature)
    return npleg.legval(2.0 * np.asarray(u, dtype=float) - 1.0, q) / e.length


def strip_samples(res, contact, layout, per_piece=DENSE):
    """``(s, xy, angle, curvature)`` sampled along the contacted flexure of a solved answer
    (``per_piece`` samples a piece, its ends included)."""
    out_s, out_xy, out_a, out_k = [], [], [], []
    u = np.linspace(0.0, 1.0, per_piece)
    for pc, e, pose, q in _pieces_state(res, contact, layout):
        xy, a = _world_samples(pose, _local_samples(e, q, u))
        out_s.append(pc.start + u * pc.length)
        out_xy.append(xy)
        out_a.append(a)
        out_k.append(_piece_curvature(e, q, u))
    return (np.concatenate(out_s), np.concatenate(out_xy), np.concatenate(out_a),
            np.concatenate(out_k))


def _curvature_function(res, contact, layout):
    state = _pieces_state(res, contact, layout)

    def kappa(s):
        s = np.asarray(s, dtype=float)
        out = np.zeros(s.shape)
        for pc, e, _, q in state:
            inside = (s >= pc.start) & (s <= pc.end)
            out[inside] = _piece_curvature(e, q, (s[inside] - pc.start) / pc.length)
        return out
    return kappa


def _project(kappa, start, end, n):
    """The Legendre coordinates of a piece over ``[start, end]`` closest to ``kappa(s)``:
    :math:`q_k = \\frac{2k+1}{2}\\int_{-1}^1 \\ell\\kappa\\, P_k\\, d\\xi`."""
    x, w = gauss_legendre(64)
    ell = end - start
    values = ell * kappa(start + (x + 1.0) / 2.0 * ell)
    return np.array([(2 * k + 1) / 2.0 * np.sum(w * values * npleg.legval(x, np.eye(n)[k]))
                     for k in range(n)])


# -- internal forces by the virtual cuts ---------------------------------------------------
def _parameter_offsets(mech):
    """Offset in ``p`` of every element's parameters (the order of Mechanism.parameters)."""
    i, out = 3, {}
    for chain in mech.chains.values():
        i += 3
        for e in chain.elements:
            out[e.name] = i
            i += e.n_parameters
        i += sum(pt.n_parameters for pt in chain.points.values())
    return out


def _lagrangian_gradient(problem, mech, loads):
    """``dL/dp`` of the problem of ``mech`` and ``loads``, cached by their structures (an
    ``id`` of a model may be reused once its problem leaves the cache)."""
    model = problem.model

    def build():
        q = ca.SX.sym("q", model.nq)
        p = ca.SX.sym("p", model.p.size1())
        lv = ca.SX.sym("lv", problem.potential.size1_in(2))
        nu = ca.SX.sym("nu", model.residual.size1())
        v = problem.potential(q, p, lv)[0]
        r = model.constraint_residual(q, p)
        return ca.Function("lagrangian_p", [q, p, lv, nu], [ca.gradient(v - ca.dot(nu, r), p)])
    return cached("contact.lagrangian_p", (problem.name, mech.structure(),
                                           load_structure(loads)), build)


def _lagrangian_gradient_at(res):
    """``dL/dp`` (a numpy vector) at the solved equilibrium ``res``, with the multipliers of
    the solve (the interior-point residue on stations that do not touch set to zero)."""
    mech = res.chain
    problem = problem_for(mech, res.loads)
    q, p = res.q_vector, mech.parameters()
    from_loads = load_values(res.loads) * res.load_factor
    nu = np.asarray(problem.multipliers(q, p, from_loads, mech.stiffness_scale()), dtype=float) \
        if mech.constraints else np.zeros(0)
    if nu.size:
        # the interior-point residue on stations that do not touch is no force
        r = np.array(problem.model.constraint_residual(q, p)).ravel()
        far = ~problem.model.equality & (r > TOUCH_GAP * mech.characteristic_length())
        nu = np.where(far, 0.0, nu)
    return np.array(_lagrangian_gradient(problem, mech, res.loads)(q, p, from_loads, nu)).ravel()


def _internal_forces(res):
    """``{(piece name, "start"|"end"): world internal force n}`` at every piece cut: the
    force the part beyond the cut exerts on the part before it."""
    mech = res.chain
    grad = _lagrangian_gradient_at(res)
    out = {}
    offsets = _parameter_offsets(mech)
    for cname, chain in mech.chains.items():
        prev = cname
        for e in chain.elements:
            if isinstance(e, (Stretch, SurfaceArc)):
                i = offsets[e.name] + 3
                pose = res.frames[prev]
                out[(e.name, "start")] = _cut_force(grad[i:i + 3], pose.angle)
                if e.kind == "arc":
                    j = offsets[e.name] + 7
                    out[(e.name, "end")] = _cut_force(grad[j:j + 2], res.frames[e.name].angle)
                    # dL/d(cut angle): minus the moment about the cut of the part beyond
                    out[(e.name, "end moment")] = -float(grad[j + 2])
            prev = e.name
    return out


def support_reactions(result):
    r"""The force and moment the ground exerts on each chain clamped to it, of a solved
    :class:`ContactResult`: ``{chain: {"force": [fx, fy], "moment": m, "at": [x, y]}}``
    (world axes, the moment about the chain's base point ``at``).

    Moving a chain's base rigidly at fixed coordinates changes the Lagrangian
    :math:`\mathcal{L} = V - \nu\cdot c` by minus the work of every force on the chain but
    the support's, so in balance the support's force and moment are
    :math:`\partial\mathcal{L}/\partial(x_b, y_b)` and :math:`\partial\mathcal{L}/\partial
    \theta_b` (the base is a parameter; a ground in the world frame).

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Force, Point
    >>> from sc_casadi.model.constraints import HalfPlane
    >>> from sc_casadi.model.contact_along import StripContact
    >>> chain = Chain([Flexure("beam", length=1.0, EI=1.0)], points={"tip": Point("beam")})
    >>> res = solve_contact(chain, [Force("tip", (0.0, -1.0))],
    ...                     {"far": StripContact("beam", HalfPlane((0.0, -5.0), (0.0, 1.0)))})
    >>> [round(v, 9) + 0.0 for v in support_reactions(res)["strip"]["force"]]
    [0.0, 1.0]
    """
    res = result.equilibrium
    mech = res.chain
    grad = _lagrangian_gradient_at(res)
    out, i = {}, 3
    for cname, chain in mech.chains.items():
        if mech.mounts.get(cname, "base") == "base":
            b = chain.base
            out[cname] = {"force": [float(grad[i]), float(grad[i + 1])],
                          "moment": float(grad[i + 2]), "at": [b.x, b.y]}
        i += 3 + sum(e.n_parameters for e in chain.elements) + sum(
            pt.n_parameters for pt in chain.points.values())
    return out


def _cut_force(g, angle):
    # dL/d(cut x, y) in the cut's frame is minus the force on the part beyond, in that frame.
    c, s = math.cos(angle), math.sin(angle)
    fx, fy = -g[0], -g[1]
    return np.array([c * fx - s * fy, s * fx + c * fy])


# -- layouts ------------------------------------------------------------------------------
def plain_layout(contact, length, cuts=()):
    """One free piece with the contact's stations, or, with ``cuts`` (the arc lengths of
    the points along the strip: loads), a free piece between each two, the stations shared
    out by length (at least ``CUT_STATIONS`` a piece)."""
    bounds = (0.0, *cuts, length)
    pieces, fractions = [], []
    for a, b in zip(bounds, bounds[1:]):
        pieces.append(Piece("free", a, b))
        m = contact.stations if not cuts else max(CUT_STATIONS, math.ceil(
            contact.stations * (b - a) / length))
        fractions.append(_fractions(m))
    return Layout(tuple(pieces), tuple(fractions))


def _with_cuts(layout, cuts, length):
    """``layout`` with every piece that holds a cut strictly inside split there: a contact
    piece into two contact pieces (the second continues the first on the surface, not
    anchored: a concentrated load and the surface's concentrated force under it act at
    the cut, and the tension jumps there), a free piece into two free pieces (the station
    fractions dropped: the dense check adds them). A region end within ``CUT_MARGIN`` of
    a cut is first moved off it into the region's free neighbour (a cut is never a region
    end: an end is solved for, a cut stays where its point is)."""
    if not cuts:
        return layout
    pieces, fractions, ends = list(layout.pieces), list(layout.fractions), list(layout.ends)
    ends += [None] * (len(pieces) - len(ends))
    margin = CUT_MARGIN * length
    for i in range(len(pieces) - 1):
        a, b = pieces[i], pieces[i + 1]
        c = a.end
        near = [x for x in cuts if abs(x - c) <= margin]
        if not near or a.kind == b.kind:
            continue
        x = near[0]
        # the boundary moves off the cut into the free piece, by the margin
        new = x + margin if a.kind == "contact" else x - margin
        new = min(max(new, a.start + 0.5 * a.length), b.end - 0.5 * b.length)
        pieces[i], pieces[i + 1] = replace(a, end=new), replace(b, start=new)
    out_p, out_f, out_e = [], [], []
    for pc, fr, end in zip(pieces, fractions, ends):
        inside = [x for x in cuts if pc.start + SPLIT_TOL * length < x < pc.end
                  - SPLIT_TOL * length]
        if not inside:
            out_p.append(pc)
            out_f.append(fr)
            out_e.append(end)
            continue
        bounds = (pc.start, *inside, pc.end)
        for j, (a, b) in enumerate(zip(bounds, bounds[1:])):
            out_p.append(replace(pc, start=a, end=b, anchored=pc.anchored and j == 0))
            out_f.append(())
            out_e.append(end if j == len(inside) else None)
    return Layout(tuple(out_p), tuple(out_f), tuple(out_e))


def _is_cut(layout, k):
    """Whether the boundary after piece ``k`` is a cut (two contact pieces meet there:
    a load on the surface), not a region end."""
    pieces = layout.pieces
    return k + 1 < len(pieces) and pieces[k].kind == "contact" and \
        pieces[k + 1].kind == "contact"


def _split_layout(regions, length, cuts=()):
    """Pieces from regions ``[(a, b, curvature, anchored, face_or_end)]``: a contact piece
    for ``a < b``; for ``a == b`` a point contact ending the free piece before it (its
    ``("corner", vertex, side)`` or ``("touch", face)``). Free pieces carry no stations:
    the dense check adds them where a piece would enter the surface."""
    pieces, ends, s = [], {}, 0.0
    for a, b, k, anchored, face in regions:
        if b - a <= 0.0:
            if a >= length:
                ends[-1] = face
            elif a > s:
                pieces.append(Piece("free", s, a))
                ends[len(pieces) - 1] = face
                s = a
            continue
        if a > s:
            pieces.append(Piece("free", s, a))
            s = a
        pieces.append(Piece("contact", a, b, k, anchored, face))
        s = b
    if s < length:
        pieces.append(Piece("free", s, length))
    if -1 in ends:
        ends[len(pieces) - 1] = ends.pop(-1)
    return _with_cuts(Layout(tuple(pieces), tuple(() for _ in pieces),
                             tuple(ends.get(i) for i in range(len(pieces)))), cuts, length)


def _station_table(res, name, contact, layout):
    """Per station: ``(s, gap, force vector, normal force)``."""
    out = []
    for k, (pc, fr) in enumerate(zip(layout.pieces, layout.fractions)):
        for j, u in enumerate(fr):
            r = res.reactions[station_name(name, k, j)]
            out.append((pc.start + u * pc.length, r["gap"], np.array(r["force"]),
                        r["normal_force"]))
        end = layout.end(k)
        if end is not None:
            # a point contact held closed (its gap is zero); at a corner the force acts on
            # the vertex and the strip takes the opposite
            r = res.reactions[station_name(name, k, "end")]
            force = np.array(r["force"]) * (-1.0 if end[0] == "corner" else 1.0)
            out.append((pc.end, 0.0, force, r["multipliers"][0]))
    out.sort(key=lambda row: row[0])
    return out


def _touching(table, other, length):
    """Indices of the stations that touch: on the surface (gap within ``ACTIVE_TOL`` of the
    length) and pushing more than ``FORCE_FLOOR`` of the largest force (``other``: the
    largest force of the contact besides its stations); an interior-point solve leaves tiny
    positive multipliers on stations that nearly touch."""
    top = max([abs(t[3]) for t in table] + [other])
    return [i for i, t in enumerate(table)
            if t[1] <= TOUCH_GAP * length and t[3] > FORCE_FLOOR * top and top > 0]


def _regions_from_stations(res, name, contact, layout, length, frame_pose, force_scale):
    """Contact regions read off a solved layout's touching stations."""
    table = _station_table(res, name, contact, layout)
    if not table:
        return []
    touching = _touching(table, force_scale, length)
    if not touching:
        return []
    runs, run = [], [touching[0]]
    for i in touching[1:]:
        # stations between two touching ones count as touching if they are near the surface
        between = [table[j][1] for j in range(run[-1] + 1, i)]
        if all(g <= NEAR_GAP * length for g in between):
            run.append(i)
        else:
            runs.append(run)
            run = [i]
    runs.append(run)
    samples = strip_samples(res, contact, layout, 200)
    regions = []
    # the clamp on the surface: a region starts there
    at_start = float(surface_gap(contact.surface, samples[1][:1], frame_pose)[0])
    for r, run in enumerate(runs):
        s_lo, s_hi = table[run[0]][0], table[run[-1]][0]
        # the clamp on the surface and the strip close to it up to the first touching
        # station (a series hovers over an arc it cannot follow exactly; a long light wrap
        # presses too little there for its stations to count): a region from the clamp,
        # however few of its stations push
        before = [row[1] for row in table if row[0] < s_lo]
        from_clamp = r == 0 and abs(at_start) <= FEASIBILITY_TOL * length and all(
            g <= NEAR_GAP * length for g in before)
        if len(run) <= POINT_RUN and not (from_clamp and before and _corner_near(
                contact.surface, samples, table[run[0]][0], frame_pose, length) is None):
            c = max(run, key=lambda i: table[i][3])
            corner = _corner_near(contact.surface, samples, table[c][0], frame_pose, length)
            if corner is None:
                j = int(np.argmin(np.abs(samples[0] - table[c][0])))
                _, face = _surface_curvature(contact.surface, samples[1][j], samples[2][j],
                                             frame_pose, length)
                regions.append((table[c][0], table[c][0], 0.0, False, ("touch", face)))
            else:
                regions.append((corner[0], corner[0], 0.0, False, ("corner", *corner[1:])))
            continue
        s0, anchored = (0.0, False) if from_clamp else (s_lo, True)
        if s_hi >= length * (1 - 1e-12):
            # to the tip: leave a free piece to solve the end for (it may lie to the tip)
            s_hi = s0 + 0.98 * (length - s0)
        mid = np.searchsorted(samples[0], (s0 + s_hi) / 2)
        xy, angle = samples[1][mid], samples[2][mid]
        k, face = _surface_curvature(contact.surface, xy, angle, frame_pose, length)
        regions.append((s0, s_hi, k, anchored, face))
    return regions


def _corner_near(surface, samples, s_touch, frame_pose, length):
    """For a polygon: ``(s, vertex, side)`` where the strip passes a vertex within a tenth
    of its length of the touching station ``s_touch`` (``side``: which side of the strip the
    polygon lies, +1 its left), else None."""
    surface = nearest_member(surface, samples[1][int(np.argmin(np.abs(samples[0] - s_touch)))],
                             frame_pose)[0]
    if not isinstance(surface, Polygon):
        return None
    s, xy, angle, _ = samples
    verts = polygon_world(surface, frame_pose)
    best = None
    for i, v in enumerate(verts):
        d = np.hypot(xy[:, 0] - v[0], xy[:, 1] - v[1])
        j = int(np.argmin(d))
        if abs(s[j] - s_touch) <= 0.1 * length and (best is None or d[j] < best[0]):
            best = (d[j], i, j)
    if best is None:
        return None
    _, i, j = best
    centre = verts.mean(axis=0)
    left = np.array([-math.sin(angle[j]), math.cos(angle[j])])
    side = 1.0 if left @ (centre - xy[j]) > 0 else -1.0
    return float(s[j]), tuple(surface.vertices[i]), side


def _surface_curvature(surface, xy, angle, frame_pose, length):
    """The signed curvature of a strip lying on ``surface`` at world point ``xy`` heading
    ``angle``, and the face it lies on (the surface, or a polygon's edge line; of a set, its
    member nearest to ``xy``)."""
    surface = nearest_member(surface, xy, frame_pose)[0]
    nu = surface_normal(surface, xy, frame_pose)[0]
    side = -math.sin(angle) * nu[0] + math.cos(angle) * nu[1]  # strip's left normal . nu
    if isinstance(surface, Polygon):
        feat = polygon_feature(surface, xy, frame_pose, 1e-6 * length)[0]
        return 0.0, face_of(surface, ("edge", feat[1]) if feat[0] == "edge" else feat,
                            frame_pose)
    if hasattr(surface, "radius"):
        return -math.copysign(1.0, side) / surface.radius, surface
    return 0.0, surface


# -- solving a layout -----------------------------------------------------------------------
@dataclass
class _Solver:
    assembly: object
    loads: tuple
    contacts: dict
    options: dict | None
    load_factor: float
    links: dict = field(default_factory=dict)  # contacts of rigid links (LinkContact)

    def __post_init__(self):
        self.lengths = {n: self.assembly.element(c.flexure).length
                        for n, c in self.contacts.items()}
        # the arc lengths of the points along each contacted strip (loads, tendon guides):
        # every layout is split there
        self.cuts = {n: tuple(getattr(self.assembly.element(c.flexure), "splits", ()))
                     for n, c in self.contacts.items()}
        self.scale_length = self.assembly.characteristic_length()
        self.solves = 0
        # a Chain's one chain in the split mechanism, named apart from its frames and points
        # (and with no "~": the pieces' and stations' names have one)
        used = set(self.assembly.frame_names) | set(self.assembly.point_names)
        self.chain_name = next(n for n in (CHAIN_NAME, *(f"{CHAIN_NAME}-{k}" for k in
                                                         range(1, len(used) + 2)))
                               if n not in used)
        # a force that is not negligible here: the stiffness over the length, a load's size
        sizes = [self.assembly.stiffness_scale() / self.scale_length ** 2]
        for load in self.loads:
            v = np.abs(np.asarray(load.values(), dtype=float)) * abs(self.load_factor)
            sizes.append(float(np.max(v, initial=0.0)) / (self.scale_length
                                                          if load.kind == "moment" else 1.0))
        self.force_scale = max(sizes)
        self.load_size = max(sizes[1:], default=0.0)  # the largest load, as a force

    def mechanism(self, layouts):
        return expand(self.assembly, self.contacts, layouts, self.chain_name, self.links)

    def solve(self, layouts, start=None, previous=None):
        mech = self.mechanism(layouts)
        self.solves += 1
        if start is None:
            return LoadPath(mech, self.loads, self.options).solve(load_factor=self.load_factor)
        # from a start: the path begins there (no assembly of the loop from rest, which
        # the start would replace)
        path = LoadPath(mech, self.loads, self.options, q=mech.stack(start))
        return path.solve(initial=start, load_factor=self.load_factor)

    def start_from(self, res, old_layouts, layouts):
        """Initial coordinates for ``layouts`` from the answer ``res`` of ``old_layouts``."""
        start = {n: np.asarray(v, dtype=float) for n, v in res.q.items()}
        for name, contact in self.contacts.items():
            e = self.assembly.element(contact.flexure)
            kappa = _curvature_function(res, contact, old_layouts[name])
            count_old = len(old_layouts[name].pieces)
            for k in range(count_old):
                start.pop(piece_name(contact.flexure, k, count_old), None)
            lay = layouts[name]
            for k, pc in enumerate(lay.pieces):
                if pc.kind == "free":
                    start[piece_name(contact.flexure, k, len(lay.pieces))] = \
                        _project(kappa, pc.start, pc.end, e.n)
        return start

    def frame_pose(self, res, contact):
        return res.frames[contact.surface.frame if contact.surface.frame != "base"
                          or "base" in res.frames else "base"]


def _boundary_value(res, solver, name, layout, k, end):
    r""":math:`h` at the end (``end=True``) or start of contact piece ``k``:
    :math:`\sigma(\kappa_f - \kappa_s) L`, the neighbouring free piece's curvature at the
    boundary against the surface's, signed by the side the surface lies on (positive where
    the free piece turns away from the surface)."""
    contact = solver.contacts[name]
    state = _pieces_state(res, contact, layout)
    pc, e, pose, q = state[k]
    nb = k + 1 if end else k - 1
    _, en, _, qn = state[nb]
    kf = float(_piece_curvature(en, qn, np.array([0.0 if end else 1.0]))[0])
    xy, angle = _world_samples(pose, _local_samples(e, q, np.array([1.0 if end else 0.0])))
    nu = surface_normal(pc.face, xy, solver.frame_pose(res, contact))[0]
    side = -math.sin(angle[0]) * nu[0] + math.cos(angle[0]) * nu[1]
    return math.copysign(1.0, side) * (kf - pc.curvature) * solver.lengths[name]


def _from_clamp(solver, res, layouts, name):
    """The layout with its first contact region (anchored, after a free piece from the
    clamp) starting at the clamp instead, where the clamp lies on the surface and that
    answer converges without the strip entering the surface; else as it was."""
    layout = layouts[name]
    contact = solver.contacts[name]
    length = solver.lengths[name]
    _, xy, _, _ = strip_samples(res, contact, layout, 2)
    if abs(float(surface_gap(contact.surface, xy[:1], solver.frame_pose(res, contact))[0])) \
            > FEASIBILITY_TOL * length:
        return res, layouts
    pc = replace(layout.pieces[1], start=0.0, anchored=False)
    new = dict(layouts)
    new[name] = Layout((pc,) + layout.pieces[2:], layout.fractions[1:], layout.ends[1:])
    r = solver.solve(new, solver.start_from(res, layouts, new))
    if not r.converged or _dense_penetration(solver, r, new, only=name)[name][0] \
            > FEASIBILITY_TOL:
        return res, layouts
    pulls = {}
    if _pulled(contact_report(r, solver, new, pulls=pulls)[name], pulls[name],
               solver.force_scale):
        return res, layouts
    return r, new


def _pulled(entry, concentrated=0.0, scale=1.0):
    """Whether a contact's report has the strip pulled onto the surface: compression
    along a region, a pressure that pulls, or a concentrated force of a region (its
    smallest normal part ``concentrated``, from :func:`contact_report`) that pulls by
    more than ``PULL_TOL`` of the force ``scale``."""
    return any(t < -1e-9 * max(1.0, abs(t)) for t in entry["tension"]) or any(
        np.dot(f["force"], f["force"]) > 0 and f.get("pressure", 0.0) < 0
        for f in entry["forces"]) or concentrated < -PULL_TOL * scale


def _on_surface_from_clamp(solver, res, layouts, name):
    """Whether the free piece from the clamp before the first contact region lies on the
    surface along its whole length (within ``NEAR_GAP`` of the length, the clamp on it)."""
    layout = layouts[name]
    first = layout.pieces[0]
    if first.kind != "free" or first.start != 0.0 or layout.end(0) is not None:
        return False
    contact = solver.contacts[name]
    _, e, pose, q = _pieces_state(res, contact, layout)[0]
    xy, _ = _world_samples(pose, _local_samples(e, q, np.linspace(0.0, 1.0, 50)))
    g = surface_gap(contact.surface, xy, solver.frame_pose(res, contact))
    length = solver.lengths[name]
    return bool(abs(g[0]) <= FEASIBILITY_TOL * length and np.all(np.abs(g) <= NEAR_GAP * length))


def _with_boundary(layout, k, end, value):
    pieces = list(layout.pieces)
    j = k + 1 if end else k - 1
    if end:
        pieces[k], pieces[j] = replace(pieces[k], end=value), replace(pieces[j], start=value)
    else:
        pieces[k], pieces[j] = replace(pieces[k], start=value), replace(pieces[j], end=value)
    return Layout(tuple(pieces), layout.fractions, layout.ends)


def _interior_touch(res, solver, name, layout, j):
    """Whether free piece ``j`` enters the surface, or touches it inside (a station other
    than its far end's pushes): a consistent layout has every contact at a boundary."""
    pc = layout.pieces[j]
    table = _station_table(res, name, solver.contacts[name], layout)
    length = solver.lengths[name]
    idx = _touching(table, solver.force_scale, length)
    if any(pc.start < table[i][0] < pc.end - 1e-12 * length for i in idx):
        return True
    depth, where = _dense_penetration(solver, res, {**{n: None for n in ()}, name: layout},
                                      only=name)[name]
    return where == j and depth > FEASIBILITY_TOL


def _solve_boundary(solver, res, layouts, name, k, end, step=0.01):
    """Move one region end (others fixed) to where the strip leaves the surface cleanly.

    *Clean*: :math:`h > 0` and the neighbouring free piece does not touch inside; else the
    region is too short (the free piece lies on the surface, or meets it again further on).
    A bracket by steps of growing size either way, then secant steps through the two clean
    points nearest the boundary (the root of :math:`h`), bisection where they leave the
    bracket. Returns the answer and the layouts at the clean end of the bracket."""
    layout = layouts[name]
    length = solver.lengths[name]
    pc = layout.pieces[k]
    j = k + 1 if end else k - 1
    nb = layout.pieces[j]
    cuts = solver.cuts[name]

    def margin(bound):
        # a piece keeps 1e-3 of the length, a free piece to a cut (a load) only CUT_MARGIN:
        # the strip may leave the surface just short of a load
        near = any(abs(bound - c) <= SPLIT_TOL * length for c in cuts)
        return (CUT_MARGIN if near else 1e-3) * length

    if end:
        lo_lim, hi_lim, x0 = pc.start + margin(pc.start), nb.end - margin(nb.end), pc.end
    else:
        lo_lim, hi_lim, x0 = nb.start + margin(nb.start), pc.end - margin(pc.end), pc.start
    seen = {}

    def classify(r, lay):
        h = _boundary_value(r, solver, name, lay[name], k, end)
        return h > 0 and not _interior_touch(r, solver, name, lay[name], j), h

    def evaluate(x, near):
        r0, l0 = seen[near][2], seen[near][3]
        new = dict(l0)
        new[name] = _with_boundary(l0[name], k, end, x)
        r = solver.solve(new, solver.start_from(r0, l0, new))
        if not r.converged:
            seen[x] = (False, math.nan, r0, l0)
        else:
            seen[x] = (*classify(r, new), r, new)
        return seen[x]

    seen[x0] = (*classify(res, layouts), res, layouts)
    evals, step = 0, step * length
    d = 1.0 if end else -1.0  # the clean side lies at larger d * x
    grow = -d if seen[x0][0] else d  # towards the other kind
    x = x0
    while evals < MAX_EVALS and all(v[0] == seen[x0][0] for v in seen.values()):
        target = min(max(x + grow * step, lo_lim), hi_lim)
        if target in seen:
            # stopped at a limit: where that is a cut (a load), the end lies beyond it
            beyond = _cut_beyond(layout, k, end, grow, solver.cuts[name], length)
            return res, layouts, (False if beyond is None else ("cut", beyond))
        evaluate(target, x)
        evals += 1
        x = target
        step *= 2.0
    clean = [v for v in seen if seen[v][0]]
    dirty = [v for v in seen if not seen[v][0]]
    if not clean or not dirty:
        beyond = _cut_beyond(layout, k, end, grow, solver.cuts[name], length)
        return res, layouts, (False if beyond is None else ("cut", beyond))
    hi = min(clean, key=lambda v: d * v)
    lo = max(dirty, key=lambda v: d * v)
    while evals < MAX_EVALS and abs(hi - lo) > BOUNDARY_TOL * length \
            and seen[hi][1] > 1e-10:
        near = sorted((v for v in seen if seen[v][0] and d * v >= d * hi),
                      key=lambda v: d * v)[:2]
        x = None
        if len(near) == 2 and seen[near[0]][1] != seen[near[1]][1]:
            (x1, h1), (x2, h2) = ((v, seen[v][1]) for v in near)
            x = x1 - h1 * (x1 - x2) / (h1 - h2)
            # keep inside the bracket, and off its dirty end
            if not min(lo, hi) < x < max(lo, hi) or abs(x - lo) < 0.1 * abs(hi - lo):
                x = None
        if x is None:
            x = (lo + hi) / 2
        ok = evaluate(x, hi)[0]
        evals += 1
        if ok:
            hi = x
        else:
            lo = x
    return seen[hi][2], seen[hi][3], True


def _cut_beyond(layout, k, end, direction, cuts, length):
    """Where the end (``end=True``) or start of contact piece ``k``, searched in
    ``direction`` (+1: to larger arc length) up to the limit of its two pieces, goes on
    past a cut that bounds them: a point ``CROSS_STEP`` of the length beyond that cut (at
    most halfway into the piece beyond), or None where no cut bounds the search that way."""
    pieces = layout.pieces
    j = k + 1 if end else k - 1
    lo, hi = (pieces[k], pieces[j]) if end else (pieces[j], pieces[k])
    c = hi.end if direction > 0 else lo.start
    tol = SPLIT_TOL * length
    if not any(abs(c - x) <= tol for x in cuts):
        return None
    # the piece on the far side of the cut
    far = next((p for p in pieces if (abs(p.start - c) <= tol if direction > 0
                                      else abs(p.end - c) <= tol)), None)
    if far is None:
        return None
    return c + direction * min(CROSS_STEP * length, 0.5 * far.length)


def _regions_of(layout):
    """The regions of ``layout`` in the form :func:`_split_layout` takes: each run of
    contact pieces (split at cuts) one region, each point contact ``(s, s, 0, False,
    end)``."""
    out, k, pieces = [], 0, layout.pieces
    while k < len(pieces):
        pc = pieces[k]
        if pc.kind == "contact":
            j = k
            while j + 1 < len(pieces) and pieces[j + 1].kind == "contact":
                j += 1
            out.append([pc.start, pieces[j].end, pc.curvature, pc.anchored, pc.face])
            k = j + 1
            continue
        if layout.end(k) is not None:
            out.append([pc.end, pc.end, 0.0, False, layout.end(k)])
        k += 1
    return out


def _across_cut(solver, res, layouts, name, k, end, value):
    """The answer with the end (or start) of the region holding contact piece ``k`` moved
    across a cut to ``value`` (the layout rebuilt from its regions, split at the cuts
    again), or None where that leaves no region or does not converge."""
    layout = layouts[name]
    length = solver.lengths[name]
    regions = _regions_of(layout)
    s = layout.pieces[k].end if end else layout.pieces[k].start
    i = next(i for i, r in enumerate(regions) if r[0] <= s <= r[1] and r[1] > r[0])
    regions[i][1 if end else 0] = value
    a, b = regions[i][0], regions[i][1]
    others = [r for j, r in enumerate(regions) if j != i]
    if b - a <= 2 * CUT_MARGIN * length or any(r[0] - CUT_MARGIN * length < value
                                                < r[1] + CUT_MARGIN * length for r in others):
        return None
    new = dict(layouts)
    new[name] = _split_layout([tuple(r) for r in regions], length, solver.cuts[name])
    r = solver.solve(new, solver.start_from(res, layouts, new))
    return (r, new) if r.converged else None


def _point_contact_update(solver, res, layouts, name):
    """Move point-contact boundaries to where the strip passes closest to the surface."""
    contact = solver.contacts[name]
    layout = layouts[name]
    length = solver.lengths[name]
    s, xy, _, _ = strip_samples(res, contact, layout, 200)
    gap = surface_gap(contact.surface, xy, solver.frame_pose(res, contact))
    pieces = list(layout.pieces)
    moved = 0.0
    state = _pieces_state(res, contact, layout)
    frame_pose = solver.frame_pose(res, contact)
    for i in range(len(pieces) - 1):
        a, b = pieces[i], pieces[i + 1]
        if a.kind != "free" or b.kind != "free":
            continue
        c = a.end
        corner = layout.end(i)
        if corner is None or corner[0] == "touch":  # a touch: _solve_touch
            continue
        if corner[0] == "corner":
            # the vertex projected on the tangent at the piece's end: the arc length to it
            end = res.frames[state[i][1].name]
            v = _world_point(frame_pose, corner[1])
            new = c + math.cos(end.angle) * (v[0] - end.x) + math.sin(end.angle) * (v[1] - end.y)
            new = min(max(new, a.start + 1e-3 * length), b.end - 1e-3 * length)
            moved = max(moved, abs(new - c))
            pieces[i], pieces[i + 1] = replace(a, end=new), replace(b, start=new)
            continue
        window = (s > c - 0.1 * length) & (s < c + 0.1 * length)
        if not np.any(window):
            continue
        j = np.flatnonzero(window)[np.argmin(gap[window])]
        lo, hi = max(j - 1, 0), min(j + 1, s.size - 1)
        # parabola through the three samples about the minimum
        if 0 < j < s.size - 1 and s[lo] != s[hi]:
            g0, g1, g2 = gap[lo], gap[j], gap[hi]
            denom = g0 - 2 * g1 + g2
            new = s[j] + (0.5 * (g0 - g2) / denom * (s[hi] - s[lo]) / 2 if denom > 0 else 0.0)
        else:
            new = s[j]
        new = min(max(new, a.start + 1e-3 * length), b.end - 1e-3 * length)
        moved = max(moved, abs(new - c))
        pieces[i] = replace(a, end=new)
        pieces[i + 1] = replace(b, start=new)
    return Layout(tuple(pieces), layout.fractions, layout.ends), moved


def _touch_slope(res, solver, name, layout, i):
    r"""The slope of the gap along the strip where the end of piece ``i`` touches a smooth
    surface (held on it): :math:`t \cdot \nu`, zero where the strip is tangent to it."""
    contact = solver.contacts[name]
    end = res.frames[_pieces_state(res, contact, layout)[i][1].name]
    nu = surface_normal(layout.end(i)[1], [(end.x, end.y)], solver.frame_pose(res, contact))[0]
    return math.cos(end.angle) * nu[0] + math.sin(end.angle) * nu[1]


def _solve_touch(solver, res, layouts, name, i):
    r"""Move the point contact at the end of piece ``i`` (a smooth surface) to where the
    strip is tangent to the surface: secant steps on :math:`t\cdot\nu = 0`, the arc length
    kept inside its two pieces. Returns ``(answer, layouts, moved)``."""
    length = solver.lengths[name]
    layout = layouts[name]
    a, b = layout.pieces[i], layout.pieces[i + 1]
    lo, hi = a.start + 1e-3 * length, b.end - 1e-3 * length
    x0 = a.end
    f0 = _touch_slope(res, solver, name, layout, i)
    x1 = min(max(x0 + 1e-3 * length * (1.0 if f0 < 0 else -1.0), lo), hi)
    start, best = x0, (res, layouts)
    for _ in range(POINT_ITERATIONS):
        if abs(f0) <= 1e-12:
            break
        new = dict(best[1])
        new[name] = _with_boundary(best[1][name], i, True, x1)
        r = solver.solve(new, solver.start_from(best[0], best[1], new))
        if not r.converged:
            break
        f1 = _touch_slope(r, solver, name, new[name], i)
        best = (r, new)
        if abs(x1 - x0) <= BOUNDARY_TOL * length or f1 == f0:
            break
        x0, f0, x1 = x1, f1, min(max(x1 - f1 * (x1 - x0) / (f1 - f0), lo), hi)
    moved = abs(best[1][name].pieces[i].end - start)
    return best[0], best[1], moved


def _world_point(frame_pose, xy):
    c, s = math.cos(frame_pose.angle), math.sin(frame_pose.angle)
    return (frame_pose.x + c * xy[0] - s * xy[1], frame_pose.y + s * xy[0] + c * xy[1])


def _dense_penetration(solver, res, layouts, only=None):
    """Per contact the largest penetration (fraction of the length) along its free pieces
    and the piece where it is (``only``: that contact alone)."""
    out = {}
    for name, contact in solver.contacts.items():
        if only is not None and name != only:
            continue
        layout = layouts[name]
        worst, where = 0.0, None
        frame_pose = solver.frame_pose(res, contact)
        u = np.linspace(0.0, 1.0, DENSE)
        for k, (pc, e, pose, q) in enumerate(_pieces_state(res, contact, layout)):
            if pc.kind != "free":
                continue
            xy, _ = _world_samples(pose, _local_samples(e, q, u))
            g = surface_gap(contact.surface, xy, frame_pose)
            if pc.start == 0.0:
                g = g[1:]  # the clamp
            depth = -float(np.min(g)) / solver.lengths[name]
            if depth > worst:
                worst, where = depth, k
        out[name] = (worst, where)
    return out


def _refine_stations(layouts, penetration):
    new = {}
    for name, layout in layouts.items():
        depth, k = penetration[name]
        if k is None or depth <= FEASIBILITY_TOL:
            new[name] = layout
            continue
        fr = list(layout.fractions)
        old = fr[k]
        m = max(PIECE_STATIONS, 2 * (len(old) + 1))
        last = layout.end(k) is None and (k + 1 == len(layout.pieces)
                                          or layout.pieces[k + 1].kind == "free")
        fr[k] = tuple(j / m for j in range(1, m + (1 if last else 0)))
        new[name] = Layout(layout.pieces, tuple(fr), layout.ends)
    return new


# -- reporting -------------------------------------------------------------------------------
def contact_report(res, solver, layouts, length=None, pulls=None, couples=None):
    """Per contact: ``active``, ``force``, ``regions``, ``forces``, ``gap``, ``tension``.

    A region split at a load on it (a cut) is told as its pieces, each with its tension
    (it jumps at the load by the load's part along the strip; the surface's concentrated
    force there is the normal part of the load). With a dict ``pulls``, each contact's
    smallest concentrated normal force of its regions (negative: a pull) is put in it; with
    a dict ``couples``, per contact ``[(s, couple)]`` of the couples the loads at its cuts on
    the surface apply (a moment, a force off the centre line)."""
    contacts = solver.contacts
    internal = _internal_forces(res)
    length = res.chain.characteristic_length() if length is None else length
    out = {}
    for name, contact in contacts.items():
        layout = layouts[name]
        frame_pose = res.frames[contact.surface.frame]
        state = _pieces_state(res, contact, layout)
        forces, regions, tensions, normals = [], [], [], []
        total = np.zeros(2)
        # the tension of each contact piece, from the last piece of a run back: a piece
        # the strip leaves at (or the tip) has n(b+) . t; one ending at a cut (a load on
        # the surface) the next piece's plus the load's part along the strip there (the
        # load: the jump of the cut forces, n_end(k) - n_end(k + 1))
        rows = {}
        for k in reversed(range(len(state))):
            pc, e, pose, q = state[k]
            if pc.kind != "contact":
                continue
            n_end = internal[(e.name, "end")]
            (xa, xb), ang = _world_samples(pose, _local_samples(e, q, np.array([0.0, 1.0])))
            tb = np.array([math.cos(ang[1]), math.sin(ang[1])])
            nub = surface_normal(pc.face, xb, frame_pose)[0]
            if _is_cut(layout, k):
                after = state[k + 1][1].name
                load = n_end - internal[(after, "end")]
                tension, p_end = rows[k + 1][0] + float(load @ tb), float(-(load @ nub))
                # the couple the loads at the cut put on the strip about its centre line
                # (a moment, a force off the centre line): the strip on the surface cannot
                # take one (its moment is EI kappa_s on both sides)
                c_next = res.frames[after]
                arm = np.array([c_next.x, c_next.y]) - xb
                couple = internal[(e.name, "end moment")] - internal[(after, "end moment")] \
                    - float(arm[0] * internal[(after, "end")][1]
                            - arm[1] * internal[(after, "end")][0])
                if couples is not None:
                    couples.setdefault(name, []).append((pc.end, couple))
            else:
                tension, p_end = float(n_end @ tb), float(-(n_end @ nub))
            rows[k] = (tension, p_end, xa, ang[0], nub)
        for k, (pc, e, pose, q) in enumerate(state):
            if pc.kind != "contact":
                continue
            tension, p_end, xa, ang_a, nub = rows[k]
            n_start = internal[(e.name, "start")]
            ta = np.array([math.cos(ang_a), math.sin(ang_a)])
            nua = surface_normal(pc.face, xa, frame_pose)[0]
            tensions.append(tension)
            regions.append({"from_s": pc.start, "to_s": pc.end})
            pressure = tension * abs(pc.curvature)
            if pressure != 0.0:
                gx, gw = gauss_legendre(16)
                u = (gx + 1.0) / 2.0
                xy, _ = _world_samples(pose, _local_samples(e, q, u))
                nus = surface_normal(pc.face, xy, frame_pose)
                for ui, wi, nui in zip(u, gw, nus):
                    f = pressure * wi * pc.length / 2 * nui
                    forces.append({"s": float(pc.start + ui * pc.length),
                                   "force": [float(f[0]), float(f[1])],
                                   "kind": "distributed", "pressure": float(pressure)})
                    total += f
            # where it leaves the surface (or at the tip): the normal part of the jump of
            # the internal force; under a load on the surface the load's normal part
            normals.append(p_end)
            f = p_end * nub
            forces.append({"s": float(pc.end), "force": [float(f[0]), float(f[1])],
                           "kind": "concentrated"})
            total += f
            if pc.anchored:
                p_a = float((n_start - tension * ta) @ nua)
                normals.append(p_a)
                f = p_a * nua
                forces.append({"s": float(pc.start), "force": [float(f[0]), float(f[1])],
                               "kind": "concentrated"})
                total += f
        table = _station_table(res, name, contact, layout)
        other = max([math.hypot(*f["force"]) for f in forces] + [float(np.hypot(*total)),
                                                                 solver.force_scale])
        for i in _touching(table, other, length):
            s, _, fvec, _ = table[i]
            forces.append({"s": float(s), "force": [float(fvec[0]), float(fvec[1])],
                           "kind": "concentrated"})
            regions.append({"from_s": float(s), "to_s": float(s)})
            total += fvec
        forces.sort(key=lambda f: f["s"])
        regions.sort(key=lambda r: r["from_s"])
        s_all, xy, _, _ = strip_samples(res, contact, layout, 200)
        g = surface_gap(contact.surface, xy, frame_pose)
        gap = max(float(np.min(g)), 0.0)
        if regions:
            gap = 0.0
        out[name] = {"active": bool(regions), "force": [float(total[0]), float(total[1])],
                     "regions": regions, "forces": forces, "gap": gap,
                     "tension": tensions}
        if pulls is not None:
            pulls[name] = min(normals, default=0.0)
    return out


def link_report(res, solver):
    """Per contact of a rigid link: ``active``, ``force`` (the resultant on the link),
    ``regions`` (the arc lengths along the link where it touches, ``from_s = to_s``),
    ``forces`` (concentrated: ``s`` along the link, ``force``), ``gap`` (the link's nearest
    distance from the surface, 0 where it touches), ``tension`` (empty). Each force is its
    residual's multiplier along the residual's gradient with respect to the touching point
    (the surface's normal; at a polygon's vertex the link's normal)."""
    out = {}
    length = res.chain.characteristic_length()
    for name, contact in solver.links.items():
        start = res.points[link_start_name(name, contact.flexure)]
        entry = res.reactions[name]
        con = res.chain.constraints[name]
        ell = con.length
        e = np.array([math.cos(start.angle), math.sin(start.angle)])
        a = np.array([start.x, start.y])
        frame_pose = res.frames[contact.surface.frame]
        nus = np.array(entry["multipliers"])
        ts = np.linspace(0.0, 1.0, DENSE) * ell
        gap = float(np.min(surface_gap(contact.surface, a + ts[:, None] * e, frame_pose)))
        forces = []
        surf = contact.surface
        if isinstance(surf, Polygon):
            verts = polygon_world(surf, frame_pose)
            g = verts.mean(axis=0) - a
            side = 1.0 if e[0] * g[1] - e[1] * g[0] > 0 else -1.0
            spots = [(0.0, None), (ell, None)] + [(float((v - a) @ e), v) for v in verts]
        elif hasattr(surf, "radius"):
            c = _world_point(frame_pose, surf.center)
            spots = [(float(min(max((np.array(c) - a) @ e, 0.0), ell)), None)]
        else:
            spots = [(0.0, None), (ell, None)]
        for (t, vertex), nu in zip(spots, nus):
            if not nu > FORCE_FLOOR * solver.force_scale:
                continue
            if vertex is None:
                normal = surface_normal(surf, (a + t * e)[None, :], frame_pose)[0]
            else:  # the vertex pushes the link's side away from the polygon
                normal = -side * np.array([-e[1], e[0]])
            f = nu * normal
            forces.append({"s": float(t), "force": [float(f[0]), float(f[1])],
                           "kind": "concentrated"})
        forces.sort(key=lambda f: f["s"])
        total = np.sum([f["force"] for f in forces], axis=0) if forces else np.zeros(2)
        out[name] = {"active": bool(forces), "force": [float(total[0]), float(total[1])],
                     "regions": [{"from_s": f["s"], "to_s": f["s"]} for f in forces],
                     "forces": forces, "gap": 0.0 if forces else max(gap, 0.0),
                     "tension": [], "element": "link",
                     "penetration": max(-gap, 0.0) / length}
    return out


def _check_contacts(assembly, contacts):
    """``(strips, links)``: the contacts along smooth-curvature flexures and those of rigid
    links, each checked (its element, its surface's frame)."""
    if not isinstance(contacts, dict):
        contacts = dict(contacts)
    seen = {}
    names = {e.name: e for e in assembly.elements}
    links = {}
    for name, c in contacts.items():
        if not isinstance(c, StripContact):
            raise ModelError(f"contact {name!r} is a {type(c).__name__}; use StripContact")
        e = names.get(c.flexure)
        frames = set(assembly.frame_names)
        if c.surface.frame not in frames:
            raise ModelError(f"contact {name!r}: the surface is fixed in frame "
                             f"{c.surface.frame!r}, which does not exist; frames are "
                             f"{', '.join(frames)}", subject=("contact", name))
        if isinstance(e, Link):  # a rigid segment: any number of surfaces
            links[name] = c
            continue
        if not isinstance(e, Flexure) or e.model != "smooth_curvature":
            what = "no element" if e is None else f"a {e.kind} ({getattr(e, 'model', '')})"
            raise ModelError(f"contact {name!r}: {c.flexure!r} is {what}; a strip contact "
                             "names a smooth-curvature flexure or a link",
                             subject=("contact", name))
        seen.setdefault(c.flexure, []).append(name)
    return _grouped(contacts, seen), links


def _grouped(contacts, by_flexure):
    """``{name: StripContact}`` with one entry per contacted flexure: the surfaces of the
    contacts naming one flexure joined in a :class:`SurfaceSet` under their names joined by
    ``+`` (the stations the most any of them asks)."""
    out = {}
    for flexure, names in by_flexure.items():
        if len(names) == 1:
            out[names[0]] = contacts[names[0]]
            continue
        try:
            surface = SurfaceSet(tuple(contacts[n].surface for n in names))
        except ModelError as err:
            raise ModelError(f"contacts {', '.join(map(repr, names))} on flexure {flexure!r}: "
                             f"{err}", subject=("contact", names[-1])) from None
        out["+".join(names)] = StripContact(flexure, surface,
                                            max(contacts[n].stations for n in names))
    return out


def _split_groups(report, res, solver, layouts):
    """The report of each surface set told per contact given: each force, region and
    tension under the member nearest to the strip where it acts, each member's own gap."""
    out, aliases = {}, {}
    for name, entry in report.items():
        contact = solver.contacts.get(name)
        if contact is None or not isinstance(contact.surface, SurfaceSet):
            out[name] = entry
            continue
        names = name.split("+")
        frame_pose = solver.frame_pose(res, contact)
        s_all, xy, _, _ = strip_samples(res, contact, layouts[name], 200)

        def member_at(s, surface=contact.surface, s_all=s_all, xy=xy, pose=frame_pose):
            return nearest_member(surface, xy[int(np.argmin(np.abs(s_all - s)))], pose)[1]

        pieces = sorted((r for r in entry["regions"] if r["to_s"] > r["from_s"]),
                        key=lambda r: r["from_s"])
        tension_of = {(r["from_s"], r["to_s"]): t for r, t in zip(pieces, entry["tension"])}
        for j, member in enumerate(contact.surface.members):
            forces = [f for f in entry["forces"] if member_at(f["s"]) == j]
            regions = [r for r in entry["regions"]
                       if member_at((r["from_s"] + r["to_s"]) / 2) == j]
            total = np.sum([f["force"] for f in forces], axis=0) if forces else np.zeros(2)
            gap = max(float(np.min(surface_gap(member, xy, frame_pose))), 0.0)
            out[names[j]] = {**entry, "active": bool(regions),
                             "force": [float(total[0]), float(total[1])],
                             "regions": regions, "forces": forces,
                             "gap": 0.0 if regions else gap,
                             "tension": [tension_of[(r["from_s"], r["to_s"])] for r in regions
                                         if (r["from_s"], r["to_s"]) in tension_of]}
            aliases[names[j]] = name
    return out, aliases


def solve_contact(assembly, loads, contacts, *, options=None, load_factor=1.0,
                  method="split", truncation=False, start=None):
    """The stable equilibrium of ``assembly`` under ``loads`` with strip ``contacts``.

    Parameters
    ----------
    assembly : Chain or Mechanism
    loads : sequence of loads
    contacts : mapping of str to StripContact
    options : dict, optional
        IPOPT options.
    load_factor : float
    method : {"split", "plain"}
        ``"plain"``: stations only (the baseline); ``"split"``: the strip split at the
        contact boundaries, solved for (see the module docstring).
    truncation : bool
        Also solve the final layout with ``n + 2`` terms per free piece and report the
        answer (:attr:`ContactResult.refined`; the estimate compares the two:
        :func:`~sc_casadi.analysis.contact_accuracy.contact_truncation`).
    start : ContactResult, optional
        A neighbouring answer (the last step of a sweep, a design's other value): its
        layout and coordinates start the solve at full load, its ends are solved for anew;
        where that fails (the contact pattern changed beyond what the ends can follow: a
        region that shrinks away or an end that cannot settle, a point contact that would
        pull) the solve starts from rest. Every split answer, from a start or from rest,
        is checked at its own geometry: every region end settled (the strip's curvature
        there the surface's: its moment continuous within ``END_MISMATCH`` of its moment
        scale) and every point contact pushing;
        else it is not converged.

    Returns
    -------
    ContactResult
    """
    if method not in ("split", "plain"):
        raise ModelError(f"method must be 'split' or 'plain', got {method!r}")
    given = dict(contacts)
    contacts, links = _check_contacts(assembly, given)
    check_starts(assembly, given)  # the scenario check's rule (model.contact_along)
    loads = tuple(loads)
    for name, c in contacts.items():
        why = weight_refusal(name, assembly.element(c.flexure), loads)
        if why is not None:
            raise ModelError(why, subject=("contact", name.split("+")[0]))
    solver = _Solver(assembly, tuple(loads), contacts, options, float(load_factor), links)
    if start is not None and start.converged and start.method == method:
        warm = _from_neighbour(solver, start, method, truncation)
        if warm is not None:
            return warm
    layouts = {n: plain_layout(c, solver.lengths[n], solver.cuts[n])
               for n, c in contacts.items()}
    res = solver.solve(layouts)
    used = "plain"
    if method == "split" and _usable(res, solver.load_factor):
        res, layouts, used = _split(solver, res, layouts)
    return _refined(solver, res, layouts, used, truncation)


def _fits(solver, layouts):
    """Whether a neighbour's ``layouts`` are layouts of ``solver``'s strips: the same
    contacts, each cover of ``[0, L]`` in order at the strip's present length ``L``, with a
    boundary at each of its cuts (a strip made longer or shorter, or loaded elsewhere,
    since the neighbour was solved has other arc lengths: its layout is not a start)."""
    if set(layouts) != set(solver.contacts):
        return False
    for name, lay in layouts.items():
        length, tol = solver.lengths[name], SPLIT_TOL * solver.lengths[name]
        ends = [0.0] + [pc.end for pc in lay.pieces]
        starts = [pc.start for pc in lay.pieces] + [length]
        if any(abs(a - b) > tol for a, b in zip(ends, starts)):
            return False
        if any(min(abs(c - e) for e in ends) > tol for c in solver.cuts[name]):
            return False
    return True


def _from_neighbour(solver, start, method, truncation):
    """The answer from a neighbouring one's layout and coordinates, or None (also where
    its layouts are not of these strips: :func:`_fits`)."""
    if not _fits(solver, start.layouts):
        return None
    layouts = dict(start.layouts)
    q = {n: np.asarray(v, dtype=float) for n, v in start.equilibrium.q.items()}
    res = solver.solve(layouts, q)
    if not _usable(res, solver.load_factor):
        return None
    used = method
    if method == "split":
        if all(len(lay.pieces) == 1 and lay.end(0) is None for lay in layouts.values()):
            res, layouts, used = _split(solver, res, layouts)  # no contact yet
        else:
            res, layouts = _settle_boundaries(solver, res, layouts, NEIGHBOUR_STEP)
    out = _refined(solver, res, layouts, used, truncation)
    return out if out.converged else None


def _refined(solver, res, layouts, used, truncation):
    """Point contacts the strip dips into beside made regions, stations where a piece dips
    between its boundaries, then the verdict and the report."""
    # a point contact the strip dips into beside it is a region: lengthen it, settle again
    for _ in range(REFINE_ROUNDS if used == "split" else 0):
        pen = _dense_penetration(solver, res, layouts)
        new = _regions_from_points(solver, res, layouts, pen)
        if new is None:
            break
        r = solver.solve(new, solver.start_from(res, layouts, new))
        if not r.converged:
            break
        res, layouts = _settle_boundaries(solver, r, new)
    # the dense check of the split layout: stations where the strip dips between them
    for _ in range(REFINE_ROUNDS if used == "split" else 0):
        pen = _dense_penetration(solver, res, layouts)
        if all(d <= FEASIBILITY_TOL for d, _ in pen.values()) or not res.converged:
            break
        new = _refine_stations(layouts, pen)
        res = solver.solve(new, solver.start_from(res, layouts, new))
        layouts = new
    return _finish(solver, res, layouts, used, truncation)


def sweep_contact(assembly, loads, contacts, load_factors, **kw):
    """The equilibria at ``load_factors`` in turn, each started from the last
    (:func:`solve_contact` with ``start``): a grasp closing step by step.

    Returns
    -------
    list of ContactResult
    """
    out, last = [], None
    for lam in load_factors:
        last = solve_contact(assembly, loads, contacts, load_factor=float(lam), start=last,
                             **kw)
        out.append(last)
    return out


def _regions_from_points(solver, res, layouts, penetration, width=0.02):
    """Layouts with each point contact on a circle or a face that the strip enters beside
    (a free piece next to it dips below ``FEASIBILITY_TOL``) made a contact piece of
    ``width`` times the length about it, anchored; None if there is none."""
    out, changed = {}, False
    for name, layout in layouts.items():
        depth, k = penetration[name]
        out[name] = layout
        if k is None or depth <= FEASIBILITY_TOL:
            continue
        contact = solver.contacts[name]
        length = solver.lengths[name]
        for i in (k, k - 1):
            end = layout.end(i) if i >= 0 else None
            if end is None or end[0] != "touch" or i + 1 >= len(layout.pieces):
                continue
            c = layout.pieces[i].end
            a = max(c - width * length, layout.pieces[i].start + 0.5 * width * length)
            b = min(c + width * length, layout.pieces[i + 1].end - 0.5 * width * length)
            s, xy, angle, _ = strip_samples(res, contact, layout, 200)
            j = int(np.argmin(np.abs(s - c)))
            curvature, face = _surface_curvature(contact.surface, xy[j], angle[j],
                                                 solver.frame_pose(res, contact), length)
            pieces = list(layout.pieces[:i]) + [
                replace(layout.pieces[i], end=a),
                Piece("contact", a, b, curvature, True, face),
                replace(layout.pieces[i + 1], start=b)] + list(layout.pieces[i + 2:])
            ends = list(layout.ends[:i]) + [None, None] + list(layout.ends[i + 1:])
            fractions = list(layout.fractions[:i]) + [(), (), ()] + \
                list(layout.fractions[i + 2:])
            out[name] = Layout(tuple(pieces), tuple(fractions), tuple(ends))
            changed = True
            break
    return out if changed else None


def _usable(res, load_factor):
    """Whether a plain answer can seed the layout: balanced and feasible at the full load,
    even where the verdict doubts its contact forces (many stations within the verdict's
    active tolerance of a surface make its least-squares multipliers ill-determined, so
    they may pull; the layout's own solve is verified anew)."""
    check = res.verification
    return (res.load_factor == load_factor and bool(balanced(check.relative))
            and check.violation <= FEASIBILITY_TOL)


def _lengthened(layout):
    pieces = list(layout.pieces)
    for k, pc in enumerate(pieces):
        if pc.kind != "contact":
            continue
        if k + 1 < len(pieces) and pieces[k + 1].kind == "free":
            b = (pieces[k].end + pieces[k + 1].end) / 2
            pieces[k], pieces[k + 1] = replace(pieces[k], end=b), replace(pieces[k + 1], start=b)
        if pc.anchored and k > 0 and pieces[k - 1].kind == "free":
            a = (pieces[k - 1].start + pieces[k].start) / 2
            pieces[k], pieces[k - 1] = replace(pieces[k], start=a), replace(pieces[k - 1], end=a)
    return Layout(tuple(pieces), layout.fractions, layout.ends)


def _split(solver, res, layouts):
    regions = {}
    for name, contact in solver.contacts.items():
        regions[name] = _regions_from_stations(res, name, contact, layouts[name],
                                               solver.lengths[name],
                                               solver.frame_pose(res, contact),
                                               solver.force_scale)
    if not any(regions.values()):
        return res, layouts, "split"
    new = {n: _split_layout(regions[n], solver.lengths[n], solver.cuts[n]) if regions[n]
           else layouts[n] for n in layouts}
    for _ in range(4):
        r = solver.solve(new, solver.start_from(res, layouts, new))
        if r.converged:
            break
        # a region too short leaves its free neighbours lying on the surface (degenerate
        # station forces): lengthen every region halfway towards its neighbours' far ends
        new = {n: _lengthened(lay) for n, lay in new.items()}
    if not r.converged:
        return res, layouts, "plain"
    res, layouts = _settle_boundaries(solver, r, new)
    return res, layouts, "split"


def _settle_boundaries(solver, res, layouts, step=0.01):
    """Gauss-Seidel passes over the region ends and point contacts of ``layouts`` until
    none moves more than ``BOUNDARY_TOL``: ``(answer, layouts)``; ``step`` is the first
    step of an end's bracket search (a fraction of the length: smaller from a neighbouring
    answer)."""
    for _ in range(SWEEPS):
        moved = 0.0
        for name in solver.contacts:
            layout = layouts[name]
            reshaped = False
            for k, pc in enumerate(layout.pieces):
                if pc.kind != "contact" or reshaped:
                    continue
                for end in (True, False):
                    if end and (k + 1 >= len(layouts[name].pieces)
                                or _is_cut(layouts[name], k)):
                        continue
                    if not end and not pc.anchored:
                        continue
                    before = layouts[name].pieces[k].end if end else layouts[name].pieces[k].start
                    res, layouts, found = _solve_boundary(solver, res, layouts, name, k, end,
                                                          step)
                    if isinstance(found, tuple):
                        # the end lies past a cut (a load): the layout rebuilt across it
                        crossed = _across_cut(solver, res, layouts, name, k, end, found[1])
                        if crossed is not None:
                            res, layouts = crossed
                            reshaped, moved = True, 1.0  # pass again over the new layout
                            break
                        found = False
                    if not end and k == 1 and (not found or _on_surface_from_clamp(
                            solver, res, layouts, name)):
                        # the region reaches back to the clamp, where that lies on the surface
                        # (the free piece before it lying on the surface too: the start is
                        # then anywhere along it, h is zero there, and only the clamp is
                        # the region's start)
                        count = len(layouts[name].pieces)
                        res, layouts = _from_clamp(solver, res, layouts, name)
                        if len(layouts[name].pieces) != count:
                            reshaped, moved = True, 1.0  # pass again over the new layout
                            break
                    after = layouts[name].pieces[k].end if end else layouts[name].pieces[k].start
                    moved = max(moved, abs(after - before) / solver.lengths[name])
            for i in range(len(layouts[name].pieces) - 1):
                end = layouts[name].end(i)
                if end is not None and end[0] == "touch":
                    res, layouts, shift = _solve_touch(solver, res, layouts, name, i)
                    moved = max(moved, shift / solver.lengths[name])
            # corners: a fixed point, contracting, so iterated on its own
            for _ in range(POINT_ITERATIONS):
                new_layout, shift = _point_contact_update(solver, res, layouts, name)
                if shift <= BOUNDARY_TOL * solver.lengths[name]:
                    break
                new = dict(layouts)
                new[name] = new_layout
                r = solver.solve(new, solver.start_from(res, layouts, new))
                if not r.converged:
                    break
                res, layouts = r, new
                moved = max(moved, shift / solver.lengths[name])
        if moved <= BOUNDARY_TOL:
            break
    return res, layouts


BOW_SHRINK = 0.1  # a tendon run along one strip shrunk below this share of its rest length


def _point_table(assembly):
    """Every named point of ``assembly`` (a Chain's, or a Mechanism's and its chains')."""
    table = {}
    for chain in getattr(assembly, "chains", {}).values():
        table.update(chain.points)
    table.update(assembly.points)
    return table


def _runs_along(solver, strips):
    """``(i, tendon, a, b, s_a, s_b, rest, flexure)``: each straight run of a tendon of
    ``loads[i]`` between two points ``a``, ``b`` (``s_a < s_b``) of one flexure in
    ``strips``, ``rest`` its length with the strip straight."""
    points = _point_table(solver.assembly)
    for i, load in enumerate(solver.loads):
        if load.kind != "tendon":
            continue
        for a, b in zip(load.route, load.route[1:]):
            pa, pb = points.get(a), points.get(b)
            if pa is None or pb is None or pa.frame != pb.frame or pa.frame not in strips:
                continue
            length = solver.assembly.element(pa.frame).length
            sa = length if pa.s is None else float(pa.s)
            sb = length if pb.s is None else float(pb.s)
            rest = math.hypot(sb + pb.at[0] - sa - pa.at[0], pb.at[1] - pa.at[1])
            (sa, a), (sb, b) = sorted([(sa, a), (sb, b)])
            yield i, load, a, b, sa, sb, rest, pa.frame


def _compressing_runs(solver, name, entry):
    """Text naming the tendon runs along contact ``name``'s strip across a region of its
    report in compression (a straight run along the strip compresses it by its tension,
    which the surface cannot hold): ``""`` if none."""
    strip = solver.contacts[name].flexure
    squeezed = [r for r, tc in zip(entry["regions"], entry["tension"]) if tc < 0]
    for i, load, a, b, sa, sb, _, _ in _runs_along(solver, {strip}):
        for r in squeezed:
            if sa < r["to_s"] and sb > r["from_s"]:
                return (f"; tendon loads[{i}]'s straight run from {a!r} (s = {sa:.6g}) to "
                        f"{b!r} (s = {sb:.6g}) compresses the region [{r['from_s']:.6g}, "
                        f"{r['to_s']:.6g}] by its tension {abs(float(load.tension)):.4g} "
                        "(the strip lifts off there, a layout the split solve does not reach "
                        "yet): route it to the strip from a point off the strip, or lower it")
    return ""


def _bowstring(solver, res):
    r"""Why a failed solve stopped, where a tendon's straight run between two points of one
    contacted strip folded the strip up like a bowstring: a note, or ``None``.

    The run of tension :math:`T` between the points at :math:`s_a < s_b` compresses the
    stretch between them by :math:`T` and bends it only by its offsets; above the
    stretch's Euler load :math:`\pi^2 EI / \ell^2`, :math:`\ell = s_b - s_a`, the strip
    may bow away, the run shortening towards zero length, where the tendon's energy
    :math:`T\,|P_b - P_a|` has a kink and no smooth equilibrium exists (the load stepping
    stalls). A run counts as folded where the stopped state has shrunk it below
    ``BOW_SHRINK`` of its rest length (the strip straight)."""
    strips = {c.flexure for c in solver.contacts.values()}
    for i, load, a, b, sa, sb, rest, frame in _runs_along(solver, strips):
        if a not in res.points or b not in res.points:
            continue
        e = solver.assembly.element(frame)
        now = math.hypot(res.points[b].x - res.points[a].x, res.points[b].y - res.points[a].y)
        if rest <= 0 or now >= BOW_SHRINK * rest:
            continue
        ell = sb - sa
        stiffness = getattr(e, "EI", None)
        tension = abs(float(load.tension)) * float(res.load_factor)
        crit = fix = ""
        if stiffness is not None:
            p_cr = math.pi ** 2 * float(stiffness) / ell ** 2
            crit = (f" (its tension, {tension:.4g} where the solve stopped, compresses the "
                    f"stretch between them, whose Euler load as a column is "
                    f"pi^2 EI/l^2 = {p_cr:.4g})")
            gap = math.pi * math.sqrt(float(stiffness) / abs(float(load.tension)))
            fix = (f" below {p_cr:.4g}, add guides between them at most pi sqrt(EI/T) = "
                   f"{gap:.4g} apart (each run below its Euler load)")
        return (f"tendon loads[{i}]: its straight run from {a!r} (s = {sa:.6g}) to {b!r} "
                f"(s = {sb:.6g}) along flexure {frame!r} shrank from {rest:.4g} to "
                f"{now:.4g}: the tendon folds the strip up like a bowstring{crit}, the "
                "run heading for zero length, where no smooth equilibrium exists (a "
                "tendon runs straight between its route's points, through a contacted "
                f"object too); lower the tension{fix}, or route the run to {b!r} from a "
                "point off the strip (a pulley in the base) instead of along it")
    return None


def _finish(solver, res, layouts, used, truncation):
    names = tuple(n for n in solver.assembly.point_names)
    frames = tuple(solver.assembly.frame_names)
    if isinstance(solver.assembly, Chain):
        frames = tuple(f for f in frames if f != "base")
    pulls, couples = {}, {}
    report = contact_report(res, solver, layouts, pulls=pulls, couples=couples) \
        if res.converged else {}
    links = link_report(res, solver) if res.converged else {}
    message, converged, stable = res.message, res.converged, res.stable
    if not converged:
        why = _bowstring(solver, res)
        if why is not None:
            message = f"{message}; likely cause: {why}"
    depth = math.nan
    if converged:
        pen = _dense_penetration(solver, res, layouts)
        depth = max([d for d, _ in pen.values()] + [e["penetration"] for e in links.values()],
                    default=0.0)
        note = ""
        # the plain baseline is stations only: how deep it dips between them is reported
        if depth > FEASIBILITY_TOL and used == "split":
            note = (f"the strip dips {depth:.3g} (fraction of its length) into a surface "
                    "between its stations after refining: not a contact equilibrium")
        for name, spots in couples.items():
            s_c, worst = max(spots, key=lambda t: abs(t[1]))
            if abs(worst) > PULL_TOL * solver.force_scale * solver.lengths[name]:
                note = note or (
                    f"contact {name!r}: a couple of {worst:.6g} acts at s = {s_c:.6g} where "
                    "the strip lies on the surface (a moment, or a force off the centre line, "
                    "at a point along it): not supported there, the strip would lift off "
                    "beside it; apply it where the strip is free, or at the centre line")
        for name, entry in report.items():
            if _pulled(entry, pulls.get(name, 0.0), solver.force_scale):
                note = note or (f"contact {name!r}: the strip would be pulled onto the "
                                "surface (compression along a contact region): not a contact "
                                "equilibrium" + _compressing_runs(solver, name, entry))
        if used == "split":
            note = note or _unsettled(solver, res, layouts)
        if note:
            v = verdict(res.verification._replace(note=note), None, res.q_vector)
            converged, stable, message = v.converged, v.stable, v.message
    report, aliases = _split_groups(report, res, solver, layouts)
    report.update(links)
    result = ContactResult(res, MappingProxyType(report), MappingProxyType(dict(layouts)), used,
                           names, frames, None, message, converged, stable,
                           MappingProxyType(dict(solver.contacts)), depth, solver.assembly,
                           MappingProxyType(aliases), MappingProxyType(dict(solver.links)),
                           solver.options)
    if truncation and converged:
        result = replace(result, refined=_truncation(solver, result))
    return result


def _end_mismatches(solver, res, layouts):
    r"""``(name, k, end, s, h)`` at every region end the boundary solve sets (the end, or
    the anchored start, of a contact piece next to a free one): :math:`h`
    (:func:`_boundary_value`) is zero at a contact equilibrium's end."""
    out = []
    for name, lay in layouts.items():
        for k, pc in enumerate(lay.pieces):
            if pc.kind != "contact":
                continue
            for end in (True, False):
                if (end and (k + 1 >= len(lay.pieces) or _is_cut(lay, k))) or (
                        not end and not pc.anchored):
                    continue
                out.append((name, k, end, pc.end if end else pc.start,
                            _boundary_value(res, solver, name, lay, k, end)))
    return out


def _unsettled(solver, res, layouts):
    r"""Why the split answer ``res`` is no contact equilibrium of its own geometry, or
    ``""``: a region end where the strip's moment jumps, :math:`EI|h|/L` above
    ``END_MISMATCH`` of its moment scale :math:`\max(EI/L, F L)` (:math:`F` the largest
    load, as a force: :math:`|h|` is held to ``END_MISMATCH`` at the least; the free
    piece's curvature there is not the surface's, so the surface would apply a couple,
    which it cannot), or a point
    contact held closed that pulls (its normal force below ``-PULL_TOL`` of the force
    scale). Both are what a layout left from another geometry (a neighbouring answer's, a
    design's other value) shows where its region should have shrunk away or grown, or its
    point contact opened; the boundary solve leaves :math:`|h|` within ``1e-10`` to
    ``2e-9`` at the ends it settles."""
    for name, _, end, s, h in _end_mismatches(solver, res, layouts):
        length = solver.lengths[name]
        ei = float(solver.assembly.element(solver.contacts[name].flexure).EI)
        # the moment jump EI |h| / L against the strip's moment scale, its own EI / L or
        # the largest load's moment over its length
        if not ei * abs(h) / length <= END_MISMATCH * max(ei / length,
                                                          solver.load_size * length):
            where = "leaves" if end else "lands on"
            return (f"contact {name!r}: the strip's curvature where it {where} the surface "
                    f"(s = {s:.6g}) is not the surface's (h = {h:.3g}: "
                    "its moment jumps there, a couple the surface cannot apply): the region "
                    "end is not settled, not a contact equilibrium")
    for name, layout in layouts.items():
        for k in range(len(layout.pieces)):
            if layout.end(k) is None:
                continue
            r = res.reactions[station_name(name, k, "end")]
            normal = float(r["multipliers"][0])
            if normal < -PULL_TOL * solver.force_scale:
                return (f"contact {name!r}: its point contact at s = "
                        f"{layout.pieces[k].end:.6g} pulls ({normal:.3g}): the strip would "
                        "lift off there, not a contact equilibrium")
    return ""


def _truncation(solver, coarse):
    """The answer again with ``n + 2`` terms in every smooth-curvature flexure of the
    mechanism (every piece of a contacted one), its region ends solved for anew: a
    :class:`RefinedAnswer` holding both answers for the comparison
    (:func:`~sc_casadi.analysis.contact_accuracy.contact_truncation`, in ``analysis``).

    The region ends of both answers are also given at their roots (:func:`_end_roots`):
    the bracket search stops within ``BOUNDARY_TOL`` of the root (or where ``h`` is below
    ``1e-10``), so an end whose truncation is below that would compare as exactly zero, an
    estimate the search makes by construction, not one it measures."""
    assembly = with_more_terms(solver.assembly, REFINE_BY)
    other = _Solver(assembly, solver.loads, solver.contacts, solver.options, solver.load_factor,
                    solver.links)
    layouts, res = dict(coarse.layouts), coarse.equilibrium
    # every joint's terms first, the new ones zero: the refined model starts on the same shape
    cm, fm = solver.mechanism(layouts), other.mechanism(layouts)
    start = fm.split(cm.padded(cm.stack(res.q), fm))
    r = other.solve(layouts, start)
    if not r.converged:
        return RefinedAnswer(False, r.message)
    r, new = _settle_boundaries(other, r, layouts, TRUNCATION_STEP)
    fine = _finish(other, r, new, coarse.method, False)
    if not fine.converged:
        return RefinedAnswer(False, fine.message)
    moved = bool(np.any(np.asarray(r.q_vector, dtype=float) != np.asarray(
        fm.stack(start), dtype=float))) or any(new[n] != layouts[n] for n in layouts)
    ends = {}
    for name in layouts:
        if len(layouts[name].pieces) != len(new[name].pieces):
            continue
        roots = _end_roots(other, r, new, name)
        ends[name] = tuple((k, end, _end_root(res, solver, layouts, name, k, end, slope), root)
                           for (k, end), (root, slope) in roots.items())
    return RefinedAnswer(True, "", fine, MappingProxyType(ends), moved)


def _end_roots(solver, res, layouts, name, step=1e-6):
    r"""``{(k, end): (root, slope)}`` of every region end of contact ``name`` found by the
    root of :math:`h` (:func:`_solve_boundary`): the end moved by one secant step to
    :math:`h = 0`, :math:`b - h(b)/h'(b)`, with the slope :math:`h'` from one more solve at
    :math:`b + \delta` (``step`` times the length)."""
    out = {}
    layout = layouts[name]
    length = solver.lengths[name]
    for k, pc in enumerate(layout.pieces):
        if pc.kind != "contact":
            continue
        for end in (True, False):
            if (end and (k + 1 >= len(layout.pieces) or _is_cut(layout, k))) or (
                    not end and not pc.anchored):
                continue
            b = pc.end if end else pc.start
            h = _boundary_value(res, solver, name, layout, k, end)
            new = dict(layouts)
            new[name] = _with_boundary(layout, k, end, b + step * length)
            r = solver.solve(new, solver.start_from(res, layouts, new))
            if not r.converged:
                continue
            slope = (_boundary_value(r, solver, name, new[name], k, end) - h) / (step * length)
            if slope != 0.0 and math.isfinite(slope):
                out[(k, end)] = (b - h / slope, slope)
    return out


def _end_root(res, solver, layouts, name, k, end, slope):
    """The region end ``(k, end)`` of the answer ``res`` moved to its root of :math:`h` by
    one secant step of ``slope`` (that of the refined answer: the same to first order)."""
    pc = layouts[name].pieces[k]
    b = pc.end if end else pc.start
    return b - _boundary_value(res, solver, name, layouts[name], k, end) / slope


def sliding_terms(result, at, step=1e-4):
    r"""What the stiffness with the point contacts free to slide adds to the one with the
    layout held, at the point or frame ``at`` of a solved :class:`ContactResult`.

    With :math:`E(c, w)` the energy of the held equilibrium (every point contact at its
    arc length :math:`c_j`) under a load increment :math:`w` at ``at``, a frictionless
    contact slides to :math:`E_c = 0`, so the compliance of the contact equilibrium path is

    .. math::

        C_{moving} = C_{held} + D\, E_{cc}^{-1} D^T, \qquad
        D = \frac{\partial (x, y, \theta)}{\partial c}\Big|_w, \qquad
        E_{c_j} = \frac{\partial \mathcal{L}}{\partial p}\cdot\frac{\partial p}{\partial c_j}

    (:math:`E_c` by the envelope theorem: the Lagrangian's gradient with respect to the
    lengths of the two pieces that meet at :math:`c_j`, one longer and one shorter).
    ``D`` and :math:`E_{cc}` are central differences of held solves (with the solver options
    the result was solved with, :attr:`ContactResult.options`) at
    :math:`c_j \pm` ``step`` times the flexure's length (each an ordinary equilibrium at a
    fixed layout, not a contact solve).

    Returns
    -------
    (D, E_cc) : (ndarray of shape (3, m), ndarray of shape (m, m))
        For the ``m`` point contacts (corners and touches) of the layouts; ``m = 0`` where
        there are none.
    """
    solver = _Solver(result.assembly, result.equilibrium.loads, dict(result.descriptions),
                     result.options, result.equilibrium.load_factor, dict(result.links))
    layouts, res = dict(result.layouts), result.equilibrium
    spots = [(name, i) for name, lay in layouts.items() for i in range(len(lay.pieces) - 1)
             if lay.end(i) is not None]
    m = len(spots)
    d, ecc = np.zeros((3, m)), np.zeros((m, m))
    offsets = _parameter_offsets(res.chain)

    def generalised(r, lays):
        grad = _lagrangian_gradient_at(r)
        out = []
        for name, i in spots:
            count = len(lays[name].pieces)
            flexure = solver.contacts[name].flexure
            a = offsets[piece_name(flexure, i, count)]
            b = offsets[piece_name(flexure, i + 1, count)]
            out.append(grad[a] - grad[b])  # a longer by dc, b shorter
        return np.array(out)

    def pose(r):
        p = r.points[at] if at in r.points else r.frames[at]
        return np.array([p.x, p.y, p.angle])

    for j, (name, i) in enumerate(spots):
        h = step * solver.lengths[name]
        ends = []
        for sign in (1.0, -1.0):
            new = dict(layouts)
            new[name] = _with_boundary(layouts[name], i, True, layouts[name].pieces[i].end
                                       + sign * h)
            r = solver.solve(new, solver.start_from(res, layouts, new))
            if not r.converged:
                raise ModelError(f"the held solve with point contact {name!r} moved by "
                                 f"{sign * h:.3g} did not converge: {r.message}")
            ends.append((pose(r), generalised(r, new)))
        dp = ends[0][0] - ends[1][0]
        dp[2] = (dp[2] + math.pi) % (2 * math.pi) - math.pi
        d[:, j] = dp / (2 * h)
        ecc[:, j] = (ends[0][1] - ends[1][1]) / (2 * h)
    return d, 0.5 * (ecc + ecc.T)
