r"""One design solved at the ``n`` its flexures have, and verified: the driver of the NLP.

:func:`run_design` takes the steps in order: the problem set up (names mapped, sizes and
targets checked, the NLP of :mod:`~sc_casadi.analysis.design.nlp` built), started (each
case's equilibrium at the variables' starts, the loading branch), bounded (each target row
scaled by its yardstick), solved by IPOPT with the stress bound's exchange rounds
(:mod:`~sc_casadi.analysis.design.stress_bound`), each case verified, and each target
reported.

**Verification.** At the optimum each case is solved again with the plain equilibrium solver
(:func:`~sc_casadi.analysis.equilibrium.solve_equilibrium`: loading from rest, the branch the
real device reaches) at the optimal values; the result is ``verified`` only if every case
lands on the optimiser's equilibrium (coordinates within :data:`BRANCH_TOL`,
:math:`\max_i |q_i^{rest} - q_i^*| \le \mathrm{BRANCH\_TOL}\,\max(1, \max_i |q_i^*|)`, a
motion along a neutral direction at the same energy not counted: :func:`_branch_gap`) and
is stable, with the smallest eigenvalue of :math:`D^{-1/2} K D^{-1/2}` (reduced on a
mechanism with closures) at least ``stability_margin``, and every target is met (within
:data:`TARGET_RTOL` of its yardstick; a least-squares compromise is not); ``message`` names
what fails. Whether the optimum is accurate at its ``n`` is
:mod:`~sc_casadi.analysis.design.refine`'s.
"""

import math
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from ...errors import ModelError
from ...model.assembly import Assembly
from ...model.loads import check_loads, load_values, with_values
from ...model.parameters import with_parameters
from ...solve.formulation import problem_for
from ...solve.path import Solved, equilibrium_result
from ...solve.verify import neutral_margin
from ..equilibrium import solve_equilibrium
from .goals import (
    TINY,
    DesignResult,
    Target,
    TargetReport,
    as_variables,
    goal_of,
    goal_text,
    target_miss,
)
from .names import (
    check_distinct,
    check_domain,
    is_spatial,
    is_stress,
    model_name,
    resolve_variable,
    section_numbers,
    section_of,
    with_sections,
)
from .nlp import DESIGN_IPOPT_OPTIONS, DesignProblem, check_design_size
from .quantities import check_quantity, check_target_varies
from .stress_bound import (
    EXCHANGE_ROUNDS,
    case_peaks,
    exact_peaks,
    peaks_over,
    pinned_sections,
    release_sections,
)

__all__ = ["run_design", "cases_of", "BRANCH_TOL", "TARGET_RTOL"]

#: A re-solved case is on the optimiser's branch if no coordinate differs by more (rad).
BRANCH_TOL = 1e-6
#: A target is met if it misses by at most this fraction of its yardstick (the larger of its
#: goal's size and its value at the start: the scale IPOPT sees it in).
TARGET_RTOL = 1e-6


def _is_factor(c):
    """Whether c is a load factor (a real number) rather than a load list."""
    return isinstance(c, (int, float, np.integer, np.floating)) and not isinstance(c, bool)


def cases_of(loads, cases):
    """``(cases, factors, bases)``: the load lists, each case's load factor, and each
    case's load values at factor 1 (what a load value variable sets)."""
    if cases is None:
        cases = [tuple(loads or ())]
        return cases, [1.0], [load_values(cases[0])]
    cases = list(cases)
    if not cases:
        raise ModelError("cases is empty; give at least one load case")
    if all(_is_factor(c) for c in cases):
        factors = [float(c) for c in cases]
        if not all(math.isfinite(f) for f in factors):
            raise ModelError(f"the load factors of the cases must be finite, got {factors}")
        base = load_values(tuple(loads or ()))
        return ([tuple(with_values(tuple(loads or ()), f * base)) for f in factors], factors,
                [base] * len(factors))
    if loads:
        raise ModelError("give the loads and their load factors (cases=[0.5, 1.0]), or the "
                         "load cases alone (cases=[loads_1, ...]), not loads beside load lists")
    if any(_is_factor(c) for c in cases):
        raise ModelError("cases are all load factors of the loads or all load lists, not a "
                         "mix")
    cases = [tuple(c) for c in cases]
    return cases, [1.0] * len(cases), [load_values(c) for c in cases]


