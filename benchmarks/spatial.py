"""Spatial model speed: the verified solve against the planar one, batch sweeps, where the
spatial kernel's instructions come from and what each way of shrinking it measures, and the
continuum robot's backbone against a scipy shooting solve at equal accuracy.

* a spatial n = 4 cantilever (three fields of 4 terms, 12 coordinates) under an in-plane
  tip force, ``solve_equilibrium`` (Newton path, verified), against the planar SC-4
  cantilever under the same force: median time per solve over repeats taking turns between
  the two cases, the loads alternating by 1e-12 (``common.alternating``: no call repeats the
  last one's loads), and the ratio (target <= 5x);
* where each verified solve's time goes: every kernel call of the solve timed as it
  happens (the Newton path kernel, the answer ``sc_answer``), the rest (the verification's
  Python, the result built), and one Newton increment alone (its exact Hessian, Cholesky
  factor and step), the two cases taking turns;
* the same once the spatial kernels are compiled, on the shipped default path: a fresh
  disk cache, ``COMPILE_AFTER`` solves in the virtual machine, the last of which starts the
  compile of each kernel above ``COMPILE_MAX_INSTRUCTIONS`` (gcc run apart with
  ``LARGE_KERNEL_FLAGS``, no solve waiting), the wall time until both kernels switched to
  their libraries, then the profile above with them compiled, taking turns with the planar
  SC-4;
* ``BatchSolver.sweep`` of the spatial cantilever, in CasADi's virtual machine and compiled,
  each case started from the secant through the two answers before it (the spatial
  default) and from the last answer alone, the two taking turns: median over repeated
  sweeps, steps a case (Newton and chord steps: a case starts with chord steps on the last
  case's verdict factor, ``solve.batch.REUSE_FACTOR``), exact Hessians and chord steps a
  case (counted, ``solve.counting.counting_kernels``: Newton's steps and the verdict's
  Hessian), equilibria per second (target >= 50,000), and the ceiling on this machine: the
  SX instructions an equilibrium costs (its exact Hessians and chord steps, counted) times
  the instructions a second the compiled sweep ran,
  for n = 4 on 12 Magnus steps and for fewer terms and steps, each with its tip error
  against the shooting reference (what 50,000 a second would cost in accuracy);
* the instructions of the spatial kernel: the tip pose (12 Magnus steps), the gradient and
  the exact Hessian of the load potential, the Newton increment and the answer, against the
  planar SC-4's increment; and, measured here, each option for a smaller exact Hessian: common
  subexpressions (``casadi.cse`` of the Hessian, and of the work before it is
  differentiated), the Hessian as the Jacobian of the reverse-mode gradient, the pose's
  scheme (each row the Hessian's instructions and the tip's error against DOP853 on the
  tested bends): the exponential branch-free (A, B, C as Horner polynomials in theta^2, no
  ``if_else``, no sqrt, sin or cos), a fourth-order Magnus step and the commutator-free CF4
  on two Gauss points at 24 and 48 steps; the pose as MX calls of one SX Magnus-step
  Function (CasADi's AD on call nodes, evaluated and expanded), the chain rule through the
  step poses (its per-step local Hessians alone, a lower bound), fewer Magnus steps
  (instructions against the in-plane error the tests bound), and the compiled increment (gcc
  -O0 and -O1, build and call time against the virtual machine);
* the shipped continuum robot (scenarios/continuum-robot.yaml: its three tendons run
  straight from disk to disk) solved by the model at n = 1/2/2 and 2/3/3 per disk stretch,
  against ``sc_casadi.reference.rod.solve_tendon_rod`` (scipy shooting, the same routes)
  with its tolerances loosened until its tip error is no larger than the model's; times and
  their ratio, both errors against a tight shooting solution.

Run: ``python benchmarks/spatial.py [--quick] [--out DIR] [--options-from-last-run]
[--fresh-cache]``
(``--quick`` leaves out the options' measurements and the compiles;
``--options-from-last-run`` carries the options' rows over from ``results/spatial.json``,
the date of the run that measured them stated, instead of measuring them again;
``--fresh-cache`` builds the compiled solve's kernels in a fresh cache, timing the compile).
"""

import json
import os
import statistics
import subprocess
import tempfile
from pathlib import Path

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
import numpy as np
import spatial_docs
from common import (
    RESULTS,
    Study,
    alternating,
    fmt_time,
    repeat,
    study_main,
    sweeps_in_order,
    timed,
)

SOLVE_RATIO_TARGET = 5.0
# The compiled solves' ratio: blocks of calls taking turns (_ratio_blocks).
BLOCKS, BLOCK_CALLS = 20, 100
BATCH_TARGET = 50_000


def _cantilevers():
    from sc_casadi import Force, SpatialForce
    from sc_casadi.reference.studies import cantilever, spatial_cantilever

    spatial = spatial_cantilever()
    return ((f"planar SC-4 cantilever ({cantilever(n=4).nq} coordinates)", cantilever(n=4),
             [Force("tip", (0.0, 1.0))]),
            ("spatial n = 4 cantilever (12 coordinates)", spatial,
             [SpatialForce("tip", (0.0, 1.0, 0.0))]))


def _solve_rows(repeats):
    """Median verified solve of each cantilever, the two taking turns call by call."""
    from sc_casadi import solve_equilibrium

    cases = _cantilevers()
    rows, turns = [], []
    for label, chain, loads in cases:
        build, first = timed(solve_equilibrium, chain, loads)
        nxt = alternating(loads)
        for _ in range(3):  # warm-up
            solve_equilibrium(chain, nxt())
        rows.append({"case": label, "build": build, "first_ok": bool(first.converged),
                     "times": []})
        turns.append((chain, nxt))
    for _ in range(repeats):
        for row, (chain, nxt) in zip(rows, turns):
            dt, res = timed(solve_equilibrium, chain, nxt())
            row["times"].append(dt)
            row["ok"] = bool(res.converged and res.stable and row["first_ok"])
            row["method"], row["y"] = res.solver.method, res.points["tip"].y
            row["iterations"] = res.solver.iterations
    for row in rows:
        row["time"] = statistics.median(row["times"])
    return rows


def _profile_rows(repeats):
    """Where a verified solve's time goes, for each cantilever (the two taking turns call by
    call, the loads alternating): every kernel call of the solve timed as it happens
    (``solve.newton.Kernel.__call__`` wrapped: the Newton path kernel, the one-load kernel,
    the answer ``sc_answer``), the rest of the solve (the verification's Python, the result
    built) as the solve's time less theirs; and, to split the path kernel, one Newton
    increment (``problem.increment``: the exact Hessian, its Cholesky factor and the step)
    and the motion check's frames (``sc_frames``), each called alone at the answer through
    a ``Kernel`` of its own. Medians over ``repeats`` solves, each kernel's and the rest's
    taken per solve (a difference of medians is not the median of the differences: on a
    loaded machine it is off by the spread of the solves)."""
    import time

    from sc_casadi import solve_equilibrium
    from sc_casadi.model.loads import load_values
    from sc_casadi.solve import newton as newton_module
    from sc_casadi.solve.formulation import problem_for

    spent = {}
    original = newton_module.Kernel.__call__

    def timed_call(self, *args):
        start = time.perf_counter()
        try:
            return original(self, *args)
        finally:
            name = self.function.name()
            spent[name] = spent.get(name, 0.0) + time.perf_counter() - start

    cases = _cantilevers()
    rows, turns = [], []
    for label, chain, loads in cases:
        nxt = alternating(loads)
        for _ in range(3):  # warm-up (builds every kernel)
            res = solve_equilibrium(chain, nxt())
        problem = problem_for(chain, loads)
        frames, _ = problem.motion_functions()
        p, lv = chain.parameters(), load_values(loads)
        increment = newton_module.Kernel(problem.increment, compile_after=0)
        motion = newton_module.Kernel(frames, compile_after=0)
        rows.append({"case": label, "solves": [], "rests": [], "kernels": {}, "increment": [],
                     "frames": [], "iterations": res.solver.iterations,
                     "increment_instructions": problem.increment.n_instructions()})
        turns.append((chain, nxt, increment, motion, res.q_vector, p, lv))
    newton_module.Kernel.__call__ = timed_call
    try:
        for _ in range(repeats):
            for row, (chain, nxt, increment, motion, q, p, lv) in zip(rows, turns):
                spent.clear()
                t0 = time.perf_counter()
                res = solve_equilibrium(chain, nxt())
                row["solves"].append(time.perf_counter() - t0)
                row["rests"].append(row["solves"][-1] - sum(spent.values()))
                for name, dt in spent.items():
                    row["kernels"].setdefault(name, []).append(dt)
                row["iterations"] = res.solver.iterations
                spent.clear()
                increment(q, p, lv)
                motion(q, p)
                row["increment"].append(spent[increment.function.name()])
                row["frames"].append(spent[motion.function.name()])
    finally:
        newton_module.Kernel.__call__ = original
    out = []
    for row in rows:
        solve = statistics.median(row["solves"])
        kernels = {name: statistics.median(ts + [0.0] * (len(row["solves"]) - len(ts)))
                   for name, ts in row["kernels"].items()}
        out.append({"case": row["case"], "solve": solve, "kernels": kernels,
                    "rest": statistics.median(row["rests"]),
                    "increment": statistics.median(row["increment"]),
                    "frames": statistics.median(row["frames"]),
                    "iterations": row["iterations"],
                    "increment_instructions": row["increment_instructions"]})
    return out


def _ratio_blocks(planar, pnext, spatial, snext, blocks=BLOCKS, per=BLOCK_CALLS):
    """The two verified solves taking turns call by call, ``blocks`` blocks of ``per`` calls
    each (some seconds in all: this machine's speed changes every few seconds, and on a
    loaded machine a 1 ms solve is descheduled more often than a 0.2 ms one; the compiled
    spatial path kernel itself took the same time alone, inside a solve and right after a
    planar solve, so its 2.7 MB of code is not what slows it): the medians over all calls,
    each block's ratio of medians, for their median and range, and the 10th percentiles
    of all calls."""
    from sc_casadi import solve_equilibrium

    times, ratios = {"planar": [], "spatial": []}, []
    for _ in range(blocks):
        block = {"planar": [], "spatial": []}
        for _ in range(per):
            for name, chain, nxt in (("planar", planar, pnext), ("spatial", spatial, snext)):
                dt, _ = timed(solve_equilibrium, chain, nxt())
                block[name].append(dt)
        for name in times:
            times[name] += block[name]
        ratios.append(statistics.median(block["spatial"]) / statistics.median(block["planar"]))
    return {"planar": statistics.median(times["planar"]),
            "spatial": statistics.median(times["spatial"]),
            # the 10th percentiles: a solve's own time, least of what else runs added (a
            # 1 ms solve is descheduled more often than a 0.2 ms one on a loaded machine)
            "planar_q10": float(np.percentile(times["planar"], 10)),
            "spatial_q10": float(np.percentile(times["spatial"], 10)),
            "ratio_median": statistics.median(ratios), "ratio_low": min(ratios),
            "ratio_high": max(ratios), "blocks": blocks, "per": per}


def _compiled_solve_rows(repeats):
    """The verified solve of the spatial cantilever on the shipped default path once its
    kernels are compiled: the user's disk cache (``--fresh-cache``: a fresh, temporary
    one, so the compile is timed), ``COMPILE_AFTER`` solves in the
    virtual machine (the last starts the compile of each kernel above
    ``COMPILE_MAX_INSTRUCTIONS``, its C generated on the solve's thread and gcc run apart
    with ``LARGE_KERNEL_FLAGS``), the wall time until every kernel has switched to its
    library (``Kernel.wait``), then :func:`_profile_rows` with the kernels compiled (the
    planar SC-4 taking turns, solved ``COMPILE_AFTER`` + 1 times first, so its kernels are
    compiled too: both on the path a user's solves take from the ``COMPILE_AFTER``-th on);
    and the compiled path kernel called at its own answer (its increments one Newton step
    each: what a step costs in it, call overhead shared). One row."""
    import os
    import time

    import sc_casadi.solve.compile as compile_module
    import sc_casadi.solve.newton as newton_module
    from sc_casadi import solve_equilibrium
    from sc_casadi.cache import clear_caches

    (_, planar, ploads), (_, spatial, sloads) = _cantilevers()
    saved = os.environ.get(compile_module.ENV)
    seen = {}
    original = newton_module.Kernel.__call__

    def noted(self, *args):
        seen[self.function.name()] = self
        return original(self, *args)

    try:
        with tempfile.TemporaryDirectory() as tmp:
            if FRESH_CACHE:
                os.environ[compile_module.ENV] = tmp
            clear_caches()
            pnext = alternating(ploads)
            for _ in range(newton_module.COMPILE_AFTER + 1):  # the planar kernels compile
                solve_equilibrium(planar, pnext())
            nxt = alternating(sloads)
            newton_module.Kernel.__call__ = noted
            try:
                for _ in range(newton_module.COMPILE_AFTER - 1):
                    solve_equilibrium(spatial, nxt())
                start = time.perf_counter()
                trigger, _ = timed(solve_equilibrium, spatial, nxt())  # starts the compiles
            finally:
                newton_module.Kernel.__call__ = original
            compiled = {name: kernel.wait() for name, kernel in seen.items()}
            took = time.perf_counter() - start
            profile = _profile_rows(repeats)
            blocks = _ratio_blocks(planar, pnext, spatial, nxt)
            res = solve_equilibrium(spatial, nxt())
            path = seen.get("sc_newton_path_8x10")
            at_answer = None
            if path is not None and path.compiled:
                lv = np.asarray(sloads[0].values(), dtype=float)
                args = (res.q_vector, spatial.parameters(), lv, lv, 0.0)
                args += (1.0,) * (path.function.n_in() - len(args))  # scale: the answer
                med, _, out = repeat(lambda: path(*args), repeats=repeats, warmup=2)
                at_answer = {"time": med, "steps": int(out[2][0])}
            row = {"flags": " ".join(newton_module.LARGE_KERNEL_FLAGS), "compiled": compiled,
                   "fresh_cache": FRESH_CACHE, "at_answer": at_answer,
                   "trigger": trigger, "compile": took, "profile": profile,
                   "time": blocks["spatial"], "planar": blocks["planar"],
                   "blocks": blocks,
                   "ok": bool(res.converged and res.stable), "y": float(res.points["tip"].y)}
    finally:
        if saved is None:
            os.environ.pop(compile_module.ENV, None)
        else:
            os.environ[compile_module.ENV] = saved
        clear_caches()
    return [row]


