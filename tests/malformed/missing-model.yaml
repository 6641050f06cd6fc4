name: finger
analyses:
  - equilibrium: {}
