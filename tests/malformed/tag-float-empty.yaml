# Issue 15: an explicit tag on text it cannot read (was exit 3).
name: t
model:
  chain: [{flexure: {name: beam, length: !!float "", EI: 1.0}}]
