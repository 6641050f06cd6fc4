r"""What a design is asked and what it answers: variables, targets, and the result types.

A :class:`Variable` is one number :math:`d_i` of the design vector (named as
:mod:`~sc_casadi.analysis.design.names` says) within :math:`d_{lo,i} \le d_i \le d_{hi,i}`.
A :class:`Target` is a goal on a quantity (:mod:`~sc_casadi.analysis.design.quantities`)
over the load cases: an equality :math:`y_k = y^*`, a bound
:math:`y_{lo} \le y_k \le y_{hi}`, or a least-squares fit to one value per case,

.. math::

    \frac{w}{K} \sum_{k=1}^{K} \left(\frac{y_k - y_k^*}{\max_k |y_k^*|}\right)^2

added to the objective. What the optimum gives each target is a :class:`TargetReport`
(its ``miss``, :func:`target_miss`: the largest distance to the goal), and the whole answer a
:class:`DesignResult`.
"""

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ...errors import ModelError
from ...model.assembly import Assembly
from ...solve.result import Outcome
from .names import is_stress

__all__ = ["Variable", "Target", "TargetReport", "DesignResult", "as_variables",
           "objective_terms", "goal_text", "goal_of", "target_miss", "TINY"]

#: The least yardstick of a goal (a fit's reference size, a quantity's allowed change).
TINY = 1e-300


@dataclass(frozen=True)
class Variable:
    """A design variable: the number ``name`` (a parameter, a load value, or a section's
    ``elements.F.thickness`` / ``.width``) within ``[lower, upper]``, starting at ``initial``
    (default: its value in the model or the loads). ``tied`` names further numbers that
    take the same value (both flexures of a parallel guide: one length)."""

    name: str
    lower: float = -math.inf
    upper: float = math.inf
    initial: float | None = None
    tied: tuple = ()

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ModelError(f"a design variable's name must be a str, got {self.name!r}")
        lo, hi = float(self.lower), float(self.upper)
        if math.isnan(lo) or math.isnan(hi) or lo > hi:
            raise ModelError(f"variable {self.name!r}: bounds [{lo:.6g}, {hi:.6g}] are empty; "
                             "give lower <= upper")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "tied", tuple(self.tied))
        if not all(isinstance(n, str) for n in self.tied):
            raise ModelError(f"variable {self.name!r}: tied names must be str")

    @property
    def names(self):
        """The variable's own name and the names tied to it."""
        return (self.name,) + self.tied


@dataclass(frozen=True)
class Target:
    """A goal on a quantity (:mod:`~sc_casadi.analysis.design.quantities`): ``kind`` is
    ``"equal"`` (``value``), ``"bound"`` (``lower`` and/or ``upper``) or ``"fit"``
    (``values``, one per load case: the sum of squared misses, relative to the largest
    ``|value|``, joins the objective times ``weight``). ``case`` selects one load case
    (default every case)."""

    quantity: object
    kind: str = "equal"
    value: float | None = None
    lower: float | None = None
    upper: float | None = None
    values: tuple | None = None
    case: int | None = None
    weight: float = 1.0
    label: str | None = None

    def __post_init__(self):
        if is_stress(self.quantity) and (self.kind != "bound" or self.lower is not None
                                          or self.upper is None or self.upper <= 0):
            raise ModelError(f"{self.name!r}: a stress is a bound with a positive upper value "
                             "only (Target.bound('flexures.F.max_stress', upper=sigma); in a "
                             "scenario max:): the maximum stress is not smooth")

    @classmethod
    def equal(cls, quantity, value, case=None, label=None):
        """``quantity == value``."""
        return cls(quantity, "equal", value=float(value), case=case, label=label)

    @classmethod
    def bound(cls, quantity, lower=None, upper=None, case=None, label=None):
        """``lower <= quantity <= upper`` (either may be None)."""
        if lower is None and upper is None:
            raise ModelError(f"bound on {quantity!r}: give lower, upper or both")
        return cls(quantity, "bound", lower=None if lower is None else float(lower),
                   upper=None if upper is None else float(upper), case=case, label=label)

    @classmethod
    def fit(cls, quantity, values, weight=1.0, label=None):
        """Least squares of ``quantity`` in case ``k`` against ``values[k]``."""
        return cls(quantity, "fit", values=tuple(float(v) for v in values), weight=weight,
                   label=label)

    @property
    def name(self):
        if self.label is not None:
            return self.label
        q = self.quantity if isinstance(self.quantity, str) else getattr(
            self.quantity, "__name__", "callable")
        return q if self.case is None else f"cases.{self.case}.{q}"


