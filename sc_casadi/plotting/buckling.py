"""The figure of a ``buckling`` entry: the undeformed mechanism and its first buckling modes
(amplitude arbitrary), and beside it, with a path, the post-buckled shapes (true scale), the
load factor against the coordinate that buckles (the path from rest, the post-buckled branch,
the critical points) and the smallest tangent-stiffness eigenvalue along the loaded path
(with closures, of the reduced Hessian on the motions they allow). The spatial figures
(:mod:`~sc_casadi.plotting.spatial`) use the same panels."""

import math

import numpy as np

from .mechanism import COLORS, draw_mechanism, finite_q, new_figure, setup_axes, wrapped_title

__all__ = ["buckling_figure", "path_panel", "load_path_panel", "path_coordinate",
           "post_buckled_shapes"]


def buckling_figure(scenario, entry, title):
    """The figure of a results.json buckling ``entry``."""
    chain = scenario.chain
    path = entry.get("path") if isinstance(entry.get("path"), dict) else None
    post = post_buckled_shapes(chain, path) if path else []
    if path and post:
        fig = new_figure((22.0, 5.0))
        ax = fig.add_subplot(1, 4, 1)
        _post_buckled_panel(fig.add_subplot(1, 4, 2), scenario, chain, post, path, title)
        load_path_panel(fig.add_subplot(1, 4, 3), scenario, path, title)
        path_panel(fig.add_subplot(1, 4, 4), scenario, entry, path, title)
    elif path:
        fig = new_figure((16.5, 5.0))
        ax = fig.add_subplot(1, 3, 1)
        load_path_panel(fig.add_subplot(1, 3, 2), scenario, path, title)
        path_panel(fig.add_subplot(1, 3, 3), scenario, entry, path, title)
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


def post_buckled_shapes(chain, path):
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


def path_panel(ax, scenario, entry, path, title):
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


def _coordinates(case):
    """``{(point, axis): value}`` of a results.json case's named points (x, y and, in
    space, z); the entries that are not finite numbers left out."""
    out = {}
    for name, pnt in (case.get("points") or {}).items():
        if not isinstance(pnt, dict):
            continue
        for axis in ("x", "y", "z"):
            v = pnt.get(axis)
            if isinstance(v, (int, float)) and math.isfinite(v):
                out[(name, axis)] = float(v)
    return out


def path_coordinate(path):
    """The ``(point, axis)`` a load path is drawn against: where the post-buckled cases
    depart most from the path's cases at the same load factor (the buckling amplitude: a
    column's mid-span deflection, a blade's sideways tip), or without post-buckled cases the
    coordinate that moves most along the path. None when no case has named points."""
    cases = [c for c in path.get("cases") or [] if isinstance(c, dict)]
    post = [c for c in path.get("post_buckled_cases") or [] if isinstance(c, dict)]
    by_lam = {c.get("load_factor"): _coordinates(c) for c in cases}
    best, score = None, -1.0
    for c in post:
        here = _coordinates(c)
        base = by_lam.get(c.get("load_factor")) or (_coordinates(cases[-1]) if cases else {})
        for key, v in here.items():
            if key in base and abs(v - base[key]) > score:
                best, score = key, abs(v - base[key])
    if best is not None and score > 0.0:
        return best
    coords = [_coordinates(c) for c in cases]
    for key in (coords[0] if coords else {}):
        vals = [c[key] for c in coords if key in c]
        if vals and max(vals) - min(vals) > score:
            best, score = key, max(vals) - min(vals)
    return best


def _track(cases, key):
    """``(coordinate, load factor, stable)`` of the cases that have ``key``."""
    out = []
    for c in cases:
        v = _coordinates(c).get(key)
        if v is not None and c.get("load_factor") is not None:
            out.append((v, float(c["load_factor"]), bool(c.get("stable"))))
    return out


def load_path_panel(ax, scenario, path, title):
    """The load factor against one point coordinate (:func:`path_coordinate`): the path
    followed from rest (filled markers stable, open ones unstable), the post-buckled branch,
    and the critical points (a horizontal line at each load factor, a diamond where it meets
    the path). False (the panel says so) when there is no coordinate to draw."""
    key = path_coordinate(path)
    if key is None:
        ax.text(0.5, 0.5, "no named point to follow", transform=ax.transAxes, ha="center",
                color="0.4")
        return False
    main = _track(path.get("cases") or [], key)
    post = _track(path.get("post_buckled_cases") or [], key)
    if main:
        ax.plot([m[0] for m in main], [m[1] for m in main], "-", color=COLORS[0], lw=1.4,
                label="path from rest")
        for stable, face in ((True, COLORS[0]), (False, "white")):
            pts = [m for m in main if m[2] is stable]
            if pts:
                ax.plot([m[0] for m in pts], [m[1] for m in pts], "o", ms=4, color=COLORS[0],
                        mfc=face, ls="none", label="stable" if stable else "unstable")
    if post:
        ax.plot([m[0] for m in post], [m[1] for m in post], "-s", ms=4, color=COLORS[1],
                lw=1.4, label="post-buckled branch")
    lams = [m[1] for m in main]
    joined = False
    for k, cp in enumerate(path.get("critical_points") or []):
        lc = cp.get("load_factor") if isinstance(cp, dict) else None
        if lc is None:
            continue
        ax.axhline(lc, color="#d62728", lw=0.8, ls="--",
                   label=f"{cp.get('kind', 'critical point')} at {lc:.4g}" if k < 4 else None)
        if len(main) > 1 and min(lams) <= lc <= max(lams):
            at = float(np.interp(lc, lams, [m[0] for m in main]))
            ax.plot(at, lc, "D", ms=6, color="#d62728")
            if post and not joined and cp.get("kind") == "bifurcation":
                # where the branch leaves the path (a connector, not a computed case)
                ax.plot([at, post[0][0]], [lc, post[0][1]], ":", color=COLORS[1], lw=1.0)
                joined = True
    name, axis = key
    ax.set_xlabel(f"{name}.{axis} [{scenario.units.get('length', 'm')}]")
    ax.set_ylabel("load factor [-]")
    ax.locator_params(axis="x", nbins=5)
    ax.set_title(wrapped_title(f"{title}: load factor against {name}.{axis}"), fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, loc="best")
    return True
