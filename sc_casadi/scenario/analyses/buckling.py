"""The ``buckling`` analysis: critical load factors and modes about rest, optionally the
stiffness along the loaded path."""

from ...analysis.buckling import buckling_loads
from ...analysis.buckling_path import buckling_path
from ...plotting.buckling import buckling_figure
from ..options import buckling_options
from ..results_schema import BUCKLING_RESULT
from ..schema import BUCKLING
from ..text import number, table
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["BucklingKind"]


class BucklingKind(AnalysisKind):
    name = "buckling"
    spec = BUCKLING
    result_schema = BUCKLING_RESULT
    plot_data_key = "modes"
    options = staticmethod(buckling_options)

    def run(self, runner, analysis):
        o = analysis.options
        res = buckling_loads(runner.chain, runner.loads, max_factor=o["max_factor"],
                             count=o["count"])
        entry = dict(res.as_dict())
        entry["type"] = "buckling"
        raw = {"buckling": res}
        if o["path"] is not None:
            path = buckling_path(runner.chain, runner.loads, max_factor=o["path"]["max_factor"],
                                 num=o["path"]["num"])
            pd = dict(path.as_dict())
            entry["path"] = pd
            raw["path"] = path
            if not pd.get("converged", True):
                entry["converged"] = False
                msg = pd.get("message") or "the load path did not converge"
                entry["message"] = "; ".join(m for m in (entry.get("message"), f"path: {msg}")
                                             if m)
        return raw, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "load_factors" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        lf = entry.get("load_factors") or []
        nxt = ", ".join(number(v, 5) for v in lf[1:4])
        return ([f"{label}: {state_word(entry)}; critical load factor "
                 f"{number(entry.get('critical_load_factor'), 6)}"
                 + (f" (next: {nxt})" if nxt else "")] + note_lines(entry))

    def comparison_lines(self, variants, index, length_unit, force_unit):
        """A table variant -> critical load factor (and the next one)."""
        rows = [("variant", "critical load factor", "next")]
        for v in variants:
            e = v["analyses"][index]
            lf = e.get("load_factors") or []
            rows.append((v["name"], number(e.get("critical_load_factor"), 8) if e["converged"]
                         else "FAILED", number(lf[1], 6) if len(lf) > 1 else ""))
        return [f"buckling [{index + 1}] across the variants:"] + table(rows)

    def figure(self, scenario, entry, title):
        return buckling_figure(scenario, entry, title)


register(BucklingKind())