def _rebuild(assembly, problem, p, values):
    """The assembly with parameters ``p`` and the section flexures' dimensions (a planar
    one's ``c = t / 2``)."""
    dims = {}
    for fname in problem.section_names:
        t0, w0 = section_of(assembly.element(fname))
        dims[fname] = (values.get(f"elements.{fname}.thickness", t0),
                       values.get(f"elements.{fname}.width", w0))
    return with_sections(with_parameters(assembly, p), dims)


def _expanded(variables, values):
    """``{name: value}`` of every name of every variable (tied names included)."""
    return {n: float(val) for var, val in zip(variables, values) for n in var.names}


def _scale_of(var, start):
    """The yardstick of a variable (its scaling in the NLP): its start, else its largest
    finite bound, else 1."""
    if start != 0.0 and math.isfinite(start):
        return abs(start)
    span = [abs(b) for b in (var.lower, var.upper) if math.isfinite(b) and b != 0.0]
    return max(span) if span else 1.0


def _effort_scale(var, start):
    """The yardstick of a load's effort: its largest finite bound, else its start, else 1."""
    span = [abs(b) for b in (var.lower, var.upper) if math.isfinite(b) and b != 0.0]
    if span:
        return max(span)
    return abs(start) if start != 0.0 and math.isfinite(start) else 1.0


@dataclass
class _Setup:
    """Step 1's answer: the load cases, the variables and targets in the model's names
    (``given``: the variables' names as the caller wrote them), each variable resolved
    (``(variable, where, start)``) and the compiled NLP."""

    assembly: Assembly
    cases: list
    factors: list
    variables: list
    given: list
    targets: list
    resolved: list
    problem: DesignProblem


@dataclass
class _Start:
    """Step 2's answer: the variables' starts and scales, the NLP's parameter values
    (``values``, by the pieces' names; later steps fill in the rest), its start point
    ``x0``, every case's equilibrium at the start (``initial``), the notes so far and the
    start's stiffness scale."""

    starts: np.ndarray
    sd: np.ndarray
    values: dict
    x0: np.ndarray
    initial: list
    notes: list
    scale: float


@dataclass
class _Solution:
    """Step 4's answer: IPOPT's last solution (``x``, the multipliers ``lam`` of ``g``, its
    ``sol`` and ``stats``), the measures there (:meth:`DesignProblem.evaluate`), the
    optimum's assembly ``best``, the stress peaks and those over their bounds, and the
    iterations, history and exchange rounds of all the solves."""

    sol: dict
    stats: dict
    x: np.ndarray
    lam: np.ndarray
    solved: bool
    measures: tuple
    best: Assembly
    peaks: dict
    over: list
    pvec: np.ndarray
    hist: list
    iterations: int
    rounds: int


def run_design(assembly, case_spec, variables, targets, objective, *, stability_margin=0.0,
               options=None):
    """One design at the ``n`` its flexures have (this module's docstring): the problem set
    up, started, bounded, solved with the stress bound's exchange rounds, its cases
    verified and its targets reported, in that order; a :class:`DesignResult`."""
    setup = _set_up(assembly, case_spec, variables, targets, objective, stability_margin,
                    options)
    start = _start(setup, stability_margin)
    bounds, pvec = _nlp_bounds(setup, start, stability_margin)
    solution = _solve(setup, start, bounds, pvec)
    return _result(setup, start, bounds, solution, stability_margin)


