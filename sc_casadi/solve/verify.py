r"""Verification: the one verdict on every equilibrium, whichever formulation produced it.

A configuration :math:`q` is accepted as an equilibrium when, per coordinate,

.. math::

    \max_i |g_i| / d_i \le 10^{-7} \quad(\text{rad}), \qquad
    g = \nabla_q V(q) - J_A^T \nu ,

with :math:`d_i` the coordinate's own stiffness (:func:`coordinate_stiffness`: its elastic
stiffness, or for a free or soft coordinate the load it carries), the constraints met
within ``FEASIBILITY_TOL`` of the mechanism's length, and (for contacts) no contact
pulling. Its stability is the one rule of :func:`stability` on the smallest eigenvalue
:math:`\mu` of the scaled (reduced) Hessian :math:`D^{-1/2} Z^T K Z D^{-1/2}` (or on a
margin in the same bands, :func:`definite_pivot`):

.. math::

    \mu > \epsilon: \text{stable}, \qquad
    -\epsilon < \mu \le \epsilon: \text{neutral (stable, flagged)}, \qquad
    \mu \le -\epsilon: \text{unstable}, \qquad \epsilon = \texttt{EIGEN_TOL},

the same for the single solve, the batch path, the exported C, a design's stability
margin and the count of unstable directions (:func:`unstable_directions`). Each
formulation computes these measures its own way (:class:`Verification`); :func:`verdict`
turns them into ``converged``, ``stable``, the message and the events, identically for
all. What the verdict means and how it scales: ``docs/stability.md``.

Examples
--------
>>> import numpy as np
>>> from sc_casadi.solve.verify import Verification, verdict
>>> v = verdict(Verification(1e-12, 1e-12, True, False, np.ones(2), None), None, np.zeros(2))
>>> v.converged, v.stable, v.message
(True, True, '')
"""

import math
from typing import NamedTuple

import casadi as ca
import numpy as np

__all__ = ["Verification", "Verdict", "verdict", "UNVERIFIABLE", "NON_FINITE", "OVERFLOW",
           "Known", "answer_key",
           "definite", "definite_pivot", "accepted", "balanced",
           "all_finite",
           "neutral_margin", "NEUTRAL_EVENT", "stability", "factored_stability",
           "unstable_directions",
           "coordinate_stiffness",
           "objective_scale",
           "step_box", "on_box", "GRADIENT_TOL",
           "CONTINUATION_TOL", "FEASIBILITY_TOL", "EIGEN_TOL",
           "critical_kind", "ORTHOGONALITY_TOL"]

# Verification thresholds, per coordinate: the gradient divided by the coordinate's own
# elastic stiffness (rad), and eigenvalues of K relative to the elastic diagonal.
GRADIENT_TOL = 1e-7
# A point on a branch followed by Newton continuation is accepted tighter, so the crossings
# refined along it are taken on true equilibria.
CONTINUATION_TOL = 1e-3 * GRADIENT_TOL
# Largest constraint violation of a converged constrained answer (fraction of the
# mechanism's length for positions, rad for angles).
FEASIBILITY_TOL = 1e-8
EIGEN_TOL = 1e-9
# A critical point is a bifurcation when |v . dgrad/dlambda| is below this fraction of
# |dgrad/dlambda| (v of unit max-norm), or negligible against the stiffness scale.
ORTHOGONALITY_TOL = 1e-6
# The coordinate yardstick (coordinate_stiffness): the share of the load's own measure that
# a coordinate's stiffness is at least (a free or soft pin is measured against its load), the
# floor relative to the largest load measure (a coordinate the loads do not reach) and an
# absolute floor (no load at all).
SOFT = 1e-2
LOAD_FLOOR = 1e-12
TINY = 1e-300
# How far (rad) one solve may move a coordinate the loads dominate (step_box): beyond half a
# turn, short of the whole turn to the next copy of the same local minimum.
BOX = 1.5 * math.pi
# The widest ratio of the objective's scale to the softest coordinate's yardstick
# (objective_scale): IPOPT's tolerance 1e-12 then still means 1e-7 at that coordinate.
SPREAD = 1e10


