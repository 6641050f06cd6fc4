r"""The runner's batch path: sweeps and numbers-only variants on the compiled Newton kernel.

A ``sweep`` of a scenario runs on :class:`~sc_casadi.solve.batch.BatchSolver` (C Newton,
warm-started from case to case, every case verified as a single solve is) whenever that
applies (:func:`batch_reason`: no contacts, not a long chain for the sparse formulation,
no ``--shapes``, ``solver.method`` not ``ipopt``); closures are mapped too (the KKT step,
its multipliers the constraint forces), and spatial models with ``solver.method: batch``
(the spatial formulation's increment and answer, the single spatial solve's; ``auto``
leaves them to the single-solve path, faster than their kernel until the spatial Hessian
is cheaper). A case the kernel does not pass is
solved by the single-solve path (Newton, IPOPT behind it, verified by the same verdict),
and the kernel resumes from its answer (:meth:`BatchSolver.sweep
<sc_casadi.solve.batch.BatchSolver.sweep>`): a free pin (no spring) has a zero stiffness
direction where no load reaches it, at rest under no load for one, and the single solve
answers such a case. The entry has the keys of the single-solve path's
entry (:func:`sweep_cases` builds them for all cases at once: a results entry per case of
a 10,000-case sweep must cost microseconds; with closures each case's is the single
solve's own, :func:`batch_answer`, reactions included), and ``solve_path`` says which path
ran and which cases fell back.

The truncation estimate of every case (``accuracy``: :math:`n` against :math:`n + 2`
terms, :mod:`sc_casadi.analysis.accuracy`) is batched too: the refined model's kernel
starts each case from its :math:`n`-term answer padded with zeros, at full load, as the
single estimate does.

Variants that change numbers only (every variant's model and loads have the structure of
the first, :func:`shared_structure`) have their equilibria solved as one batch with a
parameter vector per variant (:func:`presolve_variants`); each variant's analyses then run
as usual on its solved equilibrium.
"""

import contextlib
import gc
import math
from types import MappingProxyType

import numpy as np

from ..analysis.accuracy import (
    COVERED_POSES,
    NO_TRUNCATION,
    REFINE_BY,
    AccuracyEstimate,
    FlexureAccuracy,
    PoseError,
    change_factor,
    discrete_flexures,
    estimate_entries,
    estimate_method,
    force_scale,
    largest_pose_errors,
    largest_reaction_error,
    load_curvatures,
    peak_errors,
    planar_pose_error,
    pose_errors,
    prbm_warning,
    reaction_errors,
    resolution,
    scaled_pose_error,
    spatial_peak_errors,
    spatial_yardsticks,
    truncation_warning,
    unestimated,
)
from ..analysis.spatial import rotation_angle, spatial_pose_error
from ..model.flexure import finer_model, first_peak, is_refinable
from ..model.loads import load_structure, load_values
from ..model.parameters import with_parameters
from ..model.se2 import Pose
from ..model.se3 import Pose3Map
from ..model.stress import flexure_stress, section_stress
from ..solve.batch import BatchSolver
from ..solve.formulation import is_long, problem_for
from ..solve.path import Solved, equilibrium_result
from ..solve.result import SolverReport, equilibrium_entry
from ..solve.verify import NEUTRAL_EVENT, Known, answer_key
from .schema import BATCH_COMPILE_MIN_CASES, BATCH_MIN_CASES

__all__ = ["batch_reason", "is_spatial", "locked_by_closures", "batch_compile",
           "batch_answer", "sweep_cases", "batch_accuracy", "accuracy_entries",
           "annotate_cases", "peak_curvatures", "shared_structure", "presolve_variants",
           "paused_gc", "BATCH_STATUS"]

# The solver.status word of a case the compiled Newton kernel solved (IPOPT's otherwise).
BATCH_STATUS = "batch_newton"


