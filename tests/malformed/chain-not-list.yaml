name: finger
model:
  chain: {flexure: {length: 1.0, EI: 1.0}}