class Verification(NamedTuple):
    """The post-solve checks of one configuration.

    ``eigenvalues`` are those of the tangent stiffness where they were computed (empty when
    definiteness was decided by a factorisation instead); ``stiffness`` is then the
    symmetric matrix they are of, where the formulation has it, so :meth:`spectrum` can
    compute them when asked (a solve's result, whose eigenvalues most callers never read);
    ``mode`` is the most unstable direction when one is known; ``margin`` the smallest
    eigenvalue of ``D^-1/2 K D^-1/2`` (each coordinate's elastic stiffness ``d_i``) where
    computed, and ``scaled`` all of them (of ``D^-1/2 Z^T K Z D^-1/2`` with closures: what
    :func:`unstable_directions` counts) where the formulation has them; ``bands`` the number
    of those eigenvalues in the unstable and in the neutral band where they are counted by
    a factorisation's inertia instead (the sparse formulation above its dense size, at a
    point it calls unstable).
    """

    gradient_norm: float
    relative: float
    stable: bool
    neutral: bool
    eigenvalues: np.ndarray
    mode: np.ndarray | None
    margin: float = math.nan  # smallest eigenvalue of D^-1/2 K D^-1/2, where computed
    violation: float = 0.0  # largest constraint violation (fraction of length, or rad)
    note: str = ""  # what else the constrained checks found wrong
    warning: str = ""  # a doubt that does not void the answer (becomes an event)
    stiffness: np.ndarray | None = None  # what eigenvalues are of, where left uncomputed
    scaled: np.ndarray | None = None  # eigenvalues of the scaled reduced Hessian, where computed
    # (unstable, neutral): how many of those eigenvalues lie in the one rule's unstable and
    # neutral bands where counted by factorisation instead (inertia: a long sparse chain)
    bands: tuple[int, int] | None = None

    def spectrum(self):
        """The eigenvalues of the tangent stiffness, ascending: :attr:`eigenvalues`, or
        those of :attr:`stiffness` where they were left to be computed (empty where the
        decomposition fails: entries near overflow)."""
        if self.stiffness is None or self.eigenvalues.size:
            return self.eigenvalues
        try:
            return np.linalg.eigvalsh(self.stiffness)
        except np.linalg.LinAlgError:
            return np.zeros(0)


UNVERIFIABLE = Verification(math.inf, math.inf, False, False, np.zeros(0), None)


# The event of a stable point in the neutral band: every path's entry says it the same way.
NEUTRAL_EVENT = ("neutrally stable: the Hessian is singular (a free mechanism or a critical "
                 "point)")

def answer_key(q, p, lv, scale):
    """What the measures of an answer depend on, as a comparable key: the bytes of ``q``,
    ``p`` and the load values, and the scale."""
    return (np.asarray(q, dtype=float).tobytes(), np.asarray(p, dtype=float).tobytes(),
            np.asarray(lv, dtype=float).tobytes(), float(scale))


class Known(NamedTuple):
    """What one call learned of the configuration it returned, handed on by the caller.

    A compiled problem is shared by every caller (the one cache), so it keeps nothing of a
    call: a solve returns what it found out about its answer here, and the caller (a
    :class:`~sc_casadi.solve.path.LoadPath`, one per walk) passes it back to the problem's
    ``verify``, ``configuration``, ``reactions`` and the next ``newton_path`` so nothing is
    evaluated twice. Each reader uses an entry only where ``key`` (:func:`answer_key` of
    the configuration, its parameters, loads and scale) is its own arguments'.

    ``answer``: the formulation's evaluation of the answer (the nested ``Answer``), or None;
    ``check``: its :class:`Verification` without eigenvalues, or None; ``nu``: the
    multipliers of the solve that returned it (constrained problems), or None.
    """

    key: tuple
    answer: object = None
    check: Verification | None = None
    nu: np.ndarray | None = None

    def about(self, key):
        """Whether this is known of the arguments with :func:`answer_key` ``key``."""
        return self.key == key

    def of_q(self, q):
        """Whether this is known of the configuration ``q`` (whatever its loads: the
        multipliers a Newton path starts from)."""
        return self.key[0] == np.asarray(q, dtype=float).tobytes()


