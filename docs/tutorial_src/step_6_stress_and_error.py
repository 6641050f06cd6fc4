r"""
6. Stress and the error estimate
================================

With a section (``E``, ``width``, ``thickness``) each flexure reports its largest curvature
:math:`\kappa` and where, and the bending strain :math:`\varepsilon = c\,\kappa` and stress
:math:`\sigma = E c \kappa` there (exact: the curvature is the model's own unknown), with a
safety factor against an ``allowable_stress``. Every answer can also say how far to trust
its ``n``: :func:`~sc_casadi.analysis.accuracy.estimate_truncation` solves the same
equilibrium with ``n + 2`` terms and takes the difference,
:math:`e \approx |p_n - p_{n+2}|`.
"""

from sc_casadi import Chain, Flexure, Force, Point, solve_elastica, solve_equilibrium
from sc_casadi.analysis.accuracy import estimate_truncation

# A spring-steel strip, 50 mm x 10 mm x 0.3 mm, under a 9 N transverse tip force.
strip = Flexure.from_section("strip", length=0.05, E=200e9, width=0.01, thickness=0.0003,
                             n=3, allowable_stress=1.0e9)
chain = Chain([strip], points={"tip": Point("strip")})
eq = solve_equilibrium(chain, [Force("tip", (0.0, 9.0))])
assert eq.converged, eq.message
s = eq.flexures["strip"]
print(f"max curvature {s.max_curvature:.2f} 1/m at s = {s.at_s * 1e3:.2f} mm; "
      f"stress {s.max_stress / 1e6:.0f} MPa, safety factor {s.safety_factor:.2f}, "
      f"over the allowable: {s.over_allowable}")
assert abs(s.max_stress - strip.E * strip.c * s.max_curvature) <= 1e-9 * s.max_stress
assert s.over_allowable == (s.max_stress > 1.0e9)

# %%
# How wrong is n = 3 here? The estimate against the true error (the exact elastica):
est = estimate_truncation(eq)
exact = solve_elastica(force=(0.0, 9.0), length=0.05, EI=strip.EI)
tip = eq.points["tip"]
true = ((tip.x - exact.tip_x) ** 2 + (tip.y - exact.tip_y) ** 2) ** 0.5
print(f"estimated tip error {est.points['tip'].position * 1e6:.2f} um, "
      f"true {true * 1e6:.2f} um")
assert 0.5 < est.points["tip"].position / true < 2.0
