"""Gates 1 and 2 of a scenario file: plain YAML with the line of every key, finite numbers.

YAML: plain data only (``yaml.SafeLoader``; tags such as ``!!python/object`` are refused),
one document, a mapping at the top, text keys, no duplicate keys. The node tree keeps the line
of every key, so every key path maps to a line (:class:`Doc`). One extension of PyYAML's
YAML 1.1: numbers with an exponent and no sign or no dot (``2.0e9``, ``1e-3``) are numbers, as
in YAML 1.2. Numbers must be finite (``.nan`` and ``.inf`` are refused).
"""

import json
import math
import re
import stat
import unicodedata
from collections.abc import Mapping
from pathlib import Path

import yaml

from ..errors import ScenarioError
from .schema import KEY_PATH_PATTERN

__all__ = ["Doc", "MAX_DEPTH", "MAX_FILE_BYTES", "MAX_NODES", "MAX_REPORTED", "check_numbers",
           "edit_yaml", "flow_yaml", "format_path", "parse_path", "parse_yaml", "quoted_yaml",
           "raise_all", "read_file", "yaml_comment"]


MAX_FILE_BYTES = 5_000_000
MAX_NODES = 200_000
MAX_DEPTH = 64
MAX_REPORTED = 10

_TAG = "tag:yaml.org,2002:"
_PLAIN_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null", "seq", "map")}
_MERGE = _TAG + "merge"
# Scalars YAML constructs by a tag's rules; an explicit tag can give them text they cannot read.
_TYPED = {_TAG + t for t in ("int", "float", "bool", "null")}
# YAML 1.1 reads these silently as numbers users rarely mean: 1:30 is 90 (base 60), 010 is 8.
_SEXAGESIMAL = re.compile(r"^[-+]?[0-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?$")
_OCTAL = re.compile(r"^[-+]?0[0-9_]+$")
_SURROGATE = re.compile("[\ud800-\udfff]")
_KIND_WORDS = {"int": "a whole number", "float": "a number", "bool": "true or false",
               "null": "null"}
_CONTROL_NAMES = {0: "NUL", 7: "BEL", 8: "BACKSPACE", 27: "ESCAPE", 127: "DELETE"}


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``2.0e9`` and ``1e-3`` as numbers (YAML 1.2)."""


_Loader.add_implicit_resolver(
    _TAG + "float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)

if getattr(yaml, "__with_libyaml__", False):
    class _FastLoader(yaml.CSafeLoader):
        """:class:`_Loader` on libyaml's parser (ten times faster on a large file); used
        where the text holds no character the pure-Python reader refuses and libyaml
        reads it without error, else :class:`_Loader` reads it (and words the error)."""

    _FastLoader.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers
else:  # pragma: no cover - PyYAML without libyaml
    _FastLoader = None


def format_path(path):
    """``("model", "chain", 2, "flexure", "length")`` -> ``"model.chain[2].flexure.length"``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        elif not str(part).isprintable():  # a newline or an escape code: shown, not acted on
            out += f"[{json.dumps(str(part))}]"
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


class Doc:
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


def raise_all(errors):
    """Raise the first of ``errors`` (in file order); the others ride along in ``.more``."""
    if not errors:
        return
    # In file order; an error that follows from another (``order``) comes after it.
    errors = sorted(errors, key=lambda e: getattr(e, "order", None)
                    or (e.line or 0, getattr(e, "priority", 0), e.path))
    seen, unique = set(), []
    for e in errors:
        if str(e) not in seen:
            seen.add(str(e))
            unique.append(e)
    first = unique[0]
    first.more = unique[1:]
    raise first


# -- gate 1: YAML ---------------------------------------------------------------------------------

