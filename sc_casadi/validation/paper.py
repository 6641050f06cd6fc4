"""Reproduce the paper's validation figures (and one it lacks) into ``plots/``.

Run ``sc-casadi paper --out plots`` (or ``python -m sc_casadi.validation.paper``). It writes

* ``paper_fig6_7_tip_errors.png``: tip position and angle error of the 2- and 3-parameter
  models against theta for cases A/B/C (paper figs. 6-7);
* ``paper_case_shapes.png``: SC-3 shapes over the exact elastica for cases B and C;
* ``paper_fig8_finger.png`` and ``paper_table1_finger.md``: the two-link tendon finger, SC-3
  against the 16-segment rotational-link model (paper fig. 8, table I);
* ``buckling_convergence.png``: the cantilever's buckling load against ``n``;
* ``buckling_path.png``: the post-buckled cantilever (continuation from rest, the branch
  found along the critical mode) against the exact elastica, with the smallest eigenvalue
  and the determinant of the tangent stiffness against the load factor;
* ``tip_error_vs_coordinates.png``: tip error against the number of generalized coordinates,
  SC against the discrete model, on a log scale (the figure the paper lacks);
* ``mechanisms.png``: beyond serial chains: the parallel-guiding stage (shapes; lateral and
  parasitic motion of SC-10 against the exact elastica of both flexures coupled through
  the stage, and the linear 24 EI/L^3), the tendon finger closing on a round object (shape
  and contact force against the tension), and the buckling loads of clamped-pinned and
  clamped-guided flexures against ``n`` (the paper's "constrained flexure" future work);
* ``finger_stress.png`` and ``designed_finger.png``: the shipped finger's stress, and the
  shipped designed finger (``scenarios/designed-finger.yaml``) before and after its design,
  both read from the scenarios folder of the source checkout (``--scenarios``, default
  ``scenarios`` in the current folder; the package reads no path of its installation);
* ``summary.md``: the numbers behind every figure.

Examples
--------
>>> from sc_casadi.validation.paper import tip_case_table
>>> rows = tip_case_table(thetas=(60.0,), ns=(3,))
>>> rows[0]["case"], rows[0]["n"], rows[0]["position_error"] < 0.01
('A', 3, True)
"""

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.buckling import buckling_loads, stiffness_curve  # noqa: E402
from ..analysis.buckling_path import buckling_path  # noqa: E402
from ..analysis.equilibrium import solve_equilibrium, sweep_equilibrium  # noqa: E402
from ..model.assembly import Chain, Point  # noqa: E402
from ..model.constraints import Circle, Contact  # noqa: E402
from ..model.flexure import Flexure  # noqa: E402
from ..model.links import Link  # noqa: E402
from ..model.loads import Force, Moment, Tendon  # noqa: E402
from ..model.mechanism import Mechanism  # noqa: E402
from ..model.se2 import Pose  # noqa: E402
from ..plotting.figures import draw_mechanism  # noqa: E402
from ..plotting.mechanism import save_figure  # noqa: E402
from ..plotting.stress import stress_figure  # noqa: E402
from ..reference.elastica import solve_elastica  # noqa: E402
from ..reference.studies import (  # noqa: E402
    TIP_CASES,
    cantilever,
    compare_tip_case,
    constrained_column,
    paper_tip_load,
    parallel_stage,
    parallel_stage_elastica,
    tip_error_study,  # noqa: E402
)
from ..scenario import load_scenario, run_scenario  # noqa: E402
from ..scenario.analyses import kind as analysis_kind  # noqa: E402

__all__ = ["tip_case_table", "finger", "finger_table", "buckling_table", "mechanism_tables",
           "main"]

THETAS = tuple(float(t) for t in range(20, 106, 5))
EULER = math.pi**2 / 4
DPI = 130
FLOOR = 1e-4


def tip_case_table(thetas=THETAS, ns=(2, 3)):
    """Rows ``{case, theta_deg, n, position_error, angle_error_deg}`` of paper III.B."""
    rows = []
    for case in TIP_CASES:
        for theta in thetas:
            ref = paper_tip_load(case, theta)
            for n in ns:
                c = compare_tip_case(case, theta, n=n, reference=ref)
                rows.append({"case": case, "theta_deg": theta, "n": n,
                             "position_error": c.position_error,
                             "angle_error_deg": c.angle_error_deg, "stable": c.stable})
    return rows