@contextlib.contextmanager
def paused_gc():
    """Python's cyclic garbage collector paused while a block runs (and restored after).

    The entries of a 10,000-case sweep are some 200,000 small dicts and lists, none in a
    cycle: the collector, triggered every few hundred allocations, would walk the growing
    heap again and again (half the time of building them) for nothing to collect.
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def batch_reason(chain, loads, *, method="auto", formulation="auto", shapes=False,
                 cases=None):
    """Why the batch path does not apply to ``chain`` and ``loads`` (empty: it does), for
    ``cases`` equilibria (``solver.method: auto`` takes it from ``BATCH_MIN_CASES`` on)."""
    if method == "ipopt":
        return "solver.method is ipopt"
    if method == "auto" and cases is not None and cases < BATCH_MIN_CASES:
        return (f"{cases} case{'s' if cases != 1 else ''}: the single-solve path (Newton, "
                f"IPOPT behind it) answers them; the batch path takes {BATCH_MIN_CASES} or "
                "more (or solver.method: batch)")
    if method == "auto" and is_spatial(chain):
        return ("a spatial model: its exact Hessian makes the batch kernel slower than the "
                "single-solve path in CasADi's virtual machine, and its C takes minutes to "
                "compile the first time (benchmarks/spatial.py); solver.method: batch takes "
                "the batch path")
    if any(not getattr(c, "equality", True) for c in chain.constraints.values()):
        return ("the model has contacts (inequalities: which of them touch is IPOPT's to "
                "decide, so there is no compiled step to map)")
    if not chain.nq:
        return "the model has no joint coordinates"
    if locked_by_closures(chain):
        return (f"the closures' {chain.constraint_size} rows are as many as the "
                f"{chain.nq} coordinates (no motion left: a locked loop): the single-solve "
                "path reports it")
    if formulation == "sparse" or (formulation == "auto" and is_long(chain)):
        return "a long chain: the sparse formulation (IPOPT) is cheaper than dense Newton"
    if shapes:
        return "--shapes asks for every case's centre line"
    if not loads:
        return "no loads"
    return ""


def locked_by_closures(chain):
    """Whether the closures of ``chain`` have at least as many rows as it has coordinates:
    no motion is left to the compiled KKT step and its reduced-Hessian test (a weld across
    two one-term strips, a loop locked straight), so neither can be built."""
    return bool(chain.constraints) and getattr(chain, "constraint_size", 0) >= chain.nq


def batch_compile(cases):
    """The batch solver's ``compile`` for ``cases`` equilibria: C (where a compiler works)
    from ``BATCH_COMPILE_MIN_CASES`` cases on, CasADi's virtual machine below."""
    return "auto" if cases >= BATCH_COMPILE_MIN_CASES else False


