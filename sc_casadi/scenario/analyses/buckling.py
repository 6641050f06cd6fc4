"""The ``buckling`` analysis: critical load factors and modes about rest, optionally the
stiffness along the loaded path."""

from ...analysis.buckling import buckling_loads
from ...analysis.buckling_path import buckling_path
from ...plotting.buckling import buckling_figure
from ...plotting.spatial import spatial_path_figure, spatial_post_buckled_figure
from ..options import buckling_options
from ..results_schema import BUCKLING_RESULT
from ..schema import BUCKLING
from ..text import number, table
from ..yamlio import Doc
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["BucklingKind"]


class BucklingKind(AnalysisKind):
    name = "buckling"
    spec = BUCKLING
    result_schema = BUCKLING_RESULT
    plot_data_key = "modes"
    options = staticmethod(buckling_options)

    def check(self, scenario, analysis):
        """A ``path`` follows closures only: refused where the mechanism has contacts (at a
        point or along a flexure), which may open or close along the path."""
        if analysis.options.get("path") is None:
            return
        contacts = [name for name, con in getattr(scenario.chain, "constraints", {}).items()
                    if not getattr(con, "equality", True)] + list(scenario.contacts or ())
        if contacts:
            raise Doc(scenario.file, scenario.lines).error(
                ("analyses", analysis.index, "buckling", "path"),
                f"the buckling path follows closures (equalities) only, and this mechanism "
                f"has contacts ({', '.join(map(str, contacts))}), which may open or close "
                "along the path; remove 'path' (buckling about rest takes contacts touching "
                "at rest as constraints), or follow the load with a 'sweep'")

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
                 + (f" (next: {nxt})" if nxt else "")] + path_lines(entry.get("path"))
                + note_lines(entry))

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

    def plots(self, scenario, entry, title):
        """A spatial entry with a ``path`` adds two figures to its modes' (the planar figure
        has them as panels): the post-buckled shapes in 3-D with projections, and the load
        path (load factor against the buckling coordinate, the stiffness along it)."""
        makers = super().plots(scenario, entry, title)
        if (makers and isinstance(entry.get("path"), dict)
                and getattr(scenario.chain, "space", "") == "spatial"):
            makers += [lambda: spatial_post_buckled_figure(scenario, entry, title),
                       lambda: spatial_path_figure(scenario, entry, title)]
        return makers


def path_lines(path):
    """The path's line of the summary: its critical points along the load factor and where
    its post-buckled branch runs (stable or not), or nothing without a path."""
    if not isinstance(path, dict):
        return []
    cps = [cp for cp in path.get("critical_points") or [] if isinstance(cp, dict)]
    found = ", ".join(f"{cp.get('kind', 'critical point')} at {number(cp.get('load_factor'), 6)}"
                      for cp in cps[:4]) or "no critical point"
    post = [c for c in path.get("post_buckled_cases") or [] if isinstance(c, dict)]
    if post:
        stable = all(c.get("stable") for c in post)
        found += (f"; post-buckled from {number(post[0].get('load_factor'), 5)} to "
                  f"{number(post[-1].get('load_factor'), 5)}"
                  + ("" if stable else " (not all stable)"))
    note = path.get("message")
    return [f"     path: {found}"] + ([f"     path note: {note}"] if note else [])


register(BucklingKind())
