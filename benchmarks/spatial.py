"""Spatial model speed: the verified solve against the planar one, batch sweeps, and the
continuum robot's backbone against a scipy shooting solve at equal accuracy.

* a spatial n = 4 cantilever (three fields of 4 terms, 12 coordinates) under an in-plane
  tip force, ``solve_equilibrium`` (Newton path, verified), against the planar SC-4
  cantilever under the same force: median time per solve and the ratio (target <= 5x);
* ``BatchSolver.sweep`` of the spatial cantilever (the CasADi virtual machine; the compiled
  kernel is not built here: its C, some 10^6 lines, takes gcc over ten minutes), equilibria
  per second (target >= 50,000);
* the continuum robot's backbone (scenarios/continuum-robot.yaml: L = 0.2, EI = 2.945e-3,
  GJ = 2.214e-3) under a 3-D tip payload: the spatial model at the n whose tip error against
  a tight shooting solution is about 1e-6 L, against ``sc_casadi.reference.rod.solve_rod``
  with its tolerance set to the same accuracy; times and their ratio. (The tendons' moment
  of the format equals a world-fixed one only while the body turns about its axis, so the
  shared problem is the payload alone.)

Run: ``python benchmarks/spatial.py [--quick] [--out DIR]``.
"""

import time

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import Study, fmt_time, repeat, study_main

SOLVE_RATIO_TARGET = 5.0
BATCH_TARGET = 50_000


def _solve_rows(repeats):
    from sc_casadi import (
        Force,
        SpatialChain,
        SpatialFlexure,
        SpatialForce,
        SpatialPoint,
        solve_equilibrium,
    )
    from sc_casadi.reference.studies import cantilever

    planar = cantilever(n=4)
    spatial = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4)],
                           points={"tip": SpatialPoint("beam")})
    rows = []
    for label, chain, loads in (
            ("planar SC-4 cantilever", planar, [Force("tip", (0.0, 1.0))]),
            ("spatial n = 4 cantilever (12 coordinates)", spatial,
             [SpatialForce("tip", (0.0, 1.0, 0.0))])):
        t0 = time.perf_counter()
        first = solve_equilibrium(chain, loads)
        build = time.perf_counter() - t0
        med, times, res = repeat(lambda c=chain, ld=loads: solve_equilibrium(c, ld),
                                 repeats=repeats, warmup=3)
        rows.append({"case": label, "time": med, "times": times, "build": build,
                     "ok": bool(res.converged and res.stable and first.converged),
                     "method": res.solver.method, "y": res.points["tip"].y})
    return rows


def _batch_row(cases):
    from sc_casadi import BatchSolver, SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint

    chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4)],
                         points={"tip": SpatialPoint("beam")})
    t0 = time.perf_counter()
    batch = BatchSolver(chain, [SpatialForce("tip", (0.0, 1.0, 0.5))], compile=False)
    build = time.perf_counter() - t0
    factors = np.linspace(0.0, 1.0, cases)
    t0 = time.perf_counter()
    res = batch.sweep(factors)
    dt = time.perf_counter() - t0
    return {"cases": cases, "time": dt, "eq_per_s": cases / dt, "build": build,
            "backend": batch.backend, "fallback": int(res.fallback.sum()),
            "ok": bool(res.converged.all() and res.stable.all())}


