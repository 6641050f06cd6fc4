"""The ``design`` analysis: optimal statics (:func:`~sc_casadi.analysis.design.optimize_design`)
of the scenario's mechanism under its loads, verified by loading the optimum from rest."""

from ...analysis.design import Target, optimize_design
from ...errors import ModelError
from ..schema import DESIGN, DESIGN_RESULT
from ..text import number
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["DesignKind", "targets_of", "variables_of"]


def variables_of(options):
    """``{name: (lower, upper[, initial])}`` of the scenario's ``variables``."""
    out = {}
    for name, v in options["variables"].items():
        out[name] = (v["lower"], v["upper"]) + ((v["initial"],) if "initial" in v else ())
    return out


def targets_of(options):
    """The :class:`~sc_casadi.analysis.design.Target` list of the scenario's ``targets``."""
    out = []
    for i, t in enumerate(options.get("targets") or []):
        bounds = [k for k in ("lower", "upper") if k in t]
        if "equal" in t and bounds:
            raise ModelError(f"design target {i} ({t['quantity']}): give equal, or lower "
                             "and/or upper, not both")
        if "equal" in t:
            out.append(Target.equal(t["quantity"], t["equal"]))
        elif bounds:
            out.append(Target.bound(t["quantity"], t.get("lower"), t.get("upper")))
        else:
            raise ModelError(f"design target {i} ({t['quantity']}): give equal, lower or "
                             "upper")
    return out


class DesignKind(AnalysisKind):
    name = "design"
    spec = DESIGN
    result_schema = DESIGN_RESULT
    plot_data_key = None

    def run(self, runner, analysis):
        opts = analysis.options
        res = optimize_design(runner.chain, runner.loads, variables_of(opts), targets_of(opts),
                              minimize=opts.get("minimize"),
                              stability_margin=float(opts.get("stability_margin", 0.0)),
                              options=runner.solver_kw.get("options"))
        entry = res.as_dict()
        entry["type"] = "design"
        return res, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "values" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        verdict = "verified" if entry.get("verified") else "NOT verified"
        lines = [f"{label}: {state_word(entry)} ({entry.get('ipopt_status')}, "
                 f"{entry.get('iterations')} iterations; {verdict})"]
        lines += [f"     {name} = {number(v, 6)}" for name, v in entry["values"].items()]
        for t in entry.get("targets") or []:
            got = ", ".join(number(a, 6) for a in t.get("achieved") or [])
            lines.append(f"     target {t['name']}: {got}"
                         + (" (active)" if t.get("active") and t["kind"] == "bound" else ""))
        return lines + note_lines(entry)

    def figure(self, scenario, entry, title):
        # The scenario draws its start design; the optimum's drawing is not made yet.
        return None


register(DesignKind())
