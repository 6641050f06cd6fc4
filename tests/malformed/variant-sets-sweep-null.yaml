# Issue 15: a variant that sets the sweep's options to null (was exit 3).
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
analyses:
  - sweep: {load_factor: {from: 0, to: 1}}
variants:
  - name: v
    set:
      analyses[0].sweep: null
