# A tendon-driven continuum finger: one PEEK strip with the tendon's guides along it (points
# at arc lengths s = 0.02, 0.04 and 0.06 m, 0.004 m off the centre line), tied at its tip and
# pulled with 3.0 N. No element ends at a guide: the points sit on the strip itself.
#
# Units: SI (m, N; E in Pa). The strip: 0.08 m long, E = 3.6e9 Pa, width 0.01 m, thickness
# 0.0006 m, so EI = 6.48e-4 N m^2 and the outer fibre is 0.0003 m from the centre line.
#
# Each guide turns the tendon, so the curvature jumps there, and a polynomial series approaches
# a jump only slowly: the flexure has n: auto, terms added two at a time until the truncation
# estimate meets the default tolerance 0.001 of the length. The estimate (n against n + 2) is
# reliable where the series converges fast; here it is not, and the accuracy entry says so.
#
# Expected (tests/test_points_along.py checks the same construction converging to the split
# flexure; tests/test_scenario_claims.py checks these):
#   equilibrium: n: auto settles at n = 13; the tip at (-0.053387, 0.046005) m, 188.495 deg
#       (the strip curls past a half turn). The same strip split at the guides into four
#       flexures (a guide at each end, no load along a piece) puts the tip at (-0.053399,
#       0.045970) m, 188.551 deg: 3.7e-5 m (0.00046 of the length, within the tolerance) and
#       0.056 deg apart; the estimate said 1.9e-5 m.
#   stress: at most 25.8 MPa, safety factor 3.49 against the allowable_stress 9.0e7 Pa.
#   n3 variant: the tip is 3.5e-4 m from the split strip's; the estimate says 5.8e-5 m and
#       0.19 deg, above the tolerance, so the result warns (and notes it may be too small).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). split_strip_tip(T) is the split strip's tip,
# built through the Python API.
#   let eq = variants[name=auto].analyses[0]
#   let tip = eq.points.tip
#   let n3 = variants[name=n3].analyses[0]
#   let split = split_strip_tip(3.0)
#   check: len(eq.q.strip) = 13
#   check: tip.x = -0.053387
#   check: tip.y = 0.046005
#   check: tip.angle_deg = 188.495
#   check: split.x = -0.053399
#   check: split.y = 0.045970
#   check: split.angle_deg = 188.551
#   check: hypot(tip.x - split.x, tip.y - split.y) = 3.7e-5
#   check: hypot(tip.x - split.x, tip.y - split.y) / 0.08 = 0.00046
#   check: abs(tip.angle_deg - split.angle_deg) = 0.056
#   check: eq.accuracy.max_position = 1.9e-5
#   check: eq.flexures.strip.max_stress / 1e6 = 25.8
#   check: eq.flexures.strip.safety_factor = 3.49
#   check: 3.6e9 * 0.01 * 0.0006 ** 3 / 12 = 6.48e-4
#   check: 0.0006 / 2 = 0.0003
#   check: hypot(n3.points.tip.x - split.x, n3.points.tip.y - split.y) = 3.5e-4
#   check: n3.accuracy.max_position = 5.8e-5
#   check: n3.accuracy.max_angle_deg = 0.19
#   check: eq.accuracy.tolerance = 0.001
name: tendon-guided-strip
description: a tendon guided along one flexure (points at arc lengths), n auto
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}
  chain:
    - flexure: {name: strip, length: 0.08, E: 3.6e9, width: 0.01, thickness: 0.0006,
                allowable_stress: 9.0e7, n: auto}
  points:
    anchor: {frame: base, at: [0.0, 0.004]}
    g1:     {frame: strip, s: 0.02, at: [0.0, 0.004]}
    g2:     {frame: strip, s: 0.04, at: [0.0, 0.004]}
    g3:     {frame: strip, s: 0.06, at: [0.0, 0.004]}
    end:    {frame: strip, at: [0.0, 0.004]}
    tip:    {frame: strip}
loads:
  - tendon: {tension: 3.0, route: [anchor, g1, g2, g3, end]}
analyses:
  - equilibrium: {}
  - stiffness: {at: tip}
variants:
  - name: auto
    description: n raised until the truncation estimate meets the tolerance
  - name: n3
    description: the default n = 3
    set:
      model.chain[0].flexure.n: 3
