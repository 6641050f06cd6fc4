r"""The compiled Newton fast path: damped Newton on the exact gradient and Hessian, in C.

Every equilibrium solve first tries Newton; IPOPT is the fallback (:mod:`~sc_casadi.solve.path`).
For the potential :math:`V(q)` of a chain (:mod:`~sc_casadi.solve.nested`) one step is

.. math::

    K = R^T R \ \text{(Cholesky)}, \qquad \delta = K^{-1} \nabla V, \qquad
    q \leftarrow q - \alpha\,\delta, \qquad
    \alpha = \min\Big(1, \frac{\delta_{max}}{\|\delta\|_\infty}\Big),

where the smallest Cholesky pivot of :math:`K` over its diagonal is above ``EIGEN_TOL``;
where it is not (a neutral direction: a free mechanism no load reaches, a critical point)
the factor is of :math:`K + \epsilon\, \mathrm{diag}(k)` (:math:`\epsilon` =
``EIGEN_TOL``, :math:`k_i = |K_{ii}|` floored at ``1e-12`` of the largest), whose step is
finite there (zero where the gradient is). So a step is taken only where the Hessian over
its diagonal is not unstable by the one rule's bands
(:func:`~sc_casadi.solve.verify.stability`: a factorisation that fails makes the step NaN:
Newton never heads for a saddle), and no step moves a coordinate more than
``MAX_NEWTON_STEP`` rad. With equality constraints :math:`c(q) = 0`
(closures, :mod:`~sc_casadi.solve.constrained`) Newton works on the KKT system of the
Lagrangian :math:`L = V - \nu^T c` in :math:`x = (q, \nu)`,

.. math::

    \begin{bmatrix} H & -A^T \\ A & 0 \end{bmatrix}
    \begin{bmatrix} \delta_q \\ \delta_\nu \end{bmatrix} =
    \begin{bmatrix} \nabla V - A^T \nu \\ c \end{bmatrix}, \qquad
    H = \nabla^2 V - \textstyle\sum_i \nu_i \nabla^2 c_i, \quad A = \partial c / \partial q,

whose multipliers :math:`\nu` are the constraint forces (the reactions).

The *path kernel* (:func:`newton_path`) walks the load values from ``loads0`` to ``loads1`` in
``SUBSTEPS`` equal increments, a secant predictor and at most ``ITERATIONS`` steps each (an
increment stops once its step is below ``STEP_TOL``; a failed one skips the rest), and
returns the answer with what decides whether to trust it: every increment converged, no
failed factorisation (for a chain: the Cholesky pivots of :math:`K`, or of the shifted
:math:`K`, over its diagonal in the one rule's bands, above ``-EIGEN_TOL``), and how far
the frames moved in one increment (as in the load path: a jump of more than
``MAX_STEP_MOTION`` may be another branch). An answer the kernel trusts still goes
through the one verification (:func:`~sc_casadi.solve.verify.verdict`). A spatial step of
more than ``HEAVY_STEP_INSTRUCTIONS`` (an exact Hessian through a flexure's Magnus steps)
costs more than the kernel call, so its path kernel walks the span in ``FIRST_INCREMENTS``
increments first, each checked the same way, and the ``SUBSTEPS`` ones only where those
fail. A heavy step carries the answer's measures by a function that evaluates the Hessian
once for both (:meth:`~sc_casadi.solve.nested.EquilibriumProblem.step_and_answer`). Where a
Newton step costs at least ``CHORD_MIN_RATIO`` gradients (:func:`chord_pays`), a Newton step
of at most ``CHORD_START`` is followed by *chord steps* (:func:`chord_step`): its factor
with a new gradient, :math:`\delta = (R^T R)^{-1} \nabla V(q)`, while each shrinks the
step by ``CHORD_CONTRACTION``; they converge linearly, at a rate of the distance the factor
is from the answer, to the same answer for a fraction of the exact Hessians. A kernel may
also start from a factor carried in (``newton_path``'s ``carried``: a batch sweep's last
verdict, :mod:`~sc_casadi.solve.batch`), with chord steps by the same rules, so that a
case of a sweep costs one exact Hessian, its own verdict's.

Kernels are built once per structure; :class:`Kernel` evaluates them through CasADi's
numeric buffers (no conversion of arguments), merges their common subexpressions on their
``OPTIMISE_AFTER``-th use and compiles them to C
(:func:`~sc_casadi.solve.compile.compile_function`) on their ``COMPILE_AFTER``-th, so a
structure solved a few hundred times (a scenario's sweep, a design's re-solves) never waits
for a compiler, and a structure solved in a loop (a study, a controller) runs in C.

Examples
--------
>>> import numpy as np
>>> from sc_casadi import Force
>>> from sc_casadi.reference.studies import cantilever
>>> from sc_casadi.solve.formulation import problem_for
>>> chain = cantilever(n=3)
>>> problem = problem_for(chain, [Force("tip", (0.0, 1.0))])
>>> q, nu, ok, iterations, _ = problem.newton.path(chain.rest(), chain.parameters(),
...                                                np.zeros(2), np.array([0.0, 1.0]))
>>> bool(ok), round(problem.model.evaluate(q, chain.parameters())[1]["tip"].y, 4)
(True, 0.3017)
"""

import functools
import math
import threading

import casadi as ca
import numpy as np

from .compile import compile_function, compile_later
from .verify import EIGEN_TOL, all_finite

__all__ = ["Kernel", "NewtonSolver", "newton_step", "newton_step_outputs", "cholesky_step",
           "kkt_terms", "kkt_step",
           "called",
           "code_instructions", "newton_path",
           "MAX_NEWTON_STEP", "MAX_STEP_MOTION", "STEP_TOL", "LOOSE_STEP_TOL", "SUBSTEPS",
           "ITERATIONS", "FIXED_ITERATIONS", "COMPILE_AFTER", "OPTIMISE_AFTER",
           "COMPILE_MAX_INSTRUCTIONS", "LARGE_KERNEL_FLAGS", "LARGE_KERNEL_MAX_INSTRUCTIONS",
           "LARGER_KERNEL_FLAGS",
           "CSE_MAX_NODES", "HEAVY_STEP_INSTRUCTIONS", "FIRST_INCREMENTS", "first_increments",
           "SHARED_ANSWER_FRACTION",
           "common_subexpressions", "with_common_subexpressions", "frame_motion",
           "NEWTON_MAX_NQ", "FACTOR_FRACTION", "newton_affordable", "NEWTON_STATUS",
           "STEP_OUTPUTS", "damped", "chord_step", "split_calls", "chord_pays", "CHORD_START",
           "CHORD_CONTRACTION", "CHORD_FINISH", "CHORD_MIN_RATIO"]

