"""Design: time to converge of the full-space design NLP, and its growth with the load cases.

The problem: the paper's two-link tendon finger (``scenarios/designed-finger.yaml``'s model)
with 6 variables -- both flexure thicknesses and the offsets of tendon guides t0 to t3 -- is
fitted to the pad-angle curve of another finger (thicknesses 0.9 / 0.8 mm, every offset
4.5 mm) over K load cases (the 10 N tendon at load factors evenly spaced in [0.55, 1]),
with both flexures' stress bounded at every case. The full-space formulation has
6 + 6 K unknowns and 6 K equilibrium rows; its KKT matrix is block-arrow sparse, so the
work should grow about linearly in K.

Times are medians of repeats after a warm-up, with the NLP built and cached (the build --
the symbolic graph, exact Hessian and IPOPT's setup, into an empty cache -- is apart).
"total" is one ``optimize_design`` call: each case's start equilibrium, IPOPT, and the
verification (each case loaded again from rest by the plain solver); "IPOPT" is the NLP
alone, solved again from the same start (``DesignResult.nlp_point``). Every run is checked:
converged, verified, the curve met within 1e-4 rad (a least-squares optimum is as exact as
the square root of the tolerance).

Run: ``python benchmarks/design.py [--quick] [--out DIR]``.
"""

import math
import sys
import time

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import (
    Study,
    fmt_num,
    fmt_time,
    loglog_slope,
    plot_path,
    pyplot,
    repeat,
    save_plot,
    study_main,
)

from sc_casadi import Flexure, Target, clear_caches, optimize_design, solve_equilibrium
from sc_casadi.analysis.design import with_design
from sc_casadi.validation.paper import finger, finger_loads

TARGET = 2.0  # seconds to converge, 6 variables x 10 load cases
VARIABLES = {"elements.proximal.thickness": (3e-4, 2e-3), "elements.distal.thickness":
             (3e-4, 2e-3), "points.t0.at_y": (0.002, 0.008), "points.t1.at_y": (0.002, 0.008),
             "points.t2.at_y": (0.002, 0.008), "points.t3.at_y": (0.002, 0.008)}
TRUTH = {"elements.proximal.thickness": 9e-4, "elements.distal.thickness": 8e-4,
         "points.t0.at_y": 0.0045, "points.t1.at_y": 0.0045, "points.t2.at_y": 0.0045,
         "points.t3.at_y": 0.0045}
ALLOWABLE = 6e7


def sectioned_finger():
    """The paper's finger with both flexures given by their section (E = 2 GPa, 10 mm wide;
    the proximal one 0.84343 mm thick, the paper's EI = 1e-3 N m^2)."""
    return finger().with_elements(lambda e: Flexure.from_section(
        e.name, length=e.length, E=2.0e9, width=0.01,
        thickness=0.00084343 if e.name == "proximal" else 0.00085, n=e.n)
        if e.kind == "flexure" else e)


def problem(ncases):
    """``(chain, loads, factors, targets)`` of the K-case fit."""
    chain, loads = sectioned_finger(), finger_loads(False)
    factors = np.linspace(0.55, 1.0, ncases) if ncases > 1 else np.array([1.0])
    truth, tloads = with_design(chain, loads, TRUTH)
    curve = []
    for f in factors:
        res = solve_equilibrium(truth, tloads, load_factor=float(f))
        curve.append(res.points["pad"].angle_deg)
    targets = [Target.fit("points.pad.angle_deg", curve),
               Target.bound("flexures.proximal.max_stress", upper=ALLOWABLE),
               Target.bound("flexures.distal.max_stress", upper=ALLOWABLE)]
    return chain, loads, [float(f) for f in factors], targets


def solve(ncases):
    chain, loads, factors, targets = problem(ncases)
    return optimize_design(chain, loads, VARIABLES, targets, cases=factors)


def _check(res, ncases):
    fit = res.targets[-1]
    ok = res.converged and res.verified and fit.miss < math.degrees(1e-4)  # least squares
    if not ok:
        raise RuntimeError(f"{ncases} cases: converged {res.converged}, verified "
                           f"{res.verified}, fit miss {fit.miss:.3g}: {res.message}")
    return ok


