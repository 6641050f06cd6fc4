"""Start-up: fresh processes, the persistent compile cache, and the exported C kernel.

Every timing here but the last table's Python column is of a fresh interpreter
(``sys.executable -m sc_casadi ...`` in a subprocess, the tree on ``PYTHONPATH``,
``SC_CASADI_CACHE`` pointing at a folder of the study), wall time from ``Popen`` to exit:

* **start-up**: the interpreter alone (``python -c pass``), ``import sc_casadi``,
  ``sc-casadi validate scenarios/two-link-finger.yaml`` and ``sc-casadi run
  scenarios/two-link-finger.yaml --no-plots -q`` (the issue's targets: validate < 0.5 s,
  the finger's run < 1 s), repeated round-robin after one untimed round; and once under
  ``python -X importtime``, for what each command imports;
* **compile cache, cold and warm**: scenarios/force-deflection-sweep.yaml with
  ``num: 10000`` (2,000 in ``--quick``), whose sweep takes the batch path and compiles its
  C kernels: ``sc-casadi run --no-plots`` with an empty cache folder (cold: code generation
  and the C compiler; a fresh folder for every repeat) and with the folder the first cold
  run filled (warm: the libraries loaded), alternating; every run's results.json is checked
  (converged, the batch path, the same answers cold and warm);
* **the exported kernel**: ``sc-casadi export scenarios/two-link-finger.yaml --c DIR``
  (the default, 16 increments x 4 Newton steps, and ``--substeps 1 --iterations 6``, a
  controller's setting for warm starts), compiled at ``-O2`` with the system compiler
  together with a C driver (written by this study) that calls ``<name>_equilibrium`` N
  times and times every call with ``clock_gettime(CLOCK_MONOTONIC)`` -- from the rest
  configuration at the scenario's loads, and warm-started from the previous answer with
  the load factor alternating between 1 and 0.95 (a controller's next command) -- so the
  number has no Python in it. In the same run
  ``solve_equilibrium`` on the same chain and loads (from rest; and with ``initial=`` the
  previous answer, alternating likewise) is timed in this process after
  ``COMPILE_AFTER + 2`` warm-up calls per start (its Newton kernels compiled to C). The C
  answers are checked against ``solve_equilibrium`` (coordinates and every point's pose
  within 1e-9) and every timed call's ``ok`` flag is counted (the one-increment export
  refuses a start from rest, as it should: only its warm starts are verified). Without a C
  compiler the C rows are skipped with the reason.

Times are medians of the repeats (>= 5 in full mode, 2 in ``--quick``; 10,000 C calls and
1,000 Python calls per kernel timing, fewer in ``--quick``).

Run: ``python benchmarks/startup.py [--quick] [--out DIR]``.
"""

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
from common import (
    REPO,
    Study,
    alternating,
    fmt_time,
    plot_path,
    pyplot,
    save_plot,
    study_main,
)

VALIDATE_TARGET = 0.5  # s, sc-casadi validate of the finger
RUN_TARGET = 1.0  # s, sc-casadi run --no-plots of the finger
FINGER = REPO / "scenarios" / "two-link-finger.yaml"
SWEEP = "force-deflection-sweep.yaml"
WARM_FACTOR = 0.95  # the warm-started kernel timings alternate load factors 1 and this
POSE_TOL = 1e-9  # C against Python: coordinates and point poses
# The exports timed: (label, sc-casadi export options, the starts whose answers are verified).
# The default solves from any start; one increment of 6 Newton steps is a controller's setting
# for a warm start (from rest its jump check refuses the answer, as it should: ok = 0).
EXPORTS = {
    "default": ("default export (16 increments x 4 Newton steps)", (), ("rest", "warm")),
    "controller": ("--substeps 1 --iterations 6", ("--substeps", "1", "--iterations", "6"),
                   ("warm",)),
}
HEAVY = ("casadi", "numpy", "scipy", "matplotlib", "yaml", "jsonschema", "platformdirs")


