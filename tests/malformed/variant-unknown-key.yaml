name: finger
model:
  chain:
    - flexure: {name: proximal, length: 0.012, EI: 1.0e-3}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, EI: 1.0e-3}
  points:
    pad: {frame: distal, at: [0.005, 0.002]}
    t0:  {frame: base, at: [-0.005, 0.005]}
    t1:  {frame: proximal, at: [0.0, 0.005]}
loads:
  - force: {at: pad, value: [0.1, 0.0]}
  - tendon: {tension: 2.0, route: [t0, t1]}
analyses:
  - equilibrium: {}
variants:
  - name: sc2
    sett:
      model.chain[0].flexure.n: 2
