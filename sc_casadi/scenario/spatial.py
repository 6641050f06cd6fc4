"""The spatial scenario format (``model: {space: spatial}``): its schema fragments and build.

A spatial file has the top-level keys of a planar one; its ``model`` and ``loads`` take the
spatial elements, points, base and loads below (every key typed, documented and validated
as the planar ones are: :data:`SPATIAL_SCENARIO_SCHEMA` is :data:`SCENARIO_SCHEMA` with
``model`` and ``loads`` replaced). :func:`is_spatial` picks the schema from ``model.space``;
:func:`~sc_casadi.scenario.build.build_scenario` builds both spaces by one construction, each
item from its fragment here (``SPACES["spatial"]`` there).

Examples
--------
>>> from sc_casadi.scenario import parse_scenario
>>> sc = parse_scenario('''
... name: blade
... model:
...   space: spatial
...   chain: [{flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01,
...                      thickness: 0.0005, n: {twist: 3, y: 3, z: 4}}}]
...   points: {tip: {frame: blade}}
... loads: [{force: {at: tip, value: [0.0, 1.0, 0.0]}}]
... ''')
>>> sc.chain.space, sc.chain.elements[0].n
('spatial', (3, 3, 4))
"""

import copy

from ..analysis.defaults import DEFAULT_TOLERANCE, MAX_AUTO_TERMS, SPATIAL_STATIONS, STRESS_SAMPLES
from ..model.spatial import DEFAULT_STEPS, FIELDS, MAX_TERMS, STEPS_PER_TERM, SpatialFlexure
from ..model.spatial_constraints import SPATIAL_CLOSURE_KINDS
from .schema import (
    AUTO_TOLERANCE_RULE,
    BASE,
    BRANCH,
    CIRCLE,
    CLOSURE,
    HALF_PLANE,
    LINK,
    MAX_SPAN,
    MODEL,
    ONE_GRAVITY,
    PIN,
    POINT,
    SCENARIO_SCHEMA,
    SPAN_RULE,
    SPRING,
    TENDON,
    TOLERANCE_WITHOUT_AUTO,
    angle_schema,
    angles_schema,
    core_default,
    tolerance_schema,
)
from .schema import name_schema as _name
from .schema import number_schema as _number
from .schema import object_schema as _object
from .schema import one_of_kinds as _one_of_kinds
from .schema import positive_schema as _positive

__all__ = ["SPATIAL_SCENARIO_SCHEMA", "SPATIAL_MODEL", "SPATIAL_FLEXURE", "SPATIAL_LINK",
           "SPATIAL_PIN", "SPATIAL_POINT", "SPATIAL_BASE", "SPATIAL_LOAD", "SPACES",
           "SPATIAL_BRANCH", "SPATIAL_SPRING", "SPATIAL_CLOSURE", "SPATIAL_CONTACT",
           "SPATIAL_ELEMENT", "SPATIAL_PLANE", "SPATIAL_SPHERE", "is_spatial",
           "SPATIAL_DOC_TABLES"]

SPACES = ("planar", "spatial")
_N = core_default(SpatialFlexure, "n")[0]


def is_spatial(data):
    """Whether a scenario's data is spatial (``model.space: spatial``)."""
    model = data.get("model") if isinstance(data, dict) else None
    return isinstance(model, dict) and model.get("space") == "spatial"


def _xyz(description, **kw):
    return {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3,
            "description": description, **kw}


_element_name = (
    "Names the frame at the element's far end and, for flexures and pins, its generalized "
    "coordinates. Letters, digits, '_' and '-'; unique; 'base' is reserved. Default: the kind "
    "and the chain index, e.g. 'flexure_0'.")

_TERMS = {"type": "integer", "minimum": 0, "maximum": MAX_TERMS}