def finger(model="smooth_curvature", n=3, segments=16):
    """The two-link tendon finger of ``scenarios/two-link-finger.yaml`` (SI units)."""
    kw = {"model": model, "n": n, "segments": segments}
    return Chain(
        [Flexure("proximal", length=0.012, EI=1.0e-3, **kw),
         Link("proximal_link", length=0.045),
         Flexure.from_section("distal", length=0.010, E=2.0e9, width=0.01,
                              thickness=0.00085, **kw),
         Link("distal_link", length=0.030)],
        points={"pad": Point("distal", (0.015, 0.005)), "tip": Point("distal_link", (0.0, 0.0)),
                "t0": Point("base", (-0.005, 0.005)), "t1": Point("proximal", (0.0, 0.005)),
                "t2": Point("proximal", (0.045, 0.005)), "t3": Point("distal", (0.0, 0.005)),
                "t4": Point("distal", (0.022, 0.005))},
        base=Pose.from_deg(0.0, 0.0, 90.0),
    )


FINGER_TENSION = 10.0  # N, the paper's tendon
FINGER_PAD_FORCE = (0.5, 0.0)  # N, its pad force (case iv)


def finger_loads(pad_force):
    """The paper's loads on :func:`finger`: the tendon, with the pad force if asked."""
    loads = [Tendon(FINGER_TENSION, ("t0", "t1", "t2", "t3", "t4"))]
    return loads + [Force("pad", FINGER_PAD_FORCE)] if pad_force else loads


def finger_table():
    """Pad pose of SC-3 and the 16-segment model, tendon alone and with the pad force."""
    rows = []
    for pad_force in (False, True):
        for label, chain in (("16-segment", finger("discrete")), ("SC-3", finger())):
            res = solve_equilibrium(chain, finger_loads(pad_force))
            pad = res.points["pad"]
            rows.append({"case": "tendon + pad force" if pad_force else "tendon",
                         "model": label, "x": pad.x, "y": pad.y, "angle_deg": pad.angle_deg,
                         "result": res})
    return rows


def buckling_table(ns=range(1, 9)):
    """Critical axial load ``P L^2/EI`` of the SC-n cantilever and its error vs Euler."""
    rows = []
    for n in ns:
        b = buckling_loads(cantilever(n=n), [Force("tip", (-1.0, 0.0))])
        crit = b.critical_load_factor
        rows.append({"n": n, "critical": crit,
                     "relative_error": None if crit is None else crit / EULER - 1.0})
    return rows


def _fig_tip_errors(rows, out):
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.2), sharex=True)
    for j, case in enumerate(TIP_CASES):
        for n, style in ((2, "s--"), (3, "o-")):
            sel = [r for r in rows if r["case"] == case and r["n"] == n]
            th = [r["theta_deg"] for r in sel]
            # Case A is an arc, exact to rounding: show it on the floor of the log axis.
            axes[0, j].plot(th, [max(100 * r["position_error"], FLOOR) for r in sel], style,
                            ms=4, label=f"{n}-parameter SC")
            axes[1, j].plot(th, [max(r["angle_error_deg"], FLOOR) for r in sel], style, ms=4,
                            label=f"{n}-parameter SC")
        axes[0, j].axhline(1.0, color="0.5", lw=0.8, ls=":", label="1 % of L")
        axes[1, j].axhline(1.0, color="0.5", lw=0.8, ls=":", label="1 deg")
        axes[0, j].set_title(f"case {case}")
        axes[1, j].set_xlabel(r"force angle $\theta$ from the tip tangent [deg]")
        for ax in axes[:, j]:
            ax.set_yscale("log")
            ax.set_ylim(FLOOR / 3, 20)
            ax.grid(alpha=0.3, which="both")
            if case == "A":
                ax.text(0.5, 0.5, "pure moment: a circular arc,\nexact for every n\n"
                        f"(errors below {FLOOR:g})", transform=ax.transAxes, ha="center",
                        fontsize=9, color="0.3")
    axes[0, 0].set_ylabel("tip position error [% of L]")
    axes[1, 0].set_ylabel("tip angle error [deg]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Smooth curvature model vs exact elastica, tip held at 90 deg "
                 "(paper figs. 6-7)")
    fig.tight_layout()
    fig.savefig(out / "paper_fig6_7_tip_errors.png", dpi=DPI)
    plt.close(fig)


