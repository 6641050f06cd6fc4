r"""Continuation of a branch of stationary points: the engine of the loaded path's buckling.

:class:`Branch` follows the stationary points of :math:`V(q; \lambda)` along the load
factor by Newton on :math:`\nabla_q V / s = 0` (:func:`casadi.rootfinder`: unlike a
minimiser, or the Cholesky-guarded load path, it stays on a branch that turns unstable),
with a tangent predictor :math:`dq/d\lambda = -K^{-1} \partial_\lambda \nabla V` and steps
that double after a success and halve after a failure (the load path's step controller,
:func:`~sc_casadi.solve.stepping.walk`, by its policy
:data:`~sc_casadi.solve.stepping.BRANCH_WALK`); a step is refused where Newton lands
farther than ``MAX_STEP_MOTION`` or the count of unstable directions changes along a mode the
load works on (a jump across a fold). It refines a crossing (regula falsi on the eigenvalue
that changes sign), solves the extended system :math:`\nabla_q V = 0, K v = 0, c^T v = 1`
for a fold, and classifies a critical point (a *bifurcation* where
:math:`v \cdot \partial_\lambda \nabla_q V = 0`, else a *limit point*). Its count of unstable
directions is the one verdict's (:func:`~sc_casadi.solve.verify.unstable_directions`); its
snaps off a fold and its results are the load path's (:class:`~sc_casadi.solve.path.LoadPath`),
which it asks and never writes. :func:`sc_casadi.buckling_path` walks a :class:`Branch`.

With closures (a :class:`~sc_casadi.model.mechanism.Mechanism` whose constraints are all
equalities: pins, welds, sliders, balls) the branch is one of stationary points of the
constrained potential, the KKT points :math:`\nabla V = J^T \nu,\ c(q) = 0`, and every
piece is the constrained formulation's: Newton is its KKT step
(:attr:`~sc_casadi.solve.constrained.ConstrainedProblem.increment`) iterated in
:math:`x = (q, \nu)` from the least-squares multipliers by one compiled kernel
(:func:`closure_newton`, no Newton loop in Python), a point is checked by its compiled
answer (``answer_verdict``: the KKT residual against the one yardstick, the closures met),
the spectrum is that of the reduced Hessian of the Lagrangian :math:`Z^T H Z` on the null
space :math:`Z` of the closures' Jacobian (``projection``), whose eigenvectors :math:`Z u`
are the modes, and the count of unstable directions is its verdict's (``verify``). The
tangent :math:`dq/d\lambda = -Z (Z^T H Z)^{-1} Z^T \partial_\lambda \nabla V` and the
classification (the load's generalised force projected on :math:`Z`) are the same formulas
on that basis; a fold solves the extended KKT system
:math:`\nabla V - J^T \nu = 0,\ c = 0,\ H v - J^T \mu = 0,\ J v = 0,\ c_0^T v = 1`.

Examples
--------
>>> import math
>>> from sc_casadi import Force
>>> from sc_casadi.reference.studies import cantilever
>>> branch = Branch(cantilever(n=4), [Force("tip", (-1.0, 0.0))])
>>> q, ok, *_ = branch.step(branch.chain.rest(), 0.0, 3.0)   # past Euler's pi^2/4
>>> bool(ok), branch.unstable(q, 3.0)                           # still straight: a saddle
(True, 1)
"""

import math

import casadi as ca
import numpy as np

from ..cache import cached
from ..errors import ModelError
from ..model.loads import load_structure, load_values
from .formulation import problem_for
from .linalg import null_space
from .newton import Kernel, called, code_instructions, with_common_subexpressions
from .path import MAX_STEP_MOTION, LoadPath, motion
from .stepping import BRANCH_WALK, walk
from .verify import (
    CONTINUATION_TOL,
    FEASIBILITY_TOL,
    ORTHOGONALITY_TOL,
    balanced,
    critical_kind,
    unstable_directions,
)

__all__ = ["Branch", "branch_solvers", "closure_fold_solver", "closure_newton", "unit",
           "ORTHOGONALITY_TOL", "KKT_ITERATIONS", "KKT_STEP_TOL"]

