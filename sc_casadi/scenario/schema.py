"""The JSON Schema (Draft 2020-12) of scenario files: the one definition of the format.

:data:`SCENARIO_SCHEMA` is the single definition of the scenario format: every key is
typed, unknown keys are refused (``additionalProperties: false``), and every key carries a
``description`` that states its meaning, unit and default (also given as ``default``). From
it come the validation (``jsonschema``, messages in :mod:`.messages`), the defaults that
construction uses (:func:`default`; where the core defines a default, :func:`core_default`
reads it from there), and every key table of ``docs/scenario-format.md``
(:data:`~sc_casadi.scenario.reference.DOC_TABLES`, rewritten by
``python -m sc_casadi.scenario.docs --docs``; the tests
check that regenerating them changes nothing). Why JSON Schema dictionaries and not pydantic:
see "One definition of the format" in the docs.

:data:`~sc_casadi.scenario.results_schema.RESULTS_SCHEMA` documents ``results.json``
(:mod:`~sc_casadi.scenario.results_schema`); the Markdown tables of both are rendered by
:mod:`~sc_casadi.scenario.reference`.

Units: the toolbox is unit-agnostic, any consistent set works. The descriptions name the
quantity (``[length]``, ``[force]``, ...) and the SI unit it is in when the scenario's
``units`` are the defaults (m, N).

Export it with ``sc-casadi schema scenario`` (``sc-casadi schema spatial``: the spatial
format's, :data:`~sc_casadi.scenario.spatial.SPATIAL_SCENARIO_SCHEMA`; ``sc-casadi schema
results``: the results').
"""

import copy
import dataclasses
import inspect
import math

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
    "contact_refused",
    "contact_analyses",
    "mechanism_keys",
    "NAME_PATTERN",
    "SCENARIO_NAME_PATTERN",
    "KEY_PATH_PATTERN",
    "MAX_SWEEP_CASES",
    "MAX_VARIANTS",
    "MAX_TOTAL_CASES",
    "MAX_TOTAL_POSES",
    "MAX_ELEMENTS",
    "MAX_POINTS",
    "MAX_PATH_POINTS",
    "MIN_TOLERANCE",
    "MAX_SPAN",
    "SPAN_RULE",
    "is_span_key",
    "MAX_ANGLE_DEG",
    "MAX_ANGLE_RAD",
    "angle_item",
    "angle_schema",
    "angles_schema",
    "TOLERANCE_WITHOUT_AUTO",
    "AUTO_TOLERANCE_RULE",
    "ONE_GRAVITY",
    "tolerance_schema",
    "core_default",
    "default",
    "iter_keys",
    "number_schema",
    "positive_schema",
    "name_schema",
    "object_schema",
    "one_of_kinds",
    "BETWEEN",
    "SURFACE_FRAME",
    "SPRING",
]

DIALECT = "https://json-schema.org/draft/2020-12/schema"

# A unit label goes into the summary, the plots' axes and table.csv's header: not empty, and
# no control characters (a terminal escape, a newline would break the header's one line).
_LABEL = {"pattern": r"^[^\x00-\x1f\x7f-\x9f]+$",
          "x-pattern-message": "a unit label is the text of the summary's, the plots' and "
                               "table.csv's headers: give it as at least one printable "
                               "character, no control characters or line breaks (e.g. m, mm, "
                               "N, 'EI/L^2')"}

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
# The work of one file, from its sizes (scenario.loading.check_work): the equilibria of all
# its variants' analyses, and the poses they report (equilibria x (frames + points)).
MAX_TOTAL_CASES = 100_000
MAX_TOTAL_POSES = 1_000_000
# The size of one model (checked before the schema, scenario.loading): elements over all its
# chains (a 1000-flexure chain builds in under two seconds), and named points.
MAX_ELEMENTS = 5_000
MAX_POINTS = 2_000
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


def number_schema(description, **kw):
    """The schema of a number key with its description (and any further keywords)."""
    return {"type": "number", "description": description, **kw}


def positive_schema(description, **kw):
    """The schema of a number key that must be > 0."""
    return {"type": "number", "exclusiveMinimum": 0, "description": description, **kw}


