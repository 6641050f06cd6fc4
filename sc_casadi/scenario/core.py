"""Scenario files: load, validate, build the mechanism, run the analyses into ``results.json``.

A scenario is one YAML file (the format: ``docs/scenario-format.md``; the schema:
:data:`sc_casadi.scenario.schema.SCENARIO_SCHEMA`). Loading goes through five gates, each
raising :class:`~sc_casadi.errors.ScenarioError` with the file, the key path (for example
``model.chain[2].flexure.length``), the line and what is expected:

1. YAML: plain data only (``yaml.SafeLoader``; tags such as ``!!python/object`` are refused),
   one document, a mapping at the top, text keys, no duplicate keys. The node tree keeps the
   line of every key, so every key path maps to a line. One extension of PyYAML's YAML 1.1:
   numbers with an exponent and no sign or no dot (``2.0e9``, ``1e-3``) are numbers, as in
   YAML 1.2 (PyYAML would read them as text).
2. Numbers must be finite (``.nan`` and ``.inf`` are refused).
3. The JSON Schema (Draft 2020-12): types, ranges, required keys, unknown keys.
4. Cross references (points on existing frames, loads on existing points and frames, joint
   names of ``initial`` and their sizes, unique element names) and the core constructors
   (whose :class:`ModelError` / :class:`LoadError` become scenario errors at the key path).
5. ``variants``: each is the file's data with the overrides of its ``set`` applied (key
   paths in the syntax of the error messages, parsed by :func:`parse_path`), validated as a
   whole through gates 3 and 4; a problem in an override is reported at
   ``variants[K].set.<key path>`` and the override's line.

Examples
--------
>>> from sc_casadi.scenario.core import parse_scenario, run_scenario
>>> sc = parse_scenario('''
... name: beam
... model:
...   chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
...   points: {tip: {frame: beam}}
... loads: [{force: {at: tip, value: [0.0, 0.001]}}]
... ''')
>>> [a.kind for a in sc.analyses], sc.chain.joint_names
(['equilibrium'], ('beam',))
>>> res = run_scenario(sc).results
>>> res["converged"], round(res["analyses"][0]["points"]["tip"]["y"] * 3000, 4)
(True, 1.0)
"""

import contextlib
import difflib
import json
import math
import numbers
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from ..analysis.buckling import buckled_guess, buckling_loads, buckling_path
from ..analysis.equilibrium import solve_equilibrium, sweep_equilibrium
from ..analysis.stiffness import tangent_stiffness
from ..errors import ScCasadiError, ScenarioError
from ..fileio import atomic_write
from ..model.assembly import Chain, Point
from ..model.constraints import Circle, Closure, Contact, HalfPlane
from ..model.flexure import Flexure
from ..model.links import Link, Pin
from ..model.loads import Force, Gravity, Moment, Tendon, check_loads
from ..model.mechanism import Mechanism, Spring
from ..model.se2 import Pose
from ..version import __version__
from .schema import KEY_PATH_PATTERN, SCENARIO_SCHEMA

__all__ = [
    "Analysis",
    "Scenario",
    "Variant",
    "RunResult",
    "load_scenario",
    "parse_scenario",
    "run_scenario",
    "results_json",
    "write_results",
    "atomic_write",
    "jsonable",
    "format_path",
    "parse_path",
]

MAX_FILE_BYTES = 5_000_000
MAX_NODES = 200_000
MAX_DEPTH = 64
MAX_REPORTED = 10

_TAG = "tag:yaml.org,2002:"
_PLAIN_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null", "seq", "map")}
_MERGE = _TAG + "merge"


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``2.0e9`` and ``1e-3`` as numbers (YAML 1.2)."""


_Loader.add_implicit_resolver(
    _TAG + "float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def format_path(path):
    """``("model", "chain", 2, "flexure", "length")`` -> ``"model.chain[2].flexure.length"``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


_KEY_PATH = re.compile(KEY_PATH_PATTERN)
_PATH_PART = re.compile(r"([A-Za-z0-9_][A-Za-z0-9_-]*)|\[([0-9]+)\]")


def parse_path(text):
    """``"model.chain[2].flexure.n"`` -> ``("model", "chain", 2, "flexure", "n")``.

    The inverse of :func:`format_path`; ``None`` if ``text`` is not a key path.
    """
    if not isinstance(text, str) or not _KEY_PATH.match(text):
        return None
    return tuple(m.group(1) if m.group(1) is not None else int(m.group(2))
                 for m in _PATH_PART.finditer(text))


class _Doc:
    """A parsed document: its file name and the line of every key path."""

    def __init__(self, file, lines=None):
        self.file = file
        self.lines = lines or {}

    def line(self, path):
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def error(self, path, message):
        return ScenarioError(message, path=format_path(path), line=self.line(path), file=self.file)


def _raise_all(errors):
    """Raise the first of ``errors`` (in file order); the others ride along in ``.more``."""
    if not errors:
        return
    errors = sorted(errors, key=lambda e: (e.line or 0, getattr(e, "priority", 0), e.path))
    seen, unique = set(), []
    for e in errors:
        if str(e) not in seen:
            seen.add(str(e))
            unique.append(e)
    first = unique[0]
    first.more = unique[1:]
    raise first


# -- gate 1: YAML ---------------------------------------------------------------------------------

def _read(path):
    p = Path(path)
    file = str(path)
    if not p.exists():
        raise ScenarioError("no such file; give the path of a scenario .yaml file", file=file)
    if p.is_dir():
        raise ScenarioError("is a directory; give the path of a scenario .yaml file", file=file)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", file=file) from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(f"the file is {len(raw)} bytes; a scenario is at most "
                            f"{MAX_FILE_BYTES} bytes", file=file)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ScenarioError("the file is not UTF-8 text; save it as UTF-8", file=file,
                            line=line) from None


