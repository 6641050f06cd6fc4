r"""Serial chains of flexures, links and pins in SE(2), with named frames and points.

Each element maps its proximal frame to the frame at its far end (named after the element);
the pose of frame :math:`j` is the product of the transforms before it,

.. math::

    T_j(q) = T_{base}\, T_1(q_1)\, T_2(q_2) \cdots T_j(q_j),

kept as ``(x, y, angle)`` triples: composing :math:`(x_1, y_1, a_1)` with
:math:`(x_2, y_2, a_2)` gives :math:`(x_1 + x_2\cos a_1 - y_2 \sin a_1,\;
y_1 + x_2 \sin a_1 + y_2\cos a_1,\; a_1 + a_2)`. A :class:`Point` sits at fixed local
coordinates of one frame. The symbolic graph is built once per chain *structure*
(element kinds and sizes, names, point frames): lengths, stiffnesses, the base pose and
point coordinates are CasADi parameters, so changing a number rebuilds nothing.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Link, Point
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0), Link("pad", length=0.1)],
...               points={"tip": Point("pad", (0.0, 0.0))})
>>> chain.frame_names, chain.joint_names, chain.nq
(('base', 'beam', 'pad'), ('beam',), 3)
"""

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ..cache import cached
from ..errors import ModelError
from .checks import check_components, check_finite, check_name
from .flexure import SPLIT_TOL, Flexure, is_smooth_curvature
from .links import Link, Pin
from .protocols import Element
from .se2 import Pose
from .symbolic import SymbolicModel

__all__ = ["Point", "PointBase", "Chain", "SerialChain", "Assembly", "ELEMENT_TYPES",
           "check_points_along", "check_size", "derived", "forget_derived", "MAX_ELEMENTS",
           "SPLIT_TOL", "split_layout", "with_splits", "frame_bodies"]

# The most elements a mechanism may have (measured, 2-core machine: a chain of 20,000
# flexures builds and solves in about 2 minutes and 4 GB with the sparse formulation; 5,000
# in 1 minute and 1.1 GB; memory grows linearly with the count).
MAX_ELEMENTS = 20000


def check_size(count, what):
    """Refuse more than ``MAX_ELEMENTS`` elements, with the limit and the fix."""
    if count > MAX_ELEMENTS:
        raise ModelError(
            f"{what} has {count} elements; at most {MAX_ELEMENTS} are supported (a chain that "
            f"long takes minutes and gigabytes to build and solve): model it with fewer, longer "
            f"flexures (each flexure's curvature series, n, follows large deflections)")


# Where derived() keeps an instance's answers (in its __dict__, beside the fields).
DERIVED = "_derived"


def derived(method):
    """A method (no arguments) of an immutable description whose answer is computed once
    per instance: a solve reads a chain's parameters, rest and structure on every call, and
    they cannot change. An array answer comes back as a copy (the caller may change its own),
    a dict as a new dict.

    Kept in the instance's ``__dict__`` as :func:`functools.cached_property` does (so a frozen
    dataclass keeps it); :func:`forget_derived` drops them while ``__post_init__`` still
    changes a field.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure
    >>> chain = Chain([Flexure("beam", length=1.0, EI=2.0, n=3)])
    >>> p = chain.parameters()      # computed once, handed out as a copy
    >>> p[:] = 0.0                  # changes this copy only
    >>> chain.parameters()[3:5].tolist()
    [1.0, 2.0]
    """
    name = method.__name__

    @functools.wraps(method)
    def inner(self):
        memo = self.__dict__.get(DERIVED)
        if memo is None:
            memo = self.__dict__[DERIVED] = {}
        try:
            value = memo[name]
        except KeyError:
            value = memo[name] = method(self)
        if isinstance(value, np.ndarray):
            return value.copy()
        return dict(value) if isinstance(value, dict) else value

    return inner


def forget_derived(description):
    """Drop what :func:`derived` kept of ``description`` (for its own ``__post_init__``, which
    may read derived numbers before it sets its last field)."""
    description.__dict__.pop(DERIVED, None)