# A load step whose frames move more than this (rad, or fraction of the chain length) may
# have jumped to another branch: the load path (solve.path) retries it smaller, and the
# Newton kernel does not trust it.
MAX_STEP_MOTION = 0.35
# The largest Newton step on any coordinate (rad).
MAX_NEWTON_STEP = 0.5
# An increment has converged once the Newton step just taken was below this (rad; the last
# increment: Newton converges quadratically, so the error left is of order its square), or
# below LOOSE_STEP_TOL (the increments before it: points the predictor starts from, within
# about 2.5e-3 rad of the branch, which the next increment's steps correct: a tighter
# tolerance costs every increment a second step, 18 against 12 steps for SC-3 from rest at
# P L^2/EI = 5, and changes no answer beyond rounding).
STEP_TOL = 1e-8
LOOSE_STEP_TOL = 5e-2
# Load increments of one kernel call, and Newton steps at most per increment.
SUBSTEPS = 8
ITERATIONS = 10
# Steps at most of a solve at one load (a guess, a warm start, a trial leaving a saddle):
# near a minimum whose Hessian is nearly singular (just past a bifurcation) Newton gains
# only about a third of the error a step until it is close, so a trial 0.1 rad from a
# buckled state of amplitude 1e-6 needs some 30 steps (each stops once converged).
FIXED_ITERATIONS = 40
# Kernel calls in the virtual machine before the kernel is compiled to C: about where the
# compiler's seconds (once per machine: the disk cache keeps the library) are paid back by
# the tenths of a millisecond C saves per call. A kernel of more SX instructions than
# COMPILE_MAX_INSTRUCTIONS stays in the VM (its C would take the compiler minutes).
COMPILE_AFTER = 1000
COMPILE_MAX_INSTRUCTIONS = 50_000
# A larger kernel (an exact Hessian through the Magnus steps of a spatial flexure: some
# 217,000 instructions at n = 4, 5 MB of C) is compiled from its COMPILE_AFTER-th call too,
# but with the compiler run apart (solve.compile.compile_later, LARGE_KERNEL_FLAGS): its C
# takes gcc minutes, so the solves go on in the VM meanwhile and switch to the library on
# the first call after it is built; the disk cache keeps it, so another process compiles
# nothing (it generates the code and loads the library at its COMPILE_AFTER-th call). -O1
# runs the increment about twice as fast as -O0 (benchmarks/spatial.py), for some three times
# the compile; -O2 (LARGE_KERNEL_FLAGS, up to LARGE_KERNEL_MAX_INSTRUCTIONS) the spatial n = 4
# cantilever's path kernel (220,910 instructions, 5.5 MB of C) 6 to 10 % faster again than
# -O1 (from rest to F = EI/L^2, 5 Newton steps and the answer: 509 against 564 us, 557
# against 611 us, the 10th percentiles of 1,500 calls each taking turns, two runs on a loaded
# machine; -Os 5 % slower than -O1), its solves' answers the same bit for bit, for some 2.5
# times -O1's compile (321 s of wall time there, 1.3 GB), which no solve waits for. A larger
# kernel keeps -O1 (LARGER_KERNEL_FLAGS): gcc's -O2 passes grow faster than the code.
LARGE_KERNEL_FLAGS = ("-O2",)
LARGE_KERNEL_MAX_INSTRUCTIONS = 250_000
LARGER_KERNEL_FLAGS = ("-O1",)
# Kernel calls before the graph is optimised (common subexpressions merged, for the VM and
# for the compiler): the merge costs about a finger's first solve, and pays off after some
# tens of calls.
OPTIMISE_AFTER = 64
# Common subexpressions are merged (casadi.cse: fewer instructions per call, a quarter of a
# small kernel's time) in graphs of up to this many nodes; cse takes about 3 us a node, so
# above it (a long tendon route over points along a flexure of many terms: 0.5 M nodes,
# 1.5 s) the build would cost more than the calls it speeds up.
CSE_MAX_NODES = 25_000
# A step of more SX instructions than this (an exact Hessian through a spatial flexure's
# Magnus steps: 141,000 at n = 4, against 3,000 for a planar SC-4) costs more than a kernel
# call (some 80 us compiled, 2.4 ms in the VM, where the planar SC-4's costs 3 us), so the
# path kernel of such a step walks the span in FIRST_INCREMENTS increments first, the
# SUBSTEPS ones only where those fail (newton_path's ``first``): a spatial n = 4 cantilever
# from rest at F = EI/L^2 (its tip turns 0.46 rad: one increment would move it more than
# MAX_STEP_MOTION) takes 6 steps where the SUBSTEPS increments take 11. Where the two fail
# (a span that moves the frames more than about 2 MAX_STEP_MOTION) the first of them has
# cost some 3 steps more. A lighter step keeps the SUBSTEPS increments alone: its steps cost
# less than the call. So does a planar one (heavy only on a long tendon route: the shipped
# tendon-guided strip took 12 steps with the two first, 10 without, and the planar answers
# stay bit for bit those they were).
HEAVY_STEP_INSTRUCTIONS = 50_000
FIRST_INCREMENTS = 2
# An answer that adds at most this fraction of the step's own instructions to the kernel
# (one that shares the step's Hessian: EquilibriumProblem.step_and_answer) is carried in
# the path kernel whatever its size.
SHARED_ANSWER_FRACTION = 0.1
# Up to this many coordinates (or coordinates and multipliers) there is a Newton kernel;
# above, only where the step is heavy enough that its symbolic factorisation, which grows
# as n^3, is a small part of it (newton_affordable).
NEWTON_MAX_NQ = 40
# Above NEWTON_MAX_NQ unknowns a Newton kernel is built where the symbolic factorisation, at
# most n^3 instructions (the guarded step's two Cholesky factors and their solves, measured:
# 0.97 n^3 at n = 27, 0.84 n^3 at 45, 0.73 n^3 at 120), is at most this fraction of the
# step's instructions: an exact Hessian through the Magnus steps of spatial flexures (the
# truncation estimate's n + 2 model of two strips at n = 3, a point along the first: 45
# coordinates, a step of 8.7 M instructions, of which the factor is 77,000; its Newton path
# from the coarse answer padded with zeros takes 4 steps, where IPOPT's nlpsol took 22 s to
# build). A planar chain's step (some thousands of instructions) stays below the limit.
FACTOR_FRACTION = 0.1
# Chord steps (chord_step: the last Newton step's factor, a new gradient) follow a Newton
# step of at most CHORD_START (rad) in a structure whose Newton step costs at least
# CHORD_MIN_RATIO chord steps (chord_pays: a spatial flexure's exact Hessian, 16 gradients
# at n = 4; a planar chain's, 3 to 5, keeps Newton alone). Each must shrink the step by
# CHORD_CONTRACTION at least (else Newton again, from where the chord stood), and the
# increment has converged at a chord step of at most CHORD_FINISH * STEP_TOL after a chord
# (whose shrinking measured the rate): a chord converges linearly, so the error it leaves is
# its last step times the rate, not that step's square as Newton's is. A chord costs a
# sixteenth of a Newton step at n = 4 (14,000 SX instructions against 218,000), so chords
# pay from far out: the spatial n = 4 cantilever's path from rest under 24 tip forces of
# random direction and size up to 6 EI/L^2 (counted, solve.counting) took 239 exact
# Hessians and 105 chords at CHORD_START = 0.05, 202 and 218 at 0.2, 187 and 277 at 0.3,
# 184 and 302 at 0.5: 2.23, 1.96, 1.86 and 1.85 M instructions a solve; with a tip moment
# up to GJ/L too, 1.91 M at 0.05 against 1.71 M at 0.3; at F = EI/L^2, 3 Hessians and 5
# chords against 2 and 9. The answers are the same to 4e-15 (each is settled by the same
# rule), every chord still has to shrink the step by CHORD_CONTRACTION, and an increment's
# iterations are few (ITERATIONS, the C export's 4). Those counts were taken with the
# Hessian by casadi.hessian (218,000); by the chain rule through the steps
# (model.spatial_derivatives: 141,000, a chord a tenth of it) they cost 1.46, 1.31, 1.26
# and 1.25 M instructions a solve, so 0.3 stays.
CHORD_START = 0.3
CHORD_CONTRACTION = 0.1
CHORD_FINISH = 1e-4
CHORD_MIN_RATIO = 8
# The status word of a solve that Newton answered (IPOPT's words otherwise).
NEWTON_STATUS = "Newton_Succeeded"


