r"""The pencil of buckling about rest, as every formulation gives it.

Because the load potential is linear in the load values, the tangent stiffness at rest
:math:`q_r` under the load pattern scaled by :math:`\lambda` is a linear pencil

.. math::

    K(\lambda) = K_0 + \lambda K_1 ,

singular exactly at the critical load factors. The nested formulation gives
:math:`K_0 = K_{el}(q_r)`, :math:`K_1 = K_{load}(q_r)` in the joint coordinates; the
constrained one the Hessian of the Lagrangian on the null space :math:`Z` of the active
constraints, :math:`Z^T (H_0 + \lambda H_1) Z`; the sparse one the KKT matrix of its joint
constraints (sparse, banded). :class:`RestPencil` carries either, and how its vectors map
back to joint coordinates.
"""

from dataclasses import dataclass, field

import numpy as np

__all__ = ["RestPencil"]


@dataclass(frozen=True)
class RestPencil:
    """``K(lam) = k0 + lam k1`` about rest, in the formulation's own coordinates.

    Attributes
    ----------
    k0, k1 : ndarray or scipy.sparse matrix
        Dense (nested, constrained: ``Z^T H Z``) or sparse CSC (the sparse KKT pencil).
    basis : ndarray or None
        ``Z`` with ``q = Z u`` for a dense pencil on a null space; None: the joint
        coordinates themselves.
    unbalanced : ndarray
        The generalised load of the unit pattern that rest does not carry (zero when rest
        is an equilibrium under every load factor).
    violation : float
        How far rest misses the constraints (fraction of the length, or rad).
    q_index : ndarray of int or None
        For the sparse KKT pencil, the rows of the joint coordinates among its variables.
    """

    k0: object
    k1: object
    basis: np.ndarray | None = None
    unbalanced: np.ndarray = field(default_factory=lambda: np.zeros(0))
    violation: float = 0.0
    q_index: np.ndarray | None = None

    @property
    def sparse(self):
        """The sparse KKT pencil (its roots by shift-invert Arnoldi), not a dense one."""
        return self.q_index is not None

    def mode(self, u):
        """A null vector ``u`` of the pencil as joint coordinates."""
        if self.q_index is not None:
            return u[self.q_index]
        return u if self.basis is None else self.basis @ u