def _yaml_error(exc, file):
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    line = mark.line + 1 if mark is not None else None
    if isinstance(exc, yaml.reader.ReaderError):
        return ScenarioError(f"the file contains a character YAML does not allow "
                             f"({exc.character!r}); remove it", file=file)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    text = f"{context}, {problem}" if context else problem
    col = f", column {mark.column + 1}" if mark is not None else ""
    if "flow mapping" in text and "got '['" in text:
        hint = ("inside {...} a key that contains [ ] must be quoted, as in "
                "{\"model.chain[0].flexure.n\": 2}; or write the mapping one key per line")
    elif isinstance(exc, yaml.composer.ComposerError) and "single document" in text:
        hint = "a scenario file holds one YAML document: remove the second '---' and what follows"
    elif isinstance(exc, yaml.composer.ComposerError):
        hint = "define an anchor (&name) before using it as an alias (*name)"
    else:
        hint = "check the indentation, colons, quotes and brackets there"
    return ScenarioError(f"invalid YAML: {text} (line {line}{col}); {hint}", file=file,
                         line=line)


def _kind_of_tag(tag):
    return tag[len(_TAG):] if tag.startswith(_TAG) else tag


def _walk(node, path, lines, doc, budget):
    """Record the line of every key path; refuse tags, non-text and duplicate keys."""
    budget[0] -= 1
    if len(path) > MAX_DEPTH:
        raise doc.error(path[:1], f"the document nests deeper than {MAX_DEPTH} levels (or a "
                                  f"YAML alias refers to itself)")
    if budget[0] < 0:
        raise doc.error(path[:1], f"the document expands to more than {MAX_NODES} values (YAML "
                              f"aliases nest too deeply or refer to themselves)")
    line = node.start_mark.line + 1
    if node.tag not in _PLAIN_TAGS:
        kind = _kind_of_tag(node.tag)
        if kind == "timestamp":
            raise ScenarioError(f"YAML reads {node.value!r} as a date; quote it if it is text",
                                path=format_path(path), line=line, file=doc.file)
        tag = "!!" + kind if node.tag.startswith(_TAG) else node.tag
        raise ScenarioError(f"the YAML tag {tag} is not allowed: a scenario holds plain data "
                            f"(mappings, lists, numbers, text, true/false, null)",
                            path=format_path(path), line=line, file=doc.file)
    if isinstance(node, yaml.MappingNode):
        seen = {}
        merged = []
        for knode, vnode in node.value:
            kline = knode.start_mark.line + 1
            if knode.tag == _MERGE:
                merged.append(vnode)
                continue
            if not isinstance(knode, yaml.ScalarNode):
                raise ScenarioError("a key must be text, not a list or mapping",
                                    path=format_path(path), line=kline, file=doc.file)
            if knode.tag != _TAG + "str":
                kind = _kind_of_tag(knode.tag)
                raise ScenarioError(
                    f"the key {knode.value!r} is read by YAML as {kind}, not text; quote it: "
                    f"\"{knode.value}\"", path=format_path(path), line=kline, file=doc.file)
            key = knode.value
            if key in seen:
                raise ScenarioError(
                    f"the key {key!r} appears twice (first on line {seen[key]}); keep one",
                    path=format_path(path + (key,)), line=kline, file=doc.file)
            seen[key] = kline
            lines[path + (key,)] = kline
            _walk(vnode, path + (key,), lines, doc, budget)
        for m in merged:
            sources = m.value if isinstance(m, yaml.SequenceNode) else [m]
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    raise ScenarioError("a YAML merge key '<<' needs a mapping",
                                        path=format_path(path), line=line, file=doc.file)
                sub = {}
                _walk(src, path, sub, doc, budget)
                for k, v in sub.items():
                    if len(k) > len(path) and k[len(path)] not in seen:
                        lines.setdefault(k, v)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines, doc, budget)


def _parse_yaml(text, file):
    doc = _Doc(file, {(): 1})
    loader = _Loader(text)
    try:
        try:
            node = loader.get_single_node()
        except yaml.YAMLError as exc:
            raise _yaml_error(exc, file) from None
        except RecursionError:
            raise ScenarioError(f"the document nests deeper than {MAX_DEPTH} levels",
                                file=file) from None
        if node is None:
            raise ScenarioError("the file is empty; a scenario is a mapping with at least "
                                "'name' and 'model' (see docs/scenario-format.md)", file=file)
        if not isinstance(node, yaml.MappingNode):
            kind = "a list" if isinstance(node, yaml.SequenceNode) else "a single value"
            raise ScenarioError(f"the top level is {kind}; a scenario is a mapping with keys "
                                f"name, model, loads, analyses",
                                file=file, line=node.start_mark.line + 1)
        _walk(node, (), doc.lines, doc, [MAX_NODES])
        try:
            data = loader.construct_document(node)
        except yaml.YAMLError as exc:
            raise _yaml_error(exc, file) from None
        except RecursionError:
            raise ScenarioError(f"the document nests deeper than {MAX_DEPTH} levels",
                                file=file) from None
    finally:
        loader.dispose()
    return data, doc


# -- gate 2: finite numbers -----------------------------------------------------------------------

def _check_finite(value, path, doc, errors):
    if isinstance(value, Mapping):
        for k, v in value.items():
            _check_finite(v, path + (k,), doc, errors)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_finite(v, path + (i,), doc, errors)
    elif isinstance(value, float) and not math.isfinite(value):
        errors.append(doc.error(path, f"must be a finite number, got {_yaml_repr(value)} "
                                      f"(.nan and .inf are not allowed)"))
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        errors.append(doc.error(path, "the number is too large; write a finite number"))


def _yaml_repr(value):
    if isinstance(value, float) and math.isnan(value):
        return ".nan"
    if isinstance(value, float) and math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)


# -- gate 3: the schema ----------------------------------------------------------------------

_VALIDATOR = jsonschema.Draft202012Validator(SCENARIO_SCHEMA)

