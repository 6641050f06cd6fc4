r"""Exact reference: a tendon-pulled finger strip wrapping a cylinder from its palm.

Independent of the model (scipy shooting on the rod equations of
:mod:`sc_casadi.reference.mandrel`). A planar, inextensible strip of length :math:`L` and
bending stiffness :math:`EI` is clamped at the origin along :math:`+x`, tangent on top to a
cylinder of radius :math:`R` about :math:`(0, -R)` (the finger's palm against the object).
A tendon of tension :math:`T` is tied to the tip section at the offset :math:`d` on the
cylinder's side, :math:`P = r(L) + d\,(\sin\varphi_L, -\cos\varphi_L)`, and runs straight to a
fixed anchor :math:`A`: it pulls the tip with

.. math::

    F = T\,\frac{A - P}{|A - P|}, \qquad m = (P - r(L)) \times F
      = d\,(F_x\cos\varphi_L + F_y\sin\varphi_L),

a force whose direction follows the tip, and the moment of its offset. Beyond the wrap the
strip is a free elastica carrying the constant internal force :math:`n = F`,
:math:`EI\kappa' = F_x\sin\varphi - F_y\cos\varphi`, with :math:`EI\kappa(L) = m`. On the
cylinder over :math:`[0, s^*]` the curvature is the cylinder's, :math:`\kappa = -1/R`, the
moment :math:`EI/R` constant, so (as on the mandrel) the strip carries an axial
:math:`T_c = n\cdot t` only, the cylinder presses with :math:`T_c/R` along the contact and
with :math:`P_c = -F\cdot\nu^*` where the strip leaves it, :math:`\nu^* = (\sin\theta^*,
\cos\theta^*)`, :math:`\theta^* = s^*/R`. The unknowns :math:`(s^*, F_x, F_y)` solve
:math:`EI\kappa(L) = m` and the tendon's direction at the tip it reaches (no contact:
:math:`\kappa(0)` for :math:`s^*`).

By statics of the strip beyond the clamp, the cylinder's resultant :math:`C` and the tendon's
pull balance the clamp's axial force: :math:`C + F = (T_c, 0)`, and the clamp moment is
:math:`EI/R`.

Examples
--------
>>> from sc_casadi.reference.tendon_wrap import solve_tendon_wrap
>>> sol = solve_tendon_wrap(0.1, offset=0.05, anchor=(0.0, -0.05), radius=0.8)  # too weak
>>> sol.s_star
0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .mandrel import ContactReferenceError, WrappedStrip
from .mandrel import integrate_rod as _integrate

__all__ = ["TendonWrapSolution", "solve_tendon_wrap"]

STEPS = 12  # continuation steps in the tension from zero


@dataclass(frozen=True)
class TendonWrapSolution(WrappedStrip):
    """The tendon finger on the cylinder (see the module docstring).

    Attributes
    ----------
    s_star : float
        Where the strip leaves the cylinder (0: it touches at the clamp only).
    tip : tuple
        ``(x, y, angle)`` of the tip section.
    tendon_force : tuple
        :math:`F`, the tendon's pull on the tip.
    tie : tuple
        :math:`P`, where the tendon is tied.
    tension : float
        :math:`T_c`, the axial force along the contact.
    pressure : float
        :math:`T_c/R`.
    concentrated_force : tuple
        The cylinder's force where the strip leaves it.
    resultant : tuple
        The cylinder's total force on the strip, :math:`(T_c, 0) - F`.
    base_curvature : float
        :math:`\\kappa(0^+)` (:math:`-1/R` while it wraps).
    """

    s_star: float
    tip: tuple
    tendon_force: tuple
    tie: tuple
    tension: float
    pressure: float
    concentrated_force: tuple
    resultant: tuple
    base_curvature: float
    shape: object
    radius: float


def solve_tendon_wrap(tension, offset, anchor, radius, length=1.0, EI=1.0):
    """The finger strip under its tendon against the cylinder (module docstring).

    Solved by continuation in the tension from zero (the tendon's direction follows the tip),
    each step a Newton-type solve (Powell's hybrid method) of the three equations.

    Returns
    -------
    TendonWrapSolution

    Examples
    --------
    >>> sol = solve_tendon_wrap(30.0, offset=0.0004 / 0.06, anchor=(1.2, -2.0), radius=0.8)
    >>> round(sol.s_star, 4), sol.base_curvature      # on the cylinder over 0.78 L
    (0.7831, -1.25)
    """
    T, d, R, L = float(tension), float(offset), float(radius), float(length)
    A = np.asarray(anchor, dtype=float)
    if not (T >= 0 and d >= 0 and R > 0 and L > 0 and EI > 0):
        raise ContactReferenceError("tension, offset >= 0; radius, length, EI > 0")

    def tip_of(x, contact):
        lead, fx, fy = x
        if contact:
            th = lead / R
            y0 = [-th, -1.0 / R, R * math.sin(th), R * math.cos(th) - R]
            end = _integrate(y0, lead, L, (fx, fy), EI)
        else:
            end = _integrate([0.0, lead, 0.0, 0.0], 0.0, L, (fx, fy), EI)
        return end

    def residual(x, t, contact):
        end = tip_of(x, contact)
        phi = end[0]
        tie = end[2:4] + d * np.array([math.sin(phi), -math.cos(phi)])
        u = (A - tie) / np.linalg.norm(A - tie)
        m = d * (x[1] * math.cos(phi) + x[2] * math.sin(phi))
        scale = max(t, 1e-300)
        return [(EI * end[1] - m) / (EI / L), (x[1] - t * u[0]) / scale,
                (x[2] - t * u[1]) / scale]

    def tight(sol, t, contact):
        r = residual(sol.x, t, contact)
        return max(abs(v) for v in r) < 1e-11

    # no contact: kappa(0) above -1/R (the free finger curls less than the cylinder)
    x = np.array([0.0, 0.0, 0.0])
    contact = False
    for t in np.linspace(0.0, T, STEPS + 1)[1:]:
        if not contact:
            u0 = (A - np.array([L, -d])) / np.linalg.norm(A - np.array([L, -d]))
            guess = x if x[1:].any() else np.array([0.0, *(t * u0)])
            sol = scipy.optimize.root(residual, guess, args=(t, False), method="hybr",
                                      options={"xtol": 1e-14})
            if not tight(sol, t, False):
                raise ContactReferenceError(f"tendon wrap: no free solution at tension {t}")
            if sol.x[0] >= -1.0 / R:
                x = sol.x
                continue
            contact = True
            x = np.array([1e-6 * L, *sol.x[1:]])
        sol = scipy.optimize.root(residual, x, args=(t, True), method="hybr",
                                  options={"xtol": 1e-14})
        if not tight(sol, t, True) or not 0.0 < sol.x[0] < min(L, 0.5 * math.pi * R):
            raise ContactReferenceError(f"tendon wrap: no wrapped solution at tension {t}")
        x = sol.x
    lead, fx, fy = x
    F = np.array([fx, fy])
    if contact:
        th = lead / R
        y0 = [-th, -1.0 / R, R * math.sin(th), R * math.cos(th) - R]
        end, shape = _integrate(y0, lead, L, tuple(F), EI, dense=True)
        t_hat = np.array([math.cos(th), -math.sin(th)])
        nu = np.array([math.sin(th), math.cos(th)])
        tc = float(F @ t_hat)
        pc = -float(F @ nu) * nu
        resultant = np.array([tc, 0.0]) - F
        s_star, k0 = float(lead), -1.0 / R
    else:
        end, shape = _integrate([0.0, lead, 0.0, 0.0], 0.0, L, tuple(F), EI, dense=True)
        tc, pc, resultant, s_star, k0 = 0.0, np.zeros(2), np.zeros(2), 0.0, float(lead)
    phi = end[0]
    tie = end[2:4] + d * np.array([math.sin(phi), -math.cos(phi)])
    return TendonWrapSolution(s_star, (float(end[2]), float(end[3]), float(phi)),
                              (float(fx), float(fy)), (float(tie[0]), float(tie[1])), tc,
                              tc / R, (float(pc[0]), float(pc[1])),
                              (float(resultant[0]), float(resultant[1])), k0, shape, R)
