# The malformed-scenario corpus: each file, the exit status `sc-casadi validate` and
# `sc-casadi run` must give, a fragment of the message on stderr, and the key path and
# line it must name (path '' / line null: the problem is the file as a whole).
# tests/test_cli.py runs every entry. A fragment pins down that the message says what
# is wrong and what is expected; 'missing: true' means the file must not exist.

alias-bomb.yaml:
  exit: 2
  fragment: more than 200000 values
  path: f
  line: 6
analysis-empty-item.yaml:
  exit: 2
  fragment: empty analysis item
  path: analyses[0]
  line: 15
analysis-unknown-kind.yaml:
  exit: 2
  fragment: unknown analysis kind 'modal'
  path: analyses[0].modal
  line: 15
base-key-typo.yaml:
  exit: 2
  fragment: did you mean 'angle_deg'?
  path: model.base.angle
  line: 3
broken-yaml-bracket.yaml:
  exit: 2
  fragment: invalid YAML
  path: ''
  line: 6
broken-yaml-indent.yaml:
  exit: 2
  fragment: invalid YAML
  path: ''
  line: 8
buckling-negative-max-factor.yaml:
  exit: 2
  fragment: must be greater than 0
  path: analyses[0].buckling.max_factor
  line: 15
chain-empty.yaml:
  exit: 2
  fragment: needs at least 1 item
  path: model.chain
  line: 3
chain-not-list.yaml:
  exit: 2
  fragment: expected a list
  path: model.chain
  line: 3
comments-only.yaml:
  exit: 2
  fragment: the file is empty
  path: ''
  line: null
custom-tag.yaml:
  exit: 2
  fragment: the YAML tag !include is not allowed
  path: analyses[0].equilibrium
  line: 15
design-variable-typo.yaml:
  exit: 2
  fragment: "the nearest variables: model.chain[0].flexure.thickness"
  path: analyses[1].design.variables.model.chain[0].flexure.thicknes
  line: 15
duplicate-key.yaml:
  exit: 2
  fragment: appears twice (first on line 9)
  path: model.points.t0
  line: 11