def newton_affordable(unknowns, step):
    """Whether a Newton kernel is built for ``unknowns`` unknowns: none without unknowns;
    up to ``NEWTON_MAX_NQ`` of them always; above, where the symbolic factorisation (at most
    ``unknowns ** 3`` instructions) is at most ``FACTOR_FRACTION`` of the step's own
    instructions (:func:`code_instructions`). ``step()`` gives the step Function
    (:func:`newton_step` or :func:`kkt_step`), built only where its size decides (a chain
    without coordinates has none to build)."""
    if unknowns <= 0:
        return False
    return unknowns <= NEWTON_MAX_NQ or unknowns ** 3 <= FACTOR_FRACTION * code_instructions(
        step())


class Kernel:
    """A ``casadi.Function`` evaluated through its numeric buffer, optimised and compiled on
    repeated use.

    Inputs are copied into numpy arrays bound to the function once (dense, column-major);
    :meth:`__call__` returns copies of the dense outputs as flat arrays. A structure solved
    a few times should not pay for optimising its graph, one solved often should not run
    an unoptimised one: on the ``OPTIMISE_AFTER``-th call the buffer is rebound to the
    function ``optimise()`` gives (default: an SX function with its common subexpressions
    merged, :func:`with_common_subexpressions`), and on the ``compile_after``-th that one is
    compiled to C, where a compiler works: at once where its size, SX instructions, is at
    most ``COMPILE_MAX_INSTRUCTIONS`` (``optimise`` returns ``(function, size)``), else by a
    compiler run apart (``LARGE_KERNEL_FLAGS`` up to ``LARGE_KERNEL_MAX_INSTRUCTIONS``,
    ``LARGER_KERNEL_FLAGS`` above), the kernel switching to the library on its
    first call after the build (:meth:`wait` waits for it). Thread-safe (one lock per
    kernel).
    """

    def __init__(self, function, compile_after=COMPILE_AFTER, optimise=None):
        self.function = function
        self._optimise = optimise or (lambda: _optimised(function))
        self._merged = None
        self.compiled, self._tried, self._pending = False, False, None
        self._calls, self._compile_after = 0, compile_after
        self._lock = threading.Lock()
        self._bind(function)

    @property
    def optimised(self):
        """Whether the kernel runs its optimised graph (from the ``OPTIMISE_AFTER``-th call)."""
        return self._merged is not None

    def _bind(self, f):
        self._buffer, self._trigger = f.buffer()  # the buffer must outlive its trigger
        self._ins = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self._single = [a.size == 1 for a in self._ins]  # a float goes in as a[0] = x
        self._outs = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        for i, a in enumerate(self._ins):
            self._buffer.set_arg(i, memoryview(a))
        for i, a in enumerate(self._outs):
            self._buffer.set_res(i, memoryview(a))

    def _step_up(self):
        """Optimise on the ``OPTIMISE_AFTER``-th call, compile on the ``compile_after``-th
        (once: without a compiler, or too large, the kernel stays in the VM)."""
        if self._merged is None and self._calls >= min(OPTIMISE_AFTER, self._compile_after):
            self._merged = self._optimise()
            self._bind(self._merged[0])
        if self._calls == self._compile_after and not self._tried:
            self._tried = True
            target, size = self._merged
            if size > COMPILE_MAX_INSTRUCTIONS:
                flags = (LARGE_KERNEL_FLAGS if size <= LARGE_KERNEL_MAX_INSTRUCTIONS
                         else LARGER_KERNEL_FLAGS)
                self._pending = compile_later(target, flags)
                return
            fast = compile_function(target)
            if fast is not None:
                self._bind(fast)
                self.compiled = True

    def _take_pending(self):
        """Switch to the library a compile apart built, once it is ready (None: it failed,
        the kernel stays in the VM)."""
        if self._pending.ready:
            fast, self._pending = self._pending.load(), None
            if fast is not None:
                self._bind(fast)
                self.compiled = True

    def wait(self, timeout=None):
        """Wait up to ``timeout`` seconds (None: until it ends) for a compile run apart and
        switch to its library; whether the kernel is compiled."""
        pending = self._pending
        if pending is not None:
            pending.wait(timeout)
            with self._lock:
                if self._pending is not None:
                    self._take_pending()
        return self.compiled

    def __call__(self, *args):
        if len(args) != len(self._ins):  # a missing input would keep the last call's value
            raise TypeError(f"{self.function.name()} takes {len(self._ins)} inputs, got "
                            f"{len(args)}")
        with self._lock:
            self._calls += 1
            if self._compile_after and not self._tried:
                self._step_up()
            elif self._pending is not None:
                self._take_pending()
            for a, x, single in zip(self._ins, args, self._single):
                if single and x.__class__ is float:
                    a[0] = x  # a fifth of a[:] = x
                else:
                    a[:] = x
            self._trigger()
            return tuple([o.copy() for o in self._outs])


