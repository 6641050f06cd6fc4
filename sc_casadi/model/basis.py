r"""The shifted Legendre basis of the smooth curvature model.

A flexure of length :math:`L` carries the curvature

.. math::

    \kappa(s, q) = \frac{1}{L} \sum_{k=0}^{n-1} q_k P_k(\xi), \qquad \xi = \frac{2s}{L} - 1,

so its angle profile is the exact polynomial

.. math::

    \varphi(s, q) = \int_0^s \kappa \, ds' = \sum_k q_k A_k(\xi), \qquad
    A_k(\xi) = \tfrac12 \int_{-1}^{\xi} P_k(t)\, dt ,

and, by orthogonality, :math:`\varphi(L) = q_0` and
:math:`\int_0^L \kappa^2 ds = \frac1L \sum_k q_k^2 / (2k+1)`.

Examples
--------
>>> import numpy as np
>>> from sc_casadi.model.basis import angle_basis
>>> angle_basis(3, np.array([1.0])).round(12)     # at the tip only q_0 contributes
array([[ 1.,  0., -0.]])
"""


import casadi as ca
import numpy as np
from numpy.polynomial import legendre as npleg

from ..cache import memoized

__all__ = [
    "legendre_values",
    "angle_basis",
    "energy_weights",
    "gauss_legendre",
    "quadrature_basis",
    "default_quadrature_nodes",
]


def legendre_values(n, xi):
    """Legendre polynomials ``P_0 .. P_{n-1}`` at ``xi``, shape ``(len(xi), n)``."""
    return npleg.legvander(np.asarray(xi, dtype=float), n - 1)


def angle_basis(n, xi):
    r"""The angle basis :math:`A_k(\xi) = \frac12\int_{-1}^{\xi} P_k`, shape ``(len(xi), n)``.

    ``phi(s) = angle_basis(n, xi) @ q`` is the flexure's tangent angle at ``xi = 2 s / L - 1``.
    """
    xi = np.asarray(xi, dtype=float)
    cols = []
    for k in range(n):
        coef = np.zeros(k + 1)
        coef[k] = 1.0
        cols.append(0.5 * npleg.legval(xi, npleg.legint(coef, lbnd=-1.0)))
    return np.stack(cols, axis=-1)


def energy_weights(n):
    r"""Weights :math:`1/(2k+1)` of the elastic energy :math:`U = \frac{EI}{2L}\sum_k w_k q_k^2`."""
    return 1.0 / (2.0 * np.arange(n) + 1.0)


@memoized("basis.gauss_legendre")
def gauss_legendre(m):
    """Gauss-Legendre nodes and weights on ``[-1, 1]`` (read-only arrays)."""
    nodes, weights = npleg.leggauss(m)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights


@memoized("basis.quadrature_basis")
def quadrature_basis(n, m):
    """``angle_basis(n, nodes)`` at the ``m`` Gauss-Legendre nodes, as a CasADi matrix.

    Every flexure of ``n`` terms and ``m`` nodes shares it, so a chain of a thousand
    flexures evaluates the Legendre integrals once, not once per flexure and per use.
    """
    return ca.DM(angle_basis(n, gauss_legendre(m)[0]))


def default_quadrature_nodes(n):
    """Number of Gauss nodes for the tip-pose integrals of an ``n``-term flexure.

    The integrands ``cos(phi)``, ``sin(phi)`` are entire functions of ``xi``; Gauss
    quadrature converges exponentially once the rule resolves the angle's winding.
    ``24 + 4 n`` nodes keep the relative error near machine precision for bends of
    three full turns (|q_0| up to 6 pi, tested against a 400-node rule), at a cost that
    is negligible next to the solver.
    """
    return 24 + 4 * n
