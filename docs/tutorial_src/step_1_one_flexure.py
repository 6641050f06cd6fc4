r"""
1. One flexure against the exact elastica
=========================================

A cantilever strip of length :math:`L` and bending stiffness :math:`EI` is one
:class:`~sc_casadi.Flexure`. The smooth curvature model writes its curvature as a short
Legendre series, :math:`\kappa(s) = \sum_{k<n} q_k\,\kappa_k(s)`, so the strip is a joint
with ``n`` generalized coordinates. Its tip pose is an exact (quadrature) expression of
``q`` and its elastic energy :math:`U = \tfrac{EI}{2}\int_0^L \kappa^2\,ds` a quadratic
form. Here it carries a large transverse tip force, :math:`P L^2/EI = 5`, and we compare
the tip with the exact elastica (:func:`~sc_casadi.solve_elastica`, a shooting solution of
:math:`EI\varphi'' = f_x \sin\varphi - f_y\cos\varphi`) as ``n`` grows.
"""

import math

import matplotlib.pyplot as plt

from sc_casadi import Chain, Flexure, Force, Point, solve_elastica, solve_equilibrium

exact = solve_elastica(force=(0.0, 5.0))          # L = 1, EI = 1
print(f"exact elastica tip: ({exact.tip_x:.6f}, {exact.tip_y:.6f})")

errors = {}
for n in range(1, 9):
    beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=n)], points={"tip": Point("beam")})
    eq = solve_equilibrium(beam, [Force("tip", (0.0, 5.0))])
    assert eq.converged and eq.stable, eq.message
    tip = eq.points["tip"]
    errors[n] = math.hypot(tip.x - exact.tip_x, tip.y - exact.tip_y)
    print(f"n = {n}: tip ({tip.x:.6f}, {tip.y:.6f}), error {errors[n]:.2e} L")

# %%
# The error falls spectrally: each pair of added terms divides it by a large factor, and
# six terms are within a millionth of the length.
assert errors[6] < 1e-6 and errors[8] < errors[6] < errors[4] < errors[2]

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.semilogy(list(errors), list(errors.values()), "o-")
ax.set_xlabel("n (smooth-curvature parameters)")
ax.set_ylabel("tip error / L")
ax.set_title("Cantilever, P L^2/EI = 5, against the exact elastica")
ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()

# %%
# The deformed centre line of the six-term strip, from :meth:`EquilibriumResult.shapes`:
beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
eq = solve_equilibrium(beam, [Force("tip", (0.0, 5.0))])
shape = eq.shapes()["beam"]
fig, ax = plt.subplots(figsize=(4, 4))
ax.plot(shape["x"], shape["y"], label="SC-6")
ax.plot([exact.tip_x], [exact.tip_y], "k+", markersize=12, label="exact elastica tip")
ax.set_aspect("equal")
ax.legend()
ax.set_title("The strip under its tip force")
