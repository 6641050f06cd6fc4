r"""The load path: equilibria followed along the load factor, the one implementation of
load stepping, saddle escape and sweeps.

By default an answer is the branch reached by *loading the mechanism from rest*: the load
factor :math:`\lambda` grows from 0 to the target in steps that adapt. The whole span is
tried first by the compiled Newton kernel (:mod:`~sc_casadi.solve.newton`: equal load
increments inside one call, each checked for convergence, a positive definite Hessian and
frames that move by at most ``MAX_STEP_MOTION``), halved only where that fails; below
:data:`~sc_casadi.solve.stepping.NEWTON_MIN_FRACTION` of the span the steps adapt as IPOPT's
(a quarter of the span first, halved when the solve fails or the frames jump by more than
``MAX_STEP_MOTION``, doubled when a step goes smoothly), each step still tried by Newton
before IPOPT. A step that lands on a saddle (:math:`\nabla^2 V` indefinite) is left along
its unstable mode, both ways, keeping the lower stable energy. ``method="ipopt"`` walks the
same path by IPOPT alone; ``solver.method`` of a result says which answered, and the
verification is the same. :func:`sc_casadi.solve_equilibrium`,
:func:`sc_casadi.sweep_equilibrium`, the batch solver's fallback and the post-buckling
branch of :func:`sc_casadi.buckling_path` all walk a :class:`LoadPath`.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Force, Point
>>> from sc_casadi.solve.path import LoadPath
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0)], points={"tip": Point("beam")})
>>> path = LoadPath(chain, [Force("tip", (0.0, 1.0))])
>>> [round(c.points["tip"].y, 4) for c in path.sweep([0.5, 1.0])]
[0.1621, 0.3017]
"""

import math
from dataclasses import KW_ONLY, dataclass
from types import MappingProxyType

import casadi as ca
import numpy as np

from ..errors import ModelError
from ..model.loads import load_values
from .formulation import problem_for
from .interrupt import check as check_interrupt
from .interrupt import deferred
from .nested import METHODS
from .newton import MAX_STEP_MOTION, NEWTON_STATUS, frame_motion
from .result import EquilibriumResult, SolverReport
from .stepping import ADAPTIVE_PHASE, KERNEL_PHASE, walk
from .verify import NON_FINITE, OVERFLOW, critical_kind, verdict

__all__ = ["LoadPath", "equilibrium_result", "wound_back", "motion", "MAX_STEP_MOTION",
           "MAX_STEPS", "Solved"]

MAX_STEPS = 2000
# A stall is put down to a critical point of the path (the stiffness turning singular) where
# the smallest eigenvalue of the scaled stiffness, extrapolated from the last two accepted
# points, vanishes within this many refused steps ahead (a fold: it goes to zero as the
# square root of the distance to the critical load factor, so its square is extrapolated).
CRITICAL_REACH = 4
# The words for a critical point of each kind (solve.verify.critical_kind's; None: a
# formulation without a dense stiffness, unclassified).
CRITICAL_WORDS = {
    "limit point": "a limit point (a fold: the branch followed turns back and ends there; "
                   "the mechanism snaps through, to a distant stable configuration where it "
                   "has one)",
    "bifurcation": "a bifurcation (the load does no work along the critical mode: the "
                   "branch followed loses its stability there)",
    None: "a critical point (the stiffness turns singular)"}


def motion(model, qa, qb, p, length):
    """How far the frames moved between two configurations (rad, or fraction of length):
    :func:`~sc_casadi.solve.newton.frame_motion` of their frame poses."""
    fa, fb = (ca.DM(model.kinematics(q, p)[0]) for q in (qa, qb))
    return float(frame_motion(fa, fb, length))