SPATIAL_FLEXURE = _object(
    "A spatial flexure: an inextensible strip (Kirchhoff rod) clamped in the previous frame, "
    "its centre line along local x, the section's axes local y and z. Three curvature fields "
    "(twist about x, bending about y, bending about z), each a Legendre series. Give the "
    "stiffness as EI_y, EI_z and GJ, or as a rectangle: E, G or nu, thickness (along local y) "
    "and width (along local z), EI_z = E width thickness^3 / 12 (the compliant bending, in "
    "the local x-y plane), EI_y = E thickness width^3 / 12, GJ = G J with the rectangle's "
    "exact Saint-Venant torsion constant J = a^3 b / 3 [1 - 192 a / (pi^5 b) sum_odd "
    "tanh(k pi b / 2a) / k^5] (a the short side, b the long side).",
    {
        "name": _name(_element_name),
        "length": _positive("Length L of the strip [length, m]. Required; > 0."),
        "EI_y": _positive("Bending stiffness about local y (bending in the local x-z plane) "
                          "[force*length^2, N m^2]; > 0. With EI_z and GJ."),
        "EI_z": _positive("Bending stiffness about local z (bending in the local x-y plane, "
                          "the planar model's EI) [force*length^2, N m^2]; > 0."),
        "GJ": _positive("Torsional stiffness [force*length^2, N m^2]; > 0."),
        "E": _positive("Young's modulus [force/length^2, Pa]; > 0. With width, thickness and "
                       "G or nu."),
        "G": _positive("Shear modulus [force/length^2, Pa]; > 0. Or give nu."),
        "nu": {"type": "number", "exclusiveMinimum": -1, "maximum": 0.5,
               "description": "Poisson's ratio, G = E / (2 (1 + nu)); -1 < nu <= 0.5. Or "
                              "give G."},
        "width": _positive("Section width, along local z [length, m]; > 0."),
        "thickness": _positive("Section thickness, along local y [length, m]; > 0."),
        "allowable_stress": _positive(
            "The equivalent stress the material may carry [force/length^2, Pa]; > 0: results "
            "report the safety factor and flag a flexure above it. Needs a rectangle."),
        "n": {
            "type": ["integer", "object", "string"], "minimum": 1, "maximum": MAX_TERMS,
            "if": {"type": "string"}, "then": {"enum": ["auto"], "x-enum-hint": (
                f"or a whole number of terms per field, 1 to {MAX_TERMS}, or per field "
                f"{{twist: 2, y: 4, z: 4}}")},
            "properties": {f: dict(_TERMS, description=f"Terms of the {f} field, 0 to "
                                   f"{MAX_TERMS} (0: that field stays at its rest value).")
                           for f in FIELDS},
            "additionalProperties": False, "minProperties": 1,
            # per field: at least one field with a term (all 0 would leave the strip rigid)
            "anyOf": [{"required": [f], "properties": {f: {"minimum": 1}}} for f in FIELDS],
            "x-oneOf-message": "give at least one field a term: every field at 0 leaves "
                               "the strip rigid (e.g. n: {twist: 2, y: 4, z: 4}, or a link)",
            "default": _N,
            "description": (f"Legendre terms per curvature field: one count for all three, "
                            f"or per field {{twist: 2, y: 4, z: 4}} (a field not given has "
                            f"0 terms). 1 to {MAX_TERMS}. Default {_N} each. Or 'auto': "
                            f"start at {_N} each and add two terms to every field at a time "
                            f"until the truncation estimate (the flexure's tip in its base "
                            f"frame and every point) meets the flexure's tolerance, never "
                            f"beyond {MAX_AUTO_TERMS} terms, and raises the flexure's Magnus "
                            f"steps where the estimate stops falling with n (the pose "
                            f"integration's floor); where that is not enough the "
                            f"accuracy entry says so. A flexure split at points along it "
                            f"has these terms per stretch."),
        },
        "tolerance": tolerance_schema(
            f"With n: auto, the accuracy to reach [dimensionless]: the estimated error of the "
            f"flexure's tip position as a fraction of its length and of its tip angle in "
            f"rad, and of every point's as a fraction of the mechanism's length, each with "
            f"the estimate's factor 2 as a margin. Default {DEFAULT_TOLERANCE:g}. "
            + AUTO_TOLERANCE_RULE + TOLERANCE_WITHOUT_AUTO, default=DEFAULT_TOLERANCE),
        "rest_curvature": _xyz("Constant rest twist and curvatures [k_twist, k_y, k_z] "
                               "[1/length, 1/m]: a pre-twisted or pre-curved strip. Default "
                               "[0, 0, 0].", default=[0, 0, 0]),
        "mass_per_length": {"type": "number", "minimum": 0, "default": 0,
                            "description": "Mass per unit length [mass/length, kg/m]; >= 0. "
                                           "Default 0. Used by gravity only (self weight, "
                                           "distributed along the strip)."},
        "steps": {"type": "integer", "minimum": 1, "maximum": 1000,
                  "description": f"Magnus steps of the pose's product integral, 1 to 1000. "
                                 f"Default: those the flexure's n needs, {DEFAULT_STEPS} up "
                                 f"to n = 5 (error about 1e-10 of the length for a tip "
                                 f"turned 1.5 rad, falling as steps^-6) and "
                                 f"{STEPS_PER_TERM} per term beyond three of its largest "
                                 f"field above (so the pose is as accurate as the series at "
                                 f"every n). A number given is kept (n: auto and the "
                                 f"truncation estimate still raise it to what their n "
                                 f"needs)."},
    },
    required=["length"],
    oneOf=[
        {"required": ["EI_y", "EI_z", "GJ"],
         "not": {"anyOf": [{"required": [k]} for k in ("E", "G", "nu", "width", "thickness")]}},
        {"required": ["E", "width", "thickness"],
         "oneOf": [{"required": ["G"], "not": {"required": ["nu"]}},
                   {"required": ["nu"], "not": {"required": ["G"]}}],
         "not": {"anyOf": [{"required": [k]} for k in ("EI_y", "EI_z", "GJ")]}},
    ],
    **{"x-oneOf-message": "give the stiffness either as EI_y, EI_z and GJ, or as E with "
                          "width, thickness and one of G or nu (not both ways)",
       # A planar flexure's keys in a spatial one: what to write instead (messages.py).
       "x-other-space": {
           "EI": "give EI_z (the planar EI, bending in the local x-y plane) with EI_y and "
                 "GJ, or the rectangle: E, width, thickness and G or nu",
           "c": "a spatial flexure's stress comes from its rectangle (E, width, thickness "
                "and G or nu): give those instead of EI_y, EI_z and GJ",
           "model": "a spatial flexure is always a smooth-curvature one; remove it",
           "segments": "a spatial flexure is always a smooth-curvature one (n terms per "
                       "field); remove it",
           "quadrature_nodes": "a spatial flexure's pose is integrated in Magnus steps: "
                               "give steps instead, or remove it"}},
)

