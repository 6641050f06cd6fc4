"""``table.csv``: a study's cases as one table beside results.json, for pandas and a
spreadsheet.

A study is a sweep (one row per load factor), a grid of variants (one row per variant) or a
design (one row per load case). One row per case, one column per number its entry reports
(flags such as ``converged`` and ``stable`` as ``True``/``False``; a null, not computed, as
an empty cell); text (messages, events, the solver's status) and the long lists (a
variant's sweep curve, the sampled shapes) stay in results.json. Each header is the
number's key path within the case's entry and its unit in brackets (``points.tip.x [m]``,
``flexures.strip.max_stress [Pa]``, ``[-]`` dimensionless; :mod:`.quantities`):

========= ================================== ==============================================
study     a row is                           key paths relative to
========= ================================== ==============================================
sweep     ``analyses[K].cases[i]``           the case's equilibrium entry, after ``case``
grid      ``variants[i]``                    the variant: ``variant``, ``converged``, the
                                             grid's keys (in the scenario's units; a vector
                                             key one column per component, ``k[0]``, ...),
                                             then ``analyses[K]....`` of its analyses
design    ``analyses[K].cases[i]``           the case's equilibrium entry, after ``case``
========= ================================== ==============================================

A run with one study writes ``table.csv``; with several, one file each, named after the
analysis as its plot is (``02-sweep-table.csv``, ``grid-table.csv``,
``<variant>-02-sweep-table.csv``). results.json lists them under ``tables``. Numbers are
written as Python writes a float (the shortest text that reads back to the same double,
as in results.json).

Examples
--------
>>> entry = {"type": "sweep", "cases": [
...     {"converged": True, "load_factor": 0.0, "points": {"tip": {"x": 1.0, "y": 0.0}}},
...     {"converged": False, "load_factor": 1.0, "points": {"tip": {"x": None, "y": None}},
...      "message": "stalled"}]}
>>> header, rows = case_table(entry["cases"], {"length": "m", "force": "N"})
>>> header
['case', 'converged', 'load_factor [-]', 'points.tip.x [m]', 'points.tip.y [m]']
>>> rows[1]
(1, False, 1.0, None, None)
"""

import csv
import io
import re
from pathlib import Path

import orjson

from ..fileio import atomic_write
from .quantities import column_name, scenario_quantity, unit_text
from .yamlio import format_path

__all__ = ["case_table", "grid_rows", "study_tables", "write_tables", "MAX_LIST"]

# Lists longer than this (a sweep's curve inside a variant, sampled shapes) are not columns.
MAX_LIST = 64
# Keys whose values are no numbers of the case (or are written elsewhere).
_SKIP = frozenset({"type", "message", "events", "null_reasons", "shapes", "note", "status",
                   "method", "scenario_out", "solve_path", "point", "at", "rest"})


_NUMBER_TYPES = frozenset({float, int, bool, type(None)})
# Text a JSON string and a CSV field write alike (quoted, nothing escaped).
_PLAIN_TEXT = re.compile(r"^[A-Za-z0-9_. +-]*$")


def _leaves(value, path, out):
    """Append ``(path, value)`` for every number, flag or null under ``value``."""
    t = type(value)
    if t is float or t is int or t is bool or value is None:
        out.append((path, value))
    elif isinstance(value, dict):
        for k, v in value.items():
            if k not in _SKIP:
                _leaves(v, path + (k,), out)
    elif isinstance(value, (list, tuple)):
        if len(value) <= MAX_LIST and not any(isinstance(v, (dict, str)) for v in value):
            for i, v in enumerate(value):
                _leaves(v, path + (i,), out)


def _paths(entry):
    found = []
    _leaves(entry, (), found)
    return [p for p, _ in found]


def _getter(paths):
    """A function of an entry returning the values at ``paths`` (a tuple), compiled once
    for the entries that share one layout (a 10,000-case sweep's), or None if a path is
    not plain keys and indices."""
    parts = []
    for path in paths:
        if not all(type(k) in (str, int) for k in path):
            return None
        parts.append("e" + "".join(f"[{k!r}]" for k in path))
    code = compile(f"lambda e: ({', '.join(parts)}{',' if len(parts) == 1 else ''})",
                   "<table row>", "eval")
    return eval(code, {"__builtins__": {}})  # noqa: S307 - the keys are repr'd literals


def spatial_paths(paths):
    """Whether the leaf ``paths`` of an entry are a spatial model's: a point or frame with a
    ``z``, or a 6 x 6 stiffness or compliance."""
    return any(("z" in p and ("points" in p or "frames" in p))
               or ("cartesian_stiffness" in p and 5 in p) for p in paths)


def case_table(cases, units, lead=("case",)):
    """``(header, rows)`` of the entries ``cases``: ``case`` (its index) then every number
    the entries report, in first-seen order; an entry lacking a column gets None there
    (a spatial model's units: :func:`spatial_paths`)."""
    if not cases:
        return list(lead), []
    first = []
    _leaves(cases[0], (), first)
    paths = [p for p, _ in first]
    get = _getter(paths) if paths else None
    index = {p: k for k, p in enumerate(paths)}
    rows = []
    for i, case in enumerate(cases):
        values = None
        if get is not None:
            try:
                values = get(case)
            except (KeyError, IndexError, TypeError):
                values = None
            if values is not None and not set(map(type, values)) <= _NUMBER_TYPES:
                values = None
        if values is None:  # a case of another layout (a failed case, another model)
            found = []
            _leaves(case, (), found)
            row = [None] * len(paths)
            for p, v in found:
                if p not in index:
                    index[p] = len(paths)
                    paths.append(p)
                    row.append(None)
                row[index[p]] = v
            values = row
        rows.append((i, *values))
    width = len(paths) + 1
    rows = [r if len(r) == width else r + (None,) * (width - len(r)) for r in rows]
    spatial = spatial_paths(paths)
    header = list(lead) + [column_name(p, units, spatial=spatial) for p in paths]
    return header, rows


