"""The ``sweep`` analysis: equilibria along a range of load factors, each from the last, and
the force-deflection curve of one point; on the compiled batch path where it applies
(:mod:`sc_casadi.scenario.batchrun`), else by IPOPT, the entry's ``solve_path`` says which."""

import contextlib
import math

import numpy as np

from ...analysis.equilibrium import SweepResult, sweep_equilibrium
from ...analysis.spatial import rotation_angle
from ...plotting.contact_sweep import contact_sweep_figure
from ...plotting.sweep import spatial_sweep_figure, sweep_figure
from ...solve.batch import BatchSolver
from ..batchrun import (
    annotate_cases,
    batch_compile,
    batch_reason,
    is_spatial,
    paused_gc,
    sweep_cases,
)
from ..diagnosis import stall_cause
from ..options import sweep_options
from ..results import JsonReady, jsonable
from ..results_schema import SWEEP_RESULT
from ..schema import SWEEP
from ..text import number
from .base import AnalysisKind, note_lines, register, state_word
from .contact_sweep import contact_path_lines, contact_sweep
from .equilibrium import as_solved, n_auto_entry

__all__ = ["SweepKind"]


class SweepKind(AnalysisKind):
    name = "sweep"
    spec = SWEEP
    result_schema = SWEEP_RESULT
    plot_data_key = "cases"
    options = staticmethod(sweep_options)

    def run(self, runner, analysis):
        o = analysis.options
        factors = o["load_factors"]
        if runner.scenario.contacts:  # contacts along flexures: the contact solver
            with _progress_bar(runner.progress, len(factors)) as progress:
                results, entry = contact_sweep(runner, o, progress)
            entry["curve"] = _curve(runner.chain, entry["cases"], o["point"])
            return results, entry
        chain = runner.auto_chain(max(factors, key=abs))
        reason = batch_reason(chain, runner.loads, method=runner.method, shapes=runner.shapes,
                              cases=len(factors),
                              formulation=runner.solver_kw.get("formulation", "auto"))
        if not reason:
            batch, entry = self._batch(runner, chain, o)
            entry.update(n_auto_entry(runner, chain))
            return batch, entry
        with _progress_bar(runner.progress, len(factors)) as progress:
            sw = sweep_equilibrium(chain, runner.loads, factors, initial=o["initial"],
                                   progress=progress, method=runner.solve_method,
                                   **runner.solver_kw)
        entry = dict(sw.as_dict())
        for case, case_entry in zip(sw.cases, entry["cases"]):
            runner.annotate(case, case_entry)
        entry["curve"] = _curve(chain, entry["cases"], o["point"])
        entry["message"] = sw.message  # the first failing case's reason, or empty
        bad = [i for i, c in enumerate(sw.cases) if not c.converged]
        if bad:  # where the path stopped, and why it may have
            reached = factors[bad[0] - 1] if bad[0] > 0 else 0.0
            cause = runner.certain_cause() or stall_cause(
                reached, max(factors, key=abs), runner.critical_load_factor(),
                before=factors[bad[0]])
            if cause:
                entry["likely_cause"] = cause
                entry["message"] = "; ".join(m for m in (entry["message"],
                                                         f"likely cause: {cause}") if m)
        entry["solve_path"] = {"method": runner.solve_method.replace("auto", "single"),
                               "note": reason, "backend": None,
                               "fallback": []}
        entry.update(n_auto_entry(runner, chain))
        return sw, entry

    def _batch(self, runner, chain, o):
        """The sweep on the compiled batch path (:mod:`sc_casadi.scenario.batchrun`)."""
        factors = o["load_factors"]
        initial = None if o["initial"] is None else chain.stack(o["initial"])
        solver = BatchSolver(chain, runner.loads, compile=batch_compile(len(factors)))
        with _progress_bar(runner.progress, len(factors)) as progress:
            batch = solver.sweep(factors, initial=initial)
            if progress is not None:  # the batch solves every case at once
                for i in range(len(factors)):
                    progress(i, None)
        # With closures or in space each case's entry is its single answer's (sweep_cases),
        # and the estimate reads only the poses: no Hessian of every case for nothing.
        m = batch.poses() if chain.constraints or is_spatial(chain) else batch.measures()
        with paused_gc():
            cases = annotate_cases(batch, sweep_cases(batch, factors, m), runner, m)
            return batch, self._batch_entry(batch, chain, cases, factors, o, solver)

    def _batch_entry(self, batch, chain, cases, factors, o, solver):
        """The sweep's entry from the batch path's case entries."""
        failed = SweepResult(tuple(factors), tuple(batch.ipopt[i] for i in sorted(batch.ipopt)))
        # The cases the kernel solved are plain data from their arrays; IPOPT's cases, a
        # closed mechanism's (its single solve's entries) and estimates that failed (NaN)
        # are made JSON-ready here, so the runner need not walk every case again.
        reasons = {}
        closed = bool(chain.constraints) or is_spatial(chain)
        for i, case in enumerate(cases):
            if closed or i in batch.ipopt or not (case.get("accuracy") or {}).get("converged",
                                                                                 True):
                cases[i] = jsonable(case, f"cases[{i}]", reasons)
        entry = {"type": "sweep", "converged": bool(batch.converged.all()),
                 "load_factors": list(factors), "cases": cases,
                 "curve": _curve(chain, cases, o["point"]), "message": failed.message,
                 "solve_path": {"method": "batch", "note": solver.note,
                                "backend": batch.backend,
                                "fallback": np.flatnonzero(batch.fallback).tolist()}}
        ready = JsonReady((k, v if k == "cases" else jsonable(v, k, reasons))
                          for k, v in entry.items())
        if reasons:
            ready["null_reasons"] = dict(sorted(reasons.items()))
        return ready

    def summary_lines(self, entry, length_unit, force_unit, label=None):
        label = self.name if label is None else label
        if "cases" not in entry:
            return super().summary_lines(entry, length_unit, force_unit, label)
        cases = entry["cases"]
        good = sum(1 for c in cases if c.get("converged"))
        lf = entry.get("load_factors") or [None]
        curve = entry.get("curve") or {}
        disp = [d for d in curve.get("displacement") or [] if d is not None]
        lines = [f"{label}: {state_word(entry)}; {len(cases)} cases, load factor "
                 f"{number(lf[0])} to {number(lf[-1])}, {good} converged"]
        if disp:
            lines.append(f"     {curve.get('point')} displacement from rest: "
                         f"{number(min(disp), 5)} to {number(max(disp), 5)} {length_unit}")
        lines += _path_lines(entry.get("solve_path"))
        lines += contact_path_lines(entry.get("contact_path"), length_unit, force_unit)
        return lines + note_lines(entry)

    def plots(self, scenario, entry, title):
        """The shapes and the force-deflection curve; with contacts along flexures the
        strips on the surfaces along the sweep, the curve, the contact regions and the
        resultants (:func:`~sc_casadi.plotting.contact_sweep.contact_sweep_figure`); in a
        spatial model the shapes in 3-D, then the numbers against the load
        (:func:`~sc_casadi.plotting.sweep.spatial_sweep_figure`, file ``NN-sweep-2``)."""
        if scenario is not None and scenario.contacts:
            if not entry.get("contact_path"):
                return []
            return [lambda: contact_sweep_figure(scenario, entry, title)]
        scenario = as_solved(scenario, entry.get("n_auto"))
        makers = super().plots(scenario, entry, title)
        if makers and is_spatial(scenario.chain):
            makers.append(lambda: spatial_sweep_figure(scenario, entry, title))
        return makers

    def figure(self, scenario, entry, title):
        return sweep_figure(scenario, entry, title)