def _first_increment_rows(repeats):
    """The spatial cantilever solved from rest by its path kernel (``FIRST_INCREMENTS``
    increments first, the ``SUBSTEPS`` ones where those fail: the shipped path of a step
    above ``HEAVY_STEP_INSTRUCTIONS``) against the ``SUBSTEPS`` increments alone (the
    kernel every step had before), both carrying the answer, in the VM, the two taking
    turns: steps (Newton's and chord steps, as the shipped path takes them), median call
    time and the largest difference of the answers, for tip loads that turn the tip from
    0.15 to 1.2 rad; and, counted (:mod:`sc_casadi.solve.counting`), the exact Hessians and
    chord steps of the 2-first path, against the Hessians of Newton alone."""
    from sc_casadi import SpatialForce
    from sc_casadi.solve import newton as newton_module
    from sc_casadi.solve.counting import counted
    from sc_casadi.solve.formulation import problem_for

    (_, _, _), (_, spatial, sloads) = _cantilevers()
    problem = problem_for(spatial, sloads)
    frames, length = problem.motion_functions()
    step, answer = problem.step_and_answer
    kernels = {first: newton_module.Kernel(
        newton_module.newton_path(step, problem.nq, frames, length, answer=answer,
                                  first=first, chord=problem.chord), compile_after=0)
        for first in (0, newton_module.FIRST_INCREMENTS)}

    def hessians(force, chord):
        """Exact Hessians and chord steps of the 2-first path from rest (counted, untimed)."""
        steps, counted_step = counted(problem.increment)
        chords, counted_chord = counted(problem.chord)
        kernel = newton_module.newton_path(counted_step, problem.nq, frames, length,
                                           first=newton_module.FIRST_INCREMENTS,
                                           chord=counted_chord if chord else None)
        lv = np.asarray(SpatialForce("tip", force).values(), dtype=float)
        kernel(q0, p, 0 * lv, lv, 1.0)
        return steps.calls, chords.calls
    p, q0 = spatial.parameters(), spatial.rest()
    rows = []
    for force in ((0.0, 0.3, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.4), (0.0, 2.0, 0.0),
                  (0.0, 3.0, 1.0), (0.0, 6.0, 0.0)):
        lv = np.asarray(SpatialForce("tip", force).values(), dtype=float)
        row = {"force": force, "times": {0: [], newton_module.FIRST_INCREMENTS: []}}
        for _ in range(repeats):
            for first, kernel in kernels.items():
                dt, out = timed(kernel, q0, p, 0 * lv, lv, 1.0, 1.0)
                row["times"][first].append(dt)
                row[first] = out
        old, new = row.pop(0), row.pop(newton_module.FIRST_INCREMENTS)
        times = row.pop("times")
        (hess, chords), (newton_alone, _) = hessians(force, True), hessians(force, False)
        rows.append({"force": force, "old_steps": int(old[2][0]), "new_steps": int(new[2][0]),
                     "hessians": hess, "chords": chords, "newton_hessians": newton_alone,
                     "old_time": statistics.median(times[0]),
                     "new_time": statistics.median(times[newton_module.FIRST_INCREMENTS]),
                     "motion": float(new[3][0]),
                     "ok": bool(old[1][0] > 0.5 and new[1][0] > 0.5),
                     "difference": float(np.max(np.abs(old[0] - new[0])))})
    return rows


def _batch_rows(cases, repeats, compile=False):
    """Sweeps of ``cases`` load factors of the spatial cantilever, with the secant predictor
    (the spatial default, ``BatchSolver(predictor=None)``) and without (each case from the
    last answer alone), the two taking turns sweep by sweep: medians of ``repeats`` sweeps
    each (the first sweep, which builds the kernel, and compiles it with ``compile`` where
    the disk cache lacks it, timed apart), the steps a case took (Newton and chord steps:
    the kernel's count, ``BatchResult.steps``), the exact Hessians and chord steps a case
    (:func:`_counted_per_case`) and the largest difference of the two sweeps' answers."""
    from sc_casadi import BatchSolver, SpatialForce
    from sc_casadi.reference.studies import spatial_cantilever

    chain = spatial_cantilever()
    loads = [SpatialForce("tip", (0.0, 1.0, 0.5))]
    factors = np.linspace(0.0, 1.0, cases)
    rows, sweeps = [], []
    for predictor in (True, False):
        batch = BatchSolver(chain, loads, compile=compile, predictor=predictor)
        build, res = timed(batch.sweep, factors)
        rows.append({"cases": cases, "predictor": predictor, "build": build, "times": [],
                     "backend": batch.backend, "steps": float(np.mean(res.steps)),
                     "q": res.q})
        sweeps.append(batch)
    for _ in range(repeats):
        for row, batch in zip(rows, sweeps):
            dt, res = timed(batch.sweep, factors)
            row["times"].append(dt)
            row["ok"] = bool(res.converged.all() and res.stable.all())
            row["fallback"] = int(res.fallback.sum())
    difference = float(np.abs(rows[0].pop("q") - rows[1].pop("q")).max())
    for row in rows:
        row["time"] = statistics.median(row["times"])
        row["eq_per_s"] = cases / row["time"]
        row["difference"] = difference
        row["hessians"], row["chords"] = _counted_per_case(chain, loads, factors,
                                                           row["predictor"])
    return rows


def _counted_per_case(chain, loads, factors, predictor):
    """``(exact Hessians, chord steps)`` a case of the sweep over ``factors``: the sweep run
    again in the virtual machine with its increment, verdict and chord step counted
    (``solve.counting.counting_kernels``; untimed), over the columns of its mapped calls
    (a power of two: a padding column repeats the last case and costs its verdict)."""
    import sc_casadi.solve.batch as batch_module
    from sc_casadi import BatchSolver
    from sc_casadi.solve.counting import counting_kernels

    # in order, one segment (a segmented sweep adds its segments' starts from rest and
    # their overlaps: some 0.03 Hessians a case at 2,048 cases)
    with counting_kernels(batch_module) as tally, sweeps_in_order():
        BatchSolver(chain, loads, compile=False, predictor=predictor).sweep(factors)
    chunk = batch_module._chunk(factors.size, False, "secant")
    columns = -(-factors.size // chunk) * chunk
    hessians = sum(tally.calls(name) for name in ("sc_newton_step", "sc_verdict",
                                                  "sc_verdict_factor"))
    return hessians / columns, tally.calls("sc_chord_step") / columns


def _bound_rows(batch, counts):
    """The batch sweep's ceiling on this machine (lead (d)): SX instructions an equilibrium
    costs (its Newton steps' increments and the compiled verdict, each an exact Hessian)
    times the instructions a second the compiled sweep ran, for the n = 4 model as built
    and for fewer terms and Magnus steps, each with its tip error at the sweep's last load
    against the shooting reference (``reference.rod.solve_rod``): what 50,000 equilibria a
    second would cost in accuracy."""
    from sc_casadi import (
        SpatialChain,
        SpatialFlexure,
        SpatialForce,
        SpatialPoint,
        solve_equilibrium,
    )
    from sc_casadi.reference.rod import solve_rod
    from sc_casadi.solve.batch import _carries, _shared
    from sc_casadi.solve.formulation import problem_for
    from sc_casadi.solve.newton import code_instructions

    compiled = [r for r in batch if r["backend"] == "compiled" and r["predictor"]]
    if not compiled:
        return []
    row = compiled[0]
    hessians, chords = row["hessians"], row["chords"]
    # what the sweep ran: each Newton step and verdict a call of the merged sc_step_verdict,
    # and its chord steps
    rate = (hessians * counts["shared"] + chords * counts["chord"]) * row["eq_per_s"]
    force = (0.0, 1.0, 0.5)
    exact = solve_rod(1.0, (1.0, 1.0, 1.0), force=force).tip
    out = []
    for n, magnus in ((4, 12), (4, 6), (3, 6), (2, 4), (2, 2), (1, 2), (1, 1)):
        chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=n, steps=magnus)],
                             points={"tip": SpatialPoint("beam")})
        loads = [SpatialForce("tip", force)]
        problem = problem_for(chain, loads, hessian=True)
        # the same counts a case, of the functions a compiled sweep's case calls (its step
        # and verdict, merged into one where large: every call then costs the merged
        # function); where a chord does not pay, Newton's steps for the chords
        step, verdict = _shared(problem, _carries(problem))
        both = code_instructions(step, verdict)
        if both < code_instructions(step) + code_instructions(verdict):  # one merged callee
            size = hessians * both
        else:
            size = (hessians - 1) * code_instructions(step) + code_instructions(verdict)
        chord = problem.chord or problem.increment
        size += chords * chord.n_instructions()
        res = solve_equilibrium(chain, loads)
        err = float(np.abs(res.points["tip"].position - exact).max())
        out.append({"n": n, "steps": magnus, "instructions": size, "bound": rate / size,
                    "error": err, "ok": bool(res.converged and res.stable)})
    return [{"rate": rate, "steps_per_case": row["steps"], "hessians": hessians,
             "chords": chords, "rows": out}]


