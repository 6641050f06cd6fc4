r"""The exact gradient and Hessian of a force's work on a spatial chain, by the chain rule
through its product of exponentials.

A point of a spatial chain sits at :math:`p(q)`, the origin's image under the product
:math:`P = g_1 \cdots g_N`, :math:`g_k = \exp(\hat\Omega_k(q))` (a flexure's Magnus steps,
:func:`~sc_casadi.model.spatial.magnus_twist`; a pin's rotation; the constant transforms
between). A force :math:`F` fixed in world axes does the work :math:`W = F\cdot p`.
``casadi.hessian`` of :math:`W` runs one forward sweep per coordinate over the whole
reverse graph; every coordinate of a flexure reaches every one of its steps, so the cost is
coordinates x steps x a step's derivative. The Lie-group structure splits it into one
small derivative per step and cheap products between steps. With
:math:`\zeta_{k,i} = (\partial_i g_k)\, g_k^{-1}` the step's twist per coordinate in the
frame before it (:math:`\zeta_k = \mathrm{dexp}_{\Omega_k} \partial\Omega_k/\partial q`,
``dexp`` the left-trivialised derivative of the exponential), its world twist
:math:`(\omega_{k,i}, v_{k,i}) = \mathrm{Ad}_{P_{k-1}}\zeta_{k,i}` and the velocity it gives
the point, :math:`\dot p_{k,i} = \omega_{k,i}\times p + v_{k,i}`,

.. math::

    \frac{\partial^2 W}{\partial q_i\,\partial q_l} = \sum_k H^{(k)}_{il}
      + \sum_{j<k} F\cdot\bigl(\omega_{j,i}\times\dot p_{k,l}
                               + \omega_{j,l}\times\dot p_{k,i}\bigr),

the first sum the steps' own second derivatives, each the Hessian of
:math:`\psi_k(\Omega) = f_k\cdot(\exp(\hat\Omega)\, r_k)` (the force :math:`f_k` in the frame
before the step, the point :math:`r_k` in the frame after it) taken through
:math:`\Omega_k(q)`,

.. math::

    H^{(k)} = J_k^T\,\nabla^2\psi_k\,J_k + \sum_m \partial_m\psi_k\,\nabla^2\Omega_{k,m},
    \qquad J_k = \partial\Omega_k/\partial q,

and the second the steps' cross terms: a step turns every step after it, and with it the
point, about its own axis (:math:`\partial_j \dot p_{k,l} = \omega_{j} \times
\dot p_{k,l}` for :math:`j < k`). With the running sum :math:`A_k = \sum_{j \le k}
\omega_j` the cross terms are :math:`X + X^T`, :math:`X = \sum_k A_{k-1}^T (\dot p_k \times
F)`: a product of 3 x nq matrices per step. The gradient is :math:`\sum_k J_k^T
\nabla\psi_k`. Every piece is exact (the same function's derivatives, to rounding:
``tests/test_spatial_derivatives.py`` holds it against ``casadi.hessian``); for a spatial
n = 4 flexure of 12 steps it costs some two thirds of ``casadi.hessian``'s instructions
(``benchmarks/spatial.py``'s instruction table). Forces at several points share the one
pass (:func:`force_work_derivatives`): each step reads the sums over the points beyond it.

Examples
--------
>>> import casadi as ca, numpy as np
>>> from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
>>> beam = SpatialFlexure("beam", length=1.0, GJ=1.0, EI_y=2.0, EI_z=1.0, n=(2, 2, 2))
>>> chain = SpatialChain([beam], points={"tip": SpatialPoint("beam")})
>>> model, force = chain.model(), ca.DM([0.3, 1.0, -0.5])
>>> grad, hess = force_work_derivatives(model, [("tip", force)])
>>> ref_hess, ref_grad = ca.hessian(ca.dot(force, model.points["tip"][1]), model.q)
>>> f = ca.Function("f", [model.q, model.p], [hess - ref_hess, grad - ref_grad])
>>> dh, dg = f(np.linspace(-0.5, 0.5, 6), chain.parameters())
>>> bool(abs(dh).full().max() < 1e-14 and abs(dg).full().max() < 1e-14)
True
"""

import casadi as ca

from ..cache import cached
from .se3 import exp_se3

__all__ = ["force_work_derivatives", "has_product"]


def _step_functions():
    r"""``sc_step_work: (Omega, A, b) -> (hess, grad, dexp)``: the Hessian and gradient in
    :math:`\Omega` of :math:`\psi(\Omega) = \langle A, R(\Omega)\rangle + b\cdot
    t(\Omega)` (:math:`\exp(\hat\Omega) = (R, t)`; a force :math:`f` at :math:`r` is
    :math:`A = f r^T`, :math:`b = f`) and the 6 x 6 left-trivialised derivative of the
    exponential, columns :math:`\mathrm{vee}(\partial_a \exp(\hat\Omega)\,
    \exp(-\hat\Omega))` (built once)."""
    def build():
        om, a, b = ca.SX.sym("Omega", 6), ca.SX.sym("A", 3, 3), ca.SX.sym("b", 3)
        rot, pos = exp_se3(om[:3], om[3:])
        hess, grad = ca.hessian(ca.dot(ca.vec(a), ca.vec(rot)) + ca.dot(b, pos), om)
        d_rot, d_pos = ca.jacobian(ca.vec(rot), om), ca.jacobian(pos, om)
        cols = []
        for k in range(6):
            w = ca.mtimes(ca.reshape(d_rot[:, k], 3, 3), rot.T)  # skew: d R R^T
            cols.append(ca.vertcat(w[2, 1], w[0, 2], w[1, 0], d_pos[:, k] - ca.mtimes(w, pos)))
        return ca.Function("sc_step_work", [om, a, b], [hess, grad, ca.horzcat(*cols)],
                           ["Omega", "A", "b"], ["hess", "grad", "dexp"])

    return cached("model.spatial_step_work_sums", (), build)


