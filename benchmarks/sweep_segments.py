"""A long batch sweep in segments on every core, against the same sweep in order.

``BatchSolver.sweep`` from ``solve.batch.SEGMENT_MIN_CASES`` cases (by backend) runs as
``solve.batch.SEGMENTS`` segments (``HEAVY_SEGMENTS`` for a heavy structure, the spatial
one: compiled, ``solve.lanes.LANES`` of them a call with SIMD lanes where that library
builds) in ``min(segments, cores)`` threads, each later segment
started from rest by the cold kernel and kept where its first answer continues the segment
before (``CONTINUITY_TOL``); the sweep in order is the same solver with
``SEGMENT_MIN_CASES`` empty. Measured in one run, the two taking turns sweep by
sweep (medians of the repeats; the first sweep of each, which builds and loads or compiles
the kernels, timed apart), for

* the compiled spatial n = 4 cantilever (``reference.studies.spatial_cantilever``, the tip
  force (0, 1, 0.5) of ``benchmarks/spatial.py``'s sweep block, load factors 0 to 1) at
  2,048 and 8,192 cases;
* the compiled planar SC-3 sweep of ``benchmarks/throughput.py`` (tip force (0, 1), load
  factors 0 to 5) at 10,000 cases;
* both in CasADi's virtual machine (``compile=False``);
* shorter sweeps, compiled and in the virtual machine, for ``SEGMENT_MIN_CASES``;

each row with the process's CPU time over its wall time (how many cores it used), the
largest difference of the two sweeps' answers, and whether every segment was kept.

Run: ``python benchmarks/sweep_segments.py [--quick] [--out DIR]`` (the user's kernel cache:
the spatial libraries are compiled once, some minutes of gcc each where it lacks them).
"""

import contextlib
import os
import statistics
import time

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import Study, fmt_time, study_main, sweeps_in_order


def _sweeps(batch, factors, sequential):
    with sweeps_in_order() if sequential else contextlib.nullcontext():
        start, cpu = time.perf_counter(), os.times()
        res = batch.sweep(factors)
        end, cpu_end = time.perf_counter(), os.times()
    used = (cpu_end.user - cpu.user) + (cpu_end.system - cpu.system)
    return end - start, used, res


def _row(label, chain, loads, factors, repeats, compile=True):
    """Sequential and segmented sweeps of ``factors``, taking turns."""
    from sc_casadi import BatchSolver

    batch = BatchSolver(chain, loads, compile=compile)
    out = {"case": label, "cases": factors.size, "backend": batch.backend}
    for name, sequential in (("sequential", True), ("segmented", False)):
        first, _, res = _sweeps(batch, factors, sequential)
        out[name] = {"first": first, "times": [], "cpu": [], "q": res.q,
                     "segments": res.segments}
    for _ in range(repeats):
        for name, sequential in (("sequential", True), ("segmented", False)):
            dt, used, res = _sweeps(batch, factors, sequential)
            row = out[name]
            row["times"].append(dt)
            row["cpu"].append(used)
            row["ok"] = bool(res.converged.all() and res.stable.all())
            row["fallback"] = int(res.fallback.sum())
            row["steps"] = float(np.mean(res.steps))
    out["difference"] = float(np.abs(out["sequential"].pop("q")
                                     - out["segmented"].pop("q")).max())
    for name in ("sequential", "segmented"):
        row = out[name]
        row["time"] = statistics.median(row["times"])
        row["cpu_per_wall"] = sum(row["cpu"]) / sum(row["times"])
        row["eq_per_s"] = factors.size / row["time"]
    out["speedup"] = out["sequential"]["time"] / out["segmented"]["time"]
    out["kept"] = [bool(k) for _, k in out["segmented"]["segments"]]
    print(f"  {label}, {factors.size} cases ({batch.backend}): "
          f"{fmt_time(out['sequential']['time'])} -> {fmt_time(out['segmented']['time'])}, "
          f"x{out['speedup']:.2f}, max |dq| {out['difference']:.1e}", flush=True)
    return out


