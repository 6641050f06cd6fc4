"""The figure of a ``buckling`` entry: the undeformed mechanism and its first buckling modes
(amplitude arbitrary), and beside it, with a path, the smallest tangent-stiffness eigenvalue
along the loaded path."""

import numpy as np

from .mechanism import COLORS, draw_mechanism, finite_q, new_figure, setup_axes, wrapped_title

__all__ = ["buckling_figure"]


def buckling_figure(scenario, entry, title):
    """The figure of a results.json buckling ``entry``."""
    chain = scenario.chain
    path = entry.get("path") if isinstance(entry.get("path"), dict) else None
    if path:
        fig = new_figure((11.5, 5.0))
        ax = fig.add_subplot(1, 2, 1)
        _path_panel(fig.add_subplot(1, 2, 2), scenario, entry, path, title)
    else:
        fig = new_figure((6.4, 5.6))
        ax = fig.add_subplot()
    draw_mechanism(ax, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    modes = entry.get("modes") or []
    factors = entry.get("load_factors") or []
    shown = 0
    for i, mode in enumerate(modes[:4]):
        if not isinstance(mode, dict) or not finite_q(mode):
            continue
        vec = chain.stack(mode, default=np.zeros(chain.nq))
        peak = float(np.max(np.abs(vec))) if vec.size else 0.0
        if peak == 0.0:
            continue
        q = chain.rest() + 0.35 * vec / peak
        lam = factors[i] if i < len(factors) and factors[i] is not None else None
        label = f"mode {i + 1}" + (f" (load factor {lam:.4g})" if lam is not None else "")
        draw_mechanism(ax, chain, q, color=COLORS[i % len(COLORS)], label=label,
                       show_points=False, lw=1.6)
        shown += 1
    crit = entry.get("critical_load_factor")
    sub = f"critical load factor {crit:.5g}" if crit is not None else \
        "no critical load factor found"
    setup_axes(ax, scenario, f"{title}: {sub} (mode amplitude arbitrary)")
    if not shown:
        ax.text(0.5, 0.5, "no buckling modes", transform=ax.transAxes, ha="center",
                color="0.4")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def _path_panel(ax, scenario, entry, path, title):
    """Smallest tangent-stiffness eigenvalue along the loaded path, critical points marked."""
    lam = path.get("load_factors") or []
    mins = path.get("min_eigenvalues") or []
    pts = [(a, b) for a, b in zip(lam, mins) if a is not None and b is not None]
    if pts:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", marker=".", ms=3,
                label="smallest eigenvalue of K along the path")
    for k, cp in enumerate(path.get("critical_points") or []):
        if cp.get("load_factor") is not None:
            ax.axvline(cp["load_factor"], color="#d62728", lw=1.0,
                       label=f"{cp.get('kind', 'critical point')} at {cp['load_factor']:.4g}"
                       if k < 4 else None)
    crit = entry.get("critical_load_factor")
    if crit is not None and lam and min(lam) <= crit <= max(lam):
        ax.axvline(crit, color="0.4", ls=":", lw=1.0,
                   label=f"linear estimate about rest {crit:.4g}")
    ax.axhline(0.0, color="0.6", lw=0.6)
    f, u = scenario.units["force"], scenario.units["length"]
    ax.set_xlabel("load factor [-]")
    ax.set_ylabel(f"smallest eigenvalue of K [{f} {u}/rad^2]")
    ax.set_title(wrapped_title(f"{title}: stiffness along the loaded path"), fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, loc="best")
