"""The figure of a ``buckling`` entry: the undeformed mechanism and its first buckling modes
(amplitude arbitrary), and beside it, with a path, the post-buckled shapes (true scale) and
the smallest tangent-stiffness eigenvalue along the loaded path (with closures, of the
reduced Hessian on the motions they allow)."""

import numpy as np

from .mechanism import COLORS, draw_mechanism, finite_q, new_figure, setup_axes, wrapped_title

__all__ = ["buckling_figure"]


def buckling_figure(scenario, entry, title):
    """The figure of a results.json buckling ``entry``."""
    chain = scenario.chain
    path = entry.get("path") if isinstance(entry.get("path"), dict) else None
    post = _post_buckled(chain, path) if path else []
    if path and post:
        fig = new_figure((16.5, 5.0))
        ax = fig.add_subplot(1, 3, 1)
        _post_buckled_panel(fig.add_subplot(1, 3, 2), scenario, chain, post, path, title)
        _path_panel(fig.add_subplot(1, 3, 3), scenario, entry, path, title)
    elif path:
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


# At most this many post-buckled shapes are drawn (evenly spread over the cases).
POST_BUCKLED_SHOWN = 4


def _post_buckled(chain, path):
    """``(load factor, q)`` of the post-buckled cases to draw: at most
    ``POST_BUCKLED_SHOWN``, the last always among them, each with finite coordinates."""
    cases = [c for c in path.get("post_buckled_cases") or []
             if isinstance(c, dict) and isinstance(c.get("q"), dict) and finite_q(c["q"])
             and c.get("load_factor") is not None]
    if not cases:
        return []
    picks = sorted({int(round(i)) for i in np.linspace(0, len(cases) - 1,
                                                       min(POST_BUCKLED_SHOWN, len(cases)))})
    return [(float(cases[i]["load_factor"]),
             chain.stack(cases[i]["q"], default=np.zeros(chain.nq))) for i in picks]


def _post_buckled_panel(ax, scenario, chain, post, path, title):
    """The post-buckled branch's shapes at true scale over the undeformed mechanism."""
    draw_mechanism(ax, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    for k, (lam, q) in enumerate(post):
        draw_mechanism(ax, chain, q, color=COLORS[k % len(COLORS)],
                       label=f"load factor {lam:.4g}", show_points=False, lw=1.6)
    cps = [cp for cp in path.get("critical_points") or [] if cp.get("kind") == "bifurcation"]
    first = f" past the bifurcation at {cps[0]['load_factor']:.4g}" if cps else ""
    snapped = " (snapped: subcritical)" if "subcritical" in (path.get("message") or "") \
        else ""
    setup_axes(ax, scenario, f"{title}: post-buckled shapes{first}{snapped}, true scale")
    ax.legend(fontsize=8, loc="best")


def _path_panel(ax, scenario, entry, path, title):
    """Smallest tangent-stiffness eigenvalue along the loaded path, critical points marked."""
    lam = path.get("load_factors") or []
    mins = path.get("min_eigenvalues") or []
    closed = bool(getattr(scenario.chain, "constraints", None))
    pts = [(a, b) for a, b in zip(lam, mins) if a is not None and b is not None]
    if pts:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", marker=".", ms=3,
                label="smallest eigenvalue of K along the path"
                + (" (reduced on the closures' motions)" if closed else ""))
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
