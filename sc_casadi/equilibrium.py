r"""Static equilibrium: the minimum of total potential energy, by IPOPT.

Equilibrium is a stationary point of the total potential (see :mod:`sc_casadi.loads`)

.. math::

    \nabla_q V(q; \lambda) = \nabla U(q) - J(q)^T f\,\lambda - \ldots = 0 ,

and a *stable* one is a local minimum, :math:`\nabla^2_q V \succ 0`. The problem is built
once per chain and load *structure* as an ``nlpsol`` with CasADi's exact gradient and
Hessian; geometry, stiffness and load values (scaled by the load factor :math:`\lambda`)
are parameters, so every load case reuses the same compiled solver.

By default the answer is the branch reached by *loading the mechanism from rest*: the
load factor grows from 0 to 1 in steps that adapt (they shrink when IPOPT fails or the
configuration jumps, grow when it goes smoothly). A step that lands on a saddle is left
along the unstable mode. With ``initial`` the solver starts from that guess at full load,
which selects another stable branch.

Every answer is verified after the solve: IPOPT's status, the gradient norm relative to
the mechanism's stiffness, and the eigenvalues of the Hessian (``stable``).

Examples
--------
>>> from sc_casadi import Chain, Flexure, Point, Force, solve_equilibrium
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)],
...               points={"tip": Point("beam", (0.0, 0.0))})
>>> res = solve_equilibrium(chain, [Force("tip", (0.0, 1e-3))])
>>> res.converged, res.stable, round(res.points["tip"].y / (1e-3 / 3), 4)
(True, True, 1.0)
"""

import math
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np

from .errors import ModelError
from .loads import check_loads, load_potential, load_structure, load_values

__all__ = [
    "EquilibriumProblem",
    "EquilibriumResult",
    "SolverReport",
    "SweepResult",
    "solve_equilibrium",
    "sweep_equilibrium",
    "DEFAULT_IPOPT_OPTIONS",
]

DEFAULT_IPOPT_OPTIONS = {
    "tol": 1e-12,
    "acceptable_tol": 1e-9,
    "max_iter": 200,
    "print_level": 0,
    "sb": "yes",
}

# Verification thresholds, per coordinate: the gradient divided by the coordinate's own
# elastic stiffness (rad), and eigenvalues of K relative to the elastic diagonal.
GRADIENT_TOL = 1e-7
# Largest constraint violation of a converged constrained answer (fraction of the
# mechanism's length for positions, rad for angles).
FEASIBILITY_TOL = 1e-8
EIGEN_TOL = 1e-9
# A load step whose frames move more than this (rad, or fraction of the chain length)
# is retried with a smaller step: it may have jumped to another branch.
MAX_STEP_MOTION = 0.35
MIN_STEP = 1.0 / 4096
MAX_STEPS = 2000


@dataclass(frozen=True)
class SolverReport:
    """What the solver said, and what the verification found.

    Attributes
    ----------
    status : str
        IPOPT's return status of the last solve (``"Solve_Succeeded"``, ...).
    iterations : int
        IPOPT iterations, summed over all load steps.
    gradient_norm : float
        :math:`\\|\\nabla_q V\\|_\\infty` at the answer, in energy units per coordinate.
    relative_gradient_norm : float
        :math:`\\max_i |g_i| / d_i` with :math:`d_i` the coordinate's own elastic stiffness
        (rad: how far each coordinate is from balance); verified below 1e-7.
    load_steps : int
        Number of accepted load steps.
    """

    status: str
    iterations: int
    gradient_norm: float
    relative_gradient_norm: float
    load_steps: int = 1

    def as_dict(self):
        return {
            "status": self.status,
            "iterations": self.iterations,
            "gradient_norm": self.gradient_norm,
            "relative_gradient_norm": self.relative_gradient_norm,
            "load_steps": self.load_steps,
        }


@dataclass(frozen=True)
class EquilibriumResult:
    """An equilibrium of a loaded chain, verified.

    Attributes
    ----------
    q : mapping of str to ndarray
        Generalized coordinates per joint name.
    q_vector : ndarray
        The same, stacked in chain order.
    frames, points : mapping of str to Pose
        World pose of every frame and named point (a point's angle is its frame's).
    energy, elastic_energy : float
        Total potential :math:`V` and elastic energy :math:`U`.
    converged : bool
        IPOPT succeeded and the verified gradient norm is below tolerance.
    stable : bool
        Every eigenvalue of the Hessian is positive (relative to the stiffness scale).
    eigenvalues : ndarray
        Eigenvalues of the tangent stiffness :math:`\\nabla^2_q V`, ascending.
    solver : SolverReport
    load_factor : float
    events : tuple of str
        Notes on the path: snap-throughs, saddles left along a mode, step cuts.
    message : str
        Empty when all is well; otherwise why the answer is not to be trusted.
    reactions : mapping of str to dict
        Per constraint of a :class:`~sc_casadi.mechanism.Mechanism`, the force it applies,
        from IPOPT's multipliers (see :mod:`sc_casadi.constrained`); empty without
        constraints. For a constrained equilibrium ``eigenvalues`` are those of the Hessian
        of the Lagrangian on the constraints' null space.
    """

    chain: object = field(repr=False)
    loads: tuple = field(repr=False)
    load_factor: float
    q: MappingProxyType
    q_vector: np.ndarray = field(repr=False)
    frames: MappingProxyType = field(repr=False)
    points: MappingProxyType
    energy: float
    elastic_energy: float
    converged: bool
    stable: bool
    eigenvalues: np.ndarray = field(repr=False)
    solver: SolverReport
    events: tuple = ()
    message: str = ""
    reactions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @property
    def min_eigenvalue(self):
        return float(self.eigenvalues[0]) if self.eigenvalues.size else math.inf

    def as_dict(self):
        """A JSON-ready dict in the layout of ``results.json``."""
        out = {
            "type": "equilibrium",
            "converged": self.converged,
            "stable": self.stable,
            "load_factor": self.load_factor,
            "energy": self.energy,
            "elastic_energy": self.elastic_energy,
            "min_eigenvalue": self.min_eigenvalue if self.eigenvalues.size else None,
            "q": {k: v.tolist() for k, v in self.q.items()},
            "frames": {k: v.as_dict() for k, v in self.frames.items()},
            "points": {k: v.as_dict() for k, v in self.points.items()},
            "solver": self.solver.as_dict(),
            "events": list(self.events),
            "message": self.message,
        }
        if self.reactions:
            out["reactions"] = {k: dict(v) for k, v in self.reactions.items()}
        if not self.eigenvalues.size:
            why = ("the chain has no joint coordinates" if not self.q_vector.size else
                   "the tangent stiffness could not be evaluated")
            out["null_reasons"] = {"min_eigenvalue": why}
        return out