class LoadPath:
    """Equilibria of one assembly and load pattern along the load factor.

    The state of a path being followed: the current coordinates ``q`` at load factor
    ``lam``, the notes (``events``), the IPOPT iterations and accepted ``steps`` since the
    last :meth:`result`, and ``failed``, the reason it stopped (None while it goes on).

    Parameters
    ----------
    chain, loads, options
        The assembly, its load pattern and IPOPT's options, as for
        :func:`~sc_casadi.solve.formulation.problem_for`.
    q : array, optional
        The start configuration (default rest).
    lam : float
        Its load factor.
    formulation : {"auto", "nested", "sparse"}
    problem : Formulation, optional
        The compiled problem, when the caller already has it from
        :func:`~sc_casadi.solve.formulation.problem_for` (``options`` and ``formulation``
        are then not used).
    method : {"auto", "ipopt"}
        ``"auto"``: every step tries the compiled Newton path first
        (:mod:`~sc_casadi.solve.newton`), IPOPT where it fails; ``"ipopt"``: IPOPT alone.
        The result's ``solver.method`` says which answered.
    """

    def __init__(self, chain, loads, options=None, q=None, lam=0.0, formulation="auto",
                 problem=None, method="auto"):
        if method not in METHODS:
            raise ModelError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
        self.method = method
        self.chain, self.loads = chain, tuple(loads)
        self.problem = (problem_for(chain, self.loads, options, formulation) if problem is None
                        else problem)
        self.p = chain.parameters()
        self.v = load_values(self.loads)
        self.scale = chain.stiffness_scale()
        self.length = chain.characteristic_length()
        self.q = chain.rest() if q is None else np.asarray(q, dtype=float)
        self.lam = float(lam)
        self.events, self.iterations, self.status, self.steps = [], 0, "not started", 0
        self.failed, self.ok, self.pending = None, True, None
        # What the solve that reached q learned of it (solve.verify.Known: the answer's
        # evaluation, checks, multipliers), and that of the last settle's answer.
        self.known, self.found = None, None
        self.used = set()  # which solvers answered since the last result: newton, ipopt
        self.trail = []  # the last accepted (load factor, q): where a stall is diagnosed
        if q is None:
            self.assemble()

    def assemble(self):
        """Close a loop that is open at rest before the first load step: the nearest
        configuration meeting the closures (``assemble`` of the constrained problem), noted
        in ``events``; where none is found the solve goes ahead from rest and reports what
        IPOPT finds (give ``initial`` then)."""
        assemble = getattr(self.problem, "assemble", None)
        if assemble is None:
            return
        q = assemble(self.q, self.p)
        if q is not None and q is not self.q:
            self.q = q
            self.events.append("the closures are open at rest: assembled the loop first "
                               "(the least-squares closest configuration that meets them)")

    def start(self, q, lam):
        """Begin the walk at ``q`` at load factor ``lam`` (a start guess, as
        ``initial=`` gives it) instead of where the path stands; nothing is known of it."""
        self.q, self.lam = np.asarray(q, dtype=float), float(lam)
        self.known = self.found = None

    def settle(self, q, lam, start=None, fallback=True):
        """Solve at load factor ``lam`` from ``q``; leave a saddle along its unstable mode.

        With ``start``, the load factor ``q`` is an equilibrium at: Newton follows the loads
        from there (:meth:`Formulation.newton_path`); without, Newton starts from the guess
        ``q`` at ``lam``. Where Newton fails (or ``method="ipopt"``) IPOPT solves, unless
        ``fallback`` is False. Sets ``self.ok`` and returns the new coordinates (``self.q``
        is not changed).
        """
        problem, p, lv, scale = self.problem, self.p, self.v * lam, self.scale
        self.pending, self.found = None, None
        known = self.known if q is self.q else None  # what is known of the start
        if self.method == "auto":
            lv0 = lv if start is None else self.v * start
            qn, self.ok, it, self.found = problem.newton_path(q, p, lv0, lv, scale,
                                                              warm=start is not None,
                                                              known=known)
            self.iterations += it
            if self.ok:
                self.status = NEWTON_STATUS
                self.used.add("newton")
                return qn
            if not fallback:
                return qn
        qn, self.status, it, self.ok, self.found = problem.minimise(q, p, lv, scale,
                                                                    method="ipopt", known=known)
        self.used.add("ipopt")
        self.iterations += it
        if not self.ok:
            return qn
        check = problem.verify(qn, p, lv, scale, eigenvalues=False, known=self.found)
        if not check.stable:
            # IPOPT stopped on a saddle (e.g. the straight state above buckling): try both
            # directions of the unstable mode and keep the lower stable energy. Without a
            # computed mode (sparse formulation) a fixed pseudo-random direction serves: it
            # has a component along any unstable mode.
            best = None
            mode = check.mode
            if mode is None:
                mode = np.random.default_rng(12345).standard_normal(qn.size)
            mode = mode * np.sign(mode[np.argmax(np.abs(mode))])
            for sign in (1.0, -1.0):
                trial = qn + sign * 0.1 * mode / max(np.max(np.abs(mode)), 1e-300)
                qt, st, it, okt, learned = problem.minimise(trial, p, lv, scale,
                                                            method=self.method)
                self.used.add("newton" if st == NEWTON_STATUS else "ipopt")
                self.iterations += it
                if okt:
                    e = float(problem.potential(qt, p, lv)[0])
                    if best is None or e < best[0] - 1e-12 * scale:
                        best = (e, qt, st, learned)
            if best is not None:
                self.pending = (f"left a saddle along its unstable mode at load factor "
                                f"{lam:.6g}")
                qn, self.status, self.found = best[1], best[2], best[3]
            elif start is not None:  # a step from the path's point onto the saddle
                self.pending = self.crossed(q, start, qn, lam)
        return qn

    def margin(self, q, lam):
        """The smallest eigenvalue of the scaled stiffness at ``(q, lam)``
        (:meth:`~sc_casadi.solve.formulation.Formulation.verify`'s; NaN where the
        formulation does not compute it)."""
        return self.problem.verify(q, self.p, self.v * lam, self.scale).margin

    def crossed(self, qa, la, qb, lb):
        """The note of a step from the stable ``(qa, la)`` onto the saddle ``(qb, lb)``
        that no stable point along its unstable mode replaced: the critical point crossed
        (:meth:`critical_between`), or None where ``qa`` was not stable either."""
        found = self.critical_between(la, self.margin(qa, la), qb, lb, self.margin(qb, lb))
        if found is None:
            return None
        kind, critical = found
        return (f"crossed {CRITICAL_WORDS[kind]} at load factor {critical:.6g} onto an "
                f"unstable branch (between load factors {la:.6g} and {lb:.6g}): no stable "
                f"equilibrium was found along its unstable mode")

    def critical_between(self, la, mu_a, qb, lb, mu_b):
        """``(kind, load factor)`` of the critical point where the smallest scaled
        eigenvalue changed sign, from ``mu_a > 0`` at ``la`` to ``mu_b <= 0`` at ``lb``
        (linear interpolation: a bifurcation's rate), kind by :meth:`critical_kind` at
        ``qb``; None where it did not."""
        if not (math.isfinite(mu_a) and math.isfinite(mu_b) and mu_a > 0.0 >= mu_b
                and la != lb):
            return None
        critical = la + mu_a * (lb - la) / (mu_a - mu_b)
        return self.critical_kind(qb, lb, critical), float(critical)

    def critical_kind(self, q, lam, critical):
        """The kind of a critical point at load factor ``critical`` judged at ``(q, lam)``
        near it: :func:`~sc_casadi.solve.verify.critical_kind` on the softest mode of
        :meth:`modes` (None where the formulation has no dense stiffness)."""
        found, gl = self.modes(q, lam), self.load_gradient(q)
        if found is None or not found[0].size or not np.all(np.isfinite(found[0])) \
                or gl is None:
            return None
        modes = found[1]
        if getattr(self.problem, "nc", 0):  # the load the closures do not carry
            gl = modes @ (modes.T @ gl)
        return critical_kind(modes[:, 0], gl, critical, self.scale)[0]

    def _snap(self, lam):
        """Note a jump at the smallest step; a run of them is one note with its range."""
        run = getattr(self, "_snap_run", None)
        if run and run[2] == self.steps and run[3] == len(self.events) - 1:
            first, count = run[0], run[1] + 1
            self.events[-1] = (f"jumps at {count} consecutive minimum load steps from load "
                               f"factor {first:.6g} to {lam:.6g} (a snap-through, or a path "
                               "that turns faster than the steps can follow)")
        else:
            first, count = lam, 1
            self.events.append(f"snap-through near load factor {lam:.6g}")
        # The step this jump is accepted as comes next; the note is the last event.
        self._snap_run = (first, count, self.steps + 1, len(self.events) - 1)

    def _unwound(self, qn, lam, moved):
        """``(q, motion)`` of a jump at the smallest load step, with every pin that turned
        whole turns in the step (a soft pin spun by the solver's step, not by the load: the
        load path is continuous, so the pin turns less than a turn, the way the load's
        torque first turns it) set back by those turns, re-solved, and kept where that
        converges and moves the frames less; else ``qn`` as it was. A pin under a moment may
        still wind turns, one load step at a time."""
        slices = self.chain.slices()
        shifted, changed = np.array(qn, dtype=float), False
        gradient = getattr(self.problem, "gradient", None)
        torque = (-np.array(gradient(self.q, self.p, self.v * lam)).ravel()
                  if gradient is not None else np.zeros(self.q.size))
        for e in self.chain.joints:
            if getattr(e, "kind", "") != "pin":
                continue
            i = slices[e.name]
            turned = (shifted[i] - self.q[i]) / (2 * math.pi)
            # Less than a turn, the way the load first turns the pin (its torque at the
            # last configuration under the new load): the way the load path goes.
            turns = np.where(torque[i] > 0, np.floor(turned),
                             np.where(torque[i] < 0, np.ceil(turned), np.round(turned)))
            if np.any(turns):
                shifted[i] -= 2 * math.pi * turns
                changed = True
        if not changed:
            return qn, moved
        saved = (self.ok, self.status, self.pending)
        qt = self.settle(shifted, lam)
        if self.ok:
            mt = motion(self.problem.model, self.q, qt, self.p, self.length)
            if mt < moved:
                return qt, mt
        self.ok, self.status, self.pending = saved
        return qn, moved

    def accept(self, q, lam):
        """Take ``q`` at ``lam`` as the path's new point, with the note of its solve and
        what that solve learned of it."""
        self.q, self.lam, self.steps = q, lam, self.steps + 1
        self.trail = self.trail[-1:] + [(lam, q)]
        self.known, self.found = self.found, None
        if self.pending:
            self.events.append(self.pending)
        self.pending = None

    def advance(self, target):
        """Follow the branch from ``self.lam`` to ``target`` with adaptive steps.

        With the Newton path (``method="auto"``) the whole span is tried first, each try one
        call of the compiled kernel (``SUBSTEPS`` increments, the motion checked per
        increment), halved where it fails down to :data:`~sc_casadi.solve.stepping.\
NEWTON_MIN_FRACTION` of the span; from
        there on the steps adapt as IPOPT's always did (a quarter of the span first), each
        step still tried by Newton before IPOPT. Both phases are walks of the one step
        controller (:func:`~sc_casadi.solve.stepping.walk`) over the fraction of the span,
        by its policies :data:`~sc_casadi.solve.stepping.KERNEL_PHASE` and
        :data:`~sc_casadi.solve.stepping.ADAPTIVE_PHASE`.
        """
        span = target - self.lam
        if span == 0.0:
            if self.steps == 0:  # nothing to step: still solve once, from rest or the guess
                self.accept(self.settle(self.q, target), target)
                if not self.ok:
                    self.failed = f"IPOPT did not converge at load factor {target:.6g}"
            return
        start = self.lam

        def stop():  # asked before every step
            if self.failed is not None:
                return True
            check_interrupt()
            if self.steps >= MAX_STEPS:
                self.failed = f"load stepping needed more than {MAX_STEPS} steps"
                return True
            return False

        def newton_step(frac, trial, last):
            """A step of the Newton phase: the kernel checked every increment's motion."""
            lam = start + trial * span
            qn = self.settle(self.q, lam, start=self.lam, fallback=False)
            if not self.ok:
                return False, False
            self.accept(qn, lam)
            return True, True

        def ipopt_step(frac, trial, last):
            """A step of the adaptive phase: Newton, IPOPT where it fails; a jump of the
            frames is refused, except at the smallest step (``last``: a snap-through)."""
            lam = start + trial * span
            qn = self.settle(self.q, lam, start=self.lam, fallback=True)
            if self.ok and self.status == NEWTON_STATUS:
                moved = 0.0  # the kernel checked the motion of every increment
            else:
                moved = motion(self.problem.model, self.q, qn, self.p, self.length) \
                    if self.ok else math.inf
            if not (self.ok and (moved <= MAX_STEP_MOTION or last)):
                return False, False
            if moved > MAX_STEP_MOTION:
                qn, moved = self._unwound(qn, lam, moved)
                self._snap(lam)
            self.accept(qn, lam)
            return True, moved < MAX_STEP_MOTION / 3

        def fraction(at, size, target, direction):
            return min(1.0, at + size)

        frac = 0.0
        if self.method == "auto" and self.problem.newton is not None:
            frac, reached, _ = walk(KERNEL_PHASE, 0.0, 1.0, newton_step, stop=stop,
                                    position=fraction)
            if reached or self.failed is not None:
                return
        _, reached, size = walk(ADAPTIVE_PHASE, frac, 1.0, ipopt_step, stop=stop,
                                position=fraction, reached=frac)
        if not reached and self.failed is None:
            self.failed = self.stalled(size * span)

    def stalled(self, step):
        """Why the adaptive phase gave up at ``self.lam``, its last step of ``step`` refused:
        a critical point of the path (:meth:`critical_point`: the equilibrium followed ends
        there, or loses its stability, and no stable one was found beyond it), else that
        IPOPT could not take the step."""
        head = f"load stepping stalled at load factor {self.lam:.6g}"
        could_not = (f"IPOPT ({self.status}) could not take a step of {abs(step):.2g}"
                     + (f": its scaling is not finite, {OVERFLOW}"
                        if self.status == NON_FINITE else ""))
        found = self.critical_point(step)
        if found is None:
            return f"{head}: {could_not}"
        kind, critical, margin = found
        what = CRITICAL_WORDS[kind]
        if margin > 0:
            where = (f", at {what}: the smallest eigenvalue of the stiffness is {margin:.3g} "
                     f"of its elastic value there and extrapolates to zero at load factor "
                     f"{critical:.6g}")
        else:
            where = (f", past {what} at load factor {critical:.6g}: the branch followed is "
                     f"unstable there (the smallest eigenvalue of its stiffness "
                     f"{margin:.3g} of its elastic value) and no stable branch was found "
                     f"along its unstable mode")
        return (f"{head}{where}; {could_not} to a stable equilibrium. Load it below "
                f"{critical:.4g} times these loads, see the critical point and the branches "
                f"through it with buckling_path, or give initial, a configuration on the "
                f"branch you want")

    def critical_point(self, step):
        """``(kind, load factor, margin)`` of the critical point a stall is put down to, or
        None. ``margin``: the smallest eigenvalue of the scaled stiffness
        (:meth:`~sc_casadi.solve.formulation.Formulation.verify`'s) at the last accepted
        point, against that at the one before. Where it changed sign between them the path
        crossed a critical point there (linear interpolation: a bifurcation's rate); where
        it fell and stays positive, its square extrapolated linearly to zero (a fold's rate)
        must land within ``CRITICAL_REACH`` refused steps of ``step`` ahead. ``kind`` by
        :func:`~sc_casadi.solve.verify.critical_kind` on the critical mode of :meth:`modes`
        (None where the formulation has no dense stiffness)."""
        if len(self.trail) < 2 or step == 0.0:
            return None
        (la, qa), (lb, qb) = self.trail
        mu = [self.margin(qa, la), self.margin(qb, lb)]
        if not (np.all(np.isfinite(mu)) and mu[0] > 0.0 and mu[1] < mu[0] and lb != la):
            return None
        if mu[1] <= 0.0:
            kind, critical = self.critical_between(la, mu[0], qb, lb, mu[1])
            return kind, critical, float(mu[1])
        critical = lb + mu[1] ** 2 * (lb - la) / (mu[0] ** 2 - mu[1] ** 2)
        if not (critical - lb) * step >= 0 or abs(critical - lb) > CRITICAL_REACH * abs(step):
            return None
        return self.critical_kind(qb, lb, critical), float(critical), float(mu[1])

    def modes(self, q, lam):
        """``(w, modes)`` at ``(q, lam)``: the eigenvalues of the tangent stiffness
        :math:`K` ascending and its eigenvectors, or with closures those of the reduced
        Hessian :math:`Z^T H Z` and the modes :math:`Z u` (in ``q``, each in the closures'
        null space); None where the formulation has no dense stiffness (sparse)."""
        if not getattr(self.problem, "nc", 0):
            spectrum = getattr(self.problem, "spectrum", None)
            return None if spectrum is None else spectrum(q, self.p, self.v * lam, self.scale)
        h, z = self.problem.projection(q, self.p, self.v * lam, self.scale)
        if not np.all(np.isfinite(h)):
            return np.full(z.shape[1], np.nan), np.zeros((q.size, z.shape[1]))
        w, u = np.linalg.eigh(z.T @ (0.5 * (h + h.T)) @ z)
        return w, z @ u

    def load_gradient(self, q):
        """:math:`\\partial_\\lambda \\nabla_q V` at ``q`` (the gradient is linear in the
        loads), or None where the formulation has no gradient function."""
        gradient = getattr(self.problem, "gradient", None)
        if gradient is None:
            return None
        g1 = np.array(gradient(q, self.p, self.v)).ravel()
        g0 = np.array(gradient(q, self.p, 0 * self.v)).ravel()
        return g1 - g0

    def point(self, q, lam, status, iterations, events=(), failed=None):
        """The verified result at ``(q, lam)``, a point of this path's problem that another
        engine reached (:class:`~sc_casadi.solve.continuation.Branch`: one step of
        ``iterations`` Newton steps); the path's own state is left as it is."""
        return self.verified(Solved(q, lam, status, iterations=iterations, steps=1,
                                    events=tuple(events), failed=failed,
                                    method=answered_by(self.used)))

    def restart(self):
        """Begin a new case: forget the notes, steps and iterations of the last one."""
        self.events, self.steps, self.iterations = [], 0, 0
        self.used = set()

    def result(self, lam):
        """The verified :class:`~sc_casadi.solve.result.EquilibriumResult` at ``self.q``."""
        return self.verified(Solved(self.q, lam, self.status, iterations=self.iterations,
                                    steps=self.steps, events=tuple(self.events),
                                    failed=self.failed, method=answered_by(self.used),
                                    known=self.known))

    def verified(self, solved):
        """:func:`equilibrium_result` of ``solved`` on this path's problem."""
        return equilibrium_result(solved, chain=self.chain, loads=self.loads,
                                  problem=self.problem, parameters=self.p,
                                  values=self.v * solved.load_factor, scale=self.scale)

    # -- the ways a user reaches an equilibrium ------------------------------------------
    def solve(self, *, initial=None, load_steps=None, load_factor=1.0):
        """Solve once at ``load_factor``: see :func:`sc_casadi.solve_equilibrium`."""
        with deferred():
            return self._solve(initial, load_steps, load_factor)

    def _solve(self, initial, load_steps, load_factor):
        if load_steps is not None and (isinstance(load_steps, bool)
                                       or int(load_steps) != load_steps
                                       or not 1 <= load_steps <= MAX_STEPS):
            raise ModelError(f"load_steps must be a whole number from 1 to {MAX_STEPS}, "
                             f"got {load_steps!r}")
        load_factor = float(load_factor)
        if initial is not None:
            self.q = self.chain.stack(initial)
            if load_steps is None:
                self.accept(self.settle(self.q, load_factor), load_factor)
                if not self.ok:
                    self.failed = "IPOPT did not converge from the initial guess at full load"
                return self.result(load_factor)
        if load_steps is not None:
            for lam in np.linspace(0.0, load_factor, int(load_steps) + 1)[1:]:
                self.accept(self.settle(self.q, lam, start=self.lam), lam)
                if not self.ok:
                    self.failed = f"IPOPT did not converge at load factor {lam:.6g}"
                    break
            return self.result(self.lam if self.failed else load_factor)
        self.advance(load_factor)
        # Failed: the result is the configuration reached, at the load factor reached (its
        # poses and energy there), not that of the load asked for.
        return self.result(self.lam if self.failed else load_factor)

    def sweep(self, load_factors, *, progress=None, start=0):
        """The verified equilibria at ``load_factors[start:]`` in turn, each reached from
        the last by :meth:`advance`; once the path fails the rest repeat the failure."""
        with deferred():
            return self._sweep(load_factors, progress, start)

    def _sweep(self, load_factors, progress, start):
        cases = []
        for i, lam in enumerate(load_factors[start:], start):
            check_interrupt()
            self.restart()
            if self.failed is None:
                self.advance(lam)
            cases.append(self.result(lam))
            if progress is not None:
                progress(i, cases[-1])
        return cases


