"""``variants``: each is the file's data with the overrides of its ``set`` applied (key paths
in the syntax of the error messages, parsed by :func:`~sc_casadi.scenario.yamlio.parse_path`),
validated as a whole; a problem in an override is reported at ``variants[K].set.<key path>``
and the override's line."""

import itertools
import json
import math
import re
from collections.abc import Mapping

from ..errors import ScenarioError
from .build import Variant, build_scenario
from .messages import describe, did_you_mean, validate_schema
from .schema import MAX_VARIANTS, SCENARIO_SCHEMA, default
from .spatial import SPATIAL_SCENARIO_SCHEMA, is_spatial
from .yamlio import Doc, format_path, parse_path, raise_all

__all__ = ["build_variants", "apply_override"]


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


def apply_override(data, path, value, who="a variant"):
    """Set ``path`` (a parsed key path) of ``data`` to ``value`` in place; ``None``, or why
    it cannot (``who`` names what sets it in the message: a variant, a design variable)."""
    if path[0] in ("name", "variants"):
        return {"name": "a variant cannot change the scenario's name (a variant has its own "
                        "'name')",
                "variants": "a variant cannot change the variants"}[path[0]]
    parent, pkey = None, None
    # the key paths of the file's own format (a spatial file's model and loads are its own)
    node, schema = data, SPATIAL_SCENARIO_SCHEMA if is_spatial(data) else SCENARIO_SCHEMA
    for depth, key in enumerate(path):
        here = format_path(path[:depth]) or "the top level"
        last = depth == len(path) - 1
        if (node is None and isinstance(key, str) and _allows_mapping(schema)
                and parent is not None):
            node = parent[pkey] = {}          # 'equilibrium:' (no options) is a mapping too
        if isinstance(key, int):
            if not isinstance(node, list):
                return f"{here} is {describe(node)}, not a list: it has no item [{key}]"
            if key >= len(node):
                return (f"{here} has {len(node)} item{'s' if len(node) != 1 else ''}, so "
                        f"there is no {here}[{key}]; {who} changes items, it does not add "
                        f"them (set the whole list {here} to add one)")
        else:
            if not isinstance(node, Mapping):
                return f"{here} is {describe(node)}, not a mapping: it has no key {key!r}"
            sub = _child_schema(schema, key)
            item_kind = (schema or {}).get("x-item-kind")
            if key not in node and item_kind and sub is not None:
                kinds = ", ".join(map(str, node)) or "nothing"
                return (f"{here} is a {kinds} item, not a {key}; to change its kind, set the "
                        f"whole item: {here}: {{{key}: {{...}}}}")
            if key not in node and sub is None:
                allowed = list((schema or {}).get("properties", {}))
                guess = did_you_mean(key, allowed + [k for k in node if k not in allowed])
                hint = f"did you mean {guess!r}? " if guess else ""
                return (f"{here} has no key {key!r} and does not allow it; {hint}"
                        f"allowed keys there: {', '.join(allowed) or '(none)'}")
            if key not in node and not last:
                whole = format_path(path[:depth + 1])
                return (f"{whole} is not in the file, so {who} cannot set keys inside "
                        f"it; set {whole} as a whole")
        if last:
            node[key] = _fresh_copy(value)
            return None
        parent, pkey = node, key
        node, schema = node[key], _child_schema(schema, key)
    return None


class _VariantDoc(Doc):
    """Error locations of a variant: a key its ``set`` changed maps to that ``set`` entry."""

    def __init__(self, doc, index, name, overrides, where=None, label=None):
        super().__init__(doc.file, doc.lines)
        self.base, self.index, self.name = doc, index, name
        self.overrides = overrides          # [(parsed path, the key as written)]
        # Where an override is written: a list variant's set entry, or a grid's value.
        self.where = where or (lambda raw: ("variants", index, "set", raw))
        self.label = label or f"variants[{index}]"

    def _mapped(self, path):
        path = tuple(path)
        for parsed, raw in reversed(self.overrides):
            if path[:len(parsed)] == parsed:
                return self.where(raw) + path[len(parsed):]
        # A problem of a mapping (e.g. "EI or E, not both") that one override inside it
        # caused; not for the whole model or load list, where it could be any override.
        inside = [raw for parsed, raw in self.overrides
                  if len(path) >= 3 and parsed[:len(path)] == path]
        if len(inside) == 1:
            return self.where(inside[0])
        return None

    def line(self, path):
        mapped = self._mapped(path)
        return self.base.line(mapped if mapped is not None else path)

    def error(self, path, message):
        mapped = self._mapped(path)
        if mapped is not None:
            return ScenarioError(message, path=format_path(mapped),
                                 line=self.base.line(mapped), file=self.file)
        where = f"{self.label}, line {self.base.line(self.where(self.overrides[0][1])[:2])}" \
            if self.overrides else self.label
        return ScenarioError(f"in variant {self.name!r} ({where}), whose set changes "
                             f"{', '.join(raw for _, raw in self.overrides)}: {message}; "
                             f"set {format_path(path) or 'it'} in the variant too, or change "
                             f"its overrides",
                             path=format_path(path), line=self.base.line(path),
                             file=self.file)


