r"""Exact references for a strip in contact with rigid bodies: a mandrel, a flat stop, a corner.

Independent of the model (scipy shooting and root finding on the rod equations). A planar,
inextensible Euler-Bernoulli strip of length :math:`L` and bending stiffness :math:`EI` is
clamped at the origin along :math:`+x`. With the internal force :math:`n(s)` (the force the part
beyond :math:`s` exerts on the part before it: the sum of the external forces on
:math:`(s, L]`) and the moment :math:`m = EI\kappa`, the rod equations are

.. math::

    \varphi' = \kappa, \qquad EI\,\kappa' = n_x \sin\varphi - n_y \cos\varphi, \qquad
    n' = -f, \qquad (x', y') = (\cos\varphi, \sin\varphi),

with :math:`f` the distributed external force per length.

**Mandrel** (:func:`solve_mandrel`): a circle of radius :math:`R` about :math:`(0, -R)`, the
strip clamped tangent to it on top, a tip force :math:`F` pointing down, :math:`(0, -F)`.
While the free cantilever's root curvature :math:`F x(L)/EI` stays below the mandrel's
:math:`1/R` it does not touch (but at the clamp). Beyond, it lies on the arc over
:math:`[0, s^*]`, where :math:`\kappa = -1/R` is constant, so :math:`m' = 0`: the shear
vanishes and :math:`n = T t` along the arc. Frictionless contact (:math:`f` normal) gives
:math:`T' = 0`, and :math:`(Tt)' = T\kappa\,\nu` is balanced by the pressure

.. math::

    p = T / R \quad\text{(outward, along the whole contact)}, \qquad
    T = F \sin\theta^*, \quad \theta^* = s^*/R .

At :math:`s^*` the internal force jumps from :math:`n(s^{*+}) = (0, -F)` to :math:`T t^*`: the
mandrel's concentrated force :math:`P = F\cos\theta^*` along the outward normal
:math:`\nu^* = (\sin\theta^*, \cos\theta^*)`. Beyond :math:`s^*` the strip is a free elastica
leaving the arc with the arc's angle and curvature (the moment is continuous):
:math:`\varphi(s^*) = -\theta^*`, :math:`\kappa(s^*) = -1/R`, and :math:`s^*` solves the shooting
equation :math:`\kappa(L; s^*) = 0` (no tip moment). The contact resultant is
:math:`P\nu^* + T(1 - \cos\theta^*, \sin\theta^*) = (T, F)`, and the clamp carries
:math:`(-T, 0)` and the moment :math:`EI/R`. With :math:`EI\kappa'(s^{*+}) = F\cos\theta^*`,
contact needs :math:`\theta^* < 90^\circ`. The small-deflection limit is
:math:`s^* = L - EI/(FR)` with the whole force concentrated at :math:`s^*`.

**Flat stop** (:func:`solve_flat_stop`): a frictionless line through ``through`` with unit
normal ``normal`` (the free side :math:`\nu\cdot(r - r_0) \ge 0`) and a tip force: once the
tip reaches the line it rests on it, the free elastica carrying :math:`F + N\nu` with
:math:`N \ge 0` found from :math:`\nu\cdot(r(L) - r_0) = 0`.

**Corner** (:func:`solve_corner`): the strip pressed by a tip force onto a vertex :math:`v`
(a polygon's corner) at an interior arc length :math:`s_c`: a concentrated force
:math:`N\nu(s_c)` normal to the strip (frictionless), unknowns :math:`\kappa(0), s_c, N` and the
strip's angle there, from :math:`r(s_c) = v`, :math:`\kappa(L) = 0`.

Examples
--------
>>> from sc_casadi.reference.mandrel import solve_mandrel
>>> sol = solve_mandrel(force=2e-3, length=1.0, EI=1.0, radius=1000.0)  # small deflection
>>> round(sol.s_star, 4), round(sol.concentrated / 2e-3, 4)   # s* = L - EI/(F R) = 0.5
(0.5, 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.optimize

from ..errors import ScCasadiError

__all__ = ["ContactReferenceError", "MandrelSolution", "FlatStopSolution", "CornerSolution",
           "TouchSolution", "solve_circle_touch", "LinkTouchSolution", "solve_link_touch",
           "MandrelStopSolution", "solve_mandrel_with_stop", "MidWrapSolution",
           "solve_mid_wrap", "wrapped_position", "WrappedStrip", "MandrelLoadSolution",
           "solve_mandrel_with_load",
           "solve_mandrel", "solve_flat_stop", "solve_corner", "free_shape", "integrate_rod"]

RTOL, ATOL = 1e-12, 1e-13


class ContactReferenceError(ScCasadiError, ValueError):
    """The contact reference could not be solved (no bracket, no convergence, bad input)."""


def _rhs(force, EI):
    fx, fy = force

    def rhs(s, y):
        phi, kap = y[0], y[1]
        return [kap, (fx * math.sin(phi) - fy * math.cos(phi)) / EI, math.cos(phi), math.sin(phi)]
    return rhs


def _integrate(y0, s0, s1, force, EI, dense=False):
    """Integrate the free rod ``[phi, kappa, x, y]`` from ``s0`` to ``s1`` under the constant
    internal force ``force``."""
    if s1 <= s0:
        return (np.asarray(y0, dtype=float), None) if dense else np.asarray(y0, dtype=float)
    sol = scipy.integrate.solve_ivp(_rhs(force, EI), (s0, s1), y0, method="DOP853",
                                    rtol=RTOL, atol=ATOL, dense_output=dense)
    if not sol.success:
        raise ContactReferenceError(f"integration failed: {sol.message}")
    end = sol.y[:, -1]
    return (end, sol.sol) if dense else end


def integrate_rod(y0, s0, s1, force, EI, dense=False):
    """The free rod's state ``[phi, kappa, x, y]`` carried from ``s0`` to ``s1`` under the
    constant internal ``force`` (the module's rod equations, DOP853 at rtol 1e-12): the end
    state, and with ``dense`` also the state as a function of arc length.

    >>> end = integrate_rod([0.0, 0.0, 0.0, 0.0], 0.0, 1.0, (0.0, 0.0), 1.0)
    >>> [round(float(v), 12) for v in end]
    [0.0, 0.0, 1.0, 0.0]
    """
    return _integrate(y0, s0, s1, force, EI, dense)


def wrapped_position(s, radius, s_star, shape):
    r"""``(x, y)`` (an ``(n, 2)`` array) at arc lengths ``s`` of a strip clamped at the top
    of a circle of ``radius`` (centre :math:`(0, -R)`), lying on it up to ``s_star`` and free
    beyond: :math:`(R\sin(s/R),\ R\cos(s/R) - R)` on the arc, rows 2-3 of ``shape(s)``
    (the free elastica's dense solution) past it.

    Examples
    --------
    >>> wrapped_position([0.0, math.pi / 2], 1.0, 2.0, None).round(12).tolist()
    [[0.0, 0.0], [1.0, -1.0]]
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    out = np.empty((s.size, 2))
    r = radius
    on = s <= s_star
    th = s[on] / r
    out[on] = np.c_[r * np.sin(th), r * np.cos(th) - r]
    if np.any(~on):
        out[~on] = shape(s[~on])[2:4].T
    return out


def _root_polished(residual, guess, what, tol):
    """``scipy.optimize.root`` of ``residual`` by Levenberg-Marquardt from ``guess``,
    polished by Powell's hybrid method from there (Levenberg-Marquardt may stop early);
    a :class:`ContactReferenceError` naming ``what`` if the residual stays above ``tol``."""
    sol = scipy.optimize.root(residual, guess, method="lm",
                              options={"xtol": 1e-15, "ftol": 1e-15})
    sol = scipy.optimize.root(residual, sol.x, method="hybr", options={"xtol": 1e-15})
    worst = np.max(np.abs(residual(sol.x)))
    if worst > tol:
        raise ContactReferenceError(f"{what}: no convergence ({sol.message}, residual "
                                    f"{worst:.2g})")
    return sol


def free_shape(force, length=1.0, EI=1.0):
    """The free cantilever under a tip force of fixed direction: ``(kappa0, shape)``, with
    ``shape(s)`` the state ``[phi, kappa, x, y]`` (shooting on :math:`\\kappa(0)` for
    :math:`\\kappa(L) = 0`, from the linear guess, by Newton-secant)."""
    force = tuple(map(float, force))

    def miss(k0):
        return _integrate([0.0, k0, 0.0, 0.0], 0.0, length, force, EI)[1]

    guess = force[1] * length / EI
    k0 = scipy.optimize.newton(miss, guess, x1=guess * 1.01 + 1e-9, tol=1e-14, maxiter=200)
    end, shape = _integrate([0.0, k0, 0.0, 0.0], 0.0, length, force, EI, dense=True)
    if abs(end[1]) > 1e-9 / length:
        raise ContactReferenceError("free cantilever: the shooting did not converge")
    return float(k0), shape


class WrappedStrip:
    """What a strip wrapped on a circle from its clamp has, a :class:`MandrelSolution` or a
    :class:`~sc_casadi.reference.tendon_wrap.TendonWrapSolution`: its centre line, on the
    arc of ``radius`` up to ``s_star``, then the free elastica ``shape``."""

    def position(self, s):
        """``(x, y)`` of the strip at arc lengths ``s`` (on the arc, then the free elastica)."""
        return wrapped_position(s, self.radius, self.s_star, self.shape)


@dataclass(frozen=True)
class MandrelSolution(WrappedStrip):
    """The strip on a circular mandrel (see the module docstring).

    Attributes
    ----------
    s_star : float
        Where the strip leaves the mandrel (0: no contact).
    wrap_angle : float
        :math:`\\theta^* = s^*/R`, rad.
    tip : tuple
        ``(x, y, angle)`` of the tip.
    tension : float
        :math:`T`, the constant axial force along the contact.
    pressure : float
        :math:`p = T/R`, force per length pushing the strip outward along ``[0, s_star]``.
    concentrated : float
        :math:`P = F\\cos\\theta^*`, the mandrel's force at ``s_star`` (outward normal).
    concentrated_force : tuple
        ``P nu*`` as a vector.
    resultant : tuple
        Total force of the mandrel on the strip, :math:`(T, F)`.
    clearance : float
        Smallest distance of the free part from the mandrel minus the radius (>= 0).
    """

    force: float
    length: float
    EI: float
    radius: float
    s_star: float
    wrap_angle: float
    tip: tuple
    tension: float
    pressure: float
    concentrated: float
    concentrated_force: tuple
    resultant: tuple
    clearance: float
    shape: object


def solve_mandrel(force, length=1.0, EI=1.0, radius=1.0):
    """The strip clamped tangent to a circular mandrel under a downward tip force ``force``.

    Returns
    -------
    MandrelSolution
    """
    f, L, R = float(force), float(length), float(radius)
    if not (f >= 0 and L > 0 and EI > 0 and R > 0):
        raise ContactReferenceError("force >= 0, length, EI and radius > 0")
    load = (0.0, -f)
    # The free cantilever touches only at the clamp while its root curvature, the tip force
    # times the tip's lever x(L) over EI, stays below the mandrel's (F L <= EI/R at small
    # deflection).
    def free():
        _, shape = free_shape(load, L, EI)
        end = shape(L)
        clearance = _clearance(shape, 0.0, L, R)
        return MandrelSolution(f, L, EI, R, 0.0, 0.0, (end[2], end[3], end[0]), 0.0, 0.0,
                               0.0, (0.0, 0.0), (0.0, 0.0), clearance, shape)

    if f * L <= EI / R:
        return free()

    def start(s):
        th = s / R
        return [-th, -1.0 / R, R * math.sin(th), R * math.cos(th) - R]

    def miss(s):
        return _integrate(start(s), s, L, load, EI)[1]

    # kappa(L; s*) is negative at the top (the arc to the tip, or 90 degrees of wrap) and
    # may change sign more than once below (a free part long against sqrt(EI/F) swings
    # round): the separation point is the largest root, scanned down from the top, where
    # the free part's curvature rises from -1/R to 0 without leaving the mandrel.
    top = min(L, 0.5 * math.pi * R * (1 - 1e-12))
    grid = np.linspace(top, 1e-14 * L, 401)
    values = [miss(s) for s in grid[:2]]
    k = 1
    while values[-1] < 0:
        k += 1
        if k == grid.size:  # kappa(L) < 0 even leaving at the clamp: no contact
            return free()
        values.append(miss(grid[k]))
    s_star = scipy.optimize.brentq(miss, grid[k], grid[k - 1], xtol=1e-15 * L, rtol=1e-15,
                                   maxiter=500)
    end, shape = _integrate(start(s_star), s_star, L, load, EI, dense=True)
    th = s_star / R
    tension = f * math.sin(th)
    p_c = f * math.cos(th)
    nu = (math.sin(th), math.cos(th))
    resultant = (p_c * nu[0] + tension * (1 - math.cos(th)), p_c * nu[1] + tension * math.sin(th))
    if shape is None:  # lies on the mandrel to its tip
        def shape(s, th0=th):
            s = np.atleast_1d(s)
            t = s / R
            return np.vstack([-t, -np.ones_like(t) / R, R * np.sin(t), R * np.cos(t) - R])
    clearance = _clearance(shape, s_star, L, R) if s_star < L else 0.0
    return MandrelSolution(f, L, EI, R, s_star, th, (end[2], end[3], end[0]), tension,
                           tension / R, p_c, (p_c * nu[0], p_c * nu[1]), resultant, clearance,
                           shape)


def _clearance(shape, s0, s1, R):
    s = np.linspace(s0, s1, 2001)
    y = shape(s)
    d = np.hypot(y[2], y[3] + R) - R
    return float(np.min(d[1:] if s0 > 0 else d))


@dataclass(frozen=True)
class FlatStopSolution:
    """A tip-loaded strip on a frictionless line: ``active``, the normal force ``normal_force``
    (>= 0) on the tip, the ``tip`` pose, the smallest ``clearance`` of the strip from the line
    over the rest of its length, the arc length where it touches (``s``: L, the tip)."""

    active: bool
    normal_force: float
    contact_force: tuple
    tip: tuple
    clearance: float
    s: float
    shape: object


def solve_flat_stop(force, through, normal, length=1.0, EI=1.0):
    """A cantilever under a tip ``force`` (a vector) against the line through ``through``
    with unit ``normal`` (the free side): the tip rests on it once the free strip would
    cross it."""
    force = np.asarray(force, dtype=float)
    p0 = np.asarray(through, dtype=float)
    nvec = np.asarray(normal, dtype=float)
    nvec = nvec / np.linalg.norm(nvec)

    def gap_of(shape, s):
        y = shape(s)
        return nvec[0] * (y[2] - p0[0]) + nvec[1] * (y[3] - p0[1])

    _, shape = free_shape(force, length, EI)
    s = np.linspace(0.0, length, 4001)
    g = gap_of(shape, s)
    if g.min() >= 0:
        end = shape(length)
        return FlatStopSolution(False, 0.0, (0.0, 0.0), (end[2], end[3], end[0]),
                                float(g.min()), math.nan, shape)

    def miss(n_force):
        _, sh = free_shape(force + n_force * nvec, length, EI)
        return float(gap_of(sh, length))

    hi = np.linalg.norm(force) + 1e-12
    while miss(hi) < 0:
        hi *= 2
        if hi > 1e6 * (np.linalg.norm(force) + 1):
            raise ContactReferenceError("flat stop: no bracket for the normal force")
    n_force = scipy.optimize.brentq(miss, 0.0, hi, xtol=1e-15, rtol=1e-15)
    _, shape = free_shape(force + n_force * nvec, length, EI)
    end = shape(length)
    clearance = float(np.min(gap_of(shape, s)[:-1]))
    return FlatStopSolution(True, float(n_force), tuple(n_force * nvec),
                            (end[2], end[3], end[0]), clearance, float(length), shape)


def _pressed(x, normal, force, length, EI):
    """A cantilever under a tip ``force`` pressed at arc length ``sc`` by ``n_force`` along
    ``normal(angle)`` of the strip's angle there, ``x = (k0, sc, n_force, angle)``: its state
    at ``sc`` and at the tip, and the normal."""
    k0, sc, n_force, phic = x
    nu = normal(phic)
    inner = force + n_force * nu
    mid = _integrate([0.0, k0, 0.0, 0.0], 0.0, sc, tuple(inner), EI)
    end = _integrate(mid, sc, length, tuple(force), EI)
    return mid, end, nu


def _propped(a, y, fy, length, EI):
    """Linear beam theory for a cantilever under a tip force ``fy`` propped to the
    deflection ``y`` at ``x = a``: the prop's force, the clamp's curvature and the angle at
    the prop (a first guess for the exact touch)."""
    push = (y - fy * a**2 * (3 * length - a) / (6 * EI)) * 3 * EI / a**3
    return (push, (fy * length + push * a) / EI,
            (fy * (length * a - a**2 / 2) + push * a**2 / 2) / EI)


@dataclass(frozen=True)
class CornerSolution:
    """A tip-loaded strip pressed on a vertex at interior arc length ``s``: the normal force
    ``normal_force`` (>= 0) along the strip's normal ``contact_force``, the ``tip`` pose."""

    s: float
    normal_force: float
    contact_force: tuple
    tip: tuple
    base_curvature: float
    angle_at_contact: float


def solve_corner(force, vertex, length=1.0, EI=1.0, side=-1, guess=None):
    """A cantilever under a tip ``force`` touching ``vertex`` with its interior.

    ``side`` is the side of the strip the body lies on (-1: to the strip's right, i.e. below
    a strip running along +x); the vertex pushes along the normal away from it.
    """
    force = np.asarray(force, dtype=float)
    v = np.asarray(vertex, dtype=float)

    def pieces(x):
        return _pressed(x, lambda phic: -side * np.array([-math.sin(phic), math.cos(phic)]),
                        force, length, EI)

    def residual(x):
        mid, end, _ = pieces(x)
        return [mid[0] - x[3], (mid[2] - v[0]) / length, (mid[3] - v[1]) / length,
                end[1] * length]

    if guess is None:
        # linear beam theory: the tip force's lateral part fy and the prop's N at x = a
        push, k0, phic = _propped(v[0], v[1], force[1], length, EI)
        guess = [k0, v[0], -side * push, phic]
    sol = scipy.optimize.root(residual, guess, method="lm",
                              options={"xtol": 1e-15, "ftol": 1e-15})
    if np.max(np.abs(residual(sol.x))) > 1e-10:
        raise ContactReferenceError(f"corner: no convergence ({sol.message})")
    mid, end, nu = pieces(sol.x)
    k0, sc, n_force, phic = sol.x
    if n_force < 0:
        raise ContactReferenceError("corner: the vertex would pull; the strip does not touch it")
    return CornerSolution(float(sc), float(n_force), tuple(n_force * nu),
                          (end[2], end[3], end[0]), float(k0), float(phic))


@dataclass(frozen=True)
class TouchSolution:
    """A tip-loaded strip touching a disc tangentially at one interior section ``s``: the
    disc's push ``normal_force`` (>= 0) along its outward normal, ``contact_force`` the
    vector, the ``tip`` pose."""

    s: float
    normal_force: float
    contact_force: tuple
    tip: tuple
    base_curvature: float


def solve_circle_touch(force, center, radius, length=1.0, EI=1.0, guess=None):
    """A cantilever under a tip ``force`` touching the disc of ``radius`` about ``center``
    at one interior section ``s``, tangent to it there (its curvature there below the
    disc's): unknowns :math:`\\kappa(0), s, N` and the strip's angle at ``s``, from
    :math:`|r(s) - c| = R`, :math:`(r(s) - c) \\times \\nu(s) = 0`, :math:`\\kappa(L) = 0`, the
    disc's force :math:`N (r(s) - c)/R`."""
    force = np.asarray(force, dtype=float)
    c = np.asarray(center, dtype=float)

    def normal(phic):
        # the outward normal at the touching section, from its angle (tangent to the disc)
        nu = np.array([math.sin(phic), -math.cos(phic)])
        if nu @ (np.array([0.0, 0.0]) - c) < 0:  # the clamp lies on the disc's outer side
            nu = -nu
        return nu

    def pieces(x):
        return _pressed(x, normal, force, length, EI)

    def residual(x):
        mid, end, nu = pieces(x)
        r = mid[2:4] - c
        # on the circle, and along its normal there (a cross product: linear in the angle)
        return [mid[0] - x[3], (np.hypot(*r) - radius) / length,
                (r[0] * nu[1] - r[1] * nu[0]) / length, end[1] * length]

    if guess is None:
        top = c + radius * np.array([0.0, 1.0])
        push, k0, phic = _propped(top[0], top[1], force[1], length, EI)
        guess = [k0, top[0], push, phic]
    sol = _root_polished(residual, guess, "circle touch", 1e-12)
    mid, end, nu = pieces(sol.x)
    k0, sc, n_force, _ = sol.x
    if n_force < 0:
        raise ContactReferenceError("circle touch: the disc would pull")
    return TouchSolution(float(sc), float(n_force), tuple(n_force * nu),
                         (end[2], end[3], end[0]), float(k0))


@dataclass(frozen=True)
class LinkTouchSolution:
    """A strip with a rigid link at its tip, loaded at the link's end, touching a body with
    the link: where along the link (``s`` from the link's start), the body's push
    ``contact_force`` on the link, the link's end ``tip`` pose and the strip's
    ``base_curvature``."""

    s: float
    normal_force: float
    contact_force: tuple
    tip: tuple
    base_curvature: float


def solve_link_touch(force, link_length, touch, length=1.0, EI=1.0, guess=None):
    r"""A cantilever strip (clamped at the origin along :math:`+x`) carrying a rigid link of
    ``link_length`` straight on at its tip, a ``force`` at the link's end, the link touching a
    body (frictionless):

    * ``("end", through, normal)``: the link's end rests on the line through ``through`` with
      the unit ``normal`` (its free side), pushed along ``normal``;
    * ``("side", center, radius[, away])``: the link's side rests on a disc (``radius`` 0: a
      polygon's vertex), tangent to it, pushed along the link's normal at the touching point
      :math:`s = (c - a)\cdot e`, the normal on the side of the vector ``away`` (default:
      the side of the link's start from the centre, which a vertex on the link leaves
      undecided).

    The strip is a free elastica under the constant internal force :math:`F + N
u`; its tip
    carries the moment of those forces about it through the link, so
    :math:`EI\kappa(L) = (r_F - r_L)	imes F + (r_N - r_L)	imes N
u`. Unknowns
    :math:`\kappa(0)`, :math:`N` and the strip's tip pose (which places the link and its
    normal), from that, the tip pose reached, and the contact's geometry (the end on the
    line; the disc's centre at ``radius`` from the link's line), by Powell's hybrid method;
    ``guess`` starts it: ``[kappa(0), N, tip angle, tip x, tip y]`` of the strip.
    """
    force = np.asarray(force, dtype=float)
    kind = touch[0]

    def pieces(x):
        # phi, (xl, yl): the strip's tip pose, which sets the link and its normal
        k0, n_force, phi, xl, yl = x
        e = np.array([math.cos(phi), math.sin(phi)])
        side = _link_normal(touch, e, np.array([xl, yl]))
        end = _integrate([0.0, k0, 0.0, 0.0], 0.0, length, tuple(force + n_force * side), EI)
        return end, e, side

    def residual(x):
        end, e, nu = pieces(x)
        rl = end[2:4]
        tip = rl + link_length * e
        if kind == "end":
            at = tip
            geo = np.dot(np.asarray(touch[2], float), tip - np.asarray(touch[1], float))
        else:
            c = np.asarray(touch[1], dtype=float)
            at = rl + ((c - rl) @ e) * e
            geo = float(nu @ (rl - c)) - touch[2]  # the line's distance from c, along nu
        m = _cross(tip - rl, force) + _cross(at - rl, x[1] * nu)
        return [(EI * end[1] - m) / (EI / length), geo / length, end[0] - x[2],
                (end[2] - x[3]) / length, (end[3] - x[4]) / length]

    if guess is None:
        guess = [0.0, 0.0, 0.0, length, 0.0]
    sol = _root_polished(residual, guess, "link touch", 1e-11)
    end, e, nu = pieces(sol.x)
    k0, n_force = sol.x[:2]
    if n_force < 0:
        raise ContactReferenceError("link touch: the body would pull")
    rl = end[2:4]
    s = link_length if kind == "end" else float((np.asarray(touch[1], float) - rl) @ e)
    tip = rl + link_length * e
    return LinkTouchSolution(s, float(n_force), tuple(n_force * nu),
                             (float(tip[0]), float(tip[1]), float(end[0])), float(k0))


def _cross(a, b):
    return float(a[0] * b[1] - a[1] * b[0])


def _link_normal(touch, e, start):
    """The direction the body pushes the link: the line's normal, or the link's normal away
    from the disc's centre."""
    if touch[0] == "end":
        n = np.asarray(touch[2], dtype=float)
        return n / np.linalg.norm(n)
    left = np.array([-e[1], e[0]])
    away = np.asarray(touch[3], dtype=float) if len(touch) > 3 else \
        start - np.asarray(touch[1], dtype=float)
    return left if left @ away > 0 else -left


@dataclass(frozen=True)
class MandrelStopSolution:
    """The strip on a mandrel with its tip on a flat stop: ``s_star`` where it leaves the
    mandrel, the stop's push ``stop_force`` on the tip, the mandrel's resultant
    ``mandrel_force``, the axial ``tension`` along the wrap, the ``tip`` pose."""

    s_star: float
    stop_force: tuple
    mandrel_force: tuple
    tension: float
    tip: tuple


def solve_mandrel_with_stop(force, through, normal, radius, length=1.0, EI=1.0, guess=None):
    r"""The strip of :func:`solve_mandrel` (clamped tangent on top of a mandrel of ``radius``
    about :math:`(0, -R)`) under a tip ``force`` (a vector), its tip resting on the line
    through ``through`` with unit ``normal`` (the free side): on the arc to :math:`s^*`, free
    beyond under :math:`F + N
u`. Unknowns :math:`s^*` and :math:`N \ge 0` from
    :math:`\kappa(L) = 0` and the tip on the line (Powell's hybrid method from ``guess``,
    ``[s*, N]``). The mandrel's resultant is :math:`(T, 0) - F - N
u`, :math:`T` the axial
    force along the wrap (the strip beyond the clamp in balance)."""
    force = np.asarray(force, dtype=float)
    nvec = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    p0 = np.asarray(through, dtype=float)
    R = float(radius)

    def end_of(x):
        s_star, n_force = x
        th = s_star / R
        y0 = [-th, -1.0 / R, R * math.sin(th), R * math.cos(th) - R]
        return _integrate(y0, s_star, length, tuple(force + n_force * nvec), EI)

    def residual(x):
        end = end_of(x)
        return [end[1] * length, float(nvec @ (end[2:4] - p0)) / length]

    sol = scipy.optimize.root(residual, guess if guess is not None else [0.5 * length, 0.0],
                              method="hybr", options={"xtol": 1e-15})
    if np.max(np.abs(residual(sol.x))) > 1e-11:
        raise ContactReferenceError(f"mandrel with a stop: no convergence ({sol.message})")
    s_star, n_force = sol.x
    if n_force < 0 or not 0 < s_star < length:
        raise ContactReferenceError("mandrel with a stop: the stop would pull, or no wrap")
    end = end_of(sol.x)
    th = s_star / R
    inner = force + n_force * nvec
    tension = float(inner @ np.array([math.cos(th), -math.sin(th)]))
    mandrel = np.array([tension, 0.0]) - inner
    return MandrelStopSolution(float(s_star), tuple(n_force * nvec), tuple(mandrel), tension,
                               (float(end[2]), float(end[3]), float(end[0])))


@dataclass(frozen=True)
class MidWrapSolution:
    """A cantilever wrapped over a cylinder along an interior region ``[a, b]`` (free on
    both sides of it): the concentrated pushes where it lands (``landing_force``, at ``a``)
    and leaves (``leaving_force``, at ``b``), the axial ``tension`` and the ``pressure``
    along the wrap, the cylinder's ``resultant``, the ``tip`` pose."""

    a: float
    b: float
    landing_force: tuple
    leaving_force: tuple
    tension: float
    pressure: float
    resultant: tuple
    tip: tuple
    base_curvature: float


def solve_mid_wrap(force, center, radius, length=1.0, EI=1.0, guess=None):
    r"""A cantilever (clamped at the origin along :math:`+x`) under a tip ``force``, lying on
    the top of a cylinder of ``radius`` about ``center`` (below the strip) from :math:`a` to
    :math:`b` and free on :math:`[0, a)` and :math:`(b, L]`.

    On the circle at the angle :math:`	heta` from its top the strip is at
    :math:`c + R(\sin	heta, \cos	heta)`, heading :math:`-	heta`, curvature :math:`-1/R`:
    from :math:`lpha` (at :math:`a`) to :math:`eta = lpha + (b - a)/R`. Along the wrap
    the moment is constant, the internal force an axial :math:`T = F\cdot t(b)` (the tail
    beyond :math:`b` carries :math:`F`; the cylinder's push at :math:`b` is the normal part
    of the jump), the pressure :math:`T/R`. The head :math:`[0, a)` carries
    :math:`T t(a) + P_a
u(a)`, :math:`P_a` the push where it lands. Unknowns
    :math:`\kappa(0), P_a, lpha, a, eta`; equations: the head reaches the circle at
    :math:`lpha` with its heading and curvature (four), the tail has :math:`\kappa(L) = 0`
    (Powell's hybrid method from ``guess``, ``[kappa(0), P_a, alpha, a, beta]``)."""
    force = np.asarray(force, dtype=float)
    c = np.asarray(center, dtype=float)
    R = float(radius)

    def on_circle(th):
        return (c + R * np.array([math.sin(th), math.cos(th)]),
                np.array([math.cos(th), -math.sin(th)]), np.array([math.sin(th), math.cos(th)]))

    def parts(x):
        k0, p_a, alpha, a, beta = x
        b = a + R * (beta - alpha)
        rb, tb, _ = on_circle(beta)
        tail = _integrate([-beta, -1.0 / R, rb[0], rb[1]], b, length, tuple(force), EI)
        tension = float(force @ tb)
        _, ta, nua = on_circle(alpha)
        head = _integrate([0.0, k0, 0.0, 0.0], 0.0, a, tuple(tension * ta + p_a * nua), EI)
        return head, tail, tension, b

    def residual(x):
        head, tail, _, _ = parts(x)
        ra, _, _ = on_circle(x[2])
        return [(head[2] - ra[0]) / length, (head[3] - ra[1]) / length, head[0] + x[2],
                (head[1] + 1.0 / R) * length, tail[1] * length]

    sol = _root_polished(residual, guess, "mid wrap", 1e-11)
    k0, p_a, alpha, a, beta = sol.x
    head, tail, tension, b = parts(sol.x)
    if not 0 < a < b < length or p_a < 0 or tension < 0:
        raise ContactReferenceError("mid wrap: not a wrap (the region, a push or the tension "
                                    "has the wrong sign)")
    _, tb, nub = on_circle(beta)
    p_b = -float(force @ nub)
    _, ta, nua = on_circle(alpha)
    inner = tension * ta + p_a * nua
    resultant = inner - force  # the cylinder's total push: the head's force less the tip's
    return MidWrapSolution(float(a), float(b), tuple(p_a * nua), tuple(p_b * nub), tension,
                           tension / R, tuple(resultant),
                           (float(tail[2]), float(tail[3]), float(tail[0])), float(k0))


@dataclass(frozen=True)
class MandrelLoadSolution:
    r"""The strip on the mandrel of :func:`solve_mandrel` with a point force inside its
    length as well (:func:`solve_mandrel_with_load`).

    Attributes
    ----------
    case : str
        ``"pressed"`` (the force acts on the wrapped stretch and presses it on: the region
        is ``[0, at]`` and ``[at, s*]``, the tension jumping at the load, the mandrel's
        concentrated force under it) or ``"lifted"`` (the strip leaves the mandrel at
        ``s_star`` short of the load, free beyond).
    s_star : float
        Where the strip leaves the mandrel.
    regions : tuple
        ``(from_s, to_s)`` of each stretch on the mandrel (split at the load).
    tensions : tuple
        The axial force along each region stretch.
    concentrated : tuple
        ``(s, P)``: the mandrel's concentrated forces, along the outward normal there.
    resultant : tuple
        The mandrel's total force on the strip.
    tip : tuple
        ``(x, y, angle)`` of the tip.
    clearance : float
        Smallest gap of the free part from the mandrel (>= 0).
    """

    case: str
    radius: float
    s_star: float
    regions: tuple
    tensions: tuple
    concentrated: tuple
    resultant: tuple
    tip: tuple
    clearance: float
    shape: object

    def position(self, s):
        """``(x, y)`` at arc lengths ``s``: on the arc to ``s_star``, the free rod beyond."""
        return wrapped_position(s, self.radius, self.s_star, self.shape)


def _arc_pressure(tension, s0, s1, R):
    """The resultant of the pressure ``tension / R`` (outward) over the arc ``[s0, s1]``."""
    return np.array([math.cos(s0 / R) - math.cos(s1 / R), math.sin(s1 / R) - math.sin(s0 / R)]
                    ) * tension


def solve_mandrel_with_load(force, load, at, length=1.0, EI=1.0, radius=1.0):
    r"""The strip of :func:`solve_mandrel` (tip force ``(0, -force)``) with a point force
    ``load`` = :math:`G` (world components) at arc length ``at`` as well.

    On the mandrel the shear vanishes and the tension is constant between concentrated
    forces; at the load the internal force jumps by :math:`G` plus the mandrel's
    concentrated force :math:`P\nu`, so with :math:`t, \nu` the tangent and outward
    normal there

    .. math::

        T_1 = T_2 + G\cdot t, \qquad P = -G\cdot\nu ,

    **pressed**: where the plain wrap (:func:`solve_mandrel`) reaches past ``at`` and
    :math:`P \ge 0`, :math:`T_1 \ge 0`, the part beyond the load is the plain answer
    (:math:`s^*`, :math:`T_2 = F\sin\theta^*`). **lifted**: else the strip leaves at
    :math:`s^* <` ``at``: the free rod from the arc's state at :math:`s^*` carries
    :math:`(0, -F) + G` up to the load and :math:`(0, -F)` beyond; :math:`s^*` is the
    largest root of :math:`\kappa(L; s^*) = 0` (shooting, brentq), and the mandrel presses
    with :math:`T_1/R` along the wrap, :math:`T_1 = n_1\cdot t^*`, and
    :math:`P = -n_1\cdot\nu^*` at :math:`s^*`. A free part that meets the mandrel again
    is not covered (:class:`ContactReferenceError`).

    Examples
    --------
    >>> sol = solve_mandrel_with_load(3.0, (0.0, -0.5), 0.2, radius=0.8)  # P = 0.5 cos(0.25)
    >>> sol.case, round(sol.s_star, 4), round(sol.concentrated[0][1], 4)
    ('pressed', 0.4227, 0.4845)
    """
    f, L, R, sp = float(force), float(length), float(radius), float(at)
    G = np.asarray(load, dtype=float)
    if not (f >= 0 and L > 0 and EI > 0 and R > 0 and 0 < sp < L and G.shape == (2,)):
        raise ContactReferenceError("force >= 0; length, EI, radius > 0; 0 < at < length; "
                                    "load (gx, gy)")
    tip_force = np.array([0.0, -f])
    plain = solve_mandrel(f, L, EI, R) if f > 0 else None
    th = sp / R
    t_p, nu_p = np.array([math.cos(th), -math.sin(th)]), np.array([math.sin(th), math.cos(th)])
    if plain is not None and plain.s_star > sp:
        t2 = plain.tension
        t1, p = t2 + float(G @ t_p), float(-(G @ nu_p))
        if p >= 0 and t1 >= 0:
            ths = plain.s_star / R
            nus = np.array([math.sin(ths), math.cos(ths)])
            total = _arc_pressure(t1, 0.0, sp, R) + _arc_pressure(t2, sp, plain.s_star, R) \
                + p * nu_p + plain.concentrated * nus
            return MandrelLoadSolution("pressed", R, plain.s_star, ((0.0, sp), (sp, plain.s_star)),
                                       (t1, t2), ((sp, p), (plain.s_star, plain.concentrated)),
                                       tuple(total), plain.tip, plain.clearance, plain.shape)
    n1, n2 = tip_force + G, tip_force

    def start(s):
        return [-s / R, -1.0 / R, R * math.sin(s / R), R * math.cos(s / R) - R]

    def ends(s):
        mid = _integrate(start(s), s, sp, tuple(n1), EI)
        return mid, _integrate(mid, sp, L, tuple(n2), EI)

    def miss(s):
        return ends(s)[1][1]

    grid = np.linspace(sp * (1 - 1e-9), 1e-12 * L, 401)
    values = [miss(grid[0])]
    k = 0
    while True:
        k += 1
        if k == grid.size:
            raise ContactReferenceError("no lift-off point short of the load: no wrap")
        values.append(miss(grid[k]))
        if np.sign(values[-1]) != np.sign(values[-2]):
            break
    s_star = scipy.optimize.brentq(miss, grid[k], grid[k - 1], xtol=1e-15 * L, rtol=1e-15,
                                   maxiter=500)
    mid, first = _integrate(start(s_star), s_star, sp, tuple(n1), EI, dense=True)
    end, second = _integrate(mid, sp, L, tuple(n2), EI, dense=True)

    def shape(s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.empty((4, s.size))
        before = s <= sp
        if np.any(before):
            out[:, before] = first(s[before])
        if np.any(~before):
            out[:, ~before] = second(s[~before])
        return out

    ths = s_star / R
    t_s, nu_s = np.array([math.cos(ths), -math.sin(ths)]), np.array([math.sin(ths), math.cos(ths)])
    t1, p = float(n1 @ t_s), float(-(n1 @ nu_s))
    if t1 < 0 or p < 0:
        raise ContactReferenceError(f"the wrap would pull (tension {t1:.3g}, force {p:.3g})")
    clearance = _clearance(shape, s_star, L, R)
    if clearance < -1e-9 * L:
        raise ContactReferenceError("the free part meets the mandrel again: not covered")
    total = _arc_pressure(t1, 0.0, s_star, R) + p * nu_s
    return MandrelLoadSolution("lifted", R, s_star, ((0.0, s_star),), (t1,), ((s_star, p),),
                               tuple(total), (end[2], end[3], end[0]), clearance, shape)
