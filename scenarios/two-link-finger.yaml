# The two-link tendon-driven finger of Odhner & Dollar, "The smooth curvature flexure
# model", section III.C (fig. 8, table I), case (iv): a 10 N tendon plus a 0.5 N horizontal
# force on the distal pad. Two flexures joined by rigid links, in the geometry of
# scenarios/interface-example.yaml (the paper does not give its own), base pointing up (+y).
#
# Units: SI (m, N; EI in N m^2). The finger is 0.012 + 0.045 + 0.010 + 0.030 = 0.097 m long.
#
# Variants: sc3 (the file as written, 3 smooth-curvature parameters per flexure) and
# discrete16, the paper's reference model: every flexure split into 16 rigid segments with
# torsional springs EI/(L/16) at the segment midpoints.
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   sc3 pad         (-0.030788, 0.072447) m, 130.393 deg
#   discrete16 pad  (-0.030820, 0.072428) m, 130.437 deg
#   difference      37 um = 0.038 % of the finger's length, 0.043 deg: the paper's claim
#                   (within 0.1 % and 0.1 deg). Independent reference: the same finger built
#                   through the Python API (sc_casadi.validation.paper.finger); with 64
#                   segments its pad lies
#                   within 2.3 um (0.0024 %) of sc3, i.e. the discrete model converges to
#                   the smooth curvature answer, not the other way round.
#   stiffness at pad: the compliance of the pad matches finite differences of the
#                   equilibrium under a small extra pad force.
#   sweep: tendon and pad force grow together from 0 to full (20 load factors); its last
#                   case is the equilibrium above.
#   stress (E c |kappa| at the outer fibre c): proximal 18.86 MPa at s = 6.46 mm, distal
#                   40.28 MPa at s = 5.93 mm, safety factors 3.18 and 1.49 against the
#                   allowable_stress 6.0e7 Pa. The proximal flexure is given by EI, so its c
#                   is that of a 0.01 m wide strip of E = 2.0e9 Pa with that EI: half of
#                   (12 EI / (E w))^(1/3), 4.217e-4 m. The discrete16 model's equivalent
#                   stress (its spring moments over EI) agrees to 0.002 (relative).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md). finger_pad(N, pad_force) is the pad of the same
# finger built through the Python API (sc_casadi.validation.paper.finger) with N rotational
# links per flexure, or SC-3 for N = None.
#   let sc3 = variants[name=sc3].analyses[0].points.pad
#   let d16 = variants[name=discrete16].analyses[0].points.pad
#   check: sc3.x = -0.030788
#   check: sc3.y = 0.072447
#   check: sc3.angle_deg = 130.393
#   check: d16.x = -0.030820
#   check: d16.y = 0.072428
#   check: d16.angle_deg = 130.437
#   check: 0.012 + 0.045 + 0.010 + 0.030 = 0.097 ~ 1e-15
#   check: 1e6 * hypot(sc3.x - d16.x, sc3.y - d16.y) = 37
#   check: 100 * hypot(sc3.x - d16.x, sc3.y - d16.y) / 0.097 = 0.038
#   check: abs(sc3.angle_deg - d16.angle_deg) = 0.043
#   let f3 = variants[name=sc3].analyses[0].flexures
#   check: f3.proximal.max_stress / 1e6 = 18.86
#   check: f3.distal.max_stress / 1e6 = 40.28
#   check: 1e3 * f3.proximal.at_s = 6.46
#   check: 1e3 * f3.distal.at_s = 5.93
#   check: f3.proximal.safety_factor = 3.18
#   check: f3.distal.safety_factor = 1.49
#   check: (12 * 1.0e-3 / (2.0e9 * 0.01)) ** (1 / 3) / 2 = 4.217e-4
#   check: abs(variants[name=discrete16].analyses[0].flexures.distal.max_stress / f3.distal.max_stress - 1) < 0.002
#   let api = finger_pad(None, True)
#   let api16 = finger_pad(16, True)
#   let api64 = finger_pad(64, True)
#   check: hypot(api.x - sc3.x, api.y - sc3.y) < 1e-9
#   check: hypot(api16.x - d16.x, api16.y - d16.y) < 1e-9
#   check: 1e6 * hypot(api64.x - sc3.x, api64.y - sc3.y) = 2.3
#   check: 100 * hypot(api64.x - sc3.x, api64.y - sc3.y) / 0.097 = 0.0024
#   check: len(variants[name=sc3].analyses[2].cases) = 20 ~ 0
#   check: variants[name=sc3].analyses[2].load_factors[-1] = 1 ~ 0
#   let last = variants[name=sc3].analyses[2].cases[-1].points.pad
#   check: hypot(last.x - sc3.x, last.y - sc3.y) < 1e-9
name: two-link-finger
description: "tendon-driven two-link finger, 10 N tendon + 0.5 N pad force (paper III.C case iv)"
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}
  chain:
    - flexure: {name: proximal, length: 0.012, EI: 1.0e-3, E: 2.0e9, c: 4.217e-4,
                allowable_stress: 6.0e7, n: 3}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, E: 2.0e9, width: 0.01, thickness: 0.00085,
                allowable_stress: 6.0e7, n: 3}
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
  - force:   {at: pad, value: [0.5, 0.0]}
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
