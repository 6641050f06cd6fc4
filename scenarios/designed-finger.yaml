# The two-link tendon finger of two-link-finger-tendon.yaml (Odhner & Dollar, section
# III.C), designed: the thicknesses of both its flexures and the lateral offsets of its
# tendon guides t0 to t3 chosen so that, pulled with the 10 N tendon, the pad reaches a
# grasp pose -- (-0.0446, 0.0645) m at 142 deg -- with every flexure below its allowable
# stress of 40 MPa, and the pad as stiff as it can be there (the least compliance along y).
# The stress bound is imposed at sections along each flexure, 0.25 % below the allowable
# (39.9 MPa), so that the peak between the sections stays below it too. Guide t4 lies on
# the same body as t3 (the distal link), so its offset does nothing and is not a variable.
# Both flexures are of one material (E = 2.0e9 Pa) and 0.01 m wide; the proximal one
# starts at the thickness that gives the paper's EI of 1e-3 N m².
#
# Units: SI (m, N).
#
# Expected (tests/test_shipped_scenarios.py and tests/test_design.py check these):
#   equilibrium: the start design at 10 N: the pad elsewhere (160.439 deg) and both flexures
#             above the allowable (54.6 and 45.6 MPa);
#   design: IPOPT solves the full-space problem (6 variables and the 6 coordinates, the
#             equilibrium as constraints) and the optimum is verified: loading it from rest
#             with the plain solver lands on the same equilibrium, stable. The pad meets the
#             pose, both stress bounds are active (safety factors 1.002 and 1.003 against the
#             allowable). sc-casadi run writes the optimised scenario beside results.json,
#             which runs as is and reproduces the pose.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let start = analyses[0]
#   let opt = analyses[1]
#   let pad = opt.cases[0].points.pad
#   check: start.points.pad.angle_deg = 160.439
#   check: start.flexures.proximal.max_stress / 1e6 = 54.6
#   check: start.flexures.distal.max_stress / 1e6 = 45.6
#   check: len(opt.variables) = 6 ~ 0
#   check: pad.x = -0.0446 ~ 1e-9
#   check: pad.y = 0.0645 ~ 1e-9
#   check: pad.angle_deg = 142 ~ 1e-7
#   let prox = opt.cases[0].flexures.proximal
#   let dist = opt.cases[0].flexures.distal
#   check: prox.safety_factor = 1.002
#   check: dist.safety_factor = 1.003
#   check: prox.max_stress / 1e6 = 39.9
#   check: 2.0e9 * 0.01 * 0.00084343**3 / 12 = 1e-3 ~ 1e-8
#   check: 4.0e7 / 1e6 = 40 ~ 0
#   check: 100 * (1 - 3.99e7 / 4.0e7) = 0.25
name: designed-finger
description: "the tendon finger designed to reach a grasp pose at 10 N within its allowable stress"
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}
  chain:
    - flexure: {name: proximal, length: 0.012, E: 2.0e9, width: 0.01, thickness: 0.00084343, n: 3, allowable_stress: 4.0e7}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, E: 2.0e9, width: 0.01, thickness: 0.00085, n: 3, allowable_stress: 4.0e7}
    - link:    {name: distal_link, length: 0.030}
  points:
    pad:   {frame: distal, at: [0.015, 0.005]}
    tip:   {frame: distal_link, at: [0.0, 0.0]}
    t0:    {frame: base, at: [-0.005, 0.005]}      # tendon guides, base to distal link
    t1:    {frame: proximal, at: [0.0, 0.005]}
    t2:    {frame: proximal, at: [0.045, 0.005]}
    t3:    {frame: distal, at: [0.0, 0.005]}
    t4:    {frame: distal, at: [0.022, 0.005]}
loads:
  - tendon:  {tension: 10.0, route: [t0, t1, t2, t3, t4]}
analyses:
  - equilibrium: {}                # the start design
  - design:
      variables:                   # key paths into this file, with their bounds
        model.chain[0].flexure.thickness: {min: 3.0e-4, max: 2.0e-3}   # proximal
        model.chain[2].flexure.thickness: {min: 3.0e-4, max: 2.0e-3}   # distal
        model.points.t0.at[1]: {min: 0.002, max: 0.008}
        model.points.t1.at[1]: {min: 0.002, max: 0.008}
        model.points.t2.at[1]: {min: 0.002, max: 0.008}
        model.points.t3.at[1]: {min: 0.002, max: 0.008}
      targets:
        - {quantity: points.pad.x, value: -0.0446}
        - {quantity: points.pad.y, value: 0.0645}
        - {quantity: points.pad.angle_deg, value: 142.0}
        - {quantity: flexures.proximal.max_stress, max: 3.99e7}   # sampled at 33 sections:
        - {quantity: flexures.distal.max_stress, max: 3.99e7}     # 0.25 % for the peak between
      # the pad's compliance along y (the diagonal entry): the stiffest pad there
      minimize: compliance.pad.y
