"""A ``design`` analysis read from the scenario file: its variables, targets and objective in
the model's names, checked where the file writes them.

The variables are key paths into the scenario (``model.chain[0].flexure.thickness``,
``model.points.t0.at[1]``, ``loads[0].tendon.tension``), checked as a variant's ``set`` is
(:func:`~sc_casadi.scenario.variants.apply_override`) and mapped to the numbers of the model
they set (:func:`design_keys`: the names of :mod:`sc_casadi.model.parameters`, which
``optimize_design`` takes; a key in degrees, ``angle_deg``, :math:`\\theta = \\pi\\,
\\theta_{deg} / 180` in the model); the quantities are the results' key paths, or a
variable's key path. :func:`design_spec` resolves an analysis to a :class:`DesignSpec`, or
raises a ScenarioError at the key path (and line) of what is wrong, with the fix.
"""

import copy
import difflib
import math
from dataclasses import dataclass

from ....analysis.design import (
    Target,
    check_design_size,
    check_quantity,
    check_target_varies,
)
from ....analysis.design.contact import check_contact_quantity
from ....analysis.design.names import (
    ELEMENT_KEYS,
    LIST_ELEMENT_KEYS,
    LOAD_KEYS,
    SECTION_KEYS,
    SPATIAL_BASE_KEYS,
    SPATIAL_ELEMENT_KEYS,
    SPATIAL_LIST_ELEMENT_KEYS,
    SPATIAL_LOAD_KEYS,
)
from ....errors import ModelError, ScenarioError
from ...build import (
    LOAD_TURN_RULE,
    beyond_span,
    build_scenario,
    check_span,
    element_paths,
    is_span_unit,
    largest_load_turn,
    point_or_frame,
    span_kinds,
    span_unit,
)
from ...messages import validate_schema
from ...schema import MAX_ANGLE_DEG, angle_item
from ...spatial import is_spatial
from ...text import number
from ...variants import apply_override
from ...yamlio import Doc, format_path, parse_path

__all__ = ["DesignSpec", "design_keys", "design_spec", "engine_values", "DEG"]

# A base's keys -> the model's field of its frame.
_BASE_KEYS = {"x": "x", "y": "y", "angle_deg": "angle"}
#: Radians per degree: a key ending ``_deg`` is in degrees in the file, in radians in the model.
DEG = math.pi / 180.0


def design_keys(data):
    """``{key path: (name, in degrees)}``: every number of the scenario file's ``data`` that
    a design variable can be, by its key path (as :func:`~sc_casadi.scenario.yamlio.
    format_path` writes it), with the model's name for it (:mod:`sc_casadi.model.
    parameters`, as ``optimize_design`` takes it) and whether the file writes it in degrees.
    A key the file leaves out is included where the file could give it (a link's ``mass``);
    a list component only where the file gives the list (a point's ``at``)."""
    out = {}
    model = data["model"]
    # a spatial file's: its flexures' numbers, its points' and its 3-D load values
    spatial = is_spatial(data)
    element_keys = SPATIAL_ELEMENT_KEYS if spatial else ELEMENT_KEYS
    for name, (path, kind, opts) in element_paths(model).items():
        for key, field in element_keys.get(kind, {}).items():
            if kind == "flexure" and ((key in ("EI", "EI_y", "EI_z", "GJ") and key not in opts)
                                      or (key in SECTION_KEYS and "thickness" not in opts)):
                continue
            if kind == "link" and key == "length" and "dh" in opts:  # a DH link: dh[J]
                continue
            out[format_path(path + (key,))] = (f"elements.{name}.{field}",
                                               key.endswith("_deg"))
        lists = SPATIAL_LIST_ELEMENT_KEYS if spatial else LIST_ELEMENT_KEYS
        for (lkind, key), fields in lists.items():
            if lkind == kind and key in opts:
                for j, field in (fields.items() if isinstance(fields, dict)
                                 else enumerate(fields)):
                    out[format_path(path + (key, j))] = (
                        f"elements.{name}.{field}", isinstance(j, str) and j.endswith("_deg"))
    for pname, popts in (model.get("points") or {}).items():
        path = ("model", "points", pname)
        if "at" in popts:
            for j, axis in enumerate("xyz" if spatial else "xy"):
                out[format_path(path + ("at", j))] = (f"points.{pname}.at_{axis}", False)
        if "s" in popts:
            out[format_path(path + ("s",))] = (f"points.{pname}.s", False)
    for i, spec in enumerate(model.get("springs") or []):
        sname = spec.get("name", f"spring_{i}")
        for key in ("stiffness", "rest_length"):
            out[format_path(("model", "springs", i, key))] = (f"springs.{sname}.{key}", False)
    bases = [(("model", "base"), model.get("base"), "base")] + [
        (("model", "branches", j, "base"), b.get("base"), f"chains.{b['name']}")
        for j, b in enumerate(model.get("branches") or [])]
    for path, base, prefix in bases:
        if base is None:
            continue
        for key, field in (SPATIAL_BASE_KEYS if spatial else _BASE_KEYS).items():
            if isinstance(field, tuple):  # a spatial base's rpy_deg, per component
                for j, f in enumerate(field):
                    out[format_path(path + (key, j))] = (f"{prefix}.{f}", True)
            else:
                out[format_path(path + (key,))] = (f"{prefix}.{field}", key == "angle_deg")
    for i, item in enumerate(data.get("loads") or []):
        (kind, _), = item.items()
        for (lkind, key), fields in (SPATIAL_LOAD_KEYS if spatial else LOAD_KEYS).items():
            if lkind != kind:
                continue
            path = ("loads", i, kind, key)
            if isinstance(fields, tuple):
                for j, field in enumerate(fields):
                    out[format_path(path + (j,))] = (f"loads.{i}.{field}", False)
            else:
                out[format_path(path)] = (f"loads.{i}.{fields}", False)
    return out


@dataclass(frozen=True)
class DesignSpec:
    """A ``design`` analysis resolved for :func:`optimize_design`: ``variables`` (by the
    model's names, bounds in its units: radians), ``keys`` (each such name's key path in
    the file), ``degrees`` (the names the file writes in degrees), ``targets`` (the
    :class:`Target` list, in file order), ``quantities`` (each target's quantity as written)
    and ``scales`` (the file's unit per the model's: 1, or 180/pi for a degree variable),
    ``minimize`` (the objective terms) and ``factors`` (the load factors of the cases)."""

    variables: dict
    keys: dict
    degrees: frozenset
    targets: tuple
    quantities: tuple
    scales: tuple
    minimize: tuple
    factors: tuple


def _nearest(text, candidates, n=3):
    close = difflib.get_close_matches(text, candidates, n=n, cutoff=0.5)
    if not close:  # the same ending (a thickness elsewhere), else the first few
        tail = text.rsplit(".", 1)[-1]
        close = [c for c in candidates if c.endswith("." + tail)][:n] or candidates[:n]
    return ", ".join(close)


def _variable(data, keys, by_name, text, doc, where):
    """``(key path, name, in degrees)`` of the variable written ``text``, or a
    ScenarioError at ``where`` naming the nearest valid key paths."""
    path = parse_path(text)
    norm = format_path(path) if path else text
    if norm in keys:
        return norm, *keys[norm]
    candidates = list(keys)
    if text in by_name:  # the model's name of a number: its key path in this file
        fix = f"write its key path in this scenario, {by_name[text]}"
    else:
        problem = apply_override(copy.deepcopy(data), path, 0.0, who="a design variable") \
            if path else "not a key path"
        what = (f"{problem}" if problem else "not a number of the model or the loads that a "
                "design can vary")
        fix = f"{what}; the nearest variables: {_nearest(norm, candidates)}"
    raise doc.error(where, f"design variable {text}: {fix}")


