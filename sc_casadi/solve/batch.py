r"""Many load cases of one model at compiled speed: Newton in C, IPOPT as the fallback.

Design studies and force-deflection sweeps solve the same structure thousands of times.
The batch path builds, once per chain and load structure, a *kernel* that takes a start
guess, the parameters and one case's load values and returns the equilibrium:

.. math::

    q \leftarrow q - \alpha\, K(q)^{-1} \nabla V(q), \qquad
    \alpha = \min\left(1, \frac{\delta_{max}}{\|K^{-1}\nabla V\|_\infty}\right),

unrolled over ``substeps`` load increments of ``iterations`` Newton steps each, followed by
the same verification as a single solve: the relative gradient norm, the pivots of an
:math:`LDL^T` factorisation of :math:`K` (all positive :math:`\Leftrightarrow` stable),
and how far the frames moved between increments (a jump means another branch may have been
reached). The kernel is generated as C, compiled once with the system compiler into a
disk cache (:mod:`sc_casadi.solve.compile`: the user cache folder or ``$SC_CASADI_CACHE``,
shared by every process) and evaluated with
``map`` (independent cases) or ``mapaccum`` (sweeps, each case warm-started from the last).
Every case that fails a check is solved again by the IPOPT path of
:func:`sc_casadi.solve_equilibrium` and flagged in ``fallback``.

Examples
--------
>>> import numpy as np
>>> from sc_casadi import BatchSolver, Force
>>> from sc_casadi.reference.studies import cantilever
>>> batch = BatchSolver(cantilever(n=3), [Force("tip", (0.0, 1.0))], compile=False)
>>> sweep = batch.sweep(np.linspace(0.0, 2.0, 5))
>>> bool(sweep.converged.all()), round(float(sweep.points("tip")[-1, 1]), 4)
(True, 0.4935)
"""

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..cache import cached
from ..errors import ModelError
from ..model.assembly import Assembly
from ..model.loads import load_values, with_values
from ..model.protocols import Load
from .compile import compile_function, compiler_note
from .formulation import problem_for
from .path import MAX_STEP_MOTION, LoadPath
from .result import STATUSES
from .verify import balanced, coordinate_stiffness, definite_margin

__all__ = ["BatchSolver", "BatchResult", "ldl_pivots", "MAX_NEWTON_STEP"]

CHUNK = 2048
MAX_NEWTON_STEP = 0.5


def ldl_pivots(k):
    """Pivots ``D`` of ``K = L D L^T`` (no pivoting): ``K`` is positive definite iff all > 0."""
    n = k.shape[0]
    lower = [[None] * n for _ in range(n)]
    d = []
    for j in range(n):
        dj = k[j, j] - sum(lower[j][m] ** 2 * d[m] for m in range(j))
        d.append(dj)
        for i in range(j + 1, n):
            lower[i][j] = (k[i, j] - sum(lower[i][m] * lower[j][m] * d[m] for m in range(j))) / dj
    return ca.vertcat(*d)


def _kernel(problem, chain, substeps, iterations):
    """The Newton kernel ``(q0, p, loads, scale, length) -> (q, gradient, pivot, jump)``.

    One damped Newton step and the checks are SX functions; the kernel strings calls to
    them together in MX, so the generated C stays small however many steps it takes.
    """
    model = problem.model
    q = ca.SX.sym("q", chain.nq)
    p = ca.SX.sym("p", model.p.numel())
    lv = ca.SX.sym("loads", problem.gradient.size1_in(2))
    scale = ca.SX.sym("scale")
    length = ca.SX.sym("length")
    step = ca.solve(problem.hessian(q, p, lv), problem.gradient(q, p, lv))
    alpha = ca.fmin(1.0, MAX_NEWTON_STEP / (ca.mmax(ca.fabs(step)) + 1e-300))
    newton = ca.Function("sc_newton_step", [q, p, lv], [q - alpha * step],
                         ["q", "p", "loads"], ["q_next"])
    q1 = ca.SX.sym("q1", chain.nq)
    fa, fb = model.kinematics(q, p)[0], model.kinematics(q1, p)[0]
    moved = ca.fmax(ca.mmax(ca.fabs(fa[2, :] - fb[2, :])),
                    ca.mmax(ca.fabs(fa[:2, :] - fb[:2, :])) / length)
    motion = ca.Function("sc_motion", [q, q1, p, length], [moved])
    # The checks of a single solve, per coordinate: the gradient over each coordinate's own
    # elastic stiffness d_i, and the LDL pivots of D^-1/2 K D^-1/2.
    k, k_el, k_load = problem.stiffness(q, p, lv)
    gw = problem.gradient(q, p, lv) - problem.gradient(q, p, 0 * lv)
    d = coordinate_stiffness(ca.diag(k_el), ca.sqrt(gw ** 2 + ca.diag(k_load) ** 2))
    s = 1.0 / ca.sqrt(d)
    grad = ca.mmax(ca.fabs(problem.gradient(q, p, lv)) / d)
    pivot = ca.mmin(ldl_pivots(k * ca.mtimes(s, s.T)))
    checks = ca.Function("sc_checks", [q, p, lv, scale], [grad, pivot])

    mq, mp = ca.MX.sym("q0", chain.nq), ca.MX.sym("p", model.p.numel())
    mlv, mscale, mlen = ca.MX.sym("loads", lv.numel()), ca.MX.sym("scale"), ca.MX.sym("length")
    x, jump = mq, 0
    for j in range(1, substeps + 1):
        start = x
        for _ in range(iterations):
            x = newton(x, mp, mlv * (j / substeps))
        jump = ca.fmax(jump, motion(start, x, mp, mlen))
    g, piv = checks(x, mp, mlv, mscale)
    return ca.Function(
        f"sc_newton_kernel_{substeps}x{iterations}", [mq, mp, mlv, mscale, mlen],
        [x, g, piv, jump], ["q0", "p", "loads", "scale", "length"],
        ["q", "gradient", "pivot", "jump"],
    )


def _mapped_points(chain, n, compiled):
    """World poses of every point for ``n`` configurations at once (built once per size)."""

    def build():
        model = chain.model()
        points = ca.Function("sc_points", [model.q, model.p], [model.kinematics(model.q,
                                                                               model.p)[1]])
        if compiled:
            points = compile_function(points) or points
        return points.map(n)

    return cached("batch.points", (chain.structure(), n, compiled), build)


@dataclass(frozen=True)
class BatchResult:
    """Equilibria of many load cases, each verified.

    Attributes
    ----------
    q : ndarray, shape (cases, nq)
    converged, stable, fallback : ndarray of bool, shape (cases,)
        ``fallback`` marks cases the compiled Newton path did not pass and IPOPT solved.
    relative_gradient_norm, min_pivot : ndarray, shape (cases,)
        The verification numbers: ``max |g_i| / d_i`` (rad) and the smallest pivot of
        ``D^-1/2 K D^-1/2`` (``d_i`` each coordinate's own stiffness, elastic or the
        load's; for fallback
        cases its smallest eigenvalue).
    backend : str
        ``"compiled"`` (C) or ``"vm"`` (CasADi's virtual machine).
    status : ndarray of str, shape (cases,)
        Per case the word of the result contract (:mod:`sc_casadi.solve.result`): ``"ok"``,
        ``"unstable"`` or ``"failed"``; ``converged`` is likewise per case.
    message : str
        Empty when every case converged to a stable equilibrium; otherwise how many did not,
        and the first of them.
    """

    chain: object
    q: np.ndarray
    converged: np.ndarray
    stable: np.ndarray
    fallback: np.ndarray
    relative_gradient_norm: np.ndarray
    min_pivot: np.ndarray
    backend: str

    @property
    def status(self) -> np.ndarray:
        words = np.array(STATUSES)
        return words[np.where(self.converged, np.where(self.stable, 0, 1), 2)]

    @property
    def message(self) -> str:
        """Why some cases are not to be trusted (empty when all are ok)."""
        notes = []
        for word, what in (("failed", "did not converge"),
                           ("unstable", "converged to an unstable equilibrium")):
            bad = np.flatnonzero(self.status == word)
            if bad.size:
                notes.append(f"{bad.size} of {self.status.size} cases {what} "
                             f"(first: case {int(bad[0])})")
        return "; ".join(notes)

    def points(self, name: str) -> np.ndarray:
        """World pose ``(x, y, angle)`` of a named point for every case, shape (cases, 3)."""
        if name not in self.chain.points:
            raise ModelError(f"no point named {name!r}")
        idx = self.chain.point_names.index(name)
        mapped = _mapped_points(self.chain, self.q.shape[0],
                                self.backend == "compiled")
        pts = np.array(mapped(self.q.T, self.chain.parameters()))
        return pts[:, idx::len(self.chain.point_names)].T


