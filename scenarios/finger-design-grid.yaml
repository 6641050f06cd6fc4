# Design study of the tendon-driven two-link finger (paper III.C, scenarios/two-link-finger-
# tendon.yaml): the distal flexure's thickness against the tendon tension, every
# combination a variant (a grid). The variants change numbers only (a thickness is the
# flexure's EI and stress section, a tension a load value), so they share one compiled model
# and their equilibria are solved as one batch on the Newton kernel, each verified as a
# single solve is (results.json: grid.method). solver.method batch asks for the batch path
# however few the variants (auto takes it for large studies only: a few single solves cost
# no more than one batch). results.json's grid table has per
# variant the pad's pose and the diagonal of the pad's Cartesian stiffness; grid.png draws
# a heat map of each. benchmarks/throughput.py runs the same study on a 40 x 25 grid.
#
# Units: SI (m, N; E in Pa). Distal flexure 10 mm long, 10 mm wide, E = 2 GPa (a polymer),
# thickness 0.0006 to 0.0011 m; tendon 2 to 10 N.
#
# Expected: a thinner flexure and a higher tension curl the finger further (the pad's angle
# grows with the tension, by more than 50 deg at the thinnest, and falls with the
# thickness); the pad's x stiffness grows more than five times from the thinnest to the
# thickest. The equilibria are those of IPOPT (tests/test_batch_runner.py runs this grid
# with solver.method ipopt and compares every entry).
#
# Checked (tests/test_scenario_claims.py):
#   let angle0 = variants[0].analyses[0].points.pad.angle_deg
#   let angle4 = variants[4].analyses[0].points.pad.angle_deg
#   check: angle4 - angle0 > 50
#   check: angle4 - variants[19].analyses[0].points.pad.angle_deg > 0
#   check: variants[15].analyses[1].cartesian_stiffness[0][0] / variants[0].analyses[1].cartesian_stiffness[0][0] > 5
name: finger-design-grid
description: "two-link finger: distal flexure thickness x tendon tension, 4 x 5 variants"
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}
  chain:
    - flexure: {name: proximal, length: 0.012, EI: 1.0e-3, n: 3}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, E: 2.0e9, width: 0.01, thickness: 0.00085, n: 3}
    - link:    {name: distal_link, length: 0.030}
  points:
    pad:   {frame: distal, at: [0.015, 0.005]}
    tip:   {frame: distal_link, at: [0.0, 0.0]}
    t0:    {frame: base, at: [-0.005, 0.005]}
    t1:    {frame: proximal, at: [0.0, 0.005]}
    t2:    {frame: proximal, at: [0.045, 0.005]}
    t3:    {frame: distal, at: [0.0, 0.005]}
    t4:    {frame: distal, at: [0.022, 0.005]}
loads:
  - tendon:  {tension: 10.0, route: [t0, t1, t2, t3, t4]}
analyses:
  - equilibrium: {}
  - stiffness: {at: pad}
solver: {method: batch}
variants:
  grid:
    model.chain[2].flexure.thickness: [0.0006, 0.00075, 0.0009, 0.0011]
    loads[0].tendon.tension: [2.0, 4.0, 6.0, 8.0, 10.0]
