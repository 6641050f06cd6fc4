# Issue 15: a load factor beyond 1e100 ended as "load factor nan" at run time.
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [-1.0, 0.0]}}]
analyses:
  - sweep: {load_factor: {from: -1.0e308, to: 1}}
