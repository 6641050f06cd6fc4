r"""Constrained equilibrium: closures and contacts as constraints of the energy minimum.

The equilibrium of a :class:`~sc_casadi.model.mechanism.Mechanism` with constraints
:math:`c(q)` (:mod:`sc_casadi.model.constraints`) is the nonlinear program

.. math::

    \min_q V(q;\lambda) \quad\text{s.t.}\quad c_E(q) = 0,\; c_I(q) \ge 0,

solved by IPOPT with exact derivatives (one ``nlpsol`` per structure, every number a
parameter). Its KKT conditions are the statics of the constrained mechanism:

.. math::

    \nabla V = J^T \nu, \qquad \nu_I \ge 0, \qquad \nu_I\, c_I = 0,

so the multipliers :math:`\nu = -s\,\lambda_g` (IPOPT's :math:`\lambda_g` on the objective
:math:`V/s`) are the constraint forces: the wrench a constraint applies on its first point is
:math:`(\partial c/\partial P_a)^T \nu`.

With closures only (every constraint an equality) each solve first tries Newton on the KKT
system of these conditions (:func:`~sc_casadi.solve.newton.kkt_step`), whose multipliers are
the same constraint forces; with any contact (an inequality) IPOPT alone solves.

Verification, independent of the solver's multipliers: the constraint violation; the multipliers
recomputed by weighted least squares on the active set (a contact must push, never pull);
the residual :math:`\max_i |(\nabla V - J_A^T \nu)_i| / d_i` per coordinate; and stability
from the Hessian of the Lagrangian :math:`H = \nabla^2 V - \sum_i \nu_i \nabla^2 c_i`
projected on the null space :math:`Z` of the strongly active constraints,
:math:`Z^T H Z \succ 0` (in the coordinates scaled by their own stiffness).

Examples
--------
A propped cantilever: the tip of a flexure rides on a roller (a slider closure along the
ground's x axis) and carries a tip moment; linear beam theory gives the roller reaction
:math:`3M/2L` and the tip rotation :math:`ML/4EI`.

>>> from sc_casadi import Chain, Flexure, Point, Moment, solve_equilibrium
>>> from sc_casadi import Closure, Mechanism
>>> beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=4)], points={"tip": Point("beam")})
>>> mech = Mechanism({"c": beam}, points={"anchor": Point("base", (1.0, 0.0))},
...                  constraints={"roller": Closure("tip", "anchor", kind="slider")})
>>> res = solve_equilibrium(mech, [Moment("beam", 1e-4)])
>>> res.converged, res.stable, round(res.reactions["roller"]["force"][1] / 1.5e-4, 6)
(True, True, -1.0)
>>> round(res.frames["beam"].angle / 0.25e-4, 6)
1.0
"""

import math

import casadi as ca
import numpy as np

from ..cache import cached_part
from .linalg import householder, null_space, reduced_on_null_space, solve_reported
from .nested import EquilibriumProblem
from .newton import NewtonSolver, called, kkt_step, kkt_terms, newton_affordable
from .pencil import RestPencil
from .verify import (
    FEASIBILITY_TOL,
    UNVERIFIABLE,
    Verification,
    coordinate_stiffness,
    definite_pivot,
    stability,
)

__all__ = ["ConstrainedProblem", "ACTIVE_TOL", "closure_verdict"]

# A contact is active when its gap is below this fraction of the mechanism's length.
ACTIVE_TOL = 1e-7
# A contact force below this fraction of the largest generalised force counts as zero
# (weakly active: it takes no part in the stability test).
PUSH_TOL = 1e-9
DEGENERATE_TOL = 1e-8
# Generalised forces below this count as zero when judging a contact's push.
GRADIENT_FLOOR = 1e-300
CONSTRAINED_IPOPT_OPTIONS = {"bound_relax_factor": 0.0, "constr_viol_tol": 1e-12}


