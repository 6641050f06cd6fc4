r"""The nested formulation: frame poses as functions of ``q``, one IPOPT ``nlpsol`` per structure.

Equilibrium is a stationary point of the total potential (see :mod:`sc_casadi.model.loads`)

.. math::

    \nabla_q V(q; \lambda) = \nabla U(q) - J(q)^T f\,\lambda - \ldots = 0 ,

and a *stable* one is a local minimum, :math:`\nabla^2_q V \succ 0`. The problem is built
once per chain and load *structure* as an ``nlpsol`` with CasADi's exact gradient and
Hessian; geometry, stiffness and load values (scaled by the load factor :math:`\lambda`)
are parameters, so every load case reuses the same compiled solver. IPOPT works on the
coordinates scaled by their own stiffness, so a soft joint beside a stiff one converges as
tightly as the stiff one.

Before IPOPT, :meth:`EquilibriumProblem.minimise` and the load path try the compiled Newton
path (:mod:`~sc_casadi.solve.newton`: Cholesky-guarded, damped Newton on the same exact
gradient and Hessian); its answer counts only where it passes the same verification.
The verification and the result read the gradient, the Hessian, the yardsticks, the poses
and the energies of an answer from one evaluation, ``sc_answer`` (an :class:`Answer`); the
Newton kernel evaluates it at its own answer, so a solve from rest that Newton answers
calls C once (a structure whose step is heavy, a spatial flexure's, by
:meth:`EquilibriumProblem.step_and_answer`: one function holds the Hessian both read).

Examples
--------
>>> import numpy as np
>>> from sc_casadi import Chain, Flexure, Force, Point
>>> from sc_casadi.solve.nested import EquilibriumProblem
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)], points={"tip": Point("beam")})
>>> problem = EquilibriumProblem.of(chain, [Force("tip", (0.0, 1e-3))])
>>> q, status, iterations, ok, known = problem.minimise(chain.rest(), chain.parameters(),
...                                                     np.array([0.0, 1e-3]), 1.0)
>>> bool(ok), round(problem.model.evaluate(q, chain.parameters())[1]["tip"].y * 3e3, 6)
(True, 1.0)
"""

import math
from types import MappingProxyType
from typing import NamedTuple

import casadi as ca
import numpy as np

from ..cache import cached, cached_part
from ..model.loads import (
    check_loads,
    load_derivatives,
    load_structure,
    load_values,
)
from .interrupt import check as check_interrupt
from .interrupt import deferred
from .newton import (
    HEAVY_STEP_INSTRUCTIONS,
    NEWTON_STATUS,
    Kernel,
    NewtonSolver,
    chord_pays,
    chord_step,
    code_instructions,
    newton_affordable,
    newton_step,
    newton_step_outputs,
    split_calls,
)
from .pencil import RestPencil
from .verify import (
    EIGEN_TOL,
    GRADIENT_TOL,
    NON_FINITE,
    UNVERIFIABLE,
    Known,
    Verification,
    answer_key,
    coordinate_stiffness,
    definite,
    definite_pivot,
    objective_scale,
    on_box,
    stability,
    step_box,
    verdict,
)

__all__ = ["EquilibriumProblem", "CachedProblem", "Answer", "DEFAULT_IPOPT_OPTIONS",
           "solver_stats", "POLISH_STEPS", "PIVOTS_MAX_NQ", "METHODS",
           "INTERRUPTED_STATUSES"]

# How a solve may go: "auto" tries the compiled Newton path first (solve.newton) where the
# formulation has one, with IPOPT as the fallback; "ipopt" solves by IPOPT alone.
METHODS = ("auto", "ipopt")

# CasADi's IPOPT interface catches Ctrl-C (SIGINT) inside a solve and returns it as this
# or as an exception inside a callback (see interrupt_guard); either way the KeyboardInterrupt
# is raised again.
INTERRUPTED_STATUSES = ("User_Requested_Stop", "SOLVER_RET_USER_REQUESTED_STOP")

# Newton steps at most after an IPOPT answer that fails the gradient test (polish_answer).
POLISH_STEPS = 4
# Up to this many coordinates sc_answer decides definiteness itself (a symbolic Cholesky
# factor, about n^3 / 3 operations: 1,600 at 16, where the rest of a typical answer is some
# thousands); above, numpy's factorisation does, the same test.
PIVOTS_MAX_NQ = 16


class Answer(NamedTuple):
    """What one evaluation of ``sc_answer`` gives of a configuration: the gradient, the
    symmetric tangent stiffness ``K``, each coordinate's yardstick ``d``, ``pair`` the stack
    ``[D^-1/2 K D^-1/2, K]`` (one eigvalsh call takes both), frame and point poses (3 x n),
    the energies, ``max |g|``, ``max |g_i| / d_i``, whether all of it is finite and whether
    ``D^-1/2 K D^-1/2 - EIGEN_TOL I`` is positive definite (its Cholesky factor; None above
    ``PIVOTS_MAX_NQ`` coordinates, where numpy's factorisation decides)."""

    gradient: np.ndarray
    stiffness: np.ndarray
    yardsticks: np.ndarray
    pair: np.ndarray
    frames: np.ndarray
    points: np.ndarray
    energy: float
    elastic_energy: float
    gradient_norm: float
    relative: float
    finite: bool
    definite: bool | None