class PointBase:
    """What a named point is, planar (:class:`Point`) or spatial
    (:class:`~sc_casadi.model.spatial.SpatialPoint`), both dataclasses with the fields
    ``frame``, ``at`` (``dims`` coordinates, ``needs`` in the error) and ``s``: its checks,
    its structure and its parameters, ``at`` and then ``s`` for a point along a flexure."""

    dims = 2
    needs = "two coordinates [x, y]"
    #: Whether the point splits the flexure it sits along (a load acts there); a solver's
    #: own check station (contact along a strip) does not.
    divides = True

    def __post_init__(self):
        where = f"point on frame {self.frame!r}"
        object.__setattr__(self, "at", check_components(
            self.at, self.dims, f"{where}: at", f"{where}: 'at' needs {self.needs}"))
        if self.s is not None:
            value = check_finite(self.s, f"{where}: s")
            if value < 0.0:
                raise ModelError(f"{where}: s (arc length from the flexure's base) must be "
                                 f">= 0, got {value!r}")
            object.__setattr__(self, "s", value)

    def structure(self):
        """What shapes the graph: the frame, and whether the point sits along a flexure."""
        return (self.frame,) if self.s is None else (self.frame, "along")

    def parameters(self):
        """``at``, then ``s`` for a point along a flexure."""
        return np.array(self.at if self.s is None else (*self.at, self.s), dtype=float)

    @property
    def n_parameters(self):
        return self.dims if self.s is None else self.dims + 1


@dataclass(frozen=True)
class Point(PointBase):
    """A point at local coordinates ``at = (x, y)`` of the frame named ``frame``.

    With ``s`` (a length, ``0 <= s <= L``) ``frame`` names a flexure and the point sits at arc
    length ``s`` from the flexure's base, ``at`` in the section frame there (x along the
    tangent, y across it): a load, a tendon guide or a spring anchor anywhere along the strip,
    at its exact pose (:meth:`Flexure.pose_at`). Strictly inside a smooth-curvature flexure it
    splits the strip there (:func:`split_layout`: each stretch its own series, so a load at
    the point converges as one at a tip does); its ``s`` is the split's arc length, an entry
    of the parameter vector. Without ``s`` it is fixed in the frame at the element's far end.
    """

    frame: str
    at: tuple = (0.0, 0.0)
    s: float | None = None


def check_points_along(points, elements):
    """A point with ``s`` must sit on a flexure, within its length (a ModelError if not)."""
    by_name = {e.name: e for e in elements}
    for pname, pt in points.items():
        if pt.s is None:
            continue
        e = by_name.get(pt.frame)
        if e is None or not hasattr(e, "pose_at"):
            what = "the base frame" if e is None else f"a {e.kind}"
            raise ModelError(f"point {pname!r} has s (an arc length), so its frame must be a "
                             f"flexure; {pt.frame!r} is {what}: drop s to fix the point in "
                             "that frame, or name a flexure", subject=("point", pname, "s"))
        if pt.s > e.length * (1 + 1e-12):
            raise ModelError(f"point {pname!r}: s = {pt.s!r} is beyond the length "
                             f"{e.length!r} of flexure {pt.frame!r}; use 0 <= s <= L",
                             subject=("point", pname, "s"))



def split_layout(points, elements):
    """Where the points along smooth-curvature flexures split them.

    Every point with ``s`` strictly inside a smooth flexure (more than ``SPLIT_TOL`` of its
    length from an end) splits the strip there; points at the same arc length (to
    ``SPLIT_TOL``) share one split, led by the first of them in ``points``. Returns
    ``(leaders, stretch)``: ``{flexure name: (point names leading its splits, by s)}`` and
    ``{point name: the stretch of its flexure that holds it}`` (a split point starts the
    stretch after it, at its own pose exactly).
    """
    smooth = {e.name: e for e in elements if is_smooth_curvature(e)}
    on = {}  # flexure name -> its points along it, in points order
    for pname, pt in points.items():
        if pt.s is not None and pt.frame in smooth and pt.divides:
            on.setdefault(pt.frame, []).append((pt.s, pname))
    leaders, stretch = {}, {}
    for name, e in smooth.items():
        tol = SPLIT_TOL * e.length
        along = sorted(on.get(name, ()), key=lambda t: t[0])
        lead = []
        for s, pname in along:
            if tol < s < e.length - tol and not any(abs(s - points[o].s) <= tol
                                                   for o in lead):
                lead.append(pname)
        lead.sort(key=lambda o: points[o].s)
        leaders[name] = tuple(lead)
        cuts = [points[o].s for o in lead]
        for s, pname in along:
            stretch[pname] = sum(1 for c in cuts if c <= s + tol)
    return leaders, stretch


