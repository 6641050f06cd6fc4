"""Small dense linear algebra shared by the formulations and analyses."""

import casadi as ca
import numpy as np

__all__ = ["null_space", "ldl_pivots", "RANK_TOL"]

# Singular values below this fraction of the largest count as zero (rank decisions).
RANK_TOL = 1e-10


def null_space(a, values=False):
    """Orthonormal basis of the null space of ``a`` (columns), by SVD; with ``values``
    also the singular values."""
    n = a.shape[1]
    if a.shape[0] == 0:
        return (np.eye(n), np.zeros(0)) if values else np.eye(n)
    _, sv, vt = np.linalg.svd(a)
    rank = int(np.sum(sv > RANK_TOL * sv[0])) if sv.size and sv[0] > 0 else 0
    return (vt[rank:].T, sv) if values else vt[rank:].T


def ldl_pivots(m):
    r"""The pivots :math:`d` of the symmetric :math:`m = L\,\mathrm{diag}(d)\,L^T` (SX, no
    pivoting, no square roots): all positive exactly where ``m`` is positive definite, and
    smooth there (a design's stability margin is a constraint on them).

    Examples
    --------
    >>> import casadi as ca
    >>> ca.evalf(ldl_pivots(ca.SX([[4.0, 2.0], [2.0, 3.0]]))).full().ravel().tolist()
    [4.0, 2.0]
    """
    n = m.shape[0]
    low = [[None] * n for _ in range(n)]
    d = []
    for j in range(n):
        dj = m[j, j] - sum(low[j][k] ** 2 * d[k] for k in range(j))
        d.append(dj)
        for i in range(j + 1, n):
            low[i][j] = (m[i, j] - sum(low[i][k] * low[j][k] * d[k] for k in range(j))) / dj
    return ca.vertcat(*d)