def _optimised(f):
    """``(f with common subexpressions merged, its SX instructions)`` for an SX function;
    ``(f, its instructions)`` otherwise."""
    if f.is_a("SXFunction"):
        f = with_common_subexpressions(f)
    return f, code_instructions(f)


def frame_motion(fa, fb, length):
    """How far the frames moved between two configurations, frame poses ``fa`` and ``fb``
    (3 x n, rows x, y, angle): the largest turn (rad) or shift (fraction of ``length``),
    the measure every load step is checked by against ``MAX_STEP_MOTION``. SX, MX or DM.
    Spatial poses (12 x n, rows x, y, z and the rotation matrix) measure the turn by the
    largest change of a rotation entry (at most the angle turned)."""
    if fa.size1() == 12:
        return ca.fmax(ca.mmax(ca.fabs(fa[3:, :] - fb[3:, :])),
                       ca.mmax(ca.fabs(fa[:3, :] - fb[:3, :])) / length)
    return ca.fmax(ca.mmax(ca.fabs(fa[2, :] - fb[2, :])),
                   ca.mmax(ca.fabs(fa[:2, :] - fb[:2, :])) / length)


# The floor of the Newton step's diagonal shift, relative to the largest diagonal entry (a
# coordinate the potential does not depend on has none).
SHIFT_FLOOR = 1e-12


def cholesky_step(k, g, chol=ca.chol, solve=None, factor=False):
    """``(step, pivot)`` (with ``factor``, ``(step, pivot, R)``, ``R`` the upper factor the
    step was solved with, dense upper triangular: a chord step's, :func:`chord_step`) by a
    symbolic Cholesky factorisation: ``step = K^-1 g`` and
    ``pivot`` the smallest pivot of ``K`` over its diagonal where that pivot is above
    ``EIGEN_TOL`` (a clearly definite ``K``: the plain Newton step); elsewhere (``K``
    singular or nearly, or indefinite) the step and pivot of the shifted factor ``R`` of
    ``K + EIGEN_TOL diag(k)`` (``k`` the magnitudes of ``K``'s diagonal, floored at
    ``SHIFT_FLOOR`` of the largest): ``step = (R^T R)^-1 g``, ``pivot`` the smallest
    ``R_jj^2 / k_j`` less ``EIGEN_TOL``. Either pivot is in the bands of the one rule
    (:func:`~sc_casadi.solve.verify.stability`: above ``-EIGEN_TOL`` exactly where a
    factor exists; NaN where none does), and a neutral direction gets a finite step (zero
    where the gradient is).

    ``chol(K)`` gives the upper factor and ``solve(R, g)`` :math:`(R^T R)^{-1} g`: CasADi's
    by default (SX); the structured C export passes its own, written as called Functions
    (MX), so that its step is this one rule.

    Examples
    --------
    >>> import casadi as ca
    >>> step, pivot = cholesky_step(ca.DM([[4.0, 0.0], [0.0, 1.0]]), ca.DM([2.0, 3.0]))
    >>> step.full().ravel().tolist(), float(pivot)
    ([0.5, 3.0], 1.0)
    """
    if solve is None:
        def solve(r, b):
            return ca.solve(r, ca.solve(r.T, b))
    r = chol(k)  # upper triangular, R^T R = K
    plain = solve(r, g)
    # Dense diagonals (a structural zero is an explicit 0), each entry compared: mmin skips
    # a NaN, and CasADi simplifies sqrt(x)^2 / x to 1, so a zero or negative pivot shows
    # only in R_jj itself (0, or NaN: neither compares above 0).
    rd, kd = ca.densify(ca.diag(r)), ca.densify(ca.diag(k))
    pivot = ca.mmin(rd ** 2 / kd)
    clear = ca.mmin(ca.vertcat(rd > 0, rd ** 2 / kd > EIGEN_TOL, 1.0)) > 0.5
    diag = ca.fabs(kd)
    diag = ca.fmax(diag, ca.fmax(SHIFT_FLOOR * ca.mmax(diag), 1e-300))
    rs = chol(k + EIGEN_TOL * ca.diag(diag))
    shifted = solve(rs, g)
    rsd = ca.densify(ca.diag(rs))
    factored = ca.mmin(ca.vertcat(rsd > 0, 1.0)) > 0.5
    shifted_pivot = ca.if_else(factored, ca.mmin(rsd ** 2 / diag) - EIGEN_TOL, math.nan)
    out = ca.if_else(clear, plain, shifted), ca.if_else(clear, pivot, shifted_pivot)
    if not factor:
        return out
    upper = ca.Sparsity.upper(k.shape[0])
    return (*out, ca.if_else(clear, ca.project(ca.densify(r), upper),
                             ca.project(ca.densify(rs), upper)))


def common_subexpressions(exprs):
    """``exprs`` (SX) with common subexpressions merged (``casadi.cse``), where their graph
    has at most ``CSE_MAX_NODES`` nodes; otherwise as they are (the same values)."""
    exprs = [ca.SX(e) for e in exprs]  # constants (a chain with no coordinates) as SX too
    if sum(ca.n_nodes(e) for e in exprs) > CSE_MAX_NODES:
        return exprs
    return ca.cse(exprs)


def with_common_subexpressions(f):
    """The SX function ``f`` rebuilt with :func:`common_subexpressions` (same names, same
    values, fewer instructions: what is compiled to C)."""
    ins = f.sx_in()
    outs = common_subexpressions(f.call(ins))
    return ca.Function(f.name(), ins, outs, f.name_in(), f.name_out())


def newton_step(q, p, loads, potential, hessian=None, gradient=None):
    """The damped Newton step on ``potential(q; p, loads)`` (SX) as the Function
    ``sc_newton_step: (x, p, loads) -> (x_next, step, pivot, factor)``: ``step`` the max-norm
    of the undamped step (rad), ``pivot`` the smallest Cholesky pivot of ``K`` (or of the
    shifted ``K``) over its diagonal, in the one rule's bands (a step is taken where it is
    above ``-EIGEN_TOL``), ``factor`` the upper Cholesky factor the step was solved with
    (what a chord step reuses, :func:`chord_step`; a path without chord steps never
    evaluates it).
    ``hessian`` and ``gradient``: the potential's, where the caller has them already (the
    symbolic Hessian of a long tendon route is most of a structure's build)."""
    if hessian is None or gradient is None:
        hessian, gradient = ca.hessian(potential, q)
    return ca.Function("sc_newton_step", [q, p, loads], newton_step_outputs(q, hessian, gradient),
                       ["x", "p", "loads"], list(STEP_OUTPUTS))