def _robot_rows(repeats):
    from sc_casadi import (
        SpatialChain,
        SpatialFlexure,
        SpatialForce,
        SpatialPoint,
        solve_equilibrium,
    )
    from sc_casadi.reference.rod import solve_rod

    length, stiff, force = 0.2, (2.214e-3, 2.945e-3, 2.945e-3), (-0.02, 0.03, 0.04)
    exact = solve_rod(length, stiff, force=force, rtol=1e-13, atol=1e-15)
    rows = []
    for n in (3, 4, 5, 6):
        chain = SpatialChain([SpatialFlexure("backbone", length, *stiff, n=n)],
                             points={"tip": SpatialPoint("backbone")})
        loads = [SpatialForce("tip", force)]
        solve_equilibrium(chain, loads)
        med, times, res = repeat(lambda c=chain, ld=loads: solve_equilibrium(c, ld),
                                 repeats=repeats, warmup=1)
        err = float(np.linalg.norm(res.points["tip"].position - exact.tip)) / length
        rows.append({"method": f"spatial SC, n = {n} per field", "time": med, "error": err})
        if err < 1e-6:
            break
    target = rows[-1]["error"]
    for tol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        med, times, rod = repeat(lambda t=tol: solve_rod(length, stiff, force=force, rtol=t,
                                                         atol=t * 1e-2), repeats=repeats,
                                 warmup=0)
        err = float(np.linalg.norm(rod.tip - exact.tip)) / length
        rows.append({"method": f"scipy shooting (solve_ivp DOP853 rtol {tol:g} + root)",
                     "time": med, "error": err})
        if err <= target:
            break
    return rows


def run(quick=False, out=None):
    study = Study("spatial", "Spatial model: verified solve, batch sweep, robot vs shooting")
    repeats = 5 if quick else 20
    solve = _solve_rows(repeats)
    batch = _batch_row(50 if quick else 200)
    robot = _robot_rows(3 if quick else 7)
    study.data = {"solve": solve, "batch": batch, "robot": robot}
    t = study.table("Verified solve (solve_equilibrium, Newton path)",
                    ["case", "median time", "first call (build)", "path", "converged"])
    for r in solve:
        t.add(r["case"], fmt_time(r["time"]), fmt_time(r["build"]), r["method"],
              "yes" if r["ok"] else "NO")
    ratio = solve[1]["time"] / solve[0]["time"]
    t.notes.append(f"ratio spatial / planar: {ratio:.1f}x (target <= {SOLVE_RATIO_TARGET:g}x). "
                   "The spatial tip is a product of 12 Magnus steps in SE(3): its exact "
                   "Hessian is some 200,000 SX instructions against the planar 2,300.")
    b = study.table("Spatial batch sweep (BatchSolver.sweep)",
                    ["cases", "backend", "time", "equilibria / s", "build", "fallback",
                     "converged"])
    b.add(batch["cases"], batch["backend"], fmt_time(batch["time"]),
          f"{batch['eq_per_s']:,.0f}", fmt_time(batch["build"]), batch["fallback"],
          "yes" if batch["ok"] else "NO")
    r = study.table("Continuum robot backbone under a 3-D payload: equal accuracy",
                    ["method", "median time", "tip error / L"])
    for row in robot:
        r.add(row["method"], fmt_time(row["time"]), f"{row['error']:.1e}")
    sc, sh = robot[[i for i, x in enumerate(robot) if x["method"].startswith("spatial")][-1]], \
        robot[-1]
    study.headlines += [
        f"Spatial n = 4 cantilever, verified solve: {fmt_time(solve[1]['time'])} against the "
        f"planar SC-4's {fmt_time(solve[0]['time'])}, {ratio:.1f}x (target <= "
        f"{SOLVE_RATIO_TARGET:g}x {'MET' if ratio <= SOLVE_RATIO_TARGET else 'MISSED'}).",
        f"Spatial batch sweep ({batch['backend']}): {batch['eq_per_s']:,.0f} equilibria/s "
        f"(target >= {BATCH_TARGET:,}/s "
        f"{'MET' if batch['eq_per_s'] >= BATCH_TARGET else 'MISSED'}).",
        f"Robot backbone at equal accuracy ({sc['error']:.1e} L against {sh['error']:.1e} L):"
        f" spatial SC {fmt_time(sc['time'])}, scipy shooting {fmt_time(sh['time'])}, "
        f"ratio shooting / SC {sh['time'] / sc['time']:.1f}.",
    ]
    return study


def main(argv=None):
    return study_main(run, argv, __doc__)


if __name__ == "__main__":
    main()
