"""The figure of a ``sweep`` entry: the mechanism at a few load factors and the
force-deflection curve of the tracked point."""

import math

from ..model.loads import Force, Tendon
from .mechanism import (
    draw_mechanism,
    finite_q,
    legend_extras,
    new_figure,
    q_of,
    setup_axes,
    wrapped_title,
)

__all__ = ["sweep_figure", "load_axis"]


def load_axis(scenario, factors):
    """The y axis of a force-deflection curve: the force itself when there is only one."""
    loads = scenario.loads
    unit = scenario.units["force"]
    if len(loads) == 1 and isinstance(loads[0], Force):
        mag = math.hypot(*loads[0].value)
        return [f * mag for f in factors], f"force at {loads[0].at} [{unit}]"
    if len(loads) == 1 and isinstance(loads[0], Tendon):
        return [f * loads[0].tension for f in factors], f"tendon tension [{unit}]"
    return list(factors), "load factor λ [-] (every load x λ)"


def _loads_text(scenario, limit=3):
    """The loads at load factor 1, in words: ``tendon 10 N; force at pad (0.5, 0) N``."""
    lu, fu = scenario.units["length"], scenario.units["force"]
    words = []
    for ld in scenario.loads:
        if isinstance(ld, Force):
            words.append(f"force at {ld.at} ({ld.value[0]:.3g}, {ld.value[1]:.3g}) {fu}")
        elif isinstance(ld, Tendon):
            words.append(f"tendon {ld.tension:.3g} {fu}")
        elif getattr(ld, "kind", "") == "moment":
            words.append(f"moment on {ld.frame} {ld.value:.3g} {fu} {lu}")
        else:
            words.append(getattr(ld, "kind", type(ld).__name__.lower()))
    more = len(words) - limit
    return "; ".join(words[:limit]) + (f"; and {more} more" if more > 0 else "")


def sweep_figure(scenario, entry, title):
    """The figure of a results.json sweep ``entry``."""
    chain = scenario.chain
    cases = entry.get("cases") or []
    curve = entry.get("curve") or {}
    fig = new_figure((11.5, 5.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    draw_mechanism(ax1, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    good = [i for i, c in enumerate(cases) if c.get("converged") and finite_q(c.get("q", {}))]
    if good:
        picks = sorted({good[round(k * (len(good) - 1) / 4)] for k in range(5)})
        from matplotlib import colormaps  # see new_figure

        cmap = colormaps["viridis"]
        for j, i in enumerate(picks):
            c = cases[i]
            q = q_of(chain, c["q"])
            draw_mechanism(ax1, chain, q, color=cmap(0.1 + 0.8 * j / max(len(picks) - 1, 1)),
                           label=f"load factor {c['load_factor']:.3g}",
                           show_points=(j == len(picks) - 1), lw=1.6,
                           loads=scenario.loads if j == len(picks) - 1 else (),
                           force_unit=scenario.units["force"],
                           load_factor=c.get("load_factor") or 0.0)
    setup_axes(ax1, scenario, f"{title}: shapes along the sweep")
    legend_extras(ax1, scenario, fontsize=7)

    unit = scenario.units["length"]
    name = curve.get("point", "?")
    factors = entry.get("load_factors") or []
    yvals, ylabel = load_axis(scenario, factors)
    ok = [bool(c.get("converged")) for c in cases]
    disp = curve.get("displacement") or []
    xs, ys = curve.get("x") or [], curve.get("y") or []
    rest = curve.get("rest") or {}
    if rest.get("x") is not None and rest.get("y") is not None:
        dx = [None if x is None else x - rest["x"] for x in xs]
        dy = [None if y is None else y - rest["y"] for y in ys]
    else:
        dx = dy = []
    for series, lab, style in ((disp, f"|displacement| of {name}", "-"),
                               (dx, f"x displacement of {name}", "--"),
                               (dy, f"y displacement of {name}", ":")):
        pts = [(d, y) for d, y, g in zip(series, yvals, ok) if g and d is not None]
        if pts:
            ax2.plot([p[0] for p in pts], [p[1] for p in pts], style, marker=".", ms=3,
                     label=lab)
    bad = [(d, y) for d, y, g in zip(disp, yvals, ok) if not g and d is not None]
    if bad:
        ax2.plot([b[0] for b in bad], [b[1] for b in bad], "x", color="red",
                 label="not converged")
    ax2.set_xlabel(f"displacement of {name} from rest [{unit}]")
    ax2.set_ylabel(ylabel)
    what = "load-deflection" if ylabel.startswith("load factor") else "force-deflection"
    if what == "load-deflection":  # what λ = 1 is, on the axes
        ax2.text(0.02, 0.98, "at λ = 1:\n" + _loads_text(scenario).replace("; ", "\n"),
                 transform=ax2.transAxes, va="top", ha="left", fontsize=7,
                 bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
    ax2.set_title(wrapped_title(f"{title}: {what}"), fontsize=10)
    ax2.grid(True, lw=0.4, alpha=0.5)
    ax2.axvline(0.0, color="0.6", lw=0.6)
    ax2.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