SPATIAL_LINK = _object(
    "A rigid link: length along local x, or standard Denavit-Hartenberg parameters "
    "Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha). Give length or dh.",
    {
        "name": _name(_element_name),
        "length": _positive("Length along the link's x axis [length, m]; > 0."),
        "dh": _object("Denavit-Hartenberg parameters of the link's end frame; each omitted "
                      "one 0, at least one given.", {
            "d": _number("Offset along the previous z [length, m]. Default 0.", default=0),
            "theta_deg": angle_schema("Turn about the previous z [degrees]. Default 0.", default=0),
            "a": _number("Length along the new x [length, m]. Default 0.", default=0),
            "alpha_deg": angle_schema("Twist about the new x [degrees]. Default 0.", default=0),
        }, minProperties=1, **{"x-empty-message": (
            "an empty dh places the end frame on the link's start (all four parameters 0: "
            "no link at all), most likely a slip: give at least one of d, theta_deg, a and "
            "alpha_deg (the others default to 0), e.g. dh: {a: 0.1} for a link of length "
            "0.1 along x, or remove the link")}),
        "mass": LINK["properties"]["mass"],
        "com": _xyz("Centre of mass [x, y, z] in the link's proximal frame [length, m]. "
                    "Default the middle of the offset. Needs mass."),
    },
    oneOf=[{"required": ["length"], "not": {"required": ["dh"]}},
           {"required": ["dh"], "not": {"required": ["length"]}}],
    **{"x-oneOf-message": "give the link either a length or dh parameters (one of them)",
       "x-other-space": {"angle_deg": "a spatial link's end frame is placed by its dh "
                                      "parameters: write dh: {a: the length, theta_deg: "
                                      "the turn about z before it} or turn the next "
                                      "link's dh theta_deg"}},
)
SPATIAL_LINK["dependentSchemas"] = LINK["dependentSchemas"]
SPATIAL_LINK["x-dependent-message"] = LINK["x-dependent-message"]