def _builds(data, doc):
    """None if ``data`` is a valid scenario (the schema and the builder), else the first
    ScenarioError."""
    try:
        validate_schema(data, doc)
        build_scenario(data, doc)
    except ScenarioError as exc:
        return exc
    return None


def _check_domains(scenario, variables, doc, here):
    """Each variable's ``min``, ``max`` and ``initial`` within the key's own domain: the
    file with the variable at that value must be a valid scenario (a length, thickness or
    EI > 0, a mass >= 0, a tension >= 0, an ``s`` on its strip, every number within the
    range the format allows), and ``initial`` (or the file's value) within ``[min, max]``;
    else a ScenarioError at the variable's key path that names the bound and the fix."""
    parsed = {text: parse_path(text) for text in variables}
    for text, bounds in variables.items():
        where = here + ("variables", text)
        lo, hi = bounds["min"], bounds["max"]
        start = bounds.get("initial")
        if start is None:
            node = scenario.data
            try:
                for part in parsed[text]:
                    node = node[part]
                start = node if isinstance(node, (int, float)) else None
            except (KeyError, IndexError, TypeError):
                start = None
            label = "its value in the file"
        else:
            label = "initial"
        if isinstance(start, (int, float)) and not lo <= start <= hi:
            raise doc.error(where, f"design variable {text}: {label} {number(start)} is "
                                   f"outside its bounds [{number(lo)}, {number(hi)}]; give "
                                   "initial inside them, or widen min and max")
    for which in ("min", "max", "initial"):
        given = {t: b[which] for t, b in variables.items() if which in b}
        if not given:
            continue
        work = copy.deepcopy(scenario.data)
        for t, v in given.items():
            if apply_override(work, parsed[t], v, who="a design variable"):
                given = {}  # not a variable of the file: design_spec says so
                break
        if not given or _builds(work, doc) is None:
            continue
        for t, v in given.items():  # the one (or the first) whose value the key refuses
            one = copy.deepcopy(scenario.data)
            apply_override(one, parsed[t], v, who="a design variable")
            exc = _builds(one, doc)
            if exc is not None:
                raise doc.error(here + ("variables", t, which),
                                f"design variable {t}: {which} {number(v)} is outside what "
                                f"the key can be ({exc.path or 'the model'}: {exc.reason}); "
                                "give bounds inside its domain")
    _check_span_corner(scenario, variables, parsed, doc, here)
    _check_load_corner(scenario, variables, parsed, doc, here)


def _check_load_corner(scenario, variables, parsed, doc, here):
    """The loads' turn rule (:data:`~sc_casadi.scenario.build.MAX_LOAD_TURN`) over the whole
    box of the bounds, not at each bound alone: the optimiser may reach any corner, and each
    variable moves the loads' turn one way over its bounds (a load's magnitude, a stiffness,
    a section, a length, a lever), so the corner of the largest turn has every variable at
    the bound that alone turns the loads more. Else a ScenarioError at the first variable,
    naming the corner and the fix."""
    if len(variables) < 2:  # each bound alone: _check_domains
        return
    corner, at = copy.deepcopy(scenario.data), {}
    for text, bounds in variables.items():
        turns = {}
        for which in ("min", "max"):
            one = copy.deepcopy(scenario.data)
            if apply_override(one, parsed[text], bounds[which], who="a design variable"):
                return  # not a variable of the file: design_spec says so
            try:
                validate_schema(one, doc)
                turns[which] = largest_load_turn(build_scenario(one, doc))
            except ScenarioError:
                return  # a bound outside the key's domain: _check_domains says so
        at[text] = max(turns, key=turns.get)
        apply_override(corner, parsed[text], bounds[at[text]], who="a design variable")
    exc = _builds(corner, doc)
    if exc is None or getattr(exc, "rule", None) != LOAD_TURN_RULE:
        return
    text = next(iter(variables))
    raise doc.error(here + ("variables", text), (
        f"design variable {text}: its bounds let the design reach loads beyond the loads' "
        f"turn rule: with {', '.join(f'{t} at {w}' for t, w in at.items())}, {exc.path}: "
        f"{exc.reason}; narrow the bounds so that every corner of them keeps each load "
        f"within the rule")) from None


def _check_span_corner(scenario, variables, parsed, doc, here):
    """The rule of positions and lengths (:func:`~sc_casadi.scenario.build.check_span`) over
    the whole box of the bounds, not at each bound alone: the optimiser may reach any corner,
    and the one that stretches the model most has every variable that is the length of an
    element :func:`~sc_casadi.scenario.build.check_span` measures in at its ``min`` and every
    other at the bound of the larger size. Else a ScenarioError at the variable whose key is
    beyond the rule (or the first shortened length), naming the corner and the fix."""
    kinds = span_kinds(scenario.data["model"])
    corner, short = copy.deepcopy(scenario.data), []
    for text, bounds in variables.items():
        unit = is_span_unit(parsed[text] or (), kinds)
        value = bounds["min"] if unit else max(bounds["min"], bounds["max"], key=abs)
        if apply_override(corner, parsed[text], value, who="a design variable"):
            return  # not a variable of the file: design_spec says so
        if unit:
            short.append(text)
    try:
        check_span(corner, doc)
    except ScenarioError as exc:
        beyond = format_path(parse_path(exc.path) or ()) if exc.path else ""
        text = next((t for t in variables if format_path(parsed[t] or ()) == beyond),
                    short[0] if short else next(iter(variables)))
        lengths = f"{', '.join(short)} at min, " if short else ""
        raise doc.error(here + ("variables", text), (
            f"design variable {text}: its bounds let the design reach a model beyond the "
            f"rule of positions and lengths: with {lengths}the other variables at their "
            f"bound of larger size, {exc.path}: {exc.reason}; narrow the bounds so that "
            f"every corner of them keeps the model within the rule")) from None