element-name-base.yaml:
  exit: 2
  fragment: '''base'' is reserved'
  path: model.chain[1].link.name
  line: 5
element-name-duplicate.yaml:
  exit: 2
  fragment: already used by model.chain[0]
  path: model.chain[2].flexure.name
  line: 6
element-name-with-dot.yaml:
  exit: 2
  fragment: the name 'proximal.link' is not allowed
  path: model.chain[1].link.name
  line: 5
element-not-mapping.yaml:
  exit: 2
  fragment: expected a mapping
  path: model.chain[1]
  line: 5
element-two-kinds.yaml:
  exit: 2
  fragment: one element per list item
  path: model.chain[1]
  line: 5
element-unknown-kind.yaml:
  exit: 2
  fragment: unknown element kind 'beam'
  path: model.chain[1].beam
  line: 5
empty.yaml:
  exit: 2
  fragment: the file is empty
  path: ''
  line: null
equilibrium-load-steps-zero.yaml:
  exit: 2
  fragment: must be from 1 to 2000
  path: analyses[0].equilibrium.load_steps
  line: 15
equilibrium-unknown-option.yaml:
  exit: 2
  fragment: did you mean 'load_steps'?
  path: analyses[0].equilibrium.load_step
  line: 15
flexure-E-without-thickness.yaml:
  exit: 2
  fragment: either as EI, or as E with width and thickness
  path: model.chain[2].flexure
  line: 6
flexure-EI-and-E.yaml:
  exit: 2
  fragment: either as EI, or as E with width and thickness
  path: model.chain[2].flexure
  line: 6
flexure-huge-int.yaml:
  exit: 2
  fragment: too large
  path: model.chain[2].flexure.length
  line: 6
flexure-key-typo.yaml:
  exit: 2
  fragment: unknown key 'Ei'; did you mean 'EI'?
  path: model.chain[0].flexure.Ei
  line: 4
flexure-length-string.yaml:
  exit: 2
  fragment: expected a number
  path: model.chain[2].flexure.length
  line: 6
flexure-n-fraction.yaml:
  exit: 2
  fragment: expected a whole number
  path: model.chain[0].flexure.n
  line: 4
flexure-n-too-large.yaml:
  exit: 2
  fragment: must be from 1 to 40
  path: model.chain[0].flexure.n
  line: 4
flexure-nan-length.yaml:
  exit: 2
  fragment: must be a finite number, got .nan
  path: model.chain[2].flexure.length
  line: 6
flexure-negative-length.yaml:
  exit: 2
  fragment: must be greater than 0
  path: model.chain[2].flexure.length
  line: 6
flexure-negative-width.yaml:
  exit: 2
  fragment: must be greater than 0
  path: model.chain[2].flexure.width
  line: 6
flexure-quadrature-nodes.yaml:
  exit: 2
  fragment: must be from 2 to 2000
  path: model.chain[0].flexure.quadrature_nodes
  line: 4
flexure-segments-zero.yaml:
  exit: 2
  fragment: must be from 1 to 512
  path: model.chain[0].flexure.segments
  line: 4
flexure-unknown-model.yaml:
  exit: 2
  fragment: did you mean 'smooth_curvature'?
  path: model.chain[0].flexure.model
  line: 4
flexure-zero-EI.yaml:
  exit: 2
  fragment: must be greater than 0
  path: model.chain[0].flexure.EI
  line: 4
force-infinite.yaml:
  exit: 2
  fragment: must be a finite number, got .inf
  path: loads[0].force.value[0]
  line: 12
force-unknown-point.yaml:
  exit: 2
  fragment: no point named 'pda'; did you mean 'pad'?
  path: loads[0].force.at
  line: 12
initial-on-link.yaml:
  exit: 2
  fragment: is a link, which has no coordinates
  path: analyses[0].equilibrium.initial.proximal_link
  line: 15
initial-unknown-joint.yaml:
  exit: 2
  fragment: no joint named 'proxmal'
  path: analyses[0].equilibrium.initial.proxmal
  line: 15
initial-wrong-size.yaml:
  exit: 2
  fragment: has 2 values; flexure 'proximal' (smooth_curvature, n=3) has 3 coordinates
  path: analyses[0].equilibrium.initial.proximal
  line: 15
load-unknown-kind.yaml:
  exit: 2
  fragment: unknown load kind 'torque'
  path: loads[0].torque
  line: 12
missing-model.yaml:
  exit: 2
  fragment: missing required key 'model'
  path: ''
  line: 1
missing-name.yaml:
  exit: 2
  fragment: missing required key 'name'
  path: ''
  line: 1
moment-unknown-frame.yaml:
  exit: 2
  fragment: no frame named 'middle'
  path: loads[1].moment.frame
  line: 13
multiple-documents.yaml:
  exit: 2
  fragment: holds one YAML document
  path: ''
  line: 16
name-date.yaml:
  exit: 2
  fragment: as a date; quote it
  path: name
  line: 1
name-dotdot.yaml:
  exit: 2
  fragment: the scenario name 'a..b' is not allowed
  path: name
  line: 1
name-path-escape.yaml:
  exit: 2
  fragment: the scenario name '../../etc/finger' is not allowed
  path: name
  line: 1
name-space.yaml:
  exit: 2
  fragment: the scenario name 'my finger' is not allowed
  path: name
  line: 1
not-utf8.yaml:
  exit: 2
  fragment: not UTF-8
  path: ''
  line: 2
pin-negative-stiffness.yaml:
  exit: 2
  fragment: must be at least 0
  path: model.chain[2].pin.stiffness
  line: 6
point-missing-frame.yaml:
  exit: 2
  fragment: missing required key 'frame'
  path: model.points.pad
  line: 8
point-name-boolean.yaml:
  exit: 2
  fragment: read by YAML as bool, not text; quote it
  path: model.points
  line: 11
point-three-coordinates.yaml:
  exit: 2
  fragment: needs exactly 2 items
  path: model.points.pad.at
  line: 8
point-unknown-frame.yaml:
  exit: 2
  fragment: no frame named 'distl'; did you mean 'distal'?
  path: model.points.pad.frame
  line: 8
python-tag.yaml:
  exit: 2
  fragment: '!!python/object/apply:os.system is not allowed'
  path: name
  line: 1
stiffness-unknown-at.yaml:
  exit: 2
  fragment: no point or frame named 'tip'
  path: analyses[0].stiffness.at
  line: 15
sweep-missing-to.yaml:
  exit: 2
  fragment: missing required key 'to'
  path: analyses[0].sweep.load_factor
  line: 15
sweep-num-zero.yaml:
  exit: 2
  fragment: must be from 1 to 10000
  path: analyses[0].sweep.load_factor.num
  line: 15
sweep-unknown-point.yaml:
  exit: 2
  fragment: no point or frame named 'tip'
  path: analyses[0].sweep.point
  line: 15
tendon-negative-tension.yaml:
  exit: 2
  fragment: must be at least 0
  path: loads[1].tendon.tension
  line: 13
tendon-one-point.yaml:
  exit: 2
  fragment: needs at least 2 items
  path: loads[1].tendon.route
  line: 13
tendon-repeated-point.yaml:
  exit: 2
  fragment: twice in a row
  path: loads[1].tendon.route[2]
  line: 13
tendon-unknown-point.yaml:
  exit: 2
  fragment: no point named 't2'
  path: loads[1].tendon.route[1]
  line: 13
top-level-list.yaml:
  exit: 2
  fragment: the top level is a list
  path: ''
  line: 1
top-level-scalar.yaml:
  exit: 2
  fragment: the top level is a single value
  path: ''
  line: 1
unknown-top-key.yaml:
  exit: 2
  fragment: unknown key 'anlyses'; did you mean 'analyses'?
  path: anlyses
  line: 14
variant-bad-value.yaml:
  exit: 2
  fragment: must be from 1 to 40
  path: variants[1].set.model.chain[2].flexure.n
  line: 20
variant-duplicate-name.yaml:
  exit: 2
  fragment: the variant name 'sc3' is already used by variants[0]
  path: variants[1].name
  line: 18
variant-flow-key-unquoted.yaml:
  exit: 2
  fragment: "a key or a value that contains [ ] must be quoted"
  path: ''
  line: 18
variant-initial-size.yaml:
  exit: 2
  fragment: "in variant 'sc2' (variants[1], line 18), whose set changes model.chain[0].flexure.n: has 3 values"
  path: analyses[0].equilibrium.initial.proximal
  line: 15
variant-kind-mismatch.yaml:
  exit: 2
  fragment: model.chain[1] is a link item, not a flexure
  path: variants[0].set.model.chain[1].flexure.n
  line: 19
variant-missing-item.yaml:
  exit: 2
  fragment: model.chain has 3 items, so there is no model.chain[7]
  path: variants[1].set.model.chain[7].flexure.n
  line: 20
variant-missing-name.yaml:
  exit: 2
  fragment: missing required key 'name'
  path: variants[0]
  line: 17
variant-not-a-path.yaml:
  exit: 2
  fragment: "'model/chain/0/flexure/n' is not a key path"
  path: variants[0].set.model/chain/0/flexure/n
  line: 19
variant-sets-name.yaml:
  exit: 2
  fragment: a variant cannot change the scenario's name
  path: variants[0].set.name
  line: 19
variant-unknown-key-path.yaml:
  exit: 2
  fragment: has no key 'nn' and does not allow it; did you mean 'n'?
  path: variants[1].set.model.chain[0].flexure.nn
  line: 20
variant-unknown-key.yaml:
  exit: 2
  fragment: unknown key 'sett'; did you mean 'set'?
  path: variants[0].sett
  line: 18
does-not-exist.yaml:
  exit: 2
  fragment: no such file
  path: ''
  line: null
  missing: true
closure-unknown-point.yaml:
  exit: 2
  fragment: no point named 'tip2'; did you mean 'tip'?
  path: model.closures[0].between[1]
  line: 10
closure-unknown-kind.yaml:
  exit: 2
  fragment: must be one of pin, weld, slider, guide, angle, got 'hinge'
  path: model.closures[0].kind
  line: 10
contact-two-surfaces.yaml:
  exit: 2
  fragment: exactly one of circle, half_plane or polygon
  path: model.contacts[0]
  line: 10
contact-zero-normal.yaml:
  exit: 2
  fragment: half-plane 'normal' is zero
  path: model.contacts[0].half_plane
  line: 11
branch-unknown-mount.yaml:
  exit: 2
  fragment: no frame named 'palm'
  path: model.branches[0].mount
  line: 11
branch-duplicate-name.yaml:
  exit: 2
  fragment: the name 'beam' is already used by model.chain[0]
  path: model.branches[0].chain[0].flexure.name
  line: 12
spring-negative-stiffness.yaml:
  exit: 2
  fragment: must be at least 0
  path: model.springs[0].stiffness
  line: 10
constraint-name-clash.yaml:
  exit: 2
  fragment: the name 's' is used by another spring, closure or contact
  path: model.closures[0]
  line: 12
gravity-no-mass.yaml:
  exit: 2
  fragment: gravity acts on no mass
  path: loads[0].gravity
  line: 10
tag-float-empty.yaml:
  exit: 2
  fragment: "'' is not a valid float for the tag !!float"
  path: model.chain[0].flexure.length
  line: 4
tag-int-text.yaml:
  exit: 2
  fragment: "'abc' is not a valid int for the tag !!int"
  path: model.chain[0].flexure.length
  line: 4
tag-bool-maybe.yaml:
  exit: 2
  fragment: "'maybe' is not a valid bool for the tag !!bool; remove the tag, or write true or false"
  path: model.chain[0].flexure.EI
  line: 4
int-too-many-digits.yaml:
  exit: 2
  fragment: the number has 5000 digits
  path: model.chain[0].flexure.length
  line: 4
raw-nul-byte.yaml:
  exit: 2
  fragment: U+0000 (NUL), a character YAML does not allow; remove it
  path: ''
  line: 5
raw-bel-byte.yaml:
  exit: 2
  fragment: U+0007 (BEL), a character YAML does not allow
  path: ''
  line: 2
lone-surrogate.yaml:
  exit: 2
  fragment: lone surrogate
  path: description
  line: 3
yaml11-sexagesimal.yaml:
  exit: 2
  fragment: YAML 1.1 reads '1:30' as the number 90 (base 60); quote it if it is text
  path: model.chain[0].flexure.length
  line: 4
yaml11-octal.yaml:
  exit: 2
  fragment: YAML 1.1 reads '010' as the number 8 (octal
  path: model.chain[0].flexure.n
  line: 4
contact-penetrated-at-rest.yaml:
  exit: 2
  fragment: "contact 'floor': point 'tip' is 0.1 inside the surface in the unloaded mechanism"
  path: model.contacts[0]
  line: 8
point-along-beyond-the-flexure.yaml:
  exit: 2
  fragment: "s = 1.5 is beyond the length 1.0 of flexure 'beam'; use 0 <= s <= L"
  path: model.points.mid.s
  line: 5
point-along-a-link.yaml:
  exit: 2
  fragment: "so its frame must be a flexure; 'arm' is a link"
  path: model.points.mid.s
  line: 5
sweep-no-options.yaml:
  exit: 2
  fragment: "got nothing (null); it needs its options (load_factor): write them after the colon"
  path: analyses[0].sweep
  line: 8
variant-sets-sweep-null.yaml:
  exit: 2
  fragment: "it needs its options (load_factor)"
  path: variants[0].set.analyses[0].sweep
  line: 10
name-ends-in-newline.yaml:
  exit: 2
  fragment: "the scenario name 't\\n' is not allowed"
  path: name
  line: 2
element-name-ends-in-newline.yaml:
  exit: 2
  fragment: "the name 'beam\\n' is not allowed"
  path: model.chain[0].flexure.name
  line: 4
buckling-max-factor-huge.yaml:
  exit: 2
  fragment: "must be greater than 0 and at most 1e+100 (beyond that the model's products overflow"
  path: analyses[0].buckling.max_factor
  line: 8
equilibrium-load-factor-huge.yaml:
  exit: 2
  fragment: must be from -1e+100 to 1e+100
  path: analyses[0].equilibrium.load_factor
  line: 8
sweep-from-huge.yaml:
  exit: 2
  fragment: must be from -1e+100 to 1e+100
  path: analyses[0].sweep.load_factor.from
  line: 8
strip-clamped-inside-its-surface.yaml:
  exit: 2
  fragment: "contact 'mandrel': the clamp of flexure 'strip' (its section at s = 0) is 0.0290098 inside the surface"
  path: model.contacts[0]
  line: 8
spatial-contact-along-a-flexure.yaml:
  exit: 2
  fragment: "a contact along a whole flexure is the planar format's; a spatial contact is a point's"
  path: model.contacts[0].flexure
  line: 9
spatial-design-quantity-unquoted.yaml:
  exit: 2
  fragment: "inside {...} a key or a value that contains [ ] must be quoted"
  path: ''
  line: 15
units-control-character.yaml:
  exit: 2
  fragment: "a unit label is the text of the summary's, the plots' and table.csv's headers"
  path: units.length
  line: 2
spatial-allowable-without-rectangle.yaml:
  exit: 2
  fragment: "an allowable stress needs the flexure's stress, and EI_y, EI_z and GJ give none"
  path: model.chain[0].flexure.allowable_stress
  line: 6
