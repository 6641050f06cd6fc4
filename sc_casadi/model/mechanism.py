r"""Mechanisms beyond one serial chain: trees of chains, springs, closures and contacts.

A :class:`Mechanism` is a set of named :class:`~sc_casadi.model.assembly.Chain`\ s, each mounted on
a frame of another chain or on the fixed ground ``"base"`` (a palm with fingers), plus

* linear springs between points, :math:`U_s = \tfrac12 k (|p_a - p_b| - \ell_0)^2`
  (:class:`Spring`), part of the elastic energy;
* constraints (:mod:`sc_casadi.model.constraints`): loop closures between points (a parallel
  guiding stage, a four-bar, a clamped-pinned flexure) and contacts with rigid surfaces
  (a grasped object).

Frame names: ``"base"`` is the ground (at the mechanism's ``base`` pose, default the world
origin). A chain's own ``"base"`` frame
takes the chain's name; its pose is the mount frame's pose times the chain's ``base``
pose, so a finger's ``base`` places it on the palm. Element, chain and point names are
unique across the mechanism, so loads and constraints refer to them plainly. Everything
a :class:`Chain` offers (``nq``, ``split``, ``model``...) works the same, so every solver
takes a mechanism where it takes a chain.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Link, Point
>>> from sc_casadi import Mechanism
>>> palm = Chain([Link("palm", length=0.04)])
>>> finger = Chain([Flexure("index_flex", length=0.01, EI=1e-3)],
...                points={"index_tip": Point("index_flex")})
>>> hand = Mechanism({"palm_chain": palm, "index": finger}, mounts={"index": "palm"})
>>> hand.frame_names
('base', 'palm_chain', 'palm', 'index', 'index_flex')
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np

from ..errors import ModelError
from .assembly import (
    Assembly,
    Chain,
    Point,
    check_points_along,
    check_size,
    derived,
    forget_derived,
)
from .checks import check_name
from .constraints import SpringBase
from .protocols import Constraint
from .se2 import Pose

__all__ = ["Mechanism", "Spring", "PENETRATION_TOL"]

# A contact penetrated deeper than this fraction of the mechanism's length at rest is refused.
PENETRATION_TOL = 1e-9


@dataclass(frozen=True)
class Spring(SpringBase):
    r"""A linear spring of ``stiffness`` (force per length) between points ``a`` and ``b``.

    :math:`U = \tfrac12 k\,(|p_a - p_b| - \ell_0)^2`; ``rest_length`` :math:`\ell_0`
    defaults to the distance of the points in the unloaded mechanism.
    """

    def structure(self):
        return ("spring", self.a, self.b)

    def parameters(self):
        return np.array([self.stiffness, self.rest_length])

    def energy(self, pa, pb, p):
        d = ca.sqrt((pa[0] - pb[0]) ** 2 + (pa[1] - pb[1]) ** 2 + 1e-300)
        return 0.5 * p[0] * (d - p[1]) ** 2


def named_items(mapping, what, kinds, allowed):
    """A dict of the named items of ``mapping``, every name checked and every item one of
    ``kinds`` (``allowed`` names them in the error)."""
    out = dict(mapping or {})
    for name, item in out.items():
        check_name(name, f"{what} name")
        if not isinstance(item, kinds):
            raise ModelError(f"{what} {name!r} is a {type(item).__name__}; use {allowed}")
    return out


def mount_order(chains, mounts, owner, closure="a Closure constraint"):
    """Chain names with every parent before its children (a cycle is an error; ``closure``
    names what a closed loop is instead)."""
    order, placed = [], set()
    while len(order) < len(chains):
        ready = [c for c in chains if c not in placed
                 and owner[mounts.get(c, "base")] in placed | {None}]
        if not ready:
            stuck = [c for c in chains if c not in placed]
            raise ModelError(f"chains {', '.join(stuck)} are mounted on each other in a "
                             f"cycle; a closed loop is {closure}, not a mount")
        order.extend(ready)
        placed.update(ready)
    return order


def frame_owners(chains, mounts):
    """``{frame name: the chain it belongs to}`` (``"base"``: None) of a tree of named
    chains mounted by ``mounts``; a name used twice or a mount on no frame is an error."""
    for cname in mounts:
        if cname not in chains:
            raise ModelError(f"mount of {cname!r}: no such chain; chains are "
                             f"{', '.join(chains)}")
    owner = {"base": None}  # frame -> chain it belongs to
    for cname, chain in chains.items():
        if cname in owner:
            raise ModelError(f"chain {cname!r}: the name is already a frame; chain and "
                             "element names must be unique across the mechanism")
        owner[cname] = cname
        for e in chain.elements:
            if e.name in owner:
                raise ModelError(f"element {e.name!r} of chain {cname!r}: the name is "
                                 "already used; element names must be unique across the "
                                 "mechanism (they name frames)")
            owner[e.name] = cname
    for cname, frame in mounts.items():
        if frame not in owner:
            raise ModelError(f"chain {cname!r} is mounted on {frame!r}, which is not a "
                             f"frame; frames are {', '.join(owner)}")
    return owner


def add_point(points, pname, pt, where, kind):
    """Enter point ``pname`` (a ``kind``, defined ``where``) into ``points``, once."""
    check_name(pname, "point name")
    if pname in points:
        raise ModelError(f"point {pname!r} ({where}) is defined twice; point names "
                         "must be unique across the mechanism")
    if not isinstance(pt, kind):
        raise ModelError(f"point {pname!r} must be a {kind.__name__}(frame, at)")
    points[pname] = pt


def check_uses(points, owner, springs, constraints):
    """Every point a spring or constraint names exists, and every frame a contact's surface
    is fixed in."""
    for what, items in (("spring", springs), ("constraint", constraints)):
        for name, item in items.items():
            for pname in item.points_used:
                if pname not in points:
                    raise ModelError(f"{what} {name!r}: no point named {pname!r}; points "
                                     f"are {', '.join(points) or '(none)'}",
                                     subject=(what, name))
    for name, con in constraints.items():
        for frame in con.frames_used:
            if frame not in owner:
                raise ModelError(f"contact {name!r}: the surface is fixed in frame "
                                 f"{frame!r}, which does not exist; frames are "
                                 f"{', '.join(owner)}", subject=("constraint", name))


@dataclass(frozen=True)
class ChainTree:
    """The fields of a tree of named chains and what it offers the
    :class:`~sc_casadi.model.assembly.Assembly` interface, planar (:class:`Mechanism`) or
    spatial (:class:`~sc_casadi.model.spatial_mechanism.SpatialMechanism`, which document
    the fields)."""

    chains: Mapping
    mounts: Mapping = field(default_factory=dict)
    points: Mapping = field(default_factory=dict)
    springs: Mapping = field(default_factory=dict)
    constraints: Mapping = field(default_factory=dict)

    def _check_tree(self, base_kind, chain_kind, closure="a Closure constraint"):
        """The checked chains (a dict), mounts (a dict), frame owners and mount order of the
        description (``closure``: what :func:`mount_order` says a closed loop is)."""
        if not isinstance(self.base, base_kind):
            raise ModelError(f"base must be a {base_kind.__name__}")
        chains = named_items(self.chains, "chain", chain_kind, chain_kind.__name__)
        if not chains:
            raise ModelError("the mechanism has no chains; give at least one")
        check_size(sum(len(c.elements) for c in chains.values()), "the mechanism")
        mounts = dict(self.mounts or {})
        owner = frame_owners(chains, mounts)
        return chains, mounts, owner, mount_order(chains, mounts, owner, closure)

    def _store(self, chains, mounts, order, points, springs, constraints):
        """Freeze the checked parts into the description's fields, chains in mount order."""
        object.__setattr__(self, "chains", MappingProxyType({c: chains[c] for c in order}))
        object.__setattr__(self, "mounts", MappingProxyType(
            {c: mounts.get(c, "base") for c in order}))
        object.__setattr__(self, "points", MappingProxyType(points))
        object.__setattr__(self, "springs", MappingProxyType(springs))
        object.__setattr__(self, "constraints", MappingProxyType(constraints))

    def _check_contacts_open_at_rest(self):
        """A contact must start open or touching: one penetrated in the unloaded mechanism
        would be pushed out on an arbitrary side, with a spurious force."""
        contacts = [(n, c) for n, c in self.constraints.items() if not c.equality]
        if not contacts:
            return
        model = self.model()
        r = np.array(model.constraint_residual(self.rest(), self.parameters())).ravel()
        tol = PENETRATION_TOL * self.characteristic_length()
        i = 0
        for name, con in self.constraints.items():
            # A strip contact's stations start from a solved shape, not rest (its solver
            # checks them), and a link's contact has the strip contact's rule
            # (contact_along.start_problem, applied before it is expanded):
            # ``open_at_rest = False``.
            if not con.equality and getattr(con, "open_at_rest", True) and r[i] < -tol:
                raise ModelError(
                    f"contact {name!r}: point {con.points_used[0]!r} is {-r[i]:.6g} inside "
                    "the surface in the unloaded mechanism; a contact must start open or "
                    "touching: move the surface or the point by at least that much",
                    subject=("constraint", name))
            i += con.size

    # -- the Assembly interface -----------------------------------------------------------
    @property
    @derived
    def elements(self):
        return tuple(e for chain in self.chains.values() for e in chain.elements)

    @property
    def frame_names(self):
        names = ["base"]
        for cname, chain in self.chains.items():
            names += [cname] + [e.name for e in chain.elements]
        return tuple(names)

    def proximal_frames(self):
        out = []
        for cname, chain in self.chains.items():
            out += [cname] + [e.name for e in chain.elements[:-1]]
        return tuple(out)

    def subchains(self):
        return tuple((c, self.mounts[c], chain) for c, chain in self.chains.items())

    def spare_stiffness(self):
        # Springs alone (no flexure, no pin spring): their stiffness times length^2.
        springs = sum(s.stiffness for s in self.springs.values())
        return springs * self.characteristic_length() ** 2 if springs > 0 else 1.0

    @property
    def constraint_size(self):
        return sum(c.size for c in self.constraints.values())


