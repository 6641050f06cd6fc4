"""results.json: plain JSON (no NaN), deterministic, written atomically, and checked against
its schema (:data:`~sc_casadi.scenario.schema.RESULTS_SCHEMA`).

Examples
--------
>>> from sc_casadi.scenario.results import validate_results
>>> validate_results({"sc_casadi_version": "0", "scenario": "demo", "converged": True,
...                   "analyses": []})
>>> try:
...     validate_results({"scenario": "demo"})
... except Exception as err:
...     print(type(err).__name__, err.message)
ValidationError 'sc_casadi_version' is a required property
"""

import json
import math
import numbers
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import jsonschema
import numpy as np

from ..cache import cached
from ..fileio import atomic_write
from .analyses import REGISTRY
from .schema import RESULTS_SCHEMA
from .yamlio import edit_yaml, parse_path

__all__ = ["jsonable", "results_json", "write_results", "write_outputs", "validate_results"]


# -- JSON -------------------------------------------------------------------------------------

def jsonable(value, path="", reasons=None):
    """``value`` as plain JSON data: numpy scalars and arrays to Python, non-finite to ``None``.

    Every replaced value's key path (``points.pad.x``, ``eigenvalues[2]``) is recorded in
    ``reasons`` with why it is null.
    """
    reasons = {} if reasons is None else reasons
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, f"{path}.{k}" if path else str(k), reasons)
                for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, f"{path}[{i}]", reasons) for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist(), path, reasons)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (numbers.Integral, np.integer)):
        return int(value)
    if isinstance(value, (numbers.Real, np.floating)):
        value = float(value)
        if not math.isfinite(value):
            reasons[path] = f"not a finite number ({value!r}): it could not be computed"
            return None
        return value
    if value is None or isinstance(value, str):
        return value
    if hasattr(value, "as_dict"):
        return jsonable(value.as_dict(), path, reasons)
    return str(value)


def results_json(results):
    """The bytes of ``results.json``: deterministic, indented, no NaN, newline-terminated."""
    text = json.dumps(jsonable(results), indent=2, allow_nan=False, ensure_ascii=False)
    return (text + "\n").encode("utf-8")


def write_results(results, out_dir):
    """Write ``out_dir/results.json`` atomically; return its path."""
    return atomic_write(Path(out_dir) / "results.json", results_json(results))


def validate_results(data):
    """Check ``data``, a parsed ``results.json``, against the results schema.

    Raises :class:`jsonschema.ValidationError` naming the first key that does not fit. The
    validator is built once (checking the schema itself costs far more than one document).
    """
    cached("results.validator", (), lambda: jsonschema.Draft202012Validator(
        RESULTS_SCHEMA, format_checker=None)).validate(data)


def write_outputs(scenario, results, out_dir):
    """Write the files the analyses make beside results.json (a design's optimised scenario,
    :meth:`AnalysisKind.outputs`) into ``out_dir``, and name each in its entry (the key the
    kind gives, e.g. ``scenario_out``). With variants, each variant's file is written from
    the file's text with the variant's ``set`` applied and ``variants`` removed, and named
    after the variant (``<variant>-02-design.yaml``).

    Returns
    -------
    list of str
        The names of the files written.
    """
    jobs = []
    if not results.get("variants"):
        jobs.append((scenario, results["analyses"], ""))
    else:
        by_name = {v.name: v for v in scenario.variants}
        for vres in results["variants"]:
            variant = by_name[vres["name"]]
            text = scenario.text
            if text:
                try:
                    text = edit_yaml(text, sets=[(parse_path(k), v) for k, v in
                                                 variant.set.items()], deletes=[("variants",)])
                except ValueError:
                    text = ""  # the kind then writes nothing
            jobs.append((replace(variant.scenario, text=text), vres["analyses"],
                         variant.name + "-"))
    written = []
    for sc, entries, prefix in jobs:
        for i, entry in enumerate(entries):
            kind = REGISTRY.get(entry["type"])
            if kind is None:
                continue
            files, note = kind.outputs(sc, entry, i, f"{prefix}{i + 1:02d}-{kind.name}")
            if note:
                entry["message"] = "; ".join(m for m in (entry.get("message"), note) if m)
            for key, (name, text) in files.items():
                atomic_write(Path(out_dir) / name, text.encode("utf-8"))
                entry[key] = name
                written.append(name)
    return written
