"""Figures of spatial mechanisms: a 3-D view of the deformed chain over the unloaded one, and
its three projections (x-y, x-z, y-z), with named points, tendon routes and force arrows;
the mode shapes of a spatial buckling entry drawn the same way, and with a ``path`` its
post-buckled shapes (true scale) and its load path (the load factor against the coordinate
that buckles, critical points marked, and the smallest stiffness eigenvalue along it).

Flexure centre lines are the model's own poses (:meth:`SpatialFlexure.pose_at` at sampled
arc lengths), so what is drawn is the model.

Examples
--------
>>> from sc_casadi import SpatialChain, SpatialFlexure, SpatialPoint
>>> from sc_casadi.plotting.spatial import spatial_figure
>>> chain = SpatialChain([SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=2)],
...                      points={"tip": SpatialPoint("b")})
>>> fig = spatial_figure(chain, [0.0, 0.0, 0.5, 0.0, 1.0, 0.0], title="bent")
>>> len(fig.axes)
4
"""

import casadi as ca
import numpy as np

from ..cache import cached
from ..model.se3 import compose3
from ..model.spatial import SpatialFlexure
from ..model.spatial_loads import SpatialForce, SpatialTendon
from .buckling import load_path_panel, path_panel, post_buckled_shapes
from .mechanism import COLORS, new_figure, wrapped_title

__all__ = ["spatial_figure", "spatial_entry_figure", "spatial_post_buckled_figure",
           "spatial_path_figure", "centre_lines", "SAMPLES"]

SAMPLES = 24  # stations per flexure


def _polylines(chain):
    """``(first frame, [(element, proximal frame), ...])`` per polyline: one per chain of a
    mechanism (its base frame is named after the chain), one for a chain."""
    pairs = list(zip(chain.elements, chain.proximal_frames()))
    if not hasattr(chain, "chains"):
        return [("base", pairs)]
    out, k = [], 0
    for cname, sub in chain.chains.items():
        out.append((cname, pairs[k:k + len(sub.elements)]))
        k += len(sub.elements)
    return out


def _centre_function(chain):
    """``(q, p) -> 3 x k`` world points of every element's centre line, base to tip, the
    chains of a mechanism apart (a column of NaN between them: a break in the line)."""
    def build():
        model = chain.model()
        q, p = model.q, model.p
        cols, iq = [], 0
        for first, pairs in _polylines(chain):
            if cols:
                cols.append(ca.DM.nan(3, 1))
            cols.append(model.frames[first][1])
            for e, prox in pairs:
                pe, qe = model.inputs[e.name], q[iq:iq + e.nq]
                iq += e.nq
                base = model.frames[prox]
                if isinstance(e, SpatialFlexure):
                    for j in range(1, SAMPLES + 1):
                        cols.append(compose3(base, e.pose_at(qe, pe, pe[0] * j / SAMPLES))[1])
                else:
                    cols.append(model.frames[e.name][1])
        return ca.Function("centre_lines", [q, p], [ca.horzcat(*cols)])

    return cached("plot.spatial_centre", chain.structure(), build)


def centre_lines(chain, q):
    """World points (3 x k) of the chain's centre line at coordinates ``q``."""
    return np.array(_centre_function(chain)(np.asarray(q, dtype=float), chain.parameters()))


def _equal_limits(axes_pts):
    lo, hi = np.nanmin(axes_pts, axis=1), np.nanmax(axes_pts, axis=1)
    half = max(float(np.max(hi - lo)) / 2, 1e-12) * 1.1
    mid = (lo + hi) / 2
    return [(m - half, m + half) for m in mid]


def spatial_figure(chain, q, *, title="", loads=(), units="m", extra=None, label="loaded"):
    """The deformed chain at ``q`` (blue) over the unloaded one (dashed grey): a 3-D view
    and the x-y, x-z and y-z projections. ``extra``: more ``(q, colour, label)`` shapes
    (mode shapes)."""
    fig = new_figure((9.6, 8.0))
    rest = centre_lines(chain, chain.rest())
    shapes = [(q, "#1f77b4", label)] + list(extra or [])
    lines = [(centre_lines(chain, s), c, lab) for s, c, lab in shapes]
    frames_pts = np.hstack([rest] + [pts for pts, _, _ in lines])
    _, points, _ = chain.model().evaluate(np.asarray(q, dtype=float), chain.parameters())
    if points:
        frames_pts = np.hstack([frames_pts, np.array([p.position for p in points.values()]).T])
    limits = _equal_limits(frames_pts)
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    ax3.plot(*rest, color="0.55", ls="--", lw=1.0, label="unloaded")
    for pts, colour, label in lines:
        ax3.plot(*pts, color=colour, lw=2.0, label=label)
    for name, pnt in points.items():
        ax3.scatter(*pnt.position, color="0.15", s=8)
        ax3.text(*pnt.position, f" {name}", fontsize=7, color="0.15")
    ax3.set_xlim(*limits[0])
    ax3.set_ylim(*limits[1])
    ax3.set_zlim(*limits[2])
    for setter, axis in ((ax3.set_xlabel, "x"), (ax3.set_ylabel, "y"), (ax3.set_zlabel, "z")):
        setter(f"{axis} [{units}]")
    ax3.legend(fontsize=7, loc="upper left")
    size = 0.12 * chain.characteristic_length()
    for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        ax = fig.add_subplot(2, 2, k + 2)
        ax.plot(rest[i], rest[j], color="0.55", ls="--", lw=1.0)
        for pts, colour, _ in lines:
            ax.plot(pts[i], pts[j], color=colour, lw=2.0)
        for name, pnt in points.items():
            ax.plot(pnt.position[i], pnt.position[j], ".", color="0.15", ms=5)
            ax.annotate(name, (pnt.position[i], pnt.position[j]), textcoords="offset points",
                        xytext=(4, 3), fontsize=7, color="0.15")
        for load in loads:
            if isinstance(load, SpatialTendon):
                ax.plot([points[n].position[i] for n in load.route],
                        [points[n].position[j] for n in load.route], ":", color="#ff7f0e",
                        lw=1.2)
            elif isinstance(load, SpatialForce):
                f = np.array(load.value)
                mag = float(np.linalg.norm(f))
                if mag > 0 and load.at in points:
                    p0 = points[load.at].position
                    end = p0 + size * f / mag
                    ax.annotate("", xy=(end[i], end[j]), xytext=(p0[i], p0[j]),
                                arrowprops={"arrowstyle": "->", "color": "#d62728"})
        ax.set_xlim(*limits[i])
        ax.set_ylim(*limits[j])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(f"{'xyz'[i]} [{units}]")
        ax.set_ylabel(f"{'xyz'[j]} [{units}]")
        ax.set_title(f"{'xyz'[i]}-{'xyz'[j]} projection", fontsize=8)
        ax.grid(True, lw=0.3)
    if title:
        fig.suptitle(wrapped_title(title), fontsize=9)
    fig.tight_layout()
    return fig