# The outputs of newton_step (kkt_step has the first three: its factor is not reused).
STEP_OUTPUTS = ("x_next", "step", "pivot", "factor")


def newton_step_outputs(q, hessian, gradient):
    """``[x_next, step, pivot, factor]`` of :func:`newton_step` as expressions of
    ``hessian`` and ``gradient`` at ``q`` (SX): what a function evaluating the Hessian for
    more than the step (:meth:`~sc_casadi.solve.nested.EquilibriumProblem.step_and_answer`)
    holds."""
    step, pivot, factor = cholesky_step(hessian, gradient, factor=True)
    return [*damped(q, step), pivot, factor]


def damped(q, step):
    """``[q - alpha step, |step|_inf]``, ``alpha`` the damping that keeps every coordinate's
    move within ``MAX_NEWTON_STEP``: the one damping of Newton's and the chord's steps."""
    size = ca.mmax(ca.fabs(step))
    alpha = ca.fmin(1.0, MAX_NEWTON_STEP / (size + 1e-300))
    return [q - alpha * step, size]


def chord_step(q, p, loads, gradient):
    r"""The chord step ``sc_chord_step: (x, p, loads, factor) -> (x_next, step)``: Newton's
    step with the factor ``R`` of an earlier Newton step (:func:`newton_step`'s ``factor``)
    in place of the Hessian's at ``q``,

    .. math::

        \delta = (R^T R)^{-1} \nabla V(q), \qquad q \leftarrow q - \alpha\,\delta,

    damped as Newton's is. It costs the gradient (and two triangular solves) where
    Newton's costs the exact Hessian too: for a spatial flexure 13,800 SX instructions
    against 141,000 at n = 4. Near the answer it converges linearly at a rate of about
    the distance the Hessian was factored at, times its change with ``q``: the path kernel
    (:func:`newton_path`) takes it once a Newton step is at most ``CHORD_START`` and while
    each step shrinks by ``CHORD_CONTRACTION`` at least.

    Examples
    --------
    >>> import casadi as ca
    >>> q, p, l = ca.SX.sym("q", 2), ca.SX.sym("p", 0), ca.SX.sym("l", 0)
    >>> chord = chord_step(q, p, l, ca.vertcat(4 * q[0], q[1] - 1))
    >>> x, size = chord([1.0, 0.0], [], [], ca.DM([[2.0, 0.0], [0.0, 1.0]]))
    >>> x.full().ravel().tolist(), float(size)
    ([0.5, 0.5], 1.0)
    """
    nq = q.numel()
    r = ca.SX.sym("factor", ca.Sparsity.upper(nq))
    step = ca.solve(r, ca.solve(r.T, gradient))
    return ca.Function("sc_chord_step", [q, p, loads, r], damped(q, step),
                       ["x", "p", "loads", "factor"], ["x_next", "step"])


def chord_pays(step, chord):
    """Whether a chord step (:func:`chord_step`) pays beside a Newton step
    (:func:`newton_step`): ``step``, the work of a Newton step, at least ``CHORD_MIN_RATIO``
    times ``chord``, a chord step's (the chord takes some two steps where Newton takes one,
    from ``CHORD_START``). The work in SX instructions a call evaluates: for a Function its
    :func:`code_instructions`; the C export's structured Hessian is mapped columns, whose
    code is less than their work, so it passes its own count."""
    return step >= CHORD_MIN_RATIO * chord


def kkt_terms(q, p, loads, potential, residual, lagrangian=None, gradient=None):
    r"""What the KKT step and the closures' compiled checks both evaluate, as one Function
    ``sc_kkt_terms: (q, p, loads, nu) -> (grad, residual, jacobian, H)``: :math:`\nabla V`,
    the residuals :math:`c`, :math:`A = \partial c / \partial q` and the Hessian of the
    Lagrangian :math:`H = \nabla^2 V - \sum_i \nu_i \nabla^2 c_i`, most of either's
    instructions. :func:`kkt_step` and the compiled verdict call it (:func:`called`), so
    their generated C holds it once (:func:`code_instructions` counts it once).
    ``lagrangian`` ``(nu, H)`` and ``gradient`` (of ``potential``): the multipliers'
    symbols and the Lagrangian's Hessian in them, where the caller has them already."""
    m = residual.numel()
    if lagrangian is None or gradient is None:
        nu = ca.SX.sym("nu", m)
        h, gl = ca.hessian(potential - ca.dot(nu, residual), q)
        gradient = ca.substitute(gl, nu, ca.SX.zeros(m))
    else:
        nu, h = lagrangian
    return ca.Function("sc_kkt_terms", [q, p, loads, nu],
                       [gradient, residual, ca.jacobian(residual, q), h],
                       ["q", "p", "loads", "nu"], ["grad", "residual", "jacobian", "H"])


def called(f, *args):
    """The outputs of Function ``f`` at SX ``args`` as a call node (``never_inline``): the
    caller's graph calls ``f`` instead of holding its instructions, so a Function called
    from several generated functions is generated once."""
    return f.call(list(args), False, True)


def split_calls(both, step, other):
    """``(step, other)`` again, each with its own signature, as calls (:func:`called`) of
    ``both: (x, p, loads, scale) -> (step's outputs, other's outputs)``, one function that
    evaluates what the two share (an exact Hessian) once: the step takes ``both``'s first
    outputs (its ``scale`` 1), ``other`` (``(q, p, loads, scale) -> ...``) the rest, its
    ``q`` padded with zeros to ``x`` where ``x`` is longer (a KKT step's multipliers)."""
    n = step.n_out()  # the step's outputs come first
    xs, ps, ls = (ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(3))
    first = ca.Function(step.name(), [xs, ps, ls], called(both, xs, ps, ls, ca.SX(1.0))[:n],
                        step.name_in(), step.name_out())
    ins = [ca.SX.sym(other.name_in(i), other.sparsity_in(i)) for i in range(other.n_in())]
    pad = step.nnz_in(0) - ins[0].numel()
    x = ca.vertcat(ins[0], ca.SX.zeros(pad)) if pad > 0 else ins[0]
    second = ca.Function(other.name(), ins, called(both, x, *ins[1:])[n:], other.name_in(),
                         other.name_out())
    return first, second


def code_instructions(*functions):
    """The SX instructions of ``functions`` as their generated C holds them: each one's own
    and, once, those of every Function they call (:func:`called`), recursively."""
    seen, total, todo = set(), 0, list(functions)
    while todo:
        f = todo.pop()
        if f is None or f.name() in seen:
            continue
        seen.add(f.name())
        total += f.n_instructions()
        if f.is_a("SXFunction"):  # an MX function's count is of its calls (its own unit)
            todo += [f.get_function(name) for name in f.get_function()]
    return total


