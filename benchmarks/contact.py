"""Contact along a flexure: the split solve against the plain one (IPOPT with dense stations).

The case: the strip on a circular mandrel (``scenarios/strip-over-mandrel.yaml``,
nondimensional: L = 1, EI = 1, R = 0.8, n = 6), clamped tangent to it, pushed down at its tip.
``reference/mandrel.py`` gives the exact answer (arc to s*, a free elastica beyond).

1. One verified solve at F = 3 EI/L^2 (on the mandrel over 42 % of the length), loaded from
   rest: ``solve_contact`` (the split method: the plain stations first, then the strip
   split at the contact boundaries, the boundaries solved for, a dense gap check) against
   the plain method alone (32 stations as IPOPT inequalities). Medians of repeats after a
   warm-up (the compiled problems built and cached); the errors against the exact solution.
2. A closing grasp: 100 steps of the load factor from 0.01 to 1 of F = 30 EI/L^2, each from
   the last (``sweep_contact``), against the plain stations swept the same way
   (``sweep_equilibrium`` of the stations' mechanism, IPOPT warm-started), one run each; the
   errors at the last step.

3. Where the seconds of one contact solve go: the mandrel solve with every cache emptied
   (``clear_caches``: each layout structure's model, problem and IPOPT solver built on its
   first solve) against the warm solve, and the warm solve with the truncation estimate
   (``truncation=True``: the answer again with n + 2 terms, its region ends solved anew).

Run: ``python benchmarks/contact.py [--quick] [--out DIR]``.
"""

import math

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import Study, fmt_num, fmt_time, repeat, study_main, timed

from sc_casadi import Chain, Flexure, Force, Point, sweep_equilibrium
from sc_casadi.cache import clear_caches
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact, expand
from sc_casadi.reference.mandrel import solve_mandrel
from sc_casadi.solve.contact import plain_layout, solve_contact, sweep_contact

R = 0.8
BEAM = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
CONTACTS = {"mandrel": StripContact("beam", Circle((0.0, -R), R))}


def _errors(res, ref):
    tip = res.points["tip"]
    regions = [r for r in res.contacts["mandrel"]["regions"] if r["to_s"] > r["from_s"]]
    touching = [f["s"] for f in res.contacts["mandrel"]["forces"]]
    s_star = regions[0]["to_s"] if regions else max(touching, default=0.0)
    return (math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]), abs(s_star - ref.s_star),
            math.hypot(*(np.subtract(res.contacts["mandrel"]["force"], ref.resultant))))