def run(quick=False, out=None):
    from sc_casadi import Force, SpatialForce
    from sc_casadi.reference.studies import cantilever, spatial_cantilever
    from sc_casadi.solve import batch as module

    study = Study("sweep_segments", "A long sweep in segments on every core, against the "
                  "sweep in order")
    repeats = 3 if quick else 7
    spatial = (spatial_cantilever(), [SpatialForce("tip", (0.0, 1.0, 0.5))])
    planar = (cantilever(n=3), [Force("tip", (0.0, 1.0))])
    rows = []
    print("sweep_segments: compiled", flush=True)
    for cases in ((2048,) if quick else (2048, 8192)):
        rows.append(_row("spatial n = 4 cantilever", *spatial, np.linspace(0.0, 1.0, cases),
                         repeats))
    rows.append(_row("planar SC-3 cantilever", *planar,
                     np.linspace(0.0, 5.0, 2048 if quick else 10_000), repeats))
    print("sweep_segments: virtual machine", flush=True)
    vm = [_row("spatial n = 4 cantilever", *spatial, np.linspace(0.0, 1.0, 512),
               max(2, repeats // 2), compile=False),
          _row("planar SC-3 cantilever", *planar, np.linspace(0.0, 5.0, 10_000),
               max(2, repeats // 2), compile=False)]
    print("sweep_segments: short sweeps", flush=True)
    saved = module.SEGMENT_MIN_CASES
    module.SEGMENT_MIN_CASES = {"compiled": 16, "vm": 16}
    try:
        short = [_row(label, *model, np.linspace(0.0, top, cases), repeats)
                 for label, model, top in (("spatial n = 4 cantilever", spatial, 1.0),
                                           ("planar SC-3 cantilever", planar, 5.0))
                 for cases in (16, 32, 64, 128, 256, 512, 1024)]
        short += [_row(label, *model, np.linspace(0.0, top, cases), max(2, repeats // 2),
                       compile=False)
                  for label, model, top in (("spatial n = 4 cantilever", spatial, 1.0),
                                            ("planar SC-3 cantilever", planar, 5.0))
                  for cases in (16, 64, 256, 512, 1024)]
    finally:
        module.SEGMENT_MIN_CASES = saved
    study.data = {"rows": rows, "vm": vm, "short": short, "segments": module.SEGMENTS,
                  "heavy_segments": module.HEAVY_SEGMENTS, "simd_lanes": module.SIMD_LANES,
                  "segment_chunk": module.SEGMENT_CHUNK,
                  "segment_min_cases": module.SEGMENT_MIN_CASES,
                  "continuity_tol": module.CONTINUITY_TOL,
                  "load_average_end": os.getloadavg()}
    headers = ["model", "backend", "cases", "in order (median)", "segments (median)",
               "speedup", "equilibria / s (segments)", "CPU / wall (in order, segments)",
               "max |q_segments - q_in_order|", "segments kept", "fallback", "steps a case"]
    for title, group in (("Long sweeps, compiled", rows),
                         ("In CasADi's virtual machine", vm),
                         ("Short sweeps (segmented from 16 cases for this table)", short)):
        t = study.table(title, headers)
        for r in group:
            a, b = r["sequential"], r["segmented"]
            t.add(r["case"], r["backend"], f"{r['cases']:,}", fmt_time(a["time"]),
                  fmt_time(b["time"]), f"{r['speedup']:.2f}x", f"{b['eq_per_s']:,.0f}",
                  f"{a['cpu_per_wall']:.2f}, {b['cpu_per_wall']:.2f}",
                  f"{r['difference']:.1e}", f"{sum(r['kept'])} of {len(r['kept'])}",
                  f"{a['fallback']}, {b['fallback']}", f"{a['steps']:.2f}, {b['steps']:.2f}")
    study.tables[0].notes += [
        f"{module.SEGMENTS} segments, {module.HEAVY_SEGMENTS} for a heavy structure (fixed: "
        "the answers do not depend on the cores; compiled, a heavy structure's LANES at a "
        "time with SIMD lanes where they build) in "
        f"min(segments, cores) threads, {os.cpu_count()} cores here; each "
        f"compiled call covers {module.SEGMENT_CHUNK} cases of every segment. The two "
        "take turns sweep by sweep; medians of the repeats, the first sweep of each apart.",
        "CPU / wall: the process's CPU time over the wall time of the timed sweeps (2 on "
        "two free cores); the machine is shared, its load average at the end "
        f"{[round(x, 2) for x in os.getloadavg()]}.",
    ]
    for r in rows:
        study.headlines.append(
            f"{r['case']}, {r['cases']:,}-case compiled sweep: "
            f"{r['sequential']['eq_per_s']:,.0f} equilibria/s in order, "
            f"{r['segmented']['eq_per_s']:,.0f} in {len(r['kept'])} segments "
            f"({r['speedup']:.2f}x), answers within {r['difference']:.0e}.")
    return study


if __name__ == "__main__":
    study_main(run, description=__doc__)