def read_file(path):
    """The text of scenario file ``path``; a :class:`ScenarioError` for anything that is not a
    readable UTF-8 regular file of at most ``MAX_FILE_BYTES``. Only a regular file is read, and
    never more than the limit, so a device (``/dev/zero``) or a FIFO cannot hang or exhaust
    memory."""
    p = Path(path)
    file = str(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise ScenarioError("no such file; give the path of a scenario .yaml file",
                            file=file) from None
    except OSError as exc:  # a name too long, a loop of links, no permission on a folder
        raise ScenarioError(f"cannot open the file: {exc.strerror or exc}; give the path of a "
                            "scenario .yaml file", file=file) from None
    if stat.S_ISDIR(info.st_mode):
        raise ScenarioError("is a directory; give the path of a scenario .yaml file", file=file)
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError("is not a regular file (a device, a FIFO or a socket); give the path "
                            "of a scenario .yaml file", file=file)
    if info.st_size > MAX_FILE_BYTES:
        raise ScenarioError(f"the file is {info.st_size} bytes; a scenario is at most "
                            f"{MAX_FILE_BYTES} bytes", file=file)
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", file=file) from None
    if len(raw) > MAX_FILE_BYTES:  # it grew while being read
        raise ScenarioError(f"the file is more than {MAX_FILE_BYTES} bytes; a scenario is at "
                            f"most {MAX_FILE_BYTES} bytes", file=file)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ScenarioError("the file is not UTF-8 text; save it as UTF-8", file=file,
                            line=line) from None


def _yaml_error(exc, file, text=""):
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    line = mark.line + 1 if mark is not None else None
    if isinstance(exc, yaml.reader.ReaderError):
        code = exc.character if isinstance(exc.character, int) else ord(exc.character)
        name = unicodedata.name(chr(code), _CONTROL_NAMES.get(code, "a control character"))
        line = text[:exc.position].count("\n") + 1 if text else None
        return ScenarioError(f"the file contains U+{code:04X} ({name}), a character YAML does "
                             f"not allow; remove it (or, if it is meant, write the escape "
                             f"\"\\x{code:02x}\" inside double quotes)", file=file, line=line)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    text = f"{context}, {problem}" if context else problem
    col = f", column {mark.column + 1}" if mark is not None else ""
    if "flow mapping" in text and "got '['" in text:
        hint = ("inside {...} a key or a value that contains [ ] must be quoted, as in "
                "{\"model.chain[0].flexure.n\": 2} or {quantity: \"points.tip.rotation[0][1]\", "
                "value: 0.5}; or write the mapping one key per line")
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


def _check_scalar(node, path, doc, loader):
    """Refuse a typed scalar its tag cannot read, and YAML 1.1's silent base-60 and octal."""
    line = node.start_mark.line + 1
    kind = _kind_of_tag(node.tag)
    try:
        value = loader.construct_object(node)
    except (ValueError, TypeError, IndexError, KeyError) as exc:
        if "digits" in str(exc):
            problem = (f"the number has {len(node.value)} digits, more than Python reads; "
                       "write it with an exponent (1e300 is the largest magnitude allowed)")
        else:
            problem = (f"{node.value!r} is not a valid {kind} for the tag !!{kind}; remove "
                       f"the tag, or write {_KIND_WORDS.get(kind, kind)}")
        raise ScenarioError(problem, path=format_path(path), line=line, file=doc.file) from None
    if not node.style and kind in ("int", "float"):  # plain: None (PyYAML), "" (libyaml)
        if _SEXAGESIMAL.match(node.value):
            raise ScenarioError(
                f"YAML 1.1 reads {node.value!r} as the number {value!r} (base 60); quote it if "
                f"it is text, or write the number plainly", path=format_path(path),
                line=line, file=doc.file)
        if kind == "int" and _OCTAL.match(node.value):
            raise ScenarioError(
                f"YAML 1.1 reads {node.value!r} as the number {value!r} (octal: a leading "
                f"zero); write {node.value.lstrip('+-').lstrip('0_') or '0'} without the "
                f"leading zero, or quote it if it is text", path=format_path(path),
                line=line, file=doc.file)


def _walk(node, path, lines, doc, budget, loader):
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
    if isinstance(node, yaml.ScalarNode) and node.tag in _TYPED:
        _check_scalar(node, path, doc, loader)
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
            _walk(vnode, path + (key,), lines, doc, budget, loader)
        for m in merged:
            sources = m.value if isinstance(m, yaml.SequenceNode) else [m]
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    raise ScenarioError("a YAML merge key '<<' needs a mapping",
                                        path=format_path(path), line=line, file=doc.file)
                sub = {}
                _walk(src, path, sub, doc, budget, loader)
                for k, v in sub.items():
                    if len(k) > len(path) and k[len(path)] not in seen:
                        lines.setdefault(k, v)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines, doc, budget, loader)


def _fast_node(text):
    """``(loader, node)`` by libyaml, or None where the pure-Python loader must read."""
    if _FastLoader is None or yaml.reader.Reader.NON_PRINTABLE.search(text):
        return None
    loader = _FastLoader(text)
    try:
        return loader, loader.get_single_node()
    except (yaml.YAMLError, RecursionError):
        loader.dispose()
        return None


