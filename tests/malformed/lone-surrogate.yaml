# Issue 15: a lone surrogate passed validate, then lost every result when results.json was written.
name: t
description: "\ud800"
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
