"""JSON Schemas (Draft 2020-12) of scenario files and of ``results.json``.

:data:`SCENARIO_SCHEMA` is the single definition of the scenario format: every key is
typed, unknown keys are refused (``additionalProperties: false``), and every key carries a
``description`` that states its meaning, unit and default (also given as ``default``). From
it come the validation (``jsonschema``, messages in :mod:`.messages`), the defaults that
construction uses (:func:`default`; where the core defines a default, :func:`core_default`
reads it from there), and every key table of ``docs/scenario-format.md``
(:data:`DOC_TABLES`, rewritten by ``python -m sc_casadi.scenario.docs --docs``; the tests
check that regenerating them changes nothing). Why JSON Schema dictionaries and not pydantic:
see "One definition of the format" in the docs.

:data:`RESULTS_SCHEMA` documents ``results.json``. Result entries may gain keys in later
versions, so they allow additional properties; the documented ones are required.

Units: the toolbox is unit-agnostic, any consistent set works. The descriptions name the
quantity (``[length]``, ``[force]``, ...) and the SI unit it is in when the scenario's
``units`` are the defaults (m, N).

Export either schema with ``sc-casadi schema scenario`` or ``sc-casadi schema results``.
"""

import copy
import dataclasses
import inspect
import json
import re
from pathlib import Path

from ..analysis.defaults import (
    DEFAULT_TOLERANCE,
    MAX_AUTO_TERMS,
    PATH_NUM,
    PERTURBATION_AMPLITUDE,
    PERTURBATION_MODE,
)
from ..model.checks import MAGNITUDE
from ..model.constraints import CLOSURE_KINDS
from ..model.flexure import FLEXURE_MODELS, MAX_SEGMENTS, MAX_TERMS, Flexure
from ..model.links import Link, Pin
from ..solve.settings import FORMULATIONS, MAX_STEPS

__all__ = [
    "SCENARIO_SCHEMA",
    "has_check",
    "RESULTS_SCHEMA",
    "NAME_PATTERN",
    "SCENARIO_NAME_PATTERN",
    "KEY_PATH_PATTERN",
    "MAX_SWEEP_CASES",
    "MAX_VARIANTS",
    "MAX_PATH_POINTS",
    "core_default",
    "default",
    "iter_keys",
    "reference_table",
    "DOC_TABLES",
    "DOCS_PATH",
    "PATH_RESULT",
    "render_generated",
    "results_table",
    "generated_names",
]

DIALECT = "https://json-schema.org/draft/2020-12/schema"

#: Element, point and joint names: letters, digits, ``_`` and ``-`` (no dots, no spaces,
#: so that key paths like ``model.points.pad.frame`` stay unambiguous).
NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9_-]{0,63}$"
#: The scenario name becomes a folder ``results/<name>/``: no path separators, no ``..``.
SCENARIO_NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9._-]{0,99}$"
#: A key path of ``variants[].set``, written as error messages write them:
#: ``model.chain[2].flexure.n``, ``analyses[0].equilibrium.initial.beam``.
KEY_PATH_PATTERN = (r"^[A-Za-z0-9_][A-Za-z0-9_-]*(\[[0-9]+\])*"
                    r"(\.[A-Za-z0-9_][A-Za-z0-9_-]*(\[[0-9]+\])*)*$")
MAX_SWEEP_CASES = 10000
MAX_VARIANTS = 1000
# solver.method: 'auto' the batch path for many cases (BATCH_MIN_CASES or more: below that
# the single-solve Newton path answers each case in well under a millisecond, and the batch
# kernel's compilation, seconds on a machine's first run, would not pay), 'batch' the batch
# path wherever it applies, 'ipopt' IPOPT throughout.
SOLVE_METHODS = ("auto", "batch", "ipopt")
BATCH_MIN_CASES = 500
# The batch kernels are compiled to C from this many cases on (below it they run in CasADi's
# virtual machine: compiling a kernel takes seconds, a large model's a minute, once per
# machine; the VM answers a few thousand cases in less).
BATCH_COMPILE_MIN_CASES = 1000
MAX_PATH_POINTS = 10000
MAX_BUCKLING_COUNT = 100


