# The two-link tendon finger of two-link-finger-tendon.yaml closing on a round object: a
# rigid disc of radius 15 mm in the pad's path, as a unilateral contact of the pad.
#
# Units: SI (m, N). The disc's centre is given in the base frame, which points up (+y): base
# (0.0718, 0.0391) is world (-0.0391, 0.0718).
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   equilibrium: the pad touches the disc (gap below 1e-9 m, never negative) and is pushed
#             with 0.535 N along the disc's normal; the contact force equals the KKT
#             multiplier recomputed in the test, and the tendon, the flexures and the
#             contact balance in every virtual motion (finite differences of the potential,
#             tests/test_mechanisms.py); the same as the Python API's grasp (the grasp fixture of tests/conftest.py).
#   sweep: tension 0 to 10 N in steps of 1 N; the contact is open at 3 N (gap > 0, zero
#             force) and closed from 4 N on.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let contact = analyses[0].reactions.object
#   check: contact.normal_force = 0.535
#   check: contact.gap < 1e-9
#   check: contact.gap >= 0
#   check: analyses[1].load_factors[3] * 10 = 3 ~ 1e-12
#   check: analyses[1].cases[3].reactions.object.gap > 1e-4
#   check: abs(analyses[1].cases[3].reactions.object.normal_force) < 1e-9
#   check: analyses[1].cases[4].reactions.object.gap < 1e-9
#   check: analyses[1].cases[4].reactions.object.normal_force > 0
name: finger-grasp
description: "tendon finger closing its pad on a round object (contact)"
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
  contacts:
    - name: object
      point: pad
      circle: {center: [0.0718, 0.0391], radius: 0.015}
loads:
  - tendon: {tension: 10.0, route: [t0, t1, t2, t3, t4]}
analyses:
  - equilibrium: {}
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 11}, point: pad}