def _set_up(assembly, case_spec, variables, targets, objective, stability_margin, options):
    """Step 1: the inputs checked and named as the model names them (the file's key paths
    too), the design's size and targets checked before anything is built, the variables
    resolved and the NLP built (or taken from the cache)."""
    cases, factors, bases = case_spec
    if not isinstance(assembly, Assembly):
        raise ModelError(f"a design needs a Chain or Mechanism, got {type(assembly).__name__}")
    for c in cases:
        check_loads(c, assembly)
    variables = as_variables(variables)
    if not variables:
        raise ModelError("a design needs at least one variable")
    # The file's key paths are names too: the model's names inside, the given ones outside.
    given = [var.name for var in variables]
    variables = [replace(var, name=model_name(var.name, assembly, cases[0]),
                         tied=tuple(model_name(n, assembly, cases[0]) for n in var.tied))
                 for var in variables]
    targets = list(targets or ())
    for t in targets:
        if not isinstance(t, Target):
            raise ModelError(f"targets are Target objects (Target.equal, .bound, .fit); got "
                             f"{t!r}")
    targets = [t if model_name(t.quantity, assembly, cases[0]) == t.quantity else
               replace(t, quantity=model_name(t.quantity, assembly, cases[0]),
                       label=t.label or t.name) for t in targets]
    objective = [(model_name(w, assembly, cases[0]), weight) for w, weight in objective]
    check_design_size(assembly, len(cases), [t.quantity for t in targets]
                      + [w for w, _ in objective], stability_margin > 0)
    for t in targets:
        if is_spatial(assembly) and is_stress(t.quantity):  # before its rows are built
            check_quantity(assembly, cases[0], t.quantity)
        check_target_varies(assembly, cases[0], t.quantity, variables)
    opts = dict(DESIGN_IPOPT_OPTIONS)
    opts.update(options or {})
    resolved = [(var,) + resolve_variable(var, assembly, cases, bases) for var in variables]
    for var in variables:
        check_domain(var, assembly)
    check_distinct(assembly, resolved)
    kinds = tuple((var.name, where) for var, where, _ in resolved)
    problem = DesignProblem.of(assembly, cases, kinds, targets, objective, opts,
                               margin=stability_margin > 0)
    return _Setup(assembly, cases, factors, variables, given, targets, resolved, problem)


def _start(setup, stability_margin):
    """Step 2: the start -- the variables' initial values, each case's equilibrium there
    (the loading branch, by the plain solver), multipliers by least squares -- and the
    NLP's parameter values at it (the equilibrium rows' weights, the multipliers' scale)."""
    assembly, problem, variables = setup.assembly, setup.problem, setup.variables
    targets, cases = setup.targets, setup.cases
    starts = np.array([var.initial if var.initial is not None else start
                       for var, _, start in setup.resolved], dtype=float)
    for var, s in zip(variables, starts):
        if not var.lower <= s <= var.upper:
            raise ModelError(f"variable {var.name!r}: its start {float(s):.6g} is outside "
                             f"its bounds [{var.lower:.6g}, {var.upper:.6g}]; give initial= "
                             "inside them")
    sd = np.array([_scale_of(var, s) for var, s in zip(variables, starts)])
    effort_ref = [1.0 / _effort_scale(var, s) for var, s in zip(variables, starts)]
    e_sec = []
    for fname in problem.section_names:
        e = assembly.element(fname)
        e_sec += list(section_numbers(e))
    nq, nc, ncases = problem.nq, problem.nc, problem.ncases
    values = {"sd": sd, "effort_ref": effort_ref, "p0": assembly.parameters(),
              "sections": e_sec,
              "margin": stability_margin, "scale": 1.0,
              "eqw": np.ones(nq * ncases), "nuscale": 1.0, "tscale": np.ones(problem.n_targets),
              "objscale": 1.0, "case_factor": setup.factors,
              "fitv": [v for i in problem.fits for v in targets[i].values],
              "fitref": [1.0 / max(max(abs(v) for v in t.values), TINY)
                         if any(t.values) else 1.0 for t in (targets[i] for i in problem.fits)],
              "stress_xi": np.concatenate([np.zeros(0)] + [
                  pinned_sections(m) for *_, m in problem.stress_slots]),
              "stress_on": np.zeros(problem.n_slots),
              "stress_Ec": [x for f in problem.stress_flexures
                            for x in (assembly.element(f).E,
                                      getattr(assembly.element(f), "c", None) or 0.0)],
              "stress_sigma": [t.upper for t in targets
                               if t.kind != "fit" and is_stress(t.quantity)],
              "stress_section": [x for f in problem.stress_flexures
                                 for x in _stress_section(assembly.element(f))]}
    for k, c in enumerate(cases):
        values[f"v{k}"] = load_values(c)
    x_design = starts / sd
    x0 = np.concatenate([x_design, np.zeros((nq + nc) * ncases), values["stress_xi"]])
    pvec = problem.P.pack(values)
    *_, p_start, v_start = problem.evaluate(x0, pvec)
    v_weigh = _weighing_loads(setup, starts, sd, x0, pvec, v_start)
    start_assembly = _rebuild(assembly, problem, p_start, _expanded(variables, starts))
    scale = start_assembly.stiffness_scale()
    nuscale = scale / start_assembly.characteristic_length()
    qs, nus, eqw, notes, initial = [], [], [], [], []
    for k, c in enumerate(cases):
        loads_k = with_values(c, v_start[k])
        res = solve_equilibrium(start_assembly, loads_k)
        initial.append(res)
        if not res.converged:
            notes.append(f"case {k}: the equilibrium at the start did not converge "
                         f"({res.message}); the optimiser starts from it anyway")
        q = np.asarray(res.q_vector, dtype=float)
        qs.append(q)
        weights = problem_for(start_assembly, loads_k).weights(q, p_start, v_weigh[k], scale)
        eqw.append(1.0 / np.array(weights[1], dtype=float).ravel())
        if nc:
            grad, jac = problem.case_functions[k].numeric(q, p_start, v_start[k])
            nu = -np.linalg.lstsq(np.array(jac, dtype=float).T,
                                  np.array(grad, dtype=float).ravel(), rcond=None)[0]
            nus.append(nu / nuscale)
    values.update({"eqw": np.concatenate(eqw) if eqw else np.zeros(0), "nuscale": nuscale})
    x0 = np.concatenate([x_design, *qs, *nus, values["stress_xi"]])
    return _Start(starts, sd, values, x0, initial, notes, scale)


