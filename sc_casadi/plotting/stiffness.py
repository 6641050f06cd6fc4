"""The figure of a ``stiffness`` entry: the mechanism at its equilibrium with the compliance
ellipse of the point (how far it moves under a unit force in each direction)."""

import math

import numpy as np

from .mechanism import configuration, finite_q, mechanism_figure, q_of

__all__ = ["stiffness_figure"]


def stiffness_figure(scenario, entry, raw_eq_entry, title):
    """The figure of a results.json stiffness ``entry`` at its equilibrium ``raw_eq_entry``
    (the entry's ``equilibrium``), or None without its coordinates."""
    eq = raw_eq_entry
    if eq is None or not eq.get("q") or not finite_q(eq["q"]):
        return None
    q = q_of(scenario.chain, eq["q"])
    at = entry.get("at")
    comp = entry.get("cartesian_compliance")

    def ellipse(ax):
        if not at or not comp:
            return
        frames, points = configuration(scenario.chain, q)
        p = points.get(at) or frames.get(at)
        c = np.array(comp, dtype=float)[:2, :2]
        if not np.all(np.isfinite(c)):
            return
        w, v = np.linalg.eigh(0.5 * (c + c.T))
        w = np.clip(w, 0.0, None)
        if w.max() <= 0:
            return
        scale = 0.15 * scenario.chain.characteristic_length() / math.sqrt(w.max())
        t = np.linspace(0, 2 * math.pi, 121)
        pts = v @ (np.sqrt(w)[:, None] * np.vstack([np.cos(t), np.sin(t)])) * scale
        ax.plot(p.x + pts[0], p.y + pts[1], color="#9467bd", lw=1.3,
                label=f"compliance ellipse at {at} (scaled)")

    return mechanism_figure(scenario, q, title=f"{title}: stiffness at {at or '(joints)'}",
                            label="equilibrium", extra=ellipse)
