"""results.json: plain JSON (no NaN), deterministic, written atomically, and checked against
its schema (:data:`~sc_casadi.scenario.results_schema.RESULTS_SCHEMA`).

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
import numbers
import re
import uuid
from collections.abc import Mapping
from math import isfinite
from pathlib import Path

import jsonschema
import numpy as np
import orjson

from ..cache import cached
from ..fileio import atomic_write
from .results_schema import RESULTS_SCHEMA

__all__ = ["jsonable", "results_json", "write_results", "validate_results", "JsonReady",
           "LONG_LIST", "long_list_standins"]

# Lists longer than this are written one compact item per line (results_json).
LONG_LIST = 100


# -- JSON -------------------------------------------------------------------------------------

def jsonable(value, path="", reasons=None):
    """``value`` as plain JSON data: numpy scalars and arrays to Python, non-finite to ``None``.

    Every replaced value's key path (``points.pad.x``, ``eigenvalues[2]``) is recorded in
    ``reasons`` with why it is null.

    Examples
    --------
    >>> reasons = {}
    >>> jsonable({"a": [1.0, float("nan")], "b": (True, None)}, "", reasons), reasons
    ({'a': [1.0, None], 'b': [True, None]}, {'a[1]': 'not a finite number (nan): it could \
not be computed'})
    """
    reasons = {} if reasons is None else reasons
    return _clean(value, path, reasons)


def _where(where):
    """The key path text of ``where``: the root's text, or ``(parent, key)`` pairs."""
    keys = []
    while isinstance(where, tuple):
        where, key = where
        keys.append(key)
    text = where
    for key in reversed(keys):
        if isinstance(key, int):
            text = f"{text}[{key}]"
        else:
            text = f"{text}.{key}" if text else str(key)
    return text


def _clean(value, where, reasons):
    """:func:`jsonable` with the key path kept as ``(parent, key)`` pairs, made text only
    for a value it replaces: results of 10,000 sweep cases are cleaned in a fraction of a
    second (plain Python types take the first branches)."""
    t = type(value)
    if t is float:
        if isfinite(value):
            return value
        reasons[_where(where)] = f"not a finite number ({value!r}): it could not be computed"
        return None
    if t is str or t is int or t is bool or value is None:
        return value
    if t is dict:
        return {(k if type(k) is str else str(k)): _clean(v, (where, k), reasons)
                for k, v in value.items()}
    if t is list or t is tuple:
        if all(type(v) is float for v in value) and isfinite(sum(value)):
            return list(value)
        return [_clean(v, (where, i), reasons) for i, v in enumerate(value)]
    if isinstance(value, Mapping):
        return {str(k): _clean(v, (where, str(k)), reasons) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v, (where, i), reasons) for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist(), where, reasons)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (numbers.Integral, np.integer)):
        return int(value)
    if isinstance(value, (numbers.Real, np.floating)):
        return _clean(float(value), where, reasons)
    if hasattr(value, "as_dict"):
        return _clean(value.as_dict(), where, reasons)
    return str(value)


def long_list_standins(results, token):
    """``(marked, lists)``: ``results`` with each list of more than :data:`LONG_LIST` items
    replaced by the string ``token`` + its index in ``lists`` (to be written one item a
    line in its place)."""
    lists = []

    def mark(value):
        if isinstance(value, dict):
            return {k: mark(v) for k, v in value.items()}
        if isinstance(value, list):
            if len(value) > LONG_LIST:
                lists.append(value)
                return f"{token}{len(lists) - 1}"
            return [mark(v) for v in value]
        return value

    return mark(results), lists


def results_json(results):
    """The bytes of ``results.json``: deterministic, indented, no NaN, newline-terminated.

    Encoded by orjson (a maintained C JSON library, some five times the standard library's
    speed on a sweep's numbers; a float is written as the shortest text that reads back to
    it, ``1e-05`` as ``1e-5``). A list of more than :data:`LONG_LIST` items (a long sweep's
    cases, a grid's rows) is written one item per line, each item compact: the same JSON,
    one case per line for a diff or ``grep`` (not a number per line).
    """
    token = f"sc-casadi-long-list-{uuid.uuid4().hex}-"  # stands in for a long list
    marked, long_lists = long_list_standins(results, token)
    text = _dumps(jsonable(marked), orjson.OPT_INDENT_2)

    # Each stand-in becomes its list, one item a line under the key's indent (found from
    # the stand-in back to its line's start: a regex anchored at every line was a tenth of
    # a second on a large file).
    pieces, last = [], 0
    for match in re.finditer(rb'"' + token.encode() + rb'(\d+)"', text):
        start = text.rfind(b"\n", 0, match.start()) + 1
        head = text[start:match.start()]
        indent = head[:len(head) - len(head.lstrip(b" "))] + b"  "
        items = long_lists[int(match.group(1))]
        lines = b",\n".join([indent + _compact(v) for v in items])
        pieces += [text[last:start], head, b"[\n", lines, b"\n", indent[:-2], b"]"]
        last = match.end()
    pieces.append(text[last:])
    pieces.append(b"\n")
    return b"".join(pieces)


def _dumps(value, option=0):
    """``value`` (plain JSON data) as JSON bytes; an integer orjson cannot hold (beyond 64
    bits) by the standard library instead."""
    try:
        return orjson.dumps(value, option=option)
    except orjson.JSONEncodeError:
        return json.dumps(value, indent=2 if option else None, allow_nan=False,
                          ensure_ascii=False).encode("utf-8")


def _compact(value):
    """One item of a long list as compact JSON: directly when it is plain data already (the
    batch path's entries), else after :func:`jsonable` (orjson writes a non-finite float as
    null, as :func:`jsonable` makes it)."""
    try:
        return orjson.dumps(value)
    except orjson.JSONEncodeError:
        return _dumps(jsonable(value))


class JsonReady(dict):
    """An analysis entry whose builder made it JSON-ready already (plain Python values, no
    NaN, its ``null_reasons`` recorded): the runner takes it as it is instead of walking
    it with :func:`jsonable` (what a 10,000-case sweep's entry would cost most)."""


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
