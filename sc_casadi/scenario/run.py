"""Running a scenario: every analysis in order, for every variant, into the results dict."""

import json
import os
from dataclasses import dataclass

import numpy as np

from ..analysis.accuracy import estimate_truncation, prbm_warning, solve_to_tolerance
from ..analysis.buckling import buckled_guess, buckling_loads
from ..analysis.equilibrium import solve_equilibrium
from ..analysis.spatial import spatial_to_tolerance, spatial_truncation
from ..errors import ScCasadiError
from ..version import __version__
from .analyses import kind
from .batchrun import presolve_variants, shared_structure
from .diagnosis import free_pin_causes, limited, run_warnings, stall_cause
from .grid import grid_table
from .results import JsonReady, jsonable
from .schema import default

__all__ = ["RunResult", "Runner", "run_scenario", "BATCHED_KINDS"]

# The analysis kinds whose equilibria the variants of a numbers-only grid share in one batch.
BATCHED_KINDS = ("equilibrium", "stiffness")


# -- running ----------------------------------------------------------------------------------

@dataclass
class RunResult:
    """What :func:`run_scenario` returns.

    Attributes
    ----------
    results : dict
        The ``results.json`` content (JSON-ready, no NaN).
    raw : list
        The result objects of the analyses (``EquilibriumResult``, ...), or ``None`` for an
        analysis that raised; with variants, one such list per variant.
    internal_errors : list of str
        Unexpected exceptions (bugs), one line each; their analyses count as failed.
    """

    results: dict
    raw: list
    internal_errors: list

    @property
    def converged(self):
        return self.results["converged"]


