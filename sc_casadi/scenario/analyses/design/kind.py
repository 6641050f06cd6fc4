"""The ``design`` analysis kind: optimal statics
(:func:`~sc_casadi.analysis.design.optimize_design`) of the scenario's mechanism under its
load cases (load factors of its loads), verified by loading the optimum from rest; its
results entry in the file's words and units (a degree variable :math:`\\theta_{deg} =
180\\,\\theta / \\pi`), its summary lines, its figures (the shapes before and after, the
iterations) and the optimised scenario, written beside results.json
(:meth:`DesignKind.outputs`).
"""

import re
from types import SimpleNamespace

from ....analysis.design import optimize_design, with_design
from ....errors import ModelError
from ....plotting.contact import contact_figure
from ....plotting.design import design_history_figure, design_shapes_figure
from ....plotting.spatial import spatial_entry_figure
from ...results_schema import DESIGN_RESULT
from ...schema import DESIGN
from ...text import number, table
from ...yamlio import Doc
from ..base import AnalysisKind, note_lines, register, state_word
from ..equilibrium import contact_entry
from .optimised import optimised_text
from .spec import DEG, design_spec, engine_values

__all__ = ["DesignKind", "file_words", "DESIGN_VARIANTS_LIMIT"]

#: The most variants a scenario with a design may have (each variant optimises again).
DESIGN_VARIANTS_LIMIT = 20


def file_words(text, spec):
    """``text`` (a message of :func:`optimize_design`) with the model's name of every
    variable (``elements.beam.thickness``) replaced by its key path in the file
    (``model.chain[0].flexure.thickness``)."""
    for name in sorted(spec.keys, key=len, reverse=True):
        here = rf"(?<![\w.\[]){re.escape(name)}(?![\w\[])"
        if name in spec.degrees:  # "name = 0.5" (rad) -> "key_deg = 28.6479" (degrees)
            key = spec.keys[name]
            text = re.sub(here + r" = ([-+0-9.eE]+)",
                          lambda m, key=key: f"{key} = {number(float(m[1]) / DEG, 6)}", text)
        text = re.sub(here, spec.keys[name], text)
    return text


def _file_units(spec, values):
    """``{name: value}`` (the model's units) -> ``{key path: value}`` (the file's)."""
    return {spec.keys[n]: (v / DEG if n in spec.degrees else v) for n, v in values.items()}


def _target_entry(report, quantity, scale):
    """A target's results entry in the file's units, its quantity as written."""
    out = report.as_dict()
    out["quantity"] = quantity
    if scale != 1.0:
        for key in ("value", "min", "max", "miss"):
            if out.get(key) is not None:
                out[key] *= scale
        for key in ("fit", "achieved"):
            if out.get(key) is not None:
                out[key] = [a * scale for a in out[key]]
        if out.get("multiplier") is not None:
            out["multiplier"] = [m / scale for m in out["multiplier"]]
    return out