def kkt_step(terms):
    """The Newton step on the KKT system of ``min V s.t. residual = 0`` in ``x = (q, nu)``,
    ``sc_kkt_step: (x, p, loads) -> (x_next, step, pivot)``, from the terms of
    :func:`kkt_terms` (called, not copied), the system equilibrated (each closure's row
    over its size, the multipliers in the units of :math:`H`: the same step whatever the
    units): ``step`` the max-norm of the undamped step in ``q`` (rad), ``pivot`` 1 (the
    reduced Hessian is checked afterwards). An MX ``terms`` gives an MX step (the exported C
    of a spatial mechanism: its KKT matrix solved by CasADi's sparse QR, a loop in the C)."""
    kind = ca.MX if terms.is_a("MXFunction") else ca.SX
    q, p, loads = (kind.sym(terms.name_in(i), terms.sparsity_in(i)) for i in range(3))
    nq, m = q.numel(), terms.nnz_in(3)
    nu = kind.sym("nu", m)
    gradient, residual, jac, h = called(terms, q, p, loads, nu)
    g = gradient - ca.mtimes(jac.T, nu)
    # Equilibrated: the closures' rows over their sizes (lengths, 1 for an angle) and the
    # multipliers in units of H, delta_nu = c * delta_nu^, c = max|H| / |A_i|. The same
    # solution, but a matrix of entries of one size: unscaled, H (EI/L) beside A (L) at
    # EI = 1e-6, L = 1e3 is a condition of 1e12 and steps that do not converge.
    c = ca.fmax(ca.mmax(ca.fabs(h)), 1e-300) / ca.sqrt(ca.sum2(jac ** 2))
    a = jac * ca.repmat(c, 1, nq)  # diag(c) A
    kkt = ca.blockcat([[h, -a.T], [a, kind(m, m)]])
    scaled = ca.solve(kkt, ca.vertcat(g, c * residual))
    step = ca.vertcat(scaled[:nq], c * scaled[nq:])
    size = ca.mmax(ca.fabs(step[:nq]))
    alpha = ca.fmin(1.0, MAX_NEWTON_STEP / (size + 1e-300))
    x = ca.vertcat(q, nu)
    out = [x - alpha * step, size, kind(1.0)]
    return ca.Function("sc_kkt_step", [x, p, loads], out, ["x", "p", "loads"],
                       ["x_next", "step", "pivot"])


def first_increments(step, frames):
    """The increments of a path kernel's first try (:func:`newton_path`'s ``first``):
    ``FIRST_INCREMENTS`` for a step above ``HEAVY_STEP_INSTRUCTIONS`` of a spatial structure
    (``frames`` gives SE(3) poses, 12 rows), whose Hessian costs more than the kernel call;
    0 (the ``substeps`` increments alone) elsewhere. The one rule of the single solve's
    path kernel (:class:`NewtonSolver`) and a batch's cold starts (solve.batch)."""
    heavy = code_instructions(step) > HEAVY_STEP_INSTRUCTIONS
    return FIRST_INCREMENTS if heavy and frames.size1_out(0) == 12 else 0


