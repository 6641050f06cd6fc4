"""The ``design`` analysis: optimal statics (:func:`~sc_casadi.analysis.design.optimize_design`)
of the scenario's mechanism under its load cases (load factors of its loads), verified by
loading the optimum from rest; its figures (the shapes before and after, the iterations) and
the optimised scenario, written beside results.json (:meth:`DesignKind.outputs`)."""

import math

from ...analysis.design import Target, optimize_design
from ...errors import ModelError
from ...plotting.design import design_history_figure, design_shapes_figure
from ..build import element_paths
from ..schema import DESIGN, DESIGN_RESULT, default
from ..text import number, table
from ..yamlio import edit_yaml
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["DesignKind", "targets_of", "variables_of", "scenario_sets", "optimised_text"]


def variables_of(options):
    """``{name: (lower, upper[, initial])}`` of the scenario's ``variables``."""
    out = {}
    for name, v in options["variables"].items():
        out[name] = (v["lower"], v["upper"]) + ((v["initial"],) if "initial" in v else ())
    return out


def factors_of(options):
    """The load factors of the design's load cases (``cases``, default ``[1.0]``)."""
    return [float(f) for f in options.get("cases") or [1.0]]


def targets_of(options):
    """The :class:`~sc_casadi.analysis.design.Target` list of the scenario's ``targets``."""
    out, ncases = [], len(factors_of(options))
    for i, t in enumerate(options.get("targets") or []):
        where = f"design target {i} ({t['quantity']})"
        bounds = [k for k in ("lower", "upper") if k in t]
        given = (["equal"] if "equal" in t else []) + (["lower/upper"] if bounds else []) + (
            ["fit"] if "fit" in t else [])
        if len(given) > 1:
            raise ModelError(f"{where}: give equal, or lower and/or upper, or fit, not "
                             f"{' and '.join(given)}")
        case = t.get("case")
        if case is not None and case >= ncases:
            raise ModelError(f"{where}: case {case} is not a load case; cases has {ncases} "
                             f"(indices 0 to {ncases - 1})")
        if "weight" in t and "fit" not in t:
            raise ModelError(f"{where}: weight belongs to a fit; remove it or give fit")
        if "equal" in t:
            out.append(Target.equal(t["quantity"], t["equal"], case=case))
        elif bounds:
            out.append(Target.bound(t["quantity"], t.get("lower"), t.get("upper"), case=case))
        elif "fit" in t:
            if case is not None:
                raise ModelError(f"{where}: a fit spans the load cases (one value each); "
                                 "remove case")
            if len(t["fit"]) != ncases:
                raise ModelError(f"{where}: fit has {len(t['fit'])} values for {ncases} load "
                                 "cases; give one value per entry of cases")
            out.append(Target.fit(t["quantity"], t["fit"], weight=float(t.get("weight", 1.0))))
        else:
            raise ModelError(f"{where}: give equal, lower, upper or fit")
    return out


# -- the optimised scenario ------------------------------------------------------------------

_FLEXURE_KEYS = {"length": "length", "EI": "EI", "thickness": "thickness", "width": "width",
                 "mass_per_length": "mass_per_length"}
_LINK_KEYS = {"length": "length", "mass": "mass", "angle": "angle_deg"}
_PIN_KEYS = {"stiffness": "stiffness", "rest_angle": "rest_angle_deg"}
_LOAD_KEYS = {("force", "fx"): ("value", 0), ("force", "fy"): ("value", 1),
              ("moment", "value"): ("value",), ("tendon", "tension"): ("tension",),
              ("gravity", "gx"): ("g", 0), ("gravity", "gy"): ("g", 1)}
_DEGREES = {"angle", "rest_angle"}


def _variable_path(data, name):
    """``(key path, index or None, in degrees)`` of a design variable in the file's data."""
    parts = name.split(".")
    model = data["model"]
    if parts[0] == "elements" and len(parts) == 3:
        path, kind, opts = element_paths(model).get(parts[1], (None, None, None))
        keys = {"flexure": _FLEXURE_KEYS, "link": _LINK_KEYS, "pin": _PIN_KEYS}.get(kind, {})
        if parts[2] in ("com_x", "com_y") and kind == "link" and "com" in opts:
            return path + ("com",), "xy".index(parts[2][-1]), False
        if parts[2] in keys:
            key = keys[parts[2]]
            if kind == "flexure" and key == "EI" and "EI" not in opts:
                raise ValueError(f"{name}: the flexure is given by its section (E, width, "
                                 "thickness); make the thickness or width the variable")
            return path + (key,), None, parts[2] in _DEGREES
    elif parts[0] == "points" and len(parts) == 3 and parts[1] in (model.get("points") or {}):
        if parts[2] in ("at_x", "at_y"):
            return ("model", "points", parts[1], "at"), "xy".index(parts[2][-1]), False
        if parts[2] == "s":
            return ("model", "points", parts[1], "s"), None, False
    elif parts[0] == "springs" and len(parts) == 3 and parts[2] in ("stiffness", "rest_length"):
        for i, spec in enumerate(model.get("springs") or []):
            if spec.get("name", f"spring_{i}") == parts[1]:
                return ("model", "springs", i, parts[2]), None, False
    elif parts[0] in ("base", "chains") and parts[-1] in ("x", "y", "angle"):
        where = ("model", "base") if parts[0] == "base" else next(
            (("model", "branches", j, "base") for j, b in enumerate(model.get("branches") or [])
             if b["name"] == parts[1]), None)
        if where is not None and len(parts) == (2 if parts[0] == "base" else 3):
            key = "angle_deg" if parts[-1] == "angle" else parts[-1]
            return where + (key,), None, parts[-1] == "angle"
    elif parts[0] == "loads" and len(parts) == 3 and parts[1].isdigit():
        items = data.get("loads") or []
        i = int(parts[1])
        if i < len(items):
            (kind, _), = items[i].items()
            if (kind, parts[2]) in _LOAD_KEYS:
                key = _LOAD_KEYS[(kind, parts[2])]
                return ("loads", i, kind, key[0]), (key[1] if len(key) > 1 else None), False
    raise ValueError(f"{name}: no key of the scenario file holds it (a per-case load value "
                     "or a name the file does not spell)")