@dataclass(frozen=True)
class Mechanism(ChainTree, Assembly):
    """A tree of chains with springs and constraints (immutable description).

    Parameters
    ----------
    chains : mapping of str to Chain
        Named chains; each chain's base frame takes its name.
    mounts : mapping of str to str, optional
        ``{chain name: frame name}``: the frame a chain's base pose is measured from.
        Chains not listed are mounted on the ground ``"base"``.
    points : mapping of str to Point, optional
        Further named points on any frame (ground anchors, stage corners...).
    springs : mapping of str to Spring, optional
    constraints : mapping of str to Closure or Contact, optional
    base : Pose, optional
        Pose of the ground frame ``"base"`` in the world (default the origin): chains and
        points on ``"base"`` are placed in it, as a :class:`Chain`'s are in its base.
    """

    base: Pose = Pose()

    serial = False

    def __post_init__(self):
        chains, mounts, owner, order = self._check_tree(Pose, Chain)
        points = {}
        for cname in order:
            for pname, pt in chains[cname].points.items():
                frame = cname if pt.frame == "base" else pt.frame
                add_point(points, pname, Point(frame, pt.at, pt.s), f"chain {cname!r}", Point)
        for pname, pt in dict(self.points or {}).items():
            if isinstance(pt, Point) and pt.frame not in owner:
                raise ModelError(f"point {pname!r} is on frame {pt.frame!r}, which does not "
                                 f"exist; frames are {', '.join(owner)}")
            add_point(points, pname, pt, "mechanism", Point)
        check_points_along(points, [e for c in chains.values() for e in c.elements])
        # A point of the mechanism along a chain's flexure splits it: it joins that chain's
        # points (parameters() and parameter_names() list it there), so the chain's
        # flexure carries the split (sc_casadi.model.assembly.split_layout).
        along = {}
        for pname, pt in dict(self.points or {}).items():
            if pt.s is not None:
                along.setdefault(owner[pt.frame], {})[pname] = pt
        for cname, extra in along.items():
            c = chains[cname]
            chains[cname] = Chain(c.elements, points={**c.points, **extra}, base=c.base)
        springs = named_items(self.springs, "spring", Spring, "Spring")
        constraints = named_items(self.constraints, "constraint", Constraint,
                                  "Closure or Contact")
        check_uses(points, owner, springs, constraints)
        self._store(chains, mounts, order, points, springs, constraints)
        if any(s.rest_length is None for s in springs.values()):
            # A spring without rest length is relaxed in the unloaded mechanism.
            _, pts, _ = self.model().evaluate(self.rest(), self.parameters())
            springs = {n: s if s.rest_length is not None else
                       Spring(s.a, s.b, s.stiffness,
                              math.hypot(pts[s.a].x - pts[s.b].x, pts[s.a].y - pts[s.b].y))
                       for n, s in springs.items()}
            object.__setattr__(self, "springs", MappingProxyType(springs))
            forget_derived(self)  # the parameters read above had no rest lengths
        self._check_contacts_open_at_rest()

    @derived
    def structure(self):
        return (
            "mechanism",
            tuple((c, self.mounts[c], chain.structure()[0]) for c, chain in self.chains.items()),
            tuple((name, pt.structure()) for name, pt in self.points.items()),
            tuple((name, s.structure()) for name, s in self.springs.items()),
            tuple((name, c.structure()) for name, c in self.constraints.items()),
        ) + self.split_structure()

    @derived
    def parameters(self):
        """Numeric parameters: the ground pose, per chain its base pose, elements and
        points, then the other points, springs and constraints."""
        parts, own = [np.array([self.base.x, self.base.y, self.base.angle])], set()
        for chain in self.chains.values():
            b = chain.base
            parts += [np.array([b.x, b.y, b.angle])] + [e.parameters() for e in chain.elements]
            parts += [pt.parameters() for pt in chain.points.values()]
            own.update(chain.points)
        parts += [pt.parameters() for n, pt in self.points.items() if n not in own]
        for s in self.springs.values():
            # No rest length only while __post_init__ measures it (points need none).
            rest = 0.0 if s.rest_length is None else s.rest_length
            parts.append(np.array([s.stiffness, rest], dtype=float))
        parts += [c.parameters() for c in self.constraints.values()]
        return np.concatenate(parts)

    def with_elements(self, change):
        """The same mechanism with every element ``e`` replaced by ``change(e)``."""
        own = {n for chain in self.chains.values() for n in chain.points}
        return Mechanism({c: chain.with_elements(change) for c, chain in self.chains.items()},
                         mounts=dict(self.mounts),
                         points={n: p for n, p in self.points.items() if n not in own},
                         springs=dict(self.springs), constraints=dict(self.constraints),
                         base=self.base)