def design_spec(scenario, analysis):
    """The :class:`DesignSpec` of ``analysis`` (a design of ``scenario``), or a
    ScenarioError at the key path (and line) of what is wrong, with the fix."""
    opts = analysis.options
    doc = Doc(scenario.file, scenario.lines)
    here = ("analyses", analysis.index, "design")
    keys = design_keys(scenario.data)
    by_name = {name: key for key, (name, _) in keys.items()}
    variables, names_of, degrees = {}, {}, set()
    for text, bounds in opts["variables"].items():
        where = here + ("variables", text)
        key, name, deg = _variable(scenario.data, keys, by_name, text, doc, where)
        if name in names_of.values():
            raise doc.error(where, f"design variable {text}: the same number as "
                                   f"{[k for k, n in names_of.items() if n == name][0]}; "
                                   "keep one")
        if bounds["min"] > bounds["max"]:
            raise doc.error(where, f"design variable {text}: min {bounds['min']!r} is above "
                                   f"max {bounds['max']!r}; give min <= max")
        unit = DEG if deg else 1.0
        spec = (bounds["min"] * unit, bounds["max"] * unit)
        if "initial" in bounds:
            spec += (bounds["initial"] * unit,)
        variables[name] = spec
        names_of[key] = name
        if deg:
            degrees.add(name)
    _check_domains(scenario, opts["variables"], doc, here)
    contacts = scenario.contacts
    for i, c in enumerate(scenario.data["model"].get("contacts") or []):
        if "flexure" not in c:
            raise doc.error(("model", "contacts", i), (
                "a design takes closures and contacts along flexures, not contacts at a point "
                "(a point contact's complementarity is not in the design's full-space "
                "problem): give the contact a flexure (the whole strip against the surface), "
                "or replace it by a closure, for the design"))
    if contacts:
        _check_contact_design(opts, doc, here)
    factors = tuple(float(f) for f in opts.get("cases") or [1.0])
    chain, loads = scenario.chain, scenario.loads
    try:  # before anything is built: the size from the counts alone
        check_design_size(chain, len(factors), [t["quantity"] for t in opts.get("targets")
                                                or []] + [opts.get("minimize")],
                          opts.get("stability_margin", 0) > 0)
    except ModelError as exc:
        raise doc.error(here, str(exc)) from None

    def quantity(text, where):
        """``(name for optimize_design, file unit per model unit)``."""
        path = parse_path(text)
        norm = format_path(path) if path else text
        if norm in names_of:
            name = names_of[norm]
            return name, (1.0 / DEG if name in degrees else 1.0)
        if norm in keys:
            raise doc.error(where, f"{text} is a number of the file, not a variable of this "
                                   "design: make it a variable (under variables, with min "
                                   "and max) or name a results key path")
        parts = text.split(".", 2)[-1].split(".") if text.startswith("cases.") else \
            text.split(".")
        # a key that takes a point or a frame: the scenario's rule first (an unknown name
        # is check_quantity's, with the variables' key paths)
        if (parts[0] in ("compliance", "stiffness") and len(parts) > 1
                and parts[1] in chain.points and parts[1] in chain.frame_names):
            errors = []
            if not point_or_frame(parts[1], chain.points, chain.frame_names, where, doc,
                                  errors):
                raise errors[0]
        try:
            if contacts:
                check_contact_quantity(chain, contacts, text)
            else:
                check_quantity(chain, loads, text)
        except ModelError as exc:
            raise doc.error(where, f"{exc}; or a variable's key path "
                                   f"({', '.join(names_of) or 'none'})") from None
        return text, 1.0

    targets, quantities, scales = [], [], []
    for i, t in enumerate(opts.get("targets") or []):
        where = here + ("targets", i)
        given = (["value"] if "value" in t else []) + (
            [" and ".join(k for k in ("min", "max") if k in t)] if "min" in t or "max" in t
            else []) + (["fit"] if "fit" in t else [])
        if len(given) != 1:
            raise doc.error(where, "give value, or min and/or max, or fit" + (
                f", not {' and '.join(given)}" if given else ""))
        case = t.get("case")
        if case is not None and case >= len(factors):
            raise doc.error(where + ("case",), f"case {case} is not a load case; cases has "
                                               f"{len(factors)} (indices 0 to "
                                               f"{len(factors) - 1})")
        if "min" in t and "max" in t and t["min"] > t["max"]:
            raise doc.error(where + ("min",), (
                f"target {t['quantity']}: min {number(t['min'])} is above max "
                f"{number(t['max'])}, so no design meets it; give min <= max"))
        if "weight" in t and "fit" not in t:
            raise doc.error(where + ("weight",), "weight belongs to a fit; remove it or give "
                                                 "fit")
        _check_target_size(t, where, span_unit(scenario.data), doc)
        name, scale = quantity(t["quantity"], where + ("quantity",))
        try:
            if not contacts:  # a contact design brackets its goal between the bounds
                check_target_varies(chain, loads, name, list(variables))
        except ModelError as exc:
            raise doc.error(where + ("quantity",), str(exc)) from None
        try:
            if "value" in t:
                target = Target.equal(name, t["value"] / scale, case=case)
            elif "fit" in t:
                if case is not None:
                    raise doc.error(where + ("case",), "a fit spans the load cases (one value "
                                                       "each); remove case")
                if len(t["fit"]) != len(factors):
                    raise doc.error(where + ("fit",), f"fit has {len(t['fit'])} values for "
                                                      f"{len(factors)} load cases; give one "
                                                      "value per entry of cases")
                target = Target.fit(name, [v / scale for v in t["fit"]],
                                    weight=float(t.get("weight", 1.0)))
            else:
                target = Target.bound(name, None if "min" not in t else t["min"] / scale,
                                      None if "max" not in t else t["max"] / scale, case=case)
        except ModelError as exc:
            raise doc.error(where, str(exc)) from None
        targets.append(target)
        quantities.append(t["quantity"])
        scales.append(scale)
    minimize = ()
    if opts.get("minimize") is not None:
        name, scale = quantity(opts["minimize"], here + ("minimize",))
        minimize = ((name, scale),)
    return DesignSpec(variables, {n: k for k, n in names_of.items()}, frozenset(degrees),
                      tuple(targets), tuple(quantities), tuple(scales), minimize, factors)


