"""A/B of two source trees in one run: the same benchmarks, taking turns, one table of ratios.

Each tree runs in its own interpreter (its own virtualenv with the tree installed editable),
kept alive as a worker process that builds every case once (kernels compiled into a fresh
cache folder of its own, warm-up calls untimed), then times one block of a case whenever the
parent asks. The parent asks A and B in turn, case by case and round by round, swapping
which goes first every round, so both trees see the same machine: on a shared, loaded
machine the speed drifts by tens of percent within seconds, and only paired, interleaved
blocks survive that. Reported per case: the median over rounds of each tree's block median,
the median of the paired ratios new/base and their range, and the load average at each
round.

Cases (issue #26's "benchmarks not slower"):

* ``sc3_solve``: one verified ``solve_equilibrium`` of the SC-3 cantilever from rest,
  P L^2/EI = 5 (the README's headline; loads nudged by 1e-12 every other call as
  ``common.alternating`` does), a block of calls;
* ``finger_solve``: the same for the two-link tendon finger (tendon + pad force);
* ``batch_sweep``: ``BatchSolver.sweep`` of SC-3 over 10,000 load factors (compiled);
* ``batch_cold``: ``BatchSolver.solve`` of 10,000 independent cold starts;
* ``runner_sweep``: ``run_scenario`` of scenarios/force-deflection-sweep.yaml at 10,000 load
  factors (batch path, estimates included), in-process;
* ``runner_command``: the whole ``sc-casadi run --no-plots -q`` of that file, a fresh
  interpreter (start-up, imports, kernels from the disk cache, writing results.json);
* ``chain_1000``: a verified sparse ``solve_equilibrium`` of 1,000 SC-3 flexures in series
  (total length 1, EI 1, tip force (0, 2), ``benchmarks/scaling.py``'s chain);
* ``spatial_vm``: a verified ``solve_equilibrium`` of the spatial n = 4 cantilever (three
  fields of 4 terms) under F = EI/L^2 in plane from rest (``benchmarks/spatial.py``'s case,
  loads nudged), in CasADi's virtual machine: past ``OPTIMISE_AFTER`` calls (its graph
  merged), its kernels short of ``COMPILE_AFTER`` (9 rounds of 10 calls), where a solve's
  time is its exact Hessians';
* ``chain_1000_build``: that chain built anew (the in-memory caches cleared, the compiled
  kernels left in the disk cache, as ``scaling.py`` times its build) and solved once: the
  README's "chains of 1,000 flexures build and solve in under 4 s".

Every block also returns a check value (tip position, last coordinates) so the table shows
both trees computed the same answer.

Run::

    python benchmarks/ab.py --base /tmp/ab_base/.venv/bin/python [--new PYTHON] \\
        [--rounds 9] [--cases sc3_solve,chain_1000] [--quick] [--json FILE]
    python benchmarks/ab.py --base ... --cases chain_1000_build   # alone: it clears caches
    python benchmarks/ab.py --docs benchmarks/results/ab.json     # the docs block from runs

``--new`` defaults to this interpreter. Each interpreter must import its own tree's
``sc_casadi`` (the worker prints which file it imported).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


# -- the worker (runs inside each tree's interpreter) --------------------------------------
def _block(fn, reps):
    times, out = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def _tip(res, name="tip"):
    p = res.points[name]
    return [float(p.x), float(p.y)]


def _cases(quick):
    """name -> (setup() -> (call, check(result)), calls per block, unit of one call)."""
    import numpy as np

    import sc_casadi
    from sc_casadi import BatchSolver, Force, solve_equilibrium
    from sc_casadi.model.loads import load_values, with_values
    from sc_casadi.reference.studies import cantilever
    from sc_casadi.solve.newton import COMPILE_AFTER
    from sc_casadi.validation.paper import finger, finger_loads

    ncases = 2000 if quick else 10_000
    nchain = 100 if quick else 1000
    root = os.path.dirname(os.path.dirname(os.path.abspath(sc_casadi.__file__)))

    def alternating(loads):
        pair = (tuple(loads), tuple(with_values(loads, load_values(loads) * (1.0 + 1e-12))))
        state = [0]

        def next_loads():
            state[0] ^= 1
            return pair[state[0]]
        return next_loads

    def single(chain, loads, point):
        def setup():
            turn = alternating(loads)

            def call():
                return solve_equilibrium(chain, turn())
            for _ in range(COMPILE_AFTER + 2):  # the Newton kernel compiles on its 1000th
                call()
            return call, lambda r: _tip(r, point) + [bool(r.converged and r.stable)]
        return setup

    def batch_sweep():
        batch = BatchSolver(cantilever(n=3), [Force("tip", (0.0, 1.0))])
        factors = np.linspace(0.0, 5.0, ncases)
        batch.sweep(factors)

        def check(r):
            return [float(r.q[-1][0]), float(r.q[-1][-1]), int(r.fallback.sum()),
                    bool(r.converged.all() and r.stable.all())]
        return (lambda: batch.sweep(factors)), check

    def batch_cold():
        loads = [Force("tip", (0.0, 1.0))]
        batch = BatchSolver(cantilever(n=3), loads)
        values = np.linspace(0.0, 5.0, ncases)[:, None] * load_values(loads)[None, :]
        batch.solve(values)

        def check(r):
            return [float(r.q[-1][0]), float(r.q[-1][-1]), int(r.fallback.sum()),
                    bool(r.converged.all() and r.stable.all())]
        return (lambda: batch.solve(values)), check

    folder = tempfile.mkdtemp(prefix="sc_ab_scn_")
    sweep_path = os.path.join(folder, "force-deflection-sweep.yaml")

    def sweep_file():
        if not os.path.exists(sweep_path):
            with open(os.path.join(root, "scenarios", "force-deflection-sweep.yaml")) as f:
                text = f.read()
            assert "num: 40}" in text, "the sweep's load factors are no longer 'num: 40}'"
            with open(sweep_path, "w") as f:
                f.write(text.replace("num: 40}", f"num: {ncases}}}"))
        return sweep_path

    def runner_sweep():
        from sc_casadi.scenario import load_scenario, run_scenario

        sc = load_scenario(sweep_file())
        run_scenario(sc)

        def check(res):
            a = res.results["analyses"][0]
            return [float(a["curve"]["y"][-1]), a["solve_path"]["method"],
                    bool(res.results["converged"])]
        return (lambda: run_scenario(sc)), check

    def runner_command():
        out = os.path.join(folder, "out")
        cmd = [sys.executable, "-m", "sc_casadi", "run", sweep_file(), "--out", out,
               "--no-plots", "-q"]

        def call():
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                raise RuntimeError(done.stderr[-2000:])
            return done
        call()

        def check(_):
            with open(os.path.join(out, "results.json")) as f:
                res = json.load(f)
            return [float(res["analyses"][0]["curve"]["y"][-1])]
        return call, check

    def chain_1000():
        from sc_casadi import Chain, Flexure, Point

        N = nchain
        els = [Flexure(f"f{i}", length=1.0 / N, EI=1.0, n=3) for i in range(N)]
        chain = Chain(els, points={"tip": Point(f"f{N - 1}", (0.0, 0.0))})
        turn = alternating([Force("tip", (0.0, 2.0))])

        def call():
            return solve_equilibrium(chain, turn(), formulation="sparse")
        call()
        return call, lambda r: _tip(r) + [bool(r.converged and r.stable)]

    def spatial_vm():
        from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint
        from sc_casadi.solve.newton import OPTIMISE_AFTER

        # Built from the public names (not reference.studies.spatial_cantilever): the base
        # tree of an A/B may predate it.
        chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4)],
                             points={"tip": SpatialPoint("beam")})
        turn = alternating([SpatialForce("tip", (0.0, 1.0, 0.0))])

        def call():
            return solve_equilibrium(chain, turn())
        for _ in range(OPTIMISE_AFTER + 2):  # past the graph's merge, far from its compile
            call()

        def check(r):
            p = r.points["tip"]
            return [float(p.x), float(p.y), bool(r.converged and r.stable)]
        return call, check

    def chain_1000_build():
        from sc_casadi import Chain, Flexure, Point

        def call():
            sc_casadi.clear_caches()  # the in-memory caches; the compiled kernels stay on disk
            els = [Flexure(f"f{i}", length=1.0 / nchain, EI=1.0, n=3) for i in range(nchain)]
            chain = Chain(els, points={"tip": Point(f"f{nchain - 1}", (0.0, 0.0))})
            return solve_equilibrium(chain, [Force("tip", (0.0, 2.0))], formulation="sparse")
        call()
        return call, lambda r: _tip(r) + [bool(r.converged and r.stable)]

    return {
        "sc3_solve": (single(cantilever(n=3), [Force("tip", (0.0, 5.0))], "tip"),
                      50 if quick else 400, "one verified solve"),
        "finger_solve": (single(finger(), finger_loads(True), "pad"),
                         50 if quick else 200, "one solve"),
        "batch_sweep": (batch_sweep, 1 if quick else 3, f"{ncases} equilibria"),
        "batch_cold": (batch_cold, 1, f"{ncases} cold starts"),
        "runner_sweep": (runner_sweep, 1, f"run_scenario, {ncases} cases"),
        "runner_command": (runner_command, 1, f"whole command, {ncases} cases"),
        "chain_1000": (chain_1000, 1, f"one sparse solve, {nchain} flexures"),
        "chain_1000_build": (chain_1000_build, 1, f"build and first solve, {nchain} flexures"),
        "spatial_vm": (spatial_vm, 3 if quick else 10, "one verified solve"),
    }


def worker(quick):
    """Answer one JSON request a line: {"case": name} -> {"times": [...], "check": [...]}."""
    os.environ["SC_CASADI_CACHE"] = tempfile.mkdtemp(prefix="sc_ab_cache_")
    import sc_casadi

    cases, built = _cases(quick), {}
    print(json.dumps({"ready": sc_casadi.__file__}), flush=True)
    for line in sys.stdin:
        req = json.loads(line)
        name = req["case"]
        try:
            setup, reps, unit = cases[name]
            if name not in built:
                t0 = time.perf_counter()
                built[name] = setup()
                print(f"[{sc_casadi.__file__}] {name} built in "
                      f"{time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
            call, check = built[name]
            times, out = _block(call, reps)
            reply = {"times": times, "check": check(out),
                     "block": f"{unit} (median of {reps})" if reps > 1 else unit}
        except Exception as err:  # noqa: BLE001 - reported in the table, the run goes on
            reply = {"error": f"{type(err).__name__}: {err}"}
        print(json.dumps(reply), flush=True)


# -- the parent ---------------------------------------------------------------------------
class Tree:
    def __init__(self, label, python, quick):
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            env.setdefault(var, "1")
        self.label = label
        self.proc = subprocess.Popen(
            [python, os.path.abspath(__file__), "--worker"] + (["--quick"] if quick else []),
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env,
            cwd=tempfile.gettempdir())
        self.module = json.loads(self.proc.stdout.readline())["ready"]

    def ask(self, case):
        self.proc.stdin.write(json.dumps({"case": case}) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def _fmt(t):
    if t is None:
        return "-"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if t >= scale:
            return f"{t / scale:.3g} {unit}"
    return f"{t / 1e-9:.3g} ns"


def run(base, new, rounds, names, quick):
    trees = [Tree("base", base, quick), Tree("new", new, quick)]
    data = {n: {"base": [], "new": [], "ratio": [], "check": {}, "error": {}} for n in names}
    loads = []
    t_start = time.time()
    # Round 0 builds and warms every case in both trees (untimed).
    for name in names:
        for tree in trees:
            reply = tree.ask(name)
            if "error" in reply:
                data[name]["error"][tree.label] = reply["error"]
    for r in range(rounds):
        loads.append(round(os.getloadavg()[0], 2))
        order = trees if r % 2 == 0 else trees[::-1]
        for name in names:
            block = {}
            for tree in order:
                reply = tree.ask(name)
                if "error" in reply:
                    data[name]["error"][tree.label] = reply["error"]
                    continue
                block[tree.label] = statistics.median(reply["times"])
                data[name]["check"][tree.label] = reply["check"]
                data[name]["block"] = reply["block"]
                data[name][tree.label].append(block[tree.label])
            if len(block) == 2:
                data[name]["ratio"].append(block["new"] / block["base"])
        print(f"round {r + 1}/{rounds} done (load {loads[-1]})", file=sys.stderr, flush=True)
    loads.append(round(os.getloadavg()[0], 2))
    for tree in trees:
        tree.close()
    return {"base": trees[0].module, "new": trees[1].module, "rounds": rounds,
            "load_average_per_round": loads, "wall": time.time() - t_start, "cases": data}


def table(result):
    """One run's Markdown: which trees, how many rounds at what load, the table of ratios."""
    labels = result.get("labels") or {}
    lines = [f"base: {labels.get('base', result['base'])}; "
             f"new: {labels.get('new', result['new'])}; {result.get('date', '')}",
             f"{result['rounds']} interleaved rounds (order swapped every round), "
             f"{result['wall']:.0f} s; 1-minute load average at the start of each round "
             f"and at the end: {result['load_average_per_round']}"
             + (f" ({result['cores']} cores)" if result.get("cores") else ""), "",
             "| case | one block | base (median) | new (median) | new/base (median of "
             "paired rounds) | range of paired ratios | same answer |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, d in result["cases"].items():
        if d["error"]:
            lines.append(f"| {name} | {d.get('block', '')} | ERROR {d['error']} | | | | |")
            continue
        b, n = statistics.median(d["base"]), statistics.median(d["new"])
        rt = d["ratio"]
        cb, cn = d["check"].get("base"), d["check"].get("new")
        same = "yes" if cb == cn else f"base {cb} / new {cn}"
        lines.append(f"| {name} | {d['block']} | {_fmt(b)} | {_fmt(n)} | "
                     f"{statistics.median(rt):.3f} | {min(rt):.3f} - {max(rt):.3f} | {same} |")
    return "\n".join(lines)


DOCS = os.path.join(os.path.dirname(HERE), "docs", "performance.md")
BEGIN = "<!-- BEGIN GENERATED: ab (python benchmarks/ab.py --docs benchmarks/results/ab.json) -->"
END = "<!-- END GENERATED: ab -->"


def render_docs(path):
    """Rewrite docs/performance.md's A/B block from the runs stored in ``path`` (a JSON list
    of this script's ``--json`` results)."""
    with open(path) as f:
        runs = json.load(f)
    with open(DOCS) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{DOCS} has no block {BEGIN} ... {END}")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    body = "\n\n".join(table(r) for r in runs)
    with open(DOCS, "w") as f:
        f.write(f"{head}{BEGIN}\n\n{body}\n\n{END}{tail}")


CASES = ("sc3_solve", "finger_solve", "batch_sweep", "batch_cold", "runner_sweep",
         "runner_command", "chain_1000", "spatial_vm", "chain_1000_build")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--base", help="the base tree's interpreter")
    p.add_argument("--new", default=sys.executable, help="the new tree's interpreter")
    p.add_argument("--rounds", type=int, default=9)
    p.add_argument("--cases", default=",".join(CASES[:-1]),
                   help="comma-separated case names (default: all but chain_1000_build, which "
                   "runs alone)")
    p.add_argument("--quick", action="store_true", help="small sizes, a smoke run")
    p.add_argument("--json", help="write the raw timings here")
    p.add_argument("--labels", nargs=2, metavar=("BASE", "NEW"),
                   help="how the table names the two trees (default: their module paths)")
    p.add_argument("--docs", metavar="RUNS_JSON",
                   help="only rewrite docs/performance.md's A/B block from a JSON list of runs")
    args = p.parse_args(argv)
    if args.worker:
        worker(args.quick)
        return 0
    if args.docs:
        render_docs(args.docs)
        return 0
    if not args.base:
        p.error("--base PYTHON is required")
    names = [n for n in args.cases.split(",") if n]
    unknown = set(names) - set(CASES)
    if unknown:
        p.error(f"unknown cases {sorted(unknown)}; known: {', '.join(CASES)}")
    if "chain_1000_build" in names and len(names) > 1:
        p.error("chain_1000_build clears the caches every other case keeps: run it alone "
                "(--cases chain_1000_build)")
    result = run(args.base, args.new, args.rounds, names, args.quick)
    result["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    result["cores"] = os.cpu_count()
    if args.labels:
        result["labels"] = {"base": args.labels[0], "new": args.labels[1]}
    print(table(result))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
