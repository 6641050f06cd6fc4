"""Result objects of equilibria, and the one result contract every result class keeps.

Every result class of sc_casadi (:class:`EquilibriumResult`, :class:`SweepResult`,
``StiffnessResult``, ``BucklingResult``, ``CriticalPoint``, ``PathResult``, ``BatchResult``,
``ElasticaSolution``) has the same three attributes, with the same meaning:

``converged`` : bool
    The computation finished *and* its answer passed verification (gradient, constraints,
    root residuals): the numbers can be used. An unstable equilibrium is converged (it is
    a true equilibrium); its ``stable`` says it is not a minimum.
``status`` : str
    One word for the outcome: ``"ok"``, ``"unstable"`` (converged to a saddle or a
    maximum), or ``"failed"`` (not converged; ``message`` says why).
``message`` : str
    Empty when all is well; otherwise why the answer is not to be trusted or what is odd.

A class whose answers cannot be unstable (buckling loads, a critical point) only says
``"ok"`` or ``"failed"``. A batch (``BatchResult``) holds many cases: its ``converged`` and
``status`` are arrays with one entry per case, and its ``message`` summarises the cases that
are not ``"ok"``. Classes derive ``status`` from ``converged`` and ``stable`` through
:class:`Outcome`, so the word can never contradict the flags.

Solver trouble is reported in a result, never raised; exceptions are for invalid input only
(:class:`~sc_casadi.errors.ModelError`, :class:`~sc_casadi.errors.LoadError`, ...). The one
exception is the exact elastica (:mod:`sc_casadi.reference.elastica`), a reference that
either solves the shooting equation or raises ``ElasticaError``: every ``ElasticaSolution``
is converged.
"""

import functools
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..model.stress import flexure_stresses

__all__ = ["Outcome", "SolverReport", "EquilibriumResult", "SweepResult", "STATUSES",
           "equilibrium_entry"]

STATUSES = ("ok", "unstable", "failed")
# Points along each flexure of EquilibriumResult.shapes (ends included).
SHAPE_SAMPLES = 41


class Outcome:
    """The ``status`` word of the result contract, from ``converged`` and ``stable`` (a class
    without ``stable`` is never ``"unstable"``)."""

    @property
    def status(self) -> str:
        if not self.converged:
            return "failed"
        return "ok" if getattr(self, "stable", True) else "unstable"


@dataclass(frozen=True)
class SolverReport:
    """What the solver said, and what the verification found.

    Attributes
    ----------
    status : str
        The return status of the last solve: ``"Newton_Succeeded"`` where the compiled
        Newton path answered (:mod:`~sc_casadi.solve.newton`), else IPOPT's
        (``"Solve_Succeeded"``, ...).
    iterations : int
        Newton and IPOPT iterations, summed over all load steps (and tries).
    gradient_norm : float
        :math:`\\|\\nabla_q V\\|_\\infty` at the answer, in energy units per coordinate.
    relative_gradient_norm : float
        :math:`\\max_i |g_i| / d_i` with :math:`d_i` the coordinate's own stiffness (elastic, or
        the load's for a free or soft pin)
        (rad: how far each coordinate is from balance); verified below 1e-7.
    load_steps : int
        Number of accepted load steps (a Newton kernel call counts as one).
    method : str
        Which solver answered: ``"newton"`` (the compiled Newton path alone, every step),
        ``"ipopt"`` (IPOPT solved at least one step: asked for with ``method="ipopt"``, or
        the fallback where Newton failed) or ``"none"`` (nothing was solved: a failed
        sweep's later cases). The verification is the same whichever answered.
    """

    status: str
    iterations: int
    gradient_norm: float
    relative_gradient_norm: float
    load_steps: int = 1
    method: str = "ipopt"

    def as_dict(self):
        return {
            "status": self.status,
            "iterations": self.iterations,
            "gradient_norm": self.gradient_norm,
            "relative_gradient_norm": self.relative_gradient_norm,
            "load_steps": self.load_steps,
            "method": self.method,
        }