def _spatial_model(steps=None):
    from sc_casadi import SpatialChain, SpatialFlexure, SpatialPoint

    kw = {} if steps is None else {"steps": steps}
    f = SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4, **kw)
    chain = SpatialChain([f], points={"tip": SpatialPoint("beam")})
    return f, chain, chain.model()


def _tip_hessian(model, plain=False):
    """``(pose, gradient, Hessian)`` Functions of the tip force's work ``-F . p_tip``: the
    Hessian as built (the chain rule through the Magnus steps,
    ``model.spatial_derivatives``), or with ``plain`` ``casadi.hessian`` of the whole pose
    (the earlier build), each with the reverse-mode gradient."""
    import casadi as ca

    from sc_casadi.model.spatial_derivatives import force_work_derivatives

    rot, pos = model.points["tip"]
    force = ca.SX.sym("F", 3)
    work = -ca.dot(force, pos)
    hess, grad = ca.hessian(work, model.q)
    if not plain:
        hess = -force_work_derivatives(model, [("tip", force)])[1]
    ins = [model.q, model.p, force]
    return (ca.Function("pose", [model.q, model.p], [pos, rot]),
            ca.Function("gradient", ins, [grad]), ca.Function("hessian", ins, [hess, grad]))


def _instruction_rows():
    """Where the spatial kernel's SX instructions come from (the n = 4 cantilever)."""
    import casadi as ca

    from sc_casadi.model.spatial import DEFAULT_STEPS, magnus_step
    from sc_casadi.solve.formulation import problem_for

    f, chain, model = _spatial_model()
    pose, grad, hess = _tip_hessian(model)
    u = [ca.SX.sym(f"u{i}", 3) for i in range(3)]
    h = ca.SX.sym("h")
    step = ca.Function("step", [*u, h], list(magnus_step(*u, h)))
    (_, planar, ploads), (_, spatial, sloads) = _cantilevers()
    inc_s = problem_for(spatial, sloads).increment
    inc_p = problem_for(planar, ploads).increment
    verdict = problem_for(spatial, sloads).answer_verdict
    shared = _shared_rows(spatial, sloads)
    return [
        {"what": "one Magnus step's pose (exp of the 6th-order Omega)",
         "instructions": step.n_instructions()},
        {"what": f"tip pose ({DEFAULT_STEPS} steps, Legendre series, products)",
         "instructions": pose.n_instructions()},
        {"what": "gradient of the tip force's work", "instructions": grad.n_instructions()},
        {"what": "exact Hessian (and gradient) of that work, as built: the chain rule "
                 "through the steps", "instructions": hess.n_instructions()},
        {"what": "the same by casadi.hessian of the whole pose (the earlier build)",
         "instructions": _tip_hessian(model, plain=True)[2].n_instructions()},
        {"what": "Newton increment (Hessian, Cholesky, step)", "instructions":
         inc_s.n_instructions()},
        {"what": "compiled verdict (relative gradient, definiteness pivot)",
         "instructions": verdict.n_instructions()},
        {"what": "chord step (the gradient, two triangular solves on a factor)",
         "instructions": problem_for(spatial, sloads).chord.n_instructions()},
        {"what": "planar SC-4 Newton increment, for comparison",
         "instructions": inc_p.n_instructions()},
        *shared,
    ]


def _shared_rows(chain, loads):
    """The compiled sweep kernel's step and verdict: apart (two exact Hessians) and as calls
    of one merged function (``solve.batch``'s ``sc_step_verdict``), instructions and C."""
    import casadi as ca

    from sc_casadi.solve.batch import _shared
    from sc_casadi.solve.formulation import problem_for
    from sc_casadi.solve.newton import code_instructions, with_common_subexpressions

    problem = problem_for(chain, loads, hessian=True)
    apart = (with_common_subexpressions(problem.increment),
             with_common_subexpressions(problem.answer_verdict))
    rows = []
    for what, pair in (("sweep kernel's increment and verdict apart", apart),
                       ("the same as calls of one merged sc_step_verdict", _shared(problem))):
        cg = ca.CodeGenerator("kernel.c", {"with_header": False})
        for f in pair:
            cg.add(f)
        rows.append({"what": f"{what} ({len(cg.dump()) / 1e6:.1f} MB of C)",
                     "instructions": code_instructions(*pair)})
    return rows


def _compile_time(function, flags):
    """``(seconds to compile, seconds per call)`` of ``function`` as C, built in a fresh
    folder with ``flags`` (no cache: the build is timed), or None without a compiler."""
    import casadi as ca

    from sc_casadi.solve.compile import find_compiler

    compiler = find_compiler()
    if compiler is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "kernel.c"
        cg = ca.CodeGenerator("kernel.c", {"with_header": False})
        cg.add(function)
        src.write_text(cg.dump())
        lib = Path(tmp) / "kernel.so"
        build, done = timed(subprocess.run, [*compiler, *flags, "-shared", "-fPIC", str(src),
                                             "-o", str(lib), "-lm"], capture_output=True)
        if done.returncode != 0:
            return None
        fast = ca.external(function.name(), str(lib))
        return build, _call_time(fast), src.stat().st_size


def _call_time(function, repeats=15):
    rng = np.random.default_rng(0)
    args = [rng.uniform(0.0, 0.3, function.nnz_in(i)) for i in range(function.n_in())]
    med, _, _ = repeat(lambda: function(*args), repeats=repeats, warmup=2)
    return med


def _horner_coefficients(terms):
    """``(A, B, C)`` of the SE(3) exponential as Horner polynomials in :math:`\\theta^2`,
    ``terms`` Taylor terms each (:math:`A = \\sum_k (-1)^k \\theta^{2k}/(2k+1)!`, B and C
    from (2k+2)! and (2k+3)!): entire functions, no branch, no sqrt, sin or cos."""
    import math

    tables = [[(-1) ** k / math.factorial(2 * k + j) for k in range(terms)] for j in (1, 2, 3)]

    def horner(t2, coef):
        acc = coef[-1]
        for c in reversed(coef[:-1]):
            acc = c + t2 * acc
        return acc

    return lambda t2: tuple(horner(t2, coef) for coef in tables)


def _horner_deviation(coefficients, bound):
    """Largest deviation of ``coefficients`` from the closed forms (``se3.exp_coefficients``)
    over :math:`0.1 \\le \\theta \\le` ``bound``, each coefficient's times its factor
    in the exponential (A theta, B theta^2, C theta^2: the pose entries' error)."""
    from sc_casadi.model.se3 import exp_coefficients

    worst = 0.0
    for t in np.linspace(0.1, bound, 400):
        got, ref = coefficients(t * t), exp_coefficients(t * t)
        worst = max(worst, *(abs(g - r) * t ** k for g, r, k in zip(got, ref, (1, 2, 2))))
    return worst


