# Paper case C (Odhner & Dollar, "The smooth curvature flexure model", section III.B,
# figs. 6-7): the tip moment of case A reversed (M L/EI = -pi/2) plus the tip force that
# still bends the tip to 90 deg; the force's direction is theta = 20 deg from the bent
# tip's tangent, turning towards -x (110 deg in the base frame) -- the hardest angle of the
# paper's range 20..105 deg and the worst case of the whole study.
#
# Units: nondimensional, L = 1, EI = 1 (forces are P L^2/EI, moments M L/EI, lengths x/L).
#
# The load is the exact elastica's: sc_casadi.studies.paper_tip_load("C", 20.0), computed
# once and written below with full precision (|f| L^2/EI = 24.487). The force's compressive
# part exceeds the buckling load, so loading from rest would bend the strip the other way:
# the equilibrium starts at full load from the Legendre projection of the exact curvature,
# q_k = (2k+1) * integral_0^1 kappa(s) P_k(2s-1) ds (ElasticaSolution.legendre_coefficients);
# the 2-parameter variant starts from its first two coefficients (the basis is orthogonal).
#
# Expected (tests/test_shipped_scenarios.py recomputes the elastica and checks these):
#   exact elastica tip      (0.090605, 0.903023), 90 deg
#   sc3 (n = 3) tip         (0.093630, 0.895037), 91.046 deg: 0.85 % of L, 1.05 deg off
#   sc2 (n = 2) tip         (0.118137, 0.866513), 84.027 deg: 4.6 % of L, 5.97 deg off
# i.e. the paper's claim: the 3-parameter model within 1 % of L and about 1 deg (1.05 deg
# here, the worst case), the 2-parameter model clearly worse.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let exact = paper_tip("C", 20.0)
#   check: exact.force_magnitude = 24.487
#   check: exact.tip_x = 0.090605
#   check: exact.tip_y = 0.903023
#   check: exact.tip_angle_deg = 90 ~ 1e-9
#   let sc3 = variants[name=sc3].analyses[0].points.tip
#   check: sc3.x = 0.093630
#   check: sc3.y = 0.895037
#   check: sc3.angle_deg = 91.046
#   check: 100 * hypot(sc3.x - exact.tip_x, sc3.y - exact.tip_y) = 0.85
#   check: abs(sc3.angle_deg - 90) = 1.05
#   let sc2 = variants[name=sc2].analyses[0].points.tip
#   check: sc2.x = 0.118137
#   check: sc2.y = 0.866513
#   check: sc2.angle_deg = 84.027
#   check: 100 * hypot(sc2.x - exact.tip_x, sc2.y - exact.tip_y) = 4.6
#   check: abs(sc2.angle_deg - 90) = 5.97
name: paper-case-c
description: "paper III.B case C, theta = 20 deg: reversed tip moment plus the force that keeps the tip at 90 deg"
units: {length: L, force: EI/L^2}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [-8.375171560896584, 23.010594747621894]}
  - moment: {frame: beam, value: -1.5707963267948966}
analyses:
  - equilibrium:
      initial: {beam: [1.5707963267922218, -3.96628346386792, 1.741116715140429]}
variants:
  - {name: sc3}                   # the file as written: 3 smooth-curvature parameters
  - name: sc2
    set:
      model.chain[0].flexure.n: 2
      analyses[0].equilibrium.initial.beam: [1.5707963267922218, -3.96628346386792]
