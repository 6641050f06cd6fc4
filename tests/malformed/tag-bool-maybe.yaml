# Issue 15: an explicit !!bool on a word that is no boolean (was exit 3).
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: !!bool "maybe"}}]