# Newton on the KKT system of the closures (the kernel of closure_newton): at most this
# many steps of the formulation's increment, none once the residual is below the
# rootfinder's abstol (ROOT_OPTIONS), and stopping after a step in q (rad) of at most
# KKT_STEP_TOL (quadratic convergence: the error left is of its square); the point is then
# judged by the compiled answer.
KKT_ITERATIONS = 40
KKT_STEP_TOL = 1e-10
ROOT_OPTIONS = {"abstol": 1e-13, "abstolStep": 1e-16, "max_iter": 40, "error_on_fail": False}


def unit(v):
    """``v`` over its max-norm."""
    return v / max(np.max(np.abs(v)), 1e-300)


def branch_solvers(chain, loads, problem):
    """``(equilibrium_root, fold_root)`` rootfinders of one chain and load structure.

    ``equilibrium_root(q0, [p; loads; scale]) -> q`` solves :math:`\\nabla_q V / s = 0`;
    ``fold_root(z0, [p; loads; scale; lam_ref; c]) -> z`` solves the extended system
    :math:`\\nabla_q V = 0, K v = 0, c^T v = 1` in ``z = [q; v; t]``,
    :math:`\\lambda = t \\lambda_{ref}`.
    """
    key = (chain.structure(), load_structure(loads))
    return cached("continuation.branch_roots", key,
                  lambda: _build_branch_solvers(chain, loads, problem))


def _build_branch_solvers(chain, loads, problem):
    n, npar, nl = chain.nq, chain.parameters().size, load_values(loads).size
    opts = ROOT_OPTIONS
    q = ca.SX.sym("q", n)
    par = ca.SX.sym("par", npar + nl + 1)
    p, lv, scale = par[:npar], par[npar:npar + nl], par[-1]
    g = problem.gradient(q, p, lv) / scale
    eq = ca.Function("equilibrium_residual", [q, par], [g], ["q", "par"], ["residual"])
    z = ca.SX.sym("z", 2 * n + 1)
    fpar = ca.SX.sym("par", npar + nl + 2 + n)
    p, lv, scale = fpar[:npar], fpar[npar:npar + nl], fpar[npar + nl]
    lam_ref, c = fpar[npar + nl + 1], fpar[npar + nl + 2:]
    qz, vz, lam = z[:n], z[n:2 * n], z[2 * n] * lam_ref
    res = ca.vertcat(problem.gradient(qz, p, lam * lv) / scale,
                     ca.mtimes(problem.hessian(qz, p, lam * lv), vz) / scale,
                     ca.dot(c, vz) - 1.0)
    fold = ca.Function("fold_residual", [z, fpar], [res], ["z", "par"], ["residual"])
    return (ca.rootfinder("equilibrium_root", "newton", eq, opts),
            ca.rootfinder("fold_root", "newton", fold, opts))


def closure_fold_solver(chain, loads, problem):
    r"""The fold's extended KKT system of a mechanism with closures, as a rootfinder
    ``fold_root(z0, [p; loads; scale; lam_ref; c]) -> z`` in ``z = [q; nu; v; mu; t]``:

    .. math::

        \nabla V - J^T \nu = 0,\quad c(q) = 0,\quad H v - J^T \mu = 0,\quad J v = 0,
        \quad c_0^T v = 1,

    :math:`\lambda = t \lambda_{ref}`, :math:`H` the Hessian of the Lagrangian (the
    formulation's ``kkt_terms``), force rows over the stiffness scale, closure rows over
    their sizes (the mechanism's length, 1 for an angle). Built on the first fold of a
    structure (it differentiates :math:`H` once more)."""
    key = (chain.structure(), load_structure(loads))
    return cached("continuation.closure_fold_root", key,
                  lambda: _build_closure_fold(chain, loads, problem))


