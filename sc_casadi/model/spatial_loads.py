r"""Conservative loads on spatial chains and their potentials.

The total potential of a loaded spatial chain is

.. math::

    V(q) = U(q) - \sum_i f_i\cdot p_i(q) - \sum_j |M_j|\,\varphi_j(q)
           + \sum_t T_t\,\ell_t(q) - g\cdot\sum_b m_b c_b(q):

world-fixed forces (:class:`SpatialForce`), moments (:class:`SpatialMoment`), tendons of
constant tension through 3-D routes (:class:`SpatialTendon`) and gravity on the links'
masses and the flexures' self weight (:class:`SpatialGravity`).

**The moment.** In 3-D a moment of fixed world direction does no work that is a function of
the configuration (finite rotations do not commute; Argyris), so it has no potential. The
moment here is the conservative one defined by its potential: a moment ``M`` acts about the
fixed world axis :math:`n = M/|M|` with

.. math::

    V_M = -|M|\,\varphi_n(q),

:math:`\varphi_n` the angle the loaded body has turned about :math:`n` since rest (every
element at its rest, a pin at its rest angle, where a solve starts:
``SpatialModel.rest_q``): the angle, in the plane normal
to :math:`n`, of a body-fixed direction :math:`b` that is
:math:`a \perp n` at rest (:math:`a` the body's rest axis least aligned with :math:`n`,
projected: the body's, not the world's, so a mechanism turned as a whole, its loads with it,
has the turned answer), unwound along the chain (the sum of its small turns from station
to station of every Magnus step and element), so it counts whole turns as the planar angle does. Its
generalised force is that of the world moment

.. math::

    M_{eff} = |M|\Bigl(n - \frac{(b\cdot n)\, b_\perp}{|b_\perp|^2}\Bigr),

whose component about :math:`n` is always :math:`|M|`; it is the fixed world moment
:math:`M` exactly while :math:`b` stays normal to :math:`n`, i.e. for every rotation about
:math:`n` (a planar chain's moment, the roll-up of a strip into circles, the helix of an
isotropic rod), and differs from it by the second term where the body tilts its direction
:math:`b` out of that plane. (It needs :math:`b_\perp \neq 0`: the body direction ``b``
never turned onto the axis.) Its load stiffness is its own, not a dead moment's (which has
none that is symmetric): an equilibrium shared with a dead moment can differ in stability
(an isotropic rod's helix under it is stable at :math:`|M| L / EI = 1.5`, not at 1.9).

Examples
--------
>>> from sc_casadi.model.spatial_loads import SpatialForce, SpatialMoment
>>> [SpatialForce("tip", (0.0, 0.0, 1.0)).kind, SpatialMoment("beam", (0.0, 0.0, 1.0)).size]
['force', 3]
"""

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import LoadError
from .checks import check_components, check_finite
from .spatial_derivatives import has_product

__all__ = ["SpatialForce", "SpatialMoment", "SpatialTendon", "SpatialGravity",
           "SPATIAL_LOAD_TYPES", "turn_angle"]


def _triple(value, what):
    return check_components(value, 3, what, f"{what}: value needs three components [x, y, z]",
                            LoadError)


def _known_point(name, chain, what):
    if name not in chain.points:
        raise LoadError(f"{what} {name!r}: no such point; points are "
                        f"{', '.join(chain.point_names) or '(none)'}")


@dataclass(frozen=True)
class SpatialForce:
    """A force ``value = (fx, fy, fz)`` fixed in world axes at the named point:
    potential :math:`-f\\cdot p`."""

    at: str
    value: tuple

    kind = "force"
    size = 3

    def __post_init__(self):
        object.__setattr__(self, "value", _triple(self.value, f"force at {self.at!r}"))

    @property
    def points_used(self):
        return (self.at,)

    def check(self, chain):
        _known_point(self.at, chain, "force at")

    def values(self):
        return np.array(self.value)

    def with_values(self, v):
        return dataclasses.replace(self, value=tuple(float(x) for x in v))

    def structure(self):
        return ("spatial_force", self.at)

    def potential(self, model, v):
        return -ca.dot(v[0:3], model.points[self.at][1])

    def point_forces(self, model, v):
        r"""``[(point, F)]`` with :meth:`potential` :math:`= -\sum F\cdot p`, for the
        Hessian by the chain rule through the point's product of exponentials
        (:func:`~sc_casadi.model.spatial_derivatives.force_work_derivatives`); None where
        ``casadi.hessian`` is the cheaper (no flexure's steps on the point's path)."""
        return [(self.at, -v[0:3])] if has_product(model, self.at) else None


def turn_angle(rotations, a_body, n):
    r"""The unwound angle about the world axis ``n`` of the body direction ``a_body``
    carried by the rotations ``rotations`` (station to station): :math:`\sum_k
    \mathrm{atan2}((b_k\times b_{k+1})\cdot n,\
    b_k\cdot b_{k+1} - (b_k\cdot n)(b_{k+1}\cdot n))`."""
    total, prev = 0, None
    for rot in rotations:
        b = ca.mtimes(rot, a_body)
        if prev is not None:
            cross = ca.dot(ca.cross(prev, b), n)
            dot = ca.dot(prev, b) - ca.dot(prev, n) * ca.dot(b, n)
            total = total + ca.atan2(cross, dot)
        prev = b
    return total


