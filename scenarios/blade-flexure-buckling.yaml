# A blade flexure: a thin steel strip, 0.05 m long, 0.01 m wide and 0.0005 m thick, clamped at
# its base, in the spatial model (three curvature fields: twist, bending about y and about z).
# Its compliant bending is in the local x-y plane (thickness along y), its stiff, supporting
# bending in the x-z plane. A tip force in the stiff plane (along z) makes the strip buckle
# sideways by bending and twisting together: lateral-torsional buckling.
#
# Units: m, N (steel: E = 2.0e11 Pa, nu = 0.3).
#
# Expected (tests/test_shipped_scenarios.py checks these against the references):
#   (n = 6 terms per field: q is the twist's six coefficients, then y's, then z's.)
#   stiffness at rest (load factor 0): the tip compliances of beam theory, L^3 / (3 EI_y) out
#             of plane (along z), L^3 / (3 EI_z) in plane (along y), and L / GJ in torsion.
#   buckling about the unloaded strip (the linear pre-buckling state the classic result
#             assumes): the critical tip force 4.0126 sqrt(EI_z GJ) / L^2 (Timoshenko & Gere),
#             with J the rectangle's Saint-Venant torsion constant.
#   buckling path (the loads scaled up from rest, det K along the bent, loaded state): the
#             bifurcation where the strip, bent in its stiff plane, buckles; the bending before
#             buckling raises the classic load by the finite-EI_y factor
#             1 / sqrt((1 - EI_z/EI_y)(1 - GJ/EI_y)), which the path's critical load meets to
#             1e-3 (the classic value misses it by more). Its mode twists and bends sideways
#             (about z), with nothing in the stiff plane.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let L = 0.05
#   let EIz = 2.0e11 * 0.01 * 0.0005 * 0.0005 * 0.0005 / 12
#   let EIy = 2.0e11 * 0.0005 * 0.01 * 0.01 * 0.01 / 12
#   let GJ = 2.0e11 / (2 * 1.3) * rectangle_torsion(0.01, 0.0005)
#   check: analyses[0].cartesian_compliance[2][2] * 3 * EIy / (L * L * L) = 1 ~ 1e-9
#   check: analyses[0].cartesian_compliance[1][1] * 3 * EIz / (L * L * L) = 1 ~ 1e-9
#   check: analyses[0].cartesian_compliance[3][3] * GJ / L = 1 ~ 1e-9
#   check: analyses[1].critical_load_factor / (4.0126 * sqrt(EIz * GJ) / (L * L)) = 1 ~ 1e-4
#   check: analyses[1].critical_load_factor = 40.82
#   let crit = analyses[1].path.critical_points[0]
#   let corrected = 4.0126 * sqrt(EIz * GJ) / (L * L) / sqrt((1 - EIz / EIy) * (1 - GJ / EIy))
#   check: crit.load_factor / corrected = 1 ~ 1e-3
#   check: crit.load_factor = 40.97
#   check: abs(crit.load_factor / (4.0126 * sqrt(EIz * GJ) / (L * L)) - 1) > 2e-3
#   check: abs(crit.mode.blade[6]) + abs(crit.mode.blade[9]) < 1e-9
#   check: abs(crit.mode.blade[0]) > 0.1
#   check: abs(crit.mode.blade[12]) > 0.1
name: blade-flexure-buckling
description: lateral-torsional buckling and support stiffness of a blade flexure (spatial)
model:
  space: spatial
  chain:
    - flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01, thickness: 0.0005,
                n: 6, allowable_stress: 1.0e9}
  points:
    tip: {frame: blade}
loads:
  - force: {at: tip, value: [0.0, 0.0, 1.0]}
analyses:
  - stiffness: {at: tip, load_factor: 0.0}
  - buckling: {count: 2, path: {max_factor: 50.0, num: 4}}