def _weighing_loads(setup, starts, sd, x0, pvec, v_start):
    """Each case's load values the equilibrium rows' yardsticks are read at: the start's,
    with every load variable that starts at zero at its yardstick (its largest finite bound,
    else 1). At zero it gives the coordinates it loads no measure: a free pin that no load
    reaches at the start would be weighted against the floor (``TINY``, or ``LOAD_FLOOR`` of
    the largest load), and its row, once the optimiser raises the load, would ask for a
    balance far below round-off."""
    zero = np.array([s == 0.0 and all(kind == "v" for kind, _ in where)
                     for (_, where, _), s in zip(setup.resolved, starts)], dtype=bool)
    if not zero.any():
        return v_start
    x = x0.copy()
    x[:zero.size] = np.where(zero, sd, starts) / sd
    return setup.problem.evaluate(x, pvec)[6]


def _stress_section(e):
    """``(E, G, t, w)`` of a spatial flexure's section (zeros for a planar flexure, which
    holds its bound in ``stress_Ec``)."""
    if getattr(e, "EI_y", None) is None:
        return (0.0, 0.0, 0.0, 0.0)
    return (e.E, e.G, e.thickness, e.width)


def _nlp_bounds(setup, start, stability_margin):
    """Step 3: the bounds of the NLP's ``x`` and ``g`` -- each target's rows scaled by its
    yardstick (the larger of its goal's size and its value at the start), the stability
    margin's pivots ``>= 0``, the exchanged sections' equations ``= 0``, the objective
    scaled by its start -- and the NLP's parameter vector with them."""
    problem, targets, values, x0, sd = (setup.problem, setup.targets, start.values,
                                        start.x0, start.sd)
    raw0, obj0, *_ = problem.evaluate(x0, problem.P.pack(values))
    lbg, ubg = [np.zeros(problem.n_equilibrium)], [np.zeros(problem.n_equilibrium)]
    tscale = np.ones(problem.n_targets)
    for i, _, row, n in problem.target_rows:
        t = targets[i]
        goal = [abs(b) for b in (t.value, t.lower, t.upper) if b is not None]
        ref = max(goal + [float(np.max(np.abs(raw0[row:row + n])))])
        tscale[row:row + n] = 1.0 / ref if ref > 0 else 1.0
        s = tscale[row:row + n]
        if t.kind == "equal":
            lo = hi = t.value * s
        elif is_stress(t.quantity):
            lo, hi = -t.upper * s, t.upper * s
        else:
            lo = -np.inf * s if t.lower is None else t.lower * s
            hi = np.inf * s if t.upper is None else t.upper * s
        lbg.append(np.broadcast_to(lo, (n,)))
        ubg.append(np.broadcast_to(hi, (n,)))
    values["tscale"] = tscale
    values["margin"], values["scale"] = stability_margin, start.scale
    lbg.append(np.zeros(problem.n_margin))
    ubg.append(np.full(problem.n_margin, np.inf))
    lbg.append(np.zeros(problem.n_slots))
    ubg.append(np.zeros(problem.n_slots))
    values["objscale"] = 1.0 / abs(obj0) if abs(obj0) > 0 else 1.0
    pvec = problem.P.pack(values)
    free = x0.size - sd.size - problem.n_slots
    lbx = np.concatenate([[v.lower for v in setup.variables] / sd, np.full(free, -np.inf),
                          np.full(problem.n_slots, -1.0)])
    ubx = np.concatenate([[v.upper for v in setup.variables] / sd, np.full(free, np.inf),
                          np.full(problem.n_slots, 1.0)])
    bounds = {"lbx": lbx, "ubx": ubx, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}
    return bounds, pvec


