# Buckling of constrained flexures (the paper's "constrained flexure" future work), as
# closed loops: a flexure clamped at the base with its tip on a roller along its axis
# (clamped-pinned: a slider closure) or held at zero angle (clamped-guided: an angle
# closure), under an axial tip force of unit magnitude.
#
# Nondimensional units: L = 1, EI = 1; the critical load factor is P_cr L^2 / EI.
#
# Expected (tests/test_shipped_scenarios.py checks these):
#   pinned-n3, pinned-n6:  2.0457 pi^2 (= 4.4934^2 = 20.1907, 4.4934 the first root of
#                          tan x = x): n = 3 is 3.6 % above it, n = 6 1.0e-5;
#   guided-n3, guided-n6:  pi^2 (9.8696): n = 3 is 1.3 % above it, n = 6 3.4e-9.
#   Each also checks the buckling mode and that the roots agree with the eigenvalue route.
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let root = 4.493409457909064
#   check: tan(root) - root = 0 ~ 1e-12
#   check: root = 4.4934
#   check: root ** 2 = 20.1907
#   check: root ** 2 / pi ** 2 = 2.0457
#   check: pi ** 2 = 9.8696
#   check: 100 * (variants[name=pinned-n3].analyses[0].critical_load_factor / root ** 2 - 1) = 3.6
#   check: variants[name=pinned-n6].analyses[0].critical_load_factor / root ** 2 - 1 = 1.0e-5
#   check: 100 * (variants[name=guided-n3].analyses[0].critical_load_factor / pi ** 2 - 1) = 1.3
#   check: variants[name=guided-n6].analyses[0].critical_load_factor / pi ** 2 - 1 = 3.4e-9
name: constrained-buckling
description: "clamped-pinned and clamped-guided flexures: critical loads as n grows"
units: {length: "L", force: "EI/L^2"}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
  points:
    tip:  {frame: beam}
    axis: {frame: base, at: [1.0, 0.0]}
  closures:
    - {name: end, between: [tip, axis], kind: slider}
loads:
  - force: {at: tip, value: [-1.0, 0.0]}
analyses:
  - buckling: {count: 2}
variants:
  - {name: pinned-n3}
  - name: pinned-n6
    set:
      model.chain[0].flexure.n: 6
  - name: guided-n3
    set:
      model.closures[0].kind: angle
  - name: guided-n6
    set:
      model.closures[0].kind: angle
      model.chain[0].flexure.n: 6
