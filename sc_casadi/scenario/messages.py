"""Gate 3: the JSON Schema, and its errors as messages that name the key path, the line and
the fix."""

import difflib
import numbers
import re
from collections.abc import Mapping

import jsonschema

from ..model.checks import MAGNITUDE
from .schema import SCENARIO_SCHEMA
from .spatial import SPATIAL_SCENARIO_SCHEMA, is_spatial
from .yamlio import raise_all

__all__ = ["describe", "did_you_mean", "validate_schema"]


# -- gate 3: the schema ----------------------------------------------------------------------

def _pattern(validator, pattern, instance, schema):
    """``pattern`` with ECMA 262's ``$`` (the end of the text), as JSON Schema means it:
    Python's ``$`` also matches before a final newline, which would accept ``"name\\n"`` and
    write files and folders whose names end in a newline."""
    if not validator.is_type(instance, "string"):
        return
    if not re.search(pattern, instance) or (pattern.endswith("$") and instance.endswith("\n")):
        yield jsonschema.ValidationError(f"{instance!r} does not match {pattern!r}")


_VALIDATOR = jsonschema.validators.extend(
    jsonschema.Draft202012Validator, {"pattern": _pattern})(SCENARIO_SCHEMA)
# model.space: spatial files validate against the spatial format (scenario/spatial.py).
_SPATIAL_VALIDATOR = jsonschema.validators.extend(
    jsonschema.Draft202012Validator, {"pattern": _pattern})(SPATIAL_SCENARIO_SCHEMA)

_TYPE_WORDS = {
    "number": "a number",
    "integer": "a whole number",
    "string": "text",
    "object": "a mapping (key: value)",
    "array": "a list",
    "boolean": "true or false",
    "null": "nothing (null)",
}


def describe(value):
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
    """The description's first sentence: up to the first '. ' that ends one, not an
    abbreviation's ('e.g. ', 'i.e. ') nor one inside brackets ('(potential -F . p)')."""
    if not text:
        return ""
    for m in re.finditer(r"\. ", text):
        head = text[:m.start()]
        if re.search(r"\b(e\.g|i\.e)$", head):
            continue
        if head.count("(") > head.count(")") or head.count("[") > head.count("]"):
            continue
        return head.rstrip(".")
    return text.rstrip(".")


def did_you_mean(key, allowed):
    lower = {a.lower(): a for a in allowed}
    if key.lower() in lower:
        return lower[key.lower()]
    swapped = [a for a in allowed if len(a) == len(key) and _one_swap(key.lower(), a.lower())]
    if len(swapped) == 1:  # two neighbouring letters typed the other way round: 'ta' for 'at'
        return swapped[0]
    squeezed = [a for a in allowed if _squeeze(a) == _squeeze(key)]
    if len(squeezed) == 1:  # the same but for case and '_': 'EIZ' for 'EI_z'
        return squeezed[0]
    starts = [a for a in allowed if key and a.lower().startswith(key.lower())]
    if len(starts) == 1:
        return starts[0]
    # the key is an allowed one with more after it: 'dh_params' for 'dh'
    within = [a for a in allowed if len(a) >= 2 and key.lower().startswith(a.lower())]
    if len(within) == 1:
        return within[0]
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return close[0] if close else None


def _squeeze(key):
    return key.lower().replace("_", "").replace("-", "")


def _one_swap(a, b):
    """Whether ``b`` is ``a`` with two neighbouring characters exchanged."""
    diff = [i for i in range(len(a)) if a[i] != b[i]]
    return len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]] \
        and a[diff[1]] == b[diff[0]]


