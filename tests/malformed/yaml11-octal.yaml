# Issue 15: YAML 1.1 reads 010 as 8 (octal) without a word.
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0, n: 010}}]
