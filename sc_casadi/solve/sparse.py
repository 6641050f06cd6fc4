r"""The sparse formulation of equilibrium: body poses as variables, joints as constraints.

In the nested formulation every frame pose is a product of all the transforms before it,
so the Hessian of a tip load is dense and its cost grows like :math:`N^2` or worse in the
number of joints. Here the unknowns are every joint's coordinates *and* every frame's
pose :math:`z = (q_1, P_1, q_2, P_2, \ldots)`, tied by the joint equations

.. math::

    \min_z\; \frac{1}{s}\Big(\sum_j U_j(q_j) + W(P)\Big)
    \quad\text{s.t.}\quad P_j = P_{j-1} \circ T_j(q_j), \qquad j = 1 \ldots N,

where :math:`W` is the load potential written in the frames it acts on. Each constraint
touches one joint and two neighbouring frames, so IPOPT's KKT system is banded and each
iteration costs :math:`O(N)`.

Verification stays exact and linear in :math:`N`: the configuration is rebuilt from ``q``
by forward kinematics (no constraint violation left), the gradient of the *nested*
potential (reverse-mode AD, :math:`O(N)`) must vanish, and stability is tested by a
banded Cholesky factorisation of :math:`\nabla^2 L + \rho A^T A` (Lagrangian Hessian plus
an augmented term on the constraint Jacobian :math:`A`): if it is positive definite for
some :math:`\rho`, the Hessian is positive definite on the constraints' null space
(Finsler's lemma), i.e. the equilibrium is a strict local minimum.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Point, Force, solve_equilibrium
>>> chain = Chain([Flexure(f"f{i}", length=0.1, EI=1.0) for i in range(10)],
...               points={"tip": Point("f9", (0.0, 0.0))})
>>> res = solve_equilibrium(chain, [Force("tip", (0.0, 1.0))], formulation="sparse")
>>> res.converged, res.stable, round(res.points["tip"].y, 6)
(True, True, 0.301721)
"""

import math

import casadi as ca
import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from ..model.loads import check_loads, load_potential, load_values
from ..model.se2 import compose
from ..model.symbolic import build_points, element_inputs
from .interrupt import deferred
from .nested import POLISH_STEPS, CachedProblem, solver_stats
from .pencil import RestPencil
from .verify import (
    EIGEN_TOL,
    GRADIENT_TOL,
    NON_FINITE,
    Verification,
    coordinate_stiffness,
    objective_scale,
    on_box,
    stability,
    step_box,
)

__all__ = ["SparseEquilibriumProblem"]

# Augmentation weights of the Finsler test, relative to |H| / |A^T A|: large enough for the
# constraints to dominate, small enough that rounding cannot hide negative curvature.
RHO = (1.0, 1e1, 1e2, 1e3, 1e4)
# Up to this many coordinates the stability check forms the reduced Hessian exactly.
DENSE_CHECK_MAX = 300


def _joint_function(e):
    """``(P_prev, q, P, p) -> (P - P_prev o T(q), U(q))`` of one element kind (SX)."""
    prev, pose = ca.SX.sym("P_prev", 3), ca.SX.sym("P", 3)
    q, p = ca.SX.sym("q", e.nq), ca.SX.sym("p", getattr(e, "n_inputs", e.n_parameters))
    target = compose((prev[0], prev[1], prev[2]), e.transform(q, p))
    return ca.Function(f"joint_{e.kind}_{e.nq}", [prev, q, pose, p],
                       [pose - ca.vertcat(*target), e.energy(q, p)],
                       ["P_prev", "q", "P", "p"], ["residual", "energy"])


class _Frames:
    """Frame and point poses as the load potential expects them (``.frames``, ``.points``)."""

    def __init__(self, frames, points):
        self.frames, self.points = frames, points