def _fig_case_shapes(out):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.8))
    for ax, case in zip(axes, ("B", "C")):
        for k, theta in enumerate((20.0, 60.0, 105.0)):
            ref = paper_tip_load(case, theta)
            s = ref.sample(201)
            color = f"C{k}"
            ax.plot(s["x"], s["y"], color="k", lw=3.5, alpha=0.25,
                    label="exact elastica" if k == 0 else None)
            chain = cantilever(n=3)
            res = solve_equilibrium(chain, [Force("tip", ref.force)] + _moment(ref),
                                    initial={"beam": ref.legendre_coefficients(3)})
            q = res.q_vector
            xs, ys = chain.elements[0].shape(q)
            ax.plot(xs, ys, color=color, lw=1.5, label=rf"SC-3, $\theta$ = {theta:.0f} deg")
            tip = res.points["tip"]
            end = (tip.x + 0.15 * math.cos(math.radians(90 + theta)),
                   tip.y + 0.15 * math.sin(math.radians(90 + theta)))
            ax.annotate("", xy=end, xytext=(tip.x, tip.y),
                        arrowprops={"arrowstyle": "->", "color": color})
            ax.plot(*end, alpha=0)  # annotations do not autoscale: keep the arrow in view
        ax.set_title(f"case {case}" + (" (moment reversed)" if case == "C" else ""))
        ax.set_xlabel("x / L")
        ax.set_ylabel("y / L")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "paper_case_shapes.png", dpi=DPI)
    plt.close(fig)


def _moment(ref):
    return [Moment("beam", ref.moment)] if ref.moment else []


def _fig_finger(rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for ax, case in zip(axes, ("tendon", "tendon + pad force")):
        sel = [r for r in rows if r["case"] == case]
        rest = finger()
        draw_mechanism(ax, rest, rest.rest(), rest=True, show_points=False)
        for r, color in zip(sel, ("#d62728", "#1f77b4")):
            res = r["result"]
            draw_mechanism(ax, res.chain, res.q_vector, color=color, label=r["model"],
                           show_points=False, loads=res.loads if color == "#1f77b4" else (),
                           alpha=0.8 if color == "#d62728" else 1.0,
                           lw=3.0 if color == "#d62728" else 1.6)
        pad = sel[-1]["result"].points["pad"]
        ax.plot([pad.x], [pad.y], "k*", ms=9, label="pad")
        ax.set_title(f"10 N {case}" if case == "tendon" else "10 N tendon + 0.5 N pad force")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle("Two-link tendon finger: SC-3 vs 16 rotational links (paper fig. 8)")
    fig.tight_layout()
    fig.savefig(out / "paper_fig8_finger.png", dpi=DPI)
    plt.close(fig)


def _fig_buckling(rows, out):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ns = [r["n"] for r in rows if r["critical"] is not None]
    err = [abs(r["relative_error"]) for r in rows if r["critical"] is not None]
    ax.semilogy(ns, err, "o-", label="SC-n, axial tip load")
    for n, paper in ((2, 2.4860), (3, 2.4677)):
        ax.semilogy([n], [paper / EULER - 1], "kx", ms=9,
                    label="paper" if n == 2 else None)
    ax.set_xlabel("smooth-curvature parameters n")
    ax.set_ylabel(r"$|P_{cr}/P_{Euler} - 1|$, $P_{Euler} = \pi^2 EI/(4L^2)$")
    ax.set_title("Cantilever buckling load converges to Euler's")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "buckling_convergence.png", dpi=DPI)
    plt.close(fig)


