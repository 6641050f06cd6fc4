# Issue 15: a contact already penetrated in the unloaded mechanism was pushed out on an
# arbitrary side with a spurious force; it is refused, naming the contact and the depth.
name: t
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
  contacts:
    - name: floor
      point: tip
      half_plane: {through: [0.0, 0.1], normal: [0.0, 1.0]}