def _path_lines(path):
    """One line: which path solved the sweep (batch: how many cases fell back to IPOPT)."""
    if not path:
        return []
    if path.get("method") == "batch":
        back = path.get("fallback") or []
        tail = (f"; {len(back)} case{'s' if len(back) != 1 else ''} (first: case {back[0]}) "
                f"by the single-solve path" if back else "")
        return [f"     solved on the batch path ({path.get('backend')} Newton){tail}"]
    if path.get("method") == "contact":
        return [f"     solved by the {path['note']}"]
    if path.get("method") == "single":
        return ["     solved case by case (Newton on the exact Hessian, IPOPT where it fails)"]
    return [f"     solved by IPOPT ({path['note']})"] if path.get("note") else []


@contextlib.contextmanager
def _progress_bar(enabled, total):
    """A tqdm bar on stderr for the cases of a sweep; yields the ``progress`` callback."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm  # only when stderr is a terminal: tqdm's import is not free

    bar = tqdm(total=total, desc="sweep", unit="case", leave=False, dynamic_ncols=True)
    try:
        yield lambda i, case: bar.update(1)
    finally:
        bar.close()


def _curve(chain, cases, name):
    """The force-deflection curve of point (or frame) ``name`` from the case entries."""
    rest = _rest_poses(chain)
    r = rest.get(name)
    poses = [case["points"].get(name) or case["frames"].get(name) for case in cases]
    x, y = [pose["x"] for pose in poses], [pose["y"] for pose in poses]
    if getattr(chain, "space", "") == "spatial":  # x, y, z; angle_deg: the turn from rest
        return spatial_curve(name, r, poses)
    return {"point": name, "rest": r.as_dict(), "x": x, "y": y,
            "angle_deg": [pose["angle_deg"] for pose in poses],
            "displacement": [math.hypot(xi - r.x, yi - r.y) for xi, yi in zip(x, y)]}


def spatial_curve(name, rest, poses):
    """A spatial sweep's curve: ``x, y, z``, the displacement from rest and ``angle_deg``,
    the angle of the rotation from the rest orientation [degrees]."""
    p0, r0 = rest.position, rest.rotation
    pos = [np.array([p["x"], p["y"], p["z"]]) for p in poses]
    turn = [math.degrees(rotation_angle(r0, np.array(p["rotation"]))) for p in poses]
    return {"point": name, "rest": rest.as_dict(), "x": [float(v[0]) for v in pos],
            "y": [float(v[1]) for v in pos], "z": [float(v[2]) for v in pos],
            "angle_deg": turn,
            "displacement": [float(np.linalg.norm(v - p0)) for v in pos]}


def _rest_poses(chain):
    """World poses of every frame and point of the unloaded chain (points win on a clash)."""
    frames, points, _ = chain.model().evaluate(chain.rest(), chain.parameters())
    return {**frames, **points}


register(SweepKind())