class CachedProblem:
    """Built once per chain structure, load structure and solver options (``of``)."""

    _cache = {}  # each subclass keeps its own

    @classmethod
    def of(cls, chain, loads, options=None):
        """The cached problem for this chain structure, load structure and options."""
        opts = dict(DEFAULT_IPOPT_OPTIONS)
        opts.update(options or {})
        key = (chain.structure(), load_structure(loads), tuple(sorted(opts.items())))
        if key not in cls._cache:
            cls._cache[key] = cls(chain, loads, opts)
        return cls._cache[key]

    def reactions(self, q, p, lv, scale):
        """Constraint forces at ``q`` (none without constraints)."""
        return {}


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

    _cache = {}

    def __init__(self, chain, loads, ipopt_options):
        check_loads(loads, chain)
        self.model = model = chain.model()
        nl = load_values(loads).size
        q, p = model.q, model.p
        lv = ca.SX.sym("loads", nl)
        scale = ca.SX.sym("scale")
        work = load_potential(loads, model, lv)
        v = model.energy + work
        grad = ca.gradient(v, q)
        k_el = ca.hessian(model.energy, q)[0]
        k_load = ca.hessian(work, q)[0] if nl else ca.SX(chain.nq, chain.nq)
        ins, names = [q, p, lv], ["q", "p", "loads"]
        self.potential = ca.Function("potential", ins, [v, model.energy], names, ["V", "U"])
        self.gradient = ca.Function("gradient", ins, [grad], names, ["grad"])
        self.hessian = ca.Function("hessian", ins, [k_el + k_load], names, ["K"])
        self.stiffness = ca.Function(
            "stiffness", ins, [k_el + k_load, k_el, k_load], names, ["K", "K_elastic", "K_load"]
        )
        # Each coordinate's own elastic stiffness d_i = K_el[i, i] (constant for every joint
        # model here): the yardstick of the checks, and the variable scaling of the solver,
        # x_i = q_i sqrt(d_i / s), which gives the elastic Hessian a unit diagonal so a soft
        # joint beside a stiff one converges as tightly as the stiff one.
        d = coordinate_stiffness(ca.diag(k_el), scale)
        w = ca.sqrt(d / scale)
        self.weights = ca.Function("coordinate_weights", [q, p, scale], [w, d],
                                   ["q", "p", "scale"], ["w", "d"])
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

    @property
    def solver(self):
        """The IPOPT ``nlpsol``, built on first use (stiffness and buckling never need it)."""
        if self._solver is None:
            opts = {"ipopt." + k: val for k, val in self._ipopt_options.items()}
            opts.update({"print_time": False, "error_on_fail": False})
            self._solver = ca.nlpsol("equilibrium", "ipopt", self._nlp, opts)
        return self._solver

    # -- one solve ---------------------------------------------------------------------
    def minimise(self, q0, p, lv, scale):
        """One IPOPT solve from ``q0``: ``(q, status, iterations, success)``."""
        q0 = np.asarray(q0, dtype=float)
        w = np.array(self.weights(q0, p, scale)[0]).ravel()
        sol = self.solver(x0=q0 * w, p=np.concatenate([p, lv, [scale], w, self._extra(p)]),
                          **self._bounds())
        stats = self.solver.stats()
        q = np.array(sol["x"]).ravel() / w
        ok = bool(stats.get("success", False)) and np.all(np.isfinite(q))
        self._solved(q, sol, scale, p)
        return q, stats.get("return_status", "unknown"), int(stats.get("iter_count", 0)), ok

    def _bounds(self):
        """Constraint bounds of the NLP (none here; see the constrained problem)."""
        return {}

    def _extra(self, p):
        """Further NLP parameters after the weights (none here)."""
        return np.zeros(0)

    def _solved(self, q, sol, scale, p):
        """Hook after each solve (the constrained problem keeps its multipliers)."""

    def projection(self, q, p, lv, scale):
        """``(K, Z)``: the tangent stiffness and a basis of the allowed motions (None: all)."""
        return np.array(self.hessian(q, p, lv), dtype=float), None

    def verify(self, q, p, lv, scale, eigenvalues=True):
        """The post-solve checks (:class:`Verification`), per coordinate.

        Without ``eigenvalues`` (the checks after each load step) definiteness is decided by
        Cholesky factorisations, and the eigen-decomposition runs only to find the mode of a
        saddle.

        The gradient is measured as ``max |g_i| / d_i`` (rad: how far the coordinate is from
        balance at its own stiffness) and stability by the eigenvalues of
        ``D^-1/2 K D^-1/2`` (the fraction of each coordinate's elastic stiffness left), so a
        stiff joint cannot mask a soft one; the reported eigenvalues are those of ``K``.
        """
        m = self._measures(q, p, lv, scale)
        if m is None:  # loads or dimensions beyond floating point: nothing can be verified
            return _UNVERIFIABLE
        g, gnorm, rel, k, d = m
        if not g.size:
            return Verification(gnorm, rel, True, False, np.zeros(0), None)
        s = 1.0 / np.sqrt(d)
        ks = k * s[:, None] * s[None, :]
        if not eigenvalues and _definite(ks, EIGEN_TOL):
            return Verification(gnorm, rel, True, False, np.zeros(0), None)
        try:
            mu, u = np.linalg.eigh(ks)
            w = np.linalg.eigvalsh(k) if eigenvalues else np.zeros(0)
        except np.linalg.LinAlgError:  # entries near overflow: nothing can be verified
            return _UNVERIFIABLE
        stable = bool(mu[0] > -EIGEN_TOL)
        neutral = bool(abs(mu[0]) <= EIGEN_TOL)
        return Verification(gnorm, rel, stable, neutral, w, None if stable else s * u[:, 0],
                            float(mu[0]))

    def check(self, q, p, lv, scale):
        """``(gradient_norm, relative, eigenvalues of K ascending, eigenvectors)``; the
        relative gradient per coordinate, as in :meth:`verify`."""
        m = self._measures(q, p, lv, scale)
        if m is None:
            return math.inf, math.inf, np.full(self.nq, np.nan), np.zeros((self.nq, self.nq))
        _, gnorm, rel, k, _ = m
        if not k.size:
            return gnorm, rel, np.zeros(0), np.zeros((0, 0))
        try:
            w, vec = np.linalg.eigh(k)
        except np.linalg.LinAlgError:  # entries near overflow: nothing can be verified
            return math.inf, math.inf, np.full(self.nq, np.nan), np.zeros((self.nq, self.nq))
        return gnorm, rel, w, vec

    def _measures(self, q, p, lv, scale):
        """``(g, max |g|, max |g_i| / d_i, symmetric K, d)``, or None if not finite."""
        g = np.array(self.gradient(q, p, lv)).ravel()
        k = np.array(self.hessian(q, p, lv))
        if not (np.all(np.isfinite(g)) and np.all(np.isfinite(k))):
            return None
        d = np.array(self.weights(q, p, scale)[1]).ravel()
        gnorm = float(np.max(np.abs(g))) if g.size else 0.0
        rel = float(np.max(np.abs(g) / d)) if g.size else 0.0
        return g, gnorm, rel, 0.5 * (k + k.T), d


