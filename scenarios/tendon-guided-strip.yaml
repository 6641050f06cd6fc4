# A tendon-driven continuum finger: one PEEK strip with the tendon's guides along it (points
# at arc lengths s = 0.02, 0.04 and 0.06 m, 0.004 m off the centre line), tied at its tip and
# pulled with 3.0 N. No element ends at a guide: the points sit on the strip itself.
#
# Units: SI (m, N; E in Pa). The strip: 0.08 m long, E = 3.6e9 Pa, width 0.01 m, thickness
# 0.0006 m, so EI = 6.48e-4 N m^2 and the outer fibre is 0.0003 m from the centre line.
#
# Each guide turns the tendon, and pulls off the centre line (0.004 m), so the curvature jumps
# there: the strip is split at the guides into four stretches, each its own series of n terms
# (q lists 4 n), so the answer converges as fast as a strip loaded at its tip. The flexure has
# n: auto: terms added two at a time until the truncation estimate (tip, angle and peak
# stress) meets the default tolerance 0.001 with its factor 2 margin.
#
# Expected (tests/test_shipped_scenarios.py and tests/test_loads_along_flexures.py check the
# same construction against the exact elastica and the strip built as four flexures):
#   equilibrium: n: auto settles at n = 5 per stretch (20 terms); the tip at (-0.053399,
#       0.045970) m, 188.551 deg (the strip curls past a half turn), the same as the strip
#       built as four flexures joined at the guides with n = 5 each.
#   stress: at most 25.1 MPa, safety factor 3.58 against the allowable_stress 9.0e7 Pa. The
#       four stretches bend alike (the tendon pulls each the same way), so the peak is reached
#       at the middle of each, equal to round-off; a peak reached at several points is
#       reported at the first (at_s = 0.01 m), so a solve's last digits do not pick the
#       point, and the estimate's at_s is at round-off.
#   n3 variant: 5.5e-8 m from the n = 5 answer, as its estimate says; its peak stress 8.3e-4
#       off, which with the factor 2 margin is above the tolerance, so the result warns. Its
#       peaks sit at the same four points.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). split_strip_tip(T, pieces, n) is the strip built
# as four flexures through the Python API.
#   let eq = variants[name=auto].analyses[0]
#   let tip = eq.points.tip
#   let n3 = variants[name=n3].analyses[0]
#   let split = split_strip_tip(3.0, 4, 5)
#   check: len(eq.q.strip) = 20
#   check: eq.accuracy.flexures.strip.n = 5
#   check: tip.x = -0.053399
#   check: tip.y = 0.045970
#   check: tip.angle_deg = 188.551
#   check: split.x = -0.053399
#   check: split.y = 0.045970
#   check: split.angle_deg = 188.551
#   check: eq.flexures.strip.max_stress / 1e6 = 25.1
#   check: eq.flexures.strip.at_s = 0.01
#   check: eq.flexures.strip.safety_factor = 3.58
#   check: 3.6e9 * 0.01 * 0.0006 ** 3 / 12 = 6.48e-4
#   check: 0.0006 / 2 = 0.0003
#   check: hypot(n3.points.tip.x - tip.x, n3.points.tip.y - tip.y) = 5.5e-8
#   check: n3.accuracy.max_position = 5.5e-8
#   check: n3.accuracy.max_stress = 8.3e-4
#   check: n3.flexures.strip.at_s = 0.01
#   check: eq.accuracy.flexures.strip.at_s ~= 1e-16
#   check: n3.accuracy.flexures.strip.at_s ~= 1e-16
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