def grid_items(grid):
    """The variants of ``{key path: [values]}``: their Cartesian product, in file order (the
    last key varying fastest), each named after its values (``thickness0.0005-tension10``),
    with, per variant, the index of each key's value (for the error locations)."""
    keys = list(grid)
    items = []
    for picks in itertools.product(*(range(len(grid[k])) for k in keys)):
        parts, overrides = [], {}
        for key, j in zip(keys, picks):
            value = grid[key][j]
            overrides[key] = value
            short = (parse_path(key) or (key,))[-1]
            short = short if isinstance(short, str) else key
            parts.append(f"{short}{_name_part(value)}")
        name = "-".join(parts)[:100].strip(".-") or "variant"
        items.append(({"name": name, "description": "", "set": overrides},
                      dict(zip(keys, picks))))
    return items


def _name_part(value):
    text = repr(value) if isinstance(value, float) else json.dumps(value, sort_keys=True)
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "x"


def build_variants(data, doc):
    """Validate and build every variant: the file's data with its overrides applied (a list
    of variants, or a grid: ``{grid: {key path: [values]}}``, their Cartesian product)."""
    base = {k: v for k, v in data.items() if k != "variants"}
    errors, names, pending = [], {}, []
    spec = data["variants"]
    if isinstance(spec, dict):
        sizes = [len(v) for v in spec["grid"].values()]
        count = math.prod(sizes)
        if count > MAX_VARIANTS:  # from the sizes, before a single variant is made
            raise doc.error(("variants", "grid"),
                            f"the grid makes {' x '.join(map(str, sizes))} = {count:,} "
                            f"variants; at most {MAX_VARIANTS}: give fewer values (or split "
                            f"the study into several files)")
        entries = []
        for i, (item, picks) in enumerate(grid_items(spec["grid"])):
            entries.append((i, item, lambda raw, p=picks: ("variants", "grid", raw, p[raw]),
                            f"variants.grid (variant {i})"))
    else:
        entries = [(i, item, None, None) for i, item in enumerate(spec)]
    for i, item, where, label in entries:
        vpath = ("variants", i) if where is None else ("variants", "grid")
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
            kpath = vpath + ("set", raw) if where is None else where(raw)
            parsed = parse_path(raw)
            if parsed in seen:
                errors.append(doc.error(kpath, f"sets the same key as {seen[parsed]!r}; keep "
                                               f"one"))
                bad = True
                continue
            seen[parsed] = raw
            problem = apply_override(vdata, parsed, value)
            if problem:
                errors.append(doc.error(kpath, problem))
                bad = True
                continue
            overrides.append((parsed, raw))
        if not bad:
            pending.append((i, item, vdata, overrides, where, label, vpath))
    raise_all(errors)

    variants = []
    for i, item, vdata, overrides, where, label, vpath in pending:
        vdoc = _VariantDoc(doc, i, item["name"], overrides, where, label)
        try:
            validate_schema(vdata, vdoc)
            built = build_scenario(vdata, vdoc)
        except ScenarioError as exc:
            errors.append(exc)
            errors.extend(getattr(exc, "more", []))
            continue
        variants.append(Variant(index=i, name=item["name"],
                                description=item.get("description",
                                                     default("variants[].description")),
                                set=dict(item.get("set") or {}), scenario=built,
                                line=doc.line(vpath)))
    raise_all(errors)
    return tuple(variants)
