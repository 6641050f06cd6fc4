"""PNG plots of scenario results (matplotlib, headless: no pyplot, no display needed).

* equilibrium: the deformed mechanism over the undeformed one (dashed grey), with named
  points, tendon routes and force directions;
* stiffness: the same, with the compliance ellipse of the point (how far it moves under a
  unit force in each direction);
* buckling: the undeformed mechanism and its first buckling modes (amplitude arbitrary);
* sweep: the mechanism at a few load factors and the force-deflection curve of the tracked
  point.

Flexure shapes come from :meth:`Flexure.shape` placed at the pose of the element's proximal
frame (the previous frame in chain order), so what is drawn is the model, not a sketch.

Examples
--------
>>> from sc_casadi.scenario import parse_scenario, run_scenario
>>> from sc_casadi.plotting.figures import mechanism_figure
>>> sc = parse_scenario("name: b\\nmodel: {chain: [{flexure: {length: 1.0, EI: 1.0}}]}")
>>> fig = mechanism_figure(sc, sc.chain.rest(), title="at rest")
>>> fig.axes[0].get_xlabel()
'x [m]'
"""

import io
import math
import os
import sys
import textwrap

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle as MplCircle

from ..fileio import atomic_write
from ..model.constraints import Circle, Contact
from ..model.flexure import Flexure
from ..model.links import Pin
from ..model.loads import Force, Moment, Tendon
from ..model.se2 import Pose

__all__ = ["plot_results", "mechanism_figure", "draw_mechanism", "save_figure", "figure_png"]

DPI = 110
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def _configuration(chain, qvec):
    frames, points, _ = chain.model().evaluate(np.asarray(qvec, dtype=float),
                                               chain.parameters())
    return frames, points


def _to_world(pose, xs, ys):
    c, s = math.cos(pose.angle), math.sin(pose.angle)
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    return pose.x + c * xs - s * ys, pose.y + s * xs + c * ys


def draw_mechanism(ax, chain, qvec, *, color="#1f77b4", label=None, rest=False,
                   show_points=True, loads=(), lw=2.0, alpha=1.0):
    """Draw ``chain`` at coordinates ``qvec`` on ``ax``; return its frames and points."""
    frames, points = _configuration(chain, qvec)
    split = chain.split(qvec)
    proximal = chain.proximal_frames()
    style = {"color": "0.55", "ls": "--", "lw": 1.2} if rest else \
        {"color": color, "lw": lw, "alpha": alpha}
    first = True
    for k, e in enumerate(chain.elements):
        prox = frames[proximal[k]]
        if isinstance(e, Pin):
            ax.plot([prox.x], [prox.y], "o", ms=6, mfc="white", mec=style["color"],
                    alpha=alpha, zorder=4)
            continue
        q = split.get(e.name, np.zeros(0))
        xs, ys = e.shape(q)
        wx, wy = _to_world(prox, xs, ys)
        kw = dict(style)
        if isinstance(e, Flexure):
            kw["lw"] = kw["lw"] * 0.75
        else:
            kw["lw"] = kw["lw"] * 1.8
        ax.plot(wx, wy, label=label if first else None, solid_capstyle="round", **kw)
        first = False
    if not rest:
        _draw_constraints(ax, chain, frames, points, alpha)
    base = frames["base"]
    if rest or show_points:
        ax.plot([base.x], [base.y], marker="s", ms=7, color="0.2", ls="none", zorder=5)
    if show_points and points:
        px = [p.x for p in points.values()]
        py = [p.y for p in points.values()]
        ax.plot(px, py, ".", color="0.15", ms=5, zorder=5)
        for name, p in points.items():
            ax.annotate(name, (p.x, p.y), textcoords="offset points", xytext=(4, 3),
                        fontsize=7, color="0.15")
    for load in loads:
        if isinstance(load, Tendon):
            tx = [points[n].x for n in load.route]
            ty = [points[n].y for n in load.route]
            ax.plot(tx, ty, ":", color="#ff7f0e", lw=1.2, zorder=3)
    for load in loads:
        if isinstance(load, Moment) and load.value != 0:
            f = frames[load.frame]
            sym = r"$\circlearrowleft$" if load.value > 0 else r"$\circlearrowright$"
            ax.plot([f.x], [f.y], marker=sym, ms=16, color="#9467bd", ls="none", zorder=6)
    forces = [ld for ld in loads if isinstance(ld, Force)]
    if forces:
        size = 0.12 * chain.characteristic_length()
        for f in forces:
            fx, fy = f.value
            mag = math.hypot(fx, fy)
            if mag == 0:
                continue
            p = points[f.at]
            end = (p.x + size * fx / mag, p.y + size * fy / mag)
            ax.annotate("", xy=end, xytext=(p.x, p.y),
                        arrowprops={"arrowstyle": "->", "color": "#2ca02c", "lw": 1.5})
            ax.plot(*end, alpha=0.0)  # annotations do not autoscale: keep the arrow in view
    return frames, points


