# A palm with two flexure fingers (a tree): a rigid palm link carries an index finger at its
# base and a thumb at its far end, both mounted by their branch base poses; gravity acts on
# the links' masses and on the flexures' own weight.
#
# Units: SI (m, N, kg); g = 9.81 m/s^2 along -y.
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   equilibrium: the fingers do not interact, so each finger's coordinates and tip equal
#             those of the same finger solved alone as a serial chain on its mount pose
#             (to 1e-10), under its own tip force and gravity.
#   index tip  (-0.0272, 0.0585) m, thumb tip (0.0401, 0.0534) m.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   check: analyses[0].points.index_tip.x = -0.0272
#   check: analyses[0].points.index_tip.y = 0.0585
#   check: analyses[0].points.thumb_tip.x = 0.0401
#   check: analyses[0].points.thumb_tip.y = 0.0534
name: palm-two-fingers
description: "palm with an index finger and a thumb (tree), tip forces and gravity"
model:
  chain:
    - link: {name: palm, length: 0.06, mass: 0.05}
  branches:
    - name: index
      mount: base
      base: {x: 0.0, y: 0.0, angle_deg: 90}
      chain:
        - flexure: {name: index_flex, length: 0.015, EI: 2.0e-4, n: 4, mass_per_length: 0.02}
        - link:    {name: index_link, length: 0.05, mass: 0.01}
    - name: thumb
      mount: palm
      base: {angle_deg: 100}
      chain:
        - flexure: {name: thumb_flex, length: 0.012, EI: 2.0e-4, n: 4, mass_per_length: 0.02}
        - link:    {name: thumb_link, length: 0.045, mass: 0.01}
  points:
    index_tip: {frame: index_link}
    thumb_tip: {frame: thumb_link}
loads:
  - force:   {at: index_tip, value: [-0.1, 0.0]}
  - force:   {at: thumb_tip, value: [-0.05, 0.0]}
  - gravity: {g: [0.0, -9.81]}
analyses:
  - equilibrium: {}
