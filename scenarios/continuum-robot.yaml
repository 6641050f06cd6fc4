# A tendon-driven continuum robot: one elastic backbone (a round rod 0.2 m long, EI = 2.945e-3
# N m^2), eight spacer disks 0.025 m apart, and three tendons 0.005 m from the axis, 120
# degrees apart, each anchored at the base and tied to the last disk. The backbone is eight spatial
# flexures (twist and both bendings), a disk at each one's end; every tendon runs straight
# from disk to disk.
#
# Units: m, N.
#
# Expected (tests/test_shipped_scenarios.py checks these against the references):
#   equilibrium with tendon a pulled at 3 N, tendon b at 1.5 N and c slack: the tendons'
#             moments add as vectors, so the backbone bends in the plane
#             30 degrees about the axis from tendon a, close to the circular arc of curvature
#             |sum T r| / EI of tendons routed continuously parallel to the backbone (the
#             classic constant-curvature result). Between disks each tendon runs straight, so
#             its lever arm shrinks by the sag of the backbone under the chord: the tip falls
#             0.036 of the length short of that arc, and the gap shrinks about as the square
#             of the disk spacing (tests/test_shipped_scenarios.py, eight against twelve
#             disks). The truncation estimate is off here (it would solve the robot again with
#             twice the coordinates).
#   stiffness at the tip of the unloaded robot: six by six (x, y, z, rx, ry, rz).
#
# Checked (tests/test_scenario_claims.py runs this file and holds each line to the digits it
# quotes; the syntax is in docs/claims.md):
#   let L = 0.2
#   let tip = analyses[0].points.tip
#   let T = hypot(3.0 - 1.5 * 0.5, 1.5 * sin(radians(120)))
#   let arc = continuum_arc(T, 0.005, 2.945e-3, 0.2, 30)
#   check: hypot(hypot(tip.x - arc.x, tip.y - arc.y), tip.z - arc.z) / L = 0.036
#   check: degrees(atan2(tip.z, tip.y)) = 30.00
#   check: len(analyses[1].cartesian_stiffness) = 6
name: continuum-robot
description: tendon-driven continuum robot, one backbone and three tendons at an offset
accuracy: {estimate: false}
model:
  space: spatial
  chain:
    - flexure: {name: s0, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s1, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s2, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s3, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s4, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s5, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s6, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
    - flexure: {name: s7, length: 0.025, EI_y: 2.945e-3, EI_z: 2.945e-3, GJ: 2.214e-3, n: {twist: 1, y: 2, z: 2}, steps: 2}
  points:
    tip: {frame: s7}
    a0: {frame: base, at: [0.0, 0.005, 0.0]}
    a1: {frame: s0, at: [0.0, 0.005, 0.0]}
    a2: {frame: s1, at: [0.0, 0.005, 0.0]}
    a3: {frame: s2, at: [0.0, 0.005, 0.0]}
    a4: {frame: s3, at: [0.0, 0.005, 0.0]}
    a5: {frame: s4, at: [0.0, 0.005, 0.0]}
    a6: {frame: s5, at: [0.0, 0.005, 0.0]}
    a7: {frame: s6, at: [0.0, 0.005, 0.0]}
    a8: {frame: s7, at: [0.0, 0.005, 0.0]}
    b0: {frame: base, at: [0.0, -0.0025, 0.004330127]}
    b1: {frame: s0, at: [0.0, -0.0025, 0.004330127]}
    b2: {frame: s1, at: [0.0, -0.0025, 0.004330127]}
    b3: {frame: s2, at: [0.0, -0.0025, 0.004330127]}
    b4: {frame: s3, at: [0.0, -0.0025, 0.004330127]}
    b5: {frame: s4, at: [0.0, -0.0025, 0.004330127]}
    b6: {frame: s5, at: [0.0, -0.0025, 0.004330127]}
    b7: {frame: s6, at: [0.0, -0.0025, 0.004330127]}
    b8: {frame: s7, at: [0.0, -0.0025, 0.004330127]}
    c0: {frame: base, at: [0.0, -0.0025, -0.004330127]}
    c1: {frame: s0, at: [0.0, -0.0025, -0.004330127]}
    c2: {frame: s1, at: [0.0, -0.0025, -0.004330127]}
    c3: {frame: s2, at: [0.0, -0.0025, -0.004330127]}
    c4: {frame: s3, at: [0.0, -0.0025, -0.004330127]}
    c5: {frame: s4, at: [0.0, -0.0025, -0.004330127]}
    c6: {frame: s5, at: [0.0, -0.0025, -0.004330127]}
    c7: {frame: s6, at: [0.0, -0.0025, -0.004330127]}
    c8: {frame: s7, at: [0.0, -0.0025, -0.004330127]}
loads:
  - tendon: {tension: 3.0, route: [a0, a1, a2, a3, a4, a5, a6, a7, a8]}
  - tendon: {tension: 1.5, route: [b0, b1, b2, b3, b4, b5, b6, b7, b8]}
  - tendon: {tension: 0.0, route: [c0, c1, c2, c3, c4, c5, c6, c7, c8]}
analyses:
  - equilibrium: {}
  - stiffness: {at: tip, load_factor: 0.0}