def definite(a, margin):
    """Is the symmetric ``a - margin I`` positive definite (a Cholesky factorisation)?"""
    try:
        np.linalg.cholesky(a - margin * np.eye(a.shape[0]))
    except np.linalg.LinAlgError:
        return False
    return True


def definite_pivot(scaled, chol=ca.chol, factor=False):
    r"""The one definiteness test, symbolic: ``(definite, margin)`` of the symmetric
    ``scaled`` :math:`= D^{-1/2} K D^{-1/2}` (SX), by the Cholesky factors :math:`R_\mp` of
    ``scaled`` :math:`\mp` ``EIGEN_TOL I`` (:func:`definite` makes the first test in numpy).
    ``definite`` is 1 where every diagonal entry of :math:`R_-` is positive (a NaN compares
    false): stable and not neutral. ``margin`` lies in :func:`stability`'s bands of the
    smallest eigenvalue :math:`\mu`, so the one rule reads it as it reads :math:`\mu`:

    .. math::

        \texttt{margin} = \begin{cases}
        \min_j R_{-,jj}^2 + \epsilon \;(> \epsilon) & \mu > \epsilon \\
        \min(\min_j R_{+,jj}^2 - \epsilon,\ \epsilon) \in (-\epsilon, \epsilon]
        & -\epsilon < \mu \le \epsilon \text{ (neutral)} \\
        \text{NaN} & \mu \le -\epsilon \text{ (unstable)}
        \end{cases}

    (:math:`\epsilon` = ``EIGEN_TOL``; ``+inf`` without coordinates). ``chol`` gives the
    upper factor (``casadi.chol``; the exported C of a spatial chain passes a factorisation
    written as a loop, for MX). With ``factor``, ``(definite, margin, R_-)``: the upper
    factor the test took (dense; NaN or non-positive on its diagonal where ``definite``
    is 0), which a sweep's next case reuses (:mod:`~sc_casadi.solve.batch`)."""
    n = scaled.shape[0]
    if not n:
        return (ca.SX(1.0), ca.SX(math.inf)) + ((ca.SX(0, 0),) if factor else ())
    eye = EIGEN_TOL * ca.DM.eye(n)
    minus, plus = (chol(scaled + sign * eye) for sign in (-1.0, 1.0))
    upper, lower = ca.diag(minus), ca.diag(plus)
    definite = ca.mmin(ca.vertcat(upper > 0, 1.0))
    neutral = ca.mmin(ca.vertcat(lower > 0, 1.0))
    margin = ca.if_else(neutral > 0.5, ca.fmin(ca.mmin(lower ** 2) - EIGEN_TOL, EIGEN_TOL),
                        math.nan)
    out = definite, ca.if_else(definite > 0.5, ca.mmin(upper ** 2) + EIGEN_TOL, margin)
    return (*out, minus) if factor else out


def accepted(ok, relative, pivot):
    """The verdict of a compiled answer, elementwise (numpy, or CasADi inside a kernel):
    the kernel's own checks ``ok`` (every increment converged, no frame jumped), the
    gradient balanced at the one yardstick (:func:`balanced`) and stable by the one rule
    (:func:`stability` of :func:`definite_pivot`'s margin: a neutral point is stable, as
    it is for the single solve). What the batch path and the exported C decide; the
    single solve decides the same from the same numbers through :func:`verdict`."""
    if isinstance(relative, (ca.SX, ca.MX)):
        return ca.logic_and(ca.logic_and(ok, relative <= GRADIENT_TOL), pivot > -EIGEN_TOL)
    return (np.asarray(ok) > 0.5) & balanced(relative) & stability(pivot)[0]


