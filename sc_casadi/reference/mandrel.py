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
           "TouchSolution", "solve_circle_touch",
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


@dataclass(frozen=True)
class MandrelSolution:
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

    def position(self, s):
        """``(x, y)`` of the strip at arc lengths ``s`` (arc, then the free elastica)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.empty((s.size, 2))
        r = self.radius
        on = s <= self.s_star
        th = s[on] / r
        out[on] = np.c_[r * np.sin(th), r * np.cos(th) - r]
        if np.any(~on):
            y = self.shape(s[~on])
            out[~on] = y[2:4].T
        return out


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
        k0, sc, n_force, phic = x
        nu = -side * np.array([-math.sin(phic), math.cos(phic)])
        inner = force + n_force * nu
        mid = _integrate([0.0, k0, 0.0, 0.0], 0.0, sc, tuple(inner), EI)
        end = _integrate(mid, sc, length, tuple(force), EI)
        return mid, end, nu

    def residual(x):
        mid, end, _ = pieces(x)
        return [mid[0] - x[3], (mid[2] - v[0]) / length, (mid[3] - v[1]) / length,
                end[1] * length]

    if guess is None:
        # linear beam theory: the tip force's lateral part fy and the prop's N at x = a
        a, fy = v[0], force[1]
        push = (v[1] - fy * a**2 * (3 * length - a) / (6 * EI)) * 3 * EI / a**3
        n_force = -side * push
        guess = [(fy * length + push * a) / EI, a, n_force,
                 (fy * (length * a - a**2 / 2) + push * a**2 / 2) / EI]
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

    def pieces(x):
        k0, sc, n_force, phic = x
        # the outward normal at the touching section, from its angle (tangent to the disc)
        nu = np.array([math.sin(phic), -math.cos(phic)])
        if nu @ (np.array([0.0, 0.0]) - c) < 0:  # the clamp lies on the disc's outer side
            nu = -nu
        inner = force + n_force * nu
        mid = _integrate([0.0, k0, 0.0, 0.0], 0.0, sc, tuple(inner), EI)
        end = _integrate(mid, sc, length, tuple(force), EI)
        return mid, end, nu

    def residual(x):
        mid, end, nu = pieces(x)
        r = mid[2:4] - c
        # on the circle, and along its normal there (a cross product: linear in the angle)
        return [mid[0] - x[3], (np.hypot(*r) - radius) / length,
                (r[0] * nu[1] - r[1] * nu[0]) / length, end[1] * length]

    if guess is None:
        top = c + radius * np.array([0.0, 1.0])
        fy = force[1]
        a = top[0]
        push = (top[1] - fy * a**2 * (3 * length - a) / (6 * EI)) * 3 * EI / a**3
        guess = [(fy * length + push * a) / EI, a, push,
                 (fy * (length * a - a**2 / 2) + push * a**2 / 2) / EI]
    sol = scipy.optimize.root(residual, guess, method="lm",
                              options={"xtol": 1e-15, "ftol": 1e-15})
    # polished by Powell's hybrid method from there (Levenberg-Marquardt may stop early)
    sol = scipy.optimize.root(residual, sol.x, method="hybr", options={"xtol": 1e-15})
    if np.max(np.abs(residual(sol.x))) > 1e-12:
        raise ContactReferenceError(f"circle touch: no convergence ({sol.message})")
    mid, end, nu = pieces(sol.x)
    k0, sc, n_force, _ = sol.x
    if n_force < 0:
        raise ContactReferenceError("circle touch: the disc would pull")
    return TouchSolution(float(sc), float(n_force), tuple(n_force * nu),
                         (end[2], end[3], end[0]), float(k0))