DEFAULT_IPOPT_OPTIONS = MappingProxyType({
    "tol": 1e-12,
    "acceptable_tol": 1e-9,
    "max_iter": 200,
    "print_level": 0,
    "sb": "yes",
})
# The cache key part of the default options.
DEFAULT_SETTINGS = tuple(sorted(DEFAULT_IPOPT_OPTIONS.items()))


def solver_stats(solver):
    """``solver.stats()`` after a solve, raising KeyboardInterrupt where IPOPT reports that
    the user stopped it (IPOPT's status) or pressed Ctrl-C during the solve
    (:mod:`~sc_casadi.solve.interrupt`)."""
    check_interrupt()
    stats = solver.stats()
    if (stats.get("return_status") in INTERRUPTED_STATUSES
            or stats.get("unified_return_status") in INTERRUPTED_STATUSES):
        raise KeyboardInterrupt
    return stats


class CachedProblem:
    """Built once per chain structure, load structure and solver options (``of``), kept in
    the one cache (:func:`sc_casadi.clear_caches`) under the formulation's ``name``."""

    name = "problem"
    # Poses as variables (the sparse formulation): analyses on top then avoid building dense
    # symbolic graphs in q (a long chain's nested Hessian, every frame's stacked Jacobian).
    sparse = False

    @classmethod
    def of(cls, chain, loads, options=None):
        """The cached problem for this chain structure, load structure and options."""
        # The common call's key part is made once; the options dict only for a build.
        settings = (tuple(sorted({**DEFAULT_IPOPT_OPTIONS, **options}.items())) if options
                    else DEFAULT_SETTINGS)
        key = (chain.structure(), load_structure(loads), settings)
        return cached(cls.name, key, lambda: cls(chain, loads, dict(settings)))

    def reactions(self, q, p, lv, scale, known=None):
        """Constraint forces at ``q`` (none without constraints)."""
        return {}

    # The Newton fast path (solve.newton), or None where the formulation has none.
    newton = None
    # The chord step beside the increment (solve.newton.chord_step), or None where it does
    # not pay or the formulation's step has no factor to reuse (the KKT step's).
    chord = None
    # Closing an open loop before the first load step (the constrained problem's method).
    assemble = None
    # The increment and the compiled verdict as calls of one function built from the
    # formulation's own expressions (EquilibriumProblem.step_and_verdict), or None where
    # the formulation has none: solve.batch then merges the two Functions' calls.
    step_and_verdict = None
    step_and_verdict_factor = None

    def newton_path(self, q0, p, lv0, lv1, scale, warm=False, known=None):
        """Newton from ``q0`` (at loads ``lv0``) to the loads ``lv1``: ``(q, ok,
        iterations, known)``; ``ok`` False (and ``q0`` back) where there is no Newton
        path."""
        return np.asarray(q0, dtype=float), False, 0, None

    def configuration(self, q, p, lv, scale, known=None):
        """``(frames, points, V, U)`` at ``q``: world poses by name (read-only mappings),
        total and elastic energy."""
        frames, points, _ = self.model.evaluate(q, p)
        energy, elastic = (float(x) for x in self.potential(q, p, lv))
        return MappingProxyType(frames), MappingProxyType(points), energy, elastic


