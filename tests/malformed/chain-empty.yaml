name: finger
model:
  chain: []