# -- fresh processes ----------------------------------------------------------------------
def _env(cache, bytecode=True):
    """The children's environment. Byte code as Python caches it by default (written in the
    untimed round, into a folder of the study: PYTHONPYCACHEPREFIX), whatever this shell's
    PYTHONDONTWRITEBYTECODE says; ``bytecode=False``: PYTHONDONTWRITEBYTECODE=1 and no
    prefix (the installed packages' .pyc files are read, the tree's modules compiled from
    their source each run unless it has .pyc files of its own)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in [env.get("PYTHONPATH")] if p])
    env["SC_CASADI_CACHE"] = str(cache)
    if bytecode:
        env["PYTHONPYCACHEPREFIX"] = str(Path(cache).parent / "pycache")
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    else:
        env.pop("PYTHONPYCACHEPREFIX", None)
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _process(cmd, cache, bytecode=True):
    """Wall time (s) of ``cmd`` in a fresh process, from start to exit; fails loudly."""
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=_env(cache, bytecode), capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} exited with {done.returncode}: "
                           f"{(done.stderr or done.stdout)[-2000:]}")
    return elapsed


def _libraries(folder):
    return sorted(p.name for p in Path(folder).glob("*.so")) if Path(folder).is_dir() else []


def _importtime(cmd, cache):
    """What ``cmd`` imports, from one run under ``python -X importtime``: the number of
    modules, the total import time (top-level entries) and each heavy package's (None when
    not imported)."""
    done = subprocess.run([cmd[0], "-X", "importtime", *cmd[1:]], env=_env(cache),
                          capture_output=True, text=True)
    total, count, packages = 0.0, 0, {}
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = line.split("|")
        count += 1
        if not name[1:].startswith(" "):  # top level: no nesting indent
            total += int(cumulative) * 1e-6
        if name.strip() in HEAVY:
            packages[name.strip()] = int(cumulative) * 1e-6
    return {"modules": count, "total": total,
            "packages": {k: packages.get(k) for k in HEAVY}}


def startup_rows(folder, repeats):
    """Item 1: the interpreter, the import, validate and run of the finger."""
    py, cache, out = sys.executable, folder / "cache-startup", folder / "out-finger"
    commands = [
        ("interpreter alone", "python -c pass", [py, "-c", "pass"], None),
        ("import sc_casadi", 'python -c "import sc_casadi"', [py, "-c", "import sc_casadi"],
         None),
        ("validate the finger", "sc-casadi validate scenarios/two-link-finger.yaml",
         [py, "-m", "sc_casadi", "validate", str(FINGER)], VALIDATE_TARGET),
        ("run the finger --no-plots",
         "sc-casadi run scenarios/two-link-finger.yaml --no-plots -q --out DIR",
         [py, "-m", "sc_casadi", "run", str(FINGER), "--no-plots", "-q", "--out", str(out)],
         RUN_TARGET),
        ("run the finger --no-plots, no byte-code cache",
         "the same with PYTHONDONTWRITEBYTECODE=1 (as this machine's shell sets it)",
         [py, "-m", "sc_casadi", "run", str(FINGER), "--no-plots", "-q", "--out", str(out)],
         None),
    ]
    times = {label: [] for label, *_ in commands}
    for round_ in range(repeats + 1):  # round 0 untimed (byte code, the OS's file cache)
        for label, _, cmd, _ in commands:
            dt = _process(cmd, cache, bytecode="no byte-code" not in label)
            if round_:
                times[label].append(dt)
    rows = []
    for label, shown, cmd, target in commands:
        med = statistics.median(times[label])
        rows.append({"case": label, "command": shown, "time": med, "times": times[label],
                     "min": min(times[label]), "target": target,
                     "met": None if target is None else med < target,
                     "imports": _importtime(cmd, cache)})
    results = json.loads((out / "results.json").read_text())
    return rows, {"libraries_compiled": _libraries(cache),
                  "finger_converged": bool(results["converged"])}


# -- the compile cache, cold and warm -----------------------------------------------------
def _sweep_file(folder, cases):
    text = (REPO / "scenarios" / SWEEP).read_text()
    edited = text.replace("num: 40}", f"num: {cases}}}")
    if edited == text:
        raise RuntimeError(f"scenarios/{SWEEP}: no 'num: 40}}' to replace (the file changed; "
                           "update benchmarks/startup.py's _sweep_file)")
    path = folder / SWEEP
    path.write_text(edited)
    return path


def _sweep_answers(out):
    """``(converged, path, fallback, tip curve)`` of a sweep run's results.json."""
    results = json.loads((out / "results.json").read_text())
    entry = results["analyses"][0]
    return (bool(results["converged"]), entry["solve_path"]["method"],
            len(entry["solve_path"]["fallback"]), json.dumps(entry["cases"], sort_keys=True))


