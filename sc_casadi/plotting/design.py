"""The figures of a ``design`` entry: the mechanism before (the start design, faint) and after
(the optimum, solid) in every load case, and IPOPT's iterations (objective and constraint
violation)."""

from dataclasses import replace

import numpy as np

from ..analysis.design import with_design
from ..model.stress import flexure_stress
from .mechanism import (
    COLORS,
    draw_mechanism,
    entry_q,
    legend_extras,
    new_figure,
    setup_axes,
    stress_unit,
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
        # the terms the design's refinement added, by its rule (every field of a spatial one)
        best = best.with_elements(lambda e: e.with_terms(
            max(np.atleast_1d(final_n[e.name])) - max(np.atleast_1d(e.n)))
            if e.name in final_n else e)
    segments = (entry.get("accuracy") or {}).get("segments") or {}  # doubled to be accurate
    if segments:
        best = best.with_elements(lambda e: replace(e, segments=int(segments[e.name]))
                                  if e.name in segments else e)
    factors = entry.get("load_factors") or [1.0] * len(entry["cases"])
    draw_mechanism(ax, start, start.rest(), rest=True, label="undeformed (start)",
                   show_points=False)
    before = entry.get("start_cases") or []
    drawn = 0
    for k, case in enumerate(entry["cases"]):
        color = COLORS[k % len(COLORS)]
        what = f", case {k} (load factor {factors[k]:.3g})" if label_cases else ""
        q_start = entry_q(start, before[k]) if k < len(before) else None
        if q_start is not None:
            draw_mechanism(ax, start, q_start, color=color, alpha=0.35,
                           lw=1.4, show_points=False, label=f"start{what}")
        q = entry_q(best, case)
        if q is not None:
            last = k == len(entry["cases"]) - 1
            draw_mechanism(ax, best, q, color=color,
                           label=f"optimum{what}", show_points=last,
                           loads=loads if last else (), force_unit=scenario.units["force"],
                           load_factor=factors[k])
            drawn += 1
    return drawn


def design_shapes_figure(scenario, entry, title, values):
    """The shapes before and after of a results.json design ``entry`` (``values``: its
    variables as ``optimize_design`` names them), with the target poses marked, and each
    flexure's peak stress at the start and at the optimum against its allowable; or None
    without equilibria."""
    if not entry.get("cases"):
        return None
    start = scenario.chain
    best, _ = with_design(start, scenario.loads, values)
    flexures = [e.name for e in best.elements if e.kind == "flexure"]
    stresses = _peak_stresses(start, best, entry) if flexures else {}
    fig = new_figure((11.0, 5.6) if stresses else (6.4, 5.6))
    ax = fig.add_subplot(1, 2, 1) if stresses else fig.add_subplot()
    if not draw_design(ax, scenario, entry, values, label_cases=len(entry["cases"]) > 1):
        return None
    _draw_targets(ax, entry, best.characteristic_length())
    state = "verified" if entry.get("verified") else "NOT verified"
    setup_axes(ax, scenario, f"{title}: start (faint) and optimum, {state}")
    legend_extras(ax, scenario, fontsize=7)
    if stresses:
        _stress_bars(fig.add_subplot(1, 2, 2), scenario, best, entry, stresses)
    fig.tight_layout()
    return fig


def _targets_by_point(entry):
    """``{point: {"x": value, "y": value, "angle_deg": value}}`` of the entry's equality
    targets on point poses."""
    out = {}
    for t in entry.get("targets") or []:
        parts = str(t.get("quantity", "")).split(".")
        if (t.get("kind") == "equal" and len(parts) == 3 and parts[0] == "points"
                and parts[2] in ("x", "y", "angle_deg") and t.get("value") is not None):
            out.setdefault(parts[1], {})[parts[2]] = float(t["value"])
    return out


def _draw_targets(ax, entry, size):
    """A cross at each target position (and a bar along a target angle)."""
    first = True
    for name, pose in _targets_by_point(entry).items():
        if "x" not in pose or "y" not in pose:
            continue
        x, y = pose["x"], pose["y"]
        ax.plot([x], [y], "x", ms=11, mew=2.0, color="#d62728", zorder=7,
                label="target pose" if first else None)
        if "angle_deg" in pose:
            a = np.radians(pose["angle_deg"])
            d = 0.06 * size
            ax.plot([x - d * np.cos(a), x + d * np.cos(a)], [y - d * np.sin(a), y + d * np.sin(a)],
                    color="#d62728", lw=1.2, zorder=7)
        ax.annotate(f"target of {name}", (x, y), textcoords="offset points", xytext=(6, -10),
                    fontsize=7, color="#d62728")
        first = False


def _peak_stresses(start, best, entry):
    """``{flexure: (start peak, optimum peak)}`` in the last case (a peak None without a
    section), from the cases' coordinates."""
    cases, before = entry["cases"], entry.get("start_cases") or []
    k = len(cases) - 1
    out = {}
    for chain, case, slot in ((start, before[k] if k < len(before) else None, 0),
                              (best, cases[k], 1)):
        q = entry_q(chain, case)
        if q is None:
            continue
        split = chain.split(q)
        for e in chain.elements:
            if e.kind != "flexure":
                continue
            peak = flexure_stress(e, split[e.name], 161).max_stress
            out.setdefault(e.name, [None, None])[slot] = peak
    return {n: v for n, v in out.items() if any(p is not None for p in v)}


def _stress_bars(ax, scenario, best, entry, stresses):
    """Each flexure's peak stress at the start (faint) and the optimum (solid) against its
    allowable (red), in MPa (SI units), from zero."""
    divisor, unit = stress_unit(scenario.units)
    names = list(stresses)
    x = np.arange(len(names))
    startv = [np.nan if stresses[n][0] is None else stresses[n][0] / divisor for n in names]
    bestv = [np.nan if stresses[n][1] is None else stresses[n][1] / divisor for n in names]
    ax.bar(x - 0.2, startv, 0.38, color=COLORS[0], alpha=0.35, label="start")
    ax.bar(x + 0.2, bestv, 0.38, color=COLORS[0], label="optimum")
    bounds = {}
    for t in entry.get("targets") or []:
        parts = str(t.get("quantity", "")).split(".")
        if len(parts) == 3 and parts[0] == "flexures" and parts[2] == "max_stress" \
                and t.get("max") is not None:
            bounds[parts[1]] = min(bounds.get(parts[1], np.inf), float(t["max"]))
    first = True
    for i, n in enumerate(names):
        element = next(e for e in best.elements if e.name == n)
        for value, what in ((element.allowable_stress, "allowable"),
                            (bounds.get(n), "bound of the design")):
            if value:
                ax.plot([i - 0.45, i + 0.45], [value / divisor] * 2, color="#d62728",
                        ls="--" if what == "allowable" else "-", lw=1.4,
                        label=(f"{what}" if first or what != "allowable" else None))
                ax.annotate(f"{value / divisor:.4g} {unit}", (i + 0.45, value / divisor),
                            textcoords="offset points", xytext=(2, 2), fontsize=7,
                            color="#d62728")
        first = False
    ax.set_xticks(x, names)
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel(f"peak |stress| [{unit}]")
    ax.set_title("peak stress per flexure: start and optimum against the allowable",
                 fontsize=10)
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    handles, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    ax.legend(seen.values(), seen.keys(), fontsize=8, loc="lower right")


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