_TYPE_WORDS = {
    "number": "a number",
    "integer": "a whole number",
    "string": "text",
    "object": "a mapping (key: value)",
    "array": "a list",
    "boolean": "true or false",
    "null": "nothing (null)",
}


def _describe(value):
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the text {value!r}"
    if isinstance(value, numbers.Integral):
        return f"the whole number {value}"
    if isinstance(value, numbers.Real):
        return f"the number {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, Mapping):
        return "a mapping"
    return repr(value)


def _first_sentence(text):
    return text.split(". ")[0].rstrip(".") if text else ""


def _did_you_mean(key, allowed):
    lower = {a.lower(): a for a in allowed}
    if key.lower() in lower:
        return lower[key.lower()]
    starts = [a for a in allowed if key and a.lower().startswith(key.lower())]
    if len(starts) == 1:
        return starts[0]
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return close[0] if close else None


def _schema_error(err, doc):
    """A :class:`ScenarioError` (and a sort priority) for one jsonschema error."""
    path = tuple(err.absolute_path)
    inst, schema, kind = err.instance, err.schema, err.validator
    desc = _first_sentence(schema.get("description", ""))
    what = f" ({desc})" if desc else ""
    if kind == "additionalProperties" and isinstance(inst, Mapping):
        allowed = list(schema.get("properties", {}))
        extras = [k for k in inst if k not in allowed]
        extras.sort(key=lambda k: doc.line(path + (k,)) or 0)
        key = extras[0]
        item = schema.get("x-item-kind")
        guess = _did_you_mean(str(key), allowed)
        hint = f"; did you mean {guess!r}?" if guess else ""
        if item:
            article = "an" if item[0] in "aeiou" else "a"
            msg = (f"unknown {item} kind {key!r}{hint}; {article} {item} item is one of "
                   f"{', '.join(allowed)}")
        else:
            msg = f"unknown key {key!r}{hint}; allowed keys here: {', '.join(allowed)}"
        return doc.error(path + (key,), msg), 0
    if kind == "type":
        expected = err.validator_value
        expected = expected if isinstance(expected, list) else [expected]
        words = " or ".join(_TYPE_WORDS.get(t, t) for t in expected)
        hint = ""
        if isinstance(inst, str) and ("number" in expected or "integer" in expected):
            hint = "; remove the quotes" if _looks_numeric(inst) else ""
        elif isinstance(inst, bool) and "string" in expected:
            hint = "; YAML reads yes/no/on/off/true/false as booleans, quote it"
        elif "integer" in expected and isinstance(inst, float):
            hint = "; write it without a fractional part"
        return doc.error(path, f"expected {words}{what}, got {_describe(inst)}{hint}"), 1
    if kind == "required":
        missing = [k for k in err.validator_value if not (isinstance(inst, Mapping) and k in inst)]
        key = missing[0]
        sub = schema.get("properties", {}).get(key, {})
        sdesc = _first_sentence(sub.get("description", ""))
        return doc.error(path, f"missing required key {key!r}"
                               + (f": {sdesc}" if sdesc else "")), 3
    if kind in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum"):
        lo, hi = schema.get("minimum"), schema.get("maximum")
        if "exclusiveMinimum" in schema:
            rule = f"must be greater than {schema['exclusiveMinimum']}"
        elif lo is not None and hi is not None:
            rule = f"must be from {lo} to {hi}"
        elif lo is not None:
            rule = f"must be at least {lo}"
        else:
            rule = f"must be at most {hi}"
        return doc.error(path, f"{rule}{what}, got {inst!r}"), 2
    if kind in ("minItems", "maxItems"):
        lo, hi = schema.get("minItems"), schema.get("maxItems")
        if lo == hi:
            rule = f"needs exactly {lo} items"
        elif kind == "minItems":
            rule = f"needs at least {lo} item{'s' if lo != 1 else ''}"
        else:
            rule = f"takes at most {hi} items"
        return doc.error(path, f"{rule}{what}, got {len(inst)}"), 2
    if kind in ("minProperties", "maxProperties") and schema.get("x-item-kind"):
        item = schema["x-item-kind"]
        kinds = ", ".join(schema.get("properties", {}))
        if kind == "minProperties":
            first = next(iter(schema["properties"]))
            msg = f"empty {item} item; write one of {kinds}, e.g. {{{first}: {{...}}}}"
        else:
            msg = (f"one {item} per list item, got {len(inst)} keys "
                   f"({', '.join(map(str, inst))}); start a new item with '-' for each")
        return doc.error(path, msg), 2
    if kind == "enum":
        allowed = [str(v) for v in err.validator_value]
        guess = _did_you_mean(str(inst), allowed) if isinstance(inst, str) else None
        hint = f"; did you mean {guess!r}?" if guess else ""
        return doc.error(path, f"must be one of {', '.join(allowed)}, got {inst!r}{hint}"), 2
    if kind == "pattern" or (kind == "not" and _is_scenario_name(path)):
        if "propertyNames" in err.relative_schema_path:
            path = path + (inst,)
        if path == ("name",):
            msg = (f"the scenario name {inst!r} is not allowed: it names the output folder "
                   f"results/<name>/, so use only letters, digits, '.', '_' and '-' (at most "
                   f"100, not starting with '.' or '-', no '..' and no '/')")
        elif _is_scenario_name(path):
            msg = (f"the variant name {inst!r} is not allowed: it names plot files, so use "
                   f"only letters, digits, '.', '_' and '-' (at most 100, not starting with "
                   f"'.' or '-', no '..' and no '/')")
        elif _is_set_key(path):
            msg = (f"{inst!r} is not a key path: write it as the error messages do, names "
                   f"joined by '.' and list positions in brackets, e.g. "
                   f"model.chain[2].flexure.n or analyses[0].equilibrium.initial.beam")
        else:
            msg = (f"the name {inst!r} is not allowed: use ASCII letters, digits, '_' and '-' only "
                   f"(at most 64, not starting with '-')")
        return doc.error(path, msg), 2
    if kind == "maxLength" and "propertyNames" in err.relative_schema_path:
        return doc.error(path + (inst,), "the key path is too long (at most "
                                         f"{schema['maxLength']} characters)"), 2
    if kind == "maxLength":
        return doc.error(path, f"is too long (at most {schema['maxLength']} characters)"), 2
    if kind in ("oneOf", "anyOf", "not") and schema.get("x-oneOf-message"):
        return doc.error(path, schema["x-oneOf-message"]), 3
    return doc.error(path, f"{err.message}{what}"), 4


