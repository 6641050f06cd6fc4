r"""
3. Stiffness and buckling
=========================

The tangent stiffness of an equilibrium is the Hessian of the total potential,
:math:`K = \nabla_q^2 V`; :func:`~sc_casadi.tangent_stiffness` also maps it to a point's
Cartesian stiffness through the point's Jacobian :math:`J`,
:math:`K_c = (J K^{-1} J^T)^{-1}`. Buckling loads are the load factors where the straight
state's stiffness turns singular, :math:`\det K(\lambda) = 0`
(:func:`~sc_casadi.buckling_loads`); :func:`~sc_casadi.buckling_path` follows the loaded
path past them and finds the stable post-buckled branch.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    buckling_loads,
    buckling_path,
    solve_equilibrium,
    tangent_stiffness,
)

# A cantilever at rest: its tip stiffness in (y, angle) is the Euler-Bernoulli beam's,
# EI/L^3 [[12, -6 L], [-6 L, 4 L^2]] (the compliance L^3/(3 EI) when the tip turns freely).
beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)], points={"tip": Point("beam")})
rest = solve_equilibrium(beam, [Force("tip", (0.0, 1e-9))])
K = tangent_stiffness(rest, at="tip").cartesian_stiffness
print("tip stiffness at rest (x, y, angle):\n", np.round(K, 6))
assert np.allclose(K[1:, 1:], [[12.0, -6.0], [-6.0, 4.0]], atol=1e-6)
print("tip compliance in y:", np.linalg.inv(K[1:, 1:])[0, 0])

# %%
# Under an axial compression, the critical load factor tends to Euler's
# :math:`\pi^2 EI / (4 L^2)` as terms are added.
euler = math.pi**2 / 4
for n in (2, 3, 4, 6):
    column = Chain([Flexure("beam", length=1.0, EI=1.0, n=n)], points={"tip": Point("beam")})
    crit = buckling_loads(column, [Force("tip", (-1.0, 0.0))]).critical_load_factor
    print(f"n = {n}: P_cr L^2/EI = {crit:.7f}, {100 * (crit / euler - 1):+.4f} % from Euler")
    assert crit >= euler * (1 - 1e-9)
assert abs(crit / euler - 1) < 1e-6

# %%
# Past the critical load the straight state is a saddle; the path follows it, detects the
# bifurcation, and steps onto the stable post-buckled branch.
column = Chain([Flexure("beam", length=1.0, EI=1.0, n=4)], points={"tip": Point("beam")})
path = buckling_path(column, [Force("tip", (-1.0, 0.0))], max_factor=2.0 * euler, num=30)
assert path.converged, path.message
print("critical points:", [(round(c.load_factor, 5), c.kind) for c in path.critical_points])
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(path.load_factors, path.min_eigenvalues, "o-", ms=3)
ax.axvline(euler, color="k", ls=":", label="Euler, pi^2/4")
ax.axhline(0.0, color="grey", lw=0.5)
ax.set_xlabel("P L^2 / EI")
ax.set_ylabel("smallest eigenvalue of K")
ax.legend()
ax.set_title("The straight column loses stability at Euler's load")
tips = [c.points["tip"] for c in path.post_buckled_cases]
print("post-buckled tip deflection at the last load:", round(tips[-1].y, 4))
assert path.post_buckled is not None and path.post_buckled.stable
