"""The figures of a ``design`` entry: the mechanism before (the start design, faint) and after
(the optimum, solid) in every load case, and IPOPT's iterations (objective and constraint
violation)."""

import dataclasses

import numpy as np

from ..analysis.design import with_design
from .mechanism import (
    COLORS,
    draw_mechanism,
    finite_q,
    legend_extras,
    new_figure,
    q_of,
    setup_axes,
)

__all__ = ["design_shapes_figure", "design_history_figure", "draw_design"]


def draw_design(ax, scenario, entry, values, *, label_cases=True):
    """Draw the design ``entry`` of ``scenario`` on ``ax``: the start chain at rest (dashed),
    each case at the start (faint) and at the optimum (solid), one colour per case.
    ``values`` are the optimal variables as ``optimize_design`` names them
    (:func:`~sc_casadi.analysis.design.with_design`). Return the number of cases drawn."""
    start = scenario.chain
    best, loads = with_design(start, scenario.loads, values)
    final_n = (entry.get("accuracy") or {}).get("n") or {}  # n raised to be accurate
    if final_n:
        best = best.with_elements(lambda e: dataclasses.replace(e, n=final_n[e.name])
                                  if e.name in final_n else e)
    factors = entry.get("load_factors") or [1.0] * len(entry["cases"])
    draw_mechanism(ax, start, start.rest(), rest=True, label="undeformed (start)",
                   show_points=False)
    before = entry.get("start_cases") or []
    drawn = 0
    for k, case in enumerate(entry["cases"]):
        color = COLORS[k % len(COLORS)]
        what = f", case {k} (load factor {factors[k]:.3g})" if label_cases else ""
        if k < len(before) and before[k].get("q") and finite_q(before[k]["q"]):
            draw_mechanism(ax, start, q_of(start, before[k]["q"]), color=color, alpha=0.35,
                           lw=1.4, show_points=False, label=f"start{what}")
        if case.get("q") and finite_q(case["q"]):
            last = k == len(entry["cases"]) - 1
            draw_mechanism(ax, best, q_of(best, case["q"]), color=color,
                           label=f"optimum{what}", show_points=last,
                           loads=loads if last else ())
            drawn += 1
    return drawn


def design_shapes_figure(scenario, entry, title, values):
    """The shapes before and after of a results.json design ``entry`` (``values``: its
    variables as ``optimize_design`` names them), or None without equilibria."""
    if not entry.get("cases"):
        return None
    fig = new_figure((6.4, 5.6))
    ax = fig.add_subplot()
    if not draw_design(ax, scenario, entry, values, label_cases=len(entry["cases"]) > 1):
        return None
    state = "verified" if entry.get("verified") else "NOT verified"
    setup_axes(ax, scenario, f"{title}: start (faint) and optimum, {state}")
    legend_extras(ax, scenario, fontsize=7)
    fig.tight_layout()
    return fig


def design_history_figure(entry, title):
    """The objective and the constraint violation per IPOPT iteration of a design ``entry``,
    or None without a history."""
    hist = entry.get("history") or {}
    obj = np.asarray(hist.get("objective") or [], dtype=float)
    if not obj.size:
        return None
    fig = new_figure((6.4, 5.6))
    top, bottom = fig.subplots(2, 1, sharex=True)
    its = np.arange(obj.size)
    top.plot(its, obj, ".-", color=COLORS[0])
    top.set_ylabel("objective")
    top.grid(True, lw=0.4, alpha=0.5)
    top.set_title(f"{title}: IPOPT iterations", fontsize=10)
    tiny = np.finfo(float).tiny
    for key, color, label in (("infeasibility", COLORS[1], "constraint violation (scaled)"),
                              ("dual_infeasibility", COLORS[2], "dual infeasibility")):
        vals = np.asarray(hist.get(key) or [], dtype=float)
        if vals.size:
            bottom.semilogy(np.arange(vals.size), np.maximum(vals, tiny), ".-", color=color,
                            label=label)
    bottom.set_xlabel("iteration")
    bottom.set_ylabel("violation")
    bottom.grid(True, lw=0.4, alpha=0.5)
    bottom.legend(fontsize=8)
    fig.tight_layout()
    return fig