def newton_path(step, nq, frames, length, substeps=SUBSTEPS, iterations=ITERATIONS,
                answer=None, shift=False, first=0, chord=None, carried=False):
    """The path kernel ``sc_newton_path: (x0, p, loads0, loads1, warm) -> (x, ok, iterations,
    motion)`` from a step Function (:func:`newton_step` or :func:`kkt_step`).

    ``frames(q, p)`` (SX Function) gives the frame poses (3 x n), ``length(p)`` the
    characteristic length; ``warm`` is 1 when ``x0`` is an equilibrium at ``loads0`` (the
    secant predictor may then start from it) and 0 for a guess. ``ok`` is 1 when every
    increment converged with positive pivots and moved its frames by at most
    ``MAX_STEP_MOTION``; ``motion`` is the largest such move.

    With ``answer``, a Function ``(q, p, loads, scale) -> ...`` (the measures the
    verification and the result read of an answer), the kernel takes ``scale`` as a sixth
    input and returns ``answer``'s outputs at its ``x`` and ``loads1`` after its own: one
    call gives the answer and its measures.

    With ``shift``, the kernel takes a last input ``shift`` (``nx``): Newton starts from
    ``x0 + shift`` (a predictor's guess: the batch path's secant sweep,
    :mod:`~sc_casadi.solve.batch`), while the frames' motion is still measured from ``x0``
    (the previous answer), so the branch check means what it means without a predictor.

    With ``first`` (a heavy step: :data:`FIRST_INCREMENTS` where the step is above
    :data:`HEAVY_STEP_INSTRUCTIONS`), the kernel first walks the span in ``first`` equal
    increments, each passing the test every increment passes (converged, positive pivots,
    the frames moved by at most ``MAX_STEP_MOTION``), and keeps that answer; only where it
    fails do the ``substeps`` increments run, from ``x0`` as without it (their steps and
    motion checks skipped otherwise). ``iterations`` counts the steps of both. A kernel of
    at most ``first`` substeps walks them alone.

    With ``chord`` (:func:`chord_step`, beside a step with a ``factor``: :func:`newton_step`
    where :func:`chord_pays`), a Newton step of at most ``CHORD_START`` is followed by chord
    steps on its factor while each shrinks the step by ``CHORD_CONTRACTION`` (a step that
    does not is not taken: Newton's follows), an increment converged at a chord step after
    a chord of at most ``CHORD_FINISH`` times its tolerance. ``iterations`` counts chord
    steps as steps; each increment starts with Newton's, and its last step is Newton's.

    With ``carried`` (and ``chord``), the kernel takes two last inputs, ``carried_factor``
    (an upper factor :math:`R`, :math:`R^T R \approx K`, of a point near ``x0``: a
    sweep's last answer, :mod:`~sc_casadi.solve.batch`) and ``carried`` (1 where that
    factor is one to use, 0 where there is none): where it is 1 the first increment starts
    with chord steps on it instead of Newton's step, the first of them taken only where it
    is at most ``CHORD_START`` (the bound a Newton step has to pass before chords follow
    it), each after it shrinking the step by ``CHORD_CONTRACTION``, the increment settled
    as any (a chord after a chord of at most ``CHORD_FINISH`` times its tolerance); a
    chord refused hands over to Newton's step, and the rules go on as without it. Where it
    is 0 the kernel steps as the one without ``carried``. (The increment's last step is
    still Newton's; ``iterations`` counts chord steps as steps.)
    """
    if carried and chord is None:
        raise ValueError("a carried factor is for chord steps: newton_path(carried=True) "
                         "needs chord")
    nx, npar = step.nnz_in(0), step.nnz_in(1)
    nl = step.nnz_in(2)
    kind = ca.MX if step.is_a("MXFunction") else ca.SX
    x, p, lv = kind.sym("x", nx), kind.sym("p", npar), kind.sym("loads", nl)
    tol, alive, done = kind.sym("tol"), kind.sym("alive"), kind.sym("done")
    taken = step(x=x, p=p, loads=lv)
    xn, size, pivot = taken["x_next"], taken["step"], taken["pivot"]
    finite = ca.logic_and(size == size, pivot == pivot)  # NaN: K not positive definite
    good = ca.logic_and(finite, pivot > -EIGEN_TOL)  # the one rule's bands: not unstable
    if chord is None:
        work = ca.Function("sc_newton_work", [x, p, lv, tol, alive, done],
                           [ca.if_else(good, xn, x), size <= tol, good, kind(1.0)])
        skip = ca.Function("sc_newton_skip", [x, p, lv, tol, alive, done],
                           [x, done, alive, kind(0.0)])
        plain = ca.Function.if_else("sc_newton_iterate", work, skip)

        def iterate(run, x_now, mp, lj, tol_j, ok, converged, state, last_one):
            return (*plain(run, x_now, mp, lj, tol_j, ok, converged), state)

        state0 = ()
    else:
        # The state beside x: the factor of the last Newton step, the last step's size, and
        # what the next step is: Newton's (0), a first chord (1) or a chord after a chord
        # (2). Only the last can settle the increment: its shrinking measured the chord's
        # rate rho, so the error it leaves, rho / (1 - rho) times its size, is below it
        # (the first chord's size is the error to within the unmeasured rho).
        r = kind.sym("factor", chord.sparsity_in(3))
        last, again = kind.sym("last"), kind.sym("chord")
        ins = [x, p, lv, tol, alive, done, r, last, again]
        work = ca.Function("sc_newton_work", ins,
                           [ca.if_else(good, xn, x), size <= tol, good, kind(1.0),
                            taken["factor"], size,
                            ca.logic_and(good, size <= CHORD_START)])
        xc, sc = chord(x, p, lv, r)
        # A chord that does not shrink the step is not taken: Newton's follows.
        shrinks = ca.logic_and(sc == sc, sc <= CHORD_CONTRACTION * last)
        settled = ca.logic_and(ca.logic_and(shrinks, sc <= CHORD_FINISH * tol), again > 1.5)
        chords = ca.Function("sc_chord_work", ins,
                             [ca.if_else(shrinks, xc, x), settled, kind(1.0), kind(1.0), r,
                              ca.if_else(shrinks, sc, last), 2 * shrinks])
        skip = ca.Function("sc_newton_skip", ins, [x, done, alive, kind(0.0), r, last, again])
        choice = ca.Function.conditional("sc_newton_choice", [skip, work, chords], skip)

        def iterate(run, x_now, mp, lj, tol_j, ok, converged, state, last_one):
            factor, step_size, again = state
            # An increment's last step is Newton's: chords that have not settled by then
            # leave an error Newton's converges from, as Newton's own steps would have.
            branch = run if last_one else run * (1 + (again > 0.5))
            x_now, converged, ok, used, factor, step_size, again = choice(
                branch, x_now, mp, lj, tol_j, ok, converged, factor, step_size, again)
            return x_now, converged, ok, used, (factor, step_size, again)

        state0 = (ca.MX(ca.DM(r.sparsity(), 0.0)), ca.MX(1.0), ca.MX(0.0))
    if carried:
        # A carried factor starts the first increment as a first chord (1) after a step of
        # CHORD_START / CHORD_CONTRACTION: that chord is taken where it is at most
        # CHORD_START, as a chord after a Newton step of at most CHORD_START would be.
        carried_factor = ca.MX.sym("carried_factor", chord.sparsity_in(3))
        carried_flag = ca.MX.sym("carried")
        carried_state = (carried_factor, ca.MX(CHORD_START / CHORD_CONTRACTION),
                         carried_flag > 0.5)
    qb, p = ca.SX.sym("qb", nq), ca.SX.sym("p", npar)  # the frames are SX, whatever the step
    fb = frames(qb, p)
    fa = ca.SX.sym("fa", fb.shape)
    motion = ca.Function("sc_frame_motion", [fa, qb, p], [frame_motion(fa, fb, length(p)), fb],
                         ["frames_a", "q_b", "p"], ["motion", "frames_b"])

    mx, mp = ca.MX.sym("x0", nx), ca.MX.sym("p", npar)
    l0, l1, warm = ca.MX.sym("loads0", nl), ca.MX.sym("loads1", nl), ca.MX.sym("warm")
    moved = ca.MX.sym("shift", nx) if shift else None
    x_start = mx if moved is None else mx + moved
    f_start = frames(mx[:nq], mp)

    def increments(count, many, ok, check):
        """``many`` equal increments from ``x_start`` (none where ``ok`` is 0 already):
        ``(x, ok, count, worst)``."""
        x_now, x_before, worst, f_now = x_start, x_start, ca.MX(0.0), f_start
        for j in range(1, many + 1):
            lj = l0 + (j / many) * (l1 - l0)
            start = x_now
            if j == 2:
                x_now = x_now + warm * (x_now - x_before)
            elif j > 2:
                x_now = 2 * x_now - x_before
            x_before = start
            tol_j = STEP_TOL if j == many else LOOSE_STEP_TOL
            # each increment starts with Newton, the first with a carried factor's chord
            converged, state = ca.MX(0.0), carried_state if carried and j == 1 else state0
            for i in range(iterations):
                run = ca.logic_and(ok, ca.logic_not(converged))
                x_now, converged, ok, used, state = iterate(run, x_now, mp, lj, tol_j, ok,
                                                            converged, state,
                                                            i == iterations - 1)
                count = count + used
            moved_j, f_now = check(ok, f_now, x_now[:nq])
            worst = ca.fmax(worst, moved_j)
            ok = ca.logic_and(ok, ca.logic_and(converged, moved_j <= MAX_STEP_MOTION))
        return x_now, ok, count, worst

    if not first or substeps <= first:
        x_now, ok, count, worst = increments(ca.MX(0.0), substeps, ca.MX(1.0),
                                             lambda ok, f, q: motion(f, q, mp))
    else:
        # ``first`` increments first; the ``substeps`` ones run only where those fail (ok 0
        # skips their steps, and their motion checks).
        still = ca.Function("sc_frame_motion_skip", [fa, qb, p], [ca.SX(0.0), fa],
                            ["frames_a", "q_b", "p"], ["motion", "frames_b"])
        motion_if = ca.Function.if_else("sc_frame_motion_if", motion, still)

        def check(ok, f, q):
            return motion_if(ok, f, q, mp)

        x_few, few, count, worst_few = increments(ca.MX(0.0), first, ca.MX(1.0), check)
        x_now, ok, count, worst = increments(count, substeps, ca.logic_not(few), check)
        x_now = ca.if_else(few, x_few, x_now)
        worst = ca.if_else(few, worst_few, worst)
        ok = ca.logic_or(few, ok)
    ins, outs = [mx, mp, l0, l1, warm], [x_now, ok, count, worst]
    in_names, out_names = ["x0", "p", "loads0", "loads1", "warm"], ["x", "ok", "iterations",
                                                                   "motion"]
    if answer is not None:
        scale = ca.MX.sym("scale")
        ins, in_names = ins + [scale], in_names + ["scale"]
        outs += answer(x_now[:nq], mp, l1, scale)
        out_names += answer.name_out()
    if moved is not None:
        ins, in_names = ins + [moved], in_names + ["shift"]
    if carried:
        ins = ins + [carried_factor, carried_flag]
        in_names = in_names + ["carried_factor", "carried"]
    return ca.Function(f"sc_newton_path_{substeps}x{iterations}", ins, outs, in_names,
                       out_names)


