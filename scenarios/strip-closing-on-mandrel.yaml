# The spring-steel strip of strip-over-mandrel.yaml closing onto its mandrel step by step: a
# sweep of the tip force from 0.125 N to 2.0 N in 16 steps of 0.125 N, each step a contact
# equilibrium started from the last. Where it touches grows continuously from the clamp with
# the force. Then the tip's stiffness at 2.0 N on the mandrel.
#
# Units: SI (m, N; E in Pa). The strip: 0.1 m long, E = 2.0e11 Pa, width 0.01 m, thickness
# 0.0002 m; the mandrel's radius is 0.08 m, its top at the clamp. The strip first touches
# where F L = EI / R, its curvature at the clamp the mandrel's.
#
# Expected (tests/test_shipped_scenarios.py holds every step to the exact solution of
# reference/mandrel.py: s*, the tip, the resultant): at 0.125 N open; from 0.25 N on the
# mandrel from the clamp (to s* = 0.019977 m); at 2.0 N to s* = 0.081765 m, the resultant on
# the strip 2.6290 N. There (analyses[1], stiffness with the contact layout held) the tip's
# compliance is 2.5390e-4 m/N down and 1.0314e-3 m/N along x, the derivatives of the contact
# solve's tip (the region moving).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let path = analyses[0].contact_path.mandrel
#   check: 2.0 * path.load_factor[0] = 0.125
#   check: path.contact_length[0] = 0 ~ 1e-15
#   check: 2.0 * path.load_factor[1] = 0.25
#   check: path.regions[1][0][1] = 0.019977
#   check: path.regions[-1][0][1] = 0.081765
#   check: path.magnitude[-1] = 2.6290
#   check: analyses[1].cartesian_compliance[1][1] = 2.5390e-4
#   check: analyses[1].cartesian_compliance[0][0] = 1.0314e-3
name: strip-closing-on-mandrel
description: A strip closing onto a mandrel as its tip force grows (a contact sweep).
units: {length: m, force: N}
model:
  chain:
    - flexure: {name: strip, length: 0.1, E: 2.0e11, width: 0.01, thickness: 0.0002, n: 6}
  points:
    tip: {frame: strip}
  contacts:
    - name: mandrel
      flexure: strip
      circle: {center: [0.0, -0.08], radius: 0.08}
loads:
  - force: {at: tip, value: [0.0, -2.0]}
analyses:
  - sweep: {load_factor: {from: 0.0625, to: 1.0, num: 16}, point: tip}
  - stiffness: {at: tip}
