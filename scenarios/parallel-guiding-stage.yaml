# A compliant parallel-guiding stage: two parallel flexures clamped 0.3 apart, their tips
# welded to a rigid stage (a closed loop: a weld closure between the lower flexure's stage
# point and the upper flexure's tip). A lateral force at the stage's middle.
#
# Nondimensional units: L = 1, EI = 1, force in EI/L^2.
#
# Expected (tests/test_shipped_scenarios.py checks these against the references):
#   stiffness at rest (load_factor 0): the stage's lateral compliance is L^3 / (24 EI), the
#             closed form for two clamped-guided beams in parallel (24 EI / L^3).
#   equilibrium at F = 6: the stage's middle moves 0.2408 sideways and 0.0355 back
#             (parasitic motion), matching the exact elastica of the two flexures coupled
#             through the rigid stage (solved with scipy) to 1e-7; the flexures carry axial
#             forces of +-9.60, whose couple balances their tip moments (the weld reports it);
#             the stage turns 0.33 deg.
#   sweep: force 0 to 6 in 13 cases, the force-deflection curve of the stage; its last case
#             is the equilibrium above.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   check: 24 * analyses[1].cartesian_compliance[1][1] = 1 ~ 1e-9
#   let mid = analyses[0].points.stage_mid
#   let exact = stage_elastica(6.0)
#   check: mid.y - 0.15 = 0.2408
#   check: mid.x - 1 = -0.0355
#   check: exact.y - 0.15 = 0.2408
#   check: exact.x - 1 = -0.0355
#   check: hypot(mid.x - exact.x, mid.y - exact.y) < 1e-7
#   check: analyses[0].reactions.stage.force[0] = 9.60
#   check: exact.axial = 9.60
#   check: mid.angle_deg = 0.33
#   check: analyses[2].curve.y[-1] - mid.y = 0 ~ 1e-9
name: parallel-guiding-stage
description: "two parallel flexures welded to a rigid stage, lateral force"
units: {length: "L", force: "EI/L^2"}
model:
  chain:
    - flexure: {name: lower, length: 1.0, EI: 1.0, n: 10}
  branches:
    - name: upper_chain
      base: {y: 0.3}
      chain:
        - flexure: {name: upper, length: 1.0, EI: 1.0, n: 10}
  points:
    stage_lower: {frame: lower, at: [0.0, 0.3]}
    stage_mid:   {frame: lower, at: [0.0, 0.15]}
    upper_tip:   {frame: upper}
  closures:
    - {name: stage, between: [stage_lower, upper_tip], kind: weld}
loads:
  - force: {at: stage_mid, value: [0.0, 6.0]}
analyses:
  - equilibrium: {}
  - stiffness: {at: stage_mid, load_factor: 0}
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 13}, point: stage_mid}
