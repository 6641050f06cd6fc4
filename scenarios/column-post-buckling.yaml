# Columns held by closures, followed through buckling and past it (`buckling` with `path`):
# a flexure clamped at the base, its tip on a guide along its axis (a `guide` closure: it
# slides, its angle held: clamped-clamped), or behind a free pin with its tip on a roller
# (`slider`: pinned-pinned), under an axial tip force of unit magnitude. A point at mid-span
# splits the strip (two stretches of n = 8 terms each).
#
# Nondimensional units: L = 1, EI = 1; the load factor is P L^2 / EI.
#
# Expected (tests/test_shipped_scenarios.py checks these against the exact elastica,
# sc_casadi/reference/columns.py, elliptic integrals):
#   clamped: the path bifurcates at 4 pi^2 = 39.478 (to 1e-9); past it the stable
#            post-buckled branch, at load factor 59.25 (1.5 x critical) the middle deflected
#            0.39436 and the ends 0.36293 apart, the exact elastica's;
#   pinned:  at pi^2 = 9.8696; at 14.8125 (1.5 x critical) the end slope 1.7232 rad, the
#            middle deflected 0.39436 as the clamped column's at four times the load (the
#            clamped column's first mode is four pinned quarters).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let clamped = variants[name=clamped].analyses[0]
#   let pinned = variants[name=pinned].analyses[0]
#   check: clamped.path.critical_points[0].load_factor / (4 * pi ** 2) = 1 ~ 1e-9
#   check: clamped.path.critical_points[0].load_factor = 39.478
#   check: pinned.path.critical_points[0].load_factor / pi ** 2 = 1 ~ 1e-9
#   check: pi ** 2 = 9.8696
#   check: clamped.path.post_buckled_load_factors[2] / (4 * pi ** 2) = 1.5
#   check: pinned.path.post_buckled_load_factors[2] / pi ** 2 = 1.5
#   check: clamped.path.post_buckled_load_factors[2] = 59.25
#   check: abs(clamped.path.post_buckled_cases[2].points.mid.y) = 0.39436
#   check: clamped.path.post_buckled_cases[2].points.tip.x = 0.36293
#   check: pinned.path.post_buckled_load_factors[2] = 14.8125
#   check: abs(pinned.path.post_buckled_cases[2].q.hinge[0]) = 1.7232
#   check: abs(pinned.path.post_buckled_cases[2].points.mid.y) = 0.39436
name: column-post-buckling
description: "clamped-clamped and pinned-pinned columns by closures, past buckling"
units: {length: "L", force: "EI/L^2"}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 8}
  points:
    tip:  {frame: beam}
    mid:  {frame: beam, s: 0.5}
    axis: {frame: base, at: [1.0, 0.0]}
  closures:
    - {name: end, between: [tip, axis], kind: guide}
loads:
  - force: {at: tip, value: [-1.0, 0.0]}
analyses:
  - buckling: {count: 2, path: {max_factor: 79.0, num: 9}}
variants:
  - {name: clamped}
  - name: pinned
    set:
      model.chain: [{pin: {name: hinge}}, {flexure: {name: beam, length: 1.0, EI: 1.0, n: 8}}]
      model.closures[0].kind: slider
      analyses[0].buckling.path.max_factor: 19.75
