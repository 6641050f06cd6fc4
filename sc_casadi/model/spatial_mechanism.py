r"""Spatial mechanisms: trees of SE(3) chains with springs, closures and contacts.

A :class:`SpatialMechanism` is the spatial counterpart of
:class:`~sc_casadi.model.mechanism.Mechanism`: named
:class:`~sc_casadi.model.spatial.SpatialChain`\ s, each mounted on a frame of another chain
or on the ground ``"base"``, plus linear springs between points
(:class:`~sc_casadi.model.spatial_constraints.SpatialSpring`; a torsional spring sits at a
pin, :class:`~sc_casadi.model.spatial.SpatialPin`'s ``stiffness``) and constraints
(:mod:`sc_casadi.model.spatial_constraints`): closures ``ball``, ``pin`` (with an axis) and
``weld`` between points, and contacts of points with planes and spheres. Its equilibrium is
the constrained energy minimum of the one constrained formulation
(:class:`~sc_casadi.solve.constrained.ConstrainedProblem`, residuals of 12-row SE(3) poses),
verified the one way (:mod:`sc_casadi.solve.verify`).

Frame names are the planar mechanism's: ``"base"`` is the ground (at the ``base`` pose), a
chain's own base frame takes the chain's name, and its pose is the mount frame's times the
chain's ``base`` pose. Each chain's model (:class:`~sc_casadi.model.spatial.SpatialModel`)
is built once per structure and placed on its mount: the world pose of frame :math:`j` of a
chain mounted on frame :math:`m` is

.. math::

    T_j = T_m\, T^{chain}_j(q_{chain}),

and the total elastic energy is the chains' plus the springs'. The references the closures
keep (a weld's rest relative rotation, a pin's axis in both bodies) and the springs' rest
lengths are measured in the unloaded mechanism.

Examples
--------
A propped cantilever: the tip rests on the plane y <= 0 and a moment about z lifts it; the
plane pushes with 3 M / 2 L (beam theory) and the tip turns M L / 4 EI.

>>> from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
>>> from sc_casadi.model.spatial_constraints import SpatialContact, SpatialPlane
>>> from sc_casadi.model.spatial_loads import SpatialMoment
>>> from sc_casadi.analysis.equilibrium import solve_equilibrium
>>> beam = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4)],
...                     points={"tip": SpatialPoint("beam")})
>>> stop = SpatialContact("tip", SpatialPlane((1.0, 0.0, 0.0), (0.0, -1.0, 0.0)))
>>> mech = SpatialMechanism({"arm": beam}, constraints={"stop": stop})
>>> res = solve_equilibrium(mech, [SpatialMoment("beam", (0.0, 0.0, 0.01))])
>>> res.converged, round(res.reactions["stop"]["force"][1] / -0.015, 3)
(True, 1.0)
>>> round(res.frames["beam"].angle / 0.0025, 3)
1.0
"""

from dataclasses import dataclass, replace
from types import MappingProxyType

import casadi as ca
import numpy as np

from ..cache import cached
from ..errors import ModelError
from .assembly import Assembly, check_points_along, derived, forget_derived
from .mechanism import (
    PENETRATION_TOL,
    ChainTree,
    add_point,
    check_uses,
    named_items,
)
from .se3 import compose3, hat
from .spatial import SpatialBase, SpatialChain, SpatialFlexure, SpatialModel, SpatialPoint
from .spatial_constraints import SPATIAL_CONSTRAINT_TYPES, SpatialSpring
from .spatial_loads import SPATIAL_LOAD_TYPES
from .symbolic import ConstrainedModel

__all__ = ["SpatialMechanism", "SpatialMechanismModel", "PENETRATION_TOL", "WRENCH_ROWS"]

# The rows of a constraint's wrench on its first point: world force, then moment.
WRENCH_ROWS = 6


