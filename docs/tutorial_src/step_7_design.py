r"""
7. Designing the finger
=======================

:func:`~sc_casadi.optimize_design` chooses numbers of the model or the loads within bounds
to meet targets and minimise an objective, all written as the results' key paths. It solves
one full-space NLP, the design variables :math:`d` and every load case's coordinates
:math:`q` together, with equilibrium as equality constraints,

.. math::

    \min_{d, q}\ f(d, q) \quad\text{s.t.}\quad \nabla_q V(q; d) = 0,\quad
    g_{lo} \le g(d, q) \le g_{hi},\quad d_{lo} \le d \le d_{hi},

by IPOPT with exact derivatives, then verifies the optimum: every case solved again from
rest must land on the same stable equilibrium. Here: the thinnest distal strip that stays
within 40 MPa, with the tendon tension that still turns the pad to 140 deg. The YAML
``design`` analysis runs the same from a scenario file (:doc:`../scenario-format`).
"""

import math

from sc_casadi import Target, optimize_design, solve_equilibrium
from sc_casadi.validation.paper import finger, finger_loads

res = optimize_design(finger(), finger_loads(True),
                      {"elements.distal.thickness": (3e-4, 2e-3),
                       "loads.0.tension": (0.0, 30.0)},
                      [Target.equal("points.pad.angle_deg", 140.0),
                       Target.bound("flexures.distal.max_stress", upper=4e7)],
                      minimize="elements.distal.thickness")
assert res.converged, res.message
print("optimum:", {k: round(v, 6) for k, v in res.values.items()})
stress = res.target("flexures.distal.max_stress")
print(f"stress bound active: {stress.active}; its multiplier (d thickness / d stress "
      f"limit): {stress.multiplier}")
assert stress.active

# %%
# The designed finger, solved again from rest by the plain solver:
check = solve_equilibrium(res.assembly, res.loads[0])
print(f"pad angle {math.degrees(check.points['pad'].angle):.4f} deg, distal stress "
      f"{check.flexures['distal'].max_stress / 1e6:.4f} MPa")
assert abs(math.degrees(check.points["pad"].angle) - 140.0) < 1e-4
print("the optimiser's own value of the stress target:", stress.achieved)
# The re-solved finger's reported stress (sampled along the strip) may differ from the
# optimiser's value in the last digits; both sit at the bound.
assert abs(check.flexures["distal"].max_stress / 4e7 - 1) < 1e-3