@dataclass(frozen=True)
class Verification:
    """The post-solve checks of one configuration.

    ``eigenvalues`` are those of the tangent stiffness where they were computed (empty when
    definiteness was decided by a Cholesky factorisation instead); ``mode`` is the most
    unstable direction when one is known; ``margin`` the smallest eigenvalue of
    ``D^-1/2 K D^-1/2`` (each coordinate's elastic stiffness ``d_i``) where computed.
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


_UNVERIFIABLE = Verification(math.inf, math.inf, False, False, np.zeros(0), None)


def _definite(a, margin):
    """Is the symmetric ``a - margin I`` positive definite (a Cholesky factorisation)?"""
    try:
        np.linalg.cholesky(a - margin * np.eye(a.shape[0]))
    except np.linalg.LinAlgError:
        return False
    return True


def coordinate_stiffness(diag, scale):
    """Each coordinate's elastic stiffness; a free one (a pin without spring) counts as the
    chain's stiffness scale, so its checks stay meaningful."""
    return ca.if_else(diag > 1e-12 * scale, diag, scale)


def _motion(model, qa, qb, p, length):
    """How far the frames moved between two configurations (rad, or fraction of length)."""
    fa = np.array(model.kinematics(qa, p)[0])
    fb = np.array(model.kinematics(qb, p)[0])
    d = np.abs(fa - fb)
    return float(max(np.max(d[2]), np.max(d[:2]) / length))


