# Issue 15: a scenario name ending in a newline made a folder with a newline in its name.
name: "t\n"
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