def _solve(setup, start, bounds, pvec):
    """Step 4: IPOPT, then the exchange rounds of a stress bound
    (:mod:`~sc_casadi.analysis.design.stress_bound`): the exact peaks of the optimiser's
    curvature, and again from there, warm-started, with the exchanged sections moved to its
    stationary points, until no peak exceeds its bound (at most :data:`EXCHANGE_ROUNDS`)."""
    assembly, problem, variables, targets = (setup.assembly, setup.problem, setup.variables,
                                             setup.targets)
    values, sd, nq, ncases = start.values, start.sd, problem.nq, problem.ncases
    nd = len(setup.given)
    solver, begin, hist, iterations, rounds = problem.solver, {"x0": start.x0}, [], 0, 0
    while True:
        sol = solver(p=pvec, **begin, **bounds)
        stats = solver.stats()
        x = np.array(sol["x"], dtype=float).ravel()
        lam = np.array(sol["lam_g"], dtype=float).ravel()
        solved = bool(stats.get("success", False)) and bool(np.all(np.isfinite(x)))
        its = stats.get("iterations", {}) or {}
        hist.append({k: list(its.get(k, ()))[0 if not hist else 1:]
                     for k in ("obj", "inf_pr", "inf_du")})
        iterations += int(stats.get("iter_count", 0))
        measures = problem.evaluate(x, pvec)
        p_opt = measures[5]
        best = _rebuild(assembly, problem, p_opt, _expanded(variables, x[:nd] * sd))
        peaks = exact_peaks(problem, best, x[nd:nd + nq * ncases], nq)
        over = peaks_over(peaks, targets)
        if not solved or not over or rounds == EXCHANGE_ROUNDS:
            break
        x = x.copy()
        if not release_sections(problem, peaks, targets, values["stress_on"], x):
            break
        rounds += 1
        pvec = problem.P.pack(values)
        solver = problem.warm_solver()
        begin = {"x0": x, "lam_g0": sol["lam_g"], "lam_x0": sol["lam_x"]}
    return _Solution(sol, stats, x, lam, solved, measures, best, peaks, over, pvec, hist,
                     iterations, rounds)


def _history(hist, objscale):
    """IPOPT's iterates over all the solves, the objective in its own units."""
    return MappingProxyType({
        name: tuple(float(a) * f for h in hist for a in h[key])
        for name, key, f in (("objective", "obj", 1.0 / objscale),
                             ("infeasibility", "inf_pr", 1.0),
                             ("dual_infeasibility", "inf_du", 1.0))})


