r"""Optimal statics: design and inverse problems, solved by IPOPT with exact derivatives.

A *design problem* chooses numbers of the model or the loads -- the design vector
:math:`d` (flexure lengths, ``EI`` or section thickness and width, link lengths, point
coordinates such as tendon guide offsets, spring stiffnesses, load magnitudes and tendon
tensions), each within bounds -- so that the equilibria of one or several load cases meet
targets and minimise an objective. It is solved in the *full space*: the coordinates
:math:`q_k` of every load case :math:`k` are unknowns beside :math:`d`, and equilibrium is a
set of equality constraints,

.. math::

    \min_{d,\;q_1..q_K,\;\nu_1..\nu_K} \; f(d, q_1, \ldots, q_K)
    \quad\text{s.t.}\quad
    \nabla_q V(q_k; p(d), v_k(d)) + A_k^T \nu_k = 0,\;\; r(q_k; p(d)) = 0,\;\;
    g_{lo} \le g(d, q_k) \le g_{hi},\;\; d_{lo} \le d \le d_{hi},

with :math:`V` the total potential (:mod:`sc_casadi.model.loads`), :math:`r` the closure
residuals of a mechanism and :math:`A_k = \partial r / \partial q` at case :math:`k` (its
multipliers :math:`\nu_k` the constraint forces). :math:`p(d)` is the numeric parameter
vector :math:`p_0` (:meth:`~sc_casadi.model.assembly.Chain.parameters`) with the entries
the variables touch replaced by them (a section variable sets :math:`EI = E w t^3 / 12` and
the outer fibre :math:`c = t/2`); :math:`v_k(d)` are case :math:`k`'s load values likewise.
CasADi gives the exact Jacobian and Hessian of the Lagrangian; each case adds its own block,
so the KKT matrix stays sparse as cases grow. The NLP is built once per *structure* (the
assembly's and loads' structure, the variable names, the targets' quantities) and kept in the
one cache: the numbers (the model's values, bounds, target values) are its parameters.

**Quantities.** Targets and objectives are written in one vocabulary, the key paths of
the results (of an equilibrium entry, and of a stiffness at a point):

* ``points.N.x`` / ``.y`` / ``.angle_deg`` (degrees, as the results write it),
  ``frames.F.x`` / ``.y`` / ``.angle_deg``: world poses;
* ``energy`` (total potential :math:`V`), ``elastic_energy`` (:math:`U`);
* ``compliance.N.a`` (``a`` one of ``x``, ``y``, ``angle``): the diagonal entry of the
  Cartesian compliance :math:`C = J H^{-1} J^T` at point (or frame) ``N`` -- on a mechanism
  the KKT solve :math:`C = [J\;0]\,[[H, A^T], [A, 0]]^{-1} [J\;0]^T` with :math:`H` the
  Hessian of the Lagrangian --, ``compliance.N.a_b`` an off-diagonal one (``x_y``,
  ``x_angle``, ``y_angle``), and ``stiffness.N.a`` :math:`= 1 / C_{aa}`, the stiffness along
  ``a`` with the other components of the wrench zero (the stage stiffness of a guide);
* ``flexures.F.max_stress``: the peak bending stress of flexure ``F`` (smooth curvature
  model, with ``E`` and ``c``), as an upper bound only, held exactly (below);
* a parameter or load value by its name (:mod:`sc_casadi.model.parameters`:
  ``elements.beam.EI``, ``points.t1.at_y``, ``loads.0.tension``), or a section variable
  ``elements.F.thickness`` / ``.width``;
* a callable ``fun(q, p, v)`` of CasADi symbols returning a scalar, for anything else.

Per-case quantities are taken in every case unless the name starts ``cases.K.`` (case
``K`` only). A :class:`Target` is an equality, a bound or a least-squares fit over the load
cases (a force-deflection curve to match).

**The stress bound, exact.** :math:`|\sigma(s)| = E c\,|\kappa(s)|` with
:math:`\kappa(\xi) = \frac1L \sum_k q_k P_k(\xi)`, :math:`\xi = 2s/L - 1`, a polynomial
whose peak is at an end or at a root of :math:`d\kappa/d\xi` (as
:mod:`sc_casadi.model.stress` finds it); on a flexure split at points along it, each
stretch's own series in its own :math:`\xi` over its own length :math:`L_r` (the splits
the points' ``s``), the bound held on every stretch, so at the peak over them all (both
sides of a split included). :math:`\max_\xi |\kappa| \le \sigma/(E c)` is a
semi-infinite constraint, and not smooth where the peak jumps between stationary points;
it is imposed as

.. math::

    -\sigma \le E c\,\kappa(\xi_j) \le \sigma \quad (j = 1..S), \qquad
    -\sigma \le E c\,\kappa(\eta_i) \le \sigma,\;\;
    w_i\,\frac{d\kappa}{d\xi}(\eta_i) + (1 - w_i)(\eta_i - \bar\eta_i) = 0
    \quad (i = 1..n-2),

the :data:`STRESS_SAMPLES` = :math:`S` fixed sections :math:`\xi_j` (ends included), and
:math:`n - 2` *exchanged sections* :math:`\eta_i` per flexure (stretch) and case, unknowns
of the NLP in :math:`[-1, 1]`: pinned at :math:`\bar\eta_i` (:math:`w_i = 0`) or held at a
stationary point of the curvature (:math:`w_i = 1`); :math:`w` and :math:`\bar\eta` are
parameters, so the NLP is built once. After a solve the exact peak of every stressed flexure
(:func:`~sc_casadi.model.stress.flexure_stress`) is compared with its bound; where it exceeds
it by more than :data:`STRESS_RTOL` (the rounding ``over_allowable`` forgives) it lies
between the samples at a stationary point, so a pinned :math:`\eta_i` is released there
(:math:`w_i = 1`, started at the peak) and the NLP solved again warm-started
(:data:`WARM_START_OPTIONS`), at most :data:`EXCHANGE_ROUNDS` times. The equality keeps
:math:`\eta_i` on the moving stationary point, so the bound holds at the exact peak, smoothly
(the exchange method of semi-infinite programming with the new point a smooth function of
the design rather than a fixed section, which the optimiser would only move the peak away
from: fixed exchanged sections stall at the sampled excess). ``DesignResult.exchange_rounds``
counts the rounds.

**Verification.** At the optimum each case is solved again with the plain equilibrium solver
(:func:`~sc_casadi.analysis.equilibrium.solve_equilibrium`: loading from rest, the branch the
real device reaches) at the optimal values; the result is ``verified`` only if every case lands
on the optimiser's equilibrium (coordinates within :data:`BRANCH_TOL`) and is stable, with
the smallest eigenvalue of :math:`D^{-1/2} K D^{-1/2}` (reduced on a mechanism with closures)
at least ``stability_margin``, every target is met (within :data:`TARGET_RTOL` of its
yardstick; a least-squares compromise is not), and the optimum is accurate at its ``n``: each
case's truncation estimate and each target quantity's change from ``n`` to ``n + 2`` meet the
``tolerance`` -- else ``n`` is raised by two and the design optimised again from the last
optimum (``refine``); ``message`` names what fails. Without closures the margin is also a
constraint of the NLP (:func:`optimize_design`). Before anything is built, a target on a
constant of the design is refused (:func:`check_target_varies`), and so is a design too large
to build (:func:`check_design_size`).

Examples
--------
The ``EI`` that gives a cantilever the tip deflection ``delta`` under a small tip force
``P`` (linear beam theory: :math:`EI = P L^3 / (3\delta)`):

>>> from sc_casadi import Force, Target, optimize_design
>>> from sc_casadi.reference.studies import cantilever
>>> res = optimize_design(cantilever(), [Force("tip", (0.0, 1e-4))],
...                       {"elements.beam.EI": (0.01, 100.0)},
...                       [Target.equal("points.tip.y", 1e-4 / 6)])
>>> res.converged, res.verified, round(res.values["elements.beam.EI"], 6)
(True, True, 2.0)
"""

import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import casadi as ca
import numpy as np
from numpy.polynomial import legendre as npleg

from ..cache import cached
from ..errors import ModelError
from ..model.assembly import Assembly, Chain
from ..model.checks import MAGNITUDE, point_or_frame
from ..model.loads import check_loads, load_potential, load_structure, load_values, with_values
from ..model.parameters import (
    load_value_index,
    parameter_index,
    parameter_names,
    with_parameters,
)
from ..model.stress import ALLOWABLE_RTOL
from ..solve.formulation import problem_for
from ..solve.linalg import ldl_pivots
from ..solve.path import Solved, equilibrium_result
from ..solve.result import Outcome
from ..solve.verify import coordinate_stiffness
from .accuracy import estimate_truncation, refined
from .defaults import DEFAULT_TOLERANCE, MAX_AUTO_TERMS, REFINE_BY
from .equilibrium import solve_equilibrium

__all__ = ["Variable", "Target", "TargetReport", "DesignResult", "DesignProblem",
           "optimize_design", "solve_inverse", "with_design", "check_quantity",
           "check_target_varies", "model_name",
           "STRESS_SAMPLES", "EXCHANGE_ROUNDS", "STRESS_RTOL", "BRANCH_TOL", "TARGET_RTOL",
           "DESIGN_WORK_LIMIT", "check_design_size",
           "DESIGN_IPOPT_OPTIONS"]

# Sections along a flexure where a stress bound is imposed (ends included).
STRESS_SAMPLES = 33
# Exchange rounds of a stress bound at most; they end when no exact peak exceeds its bound
# by more than STRESS_RTOL of it, the rounding a flexure's over_allowable forgives.
EXCHANGE_ROUNDS = 3
STRESS_RTOL = ALLOWABLE_RTOL
# A re-solved case is on the optimiser's branch if no coordinate differs by more (rad).
BRANCH_TOL = 1e-6
# The largest design built, in units of its symbolic work: per load case, (nq + nc)^3 for
# each compliance or stiffness quantity (a symbolic solve with the KKT matrix, whose exact
# second derivatives IPOPT then needs) and for the stability margin's factorisation. Measured
# on one core: 15 coordinates and one compliance 4 s; 30 coordinates 32 s and 1.3 GB, three
# cases 76 s and 3.6 GB (the work grows as its cube and per case): refused above this.
DESIGN_WORK_LIMIT = 3.0e4
# A target is met if it misses by at most this fraction of its yardstick (the larger of its
# goal's size and its value at the start: the scale IPOPT sees it in).
TARGET_RTOL = 1e-6
# No bound relaxation: a bound (a stress limit, a tension limit) holds to the last digit.
DESIGN_IPOPT_OPTIONS = {"tol": 1e-10, "acceptable_tol": 1e-8, "max_iter": 500,
                        "bound_relax_factor": 0.0, "print_level": 0, "sb": "yes"}
# IPOPT from a previous solution (its multipliers kept, barely pushed off its bounds).
WARM_START_OPTIONS = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                      "warm_start_slack_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9,
                      "mu_init": 1e-7}
