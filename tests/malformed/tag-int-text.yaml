# Issue 15: an explicit !!int on text (was exit 3).
name: t
model:
  chain: [{flexure: {name: beam, length: !!int "abc", EI: 1.0}}]
