# The two-link tendon-driven finger of Odhner & Dollar, "The smooth curvature flexure
# model", section III.C (fig. 8, table I), case (ii): the 10 N tendon alone (no pad force;
# scenarios/two-link-finger.yaml adds it). Two flexures joined by rigid links, in the
# geometry of scenarios/interface-example.yaml (the paper does not give its own), base
# pointing up (+y).
#
# Units: SI (m, N; EI in N m^2). The finger is 0.012 + 0.045 + 0.010 + 0.030 = 0.097 m long.
#
# Variants: sc3 (the file as written, 3 smooth-curvature parameters per flexure) and
# discrete16, the paper's reference model: every flexure split into 16 rigid segments with
# torsional springs EI/(L/16) at the segment midpoints.
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   sc3 pad         (-0.057752, 0.050795) m, 160.439 deg
#   discrete16 pad  (-0.057780, 0.050750) m, 160.493 deg
#   difference      52.5 um = 0.054 % of the finger's length, 0.055 deg: the paper's claim
#                   (within 0.1 % and 0.1 deg). Independent reference: the same finger built
#                   through the Python API (sc_casadi.validation.paper.finger); with 64 segments its pad lies
#                   within 3.6 um (0.0037 %) of sc3, i.e. the discrete model converges to
#                   the smooth curvature answer.
#   stiffness at pad: the compliance of the pad matches finite differences of the
#                   equilibrium under a small extra pad force.
#   sweep: the tension grows from 0 to 10 N (20 load factors); its last case is the
#                   equilibrium above.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). finger_pad(N, pad_force) is the pad of the same
# finger built through the Python API (sc_casadi.validation.paper.finger) with N rotational links per flexure,
# or SC-3 for N = None.
#   let sc3 = variants[name=sc3].analyses[0].points.pad
#   let d16 = variants[name=discrete16].analyses[0].points.pad
#   check: sc3.x = -0.057752
#   check: sc3.y = 0.050795
#   check: sc3.angle_deg = 160.439
#   check: d16.x = -0.057780
#   check: d16.y = 0.050750
#   check: d16.angle_deg = 160.493
#   check: 0.012 + 0.045 + 0.010 + 0.030 = 0.097 ~ 1e-15
#   check: 1e6 * hypot(sc3.x - d16.x, sc3.y - d16.y) = 52.5
#   check: 100 * hypot(sc3.x - d16.x, sc3.y - d16.y) / 0.097 = 0.054
#   check: abs(sc3.angle_deg - d16.angle_deg) = 0.055
#   let api = finger_pad(None, False)
#   let api16 = finger_pad(16, False)
#   let api64 = finger_pad(64, False)
#   check: hypot(api.x - sc3.x, api.y - sc3.y) < 1e-9
#   check: hypot(api16.x - d16.x, api16.y - d16.y) < 1e-9
#   check: 1e6 * hypot(api64.x - sc3.x, api64.y - sc3.y) = 3.6
#   check: 100 * hypot(api64.x - sc3.x, api64.y - sc3.y) / 0.097 = 0.0037
#   check: len(variants[name=sc3].analyses[2].cases) = 20 ~ 0
#   check: variants[name=sc3].analyses[2].load_factors[-1] = 1 ~ 0
#   let last = variants[name=sc3].analyses[2].cases[-1].points.pad
#   check: hypot(last.x - sc3.x, last.y - sc3.y) < 1e-9
name: two-link-finger-tendon
description: "tendon-driven two-link finger, 10 N tendon alone (paper III.C case ii)"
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
    t0:    {frame: base, at: [-0.005, 0.005]}      # tendon guides, base to distal link
    t1:    {frame: proximal, at: [0.0, 0.005]}
    t2:    {frame: proximal, at: [0.045, 0.005]}
    t3:    {frame: distal, at: [0.0, 0.005]}
    t4:    {frame: distal, at: [0.022, 0.005]}
loads:
  - tendon:  {tension: 10.0, route: [t0, t1, t2, t3, t4]}
analyses:
  - equilibrium: {}
  - stiffness: {at: pad}
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 20}, point: pad}
variants:
  - {name: sc3}
  - name: discrete16
    description: 16 rotational links per flexure, the paper's reference model
    set:
      model.chain[0].flexure.model: discrete
      model.chain[0].flexure.segments: 16
      model.chain[2].flexure.model: discrete
      model.chain[2].flexure.segments: 16
