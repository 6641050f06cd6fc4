# Force-deflection curve of a spring-steel strip (a leaf spring) loaded by a transverse tip
# force from zero to a large deflection, P L^2/EI = 5 (the tip turns by 70 deg), in 40
# load factors. It shows the smooth curvature model (n = 3, the default) leaving linear
# beam theory behind; the paper's cantilever studies are section III.B.
#
# Units: SI (m, N; E in Pa). L = 50 mm, width 10 mm, thickness 0.3 mm, E = 200 GPa:
# I = w t^3/12 = 2.25e-14 m^4, EI = 4.5e-3 N m^2, full load P = 9 N (P L^2/EI = 5).
#
# Expected (tests/test_shipped_scenarios.py checks these against independent references):
#   first loaded case, P = 9/39 N = 0.2308 N: tip deflection 2.1328 mm; linear beam theory
#       P L^3/(3 EI) = 2.1368 mm (the exact elastica is already 0.19 % below it; SC-3 agrees
#       with the elastica to 1e-9 there).
#   last case, P = 9 N: tip (30.6150, 35.6811) mm, 69.648 deg; the exact elastica
#       (sc_casadi.elastica.solve_elastica) gives (30.6186, 35.6896) mm, 69.635 deg: SC-3 is
#       1.8e-4 L (9 um) off at this large load (n: 4 brings it to 1.6e-5 L, n: 6 to 1.4e-7 L).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). P1 = 9/39 N, the linear deflection P1 L^3/(3 EI):
#   check: 0.01 * 0.0003 ** 3 / 12 = 2.25e-14
#   check: 200e9 * 0.01 * 0.0003 ** 3 / 12 = 4.5e-3
#   check: 9 * 0.05 ** 2 / 4.5e-3 = 5 ~ 1e-12
#   let c = analyses[0].curve
#   let linear = (9 / 39) * 0.05 ** 3 / (3 * 4.5e-3)
#   let first = elastica(0, 9 / 39, length=0.05, EI=4.5e-3)
#   check: 9 * analyses[0].load_factors[1] = 0.2308
#   check: 1000 * c.y[1] = 2.1328
#   check: 1000 * linear = 2.1368
#   check: 100 * (1 - first.tip_y / linear) = 0.19
#   check: abs(c.y[1] / first.tip_y - 1) < 1e-9
#   let exact = elastica(0, 9, length=0.05, EI=4.5e-3)
#   check: 1000 * c.x[-1] = 30.6150
#   check: 1000 * c.y[-1] = 35.6811
#   check: c.angle_deg[-1] = 69.648
#   check: c.angle_deg[-1] = 70
#   check: 1000 * exact.tip_x = 30.6186
#   check: 1000 * exact.tip_y = 35.6896
#   check: exact.tip_angle_deg = 69.635
#   check: hypot(c.x[-1] - exact.tip_x, c.y[-1] - exact.tip_y) / 0.05 = 1.8e-4
#   check: 1e6 * hypot(c.x[-1] - exact.tip_x, c.y[-1] - exact.tip_y) = 9
#   let unit = elastica(0, 5)
#   let n4 = cantilever_tip(4, 0, 5)
#   let n6 = cantilever_tip(6, 0, 5)
#   check: hypot(n4.x - unit.tip_x, n4.y - unit.tip_y) = 1.6e-5
#   check: hypot(n6.x - unit.tip_x, n6.y - unit.tip_y) = 1.4e-7
name: force-deflection-sweep
description: "spring-steel strip 50 x 10 x 0.3 mm, transverse tip force 0 to 9 N (P L^2/EI = 5)"
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.0003}
  points:
    tip: {frame: strip}
loads:
  - force: {at: tip, value: [0.0, 9.0]}
analyses:
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 40}, point: tip}
