name: blade
model:
  space: spatial
  chain:
    - flexure: {name: blade, length: 1.0, EI_y: 40.0, EI_z: 1.0, GJ: 1.5, n: 2}
  points:
    tip: {frame: blade}
loads:
  - force: {at: tip, value: [0.0, 0.1, 0.0]}
analyses:
  - design:
      variables:
        loads[0].force.value[1]: {min: 0.0, max: 1.0}
      targets:
        - {quantity: points.tip.rotation[1][0], value: 0.1}
