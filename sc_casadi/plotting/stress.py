"""The stress figure of an ``equilibrium`` entry: the mechanism with each flexure coloured by
the magnitude of its bending stress (its curvature where no section is given), and the stress
along every flexure against arc length, with the allowable stress where one is given.

A spatial entry gets :func:`spatial_stress_figure`: a panel per flexure with its two bending
stresses, its torsional shear and the equivalent stress along the arc length (its bending
curvatures and twist rate where no section is given), the maximum marked.
"""

import numpy as np

from ..model.flexure import first_peak
from ..model.stress import flexure_stress
from .mechanism import (
    configuration,
    draw_mechanism,
    entry_q,
    new_figure,
    setup_axes,
    stress_unit,
    to_world,
    wrapped_title,
)

__all__ = ["stress_figure", "spatial_stress_figure", "spatial_profiles", "PROFILE_POINTS",
           "MAX_PANELS", "SPATIAL_STATIONS"]

# Samples along each flexure for the colouring and the profile.
PROFILE_POINTS = 161
# A spatial stress figure's panels at most (the first flexures in chain order).
MAX_PANELS = 8
# Stations along a spatial flexure: those of its results' peaks (the ``num`` default of
# SpatialFlexure.stress_summary), so the marked maximum is the entry's.
SPATIAL_STATIONS = 401


def _flexures(chain):
    proximal = dict(zip((e.name for e in chain.elements), chain.proximal_frames()))
    return [(e, proximal[e.name]) for e in chain.elements if e.kind == "flexure"]


def stress_figure(scenario, entry, title):
    """The figure, or None without coordinates or flexures (a spatial scenario's:
    :func:`spatial_stress_figure`)."""
    chain = scenario.chain
    if getattr(chain, "space", "") == "spatial":
        return spatial_stress_figure(scenario, entry, title)
    flexures = _flexures(chain)
    q = entry_q(chain, entry)
    if not flexures or q is None:
        return None
    from matplotlib.collections import LineCollection

    split = chain.split(q)
    frames, _ = configuration(chain, q)
    lu = scenario.units["length"]
    stresses = {e.name: flexure_stress(e, split[e.name], PROFILE_POINTS) for e, _ in flexures}
    with_stress = all(st.max_stress is not None for st in stresses.values())
    divisor, stress_label = stress_unit(scenario.units)
    quantity, unit = ("|stress|", stress_label) if with_stress else ("|curvature|", f"1/{lu}")
    scale = 1.0 / divisor if with_stress else 1.0  # stresses in MPa (SI units)

    def values(st):
        return scale * np.abs(st.stress if with_stress else st.curvature)

    top = max(float(values(st).max()) for st in stresses.values()) or 1.0
    fig = new_figure((11.0, 4.8))
    ax, prof = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    draw_mechanism(ax, chain, chain.rest(), rest=True, label="undeformed", show_points=False)
    draw_mechanism(ax, chain, q, color="0.75", lw=1.5, show_points=False)
    for e, prox in flexures:
        st = stresses[e.name]
        xs, ys = e.shape(split[e.name], num=PROFILE_POINTS)
        wx, wy = to_world(frames[prox], xs, ys)
        pts = np.column_stack([wx, wy])
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        v = values(st)
        lines = LineCollection(segs, cmap="inferno_r", linewidths=4.5, zorder=4)
        lines.set_array(0.5 * (v[:-1] + v[1:]) if len(v) == len(pts) else np.full(len(segs),
                                                                                v.max()))
        lines.set_clim(0.0, top)
        ax.add_collection(lines)
        prof.plot(st.s, values(st), lw=1.6, label=e.name)
        prof.plot([st.at_s], [scale * (st.max_stress if with_stress else st.max_curvature)],
                  "o", ms=4, color=prof.lines[-1].get_color())
    fig.colorbar(lines, ax=ax, label=f"{quantity} [{unit}]", shrink=0.8)
    setup_axes(ax, scenario, f"{title}: {quantity} along the flexures")
    allowed = {e.allowable_stress for e, _ in flexures if e.allowable_stress}
    for a in sorted(allowed) if with_stress else ():
        prof.axhline(scale * a, color="#d62728", ls="--", lw=1.0,
                     label=f"allowable {scale * a:.4g} {unit}")
    # From zero: how far below the allowable a flexure is reads off the axis.
    prof.set_ylim(bottom=0.0)
    prof.ticklabel_format(axis="y", useOffset=False)
    prof.set_xlabel(f"arc length s [{lu}]")
    prof.set_ylabel(f"{quantity} [{unit}]")
    prof.set_title(wrapped_title(f"{quantity} against arc length (dots: the maxima)", 56),
                   fontsize=10)
    prof.grid(True, lw=0.4, alpha=0.5)
    prof.legend(fontsize=8)
    fig.tight_layout()
    return fig