class EquilibriumProblem(CachedProblem):
    """The compiled equilibrium problem of one chain structure under one load structure.

    Built once and cached by :meth:`of`; every chain of the same structure (same element
    kinds, sizes and names) and every load list of the same kinds and attachments reuse it.

    Attributes
    ----------
    potential, gradient, hessian : casadi.Function
        ``(q, p, loads) -> V``, ``-> grad``, ``-> K``: total potential, its gradient and
        the tangent stiffness (Hessian). ``p`` is :meth:`Chain.parameters`, ``loads`` the
        stacked load values (already multiplied by the load factor).
    stiffness : casadi.Function
        ``(q, p, loads) -> (K, K_elastic, K_load)``, the tangent stiffness split into its
        elastic part and the part linear in the loads.
    solver : casadi.Function
        The IPOPT ``nlpsol`` minimising ``V / scale`` over ``q``.
    """

    name = "problem.nested"
    polish = True  # Newton steps after IPOPT (not for the constrained problem: see there)

    def __init__(self, chain, loads, ipopt_options):
        check_loads(loads, chain)
        self.model = model = chain.model()
        nl = load_values(loads).size
        q, p = model.q, model.p
        lv = ca.SX.sym("loads", nl)
        scale = ca.SX.sym("scale")
        # ca.hessian gives the gradient with the Hessian: one pass per part.
        k_el, g_el = ca.hessian(model.energy, q)
        if nl:
            work, k_load, gw = load_derivatives(loads, model, lv)
        else:
            work, k_load, gw = 0, ca.SX(chain.nq, chain.nq), ca.SX(chain.nq, 1)
        v = model.energy + work
        grad, k = g_el + gw, k_el + k_load
        # Each coordinate's own stiffness d_i (coordinate_stiffness): its elastic stiffness
        # K_el[i, i], or for a free or soft coordinate the load it carries. The yardstick of
        # the checks, and the variable scaling of the solver, x_i = q_i sqrt(d_i / s), which
        # gives the Hessian a unit diagonal so a soft joint beside a stiff one converges as
        # tightly as the stiff one.
        d = self.yardstick(ca.diag(k_el), ca.sqrt(gw ** 2 + ca.diag(k_load) ** 2), scale)
        w = ca.sqrt(d / scale)
        # The Functions of the formulation protocol are made on first use (properties
        # below): a solve that Newton answers needs none of them.
        self._exprs = {"v": v, "u": model.energy, "grad": grad, "k": k, "k_el": k_el,
                       "k_load": k_load, "w": w, "d": d, "lv": lv, "scale": scale}
        # The weights enter as parameters, taken at the start point: a spring's stiffness
        # varies with q, and the NLP must be a function of x alone.
        x, wp = ca.SX.sym("x", chain.nq), ca.SX.sym("w", chain.nq)
        self._x_to_q = x / wp
        v_x = ca.substitute(v, q, self._x_to_q)
        self._nlp = {"x": x, "p": ca.vertcat(p, lv, scale, wp), "f": v_x / scale}
        self._v, self._lv = v, lv
        self._ipopt_options = ipopt_options
        self._solver = None
        self.nq = chain.nq
        frames, points, _ = model.kinematics(q, p)
        self._frame_index = {n: i for i, n in enumerate(model.frame_names)}
        self._point_index = {n: i for i, n in enumerate(model.point_names)}
        # What the verification and the result need at an answer, in one evaluation: the
        # stiffness symmetric, beside it scaled by the yardsticks, D^-1/2 K D^-1/2 (its
        # eigenvalues are the fraction of each coordinate's stiffness left; one eigvalsh
        # call takes both).
        ksym = 0.5 * (k + k.T)
        s = 1.0 / ca.sqrt(d)
        pair = ca.horzcat(ksym * ca.mtimes(s, s.T), ksym)
        # |x| < inf is 0 for an infinite or NaN entry (max and min skip NaN).
        finite = ca.mmin(ca.vertcat(ca.vec(ca.fabs(ca.vertcat(grad, d)) < math.inf),
                                    ca.vec(ca.fabs(k) < math.inf), 1.0))
        gmax = ca.mmax(ca.fabs(grad)) if chain.nq else ca.SX(0.0)
        rel = ca.mmax(ca.fabs(grad) / d) if chain.nq else ca.SX(0.0)
        # Stable, and not neutral, exactly where D^-1/2 K D^-1/2 - EIGEN_TOL I is positive
        # definite: its Cholesky factor's diagonal all positive (a NaN compares false), so
        # most answers are decided without an eigen-decomposition. Above PIVOTS_MAX_NQ
        # coordinates the symbolic factor (n^3 / 3 operations) would outgrow the rest:
        # -1 then leaves the same test to numpy (verify.definite).
        # The compiled verdict of the batch path and the export (answer_verdict) decides it
        # by the same factor for every size, with the same relative gradient.
        self._verdict_exprs = (rel, pair[:, :chain.nq])
        if 0 < chain.nq <= PIVOTS_MAX_NQ:
            positive = definite_pivot(pair[:, :chain.nq])[0]
        else:
            positive = ca.SX(1.0 if not chain.nq else -1.0)
        self._answer_outputs = [ca.densify(x) for x in (grad, pair, d, frames, points,
                                                         ca.vertcat(v, model.energy, gmax,
                                                                    rel, finite, positive))]
        self._answer_function = ca.Function(
            "sc_answer", [q, p, lv, scale], self._answer_outputs,
            ["q", "p", "loads", "scale"],
            ["grad", "K_scaled_K", "d", "frames", "points", "measures"])
        self._answer, self._newton = None, False

    def _function(self, name, outs, out_names, scaled=False):
        e, model = self._exprs, self.model
        ins, names = [model.q, model.p, e["lv"]], ["q", "p", "loads"]
        if scaled:
            ins, names = ins + [e["scale"]], names + ["scale"]
        return ca.Function(name, ins, outs, names, out_names)

    @cached_part
    def potential(self):
        return self._function("potential", [self._exprs["v"], self._exprs["u"]], ["V", "U"])

    @cached_part
    def gradient(self):
        return self._function("gradient", [self._exprs["grad"]], ["grad"])

    @cached_part
    def hessian(self):
        e = self._exprs
        return self._function("hessian", [e["k"]], ["K"])

    @cached_part
    def stiffness(self):
        e = self._exprs
        return self._function("stiffness", [e["k"], e["k_el"], e["k_load"]],
                              ["K", "K_elastic", "K_load"])

    @cached_part
    def weights(self):
        e = self._exprs
        return self._function("coordinate_weights", [e["w"], e["d"], ca.diag(e["k_el"])],
                              ["w", "d", "K_el"], scaled=True)

    @property
    def newton(self):
        """The Newton fast path (:class:`~sc_casadi.solve.newton.NewtonSolver`), built on
        first use; None for a chain without coordinates, or with more than
        ``NEWTON_MAX_NQ`` and a step too light to carry its symbolic factorisation
        (:func:`~sc_casadi.solve.newton.newton_affordable`)."""
        if self._newton is False:
            self._newton = self._build_newton()
        return self._newton

    # -- the formulation's compiled pair: its increment and its answer -------------------
    @cached_part
    def increment(self):
        """The formulation's one Newton step, ``sc_newton_step: (x, p, loads) -> (x_next,
        step, pivot)`` (:func:`~sc_casadi.solve.newton.newton_step`: Cholesky-guarded,
        damped), from which every compiled path is strung (:func:`~sc_casadi.solve.newton.\
newton_path`: the single solve's kernels, the batch path's ``map``, the C export)."""
        model, e = self.model, self._exprs  # v's Hessian and gradient, built once
        return newton_step(model.q, model.p, self._lv, self._v, e["k"], e["grad"])

    @cached_part
    def answer_verdict(self):
        """``sc_verdict: (q, p, loads, scale) -> (relative, pivot)``: the part of the answer
        (``sc_answer``) a compiled verdict reads, the relative gradient against the one
        yardstick and the definiteness pivot (:func:`~sc_casadi.solve.verify.definite_pivot`),
        for every size (:func:`~sc_casadi.solve.verify.accepted` decides on them)."""
        model, e = self.model, self._exprs
        return ca.Function("sc_verdict", [model.q, model.p, e["lv"], e["scale"]],
                           self._verdict_outputs(False), ["q", "p", "loads", "scale"],
                           ["relative", "pivot"])

    @cached_part
    def verdict_factor(self):
        r"""``sc_verdict_factor: (q, p, loads, scale) -> (relative, pivot, factor)``:
        :attr:`answer_verdict`'s outputs (the same expressions, the same numbers) and the
        factor its definiteness test took, turned into a factor of the stiffness: with
        :math:`\tilde R^T \tilde R = D^{-1/2} K D^{-1/2} - \epsilon I` (the test's
        :math:`R_-`, :func:`~sc_casadi.solve.verify.definite_pivot`),

        .. math::

            R = \tilde R\, D^{1/2}, \qquad R^T R = K - \epsilon D

        (:math:`\epsilon` = ``EIGEN_TOL``: a factor of :math:`K` to one part in
        :math:`10^9` of each coordinate's stiffness), upper triangular as
        :func:`~sc_casadi.solve.newton.chord_step` takes it, from the Hessian the verdict
        evaluates anyway (no other). A sweep's next case starts with chord steps on it
        (:mod:`~sc_casadi.solve.batch`). Only where the formulation has a :attr:`chord`;
        None elsewhere."""
        if self.chord is None:
            return None
        model, e = self.model, self._exprs
        return ca.Function("sc_verdict_factor", [model.q, model.p, e["lv"], e["scale"]],
                           self._verdict_outputs(True), ["q", "p", "loads", "scale"],
                           ["relative", "pivot", "factor"])

    def _verdict_outputs(self, factor):
        """``[relative, pivot]`` (with ``factor``: and the factor of the stiffness,
        :attr:`verdict_factor`) as expressions of the problem's own Hessian."""
        rel, scaled = self._verdict_exprs
        _, pivot, minus = definite_pivot(scaled, factor=True)
        if not factor:
            return [rel, pivot]
        root = ca.sqrt(self._exprs["d"])
        return [rel, pivot, ca.project(minus * ca.repmat(root.T, self.nq, 1),
                                       ca.Sparsity.upper(self.nq))]

    @cached_part
    def step_and_verdict(self):
        """``(step, verdict)``: :attr:`increment` and :attr:`answer_verdict` as calls (never
        inlined, :func:`~sc_casadi.solve.newton.called`) of one SX function
        ``sc_step_verdict: (x, p, loads, scale) -> (x_next, step, pivot, factor,
        verdict_relative, verdict_pivot)`` built, as :attr:`step_and_answer` is, from the
        very expressions of both, their common subexpressions merged (``casadi.cse``): the
        exact Hessian once. What a compiled sweep kernel of a large step calls
        (solve.batch); the same values as the two apart, bit for bit: 124,972 instructions
        for the spatial n = 4 cantilever's, against 282,313 apart. (Built from the two
        Functions' calls instead, the merge kept part of the Hessian twice.)"""
        return self._merged_step(False)

    @cached_part
    def step_and_verdict_factor(self):
        """:attr:`step_and_verdict` with :attr:`verdict_factor` for the verdict (a third
        output, ``verdict_factor``): a carrying sweep's."""
        return self._merged_step(True)

    def _merged_step(self, factor):
        model, e = self.model, self._exprs
        q, p, lv, scale = model.q, model.p, e["lv"], e["scale"]
        ver = self.verdict_factor if factor else self.answer_verdict
        inc = self.increment
        outs = ca.cse(newton_step_outputs(q, e["k"], e["grad"]) + self._verdict_outputs(factor))
        both = ca.Function("sc_step_verdict", [q, p, lv, scale], outs,
                           ["x", "p", "loads", "scale"],
                           [*inc.name_out(), *(f"verdict_{n}" for n in ver.name_out())])
        return split_calls(both, inc, ver)

    @cached_part
    def step_and_answer(self):
        """``(step, answer)``: :attr:`increment` and ``sc_answer`` as calls (never inlined,
        :func:`~sc_casadi.solve.newton.called`) of one SX function ``sc_step_answer: (q, p,
        loads, scale) -> (x_next, step, pivot, grad, K_scaled_K, d, frames, points,
        measures)`` built from the very expressions of both, so it evaluates the exact
        Hessian they share once. The same values as the two apart, bit for bit; a step
        evaluates the answer's few other instructions too, unread (some 2,400 beside the
        spatial n = 4 cantilever's 141,000). Where the increment is above
        ``HEAVY_STEP_INSTRUCTIONS`` (its Hessian is most of either), the Newton path carries
        the answer this way: its C holds the Hessian once and a solve calls it once more at
        its answer, where apart the answer was a second library of the same size (and its
        code cold after the path's)."""
        model, e = self.model, self._exprs
        q, p, lv, scale = model.q, model.p, e["lv"], e["scale"]
        both = ca.Function("sc_step_answer", [q, p, lv, scale],
                           newton_step_outputs(q, e["k"], e["grad"]) + self._answer_outputs,
                           ["q", "p", "loads", "scale"],
                           [*self.increment.name_out(), *self._answer_function.name_out()])
        return split_calls(both, self.increment, self._answer_function)

    @cached_part
    def chord(self):
        """The formulation's chord step (:func:`~sc_casadi.solve.newton.chord_step`: the
        increment's factor with a new gradient), where it pays beside :attr:`increment`
        (:func:`~sc_casadi.solve.newton.chord_pays`: an exact Hessian through a spatial
        flexure's Magnus steps); None elsewhere. Every path kernel strung from the
        increment takes it (:func:`~sc_casadi.solve.newton.newton_path`'s ``chord``)."""
        step = self.increment
        if step is None or "factor" not in step.name_out():  # a KKT step: no factor
            return None
        model, e = self.model, self._exprs
        chord = chord_step(model.q, model.p, self._lv, e["grad"])
        return chord if chord_pays(code_instructions(step), code_instructions(chord)) else None

    def _build_newton(self):
        if not newton_affordable(self.nq, lambda: self.increment):
            return None
        if self.increment.n_instructions() > HEAVY_STEP_INSTRUCTIONS:
            return NewtonSolver(*self.step_and_answer[:1], self.nq, *self.motion_functions(),
                                self.step_and_answer[1], chord=self.chord)
        return NewtonSolver(self.increment, self.nq, *self.motion_functions(),
                            self._answer_function, chord=self.chord)

    def motion_functions(self):
        """``(q, p) -> frames`` and ``p -> length``, the motion check's pieces."""
        model = self.model
        frames = ca.Function("sc_frames", [model.q, model.p],
                             [model.kinematics(model.q, model.p)[0]])
        return frames, ca.Function("sc_length", [model.p], [model.length])

    def newton_path(self, q0, p, lv0, lv1, scale, warm=False, known=None):
        """Newton from ``q0`` (at loads ``lv0``) to the loads ``lv1``
        (:meth:`NewtonSolver.path <sc_casadi.solve.newton.NewtonSolver.path>`):
        ``(q, ok, iterations, known)``, ``ok`` only where the kernel trusts its answer, took
        no more iterations than the options' ``max_iter`` (the limit of every solve,
        IPOPT's or Newton's), *and* the one verification passes it as a stable
        equilibrium; ``known`` (:class:`~sc_casadi.solve.verify.Known`) what the solve
        learned of its answer (its evaluation, checks and multipliers), None where it
        failed. ``known``, of ``q0``: its multipliers start the KKT steps."""
        newton = self.newton
        if newton is None:
            return np.asarray(q0, dtype=float), False, 0, None
        nu0 = known.nu if known is not None and known.of_q(q0) else None
        q, nu, ok, its, measures = newton.path(q0, p, lv0, lv1, nu0=nu0, warm=warm,
                                               scale=scale)
        # The iteration limit of the options (IPOPT's max_iter) bounds every solve's.
        ok = ok and its <= self._ipopt_options.get("max_iter", math.inf)
        if not ok:
            return q, False, its, None
        # The kernel's sc_answer (a large structure evaluates it apart).
        a = self.shaped(measures) if measures else self.answer(q, p, lv1, scale)
        nu = nu if nu.size else None
        # Definiteness from the answer's pivots; the result's eigenvalues when asked.
        check = self._verify_answer(q, p, lv1, scale, a, nu)
        ok = check.stable and verdict(check, None, q).converged
        return q, ok, its, Known(answer_key(q, p, lv1, scale), a, check, nu)

    def _verify_answer(self, q, p, lv, scale, a, nu):
        """:meth:`verify` (without eigenvalues) of the Newton path's answer ``q``, whose
        :class:`Answer` is ``a`` and multipliers ``nu``."""
        return self._verify(q, p, lv, scale, False, a)

    def answer(self, q, p, lv, scale, known=None):
        """The :class:`Answer` at ``q``: ``known``'s where it is of these arguments, else one
        evaluation of ``sc_answer``."""
        if known is not None and known.answer is not None and known.about(
                answer_key(q, p, lv, scale)):
            return known.answer
        if self._answer is None:
            self._answer = Kernel(self._answer_function)
        return self.shaped(self._answer(q, p, lv, scale))

    def shaped(self, measures):
        """``sc_answer``'s flat outputs ``measures`` as an :class:`Answer`."""
        n = self.nq
        g, pair, d, fr, pt, m = measures
        v, u, gmax, rel, finite, positive = m.tolist()
        # Column-major (n, 2n) -> (2, n, n) gives each block transposed: K is symmetric
        # bit for bit, its scaled form to rounding (eigvalsh and Cholesky read one triangle).
        kk = pair.reshape(2, n, n)
        rows = self.model.pose_rows  # 3 (x, y, angle), or 12 for an SE(3) pose
        return Answer(g, kk[1], d, kk, fr.reshape(rows, -1, order="F"),
                      pt.reshape(rows, -1, order="F"), v, u, gmax, rel, finite > 0.5,
                      None if positive < 0.0 else positive > 0.5)

    def configuration(self, q, p, lv, scale, known=None):
        """``(frames, points, V, U)`` at ``q`` (from :meth:`answer`)."""
        a = self.answer(q, p, lv, scale, known)
        poses = self.model.pose_map
        return (poses(self._frame_index, a.frames), poses(self._point_index, a.points),
                a.energy, a.elastic_energy)

    def yardstick(self, diag, load, scale):
        """Each coordinate's yardstick ``d_i`` (symbolic) from its elastic diagonal, the
        load's measure on it and the chain's scale: :func:`coordinate_stiffness`."""
        return coordinate_stiffness(diag, load)

    @property
    def solver(self):
        """The IPOPT ``nlpsol``, built on first use (stiffness and buckling never need it);
        a heavy one from the problem's frozen Functions (:meth:`frozen_nlp`)."""
        if self._solver is None:
            opts = {"ipopt." + k: val for k, val in self._ipopt_options.items()}
            opts.update({"print_time": False, "error_on_fail": False})
            nlp, derivatives = self.frozen_nlp()
            self._solver = ca.nlpsol("equilibrium", "ipopt", nlp, {**opts, **derivatives})
        return self._solver

    def frozen_nlp(self):
        r"""``(nlp, options)`` of the IPOPT ``nlpsol``: the NLP in :math:`x = q \odot w`
        (``w`` the weights, a parameter) and the derivatives IPOPT is given.

        Where the Hessian of the potential is heavy (above ``HEAVY_STEP_INSTRUCTIONS``: an
        exact Hessian through a spatial flexure's Magnus steps) and there are no
        constraints, the NLP and its derivatives call the problem's frozen Functions
        (:attr:`potential`, :attr:`gradient`, :attr:`hessian`, built once per structure),

        .. math::

            f = V(x / w) / s, \quad \nabla f = \nabla V / (w s), \quad
            \nabla^2 f = \mathrm{diag}(w)^{-1} K \mathrm{diag}(w)^{-1} / s,

        where ``nlpsol`` would differentiate the potential twice itself: for the two-strip
        chain's refined model (45 coordinates, 8.7 M instructions of Hessian) 22 s of
        construction against 0.7 s (and 3 s for :attr:`hessian`, once per structure);
        its answers the same to rounding. A lighter structure keeps ``nlpsol``'s own
        derivatives (the answers as they were, bit for bit)."""
        if "g" in self._nlp or self.hessian.n_instructions() <= HEAVY_STEP_INSTRUCTIONS:
            return self._nlp, {}
        nq, npar, nl = self.nq, self.model.p.numel(), self._lv.numel()
        x, par = ca.MX.sym("x", nq), ca.MX.sym("p", self._nlp["p"].numel())
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", 0)
        p, lv, scale = par[:npar], par[npar:npar + nl], par[npar + nl]
        inv = 1.0 / par[npar + nl + 1:npar + nl + 1 + nq]
        q = x * inv
        f = self.potential(q, p, lv)[0] / scale
        k = self.hessian(q, p, lv) * ca.mtimes(inv, inv.T) / scale
        return {"x": x, "p": par, "f": f}, {
            "grad_f": ca.Function("nlp_grad_f", [x, par], [f, self.gradient(q, p, lv) * inv
                                                         / scale]),
            "jac_g": ca.Function("nlp_jac_g", [x, par], [ca.MX(0, 1), ca.MX(0, nq)]),
            "hess_lag": ca.Function("nlp_hess_l", [x, par, lam_f, lam_g],
                                    [ca.triu(lam_f * k)])}

    # -- one solve ----------------------------------------------------------------------
    def minimise(self, q0, p, lv, scale, method="auto", known=None):
        """One solve from ``q0``: ``(q, status, iterations, success, known)``, ``known``
        (:class:`~sc_casadi.solve.verify.Known`) what the solve learned of ``q``.

        With ``method="auto"`` the compiled Newton path first (:meth:`newton_path`, the
        status then ``"Newton_Succeeded"``), IPOPT where Newton does not converge to a
        stable point within ``MAX_STEP_MOTION`` of ``q0``; ``"ipopt"``: IPOPT alone.
        ``known``: of ``q0`` (its multipliers start Newton's KKT steps).
        """
        q0 = np.asarray(q0, dtype=float)
        if method == "auto":
            q, ok, its, learned = self.newton_path(q0, p, lv, lv, scale, known=known)
            if ok:
                return q, NEWTON_STATUS, its, True, learned
        _, d, k_el = (np.array(a).ravel() for a in self.weights(q0, p, lv, scale))
        scale = objective_scale(scale, d, k_el)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            w = np.sqrt(d / scale)
            lo, hi = step_box(q0, d, k_el)
        if not (np.all(np.isfinite(w)) and np.all(w > 0) and not np.any(np.isnan(lo * w))
                and not np.any(np.isnan(hi * w)) and np.all(np.isfinite(q0 * w))):
            return q0, NON_FINITE, 0, False, None  # IPOPT would assert on NaN bounds
        with deferred():
            sol = self.solver(x0=q0 * w,
                              p=np.concatenate([p, lv, [scale], w, self._extra(p)]),
                              lbx=lo * w, ubx=hi * w, **self._bounds())
        stats = solver_stats(self.solver)
        q = np.array(sol["x"]).ravel() / w
        ok = (bool(stats.get("success", False)) and bool(np.all(np.isfinite(q)))
              and not on_box(q, lo, hi))
        # Only a coordinate the loads dominate (d above its elastic stiffness) can be left
        # short of balance by IPOPT's tolerance: elastic ones are scaled to a unit diagonal.
        if ok and self.polish and np.any(d > k_el):
            q = self.polish_answer(q, p, lv, scale)
        learned = Known(answer_key(q, p, lv, scale), nu=self._multipliers_of(sol, scale, p))
        return (q, stats.get("return_status", "unknown"), int(stats.get("iter_count", 0)), ok,
                learned)

    def polish_answer(self, q, p, lv, scale):
        """Newton steps on the exact gradient after IPOPT, while the gradient test fails and
        each step shrinks it: IPOPT's tolerance is on the objective scaled by the stiffest
        joint, which leaves a coordinate a trillion times softer short of balance at its own
        yardstick (a free pin beside a stiff flexure). An answer that passes is untouched.
        The steps are the formulation's one increment (:attr:`increment`, guarded: none
        where it finds no positive definite factor); the measure, :meth:`relative_gradient`.
        """
        rel = self.relative_gradient(q, p, lv, scale)
        for _ in range(POLISH_STEPS):
            if not rel > GRADIENT_TOL:  # balanced, or not finite: nothing to polish
                break
            x, _, pivot, *_ = self._increment_kernel(q, p, lv)
            if not pivot[0] > -EIGEN_TOL:  # as the path's guard (newton.newton_path)
                break  # Newton would head for a saddle as readily: leave it to the path
            trial = self.relative_gradient(x, p, lv, scale)
            if not trial < rel:
                break
            q, rel = x, trial
        return q

    @cached_part
    def _increment_kernel(self):
        """:attr:`increment` evaluated through its buffers (:class:`Kernel`)."""
        return Kernel(self.increment)

    def _bounds(self):
        """Constraint bounds of the NLP (none here; see the constrained problem)."""
        return {}

    def _extra(self, p):
        """Further NLP parameters after the weights (none here)."""
        return np.zeros(0)

    def _multipliers_of(self, sol, scale, p):
        """The multipliers of IPOPT's solution ``sol`` (none here; see constrained)."""
        return None

    def projection(self, q, p, lv, scale, known=None):
        """``(K, Z)``: the tangent stiffness and a basis of the allowed motions (None: all)."""
        return self.answer(q, p, lv, scale, known).stiffness.copy(), None

    def rest_pencil(self, q, p, v, scale):
        """The pencil ``K_el(q) + lam K_load(q)`` about rest ``q`` for the load pattern ``v``
        (:class:`~sc_casadi.solve.pencil.RestPencil`), with the load rest does not carry."""
        n = self.nq
        g = np.array(self.gradient(q, p, v)).ravel()
        g0 = np.array(self.gradient(q, p, 0 * v)).ravel()
        _, kel, kl = self.stiffness(q, p, v)
        return RestPencil(np.array(kel, dtype=float).reshape(n, n),
                          np.array(kl, dtype=float).reshape(n, n), None, g - g0)

    def verify(self, q, p, lv, scale, eigenvalues=True, known=None):
        """The post-solve checks (:class:`Verification`), per coordinate.

        Without ``eigenvalues`` (the checks of each load step, and of a result) definiteness
        is decided by the Cholesky factor of the answer (:func:`~sc_casadi.solve.verify.\
definite_pivot`, or :func:`~sc_casadi.solve.verify.definite` above ``PIVOTS_MAX_NQ``
        coordinates), and the eigen-decomposition runs only to
        find the mode of a saddle; the eigenvalues of ``K`` are left to
        :meth:`Verification.spectrum <sc_casadi.solve.verify.Verification.spectrum>`.

        The gradient is measured as ``max |g_i| / d_i`` (rad: how far the coordinate is from
        balance at its own stiffness) and stability by the eigenvalues of
        ``D^-1/2 K D^-1/2`` (the fraction of each coordinate's elastic stiffness left), so a
        stiff joint cannot mask a soft one; the reported eigenvalues are those of ``K``.
        """
        if known is not None and known.about(answer_key(q, p, lv, scale)):
            if known.check is not None and not eigenvalues:
                return known.check  # the checks of this very answer (Newton's, the result's)
            if known.answer is not None:
                return self._verify(q, p, lv, scale, eigenvalues, known.answer)
        return self._verify(q, p, lv, scale, eigenvalues, self.answer(q, p, lv, scale))

    def _verify(self, q, p, lv, scale, eigenvalues, a):
        """The checks of :meth:`verify` from the :class:`Answer` ``a`` at ``q``."""
        if not a.finite:  # loads or dimensions beyond floating point: nothing to verify
            return UNVERIFIABLE
        gnorm, rel, kk = a.gradient_norm, a.relative, a.pair
        if not a.gradient.size:
            return Verification(gnorm, rel, True, False, np.zeros(0), None)
        # Without eigenvalues they are left to Verification.spectrum, of K.
        # (A copy: K is a view of the pair, which a result keeping it would keep whole.)
        later = None if eigenvalues else a.stiffness.copy()
        ks = kk[0]
        if later is not None and (a.definite if a.definite is not None
                                  else definite(ks, EIGEN_TOL)):
            return Verification(gnorm, rel, True, False, np.zeros(0), None, stiffness=later)
        try:
            if eigenvalues:  # of D^-1/2 K D^-1/2 and of K, in one call
                mu, w = np.linalg.eigvalsh(kk)
            else:
                mu, w = np.linalg.eigvalsh(ks), np.zeros(0)
            stable, neutral = stability(mu[0])
            # The eigenvectors only where there is an unstable mode to report.
            mode = None if stable else np.linalg.eigh(ks)[1][:, 0] / np.sqrt(a.yardsticks)
        except np.linalg.LinAlgError:  # entries near overflow: nothing can be verified
            return UNVERIFIABLE
        return Verification(gnorm, rel, stable, neutral, w, mode, float(mu[0]),
                            stiffness=later, scaled=mu)

    def relative_gradient(self, q, p, lv, scale):
        """``max |g_i| / d_i`` at ``q`` (rad), the gradient measure of :meth:`verify`
        (inf where the potential or its derivatives are not finite)."""
        a = self.answer(q, p, lv, scale)
        return a.relative if a.finite else math.inf

    def spectrum(self, q, p, lv, scale):
        """``(eigenvalues of K ascending, eigenvectors)`` of the tangent stiffness at ``q``
        (NaN eigenvalues where it is not finite)."""
        a = self.answer(q, p, lv, scale)
        if not a.finite:
            return np.full(self.nq, np.nan), np.zeros((self.nq, self.nq))
        k = a.stiffness
        if not k.size:
            return np.zeros(0), np.zeros((0, 0))
        try:
            return np.linalg.eigh(k)
        except np.linalg.LinAlgError:  # entries near overflow: nothing can be verified
            return np.full(self.nq, np.nan), np.zeros((self.nq, self.nq))