FORMULATIONS = ("auto", "nested", "sparse")
# Above this many elements or coordinates "auto" picks the sparse formulation (measured
# crossover, benchmarks/scaling.py): nested Hessians of long chains are dense.
SPARSE_ABOVE = 24
SPARSE_ABOVE_NQ = 64


def is_long(chain):
    """Whether ``formulation="auto"`` takes the sparse formulation for ``chain``: many
    elements, or many coordinates spread over several joints (one joint's own Hessian is
    dense in either formulation, so a single finely divided flexure stays nested). Only
    serial chains have a sparse formulation."""
    if not chain.serial:
        return False
    return len(chain.elements) > SPARSE_ABOVE or (chain.nq > SPARSE_ABOVE_NQ
                                                  and len(chain.joints) > 1)


def problem_for(chain, loads, options=None, formulation="auto"):
    """The compiled problem of ``chain`` and ``loads`` in the chosen formulation."""
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, "
                         f"got {formulation!r}")
    gravity = any(getattr(load, "kind", "") == "gravity" for load in loads)
    if formulation == "auto":
        formulation = "sparse" if is_long(chain) and not gravity else "nested"
    if formulation == "sparse":
        if not chain.serial:
            raise ModelError("the sparse formulation takes a serial Chain; a Mechanism (tree, "
                             "springs, constraints) is solved nested: use formulation='auto'")
        if gravity:
            raise ModelError("the sparse formulation has no gravity yet; use "
                             "formulation='nested' (or 'auto') with a Gravity load")
        from .sparse import SparseEquilibriumProblem

        return SparseEquilibriumProblem.of(chain, loads, options)
    if chain.constraints:
        from .constrained import ConstrainedProblem

        return ConstrainedProblem.of(chain, loads, options)
    return EquilibriumProblem.of(chain, loads, options)


def solve_equilibrium(chain, loads=(), *, initial=None, load_steps=None, load_factor=1.0,
                      options=None, formulation="auto"):
    """Find the stable equilibrium of ``chain`` under ``loads``.

    Parameters
    ----------
    chain : Chain
    loads : sequence of Force, Moment, Tendon
    initial : mapping of str to sequence, optional
        Start guess per joint name (missing joints start at rest). With ``initial`` and no
        ``load_steps`` the solver starts there at full load.
    load_steps : int, optional
        Fixed number of equal load increments (instead of the adaptive default).
    load_factor : float, default 1
        Multiplies every load value.
    options : dict, optional
        IPOPT options (without the ``ipopt.`` prefix), e.g. ``{"max_iter": 50}``.
    formulation : {"auto", "nested", "sparse"}
        ``"nested"``: frame poses as functions of ``q`` (dense Hessian, best for short
        chains); ``"sparse"``: poses as variables with joint constraints (banded KKT,
        linear cost in chain length, see :mod:`sc_casadi.sparse`). ``"auto"`` picks sparse
        for chains of more than 24 elements, or more than 64 coordinates in several joints.

    Returns
    -------
    EquilibriumResult
        Check ``converged`` and ``stable``; ``message`` says what went wrong, if anything.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Moment, solve_equilibrium
    >>> import math
    >>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=1)])
    >>> res = solve_equilibrium(chain, [Moment("beam", math.pi / 2)])
    >>> round(res.frames["beam"].angle_deg, 6)
    90.0
    """
    path = _Path(chain, loads, options, formulation=formulation)
    if load_steps is not None and (isinstance(load_steps, bool) or int(load_steps) != load_steps
                                   or not 1 <= load_steps <= MAX_STEPS):
        raise ModelError(f"load_steps must be a whole number from 1 to {MAX_STEPS}, "
                         f"got {load_steps!r}")
    load_factor = float(load_factor)
    if initial is not None:
        path.q = chain.stack(initial)
        if load_steps is None:
            path.accept(path.settle(path.q, load_factor), load_factor)
            if not path.ok:
                path.failed = "IPOPT did not converge from the initial guess at full load"
            return path.result(load_factor)
    if load_steps is not None:
        for lam in np.linspace(0.0, load_factor, int(load_steps) + 1)[1:]:
            path.accept(path.settle(path.q, lam), lam)
            if not path.ok:
                path.failed = f"IPOPT did not converge at load factor {lam:.6g}"
                break
        return path.result(load_factor)
    path.advance(load_factor)
    return path.result(load_factor)