def grid_rows(results, units):
    """``(header, rows)`` of a grid of variants: one row per variant."""
    grid = results["grid"]
    keys = grid["keys"]
    variants = results["variants"]
    # Integer keys: the paths read analyses[K]... as the variant's entries are indexed.
    entries = [{"analyses": dict(enumerate(v["analyses"]))} for v in variants]
    header, rows = case_table(entries, units, lead=("variant",))
    spatial = spatial_paths([p for e in entries[:1] for p in _paths(e)])
    # A key's columns: the key itself, or for a vector value (a force's [fx, fy, fz], a
    # point's at) one per component, k[0], k[1], ...: every cell a number.
    columns = []
    for k in keys:
        seen = []
        for v in variants:
            for suffix, _ in _components(v["set"].get(k)):
                if suffix not in seen:
                    seen.append(suffix)
        columns += [(k, suffix) for suffix in seen or [""]]
    key_heads = []
    for k, suffix in columns:
        _, dimension = scenario_quantity(k + suffix, spatial)
        unit = unit_text(dimension, units)
        key_heads.append(f"{k}{suffix} [{unit}]" if unit else f"{k}{suffix}")
    out = []
    for v, row in zip(variants, rows):
        parts = {k: dict(_components(v["set"].get(k))) for k in keys}
        values = [parts[k].get(suffix) for k, suffix in columns]
        out.append((v["name"], bool(v["converged"]), *values, *row[1:]))
    return ["variant", "converged", *key_heads, *header[1:]], out


def _components(value, suffix=""):
    """``[(index suffix, number)]`` of a grid value: ``[("", x)]`` for a number, flag or
    null, ``[("[0]", fx), ("[1]", fy), ...]`` for a list of numbers (nested lists in turn);
    anything else (a whole item) as its text."""
    if type(value) in (float, int, bool) or value is None:
        return [(suffix, value)]
    if isinstance(value, list) and value:
        out = []
        for i, v in enumerate(value):
            inner = _components(v, f"{suffix}[{i}]")
            if any(type(x) is str for _, x in inner):
                return [(suffix, str(value))]
            out += inner
        return out
    return [(suffix, str(value))]


def study_tables(results):
    """``[(stem, kind, source)]`` of the studies in ``results``: the top-level sweeps and
    designs (stem ``02-sweep``), a grid (``grid``), the sweeps and designs of listed
    (not grid) variants (``<variant>-02-sweep``)."""
    studies = []

    def add(entries, prefix):
        for i, e in enumerate(entries):
            if e.get("type") in ("sweep", "design") and e.get("cases"):
                studies.append((f"{prefix}{i + 1:02d}-{e['type']}", e["type"], e))

    add(results.get("analyses") or [], "")
    if results.get("grid") and results.get("variants"):
        studies.append(("grid", "grid", results))
    else:
        for v in results.get("variants") or []:
            add(v["analyses"], f"{v['name']}-")
    return studies


def _csv(header, rows):
    """The CSV bytes of ``header`` and ``rows``. The rows are encoded by orjson (a float
    as the shortest text that reads back to it; null an empty cell, true ``True``): a
    10,000-case sweep's 400,000 numbers in a tenth of the csv module's time. A row with
    text other than plain names goes through the csv module (its quoting)."""
    if all(type(v) is not str or _PLAIN_TEXT.match(v) for r in rows for v in r
           if type(v) is str):
        text = io.StringIO()
        csv.writer(text, lineterminator="\n").writerow(header)
        body = orjson.dumps(rows)[2:-2].replace(b"],[", b"\n") if rows else b""
        # Only a number, null, true or false follows a comma unquoted (text is quoted).
        for old, new in ((b",null", b","), (b",true", b",True"), (b",false", b",False")):
            body = body.replace(old, new)
        return text.getvalue().encode("utf-8") + body + (b"\n" if rows else b"")
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return text.getvalue().encode("utf-8")


def write_tables(results, out, units=None):
    """Write every study's table into ``out``; return the file names written (sorted).
    ``units``: the scenario's unit labels (default results.json's ``units``)."""
    units = units or results.get("units") or {}
    studies = study_tables(results)
    names = []
    for stem, kind, source in studies:
        if kind == "grid":
            header, rows = grid_rows(source, units)
        else:
            header, rows = case_table(source["cases"], units)
        name = "table.csv" if len(studies) == 1 else f"{stem}-table.csv"
        atomic_write(Path(out) / name, _csv(header, rows))
        names.append(name)
    return sorted(names)


def table_column(header, key, prefix=""):
    """The index in ``header`` of the column of key path ``key`` (a tuple or text),
    whatever its unit."""
    text = prefix + (key if isinstance(key, str) else format_path(tuple(key)))
    for i, h in enumerate(header):
        if h == text or h.startswith(text + " ["):
            return i
    raise KeyError(text)
