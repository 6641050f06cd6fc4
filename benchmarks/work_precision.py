"""Work-precision study: cantilever under a large transverse tip load, P L^2/EI = 5.

Tip position error against the exact elastica versus wall time per solve, for

* the smooth curvature (SC) model, n = 1..8, through ``solve_equilibrium`` (nested
  formulation, loading from rest) on its default path (the compiled Newton kernel, IPOPT as
  the fallback; timed with warm caches, i.e. after the kernel was compiled), with
  ``method="ipopt"`` (the adaptive IPOPT load stepping alone) and with one load step;
* the same SC models through ``BatchSolver`` (amortised time per equilibrium of a sweep of
  many cases, and of many independent cold-start cases);
* the discrete rotational-link model, N = 4 .. 512 segments (``solve_equilibrium``);
* the exact-elastica shooting itself (``solve_elastica``) and an independent shooting with
  scipy (DOP853 and brentq, the yardstick of the fast path's speed-up);
* PyElastica (Cosserat rod, damped dynamics to rest), run in its own virtual environment
  ``benchmarks/.venv-peers`` as a subprocess (see ``peers/pyelastica_cantilever.py``).

Times are medians over repeats after a warm-up; one-off build times (symbolic graph, IPOPT
set-up, C code generation and compilation of the Newton kernel on its repeated use, numba
JIT) are reported apart.

Run: ``python benchmarks/work_precision.py [--quick] [--out DIR]``.
"""

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import (
    HERE,
    Study,
    alternating,
    fmt_num,
    fmt_time,
    plot_path,
    pyplot,
    repeat,
    save_plot,
    study_main,
    time_to_accuracy,
    timed,
)

FORCE = (0.0, 5.0)
# Timed calls of a solve the Newton kernel answers (fractions of a millisecond each).
FAST_REPEATS = 1000
# Timed calls of each single-solve case (over BLOCKS blocks: some seconds in all).
SINGLE_REPEATS = 10_000
# Warm-up calls of a single-solve timing (more than solve.newton.COMPILE_AFTER).
COMPILE_WARM = 22
# Blocks the single solves' timed calls are spread over (see single_solves).
BLOCKS = 20
# Integration tolerances of the scipy shooting's work-precision curve.
SCIPY_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10, 1e-13)
TARGETS = (1e-2, 1e-3, 1e-4, 1e-6)  # tip error / L
HEADLINE_TARGETS = (1e-2, 1e-4, 1e-6)
PEER_ENV = HERE / ".venv-peers"
PEER_SCRIPT = HERE / "peers" / "pyelastica_cantilever.py"
PYELASTICA_VERSION = "1.0.0"