def run(quick=False, out=None):
    study = Study("design", "Design: full-space NLP, time to converge and growth with cases")
    sizes = (1, 2, 5, 10) if quick else (1, 2, 5, 10, 20)
    repeats = 1 if quick else 5
    rows = []
    for k in sizes:
        clear_caches()
        t0 = time.perf_counter()
        first = solve(k)
        t_first = time.perf_counter() - t0
        total, times, res = repeat(lambda k=k: solve(k), repeats=repeats, warmup=0)
        _check(first, k)
        _check(res, k)
        pt = res.nlp_point
        args = {key: pt[key] for key in ("x0", "lbx", "ubx", "lbg", "ubg")}
        ipopt = repeat(lambda pt=pt, args=args, res=res: res.problem.solver(p=pt["p"], **args),
                       repeats=repeats, warmup=0)[0]
        nlp = res.problem.nlp
        rows.append({"cases": k, "unknowns": int(nlp["x"].numel()),
                     "constraints": int(nlp["g"].numel()), "iterations": res.iterations,
                     "build": max(t_first - total, 0.0), "total": total,
                     "total_min": min(times), "ipopt": ipopt})
    table = study.table(
        "Time to converge against the number of load cases (6 variables)",
        ["cases", "unknowns", "constraints", "IPOPT iterations", "build (first call - median)",
         "total (median)", "IPOPT alone (median)"],
        notes=[f"medians of {repeats} calls after the first (which builds the NLP into an "
               "empty cache); total = start equilibria + IPOPT + verification by re-solving "
               "each case from rest"])
    for r in rows:
        table.add(r["cases"], r["unknowns"], r["constraints"], r["iterations"],
                  fmt_time(r["build"]), fmt_time(r["total"]), fmt_time(r["ipopt"]))
    ks = [r["cases"] for r in rows]
    slope_total = loglog_slope(ks, [r["total"] for r in rows])
    slope_ipopt = loglog_slope(ks, [r["ipopt"] for r in rows])
    per_it = [r["ipopt"] / max(r["iterations"], 1) for r in rows]
    slope_it = loglog_slope(ks, per_it)
    fits = study.table("Fitted exponent b of time ~ cases^b",
                       ["time", "b"],
                       [["total", fmt_num(slope_total)], ["IPOPT", fmt_num(slope_ipopt)],
                        ["IPOPT per iteration", fmt_num(slope_it)]])
    fits.notes.append("b = 1: linear growth (the block-arrow KKT matrix); IPOPT's iteration "
                      "count varies with the cases, so its time per iteration is apart")
    study.data = {"rows": rows, "slope_total": slope_total, "slope_ipopt": slope_ipopt,
                  "slope_ipopt_per_iteration": slope_it, "target_seconds": TARGET}
    ten = next((r for r in rows if r["cases"] == 10), None)
    if ten:
        met = ten["total"] < TARGET
        study.data["target_met"] = met
        study.headlines.append(
            f"6 variables x 10 load cases: converged and verified in {fmt_time(ten['total'])} "
            f"(median; IPOPT {fmt_time(ten['ipopt'])}, {ten['iterations']} iterations; build "
            f"{fmt_time(ten['build'])} once); target < {TARGET:g} s "
            f"{'MET' if met else 'MISSED'} on this machine.")
    study.headlines.append(
        f"Growth with the load cases ({ks[0]} to {ks[-1]}): total ~ K^{fmt_num(slope_total)}, "
        f"IPOPT ~ K^{fmt_num(slope_ipopt)}, IPOPT per iteration ~ K^{fmt_num(slope_it)}.")
    path = plot_path(out, "design.png")
    if path:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(6.4, 4.5))
        ax.loglog(ks, [r["total"] for r in rows], "o-", label="total (median)")
        ax.loglog(ks, [r["ipopt"] for r in rows], "s-", label="IPOPT")
        ax.loglog(ks, [rows[0]["total"] * k for k in ks], "k:", label="linear")
        ax.set_xlabel("load cases")
        ax.set_ylabel("time [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        save_plot(study, fig, path)
    return study


def main(argv=None):
    study_main(run, argv, description=__doc__.splitlines()[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