SPATIAL_PIN = _object(
    "A revolute joint about an axis of its frame; one coordinate, its angle [rad]; an "
    "optional torsional spring U = stiffness (angle - rest_angle)^2 / 2.",
    {
        "name": _name(_element_name),
        "axis": _xyz("Rotation axis [ax, ay, az] in the pin's frame (normalised; not zero). "
                     "Default [0, 0, 1].", default=[0, 0, 1]),
        "stiffness": PIN["properties"]["stiffness"],
        "rest_angle_deg": angle_schema("Angle at which the spring is relaxed [degrees]. Default 0.",
                                  default=0),
    },
)

SPATIAL_ELEMENT = _one_of_kinds(
    "One chain element, base to tip: flexure, link or pin.",
    {"flexure": SPATIAL_FLEXURE, "link": SPATIAL_LINK, "pin": SPATIAL_PIN}, "element")


def _planar(fragment, description=None, **properties):
    """The planar format's ``fragment`` with its keys ``properties`` replaced or added (the
    spatial ones), and its ``description``: a key that means the same in both spaces is
    written once, in scenario/schema.py."""
    return _object(fragment["description"] if description is None else description,
                   {**fragment["properties"], **properties}, fragment.get("required", ()))


SPATIAL_POINT = _planar(
    POINT, "A named point fixed at local coordinates of one frame (or of a flexure's section).",
    at=_xyz("Local coordinates [x, y, z] in that frame [length, m]. Default [0, 0, 0].",
            default=[0, 0, 0]),
)

SPATIAL_BASE = _object(
    "Pose of the base frame in the world. Default: the origin, axes along the world's. Its "
    f"origin is at most {MAX_SPAN:g} times the shortest flexure's length from the world's "
    "(see model).",
    {
        **{k: BASE["properties"][k] for k in ("x", "y")},
        "z": _number("Base origin z [length, m]. Default 0.", default=0),
        "rpy_deg": angles_schema("Roll, pitch, yaw [degrees] about the fixed world x, then "
                                 "y, then z: R = Rz(yaw) Ry(pitch) Rx(roll). Default "
                                 "[0, 0, 0].", 3, default=[0, 0, 0]),
    },
    **{"x-other-space": {"angle_deg": "write the turn about z as the yaw, rpy_deg: [0, 0, "
                                      "angle]"}},
)

_SPATIAL_CHAIN = {"type": "array", "minItems": 1, "items": SPATIAL_ELEMENT,
                  "description": "The elements, base to tip. Required; at least one."}

SPATIAL_BRANCH = _planar(
    BRANCH, "A further spatial chain mounted on a frame of the mechanism (a second blade of a "
    "stage, a finger on a palm), making the mechanism a tree.",
    base=dict(SPATIAL_BASE, description=BRANCH["properties"]["base"]["description"]),
    chain=dict(_SPATIAL_CHAIN, description=BRANCH["properties"]["chain"]["description"]),
)

# The planar spring's keys and meaning; only the description says 3-D.
SPATIAL_SPRING = dict(
    SPRING,
    description="A linear spring between two points in 3-D, U = stiffness * (distance - "
                "rest_length)^2 / 2; part of the elastic energy (not scaled by the load "
                "factor). A torsional spring is a pin's stiffness.",
)

