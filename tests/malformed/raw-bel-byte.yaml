# Issue 15: a raw BEL byte (was exit 3).
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
