# Buckling of a clamped-free cantilever under an axial tip compression (Odhner & Dollar,
# "The smooth curvature flexure model", section IV.B, eqs. 29-33): how the critical load of
# the smooth curvature model converges to Euler's as parameters are added. (In {...} flow
# style a key path with [ ] must be quoted; in block style, as in the other files, not.)
#
# Units: nondimensional, L = 1, EI = 1, so the unit compression's critical load factor is
# the buckling load P_cr L^2/EI. About the straight state K(0) = A - P B (model-notes 3), and
# buckling is the smallest P with det K = 0.
#
# Expected (tests/test_shipped_scenarios.py checks these against the closed forms):
#   n1  3                  (one parameter: K = 1 - P/3, exactly)
#   n2  2.4860             (paper: 2.4860, +0.75 % over Euler)
#   n3  2.4677             (paper: 2.4677, +0.014 %)
#   n4  2.467404           (+1.4e-6)
#   n5..n8                 Euler's pi^2/4 = 2.4674011 within 1e-8 relative
# The next critical factors approach the higher Euler modes (2k-1)^2 pi^2/4: 22.2066 ...
# (n8: 22.2066 within 1e-6).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let euler = pi ** 2 / 4
#   check: euler = 2.4674011
#   check: variants[name=n1].analyses[0].critical_load_factor = 3 ~ 1e-12
#   check: variants[name=n2].analyses[0].critical_load_factor = 2.4860
#   check: 100 * (variants[name=n2].analyses[0].critical_load_factor / euler - 1) = 0.75
#   check: variants[name=n3].analyses[0].critical_load_factor = 2.4677
#   check: 100 * (variants[name=n3].analyses[0].critical_load_factor / euler - 1) = 0.014
#   check: variants[name=n4].analyses[0].critical_load_factor = 2.467404
#   check: variants[name=n4].analyses[0].critical_load_factor / euler - 1 = 1.4e-6
#   check: abs(variants[name=n5].analyses[0].critical_load_factor / euler - 1) < 1e-8
#   check: abs(variants[name=n6].analyses[0].critical_load_factor / euler - 1) < 1e-8
#   check: abs(variants[name=n7].analyses[0].critical_load_factor / euler - 1) < 1e-8
#   check: abs(variants[name=n8].analyses[0].critical_load_factor / euler - 1) < 1e-8
#   check: 9 * euler = 22.2066
#   check: variants[name=n8].analyses[0].load_factors[1] = 22.2066
#   check: abs(variants[name=n8].analyses[0].load_factors[1] / (9 * euler) - 1) < 1e-6
name: paper-buckling-study
description: "clamped-free cantilever under axial compression: critical load vs number of smooth-curvature parameters"
units: {length: L, force: EI/L^2}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [-1.0, 0.0]}      # a unit compression along the strip's axis
analyses:
  - buckling: {count: 3}
variants:
  - {name: n1, set: {"model.chain[0].flexure.n": 1}}
  - {name: n2, set: {"model.chain[0].flexure.n": 2}}
  - {name: n3, description: the file as written}
  - {name: n4, set: {"model.chain[0].flexure.n": 4}}
  - {name: n5, set: {"model.chain[0].flexure.n": 5}}
  - {name: n6, set: {"model.chain[0].flexure.n": 6}}
  - {name: n7, set: {"model.chain[0].flexure.n": 7}}
  - {name: n8, set: {"model.chain[0].flexure.n": 8}}