# Load factors multiply the load values, which the model bounds by MAGNITUDE: a factor beyond
# it overflows the model's products (a 'load factor nan' at run time), so it is refused here.
def _factor(description, **kw):
    return {"type": "number", "minimum": -MAGNITUDE, "maximum": MAGNITUDE,
            "description": description, **kw}


def _positive_factor(description, **kw):
    return {"type": "number", "exclusiveMinimum": 0, "maximum": MAGNITUDE,
            "description": description, **kw}


#: The smallest accuracy tolerance a file may ask for: below it the answers at n and n + 2
#: terms differ by round-off and the pose integration's floor, not by truncation, so no n
#: meets it (n: auto would add terms to the limit and report it missed).
MIN_TOLERANCE = 1e-12


def tolerance_schema(description, **kw):
    """The schema of an accuracy tolerance (>= :data:`MIN_TOLERANCE`, at most 1)."""
    return {"type": "number", "minimum": MIN_TOLERANCE, "maximum": 1,
            "description": f"{description} From {MIN_TOLERANCE:g} (below it the estimate is "
                           f"round-off) to 1.", **kw}


#: What a flexure's tolerance does without ``n: auto`` (nothing: a variant may set a fixed n
#: over an ``n: auto`` flexure and keep its tolerance), in both formats' descriptions.
TOLERANCE_WITHOUT_AUTO = ("With a fixed n it has no effect, and results.json's warnings (and "
                          "sc-casadi validate) say so.")
#: Which tolerance ``n: auto`` refines to: the one every answer is then held to (the
#: scenario runner's ``tolerance``), in both formats' descriptions.
AUTO_TOLERANCE_RULE = ("n: auto refines to the tighter of the n: auto flexures' tolerance "
                       "and accuracy.tolerance, the one every answer is then held to. ")


#: The largest angle a file may give [degrees], either sign: an angle is carried to about
#: 1.1e-16 of its size, and beyond this (2,778 turns) its round-off, 1.9e-12 rad, passes the
#: smallest tolerance a file may ask for (:data:`MIN_TOLERANCE`); a pose needs the angle
#: modulo 360 only, a pin's rest angle a few turns at most.
MAX_ANGLE_DEG = 1_000_000
_ANGLE_RULE = (f"Within +-{MAX_ANGLE_DEG:g} degrees (beyond, its round-off passes "
               f"{MIN_TOLERANCE:g} rad).")
_ANGLE_FIX = (f"an angle beyond {MAX_ANGLE_DEG:g} degrees ({MAX_ANGLE_DEG / 360:,.0f} turns) "
              f"carries a round-off above {MIN_TOLERANCE:g} rad: write it modulo 360 (a "
              f"mistyped exponent?)")


#: The same bound in radians: a joint's start coordinate (``initial``: a pin's angle, a
#: flexure's curvature coefficients, each a turn angle) and a perturbation's amplitude.
MAX_ANGLE_RAD = MAX_ANGLE_DEG * math.pi / 180
_ANGLE_RAD_RULE = (f"Within +-{MAX_ANGLE_RAD:.0f} rad ({MAX_ANGLE_DEG:g} degrees: beyond, "
                   f"its round-off passes {MIN_TOLERANCE:g} rad).")
_ANGLE_RAD_FIX = (f"a coordinate beyond {MAX_ANGLE_RAD:.0f} rad ({MAX_ANGLE_DEG / 360:,.0f} "
                  f"turns) carries a round-off above {MIN_TOLERANCE:g} rad: give a start "
                  f"within a few turns (a mistyped exponent?)")


def angle_item(unit="deg"):
    """The schema of one angle in degrees (``unit="rad"``: in radians), within
    +-:data:`MAX_ANGLE_DEG` degrees (an item of a list of angles, such as a spatial base's
    rpy_deg, or of a joint's start coordinates)."""
    if unit == "rad":
        return {"type": "number", "minimum": -MAX_ANGLE_RAD, "maximum": MAX_ANGLE_RAD,
                "x-range-fix": _ANGLE_RAD_FIX}
    return {"type": "number", "minimum": -MAX_ANGLE_DEG, "maximum": MAX_ANGLE_DEG,
            "x-range-fix": _ANGLE_FIX}


