"""Small dense linear algebra shared by the formulations and analyses."""

import casadi as ca
import numpy as np

__all__ = ["null_space", "ldl_pivots", "cholesky_forward", "householder",
           "reduced_on_null_space", "RANK_TOL"]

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
    smooth there (a design's stability margin is a constraint on them). CasADi's symbolic
    LDL factorisation without reordering (``casadi.ldl(m, False)``), the one factorisation
    :func:`cholesky_forward` and ``casadi.chol`` are made of.

    Examples
    --------
    >>> import casadi as ca
    >>> ca.evalf(ldl_pivots(ca.SX([[4.0, 2.0], [2.0, 3.0]]))).full().ravel().tolist()
    [4.0, 2.0]
    """
    if not m.shape[0]:
        return ca.SX(0, 1)
    return ca.ldl(ca.SX(m), False)[0]


def cholesky_forward(m, b):
    r"""``(y, positive)`` for the symmetric SX ``m`` and right-hand sides ``b``: with the
    Cholesky factor :math:`m = R^T R` (``casadi.chol``, CasADi's LDL without reordering
    as :math:`\mathrm{diag}(\sqrt d)\,L^T`), :math:`y = R^{-T} b` by forward substitution,
    so :math:`b^T m^{-1} b = y^T y`; ``positive`` 1 where every :math:`R_{jj} > 0` (``m``
    positive definite; an indefinite ``m`` gives NaN entries, which compare false).

    Examples
    --------
    >>> import casadi as ca
    >>> y, positive = cholesky_forward(ca.SX([[4.0, 2.0], [2.0, 3.0]]), ca.SX([[2.0], [1.0]]))
    >>> [round(v, 12) for v in ca.evalf(y).full().ravel().tolist()], float(ca.evalf(positive))
    ([1.0, 0.0], 1.0)
    """
    r = ca.chol(ca.SX(m))  # upper triangular
    y = ca.solve(r.T, ca.SX(b))  # lower triangular: forward substitution
    return y, ca.mmin(ca.vertcat(ca.diag(r) > 0, 1.0))


def householder(bt):
    r"""The QR factorisation :math:`B^T = Q \begin{bmatrix} R \\ 0 \end{bmatrix}` of the
    ``n x m`` SX matrix ``bt`` (:math:`m \le n`) by ``m`` Householder reflectors
    :math:`Q = H_1 \cdots H_m`, :math:`H_k = I - \beta_k v_k v_k^T` (acting on rows ``k:``):
    ``(reflectors, R)``, the reflectors a list of ``(k, v_k, beta_k)``. The last ``n - m``
    columns of :math:`Q` are an orthonormal basis of the null space of :math:`B`
    (:func:`reduced_on_null_space`). Structured: some :math:`4 n m^2` operations, where a
    projector :math:`I - B^T (B B^T)^{-1} B` and its products are :math:`n^3` (a rank-
    deficient ``bt`` gives NaN: its caller tests the rank on :math:`R`,
    :math:`\det B B^T = \prod_k R_{kk}^2`).

    Examples
    --------
    >>> import casadi as ca
    >>> _, r = householder(ca.SX([[3.0], [4.0]]))
    >>> abs(float(ca.evalf(r)))
    5.0
    """
    a = ca.SX(bt)
    m = a.shape[1]
    out = []
    for k in range(m):
        x = a[k:, k]
        norm = ca.norm_2(x)
        alpha = ca.if_else(x[0] >= 0, -norm, norm)  # the sign that avoids cancellation
        v = ca.vertcat(x[0] - alpha, x[1:])
        beta = 2.0 / ca.dot(v, v)
        a[k:, k:] = a[k:, k:] - beta * ca.mtimes(v, ca.mtimes(v.T, a[k:, k:]))
        out.append((k, v, beta))
    return out, a[:m, :m]


def _apply_qt(reflectors, x):
    """:math:`Q^T x` for the reflectors of :func:`householder` (SX)."""
    x = ca.SX(x)
    for k, v, beta in reflectors:
        x[k:, :] = x[k:, :] - beta * ca.mtimes(v, ca.mtimes(v.T, x[k:, :]))
    return x


def reduced_on_null_space(reflectors, h):
    r""":math:`Z^T H Z` for the symmetric SX matrix ``h`` and :math:`Z` the null-space basis of
    :func:`householder`'s reflectors (the last ``n - m`` columns of :math:`Q`): the trailing
    block of :math:`Q^T H Q`, by the reflectors applied on both sides (some
    :math:`4 n^2 m` operations, against the :math:`2 n^3` of a projector's products). Its
    eigenvalues are those of :math:`Z^T H Z` for any orthonormal basis :math:`Z` of that
    null space (numpy's :func:`null_space`).

    Examples
    --------
    >>> import casadi as ca
    >>> refl, _ = householder(ca.SX([[1.0], [0.0]]))  # B = [1, 0]: Z spans the 2nd axis
    >>> float(ca.evalf(reduced_on_null_space(refl, ca.SX([[2.0, 1.0], [1.0, 5.0]]))))
    5.0
    """
    m = len(reflectors)
    w = _apply_qt(reflectors, h)  # Q^T H
    return _apply_qt(reflectors, w[m:, :].T)[m:, :].T  # rows m: of (Q^T H) Q, columns m:
