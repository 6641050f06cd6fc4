"""Names and units of key paths: a scenario key (``model.chain[2].flexure.thickness``) read
from the format's definition (:data:`~sc_casadi.scenario.schema.SCENARIO_SCHEMA`, whose
descriptions state each key's quantity as ``[force/length^2, Pa]``), and a results.json
quantity (``points.pad.x``, ``flexures.distal.max_stress``, ``cartesian_stiffness[1][1]``)
from the table of reported quantities below. The tables (``table.csv``), the grid's heat map
and the plots label their columns and axes with them.

A dimension is written in the format's words (``length``, ``force*length``,
``force/length^2``, ``deg``, ``rad``, ``-`` for a dimensionless number) and rendered in the
scenario's unit labels by :func:`unit_text` (``N/m^2`` is written ``Pa`` for the default
units).

Examples
--------
>>> units = {"length": "m", "force": "N"}
>>> scenario_quantity("model.chain[2].flexure.thickness")
('Section thickness', 'length')
>>> label("model.chain[2].flexure.thickness", units, elements={2: "distal"})
'distal thickness [m]'
>>> label("analyses[1].cartesian_stiffness[1][1]", units, points={1: "pad"})
'pad stiffness K_yy [N/m]'
>>> result_dimension(("flexures", "distal", "max_stress")), unit_text("force/length^2", units)
('force/length^2', 'Pa')
>>> column_name(("points", "pad", "angle_deg"), units)
'points.pad.angle_deg [deg]'
"""

import re

from .schema import SCENARIO_SCHEMA
from .spatial import SPATIAL_SCENARIO_SCHEMA
from .yamlio import format_path, parse_path

__all__ = ["scenario_quantity", "result_dimension", "unit_text", "column_name", "label",
           "quantity_name", "DIMENSIONLESS"]

DIMENSIONLESS = "-"

# The dimension of a results.json number by its key (the last key of its path that is not
# an index or a free name); cartesian_stiffness and compliance by their indices (below).
_LEAF = {
    "x": "length", "y": "length", "z": "length", "angle_deg": "deg",
    "energy": "force*length", "elastic_energy": "force*length",
    "min_eigenvalue": "force*length", "eigenvalues": "force*length",
    "joint_stiffness": "force*length", "q": "rad", "mode": "rad", "modes": "rad",
    "load_factor": DIMENSIONLESS, "load_factors": DIMENSIONLESS,
    "critical_load_factor": DIMENSIONLESS, "stalled_at": DIMENSIONLESS,
    "max_curvature": "1/length", "at_s": "length", "max_strain": DIMENSIONLESS,
    "max_stress": "force/length^2", "safety_factor": DIMENSIONLESS,
    "iterations": DIMENSIONLESS, "load_steps": DIMENSIONLESS,
    "gradient_norm": "force*length", "relative_gradient_norm": DIMENSIONLESS,
    "tolerance": DIMENSIONLESS, "max_position": "length", "max_angle_deg": "deg",
    "tip_position": "length", "tip_angle_deg": "deg", "position": "length", "n": DIMENSIONLESS,
    "displacement": "length", "gap": "length", "normal_force": "force", "force": "force",
    "moment": "force*length", "multipliers": DIMENSIONLESS, "objective": DIMENSIONLESS,
    "case": DIMENSIONLESS, "slenderness": DIMENSIONLESS, "max_reaction": DIMENSIONLESS,
    # a spatial pose's rotation matrix and quaternion; a spatial flexure's stresses
    "rotation": DIMENSIONLESS, "quaternion": DIMENSIONLESS, "max_twist_rate": "1/length",
    "max_normal_stress": "force/length^2", "max_shear_stress": "force/length^2",
    "stress_at_s": "length",
    # a contact along a flexure: its tension per region, the sampled strip (s, x, y) and
    # its penetration (over the flexure's length, the results schema's)
    "tension": "force", "s": "length", "penetration": DIMENSIONLESS,
}
# The accuracy block's relative errors (the results schema's accuracy): a peak stress's over
# the peak, a peak's arc length over the flexure's length, a region end's over its flexure's
# length, a contact resultant's over the largest; not the quantities' own units.
_RELATIVE_ERRORS = ("max_stress", "at_s", "max_boundary", "max_force", "max_reaction")
# Per index of (x, y, angle): the dimension of K[i][j] (N/m, N/rad, N m/rad) and of its
# inverse, the compliance; the angle is written θ.
_XY_ANGLE = ("length", "length", "rad")
# A spatial model's 6 x 6 (x, y, z, rx, ry, rz: three translations, three small rotations).
_SPATIAL_AXES = ("length", "length", "length", "rad", "rad", "rad")
_NAMES = ("x", "y", "θ")
_SPATIAL_NAMES = ("x", "y", "z", "rx", "ry", "rz")


