"""The JSON Schema (Draft 2020-12) of ``results.json``: what a run writes.

:data:`RESULTS_SCHEMA` documents ``results.json``. Result entries may gain keys in later
versions, so they allow additional properties; the documented ones are required. Each
analysis kind's entry (``EQUILIBRIUM_RESULT``, ``STIFFNESS_RESULT``, ...) is the kind's
``result_schema`` (:mod:`sc_casadi.scenario.analyses`). Export it with
``sc-casadi schema results``.
"""

from .schema import DIALECT

__all__ = ["RESULTS_SCHEMA", "VARIANT_RESULT", "EQUILIBRIUM_RESULT", "STIFFNESS_RESULT",
           "DESIGN_RESULT", "PATH_RESULT", "BUCKLING_RESULT", "SWEEP_RESULT",
           "CRITICAL_POINT_RESULT", "SOLVE_PATH", "GRID_RESULT"]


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


def _described(base, **descriptions):
    """``{key: base with its description}`` of several keys of one type."""
    return {key: dict(base, description=text) for key, text in descriptions.items()}


def _list(items, description):
    """An array of ``items``."""
    return {"type": "array", "items": items, "description": description}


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

# The flexures n: auto refined, as solved (scenario/analyses/equilibrium.py: n_auto_entry).
_N_AUTO = {
    "type": "object",
    "description": (
        "Only with n: auto, where it refined a flexure: per such flexure the fields of the "
        "model solved that differ from the scenario's, n (per stretch; a spatial "
        "flexure's [twist, y, z]), a spatial flexure's Magnus steps where n: auto raised "
        "them, a planar flexure's quadrature_nodes where they were raised to its n's "
        "default (null). The figures are drawn with these flexures."),
    "additionalProperties": {"type": "object"},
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
        "load_factor": dict(_NUM, description="The load factor solved at; for a solve "
                                              "that stopped short, the one it reached."),
        "requested_load_factor": dict(_NUM, description=(
            "Only for a failed solve: the load factor asked for (load_factor is where it "
            "stopped, the poses those of that configuration, not an equilibrium).")),
        "likely_cause": {"type": "string", "description": (
            "Only for a failed solve: why it stopped, when something points to it (the load "
            "pattern's first critical load factor near or below where the path stalled).")},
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
            "again with n + 2 terms in every smooth-curvature flexure and twice the segments "
            "of every discrete one (with a discrete flexure every change is doubled: its "
            "error falls as 1/N^2, its peak stress's as 1/N). A PRBM flexure has no "
            "refinement: no estimate is taken (converged false, within_tolerance false, the "
            "message says so), nor for a flexure that cannot be refined (n near its most, "
            "more than half the most segments) nor for a discrete flexure with a point "
            "along it (its error there changes irregularly with the segments); a mechanism "
            "without a flexure is exact (every error zero). converged (the refined solve "
            "succeeded), method (what was compared: n against n + 2 terms, N against 2N "
            "segments with every change times SEGMENT_EXTRAPOLATION = 2, both in a mixed "
            "mechanism, naming its flexures, or none where no estimate is taken), "
            "tolerance, within_tolerance (positions, angles, "
            "stresses and reactions all within the tolerance), max_position [length] and "
            "max_angle_deg "
            "over every pose the entry reports (its points and its frames), max_stress (the "
            "largest relative error of a flexure's peak "
            "stress: relative to its peak or, in a flexure the loads leave nearly straight, "
            "to the stress they would cause in it), max_reaction (the largest relative error "
            "of a reaction, over reactions), flexures (per refined flexure: n (per "
            "stretch; of a discrete flexure its segments), tip_position, tip_angle_deg: "
            "its own tip in its own base frame; "
            "max_stress: the relative error of its peak curvature, strain and stress, "
            "relative as above; at_s: the change of the peak's "
            "arc length over its length, reported, not held to the tolerance), points (per "
            "point: position, angle_deg), frames (per frame, the same: a frame's name may "
            "also be a point's), reactions (per entry of the equilibrium's reactions: force, "
            "moment and, of a contact, normal_force: the change of each with n + 2, a force's "
            "over the mechanism's force scale F_ref, a moment's over F_ref times its "
            "characteristic length L_c; F_ref is the largest of the applied forces' "
            "magnitudes and tendon tensions, the mechanism's weight, the applied moments over "
            "L_c, the reactions' forces and moments over L_c (and the contact resultants), "
            "at least 1e-9 of the largest EI / L^2 of a flexure; empty without closures or "
            "contacts) and message. Above the tolerance, events says so. "
            "With contacts along flexures: max_position (over the mechanism's length, frames "
            "and points), max_angle_deg, max_boundary (the largest move of a contact region "
            "end, over its flexure's length), max_force (of a contact resultant, relative to "
            "the largest), max_stress and max_reaction with reactions (as above), every one "
            "of them held to the tolerance the same "
            "way (2 x each estimate), with the region ends solved anew at n + 2; with a "
            "discrete or PRBM flexure no estimate is taken (the refined contact solve gives "
            "the smooth-curvature flexures two terms more only).")},
        "n_auto": _N_AUTO,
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
                           "force [fx, fy] [N] and moment [N m] it applies there (a "
                           "spatial model's: force [fx, fy, fz] and moment [mx, my, mz], "
                           "world axes; from the solve's multipliers), multipliers, and "
                           "for a contact gap "
                           "[length], normal_force (>= 0) and active (touching).",
            "additionalProperties": {"type": "object"},
        },
        "contacts": {
            "type": "object",
            "description": (
                "Only for a model with contacts along flexures: per contact active, force "
                "[fx, fy] (the resultant the surface exerts on the strip [force]), regions "
                "(from_s, to_s [length]: arc lengths in contact; equal for a point contact; "
                "a region with a load on it is given as the two stretches the load splits "
                "it into, the tension jumping there and the surface's concentrated force "
                "under the load), "
                "forces (s [length], force [fx, fy], kind concentrated or distributed, and "
                "for a distributed pressure its value [force/length] given as forces at Gauss "
                "points of its region; their sum is the resultant), gap (the smallest "
                "distance of the strip from the surface [length], 0 when touching), tension "
                "(the axial force along each contact region [force]), method (split or "
                "plain) and penetration (the deepest the strip enters the surface between "
                "checks, over the flexure's length). A contact of a link (element: link) "
                "gives its pushes at arc lengths along the link, no tension; contacts naming "
                "one flexure each give the forces and regions of their own body."),
            "additionalProperties": {"type": "object"},
        },
        "layouts": {
            "type": "object",
            "description": "Only with contacts along flexures: per contact the pieces the "
                           "strip is split into (kind free or contact, from_s, to_s).",
            "additionalProperties": {"type": "array"},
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
        "equilibrium": {"type": "object", "description": (
            "Summary of the equilibrium the stiffness is taken at: converged, stable, "
            "energy, load_factor, message, q and, with n: auto, n_auto (as an equilibrium "
            "entry's).")},
        "layout_held": {"type": "boolean", "description": (
            "Only for a model with contacts along flexures: true, the stiffness of the "
            "contact equilibrium path with the region ends held (fixed in arc length: equal "
            "to the stiffness with the regions moving, to the truncation error) and the "
            "point contacts free to slide (the joint stiffness is the held layout's, in the "
            "split strip's coordinates; analysis/contact_stiffness.py).")},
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
            "Every target met within its tolerance at an accurate, stable equilibrium: "
            "loading the optimal design from rest lands on the optimiser's equilibrium, "
            "stable (and with the margin), and its truncation estimate and every target's "
            "meet the tolerance (accuracy).")},
        "stable": {"type": "boolean", "description": "That equilibrium is stable."},
        "status": {"type": "string", "description": "ok, unstable or failed."},
        "reachable": {"type": "boolean", "description": (
            "False when the value targets cannot all be met and the design is the closest "
            "in least squares (then not verified, and the message lists each miss).")},
        "accuracy": {"type": "object", "description": (
            "Whether the optimum is accurate at its n: tolerance, within_tolerance, n (each "
            "smooth flexure's terms at the end), segments (with discrete flexures: each "
            "one's segments at the end), refinements (how often the flexures whose estimate "
            "was above the tolerance were refined -- a smooth one's n raised by two, a "
            "discrete one's segments doubled -- and the design optimised again from the last "
            "optimum) and targets (per target "
            "its quantity, cases, the estimate of each case -- the change of the quantity "
            "from n to n + 2 -- the allowed change and within_tolerance).")},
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
        **_described(_NUM, critical_load_factor="Smallest positive critical factor, null if "
                                                "none."),
        **_described(_NUM_LIST, load_factors="Positive critical factors, ascending.",
                     negative_load_factors="Critical factors of the reversed loads.",
                     eigenvalue_load_factors="All eigenvalues of the pencil."),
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
                   "'ipopt' (solver.method: ipopt), for a grid, 'per-variant', or, for a "
                   "model with contacts along flexures, 'contact' (the contact solver, each "
                   "step from the last); note "
                   "(why not the batch path, or why its kernel is not compiled; empty "
                   "otherwise), backend ('compiled' or 'vm'; null for IPOPT) and fallback "
                   "(the cases, or variants, that the kernel did not pass and IPOPT solved: "
                   "a sweep's from its first failure on).",
    "properties": {
        "method": {"type": "string",
                   "enum": ["batch", "single", "ipopt", "per-variant", "contact"],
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
        "load_factors": _list(_NUM, "The load factors."),
        "cases": _list(EQUILIBRIUM_RESULT, "One equilibrium per load factor."),
        "n_auto": dict(_N_AUTO, description=(
            "Only with n: auto, where it refined a flexure: the flexures every case was "
            "solved with (those the largest load factor needs), as an equilibrium "
            "entry's n_auto.")),
        "likely_cause": {"type": "string", "description": (
            "Only for a sweep whose path stopped: why, when something points to it (the load "
            "pattern's first critical load factor between the last case answered and the "
            "first that failed).")},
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
        "contact_path": {
            "type": "object",
            "description": (
                "Only for a model with contacts along flexures: per contact, one value per "
                "case (null where the case failed): load_factor, active, force (the "
                "resultant on the strip, [fx, fy] [force]), magnitude (its length [force]), "
                "regions (each region's [from_s, to_s] [length]; equal for a point contact) "
                "and contact_length (the arc length in contact [length])."),
            "additionalProperties": {"type": "object"},
        },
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
        "warnings": {"type": "array", "items": {"type": "string"},
                     "description": "Only when there are any: answers outside the model's "
                                    "range, each naming its key path or analysis (a section "
                                    "that is not slender, length / thickness below 5, the "
                                    "mark of a unit slip; a bending strain above 5 %; a "
                                    "flexure tolerance that has no effect, its n fixed, "
                                    "not auto)."},
        "tables": {"type": "array", "items": {"type": "string"},
                   "description": "The CSV tables of the studies written beside results.json "
                                  "(a sweep's, a grid's, a design's cases, one row each; "
                                  "table.csv, or one file per study; names, sorted)."},
    },
}