def _check_target_size(target, where, unit, doc):
    """A target's ``value``, ``min``, ``max`` and ``fit`` items within the rule of its
    quantity's kind: an angle (``*_deg``) within +-:data:`~sc_casadi.scenario.schema.
    MAX_ANGLE_DEG` degrees, a position (``points``/``frames`` ``.x|.y|.z``) or a contact's
    length within the span of :func:`~sc_casadi.scenario.build.check_span` (``unit``, of
    :func:`~sc_casadi.scenario.build.span_unit`): beyond, no equilibrium of a valid model
    reaches it. Else a ScenarioError at the number, with the fix."""
    quantity = target["quantity"]
    parts = quantity.split(".")
    angle = parts[-1].endswith("_deg")
    span = ((len(parts) >= 3 and parts[-1] in ("x", "y", "z") and parts[-3] in ("points",
                                                                                 "frames"))
            or (parts[0] == "contacts" and parts[-1] in ("separation", "contact_length")))
    given = [((k,), target[k]) for k in ("value", "min", "max") if k in target] + [
        (("fit", j), v) for j, v in enumerate(target.get("fit") or [])]
    for key, v in given:
        if angle and abs(v) > MAX_ANGLE_DEG:
            raise doc.error(where + key, (
                f"target {quantity}: {key[0]} {number(v)} is beyond +-{MAX_ANGLE_DEG:g} "
                f"degrees, the rule of every angle; {angle_item()['x-range-fix']}"))
        why = beyond_span(abs(v), unit, doc) if span and unit is not None else None
        if why:
            raise doc.error(where + key, f"target {quantity}: {key[0]} {number(v)}: {why}")


def _check_contact_design(opts, doc, here):
    """A design of a model with contacts along flexures meets its value targets on contact
    equilibria (:mod:`sc_casadi.analysis.design.contact`: one variable for one value in one
    case by a bracketed root find, else a bounded least-squares iteration), its ``min``/``max``
    targets held at the answer: else a ScenarioError at the key that breaks it, with the
    fix."""
    why = ("with contacts along flexures a design meets its value targets on contact "
           "equilibria (the contact layout is the contact solver's, not inside the design's "
           "NLP)")
    for text, bounds in opts["variables"].items():
        for key in ("min", "max"):
            if not math.isfinite(bounds[key]):
                raise doc.error(here + ("variables", text, key), f"{why}: its {key} must be "
                                                                 "finite (the design's steps "
                                                                 "stay between the bounds)")
        if not bounds["min"] < bounds["max"]:
            raise doc.error(here + ("variables", text), f"{why}: give min < max (the "
                                                        "design's steps stay between them)")
    for key, fix in (("minimize", "remove it (the goals' values decide the variables)"),
                     ("stability_margin", "remove it (the contact solver's verdict holds the "
                                          "answer stable)")):
        if opts.get(key):
            raise doc.error(here + (key,), f"{why}; it takes no {key}: {fix}")
    targets = opts.get("targets") or []
    for i, t in enumerate(targets):
        if "fit" in t:
            raise doc.error(here + ("targets", i, "fit"), f"{why}; it takes value and "
                                                          "min/max targets, not fit")
    if not any("value" in t for t in targets):
        raise doc.error(here + ("targets",), f"{why}; it has no target with a value: give at "
                                             "least one (the others min/max)")


def engine_values(data, variables):
    """The design ``variables`` of a results entry (``{key path: value}``, the file's units)
    as ``optimize_design`` names them (``{name: value}``, radians for an angle), for
    :func:`~sc_casadi.analysis.design.with_design`."""
    keys = design_keys(data)
    out = {}
    for text, value in variables.items():
        name, deg = keys[format_path(parse_path(text))]
        out[name] = value * DEG if deg else value
    return out
