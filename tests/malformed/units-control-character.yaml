name: beam
units: {length: "m\e[31m", force: N}
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 0.1]}
