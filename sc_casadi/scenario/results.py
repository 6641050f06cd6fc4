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
from pathlib import Path

import jsonschema
import numpy as np

from ..cache import cached
from ..fileio import atomic_write
from .schema import RESULTS_SCHEMA

__all__ = ["jsonable", "results_json", "write_results", "validate_results"]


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
