# A point with s (an arc length) on a link, which has none.
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}, {link: {name: arm, length: 1.0}}]
  points: {mid: {frame: arm, s: 0.5}}