def _matrix_dimension(key, i, j, spatial=False):
    axes = _SPATIAL_AXES if spatial else _XY_ANGLE
    a, b = axes[i], axes[j]
    if key == "cartesian_stiffness":
        return {("length", "length"): "force/length",
                ("rad", "rad"): "force*length/rad"}.get((a, b), "force/rad")
    return {("length", "length"): "length/force", ("rad", "rad"): "rad/(force*length)"}.get(
        (a, b), "rad/force")


def result_dimension(path, spatial=False):
    """The dimension of the results.json number at ``path`` (a tuple of keys and indices
    within an entry, e.g. ``("points", "pad", "x")``), or None if it is not a reported
    quantity with a known unit. ``spatial``: of a spatial model (its stiffness and
    compliance are 6 x 6, in x, y, z, rx, ry, rz)."""
    path = tuple(path)
    for k, key in enumerate(path):
        if key in ("cartesian_stiffness", "cartesian_compliance", "compliance") and len(
                path) >= k + 3 and all(isinstance(i, int) and 0 <= i < (6 if spatial else 3)
                                       for i in path[k + 1:k + 3]):
            return _matrix_dimension(key, path[k + 1], path[k + 2], spatial)
    if "accuracy" in path and ("reactions" in path or path[-1] in _RELATIVE_ERRORS):
        return DIMENSIONLESS  # an estimated error relative to its scale (results schema)
    # A point's or frame's pose, q per joint: the leaf key names the quantity.
    for key in reversed(path):
        if isinstance(key, str) and key in _LEAF:
            if key in ("x", "y", "z", "s") and not all(
                    isinstance(i, int) for i in path[path.index(key) + 1:]):
                continue  # a free name that happens to be "x" (a point's: points.x.y)
            return _LEAF[key]
    return None


# The dimension in a description's bracket, in the format's words ([force*length^2, N m^2],
# [1/length, 1/m], [degrees]).
_DIMENSION_WORD = re.compile(r"degrees|dimensionless|(1|length|force|mass|time|rad)"
                             r"([*/^]|\d|length|force|mass|time|rad|\(|\))*")


def scenario_quantity(path, spatial=False):
    """``(name, dimension)`` of the scenario key ``path`` (text or tuple) from its
    description in the format's definition (``spatial``: a spatial file's): the
    description's first phrase, and the bracket that states its quantity (None where it
    states none, e.g. a count)."""
    parts = parse_path(path) if isinstance(path, str) else tuple(path)
    node = SPATIAL_SCENARIO_SCHEMA if spatial else SCENARIO_SCHEMA
    for key in parts or ():
        if isinstance(key, int):
            items = node.get("items") if isinstance(node.get("items"), dict) else None
            # an item of a vector (loads[0].force.value[2]) is in the vector's quantity
            node = items if items is None or items.get("description") else dict(
                items, description=node.get("description", ""))
        else:
            props = node.get("properties", {})
            if key in props:
                node = props[key]
            elif isinstance(node.get("additionalProperties"), dict):
                node = node["additionalProperties"]
            else:
                node = None
        if node is None:
            return None, None
    text = node.get("description", "")
    dimension = None
    for match in re.finditer(r"\[([^\[\]]*)\]", text):
        # the bracket of the quantity, not one listing a vector's components ([fx, fy])
        word = match.group(1).split(",")[0].strip()
        if _DIMENSION_WORD.fullmatch(word):
            dimension = {"degrees": "deg", "dimensionless": DIMENSIONLESS}.get(word, word)
            break
    name = re.split(r" \[|[.;(]", text, maxsplit=1)[0].strip() or str(parts[-1])
    return name, dimension


def unit_text(dimension, units):
    """``dimension`` in the scenario's unit labels ``units`` (``{"length": "m", "force":
    "N"}``): ``force*length`` -> ``N m``, ``force/length^2`` -> ``Pa`` (SI) or ``N/mm^2``."""
    if dimension is None:
        return None
    lu, fu = units.get("length", "m"), units.get("force", "N")
    if dimension == "force/length^2" and (lu, fu) == ("m", "N"):
        return "Pa"
    text = dimension.replace("force", fu).replace("length", lu).replace("*", " ")
    return text


def column_name(path, units, prefix="", spatial=False):
    """A table column's header: the key path (after ``prefix``) and its unit in brackets
    (none for a flag, e.g. ``converged``)."""
    key = format_path(tuple(path))
    dimension = result_dimension(path, spatial)
    unit = unit_text(dimension, units)
    return f"{prefix}{key} [{unit}]" if unit else f"{prefix}{key}"


def quantity_name(path, names=None, spatial=False):
    """A short readable name of a results.json quantity: ``points.pad.x`` -> ``pad x``,
    ``cartesian_stiffness[1][1]`` -> ``stiffness K_yy`` (the point's name added from
    ``names``, analysis index -> its ``at``, when given), ``flexures.distal.max_stress`` ->
    ``distal max stress``."""
    parts = parse_path(path) if isinstance(path, str) else tuple(path)
    parts = tuple(parts or ())
    index = None
    if parts[:1] == ("analyses",) and len(parts) > 1 and isinstance(parts[1], int):
        index, parts = parts[1], parts[2:]
    for key in ("cartesian_stiffness", "compliance"):
        if key in parts:
            k = parts.index(key)
            i, j = parts[k + 1:k + 3]
            at = (names or {}).get(index)
            word = "stiffness K_" if key == "cartesian_stiffness" else "compliance C_"
            axes = _SPATIAL_NAMES if spatial else _NAMES
            return (f"{at} " if at else "") + word + axes[i] + axes[j]
    if parts[:1] in (("points",), ("frames",)) and len(parts) == 3:
        return f"{parts[1]} {parts[2].replace('angle_deg', 'angle')}"
    if parts[:1] == ("curve",):
        return "displacement from rest (last case)"
    words = [p.replace("_", " ") for p in parts if isinstance(p, str)]
    return " ".join(words) if words else format_path(parts)


def label(path, units, elements=None, points=None, spatial=False):
    """An axis label ``name [unit]`` of a key path: a scenario key (``model...``,
    ``loads...``) named from the format's definition (a chain element by its ``name``
    where ``elements`` gives it, chain index -> name), a results.json quantity
    (``analyses[1].points.pad.x``) from the table above (a stiffness analysis's point from
    ``points``, analysis index -> its ``at``)."""
    parts = parse_path(path) if isinstance(path, str) else tuple(path)
    parts = tuple(parts or ())
    if parts[:1] == ("analyses",) and len(parts) > 2 and isinstance(parts[1], int):
        rest = parts[2:]
        name, dimension = quantity_name(parts, points, spatial), result_dimension(rest,
                                                                                  spatial)
    else:
        name, dimension = scenario_quantity(parts, spatial)
        if name is None:
            name = format_path(parts)
        elif parts[:2] == ("model", "chain") and len(parts) > 2:
            owner = (elements or {}).get(parts[2]) if isinstance(parts[2], int) else None
            leaf = str(parts[-1])
            name = f"{owner} {leaf}" if owner else f"{name} ({format_path(parts)})"
        elif parts[:1] == ("loads",) and len(parts) > 2:
            name = f"{parts[2]} {parts[-1]}" if isinstance(parts[2], str) else name
    unit = unit_text(dimension, units)
    return f"{name} [{unit}]" if unit else name
