r"""
5. A grasp: contact
===================

A :class:`~sc_casadi.Contact` keeps a point on the free side of a rigid surface, a
:class:`~sc_casadi.Circle` or a :class:`~sc_casadi.HalfPlane`: the gap
:math:`g(q) = |p - c| - r \ge 0` is an inequality constraint, and at the answer the contact
force is its multiplier, :math:`\nu \ge 0`, :math:`\nu\,g = 0` (frictionless: normal to the
surface, pushing only). Here the finger of step 2 closes its pad on a disc of radius 15 mm
as the tendon is pulled.
"""

import matplotlib.pyplot as plt

from sc_casadi import Circle, Contact, Mechanism, sweep_equilibrium
from sc_casadi.validation.paper import GRASP_OBJECT, finger, finger_loads

center, radius = GRASP_OBJECT                      # the disc of scenarios/finger-grasp.yaml
disc = Circle(center, radius)
print(f"disc: centre {center} m, radius {radius} m")
grasp = Mechanism({"finger": finger()}, constraints={"object": Contact("pad", disc)})
factors = [i / 10 for i in range(11)]              # tendon 0 to 10 N
sweep = sweep_equilibrium(grasp, finger_loads(False), factors)
assert sweep.converged, sweep.message
forces = [c.reactions["object"]["normal_force"] for c in sweep.cases]
gaps = [c.reactions["object"]["gap"] for c in sweep.cases]
for f, n, g in zip(factors, forces, gaps):
    print(f"tension {10 * f:4.1f} N: gap {g: .2e} m, contact force {n:.4f} N")
assert min(gaps) > -1e-9 and abs(forces[0]) < 1e-9 and forces[-1] > 0.0

# %%
# The contact opens and closes by itself: zero force while the pad is off the disc, a gap
# of zero (to the solver's tolerance) once it touches.
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot([10 * f for f in factors], forces, "o-")
ax.set_xlabel("tendon tension [N]")
ax.set_ylabel("contact force [N]")
ax.set_title("The pad on the disc")
