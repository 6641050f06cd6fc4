"""Scaling with chain length: N SC-3 flexures in series (total length 1, EI 1, tip force (0, 2)).

For N = 10, 30, 100, 300, 1000 it reports, apart,

* build time: the chain's symbolic model plus the problem construction
  (``SparseEquilibriumProblem.of`` / ``EquilibriumProblem.of`` after clearing their caches,
  i.e. graphs, derivatives and the IPOPT instance), and the extra cost of the first solve;
* solve time: the median of repeated ``solve_equilibrium`` calls on the built problem
  (default adaptive load stepping from rest, verification included);

for ``formulation="sparse"`` at every N and ``"nested"`` up to N = 100 (dense Hessian), with
log-log least-squares exponents over N >= 30. It also times ``buckling_loads`` under an axial
tip force (-1, 0) for the same chains, each N in a fresh subprocess (first call, which builds
the problem, and a repeated call); a size whose first call takes more than 60 s is stopped
and larger sizes are skipped.

Run: ``python benchmarks/scaling.py [--quick] [--out DIR]``.
"""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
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
    timed,
)

TIP_FORCE = (0.0, 2.0)
BUCKLING_FORCE = (-1.0, 0.0)
BUCKLING_LIMIT = 60.0  # seconds for one size's first buckling_loads call
NESTED_MAX = 100
EXPONENT_TARGET = 1.2


def chain_of(N, n=3):
    from sc_casadi import Chain, Flexure, Point

    els = [Flexure(f"f{i}", length=1.0 / N, EI=1.0, n=n) for i in range(N)]
    return Chain(els, points={"tip": Point(f"f{N - 1}", (0.0, 0.0))})


def clear_caches():
    import sc_casadi

    sc_casadi.clear_caches()


def measure(N, formulation, repeats, ref):
    from sc_casadi import EquilibriumProblem, Force, solve_equilibrium
    from sc_casadi.solve.sparse import SparseEquilibriumProblem

    chain = chain_of(N)
    loads = [Force("tip", TIP_FORCE)]
    cls = SparseEquilibriumProblem if formulation == "sparse" else EquilibriumProblem
    clear_caches()
    t_model, _ = timed(chain.model)
    t_problem, _ = timed(cls.of, chain, loads)

    def solve():
        return solve_equilibrium(chain, loads, formulation=formulation)

    t_first, _ = timed(solve)
    med, times, res = repeat(solve, repeats=repeats, warmup=0)
    tip = res.points["tip"]
    return {
        "N": N, "formulation": formulation, "nq": chain.nq, "model": t_model,
        "problem": t_problem, "build": t_model + t_problem,
        "first_solve_extra": max(0.0, t_first - med), "solve": med, "times": times,
        "converged": bool(res.converged), "stable": bool(res.stable),
        "load_steps": res.solver.load_steps, "iterations": res.solver.iterations,
        "tip": (tip.x, tip.y), "tip_error": math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y),
    }


# -- buckling, one size per subprocess ----------------------------------------------------
def buckling_worker(N):
    """Subprocess body: JSON with the first and repeated buckling_loads times."""
    import signal

    try:
        from sc_casadi.analysis.buckling import buckling_loads
    except Exception as err:  # noqa: BLE001 - any import failure means "not available"
        print(json.dumps({"unavailable": f"{type(err).__name__}: {err}"}))
        return
    from sc_casadi import Force

    chain = chain_of(N)
    loads = [Force("tip", BUCKLING_FORCE)]
    t_first, res = timed(buckling_loads, chain, loads)
    if hasattr(signal, "SIGALRM"):
        signal.alarm(0)
    reps = 3 if t_first < 10 else 1
    med, times, res2 = repeat(lambda: buckling_loads(chain, loads), repeats=reps, warmup=0)
    import hashlib

    import sc_casadi.analysis.buckling as module

    source = Path(module.__file__).read_bytes()
    print(json.dumps({"N": N, "first": t_first, "repeat": med, "times": times,
                      "module_sha256": hashlib.sha256(source).hexdigest()[:12],
                      "critical_load_factor": res.critical_load_factor,
                      "converged": bool(res.converged), "message": res.message}))