def run(quick=False, out=None):
    study = Study("contact", "Contact along a flexure: split solve against dense stations")
    force = 3.0
    ref = solve_mandrel(force, 1.0, 1.0, R)
    loads = [Force("tip", (0.0, -force))]
    t = study.table("One verified solve from rest, F = 3 EI/L^2 (s* = 0.4227 L)",
                    ["method", "time (median)", "tip error / L", "s* error / L",
                     "resultant error / F", "dips between checks / L"])
    repeats = 1 if quick else 5
    for method in ("split", "plain"):
        med, _, res = repeat(lambda m=method: solve_contact(BEAM, loads, CONTACTS, method=m),
                             repeats=repeats)
        tip, s_err, f_err = _errors(res, ref)
        t.add(method, fmt_time(med), fmt_num(tip), fmt_num(s_err), fmt_num(f_err / force),
              fmt_num(res.penetration))
        study.data[f"solve_{method}"] = {"time": med, "tip_error": tip, "s_star_error": s_err,
                                         "resultant_error": f_err / force,
                                         "penetration": res.penetration,
                                         "converged": res.converged}
    split, plain = study.data["solve_split"], study.data["solve_plain"]
    study.headlines.append(
        f"one mandrel solve: split {fmt_time(split['time'])} (tip to "
        f"{fmt_num(split['tip_error'])} L, s* to {fmt_num(split['s_star_error'])} L), plain "
        f"dense stations {fmt_time(plain['time'])} (tip {fmt_num(plain['tip_error'])} L, s* "
        f"{fmt_num(plain['s_star_error'])} L, dipping {fmt_num(plain['penetration'])} L "
        "between its stations)")

    steps = 10 if quick else 100
    big = 30.0
    factors = np.linspace(0.01, 1.0, steps)
    ref = solve_mandrel(big, 1.0, 1.0, R)
    sweep_loads = [Force("tip", (0.0, -big))]
    solve_contact(BEAM, sweep_loads, CONTACTS)  # compiled and cached, as for the solves
    t_split, cases = timed(sweep_contact, BEAM, sweep_loads, CONTACTS, factors)
    tip, s_err, f_err = _errors(cases[-1], ref)
    ok = sum(c.converged for c in cases)
    mech = expand(BEAM, CONTACTS, {"mandrel": plain_layout(CONTACTS["mandrel"], 1.0)})
    t_plain, sweep = timed(sweep_equilibrium, mech, sweep_loads, factors)
    last = sweep.cases[-1]
    plain_tip = math.hypot(last.points["tip"].x - ref.tip[0], last.points["tip"].y - ref.tip[1])
    ok_plain = sum(c.converged for c in sweep.cases)
    g = study.table(f"A closing grasp: {steps} steps to F = 30 EI/L^2 (s* = 0.8952 L), one run",
                    ["method", "total", "per step", "verified steps", "tip error / L (last)"])
    g.add("split (sweep_contact)", fmt_time(t_split), fmt_time(t_split / steps),
          f"{ok}/{steps}", fmt_num(tip))
    g.add("plain stations (IPOPT)", fmt_time(t_plain), fmt_time(t_plain / steps),
          f"{ok_plain}/{steps}", fmt_num(plain_tip))
    study.data["sweep"] = {"steps": steps, "split_time": t_split, "plain_time": t_plain,
                           "split_verified": ok, "plain_verified": ok_plain,
                           "split_tip_error": tip, "split_s_star_error": s_err,
                           "plain_tip_error": plain_tip}
    study.headlines.append(
        f"{steps}-step closing grasp: split {fmt_time(t_split)} ({ok}/{steps} verified, tip "
        f"to {fmt_num(tip)} L at the last), plain stations {fmt_time(t_plain)} "
        f"({ok_plain}/{steps} verified, tip {fmt_num(plain_tip)} L): ratio "
        f"{t_split / t_plain:.2g}")
    _phases(study, quick)
    return study


def _phases(study, quick):
    loads = [Force("tip", (0.0, -3.0))]
    clear_caches()
    cold, _ = timed(solve_contact, BEAM, loads, CONTACTS)
    repeats = 1 if quick else 5
    warm, _, _ = repeat(lambda: solve_contact(BEAM, loads, CONTACTS), repeats=repeats)
    trunc, _, _ = repeat(lambda: solve_contact(BEAM, loads, CONTACTS, truncation=True),
                         repeats=repeats)
    t = study.table("Where one mandrel solve's seconds go (F = 3 EI/L^2)",
                    ["solve", "time", "share of the cold solve"])
    t.add("cold (every cache emptied: builds per layout structure)", fmt_time(cold), "1")
    t.add("warm (the structures built)", fmt_time(warm), f"{warm / cold:.2g}")
    t.add("warm, with the truncation estimate", fmt_time(trunc), f"{trunc / cold:.2g}")
    study.data["phases"] = {"cold": cold, "warm": warm, "warm_truncation": trunc}
    study.headlines.append(
        f"one mandrel solve cold {fmt_time(cold)} (building each layout structure's model "
        f"and IPOPT solver: {1 - warm / cold:.0%} of it), warm {fmt_time(warm)}, warm with "
        f"the truncation estimate {fmt_time(trunc)}")


if __name__ == "__main__":
    study_main(run, description=__doc__.splitlines()[0])
