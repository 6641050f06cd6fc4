# Paper case A (Odhner & Dollar, "The smooth curvature flexure model", section III.B,
# figs. 6-7): a cantilever bent to a 90 deg tip angle by a pure tip moment M L/EI = pi/2.
# The exact shape is a quarter circle (constant curvature), which the smooth curvature
# model holds exactly for every number of parameters n (q = (pi/2, 0, 0, ...)): case A is
# the study's control. With no force the force angle theta (20 deg in cases B and C) plays
# no part.
#
# Units: nondimensional, L = 1, EI = 1 (moments are M L/EI, lengths x/L).
#
# The load is the exact elastica's: sc_casadi.studies.paper_tip_load("A", 20.0), i.e. the
# moment pi/2, written below with full precision. As in cases B and C the equilibrium starts
# at full load from the Legendre projection of the exact curvature (for an arc exactly
# (pi/2, 0, 0)); the variants with fewer parameters start from its first coefficients.
#
# Expected (tests/test_shipped_scenarios.py checks these against the closed form 2/pi and
# against the numerically integrated elastica):
#   exact tip               (2/pi, 2/pi) = (0.636620, 0.636620), 90 deg
#   sc3, sc2, sc1 tips      the same to about 1e-15 (1e-11 from the numerical elastica).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let exact = paper_tip("A", 20.0)
#   check: 2 / pi = 0.636620
#   check: hypot(exact.tip_x - 2 / pi, exact.tip_y - 2 / pi) < 1e-11
#   check: exact.tip_angle_deg = 90 ~ 1e-9
#   let sc3 = variants[name=sc3].analyses[0].points.tip
#   check: hypot(sc3.x - 2 / pi, sc3.y - 2 / pi) < 1e-15
#   check: sc3.angle_deg = 90 ~ 1e-12
#   check: hypot(sc3.x - exact.tip_x, sc3.y - exact.tip_y) < 1e-11
#   let sc2 = variants[name=sc2].analyses[0].points.tip
#   check: hypot(sc2.x - 2 / pi, sc2.y - 2 / pi) < 1e-15
#   check: sc2.angle_deg = 90 ~ 1e-12
#   check: hypot(sc2.x - exact.tip_x, sc2.y - exact.tip_y) < 1e-11
#   let sc1 = variants[name=sc1].analyses[0].points.tip
#   check: hypot(sc1.x - 2 / pi, sc1.y - 2 / pi) < 1e-15
#   check: sc1.angle_deg = 90 ~ 1e-12
#   check: hypot(sc1.x - exact.tip_x, sc1.y - exact.tip_y) < 1e-11
name: paper-case-a
description: "paper III.B case A: pure tip moment bending the tip to 90 deg (an arc)"
units: {length: L, force: EI/L^2}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
  points:
    tip: {frame: beam}
loads:
  - moment: {frame: beam, value: 1.5707963267948966}
analyses:
  - equilibrium:
      initial: {beam: [1.5707963267948966, 0.0, 0.0]}
variants:
  - {name: sc3}                   # the file as written: 3 smooth-curvature parameters
  - name: sc2
    set:
      model.chain[0].flexure.n: 2
      analyses[0].equilibrium.initial.beam: [1.5707963267948966, 0.0]
  - name: sc1                     # a constant-curvature arc
    set:
      model.chain[0].flexure.n: 1
      analyses[0].equilibrium.initial.beam: [1.5707963267948966]