class ConstrainedProblem(EquilibriumProblem):
    """The equilibrium NLP of a mechanism with constraints (built once per structure).

    Adds to :class:`~sc_casadi.analysis.equilibrium.EquilibriumProblem`

    Attributes
    ----------
    constraint : casadi.Function
        ``(q, p) -> (residual, jacobian)`` of every constraint, stacked.
    lagrangian_hessian : casadi.Function
        ``(q, p, loads, nu) -> H``, :math:`\\nabla^2 V - \\sum \\nu_i \\nabla^2 c_i`.
    """

    name = "problem.constrained"
    polish = False  # the gradient is balanced by the constraint forces, not zero

    @classmethod
    def of(cls, chain, loads, options=None):
        # IPOPT relaxes bounds by 1e-8 by default: a contact would sink that deep.
        return super().of(chain, loads, {**CONSTRAINED_IPOPT_OPTIONS, **(options or {})})

    def __init__(self, chain, loads, ipopt_options):
        super().__init__(chain, loads, ipopt_options)
        model = self.model
        q, p, r = model.q, model.p, model.residual
        self.nc = m = r.size1()
        self.equality, self.angle = model.equality, model.angle
        self.length = ca.Function("characteristic_length", [p], [model.length], ["p"],
                                  ["length"])
        # Residuals in the NLP are divided by the mechanism's length (positions; angles as
        # they are), a parameter: IPOPT's feasibility tolerance is then relative.
        ell = ca.SX.sym("length")
        self._nlp["p"] = ca.vertcat(self._nlp["p"], ell)
        rsize = ca.vertcat(*[1.0 if a else ell for a in self.angle]) if m else ca.SX(0, 1)
        self._nlp["g"] = ca.substitute(r / rsize, q, self._x_to_q)
        self.constraint = ca.Function("constraint", [q, p], [r, ca.jacobian(r, q)],
                                      ["q", "p"], ["residual", "jacobian"])
        nu = ca.SX.sym("nu", m)
        h = ca.hessian(self._v - ca.dot(nu, r), q)[0]
        self._lagrangian = (nu, h)  # the KKT Newton step's too
        self.lagrangian_hessian = ca.Function(
            "lagrangian_hessian", [q, p, self._lv, nu], [h], ["q", "p", "loads", "nu"], ["H"])
        self.lbg = np.zeros(m)
        self.ubg = np.where(self.equality, 0.0, np.inf)

    @staticmethod
    def yardstick(diag, load, scale):
        """As for a chain, except that a free coordinate (no elastic stiffness of its own)
        keeps the mechanism's stiffness scale: the constraints hold it, and the loads on it
        alone do not measure the constraint forces that balance it."""
        free = diag <= 1e-12 * scale
        return ca.if_else(free, scale * ca.SX.ones(diag.shape), coordinate_stiffness(diag, load))

    def _bounds(self):
        return {"lbg": self.lbg, "ubg": self.ubg}

    def _sizes(self, p):
        """Per residual its yardstick: the mechanism's length, or 1 for an angle."""
        return np.where(self.angle, 1.0, float(self.length(p)))

    def _extra(self, p):
        return np.array([float(self.length(p))])

    def _multipliers_of(self, sol, scale, p):
        # IPOPT's multipliers, in the units of nu: the reactions are reported from them.
        return -scale * np.array(sol["lam_g"]).ravel() / self._sizes(p)

    # -- the Newton path on the KKT system (closures only) --------------------------------
    # The KKT step is not EquilibriumProblem's Newton step: a compiled sweep merges the
    # increment and verdict Functions' calls (solve.batch).
    step_and_verdict = None
    step_and_verdict_factor = None

    @cached_part
    def increment(self):
        """The formulation's one Newton step: on the KKT system
        (:func:`~sc_casadi.solve.newton.kkt_step`) where every constraint is an equality
        (closures); None with a contact (an inequality: IPOPT alone)."""
        if not self.nc or not np.all(self.equality):
            return None
        return kkt_step(self.kkt_terms)

    @cached_part
    def kkt_terms(self):
        """``sc_kkt_terms: (q, p, loads, nu) -> (grad, residual, jacobian, H)``
        (:func:`~sc_casadi.solve.newton.kkt_terms`): what :attr:`increment` and
        :attr:`answer_verdict` both call, so their C holds it once."""
        model = self.model
        return kkt_terms(model.q, model.p, self._lv, self._v, model.residual,
                         self._lagrangian, self._exprs["grad"])

    @cached_part
    def answer_verdict(self):
        r"""``sc_verdict: (q, p, loads, scale) -> (relative, pivot)`` of the closures (every
        constraint an equality; None with a contact), the checks :meth:`verify` makes,
        compiled: what the batch path and the exported C decide on
        (:func:`~sc_casadi.solve.verify.accepted`).

        ``relative`` is the KKT residual :math:`\max_i |(\nabla V - J^T \nu)_i| / d_i` with
        the multipliers of :meth:`verify`, the weighted least squares
        :math:`\min_\nu |D^{-1}(\nabla V - J^T \nu)|`, i.e.
        :math:`(A A^T) \nu = A D^{-1} \nabla V` with :math:`A = J D^{-1}`. ``pivot`` is the
        definiteness margin of the reduced scaled Hessian: with :math:`B = J D^{-1/2}`
        factored by Householder reflectors, :math:`B^T = Q [R; 0]`
        (:func:`~sc_casadi.solve.linalg.householder`), the last :math:`n - m` columns
        :math:`Z` of :math:`Q` are an orthonormal basis of its null space, and ``pivot`` is
        the Cholesky test (:func:`~sc_casadi.solve.verify.definite_pivot`) of

        .. math:: Z^T D^{-1/2} H D^{-1/2} Z - \epsilon I

        (:func:`~sc_casadi.solve.linalg.reduced_on_null_space`: the reflectors applied on
        both sides, some :math:`4 n^2 m` operations where a projector's products were
        :math:`2 n^3`, half the verdict's C). Its eigenvalues do not depend on which
        orthonormal basis spans the null space, so the smallest eigenvalue :meth:`verify`
        computes exceeds ``EIGEN_TOL`` exactly where ``pivot`` does. ``pivot``
        is NaN where the closures are violated by more than ``FEASIBILITY_TOL`` or their
        scaled Jacobian is degenerate (:math:`\det B B^T \le` ``DEGENERATE_TOL``\ :sup:`2`
        :math:`(\operatorname{tr} B B^T)^m`, :math:`\det B B^T = \prod_k R_{kk}^2`: every
        case :meth:`verify` calls degenerate, its smallest singular value below
        ``DEGENERATE_TOL`` times the largest, and a few borderline ones more, which the
        batch path then hands to the single solve)."""
        if self.increment is None:
            return None
        model, e = self.model, self._exprs
        q, p = model.q, model.p
        rel, pivot = closure_verdict(self.kkt_terms, q, p, e["lv"], e["d"], self.angle,
                                     model.length)
        return ca.Function("sc_verdict", [q, p, e["lv"], e["scale"]], [rel, pivot],
                           ["q", "p", "loads", "scale"], ["relative", "pivot"])

    def _build_newton(self):
        if self.increment is None or not newton_affordable(self.nq + self.nc,
                                                             lambda: self.increment):
            return None
        return NewtonSolver(self.increment, self.nq, *self.motion_functions(),
                            self._answer_function)

    def assemble(self, q, p):
        """A configuration near ``q`` that meets the closures (equalities), or None.

        For a loop open at rest: the least-squares minimum of the closure residuals (each
        over its yardstick, the mechanism's length or 1 rad), from ``q`` nudged by a fixed
        pseudo-random 1e-3 rad (a chain straight at rest sits on a stationary point of the
        residual, where a loop must fold one way or the other). Returns ``q`` itself where it
        already meets them, and None where no such configuration is found (the loop cannot
        close: too short, or over-constrained)."""
        q = np.asarray(q, dtype=float)
        eq = self.equality
        size = self._sizes(p)[eq]

        def residual(x):
            return np.array(self.constraint(x, p)[0]).ravel()[eq] / size

        def jacobian(x):
            return np.array(self.constraint(x, p)[1]).reshape(self.nc, self.nq)[eq] \
                / size[:, None]

        if not eq.any() or float(np.max(np.abs(residual(q)))) <= FEASIBILITY_TOL:
            return q
        # Imported here: scipy.optimize takes a third of a second to import, and only a loop
        # open at rest needs it (start-up of every command, issue 12).
        import scipy.optimize

        start = q + 1e-3 * np.random.default_rng(12345).standard_normal(q.size)
        sol = scipy.optimize.least_squares(residual, start, jac=jacobian, method="trf",
                                           xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                           max_nfev=200 * max(q.size, 1))
        return sol.x if float(np.max(np.abs(residual(sol.x)))) <= 0.1 * FEASIBILITY_TOL \
            else None

    # -- verification ---------------------------------------------------------------------
    def feasibility(self, r, p):
        """``(violation, active)`` of residuals ``r``: the largest violation (fraction of
        the length, or rad) and which constraints act (equalities, touching contacts)."""
        size = self._sizes(p)
        violation = np.where(self.equality, np.abs(r), np.maximum(-r, 0.0)) / size
        return float(np.max(violation, initial=0.0)), self.equality | (r <= ACTIVE_TOL * size)

    def _state(self, q, p, lv, scale):
        """Measures of one configuration, or None if not finite."""
        g = np.array(self.gradient(q, p, lv)).ravel()
        r, jac = (np.array(a, dtype=float) for a in self.constraint(q, p))
        r = r.ravel()
        jac = jac.reshape(self.nc, self.nq)
        d = np.array(self.weights(q, p, lv, scale)[1]).ravel()
        if not all(np.all(np.isfinite(a)) for a in (g, r, jac, d)):
            return None
        violation, active = self.feasibility(r, p)
        # Multipliers by least squares weighted per coordinate: min |D^-1 (g - J_A^T nu)|.
        ja = jac[active]
        nu = np.zeros(self.nc)
        if ja.size:
            sol = np.linalg.lstsq((ja / d[None, :]).T, g / d, rcond=None)[0]
            nu[active] = sol
        residual = g - jac.T @ nu
        return g, r, jac, d, nu, residual, violation, active

    def _verify_answer(self, q, p, lv, scale, a, nu):
        return self.verify(q, p, lv, scale, eigenvalues=False)

    def verify(self, q, p, lv, scale, eigenvalues=True, known=None):
        """Constraint violation, KKT residual per coordinate and projected stability."""
        state = self._state(q, p, lv, scale)
        if state is None:
            return UNVERIFIABLE
        g, r, jac, d, nu, residual, violation, active = state
        if not g.size:
            return Verification(0.0, 0.0, True, False, np.zeros(0), None, violation=violation)
        gnorm = float(np.max(np.abs(residual)))
        rel = float(np.max(np.abs(residual) / d))
        top = float(np.max(np.abs(g) / d, initial=0.0))
        contact = ~self.equality & active
        note = ""
        pulling = contact & (nu < -max(PUSH_TOL * top, GRADIENT_FLOOR))
        if np.any(pulling):
            note = (f"a contact pulls (force {float(np.min(nu[pulling])):.3g}): the point "
                    "would leave the surface, so this is not a contact equilibrium")
        strong = self._strong(g, d, nu, active)
        h = np.array(self.lagrangian_hessian(q, p, lv, nu), dtype=float)
        h = 0.5 * (h + h.T)
        if not np.all(np.isfinite(h)):
            return UNVERIFIABLE
        s = 1.0 / np.sqrt(d)
        zs, sv = null_space(jac[strong] * s[None, :], values=True)
        warning = ""
        if sv.size and sv[-1] <= DEGENERATE_TOL * sv[0]:
            warning = ("the active constraints are degenerate (their Jacobian loses rank: "
                       "redundant closures, or a loop locked straight, e.g. an inextensible "
                       "flexure pinned at both ends): the reactions are not determined")
        if zs.shape[1] == 0:  # the constraints fix every coordinate
            return Verification(gnorm, rel, True, False, np.zeros(0), None, violation=violation,
                                note=note)
        hs = h * s[:, None] * s[None, :]
        mu, u = np.linalg.eigh(zs.T @ hs @ zs)
        zq = null_space(jac[strong])
        reduced = zq.T @ h @ zq
        # Without eigenvalues they are left to Verification.spectrum, of the reduced Hessian.
        w = np.linalg.eigvalsh(reduced) if eigenvalues else np.zeros(0)
        stable, neutral = stability(mu[0])
        mode = None if stable else s * (zs @ u[:, 0])
        return Verification(gnorm, rel, stable, neutral, w, mode, float(mu[0]),
                            violation=violation, note=note, warning=warning,
                            stiffness=None if eigenvalues else reduced, scaled=mu)

    def projection(self, q, p, lv, scale, known=None):
        """``(H, Z)``: the Hessian of the Lagrangian and an orthonormal null-space basis of
        the strongly active constraints (the motions they allow); the multipliers
        ``known``'s where it has them of ``q``."""
        state = self._state(q, p, lv, scale)
        if state is None:
            n = self.nq
            return np.full((n, n), np.nan), np.eye(n)
        g, _, jac, d, _, _, _, active = state
        nu = self.multipliers(q, p, lv, scale, state, known)
        h = np.array(self.lagrangian_hessian(q, p, lv, nu), dtype=float)
        return h, null_space(jac[self._strong(g, d, nu, active)])

    def rest_pencil(self, q, p, v, scale):
        r"""The pencil about rest on the constraints' null space.

        At rest :math:`q_r` (which must meet the constraints) the multipliers are affine in
        the load factor, :math:`\nu(\lambda) = \nu_0 + \lambda \nu_1` (least squares of
        :math:`J^T \nu = \nabla V`), so the Hessian of the Lagrangian is too, and with an
        orthonormal basis :math:`Z` of the null space of :math:`J(q_r)` the critical factors
        are the roots of :math:`\det Z^T (H_0 + \lambda H_1) Z`. The load the constraints
        do not carry at rest is ``unbalanced``; contacts touching at rest act as constraints.
        """
        g = np.array(self.gradient(q, p, v)).ravel()
        g0 = np.array(self.gradient(q, p, 0 * v)).ravel()
        g1 = g - g0
        r, jac = (np.array(a, dtype=float) for a in self.constraint(q, p))
        jac = jac.reshape(self.nc, self.nq)
        violation, active = self.feasibility(r.ravel(), p)
        ja = jac[active]
        nu0, nu1 = np.zeros(self.nc), np.zeros(self.nc)
        if ja.size:
            nu0[active] = np.linalg.lstsq(ja.T, g0, rcond=None)[0]
            nu1[active] = np.linalg.lstsq(ja.T, g1, rcond=None)[0]
        h0 = np.array(self.lagrangian_hessian(q, p, 0 * v, nu0), dtype=float)
        h1 = np.array(self.lagrangian_hessian(q, p, v, nu0 + nu1), dtype=float) - h0
        z = null_space(ja)
        return RestPencil(z.T @ h0 @ z, z.T @ h1 @ z, z, g1 - jac.T @ nu1, violation)

    def _strong(self, g, d, nu, active):
        """Equalities and the contacts that push (a weakly active contact may open)."""
        top = float(np.max(np.abs(g) / d, initial=0.0))
        return self.equality | (~self.equality & active
                                & (nu > PUSH_TOL * max(top, GRADIENT_FLOOR)))

    def multipliers(self, q, p, lv, scale, state=None, known=None):
        """:math:`\\nu` at ``q``: those of the solve that returned it (IPOPT's or Newton's,
        ``known``, a :class:`~sc_casadi.solve.verify.Known` of ``q``), else recomputed (from
        ``state``, the measures of ``q``, when given)."""
        nu = known.nu if known is not None and known.of_q(q) else None
        if nu is None:
            state = self._state(q, p, lv, scale) if state is None else state
            nu = state[4] if state is not None else np.full(self.nc, np.nan)
        return nu

    def reactions(self, q, p, lv, scale, known=None):
        """Per constraint: the wrench on its first point and, for a contact, gap and force
        (from the multipliers of ``known``, the solve's, where it has them)."""
        nu = self.multipliers(q, p, lv, scale, known=known)
        r = np.array(self.constraint(q, p)[0]).ravel()
        # 3 rows (fx, fy, moment) per constraint, or 6 in a spatial model (force, moment)
        rows = getattr(self.model, "wrench_rows", 3)
        wrench = np.array(self.model.constraint_wrench(q, p, nu)).reshape(rows, -1)
        _, active = self.feasibility(r, p)
        out, i = {}, 0
        for k, (name, con) in enumerate(self.model.constraints):
            n, w = con.size, wrench[:, k]
            extra = con.reaction_entry(r[i:i + n], nu[i:i + n], active[i:i + n])
            force, moment = ([float(x) for x in w[:3]], [float(x) for x in w[3:]]) \
                if rows == 6 else ([float(w[0]), float(w[1])], float(w[2]))
            entry = {"kind": extra.pop("kind"), "point": con.points_used[0],
                     "force": force, "moment": moment,
                     "multipliers": [float(x) for x in nu[i:i + n]], **extra}
            out[name] = entry
            i += n
        return out