def _q(chain, q_dict):
    return chain.stack({k: v for k, v in q_dict.items()})


def _finite(q_dict):
    return bool(q_dict) and all(v is not None for vals in q_dict.values() for v in vals)


def spatial_entry_figure(scenario, entry, title):
    """The figure of a spatial results.json entry: an equilibrium (or a stiffness entry's
    equilibrium) drawn at its ``q``; a sweep's cases (five of them, the last in blue); a
    buckling entry's first modes about rest (scaled to a tenth of the length). None when
    there is nothing to draw."""
    chain, units = scenario.chain, scenario.units.get("length", "m")
    loads = scenario.loads
    if entry.get("type") == "buckling":
        modes = [m for m in (entry.get("modes") or [])[:3] if _finite(m)]
        if not modes:
            return None
        rest = chain.rest()
        shapes = []
        for i, mode in enumerate(modes):
            v = _q(chain, mode) - rest
            v *= 0.5 / max(float(np.max(np.abs(v))), 1e-300)  # 0.5 rad at most
            shapes.append((rest + v, ("#d62728", "#2ca02c", "#9467bd")[i], f"mode {i + 1}"))
        return spatial_figure(chain, shapes[0][0], title=f"{title}: buckling modes (scaled "
                              "to 0.5 in their largest coordinate)", loads=(), units=units,
                              extra=shapes[1:], label="mode 1")
    if entry.get("type") == "sweep":
        cases = [c for c in entry.get("cases") or [] if _finite(c.get("q") or {})]
        if not cases:
            return None
        pick = cases[::max(1, len(cases) // 4)][:4]
        extra = [(_q(chain, c["q"]), "0.4", None) for c in pick if c is not cases[-1]]
        return spatial_figure(chain, _q(chain, cases[-1]["q"]), loads=loads, units=units,
                              title=f"{title}: {len(cases)} cases, the last in blue",
                              extra=extra)
    eq = entry.get("equilibrium") if entry.get("type") == "stiffness" else entry
    if not eq or not _finite(eq.get("q") or {}):
        return None
    state = "stable" if eq.get("stable") else "unstable"
    return spatial_figure(chain, _q(chain, eq["q"]), loads=loads, units=units,
                          title=f"{title}: load factor {eq.get('load_factor', 1.0):.4g}, "
                                f"{state}")


def spatial_post_buckled_figure(scenario, entry, title):
    """A spatial buckling entry's post-buckled shapes at true scale (at most
    :data:`~sc_casadi.plotting.buckling.POST_BUCKLED_SHOWN`, the last load factor in blue)
    over the unloaded chain, in 3-D and the three projections; None without a path or
    post-buckled cases."""
    path = entry.get("path")
    shapes = post_buckled_shapes(scenario.chain, path) if isinstance(path, dict) else []
    if not shapes:
        return None
    (lam, q), others = shapes[-1], shapes[:-1]
    extra = [(qe, COLORS[1 + k % (len(COLORS) - 1)], f"load factor {le:.4g}")
             for k, (le, qe) in enumerate(others)]
    cps = [cp for cp in path.get("critical_points") or [] if cp.get("kind") == "bifurcation"]
    first = f" past the bifurcation at {cps[0]['load_factor']:.4g}" if cps else ""
    return spatial_figure(scenario.chain, q, loads=scenario.loads,
                          units=scenario.units.get("length", "m"),
                          title=f"{title}: post-buckled shapes{first}, true scale",
                          extra=extra, label=f"load factor {lam:.4g}")


def spatial_path_figure(scenario, entry, title):
    """A spatial buckling entry's load path: the load factor against the coordinate that
    buckles (:func:`~sc_casadi.plotting.buckling.load_path_panel`) beside the smallest
    tangent-stiffness eigenvalue along it (:func:`~sc_casadi.plotting.buckling.path_panel`);
    None without a path."""
    path = entry.get("path")
    if not isinstance(path, dict) or not path.get("load_factors"):
        return None
    fig = new_figure((11.5, 5.0))
    load_path_panel(fig.add_subplot(1, 2, 1), scenario, path, title)
    path_panel(fig.add_subplot(1, 2, 2), scenario, entry, path, title)
    fig.tight_layout()
    return fig