# -- the reference ------------------------------------------------------------------------
def scipy_elastica(force, tip_angle_guess, rtol=1e-13):
    """Independent check of the reference: shooting with scipy's DOP853 (rtol 1e-13; looser
    ``rtol`` for its work-precision curve)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    fx, fy = force

    def shoot(phi_tip):
        def rhs(_, z):
            phi, kap = z[0], z[1]
            return [-kap, -(fx * math.sin(phi) - fy * math.cos(phi)), -math.cos(phi),
                    -math.sin(phi)]

        sol = solve_ivp(rhs, (0.0, 1.0), [phi_tip, 0.0, 0.0, 0.0], method="DOP853",
                        rtol=rtol, atol=0.1 * rtol)
        return sol.y[:, -1]

    phi = brentq(lambda a: shoot(a)[0], tip_angle_guess - 0.05, tip_angle_guess + 0.05,
                 xtol=max(1e-15, 1e-2 * rtol), rtol=4 * np.finfo(float).eps)
    end = shoot(phi)
    return -end[2], -end[3], phi


def clear_caches():
    """Forget every compiled problem, so the next use measures its build."""
    import sc_casadi

    sc_casadi.clear_caches()


def tip_error(tip, ref):
    return math.hypot(tip[0] - ref.tip_x, tip[1] - ref.tip_y)


# -- one method at a time -----------------------------------------------------------------
def solve_curve(chains, loads, ref, repeats, label, **solve_kwargs):
    """``solve_equilibrium`` per chain: build (model + problem), first solve, the warm-up
    that compiles the Newton kernel (``COMPILE_AFTER`` calls), median solve."""
    from sc_casadi import EquilibriumProblem, solve_equilibrium
    from sc_casadi.solve.newton import COMPILE_AFTER

    rows = []
    for size, chain in chains:
        clear_caches()
        t_model, _ = timed(chain.model)
        t_problem, _ = timed(EquilibriumProblem.of, chain, loads)

        turn = alternating(loads)

        def solve(chain=chain, turn=turn):
            return solve_equilibrium(chain, turn(), formulation="nested", **solve_kwargs)

        t_first, res = timed(solve)
        newton = res.solver.method == "newton"
        t_warm = 0.0
        if newton:  # warm caches: the kernel compiles on its COMPILE_AFTER-th call
            t_warm, _ = timed(lambda: [solve() for _ in range(COMPILE_AFTER)])
        reps = repeats if chain.nq <= 128 else max(3, repeats // 2)
        if newton:
            reps = max(reps, FAST_REPEATS)
        med, times, res = repeat(solve, repeats=reps, warmup=0)
        tip = res.points["tip"]
        rows.append({
            "method": label, "size": size, "nq": chain.nq,
            "error": tip_error((tip.x, tip.y), ref), "time": med, "times": times,
            "build": t_model + t_problem, "first_solve_extra": max(0.0, t_first - med),
            "warm_up": t_warm, "converged": bool(res.converged and res.stable),
            "load_steps": res.solver.load_steps, "iterations": res.solver.iterations,
            "solver": res.solver.method,
        })
        print(f"  {label} {size}: err {rows[-1]['error']:.3g}, {fmt_time(med)} "
              f"({res.solver.method})", flush=True)
    return rows


def batch_curve(ns, loads, ref, cases, repeats):
    """``BatchSolver`` per n: a sweep of ``cases`` load factors to the full load, and
    ``cases`` independent cold starts at the full load; time per equilibrium (amortised)."""
    from sc_casadi import BatchSolver
    from sc_casadi.model.loads import load_values
    from sc_casadi.reference.studies import cantilever

    sweep_rows, cold_rows = [], []
    factors = np.linspace(0.0, 1.0, cases)
    values = np.tile(load_values(loads), (cases, 1))
    for n in ns:
        chain = cantilever(n=n)
        clear_caches()
        t_build, batch = timed(BatchSolver, chain, loads)
        t_cached, _ = timed(BatchSolver, chain, loads)
        med, times, res = repeat(lambda b=batch: b.sweep(factors), repeats=repeats)
        tip = res.points("tip")[-1]
        common = {"size": n, "nq": n, "build": t_build, "cached_build": t_cached,
                  "backend": batch.backend, "cases": cases}
        sweep_rows.append(dict(common, method="SC BatchSolver.sweep", time=med / cases,
                               times=[t / cases for t in times],
                               error=tip_error(tip, ref),
                               fallback=int(res.fallback.sum()),
                               converged=bool(res.converged.all() and res.stable.all())))
        medc, timesc, resc = repeat(lambda b=batch: b.solve(values), repeats=repeats)
        tipc = resc.points("tip")[-1]
        cold_rows.append(dict(common, method="SC BatchSolver.solve (cold)", time=medc / cases,
                              times=[t / cases for t in timesc],
                              error=tip_error(tipc, ref),
                              fallback=int(resc.fallback.sum()),
                              converged=bool(resc.converged.all() and resc.stable.all())))
        print(f"  batch n={n}: err {sweep_rows[-1]['error']:.3g}, sweep "
              f"{fmt_time(med / cases)}/eq, cold {fmt_time(medc / cases)}/eq", flush=True)
    return sweep_rows, cold_rows


def single_solves(repeats, blocks=BLOCKS):
    """One verified ``solve_equilibrium`` from Python with warm caches, default path and
    ``method="ipopt"``: the SC-3 cantilever (P L^2/EI = 5, from rest) and the two-link
    finger (tendon and pad force), against the issue's targets.

    The default path's ``repeats`` calls per case are timed in ``blocks`` blocks, the cases'
    blocks taking turns: this machine runs the same code at two speeds that alternate every
    few seconds, and a run of calls shorter than that would report whichever speed it fell
    in. The median is over every call; each block's median gives the range."""
    from sc_casadi import Force, solve_equilibrium
    from sc_casadi.reference.studies import cantilever
    from sc_casadi.solve.newton import COMPILE_AFTER
    from sc_casadi.validation.paper import finger, finger_loads

    cases = (("SC-3 cantilever, P L^2/EI = 5", cantilever(n=3), [Force("tip", FORCE)], 100e-6),
             ("two-link finger, tendon + pad", finger(), finger_loads(True), 300e-6))
    rows, solvers = [], []
    for label, chain, loads, target in cases:
        row = {"case": label, "target": target}
        for method in ("ipopt", "auto"):
            turn = alternating(loads)  # no call repeats the last one's loads (common.NUDGE)

            def solve(chain=chain, turn=turn, method=method):
                return solve_equilibrium(chain, turn(), method=method)

            # The default path's Newton kernel compiles on its COMPILE_AFTER-th call.
            warm = COMPILE_WARM if method == "ipopt" else max(COMPILE_WARM, COMPILE_AFTER + 2)
            for _ in range(warm):
                res = solve()
            if method == "ipopt":
                med, times, res = repeat(solve, repeats=7)
                row[method] = {"time": med, "times": times, "solver": res.solver.method,
                               "converged": bool(res.converged and res.stable)}
        rows.append(row)
        solvers.append(solve)
    per_block = max(1, repeats // blocks)
    times = [[] for _ in cases]
    medians = [[] for _ in cases]
    for _ in range(blocks):
        for i, solve in enumerate(solvers):
            _, block, res = repeat(solve, repeats=per_block, warmup=0)
            times[i] += block
            medians[i].append(statistics.median(block))
    for row, t, m, solve in zip(rows, times, medians, solvers):
        res = solve()
        row["auto"] = {"time": statistics.median(t), "times": t, "block_medians": m,
                       "solver": res.solver.method,
                       "converged": bool(res.converged and res.stable)}
        print(f"  {row['case']}: {fmt_time(row['auto']['time'])} ({row['auto']['solver']}; "
              f"blocks {fmt_time(min(m))} - {fmt_time(max(m))}), "
              f"ipopt {fmt_time(row['ipopt']['time'])}", flush=True)
    return rows


def scipy_curve(ref, repeats):
    """The independent scipy shooting (:func:`scipy_elastica`) as a work-precision curve over
    its integration tolerance: its error is its difference to ``solve_elastica``."""
    rows = []
    for rtol in SCIPY_RTOLS:
        med, times, tip = repeat(lambda r=rtol: scipy_elastica(FORCE, ref.tip_angle, r),
                                 repeats=repeats)
        rows.append({"method": "scipy shooting (DOP853 + brentq)", "size": f"rtol {rtol:g}",
                     "nq": 1, "error": tip_error(tip[:2], ref), "time": med, "times": times,
                     "build": 0.0, "converged": True,
                     "note": "error = difference to solve_elastica; the bracket is given"})
    return rows


def elastica_row(ref_check, repeats):
    import sc_casadi
    from sc_casadi.reference.elastica import solve_elastica

    sc_casadi.clear_caches()
    t_first, _ = timed(solve_elastica, FORCE)
    med, times, sol = repeat(lambda: solve_elastica(FORCE), repeats=repeats, warmup=0)
    err = math.hypot(sol.tip_x - ref_check[0], sol.tip_y - ref_check[1])
    return {"method": "exact elastica (solve_elastica)", "size": "-", "nq": 1,
            "error": err, "time": med, "times": times, "build": max(0.0, t_first - med),
            "converged": True,
            "note": "error = difference to an independent scipy DOP853 shooting"}


# -- PyElastica, in its own environment ---------------------------------------------------
def peer_python():
    return PEER_ENV / ("Scripts" if os.name == "nt" else "bin") / "python"


def ensure_peer_env(create=True):
    """The peer venv's interpreter with PyElastica importable: ``(path, None)`` or
    ``(None, reason)``. Creates ``benchmarks/.venv-peers`` and installs PyElastica with pip
    when ``create`` (never into the project's own environment)."""
    py = peer_python()

    def importable():
        done = subprocess.run([str(py), "-c", "import elastica"], capture_output=True,
                              text=True, timeout=300)
        return done.returncode == 0, done.stderr.strip().splitlines()[-1:] or [""]

    if py.exists():
        ok, err = importable()
        if ok:
            return py, None
        if not create:
            return None, f"the peer environment exists but cannot import elastica: {err[0]}"
    elif not create:
        return None, (f"peer environment {PEER_ENV.name} not set up (the full run creates "
                      "it; or: python benchmarks/work_precision.py --setup-peers)")
    steps = [([sys.executable, "-m", "venv", str(PEER_ENV)], True),
             ([str(py), "-m", "pip", "install", "--quiet", "--upgrade", "pip"], False),
             ([str(py), "-m", "pip", "install", "--quiet",
               f"pyelastica=={PYELASTICA_VERSION}"], True)]
    for cmd, required in steps:
        print("  $", " ".join(cmd), flush=True)
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
        except (OSError, subprocess.TimeoutExpired) as err:
            return None, f"`{' '.join(cmd[1:])}`: {err}"
        if done.returncode != 0 and required:
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["?"]
            return None, f"`{' '.join(cmd[1:])}` failed: {tail[0]}"
    ok, err = importable()
    return (py, None) if ok else (None, f"pyelastica installed but does not import: {err[0]}")


def pyelastica_curve(ref, quick, create_env):
    """Run the peer script; rows, meta, or ``([], {"unavailable": reason})``."""
    py, reason = ensure_peer_env(create=create_env)
    if py is None:
        return [], {"unavailable": reason}
    if quick:
        args = ["--n-elements", "8", "16", "--radius", "0.05", "--repeats", "1"]
    else:
        args = ["--n-elements", "25", "50", "100", "200", "--radius", "0.01", "--repeats", "3"]
    cmd = [str(py), str(PEER_SCRIPT), "--force", *map(str, FORCE), *args]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    except subprocess.TimeoutExpired:
        return [], {"unavailable": "the PyElastica run exceeded 30 min"}
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-3:]
        return [], {"unavailable": "the PyElastica script failed: " + " / ".join(tail)}
    out = json.loads(done.stdout.strip().splitlines()[-1])
    rows = []
    for r in out["runs"]:
        rows.append({
            "method": "PyElastica (damped dynamics)", "size": r["n_elements"],
            "nq": 6 * r["n_elements"], "error": tip_error(r["tip"], ref),
            "time": r["wall_time"], "times": r["wall_times"], "build": out["warmup_time"],
            "converged": r["converged"], "steps": r["steps"], "dt": r["dt"],
            "max_strain": r["max_strain"], "tip": r["tip"],
        })
        print(f"  PyElastica n={r['n_elements']}: err {rows[-1]['error']:.3g}, "
              f"{fmt_time(r['wall_time'])}", flush=True)
    meta = {k: out[k] for k in ("pyelastica", "numpy", "python", "args", "warmup_time")}
    if len(rows) >= 2:
        # The discretisation error is first order here (error x n is about constant), so
        # Richardson-extrapolate the two finest runs to the rod model's own continuum limit.
        a, b = rows[-2], rows[-1]
        ratio = b["size"] / a["size"]
        lim = [(ratio * tb - ta) / (ratio - 1) for ta, tb in zip(a["tip"], b["tip"])]
        meta["extrapolated_tip"] = lim
        meta["model_difference"] = tip_error(lim, ref)
        meta["order"] = math.log(a["error"] / b["error"]) / math.log(ratio)
    return rows, meta