def buckling_sizes(Ns):
    rows, skipped_from, unavailable = [], None, None
    for N in Ns:
        if skipped_from is not None:
            rows.append({"N": N, "skipped": f"skipped: N = {skipped_from} exceeded "
                         f"{BUCKLING_LIMIT:.0f} s"})
            continue
        cmd = [sys.executable, str(Path(__file__).resolve()), "--buckling-worker", str(N)]
        t0 = time.perf_counter()
        try:
            # the limit is on the call itself; allow for the subprocess' imports on top
            done = subprocess.run(cmd, capture_output=True, text=True,
                                  timeout=BUCKLING_LIMIT + 20)
        except subprocess.TimeoutExpired:
            rows.append({"N": N, "skipped": f"stopped after {time.perf_counter() - t0:.0f} s "
                         f"(> {BUCKLING_LIMIT:.0f} s)"})
            skipped_from = N
            continue
        lines = done.stdout.strip().splitlines()
        if done.returncode != 0 or not lines:
            tail = " / ".join(done.stderr.strip().splitlines()[-2:])
            rows.append({"N": N, "skipped": f"failed: {tail}"})
            continue
        r = json.loads(lines[-1])
        if "unavailable" in r:
            unavailable = r["unavailable"]
            break
        if r["first"] is None or r["first"] > BUCKLING_LIMIT:
            rows.append({"N": N, "skipped": f"stopped after {BUCKLING_LIMIT:.0f} s "
                         "(first call not finished)"})
            skipped_from = N
            continue
        rows.append(r)
        print(f"  buckling N={N}: first {fmt_time(r['first'])}, repeat "
              f"{fmt_time(r['repeat'])}", flush=True)
    return rows, unavailable


def buckling_worker_with_limit(N):
    """Run the worker with a hard in-process limit on the first call (SIGALRM)."""
    import signal

    def stop(*_):
        print(json.dumps({"N": N, "first": None, "repeat": None, "times": [],
                          "critical_load_factor": None, "converged": False,
                          "message": "timed out"}))
        sys.stdout.flush()
        raise SystemExit(0)

    if hasattr(signal, "SIGALRM"):
        signal.signal(signal.SIGALRM, stop)
        signal.alarm(int(BUCKLING_LIMIT))  # soft: Python code only; the caller is hard
    buckling_worker(N)