def parse_yaml(text, file):
    doc = Doc(file, {(): 1})
    fast = _fast_node(text)
    try:
        loader = _Loader(text) if fast is None else fast[0]  # refuses control characters
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, file, text) from None
    try:
        try:
            node = loader.get_single_node() if fast is None else fast[1]
        except yaml.YAMLError as exc:
            raise _yaml_error(exc, file, text) from None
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
        _walk(node, (), doc.lines, doc, [MAX_NODES], loader)
        try:
            data = loader.construct_document(node)
        except yaml.YAMLError as exc:
            raise _yaml_error(exc, file, text) from None
        except RecursionError:
            raise ScenarioError(f"the document nests deeper than {MAX_DEPTH} levels",
                                file=file) from None
    finally:
        loader.dispose()
    return data, doc


# -- gate 2: finite numbers, writable text ------------------------------------------------------

def check_numbers(value, path, doc, errors):
    """Gate 2: every number finite, every text writable (no lone surrogates, which no UTF-8
    file, results.json included, can hold)."""
    if isinstance(value, Mapping):
        for k, v in value.items():
            if isinstance(k, str) and _SURROGATE.search(k):
                errors.append(doc.error(path, f"the key {k!r} contains a lone surrogate "
                                              f"({_SURROGATE.search(k).group()!r}), which no "
                                              "file can hold; remove it"))
                continue
            check_numbers(v, path + (k,), doc, errors)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_numbers(v, path + (i,), doc, errors)
    elif isinstance(value, float) and not math.isfinite(value):
        errors.append(doc.error(path, f"must be a finite number, got {_yaml_repr(value)} "
                                      f"(.nan and .inf are not allowed)"))
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        errors.append(doc.error(path, "the number is too large; write a finite number"))
    elif isinstance(value, str) and _SURROGATE.search(value):
        errors.append(doc.error(path, f"the text contains a lone surrogate "
                                      f"({_SURROGATE.search(value).group()!r}), which no file "
                                      "can hold; remove it"))


def _yaml_repr(value):
    if isinstance(value, float) and math.isnan(value):
        return ".nan"
    if isinstance(value, float) and math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)


# -- editing a file's text by key path (comments and layout kept) ---------------------------------

_PLAIN_TEXT = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")
_YAML_WORDS = {"true", "false", "yes", "no", "on", "off", "null", "~"}  # as PyYAML reads


def quoted_yaml(text):
    r"""``text`` as one double-quoted YAML scalar in ASCII that reads back equal, whatever
    it holds: quotes, backslashes, line breaks (``\n``, and the ``\x85``, ``\u2028``,
    ``\u2029`` YAML also breaks lines at) and every other character outside printable ASCII
    are escapes, so the text can add no key, item or document.

    Examples
    --------
    >>> print(quoted_yaml('x"\nunits: {length: mm}'))
    "x\"\nunits: {length: mm}"
    """
    out = yaml.safe_dump(str(text), default_style='"', width=float("inf"),
                         allow_unicode=False, explicit_end=False)
    return out.rstrip("\n")


def yaml_comment(text):
    r"""``text`` as one YAML comment line (``# ...``, with its newline) of printable ASCII
    only: a line break (``\n``, ``\r``, and the ``\x85``, ``\u2028``, ``\u2029`` YAML also
    breaks lines at), a tab or another character outside printable ASCII is written as an
    escape (``\\n``, ``\\xNN``, ``\\uNNNN``...), so user text in the comment (a file's path)
    cannot end it and start a key.

    Examples
    --------
    >>> print(yaml_comment("a.yaml\nsolver: {method: ipopt}"), end="")
    # a.yaml\nsolver: {method: ipopt}
    """
    named = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}
    out = "".join(
        ch if 0x20 <= ord(ch) < 0x7F else named.get(ch) or (
            f"\\x{ord(ch):02x}" if ord(ch) <= 0xFF else
            f"\\u{ord(ch):04x}" if ord(ch) <= 0xFFFF else f"\\U{ord(ch):08x}")
        for ch in str(text))
    return f"# {out}".rstrip() + "\n"


def flow_yaml(value):
    """``value`` (numbers, text, lists, mappings) as one-line flow YAML that reads back
    equal (floats by ``repr``: every digit kept)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        plain = _PLAIN_TEXT.match(value) and value.lower() not in _YAML_WORDS
        return value if plain else quoted_yaml(value)
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{flow_yaml(str(k))}: {flow_yaml(v)}"
                               for k, v in value.items()) + "}"
    return "[" + ", ".join(flow_yaml(v) for v in value) + "]"


def _content_end(node):
    """Where ``node``'s own text ends (a block collection's end mark lies past the comments
    and blank lines after it: take its last child's end)."""
    if isinstance(node, yaml.MappingNode) and not node.flow_style and node.value:
        return _content_end(node.value[-1][1])
    if isinstance(node, yaml.SequenceNode) and not node.flow_style and node.value:
        return _content_end(node.value[-1])
    return node.end_mark.index