def _plain(value):
    """A default as the file would write it: ``0`` rather than ``0.0``."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def core_default(owner, name):
    """The default of field or keyword ``name`` of a core dataclass or function.

    The schema takes the defaults the core already defines from there, so that a scenario
    and a Python call mean the same thing without the number being written twice.
    """
    if dataclasses.is_dataclass(owner):
        value = {f.name: f.default for f in dataclasses.fields(owner)}[name]
    else:
        value = inspect.signature(owner).parameters[name].default
    return _plain(value)


_FLEXURE_N = core_default(Flexure, "n")
_FLEXURE_SEGMENTS = core_default(Flexure, "segments")
_FLEXURE_MODEL = core_default(Flexure, "model")
_FLEXURE_MASS = core_default(Flexure, "mass_per_length")
_LINK_ANGLE = core_default(Link, "angle_deg")
_LINK_MASS = core_default(Link, "mass")
_PIN_STIFFNESS = core_default(Pin, "stiffness")
_PIN_REST = core_default(Pin, "rest_angle_deg")
# The analyses' defaults (their keyword defaults, from analysis/defaults.py).
_PERTURBATION_MODE = _plain(PERTURBATION_MODE)
_PERTURBATION_AMPLITUDE = _plain(PERTURBATION_AMPLITUDE)
_PATH_NUM = _plain(PATH_NUM)


def _number(description, **kw):
    return {"type": "number", "description": description, **kw}


def _positive(description, **kw):
    return {"type": "number", "exclusiveMinimum": 0, "description": description, **kw}


# Load factors multiply the load values, which the model bounds by MAGNITUDE: a factor beyond
# it overflows the model's products (a 'load factor nan' at run time), so it is refused here.
def _factor(description, **kw):
    return {"type": "number", "minimum": -MAGNITUDE, "maximum": MAGNITUDE,
            "description": description, **kw}


def _positive_factor(description, **kw):
    return {"type": "number", "exclusiveMinimum": 0, "maximum": MAGNITUDE,
            "description": description, **kw}


def _integer(description, lo, hi, **kw):
    return {"type": "integer", "minimum": lo, "maximum": hi, "description": description, **kw}


def _name(description, **kw):
    return {"type": "string", "pattern": NAME_PATTERN, "description": description, **kw}


def _xy(description):
    return {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": description,
    }


def _object(description, properties, required=(), **kw):
    out = {
        "type": "object",
        "description": description,
        "properties": properties,
        "additionalProperties": False,
    }
    if required:
        out["required"] = list(required)
    out.update(kw)
    return out


def _one_of_kinds(description, kinds, what, *, nullable_options=False):
    """An item that is a mapping with exactly one key, its kind (``{flexure: {...}}``)."""
    props = {}
    for kind, schema in kinds.items():
        if nullable_options and not schema.get("required"):  # nothing needed: null is {}
            schema = dict(schema, type=["object", "null"])
        props[kind] = schema
    return {
        "type": "object",
        "description": description,
        "properties": props,
        "additionalProperties": False,
        "minProperties": 1,
        "maxProperties": 1,
        "x-item-kind": what,
    }


# -- the mechanism ----------------------------------------------------------------------------

_element_name = (
    "Names the frame at the element's far end (a flexure's tip frame, a link's end frame, a "
    "pin's rotated frame) and, for flexures and pins, its generalized coordinates. Letters, "
    "digits, '_' and '-'; unique in the chain; 'base' is reserved. Default: the kind and the "
    "chain index, e.g. 'flexure_0' for model.chain[0]."
)

FLEXURE = _object(
    "A flexure joint: a planar Euler-Bernoulli strip clamped in the previous frame, straight "
    "along its x axis when unloaded. Give its bending stiffness either as EI or as E, width "
    "and thickness (rectangular section, I = width * thickness^3 / 12).",
    {
        "name": _name(_element_name),
        "length": _positive("Length L of the strip [length, m]. Required; > 0."),
        "EI": _positive(
            "Bending stiffness E*I [force*length^2, N m^2]; > 0. Give EI, or E with width "
            "and thickness, not both."
        ),
        "E": _positive("Young's modulus [force/length^2, Pa]; > 0. With width and thickness it "
                       "gives EI; with EI and c it gives the stress."),
        "width": _positive("Section width (out of plane) [length, m]; > 0. Needs E."),
        "thickness": _positive("Section thickness (in the bending plane) [length, m]; > 0. "
                               "Needs E. The outer fibre is at c = thickness / 2."),
        "c": _positive("Outer-fibre distance from the neutral axis [length, m]; > 0. With EI: "
                       "strain c kappa, and with E the stress E c kappa (a section given by "
                       "width and thickness has c = thickness / 2)."),
        "allowable_stress": _positive(
            "The stress the material may carry [force/length^2, Pa]; > 0. Results report the "
            "safety factor allowable / max_stress and flag a flexure above it (not an error). "
            "Needs a stress: E with width and thickness, or EI with E and c."),
        "n": {
            "type": ["integer", "string"], "minimum": 1, "maximum": MAX_TERMS,
            "if": {"type": "string"}, "then": {"enum": ["auto"]},
            "default": _FLEXURE_N,
            "description": (
                f"Number of smooth-curvature parameters (Legendre terms of the curvature), "
                f"dimensionless, 1 to {MAX_TERMS}; n = 1 is a constant-curvature arc; or "
                f"'auto': start at {_FLEXURE_N} and add two terms at a time, per flexure, "
                f"until the truncation estimate meets the flexure's tolerance (at most "
                f"{MAX_AUTO_TERMS}). Default {_FLEXURE_N}. Used by model smooth_curvature "
                f"only."),
        },
        "tolerance": _positive(
            f"With n: auto, the accuracy to reach [dimensionless]: the estimated error of the "
            f"flexure's tip position as a fraction of its length, and of its tip angle in "
            f"rad (and of every point, as a fraction of the mechanism's length). Default "
            f"{DEFAULT_TOLERANCE:g}.", default=DEFAULT_TOLERANCE),
        "model": {
            "type": "string",
            "enum": list(FLEXURE_MODELS),
            "default": _FLEXURE_MODEL,
            "description": (
                "Joint model: 'smooth_curvature' (Odhner & Dollar, n coordinates, default), "
                "'discrete' (segments rigid segments with torsional springs EI/(L/segments) "
                "at the segment midpoints) or 'prbm' (Howell's pseudo-rigid-body 1R model, "
                "one coordinate)."
            ),
        },
        "segments": _integer(
            f"Number of rigid segments of model discrete, 1 to {MAX_SEGMENTS}. Default "
            f"{_FLEXURE_SEGMENTS}. Used by model discrete only.",
            1, MAX_SEGMENTS, default=_FLEXURE_SEGMENTS,
        ),
        "mass_per_length": {"type": "number", "minimum": 0, "default": _FLEXURE_MASS,
                            "description": f"Mass per unit length [mass/length, kg/m]; >= 0. "
                                           f"Default {_FLEXURE_MASS}. Used by a gravity load "
                                           f"only (self weight, integrated along the "
                                           f"flexure)."},
        "quadrature_nodes": _integer(
            "Gauss-Legendre nodes of the smooth-curvature tip-position integrals, 2 to 2000. "
            "Default: chosen from n (accurate to machine precision for tip angles of several "
            "turns). Used by model smooth_curvature only.",
            2, 2000,
        ),
    },
    required=["length"],
    oneOf=[
        {"required": ["EI"], "dependentRequired": {"E": ["c"]},
         "not": {"anyOf": [{"required": [k]} for k in ("width", "thickness")]}},
        {"required": ["E", "width", "thickness"],
         "not": {"anyOf": [{"required": [k]} for k in ("EI", "c")]}},
    ],
    **{"x-oneOf-message": "give the bending stiffness either as EI, or as E with width and "
                          "thickness (not both); with EI, E and c together give the stress"},
)

LINK = _object(
    "A rigid link: a body of the given length along its local x axis, with an optional fixed "
    "turn at its end.",
    {
        "name": _name(_element_name),
        "length": _positive("Length along the link's x axis [length, m]. Required; > 0."),
        "angle_deg": _number(f"Fixed turn of the end frame relative to the link's axis "
                             f"[degrees], counter-clockwise positive. Default {_LINK_ANGLE}.",
                             default=_LINK_ANGLE),
        "mass": {"type": "number", "minimum": 0, "default": _LINK_MASS,
                 "description": f"Mass of the link [mass, kg]; >= 0. Default {_LINK_MASS}. "
                                f"Used by a gravity load only."},
        "com": _xy("Centre of mass [x, y] in the link's proximal frame [length, m]. Default "
                   "the link's middle [length / 2, 0]."),
    },
    required=["length"],
)

PIN = _object(
    "A revolute joint with one coordinate, its angle [rad], and an optional torsional spring "
    "U = stiffness * (angle - rest_angle)^2 / 2. Without a spring a pin is free: load it or "
    "the equilibrium is neutrally stable.",
    {
        "name": _name(_element_name),
        "stiffness": {
            "type": "number",
            "minimum": 0,
            "default": _PIN_STIFFNESS,
            "description": f"Torsional spring constant [force*length/rad, N m/rad]; >= 0. "
                           f"Default {_PIN_STIFFNESS} (free pin).",
        },
        "rest_angle_deg": _number(f"Angle at which the spring is relaxed, and the unloaded "
                                  f"configuration [degrees]. Default {_PIN_REST}.",
                                  default=_PIN_REST),
    },
)

ELEMENT = _one_of_kinds(
    "One chain element, base to tip: a mapping with exactly one key, the element kind "
    "(flexure, link or pin).",
    {"flexure": FLEXURE, "link": LINK, "pin": PIN},
    "element",
)

POINT = _object(
    "A named point fixed at local coordinates of one frame; it moves with that frame.",
    {
        "frame": {
            "type": "string",
            "description": "The frame the point is fixed in: 'base' or an element name. "
                           "Required.",
        },
        "at": dict(_xy("Local coordinates [x, y] in that frame [length, m]. Default "
                       "[0, 0] (the frame's origin)."), default=[0, 0]),
        "s": {"type": "number", "minimum": 0,
              "description": "Arc length along the flexure named by frame, from its base "
                             "[length, m], 0 <= s <= its length: the point sits on the strip "
                             "there, 'at' in the section frame (x along the tangent). Default: "
                             "none, the point is fixed in the frame at the element's end."},
    },
    required=["frame"],
)

BASE = _object(
    "Pose of the base frame in the world. Default: the origin, x axis along +x.",
    {
        "x": _number("Base origin x [length, m]. Default 0.", default=0),
        "y": _number("Base origin y [length, m]. Default 0.", default=0),
        "angle_deg": _number("Direction of the base x axis [degrees], counter-clockwise from "
                             "world +x. Default 0.", default=0),
    },
)

_CHAIN = {
    "type": "array",
    "minItems": 1,
    "items": ELEMENT,
    "description": "The elements, base to tip, one per item. Required; at least one.",
}

BRANCH = _object(
    "A further serial chain mounted on a frame of the mechanism (a finger on a palm), making "
    "the mechanism a tree.",
    {
        "name": _name("Names the branch and its base frame. Required; unique among frame "
                      "names."),
        "mount": {"type": "string", "default": "base",
                  "description": "The frame the branch starts from: 'base' or an element or "
                                 "branch name of a branch listed before it. Default 'base'."},
        "base": dict(BASE, description="Pose of the branch's base frame in the mount frame. "
                                       "Default: the mount frame itself."),
        "chain": dict(_CHAIN, description="The branch's elements, base to tip. Required; "
                                          "element names are unique across the mechanism."),
    },
    required=["name", "chain"],
)

_BETWEEN = {"type": "array", "items": {"type": "string"}, "minItems": 2, "maxItems": 2,
            "description": "The two point names it joins [a, b]. Required."}

SPRING = _object(
    "A linear spring between two points, U = stiffness * (distance - rest_length)^2 / 2; "
    "part of the elastic energy (not scaled by the load factor).",
    {
        "name": _name("Names the spring. Default 'spring_<index>'."),
        "between": _BETWEEN,
        "stiffness": {"type": "number", "minimum": 0,
                      "description": "Spring constant [force/length, N/m]; >= 0. Required."},
        "rest_length": {"type": "number", "minimum": 0,
                        "description": "Length at which it is relaxed [length, m]. Default: "
                                       "the points' distance in the unloaded mechanism."},
    },
    required=["between", "stiffness"],
)

CLOSURE = _object(
    "A loop closure between two points, an equality constraint of the energy minimum: 'pin' "
    "(the points coincide), 'weld' (coincide, and their frames keep the angle angle_deg), "
    "'slider' (a moves on the x axis of b's frame through b), 'guide' (slider with the angle "
    "kept) or 'angle' (the angle kept, positions free). Its reaction is reported.",
    {
        "name": _name("Names the closure in results (reactions). Default "
                      "'closure_<index>'."),
        "between": _BETWEEN,
        "kind": {"type": "string", "enum": list(CLOSURE_KINDS), "default": "pin",
                 "description": "pin, weld, slider, guide or angle. Default pin."},
        "angle_deg": _number("For weld, guide and angle: the kept angle of a's frame minus "
                             "b's [degrees]. Default 0.", default=0),
    },
    required=["between"],
)

_SURFACE_FRAME = {"type": "string", "default": "base",
                  "description": "The frame the surface is fixed in (its coordinates are "
                                 "local to it). Default 'base'."}

CIRCLE = _object(
    "A rigid disc (a round object): the point stays outside it.",
    {
        "center": _xy("Centre [x, y] in the surface's frame [length, m]. Required."),
        "radius": _positive("Radius [length, m]; > 0. Required."),
        "frame": _SURFACE_FRAME,
    },
    required=["center", "radius"],
)

HALF_PLANE = _object(
    "A rigid half-plane (a wall, a floor): the point stays on the side the normal points to.",
    {
        "through": _xy("A point [x, y] of its boundary line in the surface's frame [length, "
                       "m]. Required."),
        "normal": _xy("Direction [nx, ny] from the solid to the free side (need not be unit "
                      "length, not zero). Required."),
        "frame": _SURFACE_FRAME,
    },
    required=["through", "normal"],
)

CONTACT = _object(
    "Unilateral frictionless contact of a point with a rigid surface, an inequality "
    "constraint of the energy minimum; give exactly one of circle or half_plane. Its normal "
    "force (the multiplier), gap and whether it is active are reported.",
    {
        "name": _name("Names the contact in results (reactions). Default 'contact_<index>'."),
        "point": {"type": "string", "description": "The point that touches. Required."},
        "circle": CIRCLE,
        "half_plane": HALF_PLANE,
    },
    required=["point"],
    oneOf=[{"required": ["circle"], "not": {"required": ["half_plane"]}},
           {"required": ["half_plane"], "not": {"required": ["circle"]}}],
    **{"x-oneOf-message": "give the surface as exactly one of circle or half_plane"},
)

MODEL = _object(
    "The mechanism: a serial chain of elements from a fixed base and named points; "
    "optionally branches (a tree), springs, closures (closed loops) and contacts.",
    {
        "space": {"type": "string", "enum": ["planar", "spatial"], "default": "planar",
                  "description": "'planar' (this format, default) or 'spatial': every frame "
                                 "a pose in SE(3), with the spatial elements, points and "
                                 "loads of the spatial format."},
        "base": BASE,
        "chain": _CHAIN,
        "branches": {"type": "array", "items": BRANCH,
                     "description": "Further chains mounted on frames (a palm with "
                                    "fingers). Default none."},
        "springs": {"type": "array", "items": SPRING,
                    "description": "Linear springs between points. Default none."},
        "closures": {"type": "array", "items": CLOSURE,
                     "description": "Loop-closure constraints between points (parallel "
                                    "stages, four-bars, pinned or guided ends). Default none."},
        "contacts": {"type": "array", "items": CONTACT,
                     "description": "Contacts of points with rigid circles or half-planes (a "
                                    "grasped object, a floor). Default none."},
        "points": {
            "type": ["object", "null"],
            "description": "Named points, each fixed in one frame (name: {frame, at}). "
                           "Point names: letters, digits, '_' and '-'. Default: none (an "
                           "empty 'points:' is the same).",
            "propertyNames": {"pattern": NAME_PATTERN},
            "additionalProperties": POINT,
            "default": {},
        },
    },
    required=["chain"],
)

# -- loads ------------------------------------------------------------------------------------

FORCE = _object(
    "A force of fixed direction in the base (world) frame, applied at a named point.",
    {
        "at": {"type": "string", "description": "The point it acts on. Required."},
        "value": _xy("Force components [fx, fy] in the world frame [force, N]. Required."),
    },
    required=["at", "value"],
)

MOMENT = _object(
    "A pure moment on the body that starts at a frame (the body after that frame in the "
    "chain).",
    {
        "frame": {"type": "string", "description": "The frame whose body it acts on "
                                                   "(an element name), or a named point: "
                                                   "at a point along a flexure (one with "
                                                   "s) it acts on the strip there. "
                                                   "Required."},
        "value": _number("Moment [force*length, N m], counter-clockwise positive. Required."),
    },
    required=["frame", "value"],
)

TENDON = _object(
    "A tendon of constant tension running straight between consecutive route points; its "
    "potential is tension * routed length (it pulls the route points together).",
    {
        "tension": {
            "type": "number",
            "minimum": 0,
            "description": "Tension [force, N]; >= 0 (a tendon can only pull). Required.",
        },
        "route": {
            "type": "array",
            "minItems": 2,
            "items": {"type": "string"},
            "description": "Names of the points it passes through, in order, from where it "
                           "is anchored to where it is tied. Required; at least two, no point "
                           "twice in a row.",
        },
    },
    required=["tension", "route"],
)

GRAVITY = _object(
    "Uniform gravity on every mass: links with mass, flexures with mass_per_length.",
    {"g": _xy("Acceleration [gx, gy] in the world frame [length/time^2, m/s^2], e.g. "
              "[0, -9.81]. Required.")},
    required=["g"],
)

LOAD = _one_of_kinds(
    "One load: a mapping with exactly one key, the load kind (force, moment, tendon or "
    "gravity). All loads are conservative and scale together with the load factor.",
    {"force": FORCE, "moment": MOMENT, "tendon": TENDON, "gravity": GRAVITY},
    "load",
)

# -- analyses ---------------------------------------------------------------------------------

_INITIAL = {
    "type": "object",
    "description": (
        "Start guess of the solver per joint name: a flexure's coordinates (smooth_curvature: "
        "its n curvature coefficients, dimensionless, q_0 being the tip angle [rad]; discrete: "
        "its segment angles [rad]; prbm: its pin angle [rad]) or a pin's angle [rad] (a "
        "number or a one-item list). Joints not named start at rest. With initial and no "
        "load_steps the solver starts there at full load. Default: none (load from rest)."
    ),
    "propertyNames": {"pattern": NAME_PATTERN},
    "additionalProperties": {
        "type": ["array", "number"],
        "items": {"type": "number"},
        "minItems": 1,
        "description": "The coordinates of the joint <name> (a flexure or pin name): as many "
                       "numbers as it has coordinates (smooth_curvature: n; discrete: "
                       "segments; prbm and pins: 1, which may be given as a bare number).",
    },
}
_LOAD_STEPS = _integer(
    f"Number of equal load increments from rest (or from initial) to the load factor, 1 to "
    f"{MAX_STEPS}. Default: adaptive load stepping from rest, or a single solve at full load "
    f"when initial is given.",
    1, MAX_STEPS,
)
_LOAD_FACTOR = _factor("Multiplies every load value (dimensionless). Default 1.", default=1)

_PERTURBATION = _object(
    "Start from rest displaced along a buckling mode of the load pattern (about rest, as the "
    "'buckling' analysis finds it), to select the branch the mechanism buckles into, e.g. the "
    "other side of a symmetric column. The solver starts there at full load. With load_steps "
    "it steps the load up from that start instead, and below the critical load the start "
    "relaxes back to rest, so the side is then chosen by the path, not by the sign. Give "
    "initial or perturbation, not both. Default: none.",
    {
        "mode": _integer(f"Which buckling mode, 1 being that of the smallest positive critical "
                         f"load factor. Default {_PERTURBATION_MODE}.", 1, 100,
                         default=_PERTURBATION_MODE),
        "amplitude": _factor(f"The largest joint coordinate of the displacement [rad]; its "
                             f"sign picks the direction along the mode. Default "
                             f"{_PERTURBATION_AMPLITUDE}.", default=_PERTURBATION_AMPLITUDE),
    },
)

EQUILIBRIUM = _object(
    "Static equilibrium under the loads: by default the stable configuration reached from the "
    "unloaded mechanism as the loads grow. Write 'equilibrium: {}' (or 'equilibrium:') for the "
    "defaults.",
    {"initial": _INITIAL, "perturbation": _PERTURBATION, "load_steps": _LOAD_STEPS,
     "load_factor": _LOAD_FACTOR},
)

STIFFNESS = _object(
    "Tangent stiffness at the equilibrium (solved as by 'equilibrium' with the same initial, "
    "load_steps and load_factor): the joint-space Hessian of the total potential and the "
    "Cartesian stiffness and compliance of a point or frame (x, y, angle).",
    {
        "at": {
            "type": ["string", "null"],
            "description": "The point or frame (a point if both have the name) whose "
                           "Cartesian stiffness is reported. Default: the last frame of the "
                           "chain (its distal end).",
        },
        "initial": _INITIAL,
        "load_steps": _LOAD_STEPS,
        "load_factor": _LOAD_FACTOR,
    },
)

BUCKLING_PATH = _object(
    "Also follow the equilibrium path of the scaled loads from rest to max_factor "
    "(buckling_path): how the lowest stiffness eigenvalue falls, where the path bifurcates.",
    {
        "max_factor": _positive_factor("Largest load factor of the path (dimensionless). Required; "
                                "> 0."),
        "num": _integer(f"Number of load factors on the path, 2 to {MAX_PATH_POINTS}. "
                        f"Default {_PATH_NUM}.", 2, MAX_PATH_POINTS, default=_PATH_NUM),
    },
    required=["max_factor"],
)

BUCKLING = _object(
    "Linear buckling about the unloaded configuration: the load factors at which the tangent "
    "stiffness of the scaled load pattern becomes singular (smallest positive first), with "
    "mode shapes.",
    {
        "max_factor": _positive_factor("Search bound on the magnitude of the critical load factors "
                                "(dimensionless); > 0. Default: large enough for the first "
                                "count factors on each side (loads as given and reversed)."),
        "count": _integer(f"How many critical load factors to report on each side (loads as "
                          f"given, and reversed), 1 to {MAX_BUCKLING_COUNT}. Default: the "
                          f"smaller of 5 and the number of coordinates, or every factor "
                          f"below max_factor when that is given.", 1, MAX_BUCKLING_COUNT),
        "path": BUCKLING_PATH,
    },
)

SWEEP_RANGE = _object(
    "The load factors of the sweep: num values evenly spaced from 'from' to 'to' "
    "(inclusive).",
    {
        "from": _factor("First load factor (dimensionless). Required."),
        "to": _factor("Last load factor (dimensionless). Required."),
        "num": _integer(f"Number of load factors, 1 to {MAX_SWEEP_CASES} (1 gives 'from' "
                        f"only). Default 50.", 1, MAX_SWEEP_CASES, default=50),
    },
    required=["from", "to"],
)

SWEEP = _object(
    "Equilibria at a sequence of load factors, each reached from the previous one (path "
    "following): the force-deflection curve of slow loading.",
    {
        "load_factor": SWEEP_RANGE,
        "initial": dict(_INITIAL, description=(
            "Start guess at the first load factor, per joint name, as for equilibrium. "
            "Default: start from rest at load factor 0.")),
        "point": {
            "type": "string",
            "description": "Point or frame whose displacement is summarised and plotted. "
                           "Default: the point of the first force, else the last point, else "
                           "the last frame.",
        },
    },
    required=["load_factor"],
)

_DESIGN_NUMBER = {"type": "number"}
DESIGN_VARIABLE = _object(
    "The bounds and start of one design variable, in the unit its key is written in "
    "(degrees for an *_deg key).",
    {
        "min": dict(_DESIGN_NUMBER, description="Its lower bound [the key's unit]. Required."),
        "max": dict(_DESIGN_NUMBER, description="Its upper bound [the key's unit]. Required; "
                                                ">= min."),
        "initial": dict(_DESIGN_NUMBER, description="Where the optimiser starts [the key's "
                                                    "unit]. Default: its value in the file "
                                                    "(or its default)."),
    },
    required=["min", "max"],
    **{"x-renamed": {"lower": "min", "upper": "max"}},
)

DESIGN_TARGET = _object(
    "One target: the quantity equal to a value, within bounds, or fitted in least squares "
    "to one value per load case (give value, min and/or max, or fit).",
    {
        "quantity": {"type": "string", "description": (
            "What the target is on: a key path of an equilibrium entry of the results "
            "(points.NAME.x|y|angle_deg, frames.NAME.x|y|angle_deg, energy, elastic_energy, "
            "flexures.FLEXURE.max_stress: a max only, held at the exact peak), "
            "stiffness.POINT.x|y|angle and compliance.POINT.x|y|angle (the diagonal of the "
            "Cartesian stiffness and compliance at a point or frame; compliance.POINT.x_y, "
            ".x_angle, .y_angle off it), or a variable's key path. Required.")},
        "value": dict(_DESIGN_NUMBER, description="The value the quantity must take [its "
                                                 "unit]."),
        "min": dict(_DESIGN_NUMBER, description="Its lower bound [its unit]."),
        "max": dict(_DESIGN_NUMBER, description="Its upper bound [its unit]."),
        "fit": {"type": "array", "items": _DESIGN_NUMBER, "minItems": 1, "description": (
            "One value per load case (in the order of cases) that the quantity is fitted to "
            "in least squares, relative to the largest |value|: a force-deflection curve to "
            "match [its unit]. The sum of squared misses, divided by the number of cases and "
            "times weight, joins the objective.")},
        "weight": {"type": "number", "exclusiveMinimum": 0, "description": (
            "The fit's weight in the objective [dimensionless]. Default 1. With fit only.")},
        "case": {"type": "integer", "minimum": 0, "description": (
            "The load case (an index into cases, from 0) the target holds in. Default: every "
            "case. Not with fit.")},
    },
    required=["quantity"],
    **{"x-renamed": {"equal": "value", "lower": "min", "upper": "max"}},
)

DESIGN = _object(
    "Optimal statics (optimize_design): choose numbers of the model or the loads within "
    "bounds so that the equilibrium meets the targets and minimises an objective, by IPOPT "
    "on the full-space problem (the variables and the coordinates, equilibrium as equality "
    "constraints) with exact derivatives; the optimum is verified by loading the optimal "
    "design from rest.",
    {
        "variables": {
            "type": "object",
            "minProperties": 1,
            "description": (
                "The variables, by their key paths in this scenario, each with its bounds: "
                "a flexure's model.chain[I].flexure.length, .EI, or .thickness or .width "
                "(given by its section), .mass_per_length; a link's .length, .angle_deg, "
                ".mass, .com[0|1]; a pin's .stiffness, .rest_angle_deg (also in "
                "model.branches[J].chain[I]); a point's model.points.NAME.at[0|1] and .s; "
                "model.springs[I].stiffness, .rest_length; model.base.x|y|angle_deg and "
                "model.branches[J].base.x|y|angle_deg; load values loads[I].force.value[0|1], "
                "loads[I].moment.value, loads[I].tendon.tension, loads[I].gravity.g[0|1]. "
                "Required."),
            "propertyNames": {"pattern": KEY_PATH_PATTERN, "maxLength": 300},
            "additionalProperties": DESIGN_VARIABLE,
        },
        "cases": {"type": "array", "items": {"type": "number"}, "minItems": 1,
                  "maxItems": MAX_SWEEP_CASES, "description": (
                      "The load cases, as load factors of the scenario's loads (each case "
                      "its own equilibrium; a load value variable is the value at load "
                      "factor 1). Default [1.0].")},
        "targets": {"type": "array", "items": DESIGN_TARGET,
                    "description": "The targets. Default: none."},
        "minimize": {"type": "string", "description": (
            "The quantity to minimise (as for a target; a per-case one is summed over the "
            "cases), e.g. a variable's key path or compliance.pad.y. Default: none (meet the "
            "targets).")},
        "stability_margin": {"type": "number", "minimum": 0, "maximum": 1, "description": (
            "Required smallest eigenvalue of the stiffness scaled by each coordinate's own "
            "elastic stiffness [dimensionless]. Default 0.")},
    },
    required=["variables"],
)
# The kind's AnalysisKind.check finds more at validation than the schema and the builder:
# its variables are key paths into the file, its quantities names of the model.
DESIGN["x-check"] = True

ANALYSIS = _one_of_kinds(
    "One analysis: a mapping with exactly one key, the analysis kind (equilibrium, stiffness, "
    "buckling, sweep or design), whose value holds its options ({} or nothing for the "
    "defaults).",
    {"equilibrium": EQUILIBRIUM, "stiffness": STIFFNESS, "buckling": BUCKLING, "sweep": SWEEP,
     "design": DESIGN},
    "analysis",
    nullable_options=True,
)



def has_check(kind):
    """Whether the analysis ``kind`` checks more at validation than the schema says (its
    fragment's ``"x-check"``; the check is its ``AnalysisKind.check``)."""
    return bool((ANALYSIS["properties"].get(kind) or {}).get("x-check"))

# -- variants -----------------------------------------------------------------------------------

_SCENARIO_NAME_RULE = ("Letters, digits, '.', '_' and '-', at most 100 characters, not starting "
                       "with '.' or '-', no '..'.")

VARIANT = _object(
    "One variant: the scenario with the overrides of 'set' applied. Every analysis runs for "
    "every variant.",
    {
        "name": {
            "type": "string",
            "pattern": SCENARIO_NAME_PATTERN,
            "not": {"pattern": r"\.\."},
            "description": "Name of the variant, in results.json, the summary and its plot "
                           "file names (<name>-01-equilibrium.png). Required; unique. "
                           + _SCENARIO_NAME_RULE,
        },
        "description": {
            "type": "string",
            "default": "",
            "description": "Free text, copied to results.json. Default: empty.",
        },
        "set": {
            "type": ["object", "null"],
            "default": {},
            "description": "Overrides, key path: new value. A key path is written as error "
                           "messages write it (model.chain[2].flexure.n, "
                           "analyses[0].equilibrium.initial.beam); it must exist in the file "
                           "or name a key allowed in a mapping that exists. Overrides apply in "
                           "order. Default: none (the file as written).",
            "propertyNames": {"pattern": KEY_PATH_PATTERN, "maxLength": 300},
            "additionalProperties": {
                "description": "The value the key path takes in this variant (any value the "
                               "key accepts: a number, text, a list, a mapping); it replaces "
                               "the file's value as a whole.",
            },
        },
    },
    required=["name"],
)

SCENARIO_SCHEMA = {
    "$schema": DIALECT,
    "$id": "https://sc-casadi.invalid/schema/scenario.json",
    "title": "sc_casadi scenario",
    "description": "A flexure mechanism, its loads and the analyses to run on it.",
    "type": "object",
    "additionalProperties": False,
    "required": ["name", "model"],
    "properties": {
        "name": {
            "type": "string",
            "pattern": SCENARIO_NAME_PATTERN,
            "not": {"pattern": r"\.\."},
            "description": "Scenario name, used in results.json and in the default output "
                           "folder results/<name>/. Required. " + _SCENARIO_NAME_RULE,
        },
        "description": {
            "type": "string",
            "description": "Free text, copied to results.json. Default: empty.",
            "default": "",
        },
        "units": _object(
            "Names of the units the numbers are in, used for the labels of the summary and "
            "the plots only (the solver is unit-agnostic: use any consistent set). Default "
            "{length: m, force: N}.",
            {
                "length": {"type": "string", "maxLength": 16, "default": "m",
                           "description": "Length unit label. Default 'm'."},
                "force": {"type": "string", "maxLength": 16, "default": "N",
                          "description": "Force unit label. Default 'N'."},
            },
        ),
        "model": MODEL,
        "accuracy": _object(
            "The truncation estimate of every equilibrium (also of each sweep case): the "
            "answer solved again with n + 2 terms in every smooth-curvature flexure; "
            "results.json reports the difference per flexure and per point, and a warning "
            "when it exceeds the tolerance.",
            {
                "estimate": {"type": "boolean", "default": True,
                             "description": "Compute the estimate. Default true."},
                "tolerance": _positive(
                    f"The estimate's tolerance [dimensionless]: positions as a fraction of "
                    f"the mechanism's length, angles in rad. Default {DEFAULT_TOLERANCE:g}.",
                    default=DEFAULT_TOLERANCE),
            },
        ),
        "solver": _object(
            "Settings of the equilibrium solver (IPOPT with exact derivatives), used by "
            "equilibrium, stiffness and sweep. Default: the toolbox's defaults.",
            {
                "max_iter": _integer("IPOPT iteration limit per solve, 1 to 100000. "
                                     "Default 200.", 1, 100000, default=200),
                "formulation": {
                    "type": "string",
                    "enum": list(FORMULATIONS),
                    "default": "auto",
                    "description": "How the problem is posed: 'nested' (the coordinates "
                                   "only, poses composed along the chain), 'sparse' (poses "
                                   "as extra variables: cheaper for long chains) or 'auto' "
                                   "(sparse above 24 elements, or above 64 coordinates in "
                                   "several joints). Default 'auto'.",
                },
                "method": {
                    "type": "string",
                    "enum": list(SOLVE_METHODS),
                    "default": "auto",
                    "description": "Which path solves the equilibria. 'auto': a sweep of at "
                                   f"least {BATCH_MIN_CASES} cases, and the equilibria of at "
                                   f"least {BATCH_MIN_CASES} variants that change numbers "
                                   "only, on the compiled batch path (warm-started Newton in "
                                   "C, every case verified, a case that fails a check solved "
                                   "by IPOPT) where it applies: no closures or contacts, no "
                                   "free pin, not a long chain, no --shapes; fewer cases, "
                                   "and every single equilibrium, by the single-solve path "
                                   "(compiled Newton, IPOPT where Newton fails). 'batch': "
                                   "the batch path wherever it applies, however few the "
                                   "cases. 'ipopt': every equilibrium by IPOPT (the robust "
                                   "path). The sweep entry's solve_path and the grid table's "
                                   "method say which ran. Default 'auto'.",
                },
            },
        ),
        "loads": {
            "type": ["array", "null"],
            "items": LOAD,
            "default": [],
            "description": "The loads, all scaled together by the load factor. Default: none "
                           "(an empty 'loads:' is the same).",
        },
        "analyses": {
            "type": "array",
            "minItems": 1,
            "items": ANALYSIS,
            "default": [{"equilibrium": {}}],
            "description": "Analyses, run in this order, each on the loads as given. Default: "
                           "one equilibrium.",
        },
        "variants": {
            "type": ["array", "object"],
            "minItems": 1,
            "maxItems": MAX_VARIANTS,
            "items": VARIANT,
            # The grid form: {grid: {key path: [values]}}.
            "properties": {"grid": {
                "type": "object",
                "minProperties": 1,
                "description": "A grid of variants: key path: list of values; every "
                               "combination (their Cartesian product, the last key varying "
                               "fastest) is a variant, named after its values "
                               "(thickness0.0005-tension10.0).",
                "propertyNames": {"pattern": KEY_PATH_PATTERN, "maxLength": 300},
                "additionalProperties": {"type": "array", "minItems": 1,
                                         "maxItems": MAX_VARIANTS,
                                         "description": "The values the key path takes."},
            }},
            "required": ["grid"],
            "additionalProperties": False,
            "description": f"Variants of the scenario for a design study: a list, each the "
                           f"file with some keys changed (set), or a grid ({{grid: {{key "
                           f"path: [values]}}}}, every combination); every analysis runs for "
                           f"each. 1 to {MAX_VARIANTS}. Default: none (the file runs once, as "
                           f"written).",
        },
    },
}


# -- iteration, the defaults and the Markdown reference ---------------------------------------

def iter_keys(schema=None, prefix=""):
    """Yield ``(key path, subschema)`` of every property, depth first.

    Array items add ``[]`` (``model.chain[].flexure.length``), mapping values with free names
    add ``.<name>`` (``model.points.<name>.frame``).
    """
    schema = SCENARIO_SCHEMA if schema is None else schema
    for key, sub in schema.get("properties", {}).items():
        path = f"{prefix}.{key}" if prefix else key
        yield path, sub
        yield from _iter_children(sub, path)


def default(path):
    """The default of the scenario key ``path``, written as :func:`iter_keys` writes it.

    Construction (:mod:`sc_casadi.scenario.build`) takes every default from here, so the
    schema, the docs and the objects built agree by construction.

    >>> default("analyses[].equilibrium.load_factor")
    1
    >>> default("model.contacts[].circle.frame")
    'base'
    """
    return copy.deepcopy(_DEFAULTS[path])  # a mutable default stays the schema's own


def _iter_children(sub, path):
    if isinstance(sub.get("items"), dict):
        yield from iter_keys(sub["items"], path + "[]")
    if "properties" in sub and sub.get("type") in ("object", ["object", "null"]):
        yield from iter_keys(sub, path)
    extra = sub.get("additionalProperties")
    if isinstance(extra, dict):
        yield path + ".<name>", extra
        yield from _iter_children(extra, path + ".<name>")


def _type_text(sub):
    types = sub.get("type")
    types = types if isinstance(types, list) else [types]
    words = []
    for t in types:
        if t == "array":
            item = sub.get("items", {}).get("type", "value")
            item = "mapping" if item == "object" else item
            if sub.get("minItems") == sub.get("maxItems") == 2:
                words.append(f"[{item}, {item}]")
            else:
                words.append(f"list of {item}")
        elif t == "object":
            words.append("mapping")
        elif t is not None:
            words.append(str(t))
    text = " or ".join(words) if words else "any value"
    if "const" in sub:
        text = "`" + _compact(sub["const"]) + "`"
    if "enum" in sub:
        text += ": " + " \\| ".join(sub["enum"])
    lo = sub.get("minimum")
    hi = sub.get("maximum")
    if "exclusiveMinimum" in sub:
        text += f" > {sub['exclusiveMinimum']}"
    elif lo is not None and hi is not None:
        text += f" {lo}..{hi}"
    elif lo is not None:
        text += f" >= {lo}"
    return text


def reference_table(schema=None, *, deep=True):
    """The Markdown table of scenario keys: path, type, default, description.

    Parameters
    ----------
    schema : dict, optional
        The (sub)schema whose keys to list, paths relative to it; default the whole format.
    deep : bool, default True
        Also list nested keys (``path.num``); False lists the direct keys only.
    """
    schema = SCENARIO_SCHEMA if schema is None else schema
    rows = ["| key | type | default | description |", "| --- | --- | --- | --- |"]
    required = _required_paths(schema)
    for path, sub in iter_keys(schema):
        if not deep and ("." in path or "[]" in path):
            continue
        if path in required:
            default_text = "required"
        elif "default" in sub:
            default_text = "`" + _compact(sub["default"]) + "`"
        else:
            default_text = "optional"
        desc = sub.get("description", "").replace("|", "\\|")
        rows.append(f"| `{path}` | {_type_text(sub)} | {default_text} | {desc} |")
    return "\n".join(rows) + "\n"


def results_table(schema):
    """The Markdown table of the direct keys of a ``results.json`` (sub)schema.

    ``written`` says whether the key is always there (required) or only when it applies.
    """
    rows = ["| key | type | written | description |", "| --- | --- | --- | --- |"]
    required = set(schema.get("required", ()))
    for key, sub in schema["properties"].items():
        written = "always" if key in required else "when it applies"
        desc = sub.get("description", "").replace("|", "\\|")
        rows.append(f"| `{key}` | {_type_text(sub)} | {written} | {desc} |")
    return "\n".join(rows) + "\n"


def _required_paths(schema, prefix=""):
    out = set()
    for key in schema.get("required", []):
        out.add(f"{prefix}.{key}" if prefix else key)
    for key, sub in schema.get("properties", {}).items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(sub.get("items"), dict):
            out |= _required_paths(sub["items"], path + "[]")
        if "properties" in sub:
            out |= _required_paths(sub, path)
        if isinstance(sub.get("additionalProperties"), dict):
            out |= _required_paths(sub["additionalProperties"], path + ".<name>")
    return out


_DEFAULTS = {p: sub["default"] for p, sub in iter_keys() if "default" in sub}


def _compact(value):
    return json.dumps(value, separators=(", ", ": "))


# -- results.json -------------------------------------------------------------------------------

_NUM = {"type": ["number", "null"]}
_POSE = {
    "type": "object",
    "description": "A pose in the world (base) frame.",
    "required": ["x", "y", "angle_deg"],
    "properties": {
        "x": dict(_NUM, description="x [length]."),
        "y": dict(_NUM, description="y [length]."),
        "angle_deg": dict(_NUM, description="Angle of the frame's x axis [degrees]."),
    },
}
# A spatial model's pose (model.space: spatial): x, y, z, the rotation (row-major, its
# columns the local axes in world coordinates) and its unit quaternion [w, x, y, z].
_SPATIAL_POSE = {
    "type": "object",
    "required": ["x", "y", "z", "rotation", "quaternion"],
    "properties": {"x": _NUM, "y": _NUM, "z": _NUM,
                   "rotation": {"type": "array", "minItems": 3, "maxItems": 3,
                                "items": {"type": "array", "items": _NUM}},
                   "quaternion": {"type": "array", "minItems": 4, "maxItems": 4,
                                  "items": _NUM}},
}
_ANY_POSE = {"anyOf": [_POSE, _SPATIAL_POSE]}
_MATRIX = {
    "type": ["array", "null"],
    "items": {"type": "array", "items": _NUM},
}
_NUM_LIST = {"type": ["array", "null"], "items": _NUM}
_Q = {
    "type": "object",
    "description": "Generalized coordinates per joint name.",
    "additionalProperties": {"type": "array", "items": _NUM},
}


def _entry(kind, description, properties, required):
    props = {
        "type": {"const": kind, "description": "The analysis kind."},
        "converged": {"type": "boolean", "description": "The analysis succeeded."},
        "message": {"type": "string", "description": "Empty when all is well, else why not."},
        "null_reasons": {
            "type": "object",
            "description": "For every value reported as null because it is not a finite "
                           "number: its key path within this entry and the reason.",
            "additionalProperties": {"type": "string"},
        },
    }
    props.update(properties)
    return {
        "type": "object",
        "description": description,
        "required": ["type", "converged", *required],
        "properties": props,
    }


_FLEXURE_STRESS = {
    "type": "object",
    "required": ["max_curvature", "at_s", "max_strain", "max_stress", "safety_factor",
                 "over_allowable"],
    "additionalProperties": False,
    "properties": {
        "max_curvature": _NUM, "at_s": _NUM, "max_strain": _NUM, "max_stress": _NUM,
        "safety_factor": _NUM, "over_allowable": {"type": "boolean"},
        "note": {"type": "string"},
    },
}
# A spatial flexure's (both bendings, torsion and the equivalent stress; model/spatial.py).
_SPATIAL_FLEXURE_STRESS = {
    "type": "object",
    "required": ["max_curvature", "at_s", "max_twist_rate", "max_normal_stress",
                 "max_shear_stress", "max_stress", "safety_factor", "over_allowable"],
}

EQUILIBRIUM_RESULT = _entry(
    "equilibrium",
    "An equilibrium (solve_equilibrium).",
    {
        "stable": {"type": "boolean", "description": (
            "A local minimum of the total potential: no eigenvalue of the Hessian scaled by "
            "each coordinate's own stiffness (its elastic stiffness, or for a free or soft pin "
            "the load it carries; docs/stability.md) below -1e-9; a singular Hessian (a free "
            "mechanism, a critical point) counts as stable and events says 'neutrally "
            "stable'.")},
        "load_factor": dict(_NUM, description="The load factor solved at."),
        "energy": dict(_NUM, description="Total potential V (elastic energy minus the work of "
                                          "the loads) [force*length]."),
        "elastic_energy": dict(_NUM, description="Elastic energy U [force*length]."),
        "min_eigenvalue": dict(_NUM, description="Smallest eigenvalue of the tangent stiffness "
                                                  "[force*length/rad^2]."),
        "q": dict(_Q, description="Generalized coordinates per joint (flexures and pins) "
                                  "[rad / dimensionless]."),
        "frames": {"type": "object", "description": "Every frame's pose {x, y, angle_deg} in "
                                                    "the world frame, base first, in chain "
                                                    "order.",
                   "additionalProperties": _ANY_POSE},
        "points": {"type": "object", "description": "Every named point's pose, in file "
                                                    "order.",
                   "additionalProperties": _ANY_POSE},
        "flexures": {"type": "object", "description": (
            "Per flexure, in chain order: max_curvature (the largest |kappa(s)| [1/length], "
            "exact in the smooth curvature model), at_s (its arc length from the flexure's "
            "base [length]), max_strain (c |kappa|, null without a section), max_stress "
            "(E c |kappa| [force/length^2], null without E and c), safety_factor "
            "(allowable_stress / max_stress, null without an allowable), over_allowable "
            "(max_stress above allowable_stress: flagged, not an error) and note (why a "
            "value is null; how the discrete and PRBM models' equivalent curvature reads)."),
                     "additionalProperties": {"anyOf": [_FLEXURE_STRESS,
                                                        _SPATIAL_FLEXURE_STRESS]}},
        "accuracy": {"type": "object", "description": (
            "The truncation estimate (unless accuracy.estimate is false): the answer solved "
            "again with n + 2 terms in every smooth-curvature flexure. converged (the refined "
            "solve succeeded), method, tolerance, within_tolerance, max_position [length] "
            "and max_angle_deg over the points, flexures (per smooth flexure: n, "
            "tip_position, tip_angle_deg: its own tip in its own base frame), points (per "
            "point: position, angle_deg) and message. Above the tolerance, events says so.")},
        "shapes": {"type": "object", "description": (
            "Only with --shapes: per flexure its sampled centre line in the world frame, "
            "lists s (arc length from its base), x, y, angle_deg, curvature and stress "
            "(null without a section).")},
        "solver": {
            "type": "object",
            "description": "IPOPT's report and the verification.",
            "required": ["status", "iterations", "gradient_norm"],
            "properties": {
                "status": {"type": "string", "description": "IPOPT return status, or "
                                                            "batch_newton (the batch path)."},
                "iterations": {"type": "integer", "description": "IPOPT iterations (Newton "
                                                                 "steps on the batch path)."},
                "gradient_norm": dict(_NUM, description="Max-norm of the potential's gradient."),
                "relative_gradient_norm": dict(_NUM, description="The same over the "
                                                                 "stiffness scale."),
                "load_steps": {"type": "integer", "description": "Accepted load steps."},
            },
        },
        "events": {"type": "array", "items": {"type": "string"},
                   "description": "Notes on the load path: snap-throughs, saddles left, "
                                  "neutral stability."},
        "reactions": {
            "type": "object",
            "description": "Only for a model with closures or contacts: per constraint "
                           "name its kind (closure or contact), point (its first point), "
                           "force [fx, fy] [N] and moment [N m] it applies there (from "
                           "IPOPT's multipliers), multipliers, and for a contact gap "
                           "[length], normal_force (>= 0) and active (touching).",
            "additionalProperties": {"type": "object"},
        },
    },
    ["stable", "energy", "q", "frames", "points", "flexures", "solver"],
)

STIFFNESS_RESULT = _entry(
    "stiffness",
    "Tangent stiffness at an equilibrium (tangent_stiffness).",
    {
        "at": {"type": ["string", "null"], "description": "Point or frame of the Cartesian "
                                                          "stiffness."},
        "joint_stiffness": dict(_MATRIX, description="Hessian of the total potential in the "
                                                     "generalized coordinates."),
        "eigenvalues": dict(_NUM_LIST, description="Its eigenvalues, ascending."),
        "cartesian_stiffness": dict(_MATRIX, description="3x3 stiffness of (x, y, angle); "
                                                         "spatial: 6x6 of (x, y, z, rx, ry, "
                                                         "rz)."),
        "cartesian_compliance": dict(_MATRIX, description="3x3 compliance of (x, y, angle); "
                                                          "spatial: 6x6."),
        "singular": {"type": ["boolean", "null"], "description": "The joint stiffness is "
                                                                 "singular."},
        "equilibrium": {"type": "object", "description": "Summary of the equilibrium the "
                                                         "stiffness is taken at."},
    },
    ["joint_stiffness", "eigenvalues"],
)

_DESIGN_TARGET_RESULT = {
    "type": "object",
    "description": "What the optimum gives one target, in the order of targets.",
    "required": ["quantity", "case", "kind", "achieved"],
    "properties": {
        "quantity": {"type": "string", "description": "Its quantity, as written."},
        "case": {"type": ["integer", "null"], "description": (
            "The load case it holds in, as written (null: every case).")},
        "kind": {"type": "string", "enum": ["equal", "bound", "fit"], "description": (
            "equal (value), bound (min and/or max) or fit.")},
        "value": dict(_NUM, description="Its value (an equal target)."),
        "min": dict(_NUM, description="Its lower bound (a bound; null: none)."),
        "max": dict(_NUM, description="Its upper bound (a bound; null: none)."),
        "fit": {"type": "array", "items": _NUM, "description": "Its values per case (a fit)."},
        "weight": dict(_NUM, description="The fit's weight."),
        "cases": {"type": "array", "items": {"type": "integer"},
                  "description": "The load cases it was taken in."},
        "achieved": {"type": "array", "items": _NUM, "description": (
            "The quantity at the optimum, per case of cases (a stress: the largest of its "
            "sections).")},
        "multiplier": {"type": ["array", "null"], "items": _NUM, "description": (
            "IPOPT's multiplier per case: d objective / d goal (null for a fit).")},
        "active": {"type": "boolean", "description": (
            "A bound met with equality, or an equality.")},
        "miss": dict(_NUM, description="The largest distance to the goal."),
    },
}

DESIGN_RESULT = _entry(
    "design",
    "An optimal design (optimize_design): the variables' values, the targets met, and the "
    "verification.",
    {
        "variables": {"type": "object", "additionalProperties": _NUM, "description": (
            "The optimal value of every variable, by its key path as written, in the file's "
            "unit (degrees for an *_deg key).")},
        "objective": dict(_NUM, description="The objective at the optimum (0 without one)."),
        "targets": {"type": "array", "items": _DESIGN_TARGET_RESULT, "description": (
            "Per target, in file order: quantity, case, kind, its goal (value; min and max; "
            "or fit and weight), the cases it was taken in, achieved, multiplier (d "
            "objective / d goal), active and miss.")},
        "ipopt_status": {"type": "string", "description": "IPOPT's return status."},
        "iterations": {"type": "integer", "description": "IPOPT's iterations."},
        "solved": {"type": "boolean", "description": "IPOPT reported success."},
        "verified": {"type": "boolean", "description": (
            "Loading the optimal design from rest lands on the optimiser's equilibrium, "
            "stable (and with the margin).")},
        "stable": {"type": "boolean", "description": "That equilibrium is stable."},
        "status": {"type": "string", "description": "ok, unstable or failed."},
        "reachable": {"type": "boolean", "description": "Always true here."},
        "start_variables": {"type": "object", "additionalProperties": _NUM, "description": (
            "Every variable's start (the design before), as variables.")},
        "history": {"type": "object", "description": (
            "IPOPT's iterates from iteration 0: objective (its units), infeasibility (the "
            "largest constraint violation, scaled) and dual_infeasibility, lists.")},
        "load_factors": {"type": "array", "items": _NUM,
                         "description": "The load factor of each case."},
        "cases": {"type": "array", "items": EQUILIBRIUM_RESULT, "description": (
            "Each case at the optimum, loaded from rest by the plain solver (the verified "
            "equilibrium): an equilibrium entry.")},
        "start_cases": {"type": "array", "items": {"type": "object"}, "description": (
            "Each case's equilibrium at the start: q, points, converged.")},
        "scenario_out": {"type": "string", "description": (
            "The optimised scenario, a YAML file beside results.json (the variables at their "
            "optima, this analysis replaced by an equilibrium per case) that runs as it is; "
            "written by sc-casadi run.")},
    },
    ["variables", "targets", "solved", "verified"],
)

CRITICAL_POINT_RESULT = {
    "type": "object",
    "description": "A critical point of the load path.",
    "required": ["load_factor", "kind", "mode", "load_sensitivity", "refined"],
    "properties": {
        "load_factor": dict(_NUM, description="Its load factor."),
        "kind": {"type": "string", "description": "'bifurcation' or 'limit point'."},
        "mode": dict(_Q, description="The critical mode per joint name."),
        "load_sensitivity": dict(_NUM, description="|v . dgrad/dlambda| of the mode."),
        "refined": {"type": "boolean", "description": "Newton refined it on the extended "
                                                      "system."},
    },
}

PATH_RESULT = _entry(
    "buckling_path",
    "The equilibrium path of the scaled loads from rest (buckling_path).",
    {
        "load_factors": dict(_NUM_LIST, description="The grid, from 0 to max_factor."),
        "min_eigenvalues": dict(_NUM_LIST, description="Smallest stiffness eigenvalue per "
                                                       "case."),
        "negative_counts": {"type": "array", "items": {"type": "integer"},
                            "description": "Negative stiffness eigenvalues per case."},
        "critical_points": {"type": "array", "items": CRITICAL_POINT_RESULT,
                            "description": "Critical points, in order of load factor."},
        "cases": {"type": "array", "items": EQUILIBRIUM_RESULT,
                  "description": "One equilibrium per load factor of the grid."},
        "post_buckled": {"anyOf": [{"type": "null"}, EQUILIBRIUM_RESULT],
                         "description": "The stable post-buckled equilibrium at the last "
                                        "factor, null without a bifurcation."},
        "post_buckled_load_factors": dict(_NUM_LIST, description="The grid factors past the "
                                                                 "first bifurcation."),
        "post_buckled_cases": {"type": "array", "items": EQUILIBRIUM_RESULT,
                               "description": "The post-buckled branch at those factors."},
    },
    ["load_factors", "min_eigenvalues", "critical_points", "cases"],
)

BUCKLING_RESULT = _entry(
    "buckling",
    "Critical load factors about the unloaded configuration (buckling_loads).",
    {
        "critical_load_factor": dict(_NUM, description="Smallest positive critical factor, "
                                                       "null if none."),
        "load_factors": dict(_NUM_LIST, description="Positive critical factors, ascending."),
        "negative_load_factors": dict(_NUM_LIST, description="Critical factors of the "
                                                             "reversed loads."),
        "eigenvalue_load_factors": dict(_NUM_LIST, description="All eigenvalues of the "
                                                               "pencil."),
        "modes": {"type": ["array", "null"], "items": _Q,
                  "description": "Mode shape per critical factor, per joint name."},
        "path": dict(PATH_RESULT, description="The load path (buckling_path), if asked."),
    },
    ["critical_load_factor", "load_factors", "modes"],
)

SOLVE_PATH = {
    "type": "object",
    "description": "Which path solved the equilibria (solver.method): method 'batch' (the "
                   "compiled Newton kernel; its cases' solver.status is 'batch_newton'), "
                   "'single' (each case by the single-solve path: compiled Newton, IPOPT "
                   "where Newton fails; its cases' solver.method says which answered), "
                   "'ipopt' (solver.method: ipopt) or, for a grid, 'per-variant'; note "
                   "(why not the batch path, or why its kernel is not compiled; empty "
                   "otherwise), backend ('compiled' or 'vm'; null for IPOPT) and fallback "
                   "(the cases, or variants, that the kernel did not pass and IPOPT solved: "
                   "a sweep's from its first failure on).",
    "properties": {
        "method": {"type": "string", "enum": ["batch", "single", "ipopt", "per-variant"],
                   "description": "The path that ran."},
        "note": {"type": "string", "description": "Why, where it is not the batch path."},
        "backend": {"type": ["string", "null"], "description": "compiled or vm."},
        "fallback": {"type": "array", "items": {"type": "integer"},
                     "description": "Indices solved by IPOPT instead."},
    },
}

GRID_RESULT = {
    "type": "object",
    "description": "Only with a grid of variants: the summary table, one row per variant in "
                   "grid order (the last key fastest). keys (the grid's key paths), values "
                   "(each key's values), shape (values per key), method (see solve_path), "
                   "columns ('variant', 'converged', the keys, then per analysis its outputs: "
                   "equilibrium: its first point's (else last frame's) x, y, angle_deg; "
                   "stiffness: the diagonal of cartesian_stiffness; sweep: the last case's "
                   "displacement; buckling: critical_load_factor; each named by its key path "
                   "in the variant's entries, e.g. analyses[0].points.pad.x) and rows (lists "
                   "in the order of columns; null where the variant's analysis failed). With "
                   "two keys the plots have a heat map per output (grid.png), with one a line "
                   "per output, with more none.",
    "required": ["keys", "values", "shape", "method", "columns", "rows"],
    "properties": {
        "keys": {"type": "array", "items": {"type": "string"}, "description": "Key paths."},
        "values": {"type": "array", "items": {"type": "array"},
                   "description": "Each key's values."},
        "shape": {"type": "array", "items": {"type": "integer"},
                  "description": "Values per key."},
        "method": SOLVE_PATH,
        "columns": {"type": "array", "items": {"type": "string"},
                    "description": "Column names."},
        "rows": {"type": "array", "items": {"type": "array"},
                 "description": "One row per variant."},
    },
}

SWEEP_RESULT = _entry(
    "sweep",
    "Equilibria along a load-factor sweep (sweep_equilibrium).",
    {
        "load_factors": {"type": "array", "items": _NUM, "description": "The load factors."},
        "cases": {"type": "array", "items": EQUILIBRIUM_RESULT,
                  "description": "One equilibrium per load factor."},
        "curve": {
            "type": "object",
            "description": "The tracked point's path, one value per case.",
            "required": ["point", "rest", "x", "y", "angle_deg", "displacement"],
            "properties": {
                "point": {"type": "string", "description": "Point or frame tracked."},
                "rest": dict(_ANY_POSE, description="Its pose in the unloaded mechanism."),
                "x": dict(_NUM_LIST, description="x [length]."),
                "y": dict(_NUM_LIST, description="y [length]."),
                "angle_deg": dict(_NUM_LIST, description="Angle [degrees]."),
                "displacement": dict(_NUM_LIST, description="Distance from the unloaded "
                                                            "position [length]."),
            },
        },
        "solve_path": SOLVE_PATH,
    },
    ["load_factors", "cases"],
)

_FAILURES = {
    "type": "array",
    "description": "The analyses that failed, in file order: index (0-based position in "
                   "analyses), type, message; with variants also variant (its name), index "
                   "being the position in that variant's analyses.",
    "items": {
        "type": "object",
        "required": ["index", "type", "message"],
        "properties": {
            "variant": {"type": "string", "description": "The variant's name (only in a "
                                                        "file with variants)."},
            "index": {"type": "integer", "description": "Position in analyses (0-based)."},
            "type": {"type": "string", "description": "The analysis kind."},
            "message": {"type": "string", "description": "Why it failed."},
        },
    },
}

_ANALYSES = {
    "type": "array",
    "description": "One entry per analysis, in the scenario's order.",
    "items": {
        "type": "object",
        "required": ["type", "converged"],
        "allOf": [
            {"if": {"properties": {"type": {"const": kind}}},
             "then": schema}
            for kind, schema in (("equilibrium", EQUILIBRIUM_RESULT),
                                 ("stiffness", STIFFNESS_RESULT),
                                 ("buckling", BUCKLING_RESULT),
                                 ("sweep", SWEEP_RESULT),
                                 ("design", DESIGN_RESULT))
        ],
        "properties": {"type": {"enum": ["equilibrium", "stiffness", "buckling", "sweep",
                                         "design"],
                                "description": "The analysis kind."}},
    },
}

VARIANT_RESULT = {
    "type": "object",
    "description": "The results of one variant.",
    "required": ["name", "set", "converged", "failures", "analyses"],
    "additionalProperties": False,
    "properties": {
        "name": {"type": "string", "description": "The variant's name."},
        "description": {"type": "string", "description": "The variant's description."},
        "set": {"type": "object", "description": "Its overrides as written (key path: "
                                                 "value), in file order."},
        "converged": {"type": "boolean", "description": "Every analysis of the variant "
                                                        "succeeded."},
        "failures": dict(_FAILURES, description="The variant's failed analyses (without "
                                                "'variant')."),
        "analyses": dict(_ANALYSES, description="One entry per analysis, in the scenario's "
                                                "order, for this variant."),
    },
}

RESULTS_SCHEMA = {
    "$schema": DIALECT,
    "$id": "https://sc-casadi.invalid/schema/results.json",
    "title": "sc_casadi results.json",
    "description": "The answers of 'sc-casadi run'.",
    "type": "object",
    "required": ["sc_casadi_version", "scenario", "converged", "analyses"],
    "additionalProperties": False,
    "properties": {
        "sc_casadi_version": {"type": "string", "description": "Version that wrote the file."},
        "scenario": {"type": "string", "description": "The scenario's name."},
        "description": {"type": "string", "description": "The scenario's description."},
        "units": {
            "type": "object",
            "description": "The unit labels of the scenario.",
            "properties": {
                "length": {"type": "string", "description": "Length unit label."},
                "force": {"type": "string", "description": "Force unit label."},
            },
        },
        "converged": {"type": "boolean", "description": "Every analysis succeeded (exit code "
                                                        "0); with variants: in every "
                                                        "variant."},
        "failures": _FAILURES,
        "analyses": dict(_ANALYSES, description="One entry per analysis, in the scenario's "
                                                "order. Empty in a file with variants: their "
                                                "entries are in variants[].analyses."),
        "variants": {
            "type": "array",
            "description": "Only in a file with variants: one entry per variant, in file "
                           "order.",
            "items": VARIANT_RESULT,
        },
        "grid": GRID_RESULT,
        "plots": {"type": "array", "items": {"type": "string"},
                  "description": "PNG files written beside results.json (names, sorted; "
                                 "empty with --no-plots)."},
        "shapes": {"type": "array", "items": {"type": "string"},
                   "description": "Only with --shapes: the CSV files of the flexures' centre "
                                  "lines written beside results.json (names, sorted; columns "
                                  "load_factor, flexure, s, x, y, angle_deg, curvature, "
                                  "stress)."},
    },
}


# -- the generated tables of docs/scenario-format.md ------------------------------------------

#: The documentation this module generates tables of.
DOCS_PATH = Path(__file__).resolve().parents[2] / "docs" / "scenario-format.md"

#: Every generated key table of the docs: its marker name and how to render it. Each section
#: of the format documents its keys with a table generated from the schema, so that the
#: tables cannot drift from what the validator accepts (the prose around them is written by
#: hand). :mod:`sc_casadi.scenario.docs` adds the results.json example and renders the docs.
DOC_TABLES = {
    "top-level": lambda: reference_table(SCENARIO_SCHEMA, deep=False),
    "solver": lambda: reference_table(SCENARIO_SCHEMA["properties"]["solver"]),
    "flexure": lambda: reference_table(FLEXURE),
    "link": lambda: reference_table(LINK),
    "pin": lambda: reference_table(PIN),
    "points": lambda: reference_table(POINT),
    "base": lambda: reference_table(BASE),
    "branches": lambda: reference_table(BRANCH, deep=False),
    "springs": lambda: reference_table(SPRING),
    "closures": lambda: reference_table(CLOSURE),
    "contacts": lambda: reference_table(CONTACT),
    "force": lambda: reference_table(FORCE),
    "moment": lambda: reference_table(MOMENT),
    "tendon": lambda: reference_table(TENDON),
    "gravity": lambda: reference_table(GRAVITY),
    "equilibrium": lambda: reference_table(EQUILIBRIUM),
    "stiffness": lambda: reference_table(STIFFNESS),
    "buckling": lambda: reference_table(BUCKLING),
    "sweep": lambda: reference_table(SWEEP),
    "design": lambda: reference_table(DESIGN),
    "variants": lambda: reference_table(VARIANT),
    "reference": lambda: reference_table(),
    "results": lambda: results_table(RESULTS_SCHEMA),
    "results-variant": lambda: results_table(VARIANT_RESULT),
    "results-equilibrium": lambda: results_table(EQUILIBRIUM_RESULT),
    "results-design": lambda: results_table(DESIGN_RESULT),
}

_GENERATED = re.compile(r"(<!-- BEGIN GENERATED: ([a-z-]+)[^\n]*-->\n)(.*?)"
                        r"(<!-- END GENERATED: \2 -->)", re.S)


def render_generated(text, tables):
    """``text`` (the docs) with every generated part replaced by its current rendering.

    A part sits between ``<!-- BEGIN GENERATED: <name> ... -->`` and
    ``<!-- END GENERATED: <name> -->``, ``<name>`` a key of ``tables`` (name: a function
    returning the part's text). The docs' parts, these tables and the ``results.json``
    example, are rendered by :mod:`sc_casadi.scenario.docs`.
    """
    def part(match):
        return match.group(1) + tables[match.group(2)]() + match.group(4)

    return _GENERATED.sub(part, text)


def generated_names(text):
    """The names of the generated parts in ``text``, in order."""
    return [m.group(2) for m in _GENERATED.finditer(text)]