# -- the study ----------------------------------------------------------------------------
def run(quick=False, out=None):
    from sc_casadi.reference.elastica import solve_elastica

    study = Study("scaling", "Scaling: chains of N SC-3 flexures, tip force (0, 2)")
    Ns = (10, 30) if quick else (10, 30, 100, 300, 1000)
    ref = solve_elastica(TIP_FORCE)
    rows = []
    for formulation in ("sparse", "nested"):
        for N in Ns:
            if formulation == "nested" and N > (10 if quick else NESTED_MAX):
                continue
            reps = 3 if (quick or N >= 300) else 5
            rows.append(measure(N, formulation, reps, ref))
            r = rows[-1]
            print(f"  {formulation} N={N}: build {fmt_time(r['build'])}, solve "
                  f"{fmt_time(r['solve'])}", flush=True)
    print("scaling: buckling_loads", flush=True)
    brows, b_unavailable = buckling_sizes((10,) if quick else Ns)
    study.data = {"rows": rows, "buckling": brows, "buckling_unavailable": b_unavailable,
                  "reference_tip": (ref.tip_x, ref.tip_y)}

    t = study.table(
        "Build and solve time vs chain length",
        ["formulation", "N", "unknowns q", "build (model + problem)", "first-solve extra",
         "solve (median)", "load steps / IPOPT it", "tip error vs elastica", "ok"])
    for r in rows:
        t.add(r["formulation"], r["N"], r["nq"],
              f"{fmt_time(r['build'])} ({fmt_time(r['model'])} + {fmt_time(r['problem'])})",
              fmt_time(r["first_solve_extra"]), fmt_time(r["solve"]),
              f"{r['load_steps']} / {r['iterations']}", f"{r['tip_error']:.1e}",
              "yes" if r["converged"] and r["stable"] else "NO")
    by = {(r["formulation"], r["N"]): r for r in rows}
    for N in Ns:
        if ("nested", N) in by:
            a, b = by[("nested", N)], by[("sparse", N)]
            t.notes.append(f"N = {N}: nested / sparse solve time {a['solve'] / b['solve']:.2f}, "
                           f"build {a['build'] / b['build']:.2f}.")
    t.notes.append(f"Tip error: against solve_elastica{TIP_FORCE} of the whole unit beam "
                   f"(the chain is one clamped elastica).")

    fits = study.table("Fitted exponents (time ~ N^b, log-log least squares over N >= 30)",
                       ["quantity", "b", "points", "target <= 1.2"])
    exps = {}
    for formulation in ("sparse", "nested"):
        sel = [r for r in rows if r["formulation"] == formulation and r["N"] >= 30]
        for key in ("build", "one-off", "solve"):
            ys = [r["build"] + r["first_solve_extra"] if key == "one-off" else r[key]
                  for r in sel]
            b = loglog_slope([r["N"] for r in sel], ys)
            exps[f"{formulation} {key}"] = b
            label = (f"{formulation} build + first-solve extra" if key == "one-off"
                     else f"{formulation} {key}")
            fits.add(label, fmt_num(b) if b is not None else "n/a", len(sel),
                     "-" if b is None else ("met" if b <= EXPONENT_TARGET else "missed"))
    bsel = [r for r in brows if "first" in r and r["N"] >= 30]
    for key in ("first", "repeat"):
        b = loglog_slope([r["N"] for r in bsel], [r[key] for r in bsel])
        exps[f"buckling {key}"] = b
        fits.add(f"buckling_loads {key} call", fmt_num(b) if b is not None else "n/a",
                 len(bsel), "-" if b is None else ("met" if b <= EXPONENT_TARGET else "missed"))
    fits.notes.append("The target (<= 1.2) is for the sparse formulation, the one meant for "
                      "long chains; nested and buckling are listed for comparison.")
    study.data["exponents"] = exps

    bt = study.table(f"buckling_loads, axial tip force {BUCKLING_FORCE} (one subprocess per N)",
                     ["N", "first call (builds the problem)", "repeat call", "critical load "
                      "factor", "vs Euler pi^2/4", "notes"])
    if b_unavailable:
        bt.add("-", "not available", "not available", "-", "-",
               f"sc_casadi.analysis.buckling does not import: {b_unavailable}")
    for r in brows:
        if "skipped" in r:
            bt.add(r["N"], r["skipped"], "-", "-", "-", "")
            continue
        lam = r["critical_load_factor"]
        rel = (lam / (math.pi**2 / 4) - 1) if lam else None
        bt.add(r["N"], fmt_time(r["first"]), fmt_time(r["repeat"]),
               f"{lam:.9f}" if lam else "none", f"{rel:+.2e}" if rel is not None else "-",
               r.get("note", "") + ("" if r["converged"] else " NOT CONVERGED"))
    bt.notes.append("First call: a fresh process, so it includes building whatever "
                    "buckling_loads compiles for the chain (cached per process); repeat call: "
                    "median of the following calls.")
    hashes = sorted({r["module_sha256"] for r in brows if "module_sha256" in r})
    if hashes:
        bt.notes.append(f"sc_casadi/analysis/buckling.py measured: sha256 {', '.join(hashes)}"
                        + (" (the module changed during the run: sizes are not comparable)"
                           if len(hashes) > 1 else "") + ".")
    study.data["buckling_module_sha256"] = hashes

    sp = exps.get("sparse solve")
    sb = exps.get("sparse build")
    if sp is not None:
        study.headlines.append(
            f"Sparse formulation exponents over N >= 30: solve {sp:.2f}, build {sb:.2f} "
            f"(target <= {EXPONENT_TARGET}: "
            f"{'MET' if max(sp, sb) <= EXPONENT_TARGET else 'MISSED'}).")
    big = by.get(("sparse", max(Ns)))
    if big:
        study.headlines.append(
            f"N = {big['N']} ({big['nq']} unknowns), sparse: build {fmt_time(big['build'])}, "
            f"solve {fmt_time(big['solve'])}.")
    if ("nested", NESTED_MAX) in by and ("sparse", NESTED_MAX) in by:
        a, b = by[("nested", NESTED_MAX)], by[("sparse", NESTED_MAX)]
        study.headlines.append(
            f"N = {NESTED_MAX}: nested is {a['solve'] / b['solve']:.1f}x the sparse solve time "
            f"and {a['build'] / b['build']:.1f}x its build time.")
    done = [r for r in brows if "first" in r]
    skipped = [r for r in brows if "skipped" in r]
    if b_unavailable:
        study.headlines.append("buckling_loads: not available (sc_casadi.analysis.buckling "
                               "does not import).")
    elif done:
        msg = (f"buckling_loads up to N = {done[-1]['N']}: first call "
               f"{fmt_time(done[-1]['first'])}")
        if skipped:
            msg += f"; N >= {skipped[0]['N']} skipped (> {BUCKLING_LIMIT:.0f} s)"
        study.headlines.append(msg + ".")

    path = plot_path(out, "scaling.png")
    if path:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(7.5, 5))
        for formulation, colour in (("sparse", "tab:blue"), ("nested", "tab:orange")):
            sel = [r for r in rows if r["formulation"] == formulation]
            if not sel:
                continue
            x = [r["N"] for r in sel]
            ax.loglog(x, [r["build"] for r in sel], "s--", color=colour,
                      label=f"{formulation}: build")
            ax.loglog(x, [r["solve"] for r in sel], "o-", color=colour,
                      label=f"{formulation}: solve")
        if done:
            ax.loglog([r["N"] for r in done], [r["first"] for r in done], "^--",
                      color="tab:green", label="buckling_loads: first call")
            ax.loglog([r["N"] for r in done], [r["repeat"] for r in done], "^-",
                      color="tab:green", label="buckling_loads: repeat")
        sel = [r for r in rows if r["formulation"] == "sparse"]
        if sel:
            n0, t0 = sel[0]["N"], sel[0]["solve"]
            xs = [r["N"] for r in sel]
            ax.loglog(xs, [t0 * x / n0 for x in xs], ":", color="0.5", label="~ N")
        ax.set_xlabel("number of SC-3 flexures N")
        ax.set_ylabel("wall time [s]")
        ax.set_title("Chain of N flexures, tip force (0, 2): build and solve")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        save_plot(study, fig, path)
    return study


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--buckling-worker"]:
        buckling_worker_with_limit(int(argv[1]))
        return 0
    study_main(run, argv, description=__doc__.splitlines()[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
