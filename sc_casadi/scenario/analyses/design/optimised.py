"""The optimised scenario: the scenario file with a design's optimal values written in.

Every other line stays as written (:func:`~sc_casadi.scenario.yamlio.edit_yaml`): the
design's variables set at their key paths (:func:`scenario_sets`), each flexure's ``n`` the
design raised to be accurate (:func:`refined_n_sets`), and the design analysis replaced by
an equilibrium per load case (:func:`optimised_text`), under a comment that says so.
"""

import copy
import math
import numbers

from ....model.spatial import FIELDS
from ...build import element_paths
from ...schema import default
from ...text import number
from ...variants import apply_override
from ...yamlio import edit_yaml, parse_path, yaml_comment

__all__ = ["scenario_sets", "refined_n_sets", "optimised_text"]

def scenario_sets(data, variables):
    """``[(key path, value)]`` that set the design ``variables`` (``{key path: value}``, as
    the results write them) in the file's ``data``; a list component sets the whole list (a
    point's ``at`` as the pair). A ValueError names a variable the file cannot hold, or one
    the design gave no finite value (a design that failed before it had one)."""
    work, sets = copy.deepcopy(data), {}
    for text, value in variables.items():
        if not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ValueError(f"{text}: the design has no value for it ({value!r}: the design "
                             "failed before it had one)")
        path = parse_path(text)
        problem = apply_override(work, path, float(value), who="a design variable") \
            if path else "not a key path"
        if problem:
            raise ValueError(f"{text}: {problem}")
        sets[path[:-1] if isinstance(path[-1], int) else path] = None
    out = []
    for path in sets:
        node = work
        for part in path:
            node = node[part]
        out.append((path, [float(v) for v in node] if isinstance(node, list) else node))
    return out


def refined_n_sets(data, entry):
    """``[(key path, n)]``: the ``n`` of each flexure the design raised to be accurate
    (``entry["accuracy"]["n"]``), where the file gives another number (``n: auto`` stays),
    and the ``segments`` of each discrete flexure it doubled (``entry["accuracy"]
    ["segments"]``)."""
    final = (entry.get("accuracy") or {}).get("n") or {}
    segments = (entry.get("accuracy") or {}).get("segments") or {}
    out = []
    for name, (path, kind, opts) in element_paths(data["model"]).items():
        if kind == "flexure" and name in segments and segments[name] != opts.get(
                "segments", default("model.chain[].flexure.segments")):
            out.append((tuple(path) + ("segments",), int(segments[name])))
        given = opts.get("n", default("model.chain[].flexure.n"))
        if kind != "flexure" or name not in final or given == "auto":
            continue
        n = final[name]
        if isinstance(n, (list, tuple)):  # a spatial flexure's, per field (twist, y, z)
            was = (tuple(int(given.get(f, 0)) for f in FIELDS) if isinstance(given, dict)
                   else (int(given),) * 3)
            if was != tuple(n):
                out.append((tuple(path) + ("n",), dict(zip(FIELDS, map(int, n)))))
        elif given != n:
            out.append((tuple(path) + ("n",), int(n)))
    return out


def optimised_text(text, data, analysis_index, entry, source="the scenario", name=None):
    """The scenario file ``text`` with the design's optimal values and analysis
    ``analysis_index`` replaced by an equilibrium per load case (``load_factor`` given when
    not 1), every other line as written, headed by a comment that says so; named ``name``
    when given (its own output folder, not its parent's)."""
    sets = scenario_sets(data, entry["variables"]) + refined_n_sets(data, entry)
    if name:
        sets = [*sets, (("name",), name)]
    cases = [{"equilibrium": {} if f == 1.0 else {"load_factor": f}}
             for f in entry.get("load_factors") or [1.0]]
    out = edit_yaml(text, sets=sets, items=[(("analyses", analysis_index), cases)])
    names = ", ".join(f"{n} = {number(v, 6)}" for n, v in entry["variables"].items())
    head = "".join(yaml_comment(line) for line in (  # user text (the path) escaped
        f"The optimised design of {source} (sc-casadi run, its design analysis "
        f"analyses[{analysis_index}]):", f"{names};", f"the design analysis replaced by an "
        f"equilibrium of each load case. Verified: {bool(entry.get('verified'))}."))
    return head + out
