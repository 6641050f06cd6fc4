# A design whose variable is misspelled: refused before anything runs (the equilibrium
# before it is not solved either), at the variable's key path, with the nearest spellings.
name: thinnest-strip
model:
  chain:
    - flexure: {name: beam, length: 0.04, E: 2.0e+11, width: 0.01, thickness: 0.001, n: 8}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 2.0]}
analyses:
  - equilibrium: {}
  - design:
      variables:
        model.chain[0].flexure.thicknes: {min: 5.0e-05, max: 0.002}
      targets:
        - {quantity: flexures.beam.max_stress, max: 4.0e+08}
      minimize: model.chain[0].flexure.thickness
