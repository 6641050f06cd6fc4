name: interface-example        # required; used in output file names
description: tendon-driven finger, 2 flexures       # optional
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}   # optional pose of the base frame, default origin along +x
  chain:                                    # serial chain, base to tip, one element per item
    - flexure: {name: proximal, length: 0.012, EI: 1.0e-3, n: 3}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, E: 2.0e9, width: 0.01, thickness: 0.00085, n: 3}
    - link:    {name: distal_link, length: 0.030}
  points:                                   # named points, each fixed in one frame
    pad:   {frame: distal, at: [0.015, 0.005]}
    tip:   {frame: distal_link, at: [0.0, 0.0]}
    t0:    {frame: base, at: [-0.005, 0.005]}      # tendon guides, base to distal link
    t1:    {frame: proximal, at: [0.0, 0.005]}
    t2:    {frame: proximal, at: [0.045, 0.005]}
    t3:    {frame: distal, at: [0.0, 0.005]}
    t4:    {frame: distal, at: [0.022, 0.005]}
loads:
  - force:   {at: pad, value: [0.5, 0.0]}       # fixed direction in the base (world) frame
  - moment:  {frame: distal, value: 0.001}      # on the body that starts at that frame
  - tendon:  {tension: 10.0, route: [t0, t1, t2, t3, t4]}   # through named points, in order
analyses:
  - equilibrium: {}
  - stiffness: {at: pad}
  - buckling: {}
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 50}}