def cache_rows(folder, cases, repeats):
    """Item 2: the sweep's run with an empty cache folder (cold) and a filled one (warm)."""
    path = _sweep_file(folder, cases)
    warm_cache = folder / "cache-sweep-warm"
    cold, warm, answers, libraries = [], [], set(), None
    for k in range(repeats):
        cache = warm_cache if k == 0 else folder / f"cache-sweep-cold-{k}"  # empty each time
        out = folder / f"out-sweep-cold-{k}"
        cold.append(_process([sys.executable, "-m", "sc_casadi", "run", str(path),
                              "--no-plots", "-q", "--out", str(out)], cache))
        answers.add(_sweep_answers(out))
        libraries = libraries or _libraries(cache)
        out = folder / f"out-sweep-warm-{k}"
        warm.append(_process([sys.executable, "-m", "sc_casadi", "run", str(path),
                              "--no-plots", "-q", "--out", str(out)], warm_cache))
        answers.add(_sweep_answers(out))
    if len(answers) != 1:
        raise RuntimeError(f"{SWEEP} with {cases} cases: the cold and warm runs' results.json "
                           "differ (" + "; ".join(str(a[:3]) for a in answers) + ")")
    ((converged, method, fallback, _),) = answers
    if not converged:
        raise RuntimeError(f"{SWEEP} with {cases} cases did not converge")
    return {"cases": cases, "cold": statistics.median(cold), "cold_times": cold,
            "warm": statistics.median(warm), "warm_times": warm, "method": method,
            "fallback": fallback, "libraries": libraries,
            "ratio": statistics.median(cold) / statistics.median(warm)}


# -- the exported C kernel ----------------------------------------------------------------
DRIVER = r"""
/* Times NAME_equilibrium from C: N calls from rest and N warm-started ones, each call
   timed with clock_gettime(CLOCK_MONOTONIC); prints JSON. Written by benchmarks/startup.py. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "NAME.h"

#define F(x) NAME_##x
#define MAX(a, b) ((a) > (b) ? (a) : (b))
#define SZ_ARG MAX(F(equilibrium_SZ_ARG), F(poses_SZ_ARG))
#define SZ_RES MAX(F(equilibrium_SZ_RES), F(poses_SZ_RES))
#define SZ_IW MAX(F(equilibrium_SZ_IW), F(poses_SZ_IW))
#define SZ_W MAX(F(equilibrium_SZ_W), F(poses_SZ_W))

static const double *arg[SZ_ARG];
static double *res[SZ_RES];
static casadi_int iw[SZ_IW + 1];
static double w[SZ_W + 1];
static double p[] = UPPER_PARAMETERS, base_loads[] = UPPER_LOADS, rest[] = UPPER_REST;
static double q[UPPER_NQ], gradient, pivot, jump, ok, iterations, warm = 1.0;

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int solve(const double *q0, const double *loads0, const double *loads) {
    arg[0] = q0; arg[1] = p; arg[2] = loads; arg[3] = loads0; arg[4] = &warm;
    res[0] = q; res[1] = &gradient; res[2] = &pivot; res[3] = &jump; res[4] = &ok;
    res[5] = &iterations;
    return F(equilibrium)(arg, res, iw, w, 0);
}

static void print_answer(const char *key, double factor) {
    double tip[3], frames[3 * UPPER_NFRAMES], points[3 * UPPER_NPOINTS + 1];
    arg[0] = q; arg[1] = p;
    res[0] = tip; res[1] = frames; res[2] = points;
    F(poses)(arg, res, iw, w, 0);
    printf("\"%s\": {\"factor\": %.17g, \"ok\": %g, \"q\": [", key, factor, ok);
    for (int i = 0; i < UPPER_NQ; i++) printf("%s%.17g", i ? ", " : "", q[i]);
    printf("], \"points\": [");
    for (int i = 0; i < 3 * UPPER_NPOINTS; i++) printf("%s%.17g", i ? ", " : "", points[i]);
    printf("]}");
}

static void print_times(const char *key, double *t, int n, int not_ok, int failed) {
    double sum = 0.0;
    for (int i = 0; i < n; i++) sum += t[i];
    qsort(t, n, sizeof(double), by_value);
    printf("\"%s\": {\"calls\": %d, \"median_ns\": %.6g, \"mean_ns\": %.6g, "
           "\"min_ns\": %.6g, \"not_ok\": %d, \"failed\": %d}",
           key, n, n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]), sum / n, t[0],
           not_ok, failed);
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 1000, warmup = argc > 2 ? atoi(argv[2]) : 50;
    n += n % 2;  /* even: the last warm call is at the full load */
    double factor = argc > 3 ? atof(argv[3]) : 0.95;
    double *t = malloc(sizeof(double) * (n > 0 ? n : 1));
    double q0[UPPER_NQ], loads[UPPER_NL + 1], before[UPPER_NL + 1], none[UPPER_NL + 1];
    int not_ok = 0, failed = 0;
    if (!t || n < 2) return 2;
    for (int i = 0; i < UPPER_NL; i++) { none[i] = 0.0; before[i] = base_loads[i]; }
    printf("{");
    /* from rest, at the scenario's loads */
    for (int k = -warmup; k < n; k++) {
        double t0 = now_ns();
        int status = solve(rest, none, base_loads);
        double t1 = now_ns();
        if (k >= 0) { t[k] = t1 - t0; failed += status != 0; not_ok += ok != 1.0; }
    }
    print_times("rest", t, n, not_ok, failed);
    printf(", ");
    print_answer("rest_answer", 1.0);
    /* warm-started from the previous answer, load factor alternating 1 and factor */
    for (int i = 0; i < UPPER_NQ; i++) q0[i] = q[i];
    not_ok = failed = 0;
    for (int k = -warmup; k < n; k++) {
        double lam = (k % 2 == 0) ? factor : 1.0;  /* the last call (k = n - 1, n even): 1 */
        for (int i = 0; i < UPPER_NL; i++) loads[i] = lam * base_loads[i];
        double t0 = now_ns();
        int status = solve(q0, before, loads);
        double t1 = now_ns();
        if (k >= 0) { t[k] = t1 - t0; failed += status != 0; not_ok += ok != 1.0; }
        for (int i = 0; i < UPPER_NQ; i++) q0[i] = q[i];
        for (int i = 0; i < UPPER_NL; i++) before[i] = loads[i];
        if (k == n - 2) { printf(", "); print_answer("warm_answer_factor", lam); }
    }
    printf(", ");
    print_answer("warm_answer_full", 1.0);
    printf(", ");
    print_times("warm", t, n, not_ok, failed);
    printf("}\n");
    free(t);
    return 0;
}
"""


