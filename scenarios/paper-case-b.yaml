# Paper case B (Odhner & Dollar, "The smooth curvature flexure model", section III.B,
# figs. 6-7): a cantilever bent to a 90 deg tip angle by a pure tip force whose direction
# is theta = 20 deg from the bent tip's tangent, turning towards -x (it points at
# 90 + 20 = 110 deg in the base frame) -- the hardest angle of the paper's range 20..105 deg:
# the force needed grows without bound as theta -> 0.
#
# Units: nondimensional, L = 1, EI = 1 (forces are P L^2/EI, lengths x/L).
#
# The load is the exact elastica's: sc_casadi.studies.paper_tip_load("B", 20.0), computed
# once and written below with full precision (|f| L^2/EI = 6.1945). The paper compares the
# configuration whose tip is at 90 deg, which a large load need not reach from rest, so the
# equilibrium starts at full load from the Legendre projection of the exact curvature,
# q_k = (2k+1) * integral_0^1 kappa(s) P_k(2s-1) ds (ElasticaSolution.legendre_coefficients);
# the 2-parameter variant starts from its first two coefficients (the basis is orthogonal).
#
# Expected (tests/test_shipped_scenarios.py recomputes the elastica and checks these):
#   exact elastica tip      (0.387921, 0.815054), 90 deg
#   sc3 (n = 3) tip         (0.387909, 0.814840), 90.015 deg: 0.021 % of L, 0.015 deg off
#   sc2 (n = 2) tip         (0.391347, 0.803433), 88.908 deg: 1.2 % of L, 1.09 deg off
# i.e. the paper's claim: the 3-parameter model within 1 % of L and ~1 deg, the
# 2-parameter model clearly worse.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let exact = paper_tip("B", 20.0)
#   check: exact.force_magnitude = 6.1945
#   check: exact.tip_x = 0.387921
#   check: exact.tip_y = 0.815054
#   check: exact.tip_angle_deg = 90 ~ 1e-9
#   let sc3 = variants[name=sc3].analyses[0].points.tip
#   check: sc3.x = 0.387909
#   check: sc3.y = 0.814840
#   check: sc3.angle_deg = 90.015
#   check: 100 * hypot(sc3.x - exact.tip_x, sc3.y - exact.tip_y) = 0.021
#   check: abs(sc3.angle_deg - 90) = 0.015
#   let sc2 = variants[name=sc2].analyses[0].points.tip
#   check: sc2.x = 0.391347
#   check: sc2.y = 0.803433
#   check: sc2.angle_deg = 88.908
#   check: 100 * hypot(sc2.x - exact.tip_x, sc2.y - exact.tip_y) = 1.2
#   check: abs(sc2.angle_deg - 90) = 1.09
name: paper-case-b
description: "paper III.B case B, theta = 20 deg: pure tip force bending the tip to 90 deg"
units: {length: L, force: EI/L^2}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [-2.1186396543737653, 5.820914610353067]}
analyses:
  - equilibrium:
      initial: {beam: [1.5707963267838645, -1.9639811956952706, 0.4648211606474678]}
variants:
  - {name: sc3}                   # the file as written: 3 smooth-curvature parameters
  - name: sc2
    set:
      model.chain[0].flexure.n: 2
      analyses[0].equilibrium.initial.beam: [1.5707963267838645, -1.9639811956952706]
