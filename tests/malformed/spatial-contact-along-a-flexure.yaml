name: blade
model:
  space: spatial
  chain:
    - flexure: {name: blade, length: 1.0, EI_y: 40.0, EI_z: 1.0, GJ: 1.5, n: 2}
  points:
    tip: {frame: blade}
  contacts:
    - {name: floor, flexure: blade, plane: {through: [0, 0, -0.1], normal: [0, 0, 1]}}
loads:
  - force: {at: tip, value: [0.0, 0.0, -0.1]}
