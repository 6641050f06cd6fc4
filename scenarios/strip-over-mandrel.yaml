# A spring-steel strip clamped tangent to a cylindrical mandrel and pushed down at its tip:
# it lies on the mandrel from the clamp to where it leaves it, s*, and is a free elastica
# beyond. Where and how long it touches is the answer (model.contacts[0]: the whole flexure
# against the circle), not an input.
#
# Units: SI (m, N; E in Pa). The strip: 0.1 m long, E = 2.0e11 Pa, width 0.01 m, thickness
# 0.0002 m; the mandrel's radius is 0.08 m, its top at the clamp. Variants: light (0.4 N)
# and hard (40.0 N).
#
# Physics (sc_casadi/reference/mandrel.py derives it): on the mandrel the moment is EI/R,
# constant, so the strip carries only a tension T = F sin(theta*), theta* = s*/R, and the
# mandrel presses with T/R along the whole contact and with F cos(theta*) where the strip
# leaves it.
#
# Expected (tests/test_shipped_scenarios.py holds both variants to the exact solution of
# reference/mandrel.py: s*, the tip, the resultant; tests/test_contact_along.py the forces):
#   light: on the mandrel to s* = 0.04227 m; there a concentrated 0.34545 N, along the
#       contact a pressure of 2.5207 N/m; resultant (0.20166, 0.4) N; the tip at
#       (0.081998, -0.050439) m.
#   hard: on the mandrel nearly to its tip, to 0.09872 m, in tension 37.753 N.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let light = variants[name=light].analyses[0].contacts.mandrel
#   let hard = variants[name=hard].analyses[0].contacts.mandrel
#   check: light.regions[0].to_s = 0.04227
#   check: hypot(light.forces[-1].force[0], light.forces[-1].force[1]) = 0.34545
#   check: light.forces[0].pressure = 2.5207
#   check: light.force[0] = 0.20166
#   check: light.force[1] = 0.4
#   check: variants[name=light].analyses[0].points.tip.x = 0.081998
#   check: variants[name=light].analyses[0].points.tip.y = -0.050439
#   check: hard.regions[0].to_s = 0.09872
#   check: hard.tension[0] = 37.753
name: strip-over-mandrel
description: A strip clamped tangent to a mandrel, pushed onto it by a tip force.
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
  - force: {at: tip, value: [0.0, -0.4]}
analyses:
  - equilibrium: {}
variants:
  - name: light
    set: {}
  - name: hard
    set: {"loads[0].force.value": [0.0, -40.0]}
