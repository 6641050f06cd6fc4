"""The ``sweep`` analysis: equilibria along a range of load factors, each from the last, and
the force-deflection curve of one point."""

import contextlib
import math

from ...analysis.equilibrium import sweep_equilibrium
from ...plotting.sweep import sweep_figure
from ..schema import SWEEP, SWEEP_RESULT
from ..text import number
from .base import AnalysisKind, note_lines, register, state_word
from .equilibrium import as_solved

__all__ = ["SweepKind"]


class SweepKind(AnalysisKind):
    name = "sweep"
    spec = SWEEP
    result_schema = SWEEP_RESULT
    plot_data_key = "cases"

    def run(self, runner, analysis):
        o = analysis.options
        factors = o["load_factors"]
        chain = runner.auto_chain(max(factors, key=abs))
        with _progress_bar(runner.progress, len(factors)) as progress:
            sw = sweep_equilibrium(chain, runner.loads, factors, initial=o["initial"],
                                   progress=progress, **runner.solver_kw)
        entry = dict(sw.as_dict())
        for case, case_entry in zip(sw.cases, entry["cases"]):
            runner.annotate(case, case_entry)
        entry["curve"] = _curve(chain, sw, o["point"])
        entry["message"] = sw.message  # the first failing case's reason, or empty
        return sw, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "cases" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        cases = entry["cases"]
        good = sum(1 for c in cases if c.get("converged"))
        lf = entry.get("load_factors") or [None]
        curve = entry.get("curve") or {}
        disp = [d for d in curve.get("displacement") or [] if d is not None]
        lines = [f"{label}: {state_word(entry)}; {len(cases)} cases, load factor "
                 f"{number(lf[0])} to {number(lf[-1])}, {good} converged"]
        if disp:
            lines.append(f"     {curve.get('point')} displacement from rest: "
                         f"{number(min(disp), 5)} to {number(max(disp), 5)} {length_unit}")
        return lines + note_lines(entry)

    def figure(self, scenario, entry, title):
        cases = entry.get("cases") or [{}]
        return sweep_figure(as_solved(scenario, cases[-1].get("q")), entry, title)


@contextlib.contextmanager
def _progress_bar(enabled, total):
    """A tqdm bar on stderr for the cases of a sweep; yields the ``progress`` callback."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm  # only when stderr is a terminal: tqdm's import is not free

    bar = tqdm(total=total, desc="sweep", unit="case", leave=False, dynamic_ncols=True)
    try:
        yield lambda i, case: bar.update(1)
    finally:
        bar.close()


def _curve(chain, sweep, name):
    rest = _rest_poses(chain)
    r = rest.get(name)
    out = {"point": name, "rest": r.as_dict(), "x": [], "y": [], "angle_deg": [],
           "displacement": []}
    for case in sweep.cases:
        pose = case.points.get(name) or case.frames.get(name)
        out["x"].append(pose.x)
        out["y"].append(pose.y)
        out["angle_deg"].append(pose.angle_deg)
        out["displacement"].append(math.hypot(pose.x - r.x, pose.y - r.y))
    return out


def _rest_poses(chain):
    """World poses of every frame and point of the unloaded chain (points win on a clash)."""
    frames, points, _ = chain.model().evaluate(chain.rest(), chain.parameters())
    return {**frames, **points}


register(SweepKind())
