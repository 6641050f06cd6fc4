name: bad
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
    - link: {name: arm, length: 0.5}
  points:
    tip: {frame: arm}
    anchor: {frame: base, at: [1.5, 0.0]}
loads:
  - gravity: {g: [0.0, -9.81]}