def all_finite(x):
    """Whether every entry of the float array ``x`` is finite (a few entries, a solve's
    coordinates, without numpy's per-call overhead: a third of the time)."""
    if x.size <= 32:
        return all(map(math.isfinite, x.ravel().tolist()))
    return bool(np.isfinite(x).all())


def balanced(relative, tol=GRADIENT_TOL):
    """The gradient test of every verdict: ``max |g_i| / d_i`` finite and at most ``tol``.

    Works elementwise on arrays (the batch kernel's cases) and returns numpy booleans.
    """
    if isinstance(relative, float):  # one answer: the same test without numpy's overhead
        return np.bool_(math.isfinite(relative) and relative <= tol)
    relative = np.asarray(relative, dtype=float)
    return np.isfinite(relative) & (relative <= tol)


def unstable_directions(scaled):
    """How many directions are unstable: the eigenvalues ``scaled`` of the scaled (reduced)
    Hessian :math:`D^{-1/2} Z^T K Z D^{-1/2}` that :func:`stability` calls unstable (at or
    below ``-EIGEN_TOL``: none exactly where it calls the point stable)."""
    return int(np.sum(~stability(np.asarray(scaled, dtype=float))[0]))


def stability(smallest):
    """The one rule: ``(stable, neutral)`` from the smallest eigenvalue of the scaled
    (reduced) Hessian :math:`D^{-1/2} Z^T K Z D^{-1/2}`, or from a margin in the same bands
    (:func:`definite_pivot`). Stable above ``-EIGEN_TOL``; neutral (and still stable: a
    free mechanism no load reaches, a critical point) where also at most ``EIGEN_TOL``;
    unstable at or below ``-EIGEN_TOL``, or NaN (no factor). Elementwise on arrays (numpy
    booleans); a number gives two bools.

    Examples
    --------
    >>> from sc_casadi.solve.verify import EIGEN_TOL, stability
    >>> stability(2 * EIGEN_TOL), stability(0.0), stability(-2 * EIGEN_TOL)
    ((True, False), (True, True), (False, False))
    """
    if isinstance(smallest, (float, int, np.floating)):
        s = float(smallest)
        return s > -EIGEN_TOL, -EIGEN_TOL < s <= EIGEN_TOL
    s = np.asarray(smallest, dtype=float)
    stable = s > -EIGEN_TOL  # NaN compares false
    return stable, stable & (s <= EIGEN_TOL)


def factored_stability(definite):
    """The one rule (:func:`stability`) from definiteness tests instead of an eigenvalue:
    ``definite(sign)`` says whether ``D^-1/2 K D^-1/2 - sign EIGEN_TOL I`` is positive
    definite (a Cholesky factorisation). Stable and not neutral where it is for ``+1``;
    otherwise stable, and then neutral, where it is for ``-1`` (asked only then).

    Examples
    --------
    >>> import numpy as np
    >>> from sc_casadi.solve.verify import EIGEN_TOL, definite, factored_stability
    >>> a = np.diag([1.0, 0.0])  # a direction that costs nothing: neutral
    >>> factored_stability(lambda sign: definite(a, sign * EIGEN_TOL))
    (True, True)
    """
    if definite(+1.0):
        return True, False
    below = bool(definite(-1.0))
    return below, below


def neutral_margin(smallest):
    """Neutral by the one rule (:func:`stability`): the smallest eigenvalue, or
    :func:`definite_pivot`'s margin, within ``EIGEN_TOL`` of zero (above ``-EIGEN_TOL``,
    at most ``EIGEN_TOL``). Elementwise."""
    return stability(smallest)[1]