def _draw_constraints(ax, chain, frames, points, alpha=1.0):
    """Springs (zig-zag), closures (a ring on the joined points) and contact surfaces."""
    for spring in chain.springs.values():
        a, b = points[spring.a], points[spring.b]
        t = np.linspace(0.0, 1.0, 41)
        dx, dy = b.x - a.x, b.y - a.y
        size = math.hypot(dx, dy) or 1.0
        wiggle = 0.04 * size * np.where((t > 0.15) & (t < 0.85), np.sign(np.sin(t * 40)), 0)
        ax.plot(a.x + t * dx - wiggle * dy / size, a.y + t * dy + wiggle * dx / size,
                color="#8c564b", lw=1.0, alpha=alpha, zorder=3)
    for con in chain.constraints.values():
        if isinstance(con, Contact):
            f = frames[con.surface.frame]
            surf = con.surface
            if isinstance(surf, Circle):
                cx, cy = _to_world(f, [surf.center[0]], [surf.center[1]])
                ax.add_patch(MplCircle((float(cx[0]), float(cy[0])), surf.radius,
                                       color="0.75", alpha=0.6 * alpha, zorder=1))
            else:
                ext = 0.3 * chain.characteristic_length()
                nx, ny = surf.normal
                px, py = _to_world(f, [surf.through[0] - ny * ext, surf.through[0] + ny * ext],
                                   [surf.through[1] + nx * ext, surf.through[1] - nx * ext])
                wx, wy = _to_world(Pose(0.0, 0.0, f.angle), nx, ny)  # the normal, rotated
                ax.fill([px[0], px[1], px[1] - 0.05 * ext * wx, px[0] - 0.05 * ext * wx],
                        [py[0], py[1], py[1] - 0.05 * ext * wy, py[0] - 0.05 * ext * wy],
                        color="0.7", alpha=0.7 * alpha, zorder=1)
                ax.plot(px, py, color="0.3", lw=1.0, zorder=2)
        else:
            p = points[con.a]
            ax.plot([p.x], [p.y], "o", ms=9, mfc="none", mec="#e377c2", mew=1.5,
                    alpha=alpha, zorder=6)


def _setup(ax, scenario, title):
    unit = scenario.units["length"]
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_title(_wrapped(title), fontsize=10)


def _wrapped(title, width=72):
    """Long titles (a variant's name makes them longer) on several lines, not clipped."""
    return "\n".join(textwrap.wrap(title, width, break_on_hyphens=False)) or title


def _legend_extras(ax, scenario, fontsize=8):
    kinds = {type(ld).__name__ for ld in scenario.loads}
    if "Tendon" in kinds:
        ax.plot([], [], ":", color="#ff7f0e", lw=1.2, label="tendon route")
    if "Force" in kinds:
        ax.plot([], [], color="#2ca02c", lw=1.5, label="force direction")
    if "Moment" in kinds:
        ax.plot([], [], marker=r"$\circlearrowleft$", ms=12, color="#9467bd", ls="none",
                label="moment (on the body after the frame)")
    ax.legend(fontsize=fontsize, loc="best")