@dataclass(frozen=True)
class TargetReport:
    """What the optimum gives a target: ``achieved`` (per load case it applies to,
    ``cases``), ``multiplier`` (IPOPT's, per row, in objective units per unit of the
    quantity: the objective's sensitivity to the goal, with sign; None for a fit),
    ``active`` (a bound met with equality, or an equality) and ``miss`` (the largest
    distance to the goal); ``target`` is the :class:`Target` itself."""

    name: str
    kind: str
    goal: object
    cases: tuple
    achieved: tuple
    multiplier: tuple | None
    active: bool
    miss: float
    target: Target | None = None

    def as_dict(self):
        """The results' form: ``quantity``, ``case`` (None: every case), ``kind``, the goal
        as the scenario format writes it (``value``; ``min`` and ``max``; or ``fit`` and
        ``weight``), then ``cases``, ``achieved``, ``multiplier``, ``active``, ``miss``."""
        t = self.target
        quantity = self.name if t is None else t.quantity
        out = {"quantity": quantity if isinstance(quantity, str) else getattr(
            quantity, "__name__", "callable"), "case": None if t is None else t.case,
            "kind": self.kind}
        if self.kind == "equal":
            out["value"] = self.goal
        elif self.kind == "bound":
            out["min"], out["max"] = self.goal
        else:
            out["fit"], out["weight"] = list(self.goal), 1.0 if t is None else t.weight
        out.update({"cases": list(self.cases), "achieved": list(self.achieved),
                    "multiplier": None if self.multiplier is None else list(self.multiplier),
                    "active": self.active, "miss": self.miss})
        return out


@dataclass(frozen=True)
class DesignResult(Outcome):
    """The answer of :func:`optimize_design` or :func:`solve_inverse`.

    Attributes
    ----------
    values : mapping of str to float
        The optimal value of every variable.
    assembly : Assembly
        The chain or mechanism with the optimal numbers.
    loads : tuple of tuple of Load
        Every load case with the optimal load values.
    equilibria : tuple of EquilibriumResult
        The optimiser's equilibrium of every case at the optimum (itself verified as an
        equilibrium).
    resolved : tuple of EquilibriumResult
        Every case solved again from rest by the plain solver at the optimum.
    objective : float
        The objective at the optimum (unscaled; 0 without one).
    targets : tuple of TargetReport
    ipopt_status : str
    iterations : int
    history : mapping of str to tuple
        IPOPT's iterates, from the start (iteration 0): ``objective`` (in the objective's
        units, as ``objective``), ``infeasibility`` (the largest violation of a constraint,
        equilibrium rows and targets as IPOPT sees them, scaled) and ``dual_infeasibility``.
    solved : bool
        IPOPT reported success.
    verified : bool
        Every target met within its tolerance at an accurate, stable equilibrium: every case
        re-solved from rest is the optimiser's equilibrium and stable, with the required
        margin, every target is met (:data:`TARGET_RTOL`; a least-squares compromise is
        not) and the optimum is accurate at its ``n`` (``accuracy``).
    converged : bool
        ``solved and verified`` (the result contract).
    stable : bool
        Every re-solved case is stable.
    exchange_rounds : int
        How many times the NLP was solved again with a stress bound's exchanged sections
        moved to the exact peaks (:mod:`~sc_casadi.analysis.design.stress_bound`); 0
        without stress bounds or when the first solution already holds them.
    reachable : bool
        False when the targets cannot all be met and the result is the closest design in
        least squares instead (then not ``verified``).
    message : str
    problem : DesignProblem
        The compiled NLP, and ``nlp_point`` its solution ``{"x": ..., "p": ...}`` (scaled
        variables and the NLP's parameters), its start ``x0`` and bounds ``lbx``, ``ubx``,
        ``lbg``, ``ubg``, for inspection (``problem.solver(p=..., x0=..., lbx=..., ...)``
        solves it again).
    load_factors : tuple of float
        Each case's load factor (1 for cases given as load lists).
    start_values : mapping of str to float
        Every variable's start.
    initial : tuple of EquilibriumResult
        Every case's equilibrium at the start (the design before optimising).
    accuracy : mapping
        Whether the optimum is accurate at its ``n`` (:func:`optimize_design`, "Accuracy"):
        ``tolerance``, ``within_tolerance``, ``n`` (each smooth flexure's final terms),
        ``refinements`` (how many times ``n`` was raised and the design optimised again)
        and ``targets`` (per target its ``quantity``, per case the ``estimate`` -- the
        change of the quantity from ``n`` to ``n + 2`` -- and the ``allowed`` change).
    estimates : tuple of AccuracyEstimate
        Every re-solved case's truncation estimate
        (:func:`~sc_casadi.analysis.accuracy.estimate_truncation`).
    """

    values: Mapping
    assembly: Assembly
    loads: tuple
    equilibria: tuple
    resolved: tuple
    objective: float
    targets: tuple
    ipopt_status: str
    iterations: int
    history: Mapping
    solved: bool
    verified: bool
    converged: bool
    stable: bool
    message: str
    reachable: bool = True
    exchange_rounds: int = 0
    problem: object = field(default=None, repr=False, compare=False)
    nlp_point: Mapping = field(default_factory=dict, repr=False, compare=False)
    load_factors: tuple = ()
    start_values: Mapping = field(default_factory=dict)
    initial: tuple = field(default=(), repr=False)
    accuracy: Mapping = field(default_factory=dict)
    estimates: tuple = field(default=(), repr=False)

    def as_dict(self):
        """A JSON-ready summary: ``variables`` (each variable's optimum, by name) and
        ``start_variables`` (their starts), objective, targets, the solver's
        word and iteration history, the verdict, and each case's re-solved equilibrium (an
        equilibrium entry, as :meth:`EquilibriumResult.as_dict`) and its start (``q`` and
        ``points``)."""
        return {
            "variables": dict(self.values), "start_variables": dict(self.start_values),
            "objective": self.objective,
            "targets": [t.as_dict() for t in self.targets],
            "ipopt_status": self.ipopt_status, "iterations": self.iterations,
            "solved": self.solved, "verified": self.verified, "converged": self.converged,
            "stable": self.stable, "status": self.status, "reachable": self.reachable,
            "message": self.message,
            "history": {k: list(v) for k, v in self.history.items()},
            "load_factors": list(self.load_factors),
            "accuracy": _jsonable_accuracy(self.accuracy),
            "cases": [dict(eq.as_dict(), **({"accuracy": est.as_dict()} if est is not None
                                             else {}))
                      for eq, est in itertools.zip_longest(self.resolved, self.estimates)],
            "start_cases": [{"q": {k: v.tolist() for k, v in eq.q.items()},
                             "points": {k: v.as_dict() for k, v in eq.points.items()},
                             "converged": eq.converged} for eq in self.initial],
        }

    def target(self, name):
        """The :class:`TargetReport` named ``name``."""
        for t in self.targets:
            if t.name == name:
                return t
        raise ModelError(f"no target named {name!r}; targets are "
                         f"{', '.join(t.name for t in self.targets) or '(none)'}")




def as_variables(variables):
    """The :class:`Variable` list of ``variables``: ``{name: (lower, upper[, initial])}``
    (a tuple of names as the key: one value tied to several numbers) or a sequence of
    :class:`Variable` or names; a ModelError for a bad spec or a name listed twice."""
    if isinstance(variables, Mapping):
        out = []
        for name, spec in variables.items():
            spec = tuple(spec) if isinstance(spec, (tuple, list)) else (spec,)
            if not 1 <= len(spec) <= 3:
                raise ModelError(f"variable {name!r}: give (lower, upper) or "
                                 "(lower, upper, initial)")
            if isinstance(name, tuple):  # (name, tied, ...): one value for several numbers
                out.append(Variable(name[0], *spec, tied=name[1:]))
            else:
                out.append(Variable(name, *spec))
        return out
    out = [v if isinstance(v, Variable) else Variable(v) for v in variables]
    names = [v.name for v in out]
    if len(set(names)) != len(names):
        raise ModelError("a design variable is listed twice")
    return out


def objective_terms(minimize):
    """``[(quantity, weight)]`` of an objective given as a quantity, a callable or a sequence
    of quantities and ``(quantity, weight)`` pairs (None: no terms)."""
    if minimize is None:
        return []
    if isinstance(minimize, str) or callable(minimize):
        return [(minimize, 1.0)]
    out = []
    for term in minimize:
        what, weight = term if isinstance(term, tuple) else (term, 1.0)
        out.append((what, float(weight)))
    return out


def goal_text(t):
    """A target's goal in words, plain numbers: ``= 30``, ``<= 4e+07``, ``in [a, b]``."""
    if t.kind == "equal":
        return f"= {t.value:.6g}"
    if t.kind == "bound":
        if t.lower is None:
            return f"<= {t.upper:.6g}"
        return f">= {t.lower:.6g}" if t.upper is None else f"in [{t.lower:.6g}, {t.upper:.6g}]"
    return "a fit"


def goal_of(t):
    """A target's goal as :class:`TargetReport` holds it: the value, ``(lower, upper)`` or
    the fit's values."""
    if t.kind == "equal":
        return t.value
    if t.kind == "bound":
        return (t.lower, t.upper)
    return list(t.values)


def target_miss(t, achieved):
    """The largest distance of the ``achieved`` values (per case) to the goal of target
    ``t`` (0 inside a bound; a stress bound on ``|achieved|``)."""
    a = np.asarray(achieved, dtype=float)
    if t.kind == "equal":
        return float(np.max(np.abs(a - t.value)))
    if t.kind == "fit":
        return float(np.max(np.abs(a - np.asarray(t.values))))
    lo = -math.inf if t.lower is None else t.lower
    hi = math.inf if t.upper is None else t.upper
    if is_stress(t.quantity):
        a = np.abs(a)
    return float(np.max(np.maximum(lo - a, a - hi).clip(min=0.0)))


def _jsonable_accuracy(acc):
    return {k: ([dict(t) for t in v] if k == "targets" else dict(v) if isinstance(v, Mapping)
                else v) for k, v in acc.items()}
