"""The ``stiffness`` analysis: the tangent stiffness at an equilibrium, joint and cartesian."""

from ...analysis.stiffness import tangent_stiffness
from ...plotting.contact import contact_figure
from ...plotting.stiffness import stiffness_figure
from ..options import stiffness_options
from ..results_schema import STIFFNESS_RESULT
from ..schema import STIFFNESS
from ..text import matrix, number
from .base import AnalysisKind, note_lines, register, state_word
from .contact_stiffness import contact_stiffness_run, held_layout_lines
from .equilibrium import as_solved, n_auto_entry

__all__ = ["StiffnessKind", "EQUILIBRIUM_SUMMARY"]

# The keys of the equilibrium entry a stiffness entry repeats as its ``equilibrium``.
EQUILIBRIUM_SUMMARY = ("converged", "stable", "energy", "load_factor", "message", "q")


class StiffnessKind(AnalysisKind):
    name = "stiffness"
    spec = STIFFNESS
    result_schema = STIFFNESS_RESULT
    plot_data_key = "equilibrium"
    options = staticmethod(stiffness_options)

    def run(self, runner, analysis):
        if runner.scenario.contacts:  # contacts along flexures: the layout held
            return contact_stiffness_run(runner, analysis)
        eq = runner.equilibrium(analysis.options)
        whole = eq.as_dict()  # the equilibrium entry (solve.result.equilibrium_entry)
        summary = {k: whole[k] for k in EQUILIBRIUM_SUMMARY}
        st = tangent_stiffness(eq, analysis.options["at"])
        entry = dict(st.as_dict())
        entry["type"] = "stiffness"
        entry["equilibrium"] = summary | n_auto_entry(runner, eq.chain)
        if not eq.converged:
            entry["converged"] = False
            entry["message"] = "; ".join(m for m in (
                f"the equilibrium did not converge: {eq.message or 'no reason given'}",
                entry.get("message")) if m)
        return st, entry

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "eigenvalues" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        lu, fu = length_unit, force_unit
        lines = [f"{label} at {entry.get('at')}: {state_word(entry)}"
                 + ("" if (entry.get("equilibrium") or {}).get("stable", True)
                    else " (at an UNSTABLE equilibrium)"
                    if (entry.get("equilibrium") or {}).get("converged", True)
                    else " (at the configuration where the equilibrium solve stopped, not an "
                         "equilibrium)")]
        eig = entry.get("eigenvalues") or []
        lines.append("     joint stiffness eigenvalues: "
                     + (", ".join(number(v, 5) for v in eig) if eig else "n/a"))
        if len(entry.get("cartesian_stiffness") or ()) == 6:  # a spatial model's
            lines.append(f"     cartesian stiffness of (x, y, z, rx, ry, rz) [{fu}/{lu}, "
                         f"{fu}/rad, {fu} {lu}/rad]:")
        else:
            lines.append(f"     cartesian stiffness of (x, y, angle) [{fu}/{lu}, {fu}/rad, "
                         f"{fu} {lu}/rad]:")
        lines += matrix(entry.get("cartesian_stiffness"))
        if entry.get("singular"):
            lines.append("     the joint stiffness is singular")
        lines += held_layout_lines(entry)
        return lines + note_lines(entry)

    def plots(self, scenario, entry, title):
        """The mechanism at the entry's equilibrium, with the terms it was solved with
        (``n: auto`` may have raised them); with contacts along flexures the strips, the
        surfaces and the contact forces of the equilibrium whose layout is held."""
        if scenario is not None and scenario.contacts:
            eq = entry.get("equilibrium") or {}
            if not eq.get("contacts"):
                return []
            return [lambda: contact_figure(
                {n: c.surface for n, c in scenario.contacts.items()}, eq,
                f"{title} (region ends held)", scenario.units.get("length", "m"),
                scenario.units.get("force", "N"), scenario.chain,
                {c.flexure for c in scenario.contacts.values()})]
        solved = as_solved(scenario, (entry.get("equilibrium") or {}).get("n_auto"))
        return super().plots(solved, entry, title)

    def figure(self, scenario, entry, title):
        return stiffness_figure(scenario, entry, entry.get("equilibrium"), title)


register(StiffnessKind())