class _Path:
    """Equilibria of one chain and load pattern along the load factor (internal state)."""

    def __init__(self, chain, loads, options=None, q=None, lam=0.0, formulation="auto"):
        self.chain, self.loads = chain, tuple(loads)
        self.problem = problem_for(chain, self.loads, options, formulation)
        self.p = chain.parameters()
        self.v = load_values(self.loads)
        self.scale = chain.stiffness_scale()
        self.length = chain.characteristic_length()
        self.q = chain.rest() if q is None else np.asarray(q, dtype=float)
        self.lam = float(lam)
        self.events, self.iterations, self.status, self.steps = [], 0, "not started", 0
        self.failed, self.ok, self.pending = None, True, None

    def settle(self, q, lam):
        """Solve at load factor ``lam`` from ``q``; leave a saddle along its unstable mode.

        Sets ``self.ok`` and returns the new coordinates (``self.q`` is not changed).
        """
        problem, p, lv, scale = self.problem, self.p, self.v * lam, self.scale
        self.pending = None
        qn, self.status, it, self.ok = problem.minimise(q, p, lv, scale)
        self.iterations += it
        if not self.ok:
            return qn
        check = problem.verify(qn, p, lv, scale, eigenvalues=False)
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
                qt, st, it, okt = problem.minimise(trial, p, lv, scale)
                self.iterations += it
                if okt:
                    e = float(problem.potential(qt, p, lv)[0])
                    if best is None or e < best[0] - 1e-12 * scale:
                        best = (e, qt, st)
            if best is not None:
                self.pending = (f"left a saddle along its unstable mode at load factor "
                                f"{lam:.6g}")
                qn, self.status = best[1], best[2]
        return qn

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

    def accept(self, q, lam):
        """Take ``q`` at ``lam`` as the path's new point, with the note of its solve."""
        self.q, self.lam, self.steps = q, lam, self.steps + 1
        if self.pending:
            self.events.append(self.pending)
        self.pending = None

    def advance(self, target):
        """Follow the branch from ``self.lam`` to ``target`` with adaptive steps."""
        span = target - self.lam
        if span == 0.0:
            if self.steps == 0:  # nothing to step: still solve once, from rest or the guess
                self.accept(self.settle(self.q, target), target)
                if not self.ok:
                    self.failed = f"IPOPT did not converge at load factor {target:.6g}"
            return
        frac, dfrac = 0.0, 0.25
        start = self.lam
        while frac < 1.0 and self.failed is None:
            if self.steps >= MAX_STEPS:
                self.failed = f"load stepping needed more than {MAX_STEPS} steps"
                break
            trial = min(1.0, frac + dfrac)
            lam = start + trial * span
            qn = self.settle(self.q, lam)
            moved = _motion(self.problem.model, self.q, qn, self.p, self.length) \
                if self.ok else math.inf
            if self.ok and (moved <= MAX_STEP_MOTION or dfrac <= MIN_STEP):
                if moved > MAX_STEP_MOTION:
                    self._snap(lam)
                frac = trial
                self.accept(qn, lam)
                if moved < MAX_STEP_MOTION / 3:
                    dfrac = min(2 * dfrac, 0.5)
            elif dfrac > MIN_STEP:
                dfrac /= 2
            else:
                self.failed = (f"load stepping stalled at load factor {self.lam:.6g}: IPOPT "
                               f"({self.status}) could not take a step of {dfrac * span:.2g}")

    def result(self, lam):
        return _result(self.chain, self.loads, self.problem, self.q, self.p, self.v * lam,
                       self.scale, lam, self.status, self.iterations, self.steps,
                       list(self.events), self.failed)