def _compile(compiler, args, what):
    t0 = time.perf_counter()
    done = subprocess.run([*compiler, *map(str, args)], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"compiling {what} failed: {done.stderr[-2000:]}")
    return time.perf_counter() - t0


def build_export(folder, compiler, tag, options):
    """The finger exported with ``options`` into ``folder/export-<tag>`` and compiled at -O2
    with the driver: ``(driver program, facts)``."""
    from sc_casadi.solve.export import c_identifier

    export = folder / f"export-{tag}"
    t_export = _process([sys.executable, "-m", "sc_casadi", "export", str(FINGER), "--c",
                         str(export), *options], folder / "cache-export")
    name = c_identifier(FINGER.stem)  # the scenario's name is its file's stem
    if not (export / f"{name}.c").is_file():
        raise RuntimeError(f"sc-casadi export wrote {sorted(os.listdir(export))}, not {name}.c")
    (export / "driver.c").write_text(DRIVER.replace("UPPER", name.upper()).replace("NAME", name))
    obj = export / f"{name}.o"
    t_compile = _compile(compiler, ["-O2", "-std=c99", "-c", export / f"{name}.c", "-o", obj],
                         f"{name}.c")
    program = export / "driver"
    _compile(compiler, ["-O2", "-std=c99", "-Wall", "-Werror", "-I", export,
                        export / "driver.c", obj, "-lm", "-o", program], "the driver")
    return program, {"options": " ".join(options), "export_time": t_export,
                     "compile_time": t_compile, "compiler": " ".join(compiler),
                     "source_bytes": (export / f"{name}.c").stat().st_size}