@dataclass(frozen=True)
class SpatialMechanism(ChainTree, Assembly):
    """A tree of spatial chains with springs and constraints (immutable description).

    Parameters
    ----------
    chains, mounts, points, springs, constraints, base
        As a planar :class:`~sc_casadi.model.mechanism.Mechanism`'s, in 3-D: named
        :class:`~sc_casadi.model.spatial.SpatialChain` chains on their mounts (default the
        ground ``"base"``), :class:`~sc_casadi.model.spatial.SpatialPoint` points (on any
        frame, or along a flexure with ``s``), :class:`SpatialSpring` springs,
        :class:`SpatialClosure` or :class:`SpatialContact` constraints, and the ground's
        pose a :class:`~sc_casadi.model.spatial.SpatialBase` (default the origin).
    """

    base: SpatialBase = SpatialBase()

    serial = False
    space = "spatial"
    load_types = SPATIAL_LOAD_TYPES

    def __post_init__(self):
        chains, mounts, owner, order = self._check_tree(SpatialBase, SpatialChain, "a closure")
        elements = [e for c in chains.values() for e in c.elements]
        points = {}
        for cname in order:
            for pname, pt in chains[cname].points.items():
                frame = cname if pt.frame == "base" else pt.frame
                add_point(points, pname, replace(pt, frame=frame), f"chain {cname!r}",
                          SpatialPoint)
        own = set(points)
        for pname, pt in dict(self.points or {}).items():
            if isinstance(pt, SpatialPoint):
                if pt.frame not in owner:
                    raise ModelError(f"point {pname!r} is on frame {pt.frame!r}, which does "
                                     f"not exist; frames are {', '.join(owner)}",
                                     subject=("point", pname, "frame"))
                check_points_along({pname: pt}, elements)
            add_point(points, pname, pt, "mechanism", SpatialPoint)
        springs = named_items(self.springs, "spring", SpatialSpring, "SpatialSpring")
        constraints = named_items(self.constraints, "constraint", SPATIAL_CONSTRAINT_TYPES,
                                  "SpatialClosure or SpatialContact")
        check_uses(points, owner, springs, constraints)
        self._store(chains, mounts, order, points, springs, constraints)
        object.__setattr__(self, "own_points", frozenset(own))
        self._measure_rest()
        self._check_contacts_open_at_rest()

    def _measure_rest(self):
        """Springs without a rest length and closures without references take the unloaded
        mechanism's (the model's structure does not depend on them: one build)."""
        closures = {n for n, c in self.constraints.items()
                    if getattr(c, "reference", ()) is None}
        loose = {n for n, s in self.springs.items() if s.rest_length is None}
        if not closures and not loose:
            return
        _, pts, _ = self.model().evaluate(self.rest(), self.parameters())
        springs = {n: s if n not in loose else replace(
            s, rest_length=float(np.linalg.norm(pts[s.a].position - pts[s.b].position)))
            for n, s in self.springs.items()}
        constraints = {n: c if n not in closures else c.with_reference(
            pts[c.a].rotation, pts[c.b].rotation) for n, c in self.constraints.items()}
        object.__setattr__(self, "springs", MappingProxyType(springs))
        object.__setattr__(self, "constraints", MappingProxyType(constraints))
        forget_derived(self)  # the parameters read above had no references

    # -- the Assembly interface (with ChainTree's) ----------------------------------------
    @derived
    def structure(self):
        return (
            "spatial_mechanism",
            tuple((c, self.mounts[c], chain.structure()) for c, chain in self.chains.items()),
            tuple((name, pt.structure()) for name, pt in self.points.items()
                  if name not in self.own_points),
            tuple((name, s.structure()) for name, s in self.springs.items()),
            tuple((name, c.structure()) for name, c in self.constraints.items()),
        )

    @derived
    def parameters(self):
        """The ground pose (x, y, z, roll, pitch, yaw in rad), per chain its parameters
        (:meth:`SpatialChain.parameters`), then the other points, springs and constraints."""
        parts = [self.base.parameters()]
        parts += [chain.parameters() for chain in self.chains.values()]
        parts += [pt.parameters() for n, pt in self.points.items() if n not in self.own_points]
        parts += [s.parameters() for s in self.springs.values()]
        parts += [c.parameters() for c in self.constraints.values()]
        return np.concatenate(parts)

    def with_elements(self, change):
        """The same mechanism with every element ``e`` replaced by ``change(e)``."""
        return SpatialMechanism(
            {c: chain.with_elements(change) for c, chain in self.chains.items()},
            mounts=dict(self.mounts),
            points={n: p for n, p in self.points.items() if n not in self.own_points},
            springs=dict(self.springs), constraints=dict(self.constraints), base=self.base)

    def model(self):
        """The compiled symbolic model of this structure (cached)."""
        return cached("model.spatial_mechanism", self.structure(),
                      lambda: SpatialMechanismModel(self))