def mechanism_figure(scenario, qvec, *, title="", label="deformed", extra=None):
    """A figure of the mechanism at ``qvec`` over the undeformed one."""
    fig = Figure(figsize=(6.4, 5.6), dpi=DPI)
    ax = fig.add_subplot()
    chain = scenario.chain
    draw_mechanism(ax, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    draw_mechanism(ax, chain, qvec, label=label, loads=scenario.loads)
    if extra is not None:
        extra(ax)
    _setup(ax, scenario, title)
    _legend_extras(ax, scenario)
    fig.tight_layout()
    return fig


def figure_png(fig):
    """``fig`` as PNG bytes (no timestamp or software metadata: identical input, identical
    bytes)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()


def save_figure(fig, path):
    """Save ``fig`` as PNG at ``path`` atomically."""

    atomic_write(path, figure_png(fig))


def _q_of(chain, q_dict):
    return chain.stack({k: v for k, v in q_dict.items()})


def _finite_q(q_dict):
    return all(v is not None for vals in q_dict.values() for v in vals)


def _equilibrium_plot(scenario, entry, title):
    if not entry.get("q") or not _finite_q(entry["q"]):
        return None
    q = _q_of(scenario.chain, entry["q"])
    state = "stable" if entry.get("stable") else "unstable"
    if not entry.get("converged"):
        state = "NOT converged"
    return mechanism_figure(scenario, q, title=f"{title}: load factor "
                                                f"{entry.get('load_factor', 1.0):.4g}, {state}")


def _stiffness_plot(scenario, entry, raw_eq_entry, title):
    eq = raw_eq_entry
    if eq is None or not eq.get("q") or not _finite_q(eq["q"]):
        return None
    q = _q_of(scenario.chain, eq["q"])
    at = entry.get("at")
    comp = entry.get("cartesian_compliance")

    def ellipse(ax):
        if not at or not comp:
            return
        frames, points = _configuration(scenario.chain, q)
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


def _buckling_plot(scenario, entry, title):
    chain = scenario.chain
    path = entry.get("path") if isinstance(entry.get("path"), dict) else None
    if path:
        fig = Figure(figsize=(11.5, 5.0), dpi=DPI)
        ax = fig.add_subplot(1, 2, 1)
        _path_panel(fig.add_subplot(1, 2, 2), scenario, entry, path, title)
    else:
        fig = Figure(figsize=(6.4, 5.6), dpi=DPI)
        ax = fig.add_subplot()
    draw_mechanism(ax, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    modes = entry.get("modes") or []
    factors = entry.get("load_factors") or []
    shown = 0
    for i, mode in enumerate(modes[:4]):
        if not isinstance(mode, dict) or not _finite_q(mode):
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
    _setup(ax, scenario, f"{title}: {sub} (mode amplitude arbitrary)")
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
    ax.set_title(_wrapped(f"{title}: stiffness along the loaded path"), fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, loc="best")


def _load_axis(scenario, factors):
    """The y axis of a force-deflection curve: the force itself when there is only one."""
    loads = scenario.loads
    unit = scenario.units["force"]
    if len(loads) == 1 and isinstance(loads[0], Force):
        mag = math.hypot(*loads[0].value)
        return [f * mag for f in factors], f"force at {loads[0].at} [{unit}]"
    if len(loads) == 1 and isinstance(loads[0], Tendon):
        return [f * loads[0].tension for f in factors], f"tendon tension [{unit}]"
    return list(factors), "load factor [-]"


def _sweep_plot(scenario, entry, title):
    chain = scenario.chain
    cases = entry.get("cases") or []
    curve = entry.get("curve") or {}
    fig = Figure(figsize=(11.5, 5.0), dpi=DPI)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    draw_mechanism(ax1, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    good = [i for i, c in enumerate(cases) if c.get("converged") and _finite_q(c.get("q", {}))]
    if good:
        picks = sorted({good[round(k * (len(good) - 1) / 4)] for k in range(5)})
        import matplotlib

        cmap = matplotlib.colormaps["viridis"]
        for j, i in enumerate(picks):
            c = cases[i]
            q = _q_of(chain, c["q"])
            draw_mechanism(ax1, chain, q, color=cmap(0.1 + 0.8 * j / max(len(picks) - 1, 1)),
                           label=f"load factor {c['load_factor']:.3g}",
                           show_points=(j == len(picks) - 1), lw=1.6,
                           loads=scenario.loads if j == len(picks) - 1 else ())
    _setup(ax1, scenario, f"{title}: shapes along the sweep")
    _legend_extras(ax1, scenario, fontsize=7)

    unit = scenario.units["length"]
    name = curve.get("point", "?")
    factors = entry.get("load_factors") or []
    yvals, ylabel = _load_axis(scenario, factors)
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
    ax2.set_title(_wrapped(f"{title}: force-deflection"), fontsize=10)
    ax2.grid(True, lw=0.4, alpha=0.5)
    ax2.axvline(0.0, color="0.6", lw=0.6)
    ax2.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


def _has_data(entry):
    keys = {"equilibrium": "q", "stiffness": "equilibrium", "buckling": "modes",
            "sweep": "cases"}
    return bool(entry.get(keys.get(entry["type"], "")))


def plot_results(scenario, results, out_dir):
    """Draw the plots of every analysis into ``out_dir``.

    With variants, every variant's analyses are drawn with its own mechanism, into files
    named after the variant (``<variant>-01-equilibrium.png``). Figures are rendered in
    parallel worker processes where the platform forks cheaply (rendering, not solving,
    dominates a small scenario's run time), and each file is written atomically.

    Returns
    -------
    files : list of str
        Names of the PNG files written (``01-equilibrium.png``, ...), in analysis order.
    problems : list of str
        One line per plot that could not be drawn (the others are still written).
    """
    from pathlib import Path


    out_dir = Path(out_dir)
    if not results.get("variants"):
        jobs = _plot_jobs(scenario, results["analyses"], "", scenario.name)
    else:
        by_name = {v.name: v for v in scenario.variants}
        jobs = []
        for vres in results["variants"]:
            variant = by_name[vres["name"]]
            jobs += _plot_jobs(variant.scenario, vres["analyses"], variant.name + "-",
                               f"{scenario.name} / {variant.name}")
    files, problems = [], []
    for fname, (png, problem) in zip([j[0] for j in jobs], _render_all(jobs)):
        if problem:
            problems.append(f"plot {fname}: {problem}")
        elif png is not None:
            atomic_write(out_dir / fname, png)
            files.append(fname)
    return files, problems


_JOBS = []  # the figures being rendered; forked workers inherit them


def _render(index):
    """PNG bytes of job ``index`` (or None if it has nothing to draw), and a problem."""
    try:
        fig = _JOBS[index][1]()
        return (None if fig is None else figure_png(fig)), ""
    except Exception as exc:  # noqa: BLE001 - one bad plot must not lose the others
        return None, f"{type(exc).__name__}: {exc}"


def _render_all(jobs):
    global _JOBS
    _JOBS = jobs
    try:
        workers = min(len(jobs), os.cpu_count() or 1)
        if workers > 1 and sys.platform.startswith("linux"):
            import multiprocessing

            try:
                with multiprocessing.get_context("fork").Pool(workers) as pool:
                    return pool.map(_render, range(len(jobs)))
            except OSError:  # no processes to be had: draw them here
                pass
        return [_render(i) for i in range(len(jobs))]
    finally:
        _JOBS = []


def _plot_jobs(scenario, entries, prefix, name):
    """``(file name, figure maker)`` for every analysis that has something to draw."""
    jobs = []
    makers = {"equilibrium": lambda e, t: _equilibrium_plot(scenario, e, t),
              "stiffness": lambda e, t: _stiffness_plot(scenario, e, e.get("equilibrium"), t),
              "buckling": lambda e, t: _buckling_plot(scenario, e, t),
              "sweep": lambda e, t: _sweep_plot(scenario, e, t)}
    for i, entry in enumerate(entries):
        kind = entry["type"]
        if kind not in makers or (not entry.get("converged") and not _has_data(entry)):
            continue
        title = f"{name} [{i + 1}] {kind}"
        jobs.append((f"{prefix}{i + 1:02d}-{kind}.png",
                     lambda e=entry, t=title, k=kind: makers[k](e, t)))
    return jobs
