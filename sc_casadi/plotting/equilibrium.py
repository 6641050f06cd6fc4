"""The figure of an ``equilibrium`` entry: the deformed mechanism over the undeformed one
(dashed grey), with named points, tendon routes and force directions."""

from .mechanism import finite_q, mechanism_figure, q_of

__all__ = ["equilibrium_figure"]


def equilibrium_figure(scenario, entry, title):
    """The figure of a results.json equilibrium ``entry``, or None without coordinates."""
    if not entry.get("q") or not finite_q(entry["q"]):
        return None
    q = q_of(scenario.chain, entry["q"])
    state = "stable" if entry.get("stable") else "unstable"
    if not entry.get("converged"):
        state = "NOT converged"
    factor = entry.get("load_factor", 1.0)
    return mechanism_figure(scenario, q, title=f"{title}: load factor {factor:.4g}, {state}",
                            load_factor=factor if factor is not None else 1.0)
