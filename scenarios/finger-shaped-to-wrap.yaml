# A finger shaped to wrap an object: the thickness of a tendon-driven PEEK finger strip chosen
# so that, under its cable's 1.2 N, it wraps the cylinder it closes on over 40 degrees (the
# finger of tendon-finger-on-cylinder.yaml, whose thicker strip wraps about half as far). The
# cylinder is a contact along the whole strip (model.contacts[0]); the design
# (analyses[0].design) solves the one variable for the one goal on contact equilibria and
# holds the stress bound at the answer.
#
# Units: SI (m, N; E in Pa). The strip: 0.06 m long, E = 3.6e9 Pa, width 0.01 m, thickness
# between 0.0005 and 0.0008 m (EI = E w t^3 / 12, c = t / 2). The cable is tied to the tip at the
# tab, 0.0004 m off the centre line on the object's side (fixed: it does not move with the
# thickness), and runs straight to the pulley at (0.072, -0.12) m. The circle (radius
# 0.048 m about (0, -0.048) m) is tangent to the strip at the palm.
#
# Physics: where the strip lies on the cylinder its curvature is that of the cylinder and its moment EI/R, so a
# thinner strip (EI ~ t^3) is pressed on further by the same cable: the wrap angle falls with
# the thickness, and the bounds bracket the goal (more than 40 degrees at the thinner bound,
# less at the thicker). On the cylinder the strain is (t/2)/R, the peak stress E t / (2 R).
#
# Expected (tests/test_contact_design.py runs this file and holds the designed thickness to
# the exact shooting reference, sc_casadi/reference/tendon_wrap.py: the reference wraps 40
# degrees at the designed thickness, and a scalar root find on the reference gives the
# design's thickness to five digits):
#   the thickness 0.00059160 m (EI = 6.2116e-4 N m^2), the strip on the cylinder to
#   s* = 0.033510 m (40 degrees), its peak stress 22.185 MPa = E t / (2 R), verified with
#   n = 6 against n + 2.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let d = analyses[0]
#   let eq = analyses[0].cases[0]
#   check: d.targets[0].achieved[0] = 40.0
#   check: eq.contacts.object.regions[0].to_s = 0.033510
#   check: radians(40.0) * 0.048 = 0.033510
#   check: eq.flexures.finger.max_stress / 1e6 = 22.185
#   check: eq.flexures.finger.max_stress * 2 * 0.048 / 3.6e9 = 0.00059160
#   check: 3.6e9 * 0.01 * 0.00059160 ** 3 / 12 = 6.2116e-4
name: finger-shaped-to-wrap
description: A tendon finger's thickness designed so that it wraps a cylinder over 40 degrees.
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
  - design:
      variables:
        "model.chain[0].flexure.thickness": {min: 0.0005, max: 0.0008}
      targets:
        - {quantity: contacts.object.wrap_angle_deg, value: 40.0}
        - {quantity: flexures.finger.max_stress, max: 1.0e8}