class SparseEquilibriumProblem(CachedProblem):
    """The compiled sparse equilibrium problem of one chain and load structure.

    Offers the interface of :class:`~sc_casadi.EquilibriumProblem` that the load stepping
    uses (``minimise``, ``verify``, ``potential``, ``gradient``, ``model``).
    """

    name = "problem.sparse"
    sparse = True

    def __init__(self, chain, loads, ipopt_options):
        check_loads(loads, chain)
        self.model = model = chain.model()
        self.nq = chain.nq
        p = model.p
        nl = load_values(loads).size
        lv = ca.SX.sym("loads", nl)
        scale = ca.SX.sym("scale")

        # Nested potential and gradient: O(N) graphs (no Hessian), for the checks.
        v_nested = model.energy + load_potential(loads, model, lv)
        ins, names = [model.q, p, lv], ["q", "p", "loads"]
        self.potential = ca.Function("potential", ins, [v_nested, model.energy], names,
                                     ["V", "U"])
        # Each coordinate's own stiffness (coordinate_stiffness): the energy is separable, so
        # its Hessian is diagonal and cheap; the load's measure is its gradient here (O(N)),
        # with the load Hessian's diagonal added by the dense check below DENSE_CHECK_MAX.
        scale_sym = ca.SX.sym("scale")
        work = load_potential(loads, model, lv)
        k_el = ca.diag(ca.hessian(model.energy, model.q)[0])
        grad_work = ca.gradient(work, model.q) if nl else ca.SX(chain.nq, 1)
        gw = ca.fabs(grad_work)
        d = coordinate_stiffness(k_el, gw)
        self.weights = ca.Function("coordinate_weights", [model.q, p, lv, scale_sym],
                                   [ca.sqrt(d / scale_sym), d, k_el],
                                   ["q", "p", "loads", "scale"], ["w", "d", "K_el"])
        self.load_measure = ca.Function("load_measure", [model.q, p, lv], [k_el, gw],
                                        ["q", "p", "loads"], ["K_el", "g_load"])
        # grad V = grad U + grad W: the load's gradient is already built (reverse mode over
        # the whole chain, the expensive one), the energy's is separable and cheap.
        self.gradient = ca.Function("gradient", ins,
                                    [ca.gradient(model.energy, model.q) + grad_work], names,
                                    ["grad"])

        # Decision variables interleaved per element, so the KKT matrix is banded. The graph
        # is MX: one SX joint function per element *kind*, applied with ``map`` to every
        # element of that kind, so derivatives are generated once per kind, not per element.
        q_index, pose_index, offsets, nz = [], [], [], 0
        for e in chain.elements:
            offsets.append(nz)
            q_index += list(range(nz, nz + e.nq))
            pose_index += list(range(nz + e.nq, nz + e.nq + 3))
            nz += e.nq + 3
        z = ca.MX.sym("z", nz)
        pm = ca.MX.sym("p", p.numel())
        lvm, scalem = ca.MX.sym("loads", nl), ca.MX.sym("scale")
        zb = ca.vertcat(pm[:3], z)  # index 0..2: the base pose, then z shifted by 3
        groups = {}
        ip = 3
        inputs = element_inputs(chain)  # a split flexure also reads its split arc lengths
        for j, e in enumerate(chain.elements):
            prev = 0 if j == 0 else 3 + offsets[j - 1] + chain.elements[j - 1].nq
            groups.setdefault(e.structure(), []).append(
                (j, e, prev, 3 + offsets[j], ip))
            ip += e.n_parameters
        residual_parts, order, energy = [], [], 0
        for members in groups.values():
            e0 = members[0][1]
            fun = _joint_function(e0)
            k = len(members)
            pick = np.array([[m[2] + i for i in range(3)] for m in members]).T
            qpick = np.array([[m[3] + i for i in range(e0.nq)] for m in members]).T
            ppick = np.array([[m[3] + e0.nq + i for i in range(3)] for m in members]).T
            parpick = np.array([inputs[m[1].name] for m in members]).T

            def take(vec, idx):
                return ca.reshape(vec[idx.T.ravel().tolist()], idx.shape[0], idx.shape[1])

            res, en = fun.map(k, "serial")(
                take(zb, pick), take(zb, qpick) if e0.nq else ca.MX(0, k),
                take(zb, ppick), take(pm, parpick))
            residual_parts.append(ca.vec(res))
            order += [m[0] for m in members]
            energy = energy + ca.sum2(en)
        # Constraints back in element order: element j's 3 residuals at rows 3j..3j+2.
        stacked = ca.vertcat(*residual_parts)
        rank = np.argsort(np.repeat(order, 3) * 3 + np.tile([0, 1, 2], len(order)),
                          kind="stable")
        g = stacked[rank.tolist()]
        frames = {"base": (pm[0], pm[1], pm[2])}
        bodies, prev, jp = {}, "base", 3  # (element, proximal pose, q, p) for points along
        for j, e in enumerate(chain.elements):
            o = offsets[j] + e.nq
            frames[e.name] = (z[o], z[o + 1], z[o + 2])
            bodies[e.name] = (e, frames[prev], z[offsets[j]:offsets[j] + e.nq],
                              pm[inputs[e.name]])
            prev, jp = e.name, jp + e.n_parameters
        points = {}
        build_points(chain.points, pm, ip, frames, points, bodies)
        f = (energy + load_potential(loads, _Frames(frames, points), lvm)) / scalem
        self.q_index = np.array(q_index, dtype=int)
        self.pose_index = np.array(pose_index, dtype=int)
        self.nz, self.ng = nz, g.numel()
        p, lv, scale = pm, lvm, scalem

        # Variables scaled as the nested formulation's, x = w z, with w = 1 except for the
        # coordinates the loads dominate (free and soft pins: see minimise), so IPOPT's
        # absolute tolerance means the same at a soft coordinate as at a stiff one. The
        # derivative functions below, called with w = 1, are those of z.
        wz = ca.MX.sym("w", nz)
        x = ca.MX.sym("x", nz)
        f, g = ca.substitute([f, g], [z], [x / wz])
        par = ca.vertcat(p, lv, scale, wz)
        opts = {"ipopt." + k: val for k, val in ipopt_options.items()}
        opts.update({"print_time": False, "error_on_fail": False})
        self.solver = ca.nlpsol("equilibrium_sparse", "ipopt",
                                {"x": x, "p": par, "f": f, "g": g}, opts)
        # The solver's own derivative functions serve the stability test (built once).
        self.grad_f = self.solver.get_function("nlp_grad_f")
        self.jac_g = self.solver.get_function("nlp_jac_g")
        self.hess_l = self.solver.get_function("nlp_hess_l")  # upper triangle

    # -- the interface the load stepping uses ---------------------------------------------
    def _z(self, q, p):
        """Full variable vector of configuration ``q`` (poses by forward kinematics)."""
        frames = np.array(self.model.kinematics(q, p)[0])[:, 1:]
        z = np.empty(self.nz)
        z[self.q_index] = q
        z[self.pose_index] = frames.T.ravel()
        return z

    def minimise(self, q0, p, lv, scale, method="auto", known=None):
        """One IPOPT solve from ``q0``: ``(q, status, iterations, success, None)`` (no
        Newton path here: IPOPT's banded KKT is already linear in the chain's length,
        whatever ``method``; nothing learned to hand on)."""
        d, k_el, _ = self._yardstick(q0, p, lv, scale)
        scale = objective_scale(scale, d, k_el)
        lo, hi = np.full(self.nz, -np.inf), np.full(self.nz, np.inf)
        lo[self.q_index], hi[self.q_index] = step_box(q0, d, k_el)
        w = np.ones(self.nz)
        loose = d > k_el
        w[self.q_index[loose]] = np.sqrt(d[loose] / scale)
        if not (np.all(np.isfinite(w)) and np.all(w > 0) and not np.any(np.isnan(lo * w))
                and not np.any(np.isnan(hi * w)) and np.all(np.isfinite(q0))):
            return np.asarray(q0, dtype=float), NON_FINITE, 0, False, None
        with deferred():
            sol = self.solver(x0=self._z(q0, p) * w, p=np.concatenate([p, lv, [scale], w]),
                              lbg=0, ubg=0, lbx=lo * w, ubx=hi * w)
        stats = solver_stats(self.solver)
        z = np.array(sol["x"]).ravel() / w
        q = z[self.q_index]
        ok = (bool(stats.get("success", False)) and bool(np.all(np.isfinite(q)))
              and not on_box(q, lo[self.q_index], hi[self.q_index]))
        if ok:
            q = self.polish_answer(q, p, lv, scale)
        return (q, stats.get("return_status", "unknown"), int(stats.get("iter_count", 0)), ok,
                None)

    def verify(self, q, p, lv, scale, eigenvalues=True, known=None):
        """The checks of the nested formulation, per coordinate, from sparse pieces.

        Gradient: ``max |g_i| / d_i`` of the nested potential. Stability: up to
        ``DENSE_CHECK_MAX`` coordinates the exact reduced Hessian ``Z^T H Z`` (``Z`` the
        tangent of the joint constraints, by sparse solves) and the eigenvalues of
        ``D^-1/2 K D^-1/2``, as in the nested formulation; above, the Finsler test on
        ``H +- eps D + rho A^T A`` (banded Cholesky).
        """
        grad = np.array(self.gradient(q, p, lv)).ravel()
        gnorm = float(np.max(np.abs(grad))) if grad.size else 0.0
        if not np.all(np.isfinite(grad)):
            return Verification(math.inf, math.inf, False, False, np.zeros(0), None)
        d, k_el, k = self._yardstick(q, p, lv, scale)
        if d is None:
            return Verification(math.inf, math.inf, False, False, np.zeros(0), None)
        rel = float(np.max(np.abs(grad) / d)) if grad.size else 0.0
        if k is not None:
            s = 1.0 / np.sqrt(d)
            mu, u = np.linalg.eigh(k * s[:, None] * s[None, :])
            stable, neutral = stability(mu[0])
            return Verification(gnorm, rel, stable, neutral, np.linalg.eigvalsh(k),
                                None if stable else s * u[:, 0], float(mu[0]))
        scale = objective_scale(scale, d, k_el)
        jac, a_pose, hess = self._lagrangian(q, p, lv, scale)
        if not np.all(np.isfinite(hess.data)):
            return Verification(math.inf, math.inf, False, False, np.zeros(0), None)
        gram = (jac.T @ jac).tocsc()
        shift = np.zeros(self.nz)
        shift[self.q_index] = EIGEN_TOL * d / scale  # eps D in the solver's scaled units
        top = max(float(np.max(np.abs(hess.diagonal()))), 1e-300)
        rhos = top / max(float(np.max(gram.diagonal())), 1e-300) * np.array(RHO)

        def definite(sign):
            h = hess + scipy.sparse.diags(sign * shift)
            return any(_banded_cholesky_ok(h + rho * gram, margin=0.0) for rho in rhos)

        stable = definite(+1.0)  # K + eps D > 0: no eigenvalue below -eps
        neutral = stable and not definite(-1.0)
        return Verification(gnorm, rel, stable, neutral, np.zeros(0), None)

    def polish_answer(self, q, p, lv, scale):
        """Newton steps after IPOPT while the gradient test fails (see the nested
        formulation's): the formulation's one Newton step, on the banded KKT system
        ``[H A^T; A 0]`` of :meth:`_lagrangian`'s pieces (a sparse solve, O(N)), for every
        size (IPOPT's absolute tolerance leaves round-off behind in a chain of many thousand
        elements, and a soft pin short of balance in a short one)."""
        rel = self.relative_gradient(q, p, lv, scale)
        for _ in range(POLISH_STEPS):
            if not rel > GRADIENT_TOL:  # balanced, or not finite: nothing to polish
                break
            s = objective_scale(scale, *self._yardstick(q, p, lv, scale)[:2])
            jac, _, hess, grad_f, lam = self._lagrangian(q, p, lv, s, full=True)
            kkt = scipy.sparse.bmat([[hess, jac.T], [jac, None]], format="csc")
            rhs = np.concatenate([-(grad_f + jac.T @ lam), np.zeros(self.ng)])
            try:
                step = scipy.sparse.linalg.spsolve(kkt, rhs)[:self.nz]
            except RuntimeError:  # a singular KKT matrix
                break
            trial = q + step[self.q_index]
            rel_trial = self.relative_gradient(trial, p, lv, scale)
            if not rel_trial < rel:
                break
            q, rel = trial, rel_trial
        return q

    def relative_gradient(self, q, p, lv, scale):
        """``max |g_i| / d_i`` at ``q`` (inf where not finite)."""
        g = np.array(self.gradient(q, p, lv)).ravel()
        d = self._yardstick(q, p, lv, scale)[0]
        if d is None or not np.all(np.isfinite(g)):
            return math.inf
        return float(np.max(np.abs(g) / d, initial=0.0))

    def _yardstick(self, q, p, lv, scale):
        """``(d, K_el diagonal, K or None)`` at ``q``: each coordinate's yardstick
        (:func:`~sc_casadi.solve.verify.coordinate_stiffness`). Up to ``DENSE_CHECK_MAX``
        coordinates the load's measure takes the load Hessian's diagonal from the exact
        reduced Hessian ``K``; above, the load's gradient alone (O(N))."""
        k_el, gw = (np.array(a).ravel() for a in self.load_measure(q, p, lv))
        if self.nq > DENSE_CHECK_MAX:
            return coordinate_stiffness(k_el, gw), k_el, None
        s = objective_scale(scale, coordinate_stiffness(k_el, gw), k_el)
        jac, a_pose, hess = self._lagrangian(q, p, lv, s)
        if not np.all(np.isfinite(hess.data)):
            return None, k_el, None
        k = self._reduced(jac, a_pose, hess, s)
        return coordinate_stiffness(k_el, np.hypot(gw, np.diag(k) - k_el)), k_el, k

    def _lagrangian(self, q, p, lv, scale, full=False):
        """``(A, A_P^T, H)`` at configuration ``q``: the joint constraints' Jacobian, its pose
        columns transposed, and the Hessian of the Lagrangian with the multipliers of ``q``;
        with ``full`` also the objective's gradient and those multipliers."""
        z, par = self._z(q, p), np.concatenate([p, lv, [scale], np.ones(self.nz)])
        grad_f = np.array(self.grad_f(z, par)[1]).ravel()
        jac = _to_scipy(self.jac_g(z, par)[1])
        # Multipliers of the exact configuration from the pose rows of A^T lam = -grad f:
        # that block is square and block-bidiagonal (identity on its diagonal), so the sparse
        # solve is O(N); the q rows then hold exactly the nested gradient.
        a_pose = jac[:, self.pose_index].T.tocsc()
        lam = scipy.sparse.linalg.spsolve(a_pose, -grad_f[self.pose_index])
        hess = _full(_to_scipy(self.hess_l(z, par, 1.0, lam)))
        return (jac, a_pose, hess, grad_f, lam) if full else (jac, a_pose, hess)

    def _reduced(self, jac, a_pose, hess, scale):
        """The nested tangent stiffness ``K = s Z^T H Z`` (dense, ``nq x nq``) from the sparse
        pieces, with ``Z = dz/dq`` the tangent of the joint constraints."""
        # Z: identity on q, -A_P^-1 A_q on the poses (sparse solves).
        a_q = jac[:, self.q_index].tocsc()
        dpose = scipy.sparse.linalg.spsolve(a_pose.T.tocsc(), -a_q.toarray())
        zmat = np.zeros((self.nz, self.nq))
        zmat[self.q_index] = np.eye(self.nq)
        zmat[self.pose_index] = np.asarray(dpose).reshape(len(self.pose_index), self.nq)
        k = scale * (zmat.T @ (hess @ zmat))
        return 0.5 * (k + k.T)

    def projection(self, q, p, lv, scale, known=None):
        """``(K, None)``: the tangent stiffness of the nested formulation, reduced from the
        sparse Hessian of the Lagrangian, :math:`K = s\\, Z^T H Z` (``Z`` the tangent of the
        joint constraints); every joint motion is allowed. Dense ``nq x nq``, formed in
        :math:`O(N^2)` memory without the nested Hessian's :math:`O(N^3)` graph."""
        jac, a_pose, hess = self._lagrangian(q, p, lv, scale)
        if not np.all(np.isfinite(hess.data)):
            return np.full((self.nq, self.nq), np.nan), None
        return self._reduced(jac, a_pose, hess, scale), None

    def rest_pencil(self, q, p, v, scale):
        """The KKT pencil of buckling about ``q`` for the load pattern ``v``.

        ``KKT(lam) = K0 + lam K1`` (scipy CSC), singular exactly where the reduced tangent
        stiffness :math:`K_{el}(q) + \\lambda K_{load}(q)` of the nested formulation is: the
        pose rows of the multipliers are solved so the constraint curvature terms reproduce
        the second derivatives of the nested kinematics. A
        :class:`~sc_casadi.solve.pencil.RestPencil` whose ``q_index`` picks the joint
        coordinates out of its vectors.
        """
        z = self._z(q, p)
        par0 = np.concatenate([p, 0.0 * v, [scale], np.ones(self.nz)])
        par1 = np.concatenate([p, v, [scale], np.ones(self.nz)])
        jac = _to_scipy(self.jac_g(z, par0)[1])
        a_pose = jac[:, self.pose_index].T.tocsc()
        g0 = np.array(self.grad_f(z, par0)[1]).ravel()
        g1 = np.array(self.grad_f(z, par1)[1]).ravel() - g0
        mu0 = scipy.sparse.linalg.spsolve(a_pose, -g0[self.pose_index])
        mu1 = scipy.sparse.linalg.spsolve(a_pose, -g1[self.pose_index])
        h0 = _full(_to_scipy(self.hess_l(z, par0, 1.0, mu0)))
        h1 = _full(_to_scipy(self.hess_l(z, par1, 1.0, mu0 + mu1))) - h0
        m = self.ng
        k0 = scipy.sparse.bmat([[h0, jac.T], [jac, None]], format="csc")
        k1 = scipy.sparse.bmat([[h1, None], [None, scipy.sparse.csc_matrix((m, m))]],
                               format="csc")
        unbalanced = (np.array(self.gradient(q, p, v)).ravel()
                      - np.array(self.gradient(q, p, 0 * v)).ravel())
        return RestPencil(k0, k1, None, unbalanced, q_index=self.q_index)


