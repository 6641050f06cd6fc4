"""Spatial model speed: the verified solve against the planar one, batch sweeps, and the
continuum robot's backbone against a scipy shooting solve at equal accuracy.

* a spatial n = 4 cantilever (three fields of 4 terms, 12 coordinates) under an in-plane
  tip force, ``solve_equilibrium`` (Newton path, verified), against the planar SC-4
  cantilever under the same force: median time per solve and the ratio (target <= 5x);
* ``BatchSolver.sweep`` of the spatial cantilever (the CasADi virtual machine; the compiled
  kernel is not built here: its C, some 10^6 lines, takes gcc over ten minutes), equilibria
  per second (target >= 50,000);
* the shipped continuum robot (scenarios/continuum-robot.yaml: its three tendons run
  straight from disk to disk) solved by the model at n = 1/2/2 and 2/3/3 per disk stretch,
  against ``sc_casadi.reference.rod.solve_tendon_rod`` (scipy shooting, the same routes)
  with its tolerances loosened until its tip error is no larger than the model's; times and
  their ratio, both errors against a tight shooting solution.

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
    """The shipped continuum robot (its three tendons, disk to disk) solved by the model at
    n = 1/2/2 and 2/3/3 terms per disk stretch, against ``solve_tendon_rod`` routing the
    tendons the same way, its tolerances loosened until its error is no larger than the
    model's: both errors against a tight shooting solution (rtol 1e-13)."""
    import dataclasses
    from pathlib import Path

    from sc_casadi import solve_equilibrium
    from sc_casadi.reference.rod import RodTendon, solve_tendon_rod
    from sc_casadi.scenario import parse_scenario

    length, stiff = 0.2, (2.214e-3, 2.945e-3, 2.945e-3)
    tendons = (RodTendon(3.0, (0.005, 0.0)), RodTendon(1.5, (-0.0025, 0.004330127)))
    disks = [length * k / 8 for k in range(1, 9)]
    exact = solve_tendon_rod(length, stiff, tendons, disks=disks, rtol=1e-13, atol=1e-15)
    text = (Path(__file__).resolve().parents[1] / "scenarios" / "continuum-robot.yaml")
    sc = parse_scenario(text.read_text())
    rows = []
    for n in ((1, 2, 2), (2, 3, 3)):
        chain = sc.chain.with_elements(lambda e, n=n: dataclasses.replace(e, n=n))
        solve_equilibrium(chain, sc.loads)
        med, times, res = repeat(lambda c=chain: solve_equilibrium(c, sc.loads),
                                 repeats=repeats, warmup=1)
        err = float(np.linalg.norm(res.points["tip"].position - exact.tip)) / length
        rows.append({"method": f"spatial SC, n = {'/'.join(map(str, n))} per disk stretch "
                               "(verified)", "time": med, "error": err,
                     "ok": bool(res.converged and res.stable)})
    for row in rows:
        target = row["error"]
        for tol in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
            med, times, rod = repeat(
                lambda t=tol: solve_tendon_rod(length, stiff, tendons, disks=disks, rtol=t,
                                               atol=t * 1e-2, chord_tol=t, xtol=t, num=2),
                repeats=max(1, repeats // 3), warmup=0)
            err = float(np.linalg.norm(rod.tip - exact.tip)) / length
            if err <= target:
                break
        row["shooting"] = {"method": "scipy shooting (solve_ivp DOP853 rtol "
                                     f"{tol:g} + root)", "time": med, "error": err}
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
    r = study.table("Continuum robot, three tendons disk to disk: equal accuracy",
                    ["method", "median time", "tip error / L", "shooting / SC"])
    for row in robot:
        sh = row["shooting"]
        r.add(row["method"], fmt_time(row["time"]), f"{row['error']:.1e}", "")
        r.add(sh["method"], fmt_time(sh["time"]), f"{sh['error']:.1e}",
              f"{sh['time'] / row['time']:.1f}")
    r.notes.append("Errors against solve_tendon_rod at rtol 1e-13 (the reference routes "
                   "each tendon straight from disk to disk, as the file does). The shooting "
                   "solve's tolerances are loosened until its error is no larger than the "
                   "model's at that n; its error stays near 3e-8 L even at rtol 0.1 "
                   "(DOP853's few steps per 0.025 m stretch already resolve it), so at "
                   "n = 1/2/2 the shooting is the more accurate of the two.")
    study.headlines += [
        f"Spatial n = 4 cantilever, verified solve: {fmt_time(solve[1]['time'])} against the "
        f"planar SC-4's {fmt_time(solve[0]['time'])}, {ratio:.1f}x (target <= "
        f"{SOLVE_RATIO_TARGET:g}x {'MET' if ratio <= SOLVE_RATIO_TARGET else 'MISSED'}).",
        f"Spatial batch sweep ({batch['backend']}): {batch['eq_per_s']:,.0f} equilibria/s "
        f"(target >= {BATCH_TARGET:,}/s "
        f"{'MET' if batch['eq_per_s'] >= BATCH_TARGET else 'MISSED'}).",
        *(f"Continuum robot (three tendons) at equal accuracy ({row['error']:.1e} L "
          f"against {row['shooting']['error']:.1e} L): spatial SC {fmt_time(row['time'])}, "
          f"scipy shooting {fmt_time(row['shooting']['time'])}, ratio shooting / SC "
          f"{row['shooting']['time'] / row['time']:.1f}." for row in robot),
    ]
    return study


def main(argv=None):
    return study_main(run, argv, __doc__)


if __name__ == "__main__":
    main()
