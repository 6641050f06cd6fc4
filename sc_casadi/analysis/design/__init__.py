r"""Optimal statics: design and inverse problems, solved by IPOPT with exact derivatives.

A *design problem* chooses numbers of the model or the loads -- the design vector
:math:`d` (flexure lengths, ``EI`` or section thickness and width, link lengths, point
coordinates such as tendon guide offsets, spring stiffnesses, load magnitudes and tendon
tensions), each within bounds -- so that the equilibria of one or several load cases meet
targets and minimise an objective,

.. math::

    \min_{d} \; f(d, q_1(d), \ldots, q_K(d)) \quad\text{s.t.}\quad
    g_{lo} \le g(d, q_k(d)) \le g_{hi},\;\; d_{lo} \le d \le d_{hi},

with :math:`q_k(d)` the equilibrium of case :math:`k`, solved in the full space (every
:math:`q_k` an unknown beside :math:`d`, equilibrium a set of equality constraints). One
module per idea, each lower one knowing nothing of those above it:

* :mod:`~sc_casadi.analysis.design.names`: the numbers' names (the model's, or the scenario
  file's key paths) and what each sets, a section's :math:`EI = E w t^3 / 12`, :math:`c = t/2`;
* :mod:`~sc_casadi.analysis.design.goals`: :class:`Variable`, :class:`Target`, and the
  answers :class:`TargetReport` and :class:`DesignResult`;
* :mod:`~sc_casadi.analysis.design.stress_bound`: the stress bound held at the exact peak by
  exchanged sections;
* :mod:`~sc_casadi.analysis.design.quantities`: the vocabulary of targets and objectives (the
  results' key paths: poses, energies, compliances and stiffnesses, stresses, numbers);
* :mod:`~sc_casadi.analysis.design.nlp`: the full-space NLP, built once per structure;
* :mod:`~sc_casadi.analysis.design.driver`: one design at one ``n``, solved and verified;
* :mod:`~sc_casadi.analysis.design.least_squares`: the closest design when equality targets
  cannot all be met;
* :mod:`~sc_casadi.analysis.design.refine`: the optimum accurate at its ``n``, or ``n`` raised
  by two and the design optimised again;
* :mod:`~sc_casadi.analysis.design.optimize`: :func:`optimize_design` and
  :func:`solve_inverse`.

Before anything is built, a target on a constant of the design is refused
(:func:`check_target_varies`), and so is a design too large to build
(:func:`check_design_size`).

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

from .driver import BRANCH_TOL, TARGET_RTOL
from .goals import DesignResult, Target, TargetReport, Variable
from .names import model_name, with_design
from .nlp import DESIGN_IPOPT_OPTIONS, DESIGN_WORK_LIMIT, DesignProblem, check_design_size
from .optimize import optimize_design, solve_inverse
from .quantities import check_quantity, check_target_varies
from .stress_bound import EXCHANGE_ROUNDS, STRESS_RTOL, STRESS_SAMPLES

__all__ = ["Variable", "Target", "TargetReport", "DesignResult", "DesignProblem",
           "optimize_design", "solve_inverse", "with_design", "check_quantity",
           "check_target_varies", "model_name",
           "STRESS_SAMPLES", "EXCHANGE_ROUNDS", "STRESS_RTOL", "BRANCH_TOL", "TARGET_RTOL",
           "DESIGN_WORK_LIMIT", "check_design_size",
           "DESIGN_IPOPT_OPTIONS"]