def time_export(program, calls, warmup):
    """The driver's JSON: ``calls`` timed calls from rest and warm-started, and answers."""
    done = subprocess.run([str(program), str(calls), str(warmup), repr(WARM_FACTOR)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"the C driver {program} exited with {done.returncode}: "
                           f"{done.stderr[-2000:]}")
    return json.loads(done.stdout)


def _pose_error(c_answer, ref, chain):
    """Largest difference of the C answer's coordinates and point poses to ``ref``."""
    dq = float(np.max(np.abs(np.asarray(c_answer["q"]) - ref.q_vector)))
    pts = np.asarray(c_answer["points"]).reshape(-1, 3)
    dp = max(float(np.max(np.abs(pts[i] - (ref.points[nm].x, ref.points[nm].y,
                                           ref.points[nm].angle))))
             for i, nm in enumerate(chain.point_names))
    return max(dq, dp)


def python_kernel(cache, calls):
    """``solve_equilibrium`` of the finger in this process: from rest, and warm-started
    from the previous answer with the load factor alternating 1 and WARM_FACTOR."""
    from sc_casadi import solve_equilibrium
    from sc_casadi.scenario import load_scenario
    from sc_casadi.solve.newton import COMPILE_AFTER

    sc = load_scenario(FINGER)
    chain, loads = sc.chain, sc.loads
    before = len(_libraries(cache))
    turn = alternating(loads)  # no call repeats the last one's loads (common.NUDGE)
    for _ in range(COMPILE_AFTER + 2):  # the Newton kernel compiles on its COMPILE_AFTER-th
        ref = solve_equilibrium(chain, turn())
    after_rest = len(_libraries(cache))
    rest = []
    for _ in range(calls):
        t0 = time.perf_counter()
        res = solve_equilibrium(chain, turn())
        rest.append(time.perf_counter() - t0)
    ok_rest = bool(res.converged and res.stable)
    solver = res.solver.method
    warm, prev, ok_warm = [], ref, True
    for k in range(-(COMPILE_AFTER + 2), calls):  # the warm start's kernel compiled too
        lam = WARM_FACTOR if k % 2 == 0 else 1.0
        t0 = time.perf_counter()
        prev = solve_equilibrium(chain, loads, initial=prev.q, load_factor=lam)
        dt = time.perf_counter() - t0
        if k >= 0:
            warm.append(dt)
            ok_warm = ok_warm and bool(prev.converged and prev.stable)
    return {"rest": statistics.median(rest), "rest_times": rest, "warm": statistics.median(warm),
            "warm_times": warm, "ok_rest": ok_rest, "ok_warm": ok_warm, "solver": solver,
            "warm_solver": prev.solver.method, "kernel_compiled": after_rest > before,
            "warm_kernel_compiled": len(_libraries(cache)) > after_rest,
            "libraries": _libraries(cache),
            "warmup_calls": COMPILE_AFTER + 2, "chain": chain, "loads": loads}


def kernel_rows(folder, cache, c_calls, py_calls):
    """Item 3: the exported kernels from C against ``solve_equilibrium`` from Python.

    Returns ``(python, {tag: C timings}, why the C was skipped)``; raises if a C answer
    that should be verified is not ``ok`` or differs from ``solve_equilibrium``'s."""
    from sc_casadi import solve_equilibrium
    from sc_casadi.solve.compile import find_compiler

    py = python_kernel(cache, py_calls)
    chain, loads = py.pop("chain"), py.pop("loads")
    compiler = find_compiler()
    if compiler is None:
        return py, {}, "no C compiler ($CC, cc, gcc or clang) on this machine"
    full = solve_equilibrium(chain, loads)
    part = solve_equilibrium(chain, loads, load_factor=WARM_FACTOR)
    # The exports are built side by side (nothing is timed meanwhile), then timed in turn.
    with ThreadPoolExecutor(len(EXPORTS)) as pool:
        built = dict(zip(EXPORTS, pool.map(
            lambda tag: build_export(folder, compiler, tag, EXPORTS[tag][1]), EXPORTS)))
    kernels = {}
    for tag, (_, _, starts) in EXPORTS.items():
        program, c = built[tag]
        c.update(time_export(program, c_calls, max(50, c_calls // 20)))
        errors = {"warm at load factor 1": _pose_error(c["warm_answer_full"], full, chain),
                  f"warm at {WARM_FACTOR:g}": _pose_error(c["warm_answer_factor"], part,
                                                          chain)}
        if "rest" in starts or c["rest_answer"]["ok"] == 1.0:  # whatever says ok is checked
            errors["from rest"] = _pose_error(c["rest_answer"], full, chain)
        c["errors"], c["max_error"], c["verified_starts"] = errors, max(errors.values()), starts
        bad = [f"{k} {v:.2g}" for k, v in errors.items() if not v <= POSE_TOL]
        bad += [f"{s}: {c[s]['not_ok']} of {c[s]['calls']} calls not ok, {c[s]['failed']} "
                "failed" for s in starts if c[s]["not_ok"] or c[s]["failed"]]
        if bad:
            raise RuntimeError(f"the exported kernel ({tag}) does not give Python's verified "
                               f"answer (tolerance {POSE_TOL:g}): {'; '.join(bad)}")
        kernels[tag] = c
    return py, kernels, ""


# -- the study ----------------------------------------------------------------------------
def _met(flag):
    return "-" if flag is None else ("MET" if flag else "MISSED")


def run(quick=False, out=None):
    study = Study("startup", "Start-up: fresh processes, the compile cache, the exported kernel")
    repeats = 2 if quick else 7  # start-up rounds
    sweep_repeats = 2 if quick else 5  # cold and warm runs of the sweep (a cold one ~7 s)
    cases = 2000 if quick else 10_000
    c_calls, py_calls = (2000, 200) if quick else (10_000, 1000)
    with tempfile.TemporaryDirectory(prefix="sc_casadi_startup_") as tmp:
        folder = Path(tmp)
        old_cache = os.environ.get("SC_CASADI_CACHE")
        os.environ["SC_CASADI_CACHE"] = str(folder / "cache-python")  # this process's
        try:
            print("startup: fresh processes", flush=True)
            rows, finger = startup_rows(folder, repeats)
            print("startup: the compile cache, cold and warm", flush=True)
            sweep = cache_rows(folder, cases, sweep_repeats)
            print("startup: the exported kernel", flush=True)
            py, c, why = kernel_rows(folder, folder / "cache-python", c_calls, py_calls)
        finally:
            if old_cache is None:
                os.environ.pop("SC_CASADI_CACHE", None)
            else:
                os.environ["SC_CASADI_CACHE"] = old_cache
    study.data = {"startup": rows, "finger": finger, "cache": sweep, "python_kernel": py,
                  "c_kernel": c, "c_kernel_skipped": why, "repeats": repeats,
                  "sweep_repeats": sweep_repeats,
                  "targets": {"validate": VALIDATE_TARGET, "run": RUN_TARGET}}

    t = study.table("Start-up of a fresh process (wall time, start to exit)",
                    ["what", "command", "median", "min", "target", "", "modules imported",
                     "import time (-X importtime)", "casadi (cumulative)",
                     "numpy (cumulative)", "matplotlib (cumulative)"])
    for r in rows:
        imp = r["imports"]
        pk = imp["packages"]
        t.add(r["case"], f"`{r['command']}`", fmt_time(r["time"]), fmt_time(r["min"]),
              "-" if r["target"] is None else f"< {fmt_time(r['target'])}", _met(r["met"]),
              imp["modules"], fmt_time(imp["total"]),
              *("no" if pk[k] is None else fmt_time(pk[k]) for k in
                ("casadi", "numpy", "matplotlib")))
    t.notes += [
        f"Medians of {repeats} runs, round-robin over the commands after one untimed round; "
        "each a fresh `sys.executable` with this tree on PYTHONPATH. Byte code is cached as "
        "Python does by default (the untimed round writes it, into a folder of the study: "
        "PYTHONPYCACHEPREFIX), whether or not the shell sets PYTHONDONTWRITEBYTECODE; the "
        "'no byte-code cache' row sets it (the installed packages' .pyc files are read, "
        "sc_casadi's modules compiled from their source each run).",
        "The import columns come from one more run of each command under `python -X "
        "importtime` (which slows imports a little): the modules loaded, the import time of "
        "the top-level imports, and that of each heavy package including what it was the "
        "first to import (casadi's includes numpy where casadi came first; 'no': not "
        "imported).",
        f"The finger's run compiles no kernel: its cache folder holds "
        f"{len(finger['libraries_compiled'])} libraries afterwards; results.json converged: "
        f"{'yes' if finger['finger_converged'] else 'NO'}.",
    ]
    ct = study.table("The persistent compile cache: a sweep's run in a second process",
                     ["scenario", "cases", "path", "fallback", "cold (empty cache, median)",
                      "warm (filled cache, median)", "cold / warm", "libraries compiled"])
    ct.add(f"{SWEEP}, num: {cases}", f"{cases:,}", sweep["method"], sweep["fallback"],
           fmt_time(sweep["cold"]), fmt_time(sweep["warm"]), f"{sweep['ratio']:.2f}x",
           len(sweep["libraries"]))
    ct.notes += [
        f"`sc-casadi run --no-plots -q` of the sweep, {sweep_repeats} cold and "
        f"{sweep_repeats} warm runs "
        "alternating; cold: a fresh, empty SC_CASADI_CACHE folder each time (code generation "
        "and the C compiler); warm: the folder the first cold run filled (the libraries "
        "loaded, nothing compiled). Every run's results.json is the same.",
        "Libraries: " + (", ".join(sweep["libraries"]) or "none") + ".",
    ]
    kt = study.table("The exported equilibrium kernel of the finger, per solve",
                     ["export", "start", "C (-O2) median", "C mean", "C min",
                      "solve_equilibrium (Python) median", "Python / C", "C calls ok",
                      "compile (-O2)"])
    starts = {"rest": "from rest, scenario loads",
              "warm": f"warm: previous answer, load factor 1 / {WARM_FACTOR:g}"}
    if not c:
        kt.notes.append(f"C rows skipped: {why}.")
        for key, label in starts.items():
            kt.add("-", label, "skipped", "-", "-", fmt_time(py[key]), "-", "-", "-")
    for tag, (label, _, verified) in EXPORTS.items():
        ck = c.get(tag)
        for key in verified if ck else ():
            med = ck[key]["median_ns"] * 1e-9
            kt.add(label, starts[key], fmt_time(med), fmt_time(ck[key]["mean_ns"] * 1e-9),
                   fmt_time(ck[key]["min_ns"] * 1e-9), fmt_time(py[key]),
                   f"{py[key] / med:.1f}x", f"{ck[key]['calls'] - ck[key]['not_ok']} / "
                   f"{ck[key]['calls']}", fmt_time(ck["compile_time"]))
    kt.notes += [
        "C: `sc-casadi export scenarios/two-link-finger.yaml --c DIR [options]`, compiled at "
        "-O2 with a driver that times each call of `two_link_finger_equilibrium` with "
        "clock_gettime(CLOCK_MONOTONIC) (no Python in the number); "
        f"{c_calls:,} timed calls after {max(50, c_calls // 20)} untimed ones per start. Each "
        "increment of the kernel stops once a Newton step is below the tolerance, so a warm "
        "start takes about one step an increment; fewer increments make it cheaper still.",
        f"Python: `solve_equilibrium` on the same chain and loads (the verified result object "
        f"included), {py_calls:,} timed calls after {py['warmup_calls']} untimed ones per "
        f"start (its Newton kernels compiled to C: from rest "
        f"{'yes' if py['kernel_compiled'] else 'NO'}, warm "
        f"{'yes' if py['warm_kernel_compiled'] else 'NO'}; answered by {py['solver']}, warm "
        f"by {py['warm_solver']}); warm: `initial=` the previous answer.",
    ]
    if c:
        ctl = c.get("controller")
        kt.notes.append(
            "Checked: the C answers (the default export from rest and warm, the other warm; "
            "warm at both load factors) against `solve_equilibrium`, coordinates and every "
            "point's pose: largest difference "
            f"{max(k['max_error'] for k in c.values()):.1e} (tolerance {POSE_TOL:g}); every "
            "timed call of those starts ok. The two exports are generated and compiled side by "
            f"side (two jobs, nothing timed meanwhile): the default's export command "
            f"{fmt_time(c['default']['export_time'])}, writing "
            f"{c['default']['source_bytes'] / 1e6:.2f} MB of C; compiler "
            f"{c['default']['compiler']}.")
        if ctl:
            ok_rest = ctl["rest"]["calls"] - ctl["rest"]["not_ok"]
            kt.notes.append(
                f"{EXPORTS['controller'][0]} from rest: {ok_rest} of {ctl['rest']['calls']} "
                "calls ok" + (" (one increment from rest moves a frame more than the jump "
                              "check allows, so the flag refuses the answer; a controller "
                              "starts such a kernel warm)." if not ok_rest else
                              "; the last one's answer checked like the others."))

    by = {r["case"]: r for r in rows}
    val, fin = by["validate the finger"], by["run the finger --no-plots"]
    study.headlines.append(
        f"Fresh process: `sc-casadi validate` of the finger {fmt_time(val['time'])} (target "
        f"< {VALIDATE_TARGET:g} s {_met(val['met'])}), `sc-casadi run --no-plots` of the "
        f"finger {fmt_time(fin['time'])} (target < {RUN_TARGET:g} s {_met(fin['met'])}); "
        f"`import sc_casadi` {fmt_time(by['import sc_casadi']['time'])}, the interpreter "
        f"alone {fmt_time(by['interpreter alone']['time'])} (byte code cached, Python's "
        f"default; without it the run takes "
        f"{fmt_time(by['run the finger --no-plots, no byte-code cache']['time'])}).")
    if sweep["libraries"]:
        study.headlines.append(
            f"Compile cache: a {cases:,}-case sweep's `sc-casadi run --no-plots` takes "
            f"{fmt_time(sweep['cold'])} with an empty cache (compiling "
            f"{len(sweep['libraries'])} kernels) and {fmt_time(sweep['warm'])} with it "
            f"filled: the cache saves a second process {sweep['ratio']:.1f}x.")
    else:
        study.headlines.append(
            f"Compile cache not exercised: the {cases:,}-case sweep compiled no kernel (no "
            f"working C compiler: CasADi's virtual machine); its run took "
            f"{fmt_time(sweep['cold'])} / {fmt_time(sweep['warm'])}.")
    if c:
        d, ctl = c["default"], c.get("controller")
        rest_c, warm_c = d["rest"]["median_ns"] * 1e-9, d["warm"]["median_ns"] * 1e-9
        line = (f"Exported finger kernel from C (-O2): {fmt_time(rest_c)} per verified solve "
                f"from rest, {fmt_time(warm_c)} warm-started")
        if ctl:
            ctl_c = ctl["warm"]["median_ns"] * 1e-9
            line += f", {fmt_time(ctl_c)} warm with {EXPORTS['controller'][0]}"
        line += (f"; `solve_equilibrium` from Python {fmt_time(py['rest'])} from rest "
                 f"({py['rest'] / rest_c:.1f}x the C), {fmt_time(py['warm'])} warm-started ("
                 f"{py['warm'] / warm_c:.1f}x"
                 + (f", {py['warm'] / ctl_c:.1f}x the one-increment C" if ctl else "")
                 + f"); answers equal to {max(k['max_error'] for k in c.values()):.0e}.")
        study.headlines.append(line)
    else:
        study.headlines.append(f"Exported kernel not timed: {why}; `solve_equilibrium` from "
                               f"Python {fmt_time(py['rest'])} per solve from rest.")

    path = plot_path(out, "startup.png")
    if path:
        _plot(study, path, rows, sweep, py, c)
    return study


def _plot(study, path, rows, sweep, py, c):
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), gridspec_kw={"width_ratios": [4, 2, 3]})
    ax = axes[0]
    ax.barh(range(len(rows)), [r["time"] for r in rows], color="tab:blue")
    for i, r in enumerate(rows):
        if r["target"] is not None:
            ax.plot([r["target"]] * 2, [i - 0.4, i + 0.4], color="tab:red", lw=2)
    ax.set_yticks(range(len(rows)), [r["case"] for r in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("fresh process, wall time [s] (red: target)")
    ax = axes[1]
    ax.bar([0, 1], [sweep["cold"], sweep["warm"]], color=["tab:orange", "tab:green"])
    ax.set_xticks([0, 1], ["cold cache", "warm cache"])
    ax.set_ylabel(f"run --no-plots, {sweep['cases']:,}-case sweep [s]")
    ax = axes[2]
    labels, values, colors = [], [], []
    for key in ("rest", "warm"):
        labels += [f"Python\n{key}"]
        values += [py[key]]
        colors += ["tab:blue"]
        for tag, color in (("default", "tab:purple"), ("controller", "tab:pink")):
            if tag in c and key in EXPORTS[tag][2]:
                labels += [f"C {'16x4' if tag == 'default' else '1x6'}\n{key}"]
                values += [c[tag][key]["median_ns"] * 1e-9]
                colors += [color]
    us = [v * 1e6 for v in values]
    ax.bar(range(len(us)), us, color=colors)
    for i, v in enumerate(us):
        ax.text(i, v, f"{v:.3g}", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(range(len(us)), labels, fontsize=8)
    ax.set_yscale("log")
    ax.set_ylim(10 ** math.floor(math.log10(min(us))), 2 * max(us))
    ax.set_ylabel("finger equilibrium, per solve [us]")
    for a in axes:
        a.grid(True, axis="x" if a is axes[0] else "y", which="both", alpha=0.3)
    save_plot(study, fig, path)


def main(argv=None):
    study_main(run, argv, description=__doc__.splitlines()[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
