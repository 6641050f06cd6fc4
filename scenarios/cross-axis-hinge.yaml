# A cross-axis flexural pivot in the spatial model: two blade flexures of length L crossing at
# their midpoints at 90 degrees (each 45 degrees off the x axis, the crossing point at the
# origin), their tips welded to the rotating stage (the stage is blade_a's tip frame; a weld
# closure joins the stage's point stage_b to blade_b's tip). Each blade is compliant in the
# hinge's plane (EI_z = 1) and stiff out of it (EI_y = 400, GJ = 1.5). The blades are their
# centre lines, crossing at the origin as the planar model draws them. A moment about z turns
# the stage.
#
# Nondimensional units: L = 1, EI_z = 1, moment in EI_z/L.
#
# Expected (tests/test_shipped_scenarios.py checks these against the references):
#   stiffness at rest (load factor 0) at the centre (the stage's point at the crossing): the
#             rotational stiffness 2 EI_z / L, the closed form for blades crossing at their
#             midpoints (each blade turns as under a pure moment, EI_z / L, its tip force
#             zero to first order); out of the plane 24 EI_y / L^3 (two guided blades) and,
#             about an in-plane axis, (GJ + EI_y) / L (each blade half twisted, half bent).
#   small rotation (M = 0.04, the stage turned 0.020 rad): the centre shifts along the
#             hinge's axis of symmetry by L theta^2 / (12 cos 45 deg) (each blade bent to an
#             arc shortens its chord less than a rigid turn about its midpoint would), to
#             1e-3, the rest of the shift of order theta^3.
#   large rotation (M = 1, the stage turned 27.62 deg): the planar model's answer for the
#             same hinge (the planar toolbox solves it, tests/test_shipped_scenarios.py), the
#             centre moved to (0.0260, 0.0064), 5 % short of the small-rotation formula there.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let K = analyses[2].cartesian_stiffness
#   let C = analyses[2].cartesian_compliance
#   check: K[5][5] / 2 = 1 ~ 1e-9
#   check: C[5][5] * 2 = 1 ~ 1e-9
#   check: K[2][2] / (24 * 400) = 1 ~ 1e-9
#   check: K[3][3] / (1.5 + 400) = 1 ~ 1e-9
#   let small = analyses[1].frames.blade_a.rotation
#   let theta = atan2(small[1][0], small[0][0]) + pi / 4
#   check: theta = 0.020
#   check: analyses[1].points.centre.x / (theta * theta / (12 * cos(pi / 4))) = 1 ~ 1e-3
#   check: abs(analyses[1].points.centre.y) < 5e-7
#   let big = analyses[0].frames.blade_a.rotation
#   let turned = atan2(big[1][0], big[0][0]) + pi / 4
#   check: degrees(turned) = 27.62
#   check: analyses[0].points.centre.x = 0.0260
#   check: analyses[0].points.centre.y = 0.0064
#   check: analyses[0].points.centre.x / (turned * turned / (12 * cos(pi / 4))) - 1 = -0.05 ~ 0.01
name: cross-axis-hinge
description: "a cross-axis flexural pivot in 3-D: two blades crossing at their midpoints at 90 degrees, a moment on the stage"
units: {length: "L", force: "EI_z/L^2"}
model:
  space: spatial
  chain:
    - flexure: {name: blade_a, length: 1.0, GJ: 1.5, EI_y: 400.0, EI_z: 1.0,
                n: {twist: 2, y: 4, z: 8}}
  base: {x: -0.35355339059327373, y: 0.35355339059327373, rpy_deg: [0, 0, -45]}
  branches:
    - name: b_chain
      mount: base
      base: {x: 0.5, y: -0.5, rpy_deg: [0, 0, 90]}
      chain:
        - flexure: {name: blade_b, length: 1.0, GJ: 1.5, EI_y: 400.0, EI_z: 1.0,
                    n: {twist: 2, y: 4, z: 8}}
  points:
    centre:  {frame: blade_a, at: [-0.5, 0.0, 0.0]}
    stage_b: {frame: blade_a, at: [-0.5, 0.5, 0.0]}
    tip_b:   {frame: blade_b}
  closures:
    - {name: stage, between: [stage_b, tip_b], kind: weld}
loads:
  - moment: {frame: blade_a, value: [0.0, 0.0, 1.0]}
analyses:
  - equilibrium: {}
  - equilibrium: {load_factor: 0.04}
  - stiffness: {at: centre, load_factor: 0}
