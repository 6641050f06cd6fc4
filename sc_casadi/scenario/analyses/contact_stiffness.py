"""The ``stiffness`` analysis of a model with contacts along flexures: the tangent stiffness
of the contact equilibrium path, its region ends held and its point contacts free to slide
(:func:`~sc_casadi.analysis.contact_stiffness.contact_stiffness`: its module docstring says
how it compares with the stiffness with the regions moving).

The entry is the stiffness's (``joint_stiffness`` in the split mechanism's coordinates,
``cartesian_stiffness`` and ``cartesian_compliance`` at ``at``), with ``layout_held: true``
and, under ``equilibrium``, the contact equilibrium's entry (its ``contacts`` and
``layouts``: the regions held).
"""

from ...analysis.contact_stiffness import HELD_LAYOUT, contact_stiffness
from ...solve.contact import solve_contact
from .equilibrium import contact_entry

__all__ = ["contact_stiffness_run", "held_layout_lines"]


def contact_stiffness_run(runner, analysis):
    """``(StiffnessResult, entry)`` of the stiffness ``analysis`` of a model with contacts
    along flexures, solved by the contact solver at the analysis's load factor."""
    opts = analysis.options
    res = solve_contact(runner.chain, runner.loads, runner.scenario.contacts,
                        options=runner.solver_kw.get("options"),
                        load_factor=opts.get("load_factor", 1.0), truncation=runner.estimate)
    st = contact_stiffness(res, opts.get("at"))
    entry = dict(st.as_dict())
    entry["type"] = "stiffness"
    entry["layout_held"] = True
    entry["equilibrium"] = contact_entry(runner, res)
    return st, entry


def held_layout_lines(entry):
    """One summary line: which stiffness a contact model's is."""
    return [f"     with {HELD_LAYOUT}"] if entry.get("layout_held") else []
