# A parallel guiding stage in the spatial model: the planar parallel-guiding-stage.yaml's two
# flexures as blade flexures (three curvature fields each: twist, bending about y and about
# z), clamped 0.3 apart in y, their tips welded to a rigid stage (a weld closure between the
# lower blade's stage point and the upper blade's tip). Each blade is compliant in the stage's
# plane (EI_z = 1) and stiff out of it (EI_y = 400, GJ = 1.5, the ratios of a blade twenty times
# as wide as it is thick). A lateral force at the stage's middle, in the plane.
#
# Nondimensional units: L = 1, EI_z = 1, force in EI_z/L^2.
#
# Expected (tests/test_shipped_scenarios.py checks these against the references):
#   equilibrium at F = 6 (in the plane): the planar model's answer, the stage's middle moving
#             0.2408 sideways and 0.0355 back, within 1.3e-8 of the exact elastica of the two
#             flexures coupled through the stage; nothing moves out of the plane; the stage
#             turns 0.33 deg; the weld carries the axial force 9.60 of the planar stage.
#   stiffness at rest (load factor 0), the 6 x 6 at the stage's middle against linear beam
#             theory for the blades in parallel: in the plane 24 EI_z / L^3 (two guided
#             blades); out of the plane 24 EI_y / L^3 with the stage's turns held (guided
#             blades), L^3 / (6 EI_y) compliance with the stage free to tilt (two cantilevers,
#             their tip slopes tied); its twist about x, 2 GJ / L + 6 EI_y h^2 / L^3 (each
#             blade twisting, and moving -+h/2 out of the plane as a guided blade, h = 0.3).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let mid = analyses[0].points.stage_mid
#   let exact = stage_elastica(6.0)
#   check: mid.y - 0.15 = 0.2408
#   check: mid.x - 1 = -0.0355
#   check: hypot(mid.x - exact.x, mid.y - exact.y) < 1.3e-8
#   check: abs(mid.z) < 1e-12
#   check: degrees(atan2(mid.rotation[1][0], mid.rotation[0][0])) = 0.33
#   check: analyses[0].reactions.stage.force[0] = 9.60
#   let K = analyses[1].cartesian_stiffness
#   let C = analyses[1].cartesian_compliance
#   check: K[1][1] / 24 = 1 ~ 1e-7
#   check: K[2][2] / (24 * 400) = 1 ~ 1e-9
#   check: C[2][2] * 6 * 400 = 1 ~ 1e-9
#   check: K[3][3] / (2 * 1.5 + 6 * 400 * 0.3 * 0.3) = 1 ~ 1e-9
name: spatial-parallel-stage
description: "a parallel guiding stage of two blade flexures in 3-D: in-plane motion, out-of-plane support stiffness and twist"
units: {length: "L", force: "EI_z/L^2"}
model:
  space: spatial
  chain:
    - flexure: {name: lower, length: 1.0, GJ: 1.5, EI_y: 400.0, EI_z: 1.0,
                n: {twist: 2, y: 4, z: 10}}
  branches:
    - name: upper_chain
      base: {y: 0.3}
      chain:
        - flexure: {name: upper, length: 1.0, GJ: 1.5, EI_y: 400.0, EI_z: 1.0,
                    n: {twist: 2, y: 4, z: 10}}
  points:
    stage_lower: {frame: lower, at: [0.0, 0.3, 0.0]}
    stage_mid:   {frame: lower, at: [0.0, 0.15, 0.0]}
    upper_tip:   {frame: upper}
  closures:
    - {name: stage, between: [stage_lower, upper_tip], kind: weld}
loads:
  - force: {at: stage_mid, value: [0.0, 6.0, 0.0]}
analyses:
  - equilibrium: {}
  - stiffness: {at: stage_mid, load_factor: 0}