@dataclass(frozen=True)
class EquilibriumResult(Outcome):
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
        Eigenvalues of the tangent stiffness :math:`\\nabla^2_q V`, ascending (computed on
        first use: a solve decides ``stable`` by a factorisation).
    verification : Verification
        The post-solve checks the verdict was drawn from
        (:class:`~sc_casadi.solve.verify.Verification`).
    solver : SolverReport
    load_factor : float
    events : tuple of str
        Notes on the path: snap-throughs, saddles left along a mode, step cuts.
    message : str
        Empty when all is well; otherwise why the answer is not to be trusted.
    reactions : mapping of str to dict
        Per constraint of a :class:`~sc_casadi.model.mechanism.Mechanism`, the force it applies,
        from IPOPT's multipliers (see :mod:`sc_casadi.solve.constrained`); empty without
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
    verification: object = field(repr=False)
    solver: SolverReport
    events: tuple = ()
    message: str = ""
    reactions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @property
    def flexures(self):
        """``{flexure name: FlexureStress}``: curvature, strain, stress and safety factor of
        every flexure (:mod:`sc_casadi.model.stress`)."""
        return flexure_stresses(self.chain, self.q)

    def shapes(self, num=SHAPE_SAMPLES):
        """The sampled centre line of every flexure in the world frame, for CAD and plots.

        Returns ``{flexure name: {"s", "x", "y", "angle", "curvature", "stress"}}`` of arrays
        (arc length from the flexure's base, position, tangent angle [rad], signed curvature,
        signed stress ``E c kappa`` or None without a section); the smooth curvature model
        at ``num`` points evenly spaced in ``s``, the discrete and PRBM models at the ends of
        their rigid pieces.
        """
        out = {}
        for e, prox in zip(self.chain.elements, self.chain.proximal_frames()):
            if e.kind != "flexure":
                continue
            q = np.asarray(self.q[e.name], dtype=float)
            base = self.frames[prox]
            xs, ys = e.shape(q, num)
            if e.model == "smooth_curvature":
                s = np.linspace(0.0, e.length, len(xs))
                local = e.angle(q, s)
            else:
                s = np.r_[0.0, np.cumsum(np.hypot(np.diff(xs), np.diff(ys)))]
                seg = np.arctan2(np.diff(ys), np.diff(xs))
                local = np.r_[seg, seg[-1:]]  # each vertex takes the piece after it
            c, sn = math.cos(base.angle), math.sin(base.angle)
            kappa = e.curvature(q, s)
            stress = e.E * e.c * kappa if e.E is not None and e.c is not None else None
            out[e.name] = {"s": s, "x": base.x + c * xs - sn * ys,
                           "y": base.y + sn * xs + c * ys, "angle": base.angle + local,
                           "curvature": kappa, "stress": stress}
        return out

    @functools.cached_property
    def eigenvalues(self):
        return self.verification.spectrum()

    @property
    def min_eigenvalue(self):
        return float(self.eigenvalues[0]) if self.eigenvalues.size else math.inf

    def as_dict(self, **told):
        """A JSON-ready dict in the layout of ``results.json``: :func:`equilibrium_entry`;
        ``told``: keywords of it given in place of this result's own (the contact solver's
        answer told in the terms of the mechanism given, :meth:`ContactResult.as_dict`)."""
        none = not self.eigenvalues.size
        why = ("the chain has no joint coordinates" if not self.q_vector.size else
               "the tangent stiffness could not be evaluated")
        return equilibrium_entry(**{**dict(
            converged=self.converged, stable=self.stable, load_factor=self.load_factor,
            energy=self.energy, elastic_energy=self.elastic_energy,
            min_eigenvalue=None if none else self.min_eigenvalue,
            q={k: v.tolist() for k, v in self.q.items()},
            frames={k: v.as_dict() for k, v in self.frames.items()},
            points={k: v.as_dict() for k, v in self.points.items()},
            flexures={k: v.as_dict() for k, v in self.flexures.items()},
            solver=self.solver.as_dict(), events=self.events, message=self.message,
            reactions={k: dict(v) for k, v in self.reactions.items()},
            null_reasons={"min_eigenvalue": why} if none else None), **told})


def equilibrium_entry(*, converged, stable, load_factor, energy, elastic_energy,
                      min_eigenvalue, q, frames, points, flexures, solver, events=(),
                      message="", reactions=None, null_reasons=None):
    """The ``equilibrium`` entry of results.json, the one place its keys and their order
    are written: from :meth:`EquilibriumResult.as_dict` and from the batch path's columns
    alike (:func:`~sc_casadi.scenario.batchrun.sweep_cases`).

    ``q``, ``frames``, ``points``, ``flexures``, ``solver`` (:meth:`SolverReport.as_dict`)
    and ``reactions`` are JSON-ready already (``{name: list or dict}``); ``reactions`` and
    ``null_reasons`` are written only when not empty.

    Examples
    --------
    >>> entry = equilibrium_entry(
    ...     converged=True, stable=True, load_factor=1.0, energy=-0.5, elastic_energy=0.5,
    ...     min_eigenvalue=1.0, q={"beam": [0.1]}, frames={}, points={}, flexures={},
    ...     solver=SolverReport("Newton_Succeeded", 3, 1e-12, 1e-12, 1, "newton").as_dict())
    >>> list(entry)[:4], entry["solver"]["method"]
    (['type', 'converged', 'stable', 'load_factor'], 'newton')
    """
    out = {
        "type": "equilibrium",
        "converged": converged,
        "stable": stable,
        "load_factor": load_factor,
        "energy": energy,
        "elastic_energy": elastic_energy,
        "min_eigenvalue": min_eigenvalue,
        "q": q,
        "frames": frames,
        "points": points,
        "flexures": flexures,
        "solver": solver,
        "events": list(events),
        "message": message,
    }
    if reactions:
        out["reactions"] = reactions
    if null_reasons:
        out["null_reasons"] = null_reasons
    return out


@dataclass(frozen=True)
class SweepResult(Outcome):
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

    @property
    def stable(self):
        return all(c.stable for c in self.cases)

    @property
    def message(self):
        """The first failing case's reason (empty when every case converged)."""
        bad = next((c for c in self.cases if not c.converged), None)
        if bad is None:
            return ""
        return f"load factor {bad.load_factor:.6g}: {bad.message or 'did not converge'}"

    def as_dict(self):
        return {
            "type": "sweep",
            "converged": self.converged,
            "load_factors": list(self.load_factors),
            "cases": [c.as_dict() for c in self.cases],
        }
