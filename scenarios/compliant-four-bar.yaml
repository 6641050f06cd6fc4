# A compliant four-bar with four living hinges: short flexures (1 mm) at the corners of a
# 30 x 40 mm parallelogram joined by rigid links (crank, coupler, rocker; the ground is the
# fourth bar). The loop closes with a weld between the rocker's end and the tip of the
# fourth hinge, a branch from the ground; a moment drives the crank.
#
# Units: SI (m, N); hinge EI = 1e-4 N m^2, so each hinge is a pivot of stiffness
# EI / L = 0.1 N m/rad.
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   equilibrium: the crank turns 0.278 deg under 2 mN m: input stiffness 0.412 N m/rad,
#             within 4 % of the rigid-body (pseudo-rigid) four-bar with four pivots of
#             stiffness EI/L, 4 EI/L = 0.4 N m/rad (the hinges' own length makes the rest);
#             the coupler translates (it turns < 2 % of the crank) and the rocker follows
#             the crank, as a parallelogram's does; the weld closes to 1e-12 m.
#   sweep: the moment grows from 0 to 20 mN m (crank ~2.8 deg).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). The crank's end frame turns with the crank; the
# coupler and the rocker end are -90 deg from it at rest.
#   let eq = analyses[0]
#   let turn = radians(eq.frames.crank.angle_deg)
#   check: eq.frames.crank.angle_deg = 0.278
#   check: 0.002 / turn = 0.412
#   check: 1e-4 / 0.001 = 0.1 ~ 1e-12
#   check: 4 * 1e-4 / 0.001 = 0.4 ~ 1e-12
#   check: 100 * abs(0.002 / turn / 0.4 - 1) < 4
#   check: 100 * abs((radians(eq.frames.coupler.angle_deg) + pi / 2) / turn) < 2
#   check: (radians(eq.points.rocker_end.angle_deg) + pi / 2) / turn = 1 ~ 0.02
#   check: hypot(eq.points.rocker_end.x - eq.points.hinge_d_tip.x, eq.points.rocker_end.y - eq.points.hinge_d_tip.y) < 1e-12
#   check: 1000 * analyses[1].load_factors[-1] * 0.002 = 20 ~ 1e-12
#   check: analyses[1].cases[-1].frames.crank.angle_deg = 2.8
name: compliant-four-bar
description: "four living hinges on a parallelogram, a moment on the crank"
model:
  base: {angle_deg: 90}
  chain:
    - flexure: {name: hinge_a, length: 0.001, EI: 1.0e-4, n: 3}
    - link:    {name: crank, length: 0.029, angle_deg: -90}
    - flexure: {name: hinge_b, length: 0.001, EI: 1.0e-4, n: 3}
    - link:    {name: coupler, length: 0.039, angle_deg: -90}
    - flexure: {name: hinge_c, length: 0.001, EI: 1.0e-4, n: 3}
    - link:    {name: rocker, length: 0.028}
  branches:
    - name: ground_d
      base: {y: -0.040}
      chain:
        - flexure: {name: hinge_d, length: 0.001, EI: 1.0e-4, n: 3}
  points:
    rocker_end: {frame: rocker}
    hinge_d_tip: {frame: hinge_d}
    coupler_mid: {frame: hinge_b, at: [0.020, 0.0]}
  closures:
    - {name: hinge_d_weld, between: [rocker_end, hinge_d_tip], kind: weld, angle_deg: -180}
loads:
  - moment: {frame: crank, value: 0.002}
analyses:
  - equilibrium: {}
  - sweep: {load_factor: {from: 0.0, to: 10.0, num: 11}, point: coupler_mid}