def angle_schema(description, **kw):
    """The schema of an angle key in degrees: :func:`angle_item` with its description, which
    states the bound. Every ``*_deg`` key of both formats is one (or a list of them)."""
    return {**angle_item(), "description": f"{description} {_ANGLE_RULE}", **kw}


def angles_schema(description, count, **kw):
    """The schema of a list of ``count`` angles in degrees (:func:`angle_item` each)."""
    return {"type": "array", "items": angle_item(), "minItems": count, "maxItems": count,
            "description": f"{description} Each {_ANGLE_RULE[0].lower()}{_ANGLE_RULE[1:]}",
            **kw}


#: The largest position or length a model may give, as a multiple of its shortest flexure's
#: length: world coordinates carry a round-off of 1.1e-16 of their size, so beyond this the
#: round-off of the poses passes 1.1e-10 of that flexure's length (whose deflection the
#: accuracy tolerance measures, down to MIN_TOLERANCE of the mechanism's length).
MAX_SPAN = 1e6
#: The keys whose description marks a length and that are not positions or lengths of the
#: mechanism's geometry: a flexure's section (its slenderness is warned about, not refused).
SECTION_KEYS = ("width", "thickness", "c")
SPAN_RULE = (f"Every position and length of the model (the base's origin, element lengths "
             f"and dh offsets, centres of mass, points, springs' rest lengths, surfaces; not "
             f"a section's width or thickness) is at most {MAX_SPAN:g} times its shortest "
             f"flexure's length in size (without flexures: its shortest link's): beyond, the "
             f"round-off of the poses passes {MAX_SPAN * 1.1e-16:.2g} of that flexure's "
             f"length.")


def is_span_key(key, sub):
    """Whether the key ``key`` with schema ``sub`` gives a position or a length of the
    mechanism's geometry (its description's unit ``[length, m]``, not a section's):
    the quantities :data:`SPAN_RULE` bounds."""
    return "[length, m]" in sub.get("description", "") and key not in SECTION_KEYS


def _integer(description, lo, hi, **kw):
    return {"type": "integer", "minimum": lo, "maximum": hi, "description": description, **kw}


def name_schema(description, **kw):
    """The schema of a name key (letters, digits, '_' and '-', :data:`NAME_PATTERN`)."""
    return {"type": "string", "pattern": NAME_PATTERN, "description": description, **kw}


def _xy(description):
    return {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": description,
    }


def object_schema(description, properties, required=(), **kw):
    """The schema of a mapping with exactly the keys ``properties`` (``required`` needed)."""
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


def one_of_kinds(description, kinds, what, *, nullable_options=False):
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


# The fragments' builders under the short names this module's definitions use.
_number, _positive, _name = number_schema, positive_schema, name_schema
_object, _one_of_kinds = object_schema, one_of_kinds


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
            "if": {"type": "string"}, "then": {"enum": ["auto"], "x-enum-hint": (
                f"or a whole number of terms, 1 to {MAX_TERMS}")},
            "default": _FLEXURE_N,
            "description": (
                f"Number of smooth-curvature parameters (Legendre terms of the curvature), "
                f"dimensionless, 1 to {MAX_TERMS}; n = 1 is a constant-curvature arc; or "
                f"'auto': start at {_FLEXURE_N} and add two terms at a time, per flexure, "
                f"until the truncation estimate (positions, angles and the peak stress) "
                f"meets the flexure's tolerance, never beyond {MAX_AUTO_TERMS} terms "
                f"({MAX_AUTO_TERMS - (MAX_AUTO_TERMS - _FLEXURE_N) % 2} from "
                f"{_FLEXURE_N}); where that is not enough the accuracy entry says so "
                f"(within_tolerance false, a warning). A flexure split at points along "
                f"it has n terms per stretch. Default {_FLEXURE_N}. Used by model "
                f"smooth_curvature only."),
        },
        "tolerance": tolerance_schema(
            f"With n: auto, the accuracy to reach [dimensionless]: the estimated error of the "
            f"flexure's tip position as a fraction of its length, of its tip angle in "
            f"rad and of its peak stress (relative), and of every point, as a fraction of "
            f"the mechanism's length, each with the estimate's factor 2 as a margin. Default "
            f"{DEFAULT_TOLERANCE:g}. " + AUTO_TOLERANCE_RULE + TOLERANCE_WITHOUT_AUTO,
            default=DEFAULT_TOLERANCE),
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
            "turns). Where n is raised (the truncation estimate's n + 2, n: auto, a design's "
            "refinement) they are kept while at least the new n's default, else raised to "
            "it. Used by model smooth_curvature only.",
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
        "angle_deg": angle_schema(f"Fixed turn of the end frame relative to the link's axis "
                             f"[degrees], counter-clockwise positive. Default {_LINK_ANGLE}.",
                             default=_LINK_ANGLE),
        "mass": {"type": "number", "minimum": 0, "default": _LINK_MASS,
                 "description": f"Mass of the link [mass, kg]; >= 0. Default {_LINK_MASS}. "
                                f"Used by a gravity load only."},
        "com": _xy("Centre of mass [x, y] in the link's proximal frame [length, m]. Default "
                   "the link's middle [length / 2, 0]. Needs mass."),
    },
    required=["length"],
)
#: The error of a centre of mass without a mass (planar and spatial links).
_COM_NEEDS_MASS = ("com places the link's mass, and the link has none (mass defaults to "
                  f"{_LINK_MASS}, and gravity loads masses only), so com would be read by "
                  "nothing: give mass beside com, or remove com")