def coordinate_stiffness(diag, load):
    r"""Each coordinate's own stiffness :math:`d_i`, the yardstick of every check.

    ``diag`` is the elastic diagonal :math:`K^{el}_{ii}`, ``load`` the load's own measure on
    the coordinate, :math:`\ell_i = \sqrt{g^{W}_i{}^2 + (K^{W}_{ii})^2}` (the gradient and
    the Hessian diagonal of the load potential alone; for a pin under one force it is the
    force times its lever, whatever the angle). Then

    .. math:: d_i = \max\big(e_i,\; \texttt{LOAD_FLOOR} \max_j \ell_j,\;
              \texttt{TINY}\big), \qquad
              e_i = K^{el}_{ii} \text{ if } K^{el}_{ii} \ge \texttt{SOFT}\,\ell_i
              \text{ else } \ell_i ,

    so a flexure or spring keeps its elastic stiffness, and a free or soft coordinate that
    the loads dominate (its spring below ``SOFT`` of the load's measure) is measured against
    the load it carries, never against an unrelated stiff joint: the verdict does not change
    with the units (every term scales with the energy unit) or with stiff joints elsewhere.
    Symbolic (CasADi) or numeric (numpy).
    """
    if isinstance(diag, (ca.SX, ca.MX, ca.DM)):
        d = ca.if_else(diag >= SOFT * load, diag, load)
        top = ca.mmax(load) if load.numel() else 0.0
        return ca.fmax(d, ca.fmax(LOAD_FLOOR * top, TINY))
    diag, load = np.asarray(diag, dtype=float), np.asarray(load, dtype=float)
    top = float(np.max(load, initial=0.0))
    return np.maximum(np.where(diag >= SOFT * load, diag, load), max(LOAD_FLOOR * top, TINY))


def step_box(q0, d, elastic):
    """Bounds ``(lo, hi)`` on one solve from ``q0``: a coordinate the loads dominate (its
    yardstick above its elastic stiffness: a free or soft pin) stays within ``BOX`` of where
    it starts, so the solver cannot wind it round to another local minimum a whole
    number of turns away (the load path takes steps far smaller than that); the others are
    free."""
    q0 = np.asarray(q0, dtype=float)
    loose = np.asarray(d) > np.asarray(elastic)
    lo, hi = np.full(q0.size, -np.inf), np.full(q0.size, np.inf)
    lo[loose], hi[loose] = q0[loose] - BOX, q0[loose] + BOX
    return lo, hi


def on_box(q, lo, hi):
    """Whether ``q`` ended on the bounds of :func:`step_box`: the solve found no minimum
    within them (an unbounded load, a free pin driven round by a moment), so it failed."""
    margin = 1e-6 * BOX
    return bool(np.any(q <= lo + margin) or np.any(q >= hi - margin))


def objective_scale(scale, d, elastic):
    """The scale of the solver's objective from the chain's ``scale``, the coordinates'
    yardsticks ``d`` and their elastic diagonal ``elastic``.

    The solver works on ``x_i = q_i sqrt(d_i / s)`` (a unit Hessian diagonal whatever ``s``)
    and stops on an absolute tolerance on ``dV/dx / s``, which is ``|g_i| / d_i`` times
    ``sqrt(d_i / s)``: a coordinate far softer than ``s`` would stop short of balance at its
    own yardstick. So ``s`` is raised to the largest yardstick of a coordinate the loads
    dominate (a chain of soft pins; without any elastic stiffness, free pins, whose
    ``scale`` is an arbitrary 1, it is the largest yardstick), and lowered to ``SPREAD``
    times the softest (a free pin beside a stiff flexure). Ordinary chains keep their
    elastic ``scale``.
    """
    d = np.asarray(d, dtype=float)
    top = float(np.max(d, initial=0.0))
    if top <= 0.0:
        return float(scale)
    elastic = np.asarray(elastic, dtype=float)
    loose = d > elastic
    if float(np.max(elastic, initial=0.0)) > 0.0:
        s = max(float(scale), float(np.max(d[loose], initial=0.0)))
    else:
        s = top
    # not the floor of a free coordinate that no load reaches
    reached = (elastic > 0) | (loose & (d > 1e-11 * float(np.max(d[loose], initial=0.0))))
    return min(s, SPREAD * float(np.min(d[reached]))) if np.any(reached) else s


