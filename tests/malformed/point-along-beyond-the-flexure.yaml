# A point along a flexure (s) beyond the flexure's length.
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {mid: {frame: beam, s: 1.5}, tip: {frame: beam}}
loads: [{force: {at: mid, value: [0.0, 1.0e-3]}}]
