r"""Conservative loads and their potential.

The total potential of a loaded chain is

.. math::

    V(q) = U(q) - \sum_i f_i \cdot p_i(q) - \sum_j M_j\, \theta_j(q) + \sum_t T_t\, \ell_t(q)
           - g \cdot \sum_b m_b\, c_b(q),

with world-fixed forces :math:`f_i` at points :math:`p_i` (:class:`Force`), moments
:math:`M_j` on the body that starts at frame :math:`j` (:class:`Moment`), and tendons of
constant tension :math:`T_t` whose length :math:`\ell_t` runs straight between route points
(:class:`Tendon`), and gravity :math:`g` on every mass :math:`m_b` with centre
:math:`c_b` (:class:`Gravity`: link masses, flexure self weight). Load values enter the
compiled problem as parameters, scaled together by a
load factor :math:`\lambda`.

Examples
--------
>>> from sc_casadi import Force, Moment, Tendon
>>> loads = [Force("tip", (0.0, -1.0)), Moment("beam", 0.5), Tendon(10.0, ("a", "b", "c"))]
>>> [load.kind for load in loads]
['force', 'moment', 'tendon']
"""

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import LoadError
from .checks import check_finite, check_pair, point_or_frame
from .spatial_derivatives import force_work_derivatives

__all__ = [
    "Force",
    "Moment",
    "Tendon",
    "Gravity",
    "load_structure",
    "load_values",
    "load_derivatives",
    "load_potential",
    "with_values",
    "free_pin_moments",
]


@dataclass(frozen=True)
class Force:
    """A force ``value = (fx, fy)`` fixed in the world frame, applied at the named point."""

    at: str
    value: tuple

    kind = "force"

    @property
    def points_used(self):
        """The named points it acts at."""
        return (self.at,)
    size = 2

    def __post_init__(self):
        object.__setattr__(self, "value", check_pair(
            self.value, f"force at {self.at!r}",
            f"force at {self.at!r}: value needs two components [fx, fy]", LoadError))

    def check(self, chain):
        if self.at not in chain.points:
            raise LoadError(
                f"force at {self.at!r}: no such point; points are "
                f"{', '.join(chain.point_names) or '(none)'}"
            )

    def values(self):
        return np.array(self.value)

    def with_values(self, v):
        """The same force with the value ``v``."""
        return dataclasses.replace(self, value=tuple(float(x) for x in v))

    def structure(self):
        return ("force", self.at)

    def potential(self, model, v):
        px, py, _ = model.points[self.at]
        return -(v[0] * px + v[1] * py)


@dataclass(frozen=True)
class Moment:
    """A moment ``value`` (counter-clockwise positive) on the body that starts at ``frame``.

    ``frame`` may also name a point: the moment then acts where the point is, which for a
    point along a flexure (``Point(..., s=...)``) is the strip's section there (its work is
    ``M`` times the section's angle). A name that is both a point and a frame is refused
    (:class:`~sc_casadi.errors.ModelError`, when the load is checked against the chain):
    rename the point.
    """

    frame: str
    value: float

    kind = "moment"

    @property
    def points_used(self):
        """The named point it acts at (none when ``frame`` names a frame)."""
        return (self.frame,)
    size = 1

    def __post_init__(self):
        object.__setattr__(
            self, "value", check_finite(self.value, f"moment on {self.frame!r}", LoadError)
        )

    def check(self, chain):
        if self.frame == "base":
            raise LoadError("a moment on 'base' acts on the fixed ground and moves nothing; "
                            "name the element whose body it loads (the body after that frame)")
        where = point_or_frame(self.frame, chain.points, chain.frame_names,
                               f"moment on {self.frame!r}")
        if where is None:
            raise LoadError(
                f"moment on {self.frame!r}: no such frame or point; frames are "
                f"{', '.join(chain.frame_names)}"
            )

    def values(self):
        return np.array([self.value])

    def with_values(self, v):
        """The same moment with the value ``v[0]``."""
        return dataclasses.replace(self, value=float(v[0]))

    def structure(self):
        return ("moment", self.frame)

    def potential(self, model, v):
        where = point_or_frame(self.frame, model.points, model.frames,
                               f"moment on {self.frame!r}")
        pose = (model.points if where == "point" else model.frames)[self.frame]
        return -v[0] * pose[2]