# Loads whose potential repeats when a pin turns a whole turn (a moment's does not: its work
# grows with the angle; nor a tendon's, whose routing may wind).
PERIODIC_LOADS = ("force", "gravity")


def wound_back(chain, loads, q):
    """``q`` with the angle of every free pin (no spring) wound back into (-pi, pi], where a
    whole turn means nothing: no constraint (an angle closure counts turns) and only loads
    whose potential repeats with a turn. The pose of every frame is unchanged."""
    free = chain.free_pins
    if not free or getattr(chain, "constraints", ()) or any(
            getattr(load, "kind", "") not in PERIODIC_LOADS for load in loads):
        return q
    q = np.array(q, dtype=float)
    slices = chain.slices()
    for name in free:
        a = q[slices[name]]
        q[slices[name]] = a - 2 * math.pi * np.ceil((a - math.pi) / (2 * math.pi))
    return q


def answered_by(used):
    """The ``method`` of a result from the solvers a path used: ``"newton"`` when the Newton
    path alone answered, ``"ipopt"`` when IPOPT took part, ``"none"`` when nothing was
    solved (a failed sweep's later cases)."""
    if not used:
        return "none"
    return "newton" if used == {"newton"} else "ipopt"


@dataclass(frozen=True)
class Solved:
    """What a solve found at one load factor, before it is verified: the record
    :func:`equilibrium_result` checks and reports.

    Attributes
    ----------
    q : ndarray
        The configuration reached (stacked coordinates).
    load_factor : float
        The load factor it is for.
    status : str
        The solver's status word (IPOPT's return status, ``NEWTON_STATUS``, ...).
    iterations : int
        Newton or IPOPT iterations it took.
    steps : int
        Load steps it took.
    events : tuple of str
        Notes on the way (snap-throughs, saddles left, step cuts).
    failed : str or None
        Why the solve failed (None: it did not).
    method : str
        Which solver answered (``"newton"``, ``"ipopt"``, ``"none"``).
    known : Known or None
        What the solve learned of ``q`` (:class:`~sc_casadi.solve.verify.Known`).

    Examples
    --------
    >>> import numpy as np
    >>> Solved(np.zeros(3), 1.0, "Solve_Succeeded", iterations=4).steps
    1
    """

    q: np.ndarray
    load_factor: float
    status: str
    _: KW_ONLY
    iterations: int = 0
    steps: int = 1
    events: tuple = ()
    failed: str | None = None
    method: str = "ipopt"
    known: object = None


