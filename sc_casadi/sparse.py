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

import casadi as ca
import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from .chain import compose
from .equilibrium import DEFAULT_IPOPT_OPTIONS, EIGEN_TOL, Verification
from .loads import check_loads, load_potential, load_structure, load_values

__all__ = ["SparseEquilibriumProblem"]

RHO = (1e2, 1e4, 1e6, 1e8)


class _Frames:
    """Frame and point poses as the load potential expects them (``.frames``, ``.points``)."""

    def __init__(self, frames, points):
        self.frames, self.points = frames, points


class SparseEquilibriumProblem:
    """The compiled sparse equilibrium problem of one chain and load structure.

    Offers the interface of :class:`~sc_casadi.EquilibriumProblem` that the load stepping
    uses (``minimise``, ``verify``, ``potential``, ``gradient``, ``model``).
    """

    _cache = {}

    @classmethod
    def of(cls, chain, loads, options=None):
        opts = dict(DEFAULT_IPOPT_OPTIONS)
        opts.update(options or {})
        key = (chain.structure(), load_structure(loads), tuple(sorted(opts.items())))
        if key not in cls._cache:
            cls._cache[key] = cls(chain, loads, opts)
        return cls._cache[key]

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
        self.gradient = ca.Function("gradient", ins, [ca.gradient(v_nested, model.q)], names,
                                    ["grad"])

        # Decision variables interleaved per element, so the KKT matrix is banded.
        zs, q_index, pose_index, cons = [], [], [], []
        frames = {"base": (p[0], p[1], p[2])}
        prev, ip, nz, energy = frames["base"], 3, 0, 0
        for e in chain.elements:
            qe = ca.SX.sym(f"q_{e.name}", e.nq)
            pose = ca.SX.sym(f"P_{e.name}", 3)
            pe = p[ip:ip + e.n_parameters]
            ip += e.n_parameters
            zs += [qe, pose]
            q_index += list(range(nz, nz + e.nq))
            pose_index += list(range(nz + e.nq, nz + e.nq + 3))
            nz += e.nq + 3
            target = compose(prev, e.transform(qe, pe))
            cons.append(pose - ca.vertcat(*target))
            energy = energy + e.energy(qe, pe)
            prev = (pose[0], pose[1], pose[2])
            frames[e.name] = prev
        points = {}
        for name, pt in chain.points.items():
            points[name] = compose(frames[pt.frame], (p[ip], p[ip + 1], 0.0))
            ip += 2
        z = ca.vertcat(*zs)
        g = ca.vertcat(*cons)
        f = (energy + load_potential(loads, _Frames(frames, points), lv)) / scale
        self.q_index = np.array(q_index, dtype=int)
        self.pose_index = np.array(pose_index, dtype=int)
        self.nz, self.ng = nz, g.numel()

        par = ca.vertcat(p, lv, scale)
        opts = {"ipopt." + k: val for k, val in ipopt_options.items()}
        opts.update({"print_time": False, "error_on_fail": False})
        self.solver = ca.nlpsol("equilibrium_sparse", "ipopt",
                                {"x": z, "p": par, "f": f, "g": g}, opts)
        lam = ca.SX.sym("lam_g", self.ng)
        rho = ca.SX.sym("rho")
        jac = ca.jacobian(g, z)
        lagrangian = f + ca.dot(lam, g)
        hess = ca.hessian(lagrangian, z)[0] + rho * ca.mtimes(jac.T, jac)
        self.augmented_hessian = ca.Function(
            "augmented_hessian", [z, par, lam, rho], [hess], ["z", "p", "lam_g", "rho"], ["H"])
        self.multipliers = ca.Function(
            "multipliers", [z, par], [ca.gradient(f, z), jac], ["z", "p"], ["grad_f", "A"])

    # -- the interface the load stepping uses ---------------------------------------------
    def _z(self, q, p):
        """Full variable vector of configuration ``q`` (poses by forward kinematics)."""
        frames = np.array(self.model.kinematics(q, p)[0])[:, 1:]
        z = np.empty(self.nz)
        z[self.q_index] = q
        z[self.pose_index] = frames.T.ravel()
        return z

    def minimise(self, q0, p, lv, scale):
        """One IPOPT solve from ``q0``: ``(q, status, iterations, success)``."""
        sol = self.solver(x0=self._z(q0, p), p=np.concatenate([p, lv, [scale]]), lbg=0, ubg=0)
        stats = self.solver.stats()
        z = np.array(sol["x"]).ravel()
        q = z[self.q_index]
        ok = bool(stats.get("success", False)) and np.all(np.isfinite(q))
        return q, stats.get("return_status", "unknown"), int(stats.get("iter_count", 0)), ok

    def verify(self, q, p, lv, scale):
        """Gradient of the nested potential, and the augmented-Hessian Cholesky test."""
        grad = np.array(self.gradient(q, p, lv)).ravel()
        gnorm = float(np.max(np.abs(grad))) if grad.size else 0.0
        z, par = self._z(q, p), np.concatenate([p, lv, [scale]])
        grad_f, jac = self.multipliers(z, par)
        jac = _to_scipy(jac)
        # Multipliers of the exact configuration from the pose rows of A^T lam = -grad f:
        # that block is square and block-bidiagonal (identity on its diagonal), so the sparse
        # solve is O(N); the q rows then hold exactly the nested gradient checked above.
        a_pose = jac[:, self.pose_index].T.tocsc()
        lam = scipy.sparse.linalg.spsolve(a_pose, -np.array(grad_f).ravel()[self.pose_index])
        stable = False
        for rho in RHO:
            h = self.augmented_hessian(z, par, lam, rho)
            if _banded_cholesky_ok(h, margin=EIGEN_TOL):
                stable = True
                break
        return Verification(gnorm, gnorm / scale, stable, False, np.zeros(0), None)


def _to_scipy(m):
    """A casadi DM as a scipy CSC matrix (structural zeros kept out)."""
    m = ca.DM(m)
    rows, cols = m.sparsity().get_triplet()
    return scipy.sparse.csc_matrix((np.array(m.nonzeros()), (rows, cols)), shape=m.shape)


def _banded_cholesky_ok(h, margin):
    """Is the sparse symmetric ``h`` (casadi DM) positive definite by ``margin``? Banded
    Cholesky of ``h - margin I`` in the variables' (banded) order."""
    h = ca.DM(h)
    rows, cols = h.sparsity().get_triplet()
    rows, cols = np.asarray(rows), np.asarray(cols)
    vals = np.array(h.nonzeros())
    n = h.size1()
    if n == 0:
        return True
    band = int(np.max(np.abs(rows - cols))) if rows.size else 0
    ab = np.zeros((band + 1, n))
    upper = rows <= cols
    ab[band + rows[upper] - cols[upper], cols[upper]] = vals[upper]
    ab[band] -= margin
    try:
        scipy.linalg.cholesky_banded(ab, lower=False, check_finite=True)
    except (np.linalg.LinAlgError, ValueError):
        return False
    return True