def _gauss2_steps():
    """Two fourth-order schemes on the two Gauss points :math:`1/2 \\mp \\sqrt3/6` of a
    step, for :math:`g' = g\\hat\\xi`: Magnus, :math:`\\Omega = h(\\xi_1 + \\xi_2)/2
    + \\sqrt3 h^2 [\\xi_1, \\xi_2]/12` (one bracket, one exponential), and the
    commutator-free CF4 of Blanes and Moan, :math:`\\exp(h(\\beta\\xi_1 +
    \\beta'\\xi_2))\\exp(h(\\beta'\\xi_1 + \\beta\\xi_2))`,
    :math:`\\beta = 1/4 + \\sqrt3/6`, :math:`\\beta' = 1/4 - \\sqrt3/6` (no bracket,
    two exponentials). Returns ``(nodes, magnus4, cf4)``."""
    import math

    import casadi as ca

    from sc_casadi.model.se3 import bracket, compose3, exp_se3

    e1, r3 = ca.DM([1.0, 0.0, 0.0]), math.sqrt(3)
    a, b = 0.25 + r3 / 6, 0.25 - r3 / 6

    def magnus4(u1, u2, h):
        br = bracket((u1, e1), (u2, e1))
        return exp_se3(h / 2 * (u1 + u2) + r3 / 12 * h * h * br[0], h * e1 + r3 / 12 * h * h
                       * br[1])

    def cf4(u1, u2, h):
        return compose3(exp_se3(h * (a * u1 + b * u2), h / 2 * e1),  # a + b = 1/2
                        exp_se3(h * (b * u1 + a * u2), h / 2 * e1))

    return (0.5 - r3 / 6, 0.5 + r3 / 6), magnus4, cf4


def _scheme_row(option, steps, step=None, nodes=None, note=""):
    """Instructions of the tip force's exact Hessian and the tip's error against
    ``rod_kinematics`` (DOP853 at 1e-13) for one scheme of the pose's product integral on
    the n = 4 cantilever: in plane at a 1 and a 1.5 rad bend (the bounds tests/test_spatial.py
    holds the default to, 1e-10 and 2e-10) and with twist and both bendings."""
    import casadi as ca

    from sc_casadi.model.spatial import MAGNUS_NODES, magnus_pose, magnus_step
    from sc_casadi.reference.rod import rod_kinematics

    f = _spatial_model()[0]
    q, p, force = ca.SX.sym("q", f.nq), ca.SX.sym("p", f.n_parameters), ca.SX.sym("F", 3)
    pos = magnus_pose(lambda s: f.curvature(q, p, s), 0.0, p[0], steps, step or magnus_step,
                      nodes or MAGNUS_NODES)[0][1]
    tip = ca.Function("tip", [q, p], [pos])
    hess, grad = ca.hessian(-ca.dot(force, pos), q)
    size = ca.Function("hessian", [q, p, force], [hess, grad]).n_instructions()
    qz, errors = np.zeros(f.nq), []
    for bend, rest in ((1.0, None), (1.5, None),
                       (1.5, [0.3, -0.1, 0.05, 0.0, 0.6, 0.2, -0.1, 0.03])):
        qz[8:] = [bend, -0.4, 0.1, 0.02]
        if rest is not None:
            qz[:8] = rest
        ref, _ = rod_kinematics(1.0, lambda s: f.curvature_numeric(qz, [s])[:, 0])
        errors.append(float(np.abs(np.array(tip(qz, f.parameters())).ravel() - ref).max()))
    held = errors[0] < 1e-10 and errors[1] < 2e-10
    return {"option": option, "instructions": size, "call": None,
            "note": f"{note}tip error {errors[0]:.1e} L at 1 rad, {errors[1]:.1e} L at 1.5 rad "
                    f"in plane (tested bounds 1e-10, 2e-10: {'held' if held else 'BROKEN'}), "
                    f"{errors[2]:.1e} L with twist and both bendings"}


def _scheme_rows():
    """Leads (a) and (b): a branch-free exponential and two fourth-order schemes, against
    the default (the sixth-order Magnus step on 12 steps), each measured the same way."""
    import functools
    import math

    from sc_casadi.model.spatial import DEFAULT_STEPS, magnus_step

    rows = [_scheme_row(f"sixth-order Magnus, {DEFAULT_STEPS} steps, closed-form exponential "
                        "(as built)", DEFAULT_STEPS)]
    for terms, bound, text in ((10, math.pi / 2, "pi/2"), (15, math.pi, "pi")):
        coefficients = _horner_coefficients(terms)
        step = functools.partial(magnus_step, coefficients=coefficients)
        rows.append(_scheme_row(
            f"the same, exponential branch-free: A, B, C as {terms}-term Horner polynomials "
            f"in theta^2", DEFAULT_STEPS, lambda u1, u2, u3, h, st=step: st(u1, u2, u3, h),
            note=f"|theta| <= {text} per step: pose entries within "
                 f"{_horner_deviation(coefficients, bound):.0e} of the closed form; "))
    nodes, magnus4, cf4 = _gauss2_steps()
    for name, step in (("fourth-order Magnus (2 Gauss points, one bracket)", magnus4),
                       ("commutator-free CF4 (2 Gauss points, two exponentials)", cf4)):
        for steps in (24, 48):
            rows.append(_scheme_row(f"{name}, {steps} steps", steps, step, nodes))
    return rows