def _schema_error(err, doc, space="planar"):
    """A :class:`ScenarioError` (and a sort priority) for one jsonschema error of a file
    validated as ``space`` ('planar' or 'spatial')."""
    path = tuple(err.absolute_path)
    inst, schema, kind = err.instance, err.schema, err.validator
    desc = _first_sentence(schema.get("description", ""))
    what = f" ({desc})" if desc else ""
    dependent = _dependent_key(err, _SCHEMAS[space])
    if dependent is not None:  # a key that only some value of another key reads
        fragment, key, where = dependent
        return doc.error(where + (key,), fragment["x-dependent-message"][key]), 1
    if kind == "additionalProperties" and isinstance(inst, Mapping):
        allowed = list(schema.get("properties", {}))
        extras = [k for k in inst if k not in allowed]
        extras.sort(key=lambda k: doc.line(path + (k,)) or 0)
        key = extras[0]
        item = schema.get("x-item-kind")
        guess = did_you_mean(str(key), allowed)
        hint = f"; did you mean {guess!r}?" if guess else ""
        renamed = schema.get("x-renamed", {}).get(key)
        other = _other_space_key(err, key, space)
        if renamed:
            msg = (f"{key!r} is not a key here: write {renamed}: instead (allowed keys here: "
                   f"{', '.join(allowed)})")
        elif other:
            fix = schema.get("x-other-space", {}).get(key) or (
                "write space: spatial under model to use the spatial format"
                if other == "spatial" else "remove it")
            msg = (f"{key!r} is a key of the {other} format, not of this "
                   f"{'planar' if other == 'spatial' else 'spatial'} model: {fix} (allowed "
                   f"keys here: {', '.join(allowed)})")
        elif item:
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
        elif inst is None and schema.get("required"):
            needed = ", ".join(schema["required"])
            hint = f"; it needs its options ({needed}): write them after the colon"
        return doc.error(path, f"expected {words}{what}, got {describe(inst)}{hint}"
                               f"{_other_space_value(err, space)}"), 1
    if kind == "required":
        missing = [k for k in err.validator_value if not (isinstance(inst, Mapping) and k in inst)]
        key = missing[0]
        sub = schema.get("properties", {}).get(key, {})
        sdesc = _first_sentence(sub.get("description", ""))
        return doc.error(path, f"missing required key {key!r}"
                               + (f": {sdesc}" if sdesc else "")), 3
    if kind in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum"):
        lo, hi = schema.get("minimum"), schema.get("maximum")
        if "exclusiveMinimum" in schema and hi is not None:
            rule = f"must be greater than {schema['exclusiveMinimum']} and at most {hi:g}"
        elif "exclusiveMinimum" in schema:
            rule = f"must be greater than {schema['exclusiveMinimum']}"
        elif lo is not None and hi is not None:
            rule = f"must be from {lo:g} to {hi:g}"
        elif lo is not None:
            rule = f"must be at least {lo}"
        else:
            rule = f"must be at most {hi}"
        if hi == MAGNITUDE or lo == -MAGNITUDE:
            rule += " (beyond that the model's products overflow; rescale the loads instead)"
        fix = f"; {schema['x-range-fix']}" if schema.get("x-range-fix") else ""
        return doc.error(path, f"{rule}{what}, got {inst!r}{fix}"), 2
    if kind in ("minItems", "maxItems"):
        lo, hi = schema.get("minItems"), schema.get("maxItems")
        if lo == hi:
            rule = f"needs exactly {lo} items"
        elif kind == "minItems":
            rule = f"needs at least {lo} item{'s' if lo != 1 else ''}"
        else:
            rule = f"takes at most {hi} items"
        return doc.error(path, f"{rule}{what}, got {len(inst)}"
                               f"{_other_space_value(err, space)}"), 2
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
    if kind == "minProperties" and schema.get("x-empty-message"):
        return doc.error(path, schema["x-empty-message"]), 2
    if kind == "maxProperties":
        return doc.error(path, f"takes at most {schema['maxProperties']:,} entries{what}, got "
                               f"{len(inst):,}"), 2
    if kind == "enum":
        allowed = [str(v) for v in err.validator_value]
        guess = did_you_mean(str(inst), allowed) if isinstance(inst, str) else None
        hint = f"; did you mean {guess!r}?" if guess else ""
        other = f" ({schema['x-enum-hint']})" if schema.get("x-enum-hint") else ""
        return doc.error(path, f"must be one of {', '.join(allowed)}{other}, got {inst!r}"
                               f"{hint}"), 2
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
        elif schema.get("x-pattern-message"):
            msg = f"{schema['x-pattern-message']}; got {inst!r}"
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


def _dependent_key(err, root):
    """``(fragment, key, key path of the mapping)`` of an error of a fragment's
    ``dependentSchemas`` that has an ``x-dependent-message`` for that key; else None."""
    schema_path = list(err.absolute_schema_path)
    if "dependentSchemas" not in schema_path:
        return None
    at = schema_path.index("dependentSchemas")
    key = schema_path[at + 1]
    inner = schema_path[at + 2:]  # within the dependent schema: properties/<name>/... or not
    fragment = _resolve(schema_path[:at], root)
    if not isinstance(fragment, Mapping) or key not in fragment.get("x-dependent-message", {}):
        return None
    path = tuple(err.absolute_path)
    where = path[:-1] if inner[:1] == ["properties"] else path
    return fragment, key, where


def _resolve(schema_path, root):
    """The subschema at ``schema_path`` of the schema ``root``, None where it does not
    lead."""
    node = root
    for part in schema_path:
        if isinstance(node, Mapping):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            return None
    return node


def _other_space_key(err, key, space):
    """The other space ('planar' or 'spatial') if ``key``, unknown where ``err`` found it,
    is a key of the other space's format at the same place of its schema (a planar
    flexure's EI in a spatial flexure, a spatial base's rpy_deg in a planar base); else
    None."""
    for other, root in _SCHEMAS.items():
        if other == space:
            continue
        node = _resolve(list(err.absolute_schema_path)[:-1], root)
        if isinstance(node, Mapping) and key in (node.get("properties") or {}):
            return other
    return None


def _other_space_value(err, space):
    """``'; ...'``: that the value ``err`` refuses is the other space's at the same key (a
    3-component vector or a per-field n in a planar model, a planar model's scalar moment
    in a spatial one), with the fix; else empty."""
    for other, root in _SCHEMAS.items():
        node = _resolve(list(err.absolute_schema_path)[:-1], root)
        if other == space or not isinstance(node, Mapping):
            continue
        if _VALIDATORS[other].evolve(schema=node).is_valid(err.instance):
            if other == "spatial":
                return (f"; {describe(err.instance)} is the spatial format's value here: "
                        f"write space: spatial under model to use the spatial format")
            return ("; that is the planar format's form: a spatial model gives all three "
                    "components, e.g. [x, y, 0] for a point or a force in the x-y plane, "
                    "[0, 0, M] for a planar moment M")
    return ""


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


_VALIDATORS = {"planar": _VALIDATOR, "spatial": _SPATIAL_VALIDATOR}
_SCHEMAS = {"planar": SCENARIO_SCHEMA, "spatial": SPATIAL_SCENARIO_SCHEMA}


def _space_error(data, doc, errors):
    """The error of a file written in one space's format whose ``model.space`` says (or, left
    out, defaults to) the other: it fails its own schema and is valid, or nearly, in the
    other's. Every key would be reported as wrong (a spatial ``GJ`` as an unknown planar key,
    a 3-vector as one item too many), so the space is named first, with the other space's
    own errors (a typo ``spce: spatial``) riding along. None if the space is not the problem."""
    model = data.get("model") if isinstance(data, Mapping) else None
    if not isinstance(model, Mapping) or not errors:
        return None
    space = "spatial" if is_spatial(data) else "planar"
    other = "planar" if space == "spatial" else "spatial"
    alt = dict(data, model=dict(model, space=other))
    both = [_schema_error(e, doc, other)[0] for e in _VALIDATORS[other].iter_errors(alt)]
    mine = [_schema_error(e, doc, space)[0] for e in errors]
    shared = {e.path for e in mine}
    if any(e.path not in shared for e in both):  # not only the space: each error where it is
        return None
    mine = [e for e in mine if e.path not in {o.path for o in both} | {"model.space"}]
    if not mine:
        return None
    first = min(mine, key=lambda e: (e.line or 0, -len(e.path)))
    where, line = first.path or "the file", first.line
    given = (f"model.space is {describe(model['space'])}" if "space" in model
             else f"model.space is not given (default {space})")
    fix = ("write space: spatial under model" if other == "spatial" else
           "write space: planar under model (or leave it out), or give the spatial format's "
           "three-component vectors and keys")
    head = doc.error(("model", "space") if "space" in model else ("model",), (
        f"this model is written in the {other} format but {given}, so every {other} key is "
        f"read as a {space} one (the first at {where}, line {line}); {fix}"))
    head.priority = -1
    return [head] + both


def validate_schema(data, doc):
    space = "spatial" if is_spatial(data) else "planar"
    errors = list(_VALIDATORS[space].iter_errors(data))
    wrong_space = _space_error(data, doc, errors)
    if wrong_space:
        head, *rest = wrong_space
        head.more = rest
        raise head
    found = [(*_schema_error(err, doc, space), tuple(err.absolute_path)) for err in errors]
    if not found:
        return
    # One message per key path: the most specific kind of problem first.
    best = {}
    for e, prio, at in found:
        if e.path not in best or prio < best[e.path][1]:
            best[e.path] = (e, prio, at)
    # A mapping with an unknown key (priority 0) is often missing a key or an alternative
    # only because that key is misspelt ('cirlce' for 'circle'): its missing-key or
    # one-of message follows the unknown key's did-you-mean, which is the fix.
    unknown = {}
    for e, prio, at in best.values():
        if prio == 0:
            unknown.setdefault(at, e)
    for e, prio, at in best.values():
        e.priority = prio
        if prio == 3 and at in unknown:
            e.order = (unknown[at].line or 0, 9, e.path)
    raise_all([e for e, _, _ in best.values()])
