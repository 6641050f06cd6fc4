"""The figure of an equilibrium with contacts along flexures: the strips, the rigid
surfaces (discs, half-planes, polygons) and the contact forces, concentrated (arrows
labelled with their magnitude) and distributed (the pressure as a fan of arrows), the
stretches in contact drawn thick.

Examples
--------
>>> from sc_casadi.model.constraints import Circle
>>> entry = {"converged": True, "points": {"tip": {"x": 1.0, "y": 0.0, "angle_deg": 0.0}},
...          "frames": {}, "contacts": {"m": {
...              "strip": {"s": [0.0, 1.0], "x": [0.0, 1.0], "y": [0.0, 0.0]},
...              "regions": [], "forces": [], "active": False}}}
>>> fig = contact_figure({"m": Circle((0.0, -1.0), 1.0)}, entry, "mandrel", "m", "N")
>>> fig.axes[0].get_xlabel()
'x [m]'
"""

import math

import numpy as np

from ..model.constraints import Circle, HalfPlane
from ..model.se2 import Pose
from .mechanism import draw_constraints, draw_elements, new_figure, point_labels

__all__ = ["contact_figure", "draw_rest_of_mechanism", "draw_surface", "frame_of",
           "plane_view", "SURFACE_COLOR", "FORCE_COLOR"]

SURFACE_COLOR = "#8c8c8c"
FORCE_COLOR = "#d62728"
STRIP_COLOR = "#1f77b4"


def frame_of(entry, name):
    """The world pose ``(x, y, angle [rad])`` of frame ``name`` in ``entry`` (the base
    where the entry has no such frame)."""
    f = (entry.get("frames") or {}).get(name)
    if f is None:
        return 0.0, 0.0, 0.0
    return f["x"], f["y"], math.radians(f["angle_deg"])


def _to_world(frame, xy):
    x0, y0, a = frame
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    c, s = math.cos(a), math.sin(a)
    return np.c_[x0 + c * xy[:, 0] - s * xy[:, 1], y0 + s * xy[:, 0] + c * xy[:, 1]]


def _fill(ax, corners):
    corners = np.asarray(corners, dtype=float)
    ax.fill(corners[:, 0], corners[:, 1], fc=SURFACE_COLOR, ec="k", alpha=0.35, lw=1.0)


def draw_surface(ax, surface, frame, extent):
    """Fill ``surface`` (fixed in a frame at world pose ``frame = (x, y, angle)``) on ``ax``;
    a half-plane drawn ``3 extent`` wide."""
    # filled outlines (ax.fill): no matplotlib import here, so that loading the scenario
    # layer imports no plotting library
    if isinstance(surface, Circle):
        c = _to_world(frame, [surface.center])[0]
        a = np.linspace(0.0, 2.0 * math.pi, 241)
        _fill(ax, np.c_[c[0] + surface.radius * np.cos(a), c[1] + surface.radius * np.sin(a)])
        return
    if isinstance(surface, HalfPlane):
        p0 = _to_world(frame, [surface.through])[0]
        n = _to_world((0.0, 0.0, frame[2]), [surface.normal])[0]
        t = np.array([-n[1], n[0]])
        big = 3.0 * extent
        _fill(ax, [p0 - big * t, p0 + big * t, p0 + big * t - big * n, p0 - big * t - big * n])
        return
    _fill(ax, _to_world(frame, surface.vertices))


def plane_view(ax, xs, ys, extent, length_unit):
    """Equal axes around the x's ``xs`` and y's ``ys`` drawn (a margin of 0.15 ``extent``),
    labelled ``x [unit]`` and ``y [unit]``."""
    ax.set_aspect("equal")
    pad = 0.15 * extent
    ax.set_xlim(min(xs, default=0.0) - pad, max(xs, default=1.0) + pad)
    ax.set_ylim(min(ys, default=0.0) - pad, max(ys, default=1.0) + pad)
    ax.set_xlabel(f"x [{length_unit}]")
    ax.set_ylabel(f"y [{length_unit}]")


def _poses(entry, key):
    return {n: Pose(v["x"], v["y"], math.radians(v["angle_deg"]))
            for n, v in (entry.get(key) or {}).items()}


def draw_rest_of_mechanism(ax, chain, entry, contacted):
    """Every element of the mechanism ``chain`` but the ``contacted`` flexures (drawn from
    their sampled strips) at the poses of ``entry`` (its ``frames``, and ``q`` for the
    flexures' shapes: :func:`~sc_casadi.plotting.mechanism.draw_elements`), its springs,
    closures and point contacts (:func:`~sc_casadi.plotting.mechanism.draw_constraints`)
    and its base; returns the x's and y's drawn."""
    frames = {"base": getattr(chain, "base", None) or Pose(), **_poses(entry, "frames")}
    points = _poses(entry, "points")
    split = {n: np.asarray(v, dtype=float) for n, v in (entry.get("q") or {}).items()}
    proximal = chain.proximal_frames()
    missing = {e.name for k, e in enumerate(chain.elements)
               if proximal[k] not in frames or (e.name not in split and e.kind == "flexure")}
    draw_elements(ax, chain, frames, split, {"color": STRIP_COLOR, "lw": 2.0},
                  skip=set(contacted) | missing)
    if all(getattr(c, "a", None) in points or not hasattr(c, "a")
           for c in getattr(chain, "constraints", {}).values()):
        draw_constraints(ax, chain, frames, points)
    bases = [frames[n] for n in ("base", *getattr(chain, "chains", ())) if n in frames]
    ax.plot([b.x for b in bases], [b.y for b in bases], marker="s", ms=7, color="0.2",
            ls="none", zorder=5)
    return [f.x for f in frames.values()], [f.y for f in frames.values()]