def _child(node, part):
    """``(key node or None, value node)`` of ``part`` in ``node``, or None."""
    if isinstance(node, yaml.MappingNode) and isinstance(part, str):
        for k, v in node.value:
            if isinstance(k, yaml.ScalarNode) and k.value == part:
                return k, v
    if isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
        return None, node.value[part]
    return None


def _block_item(value):
    """A block list item's text: ``key: {...}`` for a one-key mapping, else flow YAML."""
    if isinstance(value, Mapping) and len(value) == 1:
        (k, v), = value.items()
        return f"{flow_yaml(str(k))}: {flow_yaml(v)}"
    return flow_yaml(value)


def _line_end(text, index):
    end = text.find("\n", index)
    return len(text) if end < 0 else end


def edit_yaml(text, sets=(), deletes=(), items=()):
    """``text`` (a scenario file) with values changed by key path, every other character --
    comments, order, layout -- as it was.

    Parameters
    ----------
    sets : iterable of (path, value)
        Set the value at the key path (a tuple, :func:`parse_path`'s form), written as
        :func:`flow_yaml`; missing mapping keys are added (a missing list index is not).
    deletes : iterable of path
        Remove the mapping key at the path and its value.
    items : iterable of (path, values)
        Replace the list item at the path by the items ``values`` (each a mapping); in a
        block list the item's text goes, with the comment that ends its last line (it
        speaks of the item, not of its replacement).

    Raises
    ------
    ValueError
        A path that cannot be edited (it names a missing list item, or lies inside a
        value another edit replaces); the message names it.
    """
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    splices = []

    def walk(path):
        node, trail = root, []
        for part in path:
            hit = _child(node, part)
            if hit is None:
                return trail, node, path[len(trail):]
            trail.append(hit)
            node = hit[1]
        return trail, node, ()

    for path, value in sets:
        path = tuple(path)
        trail, node, missing = walk(path)
        if not missing:
            splices.append((node.start_mark.index, _content_end(node), flow_yaml(value),
                            path))
            continue
        if not isinstance(node, yaml.MappingNode) or not all(isinstance(p, str)
                                                             for p in missing):
            raise ValueError(f"{format_path(path)}: not in the file, and "
                             f"{format_path(path[:len(path) - len(missing)]) or 'the top'} "
                             "takes no new key there")
        for part in reversed(missing[1:]):
            value = {part: value}
        entry = f"{flow_yaml(missing[0])}: {flow_yaml(value)}"
        if node.flow_style:
            at = node.end_mark.index - 1
            splices.append((at, at, (", " if node.value else "") + entry, path))
        else:
            first = node.value[0][0]
            at = _line_end(text, _content_end(node))
            splices.append((at, at, "\n" + " " * first.start_mark.column + entry, path))
    for path in deletes:
        path = tuple(path)
        trail, node, missing = walk(path)
        if missing or trail[-1][0] is None:
            raise ValueError(f"{format_path(path)}: no such key to remove")
        key = trail[-1][0]
        start = text.rfind("\n", 0, key.start_mark.index) + 1
        if text[start:key.start_mark.index].strip():
            start = key.start_mark.index  # in a flow mapping: from the key itself
        splices.append((start, _line_end(text, _content_end(node)) + 1, "", path))
    for path, values in items:
        path = tuple(path)
        trail, node, missing = walk(path)
        seq = trail[-2][1] if len(trail) > 1 else root
        if missing or not isinstance(seq, yaml.SequenceNode):
            raise ValueError(f"{format_path(path)}: no such list item")
        texts = [flow_yaml(v) for v in values]
        end = _content_end(node)
        if seq.flow_style:
            new = ", ".join(texts)
        else:
            # The item's own trailing comment (after its last line) goes with it.
            if text[end:_line_end(text, end)].lstrip().startswith("#"):
                end = _line_end(text, end)
            start = text.rfind("\n", 0, node.start_mark.index) + 1
            prefix = text[start:node.start_mark.index]
            if prefix.strip() != "-":
                prefix = " " * max(node.start_mark.column - 2, 0) + "- "
            texts = [_block_item(v) for v in values]
            new = ("\n" + prefix).join(texts)
        splices.append((node.start_mark.index, end, new, path))
    splices.sort(key=lambda s: (s[0], s[1]))
    for (_, a1, _, pa), (b0, _, _, pb) in zip(splices, splices[1:]):
        if b0 < a1:
            raise ValueError(f"{format_path(pb)} lies inside {format_path(pa)}, which is "
                             "replaced; edit one of them")
    for start, end, new, _ in reversed(splices):
        text = text[:start] + new + text[end:]
    return text