def has_product(model, point):
    """Whether ``point`` of ``model`` has its pose as a product of exponentials holding a
    flexure's steps: where :func:`force_work_derivatives` pays (a chain of pins alone is
    cheaper for ``casadi.hessian``)."""
    factors = getattr(model, "products", {}).get(point)
    return bool(factors) and any(ca.depends_on(om, model.q) and not ca.is_linear(om, model.q)
                                 for om, _, _ in factors)


def _columns(op, a, b):
    """``op(a, b[:, i])`` column by column (3 x n)."""
    n = b.shape[1]
    return ca.horzcat(*[op(a, b[:, i]) for i in range(n)]) if n else ca.SX(3, 0)


def _congruence(jac, h):
    """``jac^T h jac`` for a symmetric ``h``: each entry once, mirrored (half the
    products of the two matrix products)."""
    m = ca.mtimes(h, jac)
    n = jac.shape[1]
    out = ca.SX(n, n)
    for i in range(n):
        if not jac[:, i].nnz():
            continue
        for j in range(i, n):
            if m[:, j].nnz():
                out[i, j] = ca.dot(jac[:, i], m[:, j])
                if j != i:
                    out[j, i] = out[i, j]
    return out


def force_work_derivatives(model, forces):
    r"""``(gradient, Hessian)`` in ``model.q`` (SX) of :math:`W = \sum_i F_i\cdot p_i`,
    the work of the forces ``forces`` (``[(point, F)]``, each ``F`` a 3 x 1 SX or DM in
    world axes) at points of a spatial ``model``
    (:class:`~sc_casadi.model.spatial.SpatialModel`), by the chain rule through the
    exponentials of their products (the module docstring), the same values as
    ``casadi.hessian`` to rounding. The forces share one pass: a step's own Hessian reads
    the sums over the points beyond it, :math:`f_k = R_{k-1}^T\sum_i F_i` and
    :math:`\sum_i F_i (p_i - p_k)^T` (in its frames), and its cross terms
    :math:`\dot p_{k} \times F` summed the same way, :math:`(\sum_i (p_i - p_{k-1})F_i^T
    - \sum_i (p_i - p_{k-1})\cdot F_i\, I)\,\omega_k + R_{k-1}\zeta_{k,v} \times
    \sum_i F_i`.
    """
    q = model.q
    nq = q.shape[0]
    # the factors in order (ancestors first), and the forces beyond each
    order, beyond, parent = [], {}, {}
    for point, force in forces:
        pos = model.points[point][1] if point in model.points else model.frames[point][1]
        force, before = ca.SX(force), None
        for record in model.products[point]:
            key = id(record)
            if key not in beyond:
                order.append(record)
                beyond[key] = [0, 0]  # sum F_i, sum p_i F_i^T
                parent[key] = before
            total = beyond[key]
            total[0] = total[0] + force
            total[1] = total[1] + ca.mtimes(pos, force.T)
            before = key
    grad, hess = ca.SX(nq, 1), ca.SX(nq, nq)
    cross, upstream = ca.SX(nq, nq), {None: ca.SX(3, nq)}
    step_work = _step_functions()
    lam = ca.SX.sym("lam", 6)
    for record in order:
        om, (rot0, pos0), (rot1, pos1) = record
        key, (f_sum, pf_sum) = id(record), beyond[id(record)]
        above = upstream[parent[key]]
        jac = ca.jacobian(om, q)
        if jac.nnz() == 0:
            upstream[key] = above
            continue
        # psi(Omega) = <A, R(Omega)> + b . t(Omega): the work beyond, in the step's frames
        moment = pf_sum.T - ca.mtimes(f_sum, pos1.T)  # sum F_i (p_i - p_k)^T
        h_psi, g_psi, dexp = step_work(om, ca.mtimes([rot0.T, moment, rot1]),
                                       ca.mtimes(rot0.T, f_sum))
        # the twist's own curvature in q (the Magnus brackets), weighted by grad psi
        h_om = ca.substitute(ca.hessian(ca.dot(lam, om), q)[0], lam, g_psi)
        hess = hess + _congruence(jac, h_psi) + h_om
        grad = grad + ca.mtimes(jac.T, g_psi)
        zeta = ca.mtimes(dexp, jac)
        omega = ca.mtimes(rot0, zeta[:3, :])
        # sum_i pdot_k,i x F_i, pdot_k,i = omega x (p_i - p0) + R0 zeta_v
        arm = pf_sum - ca.mtimes(pos0, f_sum.T)  # sum (p_i - p0) F_i^T
        turn = arm - ca.trace(arm) * ca.DM.eye(3)
        pulled = ca.mtimes(turn, omega) - _columns(ca.cross, f_sum,
                                                    ca.mtimes(rot0, zeta[3:, :]))
        cross = cross + ca.mtimes(above.T, pulled)
        upstream[key] = above + omega
    return grad, hess + cross + cross.T