def with_splits(elements, points):
    """``elements`` with every smooth flexure split at the points along it
    (:func:`split_layout`): a flexure's ``splits`` are always those of the points, whatever
    it brought."""
    leaders, _ = split_layout(points, elements)
    cuts = {name: tuple(points[o].s for o in lead) for name, lead in leaders.items()}
    return tuple(replace(e, splits=cuts[e.name]) if e.name in cuts and e.splits != cuts[e.name]
                 else e for e in elements)


def frame_bodies(chains):
    """``({frame name: its body}, {element name: its proximal frame})`` of ``chains``
    (an assembly's :meth:`~Assembly.subchains`, or the chains of one being built), each
    ``(its base frame, or None for the ground's, the frame it is mounted on, its
    elements)``, parents first. A body is named by the frame of the nearest joint (an
    element with coordinates: a flexure, a pin) at or before the frame, ``"base"`` for the
    ground: links carry no coordinates, so a link's end frame is on the body before it.

    >>> from sc_casadi import Flexure, Link
    >>> of, _ = frame_bodies([(None, "base", [Link("l0", 0.1), Flexure("f", 0.1, 1.0),
    ...                                       Link("l1", 0.1)])])
    >>> of
    {'base': 'base', 'l0': 'base', 'f': 'f', 'l1': 'f'}
    """
    of, proximal = {"base": "base"}, {}
    for frame, mount, elements in chains:
        prox = "base"
        if frame is not None:
            of[frame] = of.get(mount, mount)
            prox = frame
        for e in elements:
            proximal[e.name] = prox
            of[e.name] = e.name if e.nq > 0 else of.get(prox, prox)
            prox = e.name
    return of, proximal


ELEMENT_TYPES = (Flexure, Link, Pin)


