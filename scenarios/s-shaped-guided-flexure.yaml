# An S-shaped flexure: clamped at the base, its tip free to move but held at zero angle (an
# angle closure, as a flexure guided by a parallel stage is), under a transverse tip force
# F L^2/EI = 20. The shape is antisymmetric about mid-length, where the curvature changes
# sign, so only the odd Legendre terms of the curvature carry it and an odd n adds nothing:
# the default n = 3 is as good as n = 2 here. How wrong is it, and how many terms are needed?
#
# Units: nondimensional, L = 1, EI = 1 (forces are F L^2/EI, lengths x/L).
#
# Variants: auto (the file as written: n: auto with tolerance 1e-6, raised two terms at a
# time until the truncation estimate is met) and n3 (the default n = 3).
#
# Expected (tests/test_accuracy.py checks the estimate against the exact elastica for
# n = 2..10): the exact answer is the elastica of two cantilevers of length L/2 under F (the
# inflection at mid-length carries the force only), tip (0.612372, 0.713792).
#   n3:   tip (0.613824, 0.699318), 0.0145 of L off; its truncation estimate says 0.0145
#         and the result warns (above the 0.001 default tolerance).
#   auto: n = 15: the peak stress (at the clamp) converges more slowly than the tip, and the
#         estimate holds it to the tolerance too (with its factor 2 margin); the tip within
#         1e-9 of the exact one, the peak curvature 6.123715 against the exact 6.123716 (the
#         clamp's of each half), 2.3e-7 off, and the estimate says 3.2e-7.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md).
#   let exact = elastica(0.0, 20.0, 0.0, 0.5)
#   let auto = variants[name=auto].analyses[0]
#   let n3 = variants[name=n3].analyses[0]
#   check: 2 * exact.tip_x = 0.612372
#   check: 2 * exact.tip_y = 0.713792
#   check: n3.points.tip.x = 0.613824
#   check: n3.points.tip.y = 0.699318
#   check: hypot(n3.points.tip.x - 2 * exact.tip_x, n3.points.tip.y - 2 * exact.tip_y) = 0.0145
#   check: n3.accuracy.max_position = 0.0145
#   check: n3.accuracy.tolerance = 0.001
#   check: len(auto.q.beam) = 15
#   check: hypot(auto.points.tip.x - 2 * exact.tip_x, auto.points.tip.y - 2 * exact.tip_y) < 1e-9
#   check: auto.flexures.beam.max_curvature = 6.123715
#   check: exact.base_curvature = 6.123716
#   check: 1 - auto.flexures.beam.max_curvature / exact.base_curvature = 2.3e-7
#   check: auto.accuracy.max_stress = 3.2e-7
name: s-shaped-guided-flexure
description: a guided (S-shaped) flexure, n = 3 against n auto
units: {length: L, force: EI/L^2}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: auto, tolerance: 1.0e-6}
  points:
    tip: {frame: beam}
    anchor: {frame: base}
  closures:
    - {name: guide, between: [tip, anchor], kind: angle}
loads:
  - force: {at: tip, value: [0.0, 20.0]}
analyses:
  - equilibrium: {}
variants:
  - name: auto
    description: n raised until the truncation estimate is below 1e-6 L
  - name: n3
    description: the default n = 3, which an antisymmetric shape cannot use fully
    set:
      model.chain[0].flexure.n: 3