def closure_verdict(terms, q, p, lv, d, angle, length, chol=ca.chol):
    """``(relative, pivot)`` of :meth:`ConstrainedProblem.answer_verdict` (see there) from the
    KKT terms Function ``terms`` (:func:`~sc_casadi.solve.newton.kkt_terms`, called) at
    ``(q, p, lv)``, the yardstick ``d``, each closure row's ``angle`` flag and the
    mechanism's ``length``: SX, or MX with ``chol`` a factorisation written for it (the
    exported C of a spatial mechanism); ``pivot`` NaN where the closures are violated or
    degenerate."""
    m = terms.nnz_in(3)
    zeros = ca.MX.zeros if isinstance(q, ca.MX) else ca.SX.zeros
    g, r, jac, _ = called(terms, q, p, lv, zeros(m))
    inv_d = 1.0 / d
    a = jac * ca.repmat(inv_d.T, m, 1)  # J D^-1
    nu = solve_reported(ca.mtimes(a, a.T), ca.mtimes(a, g * inv_d))
    rel = ca.mmax(ca.fabs(g - ca.mtimes(jac.T, nu)) * inv_d)
    size = ca.vertcat(*[1.0 if flag else length for flag in angle])
    violation = ca.mmax(ca.fabs(r) / size)
    s = ca.sqrt(inv_d)
    b = jac * ca.repmat(s.T, m, 1)  # J D^-1/2
    # B^T = Q [R; 0] (Householder): Z, Q's last n - m columns, spans B's null space.
    reflectors, rb = householder(b.T)
    hs = called(terms, q, p, lv, nu)[3] * ca.mtimes(s, s.T)
    reduced = reduced_on_null_space(reflectors, 0.5 * (hs + hs.T))
    pivot = definite_pivot(0.5 * (reduced + reduced.T), chol)[1]
    det = 1.0  # det B B^T = det R^T R
    for i in range(m):
        det = det * rb[i, i] ** 2
    degenerate = ca.logic_not(det > DEGENERATE_TOL ** 2 * ca.sumsqr(b) ** m)
    bad = ca.logic_or(degenerate, ca.logic_not(violation <= FEASIBILITY_TOL))
    return rel, ca.if_else(bad, math.nan, pivot)