def _lookup(data, path):
    for part in path:
        if isinstance(data, dict) and part in data:
            data = data[part]
        elif isinstance(data, list) and isinstance(part, int) and part < len(data):
            data = data[part]
        else:
            return None
    return data


def scenario_sets(data, values):
    """``[(key path, value)]`` that set the design variables ``values`` (``{name: value}``,
    SI and radians as the model takes them) in the file's ``data`` (degrees where the file
    writes degrees; a point's ``at`` as the pair). A ValueError names a variable the file
    cannot hold."""
    sets = {}
    for name, value in values.items():
        path, index, degrees = _variable_path(data, name)
        value = math.degrees(value) if degrees else float(value)
        if index is None:
            sets[path] = value
            continue
        if path not in sets:
            current = _lookup(data, path)
            if current is None and path[-1] == "at":
                current = default("model.points.<name>.at")
            sets[path] = [float(c) for c in current]
        sets[path][index] = value
    return list(sets.items())


def optimised_text(text, data, analysis_index, entry, source="the scenario"):
    """The scenario file ``text`` with the design's optimal values and analysis
    ``analysis_index`` replaced by an equilibrium per load case (``load_factor`` given when
    not 1), every other line as written, headed by a comment that says so."""
    sets = scenario_sets(data, entry["values"])
    cases = [{"equilibrium": {} if f == 1.0 else {"load_factor": f}}
             for f in entry.get("load_factors") or [1.0]]
    out = edit_yaml(text, sets=sets, items=[(("analyses", analysis_index), cases)])
    names = ", ".join(f"{n} = {number(v, 6)}" for n, v in entry["values"].items())
    head = (f"# The optimised design of {source} (sc-casadi run, its design analysis "
            f"analyses[{analysis_index}]):\n# {names};\n# the design analysis replaced by "
            f"an equilibrium of each load case. Verified: {bool(entry.get('verified'))}.\n")
    return head + out


class DesignKind(AnalysisKind):
    name = "design"
    spec = DESIGN
    result_schema = DESIGN_RESULT
    plot_data_key = "cases"

    def run(self, runner, analysis):
        opts = analysis.options
        factors = factors_of(opts)
        res = optimize_design(runner.chain, runner.loads, variables_of(opts), targets_of(opts),
                              minimize=opts.get("minimize"), cases=factors,
                              stability_margin=float(opts.get("stability_margin", 0.0)),
                              options=runner.solver_kw.get("options"))
        entry = res.as_dict()
        entry["type"] = "design"
        for case, f in zip(entry["cases"], factors):
            case["load_factor"] = f  # the scenario's loads at this factor
        return res, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "values" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        verdict = "verified" if entry.get("verified") else "NOT verified"
        ncases = len(entry.get("load_factors") or [1])
        lines = [f"{label}: {state_word(entry)} ({entry.get('ipopt_status')}, "
                 f"{entry.get('iterations')} iterations; {verdict}; {ncases} load "
                 f"case{'s' if ncases != 1 else ''}); objective "
                 f"{number(entry.get('objective'), 6)}"]
        start = entry.get("start_values") or {}
        rows = [("variable", "start", "optimum")]
        rows += [(n, number(start.get(n), 6), number(v, 6)) for n, v in entry["values"].items()]
        lines += table(rows)
        if entry.get("targets"):
            rows = [("target", "goal", "achieved", "")]
            for t in entry["targets"]:
                got = ", ".join(number(a, 6) for a in t.get("achieved") or [])
                state = ("active" if t.get("active") and t["kind"] == "bound" else
                         f"miss {number(t.get('miss'), 3)}" if t["kind"] == "fit" else "")
                rows.append((t["name"], _goal_text(t), got, state))
            lines += table(rows)
        if entry.get("scenario_out"):
            lines.append(f"     optimised scenario: {entry['scenario_out']}")
        return lines + note_lines(entry)

    def figure(self, scenario, entry, title):
        return design_shapes_figure(scenario, entry, title)

    def plots(self, scenario, entry, title):
        """The shapes before and after (every case), then the iterations (``-2``)."""
        if not entry.get("cases"):
            return []
        return [lambda: self.figure(scenario, entry, title),
                lambda: design_history_figure(entry, title)]

    def outputs(self, scenario, entry, analysis_index, stem):
        """The optimised scenario, ``{"scenario_out": (file name, text)}``, or a note on why
        it cannot be written (a variable no key of the file holds)."""
        if "values" not in entry or not scenario.text:
            return {}, ""
        try:
            text = optimised_text(scenario.text, scenario.data, analysis_index, entry,
                                  source=scenario.file)
        except ValueError as exc:
            return {}, f"the optimised scenario is not written: {exc}"
        return {"scenario_out": (f"{stem}.yaml", text)}, ""


def _goal_text(t):
    goal = t.get("goal")
    if t["kind"] == "equal":
        return f"= {number(goal, 6)}"
    if t["kind"] == "bound":
        lo, hi = goal
        if lo is None:
            return f"<= {number(hi, 6)}"
        return f">= {number(lo, 6)}" if hi is None else f"in [{number(lo, 6)}, {number(hi, 6)}]"
    return "fit " + ", ".join(number(g, 4) for g in goal)


register(DesignKind())
