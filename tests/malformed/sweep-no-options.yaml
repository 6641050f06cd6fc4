# Issue 15: "- sweep:" with no options (was exit 3, a KeyError).
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.001]}}]
analyses:
  - sweep:
