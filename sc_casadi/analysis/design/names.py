r"""The names of a design's numbers: what a variable or a quantity is called, and what it sets.

A number is named as :mod:`sc_casadi.model.parameters` names it (``elements.beam.EI``,
``points.t1.at_y``, ``loads.0.tension``; ``cases.K.`` before a load value of case ``K``
only), or by the scenario file's key path (``model.chain[2].flexure.thickness``,
``loads[0].tendon.tension``), which :func:`model_name` maps to the model's name. Each name
resolves to the entry it sets (:func:`resolve_name`): of the parameter vector :math:`p`, of
every (or one) case's load values :math:`v_k`, or of a rectangular section, whose two
variables ``elements.F.thickness`` and ``.width`` set

.. math::

    EI = \frac{E\,w\,t^3}{12}, \qquad c = \frac{t}{2}

(the other dimension kept, :func:`section_of`). A variable's bounds stay inside the domain
of the number it sets (:func:`check_domain`), and each number has one variable
(:func:`check_distinct`). :func:`with_design` sets a design's values on the assembly and its
loads.
"""

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace

import casadi as ca
import numpy as np

from ...errors import ModelError
from ...model.assembly import Assembly, Chain
from ...model.checks import MAGNITUDE
from ...model.loads import load_values, with_values
from ...model.parameters import (
    load_value_index,
    parameter_index,
    parameter_names,
    with_parameters,
)

__all__ = ["model_name", "with_design", "case_prefix", "resolve_name", "resolve_variable",
           "check_domain", "check_distinct", "stressed_flexure", "is_stress", "plain_quantity",
           "section_of", "with_outer_fibres", "ELEMENT_KEYS", "LOAD_KEYS", "SECTION_KEYS",
           "SPATIAL_ELEMENT_KEYS", "SPATIAL_LOAD_KEYS", "section_numbers",
           "LIST_ELEMENT_KEYS", "SPATIAL_LIST_ELEMENT_KEYS", "DEGREE_COMPONENTS",
           "SPATIAL_BASE_KEYS",
           "section_parameters", "with_sections", "is_spatial"]

_STEP = re.compile(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[([0-9]+)\]")
#: The keys of a scenario file's element a design can vary -> the model's field, per
#: element kind (a key ending ``_deg`` is in degrees in the file, the field in radians).
ELEMENT_KEYS = {
    "flexure": {"length": "length", "EI": "EI", "thickness": "thickness", "width": "width",
                "mass_per_length": "mass_per_length"},
    "link": {"length": "length", "mass": "mass", "angle_deg": "angle"},
    "pin": {"stiffness": "stiffness", "rest_angle_deg": "rest_angle"},
}
#: A load's numbers in a scenario file: (kind, key) -> the load value's field, or its fields
#: per list index.
LOAD_KEYS = {("force", "value"): ("fx", "fy"), ("moment", "value"): "value",
             ("tendon", "tension"): "tension", ("gravity", "g"): ("gx", "gy")}
#: A rectangular section's dimensions, each a design variable ``elements.F.thickness`` /
#: ``.width``.
SECTION_KEYS = ("thickness", "width")
#: The same of a spatial file (``model.space: spatial``): a flexure's numbers (a spatial
#: section's thickness and width set EI_y, EI_z and GJ), the 3-D load values.
SPATIAL_ELEMENT_KEYS = {
    "flexure": {"length": "length", "EI_y": "EI_y", "EI_z": "EI_z", "GJ": "GJ",
                "thickness": "thickness", "width": "width",
                "mass_per_length": "mass_per_length"},
    "link": {"length": "a", "mass": "mass"},
    "pin": {"stiffness": "stiffness", "rest_angle_deg": "rest_angle"},
}
#: An element's numbers one level down in a file: (kind, key) -> the model's fields, per
#: list index (a tuple: ``com: [x, y]``) or per key (a mapping: a spatial link's
#: ``dh: {d, theta_deg, a, alpha_deg}``, a key ending ``_deg`` in degrees in the file).
LIST_ELEMENT_KEYS = {("link", "com"): ("com_x", "com_y")}
SPATIAL_LIST_ELEMENT_KEYS = {("link", "com"): ("com_x", "com_y", "com_z"),
                             ("link", "dh"): {"d": "d", "theta_deg": "theta", "a": "a",
                                              "alpha_deg": "alpha"}}
#: The list components written in degrees in a file.
DEGREE_COMPONENTS = {("base", "rpy_deg"): (0, 1, 2)}
#: A spatial base's numbers in a file: key -> the model's field (rpy_deg per component).
SPATIAL_BASE_KEYS = {"x": "x", "y": "y", "z": "z", "rpy_deg": ("roll", "pitch", "yaw")}
SPATIAL_LOAD_KEYS = {("force", "value"): ("fx", "fy", "fz"),
                     ("moment", "value"): ("mx", "my", "mz"),
                     ("tendon", "tension"): "tension", ("gravity", "g"): ("gx", "gy", "gz")}


def is_spatial(assembly):
    """Whether ``assembly`` is a spatial chain or mechanism (SE(3) poses)."""
    return getattr(assembly, "space", "planar") == "spatial"


def _path_steps(text):
    """``model.chain[2].flexure.thickness`` -> ``["model", "chain", 2, "flexure", ...]``,
    or None if ``text`` is not a key path."""
    first = re.match(r"[A-Za-z_][A-Za-z0-9_]*", text)
    if not first:
        return None
    steps, at = [first[0]], first.end()
    for m in _STEP.finditer(text, at):
        if m.start() != at:
            return None
        steps.append(m[1] if m[1] is not None else int(m[2]))
        at = m.end()
    return steps if at == len(text) else None


def model_name(name, assembly, loads=()):
    """The model's name (:mod:`sc_casadi.model.parameters`) of a number written as the
    scenario file's key path -- ``model.chain[2].flexure.thickness`` ->
    ``elements.distal.thickness``, ``model.points.t1.at[1]`` -> ``points.t1.at_y``,
    ``loads[0].tendon.tension`` -> ``loads.0.tension``, ``model.springs[0].stiffness`` --,
    so that the Python API takes the file's key paths; any other name is returned as it is.
    A key the file writes in degrees (``angle_deg``) is refused: give the model's name, in
    radians.

    Examples
    --------
    >>> from sc_casadi.analysis.design import model_name
    >>> from sc_casadi.reference.studies import cantilever
    >>> model_name("model.chain[0].flexure.EI", cantilever())
    'elements.beam.EI'
    """
    if not isinstance(name, str):
        return name
    prefix, rest = "", name
    if rest.startswith("cases.") and rest.count(".") >= 2:
        head, k, tail = rest.split(".", 2)
        prefix, rest = f"{head}.{k}.", tail
    if not (rest.startswith("model.") or rest.startswith("loads[")):
        return name
    steps = _path_steps(rest)

    def bad(why):
        return ModelError(f"{name!r}: {why}")

    if steps is None:
        raise bad("not a key path (model.chain[I].KIND.KEY, model.points.NAME.at[0|1], "
                  "loads[I].KIND.KEY)")
    spatial = is_spatial(assembly)
    load_keys = SPATIAL_LOAD_KEYS if spatial else LOAD_KEYS
    if steps[0] == "loads":
        if len(steps) < 4 or not isinstance(steps[1], int) or steps[1] >= len(loads):
            raise bad(f"no load {steps[1:2]} among the {len(loads)} loads")
        load = loads[steps[1]]
        fields = load_keys.get((steps[2], steps[3]))
        if steps[2] != load.kind or fields is None:
            raise bad(f"load {steps[1]} is a {load.kind}: its number is "
                      f"{', '.join(f'{k}.{v}' for k, v in load_keys if k == load.kind)}")
        if isinstance(fields, tuple):
            if len(steps) != 5 or steps[4] not in range(len(fields)):
                raise bad("give the component, "
                          + " or ".join(f"[{i}]" for i in range(len(fields))))
            return f"{prefix}loads.{steps[1]}.{fields[steps[4]]}"
        return f"{prefix}loads.{steps[1]}.{fields}"
    if prefix:
        raise bad("only load values belong to one case")
    chains = ([assembly] if isinstance(assembly, Chain) or not hasattr(assembly, "chains")
              else list(assembly.chains.values()))
    if steps[1] in ("chain", "branches"):
        j = 0 if steps[1] == "chain" else (steps[2] + 1 if isinstance(steps[2], int) else -1)
        tail = steps[2:] if steps[1] == "chain" else steps[4:]
        if not 0 <= j < len(chains) or (steps[1] == "branches" and steps[3:4] != ["chain"]):
            raise bad("no such chain")
        elements = chains[j].elements
        if len(tail) not in (3, 4) or not isinstance(tail[0], int) or tail[0] >= len(elements):
            raise bad(f"the chain has {len(elements)} elements: model.chain[I].KIND.KEY "
                      "with I below that")
        e = elements[tail[0]]

        def in_radians(key, name):
            """The model's name of the file's ``key`` (refused in degrees: the model's
            numbers are in radians)."""
            if key.endswith("_deg"):
                raise bad(f"{key} is in degrees in a file; give the model's name "
                          f"(elements.{e.name}.{name}, radians)")
            return f"elements.{e.name}.{name}"
        fields = (SPATIAL_ELEMENT_KEYS if spatial else ELEMENT_KEYS).get(e.kind, {})
        lists = {k: v for (kind, k), v in (SPATIAL_LIST_ELEMENT_KEYS if spatial
                                           else LIST_ELEMENT_KEYS).items() if kind == e.kind}
        if len(tail) == 4 and tail[1] == e.kind and tail[2] in lists:
            comps = lists[tail[2]]
            if isinstance(comps, dict):  # a mapping: its keys
                if tail[3] not in comps:
                    raise bad(f"{e.kind}.{tail[2]} has the numbers "
                              f"{', '.join(f'{tail[2]}.{k}' for k in comps)}")
                return in_radians(f"{tail[2]}.{tail[3]}", comps[tail[3]])
            if not isinstance(tail[3], int) or tail[3] >= len(comps):
                raise bad(f"give the component of {e.kind}.{tail[2]}, [0] to "
                          f"[{len(comps) - 1}]")
            return f"elements.{e.name}.{comps[tail[3]]}"
        if len(tail) != 3:
            raise bad(f"the chain has {len(elements)} elements: model.chain[I].KIND.KEY "
                      "with I below that")
        if tail[1] != e.kind or tail[2] not in fields:
            keys = [f"{e.kind}.{k}" for k in fields] + [
                f"{e.kind}.{k}" + (".KEY" if isinstance(c, dict) else "[J]")
                for k, c in lists.items()]
            raise bad(f"element {tail[0]} is the {e.kind} {e.name!r}: its numbers are "
                      f"{', '.join(keys)}")
        return in_radians(tail[2], fields[tail[2]])
    if steps[1] == "points" and len(steps) >= 4:
        if steps[3] == "at" and len(steps) == 5 and steps[4] in range(3 if spatial else 2):
            return f"points.{steps[2]}.at_{'xyz'[steps[4]]}"
        if steps[3] == "s" and len(steps) == 4:
            return f"points.{steps[2]}.s"
    if steps[1] == "springs" and len(steps) == 4 and isinstance(steps[2], int):
        springs = list(getattr(assembly, "springs", {}) or {})
        if steps[2] < len(springs) and steps[3] in ("stiffness", "rest_length"):
            return f"springs.{springs[steps[2]]}.{steps[3]}"
    if steps[1] == "base" and len(steps) == 3 and steps[2] in ("x", "y") + (
            ("z",) if spatial else ()):
        return f"base.{steps[2]}"
    if spatial and steps[1] == "base" and len(steps) == 4 and steps[2] == "rpy_deg":
        raise bad("rpy_deg is in degrees in a file; give the model's name (base.roll, "
                  "base.pitch, base.yaw, radians)")
    raise bad("not a number a design can vary (model.chain[I].KIND.KEY, "
              "model.points.NAME.at[0|1] or .s, model.springs[I].stiffness, model.base.x|y, "
              "loads[I].KIND.KEY)")


def case_prefix(name, ncases):
    """``cases.K.rest`` -> (K, rest); else (None, name)."""
    if isinstance(name, str) and name.startswith("cases."):
        parts = name.split(".", 2)
        if len(parts) < 3 or not parts[1].isdigit() or int(parts[1]) >= ncases:
            raise ModelError(f"{name!r}: 'cases.K.' needs a case index below {ncases}")
        return int(parts[1]), parts[2]
    return None, name


def resolve_variable(var, assembly, cases, bases):
    """``(((kind, detail), ...), start)``: per name of the variable ``("p", index)``,
    ``("v", ((case, index), ...))`` or ``("section", (flexure, which))``; the start is the
    first name's value (a load value's at load factor 1, ``bases``)."""
    parts = [resolve_name(name, assembly, cases, bases) for name in var.names]
    return tuple(p[0] for p in parts), parts[0][1]


def resolve_name(name, assembly, cases, bases):
    name = model_name(name, assembly, cases[0] if cases else ())
    case, rest = case_prefix(name, len(cases))
    if rest.startswith("loads."):
        chosen = range(len(cases)) if case is None else (case,)
        where = tuple((k, load_value_index(cases[k], rest)) for k in chosen)
        start = bases[where[0][0]][where[0][1]]
        return ("v", where), float(start)
    if case is not None:
        raise ModelError(f"{name!r}: only load values belong to one case")
    parts = rest.split(".")
    if len(parts) == 3 and parts[0] == "elements" and parts[2] in ("thickness", "width"):
        e = assembly.element(parts[1])
        if is_spatial(assembly) and e.kind == "flexure":
            if None in (e.E, e.G, e.width, e.thickness):
                raise ModelError(f"{name!r}: a section variable needs a flexure with E, G "
                                 "(or nu), width and thickness (SpatialFlexure.from_section)")
            t0, w0 = section_of(e)
            return ("section", (e.name, parts[2])), (t0 if parts[2] == "thickness" else w0)
        if e.kind != "flexure" or e.E is None or e.c is None:
            raise ModelError(f"{name!r}: a section variable needs a flexure with E and c "
                             "(Flexure.from_section)")
        t0, w0 = section_of(e)
        return ("section", (e.name, parts[2])), (t0 if parts[2] == "thickness" else w0)
    if rest.startswith("constraints."):
        raise ModelError(f"{name!r}: constraint parameters are not design variables here "
                         "(move the points the constraint joins instead)")
    i = parameter_index(assembly, rest)
    return ("p", i), float(assembly.parameters()[i])


# The numbers' own domains: > 0 (a length, a stiffness of a section), >= 0 (a mass, a spring,
# a tendon's tension: a tendon only pulls).
_POSITIVE = ("length", "EI", "thickness", "width", "EI_y", "EI_z", "GJ")
_NONNEGATIVE = ("mass", "mass_per_length", "stiffness", "rest_length", "tension")


def _link_length(assembly, name):
    """Whether ``name`` is ``elements.L.a`` of a spatial link given by its length (> 0)."""
    parts = name.split(".")
    if not (is_spatial(assembly) and len(parts) == 3 and parts[0] == "elements"
            and parts[2] == "a"):
        return False
    try:
        e = assembly.element(parts[1])
    except (KeyError, ModelError):
        return False
    return e.kind == "link" and e.dh is None


def check_domain(var, assembly):
    """A ModelError if the bounds of ``var`` leave the domain of the number it sets (a
    negative length, thickness or EI, a negative mass, spring constant or tension, an
    ``s`` off its strip), or the range the model computes with (1e100)."""
    for name in var.names:
        rest = case_prefix(name, 1 << 30)[1] if name.startswith("cases.") else name
        field_name, what = rest.rsplit(".", 1)[-1], None
        if (field_name in _POSITIVE or _link_length(assembly, rest)) and not var.lower > 0:
            what = "> 0"
        elif field_name in _NONNEGATIVE and not var.lower >= 0:
            what = ">= 0" + (" (a tendon only pulls)" if field_name == "tension" else "")
        elif field_name == "s" and rest.startswith("points."):
            pt = assembly.points[rest.split(".")[1]]
            length = assembly.element(pt.frame).length
            if not (var.lower >= 0 and var.upper <= length):
                what = f"within [0, {length:.6g}] (on its strip)"
        if what is None and max(abs(var.lower), abs(var.upper)) > MAGNITUDE:
            if math.isfinite(var.lower) and math.isfinite(var.upper):
                what = f"within +-{MAGNITUDE:g}, the range the model computes with"
        if what is not None:
            raise ModelError(f"variable {var.name!r}: bounds [{var.lower:.6g}, "
                             f"{var.upper:.6g}] leave the domain of {name} ({what}); give "
                             "bounds inside it")


def check_distinct(assembly, resolved):
    """Each number is set by one variable: no name twice, no EI beside its own section."""
    seen = {}
    for var, where, _ in resolved:
        for name, (kind, detail) in zip(var.names, where):
            keys = [detail] if kind == "p" else list(detail) if kind == "v" else [detail]
            if kind == "section":
                keys += list(section_parameters(assembly, assembly.element(detail[0]),
                                                1.0, 1.0, 1.0, 1.0))
            for key in keys:
                if key in seen and not (kind == "section" and seen[key][1] == "section"
                                        and isinstance(key, int)):
                    raise ModelError(f"{name!r} and {seen[key][0]!r} set the same number; "
                                     "give each number one variable (tie names instead)")
                seen[key] = (name, kind)


def stressed_flexure(quantity):
    """The flexure of a stress quantity (the results' key path ``flexures.F.max_stress``,
    maybe after a ``cases.K.`` prefix), else None."""
    if not isinstance(quantity, str):
        return None
    if quantity.startswith("cases."):
        quantity = quantity.split(".", 2)[-1]
    parts = quantity.split(".")
    if len(parts) == 3 and parts[0] == "flexures" and parts[2] == "max_stress":
        return parts[1]
    return None


def is_stress(quantity):
    return stressed_flexure(quantity) is not None




def plain_quantity(name, assembly):
    """Whether the quantity ``name`` is a number of the model or the loads (a variable, a
    parameter, a load value), which no truncation changes."""
    if not isinstance(name, str):
        return False
    parts = name.split(".")
    return (name in parameter_names(assembly) or parts[0] == "loads"
            or (len(parts) == 3 and parts[0] == "elements" and parts[2] in SECTION_KEYS))


def with_design(assembly: Assembly, loads: Sequence, values: Mapping) -> tuple:
    r"""The assembly and loads with the design variables ``values`` (``{name: value}``, as
    :attr:`DesignResult.values`) set: the optimum of a design rebuilt from its numbers.

    A section variable sets :math:`EI = E w t^3 / 12` and :math:`c = t / 2` (the other
    dimension kept); a load value without a ``cases.K.`` prefix is the value of ``loads``.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Point
    >>> from sc_casadi.analysis.design import with_design
    >>> beam = Flexure.from_section("beam", length=0.05, E=2e11, width=0.01, thickness=1e-3)
    >>> chain, _ = with_design(Chain([beam], points={"tip": Point("beam")}), [],
    ...                        {"elements.beam.thickness": 2e-3})
    >>> round(chain.element("beam").EI / beam.EI, 12), chain.element("beam").c
    (8.0, 0.001)
    """
    loads = tuple(loads)
    p, v = np.array(assembly.parameters(), dtype=float), np.array(load_values(loads))
    sections = {}
    for name, value in values.items():
        (kind, detail), _ = resolve_name(name, assembly, [loads], [v])
        if kind == "p":
            p[detail] = value
        elif kind == "v":
            v[detail[0][1]] = value
        else:
            sections.setdefault(detail[0], {})[detail[1]] = float(value)
    dims_of = {}
    for fname, dims in sections.items():
        e = assembly.element(fname)
        t0, w0 = section_of(e)
        t, w = dims.get("thickness", t0), dims.get("width", w0)
        E, G, _, _ = section_numbers(e)
        for i, value in section_parameters(assembly, e, E, G, t, w).items():
            p[i] = value
        dims_of[fname] = (t, w)
    return (with_sections(with_parameters(assembly, p), dims_of),
            tuple(with_values(loads, v)))


def section_of(flexure):
    """``(t, w)``: the thickness and width of the rectangular section of ``flexure``
    (``Flexure.from_section``), from :math:`c = t/2` and :math:`EI = E w t^3 / 12`; a
    spatial flexure's as it holds them."""
    if getattr(flexure, "EI_y", None) is not None:
        return flexure.thickness, flexure.width
    t = 2.0 * flexure.c
    return t, 12.0 * flexure.EI / (flexure.E * t**3)


def section_numbers(flexure):
    """``(E, G, t0, w0)`` of a section flexure (``G`` 0 for a planar one, which has no
    torsion)."""
    t0, w0 = section_of(flexure)
    return flexure.E, getattr(flexure, "G", None) or 0.0, t0, w0


def _torsion_constant(w, t, terms=25):
    """:func:`~sc_casadi.model.spatial.torsion_constant` on numbers or CasADi symbols."""
    a, b = ca.fmin(w, t), ca.fmax(w, t)
    r = b / a
    total = sum(ca.tanh(k * math.pi * r / 2) / k ** 5 for k in range(1, 2 * terms, 2))
    return a ** 3 * b / 3 * (1 - 192 / math.pi ** 5 / r * total)


def section_parameters(assembly, flexure, E, G, t, w):
    r"""``{parameter index: value}`` of the stiffnesses a rectangular ``t`` x ``w`` section
    of ``flexure`` sets (numbers or CasADi symbols): :math:`EI = E w t^3 / 12` on a planar
    one; on a spatial one (thickness along local y, width along z) :math:`EI_z = E w
    t^3/12`, :math:`EI_y = E t w^3/12` and :math:`GJ = G J(w, t)`, the Saint-Venant
    constant :math:`J = rac{a^3 b}{3}ig(1 - rac{192 a}{\pi^5 b}\sum_{k\,odd}
    rac{	anh(k\pi b/2a)}{k^5}ig)` (``a`` the short side)."""
    def index(key):
        return parameter_index(assembly, f"elements.{flexure.name}.{key}")
    if not is_spatial(assembly):
        return {index("EI"): E * w * t**3 / 12.0}
    return {index("EI_z"): E * w * t**3 / 12.0, index("EI_y"): E * t * w**3 / 12.0,
            index("GJ"): G * _torsion_constant(w, t)}


def with_sections(assembly, dims):
    """``assembly`` with the sections ``dims`` (``{flexure: (t, w)}``) recorded on their
    flexures (their stiffnesses are the parameters'): a planar flexure's outer fibre
    :math:`c = t/2`, a spatial one's thickness and width."""
    if not is_spatial(assembly):
        return with_outer_fibres(assembly, {f: t / 2.0 for f, (t, _) in dims.items()})
    if not dims:
        return assembly
    return assembly.with_elements(lambda e: replace(e, thickness=dims[e.name][0],
                                                    width=dims[e.name][1])
                                  if e.name in dims else e)


def with_outer_fibres(assembly, c):
    """``assembly`` with the outer fibre distance ``c[F]`` of each flexure ``F`` in ``c``
    (a section's :math:`c = t/2`; the others as they are)."""
    if not c:
        return assembly
    return assembly.with_elements(lambda e: replace(e, c=c[e.name]) if e.name in c else e)