def _is_scenario_name(path):
    """The scenario's or a variant's name (both name files and folders)."""
    return path == ("name",) or (len(path) == 3 and path[0] == "variants" and path[2] == "name")


def _is_set_key(path):
    return len(path) == 4 and path[0] == "variants" and path[2] == "set"


def _looks_numeric(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _validate_schema(data, doc):
    found = []
    for err in _VALIDATOR.iter_errors(data):
        found.append(_schema_error(err, doc))
    if not found:
        return
    # One message per key path: the most specific kind of problem first.
    best = {}
    for e, prio in found:
        if e.path not in best or prio < best[e.path][1]:
            best[e.path] = (e, prio)
    for e, prio in best.values():
        e.priority = prio
    _raise_all([e for e, _ in best.values()])


# -- gate 4: cross references and construction ----------------------------------------------

def _items(seq):
    """``(index, kind, options)`` of a list of single-key items."""
    for i, item in enumerate(seq):
        (kind, options), = item.items()
        yield i, kind, ({} if options is None else options)


@dataclass(frozen=True)
class Analysis:
    """One analysis of a scenario, with its options completed by the defaults."""

    index: int
    kind: str
    options: dict
    path: str
    line: int | None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: the file's data, the built chain and loads, the analyses.

    ``chain``, ``loads`` and ``analyses`` are those of the file as written; with a
    ``variants`` key, ``variants`` holds one :class:`Variant` per item, each with its own
    built scenario (and :func:`run_scenario` runs those instead).
    """

    file: str
    name: str
    description: str
    units: dict
    data: dict = field(repr=False)
    chain: Chain = field(repr=False)
    loads: tuple = field(repr=False)
    analyses: tuple = ()
    lines: dict = field(default_factory=dict, repr=False)
    variants: tuple = ()


@dataclass(frozen=True)
class Variant:
    """One item of ``variants``: the scenario with the overrides of ``set`` applied.

    Attributes
    ----------
    set : dict
        The overrides as written, key path text -> value, in file order.
    scenario : Scenario
        The variant's own validated scenario (its chain, loads and analyses).
    """

    index: int
    name: str
    description: str
    set: dict
    scenario: Scenario = field(repr=False)
    line: int | None = None


def load_scenario(path):
    """Read, validate and build the scenario in the YAML file ``path``.

    Raises
    ------
    ScenarioError
        With ``file``, ``path`` (key path), ``line`` and a message that says what is expected;
        other problems found at the same time are in its ``more`` attribute.
    """
    return parse_scenario(_read(path), file=str(path))


def parse_scenario(text, file="<scenario>"):
    """Validate and build a scenario from YAML ``text`` (see :func:`load_scenario`)."""
    data, doc = _parse_yaml(text, file)
    errors = []
    _check_finite(data, (), doc, errors)
    _raise_all(errors)
    _validate_schema(data, doc)
    scenario = _build(data, doc)
    if "variants" not in data:
        return scenario
    return replace(scenario, variants=_build_variants(data, doc))


# -- variants ---------------------------------------------------------------------------------

def _fresh_copy(value):
    """A deep copy that shares nothing, also where YAML aliases made the data share objects."""
    if isinstance(value, Mapping):
        return {k: _fresh_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_fresh_copy(v) for v in value]
    return value


def _child_schema(schema, key):
    """The subschema of ``key`` (a mapping key, or an int list index) in ``schema``."""
    if not isinstance(schema, Mapping):
        return None
    if isinstance(key, int):
        items = schema.get("items")
        return items if isinstance(items, Mapping) else None
    props = schema.get("properties", {})
    if key in props:
        return props[key]
    extra = schema.get("additionalProperties")
    return extra if isinstance(extra, Mapping) else None


def _allows_mapping(schema):
    types = (schema or {}).get("type")
    return types == "object" or (isinstance(types, list) and "object" in types)


def _apply_override(data, path, value):
    """Set ``path`` of ``data`` to ``value`` in place; ``None``, or why it cannot."""
    if path[0] in ("name", "variants"):
        return {"name": "a variant cannot change the scenario's name (a variant has its own "
                        "'name')",
                "variants": "a variant cannot change the variants"}[path[0]]
    parent, pkey = None, None
    node, schema = data, SCENARIO_SCHEMA
    for depth, key in enumerate(path):
        here = format_path(path[:depth]) or "the top level"
        last = depth == len(path) - 1
        if (node is None and isinstance(key, str) and _allows_mapping(schema)
                and parent is not None):
            node = parent[pkey] = {}          # 'equilibrium:' (no options) is a mapping too
        if isinstance(key, int):
            if not isinstance(node, list):
                return f"{here} is {_describe(node)}, not a list: it has no item [{key}]"
            if key >= len(node):
                return (f"{here} has {len(node)} item{'s' if len(node) != 1 else ''}, so "
                        f"there is no {here}[{key}]; a variant changes items, it does not add "
                        f"them (set the whole list {here} to add one)")
        else:
            if not isinstance(node, Mapping):
                return f"{here} is {_describe(node)}, not a mapping: it has no key {key!r}"
            sub = _child_schema(schema, key)
            item_kind = (schema or {}).get("x-item-kind")
            if key not in node and item_kind and sub is not None:
                kinds = ", ".join(map(str, node)) or "nothing"
                return (f"{here} is a {kinds} item, not a {key}; to change its kind, set the "
                        f"whole item: {here}: {{{key}: {{...}}}}")
            if key not in node and sub is None:
                allowed = list((schema or {}).get("properties", {}))
                guess = _did_you_mean(key, allowed + [k for k in node if k not in allowed])
                hint = f"did you mean {guess!r}? " if guess else ""
                return (f"{here} has no key {key!r} and does not allow it; {hint}"
                        f"allowed keys there: {', '.join(allowed) or '(none)'}")
            if key not in node and not last:
                whole = format_path(path[:depth + 1])
                return (f"{whole} is not in the file, so a variant cannot set keys inside "
                        f"it; set {whole} as a whole")
        if last:
            node[key] = _fresh_copy(value)
            return None
        parent, pkey = node, key
        node, schema = node[key], _child_schema(schema, key)
    return None


class _VariantDoc(_Doc):
    """Error locations of a variant: a key its ``set`` changed maps to that ``set`` entry."""

    def __init__(self, doc, index, name, overrides):
        super().__init__(doc.file, doc.lines)
        self.base, self.index, self.name = doc, index, name
        self.overrides = overrides          # [(parsed path, the key as written)]

    def _mapped(self, path):
        path = tuple(path)
        for parsed, raw in reversed(self.overrides):
            if path[:len(parsed)] == parsed:
                return ("variants", self.index, "set", raw) + path[len(parsed):]
        # A problem of a mapping (e.g. "EI or E, not both") that one override inside it
        # caused; not for the whole model or load list, where it could be any override.
        inside = [raw for parsed, raw in self.overrides
                  if len(path) >= 3 and parsed[:len(path)] == path]
        if len(inside) == 1:
            return ("variants", self.index, "set", inside[0])
        return None

    def line(self, path):
        mapped = self._mapped(path)
        return self.base.line(mapped if mapped is not None else path)

    def error(self, path, message):
        mapped = self._mapped(path)
        if mapped is not None:
            return ScenarioError(message, path=format_path(mapped),
                                 line=self.base.line(mapped), file=self.file)
        where = f"variants[{self.index}], line {self.base.line(('variants', self.index))}"
        return ScenarioError(f"in variant {self.name!r} ({where}), whose set changes "
                             f"{', '.join(raw for _, raw in self.overrides)}: {message}; "
                             f"set {format_path(path) or 'it'} in the variant too, or change "
                             f"its overrides",
                             path=format_path(path), line=self.base.line(path),
                             file=self.file)


def _build_variants(data, doc):
    """Validate and build every variant: the file's data with its overrides applied."""
    base = {k: v for k, v in data.items() if k != "variants"}
    errors, names, pending = [], {}, []
    for i, item in enumerate(data["variants"]):
        vpath = ("variants", i)
        name = item["name"]
        if name in names:
            errors.append(doc.error(vpath + ("name",), f"the variant name {name!r} is already "
                                                       f"used by variants[{names[name]}]; "
                                                       f"variant names must be unique (they "
                                                       f"name the plots and results)"))
            continue
        names[name] = i
        vdata = _fresh_copy(base)
        overrides, seen, bad = [], {}, False
        for raw, value in (item.get("set") or {}).items():
            kpath = vpath + ("set", raw)
            parsed = parse_path(raw)
            if parsed in seen:
                errors.append(doc.error(kpath, f"sets the same key as {seen[parsed]!r}; keep "
                                               f"one"))
                bad = True
                continue
            seen[parsed] = raw
            problem = _apply_override(vdata, parsed, value)
            if problem:
                errors.append(doc.error(kpath, problem))
                bad = True
                continue
            overrides.append((parsed, raw))
        if not bad:
            pending.append((i, item, vdata, overrides))
    _raise_all(errors)

    variants = []
    for i, item, vdata, overrides in pending:
        vdoc = _VariantDoc(doc, i, item["name"], overrides)
        try:
            _validate_schema(vdata, vdoc)
            built = _build(vdata, vdoc)
        except ScenarioError as exc:
            errors.append(exc)
            errors.extend(getattr(exc, "more", []))
            continue
        variants.append(Variant(index=i, name=item["name"],
                                description=item.get("description", ""),
                                set=dict(item.get("set") or {}), scenario=built,
                                line=doc.line(("variants", i))))
    _raise_all(errors)
    return tuple(variants)


def _element_desc(e):
    if isinstance(e, Flexure):
        detail = {"smooth_curvature": f"n={e.n}", "discrete": f"segments={e.segments}",
                  "prbm": "1 coordinate"}[e.model]
        return f"flexure {e.name!r} ({e.model}, {detail})"
    return f"{e.kind} {e.name!r}"


def _wrap(doc, path, make):
    """Call a core constructor; its errors become scenario errors at ``path``."""
    try:
        return make()
    except ScenarioError:
        raise
    except (ScCasadiError, ValueError, TypeError) as exc:
        raise doc.error(path, str(exc)) from None


def _build(data, doc):
    model = data["model"]
    errors = []

    # Elements and names: the main chain, then the branches (a tree).
    names = {}  # frame name -> key path of where it is defined
    chains = [("main", None, ("model", "chain"), model["chain"], None)]
    for b, spec in enumerate(model.get("branches") or []):
        path = ("model", "branches", b)
        bname = spec["name"]
        if bname in ("base", "main") or bname in names:
            errors.append(doc.error(path + ("name",), f"the name {bname!r} is already used "
                                    f"{'(reserved)' if bname in ('base', 'main') else ''}; "
                                    "branch and element names must be unique"))
            continue
        names[bname] = path
        mount = spec.get("mount", "base")
        chains.append((bname, mount, path + ("chain",), spec["chain"], spec.get("base", {})))
    built_chains = []
    for cname, mount, cpath, items, cbase in chains:
        elements = []
        for i, kind, opts in _items(items):
            path = cpath + (i, kind)
            name = opts.get("name", f"{kind}_{i}" if cname == "main" else f"{cname}_{kind}_{i}")
            npath = path + ("name",) if "name" in opts else path
            if name in ("base", "main"):
                errors.append(doc.error(npath, f"the name {name!r} is reserved for the base "
                                               "frame; choose another name"))
                continue
            if name in names:
                errors.append(doc.error(npath, f"the name {name!r} is already used by "
                                               f"{format_path(names[name])}; element names "
                                               f"must be unique (they name frames)"))
                continue
            names[name] = cpath + (i,)
            elements.append((i, kind, name, opts, path))
        built_chains.append((cname, mount, cpath, elements, cbase))
    _raise_all(errors)

    built, per_chain = [], []
    for cname, mount, cpath, elements, cbase in built_chains:
        mine = [_wrap(doc, path, lambda k=kind, n=name, o=opts: _element(k, n, o))
                for _, kind, name, opts, path in elements]
        built += mine
        per_chain.append((cname, mount, cpath, mine, cbase))
    frames = ["base"]  # then each chain's: a branch's base frame takes the branch's name
    for k, (cname, _, _, mine, _) in enumerate(per_chain):
        frames += ([cname] if k else []) + [e.name for e in mine]
    for _, mount, cpath, _, _ in per_chain[1:]:
        if mount not in frames:
            errors.append(doc.error(cpath[:-1] + ("mount",), _unknown("frame", mount, frames)))
    _raise_all(errors)
    joints = {e.name: e for e in built if e.nq > 0}
    by_name = {e.name: e for e in built}

    # Points.
    points = {}
    for pname, spec in (model.get("points") or {}).items():
        path = ("model", "points", pname)
        if spec["frame"] not in frames:
            errors.append(doc.error(path + ("frame",), _unknown("frame", spec["frame"], frames)))
            continue
        at = spec.get("at", [0.0, 0.0])
        points[pname] = _wrap(doc, path, lambda s=spec, a=at: Point(s["frame"], tuple(a)))
    _raise_all(errors)
    point_names = list(points)

    base = model.get("base", {})
    base_pose = Pose.from_deg(base.get("x", 0.0), base.get("y", 0.0), base.get("angle_deg", 0.0))
    if not any(model.get(k) for k in MECHANISM_KEYS):
        chain = _wrap(doc, ("model",), lambda: Chain(
            [e for e in built], points=points, base=base_pose))
    else:
        chain = _mechanism(model, per_chain, points, frames, base_pose, doc, errors)
    # Loads.
    loads = []
    for i, kind, opts in _items(data.get("loads") or []):
        path = ("loads", i, kind)
        if kind == "force":
            if opts["at"] not in points:
                errors.append(doc.error(path + ("at",), _unknown("point", opts["at"],
                                                                 point_names)))
                continue
            loads.append(_wrap(doc, path, lambda o=opts: Force(o["at"], tuple(o["value"]))))
        elif kind == "gravity":
            gravity = _wrap(doc, path, lambda o=opts: Gravity(tuple(o["g"])))
            _wrap(doc, path, lambda g=gravity: g.check(chain))  # at its own key path
            loads.append(gravity)
        elif kind == "moment":
            if opts["frame"] not in frames:
                errors.append(doc.error(path + ("frame",), _unknown("frame", opts["frame"],
                                                                    frames)))
                continue
            loads.append(_wrap(doc, path, lambda o=opts: Moment(o["frame"], o["value"])))
        else:
            route = opts["route"]
            bad = False
            for j, pt in enumerate(route):
                if pt not in points:
                    errors.append(doc.error(path + ("route", j),
                                            _unknown("point", pt, point_names)))
                    bad = True
                elif j and route[j - 1] == pt:
                    errors.append(doc.error(path + ("route", j),
                                            f"the route passes {pt!r} twice in a row; "
                                            f"remove one"))
                    bad = True
            if not bad:
                loads.append(_wrap(doc, path, lambda o=opts: Tendon(o["tension"],
                                                                    tuple(o["route"]))))
    _raise_all(errors)
    _wrap(doc, ("loads",), lambda: check_loads(loads, chain))

    # Analyses.
    analyses = []
    specs = data.get("analyses", [{"equilibrium": {}}])
    for i, kind, opts in _items(specs):
        path = ("analyses", i, kind)
        full = dict(opts)
        if "initial" in opts:
            full["initial"] = _initial(opts["initial"], joints, by_name, path + ("initial",),
                                       doc, errors)
        if "perturbation" in opts:
            if "initial" in opts:
                errors.append(doc.error(path + ("perturbation",),
                                        "give initial or perturbation, not both: both choose "
                                        "where the solver starts"))
            pert = opts["perturbation"] or {}
            full["perturbation"] = {"mode": int(pert.get("mode", 1)),
                                    "amplitude": float(pert.get("amplitude", 0.2))}
        if kind in ("equilibrium", "stiffness"):
            full.setdefault("initial", None)
            full.setdefault("load_steps", None)
            full["load_factor"] = float(opts.get("load_factor", 1.0))
        if kind == "stiffness":
            at = opts.get("at")
            if at is not None and at not in points and at not in frames:
                errors.append(doc.error(path + ("at",), _unknown("point or frame", at,
                                                                 point_names + frames)))
            full["at"] = at
        elif kind == "buckling":
            full.setdefault("max_factor", None)
            full.setdefault("count", None)
            if "path" in opts:
                full["path"] = {"max_factor": float(opts["path"]["max_factor"]),
                                "num": int(opts["path"].get("num", 50))}
            else:
                full["path"] = None
        elif kind == "sweep":
            lf = opts["load_factor"]
            full["load_factors"] = np.linspace(float(lf["from"]), float(lf["to"]),
                                               int(lf.get("num", 50))).tolist()
            full.setdefault("initial", None)
            point = opts.get("point")
            if point is None:
                point = _default_point(data.get("loads") or [], point_names, frames)
            elif point not in points and point not in frames:
                errors.append(doc.error(path + ("point",), _unknown("point or frame", point,
                                                                    point_names + frames)))
            full["point"] = point
        analyses.append(Analysis(i, kind, full, format_path(path), doc.line(path)))
    _raise_all(errors)

    units = {"length": "m", "force": "N"}
    units.update(data.get("units", {}))
    return Scenario(
        file=doc.file,
        name=data["name"],
        description=data.get("description", ""),
        units=units,
        data=data,
        chain=chain,
        loads=tuple(loads),
        analyses=tuple(analyses),
        lines=dict(doc.lines),
    )


MECHANISM_KEYS = ("branches", "springs", "closures", "contacts")


def _mechanism(model, per_chain, points, frames, base_pose, doc, errors):
    """The model as a :class:`Mechanism`: the main chain, branches, springs, constraints
    (``frames``: the frame names a scenario may refer to)."""
    chains, mounts = {}, {}
    for cname, mount, cpath, elements, cbase in per_chain:
        pose = Pose() if cbase is None else Pose.from_deg(
            cbase.get("x", 0.0), cbase.get("y", 0.0), cbase.get("angle_deg", 0.0))
        chains[cname] = _wrap(doc, cpath, lambda e=elements, p=pose: Chain(e, base=p))
        mounts[cname] = mount or "base"
    names = set(points)

    def check_points(path, pnames):
        ok = True
        for j, pname in enumerate(pnames):
            if pname not in names:
                where = path + (j,) if len(pnames) > 1 else path
                errors.append(doc.error(where, _unknown("point", pname, sorted(names))))
                ok = False
        return ok

    springs, constraints, used = {}, {}, set()

    def claim(path, name):
        if name in used:
            errors.append(doc.error(path, f"the name {name!r} is used by another spring, "
                                          "closure or contact; give each its own name"))
            return False
        used.add(name)
        return True

    # Springs and closures both join two points: [a, b] under 'between'.
    pairs = (
        ("springs", "spring", springs,
         lambda a, b, s: Spring(a, b, float(s["stiffness"]), s.get("rest_length"))),
        ("closures", "closure", constraints,
         lambda a, b, s: Closure(a, b, s.get("kind", "pin"), float(s.get("angle_deg", 0.0)))),
    )
    for key, prefix, into, make in pairs:
        for i, spec in enumerate(model.get(key) or []):
            path = ("model", key, i)
            name = spec.get("name", f"{prefix}_{i}")
            if check_points(path + ("between",), spec["between"]) and claim(path, name):
                into[name] = _wrap(doc, path, lambda s=spec, m=make: m(*s["between"], s))
    for i, spec in enumerate(model.get("contacts") or []):
        path = ("model", "contacts", i)
        name = spec.get("name", f"contact_{i}")
        if not (check_points(path + ("point",), [spec["point"]]) and claim(path, name)):
            continue
        shape = "circle" if "circle" in spec else "half_plane"
        surf = spec[shape]
        frame = surf.get("frame", "base")
        if frame not in frames:
            errors.append(doc.error(path + (shape, "frame"), _unknown("frame", frame, frames)))
            continue
        if shape == "circle":
            surface = _wrap(doc, path + (shape,), lambda s=surf, f=frame: Circle(
                tuple(s["center"]), float(s["radius"]), f))
        else:
            surface = _wrap(doc, path + (shape,), lambda s=surf, f=frame: HalfPlane(
                tuple(s["through"]), tuple(s["normal"]), f))
        constraints[name] = Contact(spec["point"], surface)
    _raise_all(errors)
    return _wrap(doc, ("model",), lambda: Mechanism(
        chains, mounts={c: m for c, m in mounts.items() if c != "main"}, points=points,
        springs=springs, constraints=constraints, base=base_pose))


def _element(kind, name, o):
    if kind == "flexure":
        kw = {}
        for key in ("n", "segments", "quadrature_nodes"):
            if key in o:
                kw[key] = int(o[key])
        if "model" in o:
            kw["model"] = o["model"]
        if "mass_per_length" in o:
            kw["mass_per_length"] = float(o["mass_per_length"])
        if "EI" in o:
            return Flexure(name, float(o["length"]), float(o["EI"]), **kw)
        return Flexure.from_section(name, float(o["length"]), float(o["E"]), float(o["width"]),
                                    float(o["thickness"]), **kw)
    if kind == "link":
        com = tuple(float(v) for v in o["com"]) if "com" in o else None
        return Link(name, float(o["length"]), float(o.get("angle_deg", 0.0)),
                    float(o.get("mass", 0.0)), com)
    return Pin(name, float(o.get("stiffness", 0.0)), float(o.get("rest_angle_deg", 0.0)))


def _unknown(what, name, choices):
    guess = _did_you_mean(str(name), choices)
    hint = f"did you mean {guess!r}? " if guess else ""
    listing = ", ".join(choices) if choices else "(none defined)"
    plural = "points and frames" if what == "point or frame" else what + "s"
    return f"no {what} named {name!r}; {hint}the {plural} are: {listing}"


def _initial(spec, joints, by_name, path, doc, errors):
    out = {}
    for jname, values in spec.items():
        jpath = path + (jname,)
        if jname not in joints:
            if jname in by_name:
                errors.append(doc.error(jpath, f"{jname!r} is a {by_name[jname].kind}, which "
                                               f"has no coordinates; joints are: "
                                               f"{', '.join(joints) or '(none)'}"))
            else:
                errors.append(doc.error(jpath, _unknown("joint", jname, list(joints))))
            continue
        values = [float(values)] if isinstance(values, numbers.Real) else \
            [float(v) for v in values]
        size = joints[jname].nq
        if len(values) != size:
            errors.append(doc.error(jpath, f"has {len(values)} value"
                                           f"{'s' if len(values) != 1 else ''}; "
                                           f"{_element_desc(joints[jname])} has {size} "
                                           f"coordinate{'s' if size != 1 else ''}"))
            continue
        out[jname] = values
    return out


def _default_point(loads, point_names, frames):
    for item in loads:
        if "force" in item:
            return item["force"]["at"]
    return point_names[-1] if point_names else frames[-1]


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


class _Runner:
    def __init__(self, scenario, progress):
        self.scenario = scenario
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

    def equilibrium(self, opts):
        initial = opts.get("initial")
        pert = opts.get("perturbation")
        key = (json.dumps(initial, sort_keys=True), json.dumps(pert, sort_keys=True),
               opts.get("load_steps"), opts.get("load_factor", 1.0))
        if key not in self._equilibria:
            if pert:
                # A ModelError (no such mode) fails this analysis with its message.
                initial = buckled_guess(self.chain, self.loads, **pert)
            self._equilibria[key] = solve_equilibrium(
                self.chain, self.loads, initial=initial, load_steps=opts.get("load_steps"),
                load_factor=opts.get("load_factor", 1.0), **self.solver_kw)
        return self._equilibria[key]

    def run_equilibrium(self, a):
        res = self.equilibrium(a.options)
        return res, res.as_dict()

    def run_stiffness(self, a):
        eq = self.equilibrium(a.options)
        summary = {"converged": eq.converged, "stable": eq.stable, "energy": eq.energy,
                   "load_factor": eq.load_factor, "message": eq.message,
                   "q": {k: v.tolist() for k, v in eq.q.items()}}
        st = tangent_stiffness(eq, a.options["at"])
        entry = dict(st.as_dict())
        entry["type"] = "stiffness"
        entry["equilibrium"] = summary
        if not eq.converged:
            entry["converged"] = False
            entry["message"] = "; ".join(m for m in (
                f"the equilibrium did not converge: {eq.message or 'no reason given'}",
                entry.get("message")) if m)
        return st, entry

    def run_buckling(self, a):
        o = a.options
        res = buckling_loads(self.chain, self.loads, max_factor=o["max_factor"],
                             count=o["count"])
        entry = dict(res.as_dict())
        entry["type"] = "buckling"
        raw = {"buckling": res}
        if o["path"] is not None:
            path = buckling_path(self.chain, self.loads, max_factor=o["path"]["max_factor"],
                                 num=o["path"]["num"])
            pd = dict(path.as_dict())
            entry["path"] = pd
            raw["path"] = path
            if not pd.get("converged", True):
                entry["converged"] = False
                msg = pd.get("message") or "the load path did not converge"
                entry["message"] = "; ".join(m for m in (entry.get("message"), f"path: {msg}")
                                             if m)
        return raw, entry

    def run_sweep(self, a):
        o = a.options
        factors = o["load_factors"]
        with _progress_bar(self.progress, len(factors)) as progress:
            sw = sweep_equilibrium(self.chain, self.loads, factors, initial=o["initial"],
                                   progress=progress, **self.solver_kw)
        entry = dict(sw.as_dict())
        entry["curve"] = _curve(self.chain, sw, o["point"])
        if not sw.converged:
            bad = next(c for c in sw.cases if not c.converged)
            entry["message"] = (f"load factor {bad.load_factor:.6g}: "
                                f"{bad.message or 'did not converge'}")
        else:
            entry.setdefault("message", "")
        return sw, entry


@contextlib.contextmanager
def _progress_bar(enabled, total):
    """A tqdm bar on stderr for the cases of a sweep; yields the ``progress`` callback."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc="sweep", unit="case", leave=False, dynamic_ncols=True)
    try:
        yield lambda i, case: bar.update(1)
    finally:
        bar.close()


def _curve(chain, sweep, name):
    rest = _rest_poses(chain)
    r = rest.get(name)
    out = {"point": name, "rest": r.as_dict(), "x": [], "y": [], "angle_deg": [],
           "displacement": []}
    for case in sweep.cases:
        pose = case.points.get(name) or case.frames.get(name)
        out["x"].append(pose.x)
        out["y"].append(pose.y)
        out["angle_deg"].append(pose.angle_deg)
        out["displacement"].append(math.hypot(pose.x - r.x, pose.y - r.y))
    return out


def _rest_poses(chain):
    """World poses of every frame and point of the unloaded chain (points win on a clash)."""
    frames, points, _ = chain.model().evaluate(chain.rest(), chain.parameters())
    return {**frames, **points}


def run_scenario(scenario, *, progress=False):
    """Run every analysis of ``scenario`` in order (for every variant, if it has variants).

    Parameters
    ----------
    scenario : Scenario
    progress : bool
        Show a tqdm progress bar on stderr during sweeps.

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
        entries, raw, internal = _run_analyses(scenario, progress)
        failures = _failures(entries)
        results.update(converged=not failures, failures=failures, analyses=entries)
        return RunResult(results, raw, internal)
    variants, raw, internal, failures = [], [], [], []
    for v in scenario.variants:
        entries, vraw, vinternal = _run_analyses(v.scenario, progress,
                                                 where=f"variant {v.name!r}, ")
        vfailures = _failures(entries)
        variants.append({"name": v.name, "description": v.description,
                         "set": jsonable(v.set), "converged": not vfailures,
                         "failures": vfailures, "analyses": entries})
        failures += [{"variant": v.name, **f} for f in vfailures]
        raw.append(vraw)
        internal += vinternal
    results.update(converged=not failures, failures=failures, analyses=[], variants=variants)
    return RunResult(results, raw, internal)


def _run_analyses(scenario, progress, where=""):
    """The entries, result objects and internal errors of ``scenario``'s analyses."""
    runner = _Runner(scenario, progress)
    entries, raw, internal = [], [], []
    for a in scenario.analyses:
        try:
            obj, entry = getattr(runner, "run_" + a.kind)(a)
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
        entry = jsonable(entry, "", reasons)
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