# com without mass is read by nothing (messages.py words the error from "x-dependent-message").
LINK["dependentSchemas"] = {"com": {"required": ["mass"]}}
LINK["x-dependent-message"] = {"com": _COM_NEEDS_MASS}

PIN = _object(
    "A revolute joint with one coordinate, its angle [rad], and an optional torsional spring "
    "U = stiffness * (angle - rest_angle)^2 / 2. Without a spring a pin is free: load it or "
    "the equilibrium is neutrally stable; moments alone beyond it have no equilibrium.",
    {
        "name": _name(_element_name),
        "stiffness": {
            "type": "number",
            "minimum": 0,
            "default": _PIN_STIFFNESS,
            "description": f"Torsional spring constant [force*length/rad, N m/rad]; >= 0. "
                           f"Default {_PIN_STIFFNESS} (free pin).",
        },
        "rest_angle_deg": angle_schema(f"Angle at which the spring is relaxed, and the unloaded "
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
    "Pose of the base frame in the world. Default: the origin, x axis along +x. Its origin "
    f"is at most {MAX_SPAN:g} times the shortest flexure's length from the world's (see "
    "model).",
    {
        "x": _number("Base origin x [length, m]. Default 0.", default=0),
        "y": _number("Base origin y [length, m]. Default 0.", default=0),
        "angle_deg": angle_schema("Direction of the base x axis [degrees], counter-clockwise from "
                             "world +x. Default 0.", default=0),
    },
)

_CHAIN = {
    "type": "array",
    "minItems": 1,
    "maxItems": MAX_ELEMENTS,
    "items": ELEMENT,
    "description": f"The elements, base to tip, one per item. Required; at least one, at "
                   f"most {MAX_ELEMENTS:,} over all chains.",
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

BETWEEN = {"type": "array", "items": {"type": "string"}, "minItems": 2, "maxItems": 2,
            "description": "The two point names it joins [a, b], on two bodies that a flexure "
                           "or a pin lets move relative to each other (two points of one "
                           "rigid body are refused: their distance never changes). Required."}

SPRING = _object(
    "A linear spring between two points, U = stiffness * (distance - rest_length)^2 / 2; "
    "part of the elastic energy (not scaled by the load factor).",
    {
        "name": _name("Names the spring. Default 'spring_<index>'."),
        "between": BETWEEN,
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
        "between": BETWEEN,
        "kind": {"type": "string", "enum": list(CLOSURE_KINDS), "default": "pin",
                 "description": "pin, weld, slider, guide or angle. Default pin."},
        "angle_deg": angle_schema("For weld, guide and angle: the kept angle of a's frame minus "
                             "b's [degrees]. Default 0.", default=0),
    },
    required=["between"],
)

SURFACE_FRAME = {"type": "string", "default": "base",
                  "description": "The frame the surface is fixed in (its coordinates are "
                                 "local to it). Default 'base'."}

CIRCLE = _object(
    "A rigid disc (a round object): the point stays outside it.",
    {
        "center": _xy("Centre [x, y] in the surface's frame [length, m]. Required."),
        "radius": _positive("Radius [length, m]; > 0. Required."),
        "frame": SURFACE_FRAME,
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
        "frame": SURFACE_FRAME,
    },
    required=["through", "normal"],
)

POLYGON = _object(
    "A rigid convex polygon (an object with corners and faces): the point, or every section "
    "of the strip, stays outside it.",
    {
        "vertices": {"type": "array", "items": _xy("A vertex [x, y] [length, m]."),
                     "minItems": 3, "maxItems": 64,
                     "description": "Its corners [[x, y], ...] counter-clockwise in the "
                                    "surface's frame, convex [length, m]. Required."},
        "frame": SURFACE_FRAME,
    },
    required=["vertices"],
)

_SURFACES = ("circle", "half_plane", "polygon")
CONTACT = _object(
    "Unilateral frictionless contact with a rigid surface (exactly one of circle, half_plane "
    "or polygon), of one point (point: an inequality constraint of the energy minimum; its "
    "normal force, gap and whether it is active are reported under reactions) or of a whole "
    "strip (flexure: every section of its centre line stays outside; the solver finds where "
    "it touches, splits it there into pieces each with its own series and solves for the "
    "boundaries; reported under contacts: active, force, regions, forces, gap).",
    {
        "name": _name("Names the contact in results (reactions, contacts). Default "
                      "'contact_<index>'."),
        "point": {"type": "string", "description": "The point that touches. Give point or "
                                                   "flexure."},
        "flexure": {"type": "string", "description": "A smooth-curvature flexure every "
                                                     "section of which stays outside, or a "
                                                     "rigid link whose centre line does. "
                                                     "Several contacts may name one flexure "
                                                     "(a strip between two bodies), their "
                                                     "surfaces fixed in one frame. Give "
                                                     "point or flexure. The model then runs the "
                                                     "equilibrium, sweep (each step from "
                                                     "the last: its contact_path), "
                                                     "stiffness (region ends held, point "
                                                     "contacts sliding) "
                                                     "and design (variables for goals "
                                                     "on the contact: "
                                                     "contacts.NAME.separation, ...) "
                                                     "analyses. The strip may start "
                                                     "inside the surface (the solve "
                                                     "pushes it out: an object indenting "
                                                     "a finger), but not with its clamp "
                                                     "inside a surface fixed on the "
                                                     "clamp's own body; a link must start "
                                                     "outside or touching."},
        "stations": _integer("With flexure: the points of the first, plain solve that keep "
                             "the strip outside (the answer is then refined). Default 32.",
                             4, 2000, default=32),
        "circle": CIRCLE,
        "half_plane": HALF_PLANE,
        "polygon": POLYGON,
    },
    allOf=[
        {"oneOf": [{"required": [s], "not": {"anyOf": [{"required": [o]} for o in _SURFACES
                                                        if o != s]}} for s in _SURFACES],
         "x-oneOf-message": "give the surface as exactly one of circle, half_plane or "
                            "polygon"},
        {"oneOf": [{"required": ["point"], "not": {"required": ["flexure"]}},
                   {"required": ["flexure"], "not": {"required": ["point"]}}],
         "x-oneOf-message": "name exactly one of point (a point contact) or flexure (the "
                            "whole strip)"},
    ],
)
# stations are a contact along a flexure's only: given to a point contact they would be read
# by nothing (messages.py words the error from "x-dependent-message").
CONTACT["dependentSchemas"] = {"stations": {"required": ["flexure"]}}
CONTACT["x-dependent-message"] = {
    "stations": "stations are the check points of a contact along a flexure (flexure: NAME); "
                "a point contact has none: remove stations, or name the whole strip with "
                "flexure: instead of point:"}
# The spatial format's surfaces in a planar contact: the planar surface to write instead.
CONTACT["x-other-space"] = {
    "sphere": "a planar model's round body is a circle: write circle: {center: [x, y], "
              "radius: r} (or write space: spatial under model for a 3-D model)",
    "plane": "a planar model's flat stop is a half-plane: write half_plane: {through: [x, y], "
             "normal: [nx, ny]} (or write space: spatial under model for a 3-D model)"}

# A model key marked so makes the model a mechanism (a tree, springs, closures, contacts): the
# builder builds a Mechanism when any is given, a Chain otherwise (mechanism_keys).
_MECHANISM = "x-mechanism"

MODEL = _object(
    "The mechanism: a serial chain of elements from a fixed base and named points; "
    "optionally branches (a tree), springs, closures (closed loops) and contacts. " + SPAN_RULE,
    {
        "space": {"type": "string", "enum": ["planar", "spatial"], "default": "planar",
                  "description": "'planar' (this format, default) or 'spatial': every frame "
                                 "a pose in SE(3), with the spatial elements, points and "
                                 "loads of the spatial format."},
        "base": BASE,
        "chain": _CHAIN,
        "branches": {"type": "array", "items": BRANCH, _MECHANISM: True,
                     "description": "Further chains mounted on frames (a palm with "
                                    "fingers). Default none."},
        "springs": {"type": "array", "items": SPRING, _MECHANISM: True,
                    "description": "Linear springs between points. Default none."},
        "closures": {"type": "array", "items": CLOSURE, _MECHANISM: True,
                     "description": "Loop-closure constraints between points (parallel "
                                    "stages, four-bars, pinned or guided ends). Default none."},
        "contacts": {"type": "array", "items": CONTACT, _MECHANISM: True,
                     "description": "Contacts of points or whole flexures with rigid circles, "
                                    "half-planes or convex polygons (a grasped object, a "
                                    "floor, a mandrel). Default none."},
        "points": {
            "type": ["object", "null"],
            "description": f"Named points, each fixed in one frame (name: {{frame, at}}), at "
                           f"most {MAX_POINTS:,}. Point names: letters, digits, '_' and '-'. "
                           f"Default: none (an empty 'points:' is the same).",
            "propertyNames": {"pattern": NAME_PATTERN},
            "maxProperties": MAX_POINTS,
            "additionalProperties": POINT,
            "default": {},
        },
    },
    required=["chain"],
)


def mechanism_keys(model=None):
    """The keys of the model fragment ``model`` (default :data:`MODEL`; the spatial one
    reads the same fragments) that make a model a mechanism: those marked
    ``"x-mechanism"``.

    >>> mechanism_keys()
    ('branches', 'springs', 'closures', 'contacts')
    """
    return tuple(k for k, f in (MODEL if model is None else model)["properties"].items()
                 if f.get(_MECHANISM))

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

#: The rule of the gravity load, in both formats' descriptions (checked by the builder).
ONE_GRAVITY = ("At most one gravity load: a second is refused (two would add up, which a "
               "file that gives two rarely means; give their sum as one g).")

GRAVITY = _object(
    "Uniform gravity on every mass: links with mass, flexures with mass_per_length. "
    + ONE_GRAVITY,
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

# The contact solver loads a model with contacts along flexures from rest (a sweep each step
# from the last): an analysis option marked so (where the solver starts, how it steps the
# load) is refused there, and an analysis kind marked _WITH_CONTACTS runs there
# (contact_analyses, contact_refused).
_NOT_WITH_CONTACTS, _WITH_CONTACTS = "x-not-with-contacts", "x-with-contacts"

_INITIAL = {
    "type": "object",
    _NOT_WITH_CONTACTS: True,
    "description": (
        "Start guess of the solver per joint name: a flexure's coordinates (smooth_curvature: "
        "its n curvature coefficients, dimensionless, q_0 being the tip angle [rad]; discrete: "
        "its segment angles [rad]; prbm: its pin angle [rad]) or a pin's angle [rad] (a "
        "number or a one-item list). Joints not named start at rest. With initial and no "
        "load_steps the solver starts there at full load. Default: none (load from rest)."
    ),
    "propertyNames": {"pattern": NAME_PATTERN},
    "additionalProperties": {
        **angle_item("rad"),  # a bare number, or each item of a list
        "type": ["array", "number"],
        "items": angle_item("rad"),
        "minItems": 1,
        "description": "The coordinates of the joint <name> (a flexure or pin name): as many "
                       "numbers as it has coordinates (smooth_curvature: n; discrete: "
                       "segments; prbm and pins: 1, which may be given as a bare number). "
                       f"Each {_ANGLE_RAD_RULE[0].lower()}{_ANGLE_RAD_RULE[1:]}",
    },
}
_LOAD_STEPS = dict(_integer(
    f"Number of equal load increments from rest (or from initial) to the load factor, 1 to "
    f"{MAX_STEPS}. Default: adaptive load stepping from rest, or a single solve at full load "
    f"when initial is given.",
    1, MAX_STEPS,
), **{_NOT_WITH_CONTACTS: True})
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
        "amplitude": {**angle_item("rad"), "default": _PERTURBATION_AMPLITUDE, "description": (
            f"The largest joint coordinate of the displacement [rad]; its sign picks the "
            f"direction along the mode. {_ANGLE_RAD_RULE} Default "
            f"{_PERTURBATION_AMPLITUDE}.")},
    },
    **{_NOT_WITH_CONTACTS: True},
)

EQUILIBRIUM = _object(
    "Static equilibrium under the loads: by default the stable configuration reached from the "
    "unloaded mechanism as the loads grow. Write 'equilibrium: {}' (or 'equilibrium:') for the "
    "defaults.",
    {"initial": _INITIAL, "perturbation": _PERTURBATION, "load_steps": _LOAD_STEPS,
     "load_factor": _LOAD_FACTOR},
    **{_WITH_CONTACTS: True},
)

STIFFNESS = _object(
    "Tangent stiffness at the equilibrium (solved as by 'equilibrium' with the same initial, "
    "load_steps and load_factor): the joint-space Hessian of the total potential and the "
    "Cartesian stiffness and compliance of a point or frame (x, y, angle).",
    {
        "at": {
            "type": ["string", "null"],
            "description": "The point or frame (a point if both have the name) whose "
                           "Cartesian stiffness is reported, on a moving body (not the base "
                           "or one fixed to it). Default: the last frame of the chain (its "
                           "distal end).",
        },
        "initial": _INITIAL,
        "load_steps": _LOAD_STEPS,
        "load_factor": _LOAD_FACTOR,
    },
    **{_WITH_CONTACTS: True},
)

BUCKLING_PATH = _object(
    "Also follow the equilibrium path of the scaled loads from rest to max_factor "
    "(buckling_path): how the lowest stiffness eigenvalue falls, where the path bifurcates, "
    "and the stable post-buckled branch past it; with closures the eigenvalues are those of "
    "the Hessian of the Lagrangian on the motions the closures allow (contacts are refused).",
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
    **{_WITH_CONTACTS: True},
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
            ".x_angle, .y_angle off it), or a variable's key path. With contacts along "
            "flexures (model.contacts[].flexure) the goals of a contact NAME: "
            "contacts.NAME.separation (the arc length where the strip leaves the surface for "
            "good) and .contact_length [length], .wrap_angle [rad] and .wrap_angle_deg (the "
            "angle the strip turns on the surface), .resultant (the surface's resultant "
            "force) and .peak_force (the largest concentrated contact force) [force]; beside "
            "them points.NAME.x|y|angle_deg, frames.NAME.x|y|angle_deg and "
            "flexures.FLEXURE.max_stress|max_curvature|max_strain of the contact "
            "equilibrium. Required.")},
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
    "design from rest. With contacts along flexures the design meets its targets with a "
    "value on contact equilibria (each a contact solve of every load case, started from the "
    "last), every variable with finite min and max: one variable for one value in one case "
    "by regula falsi (the bounds must bracket the goal), otherwise by a bounded "
    "Levenberg-Marquardt iteration on the misses over their allowed changes with a "
    "forward-difference Jacobian (the closest design in least squares, unreachable, where "
    "the goals cannot all be met), each met to a hundredth of its allowed change; its other "
    "targets min/max held at the answer, no minimize, fit or stability_margin; verified as "
    "a contact equilibrium and again with n + 2 terms (n raised while not accurate).",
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
        "cases": {"type": "array", "items": _factor("A load factor (dimensionless)."),
                  "minItems": 1,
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
# A model with contacts along flexures is designed on contact equilibria
# (analysis/design/contact.py).
DESIGN[_WITH_CONTACTS] = True
# A path on a mechanism with contacts is refused (checked only where a path is asked for,
# so that validating a buckling analysis about rest imports no analysis code).
BUCKLING["properties"]["path"]["x-check"] = True

ANALYSIS = _one_of_kinds(
    "One analysis: a mapping with exactly one key, the analysis kind (equilibrium, stiffness, "
    "buckling, sweep or design), whose value holds its options ({} or nothing for the "
    "defaults).",
    {"equilibrium": EQUILIBRIUM, "stiffness": STIFFNESS, "buckling": BUCKLING, "sweep": SWEEP,
     "design": DESIGN},
    "analysis",
    nullable_options=True,
)



def contact_analyses():
    """The analysis kinds a model with a contact along a flexure runs, each loaded by the
    contact solver: those whose fragment is marked ``"x-with-contacts"``.

    >>> contact_analyses()
    ('equilibrium', 'stiffness', 'sweep', 'design')
    """
    return tuple(k for k, f in ANALYSIS["properties"].items() if f.get(_WITH_CONTACTS))


def contact_refused(kind):
    """The options of the analysis ``kind`` that a model with contacts along flexures refuses
    (its fragment's options marked ``"x-not-with-contacts"``: where the solver starts, how
    it steps the load; the contact solver loads from rest).

    >>> contact_refused("equilibrium"), contact_refused("sweep")
    (('initial', 'perturbation', 'load_steps'), ('initial',))
    """
    return tuple(k for k, f in ANALYSIS["properties"][kind]["properties"].items()
                 if f.get(_NOT_WITH_CONTACTS))


def has_check(kind, options=()):
    """Whether the analysis ``kind`` with the given ``options`` (their names) checks more at
    validation than the schema says: its fragment's ``"x-check"``, or that of one of the
    options given (the check is its ``AnalysisKind.check``).

    >>> has_check("design"), has_check("buckling"), has_check("buckling", ["path"])
    (True, False, True)
    """
    fragment = ANALYSIS["properties"].get(kind) or {}
    props = fragment.get("properties", {})
    return bool(fragment.get("x-check")) or any(
        (props.get(name) or {}).get("x-check") for name in options)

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
                           "description": "Length unit label (printable text). Default 'm'.",
                           **_LABEL},
                "force": {"type": "string", "maxLength": 16, "default": "N",
                          "description": "Force unit label (printable text). Default 'N'.",
                          **_LABEL},
            },
        ),
        "model": MODEL,
        "accuracy": _object(
            "The truncation estimate of every equilibrium (also of each sweep case): the "
            "answer solved again with n + 2 terms in every smooth-curvature flexure and "
            "twice the segments of every discrete one (no estimate with a PRBM flexure); "
            "results.json reports the difference per flexure and per point, and a warning "
            "when it exceeds the tolerance.",
            {
                "estimate": {"type": "boolean", "default": True,
                             "description": "Compute the estimate. Default true."},
                "tolerance": tolerance_schema(
                    f"The estimate's tolerance [dimensionless]: positions as a fraction of "
                    f"the mechanism's length, angles in rad, peak stresses relative; within "
                    f"it when twice each estimate is. Default {DEFAULT_TOLERANCE:g}. With "
                    f"n: auto flexures the answers are held to the tighter of it and their "
                    f"tolerance, the one n: auto refines to.",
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
                                   "by IPOPT) where it applies: no contacts (closures and "
                                   "free pins are mapped), not a spatial model (mapped with "
                                   "'batch': its kernel is slower than the single solve "
                                   "until its Hessian is cheaper), not a long chain, no "
                                   "--shapes; "
                                   "fewer cases, "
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
                           f"each. 1 to {MAX_VARIANTS} (a grid: the product of its value "
                           f"counts), and at most {MAX_TOTAL_CASES:,} equilibria in all "
                           f"(variants x the cases of their analyses) reporting at most "
                           f"{MAX_TOTAL_POSES:,} poses (x their frames and points). Default: "
                           f"none (the file runs once, as written).",
        },
    },
}


# -- iteration and the defaults ---------------------------------------------------------------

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


_DEFAULTS = {p: sub["default"] for p, sub in iter_keys() if "default" in sub}