def equilibrium_result(solved, *, chain, loads, problem, parameters, values, scale):
    """The verified :class:`~sc_casadi.solve.result.EquilibriumResult` of ``solved`` (a
    :class:`Solved`): its configuration checked by the one verdict
    (:func:`~sc_casadi.solve.verify.verdict`) of ``problem`` at the chain's ``parameters``,
    the load ``values`` at its load factor and the stiffness ``scale``."""
    q = wound_back(chain, loads, solved.q)
    p, lv, known = parameters, values, solved.known
    # Definiteness by factorisation: the result computes its eigenvalues when asked.
    check = problem.verify(q, p, lv, scale, eigenvalues=False, known=known)
    v = verdict(check, solved.failed, q)
    frames, points, energy, elastic = problem.configuration(q, p, lv, scale, known)
    return EquilibriumResult(
        chain=chain,
        loads=loads,
        load_factor=float(solved.load_factor),
        q=MappingProxyType(chain.split(q)),
        q_vector=q,
        frames=frames,
        points=points,
        energy=energy,
        elastic_energy=elastic,
        converged=v.converged,
        stable=v.stable,
        verification=check,
        solver=SolverReport(solved.status, solved.iterations, check.gradient_norm,
                            check.relative, solved.steps, solved.method),
        events=tuple(solved.events) + v.events,
        message=v.message,
        reactions=MappingProxyType(problem.reactions(q, p, lv, scale, known)),
    )