class DesignKind(AnalysisKind):
    name = "design"
    spec = DESIGN
    result_schema = DESIGN_RESULT
    plot_data_key = "cases"

    def check(self, scenario, analysis):
        """The design's variables (key paths of the file, numbers a design can vary) and
        quantities (names of the results), as :func:`design_spec` resolves them; and at
        most :data:`DESIGN_VARIANTS_LIMIT` variants, each of which runs the design."""
        if len(scenario.variants) > DESIGN_VARIANTS_LIMIT:
            doc = Doc(scenario.file, scenario.lines)
            raise doc.error(("analyses", analysis.index, "design"),
                            f"each of the {len(scenario.variants)} variants runs this design "
                            f"(an optimisation each, seconds to minutes): at most "
                            f"{DESIGN_VARIANTS_LIMIT} variants with a design; give fewer "
                            "variants, or run the design on the variants you need")
        design_spec(scenario, analysis)

    def run(self, runner, analysis):
        spec = design_spec(runner.scenario, analysis)
        opts = analysis.options
        # The optimum must be accurate at its n: to the scenario's one tolerance, the tighter
        # of accuracy.tolerance and the n: auto flexures' (n raised until it is, or not
        # verified).
        tolerance = runner.tolerance
        try:
            res = optimize_design(runner.chain, runner.loads, spec.variables, spec.targets,
                                  minimize=list(spec.minimize) or None, cases=spec.factors,
                                  stability_margin=float(opts.get("stability_margin", 0.0)),
                                  options=runner.solver_kw.get("options"),
                                  tolerance=tolerance,
                                  contacts=runner.scenario.contacts or None)
        except ModelError as exc:  # in the file's words
            raise ModelError(file_words(str(exc), spec)) from None
        entry = res.as_dict()
        if runner.scenario.contacts:  # the contact equilibrium at the design, as plotted
            entry["cases"] = [contact_entry(runner, eq) for eq in res.resolved]
        entry["message"] = file_words(entry["message"], spec)
        for row in (entry.get("accuracy") or {}).get("targets") or []:
            row["quantity"] = spec.keys.get(row["quantity"], row["quantity"])
        entry["type"] = "design"
        entry["variables"] = _file_units(spec, res.values)
        entry["start_variables"] = _file_units(spec, res.start_values)
        order = {id(t): i for i, t in enumerate(spec.targets)}
        reports = sorted(res.targets, key=lambda r: order[id(r.target)])
        entry["targets"] = [_target_entry(r, spec.quantities[order[id(r.target)]],
                                          spec.scales[order[id(r.target)]]) for r in reports]
        for case, f in zip(entry["cases"], spec.factors):
            case["load_factor"] = f  # the scenario's loads at this factor
        return res, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "variables" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        verdict = "verified" if entry.get("verified") else "NOT verified"
        ncases = len(entry.get("load_factors") or [1])
        lines = [f"{label}: {state_word(entry)} ({entry.get('ipopt_status')}, "
                 f"{entry.get('iterations')} iterations; {verdict}; {ncases} load "
                 f"case{'s' if ncases != 1 else ''}); objective "
                 f"{number(entry.get('objective'), 6)}"]
        start = entry.get("start_variables") or {}
        rows = [("variable", "start", "optimum")]
        rows += [(n, number(start.get(n), 6), number(v, 6))
                 for n, v in entry["variables"].items()]
        lines += table(rows)
        if entry.get("targets"):
            rows = [("target", "goal", "achieved", "")]
            for t in entry["targets"]:
                got = ", ".join(number(a, 6) for a in t.get("achieved") or [])
                state = ("active" if t.get("active") and t["kind"] == "bound" else
                         f"miss {number(t.get('miss'), 3)}" if t["kind"] == "fit"
                         or (t["kind"] == "equal" and not t.get("active")) else "")
                where = "" if t.get("case") is None else f" (case {t['case']})"
                rows.append((t["quantity"] + where, _goal_text(t), got, state))
            lines += table(rows)
        acc = entry.get("accuracy") or {}
        if acc:
            grown = acc.get("refinements") or 0
            segments = acc.get("segments") or {}
            ns = ", ".join([f"{k} {v}" for k, v in (acc.get("n") or {}).items()]
                           + [f"{k} {v} segments" for k, v in segments.items()])
            word = "within" if acc.get("within_tolerance") else "NOT within"
            tol = number(acc.get("tolerance"))
            lines.append(f"     accuracy: {word} the tolerance {tol} (n: {ns or 'none'}"
                         + (f"; {'refined' if segments else 'raised'} {grown} "
                            f"time{'s' if grown != 1 else ''} and optimised again"
                            if grown else "") + ")")
        if entry.get("scenario_out"):
            lines.append(f"     optimised scenario: {entry['scenario_out']}")
        return lines + note_lines(entry)

    def figure(self, scenario, entry, title):
        return design_shapes_figure(scenario, entry, title,
                                    engine_values(scenario.data, entry["variables"]))

    def plots(self, scenario, entry, title):
        """The shapes before and after (every case), then the iterations (``-2``); with
        contacts along flexures the strip at the design on its surfaces, with the contact
        forces."""
        if not entry.get("cases"):
            return []
        if scenario is not None and scenario.contacts:
            case = entry["cases"][0]
            if not case.get("contacts"):
                return []
            state = "verified" if entry.get("verified") else "NOT verified"
            return [lambda: contact_figure(
                {n: c.surface for n, c in scenario.contacts.items()}, case,
                f"{title} ({state}), the strip at the design", scenario.units.get("length", "m"),
                scenario.units.get("force", "N"))]
        if getattr(scenario.chain, "space", "") == "spatial":  # the optimum in 3-D
            return [lambda: _spatial_optimum_figure(scenario, entry, title),
                    lambda: design_history_figure(entry, title)]
        return [lambda: self.figure(scenario, entry, title),
                lambda: design_history_figure(entry, title)]

    def outputs(self, scenario, entry, analysis_index, stem):
        """The optimised scenario, ``{"scenario_out": (file name, text)}``, or a note on why
        it cannot be written."""
        if "variables" not in entry or not scenario.text:
            return {}, ""
        try:
            text = optimised_text(scenario.text, scenario.data, analysis_index, entry,
                                  source=scenario.file,
                                  name=f"{scenario.name[:100 - len(stem) - 1]}-{stem}")
        except ValueError as exc:
            return {}, f"the optimised scenario is not written: {exc}"
        return {"scenario_out": (f"{stem}.yaml", text)}, ""


def _spatial_optimum_figure(scenario, entry, title):
    """A spatial design's optimum: its first case's equilibrium drawn in 3-D on the
    optimised mechanism (its projections beside)."""
    chain, loads = with_design(scenario.chain, scenario.loads,
                               engine_values(scenario.data, entry["variables"]))
    return spatial_entry_figure(SimpleNamespace(chain=chain, loads=loads, units=scenario.units),
                                entry["cases"][0], f"{title}: the optimum")


def _goal_text(t):
    if t["kind"] == "equal":
        return f"= {number(t['value'], 6)}"
    if t["kind"] == "bound":
        lo, hi = t.get("min"), t.get("max")
        if lo is None:
            return f"<= {number(hi, 6)}"
        return f">= {number(lo, 6)}" if hi is None else f"in [{number(lo, 6)}, {number(hi, 6)}]"
    return "fit " + ", ".join(number(g, 4) for g in t["fit"])


register(DesignKind())