SPATIAL_CLOSURE = _planar(
    CLOSURE,
    "A loop closure between two points, an equality constraint of the energy minimum: "
    "'ball' (the points coincide; the bodies turn freely), 'pin' (coincide, and the bodies "
    "turn relative to each other only about axis) or 'weld' (coincide, and keep their "
    "relative orientation). The orientation kept is the one the two frames have in the "
    "unloaded mechanism. Its reaction (world force and moment on the first point) is "
    "reported.",
    kind=dict(CLOSURE["properties"]["kind"], enum=list(SPATIAL_CLOSURE_KINDS),
              description="ball, pin or weld. Default pin."),
    axis=_xyz("For pin: the joint's axis [ax, ay, az] in world axes of the unloaded "
              "mechanism (normalised; not zero). Default [0, 0, 1].", default=[0, 0, 1]),
)
del SPATIAL_CLOSURE["properties"]["angle_deg"]  # the kept orientation is the unloaded one
# A pin's axis only: given to a ball or weld it would be read by nothing (schema.py's
# "x-dependent-message" words the error, messages.py).
SPATIAL_CLOSURE["dependentSchemas"] = {"axis": {"properties": {"kind": {"enum": ["pin"]}}}}
SPATIAL_CLOSURE["x-dependent-message"] = {
    "axis": "axis is the joint axis of a pin closure; a ball or a weld has none (a ball turns "
            "freely, a weld not at all): remove axis, or write kind: pin"}
SPATIAL_CLOSURE["x-other-space"] = {
    "angle_deg": "a spatial weld keeps the orientation the two frames have in the unloaded "
                 "mechanism; remove it"}

SPATIAL_PLANE = _planar(
    HALF_PLANE, "A rigid half-space (a wall, a floor, a stop): the point stays on the side "
    "the normal points to.",
    through=_xyz("A point [x, y, z] of the plane in the surface's frame [length, m]. "
                 "Required."),
    normal=_xyz("Direction [nx, ny, nz] from the solid to the free side (need not be unit "
                "length, not zero). Required."),
)

SPATIAL_SPHERE = _planar(
    CIRCLE, "A rigid ball (a round object): the point stays outside it.",
    center=_xyz("Centre [x, y, z] in the surface's frame [length, m]. Required."),
)

SPATIAL_CONTACT = _object(
    "Unilateral frictionless contact of a point with a rigid plane or sphere (exactly one): "
    "an inequality constraint of the energy minimum; its normal force, gap and whether it "
    "is active are reported under reactions.",
    {
        "name": _name("Names the contact in results (reactions). Default 'contact_<index>'."),
        "point": {"type": "string", "description": "The point that touches. Required."},
        "plane": SPATIAL_PLANE,
        "sphere": SPATIAL_SPHERE,
    },
    required=["point"],
    oneOf=[{"required": ["plane"], "not": {"required": ["sphere"]}},
           {"required": ["sphere"], "not": {"required": ["plane"]}}],
    **{"x-oneOf-message": "give the surface as exactly one of plane or sphere",
       # The planar format's contact keys in a spatial one: what to write instead.
       "x-other-space": {
           "circle": "a spatial model's round body is a sphere: write sphere: {center: "
                     "[x, y, z], radius: r}",
           "half_plane": "a spatial model's flat stop is a plane: write plane: {through: "
                         "[x, y, z], normal: [nx, ny, nz]}",
           "polygon": "a spatial contact's surface is a plane or a sphere: bound a body with "
                      "corners by planes, one contact each",
           "flexure": "a contact along a whole flexure is the planar format's; a spatial "
                      "contact is a point's: name points along the strip (frame: FLEXURE, "
                      "s: ...) and give each its own contact with point: NAME",
           "stations": "a spatial contact is a point's and has no stations; remove it"}},
)

