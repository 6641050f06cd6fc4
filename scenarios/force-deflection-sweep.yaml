# Force-deflection curve of a spring-steel strip (a leaf spring) loaded by a transverse tip
# force from zero to a large deflection, P L^2/EI = 5 (the tip turns by 70 deg), in 40
# load factors. It shows the smooth curvature model (n = 3, the default) leaving linear
# beam theory behind; the paper's cantilever studies are section III.B.
#
# Units: SI (m, N; E in Pa). L = 50 mm, width 10 mm, thickness 0.3 mm, E = 200 GPa:
# I = w t^3/12 = 2.25e-14 m^4, EI = 4.5e-3 N m^2, full load P = 9 N (P L^2/EI = 5).
#
# Expected (tests/test_shipped_scenarios.py checks these against independent references):
#   first loaded case, P = 9/39 N = 0.2308 N: tip deflection 2.1328 mm; linear beam theory
#       P L^3/(3 EI) = 2.1368 mm (the exact elastica is already 0.19 % below it; SC-3 agrees
#       with the elastica to 1e-9 there).
#   last case, P = 9 N: tip (30.6150, 35.6811) mm, 69.648 deg; the exact elastica
#       (sc_casadi.elastica.solve_elastica) gives (30.6186, 35.6896) mm, 69.635 deg: SC-3 is
#       1.8e-4 L (9 um) off at this large load (n: 4 brings it to 1.6e-5 L, n: 6 to 1.4e-7 L).
name: force-deflection-sweep
description: "spring-steel strip 50 x 10 x 0.3 mm, transverse tip force 0 to 9 N (P L^2/EI = 5)"
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.0003}
  points:
    tip: {frame: strip}
loads:
  - force: {at: tip, value: [0.0, 9.0]}
analyses:
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 40}, point: tip}