class Runner:
    """What the analyses of one scenario share: its chain and loads, the solver settings, the
    progress flag, and the equilibria solved so far (a stiffness analysis reuses the
    equilibrium analysis's solution). Each analysis runs through its kind's
    :meth:`AnalysisKind.run`.
    """

    def __init__(self, scenario, progress, shapes=False):
        self.scenario = scenario
        self.shapes = shapes
        self.chain, self.loads = scenario.chain, scenario.loads
        self.progress = progress
        self._equilibria = {}
        # Only the settings the scenario gives are passed on (the core's defaults otherwise).
        solver = scenario.data.get("solver") or {}
        self.solver_kw = {}
        if "max_iter" in solver:
            self.solver_kw["options"] = {"max_iter": int(solver["max_iter"])}
        if "formulation" in solver:
            self.solver_kw["formulation"] = solver["formulation"]
        # auto: sweeps (and variants that change numbers only) on the compiled batch path
        # where it applies; ipopt: every equilibrium by IPOPT (the robust path).
        self.method = solver.get("method", default("solver.method"))
        # What a single solve takes: 'batch' is a choice between many-case paths.
        self.solve_method = "ipopt" if self.method == "ipopt" else "auto"
        accuracy = scenario.data.get("accuracy") or {}
        self.estimate = bool(accuracy.get("estimate", default("accuracy.estimate")))
        self.auto_n = dict(scenario.auto_n)
        # The one tolerance every answer of the scenario is judged by and n: auto refines to:
        # the tighter of accuracy.tolerance and the n: auto flexures' (an answer is never
        # refined to a looser tolerance than it is then held to).
        self.tolerance = min([float(accuracy.get("tolerance", default("accuracy.tolerance"))),
                              *self.auto_n.values()])
        self._estimates = {}  # id(result) -> (result, AccuracyEstimate)

    @staticmethod
    def _key(opts):
        return (json.dumps(opts.get("initial"), sort_keys=True),
                json.dumps(opts.get("perturbation"), sort_keys=True), opts.get("load_steps"),
                opts.get("load_factor", 1.0))

    def seed(self, opts, result):
        """Take ``result`` as the equilibrium for ``opts`` (solved elsewhere, in a batch)."""
        self._equilibria[self._key(opts)] = result

    def seed_estimate(self, result, estimate):
        """Take ``estimate`` as the truncation estimate of ``result`` (batched elsewhere)."""
        self._estimates[id(result)] = (result, estimate)

    def equilibrium(self, opts):
        """The equilibrium for the options ``opts`` (solved once per distinct options)."""
        initial = opts.get("initial")
        pert = opts.get("perturbation")
        key = self._key(opts)
        if key not in self._equilibria:
            if pert:
                # A ModelError (no such mode) fails this analysis with its message.
                initial = buckled_guess(self.chain, self.loads, **pert)
            res = solve_equilibrium(
                self.chain, self.loads, initial=initial, load_steps=opts.get("load_steps"),
                load_factor=opts.get("load_factor", 1.0), method=self.solve_method,
                **self.solver_kw)
            if self.auto_n and res.converged:
                # n: auto: the flexures that need it gain terms until the estimate is met.
                to_tolerance = (spatial_to_tolerance if getattr(res.chain, "space", "")
                                == "spatial" else solve_to_tolerance)
                res, est = to_tolerance(res, set(self.auto_n), tolerance=self.tolerance,
                                        **self.solver_kw)
                self._estimates[id(res)] = (res, est)
            self._equilibria[key] = res
        return self._equilibria[key]

    def auto_chain(self, load_factor):
        """The chain whose ``n: auto`` flexures have the terms the largest load of a sweep
        needs (the chain as given without ``n: auto``)."""
        if not self.auto_n:
            return self.chain
        return self.equilibrium({"load_factor": load_factor}).chain

    def accuracy(self, result):
        """The truncation estimate of ``result`` (None when the scenario turns it off)."""
        if id(result) in self._estimates:
            return self._estimates[id(result)][1]
        if not self.estimate:
            return None
        truncation = (spatial_truncation if getattr(result.chain, "space", "") == "spatial"
                      else estimate_truncation)
        est = truncation(result, tolerance=self.tolerance, **self.solver_kw)
        self._estimates[id(result)] = (result, est)  # the result keeps its id alive
        return est

    def critical_load_factor(self):
        """The load pattern's first positive critical load factor about the unloaded
        mechanism (None: none found, or it could not be computed); computed once."""
        if not hasattr(self, "_critical"):
            try:
                res = buckling_loads(self.chain, self.loads, count=1)
                self._critical = res.critical_load_factor if res.converged else None
            except ScCasadiError:
                self._critical = None
        return self._critical

    def certain_cause(self):
        """Why every solve at a load factor but 0 fails, known without solving (a free pin
        that only moments load beyond: :func:`free_pin_causes`), or empty."""
        return "; ".join(free_pin_causes(self.scenario, self.chain, self.loads))

    def diagnose(self, result, entry, requested):
        """For a failed solve: the load factor asked for and reached, and the likely
        cause (a buckling load of the pattern near or below where it stalled), in
        ``entry`` and its message."""
        if result.converged or not getattr(result, "loads", None):
            return entry
        reached = float(result.load_factor)
        entry["requested_load_factor"] = float(requested)
        cause = self.certain_cause() or stall_cause(
            reached, float(requested),
            self.critical_load_factor() if reached < requested else None)
        if cause:
            entry["likely_cause"] = cause
            entry["message"] = "; ".join(m for m in (entry.get("message"),
                                                     f"likely cause: {cause}") if m)
        return entry

    def annotate(self, result, entry):
        """Add the truncation estimate and its warning, and the PRBM's, to ``entry``."""
        est = self.accuracy(result)
        notes = []
        if est is not None:
            entry["accuracy"] = est.as_dict()
            notes.append(est.warning)
        notes.append(prbm_warning(result.chain, result.loads))
        entry["events"] = list(entry.get("events", [])) + [n for n in notes if n]
        if self.shapes:
            entry["shapes"] = {
                name: {"s": c["s"].tolist(), "x": c["x"].tolist(), "y": c["y"].tolist(),
                       "angle_deg": np.degrees(c["angle"]).tolist(),
                       "curvature": c["curvature"].tolist(),
                       "stress": None if c["stress"] is None else c["stress"].tolist()}
                for name, c in result.shapes().items()}
        return entry