SPATIAL_MODEL = _object(
    "A spatial mechanism (space: spatial): a serial chain of spatial elements from a fixed "
    "base and named points, every frame a pose in SE(3); optionally branches (a tree), "
    "springs, closures (closed loops) and point contacts. " + SPAN_RULE,
    {
        "space": {"type": "string", "enum": ["spatial"],
                  "description": "'spatial' (this format). Required for a spatial model."},
        "base": SPATIAL_BASE,
        "chain": _SPATIAL_CHAIN,
        **{key: dict(MODEL["properties"][key], items=items, **more) for key, items, more in (
            ("branches", SPATIAL_BRANCH, {"description": (
                "Further chains mounted on frames (the second blade of a stage, a hinge's "
                "crossing blade). Default none.")}),
            ("springs", SPATIAL_SPRING, {}),
            ("closures", SPATIAL_CLOSURE, {"description": (
                "Loop-closure constraints between points (ball, pin, weld). Default none.")}),
            ("contacts", SPATIAL_CONTACT, {"description": (
                "Contacts of points with rigid planes or spheres. Default none.")}))},
        "points": dict(MODEL["properties"]["points"], additionalProperties=SPATIAL_POINT),
    },
    required=["space", "chain"],
)

SPATIAL_FORCE = _object(
    "A force of fixed direction in world axes at a named point (potential -F . p).",
    {"at": {"type": "string", "description": "The point it acts on. Required."},
     "value": _xyz("[fx, fy, fz] in world axes [force, N]. Required.")},
    required=["at", "value"],
)

SPATIAL_MOMENT = _object(
    "A conservative moment on the body after a frame (or at a point): magnitude |M| about "
    "the fixed world axis M / |M|, potential -|M| phi with phi the angle the body has turned "
    "about that axis (unwound: whole turns count), measured by a body direction b: the "
    "body's own rest axis least aligned with M, made normal to it (the body's, not the "
    "world's: a mechanism turned as a whole with its loads has the turned answer). It is "
    "the fixed world moment exactly while b stays normal to the axis, so whenever the body "
    "turns about that axis (a planar mechanism, a strip rolled into circles); otherwise its "
    "component about the axis is |M| and it gains a part normal to it (see "
    "sc_casadi.model.spatial_loads). A moment of fixed world direction has no potential in "
    "3-D.",
    {"frame": {"type": "string", "description": "A frame (element name) or a point. "
                                                "Required."},
     "value": _xyz("[mx, my, mz] in world axes [force*length, N m]. Required.")},
    required=["frame", "value"],
)

SPATIAL_TENDON = _planar(
    TENDON, "A tendon of constant tension straight between consecutive route points in 3-D "
    "(potential tension * routed length).")

SPATIAL_GRAVITY = _object(
    "Uniform gravity on the links' masses and the flexures' self weight (their "
    "mass_per_length, distributed along the strip). " + ONE_GRAVITY,
    {"g": _xyz("[gx, gy, gz] [length/time^2, m/s^2]. Required.")},
    required=["g"],
)

SPATIAL_LOAD = _one_of_kinds(
    "One load: force, moment, tendon or gravity; all scale with the load factor.",
    {"force": SPATIAL_FORCE, "moment": SPATIAL_MOMENT, "tendon": SPATIAL_TENDON,
     "gravity": SPATIAL_GRAVITY}, "load")