def spatial_profiles(flexure, q):
    r"""What the spatial stress figure draws along ``flexure`` (a
    :class:`~sc_casadi.model.spatial.SpatialFlexure`) at its coordinates ``q``: ``(s,
    curves, peak)``. With a rectangular section the curves are its
    :meth:`~sc_casadi.model.spatial.SpatialFlexure.stress` at the stations its results'
    peaks are taken at: the bending stresses :math:`\sigma_y = E|\kappa_y| w/2`,
    :math:`\sigma_z = E|\kappa_z| t/2`, the torsional shear :math:`\tau` and the
    equivalent :math:`\sqrt{\sigma^2 + 3\tau^2}`, :math:`\sigma = \sigma_y + \sigma_z`;
    ``peak`` is ``(s, value)`` of the equivalent's maximum (the entry's ``stress_at_s``
    and ``max_stress``). Without a section: :math:`|\kappa_y|`, :math:`|\kappa_z|`, the twist
    rate :math:`|\kappa_x|` and the bending curvature :math:`\sqrt{\kappa_y^2 +
    \kappa_z^2}` (from the rest curvature), ``peak`` its maximum (``at_s``,
    ``max_curvature``). ``curves``: ``[(label, values, is_the_peak_curve)]``.

    >>> from sc_casadi import SpatialFlexure
    >>> f = SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=2)
    >>> s, curves, (at, top) = spatial_profiles(f, [0.0, 0.0, 0.0, 0.0, 0.5, 0.0])
    >>> [c[0] for c in curves][-1], round(top, 6), at
    ('bending curvature', 0.5, 0.0)
    """
    q = np.asarray(q, dtype=float)
    out = flexure.stress(q, SPATIAL_STATIONS)
    if out is not None:
        s, eq = out["s"], out["equivalent"]
        curves = [("bending about y: σ_y = E |κ_y| w/2", out["sigma_y"], False),
                  ("bending about z: σ_z = E |κ_z| t/2", out["sigma_z"], False),
                  ("torsional shear τ", out["tau"], False),
                  ("equivalent √(σ² + 3τ²), σ = σ_y + σ_z", eq, True)]
    else:  # the stations and curvature of the entry's max_curvature (stress_summary)
        s = np.linspace(0.0, flexure.length, SPATIAL_STATIONS)
        u = flexure.curvature_numeric(q, s) - np.array(flexure.rest_curvature)[:, None]
        eq = np.hypot(u[1], u[2])
        curves = [("|κ_y| (bending about y)", np.abs(u[1]), False),
                  ("|κ_z| (bending about z)", np.abs(u[2]), False),
                  ("twist rate |κ_x|", np.abs(u[0]), False),
                  ("bending curvature", eq, True)]
    top, at = first_peak(eq, s)  # a peak reached at several points: the first, as results'
    return s, curves, (at, top)


def spatial_stress_figure(scenario, entry, title):
    """The stress along each spatial flexure of an equilibrium ``entry``: one panel per
    flexure (the first :data:`MAX_PANELS`) with :func:`spatial_profiles`' curves against
    the arc length, the maximum marked and the allowable stress where one is given; None
    without coordinates or flexures."""
    chain = scenario.chain
    flexures = [e for e in chain.elements if e.kind == "flexure"]
    q = entry_q(chain, entry)
    if not flexures or q is None:
        return None
    split = chain.split(q)
    shown = flexures[:MAX_PANELS]
    lu = scenario.units["length"]
    divisor, stress_label = stress_unit(scenario.units)
    cols = 1 if len(shown) == 1 else 2
    rows = -(-len(shown) // cols)
    fig = new_figure((5.8 * cols, 3.6 * rows + 0.6))
    colours = ("#1f77b4", "#2ca02c", "#9467bd")
    sections = []
    for k, e in enumerate(shown):
        ax = fig.add_subplot(rows, cols, k + 1)
        s, curves, (at, top) = spatial_profiles(e, split[e.name])
        sections.append(e.stress(split[e.name], 2) is not None)
        scale, unit = (1.0 / divisor, stress_label) if sections[-1] else (1.0, f"1/{lu}")
        for lab, values, main in curves[-1:] + curves[:-1]:  # the peak's curve underneath
            ax.plot(s, scale * values, color="0.55" if main else colours[len(ax.lines) - 1],
                    lw=3.0 if main else 1.3, ls="-" if main else "--", label=lab)
        ax.plot([at], [scale * top], "o", ms=5, color="#d62728", zorder=5,
                label=f"maximum {scale * top:.4g} {unit} at s = {at:.4g} {lu}")
        if sections[-1] and e.allowable_stress:
            ax.axhline(scale * e.allowable_stress, color="#d62728", ls=":", lw=1.2,
                       label=f"allowable {scale * e.allowable_stress:.4g} {unit}")
        ax.set_ylim(bottom=0.0)  # from zero: how far below the allowable reads off the axis
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_xlabel(f"arc length s [{lu}]")
        ax.set_ylabel(f"{'stress' if sections[-1] else 'curvature'} [{unit}]")
        ax.set_title(f"flexure {e.name}", fontsize=9)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=6.5, loc="best")
    more = len(flexures) - len(shown)
    what = ("stress" if all(sections) else "curvature (no section given)" if not any(sections)
            else "stress (curvature where no section is given)")
    head = f"{title}: {what} along the flexures"
    if more:
        head += f" (the first {len(shown)} of {len(flexures)})"
    fig.suptitle(wrapped_title(head, 96), fontsize=9)
    fig.tight_layout()
    return fig