def run_scenario(scenario, *, progress=False, shapes=False):
    """Run every analysis of ``scenario`` in order (for every variant, if it has variants).

    Parameters
    ----------
    scenario : Scenario
    progress : bool
        Show a tqdm progress bar on stderr during sweeps.
    shapes : bool
        Add every flexure's sampled centre line to each equilibrium entry (and sweep case)
        as ``shapes`` (see :meth:`EquilibriumResult.shapes`).

    Returns
    -------
    RunResult
        ``results`` is the ``results.json`` dict: ``sc_casadi_version``, ``scenario``,
        ``description``, ``units``, ``converged`` (every analysis succeeded), ``failures``
        and ``analyses`` (in file order, each with ``type``, ``converged`` and ``message``).
        With variants, ``analyses`` is empty and ``variants`` holds per variant its
        ``name``, ``description``, ``set``, ``converged``, ``failures`` and ``analyses``;
        the top-level ``converged`` is that of every variant, and each top-level failure
        names its ``variant``. ``raw`` then holds one list per variant.
        An analysis that raises does not stop the others: a :class:`ScCasadiError` makes
        it a failed entry, any other exception also lands in ``internal_errors``.
    """
    results = {
        "sc_casadi_version": __version__,
        "scenario": scenario.name,
        "description": scenario.description,
        "units": dict(scenario.units),
    }
    if not scenario.variants:
        entries, raw, internal = _run_analyses(scenario, progress, shapes=shapes)
        failures = _failures(entries)
        results.update(converged=not failures, failures=failures, analyses=entries)
        _warn(results, run_warnings(scenario, entries))
        return RunResult(results=results, raw=raw, internal_errors=internal)
    variants, raw, internal, failures = [], [], [], []
    runners = [Runner(v.scenario, progress, shapes) for v in scenario.variants]
    method = _presolve(scenario.variants, runners)
    for v, runner in zip(scenario.variants, runners):
        entries, vraw, vinternal = _run_analyses(v.scenario, progress, shapes=shapes,
                                                 where=f"variant {v.name!r}, ", runner=runner)
        vfailures = _failures(entries)
        variants.append({"name": v.name, "description": v.description,
                         "set": jsonable(v.set), "converged": not vfailures,
                         "failures": vfailures, "analyses": entries})
        failures += [{"variant": v.name, **f} for f in vfailures]
        raw.append(vraw)
        internal += vinternal
    results.update(converged=not failures, failures=failures, analyses=[], variants=variants)
    _warn(results, run_warnings(scenario, [vres["analyses"] for vres in variants]))
    spec = scenario.data.get("variants")
    if isinstance(spec, dict):
        results["grid"] = grid_table(spec["grid"], variants, method)
    return RunResult(results=results, raw=raw, internal_errors=internal)


def _warn(results, warnings):
    """Add ``warnings`` (answers outside the model's range: :mod:`.diagnosis`) to the
    results as ``warnings``, when there are any."""
    if warnings:
        results["warnings"] = limited(warnings)


def _presolve(variants, runners):
    """Solve the equilibria that the variants' analyses share as one batch per distinct
    options, when the variants change numbers only (:func:`shared_structure`); the
    ``method`` note: which path ran, and why."""
    if not shared_structure(variants):
        return {"method": "per-variant", "note": "the variants differ in structure (or in "
                                                 "their analyses): each is solved on its own",
                "fallback": []}
    seen, method = [], {"method": "per-variant", "note": "", "fallback": []}
    for a in variants[0].scenario.analyses:
        if a.kind not in BATCHED_KINDS or a.options in seen:
            continue
        seen.append(a.options)
        solved = presolve_variants(variants, runners, a.options)
        if solved is None:
            method["note"] = "the batch path does not apply to the equilibrium options or model"
            return method
        batch, note = solved
        method = {"method": "batch", "note": note, "backend": batch.backend,
                  "fallback": sorted(set(method["fallback"])
                                     | {int(i) for i in np.flatnonzero(batch.fallback)})}
    if not seen:
        method["note"] = "no equilibrium or stiffness analysis to batch"
    return method


def _run_analyses(scenario, progress, where="", shapes=False, runner=None):
    """The entries, result objects and internal errors of ``scenario``'s analyses."""
    runner = Runner(scenario, progress, shapes) if runner is None else runner
    entries, raw, internal = [], [], []
    for a in scenario.analyses:
        try:
            obj, entry = kind(a.kind).run(runner, a)
        except ScCasadiError as exc:
            obj, entry = None, _failed_entry(a, str(exc))
        except Exception as exc:  # noqa: BLE001 - a bug must not lose the other analyses
            text = f"internal error in {where}{a.path}: {type(exc).__name__}: {exc}"
            internal.append(text)
            if os.environ.get("SC_CASADI_DEBUG"):
                raise
            obj, entry = None, _failed_entry(a, text)
        entry.setdefault("message", "")
        entry["converged"] = bool(entry.get("converged", False))
        reasons = {}
        entry = dict(entry) if isinstance(entry, JsonReady) else jsonable(entry, "", reasons)
        if reasons:
            entry["null_reasons"] = dict(sorted({**entry.get("null_reasons", {}),
                                                 **reasons}.items()))
        entries.append(entry)
        raw.append(obj)
    return entries, raw, internal


def _failures(entries):
    return [{"index": i, "type": e["type"], "message": e["message"] or "did not converge"}
            for i, e in enumerate(entries) if not e["converged"]]


def _failed_entry(a, message):
    return {"type": a.kind, "converged": False, "message": message}