SPATIAL_SCENARIO_SCHEMA = copy.deepcopy(SCENARIO_SCHEMA)
SPATIAL_SCENARIO_SCHEMA["$id"] = "https://sc-casadi.invalid/schema/scenario-spatial.json"
SPATIAL_SCENARIO_SCHEMA["properties"]["model"] = SPATIAL_MODEL
SPATIAL_SCENARIO_SCHEMA["properties"]["loads"]["items"] = SPATIAL_LOAD
# A design of a spatial file names the spatial model's numbers and quantities.
_DESIGN = SPATIAL_SCENARIO_SCHEMA["properties"]["analyses"]["items"]["properties"]["design"]
_DESIGN["properties"]["variables"]["description"] = (
    "The variables, by their key paths in this scenario, each with its bounds: a flexure's "
    "model.chain[I].flexure.length, .EI_y, .EI_z, .GJ (given as such), or .thickness or "
    ".width (given by its section: they set EI_y, EI_z and GJ), .mass_per_length (also in "
    "model.branches[J].chain[I]); a link's .length, or .dh.d, .dh.theta_deg, .dh.a, "
    ".dh.alpha_deg, and .mass, .com[0|1|2]; a pin's .stiffness, .rest_angle_deg; "
    "model.springs[I].stiffness, .rest_length; model.base.x|y|z, .rpy_deg[0|1|2] (and "
    "model.branches[J].base's); a point's model.points.NAME.at[0|1|2] and .s; load values "
    "loads[I].force.value[0|1|2], loads[I].moment.value[0|1|2], loads[I].tendon.tension, "
    "loads[I].gravity.g[0|1|2]")
_DESIGN["properties"]["targets"]["items"]["properties"]["quantity"]["description"] = (
    "What the target is on: a key path of an equilibrium entry of the results "
    "(points.NAME.x|y|z, frames.NAME.x|y|z, energy, elastic_energy), a pose's rotation: "
    "points.NAME.rotation[I][J] (an entry of its rotation matrix R), .quaternion[K] (w, x, "
    "y, z with w >= 0: a rotation below 180 degrees; at 180 degrees the first nonzero of "
    "x, y, z positive) and .angle_x_deg|angle_y_deg|"
    "angle_z_deg (its angle about a world axis a, atan2(R_cb - R_bc, R_bb + R_cc) with b, c "
    "the other two in cyclic order: exact for a rotation about that axis); how far it has "
    "turned from its rest pose R0 (every joint at rest): .rotation_angle_deg (the angle of "
    "D = R0^T R, in [0, 180]) and .body_angle_x_deg|body_angle_y_deg|body_angle_z_deg (its "
    "angle about its own axis a, 2 atan2(D_cb - D_bc, 1 + tr D): exact for a turn about a "
    "after or before one about an axis normal to it, a blade bent sideways and twisted), "
    "and the same relative to another point or frame M, "
    ".relative_to.M.rotation_angle_deg ... (D = Q0^T Q, Q = R_M^T R); the same of "
    "frames.NAME; flexures.FLEXURE.max_stress (a max only: the equivalent stress "
    "sqrt(sigma^2 + 3 tau^2) of the results, of a flexure with a section, on every stretch "
    f"of one split at points along it, held at {STRESS_SAMPLES} sections and exchanged "
    f"ones, checked at the results' {SPATIAL_STATIONS} stations), stiffness.POINT.A and "
    "compliance.POINT.A with A one of x, y, z, rx, ry, rz (the diagonal of the 6 x 6 "
    "Cartesian stiffness and compliance at a point or frame; compliance.POINT.A_B off it, "
    "e.g. x_rz), or a variable's key path. Required.")


#: The key tables of the spatial format in docs/scenario-format.md (rendered as the planar
#: ones are, by :mod:`sc_casadi.scenario.docs`).
SPATIAL_DOC_TABLES = {
    "spatial-model": SPATIAL_MODEL,
    "spatial-flexure": SPATIAL_FLEXURE,
    "spatial-link": SPATIAL_LINK,
    "spatial-pin": SPATIAL_PIN,
    "spatial-points": SPATIAL_POINT,
    "spatial-base": SPATIAL_BASE,
    "spatial-branch": SPATIAL_BRANCH,
    "spatial-spring": SPATIAL_SPRING,
    "spatial-closure": SPATIAL_CLOSURE,
    "spatial-contact": SPATIAL_CONTACT,
    "spatial-plane": SPATIAL_PLANE,
    "spatial-sphere": SPATIAL_SPHERE,
    "spatial-force": SPATIAL_FORCE,
    "spatial-moment": SPATIAL_MOMENT,
    "spatial-tendon": SPATIAL_TENDON,
    "spatial-gravity": SPATIAL_GRAVITY,
    "spatial-design": _DESIGN,
}
