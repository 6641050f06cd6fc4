r"""The spatial Kirchhoff rod by shooting: the independent reference of the spatial model.

An inextensible, unshearable rod of length :math:`L` clamped at :math:`s = 0` (position
:math:`p_0`, orientation :math:`R_0`), section stiffness :math:`C = \mathrm{diag}(GJ,
EI_y, EI_z)`, constant rest twist and curvature :math:`u^0`, loaded at its tip by a world
force :math:`F` and a world moment :math:`M` (both fixed in world axes). With the internal
force :math:`n` and moment :math:`m` in world axes,

.. math::

    p' = R e_1,\quad R' = R\,\hat u,\quad u = u^0 + C^{-1} R^T m,\quad
    n' = 0,\quad m' = -p' \times n,

so :math:`n = F` throughout and the unknown is the base moment :math:`m(0)`, found by
``scipy.optimize.root`` so that :math:`m(L) = M`, each trial integrated by ``solve_ivp``
(DOP853 at tight tolerances). Independent of the model: no Legendre series, no Magnus
steps, no CasADi.

Examples
--------
>>> import numpy as np
>>> from sc_casadi.reference.rod import solve_rod
>>> rod = solve_rod(1.0, (1.0, 1.0, 1.0), force=(0.0, 1e-4, 0.0))
>>> round(float(rod.tip[1]) / (1e-4 / 3), 4)         # F L^3 / 3 EI
1.0
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

__all__ = ["RodSolution", "solve_rod", "integrate_rod", "rod_kinematics"]


def _hat(u):
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


@dataclass(frozen=True)
class RodSolution:
    """A shooting solution: base moment ``m0``, the tip position and rotation, the stations
    ``s`` with positions ``p`` (3 x k), rotations ``R`` (k x 3 x 3) and curvatures ``u``
    (3 x k), and the boundary residual."""

    m0: np.ndarray
    tip: np.ndarray
    tip_rotation: np.ndarray
    s: np.ndarray
    p: np.ndarray
    R: np.ndarray
    u: np.ndarray
    residual: float
    success: bool


def integrate_rod(length, stiffness, m0, force=(0.0, 0.0, 0.0), rest=(0.0, 0.0, 0.0),
                  base_rotation=None, base_position=(0.0, 0.0, 0.0), num=201, rtol=1e-12,
                  atol=1e-13):
    """Integrate the rod from its base moment ``m0`` (world): ``(s, p, R, m)`` at ``num``
    stations (see the module docstring)."""
    c_inv = 1.0 / np.asarray(stiffness, dtype=float)
    u0, n = np.asarray(rest, dtype=float), np.asarray(force, dtype=float)
    r0 = np.eye(3) if base_rotation is None else np.asarray(base_rotation, dtype=float)

    def rhs(s, y):
        rot = y[3:12].reshape(3, 3)
        m = y[12:15]
        u = u0 + c_inv * (rot.T @ m)
        t = rot[:, 0]
        return np.concatenate([t, (rot @ _hat(u)).ravel(), -np.cross(t, n)])

    y0 = np.concatenate([np.asarray(base_position, dtype=float), r0.ravel(),
                         np.asarray(m0, dtype=float)])
    s = np.linspace(0.0, length, num)
    sol = solve_ivp(rhs, (0.0, length), y0, method="DOP853", t_eval=s, rtol=rtol, atol=atol)
    rots = sol.y[3:12].T.reshape(-1, 3, 3)
    return sol.t, sol.y[0:3], rots, sol.y[12:15]


def solve_rod(length, stiffness, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0),
              rest=(0.0, 0.0, 0.0), base_rotation=None, m0=None, num=201, tol=1e-11,
              rtol=1e-12, atol=1e-13):
    """The clamped rod under tip loads by shooting on the base moment.

    Parameters
    ----------
    length : float
    stiffness : (GJ, EI_y, EI_z)
    force, moment : 3 floats
        Tip force and moment, world axes (fixed in direction).
    rest : 3 floats
        Rest twist and curvatures (body axes).
    base_rotation : 3 x 3, optional
        The base frame's orientation (identity: the rod starts along world x).
    m0 : 3 floats, optional
        Start guess of the base moment (default: the rigid-rod moment of the loads,
        ``M + (L e1) x F`` rotated into world axes); give one near the branch wanted.
    rtol, atol : float
        The integrator's tolerances (``solve_ivp``, DOP853).

    Returns
    -------
    RodSolution
    """
    force, moment = np.asarray(force, dtype=float), np.asarray(moment, dtype=float)
    r0 = np.eye(3) if base_rotation is None else np.asarray(base_rotation, dtype=float)
    if m0 is None:
        m0 = moment + np.cross(length * r0[:, 0], force)
    scale = max(np.linalg.norm(force) * length, np.linalg.norm(moment),
                max(stiffness) / length * 1e-12)

    def residual(m):
        _, _, _, ms = integrate_rod(length, stiffness, m * scale, force, rest, r0, num=2,
                                    rtol=rtol, atol=atol)
        return (ms[:, -1] - moment) / scale

    sol = root(residual, np.asarray(m0, dtype=float) / scale, method="hybr",
               options={"xtol": 1e-14})
    m_base = sol.x * scale
    s, p, rots, ms = integrate_rod(length, stiffness, m_base, force, rest, r0, num=num,
                                   rtol=rtol, atol=atol)
    c_inv = 1.0 / np.asarray(stiffness, dtype=float)
    u = np.array([np.asarray(rest) + c_inv * (rots[k].T @ ms[:, k]) for k in range(len(s))]).T
    res = float(np.max(np.abs(ms[:, -1] - moment))) / scale
    # (hybr may report no progress once the residual is at rounding: the residual decides)
    return RodSolution(m_base, p[:, -1].copy(), rots[-1].copy(), s, p, rots, u, res,
                       res < tol)


def rod_kinematics(length, curvature, num=2, rtol=1e-13, atol=1e-14):
    """The pose ``(p, R)`` at the tip of a rod of given curvature ``curvature(s) -> u``
    (3,), integrated from the identity: the exact product integral the Magnus steps of the
    model approximate."""
    def rhs(s, y):
        rot = y[3:12].reshape(3, 3)
        return np.concatenate([rot[:, 0], (rot @ _hat(curvature(s))).ravel()])

    y0 = np.concatenate([np.zeros(3), np.eye(3).ravel()])
    sol = solve_ivp(rhs, (0.0, length), y0, method="DOP853", rtol=rtol, atol=atol)
    return sol.y[0:3, -1], sol.y[3:12, -1].reshape(3, 3)