def _full(upper):
    """The symmetric matrix of its upper triangle (as the solver's Hessian gives it)."""
    return (upper + scipy.sparse.triu(upper, k=1).T).tocsc()


def _to_scipy(m):
    """A casadi DM as a scipy CSC matrix (structural zeros kept out)."""
    m = ca.DM(m)
    rows, cols = m.sparsity().get_triplet()
    return scipy.sparse.csc_matrix((np.array(m.nonzeros()), (rows, cols)), shape=m.shape)


def _banded_cholesky_ok(h, margin):
    """Is the sparse symmetric ``h`` positive definite by ``margin``? A banded Cholesky
    factorisation of ``h - margin I`` in the variables' (banded) order."""
    # Imported here: scipy.linalg takes a fifth of a second to import, and only a long
    # chain's check needs it (start-up of every command, issue 12).
    import scipy.linalg

    h = scipy.sparse.triu(h).tocoo()
    n = h.shape[0]
    if n == 0:
        return True
    band = int(np.max(h.col - h.row)) if h.nnz else 0
    ab = np.zeros((band + 1, n))
    np.add.at(ab, (band + h.row - h.col, h.col), h.data)
    ab[band] -= margin
    try:
        scipy.linalg.cholesky_banded(ab, lower=False, check_finite=True)
    except (np.linalg.LinAlgError, ValueError):
        return False
    return True
