# Issue 15: element and point names ending in a newline.
name: t
model:
  chain: [{flexure: {name: "beam\n", length: 1.0, EI: 1.0}}]
  points: {"tip\n": {frame: beam}}