def _fig_buckling_path(out, n=6):
    """Post-buckling of the axially compressed cantilever, SC-n against the elastica."""
    chain, loads = cantilever(n=n), [Force("tip", (-1.0, 0.0))]
    path = buckling_path(chain, loads, max_factor=3.0 * EULER, num=61)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.4))
    lam = path.load_factors / EULER
    straight = [abs(c.points["tip"].y) for c in path.cases]
    stable = np.array([c.stable for c in path.cases])
    ax.plot(np.array(straight)[stable], lam[stable], "-", color="C0", label="straight, stable")
    ax.plot(np.array(straight)[~stable], lam[~stable], "--", color="C0",
            label="straight, unstable")
    # The bent branch leaves the straight one at the bifurcation, with zero deflection.
    crit = path.critical_load_factor or EULER
    post_lam = np.r_[crit, path.post_buckled_load_factors] / EULER
    post = [0.0] + [abs(c.points["tip"].y) for c in path.post_buckled_cases]
    ax.plot(post, post_lam, "-", color="C3", lw=2, label=f"post-buckled SC-{n} (stable)")
    ref_lam = np.linspace(1.02, 3.0, 12)
    ref = [abs(solve_elastica((-f * EULER, 0.0), tip_angle_guess=1.5).tip_y) for f in ref_lam]
    ax.plot(ref, ref_lam, "ko", mfc="none", label="exact elastica")
    for cp in path.critical_points:
        ax.axhline(cp.load_factor / EULER, color="0.5", ls=":", lw=0.8)
    _label(ax, "Post-buckled cantilever: continuation and branch switching",
           "lateral tip deflection |y| / L", r"axial load $P / P_{Euler}$", loc="lower right")
    factors = np.linspace(0.0, 3.0 * EULER, 301)
    _, mins, dets = stiffness_curve(chain, loads, factors)
    bx.plot(factors / EULER, np.asarray(mins) / chain.stiffness_scale(), label=
            r"smallest eigenvalue of $K(\lambda)$ / stiffness scale")
    bx.plot(factors / EULER, dets, label=r"$\det K(\lambda) / \det K_{el}$")
    bx.plot(path.load_factors / EULER, path.min_eigenvalues / chain.stiffness_scale(), ".",
            ms=3, label="smallest eigenvalue along the loaded path")
    bx.axhline(0.0, color="0.5", lw=0.6)
    bx.set_ylim(-1.5, 1.5)
    _label(bx, f"Tangent stiffness of the straight SC-{n} cantilever",
           r"load factor $\lambda / P_{Euler}$", "[-]", loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "buckling_path.png", dpi=DPI)
    plt.close(fig)


def _fig_tip_error(study, out):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    n, e = np.array(study["sc"]).T
    ax.loglog(n, e, "o-", label="smooth curvature, n terms")
    N, d = np.array(study["discrete"]).T
    ax.loglog(N, d, "s-", label="rotational links, N segments")
    ax.loglog(N, d[0] * (N / N[0]) ** -2.0, "k:", lw=0.8, label=r"$N^{-2}$")
    ax.set_xlabel("generalized coordinates per flexure")
    ax.set_ylabel("tip position error / L")
    ax.set_title(r"Large transverse tip load $PL^2/EI = 5$ vs exact elastica")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "tip_error_vs_coordinates.png", dpi=DPI)
    plt.close(fig)


STAGE_FORCES = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
CONSTRAINED_EXACT = {"slider": 4.493409457909064**2, "angle": math.pi**2}


def mechanism_tables():
    """The numbers of ``mechanisms.png``: stage rows ``{force, y, x, y_ref, x_ref}`` (SC-10
    against :func:`~sc_casadi.reference.studies.parallel_stage_elastica`), grasp rows ``{tension,
    normal_force, gap}`` and constrained buckling rows ``{kind, n, critical, error}``."""
    mech = parallel_stage(n=10)
    sweep = sweep_equilibrium(mech, [Force("stage_mid", (0.0, 1.0))], STAGE_FORCES)
    stage = []
    for f, case in zip(STAGE_FORCES, sweep.cases):
        ref = parallel_stage_elastica(f)
        mid = case.points["stage_mid"]
        stage.append({"force": f, "x": mid.x, "y": mid.y, "x_ref": ref.x, "y_ref": ref.y,
                      "result": case})
    hand = Mechanism({"finger": finger()}, constraints={
        "object": Contact("pad", Circle(GRASP_OBJECT[0], GRASP_OBJECT[1]))})
    tensions = np.linspace(0.0, 1.0, 21)
    grasp = [{"tension": 10.0 * lam, "normal_force": c.reactions["object"]["normal_force"],
              "gap": c.reactions["object"]["gap"], "result": c}
             for lam, c in zip(tensions, sweep_equilibrium(hand, finger_loads(False),
                                                           tensions).cases)]
    buck = []
    for kind, exact in CONSTRAINED_EXACT.items():
        for n in range(2, 11):
            crit = buckling_loads(constrained_column(kind, n),
                                  [Force("tip", (-1.0, 0.0))]).critical_load_factor
            buck.append({"kind": kind, "n": n, "critical": crit, "error": crit / exact - 1})
    return stage, grasp, buck


