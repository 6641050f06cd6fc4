"""Small dense linear algebra shared by the formulations and analyses."""

import numpy as np

__all__ = ["null_space", "RANK_TOL"]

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