def _build_closure_fold(chain, loads, problem):
    n, m = chain.nq, problem.nc
    npar, nl = chain.parameters().size, load_values(loads).size
    z = ca.SX.sym("z", 2 * n + 2 * m + 1)
    fpar = ca.SX.sym("par", npar + nl + 2 + n)
    p, lv, scale = fpar[:npar], fpar[npar:npar + nl], fpar[npar + nl]
    lam_ref, c = fpar[npar + nl + 1], fpar[npar + nl + 2:]
    q, nu = z[:n], z[n:n + m]
    v, mu, lam = z[n + m:2 * n + m], z[2 * n + m:2 * n + 2 * m], z[-1] * lam_ref
    g, r, jac, h = problem.kkt_terms(q, p, lam * lv, nu)
    size = ca.vertcat(*[1.0 if a else problem.length(p) for a in problem.angle])
    res = ca.vertcat((g - ca.mtimes(jac.T, nu)) / scale, r / size,
                     (ca.mtimes(h, v) - ca.mtimes(jac.T, mu)) / scale,
                     ca.mtimes(jac, v) / size, ca.dot(c, v) - 1.0)
    fold = ca.Function("closure_fold_residual", [z, fpar], [res], ["z", "par"], ["residual"])
    return ca.rootfinder("closure_fold_root", "newton", fold, ROOT_OPTIONS)


def closure_newton(chain, loads, problem):
    r"""The compiled Newton of a branch with closures, a
    :class:`~sc_casadi.solve.newton.Kernel` of ``sc_kkt_root: (x0, p, loads, scale) ->
    (x, iterations, failed)`` in ``x = (q, nu)``, built once per structure from the
    constrained formulation's own increment (``problem.increment``,
    :func:`~sc_casadi.solve.newton.kkt_step`) and its check, the KKT residual

    .. math::

        \rho(q, \nu) = \max\Big(\frac{\max_i |(\nabla V - J^T \nu)_i|}{s},
        \ \max_k \frac{|c_k|}{\ell_k}\Big)

    (forces over the stiffness scale :math:`s`, closures over their sizes :math:`\ell_k`,
    the mechanism's length or 1 for an angle). Each of at most ``KKT_ITERATIONS`` rounds
    checks first and steps only where :math:`\rho` is above the rootfinder's ``abstol``
    (``ROOT_OPTIONS``): a point already there takes no step (near a critical point the
    KKT matrix is nearly singular, and a step would only wander along the mode); the
    rounds stop after a step in ``q`` of at most ``KKT_STEP_TOL`` (rad). ``failed`` is 1
    where :math:`\rho` or a step is not finite; ``iterations`` counts the steps taken.
    The point reached is judged afterwards by the compiled answer
    (:meth:`Branch.relative`)."""
    key = (chain.structure(), load_structure(loads))
    return cached("continuation.closure_newton", key, lambda: _build_closure_newton(problem))


def _kkt_check(problem):
    """``sc_kkt_check: (x, p, loads, scale) -> (residual, finite)``: the residual of
    :func:`closure_newton` and whether every entry it is the largest of is finite (a max
    skips a NaN)."""
    step = problem.increment
    n = problem.nq
    x, p, lv = (ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(3))
    scale = ca.SX.sym("scale")
    q, nu = x[:n], x[n:]
    g = called(problem.gradient, q, p, lv)[0]
    r, jac = called(problem.constraint, q, p)
    length = called(problem.length, p)[0]
    size = ca.vertcat(*[1.0 if a else length for a in problem.angle])
    force = ca.fabs(g - ca.mtimes(jac.T, nu)) / scale
    closure = ca.fabs(r) / size
    both = ca.vertcat(force, closure)
    finite = ca.mmin(ca.vertcat(both < math.inf, 1.0))  # NaN compares false
    residual = ca.fmax(ca.mmax(force), ca.mmax(closure))
    return ca.Function("sc_kkt_check", [x, p, lv, scale], [residual, finite],
                       ["x", "p", "loads", "scale"], ["residual", "finite"])