@dataclass(frozen=True)
class Tendon:
    """A tendon of constant ``tension`` running straight through the named ``route`` points."""

    tension: float
    route: tuple

    kind = "tendon"

    @property
    def points_used(self):
        return tuple(self.route)
    size = 1

    def __post_init__(self):
        object.__setattr__(self, "route", tuple(self.route))
        object.__setattr__(
            self, "tension", check_finite(self.tension, "tendon tension", LoadError)
        )
        if len(self.route) < 2:
            raise LoadError(
                f"tendon route {list(self.route)} needs at least two points (where it is "
                "anchored and where it is tied)"
            )
        for a, b in zip(self.route, self.route[1:]):
            if a == b:
                raise LoadError(f"tendon route repeats point {a!r} back to back; remove one")

    def check(self, chain):
        for name in self.route:
            if name not in chain.points:
                raise LoadError(
                    f"tendon route point {name!r}: no such point; points are "
                    f"{', '.join(chain.point_names) or '(none)'}"
                )
        # A segment of zero length has no direction: its pull (and stiffness) is undefined.
        _, points, _ = chain.model().evaluate(chain.rest(), chain.parameters())
        tol = 1e-12 * chain.characteristic_length()
        for a, b in zip(self.route, self.route[1:]):
            if abs(points[a].x - points[b].x) + abs(points[a].y - points[b].y) <= tol:
                raise LoadError(f"tendon route points {a!r} and {b!r} coincide in the "
                                "unloaded mechanism, so that segment has no direction; move "
                                "one of the guides")

    def values(self):
        return np.array([self.tension])

    def with_values(self, v):
        """The same tendon with the tension ``v[0]``."""
        return dataclasses.replace(self, tension=float(v[0]))

    def structure(self):
        return ("tendon", self.route)

    def length(self, model):
        """Routed length as a CasADi expression."""
        total = 0
        for a, b in zip(self.route, self.route[1:]):
            pa, pb = model.points[a], model.points[b]
            # sqrt(d.d + tiny) keeps the derivative defined if two guides ever coincide.
            total = total + ca.sqrt((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2 + 1e-300)
        return total

    def potential(self, model, v):
        return v[0] * self.length(model)


@dataclass(frozen=True)
class Gravity:
    """A uniform gravity field ``g = (gx, gy)`` (acceleration, world frame) on every mass:
    links with ``mass``, flexures with ``mass_per_length`` (self weight by quadrature)."""

    g: tuple

    kind = "gravity"
    points_used = ()
    size = 2

    def __post_init__(self):
        object.__setattr__(self, "g", check_pair(
            self.g, "gravity g", "gravity g needs two components [gx, gy]", LoadError))

    def check(self, chain):
        masses = [getattr(e, "mass", 0.0) + getattr(e, "mass_per_length", 0.0)
                  for e in chain.elements]
        if not any(m > 0 for m in masses):
            raise LoadError("gravity acts on no mass: give links a mass (and com) or "
                            "flexures a mass_per_length")

    def values(self):
        return np.array(self.g)

    def with_values(self, v):
        """The same field with the acceleration ``v``."""
        return dataclasses.replace(self, g=tuple(float(x) for x in v))

    def structure(self):
        return ("gravity",)

    def potential(self, model, v):
        sx, sy = model.first_moment
        return -(v[0] * sx + v[1] * sy)


LOAD_TYPES = (Force, Moment, Tendon, Gravity)


def load_structure(loads):
    """Hashable key of a load list (kinds and attachments, not values)."""
    return tuple(load.structure() for load in loads)


def load_values(loads):
    """Stacked numeric load values."""
    parts = [load.values() for load in loads]
    if len(parts) == 1:  # values() made it: what concatenate would copy (a solve's one load)
        return parts[0]
    return np.concatenate(parts) if parts else np.zeros(0)


def load_potential(loads, model, v):
    """Potential of ``loads`` on ``model`` with stacked symbolic values ``v``."""
    total, i = 0, 0
    for load in loads:
        total = total + load.potential(model, v[i:i + load.size])
        i += load.size
    return total


def load_derivatives(loads, model, v):
    """``(potential, Hessian, gradient)`` in ``model.q`` of :func:`load_potential`'s sum,
    the derivatives taken of that very ``potential`` (one graph for all three). The loads
    that are point forces on a spatial flexure's Magnus product (their
    ``point_forces(model, v)``, not None) may take the chain rule through the steps, all in
    one pass (:func:`~sc_casadi.model.spatial_derivatives.force_work_derivatives`), the
    others ``casadi.hessian`` of their sum, the gradient reverse mode; beside other loads
    that reach the same steps (a moment's angle, a tendon, self weight) that split can cost
    more than one ``casadi.hessian`` of the whole, so the one of fewer SX instructions is
    taken. The one place a load's derivatives are picked."""
    q = model.q
    forces, rest, others, total, i = [], 0, False, 0, 0
    for load in loads:
        part = v[i:i + load.size]
        potential = load.potential(model, part)
        total = total + potential
        pairs = getattr(load, "point_forces", None)
        pairs = pairs and pairs(model, part)
        if pairs is None:
            rest, others = rest + potential, True
        else:
            forces += pairs
        i += load.size
    if not forces:
        return (total, *ca.hessian(total, q))
    split = (force_work_derivatives(model, forces)[1] + ca.hessian(ca.SX(rest), q)[0],
             ca.gradient(total, q))
    if not others:  # forces alone: nothing else reaches the steps
        return (total, *split)
    whole = ca.hessian(total, q)
    return (total, *min(whole, split, key=_instructions))


def _instructions(exprs):
    """The SX instructions a Function of ``exprs`` evaluates."""
    return ca.Function("count", ca.symvar(ca.veccat(*exprs)), list(exprs)).n_instructions()


def with_values(loads, values):
    """The same loads with new stacked values (the inverse of :func:`load_values`)."""
    out, i = [], 0
    for load in loads:
        out.append(load.with_values(values[i:i + load.size]))
        i += load.size
    return out


def check_loads(loads, chain):
    """Raise :class:`LoadError` if a load is not a load of the chain's kind (planar or
    spatial: ``chain.load_types``) or names a missing point or frame."""
    types = getattr(chain, "load_types", LOAD_TYPES)
    for i, load in enumerate(loads):
        if not isinstance(load, types):
            raise LoadError(f"load {i} is a {type(load).__name__}; use "
                            f"{', '.join(t.__name__ for t in types)}")
        load.check(chain)


def free_pin_moments(assembly, loads, contacts=()):
    """``[(pin name, net moment, moment indices)]``: the free pins (no spring) of a planar
    ``assembly`` beyond which only moments act, ``moment indices`` the places of those
    moments in ``loads``, their sum ``net moment`` not zero. Such a mechanism has no
    equilibrium at any load factor but 0: the pin's angle enters the total potential only
    through the moments' ``-M angle`` (turning the bodies beyond the pin rigidly changes
    nothing else), so its derivative is the constant ``-net``, which no configuration zeroes
    -- the moment turns the pin round without end.

    A pin is left out where that argument does not hold: where a force, a tendon, a spring
    or a constraint uses a point beyond it, a gravity load meets a mass beyond it, or one of
    ``contacts`` (strip contacts, ``{name: StripContact}``) names an element or a surface's
    frame beyond it. A spatial assembly has none listed (its pin's axis turns with the
    bodies before it, so the moment's share about it changes).

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Link, Pin, Point
    >>> chain = Chain([Flexure("f", 0.1, 1.0), Pin("p"), Link("l", 0.05)],
    ...               points={"tip": Point("l", (0.0, 0.0))})
    >>> free_pin_moments(chain, [Moment("l", 0.01)])
    [('p', 0.01, (0,))]
    >>> free_pin_moments(chain, [Moment("l", 0.01), Force("tip", (0.0, 1.0))])  # F balances
    []
    """
    if getattr(assembly, "space", "planar") != "planar":
        return []
    loads = tuple(loads)
    points = dict(assembly.points)
    joins = [item for group in ("springs", "constraints")
             for item in dict(getattr(assembly, group, {}) or {}).values()]
    out = []
    for _, _, chain in assembly.subchains():
        for k, pin in enumerate(chain.elements):
            if pin.kind != "pin" or pin.stiffness > 0:
                continue
            beyond = _frames_beyond(assembly, chain.elements[k:])
            beyond |= {n for n, pt in points.items() if pt.frame in beyond}
            elements = [e for e in assembly.elements if e.name in beyond]
            if _held_beyond(beyond, elements, loads, joins, contacts):
                continue
            moments = tuple(i for i, load in enumerate(loads)
                            if load.kind == "moment" and load.frame in beyond)
            net = sum(float(loads[i].value) for i in moments)
            scale = sum(abs(float(loads[i].value)) for i in moments)
            if moments and abs(net) > 1e-12 * scale:
                out.append((pin.name, net, moments))
    return out


def _frames_beyond(assembly, elements):
    """The frames of ``elements`` (a pin and what follows it in its chain) and of every
    chain mounted, at any depth, on one of them."""
    beyond = {e.name for e in elements}
    for frame, mount, chain in assembly.subchains():  # parents first
        if frame is not None and mount in beyond:
            beyond |= {frame} | {e.name for e in chain.elements}
    return beyond


def _held_beyond(beyond, elements, loads, joins, contacts):
    """Whether anything but a moment acts on the frames ``beyond`` a pin (their
    ``elements``): a load's point, gravity on a mass, a spring's or constraint's point or
    surface, a strip contact."""
    if any(load.kind != "moment" and set(load.points_used) & beyond for load in loads):
        return True
    if any(load.kind == "gravity" for load in loads) and any(
            getattr(e, "mass", 0.0) + getattr(e, "mass_per_length", 0.0) > 0
            for e in elements):
        return True
    for item in joins:
        surface = getattr(item, "surface", None)
        if (set(getattr(item, "points_used", ())) & beyond
                or getattr(surface, "frame", None) in beyond):
            return True
    return any(c.flexure in beyond or c.surface.frame in beyond
               for c in dict(contacts or {}).values())