#: The status of a solve whose scaling or bounds are not finite (overflowed numbers): IPOPT
#: is not called (it would assert on NaN bounds), the solve reports this instead.
NON_FINITE = "Invalid_Number_Detected"
#: Why numbers are not finite, and the fix.
OVERFLOW = ("the loads or dimensions overflow floating point (scale the problem, e.g. to "
            "nondimensional units)")


def critical_kind(mode, load_gradient, lam, scale):
    r"""``(kind, sensitivity)`` of a critical point (the stiffness singular) with critical
    mode ``mode`` and the load's generalised force ``load_gradient``
    (:math:`\partial_\lambda \nabla_q V`, with closures its part in their null space) at
    load factor ``lam``: a *bifurcation* where the load does no work along the mode
    (:math:`|\hat v \cdot \partial_\lambda \nabla V|` at most ``ORTHOGONALITY_TOL`` of
    :math:`|\partial_\lambda \nabla V|`, :math:`\hat v` of unit max-norm), else a
    *limit point* (a fold: the branch turns back in the load factor). The one rule of the
    continuation's critical points and of a load path's stall.

    >>> critical_kind(np.array([0.0, 1.0]), np.array([1.0, 0.0]), 2.0, 1.0)
    ('bifurcation', 0.0)
    >>> critical_kind(np.array([1.0, 1.0]), np.array([1.0, 0.0]), 2.0, 1.0)
    ('limit point', 1.0)
    """
    v = np.asarray(mode, dtype=float)
    gl = np.asarray(load_gradient, dtype=float)
    vh = v / max(np.max(np.abs(v)), 1e-300)
    a, b = abs(float(vh @ gl)), float(np.linalg.norm(gl))
    sens = a / b if b > 0 else 0.0
    if b == 0 or sens <= ORTHOGONALITY_TOL or a * abs(lam) <= 1e-12 * scale:
        return "bifurcation", sens
    return "limit point", sens


class Verdict(NamedTuple):
    """What the checks of one answer conclude: ``converged`` (an equilibrium, within the
    tolerances), ``stable`` (and a local minimum), the ``message`` (empty when all is well)
    and notes to add to the path's ``events``."""

    converged: bool
    stable: bool
    message: str
    events: tuple = ()


def verdict(check, failed, q):
    """The verdict on configuration ``q`` from its checks ``check`` (a :class:`Verification`)
    and ``failed``, the reason the solver path gave up (None if it did not)."""
    rel = check.relative
    converged = failed is None and bool(balanced(rel)) and all_finite(np.asarray(q, dtype=float))
    message = failed or ""
    if not math.isfinite(rel):
        converged = False
        message = ("the potential or its derivatives are not finite at the answer: "
                   + OVERFLOW + (f"; {failed}" if failed else ""))
    elif failed is None and not converged:
        message = (f"the gradient, {rel:.3g} rad at the coordinates' own stiffness, exceeds "
                   f"{GRADIENT_TOL:g}: not an equilibrium")
    elif failed is None and check.violation > FEASIBILITY_TOL:
        converged = False
        message = (f"the constraints are violated by {check.violation:.3g} (fraction of the "
                   f"mechanism's length, or rad), above {FEASIBILITY_TOL:g}: the closures "
                   "cannot all be met (an over-constrained or unassemblable loop?) or a "
                   "contact is penetrated")
    elif failed is None and check.note:
        converged = False
        message = check.note
    elif failed is None and check.warning:  # degenerate closures: the reactions are not
        converged = False                   # determined, the ones reported meaningless
        message = (f"{check.warning}; the answer's reactions cannot be trusted: remove the "
                   "redundant closure, or free what it locks (a pin or weld along an "
                   "inextensible strip at its straight span)")
    stable = bool(converged and check.stable)
    if converged and not stable:
        message = "the equilibrium is unstable (a saddle): the Hessian has a negative eigenvalue"
    events = []
    if converged and check.warning:
        events.append(check.warning)
    if converged and stable and check.neutral:
        events.append(NEUTRAL_EVENT)
    return Verdict(bool(converged), stable, message, tuple(events))
