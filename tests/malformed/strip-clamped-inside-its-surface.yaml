name: strip
model:
  chain:
    - flexure: {name: strip, length: 0.1, EI: 1.0, n: 4}
  points:
    tip: {frame: strip}
  contacts:
    - name: mandrel
      flexure: strip
      circle: {center: [0.05, -0.01], radius: 0.08}
loads:
  - force: {at: tip, value: [0.0, -0.4]}