class NewtonSolver:
    """The Newton fast path of one compiled problem (see the module docstring).

    Parameters
    ----------
    step : casadi.Function
        :func:`newton_step` or :func:`kkt_step`.
    nq : int
        Joint coordinates (the first ``nq`` entries of the state; the rest are multipliers).
    frames, length : casadi.Function
        ``(q, p) -> frames`` (3 x n) and ``p -> length``, for the motion check.
    answer : casadi.Function, optional
        ``(q, p, loads, scale) -> measures`` of an answer, evaluated by the kernels at theirs
        (:func:`newton_path`): :meth:`path` returns them, so a solve Newton answers needs
        no other evaluation. Only where the step and the answer together are at most
        ``COMPILE_MAX_INSTRUCTIONS`` SX instructions (their C is generated into each
        kernel), or where the answer adds at most ``SHARED_ANSWER_FRACTION`` of the step's
        instructions (both calls of one function that evaluates the Hessian once:
        :meth:`~sc_casadi.solve.nested.EquilibriumProblem.step_and_answer`); another
        structure keeps the answer apart (:meth:`path` then returns no measures), so each
        piece still compiles.

    chord : casadi.Function, optional
        The formulation's chord step (:func:`chord_step`), taken by every kernel after a
        Newton step of at most ``CHORD_START`` (:func:`newton_path`'s ``chord``).

    A step above ``HEAVY_STEP_INSTRUCTIONS`` of a spatial structure (its frames SE(3)
    poses) gets a path kernel that walks the span in ``FIRST_INCREMENTS`` increments first
    (:func:`newton_path`'s ``first``).
    """

    def __init__(self, step, nq, frames, length, answer=None, chord=None):
        self.nq, self.nx = nq, step.nnz_in(0)
        own = code_instructions(step)
        if answer is not None:
            both = code_instructions(step, answer)
            if both > COMPILE_MAX_INSTRUCTIONS and both - own > SHARED_ANSWER_FRACTION * own:
                answer = None
        self.measures = answer is not None  # whether path() returns the answer's measures
        self.first = first_increments(step, frames)
        self._parts = (step, nq, frames, length, answer, chord)
        self.kernel = self._kernel(SUBSTEPS, ITERATIONS)
        self._fixed = None

    @functools.cached_property
    def _merged(self):
        """``(step, answer, size)`` with their common subexpressions merged, made once for
        every kernel of this solver (the path kernel's and the one-increment one's); the
        size for the compiler is the step's and the answer's, each generated once."""
        step, _, _, _, answer, chord = self._parts
        fast = with_common_subexpressions(step)
        measures = None if answer is None else with_common_subexpressions(answer)
        chord = None if chord is None else with_common_subexpressions(chord)
        return fast, measures, chord, code_instructions(fast, measures, chord)

    def _kernel(self, substeps, iterations):
        step, nq, frames, length, answer, chord = self._parts
        first = self.first

        def optimise():  # the path of the step with its common subexpressions merged
            fast, measures, fast_chord, size = self._merged
            return (newton_path(fast, nq, frames, length, substeps, iterations, measures,
                                first=first, chord=fast_chord), size)

        return Kernel(newton_path(step, nq, frames, length, substeps, iterations, answer,
                                  first=first, chord=chord), optimise=optimise)

    def path(self, q0, p, loads0, loads1, nu0=None, warm=False, scale=1.0):
        """Newton along the loads from ``loads0`` (at ``q0``) to ``loads1``:
        ``(q, nu, ok, iterations, measures)``, ``nu`` the multipliers (empty without
        constraints; q and nu arrays of their own, not views of the state), ``measures``
        the outputs of ``answer`` at ``q`` (flat arrays; empty where the kernels do not
        carry it, :attr:`measures`).

        At one load (``loads0 == loads1``: a guess, or the last answer, at the loads to
        solve) one increment of up to ``FIXED_ITERATIONS`` steps is tried first (the
        ``SUBSTEPS`` increments at one load would each take a step, and extrapolate); where
        it fails, the path kernel."""
        x0 = np.asarray(q0, dtype=float)
        if self.nx > self.nq:
            x0 = np.concatenate([x0, np.zeros(self.nx - self.nq) if nu0 is None else nu0])
        extra = (scale,) if self.measures else ()  # the answer's input, where it is carried
        used = 0
        # Equal bytes (the callers pass one array, or two made by one expression): a -0.0
        # against a 0.0 only takes the path kernel, with the same answer.
        if loads0 is loads1 or np.asarray(loads0).tobytes() == np.asarray(loads1).tobytes():
            if self._fixed is None:
                self._fixed = self._kernel(1, FIXED_ITERATIONS)
            x, ok, count, _, *measures = self._fixed(x0, p, loads0, loads1, 0.0, *extra)
            if ok[0] > 0.5 and all_finite(x):
                return x[:self.nq].copy(), x[self.nq:].copy(), True, int(count[0]), measures
            used = int(count[0])
        x, ok, count, _, *measures = self.kernel(x0, p, loads0, loads1, 1.0 if warm else 0.0,
                                                 *extra)
        ok = bool(ok[0] > 0.5) and all_finite(x)
        return x[:self.nq].copy(), x[self.nq:].copy(), ok, used + int(count[0]), measures