def _branch_gap(prob, q, again, p, v, scale, found):
    r"""``max_i |q_i^rest - q_i^*|`` off the neutral directions of the re-solved point.

    Where the re-solved equilibrium is neutral and both have the same energy, the part of
    the gap along the null space of :math:`D^{-1/2} K D^{-1/2}` (the eigenvalues in the
    neutral band, :func:`~sc_casadi.solve.verify.neutral_margin`) is a motion that costs no
    energy, not another branch: a free pin that nothing loads (a pin after the tip with an
    unloaded link) is an equilibrium at any angle, and the optimiser and the plain solver
    leave it wherever their steps did. The gap is measured in the scaled coordinates
    :math:`D^{1/2} \delta q` with that part removed, then unscaled. Without closures only
    (with them the branch is checked coordinate by coordinate, as everywhere else)."""
    delta = np.asarray(again.q_vector, dtype=float) - np.asarray(q, dtype=float)
    if not delta.size:
        return 0.0
    gap = float(np.max(np.abs(delta)))
    same_energy = abs(found.energy - again.energy) <= BRANCH_TOL * max(
        abs(found.energy), abs(again.energy), abs(again.elastic_energy), TINY)
    if gap == 0.0 or not (again.verification.neutral and same_energy):
        return gap
    k, z = prob.projection(again.q_vector, p, v, scale)
    if z is not None or not np.all(np.isfinite(k)):
        return gap
    root = np.sqrt(np.asarray(prob.weights(again.q_vector, p, v, scale)[1],
                              dtype=float).ravel())
    mu, u = np.linalg.eigh(0.5 * (k + k.T) / root[:, None] / root[None, :])
    null = u[:, neutral_margin(mu)]
    scaled = root * delta
    return float(np.max(np.abs((scaled - null @ (null.T @ scaled)) / root)))


def _verify_cases(setup, solution, loads_opt, stability_margin):
    """Step 5: the optimiser's equilibrium of every case, and each case again from rest by
    the plain solver at the optimum: ``(equilibria, resolved, failures, stable)``, a case
    failing when the plain solver does not converge, reaches another branch (a coordinate
    off by more than :data:`BRANCH_TOL`), is unstable or below the stability margin."""
    problem, best, x, stats = setup.problem, solution.best, solution.x, solution.stats
    nd, nq = len(setup.given), problem.nq
    p_opt, v_opt = solution.measures[5], solution.measures[6]
    equilibria, resolved_eq, bad, stable = [], [], [], True
    best_scale = best.stiffness_scale()
    for k in range(problem.ncases):
        q = x[nd + k * nq:nd + (k + 1) * nq]
        prob = problem_for(best, loads_opt[k])
        found = Solved(q, 1.0, stats.get("return_status", ""), iterations=solution.iterations)
        equilibria.append(equilibrium_result(found, chain=best, loads=loads_opt[k],
                                             problem=prob, parameters=p_opt,
                                             values=v_opt[k], scale=best_scale))
        again = solve_equilibrium(best, loads_opt[k])
        resolved_eq.append(again)
        stable = stable and again.converged and again.stable
        gap = _branch_gap(prob, q, again, p_opt, v_opt[k], best_scale,
                          equilibria[-1]) if again.converged else 0.0
        if not again.converged:
            bad.append(f"case {k}: the plain solver did not converge at the optimum "
                       f"({again.message})")
        elif gap > BRANCH_TOL * max(1.0, float(np.max(np.abs(q))) if q.size else 1.0):
            bad.append(f"case {k}: loading from rest at the optimum reaches another branch "
                       f"(coordinates differ by {gap:.3g} rad)")
        elif not again.stable:
            bad.append(f"case {k}: the equilibrium at the optimum is unstable")
        elif stability_margin > 0:
            margin = prob.verify(again.q_vector, p_opt, v_opt[k], best_scale).margin
            if not margin >= stability_margin:
                bad.append(f"case {k}: stability margin {margin:.3g} below the required "
                           f"{stability_margin:g} (smallest eigenvalue of D^-1/2 K D^-1/2)")
    return equilibria, resolved_eq, bad, stable