def _element_lengths(e, pe):
    if isinstance(e, SpatialFlexure):
        return pe[0]
    if e.kind == "link":
        return ca.fabs(pe[0]) + ca.fabs(pe[2])
    return None


class SpatialMechanismModel(ConstrainedModel, SpatialModel):
    r"""The symbolic model of one spatial mechanism structure: every chain's
    :class:`~sc_casadi.model.spatial.SpatialModel` placed on its mount, the springs'
    energy, and the stacked constraint residuals (what
    :class:`~sc_casadi.model.symbolic.SymbolicModel` offers a planar mechanism:
    ``residual``, ``equality``, ``angle``, ``constraint_residual``, and
    ``constraint_wrench`` with ``WRENCH_ROWS`` = 6 rows per constraint, world force and
    moment on its first point)."""

    wrench_rows = WRENCH_ROWS

    def __init__(self, mech):  # noqa: PLR0915 (one walk over the tree)
        q, p, _ = self._begin(mech)
        self.points, self.inputs = {}, {}
        energy, lengths, bodies, along = 0, [], [], {}
        ip, iq = 6, 0
        for cname, chain in mech.chains.items():
            cm = chain.model()
            size = chain.parameters().size
            names = chain.frame_names + chain.point_names
            poses = [cm.frames[n] if n in cm.frames else cm.points[n] for n in names]
            counts = [len(cm.stations[n]) for n in names]
            flat = [ca.SX(x) for pose in poses for x in pose]
            flat += [ca.SX(r) for n in names for r in cm.stations[n]] + [ca.SX(cm.energy)]
            flat = ca.substitute(flat, [cm.q, cm.p], [q[iq:iq + chain.nq], p[ip:ip + size]])
            mount = mech.mounts[cname]
            top, top_st = self.frames[mount], self.stations[mount]
            k = 2 * len(names)
            for j, n in enumerate(names):
                world = compose3(top, (flat[2 * j], flat[2 * j + 1]))
                rots = [ca.mtimes(top[0], r) for r in flat[k:k + counts[j]]]
                k += counts[j]
                key = cname if n == "base" else n
                (self.frames if n in cm.frames else self.points)[key] = world
                self.stations[key] = top_st + rots
            energy = energy + flat[-1]
            jp, jq = ip + 6, iq
            for e, prox in zip(chain.elements, mech.proximal_frames()[
                    len(bodies):len(bodies) + len(chain.elements)]):
                pe, qe = p[jp:jp + e.n_parameters], q[jq:jq + e.nq]
                # what the element reads of p, its chain's (a split flexure's arc lengths too)
                self.inputs[e.name] = ca.substitute(
                    cm.inputs[e.name], ca.vertcat(cm.q, cm.p),
                    ca.vertcat(q[iq:iq + chain.nq], p[ip:ip + size]))
                bodies.append((e, self.frames[prox], pe))
                along[e.name] = (e, prox, qe, pe)
                length = _element_lengths(e, pe)
                if length is not None:
                    lengths.append(length)
                jp, jq = jp + e.n_parameters, jq + e.nq
            ip, iq = ip + size, iq + chain.nq
        for name, pt in mech.points.items():
            if name in mech.own_points:
                continue
            self.place_point(name, pt, p[ip:ip + pt.n_parameters], along)
            ip += pt.n_parameters
        self.points = {n: self.points[n] for n in mech.point_names}
        for s in mech.springs.values():
            energy = energy + s.energy(self.points[s.a], self.points[s.b], p[ip:ip + 2])
            ip += 2
        self._finish(energy, bodies, lengths)
        self._constraints(mech, p, ip)

    def wrench_on_point(self, con, pa, pb, pc, nu):
        """The wrench on point a: (d r / d (p_a, phi_a))^T nu, phi_a a small world turn."""
        ra, xa = pa
        sx, phi = ca.SX.sym("xa", 3), ca.SX.sym("phi", 3)
        turned = ca.mtimes(ca.DM.eye(3) + hat(phi), ra)
        rows = ca.vertcat(*con.residual((turned, sx), pb, pc))
        jac = ca.jacobian(rows, ca.vertcat(sx, phi))
        w = ca.mtimes(jac.T, nu)
        return ca.substitute(w, ca.vertcat(sx, phi), ca.vertcat(xa, ca.DM.zeros(3)))
