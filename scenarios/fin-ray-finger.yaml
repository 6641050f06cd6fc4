# A Fin Ray-like finger closing on a cylinder: two nylon strips joined at the tip (a pin
# closure), a rib between their middles (a rigid link pinned to the front strip), the object
# pressed 0.005 m into the front strip at three fifths of the finger's length. The cylinder is
# a contact along both flexures of the front strip (model.contacts, one per flexure, the same
# circle): where the strip touches is the answer, and the strip stays outside it.
#
# Units: SI (m, N; E in Pa). Strips 0.02 m wide and 0.001 m thick, E = 2.0e9 Pa, so
# EI = 3.3333e-3 N m^2. The front strip runs along +x from the origin, 0.1 m long (two
# flexures of 0.05 m); the back strip from (0, -0.04) m to the front strip's tip, 0.10770 m
# long (two halves); the rib 0.02 m long between their middles. The circle (radius 0.03 m
# about (0.06, 0.025) m) overlaps the unloaded front strip by 0.005 m: the solve pushes the
# finger out of it (the object indents the finger: a grasp closing by a set displacement).
#
# Physics: pushed between its rib and its tip, the front strip gives way under the push, and
# the closed frame (the back strip, the rib, the tip pin) turns the front strip's tip back
# towards the object: the Fin Ray effect, the tip moving towards the object while the pushed
# part moves away. Nothing else loads the finger, so the two clamps carry the object's push
# (tests/test_fin_ray.py checks the balance with the support forces from the Lagrangian's
# derivative with respect to each clamp's pose, an independent route to them).
#
# Expected (tests/test_shipped_scenarios.py and tests/test_fin_ray.py: no section inside the
# object, no pull, the global balance of the push and the two clamps' reactions, forces and
# moments, the answer converging from n = 4 to n = 6, the tip towards the object):
#   n6: the front strip touches the object at one section, s = 0.0098 m along its upper
#       flexure (0.0598 m from the clamp), pushed by (-0.0621, -4.2855) N; the lower flexure
#       clears it by 0.00115 m; the tip moves +0.000185 m in y (towards the object), the
#       rib's joint -0.00443 m (away).
#   n4: within 2e-8 m of n6 at the tip; its own truncation estimate (every flexure with
#       n + 2 terms, the back strip's too) says 7.8e-8 of the mechanism's length, 0.2277 m:
#       the change itself; its peak stress is 0.0024 off (relative), so n4 is not within
#       the tolerance 1e-3 (2 x each estimate is above it) and says so; n6 is.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let eq = variants[name=n6].analyses[0]
#   let n4 = variants[name=n4].analyses[0]
#   check: 2.0e9 * 0.02 * 0.001 ** 3 / 12 = 3.3333e-3
#   check: 0.03 - 0.025 = 0.005
#   check: sqrt(0.04 ** 2 + 0.1 ** 2) = 0.10770
#   check: len(eq.contacts.lower.regions) = 0
#   check: eq.contacts.lower.gap = 0.00115
#   check: eq.contacts.upper.regions[0].to_s = 0.0098
#   check: eq.contacts.upper.regions[0].to_s + 0.05 = 0.0598
#   check: eq.contacts.upper.force[0] = -0.0621
#   check: eq.contacts.upper.force[1] = -4.2855
#   check: eq.points.front_tip.y = 0.000185
#   check: eq.points.front_mid.y = -0.00443
#   let tip4 = n4.points.front_tip
#   let tip6 = eq.points.front_tip
#   check: hypot(tip4.x - tip6.x, tip4.y - tip6.y) < 2e-8
#   check: n4.accuracy.max_position = 7.8e-8
#   check: n4.accuracy.max_stress = 0.0024
#   check: eq.accuracy.max_stress < 5e-4
#   check: 1.6e-8 * 0.2277 = 3.6e-9
#   check: abs(n4.contacts.upper.regions[0].to_s - eq.contacts.upper.regions[0].to_s) < 2e-8
name: fin-ray-finger
description: A Fin Ray-like finger (two strips pinned at the tip, a rib) closing on a cylinder.
units: {length: m, force: N}
model:
  chain:
    - flexure: {name: front_low, length: 0.05, E: 2.0e9, width: 0.02, thickness: 0.001, n: 6}
    - flexure: {name: front_up, length: 0.05, E: 2.0e9, width: 0.02, thickness: 0.001, n: 6}
  branches:
    - name: back
      mount: base
      base: {x: 0.0, y: -0.04, angle_deg: 21.801409486351815}
      chain:
        - flexure: {name: back_low, length: 0.05385164807134504, E: 2.0e9, width: 0.02,
                    thickness: 0.001, n: 6}
        - flexure: {name: back_up, length: 0.05385164807134504, E: 2.0e9, width: 0.02,
                    thickness: 0.001, n: 6}
    - name: ribs
      mount: back_low
      base: {angle_deg: 68.19859051364818}
      chain:
        - link: {name: rib, length: 0.02}
  points:
    front_tip: {frame: front_up}
    front_mid: {frame: front_low}
    back_tip: {frame: back_up}
    rib_end: {frame: rib}
  closures:
    - {name: tip, between: [front_tip, back_tip], kind: pin}
    - {name: rib_joint, between: [rib_end, front_mid], kind: pin}
  contacts:
    - name: lower
      flexure: front_low
      circle: {center: [0.06, 0.025], radius: 0.03}
    - name: upper
      flexure: front_up
      circle: {center: [0.06, 0.025], radius: 0.03}
loads: []
analyses:
  - equilibrium: {}
variants:
  - name: n6
    set: {}
  - name: n4
    set:
      model.chain[0].flexure.n: 4
      model.chain[1].flexure.n: 4
      model.branches[0].chain[0].flexure.n: 4
      model.branches[0].chain[1].flexure.n: 4