_AXES = {"x": 0, "y": 1, "angle": 2}
_OFF_DIAGONAL = {"x_y": (0, 1), "x_angle": (0, 2), "y_angle": (1, 2)}
_TINY = 1e-300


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
    """A goal on a quantity (see the module docstring): ``kind`` is ``"equal"`` (``value``),
    ``"bound"`` (``lower`` and/or ``upper``) or ``"fit"`` (``values``, one per load case: the
    sum of squared misses, relative to the largest ``|value|``, joins the objective times
    ``weight``). ``case`` selects one load case (default every case)."""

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
        if _is_stress(self.quantity) and (self.kind != "bound" or self.lower is not None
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
        moved to the exact peaks (module docstring); 0 without stress bounds or when the
        first solution already holds them.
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


# -- the parts of a problem -----------------------------------------------------------------

def _variables(variables):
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


def _case_prefix(name, ncases):
    """``cases.K.rest`` -> (K, rest); else (None, name)."""
    if isinstance(name, str) and name.startswith("cases."):
        parts = name.split(".", 2)
        if len(parts) < 3 or not parts[1].isdigit() or int(parts[1]) >= ncases:
            raise ModelError(f"{name!r}: 'cases.K.' needs a case index below {ncases}")
        return int(parts[1]), parts[2]
    return None, name


_STEP = re.compile(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[([0-9]+)\]")
# A key path's element keys -> the model's field, per element kind (None: in degrees).
_PATH_FIELDS = {
    "flexure": {"length": "length", "EI": "EI", "thickness": "thickness", "width": "width",
                "mass_per_length": "mass_per_length"},
    "link": {"length": "length", "mass": "mass", "angle_deg": None},
    "pin": {"stiffness": "stiffness", "rest_angle_deg": None},
}
_PATH_LOADS = {("force", "value"): ("fx", "fy"), ("moment", "value"): "value",
               ("tendon", "tension"): "tension", ("gravity", "g"): ("gx", "gy")}


def _path_steps(text):
    """``model.chain[2].flexure.thickness`` -> ``["model", "chain", 2, "flexure", ...]``,
    or None if ``text`` is not a key path."""
    first = re.match(r"[A-Za-z_][A-Za-z0-9_]*", text)
    if not first:
        return None
    steps, at = [first[0]], first.end()
    for m in _STEP.finditer(text, at):
        if m.start() != at:
            return None
        steps.append(m[1] if m[1] is not None else int(m[2]))
        at = m.end()
    return steps if at == len(text) else None


def model_name(name, assembly, loads=()):
    """The model's name (:mod:`sc_casadi.model.parameters`) of a number written as the
    scenario file's key path -- ``model.chain[2].flexure.thickness`` ->
    ``elements.distal.thickness``, ``model.points.t1.at[1]`` -> ``points.t1.at_y``,
    ``loads[0].tendon.tension`` -> ``loads.0.tension``, ``model.springs[0].stiffness`` --,
    so that the Python API takes the file's key paths; any other name is returned as it is.
    A key the file writes in degrees (``angle_deg``) is refused: give the model's name, in
    radians.

    Examples
    --------
    >>> from sc_casadi.analysis.design import model_name
    >>> from sc_casadi.reference.studies import cantilever
    >>> model_name("model.chain[0].flexure.EI", cantilever())
    'elements.beam.EI'
    """
    if not isinstance(name, str):
        return name
    prefix, rest = "", name
    if rest.startswith("cases.") and rest.count(".") >= 2:
        head, k, tail = rest.split(".", 2)
        prefix, rest = f"{head}.{k}.", tail
    if not (rest.startswith("model.") or rest.startswith("loads[")):
        return name
    steps = _path_steps(rest)

    def bad(why):
        return ModelError(f"{name!r}: {why}")

    if steps is None:
        raise bad("not a key path (model.chain[I].KIND.KEY, model.points.NAME.at[0|1], "
                  "loads[I].KIND.KEY)")
    if steps[0] == "loads":
        if len(steps) < 4 or not isinstance(steps[1], int) or steps[1] >= len(loads):
            raise bad(f"no load {steps[1:2]} among the {len(loads)} loads")
        load = loads[steps[1]]
        fields = _PATH_LOADS.get((steps[2], steps[3]))
        if steps[2] != load.kind or fields is None:
            raise bad(f"load {steps[1]} is a {load.kind}: its number is "
                      f"{', '.join(f'{k}.{v}' for k, v in _PATH_LOADS if k == load.kind)}")
        if isinstance(fields, tuple):
            if len(steps) != 5 or steps[4] not in (0, 1):
                raise bad("give the component, [0] or [1]")
            return f"{prefix}loads.{steps[1]}.{fields[steps[4]]}"
        return f"{prefix}loads.{steps[1]}.{fields}"
    if prefix:
        raise bad("only load values belong to one case")
    chains = [assembly] if isinstance(assembly, Chain) else list(assembly.chains.values())
    if steps[1] in ("chain", "branches"):
        j = 0 if steps[1] == "chain" else (steps[2] + 1 if isinstance(steps[2], int) else -1)
        tail = steps[2:] if steps[1] == "chain" else steps[4:]
        if not 0 <= j < len(chains) or (steps[1] == "branches" and steps[3:4] != ["chain"]):
            raise bad("no such chain")
        elements = chains[j].elements
        if len(tail) != 3 or not isinstance(tail[0], int) or tail[0] >= len(elements):
            raise bad(f"the chain has {len(elements)} elements: model.chain[I].KIND.KEY "
                      "with I below that")
        e = elements[tail[0]]
        fields = _PATH_FIELDS.get(e.kind, {})
        if tail[1] != e.kind or tail[2] not in fields:
            raise bad(f"element {tail[0]} is the {e.kind} {e.name!r}: its numbers are "
                      f"{', '.join(f'{e.kind}.{k}' for k in fields)}")
        if fields[tail[2]] is None:
            raise bad(f"{tail[2]} is in degrees in a file; give the model's name "
                      f"(elements.{e.name}.{'angle' if e.kind == 'link' else 'rest_angle'}, "
                      "radians)")
        return f"elements.{e.name}.{fields[tail[2]]}"
    if steps[1] == "points" and len(steps) >= 4:
        if steps[3] == "at" and len(steps) == 5 and steps[4] in (0, 1):
            return f"points.{steps[2]}.at_{'xy'[steps[4]]}"
        if steps[3] == "s" and len(steps) == 4:
            return f"points.{steps[2]}.s"
    if steps[1] == "springs" and len(steps) == 4 and isinstance(steps[2], int):
        springs = list(getattr(assembly, "springs", {}) or {})
        if steps[2] < len(springs) and steps[3] in ("stiffness", "rest_length"):
            return f"springs.{springs[steps[2]]}.{steps[3]}"
    if steps[1] == "base" and len(steps) == 3 and steps[2] in ("x", "y"):
        return f"base.{steps[2]}"
    raise bad("not a number a design can vary (model.chain[I].KIND.KEY, "
              "model.points.NAME.at[0|1] or .s, model.springs[I].stiffness, model.base.x|y, "
              "loads[I].KIND.KEY)")


def _resolve_variable(var, assembly, cases, bases):
    """``(((kind, detail), ...), start)``: per name of the variable ``("p", index)``,
    ``("v", ((case, index), ...))`` or ``("section", (flexure, which))``; the start is the
    first name's value (a load value's at load factor 1, ``bases``)."""
    parts = [_resolve_name(name, assembly, cases, bases) for name in var.names]
    return tuple(p[0] for p in parts), parts[0][1]


def _resolve_name(name, assembly, cases, bases):
    name = model_name(name, assembly, cases[0] if cases else ())
    case, rest = _case_prefix(name, len(cases))
    if rest.startswith("loads."):
        chosen = range(len(cases)) if case is None else (case,)
        where = tuple((k, load_value_index(cases[k], rest)) for k in chosen)
        start = bases[where[0][0]][where[0][1]]
        return ("v", where), float(start)
    if case is not None:
        raise ModelError(f"{name!r}: only load values belong to one case")
    parts = rest.split(".")
    if len(parts) == 3 and parts[0] == "elements" and parts[2] in ("thickness", "width"):
        e = assembly.element(parts[1])
        if e.kind != "flexure" or e.E is None or e.c is None:
            raise ModelError(f"{name!r}: a section variable needs a flexure with E and c "
                             "(Flexure.from_section)")
        t0 = 2.0 * e.c
        w0 = 12.0 * e.EI / (e.E * t0**3)
        return ("section", (e.name, parts[2])), (t0 if parts[2] == "thickness" else w0)
    if rest.startswith("constraints."):
        raise ModelError(f"{name!r}: constraint parameters are not design variables here "
                         "(move the points the constraint joins instead)")
    i = parameter_index(assembly, rest)
    return ("p", i), float(assembly.parameters()[i])


# The numbers' own domains: > 0 (a length, a stiffness of a section), >= 0 (a mass, a spring,
# a tendon's tension: a tendon only pulls).
_POSITIVE = ("length", "EI", "thickness", "width")
_NONNEGATIVE = ("mass", "mass_per_length", "stiffness", "rest_length", "tension")


def _check_domain(var, assembly):
    """A ModelError if the bounds of ``var`` leave the domain of the number it sets (a
    negative length, thickness or EI, a negative mass, spring constant or tension, an
    ``s`` off its strip), or the range the model computes with (1e100)."""
    for name in var.names:
        rest = _case_prefix(name, 1 << 30)[1] if name.startswith("cases.") else name
        field_name, what = rest.rsplit(".", 1)[-1], None
        if field_name in _POSITIVE and not var.lower > 0:
            what = "> 0"
        elif field_name in _NONNEGATIVE and not var.lower >= 0:
            what = ">= 0" + (" (a tendon only pulls)" if field_name == "tension" else "")
        elif field_name == "s" and rest.startswith("points."):
            pt = assembly.points[rest.split(".")[1]]
            length = assembly.element(pt.frame).length
            if not (var.lower >= 0 and var.upper <= length):
                what = f"within [0, {length:.6g}] (on its strip)"
        if what is None and max(abs(var.lower), abs(var.upper)) > MAGNITUDE:
            if math.isfinite(var.lower) and math.isfinite(var.upper):
                what = f"within +-{MAGNITUDE:g}, the range the model computes with"
        if what is not None:
            raise ModelError(f"variable {var.name!r}: bounds [{var.lower:.6g}, "
                             f"{var.upper:.6g}] leave the domain of {name} ({what}); give "
                             "bounds inside it")


def _check_distinct(assembly, resolved):
    """Each number is set by one variable: no name twice, no EI beside its own section."""
    seen = {}
    for var, where, _ in resolved:
        for name, (kind, detail) in zip(var.names, where):
            keys = [detail] if kind == "p" else list(detail) if kind == "v" else [detail]
            if kind == "section":
                keys.append(parameter_index(assembly, f"elements.{detail[0]}.EI"))
            for key in keys:
                if key in seen and not (kind == "section" and seen[key][1] == "section"
                                        and isinstance(key, int)):
                    raise ModelError(f"{name!r} and {seen[key][0]!r} set the same number; "
                                     "give each number one variable (tie names instead)")
                seen[key] = (name, kind)


def _scale_of(var, start):
    if start != 0.0 and math.isfinite(start):
        return abs(start)
    span = [abs(b) for b in (var.lower, var.upper) if math.isfinite(b) and b != 0.0]
    return max(span) if span else 1.0



def _effort_scale(var, start):
    """The yardstick of a load's effort: its largest finite bound, else its start, else 1."""
    span = [abs(b) for b in (var.lower, var.upper) if math.isfinite(b) and b != 0.0]
    if span:
        return max(span)
    return abs(start) if start != 0.0 and math.isfinite(start) else 1.0


class _Params:
    """The NLP's parameter vector as named SX pieces; :meth:`pack` fills in the numbers."""

    def __init__(self):
        self.parts = []

    def add(self, name, n):
        sym = ca.SX.sym(name, n)
        self.parts.append((name, n, sym))
        return sym

    def vector(self):
        return ca.vertcat(*[s for _, n, s in self.parts if n]) if self.parts else ca.SX(0, 1)

    def pack(self, values):
        out = []
        for name, n, _ in self.parts:
            if n:
                out.append(np.broadcast_to(np.asarray(values[name], dtype=float).ravel(), (n,)))
        return np.concatenate(out) if out else np.zeros(0)


def _scalar(expr, what):
    expr = ca.SX(expr) if not isinstance(expr, (ca.SX, ca.MX)) else expr
    if expr.numel() != 1:
        raise ModelError(f"the callable quantity {what!r} must return one scalar, got "
                         f"{expr.shape}")
    return expr


def _pose_of(model, name, what):
    where = point_or_frame(name, model.points, model.frames, what)
    if where is not None:
        return (model.points if where == "point" else model.frames)[name]
    raise ModelError(f"{name!r} is neither a point nor a frame; points are "
                     f"{', '.join(model.point_names) or '(none)'}, frames "
                     f"{', '.join(model.frame_names)}")


class _CaseFunctions:
    """The symbolic pieces of one assembly structure under one load structure: equilibrium
    rows and the named quantities as functions of ``(q, p, v, nu)`` (cached)."""

    @classmethod
    def of(cls, assembly, loads):
        key = (assembly.structure(), load_structure(loads))
        return cached("design.case", key, lambda: cls(assembly, loads))

    def __init__(self, assembly, loads):
        self.model = model = assembly.model()
        self.loads = tuple(loads)
        self.q, self.p = model.q, model.p
        self.v = ca.SX.sym("v", load_values(loads).size)
        self.nu = ca.SX.sym("nu", int(model.residual.numel()))
        self.V = model.energy + load_potential(loads, model, self.v)
        self.A = ca.jacobian(model.residual, self.q)
        lagrangian = self.V + ca.dot(self.nu, model.residual) if self.nu.numel() else self.V
        self.H = ca.hessian(lagrangian, self.q)[0]
        ins = [self.q, self.p, self.v, self.nu]
        self.equilibrium = ca.Function("equilibrium", ins,
                                       [ca.gradient(lagrangian, self.q), model.residual])
        self.numeric = ca.Function("pieces", [self.q, self.p, self.v],
                                   [ca.gradient(self.V, self.q), self.A])
        self._functions = {}
        self._scaled = None

    def scaled_hessian(self, q, p, v, scale):
        """:math:`D^{-1/2} K D^{-1/2}` (each coordinate's own elastic stiffness ``d_i``, as
        the equilibrium checks measure stability) of a structure without constraints."""
        if self._scaled is None:
            s = ca.SX.sym("scale")  # kept in the signature: the yardstick needs none now
            work = self.V - self.model.energy
            load = ca.sqrt(ca.gradient(work, self.q) ** 2
                           + ca.diag(ca.hessian(work, self.q)[0]) ** 2)
            d = coordinate_stiffness(ca.diag(ca.hessian(self.model.energy, self.q)[0]), load)
            w = 1.0 / ca.sqrt(d)
            self._scaled = ca.Function("scaled_hessian", [self.q, self.p, self.v, s],
                                       [self.H * ca.mtimes(w, w.T)])
        return self._scaled(q, p, v, scale)

    def quantity(self, name, q, p, v, nu):
        if name not in self._functions:
            self._functions[name] = ca.Function(
                "quantity", [self.q, self.p, self.v, self.nu], [self._expr(name)])
        return self._functions[name](q, p, v, nu)

    def _expr(self, name):
        model, parts = self.model, name.split(".")
        if name == "energy":
            return self.V
        if name == "elastic_energy":
            return model.energy
        if parts[0] in ("points", "frames") and len(parts) == 3:
            poses = model.points if parts[0] == "points" else model.frames
            if parts[1] not in poses:
                raise ModelError(f"{name!r}: no {parts[0][:-1]} named {parts[1]!r}; "
                                 f"{parts[0]} are {', '.join(poses) or '(none)'}")
            if parts[2] == "angle_deg":  # the results' spelling, in degrees
                return poses[parts[1]][2] * (180.0 / math.pi)
            if parts[2] == "angle":
                raise ModelError(f"{name!r}: write {'.'.join(parts[:2])}.angle_deg (degrees, "
                                 "as the results write a pose's angle)")
            if parts[2] not in ("x", "y"):
                raise ModelError(f"{name!r}: unknown component {parts[2]!r}; use x, y or "
                                 "angle_deg")
            return poses[parts[1]][_AXES[parts[2]]]
        if parts[0] in ("compliance", "stiffness") and len(parts) == 3:
            pose = ca.vertcat(*_pose_of(model, parts[1], repr(name)))
            c = self._compliance(pose)
            if parts[2] in _AXES:
                a = _AXES[parts[2]]
                return 1.0 / c[a, a] if parts[0] == "stiffness" else c[a, a]
            off = _OFF_DIAGONAL.get(parts[2]) if parts[0] == "compliance" else None
            if off is not None:
                return c[off]
            doubled = {"xx": "x", "yy": "y", "angleangle": "angle", "angle_angle": "angle"}
            if parts[0] == "compliance" and parts[2] in doubled:
                raise ModelError(f"{name!r}: write compliance.{parts[1]}."
                                 f"{doubled[parts[2]]} (a diagonal entry names its component "
                                 "once)")
            rest = ", ".join(_OFF_DIAGONAL) if parts[0] == "compliance" else ""
            raise ModelError(f"{name!r}: unknown component {parts[2]!r}; use x, y or angle"
                             + (f" (an off-diagonal entry: {rest})" if rest else ""))
        if parts[0] == "stress" and len(parts) == 2:
            raise ModelError(f"{name!r}: write flexures.{parts[1]}.max_stress (the results' "
                             "key path; an upper bound only)")
        if parts[0] == "loads":
            return self.v[load_value_index(self.loads, name)]
        raise ModelError(
            f"unknown quantity {name!r}; use points.N.x|y|angle_deg, frames.F.x|y|angle_deg, "
            "energy, elastic_energy, compliance.N.x|y|angle (x_y, x_angle, y_angle off the "
            "diagonal), stiffness.N.x|y|angle, flexures.F.max_stress (a bound), a parameter "
            "or load value name (sc_casadi.model.parameters), or a callable (q, p, v)")

    def _compliance(self, pose):
        jac = ca.jacobian(pose, self.q)
        nq, nc = self.q.numel(), self.nu.numel()
        if not nc:
            return ca.mtimes(jac, ca.solve(self.H, jac.T))
        kkt = ca.blockcat([[self.H, self.A.T], [self.A, ca.SX(nc, nc)]])
        rhs = ca.vertcat(jac.T, ca.SX(nc, 3))
        return ca.mtimes(jac, ca.solve(kkt, rhs)[:nq, :])


def _stress_kappa(assembly, fname):
    """``(flexure, B)``: ``kappa(s_j) = B q_k / L_k`` at the stress samples of each stretch
    ``k`` (one for a flexure without points along it; a split flexure's own ``n``-term
    series ``q_k`` on each stretch of length ``L_k``, :func:`_stretch_lengths`)."""
    e = assembly.element(fname)
    if e.kind != "flexure" or e.model != "smooth_curvature":
        raise ModelError(f"flexures.{fname}.max_stress: a stress bound needs a "
                         "smooth-curvature flexure")
    if e.E is None or e.c is None:
        raise ModelError(f"flexures.{fname}.max_stress: the flexure needs E and c for its "
                         "stress "
                         "(Flexure.from_section)")
    xi = np.linspace(-1.0, 1.0, STRESS_SAMPLES)
    return e, npleg.legvander(xi, e.n - 1)


def _exchange_slots(flexure):
    """How many exchanged sections a stress bound on ``flexure`` gets per case and stretch:
    one per possible interior stationary point of the stretch's curvature (``n - 2``; none
    when the curvature is linear, whose peak is at an end, a fixed sample)."""
    return max(flexure.n - 2, 0)


def _stretch_lengths(assembly, flexure, p, length):
    """The symbolic lengths of the stretches of ``flexure`` (``[length]`` without points
    along it): the splits are the ``s`` entries of the points leading them in ``p``, as in
    the flexure's own transform (each kept above 1e-12 of the strip's length)."""
    leaders = assembly.splits[0].get(flexure.name, ())
    if not leaders and not flexure.splits:
        return [length]
    if len(leaders) != len(flexure.splits):
        raise ModelError(f"flexures.{flexure.name}.max_stress: its splits "
                         f"{list(flexure.splits)} are not those of the points along it")
    bounds = ([0.0] + [p[parameter_index(assembly, f"points.{o}.s")] for o in leaders]
              + [length])
    return [ca.fmax(b - a, 1e-12 * length) for a, b in zip(bounds[:-1], bounds[1:])]


def _stretch_peaks(flexure, q):
    """``[(|kappa|_max, its xi)]`` of each stretch of ``flexure`` at its coordinates ``q``
    (numeric; over the stretch's ends and the roots of its :math:`d\\kappa/d\\xi`, as
    :meth:`~sc_casadi.model.flexure.Flexure.peak_curvature`; ``xi`` local to the
    stretch)."""
    q = np.asarray(q, dtype=float).ravel()
    bounds, n, out = flexure.stretch_bounds(), flexure.n, []
    for k in range(flexure.stretches):
        qk, lk = q[k * n:(k + 1) * n], bounds[k + 1] - bounds[k]
        xi = np.sort(np.concatenate([[-1.0, 1.0], flexure.curvature_stationary_xi(qk)]))
        kappa = np.abs(npleg.legval(xi, qk)) / lk
        i = int(np.argmax(kappa))
        out.append((float(kappa[i]), float(xi[i])))
    return out


def _legendre_rows(xi, n):
    """The rows :math:`[P_0(\\xi_i), \\ldots, P_{n-1}(\\xi_i)]` at the symbolic sections
    ``xi`` (Bonnet's recursion :math:`(k+1) P_{k+1} = (2k+1)\\,\\xi P_k - k P_{k-1}`)."""
    cols = [ca.SX.ones(xi.numel(), 1), xi]
    for k in range(1, n - 1):
        cols.append(((2 * k + 1) * xi * cols[k] - k * cols[k - 1]) / (k + 1))
    return ca.horzcat(*cols[:n])


def _pinned_sections(m):
    """Where ``m`` exchanged sections wait, pinned (xi): the midpoints of the first
    samples' gaps (extra sections of the bound, distinct from every sample)."""
    return -1.0 + (2.0 * np.arange(m) + 1.0) / (STRESS_SAMPLES - 1)


def _exact_peaks(problem, assembly, q_cases, nq):
    """``{(target index, case, stretch): (peak stress, its xi on the stretch)}``: every
    stress target's exact peak on each stretch of its flexure (over the ends and the roots
    of :math:`d\\kappa/ds`, :func:`_stretch_peaks`; the largest of them is
    :func:`~sc_casadi.model.stress.flexure_stress`'s) at the cases' coordinates
    ``q_cases`` (stacked) of ``assembly``."""
    out, done = {}, {}
    for i, fname, k, r, *_ in problem.stress_slots:
        if (fname, k) not in done:
            e = assembly.element(fname)
            done[fname, k] = (e, _stretch_peaks(
                e, q_cases[k * nq:(k + 1) * nq][problem.slices[fname]]))
        e, peaks = done[fname, k]
        out[i, k, r] = (e.E * (e.c * peaks[r][0]), peaks[r][1])  # as section_stress
    return out


def _case_peaks(peaks):
    """``{(target index, case): peak stress}``: the largest over the stretches."""
    out = {}
    for (i, k, _), (sig, _) in peaks.items():
        out[i, k] = max(out.get((i, k), -math.inf), sig)
    return out


def _stressed_flexure(quantity):
    """The flexure of a stress quantity (the results' key path ``flexures.F.max_stress``,
    maybe after a ``cases.K.`` prefix), else None."""
    if not isinstance(quantity, str):
        return None
    if quantity.startswith("cases."):
        quantity = quantity.split(".", 2)[-1]
    parts = quantity.split(".")
    if len(parts) == 3 and parts[0] == "flexures" and parts[2] == "max_stress":
        return parts[1]
    return None


def _is_stress(quantity):
    return _stressed_flexure(quantity) is not None


def _objective_terms(minimize):
    if minimize is None:
        return []
    if isinstance(minimize, str) or callable(minimize):
        return [(minimize, 1.0)]
    out = []
    for term in minimize:
        what, weight = term if isinstance(term, tuple) else (term, 1.0)
        out.append((what, float(weight)))
    return out


def _key(what):
    return what if isinstance(what, str) else ("callable", what)


class DesignProblem:
    """The compiled full-space NLP of one design structure (see the module docstring).

    Built by :meth:`of` and kept in the one cache: the assembly's and load cases'
    structures, the variables' names, the targets' quantities and the objective's terms
    shape it; every number is a parameter. ``nlp`` is the dict given to ``nlpsol`` (``x``:
    the scaled design variables, then every case's ``q``, then every case's scaled
    multipliers; ``g``: every case's equilibrium rows, then the targets' rows),
    ``functions`` the ``ca.Function`` ``(x, p) -> (f, g)``, ``solver`` the IPOPT ``nlpsol``.
    """

    @classmethod
    def of(cls, assembly, cases, kinds, targets, objective, options, margin=False):
        key = (assembly.structure(), tuple(load_structure(c) for c in cases), kinds,
               tuple((t.kind, _key(t.quantity), t.case) for t in targets),
               tuple((_key(w), t) for w, t in objective), tuple(sorted(options.items())),
               margin)
        return cached("design", key, lambda: cls(assembly, cases, kinds, targets, objective,
                                                 options, margin))

    def __init__(self, assembly, cases, kinds, targets, objective, options, margin=False):
        model = assembly.model()
        if not np.all(model.equality):
            raise ModelError("design problems take closures, not contacts (a contact's "
                             "complementarity is not in the full-space formulation); drop "
                             "the contact or replace it by a closure")
        self.ncases, self.nq = len(cases), assembly.nq
        self.nc = nc = int(model.residual.numel())
        P = _Params()
        nd = len(kinds)
        xd = ca.SX.sym("d", nd)
        d = xd * P.add("sd", nd)
        p0 = P.add("p0", assembly.parameters().size)
        pl = [p0[i] for i in range(p0.numel())]
        cf = P.add("case_factor", len(cases))  # a load value variable times the case's factor
        vl = []
        for k, c in enumerate(cases):
            vk = P.add(f"v{k}", load_values(c).size)
            vl.append([vk[i] for i in range(vk.numel())])
        sections = {}
        for j, (_name, where) in enumerate(kinds):
            for kind, detail in where:
                if kind == "p":
                    pl[detail] = d[j]
                elif kind == "v":
                    for k, i in detail:
                        vl[k][i] = d[j] * cf[k]
                else:
                    sections.setdefault(detail[0], {})[detail[1]] = d[j]
        self.section_names = tuple(sorted(sections))
        sec = P.add("sections", 3 * len(sections))  # E, t0, w0 of each section flexure
        self.c_of = {}
        for i, fname in enumerate(self.section_names):
            e_mod, t0, w0 = sec[3 * i], sec[3 * i + 1], sec[3 * i + 2]
            t = sections[fname].get("thickness", t0)
            w = sections[fname].get("width", w0)
            pl[parameter_index(assembly, f"elements.{fname}.EI")] = e_mod * w * t**3 / 12.0
            self.c_of[fname] = t / 2.0
        p = ca.vertcat(*pl)
        v = [ca.vertcat(*vk) if vk else ca.SX(0, 1) for vk in vl]
        plain = {name: d[j] for j, (name, _) in enumerate(kinds)}
        for i, name in enumerate(parameter_names(assembly)):
            plain.setdefault(name, p[i])

        qs = [ca.SX.sym(f"q{k}", self.nq) for k in range(self.ncases)]
        nus = [ca.SX.sym(f"nu{k}", nc) for k in range(self.ncases)]
        eqw = P.add("eqw", self.nq * self.ncases)
        nuscale = P.add("nuscale", 1)
        fns = [_CaseFunctions.of(assembly, c) for c in cases]
        g = []
        for k in range(self.ncases):
            grad, res = fns[k].equilibrium(qs[k], p, v[k], nus[k] * nuscale)
            g.append(grad * eqw[k * self.nq:(k + 1) * self.nq])
            if nc:
                g.append(res)
        self.n_equilibrium = (self.nq + nc) * self.ncases

        def quantity(name, k):
            if callable(name):
                return _scalar(name(qs[k], p, v[k]), name)
            if name in plain:
                return plain[name]
            if _is_stress(name):
                raise ModelError(f"{name!r} is a bound only (Target.bound(..., upper=...)): "
                                 "the maximum stress is not smooth")
            return fns[k].quantity(name, qs[k], p, v[k], nus[k] * nuscale)

        def selected(what, case):
            """``(quantity, cases)`` of a target or objective term."""
            prefix, qname = _case_prefix(what, self.ncases) if isinstance(what, str) else (
                None, what)
            if prefix is not None and case is not None and prefix != case:
                raise ModelError(f"{what!r}: the prefix and case={case} disagree")
            one = prefix if prefix is not None else case
            if isinstance(qname, str) and qname in plain:
                return qname, (0,)
            return qname, tuple(range(self.ncases)) if one is None else (one,)

        raw, self.target_rows, self.stress_flexures = [], [], []
        # Per stress target, case and stretch: (target index, flexure, case, stretch, first
        # slot, slots).
        self.stress_slots = []
        stressed = [t for t in targets if t.kind != "fit" and _is_stress(t.quantity)]
        ec = P.add("stress_Ec", 2 * len(stressed))  # E and c of each stress target's flexure
        nslots = 0
        for t in stressed:
            qname, ks = selected(t.quantity, t.case)
            e = assembly.element(_stressed_flexure(qname))
            nslots += len(ks) * e.stretches * _exchange_slots(e)
        # The exchanged sections xi = 2s/L - 1 are unknowns: each either pinned at
        # stress_xi (stress_on 0) or held at a stationary point of the curvature,
        # d kappa / d xi = 0 (stress_on 1).
        self.xi = xi_slot = ca.SX.sym("xi", nslots)
        pin, on = P.add("stress_xi", nslots), P.add("stress_on", nslots)
        stationary = []
        nslots = 0
        for i, t in enumerate(targets):
            if t.kind == "fit":
                continue
            qname, ks = selected(t.quantity, t.case)
            if _is_stress(qname):
                fname = _stressed_flexure(qname)
                e, basis = _stress_kappa(assembly, fname)
                j = len(self.stress_flexures)
                self.stress_flexures.append(fname)
                c = self.c_of.get(fname, ec[2 * j + 1])
                length = p[parameter_index(assembly, f"elements.{fname}.length")]
                sl = assembly.slices()[fname]
                m, n = _exchange_slots(e), e.n
                stretch_lengths = _stretch_lengths(assembly, e, p, length)
                rows = []
                for k in ks:
                    for r, lr in enumerate(stretch_lengths):  # each stretch its own series
                        self.stress_slots.append((i, fname, k, r, nslots, m))
                        qr = qs[k][sl][r * n:(r + 1) * n]
                        kappa = ca.mtimes(ca.DM(basis), qr)
                        if m:
                            xs, ons = xi_slot[nslots:nslots + m], on[nslots:nslots + m]
                            at = ca.mtimes(_legendre_rows(xs, n), qr)
                            slope = ca.diag(ca.jacobian(at, xs))
                            stationary.append(ons * slope
                                              + (1 - ons) * (xs - pin[nslots:nslots + m]))
                            kappa = ca.vertcat(kappa, at)
                        nslots += m
                        rows.append(ec[2 * j] * c * kappa / lr)
                expr = ca.vertcat(*rows)
            else:
                expr = ca.vertcat(*[quantity(qname, k) for k in ks])
            self.target_rows.append((i, ks, sum(int(r.numel()) for r in raw),
                                     int(expr.numel())))
            raw.append(expr)
        self.raw_targets = ca.vertcat(*raw) if raw else ca.SX(0, 1)
        self.n_targets = int(self.raw_targets.numel())
        tscale = P.add("tscale", self.n_targets)
        g.append(self.raw_targets * tscale)
        # The stability margin as constraints (no closures): the LDL pivots of
        # D^-1/2 K D^-1/2 - m I, each >= 0, in every case.
        self.n_margin = 0
        if margin and not nc:
            m, s_ref = P.add("margin", 1), P.add("scale", 1)
            for k in range(self.ncases):
                scaled = fns[k].scaled_hessian(qs[k], p, v[k], s_ref)
                g.append(ldl_pivots(scaled - m * ca.SX.eye(self.nq)))
            self.n_margin = self.nq * self.ncases
        g += stationary
        self.n_slots = nslots

        objscale = P.add("objscale", 1)
        effort_ref = P.add("effort_ref", nd)  # 1 / the scale of each variable's effort
        total, effort = 0, 0
        for what, weight in objective:
            if isinstance(what, str) and what == "effort":
                effort = effort + weight * ca.sumsqr(d * effort_ref)
                continue
            qname, ks = selected(what, None)
            total = total + weight * sum(quantity(qname, k) for k in ks)
        fits = [t for t in targets if t.kind == "fit"]
        self.fits = [i for i, t in enumerate(targets) if t.kind == "fit"]
        fitv = P.add("fitv", self.ncases * len(fits))
        fitref = P.add("fitref", len(fits))
        fit_exprs, misfit = [], 0
        for j, t in enumerate(fits):
            if len(t.values) != self.ncases:
                raise ModelError(f"fit of {t.name!r}: {len(t.values)} values for "
                                 f"{self.ncases} load cases; give one per case")
            qname, ks = selected(t.quantity, t.case)
            expr = ca.vertcat(*[quantity(qname, ks[0] if len(ks) == 1 else k)
                                for k in range(self.ncases)])
            miss = (expr - fitv[j * self.ncases:(j + 1) * self.ncases]) * fitref[j]
            misfit = misfit + t.weight * ca.sumsqr(miss) / self.ncases
            fit_exprs.append(expr)
        f = total * objscale + misfit + effort
        x = ca.vertcat(xd, *qs, *nus, xi_slot)
        self.P, self.nd = P, nd
        pv = P.vector()
        self.nlp = {"x": x, "p": pv, "f": f, "g": ca.vertcat(*g)}
        self.functions = ca.Function("design", [x, pv], [f, self.nlp["g"]], ["x", "p"],
                                     ["f", "g"])
        self.measures = ca.Function(
            "design_measures", [x, pv],
            [self.raw_targets, ca.SX(total), ca.vertcat(*fit_exprs) if fit_exprs
             else ca.SX(0, 1), ca.SX(misfit), ca.SX(effort), p, *v])
        self.case_functions = fns
        self.slices = assembly.slices()
        opts = {"ipopt." + k: val for k, val in options.items()}
        opts.update({"print_time": False, "error_on_fail": False})
        self.options = opts
        self.solver = ca.nlpsol("design", "ipopt", self.nlp, opts)
        self._warm = None

    def warm_solver(self):
        """The same NLP's IPOPT started from a previous solution's primal and dual point
        (``warm_start_init_point``: the exchange rounds of a stress bound), built on first
        use."""
        if self._warm is None:
            opts = dict(self.options)
            opts.update({"ipopt." + k: v for k, v in WARM_START_OPTIONS.items()})
            self._warm = ca.nlpsol("design_warm", "ipopt", self.nlp, opts)
        return self._warm

    def evaluate(self, x, pvec):
        """``(raw targets, objective, fit values, misfit, effort, p, [v_k])`` at ``x``."""
        out = self.measures(x, pvec)
        arr = [np.array(o, dtype=float).ravel() for o in out]
        return arr[0], float(arr[1][0]), arr[2], float(arr[3][0]), float(arr[4][0]), arr[5], \
            arr[6:]


# -- the driver --------------------------------------------------------------------------

def _is_factor(c):
    return isinstance(c, (int, float, np.integer, np.floating)) and not isinstance(c, bool)


def _cases_of(loads, cases):
    """``(cases, factors, bases)``: the load lists, each case's load factor, and each
    case's load values at factor 1 (what a load value variable sets)."""
    if cases is None:
        cases = [tuple(loads or ())]
        return cases, [1.0], [load_values(cases[0])]
    cases = list(cases)
    if not cases:
        raise ModelError("cases is empty; give at least one load case")
    if all(_is_factor(c) for c in cases):
        factors = [float(c) for c in cases]
        if not all(math.isfinite(f) for f in factors):
            raise ModelError(f"the load factors of the cases must be finite, got {factors}")
        base = load_values(tuple(loads or ()))
        return ([tuple(with_values(tuple(loads or ()), f * base)) for f in factors], factors,
                [base] * len(factors))
    if loads:
        raise ModelError("give the loads and their load factors (cases=[0.5, 1.0]), or the "
                         "load cases alone (cases=[loads_1, ...]), not loads beside load lists")
    if any(_is_factor(c) for c in cases):
        raise ModelError("cases are all load factors of the loads or all load lists, not a "
                         "mix")
    cases = [tuple(c) for c in cases]
    return cases, [1.0] * len(cases), [load_values(c) for c in cases]


def _rebuild(assembly, problem, p, values):
    """The assembly with parameters ``p`` and the section flexures' ``c = t / 2``."""
    out = with_parameters(assembly, p)
    if not problem.section_names:
        return out
    c = {}
    for fname in problem.section_names:
        e = assembly.element(fname)
        c[fname] = values.get(f"elements.{fname}.thickness", 2.0 * e.c) / 2.0
    return out.with_elements(lambda e: replace(e, c=c[e.name]) if e.name in c else e)


def _expanded(variables, values):
    """``{name: value}`` of every name of every variable (tied names included)."""
    return {n: float(val) for var, val in zip(variables, values) for n in var.names}


def _goal_text(t):
    """A target's goal in words, plain numbers: ``= 30``, ``<= 4e+07``, ``in [a, b]``."""
    if t.kind == "equal":
        return f"= {t.value:.6g}"
    if t.kind == "bound":
        if t.lower is None:
            return f"<= {t.upper:.6g}"
        return f">= {t.lower:.6g}" if t.upper is None else f"in [{t.lower:.6g}, {t.upper:.6g}]"
    return "a fit"


def _goal_of(t):
    if t.kind == "equal":
        return t.value
    if t.kind == "bound":
        return (t.lower, t.upper)
    return list(t.values)


def _miss(t, achieved):
    a = np.asarray(achieved, dtype=float)
    if t.kind == "equal":
        return float(np.max(np.abs(a - t.value)))
    if t.kind == "fit":
        return float(np.max(np.abs(a - np.asarray(t.values))))
    lo = -math.inf if t.lower is None else t.lower
    hi = math.inf if t.upper is None else t.upper
    if _is_stress(t.quantity):
        a = np.abs(a)
    return float(np.max(np.maximum(lo - a, a - hi).clip(min=0.0)))


def check_quantity(assembly: Assembly, loads: Sequence, quantity) -> None:
    """Raise a :class:`ModelError` that names the fix if ``quantity`` is not a quantity of
    the vocabulary (module docstring) for ``assembly`` under ``loads``.

    Examples
    --------
    >>> from sc_casadi import ModelError
    >>> from sc_casadi.analysis.design import check_quantity
    >>> from sc_casadi.reference.studies import cantilever
    >>> check_quantity(cantilever(), [], "points.tip.angle_deg")
    >>> try:
    ...     check_quantity(cantilever(), [], "points.tip.angle")
    ... except ModelError as exc:
    ...     print(exc)
    'points.tip.angle': write points.tip.angle_deg (degrees, as the results write a pose's angle)
    """
    if callable(quantity):
        return
    if not isinstance(quantity, str):
        raise ModelError(f"a quantity is a name or a callable, got {quantity!r}")
    name = quantity.split(".", 2)[-1] if quantity.startswith("cases.") else quantity
    fname = _stressed_flexure(name)
    if fname is not None:
        _stress_kappa(assembly, fname)
        return
    if name in parameter_names(assembly):
        return
    parts = name.split(".")
    if len(parts) == 3 and parts[0] == "elements" and parts[2] in ("thickness", "width"):
        _resolve_name(name, assembly, [tuple(loads)], [load_values(tuple(loads))])
        return
    _CaseFunctions.of(assembly, tuple(loads)).quantity(
        name, *[np.zeros(n) for n in (assembly.nq, assembly.parameters().size,
                                      load_values(tuple(loads)).size,
                                      int(assembly.model().residual.numel()))])


def check_target_varies(assembly: Assembly, loads: Sequence, quantity, variables) -> None:
    """Raise a :class:`ModelError` if a target on ``quantity`` would be on a constant of the
    design: a quantity that neither the equilibrium coordinates nor any of the ``variables``
    (names, or :class:`Variable`) move -- a base frame's pose, a number of the model that is
    not a variable, the compliance (zero) or stiffness (infinite) at a point fixed to the
    base. Such a target is met or missed whatever the optimiser does.

    Examples
    --------
    >>> from sc_casadi import ModelError
    >>> from sc_casadi.analysis.design import check_target_varies
    >>> from sc_casadi.reference.studies import cantilever
    >>> check_target_varies(cantilever(), [], "points.tip.y", ["elements.beam.EI"])
    >>> try:
    ...     check_target_varies(cantilever(), [], "frames.base.x", ["elements.beam.EI"])
    ... except ModelError as exc:
    ...     print(str(exc).split(";")[0])
    'frames.base.x' is a constant of this design (0 whatever the variables)
    """
    if not isinstance(quantity, str):
        return
    name = quantity.split(".", 2)[-1] if quantity.startswith("cases.") else quantity
    if _is_stress(name):
        return
    names = set()
    for v in variables:
        names.update(v.names if isinstance(v, Variable) else (v if isinstance(v, tuple)
                                                              else (v,)))
    names = {n.split(".", 2)[-1] if n.startswith("cases.") else n for n in names}
    if _plain_quantity(name, assembly):
        if name in names:
            return
        raise ModelError(f"{quantity!r} is a number of the model or the loads that is not a "
                         "variable of this design: a target on it is a constant; make it a "
                         "variable or remove the target")
    loads = tuple(loads)
    fns = _CaseFunctions.of(assembly, loads)
    expr = fns._expr(name)
    if ca.depends_on(expr, fns.q):
        return
    pidx, vidx = [], []
    for n in names:
        parts = n.split(".")
        if parts[0] == "loads":
            vidx.append(load_value_index(loads, n))
        elif len(parts) == 3 and parts[0] == "elements" and parts[2] in _SECTION_KEYS:
            pidx.append(parameter_index(assembly, f"elements.{parts[1]}.EI"))
        elif n in parameter_names(assembly):
            pidx.append(parameter_index(assembly, n))
    for sym, idx in ((fns.p, pidx), (fns.v, vidx)):
        if idx and sym.numel():
            jac = ca.jacobian(expr, sym)
            if any(jac[:, i].nnz() for i in idx):
                return
    value = float(fns.quantity(name, np.zeros(assembly.nq), assembly.parameters(),
                               load_values(loads), np.zeros(int(fns.nu.numel()))))
    why = ""
    if name.split(".")[0] in ("compliance", "stiffness"):
        why = (f": {name.split('.')[1]!r} does not move with the coordinates (fixed to the "
               "base), so its compliance is zero and its stiffness infinite")
    raise ModelError(f"{quantity!r} is a constant of this design ({value:.6g} whatever the "
                     f"variables){why}; target a point or frame that the equilibrium moves, "
                     "or make the number it depends on a variable")


def _solves_kkt(quantity):
    if not isinstance(quantity, str):
        return False
    name = quantity.split(".", 2)[-1] if quantity.startswith("cases.") else quantity
    return name.split(".")[0] in ("compliance", "stiffness")


def check_design_size(assembly: Assembly, ncases: int, quantities, margin: bool = False) -> int:
    r"""The symbolic work of a design, or a :class:`ModelError` before it is built when it
    exceeds :data:`DESIGN_WORK_LIMIT`: per load case, :math:`(n_q + n_c)^3` for each
    compliance or stiffness quantity among ``quantities`` (targets and objective terms) and
    for the stability margin's factorisation (``margin``).

    Examples
    --------
    >>> from sc_casadi.analysis.design import check_design_size
    >>> from sc_casadi.reference.studies import cantilever
    >>> check_design_size(cantilever(), 2, ["compliance.tip.y"])
    54
    """
    size = assembly.nq + int(assembly.model().residual.numel())
    terms = sum(1 for q in quantities if _solves_kkt(q)) + (1 if margin else 0)
    work = int(ncases * terms * size**3)
    if work > DESIGN_WORK_LIMIT:
        raise ModelError(
            f"the design is too large to build: {ncases} load case{'s' if ncases != 1 else ''}"
            f" x {terms} compliance, stiffness or stability-margin term"
            f"{'s' if terms != 1 else ''} x ({size} coordinates and closure rows)^3 = {work} "
            f"units of symbolic work, above the limit {DESIGN_WORK_LIMIT:g} (about half a "
            "minute and 1.5 GB): use fewer cases, fewer coordinates (a lower n, fewer "
            "flexures), or a pose target instead of a compliance")
    return work


def with_design(assembly: Assembly, loads: Sequence, values: Mapping) -> tuple:
    r"""The assembly and loads with the design variables ``values`` (``{name: value}``, as
    :attr:`DesignResult.values`) set: the optimum of a design rebuilt from its numbers.

    A section variable sets :math:`EI = E w t^3 / 12` and :math:`c = t / 2` (the other
    dimension kept); a load value without a ``cases.K.`` prefix is the value of ``loads``.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Point
    >>> from sc_casadi.analysis.design import with_design
    >>> beam = Flexure.from_section("beam", length=0.05, E=2e11, width=0.01, thickness=1e-3)
    >>> chain, _ = with_design(Chain([beam], points={"tip": Point("beam")}), [],
    ...                        {"elements.beam.thickness": 2e-3})
    >>> round(chain.element("beam").EI / beam.EI, 12), chain.element("beam").c
    (8.0, 0.001)
    """
    loads = tuple(loads)
    p, v = np.array(assembly.parameters(), dtype=float), np.array(load_values(loads))
    sections = {}
    for name, value in values.items():
        (kind, detail), _ = _resolve_name(name, assembly, [loads], [v])
        if kind == "p":
            p[detail] = value
        elif kind == "v":
            v[detail[0][1]] = value
        else:
            sections.setdefault(detail[0], {})[detail[1]] = float(value)
    c = {}
    for fname, dims in sections.items():
        e = assembly.element(fname)
        t0 = 2.0 * e.c
        t, w = dims.get("thickness", t0), dims.get("width", 12.0 * e.EI / (e.E * t0**3))
        p[parameter_index(assembly, f"elements.{fname}.EI")] = e.E * w * t**3 / 12.0
        c[fname] = t / 2.0
    out = with_parameters(assembly, p)
    if c:
        out = out.with_elements(lambda e: replace(e, c=c[e.name]) if e.name in c else e)
    return out, tuple(with_values(loads, v))


def _run(assembly, case_spec, variables, targets, objective, *, stability_margin=0.0,
         options=None):
    cases, factors, bases = case_spec
    if not isinstance(assembly, Assembly):
        raise ModelError(f"a design needs a Chain or Mechanism, got {type(assembly).__name__}")
    for c in cases:
        check_loads(c, assembly)
    variables = _variables(variables)
    if not variables:
        raise ModelError("a design needs at least one variable")
    # The file's key paths are names too: the model's names inside, the given ones outside.
    given = [var.name for var in variables]
    variables = [replace(var, name=model_name(var.name, assembly, cases[0]),
                         tied=tuple(model_name(n, assembly, cases[0]) for n in var.tied))
                 for var in variables]
    targets = list(targets or ())
    for t in targets:
        if not isinstance(t, Target):
            raise ModelError(f"targets are Target objects (Target.equal, .bound, .fit); got "
                             f"{t!r}")
    targets = [t if model_name(t.quantity, assembly, cases[0]) == t.quantity else
               replace(t, quantity=model_name(t.quantity, assembly, cases[0]),
                       label=t.label or t.name) for t in targets]
    objective = [(model_name(w, assembly, cases[0]), weight) for w, weight in objective]
    check_design_size(assembly, len(cases), [t.quantity for t in targets]
                      + [w for w, _ in objective], stability_margin > 0)
    for t in targets:
        check_target_varies(assembly, cases[0], t.quantity, variables)
    opts = dict(DESIGN_IPOPT_OPTIONS)
    opts.update(options or {})
    resolved = [(var,) + _resolve_variable(var, assembly, cases, bases) for var in variables]
    for var in variables:
        _check_domain(var, assembly)
    _check_distinct(assembly, resolved)
    kinds = tuple((var.name, where) for var, where, _ in resolved)
    problem = DesignProblem.of(assembly, cases, kinds, targets, objective, opts,
                               margin=stability_margin > 0)

    # The start: the variables' initial values, each case's equilibrium there (the loading
    # branch), multipliers by least squares.
    starts = np.array([var.initial if var.initial is not None else start
                       for var, _, start in resolved], dtype=float)
    for var, s in zip(variables, starts):
        if not var.lower <= s <= var.upper:
            raise ModelError(f"variable {var.name!r}: its start {float(s):.6g} is outside "
                             f"its bounds [{var.lower:.6g}, {var.upper:.6g}]; give initial= "
                             "inside them")
    sd = np.array([_scale_of(var, s) for var, s in zip(variables, starts)])
    effort_ref = [1.0 / _effort_scale(var, s) for var, s in zip(variables, starts)]
    e_sec = []
    for fname in problem.section_names:
        e = assembly.element(fname)
        t0 = 2.0 * e.c
        e_sec += [e.E, t0, 12.0 * e.EI / (e.E * t0**3)]
    nq, nc, ncases = problem.nq, problem.nc, problem.ncases
    nt = problem.n_targets
    values = {"sd": sd, "effort_ref": effort_ref, "p0": assembly.parameters(),
              "sections": e_sec,
              "margin": stability_margin, "scale": 1.0,
              "eqw": np.ones(nq * ncases), "nuscale": 1.0, "tscale": np.ones(nt),
              "objscale": 1.0, "case_factor": factors,
              "fitv": [v for i in problem.fits for v in targets[i].values],
              "fitref": [1.0 / max(max(abs(v) for v in t.values), _TINY)
                         if any(t.values) else 1.0 for t in (targets[i] for i in problem.fits)],
              "stress_xi": np.concatenate([np.zeros(0)] + [
                  _pinned_sections(m) for *_, m in problem.stress_slots]),
              "stress_on": np.zeros(problem.n_slots),
              "stress_Ec": [x for f in problem.stress_flexures
                            for x in (assembly.element(f).E, assembly.element(f).c)]}
    for k, c in enumerate(cases):
        values[f"v{k}"] = load_values(c)
    x_design = starts / sd
    x0 = np.concatenate([x_design, np.zeros((nq + nc) * ncases), values["stress_xi"]])
    *_, p_start, v_start = problem.evaluate(x0, problem.P.pack(values))
    names = given
    start_assembly = _rebuild(assembly, problem, p_start, _expanded(variables, starts))
    scale = start_assembly.stiffness_scale()
    nuscale = scale / start_assembly.characteristic_length()
    qs, nus, eqw, notes, initial = [], [], [], [], []
    for k, c in enumerate(cases):
        loads_k = with_values(c, v_start[k])
        res = solve_equilibrium(start_assembly, loads_k)
        initial.append(res)
        if not res.converged:
            notes.append(f"case {k}: the equilibrium at the start did not converge "
                         f"({res.message}); the optimiser starts from it anyway")
        q = np.asarray(res.q_vector, dtype=float)
        qs.append(q)
        weights = problem_for(start_assembly, loads_k).weights(q, p_start, v_start[k], scale)
        eqw.append(1.0 / np.array(weights[1], dtype=float).ravel())
        if nc:
            grad, jac = problem.case_functions[k].numeric(q, p_start, v_start[k])
            nu = -np.linalg.lstsq(np.array(jac, dtype=float).T,
                                  np.array(grad, dtype=float).ravel(), rcond=None)[0]
            nus.append(nu / nuscale)
    values.update({"eqw": np.concatenate(eqw) if eqw else np.zeros(0), "nuscale": nuscale})
    x0 = np.concatenate([x_design, *qs, *nus, values["stress_xi"]])
    raw0, obj0, *_ = problem.evaluate(x0, problem.P.pack(values))
    lbg, ubg = [np.zeros(problem.n_equilibrium)], [np.zeros(problem.n_equilibrium)]
    tscale = np.ones(nt)
    for i, _, row, n in problem.target_rows:
        t = targets[i]
        goal = [abs(b) for b in (t.value, t.lower, t.upper) if b is not None]
        ref = max(goal + [float(np.max(np.abs(raw0[row:row + n])))])
        tscale[row:row + n] = 1.0 / ref if ref > 0 else 1.0
        s = tscale[row:row + n]
        if t.kind == "equal":
            lo = hi = t.value * s
        elif _is_stress(t.quantity):
            lo, hi = -t.upper * s, t.upper * s
        else:
            lo = -np.inf * s if t.lower is None else t.lower * s
            hi = np.inf * s if t.upper is None else t.upper * s
        lbg.append(np.broadcast_to(lo, (n,)))
        ubg.append(np.broadcast_to(hi, (n,)))
    values["tscale"] = tscale
    values["margin"], values["scale"] = stability_margin, scale
    lbg.append(np.zeros(problem.n_margin))
    ubg.append(np.full(problem.n_margin, np.inf))
    lbg.append(np.zeros(problem.n_slots))
    ubg.append(np.zeros(problem.n_slots))
    values["objscale"] = 1.0 / abs(obj0) if abs(obj0) > 0 else 1.0
    pvec = problem.P.pack(values)
    free = x0.size - sd.size - problem.n_slots
    lbx = np.concatenate([[v.lower for v in variables] / sd, np.full(free, -np.inf),
                          np.full(problem.n_slots, -1.0)])
    ubx = np.concatenate([[v.upper for v in variables] / sd, np.full(free, np.inf),
                          np.full(problem.n_slots, 1.0)])
    bounds = {"lbx": lbx, "ubx": ubx, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}
    # Solve; then the exchange rounds of a stress bound (module docstring): the exact peaks
    # of the optimiser's curvature, and again from there with the exchanged sections moved
    # to its stationary points, until no peak exceeds its bound.
    nd = len(names)
    solver, start, hist, iterations, rounds = problem.solver, {"x0": x0}, [], 0, 0
    while True:
        sol = solver(p=pvec, **start, **bounds)
        stats = solver.stats()
        x = np.array(sol["x"], dtype=float).ravel()
        lam = np.array(sol["lam_g"], dtype=float).ravel()
        solved = bool(stats.get("success", False)) and bool(np.all(np.isfinite(x)))
        its = stats.get("iterations", {}) or {}
        hist.append({k: list(its.get(k, ()))[0 if not hist else 1:]
                     for k in ("obj", "inf_pr", "inf_du")})
        iterations += int(stats.get("iter_count", 0))
        raw, obj, fitvals, misfit, effort, p_opt, v_opt = problem.evaluate(x, pvec)
        best = _rebuild(assembly, problem, p_opt, _expanded(variables, x[:nd] * sd))
        peaks = _exact_peaks(problem, best, x[nd:nd + nq * ncases], nq)
        over = [(i, k, sig) for (i, k), sig in _case_peaks(peaks).items()
                if sig > targets[i].upper * (1.0 + STRESS_RTOL)]
        if not solved or not over or rounds == EXCHANGE_ROUNDS:
            break
        # Each peak over its bound: a pinned section of its target and case is moved there
        # and held at the stationary point it is.
        x, moved = x.copy(), False
        for i, _, k, r, first, m in problem.stress_slots:  # per stretch r
            sig, at = peaks.get((i, k, r), (0.0, 0.0))
            free = [j for j in range(first, first + m) if values["stress_on"][j] == 0.0]
            if sig > targets[i].upper * (1.0 + STRESS_RTOL) and free:
                values["stress_on"][free[0]] = 1.0
                x[x.size - problem.n_slots + free[0]] = at
                moved = True
        if not moved:
            break
        rounds += 1
        pvec = problem.P.pack(values)
        solver = problem.warm_solver()
        start = {"x0": x, "lam_g0": sol["lam_g"], "lam_x0": sol["lam_x"]}
    if solved and over:
        notes.append("; ".join(
            f"cases.{k}.{targets[i].name}: the exact peak {sig:.10g} exceeds the bound "
            f"{targets[i].upper:.10g} after {rounds} exchange round{'s' if rounds != 1 else ''}"
            for i, k, sig in over))
    history = MappingProxyType({
        name: tuple(float(a) * f for h in hist for a in h[key])
        for name, key, f in (("objective", "obj", 1.0 / values["objscale"]),
                             ("infeasibility", "inf_pr", 1.0),
                             ("dual_infeasibility", "inf_du", 1.0))})
    objscale = values["objscale"]
    optimum = dict(zip(names, (x[:nd] * sd).tolist()))
    loads_opt = tuple(tuple(with_values(c, v_opt[k])) for k, c in enumerate(cases))

    # The optimiser's equilibria, and each case again from rest by the plain solver.
    equilibria, resolved_eq, bad, stable = [], [], [], True
    best_scale = best.stiffness_scale()
    for k in range(ncases):
        q = x[len(names) + k * nq:len(names) + (k + 1) * nq]
        prob = problem_for(best, loads_opt[k])
        found = Solved(q, 1.0, stats.get("return_status", ""), iterations=iterations)
        equilibria.append(equilibrium_result(found, chain=best, loads=loads_opt[k],
                                             problem=prob, parameters=p_opt,
                                             values=v_opt[k], scale=best_scale))
        again = solve_equilibrium(best, loads_opt[k])
        resolved_eq.append(again)
        stable = stable and again.converged and again.stable
        gap = float(np.max(np.abs(again.q_vector - q))) if q.size else 0.0
        if not again.converged:
            bad.append(f"case {k}: the plain solver did not converge at the optimum "
                       f"({again.message})")
        elif gap > BRANCH_TOL * max(1.0, float(np.max(np.abs(q))) if q.size else 1.0):
            bad.append(f"case {k}: loading from rest at the optimum reaches another branch "
                       f"(coordinates differ by {gap:.3g} rad)")
        elif not again.stable:
            bad.append(f"case {k}: the equilibrium at the optimum is unstable")
        elif stability_margin > 0:
            margin = prob.verify(again.q_vector, p_opt, v_opt[k], best_scale).margin
            if not margin >= stability_margin:
                bad.append(f"case {k}: stability margin {margin:.3g} below the required "
                           f"{stability_margin:g} (smallest eigenvalue of D^-1/2 K D^-1/2)")
    reports, missed = [], []
    for i, ks, row, n in problem.target_rows:
        t = targets[i]
        a = raw[row:row + n]
        s = values["tscale"][row:row + n]
        mult = -lam[problem.n_equilibrium + row:problem.n_equilibrium + row + n] * s / objscale
        if _is_stress(t.quantity):  # report the exact peak per case, its multiplier summed
            a = np.array([_case_peaks(peaks)[i, k] for k in ks])
            # d objective / d sigma: both bounds +-sigma move with it.
            mult = -np.abs(mult.reshape(len(ks), -1)).sum(axis=1)
        miss = _miss(t, a)
        # met within TARGET_RTOL of its yardstick (the goal's size, or the start's value)
        ref = 1.0 / float(np.min(s)) if s.size else 1.0
        if not _is_stress(t.quantity) and not miss <= TARGET_RTOL * ref:
            got = ", ".join(f"{v:.6g}" for v in a)
            missed.append(f"{t.name}: missed by {miss:.3g} (goal {_goal_text(t)}, reached "
                          f"{got})")
        tol = 1e-6 * max(1.0, *(abs(b) for b in (t.value, t.lower, t.upper) if b is not None))
        active = t.kind == "equal" or bool(np.any([
            b is not None and np.any(np.abs(a - b) <= tol) for b in (t.lower, t.upper)]))
        reports.append(TargetReport(t.name, t.kind, _goal_of(t), ks, tuple(a.tolist()),
                                    tuple(float(m) for m in mult), active, miss, t))
    for j, t in enumerate(targets[i] for i in problem.fits):
        a = fitvals[j * ncases:(j + 1) * ncases]
        reports.append(TargetReport(t.name, "fit", _goal_of(t), tuple(range(ncases)),
                                    tuple(a.tolist()), None, False, _miss(t, a), t))
    verified = solved and not bad and not over and not missed
    if not solved:
        notes.insert(0, f"IPOPT did not solve the design problem: "
                        f"{stats.get('return_status', 'unknown')}")
    notes += bad
    if solved:
        notes += [f"a target is not met: {m}" for m in missed]
    return DesignResult(
        values=MappingProxyType(optimum), assembly=best, loads=loads_opt,
        equilibria=tuple(equilibria), resolved=tuple(resolved_eq),
        objective=float(obj + (misfit + effort) / objscale), targets=tuple(reports),
        ipopt_status=str(stats.get("return_status", "unknown")),
        iterations=iterations, history=history, exchange_rounds=rounds, solved=solved,
        verified=verified, converged=verified, stable=stable, message="; ".join(notes),
        problem=problem, nlp_point=MappingProxyType({"x": x, "p": pvec, "x0": x0, **bounds}),
        load_factors=tuple(factors), start_values=MappingProxyType(dict(zip(names,
                                                                         starts.tolist()))),
        initial=tuple(initial))


# -- accuracy: the optimum's truncation estimate, and n raised until it is met -------------------

def _jsonable_accuracy(acc):
    return {k: ([dict(t) for t in v] if k == "targets" else dict(v) if isinstance(v, Mapping)
                else v) for k, v in acc.items()}


def _plain_quantity(name, assembly):
    """Whether the quantity ``name`` is a number of the model or the loads (a variable, a
    parameter, a load value), which no truncation changes."""
    if not isinstance(name, str):
        return False
    parts = name.split(".")
    return (name in parameter_names(assembly) or parts[0] == "loads"
            or (len(parts) == 3 and parts[0] == "elements" and parts[2] in _SECTION_KEYS))


_SECTION_KEYS = ("thickness", "width")


def _value_at(result, quantity):
    """The quantity (of the vocabulary, without a ``cases.K.`` prefix; not a plain number)
    at the equilibrium ``result``, of whatever ``n`` its flexures have."""
    fname = _stressed_flexure(quantity)
    if fname is not None:
        return float(result.flexures[fname].max_stress)
    assembly, loads = result.chain, tuple(result.loads)
    fns = _CaseFunctions.of(assembly, loads)
    q = np.asarray(result.q_vector, dtype=float)
    p, v = np.asarray(assembly.parameters(), dtype=float), load_values(loads)
    nu = np.zeros(int(fns.nu.numel()))
    if nu.size:
        grad, jac = fns.numeric(q, p, v)
        nu = -np.linalg.lstsq(np.array(jac, dtype=float).T, np.array(grad, dtype=float).ravel(),
                              rcond=None)[0]
    return float(fns.quantity(quantity, q, p, v, nu))


def _allowed_change(quantity, values, tolerance, length):
    """What the quantity may change from ``n`` to ``n + 2`` within ``tolerance``: a position
    ``tolerance`` times the mechanism's length, an angle (degrees) ``tolerance`` rad, anything
    else ``tolerance`` of its size."""
    if isinstance(quantity, str) and quantity.split(".")[0] in ("points", "frames"):
        if quantity.endswith(".angle_deg"):
            return math.degrees(tolerance)
        return tolerance * length
    return tolerance * max(max((abs(a) for a in values), default=0.0), _TINY)


def _design_accuracy(res, tolerance):
    """``(within, accuracy, estimates, notes)`` of a design result: every re-solved case's
    truncation estimate and every target quantity at ``n`` against ``n + 2`` (the
    estimate's refined equilibrium)."""
    estimates, notes, ok = [], [], True
    for k, eq in enumerate(res.resolved):
        est = estimate_truncation(eq, tolerance=tolerance) if eq.converged else None
        estimates.append(est)
        if est is None:
            ok = False
            continue
        if not est.converged:
            ok = False
            notes.append(f"case {k}: no truncation estimate ({est.message})")
        elif not est.within_tolerance:
            ok = False
            notes.append(f"case {k}: {est.warning}")
    assembly = res.assembly
    length = assembly.characteristic_length()
    rows = []
    for r in res.targets:
        t = r.target
        quantity = t.quantity if t is not None else r.name
        if isinstance(quantity, str):
            quantity = _case_prefix(quantity, len(res.resolved))[1]
        row = {"quantity": quantity if isinstance(quantity, str)
               else getattr(quantity, "__name__", "callable"),
               "cases": list(r.cases), "estimate": [], "allowed": [], "within_tolerance": True}
        rows.append(row)
        if _plain_quantity(quantity, assembly):
            row["estimate"] = [0.0] * len(r.cases)
            row["allowed"] = [0.0] * len(r.cases)
            continue
        if callable(quantity):  # a function of one n's coordinates: the pose estimate only
            row["estimate"] = row["allowed"] = None
            continue
        for k in r.cases:
            est = estimates[k]
            if est is None or not est.converged or est.refined is None:
                row["within_tolerance"] = False
                row["estimate"].append(math.nan)
                row["allowed"].append(math.nan)
                continue
            a, b = _value_at(res.resolved[k], quantity), _value_at(est.refined, quantity)
            change, allowed = abs(a - b), _allowed_change(quantity, (a, b), tolerance, length)
            row["estimate"].append(change)
            row["allowed"].append(allowed)
            if not change <= allowed:
                row["within_tolerance"] = False
                notes.append(f"{r.name}: {a:.6g} at the design's n changes by {change:.3g} "
                             f"with two terms more (case {k}), above the {allowed:.3g} the "
                             f"tolerance {tolerance:g} allows")
        ok = ok and row["within_tolerance"]
    n = {e.name: e.n for e in assembly.elements
         if e.kind == "flexure" and e.model == "smooth_curvature"}
    acc = {"tolerance": tolerance, "within_tolerance": bool(ok), "n": n, "refinements": 0,
           "targets": rows}
    return ok, acc, tuple(estimates), notes


def _accurate(solve, mechanism, variables, *, tolerance, refine, max_terms):
    """``solve(assembly, variables)`` (a design), then, while its optimum is not accurate at
    its ``n`` (:func:`_design_accuracy`) and ``refine``, every smooth flexure two terms more
    and the design optimised again from the last optimum, up to ``max_terms``. The result
    is ``verified`` only if its last optimum is accurate; otherwise ``message`` says why.

    Only an optimum verified at its ``n`` is refined: one that fails for another reason
    (loading from rest reaches another branch, unstable, a stability margin or a target
    missed) stays so with more terms, and the next round starts each case from rest at the
    optimum's values, where such an optimum's branch is not (a post-buckled optimum came
    back on the other branch, its target infeasible)."""
    variables = _variables(variables)
    first = res = solve(mechanism, variables)
    assembly, rounds, stopped = mechanism, 0, ""
    while True:
        ok, acc, estimates, notes = _design_accuracy(res, tolerance)
        grow = {e.name for e in assembly.elements if e.kind == "flexure"
                and e.model == "smooth_curvature" and e.n + REFINE_BY <= max_terms}
        if ok or not refine or not res.verified or not grow:
            break
        start = [replace(var, initial=min(max(res.values[var.name], var.lower), var.upper))
                 for var in variables]
        try:
            nxt = solve(refined(assembly, grow), start)
        except ModelError as exc:  # the refined design too large to build
            stopped = f"n not raised further: {exc}"
            break
        assembly, res, rounds = refined(assembly, grow), nxt, rounds + 1
    if stopped:
        notes.append(stopped)
    acc["refinements"] = rounds
    message = res.message
    verified = res.verified
    if not ok:
        verified = False
        why = "; ".join(notes) or "the truncation estimate could not be taken"
        limit = (f" (n raised {rounds} time{'s' if rounds != 1 else ''}, to at most "
                 f"{max_terms})" if refine and rounds else "")
        message = "; ".join(m for m in (message, f"not accurate at its n{limit}: {why}") if m)
    return replace(res, accuracy=MappingProxyType(acc), estimates=estimates,
                   verified=verified, converged=verified and res.solved,
                   message=message, start_values=first.start_values, initial=first.initial)


def optimize_design(mechanism: Assembly, loads: Sequence = (), variables=(),
                    targets: Sequence[Target] = (), minimize=None, *,
                    cases: Sequence[Sequence] | None = None, stability_margin: float = 0.0,
                    options: Mapping[str, object] | None = None,
                    tolerance: float = DEFAULT_TOLERANCE, refine: bool = True,
                    max_terms: int = MAX_AUTO_TERMS) -> DesignResult:
    r"""Choose numbers of a mechanism and its loads to meet targets at a minimum objective.

    Parameters
    ----------
    mechanism : Chain or Mechanism
        The design at its start values (closures allowed, contacts not).
    loads : sequence of Load
        The one load case (or give ``cases``).
    variables : mapping of str to (lower, upper[, initial]), or sequence of Variable
        The numbers to choose, by name (:mod:`sc_casadi.model.parameters`: ``elements.F.EI``,
        ``elements.F.length``, ``points.N.at_y``, ``springs.S.stiffness``,
        ``loads.I.tension``, ``cases.K.loads.I.fx``; ``elements.F.thickness`` / ``.width``
        for a rectangular section, :math:`EI = E w t^3 / 12`, :math:`c = t/2`), or by the
        scenario file's key path (``model.chain[2].flexure.thickness``,
        ``model.points.t1.at[1]``, ``loads[0].tendon.tension``: :func:`model_name`), the
        result's ``values`` keyed as given. A load value without a ``cases.K.`` prefix is
        the same in every case.
    targets : sequence of Target
        Equalities, bounds and fits on quantities (module docstring).
    minimize : str, callable or sequence of (quantity, weight), optional
        The objective: a quantity (a per-case one summed over the cases, or ``cases.K.``
        for one), a callable ``(q, p, v) -> SX`` summed over cases, or a weighted sum of
        them. Without one (and without fits) the problem is a feasibility problem: the
        equality targets are met together, or, when IPOPT cannot meet them (infeasible
        within the bounds), in least squares -- :math:`\min \sum_j w_j ((y_j - y_j^*) /
        s_j)^2` with :math:`s_j = |y_j^*|` (1 for a goal of 0), the bounds still hard --
        with ``reachable`` False, each equality target's ``miss`` in ``targets``, and a
        ``message`` that names each missed target, its goal, the value reached and the miss.
    cases : sequence of load lists, optional
        Several load cases (all with the same assembly); each gets its own ``q``.
    stability_margin : float, default 0
        Required smallest eigenvalue :math:`m` of :math:`D^{-1/2} K D^{-1/2}` (each
        coordinate's share of its own elastic stiffness that is left) in every case. Without
        closures it is a constraint of the NLP -- the pivots of the factorisation
        :math:`D^{-1/2} K D^{-1/2} - m I = L\,\mathrm{diag}(\delta)\,L^T`, all
        :math:`\delta_i \ge 0`, smooth where the matrix is positive definite --; with
        closures (a reduced Hessian) it is checked at verification only.
    options : dict, optional
        IPOPT options (default :data:`DESIGN_IPOPT_OPTIONS`).
    tolerance : float, default 1e-3
        The accuracy the optimum must have at its ``n`` (positions as a fraction of the
        mechanism's length, angles in rad, any other target quantity as a fraction of its
        size): every case's truncation estimate
        (:func:`~sc_casadi.analysis.accuracy.estimate_truncation`) and every target
        quantity's change from ``n`` to ``n + 2`` within it.
    refine : bool, default True
        Where the optimum is not accurate, give every smooth-curvature flexure two terms more
        and optimise again from the last optimum, until it is (or ``max_terms``); without,
        an inaccurate optimum is only reported (``verified`` False, the reason in
        ``message``).
    max_terms : int, default 24
        The most terms a flexure gets by ``refine``.

    Returns
    -------
    DesignResult
        ``values``, ``equilibria``, ``targets`` (each achieved value and multiplier),
        ``objective``, ``ipopt_status``, ``history``, ``solved``, ``verified``,
        ``converged``; ``message`` says what failed.

    Examples
    --------
    The thinnest strip that carries a tip force within a stress limit (the root stress of
    a cantilever, :math:`6 P x_{tip} / (w t^2) = \sigma` with the deflected tip's lever
    arm :math:`x_{tip}`):

    >>> from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design
    >>> beam = Flexure.from_section("beam", length=0.05, E=2e11, width=0.01, thickness=1e-3,
    ...                             n=8)
    >>> chain = Chain([beam], points={"tip": Point("beam")})
    >>> res = optimize_design(chain, [Force("tip", (0.0, 1.0))],
    ...                       {"elements.beam.thickness": (1e-4, 2e-3)},
    ...                       [Target.bound("flexures.beam.max_stress", upper=3e8)],
    ...                       minimize="elements.beam.thickness")
    >>> t = res.values["elements.beam.thickness"]
    >>> x_tip = res.equilibria[0].points["tip"].x
    >>> res.converged, res.targets[0].active, round(6 * 1.0 * x_tip / (0.01 * t**2) / 3e8, 6)
    (True, True, 1.0)
    """
    case_spec = _cases_of(loads, cases)

    def solve(assembly, variables):
        res = _run(assembly, case_spec, variables, targets, _objective_terms(minimize),
                   stability_margin=stability_margin, options=options)
        if res.solved or minimize is not None or not any(
                isinstance(t, Target) and t.kind == "equal" for t in targets):
            return res
        return _least_squares(assembly, case_spec, variables, targets, res,
                              stability_margin=stability_margin, options=options)

    return _accurate(solve, mechanism, variables, tolerance=tolerance, refine=refine,
                     max_terms=max_terms)


def _least_squares(mechanism, case_spec, variables, targets, failed, *, stability_margin,
                   options):
    r"""The closest the design comes to equality targets it cannot meet together.

    ``failed`` is the equality form's result (IPOPT did not solve it). The problem is solved
    again with every equality target a least-squares term,
    :math:`\min \sum_j w_j\,((y_j - y_j^*) / s_j)^2` (:math:`s_j = |y_j^*|`, or 1 for a goal
    of 0; a fit's weight and scaling, :meth:`Target.fit`) plus a small effort term
    :math:`10^{-8} \sum_i (d_i / s_i)^2` that picks one among equal compromises; bounds (a
    stress, a tension limit) stay hard. The result reports each equality target with its
    ``miss``; ``reachable`` is False when one is missed, and ``message`` names each target,
    its goal, the value reached and the miss.
    """
    ncases = len(case_spec[0])
    original = {}
    lsq = []
    for t in targets:
        if t.kind != "equal":
            lsq.append(t)
            continue
        fit = Target.fit(t.quantity if t.case is None or not isinstance(t.quantity, str)
                         else f"cases.{t.case}.{t.quantity}", [t.value] * ncases,
                         weight=t.weight, label=t.name)
        original[id(fit)] = t
        lsq.append(fit)
    closest = _run(mechanism, case_spec, variables, lsq, [("effort", 1e-8)],
                   stability_margin=stability_margin, options=options)
    reports, misses = [], []
    for r in closest.targets:
        t = original.get(id(r.target))
        if t is None:
            reports.append(r)
            continue
        one = _case_prefix(t.quantity, ncases)[0] if isinstance(t.quantity, str) else None
        one = t.case if one is None else one
        cases_t = r.cases if one is None else (one,)
        achieved = r.achieved if one is None else (r.achieved[one],)
        miss = _miss(t, achieved)
        met = miss <= 1e-6 * max(abs(t.value), *(abs(a) for a in achieved))
        reports.append(TargetReport(t.name, "equal", t.value, tuple(cases_t), tuple(achieved),
                                    None, met, miss, t))
        if not met:
            got = ", ".join(f"{a:.6g}" for a in achieved)
            misses.append(f"{t.name} = {t.value:.6g} missed by {miss:.3g} (reached {got})")
    status = failed.ipopt_status
    if not misses:
        message = (f"the equality form failed ({status}); the targets were met by least "
                   "squares")
        reachable = True
    else:
        at = ", ".join(f"{n} = {v:.6g}" for n, v in closest.values.items())
        message = (f"the targets cannot all be met (IPOPT on the equalities: {status}); "
                   f"least squares, the bounds held: {'; '.join(misses)} (at {at})")
        reachable = False
    if closest.message:
        message += "; " + closest.message
    # verified means every target met: a compromise between targets is not
    verified = closest.verified and reachable
    return replace(closest, targets=tuple(reports), reachable=reachable, message=message,
                   verified=verified, converged=verified)


def solve_inverse(mechanism: Assembly, loads: Sequence = (), free=(), targets=(), *,
                  cases: Sequence[Sequence] | None = None, stability_margin: float = 0.0,
                  options: Mapping[str, object] | None = None,
                  tolerance: float = DEFAULT_TOLERANCE, refine: bool = True,
                  max_terms: int = MAX_AUTO_TERMS) -> DesignResult:
    r"""Inverse statics: the load magnitudes that bring the mechanism to target poses.

    The free load values (tendon tensions, force components, moments: ``loads.I.FIELD``
    with bounds) are the variables; the targets are equalities. Among the loads that reach
    them the answer has the least effort :math:`\sum_i (u_i / s_i)^2` (:math:`s_i` each
    value's yardstick: its largest finite bound, else its start value, else 1). If IPOPT
    finds the targets unreachable within the bounds, the problem is solved again in least
    squares, :math:`\min \sum_j ((y_j - y_j^*) / s_j)^2` plus a small effort term (the
    fallback of :func:`optimize_design` without an objective), and the result has
    ``reachable`` False and a message naming each target, its goal, the closest reachable
    value and the miss.

    Parameters
    ----------
    mechanism : Chain or Mechanism
    loads : sequence of Load
        The loads, at their start values.
    free : mapping of str to (lower, upper[, initial]), or sequence of Variable
    targets : mapping of quantity to value, or sequence of Target
        E.g. ``{"points.pad.angle_deg": 120.0}``.

    Returns
    -------
    DesignResult

    Examples
    --------
    The tip force that bends a cantilever tip to a given height, and an unreachable one:

    >>> from sc_casadi import Force, solve_inverse
    >>> from sc_casadi.reference.studies import cantilever
    >>> res = solve_inverse(cantilever(), [Force("tip", (0.0, 0.1))],
    ...                     {"loads.0.fy": (0.0, 1.0)}, {"points.tip.y": 0.1621})
    >>> res.converged, res.reachable, round(res.values["loads.0.fy"], 3)
    (True, True, 0.5)
    >>> far = solve_inverse(cantilever(), [Force("tip", (0.0, 0.1))],
    ...                     {"loads.0.fy": (0.0, 1.0)}, {"points.tip.y": 0.9})
    >>> far.reachable, round(far.values["loads.0.fy"], 6), round(far.targets[0].achieved[0], 4)
    (False, 1.0, 0.3017)
    """
    if isinstance(targets, Mapping):
        targets = [Target.equal(q, v) for q, v in targets.items()]
    targets = list(targets)
    for t in targets:
        if not isinstance(t, Target) or t.kind != "equal":
            raise ModelError("solve_inverse takes equality targets ({quantity: value}); use "
                             "optimize_design for bounds and fits")
    cases = _cases_of(loads, cases)
    ncases = len(cases[0])
    for var in _variables(free):
        if not _case_prefix(var.name, ncases)[1].startswith("loads."):
            raise ModelError(f"solve_inverse frees load values (loads.I.FIELD); {var.name!r} "
                             "is not one: use optimize_design")

    def solve(assembly, variables):
        res = _run(assembly, cases, variables, targets, [("effort", 1.0)],
                   stability_margin=stability_margin, options=options)
        if res.solved:
            return res
        return _least_squares(assembly, cases, variables, targets, res,
                              stability_margin=stability_margin, options=options)

    return _accurate(solve, mechanism, free, tolerance=tolerance, refine=refine,
                     max_terms=max_terms)
