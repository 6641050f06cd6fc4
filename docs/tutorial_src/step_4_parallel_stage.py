r"""
4. A parallel stage: closed loops
=================================

Two parallel flexures welded to a rigid stage form a closed loop. A
:class:`~sc_casadi.Mechanism` mounts named chains and adds constraints between their points;
a :class:`~sc_casadi.Closure` of kind ``weld`` makes two points coincide with a fixed angle.
Equilibrium is then the constrained minimum :math:`\min V(q)` subject to :math:`c(q) = 0`,
solved by IPOPT; the weld's reactions are the multipliers :math:`\nu`
(:math:`\nabla V = J^T \nu`), and stiffness is the Hessian of the Lagrangian on the
constraints' null space. At rest the stage's lateral stiffness is exactly
:math:`24\,EI/L^3`.
"""

import matplotlib.pyplot as plt

from sc_casadi import (
                       Chain,
                       Closure,
                       Flexure,
                       Force,
                       Mechanism,
                       Point,
                       Pose,
                       solve_equilibrium,
                       sweep_equilibrium,
                       tangent_stiffness,
)

lower = Chain([Flexure("lower", 1.0, 1.0, n=6)],
              points={"stage": Point("lower", (0.0, 0.3)), "mid": Point("lower", (0.0, 0.15))})
upper = Chain([Flexure("upper", 1.0, 1.0, n=6)], points={"tip": Point("upper")},
              base=Pose(0.0, 0.3, 0.0))
stage = Mechanism({"lower_chain": lower, "upper_chain": upper},
                  constraints={"weld": Closure("stage", "tip", kind="weld")})

eq = solve_equilibrium(stage, [Force("mid", (0.0, 1e-6))])
k = tangent_stiffness(eq, at="mid").cartesian_stiffness[1, 1]
print(f"lateral stiffness at rest: {k:.6f} EI/L^3 (24 EI/L^3 exactly)")
assert abs(k - 24.0) < 1e-6

# %%
# A sweep of the lateral force to 6 EI/L^2: the stage translates sideways and, through the
# flexures' shortening, a little back (the parasitic motion), while the weld carries axial
# forces in the flexures.
factors = [i / 10 for i in range(11)]
sweep = sweep_equilibrium(stage, [Force("mid", (0.0, 6.0))], factors)
assert sweep.converged, sweep.message
y = [c.points["mid"].y - 0.15 for c in sweep.cases]
x = [1.0 - c.points["mid"].x for c in sweep.cases]
print(f"at F = 6 EI/L^2: lateral {y[-1]:.4f} L, parasitic {x[-1]:.4f} L")
print("weld reaction at full load:", sweep.cases[-1].reactions["weld"]["force"])

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot([6 * f for f in factors], y, "o-", label="lateral (y)")
ax.plot([6 * f for f in factors], x, "s-", label="parasitic (shortening in x)")
ax.set_xlabel("F L^2 / EI")
ax.set_ylabel("stage motion / L")
ax.legend()
ax.set_title("Parallel guiding stage")
