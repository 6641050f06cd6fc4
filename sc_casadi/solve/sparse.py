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
potential (reverse-mode AD, :math:`O(N)`) must vanish, and stability is the nested
formulation's one test, at every size: :math:`D^{-1/2} K D^{-1/2} \pm \epsilon I` positive
definite (``EIGEN_TOL``), with :math:`K = s\, Z^T H Z` the reduced Hessian (``H`` the
Hessian of the Lagrangian, ``Z`` the tangent of the joint constraints). Its Cholesky
factorisation is made without forming :math:`K`: the KKT matrix
:math:`\begin{bmatrix} H - \sigma\epsilon D/s & A^T \\ A & 0 \end{bmatrix}` is
block tridiagonal in the elements' order (element ``j``'s coordinates, pose and joint
multipliers), and eliminating it from the tip, each pose with its multipliers exactly
(the pivot :math:`\begin{bmatrix} W & I \\ I & 0\end{bmatrix}` has the exact inverse
:math:`\begin{bmatrix} 0 & I \\ I & -W\end{bmatrix}`), leaves as the coordinates'
pivots the block Cholesky factors of :math:`(K - \sigma\epsilon D)/s` in reverse element
order (Haynsworth's inertia additivity): :math:`O(N)`, and as accurate as the dense
factorisation (no augmentation weight that rounding must not swamp). The yardsticks
``d`` read the diagonal of :math:`K` from the same elimination with the coordinates held.
At an unstable point too large to form :math:`K` densely, the same elimination with each
coordinates' pivot split by its eigenvalues (a block :math:`LDL^T`) counts the negative
eigenvalues of :math:`(K \mp \epsilon D)/s` (Sylvester's law of inertia): how many
directions lie in the one rule's unstable and neutral bands (``Verification.bands``).

IPOPT's answer is finished by the formulation's one compiled Newton step,
``sc_sparse_kkt_step`` (:attr:`SparseEquilibriumProblem.kkt_step`): the same banded KKT
system, solved by CasADi's sparse LU in the elements' order, :math:`O(N)`.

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

from ..cache import cached_part
from ..model.loads import check_loads, load_potential, load_values
from ..model.se2 import compose
from ..model.symbolic import build_points, element_inputs
from .interrupt import deferred
from .linalg import cholesky_forward, solve_reported
from .nested import POLISH_STEPS, CachedProblem, solver_stats
from .pencil import RestPencil
from .verify import (
    EIGEN_TOL,
    GRADIENT_TOL,
    NON_FINITE,
    TINY,
    UNVERIFIABLE,
    Verification,
    coordinate_stiffness,
    factored_stability,
    neutral_margin,
    objective_scale,
    on_box,
    step_box,
    unstable_directions,
)
from .verify import definite as dense_definite

__all__ = ["SparseEquilibriumProblem"]

# Up to this many coordinates the verification also forms the reduced Hessian K densely, for
# the eigenvalues a result reports and the mode of a saddle (the verdict never reads them:
# it is the one Cholesky test of reduced_definite at every size), and the solver's scaling
# takes the verdict's yardsticks (above, the load's gradient alone: see _scaling).
DENSE_CHECK_MAX = 300
# The widest band of elements (a load coupling element j to element j - BAND_MAX) that the
# verification eliminates element by element; wider, it factorises the dense reduced Hessian.
BAND_MAX = 4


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
        # with the reduced load Hessian's diagonal added by _yardstick (O(N) too).
        work = load_potential(loads, model, lv)
        k_el = ca.diag(ca.hessian(model.energy, model.q)[0])
        grad_work = ca.gradient(work, model.q) if nl else ca.SX(chain.nq, 1)
        gw = ca.fabs(grad_work)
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
        self._layout = _block_layout([e.nq for e in chain.elements], offsets, nz)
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
        d, k_el = self._scaling(q0, p, lv, scale)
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

        Gradient: ``max |g_i| / d_i`` of the nested potential. Stability: the one test of
        every formulation, ``D^-1/2 K D^-1/2 + EIGEN_TOL I`` positive definite (stable) and
        ``D^-1/2 K D^-1/2 - EIGEN_TOL I`` not (neutral), by the Cholesky factorisation of
        :func:`reduced_definite` on the banded KKT matrix, at every size. Up to
        ``DENSE_CHECK_MAX`` coordinates the reduced ``K`` is also formed densely for what a
        result reports (its eigenvalues, the margin and a saddle's mode), never for the
        verdict; above, an unstable point's ``bands`` count its directions in the rule's
        unstable and neutral bands (:meth:`_bands`, the inertia: no eigenvalues).
        """
        grad = np.array(self.gradient(q, p, lv)).ravel()
        gnorm = float(np.max(np.abs(grad))) if grad.size else 0.0
        if not np.all(np.isfinite(grad)):
            return UNVERIFIABLE
        d, k_el, pieces = self._yardstick(q, p, lv, scale)
        if d is None:
            return UNVERIFIABLE
        rel = float(np.max(np.abs(grad) / d)) if grad.size else 0.0
        s, jac, a_pose, hess, blocks, rec = pieces
        shift = EIGEN_TOL * d / s  # eps D in the solver's scaled units

        k = None
        if blocks is None:  # a load couples distant elements: the same test, densely
            k = self._reduced(jac, a_pose, hess, s)
            ks = k / np.sqrt(d)[:, None] / np.sqrt(d)[None, :]

        def definite(sign):  # (K - sign eps D) / s positive definite
            if blocks is None:
                return dense_definite(ks, sign * EIGEN_TOL)
            return reduced_definite(blocks, self._layout, sign * shift, rec)

        # The one rule's bands from the two factorisations (verify.factored_stability).
        stable, neutral = factored_stability(definite)
        if self.nq > DENSE_CHECK_MAX:  # at an unstable point, the bands' counts (inertia)
            bands = None if stable else self._bands(blocks, shift, rec,
                                                        ks if blocks is None else None)
            return Verification(gnorm, rel, stable, neutral, np.zeros(0), None, bands=bands)
        if k is None:
            k = self._reduced(jac, a_pose, hess, s)
        if not (eigenvalues or not stable):  # the spectrum left to be computed when read
            return Verification(gnorm, rel, stable, neutral, np.zeros(0), None, stiffness=k)
        sc = 1.0 / np.sqrt(d)
        try:
            mu, u = np.linalg.eigh(k * sc[:, None] * sc[None, :])
            w = np.linalg.eigvalsh(k)
        except np.linalg.LinAlgError:  # entries near overflow: nothing can be verified
            return UNVERIFIABLE
        return Verification(gnorm, rel, stable, neutral, w, None if stable else sc * u[:, 0],
                            float(mu[0]), scaled=mu)

    def _bands(self, blocks, shift, rec, ks=None):
        """``(unstable, neutral)``: how many eigenvalues of the scaled reduced Hessian
        ``D^-1/2 K D^-1/2`` lie in the one rule's bands (:func:`~sc_casadi.solve.verify.
        stability`: at or below ``-EIGEN_TOL``; within ``EIGEN_TOL`` of zero), without them:
        the negative eigenvalues of ``D^-1/2 K D^-1/2 -+ EIGEN_TOL I`` counted by
        :func:`reduced_inertia` (Sylvester: those of ``(K -+ EIGEN_TOL D) / s``), O(N); from
        the eigenvalues of the dense ``ks`` where a load couples distant elements. None
        where a pivot is exactly singular."""
        if blocks is None:
            mu = np.linalg.eigvalsh(ks)
            return unstable_directions(mu), int(np.sum(neutral_margin(mu)))
        below, within = (reduced_inertia(blocks, self._layout, sign * shift, rec,
                                         self._inertia_kernel if rec is not None else None)
                         for sign in (-1.0, 1.0))
        if below is None or within is None:
            return None
        return below, within - below

    def polish_answer(self, q, p, lv, scale):
        """Newton steps after IPOPT while the gradient test fails and each step shrinks it
        (see the nested formulation's): the formulation's one compiled step,
        :attr:`kkt_step`, on the banded KKT system ``[H A^T; A 0]`` (a sparse solve, O(N)),
        for every size (IPOPT's absolute tolerance leaves round-off behind in a chain of many
        thousand elements, and a soft pin short of balance in a short one). The measure is
        :meth:`relative_gradient`; an answer that passes is untouched."""
        rel = self.relative_gradient(q, p, lv, scale)
        for _ in range(POLISH_STEPS):
            if not rel > GRADIENT_TOL:  # balanced, or not finite: nothing to polish
                break
            s = objective_scale(scale, *self._scaling(q, p, lv, scale))
            try:
                trial = np.array(self.kkt_step(q, p, lv, s)[0]).ravel()
            except RuntimeError:  # the sparse factorisation failed: a singular KKT matrix
                break
            rel_trial = self.relative_gradient(trial, p, lv, scale)
            if not rel_trial < rel:  # not finite, or no better: keep what IPOPT gave
                break
            q, rel = trial, rel_trial
        return q

    @cached_part
    def kkt_step(self):
        r"""The formulation's one Newton step, compiled once per structure (built when
        first asked for): ``sc_sparse_kkt_step: (q, p, loads, scale) -> (q_next, step)``.

        At the exact configuration of ``q`` (frame poses :math:`P(q)` by forward kinematics,
        so :math:`A\,\delta z = 0` is the only constraint row), with the multipliers
        :math:`\lambda` of the pose rows of :math:`A^T \lambda = -\nabla f` (the rows
        left are then the nested gradient, :math:`Z^T \nabla f = \nabla_q V / s`):

        .. math::

            \begin{bmatrix} H & A^T \\ A & 0 \end{bmatrix}
            \begin{bmatrix} \delta z \\ \delta\lambda \end{bmatrix}
            = -\begin{bmatrix} \nabla f + A^T \lambda \\ 0 \end{bmatrix},
            \qquad q_{next} = q + \delta z_q ,

        ``H`` the Hessian of the Lagrangian :math:`f + \lambda^T g` (the NLP's own
        derivative functions, ``f`` the potential over ``scale``), i.e. the Newton step
        :math:`(Z^T H Z)\,\delta q = -Z^T \nabla f` of the nested potential, without
        forming :math:`Z`. Both sparse solves are CasADi's (``csparse``, a sparse LU), the
        KKT matrix ordered by element (each element's coordinates, pose and joint
        multipliers: banded), so the step costs O(N) in the chain's length. Unguarded:
        :meth:`polish_answer` keeps a step only where the gradient measure falls.
        """
        nq, nz, ng = self.nq, self.nz, self.ng
        q = ca.MX.sym("q", nq)
        p = ca.MX.sym("p", self.model.p.numel())
        lv = ca.MX.sym("loads", self.potential.nnz_in(2))
        s = ca.MX.sym("scale")
        frames = self.model.kinematics(q, p)[0]
        order = np.empty(nz, dtype=int)  # z from (q, the element frames' poses)
        order[self.q_index] = np.arange(nq)
        order[self.pose_index] = nq + np.arange(self.pose_index.size)
        z = ca.vertcat(q, ca.vec(frames[:, 1:]))[order.tolist()]
        par = ca.vertcat(p, lv, s, ca.DM.ones(nz))
        grad_f = self.grad_f(z, par)[1]
        jac = self.jac_g(z, par)[1]
        pose = self.pose_index.tolist()
        lam = ca.solve(jac[:, pose].T, -grad_f[pose], "csparse")
        hess = ca.triu2symm(self.hess_l(z, par, 1.0, lam))
        kkt = ca.blockcat([[hess, jac.T], [jac, ca.MX(ng, ng)]])
        rhs = ca.vertcat(-(grad_f + ca.mtimes(jac.T, lam)), ca.MX(ng, 1))
        _, group, local, _ = self._layout
        band = np.lexsort((local, group)).tolist()  # by element: a banded matrix
        sol = ca.solve(kkt[band, band], rhs[band], "csparse")
        step = sol[np.argsort(band)[self.q_index].tolist()]
        return ca.Function("sc_sparse_kkt_step", [q, p, lv, s], [q + step, step],
                           ["q", "p", "loads", "scale"], ["q_next", "step"])

    def relative_gradient(self, q, p, lv, scale):
        """``max |g_i| / d_i`` at ``q`` (inf where not finite): the gradient measure of
        :meth:`verify`, on :meth:`_scaling`'s yardsticks (above ``DENSE_CHECK_MAX``
        coordinates never below :meth:`verify`'s, so an answer it passes passes there)."""
        g = np.array(self.gradient(q, p, lv)).ravel()
        d = self._scaling(q, p, lv, scale)[0]
        if d is None or not np.all(np.isfinite(g)):
            return math.inf
        return float(np.max(np.abs(g) / d, initial=0.0))

    @cached_part
    def _kernels(self):
        """The compiled recursion of :func:`_pose_recursion` for this chain's elements."""
        r = int(self._layout[0].max(initial=0))
        return _recursion_kernels(r) if r else None

    @cached_part
    def _inertia_kernel(self):
        """The compiled inertia count of the recursion (:func:`_inertia_kernel`), built
        when an unstable point first asks for its bands."""
        return _inertia_kernel(int(self._layout[0].max(initial=0)))

    def weights(self, q, p, lv, scale):
        """``(w, d, K_el diagonal)`` at ``q``, as the nested formulation's
        ``coordinate_weights``: each coordinate's yardstick ``d`` (the exact one of
        :meth:`_yardstick`, the load's measure from its gradient and its reduced Hessian
        diagonal, O(N)) and ``w = sqrt(d / scale)``. Not the gradient's measure alone: at an
        equilibrium a free pin's load gradient vanishes, so it would take the floor where its
        load is all in the Hessian (P L for a free base pin). Where the Hessian is not finite,
        the gradient's measure."""
        d, k_el, _ = self._yardstick(q, p, lv, scale)
        if d is None:
            k_el, gw = (np.array(a).ravel() for a in self.load_measure(q, p, lv))
            d = coordinate_stiffness(k_el, gw)
        return np.sqrt(d / scale), d, k_el

    def _scaling(self, q, p, lv, scale):
        """``(d, K_el diagonal)`` for the solver's scaling and step box (not a verdict): the
        yardsticks of :meth:`_yardstick` up to ``DENSE_CHECK_MAX`` coordinates; above, the
        load's measure from its gradient alone (O(N) without the Lagrangian's Hessian, a
        fifth of a second at 3,000 coordinates: each solve and polishing step takes it).
        Never above :meth:`_yardstick`'s: the load's measure only grows with its Hessian
        diagonal. Where the loads dominate a coordinate (a free or soft pin), the yardstick
        is taken: its load may be all in the Hessian (a free pin on a straight column under
        an axial load: no gradient, a Hessian of P L), and the gradient's measure, zero or
        round-off, would give it the floor or less, and the weight :math:`\\sqrt{d/s}`
        down to :math:`10^{-152}`: IPOPT's derivatives in it overflowed (``Inf detected for
        output grad_gamma_p``)."""
        if self.nq <= DENSE_CHECK_MAX:
            d, k_el, _ = self._yardstick(q, p, lv, scale)
            return d, k_el
        k_el, gw = (np.array(a).ravel() for a in self.load_measure(q, p, lv))
        d = coordinate_stiffness(k_el, gw)
        if np.any(d > k_el):
            full, k_full, _ = self._yardstick(q, p, lv, scale)
            if full is not None:
                return full, k_full
        return d, k_el

    def _yardstick(self, q, p, lv, scale):
        """``(d, K_el diagonal, pieces)`` at ``q``: each coordinate's yardstick
        (:func:`~sc_casadi.solve.verify.coordinate_stiffness`, the nested formulation's:
        the load's measure from its gradient and the diagonal of the reduced load Hessian,
        read by :func:`reduced_definite` with the coordinates held, O(N)), and the pieces
        the checks go on with: ``(s, A, A_P^T, H, blocks)`` at the objective scale ``s``
        (``blocks`` None where a load couples elements further apart than neighbours; the
        diagonal then comes from the dense reduced Hessian). ``d`` is None where the
        Hessian is not finite."""
        k_el, gw = (np.array(a).ravel() for a in self.load_measure(q, p, lv))
        # the provisional scale, from the gradient's measure: a coordinate it leaves at the
        # absolute floor (its load all in the Hessian) is not one to scale by (SPREAD TINY
        # would overflow the Hessian)
        d = coordinate_stiffness(k_el, gw)
        s = objective_scale(scale, np.where(d > TINY, d, 0.0), k_el)
        jac, a_pose, hess = self._lagrangian(q, p, lv, s)
        if not (np.all(np.isfinite(hess.data)) and np.all(np.isfinite(jac.data))):
            return None, k_el, None
        blocks = kkt_blocks(hess, jac, self._layout)
        rec = None if blocks is None else _pose_recursion(blocks, self._layout,
                                                          self._kernels)
        if blocks is None:
            diag = np.diag(self._reduced(jac, a_pose, hess, s))
        else:
            diag = s * reduced_diagonal(blocks, self._layout, rec)
        d = coordinate_stiffness(k_el, np.hypot(gw, diag - k_el))
        return d, k_el, (s, jac, a_pose, hess, blocks, rec)

    def _lagrangian(self, q, p, lv, scale):
        """``(A, A_P^T, H)`` at configuration ``q``: the joint constraints' Jacobian, its pose
        columns transposed, and the Hessian of the Lagrangian with the multipliers of ``q``
        (the pieces of the checks; :attr:`kkt_step` derives its own in its graph)."""
        z, par = self._z(q, p), np.concatenate([p, lv, [scale], np.ones(self.nz)])
        grad_f = np.array(self.grad_f(z, par)[1]).ravel()
        jac = _to_scipy(self.jac_g(z, par)[1])
        # Multipliers of the exact configuration from the pose rows of A^T lam = -grad f:
        # that block is square and block-bidiagonal (identity on its diagonal), so the sparse
        # solve is O(N); the q rows then hold exactly the nested gradient.
        a_pose = jac[:, self.pose_index].T.tocsc()
        lam = solve_reported(a_pose, -grad_f[self.pose_index])
        hess = _full(_to_scipy(self.hess_l(z, par, 1.0, lam)))
        return jac, a_pose, hess

    def _reduced(self, jac, a_pose, hess, scale):
        """The nested tangent stiffness ``K = s Z^T H Z`` (dense, ``nq x nq``) from the sparse
        pieces, with ``Z = dz/dq`` the tangent of the joint constraints."""
        # Z: identity on q, -A_P^-1 A_q on the poses (sparse solves).
        a_q = jac[:, self.q_index].tocsc()
        dpose = solve_reported(a_pose.T.tocsc(), -a_q.toarray())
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
        mu0 = solve_reported(a_pose, -g0[self.pose_index])
        mu1 = solve_reported(a_pose, -g1[self.pose_index])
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


def _block_layout(nqs, offsets, nz):
    """Where each entry of the KKT matrix ``[[H, A^T], [A, 0]]`` sits in the elements'
    blocks (element ``j``: its coordinates, its pose, its joint's three multipliers):
    ``(nq per element, element of each entry, place within the element's block, block
    size)``."""
    nqs = np.asarray(nqs, dtype=int)
    n = nqs.size
    group = np.empty(nz + 3 * n, dtype=int)
    local = np.empty(nz + 3 * n, dtype=int)
    for j, (nq, o) in enumerate(zip(nqs.tolist(), offsets)):
        group[o:o + nq + 3], local[o:o + nq + 3] = j, np.arange(nq + 3)
        rows = slice(nz + 3 * j, nz + 3 * j + 3)
        group[rows], local[rows] = j, nq + 3 + np.arange(3)
    return nqs, group, local, int(nqs.max(initial=0)) + 6


def kkt_blocks(hess, jac, layout):
    """The KKT matrix ``[[H, A^T], [A, 0]]`` of the sparse formulation as dense blocks per
    element: ``(B, X)``, ``B[j]`` element ``j``'s own block (coordinates, pose,
    multipliers), ``X[d - 1, j]`` its rows against element ``j - d``'s columns (``d`` up to
    the band of elements an entry spans: 1 for loads on frames and points along flexures,
    2 for a tendon guided along neighbouring flexures). None where an entry couples elements
    more than ``BAND_MAX`` apart (a load between distant elements), or the joint's rows are
    not the identity on the element's own pose (``P_j - P_{j-1} o T_j``)."""
    nqs, group, local, m = layout
    nz = hess.shape[0]
    h, a = hess.tocoo(), jac.tocoo()
    rows = np.concatenate([h.row, a.row + nz, a.col])
    cols = np.concatenate([h.col, a.col, a.row + nz])
    vals = np.concatenate([h.data, a.data, a.data])
    gr, gc = group[rows], group[cols]
    band = int(np.max(np.abs(gr - gc), initial=0))
    if band > BAND_MAX:
        return None
    n = nqs.size
    own, below = np.zeros((n, m, m)), np.zeros((max(band, 1), n, m, m))
    same, lower = gr == gc, gr > gc
    own[gr[same], local[rows[same]], local[cols[same]]] = vals[same]
    below[gr[lower] - gc[lower] - 1, gr[lower], local[rows[lower]], local[cols[lower]]] = \
        vals[lower]
    j = np.arange(n)[:, None]
    pose = nqs[:, None] + np.arange(3)[None, :]
    if not (np.all(own[j[:, :, None], pose[:, :, None], pose[:, None, :] + 3]
                   == np.eye(3)[None])
            and not np.any(own[j[:, :, None], pose[:, :, None] + 3, pose[:, None, :] + 3])):
        return None
    return own, below


def _eliminate(blocks, layout, shift=None, count=False):
    """Eliminate the banded KKT matrix from the tip, element by element (see the module's
    text), over a frontier of the ``band`` elements before the one eliminated.

    With ``shift`` (per coordinate, subtracted from ``H``'s diagonal): whether every
    coordinates' pivot has a Cholesky factor, i.e. ``Z^T (H - diag(shift)) Z`` is positive
    definite; with ``count`` too, the number of its negative eigenvalues instead (a block
    LDL^T: each pivot's eigenvalues, Sylvester's law of inertia and Haynsworth's additivity;
    None where a pivot is exactly singular); without: the diagonal of ``Z^T H Z``, the
    coordinates held (not eliminated).
    """
    own, below = blocks
    band = below.shape[0]
    nqs = layout[0].tolist()
    sizes = [nq + 6 for nq in nqs]
    held = shift is None
    diag, carry, start, negatives = [], None, sum(nqs), 0
    for j in range(len(nqs) - 1, -1, -1):
        nq = nqs[j]
        first = max(0, j - band)  # the frontier: elements first .. j - 1, then j
        at = np.cumsum([0] + sizes[first:j + 1])
        big = np.zeros((at[-1], at[-1]))
        for g in range(first, j + 1):
            sg = slice(at[g - first], at[g - first + 1])
            big[sg, sg] = own[g, :sizes[g], :sizes[g]]
            for d in range(1, min(band, g - first) + 1):
                sh = slice(at[g - d - first], at[g - d - first + 1])
                big[sg, sh] = below[d - 1, g, :sizes[g], :sizes[g - d]]
                big[sh, sg] = big[sg, sh].T
        if carry is not None:  # the fill of the elements after, on elements up to j
            big[at[-1] - carry.shape[0]:, at[-1] - carry.shape[0]:] += carry
        r0 = at[-2]
        b, x = big[r0:, r0:], big[r0:, :r0]
        w = b[nq:nq + 3, nq:nq + 3]
        by = b[:nq, nq:]
        # by M^-1 for the pose-and-multiplier pivot M = [[W, I], [I, 0]], M^-1 = [[0, I], [I, -W]]
        bm = np.concatenate((by[:, 3:], by[:, :3] - by[:, 3:] @ w), axis=1)
        piv = b[:nq, :nq] - bm @ by.T
        xy = x[nq:]
        mx = np.concatenate((xy[3:], xy[:3] - w @ xy[3:]))  # M^-1 x_y
        carry = big[:r0, :r0] * 0.0 - xy.T @ mx
        xq = x[:nq] - bm @ xy
        start -= nq
        if held:
            diag.append(np.diag(piv))
            continue
        if nq and count:
            piv = piv - np.diag(shift[start:start + nq])
            e, v = np.linalg.eigh(piv)
            if not np.all(e != 0.0):  # exactly singular (or not finite): no count
                return None
            negatives += int(np.sum(e < 0.0))
            y = v.T @ xq
            carry = carry - y.T @ (y / e[:, None])
        elif nq:
            piv = piv - np.diag(shift[start:start + nq])
            try:
                f = np.linalg.cholesky(piv)
            except np.linalg.LinAlgError:
                return False
            y = np.linalg.solve(f, xq)
            carry = carry - y.T @ y
    if held:
        return np.concatenate(diag[::-1])
    return negatives if count else True


def _pose_recursion(blocks, layout, kernels=None):
    """The elimination of :func:`_eliminate` as a recursion on the 3 x 3 pose block ``W``
    alone, where each element couples to the one before it through that element's pose only
    (the usual case: a point load on a frame, a point along a flexure); None otherwise.

    Per element (coordinates padded to the longest, a unit pivot on the padding): with
    ``E = H_{q P}``, ``F = A_q^T``, ``X_q = H_{q P'}``, ``X_P = H_{P P'}``, ``X_l = A_{P'}``
    (``P'`` the pose before), the coordinates' pivot is ``G0 + F W F^T``, their coupling to
    ``P'`` is ``R0 + F W X_l``, and ``W' = W0' + C0 + X_l^T W X_l`` (less the coordinates'
    Schur complement where they are eliminated), with ``G0 = H_qq - F E^T - E F^T``,
    ``R0 = X_q - F X_P - E X_l``, ``C0 = -(X_P^T X_l + X_l^T X_P)``, ``W0 = H_PP``."""
    own, below = blocks
    nqs = layout[0]
    n = nqs.size
    if n == 0 or below.shape[0] > 1:
        return None
    below = below[0]
    r = int(nqs.max())
    if r == 0:
        return None
    a = np.arange(r)[None, :]
    valid = a < nqs[:, None]
    j = np.arange(n)[:, None]
    prev = np.r_[0, nqs[:-1]][:, None]  # the element before's coordinates count
    pose = nqs[:, None] + np.arange(3)[None, :]
    # the coupling to the element before must sit in its pose's columns only
    m = own.shape[1]
    cols = np.arange(m)[None, :]
    outside = (cols < prev) | (cols >= prev + 3)
    if np.any(below[1:][np.broadcast_to(outside[1:, None, :], below[1:].shape)]):
        return None
    zero = m  # an index of an all-zero column / row
    pad = np.zeros((n, m + 1, m + 1))
    pad[:, :m, :m] = own
    bpad = np.zeros((n, m + 1, m + 1))
    bpad[:, :m, :m] = below
    qi = np.where(valid, a, zero)
    pp = prev + np.arange(3)[None, :]  # the pose before, in the element before's block
    hqq = pad[j[:, :, None], qi[:, :, None], qi[:, None, :]]
    e = pad[j[:, :, None], qi[:, :, None], pose[:, None, :]]
    f = pad[j[:, :, None], qi[:, :, None], pose[:, None, :] + 3]
    w0 = pad[j[:, :, None], pose[:, :, None], pose[:, None, :]]
    xq = bpad[j[:, :, None], qi[:, :, None], pp[:, None, :]]
    xp = bpad[j[:, :, None], pose[:, :, None], pp[:, None, :]]
    xl = bpad[j[:, :, None], pose[:, :, None] + 3, pp[:, None, :]]
    ft = np.swapaxes(f, 1, 2)
    g0 = hqq - f @ np.swapaxes(e, 1, 2) - e @ ft
    g0 = g0 + np.eye(r)[None] * (~valid)[:, :, None]  # a unit pivot on the padding
    r0 = xq - f @ xp - e @ xl
    c0 = -(np.swapaxes(xp, 1, 2) @ xl + np.swapaxes(xl, 1, 2) @ xp)
    return (valid, f, ft, g0, w0, r0, c0, xl, np.swapaxes(xl, 1, 2),
            kernels or _recursion_kernels(r))


# Elements per call of the compiled recursion (its graph expanded to SX once per number of
# coordinates: a long chain takes N / RECURSION_CHUNK calls, a short one a single call).
RECURSION_CHUNK = 64


def _recursion_kernels(r):
    """The recursion of :func:`_pose_recursion` over ``RECURSION_CHUNK`` elements of ``r``
    (padded) coordinates, compiled (``mapaccum``, expanded: no Python loop per element):
    ``held(W, F, G0, W0', C0, X_l) -> (W', diag)`` and ``definite(W, F, G, R0, W0', C0,
    X_l) -> (W', positive)``, ``positive`` 1 where the coordinates' pivot has a Cholesky
    factor with a positive diagonal (a NaN, once a factor failed, compares false)."""
    w, f, g = ca.SX.sym("W", 3, 3), ca.SX.sym("F", r, 3), ca.SX.sym("G", r, r)
    r0, w0, c0, xl = (ca.SX.sym(k, *sh) for k, sh in
                      (("R0", (r, 3)), ("W0", (3, 3)), ("C0", (3, 3)), ("Xl", (3, 3))))
    t = ca.mtimes(f, w)
    carried = w0 + c0 + ca.mtimes([xl.T, w, xl])
    held = ca.Function("held", [w, f, g, w0, c0, xl],
                       [carried, ca.diag(g + ca.mtimes(t, f.T))])
    piv, xq = g + ca.mtimes(t, f.T), r0 + ca.mtimes(t, xl)
    y, positive = cholesky_forward(piv, xq)
    definite = ca.Function("definite", [w, f, g, r0, w0, c0, xl],
                           [carried - ca.mtimes(y.T, y), positive])
    return (held.mapaccum(RECURSION_CHUNK).expand(),
            definite.mapaccum(RECURSION_CHUNK).expand())


def _inertia_kernel(r):
    """The recursion of :func:`_pose_recursion` with each coordinates' pivot factorised
    ``L D L^T`` (CasADi's symbolic LDL, no pivoting: by Sylvester's law its negative ``D``
    are the pivot's negative eigenvalues), over ``RECURSION_CHUNK`` elements of ``r``
    (padded) coordinates, compiled: ``inertia(W, F, G, R0, W0', C0, X_l) -> (W', [negatives;
    regular])``, ``regular`` 1 where every ``D`` is finite and non-zero (the count holds)."""
    w, f, g = ca.SX.sym("W", 3, 3), ca.SX.sym("F", r, 3), ca.SX.sym("G", r, r)
    r0, w0, c0, xl = (ca.SX.sym(k, *sh) for k, sh in
                      (("R0", (r, 3)), ("W0", (3, 3)), ("C0", (3, 3)), ("Xl", (3, 3))))
    t = ca.mtimes(f, w)
    piv, xq = g + ca.mtimes(t, f.T), r0 + ca.mtimes(t, xl)
    d, lt, _ = ca.ldl(piv, False)  # piv = (I + LT)^T diag(d) (I + LT)
    lower = ca.SX.eye(r) + lt.T
    rows = []  # y = L^-1 X_q by forward substitution
    for i in range(r):
        row = xq[i, :]
        for k in range(i):
            row = row - lower[i, k] * rows[k]
        rows.append(row)
    y = ca.vertcat(*rows)
    carried = w0 + c0 + ca.mtimes([xl.T, w, xl]) - ca.mtimes(y.T, y / ca.repmat(d, 1, 3))
    negatives = ca.sum1(d < 0)
    regular = ca.mmin(ca.vertcat((d != 0) * (ca.fabs(d) < math.inf), 1.0))
    inertia = ca.Function("inertia", [w, f, g, r0, w0, c0, xl],
                          [carried, ca.vertcat(negatives, regular)])
    return inertia.mapaccum(RECURSION_CHUNK).expand()


def _stacked(a, shift=0, fill=None):
    """``(n, r, c)`` per element, in reverse element order (from the tip), padded with
    ``fill`` (zeros) to whole chunks, side by side as ``mapaccum`` takes them (``r x n c``);
    ``shift`` 1: each step gets the element before's. A padded step passes ``W`` on
    unchanged (``X_l = I``, ``G = I``, the rest zero) and its outputs are dropped."""
    a = a[::-1]
    if shift:
        a = np.concatenate([a[1:], np.zeros_like(a[:1])])
    extra = -a.shape[0] % RECURSION_CHUNK
    pad = np.zeros((extra,) + a.shape[1:]) if fill is None else np.broadcast_to(
        fill, (extra,) + a.shape[1:])
    a = np.concatenate([a, pad])
    return np.ascontiguousarray(a.transpose(1, 0, 2)).reshape(a.shape[1], -1)


def _chunks(kernel, w, args, n):
    """Run ``kernel`` over the stacked per-element ``args`` of ``n`` elements
    (:func:`_stacked`), ``RECURSION_CHUNK`` elements a call, from ``w``: its second output
    side by side."""
    count = -(-n // RECURSION_CHUNK)
    outs = []
    for k in range(count):
        part = [np.ascontiguousarray(a[:, k * (a.shape[1] // count):
                                       (k + 1) * (a.shape[1] // count)]) for a in args]
        ws, out = kernel(w, *part)
        w = ws[:, -3:]  # the accumulator after the chunk's last element
        outs.append(np.array(out))
    return np.concatenate(outs, axis=1)


def _recursion_diagonal(rec):
    """The diagonal of ``Z^T H Z`` by :func:`_pose_recursion`'s recursion, coordinates held."""
    valid, f, ft, g0, w0, r0, c0, xl, xlt, kernels = rec
    n, r = valid.shape
    eye3, eye = np.eye(3), np.eye(r)
    diag = _chunks(kernels[0], w0[-1],
                   [_stacked(f), _stacked(g0, fill=eye), _stacked(w0, 1), _stacked(c0),
                    _stacked(xl, fill=eye3)], n)
    diag = diag.T[:n][::-1]
    return diag[valid]


def _shifted(rec, shift):
    """``(args, n)``: the stacked per-element arguments of the shifted recursion (the
    definiteness and the inertia kernels'), ``Z^T (H - diag(shift)) Z``'s."""
    valid, f, ft, g0, w0, r0, c0, xl, xlt, _ = rec
    n, r = valid.shape
    sh = np.zeros((n, r))
    sh[valid] = shift
    g = g0 - sh[:, :, None] * np.eye(r)[None]
    return [_stacked(f), _stacked(g, fill=np.eye(r)), _stacked(r0), _stacked(w0, 1),
            _stacked(c0), _stacked(xl, fill=np.eye(3))], n


def _recursion_definite(rec, shift):
    """Whether ``Z^T (H - diag(shift)) Z`` is positive definite, by :func:`_pose_recursion`'s
    recursion: a Cholesky factor of every element's coordinates' pivot."""
    args, n = _shifted(rec, shift)
    positive = _chunks(rec[-1][1], rec[4][-1], args, n)
    return bool(np.all(positive[:, :n] > 0.5))


def _recursion_inertia(rec, shift, kernel):
    """The number of negative eigenvalues of ``Z^T (H - diag(shift)) Z`` by
    :func:`_pose_recursion`'s recursion with each pivot factorised ``L D L^T``
    (:func:`_inertia_kernel`), or None where a pivot is singular."""
    args, n = _shifted(rec, shift)
    counts = _chunks(kernel, rec[4][-1], args, n)[:, :n]
    negatives, regular = int(np.sum(counts[0])), bool(np.all(counts[1] > 0.5))
    return negatives if regular else None


def reduced_definite(blocks, layout, shift, recursion=None):
    r"""The one definiteness test on a long chain: is :math:`Z^T (H - \mathrm{diag}(shift))
    Z` positive definite, ``Z`` the tangent of the joint constraints? The Cholesky
    factorisation of the reduced matrix in reverse element order, read from the KKT
    matrix's blocks (:func:`kkt_blocks`) in O(N), never forming it.

    One decision, two implementations of the same elimination, by structure:

    - ``recursion`` (the blocks' :func:`_pose_recursion`): the compiled recursion on the
      3 x 3 pose block, where each element couples to the one before through that
      element's pose alone (point loads on frames, points along flexures: the usual chain);
    - without it, :func:`_eliminate`'s numpy block elimination over a frontier of up to
      ``BAND_MAX`` elements (an element's coordinates coupled to its neighbours', e.g. a
      tendon guided along neighbouring flexures), where the recursion does not apply.

    Both take this one ``shift`` (the caller's, :meth:`SparseEquilibriumProblem.verify`:
    the one rule's :math:`\pm` ``EIGEN_TOL`` D) and both call a pivot failed exactly where
    its Cholesky diagonal is not positive (numpy's ``LinAlgError``; ``positive`` of
    :func:`~sc_casadi.solve.linalg.cholesky_forward`, a NaN comparing false): where both
    apply they decide alike (tests/test_one_definiteness.py)."""
    shift = np.asarray(shift, dtype=float)
    if recursion is not None:
        return _recursion_definite(recursion, shift)
    return bool(_eliminate(blocks, layout, shift))


def reduced_inertia(blocks, layout, shift, recursion=None, kernel=None):
    r"""How many eigenvalues of :math:`Z^T (H - \mathrm{diag}(shift)) Z` are negative (its
    inertia's first number), by the same elimination in reverse element order as
    :func:`reduced_definite`, O(N), each coordinates' pivot split by its eigenvalues (a block
    LDL^T): by Sylvester's law of inertia and Haynsworth's additivity the count over the
    pivots is the reduced matrix's. None where a pivot is exactly singular.

    With :meth:`SparseEquilibriumProblem.verify`'s shifts :math:`\pm` ``EIGEN_TOL`` D it
    counts the eigenvalues of the scaled :math:`D^{-1/2} K D^{-1/2}` below
    :math:`\mp` ``EIGEN_TOL``: the one rule's bands (:func:`~sc_casadi.solve.verify.stability`)
    without the eigenvalues.

    As :func:`reduced_definite`, two implementations of one elimination by structure:
    ``recursion`` (with its compiled ``kernel``, :func:`_inertia_kernel`: each pivot
    ``L D L^T``) where each element couples to the one before through its pose alone, else
    :func:`_eliminate`'s numpy blocks (each pivot by its eigenvalues)."""
    shift = np.asarray(shift, dtype=float)
    if recursion is not None:
        return _recursion_inertia(recursion, shift, kernel or _inertia_kernel(
            recursion[0].shape[1]))
    return _eliminate(blocks, layout, shift, count=True)


def reduced_diagonal(blocks, layout, recursion=None):
    """The diagonal of the reduced Hessian ``Z^T H Z`` from the KKT matrix's blocks, O(N)."""
    if recursion is not None:
        return _recursion_diagonal(recursion)
    return _eliminate(blocks, layout)
