r"""Exact elastica of a cantilever loaded *along* its length, by numpy/scipy shooting.

The reference for points along a flexure (issue 24), independent of CasADi and of the smooth
curvature model: an inextensible Euler-Bernoulli strip of length :math:`L` and bending
stiffness :math:`EI`, clamped at the origin along :math:`+x`, carries point forces
:math:`F_i` (fixed in the world) and moments :math:`M_i` at arc lengths :math:`s_i`, each
force at a point ``at`` :math:`a_i` of the section frame there (x along the tangent, y
across), and tendons of tension :math:`T` routed straight through guides on the ground or on
sections of the strip. With :math:`N(s)` the resultant of the forces beyond :math:`s` and
:math:`m(s) = EI\,\kappa(s)` the bending moment,

.. math::

    \varphi' = m / EI, \qquad m' = N_x \sin\varphi - N_y \cos\varphi, \qquad
    x' = \cos\varphi, \qquad y' = \sin\varphi,

between the load points, and across a load point (proximal to distal side)

.. math::

    N^+ = N^- - F_i, \qquad m^+ = m^- - M_i - (R(\varphi_i)\, a_i) \times F_i,

with :math:`\varphi(0) = x(0) = y(0) = 0` and nothing beyond the tip,
:math:`N(L^+) = 0`, :math:`m(L^+) = 0`. The unknowns are the base moment and force and the
positions of the tendon guides on the strip (a guide's force, the tendon's pull towards its
neighbours, depends on where they are); the residuals the tip conditions and the guides'
integrated positions. Each stretch between load points is integrated by
:func:`scipy.integrate.solve_ivp` (DOP853, tolerances 1e-13), the residuals solved by
:func:`scipy.optimize.root` along a load continuation from rest (the branch reached by loading
from rest). The peak curvature :math:`\max_s |\kappa|` is found on each stretch from its dense
output (a fine grid, then a bounded scalar search), at both sides of every load point.

Examples
--------
A moment ``M`` at mid-span bends the part before it into an arc and leaves the rest straight:

>>> import math
>>> from sc_casadi.reference.loaded_strip import solve_loaded_strip
>>> sol = solve_loaded_strip(moments=[(0.5, 1.0)])
>>> round(sol.tip_angle, 10), round(sol.peak_curvature, 10)
(0.5, 1.0)
>>> x = 2 * math.sin(0.25) * math.cos(0.25) + 0.5 * math.cos(0.5)   # chord of the arc + rest
>>> abs(sol.tip_x - x) < 1e-11
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar, root

from ..errors import ScCasadiError

__all__ = ["LoadedStrip", "solve_loaded_strip", "LoadedStripError", "RTOL"]

# Integration tolerance of every stretch (relative and absolute, nondimensional).
RTOL = 1e-13


class LoadedStripError(ScCasadiError, ValueError):
    """The shooting found no equilibrium (raised, never a silent answer)."""


@dataclass(frozen=True)
class LoadedStrip:
    """The exact equilibrium of a strip loaded along its length.

    Attributes
    ----------
    tip_x, tip_y, tip_angle : float
        The tip's pose (base frame; rad).
    peak_curvature, peak_s : float
        :math:`\\max_s |\\kappa(s)|` and the arc length where it is.
    """

    length: float
    EI: float
    tip_x: float
    tip_y: float
    tip_angle: float
    peak_curvature: float
    peak_s: float
    knots: np.ndarray = field(repr=False)
    pieces: tuple = field(repr=False)  # dense outputs of each stretch (state phi, m, x, y)

    def _state(self, s):
        s = float(np.clip(s, 0.0, self.length))
        j = int(np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0,
                        len(self.pieces) - 1))
        return self.pieces[j](s)

    def pose(self, s, at=(0.0, 0.0)):
        """``(x, y, angle)`` of the section at arc length ``s`` (the stretch after a load
        point there), offset by ``at`` in its frame."""
        phi, _, x, y = self._state(s)
        c, sn = math.cos(phi), math.sin(phi)
        return (x + c * at[0] - sn * at[1], y + sn * at[0] + c * at[1], phi)

    def curvature(self, s):
        """:math:`\\kappa(s)` (the stretch after a load point there)."""
        return float(self._state(s)[1] / self.EI)


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


class _Problem:
    def __init__(self, length, ei, forces, moments, tendons):
        self.length, self.ei = float(length), float(ei)
        self.forces = [(float(s), np.asarray(f, float), np.asarray(a, float))
                       for s, f, a in forces]
        self.moments = [(float(s), float(m)) for s, m in moments]
        self.tendons = []
        for tension, route in tendons:
            self.tendons.append((float(tension), [
                ("ground", np.asarray(g[1], float)) if g[0] == "ground"
                else (float(g[0]), np.asarray(g[1], float)) for g in route]))
        # Guides on the strip, whose positions are unknowns: (tendon, index in route).
        self.guides = [(t, i) for t, (_, route) in enumerate(self.tendons)
                       for i, g in enumerate(route) if g[0] != "ground"]
        knots = {0.0, self.length}
        knots.update(s for s, _, _ in self.forces)
        knots.update(s for s, _ in self.moments)
        knots.update(g[0] for _, route in self.tendons for g in route if g[0] != "ground")
        for s in knots:
            if not 0.0 <= s <= self.length:
                raise LoadedStripError(f"a load at s = {s} is outside the strip [0, "
                                       f"{self.length}]")
        self.knots = np.array(sorted(knots))

    def point_loads(self, lam, where):
        """Per knot: ``[(force, at)]`` and the sum of moments, at load factor ``lam``;
        ``where`` the guesses of the strip guides' positions."""
        forces = {s: [] for s in self.knots}
        moments = dict.fromkeys(self.knots, 0.0)
        for s, f, a in self.forces:
            forces[s].append((lam * f, a))
        for s, m in self.moments:
            moments[s] += lam * m
        pos = {}
        for k, (t, i) in enumerate(self.guides):
            pos[(t, i)] = where[2 * k:2 * k + 2]
        for t, (tension, route) in enumerate(self.tendons):
            pts = [pos[(t, i)] if g[0] != "ground" else g[1] for i, g in enumerate(route)]
            for i, g in enumerate(route):
                if g[0] == "ground":
                    continue
                pull = np.zeros(2)
                for j in (i - 1, i + 1):
                    if 0 <= j < len(route):
                        d = pts[j] - pts[i]
                        pull += d / math.hypot(*d)
                forces[g[0]].append((lam * tension * pull, g[1]))
        return forces, moments

    def shoot(self, u, lam, dense=False):
        """Integrate base to tip from ``u = [m0, N0x, N0y, guide positions...]``:
        the residuals (and the stretches' dense outputs)."""
        m0, n = u[0], np.array(u[1:3], dtype=float)
        where = np.asarray(u[3:], dtype=float)
        forces, moments = self.point_loads(lam, where)
        state = np.array([0.0, m0, 0.0, 0.0])
        pieces, actual = [], {}
        ei = self.ei
        for j, s in enumerate(self.knots):
            # The loads at this knot: proximal side -> distal side.
            phi = state[0]
            rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
            for f, a in forces[s]:
                n = n - f
                state[1] -= _cross(rot @ a, f)
            state[1] -= moments[s]
            for (t, i) in self.guides:
                route = self.tendons[t][1]
                if route[i][0] == s:
                    actual[(t, i)] = state[2:4] + rot @ route[i][1]
            if j == len(self.knots) - 1:
                break
            b = self.knots[j + 1]
            nx, ny = n

            def rhs(_, y, nx=nx, ny=ny):
                return [y[1] / ei, nx * math.sin(y[0]) - ny * math.cos(y[0]),
                        math.cos(y[0]), math.sin(y[0])]

            scale = max(self.length, 1.0)
            sol = solve_ivp(rhs, (s, b), state, method="DOP853", rtol=RTOL,
                            atol=RTOL * np.array([1.0, ei / scale, scale, scale]),
                            dense_output=dense)
            if not sol.success:
                raise LoadedStripError(f"integration failed: {sol.message}")
            if dense:
                pieces.append(sol.sol)
            state = sol.y[:, -1].copy()
        res = [n[0], n[1], state[1] / ei * self.length]
        for k, key in enumerate(self.guides):
            res += list((actual[key] - where[2 * k:2 * k + 2]) / self.length)
        return np.array(res), pieces, state