# The finger's round object (world coordinates), as in scenarios/finger-grasp.yaml.
GRASP_OBJECT = ((-0.0391, 0.0718), 0.015)


def _label(ax, title, xlabel, ylabel, which="major", **legend):
    """Title, axis labels, a light grid (on the ``which`` ticks) and a small legend
    (``legend``: its other options, e.g. ``loc``)."""
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which=which)
    ax.legend(fontsize=8, **legend)


def _fig_mechanisms(stage, grasp, buck, out):
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    ax = axes[0, 0]
    mech = stage[-1]["result"].chain
    draw_mechanism(ax, mech, mech.rest(), rest=True, show_points=False)
    for row, color in zip(stage[2::2], ("#9ecae1", "#4292c6", "#08519c")):
        res = row["result"]
        draw_mechanism(ax, mech, res.q_vector, color=color, show_points=False,
                       label=f"F = {row['force']:g} EI/L^2")
        tip, weld = res.frames["lower"], res.points["stage_lower"]
        ax.plot([tip.x, weld.x], [tip.y, weld.y], color=color, lw=5, solid_capstyle="butt")
    ax.set_aspect("equal", adjustable="datalim")
    _label(ax, "Parallel-guiding stage: two flexures welded to a rigid stage", "x / L", "y / L",
           loc="upper left")
    bx = axes[0, 1]
    f = np.array([r["force"] for r in stage])
    y0 = mech.points["stage_mid"].at[1]
    bx.plot(f, [r["y"] - y0 for r in stage], "-", color="C0", label="lateral, SC-10")
    bx.plot(f, [r["y_ref"] - y0 for r in stage], "o", color="C0", mfc="none",
            label="lateral, coupled exact elastica")
    bx.plot(f, f / 24.0, ":", color="0.4", label=r"linear $F L^3 / 24 EI$")
    bx.plot(f, [1.0 - r["x"] for r in stage], "-", color="C3", label="parasitic (axial), SC-10")
    bx.plot(f, [1.0 - r["x_ref"] for r in stage], "s", color="C3", mfc="none",
            label="parasitic, coupled exact elastica")
    _label(bx, "Stage motion: SC-10 vs the exact elastica", r"lateral force $F L^2 / EI$",
           "stage motion / L")
    cx = axes[1, 0]
    hand = grasp[-1]["result"].chain
    draw_mechanism(cx, hand, hand.rest(), rest=True, show_points=False)
    for row, color in ((grasp[6], "#9ecae1"), (grasp[-1], "#08519c")):
        res = row["result"]
        draw_mechanism(cx, hand, res.q_vector, color=color, show_points=False,
                       loads=res.loads if row is grasp[-1] else (),
                       label=f"tendon {row['tension']:g} N")
    pad = grasp[-1]["result"].points["pad"]
    cx.plot([pad.x], [pad.y], "k*", ms=9, label="pad (in contact)")
    cx.set_aspect("equal", adjustable="datalim")
    _label(cx, "Tendon finger closing on a round object (contact)", "x [m]", "y [m]",
           loc="lower right")
    inset = cx.inset_axes([0.08, 0.55, 0.36, 0.36])
    inset.plot([r["tension"] for r in grasp], [r["normal_force"] for r in grasp], "o-", ms=3)
    inset.set_xlabel("tension [N]", fontsize=7)
    inset.set_ylabel("contact force [N]", fontsize=7)
    inset.tick_params(labelsize=6)
    inset.grid(alpha=0.3)
    dx = axes[1, 1]
    for kind, label in (("slider", r"clamped-pinned, $2.0457\,\pi^2 EI/L^2$"),
                        ("angle", r"clamped-guided, $\pi^2 EI/L^2$")):
        sel = [r for r in buck if r["kind"] == kind and r["error"] > 1e-14]
        dx.semilogy([r["n"] for r in sel], [r["error"] for r in sel], "o-", label=label)
    _label(dx, "Buckling of constrained flexures (closed loops)",
           "smooth-curvature parameters n", r"$P_{cr} / P_{exact} - 1$", which="both")
    fig.tight_layout()
    fig.savefig(out / "mechanisms.png", dpi=DPI)
    plt.close(fig)


