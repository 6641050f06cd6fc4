r"""The ``sweep`` of a model with contacts along flexures: a grasp closing step by step.

Each load factor of the sweep is one contact equilibrium
(:func:`~sc_casadi.solve.contact.solve_contact`), started from the step before: its layout
(the pieces the strip is split into at the contact boundaries) and its coordinates start the
solve at the new load, and the region ends are solved for anew (a pattern the ends cannot
follow, a contact that opens or a new one, is solved from rest). A step that fails is
reported and the next starts from the last step that converged.

Each case is the equilibrium entry of a contact solve (``contacts``: resultant, regions,
forces, gap, tension; ``layouts``; the truncation estimate when ``accuracy.estimate`` is
on). The entry adds ``contact_path``: per contact, one value per case of

* ``active`` (it touches), ``force`` (the resultant on the strip, ``[fx, fy]``) and
  ``magnitude`` (its length),
* ``regions`` (each region's ``[from_s, to_s]``: a point contact has them equal) and
  ``contact_length`` (the arc length in contact, summed over the regions),

the data of the sweep's contact plot (:func:`~sc_casadi.plotting.contact_sweep.
contact_sweep_figure`) and of its summary table.

Examples
--------
>>> cases = [{"converged": True, "load_factor": 0.5, "contacts": {"m": {
...     "active": True, "force": [0.0, 3.0], "regions": [{"from_s": 0.0, "to_s": 0.4}]}}}]
>>> path = contact_path(cases)
>>> path["m"]["contact_length"], path["m"]["magnitude"]
([0.4], [3.0])
"""

import math

from ...solve.contact import solve_contact
from ..text import number, table
from .equilibrium import contact_entry

__all__ = ["contact_sweep", "contact_path", "contact_path_lines", "CONTACT_SOLVE_NOTE"]

CONTACT_SOLVE_NOTE = ("contact solver (contacts along flexures), each step started from the "
                      "last one's layout and coordinates")


def contact_sweep(runner, options, progress=None):
    """The sweep ``options`` (``load_factors``) of the runner's scenario, whose model has
    contacts along flexures: ``(results, entry)``, the
    :class:`~sc_casadi.solve.contact.ContactResult` of every step and the sweep's entry
    (without its ``curve``, which the sweep kind adds)."""
    factors = options["load_factors"]
    results, cases, last = [], [], None
    for i, lam in enumerate(factors):
        res = solve_contact(runner.chain, runner.loads, runner.scenario.contacts,
                            options=runner.solver_kw.get("options"), load_factor=float(lam),
                            truncation=runner.estimate, start=last)
        if res.converged:
            last = res
        results.append(res)
        cases.append(contact_entry(runner, res))
        if progress is not None:
            progress(i, res)
    bad = [i for i, c in enumerate(cases) if not c["converged"]]
    message = (f"case {bad[0]} (load factor {factors[bad[0]]:g}) failed: "
               f"{cases[bad[0]].get('message') or 'no reason given'}" if bad else "")
    entry = {"type": "sweep", "converged": not bad, "load_factors": list(factors),
             "cases": cases, "contact_path": contact_path(cases), "message": message,
             "solve_path": {"method": "contact", "note": CONTACT_SOLVE_NOTE, "backend": None,
                            "fallback": []}}
    return results, entry


def contact_path(cases):
    """Per contact along a flexure, its state in every case (None where the case failed):
    ``load_factor``, ``active``, ``force``, ``magnitude``, ``regions`` (``[from_s, to_s]``
    each) and ``contact_length``."""
    names = []
    for c in cases:
        names += [n for n in (c.get("contacts") or {}) if n not in names]
    out = {}
    for name in names:
        path = {k: [] for k in ("load_factor", "active", "force", "magnitude", "regions",
                                "contact_length")}
        for c in cases:
            entry = (c.get("contacts") or {}).get(name) if c.get("converged") else None
            path["load_factor"].append(c.get("load_factor"))
            if entry is None:
                for k in ("active", "force", "magnitude", "regions", "contact_length"):
                    path[k].append(None)
                continue
            regions = [[float(r["from_s"]), float(r["to_s"])] for r in entry["regions"]]
            force = [float(v) for v in entry["force"]]
            path["active"].append(bool(entry["active"]))
            path["force"].append(force)
            path["magnitude"].append(math.hypot(*force))
            path["regions"].append(regions)
            path["contact_length"].append(sum(b - a for a, b in regions))
        out[name] = path
    return out


def contact_path_lines(path, length_unit, force_unit, limit=12):
    """The summary's table of a contact sweep: per contact and case its state, regions and
    resultant (at most ``limit`` rows a contact, evenly spread, the last case always)."""
    lines = []
    for name, p in (path or {}).items():
        count = len(p["load_factor"])
        picks = sorted({round(k * (count - 1) / max(limit - 1, 1)) for k in range(limit)}) \
            if count > limit else range(count)
        rows = [("load factor", "state", f"regions (s) [{length_unit}]",
                 f"in contact [{length_unit}]", f"|force| [{force_unit}]")]
        for i in picks:
            if p["active"][i] is None:
                rows.append((number(p["load_factor"][i]), "FAILED", "", "", ""))
                continue
            regions = ", ".join(number(a, 5) if a == b else f"{number(a, 5)}-{number(b, 5)}"
                                for a, b in p["regions"][i])
            rows.append((number(p["load_factor"][i]),
                         "touching" if p["active"][i] else "open", regions or "-",
                         number(p["contact_length"][i], 5), number(p["magnitude"][i], 5)))
        lines += [f"     contact {name} along the sweep:"] + table(rows)
        if count > limit:
            lines.append(f"     ... {count} cases in all, in results.json")
    return lines