def solve_loaded_strip(length=1.0, EI=1.0, *, forces=(), moments=(), tendons=(),
                       steps=8, tol=1e-13):
    """The exact equilibrium of a clamped strip with loads along it (see the module
    docstring), reached by loading from rest.

    Parameters
    ----------
    forces : sequence of ``(s, (fx, fy))`` or ``(s, (fx, fy), (ax, ay))``
        World-fixed forces at arc length ``s`` (``s = L``: the tip), at ``at = (ax, ay)``
        of the section frame (default the centre line).
    moments : sequence of ``(s, M)``
        Counter-clockwise moments on the section at ``s``.
    tendons : sequence of ``(tension, route)``
        ``route``: guides in order, each ``("ground", (x, y))`` (fixed, base frame) or
        ``(s, (ax, ay))`` (on the strip's section at ``s``); the last is where it is tied.
    steps : int
        Equal load increments of the continuation from rest.
    tol : float
        The step tolerance of :func:`scipy.optimize.root`; a solution is accepted when every
        residual (nondimensional) is below 1e-10.

    Returns
    -------
    LoadedStrip
    """
    forces = [(f[0], f[1], f[2] if len(f) > 2 else (0.0, 0.0)) for f in forces]
    prob = _Problem(length, EI, forces, moments, tendons)
    # At rest: straight; the guides where the straight strip puts them.
    u = [0.0, 0.0, 0.0]
    for t, i in prob.guides:
        s, a = prob.tendons[t][1][i]
        u += [s + a[0], a[1]]
    u = np.array(u, dtype=float)
    for k in range(1, steps + 1):
        lam = k / steps
        sol = root(lambda v, lam=lam: prob.shoot(v, lam)[0], u, method="hybr",
                   options={"xtol": tol})
        if not sol.success and np.max(np.abs(sol.fun)) > 1e-10:
            sol = root(lambda v, lam=lam: prob.shoot(v, lam)[0], sol.x, method="lm",
                       options={"xtol": tol, "ftol": tol})
        if np.max(np.abs(sol.fun)) > 1e-10:
            raise LoadedStripError(f"shooting did not converge at load factor {lam:g}: "
                                   f"residual {np.max(np.abs(sol.fun)):.3g}")
        u = sol.x
    _, pieces, state = prob.shoot(u, 1.0, dense=True)
    knots = prob.knots
    # The peak |kappa|: each stretch's ends and a fine grid, refined by a bounded search.
    best, at = -1.0, 0.0
    for j, piece in enumerate(pieces):
        a, b = knots[j], knots[j + 1]
        grid = np.linspace(a, b, 801)
        kap = np.abs(piece(grid)[1]) / EI
        i = int(np.argmax(kap))
        cand = [(kap[0], a), (kap[-1], b), (kap[i], grid[i])]
        if 0 < i < grid.size - 1:
            r = minimize_scalar(lambda s, piece=piece: -abs(piece(s)[1]) / EI,
                                bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                options={"xatol": 1e-12 * length})
            cand.append((-r.fun, r.x))
        for k_, s_ in cand:
            if k_ > best:
                best, at = float(k_), float(s_)
    return LoadedStrip(float(length), float(EI), float(state[2]), float(state[3]),
                       float(state[0]), best, at, knots, tuple(pieces))
