r"""Continuation of a branch of stationary points: the engine of the loaded path's buckling.

:class:`Branch` follows the stationary points of :math:`V(q; \lambda)` along the load
factor by Newton on :math:`\nabla_q V / s = 0` (:func:`casadi.rootfinder`: unlike a
minimiser, or the Cholesky-guarded load path, it stays on a branch that turns unstable),
with a tangent predictor :math:`dq/d\lambda = -K^{-1} \partial_\lambda \nabla V` and steps
that double after a success and halve after a failure (the load path's step controller,
:func:`~sc_casadi.solve.stepping.walk`); a step is refused where Newton lands
farther than ``MAX_STEP_MOTION`` or the count of unstable directions changes along a mode the
load works on (a jump across a fold). It refines a crossing (regula falsi on the eigenvalue
that changes sign), solves the extended system :math:`\nabla_q V = 0, K v = 0, c^T v = 1`
for a fold, and classifies a critical point (a *bifurcation* where
:math:`v \cdot \partial_\lambda \nabla_q V = 0`, else a *limit point*). Its count of unstable
directions is the one verdict's (:func:`~sc_casadi.solve.verify.unstable_directions`); its
snaps off a fold and its results are the load path's (:class:`~sc_casadi.solve.path.LoadPath`),
which it asks and never writes. :func:`sc_casadi.buckling_path` walks a :class:`Branch`.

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

import casadi as ca
import numpy as np

from ..cache import cached
from ..model.loads import load_structure, load_values
from .formulation import problem_for
from .path import MAX_STEP_MOTION, LoadPath, motion
from .stepping import Stepper, walk
from .verify import CONTINUATION_TOL, balanced, unstable_directions

__all__ = ["Branch", "branch_solvers", "unit", "ORTHOGONALITY_TOL"]

# A critical point is a bifurcation when |v . dgrad/dlambda| is below this fraction of
# |dgrad/dlambda| (v of unit max-norm), or negligible against the stiffness scale.
ORTHOGONALITY_TOL = 1e-6
# A branch ends where a refused step is at most this fraction of the span (2^-23 of it:
# the span halved 23 times).
SMALLEST_STEP = 2e-7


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
    opts = {"abstol": 1e-13, "abstolStep": 1e-16, "max_iter": 40, "error_on_fail": False}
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


class Branch:
    """Newton continuation of the stationary points of one chain and load pattern (see the
    module docstring): the steps, the checks and the results of a walk along a branch,
    which the analysis only asks for."""

    def __init__(self, chain, loads):
        # Newton on the gradient and the fold's extended system need the dense Hessian.
        self.path = LoadPath(chain, loads, problem=problem_for(chain, loads, hessian=True))
        self.chain, self.loads = chain, self.path.loads
        self.problem, self.p, self.v = self.path.problem, self.path.p, self.path.v
        self.scale, self.length = self.path.scale, self.path.length
        self.eq_root, self.fold_root = branch_solvers(chain, self.loads, self.problem)

    def newton(self, q0, lam):
        """``(q, ok, iterations)``: the stationary point reached by Newton from ``q0``."""
        q = np.array(self.eq_root(q0, np.r_[self.p, self.v * lam, self.scale])).ravel()
        it = int(self.eq_root.stats().get("iter_count", 0))
        if not np.all(np.isfinite(q)):
            return q0, False, it
        rel = self.problem.relative_gradient(q, self.p, self.v * lam, self.scale)
        return q, bool(balanced(rel, CONTINUATION_TOL)), it

    def eig(self, q, lam):
        return self.problem.spectrum(q, self.p, self.v * lam, self.scale)

    def load_gradient(self, q):
        """:math:`\\partial_\\lambda \\nabla_q V` (the gradient is linear in the loads)."""
        g1 = np.array(self.problem.gradient(q, self.p, self.v)).ravel()
        g0 = np.array(self.problem.gradient(q, self.p, 0 * self.v)).ravel()
        return g1 - g0

    def tangent(self, q, lam):
        """:math:`dq/d\\lambda = -K^{-1} \\partial_\\lambda \\nabla V`, or 0 near singular K."""
        w, vec = self.eig(q, lam)
        if not w.size or np.min(np.abs(w)) < 1e-6 * self.scale:
            return np.zeros_like(q)
        return -(vec @ ((vec.T @ self.load_gradient(q)) / w))

    def moved(self, qa, qb):
        return motion(self.problem.model, qa, qb, self.p, self.length)

    def unstable(self, q, lam):
        """The number of unstable directions at ``(q, lam)``: the one verdict's count
        (:func:`~sc_casadi.solve.verify.unstable_directions`, eigenvalues of the scaled
        stiffness ``D^-1/2 K D^-1/2`` below ``-EIGEN_TOL``)."""
        a = self.problem.answer(q, self.p, self.v * lam, self.scale)
        if not a.finite:
            return 0
        return unstable_directions(np.linalg.eigvalsh(a.pair[0]))

    def step(self, q, a, b):
        """Follow the branch from ``(q, a)`` to ``b``: ``(q_b, ok, q_last, lam_last, its)``.

        A step is refused (and cut) if Newton lands far away, or if an eigenvalue changes
        sign along a mode the load works on: that is a jump across a fold onto the branch's
        unstable half, not a crossing of the branch. ``ok`` False means the branch ends.
        """
        span = b - a
        point = {"q": q, "count": self.unstable(q, a), "its": 0}  # where the walk stands

        def attempt(lam, t):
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
        stepper = Stepper(abs(span), smallest=SMALLEST_STEP * max(abs(span), 1e-300),
                          largest=abs(span))
        lam, reached = walk(stepper, a, b, attempt)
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

    def downhill(self, q, lam, v):
        """+1 or -1: the direction along ``v`` in which the potential at ``lam`` decreases."""
        vh = unit(v)
        vp = [float(self.problem.potential(q + s * 1e-3 * vh, self.p, self.v * lam)[0])
              for s in (1.0, -1.0)]
        return 1.0 if vp[0] <= vp[1] else -1.0

    def classify(self, q, lam, v):
        """``(kind, sensitivity)`` of a critical point with null vector ``v``."""
        gl = self.load_gradient(q)
        vh = v / max(np.max(np.abs(v)), 1e-300)
        a, b = abs(float(vh @ gl)), float(np.linalg.norm(gl))
        sens = a / b if b > 0 else 0.0
        if b == 0 or sens <= ORTHOGONALITY_TOL or a * abs(lam) <= 1e-12 * self.scale:
            return "bifurcation", sens
        return "limit point", sens

    def crossing(self, qa, a, wa, qb, b, wb, k):
        """Refine where eigenvalue ``k`` changes sign between ``a`` and ``b`` (regula falsi)."""
        fa, fb = wa[k], wb[k]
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
        v0 = vec[:, int(np.argmin(np.abs(w)))]
        c = v0 / float(v0 @ v0)
        ref = lam if lam != 0 else lam_fail
        z = np.array(self.fold_root(np.r_[q, v0, lam / ref],
                                    np.r_[self.p, self.v, self.scale, ref, c])).ravel()
        n = q.size
        qf, vf, lf = z[:n], z[n:2 * n], z[2 * n] * ref
        ok = bool(np.all(np.isfinite(z)))
        if ok:
            rel = self.problem.relative_gradient(qf, self.p, self.v * lf, self.scale)
            wf = self.eig(qf, lf)[0]
            ok = (bool(balanced(rel)) and np.min(np.abs(wf)) <= 1e-7 * self.scale
                  and self.moved(q, qf) <= 2 * MAX_STEP_MOTION
                  and min(lam, lam_fail) - 1e-9 * abs(ref) <= lf
                  <= max(lam, lam_fail) + 1e-9 * abs(ref))
        if not ok:
            return q, lam, v0, False
        return qf, lf, vf, True