def _mechanism_summary(stage, grasp, buck):
    lines = ["", "## Parallel-guiding stage (two flexures, L = 1, gap 0.3, SC-10)", "",
             "| F L^2/EI | lateral y - y0 | parasitic 1 - x | coupled elastica y - y0 | "
             "coupled elastica 1 - x |", "| --- | --- | --- | --- | --- |"]
    for r in stage:
        lines.append(f"| {r['force']:g} | {r['y'] - 0.15:.7f} | {1 - r['x']:.7f} | "
                     f"{r['y_ref'] - 0.15:.7f} | {1 - r['x_ref']:.7f} |")
    touching = [r for r in grasp if r["normal_force"] > 1e-9]
    lines += ["", "## Finger closing on a round object", "",
              f"First contact between tension {touching[0]['tension'] - 0.5:g} and "
              f"{touching[0]['tension']:g} N; contact force at 10 N: "
              f"{grasp[-1]['normal_force']:.4f} N; smallest gap "
              f"{min(r['gap'] for r in grasp):.2e} m.",
              "", "## Buckling of constrained flexures", "",
              "| end | n | P_cr L^2/EI | vs exact |", "| --- | --- | --- | --- |"]
    for r in buck:
        end = "pinned (slider)" if r["kind"] == "slider" else "guided (angle)"
        lines.append(f"| {end} | {r['n']} | {r['critical']:.7f} | {r['error']:+.2e} |")
    return lines


def _summary(tip_rows, finger_rows, buck_rows, study):
    lines = ["# Validation numbers behind plots/", "",
             "Regenerated by `sc-casadi paper --out plots`. Nondimensional: L = 1, EI = 1.", "",
             "## Tip deflection, tip held at 90 deg (paper III.B)", "",
             "Worst case over theta = 20..105 deg.", "",
             "| case | n | max position error [% L] | max angle error [deg] |",
             "| --- | --- | --- | --- |"]
    for case in TIP_CASES:
        for n in (2, 3):
            sel = [r for r in tip_rows if r["case"] == case and r["n"] == n]
            lines.append(f"| {case} | {n} | {100 * max(r['position_error'] for r in sel):.3f} | "
                         f"{max(r['angle_error_deg'] for r in sel):.3f} |")
    lines += ["", "## Two-link finger (paper III.C, table I)", "",
              "| load | model | pad x [m] | pad y [m] | pad angle [deg] |",
              "| --- | --- | --- | --- | --- |"]
    for r in finger_rows:
        lines.append(f"| {r['case']} | {r['model']} | {r['x']:.5f} | {r['y']:.5f} | "
                     f"{r['angle_deg']:.4f} |")
    for case in ("tendon", "tendon + pad force"):
        a, b = [r for r in finger_rows if r["case"] == case]
        dist = math.hypot(a["x"] - b["x"], a["y"] - b["y"])
        lines.append(f"\n{case}: pad distance {dist * 1e6:.1f} um = "
                     f"{100 * dist / 0.097:.3f} % of the finger length, angle difference "
                     f"{abs(a['angle_deg'] - b['angle_deg']):.3f} deg.")
    lines += ["", "## Buckling of the clamped-free cantilever", "",
              "| n | P_cr L^2/EI | vs Euler pi^2/4 |", "| --- | --- | --- |"]
    for r in buck_rows:
        if r["critical"] is not None:
            lines.append(f"| {r['n']} | {r['critical']:.7f} | {100 * r['relative_error']:+.4f} % |")
    lines += ["", "## Tip error vs coordinates (P L^2/EI = 5, transverse)", "",
              "| SC n | error / L |", "| --- | --- |"]
    lines += [f"| {n} | {e:.3e} |" for n, e in study["sc"]]
    lines += ["", "| discrete N | error / L |", "| --- | --- |"]
    lines += [f"| {n} | {e:.3e} |" for n, e in study["discrete"]]
    return "\n".join(lines) + "\n"