# -- the study ----------------------------------------------------------------------------
def run(quick=False, out=None, create_env=None):
    from sc_casadi import Force
    from sc_casadi.reference.elastica import solve_elastica
    from sc_casadi.reference.studies import cantilever
    from sc_casadi.solve.newton import COMPILE_AFTER

    if create_env is None:
        create_env = not quick
    study = Study("work_precision", "Work-precision: cantilever, tip force P L^2/EI = 5")
    own_cache = tempfile.mkdtemp(prefix="sc_casadi_bench_")
    old_cache = os.environ.get("SC_CASADI_CACHE")
    os.environ["SC_CASADI_CACHE"] = own_cache  # so compile times are measured cold
    try:
        ref = solve_elastica(FORCE)
        check = scipy_elastica(FORCE, ref.tip_angle)
        loads = [Force("tip", FORCE)]
        reps = 3 if quick else 7
        ns = (1, 2, 3) if quick else tuple(range(1, 9))
        segs = (4, 8, 16) if quick else (4, 8, 16, 32, 64, 128, 256, 512)
        cases = 2048 if quick else 10_000

        print("work precision: SC through solve_equilibrium", flush=True)
        sc = solve_curve([(n, cantilever(n=n)) for n in ns], loads, ref, reps,
                         "SC solve_equilibrium")
        sci = solve_curve([(n, cantilever(n=n)) for n in ns], loads, ref, reps,
                          "SC solve_equilibrium, method=ipopt", method="ipopt")
        sc1 = solve_curve([(n, cantilever(n=n)) for n in ns], loads, ref, reps,
                          "SC solve_equilibrium, load_steps=1", load_steps=1)
        print("work precision: SC through BatchSolver", flush=True)
        bsweep, bcold = batch_curve(ns, loads, ref, cases, 3 if quick else 5)
        print("work precision: discrete rotational-link model", flush=True)
        disc = solve_curve([(N, cantilever(model="discrete", segments=N)) for N in segs],
                           loads, ref, reps, "discrete N solve_equilibrium")
        print("work precision: single solves from Python", flush=True)
        singles = single_solves(200 if quick else SINGLE_REPEATS, 4 if quick else BLOCKS)
        print("work precision: exact elastica", flush=True)
        ela = [elastica_row(check, reps)]
        shoot = scipy_curve(ref, reps)
        print("work precision: PyElastica (own venv)", flush=True)
        pye, pmeta = pyelastica_curve(ref, quick, create_env)
    finally:
        if old_cache is None:
            os.environ.pop("SC_CASADI_CACHE", None)
        else:
            os.environ["SC_CASADI_CACHE"] = old_cache

    methods = {"SC solve_equilibrium": sc, "SC solve_equilibrium, method=ipopt": sci,
               "SC solve_equilibrium, load_steps=1": sc1,
               "SC BatchSolver.sweep (amortised)": bsweep,
               "SC BatchSolver.solve cold (amortised)": bcold,
               "discrete N solve_equilibrium": disc, "exact elastica shooting": ela,
               "scipy shooting": shoot, "PyElastica": pye}
    study.data = {"force": FORCE, "reference": {"tip_x": ref.tip_x, "tip_y": ref.tip_y,
                                                "tip_angle": ref.tip_angle},
                  "scipy_check": check, "methods": methods, "pyelastica": pmeta,
                  "single_solves": singles}

    # -- tables ---------------------------------------------------------------------------
    t = study.table(
        "Tip error vs time per solve (median)",
        ["method", "n / N", "unknowns", "tip error / L", "time per solve", "build (one-off)",
         "notes"])
    for name, rows in methods.items():
        for r in rows:
            notes = []
            if "load_steps" in r:
                notes.append(f"{r['solver']}: {r['load_steps']} load steps, "
                             f"{r['iterations']} it")
            if "fallback" in r:
                notes.append(f"{r['cases']} cases, {r['backend']}, fallback {r['fallback']}, "
                             f"cached build {fmt_time(r['cached_build'])}")
            if "steps" in r:
                notes.append(f"{r['steps']} steps of dt {r['dt']:.2g}")
            if not r["converged"]:
                notes.append("NOT CONVERGED")
            if r.get("note"):
                notes.append(r["note"])
            build = fmt_time(r["build"])
            if r.get("first_solve_extra"):
                build += f" + first solve {fmt_time(r['first_solve_extra'])}"
            if r.get("warm_up"):
                build += f" + kernel compile {fmt_time(r['warm_up'])}"
            t.add(name, r["size"], r["nq"], fmt_num(r["error"]), fmt_time(r["time"]), build,
                  "; ".join(notes))
    if not pye:
        t.add("PyElastica", "-", "-", "not available", "not available", "-",
              pmeta.get("unavailable", ""))
    t.notes += [
        f"Reference: solve_elastica{FORCE}: tip ({ref.tip_x:.12f}, {ref.tip_y:.12f}); an "
        f"independent scipy DOP853 shooting agrees to "
        f"{math.hypot(ref.tip_x - check[0], ref.tip_y - check[1]):.1e} L.",
        "SC and discrete: solve_equilibrium(formulation='nested') from rest on the default "
        "path (the compiled Newton kernel where it answers, IPOPT as the fallback; the notes "
        "say which answered), with method='ipopt' (IPOPT's adaptive load stepping alone) or "
        "load_steps=1; time per call including verification and the result, median of "
        f"{FAST_REPEATS} calls with warm caches where Newton answers (the kernel compiled on "
        "its repeated use: that one-off time is in the build column), the calls alternating "
        "between the loads and the loads times (1 + 1e-12) so that none repeats the last "
        "one's.",
        "BatchSolver times are amortised: the wall time of one call over many cases "
        f"({cases}) divided by the number of cases; its build includes C code generation "
        "and compilation into an empty cache.",
    ]
    if pye:
        t.notes.append(
            f"PyElastica {pmeta['pyelastica']} in benchmarks/.venv-peers: circular rod r = "
            f"{pmeta['args']['radius']} L with EI = 1, G = {pmeta['args']['shear_ratio']} E, "
            f"OneEndFixedBC, EndpointForces, AnalyticalLinearDamper (uniform "
            f"{pmeta['args']['damping']}/T), PositionVerlet, run until max speed < "
            f"{pmeta['args']['vtol']} L/T; time = integration loop (median of "
            f"{pmeta['args']['repeats']}), build = numba warm-up.")
        if "model_difference" in pmeta:
            strain = max(r["max_strain"] for r in pye)
            t.notes.append(
                f"PyElastica converges at order {pmeta['order']:.2f} in n here (the clamp "
                f"fixes the first element's director: the first half element is rigid). Its "
                f"Richardson-extrapolated limit differs from the inextensible elastica by "
                f"{pmeta['model_difference']:.1e} L: the residual modelling difference "
                f"(stretch and shear, max strain {strain:.1e}), a floor its error cannot go "
                f"below at this cross-section.")

    one = study.table("One verified solve_equilibrium from Python, warm caches (median)",
                      ["case", "default path", "answered by", "target", "method=ipopt",
                       "ratio"])
    for r in singles:
        a, i = r["auto"], r["ipopt"]
        spread = (f" (blocks {fmt_time(min(a['block_medians']))} - "
                  f"{fmt_time(max(a['block_medians']))})" if a.get("block_medians") else "")
        one.add(r["case"], fmt_time(a["time"]) + spread, a["solver"]
                + ("" if a["converged"] else " NOT CONVERGED"),
                f"<= {fmt_time(r['target'])}" + (" met" if a["time"] <= r["target"] else
                                                 " NOT met"),
                fmt_time(i["time"]), f"{i['time'] / a['time']:.3g}x")
    one.notes.append(
        f"Each: solve_equilibrium(chain, loads) from rest after "
        f"{max(COMPILE_WARM, COMPILE_AFTER + 2)} warm-up calls (the Newton kernel is "
        f"compiled on its {COMPILE_AFTER}th use), including the verification "
        "and the result object; the calls alternate between the loads and the loads times "
        "(1 + 1e-12), so none repeats the last one's (the solver keeps the measures of its "
        "last answer); method=ipopt: IPOPT's adaptive load stepping alone.")
    one.notes.append(
        f"The default path's calls ({SINGLE_REPEATS} per case) are timed in {BLOCKS} blocks, "
        "the two cases' blocks taking turns over some seconds: this machine runs the same "
        "code at two speeds that alternate every few seconds, so the median is over all "
        "calls and the range gives the slowest and fastest block's median (how far apart "
        "the two speeds are).")

    eq = study.table(
        "Time to reach a tip accuracy (on each work-precision curve), and x SC "
        "solve_equilibrium",
        ["method"] + [f"error <= {tgt:g} L" for tgt in TARGETS])
    base = {tgt: time_to_accuracy([(r["time"], r["error"]) for r in sc], tgt)[0]
            for tgt in TARGETS}
    marks = {"interpolated": "", "extrapolated": " (extrapolated)",
             "at or below the cheapest point": " (upper bound)"}
    reach = {}
    for name, rows in methods.items():
        cells = [name]
        for tgt in TARGETS:
            tt, how = time_to_accuracy([(r["time"], r["error"]) for r in rows], tgt)
            if name == "PyElastica" and tgt < pmeta.get("model_difference", 0.0):
                tt, how = None, "below its modelling floor"
            reach[(name, tgt)] = (tt, how)
            if tt is None:
                cells.append(f"not reached ({how})" if rows else "not available")
            else:
                ratio = tt / base[tgt] if base[tgt] else None
                cells.append(f"{fmt_time(tt)}{marks.get(how, '')}"
                             + (f", {fmt_num(ratio)}x" if ratio else ""))
        eq.add(*cells)
    eq.notes += [
        "Each cell: the wall time per solve at which that method's curve reaches the error, "
        "interpolated log-log between the two measured points that straddle it, then its "
        "ratio to SC solve_equilibrium at the same error. '(extrapolated)': beyond the most "
        "accurate point measured, along the last segment (an estimate only); '(upper "
        "bound)': already the cheapest configuration is that accurate.",
    ]
    if pye and "model_difference" in pmeta:
        eq.notes.append(
            f"PyElastica cannot reach an error below its modelling difference "
            f"({pmeta['model_difference']:.1e} L at this cross-section) however fine its mesh.")
    study.data["time_to_accuracy"] = {f"{k[0]} @ {k[1]:g}": v for k, v in reach.items()}

    for tgt in HEADLINE_TARGETS:
        sct = reach[("SC solve_equilibrium", tgt)][0]
        parts = []
        for name, label in (("discrete N solve_equilibrium", "discrete"),
                            ("PyElastica", "PyElastica"),
                            ("SC BatchSolver.sweep (amortised)", "SC batch sweep")):
            tt, how = reach[(name, tgt)]
            if tt and sct:
                flag = " (extrapolated)" if how == "extrapolated" else ""
                parts.append(f"{label} {fmt_time(tt)} = {tt / sct:.3g}x{flag}")
            else:
                parts.append(f"{label} not reached ({how})")
        if sct:
            study.headlines.append(f"Tip error {tgt:g} L: SC solve_equilibrium "
                                   f"{fmt_time(sct)}; " + "; ".join(parts) + ".")
    sc3 = next((r for r in sc if r["size"] == 3), None)
    sc3i = next((r for r in sci if r["size"] == 3), None)
    if sc3 and sc3i:
        # The single-solve table's time (spread over blocks) where it was measured.
        one3 = next((r["auto"] for r in singles if r["case"].startswith("SC-3")), None)
        if one3:
            sc3 = {**sc3, "time": one3["time"]}
        # scipy shooting at SC-3's accuracy: its curve at that error (or its cheapest point
        # where even that is more accurate: then the ratio is a lower bound).
        tt, how = time_to_accuracy([(r["time"], r["error"]) for r in shoot], sc3["error"])
        study.data["sc3_vs_scipy"] = {"sc3_time": sc3["time"], "sc3_error": sc3["error"],
                                      "scipy_time": tt, "how": how,
                                      "ratio": tt / sc3["time"] if tt else None}
        study.headlines.append(
            f"One verified SC-3 solve_equilibrium from rest (default path, "
            f"{sc3['solver']}): {fmt_time(sc3['time'])}, tip error {sc3['error']:.1e} L; "
            + (f"scipy exact-elastica shooting at that error {fmt_time(tt)}"
               f"{marks.get(how, '')}, {tt / sc3['time']:.3g}x slower; " if tt else "")
            + f"method=ipopt {fmt_time(sc3i['time'])}, {sc3i['time'] / sc3['time']:.3g}x "
            "slower.")
    # scipy shooting against SC at equal accuracy, one call and amortised in a sweep (the
    # issue's >= 100x target): where scipy's curve reaches the error, against each SC curve.
    versus = {}
    for tgt in TARGETS:
        st, how = reach[("scipy shooting", tgt)]
        single = reach[("SC solve_equilibrium", tgt)][0]
        sweep = reach[("SC BatchSolver.sweep (amortised)", tgt)][0]
        if st and single and sweep:
            versus[tgt] = {"scipy": st, "how": how, "single": single, "batch": sweep,
                           "single_ratio": st / single, "batch_ratio": st / sweep}
    study.data["scipy_vs_sc"] = {f"{k:g}": v for k, v in versus.items()}
    if versus:
        study.headlines.append(
            "scipy exact-elastica shooting against SC at equal tip accuracy (>= 100x is the "
            "target): " + "; ".join(
                f"{tgt:g} L: scipy {fmt_time(v['scipy'])}{marks.get(v['how'], '')}, "
                f"{v['single_ratio']:.3g}x one solve_equilibrium, {v['batch_ratio']:.3g}x "
                "the batch sweep" for tgt, v in versus.items()) + ".")
    if not pye:
        study.headlines.append(f"PyElastica not available: {pmeta.get('unavailable')}")

    # -- plot -----------------------------------------------------------------------------
    path = plot_path(out, "work_precision.png")
    if path:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(8, 5.5))
        styles = {"SC solve_equilibrium": "o-", "SC solve_equilibrium, method=ipopt": "o:",
                  "SC solve_equilibrium, load_steps=1": "o--",
                  "SC BatchSolver.sweep (amortised)": "s-",
                  "SC BatchSolver.solve cold (amortised)": "s--",
                  "discrete N solve_equilibrium": "^-", "exact elastica shooting": "*",
                  "scipy shooting": "P",
                  "PyElastica": "D-"}
        for name, rows in methods.items():
            pts = [(r["time"], r["error"], r["size"]) for r in rows if r["error"] > 0]
            if not pts:
                continue
            x, y, s = zip(*pts)
            label = name + (" (error vs scipy check)" if name.startswith("exact") else
                            " (error vs solve_elastica)" if name.startswith("scipy") else "")
            single = name.startswith(("exact", "scipy"))
            ax.loglog(x, y, styles[name], label=label, ms=9 if single else 5)
            if len(pts) > 1:
                for xi, yi, si in (pts[0], pts[-1]):
                    ax.annotate(str(si), (xi, yi), textcoords="offset points", xytext=(4, 3),
                                fontsize=7)
        for tgt in TARGETS:
            ax.axhline(tgt, color="0.8", lw=0.8, zorder=0)
        ax.set_xlabel("wall time per solve [s] (median; BatchSolver: amortised per case)")
        ax.set_ylabel("tip position error / L (vs exact elastica)")
        ax.set_title(f"Cantilever, tip force P L^2/EI = {FORCE[1]:g}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        save_plot(study, fig, path)
    return study


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--setup-peers" in argv:
        py, reason = ensure_peer_env(create=True)
        print(py or reason)
        return 0 if py else 1
    t0 = time.perf_counter()
    study_main(run, argv, description=__doc__.splitlines()[0])
    print(f"(work_precision: {time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
