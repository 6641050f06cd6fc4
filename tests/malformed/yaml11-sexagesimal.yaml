# Issue 15: YAML 1.1 reads 1:30 as 90 (base 60) without a word.
name: t
model:
  chain: [{flexure: {name: beam, length: 1:30, EI: 1.0}}]