def _kkt_root(step, check):
    """The unrolled ``sc_kkt_root`` of :func:`closure_newton` from the step and check
    Functions (branches switched, so a round that does not run evaluates neither)."""
    nx, npar, nl = step.nnz_in(0), step.nnz_in(1), step.nnz_in(2)
    x, p, lv, scale = (ca.SX.sym("x", nx), ca.SX.sym("p", npar), ca.SX.sym("loads", nl),
                       ca.SX.sym("scale"))
    checked = ca.Function.if_else(
        "sc_kkt_checked", ca.Function("sc_kkt_check_run", [x, p, lv, scale],
                                      called(check, x, p, lv, scale)),
        ca.Function("sc_kkt_check_skip", [x, p, lv, scale], [ca.SX(0.0), ca.SX(1.0)]))
    xn, size, _ = called(step, x, p, lv)
    ok = ca.mmin(ca.vertcat(ca.fabs(ca.vertcat(xn, size)) < math.inf, 1.0))
    stepped = ca.Function.if_else(
        "sc_kkt_stepped", ca.Function("sc_kkt_step_run", [x, p, lv], [xn, size, ok]),
        ca.Function("sc_kkt_step_skip", [x, p, lv], [x, ca.SX(0.0), ca.SX(1.0)]))
    mx, mp, ml, ms = (ca.MX.sym("x0", nx), ca.MX.sym("p", npar), ca.MX.sym("loads", nl),
                      ca.MX.sym("scale"))
    x_now, alive, failed, count = mx, ca.MX(1.0), ca.MX(0.0), ca.MX(0.0)
    for _ in range(KKT_ITERATIONS):
        residual, finite = checked(alive, x_now, mp, ml, ms)
        failed = ca.logic_or(failed, ca.logic_and(alive, ca.logic_not(finite)))
        go = ca.logic_and(ca.logic_and(alive, finite), residual > ROOT_OPTIONS["abstol"])
        x_next, size, ok = stepped(go, x_now, mp, ml)
        count = count + go
        failed = ca.logic_or(failed, ca.logic_and(go, ca.logic_not(ok)))
        x_now = ca.if_else(go, x_next, x_now)
        alive = ca.logic_and(ca.logic_and(go, ok), size > KKT_STEP_TOL)
    return ca.Function("sc_kkt_root", [mx, mp, ml, ms], [x_now, count, failed],
                       ["x0", "p", "loads", "scale"], ["x", "iterations", "failed"])


def _build_closure_newton(problem):
    step, check = problem.increment, _kkt_check(problem)

    def optimise():  # the rounds of the step and check with their subexpressions merged
        fast, checks = with_common_subexpressions(step), with_common_subexpressions(check)
        return _kkt_root(fast, checks), code_instructions(fast, checks)

    return Kernel(_kkt_root(step, check), optimise=optimise)


