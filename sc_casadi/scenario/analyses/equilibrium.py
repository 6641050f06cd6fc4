"""The ``equilibrium`` analysis: the deformed configuration under the loads."""

import dataclasses
import math

from ...analysis.contact_accuracy import contact_truncation
from ...analysis.defaults import ESTIMATE_FACTOR
from ...plotting.contact import contact_figure
from ...plotting.equilibrium import equilibrium_figure
from ...plotting.stress import stress_figure
from ...solve.contact import solve_contact
from ..options import equilibrium_options
from ..results_schema import EQUILIBRIUM_RESULT
from ..schema import EQUILIBRIUM
from ..text import number, table
from .base import AnalysisKind, note_lines, register, state_word

__all__ = ["EquilibriumKind", "accuracy_lines", "as_solved", "contact_entry", "contact_run",
           "contacts_table", "flexures_table", "n_auto_entry", "poses_table",
           "reactions_table"]


class EquilibriumKind(AnalysisKind):
    name = "equilibrium"
    spec = EQUILIBRIUM
    result_schema = EQUILIBRIUM_RESULT
    plot_data_key = "q"
    options = staticmethod(equilibrium_options)

    def run(self, runner, analysis):
        if runner.scenario.contacts:
            return contact_run(runner, analysis)
        res = runner.equilibrium(analysis.options)
        entry = runner.annotate(res, res.as_dict())
        entry.update(n_auto_entry(runner, res.chain))
        return res, runner.diagnose(res, entry, analysis.options.get("load_factor", 1.0))

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "q" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        lu, fu = length_unit, force_unit
        stable = ((", stable" if entry.get("stable") else ", UNSTABLE") if entry["converged"]
                  else "")
        steps = (entry.get("solver") or {}).get("load_steps")
        asked = entry.get("requested_load_factor")
        reached = (f"load factor {number(entry.get('load_factor'))}" if asked is None else
                   f"stopped at load factor {number(entry.get('load_factor'))} of "
                   f"{number(asked)} asked for")
        lines = [f"{label}: {state_word(entry)}{stable}; energy {number(entry.get('energy'))} "
                 f"{fu} {lu}; {reached}"
                 + (f", {steps} load step{'s' if steps != 1 else ''}" if steps else "")]
        if not entry["converged"]:
            lines.append(f"     not an equilibrium: the configuration where the solve "
                         f"stopped (load factor {number(entry.get('load_factor'))}):")
        lines += poses_table(entry, lu)
        lines += flexures_table(entry.get("flexures") or {}, lu, fu)
        lines += accuracy_lines(entry.get("accuracy"), lu)
        lines += reactions_table(entry.get("reactions") or {}, lu, fu)
        lines += contacts_table(entry.get("contacts") or {}, lu, fu)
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
        """The deformed mechanism, then its flexures' stress (file ``NN-equilibrium-2``; a
        spatial mechanism's: both bendings, the torsion and the equivalent stress along each
        flexure); with contacts along flexures the strips, the surfaces and the contact
        forces."""
        if scenario is not None and scenario.contacts:
            if not entry.get("contacts"):
                return []
            return [lambda: contact_figure(
                {n: c.surface for n, c in scenario.contacts.items()}, entry, title,
                scenario.units.get("length", "m"), scenario.units.get("force", "N"),
                scenario.chain, {c.flexure for c in scenario.contacts.values()})]
        scenario = as_solved(scenario, entry.get("n_auto"))
        makers = super().plots(scenario, entry, title)
        if makers and any(e.kind == "flexure" for e in scenario.chain.elements):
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


def n_auto_entry(runner, chain):
    """``{"n_auto": {flexure: {field: value}}}``: each ``n: auto`` flexure of ``chain`` (the
    one solved) whose fields differ from the scenario's (``runner.chain``), the fields
    that do (``n``; a spatial flexure's Magnus ``steps``, which ``n: auto`` raises where
    the pose integration is its floor; a planar flexure's ``quadrature_nodes``, null where
    raised to its ``n``'s default); empty (no key) where none differs. The one record of
    what was solved: :func:`as_solved` draws the figures from it."""
    given = runner.chain
    out = {}
    for name in sorted(runner.auto_n):
        was, now = given.element(name), chain.element(name)
        changed = {f.name: _plain(getattr(now, f.name)) for f in dataclasses.fields(now)
                   if getattr(now, f.name) != getattr(was, f.name)}
        if changed:
            out[name] = changed
    return {"n_auto": out} if out else {}


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


def as_solved(scenario, n_auto):
    """``scenario`` with its chain's flexures as solved: each field an entry's ``n_auto``
    (:func:`n_auto_entry`) records set on its flexure, so the figures draw exactly the
    model ``n: auto`` ended with (its terms and, for a spatial flexure, its Magnus steps);
    ``scenario`` itself without the record."""
    if not n_auto:
        return scenario

    def solved(e):
        fields = {k: tuple(v) if isinstance(getattr(e, k), tuple) else v
                  for k, v in n_auto[e.name].items()}
        return dataclasses.replace(e, **fields)

    chain = scenario.chain.with_elements(lambda e: solved(e) if e.name in n_auto else e)
    return dataclasses.replace(scenario, chain=chain)