def _target_reports(setup, start, solution):
    """Step 6: what the optimum gives each target (:class:`TargetReport`: the achieved
    values, a stress target's exact peak per case, the multipliers in objective units) and
    the targets missed by more than :data:`TARGET_RTOL` of their yardstick."""
    problem, targets, values = setup.problem, setup.targets, start.values
    raw, fitvals = solution.measures[0], solution.measures[2]
    lam, peaks, ncases = solution.lam, solution.peaks, problem.ncases
    objscale = values["objscale"]
    reports, missed = [], []
    for i, ks, row, n in problem.target_rows:
        t = targets[i]
        a = raw[row:row + n]
        s = values["tscale"][row:row + n]
        mult = -lam[problem.n_equilibrium + row:problem.n_equilibrium + row + n] * s / objscale
        if is_stress(t.quantity):  # report the exact peak per case, its multiplier summed
            a = np.array([case_peaks(peaks)[i, k] for k in ks])
            # d objective / d sigma: both bounds +-sigma move with it.
            mult = -np.abs(mult.reshape(len(ks), -1)).sum(axis=1)
        miss = target_miss(t, a)
        # met within TARGET_RTOL of its yardstick (the goal's size, or the start's value)
        ref = 1.0 / float(np.min(s)) if s.size else 1.0
        if not is_stress(t.quantity) and not miss <= TARGET_RTOL * ref:
            got = ", ".join(f"{v:.6g}" for v in a)
            missed.append(f"{t.name}: missed by {miss:.3g} (goal {goal_text(t)}, reached "
                          f"{got})")
        tol = 1e-6 * max(1.0, *(abs(b) for b in (t.value, t.lower, t.upper) if b is not None))
        active = t.kind == "equal" or bool(np.any([
            b is not None and np.any(np.abs(a - b) <= tol) for b in (t.lower, t.upper)]))
        reports.append(TargetReport(t.name, t.kind, goal_of(t), ks, tuple(a.tolist()),
                                    tuple(float(m) for m in mult), active, miss, t))
    for j, t in enumerate(targets[i] for i in problem.fits):
        a = fitvals[j * ncases:(j + 1) * ncases]
        reports.append(TargetReport(t.name, "fit", goal_of(t), tuple(range(ncases)),
                                    tuple(a.tolist()), None, False, target_miss(t, a), t))
    return reports, missed


def _result(setup, start, bounds, solution, stability_margin):
    """Step 7: the cases verified (step 5), the targets reported (step 6), the verdict and
    its words, as a :class:`DesignResult`."""
    problem, targets, names = setup.problem, setup.targets, setup.given
    x, stats, solved, over, rounds = (solution.x, solution.stats, solution.solved,
                                      solution.over, solution.rounds)
    _, obj, _, misfit, effort, _, v_opt = solution.measures
    notes = start.notes
    if solved and over:
        notes.append("; ".join(
            f"cases.{k}.{targets[i].name}: the exact peak {sig:.10g} exceeds the bound "
            f"{targets[i].upper:.10g} after {rounds} exchange round{'s' if rounds != 1 else ''}"
            for i, k, sig in over))
    objscale = start.values["objscale"]
    history = _history(solution.hist, objscale)
    nd = len(names)
    optimum = dict(zip(names, (x[:nd] * start.sd).tolist()))
    loads_opt = tuple(tuple(with_values(c, v_opt[k])) for k, c in enumerate(setup.cases))
    equilibria, resolved_eq, bad, stable = _verify_cases(setup, solution, loads_opt,
                                                         stability_margin)
    reports, missed = _target_reports(setup, start, solution)
    verified = solved and not bad and not over and not missed
    if not solved:
        notes.insert(0, f"IPOPT did not solve the design problem: "
                        f"{stats.get('return_status', 'unknown')}")
    notes += bad
    if solved:
        notes += [f"a target is not met: {m}" for m in missed]
    return DesignResult(
        values=MappingProxyType(optimum), assembly=solution.best, loads=loads_opt,
        equilibria=tuple(equilibria), resolved=tuple(resolved_eq),
        objective=float(obj + (misfit + effort) / objscale), targets=tuple(reports),
        ipopt_status=str(stats.get("return_status", "unknown")),
        iterations=solution.iterations, history=history, exchange_rounds=rounds,
        solved=solved, verified=verified, converged=verified, stable=stable,
        message="; ".join(notes), problem=problem,
        nlp_point=MappingProxyType({"x": x, "p": solution.pvec, "x0": start.x0, **bounds}),
        load_factors=tuple(setup.factors),
        start_values=MappingProxyType(dict(zip(names, start.starts.tolist()))),
        initial=tuple(start.initial))