class Branch:
    """Newton continuation of the stationary points of one chain and load pattern (see the
    module docstring): the steps, the checks and the results of a walk along a branch,
    which the analysis only asks for. With closures the points are the KKT points of the
    constrained formulation, its step, answer and reduced-Hessian verdict (a contact, an
    inequality, is refused: a branch of stationary points does not decide which contacts
    act)."""

    def __init__(self, chain, loads):
        # Newton on the gradient and the fold's extended system need the dense Hessian.
        self.path = LoadPath(chain, loads, problem=problem_for(chain, loads, hessian=True))
        self.chain, self.loads = chain, self.path.loads
        self.problem, self.p, self.v = self.path.problem, self.path.p, self.path.v
        self.scale, self.length = self.path.scale, self.path.length
        self.nc = int(getattr(self.problem, "nc", 0))
        if self.nc and self.problem.increment is None:
            raise ModelError("the buckling path follows mechanisms whose constraints are "
                             "closures (equalities); a contact (an inequality) may open or "
                             "close along the path: sweep_equilibrium follows it")
        if self.nc:
            self.eq_root, self.fold_root = None, None  # closure_fold_solver, on a fold
            self.kkt_root = closure_newton(chain, self.loads, self.problem)
        else:
            self.kkt_root = None
            self.eq_root, self.fold_root = branch_solvers(chain, self.loads, self.problem)

    def start(self):
        """Where the branch starts: rest, with a loop open at rest closed first
        (:meth:`LoadPath.assemble`)."""
        return np.array(self.path.q, dtype=float)

    def newton(self, q0, lam):
        """``(q, ok, iterations)``: the stationary point reached by Newton from ``q0``."""
        if self.nc:
            return self._kkt_newton(q0, lam)
        q = np.array(self.eq_root(q0, np.r_[self.p, self.v * lam, self.scale])).ravel()
        it = int(self.eq_root.stats().get("iter_count", 0))
        if not np.all(np.isfinite(q)):
            return q0, False, it
        return q, bool(balanced(self.relative(q, lam), CONTINUATION_TOL)), it

    def _kkt_newton(self, q0, lam):
        """Newton on the KKT system: the compiled kernel of :func:`closure_newton` (the
        formulation's increment iterated in ``(q, nu)``) from the least-squares multipliers
        at ``q0``; the point it reaches judged by the compiled answer."""
        lv = self.v * lam
        nu0 = self.problem.multipliers(q0, self.p, lv, self.scale)
        x, its, failed = self.kkt_root(np.r_[q0, nu0], self.p, lv, float(self.scale))
        its = int(its[0])
        if failed[0] > 0.5:
            return q0, False, its
        q = x[:q0.size]
        return q, bool(balanced(self.relative(q, lam), CONTINUATION_TOL)), its

    def relative(self, q, lam):
        """The gradient measure of the answer at ``(q, lam)`` (rad): ``max |g_i| / d_i``,
        or with closures the compiled answer's KKT residual ``max |(g - J^T nu)_i| / d_i``
        (inf where the closures are violated beyond ``FEASIBILITY_TOL``: a point off the
        closures is not on the branch)."""
        lv = self.v * lam
        if not self.nc:
            return self.problem.relative_gradient(q, self.p, lv, self.scale)
        rel = float(self.problem.answer_verdict(q, self.p, lv, self.scale)[0])
        r = np.array(self.problem.constraint(q, self.p)[0], dtype=float).ravel()
        violation = self.problem.feasibility(r, self.p)[0]
        return rel if violation <= FEASIBILITY_TOL and math.isfinite(rel) else math.inf

    def eig(self, q, lam):
        """``(w, modes)`` at ``(q, lam)``: the path's :meth:`LoadPath.modes
        <sc_casadi.solve.path.LoadPath.modes>`."""
        return self.path.modes(q, lam)

    def tangent_space(self, q):
        """An orthonormal basis of the motions the closures allow at ``q`` (the identity
        without closures)."""
        if not self.nc:
            return np.eye(q.size)
        jac = np.array(self.problem.constraint(q, self.p)[1], dtype=float)
        return null_space(jac.reshape(self.nc, q.size))

    def load_gradient(self, q):
        """:math:`\\partial_\\lambda \\nabla_q V`: the path's :meth:`LoadPath.load_gradient
        <sc_casadi.solve.path.LoadPath.load_gradient>`."""
        return self.path.load_gradient(q)

    def tangent(self, q, lam):
        """:math:`dq/d\\lambda = -K^{-1} \\partial_\\lambda \\nabla V` (with closures
        :math:`-Z (Z^T H Z)^{-1} Z^T \\partial_\\lambda \\nabla V`: the KKT system's), or 0
        near singular K."""
        w, vec = self.eig(q, lam)
        if not w.size or not np.all(np.isfinite(w)) or np.min(np.abs(w)) < 1e-6 * self.scale:
            return np.zeros_like(q)
        return -(vec @ ((vec.T @ self.load_gradient(q)) / w))

    def moved(self, qa, qb):
        return motion(self.problem.model, qa, qb, self.p, self.length)

    def unstable(self, q, lam, verified=None):
        """The number of unstable directions at ``(q, lam)``: the one verdict's count
        (:func:`~sc_casadi.solve.verify.unstable_directions`, eigenvalues of the scaled
        stiffness ``D^-1/2 K D^-1/2`` at or below ``-EIGEN_TOL``); with closures the same
        count on the constrained verdict's scaled reduced Hessian
        ``D^-1/2 Z^T H Z D^-1/2`` (``verify``'s ``scaled``): none where it calls the point
        stable, and a direction within the neutral band never counted.

        ``verified``: this branch's verified result at ``(q, lam)`` (:meth:`result`), whose
        verdict is read where it is of this very ``q`` and has the measures (the scaled
        eigenvalues, or a stable verdict: none unstable), instead of verifying again."""
        if verified is not None and np.array_equal(verified.q_vector, q):
            check = verified.verification
            if self.nc or check.scaled is not None or check.stable:
                if not np.isfinite(check.relative) or check.scaled is None:
                    return 0
                return unstable_directions(check.scaled)
        lv = self.v * lam
        if self.nc:
            check = self.problem.verify(q, self.p, lv, self.scale)
            if not np.isfinite(check.relative) or check.scaled is None:
                return 0
            return unstable_directions(check.scaled)
        a = self.problem.answer(q, self.p, lv, self.scale)
        if not a.finite:
            return 0
        return unstable_directions(np.linalg.eigvalsh(a.pair[0]))

    def step(self, q, a, b, count=None):
        """Follow the branch from ``(q, a)`` to ``b``: ``(q_b, ok, q_last, lam_last, its)``;
        ``count``: :meth:`unstable` at ``(q, a)``, where the caller has it.

        A step is refused (and cut) if Newton lands far away, or if an eigenvalue changes
        sign along a mode the load works on: that is a jump across a fold onto the branch's
        unstable half, not a crossing of the branch. ``ok`` False means the branch ends.
        """
        span = b - a
        count = self.unstable(q, a) if count is None else count
        point = {"q": q, "count": count, "its": 0}  # where the walk stands

        def attempt(lam, t, last):
            """Predict (the tangent, else the last point) and correct (Newton) at ``t``."""
            q, count = point["q"], point["count"]
            for guess in (q + (t - lam) * self.tangent(q, lam), q):
                qn, ok, it = self.newton(guess, t)
                point["its"] += it
                if not ok or self.moved(q, qn) > MAX_STEP_MOTION:
                    continue
                n_new = self.unstable(qn, t)
                if n_new != count:
                    kind, _ = self.classify(qn, t, self.eig(qn, t)[1][:, min(n_new, count)])
                    if kind != "bifurcation":
                        continue
                point["q"], point["count"] = qn, n_new
                return True, True
            return False, False

        # The whole span first; a refused step halves, down to 2^-23 of the span.
        lam, reached, _ = walk(BRANCH_WALK, a, b, attempt, scale=abs(span))
        q = point["q"]
        return q, reached, q, lam, point["its"]

    def result(self, q, lam, status, iterations, events=(), failed=None):
        """The verified result at a point of the branch (:meth:`LoadPath.point`)."""
        return self.path.point(q, lam, status, iterations, events, failed)

    def settle(self, q, lam):
        """``(q, ok)``: the stable equilibrium the load path's solve reaches from ``q`` at
        ``lam`` (a snap off a fold), then a stationary point by this branch's Newton."""
        settled = self.path.settle(q, lam)
        if not self.path.ok:
            return settled, False, 0
        return self.newton(settled, lam)

    def post_buckled(self, q, mode, lam, factors, perturbation):
        """The verified stable equilibria at ``factors`` (past a bifurcation at ``(q,
        lam)``) of the branch that leaves it along ``mode``: from ``q`` stepped
        ``perturbation`` along the mode either way, the load path's walk to the first
        factor (:meth:`LoadPath.advance`), the converged stable answer of lower energy
        kept and its walk swept on (:meth:`LoadPath.sweep`); empty where neither side
        reaches a stable equilibrium. The load path's own engine: the branch writes none
        of its state."""
        best = None
        for sign in (1.0, -1.0):
            path = LoadPath(self.chain, self.loads, q=q + sign * perturbation * mode, lam=lam,
                            problem=self.problem)
            path.advance(factors[0])
            res = path.result(factors[0])
            if res.converged and res.stable and (best is None or res.energy < best[1].energy):
                best = (path, res)
        if best is None:
            return ()
        path, res = best
        return (res, *path.sweep(list(factors[1:])))

    def downhill(self, q, lam, v):
        """+1 or -1: the direction along ``v`` in which the potential at ``lam`` decreases
        (with closures the Lagrangian :math:`V - \\nu^T c`, ``nu`` the multipliers at ``q``:
        what the constraint forces add along a motion that leaves the closures)."""
        vh = unit(v)
        lv = self.v * lam
        nu = self.problem.multipliers(q, self.p, lv, self.scale) if self.nc else None

        def energy(x):
            e = float(self.problem.potential(x, self.p, lv)[0])
            if nu is not None:
                e -= float(nu @ np.array(self.problem.constraint(x, self.p)[0]).ravel())
            return e

        vp = [energy(q + s * 1e-3 * vh) for s in (1.0, -1.0)]
        return 1.0 if vp[0] <= vp[1] else -1.0

    def classify(self, q, lam, v):
        """``(kind, sensitivity)`` of a critical point with null vector ``v``."""
        gl = self.load_gradient(q)
        if self.nc:  # the part of the load the closures do not carry
            z = self.tangent_space(q)
            gl = z @ (z.T @ gl)
        return critical_kind(v, gl, lam, self.scale)

    def crossing(self, qa, a, wa, qb, b, wb, k):
        """Refine where eigenvalue ``k`` changes sign between ``a`` and ``b`` (regula falsi).

        Where it does not change sign (an end within the verdict's ``EIGEN_TOL`` of zero,
        counted on the other side: a grid factor on the critical load) the crossing is
        that end."""
        fa, fb = wa[k], wb[k]
        if fa == 0.0 or fb == 0.0 or np.sign(fa) == np.sign(fb):
            lam, q = (a, qa) if abs(fa) <= abs(fb) else (b, qb)
            return q, lam, self.eig(q, lam)[1][:, k], True
        side = 0
        ok = True
        for _ in range(200):
            if abs(b - a) <= 1e-13 * max(abs(a), abs(b)):
                break
            m = b - fb * (b - a) / (fb - fa)
            if not (min(a, b) < m < max(a, b)):
                m = 0.5 * (a + b)
            qm, okm, _ = self.newton(qa if abs(m - a) < abs(m - b) else qb, m)
            if not okm:
                ok = False
                break
            fm = self.eig(qm, m)[0][k]
            if fm == 0.0:
                a = b = m
                qa = qb = qm
                break
            if np.sign(fm) == np.sign(fa):
                a, fa, qa = m, fm, qm
                if side == -1:
                    fb /= 2
                side = -1
            else:
                b, fb, qb = m, fm, qm
                if side == 1:
                    fa /= 2
                side = 1
        lam = b if abs(fb) < abs(fa) else a
        q = qb if abs(fb) < abs(fa) else qa
        w, vec = self.eig(q, lam)
        return q, lam, vec[:, k], ok

    def fold(self, q, lam, lam_fail):
        """Solve the extended system from the last point of a branch that ends."""
        w, vec = self.eig(q, lam)
        if not w.size or not np.all(np.isfinite(w)):
            return q, lam, np.zeros_like(q), False
        v0 = vec[:, int(np.argmin(np.abs(w)))]
        c = v0 / float(v0 @ v0)
        ref = lam if lam != 0 else lam_fail
        n = q.size
        par = np.r_[self.p, self.v, self.scale, ref, c]
        if self.nc:
            fold_root = closure_fold_solver(self.chain, self.loads, self.problem)
            lv = self.v * lam
            nu = self.problem.multipliers(q, self.p, lv, self.scale)
            h = np.array(self.problem.lagrangian_hessian(q, self.p, lv, nu), dtype=float)
            jac = np.array(self.problem.constraint(q, self.p)[1], dtype=float)
            mu = np.linalg.lstsq(jac.reshape(self.nc, n).T, h @ v0, rcond=None)[0]
            z = np.array(fold_root(np.r_[q, nu, v0, mu, lam / ref], par)).ravel()
            qf, vf = z[:n], z[n + self.nc:2 * n + self.nc]
        else:
            z = np.array(self.fold_root(np.r_[q, v0, lam / ref], par)).ravel()
            qf, vf = z[:n], z[n:2 * n]
        lf = z[-1] * ref
        ok = bool(np.all(np.isfinite(z)))
        if ok:
            wf = self.eig(qf, lf)[0]
            ok = (bool(balanced(self.relative(qf, lf))) and wf.size > 0
                  and np.min(np.abs(wf)) <= 1e-7 * self.scale
                  and self.moved(q, qf) <= 2 * MAX_STEP_MOTION
                  and min(lam, lam_fail) - 1e-9 * abs(ref) <= lf
                  <= max(lam, lam_fail) + 1e-9 * abs(ref))
        if not ok:
            return q, lam, v0, False
        return qf, lf, vf, True