@dataclass(frozen=True)
class SpatialMoment:
    """A conservative moment ``value = (mx, my, mz)`` (world axes) on the body after
    ``frame`` (a frame or a point): magnitude :math:`|M|` about the fixed axis
    :math:`M/|M|`, potential :math:`-|M|\\varphi_n` (see the module docstring)."""

    frame: str
    value: tuple

    kind = "moment"
    size = 3
    # the unwound angle of its potential (an export replaces it by a loop over the stations)
    turn_angle = staticmethod(turn_angle)

    def __post_init__(self):
        object.__setattr__(self, "value", _triple(self.value, f"moment on {self.frame!r}"))

    @property
    def points_used(self):
        return (self.frame,)

    def check(self, chain):
        if self.frame == "base":
            raise LoadError("a moment on 'base' acts on the fixed ground and moves nothing; "
                            "name the element whose body it loads")
        if self.frame not in chain.frame_names and self.frame not in chain.points:
            raise LoadError(f"moment on {self.frame!r}: no such frame or point; frames are "
                            f"{', '.join(chain.frame_names)}")

    def values(self):
        return np.array(self.value)

    def with_values(self, v):
        return dataclasses.replace(self, value=tuple(float(x) for x in v))

    def structure(self):
        return ("spatial_moment", self.frame)

    def potential(self, model, v):
        m = v[0:3]
        size2 = ca.dot(m, m)
        mag = ca.sqrt(ca.if_else(size2 > 0, size2, 1.0))
        n = ca.if_else(size2 > 0, m / mag, ca.DM([0.0, 0.0, 1.0]))
        # b at rest: the body's rest axis least aligned with n, made normal to it (constant
        # in q). The body's axes, not the world's, so that the potential (and the moment's
        # load stiffness) turns with the mechanism: a scenario turned as a whole has the
        # turned answer.
        nb = ca.mtimes(model.rest_rotation(self.frame).T, n)  # n in the body's rest axes
        ax, ay, az = ca.fabs(nb[0]), ca.fabs(nb[1]), ca.fabs(nb[2])
        e = ca.if_else(ca.logic_and(ax <= ay, ax <= az), ca.DM([1.0, 0.0, 0.0]),
                       ca.if_else(ay <= az, ca.DM([0.0, 1.0, 0.0]), ca.DM([0.0, 0.0, 1.0])))
        a_body = e - ca.dot(e, nb) * nb
        a_body = a_body / ca.norm_2(a_body)
        phi = self.turn_angle(model.stations[self.frame], a_body, n)
        return -ca.if_else(size2 > 0, mag, 0.0) * phi


@dataclass(frozen=True)
class SpatialTendon:
    """A tendon of constant ``tension`` running straight through the named ``route``
    points in 3-D: potential :math:`T \\ell(q)`."""

    tension: float
    route: tuple

    kind = "tendon"
    size = 1

    def __post_init__(self):
        object.__setattr__(self, "route", tuple(self.route))
        object.__setattr__(self, "tension",
                           check_finite(self.tension, "tendon tension", LoadError))
        if len(self.route) < 2:
            raise LoadError(f"tendon route {list(self.route)} needs at least two points")
        for a, b in zip(self.route, self.route[1:]):
            if a == b:
                raise LoadError(f"tendon route repeats point {a!r} back to back; remove one")

    @property
    def points_used(self):
        return tuple(self.route)

    def check(self, chain):
        for name in self.route:
            _known_point(name, chain, "tendon route point")
        _, points, _ = chain.model().evaluate(chain.rest(), chain.parameters())
        tol = 1e-12 * chain.characteristic_length()
        for a, b in zip(self.route, self.route[1:]):
            if np.abs(points[a].position - points[b].position).sum() <= tol:
                raise LoadError(f"tendon route points {a!r} and {b!r} coincide in the "
                                "unloaded mechanism; move one of the guides")

    def values(self):
        return np.array([self.tension])

    def with_values(self, v):
        return dataclasses.replace(self, tension=float(v[0]))

    def structure(self):
        return ("spatial_tendon", self.route)

    def length(self, model):
        total = 0
        for a, b in zip(self.route, self.route[1:]):
            d = model.points[b][1] - model.points[a][1]
            total = total + ca.sqrt(ca.dot(d, d) + 1e-300)
        return total

    def potential(self, model, v):
        return v[0] * self.length(model)


@dataclass(frozen=True)
class SpatialGravity:
    """Uniform gravity ``g = (gx, gy, gz)`` on the links' masses and the flexures' self
    weight (``mass_per_length``, distributed along the strip): potential
    :math:`-g\\cdot(\\sum_b m_b c_b + \\sum_f \\rho_f\\int_0^{L_f} r_f(s)\\,ds)`."""

    g: tuple

    kind = "gravity"
    size = 3
    points_used = ()

    def __post_init__(self):
        object.__setattr__(self, "g", _triple(self.g, "gravity g"))

    def check(self, chain):
        if not any(getattr(e, "mass", 0.0) > 0 for e in chain.elements):
            raise LoadError("gravity acts on no mass: give links a mass or flexures a "
                            "mass_per_length")

    def values(self):
        return np.array(self.g)

    def with_values(self, v):
        return dataclasses.replace(self, g=tuple(float(x) for x in v))

    def structure(self):
        return ("spatial_gravity",)

    def potential(self, model, v):
        return -ca.dot(v[0:3], model.first_moment)


SPATIAL_LOAD_TYPES = (SpatialForce, SpatialMoment, SpatialTendon, SpatialGravity)