def _table_one(finger_rows):
    lines = ["# Finger pad pose (the paper's table I, our geometry)", "",
             "| case | pad x [m] | pad y [m] | pad angle [deg] |", "| --- | --- | --- | --- |"]
    labels = iter(("(i)", "(ii)", "(iii)", "(iv)"))
    for r in finger_rows:
        lines.append(f"| {r['model']}, {r['case']} {next(labels)} | {r['x']:.4f} | "
                     f"{r['y']:.4f} | {r['angle_deg']:.4f} |")
    return "\n".join(lines) + "\n"


#: The shipped scenarios two of the figures draw, in the scenarios folder (``--scenarios``).
FINGER_SCENARIO = "two-link-finger.yaml"
DESIGNED_FINGER = "designed-finger.yaml"


def _fig_finger_stress(out, scenarios):
    """The README's stress figure: the shipped finger scenario's first equilibrium (sc3),
    its flexures coloured by stress and the stress along them (as ``sc-casadi run`` draws
    it)."""
    scenario = load_scenario(scenarios / FINGER_SCENARIO)
    variant = scenario.variants[0]
    entry = run_scenario(variant.scenario).results["analyses"][0]
    fig = stress_figure(variant.scenario, entry, f"{scenario.name} / {variant.name}")
    save_figure(fig, out / "finger_stress.png")


def _fig_designed_finger(out, scenarios):
    """The README's design figure: the shipped designed finger's ``design`` analysis, the
    start and the optimum at 10 N (as ``sc-casadi run`` draws it)."""
    scenario = load_scenario(scenarios / DESIGNED_FINGER)
    entry = run_scenario(scenario).results["analyses"][1]
    fig = analysis_kind("design").figure(scenario, entry, scenario.name)
    save_figure(fig, out / "designed_finger.png")


def main(argv=None):
    """Regenerate every validation figure into ``--out`` (default ``plots``)."""
    parser = argparse.ArgumentParser(prog="sc-casadi paper", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="plots", help="folder for the figures (default plots)")
    parser.add_argument("--scenarios", default="scenarios", type=Path,
                        help="the source checkout's scenarios folder, for the finger figures "
                             "(default scenarios)")
    args = parser.parse_args(argv)
    missing = [str(args.scenarios / name) for name in (FINGER_SCENARIO, DESIGNED_FINGER)
               if not (args.scenarios / name).is_file()]
    if missing:  # before minutes of studies
        print(f"error: {', '.join(missing)} not found: two figures draw the shipped "
              f"scenarios; run this in the root of a source checkout of sc_casadi, or give "
              f"--scenarios DIR", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tip_rows = tip_case_table()
    _fig_tip_errors(tip_rows, out)
    _fig_case_shapes(out)
    finger_rows = finger_table()
    _fig_finger(finger_rows, out)
    (out / "paper_table1_finger.md").write_text(_table_one(finger_rows))
    buck_rows = buckling_table()
    _fig_buckling(buck_rows, out)
    _fig_buckling_path(out)
    study = tip_error_study(force=(0.0, 5.0), ns=range(1, 9),
                            segments=(4, 8, 16, 32, 64, 128, 256))
    _fig_tip_error(study, out)
    stage, grasp, constrained = mechanism_tables()
    _fig_mechanisms(stage, grasp, constrained, out)
    _fig_finger_stress(out, args.scenarios)
    _fig_designed_finger(out, args.scenarios)
    (out / "summary.md").write_text(_summary(tip_rows, finger_rows, buck_rows, study)
                                    + "\n".join(_mechanism_summary(stage, grasp, constrained))
                                    + "\n")
    print(f"wrote the validation figures and summary.md to {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
