"""Sweep throughput: equilibria per second of force-deflection sweeps.

* one SC-3 flexure (unit cantilever, tip force (0, 1) scaled by load factors 0..5): a
  10,000-case ``BatchSolver.sweep`` (compiled C kernel), the same through the CasADi
  virtual machine (``compile=False``), 10,000 independent cold starts
  (``BatchSolver.solve``), and, on fewer cases, the IPOPT path ``sweep_equilibrium``;
* the two-link tendon finger of the paper (``sc_casadi.validation.paper.finger``):
  ``BatchSolver.sweep`` over the tendon-plus-pad load, and ``sweep_equilibrium`` on fewer cases;
* the scenario runner (``sc-casadi run``): scenarios/force-deflection-sweep.yaml at 10,000
  load factors (its sweep on the batch path: analysis time of ``run_scenario``, and the whole
  ``sc-casadi run --no-plots`` in a subprocess, start-up included), and the finger's design
  grid scenarios/finger-design-grid.yaml at 40 x 25 = 1,000 variants (thickness x tension,
  one batch: ``run_scenario`` and the whole command).

Every batch answer is checked: the fallback count (cases the Newton kernel did not pass and
IPOPT re-solved), all converged and stable, and the largest difference to the IPOPT answers
at the cases both computed. Times are medians of >= 3 repeats after a warm-up; build times
(code generation + C compilation into an empty cache, then from the cache) are apart.

Run: ``python benchmarks/throughput.py [--quick] [--out DIR]``.
"""

import os
import subprocess
import sys
import tempfile
import time

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import (
    Study,
    fmt_num,
    fmt_time,
    plot_path,
    pyplot,
    repeat,
    save_plot,
    study_main,
    timed,
)

