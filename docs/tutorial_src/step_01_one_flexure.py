"""
1. One flexure against the exact elastica
=========================================

A cantilever strip is one :class:`~sc_casadi.Flexure`.
"""

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium

beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)], points={"tip": Point("beam")})
eq = solve_equilibrium(beam, [Force("tip", (0.0, 2.0))])
print(eq.points["tip"])
assert eq.converged
