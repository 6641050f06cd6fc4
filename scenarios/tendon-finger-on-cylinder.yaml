# A tendon-driven finger closing on a cylinder: one PEEK strip clamped at the palm, its base
# against the object, a cable tied to the fingertip on its face towards the object (half the
# thickness, 0.0004 m, off the centre line) and pulled towards a pulley. The cylinder is a
# contact along the whole strip (model.contacts[0]): where and how far the finger wraps it is
# the answer, not an input.
#
# Units: SI (m, N; E in Pa). The strip: 0.06 m long, E = 3.6e9 Pa, width 0.01 m, thickness
# 0.0008 m, so EI = 1.536e-3 N m^2. The circle (radius 0.048 m about (0, -0.048) m, tangent to
# the strip at the palm) is the object grown by half the strip's thickness: the centre line
# stays outside it. The pulley is at (0.072, -0.12) m, the cable straight from the tab to it.
# Variants by the cable's tension: open (0.4 N), light (1.2 N) and hard (12.0 N).
#
# Physics (sc_casadi/reference/tendon_wrap.py derives it and solves it by shooting): the cable
# pulls the tip with F = T (A - P)/|A - P|, its direction following the tip, and the moment
# of the tab's offset. Where the strip lies on the cylinder its curvature is the cylinder's,
# 1/R, the moment EI/R constant, so it carries an axial force only: the cylinder presses with
# tension/R along the contact and with a concentrated force where the strip leaves it. By
# statics of the strip beyond the clamp, the cylinder's resultant and the cable's pull sum to
# the clamp's axial force, (tension, 0).
#
# Expected (tests/test_shipped_scenarios.py holds each variant to the shooting reference: s*,
# the tip, the resultant, the tension; tests/test_tendon_finger.py checks the wrapped part's
# curvature and position, no penetration on dense samples, no pull, the statics, and the open
# finger against the same finger solved without contact):
#   open: the finger curls less than the cylinder and touches it only at the palm: no
#       contact force, the tip at (0.057307, -0.016215) m.
#   light: on the cylinder to s* = 0.017704 m (a wrap of 21.1 deg), in tension 0.67616 N; the
#       cylinder's resultant (0.40289, 1.1685) N; the tip at (0.050924, -0.028404) m.
#   hard: on the cylinder to s* = 0.046588 m (a wrap of 55.6 deg), in tension 11.428 N; the
#       cylinder's resultant (7.9935, 11.498) N; the tip at (0.046276, -0.032519) m.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let open = variants[name=open].analyses[0]
#   let light = variants[name=light].analyses[0]
#   let hard = variants[name=hard].analyses[0]
#   check: 3.6e9 * 0.01 * 0.0008 ** 3 / 12 = 1.536e-3
#   check: len(open.contacts.object.regions) = 0
#   check: open.points.tip.x = 0.057307
#   check: open.points.tip.y = -0.016215
#   check: light.contacts.object.regions[0].to_s = 0.017704
#   check: light.points.tip.x = 0.050924
#   check: light.points.tip.y = -0.028404
#   check: degrees(light.contacts.object.regions[0].to_s / 0.048) = 21.1
#   check: light.contacts.object.tension[0] = 0.67616
#   check: light.contacts.object.force[0] = 0.40289
#   check: light.contacts.object.force[1] = 1.1685
#   check: hard.contacts.object.regions[0].to_s = 0.046588
#   check: degrees(hard.contacts.object.regions[0].to_s / 0.048) = 55.6
#   check: hard.contacts.object.tension[0] = 11.428
#   check: hard.contacts.object.force[0] = 7.9935
#   check: hard.contacts.object.force[1] = 11.498
#   check: hard.points.tip.x = 0.046276
#   check: hard.points.tip.y = -0.032519
name: tendon-finger-on-cylinder
description: A tendon-driven finger strip wrapping a cylinder from its palm.
units: {length: m, force: N}
model:
  chain:
    - flexure: {name: finger, length: 0.06, E: 3.6e9, width: 0.01, thickness: 0.0008, n: 6}
  points:
    pulley: {frame: base, at: [0.072, -0.12]}
    tab: {frame: finger, at: [0.0, -0.0004]}
    tip: {frame: finger}
  contacts:
    - name: object
      flexure: finger
      circle: {center: [0.0, -0.048], radius: 0.048}
loads:
  - tendon: {tension: 1.2, route: [pulley, tab]}
analyses:
  - equilibrium: {}
variants:
  - name: open
    set: {"loads[0].tendon.tension": 0.4}
  - name: light
    set: {}
  - name: hard
    set: {"loads[0].tendon.tension": 12.0}