class BatchSolver:
    """Compiled equilibria of one chain and load pattern for many load cases.

    Parameters
    ----------
    chain : Chain
    loads : sequence of Force, Moment, Tendon
        The load pattern; :meth:`solve` takes the values per case, :meth:`sweep` scales it.
    substeps, iterations : int
        Load increments of a cold start (:meth:`solve`) and Newton steps per increment.
    warm_iterations : int
        Newton steps per case of a sweep, started from the previous case.
    compile : bool or "auto"
        Generate and compile C (``"auto"``: when a compiler is found; without one the
        kernels run in CasADi's virtual machine and :attr:`note` says so).

    Attributes
    ----------
    backend : str
        ``"compiled"`` or ``"vm"``.
    note : str
        Empty, or why the kernels are not compiled.
    """

    def __init__(self, chain: Assembly, loads: Sequence[Load], *, substeps: int = 8,
                 iterations: int = 4, warm_iterations: int = 3,
                 compile: bool | str = "auto") -> None:
        if chain.constraints:
            raise ModelError("BatchSolver takes mechanisms without constraints; solve "
                             "closures and contacts with solve_equilibrium or "
                             "sweep_equilibrium (IPOPT)")
        self.chain, self.loads = chain, tuple(loads)
        # The kernel is dense Newton on the nested Hessian, however long the chain.
        self.problem = problem_for(chain, self.loads, hessian=True)
        self.p = chain.parameters()
        self.scale = chain.stiffness_scale()
        self.length = chain.characteristic_length()
        self.nl = load_values(self.loads).size
        # Chunks of CHUNK cases: map for independent cases, mapaccum for a sweep (each case
        # starts from the previous answer). The whole chunk loop is generated as C.
        cold = _kernel(self.problem, chain, substeps, iterations).map(CHUNK)
        warm = _kernel(self.problem, chain, 1, warm_iterations)
        warm = warm.mapaccum(f"sc_sweep_{warm_iterations}", CHUNK, [0], [0], {})
        self.backend, self.note = "vm", ""
        if compile:
            compiled = [compile_function(f) for f in (cold, warm)]
            if all(c is not None for c in compiled):
                cold, warm = compiled
                self.backend = "compiled"
            else:
                self.note = compiler_note() or (
                    "compiling the kernel failed (the C compiler or the cache folder, see "
                    "sc-casadi cache info): it runs in CasADi's virtual machine instead")
            if compile is True and self.backend == "vm":
                raise ModelError("compile=True but no working C compiler was found; "
                                 "set CC or use compile='auto'")
        self.cold, self.warm = cold, warm

    def _run(self, kernel, q0, values):
        """Evaluate ``kernel`` chunk by chunk; a sweep chains each chunk onto the last."""
        n = values.shape[0]
        out = [np.zeros((self.chain.nq, n)), np.zeros(n), np.zeros(n), np.zeros(n)]
        start = q0
        for a in range(0, n, CHUNK):
            b = min(n, a + CHUNK)
            chunk = np.empty((CHUNK, self.nl))
            chunk[: b - a] = values[a:b]
            chunk[b - a:] = values[b - 1]  # pad with the last case; discarded below
            if kernel is self.cold:
                init = np.empty((self.chain.nq, CHUNK))
                init[:, : b - a] = q0[:, a:b]
                init[:, b - a:] = q0[:, b - 1:b]
            else:
                init = start
            res = kernel(init, self.p, chunk.T, self.scale, self.length)
            out[0][:, a:b] = np.array(res[0])[:, : b - a]
            for k in (1, 2, 3):
                out[k][a:b] = np.array(res[k]).ravel()[: b - a]
            start = out[0][:, b - 1]
        return out

    def _verdict(self, grad, pivot, jump):
        """Per case, the verdict of a single solve on the kernel's measures (verify.py's
        thresholds): balanced, definite by margin, and no jump between increments."""
        return balanced(grad) & definite_margin(pivot) & (jump <= MAX_STEP_MOTION)

    def solve(self, values: ArrayLike) -> BatchResult:
        """Equilibria for load values ``values`` (shape ``(cases, n_load_values)``), from rest.

        Each case follows the load from rest in ``substeps`` increments, like a single
        :func:`~sc_casadi.solve_equilibrium`; cases failing a check go to IPOPT.
        """
        values = np.atleast_2d(np.asarray(values, dtype=float))
        if values.shape[1] != self.nl:
            raise ModelError(f"each case needs {self.nl} load values, got {values.shape[1]}")
        n = values.shape[0]
        q0 = np.repeat(self.chain.rest()[:, None], n, axis=1)
        q, grad, pivot, jump = self._run(self.cold, q0, values)
        ok = self._verdict(grad, pivot, jump)
        return self._finish(q, grad, pivot, ok, values, sweep=False)

    def sweep(self, load_factors: ArrayLike) -> BatchResult:
        """Equilibria along ``load_factors`` of the load pattern, each warm-started."""
        factors = np.asarray(load_factors, dtype=float).ravel()
        values = factors[:, None] * load_values(self.loads)[None, :]
        q, grad, pivot, jump = self._run(self.warm, self.chain.rest(), values)
        ok = self._verdict(grad, pivot, jump)
        return self._finish(q, grad, pivot, ok, values, sweep=True, factors=factors)

    def _finish(self, q, grad, pivot, ok, values, *, sweep, factors=None):
        q = q.T.copy()
        fallback = ~ok
        converged, stable = ok.copy(), ok.copy()
        if sweep and fallback.any():
            # Re-trace the sweep from the last good case before the first failure.
            first = int(np.argmax(fallback))
            qs = self.chain.rest() if first == 0 else q[first - 1]
            path = LoadPath(self.chain, self.loads, q=qs,
                            lam=0.0 if first == 0 else factors[first - 1])
            redone = path.sweep(list(factors), start=first)
            for i, r in enumerate(redone, first):
                q[i], converged[i], stable[i] = r.q_vector, r.converged, r.stable
                grad[i], pivot[i] = self._measured(r, values[i])
            fallback[first:] = True
        elif fallback.any():
            for i in np.flatnonzero(fallback):
                r = LoadPath(self.chain, with_values(self.loads, values[i])).solve()
                q[i], converged[i], stable[i] = r.q_vector, r.converged, r.stable
                grad[i], pivot[i] = self._measured(r, values[i])
        return BatchResult(self.chain, q, converged, stable, fallback, grad, pivot, self.backend)

    def _measured(self, result, values):
        """A fallback case's verification numbers on the kernel's yardstick: the relative
        gradient and the smallest eigenvalue of D^-1/2 K D^-1/2 (where the kernel reports
        its smallest LDL pivot: the same sign, the same scale)."""
        check = self.problem.verify(result.q_vector, self.p, values, self.scale)
        return check.relative, check.margin