def accuracy_lines(accuracy, lu):
    """One line: the truncation estimate's bound on the points, and the n it is for."""
    if not accuracy or not accuracy.get("converged"):
        return [f"     accuracy: not estimated ({accuracy['message']})"] if accuracy else []
    ns = sorted({f["n"] for f in (accuracy.get("flexures") or {}).values()})
    if not ns:
        return []
    verdict = "within" if accuracy.get("within_tolerance") else "ABOVE"
    stress = accuracy.get("max_stress")
    # relative to the peak, or to the loads' stress where the floor applies (accuracy.py)
    peak = (f", peak stress within {number(stress, 2)} (relative to the peak, or to the "
            f"loads' stress in a nearly straight flexure)" if stress is not None else "")
    react = (f", reactions within {number(accuracy['max_reaction'], 2)} (relative to the "
             f"force scale)" if accuracy.get("reactions") else "")
    return [f"     accuracy (n = {', '.join(map(str, ns))} against n + 2): points within "
            f"{number(accuracy.get('max_position'), 2)} {lu} and "
            f"{number(accuracy.get('max_angle_deg'), 2)} deg{peak}{react}; "
            f"{ESTIMATE_FACTOR:g} x each estimate {verdict} the tolerance "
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
    # a spatial mechanism's: force [fx, fy, fz] and moment [mx, my, mz]
    spatial = any(isinstance(r.get("moment"), list) for r in reactions.values())
    axes = ("fx", "fy", "fz", "mx", "my", "mz") if spatial else ("fx", "fy", "moment")
    rows = [("reaction", "on point", *(f"{a} [{fu}{'' if a[0] == 'f' else ' ' + lu}]"
                                       for a in axes), "contact")]
    for name, r in reactions.items():
        force = r.get("force") or [None] * (3 if spatial else 2)
        moment = r.get("moment")
        values = [*force, *(moment if isinstance(moment, list) else [moment])]
        if r.get("kind") == "contact":
            state = (f"touching, {number(r.get('normal_force'), 4)} {fu}" if r.get("active")
                     else f"open, gap {number(r.get('gap'), 3)} {lu}")
        else:
            state = ""
        rows.append((name, str(r.get("point", "")), *(number(v) for v in values), state))
    return table(rows)


def contact_run(runner, analysis):
    """The equilibrium of a model with contacts along flexures (:func:`solve_contact`),
    with its truncation estimate unless ``accuracy.estimate`` is false."""
    opts = analysis.options
    res = solve_contact(runner.chain, runner.loads, runner.scenario.contacts,
                        options=(runner.solver_kw.get("options")),
                        load_factor=opts.get("load_factor", 1.0), truncation=runner.estimate)
    return res, contact_entry(runner, res)


def contact_entry(runner, res):
    """The results.json entry of a :class:`~sc_casadi.solve.contact.ContactResult`: its
    equilibrium with the contacts, each strip sampled for the plots, and the truncation
    estimate held to the runner's tolerance."""
    entry = res.as_dict()
    for name in entry["contacts"]:
        s, xy, _, _ = res.strip(name, 60)
        entry["contacts"][name]["strip"] = {"s": s.tolist(), "x": xy[:, 0].tolist(),
                                            "y": xy[:, 1].tolist()}
    est = contact_truncation(res, runner.tolerance)
    if est is not None:
        if "max_angle" in est:
            est["max_angle_deg"] = math.degrees(est.pop("max_angle"))
        est = {**est, "tolerance": est.pop("tolerance"),
               "within_tolerance": est.pop("within_tolerance")}
        entry["accuracy"] = est
        if est["converged"] is False and est["message"].startswith("no truncation estimate"):
            entry["events"] = list(entry.get("events", [])) + [est["message"]]
        elif not est["within_tolerance"]:
            nan = float("nan")
            others = [est.get(k, nan) for k in ("max_position", "max_boundary", "max_stress",
                                               "max_force")] + [math.radians(
                est.get("max_angle_deg", nan))]
            worst = max(est.get("reactions") or {}, default=None,
                        key=lambda k: max(est["reactions"][k].values()))
            react = (f", and reaction {worst!r} {est['max_reaction']:.3g} (the worst: "
                     f"relative to the mechanism's force scale)"
                     if worst is not None and est["max_reaction"] >= max(others) else "")
            entry["events"] = list(entry.get("events", [])) + [
                f"truncation estimate above the tolerance {runner.tolerance:g} "
                f"({ESTIMATE_FACTOR:g} x each estimate): a point moves "
                f"{est.get('max_position', nan):.3g} and a contact boundary "
                f"{est.get('max_boundary', nan):.3g} (fractions of the length), "
                f"the angles {est.get('max_angle_deg', nan):.3g} deg, the peak stress "
                f"{est.get('max_stress', nan):.3g} (relative to the peak, or to the "
                f"loads' stress in a nearly straight flexure) and a contact force "
                f"{est.get('max_force', nan):.3g} (relative to the largest){react} with "
                "n + 2 terms; raise the flexures' n"]
    return entry


def contacts_table(contacts, lu, fu):
    """Per contact along a flexure: state, resultant, regions, the largest force."""
    if not contacts:
        return []
    rows = [("contact", "state", f"fx [{fu}]", f"fy [{fu}]", f"regions (s) [{lu}]",
             f"largest concentrated [{fu}]")]
    for name, c in contacts.items():
        force = c.get("force") or [None, None]
        regions = ", ".join(
            number(r["from_s"], 5) if r["from_s"] == r["to_s"]
            else f"{number(r['from_s'], 5)}-{number(r['to_s'], 5)}" for r in c.get("regions", []))
        conc = [math.hypot(*f["force"]) for f in c.get("forces", [])
                if f.get("kind") == "concentrated"]
        state = "touching" if c.get("active") else f"open, gap {number(c.get('gap'), 3)} {lu}"
        rows.append((name, state, number(force[0]), number(force[1]), regions or "-",
                     number(max(conc)) if conc else "-"))
    return ["contacts along flexures:"] + table(rows)


register(EquilibriumKind())