class Assembly:
    """Names and stacked coordinates shared by :class:`Chain` and
    :class:`~sc_casadi.model.mechanism.Mechanism` (both have ``elements`` and ``points``).

    ``serial`` says whether it is one serial chain (the sparse formulation and the batch
    kernel take only those); a chain has no ``springs`` and no ``constraints``.
    """

    serial = True
    springs = MappingProxyType({})
    constraints = MappingProxyType({})

    @property
    def point_names(self):
        return tuple(self.points)

    @property
    @derived
    def joints(self):
        """The elements that carry generalized coordinates."""
        return tuple(e for e in self.elements if e.nq > 0)

    @property
    @derived
    def free_pins(self):
        """The names of the pins without a spring (an angle no elastic element holds)."""
        return tuple(e.name for e in self.joints if e.kind == "pin" and e.stiffness == 0.0)

    @property
    @derived
    def joint_names(self):
        return tuple(e.name for e in self.joints)

    @property
    @derived
    def nq(self):
        return sum(e.nq for e in self.elements)

    def element(self, name):
        for e in self.elements:
            if e.name == name:
                return e
        names = ", ".join(self.frame_names[1:])
        raise ModelError(f"no element named {name!r}; elements are {names}")

    @derived
    def slices(self):
        """``{joint name: slice}`` into the stacked coordinate vector."""
        out, start = {}, 0
        for e in self.joints:
            out[e.name] = slice(start, start + e.nq)
            start += e.nq
        return out

    @derived
    def rest(self):
        """Stacked coordinates of the unloaded mechanism."""
        parts = [e.rest() for e in self.joints]
        return np.concatenate(parts) if parts else np.zeros(0)

    @property
    @derived
    def splits(self):
        """``(leaders, stretch)`` of :func:`split_layout`: the points that split each smooth
        flexure, and the stretch holding each point along one."""
        return split_layout(self.points, self.elements)

    def split_structure(self):
        """The split layout as part of the structure key (empty when nothing is split, so
        an unsplit assembly keeps its key)."""
        leaders, stretch = self.splits
        lead = tuple((f, names) for f, names in leaders.items() if names)
        if not lead:
            return ()
        return (("splits", lead, tuple(sorted(stretch.items()))),)

    def split(self, qvec):
        """Stacked vector to ``{joint name: array}``."""
        qvec = np.asarray(qvec, dtype=float).ravel()
        return {name: qvec[s].copy() for name, s in self.slices().items()}

    def padded(self, q, fine):
        """Coordinates ``q`` (``(nq,)`` or ``(cases, nq)``) of this assembly for ``fine``, the
        same assembly with more terms: each joint's (each stretch's of a split flexure)
        terms first, the new ones zero, so the refined model starts on the same shape (a
        discrete flexure with more segments: :meth:`~sc_casadi.model.flexure.Flexure.padded`)."""
        q = np.asarray(q, dtype=float)
        rows = np.atleast_2d(q)
        out = np.zeros((rows.shape[0], fine.nq))
        coarse = self.slices()
        for name, s in fine.slices().items():
            c = coarse[name]
            a, b = self.element(name), fine.element(name)
            parts = getattr(a, "stretches", 1)
            if parts > 1 and getattr(b, "stretches", 1) == parts:
                na, nb = (c.stop - c.start) // parts, (s.stop - s.start) // parts
                block = out[:, s].reshape(rows.shape[0], parts, nb)
                block[:, :, :min(na, nb)] = rows[:, c].reshape(rows.shape[0], parts, na)[
                    :, :, :min(na, nb)]
                out[:, s] = block.reshape(rows.shape[0], -1)
            elif getattr(a, "model", "") == "discrete":
                out[:, s] = b.padded(rows[:, c], a)
            else:
                size = min(c.stop - c.start, s.stop - s.start)
                out[:, s.start:s.start + size] = rows[:, c.start:c.start + size]
        return out if q.ndim > 1 else out[0]

    def stack(self, per_joint, default=None):
        """``{joint name: coordinates}`` to a vector; missing joints from ``default`` or rest."""
        q = self.rest() if default is None else np.array(default, dtype=float)
        slices = self.slices()
        for name, values in per_joint.items():
            if name not in slices:
                raise ModelError(
                    f"initial guess for {name!r}: no such joint; joints are "
                    f"{', '.join(slices) or '(none)'}"
                )
            values = np.atleast_1d(np.asarray(values, dtype=float))
            s = slices[name]
            e = self.element(name)
            split = getattr(e, "splits", ())
            if split and values.size == e.n:  # the user's terms: the whole strip's series
                if not np.all(np.isfinite(values)):
                    raise ModelError(f"initial guess for {name!r} must be finite")
                values = e.stretch_coordinates(values)
            if values.size != s.stop - s.start:
                also = (f" (or its {e.n} whole-strip terms: the flexure is split into "
                        f"{e.stretches} stretches of {e.n} terms at the points along it)"
                        if split else "")
                raise ModelError(
                    f"initial guess for {name!r} has {values.size} values; the joint has "
                    f"{s.stop - s.start} coordinates{also}"
                )
            if not np.all(np.isfinite(values)):
                raise ModelError(f"initial guess for {name!r} must be finite")
            q[s] = values
        return q

    @derived
    def stiffness_scale(self):
        """A characteristic stiffness (energy per rad^2) used to scale the solver's objective."""
        scale = sum(e.elastic_scale() for e in self.elements)
        return scale if scale > 0 else self.spare_stiffness()

    def spare_stiffness(self):
        """The scale of a structure without elastic elements."""
        return 1.0

    @derived
    def characteristic_length(self):
        """Sum of the element lengths (pins count zero); 1 if the chain has none."""
        total = sum(e.extent() for e in self.elements)
        return total if total > 0 else 1.0

    def model(self):
        """The compiled symbolic model of this structure (cached: one graph per shape)."""
        return cached("model", self.structure(), lambda: SymbolicModel(self))

    def subchains(self):
        """``(frame, mount, chain)`` per serial chain, parents first: the chain's base frame
        is ``frame`` placed on ``mount`` by the chain's base pose (``frame`` None: the chain
        starts at the ground ``"base"`` itself)."""
        raise NotImplementedError



