"""The ``equilibrium`` analysis: the deformed configuration under the loads."""

import dataclasses

from ...plotting.equilibrium import equilibrium_figure
from ...plotting.stress import stress_figure
from ..schema import EQUILIBRIUM, EQUILIBRIUM_RESULT
from ..text import number, table
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["EquilibriumKind", "accuracy_lines", "as_solved", "flexures_table", "poses_table",
           "reactions_table"]


class EquilibriumKind(AnalysisKind):
    name = "equilibrium"
    spec = EQUILIBRIUM
    result_schema = EQUILIBRIUM_RESULT
    plot_data_key = "q"

    def run(self, runner, analysis):
        res = runner.equilibrium(analysis.options)
        return res, runner.annotate(res, res.as_dict())

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "q" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        lu, fu = length_unit, force_unit
        stable = ((", stable" if entry.get("stable") else ", UNSTABLE") if entry["converged"]
                  else "")
        steps = (entry.get("solver") or {}).get("load_steps")
        lines = [f"{label}: {state_word(entry)}{stable}; energy {number(entry.get('energy'))} "
                 f"{fu} {lu}; load factor {number(entry.get('load_factor'))}"
                 + (f", {steps} load step{'s' if steps != 1 else ''}" if steps else "")]
        lines += poses_table(entry, lu)
        lines += flexures_table(entry.get("flexures") or {}, lu, fu)
        lines += accuracy_lines(entry.get("accuracy"), lu)
        lines += reactions_table(entry.get("reactions") or {}, lu, fu)
        return lines + note_lines(entry)

    def comparison_lines(self, variants, index, length_unit, force_unit):
        """The pose of the analysis's first point (else its last frame) per variant."""
        name = None
        for v in variants:
            e = v["analyses"][index]
            source = e.get("points") or e.get("frames") or {}
            if source:
                name = next(iter(source)) if e.get("points") else list(source)[-1]
                break
        if name is None:
            return []
        rows = [("variant", f"x [{length_unit}]", f"y [{length_unit}]", "angle [deg]")]
        for v in variants:
            e = v["analyses"][index]
            pose = (e.get("points") or {}).get(name) or (e.get("frames") or {}).get(name)
            if not e["converged"] or not pose:
                rows.append((v["name"], "FAILED" if not e["converged"] else "n/a", "", ""))
                continue
            rows.append((v["name"], number(pose.get("x"), 8), number(pose.get("y"), 8),
                         number(pose.get("angle_deg"), 8)))
        return [f"equilibrium [{index + 1}] across the variants, {name}:"] + table(rows)

    def figure(self, scenario, entry, title):
        return equilibrium_figure(scenario, entry, title)

    def plots(self, scenario, entry, title):
        """The deformed mechanism, then its flexures' stress (file ``NN-equilibrium-2``)."""
        scenario = as_solved(scenario, entry.get("q"))
        makers = super().plots(scenario, entry, title)
        if makers and getattr(scenario.chain, "space", "") != "spatial" and any(
                e.kind == "flexure" for e in scenario.chain.elements):
            makers.append(lambda: stress_figure(scenario, entry, title))
        return makers


def poses_table(entry, length_unit, limit=12):
    """The entry's points (else its frames): x, y and angle, at most ``limit`` rows."""
    points = entry.get("points") or {}
    source = points if points else (entry.get("frames") or {})
    if any("z" in p for p in source.values()):  # a spatial model: x, y, z
        rows = [("point" if points else "frame", f"x [{length_unit}]", f"y [{length_unit}]",
                 f"z [{length_unit}]")]
        rows += [(name, number(p.get("x")), number(p.get("y")), number(p.get("z")))
                 for name, p in list(source.items())[:limit]]
        return table(rows)
    rows = [("point" if points else "frame", f"x [{length_unit}]", f"y [{length_unit}]",
             "angle [deg]")]
    for name, p in list(source.items())[:limit]:
        rows.append((name, number(p.get("x")), number(p.get("y")), number(p.get("angle_deg"))))
    lines = table(rows)
    if len(source) > limit:
        lines.append(f"     ... and {len(source) - limit} more in results.json")
    return lines


def as_solved(scenario, q):
    """``scenario`` with its chain at the number of terms the entry's ``q`` has (``n: auto``
    may have raised them), so the figures draw what was solved."""
    if not q:
        return scenario
    chain = scenario.chain.with_elements(
        lambda e: dataclasses.replace(e, n=len(q[e.name]))
        if e.kind == "flexure" and e.model == "smooth_curvature" and e.name in q
        and len(q[e.name]) != e.nq else e)
    return scenario if chain == scenario.chain else dataclasses.replace(scenario, chain=chain)


def accuracy_lines(accuracy, lu):
    """One line: the truncation estimate's bound on the points, and the n it is for."""
    if not accuracy or not accuracy.get("converged"):
        return [f"     accuracy: not estimated ({accuracy['message']})"] if accuracy else []
    ns = sorted({f["n"] for f in (accuracy.get("flexures") or {}).values()})
    if not ns:
        return []
    verdict = "within" if accuracy.get("within_tolerance") else "ABOVE"
    return [f"     accuracy (n = {', '.join(map(str, ns))} against n + 2): points within "
            f"{number(accuracy.get('max_position'), 2)} {lu} and "
            f"{number(accuracy.get('max_angle_deg'), 2)} deg, {verdict} the tolerance "
            f"{number(accuracy.get('tolerance'))}"]


def flexures_table(flexures, lu, fu):
    """One row per flexure: the largest curvature, where, the strain and stress there, and
    the safety factor, flagged when the stress is above the allowable."""
    if not flexures:
        return []
    rows = [("flexure", f"max |kappa| [1/{lu}]", f"at s [{lu}]", "strain",
             f"stress [{fu}/{lu}^2]", "safety")]
    for name, f in flexures.items():
        safety = number(f.get("safety_factor"), 3) if f.get("safety_factor") is not None else "-"
        if f.get("over_allowable"):
            safety += " ABOVE THE ALLOWABLE"
        rows.append((name, number(f.get("max_curvature"), 4), number(f.get("at_s"), 4),
                     number(f.get("max_strain"), 4) if f.get("max_strain") is not None else "-",
                     number(f.get("max_stress"), 4) if f.get("max_stress") is not None else "-",
                     safety))
    return table(rows)


def reactions_table(reactions, lu, fu):
    """Constraint forces: what each closure or contact applies on its first point."""
    if not reactions:
        return []
    rows = [("reaction", "on point", f"fx [{fu}]", f"fy [{fu}]", f"moment [{fu} {lu}]",
             "contact")]
    for name, r in reactions.items():
        force = r.get("force") or [None, None]
        if r.get("kind") == "contact":
            state = (f"touching, {number(r.get('normal_force'), 4)} {fu}" if r.get("active")
                     else f"open, gap {number(r.get('gap'), 3)} {lu}")
        else:
            state = ""
        rows.append((name, str(r.get("point", "")), number(force[0]), number(force[1]),
                     number(r.get("moment")), state))
    return table(rows)


register(EquilibriumKind())