TARGET = 100_000  # equilibria per second, SC-3 sweep
RUNNER_TARGET = 50_000  # equilibria per second of a scenario sweep's analysis time
COMMAND_TARGET = 3.0  # s, the whole sc-casadi run --no-plots of the 10,000-case sweep
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _scenario_file(folder, name, edit):
    """A shipped scenario with ``edit`` applied to its text, written into ``folder``."""
    with open(os.path.join(ROOT, "scenarios", name)) as f:
        text = edit(f.read())
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def _command(path, out):
    """The whole ``sc-casadi run --no-plots`` of ``path`` in a fresh interpreter (s)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([ROOT] + [p for p in [env.get("PYTHONPATH")] if p])
    cmd = [sys.executable, "-m", "sc_casadi", "run", path, "--out", out, "--no-plots", "-q"]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {done.stderr[-2000:]}")
    return elapsed


def _runner_rows(quick, repeats, folder):
    """The scenario runner: a long sweep and a design grid, in-process and as a command."""
    from sc_casadi.scenario import load_scenario, run_scenario

    cases = 2000 if quick else 10_000
    nt, nf = (8, 5) if quick else (40, 25)
    sweep = _scenario_file(folder, "force-deflection-sweep.yaml", lambda t: t.replace(
        "num: 40}", f"num: {cases}}}"))
    thick = ", ".join(f"{x:.6g}" for x in np.linspace(0.0006, 0.0011, nt))
    tension = ", ".join(f"{x:.6g}" for x in np.linspace(2.0, 10.0, nf))
    grid = _scenario_file(folder, "finger-design-grid.yaml", lambda t: t.replace(
        "[0.0006, 0.00075, 0.0009, 0.0011]", f"[{thick}]").replace(
        "[2.0, 4.0, 6.0, 8.0, 10.0]", f"[{tension}]"))
    rows = []
    for label, path, n, unit in (("10,000-case sweep" if not quick else f"{cases}-case sweep",
                                  sweep, cases, "equilibria"),
                                 (f"{nt} x {nf} design grid", grid, nt * nf, "variants")):
        sc = load_scenario(path)
        t_first, first = timed(run_scenario, sc)  # compiles the kernels into the cache
        med, times, res = repeat(lambda sc=sc: run_scenario(sc), repeats=repeats)
        results = res.results
        if results.get("grid"):
            method = results["grid"]["method"]
        else:
            method = results["analyses"][0]["solve_path"]
        out = os.path.join(folder, "out-" + os.path.basename(path))
        cmd = sorted(_command(path, out) for _ in range(repeats))
        rows.append({"case": label, "cases": n, "unit": unit, "first_run": t_first,
                     "time": med, "times": times, "per_s": n / med,
                     "command": cmd[len(cmd) // 2], "commands": cmd,
                     "method": method["method"], "fallback": len(method["fallback"]),
                     "ok": bool(results["converged"])})
    return rows


def _batch_rows(label, chain, loads, factors, ipopt_every, repeats, vm_cases=None,
                cold=True):
    from sc_casadi import BatchSolver, sweep_equilibrium
    from sc_casadi.model.loads import load_values

    rows = []
    n = factors.size
    t_build, batch = timed(BatchSolver, chain, loads)
    t_cached, _ = timed(BatchSolver, chain, loads)

    # IPOPT reference path on every ipopt_every-th case (a sweep of its own).
    sub = factors[::ipopt_every]
    med_i, times_i, ref = repeat(lambda: sweep_equilibrium(chain, loads, sub),
                                 repeats=3, warmup=0)
    q_ref = np.array([c.q_vector for c in ref.cases])

    def check(res, idx=slice(None, None, ipopt_every)):
        return float(np.max(np.abs(res.q[idx] - q_ref)))

    med, times, res = repeat(lambda: batch.sweep(factors), repeats=repeats)
    t_points, _ = timed(res.points, next(iter(chain.points)))
    rows.append({
        "case": label, "method": f"BatchSolver.sweep ({batch.backend})", "cases": n,
        "time": med, "times": times, "eq_per_s": n / med, "build": t_build,
        "cached_build": t_cached, "fallback": int(res.fallback.sum()),
        "ok": bool(res.converged.all() and res.stable.all()), "max_dq": check(res),
        "points_time": t_points, "ipopt_every": ipopt_every,
    })
    point = next(iter(chain.points)) if label.startswith("SC") else "pad"
    medp, timesp, _ = repeat(lambda: batch.sweep(factors).points(point), repeats=repeats)
    rows.append({
        "case": label, "method": f"BatchSolver.sweep + .points('{point}') read-out "
        f"({batch.backend})", "cases": n, "time": medp, "times": timesp,
        "eq_per_s": n / medp, "build": t_build, "cached_build": t_cached,
        "fallback": rows[0]["fallback"], "ok": rows[0]["ok"], "max_dq": rows[0]["max_dq"],
    })
    if cold:
        values = factors[:, None] * load_values(loads)[None, :]
        medc, timesc, resc = repeat(lambda: batch.solve(values), repeats=repeats)
        rows.append({
            "case": label, "method": f"BatchSolver.solve, independent cold starts "
            f"({batch.backend})", "cases": n, "time": medc, "times": timesc,
            "eq_per_s": n / medc, "build": t_build, "cached_build": t_cached,
            "fallback": int(resc.fallback.sum()),
            "ok": bool(resc.converged.all() and resc.stable.all()), "max_dq": check(resc),
        })
    if vm_cases:
        fv = factors if vm_cases >= n else np.linspace(factors[0], factors[-1], vm_cases)
        t_vm, vm = timed(BatchSolver, chain, loads, compile=False)
        medv, timesv, resv = repeat(lambda: vm.sweep(fv), repeats=3)
        rows.append({
            "case": label, "method": f"BatchSolver.sweep ({vm.backend}, compile=False)",
            "cases": fv.size, "time": medv, "times": timesv, "eq_per_s": fv.size / medv,
            "build": t_vm, "cached_build": None, "fallback": int(resv.fallback.sum()),
            "ok": bool(resv.converged.all() and resv.stable.all()),
            "max_dq": check(resv) if fv.size == n else float(np.max(np.abs(
                resv.q[-1] - res.q[-1]))),
        })
    rows.append({
        "case": label, "method": "sweep_equilibrium (IPOPT)", "cases": sub.size,
        "time": med_i, "times": times_i, "eq_per_s": sub.size / med_i, "build": None,
        "cached_build": None, "fallback": 0, "ok": bool(ref.converged), "max_dq": 0.0,
    })
    return rows


def run(quick=False, out=None):
    from sc_casadi import Force
    from sc_casadi.reference.studies import cantilever
    from sc_casadi.validation.paper import finger, finger_loads

    study = Study("throughput", "Sweep throughput: equilibria per second")
    cases = 2048 if quick else 10_000
    repeats = 3 if quick else 5
    own_cache = tempfile.mkdtemp(prefix="sc_casadi_bench_")
    old_cache = os.environ.get("SC_CASADI_CACHE")
    os.environ["SC_CASADI_CACHE"] = own_cache
    try:
        print("throughput: SC-3 flexure", flush=True)
        sc_rows = _batch_rows("SC-3 flexure", cantilever(n=3), [Force("tip", (0.0, 1.0))],
                              np.linspace(0.0, 5.0, cases), 100 if quick else 50, repeats,
                              vm_cases=cases)
        print("throughput: finger", flush=True)
        fg_rows = _batch_rows("two-link finger", finger(), finger_loads(True),
                              np.linspace(0.0, 1.0, cases), 200 if quick else 100, repeats,
                              vm_cases=None, cold=False)
        print("throughput: the scenario runner", flush=True)
        runner_rows = _runner_rows(quick, repeats, own_cache)
    finally:
        if old_cache is None:
            os.environ.pop("SC_CASADI_CACHE", None)
        else:
            os.environ["SC_CASADI_CACHE"] = old_cache
    rows = sc_rows + fg_rows
    study.data = {"rows": rows, "target_eq_per_s": TARGET, "runner": runner_rows,
                  "runner_target_eq_per_s": RUNNER_TARGET,
                  "command_target_s": COMMAND_TARGET}

    t = study.table(
        "Equilibria per second",
        ["mechanism", "method", "cases", "time per call (median)", "equilibria / s",
         "x IPOPT", "build (cold / cached)", "fallback", "all converged & stable",
         "max |q - q_IPOPT|"])
    for group in (sc_rows, fg_rows):
        ipopt = group[-1]["eq_per_s"]
        for r in group:
            build = "-" if r["build"] is None else fmt_time(r["build"])
            if r.get("cached_build") is not None:
                build += f" / {fmt_time(r['cached_build'])}"
            t.add(r["case"], r["method"], r["cases"], fmt_time(r["time"]),
                  f"{r['eq_per_s']:,.0f}", fmt_num(r["eq_per_s"] / ipopt), build,
                  r["fallback"], "yes" if r["ok"] else "NO", f"{r['max_dq']:.1e}")
    t.notes += [
        "SC-3 flexure: unit cantilever (L = 1, EI = 1), tip force (0, 1) x load factors "
        f"linspace(0, 5, {cases}); finger: finger(), finger_loads() x linspace(0, 1, {cases}).",
        f"sweep_equilibrium runs on every {sc_rows[0]['ipopt_every']}th (SC-3) / "
        f"{fg_rows[0]['ipopt_every']}th (finger) case of the same factors (its own sweep, "
        "adaptive load steps between cases); max |q - q_IPOPT| compares the batch answers "
        "with it at those cases (VM row: its last case against the compiled sweep's).",
        "A sweep warm-starts each case from the previous one (3 Newton steps); a cold start "
        "takes 8 load increments x 4 Newton steps from rest.",
        "The '+ .points' rows time the sweep and the read-out of one point for every case "
        "(BatchResult.points evaluates the chain's kinematics over all cases).",
    ]
    rt = study.table(
        "The scenario runner (sc-casadi run)",
        ["scenario", "cases", "path", "fallback", "run_scenario (median)", "per second",
         "whole command --no-plots (median)", "first run (compiles)", "all converged"])
    for r in runner_rows:
        rt.add(r["case"], r["cases"], r["method"], r["fallback"], fmt_time(r["time"]),
               f"{r['per_s']:,.0f} {r['unit']}/s", fmt_time(r["command"]),
               fmt_time(r["first_run"]), "yes" if r["ok"] else "NO")
    rt.notes += [
        "Sweep: scenarios/force-deflection-sweep.yaml with num = the cases (results.json "
        "entries, stress and n against n + 2 accuracy estimates of every case included); "
        "grid: scenarios/finger-design-grid.yaml with linspace(0.0006, 0.0011) x "
        "linspace(2, 10) (equilibrium, estimate and stiffness of every variant).",
        "run_scenario: in-process after a first run that compiled the kernels; the whole "
        "command: a fresh interpreter (start-up, imports, loading the compiled kernels from "
        "the disk cache, writing results.json).",
    ]
    sweep_row = runner_rows[0]
    met_rate = sweep_row["per_s"] >= RUNNER_TARGET and sweep_row["ok"]
    met_command = sweep_row["command"] < COMMAND_TARGET and sweep_row["ok"]
    study.data["runner_target_met"] = met_rate and met_command
    study.headlines.append(
        f"Scenario sweep ({sweep_row['case']}, sc-casadi run): {sweep_row['per_s']:,.0f} "
        f"equilibria/s of analysis time (target >= {RUNNER_TARGET:,}/s "
        f"{'MET' if met_rate else 'MISSED'}), the whole command {sweep_row['command']:.2f} s "
        f"(target < {COMMAND_TARGET:g} s {'MET' if met_command else 'MISSED'}; path "
        f"{sweep_row['method']}, fallback {sweep_row['fallback']}).")
    grid_row = runner_rows[1]
    study.headlines.append(
        f"Design grid ({grid_row['case']} of the finger, path {grid_row['method']}): "
        f"run_scenario {grid_row['time']:.2f} s, the whole command {grid_row['command']:.2f} s.")
    sc = sc_rows[0]
    met = sc["eq_per_s"] >= TARGET and sc["fallback"] == 0 and sc["ok"]
    study.data["target_met"] = met
    study.headlines.append(
        f"SC-3 sweep (BatchSolver, {sc['method'].split('(')[1].rstrip(')')}): "
        f"{sc['eq_per_s']:,.0f} equilibria/s over {sc['cases']} cases, fallback "
        f"{sc['fallback']}; target >= {TARGET:,}/s {'MET' if met else 'MISSED'} on this "
        f"machine; {sc['eq_per_s'] / sc_rows[-1]['eq_per_s']:,.0f}x the IPOPT sweep.")
    study.headlines.append(
        f"SC-3 sweep including the tip read-out (BatchResult.points): "
        f"{sc_rows[1]['eq_per_s']:,.0f} equilibria/s "
        f"({'still above' if sc_rows[1]['eq_per_s'] >= TARGET else 'below'} the target).")
    fg = fg_rows[0]
    study.headlines.append(
        f"Finger sweep (BatchSolver): {fg['eq_per_s']:,.0f} equilibria/s, fallback "
        f"{fg['fallback']}; {fg['eq_per_s'] / fg_rows[-1]['eq_per_s']:,.0f}x the IPOPT sweep.")

    path = plot_path(out, "throughput.png")
    if path:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(8, 4.5))
        labels = [f"{r['case']}\n{r['method'].replace(', independent', chr(10) + 'indep.')}"
                  for r in rows]
        ax.barh(range(len(rows)), [r["eq_per_s"] for r in rows], color="tab:blue")
        ax.axvline(TARGET, color="tab:red", ls="--", label=f"target {TARGET:,}/s (SC-3)")
        ax.set_yticks(range(len(rows)), labels, fontsize=7)
        ax.set_xscale("log")
        ax.invert_yaxis()
        ax.set_xlabel("equilibria per second (median)")
        ax.legend(fontsize=8)
        ax.grid(True, axis="x", which="both", alpha=0.3)
        save_plot(study, fig, path)
    return study


def main(argv=None):
    study_main(run, argv, description=__doc__.splitlines()[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