def sweep_equilibrium(chain, loads, load_factors, *, initial=None, options=None,
                      formulation="auto", progress=None):
    """Equilibria at a sequence of load factors, following the branch from one to the next.

    The path starts from rest (or from ``initial`` at the first factor) and each case is
    reached from the previous one by adaptive load steps, so a sweep traces the
    force-deflection curve a user sees when loading the mechanism slowly.

    ``progress``, if given, is called as ``progress(index, case)`` after each case (a
    progress bar, a log line, a cancel check that raises).

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Point, Force, sweep_equilibrium
    >>> chain = Chain([Flexure("beam", length=1.0, EI=1.0)],
    ...               points={"tip": Point("beam", (0.0, 0.0))})
    >>> sw = sweep_equilibrium(chain, [Force("tip", (0.0, 1.0))], [0.0, 0.5, 1.0])
    >>> [round(c.points["tip"].y, 4) for c in sw.cases]
    [0.0, 0.1621, 0.3017]
    """
    factors = [float(f) for f in load_factors]
    if not factors:
        raise ModelError("a sweep needs at least one load factor")
    path = _Path(chain, loads, options, formulation=formulation)
    cases = []
    if initial is not None:
        path.q, path.lam = chain.stack(initial), factors[0]
    for i, lam in enumerate(factors):
        path.events, path.steps, path.iterations = [], 0, 0
        if path.failed is None:
            path.advance(lam)
        cases.append(path.result(lam))
        if progress is not None:
            progress(i, cases[-1])
    return SweepResult(tuple(factors), tuple(cases))


@dataclass(frozen=True)
class SweepResult:
    """Equilibria along a load-factor sweep.

    Attributes
    ----------
    load_factors : tuple of float
    cases : tuple of EquilibriumResult
        One per load factor; once a case fails the rest report the same failure.
    """

    load_factors: tuple
    cases: tuple

    @property
    def converged(self):
        return all(c.converged for c in self.cases)

    def as_dict(self):
        return {
            "type": "sweep",
            "converged": self.converged,
            "load_factors": list(self.load_factors),
            "cases": [c.as_dict() for c in self.cases],
        }


def _result(chain, loads, problem, q, p, lv, scale, load_factor, status, iterations, steps,
            events, failed):
    check = problem.verify(q, p, lv, scale)
    gnorm, rel, w = check.gradient_norm, check.relative, check.eigenvalues
    frames, points, _ = problem.model.evaluate(q, p)
    energy, elastic = (float(x) for x in problem.potential(q, p, lv))
    converged = failed is None and rel <= GRADIENT_TOL and np.all(np.isfinite(q))
    message = failed or ""
    if not math.isfinite(rel):
        converged = False
        message = ("the potential or its derivatives are not finite at the answer: the loads "
                   "or dimensions overflow floating point (scale the problem, e.g. to "
                   "nondimensional units)" + (f"; {failed}" if failed else ""))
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
    stable = bool(converged and check.stable)
    if converged and not stable:
        message = "the equilibrium is unstable (a saddle): the Hessian has a negative eigenvalue"
    if converged and check.warning:
        events.append(check.warning)
    if converged and stable and check.neutral:
        events.append("neutrally stable: the Hessian is singular (a free mechanism or a "
                      "critical point)")
    return EquilibriumResult(
        chain=chain,
        loads=loads,
        load_factor=float(load_factor),
        q=MappingProxyType(chain.split(q)),
        q_vector=q,
        frames=MappingProxyType(frames),
        points=MappingProxyType(points),
        energy=energy,
        elastic_energy=elastic,
        converged=bool(converged),
        stable=stable,
        eigenvalues=w,
        solver=SolverReport(status, iterations, gnorm, rel, steps),
        events=tuple(events),
        message=message,
        reactions=MappingProxyType(problem.reactions(q, p, lv, scale)),
    )