def _option_rows():
    """Each way of shrinking the exact Hessian, measured on the n = 4 cantilever."""
    import casadi as ca

    from sc_casadi.model.se3 import compose3
    from sc_casadi.model.spatial import MAGNUS_NODES, magnus_step
    from sc_casadi.reference.rod import rod_kinematics
    from sc_casadi.solve.formulation import problem_for

    f, chain, model = _spatial_model()
    built = _tip_hessian(model)[2]
    rows = [{"option": "as built: the chain rule through the Magnus steps "
                       "(model.spatial_derivatives: each step's own 6 x 6 Hessian in its "
                       "twist, Lie-bracket cross terms between steps)",
             "instructions": built.n_instructions(), "call": _call_time(built),
             "note": "the same Hessian to rounding (tests/test_spatial_derivatives.py)"}]
    _, _, hess = _tip_hessian(model, plain=True)
    base = hess.n_instructions()
    vm = _call_time(hess)
    rows.append({"option": "SX, casadi.hessian of the whole pose (the earlier build)",
                 "instructions": base, "call": vm, "note": "the reference of the rows below"})
    # common subexpressions
    outs = hess.call(hess.sx_in())
    took, merged = timed(ca.cse, outs)
    cse = ca.Function("hessian_cse", hess.sx_in(), merged)
    rows.append({"option": "casadi.cse of that Hessian", "instructions": cse.n_instructions(),
                 "call": _call_time(cse), "note": f"cse itself takes {took:.1f} s"})
    # fewer intermediate nodes: the work's graph merged before it is differentiated, and
    # the Hessian as the Jacobian of the reverse-mode gradient
    rot, pos = model.points["tip"]
    fsym = ca.SX.sym("F", 3)
    work = -ca.dot(fsym, pos)
    took, merged_work = timed(ca.cse, work)
    pre = ca.Function("hessian_pre_cse", [model.q, model.p, fsym],
                      list(ca.hessian(merged_work, model.q)))
    rows.append({"option": "casadi.hessian of the work with its graph merged first (cse of "
                           "the pose)", "instructions": pre.n_instructions(),
                 "call": _call_time(pre), "note": f"cse of the work takes {took:.2f} s"})
    grad = ca.gradient(work, model.q)
    jac = ca.Function("hessian_jac_grad", [model.q, model.p, fsym],
                      [ca.jacobian(grad, model.q), grad])
    rows.append({"option": "Jacobian of the reverse-mode gradient (casadi.jacobian of "
                           "casadi.gradient)", "instructions": jac.n_instructions(),
                 "call": _call_time(jac), "note": "the same forward-over-reverse, without "
                                                  "the Hessian's symmetry"})
    rows += _scheme_rows()
    # MX calls of one SX step Function, CasADi's AD on the call nodes
    u = [ca.SX.sym(f"u{i}", 3) for i in range(3)]
    h = ca.SX.sym("h")
    step = ca.Function("step", [*u, h], list(magnus_step(*u, h)))
    q, length, force = ca.MX.sym("q", f.nq), ca.MX.sym("L"), ca.MX.sym("F", 3)
    p = ca.vertcat(length, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    hh = length / f.steps
    pose = None
    for i in range(f.steps):
        piece = step(*(f.curvature(q, p, (i + c) * hh) for c in MAGNUS_NODES), hh)
        pose = tuple(piece) if pose is None else compose3(pose, tuple(piece))
    mh, mg = ca.hessian(-ca.dot(force, pose[1]), q)
    mx = ca.Function("hessian_mx", [q, length, force], [mh, mg])
    took, expanded = timed(mx.expand)
    rows.append({"option": "pose as MX calls of one SX step Function, MX Hessian",
                 "instructions": expanded.n_instructions(), "call": _call_time(mx),
                 "note": f"{mx.n_instructions():,} MX nodes; expanded to SX in {took:.1f} s "
                         "(the instructions column), as slow per call as the whole SX"})
    # fewer Magnus steps: instructions against the in-plane error the tests bound
    qz = np.zeros(12)
    for steps in (6, 8, 10, 12):
        fs, cs, ms = _spatial_model(steps)
        errors = []
        for bend in (1.0, 1.5):  # tests/test_spatial.py: below 1e-10 and 2e-10
            qz[8:] = [bend, -0.4, 0.1, 0.02]
            ref, _ = rod_kinematics(1.0, lambda s, fs=fs: fs.curvature_numeric(qz, [s])[:, 0])
            tip = ms.evaluate(qz, cs.parameters())[1]["tip"].position
            errors.append(float(np.abs(tip - ref).max()))
        passes = errors[0] < 1e-10 and errors[1] < 2e-10
        rows.append({"option": f"{steps} Magnus steps", "instructions":
                     _tip_hessian(ms)[2].n_instructions(), "call": None,
                     "note": f"in-plane tip error {errors[0]:.1e} L at 1 rad, {errors[1]:.1e} L "
                             f"at 1.5 rad (tested bounds 1e-10, 2e-10: "
                             f"{'held' if passes else 'BROKEN'})"})
    # the compiled increment
    inc = problem_for(chain, [_cantilevers()[1][2][0]]).increment
    inc_vm = _call_time(inc)
    for flags in (("-O0",), ("-O1",)):
        got = _compile_time(inc, flags)
        if got is None:
            continue
        build, call, size = got
        rows.append({"option": f"Newton increment compiled, gcc {flags[0]}",
                     "instructions": inc.n_instructions(), "call": call,
                     "note": f"{size / 1e6:.1f} MB of C, compiled in {build:.0f} s; the "
                             f"increment in the virtual machine takes {fmt_time(inc_vm)} "
                             f"({inc_vm / call:.1f}x)"})
    return rows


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


def _where_headline(spatial, planar, how):
    """One sentence: where the spatial verified solve's time goes (a profile row)."""
    k = spatial["kernels"]
    path, answer = k.get("sc_newton_path_8x10", 0.0), k.get("sc_answer", 0.0)
    return (f"Where the spatial verified solve's {fmt_time(spatial['solve'])} goes ({how}): "
            f"the Newton path kernel {fmt_time(path)} ({spatial['iterations']} steps, "
            f"{fmt_time(path / max(spatial['iterations'], 1))} a step: Newton steps, each an "
            f"exact Hessian and its Cholesky factor, and chord steps on the last factor, the "
            f"table of steps from rest), the answer sc_answer {fmt_time(answer)}, the rest "
            f"(Python: verification, result) {fmt_time(spatial['rest'])}; the planar SC-4's "
            f"{fmt_time(planar['solve'])}: {planar['iterations']} steps in "
            f"{fmt_time(planar['kernels'].get('sc_newton_path_8x10', 0.0))}, rest "
            f"{fmt_time(planar['rest'])}.")


def _profile_table(study, title, profile):
    t = study.table(title, ["case", "verified solve", "Newton path kernel", "Newton steps",
                            "path / step", "one increment alone", "sc_answer",
                            "other kernels", "rest (Python)"])
    for row in profile:
        k = dict(row["kernels"])
        path = k.pop("sc_newton_path_8x10", 0.0)
        answer = k.pop("sc_answer", 0.0)
        t.add(row["case"], fmt_time(row["solve"]), fmt_time(path), row["iterations"],
              fmt_time(path / max(row["iterations"], 1)), fmt_time(row["increment"]),
              fmt_time(answer) if answer else "in the path kernel",
              fmt_time(sum(k.values())) if k else "-", fmt_time(row["rest"]))
    t.notes.append("Every Kernel call of the solve timed as it happens; the rest is the "
                   "solve's time less the kernels' (verification in Python, the result "
                   "built). One increment alone: problem.increment (exact Hessian, Cholesky, "
                   "step) called at the answer through a VM Kernel of its own. Medians.")


# ``--options-from-last-run``: the options' rows (their compiles take gcc minutes) are
# carried over from results/spatial.json, their run's date stated, instead of measured.
OPTIONS_FROM_LAST_RUN = False
# ``--fresh-cache``: the compiled solve's kernels are built in a fresh temporary cache (the
# compile timed) instead of found in the user's disk cache where an earlier run built them.
FRESH_CACHE = False


def _options_or_last_run():
    """``(option rows, None)`` measured now, or with ``OPTIONS_FROM_LAST_RUN`` ``(the rows
    of results/spatial.json, the date of the run that measured them)``."""
    if not OPTIONS_FROM_LAST_RUN:
        return _option_rows(), None
    last = json.loads((RESULTS / "spatial.json").read_text())
    return last["data"]["options"], last["data"].get("options_run") or last["machine"]["date"]


def _compile_after():
    from sc_casadi.solve.newton import COMPILE_AFTER

    return COMPILE_AFTER


def _cores():
    """The cores this process may use (the batch path's threads: solve.batch's own count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


def _load_average():
    return [round(x, 2) for x in os.getloadavg()]


def run(quick=False, out=None):
    from sc_casadi.solve.batch import CHUNK, HEAVY_SEGMENTS, SIMD_LANES
    from sc_casadi.solve.compile import cpu_supported
    from sc_casadi.solve.lanes import LANES
    from sc_casadi.solve.newton import COMPILE_AFTER

    study = Study("spatial", "Spatial model: verified solve, batch sweep, instructions, "
                  "robot vs shooting")
    solve = _solve_rows(5 if quick else 20)
    batch = _batch_rows(20 if quick else 50, 2 if quick else 3)
    if not quick:  # C above LARGE_SOURCE compiles at -O0 (solve.compile.flags_for)
        batch += _batch_rows(CHUNK, 3, compile="auto")
    profile = _profile_rows(10 if quick else 30)
    first = _first_increment_rows(3 if quick else 7)
    compiled = [] if quick else _compiled_solve_rows(30)
    counts = _instruction_rows()
    bound = _bound_rows(batch, {"increment": counts[5]["instructions"],
                                "verdict": counts[6]["instructions"],
                                "chord": counts[7]["instructions"],
                                "shared": counts[-1]["instructions"]})
    options, options_run = ([], None) if quick else _options_or_last_run()
    robot = _robot_rows(3 if quick else 7)
    study.data = {"solve": solve, "batch": batch, "instructions": counts, "options": options,
                  "bound": bound,
                  "robot": robot, "compiled_solve": compiled, "profile": profile,
                  "first_increments": first}
    if options_run:
        study.data["options_run"] = options_run
    t = study.table("Verified solve (solve_equilibrium, Newton path): medians, the two cases "
                    "taking turns",
                    ["case", "median time", "first call (build)", "Newton steps", "path",
                     "converged"])
    for r in solve:
        t.add(r["case"], fmt_time(r["time"]), fmt_time(r["build"]), r["iterations"],
              r["method"], "yes" if r["ok"] else "NO")
    ratio = solve[1]["time"] / solve[0]["time"]
    t.notes.append(f"ratio spatial / planar: {ratio:.1f}x (target <= {SOLVE_RATIO_TARGET:g}x). "
                   f"Both in CasADi's virtual machine: every kernel compiles from its "
                   f"{COMPILE_AFTER:,}th call (the spatial ones, above 50,000 instructions, "
                   f"with gcc run apart: the compiled table below).")
    _profile_table(study, "Where a verified solve's time goes (virtual machine: fewer than "
                   "COMPILE_AFTER calls)", profile)
    for row in compiled:
        _profile_table(study, "Where it goes once the spatial kernels are compiled (the shipped "
                       f"default after COMPILE_AFTER solves: gcc {row['flags']} run apart)",
                       row["profile"])
        study.tables[-1].notes.append(
            f"A fresh disk cache: the solve that started the compiles (their C generated on its "
            f"thread) took {fmt_time(row['trigger'])}; every kernel had switched to its "
            f"library {fmt_time(row['compile'])} after it began ("
            + ", ".join(f"{name}: {'compiled' if ok else 'NOT compiled'}"
                        for name, ok in row["compiled"].items())
            + "). A later process finds the libraries in the cache and compiles nothing."
            + ("" if row.get("fresh_cache") else " (This run used the user's disk cache: "
               "where an earlier run had built the libraries, the time is of finding them.)"))
        if row.get("at_answer"):
            steps = row["at_answer"]["steps"]
            study.tables[-1].notes.append(
                f"The compiled path kernel called at its own answer ({steps} increments of "
                f"one Newton step each): {fmt_time(row['at_answer']['time'])}, "
                f"{fmt_time(row['at_answer']['time'] / max(steps, 1))} a step. Its C holds "
                f"the step once (sc_newton_work, called by every iteration), so a step in it "
                f"costs what the increment compiled alone costs.")
    from sc_casadi.solve.newton import FIRST_INCREMENTS, SUBSTEPS

    f = study.table(f"Newton steps from rest: {FIRST_INCREMENTS} increments first (the path "
                    f"of a heavy step) against the {SUBSTEPS} increments alone (virtual "
                    "machine, the two taking turns)",
                    ["tip force / (EI/L^2)", "largest frame motion of an increment",
                     f"steps, {SUBSTEPS} alone", f"steps, {FIRST_INCREMENTS} first",
                     f"exact Hessians + chord steps, {FIRST_INCREMENTS} first",
                     f"exact Hessians, {FIRST_INCREMENTS} first, Newton alone",
                     f"time, {SUBSTEPS} alone", f"time, {FIRST_INCREMENTS} first",
                     "answers differ by", "both converged"])
    for row in first:
        f.add("(" + ", ".join(f"{x:g}" for x in row["force"]) + ")", f"{row['motion']:.2f}",
              row["old_steps"], row["new_steps"], f"{row['hessians']} + {row['chords']}",
              row["newton_hessians"], fmt_time(row["old_time"]),
              fmt_time(row["new_time"]), f"{row['difference']:.1e}",
              "yes" if row["ok"] else "NO")
    f.notes.append("Steps are Newton's (an exact Hessian and its Cholesky factor each) and "
                   "chord steps (the last Newton step's factor with a new gradient, "
                   "solve.newton.chord_step: some 13,400 SX instructions against the "
                   "Hessian's 218,000), taken after a Newton step of at most CHORD_START; "
                   "the Hessians and chord steps counted through a casadi.Callback "
                   "(sc_casadi.solve.counting), Newton alone the same kernel without the "
                   "chord. Every solve also evaluates the answer's Hessian once.")
    f.notes.append(f"Each increment must converge with positive pivots and move the frames by "
                   f"at most MAX_STEP_MOTION (0.35); where the {FIRST_INCREMENTS} increments "
                   f"move more, their first has cost its steps and the {SUBSTEPS} increments "
                   f"run from rest, to the answer they give alone bit for bit (the last "
                   f"rows). Both kernels carry the answer (sc_step_answer); the path kernel "
                   f"of a step above HEAVY_STEP_INSTRUCTIONS is the {FIRST_INCREMENTS}-first "
                   "one.")
    b = study.table("Spatial batch sweep (BatchSolver.sweep): medians of repeated sweeps",
                    ["cases", "backend", "start of a case", "steps a case (Newton and chord)",
                     "exact Hessians a case (counted)", "chord steps a case (counted)",
                     "median time", "equilibria / s", "first sweep (build, compile)",
                     "fallback", "converged"])
    for row in batch:
        b.add(row["cases"], row["backend"],
              "secant predictor" if row["predictor"] else "last answer", f"{row['steps']:.2f}",
              f"{row['hessians']:.3f}", f"{row['chords']:.2f}",
              fmt_time(row["time"]), f"{row['eq_per_s']:,.0f}", fmt_time(row["build"]),
              row["fallback"], "yes" if row["ok"] else "NO")
    b.notes.append("The two starts take turns sweep by sweep; their answers differ by at most "
                   + ", ".join(f"{row['difference']:.1e}" for row in batch[::2])
                   + " (each case settled by the path's rules: a Newton step below STEP_TOL "
                   "or a chord after a chord below CHORD_FINISH STEP_TOL, and passing the same "
                   "compiled verdict). Every case evaluates the verdict, an exact Hessian whose "
                   "factor the next case starts its chord steps on (solve.batch.REUSE_FACTOR): "
                   "Newton's step, a second Hessian, only where a chord is refused (the first "
                   "case, a large load step). Hessians and chord steps counted in a run of the "
                   "same sweep in the virtual machine (solve.counting.counting_kernels), over "
                   "the mapped call's columns (a power of two: padding columns repeat the last "
                   "case).")
    lanes_note = ("on: an x86-64-v3 CPU" if SIMD_LANES and cpu_supported()
                  else "off here: the scalar library")
    b.notes.append("The compiled sweep kernel calls one merged step-and-verdict function "
                   "(solve.batch's sc_step_verdict: the exact Hessian generated once, the "
                   "instructions table's last rows), so its C is compiled at solve.compile's "
                   "LARGE_FLAGS (-O1) where the two apart were above HUGE_SOURCE and compiled "
                   "at -O0; the disk cache keeps it, so the first sweep of a later run "
                   f"only loads it. The {CHUNK:,}-case compiled sweep of this heavy "
                   f"structure runs as solve.batch.HEAVY_SEGMENTS = {HEAVY_SEGMENTS} "
                   f"segments, {LANES} at a time in a call of its library with SIMD lanes "
                   f"where that builds (solve.lanes; {lanes_note}), the calls in "
                   f"min(calls, cores) threads ({min(HEAVY_SEGMENTS // LANES, _cores())} "
                   "here), each later segment started "
                   "from rest and kept where it continues the one before "
                   "(benchmarks/sweep_segments.py measures segments against the sweep in "
                   "order); a short compiled sweep of this heavy structure loops its one "
                   "case's library instead of padding its cases to the whole library's "
                   "(solve.batch's looped kernels).")
    batch = max(batch, key=lambda row: row["eq_per_s"])
    for entry in bound:
        t = study.table("The batch sweep's ceiling: instructions an equilibrium costs x "
                        "instructions a second (compiled)",
                        ["n per field", "Magnus steps", "SX instructions an equilibrium",
                         "ceiling equilibria / s", "tip error / L (vs shooting)", "reaches "
                         f"{BATCH_TARGET:,}/s"])
        for row in entry["rows"]:
            t.add(row["n"], row["steps"], f"{row['instructions']:,.0f}",
                  f"{row['bound']:,.0f}", f"{row['error']:.1e}",
                  "yes" if row["bound"] >= BATCH_TARGET else "no")
        t.notes.append(
            f"Measured: the compiled sweep (secant predictor, {entry['hessians']:.3f} exact "
            f"Hessians a case, Newton's steps and the verdict, each a call of the merged "
            f"sc_step_verdict, and {entry['chords']:.2f} chord steps, counted) ran "
            f"{entry['rate'] / 1e9:.2f} G SX instructions a second on this machine's "
            f"{_cores()} cores (its segments in threads). An equilibrium costs what its "
            f"case calls: its Newton steps and verdict (each a call of the one merged "
            f"function where the step is large, solve.batch's sc_step_verdict; else the "
            f"increments and the verdict apart) and its chord steps (SX counts, the same "
            f"counts a case assumed for every row; where a row's chord does not pay, n = 1, "
            f"a Newton step for each chord); the ceiling is the rate over that, so the "
            f"model as built (the first row) sits at the rate measured. Tip "
            f"error at the sweep's last load F = (0, 1, 0.5) EI/L^2 "
            f"against reference.rod.solve_rod. {BATCH_TARGET:,}/s needs at most "
            f"{entry['rate'] / BATCH_TARGET:,.0f} instructions an equilibrium.")
    c = study.table("Where the instructions come from (spatial n = 4 cantilever, SX)",
                    ["expression", "SX instructions"])
    for row in counts:
        c.add(row["what"], f"{row['instructions']:,}")
    hess, plain = counts[3]["instructions"], counts[4]["instructions"]
    c.notes.append(f"The Hessian is {hess / counts[1]['instructions']:.0f} times the pose "
                   f"it differentiates. casadi.hessian's ({plain / counts[1]['instructions']:.0f}"
                   f" times) is forward-over-reverse, one forward sweep over the gradient's "
                   f"graph per coordinate (12), and every coordinate reaches every Magnus "
                   f"step; the chain rule through the steps (model.spatial_derivatives) "
                   f"differentiates each step once in its own six-component twist and joins "
                   f"the steps by Lie brackets, {plain / hess:.2f}x fewer.")
    if options:
        o = study.table("Options for a smaller exact Hessian, each measured",
                        ["option", "SX instructions", "call (virtual machine or C)",
                         "measured"])
        for row in options:
            o.add(row["option"], f"{row['instructions']:,}",
                  fmt_time(row["call"]) if row["call"] is not None else "-", row["note"])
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
        f"Spatial n = 4 cantilever, verified solve in CasADi's virtual machine (a process's "
        f"first {_compile_after():,} solves, before its kernels are compiled; the compiled "
        f"default after them: below): {fmt_time(solve[1]['time'])} against the "
        f"planar SC-4's {fmt_time(solve[0]['time'])}, {ratio:.1f}x (target <= "
        f"{SOLVE_RATIO_TARGET:g}x {'MET' if ratio <= SOLVE_RATIO_TARGET else 'MISSED'}).",
        f"Spatial batch sweep ({batch['backend']}): {batch['eq_per_s']:,.0f} equilibria/s "
        f"(target >= {BATCH_TARGET:,}/s "
        f"{'MET' if batch['eq_per_s'] >= BATCH_TARGET else 'MISSED'}).",
        *(f"The compiled sweep's ceiling on this machine: {entry['rate'] / 1e9:.2f} G SX "
          f"instructions a second over {entry['rows'][0]['instructions']:,.0f} an "
          f"equilibrium (n = 4, 12 Magnus steps) is {entry['rows'][0]['bound']:,.0f}/s; "
          f"{BATCH_TARGET:,}/s needs at most {entry['rate'] / BATCH_TARGET:,.0f} instructions "
          "an equilibrium (the ceiling table: which n and Magnus steps, at what tip error)."
          for entry in bound),
        _where_headline(profile[1], profile[0], "in the virtual machine"),
        *(f"Once its kernels are compiled (the shipped default from the {COMPILE_AFTER:,}th "
          f"solve, gcc {row['flags']} run apart; "
          + (f"a fresh cache: compiled {fmt_time(row['compile'])} after the compile began"
             if row.get("fresh_cache") else "the user's disk cache: every kernel on its "
             f"library {fmt_time(row['compile'])} after the trigger")
          + f", no solve waiting): "
          f"{fmt_time(row['time'])} against the planar SC-4's {fmt_time(row['planar'])} "
          f"(its kernels compiled too) taking turns, "
          f"{row['time'] / row['planar']:.1f}x (target <= {SOLVE_RATIO_TARGET:g}x "
          f"{'MET' if row['time'] / row['planar'] <= SOLVE_RATIO_TARGET else 'MISSED'}). "
          f"Medians of {row['blocks']['blocks'] * row['blocks']['per']:,} calls each, in "
          f"{row['blocks']['blocks']} blocks taking turns call by call; the blocks' ratios "
          f"from {row['blocks']['ratio_low']:.1f}x to {row['blocks']['ratio_high']:.1f}x, "
          f"median {row['blocks']['ratio_median']:.1f}x"
          + (f"; the 10th percentiles of all calls {fmt_time(row['blocks']['spatial_q10'])} "
             f"against {fmt_time(row['blocks']['planar_q10'])}, "
             f"{row['blocks']['spatial_q10'] / row['blocks']['planar_q10']:.1f}x (the "
             "solves' own times, least of what else runs on the machine added)."
             if "spatial_q10" in row["blocks"] else ".")
          for row in compiled),
        *(_where_headline(row["profile"][1], row["profile"][0], "compiled")
          for row in compiled),
        *(f"What a user gets when (spatial n = 4 cantilever): the first solve of a process "
          f"{fmt_time(solve[1]['build'])} (the kernels built), then "
          f"{fmt_time(solve[1]['time'])} a solve in CasADi's virtual machine "
          f"({solve[1]['time'] / solve[0]['time']:.0f}x the planar's {fmt_time(solve[0]['time'])}"
          f" there); the {COMPILE_AFTER:,}th solve starts the compile of the path kernel "
          f"({fmt_time(row['trigger'])}: its C generated; gcc runs apart, some two minutes of "
          f"one core where the disk cache lacks it), after which every solve takes "
          f"{fmt_time(row['time'])}, {row['time'] / row['planar']:.1f}x the compiled planar."
          for row in compiled),
        f"Load average at the end of the run: {_load_average()} (at its start: the "
        "machine line).",
        *(f"Steps from rest with {FIRST_INCREMENTS} increments first (the path of a "
          f"heavy step) against the {SUBSTEPS} alone: "
          + ", ".join(f"{r['new_steps']} against {r['old_steps']} at F = {r['force'][1]:g}"
                      + (f", {r['force'][2]:g}" if r["force"][2] else "")
                      for r in first)
          + f" EI/L^2 (answers within {max(r['difference'] for r in first):.0e}); with "
          f"{FIRST_INCREMENTS} first, exact Hessians and chord steps "
          + ", ".join(f"{r['hessians']} + {r['chords']} (Newton alone {r['newton_hessians']})"
                      for r in first) + "."
          for _ in [0] if first),
        f"The spatial exact Hessian is {hess:,} SX instructions, "
        f"{hess / counts[8]['instructions']:.0f}x the planar SC-4's whole Newton increment "
        f"(casadi.hessian of the whole pose, the earlier build: {counts[4]['instructions']:,}).",
        *(f"Continuum robot (three tendons) at equal accuracy ({row['error']:.1e} L "
          f"against {row['shooting']['error']:.1e} L): spatial SC {fmt_time(row['time'])}, "
          f"scipy shooting {fmt_time(row['shooting']['time'])}, ratio shooting / SC "
          f"{row['shooting']['time'] / row['time']:.1f}." for row in robot),
    ]
    return study


def main(argv=None):
    global OPTIONS_FROM_LAST_RUN, FRESH_CACHE
    import sys

    argv = list(sys.argv[1:] if argv is None else argv)
    if "--fresh-cache" in argv:
        argv.remove("--fresh-cache")
        FRESH_CACHE = True
    if "--options-from-last-run" in argv:
        argv.remove("--options-from-last-run")
        OPTIONS_FROM_LAST_RUN = True
    study = study_main(run, argv, __doc__)
    written = Path(RESULTS / "spatial.json")
    if study.data["options"] and written.exists() and \
            json.loads(written.read_text())["wall_time"] == study.wall_time:
        spatial_docs.refresh()  # a full run written to results/: the docs page's block
    return study


if __name__ == "__main__":
    main()