class SerialChain(Assembly):
    """What a serial chain from a base pose is, planar (:class:`Chain`) or spatial
    (:class:`~sc_casadi.model.spatial.SpatialChain`), both dataclasses with the fields
    ``elements``, ``points`` and ``base``: the checks of its elements and points, its
    flexures split at the points along them (:func:`with_splits`), its frame names, structure
    key and parameters. A subclass names its ``element_types`` (``element_words`` in the
    error), its ``point_type``, the head of its structure key (``structure_head``) and its
    base's checks and parameters (:meth:`check_base`, :meth:`base_parameters`)."""

    element_types = ()
    element_words = ""
    point_type = None
    structure_head = ()

    def __post_init__(self):
        elements = tuple(self.elements)
        if not elements:
            raise ModelError("the chain has no elements; add at least one flexure, link or pin")
        check_size(len(elements), "the chain")
        seen = {"base"}
        for i, e in enumerate(elements):
            if not isinstance(e, self.element_types):
                raise ModelError(
                    f"chain element {i} is a {type(e).__name__}; use {self.element_words}"
                )
            check_name(e.name, f"chain element {i}: name")
            if e.name in seen:
                raise ModelError(
                    f"chain element {i}: the name {e.name!r} is used twice; frame names are unique"
                )
            seen.add(e.name)
        points = dict(self.points)
        for pname, pt in points.items():
            check_name(pname, "point name")
            if not isinstance(pt, self.point_type):
                raise ModelError(
                    f"point {pname!r} must be a {self.point_type.__name__}(frame, at)")
            if pt.frame not in seen:
                raise ModelError(
                    f"point {pname!r} is on frame {pt.frame!r}, which does not exist; "
                    f"frames are {', '.join(sorted(seen))}"
                )
        check_points_along(points, elements)
        self.check_base()
        object.__setattr__(self, "elements", with_splits(elements, points))
        object.__setattr__(self, "points", MappingProxyType(points))

    def check_base(self):
        """Refuse a base pose that is not one (a ModelError)."""
        raise NotImplementedError

    def base_parameters(self):
        """The base pose's entries of :meth:`parameters`."""
        raise NotImplementedError

    @property
    def frame_names(self):
        return ("base",) + tuple(e.name for e in self.elements)

    def proximal_frames(self):
        """The frame each element starts from, in element order."""
        return self.frame_names[:-1]

    # -- parameters and structure ---------------------------------------------------------
    @derived
    def structure(self):
        """Hashable key of everything that shapes the symbolic graph."""
        return self.structure_head + (
            tuple((e.name, e.structure()) for e in self.elements),
            tuple((name, pt.structure()) for name, pt in self.points.items()),
        ) + self.split_structure()

    @derived
    def parameters(self):
        """Numeric geometry/stiffness parameter vector: base pose, elements, points."""
        parts = [self.base_parameters()]
        parts += [e.parameters() for e in self.elements]
        parts += [pt.parameters() for pt in self.points.values()]
        return np.concatenate(parts)

    def subchains(self):
        return ((None, "base", self),)

    def with_elements(self, change):
        """The same chain with every element ``e`` replaced by ``change(e)`` (a refined
        flexure, another model): names, points and base unchanged."""
        return type(self)([change(e) for e in self.elements], points=self.points,
                          base=self.base)


@dataclass(frozen=True)
class Chain(SerialChain):
    """A serial chain from a base pose: the immutable description of a mechanism.

    Parameters
    ----------
    elements : sequence of Flexure, Link, Pin
        Base to tip. Each element's ``name`` names the frame at its far end.
    points : mapping of str to Point, optional
        Named points, each fixed in one frame (``"base"`` or an element name).
    base : Pose, optional
        Pose of the base frame in the world; default origin, along +x.
    """

    elements: tuple
    points: Mapping = field(default_factory=dict)
    base: Pose = Pose()

    element_types = Element
    element_words = "Flexure, Link or Pin"
    point_type = Point

    def check_base(self):
        if not isinstance(self.base, Pose):
            raise ModelError("base must be a Pose")
        for key in ("x", "y", "angle"):
            check_finite(getattr(self.base, key), f"base.{key}")

    def base_parameters(self):
        return np.array([self.base.x, self.base.y, self.base.angle])