def peak_curvatures(flexure, q):
    r"""``(|kappa|_max, s)`` of ``flexure`` for every row of ``q`` (shape (cases, nq)):
    :meth:`~sc_casadi.model.flexure.Flexure.peak_curvature`, vectorised.

    Smooth curvature: the largest of :math:`|\kappa|` over the ends and the real roots in
    :math:`[-1, 1]` of :math:`d\kappa/d\xi` (a polynomial of degree ``n - 2``, its roots
    the eigenvalues of its companion matrices, all cases at once).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    cases = q.shape[0]
    if flexure.model != "smooth_curvature":
        out = [flexure.peak_curvature(row) for row in q] if cases else []
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])
    # Every stretch's candidates (a strip without splits is one stretch), the first largest.
    bounds, n = flexure.stretch_bounds(), flexure.n
    if not cases:
        return np.zeros(0), np.zeros(0)
    kappa, at = [], []
    for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        kk, s = _series_candidates(q[:, k * n:(k + 1) * n], b - a)
        kappa.append(kk)
        at.append(a + s)
    return first_peak(np.concatenate(kappa, axis=1), np.concatenate(at, axis=1))


def _series_candidates(q, length):
    """``(|kappa|, s)`` (cases, m) of the Legendre series ``q`` (cases, n) over
    ``[0, length]`` at the candidates of its peak: the ends and the real roots of its
    derivative."""
    cases, n = q.shape
    cand = [np.full(cases, -1.0), np.full(cases, 1.0)]
    if n > 2:
        # d kappa / d xi in the power basis, highest degree first, for every case.
        power = np.zeros((n, n - 1))
        for k in range(n):
            c = np.polynomial.legendre.leg2poly(np.polynomial.legendre.legder(np.eye(n)[k]))
            power[k, :c.size] = c
        coef = q @ power  # (cases, n - 1): ascending powers
        deg = coef.shape[1] - 1
        lead = coef[:, -1]
        live = np.any(q[:, 2:] != 0.0, axis=1) & (lead != 0.0)
        if deg >= 1 and live.any():
            c = coef[live] / lead[live, None]
            comp = np.zeros((c.shape[0], deg, deg))
            comp[:, 1:, :-1] = np.eye(deg - 1) if deg > 1 else 0.0
            comp[:, :, -1] = -c[:, :-1]
            roots = np.linalg.eigvals(comp)
            ok = (np.abs(roots.imag) < 1e-12) & (roots.real >= -1.0) & (roots.real <= 1.0)
            r = np.where(ok, roots.real, -1.0)  # a rejected root repeats an end
            full = np.full((cases, deg), -1.0)
            full[live] = r
            cand += list(full.T)
    xi = np.sort(np.stack(cand, axis=1), axis=1)
    kappa = np.abs(np.polynomial.legendre.legval(xi.T, q.T, tensor=False).T) / length
    return kappa, (xi + 1.0) * length / 2.0


def _flexure_entries(chain, q, slices):
    """Per flexure, the list of every case's ``flexures`` entry (the keys and note of
    FlexureStress.as_dict, the numbers of :func:`~sc_casadi.model.stress.section_stress`)."""
    out = {}
    cases = q.shape[0]
    for e in chain.elements:
        if e.kind != "flexure":
            continue
        qe = q[:, slices[e.name]]
        template = flexure_stress(e, qe[0]).as_dict()  # the keys, their order and the note
        kmax, at_s = peak_curvatures(e, qe)
        strain, stress, safety, over = section_stress(e, kmax)
        none = [None] * cases
        columns = {"max_curvature": kmax.tolist(), "at_s": at_s.tolist(),
                   "max_strain": strain or none, "max_stress": stress or none,
                   "safety_factor": safety or none, "over_allowable": over}
        keys = list(template)
        values = [columns[k] if k in columns else [template[k]] * cases for k in keys]
        out[e.name] = [dict(zip(keys, row)) for row in zip(*values)]
    return out


def _poses(names, arr):
    """``[{name: {x, y, angle_deg}}]`` per case from poses of shape (cases, len(names), 3)."""
    x, y, a = arr[:, :, 0].T.tolist(), arr[:, :, 1].T.tolist(), np.degrees(arr[:, :, 2]).T.tolist()
    per_name = [[{"x": xi, "y": yi, "angle_deg": ai} for xi, yi, ai in zip(*cols)]
                for cols in zip(x, y, a)]
    if not per_name:
        return [{} for _ in range(arr.shape[0])]
    return [dict(zip(names, poses)) for poses in zip(*per_name)]


def batch_answer(batch, i, load_factor, chain=None, loads=None):
    """Case ``i`` of ``batch`` as the single solve's verified
    :class:`~sc_casadi.solve.result.EquilibriumResult` (the one verdict,
    :func:`~sc_casadi.solve.path.equilibrium_result`, on the kernel's answer, with the
    kernel's multipliers as the constraint forces); a fallback case's is its single
    solve's own (``batch.ipopt``). ``chain`` and ``loads``: the case's own where they are
    not the batch's (a variant)."""
    if i in batch.ipopt:
        return batch.ipopt[i]
    chain = batch.chain if chain is None else chain
    loads = tuple(batch.loads if loads is None else loads)
    q, p, lv = batch.q[i], batch.parameters[i], batch.values[i]
    scale = chain.stiffness_scale()
    nu = batch.multipliers[i] if batch.multipliers is not None else np.zeros(0)
    known = Known(answer_key(q, p, lv, scale), nu=nu) if nu.size else None
    found = Solved(q, load_factor, BATCH_STATUS, iterations=batch.iterations,
                   method="newton", known=known)
    return equilibrium_result(found, chain=chain, loads=loads,
                              problem=problem_for(batch.chain, batch.loads, hessian=True),
                              parameters=p, values=lv, scale=scale)


def _case_reactions(batch):
    """Each case's ``reactions`` table of ``batch`` (as :func:`batch_answer`'s: from the
    kernel's multipliers, a fallback case's its single solve's), ``{}`` for a case that
    did not converge and for every case of a chain without closures or contacts."""
    chain, cases = batch.chain, batch.q.shape[0]
    if not chain.constraints:
        return [{}] * cases
    problem = problem_for(chain, batch.loads, hessian=True)
    scale = chain.stiffness_scale()
    out = []
    for i in range(cases):
        if i in batch.ipopt or not batch.converged[i]:
            out.append(dict(batch.ipopt[i].reactions) if i in batch.ipopt else {})
            continue
        q, p, lv = batch.q[i], batch.parameters[i], batch.values[i]
        nu = batch.multipliers[i] if batch.multipliers is not None else np.zeros(0)
        known = Known(answer_key(q, p, lv, scale), nu=nu) if nu.size else None
        out.append(problem.reactions(q, p, lv, scale, known))
    return out


def _batch_reaction_errors(batch, fine):
    """Per case ``{name: ReactionError}`` of ``batch``'s reactions against the refined
    ``fine``'s (:func:`~sc_casadi.analysis.accuracy.reaction_errors`, the force scale of
    each case's loads and refined reactions, of its own numbers where the cases' parameters
    differ: variants)."""
    chain, p = batch.chain, batch.parameters
    coarse, refined = _case_reactions(batch), _case_reactions(fine)
    out = []
    for i, (a, b) in enumerate(zip(coarse, refined)):
        if not a:
            out.append({})
            continue
        case = chain if (p == p[0]).all() else with_parameters(chain, p[i])
        out.append(reaction_errors(a, b, force_scale(case, batch.loads, batch.values[i],
                                                     reactions=(b,)),
                                   case.characteristic_length()))
    return out


def is_spatial(chain):
    """Whether ``chain`` is a spatial model (SE(3) poses: ``x, y, z``, ``rotation``,
    ``quaternion`` per point in its entries)."""
    return getattr(chain, "space", "") == "spatial"


def sweep_cases(batch, factors, measures=None):
    """The ``cases`` entries of a batch sweep, each by
    :func:`~sc_casadi.solve.result.equilibrium_entry` (as :meth:`EquilibriumResult.as_dict`).

    A fallback case's entry is its IPOPT result's own (``batch.ipopt``); ``measures`` is
    ``batch.measures()`` if already evaluated. With closures, and in a spatial model, every
    case's entry is its :func:`batch_answer`'s (the reactions and the KKT residual, the
    SE(3) poses and the spatial stresses are the single solve's, written by its one
    ``as_dict``).
    """
    chain = batch.chain
    if chain.constraints or is_spatial(chain):
        return [batch_answer(batch, i, float(f)).as_dict() for i, f in enumerate(factors)]
    m = batch.measures() if measures is None else measures
    model = chain.model()
    slices = chain.slices()
    q = batch.q
    names = list(slices)
    qs = [dict(zip(names, row)) for row in zip(*(q[:, s].tolist() for s in slices.values()))]
    frames = _poses(model.frame_names, m["frames"])
    points = _poses(model.point_names, m["points"])
    flex = _flexure_entries(chain, q, slices)
    fnames = list(flex)
    flexures = [dict(zip(fnames, row)) for row in zip(*flex.values())] if flex else \
        [{} for _ in range(q.shape[0])]
    its = batch.iterations
    columns = zip([float(f) for f in factors], m["energy"].tolist(),
                  m["elastic_energy"].tolist(), m["min_eigenvalue"].tolist(), qs, frames,
                  points, flexures, m["gradient_norm"].tolist(),
                  batch.relative_gradient_norm.tolist())
    # The solver entry's keys from SolverReport, each case's gradient norms in their place.
    solver = SolverReport(status=BATCH_STATUS, iterations=its, gradient_norm=math.nan,
                          relative_gradient_norm=math.nan, load_steps=1,
                          method="newton").as_dict()
    cases = [equilibrium_entry(
        converged=True, stable=True, load_factor=lf, energy=v, elastic_energy=u,
        min_eigenvalue=eig, q=qi, frames=fr, points=pt, flexures=fl,
        solver={**solver, "gradient_norm": g, "relative_gradient_norm": rel})
        for lf, v, u, eig, qi, fr, pt, fl, g, rel in columns]
    for i in np.flatnonzero(batch.neutral):  # the one verdict's event, as a single solve's
        cases[i]["events"] = [*cases[i].get("events", []), NEUTRAL_EVENT]
    for i, result in batch.ipopt.items():
        cases[i] = result.as_dict()
    return cases


def _padded(chain, fine, q):
    """Coordinates ``q`` (cases, nq) of ``chain`` for the refined ``fine``: new terms zero
    (per stretch of a split flexure: :meth:`~sc_casadi.model.assembly.Assembly.padded`)."""
    return chain.padded(np.atleast_2d(q), fine)


def _local_tips(chain, frames):
    """Each refinable flexure's tip pose in its own base frame: ``{name: (x, y, angle)}`` of
    arrays, from world frame poses (cases, frames, 3)."""
    names = list(chain.model().frame_names)
    out = {}
    for e, prox in zip(chain.elements, chain.proximal_frames()):
        if is_refinable(e):
            b, t = frames[:, names.index(prox)], frames[:, names.index(e.name)]
            c, s = np.cos(b[:, 2]), np.sin(b[:, 2])
            dx, dy = t[:, 0] - b[:, 0], t[:, 1] - b[:, 1]
            out[e.name] = (c * dx + s * dy, -s * dx + c * dy, t[:, 2] - b[:, 2])
    return out


def _refined_errors(batch, measures=None):
    """The refined solve of every case of ``batch`` and the differences it shows: a dict
    with ``converged`` and ``messages`` (per case), ``flexures`` ``{name: (n, tip
    positions, tip angles, relative peak stress errors, at_s changes)}``, ``points``
    ``{name: (positions, angles)}`` (every named point), ``frames`` (every frame, the same),
    ``max_position``, ``max_angle``, ``max_stress`` and ``max_reaction`` (lists, one per
    case), ``reactions`` (per case ``{name: ReactionError}``).
    Every refinable flexure is refined (:func:`~sc_casadi.model.flexure.finer_model`) and
    the changes times :func:`~sc_casadi.analysis.accuracy.change_factor`, as a single
    estimate; a chain whose estimate is not taken (a PRBM flexure, one at its cap:
    :func:`~sc_casadi.analysis.accuracy.unestimated`) does not come here. Without a flexure
    (rigid links and pins, exact) there is nothing to refine: every error zero, the message
    ``NO_TRUNCATION``."""
    chain, loads = batch.chain, batch.loads
    # chain order, as a single estimate
    smooth = [e.name for e in chain.elements if is_refinable(e)]
    cases = batch.q.shape[0]
    if not smooth:
        zero = [0.0] * cases
        return {"converged": [True] * cases, "messages": [NO_TRUNCATION] * cases,
                "flexures": {}, "points": {n: (zero, zero) for n in chain.point_names},
                "frames": {n: (zero, zero) for n in chain.frame_names},
                "max_position": zero, "max_angle": zero, "max_stress": zero,
                "reactions": [{}] * cases, "max_reaction": zero}
    fine = finer_model(chain)
    solver = BatchSolver(fine, loads, compile=batch_compile(cases))
    p = batch.parameters
    fb = solver.solve(batch.values, parameters=None if (p == p[0]).all() else p,
                      initial=_padded(chain, fine, batch.q))
    m = batch.measures() if measures is None else measures
    mf = fb.poses()
    k = change_factor(chain)
    coarse_tips, fine_tips = _local_tips(chain, m["frames"]), _local_tips(fine, mf["frames"])
    cs, fs = chain.slices(), fine.slices()
    peaks = peak_errors(
        {n: peak_curvatures(chain.element(n), batch.q[:, cs[n]]) for n in smooth},
        {n: peak_curvatures(fine.element(n), np.atleast_2d(fb.q)[:, fs[n]]) for n in smooth},
        {n: chain.element(n).length for n in smooth},
        load_curvatures(chain, loads, batch.values))
    flex = {}
    for name in smooth:
        a, b = coarse_tips[name], fine_tips[name]
        flex[name] = (resolution(chain.element(name)),
                      (k * np.hypot(a[0] - b[0], a[1] - b[1])).tolist(),
                      (k * np.abs(a[2] - b[2])).tolist(), (k * peaks[name][0]).tolist(),
                      peaks[name][1].tolist())
    model = chain.model()
    names = {"points": model.point_names, "frames": model.frame_names}

    def tables(poses):  # {table: {name: Pose of arrays (x, y, angle), one entry per case}}
        return {t: {n: Pose(*poses[t][:, k].T) for k, n in enumerate(names[t])}
                for t in COVERED_POSES}

    poses = pose_errors(tables(m), tables(mf), scaled_pose_error(planar_pose_error, k))
    maxp, maxa = (np.zeros(cases) + v for v in largest_pose_errors(poses))
    converged = fb.converged.tolist()
    stress = np.max([f[3] for f in flex.values()], axis=0).tolist()
    reactions = [{n: e.scaled(k) for n, e in r.items()}
                 for r in _batch_reaction_errors(batch, fb)]
    worst = [largest_reaction_error(r)[0] for r in reactions]
    messages = ["" if ok else
                f"the refined solve (n + {REFINE_BY}) did not converge: "
                f"{fb.ipopt[i].message if i in fb.ipopt else 'did not converge'}"
                for i, ok in enumerate(converged)]
    return {"converged": converged, "messages": messages, "flexures": flex,
            **{t: {n: (e.position.tolist(), e.angle.tolist()) for n, e in poses[t].items()}
               for t in COVERED_POSES},
            "max_position": [v if ok else math.nan for v, ok in zip(maxp.tolist(), converged)],
            "max_angle": [v if ok else math.nan for v, ok in zip(maxa.tolist(), converged)],
            "max_stress": [v if ok else math.nan for v, ok in zip(stress, converged)],
            "reactions": reactions,
            "max_reaction": [v if ok else math.nan for v, ok in zip(worst, converged)]}


def _spatial_estimates(batch, tolerance, lengths, measures=None):
    r"""The spatial truncation estimate
    (:func:`~sc_casadi.analysis.spatial.spatial_truncation`) of every case of ``batch``,
    the refined solves (``n + 2`` in every field of every flexure, from each case's answer
    with the new terms at zero, at its loads) batched: per flexure its tip in its own base
    frame, per point and per frame (:data:`~sc_casadi.analysis.accuracy.COVERED_POSES`)
    the distance of the positions and the
    angle of the relative rotation, :math:`\arccos((\mathrm{tr}(R_a^T R_b) - 1)/2)`; per
    flexure the relative change of its peaks
    (:func:`~sc_casadi.analysis.accuracy.spatial_peak_errors`)."""
    chain, loads = batch.chain, batch.loads
    cases = batch.q.shape[0]
    flex = {e.name for e in chain.elements if e.kind == "flexure"}
    fine = finer_model(chain, flex)  # n + 2 on twice the Magnus steps, as a single estimate
    cs, fs = chain.slices(), fine.slices()
    method = estimate_method(chain)
    start = np.zeros((cases, fine.nq))
    for name, s in fs.items():
        coarse = chain.element(name)
        start[:, s] = ([fine.element(name).padded(row, coarse) for row in batch.q[:, cs[name]]]
                       if name in flex else batch.q[:, cs[name]])
    p = batch.parameters
    fb = BatchSolver(fine, loads, compile=batch_compile(cases)).solve(
        batch.values, parameters=None if (p == p[0]).all() else p, initial=start)
    m = batch.measures() if measures is None else measures
    mf = fb.poses()
    reactions = _batch_reaction_errors(batch, fb)
    model = chain.model()
    frames = list(model.frame_names)
    index = {t: {n: k for k, n in enumerate(names)} for t, names in
             (("points", model.point_names), ("frames", frames))}
    empty = MappingProxyType({})
    out = []
    for i in range(cases):
        if not batch.converged[i]:
            out.append(AccuracyEstimate(False, "the equilibrium did not converge: nothing to "
                                               "estimate", empty, empty, math.nan, math.nan,
                                        tolerance, lengths[i], method=method))
            continue
        if not fb.converged[i]:
            why = fb.ipopt[i].message if i in fb.ipopt else "did not converge"
            out.append(AccuracyEstimate(False, f"the refined solve (n + {REFINE_BY}) did not "
                                               f"converge: {why}", empty, empty, math.nan,
                                        math.nan, tolerance, lengths[i], method=method))
            continue
        per = {}
        peaks = spatial_peak_errors(
            {n: chain.element(n).stress_summary(batch.q[i, cs[n]]) for n in flex},
            {n: fine.element(n).stress_summary(np.atleast_2d(fb.q)[i, fs[n]]) for n in flex},
            {n: chain.element(n).length for n in flex},
            spatial_yardsticks(chain, loads, batch.values[i]))
        for e, prox in zip(chain.elements, chain.proximal_frames()):
            if e.name in flex:
                pa, ra = _local3(m["frames"][i], frames, prox, e.name)
                pb, rb = _local3(mf["frames"][i], frames, prox, e.name)
                per[e.name] = FlexureAccuracy(e.name, "/".join(map(str, e.n)), PoseError(
                    float(np.linalg.norm(pa - pb)), rotation_angle(ra, rb)), *peaks[e.name])
        poses = pose_errors(*({t: Pose3Map(index[t], v[t][i].T) for t in COVERED_POSES}
                              for v in (m, mf)), spatial_pose_error)
        max_position, max_angle = largest_pose_errors(poses)
        out.append(AccuracyEstimate(
            True, "", MappingProxyType(per), MappingProxyType(poses["points"]), max_position,
            max_angle, tolerance, lengths[i],
            max_stress=max((f.max_stress for f in per.values()), default=0.0),
            frames=MappingProxyType(poses["frames"]),
            reactions=MappingProxyType(reactions[i]),
            max_reaction=largest_reaction_error(reactions[i])[0], method=method))
    return out


def _local3(poses, names, prox, name):
    """Frame ``name``'s position and rotation in frame ``prox``'s, from one case's world
    pose columns (frames, 12): ``x, y, z`` and the rotation row-major."""
    b, t = poses[names.index(prox)], poses[names.index(name)]
    rb = b[3:].reshape(3, 3)
    return rb.T @ (t[:3] - b[:3]), rb.T @ t[3:].reshape(3, 3)


def _unestimated(batch, tolerance, lengths):
    """Every case's estimate where none is taken (:func:`unestimated`: a PRBM flexure, or
    one that cannot be refined, its ``n`` at ``MAX_TERMS`` or its segments above half
    ``MAX_SEGMENTS``), as a single estimate says; else None."""
    why = unestimated(batch.chain)
    if not why:
        return None
    empty = MappingProxyType({})
    method = estimate_method(batch.chain)
    return [AccuracyEstimate(False, why, empty, empty, math.nan, math.nan, tolerance, length,
                             max_stress=math.nan, method=method)
            for length in lengths]


def batch_accuracy(batch, tolerance, measures=None, lengths=None):
    """The truncation estimate (:class:`AccuracyEstimate`) of every case of ``batch``, the
    refined solves batched (see the module docstring); a list, one per case. ``lengths``:
    each case's characteristic length, where the cases' parameters differ."""
    chain = batch.chain
    cases = batch.q.shape[0]
    lengths = [chain.characteristic_length()] * cases if lengths is None else list(lengths)
    none = _unestimated(batch, tolerance, lengths)
    if none is not None:
        return none
    if is_spatial(chain):
        return _spatial_estimates(batch, tolerance, lengths, measures)
    err = _refined_errors(batch, measures)
    method = estimate_method(chain)
    out = []
    for i, ok in enumerate(err["converged"]):
        flexures = {n: FlexureAccuracy(name=n, n=f[0],
                                       tip=PoseError(position=f[1][i], angle=f[2][i]),
                                       max_stress=f[3][i], at_s=f[4][i])
                    for n, f in err["flexures"].items()} if ok else {}
        pts, frs = ({n: PoseError(position=f[0][i], angle=f[1][i])
                     for n, f in err[t].items()} if ok else {} for t in COVERED_POSES)
        out.append(AccuracyEstimate(converged=ok, message=err["messages"][i],
                                    flexures=MappingProxyType(flexures),
                                    points=MappingProxyType(pts), frames=MappingProxyType(frs),
                                    max_position=err["max_position"][i],
                                    max_angle=err["max_angle"][i], tolerance=tolerance,
                                    length=lengths[i], max_stress=err["max_stress"][i],
                                    reactions=MappingProxyType(err["reactions"][i]),
                                    max_reaction=err["max_reaction"][i], method=method))
    return out


def accuracy_entries(batch, tolerance, measures=None):
    """The ``accuracy`` entry (:meth:`AccuracyEstimate.as_dict`) and warning of every case of
    ``batch``, built from columns (:func:`estimate_entries`): 10,000 cases in milliseconds."""
    chain = batch.chain
    cases = batch.q.shape[0]
    length = chain.characteristic_length()
    lengths = [length] * cases
    none = _unestimated(batch, tolerance, lengths)
    if none is not None:
        return [e.as_dict() for e in none], [e.warning for e in none]
    if is_spatial(chain):  # the estimates' own entries and warnings, as a single solve's
        estimates = _spatial_estimates(batch, tolerance, lengths, measures)
        return [e.as_dict() for e in estimates], [e.warning for e in estimates]
    err = _refined_errors(batch, measures)
    entries = estimate_entries(converged=err["converged"], messages=err["messages"],
                               flexures=err["flexures"], points=err["points"],
                               max_position=err["max_position"], max_angle=err["max_angle"],
                               tolerance=tolerance, length=lengths,
                               max_stress=err["max_stress"], frames=err["frames"],
                               reactions=[{k: v.as_dict() for k, v in r.items()}
                                          for r in err["reactions"]],
                               max_reaction=err["max_reaction"],
                               method=estimate_method(chain))
    warnings = [""] * cases
    flex = err["flexures"].items()
    for i, entry in enumerate(entries):
        if entry["converged"] and not entry["within_tolerance"]:
            warnings[i] = truncation_warning(
                max_position=err["max_position"][i], max_angle=err["max_angle"][i],
                tolerance=tolerance, length=length,
                flexures=[(name, n, pos[i], rel[i]) for name, (n, pos, _, rel, _) in flex],
                max_stress=err["max_stress"][i], max_reaction=err["max_reaction"][i],
                reaction=largest_reaction_error(err["reactions"][i])[1],
                discrete=discrete_flexures(chain))
    return entries, warnings


def annotate_cases(batch, cases, runner, measures=None):
    """Add to each batch-solved case entry what :meth:`Runner.annotate` adds to an IPOPT one
    (the truncation estimate and its warning, the PRBM's warning); a fallback case gets the
    runner's own annotation."""
    if runner.estimate:
        entries, warnings = accuracy_entries(batch, runner.tolerance, measures)
    prbm = prbm_warning(batch.chain, batch.loads)
    for i, entry in enumerate(cases):
        if i in batch.ipopt:
            continue
        notes = []
        if runner.estimate:
            entry["accuracy"] = entries[i]
            notes.append(warnings[i])
        notes.append(prbm)
        entry["events"] = list(entry.get("events", [])) + [n for n in notes if n]
    for i, result in batch.ipopt.items():
        runner.annotate(result, cases[i])
    return cases


# -- variants that change numbers only --------------------------------------------------------

def shared_structure(variants):
    """Whether every variant's model and loads have the structure of the first (numbers
    differ only: one compiled kernel serves them all) and their analyses and solver
    settings are the same."""
    if len(variants) < 2:
        return False
    first = variants[0].scenario
    key = (first.chain.structure(), load_structure(first.loads))
    same = [(v.scenario.chain.structure(), load_structure(v.scenario.loads)) == key
            and v.scenario.analyses == first.analyses
            and (v.scenario.data.get("solver") or {}) == (first.data.get("solver") or {})
            and v.scenario.auto_n == first.auto_n
            for v in variants[1:]]
    return all(same)


def presolve_variants(variants, runners, options):
    """Solve the equilibrium ``options`` (an equilibrium analysis's options) of every
    variant as one batch and hand each variant's :class:`Runner` its answer and estimate.

    Returns the :class:`~sc_casadi.solve.batch.BatchResult` and the solver's note (why the
    kernel is not compiled, or empty), or None when the batch does not apply
    (see :func:`batch_reason`).
    """
    first = variants[0].scenario
    r0 = runners[0]
    if options.get("initial") or options.get("perturbation") or options.get("load_steps"):
        return None
    if r0.auto_n or batch_reason(first.chain, first.loads, method=r0.method, cases=len(variants),
                                 formulation=r0.solver_kw.get("formulation", "auto")):
        return None
    lf = float(options.get("load_factor", 1.0))
    values = np.array([lf * load_values(v.scenario.loads) for v in variants])
    params = np.array([v.scenario.chain.parameters() for v in variants])
    solver = BatchSolver(first.chain, first.loads, compile=batch_compile(len(variants)))
    batch = solver.solve(values, parameters=params)
    results = []
    for i, (v, runner) in enumerate(zip(variants, runners)):
        res = batch_answer(batch, i, lf, v.scenario.chain, v.scenario.loads)
        runner.seed(options, res)
        results.append(res)
    if r0.estimate:
        lengths = [v.scenario.chain.characteristic_length() for v in variants]
        for runner, res, est in zip(runners, results,
                                    batch_accuracy(batch, r0.tolerance, lengths=lengths)):
            runner.seed_estimate(res, est)
    return batch, solver.note