def contact_figure(surfaces, entry, title, length_unit="m", force_unit="N", chain=None,
                   contacted=()):
    """The figure of an equilibrium ``entry`` with ``contacts`` (each with its sampled
    ``strip``), the rigid ``surfaces`` by contact name. Arrows: the force on the strip, its
    length scaled so that the largest concentrated force spans a fifth of the drawing (the
    scale in the legend). With the mechanism ``chain`` (the model given) every element but
    the ``contacted`` ones (the elements the contacts name, drawn from their strips) is drawn
    too, with its pins, springs, closures and base (:func:`draw_rest_of_mechanism`).
    """
    fig = new_figure((6.4, 5.6))
    ax = fig.add_subplot()
    contacts = entry.get("contacts") or {}
    xs, ys = [], []
    if chain is not None:
        xs, ys = draw_rest_of_mechanism(ax, chain, entry, contacted)
    for c in contacts.values():
        strip = c.get("strip") or {}
        xs += strip.get("x", [])
        ys += strip.get("y", [])
    for p in (entry.get("points") or {}).values():
        xs.append(p["x"])
        ys.append(p["y"])
    extent = max(max(xs, default=1.0) - min(xs, default=0.0),
                 max(ys, default=1.0) - min(ys, default=0.0), 1e-12)
    top = max((math.hypot(*f["force"]) for c in contacts.values()
               for f in c.get("forces", []) if f.get("kind") == "concentrated"), default=0.0)
    scale = 0.2 * extent / top if top > 0 else 0.0
    p_top = max((f.get("pressure", 0.0) for c in contacts.values()
                 for f in c.get("forces", []) if f.get("kind") == "distributed"), default=0.0)
    for name, c in contacts.items():
        surface = surfaces.get(name)
        if surface is not None:
            draw_surface(ax, surface, frame_of(entry, surface.frame), extent)
        strip = c.get("strip") or {}
        s, x, y = (np.asarray(strip.get(k, []), dtype=float) for k in ("s", "x", "y"))
        ax.plot(x, y, color=STRIP_COLOR, lw=1.8)
        for r in c.get("regions", []):
            on = (s >= r["from_s"] - 1e-12) & (s <= r["to_s"] + 1e-12)
            if r["to_s"] > r["from_s"] and np.any(on):
                ax.plot(x[on], y[on], color=STRIP_COLOR, lw=4.0, solid_capstyle="butt")
        for f in c.get("forces", []):
            if not s.size:
                break
            j = int(np.argmin(np.abs(s - f["s"])))
            fx, fy = (scale * v for v in f["force"])
            kw = dict(color=FORCE_COLOR, length_includes_head=True)
            if f.get("kind") == "distributed":
                # the pressure (its own scale: the largest a tenth of the view), not the
                # Gauss-weighted share of it
                d = np.asarray(f["force"], dtype=float)
                d = d / max(float(np.hypot(*d)), 1e-300)
                px, py = 0.1 * extent * f.get("pressure", 0.0) / p_top * d
                ax.arrow(x[j] - px, y[j] - py, px, py, width=0.0, head_width=0.008 * extent,
                         alpha=0.6, **kw)
            else:
                ax.arrow(x[j] - fx, y[j] - fy, fx, fy, width=0.003 * extent,
                         head_width=0.025 * extent, **kw)
                ax.annotate(f"{math.hypot(*f['force']):.3g} {force_unit}",
                            (x[j] - fx, y[j] - fy), fontsize=7, color=FORCE_COLOR,
                            xytext=(3, 3), textcoords="offset points")
    points = _poses(entry, "points")
    for p in points.values():
        ax.plot(p.x, p.y, "o", color="k", ms=3)
    # one label per location, placed clear of the others (as the mechanism's figure does)
    for (x, y), text, (dx, dy) in point_labels(points, extent):
        ax.annotate(text, (x, y), fontsize=7, xytext=(dx, dy), textcoords="offset points",
                    ha="left" if dx >= 0 else "right", va="bottom" if dy >= 0 else "top")
    ax.plot([], [], color=STRIP_COLOR, lw=4.0, label="in contact")
    if scale:
        ax.plot([], [], color=FORCE_COLOR, lw=1.5,
                label=f"concentrated force on the strip ({1 / scale * 0.2 * extent:.3g} "
                      f"{force_unit} a fifth of the view)")
    if p_top > 0:
        ax.plot([], [], color=FORCE_COLOR, lw=0.8, alpha=0.6,
                label=f"pressure (the longest {p_top:.3g} {force_unit}/{length_unit})")
    plane_view(ax, xs, ys, extent, length_unit)
    state = "converged" if entry.get("converged") else "NOT converged"
    ax.set_title(f"{title}: {state}", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
